r"""Smooth closed curves (2D) and surfaces (3D), evaluated analytically and vectorised.

Curves are parametrised counter-clockwise by ``t in [0, period)``. For each the class supplies the point and
its first two derivatives; from them: unit tangent ``T = p'/|p'|``, inward normal ``N`` = ``T`` turned by +90
degrees (the interior is on the left), signed curvature ``kappa = (p' x p'') / |p'|^3`` (positive where
convex), arc length, and the support function ``h(u) = max_t p(t) . u``.

Surfaces are parametrised by ``(u, v)``, ``u in [0, 2 pi)`` the azimuth and ``v in [0, pi]`` the polar angle;
each supplies points and *inward* unit normals. Area-uniform samples are drawn by rejection on the area
element ``|p_u x p_v|``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.special import beta as beta_fn

from .._jit import njit
from .._typing import ArrayLike, FloatArray
from ..errors import DegenerateGeometryError, InvalidInputError
from .base import boundary_wrench_rank, check_count, make_rng
from .polygon import Polygon

__all__ = [
    "Curve",
    "Ellipse",
    "Ellipsoid",
    "FourierCurve",
    "PeriodicSpline",
    "Sphere",
    "Superellipse",
    "Superquadric",
    "Surface",
    "SurfaceOfRevolution",
]

_TABLE = 4096  # nodes of the arc-length table


_MAX_ASPECT = 1e9  # longest over shortest semi-axis; beyond it the shape is numerically a segment or disc


def _positive(name: str, **vals: float) -> None:
    for k, v in vals.items():
        ok = isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))
        if not ok or not np.isfinite(v) or v <= 0:
            raise InvalidInputError(f"{name}: {k} must be a positive number, got {v!r}")


def _lengths(name: str, **vals: float) -> None:
    """Semi-axes: positive, within the supported magnitudes, and of a bounded aspect ratio."""
    from ..contact import MAX_COORDINATE, MIN_COORDINATE

    _positive(name, **vals)
    for k, v in vals.items():
        if not MIN_COORDINATE <= v <= MAX_COORDINATE:
            raise InvalidInputError(f"{name}: {k} = {v:g} is outside the supported magnitudes "
                                    f"[{MIN_COORDINATE:g}, {MAX_COORDINATE:g}]; use other units")
    if len(vals) > 1 and max(vals.values()) > _MAX_ASPECT * min(vals.values()):
        axes = ", ".join(f"{k}={v:g}" for k, v in vals.items())
        raise InvalidInputError(f"{name}: semi-axes {axes} differ by more than {_MAX_ASPECT:g} times: "
                                "numerically a segment, not a smooth convex shape")


@dataclass(frozen=True, eq=False)
class Curve(ABC):
    """Base class of smooth closed planar curves (counter-clockwise); subclasses supply ``derivatives``."""

    name: str = field(default="curve", kw_only=True)
    dimension: int = field(default=2, init=False)
    kind: str = field(default="curve", init=False)

    @property
    def period(self) -> float:
        """Length of the parameter interval."""
        return 2 * np.pi

    @abstractmethod
    def derivatives(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Return ``p(t), p'(t), p''(t)``, each ``(..., 2)``."""

    def _t(self, t: ArrayLike) -> FloatArray:
        a = np.asarray(t, dtype=np.float64)
        if not np.all(np.isfinite(a)):
            raise InvalidInputError(f"{self.name}: curve parameters must be finite")
        return a

    def point(self, t: ArrayLike) -> FloatArray:
        """(..., 2) float: points at parameters ``t``."""
        return self.derivatives(self._t(t))[0]

    def tangent(self, t: ArrayLike) -> FloatArray:
        """(..., 2) float: unit tangents (direction of increasing ``t``)."""
        d = self.derivatives(self._t(t))[1]
        return np.asarray(d / np.linalg.norm(d, axis=-1, keepdims=True))

    def normal(self, t: ArrayLike) -> FloatArray:
        """(..., 2) float: inward unit normals."""
        tg = self.tangent(t)
        return np.stack([-tg[..., 1], tg[..., 0]], axis=-1)

    def curvature(self, t: ArrayLike) -> FloatArray:
        """(...) float: signed curvature, positive where the curve turns toward the interior."""
        _, d1, d2 = self.derivatives(self._t(t))
        sp = np.linalg.norm(d1, axis=-1)
        return np.asarray((d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]) / sp**3)

    def speed(self, t: ArrayLike) -> FloatArray:
        """(...) float: ``|p'(t)|``."""
        return np.asarray(np.linalg.norm(self.derivatives(self._t(t))[1], axis=-1))

    @cached_property
    def _table(self) -> tuple[FloatArray, FloatArray]:
        # Simpson on a fine grid: cumulative arc length at the table nodes
        m = _TABLE
        t = np.linspace(0.0, self.period, 2 * m + 1)
        sp = self.speed(t)
        h = t[1] - t[0]
        seg = h / 3.0 * (sp[0:-1:2] + 4 * sp[1::2] + sp[2::2])
        s = np.concatenate([[0.0], np.cumsum(seg)])
        return t[::2], s

    @property
    def arc_length(self) -> float:
        """Total length of the curve."""
        return float(self._table[1][-1])

    def arc_length_at(self, t: ArrayLike) -> FloatArray:
        """(...) float: arc length from ``t = 0`` to ``t`` (within one period)."""
        tt, s = self._table
        cs = CubicSpline(tt, s)
        tm = np.mod(self._t(t), self.period)
        return np.asarray(cs(tm))

    def parameter_at(self, s: ArrayLike) -> FloatArray:
        """(...) float: the parameter ``t`` at arc length ``s`` (modulo the length)."""
        tt, ss = self._table
        sm = np.mod(np.asarray(s, dtype=np.float64), self.arc_length)
        t = np.interp(sm, ss, tt)
        # two Newton steps on s(t) = sm, s' = |p'|
        for _ in range(2):
            t = t - (self.arc_length_at(t) - sm) / self.speed(t)
        return np.asarray(t)

    def sample_boundary(
        self, n: int, *, seed: int | np.random.Generator | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Points uniformly distributed by arc length, with inward normals.

        Parameters
        ----------
        n : int
        seed : int or Generator, optional

        Returns
        -------
        points, normals : (n, 2) float
        """
        rng = make_rng(seed)
        tt, ss = self._table
        t = np.interp(rng.uniform(0.0, self.arc_length, size=check_count(n)), ss, tt)
        p, d1, _ = self.derivatives(t)
        tg = d1 / np.linalg.norm(d1, axis=-1, keepdims=True)
        return p, np.stack([-tg[:, 1], tg[:, 0]], axis=-1)

    @cached_property
    def _dense(self) -> FloatArray:
        return self.point(np.linspace(0, self.period, 8 * _TABLE, endpoint=False))

    @cached_property
    def area(self) -> float:
        """Enclosed area (Green's theorem on the analytic derivative)."""
        t = np.linspace(0, self.period, 8 * _TABLE, endpoint=False)
        p, d1, _ = self.derivatives(t)
        return float(0.5 * np.mean(p[:, 0] * d1[:, 1] - p[:, 1] * d1[:, 0]) * self.period)

    @cached_property
    def centroid(self) -> FloatArray:
        """(2,) float: area centroid."""
        t = np.linspace(0, self.period, 8 * _TABLE, endpoint=False)
        p, d1, _ = self.derivatives(t)
        cx = np.mean(p[:, 0] ** 2 * d1[:, 1]) * self.period / 2
        cy = -np.mean(p[:, 1] ** 2 * d1[:, 0]) * self.period / 2
        return np.array([cx, cy]) / self.area

    @cached_property
    def largest_radius(self) -> float:
        """Largest distance from the centroid to the curve."""
        return float(np.linalg.norm(self._dense - self.centroid, axis=1).max())

    def support(self, u: ArrayLike) -> FloatArray:
        """Support function ``h(u) = max_t p(t) . u`` for unit directions ``u``, shape ``(..., 2)``."""
        ua = np.asarray(u, dtype=np.float64)
        dots = ua @ self._dense.T
        i = np.argmax(dots, axis=-1)
        t = i * (self.period / len(self._dense))
        for _ in range(3):  # Newton on g(t) = p'(t) . u
            _, d1, d2 = self.derivatives(t)
            g = np.sum(d1 * ua, axis=-1)
            gp = np.sum(d2 * ua, axis=-1)
            t = t - np.where(np.abs(gp) > 1e-14, g / np.where(gp == 0, 1, gp), 0.0)
        val = np.sum(self.derivatives(t)[0] * ua, axis=-1)
        return np.asarray(np.maximum(val, dots.max(axis=-1)))

    @property
    def exceptional(self) -> bool:
        """True for a circle (every normal passes through the centre): no frictionless closure grasp."""
        return self.wrench_rank() < 3

    def wrench_rank(self) -> int:
        """Numerical rank of the frictionless wrench set of boundary samples."""
        t = (np.arange(2000) + 0.5) * self.period / 2000
        p, d1, _ = self.derivatives(t)
        tg = d1 / np.linalg.norm(d1, axis=-1, keepdims=True)
        return boundary_wrench_rank(p, np.stack([-tg[:, 1], tg[:, 0]], 1), self.centroid,
                                    self.largest_radius)

    def to_polygon(self, n: int = 256) -> Polygon:
        """An inscribed polygon through ``n`` points equally spaced in arc length."""
        s = np.arange(check_count(n)) * self.arc_length / n
        # where the curvature vanishes (a superellipse's flat spots) samples can be collinear: drop them
        return Polygon.create(self.point(self.parameter_at(s)), name=f"{self.name} ({n}-gon)", clean=True)

    def _check_simple(self) -> None:
        q = self.point(np.linspace(0, self.period, 1024, endpoint=False))
        try:
            Polygon.create(q, name=self.name)
        except (InvalidInputError, DegenerateGeometryError) as exc:
            raise DegenerateGeometryError(
                f"{self.name}: the curve is not simple (it crosses or touches itself): {exc}"
            ) from None
        sp = self.speed(np.linspace(0, self.period, 4096, endpoint=False))
        if sp.min() <= 1e-12 * sp.max():
            raise DegenerateGeometryError(f"{self.name}: the parametrisation stops (zero speed)")

    def info(self) -> dict[str, Any]:
        """Summary for ``polydactyl info``."""
        return {
            "object": self.name, "dimension": 2, "kind": "curve", "type": type(self).__name__,
            "area": self.area, "perimeter": self.arc_length, "centroid": self.centroid.tolist(),
            "largest_radius": self.largest_radius, "exceptional": self.exceptional,
            "wrench_rank": self.wrench_rank(),
        }


@dataclass(frozen=True, eq=False)
class Ellipse(Curve):
    """Ellipse with semi-axes ``a`` (x) and ``b`` (y), centred at the origin: ``(a cos t, b sin t)``."""

    a: float = 1.0
    b: float = 1.0

    def __post_init__(self) -> None:
        _lengths(self.name, a=self.a, b=self.b)

    def derivatives(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Return ``p, p', p''`` at ``t``."""
        t = np.asarray(t, dtype=np.float64)
        c, s = np.cos(t), np.sin(t)
        p = np.stack([self.a * c, self.b * s], -1)
        return p, np.stack([-self.a * s, self.b * c], -1), -p

    @property
    def area(self) -> float:
        """``pi a b``."""
        return float(np.pi * self.a * self.b)

    @property
    def centroid(self) -> FloatArray:
        """The origin."""
        return np.zeros(2)

    @property
    def largest_radius(self) -> float:
        """``max(a, b)``."""
        return float(max(self.a, self.b))

    def support(self, u: ArrayLike) -> FloatArray:
        """Closed form ``sqrt(a^2 u_x^2 + b^2 u_y^2)``."""
        ua = np.asarray(u, dtype=np.float64)
        return np.asarray(np.sqrt((self.a * ua[..., 0]) ** 2 + (self.b * ua[..., 1]) ** 2))

    @property
    def exceptional(self) -> bool:
        """A circle (``a == b``) is exceptional."""
        return bool(self.a == self.b)


@dataclass(frozen=True, eq=False)
class Superellipse(Curve):
    r"""Superellipse ``|x/a|^n + |y/b|^n = 1``, ``n >= 2``, in the polar form ``r(t) (cos t, sin t)``.

    The polar form is smooth wherever the curve is (the usual signed-power parametrisation has infinite
    speed at the axes for ``n > 2``). ``n < 2`` gives infinite curvature at the axes and is refused.
    """

    a: float = 1.0
    b: float = 1.0
    n: float = 4.0

    def __post_init__(self) -> None:
        _lengths(self.name, a=self.a, b=self.b)
        _positive(self.name, n=self.n)
        if self.n < 2:
            raise InvalidInputError(
                f"{self.name}: superellipse exponent n must be >= 2 for a smooth curve, got {self.n}; "
                "use a polygon for shapes with corners"
            )

    def derivatives(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Return ``p, p', p''`` at ``t``."""
        t = np.asarray(t, dtype=np.float64)
        n, a, b = self.n, self.a, self.b
        c, s = np.cos(t), np.sin(t)
        x, y = c / a, s / b
        ax, ay = np.abs(x), np.abs(y)
        g = ax**n + ay**n
        g1x, g1y = n * ax ** (n - 1) * np.sign(x), n * ay ** (n - 1) * np.sign(y)
        g2x, g2y = n * (n - 1) * ax ** (n - 2), n * (n - 1) * ay ** (n - 2)
        dx, dy = -s / a, c / b
        f1 = g1x * dx + g1y * dy
        f2 = g2x * dx**2 + g1x * (-c / a) + g2y * dy**2 + g1y * (-s / b)
        r = g ** (-1 / n)
        r1 = -(1 / n) * g ** (-1 / n - 1) * f1
        r2 = -(1 / n) * ((-1 / n - 1) * g ** (-1 / n - 2) * f1**2 + g ** (-1 / n - 1) * f2)
        e = np.stack([c, s], -1)
        ep = np.stack([-s, c], -1)
        p = r[..., None] * e
        d1 = r1[..., None] * e + r[..., None] * ep
        d2 = r2[..., None] * e + 2 * r1[..., None] * ep - r[..., None] * e
        return p, d1, d2

    @property
    def area(self) -> float:
        """Closed form ``4 a b Gamma(1 + 1/n)^2 / Gamma(1 + 2/n)``."""
        from scipy.special import gamma

        n = self.n
        return float(4 * self.a * self.b * gamma(1 + 1 / n) ** 2 / gamma(1 + 2 / n))

    @property
    def centroid(self) -> FloatArray:
        """The origin (symmetry)."""
        return np.zeros(2)

    @property
    def exceptional(self) -> bool:
        """Only the circle (``n == 2``, ``a == b``)."""
        return bool(self.n == 2 and self.a == self.b)


@dataclass(frozen=True, eq=False)
class FourierCurve(Curve):
    r"""Closed Fourier curve ``p(t) = c0 + sum_k (A_k cos k t + B_k sin k t)``, ``k = 1..K``.

    Parameters
    ----------
    cos_coeffs, sin_coeffs : (K, 2) float
        ``A_k`` and ``B_k``.
    center : (2,) float
        ``c0``.

    Notes
    -----
    The curve must be simple; a clockwise curve is reversed (``t -> -t``, i.e. ``B_k -> -B_k``) and the
    reversal recorded in ``changes``.
    """

    cos_coeffs: Any = None
    sin_coeffs: Any = None
    center: Any = (0.0, 0.0)
    changes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        A = np.asarray(self.cos_coeffs, dtype=np.float64)
        B = np.asarray(self.sin_coeffs, dtype=np.float64)
        c0 = np.asarray(self.center, dtype=np.float64)
        if A.ndim != 2 or A.shape[1] != 2 or B.shape != A.shape or len(A) < 1 or c0.shape != (2,):
            raise InvalidInputError(
                f"{self.name}: Fourier coefficients must be two (K, 2) arrays and a (2,) center"
            )
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B)) and np.all(np.isfinite(c0))):
            raise InvalidInputError(f"{self.name}: Fourier coefficients contain NaN or inf")
        object.__setattr__(self, "cos_coeffs", A)
        object.__setattr__(self, "sin_coeffs", B)
        object.__setattr__(self, "center", c0)
        t = np.linspace(0, 2 * np.pi, 512, endpoint=False)
        p, d1, _ = self.derivatives(t)
        if np.mean(p[:, 0] * d1[:, 1] - p[:, 1] * d1[:, 0]) < 0:
            object.__setattr__(self, "sin_coeffs", -B)
            object.__setattr__(self, "changes", ("reversed to counter-clockwise",))
        self._check_simple()

    def derivatives(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Return ``p, p', p''`` at ``t``."""
        t = np.asarray(t, dtype=np.float64)
        k = np.arange(1, len(self.cos_coeffs) + 1)
        kt = t[..., None] * k
        c, s = np.cos(kt), np.sin(kt)
        A, B = self.cos_coeffs, self.sin_coeffs
        p = self.center + c @ A + s @ B
        d1 = (-s * k) @ A + (c * k) @ B
        d2 = (-c * k**2) @ A + (-s * k**2) @ B
        return p, d1, d2


@dataclass(frozen=True, eq=False)
class PeriodicSpline(Curve):
    """Closed periodic cubic spline through points, parametrised by cumulative chord length.

    Parameters
    ----------
    points : (n, 2) float
        At least 4 distinct points in order (either orientation; clockwise input is reversed).
    """

    points: Any = None
    changes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        q = np.asarray(self.points, dtype=np.float64)
        if q.ndim != 2 or q.shape[1] != 2 or len(q) < 4:
            raise InvalidInputError(f"{self.name}: a periodic spline needs (n >= 4, 2) points")
        if not np.all(np.isfinite(q)):
            raise InvalidInputError(f"{self.name}: spline points contain NaN or inf")
        poly = Polygon.create(q, name=self.name)  # simple, no repeats
        object.__setattr__(self, "points", poly.vertices)
        object.__setattr__(self, "changes", poly.changes)
        closed = np.vstack([poly.vertices, poly.vertices[:1]])
        chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(closed, axis=0), axis=1))])
        object.__setattr__(self, "_spline", CubicSpline(chord, closed, bc_type="periodic"))
        object.__setattr__(self, "_period", float(chord[-1]))
        self._check_simple()

    @property
    def period(self) -> float:
        """Total chord length of the control polygon."""
        return float(self._period)  # type: ignore[attr-defined]

    def derivatives(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Return ``p, p', p''`` at ``t``."""
        tm = np.mod(np.asarray(t, dtype=np.float64), self.period)
        sp = self._spline  # type: ignore[attr-defined]
        return sp(tm), sp(tm, 1), sp(tm, 2)


# ---------------------------------------------------------------------------------------- surfaces


@dataclass(frozen=True, eq=False)
class Surface(ABC):
    """Base class of smooth closed surfaces parametrised by azimuth ``u`` and polar angle ``v``.

    Subclasses supply ``point`` and ``normal``; ``v = 0`` and ``v = pi`` must be the two poles.
    """

    name: str = field(default="surface", kw_only=True)
    dimension: int = field(default=3, init=False)
    kind: str = field(default="surface", init=False)

    @abstractmethod
    def point(self, u: ArrayLike, v: ArrayLike) -> FloatArray:
        """(..., 3) float: surface points."""

    @abstractmethod
    def normal(self, u: ArrayLike, v: ArrayLike) -> FloatArray:
        """(..., 3) float: inward unit normals."""

    def area_element(self, u: ArrayLike, v: ArrayLike) -> FloatArray:
        """``|p_u x p_v|`` by central differences (subclasses may override)."""
        uu = np.asarray(u, dtype=np.float64)
        vv = np.asarray(v, dtype=np.float64)
        h = 1e-6
        pu = (self.point(uu + h, vv) - self.point(uu - h, vv)) / (2 * h)
        pv = (self.point(uu, vv + h) - self.point(uu, vv - h)) / (2 * h)
        return np.asarray(np.linalg.norm(np.cross(pu, pv), axis=-1))

    @cached_property
    def _element_max(self) -> float:
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 181), np.linspace(1e-3, np.pi - 1e-3, 181))
        return float(self.area_element(u, v).max()) * 1.05

    def sample_params(self, n: int, rng: np.random.Generator) -> tuple[FloatArray, FloatArray]:
        """``(u, v)`` of ``n`` area-uniform samples (rejection on the area element)."""
        out_u: list[FloatArray] = []
        out_v: list[FloatArray] = []
        need = n
        emax = self._element_max
        while need > 0:
            m = int(need * 2.2) + 64
            u = rng.uniform(0, 2 * np.pi, m)
            v = rng.uniform(0, np.pi, m)
            keep = rng.uniform(0, emax, m) < self.area_element(u, v)
            out_u.append(u[keep][:need])
            out_v.append(v[keep][:need])
            need -= int(min(keep.sum(), need))
        return np.concatenate(out_u), np.concatenate(out_v)

    def sample_boundary(
        self, n: int, *, seed: int | np.random.Generator | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Points uniformly distributed by area, with inward normals.

        Parameters
        ----------
        n : int
        seed : int or Generator, optional

        Returns
        -------
        points, normals : (n, 3) float
        """
        rng = make_rng(seed)
        u, v = self.sample_params(check_count(n), rng)
        return self.point(u, v), self.normal(u, v)

    @cached_property
    def area(self) -> float:
        """Surface area (midpoint rule on the area element)."""
        m = 600
        u, v = np.meshgrid((np.arange(m) + 0.5) * 2 * np.pi / m, (np.arange(m) + 0.5) * np.pi / m)
        return float(self.area_element(u, v).sum() * (2 * np.pi / m) * (np.pi / m))

    @property
    def centroid(self) -> FloatArray:
        """(3,) float: the origin (all built-in surfaces are centred)."""
        return np.zeros(3)

    @cached_property
    def largest_radius(self) -> float:
        """Largest distance from the centroid to the surface (dense grid)."""
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 361), np.linspace(0, np.pi, 181))
        return float(np.linalg.norm(self.point(u, v) - self.centroid, axis=-1).max())

    @property
    def exceptional(self) -> bool:
        """Surfaces of revolution are exceptional; subclasses decide analytically."""
        return self.wrench_rank() < 6

    def wrench_rank(self) -> int:
        """Numerical rank of the frictionless wrench set of seeded boundary samples."""
        p, n = self.sample_boundary(4000, seed=0)
        return boundary_wrench_rank(p, n, self.centroid, self.largest_radius)

    @property
    def volume(self) -> float:
        """Enclosed volume (divergence theorem on the samples' grid)."""
        m = 600
        u, v = np.meshgrid((np.arange(m) + 0.5) * 2 * np.pi / m, (np.arange(m) + 0.5) * np.pi / m)
        p = self.point(u, v)
        n_out = -self.normal(u, v)
        return float(np.sum(np.sum(p * n_out, -1) * self.area_element(u, v)) / 3
                     * (2 * np.pi / m) * (np.pi / m))

    def to_mesh(self, subdivisions: int = 4) -> Any:
        """A closed triangle mesh with vertices on the surface: a (u, v) grid closed by the two poles.

        Parameters
        ----------
        subdivisions : int
            ``2**(subdivisions + 2)`` rings of ``2**(subdivisions + 3)`` vertices.

        Returns
        -------
        Mesh
            Flagged exceptional when this surface is.
        """
        from .mesh import Mesh

        m = 2 ** (int(subdivisions) + 2)
        n = 2 * m
        v = np.linspace(0, np.pi, m + 1)[1:-1]
        u = np.linspace(0, 2 * np.pi, n, endpoint=False)
        U, V = np.meshgrid(u, v)
        ring = self.point(U, V).reshape(-1, 3)
        verts = np.vstack([ring, self.point(0.0, 0.0), self.point(0.0, np.pi)])
        ib, it = len(ring), len(ring) + 1
        idx = np.arange(len(ring)).reshape(m - 1, n)
        faces = []
        for k in range(m - 2):
            a, b = idx[k], idx[k + 1]
            faces.append(np.c_[a, np.roll(a, -1), np.roll(b, -1)])
            faces.append(np.c_[a, np.roll(b, -1), b])
        faces.append(np.c_[np.full(n, ib), np.roll(idx[0], -1), idx[0]])
        faces.append(np.c_[np.full(n, it), idx[-1], np.roll(idx[-1], -1)])
        f = np.vstack(faces)
        tri = verts[f]
        if np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() < 0:
            f = f[:, ::-1]  # orient outward
        return Mesh.create(verts, f, name=f"{self.name} (mesh, {len(f)} faces)",
                           analytic_exceptional=self.exceptional)

    def info(self) -> dict[str, Any]:
        """Summary for ``polydactyl info``."""
        return {
            "object": self.name, "dimension": 3, "kind": "surface", "type": type(self).__name__,
            "area": self.area, "volume": self.volume, "centroid": self.centroid.tolist(),
            "largest_radius": self.largest_radius, "exceptional": self.exceptional,
            "wrench_rank": self.wrench_rank(),
        }


def _icosphere_mesh(surface: Any, subdivisions: int) -> Any:
    """An icosphere pushed onto a star-shaped surface by ``surface.mesh_vertices`` (well-shaped triangles)."""
    import trimesh

    from .mesh import Mesh

    ico = trimesh.creation.icosphere(subdivisions=int(subdivisions))
    return Mesh.create(surface.mesh_vertices(np.asarray(ico.vertices)), np.asarray(ico.faces),
                       name=f"{surface.name} (mesh, {len(ico.faces)} faces)",
                       analytic_exceptional=surface.exceptional)


@dataclass(frozen=True, eq=False)
class Ellipsoid(Surface):
    """Ellipsoid with semi-axes ``a, b, c``: ``(a sin v cos u, b sin v sin u, c cos v)``."""

    a: float = 1.0
    b: float = 1.0
    c: float = 1.0

    def __post_init__(self) -> None:
        _lengths(self.name, a=self.a, b=self.b, c=self.c)

    def point(self, u: ArrayLike, v: ArrayLike) -> FloatArray:
        """(..., 3) float."""
        uu, vv = np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64)
        sv = np.sin(vv)
        return np.stack([self.a * sv * np.cos(uu), self.b * sv * np.sin(uu), self.c * np.cos(vv)], -1)

    def normal(self, u: ArrayLike, v: ArrayLike) -> FloatArray:
        """Inward unit normals ``-grad`` of ``(x/a)^2 + (y/b)^2 + (z/c)^2``."""
        p = self.point(u, v)
        g = p / np.array([self.a, self.b, self.c]) ** 2
        return np.asarray(-g / np.linalg.norm(g, axis=-1, keepdims=True))

    def area_element(self, u: ArrayLike, v: ArrayLike) -> FloatArray:
        """Closed form ``sin v sqrt(b^2 c^2 sin^2 v cos^2 u + a^2 c^2 sin^2 v sin^2 u + a^2 b^2 cos^2 v)``."""
        uu, vv = np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64)
        a, b, c = self.a, self.b, self.c
        sv, cv, su, cu = np.sin(vv), np.cos(vv), np.sin(uu), np.cos(uu)
        return np.asarray(sv * np.sqrt((b * c * sv * cu) ** 2 + (a * c * sv * su) ** 2 + (a * b * cv) ** 2))

    def mesh_vertices(self, directions: FloatArray) -> FloatArray:
        """Points ``(a x, b y, c z)`` for unit directions: exactly on the ellipsoid."""
        return np.asarray(directions * np.array([self.a, self.b, self.c]))

    def to_mesh(self, subdivisions: int = 4) -> Any:
        """An icosphere (``20 * 4**subdivisions`` faces) mapped onto the ellipsoid."""
        return _icosphere_mesh(self, subdivisions)

    @property
    def volume(self) -> float:
        """``4/3 pi a b c``."""
        return float(4 / 3 * np.pi * self.a * self.b * self.c)

    @property
    def largest_radius(self) -> float:
        """``max(a, b, c)``."""
        return float(max(self.a, self.b, self.c))

    @property
    def exceptional(self) -> bool:
        """Two equal semi-axes make a surface of revolution."""
        return bool(self.a == self.b or self.b == self.c or self.a == self.c)


