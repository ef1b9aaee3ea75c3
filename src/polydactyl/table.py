r"""Objects on a table: a support plane under the object, and what it rules out.

A :class:`Table` is a plane in the object's frame, ``up . x = height``, with the object on the side ``up``
points to and touching it. Grasp synthesis given a table (``table=``; ``--table`` on the command line)
keeps only what a hand can reach on an object standing on it:

* a **contact** is reachable when a fingertip ball of the finger radius ``r`` resting on it stays above the
  table: its centre ``p - r n`` (``n`` the inward normal) has ``up . (p - r n) - height >= r``; point
  fingers need ``up . p > height`` (a contact on the face the object stands on cannot be touched);
* a **gripper pose** or **hand pose** is kept only when every box of the gripper (palm and fingers, at the
  opening checked) and every fingertip ball is above the table: the boxes' corners and the balls' lowest
  points have ``up . x >= height``.

Where the table comes from (:func:`table_for`):

* ``"stable"`` or ``"stable:K"``: the object's most probable (or ``K``-th most probable, from 0) resting
  pose when dropped on a plane (quasi-static: the probability of a face is the solid angle of its region of
  directions seen from the centre of mass). Meshes use ``trimesh.poses.compute_stable_poses`` with the
  object's centroid as the centre of mass; polygons rest on an edge of their convex hull that the
  centroid projects inside, with probability the angle the edge subtends at the centroid over ``2 pi``;
* an ``up`` vector (``d`` numbers): the object rests on its lowest point along ``-up``;
* ``up`` and a ``height`` (``d + 1`` numbers): a plane that must not cut the object.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._typing import FloatArray
from .errors import InvalidInputError

__all__ = ["Table", "table_for"]


@dataclass(frozen=True)
class Table:
    """A support plane ``up . x = height`` in the object's frame, the object above it.

    Attributes
    ----------
    up : (d,) float
        Unit normal pointing away from the table.
    height : float
    source : str
        ``stable:K`` or ``given``.
    probability : float or None
        The resting pose's probability (``stable:K``).
    """

    up: FloatArray
    height: float
    source: str = "given"
    probability: float | None = None

    @property
    def dimension(self) -> int:
        """2 or 3."""
        return int(len(self.up))

    def above(self, points: Any) -> FloatArray:
        """Signed heights ``up . x - height`` of points (..., d)."""
        return np.asarray(points, dtype=np.float64) @ self.up - self.height

    def reachable(self, points: Any, normals: Any, finger_radius: float = 0.0, tol: float = 0.0) -> Any:
        """Contacts a fingertip ball of radius ``finger_radius`` can rest on with the ball above the table."""
        P = np.asarray(points, dtype=np.float64)
        N = np.asarray(normals, dtype=np.float64)
        r = float(finger_radius)
        h = self.above(P - r * N)
        return h >= r - tol if r > 0 else h > tol

    def boxes_clear(self, centres: Any, rotations: Any, extents: Any, tol: float = 0.0) -> bool:
        """Every corner of every box ``(centre, R, extents)`` (3D) is on or above the table."""
        C = np.asarray(centres, dtype=np.float64).reshape(-1, 3)
        R = np.asarray(rotations, dtype=np.float64).reshape(-1, 3, 3)
        E = np.asarray(extents, dtype=np.float64).reshape(-1, 3)
        # the lowest corner of a box along up: centre minus the half extents' projections
        low = C @ self.up - 0.5 * np.sum(np.abs(np.einsum("bij,i->bj", R, self.up)) * E, axis=1)
        return bool(np.all(low - self.height >= -tol))

    def transform(self) -> FloatArray:
        """A rigid transform ``(d + 1, d + 1)`` from the object's frame to the table's.

        In the table's frame the table is the plane ``z = 0`` (2D: ``y = 0``) with up along ``+z`` (``+y``).
        """
        d = self.dimension
        T = np.eye(d + 1)
        if d == 2:
            u = self.up
            R = np.array([[u[1], -u[0]], [u[0], u[1]]])
        else:
            z = self.up
            a = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
            x = a - (a @ z) * z
            x /= np.linalg.norm(x)
            R = np.stack([x, np.cross(z, x), z])
        T[:d, :d] = R
        T[d - 1, d] = -self.height
        return T

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"up": self.up.tolist(), "height": self.height, "source": self.source,
                "probability": self.probability,
                "convention": "object frame: the table is the plane up . x = height, the object on the up "
                              "side"}


def _support_points(o: Any) -> FloatArray:
    V = getattr(o, "vertices", None)
    if V is not None:
        return np.asarray(V, dtype=np.float64)
    P, _ = o.sample_boundary(20000, seed=0)
    return np.asarray(P, dtype=np.float64)


def _stable_polygon(o: Any) -> list[tuple[FloatArray, float]]:
    from scipy.spatial import ConvexHull

    V = np.asarray(o.vertices, dtype=np.float64)
    h = ConvexHull(V)
    H = V[h.vertices]  # counter-clockwise
    c = np.asarray(o.centroid, dtype=np.float64)
    out = []
    for i in range(len(H)):
        a, b = H[i], H[(i + 1) % len(H)]
        e = b - a
        t = float((c - a) @ e / (e @ e))
        if not 0.0 < t < 1.0:
            continue  # the centroid projects outside the edge: the object tips over
        up = np.array([-e[1], e[0]]) / np.linalg.norm(e)  # ccw hull: the inward normal
        u, v = a - c, b - c
        ang = abs(math.atan2(float(u[0] * v[1] - u[1] * v[0]), float(u @ v)))
        out.append((up, ang / (2 * math.pi)))
    out.sort(key=lambda x: -x[1])
    return out


def _stable_mesh(o: Any) -> list[tuple[FloatArray, float]]:
    import trimesh

    tm = trimesh.Trimesh(np.asarray(o.vertices), np.asarray(o.faces), process=False)
    T, p = trimesh.poses.compute_stable_poses(tm, center_mass=np.asarray(o.centroid, dtype=np.float64))
    z = np.array([0.0, 0.0, 1.0])
    return [(np.asarray(t[:3, :3]).T @ z, float(q)) for t, q in zip(T, p, strict=True)]


def table_for(obj: Any, table: Any) -> Table | None:
    """The :class:`Table` a ``table=`` argument means for this object (see the module); None for None.

    Raises
    ------
    InvalidInputError
        An unknown spec, a stable pose asked of a smooth shape, a ``K`` beyond the poses found, a zero or
        mis-sized ``up``, or a plane that cuts the object.
    """
    if table is None or isinstance(table, Table):
        if isinstance(table, Table) and table.dimension != int(obj.dimension):
            raise InvalidInputError(f"a {table.dimension}D table under a {int(obj.dimension)}D object")
        return table
    from .objects import Mesh, Polygon

    d = int(obj.dimension)
    rho = float(obj.largest_radius)
    if isinstance(table, str) and (table == "stable" or table.startswith("stable:")):
        k_txt = table[7:] if table != "stable" else "0"
        if not k_txt.isdigit():
            raise InvalidInputError(f"table {table!r}: write stable or stable:K with K = 0, 1, ...")
        k = int(k_txt)
        if isinstance(obj, Mesh):
            poses = _stable_mesh(obj)
        elif isinstance(obj, Polygon):
            poses = _stable_polygon(obj)
        else:
            raise InvalidInputError(f"stable resting poses need a polygon or a mesh, not "
                                    f"{type(obj).__name__}; give the table's up direction instead (e.g. "
                                    "--table 0,0,1)")
        if k >= len(poses):
            raise InvalidInputError(f"table {table!r}: {getattr(obj, 'name', 'the object')} has {len(poses)} "
                                    f"stable resting poses (stable:0 to stable:{len(poses) - 1})")
        up, prob = poses[k]
        up = up / np.linalg.norm(up)
        return Table(up, float(np.min(_support_points(obj) @ up)), f"stable:{k}", prob)
    if isinstance(table, str):
        try:
            vals = [float(x) for x in table.split(",")]
        except ValueError:
            raise InvalidInputError(f"table {table!r}: write stable, stable:K, an up direction "
                                    f"({d} numbers) or an up direction and a height ({d + 1})") from None
    else:
        try:
            vals = [float(x) for x in np.asarray(table, dtype=np.float64).ravel()]
        except (TypeError, ValueError):
            raise InvalidInputError(f"table must be 'stable', 'stable:K', a Table or numbers, got "
                                    f"{type(table).__name__}") from None
    if len(vals) not in (d, d + 1) or not all(math.isfinite(v) for v in vals):
        raise InvalidInputError(f"a table under a {d}D object is an up direction ({d} finite numbers) or an "
                                f"up direction and a height ({d + 1}), got {vals}")
    up = np.array(vals[:d])
    n = float(np.linalg.norm(up))
    if n == 0:
        raise InvalidInputError("the table's up direction is zero")
    up /= n
    low = float(np.min(_support_points(obj) @ up))
    if len(vals) == d:
        return Table(up, low)
    height = vals[d] / n
    if height > low + 1e-9 * rho:
        raise InvalidInputError(f"the table up . x = {height:.6g} cuts the object (its lowest point along up "
                                f"is at {low:.6g}); lower it or give the up direction alone")
    return Table(up, height)
