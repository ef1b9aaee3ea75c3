r"""Polyhedral meshes: loading through trimesh, fast validation, explicit repair, facets with 2D frames.

A valid mesh is the boundary of a solid: closed (every edge shared by exactly two faces), consistently
oriented outward (every directed edge meets its reverse exactly once, and the signed volume is positive), and
without degenerate faces. Validation is our own vectorised code (one sort of the edge keys, a union-find over
vertices) so that loading plus validating costs at most about twice trimesh's own load.

Facets are maximal groups of coplanar adjacent faces (trimesh's ``facets``; a lone triangle is a facet of its
own), each given as a planar polygon in a frame ``(o, a, b)``: a point of the facet is ``o + u a + v b``, with
``a x b`` the outward normal, so boundary loops that run counter-clockwise seen from outside are
counter-clockwise in ``(u, v)`` — the parametrisation of Ponce et al. (1993).
"""

from __future__ import annotations

import hashlib
import os
import warnings
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from .._jit import njit
from .._tol import DEFAULT_TOLERANCES, Tolerances
from .._typing import ArrayLike, FloatArray, IntArray
from ..errors import DegenerateGeometryError, InvalidInputError, MissingDependencyError, PolydactylError
from ._selfx import first_self_intersection
from .base import MESH_EXTENSIONS, boundary_wrench_rank, check_count, make_rng
from .polygon import Polygon

__all__ = [
    "MESH_EXTENSIONS",
    "Facet",
    "Mesh",
    "MultiBodyError",
    "load_mesh",
    "mesh_bodies",
    "read_mesh_arrays",
    "validate_surface",
]

SELF_INTERSECTION_AUTO_FACES = 200_000
MAX_BODIES = 256


class MultiBodyError(InvalidInputError):
    """A file holds several disconnected bodies; pick one with ``body=``.

    Attributes
    ----------
    bodies : list of dict
        ``{"index", "faces", "volume"}`` of each body, largest first.
    """

    def __init__(self, message: str, bodies: list[dict[str, Any]]) -> None:
        super().__init__(message)
        self.bodies = bodies


@njit()
def _components(faces: IntArray, nv: int) -> IntArray:  # pragma: no cover - numba
    parent = np.arange(nv)

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for f in range(faces.shape[0]):
        a = find(faces[f, 0])
        for c in range(1, 3):
            b = find(faces[f, c])
            if a != b:
                parent[b] = a
    for v in range(nv):
        parent[v] = find(v)
    return parent


@njit()
def _edge_keys(f: IntArray, nv: int) -> IntArray:  # pragma: no cover - numba
    """Undirected edge key times two plus the direction bit, for every face edge."""
    m = f.shape[0]
    key = np.empty(3 * m, dtype=np.int64)
    for i in range(m):
        for c in range(3):
            a = f[i, c]
            b = f[i, (c + 1) % 3]
            if a < b:
                key[3 * i + c] = (a * nv + b) * 2
            else:
                key[3 * i + c] = (b * nv + a) * 2 + 1
    return key


@njit()
def _edge_counts(key: IntArray) -> tuple[int, int, int]:  # pragma: no cover - numba
    """Boundary, non-manifold and misoriented edges from the sorted keys."""
    boundary = 0
    nonmanifold = 0
    misoriented = 0
    n = key.shape[0]
    i = 0
    while i < n:
        j = i + 1
        while j < n and (key[j] >> 1) == (key[i] >> 1):
            j += 1
        cnt = j - i
        if cnt == 1:
            boundary += 1
        elif cnt > 2:
            nonmanifold += 1
        elif (key[i] & 1) == (key[i + 1] & 1):
            misoriented += 1
        i = j
    return boundary, nonmanifold, misoriented


def _edge_scan(f: IntArray, nv: int) -> tuple[int, int, int]:
    """Sort directed-edge keys once (numpy's vectorised sort) and count defective edges."""
    key = _edge_keys(f, nv)
    key.sort()
    return _edge_counts(key)


@njit()
def _face_labels(f: IntArray, nv: int) -> tuple[IntArray, int]:  # pragma: no cover - numba
    """Connected bodies: a body label per face (union-find over vertices), and the count."""
    root = _components(f, nv)
    ids = np.full(nv, -1, dtype=np.int64)
    labels = np.empty(f.shape[0], dtype=np.int64)
    n = 0
    for i in range(f.shape[0]):
        r = root[f[i, 0]]
        if ids[r] < 0:
            ids[r] = n
            n += 1
        labels[i] = ids[r]
    return labels, n


@njit()
def _face_scan(v: FloatArray, f: IntArray, rel: float,
               min_len: float) -> tuple[int, float]:  # pragma: no cover - numba
    """Count degenerate faces and sum the signed volume, in one pass.

    A face is degenerate when its normal is not determined: twice its area is at most ``rel`` times its
    longest edge squared (a height below ``rel`` of that edge: collinear vertices), or its longest edge is
    at most ``min_len`` (collapsed to a point). Thin but well-defined slivers (a mesh boolean leaves them
    where pieces touch) are valid faces.
    """
    deg = 0
    vol = 0.0
    for i in range(f.shape[0]):
        a, b, c = f[i, 0], f[i, 1], f[i, 2]
        ux, uy, uz = v[b, 0] - v[a, 0], v[b, 1] - v[a, 1], v[b, 2] - v[a, 2]
        wx, wy, wz = v[c, 0] - v[a, 0], v[c, 1] - v[a, 1], v[c, 2] - v[a, 2]
        cx, cy, cz = uy * wz - uz * wy, uz * wx - ux * wz, ux * wy - uy * wx
        ex, ey, ez = wx - ux, wy - uy, wz - uz
        l2 = max(ux * ux + uy * uy + uz * uz, wx * wx + wy * wy + wz * wz, ex * ex + ey * ey + ez * ez)
        if np.sqrt(cx * cx + cy * cy + cz * cz) <= rel * l2 or np.sqrt(l2) <= min_len:
            deg += 1
        vol += v[a, 0] * cx + v[a, 1] * cy + v[a, 2] * cz
    return deg, vol / 6.0


@dataclass(frozen=True)
class SurfaceReport:
    """What validation found (internal and for ``polydactyl info``)."""

    boundary_edges: int
    nonmanifold_edges: int
    misoriented_edges: int
    degenerate_faces: int
    volume: float
    labels: IntArray  # (n_faces,) body label per face
    n_bodies: int

    @property
    def closed(self) -> bool:
        """Every edge is shared by exactly two faces."""
        return self.boundary_edges == 0 and self.nonmanifold_edges == 0

    @property
    def oriented(self) -> bool:
        """Every shared edge is traversed in opposite directions by its two faces."""
        return self.misoriented_edges == 0


def validate_surface(vertices: FloatArray, faces: IntArray, tol: float) -> SurfaceReport:
    """Check closedness, orientation, degenerate faces and bodies of a triangle mesh.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    tol : float
        Faces with area below ``tol * diag**2`` are degenerate (``diag`` the bounding-box diagonal).

    Returns
    -------
    SurfaceReport
    """
    nv = len(vertices)
    f = np.ascontiguousarray(faces, dtype=np.int64)
    boundary, nonmanifold, misoriented = _edge_scan(f, nv)
    diag = float(np.linalg.norm(np.ptp(vertices, axis=0))) if nv else 0.0
    # signed volume about the bounding box's centre (about the origin it cancels away far from it)
    centre = 0.5 * (vertices.min(axis=0) + vertices.max(axis=0)) if nv else np.zeros(3)
    degenerate, volume = _face_scan(np.ascontiguousarray(vertices - centre), f, tol, tol * diag)
    labels, n_bodies = _face_labels(f, nv)
    return SurfaceReport(boundary, nonmanifold, misoriented, degenerate, volume, labels, n_bodies)


@dataclass(frozen=True, eq=False)
class Facet:
    """A maximal planar region of a mesh's boundary: a set of coplanar triangles.

    A real mesh's facet can have holes, pinched vertices and a boundary that touches itself, so a facet is
    its triangles first; its boundary is made a simple polygon only on demand (:attr:`polygon`), and
    :attr:`convex` says whether it is one convex polygon without holes (what the algorithms that need
    half-planes use; the others work triangle by triangle).

    Attributes
    ----------
    faces : (f,) int
        Mesh faces in the facet.
    normal : (3,) float
        Outward unit normal (the inward normal is ``-normal``).
    origin, a, b : (3,) float
        Frame: a point of the facet is ``origin + u a + v b``; ``a x b = normal``.
    loops : tuple of (m, 2) float arrays
        The boundary loops in ``(u, v)``, the one enclosing the largest area first.
    triangles : (f, 3, 2) float
        The facet's triangles in ``(u, v)``, counter-clockwise.
    area : float
    """

    faces: IntArray
    normal: FloatArray
    origin: FloatArray
    a: FloatArray
    b: FloatArray
    loops: tuple[FloatArray, ...]
    triangles: FloatArray
    area: float

    @property
    def inward_normal(self) -> FloatArray:
        """(3,) float."""
        return -self.normal

    @property
    def holes(self) -> tuple[FloatArray, ...]:
        """Inner boundary loops in ``(u, v)`` (and the extra loops of a boundary that touches itself)."""
        return self.loops[1:]

    @cached_property
    def polygon(self) -> Polygon:
        """The outer boundary as a simple polygon in ``(u, v)``, counter-clockwise, collinear points removed.

        Raises
        ------
        InvalidInputError
            The boundary touches or crosses itself (a pinched facet): use :attr:`triangles`.
        """
        return Polygon.create(self.loops[0], name="facet", clean=True)

    @cached_property
    def convex_vertices(self) -> FloatArray | None:
        """The facet as one convex polygon, or ``None``.

        ``(n, 2)`` counter-clockwise in ``(u, v)`` with collinear points removed; ``None`` when the facet is
        not one convex polygon (holes, a reflex corner, a boundary that winds more than once).
        """
        if len(self.loops) != 1:
            return None
        q = np.asarray(self.loops[0], dtype=np.float64)
        size = float(np.ptp(q, axis=0).max()) if len(q) else 0.0
        for _ in range(len(q)):
            if len(q) < 3:
                return None
            e_in = q - np.roll(q, 1, axis=0)
            e_out = np.roll(q, -1, axis=0) - q
            cr = e_in[:, 0] * e_out[:, 1] - e_in[:, 1] * e_out[:, 0]
            flat = np.abs(cr) <= 1e-12 * size * size
            if not flat.any():
                break
            q = q[~flat]
        if np.any(cr < 0):
            return None
        # all left turns: simple iff the boundary turns once (a star polygon's turns add to 4 pi or more)
        turn = np.arctan2(cr, np.einsum("ij,ij->i", e_in, e_out)).sum()
        area = 0.5 * float(np.sum(q[:, 0] * np.roll(q[:, 1], -1) - np.roll(q[:, 0], -1) * q[:, 1]))
        if abs(turn - 2 * np.pi) > 1e-6 or abs(area - self.area) > 1e-9 * max(self.area, 1e-300):
            return None
        return np.ascontiguousarray(q)

    @property
    def convex(self) -> bool:
        """True when the facet is one convex polygon without holes (:attr:`convex_vertices`)."""
        return self.convex_vertices is not None

    def to_world(self, uv: ArrayLike) -> FloatArray:
        """Map ``(..., 2)`` facet coordinates to ``(..., 3)`` points."""
        q = np.asarray(uv, dtype=np.float64)
        return np.asarray(self.origin + q[..., :1] * self.a + q[..., 1:2] * self.b)

    def to_uv(self, points: ArrayLike) -> FloatArray:
        """Map ``(..., 3)`` points (in the facet's plane) to ``(..., 2)`` facet coordinates."""
        d = np.asarray(points, dtype=np.float64) - self.origin
        return np.stack([d @ self.a, d @ self.b], axis=-1)


