r"""Reactive grasping: minimal-area enclosing triangles and their midpoint grasps (THEORY.md section 8).

**Klee's property.** A locally minimal triangle enclosing a convex body touches it at the midpoint of every
side. The global minimum for a convex n-gon is found in O(n) (O'Rourke, Aggarwal, Maddila, Baldwin 1986;
:mod:`polydactyl._triangle`), here in float64 with tolerances relative to the polygon's size, so that it works
from 1e-6 to 1e6 and on hulls of a million vertices (OpenCV's float32 version with absolute tolerances does
not). Non-convex input goes through its convex hull; smooth convex curves through a polygon *circumscribed*
from their support function (so the triangle encloses the curve itself).

**Midpoint grasps.** The three midpoints with the inward side normals form a grasp whose normal lines (the
perpendicular bisectors of the sides) meet at the circumcentre: a frictionless planar equilibrium whose
forces positively span the plane of forces, and force closure for any ``mu > 0``.

Not yet here (the reactive-grasping issue continues): the sensor-only groping hand and the reactive
parallel-jaw gripper.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._triangle import brute_force_triangle, convex_ccw, finish, min_triangle_cw, prepare
from ._typing import FloatArray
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
