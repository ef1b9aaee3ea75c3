r"""Equilibrium (positive grip) and force-closure decisions, with margins and certificates.

Both decisions solve one problem (docs/theory.md, section 2):

.. math::

    t^* = \max t \quad\text{s.t.}\quad \sum_i \alpha_i w_i = 0,\quad \sum_i \alpha_i = 1,\quad
    \alpha_i \ge t

over the primitive wrenches ``w_i`` (cone edges; exact cones: see :mod:`polydactyl._socp`).

* **Equilibrium** (Mishra's positive grip, ``0 in conv W``): ``t* >= 0``.
* **Force closure** (``pos W = R^D``, ``0 in int conv W``): ``t* > 0`` and ``rank W = D``.

The *margin* is ``N t*`` (``N`` primitive wrenches; exact cones: ``k t*`` over ``k`` contacts). It is
scale-free: invariant under rigid motions, uniform scaling, the torque reference and the torque scale (all act
on wrench space as invertible linear maps, under which the constraint ``W^T alpha = 0`` does not change), and
under permutation of the contacts. ``margin = 1`` means the uniform combination balances; ``margin <= 0``
means some primitive wrench cannot be used with a positive weight. Margins within ``tolerances.boundary`` of
zero are reported as ``boundary``: 0 lies on the boundary of ``conv W`` up to the tolerance, where rounding
could flip a yes/no answer (rank-deficient wrench sets, e.g. the disc, are on the boundary by construction).

Certificates:

* closure: the strictly positive combination ``alpha`` (``combination``);
* no closure: a unit wrench direction ``c`` (``direction``) with ``c . w_i >= 0`` for every primitive wrench
  (up to ``-t*`` inside the boundary band): the contacts cannot produce ``-c``, so an external wrench ``c``
  on the object cannot be resisted. For a rank-deficient set, ``c . w_i = 0`` for all ``i``;
* no equilibrium: ``c`` with ``c . w_i > 0`` for all ``i`` (strict separation of 0 from ``conv W``).

Solvers: ``method="simplex"`` (default for linear cones) is our batched dense simplex in numba
(:mod:`polydactyl._simplex`), ``"highs"`` is the same LP through ``scipy.optimize.linprog`` (reference,
per grasp), ``"socp"`` (default for exact 3D friction cones) is a second-order-cone program in Clarabel.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np

from ._simplex import STATUS_FAILED, STATUS_INFEASIBLE, STATUS_OPTIMAL, combination_forces, margin_lp_batch
from ._socp import socp_margin
from ._tol import DEFAULT_TOLERANCES, Tolerances
from ._typing import ArrayLike, BoolArray, FloatArray, IntArray
from .contact import ConeModel, ContactArrays, ContactModel, as_contact_arrays, parse_cone
from .contact import tangent_basis as _tangent_basis
from .errors import InvalidInputError, SolverError
from .wrench import PrimitiveWrenches, contact_wrench_bases, default_torque_frame, primitive_wrenches

__all__ = ["ClosureResult", "EquilibriumResult", "equilibrium", "force_closure"]

Method = Literal["auto", "simplex", "highs", "socp"]


@dataclass(frozen=True)
class _Solution:
    """Everything one solve produces, batched (internal)."""

    t: FloatArray  # (B,)
    margin: FloatArray  # (B,)
    combination: FloatArray  # (B, N) edge weights, or (B, k) normal forces for SOCP
    direction: FloatArray  # (B, D) unit dual direction (NaN-free)
    rank: IntArray  # (B,)
    forces: FloatArray  # (B, k) frictionless, else (B, k, d)
    torsion_moments: FloatArray | None  # (B, k) soft contacts
    wrenches: FloatArray | None  # (B, N, D) primitive wrenches (None for exact 3D cones)
    residual: FloatArray  # (B,) |net wrench of `forces`|
    torque_reference: FloatArray
    torque_scale: FloatArray
    cone: str
    model: ContactModel
    mu: FloatArray
    dimension: int
    method: str
    batched: bool
    tolerances: Tolerances
    # verdicts settled without a margin (margin=False on exact 3D cones): (B,) bool, None elsewhere
    settled: BoolArray | None = None
    closure_known: BoolArray | None = None
    equilibrium_known: BoolArray | None = None
    boundary_known: BoolArray | None = None


def _solve(
    points: ArrayLike,
    normals: ArrayLike,
    mu: ArrayLike,
    *,
    cone: str | ConeModel,
    model: ContactModel | None,
    torsion: ArrayLike,
    torque_reference: ArrayLike | None,
    torque_scale: ArrayLike | None,
    method: Method,
    normalize: bool,
    tolerances: Tolerances,
    want_margin: bool = True,
) -> _Solution:
    if not isinstance(tolerances, Tolerances):
        raise InvalidInputError("tolerances must be a polydactyl.Tolerances instance")
    if not isinstance(want_margin, (bool, np.bool_)):
        raise InvalidInputError(f"margin must be True or False, got {want_margin!r}")
    arr = as_contact_arrays(
        points, normals, mu, model=model, torsion=torsion, normalize=normalize, tolerances=tolerances
    )
    cone_m = parse_cone(cone)
    d = arr.dimension
    exact3d = d == 3 and arr.model != "frictionless" and cone_m.kind == "exact"
    if method not in ("auto", "simplex", "highs", "socp"):
        raise InvalidInputError(
            f"method must be 'auto', 'simplex', 'highs' or 'socp', got {method!r}"
        )
    if method == "auto":
        method = "socp" if exact3d else "simplex"
    if exact3d and method != "socp":
        raise InvalidInputError(
            f"method={method!r} solves linear cones; exact 3D friction cones need method='socp' "
            "(or use cone='pyramid:M')"
        )
    if method == "socp" and not exact3d:
        raise InvalidInputError(
            "method='socp' is for exact 3D friction cones; this problem is linear "
            "(frictionless, 2D or a pyramid): use method='simplex' or 'highs'"
        )
    if exact3d:
        if not want_margin and arr.model == "hard":
            return _solve_sandwich(arr, cone_m, torque_reference, torque_scale, tolerances)
        return _solve_socp(arr, cone_m, torque_reference, torque_scale, tolerances)
    return _solve_lp(arr, cone_m, torque_reference, torque_scale, method, tolerances)


def _unit_rows(c: FloatArray) -> FloatArray:
    nrm = np.linalg.norm(c, axis=-1, keepdims=True)
    return np.where(nrm > 0, c / np.where(nrm > 0, nrm, 1.0), 0.0)


def _scaled_columns(W: FloatArray, rank_tol: float) -> tuple[FloatArray, FloatArray]:
    """Columns scaled to unit norm; columns that are zero up to rounding set to exactly zero."""
    s = np.linalg.norm(W, axis=0)
    zero = s <= rank_tol * s.max()
    scale = np.where(zero, 1.0, s)
    Ws = W / scale
    Ws[:, zero] = 0.0
    return Ws, scale


def _null_directions(W: FloatArray, rank_tol: float) -> FloatArray:
    """Return unit c with W c = 0 for rank-deficient wrench sets (one grasp at a time; rare)."""
    out = np.zeros((W.shape[0], W.shape[2]))
    for b in range(W.shape[0]):
        Ws, scale = _scaled_columns(W[b], rank_tol)
        _, _, vt = np.linalg.svd(Ws, full_matrices=True)
        c = vt[-1] / scale
        out[b] = c / np.linalg.norm(c)
    return out


def _solve_lp(
    arr: ContactArrays,
    cone_m: ConeModel,
    torque_reference: ArrayLike | None,
    torque_scale: ArrayLike | None,
    method: str,
    tol: Tolerances,
    pw: PrimitiveWrenches | None = None,
) -> _Solution:
    if pw is None:
        pw = primitive_wrenches(arr, cone_m, torque_reference=torque_reference, torque_scale=torque_scale)
    W = np.ascontiguousarray(pw.wrenches)
    B, N, D = W.shape
    if method == "simplex":
        t, alpha, cert, rank, status = margin_lp_batch(
            W, tol.rank, tol.pivot, tol.optimality, tol.feasibility
        )
        # every solution passed its a posteriori check in the kernel; anything doubtful goes to HiGHS
        for g in np.flatnonzero(status == STATUS_FAILED).tolist():
            try:
                t[g], alpha[g], cert[g], rank[g], status[g] = _highs_one(W[g], tol)
            except SolverError:
                # Both solvers fail when some wrench directions are barely above the rank tolerance (e.g.
                # mu ~ 1e-9 pyramids): whitening then amplifies rounding. Retry with those directions
                # treated as absent (relative rank tolerance 1e-6).
                t2, a2, c2, r2, s2 = margin_lp_batch(
                    np.ascontiguousarray(W[g : g + 1]), max(tol.rank, 1e-6), tol.pivot, tol.optimality,
                    tol.feasibility,
                )
                if s2[0] != STATUS_FAILED:
                    t[g], alpha[g], cert[g], rank[g], status[g] = t2[0], a2[0], c2[0], r2[0], s2[0]
                elif not arr.batched:
                    raise
                else:
                    # one numerically hopeless grasp must not sink a batch: report it on the boundary
                    # (margin 0, closure False) with no certificate
                    t[g], alpha[g], cert[g], status[g] = 0.0, np.nan, 0.0, STATUS_FAILED
    else:
        t = np.empty(B)
        alpha = np.empty((B, N))
        cert = np.empty((B, D))
        rank = np.empty(B, dtype=np.int64)
        status = np.empty(B, dtype=np.int64)
        for b in range(B):
            t[b], alpha[b], cert[b], rank[b], status[b] = _highs_one(W[b], tol)
    deficient = np.flatnonzero(rank < D)
    if deficient.size:
        # a null direction of the wrench set is the natural certificate: c . w_i = 0 for all i
        nulls = _null_directions(W[deficient], tol.rank)
        feasible = status[deficient] != STATUS_INFEASIBLE
        cert[deficient[feasible]] = nulls[feasible]
    direction = _unit_rows(cert)
    margin = N * t
    # forces from the combination (clipped into the cones inside the boundary band)
    k = arr.count
    weights, vec_forces, residual = combination_forces(
        np.ascontiguousarray(alpha), t, W, np.ascontiguousarray(pw.edge_forces), k
    )
    forces = weights if arr.model == "frictionless" else vec_forces
    tors = None
    if arr.model == "soft":
        a = np.where(np.isfinite(alpha), alpha, 0.0)
        a = np.clip(a, 0.0, None)
        tot = a.sum(axis=1, keepdims=True)
        a = np.where(tot > 0, a / np.where(tot > 0, tot, 1.0), 0.0)
        tors = np.einsum("bkm,bkm->bk", a.reshape(B, k, N // k), pw.edge_torsion.reshape(B, k, N // k))
    return _Solution(
        t=t,
        margin=margin,
        combination=alpha,
        direction=direction,
        rank=rank,
        forces=forces,
        torsion_moments=tors,
        wrenches=W,
        residual=residual,
        torque_reference=pw.torque_reference,
        torque_scale=pw.torque_scale,
        cone="frictionless" if arr.model == "frictionless" else (
            "exact" if arr.dimension == 2 else cone_m.describe()
        ),
        model=arr.model,
        mu=arr.mu,
        dimension=arr.dimension,
        method=method,
        batched=arr.batched,
        tolerances=tol,
    )


def _highs_one(W: FloatArray, tol: Tolerances) -> tuple[float, FloatArray, FloatArray, int, int]:
    """Solve the reference LP through scipy's HiGHS: (t, alpha, c, rank, status)."""
    from scipy.optimize import linprog

    N, D = W.shape
    Ws, scale = _scaled_columns(W, tol.rank)
    sv = np.linalg.svd(Ws, compute_uv=False)
    rank = int(np.sum(sv > tol.rank * max(sv[0], 1e-300)))
    # max t over alpha_i = t + s_i, s >= 0: only the D + 1 equality rows (sum alpha = 1, W^T alpha = 0),
    # memory and work linear in N (the form alpha_i >= t as N inequality rows over a dense -I is N^2
    # numbers, 80 GB at N = 1e5, and slow in HiGHS even when sparse). The equality rows are the same
    # linear functionals in both forms, so their duals are the same certificate.
    c = np.zeros(N + 1)
    c[-1] = -1.0
    A_eq = np.empty((D + 1, N + 1))
    A_eq[:D, :N] = Ws.T
    A_eq[:D, N] = Ws.sum(axis=0)
    A_eq[D, :N] = 1.0
    A_eq[D, N] = N
    b_eq = np.zeros(D + 1)
    b_eq[D] = 1.0
    res = linprog(
        c, A_eq=A_eq, b_eq=b_eq, bounds=[(0, None)] * N + [(None, None)], method="highs",
    )
    if res.status == 0:
        y = -np.asarray(res.eqlin.marginals)[:D]
        x = np.asarray(res.x)
        return -float(res.fun), x[:N] + x[N], y / scale, rank, STATUS_OPTIMAL  # type: ignore[arg-type]
    if res.status == 2:
        # 0 not in the affine hull: find c with c . w_i >= 1 for all i
        sep = linprog(
            np.zeros(D), A_ub=-Ws, b_ub=-np.ones(N), bounds=[(None, None)] * D, method="highs"
        )
        cvec = np.asarray(sep.x) / scale if sep.status == 0 else np.zeros(D)
        return -np.inf, np.full(N, np.nan), cvec, rank, STATUS_INFEASIBLE
    raise SolverError(f"HiGHS failed on the closure LP: {res.message}", solver_status=str(res.status))


