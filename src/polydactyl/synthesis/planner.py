r"""Quality-optimal k-finger frictional grasp planning.

:func:`plan` finds the k-finger hard-contact grasps (k = 2 to 5) of largest Ferrari–Canny epsilon on a
polygon, a mesh or a smooth shape, for a friction coefficient ``mu``:

1. **surface pool**: a dense uniform sample of the boundary (points with inward normals; exact faces or
   analytic normals), indexed by a k-d tree;
2. **candidates**: grasps seeded by *antipodal pairs* (pool pairs whose connecting segment lies inside both
   friction cones, the pairs Dex-Net's sampler looks for) completed by random fingers, and uniformly random
   k-tuples, all scored in batches by the exact epsilon (:func:`polydactyl.epsilon`);
3. **local refinement**: coordinate ascent on the surface: each finger in turn is moved to the best of its
   nearest pool neighbours (then of a wider ring) while epsilon improves, for the best candidates, until the
   budget is spent;
4. **certification**: every returned grasp is re-decided by :func:`polydactyl.force_closure` (same cone) and
   carries its epsilon result.

All epsilons use the object's frame: torques about its centroid, divided by its largest radius.

**Budgets.** The work is counted in *evaluations* (grasps scored): the default budget is
``DEFAULT_EVALUATIONS``, and the same inputs, options and seed give the same grasps, bit for bit, on any
machine at any load. A budget in seconds (``budget=``) is a cap on top of it (or alone, with
``evaluations=None``): it is honoured whatever ``top`` is, and it makes the result depend on the machine's
speed and load.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._typing import FloatArray, IntArray
from ..closure import ClosureResult, force_closure
from ..errors import InfeasibleError, InvalidInputError
from ..fingers import FingerSize, edge_distance, fingertip_clear, min_spacing
from ..objects.base import make_rng
from ..quality import QualityResult, epsilon

__all__ = ["Plan", "PlannedGrasp", "antipodal_pool_pairs", "plan"]


@dataclass(frozen=True)
class PlannedGrasp:
    """One planned grasp.

    Attributes
    ----------
    points, normals : (k, d) float
    epsilon : float
        Ferrari–Canny epsilon (norm and cone as planned) in the object's frame.
    quality : QualityResult
    certificate : ClosureResult
        The foundation's decision on these contacts.
    pool_index : (k,) int
        The pool samples the contacts are.
    edge_distance : (k,) float
        Each contact's distance to the nearest sharp edge of the object (``inf``: none).
    size : FingerSize
        The fingertip radius and clearance the grasp was planned with.
    """

    points: FloatArray
    normals: FloatArray
    epsilon: float
    quality: QualityResult = field(repr=False)
    certificate: ClosureResult = field(repr=False)
    pool_index: IntArray = field(repr=False)
    edge_distance: FloatArray | None = field(default=None, repr=False)
    size: FingerSize = field(default_factory=FingerSize)

    def to_dict(self, obj: str, mu: float, size: FingerSize | None = None) -> dict[str, Any]:
        """The grasp JSON of DESIGN.md with the epsilon (and the finger size it honours)."""
        c = self.certificate
        ed = self.edge_distance if self.edge_distance is not None else np.full(len(self.points), np.inf)
        size = size or self.size
        return {
            "dimension": int(self.points.shape[1]),
            "object": obj,
            "mu": mu,
            "cone": self.quality.cone,
            "torque_reference": np.asarray(self.quality.torque_reference).tolist(),
            "torque_scale": float(self.quality.torque_scale),
            "contacts": [
                {"point": p.tolist(), "normal": n.tolist(), "force": np.asarray(f).tolist(),
                 "edge_distance": float(e) if np.isfinite(e) else None}
                for p, n, f, e in zip(self.points, self.normals, np.asarray(c.forces), ed, strict=True)
            ],
            **size.to_dict(),
            "min_spacing": float(min_spacing(self.points)),
            "equilibrium": bool(c.equilibrium),
            "force_closure": bool(c.closure),
            "margin": float(c.margin),
            "epsilon": self.epsilon,
            "executable": bool(c.closure) and self.epsilon >= _EXECUTABLE,
            "norm": self.quality.norm,
            "weakest_direction": np.asarray(self.quality.weakest_direction).tolist(),
        }


@dataclass(frozen=True)
class Plan:
    """The ranked result of :func:`plan`.

    Attributes
    ----------
    grasps : list of PlannedGrasp
        Best first; every one certified force closure.
    object : str
    fingers : int
    mu : float
    norm, cone : str
    evaluated : int
        Grasps whose epsilon was computed.
    seconds : float
    pool : int
        Surface samples in the pool.
    history : list of (float, float)
        ``(seconds, best epsilon so far)`` whenever the best improved.
    size : FingerSize
        The fingertip radius and edge clearance every grasp honours.
    capped : bool
        True when the time cap (``budget``) ended the search before its evaluation budget: the result then
        depends on the machine's speed and load.
    table : Table or None
        The support plane every contact was kept reachable above (:mod:`polydactyl.table`).
    """

    grasps: list[PlannedGrasp]
    object: str
    fingers: int
    mu: float
    norm: str
    cone: str
    evaluated: int
    seconds: float
    pool: int
    history: list[tuple[float, float]]
    size: FingerSize = field(default_factory=FingerSize)
    capped: bool = False
    table: Any = None

    @property
    def best(self) -> PlannedGrasp:
        """The grasp of largest epsilon."""
        return self.grasps[0]

    def to_dict(self) -> dict[str, Any]:
        """``{"object", "fingers", "mu", ..., "results": [grasp JSON with epsilon, ...]}``."""
        return {
            "object": self.object, "fingers": self.fingers, "mu": self.mu, "norm": self.norm,
            "cone": self.cone, "evaluated": self.evaluated, "seconds": self.seconds, "pool": self.pool,
            "capped": self.capped, **self.size.to_dict(),
            **({} if self.table is None else {"table": self.table.to_dict()}),
            "results": [g.to_dict(self.object, self.mu, self.size) for g in self.grasps],
        }


def antipodal_pool_pairs(
    points: FloatArray, normals: FloatArray, mu: float, n_pairs: int, rng: np.random.Generator,
    tries: int = 20,
) -> IntArray:
    """Random pool pairs whose connecting segment lies inside both friction cones (rejection sampling).

    Returns
    -------
    (m, 2) int
        ``m <= n_pairs`` index pairs.
    """
    cos_a = float(np.cos(np.arctan(mu)))
    n = len(points)
    out: list[IntArray] = []
    have = 0
    for _ in range(tries):
        m = 8 * n_pairs
        i = rng.integers(0, n, size=m)
        j = rng.integers(0, n, size=m)
        d = points[j] - points[i]
        ln = np.linalg.norm(d, axis=1)
        ok = ln > 0
        d[ok] /= ln[ok, None]
        ok &= np.einsum("ij,ij->i", d, normals[i]) >= cos_a
        ok &= -np.einsum("ij,ij->i", d, normals[j]) >= cos_a
        got = np.c_[i[ok], j[ok]]
        out.append(got)
        have += len(got)
        if have >= n_pairs:
            break
    if not out:
        return np.zeros((0, 2), dtype=np.int64)
    return np.concatenate(out)[:n_pairs].astype(np.int64)


_EXECUTABLE = 0.02  # polydactyl.quality.EXECUTABLE_EPSILON (not imported here: quality is heavy)

DEFAULT_EVALUATIONS = 5_000
"""Grasps the planner scores by default (candidates take a third, refinement the rest)."""


def _validate(fingers: Any, mu: Any, top: Any, budget: Any, dim: int) -> None:
    if isinstance(fingers, bool) or not isinstance(fingers, (int, np.integer)) or not 2 <= fingers <= 5:
        raise InvalidInputError(f"fingers must be an integer from 2 to 5, got {fingers!r}")
    from .._validate import integer, real_scalar

    real_mu = isinstance(mu, (int, float, np.floating)) and not isinstance(mu, (bool, np.bool_))
    if not real_mu or not np.isfinite(mu) or mu <= 0:
        raise InvalidInputError(
            f"mu must be a positive finite number (frictional grasps; for frictionless grips use grip()), "
            f"got {mu!r}"
        )
    real_scalar(mu, "mu", hi=1e6)
    integer(top, "top", lo=1, hi=1_000_000)
    if budget is not None:
        real_scalar(budget, "budget (seconds)", lo=0.0, lo_open=True)
        if budget > 86_400:
            raise InvalidInputError(f"budget is at most a day (86400 s), got {budget!r}: split the work")
    if dim == 3 and fingers == 2:
        raise InvalidInputError(
            "two hard point contacts are never force closure in 3D (nothing resists torque about the line "
            "through them): use --fingers 3 or more"
        )


def plan(
    obj: Any,
    fingers: int = 3,
    mu: float = 0.5,
    *,
    top: int = 5,
    budget: float | None = None,
    evaluations: int | None = DEFAULT_EVALUATIONS,
    norm: str = "l1",
    cone: str = "pyramid:8",
    pool: int | None = None,
    seed: int = 0,
    finger_radius: float | None = None,
    clearance: float | None = None,
    table: Any = None,
) -> Plan:
    """Plan the best k-finger frictional grasps on an object by epsilon.

    Parameters
    ----------
    obj : Polygon, Mesh, Curve, Surface or str
        The object (a spec string or path is loaded).
    fingers : int
        2 to 5 (3D needs at least 3).
    mu : float
        Friction coefficient (> 0) of every contact.
    top : int
        How many distinct grasps to return.
    budget : float, optional
        A cap in seconds (candidates take about a third, refinement the rest; the final certification is
        inside it). Results then depend on the machine's speed and load.
    evaluations : int, optional
        Grasps to score (default ``DEFAULT_EVALUATIONS``; candidates take a third, refinement the rest):
        deterministic. ``None`` with a ``budget`` plans by time alone.
    norm : {"l1", "linf"}
        The epsilon being maximised.
    cone : str
        Pyramid model in 3D (ignored in 2D, where the cone is exact).
    pool : int, optional
        Surface samples; default 4,000 in 2D, 20,000 in 3D.
    seed : int
    finger_radius : float, optional
        Fingertip radius: no two contacts closer than ``2 finger_radius``. Default (``None``): 4% of the
        object's largest radius, as on the command line (:mod:`polydactyl.fingers`); ``0`` gives the papers'
        point fingers.
    clearance : float, optional
        No contact closer than this to a sharp edge (:mod:`polydactyl.fingers`; default: the finger
        radius): the pool keeps only the samples that clear the edges. Zero lets epsilon-optimal contacts
        run to the faces' borders, where torque arms are longest.
    table : Table, str or sequence, optional
        A support plane under the object (:func:`polydactyl.table.table_for`: ``"stable"``, ``"stable:K"``,
        an up direction, ...): the pool keeps only contacts a fingertip can reach with the object on it.

    Returns
    -------
    Plan

    Raises
    ------
    InvalidInputError
        Bad arguments (including 2 fingers in 3D).
    InfeasibleError
        No force-closure grasp found within the budget.
    """
    from scipy.spatial import cKDTree

    from .._validate import integer
    from ..objects import load

    obj = load(obj)
    dim = int(obj.dimension)
    _validate(fingers, mu, top, budget, dim)
    if evaluations is not None:
        evaluations = integer(evaluations, "evaluations", lo=1, hi=10**9)
    elif budget is None:
        raise InvalidInputError("give a budget: evaluations (deterministic) or budget (seconds), or both")
    cap = float("inf") if budget is None else float(budget)
    limit = float("inf") if evaluations is None else float(evaluations)
    k = int(fingers)
    mu = float(mu)
    rng = make_rng(seed)
    t0 = time.perf_counter()
    npool = int(pool) if pool is not None else (4000 if dim == 2 else 20000)
    size = FingerSize.resolve(obj, finger_radius, clearance)
    P, Nn = obj.sample_boundary(npool, seed=rng)
    ed = edge_distance(obj, P, size.sharp_angle) if hasattr(obj, "vertices") else np.full(len(P), np.inf)
    if size.clearance > 0:
        ok = ed >= size.clearance
        if not ok.any():
            raise InfeasibleError(
                f"no boundary point of {getattr(obj, 'name', 'the object')} is {size.clearance:.3g} from its "
                "sharp edges; lower clearance"
            )
        P, Nn, ed = P[ok], Nn[ok], ed[ok]
        npool = len(P)
    if size.radius > 0 and hasattr(obj, "vertices"):
        # the fingertip ball must fit at the contact (not reach into a concave corner, an overhang, a gap)
        ok = fingertip_clear(obj, P, Nn, size.radius)
        if not ok.any():
            raise InfeasibleError(
                f"no boundary point of {getattr(obj, 'name', 'the object')} has room for a fingertip of "
                f"radius {size.radius:.3g} (every ball touching the surface there reaches into the object); "
                "lower finger_radius"
            )
        P, Nn, ed = P[ok], Nn[ok], ed[ok]
        npool = len(P)
    from ..table import table_for

    tab = table_for(obj, table)
    if tab is not None:
        ok = tab.reachable(P, Nn, size.radius, tol=1e-9 * float(obj.largest_radius))
        if not ok.any():
            raise InfeasibleError(f"no boundary point of {getattr(obj, 'name', 'the object')} can be reached "
                                  "above the table")
        P, Nn, ed = P[ok], Nn[ok], ed[ok]
        npool = len(P)
    tree = cKDTree(P)
    c0 = np.asarray(obj.centroid, dtype=np.float64)
    rho = float(obj.largest_radius)
    evaluated = 0
    best_eps = 0.0
    history: list[tuple[float, float]] = []
    cost = [0.0, 0]  # seconds and grasps of batched epsilon calls

    def score(idx: IntArray) -> FloatArray:
        nonlocal evaluated, best_eps
        # a grasp using one pool sample twice is a duplicate contact: score it 0 instead of raising
        srt = np.sort(idx, axis=1)
        dup = np.any(srt[:, 1:] == srt[:, :-1], axis=1)
        if size.radius > 0:
            Q = P[idx]
            gap = np.linalg.norm(Q[:, :, None] - Q[:, None, :], axis=-1)
            gap[:, np.arange(k), np.arange(k)] = np.inf
            dup |= gap.min(axis=(1, 2)) < 2 * size.radius
        val = np.zeros(len(idx))
        good = np.flatnonzero(~dup)
        if len(good):
            te = time.perf_counter()
            q = epsilon(P[idx[good]], Nn[idx[good]], mu, norm=norm, cone=cone,  # type: ignore[arg-type]
                        torque_reference=c0, torque_scale=rho)
            val[good] = np.asarray(q.value)
            if len(good) >= 64:  # batches as large as the final one: the per-grasp cost it will have
                cost[0] += time.perf_counter() - te
                cost[1] += len(good)
        evaluated += len(idx)
        m = float(val.max()) if len(val) else 0.0
        if m > best_eps:
            best_eps = m
            history.append((time.perf_counter() - t0, m))
        return val

    # ---- candidates
    keep = max(4 * top, 16)
    found: dict[tuple[int, ...], float] = {}
    capped = False
    t_cand = t0 + cap / 3.0
    batch = 256
    while True:
        half = batch // 2
        pairs = antipodal_pool_pairs(P, Nn, mu, half, rng)
        rest = rng.integers(0, npool, size=(len(pairs), k - 2)) if k > 2 else np.zeros((len(pairs), 0), int)
        seeded = np.concatenate([pairs, rest], axis=1) if len(pairs) else np.zeros((0, k), dtype=np.int64)
        rnd = rng.integers(0, npool, size=(batch - len(seeded), k))
        idx = np.concatenate([seeded, rnd]).astype(np.int64)
        val = score(idx)
        for row, v in zip(idx, val, strict=True):
            if v > 0:
                found[tuple(sorted(int(x) for x in row))] = float(v)
        if found and (evaluated >= limit / 3.0 or time.perf_counter() >= t_cand):
            capped = evaluated < limit / 3.0
            break
        if not found and (evaluated >= limit or time.perf_counter() >= t0 + cap):
            used = f"{evaluated} evaluations" if evaluated >= limit else f"{cap:g} s ({evaluated} tried)"
            raise InfeasibleError(
                f"no force-closure {k}-finger grasp found on {getattr(obj, 'name', 'the object')} with "
                f"mu={mu} in {used}; raise mu, the budget (evaluations or seconds) or the finger count"
            )
    ranked = sorted(found.items(), key=lambda kv: -kv[1])[:keep]

    # ---- refinement: coordinate ascent over pool neighbours (the final certification's share of the time
    # is kept back: an epsilon and a closure decision per returned grasp, at the measured batched cost)
    per = cost[0] / cost[1] if cost[1] else 1e-3
    t_end = t0 + cap - 3.0 * per * min(top, len(ranked))

    def spent() -> bool:
        nonlocal capped
        if evaluated >= limit:
            return True
        if time.perf_counter() >= t_end:
            capped = True
            return True
        return False

    refined: dict[tuple[int, ...], float] = {}
    nn = min(17, npool)
    for key, val0 in ranked:
        if spent():
            refined.setdefault(key, val0)
            continue
        cur = np.array(key, dtype=np.int64)
        cur_v = val0
        improved = True
        ring = 0
        while improved and not spent():
            improved = False
            for j in range(k):
                _, nb = tree.query(P[cur[j]], k=nn if ring == 0 else min(4 * nn, npool))
                nb = np.atleast_1d(nb)[1:]
                if ring:
                    nb = nb[nn - 1:]
                cand = np.repeat(cur[None], len(nb), axis=0)
                cand[:, j] = nb
                v = score(cand)
                b = int(np.argmax(v))
                if v[b] > cur_v * (1 + 1e-12):
                    cur, cur_v = cand[b], float(v[b])
                    improved = True
            if not improved and ring == 0:
                ring, improved = 1, True
            elif improved:
                ring = 0
        refined[tuple(sorted(int(x) for x in cur))] = cur_v
    for kk, vv in ranked:
        refined.setdefault(kk, vv)
    final = sorted(refined.items(), key=lambda kv: -kv[1])[:top]

    # certification, batched: one epsilon and one closure decision over all returned grasps
    grasps = []
    sel = np.array([key for key, _ in final], dtype=np.int64).reshape(-1, k)
    qb = epsilon(P[sel], Nn[sel], mu, norm=norm, cone=cone,  # type: ignore[arg-type]
                 torque_reference=c0, torque_scale=rho)
    cb = force_closure(P[sel], Nn[sel], mu, cone=cone, torque_reference=c0, torque_scale=rho)
    for r, idx in enumerate(sel):
        if not bool(np.atleast_1d(cb.closure)[r]) or not float(np.atleast_1d(qb.value)[r]) > 0:
            continue
        q, cert = qb[r], cb[r]
        grasps.append(PlannedGrasp(P[idx].copy(), Nn[idx].copy(), float(q.value), q, cert, idx,
                                   ed[idx].copy(), size))
    if not grasps:
        raise InfeasibleError(f"no certified force-closure grasp on {getattr(obj, 'name', 'the object')}")
    return Plan(
        grasps=grasps, object=str(getattr(obj, "name", "object")), fingers=k, mu=mu, norm=norm,
        cone=grasps[0].quality.cone, evaluated=evaluated, seconds=time.perf_counter() - t0, pool=npool,
        history=history, size=size, capped=capped, table=tab,
    )
