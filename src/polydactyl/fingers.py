r"""Finger size: the fingertip radius and the clearance of contacts from the object's sharp edges.

The papers' grasps are for point fingers on ideal geometry: epsilon-optimal and minimal grips run to the
faces' borders, where torque arms are longest, and a frictionless grip may put two fingers on one edge with
different normals. A real fingertip has a size, is placed with an error, and rolls. Two numbers make a
grasp executable:

* ``radius`` — the fingertip (or contact-patch) radius: no two contacts closer than ``2 radius``;
* ``clearance`` — no contact closer than ``clearance`` to a *sharp edge* of the object: a mesh edge whose
  dihedral angle (between the two faces' normals) exceeds ``sharp_angle``, or a polygon vertex whose turning
  angle does. Gentle edges of a finely tessellated smooth surface are not borders a finger must avoid.

Distances are Euclidean (to the nearest sharp-edge segment in 3D, the nearest sharp corner in 2D).
``FingerSize()`` (both zero) keeps the point-finger results of the papers and their finger-count bounds.
``FingerSize.auto(obj)`` is the default of the library and the command line alike: radius and clearance 4%
of the object's largest radius (the distance from its centroid to its farthest boundary point). Every
synthesis function takes ``finger_radius=None, clearance=None`` for it, and ``finger_radius=0`` for point
fingers (:meth:`FingerSize.resolve`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._jit import njit
from ._typing import FloatArray
from .errors import InvalidInputError

__all__ = ["AUTO_FRACTION", "FingerSize", "edge_distance", "fingertip_clear", "fingertip_obstacles",
           "min_spacing", "sharp_edges", "shrink_triangles"]

AUTO_FRACTION = 0.04
"""Default fingertip radius and clearance as a fraction of the object's largest radius."""


@dataclass(frozen=True)
class FingerSize:
    """Fingertip radius and clearance from sharp edges (object units; metres for real-size meshes).

    Parameters
    ----------
    radius : float
        Fingertip radius ``>= 0``: contacts at least ``2 radius`` apart.
    clearance : float
        Distance ``>= 0`` every contact keeps from the object's sharp edges.
    sharp_angle : float
        Dihedral (3D) or turning (2D) angle in radians above which an edge or a corner is sharp. Default
        20 degrees.
    """

    radius: float = 0.0
    clearance: float = 0.0
    sharp_angle: float = math.radians(20.0)

    def __post_init__(self) -> None:
        for name in ("radius", "clearance"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) or not (
                    math.isfinite(v) and v >= 0):
                raise InvalidInputError(f"finger {name} must be a finite number >= 0, got {v!r}")
        a = self.sharp_angle
        if isinstance(a, bool) or not isinstance(a, (int, float, np.floating)) or not 0 < a < math.pi:
            raise InvalidInputError(f"sharp_angle must be in (0, pi) radians, got {a!r}")

    @property
    def point(self) -> bool:
        """True for point fingers (radius and clearance zero)."""
        return self.radius == 0 and self.clearance == 0

    @classmethod
    def auto(cls, obj: Any, *, radius: float | None = None, clearance: float | None = None) -> FingerSize:
        """The default for ``obj``: ``AUTO_FRACTION`` of its largest radius for whatever is not given.

        A given ``radius`` without ``clearance`` sets the clearance equal to it.
        """
        rho = float(obj.largest_radius)
        r = AUTO_FRACTION * rho if radius is None else float(radius)
        c = r if clearance is None else float(clearance)
        return cls(r, c)

    @classmethod
    def resolve(cls, obj: Any, radius: Any = None, clearance: Any = None) -> FingerSize:
        """What a function's ``finger_radius`` and ``clearance`` arguments mean on ``obj``.

        ``None`` is the default of the library and the command line alike (:meth:`auto`: ``AUTO_FRACTION``
        of the largest radius, the clearance equal to the radius); ``finger_radius=0`` (clearance then 0)
        gives the papers' point fingers.
        """
        from ._validate import real_scalar

        r = None if radius is None else real_scalar(radius, "finger radius", lo=0.0)
        c = None if clearance is None else real_scalar(clearance, "finger clearance", lo=0.0)
        return cls.auto(obj, radius=r, clearance=c)

    @classmethod
    def of(cls, value: Any) -> FingerSize:
        """Coerce ``None`` (point fingers), a ``FingerSize`` or a ``(radius, clearance)`` pair."""
        if value is None:
            return cls()
        if isinstance(value, FingerSize):
            return value
        if isinstance(value, (tuple, list)) and len(value) == 2:
            return cls(float(value[0]), float(value[1]))
        raise InvalidInputError(
            f"fingers must be a FingerSize, a (radius, clearance) pair or None, got {value!r}"
        )

    def to_dict(self) -> dict[str, float]:
        """``{"finger_radius", "clearance", "sharp_angle"}`` for grasp documents."""
        return {"finger_radius": float(self.radius), "clearance": float(self.clearance),
                "sharp_angle": float(self.sharp_angle)}