def _solve_socp(
    arr: ContactArrays,
    cone_m: ConeModel,
    torque_reference: ArrayLike | None,
    torque_scale: ArrayLike | None,
    tol: Tolerances,
) -> _Solution:
    ref, rho = default_torque_frame(arr.points, torque_reference, torque_scale)
    G = contact_wrench_bases(arr, ref, rho)  # (B, k, 6, r)
    B, k, D, r = G.shape
    soft = arr.model == "soft"
    t = np.empty(B)
    local = np.empty((B, k, r))
    cert = np.empty((B, D))
    rank = np.empty(B, dtype=np.int64)
    status = np.empty(B, dtype=np.int64)
    for b in range(B):
        status[b], t[b], local[b], cert[b], rank[b] = socp_margin(
            G[b], arr.mu[b], arr.torsion[b], soft, tol.rank
        )
    for b in np.flatnonzero((rank < D) & (status != STATUS_INFEASIBLE)).tolist():
        allowed = np.ones((k, r), dtype=bool)
        allowed[:, 1:3] = (arr.mu[b] > 0)[:, None]
        if soft:
            allowed[:, 3] = arr.torsion[b] > 0
        M = G[b].transpose(1, 0, 2).reshape(D, k * r)[:, allowed.ravel()]
        u, _, _ = np.linalg.svd(M, full_matrices=True)
        cert[b] = u[:, -1]
    loc = np.where(np.isfinite(local), local, 0.0)
    loc[..., 0] = np.clip(loc[..., 0], 0.0, None)
    t1, t2 = _tangent_basis(arr.normals)
    forces = loc[..., 0:1] * arr.normals + loc[..., 1:2] * t1 + loc[..., 2:3] * t2
    tors = loc[..., 3] if soft else None
    net = np.einsum("bkdr,bkr->bd", G, loc)
    residual = np.where(np.isfinite(t), np.linalg.norm(net, axis=1), np.inf)
    return _Solution(
        t=t,
        margin=k * t,
        combination=local[..., 0],
        direction=_unit_rows(cert),
        rank=rank,
        forces=forces,
        torsion_moments=tors,
        wrenches=None,
        residual=residual,
        torque_reference=ref,
        torque_scale=rho,
        cone=cone_m.describe(),
        model=arr.model,
        mu=arr.mu,
        dimension=arr.dimension,
        method="socp",
        batched=arr.batched,
        tolerances=tol,
    )


