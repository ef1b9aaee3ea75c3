r"""Grasp quality: Ferrari–Canny epsilon, volume, task resistance, singular values, retention.

docs/theory.md, section 3. All metrics act on the primitive wrenches ``w = (f, (p - c) x f / rho)`` of the
contacts' cone edges, each edge with unit normal force (:func:`polydactyl.wrench.primitive_wrenches`). Their
values depend on the torque reference ``c`` and scale ``rho`` (default: the contacts' centroid and largest
distance from it; object-aware callers pass the object's centroid and largest radius); every result records
both.

* **epsilon, L1** (``norm="l1"``): the radius of the largest origin-centred ball in the grasp wrench space
  ``GWS_1 = conv W`` — the wrench every direction can resist with unit *total* normal force. It is the
  smallest facet offset of ``conv W``, computed exactly by our own hull (:mod:`polydactyl._hull`); grasps
  the foundation's decision does not certify as force closure get 0 with the reason, without a hull.
* **epsilon, L-infinity** (``norm="linf"``): the same radius for ``GWS_inf``, the wrenches reachable with
  *each* contact's normal force at most 1: ``GWS_inf = conv(W_1 (+) ... (+) W_k)`` with
  ``W_i = {0} u {edges of contact i}`` (the Minkowski sum of the per-contact hulls). Ferrari and Canny's
  printed formula sums the edge sets without the 0, i.e. every finger pushing with exactly unit force;
  ``include_zero=False`` gives that variant (a subset, so never larger). The sum is built contact by contact,
  pruned to the vertices of the partial sum's hull after every step (a vertex of a Minkowski sum is a sum of
  vertices), so it is exact for any number of contacts, but its cost grows with the number of those
  vertices (minutes for four 8-sided contacts in 3D). The epsilon does not need the sum: by default it comes
  from support queries ``h(u) = sum_i max(0, max_j u . w_ij)`` and an inner polytope grown until its nearest
  facet supports the sum (:func:`linf_epsilon_support`; exact, tens of milliseconds for 4-7 contacts).
* **volume**: the D-dimensional volume of the grasp wrench space (L1 or L-infinity).
* **resistance** along a task direction ``u``: the largest ``t`` such that the contacts balance the external
  wrench ``t u`` with total (L1) or per-contact (L-infinity) normal force at most 1 — an LP. For a force-
  closure grasp, ``min_u resistance(u) = epsilon`` and the minimum is attained at ``u = -weakest_direction``.
* **smallest singular value** of the grasp matrix ``G`` (the wrenches of unit forces along each contact's
  orthonormal frame ``(n, t1, t2)``; the normal only when frictionless, plus a pure torsion column for soft
  contacts). Invariant under rotations of the grasp.
* **retention** ``epsilon(subset) / epsilon(all)`` with the *full* grasp's torque frame: the
  Kirkpatrick–Mishra–Yap quantitative Steinitz question (a subset of at most 2D wrenches keeps a ball of
  radius ``r / c(D)``).

Scaling: multiplying every point by ``s > 0`` (and the torque reference with them) leaves every metric
unchanged when the torque scale is the default (it scales by ``s`` too); with a fixed torque scale ``rho`` the
scaled grasp has the metrics of the original at ``rho / s``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ._hull import (
    HULL_DEGENERATE,
    HULL_FAILED,
    HULL_OK,
    IncrementalHull,
    hull_offsets,
    hull_offsets_batch,
    nearest_facets_batch,
)
from ._tol import DEFAULT_TOLERANCES, Tolerances
from ._typing import ArrayLike, FloatArray, IntArray
from .closure import _closure_of_arrays
from .contact import ConeModel, ContactArrays, ContactModel, as_contact_arrays, parse_cone, tangent_basis
from .errors import InvalidInputError, SolverError
from .wrench import PrimitiveWrenches, default_torque_frame, primitive_wrenches

EXECUTABLE_EPSILON = 0.02
"""Ferrari–Canny epsilon (L1, torques about the centroid over the largest radius) from which certified
closure grasps held in MuJoCo in the physics agreement study (docs/physics.md): below it, a certified grasp
is flagged as not executable (its weakest direction yields to the simulation's contact errors)."""

__all__ = [
    "EXECUTABLE_EPSILON",
    "QualityResult",
    "Retention",
    "epsilon",
    "grasp_matrix",
    "linf_epsilon_support",
    "minkowski_vertices",
    "quality_report",
    "min_singular_value",
    "resistance",
    "retention",
    "volume",
]

Norm = Literal["l1", "linf"]
_HULL_TOL = 1e-12  # relative: a point this close (times the wrench scale) to a facet plane is on it


@dataclass(frozen=True)
class QualityResult:
    """A quality value for one grasp or a batch (arrays over the batch when ``batched``).

    Attributes
    ----------
    value : float or (B,) float
        The metric. 0 for epsilon when the grasp is not force closure.
    metric : str
        ``epsilon``, ``volume``, ``resistance`` or ``min_singular_value``.
    norm : str or None
        ``l1`` or ``linf`` for the wrench-space metrics.
    closure : bool or (B,) bool or None
        The foundation's force-closure verdict on the same cone model (epsilon and volume).
    reason : str or list of str
        Why the value is 0 (empty when it is not).
    weakest_direction : (D,) or (B, D) float or None
        Epsilon: the unit outward normal ``c`` of the nearest facet of the grasp wrench space — the contact
        wrench direction in which the grasp is weakest (NaN when not closure). Resistance: the optimal
        contact force combination is in ``forces`` instead.
    forces : (k,) or (k, d) float or None
        Resistance: the contact forces resisting ``value * direction``.
    torque_reference : (d,) or (B, d) float
    torque_scale : float or (B,) float
    cone : str
    mu : float or array
    dimension : int
    method : str
        ``hull`` (ours), ``qhull`` (fallback or requested), ``lp`` or ``svd``.
    batched : bool
    """

    value: Any
    metric: str
    norm: str | None
    closure: Any
    reason: Any
    weakest_direction: Any
    torque_reference: Any
    torque_scale: Any
    cone: str
    mu: Any
    dimension: int
    method: str
    batched: bool
    forces: Any = None
    details: dict[str, Any] = field(default_factory=dict, repr=False)

    def __float__(self) -> float:
        if self.batched:
            raise InvalidInputError("a batch of qualities has no single float value; use .value")
        return float(self.value)

    def __len__(self) -> int:
        if not self.batched:
            raise TypeError("a single quality has no length")
        return int(np.shape(self.value)[0])

    def __getitem__(self, i: int) -> QualityResult:
        if not self.batched:
            raise TypeError("a single quality cannot be indexed")

        def pick(a: Any) -> Any:
            if a is None or isinstance(a, str):
                return a
            v = a[i]
            return v.item() if isinstance(v, np.generic) else v

        return QualityResult(
            value=pick(self.value), metric=self.metric, norm=self.norm, closure=pick(self.closure),
            reason=pick(self.reason), weakest_direction=pick(self.weakest_direction),
            torque_reference=pick(self.torque_reference), torque_scale=pick(self.torque_scale),
            cone=self.cone, mu=pick(self.mu) if np.ndim(self.mu) == 2 else self.mu,
            dimension=self.dimension, method=self.method, batched=False, forces=pick(self.forces),
            details=self.details,
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary of a single value."""
        if self.batched:
            raise InvalidInputError("to_dict() describes one grasp; index the batch first")
        d: dict[str, Any] = {
            "metric": self.metric,
            "value": float(self.value),
            "norm": self.norm,
            "torque_reference": np.asarray(self.torque_reference, dtype=float).tolist(),
            "torque_scale": float(self.torque_scale),
            "cone": self.cone,
            "method": self.method,
        }
        if self.closure is not None:
            d["force_closure"] = bool(self.closure)
        if self.reason:
            d["reason"] = self.reason
        wd = self.weakest_direction
        if wd is not None and np.all(np.isfinite(wd)):
            d["weakest_direction"] = np.asarray(wd, dtype=float).tolist()
        if self.forces is not None:
            d["forces"] = np.asarray(self.forces, dtype=float).tolist()
        d.update(self.details)
        return d


def _norm_arg(norm: Any) -> Norm:
    if norm not in ("l1", "linf"):
        raise InvalidInputError(f"norm must be 'l1' or 'linf', got {norm!r}")
    return norm


def _contacts(
    points: ArrayLike, normals: ArrayLike, mu: ArrayLike, model: ContactModel | None, torsion: ArrayLike,
    normalize: bool, tolerances: Tolerances,
) -> ContactArrays:
    if not isinstance(tolerances, Tolerances):
        raise InvalidInputError("tolerances must be a polydactyl.Tolerances instance")
    return as_contact_arrays(
        points, normals, mu, model=model, torsion=torsion, normalize=normalize, tolerances=tolerances
    )


def _linear_cone(arr: ContactArrays, cone: str | ConeModel) -> ConeModel:
    c = parse_cone(cone)
    if arr.dimension == 3 and arr.model != "frictionless" and c.kind == "exact":
        raise InvalidInputError(
            "epsilon and volume need a polyhedral grasp wrench space: exact 3D friction cones have none "
            "(use cone='pyramid:M', an inner bound, and cone='pyramid:M:circumscribed', an outer bound)"
        )
    return c


def _cone_name(arr: ContactArrays, c: ConeModel) -> str:
    if arr.model == "frictionless":
        return "frictionless"
    if arr.dimension == 2:
        return "exact"
    return f"pyramid:{c.edges}" + (":circumscribed" if c.side == "circumscribed" else "")


def _mu_view(arr: ContactArrays, batched: bool) -> Any:
    mu = arr.mu if batched else arr.mu[0]
    if np.size(mu) and np.all(mu == np.ravel(mu)[0]):
        return float(np.ravel(mu)[0])
    return mu


def _prepare(
    points: ArrayLike, normals: ArrayLike, mu: ArrayLike, norm: Any, cone: str | ConeModel,
    model: ContactModel | None, torsion: ArrayLike, torque_reference: ArrayLike | None,
    torque_scale: ArrayLike | None, include_zero: bool, method: Any, normalize: bool, tolerances: Tolerances,
    support_ok: bool = False,
) -> tuple[Norm, ContactArrays, ConeModel, list[FloatArray], FloatArray, FloatArray, FloatArray, IntArray,
           PrimitiveWrenches]:
    """Validate the arguments shared by the wrench-space metrics and build their point sets."""
    nrm = _norm_arg(norm)
    allowed = ("auto", "hull", "qhull", "support") if support_ok else ("auto", "hull", "qhull")
    if method not in allowed:
        raise InvalidInputError(f"method must be one of {', '.join(map(repr, allowed))}, got {method!r}"
                                + ("" if support_ok else " ('support' is for the L-infinity epsilon)"))
    arr = _contacts(points, normals, mu, model, torsion, normalize, tolerances)
    c = _linear_cone(arr, cone)
    minkowski = nrm == "linf" and not (support_ok and method in ("auto", "support"))
    sets, W, ref, rho, ci, pw = _wrench_sets(arr, c, nrm, include_zero, torque_reference, torque_scale,
                                             minkowski)
    limit = MAX_HULL_WRENCHES[W.shape[2]] if W.ndim == 3 else None
    if limit is not None and W.shape[1] > limit and not (nrm == "linf" and not minkowski):
        raise InvalidInputError(
            f"{W.shape[1]} primitive wrenches in R^{W.shape[2]} exceed the {limit} the exact hull takes in "
            f"reasonable time (its cost grows faster than N^2; at the limit up to a minute); use fewer "
            "contacts or a coarser pyramid, or decide closure alone (force_closure is fast at any size)")
    return nrm, arr, c, sets, W, ref, rho, ci, pw


def _pack(
    arr: ContactArrays, value: FloatArray, metric: str, norm: str | None, reasons: list[str],
    ref: FloatArray, rho: FloatArray, cone: str, method: str, *, closure: Any = None, direction: Any = None,
    details: dict[str, Any] | None = None,
) -> QualityResult:
    """A :class:`QualityResult` over the batch, or for its single grasp when the input was not batched."""
    b = arr.batched
    return QualityResult(
        value=value if b else float(value[0]),
        metric=metric,
        norm=norm,
        closure=None if closure is None else (closure if b else bool(closure[0])),
        reason=reasons if b else reasons[0],
        weakest_direction=None if direction is None else (direction if b else direction[0]),
        torque_reference=ref if b else ref[0],
        torque_scale=rho if b else float(rho[0]),
        cone=cone,
        mu=_mu_view(arr, b),
        dimension=arr.dimension,
        method=method,
        batched=b,
        details=details or {},
    )


def _affine_vertices(S: FloatArray, tol: float) -> FloatArray:
    """The vertices of ``conv S``, computed in the affine hull of ``S`` (any dimension)."""
    if len(S) <= 1:
        return S
    c = S.mean(axis=0)
    X = S - c
    scale = max(float(np.abs(S).max()), 1e-300)
    _, sv, vt = np.linalg.svd(X, full_matrices=False)
    r = int(np.sum(sv > 1e3 * tol * scale * np.sqrt(len(S))))
    if r == 0:
        return S[:1]
    Y = X @ vt[:r].T
    if r == 1:
        return S[[int(np.argmin(Y[:, 0])), int(np.argmax(Y[:, 0]))]]
    if len(S) <= r + 1:
        return S
    status, _, _, _, mask, _ = hull_offsets(Y, tol)
    if status == HULL_OK:
        return S[mask]
    from scipy.spatial import ConvexHull

    return S[np.unique(ConvexHull(Y).vertices)]


def minkowski_vertices(
    W: FloatArray, contact_index: IntArray, *, include_zero: bool = True, tol: float = _HULL_TOL
) -> FloatArray:
    """Vertices of the L-infinity grasp wrench space of one grasp.

    Parameters
    ----------
    W : (N, D) float
        Primitive wrenches.
    contact_index : (N,) int
        The contact of each row.
    include_zero : bool
        Each contact's set is ``{0} u edges`` (normal force in [0, 1], default) or the edges only (normal
        force exactly 1, Ferrari–Canny's printed formula).
    tol : float
        Relative hull tolerance.

    Returns
    -------
    (M, D) float
        The points whose hull is ``GWS_inf`` (its vertices, up to ``tol``).
    """
    D = W.shape[1]
    S = np.zeros((1, D))
    for i in np.unique(contact_index):
        Wi = W[contact_index == i]
        if include_zero:
            Wi = np.concatenate([np.zeros((1, D)), Wi])
        S = (S[:, None, :] + Wi[None, :, :]).reshape(-1, D)
        S = _affine_vertices(S, tol)
    return S


def linf_epsilon_support(
    W: FloatArray, contact_index: IntArray, *, include_zero: bool = True, tol: float = 1e-11,
    max_iterations: int = 20000, time_limit: float = 30.0,
) -> tuple[float, FloatArray, int]:
    """L-infinity epsilon of one grasp from support queries, without building the Minkowski sum.

    The support function of ``GWS_inf`` is ``h(u) = sum_i max(0, max_j u . w_ij)`` (the ``0`` dropped
    without ``include_zero``): one pass over the primitive wrenches. An inner polytope ``Q = conv S`` of
    support points grows by the expanding-polytope method (as in collision detection): take ``Q``'s facet
    nearest the origin (Qhull), normal ``u`` and offset ``b``; if ``h(u) <= b`` (up to ``tol`` of the wrench
    scale) that facet lies on a supporting hyperplane of ``GWS_inf``, so ``GWS_inf``'s inradius is at most
    ``b``, and at least ``b`` since ``Q`` is inside it: epsilon is ``b``, exactly. Otherwise the support
    point in ``u`` (a vertex of ``GWS_inf`` beyond the facet) joins ``S``, with those of the next seven
    nearest facets. Each step adds a new vertex, so it ends; typically after 2-15 steps, instead of the
    ``(m + 1)^k`` points of the sum. The hull is incremental: each step inserts its new points into the same
    hull (:class:`polydactyl._hull.IncrementalHull`, our beneath-beyond kernel) instead of rebuilding it;
    where that kernel meets a numerical inconsistency the search goes on with Qhull, rebuilt at each step.
    The returned facet's plane is recomputed through its vertices.

    The cost grows with the number of contacts (the sum has ever more facets near the origin): a few 3D
    contacts take milliseconds, forty take seconds. Past ``time_limit`` seconds it stops with a
    :class:`SolverError` that states the certified bracket reached (the inner polytope's inradius below,
    the smallest support value queried above).

    Returns
    -------
    epsilon : float
        ``b`` (``<= 0`` when the origin is not interior).
    direction : (D,) float
        The nearest facet's unit outward normal.
    iterations : int
    """
    W = np.asarray(W, dtype=np.float64)
    N, D = W.shape
    groups = [np.flatnonzero(contact_index == i) for i in np.unique(contact_index)]
    scale = max(float(np.abs(W).max()), 1e-300) * len(groups)

    def support(U: FloatArray) -> FloatArray:
        """Support points of GWS_inf in the directions U (M, D)."""
        V = U @ W.T
        out = np.zeros((len(U), D))
        for rows in groups:
            j = rows[np.argmax(V[:, rows], axis=1)]
            take = np.ones(len(U), dtype=bool) if not include_zero else V[np.arange(len(U)), j] > 0
            out[take] += W[j[take]]
        return out

    rng = np.random.default_rng(0)
    dirs = np.concatenate([np.eye(D), -np.eye(D)])
    S = np.unique(support(dirs / np.linalg.norm(dirs, axis=1, keepdims=True)), axis=0)
    import time

    from scipy.spatial import ConvexHull

    t0 = time.perf_counter()
    lower, upper = -np.inf, np.inf
    # our incremental hull (each step inserts only its new support points); Qhull, rebuilt at every step, if
    # ours meets a numerical inconsistency (Minkowski sums are highly degenerate; Qhull's own incremental
    # mode ended the whole process on one in a test, exit code 7, where a rebuild raises QhullError)
    ours: IncrementalHull | None = None
    use_qhull = False
    for it in range(1, max_iterations + 1):
        if time.perf_counter() - t0 > time_limit:
            raise SolverError(
                f"the L-infinity epsilon of {len(groups)} contacts did not converge in {time_limit:g} s "
                f"({it - 1} support steps, {len(S)} points): it lies in [{lower:.6g}, {upper:.6g}]; the "
                "L1 epsilon is fast at any size")
        if not use_qhull:
            if ours is None:
                ours = IncrementalHull(S, _HULL_TOL)
                if ours.status == HULL_DEGENERATE:  # not yet full-dimensional: more directions
                    more = rng.normal(size=(4 * D, D))
                    S = np.unique(np.concatenate([S, support(more / np.linalg.norm(
                        more, axis=1, keepdims=True))]), axis=0)
                    ours = None
                    continue
            use_qhull = ours.status != HULL_OK
        verts = None
        if use_qhull:
            eq = ConvexHull(S).equations
            normals, off = eq[:, :-1], -eq[:, -1]
        else:
            assert ours is not None
            normals, off, verts = ours.facets()
        order = np.argsort(off, kind="stable")[:8]  # the nearest facets: the first decides
        U = normals[order]
        P = support(U)
        hu = np.einsum("ij,ij->i", U, P)
        gain = hu - off[order]
        lower, upper = float(off[order[0]]), min(upper, float(hu.min()))
        if gain[0] <= tol * scale:
            if verts is not None and ours is not None:  # the facet's plane through its vertices
                n0, d0 = ours.plane(verts[order[0]])
                return d0, n0, it
            return float(off[order[0]]), U[0].copy(), it
        new = P[gain > tol * scale]
        if use_qhull:
            S = np.unique(np.concatenate([S, new]), axis=0)
        else:
            assert ours is not None
            if ours.add(new) != HULL_OK:  # Qhull from here on, on the points so far (once each)
                S, use_qhull = np.unique(ours.points, axis=0), True
    raise SolverError(f"the L-infinity epsilon did not converge in {max_iterations} support steps")


def _qhull_offset(P: FloatArray, want_volume: bool) -> tuple[float, FloatArray, float]:
    from scipy.spatial import ConvexHull

    try:
        h = ConvexHull(P)
    except Exception as exc:  # qhull's own errors (degenerate input) - the caller decides
        raise SolverError(f"Qhull failed on the grasp wrench space: {exc}") from None
    k = int(np.argmax(h.equations[:, -1]))
    return float(-h.equations[k, -1]), h.equations[k, :-1].copy(), float(h.volume) if want_volume else 0.0


def _hull_values(
    sets: list[FloatArray], want_volume: bool, method: str
) -> tuple[FloatArray, FloatArray, FloatArray, IntArray, list[str]]:
    """Min facet offset, its normal, volume and status of each point set; Qhull where ours gives up."""
    B = len(sets)
    D = sets[0].shape[1] if B else 0
    off = np.zeros(B)
    nrm = np.full((B, D), np.nan)
    vol = np.zeros(B)
    status = np.zeros(B, dtype=np.int64)
    used = ["hull"] * B
    if B == 0:
        return off, nrm, vol, status, used
    if method == "qhull":
        todo = list(range(B))
    else:
        sizes = {len(s) for s in sets}
        if not want_volume:  # the nearest facet only: the expanding polytope (the whole hull as a fallback)
            parts = ([nearest_facets_batch(np.stack(sets), _HULL_TOL)] if len(sizes) == 1 else
                     [nearest_facets_batch(s[None], _HULL_TOL) for s in sets])
            st, o, n = (np.concatenate([q[j] for q in parts]) for j in range(3))
            v = np.zeros(B)
        elif len(sizes) == 1:
            st, o, n, v, _ = hull_offsets_batch(np.stack(sets), _HULL_TOL, want_volume)
        else:
            res = [hull_offsets(s, _HULL_TOL, want_volume) for s in sets]
            st = np.array([r[0] for r in res])
            o = np.array([r[1] for r in res])
            n = np.array([r[2] for r in res])
            v = np.array([r[3] for r in res])
        off[:], nrm[:], vol[:], status[:] = o, n, v, st
        todo = [int(i) for i in np.flatnonzero(st == HULL_FAILED)]
    for i in todo:
        try:
            off[i], nrm[i], vol[i] = _qhull_offset(sets[i], want_volume)
            status[i] = HULL_OK
            used[i] = "qhull"
        except SolverError:
            if method == "qhull":
                status[i] = HULL_DEGENERATE
            else:
                raise
    return off, nrm, vol, status, used


MAX_HULL_WRENCHES = {3: 20_000, 6: 2_000}
"""Most primitive wrenches the exact wrench-space hull is asked to take, by wrench dimension."""
MAX_MINKOWSKI_POINTS = 2_000_000
"""Largest Minkowski sum (product of the per-contact point counts) the exact L-infinity hull will build."""


def _wrench_sets(
    arr: ContactArrays, c: ConeModel, norm: Norm, include_zero: bool,
    torque_reference: ArrayLike | None, torque_scale: ArrayLike | None, minkowski: bool = True,
) -> tuple[list[FloatArray], FloatArray, FloatArray, FloatArray, IntArray, PrimitiveWrenches]:
    pw = primitive_wrenches(arr, c, torque_reference=torque_reference, torque_scale=torque_scale)
    W = pw.wrenches
    if norm == "l1" or not minkowski:
        sets = list(W)
    else:
        per = np.bincount(pw.contact_index) + (1 if include_zero else 0)
        total = float(np.prod(per.astype(float)))
        if total > MAX_MINKOWSKI_POINTS:
            raise InvalidInputError(
                f"the exact L-infinity wrench space of {len(per)} contacts is a Minkowski sum of up to "
                f"{total:.3g} points (limit {MAX_MINKOWSKI_POINTS:.0e}); its volume cannot be built here. "
                "The L-infinity epsilon needs no sum: epsilon(..., norm='linf') (method 'auto' or 'support')")
        sets = [minkowski_vertices(w, pw.contact_index, include_zero=include_zero) for w in W]
    return sets, W, pw.torque_reference, pw.torque_scale, pw.contact_index, pw


def epsilon(
    points: ArrayLike,
    normals: ArrayLike,
    mu: ArrayLike = 0.0,
    *,
    norm: Norm = "l1",
    cone: str | ConeModel = "pyramid:8",
    model: ContactModel | None = None,
    torsion: ArrayLike = 0.0,
    torque_reference: ArrayLike | None = None,
    torque_scale: ArrayLike | None = None,
    include_zero: bool = True,
    method: Literal["auto", "hull", "qhull", "support"] = "auto",
    normalize: bool = False,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
) -> QualityResult:
    """Ferrari–Canny epsilon: the largest origin-centred ball in the grasp wrench space, exactly.

    Parameters
    ----------
    points : (k, d) or (B, k, d) float
        Contact points (a leading axis makes a batch).
    normals : same shape
        Inward unit normals.
    mu : float, (k,) or (B, k) float
        Friction coefficients.
    norm : {"l1", "linf"}
        Total (L1) or per-contact (L-infinity) bound on the normal forces; see the module docstring.
    cone : str or ConeModel
        ``pyramid:M`` (inscribed, default 8 edges) or ``pyramid:M:circumscribed`` in 3D; the 2D cone is
        exact whatever is given. Exact 3D cones are refused (no polyhedral wrench space).
    model, torsion, normalize, tolerances
        As in :func:`polydactyl.force_closure`.
    torque_reference : (d,) or (B, d) float, optional
        Default: the contacts' centroid.
    torque_scale : float or (B,) float, optional
        Default: the largest distance from the reference to a contact.
    include_zero : bool
        L-infinity only: allow each normal force in [0, 1] (default) or require exactly 1 (Ferrari–Canny).
    method : {"auto", "hull", "qhull", "support"}
        L1: ``auto``/``hull`` our hull (Qhull only if it reports a numerical inconsistency), ``qhull``
        ``scipy.spatial.ConvexHull`` (the reference). L-infinity: ``auto``/``support`` the support-point
        method (:func:`linf_epsilon_support`, exact, milliseconds); ``hull``/``qhull`` the hull of the
        Minkowski sum (exact too, exponential in the contacts; refused beyond
        ``MAX_MINKOWSKI_POINTS``).

    Returns
    -------
    QualityResult
        ``value`` is 0 with a ``reason`` when the grasp is not force closure; ``weakest_direction`` is the
        nearest facet's unit normal.

    Raises
    ------
    InvalidInputError
        Bad input (NaN, shapes, non-unit normals, exact 3D cones, unknown norm or method).

    Examples
    --------
    Three frictionless contacts at 120 degrees on the unit disc are not force closure (no torque):

    >>> import numpy as np, polydactyl as pd
    >>> a = np.deg2rad([90, 210, 330]); p = np.c_[np.cos(a), np.sin(a)]
    >>> r = pd.epsilon(p, -p)
    >>> r.value, r.reason
    (0.0, 'not force closure: the primitive wrenches span 2 of 3 dimensions')

    With friction they are, and epsilon is positive:

    >>> round(float(pd.epsilon(p, -p, mu=0.5)), 6)
    0.5
    """
    norm, arr, c, sets, W, ref, rho, ci, pw = _prepare(
        points, normals, mu, norm, cone, model, torsion, torque_reference, torque_scale, include_zero, method,
        normalize, tolerances, support_ok=True,
    )
    B, _, D = W.shape
    # the contacts are validated already: decide closure on them as they are (force_closure would validate
    # them again, a third of the time of one small epsilon)
    closure, rank, bnd = _closure_of_arrays(arr, c, ref, rho, tolerances, pw)
    value = np.zeros(B)
    direction = np.full((B, D), np.nan)
    reasons = [""] * B
    for i in range(B):
        if not closure[i]:
            if rank[i] < D:
                reasons[i] = (
                    f"not force closure: the primitive wrenches span {int(rank[i])} of {D} dimensions"
                )
            elif bnd[i]:
                reasons[i] = "not force closure: the origin is on the boundary of the grasp wrench space"
            else:
                reasons[i] = "not force closure: the origin is outside the grasp wrench space"
    idx = np.flatnonzero(closure)
    used: str = "hull" if method != "qhull" else "qhull"
    if norm == "linf" and method in ("auto", "support"):
        used = "support"
        for ii in idx:
            i = int(ii)
            b, u, _ = linf_epsilon_support(W[i], ci, include_zero=include_zero)
            if b <= 0.0:
                fixed = "" if include_zero else " (every normal force fixed at 1: include_zero=False)"
                reasons[i] = "not force closure: the origin is not inside the grasp wrench space" + fixed
            else:
                value[i] = b
                direction[i] = u
        idx = idx[:0]
    if len(idx):
        off, nrm, _, status, how = _hull_values([sets[i] for i in idx], False, method)
        if "qhull" in how:
            used = "hull+qhull" if method != "qhull" else "qhull"
        for j, ii in enumerate(idx):
            i = int(ii)
            if status[j] != HULL_OK:
                reasons[i] = "the grasp wrench space is degenerate (no interior)"
            elif off[j] <= 0.0:
                reasons[i] = (
                    "not force closure: the origin is not inside the grasp wrench space"
                    + (" (every normal force fixed at 1: include_zero=False)" if norm == "linf" else "")
                )
            else:
                value[i] = off[j]
                direction[i] = nrm[j]
    return _pack(arr, value, "epsilon", norm, reasons, ref, rho, _cone_name(arr, c), used, closure=closure,
                 direction=direction, details={} if norm == "l1" else {"include_zero": bool(include_zero)})


def volume(
    points: ArrayLike,
    normals: ArrayLike,
    mu: ArrayLike = 0.0,
    *,
    norm: Norm = "l1",
    cone: str | ConeModel = "pyramid:8",
    model: ContactModel | None = None,
    torsion: ArrayLike = 0.0,
    torque_reference: ArrayLike | None = None,
    torque_scale: ArrayLike | None = None,
    include_zero: bool = True,
    method: Literal["auto", "hull", "qhull"] = "auto",
    normalize: bool = False,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
) -> QualityResult:
    """D-dimensional volume of the grasp wrench space (L1: ``conv W``; L-infinity: the Minkowski sum).

    Parameters are those of :func:`epsilon`. The volume is defined whether or not the grasp is force closure;
    it is 0 (with a reason) when the wrench space has no interior.

    Returns
    -------
    QualityResult
        ``metric == "volume"``; units of wrench^D (torques divided by the torque scale).
    """
    norm, arr, c, sets, W, ref, rho, _, _ = _prepare(
        points, normals, mu, norm, cone, model, torsion, torque_reference, torque_scale, include_zero, method,
        normalize, tolerances,
    )
    B, _, D = W.shape
    value = np.zeros(B)
    reasons = [""] * B
    full = [i for i in range(B) if np.linalg.matrix_rank(sets[i] - sets[i].mean(0)) == D]
    for i in set(range(B)) - set(full):
        reasons[i] = "the grasp wrench space has no interior (its points span fewer than D dimensions)"
    used: str = "hull" if method != "qhull" else "qhull"
    if full:
        _, _, vol, status, how = _hull_values([sets[i] for i in full], True, method)
        if "qhull" in how and method != "qhull":
            used = "hull+qhull"
        for j, i in enumerate(full):
            if status[j] == HULL_OK:
                value[i] = vol[j]
            else:
                reasons[i] = "the grasp wrench space has no interior"
    return _pack(arr, value, "volume", norm, reasons, ref, rho, _cone_name(arr, c), used)


def resistance(
    points: ArrayLike,
    normals: ArrayLike,
    mu: ArrayLike = 0.0,
    *,
    direction: ArrayLike,
    norm: Norm = "l1",
    cone: str | ConeModel = "pyramid:8",
    model: ContactModel | None = None,
    torsion: ArrayLike = 0.0,
    torque_reference: ArrayLike | None = None,
    torque_scale: ArrayLike | None = None,
    normalize: bool = False,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
) -> QualityResult:
    """Largest external wrench along a task direction the grasp resists with bounded normal forces (an LP).

    ``max t`` such that primitive-wrench weights ``a >= 0`` give ``W^T a = -t u`` (the contacts balance the
    external wrench ``t u``) with ``sum a <= 1`` (L1) or ``sum a <= 1`` per contact (L-infinity).

    Parameters
    ----------
    points, normals, mu, norm, cone, model, torsion, torque_reference, torque_scale, normalize, tolerances
        As in :func:`epsilon` (one grasp; batches are refused).
    direction : (D,) float
        The external task wrench direction ``u`` (normalised here), force first, torque divided by the
        torque scale.

    Returns
    -------
    QualityResult
        ``value`` is ``t`` (``inf`` never: it is bounded when ``u != 0``); ``forces`` the contact forces.
    """
    from scipy.optimize import linprog

    norm = _norm_arg(norm)
    arr = _contacts(points, normals, mu, model, torsion, normalize, tolerances)
    if arr.batched:
        raise InvalidInputError("resistance() takes one grasp; loop over a batch")
    c = _linear_cone(arr, cone)
    pw = primitive_wrenches(arr, c, torque_reference=torque_reference, torque_scale=torque_scale)
    W = pw.wrenches[0]
    N, D = W.shape
    u = np.asarray(direction, dtype=np.float64)
    if u.shape != (D,) or not np.all(np.isfinite(u)) or not np.linalg.norm(u) > 0:
        raise InvalidInputError(
            f"direction must be a finite, non-zero wrench of shape ({D},) (force first, then torque), got "
            f"{np.asarray(direction).tolist()!r}"
        )
    u = u / np.linalg.norm(u)
    # variables (a_1..a_N, t): maximise t
    A_eq = np.concatenate([W.T, u[:, None]], axis=1)
    b_eq = np.zeros(D)
    groups = [np.arange(N)] if norm == "l1" else [np.flatnonzero(pw.contact_index == i) for i in
                                                   range(arr.count)]
    A_ub = np.zeros((len(groups), N + 1))
    for r, g in enumerate(groups):
        A_ub[r, g] = 1.0
    res = linprog(
        np.r_[np.zeros(N), -1.0], A_ub=A_ub, b_ub=np.ones(len(groups)), A_eq=A_eq, b_eq=b_eq,
        bounds=[(0, None)] * (N + 1), method="highs",
    )
    if res.status != 0:
        raise SolverError(f"the resistance LP failed: {res.message}")
    x = np.asarray(res.x, dtype=np.float64)
    a = x[:N]
    t = float(x[N])
    k = arr.count
    per = N // k
    forces: FloatArray
    if arr.model == "frictionless":
        forces = a.reshape(k, per).sum(axis=1)
    else:
        forces = np.zeros((k, arr.dimension))
        np.add.at(forces, pw.contact_index, pw.edge_forces[0] * a[:, None])
    return QualityResult(
        value=t, metric="resistance", norm=norm, closure=None, reason="" if t > 0 else
        "no external wrench along this direction can be resisted", weakest_direction=None,
        torque_reference=pw.torque_reference[0], torque_scale=float(pw.torque_scale[0]),
        cone=_cone_name(arr, c), mu=_mu_view(arr, False), dimension=arr.dimension, method="lp",
        batched=False, forces=forces, details={"direction": u.tolist()},
    )


def grasp_matrix(
    points: ArrayLike,
    normals: ArrayLike,
    mu: ArrayLike = 0.0,
    *,
    model: ContactModel | None = None,
    torsion: ArrayLike = 0.0,
    torque_reference: ArrayLike | None = None,
    torque_scale: ArrayLike | None = None,
    normalize: bool = False,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The grasp matrix ``G`` (wrenches of unit forces along each contact's orthonormal frame).

    Returns
    -------
    G : (D, m) or (B, D, m) float
        Columns per contact: ``n`` (frictionless); ``n, t`` (2D) or ``n, t1, t2`` (3D) with friction; plus a
        pure torsion ``(0, n / rho)`` column for soft contacts.
    torque_reference : (B, d) float
    torque_scale : (B,) float
    """
    arr = _contacts(points, normals, mu, model, torsion, normalize, tolerances)
    p, n = arr.points, arr.normals
    b, k, d = p.shape
    ref, rho = default_torque_frame(p, torque_reference, torque_scale)
    rel = (p - ref[:, None, :]) / rho[:, None, None]
    if arr.model == "frictionless":
        dirs = [n]
    elif d == 2:
        dirs = [n, np.stack([-n[..., 1], n[..., 0]], axis=-1)]
    else:
        t1, t2 = tangent_basis(n)
        dirs = [n, t1, t2]
    cols = []
    for f in dirs:
        tau = (rel[..., 0] * f[..., 1] - rel[..., 1] * f[..., 0])[..., None] if d == 2 else np.cross(rel, f)
        cols.append(np.concatenate([f, tau], axis=-1))
    if arr.model == "soft":
        cols.append(np.concatenate([np.zeros_like(n), n / rho[:, None, None]], axis=-1))
    G = np.stack(cols, axis=2).reshape(b, k * len(cols), cols[0].shape[-1]).transpose(0, 2, 1)
    return (G if arr.batched else G[0]), ref, rho


def min_singular_value(
    points: ArrayLike,
    normals: ArrayLike,
    mu: ArrayLike = 0.0,
    *,
    model: ContactModel | None = None,
    torsion: ArrayLike = 0.0,
    torque_reference: ArrayLike | None = None,
    torque_scale: ArrayLike | None = None,
    normalize: bool = False,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
) -> QualityResult:
    """Smallest singular value ``sigma_D`` of the grasp matrix (0 when it has fewer than D columns or rank).

    Parameters as in :func:`grasp_matrix`.

    Returns
    -------
    QualityResult
        ``metric == "min_singular_value"``.
    """
    arr = _contacts(points, normals, mu, model, torsion, normalize, tolerances)
    G, ref, rho = grasp_matrix(
        arr.points, arr.normals, arr.mu, model=arr.model, torsion=arr.torsion,
        torque_reference=torque_reference, torque_scale=torque_scale, tolerances=tolerances,
    )
    G3 = G if G.ndim == 3 else G[None]
    D = G3.shape[1]
    sv = np.linalg.svd(G3, compute_uv=False)
    val = np.asarray(sv[:, D - 1] if sv.shape[1] >= D else np.zeros(len(G3)), dtype=np.float64)
    reason = ["" if v > 0 else "the grasp matrix has rank < D" for v in val]
    return _pack(arr, val, "min_singular_value", None, reason, ref, rho,
                 "frictionless" if arr.model == "frictionless" else "exact", "svd")


@dataclass(frozen=True)
class Retention:
    """How much of a grasp's epsilon a subset of its contacts keeps.

    Attributes
    ----------
    ratio : float
        ``epsilon(subset) / epsilon(all)`` (both in the full grasp's torque frame), in [0, 1].
    epsilon_subset, epsilon_full : float
    subset : (s,) int
    torque_reference : (d,) float
    torque_scale : float
    norm : str
    """

    ratio: float
    epsilon_subset: float
    epsilon_full: float
    subset: IntArray
    torque_reference: FloatArray
    torque_scale: float
    norm: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "ratio": self.ratio, "epsilon_subset": self.epsilon_subset, "epsilon_full": self.epsilon_full,
            "subset": self.subset.tolist(), "torque_reference": self.torque_reference.tolist(),
            "torque_scale": self.torque_scale, "norm": self.norm,
        }


def retention(
    points: ArrayLike,
    normals: ArrayLike,
    mu: ArrayLike = 0.0,
    *,
    subset: ArrayLike,
    norm: Norm = "l1",
    cone: str | ConeModel = "pyramid:8",
    model: ContactModel | None = None,
    torsion: ArrayLike = 0.0,
    torque_reference: ArrayLike | None = None,
    torque_scale: float | None = None,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
) -> Retention:
    """The epsilon a subset of contacts keeps: ``epsilon(subset) / epsilon(all)`` (Kirkpatrick–Mishra–Yap).

    Both epsilons use the *full* grasp's torque reference and scale (defaults: its contacts' centroid and
    largest distance), so the ratio compares like with like.

    Parameters
    ----------
    points, normals, mu : one grasp (k contacts)
    subset : (s,) int
        Indices of the kept contacts.
    norm, cone, model, torsion, torque_reference, torque_scale, tolerances
        As in :func:`epsilon`.

    Returns
    -------
    Retention

    Raises
    ------
    InvalidInputError
        The full grasp is not force closure (the ratio is undefined), or bad indices.
    """
    arr = _contacts(points, normals, mu, model, torsion, False, tolerances)
    if arr.batched:
        raise InvalidInputError("retention() takes one grasp")
    idx = np.asarray(subset)
    if (idx.ndim != 1 or idx.size == 0 or idx.dtype.kind not in "iu" or idx.min() < 0
            or idx.max() >= arr.count or len(np.unique(idx)) != len(idx)):
        raise InvalidInputError(
            f"subset must be distinct contact indices in [0, {arr.count}), "
            f"got {np.asarray(subset).tolist()!r}"
        )
    ref, rho = default_torque_frame(arr.points, torque_reference, torque_scale)
    def eps(sel: Any) -> QualityResult:
        return epsilon(
            arr.points[0][sel], arr.normals[0][sel], arr.mu[0][sel], torsion=arr.torsion[0][sel], norm=norm,
            cone=cone, model=arr.model, torque_reference=ref[0], torque_scale=float(rho[0]),
            tolerances=tolerances,
        )

    full = eps(slice(None))
    if not full.value > 0:
        raise InvalidInputError(
            f"the full grasp has epsilon 0 ({full.reason}); the retention ratio is undefined"
        )
    sub = eps(idx)
    return Retention(
        ratio=float(sub.value) / float(full.value), epsilon_subset=float(sub.value),
        epsilon_full=float(full.value), subset=idx.astype(np.int64), torque_reference=ref[0],
        torque_scale=float(rho[0]), norm=norm,
    )


def quality_report(
    doc: Any,
    *,
    mu: float | None = None,
    cone: str = "pyramid:8",
    task: ArrayLike | None = None,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
) -> dict[str, Any]:
    """Every quality metric of a grasp document (:func:`polydactyl.io.read_grasp`), JSON-ready.

    Parameters
    ----------
    doc : GraspDocument
    mu : float, optional
        Overrides the document's friction coefficients.
    cone : str
        3D pyramid model (2D cones are exact).
    task : (D,) float, optional
        Also report :func:`resistance` along this external wrench direction.
    tolerances : Tolerances

    Returns
    -------
    dict
        ``dimension, object, fingers, mu, cone, torque_reference, torque_scale, force_closure, epsilon_l1,
        epsilon_linf, volume_l1, min_singular_value, weakest_direction`` (when closure), ``reason`` (when
        not), ``resistance`` (with ``task``).
    """
    mu_arr = doc.mu if mu is None else np.full(len(doc.points), float(mu))
    model = doc.model
    if model == "frictionless" and np.any(mu_arr > 0):
        model = "hard"
    common: dict[str, Any] = dict(
        model=model, torsion=doc.torsion if model == "soft" else 0.0, cone=cone,
        torque_reference=doc.torque_reference, torque_scale=doc.torque_scale, tolerances=tolerances,
    )
    e1 = epsilon(doc.points, doc.normals, mu_arr, norm="l1", **common)
    try:
        ei_value: float | None = float(epsilon(doc.points, doc.normals, mu_arr, norm="linf", **common).value)
        ei_reason = ""
    except SolverError as exc:  # many contacts: reported, not waited for
        ei_value, ei_reason = None, str(exc)
    vol = volume(doc.points, doc.normals, mu_arr, **common)
    sv = min_singular_value(
        doc.points, doc.normals, mu_arr, model=model, torsion=common["torsion"],
        torque_reference=doc.torque_reference, torque_scale=doc.torque_scale, tolerances=tolerances,
    )
    out: dict[str, Any] = {
        "dimension": int(doc.points.shape[1]),
        "object": doc.object,
        "fingers": int(len(doc.points)),
        "mu": _jsonable_mu(mu_arr),
        "cone": e1.cone,
        "torque_reference": np.asarray(e1.torque_reference).tolist(),
        "torque_scale": float(e1.torque_scale),
        "force_closure": bool(e1.closure),
        "epsilon_l1": float(e1.value),
        "epsilon_linf": ei_value,
        "volume_l1": float(vol.value),
        "min_singular_value": float(sv.value),
    }
    if ei_reason:
        out["epsilon_linf_reason"] = ei_reason
    if e1.value > 0:
        out["weakest_direction"] = np.asarray(e1.weakest_direction).tolist()
    else:
        out["reason"] = e1.reason
    if task is not None:
        r = resistance(doc.points, doc.normals, mu_arr, direction=task, **common)
        out["resistance"] = {"value": float(r.value), "direction": r.details["direction"],
                             "forces": np.asarray(r.forces).tolist()}
    return out


def _jsonable_mu(mu: FloatArray) -> Any:
    m = np.asarray(mu, dtype=np.float64)
    return float(m[0]) if m.size and np.all(m == m[0]) else m.tolist()