@dataclass(frozen=True, eq=False)
class Mesh:
    """A validated closed triangle mesh bounding one solid, oriented outward.

    Attributes
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        Counter-clockwise seen from outside.
    name : str
        Spec string or file path.
    repairs : tuple of str
        What ``repair=True`` changed.
    body : int or None
        Which body of a multi-body file this is.
    self_intersection_checked : bool
        Whether validation looked for intersecting faces (see ``check_self_intersection``).
    model : str
        Which model of the input this is: ``"as given"``, ``"body K of N"``, ``"union of N bodies"`` or
        ``"exact union of the solid it bounds"`` (see ``exact_union`` of :meth:`create`).
    units : str or None
        ``"m"`` when the lengths are metres (a URDF, or units declared at load), ``None`` when they are the
        file's own undeclared units.
    scale : float
        The factor the file's coordinates were multiplied by at load (units and ``scale`` together).
    """

    vertices: FloatArray
    faces: IntArray
    name: str = "mesh"
    repairs: tuple[str, ...] = ()
    body: int | None = None
    analytic_exceptional: bool | None = None
    self_intersection_checked: bool = False
    model: str = "as given"
    units: str | None = None
    scale: float = 1.0
    # (digest of the vertices, convex pieces) or None: see convex_pieces; a field so that copies made with
    # dataclasses.replace keep it (the digest then says whether it still describes their vertices)
    _convex_pieces: tuple[bytes, tuple[tuple[FloatArray, IntArray], ...]] | None = field(
        default=None, repr=False)
    dimension: int = field(default=3, init=False)
    kind: str = field(default="mesh", init=False)

    @classmethod
    def create(
        cls,
        vertices: ArrayLike,
        faces: ArrayLike,
        *,
        name: str = "mesh",
        repair: bool = False,
        body: int | str | None = None,
        tolerances: Tolerances = DEFAULT_TOLERANCES,
        analytic_exceptional: bool | None = None,
        check_self_intersection: bool | None = None,
        merge: bool = True,
        exact_union: bool = True,
    ) -> Mesh:
        """Validate (and optionally repair) a triangle mesh.

        Parameters
        ----------
        vertices : (n, 3) float
        faces : (m, 3) int
        name : str
            Used in messages.
        repair : bool
            Merge nearby vertices, drop degenerate faces, fill small holes, fix winding and inversion;
            when that still leaves it refused (and ``body`` is None or "union"), remesh the solid of
            generalized winding number >= 1/2 (:func:`_remesh_winding`, the ``meshes`` extra). ``repairs``
            lists what changed. Without it any defect raises. A mesh that loads as given is returned as
            given: repair never refuses what the default loads.
        body : int, "largest", "union" or None
            For multi-body input: which body (indices are largest-volume first), or ``"union"``: the
            bodies' union as one solid (manifold3d's mesh booleans; inward-facing bodies are turned outward
            first). ``None`` (default) takes the union when it is one connected solid (overlapping convex
            pieces, as VHACD writes them) and raises :class:`MultiBodyError` listing the bodies otherwise.
            ``model`` records which was used.
        tolerances : Tolerances
        analytic_exceptional : bool, optional
            Set by the catalog for shapes known to be exceptional (e.g. a cylinder's mesh).
        check_self_intersection : bool or None
            Look for pairs of non-adjacent faces that intersect (a grid broad phase and Moller's
            triangle-triangle test; faces sharing a vertex are not tested). ``None`` (default): check meshes
            of up to ``SELF_INTERSECTION_AUTO_FACES`` (200,000) faces, where it costs well under a second,
            and skip larger ones (about 0.7 s per million faces); whether it ran is recorded in
            ``self_intersection_checked`` and reported by :meth:`info`.
        merge : bool
            Merge *exactly* coincident vertices first (default). Lossless: mesh exporters duplicate a vertex
            per face group (normals, texture coordinates), which splits one solid into a triangle soup.
            Recorded in ``repairs``.
        exact_union : bool
            When the surface is refused as given (it crosses itself, has degenerate faces, or bodies that
            manifold3d cannot unite) but its directed edges pair up (so its winding number is defined
            everywhere), take the solid it bounds, the points of winding number >= 1, computed in exact
            arithmetic (libigl's CGAL booleans, the ``meshes`` extra); touching solids of the result get
            their own vertex copies, rounding slivers are collapsed, cavities filled. Recorded in ``repairs``
            and ``model``. Only with ``body`` None or "union", and up to 200,000 faces. ``False`` refuses.

        Returns
        -------
        Mesh

        Raises
        ------
        InvalidInputError
            Wrong shapes, NaN, out-of-range face indices, or several bodies without ``body=``
            (:class:`MultiBodyError`).
        DegenerateGeometryError
            Open, non-manifold, inconsistently oriented, inside-out, self-intersecting or zero-volume meshes,
            degenerate faces.
        """
        args = (vertices, faces, name, body, tolerances, analytic_exceptional, check_self_intersection, merge,
                exact_union)
        if repair:
            try:
                return cls._create(*args, repair=False)
            except (DegenerateGeometryError, MultiBodyError):
                pass  # repair it
            return cls._repaired(*args)
        return cls._create(*args, repair=False)

    @classmethod
    def _repaired(cls, vertices: ArrayLike, faces: ArrayLike, name: str, body: int | str | None,
                  tolerances: Tolerances, analytic_exceptional: bool | None,
                  check_self_intersection: bool | None, merge: bool, exact_union: bool) -> Mesh:
        """:meth:`create` with ``repair=True`` past the as-given attempt: the local repairs, then a remesh."""
        args = (vertices, faces, name, body, tolerances, analytic_exceptional, check_self_intersection, merge,
                exact_union)
        try:
            return cls._create(*args, repair=True)
        except (DegenerateGeometryError, MultiBodyError) as exc:
            if body not in (None, "union"):
                raise
            first = exc
        # the last resort: the solid the surface bounds by its generalized winding number, remeshed
        v = np.asarray(vertices, dtype=np.float64)
        f = np.asarray(faces).astype(np.int64)
        V, F, note = _remesh_winding(v, f)
        if V is None:
            first.args = (f"{first}; {note}",)
            raise first
        try:
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                m = cls._create(V, F, name, body, tolerances, analytic_exceptional, check_self_intersection,
                                True, exact_union, repair=False)
        except PolydactylError as exc2:
            first.args = (f"{first}; remeshed as the solid of winding number >= 1/2, it is no valid solid "
                          f"either: {_reason(exc2, name)}",)
            raise first from None
        return _as_model(m, "solid of winding number >= 1/2, remeshed", [note])

    @classmethod
    def _create(cls, vertices: ArrayLike, faces: ArrayLike, name: str, body: int | str | None,
                tolerances: Tolerances, analytic_exceptional: bool | None,
                check_self_intersection: bool | None, merge: bool, exact_union: bool, *, repair: bool
                ) -> Mesh:
        """:meth:`create` for one value of ``repair`` (repair=True here repairs even a valid mesh)."""
        try:
            v = np.array(vertices, dtype=np.float64)
            f = np.array(faces)
        except (TypeError, ValueError):
            raise InvalidInputError(f"{name}: vertices and faces must be numeric arrays") from None
        if v.ndim != 2 or v.shape[1] != 3 or len(v) < 4:
            raise InvalidInputError(f"{name}: vertices must have shape (n >= 4, 3), got {v.shape}")
        if f.ndim != 2 or f.shape[1] != 3 or len(f) < 4:
            raise InvalidInputError(f"{name}: faces must be triangles, shape (m >= 4, 3), got {f.shape}")
        if not np.issubdtype(f.dtype, np.integer):
            if not np.all(np.mod(f, 1) == 0):
                raise InvalidInputError(f"{name}: face indices must be integers")
            f = f.astype(np.int64)
        f = f.astype(np.int64)
        if not np.all(np.isfinite(v)):
            raise InvalidInputError(f"{name}: vertex {int(np.argwhere(~np.isfinite(v))[0, 0])} is NaN or inf")
        if f.min() < 0 or f.max() >= len(v):
            raise InvalidInputError(f"{name}: face indices must lie in [0, {len(v) - 1}]")
        repairs: list[str] = []
        if merge:
            v, f = _merge_exact(v, f, repairs)
        if repair:
            v, f = _repair(v, f, tolerances, repairs)
        try:
            return cls._validated(v, f, name, repair, body, tolerances, analytic_exceptional,
                                  check_self_intersection, list(repairs))
        except (DegenerateGeometryError, MultiBodyError) as exc:
            # a surface whose directed edges pair up bounds a solid (the points of winding number >= 1)
            # even when it crosses itself: take that solid exactly (libigl's CGAL booleans)
            if (not exact_union or body not in (None, "union") or len(f) > SELF_INTERSECTION_AUTO_FACES
                    or not _winding_closed(f)):
                raise
            if _flat(v, f):
                # a closed surface around (almost) no volume (a sheet, or a sheet whose holes repair closed)
                # bounds no solid to take, and CGAL spends minutes on such coplanar input
                raise
            V, F, note = _exact_union(v, f)
            if V is None:
                exc.args = (f"{exc}; {note}",)
                raise
            inner: list[str] = []
            try:
                V, F = _clean_exact(V, F, tolerances, inner)
                m = cls._validated(V, F, name, repair, body, tolerances, analytic_exceptional,
                                   check_self_intersection, inner, parts_ok=True)
            except PolydactylError as exc2:
                exc.args = (f"{exc}; the exact union of the solid it bounds is no valid solid either: "
                            f"{_reason(exc2, name)}",)
                raise exc from None
        extra = [f"took the exact union of the solid the surface bounds (points of winding number >= 1; "
                 f"libigl's CGAL booleans): crossings and degenerate faces resolved, {len(f)} -> "
                 f"{len(m.faces)} faces" + (f"; {note}" if note else "")]
        return _as_model(m, "exact union of the solid it bounds", repairs + extra)

    @classmethod
    def _validated(cls, v: FloatArray, f: IntArray, name: str, repair: bool, body: int | str | None,
                   tolerances: Tolerances, analytic_exceptional: bool | None,
                   check_self_intersection: bool | None, repairs: list[str], parts_ok: bool = False
                   ) -> Mesh:
        rep = validate_surface(v, f, tolerances.geometry)
        model = "as given"
        pieces = None
        if parts_ok and rep.n_bodies > 1:
            # the exact union's disjoint parts (solids apart, or touching at a vertex or an edge)
            model = f"{rep.n_bodies} disjoint parts held as one rigid object"
        elif (rep.n_bodies > 1 or rep.nonmanifold_edges) and body in (None, "union"):
            v, f, rep, model, pieces = _union(v, f, rep, name, tolerances, repairs, required=body == "union")
        if rep.n_bodies > 1 and not model.startswith("union") and not parts_ok:
            n_in = int(rep.n_bodies)
            v, f, body_i, rep = _pick_body(v, f, rep, None if body == "union" else body, name, tolerances,
                                           repair, repairs)
            model = f"body {body_i} of {n_in}"
        else:
            if body not in (None, 0, "largest", "union"):
                raise InvalidInputError(f"{name}: has one body; body={body!r} does not exist")
            body_i = None
        _raise_defects(rep, name, repair)
        if check_self_intersection is None:
            check_self_intersection = len(f) <= SELF_INTERSECTION_AUTO_FACES
        if check_self_intersection:
            hit = first_self_intersection(v, f, tolerances.geometry)
            if hit is not None:
                raise DegenerateGeometryError(
                    f"{name}: faces {hit[0]} and {hit[1]} intersect: the surface crosses itself, so it "
                    "bounds no solid (repair cannot fix this; remesh or pick another body)"
                )
        m = cls(v, f, name, tuple(repairs), body_i, analytic_exceptional, bool(check_self_intersection),
                model)
        if pieces is not None and model.startswith("union"):
            _set_pieces(m, pieces)
        return m

    # ------------------------------------------------------------------ properties

    @cached_property
    def _tri(self) -> FloatArray:
        return np.asarray(self.vertices[self.faces])

    @property
    def convex_pieces(self) -> list[tuple[FloatArray, IntArray]] | None:
        """The convex bodies whose union this mesh is, as ``(vertices, faces)`` pairs, or None.

        Set when the mesh was loaded as the union of convex bodies (a VHACD decomposition, as pybullet_data's
        ``*_vhacd`` objects and many URDF collision meshes are): the simulations collide these pieces as
        they are, exact and without a convex decomposition of their own. None for any other mesh, and for a
        copy whose vertices were changed afterwards (the pieces would no longer describe it).
        """
        got = self._convex_pieces
        if got is None or got[0] != _vertex_digest(self.vertices):
            return None
        if "_convex_hulls" not in self.__dict__:
            # decided on first use, not at load (a Qhull per body: the corpus has files of thousands)
            found = [_hull_if_convex(p, q, DEFAULT_TOLERANCES) for p, q in got[1]]
            self.__dict__["_convex_hulls"] = None if any(h is None for h in found) else found
        hulls: list[tuple[FloatArray, IntArray]] | None = self.__dict__["_convex_hulls"]
        return None if hulls is None else [(p.copy(), q.copy()) for p, q in hulls]

    @cached_property
    def face_normals(self) -> FloatArray:
        """(m, 3) float: outward unit face normals."""
        t = self._tri
        c = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        return np.asarray(c / np.linalg.norm(c, axis=1, keepdims=True))

    @property
    def inward_normals(self) -> FloatArray:
        """(m, 3) float: inward unit face normals (the contact normals)."""
        return -self.face_normals

    @cached_property
    def face_areas(self) -> FloatArray:
        """(m,) float."""
        t = self._tri
        return np.asarray(0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1))

    @cached_property
    def area(self) -> float:
        """Surface area."""
        return float(self.face_areas.sum())

    @cached_property
    def _mass(self) -> tuple[float, FloatArray]:
        # about the bounding box's centre: about the origin, a mesh far from it loses every digit of its
        # volume to cancellation (a 0.8 cm^3 bunny at 1e6 read -335)
        o = 0.5 * (self.vertices.min(axis=0) + self.vertices.max(axis=0))
        t = self._tri - o
        det = np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2]))
        vol = det.sum() / 6.0
        com = (det[:, None] * t.sum(axis=1)).sum(axis=0) / (24.0 * vol)
        return float(vol), np.asarray(com + o)

    @property
    def volume(self) -> float:
        """Enclosed volume (positive)."""
        return self._mass[0]

    @property
    def centroid(self) -> FloatArray:
        """(3,) float: centre of mass of the uniform solid."""
        return self._mass[1]

    @property
    def center_mass(self) -> FloatArray:
        """Alias of :attr:`centroid`."""
        return self._mass[1]

    @cached_property
    def largest_radius(self) -> float:
        """Largest distance from the centroid to the boundary (attained at a vertex)."""
        return float(np.linalg.norm(self.vertices - self.centroid, axis=1).max())

    @cached_property
    def trimesh(self) -> Any:
        """The mesh as a ``trimesh.Trimesh`` (not re-processed)."""
        import trimesh

        return trimesh.Trimesh(self.vertices, self.faces, process=False, validate=False)

    @cached_property
    def facets(self) -> tuple[Facet, ...]:
        """Maximal coplanar face groups as planar polygons with frames, largest area first."""
        tm = self.trimesh
        groups = [np.asarray(g, dtype=np.int64) for g in tm.facets]
        covered = np.zeros(len(self.faces), dtype=bool)
        for g in groups:
            covered[g] = True
        groups += [np.array([i]) for i in np.flatnonzero(~covered)]
        out = [self._facet(g) for g in groups]
        out.sort(key=lambda fc: -fc.area)
        return tuple(out)

    @cached_property
    def convex_cells(self) -> tuple[IntArray, FloatArray]:
        """Convex planar cells covering the boundary: ``(cell of each face (m,) int, cell centroids (c, 3))``.

        A cell is a facet that is one convex polygon, or a single triangle of any other facet; the centroid
        is area-weighted. No :class:`Facet` is built: a connected coplanar group is convex exactly when its
        area equals the area of the convex hull of its vertices in its plane (to 1e-6), which also accepts a
        convex facet whose triangulation has T-junctions (its boundary loops touch themselves).
        """
        from scipy.spatial import ConvexHull, QhullError

        m = len(self.faces)
        cell = np.arange(m, dtype=np.int64)
        areas = self.face_areas
        for g in self.trimesh.facets:
            g = np.asarray(g, dtype=np.int64)
            n = self.face_normals[g[0]]
            a = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
            a /= np.linalg.norm(a)
            b = np.cross(n, a)
            V = self.vertices[np.unique(self.faces[g])]
            uv = np.stack([V @ a, V @ b], axis=1)
            try:
                hull_area = float(ConvexHull(uv).volume)
            except QhullError:
                continue
            if abs(hull_area - float(areas[g].sum())) <= 1e-6 * hull_area:
                cell[g] = g[0]
        _, inv = np.unique(cell, return_inverse=True)
        cell = np.asarray(inv, dtype=np.int64).reshape(-1)
        w = np.bincount(cell, weights=areas)
        tri_c = self._tri.mean(axis=1)
        sums = np.stack([np.bincount(cell, weights=areas * tri_c[:, k]) for k in range(3)], axis=1)
        cen = np.asarray(sums / w[:, None], dtype=np.float64)
        return cell, np.ascontiguousarray(cen)

    def _facet(self, g: IntArray) -> Facet:
        fa = self.faces[g]
        areas = self.face_areas[g]
        nrm = (self.face_normals[g] * areas[:, None]).sum(axis=0)
        nrm /= np.linalg.norm(nrm)
        loops = [fa[0].copy()] if len(g) == 1 else _boundary_loops(fa)
        outer_first = loops[0]
        p0, p1 = self.vertices[outer_first[0]], self.vertices[outer_first[1]]
        a = p1 - p0
        a -= (a @ nrm) * nrm
        a /= np.linalg.norm(a)
        b = np.cross(nrm, a)
        cent = (self._tri[g].mean(axis=1) * areas[:, None]).sum(axis=0) / areas.sum()
        o = cent - ((cent - p0) @ nrm) * nrm
        uv_loops = [np.stack([(self.vertices[lp] - o) @ a, (self.vertices[lp] - o) @ b], 1) for lp in loops]
        signed = [0.5 * float(np.sum(q[:, 0] * np.roll(q[:, 1], -1) - np.roll(q[:, 0], -1) * q[:, 1]))
                  for q in uv_loops]
        order = np.argsort(-np.abs(signed), kind="stable")
        outer = uv_loops[int(order[0])]
        if signed[int(order[0])] < 0:
            outer = outer[::-1]
        tri = np.stack([(self._tri[g] - o) @ a, (self._tri[g] - o) @ b], axis=-1)
        e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
        cw = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] < 0
        tri[cw] = tri[cw][:, ::-1]
        lps = (outer, *(uv_loops[int(i)] for i in order[1:]))
        return Facet(g, nrm, o, a, b, lps, np.ascontiguousarray(tri), float(areas.sum()))

    @property
    def exceptional(self) -> bool:
        """No frictionless closure grasp exists: analytic for catalog shapes, else the wrench rank < 6."""
        if self.analytic_exceptional is not None:
            return self.analytic_exceptional
        return self.wrench_rank() < 6

    def wrench_rank(self, samples: int = 4000) -> int:
        """Numerical rank of the frictionless wrench set of (seeded) boundary samples."""
        p, n = self.sample_boundary(samples, seed=0)
        return boundary_wrench_rank(p, n, self.centroid, self.largest_radius)

    def sample_boundary(
        self, n: int, *, seed: int | np.random.Generator | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Points uniformly distributed by area on the surface, with inward normals.

        Parameters
        ----------
        n : int
        seed : int or Generator, optional

        Returns
        -------
        points, normals : (n, 3) float
        """
        p, face = self._sample_faces(check_count(n), make_rng(seed))
        return p, self.inward_normals[face]

    def _sample_faces(self, n: int, rng: np.random.Generator, weights: FloatArray | None = None
                      ) -> tuple[FloatArray, IntArray]:
        """``n`` points, each on a face drawn by ``weights`` (default: area), uniform on it; and the faces."""
        cdf = np.cumsum(self.face_areas if weights is None else weights)
        face = np.minimum(np.searchsorted(cdf, rng.uniform(0, cdf[-1], size=n)), len(cdf) - 1)
        r1 = np.sqrt(rng.uniform(size=n))
        r2 = rng.uniform(size=n)
        t = self._tri[face]
        p = (1 - r1)[:, None] * t[:, 0] + (r1 * (1 - r2))[:, None] * t[:, 1] + (r1 * r2)[:, None] * t[:, 2]
        return p, face

    def info(self, *, facets: bool = True) -> dict[str, Any]:
        """Summary for ``polydactyl info``."""
        d: dict[str, Any] = {
            "object": self.name, "dimension": 3, "kind": "mesh", "vertices": int(len(self.vertices)),
            "faces": int(len(self.faces)), "area": self.area, "volume": self.volume,
            "centroid": self.centroid.tolist(), "largest_radius": self.largest_radius,
            "exceptional": self.exceptional, "wrench_rank": self.wrench_rank(),
            "repairs": list(self.repairs), "model": self.model,
            "self_intersection_checked": self.self_intersection_checked,
            "units": self.units or "undeclared (the file's own)", "scale": self.scale,
        }
        if facets:
            # counted from the coplanar groups (building each facet's polygon can fail on a pinched facet)
            groups = self.trimesh.facets
            d["facets"] = len(groups) + len(self.faces) - int(sum(len(g) for g in groups))
        if self.body is not None:
            d["body"] = self.body
        return d


def _boundary_loops(fa: IntArray) -> list[IntArray]:
    """Directed boundary loops of a face group (edges whose reverse is not in the group)."""
    e = np.concatenate([fa[:, [0, 1]], fa[:, [1, 2]], fa[:, [2, 0]]])
    s = {(int(x), int(y)) for x, y in e}
    bnd = [(x, y) for x, y in s if (y, x) not in s]
    nxt: dict[int, list[int]] = {}
    for x, y in bnd:
        nxt.setdefault(x, []).append(y)
    loops: list[IntArray] = []
    used: set[tuple[int, int]] = set()
    for x0, y0 in sorted(bnd):
        if (x0, y0) in used:
            continue
        loop = [x0]
        x, y = x0, y0
        while True:
            used.add((x, y))
            if y == x0:
                break
            loop.append(y)
            cands = [z for z in nxt.get(y, []) if (y, z) not in used]
            if not cands:
                break
            x, y = y, cands[0]
        loops.append(np.array(loop, dtype=np.int64))
    return loops


_REPAIR_HINT = "; pass repair=True (CLI: --repair) to attempt a repair"


def _raise_defects(rep: SurfaceReport, name: str, repaired: bool) -> None:
    hint = "" if repaired else _REPAIR_HINT
    if rep.degenerate_faces:
        raise DegenerateGeometryError(f"{name}: {rep.degenerate_faces} degenerate (zero-area) faces{hint}")
    if rep.nonmanifold_edges:
        raise DegenerateGeometryError(
            f"{name}: {rep.nonmanifold_edges} non-manifold edges (shared by more than two faces); "
            "the surface must bound one solid"
        )
    if rep.boundary_edges:
        raise DegenerateGeometryError(
            f"{name}: the surface is open ({rep.boundary_edges} boundary edges); a grasped object must be "
            f"closed{hint}"
        )
    if rep.misoriented_edges:
        raise DegenerateGeometryError(
            f"{name}: faces are not consistently oriented ({rep.misoriented_edges} edges traversed "
            f"twice in the same direction){hint}"
        )
    if abs(rep.volume) <= 0.0 or not np.isfinite(rep.volume):
        raise DegenerateGeometryError(f"{name}: the closed surface encloses zero volume")
    if rep.volume < 0:
        raise DegenerateGeometryError(f"{name}: the faces are oriented inward (negative volume){hint}")


def _merge_exact(v: FloatArray, f: IntArray, repairs: list[str]) -> tuple[FloatArray, IntArray]:
    """Merge vertices with identical coordinates (order of first occurrence kept; lossless)."""
    _, first, inv = np.unique(v, axis=0, return_index=True, return_inverse=True)
    if len(first) == len(v):
        return v, f
    order = np.argsort(first, kind="stable")
    rank = np.empty(len(order), dtype=np.int64)
    rank[order] = np.arange(len(order))
    f2 = rank[np.asarray(inv).reshape(-1)][f]
    repairs.append(f"merged {len(v) - len(first)} exactly coincident vertices (lossless)")
    return np.ascontiguousarray(v[first[order]]), f2


def _union(v: FloatArray, f: IntArray, rep: SurfaceReport, name: str, tol: Tolerances, repairs: list[str],
           required: bool) -> tuple[FloatArray, IntArray, SurfaceReport, str, list[Any] | None]:
    """The union of a multi-body mesh's bodies (manifold3d), and the bodies when each is convex.

    Each body must be closed, consistently oriented and free of degenerate faces; an inside-out body is
    turned outward first. When a body cannot take part, the input is returned unchanged (the caller lists
    the bodies), unless ``required``, which raises the reason. The last value holds the bodies as ``(V, F)``
    (outward), for :attr:`Mesh.convex_pieces`; None when there is no union.
    """
    try:
        import manifold3d
    except ImportError as exc:  # pragma: no cover - a core dependency
        raise MissingDependencyError(
            "the union of a mesh's bodies needs manifold3d: pip install manifold3d") from exc
    # bodies by shared edges, not vertices: closed pieces touching at a vertex or an edge (merging exactly
    # coincident vertices joins them) are separate pieces of the union; if that cuts a piece open (a piece
    # with a non-manifold edge of its own), the vertex-connected bodies are the pieces instead
    lab, n_pieces = _edge_components(f, v)
    if n_pieces < 2 and rep.n_bodies < 2:
        return v, f, rep, "as given", None
    built = _pieces(v, f, lab, n_pieces, tol, manifold3d)
    if isinstance(built, str) and n_pieces != rep.n_bodies:
        lab, n_pieces = rep.labels, rep.n_bodies
        built = _pieces(v, f, lab, n_pieces, tol, manifold3d)
    if isinstance(built, str):
        if required:
            raise DegenerateGeometryError(f"{name}: {built}, so the bodies have no union")
        return v, f, rep, "as given", None
    parts, hulls, bodies = built
    try:
        V, F, rep2, collapsed = _boolean_union(parts, tol, manifold3d)
    except manifold3d.ManifoldError as exc:
        if required:
            raise DegenerateGeometryError(f"{name}: the union of its bodies failed ({exc})") from None
        return v, f, rep, "as given", None
    if len(F) < 4:
        if required:
            raise DegenerateGeometryError(f"{name}: the union of its bodies is empty")
        return v, f, rep, "as given", None
    if rep2 is not None and rep2.n_bodies > 1:
        closed = _close_gaps(bodies, rep2.n_bodies, tol, manifold3d)
        if closed is not None:
            V, F, rep2, collapsed, bodies, gap_note = closed
            repairs.append(gap_note)
    parts_txt = "" if rep2.n_bodies == 1 else f", {rep2.n_bodies} disjoint parts held as one rigid object"
    if hulls:
        repairs.append(f"replaced {hulls} convex bodies with degenerate, non-manifold or crossing faces by "
                       "their convex hulls (vertices in convex position: the intended solids)")
    repairs.append(f"took the union of {n_pieces} bodies (manifold3d){parts_txt}")
    if collapsed:
        repairs.append(f"collapsed the union's collinear slivers (vertices moved by at most {collapsed:g} of "
                       "its size)")
    return V, F, rep2, f"union of {n_pieces} bodies{parts_txt}", bodies


def _boolean_union(parts: list[Any], tol: Tolerances, manifold3d: Any, simplify: float = 0.0
                   ) -> tuple[FloatArray, IntArray, Any, float]:
    """The union of manifold3d solids as arrays, collinear slivers collapsed (by at most 1e-4 of the size).

    Where pieces touch, the boolean can leave collinear slivers (degenerate faces) or faces that cross at the
    scale of rounding; both are collapsed by manifold3d's ``simplify`` at the smallest tolerance (1e-7,
    1e-6, 1e-5, 1e-4 of the size) that removes them. The tolerance used is returned (0: none needed).
    ``simplify`` (a length) first collapses every feature below it.
    """
    u = manifold3d.Manifold.batch_boolean(parts, manifold3d.OpType.Add)
    if simplify > 0:
        u = u.simplify(simplify)
    out = u.to_mesh64()
    V = np.asarray(out.vert_properties, dtype=np.float64)[:, :3]
    F = np.asarray(out.tri_verts, dtype=np.int64)
    if len(F) < 4:
        return V, F, None, 0.0
    rep2 = validate_surface(V, F, tol.geometry)
    diag = float(np.linalg.norm(np.ptp(V, axis=0)))
    used = 0.0
    for eps in (1e-7, 1e-6, 1e-5, 1e-4):
        if not rep2.degenerate_faces and not _crosses_itself(V, F, tol):
            break
        used = eps
        out = u.simplify(eps * diag).to_mesh64()
        V = np.asarray(out.vert_properties, dtype=np.float64)[:, :3]
        F = np.asarray(out.tri_verts, dtype=np.int64)
        if len(F) < 4:
            return V, F, None, used
        rep2 = validate_surface(V, F, tol.geometry)
    return V, F, rep2, used


GAP_OFFSETS = (1e-5, 1e-4)
"""Outward offsets of convex bodies (fractions of the bounding-box diagonal) tried, smallest first, to close
the hairline gaps a convex decomposition leaves between its hulls (see :func:`_close_gaps`)."""
GAP_MAX_BODIES = 256


def _close_gaps(bodies: list[tuple[FloatArray, IntArray]], n_parts: int, tol: Tolerances, manifold3d: Any
                ) -> tuple[FloatArray, IntArray, Any, float, list[tuple[FloatArray, IntArray]], str] | None:
    """The union of convex bodies each moved outward by a hairline, when that joins disjoint parts.

    VHACD's hulls of neighbouring voxel clusters leave gaps of 1e-6 to 1e-4 of the object's size between
    them: their union falls into disjoint parts whose facing walls are surface no finger can enter (a
    contact there is certified, and the fingertip meets the neighbouring hull instead). Each convex body's
    faces are moved outward by ``delta`` (the intersection of its face planes, each offset; Qhull), for the
    smallest ``delta`` of :data:`GAP_OFFSETS` that joins the most parts, closing every gap narrower than
    ``2 delta``; the union's features below ``delta / 2`` are then collapsed. Returns the union (``V, F``,
    report, sliver tolerance), the moved bodies and the repair's note, or None when no offset joins parts
    (or a body is not convex, or there are more than :data:`GAP_MAX_BODIES`).
    """
    if len(bodies) > GAP_MAX_BODIES:
        return None
    found = [_hull_if_convex(p, q, tol) for p, q in bodies]
    hulls = [h for h in found if h is not None]
    if len(hulls) < len(found):
        return None
    allv = np.concatenate([p for p, _ in bodies])
    diag = float(np.linalg.norm(np.ptp(allv, axis=0)))
    best = None
    before = n_parts
    for rel in GAP_OFFSETS:
        delta = rel * diag
        tried = [_grow_convex(p, delta) for p, _ in hulls]
        grown = [g for g in tried if g is not None]
        if len(grown) < len(tried):
            return best
        try:
            parts = [manifold3d.Manifold(manifold3d.Mesh64(
                vert_properties=np.ascontiguousarray(p, dtype=np.float64),
                tri_verts=np.ascontiguousarray(q, dtype=np.uint32))) for p, q in grown]
            V, F, rep, collapsed = _boolean_union(parts, tol, manifold3d, simplify=0.5 * delta)
        except manifold3d.ManifoldError:
            return best
        if rep is None or rep.n_bodies >= n_parts:
            continue
        note = (f"closed the hairline gaps between its convex bodies ({before} disjoint parts, now "
                f"{rep.n_bodies}) by moving each body's faces outward by {rel:g} of its size ({delta:.3g}): "
                f"no finger enters a gap narrower than {2 * delta:.3g}")
        best = (V, F, rep, collapsed, grown, note)
        n_parts = rep.n_bodies
        if n_parts == 1:
            break
    return best


def _grow_convex(v: FloatArray, delta: float) -> tuple[FloatArray, IntArray] | None:
    """The convex body of vertices ``v`` with every face plane moved outward by ``delta`` (outward faces).

    Moving planes alone carries a sharp vertex out by ``delta / sin`` of its half-angle. Where a vertex
    would move more than ``4 delta``, a bevel plane caps it (normal: the mean of its faces' normals, which
    lies in its normal cone, so the body stays inside; ``delta`` beyond the vertex). Bevels are added only
    there: on every vertex they leave slivers the union then cannot resolve.
    """
    from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

    try:
        h = ConvexHull(v)
        eq = h.equations.copy()
        eq[:, 3] -= delta
        inner = v[h.vertices].mean(axis=0)
        P = HalfspaceIntersection(eq, inner).intersections
        vid = np.unique(h.simplices)
        from scipy.spatial import cKDTree

        far = cKDTree(P).query(v[vid], k=1)[0]  # how far each vertex's offset image is (nearest new vertex)
        sharp = vid[far > 4.0 * delta]
        if len(sharp):
            inc = np.zeros((len(v), 3))
            np.add.at(inc, h.simplices.reshape(-1), np.repeat(h.equations[:, :3], 3, axis=0))
            u = inc[sharp] / np.linalg.norm(inc[sharp], axis=1, keepdims=True)
            eq = np.vstack([eq, np.c_[u, -(np.einsum("ij,ij->i", u, v[sharp]) + delta)]])
            P = HalfspaceIntersection(eq, inner).intersections
        h2 = ConvexHull(P)
    except (QhullError, ValueError):
        return None
    return _hull_surface(P, h2)


def _pieces(v: FloatArray, f: IntArray, lab: IntArray, n: int, tol: Tolerances, manifold3d: Any
            ) -> tuple[list[Any], int, list[tuple[FloatArray, IntArray]]] | str:
    """Each labelled piece as a manifold3d solid (defective convex pieces as hulls), or the reason not.

    Also the pieces as ``(V, F)``, outward (:attr:`Mesh.convex_pieces` decides whether all are convex).
    """
    parts = []
    hulls = 0
    bodies: list[tuple[FloatArray, IntArray]] = []
    for b in range(n):
        fb = f[lab == b]
        used = np.unique(fb)
        remap = np.full(len(v), -1, dtype=np.int64)
        remap[used] = np.arange(len(used))
        vb, fb2 = v[used], remap[fb]
        sub = validate_surface(vb, fb2, tol.geometry)
        why = None
        if not sub.closed or not sub.oriented:
            why = "is open" if not sub.closed else "is not consistently oriented"
        degenerate = sub.degenerate_faces > 0
        if why is not None or degenerate or _crosses_itself(vb, fb2, tol):
            hull = _hull_if_convex(vb, fb2, tol, strict=why is None and not degenerate)
            if hull is not None:
                # a convex piece (as VHACD writes them) with a defect is its hull, the same point set
                vb, fb2 = hull
                hulls += 1
                sub = validate_surface(vb, fb2, tol.geometry)
                why = None
        if why is not None:
            return f"body {b} {why}"
        # degenerate faces of a closed piece are collapsed by manifold3d (see _boolean_union)
        if sub.volume < 0:
            fb2 = fb2[:, ::-1]
        bodies.append((vb, fb2))  # whether each is convex is decided on first use (convex_pieces)
        try:
            m = manifold3d.Manifold(manifold3d.Mesh64(
                vert_properties=np.ascontiguousarray(vb, dtype=np.float64),
                tri_verts=np.ascontiguousarray(fb2, dtype=np.uint32)))
        except manifold3d.ManifoldError as exc:
            return f"body {b} is not a manifold solid ({exc})"
        if m.status() != manifold3d.Error.NoError or m.is_empty():
            return f"body {b} is not a manifold solid ({m.status()})"
        parts.append(m)
    return parts, hulls, bodies


def _flat(v: FloatArray, f: IntArray) -> bool:
    """The surface encloses at most 1e-9 of its bounding box's volume (in absolute value)."""
    t = v[f]
    vol = abs(float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum()) / 6.0)
    box = float(np.prod(np.maximum(np.ptp(v, axis=0), 1e-300)))
    return vol <= 1e-9 * box or not np.isfinite(vol)