def _sharp_pairs(solid: Any, angle: float) -> Any:
    tm = solid.trimesh
    ang = np.asarray(tm.face_adjacency_angles)
    return np.sort(np.asarray(tm.face_adjacency_edges)[ang > angle], axis=1)


def sharp_edges(solid: Any, angle: float = math.radians(20.0)) -> FloatArray:
    """The sharp edges of a mesh, or the sharp corners of a polygon.

    Parameters
    ----------
    solid : Mesh or Polygon
    angle : float
        Threshold (radians) on the angle between the two faces' normals (3D) or the turning angle (2D).

    Returns
    -------
    (E, 2, 3) float or (E, 2) float
        Edge segments (3D) or corner points (2D).
    """
    if int(solid.dimension) == 2:
        n = solid.inward_normals
        prev = np.roll(n, 1, axis=0)
        turn = np.arccos(np.clip(np.einsum("ij,ij->i", n, prev), -1.0, 1.0))
        return np.ascontiguousarray(solid.vertices[turn > angle], dtype=np.float64)
    edges = _sharp_pairs(solid, angle)
    return np.ascontiguousarray(solid.vertices[edges], dtype=np.float64).reshape(-1, 2, 3)


@njit()
def _segment_distance(P: FloatArray, S: FloatArray, skip: Any = None) -> FloatArray:  # pragma: no cover
    k = P.shape[0]
    out = np.full(k, np.inf)
    for i in range(k):
        best = np.inf
        for e in range(S.shape[0]):
            if skip is not None and (skip[i, 0] == e or skip[i, 1] == e or skip[i, 2] == e):
                continue
            a0 = S[e, 0, 0]
            a1 = S[e, 0, 1]
            a2 = S[e, 0, 2]
            d0 = S[e, 1, 0] - a0
            d1 = S[e, 1, 1] - a1
            d2 = S[e, 1, 2] - a2
            w0 = P[i, 0] - a0
            w1 = P[i, 1] - a1
            w2 = P[i, 2] - a2
            ll = d0 * d0 + d1 * d1 + d2 * d2
            t = 0.0
            if ll > 0:
                t = (w0 * d0 + w1 * d1 + w2 * d2) / ll
                t = min(1.0, max(0.0, t))
            x0 = w0 - t * d0
            x1 = w1 - t * d1
            x2 = w2 - t * d2
            dd = x0 * x0 + x1 * x1 + x2 * x2
            if dd < best:
                best = dd
        out[i] = math.sqrt(best)
    return out


def edge_distance(solid: Any, points: Any, angle: float = math.radians(20.0),
                  edges: FloatArray | None = None) -> FloatArray:
    """Distance of each point to the nearest sharp edge (3D) or sharp corner (2D) of ``solid``.

    Parameters
    ----------
    solid : Mesh or Polygon
    points : (k, d) float
    angle : float
        Sharpness threshold, as in :func:`sharp_edges`.
    edges : array, optional
        Precomputed :func:`sharp_edges` (to reuse across calls).

    Returns
    -------
    (k,) float
        ``inf`` when the object has no sharp edge.
    """
    P = np.ascontiguousarray(np.asarray(points, dtype=np.float64))
    S = sharp_edges(solid, angle) if edges is None else edges
    if len(S) == 0 or len(P) == 0:
        return np.full(len(P), np.inf)
    if P.shape[1] == 2:
        from scipy.spatial import cKDTree

        return np.asarray(cKDTree(S).query(P)[0], dtype=np.float64)
    S = np.ascontiguousarray(S, dtype=np.float64)
    if len(P) * len(S) <= 2_000_000:
        return np.asarray(_segment_distance(P, S))
    return _indexed_segment_distance(P, S)


