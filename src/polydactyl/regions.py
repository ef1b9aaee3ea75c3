r"""Three- and four-finger force-closure conditions and regions of polyhedra (Ponce et al.).

After Ponce, Sullivan, Boissonnat and Merlet (1993). Hard point contacts with Coulomb friction ``mu``,
``theta = atan(mu)``; ``x`` the contact points, ``n`` the inward unit normals.

The conditions, each deciding one grasp (``prop2`` ... ``prop8``), return a :class:`Condition` with the
verdict and its witness (the focus ``x0``, the spanning vectors, the four lines):

* ``prop2`` (necessary, 3 fingers): a point of the contacts' plane in the three open double-sided cones;
* ``prop3`` (sufficient, 3 fingers): a point in the three open internal cones and in the triangle;
* ``prop4`` (linear sufficient, 3 fingers): pairwise normal angles below ``pi - 2 theta``; three vectors
  within ``theta/3`` of the normals positively spanning the plane ``Pi`` (the contacts' plane direction);
  a focus ``x0`` with every ``x0 - x_i`` in ``Pi`` and in the double-sided ``theta/3`` cones (eight sign
  cases);
* ``prop5`` (necessary, 4 fingers): four lines, one through each contact in its double-sided cone, that are
  linearly dependent in Plücker coordinates (concurrent, two flat pencils with a common line, or a regulus —
  the witness says whether they are concurrent);
* ``prop6`` (sufficient, 4 fingers): a point in the four open internal cones and in the tetrahedron;
* ``prop7`` (linear sufficient, 4 fingers): the normals ``theta``-positively span ``R^3`` (Definition 3) and
  the four internal cones have a common point;
* ``prop8`` (3 fingers and gravity): the normals and the weight ``theta``-positively span and the three open
  internal cones meet the half-line from the centre of mass along the weight.

The cone conditions are exact where the set is a planar wedge (a circular cone cut by a plane through its
apex, props 2–4). Elsewhere they keep their logical direction: sufficient conditions use inscribed
``M``-sided pyramids (so they stay sufficient), the necessary ``prop5`` a circumscribed one (so it stays
necessary). ``theta``-positive spanning is certified conservatively: for every plane spanned by vectors of
two of the cones the bound on how far it can turn keeps the other two cones strictly on one side.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._typing import ArrayLike, FloatArray
from ._validate import integer, make_rng, real_scalar
from .contact import friction_edges, tangent_basis
from .errors import InvalidInputError, SolverError
from .polytope import Projection, project_polytope

__all__ = [
    "Condition",
    "prop2",
    "prop3",
    "prop4",
    "prop5",
    "prop6",
    "prop7",
    "prop8",
    "region_box",
    "region_polytope",
    "region_projection",
    "region_segments",
    "segment_polytope",
    "project_polytope",
    "Projection",
    "force_closure_regions",
    "Region",
    "RegionSearch",
    "theta_positively_span",
]


@dataclass(frozen=True)
class Condition:
    """A condition's verdict on one grasp.

    Attributes
    ----------
    holds : bool
    name : str
        ``"prop2"`` ...
    kind : str
        ``"necessary"``, ``"sufficient"`` or ``"linear sufficient"``.
    reason : str
        Why it fails (or which sign case / configuration made it hold).
    focus : (3,) float or None
        The witness point ``x0``.
    margin : float
        The LP's slack (length units; > 0 when the open condition holds).
    extra : dict
        Condition-specific witnesses (spanning vectors, lines, their kind).
    """

    holds: bool
    name: str
    kind: str
    reason: str
    focus: FloatArray | None = None
    margin: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.holds


def _check(points: ArrayLike, normals: ArrayLike, mu: float, k: int) -> tuple[FloatArray, FloatArray, float]:
    x = np.asarray(points, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    if x.shape != (k, 3) or n.shape != (k, 3):
        raise InvalidInputError(f"this condition takes {k} contacts: points and normals of shape ({k}, 3)")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(n))):
        raise InvalidInputError("points and normals must be finite")
    ln = np.linalg.norm(n, axis=1)
    if np.any(np.abs(ln - 1) > 1e-6):
        i = int(np.argmax(np.abs(ln - 1)))
        raise InvalidInputError(f"contact {i}: the normal is not a unit vector (length {ln[i]:.6g})")
    if not (math.isfinite(mu) and mu >= 0):
        raise InvalidInputError("mu must be finite and >= 0")
    return x, n / ln[:, None], math.atan(mu)


def _lp_max_slack(A: FloatArray, b: FloatArray, cap: float, nvar: int,
                  A_eq: FloatArray | None = None, b_eq: FloatArray | None = None) -> tuple[float, FloatArray]:
    """Max s subject to A y >= b + s (rows of A unit), s <= cap, |y| <= 1e3 cap: (s*, y*) or (-inf, nan)."""
    from scipy.optimize import linprog

    m = len(A)
    c = np.zeros(nvar + 1)
    c[-1] = -1.0
    A_ub = np.hstack([-A, np.ones((m, 1))])
    bounds = [(-1e3 * cap, 1e3 * cap)] * nvar + [(None, cap)]
    eq = None if A_eq is None else np.hstack([A_eq, np.zeros((len(A_eq), 1))])
    res: Any = linprog(c, A_ub=A_ub, b_ub=-b, A_eq=eq, b_eq=b_eq, bounds=bounds, method="highs")
    if res.status != 0:
        return -math.inf, np.full(nvar, np.nan)
    return float(-res.fun), np.asarray(res.x[:nvar])


# --- three fingers: the contacts' plane ------------------------------------------------------------------


def _plane(x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    e1 = x[1] - x[0]
    size = float(np.linalg.norm(e1))
    e1 = e1 / size
    w = x[2] - x[0]
    e2 = w - (w @ e1) * e1
    n2 = float(np.linalg.norm(e2))
    if n2 <= 1e-12 * max(size, float(np.linalg.norm(w))):
        raise InvalidInputError("the three contacts are collinear (the conditions assume they are not)")
    e2 = e2 / n2
    return x[0], e1, e2, max(size, float(np.linalg.norm(w)))


def _wedge(p: FloatArray, beta: float) -> tuple[FloatArray, FloatArray] | None:
    """The two unit half-plane normals of a cone's in-plane wedge, or None if the plane misses the open cone.

    ``p`` is the in-plane part of the cone's axis, ``beta`` its half-angle.
    """
    rho = float(np.linalg.norm(p))
    cb = math.cos(beta)
    if rho <= cb + 1e-15:
        return None
    alpha = math.acos(min(1.0, cb / rho))
    ax = p / rho
    ca, sa = math.cos(alpha), math.sin(alpha)
    rm = np.array([ca * ax[0] + sa * ax[1], -sa * ax[0] + ca * ax[1]])  # axis turned by -alpha
    rp = np.array([ca * ax[0] - sa * ax[1], sa * ax[0] + ca * ax[1]])  # by +alpha
    return np.array([-rm[1], rm[0]]), np.array([rp[1], -rp[0]])


def _planar_focus(x: FloatArray, n: FloatArray, beta: float, signs: tuple[int, ...], triangle: bool
                  ) -> tuple[float, FloatArray | None]:
    o, e1, e2, size = _plane(x)
    Y = np.stack([(x - o) @ e1, (x - o) @ e2], axis=1)
    P = np.stack([n @ e1, n @ e2], axis=1)
    rows, rhs = [], []
    for i, s in enumerate(signs):
        w = _wedge(s * P[i], beta)
        if w is None:
            return -math.inf, None
        for a in w:
            rows.append(a)
            rhs.append(float(a @ Y[i]))
    if triangle:
        for i in range(3):
            p, q, r = Y[i], Y[(i + 1) % 3], Y[(i + 2) % 3]
            d = q - p
            a = np.array([-d[1], d[0]]) / np.linalg.norm(d)
            if a @ (r - p) < 0:
                a = -a
            rows.append(a)
            rhs.append(float(a @ p))
    A = np.array(rows)
    t, y = _lp_max_slack(A, np.array(rhs), size, 2)
    if t > 1e-9 * size:
        return t, o + y[0] * e1 + y[1] * e2
    if not triangle:
        # the wedges can meet only far away (nearly parallel force lines): a common direction strictly
        # inside every wedge's direction cone puts y0 + s d in all of them for s large enough
        td, d = _lp_max_slack(A, np.zeros(len(A)), 1.0, 2)
        if td > 1e-9:
            far = o + 1e6 * size * (d[0] * e1 + d[1] * e2) / np.linalg.norm(d)
            return 0.0, far
    return t, None


def prop2(points: ArrayLike, normals: ArrayLike, mu: float) -> Condition:
    """Proposition 2 (necessary, 3 fingers): a point of the contacts' plane in the open double-sided cones."""
    x, n, th = _check(points, normals, mu, 3)
    best = -math.inf
    for signs in itertools.product((1, -1), repeat=3):
        t, f = _planar_focus(x, n, th, signs, triangle=False)
        if f is not None:
            how = f"signs {signs}" + ("" if t > 0 else ", the lines meet far away (nearly parallel)")
            return Condition(True, "prop2", "necessary", how, f, t)
        best = max(best, t)
    return Condition(False, "prop2", "necessary",
                     "no point of the plane lies in the three double-sided cones", None, best)