def _winding_closed(f: IntArray) -> bool:
    """Every directed edge is matched by as many reversed ones: the winding number is piecewise constant."""
    fwd = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    nv = int(f.max()) + 1
    a = np.sort(fwd[:, 0] * nv + fwd[:, 1])
    b = np.sort(fwd[:, 1] * nv + fwd[:, 0])
    return bool(np.array_equal(a, b))


_Solid = tuple[FloatArray | None, IntArray, str]
_SOLID_MEMO: OrderedDict[tuple[str, bytes], _Solid] = OrderedDict()
_SOLID_MEMO_SIZE = 4


def _memo_solid(kind: str, v: FloatArray, f: IntArray, compute: Callable[[], _Solid], *key: object) -> _Solid:
    """``compute()``, remembered for the last few surfaces by their bytes (``kind`` and ``key`` complete it).

    A refused default load tries the repair to say whether it would help, and the repair meets the same
    surface again when it changes nothing (or a URDF's links share a mesh): the exact union and the remesh,
    seconds each, run once. The arrays handed out are copies, so no caller can change what is remembered.
    """
    h = hashlib.blake2b(digest_size=20)
    for a in (np.ascontiguousarray(v, dtype=np.float64), np.ascontiguousarray(f, dtype=np.int64)):
        h.update(repr(a.shape).encode())
        h.update(a.tobytes())
    h.update(repr(key).encode())
    k = (kind, h.digest())
    if k in _SOLID_MEMO:
        _SOLID_MEMO.move_to_end(k)
    else:
        _SOLID_MEMO[k] = compute()
        while len(_SOLID_MEMO) > _SOLID_MEMO_SIZE:
            _SOLID_MEMO.popitem(last=False)
    V, F, note = _SOLID_MEMO[k]
    return (None if V is None else V.copy()), F.copy(), note