def _seg_dist(P: FloatArray, A: FloatArray, B: FloatArray) -> FloatArray:
    """Distances of points ``P`` to segments ``AB`` (row by row)."""
    d = B - A
    ll = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", P - A, d) / np.where(ll > 0, ll, 1.0), 0.0, 1.0)
    return np.asarray(np.linalg.norm(P - A - t[:, None] * d, axis=1))


def _indexed_segment_distance(P: FloatArray, S: FloatArray) -> FloatArray:
    """Exact point-to-segments distances through a k-d tree of the segments' midpoints.

    A segment of half-length ``h`` whose midpoint is ``r`` away is at least ``r - h`` away. The distance to
    the segments of the 8 nearest midpoints bounds the answer from above (``ub``), so only segments whose
    midpoints lie within ``ub + max h`` can be nearer: those are measured exactly. Linear in the points for
    a mesh's sharp edges instead of points x edges (a 51,692-face mesh: 0.76 s a call before).
    """
    from scipy.spatial import cKDTree

    # long edges are cut into pieces no longer than twice the median (the distance to an edge is the
    # smallest to its pieces), so that the search radius ub + max h stays small
    L = np.linalg.norm(S[:, 1] - S[:, 0], axis=1)
    cap = 2.0 * float(np.median(L)) if float(np.median(L)) > 0 else float(L.max() or 1.0)
    parts = np.maximum(1, np.ceil(L / cap)).astype(np.int64)
    if parts.max() > 1:
        e = np.repeat(np.arange(len(S)), parts)
        start = np.repeat(np.cumsum(parts) - parts, parts)
        t0 = (np.arange(len(e)) - start) / parts[e]
        t1 = t0 + 1.0 / parts[e]
        d = S[e, 1] - S[e, 0]
        S = np.stack([S[e, 0] + t0[:, None] * d, S[e, 0] + t1[:, None] * d], axis=1)
    mid = 0.5 * (S[:, 0] + S[:, 1])
    half = 0.5 * np.linalg.norm(S[:, 1] - S[:, 0], axis=1)
    tree = cKDTree(mid)
    k = min(8, len(S))
    _, nn = tree.query(P, k=k)
    nn = np.asarray(nn).reshape(len(P), k)
    rows = np.repeat(np.arange(len(P)), k)
    ub = _seg_dist(P[rows], S[nn.reshape(-1), 0], S[nn.reshape(-1), 1]).reshape(len(P), k).min(axis=1)
    out = ub.copy()
    cand = tree.query_ball_point(P, ub + half.max())
    lens = np.fromiter((len(c) for c in cand), dtype=np.int64, count=len(P))
    if lens.sum():
        i = np.repeat(np.arange(len(P)), lens)
        j = np.fromiter((x for c in cand for x in c), dtype=np.int64, count=int(lens.sum()))
        d = _seg_dist(P[i], S[j, 0], S[j, 1])
        np.minimum.at(out, i, d)
    return np.asarray(out)


FINGERTIP_SLACK = 1e-3
"""How far (a fraction of the radius) a fingertip ball may reach into the object and still count as clear:
at a gentle concave crease of a tessellated surface a ball beside the crease dips into the next face by
about this much (it touches both, with nearly the same normal)."""


