r"""Reactive grasping: minimal-area enclosing triangles and their midpoint grasps (docs/theory.md, section 8).

**Klee's property.** A locally minimal triangle enclosing a convex body touches it at the midpoint of every
side. The global minimum for a convex n-gon is found in O(n) (O'Rourke, Aggarwal, Maddila, Baldwin 1986;
:mod:`polydactyl._triangle`), here in float64 with tolerances relative to the polygon's size, so that it works
from 1e-6 to 1e6 and on hulls of a million vertices (OpenCV's float32 version with absolute tolerances does
not). Non-convex input goes through its convex hull; smooth convex curves through a polygon *circumscribed*
from their support function (so the triangle encloses the curve itself).

**Midpoint grasps.** The three midpoints with the inward side normals form a grasp whose normal lines (the
perpendicular bisectors of the sides) meet at the circumcentre: a frictionless planar equilibrium whose
forces positively span the plane of forces, and force closure for any ``mu > 0``.

**Groping.** :func:`grope` simulates the sensor-only three-finger hand; its controller receives only a
:class:`Sensors` object (ray distances and nearest-point boundary angles), so "no a priori computation on a
model" holds by construction.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._triangle import brute_force_triangle, convex_ccw, finish, min_triangle_cw, prepare
from ._typing import ArrayLike, FloatArray
from ._validate import integer, real_array, real_scalar
from .closure import ClosureResult, EquilibriumResult, equilibrium, force_closure
from .errors import DegenerateGeometryError, InvalidInputError, SolverError

__all__ = ["EnclosingTriangle", "min_enclosing_triangle"]


@dataclass(frozen=True)
class EnclosingTriangle:
    """A minimal-area triangle enclosing a convex polygon (or a smooth convex curve).

    Attributes
    ----------
    vertices : (3, 2) float
        Counter-clockwise.
    area : float
    midpoints : (3, 2) float
        Side ``k`` runs from ``vertices[k]`` to ``vertices[k + 1]``.
    normals : (3, 2) float
        Inward unit normals of the sides.
    hull : (n, 2) float
        The convex polygon that was enclosed (counter-clockwise).
    midpoint_gap : float
        Largest distance from a midpoint to the hull's boundary, relative to the hull's size (Klee: 0).
    candidates : int
        Locally minimal triangles the sweep validated.
    method : str
        ``linear`` (the O(n) sweep), ``brute-force`` (fallback on small inputs) or ``itself`` (a triangle).
    source : str
        What was enclosed.
    """

    vertices: FloatArray
    area: float
    midpoints: FloatArray
    normals: FloatArray
    hull: FloatArray = field(repr=False)
    midpoint_gap: float = 0.0
    candidates: int = 0
    method: str = "linear"
    source: str = "points"

    @property
    def circumcenter(self) -> FloatArray:
        """Where the three normal lines (perpendicular bisectors) meet."""
        a, b, c = self.vertices
        d = 2 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
        ux = ((a @ a) * (b[1] - c[1]) + (b @ b) * (c[1] - a[1]) + (c @ c) * (a[1] - b[1])) / d
        uy = ((a @ a) * (c[0] - b[0]) + (b @ b) * (a[0] - c[0]) + (c @ c) * (b[0] - a[0])) / d
        return np.array([ux, uy])

    def grasp(self, mu: float = 0.1) -> tuple[EquilibriumResult, ClosureResult]:
        """Certify the midpoint grasp: frictionless equilibrium, and force closure with friction ``mu``."""
        if not mu > 0:
            raise InvalidInputError(f"the closure check needs mu > 0, got {mu!r}")
        eq = equilibrium(self.midpoints, self.normals)
        fc = force_closure(self.midpoints, self.normals, mu)
        return eq, fc

    def to_dict(self, mu: float = 0.1) -> dict[str, Any]:
        """``{"vertices", "area", "midpoints", "grasp": {...}}`` (the CLI's document)."""
        eq, fc = self.grasp(mu)
        return {
            "vertices": self.vertices.tolist(),
            "area": self.area,
            "midpoints": self.midpoints.tolist(),
            "midpoint_gap": self.midpoint_gap,
            "method": self.method,
            "source": self.source,
            "hull_vertices": int(len(self.hull)),
            "grasp": {
                "dimension": 2,
                "contacts": [{"point": p.tolist(), "normal": n.tolist(), "force": float(f)}
                             for p, n, f in zip(self.midpoints, self.normals, np.asarray(eq.forces),
                                                strict=True)],
                "concurrency": self.circumcenter.tolist(),
                "equilibrium": bool(eq.equilibrium),
                "frictionless_force_closure": bool(eq.closure),
                "mu": mu,
                "force_closure": bool(fc.closure),
                "margin": float(fc.margin),
            },
        }


def _points_of(obj: Any, samples: int) -> tuple[FloatArray, str]:
    from .objects import load
    from .objects.polygon import Polygon
    from .objects.smooth import Curve

    if isinstance(obj, str):
        obj = load(obj)
    if isinstance(obj, Polygon):
        return np.asarray(obj.vertices, dtype=np.float64), obj.name
    if isinstance(obj, Curve):
        # circumscribed polygon: consecutive support lines x . u_k = h(u_k) intersected
        th = np.linspace(0.0, 2 * np.pi, samples, endpoint=False)
        u = np.c_[np.cos(th), np.sin(th)]
        h = np.asarray(obj.support(u))
        u2 = np.roll(u, -1, axis=0)
        h2 = np.roll(h, -1)
        det = u[:, 0] * u2[:, 1] - u[:, 1] * u2[:, 0]
        x = (h * u2[:, 1] - h2 * u[:, 1]) / det
        y = (u[:, 0] * h2 - u2[:, 0] * h) / det
        return np.c_[x, y], f"{obj.name} (circumscribed {samples}-gon)"
    if hasattr(obj, "dimension") and getattr(obj, "dimension", 2) != 2:
        raise InvalidInputError("enclosing triangles are planar: give 2D points, a polygon or a curve")
    try:
        P = np.array(obj, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"expected (m, 2) points, a polygon, a smooth curve or a spec string, got {type(obj).__name__}"
        ) from None
    return P, "points"


def min_enclosing_triangle(obj: Any, *, samples: int = 4096, tol: float = 1e-9) -> EnclosingTriangle:
    """The minimal-area triangle enclosing points, a polygon (its hull) or a smooth convex curve.

    Parameters
    ----------
    obj : (m, 2) array-like, Polygon, Curve or str
        Points (their convex hull is enclosed), a polygon (its convex hull), a smooth curve (a circumscribed
        ``samples``-gon from its support function; the curve should be convex), or a spec / path.
    samples : int
        Support directions for smooth curves.
    tol : float
        Relative tolerance (times the hull's size) of Klee's midpoint validation.

    Returns
    -------
    EnclosingTriangle

    Raises
    ------
    InvalidInputError
        NaN or inf, wrong shape, fewer than 3 distinct points.
    DegenerateGeometryError
        All points collinear (every enclosing triangle is degenerate; none is minimal).

    Examples
    --------
    >>> import polydactyl as pd
    >>> t = pd.min_enclosing_triangle([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> round(t.area, 12)
    2.0
    """
    from scipy.spatial import ConvexHull, QhullError

    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not (0 <= tol <= 1e-3):
        # a NaN tolerance passed every validation and returned a triangle that did not enclose the points
        raise InvalidInputError(f"tol must be a relative tolerance in [0, 1e-3], got {tol!r}")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or not 8 <= samples <= 10**6:
        raise InvalidInputError(f"samples must be an integer in [8, 1000000], got {samples!r}")
    P, source = _points_of(obj, int(samples))
    if P.ndim != 2 or P.shape[1] != 2:
        raise InvalidInputError(f"points must have shape (m, 2), got {P.shape}")
    if len(P) < 3:
        raise InvalidInputError(f"an enclosing triangle needs at least 3 distinct points, got {len(P)}")
    P = np.ascontiguousarray(P)
    finite, cx, cy, size = prepare(P)
    if not finite:
        raise InvalidInputError("points contain NaN or inf; remove them")
    center = np.array([cx, cy])
    Q = P - center
    orient = convex_ccw(Q)  # already a convex polygon in order: no hull needed
    if orient != 0:
        H = Q if orient > 0 else Q[::-1]
    else:
        try:
            H = Q[ConvexHull(Q).vertices]  # counter-clockwise, collinear points dropped
        except QhullError:
            if len(np.unique(P, axis=0)) < 3:
                raise InvalidInputError(
                    f"an enclosing triangle needs at least 3 distinct points, got {len(np.unique(P, axis=0))}"
                ) from None
            raise DegenerateGeometryError(
                "all points are collinear: every enclosing triangle is degenerate "
                "(give points spanning the plane)"
            ) from None
        sv = np.linalg.svd(H - H.mean(axis=0), compute_uv=False)
        if sv[-1] <= 1e-12 * sv[0]:
            raise DegenerateGeometryError(
                "all points are (numerically) collinear: no enclosing triangle is minimal"
            )
    if len(H) == 3:
        T, area, cand, method = H.copy(), 0.5 * abs(_cross2(H[1] - H[0], H[2] - H[0])), 0, "itself"
    else:
        cw = np.ascontiguousarray(H[::-1])
        T, area, cand = min_triangle_cw(cw, tol * size, 1e-15 * size)
        method = "linear"
        if not np.isfinite(area):
            if len(H) > 200:
                raise SolverError(
                    f"the linear sweep validated no triangle on a {len(H)}-vertex hull (please report this)"
                )
            T, area = brute_force_triangle(cw, tol * size)
            method = "brute-force"
    V, mids, nrm, gap = finish(np.ascontiguousarray(T), np.ascontiguousarray(H))
    return EnclosingTriangle(V + center, float(area), mids + center, nrm, H + center, float(gap) / size,
                             int(cand), method, source)


def _cross2(u: FloatArray, v: FloatArray) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


# ----------------------------------------------------------------------------- sensor-only hands


class Sensors:
    """What a finger can sense of an object it cannot see: the only access the groping controllers get.

    Built from the object (a convex polygon, or a smooth convex curve through a dense inscribed polygon of
    ``samples`` vertices, i.e. sensing to about ``(pi / samples)^2 / 2`` of its size); the controllers
    receive this object and call its methods, never the geometry.
    """

    def __init__(self, obj: Any, samples: int = 16384) -> None:
        from scipy.spatial import ConvexHull

        from .objects import load
        from .objects.polygon import Polygon
        from .objects.smooth import Curve

        o = load(obj) if isinstance(obj, str) else obj
        if getattr(o, "dimension", 2) != 2:
            raise InvalidInputError(
                f"{getattr(o, 'name', 'the object')} is {o.dimension}D; the groping hand and the reactive "
                "jaws work in the plane: give a polygon, a smooth curve or 2D points (`polydactyl shapes`)")
        if isinstance(o, Curve):
            V = np.asarray(o.point(np.linspace(0.0, o.period, samples, endpoint=False)), dtype=np.float64)
        elif isinstance(o, Polygon):
            V = np.asarray(o.vertices, dtype=np.float64)
        else:
            from ._validate import real_array

            V = real_array(o, "points", ndim=2, last=2, what="an (m, 2) array of points")
            if len(V) < 3:
                raise InvalidInputError(f"points: need at least 3 points in the plane, got {len(V)}")
        self.__V = V[ConvexHull(V).vertices]  # counter-clockwise; private to the sensors
        self.name = str(getattr(o, "name", "points"))
        self.readings = 0

    @property
    def size(self) -> float:
        """The workspace scale the hand is told (the object's radius about its bounding-box centre)."""
        V = self.__V
        c = 0.5 * (V.max(axis=0) + V.min(axis=0))
        return float(np.linalg.norm(V - c, axis=1).max())

    def ray(self, origin: ArrayLike, direction: ArrayLike) -> float:
        """Distance from ``origin`` along ``direction`` to the object's boundary (``inf``: no hit)."""
        self.readings += 1
        o = np.asarray(origin, dtype=np.float64)
        d = np.asarray(direction, dtype=np.float64)
        d = d / np.linalg.norm(d)
        A = self.__V
        E = np.roll(A, -1, axis=0) - A
        den = d[0] * E[:, 1] - d[1] * E[:, 0]
        w = A - o
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (w[:, 0] * E[:, 1] - w[:, 1] * E[:, 0]) / den
            u = (w[:, 0] * d[1] - w[:, 1] * d[0]) / den
        ok = (den != 0) & (u >= -1e-12) & (u <= 1 + 1e-12) & (s >= 0)
        return float(s[ok].min()) if np.any(ok) else float("inf")

    def jaw(self, direction: ArrayLike) -> FloatArray:
        """Where a flat jaw closing against ``-direction`` (its pad perpendicular to it) first touches.

        A vertex, or the middle of an edge the pad lies flush on.
        """
        self.readings += 1
        d = np.asarray(direction, dtype=np.float64)
        d = d / np.linalg.norm(d)
        A = self.__V
        h = A @ d
        top = h.max()
        on = np.flatnonzero(h >= top - 1e-12 * (np.abs(h).max() + 1e-300))
        return np.asarray(A[on].mean(axis=0))

    def nearest(self, point: ArrayLike) -> tuple[float, float]:
        """Distance to the nearest boundary point and the boundary's angle there.

        The angle is the counter-clockwise boundary direction; at a vertex, that of the supporting line
        perpendicular to the direction from the vertex to ``point``.
        """
        self.readings += 1
        x = np.asarray(point, dtype=np.float64)
        A = self.__V
        E = np.roll(A, -1, axis=0) - A
        t = np.clip(np.einsum("ij,ij->i", x - A, E) / np.einsum("ij,ij->i", E, E), 0.0, 1.0)
        Q = A + t[:, None] * E
        dist = np.linalg.norm(Q - x, axis=1)
        k = int(np.argmin(dist))
        if 0.0 < t[k] < 1.0 or dist[k] == 0.0:
            return float(dist[k]), float(np.arctan2(E[k, 1], E[k, 0]))
        r = x - Q[k]
        return float(dist[k]), float(np.arctan2(-r[0], r[1]))


def _lines_triangle(C: FloatArray, ang: FloatArray) -> FloatArray | None:
    """The triangle of the lines through ``C[k]`` at ``ang[k]`` (vertex k opposite line k; None: parallel)."""
    T = np.empty((3, 2))
    for k in range(3):
        i, j = (k + 1) % 3, (k + 2) % 3
        di = np.array([np.cos(ang[i]), np.sin(ang[i])])
        dj = np.array([np.cos(ang[j]), np.sin(ang[j])])
        den = di[0] * dj[1] - di[1] * dj[0]
        if abs(den) < 1e-12:
            return None
        w = C[j] - C[i]
        T[k] = C[i] + ((w[0] * dj[1] - w[1] * dj[0]) / den) * di
    return T


def _area(T: FloatArray) -> float:
    return 0.5 * abs((T[1, 0] - T[0, 0]) * (T[2, 1] - T[0, 1]) - (T[1, 1] - T[0, 1]) * (T[2, 0] - T[0, 0]))


@dataclass(frozen=True)
class GropeResult:
    """The trajectory of the groping hand.

    Attributes
    ----------
    trajectory : list of dict
        Per step: ``triangle (3, 2)``, ``area``, ``fingers (3, 2)`` (contacts), ``gaps (3,)`` (sensed distance
        of each side's midpoint from the object, relative to the size).
    final : dict
        The last triangle, its area, the largest gap, whether it converged, the global minimum area and how
        far above it the hand ended.
    phase1_pivots : int
        Pivots Phase 1 needed because its first triangle was unbounded.
    readings : int
        Sensor readings used.
    schedule : str
    """

    trajectory: list[dict[str, Any]]
    final: dict[str, Any]
    phase1_pivots: int
    readings: int
    schedule: str

    def to_dict(self) -> dict[str, Any]:
        """``{"trajectory": [...], "final": {...}}`` (the CLI's document)."""
        return {
            "trajectory": [{"triangle": s["triangle"].tolist(), "area": s["area"],
                            "fingers": s["fingers"].tolist()} for s in self.trajectory],
            "final": self.final, "phase1_pivots": self.phase1_pivots, "readings": self.readings,
            "schedule": self.schedule,
        }


class _Hand:
    """The groping controller: it holds only contacts, side angles and a :class:`Sensors`."""

    def __init__(self, sensors: Sensors, tol: float) -> None:
        self.s = sensors
        self.size = sensors.size
        self.eps = 1e-7 * self.size
        self.tol = tol

    def supporting(self, c: FloatArray, ang: float) -> bool:
        """Whether the line through contact c at angle ang is supporting (the object stays on its left)."""
        t = np.array([np.cos(ang), np.sin(ang)])
        n_out = np.array([t[1], -t[0]])
        for sgn in (1.0, -1.0):
            start = c + sgn * 4 * self.eps * t + 0.5 * self.eps * n_out
            if np.isfinite(self.s.ray(start, sgn * t)):
                return False
        return True

    def gaps(self, T: FloatArray) -> FloatArray:
        return np.array([self.s.nearest(0.5 * (T[(k + 1) % 3] + T[(k + 2) % 3]))[0] for k in range(3)])

    def candidates(self, C: FloatArray, ang: FloatArray, k: int, T: FloatArray,
                   step: float) -> list[tuple[FloatArray, float]]:
        """Moves of finger k toward its side's midpoint: slide-and-retouch, or pivot about a vertex."""
        t = np.array([np.cos(ang[k]), np.sin(ang[k])])
        inward = np.array([-t[1], t[0]])
        m = 0.5 * (T[(k + 1) % 3] + T[(k + 2) % 3])
        off = float((m - C[k]) @ t)
        out: list[tuple[FloatArray, float]] = []
        probe = C[k] + step * off * t - 0.02 * self.size * inward
        d = self.s.ray(probe, inward)
        if np.isfinite(d):
            c2 = probe + d * inward
            _, a2 = self.s.nearest(c2 - self.eps * inward)
            if self.supporting(c2, a2):
                out.append((c2, a2))
        for sgn in (1.0, -1.0):  # pivot about the contact (only at a vertex does the line stay supporting)
            a2 = ang[k] + sgn * step * 0.2
            if self.supporting(C[k], a2):
                out.append((C[k].copy(), a2))
        return out

    def slide_to_vertex(self, c: FloatArray, ang: float, direction: float, max_len: float) -> FloatArray:
        """Slide a flush side's contact toward ``direction`` (+1/-1) to the end of its edge.

        At most ``max_len``; bisection on 'the object is still right under the side'.
        """
        t = direction * np.array([np.cos(ang), np.sin(ang)])
        inward = np.array([-np.sin(ang), np.cos(ang)])
        stand = 0.02 * self.size
        lo, hi = 0.0, max_len
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            d = self.s.ray(c + mid * t - stand * inward, inward)
            if np.isfinite(d) and abs(d - stand) < 1e-9 * self.size:
                lo = mid
            else:
                hi = mid
        return c + lo * t


def grope(obj: Any, *, center: ArrayLike | None = None, rotation: float = 0.0, schedule: str = "synchronous",
          tol: float = 1e-6, max_steps: int = 2000, samples: int = 16384) -> GropeResult:
    """Simulate the three-finger groping hand (Mishra–Teichmann) on an object it can only sense.

    Phase 1: the fingers close along three lines 120 degrees apart through ``center`` (rotated by
    ``rotation``) until they touch; the supporting lines at the contacts form the first triangle. If it is
    unbounded (two contacts on parallel edges) one of those fingers slides along its edge to a vertex and
    pivots there. Phase 2: each finger moves its side toward the midpoint of the side — sliding along the
    side and re-touching the object, or pivoting about a vertex contact — keeping a move only when the area
    shrinks and the side stays a supporting line; it stops when every side's midpoint touches the object
    (sensed gaps at most ``tol`` of the size): a locally minimal triangle (Klee). The controller reads only
    :class:`Sensors` (ray distances and nearest-point boundary angles), never the object.

    Parameters
    ----------
    obj : Polygon, Curve, (m, 2) points or str
        A convex object (non-convex input is sensed through its convex hull).
    center : (2,) float, optional
        Where the approach lines meet (inside the object); default the workspace centre the hand is told.
    rotation : float
        Angle of the first approach line, radians.
    schedule : {"synchronous", "asynchronous"}
        All fingers move each step, or one at a time in turn.
    tol : float
    max_steps : int
    samples : int
        Sensing resolution of smooth curves.

    Returns
    -------
    GropeResult
    """
    rotation = real_scalar(rotation, "rotation")
    tol = real_scalar(tol, "tol", lo=0.0, hi=1e-2, lo_open=True)
    max_steps = integer(max_steps, "max_steps", lo=1, hi=1_000_000)
    samples = integer(samples, "samples", lo=8, hi=1_000_000)
    if center is not None:
        center = real_array(center, "center", ndim=1, last=2, what="a 2D point (x, y)")
    if schedule not in ("synchronous", "asynchronous"):
        raise InvalidInputError(f"schedule must be 'synchronous' or 'asynchronous', got {schedule!r}")
    sensors = Sensors(obj, samples)
    palm = None if center is None else np.asarray(center, dtype=np.float64)
    res = _grope(_Hand(sensors, tol), palm, float(rotation), schedule, int(max_steps))
    glob = min_enclosing_triangle(obj)
    res.final["global_minimum_area"] = glob.area
    res.final["above_global_minimum"] = res.final["area"] / glob.area - 1.0
    return res


def _grope(hand: _Hand, palm: FloatArray | None, rotation: float, schedule: str,
           max_steps: int) -> GropeResult:
    s = hand.s
    size = hand.size
    O = np.zeros(2) if palm is None else palm  # noqa: E741 - the paper's name for the hand's centre
    R = 4.0 * size
    C = np.empty((3, 2))
    ang = np.empty(3)

    def close(rot: float) -> None:
        for k in range(3):
            d = np.array([np.cos(rot + 2 * np.pi * k / 3), np.sin(rot + 2 * np.pi * k / 3)])
            dist = s.ray(O + R * d, -d)
            if not np.isfinite(dist):
                raise InvalidInputError(
                    "a finger closed without touching: the hand's centre is outside the object"
                )
            C[k] = O + (R - dist) * d
            _, ang[k] = s.nearest(C[k] + hand.eps * d)

    close(rotation)
    pivots = 0
    T = _lines_triangle(C, ang)
    for _ in range(40):
        if T is not None and _encloses_point(T, O):
            break
        par = [k for k in range(3) if abs(np.sin(ang[k] - ang[(k + 1) % 3])) < 1e-9
               or abs(np.sin(ang[k] - ang[(k + 2) % 3])) < 1e-9]
        if not par:
            # a bounded triangle on the wrong side of the palm: turn the approach lines a little
            rotation += np.deg2rad(10.0)
            close(rotation)
            T = _lines_triangle(C, ang)
            pivots += 1
            continue
        # two sides parallel: slide one of those fingers along its edge to a vertex and pivot there
        k = par[-1]
        C[k] = hand.slide_to_vertex(C[k], ang[k], 1.0, 2.0 * size)
        ang[k] += np.deg2rad(5.0)
        if not hand.supporting(C[k], ang[k]):
            ang[k] -= np.deg2rad(10.0)
        pivots += 1
        T = _lines_triangle(C, ang)
    if T is None or not _encloses_point(T, O):
        raise SolverError("Phase 1 could not form a bounded enclosing triangle")
    area = _area(T)
    g = hand.gaps(T)
    traj = [{"triangle": T.copy(), "area": area, "fingers": C.copy(), "gaps": g / size}]
    step = np.ones(3)
    turn = 0
    escapes = 0
    for _ in range(max_steps):
        if np.max(g) <= hand.tol * size:
            # every midpoint touches (Klee's condition): a critical triangle, not always a local minimum
            # (the regular hexagon's sides on alternate edges). Pivot a flush side about an end of its edge;
            # if that shrinks the triangle, go on from there.
            esc = _escape(hand, C, ang, area, O) if escapes < 50 else None
            if esc is None:
                break
            area, C, ang, T = esc
            escapes += 1
            step = np.ones(3)
            g = hand.gaps(T)
            traj.append({"triangle": T.copy(), "area": area, "fingers": C.copy(), "gaps": g / size})
            continue
        movers = [k for k in range(3) if g[k] > hand.tol * size]
        if schedule == "asynchronous":
            movers = [movers[turn % len(movers)]]
            turn += 1
        moved = False
        for k in movers:
            for _ in range(30):
                best = None
                for c2, a2 in hand.candidates(C, ang, k, T, step[k]):
                    C2, A2 = C.copy(), ang.copy()
                    C2[k], A2[k] = c2, a2
                    T2 = _lines_triangle(C2, A2)
                    if T2 is None or not _encloses_point(T2, O):
                        continue
                    a_new = _area(T2)
                    if a_new < area and (best is None or a_new < best[0]):
                        best = (a_new, C2, A2, T2)
                if best is not None:
                    area, C, ang, T = best
                    step[k] = min(1.0, 2 * step[k])
                    moved = True
                    break
                # a flush side cannot pivot about an edge's interior point: first slide the contact along
                # the edge toward the midpoint, to the vertex it ends at (the area does not change)
                tk = np.array([np.cos(ang[k]), np.sin(ang[k])])
                m = 0.5 * (T[(k + 1) % 3] + T[(k + 2) % 3])
                off = float((m - C[k]) @ tk)
                if not hand.supporting(C[k], ang[k] + 1e-4) and not hand.supporting(C[k], ang[k] - 1e-4):
                    c2 = hand.slide_to_vertex(C[k], ang[k], np.sign(off), abs(off))
                    if np.linalg.norm(c2 - C[k]) > 1e-9 * size:
                        C = C.copy()
                        C[k] = c2
                        moved = True
                        step[k] = 1.0
                        break
                step[k] *= 0.5
                if step[k] < 1e-12:
                    break
        g = hand.gaps(T)
        traj.append({"triangle": T.copy(), "area": area, "fingers": C.copy(), "gaps": g / size})
        if not moved:
            break
    final = {"triangle": T.tolist(), "area": area, "fingers": C.tolist(),
             "midpoint_gap": float(np.max(g) / size), "steps": len(traj) - 1,
             "converged": bool(np.max(g) <= hand.tol * size), "escapes": escapes}
    return GropeResult(traj, final, pivots, s.readings, schedule)


def _escape(hand: _Hand, C: FloatArray, ang: FloatArray, area: float,
            O: FloatArray) -> tuple[float, FloatArray, FloatArray, FloatArray] | None:  # noqa: E741
    """A smaller enclosing triangle near a critical one, or None if every nearby move grows it.

    Klee's midpoint condition makes a triangle critical, not minimal: the regular hexagon has a critical
    triangle whose sides each touch a vertex at their midpoints, where every single-side pivot grows the
    area but turning all three sides together shrinks it. So the sides move jointly: each side keeps its
    line, pivots about its contact (at a vertex), or slides to an end of its edge and pivots there; every
    combination is tried for a few pivot angles, and the smallest area below the current one is returned.
    """
    import itertools

    best: tuple[float, FloatArray, FloatArray, FloatArray] | None = None
    for da in (0.01, 0.05, 0.2):
        options: list[list[tuple[FloatArray, float]]] = []
        for k in range(3):
            opts = [(C[k], float(ang[k]))]
            flush = not (hand.supporting(C[k], ang[k] + 1e-4) or hand.supporting(C[k], ang[k] - 1e-4))
            pivots = ([hand.slide_to_vertex(C[k], ang[k], d, 2.0 * hand.size) for d in (1.0, -1.0)] if flush
                      else [C[k]])
            for c in pivots:
                for sgn in (1.0, -1.0):
                    if hand.supporting(c, ang[k] + sgn * da):
                        opts.append((c, float(ang[k] + sgn * da)))
            options.append(opts)
        for combo in itertools.product(*options):
            if all(c is C[k] and a == ang[k] for k, (c, a) in enumerate(combo)):
                continue
            C2 = np.array([c for c, _ in combo])
            A2 = np.array([a for _, a in combo])
            T2 = _lines_triangle(C2, A2)
            if T2 is None or not _encloses_point(T2, O):
                continue
            a_new = _area(T2)
            if a_new < area * (1.0 - 1e-9) and (best is None or a_new < best[0]):
                best = (a_new, C2, A2, T2)
        if best is not None:
            return best
    return best


def _encloses_point(T: FloatArray, p: FloatArray) -> bool:
    v = [(T[(k + 1) % 3, 0] - T[k, 0]) * (p[1] - T[k, 1]) - (T[(k + 1) % 3, 1] - T[k, 1]) * (p[0] - T[k, 0])
         for k in range(3)]
    return bool(all(x > 0 for x in v) or all(x < 0 for x in v))


@dataclass(frozen=True)
class JawResult:
    """The outcome of the reactive parallel-jaw gripper.

    Attributes
    ----------
    points : (2, 2) float
        The two jaw contacts.
    normals : (2, 2) float
        The jaws' pushing directions (inward normals of their pads).
    direction : float
        Final closing direction (radians).
    directions : list of float
        The closing direction at every step.
    converged : bool
        The chord between the contacts is parallel to the closing direction (within ``tol``).
    readings : int
    """

    points: FloatArray
    normals: FloatArray
    direction: float
    directions: list[float]
    converged: bool
    readings: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"points": self.points.tolist(), "normals": self.normals.tolist(), "direction": self.direction,
                "directions": self.directions, "converged": self.converged, "readings": self.readings}