def _exact_union(v: FloatArray, f: IntArray) -> _Solid:
    """The solid a winding-closed surface bounds (winding number >= 1), by libigl's exact CGAL booleans.

    Returns ``(V, F, note)`` (``note`` says what was filled, or is empty) or ``(None, f, reason)`` (the
    ``meshes`` extra missing, or the boolean failed). Remembered for the last few surfaces.
    """
    try:
        from igl.copyleft import cgal
    except ImportError:
        return None, f, ("the exact union of the solid it bounds would resolve this: pip install "
                         "'polydactyl[meshes]' (libigl, whose CGAL booleans are GPL-licensed)")
    return _memo_solid("union", v, f, lambda: _exact_union_of(cgal, v, f))


def _exact_union_of(cgal: Any, v: FloatArray, f: IntArray) -> _Solid:
    """:func:`_exact_union`, computed with libigl's ``cgal`` module."""
    try:
        V, F, _ = cgal.mesh_boolean(np.ascontiguousarray(v, dtype=np.float64),
                                    np.ascontiguousarray(f, dtype=np.int64),
                                    np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), "union")
    except Exception as exc:  # noqa: BLE001 - CGAL reports failures as RuntimeError or ValueError
        return None, f, f"the exact union of the solid it bounds failed too (libigl: {exc})"
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    if len(F) < 4:
        return None, f, "the exact union of the solid it bounds is empty"
    # the union's boundary shells of negative volume are cavities inside the solid: no finger reaches them
    lab, n = _face_labels(F, len(V))
    if n > 1:
        tri = V[F]
        det = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])) / 6.0
        vols = np.bincount(lab, weights=det, minlength=n)
        cav = vols < 0
        if cav.any() and not cav.all():
            keep = ~cav[lab]
            used = np.unique(F[keep])
            remap = np.full(len(V), -1, dtype=np.int64)
            remap[used] = np.arange(len(used))
            V, F = np.ascontiguousarray(V[used]), remap[F[keep]]
            return V, F, (f"filled {int(cav.sum())} cavities inside it (volume "
                          f"{-float(vols[cav].sum()):.3g}): no finger reaches them")
    return V, F, ""