def fingertip_clear(solid: Any, points: Any, normals: Any, radius: float,
                    slack: float = FINGERTIP_SLACK) -> Any:
    """Which fingertips fit: the ball of ``radius`` touching a contact from outside meets nothing else.

    The ball's centre is ``p - radius * n`` (``n`` the inward contact normal). It fits when the centre is
    at least ``radius (1 - slack)`` from every face (3D) or edge (2D) of ``solid``: the ball touches the
    surface at the contact and nowhere else reaches into the object. Clearance from sharp edges
    (:func:`edge_distance`) keeps a contact off a face's border; this keeps the fingertip out of what rises
    around it — the other wall of an acute concave edge, an overhang, the facing wall of a slot or a gap —
    where a real (or simulated) fingertip would press on a surface the certificate does not know.

    Parameters
    ----------
    solid : Mesh or Polygon
    points, normals : (k, d) float
        Contacts and their inward unit normals.
    radius : float
        Fingertip radius (0: every contact fits).
    slack : float
        Penetration accepted, as a fraction of the radius (rounding).

    Returns
    -------
    (k,) bool
    """
    P = np.asarray(points, dtype=np.float64)
    N = np.asarray(normals, dtype=np.float64)
    if radius <= 0 or len(P) == 0:
        return np.ones(len(P), dtype=bool)
    C = P - radius * N
    lim = radius * (1.0 - slack)
    if P.shape[1] == 2:
        V = np.asarray(solid.vertices, dtype=np.float64)
        A, B = V, np.roll(V, -1, axis=0)
        out = np.ones(len(C), dtype=bool)
        for lo in range(0, len(C), 512):
            c = C[lo:lo + 512]
            rows = np.repeat(np.arange(len(c)), len(A))
            d = _seg_dist(c[rows], np.tile(A, (len(c), 1)), np.tile(B, (len(c), 1))).reshape(len(c), len(A))
            out[lo:lo + 512] = d.min(axis=1) >= lim
        return out
    T = np.ascontiguousarray(solid._tri, dtype=np.float64)
    cen = T.mean(axis=1)
    circ = np.linalg.norm(T - cen[:, None], axis=-1).max(axis=1)
    C = np.ascontiguousarray(C)
    lim2 = lim * lim
    if len(C) * len(T) <= 200_000_000:
        # every face, culled by its bounding sphere (a compiled loop: ~1 ns a face)
        return np.asarray(_balls_clear(C, T, cen, circ, lim, lim2))
    # large meshes: faces much larger than the ball are few, each measured against every centre; the rest
    # are binned by centroid in a grid of cells as large as the ball's reach, and a centre looks at the 27
    # cells around its own
    big = circ > 4.0 * radius
    out = np.ones(len(C), dtype=bool)
    if big.any():
        b = np.flatnonzero(big)
        out &= _balls_clear(C, np.ascontiguousarray(T[b]), cen[b], circ[b], lim, lim2)
    small = np.flatnonzero(~big)
    if len(small):
        h = lim + float(circ[small].max())
        lo = np.minimum(cen[small].min(axis=0), C.min(axis=0)) - h
        cell = np.floor((cen[small] - lo) / h).astype(np.int64)
        dims = cell.max(axis=0) + 3
        key = cell[:, 0] + dims[0] * (cell[:, 1] + dims[1] * cell[:, 2])
        order = np.argsort(key, kind="stable")
        out &= _balls_clear_grid(C, T, cen, circ, lim, lim2, small[order], key[order], lo, h, dims)
    return out


@njit()
def _balls_clear_grid(C: FloatArray, T: FloatArray, cen: FloatArray, circ: FloatArray, lim: float,
                      lim2: float, faces: Any, keys: Any, lo: FloatArray, h: float,
                      dims: Any) -> Any:  # pragma: no cover
    """:func:`_balls_clear` over the faces binned in a grid (``keys`` sorted, ``faces`` in that order)."""
    n = C.shape[0]
    out = np.ones(n, dtype=np.bool_)
    for i in range(n):
        c0 = C[i, 0]
        c1 = C[i, 1]
        c2 = C[i, 2]
        gx = int(math.floor((c0 - lo[0]) / h))
        gy = int(math.floor((c1 - lo[1]) / h))
        gz = int(math.floor((c2 - lo[2]) / h))
        hit = False
        for dz in range(-1, 2):
            z = gz + dz
            if z < 0 or z >= dims[2] or hit:
                continue
            for dy in range(-1, 2):
                y = gy + dy
                if y < 0 or y >= dims[1] or hit:
                    continue
                for dx in range(-1, 2):
                    x = gx + dx
                    if x < 0 or x >= dims[0] or hit:
                        continue
                    k = x + dims[0] * (y + dims[1] * z)
                    q = np.searchsorted(keys, k)
                    while q < keys.shape[0] and keys[q] == k:
                        if _face_within(c0, c1, c2, T, cen, circ, faces[q], lim, lim2):
                            hit = True
                            break
                        q += 1
        out[i] = not hit
    return out