#: edge counts of the pyramid pairs tried, in order, before the SOCP (margin=False on exact 3D cones)
SANDWICH_EDGES = (8, 32)


def _solve_sandwich(
    arr: ContactArrays,
    cone_m: ConeModel,
    torque_reference: ArrayLike | None,
    torque_scale: ArrayLike | None,
    tol: Tolerances,
) -> _Solution:
    """Exact-cone verdicts from pyramids where they settle them, the SOCP only for the rest.

    With ``M``-sided pyramids inscribed in and circumscribed about the exact cones, every margin is
    bracketed: ``margin(inscribed) <= margin(exact) <= margin(circumscribed)`` (the theory page: an
    inscribed combination with ``alpha_e >= t`` is an exact-cone solution with ``t_exact >= M t``; an exact
    solution splits into circumscribed edges with ``alpha_e >= t_exact / M``; ``N = k M``). So a grasp is
    settled, with its exact verdicts, when

    * ``margin(inscribed) > tol`` (interior margin, full rank): closure and equilibrium;
    * ``margin(circumscribed) < -tol``: neither;
    * both margins within ``tol`` of 0: equilibrium on the boundary, no closure;

    and the certificate is that pyramid's (its forces lie in the exact cones; its direction ``c`` has
    ``c . w >= 0`` over the circumscribed, hence the exact, cones). Grasps left between the two go to the
    next pyramid pair (:data:`SANDWICH_EDGES`), then to the SOCP, which also gives their margin; settled
    grasps report margin NaN.
    """
    B = arr.points.shape[0]
    settled = np.zeros(B, dtype=bool)
    closure = np.zeros(B, dtype=bool)
    eq = np.zeros(B, dtype=bool)
    boundary = np.zeros(B, dtype=bool)
    band = tol.boundary
    D = 6
    parts: list[tuple[IntArray, _Solution]] = []
    ref_all, rho_all = default_torque_frame(arr.points, torque_reference, torque_scale)
    todo = np.arange(B)
    for m in SANDWICH_EDGES:
        if not todo.size:
            break
        sub = _subset(arr, todo)
        ref, rho = ref_all[todo], rho_all[todo]
        ins = _solve_lp(sub, ConeModel("pyramid", m, "inscribed"), ref, rho, "simplex", tol)
        cir = _solve_lp(sub, ConeModel("pyramid", m, "circumscribed"), ref, rho, "simplex", tol)
        yes = (ins.rank == D) & (ins.margin > band)
        no = cir.margin < -band
        # both margins in the band: so is the exact one (boundary; equilibrium, no closure)
        mid = ~yes & ~no & (ins.margin >= -band) & (cir.margin <= band)
        done = yes | no | mid
        settled[todo[done]] = True
        closure[todo[yes]] = True
        eq[todo[yes | mid]] = True
        boundary[todo[mid]] = True
        if yes.any():
            parts.append((todo[yes], _take(ins, yes)))
        if no.any():
            parts.append((todo[no], _take(cir, no)))
        if mid.any():  # balancing forces from the inscribed pyramids, the direction from the circumscribed
            parts.append((todo[mid], replace(_take(ins, mid), direction=cir.direction[mid])))
        todo = todo[~done]
    if todo.size:
        parts.append((todo, _solve_socp(_subset(arr, todo), cone_m, ref_all[todo], rho_all[todo], tol)))
    k = arr.count
    margin = np.full(B, np.nan)
    t = np.full(B, np.nan)
    combination = np.empty((B, k))
    direction = np.empty((B, D))
    rank = np.empty(B, dtype=np.int64)
    forces = np.empty((B, k, 3))
    residual = np.empty(B)
    tref = np.empty((B, 3))
    tscale = np.empty(B)
    for idx, sol in parts:
        if sol.method == "socp":
            margin[idx] = sol.margin
            t[idx] = sol.t
            combination[idx] = sol.combination
        else:  # the normal force of each contact (every pyramid edge has normal part 1)
            combination[idx] = np.einsum("bkd,bkd->bk", sol.forces, arr.normals[idx])
        direction[idx] = sol.direction
        rank[idx] = sol.rank
        forces[idx] = sol.forces
        residual[idx] = sol.residual
        tref[idx] = sol.torque_reference
        tscale[idx] = sol.torque_scale
    return _Solution(
        t=t, margin=margin, combination=combination, direction=direction, rank=rank, forces=forces,
        torsion_moments=None, wrenches=None, residual=residual, torque_reference=tref, torque_scale=tscale,
        cone=cone_m.describe(), model=arr.model, mu=arr.mu, dimension=arr.dimension,
        method="pyramids+socp", batched=arr.batched, tolerances=tol,
        settled=settled, closure_known=closure, equilibrium_known=eq, boundary_known=boundary,
    )