def _as_model(m: Mesh, model: str, repairs: list[str]) -> Mesh:
    """``m`` labelled as built by a last-resort ``model`` (its own model in brackets), ``repairs`` first."""
    if m.model != "as given":
        model += f" ({m.model})"
    object.__setattr__(m, "repairs", tuple(repairs) + m.repairs)
    object.__setattr__(m, "model", model)
    return m


def _vertex_digest(v: FloatArray) -> bytes:
    a = np.ascontiguousarray(v, dtype=np.float64)
    return hashlib.blake2b(repr(a.shape).encode() + a.tobytes(), digest_size=16).digest()


def _set_pieces(m: Mesh, pieces: list[tuple[FloatArray, IntArray]]) -> None:
    """Attach convex pieces whose union is ``m``, with a digest of ``m``'s vertices (see convex_pieces)."""
    frozen = tuple((np.array(p, dtype=np.float64), np.array(q, dtype=np.int64)) for p, q in pieces)
    for p, q in frozen:
        p.setflags(write=False)
        q.setflags(write=False)
    object.__setattr__(m, "_convex_pieces", (_vertex_digest(m.vertices), frozen))


def _carry_pieces(src: Mesh, dst: Mesh, factor: float) -> None:
    """Give ``dst`` (``src`` scaled by ``factor``) ``src``'s pieces, scaled (convexity still undecided)."""
    got = src._convex_pieces
    if got is not None and got[0] == _vertex_digest(src.vertices):
        _set_pieces(dst, [(p * factor, q) for p, q in got[1]])


def _reason(exc: Exception, name: str) -> str:
    """An error's message without the ``name: `` it starts with (to quote it after another one's)."""
    msg = str(exc)
    return msg[len(name) + 2:] if msg.startswith(f"{name}: ") else msg


REMESH_CELLS = 64
REMESH_MAX_DISTANCE = 0.05  # of the size: how far the remeshed surface may lie from the input's
REMESH_FINE_WORK = 2e9  # grid points x faces up to which thin walls are remeshed on the finer grid


def _remesh_winding(v: FloatArray, f: IntArray, cells: int = REMESH_CELLS) -> _Solid:
    """:func:`_remesh_of`, remembered for the last few surfaces."""
    try:
        import igl
    except ImportError:
        return None, f, ("remeshing it as the solid of winding number >= 1/2 would resolve this: pip install "
                         "'polydactyl[meshes]' (libigl)")
    return _memo_solid("remesh", v, f, lambda: _remesh_of(igl, v, f, cells), cells)


