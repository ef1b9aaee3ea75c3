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

from ._typing import FloatArray, IntArray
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
    # only the singular values are needed (full_matrices=True would build a (k r)^2 matrix: 180 GB at
    # k = 50,000 hard contacts); every matrix below is assembled sparse, memory linear in k
    S = np.linalg.svd(Ma / np.where(colnorm > 0, colnorm, 1.0), compute_uv=False)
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
    cones = [clarabel.ZeroConeT(rows_eq)]
    idx = np.arange(k)
    normal = idx * r  # the column of each contact's normal force
    rows_l: list[IntArray] = []
    cols_l: list[IntArray] = []
    vals_l: list[FloatArray] = []

    def put(rw: IntArray, cl: IntArray | int, v: FloatArray | float) -> None:
        rows_l.append(rw)
        cols_l.append(np.broadcast_to(cl, rw.shape).astype(np.int64))
        vals_l.append(np.broadcast_to(np.asarray(v, dtype=np.float64), rw.shape))

    # nonnegative rows: f_n,i - t >= 0 (and for soft contacts gamma_i (f_n,i - t) -+ m_i >= 0)
    per = 3 if soft else 1
    n_nn = k * per
    base = rows_eq + idx * per
    put(base, normal, -1.0)
    put(base, it, 1.0)
    if soft:
        for j, sgn in ((1, 1.0), (2, -1.0)):
            put(base + j, normal, -torsion)
            put(base + j, it, torsion)
            put(base + j, normal + 3, sgn)
    cones.append(clarabel.NonnegativeConeT(n_nn))
    # one second-order cone per contact: (mu_i (f_n,i - t), f_t1, f_t2)
    soc = rows_eq + n_nn + idx * 3
    put(soc, normal, -mu)
    put(soc, it, mu)
    put(soc + 1, normal + 1, -1.0)
    put(soc + 2, normal + 2, -1.0)
    cones.extend(clarabel.SecondOrderConeT(3) for _ in range(k))
    m_rows = rows_eq + n_nn + 3 * k
    er, ec = np.nonzero(A_eq)
    A = sp.csc_matrix((np.concatenate([A_eq[er, ec], *vals_l]),
                       (np.concatenate([er, *rows_l]), np.concatenate([ec, *cols_l]))), shape=(m_rows, n))
    b = np.zeros(m_rows)
    b[:rows_eq] = b_eq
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