def _subset(arr: ContactArrays, idx: IntArray) -> ContactArrays:
    return ContactArrays(
        arr.points[idx], arr.normals[idx], arr.mu[idx], arr.torsion[idx], arr.model, True
    )


def _take(sol: _Solution, mask: BoolArray) -> _Solution:
    """The LP solution's per-grasp fields that the sandwich uses, restricted to ``mask``."""
    return replace(
        sol, direction=sol.direction[mask], rank=sol.rank[mask], forces=sol.forces[mask],
        residual=sol.residual[mask], torque_reference=sol.torque_reference[mask],
        torque_scale=sol.torque_scale[mask],
    )


def _view(a: Any, batched: bool) -> Any:
    if a is None or batched:
        return a
    v = a[0]
    if isinstance(v, np.generic):
        return v.item()
    return v


@dataclass(frozen=True)
class _ResultBase(ABC):
    margin: Any
    equilibrium_margin: Any
    boundary: Any
    rank: Any
    combination: Any
    direction: Any
    forces: Any
    torsion_moments: Any
    residual: Any
    primitive_wrenches: Any
    torque_reference: Any
    torque_scale: Any
    cone: str
    model: str
    mu: Any
    dimension: int
    method: str
    batched: bool
    tolerances: Tolerances = field(repr=False)

    @abstractmethod
    def _verdict(self) -> Any:
        """The decision's boolean (array): closure or equilibrium."""

    def __bool__(self) -> bool:
        if self.batched:
            raise InvalidInputError(
                "the truth value of a batch of decisions is ambiguous; use the boolean array "
                "attribute (.closure / .equilibrium) with .all() or .any()"
            )
        return bool(self._verdict())

    def __len__(self) -> int:
        if not self.batched:
            raise TypeError("a single decision has no length")
        return int(np.shape(self.margin)[0])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary of a single decision (see DESIGN.md for the grasp document)."""
        if self.batched:
            raise InvalidInputError("to_dict() describes one grasp; index the batch first")
        m = float(self.margin)
        return {
            "dimension": self.dimension,
            "mu": _jsonable(self.mu),
            "cone": self.cone,
            "model": self.model,
            "torque_reference": np.asarray(self.torque_reference, dtype=float).tolist(),
            "torque_scale": float(self.torque_scale),
            "margin": m if np.isfinite(m) else None,
            "equilibrium_margin": (
                float(self.equilibrium_margin) if np.isfinite(self.equilibrium_margin) else None
            ),
            "boundary": bool(self.boundary),
            "rank": int(self.rank),
            "method": self.method,
        }


def _jsonable(a: Any) -> Any:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim == 0:
        return float(arr)
    if arr.size and np.all(arr == arr.flat[0]):
        return float(arr.flat[0])
    return arr.tolist()


@dataclass(frozen=True)
class ClosureResult(_ResultBase):
    """The result of :func:`force_closure` (arrays over the batch when ``batched``).

    Attributes
    ----------
    closure : bool
        Force closure, certified: ``margin > tolerances.boundary`` and full rank.
    boundary : bool
        The margin is within ``tolerances.boundary`` of zero (a rank-deficient wrench set with 0 in its
        hull has margin 0): 0 lies on the boundary of ``conv W``.
    margin : float
        Scale-free interior margin: ``N t*`` (see the module docstring) at full rank, ``min(N t*, 0)`` for a
        rank-deficient wrench set (it has no interior); ``-inf`` if 0 is not in the affine hull.
    equilibrium_margin : float
        ``N t*`` itself: the relative-interior margin of the equilibrium test.
    equilibrium : bool
        ``margin >= -tolerances.boundary``: a balancing set of contact forces exists.
    certificate : ndarray
        ``combination`` when closure, else ``direction``.
    combination : (N,) float
        Optimal combination ``alpha`` of the primitive wrenches (strictly positive when closure); for exact
        3D cones, the normal force of each contact.
    direction : (D,) float
        Unit wrench ``c`` with ``c . w >= 0`` for every primitive wrench (meaningful when not closure).
    rank : int
        Rank of the primitive wrench set.
    forces : (k,) or (k, d) float
        Contact forces of ``combination`` (normal magnitudes or force vectors; normal parts sum to 1).
    torsion_moments : (k,) float or None
        Torsional moments of soft contacts.
    residual : float
        Norm of the net wrench of ``forces``.
    primitive_wrenches : (N, D) float or None
        The primitive wrench matrix (None for exact 3D cones).
    torque_reference, torque_scale, cone, model, mu, dimension, method, tolerances
        What the answer depends on.
    """

    closure: Any = None
    equilibrium: Any = None

    def _verdict(self) -> Any:
        return self.closure

    @property
    def certificate(self) -> FloatArray:
        """Strictly positive combination if closure, else the unresisted wrench direction."""
        if self.batched:
            raise InvalidInputError(
                "certificate is per grasp; use .combination and .direction on a batch"
            )
        return np.asarray(self.combination if self.closure else self.direction)

    def __getitem__(self, i: int) -> ClosureResult:
        return _index(self, i)  # type: ignore[return-value]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary: verdicts, margin and certificate."""
        d = super().to_dict()
        d.update(
            force_closure=bool(self.closure),
            equilibrium=bool(self.equilibrium),
            certificate=(
                {"kind": "positive_combination", "alpha": np.asarray(self.combination).tolist()}
                if self.closure
                else {"kind": "unresisted_wrench", "wrench": np.asarray(self.direction).tolist()}
            ),
        )
        return d


