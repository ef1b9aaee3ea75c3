"""Pairwise kernels over the contacts of a batch of grasps (numba; imported on first use)."""

from __future__ import annotations

import numpy as np

from ._jit import njit
from ._typing import FloatArray

__all__ = ["first_duplicate"]


@njit()
def first_duplicate(p: FloatArray, n: FloatArray, tol: float) -> tuple[int, int, int]:  # pragma: no cover
    """First (grasp, i, j), i < j, with |p_i - p_j| <= tol * (largest distance) and |n_i - n_j| <= tol.

    ``(-1, -1, -1)`` when there is none. One pass over the k^2 pairs of each grasp, no k x k table.
    """
    B, k, d = p.shape
    for g in range(B):
        far = 0.0
        for i in range(k):
            for j in range(i + 1, k):
                s = 0.0
                for c in range(d):
                    e = p[g, i, c] - p[g, j, c]
                    s += e * e
                if s > far:
                    far = s
        lim = (tol * max(np.sqrt(far), 1e-300)) ** 2
        for i in range(k):
            for j in range(i + 1, k):
                s = 0.0
                sn = 0.0
                for c in range(d):
                    e = p[g, i, c] - p[g, j, c]
                    s += e * e
                    e = n[g, i, c] - n[g, j, c]
                    sn += e * e
                if s <= lim and sn <= tol * tol:
                    return g, i, j
    return -1, -1, -1
