"""The dense simplex of the synthesis searches against HiGHS (scipy's linprog) on the same LPs."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

import polydactyl as pd
from polydactyl._lp import LP_FAILED, LP_INFEASIBLE, LP_OPTIMAL, small_lp


def _random_lp(rng, nv, n_ub, n_eq, kinds, feasible=True, scale=1.0):
    """A bounded LP with a known feasible point (``feasible``) or made infeasible by a contradicting row."""
    bounds = []
    x0 = rng.normal(size=nv) * scale
    for j in range(nv):
        kind = kinds[j % len(kinds)]
        if kind == "nonneg":
            x0[j] = abs(x0[j])
            bounds.append((0, None))
        elif kind == "free":
            bounds.append((None, None))
        else:
            bounds.append((float(x0[j]), float(x0[j])))
    A_ub = rng.normal(size=(n_ub, nv))
    b_ub = A_ub @ x0 + rng.uniform(0, 1, n_ub) * scale
    # a box keeps every LP bounded: -M <= x_j <= M
    M = 10.0 * scale * (1 + np.abs(x0).max())
    A_ub = np.vstack([A_ub, np.eye(nv), -np.eye(nv)])
    b_ub = np.concatenate([b_ub, np.full(2 * nv, M)])
    A_eq = rng.normal(size=(n_eq, nv))
    b_eq = A_eq @ x0
    if not feasible:
        # x_0 + x_1 <= s and x_0 + x_1 >= s + 1
        row = np.zeros(nv)
        row[:2] = 1.0
        A_ub = np.vstack([A_ub, row, -row])
        b_ub = np.concatenate([b_ub, [row @ x0, -(row @ x0) - 1.0]])
    c = rng.normal(size=nv)
    return c, A_ub, b_ub, A_eq, b_eq, bounds


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    nv=st.integers(2, 24),
    n_ub=st.integers(0, 40),
    n_eq=st.integers(0, 7),
    scale=st.sampled_from([1e-3, 1.0, 1e3]),
)
def test_optimum_matches_highs(seed, nv, n_ub, n_eq, scale):
    rng = np.random.default_rng(seed)
    n_eq = min(n_eq, nv - 1)
    c, A_ub, b_ub, A_eq, b_eq, bounds = _random_lp(rng, nv, n_ub, n_eq, ["nonneg", "free", "nonneg", "fixed"],
                                                   scale=scale)
    ref = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")
    assert ref.status == 0
    st_, x = small_lp(c, A_ub, b_ub, A_eq, b_eq, bounds)
    if st_ == LP_FAILED:  # allowed (the caller then asks HiGHS), but it must be rare: see the next test
        return
    assert st_ == LP_OPTIMAL
    tol = 1e-7 * (1 + np.abs(ref.x).max())
    assert np.all(A_ub @ x <= b_ub + tol * (1 + np.abs(A_ub).max()))
    np.testing.assert_allclose(A_eq @ x, b_eq, atol=tol * (1 + (np.abs(A_eq).max() if A_eq.size else 0)))
    for xj, (lo, hi) in zip(x, bounds, strict=True):
        assert lo is None or xj >= lo - tol
        assert hi is None or xj <= hi + tol
    assert abs(c @ x - ref.fun) <= 1e-7 * (1 + abs(ref.fun)) * (1 + np.abs(x).max())


def test_failures_are_rare_and_infeasibility_is_found():
    rng = np.random.default_rng(5)
    failed = 0
    for i in range(200):
        feasible = i % 4 != 0
        lp = _random_lp(rng, 20, 30, 5, ["nonneg", "free", "fixed"], feasible=feasible)
        st_, x = small_lp(*lp)
        failed += st_ == LP_FAILED
        if st_ == LP_FAILED:
            continue
        ref = linprog(lp[0], A_ub=lp[1], b_ub=lp[2], A_eq=lp[3], b_eq=lp[4], bounds=lp[5], method="highs")
        assert (st_ == LP_INFEASIBLE) == (ref.status == 2) == (not feasible)
        assert (x is None) == (not feasible)
    assert failed <= 2


def test_rejects_unsupported_bounds():
    with pytest.raises(ValueError, match="bound"):
        small_lp(np.ones(2), None, None, None, None, [(0, None), (1, 3)])
    with pytest.raises(ValueError, match="2 bounds for 3"):
        small_lp(np.ones(3), None, None, None, None, [(0, None)] * 2)


def test_redundant_equalities():
    # the same equality twice (rank-deficient A_eq): its artificial stays basic at zero
    c = np.array([1.0, 2.0, 0.0])
    A_eq = np.array([[1.0, 1.0, 1.0], [2.0, 2.0, 2.0]])
    st_, x = small_lp(c, None, None, A_eq, np.array([1.0, 2.0]), [(0, None)] * 3)
    assert st_ == LP_OPTIMAL
    np.testing.assert_allclose(x, [0, 0, 1], atol=1e-12)


def test_unbounded_is_not_reported_optimal():
    st_, x = small_lp(np.array([-1.0, 0.0]), np.array([[0.0, 1.0]]), np.array([1.0]), None, None,
                      [(0, None), (0, None)])
    assert st_ == LP_FAILED and x is None


def test_minimal_grip_lps_match_highs(monkeypatch):
    """Every LP a minimal grip search solves has HiGHS's optimum (recorded from a real search)."""
    from polydactyl.synthesis import mss

    seen = []
    real = mss.small_lp

    def record(*args):
        out = real(*args)
        seen.append((args, out))
        return out

    monkeypatch.setattr(mss, "small_lp", record)
    pd.grip(pd.load("box:2,1,0.5"), kind="minimal", evaluations=40)
    pd.grip(pd.load("ellipse:3,1"), kind="minimal", evaluations=40)
    assert len(seen) > 40
    agree = 0
    for (c, A_ub, b_ub, A_eq, b_eq, bounds), (st_, x) in seen:
        ref = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")
        if st_ == LP_FAILED:
            continue
        assert (st_ == LP_OPTIMAL) == (ref.status == 0)
        if st_ == LP_OPTIMAL:
            assert abs(c @ x - ref.fun) <= 1e-7 * (1 + abs(ref.fun))
            agree += 1
    assert agree >= 0.9 * len(seen)