def prop3(points: ArrayLike, normals: ArrayLike, mu: float) -> Condition:
    """Proposition 3 (sufficient, 3 fingers): a point in the three open internal cones and the triangle."""
    x, n, th = _check(points, normals, mu, 3)
    t, f = _planar_focus(x, n, th, (1, 1, 1), triangle=True)
    if f is None:
        return Condition(False, "prop3", "sufficient",
                         "the internal cones and the triangle have no common point", None, t)
    return Condition(True, "prop3", "sufficient", "common point in the triangle", f, t)


def _spanning_in_plane(P: FloatArray, beta: float) -> tuple[bool, FloatArray | None]:
    """Vectors ``h_i`` in the in-plane wedges positively spanning the plane (an LP).

    Wedges of half-angle ``beta`` around the normals; ``sum h_i = 0`` with every ``h_i`` nonzero and not all
    parallel.
    """
    from scipy.optimize import linprog

    rows, rhs = [], []
    k = len(P)
    for i in range(k):
        w = _wedge(P[i], beta)
        if w is None:
            return False, None
        for a in w:
            r = np.zeros(2 * k + 1)
            r[2 * i : 2 * i + 2] = -a
            r[-1] = 1.0  # a . h_i >= s
            rows.append(r)
            rhs.append(0.0)
        r = np.zeros(2 * k + 1)
        ax = P[i] / np.linalg.norm(P[i])
        r[2 * i : 2 * i + 2] = -ax  # ax . h_i >= 1 (nonzero)
        rows.append(r)
        rhs.append(-1.0)
    A_eq = np.zeros((2, 2 * k + 1))
    for i in range(k):
        A_eq[0, 2 * i] = 1.0
        A_eq[1, 2 * i + 1] = 1.0
    c = np.zeros(2 * k + 1)
    c[-1] = -1.0
    res: Any = linprog(c, A_ub=np.array(rows), b_ub=np.array(rhs), A_eq=A_eq, b_eq=np.zeros(2),
                  bounds=[(-1e6, 1e6)] * (2 * k) + [(None, 1.0)], method="highs")
    if res.status != 0 or -res.fun <= 1e-9:
        return False, None
    H = np.asarray(res.x[: 2 * k]).reshape(k, 2)
    sv = np.linalg.svd(H, compute_uv=False)
    return bool(sv[1] > 1e-9 * sv[0]), H


def prop4(points: ArrayLike, normals: ArrayLike, mu: float) -> Condition:
    """Proposition 4 (linear sufficient, 3 fingers), ``Pi`` the direction of the contacts' plane."""
    x, n, th = _check(points, normals, mu, 3)
    for i, j in ((0, 1), (0, 2), (1, 2)):
        ang = math.acos(float(np.clip(n[i] @ n[j], -1, 1)))
        if ang >= math.pi - 2 * th:
            return Condition(False, "prop4", "linear sufficient",
                             f"normals {i} and {j} are {math.degrees(ang):.3g} degrees apart "
                             f"(>= pi - 2 theta)")
    o, e1, e2, size = _plane(x)
    P = np.stack([n @ e1, n @ e2], axis=1)
    ok, H = _spanning_in_plane(P, th / 3)
    if not ok or H is None:
        return Condition(False, "prop4", "linear sufficient",
                         "no vectors within theta/3 of the normals positively span the contacts' plane")
    for signs in itertools.product((1, -1), repeat=3):
        t, f = _planar_focus(x, n, th / 3, signs, triangle=False)
        if f is not None:
            return Condition(True, "prop4", "linear sufficient", f"signs {signs}", f, t,
                             {"spanning": (H[:, :1] * e1 + H[:, 1:] * e2).tolist()})
    return Condition(False, "prop4", "linear sufficient", "no focus in the double-sided theta/3 wedges")


# --- four fingers -----------------------------------------------------------------------------------------


