r"""Grip synthesis on polygons and polyhedra (Mishra, Schwartz, Sharir 1987; docs/theory.md, section 5).

**Linear-time grips.** Triangulate the boundary; in each triangle take the three points
``(c + v_k) / 2`` (centroid ``c``, vertices ``v_k``: non-collinear, with centroid ``c``) with weight
``area / 3``; in 2D, on each edge the two points at a quarter and three quarters of its length with
weight ``length / 2``. The wrench map ``Gamma(p) = (n, (p - c0) x n / rho)`` is affine on a face, so these
weights integrate ``Gamma`` over the boundary, which vanishes by the divergence theorem (uniform
pressure): a strictly positive balancing combination of ``N`` frictionless wrenches.

* equilibrium grip: Carathéodory-reduce it to at most ``D + 1`` fingers (4 in 2D, 7 in 3D);
* closure grip: Steinitz — ``D`` independent wrenches ``G_j``, ``V = -sum G_j`` as a positive combination of
  all of them, conically reduced to at most ``D`` more: at most ``2D`` fingers (6 / 12).

**Minimal closure grips** (Markenscoff, Ni, Papadimitriou 1990: ``D + 1`` frictionless fingers suffice for
every non-exceptional object). For fixed faces ``F_i`` with frames ``x_i = o_i + u_i a_i + v_i b_i``, the
balance ``sum alpha_i Gamma(x_i) = 0`` is bilinear in ``(alpha_i, u_i, v_i)``; with
``(alpha_i, beta_i, gamma_i) = (alpha_i, alpha_i u_i, alpha_i v_i)`` it is linear, and so is
"``(u_i, v_i)`` inside face ``i``" (homogeneous half-planes). One LP per face tuple maximises
``t = min alpha_i`` with ``sum alpha_i = 1``; ``t > 0`` (and full rank) is closure. Face tuples come first
from the closure grip's faces (``C(2D, D+1)`` tuples), then at random by area, within a budget of face
tuples (``DEFAULT_TUPLES``: deterministic for a seed) and optionally of seconds (a cap that makes the result
depend on the machine's load).

Every grip is certified by :func:`polydactyl.force_closure` on its contacts (frictionless): equilibrium
residual, closure margin and certificate are reported. Exceptional objects (disc, sphere, cylinder and
other surfaces of revolution) admit no closure grip, and the answer says so.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .._lp import LP_FAILED, small_lp
from .._typing import ArrayLike, FloatArray, IntArray
from .._validate import make_rng, real_scalar
from ..closure import ClosureResult, force_closure
from ..convex import caratheodory, steinitz
from ..errors import DegenerateGeometryError, InfeasibleError, InvalidInputError, NoGraspExists, SolverError
from ..fingers import (
    FingerSize,
    edge_distance,
    fingertip_clear,
    fingertip_obstacles,
    min_spacing,
    sharp_edges,
)
from ..objects.mesh import Mesh
from ..objects.polygon import Polygon
from ..objects.smooth import Curve, Surface
from ..wrench import wrench
from ._fused import mesh_rows, mesh_stream

__all__ = ["Grip", "boundary_wrenches", "grip"]

Kind = Literal["equilibrium", "closure", "minimal"]

DEFAULT_TUPLES = 300
"""Face tuples the minimal-grip search tries by default."""


@dataclass(frozen=True, eq=False)
class Grip:
    """A synthesised frictionless grasp with its certificate.

    Attributes
    ----------
    kind : {"equilibrium", "closure", "minimal"}
    object : str
    points : (k, d) float
        Contact points on the boundary.
    normals : (k, d) float
        Inward unit normals.
    forces : (k,) float
        Force targets (normal magnitudes, summing to 1) from the construction.
    faces : (k,) int
        Face (3D) or edge (2D) index of each contact.
    equilibrium, closure : bool
        The foundation's verdicts on these contacts.
    margin : float
        The closure margin (``force_closure(...).margin``).
    residual : float
        Norm of the net wrench of ``forces``.
    certificate : ClosureResult
    torque_reference : (d,) float
    torque_scale : float
    candidates : int
        Number of boundary wrenches the construction started from (or face tuples tried, minimal).
    seconds : float
        Time spent in synthesis (not loading).
    solid : Polygon or Mesh
        What the grip was computed on (smooth shapes: their polygon or mesh approximation).
    conditioning : float
        Smallest over largest singular value of the contacts' wrench matrix (torques about the centroid over
        the largest radius). The margin is scale-free and cannot see a weak direction; this metric can: it is
        small for near-exceptional objects (a finely faceted cylinder resists torque about its axis only
        through facet-sized moment arms).
    size : FingerSize
        The fingertip radius and edge clearance the grip honours (zero: point fingers).
    edge_distance : (k,) float
        Each contact's distance to the nearest sharp edge (``inf`` if the object has none).
    epsilon : float
        Frictionless Ferrari–Canny epsilon (L1, torques about the centroid over the largest radius) of the
        contacts; 0 when not force closure. :attr:`executable` compares it with 0.02.
    faceting : FacetingReport or None
        Closure grips on meshes: whether the closure rests on the mesh's faceting (the same contacts with
        the normals of the smooth surface the mesh approximates, :func:`polydactyl.faceting.faceting`).
    """

    kind: str
    object: str
    points: FloatArray
    normals: FloatArray
    forces: FloatArray
    faces: IntArray
    equilibrium: bool
    closure: bool
    margin: float
    residual: float
    certificate: ClosureResult = field(repr=False)
    torque_reference: FloatArray = field(repr=False)
    torque_scale: float = 1.0
    candidates: int = 0
    seconds: float = 0.0
    solid: Any = field(default=None, repr=False)
    conditioning: float = 0.0
    size: FingerSize = field(default_factory=FingerSize)
    edge_distance: FloatArray | None = field(default=None, repr=False)
    faceting: Any = field(default=None, repr=False)
    epsilon: float = 0.0

    @property
    def executable(self) -> bool:
        """Force closure with epsilon at least ``polydactyl.quality.EXECUTABLE_EPSILON`` (0.02).

        The scale-free margin cannot see a weak direction; epsilon can. Below 0.02, certified grips failed in
        MuJoCo in the physics agreement study (the pybullet mug's frictionless grips: margin 0.3-0.43,
        epsilon 0.006-0.009, none held).
        """
        return bool(self.closure) and self.epsilon >= 0.02

    @property
    def fingers(self) -> int:
        """Number of contacts."""
        return int(len(self.points))

    @property
    def dimension(self) -> int:
        """2 or 3."""
        return int(self.points.shape[1])

    def to_dict(self) -> dict[str, Any]:
        """The grasp JSON of DESIGN.md, with the construction's details."""
        return {
            "dimension": self.dimension,
            "object": self.object,
            "mu": 0.0,
            "cone": "frictionless",
            "kind": self.kind,
            "torque_reference": np.asarray(self.torque_reference).tolist(),
            "torque_scale": float(self.torque_scale),
            "contacts": [
                {"point": p.tolist(), "normal": n.tolist(), "force": float(f), "face": int(i),
                 "edge_distance": _finite(e)}
                for p, n, f, i, e in zip(self.points, self.normals, self.forces, self.faces,
                                         self._edge_distances(), strict=True)
            ],
            "fingers": self.fingers,
            **self.size.to_dict(),
            "min_spacing": _finite(min_spacing(self.points)),
            "equilibrium": bool(self.equilibrium),
            "force_closure": bool(self.closure),
            "margin": float(self.margin) if np.isfinite(self.margin) else None,
            "epsilon": float(self.epsilon),
            "executable": self.executable,
            "residual": float(self.residual),
            "conditioning": float(self.conditioning),
            "certificate": self.certificate.to_dict()["certificate"],
            "candidates": int(self.candidates),
            "seconds": float(self.seconds),
            **({} if self.faceting is None else {"faceting_sensitive": bool(self.faceting.sensitive),
                                                 "faceting": self.faceting.to_dict()}),
        }

    def _edge_distances(self) -> FloatArray:
        if self.edge_distance is not None:
            return self.edge_distance
        if self.solid is None:
            return np.full(self.fingers, np.nan)
        return edge_distance(self.solid, self.points, self.size.sharp_angle)


def _finite(x: float) -> float | None:
    """JSON has no infinity: ``None`` for an object without sharp edges."""
    return float(x) if np.isfinite(x) else None


def _as_solid(obj: Any) -> tuple[Polygon | Mesh, str, str, bool | None]:
    """Polygons and meshes as they are; smooth shapes through their polygon / mesh approximations."""
    from ..objects import load

    obj = load(obj)
    if isinstance(obj, (Polygon, Mesh)):
        analytic = obj.analytic_exceptional if isinstance(obj, Mesh) else None
        return obj, obj.name, obj.name, analytic
    if isinstance(obj, Curve):
        poly = obj.to_polygon(512)
        return poly, poly.name, obj.name, bool(obj.exceptional)
    if isinstance(obj, Surface):
        mesh = obj.to_mesh(4)
        return mesh, mesh.name, obj.name, bool(obj.exceptional)
    raise InvalidInputError(
        "grip synthesis needs a polygon, a mesh or a smooth shape (or a spec string), got "
        f"{type(obj).__name__}"
    )


