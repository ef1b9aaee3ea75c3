r"""Grip synthesis on polygons and polyhedra (Mishra, Schwartz, Sharir 1987; THEORY.md section 5).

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
from the closure grip's faces (``C(2D, D+1)`` tuples), then at random by area, within a time budget.

Every grip is certified by :func:`polydactyl.force_closure` on its contacts (frictionless): equilibrium
residual, closure margin and certificate are reported. Exceptional objects (disc, sphere, cylinder and
other surfaces of revolution) admit no closure grip, and the answer says so.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .._typing import FloatArray, IntArray
from ..closure import ClosureResult, force_closure
from ..convex import caratheodory, steinitz
from ..errors import DegenerateGeometryError, InfeasibleError, InvalidInputError, SolverError
from ..objects.mesh import Mesh
from ..objects.polygon import Polygon
from ..objects.smooth import Curve, Surface
from ..wrench import wrench
from ._fused import mesh_rows, mesh_stream

__all__ = ["Grip", "boundary_wrenches", "grip"]

Kind = Literal["equilibrium", "closure", "minimal"]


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
                {"point": p.tolist(), "normal": n.tolist(), "force": float(f), "face": int(i)}
                for p, n, f, i in zip(self.points, self.normals, self.forces, self.faces, strict=True)
            ],
            "fingers": self.fingers,
            "equilibrium": bool(self.equilibrium),
            "force_closure": bool(self.closure),
            "margin": float(self.margin) if np.isfinite(self.margin) else None,
            "residual": float(self.residual),
            "conditioning": float(self.conditioning),
            "certificate": self.certificate.to_dict()["certificate"],
            "candidates": int(self.candidates),
            "seconds": float(self.seconds),
        }


def _as_solid(obj: Any) -> tuple[Polygon | Mesh, str, str, bool | None]:
    """Polygons and meshes as they are; smooth shapes through their polygon / mesh approximations."""
    from ..objects import load

    if isinstance(obj, str):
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
        pts = np.concatenate([v + 0.25 * e, v + 0.75 * e])
        nrm = np.concatenate([solid.inward_normals, solid.inward_normals])
        w = np.concatenate([solid.edge_lengths, solid.edge_lengths]) / 2
        faces = np.concatenate([np.arange(solid.n), np.arange(solid.n)])
        rel = (pts - c0) / rho
        tau = rel[:, 0] * nrm[:, 1] - rel[:, 1] * nrm[:, 0]
        W = np.concatenate([nrm, tau[:, None]], axis=1)
        return pts, nrm, W, w, faces
    tri = solid._tri
    cen = tri.mean(axis=1)
    pts = (0.5 * (cen[:, None, :] + tri)).reshape(-1, 3)
    m = len(solid.faces)
    nrm = np.repeat(solid.inward_normals, 3, axis=0)
    w = np.repeat(solid.face_areas / 3.0, 3)
    faces = np.repeat(np.arange(m), 3)
    W = np.empty((3 * m, 6))
    W[:, :3] = nrm
    W[:, 3:] = np.cross((pts - c0) / rho, nrm)
    return pts, nrm, W, w, faces


def _certify(kind: str, name: str, pts: FloatArray, nrm: FloatArray, forces: FloatArray, faces: IntArray,
             c0: FloatArray, rho: float, candidates: int, t0: float, solid: Any = None) -> Grip:
    cert = force_closure(pts, nrm, torque_reference=c0, torque_scale=rho)
    w = wrench(pts, nrm, torque_reference=c0, torque_scale=rho)
    residual = float(np.linalg.norm(forces @ w))
    sv = np.linalg.svd(w, compute_uv=False)
    D = w.shape[1]
    cond = float(sv[-1] / sv[0]) if len(sv) == D and sv[0] > 0 else 0.0
    return Grip(kind, name, pts, nrm, forces, faces, bool(cert.equilibrium), bool(cert.closure),
                float(cert.margin), residual, cert, c0, rho, candidates, time.perf_counter() - t0, solid,
                cond)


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
        raise InfeasibleError(
            f"{name}: its boundary wrenches span only {int(np.sum(sv > 1e-9 * sv[0]))} of {W.shape[1]} "
            "dimensions, so no frictionless force-closure grip exists (an exceptional object)"
        )


def _exceptional_reason(name: str, dim: int) -> str:
    what = ("every inward normal meets the centre, so no torque about it can be resisted" if dim == 2 else
            "it is a surface of revolution: every inward normal meets the axis, so no torque about the axis "
            "can be resisted")
    return f"{name} is exceptional: {what}; no frictionless force-closure grip exists (THEORY.md section 5)"


def grip(
    obj: Any,
    kind: Kind = "closure",
    *,
    budget: float = 10.0,
    seed: int = 0,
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
    budget : float
        Seconds the minimal search may spend on face tuples.
    seed : int
        Seed of the random face tuples of the minimal search.

    Returns
    -------
    Grip

    Raises
    ------
    InfeasibleError
        Exceptional objects (no closure grip exists), or no minimal grip found within the budget.
    DegenerateGeometryError
        A boundary whose weighted wrenches do not balance (not closed or not consistently oriented).
    SolverError
        When even the reference reduction yields a grip that fails its own certificate (never returned).
    """
    if kind not in ("equilibrium", "closure", "minimal"):
        raise InvalidInputError(f"kind must be 'equilibrium', 'closure' or 'minimal', got {kind!r}")
    solid, name, original, analytic = _as_solid(obj)
    t0 = time.perf_counter()
    if isinstance(solid, Mesh):
        if kind != "equilibrium" and analytic:
            raise InfeasibleError(_exceptional_reason(original, 3))
        fast = _mesh_fast(solid, name, "closure" if kind == "minimal" else kind)
        g = _certify(fast[0], name, *fast[1:5], solid.centroid, solid.largest_radius, fast[5], t0, solid)
        if (g.equilibrium if kind == "equilibrium" else g.closure):
            return g if kind != "minimal" else _minimal(solid, name, g, budget, seed, t0)
        # the fused reduction's answer failed its certificate: redo it the slow, robust way below
    elif kind != "equilibrium" and analytic:
        raise InfeasibleError(_exceptional_reason(original, solid.dimension))
    return _grip_reference(solid, name, kind, budget, seed, t0)