class Sphere(Ellipsoid):
    """Sphere of radius ``radius`` (an ellipsoid with equal semi-axes)."""

    def __init__(self, radius: float = 1.0, *, name: str = "sphere") -> None:
        _lengths(name, radius=radius)
        super().__init__(float(radius), float(radius), float(radius), name=name)

    @property
    def radius(self) -> float:
        """The radius."""
        return float(self.a)


@njit()
def _superquadric_radial(
    d: FloatArray, a: float, b: float, c: float, e1: float, e2: float
) -> tuple[FloatArray, FloatArray, FloatArray]:  # pragma: no cover - numba
    """Radial projection onto a superquadric (see :meth:`Superquadric._radial`), fused in one loop."""
    m = d.shape[0]
    p = np.empty((m, 3))
    nrm = np.empty((m, 3))
    jac = np.empty(m)
    k2 = 2.0 / e2
    k1 = 2.0 / e1
    for i in range(m):
        x, y, z = d[i, 0] / a, d[i, 1] / b, d[i, 2] / c
        ax, ay, az = abs(x), abs(y), abs(z)
        px = ax**k2 if ax > 0 else 0.0
        py = ay**k2 if ay > 0 else 0.0
        q = px + py
        qe = q ** (e2 / e1) if q > 0 else 0.0
        pz = az**k1 if az > 0 else 0.0
        f = qe + pz
        r = f ** (-e1 / 2.0)
        # gradient of F at the surface point p = r d (F homogeneous of degree 2/e1)
        xs, ys, zs = r * x, r * y, r * z
        qs = q * r**k2
        qq = qs ** (e2 / e1 - 1.0) if qs > 0 else 0.0
        gx = qq * k1 * (np.sign(xs) * abs(xs) ** (k2 - 1.0)) / a
        gy = qq * k1 * (np.sign(ys) * abs(ys) ** (k2 - 1.0)) / b
        gz = k1 * (np.sign(zs) * abs(zs) ** (k1 - 1.0)) / c
        g = np.sqrt(gx * gx + gy * gy + gz * gz)
        p[i, 0] = r * d[i, 0]
        p[i, 1] = r * d[i, 1]
        p[i, 2] = r * d[i, 2]
        nrm[i, 0] = -gx / g
        nrm[i, 1] = -gy / g
        nrm[i, 2] = -gz / g
        # grad F . p = (2 / e1) F = 2 / e1 on the surface, so n . d = (2 / e1) / (|grad| r)
        jac[i] = r**2 * g * r * e1 / 2.0
    return p, nrm, jac


