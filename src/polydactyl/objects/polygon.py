r"""Simple polygons: validated, counter-clockwise, parametrised by arc length.

The boundary of a polygon with vertices ``v_0..v_{n-1}`` (counter-clockwise) is parametrised by arc length
``s in [0, L)`` starting at ``v_0``; the inward normal of edge ``i`` (from ``v_i`` to ``v_{i+1}``) is its unit
direction turned by +90 degrees (the interior is on the left). At a vertex, ``boundary(s)`` returns the normal
of the edge that starts there.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from .._tol import DEFAULT_TOLERANCES, Tolerances
from .._typing import ArrayLike, BoolArray, FloatArray
from ..errors import DegenerateGeometryError, InvalidInputError
from .base import boundary_wrench_rank, check_count, make_rng

__all__ = ["Polygon", "regular_polygon", "segments_intersect"]


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.asarray(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0])


def segments_intersect(
    p: FloatArray, q: FloatArray, r: FloatArray, s: FloatArray, eps: float
) -> BoolArray:
    """Whether closed segments ``p-q`` and ``r-s`` intersect (broadcast over leading axes).

    Parameters
    ----------
    p, q, r, s : (..., 2) float
    eps : float
        Orientation values with magnitude below ``eps`` count as collinear.

    Returns
    -------
    (...) bool
    """
    d1 = _cross(q - p, r - p)
    d2 = _cross(q - p, s - p)
    d3 = _cross(s - r, p - r)
    d4 = _cross(s - r, q - r)
    proper: BoolArray = (((d1 > eps) & (d2 < -eps)) | ((d1 < -eps) & (d2 > eps))) & (
        ((d3 > eps) & (d4 < -eps)) | ((d3 < -eps) & (d4 > eps))
    )

    def on_seg(a: FloatArray, b: FloatArray, c: FloatArray, d: FloatArray) -> BoolArray:
        # c on segment a-b, given collinear
        return (np.abs(d) <= eps) & (
            (np.minimum(a[..., 0], b[..., 0]) - eps <= c[..., 0])
            & (c[..., 0] <= np.maximum(a[..., 0], b[..., 0]) + eps)
            & (np.minimum(a[..., 1], b[..., 1]) - eps <= c[..., 1])
            & (c[..., 1] <= np.maximum(a[..., 1], b[..., 1]) + eps)
        )

    touch = on_seg(p, q, r, d1) | on_seg(p, q, s, d2) | on_seg(r, s, p, d3) | on_seg(r, s, q, d4)
    return np.asarray(proper | touch)


@dataclass(frozen=True, eq=False)
class Polygon:
    """A simple polygon in the plane, counter-clockwise.

    Build with :meth:`Polygon.create` (validates); the fields are then trusted.

    Attributes
    ----------
    vertices : (n, 2) float
        Counter-clockwise vertices, no repeats, no collinear triples of consecutive vertices.
    name : str
    changes : tuple of str
        What normalisation or ``clean=True`` changed (reversal to counter-clockwise, removed vertices).
    """

    vertices: FloatArray
    name: str = "polygon"
    changes: tuple[str, ...] = ()
    units: str | None = None  # "m" when declared at load (see polydactyl.load), None: undeclared
    scale: float = 1.0  # the factor the input's coordinates were multiplied by at load
    dimension: int = field(default=2, init=False)
    kind: str = field(default="polygon", init=False)

    @classmethod
    def create(
        cls,
        vertices: ArrayLike,
        *,
        name: str = "polygon",
        clean: bool = False,
        tolerances: Tolerances = DEFAULT_TOLERANCES,
    ) -> Polygon:
        """Validate vertices and build a counter-clockwise polygon.

        Parameters
        ----------
        vertices : (n, 2) float
            The boundary in order (either orientation); the last vertex is not a repeat of the first.
        name : str
        clean : bool
            Remove repeated vertices (zero-length edges) and vertices collinear with their neighbours instead
            of raising; what was removed is listed in ``changes``.
        tolerances : Tolerances
            ``geometry`` is relative to the polygon's bounding-box diagonal.

        Returns
        -------
        Polygon

        Raises
        ------
        InvalidInputError
            Wrong shape, NaN or inf, fewer than 3 vertices, repeated or collinear vertices (without
            ``clean``).
        DegenerateGeometryError
            Self-intersection or zero area.
        """
        try:
            v = np.array(vertices, dtype=np.float64)
        except (TypeError, ValueError):
            raise InvalidInputError(f"{name}: vertices must be an (n, 2) array of numbers") from None
        if v.ndim != 2 or v.shape[1] != 2:
            raise InvalidInputError(f"{name}: vertices must have shape (n, 2), got {v.shape}")
        if not np.all(np.isfinite(v)):
            i = int(np.argwhere(~np.isfinite(v))[0, 0])
            raise InvalidInputError(f"{name}: vertex {i} has a NaN or inf coordinate")
        if len(v) >= 2 and np.allclose(v[0], v[-1], rtol=0, atol=0):
            if not clean:
                raise InvalidInputError(
                    f"{name}: the last vertex repeats the first; give each vertex once (or clean=True)"
                )
        changes: list[str] = []
        diag = float(np.linalg.norm(np.ptp(v, axis=0))) if len(v) else 0.0
        eps = tolerances.geometry * max(diag, 1e-300)
        v = cls._dedupe(v, eps, clean, name, changes)
        v = cls._drop_collinear(v, tolerances.geometry, clean, name, changes)
        if len(v) < 3:
            raise InvalidInputError(f"{name}: a polygon needs at least 3 distinct vertices, got {len(v)}")
        cls._check_simple(v, eps * diag, name)
        area2 = float(np.sum(_cross(v, np.roll(v, -1, axis=0))))
        if abs(area2) <= eps * diag:
            raise DegenerateGeometryError(f"{name}: the polygon has zero area")
        if area2 < 0:
            v = v[::-1].copy()
            changes.append("reversed the vertex order to counter-clockwise")
        return cls(v, name, tuple(changes))

    @staticmethod
    def _dedupe(v: FloatArray, eps: float, clean: bool, name: str, changes: list[str]) -> FloatArray:
        nxt = np.roll(v, -1, axis=0)
        same = np.linalg.norm(v - nxt, axis=1) <= eps
        if np.any(same):
            idx = np.flatnonzero(same)
            if not clean:
                i = int(idx[0])
                raise InvalidInputError(
                    f"{name}: vertices {i} and {(i + 1) % len(v)} coincide (a zero-length edge); "
                    "remove the repeat or pass clean=True"
                )
            v = v[~same]
            changes.append(f"removed {len(idx)} repeated vertex(es) at input index {idx.tolist()}")
        # non-consecutive repeats make the boundary touch itself
        if len(v) > 3:
            d = np.linalg.norm(v[:, None, :] - v[None, :, :], axis=-1) if len(v) <= 4000 else None
            if d is not None:
                d[np.arange(len(v)), np.arange(len(v))] = np.inf
                if np.any(d <= eps):
                    i, j = np.argwhere(d <= eps)[0]
                    raise DegenerateGeometryError(
                        f"{name}: vertices {int(i)} and {int(j)} coincide, so the boundary touches itself; "
                        "a simple polygon visits each point once"
                    )
        return v

    @staticmethod
    def _drop_collinear(
        v: FloatArray, eps_angle: float, clean: bool, name: str, changes: list[str]
    ) -> FloatArray:
        removed: list[int] = []
        idx = np.arange(len(v))
        while len(v) >= 3:
            prev = np.roll(v, 1, axis=0)
            nxt = np.roll(v, -1, axis=0)
            a = v - prev
            b = nxt - v
            cr = np.abs(_cross(a, b))
            la, lb = np.linalg.norm(a, axis=1), np.linalg.norm(b, axis=1)
            # collinear: a turning angle below the tolerance (relative to the local edges, so dense convex
            # polygons - 10^6 vertices on a circle - are accepted), or a turn within the coordinates'
            # rounding; the absolute test it replaces refused a 100,000-gon
            big = float(np.abs(v).max())
            lin = cr <= np.maximum(eps_angle * la * lb, 16 * np.finfo(float).eps * big * (la + lb))
            if not np.any(lin):
                break
            i = int(np.flatnonzero(lin)[0])
            if not clean:
                raise InvalidInputError(
                    f"{name}: vertex {i} is collinear with its neighbours; remove it or pass clean=True"
                )
            removed.append(int(idx[i]))
            v = np.delete(v, i, axis=0)
            idx = np.delete(idx, i)
        if removed:
            changes.append(f"removed {len(removed)} collinear vertex(es) at index {sorted(removed)}")
        return v

    @staticmethod
    def _check_simple(v: FloatArray, eps: float, name: str) -> None:
        n = len(v)
        if n == 3:
            return
        a = v
        b = np.roll(v, -1, axis=0)
        # a polygon whose turns all have one sign and whose edges wind once around is convex, hence simple
        e = b - a
        turn = _cross(e, np.roll(e, -1, axis=0))
        if np.all(turn > 0) or np.all(turn < 0):
            ang = np.arctan2(e[:, 1], e[:, 0])
            total = float(np.sum(np.angle(np.exp(1j * (np.roll(ang, -1) - ang)))))
            if abs(abs(total) - 2 * np.pi) < 1e-6:
                return
        if n > 4000:
            Polygon._check_simple_grid(a, b, eps, name)
            return
        chunk = max(1, 2_000_000 // n)
        for start in range(0, n, chunk):
            i = np.arange(start, min(n, start + chunk))[:, None]
            j = np.arange(n)[None, :]
            # non-adjacent pairs only (j > i + 1, and not the closing pair 0 / n-1)
            mask = (j > i + 1) & ~((i == 0) & (j == n - 1))
            if not np.any(mask):
                continue
            hit = segments_intersect(a[i], b[i], a[j], b[j], eps) & mask
            if np.any(hit):
                ii, jj = np.argwhere(hit)[0]
                raise DegenerateGeometryError(
                    f"{name}: edges {int(ii) + start} and {int(jj)} intersect; the polygon must be simple "
                    "(no self-intersections)"
                )

    @staticmethod
    def _check_simple_grid(a: FloatArray, b: FloatArray, eps: float, name: str) -> None:
        """Many vertices: only edges sharing a cell of a uniform grid are tested (linear on average)."""
        n = len(a)
        lo = np.minimum(a, b).min(axis=0)
        hi = np.maximum(a, b).max(axis=0)
        cells = max(1, int(np.sqrt(n)))
        h = max(float((hi - lo).max()) / cells, 1e-300)
        i0 = np.floor((np.minimum(a, b) - lo - eps) / h).astype(np.int64)
        i1 = np.floor((np.maximum(a, b) - lo + eps) / h).astype(np.int64)
        span = (i1 - i0 + 1).prod(axis=1)
        if span.sum() > 50 * n:  # a few edges cross the whole box: the grid does not help
            i0 = np.zeros_like(i0)
            i1 = np.zeros_like(i1)
            span = np.ones(n, dtype=np.int64)
        seg = np.repeat(np.arange(n), span)
        off = np.arange(len(seg)) - np.repeat(np.cumsum(span) - span, span)
        w = np.repeat(i1[:, 0] - i0[:, 0] + 1, span)
        cx = np.repeat(i0[:, 0], span) + off % w
        cy = np.repeat(i0[:, 1], span) + off // w
        key = cx * (cells + 3) + cy
        order = np.argsort(key, kind="stable")
        key, seg = key[order], seg[order]
        for d in range(1, len(key)):
            same = key[d:] == key[:-d]
            if not np.any(same):
                break
            i, j = seg[:-d][same], seg[d:][same]
            i, j = np.minimum(i, j), np.maximum(i, j)
            keep = (j > i + 1) & ~((i == 0) & (j == n - 1))
            i, j = i[keep], j[keep]
            if len(i) == 0:
                continue
            hit = segments_intersect(a[i], b[i], a[j], b[j], eps)
            if np.any(hit):
                k = int(np.flatnonzero(hit)[0])
                raise DegenerateGeometryError(
                    f"{name}: edges {int(i[k])} and {int(j[k])} intersect; the polygon must be simple "
                    "(no self-intersections)")

    # ------------------------------------------------------------------ geometry

    @property
    def n(self) -> int:
        """Number of vertices."""
        return int(len(self.vertices))

    @cached_property
    def edge_vectors(self) -> FloatArray:
        """(n, 2) float: ``v_{i+1} - v_i``."""
        return np.roll(self.vertices, -1, axis=0) - self.vertices

    @cached_property
    def edges(self) -> FloatArray:
        """(n, 2, 2) float: edge ``i`` from ``v_i`` to ``v_{i+1}``."""
        return np.stack([self.vertices, np.roll(self.vertices, -1, axis=0)], axis=1)

    @cached_property
    def edge_lengths(self) -> FloatArray:
        """(n,) float."""
        return np.linalg.norm(self.edge_vectors, axis=1)

    @cached_property
    def inward_normals(self) -> FloatArray:
        """(n, 2) float: unit inward normal of each edge (edge direction turned by +90 degrees)."""
        d = self.edge_vectors / self.edge_lengths[:, None]
        return np.stack([-d[:, 1], d[:, 0]], axis=1)

    @cached_property
    def perimeter(self) -> float:
        """Total boundary length."""
        return float(self.edge_lengths.sum())

    @cached_property
    def _cum(self) -> FloatArray:
        return np.concatenate([[0.0], np.cumsum(self.edge_lengths)])

    @cached_property
    def area(self) -> float:
        """Enclosed area (positive)."""
        return float(0.5 * np.sum(_cross(self.vertices, np.roll(self.vertices, -1, axis=0))))

    @cached_property
    def centroid(self) -> FloatArray:
        """(2,) float: area centroid (centre of mass of the uniform lamina)."""
        v = self.vertices
        w = np.roll(v, -1, axis=0)
        c = _cross(v, w)
        return np.asarray((v + w).T @ c / (6.0 * self.area))

    @cached_property
    def largest_radius(self) -> float:
        """Largest distance from the centroid to the boundary (attained at a vertex)."""
        return float(np.linalg.norm(self.vertices - self.centroid, axis=1).max())

    @cached_property
    def is_convex(self) -> bool:
        """Every turn is a left turn."""
        e = self.edge_vectors
        return bool(np.all(_cross(e, np.roll(e, -1, axis=0)) > 0))

    def convex_hull(self) -> Polygon:
        """The convex hull, as a polygon (scipy's qhull)."""
        from scipy.spatial import ConvexHull

        h = ConvexHull(self.vertices)
        return Polygon(self.vertices[h.vertices], f"hull of {self.name}", ())

    @property
    def exceptional(self) -> bool:
        """Polygons are never exceptional: along an edge the torque of the normal changes linearly."""
        return False

    def boundary(self, s: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Points and inward normals at arc lengths ``s`` (taken modulo the perimeter).

        Parameters
        ----------
        s : float or (m,) float

        Returns
        -------
        points : (m, 2) float (or (2,) for scalar ``s``)
        normals : same shape
        """
        s_arr = np.asarray(s, dtype=np.float64)
        if not np.all(np.isfinite(s_arr)):
            raise InvalidInputError("arc lengths must be finite")
        ss = np.mod(s_arr, self.perimeter)
        i = np.clip(np.searchsorted(self._cum, ss, side="right") - 1, 0, self.n - 1)
        u = (ss - self._cum[i]) / self.edge_lengths[i]
        p = self.vertices[i] + u[..., None] * self.edge_vectors[i]
        return p, self.inward_normals[i]

    def sample_boundary(
        self, n: int, *, seed: int | np.random.Generator | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Points uniformly distributed by length on the boundary, with inward normals.

        Parameters
        ----------
        n : int
        seed : int or Generator, optional

        Returns
        -------
        points, normals : (n, 2) float
        """
        rng = make_rng(seed)
        return self.boundary(rng.uniform(0.0, self.perimeter, size=check_count(n)))

    def wrench_rank(self) -> int:
        """Rank of the frictionless boundary wrench set (3 for every polygon)."""
        s = (np.arange(4 * self.n) + 0.37) * self.perimeter / (4 * self.n)
        p, nrm = self.boundary(s)
        return boundary_wrench_rank(p, nrm, self.centroid, self.largest_radius)

    def info(self) -> dict[str, Any]:
        """Summary for ``polydactyl info``."""
        return {
            "object": self.name, "dimension": 2, "kind": "polygon", "vertices": self.n,
            "edges": self.n, "area": self.area, "perimeter": self.perimeter,
            "centroid": self.centroid.tolist(), "largest_radius": self.largest_radius,
            "convex": self.is_convex, "exceptional": False, "wrench_rank": self.wrench_rank(),
            "changes": list(self.changes),
            "units": self.units or "undeclared (the file's own)", "scale": self.scale,
        }

    def to_json(self) -> dict[str, Any]:
        """The ``{"vertices": [[x, y], ...]}`` document."""
        return {"vertices": self.vertices.tolist()}


def regular_polygon(n: int, radius: float = 1.0, *, name: str | None = None) -> Polygon:
    """A regular n-gon with circumradius ``radius`` centred at the origin, a vertex on the +x axis."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 3:
        raise InvalidInputError(f"a regular polygon needs an integer number of sides >= 3, got {n!r}")
    if not radius > 0:
        raise InvalidInputError(f"a regular polygon needs a positive radius, got {radius!r}")
    a = 2 * np.pi * np.arange(n) / n
    return Polygon.create(radius * np.c_[np.cos(a), np.sin(a)], name=name or f"regular-polygon:{n}")