@dataclass(frozen=True)
class EquilibriumResult(_ResultBase):
    """The result of :func:`equilibrium` (arrays over the batch when ``batched``).

    Attributes
    ----------
    equilibrium : bool
        A positive grip: ``margin >= -tolerances.boundary`` (0 in ``conv W``).
    boundary : bool
        The margin is within tolerance of zero: 0 is on the relative boundary of ``conv W``.
    margin : float
        ``N t*`` (relative-interior margin; see :func:`force_closure`), equal to ``equilibrium_margin``.
    forces : (k,) or (k, d) float
        Force targets: non-negative normal magnitudes summing to 1 (frictionless), or force vectors inside
        their cones whose normal components sum to 1.
    direction : (D,) float
        When not in equilibrium: ``c`` with ``c . w_i > 0`` for every primitive wrench.
    Other attributes as in :class:`ClosureResult`.
    """

    equilibrium: Any = None
    closure: Any = None

    def _verdict(self) -> Any:
        return self.equilibrium

    def __getitem__(self, i: int) -> EquilibriumResult:
        return _index(self, i)  # type: ignore[return-value]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary: verdict, margin, force targets."""
        d = super().to_dict()
        d.update(
            equilibrium=bool(self.equilibrium),
            forces=np.asarray(self.forces).tolist(),
            residual=float(self.residual),
        )
        if not self.equilibrium:
            d["certificate"] = {
                "kind": "separating_wrench", "wrench": np.asarray(self.direction).tolist()
            }
        return d