def boundary_wrenches(
    solid: Polygon | Mesh,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, IntArray]:
    """Weighted boundary points and their frictionless wrenches (the MSS construction).

    Parameters
    ----------
    solid : Polygon or Mesh

    Returns
    -------
    points : (N, d) float
    normals : (N, d) float
    wrenches : (N, D) float
        About the centroid, torques divided by the largest radius.
    weights : (N,) float
        Length / 2 per edge point, area / 3 per face point (positive; they balance the wrenches).
    faces : (N,) int
        Edge or face of each point.
    """
    c0 = solid.centroid
    rho = solid.largest_radius
    if isinstance(solid, Polygon):
        v = solid.vertices
        e = solid.edge_vectors
        relp = np.concatenate([v - c0 + 0.25 * e, v - c0 + 0.75 * e])
        pts = relp + c0
        nrm = np.concatenate([solid.inward_normals, solid.inward_normals])
        w = np.concatenate([solid.edge_lengths, solid.edge_lengths]) / 2
        faces = np.concatenate([np.arange(solid.n), np.arange(solid.n)])
        rel = relp / rho
        tau = rel[:, 0] * nrm[:, 1] - rel[:, 1] * nrm[:, 0]
        W = np.concatenate([nrm, tau[:, None]], axis=1)
        return pts, nrm, W, w, faces
    # points relative to the centroid first: a small mesh far from the origin (1e-6 across at 1e6) keeps its
    # relative precision (absolute midpoints carry 1e-10 of rounding, 1e-4 of the size, and the weighted
    # torques no longer balanced)
    tri = solid._tri - c0
    cen = tri.mean(axis=1)
    rel = (0.5 * (cen[:, None, :] + tri)).reshape(-1, 3)
    pts = rel + c0
    m = len(solid.faces)
    nrm = np.repeat(solid.inward_normals, 3, axis=0)
    w = np.repeat(solid.face_areas / 3.0, 3)
    faces = np.repeat(np.arange(m), 3)
    W = np.empty((3 * m, 6))
    W[:, :3] = nrm
    W[:, 3:] = np.cross(rel / rho, nrm)
    return pts, nrm, W, w, faces


_IDLE = 1e-9
"""A finger whose force is at most this share of the largest carries nothing (rounding of an exact zero)."""


def _certify(kind: str, name: str, pts: FloatArray, nrm: FloatArray, forces: FloatArray, faces: IntArray,
             c0: FloatArray, rho: float, candidates: int, t0: float, solid: Any = None,
             size: FingerSize | None = None) -> Grip:
    forces = np.asarray(forces, dtype=np.float64)
    idle = forces <= _IDLE * float(forces.max()) if len(forces) else np.zeros(0, dtype=bool)
    if kind == "equilibrium" and idle.any() and (~idle).sum() >= 2:
        # a finger that carries nothing is not part of a positive grip: it goes (the rest still balance)
        keep = ~idle
        pts, nrm, forces, faces = pts[keep], nrm[keep], forces[keep] / forces[keep].sum(), faces[keep]
    cert = force_closure(pts, nrm, torque_reference=c0, torque_scale=rho)
    if kind != "equilibrium" and idle.any() and cert.closure:
        # closure needs every finger; the reduction's weights left one idle, so report the max-margin
        # certificate's forces instead, in which every finger pushes (each at least the margin's share)
        f = np.asarray(cert.forces, dtype=np.float64)
        forces = f / f.sum()
    w = wrench(pts, nrm, torque_reference=c0, torque_scale=rho)
    residual = float(np.linalg.norm(forces @ w))
    sv = np.linalg.svd(w, compute_uv=False)
    D = w.shape[1]
    cond = float(sv[-1] / sv[0]) if len(sv) == D and sv[0] > 0 else 0.0
    size = size or FingerSize()
    ed = edge_distance(solid, pts, size.sharp_angle) if solid is not None else None
    return Grip(kind, name, pts, nrm, forces, faces, bool(cert.equilibrium), bool(cert.closure),
                float(cert.margin), residual, cert, c0, rho, candidates, time.perf_counter() - t0, solid,
                cond, size, ed)


def _check_balance(residual: float, name: str) -> None:
    """The divergence argument needs the area-weighted boundary wrenches to sum to zero."""
    if residual > 1e-8:
        raise DegenerateGeometryError(
            f"{name}: the area-weighted boundary wrenches do not balance (residual {residual:.3g}); the "
            "boundary must be closed and consistently oriented for the divergence argument"
        )


def _check_full_rank(W: FloatArray, name: str) -> None:
    """Refuse closure on boundary wrenches (a sample of them) that span fewer than D dimensions."""
    sv = np.linalg.svd(W / np.sqrt(len(W)), compute_uv=False)
    if sv[-1] < 1e-9 * sv[0]:
        raise NoGraspExists(
            f"{name}: its boundary wrenches span only {int(np.sum(sv > 1e-9 * sv[0]))} of {W.shape[1]} "
            "dimensions, so no frictionless force-closure grip exists (an exceptional object)"
        )


def _exceptional_reason(name: str, dim: int) -> str:
    what = ("every inward normal meets the centre, so no torque about it can be resisted" if dim == 2 else
            "it is a surface of revolution: every inward normal meets the axis, so no torque about the axis "
            "can be resisted")
    return (f"{name} is exceptional: {what}; no frictionless force-closure grip exists (Mishra, Schwartz and "
            "Sharir 1987)")


def grip(
    obj: Any,
    kind: Kind = "closure",
    *,
    budget: float | None = None,
    evaluations: int | None = DEFAULT_TUPLES,
    seed: int = 0,
    finger_radius: float | None = None,
    clearance: float | None = None,
) -> Grip:
    """Synthesise a frictionless grip on a polygon, a mesh or a smooth shape.

    Parameters
    ----------
    obj : Polygon, Mesh, Curve, Surface or str
        The object (a spec string or path is loaded). Smooth curves use a 512-gon, smooth surfaces a
        5,120-face mesh.
    kind : {"equilibrium", "closure", "minimal"}
        ``equilibrium``: at most ``D + 1`` fingers in equilibrium. ``closure``: at most ``2D`` fingers in
        force closure. ``minimal``: ``D + 1`` fingers in force closure with the largest margin found.
    budget : float, optional
        Seconds the minimal search may spend on face tuples: a cap (results then depend on the machine's
        load).
    evaluations : int, optional
        Face tuples the minimal search may try (default ``DEFAULT_TUPLES``): deterministic for a seed.
        ``None`` with a ``budget`` searches by time alone.
    seed : int
        Seed of the random face tuples of the minimal search.
    finger_radius : float, optional
        Fingertip radius: no two contacts closer than ``2 finger_radius``. Default (``None``): 4% of the
        object's largest radius, as on the command line (:mod:`polydactyl.fingers`); ``0`` gives the papers'
        point fingers.
    clearance : float, optional
        No contact closer than this to a sharp edge of the object (default: the finger radius). With both
        zero (``finger_radius=0``) the grips are the papers' point-finger grips and keep their finger-count
        bounds. With a clearance, the
        construction's boundary points are drawn toward their facet's centroid (a homothety, which keeps
        the facet's integral of the wrench map, so the divergence argument still balances them); a facet
        too small to hold a finger is left out, and the balancing weights then come from the closure LP.
        Merging two fingers of one facet closer than ``2 finger_radius`` into their weighted mean keeps the
        same net wrench (the wrench map is affine on a facet).

    Returns
    -------
    Grip

    Raises
    ------
    InfeasibleError
        Exceptional objects (no closure grip exists), no minimal grip found within the budget, or no grip
        whose contacts keep the clearance (the message says whether point fingers would do).
    DegenerateGeometryError
        A boundary whose weighted wrenches do not balance (not closed or not consistently oriented).
    SolverError
        When even the reference reduction yields a grip that fails its own certificate (never returned).
    """
    from .._validate import integer

    secs = math.inf if budget is None else real_scalar(budget, "budget", lo=0.0, hi=86_400.0, lo_open=True)
    if evaluations is not None:
        tuples = float(integer(evaluations, "evaluations", lo=1, hi=10**9))
    elif budget is None:
        raise InvalidInputError("give a budget: evaluations (deterministic) or budget (seconds), or both")
    else:
        tuples = math.inf
    bud = _Budget(secs, tuples)
    make_rng(seed)  # validated whether or not this kind uses it
    if kind not in ("equilibrium", "closure", "minimal"):
        raise InvalidInputError(f"kind must be 'equilibrium', 'closure' or 'minimal', got {kind!r}")
    solid, name, original, analytic = _as_solid(obj)
    size = FingerSize.resolve(solid, finger_radius, clearance)
    t0 = time.perf_counter()
    # the construction runs on the object moved to its centroid and scaled to unit size (the LPs' tolerances
    # are absolute: a 1e-6 m object far from the origin lost its minimal grips) and is mapped back. The unit
    # coordinates are snapped to multiples of 2^-40 (under 1e-12 of the size), so that a moved or scaled copy
    # gives the same unit object bit for bit: the construction breaks ties (equal areas, equal weights) by
    # their order, and rounding noise would otherwise pick another of several equally good grips
    c0, s0 = np.asarray(solid.centroid, dtype=np.float64), float(solid.largest_radius)
    V = np.asarray(solid.vertices, dtype=np.float64)
    snapped = np.round((V - c0) / s0 * _SNAP) / _SNAP
    if np.array_equal(snapped, V):
        g = _grip_unit(solid, name, original, analytic, kind, bud, seed, size, t0)
    else:
        unit = dataclasses.replace(solid, vertices=snapped)
        g = _grip_unit(unit, name, original, analytic, kind, bud, seed,
                       FingerSize(size.radius / s0, size.clearance / s0, size.sharp_angle), t0, s0)
        ed = None if g.edge_distance is None else g.edge_distance * s0
        g = dataclasses.replace(g, points=g.points * s0 + c0, torque_reference=c0, solid=solid,
                                torque_scale=g.torque_scale * s0, size=size, edge_distance=ed)
    if g.closure:
        from ..quality import epsilon

        e = float(epsilon(g.points, g.normals, 0.0, torque_reference=c0, torque_scale=s0).value)
        g = dataclasses.replace(g, epsilon=e)
    if isinstance(solid, Mesh) and g.closure and kind != "equilibrium":
        from ..faceting import faceting

        g = dataclasses.replace(g, faceting=faceting(solid, g.points, g.normals, g.faces,
                                                     sharp_angle=size.sharp_angle))
    return g


