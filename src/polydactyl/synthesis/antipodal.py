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

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._jit import njit
from .._typing import BoolArray, FloatArray, IntArray
from .._validate import integer, make_rng, real_scalar
from ..closure import force_closure
from ..errors import InvalidInputError
from ..objects.smooth import Curve

__all__ = [
    "AntipodalPair",
    "ConcurrentGrasp",
    "EdgePairs",
    "FacePairs",
    "SurfacePair",
    "ThreeFingerGrasp",
    "antipodal_edge_pairs",
    "antipodal_face_pairs",
    "concurrent_grasp",
    "double_normals",
    "face_pair_witness",
    "four_finger_grasp",
    "surface_double_normals",
    "three_finger_grasp",
]

# Bounds on the random or Fibonacci starts of the smooth searches: each call stays within about 10 s on one
# core (measured per start on an ellipse and an ellipsoid), so hostile counts are refused, not run.
MAX_STARTS_CURVE = 1_000
MAX_STARTS_SURFACE = 500
MAX_STARTS_DOUBLE_NORMALS = 4_000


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
    note : str
        Set for a degenerate family (the circle: infinitely many pairs, this one a representative).
    """

    params: FloatArray
    points: FloatArray
    normals: FloatArray
    kind: str
    distance: float
    antipodal: bool
    closure: bool | None
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        d = {"points": self.points.tolist(), "normals": self.normals.tolist(),
             "params": self.params.tolist(), "kind": self.kind, "distance": self.distance,
             "antipodal": self.antipodal, "force_closure": self.closure}
        if self.note:
            d["note"] = self.note
        return d


def _curve(obj: Any) -> Curve:
    from ..objects import load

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
    mu = real_scalar(mu, "mu", lo=0.0)
    tol = real_scalar(tol, "tol", lo=0.0, hi=1e-2, lo_open=True)
    if isinstance(grid, bool) or not isinstance(grid, (int, np.integer)) or not 8 <= grid <= 4096:
        # grid=10**9 asked for a 10^18-point seed grid (MemoryError)
        raise InvalidInputError(f"grid must be an integer in [8, 4096] (grid^2 seed points), got {grid!r}")
    c = _curve(curve)
    T = c.period
    if c.exceptional:
        t = np.array([0.0, T / 2])
        import dataclasses

        return [dataclasses.replace(
            _pair(c, t, "degenerate", mu),
            note="every diameter is a double normal (infinitely many antipodal pairs); this is one "
                 "representative",
        )]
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
    s1, s2 = t1.copy(), t2.copy()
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
    # seeds where Newton failed - a Jacobian singular at the root itself, as at the flat points of a
    # superellipse with 2 < n < 3, sends it off - get a trust-region least-squares solve from the seed
    moved = np.maximum(np.abs(((t1 - s1) + T / 2) % T - T / 2), np.abs(((t2 - s2) + T / 2) % T - T / 2))
    retry = ~conv | (moved > 3 * h)  # failed, or went to some other root (found from its own seeds too)
    extra1: list[float] = []
    extra2: list[float] = []
    if np.any(retry):
        from scipy.optimize import least_squares

        for k in np.flatnonzero(retry):
            def res(x: FloatArray) -> FloatArray:
                g1, g2, *_ = _F(c, np.array(x[0]), np.array(x[1]))
                return np.array([float(g1), float(g2)]) / scale

            def jac(x: FloatArray) -> FloatArray:
                _, _, a11, a12, a22, _ = _F(c, np.array(x[0]), np.array(x[1]))
                return np.array([[float(a11), float(a12)], [float(a12), float(a22)]]) / scale

            sol = least_squares(res, np.array([s1[k], s2[k]]), jac=jac, method="trf", xtol=1e-15,
                                ftol=1e-15, gtol=1e-15, max_nfev=200,
                                bounds=([s1[k] - 2 * h, s2[k] - 2 * h], [s1[k] + 2 * h, s2[k] + 2 * h]))
            if np.max(np.abs(sol.fun)) < 1e-9:
                if conv[k]:
                    extra1.append(float(sol.x[0]))
                    extra2.append(float(sol.x[1]))
                else:
                    t1[k], t2[k] = sol.x
                    conv[k] = True
    # symmetric curves: the axis chords are double normals by symmetry; add them exactly (at the flat
    # points of superellipses with 2 < n < 3 seeds are drawn to the nearby off-axis pairs instead)
    from ..objects.smooth import Ellipse, Superellipse

    if isinstance(c, (Ellipse, Superellipse)):
        for a0, b0 in ((0.0, 0.5), (0.25, 0.75)):
            g1, g2, *_ = _F(c, np.array(a0 * T), np.array(b0 * T))
            if abs(float(g1)) < 1e-9 * scale and abs(float(g2)) < 1e-9 * scale:
                extra1.append(a0 * T)
                extra2.append(b0 * T)
    t1 = np.mod(np.concatenate([t1[conv], extra1]), T)
    t2 = np.mod(np.concatenate([t2[conv], extra2]), T)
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
    alpha = real_scalar(alpha, "alpha", lo=0.0, hi=1.0, lo_open=True)
    mu = real_scalar(mu, "mu", lo=0.0)
    from scipy.optimize import minimize

    c = _curve(curve)
    if not 0 < alpha <= 1:
        raise InvalidInputError(f"alpha must lie in (0, 1], got {alpha!r}")
    T = c.period
    rng = make_rng(seed)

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
    starts = integer(starts, "starts", lo=1, hi=MAX_STARTS_CURVE)  # about 9 ms each: bounded work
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


@njit()
def _wrap(x: float) -> float:  # pragma: no cover - numba
    """Angle to (-pi, pi]."""
    while x > np.pi:
        x -= 2 * np.pi
    while x <= -np.pi:
        x += 2 * np.pi
    return x


@njit()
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
    mu = real_scalar(mu, "mu", lo=0.0)
    if top is not None:
        top = integer(top, "top", lo=1)
    from ..objects import load
    from ..objects.polygon import Polygon

    poly = load(polygon)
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
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        d = {"points": self.points.tolist(), "normals": self.normals.tolist(), "kind": self.kind,
             "distance": self.distance, "antipodal": True}
        if self.note:
            d["note"] = self.note
        return d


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
    tol = real_scalar(tol, "tol", lo=0.0, hi=1e-2, lo_open=True)
    from ..objects import load

    s = load(surface)
    rf = _radial_function(s)
    if s.exceptional and getattr(s, "a", None) == getattr(s, "b", None) == getattr(s, "c", None):
        d = np.array([1.0, 0.0, 0.0])
        p = rf(d) * d
        return [SurfacePair(np.stack([p, -p]), np.stack([-d, d]), "degenerate", 2 * float(rf(d)),
                            note="every diameter of the sphere is a double normal (infinitely many "
                                 "antipodal pairs); this is one representative")]
    starts = integer(starts, "starts", lo=1, hi=MAX_STARTS_DOUBLE_NORMALS)  # about 2 ms each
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
    mu = real_scalar(mu, "mu", lo=0.0)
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


@dataclass(frozen=True)
class ThreeFingerGrasp:
    """A three-finger grasp of a smooth surface from a critical point of ``sum psi(|P_i - P_j|)``.

    Attributes
    ----------
    points, normals : (3, 3) float
        Contacts and inward unit normals.
    params : (3, 2) float
        Their ``(u, v)`` surface parameters.
    alpha : float
        ``psi(x) = x^alpha``.
    concurrency : (3,) float
        The closed-form common point of the three normal lines (docs/theory.md, section 7).
    normal_miss : float
        Largest distance from ``concurrency`` to a normal line (relative to the triangle's size).
    out_of_plane : float
        Largest ``|n_i . m|`` with ``m`` the triangle's unit normal: the normals lie in the triangle's plane.
    inside : bool
        ``concurrency`` is strictly inside the triangle.
    antipodal_angle : float
        Over the three pairs, the smallest of (the larger angle between the chord and the two normals):
        > 0 means no two contacts are antipodal (Theorem 6.3's point).
    closure : bool
        Force closure at ``mu`` with exact cones (the foundation's SOCP).
    margin : float
    mu : float
    """

    points: FloatArray
    normals: FloatArray
    params: FloatArray
    alpha: float
    concurrency: FloatArray
    normal_miss: float
    out_of_plane: float
    inside: bool
    antipodal_angle: float
    closure: bool
    margin: float
    mu: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"points": self.points.tolist(), "normals": self.normals.tolist(),
                "concurrency": self.concurrency.tolist(), "alpha": self.alpha, "inside": self.inside,
                "normal_miss": self.normal_miss, "out_of_plane": self.out_of_plane,
                "antipodal_angle": self.antipodal_angle, "force_closure": self.closure,
                "margin": self.margin, "mu": self.mu}


def three_finger_grasp(surface: Any, alpha: float = 1.0, *, mu: float = 0.01, starts: int = 12,
                       seed: int = 0) -> ThreeFingerGrasp:
    r"""Three-finger force closure on a smooth 3D surface with no two contacts antipodal (Theorem 6.3).

    Maximises ``f = sum_{i<j} psi(|P_i - P_j|)``, ``psi(x) = x^alpha`` (``0 < alpha <= 1``), over three
    surface points (multistart L-BFGS over their ``(u, v)`` parameters). At a critical point the tangential
    part of ``grad_{P_i} f = sum_j a_ij (P_i - P_j)`` (``a_ij = psi'(d_ij) / d_ij``) vanishes, so each normal
    lies in the triangle's plane and the three normal lines meet at ``P = (a12 a13 P1 + a12 a23 P2 + a13 a23
    P3) / Lambda``, inside the triangle: with any friction the out-of-plane forces and in-plane torques are
    resisted too. The result is certified by the exact-cone closure decision at ``mu``.

    Parameters
    ----------
    surface : Surface or str
        Sphere, ellipsoid, superquadric, surface of revolution.
    alpha : float
        In ``(0, 1]``.
    mu : float
        Friction of the closure check (small, e.g. 0.01: the grasp is closure for any ``mu > 0``).
    starts : int
        Random starts.
    seed : int

    Returns
    -------
    ThreeFingerGrasp
    """
    alpha = real_scalar(alpha, "alpha", lo=0.0, hi=1.0, lo_open=True)
    mu = real_scalar(mu, "mu", lo=0.0)
    from scipy.optimize import minimize

    from ..objects import load
    from ..objects.smooth import Surface

    s = load(surface)
    if not isinstance(s, Surface):
        raise InvalidInputError(
            f"three-finger grasps of Theorem 6.3 need a smooth closed surface, got {type(s).__name__}"
        )
    if not (isinstance(alpha, (int, float)) and 0 < alpha <= 1):
        raise InvalidInputError(f"alpha must be in (0, 1], got {alpha!r}")
    if not (isinstance(mu, (int, float)) and mu > 0):
        raise InvalidInputError(f"mu must be > 0, got {mu!r}")
    rng = make_rng(seed)

    def neg_f(x: FloatArray) -> float:
        P = s.point(x[0::2], x[1::2])
        d = [np.linalg.norm(P[i] - P[j]) for i, j in ((0, 1), (0, 2), (1, 2))]
        return -float(sum(di**alpha for di in d))

    best: Any = None
    starts = integer(starts, "starts", lo=1, hi=MAX_STARTS_SURFACE)  # about 18 ms each
    for _ in range(starts):
        u, v = s.sample_params(3, rng)
        x0 = np.column_stack([u, v]).ravel()
        r = minimize(neg_f, x0, method="L-BFGS-B", options={"ftol": 1e-15, "gtol": 1e-11, "maxiter": 2000})
        if best is None or r.fun < best.fun:
            best = r
    x = best.x
    P = s.point(x[0::2], x[1::2])
    N = s.normal(x[0::2], x[1::2])
    d12, d13, d23 = (float(np.linalg.norm(P[i] - P[j])) for i, j in ((0, 1), (0, 2), (1, 2)))

    def a(dd: float) -> float:
        return float(alpha * dd ** (alpha - 1) / dd)

    a12, a13, a23 = a(d12), a(d13), a(d23)
    lam = a12 * a13 + a12 * a23 + a13 * a23
    C = (a12 * a13 * P[0] + a12 * a23 * P[1] + a13 * a23 * P[2]) / lam
    size = max(d12, d13, d23)
    miss = 0.0
    for i in range(3):
        r = C - P[i]
        miss = max(miss, float(np.linalg.norm(r - (r @ N[i]) * N[i])) / size)
    m = np.cross(P[1] - P[0], P[2] - P[0])
    m /= np.linalg.norm(m)
    oop = float(np.abs(N @ m).max())
    bary = np.linalg.lstsq(np.column_stack([P[1] - P[0], P[2] - P[0]]), C - P[0], rcond=None)[0]
    inside = bool(bary.min() > 0 and bary.sum() < 1)
    ang = np.inf
    for i, j in ((0, 1), (0, 2), (1, 2)):
        c = (P[j] - P[i]) / np.linalg.norm(P[j] - P[i])
        worst = max(np.arccos(np.clip(c @ N[i], -1, 1)), np.arccos(np.clip(-c @ N[j], -1, 1)))
        ang = min(ang, float(worst))
    fc = force_closure(P, N, mu=mu)
    return ThreeFingerGrasp(P, N, x.reshape(3, 2), float(alpha), C, miss, oop, inside, ang, bool(fc.closure),
                            float(fc.margin), float(mu))


# ----------------------------------------------------------------------------- meshes: face pairs


@njit()
def _hcos(d: FloatArray, na: FloatArray, nb: FloatArray) -> float:  # pragma: no cover - numba
    """min(cos angle(d, n_a), cos angle(d, -n_b)) of a chord direction d (any length > 0)."""
    ln = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    a = (d[0] * na[0] + d[1] * na[1] + d[2] * na[2]) / ln
    b = -(d[0] * nb[0] + d[1] * nb[1] + d[2] * nb[2]) / ln
    return min(a, b)


@njit()
def _arc_best(p: FloatArray, q: FloatArray, na: FloatArray, nb: FloatArray
              ) -> tuple[float, float, float]:  # pragma: no cover - numba
    """Max over the great arc from unit p to unit q of min(d . n_a, -d . n_b).

    Along the arc ``d(t) = cos t p + sin t w`` (``0 <= t <= T``) both terms are ``R cos(t - t_k)``; the max of
    their minimum is at an end, at a term's peak, or where they cross; each candidate ``(cos t, sin t)`` is
    in the arc iff ``sin t >= 0`` and ``cos t >= cos T``. Returns ``(value, cos t, sin t)``, no trigonometry.
    """
    c = p[0] * q[0] + p[1] * q[1] + p[2] * q[2]
    w0 = q[0] - c * p[0]
    w1 = q[1] - c * p[1]
    w2 = q[2] - c * p[2]
    nw = np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    a1 = p[0] * na[0] + p[1] * na[1] + p[2] * na[2]
    a2 = -(p[0] * nb[0] + p[1] * nb[1] + p[2] * nb[2])
    best = min(a1, a2)
    bc, bs = 1.0, 0.0
    if nw < 1e-15:
        return best, bc, bs
    w0 /= nw
    w1 /= nw
    w2 /= nw
    b1 = w0 * na[0] + w1 * na[1] + w2 * na[2]
    b2 = -(w0 * nb[0] + w1 * nb[1] + w2 * nb[2])
    # the far end q: (cos T, sin T) = (c, nw)
    v = min(a1 * c + b1 * nw, a2 * c + b2 * nw)
    if v > best:
        best, bc, bs = v, c, nw
    r1 = np.sqrt(a1 * a1 + b1 * b1)
    r2 = np.sqrt(a2 * a2 + b2 * b2)
    dx = -(b1 - b2)
    dy = a1 - a2
    rd = np.sqrt(dx * dx + dy * dy)
    for k in range(4):
        if k == 0:
            if r1 == 0.0:
                continue
            ct, st = a1 / r1, b1 / r1
        elif k == 1:
            if r2 == 0.0:
                continue
            ct, st = a2 / r2, b2 / r2
        elif k == 2:
            if rd == 0.0:
                continue
            ct, st = dx / rd, dy / rd
        else:
            if rd == 0.0:
                continue
            ct, st = -dx / rd, -dy / rd
        if st < 0.0 or ct < c:
            continue
        v = min(a1 * ct + b1 * st, a2 * ct + b2 * st)
        if v > best:
            best, bc, bs = v, ct, st
    return best, bc, bs


@njit()
def _bisector_hits(A: FloatArray, B: FloatArray, na: FloatArray, nb: FloatArray,
                   u: FloatArray) -> tuple[bool, FloatArray, FloatArray]:  # pragma: no cover - numba
    """Is some chord b - a = s u (s > 0, a in A, b in B)? Clip the projections along u; give a witness."""
    # orthonormal e1, e2 perpendicular to u
    if abs(u[0]) < 0.9:
        e1 = np.array([0.0, -u[2], u[1]])
    else:
        e1 = np.array([-u[2], 0.0, u[0]])
    e1 = e1 / np.sqrt(np.sum(e1 * e1))
    e2 = np.cross(u, e1)
    poly = np.empty((16, 2))
    tmp = np.empty((16, 2))
    m = 3
    for k in range(3):
        poly[k, 0] = A[k] @ e1
        poly[k, 1] = A[k] @ e2
    Bp = np.empty((3, 2))
    for k in range(3):
        Bp[k, 0] = B[k] @ e1
        Bp[k, 1] = B[k] @ e2
    orient = (Bp[1, 0] - Bp[0, 0]) * (Bp[2, 1] - Bp[0, 1]) - (Bp[1, 1] - Bp[0, 1]) * (Bp[2, 0] - Bp[0, 0])
    sgn = 1.0 if orient > 0 else -1.0
    for e in range(3):
        x0, y0 = Bp[e, 0], Bp[e, 1]
        x1, y1 = Bp[(e + 1) % 3, 0], Bp[(e + 1) % 3, 1]
        mm = 0
        for k in range(m):
            px, py = poly[k, 0], poly[k, 1]
            qx, qy = poly[(k + 1) % m, 0], poly[(k + 1) % m, 1]
            sp = sgn * ((x1 - x0) * (py - y0) - (y1 - y0) * (px - x0))
            sq = sgn * ((x1 - x0) * (qy - y0) - (y1 - y0) * (qx - x0))
            if sp >= 0:
                tmp[mm, 0], tmp[mm, 1] = px, py
                mm += 1
            if (sp >= 0) != (sq >= 0):
                r = sp / (sp - sq)
                tmp[mm, 0] = px + r * (qx - px)
                tmp[mm, 1] = py + r * (qy - py)
                mm += 1
        m = mm
        for k in range(m):
            poly[k, 0], poly[k, 1] = tmp[k, 0], tmp[k, 1]
        if m == 0:
            return False, A[0], B[0]
    da = A[0] @ na
    db = B[0] @ nb
    ua = u @ na
    ub = u @ nb
    for k in range(m):
        x = poly[k, 0] * e1 + poly[k, 1] * e2
        sa = (da - x @ na) / ua
        sb = (db - x @ nb) / ub
        if sb - sa > 0:
            return True, x + sa * u, x + sb * u
    return False, A[0], B[0]


@njit()
def _face_pair_exact(A: FloatArray, B: FloatArray, na: FloatArray, nb: FloatArray
                     ) -> tuple[float, FloatArray, FloatArray]:  # pragma: no cover - numba
    """Exact max over chords b - a (a in A, b in B) of min(cos to n_a, cos to -n_b), with a witness chord.

    The chord directions form the spherical convex polygon spanned by the nine vertex differences; the
    quasi-concave objective peaks at the bisector of n_a and -n_b if that direction is a chord, else on the
    polygon's boundary, which lies on the arcs between the nine directions (all 36 are inside the polygon).
    """
    V = np.empty((9, 3))
    P = np.empty((9, 3))
    Q = np.empty((9, 3))
    k = 0
    for i in range(3):
        for j in range(3):
            d = B[j] - A[i]
            V[k] = d / np.sqrt(np.sum(d * d))
            P[k] = A[i]
            Q[k] = B[j]
            k += 1
    # start from the centroid chord, so ties (e.g. parallel faces) keep the middle of the faces
    ca = (A[0] + A[1] + A[2]) / 3.0
    cb = (B[0] + B[1] + B[2]) / 3.0
    best = _hcos(cb - ca, na, nb)
    pa = ca
    pb = cb
    for k in range(9):
        v = _hcos(V[k], na, nb)
        if v > best:
            best, pa, pb = v, P[k], Q[k]
    for k in range(9):
        for m in range(k + 1, 9):
            v, ct, st = _arc_best(V[k], V[m], na, nb)
            if v > best:
                # direction cos t V_k + sin t w is a positive combination of the two chords
                c = V[k] @ V[m]
                s = st / max(np.sqrt(max(1.0 - c * c, 0.0)), 1e-300)
                al = ct - s * c
                be = s
                lk = np.sqrt(np.sum((Q[k] - P[k]) ** 2))
                lm = np.sqrt(np.sum((Q[m] - P[m]) ** 2))
                wk = al / lk
                wm = be / lm
                tot = wk + wm
                best = v
                pa = (wk * P[k] + wm * P[m]) / tot
                pb = (wk * Q[k] + wm * Q[m]) / tot
    u = na - nb
    u = u / np.sqrt(np.sum(u * u))
    top = _hcos(u, na, nb)
    if top > best:
        hit, xa, xb = _bisector_hits(A, B, na, nb, u)
        if hit:
            best, pa, pb = top, xa, xb
    return best, pa, pb


@njit()
def _swap(oi: Any, oj: Any, om: Any, oseq: Any, a: int, b: int) -> None:  # pragma: no cover - numba
    """Exchange stored pairs ``a`` and ``b``."""
    oi[a], oi[b] = oi[b], oi[a]
    oj[a], oj[b] = oj[b], oj[a]
    om[a], om[b] = om[b], om[a]
    oseq[a], oseq[b] = oseq[b], oseq[a]


@njit()
def _record(oi: Any, oj: Any, om: Any, oseq: Any, k: int, cap: int, i: int, j: int, margin: float,
            seq: int, best: bool) -> int:  # pragma: no cover - numba
    """Store pair ``seq`` (found ``seq``-th): the first ``cap`` found, or with ``best`` the ``cap`` best.

    ``best`` keeps a min-heap on (margin, later found first out): a full heap gives its worst pair's place
    to a pair with a larger margin, so the ``cap`` kept are the first ``cap`` of the stable ranking by
    decreasing margin of all the pairs found, whatever their number.
    """
    m32 = np.float32(margin)
    if k < cap:
        oi[k] = i
        oj[k] = j
        om[k] = m32
        oseq[k] = seq
        if best:  # sift up
            c = k
            while c > 0:
                p = (c - 1) // 2
                if om[p] < om[c] or (om[p] == om[c] and oseq[p] > oseq[c]):
                    break
                _swap(oi, oj, om, oseq, p, c)
                c = p
        return k + 1
    if not best or not m32 > om[0]:
        return k
    oi[0], oj[0], om[0], oseq[0] = i, j, m32, seq
    c = 0
    while True:  # sift down
        a = 2 * c + 1
        if a >= k:
            break
        b = a + 1
        w = a
        if b < k and (om[b] < om[a] or (om[b] == om[a] and oseq[b] > oseq[a])):
            w = b
        if om[c] < om[w] or (om[c] == om[w] and oseq[c] > oseq[w]):
            break
        _swap(oi, oj, om, oseq, w, c)
        c = w
    return k


@njit()
def _face_pairs(T: FloatArray, N: FloatArray, F: IntArray, theta: float, cap: int, best: bool,
                i0: int = 0, seq0: int = 0, resume: bool = False
                ) -> tuple[Any, Any, Any, Any, int, int, int]:  # pragma: no cover - numba
    """All face pairs (i < j, no shared vertex) with a chord inside both friction cones.

    Candidates: faces whose reversed normal is within ``2 theta`` of ``n_i``, from a uniform 3D grid of the
    reversed normals (cells of the chord length ``2 sin(theta)``, the 27 around ``n_i``). Returns pair
    indices, margins (theta minus the witness chord's larger angle) and the order each was found in (at
    most ``cap`` of them: the first found, or with ``best`` the best, see :func:`_record`), the count, the
    exact tests run, and the first face not yet queried.

    With ``resume`` (``cap`` at least the number of faces), the pairs of the faces ``i0, i0 + 1, ...`` are
    stored until the next face's might not fit (a face has fewer partners than there are faces): the call
    returns there, and the next call, from that face with ``seq0`` the count so far, goes on. The chunks
    hold every pair once, in the order of one whole call.
    """
    nf = T.shape[0]
    oi = np.empty(cap, dtype=np.int32)
    oj = np.empty(cap, dtype=np.int32)
    om = np.empty(cap, dtype=np.float32)
    oseq = np.empty(cap, dtype=np.int64)
    cos_t = np.cos(theta)
    sin_t = np.sin(theta)
    cos_2t = np.cos(2 * theta)
    cell = max(2 * sin_t, 0.02)  # a coarser cell is still a superset; a finer one made G^3 explode
    G = int(np.ceil(2.0 / cell)) + 3
    cid = np.empty(nf, dtype=np.int64)
    for f in range(nf):
        ix = int((1.0 - N[f, 0]) / cell) + 1
        iy = int((1.0 - N[f, 1]) / cell) + 1
        iz = int((1.0 - N[f, 2]) / cell) + 1
        cid[f] = (ix * G + iy) * G + iz
    order = np.argsort(cid)
    start = np.zeros(G * G * G + 1, dtype=np.int64)
    for f in range(nf):
        start[cid[f] + 1] += 1
    for c in range(G * G * G):
        start[c + 1] += start[c]
    # copies in grid order, so the candidates of a query are read sequentially
    cen = np.empty((nf, 3))
    rad = np.empty(nf)
    Ns = np.empty((nf, 3))
    Fs = np.empty((nf, 3), dtype=np.int64)
    for q in range(nf):
        f = order[q]
        for j in range(3):
            cen[q, j] = (T[f, 0, j] + T[f, 1, j] + T[f, 2, j]) / 3.0
            Ns[q, j] = N[f, j]
            Fs[q, j] = F[f, j]
        r = 0.0
        for kk in range(3):
            r = max(r, np.sqrt(np.sum((T[f, kk] - cen[q]) ** 2)))
        rad[q] = r
    pos = np.empty(nf, dtype=np.int64)
    for q in range(nf):
        pos[order[q]] = q
    total = seq0
    exact = 0
    k: Any = np.int64(0)  # not Literal[int](0): see _simplex._pivot
    for i in range(i0, nf):
        if resume and k + nf - 1 - i > cap:
            return oi[:k], oj[:k], om[:k], oseq[:k], total, exact, i
        na = N[i]
        pi = pos[i]
        fi0, fi1, fi2 = F[i, 0], F[i, 1], F[i, 2]
        # -n_j close to n_i  <=>  n_j close to -n_i: grid cell of -n_i (the grid indexes 1 - n)
        jx = int((1.0 + na[0]) / cell) + 1
        jy = int((1.0 + na[1]) / cell) + 1
        jz = int((1.0 + na[2]) / cell) + 1
        for ax in range(jx - 1, jx + 2):
            for ay in range(jy - 1, jy + 2):
                for az in range(jz - 1, jz + 2):
                    if ax < 0 or ay < 0 or az < 0 or ax >= G or ay >= G or az >= G:
                        continue
                    c = (ax * G + ay) * G + az
                    for q in range(start[c], start[c + 1]):
                        j = order[q]
                        if j <= i:
                            continue
                        if -(na[0] * Ns[q, 0] + na[1] * Ns[q, 1] + na[2] * Ns[q, 2]) < cos_2t:
                            continue
                        fj0, fj1, fj2 = Fs[q, 0], Fs[q, 1], Fs[q, 2]
                        if (fi0 == fj0 or fi0 == fj1 or fi0 == fj2 or fi1 == fj0 or fi1 == fj1
                                or fi1 == fj2 or fi2 == fj0 or fi2 == fj1 or fi2 == fj2):
                            continue
                        nb = Ns[q]
                        dx = cen[q, 0] - cen[pi, 0]
                        dy = cen[q, 1] - cen[pi, 1]
                        dz = cen[q, 2] - cen[pi, 2]
                        L = np.sqrt(dx * dx + dy * dy + dz * dz)
                        rr = rad[pi] + rad[q]
                        ca = (dx * na[0] + dy * na[1] + dz * na[2]) / L
                        cb = -(dx * nb[0] + dy * nb[1] + dz * nb[2]) / L
                        h = min(ca, cb)
                        if h >= cos_t:  # the centroid chord is a witness
                            k = _record(oi, oj, om, oseq, k, cap, i, j, theta - np.arccos(min(h, 1.0)),
                                        total, best)
                            total += 1
                            continue
                        if L > rr:
                            # every chord is within asin(rr / L) of the centroid chord: reject if even the
                            # best of them misses a cone (cosines, no inverse trigonometry)
                            s = rr / L
                            lim = cos_t * np.sqrt(1.0 - s * s) - sin_t * s
                            if ca < lim or cb < lim:
                                continue
                        exact += 1
                        h, _, _ = _face_pair_exact(T[i], T[j], na, N[j])
                        if h >= cos_t:
                            k = _record(oi, oj, om, oseq, k, cap, i, j, theta - np.arccos(min(h, 1.0)),
                                        total, best)
                            total += 1
    return oi[:k], oj[:k], om[:k], oseq[:k], total, exact, nf


@dataclass(frozen=True)
class FacePairs:
    """Antipodal face pairs of a mesh within a friction angle.

    Attributes
    ----------
    faces : (m, 2) int
        Face index pairs (best first when ranked).
    margin : (m,) float
        ``theta - max(angle(d, n_i), angle(-d, n_j))`` of the witness chord ``d`` (radians, >= 0): the exact
        best for pairs that needed the exact test, the centroid chord's (a lower bound) for the rest.
    points : (t, 2, 3) float
        Witness chords (inside both cones) of the first ``t`` pairs (``top`` or 100).
    normals : (t, 2, 3) float
    mu : float
    total : int
        How many qualifying pairs exist (all counted, at most ``cap`` stored).
    exact_tests : int
        Pairs near the condition's boundary that needed the exact test.
    closure : (t,) bool
        The foundation's verdict on each witness chord as a grasp by two *soft* fingers (exact cones,
        torsional friction ``torsion``): two hard point contacts never resist torque about their line in
        3D; with any torsional friction an antipodal pair is force closure (Nguyen).
    torsion : float
        The torsional friction length of that check (1% of the mesh's largest radius).
    size : FingerSize
        The fingertip radius and clearance the witness chords honour.
    """

    faces: IntArray
    margin: FloatArray
    points: FloatArray
    normals: FloatArray
    mu: float
    total: int
    exact_tests: int
    closure: Any = None
    torsion: float = 0.0
    size: Any = None

    def __len__(self) -> int:
        return int(len(self.margin))


_STREAM_PAIRS = 1 << 18
"""Pairs per chunk of :func:`face_pair_chunks` (at least the number of faces)."""


def face_pair_chunks(mesh: Any, mu: float, triangles: FloatArray, live: IntArray,
                     chunk: int = _STREAM_PAIRS) -> Iterator[tuple[IntArray, IntArray, FloatArray, IntArray]]:
    """Every antipodal face pair of a mesh in chunks, in the order found: ``(i, j, margin, seq)`` each.

    The pairs of :func:`antipodal_face_pairs` with point fingers on the (clearance-shrunk) ``triangles`` of
    the faces ``live``, every one of them (no cap), in memory of one chunk (``max(chunk, 2 * faces)``
    pairs): for callers that select from all the pairs by more than their margin (a gripper's stroke).
    ``seq`` numbers the pairs in the order found, so ``np.lexsort((seq, -margin))`` over any of them ranks
    them as :func:`antipodal_face_pairs` does (``margin`` is float32, as stored there).
    """
    m = mesh
    theta = float(np.arctan(mu))
    T = np.ascontiguousarray(triangles[live], dtype=np.float64)
    N = np.ascontiguousarray(m.inward_normals[live], dtype=np.float64)
    F = np.ascontiguousarray(m.faces[live], dtype=np.int64)
    cap = max(int(chunk), 2 * len(live))
    i0, seq = 0, 0
    while i0 < len(live):
        oi, oj, om, oseq, seq, _, i0 = _face_pairs(T, N, F, theta, cap, False, i0, seq, True)
        if len(oi):
            yield live[oi], live[oj], om, oseq


def face_pair_witness(mesh: Any, i: int, j: int, mu: float, triangles: FloatArray | None = None
                      ) -> tuple[bool, FloatArray, float]:
    """Exact test of one face pair: whether a chord between faces ``i`` and ``j`` lies in both cones.

    Returns
    -------
    antipodal : bool
    chord : (2, 3) float
        The best chord's end points (on face i, on face j).
    margin : float
        ``atan(mu)`` minus the chord's larger angle to the cones' axes (radians).
    """
    T = mesh._tri if triangles is None else triangles
    N = mesh.inward_normals
    h, pa, pb = _face_pair_exact(np.ascontiguousarray(T[i]), np.ascontiguousarray(T[j]), N[i].copy(),
                                 N[j].copy())
    theta = float(np.arctan(mu))
    margin = theta - float(np.arccos(min(h, 1.0)))
    return margin >= 0, np.stack([pa, pb]), margin


_WITNESS_SCAN = 20_000
"""Most witness chords computed while looking for ones whose fingertip balls do not overlap."""


def antipodal_face_pairs(mesh: Any, mu: float, *, top: int | None = None, cap: int = 5_000_000,
                         finger_radius: float | None = None, clearance: float | None = None) -> FacePairs:
    """All face pairs of a mesh with a chord inside both friction cones (exact), ranked by margin.

    A pair (i, j) qualifies iff some chord ``b - a`` (``a`` on face i, ``b`` on face j) makes an angle of at
    most ``theta = atan(mu)`` with the inward normal of face i and with the reversed inward normal of face
    j: the two-finger (soft-finger) antipodal condition Dex-Net's sampler approximates. Candidates have
    normals within ``2 theta`` of opposite (a uniform grid of the normals); most are settled by a
    bound on the spread of their chord directions (reject) or by their centroid chord (accept), the rest by an
    exact test over the spherical polygon of chord directions (its vertices, its boundary arcs in closed form,
    and the bisector of the two cone axes). Faces sharing a vertex are skipped.

    Parameters
    ----------
    mesh : Mesh or str
    mu : float
        ``> 0``.
    top : int, optional
        Keep the best ``top`` pairs. Witness chords (and their soft-finger closure certificates) are
        computed for the first ``top``, or 100 when ``top`` is None.
    cap : int
        Most pairs stored (all are counted in ``total``).
    finger_radius : float, optional
        Fingertip radius: pairs whose fingertip balls (centred a radius outside the witness chord's ends,
        along the normals) would overlap are dropped (the ranking is scanned until ``top`` pass). Across an
        antipodal chord the balls are about the chord plus two radii apart, so thin parts can be pinched.
        Default (``None``): 4% of the mesh's largest radius, as on the command line
        (:mod:`polydactyl.fingers`); ``0``: point fingers.
    clearance : float, optional
        Keep contacts this far from the sharp edges (default: the finger radius): each triangle is first
        drawn toward its centroid (:func:`polydactyl.fingers.shrink_triangles`, conservative near corners),
        so every chord between two shrunk triangles clears the edges; triangles too small for the clearance
        take no part.

    Returns
    -------
    FacePairs
    """
    mu = real_scalar(mu, "mu", lo=0.0)
    if top is not None:
        top = integer(top, "top", lo=1)
    from ..objects import Mesh, load

    m = load(mesh)
    if not isinstance(m, Mesh):
        raise InvalidInputError(f"antipodal face pairs need a mesh, got {type(m).__name__}")
    if not (isinstance(mu, (int, float)) and np.isfinite(mu) and mu > 0):
        raise InvalidInputError(f"antipodal pairs within a friction angle need mu > 0, got {mu!r}")
    from ..fingers import FingerSize, fingertip_clear, shrink_triangles

    size = FingerSize.resolve(m, finger_radius, clearance)
    theta = float(np.arctan(mu))
    T = np.ascontiguousarray(m._tri, dtype=np.float64)
    N = np.ascontiguousarray(m.inward_normals, dtype=np.float64)
    F = np.ascontiguousarray(m.faces, dtype=np.int64)
    live = np.arange(len(F))
    if size.clearance > 0:
        T, fac = shrink_triangles(m, size.clearance, size.sharp_angle)
        live = np.flatnonzero(fac > 1e-9)
        T = np.ascontiguousarray(T)
    # with ``top``, only the best pairs are looked at (the witness scan reads at most _WITNESS_SCAN of the
    # ranking): keep that many best, in memory independent of how many pairs there are
    keep = int(cap) if top is None else min(int(cap), max(top, _WITNESS_SCAN))
    oi, oj, om, oseq, total, exact, _ = _face_pairs(
        np.ascontiguousarray(T[live]), np.ascontiguousarray(N[live]), np.ascontiguousarray(F[live]), theta,
        keep, top is not None, 0, 0, False)
    oi, oj = live[oi], live[oj]
    rank = np.lexsort((oseq, -om))  # by decreasing margin, then in the order found (a stable sort)
    want = top if top is not None else 100
    if size.radius > 0:
        # the two fingertip balls, centred a radius outside the surface along the normals, must not overlap
        # (the spacing rule, exactly): pairs whose witness chord fails are dropped, so the scan goes down the
        # ranking until it has ``want`` that pass. Across an antipodal chord the balls sit on opposite sides
        # and are the chord plus about two radii apart, so a thin plate can be pinched. Each ball must also
        # fit at its witness point (fingertip_clear: not reach into the object beside the contact)
        oi, oj, om = oi[rank].astype(np.int64), oj[rank].astype(np.int64), om[rank].astype(np.float64)
        got: list[int] = []
        wit: list[FloatArray] = []
        scan = min(len(oi), _WITNESS_SCAN)
        t = 0
        r = size.radius
        while t < scan and len(got) < want:
            _, w, _ = face_pair_witness(m, int(oi[t]), int(oj[t]), mu, T)
            if np.linalg.norm((w[1] - r * N[oj[t]]) - (w[0] - r * N[oi[t]])) >= 2 * r and fingertip_clear(
                    m, w, N[[oi[t], oj[t]]], r).all():
                got.append(t)
                wit.append(w)
            t += 1
        rest = np.arange(t, len(oi)) if top is None else np.zeros(0, dtype=np.int64)
        sel = np.r_[np.asarray(got, dtype=np.int64), rest]
        oi, oj, om = oi[sel], oj[sel], om[sel]
        nw = len(got)
        pts = np.asarray(wit, dtype=np.float64).reshape(nw, 2, 3)
    else:
        if top is not None:
            rank = rank[:top]
        oi, oj, om = oi[rank].astype(np.int64), oj[rank].astype(np.int64), om[rank].astype(np.float64)
        nw = min(len(oi), want)
        pts = np.empty((nw, 2, 3))
        for t in range(nw):
            _, pts[t], _ = face_pair_witness(m, int(oi[t]), int(oj[t]), mu, T)
    nrm = np.stack([N[oi[:nw]], N[oj[:nw]]], axis=1)
    gamma = 0.01 * float(m.largest_radius)
    closure = np.zeros(nw, dtype=bool)
    if nw:
        fc = force_closure(pts, nrm, mu, model="soft", torsion=gamma, cone="exact")
        closure = np.asarray(fc.closure, dtype=bool)
    return FacePairs(np.stack([oi, oj], axis=1), om, pts, nrm, float(mu), int(total), int(exact), closure,
                     gamma, size)
