r"""H-polytopes: output-sensitive projection by the outer cut method (any dimension) or the inner hull (low).

Both project a bounded polytope ``{y : A y <= b}`` onto some of its coordinates ``z = y[keep]`` (the others,
``w``, are eliminated) and return the projection ``P`` in both representations. Both work in proportion to
the output, never enumerating the vertices of the polytope being projected (which is what makes cdd /
pypoman's vertex route blow up on the Ponce regions: 113,016 lifted vertices for an icosahedron quadruple).

``inner``
    An inner polytope (the hull of support points, qhull) grows until every facet is confirmed by one support
    LP. Qhull triangulates, so it suits outputs of up to about four dimensions.

``outer``
    An outer polytope ``O`` (first the bounding box), kept in both representations by the double-description
    update, shrinks by cuts until every vertex of ``O`` lies in ``P``. For a vertex ``v`` of ``O`` one LP
    shoots the ray from an interior point ``c`` of ``P`` towards ``v``:

    .. math:: t^* = \max t \quad\text{s.t.}\quad A_w w + t\, A_z (v - c) \le b - A_z c,\ t \le 1.

    ``t* = 1``: ``v`` is in ``P``, and being a vertex of ``O`` ⊇ ``P`` it is a vertex of ``P``. ``t* < 1``:
    the LP's dual ``lambda >= 0`` has ``lambda^T A_w = 0`` — a valid inequality ``(A_z^T lambda) . z <=
    lambda^T b`` of ``P`` (Farkas), tight at the exit point and violated by ``v``: the cut. When every vertex
    of ``O`` is in ``P``, ``O = conv(vertices) ⊆ P ⊆ O``. The cuts that are not facets (the box's sides,
    supporting planes through lower faces) are dropped at the end by the rank of their incident vertices.
    Each LP has ``len(w) + 1`` variables, starts feasible at the lifted Chebyshev centre (no phase one) and is
    solved by the numba tableau simplex, its dual checked (HiGHS if the check fails). ``O`` keeps its edge
    graph: a cut puts a new vertex on every edge it crosses, and new edges appear only among the vertices on
    the cut, a pair being an edge when its common tight inequalities have rank ``d - 1``.

Measured (benchmarks/projection.py): the same facets and vertices as cdd, brute force and qhull on every
case where those are right, faster than cdd from 2-D on; the icosahedron's four-finger region with 8-sided
pyramids (934 facets, 50,753 vertices in 8-D) in about a minute, where cdd's redundancy removal fails.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ._jit import njit
from ._simplex import _run_simplex
from ._typing import ArrayLike, FloatArray, IntArray
from ._validate import make_rng
from .errors import InvalidInputError

__all__ = ["Projection", "project_polytope"]


@dataclass(frozen=True)
class Projection:
    """The projection of a polytope onto some of its coordinates, in both representations.

    Attributes
    ----------
    A, b : (m, d), (m,) float
        Facets ``A z <= b`` (unit rows) of the projection in the kept coordinates.
    vertices : (v, d) float
    lps : int
        LPs solved: about one per facet and one per vertex of the output.
    method : str
        ``"inner"`` or ``"outer"``.
    """

    A: FloatArray
    b: FloatArray
    vertices: FloatArray
    lps: int
    method: str = "inner"

    def contains(self, z: ArrayLike, tol: float = 1e-9) -> Any:
        """Whether the points ``z`` (``(d,)`` or ``(..., d)``) lie in the projection (``A z <= b + tol``)."""
        q = np.asarray(z, dtype=np.float64)
        if q.shape[-1:] != (self.A.shape[1],):
            raise InvalidInputError(f"points must have {self.A.shape[1]} coordinates, got shape {q.shape}")
        return np.all(q @ self.A.T <= self.b + tol * max(1.0, float(np.abs(self.b).max())), axis=-1)


# --- the ray LP (numba) ------------------------------------------------------------------------------------


@njit()
def _origin_lp(M: FloatArray, h: FloatArray, c: FloatArray, T: FloatArray, basis: IntArray, x: FloatArray,
               lam: FloatArray, piv_tol: float, opt_tol: float) -> int:  # pragma: no cover - numba
    """Max ``c . x`` s.t. ``M x <= h`` (``h >= 0``: the origin is feasible, no phase one), ``x`` free.

    Columns ``x+``, ``x-``, the slacks; the slack basis is feasible. Writes the maximiser into ``x`` and the
    duals of the rows (the slacks' reduced costs) into ``lam``; returns the simplex status. ``T`` and
    ``basis`` are work arrays of shape ``(m + 1, 2 n + m + 1)`` and ``(m,)``.
    """
    m, n = M.shape
    ncol = 2 * n + m
    T[:, :] = 0.0
    for i in range(m):
        for j in range(n):
            T[i, j] = M[i, j]
            T[i, n + j] = -M[i, j]
        T[i, 2 * n + i] = 1.0
        T[i, ncol] = h[i]
        basis[i] = 2 * n + i
    for j in range(n):
        T[m, j] = -c[j]
        T[m, n + j] = c[j]
    st = _run_simplex(T, basis, m, ncol, opt_tol, piv_tol, 50 * (m + ncol))
    x[:] = 0.0
    for i in range(m):
        bj = basis[i]
        if bj < n:
            x[bj] += T[i, ncol]
        elif bj < 2 * n:
            x[bj - n] -= T[i, ncol]
    for i in range(m):
        lam[i] = T[m, 2 * n + i]
    return st


@njit()
def _ray_batch(Aw: FloatArray, G: FloatArray, h: FloatArray, piv_tol: float, opt_tol: float
               ) -> tuple[FloatArray, FloatArray, IntArray]:  # pragma: no cover - numba
    """For each row ``g`` of ``G``: max t s.t. ``Aw w + t g <= h`` (h >= 0), ``t <= 1``; (t*, lambda, status).

    ``lambda`` are the duals of the ``Aw`` rows at the optimum.
    """
    m, e = Aw.shape
    k = G.shape[0]
    M = np.zeros((m + 1, e + 1))
    M[:m, :e] = Aw
    M[m, e] = 1.0
    hh = np.zeros(m + 1)
    hh[:m] = h
    hh[m] = 1.0
    c = np.zeros(e + 1)
    c[e] = 1.0
    T = np.zeros((m + 2, 2 * (e + 1) + m + 2))
    basis = np.zeros(m + 1, dtype=np.int64)
    x = np.zeros(e + 1)
    lam = np.zeros(m + 1)
    ts = np.zeros(k)
    lams = np.zeros((k, m))
    status = np.zeros(k, dtype=np.int64)
    for r in range(k):
        for i in range(m):
            M[i, e] = G[r, i]
        status[r] = _origin_lp(M, hh, c, T, basis, x, lam, piv_tol, opt_tol)
        ts[r] = x[e]
        lams[r] = lam[:m]
    return ts, lams, status


@njit()
def _lp_from_origin(M: FloatArray, h: FloatArray, C: FloatArray, piv_tol: float, opt_tol: float
                    ) -> tuple[FloatArray, FloatArray, IntArray]:  # pragma: no cover - numba
    """:func:`_origin_lp` for each row of ``C``: (maximisers, row duals, status)."""
    m, n = M.shape
    k = C.shape[0]
    T = np.zeros((m + 1, 2 * n + m + 1))
    basis = np.zeros(m, dtype=np.int64)
    xs = np.zeros((k, n))
    lams = np.zeros((k, m))
    status = np.zeros(k, dtype=np.int64)
    for r in range(k):
        status[r] = _origin_lp(M, h, C[r], T, basis, xs[r], lams[r], piv_tol, opt_tol)
    return xs, lams, status


def _solve_from_origin(M: FloatArray, h: FloatArray, C: FloatArray) -> FloatArray:
    """:func:`_lp_from_origin`, each answer checked by strong duality (else HiGHS): the maximisers."""
    from scipy.optimize import linprog

    xs, lams, st = _lp_from_origin(M, h, C, 1e-11, 1e-11)
    sc = max(1.0, float(np.abs(h).max()))
    for r in range(len(C)):
        x, lam = xs[r], lams[r]
        ok = st[r] == 0 and np.all(lam >= -1e-9) and np.all(M @ x <= h + 1e-9 * sc) and \
            np.abs(lam @ M - C[r]).max() <= 1e-9 * max(1.0, float(np.abs(lam).sum())) and \
            abs(lam @ h - C[r] @ x) <= 1e-9 * sc * max(1.0, float(np.abs(lam).sum()))
        if not ok:
            res: Any = linprog(-C[r], A_ub=M, b_ub=h, bounds=[(None, None)] * M.shape[1], method="highs")
            if res.status != 0:
                raise InvalidInputError("the polytope is empty or unbounded (the LP failed)")
            xs[r] = res.x
    return xs


@njit()
def _popcount(x: np.uint64) -> int:  # pragma: no cover - numba
    x = x - ((x >> np.uint64(1)) & np.uint64(0x5555555555555555))
    x = (x & np.uint64(0x3333333333333333)) + ((x >> np.uint64(2)) & np.uint64(0x3333333333333333))
    x = (x + (x >> np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
    return int((x * np.uint64(0x0101010101010101)) >> np.uint64(56))


@njit()
def _common_rank(bits: Any, p: int, q: int, A_in: FloatArray, d: int, tol: float, rows: FloatArray
                 ) -> int:  # pragma: no cover - numba
    """Rank (up to d - 1) of the inequalities tight at both p and q (modified Gram-Schmidt, unit rows)."""
    nw = bits.shape[1]
    rank = 0
    for w in range(nw):
        x = bits[p, w] & bits[q, w]
        j = 0
        while x != np.uint64(0):
            if x & np.uint64(1):
                r = 64 * w + j
                for u in range(d):
                    rows[rank, u] = A_in[r, u]
                for t in range(rank):
                    dot = 0.0
                    for u in range(d):
                        dot += rows[rank, u] * rows[t, u]
                    for u in range(d):
                        rows[rank, u] -= dot * rows[t, u]
                nrm = 0.0
                for u in range(d):
                    nrm += rows[rank, u] * rows[rank, u]
                nrm = np.sqrt(nrm)
                if nrm > tol:
                    for u in range(d):
                        rows[rank, u] /= nrm
                    rank += 1
                    if rank == d - 1:
                        return rank
            x = x >> np.uint64(1)
            j += 1
    return rank


@njit()
def _new_edges(cand: IntArray, bits: Any, A_in: FloatArray, d: int, tol: float
               ) -> tuple[IntArray, IntArray]:  # pragma: no cover - numba
    """The pairs of ``cand`` that are edges: d - 1 common tight inequalities (popcount) of rank d - 1."""
    nw = bits.shape[1]
    rows = np.empty((d, d))
    out_p = []
    out_q = []
    for a in range(len(cand)):
        p = cand[a]
        for c in range(a + 1, len(cand)):
            q = cand[c]
            cnt = 0
            for w in range(nw):
                cnt += _popcount(bits[p, w] & bits[q, w])
            if cnt >= d - 1 and _common_rank(bits, p, q, A_in, d, tol, rows) == d - 1:
                out_p.append(p)
                out_q.append(q)
    return np.array(out_p, dtype=np.int64), np.array(out_q, dtype=np.int64)


def _outer(A: FloatArray, b: FloatArray, kp: IntArray, tol: float, max_lps: int) -> Projection:
    from scipy.optimize import linprog

    m, nvar = A.shape
    d = len(kp)
    el = np.setdiff1d(np.arange(nvar), kp)
    Az, Aw = A[:, kp], A[:, el]
    lps = 0

    def lp(c: FloatArray, A_ub: FloatArray, b_ub: FloatArray, bounds: Any = None) -> Any:
        nonlocal lps
        lps += 1
        res: Any = linprog(c, A_ub=A_ub, b_ub=b_ub, bounds=bounds or [(None, None)] * len(c), method="highs")
        if res.status == 3:
            raise InvalidInputError("the polytope is unbounded in a kept direction")
        if res.status != 0:
            raise InvalidInputError("the polytope is empty")
        return res

    # the lifted Chebyshev centre (from the feasible point (0, min b)), then the bounding box from it;
    # cap rows |y| <= big detect unboundedness
    big = 1e6 * max(1.0, float(np.abs(b).max()))
    r0 = min(float(b.min()), 0.0)
    eye0 = np.hstack([np.eye(nvar), np.zeros((nvar, 1))])
    M = np.vstack([np.hstack([A, np.ones((m, 1))]), np.r_[np.zeros(nvar), 1.0][None, :], eye0, -eye0])
    h0 = np.r_[b - r0, big - r0, np.full(2 * nvar, big)]
    sol = _solve_from_origin(M, h0, np.r_[np.zeros(nvar), 1.0][None, :])[0]
    lps += 1
    if r0 + sol[-1] <= 1e-12 * max(1.0, float(np.abs(sol[:-1]).max())):
        if r0 + sol[-1] < -1e-9:
            raise InvalidInputError("the polytope is empty")
        raise InvalidInputError("the polytope has no interior (implicit equalities): eliminate them "
                                "first, or use method='inner'")
    y0 = sol[:nvar]
    h = np.maximum(b - A @ y0, 0.0)
    Mb = np.vstack([A, np.eye(nvar), -np.eye(nvar)])
    hb = np.r_[h, np.full(2 * nvar, big)]
    Cb = np.zeros((2 * d, nvar))
    Cb[np.arange(d), kp] = 1.0
    Cb[d + np.arange(d), kp] = -1.0
    Y = _solve_from_origin(Mb, hb, Cb)
    lps += 2 * d
    if np.abs(Y).max() >= 0.5 * big:
        raise InvalidInputError("the polytope is unbounded in a kept direction")
    hi = y0[kp] + Y[np.arange(d), kp]
    lo = y0[kp] + Y[d + np.arange(d), kp]
    scale = max(float(np.abs(np.r_[lo, hi]).max()), 1.0)
    if np.any(hi - lo <= 1e-9 * scale):
        raise InvalidInputError("the projection is not full-dimensional in the kept coordinates")
    cen = y0[kp]

    # O = the box: its vertices, incidences, inequalities and edges (corners one bit apart)
    corners = ((np.arange(2 ** d)[:, None] >> np.arange(d)) & 1).astype(bool)
    outer = _Outer(np.where(corners, hi, lo), np.hstack([corners, ~corners]),
                   np.vstack([np.eye(d), -np.eye(d)]), np.r_[hi, -lo], tol * scale)
    for i in range(2 ** d):
        outer.adj[i] = {i ^ (1 << j) for j in range(d)}
    while True:
        todo = np.flatnonzero(outer.alive[:outer.n] & ~outer.confirmed[:outer.n])
        if len(todo) == 0:
            break
        if lps + len(todo) > max_lps:
            raise InvalidInputError(f"the projection needs more than {max_lps} LPs (too large an output)")
        V = outer.X[todo]
        G = (V - cen) @ Az.T
        ts, lams, st = _ray_batch(Aw, G, h, 1e-11, 1e-11)
        lps += len(todo)
        # checks and cuts, vectorised; rows the numba simplex got wrong go to HiGHS
        lsum = np.maximum(1.0, np.abs(lams).sum(axis=1))
        bad = (st != 0) | (lams.min(axis=1, initial=0.0) < -1e-9) | \
            (np.abs(lams @ Aw).max(axis=1, initial=0.0) > 1e-8 * lsum)
        for r in np.flatnonzero(bad):
            r_ = lp(np.r_[np.zeros(len(el)), -1.0], np.hstack([Aw, G[r][:, None]]), h,
                    [(None, None)] * len(el) + [(None, 1.0)])
            ts[r] = -r_.fun
            lams[r] = -np.asarray(r_.ineqlin.marginals)
        inside = (1.0 - ts) * np.linalg.norm(V - cen, axis=1) <= 10 * outer.eps  # v is in P (tolerance)
        lams = np.maximum(lams, 0.0)
        Acut = lams @ Az
        na = np.linalg.norm(Acut, axis=1)
        if np.any(~inside & (na <= 1e-12)):
            raise InvalidInputError("numerical trouble: a degenerate cut (rescale the polytope)")
        na = np.where(inside, 1.0, na)
        Acut /= na[:, None]
        bcut = (lams @ b) / na
        depth = np.einsum("ij,ij->i", V, Acut) - bcut
        inside |= depth <= outer.eps  # the exit point is v itself, to within the tolerance
        outer.confirmed[todo[inside]] = True
        cuts = [(float(depth[r]), int(todo[r]), Acut[r], float(bcut[r])) for r in np.flatnonzero(~inside)]
        # deepest cuts first; a cut whose vertex an earlier one removed waits for the next round
        for _, v_id, a, beta in sorted(cuts, key=lambda c_: -c_[0]):
            if outer.alive[v_id]:
                outer.cut(a, beta)
    # facets: the inequalities whose incident vertices span a hyperplane
    X, Z = outer.vertices()
    keep = []
    for j in range(outer.m):
        Pj = X[Z[:, j]]
        if len(Pj) >= d and np.linalg.matrix_rank(Pj[1:] - Pj[0], tol=1e-7 * scale) == d - 1:
            keep.append(j)
    Af, bf = outer.A[keep], outer.b[keep]
    o = np.lexsort(np.c_[Af, bf].T[::-1])
    return Projection(Af[o], bf[o], X, lps, "outer")


class _Outer:
    """The outer polytope in both representations, with its edge graph (double description).

    Vertices live in slots that are never reused (``alive`` marks the current ones); incidences are bitsets,
    64 inequalities to a word; ``adj`` holds each vertex's neighbours. A cut removes the vertices beyond it,
    puts a new vertex on every edge that crosses it, and finds the new edges among the vertices on the cut
    (new ones and old ones it passes through) by the rank of their common tight inequalities: an edge of
    ``O ∩ H`` between two vertices not both on ``H`` is an edge of ``O`` already.
    """

    def __init__(self, X: FloatArray, Z: Any, A: FloatArray, b: FloatArray, eps: float) -> None:
        nv, d = X.shape
        self.eps = eps
        self.n = nv
        self.X = np.zeros((max(1024, 4 * nv), d))
        self.X[:nv] = X
        self.bits = np.zeros((len(self.X), max(4, (Z.shape[1] + 63) // 64 * 2)), dtype=np.uint64)
        packed = np.packbits(Z, axis=1, bitorder="little")
        packed = np.pad(packed, ((0, 0), (0, (-packed.shape[1]) % 8)))
        self.bits[:nv, : packed.shape[1] // 8] = np.ascontiguousarray(packed).view(np.uint64)
        self.A = np.zeros((64 * self.bits.shape[1], d))
        self.A[: len(A)] = A
        self.b = np.zeros(len(self.A))
        self.b[: len(b)] = b
        self.m = len(A)
        self.alive = np.zeros(len(self.X), dtype=bool)
        self.alive[:nv] = True
        self.confirmed = np.zeros(len(self.X), dtype=bool)
        self.adj: dict[int, set[int]] = {}

    def _grow(self, nv: int) -> None:
        if self.n + nv > len(self.X):
            cap = 2 * (self.n + nv)
            for name in ("X", "bits", "alive", "confirmed"):
                old = getattr(self, name)
                new = np.zeros((cap, *old.shape[1:]), dtype=old.dtype)
                new[: self.n] = old[: self.n]
                setattr(self, name, new)
        if self.m + 1 > len(self.A):
            bits = np.zeros((len(self.bits), 2 * self.bits.shape[1]), dtype=np.uint64)
            bits[:, : self.bits.shape[1]] = self.bits
            self.bits = bits
            self.A = np.vstack([self.A, np.zeros_like(self.A)])
            self.b = np.r_[self.b, np.zeros_like(self.b)]

    def vertices(self) -> tuple[FloatArray, Any]:
        """The current vertices and their incidences (bool, one column per inequality)."""
        idx = np.flatnonzero(self.alive[: self.n])
        Z = np.unpackbits(self.bits[idx].view(np.uint8), axis=1, bitorder="little")[:, : self.m].astype(bool)
        return self.X[idx].copy(), Z

    def cut(self, a: FloatArray, beta: float) -> None:
        """One double-description step: ``O ∩ {a . z <= beta}``."""
        idx = np.flatnonzero(self.alive[: self.n])
        s_alive = self.X[idx] @ a - beta
        plus = idx[s_alive > self.eps]
        if len(plus) == 0:
            return
        s = np.zeros(self.n)
        s[idx] = s_alive
        zero = idx[np.abs(s_alive) <= self.eps]
        self._grow(sum(len(self.adj[p]) for p in plus.tolist()))
        j = self.m
        self.A[j], self.b[j] = a, beta
        self.m += 1
        word, bit = j // 64, np.uint64(1) << np.uint64(j % 64)
        P_, Q_ = [], []
        for p in plus.tolist():
            for q in self.adj[p]:
                if s[q] < -self.eps:  # the edge crosses the cut: a new vertex on it, joined to q
                    P_.append(p)
                    Q_.append(q)
        P, Q = np.array(P_, dtype=np.int64), np.array(Q_, dtype=np.int64)
        W = np.arange(self.n, self.n + len(P))
        self.n += len(P)
        t = (-s[Q] / (s[P] - s[Q]))[:, None]
        self.X[W] = self.X[Q] + t * (self.X[P] - self.X[Q])
        self.bits[W] = self.bits[P] & self.bits[Q]
        self.bits[W, word] |= bit
        self.alive[W] = True
        for w, q in zip(W.tolist(), Q_, strict=True):
            self.adj[w] = {q}
            self.adj[q].add(w)
        for p in plus.tolist():
            for q in self.adj.pop(p):
                if q in self.adj:
                    self.adj[q].discard(p)
            self.alive[p] = False
        self.bits[zero, word] |= bit
        cand = np.r_[zero, W]
        ep, eq = _new_edges(cand, self.bits, self.A, self.X.shape[1], 1e-6)
        for p, q in zip(ep.tolist(), eq.tolist(), strict=True):
            self.adj[p].add(q)
            self.adj[q].add(p)


def _inner(A: FloatArray, b: FloatArray, kp: IntArray, tol: float, seed: int, max_lps: int) -> Projection:
    from scipy.optimize import linprog
    from scipy.spatial import ConvexHull

    nvar = A.shape[1]
    d = len(kp)
    lps = 0

    def support(c: FloatArray) -> FloatArray:
        nonlocal lps
        if lps >= max_lps:
            raise InvalidInputError(f"the projection needs more than {max_lps} LPs (too large an output)")
        full = np.zeros(nvar)
        full[kp] = c
        res: Any = linprog(-full, A_ub=A, b_ub=b, bounds=[(None, None)] * nvar, method="highs")
        lps += 1
        if res.status == 3:
            raise InvalidInputError("the polytope is unbounded in a kept direction")
        if res.status != 0:
            raise InvalidInputError("the polytope is empty")
        return np.asarray(res.x)[kp]

    rng = make_rng(seed)
    pts = [support(s_ * np.eye(d)[j]) for j in range(d) for s_ in (1.0, -1.0)]
    pts += [support(rng.normal(size=d)) for _ in range(d)]
    W = np.array(pts)
    scale = max(float(np.abs(W).max()), 1.0)
    sv = np.linalg.svd(W - W.mean(axis=0), compute_uv=False)
    if np.sum(sv > 1e-9 * max(sv[0], 1e-300)) < d:
        raise InvalidInputError("the projection is not full-dimensional in the kept coordinates")
    confirmed: list[FloatArray] = []
    while True:
        hull = ConvexHull(W)
        new = []
        for eq in hull.equations:  # a . z + off <= 0 inside
            if any(np.abs(eq - c_).max() < 1e-7 * scale for c_ in confirmed):
                continue
            z = support(eq[:-1])
            if eq[:-1] @ z + eq[-1] > tol * scale:
                new.append(z)
            else:
                confirmed.append(eq)
        if not new:
            break
        W = np.vstack([W, np.array(new)])
    hull = ConvexHull(W)
    eqs = np.unique(np.round(hull.equations / scale, 9), axis=0) * scale  # merge triangulated facets
    return Projection(eqs[:, :-1], -eqs[:, -1], W[hull.vertices], lps, "inner")


def project_polytope(A: ArrayLike, b: ArrayLike, keep: ArrayLike, *, method: str = "auto", tol: float = 1e-9,
                     seed: int = 0, max_lps: int = 2_000_000) -> Projection:
    """Project the bounded, full-dimensional-in-``keep`` polytope ``{y : A y <= b}`` onto ``keep``.

    Parameters
    ----------
    A, b : (m, n), (m,) array_like
    keep : sequence of int
        The coordinates kept (``d`` of them); the others are eliminated.
    method : {"auto", "outer", "inner"}
        ``"outer"`` (cuts on an outer polytope, any ``d``) or ``"inner"`` (a growing inner hull, qhull;
        ``d <= 4``). ``"auto"`` takes ``"outer"``. Both are output-sensitive (see the module docstring).
    tol : float
        Relative tolerance of the membership and cut tests.
    max_lps : int
        Give up (with an error) beyond this many LPs.

    Returns
    -------
    Projection

    Raises
    ------
    InvalidInputError
        Empty, unbounded or lower-dimensional projections, a polytope without interior (``outer``), or more
        than ``max_lps`` LPs.
    """
    Am = np.asarray(A, dtype=np.float64)
    bm = np.asarray(b, dtype=np.float64)
    kp = np.asarray(keep, dtype=np.int64)
    if Am.ndim != 2 or bm.shape != (Am.shape[0],):
        raise InvalidInputError(f"A must be (m, n) and b (m,), got {Am.shape} and {bm.shape}")
    if not (np.all(np.isfinite(Am)) and np.all(np.isfinite(bm))):
        raise InvalidInputError("A and b must be finite")
    if kp.ndim != 1 or len(kp) == 0 or len(set(kp.tolist())) != len(kp) or kp.min() < 0 or \
            kp.max() >= Am.shape[1]:
        raise InvalidInputError(f"keep must be distinct column indices of A (0..{Am.shape[1] - 1})")
    nr = np.linalg.norm(Am, axis=1)
    if np.any(nr == 0):
        raise InvalidInputError("A has a zero row: drop it (0 <= b) before projecting")
    Am, bm = Am / nr[:, None], bm / nr
    if method not in ("auto", "outer", "inner"):
        raise InvalidInputError(f"method must be 'auto', 'outer' or 'inner', got {method!r}")
    if method == "inner":
        return _inner(Am, bm, kp, tol, seed, max_lps)
    if len(kp) > 16:
        raise InvalidInputError(f"the outer method starts from the bounding box (2^d vertices): keep at most "
                                f"16 coordinates, got {len(kp)}")
    if len(kp) == Am.shape[1]:  # nothing to eliminate: one zero column keeps the ray LP's shape
        Am = np.hstack([Am, np.zeros((len(Am), 1))])
    return _outer(Am, bm, kp, tol, max_lps)
