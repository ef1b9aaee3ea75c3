"""Fused MSS reductions for meshes: boundary wrenches generated on the fly inside the streaming pivot.

Materialising the ``3N x 6`` wrench matrix of a million-triangle mesh costs more (memory traffic) than the
reduction itself, so for meshes the rows are computed where they are used. The pivot steps (ratio test,
rank-one update) are shared with :func:`polydactyl.convex._stream`.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from .._typing import FloatArray, IntArray
from ..convex import _ratio_step, _replace_column

__all__ = ["mesh_rows", "mesh_stream"]


@njit(inline="always")
def _row(V: FloatArray, F: IntArray, c0: FloatArray, rho: float, i: int, y: FloatArray,
         lift: bool) -> float:  # pragma: no cover - numba
    """Wrench of boundary point i (triangle i // 3, point (c + v_k) / 2) into y; return its weight."""
    t = i // 3
    k = i - 3 * t
    a, b, c = F[t, 0], F[t, 1], F[t, 2]
    ux, uy, uz = V[b, 0] - V[a, 0], V[b, 1] - V[a, 1], V[b, 2] - V[a, 2]
    wx, wy, wz = V[c, 0] - V[a, 0], V[c, 1] - V[a, 1], V[c, 2] - V[a, 2]
    nx, ny, nz = uy * wz - uz * wy, uz * wx - ux * wz, ux * wy - uy * wx
    ln = np.sqrt(nx * nx + ny * ny + nz * nz)
    nx, ny, nz = -nx / ln, -ny / ln, -nz / ln
    vk = F[t, k]
    px = 0.5 * ((V[a, 0] + V[b, 0] + V[c, 0]) / 3.0 + V[vk, 0])
    py = 0.5 * ((V[a, 1] + V[b, 1] + V[c, 1]) / 3.0 + V[vk, 1])
    pz = 0.5 * ((V[a, 2] + V[b, 2] + V[c, 2]) / 3.0 + V[vk, 2])
    rx, ry, rz = (px - c0[0]) / rho, (py - c0[1]) / rho, (pz - c0[2]) / rho
    y[0], y[1], y[2] = nx, ny, nz
    y[3], y[4], y[5] = ry * nz - rz * ny, rz * nx - rx * nz, rx * ny - ry * nx
    if lift:
        y[6] = 1.0
    return ln / 6.0


@njit()
def mesh_rows(V: FloatArray, F: IntArray, c0: FloatArray, rho: float,
              idx: IntArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:  # pragma: no cover
    """Points, inward normals, wrenches and weights of the boundary points ``idx``."""
    m = idx.shape[0]
    P = np.empty((m, 3))
    Nn = np.empty((m, 3))
    W = np.empty((m, 6))
    w = np.empty(m)
    y = np.empty(6)
    for j in range(m):
        i = idx[j]
        w[j] = _row(V, F, c0, rho, i, y, False)
        for d in range(6):
            W[j, d] = y[d]
        t = i // 3
        k = i - 3 * t
        vk = F[t, k]
        for d in range(3):
            P[j, d] = 0.5 * ((V[F[t, 0], d] + V[F[t, 1], d] + V[F[t, 2], d]) / 3.0 + V[vk, d])
            Nn[j, d] = y[d]
    return P, Nn, W, w


@njit()
def mesh_stream(
    V: FloatArray, F: IntArray, c0: FloatArray, rho: float, tol: float, lift: bool,
    gidx: IntArray, ginv: float,
) -> tuple[IntArray, int, FloatArray]:  # pragma: no cover - numba
    """Streaming (conic or affine) Carathéodory over the 3 F boundary points of a mesh.

    Affine (``lift``): weights ``area / 3``. Conic: weights of the Steinitz construction,
    ``a_i * ginv`` off ``gidx`` and ``a_g (ginv - 1 / a_g)`` on it. Returns the basis, its size, and the
    exact weighted sum of all rows (the target; for ``lift`` its last entry is the total weight).
    """
    N = 3 * F.shape[0]
    E = 7 if lift else 6
    isg = np.zeros(N, dtype=np.bool_)
    for g in gidx:
        isg[g] = True
    y = np.empty(7)
    target = np.zeros(E)
    Q = np.zeros((E, E))
    basis = np.empty(E, dtype=np.int64)
    r = 0
    v = np.empty(E)
    # pass 1: target, and a first set of independent rows (scale-free: wrench rows are O(1))
    for i in range(N):
        a = _row(V, F, c0, rho, i, y, lift)
        if not lift:
            a = a * (ginv - 1.0 / a) if isg[i] else a * ginv
        for d in range(E):
            target[d] += a * y[d]
        if a <= 0.0 or r == E:
            continue
        for d in range(E):
            v[d] = y[d]
        for _ in range(2):
            for kk in range(r):
                h = 0.0
                for d in range(E):
                    h += Q[d, kk] * v[d]
                for d in range(E):
                    v[d] -= h * Q[d, kk]
        nv = 0.0
        for d in range(E):
            nv += v[d] * v[d]
        nv = np.sqrt(nv)
        if nv > tol:
            for d in range(E):
                Q[d, r] = v[d] / nv
            basis[r] = i
            r += 1
    Qr = np.ascontiguousarray(Q[:, :r])
    M = np.empty((r, r))
    wB = np.empty(r)
    yb = np.empty(7)
    for j in range(r):
        a = _row(V, F, c0, rho, basis[j], yb, lift)
        if not lift:
            a = a * (ginv - 1.0 / a) if isg[basis[j]] else a * ginv
        wB[j] = a
        for kk in range(r):
            s = 0.0
            for d in range(E):
                s += Qr[d, kk] * yb[d]
            M[kk, j] = s
    Minv = np.linalg.inv(M)
    # `done`: rows whose weight is already in the basis (initial members included), so that a member
    # that leaves the basis before the scan reaches its index is not counted twice
    in_basis = np.zeros(N, dtype=np.bool_)
    for j in range(r):
        in_basis[basis[j]] = True
    c = np.empty(r)
    lam = np.empty(r)
    since = 0
    for i in range(N):
        if in_basis[i]:
            continue
        in_basis[i] = True
        a = _row(V, F, c0, rho, i, y, lift)
        if not lift:
            a = a * (ginv - 1.0 / a) if isg[i] else a * ginv
        if a <= 0.0:
            continue
        for kk in range(r):
            s = 0.0
            for d in range(E):
                s += Qr[d, kk] * y[d]
            c[kk] = s
        for j in range(r):
            s = 0.0
            for kk in range(r):
                s += Minv[j, kk] * c[kk]
            lam[j] = s
        leave, theta = _ratio_step(wB, lam, a)
        if leave >= 0:
            basis[leave] = i
            wB[leave] = a - theta
            since += 1
            if since >= 512:
                for j in range(r):
                    _row(V, F, c0, rho, basis[j], yb, lift)
                    for kk in range(r):
                        s = 0.0
                        for d in range(E):
                            s += Qr[d, kk] * yb[d]
                        M[kk, j] = s
                Minv = np.linalg.inv(M)
                since = 0
            else:
                _replace_column(Minv, lam, leave)
    return basis[:r].copy(), r, target