@njit()
def _balls_clear(C: FloatArray, T: FloatArray, cen: FloatArray, circ: FloatArray, lim: float,
                 lim2: float) -> Any:  # pragma: no cover
    """Per centre: no face of ``T`` nearer than ``lim`` (each culled by its bounding sphere first)."""
    n = C.shape[0]
    out = np.ones(n, dtype=np.bool_)
    for i in range(n):
        c0 = C[i, 0]
        c1 = C[i, 1]
        c2 = C[i, 2]
        for f in range(T.shape[0]):
            if _face_within(c0, c1, c2, T, cen, circ, f, lim, lim2):
                out[i] = False
                break
    return out


@njit()
def _face_within(c0: float, c1: float, c2: float, T: FloatArray, cen: FloatArray, circ: FloatArray, f: Any,
                 lim: float, lim2: float) -> bool:  # pragma: no cover
    """Face ``f`` is nearer than ``lim`` to the point (its bounding sphere tried first)."""
    x = c0 - cen[f, 0]
    y = c1 - cen[f, 1]
    z = c2 - cen[f, 2]
    reach = lim + circ[f]
    if x * x + y * y + z * z >= reach * reach:
        return False
    return bool(_point_triangle_d2(c0, c1, c2, T, f) < lim2)


def fingertip_obstacles(solid: Any, points: Any, normals: Any, radius: float,
                        slack: float = FINGERTIP_SLACK) -> FloatArray:
    """Where each fingertip that does not fit meets the object: the surface point nearest its ball's centre.

    ``(k, 3)``; NaN rows for fingertips that fit (:func:`fingertip_clear`). Meshes only.
    """
    P = np.asarray(points, dtype=np.float64)
    N = np.asarray(normals, dtype=np.float64)
    C = np.ascontiguousarray(P - radius * N)
    T = np.ascontiguousarray(solid._tri, dtype=np.float64)
    cen = T.mean(axis=1)
    circ = np.linalg.norm(T - cen[:, None], axis=-1).max(axis=1)
    lim = radius * (1.0 - slack)
    return np.asarray(_nearest_within(C, T, cen, circ, lim))


@njit()
def _nearest_within(C: FloatArray, T: FloatArray, cen: FloatArray, circ: FloatArray,
                    lim: float) -> FloatArray:  # pragma: no cover
    """Per centre, the nearest point of the faces nearer than ``lim`` (NaN when none is)."""
    n = C.shape[0]
    out = np.full((n, 3), np.nan)
    for i in range(n):
        best = lim * lim
        for f in range(T.shape[0]):
            x = C[i, 0] - cen[f, 0]
            y = C[i, 1] - cen[f, 1]
            z = C[i, 2] - cen[f, 2]
            reach = lim + circ[f]
            if x * x + y * y + z * z >= reach * reach:
                continue
            d2 = _point_triangle_d2(C[i, 0], C[i, 1], C[i, 2], T, f)
            if d2 < best:
                best = d2
                q = _point_triangle_closest(C[i, 0], C[i, 1], C[i, 2], T, f)
                out[i, 0] = q[0]
                out[i, 1] = q[1]
                out[i, 2] = q[2]
    return out


@njit()
def _point_triangle_closest(p0: float, p1: float, p2: float, T: FloatArray,
                            f: int) -> Any:  # pragma: no cover
    """The point of triangle ``T[f]`` nearest ``p``: ``a + s (b - a) + t (c - a)`` (:func:`_triangle_st`)."""
    s, t = _triangle_st(p0, p1, p2, T, f)
    return T[f, 0] + s * (T[f, 1] - T[f, 0]) + t * (T[f, 2] - T[f, 0])


@njit()
def _point_triangle_d2(p0: float, p1: float, p2: float, T: FloatArray, f: int) -> float:  # pragma: no cover
    """Squared distance from a point to triangle ``T[f]``."""
    s, t = _triangle_st(p0, p1, p2, T, f)
    x0 = p0 - T[f, 0, 0] - s * (T[f, 1, 0] - T[f, 0, 0]) - t * (T[f, 2, 0] - T[f, 0, 0])
    x1 = p1 - T[f, 0, 1] - s * (T[f, 1, 1] - T[f, 0, 1]) - t * (T[f, 2, 1] - T[f, 0, 1])
    x2 = p2 - T[f, 0, 2] - s * (T[f, 1, 2] - T[f, 0, 2]) - t * (T[f, 2, 2] - T[f, 0, 2])
    return x0 * x0 + x1 * x1 + x2 * x2