_PER_GRASP = (
    "margin", "equilibrium_margin", "boundary", "rank", "combination", "direction", "forces",
    "torsion_moments", "residual", "primitive_wrenches", "torque_reference", "torque_scale", "mu", "closure",
    "equilibrium",
)


def _index(res: _ResultBase, i: int) -> _ResultBase:
    if not res.batched:
        raise TypeError("a single decision cannot be indexed")
    kw = {f: getattr(res, f) for f in res.__dataclass_fields__}
    for f in _PER_GRASP:
        v = kw[f]
        if v is not None:
            v = v[i]
            kw[f] = v.item() if isinstance(v, np.generic) else v
    kw["batched"] = False
    return type(res)(**kw)


def _closure_margin(sol: _Solution) -> FloatArray:
    """Interior margin: N t* at full rank; a rank-deficient set has no interior, so at most 0."""
    D = 3 if sol.dimension == 2 else 6
    return np.where(sol.rank == D, sol.margin, np.minimum(sol.margin, 0.0))


def _common(sol: _Solution, margin: FloatArray) -> dict[str, Any]:
    tol = sol.tolerances.boundary
    bt = sol.batched
    boundary = np.abs(margin) <= tol
    if sol.boundary_known is not None:
        boundary |= sol.boundary_known
    return {
        "margin": _view(margin, bt),
        "equilibrium_margin": _view(sol.margin, bt),
        "boundary": _view(boundary, bt),
        "rank": _view(sol.rank, bt),
        "combination": _view(sol.combination, bt),
        "direction": _view(sol.direction, bt),
        "forces": _view(sol.forces, bt),
        "torsion_moments": _view(sol.torsion_moments, bt),
        "residual": _view(sol.residual, bt),
        "primitive_wrenches": _view(sol.wrenches, bt),
        "torque_reference": _view(sol.torque_reference, bt),
        "torque_scale": _view(sol.torque_scale, bt),
        "cone": sol.cone,
        "model": sol.model,
        "mu": _view(sol.mu, bt),
        "dimension": sol.dimension,
        "method": sol.method,
        "batched": bt,
        "tolerances": sol.tolerances,
    }


