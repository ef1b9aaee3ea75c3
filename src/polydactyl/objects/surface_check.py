"""Where contacts are on an object: the nearest boundary point, its distance, and the admissible normals.

Used to check a grasp document against the object it claims to grasp (``polydactyl analyze OBJECT --grasp``):
every contact must lie on the boundary (within ``distance_tol`` of the object's largest radius) and its
normal must be the inward normal there (within ``angle_tol`` radians). At an edge or a vertex of a polygon
or a mesh any normal of the normal cone is admissible (a positive combination of the incident faces'
normals), as for a finger touching a corner.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._typing import FloatArray
from ..errors import InvalidInputError

__all__ = ["SURFACE_ANGLE", "SURFACE_DISTANCE", "SurfaceCheck", "check_contacts", "require_on_object"]

SURFACE_DISTANCE = 1e-4
"""How far (relative to the object's largest radius) a contact may be from the surface it is said to touch."""
SURFACE_ANGLE = 1e-2
"""How far (radians) a contact normal may be from the inward normal (cone) of the surface there."""


@dataclass(frozen=True)
class SurfaceCheck:
    """Where each contact is relative to the boundary.

    ``distance`` to the boundary (relative to the largest radius), the ``nearest`` boundary point, the inward
    ``normal`` there, and the ``angle`` (radians) between the given normal and the admissible normals (0
    inside the normal cone of an edge or vertex).
    """

    distance: FloatArray
    nearest: FloatArray
    normal: FloatArray
    angle: FloatArray


def _cone_angle(n: FloatArray, cone: FloatArray) -> float:
    """Angle between unit ``n`` and the convex cone spanned by the unit rows of ``cone`` (0 if inside)."""
    from scipy.optimize import nnls

    c = float(np.max(cone @ n))
    if len(cone) == 1:
        return float(np.arccos(np.clip(c, -1, 1)))
    coef, res = nnls(cone.T, n)
    proj = cone.T @ coef
    pn = float(np.linalg.norm(proj))
    if pn < 1e-12:
        return float(np.arccos(np.clip(c, -1, 1)))
    return float(min(np.arccos(np.clip(float(proj @ n) / pn, -1, 1)), np.arccos(np.clip(c, -1, 1))))


def _polygon(o: Any, P: FloatArray, N: FloatArray, tol: float) -> SurfaceCheck:
    V = np.asarray(o.vertices)
    E = np.roll(V, -1, axis=0) - V
    L2 = np.einsum("ij,ij->i", E, E)
    t = np.clip(np.einsum("kij,ij->ki", P[:, None, :] - V[None], E) / L2, 0.0, 1.0)
    Q = V[None] + t[..., None] * E[None]
    d = np.linalg.norm(P[:, None, :] - Q, axis=-1)
    j = np.argmin(d, axis=1)
    nin = np.asarray(o.inward_normals)
    out_n, ang = [], []
    for k in range(len(P)):
        near = np.flatnonzero(d[k] <= d[k, j[k]] + tol)
        out_n.append(nin[j[k]])
        ang.append(_cone_angle(N[k], nin[near]))
    return SurfaceCheck(d[np.arange(len(P)), j], Q[np.arange(len(P)), j], np.array(out_n), np.array(ang))


def _mesh(o: Any, P: FloatArray, N: FloatArray, tol: float) -> SurfaceCheck:
    from trimesh.triangles import closest_point

    tri = np.asarray(o.vertices)[np.asarray(o.faces)]
    m = len(tri)
    if len(P) * m > 2e8:
        raise InvalidInputError(f"checking {len(P)} contacts against {m} faces is too much work (over 2e8 "
                                "point-triangle pairs); check fewer contacts at a time")
    nin = np.asarray(o.inward_normals)
    dist, Q, face, ang = np.empty(len(P)), np.empty_like(P), np.empty(len(P), dtype=int), np.empty(len(P))
    for k, p in enumerate(P):
        c = closest_point(tri, np.broadcast_to(p, (m, 3)))
        d = np.linalg.norm(c - p, axis=1)
        j = int(np.argmin(d))
        dist[k], Q[k], face[k] = d[j], c[j], j
        # every face as near as the nearest: the normal cone of the edge or vertex the contact is on
        ang[k] = _cone_angle(N[k], nin[d <= d[j] + tol])
    return SurfaceCheck(dist, Q, nin[face], ang)


def _curve(o: Any, P: FloatArray, N: FloatArray) -> SurfaceCheck:
    ts = np.linspace(0.0, o.period, 4096, endpoint=False)
    S = o.point(ts)
    h = ts[1] - ts[0]
    t0 = ts[np.argmin(np.linalg.norm(S[None] - P[:, None], axis=-1), axis=1)]
    t = t0.copy()
    for _ in range(30):  # Newton on (p(t) - q) . p'(t) = 0, kept within a sample step of the start
        x, d1, d2 = o.derivatives(t)
        r = x - P
        g = np.einsum("ij,ij->i", r, d1)
        dg = np.einsum("ij,ij->i", d1, d1) + np.einsum("ij,ij->i", r, d2)
        step = np.where(dg > 0, g / np.where(dg > 0, dg, 1.0), 0.0)
        t = np.clip(t - step, t0 - h, t0 + h)
        if np.all(np.abs(step) < 1e-15 * o.period):
            break
    Q = o.point(t)
    nrm = o.normal(t)
    ang = np.arccos(np.clip(np.einsum("ij,ij->i", nrm, N), -1, 1))
    return SurfaceCheck(np.linalg.norm(P - Q, axis=1), Q, nrm, ang)


def _surface(o: Any, P: FloatArray, N: FloatArray) -> SurfaceCheck:
    from scipy.optimize import minimize

    u = np.linspace(0.0, 2 * np.pi, 256, endpoint=False)
    v = np.linspace(1e-3, np.pi - 1e-3, 128)
    U, Vv = np.meshgrid(u, v, indexing="ij")
    S = o.point(U, Vv).reshape(-1, 3)
    uu, vv = U.ravel(), Vv.ravel()
    best = []
    for p in P:
        i = int(np.argmin(np.linalg.norm(S - p, axis=1)))
        def d2(x: Any, p: FloatArray = p) -> float:
            return float(np.sum((o.point(x[0], x[1]) - p) ** 2))

        opts: Any = {"xatol": 1e-12, "fatol": 1e-24, "maxiter": 4000}
        r: Any = minimize(d2, np.array([uu[i], vv[i]]), method="Nelder-Mead", options=opts)
        best.append(r.x)
    X = np.array(best)
    Q = o.point(X[:, 0], X[:, 1])
    nrm = o.normal(X[:, 0], X[:, 1])
    ang = np.arccos(np.clip(np.einsum("ij,ij->i", nrm, N), -1, 1))
    return SurfaceCheck(np.linalg.norm(P - Q, axis=1), Q, nrm, ang)


def check_contacts(obj: Any, points: Any, normals: Any) -> SurfaceCheck:
    """Nearest boundary points, distances (relative to the largest radius) and normal angles of contacts.

    Parameters
    ----------
    obj : Polygon, Mesh, Curve or Surface
    points, normals : (k, d) float
        ``normals`` unit (rows of NaN are allowed: their angle is NaN).
    """
    from .._validate import real_array

    P = real_array(points, "points", ndim=2, last=obj.dimension)
    N = real_array(normals, "normals", ndim=2, last=obj.dimension, finite=False)
    N = np.where(np.isfinite(N), N, 0.0)
    size = float(obj.largest_radius)
    kind = getattr(obj, "kind", "")
    if kind == "polygon":
        r = _polygon(obj, P, N, 1e-9 * size)
    elif kind == "mesh":
        r = _mesh(obj, P, N, 1e-9 * size)
    elif obj.dimension == 2:
        r = _curve(obj, P, N)
    elif hasattr(obj, "point") and hasattr(obj, "normal"):
        r = _surface(obj, P, N)
    else:  # pragma: no cover - every object kind is covered above
        raise InvalidInputError(f"cannot locate contacts on a {type(obj).__name__}")
    return SurfaceCheck(r.distance / size, r.nearest, r.normal, r.angle)


def _short(v: Any) -> str:
    return "[" + ", ".join(f"{float(x):.6g}" for x in v) + "]"


def require_on_object(obj: Any, points: Any, normals: Any, *, source: str = "the grasp",
                      target: str | None = None, distance_tol: float = SURFACE_DISTANCE,
                      angle_tol: float | None = SURFACE_ANGLE) -> FloatArray:
    """Refuse contacts off ``obj``'s surface, or normals not inward there; return the normals completed.

    The one check of a grasp against its object, used by every command that reads a grasp for an object
    (``analyze``, ``quality``, ``regions --from``, ``verify``, ``view``).

    Parameters
    ----------
    obj : Polygon, Mesh, Curve or Surface
    points, normals : (k, d) float
        Rows of NaN in ``normals`` are filled in from the surface.
    source, target : str
        Names of the grasp and the object, for messages.
    distance_tol : float
        Largest distance from the surface, relative to the largest radius.
    angle_tol : float or None
        Largest angle (radians) between a normal and the admissible inward normals; None skips the check.

    Raises
    ------
    InvalidInputError
        Naming the first offending contact, how many there are, and the likely cause.
    """
    target = target or str(getattr(obj, "name", "the object"))
    P = np.asarray(points, dtype=np.float64)
    N = np.asarray(normals, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != obj.dimension:
        raise InvalidInputError(f"{target} is {obj.dimension}D but the grasp in {source} has "
                                f"{P.shape[-1] if P.ndim == 2 else '?'}-dimensional points")
    if len(P) == 0:
        raise InvalidInputError(f"{source}: no contacts; a grasp needs at least one")
    missing = ~np.all(np.isfinite(N), axis=1)
    chk = check_contacts(obj, P, N)
    off = np.flatnonzero(~(chk.distance <= distance_tol))
    if len(off):
        i = int(off[0])
        raise InvalidInputError(
            f"{source}: contact {i} at {_short(P[i])} is {chk.distance[i]:.3g} x the largest radius off the "
            f"surface of {target} ({len(off)} of {len(P)} contacts are; the tolerance is {distance_tol:g}): "
            "is the grasp for this object, in its frame and units?")
    if angle_tol is not None:
        bad = np.flatnonzero(~missing & (chk.angle > angle_tol))
        if len(bad):
            i = int(bad[0])
            hint = " (outward? contact normals point into the object)" if chk.angle[i] > np.pi / 2 else ""
            raise InvalidInputError(
                f"{source}: contact {i}'s normal {_short(N[i])} is {chk.angle[i]:.3g} rad from the inward "
                f"normal of {target} there, {_short(chk.normal[i])}{hint}; {len(bad)} of {len(P)} normals "
                f"are (tolerance {angle_tol:g} rad); omit a normal to have it filled in from the surface")
    return np.where(missing[:, None], chk.normal, N)