@njit()
def _triangle_st(p0: float, p1: float, p2: float, T: FloatArray,
                 f: int) -> tuple[float, float]:  # pragma: no cover
    """Where on triangle ``T[f] = (a, b, c)`` the point nearest ``p`` is.

    ``(s, t)``, the point being ``a + s (b - a) + t (c - a)`` (Ericson 2005, closest point on a triangle:
    its Voronoi regions).
    """
    a0 = T[f, 0, 0]
    a1 = T[f, 0, 1]
    a2 = T[f, 0, 2]
    ab0 = T[f, 1, 0] - a0
    ab1 = T[f, 1, 1] - a1
    ab2 = T[f, 1, 2] - a2
    ac0 = T[f, 2, 0] - a0
    ac1 = T[f, 2, 1] - a1
    ac2 = T[f, 2, 2] - a2
    ap0 = p0 - a0
    ap1 = p1 - a1
    ap2 = p2 - a2
    d1 = ab0 * ap0 + ab1 * ap1 + ab2 * ap2
    d2 = ac0 * ap0 + ac1 * ap1 + ac2 * ap2
    if d1 <= 0.0 and d2 <= 0.0:
        return 0.0, 0.0
    d3 = d1 - (ab0 * ab0 + ab1 * ab1 + ab2 * ab2)  # ab . (p - b)
    d4 = d2 - (ac0 * ab0 + ac1 * ab1 + ac2 * ab2)  # ac . (p - b)
    if d3 >= 0.0 and d4 <= d3:
        return 1.0, 0.0
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        return d1 / (d1 - d3), 0.0
    d5 = d1 - (ab0 * ac0 + ab1 * ac1 + ab2 * ac2)  # ab . (p - c)
    d6 = d2 - (ac0 * ac0 + ac1 * ac1 + ac2 * ac2)  # ac . (p - c)
    if d6 >= 0.0 and d5 <= d6:
        return 0.0, 1.0
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        return 0.0, d2 / (d2 - d6)
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return 1.0 - w, w
    den = va + vb + vc
    if den <= 0.0:  # a degenerate triangle: its nearest corner
        da = ap0 * ap0 + ap1 * ap1 + ap2 * ap2
        db = (ap0 - ab0) ** 2 + (ap1 - ab1) ** 2 + (ap2 - ab2) ** 2
        dc = (ap0 - ac0) ** 2 + (ap1 - ac1) ** 2 + (ap2 - ac2) ** 2
        if da <= db and da <= dc:
            return 0.0, 0.0
        return (1.0, 0.0) if db <= dc else (0.0, 1.0)
    return vb / den, vc / den


def point_triangle_distance(p: FloatArray, A: FloatArray, B: FloatArray, C: FloatArray) -> FloatArray:
    """Distance from ``p`` to each triangle (A, B, C), row by row (Ericson's closest-point regions)."""
    return np.asarray(np.linalg.norm(p - point_triangle_closest(p, A, B, C), axis=1))