def _remesh_of(igl: Any, v: FloatArray, f: IntArray, cells: int) -> _Solid:
    """The solid of generalized winding number ``|w| >= 1/2`` of a surface, remeshed: ``(V, F, note)``.

    ``w`` is Jacobson et al.'s (2013) generalized winding number of the faces (libigl's fast version, the
    ``meshes`` extra), robust to holes, crossings, duplicated and non-manifold faces: 1 inside a closed
    surface, 0 outside, in between near a hole. It is sampled on a grid of ``cells`` cells along the largest
    extent, the surface ``|w| = 1/2`` is extracted by marching cubes and simplified by manifold3d within a
    quarter cell. ``note`` records the grid and how far the new surface lies from the old (largest distance
    of its vertices). Returns ``(None, f, reason)`` when the extra is missing, or when the surface bounds no
    solid: the result is empty, a shell thinner than a quarter cell, or strays more than
    ``REMESH_MAX_DISTANCE`` of the size from the input (near an open sheet ``|w|`` passes 1/2 in its
    pockets). Walls thinner than two cells (twice the volume over the area), or an empty result, are
    remeshed once more on a grid twice as fine, when its points times the faces are at most
    ``REMESH_FINE_WORK``.
    """
    import manifold3d

    lo, hi = v.min(axis=0), v.max(axis=0)
    size = float((hi - lo).max())
    if not size > 0.0:
        return None, f, "the surface has no extent to remesh"
    h = size / cells
    lo = lo - 2.0 * h
    n = np.maximum(np.ceil((hi + 2.0 * h - lo) / h).astype(np.int64) + 1, 4)
    v = np.ascontiguousarray(v, dtype=np.float64)
    f = np.ascontiguousarray(f, dtype=np.int64)
    g = _winding_field(igl, v, f, lo, h, n, 1)
    axes = [lo[i] + h * np.arange(n[i]) for i in range(3)]
    Z, Y, X = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")  # x fastest, as marching_cubes wants
    grid = np.ascontiguousarray(np.c_[X.ravel(), Y.ravel(), Z.ravel()])
    V, F, _ = igl.marching_cubes(np.ascontiguousarray(g.ravel()), grid, int(n[0]), int(n[1]), int(n[2]), 0.0)
    fine = cells < 2 * REMESH_CELLS and 8 * g.size * len(f) <= REMESH_FINE_WORK
    if len(F) < 4:
        if fine:
            return _remesh_of(igl, v, f, 2 * cells)  # walls thinner than a cell, which the grid missed?
        return None, f, ("remeshed as the solid of winding number >= 1/2, it is empty (an open sheet bounds "
                         "none)")
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    tri = V[F]
    if np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() < 0:
        F = F[:, ::-1].copy()
    simplified = ""
    try:
        m = manifold3d.Manifold(manifold3d.Mesh64(vert_properties=np.ascontiguousarray(V),
                                                  tri_verts=np.ascontiguousarray(F, dtype=np.uint32)))
    except manifold3d.ManifoldError:
        m = None  # marching cubes' ambiguous cells left solids touching: the validation decides
    if m is not None and m.status() == manifold3d.Error.NoError and not m.is_empty():
        out = m.simplify(0.25 * h).to_mesh64()
        V = np.asarray(out.vert_properties, dtype=np.float64)[:, :3]
        F = np.asarray(out.tri_verts, dtype=np.int64)
        simplified = f", simplified within {0.25 * h:.3g} (manifold3d)"
    tri = V[F]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    volume = float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum()) / 6.0
    area = 0.5 * float(np.linalg.norm(cross, axis=1).sum())
    if volume < area * h and fine:
        # thin walls (thinner than two cells, 2 volume / area): a grid twice as fine keeps them, where its
        # winding numbers are affordable (the work bound is on sizes, so the result does not depend on time)
        return _remesh_of(igl, v, f, 2 * cells)
    if volume < 0.125 * area * h:
        # near an open sheet |w| reaches 1/2 on either side: what comes out is a shell thinner than a cell
        return None, f, (f"remeshed as the solid of winding number >= 1/2, it is a shell thinner than a "
                         f"quarter cell ({2 * volume / area:.3g} against {h:.3g}): the surface bounds no "
                         "solid (an open sheet?)")
    far = float(np.sqrt(igl.point_mesh_squared_distance(np.ascontiguousarray(V), np.ascontiguousarray(v),
                                                        np.ascontiguousarray(f))[0].max()))
    if far > REMESH_MAX_DISTANCE * size:
        # its surface leaves the input's: it spans the pockets of an open sheet (or a hole wider than a
        # tenth of the size), which the input does not bound
        return None, f, (f"remeshed as the solid of winding number >= 1/2, its surface strays {far:.3g} "
                         f"({far / size:.1%} of the size, more than {REMESH_MAX_DISTANCE:.0%}) from the "
                         "input's: the surface bounds no solid (an open sheet?)")
    note = (f"remeshed as the solid of generalized winding number >= 1/2 (Jacobson et al. 2013): marching "
            f"cubes on a {n[0]}x{n[1]}x{n[2]} grid of cell {h:.3g}{simplified}, {len(F)} faces; the new "
            f"surface lies within {far:.3g} ({far / size:.1%} of the size) of the old, and features thinner "
            "than a cell are lost")
    return np.ascontiguousarray(V), np.ascontiguousarray(F), note


WINDING_DIRECT_POINTS = 32 ** 3  # grids up to this many points get every winding number directly


