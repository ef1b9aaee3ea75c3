r"""A dense, batched simplex method for the closure margin LP (numba).

For primitive wrenches ``w_1..w_N`` (rows of ``W``, shape ``(N, D)``) we solve

.. math::

    t^* = \max t \quad \text{s.t.}\quad \sum_i \alpha_i w_i = 0,\ \sum_i \alpha_i = 1,\ \alpha_i \ge t.

``0 in conv W`` iff ``t* >= 0``; ``0 in int conv W`` (force closure) iff ``t* > 0`` and ``rank W = D``.

Two observations make a tiny dense simplex both fast and well conditioned:

* the constraint ``W^T alpha = 0`` is invariant under any invertible change of wrench coordinates, so we
  first scale the columns of ``W`` to unit norm and orthonormalise them (modified Gram-Schmidt, with a
  second pass where the first cancelled much):
  ``W S^{-1} = Q R``. The LP on ``Q`` has the same ``t*`` and ``alpha``, its data are O(1) whatever the units,
  and Gram-Schmidt reveals the rank on the way;
* substituting ``beta = alpha - t`` leaves ``r + 1`` equality rows (``r = rank W``) over ``N + 1`` columns,
  solved by a two-phase tableau simplex (Dantzig's rule, switching to Bland's rule against cycling on this
  highly degenerate problem).

The dual of the LP is the certificate: at the optimum there are ``y, z`` with ``y . q_i + z >= 0`` and
``z = t*``; mapped back, ``c = S^{-1} R^{-1} y`` satisfies ``c . w_i >= -t*`` for every primitive wrench.
When ``0`` is not even in the affine hull of ``W`` (phase one fails) the Farkas multipliers give ``c`` with
``c . w_i > 0`` for all ``i``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._jit import njit
from ._typing import FloatArray, IntArray

__all__ = ["STATUS_FAILED", "STATUS_INFEASIBLE", "STATUS_OPTIMAL", "margin_lp_batch"]

STATUS_OPTIMAL = 0
STATUS_INFEASIBLE = 1  # 0 is not in the affine hull of the wrenches
STATUS_FAILED = 2  # iteration limit or numerical trouble: the caller falls back to HiGHS


@njit()
def _pivot(
    T: FloatArray, basis: IntArray, row: int, col: int, pr: FloatArray
) -> None:  # pragma: no cover - numba
    """Pivot on ``T[row, col]``; ``pr`` (``>= T.shape[1]``) is workspace for the scaled pivot row.

    Callers start their index variables as ``np.int64(-1)``, not ``-1``: numba's type inference meets a plain
    constant as ``Literal[int](-1)`` before the loop that reassigns it, and compiles a second copy of every
    kernel called with it (seconds of every cold start; ``tests/test_startup.py`` checks there are none).
    """
    nrow, ncol = T.shape
    inv = 1.0 / T[row, col]
    # the scaled pivot row in its own buffer: the row updates below then read memory they do not write,
    # and the compiler vectorises them (twice as fast as updating from the tableau's own row)
    for j in range(ncol):
        pr[j] = T[row, j] * inv
    pr[col] = 1.0
    for i in range(nrow):
        if i == row:
            for j in range(ncol):
                T[i, j] = pr[j]
        else:
            f = T[i, col]
            if f != 0.0:
                for j in range(ncol):
                    T[i, j] -= f * pr[j]
                T[i, col] = 0.0
    basis[row] = col


@njit()
def _run_simplex(
    T: FloatArray, basis: IntArray, m: int, nenter: int, opt_tol: float, piv_tol: float, maxit: int
) -> int:  # pragma: no cover - numba
    """Minimise the objective in row m over the first ``nenter`` columns. 0 optimal, 2 iteration limit."""
    rhs = T.shape[1] - 1
    it = 0
    switch = 4 * (m + nenter)
    # A column with a negative reduced cost but no positive entry cannot be unbounded here (both phases
    # have bounded objectives): it is rounding noise. Block it until the next pivot changes the tableau.
    blocked = np.zeros(nenter, dtype=np.bool_)
    pr = np.empty(T.shape[1])
    while True:
        col: Any = np.int64(-1)
        if it < switch:
            best = -opt_tol
            for j in range(nenter):
                if not blocked[j] and T[m, j] < best:
                    best = T[m, j]
                    col = j
        else:
            for j in range(nenter):
                if not blocked[j] and T[m, j] < -opt_tol:
                    col = j
                    break
        if col < 0:
            return 0
        row: Any = np.int64(-1)
        best_ratio = np.inf
        best_piv = 0.0
        for i in range(m):
            a = T[i, col]
            if a > piv_tol:
                b = T[i, rhs]
                if b < 0.0:
                    b = 0.0
                ratio = b / a
                if row < 0 or ratio < best_ratio - 1e-13:
                    row, best_ratio, best_piv = i, ratio, a
                elif ratio <= best_ratio + 1e-13:
                    if it >= switch:
                        if basis[i] < basis[row]:
                            row, best_ratio, best_piv = i, ratio, a
                    elif a > best_piv:
                        row, best_ratio, best_piv = i, ratio, a
        if row < 0:
            blocked[col] = True
            continue
        _pivot(T, basis, row, col, pr)
        for j in range(nenter):
            blocked[j] = False
        it += 1
        if it > maxit:
            return 2


@njit()
def _drive_out(
    T: FloatArray, basis: IntArray, m: int, ns: int, piv_tol: float, pr: FloatArray
) -> None:  # pragma: no cover - numba
    """After phase one: pivot every artificial (a basic column ``>= ns``) out on its row's largest entry.

    A row with no entry above ``piv_tol`` among the first ``ns`` columns is redundant: its artificial stays
    basic at zero (pivots never change that row's right side).
    """
    for k in range(m):
        if basis[k] >= ns:
            best: Any = np.int64(-1)
            bval = piv_tol
            for j in range(ns):
                if abs(T[k, j]) > bval:
                    bval = abs(T[k, j])
                    best = j
            if best >= 0:
                _pivot(T, basis, k, best, pr)


@njit()
def _solve_one(
    W: FloatArray,
    rank_tol: float,
    piv_tol: float,
    opt_tol: float,
    feas_tol: float,
    alpha_out: FloatArray,
    cert_out: FloatArray,
    QT: FloatArray,
    R: FloatArray,
    tbuf: FloatArray,
) -> tuple[int, float, int]:  # pragma: no cover - numba
    """One margin LP; ``QT (D, N)``, ``R (D, D)`` and ``tbuf`` are workspace reused across a batch."""
    N, D = W.shape
    # --- whitening: column scaling, then modified Gram-Schmidt with reorthogonalisation, on the
    # transposed wrenches (rows of QT are contiguous: every inner loop below runs over N unit-stride).
    scale = np.empty(D)
    smax = 0.0
    for j in range(D):
        s = 0.0
        for i in range(N):
            s += W[i, j] * W[i, j]
        s = np.sqrt(s)
        scale[j] = s
        if s > smax:
            smax = s
    # a coordinate that is zero up to rounding (e.g. torques of a disc's radial normals) stays zero:
    # scaling it to unit norm would promote rounding noise to a direction
    zero = np.zeros(D, dtype=np.bool_)
    for j in range(D):
        if scale[j] <= rank_tol * smax:
            zero[j] = True
            scale[j] = 1.0
    R[:, :] = 0.0
    indep = np.zeros(D, dtype=np.int64)
    r: Any = np.int64(0)
    for j in range(D):
        if zero[j]:
            continue
        v = QT[r]
        inv_s = 1.0 / scale[j]
        for i in range(N):
            v[i] = W[i, j] * inv_s
        nv = 0.0
        for i in range(N):
            nv += v[i] * v[i]
        nv = np.sqrt(nv)
        for _ in range(2):
            if r == 0:
                break
            for k in range(r):
                qk = QT[k]
                h = 0.0
                for i in range(N):
                    h += qk[i] * v[i]
                R[k, j] += h
                for i in range(N):
                    v[i] -= h * qk[i]
            n0 = nv
            nv = 0.0
            for i in range(N):
                nv += v[i] * v[i]
            nv = np.sqrt(nv)
            # "twice is enough" (Giraud et al. 2005): a second pass only when the first cancelled much
            if nv > 0.7 * n0:
                break
        if nv > rank_tol:
            inv_n = 1.0 / nv
            for i in range(N):
                v[i] *= inv_n
            R[r, j] = nv
            indep[r] = j
            r += 1
    # --- tableau: rows 0..r-1 (Q^T), row r (sum), row m = r + 1 objective.
    m = r + 1
    ns = N + 2  # beta_1..beta_N, t+, t-
    ncol = ns + m + 1
    T = tbuf[: (m + 1) * ncol].reshape((m + 1, ncol))
    T[:, :] = 0.0
    basis = np.empty(m, dtype=np.int64)
    for k in range(r):
        s = 0.0
        qk = QT[k]
        Tk = T[k]
        for i in range(N):
            Tk[i] = qk[i]
            s += qk[i]
        Tk[N] = s
        Tk[N + 1] = -s
    for i in range(N):
        T[r, i] = 1.0
    T[r, N] = N
    T[r, N + 1] = -N
    T[r, ncol - 1] = 1.0
    for k in range(m):
        T[k, ns + k] = 1.0
        basis[k] = ns + k
    for j in range(ns):
        s = 0.0
        for k in range(m):
            s += T[k, j]
        T[m, j] = -s
    T[m, ncol - 1] = -1.0
    maxit = 50 * (m + ns)
    st = _run_simplex(T, basis, m, ns, opt_tol, piv_tol, maxit)
    if st != 0:
        return 2, 0.0, r
    if -T[m, ncol - 1] > feas_tol:
        # Farkas: pi = 1 - d_art; y.q_i + z <= 0, z > 0, so c = -y separates strictly.
        y = np.empty(r)
        for k in range(r):
            y[k] = -(1.0 - T[m, ns + k])
        _map_back(R, indep, r, scale, y, cert_out)
        for i in range(N):
            alpha_out[i] = np.nan
        return 1, -np.inf, r
    _drive_out(T, basis, m, ns, piv_tol, tbuf[(m + 1) * ncol :])
    # phase two: minimise -t = -(t+ - t-)
    for j in range(ncol):
        T[m, j] = 0.0
    T[m, N] = -1.0
    T[m, N + 1] = 1.0
    for k in range(m):
        cb = 0.0
        if basis[k] == N:
            cb = -1.0
        elif basis[k] == N + 1:
            cb = 1.0
        if cb != 0.0:
            for j in range(ncol):
                T[m, j] -= cb * T[k, j]
    st = _run_simplex(T, basis, m, ns, opt_tol, piv_tol, maxit)
    if st != 0:
        return 2, 0.0, r
    x = np.zeros(ns)
    for k in range(m):
        if basis[k] < ns:
            x[basis[k]] = T[k, ncol - 1]
    t = x[N] - x[N + 1]
    for i in range(N):
        alpha_out[i] = x[i] + t
    y = np.empty(r)
    for k in range(r):
        y[k] = T[m, ns + k]
    _map_back(R, indep, r, scale, y, cert_out)
    return 0, t, r


@njit()
def _map_back(
    R: FloatArray, indep: IntArray, r: int, scale: FloatArray, y: FloatArray, c: FloatArray
) -> None:  # pragma: no cover - numba
    """C = S^{-1} R_sub^{-1} y, scattered to the independent coordinates (others 0)."""
    u = np.zeros(r)
    for a in range(r - 1, -1, -1):
        s = y[a]
        for b in range(a + 1, r):
            s -= R[a, indep[b]] * u[b]
        u[a] = s / R[a, indep[a]]
    for j in range(c.shape[0]):
        c[j] = 0.0
    for a in range(r):
        c[indep[a]] = u[a] / scale[indep[a]]


@njit()
def _verified(W: FloatArray, st: int, alpha: FloatArray, c: FloatArray) -> bool:  # pragma: no cover
    """A posteriori check of one solution, in the original coordinates.

    Optimal: ``|sum_i alpha_i w_i| <= 1e-8 max|w|`` and ``|sum alpha - 1| <= 1e-8``. Infeasible: the
    Farkas direction separates, ``c . w_i > 1e-9 |c| max|w_i|`` for every ``i`` (the tableau can lose
    phase one on highly degenerate sets, e.g. two exactly opposite frictional contacts: a closure grasp
    reported "0 not in the affine hull").
    """
    N, D = W.shape
    if st == 0:
        wmax = 0.0
        for i in range(N):
            for j in range(D):
                wmax = max(wmax, abs(W[i, j]))
        wmax = max(wmax, 1e-300)
        for j in range(D):
            s = 0.0
            for i in range(N):
                s += alpha[i] * W[i, j]
            if not abs(s) <= 1e-8 * wmax:  # NaN fails too
                return False
        tot = 0.0
        for i in range(N):
            tot += alpha[i]
        return abs(tot - 1.0) <= 1e-8
    cn = 0.0
    for j in range(D):
        cn += c[j] * c[j]
    wn = 0.0
    for i in range(N):
        s = 0.0
        for j in range(D):
            s += W[i, j] * W[i, j]
        wn = max(wn, s)
    size = max(np.sqrt(cn * wn), 1e-300)
    for i in range(N):
        s = 0.0
        for j in range(D):
            s += c[j] * W[i, j]
        if not s > 1e-9 * size:
            return False
    return True


@njit()
def combination_forces(
    alpha: FloatArray, t: FloatArray, W: FloatArray, F: FloatArray, k: int
) -> tuple[FloatArray, FloatArray, FloatArray]:  # pragma: no cover - numba
    """Contact forces of the optimal combinations, clipped into the cones and normalised to sum 1.

    ``a = max(alpha, 0) / sum`` (0 where ``alpha`` is NaN); returns the weight per contact ``(B, k)``, the
    force per contact ``sum_m a F`` ``(B, k, dF)`` and the residual ``|sum a w|`` (``inf`` where ``t`` is
    not finite). Edges are contact-major, ``m = N / k`` per contact.
    """
    B, N, D = W.shape
    dF = F.shape[2]
    m = N // k
    weights = np.zeros((B, k))
    forces = np.zeros((B, k, dF))
    residual = np.empty(B)
    a = np.empty(N)
    net = np.empty(D)
    for b in range(B):
        tot = 0.0
        for i in range(N):
            x = alpha[b, i]
            x = x if x > 0.0 else 0.0  # NaN -> 0
            a[i] = x
            tot += x
        inv = 1.0 / tot if tot > 0.0 else 0.0
        for j in range(D):
            net[j] = 0.0
        for i in range(N):
            x = a[i] * inv
            c = i // m
            weights[b, c] += x
            for j in range(dF):
                forces[b, c, j] += x * F[b, i, j]
            for j in range(D):
                net[j] += x * W[b, i, j]
        if np.isfinite(t[b]):
            s = 0.0
            for j in range(D):
                s += net[j] * net[j]
            residual[b] = np.sqrt(s)
        else:
            residual[b] = np.inf
    return weights, forces, residual


@njit()
def margin_lp_batch(
    W: FloatArray,
    rank_tol: float,
    piv_tol: float,
    opt_tol: float,
    feas_tol: float,
) -> tuple[FloatArray, FloatArray, FloatArray, IntArray, IntArray]:  # pragma: no cover - numba
    """Solve the margin LP for every grasp of a batch.

    Parameters
    ----------
    W : (B, N, D) float
        Primitive wrenches.
    rank_tol, piv_tol, opt_tol, feas_tol : float
        See :class:`polydactyl.Tolerances`.

    Returns
    -------
    t : (B,) float
        ``t*`` (``-inf`` when 0 is not in the affine hull).
    alpha : (B, N) float
        Optimal combination (``alpha = beta + t``; NaN when infeasible).
    cert : (B, D) float
        Dual direction ``c`` (see module docstring), in the original wrench coordinates.
    rank : (B,) int
    status : (B,) int
        0 optimal, 1 infeasible, 2 failed (including a solution that fails its a posteriori check,
        :func:`_verified`): the caller falls back to HiGHS.
    """
    B, N, D = W.shape
    t = np.empty(B)
    alpha = np.empty((B, N))
    cert = np.zeros((B, D))
    rank = np.empty(B, dtype=np.int64)
    status = np.empty(B, dtype=np.int64)
    QT = np.empty((D, N))
    R = np.empty((D, D))
    tbuf = np.empty((D + 3) * (N + D + 4))  # the largest tableau, then one pivot row
    for b in range(B):
        st, tb, rb = _solve_one(
            W[b], rank_tol, piv_tol, opt_tol, feas_tol, alpha[b], cert[b], QT, R, tbuf
        )
        if st != 2 and not _verified(W[b], st, alpha[b], cert[b]):
            st = 2
        t[b] = tb
        rank[b] = rb
        status[b] = st
    return t, alpha, cert, rank, status


@njit()
def pyramid_wrenches_3d(
    points: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    torsion: FloatArray,
    ref: FloatArray,
    rho: FloatArray,
    m: int,
    mu_factor: float,
    soft: bool,
) -> tuple[FloatArray, FloatArray, FloatArray]:  # pragma: no cover - numba
    """Fused construction of 3D pyramid primitive wrenches (same frame as ``tangent_basis``).

    Returns ``W (B, k*m*s, 6)``, edge forces ``(B, k*m*s, 3)`` and edge torsion ``(B, k*m*s)``, ``s`` = 2
    for soft contacts (each edge with torsion +gamma, then -gamma), else 1. Contact-major order, matching
    :func:`polydactyl.wrench.primitive_wrenches`.
    """
    B, k, _ = points.shape
    s = 2 if soft else 1
    N = k * m * s
    W = np.empty((B, N, 6))
    F = np.empty((B, N, 3))
    Tq = np.zeros((B, N))
    ca = np.empty(m)
    sa = np.empty(m)
    for j in range(m):
        a = 2.0 * np.pi * j / m
        ca[j] = np.cos(a)
        sa[j] = np.sin(a)
    for b in range(B):
        inv = 1.0 / rho[b]
        for i in range(k):
            n0, n1, n2 = normals[b, i, 0], normals[b, i, 1], normals[b, i, 2]
            a0, a1, a2 = abs(n0), abs(n1), abs(n2)
            # t1 = n x e, e the axis least aligned with n (ties: lowest index, as np.argmin)
            if a0 <= a1 and a0 <= a2:
                t0, t1_, t2 = 0.0, n2, -n1
            elif a1 <= a2:
                t0, t1_, t2 = -n2, 0.0, n0
            else:
                t0, t1_, t2 = n1, -n0, 0.0
            tn = np.sqrt(t0 * t0 + t1_ * t1_ + t2 * t2)
            t0 /= tn
            t1_ /= tn
            t2 /= tn
            u0 = n1 * t2 - n2 * t1_
            u1 = n2 * t0 - n0 * t2
            u2 = n0 * t1_ - n1 * t0
            r0 = points[b, i, 0] - ref[b, 0]
            r1 = points[b, i, 1] - ref[b, 1]
            r2 = points[b, i, 2] - ref[b, 2]
            mf = mu[b, i] * mu_factor
            g = torsion[b, i]
            for sgn in range(s):
                sg = 1.0 if sgn == 0 else -1.0
                for j in range(m):
                    e = i * m * s + sgn * m + j
                    f0 = n0 + mf * (ca[j] * t0 + sa[j] * u0)
                    f1 = n1 + mf * (ca[j] * t1_ + sa[j] * u1)
                    f2 = n2 + mf * (ca[j] * t2 + sa[j] * u2)
                    F[b, e, 0] = f0
                    F[b, e, 1] = f1
                    F[b, e, 2] = f2
                    W[b, e, 0] = f0
                    W[b, e, 1] = f1
                    W[b, e, 2] = f2
                    tq0 = r1 * f2 - r2 * f1
                    tq1 = r2 * f0 - r0 * f2
                    tq2 = r0 * f1 - r1 * f0
                    if soft:
                        Tq[b, e] = sg * g
                        tq0 += sg * g * n0
                        tq1 += sg * g * n1
                        tq2 += sg * g * n2
                    W[b, e, 3] = tq0 * inv
                    W[b, e, 4] = tq1 * inv
                    W[b, e, 5] = tq2 * inv
    return W, F, Tq
