"""Self-intersection of triangle meshes: a uniform-grid broad phase and Moller's triangle-triangle test.

Two faces *cross* when each has vertices strictly on both sides of the other's plane, their intervals on the
common line overlap, and the cut reaches more than the tolerance inside both faces; or when they are coplanar,
face the same way and overlap. Faces that merely touch (a vertex or an edge lying on the other face, within
rounding; coplanar faces facing opposite ways, as where two solids touch face to face) do not count. Pairs
of faces that share a vertex are not tested (adjacent faces meet by construction; a fold through a shared
vertex is not detected). Pairs are tested once, in the grid
cell that holds the lower corner of the intersection of their bounding boxes.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from .._typing import FloatArray, IntArray

__all__ = ["first_self_intersection"]


@njit()
def _interval(p0: float, p1: float, p2: float, d0: float, d1: float, d2: float) -> tuple[float, float]:
    """Interval of a triangle on the intersection line, from projections p and plane distances d."""
    # the vertex alone on its side of the plane is d0 (caller orders)
    t1 = p0 + (p1 - p0) * d0 / (d0 - d1) if d0 != d1 else p0
    t2 = p0 + (p2 - p0) * d0 / (d0 - d2) if d0 != d2 else p0
    if t1 > t2:
        return t2, t1
    return t1, t2  # pragma: no cover - numba


@njit()
def _seg2d(a0: float, a1: float, b0: float, b1: float, c0: float, c1: float, e0: float, e1: float,
           eps: float) -> bool:  # pragma: no cover - numba
    """Proper crossing of 2D segments a-b and c-e."""
    d1 = (b0 - a0) * (c1 - a1) - (b1 - a1) * (c0 - a0)
    d2 = (b0 - a0) * (e1 - a1) - (b1 - a1) * (e0 - a0)
    d3 = (e0 - c0) * (a1 - c1) - (e1 - c1) * (a0 - c0)
    d4 = (e0 - c0) * (b1 - c1) - (e1 - c1) * (b0 - c0)
    return ((d1 > eps and d2 < -eps) or (d1 < -eps and d2 > eps)) and (
        (d3 > eps and d4 < -eps) or (d3 < -eps and d4 > eps)
    )


@njit()
def _inside2d(px: float, py: float, t: FloatArray, eps: float) -> bool:  # pragma: no cover - numba
    s = 0
    for k in range(3):
        ax, ay = t[k, 0], t[k, 1]
        bx, by = t[(k + 1) % 3, 0], t[(k + 1) % 3, 1]
        c = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
        if c > eps:
            s += 1
        elif c < -eps:
            s -= 1
        else:
            return False
    return s == 3 or s == -3


@njit()
def _coplanar(V: FloatArray, U: FloatArray, nx: float, ny: float, nz: float,
              eps: float) -> bool:  # pragma: no cover - numba
    """Overlap of coplanar triangles V and U, in the coordinate plane most nearly parallel to theirs."""
    ax, best = 0, abs(nx)
    if abs(ny) > best:
        ax, best = 1, abs(ny)
    if abs(nz) > best:
        ax = 2
    i0, i1 = (1, 2) if ax == 0 else ((0, 2) if ax == 1 else (0, 1))
    a = np.empty((3, 2))
    b = np.empty((3, 2))
    for k in range(3):
        a[k, 0], a[k, 1] = V[k, i0], V[k, i1]
        b[k, 0], b[k, 1] = U[k, i0], U[k, i1]
    for p in range(3):
        for q in range(3):
            if _seg2d(a[p, 0], a[p, 1], a[(p + 1) % 3, 0], a[(p + 1) % 3, 1],
                      b[q, 0], b[q, 1], b[(q + 1) % 3, 0], b[(q + 1) % 3, 1], eps):
                return True
    ca0, ca1 = (a[0, 0] + a[1, 0] + a[2, 0]) / 3.0, (a[0, 1] + a[1, 1] + a[2, 1]) / 3.0
    cb0, cb1 = (b[0, 0] + b[1, 0] + b[2, 0]) / 3.0, (b[0, 1] + b[1, 1] + b[2, 1]) / 3.0
    return _inside2d(ca0, ca1, b, eps) or _inside2d(cb0, cb1, a, eps)


@njit()
def _plane_dists(
    V: FloatArray, U: FloatArray, eps: float
) -> tuple[float, float, float, float, float, float, bool]:  # pragma: no cover - numba
    """Unit normal of U's plane and the signed distances of V's vertices to it (|d| < eps -> 0)."""
    ux, uy, uz = U[1, 0] - U[0, 0], U[1, 1] - U[0, 1], U[1, 2] - U[0, 2]
    wx, wy, wz = U[2, 0] - U[0, 0], U[2, 1] - U[0, 1], U[2, 2] - U[0, 2]
    nx, ny, nz = uy * wz - uz * wy, uz * wx - ux * wz, ux * wy - uy * wx
    ln = np.sqrt(nx * nx + ny * ny + nz * nz)
    if ln == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False
    nx, ny, nz = nx / ln, ny / ln, nz / ln
    d = np.empty(3)
    for k in range(3):
        x = nx * (V[k, 0] - U[0, 0]) + ny * (V[k, 1] - U[0, 1]) + nz * (V[k, 2] - U[0, 2])
        d[k] = 0.0 if abs(x) < eps else x
    return nx, ny, nz, d[0], d[1], d[2], True  # pragma: no cover - numba


@njit()
def tri_tri(V: FloatArray, U: FloatArray, eps: float) -> bool:  # pragma: no cover - numba
    """Decide whether triangles V and U (each (3, 3)) cross by more than ``eps`` (Moller 1997)."""
    n2x, n2y, n2z, dv0, dv1, dv2, ok = _plane_dists(V, U, eps)
    if not ok:
        return False
    if (dv0 > 0 and dv1 > 0 and dv2 > 0) or (dv0 < 0 and dv1 < 0 and dv2 < 0):
        return False
    n1x, n1y, n1z, du0, du1, du2, ok = _plane_dists(U, V, eps)
    if not ok:
        return False
    if (du0 > 0 and du1 > 0 and du2 > 0) or (du0 < 0 and du1 < 0 and du2 < 0):
        return False
    if (dv0 == 0 and dv1 == 0 and dv2 == 0) or (du0 == 0 and du1 == 0 and du2 == 0):
        # coplanar faces facing opposite ways are solids touching face to face, not a crossing
        if n1x * n2x + n1y * n2y + n1z * n2z < 0:
            return False
        return _coplanar(V, U, n1x, n1y, n1z, eps * eps)
    # a crossing needs each triangle strictly on both sides of the other's plane; touching (a vertex or
    # an edge lying on the other face) is contact, not a crossing
    if not (min(dv0, dv1, dv2) < 0 < max(dv0, dv1, dv2)) or not (min(du0, du1, du2) < 0 < max(du0, du1, du2)):
        return False
    Dx, Dy, Dz = n1y * n2z - n1z * n2y, n1z * n2x - n1x * n2z, n1x * n2y - n1y * n2x
    ax = 0
    if abs(Dy) > abs(Dx) and abs(Dy) >= abs(Dz):
        ax = 1
    elif abs(Dz) > abs(Dx) and abs(Dz) > abs(Dy):
        ax = 2
    a0, a1 = _ordered3(V[0, ax], V[1, ax], V[2, ax], dv0, dv1, dv2)
    b0, b1 = _ordered3(U[0, ax], U[1, ax], U[2, ax], du0, du1, du2)
    if min(a1, b1) - max(a0, b0) <= eps:
        return False
    # the intervals overlap; a crossing must also reach more than eps inside both faces (faces that only
    # touch along an edge, crossing by rounding, overlap on the line but have no depth)
    return max(_depth(V, U), _depth(U, V)) > eps


@njit()
def _normal(T: FloatArray, n: FloatArray) -> None:  # pragma: no cover - numba
    """``n`` = (T[1] - T[0]) x (T[2] - T[0])."""
    ux, uy, uz = T[1, 0] - T[0, 0], T[1, 1] - T[0, 1], T[1, 2] - T[0, 2]
    wx, wy, wz = T[2, 0] - T[0, 0], T[2, 1] - T[0, 1], T[2, 2] - T[0, 2]
    n[0], n[1], n[2] = uy * wz - uz * wy, uz * wx - ux * wz, ux * wy - uy * wx


@njit()
def _inward_margins(T: FloatArray, m: FloatArray, c: FloatArray) -> None:  # pragma: no cover - numba
    """In-plane inward unit normals ``m[k]`` of T's edges ``k -> k+1``, and offsets ``c[k]`` (written).

    The margin of a point p of T's plane inside edge k is ``m[k] . p - c[k]``.
    """
    n = np.empty(3)
    _normal(T, n)
    for k in range(3):
        j = (k + 1) % 3
        ex, ey, ez = T[j, 0] - T[k, 0], T[j, 1] - T[k, 1], T[j, 2] - T[k, 2]
        wx, wy, wz = n[1] * ez - n[2] * ey, n[2] * ex - n[0] * ez, n[0] * ey - n[1] * ex
        lw = np.sqrt(wx * wx + wy * wy + wz * wz)
        if lw > 0:
            wx, wy, wz = wx / lw, wy / lw, wz / lw
        m[k, 0], m[k, 1], m[k, 2] = wx, wy, wz
        c[k] = wx * T[k, 0] + wy * T[k, 1] + wz * T[k, 2]


@njit()
def _depth(V: FloatArray, U: FloatArray) -> float:  # pragma: no cover - numba
    """How deep V's cut through U's plane reaches inside both V and U.

    The largest, over the segment ``V ∩ plane(U)``, of the smallest margin of the point inside the edges
    of V and of U.
    """
    n = np.empty(3)
    _normal(U, n)
    ln = np.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
    if ln == 0:
        return 0.0
    for x in range(3):
        n[x] /= ln
    d = np.empty(3)
    for k in range(3):
        d[k] = (V[k, 0] - U[0, 0]) * n[0] + (V[k, 1] - U[0, 1]) * n[1] + (V[k, 2] - U[0, 2]) * n[2]
    pts = np.empty((6, 3))
    npts = 0
    for k in range(3):
        j = (k + 1) % 3
        if d[k] == 0:
            for x in range(3):
                pts[npts, x] = V[k, x]
            npts += 1
        elif d[k] * d[j] < 0:
            r = d[k] / (d[k] - d[j])
            for x in range(3):
                pts[npts, x] = V[k, x] + (V[j, x] - V[k, x]) * r
            npts += 1
    if npts < 2:
        return 0.0
    # the two points farthest apart bound the segment
    bi, bj, best = 0, 1, -1.0
    for i in range(npts):
        for j in range(i + 1, npts):
            e0, e1, e2 = pts[i, 0] - pts[j, 0], pts[i, 1] - pts[j, 1], pts[i, 2] - pts[j, 2]
            q = e0 * e0 + e1 * e1 + e2 * e2
            if q > best:
                bi, bj, best = i, j, q
    P, Q = pts[bi], pts[bj]
    mv, cv = np.empty((3, 3)), np.empty(3)
    mu, cu = np.empty((3, 3)), np.empty(3)
    _inward_margins(V, mv, cv)
    _inward_margins(U, mu, cu)
    f0 = np.empty(6)
    f1 = np.empty(6)
    for k in range(3):
        f0[k] = mv[k, 0] * P[0] + mv[k, 1] * P[1] + mv[k, 2] * P[2] - cv[k]
        f1[k] = mv[k, 0] * Q[0] + mv[k, 1] * Q[1] + mv[k, 2] * Q[2] - cv[k]
        f0[k + 3] = mu[k, 0] * P[0] + mu[k, 1] * P[1] + mu[k, 2] * P[2] - cu[k]
        f1[k + 3] = mu[k, 0] * Q[0] + mu[k, 1] * Q[1] + mu[k, 2] * Q[2] - cu[k]
    # the smallest margin is concave in t: its maximum is at an end or where two margins cross
    ts = np.empty(17)
    ts[0], ts[1] = 0.0, 1.0
    nt = 2
    for a in range(6):
        for b in range(a + 1, 6):
            da, db = f1[a] - f0[a], f1[b] - f0[b]
            if da != db:
                t = (f0[b] - f0[a]) / (da - db)
                if 0.0 < t < 1.0:
                    ts[nt] = t
                    nt += 1
    best = -np.inf
    for i in range(nt):
        lo = np.inf
        for k in range(6):
            lo = min(lo, f0[k] + ts[i] * (f1[k] - f0[k]))
        best = max(best, lo)
    return best


@njit()
def _ordered3(p0: float, p1: float, p2: float, d0: float, d1: float, d2: float) -> tuple[float, float]:
    # put the vertex that is alone on its side of the plane first
    if d0 * d1 > 0:
        return _interval(p2, p0, p1, d2, d0, d1)
    if d0 * d2 > 0:
        return _interval(p1, p0, p2, d1, d0, d2)
    if d1 * d2 > 0 or d0 != 0:
        return _interval(p0, p1, p2, d0, d1, d2)
    if d1 != 0:
        return _interval(p1, p0, p2, d1, d0, d2)
    return _interval(p2, p0, p1, d2, d0, d1)  # pragma: no cover - numba


@njit()
def _cells(v: FloatArray, f: IntArray, h: float, lo: FloatArray) -> tuple[
    FloatArray, FloatArray, IntArray, IntArray, IntArray
]:  # pragma: no cover - numba
    """Bounding boxes, their grid cell ranges, and one (cell key, face) entry per covered cell."""
    m = f.shape[0]
    tmin = np.empty((m, 3))
    tmax = np.empty((m, 3))
    cmin = np.empty((m, 3), dtype=np.int64)
    cmax = np.empty((m, 3), dtype=np.int64)
    total = 0
    for i in range(m):
        for d in range(3):
            a = min(v[f[i, 0], d], v[f[i, 1], d], v[f[i, 2], d])
            b = max(v[f[i, 0], d], v[f[i, 1], d], v[f[i, 2], d])
            tmin[i, d], tmax[i, d] = a, b
            cmin[i, d] = int((a - lo[d]) / h)
            cmax[i, d] = int((b - lo[d]) / h)
        total += (cmax[i, 0] - cmin[i, 0] + 1) * (cmax[i, 1] - cmin[i, 1] + 1) * (cmax[i, 2] - cmin[i, 2] + 1)
    entries = np.empty(total, dtype=np.int64)
    k = 0
    big = 1 << 20
    for i in range(m):
        for x in range(cmin[i, 0], cmax[i, 0] + 1):
            for y in range(cmin[i, 1], cmax[i, 1] + 1):
                for z in range(cmin[i, 2], cmax[i, 2] + 1):
                    entries[k] = ((x * big + y) * big + z)
                    k += 1
    return tmin, tmax, cmin, cmax, entries


@njit()
def _owners(cmin: IntArray, cmax: IntArray, total: int) -> IntArray:  # pragma: no cover - numba
    ids = np.empty(total, dtype=np.int64)
    k = 0
    for i in range(cmin.shape[0]):
        n = (cmax[i, 0] - cmin[i, 0] + 1) * (cmax[i, 1] - cmin[i, 1] + 1) * (cmax[i, 2] - cmin[i, 2] + 1)
        for _ in range(n):
            ids[k] = i
            k += 1
    return ids


@njit()
def _search(v: FloatArray, f: IntArray, bmin: FloatArray, bmax: FloatArray, cmin: IntArray,
            keys: IntArray, ids: IntArray, eps: float, max_pairs: int) -> tuple[int, int]:  # pragma: no cover
    """Narrow phase over grid cells (``bmin, bmax, cmin`` per face; ``keys, ids`` per entry, by cell)."""
    big = 1 << 20
    total = keys.shape[0]
    V = np.empty((3, 3))
    U = np.empty((3, 3))
    mask = np.empty(total, dtype=np.int64)
    tested = 0
    s = 0
    while s < total:
        e = s + 1
        while e < total and keys[e] == keys[s]:
            e += 1
        if e - s > 1:
            key = keys[s]
            c0 = key // (big * big)
            c1 = (key // big) % big
            c2 = key % big
            # bit d: the entry's box starts in this cell along axis d. A pair is tested in the cell that
            # holds the lower corner of the boxes' overlap, i.e. where together they start on every axis.
            for p in range(s, e):
                t = ids[p]
                mask[p] = (cmin[t, 0] == c0) | ((cmin[t, 1] == c1) << 1) | ((cmin[t, 2] == c2) << 2)
            for p in range(s, e):
                mp = mask[p]
                i = ids[p]
                for q in range(p + 1, e):
                    if (mp | mask[q]) != 7:
                        continue
                    j = ids[q]
                    if (bmin[i, 0] > bmax[j, 0] + eps or bmin[j, 0] > bmax[i, 0] + eps
                            or bmin[i, 1] > bmax[j, 1] + eps or bmin[j, 1] > bmax[i, 1] + eps
                            or bmin[i, 2] > bmax[j, 2] + eps or bmin[j, 2] > bmax[i, 2] + eps):
                        continue
                    fi0, fi1, fi2 = f[i, 0], f[i, 1], f[i, 2]
                    fj0, fj1, fj2 = f[j, 0], f[j, 1], f[j, 2]
                    if (fi0 == fj0 or fi0 == fj1 or fi0 == fj2 or fi1 == fj0 or fi1 == fj1 or fi1 == fj2
                            or fi2 == fj0 or fi2 == fj1 or fi2 == fj2):
                        continue
                    for a in range(3):
                        for d in range(3):
                            V[a, d] = v[f[i, a], d]
                            U[a, d] = v[f[j, a], d]
                    tested += 1
                    if tri_tri(V, U, eps):
                        return i, j
                    if tested > max_pairs:
                        return -2, -2
        s = e
    return -1, -1


def first_self_intersection(
    vertices: FloatArray, faces: IntArray, tol: float, max_pairs: int = 200_000_000
) -> tuple[int, int] | None:
    """Return a pair of intersecting non-adjacent faces, or None.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    tol : float
        Relative tolerance: intersections shallower than ``tol * diag`` are ignored.
    max_pairs : int
        Give up (return None) after this many narrow-phase tests.

    Returns
    -------
    (i, j) or None
    """
    v = np.ascontiguousarray(vertices, dtype=np.float64)
    f = np.ascontiguousarray(faces, dtype=np.int64)
    lo = v.min(axis=0)
    diag = float(np.linalg.norm(v.max(axis=0) - lo))
    # cell size from the typical face size (a sample of faces is plenty)
    sample = f[:: max(1, len(f) // 20000)]
    tri = v[sample]
    edges = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2)
    h = max(float(np.median(edges.max(axis=1))) * 2.0, diag * 1e-6)
    # keep the grid index within range for very elongated meshes
    h = max(h, diag / 500_000.0)
    tmin, tmax, cmin, cmax, keys = _cells(v, f, h, lo)
    ids = _owners(cmin, cmax, len(keys))
    order = np.argsort(keys, kind="stable")  # numpy's radix sort for int64 keys
    i, j = _search(v, f, tmin, tmax, cmin, keys[order], ids[order], tol * diag, max_pairs)
    if i < 0:
        return None
    return int(i), int(j)