def _winding_field(igl: Any, v: FloatArray, f: IntArray, o: FloatArray, h: float, n: IntArray,
                   s: int) -> FloatArray:
    """``0.5 - |w|`` at the grid points ``o + h * (s * i)``, ``i < n`` per axis, shaped ``n[::-1]``.

    Coarse to fine, so that only the points near the surface ``|w| = 1/2`` are evaluated: the values of the
    grid of twice the stride come first (recursively; directly up to ``WINDING_DIRECT_POINTS``), then this
    grid's points are evaluated in the coarse cells whose corners disagree in sign and within one of this
    grid's cells of the faces, and everywhere else interpolated from the coarse corners, which agree in sign.
    Last, wherever the sign changes along a grid edge with an interpolated end, that end is evaluated too,
    until every such edge has both ends evaluated. Marching cubes reads only the signs and the values at the
    ends of sign-changing edges, so the surface it extracts is the one of the full grid, unless the surface
    ``|w| = 1/2`` enters a coarse cell away from the faces without crossing one of its corners or an
    evaluated point (``w`` is harmonic off the faces, so a component of ``|w| > 1/2`` reaches the faces;
    checked against the full grid on every remesh of the pybullet_data corpus).
    """
    def at(mask: np.ndarray) -> FloatArray:
        z, y, x = np.nonzero(mask)
        q = np.ascontiguousarray(np.c_[o[0] + h * (s * x), o[1] + h * (s * y), o[2] + h * (s * z)])
        return 0.5 - np.abs(np.asarray(igl.fast_winding_number(v, f, q), dtype=np.float64))

    shape = tuple(int(k) for k in n[::-1])
    if int(np.prod(n)) <= WINDING_DIRECT_POINTS:
        return at(np.ones(shape, dtype=bool)).reshape(shape)
    m = n // 2 + 1  # the coarse points 2 i cover this grid's 0 .. n - 1
    G = _winding_field(igl, v, f, o, h, m, 2 * s)
    # this grid's values interpolated from the coarse corners, axis by axis
    g = G
    for ax in range(3):
        a, b = _edge_ends(ax)
        mid = 0.5 * (g[a] + g[b])
        out_shape = list(g.shape)
        out_shape[ax] = 2 * g.shape[ax] - 1
        up = np.empty(out_shape)
        ev, od = [slice(None)] * 3, [slice(None)] * 3
        ev[ax], od[ax] = slice(0, None, 2), slice(1, None, 2)
        up[tuple(ev)] = g
        up[tuple(od)] = mid
        g = up
    g = np.ascontiguousarray(g[:shape[0], :shape[1], :shape[2]])
    # coarse cells to evaluate: corners of both signs, or within a cell of the faces
    pos = (G > 0).astype(np.int8)
    corners = np.zeros(tuple(k - 1 for k in pos.shape), dtype=np.int8)
    for dz in (0, 1):
        for dy in (0, 1):
            for dx in (0, 1):
                corners += pos[dz:pos.shape[0] - 1 + dz, dy:pos.shape[1] - 1 + dy, dx:pos.shape[2] - 1 + dx]
    cells = (corners > 0) & (corners < 8)
    # this grid's cells inside those coarse cells or within one of its cells of the faces
    cz, cy, cx = (np.minimum(np.arange(k - 1) // 2, c - 1) for k, c in zip(shape, cells.shape, strict=True))
    fine = cells[np.ix_(cz, cy, cx)] | _near_faces(v, f, o, h * s, tuple(k - 1 for k in shape))
    known = np.zeros(shape, dtype=bool)
    for dz in (0, 1):
        for dy in (0, 1):
            for dx in (0, 1):
                known[dz:shape[0] - 1 + dz, dy:shape[1] - 1 + dy, dx:shape[2] - 1 + dx] |= fine
    g[known] = at(known)
    while True:
        sign = g > 0
        need = np.zeros(shape, dtype=bool)
        for ax in range(3):
            a, b = _edge_ends(ax)
            change = sign[a] != sign[b]
            need[a] |= change & ~known[a]
            need[b] |= change & ~known[b]
        if not need.any():
            return g
        g[need] = at(need)
        known |= need


def _edge_ends(ax: int) -> tuple[tuple[slice, ...], tuple[slice, ...]]:
    """Index tuples of the first and the second end of every grid edge along axis ``ax`` of a 3D array."""
    a, b = [slice(None)] * 3, [slice(None)] * 3
    a[ax], b[ax] = slice(0, -1), slice(1, None)
    return tuple(a), tuple(b)


def _near_faces(v: FloatArray, f: IntArray, o: FloatArray, cell: float, shape: tuple[int, ...]) -> np.ndarray:
    """The cells (of side ``cell`` from ``o``, shaped ``shape`` as z, y, x) within one cell of a face.

    Each face is sampled at spacing at most half a cell (so every cell it passes through holds a sample or
    neighbours one that does), and the cells holding samples are grown by one cell.
    """
    tri = v[f]
    longest = np.max(np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2), axis=1)
    k = np.maximum(np.ceil(longest / (0.5 * cell)).astype(np.int64), 1)
    hit = np.zeros(shape, dtype=bool)
    top = np.array(shape[::-1], dtype=np.int64) - 1
    for kk in np.unique(k):
        i, j = np.meshgrid(np.arange(kk + 1), np.arange(kk + 1), indexing="ij")
        keep = i + j <= kk
        a, b = i[keep] / kk, j[keep] / kk
        t = tri[k == kk]
        pts = (t[:, None, 0] * (1.0 - a - b)[None, :, None] + t[:, None, 1] * a[None, :, None]
               + t[:, None, 2] * b[None, :, None]).reshape(-1, 3)
        idx = np.clip(np.floor((pts - o) / cell).astype(np.int64), 0, top)
        hit[idx[:, 2], idx[:, 1], idx[:, 0]] = True
    from scipy.ndimage import binary_dilation

    return np.asarray(binary_dilation(hit, structure=np.ones((3, 3, 3), dtype=bool)), dtype=bool)


def _crosses_itself(v: FloatArray, f: IntArray, tol: Tolerances) -> bool:
    return len(f) <= SELF_INTERSECTION_AUTO_FACES and first_self_intersection(v, f, tol.geometry) is not None


def _edge_components(f: IntArray, v: FloatArray | None = None) -> tuple[IntArray, int]:
    """Face labels of the components connected through edges shared by exactly two faces.

    With ``v``, an edge shared by more faces (solids touching along it) also connects faces in pairs: around
    the edge, each face with the edge reversed meets the next face counter-clockwise, across the wedge of
    solid between them, so closed solids touching along an edge come apart as closed pieces.
    """
    import trimesh
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    adj = np.asarray(trimesh.graph.face_adjacency(faces=f), dtype=np.int64).reshape(-1, 2)
    if v is not None:
        adj = np.concatenate([adj, _radial_pairs(v, f)[:, :2]])
    m = len(f)
    g = coo_matrix((np.ones(len(adj)), (adj[:, 0], adj[:, 1])), shape=(m, m))
    n, lab = connected_components(g, directed=False)
    return np.asarray(lab, dtype=np.int64), int(n)


def _radial_pairs(v: FloatArray, f: IntArray) -> IntArray:
    """Pairs of faces across the solid wedges at edges shared by more than two faces.

    Rows ``(face, face, a, b)``, with ``(a, b)`` the edge.
    """
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    third = np.concatenate([f[:, 2], f[:, 0], f[:, 1]])
    face = np.tile(np.arange(len(f)), 3)
    key = np.sort(e, axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    inv = np.asarray(inv).reshape(-1)
    out = []
    for k in np.flatnonzero(cnt > 2):
        idx = np.flatnonzero(inv == k)
        if len(idx) % 2:
            continue
        a, b = key[idx[0]]
        d = v[b] - v[a]
        if not np.linalg.norm(d) > 0:
            continue
        d = d / np.linalg.norm(d)
        w = v[third[idx]] - v[a]
        w = w - np.outer(w @ d, d)
        if not np.linalg.norm(w[0]) > 0:
            continue
        ref = w[0] / np.linalg.norm(w[0])
        ang = np.arctan2(np.cross(ref, w) @ d, w @ ref)
        order = idx[np.argsort(ang, kind="stable")]
        # the solid lies at smaller angles of a face running a -> b and at larger angles of one running b -> a
        fwd = e[order, 0] == a
        for i in range(len(order)):
            j = (i + 1) % len(order)
            if not fwd[i] and fwd[j]:
                out.append((face[order[i]], face[order[j]], a, b))
    return np.asarray(out, dtype=np.int64).reshape(-1, 4)


def _clean_exact(V: FloatArray, F: IntArray, tol: Tolerances, repairs: list[str]
                 ) -> tuple[FloatArray, IntArray]:
    """An exact union's output, rounded to doubles, as a valid surface.

    Touching solids are split apart by index, then the surface goes through manifold3d, whose ``simplify``
    collapses rounding slivers (see ``_boolean_union``).
    """
    import manifold3d

    V, F, copies = _split_nonmanifold(V, F)
    if copies:
        repairs.append(f"split {copies} vertices where solids touch (same coordinates, one copy per solid)")
    try:
        m = manifold3d.Manifold(manifold3d.Mesh64(vert_properties=np.ascontiguousarray(V, dtype=np.float64),
                                                  tri_verts=np.ascontiguousarray(F, dtype=np.uint32)))
    except manifold3d.ManifoldError as exc:
        raise DegenerateGeometryError(f"it is not a manifold solid ({exc})") from None
    if m.status() != manifold3d.Error.NoError or m.is_empty():
        raise DegenerateGeometryError(f"it is not a manifold solid ({m.status()})")
    V2, F2, _, collapsed = _boolean_union([m], tol, manifold3d)
    if len(F2) < 4:
        raise DegenerateGeometryError("it is empty after collapsing slivers")
    if collapsed:
        repairs.append(f"collapsed rounding slivers (vertices moved by at most {collapsed:g} of its size)")
    return V2, F2


def _split_nonmanifold(v: FloatArray, f: IntArray) -> tuple[FloatArray, IntArray, int]:
    """Make a winding-closed surface manifold by index.

    Solids touching along an edge or at a vertex get their own copies of the shared vertices (same
    coordinates): around each vertex of an edge shared by more than two faces, the faces form one fan per
    solid (connected across edges, those edges paired as in ``_radial_pairs``). Returns
    ``(v, f, copies made)``.
    """
    import trimesh
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    radial = _radial_pairs(v, f)
    if not len(radial):
        return v, f, 0
    adj, edges = trimesh.graph.face_adjacency(faces=f, return_edges=True)
    pairs = np.concatenate([np.asarray(adj, dtype=np.int64).reshape(-1, 2), radial[:, :2]])
    pedges = np.concatenate([np.asarray(edges, dtype=np.int64).reshape(-1, 2), radial[:, 2:]])
    f = f.copy()
    verts = [v]
    nv = len(v)
    copies = 0
    for x in np.unique(radial[:, 2:]):
        inc = np.flatnonzero((f == x).any(axis=1))
        local = np.full(len(f), -1, dtype=np.int64)
        local[inc] = np.arange(len(inc))
        sel = pairs[(pedges == x).any(axis=1)]
        sel = sel[(local[sel[:, 0]] >= 0) & (local[sel[:, 1]] >= 0)]
        g = coo_matrix((np.ones(len(sel)), (local[sel[:, 0]], local[sel[:, 1]])), shape=(len(inc), len(inc)))
        n_fans, fan_of = connected_components(g, directed=False)
        for r in range(1, n_fans):
            fan = inc[fan_of == r]
            rows = f[fan]
            rows[rows == x] = nv
            f[fan] = rows
            verts.append(v[x][None])
            nv += 1
            copies += 1
    return np.concatenate(verts), f, copies


def _hull_if_convex(v: FloatArray, f: IntArray, tol: Tolerances, strict: bool = False
                    ) -> tuple[FloatArray, IntArray] | None:
    """The convex hull of a body if the body is convex (every vertex on it and the same area), else None.

    ``strict`` (a body whose surface crosses itself, e.g. a convex piece with a face turned inward across
    another): every vertex must be a vertex of the hull, and the area may exceed the hull's by the crossing
    faces.
    """
    from scipy.spatial import ConvexHull, QhullError

    used = np.unique(f)
    if len(used) < 4:
        return None
    P = v[used]
    try:
        h = ConvexHull(P)
    except (QhullError, ValueError):
        return None
    diag = float(np.linalg.norm(np.ptp(P, axis=0)))
    # every vertex on the hull's boundary ...
    dist = np.max(P @ h.equations[:, :3].T + h.equations[:, 3], axis=1)
    if np.any(dist < -1e3 * tol.geometry * diag):
        return None
    t = v[f]
    area = 0.5 * float(np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum())
    if strict:
        # the vertices are in convex position: the piece is the hull with faces misplaced
        if len(h.vertices) != len(P) or area < float(h.area) * (1 - 1e-6):
            return None
    elif abs(area - float(h.area)) > 1e-6 * float(h.area):
        # ... and the surface covers the hull once: equal areas (degenerate faces add nothing)
        return None
    return _hull_surface(P, h)


def _hull_surface(P: FloatArray, h: Any) -> tuple[FloatArray, IntArray]:
    """A Qhull hull of points ``P`` as an outward surface on its own vertices."""
    F = np.asarray(h.simplices, dtype=np.int64)
    # qhull's simplices are not oriented: outward by the facet normals
    tri = P[F]
    nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    flip = np.einsum("ij,ij->i", nrm, h.equations[:, :3]) < 0
    F[flip] = F[flip][:, ::-1]
    keep = np.unique(F)
    remap = np.full(len(P), -1, dtype=np.int64)
    remap[keep] = np.arange(len(keep))
    return np.ascontiguousarray(P[keep]), remap[F]


def _pick_body(
    v: FloatArray, f: IntArray, rep: SurfaceReport, body: int | str | None, name: str,
    tol: Tolerances, repair: bool, repairs: list[str],
) -> tuple[FloatArray, IntArray, int, SurfaceReport]:
    lab = rep.labels
    tri = v[f] - 0.5 * (v.min(axis=0) + v.max(axis=0))
    det = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])) / 6.0
    vols = np.bincount(lab, weights=det, minlength=rep.n_bodies)
    nfaces = np.bincount(lab, minlength=rep.n_bodies)
    order = np.argsort(-np.abs(vols), kind="stable")
    bodies = [{"index": i, "faces": int(nfaces[b]), "volume": float(vols[b])} for i, b in enumerate(order)]
    if body is None:
        listing = ", ".join(
            f"#{d['index']}: {d['faces']} faces, volume {d['volume']:.4g}" for d in bodies[:6]
        )
        more = f", ... ({len(bodies)} in all)" if len(bodies) > 6 else ""
        raise MultiBodyError(
            f"{name}: holds {len(bodies)} separate bodies ({listing}{more}); pick one with body=INDEX or "
            "body='largest' (CLI: --body)",
            bodies,
        )
    if body == "largest":
        idx = 0
    elif isinstance(body, (int, np.integer)) and not isinstance(body, bool) and 0 <= body < len(bodies):
        idx = int(body)
    else:
        raise InvalidInputError(
            f"{name}: body must be 'largest' or an index in [0, {len(bodies) - 1}], got {body!r}"
        )
    keep = lab == order[idx]
    used = np.unique(f[keep])
    remap = np.full(len(v), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    v2, f2 = v[used], remap[f[keep]]
    return v2, f2, idx, validate_surface(v2, f2, tol.geometry)


def _repair(v: FloatArray, f: IntArray, tol: Tolerances, repairs: list[str]) -> tuple[FloatArray, IntArray]:
    import trimesh

    tm = trimesh.Trimesh(v, f, process=False, validate=False)
    nv0, nf0 = len(tm.vertices), len(tm.faces)
    diag = float(np.linalg.norm(np.ptp(v, axis=0)))
    digits = max(0, int(-np.log10(max(tol.geometry * 1e3 * diag, 1e-300))))
    tm.merge_vertices(digits_vertex=digits)
    if len(tm.vertices) < nv0:
        repairs.append(f"merged {nv0 - len(tm.vertices)} coincident vertices")
    good = tm.nondegenerate_faces(height=tol.geometry * diag)
    uniq = tm.unique_faces()
    keep = good & uniq
    if not np.all(keep):
        tm.update_faces(keep)
        tm.remove_unreferenced_vertices()
        repairs.append(f"removed {int((~keep).sum())} degenerate or duplicate faces")
    if not tm.is_watertight:
        before = len(tm.faces)
        trimesh.repair.fill_holes(tm)
        if len(tm.faces) > before:
            repairs.append(f"filled holes with {len(tm.faces) - before} faces")
    if not tm.is_watertight:
        # trimesh fills triangular and quadrilateral holes only: close every other boundary loop with a fan
        # of triangles about its centroid (the result is validated like any input)
        V, F, n_loops, n_edges = _fan_fill(np.asarray(tm.vertices), np.asarray(tm.faces))
        if n_loops:
            tm = trimesh.Trimesh(V, F, process=False, validate=False)
            repairs.append(f"closed {n_loops} holes ({n_edges} boundary edges) with triangle fans about "
                           "their centroids")
    if not tm.is_winding_consistent:
        adjacency = np.asarray(tm.face_adjacency, dtype=np.int64)
        wound = _fix_winding(np.asarray(tm.faces, dtype=np.int64), adjacency)
        tm = trimesh.Trimesh(np.asarray(tm.vertices), wound, process=False, validate=False)
        repairs.append("made the face winding consistent")
    if tm.is_watertight and tm.volume < 0:
        tm.invert()
        repairs.append("turned inside-out faces outward")
    if len(tm.faces) != nf0 and not repairs:
        repairs.append(f"face count changed from {nf0} to {len(tm.faces)}")
    return np.asarray(tm.vertices, dtype=np.float64), np.asarray(tm.faces, dtype=np.int64)


@njit()
def _orient(F: IntArray, nbr: IntArray, ptr: IntArray, order: IntArray) -> int:  # pragma: no cover - numba
    """Wind faces consistently, breadth-first from each component's first face in ``order``.

    A face whose edge shared with the face it is reached from runs the same way is reversed. Returns the
    number reversed.
    """
    n = F.shape[0]
    seen = np.zeros(n, dtype=np.bool_)
    queue = np.empty(n, dtype=np.int64)
    flipped = 0
    for s in order:
        if seen[s]:
            continue
        seen[s] = True
        head = 0
        tail = 1
        queue[0] = s
        while head < tail:
            p = queue[head]
            head += 1
            for t in range(ptr[p], ptr[p + 1]):
                c = nbr[t]
                if seen[c]:
                    continue
                seen[c] = True
                queue[tail] = c
                tail += 1
                done = False
                for a in range(3):
                    u0 = F[p, a]
                    u1 = F[p, (a + 1) % 3]
                    for b in range(3):
                        w0 = F[c, b]
                        w1 = F[c, (b + 1) % 3]
                        if (u0 == w0 and u1 == w1) or (u0 == w1 and u1 == w0):
                            if u0 == w0:
                                x = F[c, 0]
                                F[c, 0] = F[c, 2]
                                F[c, 2] = x
                                flipped += 1
                            done = True
                            break
                    if done:
                        break
    return flipped


def _fix_winding(faces: IntArray, adjacency: IntArray) -> IntArray:
    """Faces wound consistently across the edges two faces share, as ``trimesh.repair.fix_winding`` does.

    The same breadth-first traversal over the face adjacency, each face reversed when its shared edge runs as
    in the face it is reached from, each component keeping its first face's winding, in compiled code (the
    networkx traversal took 20-40 s on 10^5-face robot meshes). On a component that can be wound
    consistently the result is trimesh's, up to a flip of the whole component (its first face may differ);
    on one that cannot, both leave some edge unmatched and the validation refuses it.
    """
    F = np.array(faces, dtype=np.int64)
    if len(adjacency) == 0:
        return F
    src = np.empty(2 * len(adjacency), dtype=np.int64)
    dst = np.empty_like(src)
    src[0::2], src[1::2] = adjacency[:, 0], adjacency[:, 1]
    dst[0::2], dst[1::2] = adjacency[:, 1], adjacency[:, 0]
    nbr = np.ascontiguousarray(dst[np.argsort(src, kind="stable")])
    ptr = np.zeros(len(F) + 1, dtype=np.int64)
    np.add.at(ptr, src + 1, 1)
    nodes, first = np.unique(src, return_index=True)
    _orient(F, nbr, np.cumsum(ptr), np.ascontiguousarray(nodes[np.argsort(first, kind="stable")]))
    return F


def _fan_fill(v: FloatArray, f: IntArray) -> tuple[FloatArray, IntArray, int, int]:
    """Close each closed boundary loop with a fan about its centroid: ``(v, f, loops, edges)``.

    A boundary edge ``x -> y`` (its reverse in no face) gets the face ``(y, x, c)``, ``c`` the loop's
    centroid, so the new faces are wound consistently with the old ones. Open chains (a pinched boundary
    that does not return to its start) are left alone.
    """
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    edges = {(int(x), int(y)) for x, y in e}
    bnd = {(x, y) for x, y in edges if (y, x) not in edges}
    new_v: list[FloatArray] = []
    new_f: list[tuple[int, int, int]] = []
    n_edges = 0
    for loop in _boundary_loops(f):
        if len(loop) < 3 or (int(loop[-1]), int(loop[0])) not in bnd:
            continue
        c = len(v) + len(new_v)
        new_v.append(v[loop].mean(axis=0))
        for i in range(len(loop)):
            x, y = int(loop[i]), int(loop[(i + 1) % len(loop)])
            new_f.append((y, x, c))
        n_edges += len(loop)
    if not new_v:
        return v, f, 0, 0
    return (np.vstack([v, np.array(new_v)]), np.vstack([f, np.array(new_f, dtype=np.int64)]), len(new_v),
            n_edges)


def read_mesh_arrays(path: str | os.PathLike[str], *, lenient: bool = False,
                     notes: list[str] | None = None) -> tuple[FloatArray, IntArray]:
    """Read vertices and faces of a mesh file through trimesh (no validation).

    ``lenient`` (URDF only): read a file the strict parser refuses with the slips pybullet tolerates fixed,
    listing each in ``notes`` (:func:`polydactyl.objects.urdf.lenient_urdf`).

    Raises
    ------
    InvalidInputError
        Missing file, unknown extension or unreadable content.
    """
    p = Path(path)
    ext = p.suffix.lower()
    if ext == ".urdf":
        from .urdf import read_urdf_arrays

        return read_urdf_arrays(p, lenient=lenient, notes=notes)
    if ext not in MESH_EXTENSIONS:
        raise InvalidInputError(
            f"{p}: unknown mesh extension {ext!r}; use one of {', '.join(MESH_EXTENSIONS)}"
        )
    if not p.is_file():
        raise InvalidInputError(f"{p}: no such file")
    import trimesh

    try:
        tm = trimesh.load(str(p), force="mesh")
    except ImportError as exc:  # text it cannot decode: trimesh reaches for an optional encoding guesser
        raise InvalidInputError(f"{p}: not a readable {ext} mesh (its text is in no encoding trimesh reads; "
                                f"{exc}); is it a {ext} file?") from None
    except Exception as exc:  # trimesh raises many types for malformed files
        raise InvalidInputError(f"{p}: could not read the mesh ({type(exc).__name__}: {exc})") from None
    if not isinstance(tm, trimesh.Trimesh) or len(tm.faces) == 0:
        raise InvalidInputError(f"{p}: the file holds no triangle faces")
    return np.asarray(tm.vertices, dtype=np.float64), np.asarray(tm.faces, dtype=np.int64)


def mesh_bodies(
    path: str | os.PathLike[str],
    *,
    repair: bool = False,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
) -> list[Mesh | PolydactylError]:
    """Read a file once and validate each of its bodies separately (largest volume first).

    Returns
    -------
    list
        For each body, the validated :class:`Mesh` or the error that explains why it is invalid.
    """
    v, f = read_mesh_arrays(path)
    rep = validate_surface(v, f, tolerances.geometry)
    if rep.n_bodies <= 1:
        try:
            return [Mesh.create(v, f, name=str(path), repair=repair, tolerances=tolerances)]
        except PolydactylError as exc:
            return [exc]
    if rep.n_bodies > MAX_BODIES:
        return [InvalidInputError(
            f"{path}: {rep.n_bodies} separate bodies: a triangle soup rather than solids (at most "
            f"{MAX_BODIES} bodies are examined one by one)"
        )]
    out: list[Mesh | PolydactylError] = []
    for i in range(rep.n_bodies):
        try:
            vb, fb, idx, _ = _pick_body(v, f, rep, i, str(path), tolerances, repair, [])
            m = Mesh.create(vb, fb, name=f"{path} (body {idx})", repair=repair, tolerances=tolerances)
            object.__setattr__(m, "body", idx)
            out.append(m)
        except PolydactylError as exc:
            out.append(exc)
    return out


def load_mesh(
    path: str | os.PathLike[str],
    *,
    repair: bool = False,
    body: int | str | None = None,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
    check_self_intersection: bool | None = None,
) -> Mesh:
    """Load and validate a mesh file (``.stl .obj .ply .off .glb``, or a ``.urdf``'s collision geometry).

    Parameters
    ----------
    path : path-like
    repair : bool
        See :meth:`Mesh.create`.
    body : int, "largest" or None
        For multi-body files.
    tolerances : Tolerances
    check_self_intersection : bool or None
        See :meth:`Mesh.create` (default: only meshes of up to 200,000 faces).

    Returns
    -------
    Mesh

    Raises
    ------
    InvalidInputError
        Missing file, unknown extension, unreadable content, several bodies without ``body=``.
    DegenerateGeometryError
        An invalid surface (see :meth:`Mesh.create`). Without ``repair``, the message says whether
        ``repair=True`` loads the file (and what it would change) or why it does not, having tried it.
    """
    notes: list[str] = []
    try:
        v, f = read_mesh_arrays(path, lenient=repair, notes=notes)
    except InvalidInputError as exc:
        if repair or "could not read the URDF" not in str(exc):
            raise
        # a URDF the strict parser refuses: say whether the lenient reading of repair=True loads it
        try:
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                v, f = read_mesh_arrays(path, lenient=True, notes=notes)
                fixed = Mesh.create(v, f, name=str(path), repair=True, body=body, tolerances=tolerances,
                                    check_self_intersection=check_self_intersection)
        except PolydactylError:
            raise exc from None
        done = "; ".join(notes + list(fixed.repairs))
        raise InvalidInputError(f"{exc}; repair=True (CLI: --repair) loads it, changing: {done}") from None
    try:
        m = Mesh.create(v, f, name=str(path), repair=repair, body=body, tolerances=tolerances,
                        check_self_intersection=check_self_intersection)
        if notes:
            object.__setattr__(m, "repairs", tuple(notes) + m.repairs)
        return m
    except (DegenerateGeometryError, MultiBodyError) as exc:
        if repair or (isinstance(exc, MultiBodyError) and body is not None):
            raise
        # say whether repair would load it, having tried (a refusal that only suggests it is a guess)
        msg = str(exc).replace(_REPAIR_HINT, "")
        try:
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore")  # trimesh's mass properties of a failed attempt
                fixed = Mesh._repaired(v, f, str(path), body, tolerances, None, check_self_intersection, True,
                                       True)
        except (DegenerateGeometryError, InvalidInputError) as again:
            why = str(again).replace(f"{path}: ", "", 1)
            exc.args = (f"{msg}; repair=True (CLI: --repair) does not fix it: {why}",)
            raise exc from None
        done = "; ".join(fixed.repairs) or "no change recorded"
        whole = " as one object" if isinstance(exc, MultiBodyError) else ""
        exc.args = (f"{msg}; repair=True (CLI: --repair) loads it{whole}, changing: {done}",)
        raise exc from None