_SNAP = 2.0**40


@dataclass(frozen=True)
class _Budget:
    """The minimal search's budget: seconds (a cap) and face tuples (deterministic); ``inf`` when unset."""

    seconds: float
    tuples: float

    def __str__(self) -> str:
        parts = [] if math.isinf(self.tuples) else [f"{int(self.tuples)} face tuples"]
        return " and ".join(parts + ([] if math.isinf(self.seconds) else [f"{self.seconds:g} s"]))


def _grip_unit(solid: Polygon | Mesh, name: str, original: str, analytic: bool | None, kind: str,
               budget: _Budget, seed: int, size: FingerSize, t0: float, unit: float = 1.0) -> Grip:
    """:func:`grip` on an object at unit size (centroid at the origin, largest radius 1).

    ``unit`` is the object's real largest radius: lengths in messages are given at the real size.
    """
    if not size.point:
        if kind != "equilibrium" and analytic:
            raise NoGraspExists(_exceptional_reason(original, solid.dimension))
        return _grip_reference(solid, name, kind, budget, seed, t0, size, unit)
    if isinstance(solid, Mesh):
        if kind != "equilibrium" and analytic:
            raise NoGraspExists(_exceptional_reason(original, 3))
        fast = _mesh_fast(solid, name, "closure" if kind == "minimal" else kind)
        g = _certify(fast[0], name, *fast[1:5], solid.centroid, solid.largest_radius, fast[5], t0, solid)
        if (g.equilibrium if kind == "equilibrium" else g.closure):
            return g if kind != "minimal" else _minimal(solid, name, g, budget, seed, t0)
        # the fused reduction's answer failed its certificate: redo it the slow, robust way below
    elif kind != "equilibrium" and analytic:
        raise NoGraspExists(_exceptional_reason(original, solid.dimension))
    return _grip_reference(solid, name, kind, budget, seed, t0)


