"""Finger lines against a surface's nearby faces (numba; imported on first use by :mod:`polydactyl.robust`).

A finger travels along a line ``o + t d``; its contact is the first face it enters (``t`` smallest, the face's
inward normal along ``d``) with ``|t| <= h``. Each finger searches only its own candidate faces (a CSR list),
chosen by the caller to contain every face the line can reach.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit
from ._typing import FloatArray, IntArray

__all__ = ["cast_mesh", "cast_polygon", "ray_triangle"]


@njit(inline="always")
def ray_triangle(ox: float, oy: float, oz: float, dx: float, dy: float, dz: float, ax: float, ay: float,
                 az: float, bx: float, by: float, bz: float, cx: float, cy: float, cz: float
                 ) -> float:  # pragma: no cover - numba
    """``t`` where the line ``o + t d`` meets triangle ``abc`` (Moller–Trumbore), ``inf`` when it misses."""
    e1x, e1y, e1z = bx - ax, by - ay, bz - az
    e2x, e2y, e2z = cx - ax, cy - ay, cz - az
    px, py, pz = dy * e2z - dz * e2y, dz * e2x - dx * e2z, dx * e2y - dy * e2x
    det = e1x * px + e1y * py + e1z * pz
    if abs(det) < 1e-300:
        return np.inf
    inv = 1.0 / det
    sx, sy, sz = ox - ax, oy - ay, oz - az
    u = (sx * px + sy * py + sz * pz) * inv
    if u < 0.0 or u > 1.0:
        return np.inf
    qx, qy, qz = sy * e1z - sz * e1y, sz * e1x - sx * e1z, sx * e1y - sy * e1x
    v = (dx * qx + dy * qy + dz * qz) * inv
    if v < 0.0 or u + v > 1.0:
        return np.inf
    return (e2x * qx + e2y * qy + e2z * qz) * inv


@njit()
def cast_mesh(V: FloatArray, F: IntArray, Nf: FloatArray, ptr: IntArray, idx: IntArray, Org: FloatArray,
              D: FloatArray, h: float) -> tuple[FloatArray, FloatArray, np.ndarray]:  # pragma: no cover
    """Triangles: ``Org, D (S, k, 3)``; finger ``i`` searches faces ``idx[ptr[i]:ptr[i + 1]]``.

    Returns the contacts ``(S, k, 3)``, their faces' inward normals and a hit mask ``(S, k)``.
    """
    S, k, _ = Org.shape
    Q = np.zeros((S, k, 3))
    M = np.zeros((S, k, 3))
    hit = np.zeros((S, k), dtype=np.bool_)
    for s in range(S):
        for i in range(k):
            ox, oy, oz = Org[s, i, 0], Org[s, i, 1], Org[s, i, 2]
            dx, dy, dz = D[s, i, 0], D[s, i, 1], D[s, i, 2]
            best = np.inf
            bf = -1
            for j in range(ptr[i], ptr[i + 1]):
                f = idx[j]
                if Nf[f, 0] * dx + Nf[f, 1] * dy + Nf[f, 2] * dz <= 0.0:
                    continue  # the finger would leave the object through this face, not enter it
                a, b, c = F[f, 0], F[f, 1], F[f, 2]
                t = ray_triangle(ox, oy, oz, dx, dy, dz, V[a, 0], V[a, 1], V[a, 2], V[b, 0], V[b, 1], V[b, 2],
                                 V[c, 0], V[c, 1], V[c, 2])
                if -h <= t < best:
                    best = t
                    bf = f
            if bf >= 0 and best <= h:
                hit[s, i] = True
                Q[s, i, 0] = ox + best * dx
                Q[s, i, 1] = oy + best * dy
                Q[s, i, 2] = oz + best * dz
                M[s, i, 0] = Nf[bf, 0]
                M[s, i, 1] = Nf[bf, 1]
                M[s, i, 2] = Nf[bf, 2]
    return Q, M, hit


@njit()
def cast_polygon(V: FloatArray, Ne: FloatArray, Org: FloatArray, D: FloatArray, h: float
                 ) -> tuple[FloatArray, FloatArray, np.ndarray]:  # pragma: no cover
    """Polygon edges ``V[e] -> V[e + 1]`` (every edge is a candidate): as :func:`cast_mesh` in 2D."""
    S, k, _ = Org.shape
    n = V.shape[0]
    Q = np.zeros((S, k, 2))
    M = np.zeros((S, k, 2))
    hit = np.zeros((S, k), dtype=np.bool_)
    for s in range(S):
        for i in range(k):
            ox, oy = Org[s, i, 0], Org[s, i, 1]
            dx, dy = D[s, i, 0], D[s, i, 1]
            best = np.inf
            be = -1
            for e in range(n):
                if Ne[e, 0] * dx + Ne[e, 1] * dy <= 0.0:
                    continue
                ax, ay = V[e, 0], V[e, 1]
                ex, ey = V[(e + 1) % n, 0] - ax, V[(e + 1) % n, 1] - ay
                det = dx * (-ey) - dy * (-ex)
                if det == 0.0:
                    continue
                rx, ry = ax - ox, ay - oy
                t = (rx * (-ey) - ry * (-ex)) / det
                u = (dx * ry - dy * rx) / det
                if u < 0.0 or u > 1.0:
                    continue
                if -h <= t < best:
                    best = t
                    be = e
            if be >= 0 and best <= h:
                hit[s, i] = True
                Q[s, i, 0] = ox + best * dx
                Q[s, i, 1] = oy + best * dy
                M[s, i, 0] = Ne[be, 0]
                M[s, i, 1] = Ne[be, 1]
    return Q, M, hit