def _pyramid(n: FloatArray, th: float, m: int, circumscribed: bool) -> tuple[FloatArray, FloatArray]:
    """Edges (m, 3) and inward unit face normals (m, 3) of a pyramid around the circular cone."""
    E = friction_edges(n, math.tan(th), f"pyramid:{m}" + (":circumscribed" if circumscribed else ""))
    # Face j holds edges j and j+1, n + mu' u(a_j) and n + mu' u(a_j+1), whose common part along the
    # bisector u_mid is mu' cos(pi/m): its inward normal is mu' cos(pi/m) n - u_mid, in closed form. (Cross
    # products of neighbouring edges cancel catastrophically for thin cones: at mu = 1e-12 their signs were
    # noise and the LP certified regions in which no grasp is force closure.)
    mu_e = math.tan(th) * (1.0 if not circumscribed else 1.0 / math.cos(math.pi / m))
    t1, t2 = tangent_basis(n)
    a = 2.0 * np.pi * (np.arange(m) + 0.5) / m
    u_mid = np.cos(a)[:, None] * t1 + np.sin(a)[:, None] * t2
    F = mu_e * math.cos(math.pi / m) * n[None, :] - u_mid
    F /= np.linalg.norm(F, axis=1, keepdims=True)
    return E, F


def _cone_rows(x: FloatArray, n: FloatArray, th: float, m: int) -> tuple[FloatArray, FloatArray]:
    """Rows ``a . x0 >= b``: ``x0 - x_i`` in the inscribed pyramid of every contact."""
    rows, rhs = [], []
    for i in range(len(x)):
        _, F = _pyramid(n[i], th, m, circumscribed=False)
        rows.append(F)
        rhs.append(F @ x[i])
    return np.concatenate(rows), np.concatenate(rhs)


def prop5(points: ArrayLike, normals: ArrayLike, mu: float, *, pyramid: int = 16) -> Condition:
    """Proposition 5 (necessary, 4 fingers): four linearly dependent lines, one in each double-sided cone.

    Searches ``sum_i s_i g_i`` Plücker-zero with ``g_i`` in circumscribed ``pyramid``-sided cones (a
    relaxation, so the condition stays necessary), for the eight sign patterns; the witness says whether the
    lines found are concurrent (every pair meets: ``f_i . (x_j x f_j) + f_j . (x_i x f_i) = 0``).
    """
    from scipy.optimize import linprog

    x, n, th = _check(points, normals, mu, 4)
    edges = [_pyramid(n[i], th, pyramid, circumscribed=True)[0] for i in range(4)]
    size = float(np.linalg.norm(x - x.mean(axis=0), axis=1).max())
    for signs in itertools.product((1, -1), repeat=4):
        if signs[0] < 0:  # the lines are undirected: (s) and (-s) give the same dependence
            continue
        cols = []
        for i in range(4):
            E = signs[i] * edges[i]
            cols.append(np.concatenate([E, np.cross(x[i], E) / size], axis=1))  # (m, 6)
        W = np.concatenate(cols).T  # (6, 4m)
        # every line present (its weights sum to at least 1; the magnitudes are free: homogeneous)
        res: Any = linprog(np.zeros(4 * pyramid), A_ub=-np.kron(np.eye(4), np.ones(pyramid)),
                           b_ub=-np.ones(4), A_eq=W, b_eq=np.zeros(6), bounds=[(0, None)] * (4 * pyramid),
                           method="highs")
        if res.status == 0:
            lam = np.asarray(res.x).reshape(4, pyramid)
            g = np.stack([signs[i] * lam[i] @ edges[i] for i in range(4)])
            L = np.concatenate([g, np.cross(x, g)], axis=1)
            recip = [abs(float(L[i, :3] @ L[j, 3:] + L[j, :3] @ L[i, 3:])) for i, j in
                     itertools.combinations(range(4), 2)]
            scale = max(float(np.abs(L).max()), 1e-300) ** 2 * max(size, 1.0)
            kind = "concurrent" if max(recip) <= 1e-7 * scale else "pencils or regulus"
            return Condition(True, "prop5", "necessary", f"signs {signs}", None, 0.0,
                             {"lines": L.tolist(), "lines_kind": kind})
    return Condition(False, "prop5", "necessary", "no four dependent lines in the double-sided cones")


def prop6(points: ArrayLike, normals: ArrayLike, mu: float, *, pyramid: int = 8) -> Condition:
    """Proposition 6 (sufficient, 4 fingers): a point in the open internal cones and the tetrahedron.

    The cones are inscribed ``pyramid``-sided pyramids (the condition stays sufficient).
    """
    x, n, th = _check(points, normals, mu, 4)
    A, b = _cone_rows(x, n, th, pyramid)
    rows, rhs = [A], [b]
    for f in itertools.combinations(range(4), 3):
        o = [i for i in range(4) if i not in f][0]
        p, q, r = x[list(f)]
        nn = np.cross(q - p, r - p)
        ln = float(np.linalg.norm(nn))
        if ln <= 1e-12 * float(np.abs(x).max() + 1) ** 2:
            raise InvalidInputError("the four contacts are coplanar (the conditions assume they are not)")
        nn /= ln
        if nn @ (x[o] - p) < 0:
            nn = -nn
        rows.append(nn[None])
        rhs.append(np.array([nn @ p]))
    size = float(np.linalg.norm(x - x.mean(axis=0), axis=1).max())
    t, f0 = _lp_max_slack(np.concatenate(rows), np.concatenate(rhs), size, 3)
    if not t > 1e-9 * size:
        return Condition(False, "prop6", "sufficient",
                         "the internal cones and the tetrahedron have no common point", None, t)
    return Condition(True, "prop6", "sufficient", "common point in the tetrahedron", f0, t)


def _plane_turn(a: FloatArray, b: FloatArray, th: float) -> float:
    """Upper bound on how far the plane spanned by vectors within ``th`` of ``a`` and ``b`` can turn."""
    g = math.acos(float(np.clip(a @ b, -1, 1)))
    lo, hi = g - 2 * th, g + 2 * th
    if lo <= 0 or hi >= math.pi:
        return math.inf
    s = min(math.sin(lo), math.sin(hi))  # sin is concave on (0, pi): its minimum is at an end
    if math.sin(th) >= s:
        return math.inf
    return 2 * math.asin(math.sin(th) / s)