def _grip_reference(
    solid: Polygon | Mesh, name: str, kind: str, budget: _Budget, seed: int, t0: float,
    size: FingerSize | None = None, unit: float = 1.0,
) -> Grip:
    """MSS grips on the materialised wrench set (polygons always; meshes when the fused path fails)."""
    size = size or FingerSize()
    pts, nrm, W, w, faces = boundary_wrenches(solid)
    c0, rho = solid.centroid, solid.largest_radius
    _check_balance(float(np.linalg.norm(w @ W) / w.sum()), name)
    if kind != "equilibrium":
        _check_full_rank(W[:: max(1, len(W) // 20000)], name)
    mode = "equilibrium" if kind == "equilibrium" else "closure"
    if size.clearance > 0 or size.radius > 0:
        pts, nrm, W, w, faces, pool = _clear_of_edges(solid, name, mode, pts, nrm, w, faces, size, unit)
    else:
        pool = (pts, nrm, W, faces, False)
    reduce = caratheodory if mode == "equilibrium" else steinitz
    g: Grip | None = None
    lost_by_merging = False
    # the fast reduction first; Mishra's (1995) pivot reduction (slow, robust) if its grip fails its check
    for method in ("fast", "pivot") if len(W) <= 200_000 else ("fast",):
        try:
            red = reduce(W, w, method=method)
        except DegenerateGeometryError:
            continue
        i = red.indices
        g = _certify(mode, name, pts[i], nrm[i], red.weights, faces[i], c0, rho, len(W), t0, solid, size)
        if size.radius > 0:
            before = g.equilibrium if mode == "equilibrium" else g.closure
            g = _spaced(g, solid, name, mode, t0, size)
            lost_by_merging = before and not (g.equilibrium if mode == "equilibrium" else g.closure)
        if g.equilibrium if mode == "equilibrium" else g.closure:
            break
    if g is None or not (g.equilibrium if mode == "equilibrium" else g.closure):
        margin = "" if g is None else f" (margin {g.margin:.3g})"
        if lost_by_merging:
            raise InfeasibleError(
                f"{name}: fingers of radius {size.radius * unit:.3g} do not fit: merging the fingers of one "
                f"facet closer than two radii leaves no frictionless {mode}{margin}; lower finger_radius"
            )
        if size.clearance > 0:
            # drawn away from the edges, the candidates may admit no grip at all: say so, with the fix
            r = force_closure(pts, nrm, torque_reference=c0, torque_scale=rho)
            if not (r.equilibrium if mode == "equilibrium" else r.closure):
                raise InfeasibleError(
                    f"{name}: with the contacts kept {size.clearance * unit:.3g} from the sharp edges, the "
                    f"boundary points left admit no frictionless {mode} (margin {r.margin:.3g}); lower "
                    "clearance"
                )
        raise SolverError(f"{name}: the {mode} grip failed its own certificate{margin}; not returned")
    near = np.inf if g.edge_distance is None else float(g.edge_distance.min())
    if size.clearance > 0 and near < size.clearance * (1 - 1e-9):
        raise SolverError(f"{name}: the {mode} grip came {near * unit:.3g} from a sharp edge, inside the "
                          f"clearance {size.clearance * unit:.3g}; not returned")
    if size.radius > 0 and min_spacing(g.points) < 2 * size.radius * (1 - 1e-9):
        g = _respaced(g, solid, name, mode, *pool, t0, size, unit)
    if size.radius > 0:
        # every candidate fits, but a finger merged from two of one cell (their force-weighted mean) is a
        # new point: the grip is returned only if each fingertip fits
        fit = fingertip_clear(solid, g.points, g.normals, size.radius)
        if not fit.all():
            raise SolverError(
                f"{name}: finger {int(np.argmin(fit))} of the {mode} grip has no room for a fingertip of "
                f"radius {size.radius * unit:.3g} (its ball reaches into the object beside the contact); "
                "not returned"
            )
    if kind != "minimal":
        return g
    return _minimal(solid, name, g, budget, seed, t0, size, unit)


_LADDER = (1.0, 0.75, 0.5, 0.3, 0.15, 0.0)


def _cells(solid: Polygon | Mesh, faces: IntArray) -> tuple[IntArray, FloatArray]:
    """The cell of every boundary point and the cells' centroids.

    A cell is a convex facet (3D), a triangle of a non-convex facet, or an edge (2D); drawing a cell's points
    toward its centroid keeps them inside the cell and keeps its area-weighted mean, hence the integral of the
    (affine) wrench map over it.
    """
    if isinstance(solid, Polygon):
        return faces, solid.vertices + 0.5 * solid.edge_vectors
    cell_of_face, centres = solid.convex_cells
    return cell_of_face[faces], centres


def _clear_of_edges(
    solid: Polygon | Mesh, name: str, mode: str, pts: FloatArray, nrm: FloatArray, w: FloatArray,
    faces: IntArray, size: FingerSize, unit: float = 1.0,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, IntArray,
           tuple[FloatArray, FloatArray, FloatArray, IntArray, bool]]:
    """Draw the construction's points toward their cells' centroids until they clear the sharp edges.

    Then leave out the points where a fingertip does not fit (:func:`polydactyl.fingers.fingertip_clear`:
    its ball would reach into the object beside the contact). Returns the grip's candidates (points,
    normals, wrenches, weights, faces) and the whole pool they were chosen from (points, normals, wrenches,
    faces, and whether sampled points are among them): the candidates are the closure LP's support when
    cells were left out, and a re-spacing of the fingers chooses from the pool.
    """
    cl = size.clearance
    c0, rho = solid.centroid, solid.largest_radius
    S = sharp_edges(solid, size.sharp_angle) if cl > 0 else np.zeros((0, solid.dimension))
    cell, cen = _cells(solid, faces)
    if len(S):
        dc = edge_distance(solid, cen, edges=S)
        off = pts - cen[cell]
        reach = np.zeros(len(cen))
        np.maximum.at(reach, cell, np.linalg.norm(off, axis=1))
        # distance is 1-Lipschitz: a factor s <= (dc - cl) / reach is safe without looking
        s = np.clip((dc - cl) / np.where(reach > 0, reach, 1.0), 0.0, 1.0)
        s[dc < cl] = -1.0  # the centroid itself is too close: the cell cannot hold a finger
        todo = np.flatnonzero((s >= 0) & (s < 1.0))
        if len(todo):
            sel = np.isin(cell, todo)
            idx = np.flatnonzero(sel)
            for lv in _LADDER:
                if lv <= 0:
                    break
                q = cen[cell[idx]] + lv * off[idx]
                ok_pt = edge_distance(solid, q, edges=S) >= cl
                bad = np.zeros(len(cen), dtype=bool)
                bad[cell[idx][~ok_pt]] = True
                better = (~bad) & (s < lv)
                better[np.setdiff1d(np.arange(len(cen)), todo)] = False
                s[better] = lv
        keep = s[cell] >= 0
        pts = cen[cell] + np.maximum(s[cell], 0.0)[:, None] * off
        pts, nrm, w, faces = pts[keep], nrm[keep], w[keep], faces[keep]
        dropped = int(np.sum(~keep))
        # a cell drawn all the way to its centroid (factor 0) puts its points on one spot (and two cells may
        # meet at one): one candidate, with their summed weight
        first, inv = _coincident(pts, nrm, rho)
        merged = len(first) < len(pts)
        if merged:
            w = np.asarray(np.bincount(inv, weights=w), dtype=np.float64)
            pts, nrm, faces = pts[first], nrm[first], faces[first]
    else:
        dropped, merged = 0, False
    unfit = 0
    if size.radius > 0 and len(pts):
        fit = fingertip_clear(solid, pts, nrm, size.radius)
        unfit = int(np.sum(~fit))
        if unfit == len(pts):
            raise InfeasibleError(
                f"{name}: no boundary point has room for a fingertip of radius {size.radius * unit:.3g} "
                "(every ball touching the surface there reaches into the object beside it); lower "
                "finger_radius or use point fingers (--point-fingers)"
            )
        pts, nrm, w, faces = pts[fit], nrm[fit], w[fit], faces[fit]
    sampled = 0
    if dropped or merged or unfit:
        # the divergence argument no longer balances the rest (cells left out), or cells drawn to single
        # points may have lost the torques: the closure / equilibrium LP decides
        ok, r = False, None
        if len(pts):
            r = force_closure(pts, nrm, torque_reference=c0, torque_scale=rho)
            ok = r.closure if mode == "closure" else r.equilibrium
        if not ok:
            # a cell whose centroid is too near a sharp edge may still have room elsewhere (a coarse
            # cylinder's narrow sides, a thin rod): add points sampled where a finger fits and let the LP
            # choose among all of them
            sp, sn, sf = _cleared_samples(solid, size)
            sampled = len(sp)
            if sampled:
                pts, nrm, faces = np.vstack([pts, sp]), np.vstack([nrm, sn]), np.concatenate([faces, sf])
                w = np.concatenate([w, np.zeros(sampled)])
                r = force_closure(pts, nrm, torque_reference=c0, torque_scale=rho)
                ok = r.closure if mode == "closure" else r.equilibrium
        if len(pts) == 0:
            # every cell's centroid, and every sampled point, is within the clearance of a sharp edge: say
            # how deep the deepest facet centre is, so the user sees whether the object is thin (a rod) or
            # finely faceted (a coarse cylinder's sides)
            deep = float(dc.max()) * unit if len(S) else 0.0
            raise InfeasibleError(
                f"{name}: no facet can hold a finger {cl * unit:.3g} from the sharp edges (edges whose faces "
                f"meet at more than {math.degrees(size.sharp_angle):.3g} degrees): the deepest facet centre "
                f"is {deep:.3g} from one, and no point sampled on the surface is farther, so the object is "
                f"too thin or too coarsely faceted for this clearance; a clearance below {deep:.3g} "
                "(--clearance) lets the deepest facets hold a finger, point fingers (--point-fingers) need "
                "none, or use a finer mesh"
            )
        assert r is not None
        if not ok:
            cells = dropped // (2 if solid.dimension == 2 else 3)
            what = (f"leaving out the {cells} cells that cannot hold a finger {cl * unit:.3g} from the sharp "
                    "edges" if dropped else
                    f"with the contacts drawn {cl * unit:.3g} away from the sharp edges" if merged else "")
            if unfit:
                what += (", and " if what else "") + (
                    f"leaving out the {unfit} boundary points where a fingertip of radius "
                    f"{size.radius * unit:.3g} does not fit")
            if sampled:
                what += f" (with {sampled} points sampled where a finger fits added)"
            fix = "lower clearance" if dropped or merged else "lower finger_radius"
            raise InfeasibleError(
                f"{name}: {what}, the rest admit no frictionless {mode} (margin {r.margin:.3g}); {fix}"
            )
        W = wrench(pts, nrm, torque_reference=c0, torque_scale=rho)
        pool = (pts, nrm, W, faces, sampled > 0)
        alpha = np.asarray(r.combination, dtype=np.float64)
        pos = alpha > 1e-14 * alpha.max()
        return pts[pos], nrm[pos], W[pos], alpha[pos], faces[pos], pool
    W = wrench(pts, nrm, torque_reference=c0, torque_scale=rho)
    return pts, nrm, W, w, faces, (pts, nrm, W, faces, False)


CLEARED_SAMPLES = 20000
"""Boundary points sampled for a grip when the cells drawn toward their centroids cannot hold fingers."""


def _cleared_samples(solid: Polygon | Mesh, size: FingerSize) -> tuple[FloatArray, FloatArray, IntArray]:
    """Points sampled uniformly on the boundary where a finger keeps its clearance and fits.

    Returns points, inward normals and their faces (edges in 2D). The generator's state is fixed, so a grip
    stays reproducible; ``CLEARED_SAMPLES`` points are drawn in 3D (the planner's pool size), by area on
    the faces that can hold a cleared point at all, and as many again on the faces that gave one when under
    a tenth of them had room.
    """
    rng = np.random.default_rng(0x3E55)
    n = CLEARED_SAMPLES if solid.dimension == 3 else CLEARED_SAMPLES // 5
    S = sharp_edges(solid, size.sharp_angle) if size.clearance > 0 else np.zeros((0, solid.dimension))

    def cleared(p: FloatArray, nrm: FloatArray) -> Any:
        keep = edge_distance(solid, p, edges=S) >= size.clearance if len(S) else np.ones(len(p), dtype=bool)
        if size.radius > 0 and keep.any():
            keep[keep] = fingertip_clear(solid, p[keep], nrm[keep], size.radius)
        return keep

    if not isinstance(solid, Mesh):
        cum = np.concatenate([[0.0], np.cumsum(solid.edge_lengths)])
        u = rng.uniform(0.0, solid.perimeter, size=n)
        edge = np.clip(np.searchsorted(cum, u, side="right") - 1, 0, solid.n - 1)
        p, nrm = solid.boundary(u)
        keep = cleared(p, nrm)
        return p[keep], nrm[keep], np.asarray(edge[keep], dtype=np.int64)
    T = np.asarray(solid.vertices)[np.asarray(solid.faces)]
    area = np.asarray(solid.face_areas, dtype=np.float64).copy()
    if len(S):
        # distance is 1-Lipschitz: a face can hold a cleared point only if its centroid's distance to the
        # sharp edges plus its reach from the centroid is at least the clearance; sample only those
        c = T.mean(axis=1)
        reach = np.linalg.norm(T - c[:, None], axis=2).max(axis=1)
        area[edge_distance(solid, c, edges=S) + reach < size.clearance] = 0.0
    out: list[tuple[FloatArray, FloatArray, IntArray]] = []
    for _ in range(2):
        if not area.any():
            break
        p, face = solid._sample_faces(n, rng, area)
        nrm = np.asarray(solid.inward_normals)[face]
        keep = cleared(p, nrm)
        out.append((p[keep], nrm[keep], np.asarray(face[keep], dtype=np.int64)))
        if keep.sum() >= n // 10:
            break
        # few points have room (a thin rod, a coarse cylinder): draw again on the faces that gave one
        hit = np.zeros(len(area), dtype=bool)
        hit[face[keep]] = True
        area[~hit] = 0.0
    if not out:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    return (np.vstack([o[0] for o in out]), np.vstack([o[1] for o in out]),
            np.concatenate([o[2] for o in out]))


def _spaced(g: Grip, solid: Polygon | Mesh, name: str, mode: str, t0: float, size: FingerSize) -> Grip:
    """Merge fingers of one cell closer than two radii into their force-weighted mean (same net wrench)."""
    pts, nrm, f, fa = g.points.copy(), g.normals.copy(), g.forces.copy(), g.faces.copy()
    cell, _ = _cells(solid, fa)
    merged = False
    while True:
        d = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
        d[np.diag_indices(len(pts))] = np.inf
        same = cell[:, None] == cell[None, :]
        i, j = np.unravel_index(np.argmin(np.where(same, d, np.inf)), d.shape)
        if not (same[i, j] and d[i, j] < 2 * size.radius):
            break
        merged = True
        fi, fj = f[i], f[j]
        pts[i] = (fi * pts[i] + fj * pts[j]) / (fi + fj)
        f[i] = fi + fj
        keep = np.arange(len(pts)) != j
        pts, nrm, f, fa, cell = pts[keep], nrm[keep], f[keep], fa[keep], cell[keep]
    if not merged:
        return g
    return _certify(mode, name, pts, nrm, f / f.sum(), fa, solid.centroid, solid.largest_radius, g.candidates,
                    t0, solid, size)


def _coincident(pts: FloatArray, nrm: FloatArray, rho: float) -> tuple[IntArray, IntArray]:
    """Groups of points closer than ``1e-8 rho`` with normals closer than ``1e-8``: (first of each, group).

    A k-d tree pairs them (a rounding grid missed pairs that straddle a cell border, which the closure
    decision then refused as duplicate contacts).
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    n = len(pts)
    pairs = cKDTree(pts).query_pairs(1e-8 * rho, output_type="ndarray")
    if len(pairs):
        pairs = pairs[np.linalg.norm(nrm[pairs[:, 0]] - nrm[pairs[:, 1]], axis=1) <= 1e-8]
    if not len(pairs):
        return np.arange(n, dtype=np.int64), np.arange(n, dtype=np.int64)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    _, first, inv = np.unique(label, return_index=True, return_inverse=True)
    return np.asarray(first, dtype=np.int64), np.asarray(inv, dtype=np.int64).reshape(-1)


def _respaced(g: Grip, solid: Polygon | Mesh, name: str, mode: str, pts: FloatArray, nrm: FloatArray,
              W: FloatArray, faces: IntArray, sampled: bool, t0: float, size: FingerSize, unit: float = 1.0,
              rounds: int = 40) -> Grip:
    """A spaced grip when the reduction put two fingers of different cells closer than two radii.

    Merging is exact only within a cell (the wrench map is affine there), so across cells the candidate set
    changes instead: every candidate within ``2 radius`` of the stronger finger of a close pair, and not in
    its cell, is left out (the weaker finger among them), and the balancing weights of what is left come
    from the equilibrium / closure LP. Repeated until the grip is spaced; each round removes candidates,
    so it ends. When what is left admits no grip and the candidates were only the cells' points (few, on
    a coarse or thin object whose cells were mostly left out), points sampled where a finger fits
    (:func:`_cleared_samples`) join them and the search starts again; it refuses only when that fails too.
    """
    c0, rho = solid.centroid, solid.largest_radius
    out, left = _respace_from(g, solid, name, mode, pts, nrm, W, faces, t0, size, rounds)
    if out is None and not sampled:
        sp, sn, sf = _cleared_samples(solid, size)
        if len(sp):
            pts, nrm, faces = np.vstack([pts, sp]), np.vstack([nrm, sn]), np.concatenate([faces, sf])
            W = np.vstack([W, wrench(sp, sn, torque_reference=c0, torque_scale=rho)])
            out, left = _respace_from(g, solid, name, mode, pts, nrm, W, faces, t0, size, rounds)
    if out is not None:
        return out
    # how many fingers the candidates can hold at all: a greedy packing, two radii apart
    held = len(_packing(pts, 2 * size.radius))
    need = (7 if solid.dimension == 3 else 4) if mode == "closure" else 2
    why = (f"; a packing of the candidates where a finger fits holds only {held} fingers two radii apart, "
           f"and a frictionless {mode} needs at least {need}" if held < need else "")
    raise InfeasibleError(
        f"{name}: no frictionless {mode} grip keeps its fingers {2 * size.radius * unit:.3g} apart (two "
        f"finger radii): with the boundary points near each other's fingers left out ({left} of {len(pts)}), "
        f"the rest admit no {mode}{why}; lower finger_radius"
    )


def _respace_from(g: Grip, solid: Polygon | Mesh, name: str, mode: str, pts: FloatArray, nrm: FloatArray,
                  W: FloatArray, faces: IntArray, t0: float, size: FingerSize, rounds: int
                  ) -> tuple[Grip | None, int]:
    """:func:`_respaced`'s search on one candidate set: the spaced grip (or None), how many were left out."""
    from scipy.spatial import cKDTree

    two_r = 2 * size.radius
    cell, _ = _cells(solid, faces)
    alive = np.ones(len(pts), dtype=bool)
    tree = cKDTree(pts)
    c0, rho = solid.centroid, solid.largest_radius
    reduce = caratheodory if mode == "equilibrium" else steinitz
    for _ in range(rounds):
        P = g.points
        gc, _ = _cells(solid, g.faces)
        d = np.linalg.norm(P[:, None] - P[None], axis=-1)
        close = (d < two_r * (1 - 1e-9)) & (gc[:, None] != gc[None, :])
        if not close.any():
            return g, int(np.sum(~alive))
        for i, j in zip(*np.nonzero(np.triu(close)), strict=True):
            keep = i if g.forces[i] >= g.forces[j] else j
            near = np.asarray(tree.query_ball_point(P[keep], two_r), dtype=np.int64)
            alive[near[cell[near] != gc[keep]]] = False
        idx = np.flatnonzero(alive)
        if len(idx) == 0:
            break
        r = force_closure(pts[idx], nrm[idx], torque_reference=c0, torque_scale=rho)
        if not (r.closure if mode == "closure" else r.equilibrium):
            break
        alpha = np.asarray(r.combination, dtype=np.float64)
        pos = alpha > 1e-14 * alpha.max()
        sub = idx[pos]
        red = None
        for method in ("fast", "pivot"):
            try:
                red = reduce(W[sub], alpha[pos], method=method)
            except DegenerateGeometryError:
                continue
            i_ = sub[red.indices]
            g2 = _certify(mode, name, pts[i_], nrm[i_], red.weights, faces[i_], c0, rho, len(W), t0, solid,
                          size)
            g2 = _spaced(g2, solid, name, mode, t0, size)
            if g2.equilibrium if mode == "equilibrium" else g2.closure:
                g = g2
                break
        else:
            break
    return None, int(np.sum(~alive))


def _mesh_fast(
    solid: Mesh, name: str, kind: str
) -> tuple[str, FloatArray, FloatArray, FloatArray, IntArray, int]:
    """MSS grips on a mesh with the fused streaming reductions (no 3N x 6 matrix is built)."""
    # everything relative to the centroid (a small mesh far from the origin keeps its relative precision);
    # the returned points are moved back
    origin = np.asarray(solid.centroid, dtype=np.float64)
    V = np.ascontiguousarray(solid.vertices - origin, dtype=np.float64)
    F = np.ascontiguousarray(solid.faces, dtype=np.int64)
    c0 = np.zeros(3)
    rho = float(solid.largest_radius)
    N = 3 * len(F)
    none = np.zeros(0, dtype=np.int64)
    basis, _, target = mesh_stream(V, F, c0, rho, 1e-10, True, none, 0.0)
    _check_balance(float(np.linalg.norm(target[:6]) / target[6]), name)
    if kind == "equilibrium":
        P, Nn, W, _ = mesh_rows(V, F, c0, rho, basis)
        A = np.hstack([W, np.ones((len(W), 1))])
        w = np.linalg.lstsq(A.T, np.append(np.zeros(6), 1.0), rcond=None)[0]
        keep = w > 1e-14
        w = np.clip(w[keep], 0, None)
        return "equilibrium", P[keep] + origin, Nn[keep], w / w.sum(), basis[keep] // 3, N
    # closure: rank on a subsample, D independent rows G, then the conic reduction of -sum G
    step = max(1, N // 30000)
    sub = np.arange(0, N, step, dtype=np.int64)
    _, _, Ws, ws = mesh_rows(V, F, c0, rho, sub)
    _check_full_rank(Ws, name)
    G: list[int] = []
    Q = np.zeros((6, 0))
    for j in np.argsort(-ws):
        v = Ws[j] - Q @ (Q.T @ Ws[j])
        if np.linalg.norm(v) > 1e-6:
            G.append(int(sub[j]))
            Q = np.hstack([Q, (v / np.linalg.norm(v))[:, None]])
            if len(G) == 6:
                break
    g = np.array(G, dtype=np.int64)
    _, _, Wg, wg = mesh_rows(V, F, c0, rho, g)
    ginv = float(np.sum(1.0 / wg))
    basis2, _, target2 = mesh_stream(V, F, c0, rho, 1e-10, False, g, ginv)
    _, _, Wb, _ = mesh_rows(V, F, c0, rho, basis2)
    beta = np.linalg.lstsq(Wb.T, target2, rcond=None)[0]
    keep = beta > 1e-14 * max(1.0, float(np.abs(beta).max()))
    idx = np.concatenate([g, basis2[keep]])
    wts = np.concatenate([np.ones(len(g)), np.clip(beta[keep], 0, None)])
    uniq, inv = np.unique(idx, return_inverse=True)
    wu = np.bincount(inv, weights=wts)
    P, Nn, _, _ = mesh_rows(V, F, c0, rho, uniq)
    return "closure", P + origin, Nn, wu / wu.sum(), uniq // 3, N


# ---------------------------------------------------------------------------------------- minimal grips


@dataclass(frozen=True)
class _Region:
    """A contact region: x = o + u a (+ v b), (u, v) in {A q <= h}."""

    face: int
    o: FloatArray
    a: FloatArray
    b: FloatArray | None
    n: FloatArray
    A: FloatArray
    h: FloatArray
    centre: FloatArray | None = None  # a point inside (the region's vertex mean), in world coordinates


def _regions(solid: Polygon | Mesh, size: FingerSize | None = None
             ) -> tuple[list[_Region], IntArray, FloatArray]:
    """One region per face / edge index, the map from mesh faces to regions, and region areas.

    With a clearance, every region side that lies on a sharp edge moves inward by the clearance (a region
    with nothing left is kept with an empty polygon: its LPs are infeasible).
    """
    cl = 0.0 if size is None else size.clearance
    S = sharp_edges(solid, size.sharp_angle) if cl > 0 and size is not None else None
    if isinstance(solid, Polygon):
        regs = []
        for i in range(solid.n):
            L = float(solid.edge_lengths[i])
            d = solid.edge_vectors[i] / L
            # u in [eps, L - eps], and the clearance from sharp corners
            lo = hi = 0.0
            if S is not None and len(S):
                ends = np.stack([solid.vertices[i], solid.vertices[(i + 1) % solid.n]])
                near = edge_distance(solid, ends, edges=S) <= 1e-9 * L
                lo, hi = cl * near[0], cl * near[1]
            A = np.array([[-1.0], [1.0]])
            h = np.array([-1e-6 * L - lo, L * (1 - 1e-6) - hi])
            regs.append(_Region(i, solid.vertices[i], d, None, solid.inward_normals[i], A, h,
                                solid.vertices[i] + 0.5 * L * d))
        return regs, np.arange(solid.n), solid.edge_lengths.copy()
    lazy = _MeshRegions(solid, S, cl)
    return lazy, lazy.cell, lazy.areas  # type: ignore[return-value]


@dataclass(frozen=True)
class _Frame:
    """A plane frame: ``x = origin + u a + v b``, with the inward normal (what :func:`_make_region` reads)."""

    origin: FloatArray
    a: FloatArray
    b: FloatArray
    inward_normal: FloatArray

    def to_world(self, uv: ArrayLike) -> FloatArray:
        q = np.asarray(uv, dtype=np.float64)
        return np.asarray(self.origin + q[..., :1] * self.a + q[..., 1:2] * self.b)


class _MeshRegions:
    """The minimal search's regions of a mesh, built on first use (a tuple search touches a few of them).

    One region per convex cell (:attr:`polydactyl.objects.Mesh.convex_cells`): a convex facet (its polygon
    is the convex hull of its vertices in its plane), or a single triangle of any other facet (holes,
    pinched vertices, a boundary that touches itself), so a region is never a forced polygon.
    """

    def __init__(self, solid: Mesh, S: FloatArray | None, cl: float) -> None:
        self.solid, self.S, self.cl = solid, S, cl
        self.cell, self.centres = solid.convex_cells
        self.areas = np.bincount(self.cell, weights=solid.face_areas)
        order = np.argsort(self.cell, kind="stable")
        self.members = np.split(order, np.cumsum(np.bincount(self.cell))[:-1])
        self.cache: dict[int, _Region] = {}

    def __len__(self) -> int:
        return len(self.areas)

    def __getitem__(self, c: int) -> _Region:
        c = int(c)
        if c not in self.cache:
            self.cache[c] = self._build(c)
        return self.cache[c]

    def _build(self, c: int) -> _Region:
        from scipy.spatial import ConvexHull

        m = self.solid
        fs = self.members[c]
        n_in = m.inward_normals[fs[0]]
        V = m.vertices[np.unique(m.faces[fs])] if len(fs) > 1 else m.vertices[m.faces[fs[0]]]
        a = V[1] - V[0]
        a = a - (a @ n_in) * n_in
        a /= np.linalg.norm(a)
        b = np.cross(-n_in, a)  # a x b is the outward normal, as for Facet
        o = self.centres[c]
        fr = _Frame(o, a, b, n_in)
        uv = np.stack([(V - o) @ a, (V - o) @ b], axis=1)
        if len(fs) > 1:
            uv = uv[ConvexHull(uv).vertices]  # counter-clockwise
        elif _signed_area(uv) < 0:
            uv = uv[::-1]
        return _make_region(int(fs[0]), fr, uv, self.S, self.cl)


def _signed_area(q: FloatArray) -> float:
    return 0.5 * float(np.sum(q[:, 0] * np.roll(q[:, 1], -1) - np.roll(q[:, 0], -1) * q[:, 1]))


def _make_region(face: int, fc: Any, poly: FloatArray, S: FloatArray | None = None, cl: float = 0.0
                 ) -> _Region:
    e = np.roll(poly, -1, axis=0) - poly
    # interior on the left of each CCW edge: cross(e, q - p) >= delta  <=>  (e_y, -e_x) . q <= ...
    nrm_out = np.stack([e[:, 1], -e[:, 0]], axis=1)
    nrm_out /= np.linalg.norm(nrm_out, axis=1, keepdims=True)
    size = float(np.ptp(poly, axis=0).max())
    h = np.einsum("ij,ij->i", nrm_out, poly) - 1e-6 * size
    if S is not None and len(S) and cl > 0:
        # a side on a sharp edge (its midpoint on one) moves inward by the clearance
        mid = fc.to_world(poly + 0.5 * e)
        on = edge_distance(None, mid, edges=S) <= 1e-9 * max(size, 1e-300)
        h = h - cl * on
    return _Region(face, fc.origin, fc.a, fc.b, fc.inward_normal, nrm_out, h, fc.to_world(poly.mean(axis=0)))


def _shrunk(rg: _Region, z: FloatArray, lam: float) -> _Region:
    """The region drawn toward its point ``z`` by the factor ``lam``: ``{A q <= lam h + (1 - lam) A z}``."""
    d = z - rg.o
    zq = np.array([d @ rg.a]) if rg.b is None else np.array([d @ rg.a, d @ rg.b])
    return _Region(rg.face, rg.o, rg.a, rg.b, rg.n, rg.A, lam * rg.h + (1 - lam) * (rg.A @ zq), rg.centre)


def _cross3(a: FloatArray, b: FloatArray) -> FloatArray:
    """``a x b`` of two 3-vectors (np.cross costs 20x more on one pair, called thousands of times)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


_Bound = tuple[float | None, float | None]


def _tuple_lp_data(
    regs: list[_Region], c0: FloatArray, rho: float, t_fixed: float | None = None,
    rng: np.random.Generator | None = None, centre: bool = False, slack: float = 0.0,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, list[_Bound]]:
    """The LP of :func:`_tuple_lp` in ``alpha_i, alpha_i u_i, t``: ``(c, A_ub, b_ub, A_eq, b_eq, bounds)``."""
    k = len(regs)
    planar = regs[0].b is None
    per = 2 if planar else 3
    D = 3 if planar else 6
    centred = centre and t_fixed is not None
    nv = k * per + 1 + int(centred)
    A_eq = np.zeros((D + 1, nv))
    nside = [len(rg.h) for rg in regs]
    A_ub = np.zeros((sum(nside) + k, nv))
    bu = np.zeros(len(A_ub))
    if t_fixed is not None:
        bu[: sum(nside)] = -slack * float(t_fixed)
    if centred:
        A_ub[: sum(nside), -1] = float(t_fixed)  # type: ignore[arg-type]
    r0 = 0
    for i, rg in enumerate(regs):
        base = i * per
        rel = (rg.o - c0) / rho
        if planar:
            tau0 = rel[0] * rg.n[1] - rel[1] * rg.n[0]
            taua = (rg.a[0] * rg.n[1] - rg.a[1] * rg.n[0]) / rho
            A_eq[:2, base] = rg.n
            A_eq[2, base] = tau0
            A_eq[2, base + 1] = taua
        elif rg.b is not None:
            A_eq[:3, base] = rg.n
            A_eq[3:6, base] = _cross3(rel, rg.n)
            A_eq[3:6, base + 1] = _cross3(rg.a, rg.n) / rho
            A_eq[3:6, base + 2] = _cross3(rg.b, rg.n) / rho
        A_eq[D, base] = 1.0
        # region: A (beta, gamma) - h alpha <= 0
        r1 = r0 + nside[i]
        A_ub[r0:r1, base + 1: base + per] = rg.A
        A_ub[r0:r1, base] = -rg.h
        r0 = r1
        # t <= alpha_i
        A_ub[-k + i, k * per] = 1.0
        A_ub[-k + i, base] = -1.0
    b_eq = np.zeros(D + 1)
    b_eq[D] = 1.0
    c = np.zeros(nv)
    bounds: list[_Bound] = []
    for _ in regs:
        bounds += [(0, None)] + [(None, None)] * (per - 1)
    if centred:
        c[-1] = -1.0
        bounds += [(t_fixed, t_fixed), (0, None)]
    elif t_fixed is None or rng is None:
        c[-1] = -1.0
        bounds.append((None, None))
    else:
        c[:-1] = rng.normal(size=nv - 1)
        bounds.append((t_fixed, t_fixed))
    return c, A_ub, bu, A_eq, b_eq, bounds


def _tuple_lp(
    regs: list[_Region], c0: FloatArray, rho: float, t_fixed: float | None = None,
    rng: np.random.Generator | None = None, centre: bool = False, slack: float = 0.0,
) -> tuple[float, FloatArray, FloatArray] | None:
    """Maximise min alpha over positions in the regions: (t, points, alphas) or None if infeasible.

    With ``t_fixed``, ``t`` is held there and a random objective on the positions picks another vertex of
    the feasible set (to leave a rank-deficient, symmetric optimum). With ``centre`` (and ``t_fixed``), the
    objective instead pushes every contact as deep into its region as it can go (the smallest slack of the
    region's sides, times ``t_fixed``, is maximised; the slack is returned in place of ``t``): away from
    corners. ``slack`` keeps the random vertices that deep inside the regions. Solved by the dense simplex
    of :mod:`polydactyl._lp` (HiGHS where it reports a failure).
    """
    k = len(regs)
    per = 2 if regs[0].b is None else 3
    centred = centre and t_fixed is not None
    c, A_ub, bu, A_eq, b_eq, bounds = _tuple_lp_data(regs, c0, rho, t_fixed, rng, centre, slack)
    st, xs = small_lp(c, A_ub, bu, A_eq, b_eq, bounds)
    if st == LP_FAILED:  # the dense simplex could not vouch for its answer: HiGHS decides
        from scipy.optimize import linprog

        res = linprog(c, A_ub=A_ub, b_ub=bu, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")
        if res.status != 0:
            return None
        xs = np.asarray(res.x)
    if xs is None:
        return None
    t = float(xs[-1] if centred else xs[k * per])
    if t <= 1e-9 and not centred:
        return None
    if np.min(xs[0: k * per: per]) <= 1e-12:
        # within HiGHS's feasibility tolerance an alpha can come back zero: no position is defined there
        return None
    pts, al = _positions(regs, xs)
    return t, pts, al


def _positions(regs: list[_Region], z: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The contact points and alphas of a tuple LP's homogeneous variables ``(alpha_i, alpha_i u_i)``."""
    per = 2 if regs[0].b is None else 3
    pts = []
    for i, rg in enumerate(regs):
        a = z[i * per]
        q = rg.o + (z[i * per + 1] / a) * rg.a
        if rg.b is not None:
            q = q + (z[i * per + 2] / a) * rg.b
        pts.append(q)
    return np.array(pts), np.array(z[0: len(regs) * per: per])


def _blend(
    a: tuple[float, FloatArray, FloatArray], b: tuple[float, FloatArray, FloatArray], lam: float
) -> tuple[float, FloatArray, FloatArray]:
    """``lam a + (1 - lam) b`` of two tuple-LP solutions in the homogeneous variables ``(alpha, alpha x)``."""
    al = lam * a[2] + (1 - lam) * b[2]
    pts = (lam * a[2][:, None] * a[1] + (1 - lam) * b[2][:, None] * b[1]) / al[:, None]
    return float(al.min()), pts, al


def _walk(
    regs: list[_Region], c0: FloatArray, rho: float, start: tuple[float, FloatArray, FloatArray],
    rng: np.random.Generator, steps: int = 4,
) -> tuple[float, FloatArray, FloatArray]:
    """A random feasible solution of a tuple's LP near ``start``: a few hit-and-run steps (Smith 1984).

    The feasible set ``{equilibrium, positions in their regions, alpha_i >= t}`` (``t`` half of ``start``'s
    smallest alpha) is convex in the homogeneous variables ``(alpha_i, alpha_i u_i)``. Every LP vertex of a
    symmetric tuple can be rank-deficient (on a box, every vertex and the deepest point are), while almost
    every point of the set is of full rank when one is: a random interior point is what the certificate
    needs. Each step moves along a random direction of the equality constraints' null space, to a uniform
    point of the chord that the inequalities leave. ``start`` should lie inside the set (a chord through a
    vertex is mostly the vertex alone): the search starts from a blend with the deepest positions.
    """
    k = len(regs)
    per = 2 if regs[0].b is None else 3
    t_f = 0.5 * float(start[2].min())
    _, A_ub, bu, A_eq, _, _ = _tuple_lp_data(regs, c0, rho, t_f)
    G = A_ub[:, :-1]
    h = bu - A_ub[:, -1] * t_f
    z = np.empty(k * per)
    for i, rg in enumerate(regs):
        a = start[2][i]
        d = start[1][i] - rg.o
        z[i * per] = a
        z[i * per + 1] = a * (d @ rg.a)
        if rg.b is not None:
            z[i * per + 2] = a * (d @ rg.b)
    E = A_eq[:, :-1]
    _, sv, Vt = np.linalg.svd(E)
    rank = int(np.sum(sv > 1e-10 * max(sv[0], 1e-300)))
    N = Vt[rank:].T
    if N.shape[1] == 0:
        return start
    for _ in range(steps):
        dz = N @ rng.normal(size=N.shape[1])
        gd = G @ dz
        room = np.maximum(h - G @ z, 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            hi = np.min(np.where(gd > 1e-15, room / gd, np.inf))
            lo = np.max(np.where(gd < -1e-15, room / gd, -np.inf))
        if not (np.isfinite(hi) and np.isfinite(lo)) or hi - lo <= 0:
            break
        z = z + rng.uniform(lo, hi) * dz
    pts, al = _positions(regs, z)
    return float(al.min()), pts, al


def _cut(rg: _Region, d: FloatArray, c: float) -> _Region:
    """The region with the half-plane ``d . x >= c`` of its face added (linear in its parameters)."""
    row = np.array([-(d @ rg.a)]) if rg.b is None else np.array([-(d @ rg.a), -(d @ rg.b)])
    return _Region(rg.face, rg.o, rg.a, rg.b, rg.n, np.vstack([rg.A, row]), np.append(rg.h, d @ rg.o - c),
                   rg.centre)


def _nearest_on(S: FloatArray, X: FloatArray) -> FloatArray:
    """The nearest points to ``X`` on the sharp edges ``S`` (``(E, 2, 3)`` segments, ``(E, 2)`` corners)."""
    if S.ndim == 2:
        d = np.einsum("kej,kej->ke", X[:, None] - S[None], X[:, None] - S[None])
        return np.asarray(S[np.argmin(d, axis=1)])
    a, e = S[:, 0], S[:, 1] - S[:, 0]
    ll = np.einsum("ij,ij->i", e, e)
    t = np.clip(((X @ e.T) - np.einsum("ij,ij->i", a, e)) / np.where(ll > 0, ll, 1.0), 0.0, 1.0)
    q = a[None] + t[..., None] * e[None]
    r = q - X[:, None]
    return np.asarray(q[np.arange(len(X)), np.argmin(np.einsum("kej,kej->ke", r, r), axis=1)])


def _in_plane(v: FloatArray, n: FloatArray) -> FloatArray:
    return np.asarray(v - (v @ n) * n)


def _cut_away(rg: _Region, x: FloatArray, q: FloatArray, dist: float, rho: float) -> _Region | None:
    """``rg`` cut to ``d . x >= d . q + dist``, ``d`` from ``q`` toward ``x`` in its plane.

    ``d`` points toward the region's centre when ``x`` is at ``q``; None when there is no such direction.
    """
    d = _in_plane(x - q, rg.n)
    if np.linalg.norm(d) < 1e-6 * dist and rg.centre is not None:
        d = _in_plane(rg.centre - q, rg.n)
    if np.linalg.norm(d) < 1e-12 * rho:
        return None
    d = d / np.linalg.norm(d)
    return _cut(rg, d, float(d @ q) + dist * (1 + 1e-6))


def _spacing_cuts(
    rs: list[_Region], sol: tuple[float, FloatArray, FloatArray], c0: FloatArray, rho: float, gap: float,
    rng: np.random.Generator, S: FloatArray | None = None, clearance: float = 0.0, rounds: int = 24,
    solid: Mesh | None = None,
) -> tuple[tuple[float, FloatArray, FloatArray] | None, list[_Region]]:
    """Re-solve a face tuple's LP with its fingers ``gap`` apart and ``clearance`` from the sharp edges ``S``.

    Neither condition is convex, but a separating plane is: for two fingers closer than ``gap``, the plane
    halfway between them (normal ``d``, along their difference) splits space, and ``d . x_i >= m + gap / 2``
    on one region and ``d . x_j <= m - gap / 2`` on the other are half-planes of the faces, linear in the LP's
    homogeneous variables. Likewise a finger closer than ``clearance`` to its nearest sharp-edge point ``q``
    gets ``d . x >= d . q + clearance`` with ``d`` from ``q`` toward it in its face's plane. Every cut keeps
    its condition in all later solutions; a few rounds settle them all, or the LP becomes infeasible (no grip
    on this tuple with these cuts). With a ``solid`` (a mesh), a finger whose fingertip ball (radius
    ``gap / 2``) reaches into the object at ``q`` (:func:`polydactyl.fingers.fingertip_obstacles`) gets
    ``d . x >= d . q + gap / 2``, ``d`` from ``q`` toward it in its face's plane: the ball's centre is then
    a radius from ``q`` at least (other points of the obstacle are cut in later rounds).
    """
    rs = list(rs)
    r_tip = 0.5 * gap
    for _ in range(rounds):
        P = sol[1]
        cut = False
        if solid is not None and r_tip > 0:
            nrm = np.array([rg.n for rg in rs])
            Q = fingertip_obstacles(solid, P, nrm, r_tip)
            for i in (int(j) for j in np.flatnonzero(np.isfinite(Q[:, 0]))):
                cut_i = _cut_away(rs[i], P[i], Q[i], r_tip, rho)
                if cut_i is None:
                    return None, rs
                rs[i], cut = cut_i, True
        if clearance > 0 and S is not None and len(S):
            Q = _nearest_on(S, P)
            for i in range(len(P)):
                if np.linalg.norm(P[i] - Q[i]) >= clearance * (1 - 1e-7):
                    continue
                cut_i = _cut_away(rs[i], P[i], Q[i], clearance, rho)
                if cut_i is None:
                    return None, rs
                rs[i], cut = cut_i, True
        if gap > 0:
            d2 = np.linalg.norm(P[:, None] - P[None], axis=-1)
            d2[np.diag_indices(len(P))] = np.inf
            a, b = (int(x) for x in np.unravel_index(np.argmin(d2), d2.shape))
            if d2[a, b] < gap * (1 + 1e-9):
                d = P[a] - P[b]
                if np.linalg.norm(d) < 1e-9 * rho:
                    # the same point: split along a random direction in the first region's plane
                    d = _in_plane(np.asarray(rng.normal(size=P.shape[1])), rs[a].n)
                d = d / np.linalg.norm(d)
                m = 0.5 * float(d @ (P[a] + P[b]))
                half = 0.5 * gap * (1 + 1e-6)
                rs[a] = _cut(rs[a], d, m + half)
                rs[b] = _cut(rs[b], -d, half - m)
                cut = True
        if not cut:
            return sol, rs
        nxt = _tuple_lp(rs, c0, rho)
        if nxt is None:
            return None, rs
        sol = nxt
    return None, rs


def _packing(pts: FloatArray, dist: float) -> IntArray:
    """A greedy packing: the points, in order, kept when at least ``dist`` from every one kept before."""
    from scipy.spatial import cKDTree

    tree, free, kept = cKDTree(pts), np.ones(len(pts), dtype=bool), []
    for i in range(len(pts)):
        if free[i]:
            kept.append(i)
            free[tree.query_ball_point(pts[i], dist)] = False
    return np.asarray(kept, dtype=np.int64)


def _null_forces(W: FloatArray) -> FloatArray | None:
    """The positive unit-sum balance of ``D + 1`` wrenches of rank ``D`` (rows of ``W``), or None.

    Such wrenches have a one-dimensional null space; it is a closure grip's forces when its vector has one
    sign.
    """
    _, sv, vt = np.linalg.svd(W.T)
    al = vt[-1] * np.sign(vt[-1].sum())
    if len(sv) != W.shape[1] or sv[-1] <= 1e-9 * sv[0] or al.min() <= 0:
        return None
    return np.asarray(al / al.sum(), dtype=np.float64)


VERTEX_POOL = 4000
"""Most sampled points the minimal search's vertex proposals choose among."""


def _vertex_grips(solid: Polygon | Mesh, fmap: IntArray, size: FingerSize, rng: np.random.Generator,
                  c0: FloatArray, rho: float, k: int) -> Any:
    """Minimal-grip proposals: vertices of ``{alpha >= 0 : W^T alpha = 0, sum alpha = 1}`` at random costs.

    ``W`` are the wrenches of points sampled where a finger keeps its clearance and fits
    (:func:`_cleared_samples`), thinned to be two finger radii apart, so every subset is spaced. A vertex
    has at most ``k = D + 1`` positive weights; one with exactly ``k`` is yielded as (the sorted tuple of
    its points' regions, the points in that order, their weights). The caller certifies it. On objects
    with few normal directions (a box) the vertices are degenerate equilibria of fewer points; after 20 of
    those in a row the proposals stop.
    """
    from scipy.optimize import linprog

    P, N, F = _cleared_samples(solid, size)
    if size.radius > 0 and len(P):
        kept = _packing(P, 2 * size.radius)
        P, N, F = P[kept], N[kept], F[kept]
    if len(P) > VERTEX_POOL:
        sub = np.sort(rng.choice(len(P), VERTEX_POOL, replace=False))
        P, N, F = P[sub], N[sub], F[sub]
    if len(P) < k:
        return
    W = wrench(P, N, torque_reference=c0, torque_scale=rho)
    A = np.vstack([W.T, np.ones(len(W))])
    b = np.zeros(len(A))
    b[-1] = 1.0
    fails = 0
    while fails < 20:
        res: Any = linprog(rng.uniform(0.0, 1.0, len(W)), A_eq=A, b_eq=b, bounds=(0, None), method="highs-ds")
        if res.status != 0:
            return  # no equilibrium among the samples at all
        sup = np.flatnonzero(res.x > 1e-12 * res.x.max())
        if len(sup) != k:
            fails += 1
            continue
        # the weights to rounding: the null vector of the k wrenches (the LP's are good to its tolerances)
        al = _null_forces(W[sup])
        if al is None:
            fails += 1
            continue
        cells = np.asarray(fmap)[F[sup]]
        order = np.argsort(cells, kind="stable")
        yield tuple(int(c) for c in cells[order]), P[sup[order]], al[order]


def _minimal(solid: Polygon | Mesh, name: str, closure: Grip, budget: _Budget, seed: int, t0: float,
             size: FingerSize | None = None, unit: float = 1.0) -> Grip:
    size = size or FingerSize()
    regs, fmap, areas = _regions(solid, size)
    S = sharp_edges(solid, size.sharp_angle) if size.clearance > 0 else None
    D = 3 if solid.dimension == 2 else 6
    k = D + 1
    c0, rho = solid.centroid, solid.largest_radius
    start = time.perf_counter()
    seeds = [int(fmap[f]) for f in closure.faces]
    tuples: list[tuple[int, ...]] = []
    seen: set[tuple[int, ...]] = set()
    for comb in itertools.combinations(range(len(seeds)), k):
        tup = tuple(sorted(seeds[j] for j in comb))
        if tup not in seen:
            seen.add(tup)
            tuples.append(tup)
    rng = make_rng(seed)
    if len(tuples) > budget.tuples:
        # the budget covers only part of them: a seeded shuffle spreads it over the closure grip's faces
        # (in lexicographic order the first hundreds share six of their seven faces)
        tuples = [tuples[i] for i in rng.permutation(len(tuples))]
    p = areas / areas.sum()
    best: tuple[float, FloatArray, FloatArray, tuple[int, ...]] | None = None
    tried = 0
    found: dict[tuple[int, ...], tuple[FloatArray, FloatArray]] = {}  # the sampled grip of a vertex tuple

    def candidates() -> Any:
        # the closure grip's face tuples first; when half the budget finds none of them feasible (the closure
        # grip's faces may admit no 7-finger closure with fingertips that fit), random tuples take the rest
        half = budget.tuples // 2
        for n_, tup in enumerate(tuples):
            if best is None and n_ >= half:
                break
            yield tup
        # vertices of the equilibrium LP over points sampled where a finger fits, spaced two radii apart:
        # a basic solution has at most D + 1 positive weights (Caratheodory), and D + 1 spanning wrenches
        # with a positive null combination are a closure grip, so nearly every vertex is a minimal grip
        # (random tuples by area rarely are: random_urdfs 357 needed about 3,000)
        for tup, pts_, al_ in _vertex_grips(solid, fmap, size, rng, c0, rho, k):
            if time.perf_counter() - start > budget.seconds or tried >= budget.tuples:
                return
            if tup not in seen:
                seen.add(tup)
                found[tup] = (pts_, al_)
                yield tup
        misses = 0
        # random tuples by area (with repetition: two fingers may share a face) until the budget or
        # until new tuples stop turning up (small boundaries are exhausted quickly)
        while misses < 2000 and time.perf_counter() - start <= budget.seconds and tried < budget.tuples:
            tup = tuple(sorted(int(x) for x in rng.choice(len(regs), size=k, replace=True, p=p)))
            if tup in seen:
                misses += 1
                continue
            misses = 0
            seen.add(tup)
            yield tup

    def certified(tup: tuple[int, ...], pts: FloatArray) -> float:
        nrm = np.array([regs[j].n for j in tup])
        if size.radius > 0 and min_spacing(pts) < 2 * size.radius:
            return -np.inf
        cl = size.clearance * (1 - 1e-6)
        if S is not None and len(S) and edge_distance(solid, pts, edges=S).min() < cl:
            return -np.inf
        if size.radius > 0 and not fingertip_clear(solid, pts, nrm, size.radius).all():
            return -np.inf
        try:
            r = force_closure(pts, nrm, torque_reference=c0, torque_scale=rho)
        except InvalidInputError:  # two fingers at one point of one face
            return -np.inf
        if not r.closure:
            return -np.inf
        if size.point:
            return float(r.margin)
        # sized fingers are ranked by epsilon: the scale-free margin cannot see a weak direction, and
        # poorly conditioned grips are soft in simulation (spring fingertips yield along it)
        from ..quality import epsilon

        return float(epsilon(pts, nrm, 0.0, torque_reference=c0, torque_scale=rho).value)

    for tup in candidates():
        if time.perf_counter() - start > budget.seconds or tried >= budget.tuples or (
                best is not None and tried >= len(tuples)):
            break
        tried += 1
        rs = [regs[j] for j in tup]
        sol = _tuple_lp(rs, c0, rho)
        if sol is not None and not size.point:
            sol, rs = _spacing_cuts(rs, sol, c0, rho, 2 * size.radius, rng, S, size.clearance,
                                    solid=solid if isinstance(solid, Mesh) and size.radius > 0 else None)
        if sol is None:
            if tup in found:
                pts_, al_ = found[tup]
                m_ = certified(tup, pts_)
                if m_ > -np.inf and (best is None or m_ > best[0]):
                    best = (m_, pts_, al_, tup)
            continue
        margin = certified(tup, sol[1])
        # a symmetric optimum can be rank-deficient (e.g. all normals through the centroid): move to other
        # vertices of {positions : min alpha >= t*/2} along random objectives
        sub = rs
        for j in range(8 if margin == -np.inf else 0):
            # first the deepest positions (away from corners); then the optimum of each region shrunk toward
            # its deepest point by a different random factor, which breaks the symmetry of the vertices
            alt = _tuple_lp(sub, c0, rho, t_fixed=0.5 * sol[0] if j == 0 else None, rng=rng, centre=j == 0)
            if alt is None:
                if j == 0:
                    break  # no deepest positions: nothing to shrink toward
                continue
            if j == 0:
                deep, deep_pts = alt, alt[1]
            sub = [_shrunk(rg, z, lam) for rg, z, lam in zip(rs, deep_pts, rng.uniform(0.2, 0.9, len(rs)),
                                                              strict=True)]
            if j == 0:
                continue
            m2 = certified(tup, alt[1])
            if m2 == -np.inf:
                # a vertex can be rank-deficient as a whole face of vertices is (a box's symmetric optima):
                # a point between it and the deepest positions is feasible too (the LP is linear in the
                # homogeneous (alpha, alpha x)), and off the vertices' degenerate set
                alt = _walk(sub, c0, rho, _blend(alt, deep, 0.5), rng)
                m2 = certified(tup, alt[1])
            if m2 > margin:
                margin, sol = m2, alt
                break
        if margin > -np.inf and (best is None or margin > best[0]):
            best = (margin, sol[1], sol[2], tup)
        if tup in found:
            # the vertex's own points are a grip of this tuple too (the tuple LP may have moved away from it)
            pts_, al_ = found[tup]
            m_ = certified(tup, pts_)
            if m_ > -np.inf and (best is None or m_ > best[0]):
                best = (m_, pts_, al_, tup)
    if best is None:
        sized = ""
        if not size.point:
            r_, c_ = size.radius * unit, size.clearance * unit
            sized = (f" with fingers of radius {r_:.3g} kept {c_:.3g} from "
                     f"the sharp edges; a {k}-finger grip may need contacts on edges or corners (clearance 0 "
                     "allows them, as in the papers' point-finger grips), or use the closure grip")
        raise InfeasibleError(
            f"{name}: no {k}-finger frictionless closure grip found in {tried} face tuples within the "
            f"budget of {budget}{sized} (a {closure.fingers}-finger closure grip exists, margin "
            f"{closure.margin:.3g}); raise --evaluations"
        )
    _, pts, al, tup = best
    nrm = np.array([regs[j].n for j in tup])
    faces = np.array([regs[j].face for j in tup])
    # the forces to rounding (the LPs' weights are good to their tolerances)
    null = _null_forces(wrench(pts, nrm, torque_reference=c0, torque_scale=rho))
    if null is not None:
        al = null
    g = _certify("minimal", name, pts, nrm, al / al.sum(), faces, c0, rho, tried, t0, solid, size)
    if not g.closure:
        raise InfeasibleError(
            f"{name}: the best {k}-finger candidate fails its own certificate (margin {g.margin:.3g}); "
            "no minimal grip is returned"
        )
    return g