def _verdicts(sol: _Solution) -> tuple[Any, Any]:
    tol = sol.tolerances.boundary
    D = 3 if sol.dimension == 2 else 6
    closure = (_closure_margin(sol) > tol) & (sol.rank == D)
    eq = sol.margin >= -tol
    if sol.settled is not None and sol.closure_known is not None and sol.equilibrium_known is not None:
        closure = np.where(sol.settled, sol.closure_known, closure)
        eq = np.where(sol.settled, sol.equilibrium_known, eq)
    return _view(closure, sol.batched), _view(eq, sol.batched)


def _closure_of_arrays(
    arr: ContactArrays, cone: str | ConeModel, torque_reference: ArrayLike | None,
    torque_scale: ArrayLike | None, tolerances: Tolerances, pw: PrimitiveWrenches | None = None,
) -> tuple[BoolArray, IntArray, BoolArray]:
    """``(closure, rank, boundary)`` of contacts validated already (linear cones; no second validation).

    ``pw``: their primitive wrenches when the caller has them already (for that cone and torque frame).
    """
    cone_m = parse_cone(cone)
    if arr.dimension == 3 and arr.model != "frictionless" and cone_m.kind == "exact":
        raise InvalidInputError("exact 3D cones need the SOCP: call force_closure")
    sol = _solve_lp(arr, cone_m, torque_reference, torque_scale, "simplex", tolerances, pw)
    margin = _closure_margin(sol)
    D = 3 if sol.dimension == 2 else 6
    return (margin > tolerances.boundary) & (sol.rank == D), sol.rank, np.abs(margin) <= tolerances.boundary