def _spow(x: FloatArray, e: float) -> FloatArray:
    return np.asarray(np.sign(x) * np.abs(x) ** e)


@dataclass(frozen=True, eq=False)
class Superquadric(Surface):
    r"""Superellipsoid ``((x/a)^{2/e2} + (y/b)^{2/e2})^{e2/e1} + (z/c)^{2/e1} = 1`` with ``0 < e1, e2 <= 1``.

    Points use the signed-power parametrisation; normals the gradient of the implicit function (exact).
    ``e1 = e2 = 1`` is the ellipsoid; small exponents approach a box.
    """

    a: float = 1.0
    b: float = 1.0
    c: float = 1.0
    e1: float = 0.5
    e2: float = 0.5

    def __post_init__(self) -> None:
        _lengths(self.name, a=self.a, b=self.b, c=self.c)
        _positive(self.name, e1=self.e1, e2=self.e2)
        if self.e1 > 1 or self.e2 > 1:
            raise InvalidInputError(
                f"{self.name}: superquadric exponents must lie in (0, 1] (convex and smooth), got "
                f"e1={self.e1}, e2={self.e2}"
            )

    def point(self, u: ArrayLike, v: ArrayLike) -> FloatArray:
        """(..., 3) float."""
        uu, vv = np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64)
        sv = _spow(np.sin(vv), self.e1)
        return np.stack([
            self.a * sv * _spow(np.cos(uu), self.e2),
            self.b * sv * _spow(np.sin(uu), self.e2),
            self.c * _spow(np.cos(vv), self.e1),
        ], -1)

    def normal(self, u: ArrayLike, v: ArrayLike) -> FloatArray:
        """Inward unit normals from the gradient of the implicit function."""
        return self.normal_at(self.point(u, v))

    def _implicit(self, p: FloatArray) -> FloatArray:
        x, y, z = p[..., 0] / self.a, p[..., 1] / self.b, p[..., 2] / self.c
        q = np.abs(x) ** (2 / self.e2) + np.abs(y) ** (2 / self.e2)
        return np.asarray(q ** (self.e2 / self.e1) + np.abs(z) ** (2 / self.e1))

    def _radial(self, d: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Surface points along unit directions ``d``, their inward normals and ``dA / dOmega``."""
        shape = d.shape
        p, n, jac = _superquadric_radial(
            np.ascontiguousarray(d.reshape(-1, 3)), self.a, self.b, self.c, self.e1, self.e2
        )
        return p.reshape(shape), n.reshape(shape), jac.reshape(shape[:-1])

    def mesh_vertices(self, directions: FloatArray) -> FloatArray:
        """Radial projection of unit directions onto the surface."""
        return self._radial(np.ascontiguousarray(directions, dtype=np.float64))[0]

    def to_mesh(self, subdivisions: int = 4) -> Any:
        """An icosphere (``20 * 4**subdivisions`` faces) projected radially onto the superquadric."""
        return _icosphere_mesh(self, subdivisions)

    def sample_boundary(
        self, n: int, *, seed: int | np.random.Generator | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Area-uniform samples: uniform directions projected radially, accepted by ``dA / dOmega``.

        (The signed-power parametrisation has an unbounded area element at the coordinate planes, so
        rejection in ``(u, v)`` would be hopeless.)

        Parameters
        ----------
        n : int
        seed : int or Generator, optional

        Returns
        -------
        points, normals : (n, 3) float
        """
        rng = make_rng(seed)
        n = check_count(n)
        jmax = self._jac_max
        ps: list[FloatArray] = []
        ns: list[FloatArray] = []
        need = n
        while need > 0:
            m = int(need * 1.5 * jmax / self._jac_mean) + 64
            d = rng.normal(size=(m, 3))
            d /= np.linalg.norm(d, axis=1, keepdims=True)
            p, nn, jac = self._radial(d)
            keep = rng.uniform(0, jmax, m) < jac
            ps.append(p[keep][:need])
            ns.append(nn[keep][:need])
            need -= int(min(keep.sum(), need))
        return np.concatenate(ps), np.concatenate(ns)

    @cached_property
    def _sphere_grid(self) -> tuple[FloatArray, FloatArray]:
        m = 400
        th = (np.arange(m) + 0.5) * np.pi / m
        ph = (np.arange(2 * m) + 0.5) * np.pi / m
        T, P = np.meshgrid(th, ph, indexing="ij")
        d = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1)
        w = np.sin(T) * (np.pi / m) ** 2
        return d, w

    @cached_property
    def _jac_stats(self) -> tuple[float, float, float]:
        d, w = self._sphere_grid
        _, _, jac = self._radial(d)
        return float(jac.max()) * 1.1, float(np.sum(jac * w) / np.sum(w)), float(np.sum(jac * w))

    @property
    def _jac_max(self) -> float:
        return self._jac_stats[0]

    @property
    def _jac_mean(self) -> float:
        return self._jac_stats[1]

    @property
    def area(self) -> float:
        """Surface area: ``dA / dOmega`` integrated over the sphere of directions."""
        return self._jac_stats[2]

    @cached_property
    def largest_radius(self) -> float:
        """Largest distance from the centre to the surface."""
        d, _ = self._sphere_grid
        return float(np.max(self._implicit(d) ** (-self.e1 / 2)))

    def normal_at(self, p: FloatArray) -> FloatArray:
        """Inward unit normals at surface points ``p`` (gradient of the implicit function)."""
        x, y, z = p[..., 0] / self.a, p[..., 1] / self.b, p[..., 2] / self.c
        e1, e2 = self.e1, self.e2
        q = np.abs(x) ** (2 / e2) + np.abs(y) ** (2 / e2)
        qq = np.where(q > 0, q, 1.0) ** (e2 / e1 - 1)
        gx = qq * (2 / e1) * _spow(x, 2 / e2 - 1) / self.a
        gy = qq * (2 / e1) * _spow(y, 2 / e2 - 1) / self.b
        gz = (2 / e1) * _spow(z, 2 / e1 - 1) / self.c
        g = np.stack([gx, gy, gz], -1)
        return np.asarray(-g / np.linalg.norm(g, axis=-1, keepdims=True))

    @property
    def volume(self) -> float:
        """Closed form ``2 a b c e1 e2 B(e1/2 + 1, e1) B(e2/2, e2/2)`` (Jaklic et al.)."""
        e1, e2 = self.e1, self.e2
        b = beta_fn(e1 / 2 + 1, e1) * beta_fn(e2 / 2, e2 / 2)
        return float(2 * self.a * self.b * self.c * e1 * e2 * b)

    @property
    def exceptional(self) -> bool:
        """A surface of revolution about z when ``a == b`` and ``e2 == 1``; ellipsoid cases as for it."""
        if self.e1 == 1 and self.e2 == 1:
            return bool(self.a == self.b or self.b == self.c or self.a == self.c)
        return bool(self.a == self.b and self.e2 == 1)


