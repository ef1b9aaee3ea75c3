r"""A small-point-set convex hull in any dimension (numba), for exact grasp quality.

The Ferrari–Canny epsilon is the smallest facet offset of ``conv W``; the usual way to get it is
``scipy.spatial.ConvexHull`` (Qhull). For the sizes grasp quality meets (tens to a few thousand points in
R^3 or R^6) most of Qhull's cost is generality we do not need, so this module builds the hull itself:

* **beneath–beyond** insertion (points in decreasing distance from the first simplex), simplicial facets
  with explicit outward unit normals and offsets ``n . x <= d``, and facet adjacency (``nb[f, a]`` is the
  facet across the ridge that omits vertex ``a`` of ``f``);
* a new facet through a horizon ridge ``R`` (shared by a visible facet ``f`` and a hidden one ``g``) and the
  new point ``p`` has, with no linear solve, the normal ``-dist_g n_f + dist_f n_g`` (both hyperplanes contain
  ``R``, and the combination vanishes at ``p``; both coefficients are non-negative, so it points outward).
  Each such normal is checked against the facet's vertices and recomputed by an SVD when the check fails;
* new facets are glued to each other by rotating about each ``(D-2)``-subridge through ``p`` inside the
  visible region until the next horizon ridge (no sorting, no hashing);
* after every insertion each ridge of a new facet is checked for local convexity (the far vertex of the
  neighbour is not above the facet's plane); a locally convex closed simplicial surface bounds a convex
  polytope, so this certifies the hull, and a violation (a nearly flat new facet) returns ``HULL_FAILED``;
* a point within ``tol * scale`` of every facet hyperplane it is beyond counts as inside: the hull it misses
  is within that distance, which bounds the error of every offset by the same amount.

Coplanar points (every friction pyramid's edges are coplanar in wrench space) only produce coplanar
simplicial facets, which have the same hyperplane as the true facet, so offsets, volumes and the vertex set
are unaffected. If the gluing ever meets an inconsistent horizon (a numerical accident) the routine returns
``HULL_FAILED`` and the caller falls back to Qhull.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from ._jit import njit
from ._typing import BoolArray, FloatArray, IntArray

__all__ = [
    "HULL_DEGENERATE", "HULL_FAILED", "HULL_OK", "IncrementalHull", "hull_offsets", "hull_offsets_batch",
]

HULL_OK = 0
HULL_DEGENERATE = 1  # the points span an affine subspace of dimension < D: no interior
HULL_FAILED = 2  # numerical inconsistency: use Qhull
_HULL_FULL = 3  # the workspace is too small: the Python wrappers call again with a larger one


# The kernels are written in scalar loops on purpose: numba compiles every array expression, slice
# assignment and NumPy call it meets into a loop of its own, with its error paths, and a fresh install pays
# for that on the first call (the convex hull took 25 s to compile for each of D = 3 and D = 6; now 6 s once
# for every D). The workspace is allocated by the callers and never grown here: a hull that outgrows it
# returns ``_HULL_FULL`` and is computed again with a larger one.


@njit()
def _project_out(v: FloatArray, Q: FloatArray, k: int) -> None:  # pragma: no cover - numba
    """Subtract from ``v`` (in place) its components along the orthonormal rows ``Q[:k]`` (modified G–S)."""
    D = v.shape[0]
    for q in range(k):
        c = 0.0
        for j in range(D):
            c += Q[q, j] * v[j]
        for j in range(D):
            v[j] -= c * Q[q, j]


@njit()
def _plane(P: FloatArray, verts: IntArray, inner: FloatArray, n: FloatArray) -> float:  # pragma: no cover
    """Outward unit normal (written to ``n``) and offset of the plane through ``P[verts]`` (G–S, twice)."""
    D = P.shape[1]
    Q = np.empty((D, D))
    v = np.empty(D)
    for r in range(1, D + 1):
        for j in range(D):
            v[j] = (P[verts[r], j] if r < D else inner[j]) - P[verts[0], j]
        for _ in range(2):
            _project_out(v, Q, r - 1)
        nv = 0.0
        for j in range(D):
            nv += v[j] * v[j]
        nv = np.sqrt(nv)
        for j in range(D):
            Q[r - 1, j] = v[j] / nv
    # the last vector is the part of (inner - v0) orthogonal to the facet: it points inward
    d = 0.0
    for j in range(D):
        n[j] = -Q[D - 1, j]
        d += n[j] * P[verts[0], j]
    return d


@njit()
def _residual(  # pragma: no cover - numba
    P: FloatArray, verts: IntArray, n: FloatArray, d: float, skip: int
) -> float:
    """The largest ``|n . x - d|`` over the points ``P[verts]`` but the ``skip``-th."""
    D = P.shape[1]
    r = 0.0
    for c in range(D):
        if c == skip:
            continue
        s = -d
        for j in range(D):
            s += n[j] * P[verts[c], j]
        r = max(r, abs(s))
    return r


@njit()
def _initial_simplex(P: FloatArray, tol: float) -> IntArray:  # pragma: no cover - numba
    """Greedy D+1 affinely independent points (largest distance from the span so far); -1 if degenerate."""
    N, D = P.shape
    out = np.empty(D + 1, dtype=np.int64)
    for k in range(D + 1):
        out[k] = -1
    # first point: extreme in the first coordinate
    i0 = 0
    for i in range(N):
        if P[i, 0] < P[i0, 0]:
            i0 = i
    out[0] = i0
    Q = np.zeros((D, D))  # orthonormal basis of the span of chosen differences
    r = np.empty(D)
    for k in range(D):
        best = -1.0
        bi = -1
        for i in range(N):
            for j in range(D):
                r[j] = P[i, j] - P[i0, j]
            _project_out(r, Q, k)
            nr = 0.0
            for j in range(D):
                nr += r[j] * r[j]
            if nr > best:
                best = nr
                bi = i
        if np.sqrt(best) <= tol:
            return out
        for j in range(D):
            r[j] = P[bi, j] - P[i0, j]
        for _ in range(2):
            _project_out(r, Q, k)
        nr = 0.0
        for j in range(D):
            nr += r[j] * r[j]
        nr = np.sqrt(nr)
        for j in range(D):
            Q[k, j] = r[j] / nr
        out[k + 1] = bi
    return out


@njit()
def _det(M: FloatArray) -> float:  # pragma: no cover - numba
    """Determinant by Gaussian elimination with partial pivoting (overwrites ``M``)."""
    D = M.shape[0]
    det = 1.0
    for k in range(D):
        p = k
        for i in range(k + 1, D):
            if abs(M[i, k]) > abs(M[p, k]):
                p = i
        if M[p, k] == 0.0:
            return 0.0
        if p != k:
            for j in range(D):
                M[k, j], M[p, j] = M[p, j], M[k, j]
            det = -det
        det *= M[k, k]
        for i in range(k + 1, D):
            f = M[i, k] / M[k, k]
            for j in range(k, D):
                M[i, j] -= f * M[k, j]
    return det


@njit()
def _sift(key: FloatArray, idx: IntArray, root: int, end: int) -> None:  # pragma: no cover - numba
    """Restore the max-heap of ``idx[:end]`` below ``root``, ordered by ``(key[i], i)``."""
    while True:
        child = 2 * root + 1
        if child >= end:
            return
        a, b = idx[child], idx[child + 1] if child + 1 < end else -1
        if b >= 0 and (key[a] < key[b] or (key[a] == key[b] and a < b)):
            child += 1
        a, b = idx[root], idx[child]
        if key[a] < key[b] or (key[a] == key[b] and a < b):
            idx[root], idx[child] = b, a
            root = child
        else:
            return


@njit()
def _argsort(key: FloatArray, idx: IntArray) -> None:  # pragma: no cover - numba
    """``idx`` = the indices that sort ``key`` ascending, ties by index (a heap sort: O(N log N))."""
    n = key.shape[0]
    for i in range(n):
        idx[i] = i
    for root in range(n // 2 - 1, -1, -1):
        _sift(key, idx, root, n)
    for end in range(n - 1, 0, -1):
        idx[0], idx[end] = idx[end], idx[0]
        _sift(key, idx, np.int64(0), end)


@njit()
def _insert(  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    P, p, tol, convex_tol, inner, fv, fn, fd, nb, vis, act, newid, srcf, srca, dist, vlist, apos, err, nf,
    nact
):
    """Beneath-beyond: add point ``p`` of ``P`` to the hull held in the workspace.

    ``nf`` facets were made so far, and the ``nact`` active ones are listed in ``act``. Returns
    ``(status, nf, nact)``; the hull is unchanged when ``p`` is inside (within ``tol``) and after
    ``_HULL_FULL`` (the capacity is checked before anything changes: grow the workspace and add ``p`` again),
    and unusable after ``HULL_FAILED``.
    """
    D = P.shape[1]
    cap = fd.shape[0]
    nvis = 0
    for t in range(nact):
        f = act[t]
        s = -fd[f]
        for j in range(D):
            s += fn[f, j] * P[p, j]
        dist[f] = s
        if s > tol:
            vis[f] = True
            vlist[nvis] = f
            nvis += 1
        else:
            vis[f] = False
    if nvis == 0:
        return HULL_OK, nf, nact
    # horizon: count first to check the capacity
    nnew = 0
    for t in range(nvis):
        f = vlist[t]
        for a in range(D):
            if not vis[nb[f, a]]:
                nnew += 1
    if nf + nnew > cap:
        return _HULL_FULL, nf, nact
    for t in range(nvis):
        f = vlist[t]
        for a in range(D):
            g = nb[f, a]
            if vis[g]:
                continue
            h = nf
            nf += 1
            for j in range(D):
                fv[h, j] = fv[f, j]
            fv[h, a] = p
            # normal through the horizon ridge and p, no solve
            al = -dist[g]
            be = dist[f]
            nrm = 0.0
            for j in range(D):
                x = al * fn[f, j] + be * fn[g, j]
                fn[h, j] = x
                nrm += x * x
            nrm = np.sqrt(nrm)
            ok = nrm > 0.0
            if ok:
                d = 0.0
                for j in range(D):
                    fn[h, j] /= nrm
                    d += fn[h, j] * P[p, j]
                fd[h] = d
                # the ridge's vertices are off h's plane by at most (|al| err_f + |be| err_g) / nrm (p is on
                # it by construction): test them only when that bound exceeds the tolerance
                e = (abs(al) * err[f] + abs(be) * err[g]) / nrm + 1e-2 * tol
                if e > 10.0 * tol:
                    e = _residual(P, fv[h], fn[h], d, a) + 1e-2 * tol
                    ok = e <= 10.0 * tol
                err[h] = e
            if not ok:
                fd[h] = _plane(P, fv[h], inner, fn[h])
                err[h] = _residual(P, fv[h], fn[h], fd[h], np.int64(-1)) + 1e-2 * tol
            vis[h] = False
            nb[h, a] = g
            for b in range(D):
                if nb[g, b] == f:
                    nb[g, b] = h
                    # local convexity across the horizon ridge: g's far vertex is not above h
                    s = -fd[h]
                    for j in range(D):
                        s += fn[h, j] * P[fv[g, b], j]
                    if s > convex_tol:
                        return HULL_FAILED, nf, nact
            newid[f, a] = h
            srcf[h] = f
            srca[h] = a
            for c in range(D):
                if c != a:
                    nb[h, c] = -1
    # glue the new facets to each other: rotate about each subridge S (the ridge through p minus one
    # vertex) inside the visible region until the next horizon ridge containing S
    for h in range(nf - nnew, nf):
        f = srcf[h]
        a = srca[h]
        for c in range(D):
            if c == a or nb[h, c] >= 0:
                continue
            cur = f
            omit = fv[f, c]
            keep = fv[f, a]
            steps = 0
            while True:
                sl = 0
                while fv[cur, sl] != omit:
                    sl += 1
                nxt = nb[cur, sl]
                if not vis[nxt]:
                    break
                t2 = 0
                while nb[nxt, t2] != cur:
                    t2 += 1
                    if t2 == D:
                        return HULL_FAILED, nf, nact
                omit = keep
                keep = fv[nxt, t2]
                cur = nxt
                steps += 1
                if steps > nact:
                    return HULL_FAILED, nf, nact
            h2 = newid[cur, sl]
            c2 = 0
            while fv[h2, c2] != keep:
                c2 += 1
                if c2 == D:
                    return HULL_FAILED, nf, nact
            nb[h, c] = h2
            nb[h2, c2] = h
            # local convexity across the new ridge: each facet's far vertex is not above the other
            s = -fd[h]
            s2 = -fd[h2]
            for j in range(D):
                s += fn[h, j] * P[keep, j]
                s2 += fn[h2, j] * P[fv[h, c], j]
            if s > convex_tol or s2 > convex_tol:
                return HULL_FAILED, nf, nact
    # retire the visible facets (swap-remove from the active list), then add the new ones
    for t in range(nvis):
        f = vlist[t]
        vis[f] = False
        i = apos[f]
        last = act[nact - 1]
        act[i] = last
        apos[last] = i
        nact -= 1
    for h in range(nf - nnew, nf):
        act[nact] = h
        apos[h] = nact
        nact += 1
    return HULL_OK, nf, nact


@njit()
def _scale(P: FloatArray) -> float:  # pragma: no cover - numba
    """The largest absolute coordinate (1 when every one is 0): what the relative tolerances multiply."""
    scale = 0.0
    for i in range(P.shape[0]):
        for j in range(P.shape[1]):
            scale = max(scale, abs(P[i, j]))
    return scale if scale > 0.0 else 1.0


@njit()
def _build(  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    P, tol, fv, fn, fd, nb, vis, act, newid, srcf, srca, dist, vlist, apos, err, inner
):
    """The hull of the rows of ``P`` in the workspace: ``(status, nf, nact)`` (see :func:`_insert`).

    ``tol`` is absolute; the interior point (the first simplex's centroid) is written to ``inner``.
    """
    N, D = P.shape
    convex_tol = 100.0 * tol
    st, done = _start(P, tol, fv, fn, fd, nb, vis, act, apos, err, inner)
    if st != HULL_OK:
        return st, 0, 0
    nf = nact = D + 1
    # insertion order: decreasing distance from the interior point
    dist0 = np.empty(N)
    for i in range(N):
        s = 0.0
        for j in range(D):
            s += (P[i, j] - inner[j]) ** 2
        dist0[i] = -s
    order = np.empty(N, dtype=np.int64)
    _argsort(dist0, order)
    for oi in range(N):
        p = order[oi]
        if done[p]:
            continue
        done[p] = True
        st, nf, nact = _insert(P, p, tol, convex_tol, inner, fv, fn, fd, nb, vis, act, newid, srcf, srca,
                               dist, vlist, apos, err, nf, nact)
        if st != HULL_OK:
            return st, nf, nact
    return HULL_OK, nf, nact


@njit()
def _start(  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    P, tol, fv, fn, fd, nb, vis, act, apos, err, inner
):
    """The first simplex of ``P`` as the hull in the workspace: ``(status, which points are its vertices)``.

    ``inner`` is set to its centroid; its ``D + 1`` facets are the active ones.
    """
    N, D = P.shape
    cap = fd.shape[0]
    mask = np.zeros(N, dtype=np.bool_)
    if N < D + 1:
        return HULL_DEGENERATE, mask
    simp = _initial_simplex(P, 1e3 * tol)
    if simp[D] < 0:
        return HULL_DEGENERATE, mask
    if cap < D + 1:
        return _HULL_FULL, mask
    for v in simp:
        mask[v] = True
    for j in range(D):
        inner[j] = 0.0
    for v in simp:
        for j in range(D):
            inner[j] += P[v, j]
    for j in range(D):
        inner[j] /= D + 1
    for f in range(D + 1):  # facet f omits simplex vertex f
        c = 0
        for v in range(D + 1):
            if v != f:
                fv[f, c] = simp[v]
                # neighbour across the ridge omitting vertex simp[v] is the facet omitting v
                nb[f, c] = v
                c += 1
        fd[f] = _plane(P, fv[f], inner, fn[f])
        err[f] = _residual(P, fv[f], fn[f], fd[f], np.int64(-1)) + 1e-2 * tol
    for f in range(D + 1):
        act[f] = f
        apos[f] = f
        vis[f] = False
    return HULL_OK, mask


@njit()
def _hull(  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    P, tol_rel, want_volume, fv, fn, fd, nb, vis, act, newid, srcf, srca, dist, vlist, apos, err, normal,
    vmask
):
    """Hull of the rows of ``P`` (N, D), any D.

    ``fv`` .. ``apos`` are the workspace (see :func:`_workspace`; its length is the facet capacity).
    Returns ``(status, min_offset, volume, n_facets)`` and writes the weakest facet's outward normal to
    ``normal`` (NaN unless the status is ``HULL_OK``) and the hull's vertices to ``vmask``; ``min_offset`` is
    the smallest ``d`` of the facets ``n . x <= d`` (negative when the origin is outside).
    """
    N, D = P.shape
    for j in range(D):
        normal[j] = np.nan
    for i in range(N):
        vmask[i] = False
    scale = _scale(P)
    inner = np.empty(D)
    st, nf, nact = _build(P, tol_rel * scale, fv, fn, fd, nb, vis, act, newid, srcf, srca, dist, vlist, apos,
                          err, inner)
    if st != HULL_OK:
        return st, 0.0, 0.0, 0
    best = np.inf
    bf = -1
    vol = 0.0
    M = np.empty((D, D))
    fact = 1.0
    for j in range(2, D + 1):
        fact *= j
    for t in range(nact):
        f = act[t]
        for j in range(D):
            vmask[fv[f, j]] = True
        if fd[f] < best:
            best = fd[f]
            bf = f
        if want_volume:
            for r in range(D):
                for j in range(D):
                    M[r, j] = P[fv[f, r], j] - inner[j]
            vol += abs(_det(M)) / fact
    # polish the weakest facet's plane by an SVD through its vertices
    d2 = _plane(P, fv[bf], inner, normal)
    return HULL_OK, d2, vol, nact


# fv, fn, fd, nb, vis, act, newid, srcf, srca, dist, vlist, apos, err
Workspace = tuple[IntArray, FloatArray, FloatArray, IntArray, BoolArray, IntArray, IntArray, IntArray,
                  IntArray, FloatArray, IntArray, IntArray, FloatArray]


def _workspace(cap: int, D: int) -> Workspace:
    """The hull's workspace for up to ``cap`` facets created (see :func:`_hull`'s arguments).

    Per facet: vertices ``fv``, outward normal ``fn`` and offset ``fd``, neighbours ``nb`` (across the ridge
    omitting vertex ``j``), then the insertion's scratch (``vis`` .. ``srca``, ``dist``, ``vlist``), the
    active list and positions (``act``, ``apos``), and ``err``, a bound on the distance of the facet's
    vertices from its plane (so a new facet's vertices are tested only when the bound exceeds the tolerance).
    """
    def ints(*shape: int) -> IntArray:
        return np.empty(shape, dtype=np.int64)

    return (ints(cap, D), np.empty((cap, D)), np.empty(cap), ints(cap, D), np.zeros(cap, dtype=np.bool_),
            ints(cap), ints(cap, D), ints(cap), ints(cap), np.zeros(cap), ints(cap), ints(cap), np.zeros(cap))


@functools.lru_cache(maxsize=16)
def _shared_workspace(cap: int, D: int) -> Workspace:
    """A workspace reused by the one-shot kernels, for small capacities (the cache keeps them).

    No state survives a call: every entry a kernel reads it has written first, and the kernels hold the GIL.
    """
    return _workspace(cap, D)


def _scratch(cap: int, D: int) -> Workspace:
    """The workspace of one kernel call: shared when small (allocating it was a tenth of one epsilon)."""
    return _shared_workspace(cap, D) if cap * D <= 1 << 16 else _workspace(cap, D)


def _cap(N: int, D: int) -> int:
    """A first facet capacity: beneath-beyond creates a few times ``N * D`` facets on grasp wrench sets."""
    return max(64 * (D + 1), 16 * N * D)


@njit()
def _hull_batch(  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    W, tol_rel, want_volume, fv, fn, fd, nb, vis, act, newid, srcf, srca, dist, vlist, apos, err, status, off,
    nrm, vol, nfac
):
    """Hulls of the batch ``W`` (B, N, D) in one workspace; the outputs are written to the last five."""
    B, N, _ = W.shape
    vmask = np.empty(N, dtype=np.bool_)
    for b in range(B):
        s, d, v, k = _hull(W[b], tol_rel, want_volume, fv, fn, fd, nb, vis, act, newid, srcf, srca, dist,
                           vlist, apos, err, nrm[b], vmask)
        status[b] = s
        off[b] = d
        vol[b] = v
        nfac[b] = k


def hull_offsets_batch(
    W: FloatArray, tol_rel: float = 1e-12, want_volume: bool = False
) -> tuple[IntArray, FloatArray, FloatArray, FloatArray, IntArray]:
    """Hulls of a batch ``(B, N, D)``: status, min offset, weakest normal, volume, facet count."""
    A = np.ascontiguousarray(W, dtype=np.float64)
    B, N, D = A.shape
    status = np.empty(B, dtype=np.int64)
    off = np.empty(B)
    nrm = np.empty((B, D))
    vol = np.empty(B)
    nfac = np.empty(B, dtype=np.int64)
    _growing(_hull_batch, A, (float(tol_rel), bool(want_volume)), (status, off, nrm, vol, nfac))
    return status, off, nrm, vol, nfac


def _growing(kernel: Any, A: FloatArray, args: tuple[Any, ...], outs: tuple[Any, ...]) -> None:
    """Run a batch kernel ``kernel(A, *args, *workspace, *outs)`` (the status first among ``outs``).

    The sets that outgrew the workspace (``_HULL_FULL``) run again with one four times larger.
    """
    B, N, D = A.shape
    cap = _cap(N, D)
    todo = np.arange(B)
    while len(todo):
        sub = [np.empty((len(todo),) + o.shape[1:], dtype=o.dtype) for o in outs]
        kernel(A if len(todo) == B else A[todo], *args, *_scratch(cap, D), *sub)
        for out, part in zip(outs, sub, strict=True):
            out[todo] = part
        todo = todo[sub[0] == _HULL_FULL]
        cap *= 4


def _hull_grown(
    P: FloatArray, tol_rel: float, want_volume: bool
) -> tuple[int, float, FloatArray, float, BoolArray, int]:
    N, D = P.shape
    normal = np.empty(D)
    vmask = np.empty(N, dtype=np.bool_)
    cap = _cap(N, D)
    while True:
        s, d, v, k = _hull(P, tol_rel, want_volume, *_scratch(cap, D), normal, vmask)
        if s != _HULL_FULL:
            return int(s), float(d), normal, float(v), vmask, int(k)
        cap *= 4


def hull_offsets(
    P: FloatArray, tol_rel: float = 1e-12, want_volume: bool = False
) -> tuple[int, float, FloatArray, float, BoolArray, int]:
    """Hull of one point set ``(N, D)``: see the module docstring. Returns a vertex mask too."""
    return _hull_grown(np.ascontiguousarray(P, dtype=np.float64), float(tol_rel), bool(want_volume))


@njit()
def _add(  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    P, start, tol, inner, fv, fn, fd, nb, vis, act, newid, srcf, srca, dist, vlist, apos, err, nf, nact
):
    """Insert ``P[start:]`` in order: ``(status, next, nf, nact)``, ``next`` the first point not inserted."""
    for p in range(start, P.shape[0]):
        st, nf, nact = _insert(P, p, tol, 100.0 * tol, inner, fv, fn, fd, nb, vis, act, newid, srcf, srca,
                               dist, vlist, apos, err, nf, nact)
        if st != HULL_OK:
            return st, p, nf, nact
    return HULL_OK, P.shape[0], nf, nact


class IncrementalHull:
    """A convex hull that grows by points (the kernel's beneath-beyond, its state kept between calls).

    For searches that add a few points at a time and ask for the facets nearest the origin, as the
    L-infinity epsilon's support method does (:func:`polydactyl.quality.linf_epsilon_support`): each call
    inserts only the new points, where rebuilding (or Qhull's incremental mode) redoes far more. The
    tolerance is absolute, ``tol_rel`` times the first points' largest coordinate, for every later point.
    ``status`` is ``HULL_OK``, ``HULL_DEGENERATE`` (the first points span less than their dimension; add
    more and build again) or ``HULL_FAILED`` (a numerical inconsistency: use Qhull).
    """

    def __init__(self, P: FloatArray, tol_rel: float = 1e-12) -> None:
        self.points = np.ascontiguousarray(P, dtype=np.float64)
        N, D = self.points.shape
        scale = float(np.abs(self.points).max(initial=0.0)) or 1.0
        self.tol = float(tol_rel) * scale
        self.inner = np.zeros(D)
        cap = _cap(N, D)
        while True:
            self._ws = _workspace(cap, D)
            st, self._nf, self._nact = _build(self.points, self.tol, *self._ws, self.inner)
            if st != _HULL_FULL:
                break
            cap *= 4
        self.status = int(st)

    def add(self, Q: FloatArray) -> int:
        """Insert the rows of ``Q``; returns the new status (a failed hull stays failed)."""
        if self.status != HULL_OK:
            return self.status
        start = len(self.points)
        self.points = np.ascontiguousarray(np.concatenate([self.points, np.asarray(Q, dtype=np.float64)]))
        while True:
            st, start, self._nf, self._nact = _add(self.points, start, self.tol, self.inner, *self._ws,
                                                   self._nf, self._nact)
            if st != _HULL_FULL:
                break
            # the capacity is checked before a point changes anything: copy into a larger workspace, go on
            cap = 4 * len(self._ws[2])
            grown = _workspace(cap, self.points.shape[1])
            for old, new in zip(self._ws, grown, strict=True):
                new[: len(old)] = old
            self._ws = grown
        self.status = int(st)
        return self.status

    def facets(self) -> tuple[FloatArray, FloatArray, IntArray]:
        """The active facets' outward unit normals, offsets (``n . x <= d``) and vertex indices."""
        act = self._ws[5][: self._nact]
        return self._ws[1][act].copy(), self._ws[2][act].copy(), self._ws[0][act].copy()

    def plane(self, vertices: IntArray) -> tuple[FloatArray, float]:
        """The plane through the points ``vertices`` (a facet's), by Gram-Schmidt: normal and offset."""
        n = np.empty(self.points.shape[1])
        d = _plane(self.points, np.ascontiguousarray(vertices, dtype=np.int64), self.inner, n)
        return n, float(d)


@njit()
def _nearest(  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    W, tol_rel, fv, fn, fd, nb, vis, act, newid, srcf, srca, dist, vlist, apos, err, normal
):
    """The facet of ``conv W`` nearest the origin (inside), by the expanding polytope: ``(status, d, n)``.

    From the first simplex, the hull of the points inserted so far (``Q``, inside ``conv W``) takes its
    nearest facet (normal ``u``, offset ``b``) and asks for ``W``'s support point in ``u``: when it is not
    beyond ``b`` (by ``tol``), that facet's plane supports ``conv W`` too, so ``conv W``'s inradius is at most
    ``b``, and at least ``b`` as ``Q`` is inside it: ``b`` is the smallest facet offset of ``conv W``.
    Otherwise the support point is inserted and the search goes on. It inserts only the points that shape
    the facets near the origin, where :func:`_hull` inserts them all. A ``b`` that is not positive (the
    origin not inside) is returned as found: the callers compute the whole hull then.
    """
    N, D = W.shape
    for j in range(D):
        normal[j] = np.nan
    scale = _scale(W)
    tol = tol_rel * scale
    inner = np.empty(D)
    st, inserted = _start(W, tol, fv, fn, fd, nb, vis, act, apos, err, inner)
    if st != HULL_OK:
        return st, 0.0, 0
    nf = nact = D + 1
    bf = 0
    for _ in range(N + 1):
        best = np.inf
        for t in range(nact):
            f = act[t]
            if fd[f] < best:
                best = fd[f]
                bf = f
        hs = -np.inf
        hi: Any = np.int64(-1)
        for i in range(N):
            s = 0.0
            for j in range(D):
                s += fn[bf, j] * W[i, j]
            if s > hs:
                hs = s
                hi = i
        if hs <= best + tol or inserted[hi]:
            break
        inserted[hi] = True
        st, nf, nact = _insert(W, hi, tol, 100.0 * tol, inner, fv, fn, fd, nb, vis, act, newid, srcf, srca,
                               dist, vlist, apos, err, nf, nact)
        if st != HULL_OK:
            return st, 0.0, nact
    d = _plane(W, fv[bf], inner, normal)
    return HULL_OK, d, nact


@njit()
def _nearest_batch(  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    W, tol_rel, fv, fn, fd, nb, vis, act, newid, srcf, srca, dist, vlist, apos, err, status, off, nrm
):
    """:func:`_nearest` for each set of the batch ``W`` (B, N, D), in one workspace."""
    for b in range(W.shape[0]):
        s, d, _ = _nearest(W[b], tol_rel, fv, fn, fd, nb, vis, act, newid, srcf, srca, dist, vlist, apos, err,
                           nrm[b])
        status[b] = s
        off[b] = d


def nearest_facets_batch(W: FloatArray, tol_rel: float = 1e-12) -> tuple[IntArray, FloatArray, FloatArray]:
    """Smallest facet offset and its normal for each set of a batch ``(B, N, D)``: status, offset, normal.

    For sets whose hull holds the origin inside (see :func:`_nearest`); where the offset found is not
    positive, or the search fails, the whole hull (:func:`hull_offsets_batch`) answers instead.
    """
    A = np.ascontiguousarray(W, dtype=np.float64)
    B, N, D = A.shape
    cap = _cap(N, D)
    if B == 1:  # one set (an epsilon of one grasp): the kernel itself, without the batch's bookkeeping
        n = np.empty(D)
        while True:
            s, d, _ = _nearest(A[0], float(tol_rel), *_scratch(cap, D), n)
            if s != _HULL_FULL:
                break
            cap *= 4
        if s != HULL_OK or not d > 0.0:
            s, d, n, _, _, _ = hull_offsets(A[0], tol_rel)
        return np.array([s], dtype=np.int64), np.array([d]), n[None]
    status = np.empty(B, dtype=np.int64)
    off = np.empty(B)
    nrm = np.empty((B, D))
    _growing(_nearest_batch, A, (float(tol_rel),), (status, off, nrm))
    redo = np.flatnonzero((status != HULL_OK) | ~(off > 0.0))
    if len(redo):
        st, o, n, _, _ = hull_offsets_batch(A[redo], tol_rel)
        status[redo], off[redo], nrm[redo] = st, o, n
    return status, off, nrm