def force_closure(
    points: ArrayLike,
    normals: ArrayLike,
    mu: ArrayLike = 0.0,
    *,
    cone: str | ConeModel = "exact",
    model: ContactModel | None = None,
    torsion: ArrayLike = 0.0,
    torque_reference: ArrayLike | None = None,
    torque_scale: ArrayLike | None = None,
    method: Method = "auto",
    normalize: bool = False,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
    margin: bool = True,
) -> ClosureResult:
    """Decide force closure of a grasp, or of a batch of grasps, with margin and certificate.

    Force closure: the contacts can resist every external wrench, ``pos W = R^D``; equivalently
    ``rank W = D`` and a strictly positive combination of the primitive wrenches is zero. With exact cones
    (Ponce et al. 1993, Prop. 1): forces in the *open* friction cones summing to zero, plus full rank.

    Parameters
    ----------
    points : (k, d) or (B, k, d) float
        Contact points, ``d`` = 2 or 3. A leading axis makes a batch (same ``k`` for every grasp); the batch
        path is the fast one.
    normals : same shape as ``points``
        Inward unit normals.
    mu : float, (k,) or (B, k) float
        Coulomb friction coefficients, ``>= 0``.
    cone : str or ConeModel
        ``"exact"`` (default; an LP in 2D where the cone has two edges, an SOCP in 3D), ``"pyramid:M"``
        (inscribed ``M``-sided pyramid, an LP) or ``"pyramid:M:circumscribed"``.
    model : {"frictionless", "hard", "soft"}, optional
        Contact model; default ``frictionless`` if ``mu`` is 0 everywhere, else ``hard``.
    torsion : float or (k,) float
        Torsional friction length of soft contacts (3D).
    torque_reference : (d,) or (B, d) float, optional
        Point about which torques are taken; default the centroid of the contact points.
    torque_scale : float or (B,) float, optional
        Length dividing torques; default the largest distance from the reference to a contact.
    method : {"auto", "simplex", "highs", "socp"}
        Solver (see the module docstring); ``auto`` picks ``socp`` for exact 3D cones, else ``simplex``.
    normalize : bool
        Rescale non-unit normals instead of raising.
    tolerances : Tolerances
    margin : bool
        ``False`` asks for the verdicts and certificates only. With exact 3D cones and hard contacts the
        inscribed and circumscribed pyramids then settle most grasps (their margins bracket the exact one)
        and only the rest go to the SOCP: about 30x faster on a batch; settled grasps report margin NaN
        and ``method="pyramids+socp"``. Elsewhere the margin costs nothing extra and is always given.

    Returns
    -------
    ClosureResult
        ``bool(result)`` is ``result.closure`` for a single grasp.

    Raises
    ------
    InvalidInputError
        Bad input: NaN, wrong shapes, non-unit normals, negative mu, duplicates, 2D/3D mix, bad cone.
    SolverError
        A solver failed (the message keeps its words).

    Examples
    --------
    Two antipodal frictional contacts on a unit disc are force closure in the plane:

    >>> import polydactyl as pd
    >>> r = pd.force_closure([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.3)
    >>> bool(r), r.boundary
    (True, False)

    Frictionless, they cannot resist a tangential push; ``direction`` is such a wrench:

    >>> r = pd.force_closure([[1, 0], [-1, 0]], [[-1, 0], [1, 0]])
    >>> bool(r)
    False
    """
    sol = _solve(
        points, normals, mu, cone=cone, model=model, torsion=torsion,
        torque_reference=torque_reference, torque_scale=torque_scale, method=method,
        normalize=normalize, tolerances=tolerances, want_margin=margin,
    )
    closure, eq = _verdicts(sol)
    return ClosureResult(closure=closure, equilibrium=eq, **_common(sol, _closure_margin(sol)))


def equilibrium(
    points: ArrayLike,
    normals: ArrayLike,
    mu: ArrayLike = 0.0,
    *,
    cone: str | ConeModel = "exact",
    model: ContactModel | None = None,
    torsion: ArrayLike = 0.0,
    torque_reference: ArrayLike | None = None,
    torque_scale: ArrayLike | None = None,
    method: Method = "auto",
    normalize: bool = False,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
    margin: bool = True,
) -> EquilibriumResult:
    """Decide whether a grasp is a positive grip (equilibrium): ``0 in conv W``, with force targets.

    Mishra (1995): the fingers can hold the object in equilibrium with non-negative (normal) forces, not all
    zero. Returned ``forces`` are the force targets; normal components sum to 1. Parameters, solvers and
    margins as in :func:`force_closure` (one LP answers both questions).

    Parameters
    ----------
    points, normals, mu, cone, model, torsion, torque_reference, torque_scale, method, normalize, tolerances
        See :func:`force_closure`.

    Returns
    -------
    EquilibriumResult
        ``bool(result)`` is ``result.equilibrium`` for a single grasp.

    Raises
    ------
    InvalidInputError
        Bad input (see :func:`force_closure`).
    SolverError
        A solver failed.

    Examples
    --------
    The four edge midpoints of a rectangle balance with equal opposite forces:

    >>> import polydactyl as pd
    >>> r = pd.equilibrium([[1, 0], [0, 0.5], [-1, 0], [0, -0.5]],
    ...                    [[-1, 0], [0, -1], [1, 0], [0, 1]])
    >>> bool(r), [round(f, 3) for f in r.forces]
    (True, [0.25, 0.25, 0.25, 0.25])
    """
    sol = _solve(
        points, normals, mu, cone=cone, model=model, torsion=torsion,
        torque_reference=torque_reference, torque_scale=torque_scale, method=method,
        normalize=normalize, tolerances=tolerances, want_margin=margin,
    )
    closure, eq = _verdicts(sol)
    return EquilibriumResult(equilibrium=eq, closure=closure, **_common(sol, sol.margin))