@dataclass(frozen=True, eq=False)
class SurfaceOfRevolution(Surface):
    """Surface obtained by revolving a profile ``(r(v), z(v))``, ``v in [0, pi]``, about the z axis.

    Parameters
    ----------
    profile : (n, 2) float
        Points ``(r, z)`` from the bottom pole to the top pole: ``r`` is 0 at both ends and positive in
        between, ``z`` increasing overall. Interpolated by a cubic spline in ``v``.

    Notes
    -----
    Every such surface is exceptional: all normals meet the axis, so no torque about it can be applied
    without friction.
    """

    profile: Any = None

    def __post_init__(self) -> None:
        q = np.asarray(self.profile, dtype=np.float64)
        if q.ndim != 2 or q.shape[1] != 2 or len(q) < 3:
            raise InvalidInputError(f"{self.name}: the profile must be (n >= 3, 2) points (r, z)")
        if not np.all(np.isfinite(q)):
            raise InvalidInputError(f"{self.name}: the profile contains NaN or inf")
        if abs(q[0, 0]) > 1e-12 or abs(q[-1, 0]) > 1e-12 or np.any(q[1:-1, 0] <= 0):
            raise InvalidInputError(
                f"{self.name}: the profile must start and end on the axis (r = 0) with r > 0 in between"
            )
        vv = np.linspace(0, np.pi, len(q))
        object.__setattr__(self, "profile", q)
        object.__setattr__(self, "_r", CubicSpline(vv, q[:, 0]))
        object.__setattr__(self, "_z", CubicSpline(vv, q[:, 1]))

    def point(self, u: ArrayLike, v: ArrayLike) -> FloatArray:
        """(..., 3) float."""
        uu, vv = np.asarray(u, dtype=np.float64), np.clip(np.asarray(v, dtype=np.float64), 0, np.pi)
        r = self._r(vv)  # type: ignore[attr-defined]
        return np.stack([r * np.cos(uu), r * np.sin(uu), self._z(vv)], -1)  # type: ignore[attr-defined]

    def normal(self, u: ArrayLike, v: ArrayLike) -> FloatArray:
        """Inward unit normals ``(-z' cos u, -z' sin u, r')`` normalised (profile bottom to top)."""
        uu, vv = np.asarray(u, dtype=np.float64), np.clip(np.asarray(v, dtype=np.float64), 1e-9, np.pi - 1e-9)
        dr = self._r(vv, 1)  # type: ignore[attr-defined]
        dz = self._z(vv, 1)  # type: ignore[attr-defined]
        g = np.stack([-dz * np.cos(uu), -dz * np.sin(uu), dr], -1)
        return np.asarray(g / np.linalg.norm(g, axis=-1, keepdims=True))

    @cached_property
    def centroid(self) -> FloatArray:
        """(3,) float: on the axis, at the volume centroid of the solid."""
        v = np.linspace(0, np.pi, 20001)
        r, z, dz = self._r(v), self._z(v), self._z(v, 1)  # type: ignore[attr-defined]
        w = np.pi * r**2 * dz
        return np.array([0.0, 0.0, float(np.trapezoid(w * z, v) / np.trapezoid(w, v))])

    @property
    def volume(self) -> float:
        """``pi integral r^2 dz``."""
        v = np.linspace(0, np.pi, 20001)
        return float(np.trapezoid(np.pi * self._r(v) ** 2 * self._z(v, 1), v))  # type: ignore[attr-defined]

    @property
    def exceptional(self) -> bool:
        """Always: a surface of revolution."""
        return True