def theta_positively_span(vectors: ArrayLike, theta: float) -> bool:
    """Definition 3, certified: four unit vectors ``theta``-positively span ``R^3``.

    For every choice of the fourth vector ``u4`` and every pair ``(u_i, u_j)`` of the other three, the plane
    spanned by a vector of ``-C_i`` and one of ``-C_j`` (cones of half-angle ``theta``) must leave the cone
    around ``-u_k`` (the remaining one) and the cone around ``u4`` strictly on the same side; the plane's turn
    is bounded (``2 asin(sin theta / sin gamma_min)``), so the test is sufficient, never optimistic.
    """
    U = np.asarray(vectors, dtype=np.float64)
    if U.shape != (4, 3):
        raise InvalidInputError("theta-positive spanning takes four 3D vectors")
    U = U / np.linalg.norm(U, axis=1, keepdims=True)
    for four in range(4):
        rest = [i for i in range(4) if i != four]
        for i, j in itertools.combinations(rest, 2):
            k = [r for r in rest if r not in (i, j)][0]
            a, b = -U[i], -U[j]
            nu = np.cross(a, b)
            ln = float(np.linalg.norm(nu))
            if ln <= 1e-12:
                return False
            nu /= ln
            turn = _plane_turn(a, b, theta)
            if not math.isfinite(turn):
                return False
            sk = float(nu @ -U[k])
            s4 = float(nu @ U[four])
            if sk * s4 <= 0:
                return False
            need = math.sin(theta + turn) if theta + turn < math.pi / 2 else 2.0
            if abs(sk) <= need or abs(s4) <= need:
                return False
    return True


def prop7(points: ArrayLike, normals: ArrayLike, mu: float, *, pyramid: int = 8) -> Condition:
    """Proposition 7 (linear sufficient, 4 fingers): spanning normals and a common point of the cones.

    The normals must ``theta``-positively span (certified); the cones are inscribed pyramids.
    """
    x, n, th = _check(points, normals, mu, 4)
    if not theta_positively_span(n, th):
        return Condition(False, "prop7", "linear sufficient", "the normals do not theta-positively span R^3")
    A, b = _cone_rows(x, n, th, pyramid)
    size = float(np.linalg.norm(x - x.mean(axis=0), axis=1).max())
    t, f0 = _lp_max_slack(A, b, size, 3)
    if not t > 1e-9 * size:
        return Condition(False, "prop7", "linear sufficient", "the internal cones have no common point",
                         None, t)
    return Condition(True, "prop7", "linear sufficient", "theta-positive spanning and a common focus", f0, t)


def prop8(points: ArrayLike, normals: ArrayLike, mu: float, center: ArrayLike, weight: ArrayLike, *,
          pyramid: int = 8) -> Condition:
    """Proposition 8 (3 fingers and gravity): spanning normals and weight, a focus on the weight's half-line.

    The normals and the weight direction must ``theta``-positively span, and the open internal cones
    (inscribed pyramids) meet the half-line ``center + t weight``, ``t >= 0``.
    """
    x, n, th = _check(points, normals, mu, 3)
    c = np.asarray(center, dtype=np.float64)
    g = np.asarray(weight, dtype=np.float64)
    if c.shape != (3,) or g.shape != (3,) or not np.linalg.norm(g) > 0:
        raise InvalidInputError("center and weight are 3-vectors, the weight nonzero")
    g = g / np.linalg.norm(g)
    if not theta_positively_span(np.vstack([n, g]), th):
        return Condition(False, "prop8", "sufficient",
                         "the normals and the weight do not theta-positively span")
    A, b = _cone_rows(x, n, th, pyramid)
    size = float(np.linalg.norm(x - c, axis=1).max())
    # x0 = c + t g: rows a . (c + t g) >= b + s  ->  (a . g) t >= b - a . c + s, and t >= s
    At = np.concatenate([(A @ g)[:, None], [[1.0]]])
    bt = np.concatenate([b - A @ c, [0.0]])
    norm = np.linalg.norm(At, axis=1)
    t, sol = _lp_max_slack(At / norm[:, None], bt / norm, size, 1)
    if not t > 1e-9 * size:
        return Condition(False, "prop8", "sufficient", "the internal cones miss the weight's half-line",
                         None, t)
    return Condition(True, "prop8", "sufficient", "spanning and a focus on the weight's half-line",
                     c + float(sol[0]) * g, t)


# --- force-closure regions of polyhedra (four fingers, Proposition 7) -------------------------------------


@dataclass(frozen=True)
class Region:
    """An independent contact region: any contact chosen in each patch gives force closure.

    Attributes
    ----------
    facets : tuple of int
        Indices into ``mesh.facets``.
    normals : (k, 3) float
        Inward facet normals.
    box_lo, box_hi : (k, 2) float
        The axis-aligned box in each facet's ``(u, v)`` coordinates.
    box_sides : (2k,) float
        Its side lengths (length units); ``min_side`` the smallest (what is maximised).
    patches : (k, 4, 3) float
        Each box's corners in 3D (counter-clockwise in ``(u, v)``).
    focus : (3,) float or None
        The common focus (``method="focus"``): one point in every contact's internal cone for every choice.
    method : str
        ``"vertices"`` (a focus per box vertex: the largest box inside the projected region) or ``"focus"``.
    mu : float
    pyramid : int
    """

    facets: tuple[int, ...]
    normals: FloatArray
    box_lo: FloatArray
    box_hi: FloatArray
    box_sides: FloatArray
    min_side: float
    patches: FloatArray
    focus: FloatArray | None
    method: str
    mu: float
    pyramid: int

    def grasp(self) -> dict[str, Any]:
        """A representative grasp: the patches' centres (a grasp document's contacts)."""
        centres = self.patches.mean(axis=1)
        return {"contacts": [{"point": p.tolist(), "normal": n.tolist(), "mu": self.mu}
                             for p, n in zip(centres, self.normals, strict=True)]}

    def sample(self, count: int, seed: int | None = None) -> FloatArray:
        """``count`` random grasps with every contact uniform in its patch: (count, k, 3)."""
        rng = make_rng(seed)
        r = rng.random((count, len(self.facets), 2))
        P = self.patches
        if P.shape[1] == 2:  # segments (three fingers in a common plane)
            return np.asarray(P[None, :, 0] + r[..., :1] * (P[None, :, 1] - P[None, :, 0]))
        return np.asarray(P[None, :, 0] + r[..., :1] * (P[None, :, 1] - P[None, :, 0])
                          + r[..., 1:] * (P[None, :, 3] - P[None, :, 0]))

    def to_dict(self) -> dict[str, Any]:
        """The CLI's JSON result."""
        return {"facets": list(self.facets), "patches": self.patches.tolist(),
                "normals": self.normals.tolist(), "box_sides": self.box_sides.tolist(),
                "min_side": self.min_side, "method": self.method,
                "focus": None if self.focus is None else self.focus.tolist(), "grasp": self.grasp()}