def parallel_jaw(obj: Any, *, direction: float = 0.0, tol: float = 1e-9, max_steps: int = 500,
                 samples: int = 16384) -> JawResult:
    """The reactive parallel-jaw gripper: close, feel where the jaws touch, turn the jaws toward the chord.

    Both jaws close along ``d``; their contacts ``p+`` (the jaw on the ``+d`` side) and ``p-`` are where the
    pads first touch. If the chord ``p+ - p-`` is not along ``d`` the grip would twist, so the hand turns
    ``d`` halfway toward the chord and closes again. A fixed point has the chord along the closing direction
    with both pads perpendicular to it: an antipodal grip (on an ellipse, the major axis). Only
    :class:`Sensors` readings are used.

    Parameters
    ----------
    obj : Polygon, Curve, points or str
    direction : float
        Initial closing direction (radians).
    tol : float
        Angle (radians) between chord and closing direction accepted as parallel.
    max_steps, samples : int

    Returns
    -------
    JawResult
    """
    direction = real_scalar(direction, "direction")
    tol = real_scalar(tol, "tol", lo=0.0, hi=1e-2, lo_open=True)
    max_steps = integer(max_steps, "max_steps", lo=1, hi=1_000_000)
    samples = integer(samples, "samples", lo=8, hi=1_000_000)
    sensors = Sensors(obj, samples)
    th = float(direction)
    dirs = [th]
    converged = False
    for _ in range(int(max_steps)):
        d = np.array([np.cos(th), np.sin(th)])
        p_plus = sensors.jaw(d)
        p_minus = sensors.jaw(-d)
        ch = p_plus - p_minus
        phi = float(np.arctan2(ch[1], ch[0]))
        err = float(np.arctan2(np.sin(phi - th), np.cos(phi - th)))
        if abs(err) <= tol:
            converged = True
            break
        th = th + 0.5 * err
        dirs.append(th)
    d = np.array([np.cos(th), np.sin(th)])
    pts = np.stack([sensors.jaw(d), sensors.jaw(-d)])
    return JawResult(pts, np.stack([-d, d]), th, dirs, converged, sensors.readings)
