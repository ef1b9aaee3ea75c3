import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from polydactyl.errors import InvalidInputError
from polydactyl.passive import CompliantGrasp, decide, rotation


def _random_grasp(rng, k, d):
    p = rng.normal(size=(k, d))
    A = rng.normal(size=(k, d, d))
    K = np.einsum("kij,klj->kil", A, A) + 0.1 * np.eye(d)
    F = rng.normal(size=(k, d))
    return CompliantGrasp.create(p, K, F)


def _fd_grad(f, x, h=1e-6):
    g = np.zeros_like(x)
    for a in range(len(x)):
        e = np.zeros_like(x)
        e[a] = h
        g[a] = (f(x + e) - f(x - e)) / (2 * h)
    return g


def _fd_hess(f, x, h=1e-4):
    n = len(x)
    H = np.zeros((n, n))
    for a in range(n):
        for b in range(n):
            ea = np.zeros(n)
            eb = np.zeros(n)
            ea[a] = h
            eb[b] = h
            H[a, b] = (f(x + ea + eb) - f(x + ea - eb) - f(x - ea + eb) + f(x - ea - eb)) / (4 * h * h)
    return H


@given(st.integers(0, 2**31 - 1), st.integers(1, 4))
def test_2d_wrench_is_minus_gradient_and_hessian_matches_finite_differences(seed, k):
    rng = np.random.default_rng(seed)
    g = _random_grasp(rng, k, 2)
    q = rng.normal(size=3) * 0.3
    np.testing.assert_allclose(g.wrench(q), -_fd_grad(g.potential, q), rtol=1e-6, atol=1e-7)
    H = g.hessian(q)
    np.testing.assert_allclose(H, _fd_hess(g.potential, q), rtol=1e-6, atol=1e-5 * np.abs(H).max())
    np.testing.assert_allclose(H, H.T, atol=1e-12)


@given(st.integers(0, 2**31 - 1), st.integers(1, 4))
def test_3d_hessian_in_left_trivialised_coordinates(seed, k):
    rng = np.random.default_rng(seed)
    g = _random_grasp(rng, k, 3)
    q = np.concatenate([rng.normal(size=3) * 0.3, rng.normal(size=3) * 0.5])

    def U(dq):
        return g.local_potential(q, dq)

    np.testing.assert_allclose(g.wrench(q), -_fd_grad(U, np.zeros(6)), rtol=1e-6, atol=1e-7)
    H = g.hessian(q)
    np.testing.assert_allclose(H, _fd_hess(U, np.zeros(6)), rtol=1e-6, atol=1e-5 * np.abs(H).max())


@pytest.mark.parametrize("k_stiff,r", [(1.0, 1.0), (3.0, 0.5), (10.0, 2.0)])
def test_two_finger_squeeze_is_stable_only_below_k_r(k_stiff, r):
    # fingers at (+-r, 0) pushing inward with preload P: d2U/dtheta2 = 2 k r^2 - 2 P r
    for P, stable in ((0.5 * k_stiff * r, True), (1.5 * k_stiff * r, False)):
        g = CompliantGrasp.create([[r, 0], [-r, 0]], k_stiff * np.eye(2), [[-P, 0], [P, 0]])
        H = g.hessian(np.zeros(3))
        assert H[2, 2] == pytest.approx(2 * k_stiff * r * r - 2 * P * r)
        assert (np.linalg.eigvalsh(H).min() > 0) == stable
        # the preloads balance: zero net wrench at the reference configuration
        np.testing.assert_allclose(g.wrench(np.zeros(3)), 0.0, atol=1e-12)


def test_rotation_and_bad_input():
    np.testing.assert_allclose(rotation(np.pi / 2) @ [1, 0], [0, 1], atol=1e-15)
    R = rotation([0, 0, np.pi / 2])
    np.testing.assert_allclose(R @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)
    with pytest.raises(InvalidInputError, match="contact 1: the stiffness matrix is not symmetric"):
        CompliantGrasp.create([[1, 0], [-1, 0]], [np.eye(2), [[1, 2], [0, 1]]], [[0, 0], [0, 0]])
    with pytest.raises(InvalidInputError, match="contact 0: the stiffness matrix is not positive"):
        CompliantGrasp.create([[1, 0]], [[[-1, 0], [0, 1]]], [[0, 0]])
    with pytest.raises(InvalidInputError, match="NaN"):
        CompliantGrasp.create([[np.nan, 0]], np.eye(2), [[0, 0]])
    g = CompliantGrasp.create([[1, 0]], np.eye(2), [[0, 0]])
    with pytest.raises(InvalidInputError, match="configuration"):
        g.hessian([0, 0])


@pytest.mark.parametrize("mu", [0.1, 0.5])
def test_proposition_2_1_on_a_two_finger_squeeze(mu):
    r, k = 1.0, 2.0
    normals = [[-1, 0], [1, 0]]
    # below k r: equilibrium, inside the cones, stable -> passive force closure
    g = CompliantGrasp.create([[r, 0], [-r, 0]], k * np.eye(2), [[-1.0, 0], [1.0, 0]])
    d = decide(g, normals, mu)
    assert d.equilibrium and d.non_marginal and d.stable and d.passive_force_closure
    np.testing.assert_allclose(d.cone_margins, np.arctan(mu))
    # above k r: unstable (the squeeze buckles), not passive force closure although still active closure
    g = CompliantGrasp.create([[r, 0], [-r, 0]], k * np.eye(2), [[-3.0, 0], [3.0, 0]])
    d = decide(g, normals, mu)
    assert d.non_marginal and not d.stable and not d.passive_force_closure
    # a preload tilted outside its friction cone is marginal
    tilt = 1.2 * np.arctan(mu)
    F = [[-np.cos(tilt), np.sin(tilt)], [np.cos(tilt), -np.sin(tilt)]]
    d = decide(CompliantGrasp.create([[r, 0], [-r, 0]], k * np.eye(2), F), normals, mu)
    assert not d.non_marginal and not d.passive_force_closure
    # unbalanced preloads are no equilibrium
    d = decide(CompliantGrasp.create([[r, 0], [-r, 0]], k * np.eye(2), [[-1.0, 0], [2.0, 0]]), normals, mu)
    assert not d.equilibrium and d.residual == pytest.approx(1.0)


def test_decide_bad_normals():
    g = CompliantGrasp.create([[1, 0], [-1, 0]], np.eye(2), [[-1, 0], [1, 0]])
    with pytest.raises(InvalidInputError, match="contact 1: the normal is not a unit vector"):
        decide(g, [[-1, 0], [2, 0]], 0.3)


def test_the_seeds_ellipse_example_is_unstable_and_a_fix():
    # ellipse with axes 4 and 2, fingers at the ends of the major axis, K = I, preloads 50, mu 0.3
    pts = [[2.0, 0.0], [-2.0, 0.0]]
    nrm = [[-1.0, 0.0], [1.0, 0.0]]
    seed = decide(CompliantGrasp.create(pts, np.eye(2), [[-50.0, 0], [50.0, 0]]), nrm, 0.3)
    assert seed.equilibrium and seed.non_marginal and not seed.stable  # d2U/dtheta2 = 8 - 200 < 0
    assert seed.hessian[2, 2] == pytest.approx(2 * 1 * 4 - 2 * 50 * 2)
    # the same geometry is passive force closure with a preload below k r = 2, or a stiffness above P / r
    for K, P in ((np.eye(2), 1.0), (30 * np.eye(2), 50.0)):
        d = decide(CompliantGrasp.create(pts, K, [[-P, 0], [P, 0]]), nrm, 0.3)
        assert d.passive_force_closure