_CORNERS = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.float64)


def _facet_rows(f: Any, i: int, mesh: Any = None, clearance: float = 0.0) -> tuple[FloatArray, FloatArray]:
    """Half-planes ``A uv >= b`` of a convex facet polygon (raises for a non-convex one).

    With a ``clearance`` (and the ``mesh``), every side lying on a sharp edge of the mesh
    (:func:`polydactyl.fingers.sharp_edges`) moves inward by it.
    """
    if not f.convex:
        raise InvalidInputError(f"facet {i} is not convex (or has holes); force-closure regions need convex "
                                f"facets: split it into convex pieces (e.g. triangulate the mesh's facet)")
    V = np.asarray(f.convex_vertices, dtype=np.float64)
    E = np.roll(V, -1, axis=0) - V
    A = np.stack([-E[:, 1], E[:, 0]], axis=1)  # inward for a counter-clockwise polygon
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    b = np.einsum("ij,ij->i", A, V)
    if clearance > 0 and mesh is not None:
        from .fingers import edge_distance

        mid = f.to_world(V + 0.5 * E)
        scale = float(np.ptp(V, axis=0).max())
        b = b + clearance * (edge_distance(mesh, mid) <= 1e-9 * scale)
    return A, b


def region_box(mesh: Any, facets: tuple[int, ...], mu: float, *, pyramid: int = 8, method: str = "vertices",
               margin: float = 1e-7, clearance: float = 0.0) -> Region | None:
    """The maximal independent contact region of four facets (Proposition 7), or None if there is none.

    The contacts ``x_i = o_i + u_i a_i + v_i b_i`` range over axis-aligned boxes in the facets' ``(u, v)``
    coordinates; the LP maximises the smallest box side subject to: every box inside its facet, and for every
    box vertex (``method="vertices"``, 256 of them) a focus in all four internal cones (inscribed pyramids,
    ``margin`` times the object's size inside them). By convexity of the region, the box's vertices suffice.
    ``method="focus"`` uses one focus for the whole box (a smaller LP, a sufficient variant). The facet
    normals must ``theta``-positively span (else None). With a ``clearance``, the boxes keep that distance
    from the sharp edges (every facet side on one moves inward), so every grasp of the region can be made
    by fingers that size.
    """
    from scipy.optimize import linprog
    from scipy.sparse import csr_matrix

    F = [mesh.facets[i] for i in facets]
    k = len(F)
    if k != 4:
        raise InvalidInputError("regions take four facets (Proposition 7)")
    n = np.array([f.inward_normal for f in F])
    th = math.atan(mu)
    polys = [_facet_rows(f, facets[i], mesh, clearance) for i, f in enumerate(F)]  # refuses non-convex first
    if mu <= 0 or not theta_positively_span(n, th):
        return None
    size = float(mesh.largest_radius)
    eps = margin * size
    pyr = [_pyramid(n[i], th, pyramid, circumscribed=False)[1] for i in range(k)]
    # variables: foci (nf x 3), lo (k x 2), l (k x 2), t
    nf = 4**k if method == "vertices" else 1
    if method not in ("vertices", "focus"):
        raise InvalidInputError("method must be 'vertices' or 'focus'")
    nv = 3 * nf + 4 * k + 1
    lo0, l0, tcol = 3 * nf, 3 * nf + 2 * k, nv - 1
    rows, cols, vals, rhs = [], [], [], []
    r = 0

    def add(entries: list[tuple[int, float]], b: float) -> None:
        nonlocal r
        for c_, v_ in entries:
            rows.append(r)
            cols.append(c_)
            vals.append(v_)
        rhs.append(b)
        r += 1

    # boxes inside the facets: each corner in the polygon
    for i, (A, b) in enumerate(polys):
        for cu, cv in _CORNERS:
            for a, bb in zip(A, b, strict=True):
                add([(lo0 + 2 * i, a[0]), (lo0 + 2 * i + 1, a[1]), (l0 + 2 * i, cu * a[0]),
                     (l0 + 2 * i + 1, cv * a[1])], bb)
    # cones: for each focus and the box corner it serves
    verts = list(itertools.product(range(4), repeat=k)) if method == "vertices" else [None]
    for vi, choice in enumerate(verts):
        for i, f in enumerate(F):
            corners = _CORNERS if choice is None else _CORNERS[[choice[i]]]
            for cu, cv in corners:
                for m in pyr[i]:
                    ma, mb = float(m @ f.a), float(m @ f.b)
                    add([(3 * vi, m[0]), (3 * vi + 1, m[1]), (3 * vi + 2, m[2]), (lo0 + 2 * i, -ma),
                         (lo0 + 2 * i + 1, -mb), (l0 + 2 * i, -cu * ma), (l0 + 2 * i + 1, -cv * mb)],
                        float(m @ f.origin) + eps)
    for j in range(2 * k):  # every side at least t
        add([(l0 + j, 1.0), (tcol, -1.0)], 0.0)
    A_ub: Any = -csr_matrix((vals, (rows, cols)), shape=(r, nv))
    c = np.zeros(nv)
    c[tcol] = -1.0
    bounds = [(-1e3 * size, 1e3 * size)] * (3 * nf) + [(None, None)] * (2 * k) + [(0, None)] * (2 * k) + \
        [(None, 4 * size)]
    res: Any = linprog(c, A_ub=A_ub, b_ub=-np.array(rhs), bounds=bounds, method="highs")
    if res.status != 0 or -res.fun <= 1e-9 * size:
        return None
    z = np.asarray(res.x)
    lo = z[lo0 : lo0 + 2 * k].reshape(k, 2)
    ln = z[l0 : l0 + 2 * k].reshape(k, 2)
    patches = np.stack([F[i].to_world(lo[i] + _CORNERS * ln[i]) for i in range(k)])
    return Region(tuple(facets), n, lo, lo + ln, ln.ravel(), float(ln.min()), patches,
                  z[:3].copy() if method == "focus" else None, method, float(mu), int(pyramid))