def point_triangle_closest(p: FloatArray, A: FloatArray, B: FloatArray, C: FloatArray) -> FloatArray:
    """The point of each triangle (A, B, C) nearest ``p``, row by row.

    The interior projection when it falls inside the triangle, else the nearest of its edges' nearest points.
    """
    ab, ac, ap = B - A, C - A, p - A
    d1, d2 = np.einsum("ij,ij->i", ab, ap), np.einsum("ij,ij->i", ac, ap)
    bp = p - B
    d3, d4 = np.einsum("ij,ij->i", ab, bp), np.einsum("ij,ij->i", ac, bp)
    cp = p - C
    d5, d6 = np.einsum("ij,ij->i", ab, cp), np.einsum("ij,ij->i", ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    denom = va + vb + vc
    with np.errstate(divide="ignore", invalid="ignore"):
        v = vb / denom
        w = vc / denom
        q = A + v[:, None] * ab + w[:, None] * ac  # interior projection
    inside = (va >= 0) & (vb >= 0) & (vc >= 0) & (denom > 0)
    best = np.where(inside, np.linalg.norm(p - q, axis=1), np.inf)
    out = np.where(inside[:, None], q, 0.0)
    for P0, P1 in ((A, B), (B, C), (C, A)):
        e = P1 - P0
        t = np.clip(np.einsum("ij,ij->i", p - P0, e) / np.maximum(np.einsum("ij,ij->i", e, e), 1e-300), 0, 1)
        x = P0 + t[:, None] * e
        dx = np.linalg.norm(p - x, axis=1)
        closer = dx < best
        best = np.where(closer, dx, best)
        out = np.where(closer[:, None], x, out)
    return np.asarray(out)


def min_spacing(points: Any) -> float:
    """Smallest distance between two of the points (``inf`` for fewer than two)."""
    P = np.asarray(points, dtype=np.float64)
    if len(P) < 2:
        return math.inf
    d = np.linalg.norm(P[:, None, :] - P[None, :, :], axis=-1)
    d[np.diag_indices(len(P))] = np.inf
    return float(d.min())


def shrink_triangles(mesh: Any, clearance: float, angle: float = math.radians(20.0)
                     ) -> tuple[FloatArray, FloatArray]:
    """Each triangle of a mesh drawn toward its centroid until all of it clears the sharp edges.

    The factor ``s`` of the homothety about the centroid ``c`` is exact for the triangle's own sharp edges
    (the distance to an edge's line grows linearly toward ``c``: ``s <= 1 - clearance / d_e(c)``) and uses
    the 1-Lipschitz bound for every other sharp edge (``s <= (d(c) - clearance) / R``, ``R`` the largest
    distance from ``c`` to a vertex). So every point of the shrunk triangle is at least ``clearance`` from
    every sharp edge.

    Parameters
    ----------
    mesh : Mesh
    clearance : float
    angle : float
        Sharpness threshold (radians).

    Returns
    -------
    triangles : (m, 3, 3) float
        The shrunk triangles (unchanged where ``s = 1``).
    factor : (m,) float
        ``s`` per triangle; ``<= 0`` where the triangle cannot hold a contact at all.
    """
    T = mesh._tri
    c = T.mean(axis=1)
    m = len(T)
    pairs = _sharp_pairs(mesh, angle)
    if clearance <= 0 or len(pairs) == 0:
        return T.copy(), np.ones(m)
    nv = len(mesh.vertices)
    keys = pairs[:, 0].astype(np.int64) * nv + pairs[:, 1]
    order = np.argsort(keys)
    keys = keys[order]
    F = mesh.faces
    tri_e = np.stack([F, np.roll(F, -1, axis=1)], axis=-1)  # (m, 3, 2): edge j from vertex j to j + 1
    tk = np.sort(tri_e, axis=-1)
    tk = tk[..., 0].astype(np.int64) * nv + tk[..., 1]
    pos = np.clip(np.searchsorted(keys, tk), 0, len(keys) - 1)
    own = keys[pos] == tk
    sidx = np.where(own, order[pos], -1)  # index into the sharp edge list, or -1
    S = np.ascontiguousarray(mesh.vertices[pairs], dtype=np.float64)
    d_other = np.asarray(_segment_distance(np.ascontiguousarray(c), S, np.ascontiguousarray(sidx)))
    R = np.linalg.norm(T - c[:, None], axis=-1).max(axis=1)
    s = np.minimum(1.0, (d_other - clearance) / R)
    # own sharp edges: distance from c to the edge's line
    a = T
    b = np.roll(T, -1, axis=1)
    e = b - a
    w = c[:, None] - a
    proj = np.einsum("mjk,mjk->mj", w, e) / np.einsum("mjk,mjk->mj", e, e)
    d_line = np.linalg.norm(w - proj[..., None] * e, axis=-1)
    s_own = np.where(own, 1.0 - clearance / d_line, 1.0).min(axis=1)
    s = np.minimum(s, s_own)
    Ts = c[:, None] + np.clip(s, 0.0, 1.0)[:, None, None] * (T - c[:, None])
    return Ts, s