def _grip_reference(
    solid: Polygon | Mesh, name: str, kind: str, budget: float, seed: int, t0: float
) -> Grip:
    """MSS grips on the materialised wrench set (polygons always; meshes when the fused path fails)."""
    pts, nrm, W, w, faces = boundary_wrenches(solid)
    c0, rho = solid.centroid, solid.largest_radius
    _check_balance(float(np.linalg.norm(w @ W) / w.sum()), name)
    if kind != "equilibrium":
        _check_full_rank(W[:: max(1, len(W) // 20000)], name)
    mode = "equilibrium" if kind == "equilibrium" else "closure"
    reduce = caratheodory if mode == "equilibrium" else steinitz
    g: Grip | None = None
    # the fast reduction first; the seeds' pivot reduction (slow, robust) if its grip fails the certificate
    for method in ("fast", "pivot") if len(W) <= 200_000 else ("fast",):
        try:
            red = reduce(W, w, method=method)
        except DegenerateGeometryError:
            continue
        i = red.indices
        g = _certify(mode, name, pts[i], nrm[i], red.weights, faces[i], c0, rho, len(W), t0, solid)
        if g.equilibrium if mode == "equilibrium" else g.closure:
            break
    if g is None or not (g.equilibrium if mode == "equilibrium" else g.closure):
        margin = "" if g is None else f" (margin {g.margin:.3g})"
        raise SolverError(f"{name}: the {mode} grip failed its own certificate{margin}; not returned")
    if kind != "minimal":
        return g
    return _minimal(solid, name, g, budget, seed, t0)


def _mesh_fast(
    solid: Mesh, name: str, kind: str
) -> tuple[str, FloatArray, FloatArray, FloatArray, IntArray, int]:
    """MSS grips on a mesh with the fused streaming reductions (no 3N x 6 matrix is built)."""
    V = np.ascontiguousarray(solid.vertices, dtype=np.float64)
    F = np.ascontiguousarray(solid.faces, dtype=np.int64)
    c0 = np.ascontiguousarray(solid.centroid, dtype=np.float64)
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
        return "equilibrium", P[keep], Nn[keep], w / w.sum(), basis[keep] // 3, N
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
    return "closure", P, Nn, wu / wu.sum(), uniq // 3, N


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


def _regions(solid: Polygon | Mesh) -> tuple[list[_Region], IntArray, FloatArray]:
    """One region per face / edge index, the map from mesh faces to regions, and region areas."""
    if isinstance(solid, Polygon):
        regs = []
        for i in range(solid.n):
            L = float(solid.edge_lengths[i])
            d = solid.edge_vectors[i] / L
            # u in [eps, L - eps]
            A = np.array([[-1.0], [1.0]])
            h = np.array([-1e-6 * L, L * (1 - 1e-6)])
            regs.append(_Region(i, solid.vertices[i], d, None, solid.inward_normals[i], A, h))
        return regs, np.arange(solid.n), solid.edge_lengths.copy()
    regs = []
    fmap = np.empty(len(solid.faces), dtype=np.int64)
    areas = []
    for fc in solid.facets:
        q = fc.polygon.vertices
        if fc.polygon.is_convex and not fc.holes:
            poly = q
        else:
            poly = None
        if poly is None:
            # non-convex facet: one region per triangle
            for fi in fc.faces:
                tri = fc.to_uv(solid.vertices[solid.faces[fi]])
                if _signed_area(tri) < 0:
                    tri = tri[::-1]
                regs.append(_make_region(int(fi), fc, tri))
                fmap[fi] = len(regs) - 1
                areas.append(float(solid.face_areas[fi]))
        else:
            regs.append(_make_region(int(fc.faces[0]), fc, poly))
            fmap[fc.faces] = len(regs) - 1
            areas.append(fc.area)
    return regs, fmap, np.array(areas)


def _signed_area(q: FloatArray) -> float:
    return 0.5 * float(np.sum(q[:, 0] * np.roll(q[:, 1], -1) - np.roll(q[:, 0], -1) * q[:, 1]))


def _make_region(face: int, fc: Any, poly: FloatArray) -> _Region:
    e = np.roll(poly, -1, axis=0) - poly
    # interior on the left of each CCW edge: cross(e, q - p) >= delta  <=>  (e_y, -e_x) . q <= ...
    nrm_out = np.stack([e[:, 1], -e[:, 0]], axis=1)
    nrm_out /= np.linalg.norm(nrm_out, axis=1, keepdims=True)
    size = float(np.ptp(poly, axis=0).max())
    h = np.einsum("ij,ij->i", nrm_out, poly) - 1e-6 * size
    return _Region(face, fc.origin, fc.a, fc.b, fc.inward_normal, nrm_out, h)


def _tuple_lp(
    regs: list[_Region], c0: FloatArray, rho: float, t_fixed: float | None = None,
    rng: np.random.Generator | None = None,
) -> tuple[float, FloatArray, FloatArray] | None:
    """Maximise min alpha over positions in the regions: (t, points, alphas) or None if infeasible.

    With ``t_fixed``, ``t`` is held there and a random objective on the positions picks another vertex of
    the feasible set (to leave a rank-deficient, symmetric optimum).
    """
    from scipy.optimize import linprog

    k = len(regs)
    planar = regs[0].b is None
    per = 2 if planar else 3
    D = 3 if planar else 6
    nv = k * per + 1
    A_eq = np.zeros((D + 1, nv))
    rows_ub: list[FloatArray] = []
    b_ub: list[float] = []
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
            A_eq[3:6, base] = np.cross(rel, rg.n)
            A_eq[3:6, base + 1] = np.cross(rg.a, rg.n) / rho
            A_eq[3:6, base + 2] = np.cross(rg.b, rg.n) / rho
        A_eq[D, base] = 1.0
        # region: A (beta, gamma) - h alpha <= 0
        for r in range(len(rg.h)):
            row = np.zeros(nv)
            row[base + 1: base + per] = rg.A[r]
            row[base] = -rg.h[r]
            rows_ub.append(row)
            b_ub.append(0.0)
        row = np.zeros(nv)
        row[-1] = 1.0
        row[base] = -1.0
        rows_ub.append(row)
        b_ub.append(0.0)
    b_eq = np.zeros(D + 1)
    b_eq[D] = 1.0
    c = np.zeros(nv)
    bounds: list[tuple[float | None, float | None]] = []
    for _ in regs:
        bounds += [(0, None)] + [(None, None)] * (per - 1)
    if t_fixed is None or rng is None:
        c[-1] = -1.0
        bounds.append((None, None))
    else:
        c[:-1] = rng.normal(size=nv - 1)
        bounds.append((t_fixed, t_fixed))
    res = linprog(c, A_ub=np.array(rows_ub), b_ub=np.array(b_ub), A_eq=A_eq, b_eq=b_eq, bounds=bounds,
                  method="highs")
    if res.status != 0:
        return None
    x = np.asarray(res.x)
    t = float(x[-1])
    if t <= 1e-9:
        return None
    pts = []
    al = []
    for i, rg in enumerate(regs):
        base = i * per
        a = x[base]
        u = x[base + 1] / a
        if planar:
            pts.append(rg.o + u * rg.a)
        elif rg.b is not None:
            pts.append(rg.o + u * rg.a + (x[base + 2] / a) * rg.b)
        al.append(a)
    return t, np.array(pts), np.array(al)


def _minimal(solid: Polygon | Mesh, name: str, closure: Grip, budget: float, seed: int, t0: float) -> Grip:
    regs, fmap, areas = _regions(solid)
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
    rng = np.random.default_rng(seed)
    p = areas / areas.sum()
    best: tuple[float, FloatArray, FloatArray, tuple[int, ...]] | None = None
    tried = 0

    def candidates() -> Any:
        yield from tuples
        misses = 0
        # random tuples by area (with repetition: two fingers may share a face) until the budget or
        # until new tuples stop turning up (small boundaries are exhausted quickly)
        while misses < 2000 and time.perf_counter() - start <= budget:
            tup = tuple(sorted(int(x) for x in rng.choice(len(regs), size=k, replace=True, p=p)))
            if tup in seen:
                misses += 1
                continue
            misses = 0
            seen.add(tup)
            yield tup

    def certified(tup: tuple[int, ...], pts: FloatArray) -> float:
        nrm = np.array([regs[j].n for j in tup])
        try:
            r = force_closure(pts, nrm, torque_reference=c0, torque_scale=rho)
        except InvalidInputError:  # two fingers at one point of one face
            return -np.inf
        return float(r.margin) if r.closure else -np.inf

    for tup in candidates():
        if time.perf_counter() - start > budget or (best is not None and tried >= len(tuples)):
            break
        tried += 1
        rs = [regs[j] for j in tup]
        sol = _tuple_lp(rs, c0, rho)
        if sol is None:
            continue
        margin = certified(tup, sol[1])
        # a symmetric optimum can be rank-deficient (e.g. all normals through the centroid): move to other
        # vertices of {positions : min alpha >= t*/2} along random objectives
        for _ in range(6 if margin == -np.inf else 0):
            alt = _tuple_lp(rs, c0, rho, t_fixed=0.5 * sol[0], rng=rng)
            if alt is None:
                break
            m2 = certified(tup, alt[1])
            if m2 > margin:
                margin, sol = m2, alt
                break
        if margin > -np.inf and (best is None or margin > best[0]):
            best = (margin, sol[1], sol[2], tup)
    if best is None:
        raise InfeasibleError(
            f"{name}: no {k}-finger frictionless closure grip found in {tried} face tuples within the "
            f"{budget:g} s budget (a {closure.fingers}-finger closure grip exists, margin "
            f"{closure.margin:.3g}); raise --budget"
        )
    _, pts, al, tup = best
    nrm = np.array([regs[j].n for j in tup])
    faces = np.array([regs[j].face for j in tup])
    g = _certify("minimal", name, pts, nrm, al / al.sum(), faces, c0, rho, tried, t0, solid)
    if not g.closure:
        raise InfeasibleError(
            f"{name}: the best {k}-finger candidate fails its own certificate (margin {g.margin:.3g}); "
            "no minimal grip is returned"
        )
    return g
