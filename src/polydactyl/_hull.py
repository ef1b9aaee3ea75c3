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

import numpy as np
from numba import literally

from ._jit import njit
from ._typing import FloatArray, IntArray

__all__ = ["HULL_DEGENERATE", "HULL_FAILED", "HULL_OK", "hull_offsets", "hull_offsets_batch"]

HULL_OK = 0
HULL_DEGENERATE = 1  # the points span an affine subspace of dimension < D: no interior
HULL_FAILED = 2  # numerical inconsistency: use Qhull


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
def _plane(P: FloatArray, verts: IntArray, inner: FloatArray) -> tuple[FloatArray, float]:  # pragma: no cover
    """Outward unit normal and offset of the plane through ``P[verts]`` (modified Gram–Schmidt, twice)."""
    D = P.shape[1]
    Q = np.empty((D, D))
    k = 0
    for r in range(1, D + 1):
        v = np.empty(D)
        for j in range(D):
            v[j] = (P[verts[r], j] if r < D else inner[j]) - P[verts[0], j]
        for _ in range(2):
            _project_out(v, Q, k)
        nv = np.sqrt(np.sum(v * v))
        for j in range(D):
            Q[k, j] = v[j] / nv
        k += 1
    # the last vector is the part of (inner - v0) orthogonal to the facet: it points inward
    n = -Q[D - 1].copy()
    d = 0.0
    for j in range(D):
        d += n[j] * P[verts[0], j]
    return n, d


@njit()
def _initial_simplex(P: FloatArray, tol: float) -> IntArray:  # pragma: no cover - numba
    """Greedy D+1 affinely independent points (largest distance from the span so far); -1 if degenerate."""
    N, D = P.shape
    out = -np.ones(D + 1, dtype=np.int64)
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
        nr = np.sqrt(np.sum(r * r))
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
def _grow(a, cap):  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    shape = (cap,) + a.shape[1:]
    b = np.empty(shape, dtype=a.dtype)
    b[: a.shape[0]] = a
    return b


@njit()
def _hull(P, tol_rel, want_volume, ws, D):  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    """Hull of the rows of ``P``.

    ``ws`` is a workspace tuple (see :func:`_workspace`), reused across calls and returned grown.
    Returns ``(status, min_offset, weakest_normal, volume, vertex_mask, n_facets, ws)``; ``min_offset`` is
    the smallest ``d`` of the facets ``n . x <= d`` (negative when the origin is outside).
    """
    literally(D)  # compile one specialisation per dimension: fixed-length inner loops
    N = P.shape[0]
    scale = 0.0
    for i in range(N):
        for j in range(D):
            scale = max(scale, abs(P[i, j]))
    if scale == 0.0:
        scale = 1.0
    tol = tol_rel * scale
    convex_tol = 100.0 * tol
    vmask = np.zeros(N, dtype=np.bool_)
    nan_n = np.full(D, np.nan)
    if N < D + 1:
        return HULL_DEGENERATE, 0.0, nan_n, 0.0, vmask, 0, ws
    simp = _initial_simplex(P, 1e3 * tol)
    if simp[D] < 0:
        return HULL_DEGENERATE, 0.0, nan_n, 0.0, vmask, 0, ws
    inner = np.zeros(D)
    for v in simp:
        inner += P[v]
    inner /= D + 1
    fv, fn, fd, nb, vis, act, newid, srcf, srca, dist, vlist, apos = ws
    cap = fd.shape[0]
    if cap < 4 * (D + 1) or fv.shape[1] != D:
        cap = 64 * (D + 1)
        fv = np.empty((cap, D), dtype=np.int64)
        fn = np.empty((cap, D))
        fd = np.empty(cap)
        nb = np.empty((cap, D), dtype=np.int64)
        vis = np.zeros(cap, dtype=np.bool_)
        act = np.empty(cap, dtype=np.int64)
        newid = np.empty((cap, D), dtype=np.int64)
        srcf = np.empty(cap, dtype=np.int64)
        srca = np.empty(cap, dtype=np.int64)
        dist = np.zeros(cap)
        vlist = np.empty(cap, dtype=np.int64)
        apos = np.empty(cap, dtype=np.int64)
    nf = 0
    for f in range(D + 1):  # facet f omits simplex vertex f
        c = 0
        for v in range(D + 1):
            if v != f:
                fv[f, c] = simp[v]
                # neighbour across the ridge omitting vertex simp[v] is the facet omitting v
                nb[f, c] = v
                c += 1
        n, d = _plane(P, fv[f], inner)
        fn[f] = n
        fd[f] = d
    nf = D + 1
    done = np.zeros(N, dtype=np.bool_)
    for v in simp:
        done[v] = True
    # insertion order: decreasing distance from the interior point
    dist0 = np.empty(N)
    for i in range(N):
        s = 0.0
        for j in range(D):
            s += (P[i, j] - inner[j]) ** 2
        dist0[i] = -s
    order = np.argsort(dist0)
    nact = 0
    for f in range(nf):
        act[nact] = f
        apos[f] = nact
        nact += 1
    vis[:nf] = False
    for oi in range(N):
        p = order[oi]
        if done[p]:
            continue
        done[p] = True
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
            continue
        # horizon: count first to size the arrays
        nnew = 0
        for t in range(nvis):
            f = vlist[t]
            for a in range(D):
                if not vis[nb[f, a]]:
                    nnew += 1
        if nf + nnew > cap:
            newcap = max(2 * cap, nf + nnew + 16)
            fv = _grow(fv, newcap)
            fn = _grow(fn, newcap)
            fd = _grow(fd, newcap)
            nb = _grow(nb, newcap)
            dist = _grow(dist, newcap)
            vis = _grow(vis, newcap)
            vis[cap:] = False
            act = _grow(act, newcap)
            newid = _grow(newid, newcap)
            srcf = _grow(srcf, newcap)
            srca = _grow(srca, newcap)
            vlist = _grow(vlist, newcap)
            apos = _grow(apos, newcap)
            cap = newcap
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
                    for c in range(D):
                        s = -d
                        for j in range(D):
                            s += fn[h, j] * P[fv[h, c], j]
                        if abs(s) > 10.0 * tol:
                            ok = False
                            break
                if not ok:
                    n2, d2 = _plane(P, fv[h], inner)
                    fn[h] = n2
                    fd[h] = d2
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
                            return HULL_FAILED, 0.0, nan_n, 0.0, vmask, 0, ws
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
                            return HULL_FAILED, 0.0, nan_n, 0.0, vmask, 0, ws
                    omit = keep
                    keep = fv[nxt, t2]
                    cur = nxt
                    steps += 1
                    if steps > nact:
                        return HULL_FAILED, 0.0, nan_n, 0.0, vmask, 0, ws
                h2 = newid[cur, sl]
                c2 = 0
                while fv[h2, c2] != keep:
                    c2 += 1
                    if c2 == D:
                        return HULL_FAILED, 0.0, nan_n, 0.0, vmask, 0, ws
                nb[h, c] = h2
                nb[h2, c2] = h
                # local convexity across the new ridge: each facet's far vertex is not above the other
                s = -fd[h]
                s2 = -fd[h2]
                for j in range(D):
                    s += fn[h, j] * P[keep, j]
                    s2 += fn[h2, j] * P[fv[h, c], j]
                if s > convex_tol or s2 > convex_tol:
                    return HULL_FAILED, 0.0, nan_n, 0.0, vmask, 0, ws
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
    n2, d2 = _plane(P, fv[bf], inner)
    ws = (fv, fn, fd, nb, vis, act, newid, srcf, srca, dist, vlist, apos)
    return HULL_OK, d2, n2, vol, vmask, nact, ws