def _segment_setup(mesh: Any, facets: tuple[int, ...], mu: float, clearance: float = 0.0
                   ) -> tuple[Any, ...] | None:
    """Proposition 4's fixed-plane setting for a facet triple, or None if its facet-constant conditions fail.

    Returns the facets, their polygons' half-planes, normals, ``theta``, the plane's basis ``e1, e2``, per
    facet the segment map ``(k, t, beta . o)`` (``uv(h, s) = k (h - beta . o) + s t``) and the in-plane
    ``theta/3`` wedges for both signs, and the object's size.
    """
    F = [mesh.facets[i] for i in facets]
    if len(F) != 3:
        raise InvalidInputError("three-finger regions take three facets")
    polys = [_facet_rows(f, facets[i], mesh, clearance) for i, f in enumerate(F)]
    n = np.array([f.inward_normal for f in F])
    th = math.atan(mu)
    if mu <= 0:
        return None
    for i, j in ((0, 1), (0, 2), (1, 2)):
        if math.acos(float(np.clip(n[i] @ n[j], -1, 1))) >= math.pi - 2 * th:
            return None
    beta = np.linalg.svd(n)[2][-1]
    e1 = np.cross(beta, [1.0, 0, 0] if abs(beta[0]) < 0.9 else [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(beta, e1)
    P = np.stack([n @ e1, n @ e2], axis=1)
    ok, _ = _spanning_in_plane(P, th / 3)
    if not ok:
        return None
    # per facet: x = o + u a + v b;  beta . x = h  ->  c . (u, v) = h - beta . o,  c = (beta . a, beta . b)
    geo = []
    for f in F:
        c = np.array([beta @ f.a, beta @ f.b])
        cc = float(c @ c)
        if cc <= 1e-12:
            return None  # facet parallel to the contact plane
        t = np.array([c[1], -c[0]]) / math.sqrt(cc)
        geo.append((c / cc, t, float(beta @ f.origin)))
    wedges = [[_wedge(sg * P[i], th / 3) for sg in (1, -1)] for i in range(3)]
    return F, polys, n, th, e1, e2, geo, wedges, float(mesh.largest_radius)


def _in_plane_maps(f: Any, geo_i: tuple[FloatArray, FloatArray, float], e1: FloatArray, e2: FloatArray
                   ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """In-plane coordinates of a contact ``y_i = const + dh h + ds s`` on its segment."""
    k_, t_, bo = geo_i
    ea = np.array([e1 @ f.a, e2 @ f.a])
    eb = np.array([e1 @ f.b, e2 @ f.b])
    eo = np.array([e1 @ f.origin, e2 @ f.origin])
    dh = k_[0] * ea + k_[1] * eb
    ds = t_[0] * ea + t_[1] * eb
    return eo - bo * dh, dh, ds


def segment_polytope(mesh: Any, facets: tuple[int, ...], mu: float, signs: tuple[int, int, int]
                     ) -> tuple[FloatArray, FloatArray] | None:
    """Proposition 4's polytope of a facet triple and one sign case, in ``(h, s_1, s_2, s_3, y0)``.

    ``A z <= b``: every contact on its facet's segment at height ``h``, and the in-plane focus ``y0`` with
    every ``y0 - y_i`` in the double-sided ``theta/3`` wedge of sign ``signs[i]`` (0: internal, 1:
    external). Its projection onto ``(h, s_1, s_2, s_3)`` (:func:`project_polytope`, ``keep=range(4)``) is the
    three-finger force-closure region of that sign case. None if the triple fails the facet-constant
    conditions or a wedge is empty.
    """
    st = _segment_setup(mesh, facets, mu)
    if st is None:
        return None
    F, polys, n, th, e1, e2, geo, wedges, size = st
    rows, rhs = [], []
    for i, (A, bb) in enumerate(polys):
        k_, t_, bo = geo[i]
        for a, b0 in zip(A, bb, strict=True):  # a . (k (h - bo) + s t) >= b0
            r_ = np.zeros(6)
            r_[0], r_[1 + i] = a @ k_, a @ t_
            rows.append(-r_)
            rhs.append(-(b0 + (a @ k_) * bo))
        wd = wedges[i][signs[i]]
        if wd is None:
            return None
        const, dh, ds = _in_plane_maps(F[i], geo[i], e1, e2)
        for w in wd:  # w . (y0 - const - dh h - ds s) >= 0
            r_ = np.zeros(6)
            r_[4:], r_[0], r_[1 + i] = w, -(w @ dh), -(w @ ds)
            rows.append(-r_)
            rhs.append(-(w @ const))
    return np.array(rows), np.array(rhs)


def region_segments(mesh: Any, facets: tuple[int, ...], mu: float, *, margin: float = 1e-7,
                    clearance: float = 0.0) -> Region | None:
    """Three-finger independent regions by Proposition 4: segments on three facets in one common plane.

    The plane direction ``Pi`` is fixed per triple (the direction most nearly containing the three normals:
    the normal ``beta`` of ``Pi`` is the smallest singular vector of the normals). The contacts lie in the
    plane ``beta . x = h``, each on the segment where it cuts its facet, ``x_i = base_i(h) + s_i t_i``. The
    LP chooses ``h`` and an interval of ``s_i`` per facet, maximising the shortest, such that for each of the
    eight interval vertices a focus in the plane has every ``x0 - x_i`` in the double-sided ``theta/3`` wedge
    (one sign case for all vertices; all eight tried). Any contacts chosen on the three segments (at that
    common height) are force closure. Returns None when the triple fails the angle or spanning conditions or
    has no such segments. ``clearance`` keeps the segments that far from the sharp edges.
    """
    from scipy.optimize import linprog

    st = _segment_setup(mesh, facets, mu, clearance)
    if st is None:
        return None
    F, polys, n, th, e1, e2, geo, wedges, size = st
    eps = margin * size
    # uv(h, s) = k (h - beta . o) + s t ; x(h, s) = o + uv_u a + uv_v b
    # variables: h, lo (3), l (3), foci y (8 x 2), tau   -> 24
    nv = 1 + 3 + 3 + 16 + 1
    best: tuple[float, Any] | None = None
    for signs in itertools.product((0, 1), repeat=3):
        if any(wedges[i][signs[i]] is None for i in range(3)):
            continue
        A_rows: list[FloatArray] = []
        b_rows: list[float] = []

        def row(coef: dict[int, float], rhs: float, A_rows: list[FloatArray] = A_rows,
                b_rows: list[float] = b_rows) -> None:  # sum coef x >= rhs
            r_ = np.zeros(nv)
            for kk, vv in coef.items():
                r_[kk] += vv
            A_rows.append(r_)
            b_rows.append(rhs)

        for i, (A, bb) in enumerate(polys):  # segment ends inside the facet
            k_, t_, bo = geo[i]
            for end in (0.0, 1.0):
                for a, b0 in zip(A, bb, strict=True):  # a . (k (h - bo) + (lo + end l) t) >= b0
                    row({0: float(a @ k_), 1 + i: float(a @ t_), 4 + i: end * float(a @ t_)},
                        b0 + float(a @ k_) * bo)
        for vi, ends in enumerate(itertools.product((0.0, 1.0), repeat=3)):
            for i in range(3):
                const, dh, ds = _in_plane_maps(F[i], geo[i], e1, e2)
                wd = wedges[i][signs[i]]
                assert wd is not None  # checked above
                for w in wd:
                    # w . (y_focus - y_i) >= eps
                    row({7 + 2 * vi: w[0], 8 + 2 * vi: w[1], 0: -float(w @ dh), 1 + i: -float(w @ ds),
                         4 + i: -ends[i] * float(w @ ds)}, float(w @ const) + eps)
        for i in range(3):
            row({4 + i: 1.0, nv - 1: -1.0}, 0.0)
        c = np.zeros(nv)
        c[-1] = -1.0
        bounds = [(None, None)] * 4 + [(0, None)] * 3 + [(-1e3 * size, 1e3 * size)] * 16 + [(None, 4 * size)]
        res: Any = linprog(c, A_ub=-np.array(A_rows), b_ub=-np.array(b_rows), bounds=bounds, method="highs")
        if res.status == 0 and -res.fun > 1e-9 * size and (best is None or -res.fun > best[0]):
            best = (-float(res.fun), np.asarray(res.x))
    if best is None:
        return None
    z = best[1]
    h = float(z[0])
    lo_uv, hi_uv, segs, sides = [], [], [], []
    for i in range(3):
        k_, t_, bo = geo[i]
        a_uv = k_ * (h - bo) + z[1 + i] * t_
        b_uv = k_ * (h - bo) + (z[1 + i] + z[4 + i]) * t_
        lo_uv.append(a_uv)
        hi_uv.append(b_uv)
        segs.append(np.stack([F[i].to_world(a_uv), F[i].to_world(b_uv)]))
        sides.append(float(z[4 + i]))
    return Region(tuple(facets), n, np.array(lo_uv), np.array(hi_uv), np.array(sides), float(min(sides)),
                  np.array(segs), None, "segments", float(mu), 0)


@dataclass(frozen=True)
class RegionSearch:
    """The result of :func:`force_closure_regions`: the best regions and the pruning statistics."""

    results: list[Region]
    stats: dict[str, Any]
    reason: str

    def to_dict(self) -> dict[str, Any]:
        """``{"results": [...], "stats": {...}, "reason": ...}``."""
        return {"results": [r.to_dict() for r in self.results], "stats": self.stats, "reason": self.reason}


def _rescaled(r: Region, c0: FloatArray, s0: float, index: list[int]) -> Region:
    """A region of the unit-size object, in the object's own coordinates and facet numbering."""
    import dataclasses

    return dataclasses.replace(r, facets=tuple(index[i] for i in r.facets),
                               box_lo=r.box_lo * s0, box_hi=r.box_hi * s0, box_sides=r.box_sides * s0,
                               min_side=r.min_side * s0, patches=r.patches * s0 + c0,
                               focus=None if r.focus is None else r.focus * s0 + c0)


def force_closure_regions(obj: Any, *, fingers: int = 4, mu: float = 0.5, pyramid: int = 8, top: int = 5,
                          refine: int | None = None, finger_radius: float | None = None,
                          clearance: float | None = None) -> RegionSearch:
    """Search a polyhedron's facet quadruples for the largest independent force-closure regions.

    Every quadruple of facets is pruned unless its inward normals ``theta``-positively span ``R^3``
    (Definition 3, certified); the survivors get the common-focus box LP (fast), ranked by the smallest box
    side; the best ``refine`` (default ``2 top``) are recomputed with a focus per box vertex (the largest box
    inside the projected region) and the best ``top`` returned.

    Three fingers: the linear sufficient condition (Proposition 4) puts the three contacts in one plane
    parallel to ``Pi``, so its region has no interior in the six contact parameters and there is no box of
    independent contacts; the search says so instead of returning empty boxes.

    ``clearance`` keeps every region (hence every grasp drawn from it, the representative grasp included)
    that far from the sharp edges; ``finger_radius`` is recorded, and representative grasps whose contacts
    are closer than two radii are dropped (with a count in ``stats``). Both default (``None``) to the
    library's finger size, 4% of the object's largest radius (:mod:`polydactyl.fingers`); ``finger_radius=0``
    gives the papers' point fingers.
    """
    fingers = integer(fingers, "fingers", lo=3, hi=4)
    mu = real_scalar(mu, "mu", lo=0.0, hi=1e6)
    pyramid = integer(pyramid, "pyramid", lo=3, hi=1024)
    top = integer(top, "top", lo=1, hi=100_000)
    if refine is not None:
        refine = integer(refine, "refine", lo=1, hi=100_000)
    import time

    from .fingers import FingerSize
    from .objects import load

    o = load(obj)
    if getattr(o, "kind", None) != "mesh":
        raise InvalidInputError(f"force-closure regions need a polyhedral mesh; {getattr(o, 'name', obj)} "
                                f"is a {getattr(o, 'kind', type(o).__name__)}")
    size0 = FingerSize.resolve(o, finger_radius, clearance)
    finger_radius, clearance = size0.radius, size0.clearance
    # the LPs run on the object moved to its centroid and scaled to unit size (HiGHS's tolerances are
    # absolute: at 1e-6 m they swallowed the regions, at 1e6 m from the origin they found none), and the
    # regions are mapped back: every result is invariant under translation and scaling
    c0, s0 = np.asarray(o.centroid, dtype=np.float64), float(o.largest_radius)
    if not (np.allclose(c0, 0.0, atol=1e-12 * s0) and abs(s0 - 1.0) < 1e-12):
        import dataclasses

        unit = dataclasses.replace(o, vertices=(np.asarray(o.vertices) - c0) / s0)
        res = force_closure_regions(unit, fingers=fingers, mu=mu, pyramid=pyramid, top=top, refine=refine,
                                    finger_radius=finger_radius / s0, clearance=clearance / s0)
        res.stats.update(finger_radius=finger_radius, clearance=clearance)
        # facets are regrouped from the scaled vertices and may come in another order: map them by faces
        where = {frozenset(np.asarray(f.faces).tolist()): i for i, f in enumerate(o.facets)}
        index = [where.get(frozenset(np.asarray(f.faces).tolist()), -1) for f in unit.facets]
        if min(index) < 0:  # pragma: no cover - the same faces always group the same way
            raise SolverError("internal: the scaled object's facets differ from the object's; please report")
        return RegionSearch([_rescaled(r, c0, s0, index) for r in res.results], res.stats, res.reason)
    if fingers not in (3, 4):
        raise InvalidInputError("fingers must be 3 or 4")
    if not (math.isfinite(mu) and mu >= 0) or pyramid < 3 or top < 1:
        raise InvalidInputError("mu must be >= 0, pyramid >= 3 and top >= 1")
    facets = o.facets
    stats: dict[str, Any] = {"facets": len(facets), "fingers": fingers, "mu": mu, "pyramid": pyramid}
    if mu == 0:
        return RegionSearch([], stats, "mu = 0: frictionless point contacts have no force-closure region "
                            "(the cones are single rays)")
    if len(facets) < fingers:
        return RegionSearch([], stats, f"the object has {len(facets)} facets; {fingers} fingers need "
                            f"{fingers}")
    for i, f in enumerate(facets):
        _facet_rows(f, i)  # refuse non-convex facets up front, naming them
    from .fingers import FingerSize, min_spacing

    size = FingerSize(finger_radius, clearance)
    stats.update(size.to_dict())

    def spaced(regs: list[Region]) -> list[Region]:
        if size.radius <= 0:
            return regs
        ok = [r for r in regs if min_spacing(r.patches.mean(axis=1)) >= 2 * size.radius]
        stats["too_close"] = stats.get("too_close", 0) + len(regs) - len(ok)
        return ok

    def checked(regs: list[Region]) -> list[Region]:
        """Re-check every certificate independently; drop (and count) a region that fails.

        The region's centre grasp and its patch corners must be force closure by the exact decision on the
        same inscribed pyramids.
        """
        from .closure import force_closure

        ok = []
        for r in regs:
            P = np.concatenate([r.patches.mean(axis=1)[None], np.swapaxes(r.patches, 0, 1)])
            N = np.broadcast_to(r.normals, P.shape)
            if bool(np.all(force_closure(P, N, mu, cone=f"pyramid:{pyramid}").closure)):
                ok.append(r)
        stats["failed_check"] = stats.get("failed_check", 0) + len(regs) - len(ok)
        return ok

    t0 = time.perf_counter()
    if fingers == 3:
        triples = list(itertools.combinations(range(len(facets)), 3))
        regs = [r for r in (region_segments(o, q, mu, clearance=clearance) for q in triples) if r is not None]
        regs = checked(spaced(regs))
        regs.sort(key=lambda r: -r.min_side)
        stats.update(triples=len(triples), with_region=len(regs), seconds=time.perf_counter() - t0)
        reason = "ok" if regs else "no facet triple passes Proposition 4 (angles, spanning, a common focus)"
        return RegionSearch(regs[:top], stats, reason)
    th = math.atan(mu)
    normals = np.array([f.inward_normal for f in facets])
    quads = list(itertools.combinations(range(len(facets)), 4))
    span = [q for q in quads if theta_positively_span(normals[list(q)], th)]
    stats.update(quadruples=len(quads), spanning=len(span))
    cand = []
    for q in span:
        reg = region_box(o, q, mu, pyramid=pyramid, method="focus", clearance=clearance)
        if reg is not None:
            cand.append(reg)
    cand = spaced(cand)
    stats["with_region"] = len(cand)
    cand.sort(key=lambda r: -r.min_side)
    nref = 2 * top if refine is None else refine
    better = []
    for reg in cand[:nref]:
        full = region_box(o, reg.facets, mu, pyramid=pyramid, method="vertices", clearance=clearance)
        better.append(full if full is not None and full.min_side >= reg.min_side * (1 - 1e-9) else reg)
    better = checked(better)
    better.sort(key=lambda r: -r.min_side)
    stats["refined"] = len(better)
    stats["seconds"] = time.perf_counter() - t0
    reason = "ok" if better else ("no facet quadruple's normals theta-positively span R^3" if not span else
                                  "no quadruple has a common focus region")
    return RegionSearch(better[:top], stats, reason)


# --- the lifted polytope of a facet quadruple ---------------------------------------------------------


def region_polytope(mesh: Any, facets: tuple[int, ...], mu: float, *, pyramid: int = 8
                    ) -> tuple[FloatArray, FloatArray]:
    """The Proposition 7 polytope of four facets in ``(x0, u_1, v_1, ..., u_4, v_4)``: ``A y <= b``.

    Rows: every contact inside its (convex) facet, ``x0 - x_i`` in the inscribed pyramid of every contact.
    Its projection onto the ``(u_i, v_i)`` is the force-closure region of the facets (when their normals
    ``theta``-positively span); :func:`region_box` finds the largest box inside that projection without
    computing it.
    """
    F = [mesh.facets[i] for i in facets]
    k = len(F)
    th = math.atan(mu)
    rows, rhs = [], []
    for i, f in enumerate(F):
        Ap, bp = _facet_rows(f, facets[i])
        for a, bb in zip(Ap, bp, strict=True):  # a . uv >= bb
            r_ = np.zeros(3 + 2 * k)
            r_[3 + 2 * i : 5 + 2 * i] = -a
            rows.append(r_)
            rhs.append(-bb)
        _, Fm = _pyramid(f.inward_normal, th, pyramid, circumscribed=False)
        for m in Fm:  # m . (x0 - o - u a - v b) >= 0
            r_ = np.zeros(3 + 2 * k)
            r_[:3] = -m
            r_[3 + 2 * i] = m @ f.a
            r_[4 + 2 * i] = m @ f.b
            rows.append(r_)
            rhs.append(-(m @ f.origin))
    return np.array(rows), np.array(rhs)


def region_projection(mesh: Any, facets: tuple[int, ...], mu: float, *, pyramid: int = 8,
                      max_lps: int = 2_000_000) -> Projection:
    """The whole four-finger force-closure region of ``facets`` in ``(u_1, v_1, ..., u_4, v_4)``.

    The projection of :func:`region_polytope` onto the eight contact parameters, in both representations
    (:func:`project_polytope`, outer method). Any contact parameters inside it give a force-closure grasp
    when the facet normals ``theta``-positively span (:func:`theta_positively_span`). The output grows fast
    with the pyramid: the best icosahedron quadruple at mu 0.2 has 152 facets and 6,556 vertices with
    4-sided pyramids (about 3 s), 934 facets and 50,753 vertices with 8-sided ones (about a minute).

    Raises
    ------
    InvalidInputError
        Not four facets, a region without interior (e.g. ``mu = 0``), or more than ``max_lps`` LPs.
    """
    if len(facets) != 4:
        raise InvalidInputError(f"region_projection takes four facets, got {len(facets)}")
    A, b = region_polytope(mesh, tuple(facets), mu, pyramid=pyramid)
    return project_polytope(A, b, range(3, 11), max_lps=max_lps)