def test_walk_stays_feasible_and_leaves_the_degenerate_vertices():
    """On a box every vertex of a 7-face tuple's LP is rank-deficient; hit-and-run points are feasible and
    (almost all) of full rank, so the minimal search certifies closure there."""
    from polydactyl.fingers import FingerSize
    from polydactyl.synthesis import mss

    box = pd.load("box:2,1,0.5")
    rho = box.largest_radius
    size = FingerSize(radius=0.04 * rho, clearance=0.04 * rho)
    regs, _, _ = mss._regions(box, size)
    rs = [regs[j] for j in (0, 1, 2, 3, 4, 5, 0)]
    c0 = box.centroid
    sol = mss._tuple_lp(rs, c0, rho)
    assert sol is not None
    nrm = np.array([g.n for g in rs])
    rng = np.random.default_rng(1)
    deep = mss._tuple_lp(rs, c0, rho, t_fixed=0.5 * sol[0], rng=rng, centre=True)
    start = mss._blend(sol, deep, 0.5)  # inside: a chord through a vertex is mostly that vertex alone
    full = 0
    for _ in range(20):
        t, P, al = mss._walk(rs, c0, rho, start, rng)
        assert t >= 0.5 * start[2].min() - 1e-12
        np.testing.assert_allclose(al.sum(), 1.0, atol=1e-9)
        W = np.hstack([nrm, np.cross(P - c0, nrm) / rho])
        np.testing.assert_allclose(al @ W, 0.0, atol=1e-9)  # equilibrium
        for rg, p in zip(rs, P, strict=True):
            q = np.array([(p - rg.o) @ rg.a, (p - rg.o) @ rg.b])
            assert np.all(rg.A @ q <= rg.h + 1e-9)  # inside its region
            assert abs((p - rg.o) @ rg.n) < 1e-9  # on its face
        full += np.linalg.matrix_rank(W, tol=1e-9) == 6
    assert full >= 18
    for x in (sol, deep):  # the LP's optimal vertex and its deepest point are not
        assert np.linalg.matrix_rank(np.hstack([nrm, np.cross(x[1] - c0, nrm) / rho]), tol=1e-9) < 6


@pytest.mark.parametrize("spec", ["box:2,1,0.5", "box:1,1,1"])
def test_minimal_grips_on_boxes_within_a_small_budget(spec):
    g = pd.grip(pd.load(spec), kind="minimal", evaluations=40)
    assert g.closure and g.fingers == 7
