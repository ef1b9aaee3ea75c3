r"""Antipodal pairs and concurrent-normal grasps of smooth closed curves.

Hong, Lafferriere, Mishra, Tan (1990), sections 4-6.

**Double normals.** The critical points of ``f(s1, s2) = |g(s1) - g(s2)|^2`` off the diagonal are exactly the
chords perpendicular to the curve at both ends:

.. math::

    F(s_1, s_2) = \big((g_1 - g_2) \cdot g_1',\ (g_2 - g_1) \cdot g_2'\big) = 0 .

They are found on a coarse grid (cells where both components change sign) and polished by Newton's method on
``F`` to ``1e-10`` in the parameter; the Hessian of ``f``,

.. math::

    f_{11} = 2(|g_1'|^2 + (g_1 - g_2) \cdot g_1''),\quad f_{22} = 2(|g_2'|^2 - (g_1 - g_2) \cdot g_2''),\quad
    f_{12} = -2\, g_1' \cdot g_2',

classifies them as maxima, saddles or minima. A pair is *antipodal* when each inward normal points at the
other point. The global maximum (the diameter) is always antipodal; on convex curves the mountain-pass
saddle is a second antipodal pair (the ellipse's minor axis). A two-finger grasp at an antipodal pair is
planar force closure for any ``mu > 0``.

**Concurrent normals.** Maximising ``sum_{i<j} psi(|P_i - P_j|)``, ``psi(x) = x^a`` with ``0 < a <= 1``, over
three boundary points gives a triple whose inward normals meet at
``P = (a12 a13 P1 + a12 a23 P2 + a13 a23 P3) / Lambda`` with ``a_ij = psi'(d_ij) / d_ij`` and ``Lambda`` the
sum of the three products, strictly inside the triangle: a three-finger grasp in force closure for any
``mu > 0``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from .._typing import BoolArray, FloatArray, IntArray
from ..closure import force_closure
from ..errors import InvalidInputError
from ..objects.smooth import Curve

__all__ = [
    "AntipodalPair",
    "ConcurrentGrasp",
    "EdgePairs",
    "SurfacePair",
    "antipodal_edge_pairs",
    "concurrent_grasp",
    "double_normals",
    "four_finger_grasp",
    "surface_double_normals",
]


@dataclass(frozen=True)
class AntipodalPair:
    """A double normal of a curve: a critical point of the squared distance.

    Attributes
    ----------
    params : (2,) float
    points, normals : (2, 2) float
        The two points and their inward unit normals.
    kind : {"max", "saddle", "min", "degenerate"}
        ``degenerate``: the Hessian of ``f`` is singular there (a flat spot, or the circle's family).
    distance : float
    antipodal : bool
        Each inward normal points at the other point.
    closure : bool or None
        Two-finger planar force closure with ``mu`` (antipodal pairs only).
    """

    params: FloatArray
    points: FloatArray
    normals: FloatArray
    kind: str
    distance: float
    antipodal: bool
    closure: bool | None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"points": self.points.tolist(), "normals": self.normals.tolist(),
                "params": self.params.tolist(), "kind": self.kind, "distance": self.distance,
                "antipodal": self.antipodal, "force_closure": self.closure}


def _curve(obj: Any) -> Curve:
    from ..objects import load

    if isinstance(obj, str):
        obj = load(obj)
    if not isinstance(obj, Curve):
        raise InvalidInputError(
            f"double normals need a smooth closed curve (ellipse, superellipse, Fourier, spline), got "
            f"{type(obj).__name__}; polygons and meshes have antipodal face pairs instead"
        )
    return obj


def _F(c: Curve, t1: FloatArray, t2: FloatArray) -> tuple[FloatArray, ...]:
    p1, d1, e1 = c.derivatives(t1)
    p2, d2, e2 = c.derivatives(t2)
    r = p1 - p2
    F1 = np.sum(r * d1, -1)
    F2 = -np.sum(r * d2, -1)
    J11 = np.sum(d1 * d1, -1) + np.sum(r * e1, -1)
    J12 = -np.sum(d1 * d2, -1)
    J22 = np.sum(d2 * d2, -1) - np.sum(r * e2, -1)
    return F1, F2, J11, J12, J22, r


def double_normals(
    curve: Any, *, mu: float = 0.1, grid: int = 256, tol: float = 1e-10
) -> list[AntipodalPair]:
    """All double normals of a smooth closed curve, classified, maxima first.

    Parameters
    ----------
    curve : Curve or str
    mu : float
        Friction coefficient of the two-finger closure check of antipodal pairs (any ``mu > 0`` works).
    grid : int
        Parameter grid per axis for the seeds.
    tol : float
        Newton stops when the step is below ``tol`` times the period.

    Returns
    -------
    list of AntipodalPair
        Sorted: maxima, saddles, minima; by distance within each. For a circle (every diameter is a double
        normal) one representative of the degenerate family is returned with ``kind="degenerate"``.
    """
    c = _curve(curve)
    T = c.period
    if c.exceptional:
        t = np.array([0.0, T / 2])
        return [_pair(c, t, "degenerate", mu)]
    s = np.linspace(0, T, grid, endpoint=False)
    A, B = np.meshgrid(s, s, indexing="ij")
    F1, F2, *_ = _F(c, A, B)
    # cells where both components change sign (including the wrap-around)
    def changes(G: FloatArray) -> BoolArray:
        Gr = np.roll(G, -1, 0)
        Gc = np.roll(G, -1, 1)
        Gd = np.roll(Gr, -1, 1)
        mn = np.minimum(np.minimum(G, Gr), np.minimum(Gc, Gd))
        mx = np.maximum(np.maximum(G, Gr), np.maximum(Gc, Gd))
        out: BoolArray = (mn <= 0) & (mx >= 0)
        return out

    h = T / grid
    cand = np.argwhere(changes(F1) & changes(F2))
    t1 = s[cand[:, 0]] + h / 2
    t2 = s[cand[:, 1]] + h / 2
    # off the diagonal only
    gap = np.abs(((t1 - t2) + T / 2) % T - T / 2)
    keep = gap > 2 * h
    t1, t2 = t1[keep], t2[keep]
    # degenerate (flat-spot) double normals make Newton converge only linearly: allow many steps
    for _ in range(300):
        f1, f2, j11, j12, j22, _r = _F(c, t1, t2)
        det = j11 * j22 - j12 * j12
        ok = np.abs(det) > 1e-300
        d1 = np.where(ok, (j22 * f1 - j12 * f2) / np.where(ok, det, 1), 0)
        d2 = np.where(ok, (-j12 * f1 + j11 * f2) / np.where(ok, det, 1), 0)
        step = np.maximum(np.abs(d1), np.abs(d2))
        lim = np.minimum(1.0, 2 * h / np.maximum(step, 1e-300))
        t1 = t1 - lim * d1
        t2 = t2 - lim * d2
        if np.all(step < tol * T):
            break
    f1, f2, j11, j12, j22, _r = _F(c, t1, t2)
    scale = float(np.max(np.abs(c.speed(s)))) * c.largest_radius
    conv = (np.abs(f1) < 1e-9 * scale) & (np.abs(f2) < 1e-9 * scale)
    t1, t2 = np.mod(t1[conv], T), np.mod(t2[conv], T)
    gap = np.abs(((t1 - t2) + T / 2) % T - T / 2)
    t1, t2 = t1[gap > 1e-6 * T], t2[gap > 1e-6 * T]
    # unordered pairs, deduplicated by their points (at a flat spot Newton converges only linearly, so
    # parameters of one pair can differ by more than the points do)
    lo, hi = np.minimum(t1, t2), np.maximum(t1, t2)
    size = c.largest_radius
    pairs: list[tuple[float, float]] = []
    kept: list[FloatArray] = []
    for a, b in sorted(zip(lo.tolist(), hi.tolist(), strict=True)):
        q = c.point(np.array([a, b]))
        if not any(min(np.abs(q - k).max(), np.abs(q[::-1] - k).max()) < 1e-5 * size for k in kept):
            pairs.append((a, b))
            kept.append(q)
    out = []
    for a, b in pairs:
        f1, f2, j11, j12, j22, _r = _F(c, np.array(a), np.array(b))
        ev = np.linalg.eigvalsh(np.array([[j11, j12], [j12, j22]]) * 2)
        if np.abs(ev).min() < 1e-6 * np.abs(ev).max():
            kind = "degenerate"  # a zero eigenvalue: higher-order terms decide (e.g. at a flat spot)
        else:
            kind = "max" if ev.max() < 0 else "min" if ev.min() > 0 else "saddle"
        out.append(_pair(c, np.array([a, b]), kind, mu))
    order = {"max": 0, "saddle": 1, "min": 2, "degenerate": 3}
    out.sort(key=lambda p: (order[p.kind], -p.distance))
    return out


def _pair(c: Curve, t: FloatArray, kind: str, mu: float) -> AntipodalPair:
    p = c.point(t)
    n = c.normal(t)
    chord = p[1] - p[0]
    dist = float(np.linalg.norm(chord))
    anti = bool(n[0] @ chord > 0 and n[1] @ (-chord) > 0)
    closure = None
    if anti and mu > 0:
        closure = bool(force_closure(p, n, mu=mu).closure)
    return AntipodalPair(t, p, n, kind, dist, anti, closure)


@dataclass(frozen=True)
class ConcurrentGrasp:
    """Three boundary points whose inward normals meet at one point inside their triangle.

    Attributes
    ----------
    params : (3,) float
    points, normals : (3, 2) float
    concurrency : (2,) float
        The closed-form meeting point ``P``.
    alpha : float
        The exponent ``a`` of ``psi(x) = x^a``.
    normal_miss : float
        Largest distance from ``P`` to the three normal lines (0 at an exact critical point).
    inside : bool
        ``P`` strictly inside the triangle.
    closure : bool
        Three-finger planar force closure with ``mu``.
    """

    params: FloatArray
    points: FloatArray
    normals: FloatArray
    concurrency: FloatArray
    alpha: float
    normal_miss: float
    inside: bool
    closure: bool

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"points": self.points.tolist(), "normals": self.normals.tolist(),
                "concurrency": self.concurrency.tolist(), "alpha": self.alpha, "params": self.params.tolist(),
                "normal_miss": self.normal_miss, "inside": self.inside, "force_closure": self.closure}


def concurrent_grasp(curve: Any, alpha: float = 1.0, *, mu: float = 0.01, starts: int = 12,
                     seed: int = 0) -> ConcurrentGrasp:
    """The concurrent-normal three-finger grasp maximising ``sum psi(|P_i - P_j|)``, ``psi = x^alpha``.

    Parameters
    ----------
    curve : Curve or str
    alpha : float
        ``0 < alpha <= 1``.
    mu : float
        Friction of the closure check (small: the grasp needs only an arbitrarily small friction).
    starts : int
        Multistart count (equally spaced triples, randomly rotated).
    seed : int

    Returns
    -------
    ConcurrentGrasp

    Raises
    ------
    InvalidInputError
        ``alpha`` outside ``(0, 1]`` or a non-curve.
    """
    from scipy.optimize import minimize

    c = _curve(curve)
    if not 0 < alpha <= 1:
        raise InvalidInputError(f"alpha must lie in (0, 1], got {alpha!r}")
    T = c.period
    rng = np.random.default_rng(seed)

    def objective(t: FloatArray) -> tuple[float, FloatArray]:
        p, d1, _ = c.derivatives(t)
        val = 0.0
        grad = np.zeros(3)
        for i, j in ((0, 1), (0, 2), (1, 2)):
            r = p[i] - p[j]
            dist = max(float(np.linalg.norm(r)), 1e-300)
            val += dist**alpha
            g = alpha * dist ** (alpha - 2) * r  # d psi / d p_i
            grad[i] += g @ d1[i]
            grad[j] -= g @ d1[j]
        return -val, -grad

    best = None
    s0 = np.array([0.0, 1 / 3, 2 / 3])
    for k in range(starts):
        x0 = c.parameter_at((s0 + rng.uniform()) * c.arc_length) if k else c.parameter_at(s0 * c.arc_length)
        res = minimize(objective, x0, jac=True, method="BFGS", options={"gtol": 1e-12, "maxiter": 500})
        if best is None or res.fun < best.fun:
            best = res
    if best is None:  # pragma: no cover - starts >= 1
        raise InvalidInputError("starts must be at least 1")
    t = np.mod(best.x, T)
    p = c.point(t)
    n = c.normal(t)
    d = {(i, j): float(np.linalg.norm(p[i] - p[j])) for i, j in ((0, 1), (0, 2), (1, 2))}
    a = {k: alpha * v ** (alpha - 1) / v for k, v in d.items()}
    lam = a[0, 1] * a[0, 2] + a[0, 1] * a[1, 2] + a[0, 2] * a[1, 2]
    P = (a[0, 1] * a[0, 2] * p[0] + a[0, 1] * a[1, 2] * p[1] + a[0, 2] * a[1, 2] * p[2]) / lam
    miss = max(abs(float((P - p[i])[0] * n[i][1] - (P - p[i])[1] * n[i][0])) for i in range(3))
    # inside the triangle: barycentric coordinates all positive
    M = np.array([[p[0][0], p[1][0], p[2][0]], [p[0][1], p[1][1], p[2][1]], [1.0, 1.0, 1.0]])
    bary = np.linalg.solve(M, np.array([P[0], P[1], 1.0]))
    inside = bool(np.all(bary > 0))
    closure = bool(force_closure(p, n, mu=mu).closure)
    return ConcurrentGrasp(t, p, n, P, float(alpha), miss, inside, closure)


# ----------------------------------------------------------------------------- polygons: edge pairs


@njit(cache=True)
def _wrap(x: float) -> float:  # pragma: no cover - numba
    """Angle to (-pi, pi]."""
    while x > np.pi:
        x -= 2 * np.pi
    while x <= -np.pi:
        x += 2 * np.pi
    return x


@njit(cache=True)
def _edge_pairs(V: FloatArray, phi: FloatArray, order: IntArray, sphi: FloatArray, theta: float,
                cap: int) -> tuple[IntArray, IntArray, FloatArray, FloatArray, int]:  # pragma: no cover
    """All edge pairs (i < j) with a chord inside both friction cones; margin and best chord angle."""
    n = V.shape[0]
    oi = np.empty(cap, dtype=np.int64)
    oj = np.empty(cap, dtype=np.int64)
    om = np.empty(cap)
    oa = np.empty(cap)
    k = 0
    total = 0
    for i in range(n):
        a0x, a0y = V[i, 0], V[i, 1]
        a1x, a1y = V[(i + 1) % n, 0], V[(i + 1) % n, 1]
        # partners' normals within 2 theta of -n_i: a window of the sorted normal angles
        target = _wrap(phi[i] + np.pi)
        lo = target - 2 * theta
        for shift in (-2 * np.pi, 0.0, 2 * np.pi):
            left = np.searchsorted(sphi, lo + shift)
            right = np.searchsorted(sphi, lo + 4 * theta + shift)
            for q in range(left, right):
                j = order[q]
                if j <= i or j == (i + 1) % n or i == (j + 1) % n:
                    continue
                b0x, b0y = V[j, 0], V[j, 1]
                b1x, b1y = V[(j + 1) % n, 0], V[(j + 1) % n, 1]
                # chord directions q - p over the parallelogram e_j - e_i: an angular interval
                # around its centre direction (0 is outside it: non-adjacent edges of a simple polygon)
                cx = 0.5 * (b0x + b1x - a0x - a1x)
                cy = 0.5 * (b0y + b1y - a0y - a1y)
                c_ang = np.arctan2(cy, cx)
                amin, amax = 0.0, 0.0
                for (ux, uy) in ((b0x - a0x, b0y - a0y), (b0x - a1x, b0y - a1y),
                                 (b1x - a0x, b1y - a0y), (b1x - a1x, b1y - a1y)):
                    d = _wrap(np.arctan2(uy, ux) - c_ang)
                    amin = min(amin, d)
                    amax = max(amax, d)
                # best direction: bisector of n_i and -n_j, clamped into the achievable interval
                ni = phi[i]
                nj = _wrap(phi[j] + np.pi)
                bis = ni + 0.5 * _wrap(nj - ni)
                rel = _wrap(bis - c_ang)
                rel = min(max(rel, amin), amax)
                best = c_ang + rel
                dev = max(abs(_wrap(best - ni)), abs(_wrap(best - nj)))
                margin = theta - dev
                if margin > 0:
                    total += 1
                    if k < cap:
                        oi[k] = i
                        oj[k] = j
                        om[k] = margin
                        oa[k] = best
                        k += 1
    return oi[:k], oj[:k], om[:k], oa[:k], total


@dataclass(frozen=True)
class EdgePairs:
    """Antipodal edge pairs of a polygon within a friction angle, best first.

    Attributes
    ----------
    edges : (m, 2) int
    margin : (m,) float
        ``theta - max(angle(d, n_i), angle(-d, n_j))`` at the best chord direction ``d`` (radians, > 0).
    points : (m, 2, 2) float
        A representative chord per pair (the middle of the chords in the best direction).
    normals : (m, 2, 2) float
    mu : float
    total : int
        How many qualifying pairs exist (more than ``len(self)`` when ``cap`` or ``top`` cut the list).
    """

    edges: Any
    margin: FloatArray
    points: FloatArray
    normals: FloatArray
    mu: float
    total: int = 0

    def __len__(self) -> int:
        return int(len(self.margin))


def antipodal_edge_pairs(polygon: Any, mu: float, *, top: int | None = None,
                         cap: int = 20_000_000) -> EdgePairs:
    """Exact antipodal edge pairs of a polygon: pairs with a chord inside both friction cones.

    An edge pair qualifies iff some chord ``q - p`` (``p`` on edge i, ``q`` on edge j) makes an angle below
    ``theta = atan(mu)`` with the inward normal at ``p`` and with the reversed inward normal at ``q``:
    exactly the two-finger planar force-closure condition. Chord directions of an edge pair form an angular
    interval (the directions of the parallelogram ``e_j - e_i``), so the test is exact; candidates come
    from a window of the sorted normal angles (normals within ``2 theta`` of opposite), so the work is
    about ``n * (partners per edge)``, not ``n^2``.

    Parameters
    ----------
    polygon : Polygon or str
    mu : float
        ``> 0``.
    top : int, optional
        Keep only the best ``top`` pairs.
    cap : int
        Most pairs stored (all are counted in ``total``); the stored ones are the first found, not the best,
        when the cap bites.

    Returns
    -------
    EdgePairs
    """
    from ..objects import load
    from ..objects.polygon import Polygon

    poly = load(polygon) if isinstance(polygon, str) else polygon
    if not isinstance(poly, Polygon):
        raise InvalidInputError(f"antipodal edge pairs need a polygon, got {type(poly).__name__}")
    if not mu > 0:
        raise InvalidInputError(f"antipodal pairs within a friction angle need mu > 0, got {mu!r}")
    theta = float(np.arctan(mu))
    n = poly.inward_normals
    phi = np.arctan2(n[:, 1], n[:, 0])
    order = np.argsort(phi)
    oi, oj, om, oa, total = _edge_pairs(np.ascontiguousarray(poly.vertices), phi, order.astype(np.int64),
                                    np.ascontiguousarray(phi[order]), theta, cap)
    rank = np.argsort(-om, kind="stable")
    if top is not None:
        rank = rank[:top]
    oi, oj, om, oa = oi[rank], oj[rank], om[rank], oa[rank]
    pts = _chords(poly.edges[oi], poly.edges[oj], oa)
    nrm = np.stack([n[oi], n[oj]], axis=1)
    return EdgePairs(np.stack([oi, oj], axis=1), om, pts, nrm, float(mu), int(total))


def _chords(ea: FloatArray, eb: FloatArray, ang: FloatArray) -> FloatArray:
    """Middle chords of directions ``ang`` between edges ``ea`` and ``eb`` (each (m, 2, 2)), vectorised."""
    u = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    w = np.stack([-u[:, 1], u[:, 0]], axis=-1)
    # offsets along w must agree on both edges: the common range of offsets, and its middle
    pa = np.einsum("mkd,md->mk", ea, w)
    pb = np.einsum("mkd,md->mk", eb, w)
    lo = np.maximum(pa.min(axis=1), pb.min(axis=1))
    hi = np.minimum(pa.max(axis=1), pb.max(axis=1))
    c = 0.5 * (lo + hi)

    def at(e: FloatArray, pe: FloatArray) -> FloatArray:
        d = pe[:, 1] - pe[:, 0]
        safe = np.abs(d) > 1e-15
        s_ = np.where(safe, (c - pe[:, 0]) / np.where(safe, d, 1.0), 0.5)
        s_ = np.clip(s_, 0.0, 1.0)
        return np.asarray(e[:, 0] + s_[:, None] * (e[:, 1] - e[:, 0]))

    return np.stack([at(ea, pa), at(eb, pb)], axis=1)


# ------------------------------------------------------------------ centrally symmetric smooth surfaces


@dataclass(frozen=True)
class SurfacePair:
    """A double normal ``(p, -p)`` of a centrally symmetric convex surface.

    Attributes
    ----------
    points, normals : (2, 3) float
    kind : {"max", "saddle", "min", "degenerate"}
        Type of the critical point of the radial function ``|p|`` (``max`` is the diameter).
    distance : float
    """

    points: FloatArray
    normals: FloatArray
    kind: str
    distance: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"points": self.points.tolist(), "normals": self.normals.tolist(), "kind": self.kind,
                "distance": self.distance, "antipodal": True}


def _radial_function(surface: Any) -> Any:
    from ..objects.smooth import Ellipsoid, Superquadric

    if isinstance(surface, Superquadric):
        return lambda d: surface._implicit(d) ** (-surface.e1 / 2)
    if isinstance(surface, Ellipsoid):
        inv = 1.0 / np.array([surface.a, surface.b, surface.c])
        return lambda d: 1.0 / np.linalg.norm(d * inv, axis=-1)
    raise InvalidInputError(
        "surface double normals are implemented for ellipsoids and superquadrics, got "
        f"{type(surface).__name__}"
    )


def surface_double_normals(surface: Any, *, starts: int = 200, tol: float = 1e-10) -> list[SurfacePair]:
    r"""Double normals of a centrally symmetric convex surface (ellipsoid, superquadric).

    For such a surface the pair ``(p, -p)`` is antipodal iff the inward normal at ``p`` is radial, i.e. iff
    the direction ``d`` of ``p`` is a critical point of the radial function ``r(d) = |p(d)|`` on the sphere
    (and the critical points of the width ``2 h(u)`` are the same chords). Critical points are found by
    Newton's method in tangent-plane coordinates from ``starts`` Fibonacci-sphere directions, deduplicated
    up to ``d -> -d`` and classified by the Hessian. The maximum is the diameter; two non-collinear pairs
    give a four-finger grasp in force closure for any ``mu > 0``.

    Parameters
    ----------
    surface : Ellipsoid, Superquadric or str
    starts : int
    tol : float
        Newton stops when the tangent step is below ``tol``.

    Returns
    -------
    list of SurfacePair
        Maxima first, then saddles, then minima, by distance. A sphere (every diameter) returns one
        representative with ``kind="degenerate"``.
    """
    from ..objects import load

    s = load(surface) if isinstance(surface, str) else surface
    rf = _radial_function(s)
    if s.exceptional and getattr(s, "a", None) == getattr(s, "b", None) == getattr(s, "c", None):
        d = np.array([1.0, 0.0, 0.0])
        p = rf(d) * d
        return [SurfacePair(np.stack([p, -p]), np.stack([-d, d]), "degenerate", 2 * float(rf(d)))]
    k = np.arange(starts) + 0.5
    z = 1 - 2 * k / starts
    ang = np.pi * (1 + 5**0.5) * k
    D = np.stack([np.sqrt(1 - z * z) * np.cos(ang), np.sqrt(1 - z * z) * np.sin(ang), z], -1)
    h = 1e-4
    found: list[tuple[FloatArray, str]] = []
    for d in D:
        for _ in range(60):
            e1 = np.cross(d, [1.0, 0, 0] if abs(d[0]) < 0.9 else [0, 1.0, 0])
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(d, e1)

            def f(x: float, y: float, d: FloatArray = d, e1: FloatArray = e1, e2: FloatArray = e2) -> float:
                q = d + x * e1 + y * e2
                return float(rf(q / np.linalg.norm(q)))

            f0 = f(0, 0)
            gx = (f(h, 0) - f(-h, 0)) / (2 * h)
            gy = (f(0, h) - f(0, -h)) / (2 * h)
            hxx = (f(h, 0) - 2 * f0 + f(-h, 0)) / h**2
            hyy = (f(0, h) - 2 * f0 + f(0, -h)) / h**2
            hxy = (f(h, h) - f(h, -h) - f(-h, h) + f(-h, -h)) / (4 * h * h)
            H = np.array([[hxx, hxy], [hxy, hyy]])
            try:
                step = -np.linalg.solve(H, [gx, gy])
            except np.linalg.LinAlgError:
                break
            nrm = float(np.linalg.norm(step))
            if nrm > 0.2:
                step *= 0.2 / nrm
            d = d + step[0] * e1 + step[1] * e2
            d /= np.linalg.norm(d)
            if nrm < tol:
                break
        g = np.hypot(gx, gy)
        if g > 1e-6 * f0:
            continue
        ev = np.linalg.eigvalsh(H)
        kind = "degenerate" if np.abs(ev).min() < 1e-6 * max(np.abs(ev).max(), 1e-300) else (
            "max" if ev.max() < 0 else "min" if ev.min() > 0 else "saddle")
        if not any(min(np.linalg.norm(d - q), np.linalg.norm(d + q)) < 1e-5 for q, _ in found):
            found.append((d, kind))
    out = []
    for d, kind in found:
        p = float(rf(d)) * d
        n_in = _inward_normal(s, p)
        out.append(SurfacePair(np.stack([p, -p]), np.stack([n_in, -n_in]), kind,
                               2 * float(np.linalg.norm(p))))
    order = {"max": 0, "saddle": 1, "min": 2, "degenerate": 3}
    out.sort(key=lambda q: (order[q.kind], -q.distance))
    return out


def _inward_normal(s: Any, p: FloatArray) -> FloatArray:
    from ..objects.smooth import Superquadric

    if isinstance(s, Superquadric):
        return np.asarray(s.normal_at(p[None])[0])
    g = p / np.array([s.a, s.b, s.c]) ** 2
    return np.asarray(-g / np.linalg.norm(g))


def four_finger_grasp(surface: Any, *, mu: float = 0.1) -> tuple[FloatArray, FloatArray, bool]:
    """Two disjoint antipodal pairs (the diameter and the next non-collinear one): 4-finger 3D closure.

    Returns
    -------
    points, normals : (4, 3) float
    closure : bool
        The foundation's verdict at ``mu``.
    """
    pairs = surface_double_normals(surface)
    if len(pairs) < 2:
        raise InvalidInputError("fewer than two double normals: no four-finger antipodal grasp")
    first = pairs[0]
    u = first.points[0] / np.linalg.norm(first.points[0])
    second = next((q for q in pairs[1:]
                   if abs(u @ (q.points[0] / np.linalg.norm(q.points[0]))) < 1 - 1e-6), None)
    if second is None:
        raise InvalidInputError("all double normals are collinear: no four-finger antipodal grasp")
    pts = np.concatenate([first.points, second.points])
    nrm = np.concatenate([first.normals, second.normals])
    return pts, nrm, bool(force_closure(pts, nrm, mu=mu).closure)