@njit()
def _workspace(D, cap):  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    return (
        np.empty((cap, D), dtype=np.int64),
        np.empty((cap, D)),
        np.empty(cap),
        np.empty((cap, D), dtype=np.int64),
        np.zeros(cap, dtype=np.bool_),
        np.empty(cap, dtype=np.int64),
        np.empty((cap, D), dtype=np.int64),
        np.empty(cap, dtype=np.int64),
        np.empty(cap, dtype=np.int64),
        np.zeros(cap),
        np.empty(cap, dtype=np.int64),
        np.empty(cap, dtype=np.int64),
    )


@njit()
def _hull_batch(W, tol_rel, want_volume, D):  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    literally(D)
    B = W.shape[0]
    status = np.empty(B, dtype=np.int64)
    off = np.empty(B)
    nrm = np.empty((B, D))
    vol = np.empty(B)
    nfac = np.empty(B, dtype=np.int64)
    ws = _workspace(D, 64 * (D + 1))
    for b in range(B):
        s, d, n, v, _, k, ws = _hull(np.ascontiguousarray(W[b]), tol_rel, want_volume, ws, D)
        status[b] = s
        off[b] = d
        nrm[b] = n
        vol[b] = v
        nfac[b] = k
    return status, off, nrm, vol, nfac


# One entry point per wrench-space dimension, each passing D as a constant: called from Python, a kernel
# that asks ``literally(D)`` goes through numba's compile path on every call (about 16 ms, reloading it from
# the disk cache), while these compile once and dispatch like any kernel. Other dimensions keep that path.
@njit()
def _hull_batch3(W, tol_rel, want_volume):  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    return _hull_batch(W, tol_rel, want_volume, 3)


@njit()
def _hull_batch6(W, tol_rel, want_volume):  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    return _hull_batch(W, tol_rel, want_volume, 6)


def hull_offsets_batch(
    W: FloatArray, tol_rel: float = 1e-12, want_volume: bool = False
) -> tuple[IntArray, FloatArray, FloatArray, FloatArray, IntArray]:
    """Hulls of a batch ``(B, N, D)``: status, min offset, weakest normal, volume, facet count."""
    A = np.ascontiguousarray(W, dtype=np.float64)
    D = int(A.shape[2])
    if D == 3:
        return _hull_batch3(A, float(tol_rel), bool(want_volume))
    if D == 6:
        return _hull_batch6(A, float(tol_rel), bool(want_volume))
    return _hull_batch(A, float(tol_rel), bool(want_volume), D)


@njit()
def _hull_one(P, tol_rel, want_volume, D):  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    literally(D)
    return _hull(P, tol_rel, want_volume, _workspace(D, 64 * (D + 1)), D)


@njit()
def _hull_one3(P, tol_rel, want_volume):  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    return _hull_one(P, tol_rel, want_volume, 3)


@njit()
def _hull_one6(P, tol_rel, want_volume):  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    return _hull_one(P, tol_rel, want_volume, 6)


def hull_offsets(
    P: FloatArray, tol_rel: float = 1e-12, want_volume: bool = False
) -> tuple[int, float, FloatArray, float, IntArray, int]:
    """Hull of one point set ``(N, D)``: see the module docstring. Returns a vertex mask too."""
    A = np.ascontiguousarray(P, dtype=np.float64)
    D = int(A.shape[1])
    one = {3: _hull_one3, 6: _hull_one6}.get(D)
    if one is not None:
        s, d, n, v, mask, k, _ = one(A, float(tol_rel), bool(want_volume))
    else:
        s, d, n, v, mask, k, _ = _hull_one(A, float(tol_rel), bool(want_volume), D)
    return int(s), float(d), n, float(v), mask, int(k)
