r"""Exact friction cones: the closure margin as a second-order-cone program (Clarabel).

With contact frames ``(n_i, t1_i, t2_i)`` and local forces ``f_i = (f_n, f_t1, f_t2[, m_n])`` we solve

.. math::

    t^* = \max t \ \text{ s.t. }\ \sum_i G_i f_i = 0,\ \sum_i f_{n,i} = 1,\
    \mu_i (f_{n,i} - t) \ge \|f_{t,i}\|,\ f_{n,i} - t \ge 0,\ [\gamma_i (f_{n,i} - t) \ge |m_{n,i}|]

where ``G_i`` maps local forces to wrenches. ``t* > 0`` means forces strictly inside every *open* friction
cone sum to zero (Ponce et al. 1993, Prop. 1); with ``rank [G_1 .. G_k] = D`` this is force closure. The dual
multiplier ``c`` of the wrench-balance rows satisfies ``c . G_i f >= -t* f_n`` for every ``f`` in the exact
cone of contact ``i``: for ``t* <= 0`` a certificate that the contacts cannot produce ``-c``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ._typing import FloatArray
from .errors import MissingDependencyError, SolverError

__all__ = ["socp_margin"]


def _clarabel():  # type: ignore[no-untyped-def]
    try:
        import clarabel
    except ImportError:  # pragma: no cover - clarabel is a core dependency
        raise MissingDependencyError(
            "exact 3D friction cones need the SOCP solver clarabel: pip install clarabel "
            "(or use cone='pyramid:8')"
        ) from None
    return clarabel


def socp_margin(
    G: FloatArray,
    mu: FloatArray,
    torsion: FloatArray,
    soft: bool,
    rank_tol: float,
) -> tuple[int, float, FloatArray, FloatArray, int]:
    """Solve the exact-cone margin problem for one grasp.

    Parameters
    ----------
    G : (k, D, r) float
        Local-to-wrench maps (``r`` = 3 hard, 4 soft).
    mu : (k,) float
    torsion : (k,) float
    soft : bool
    rank_tol : float
        Relative singular-value threshold for the rank of the achievable wrench directions.

    Returns
    -------
    status : int
        0 solved, 1 infeasible (0 not in the affine hull of achievable wrenches).
    t : float
        ``t*`` (``-inf`` if infeasible).
    forces : (k, r) float
        Optimal local forces (NaN if infeasible).
    cert : (D,) float
        The dual direction ``c`` (see module docstring).
    rank : int
        Rank of the achievable wrench directions.

    Raises
    ------
    SolverError
        When Clarabel neither solves the problem nor certifies infeasibility.
    """
    clarabel = _clarabel()
    k, D, r = G.shape
    n = k * r + 1
    it = n - 1
    M = G.transpose(1, 0, 2).reshape(D, k * r)  # columns contact-major
    # directions that can actually be produced: tangents only with mu > 0, torsion only with gamma > 0
    allowed = np.ones((k, r), dtype=bool)
    allowed[:, 1:3] = (mu > 0)[:, None]
    if soft:
        allowed[:, 3] = torsion > 0
    Ma = M[:, allowed.ravel()]
    colnorm = np.linalg.norm(Ma, axis=0)
    U, S, _ = np.linalg.svd(Ma / np.where(colnorm > 0, colnorm, 1.0), full_matrices=True)
    rank = int(np.sum(S > rank_tol * S[0]))
    # whiten the wrench rows: the balance constraint is invariant under invertible row transforms
    U2, S2, _ = np.linalg.svd(M, full_matrices=False)
    keep = S2 > rank_tol * S2[0]
    Tw = (U2[:, keep] / S2[keep]).T  # (r', D)
    Mw = Tw @ M
    rows_eq = Mw.shape[0] + 1
    A_eq = np.zeros((rows_eq, n))
    A_eq[:-1, :-1] = Mw
    A_eq[-1, 0 : k * r : r] = 1.0
    b_eq = np.zeros(rows_eq)
    b_eq[-1] = 1.0
    blocks_A = [A_eq]
    blocks_b = [b_eq]
    cones = [clarabel.ZeroConeT(rows_eq)]
    n_nn = k * (3 if soft else 1)
    A_nn = np.zeros((n_nn, n))
    row = 0
    for i in range(k):
        A_nn[row, i * r] = -1.0
        A_nn[row, it] = 1.0
        row += 1
        if soft:
            g = torsion[i]
            for sgn in (1.0, -1.0):
                A_nn[row, i * r] = -g
                A_nn[row, it] = g
                A_nn[row, i * r + 3] = sgn
                row += 1
    blocks_A.append(A_nn)
    blocks_b.append(np.zeros(n_nn))
    cones.append(clarabel.NonnegativeConeT(n_nn))
    for i in range(k):
        A_s = np.zeros((3, n))
        A_s[0, i * r] = -mu[i]
        A_s[0, it] = mu[i]
        A_s[1, i * r + 1] = -1.0
        A_s[2, i * r + 2] = -1.0
        blocks_A.append(A_s)
        blocks_b.append(np.zeros(3))
        cones.append(clarabel.SecondOrderConeT(3))
    A = sp.csc_matrix(np.vstack(blocks_A))
    b = np.concatenate(blocks_b)
    q = np.zeros(n)
    q[it] = -1.0
    P = sp.csc_matrix((n, n))
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = 1e-10
    settings.tol_gap_rel = 1e-10
    settings.tol_feas = 1e-10
    settings.tol_infeas_abs = 1e-10
    settings.tol_infeas_rel = 1e-10
    solver = clarabel.DefaultSolver(P, q, A, b, cones, settings)
    sol = solver.solve()
    status = str(sol.status)
    z = np.asarray(sol.z)
    zw = z[: rows_eq - 1]
    cert = Tw.T @ zw
    if status in ("Solved", "AlmostSolved"):
        x = np.asarray(sol.x)
        return 0, float(x[it]), x[:-1].reshape(k, r), cert, rank
    if status in ("PrimalInfeasible", "AlmostPrimalInfeasible"):
        return 1, -np.inf, np.full((k, r), np.nan), cert, rank
    raise SolverError(
        f"Clarabel could not decide the exact-cone closure problem (status {status}); "
        "try cone='pyramid:16' or check the contacts",
        solver_status=status,
    )
