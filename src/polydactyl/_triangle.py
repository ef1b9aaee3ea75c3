r"""Minimal-area enclosing triangle of a convex polygon in O(n) (numba kernels).

The algorithm is O'Rourke, Aggarwal, Maddila and Baldwin (1986), in the formulation of Parvu and Gilbert's
implementation (the one OpenCV ships), rewritten here in float64 with scale-relative tolerances and
orientation predicates instead of angle comparisons in degrees with absolute epsilons.

Conventions inside this module: the polygon is **clockwise** (that is how the pointer logic is stated), has
no repeated or collinear vertices, and ``n >= 4``. For each edge ``C = [p[c-1], p[c]]`` (side C flush with
it), heights are signed distances from line C, positive on the polygon's side; two pointers ``a`` (side A,
flush with ``[p[a-1], p[a]]`` or tangent at ``p[a-1]``) and ``b`` (side B, flush with ``[p[b-1], p[b]]`` or
tangent at ``p[b]``) only ever advance, so the whole sweep is linear. ``gamma(q)`` is the point of line A at
twice the height of ``q``: the line through ``gamma(q)`` and ``q`` has ``q`` as its midpoint between A and
C. Every candidate triangle is validated by Klee's property (each side's midpoint touches the polygon) and
the smallest valid one is kept.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._jit import njit
from ._typing import FloatArray

__all__ = ["brute_force_triangle", "convex_ccw", "finish", "midpoint_gap", "min_triangle_cw", "prepare"]

Line = tuple[float, float, float, float]  # (x0, y0, nx, ny) of line C

_FLUSH = 0
_A_TANGENT = 1
_B_TANGENT = 2


@njit()
def _line(P: FloatArray, c: int) -> Line:  # pragma: no cover - numba
    """Line C as (x0, y0, nx, ny): height = (x - x0) nx + (y - y0) ny, positive inside (clockwise P)."""
    n = P.shape[0]
    x0, y0 = P[(c - 1) % n, 0], P[(c - 1) % n, 1]
    ex, ey = P[c % n, 0] - x0, P[c % n, 1] - y0
    ln = np.sqrt(ex * ex + ey * ey)
    return x0, y0, ey / ln, -ex / ln


@njit()
def _h(L: Line, x: float, y: float) -> float:  # pragma: no cover - numba
    """Signed height of (x, y) above line C."""
    return (x - L[0]) * L[2] + (y - L[1]) * L[3]


@njit()
def _hi(P: FloatArray, L: Line, i: int) -> float:  # pragma: no cover - numba
    n = P.shape[0]
    return _h(L, P[i % n, 0], P[i % n, 1])


@njit()
def _point_at_height(L: Line, x0: float, y0: float, x1: float, y1: float,
                     target: float) -> tuple[bool, float, float]:  # pragma: no cover - numba
    """The point of the line through (x0, y0), (x1, y1) at signed height ``target`` above line C."""
    h0 = _h(L, x0, y0)
    h1 = _h(L, x1, y1)
    dh = h1 - h0
    scale = abs(h0) + abs(h1) + abs(target) + 1e-300
    if abs(dh) <= 1e-13 * scale:
        if abs(h0 - target) <= 1e-12 * scale:  # the line itself is at that height
            return True, x0, y0
        return False, 0.0, 0.0
    t = (target - h0) / dh
    return True, x0 + t * (x1 - x0), y0 + t * (y1 - y0)


@njit()
def _gamma(P: FloatArray, a: int, L: Line,
           q: int) -> tuple[bool, float, float]:  # pragma: no cover - numba
    n = P.shape[0]
    return _point_at_height(L, P[(a - 1) % n, 0], P[(a - 1) % n, 1], P[a % n, 0], P[a % n, 1],
                            2.0 * _hi(P, L, q))


@njit()
def _cuts(P: FloatArray, L: Line, gx: float, gy: float, b: int,
          tol: float) -> int:  # pragma: no cover - numba
    """Where the line through gamma and p[b] enters the polygon near p[b]: 1 below, -1 above, 0 tangent.

    The line runs down from gamma (on side A, higher) through p[b]; the polygon's interior is on its right
    (clockwise polygon). A neighbour of p[b] strictly on the left is outside: the line cuts the polygon
    on that neighbour's side, below p[b] if the neighbour is lower, above if higher.
    """
    n = P.shape[0]
    bx, by = P[b % n, 0], P[b % n, 1]
    dx, dy = bx - gx, by - gy
    ln = np.sqrt(dx * dx + dy * dy)
    if ln == 0.0:
        return 0
    res = 0
    best = tol
    for nb in ((b - 1) % n, (b + 1) % n):
        s = (dx * (P[nb, 1] - by) - dy * (P[nb, 0] - bx)) / ln  # > 0: left of the line, outside
        if s > best:
            best = s
            res = 1 if _hi(P, L, nb) <= _hi(P, L, b) else -1
    return res


@njit()
def _intersect(x0: float, y0: float, x1: float, y1: float, x2: float, y2: float, x3: float, y3: float
               ) -> tuple[bool, float, float]:  # pragma: no cover - numba
    """Intersection of line (p0, p1) with line (p2, p3)."""
    ax, ay = x1 - x0, y1 - y0
    bx, by = x3 - x2, y3 - y2
    den = ax * by - ay * bx
    if abs(den) <= 1e-14 * (abs(ax * by) + abs(ay * bx)) or den == 0.0:
        return False, 0.0, 0.0
    t = ((x2 - x0) * by - (y2 - y0) * bx) / den
    return True, x0 + t * ax, y0 + t * ay


@njit()
def _on_segment(px: float, py: float, x0: float, y0: float, x1: float, y1: float,
                tol: float) -> bool:  # pragma: no cover - numba
    ex, ey = x1 - x0, y1 - y0
    l2 = ex * ex + ey * ey
    t = ((px - x0) * ex + (py - y0) * ey) / l2
    qx, qy = x0 + t * ex, y0 + t * ey
    d = np.sqrt((px - qx) ** 2 + (py - qy) ** 2)
    ln = np.sqrt(l2)
    return d <= tol and t >= -tol / ln and t <= 1.0 + tol / ln


@njit()
def min_triangle_cw(P: FloatArray, tol: float,
                    ptol: float) -> tuple[FloatArray, float, int]:  # pragma: no cover - numba
    """The minimal enclosing triangle of a clockwise convex polygon ``P`` (n >= 4), linear time.

    ``tol`` is the (absolute) tolerance of Klee's midpoint validation, ``ptol`` the much smaller one of the
    pointer moves (height comparisons and the tangency test: dense hulls have nearly equal heights).
    Returns ``(vertices (3, 2), area, candidates_validated)``; area ``inf`` if no candidate validated.
    """
    n = P.shape[0]
    a: Any = np.int64(1)
    b: Any = np.int64(2)
    best_area = np.inf
    best = np.zeros((3, 2))
    valid_count = 0
    for c in range(n):
        L = _line(P, c)
        # advance b to the right chain
        guard = 0
        while _hi(P, L, b + 1) >= _hi(P, L, b) - ptol and guard < n:
            b = (b + 1) % n
            guard += 1
        # move a if it is low and b if it is high
        guard = 0
        while _hi(P, L, b) > _hi(P, L, a) + ptol and guard < 2 * n:
            ok, gx, gy = _gamma(P, a, L, a)
            if ok and _cuts(P, L, gx, gy, b, ptol) == 1:
                b = (b + 1) % n
            else:
                a = (a + 1) % n
            guard += 1
        # search for the tangency of side B
        guard = 0
        while guard < n:
            ok, gx, gy = _gamma(P, a, L, b)
            if ok and _cuts(P, L, gx, gy, b, ptol) == 1 and _hi(P, L, b) >= _hi(P, L, a - 1) - ptol:
                b = (b + 1) % n
                guard += 1
            else:
                break
        cx0, cy0 = P[(c - 1) % n, 0], P[(c - 1) % n, 1]
        cx1, cy1 = P[c, 0], P[c, 1]
        ax0, ay0 = P[(a - 1) % n, 0], P[(a - 1) % n, 1]
        ax1, ay1 = P[a % n, 0], P[a % n, 1]
        ok, gx, gy = _gamma(P, a, L, b)
        not_tangent = (ok and _cuts(P, L, gx, gy, b, ptol) == -1) or _hi(P, L, b) < _hi(P, L, a - 1) - ptol
        if not_tangent:
            # side B flush with [b-1, b]
            bx0, by0 = P[(b - 1) % n, 0], P[(b - 1) % n, 1]
            bx1, by1 = P[b % n, 0], P[b % n, 1]
            flag = _FLUSH
            ok1, vax, vay = _intersect(bx0, by0, bx1, by1, cx0, cy0, cx1, cy1)
            ok2, vcx, vcy = _intersect(bx0, by0, bx1, by1, ax0, ay0, ax1, ay1)
            if ok1 and ok2:
                mx, my = 0.5 * (vax + vcx), 0.5 * (vay + vcy)
                if _h(L, mx, my) < _hi(P, L, a - 1) - ptol:
                    # side A tangent at p[a-1]: through the point of B at twice its height
                    ok3, qx, qy = _point_at_height(L, bx0, by0, bx1, by1, 2.0 * _hi(P, L, a - 1))
                    if ok3:
                        ax1, ay1 = qx, qy
                        flag = _A_TANGENT
        else:
            if not ok:
                continue
            bx0, by0 = gx, gy
            bx1, by1 = P[b % n, 0], P[b % n, 1]
            flag = _B_TANGENT
        # the triangle: vC = A x B, vB = A x C, vA = B x C
        o1, vcx, vcy = _intersect(ax0, ay0, ax1, ay1, bx0, by0, bx1, by1)
        o2, vbx, vby = _intersect(ax0, ay0, ax1, ay1, cx0, cy0, cx1, cy1)
        o3, vax, vay = _intersect(bx0, by0, bx1, by1, cx0, cy0, cx1, cy1)
        if not (o1 and o2 and o3):
            continue
        # Klee: every side's midpoint touches the polygon
        mAx, mAy = 0.5 * (vbx + vcx), 0.5 * (vby + vcy)
        mBx, mBy = 0.5 * (vax + vcx), 0.5 * (vay + vcy)
        mCx, mCy = 0.5 * (vax + vbx), 0.5 * (vay + vby)
        if flag == _A_TANGENT:
            va = np.sqrt((mAx - P[(a - 1) % n, 0]) ** 2 + (mAy - P[(a - 1) % n, 1]) ** 2) <= tol
        else:
            va = _on_segment(mAx, mAy, ax0, ay0, ax1, ay1, tol)
        if flag == _B_TANGENT:
            vb = np.sqrt((mBx - P[b % n, 0]) ** 2 + (mBy - P[b % n, 1]) ** 2) <= tol
        else:
            vb = _on_segment(mBx, mBy, bx0, by0, bx1, by1, tol)
        vc = _on_segment(mCx, mCy, cx0, cy0, cx1, cy1, tol)
        if not (va and vb and vc):
            continue
        valid_count += 1
        area = 0.5 * abs((vbx - vax) * (vcy - vay) - (vby - vay) * (vcx - vax))
        if area < best_area:
            best_area = area
            best[0, 0], best[0, 1] = vax, vay
            best[1, 0], best[1, 1] = vbx, vby
            best[2, 0], best[2, 1] = vcx, vcy
    return best, best_area, valid_count


@njit()
def _encloses(P: FloatArray, T: FloatArray, tol: float) -> bool:  # pragma: no cover - numba
    s = (T[1, 0] - T[0, 0]) * (T[2, 1] - T[0, 1]) - (T[1, 1] - T[0, 1]) * (T[2, 0] - T[0, 0])
    if s == 0.0:
        return False
    sg = 1.0 if s > 0 else -1.0
    for k in range(3):
        x0, y0 = T[k, 0], T[k, 1]
        x1, y1 = T[(k + 1) % 3, 0], T[(k + 1) % 3, 1]
        ln = np.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2)
        for i in range(P.shape[0]):
            if sg * ((x1 - x0) * (P[i, 1] - y0) - (y1 - y0) * (P[i, 0] - x0)) / ln < -tol:
                return False
    return True


@njit()
def brute_force_triangle(P: FloatArray, tol: float) -> tuple[FloatArray, float]:  # pragma: no cover - numba
    """The reference: every triangle with side C flush and sides A, B flush or tangent at their midpoint.

    A minimal enclosing triangle has a flush side and the midpoints of the others on the polygon (Klee);
    each of those is flush, or tangent at a vertex that is its midpoint (two tangent sides give a family of
    equal area ending in a flush configuration). O(n^4): for tests on small polygons. ``P`` clockwise.
    """
    n = P.shape[0]
    best = np.zeros((3, 2))
    best_area = np.inf
    T = np.empty((3, 2))
    for c in range(n):
        L = _line(P, c)
        cx0, cy0 = P[(c - 1) % n, 0], P[(c - 1) % n, 1]
        cx1, cy1 = P[c, 0], P[c, 1]
        for a in range(n):
            if a == c:
                continue
            ax0, ay0 = P[(a - 1) % n, 0], P[(a - 1) % n, 1]
            ax1, ay1 = P[a, 0], P[a, 1]
            for k in range(n):
                for mode in range(3):
                    if mode == 0:  # B flush with edge k
                        if k == c or k == a:
                            continue
                        bx0, by0 = P[(k - 1) % n, 0], P[(k - 1) % n, 1]
                        bx1, by1 = P[k, 0], P[k, 1]
                        sx0, sy0, sx1, sy1 = ax0, ay0, ax1, ay1
                    elif mode == 1:  # A flush with edge a, B tangent at vertex k with midpoint k
                        ok, gx, gy = _point_at_height(L, ax0, ay0, ax1, ay1, 2.0 * _hi(P, L, k))
                        if not ok:
                            continue
                        bx0, by0, bx1, by1 = gx, gy, P[k, 0], P[k, 1]
                        sx0, sy0, sx1, sy1 = ax0, ay0, ax1, ay1
                    else:  # B flush with edge a, A tangent at vertex k with midpoint k
                        ok, gx, gy = _point_at_height(L, ax0, ay0, ax1, ay1, 2.0 * _hi(P, L, k))
                        if not ok:
                            continue
                        bx0, by0, bx1, by1 = ax0, ay0, ax1, ay1
                        sx0, sy0, sx1, sy1 = gx, gy, P[k, 0], P[k, 1]
                    o1, x1, y1 = _intersect(sx0, sy0, sx1, sy1, bx0, by0, bx1, by1)
                    o2, x2, y2 = _intersect(sx0, sy0, sx1, sy1, cx0, cy0, cx1, cy1)
                    o3, x3, y3 = _intersect(bx0, by0, bx1, by1, cx0, cy0, cx1, cy1)
                    if not (o1 and o2 and o3):
                        continue
                    T[0, 0], T[0, 1] = x3, y3
                    T[1, 0], T[1, 1] = x2, y2
                    T[2, 0], T[2, 1] = x1, y1
                    area = 0.5 * abs((x2 - x3) * (y1 - y3) - (y2 - y3) * (x1 - x3))
                    if area < best_area and _encloses(P, T, tol):
                        best_area = area
                        best[:] = T
    return best, best_area


@njit()
def convex_ccw(Q: FloatArray) -> int:  # pragma: no cover - numba
    """1 if ``Q`` is a strictly convex counter-clockwise polygon in order, -1 if clockwise, else 0."""
    n = Q.shape[0]
    sgn = 0
    total = 0.0
    for i in range(n):
        ex, ey = Q[(i + 1) % n, 0] - Q[i, 0], Q[(i + 1) % n, 1] - Q[i, 1]
        fx, fy = Q[(i + 2) % n, 0] - Q[(i + 1) % n, 0], Q[(i + 2) % n, 1] - Q[(i + 1) % n, 1]
        cr = ex * fy - ey * fx
        lim = 1e-12 * np.sqrt((ex * ex + ey * ey) * (fx * fx + fy * fy))
        s = 1 if cr > lim else (-1 if cr < -lim else 0)
        if s == 0 or (sgn != 0 and s != sgn):
            return 0
        sgn = s
        total += np.arctan2(cr, ex * fx + ey * fy)
    if abs(abs(total) - 2 * np.pi) > 1e-6:
        return 0  # winds more than once: not simple
    return sgn


@njit()
def midpoint_gap(H: FloatArray, X: FloatArray) -> float:  # pragma: no cover - numba
    """Largest distance from the points ``X`` to the boundary of the closed polygon ``H``."""
    n = H.shape[0]
    out = 0.0
    for k in range(X.shape[0]):
        best = np.inf
        for i in range(n):
            ax, ay = H[i, 0], H[i, 1]
            ex, ey = H[(i + 1) % n, 0] - ax, H[(i + 1) % n, 1] - ay
            t = ((X[k, 0] - ax) * ex + (X[k, 1] - ay) * ey) / (ex * ex + ey * ey)
            t = min(max(t, 0.0), 1.0)
            d = (ax + t * ex - X[k, 0]) ** 2 + (ay + t * ey - X[k, 1]) ** 2
            if d < best:
                best = d
        out = max(out, np.sqrt(best))
    return out


@njit()
def prepare(P: FloatArray) -> tuple[bool, float, float, float]:  # pragma: no cover - numba
    """One pass over the input: all finite?, centre (x, y), and size (largest |coordinate - centre|)."""
    n = P.shape[0]
    sx = 0.0
    sy = 0.0
    for i in range(n):
        if not (np.isfinite(P[i, 0]) and np.isfinite(P[i, 1])):
            return False, 0.0, 0.0, 0.0
        sx += P[i, 0]
        sy += P[i, 1]
    cx, cy = sx / n, sy / n
    size = 0.0
    for i in range(n):
        size = max(size, abs(P[i, 0] - cx), abs(P[i, 1] - cy))
    return True, cx, cy, size


@njit()
def finish(T: FloatArray,
           H: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, float]:  # pragma: no cover - numba
    """Counter-clockwise vertices, side midpoints, inward side normals and the midpoint gap."""
    V = T.copy()
    if (V[1, 0] - V[0, 0]) * (V[2, 1] - V[0, 1]) - (V[1, 1] - V[0, 1]) * (V[2, 0] - V[0, 0]) < 0:
        for j in range(2):
            V[1, j], V[2, j] = T[2, j], T[1, j]
    M = np.empty((3, 2))
    N = np.empty((3, 2))
    for k in range(3):
        ex, ey = V[(k + 1) % 3, 0] - V[k, 0], V[(k + 1) % 3, 1] - V[k, 1]
        ln = np.sqrt(ex * ex + ey * ey)
        M[k, 0], M[k, 1] = V[k, 0] + 0.5 * ex, V[k, 1] + 0.5 * ey
        N[k, 0], N[k, 1] = -ey / ln, ex / ln
    return V, M, N, midpoint_gap(H, M)
