r"""A dense two-phase simplex for the small linear programs of the synthesis searches (numba).

The minimal-grip search of :mod:`polydactyl.synthesis.mss` solves about a thousand LPs per grip, each with
20-25 variables and 30-80 constraints. ``scipy.optimize.linprog`` spends about 2 ms on each, three
quarters of it checking options and building sparse matrices around HiGHS's 0.5 ms; a dense tableau on
data this small needs tens of microseconds. :func:`small_lp` solves

.. math::

    \min_x c^T x \quad\text{s.t.}\quad A_{ub} x \le b_{ub},\ A_{eq} x = b_{eq},\ l \le x \le u

for bounds of three kinds (``(0, None)``, ``(None, None)`` and fixed ``(v, v)``), the kinds the searches use:
fixed variables are substituted, free ones split into two non-negative parts, rows and columns equilibrated
(largest entry 1), and the standard-form LP solved by the tableau simplex of :mod:`polydactyl._simplex`
(Dantzig's rule, Bland's rule after ``4 (m + n)`` pivots against cycling). Every answer is checked a
posteriori in the caller's own units: a solution whose residuals or bounds exceed the tolerance, an
iteration limit, or a reduced cost left negative (unbounded) is reported as failed, and the caller falls back
to HiGHS. An optimal vertex is exact up to rounding, but where the optimum is not unique it need not be the
vertex HiGHS returns.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit
from ._simplex import _drive_out, _run_simplex
from ._typing import FloatArray

__all__ = ["LP_FAILED", "LP_INFEASIBLE", "LP_OPTIMAL", "small_lp"]

LP_OPTIMAL = 0
LP_INFEASIBLE = 1
LP_FAILED = 2  # iteration limit, unbounded, or a solution that fails its check: use HiGHS

_PIV_TOL = 1e-9
_OPT_TOL = 1e-10
_FEAS_TOL = 1e-9


@njit()
def _standard_simplex(
    A: FloatArray, b: FloatArray, c: FloatArray, n_ub: int, piv_tol: float, opt_tol: float, feas_tol: float,
    x: FloatArray,
) -> int:  # pragma: no cover - numba
    """``min c.x`` s.t. the first ``n_ub`` rows of ``A x <= b``, the others ``=``, ``x >= 0``; x in place.

    Returns 0 optimal, 1 infeasible, 2 failed. The tableau's columns: ``n`` structural, ``n_ub`` slacks, one
    artificial per row that its slack cannot start (equality rows and rows with ``b < 0``), the right side.
    """
    m, n = A.shape
    n_art = 0
    for i in range(m):
        if i >= n_ub or b[i] < 0.0:
            n_art += 1
    ns = n + n_ub
    ncol = ns + n_art + 1
    rhs = ncol - 1
    T = np.zeros((m + 1, ncol))
    basis = np.empty(m, dtype=np.int64)
    a = 0
    for i in range(m):
        sg = 1.0
        if b[i] < 0.0:
            sg = -1.0
        for j in range(n):
            T[i, j] = sg * A[i, j]
        if i < n_ub:
            T[i, n + i] = sg
        T[i, rhs] = sg * b[i]
        if i >= n_ub or b[i] < 0.0:
            T[i, ns + a] = 1.0
            basis[i] = ns + a
            a += 1
            # phase one: minimise the sum of the artificials (their reduced costs are zero)
            for j in range(ns):
                T[m, j] -= T[i, j]
            T[m, rhs] -= T[i, rhs]
        else:
            basis[i] = n + i
    maxit = 50 * (m + ncol)
    pr = np.empty(ncol)
    if n_art:
        st = _run_simplex(T, basis, m, ns, opt_tol, piv_tol, maxit)
        if st != 0:
            return 2
        if -T[m, rhs] > feas_tol:
            return 1
        _drive_out(T, basis, m, ns, piv_tol, pr)
    # phase two
    for j in range(ncol):
        T[m, j] = 0.0
    for j in range(n):
        T[m, j] = c[j]
    for i in range(m):
        k = basis[i]
        if k < n and c[k] != 0.0:
            f = c[k]
            for j in range(ncol):
                T[m, j] -= f * T[i, j]
    st = _run_simplex(T, basis, m, ns, opt_tol, piv_tol, maxit)
    if st != 0:
        return 2
    # a column left with a negative reduced cost had no positive entry: unbounded (or noise); not ours
    for j in range(ns):
        if T[m, j] < -1e3 * opt_tol:
            return 2
    for j in range(n):
        x[j] = 0.0
    for i in range(m):
        if basis[i] < n:
            x[basis[i]] = max(T[i, rhs], 0.0)
    return 0


def small_lp(
    c: FloatArray,
    A_ub: FloatArray | None,
    b_ub: FloatArray | None,
    A_eq: FloatArray | None,
    b_eq: FloatArray | None,
    bounds: list[tuple[float | None, float | None]],
) -> tuple[int, FloatArray | None]:
    """Solve a small dense LP (see the module); ``(status, x)`` with ``x`` None unless optimal.

    ``bounds`` holds one ``(lo, hi)`` per variable: ``(0, None)``, ``(None, None)`` or ``(v, v)``; any other
    kind raises ``ValueError`` (this is an internal solver: the callers know their bounds).
    """
    c = np.asarray(c, dtype=float)
    nv = len(c)
    if len(bounds) != nv:
        raise ValueError(f"small_lp: {len(bounds)} bounds for {nv} variables")
    A_ub = np.zeros((0, nv)) if A_ub is None else np.asarray(A_ub, dtype=float).reshape(-1, nv)
    b_ub = np.zeros(0) if b_ub is None else np.asarray(b_ub, dtype=float)
    A_eq = np.zeros((0, nv)) if A_eq is None else np.asarray(A_eq, dtype=float).reshape(-1, nv)
    b_eq = np.zeros(0) if b_eq is None else np.asarray(b_eq, dtype=float)
    fixed = np.zeros(nv, dtype=bool)
    free = np.zeros(nv, dtype=bool)
    val = np.zeros(nv)
    for j, (lo, hi) in enumerate(bounds):
        if lo is None and hi is None:
            free[j] = True
        elif lo is not None and hi is not None and lo == hi:
            fixed[j] = True
            val[j] = lo
        elif not (lo == 0 and hi is None):
            raise ValueError(
                f"small_lp: bound {(lo, hi)} of variable {j} is not (0, None), (None, None) or fixed")
    A = np.vstack([A_ub, A_eq])
    b = np.concatenate([b_ub, b_eq]) - A[:, fixed] @ val[fixed]
    keep = ~fixed
    cols = np.flatnonzero(keep)
    # free columns split into x+ and x- (appended after the kept columns)
    fcols = np.flatnonzero(free[cols])
    As = np.hstack([A[:, cols], -A[:, cols[fcols]]])
    cs = np.concatenate([c[cols], -c[cols[fcols]]])
    # equilibrate: rows then columns to a largest entry of 1 (zero rows and columns untouched)
    rmax = np.abs(As).max(axis=1) if As.size else np.zeros(len(b))
    rs = np.where(rmax > 0, 1.0 / np.where(rmax > 0, rmax, 1.0), 1.0)
    As = As * rs[:, None]
    bs = b * rs
    cmax = np.abs(As).max(axis=0) if As.size else np.zeros(As.shape[1])
    cs_ = np.where(cmax > 0, 1.0 / np.where(cmax > 0, cmax, 1.0), 1.0)
    As = As * cs_[None, :]
    cc = cs * cs_
    cn = np.abs(cc).max() if cc.size else 0.0
    if cn > 0:
        cc = cc / cn
    xs = np.empty(As.shape[1])
    st = int(_standard_simplex(np.ascontiguousarray(As), bs, cc, len(b_ub), _PIV_TOL, _OPT_TOL, _FEAS_TOL,
                               xs))
    if st != LP_OPTIMAL:
        return st, None
    xs = xs * cs_
    x = val.copy()
    nk = len(cols)
    x[cols] = xs[:nk]
    x[cols[fcols]] -= xs[nk:]
    # the a posteriori check, in the caller's units
    scale = 1.0 + np.abs(x).max()
    if len(b_ub):
        amax = np.abs(A_ub).max(axis=1)
        if np.any(A_ub @ x - b_ub > _FEAS_TOL * 1e2 * (1.0 + amax * scale)):
            return LP_FAILED, None
    if len(b_eq):
        amax = np.abs(A_eq).max(axis=1)
        if np.any(np.abs(A_eq @ x - b_eq) > _FEAS_TOL * 1e2 * (1.0 + amax * scale)):
            return LP_FAILED, None
    return LP_OPTIMAL, x
