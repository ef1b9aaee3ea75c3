import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import linprog

import polydactyl as pd
from polydactyl.convex import caratheodory, conic_caratheodory, steinitz
from polydactyl.errors import DegenerateGeometryError, InvalidInputError


def _in_hull_lp(P, x):
    """Independent check: is x a convex combination of the rows of P (an LP)?"""
    A = np.vstack([P.T, np.ones(len(P))])
    res = linprog(np.zeros(len(P)), A_eq=A, b_eq=np.append(x, 1), bounds=(0, None), method="highs")
    return res.status == 0


@given(st.integers(0, 2**31 - 1), st.integers(1, 7), st.integers(1, 300), st.sampled_from(["fast", "pivot"]))
def test_caratheodory_properties(seed, D, N, method):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(N, D)) * rng.uniform(0.01, 100)
    a = rng.uniform(size=N) * (rng.uniform(size=N) > 0.2)
    if not a.any():
        a[0] = 1.0
    target = (a / a.sum()) @ X
    r = caratheodory(X, a, method=method)
    assert len(r) <= D + 1 and len(r) <= N
    assert np.all(r.weights > 0) and r.weights.sum() == pytest.approx(1.0)
    assert np.allclose(r.weights @ X[r.indices], target, atol=1e-9 * np.abs(X).max())
    assert np.all(a[r.indices] > 0)  # only points that carried weight
    assert _in_hull_lp(X[r.indices], target)


def test_caratheodory_rank_deficient():
    rng = np.random.default_rng(0)
    X = np.c_[rng.normal(size=(400, 2)), np.zeros(400)]  # a plane in R^3
    r = caratheodory(X, np.ones(400))
    assert len(r) <= 3 and r.rank == 2


@given(st.integers(0, 2**31 - 1), st.integers(1, 6), st.integers(1, 200), st.sampled_from(["fast", "pivot"]))
def test_conic_caratheodory_properties(seed, D, N, method):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(N, D))
    a = rng.uniform(size=N)
    r = conic_caratheodory(X, a, method=method)
    assert len(r) <= D
    assert np.all(r.weights > 0)
    assert np.allclose(r.weights @ X[r.indices], a @ X, atol=1e-9 * max(1, np.abs(a @ X).max()))


@given(st.integers(0, 2**31 - 1), st.sampled_from([2, 3, 6]))
def test_steinitz_interior(seed, D):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(80, D))
    X -= X.mean(axis=0)  # uniform weights balance
    r = steinitz(X, np.full(80, 1 / 80))
    assert len(r) <= 2 * D
    # 0 strictly inside the hull of the subset: strictly positive balance and full rank
    assert np.all(r.weights > 0) and r.residual < 1e-10
    assert np.linalg.matrix_rank(X[r.indices]) == D
    # independent check with the closure LP on the subset viewed as wrenches
    from polydactyl._simplex import margin_lp_batch

    t, *_rest, rank, status = margin_lp_batch(np.ascontiguousarray(X[r.indices][None]), 1e-9, 1e-11,
                                              1e-11, 1e-9)
    assert status[0] == 0 and t[0] > 0 and rank[0] == D


def test_fast_matches_pivot_support_size():
    rng = np.random.default_rng(3)
    X = rng.normal(size=(2000, 6))
    a = rng.uniform(size=2000)
    f = caratheodory(X, a)
    p = caratheodory(X, a, method="pivot")
    assert len(f) == len(p) == 7
    np.testing.assert_allclose(f.weights @ X[f.indices], p.weights @ X[p.indices], atol=1e-10)


def test_bad_input():
    with pytest.raises(InvalidInputError, match="non-negative"):
        caratheodory([[0.0, 1.0], [1.0, 0.0]], [1.0, -1.0])
    with pytest.raises(InvalidInputError, match="NaN"):
        caratheodory([[np.nan, 1.0]], [1.0])
    with pytest.raises(InvalidInputError, match="shape"):
        caratheodory([[0.0, 1.0]], [1.0, 2.0])
    with pytest.raises(InvalidInputError, match="positive"):
        caratheodory([[0.0, 1.0]], [0.0])
    with pytest.raises(DegenerateGeometryError, match="span only"):
        X = np.c_[np.array([1.0, -1.0, 2.0, -2.0]), np.zeros(4)]
        steinitz(X, np.ones(4))
    with pytest.raises(InvalidInputError, match="do not balance"):
        steinitz(np.eye(2), np.ones(2))


def test_public_names():
    assert pd.caratheodory is caratheodory and pd.steinitz is steinitz


@pytest.mark.parametrize("method", ["fast", "pivot"])
def test_degenerate_pivots_on_a_lattice(method):
    # many exact ties and zero coefficients: degenerate pivots must not break the basis
    g = np.arange(-2, 3, dtype=float)
    X = np.array(np.meshgrid(g, g, g)).reshape(3, -1).T
    r = caratheodory(X, np.ones(len(X)), method=method)
    assert len(r) <= 4 and np.allclose(r.weights @ X[r.indices], 0, atol=1e-12)
    c = conic_caratheodory(np.abs(X) + 1, np.ones(len(X)), method=method)
    assert len(c) <= 3 and np.allclose(c.weights @ (np.abs(X) + 1)[c.indices], (np.abs(X) + 1).sum(0))
