import numpy as np
import pytest

import polydactyl as pd
from polydactyl.contact import as_contact_arrays
from polydactyl.wrench import primitive_wrenches


def test_wrench_map_2d_closed_form():
    w = pd.wrench_map([[2.0, 3.0]], [[0.0, -1.0]])
    # tau = px fy - py fx = 2 * -1 - 3 * 0
    np.testing.assert_allclose(w, [[0.0, -1.0, -2.0]])


def test_wrench_map_3d_closed_form():
    w = pd.wrench_map([[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]], torque_reference=[0, 0, 0],
                      torque_scale=2.0)
    np.testing.assert_allclose(w, [[0, 1, 0, 0, 0, 0.5]])


def test_torque_reference_shift(rng):
    p = rng.normal(size=(5, 3))
    f = rng.normal(size=(5, 3))
    c = rng.normal(size=3)
    w0 = pd.wrench(p, f)
    w1 = pd.wrench(p, f, torque_reference=c)
    # tau_c = tau_0 - c x f
    np.testing.assert_allclose(w1[:, 3:], w0[:, 3:] - np.cross(c, f), atol=1e-12)


def test_hat(rng):
    v, u = rng.normal(size=(2, 3))
    np.testing.assert_allclose(pd.hat(v) @ u, np.cross(v, u), atol=1e-14)


def test_bad_wrench_input():
    with pytest.raises(pd.InvalidInputError):
        pd.wrench([[1.0, 2.0]], [[1.0, 2.0, 3.0]])


@pytest.mark.parametrize("soft", [False, True])
def test_numba_pyramid_matches_numpy_construction(rng, soft):
    from polydactyl.contact import friction_edges

    p = rng.normal(size=(6, 3, 3))
    n = rng.normal(size=(6, 3, 3))
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    arr = as_contact_arrays(p, n, 0.4, model="soft" if soft else "hard",
                            torsion=0.2 if soft else 0.0)
    pw = primitive_wrenches(arr, "pyramid:6:circumscribed")
    e = friction_edges(n, 0.4, "pyramid:6:circumscribed")
    ref = p.mean(axis=1)
    rho = np.linalg.norm(p - ref[:, None], axis=-1).max(axis=1)
    w = pd.wrench(p[:, :, None, :] - ref[:, None, None, :], e) / np.array([1, 1, 1, 1, 1, 1.0])
    w[..., 3:] /= rho[:, None, None, None]
    if soft:
        tor = 0.2 * n[:, :, None, :] / rho[:, None, None, None]
        w = np.concatenate([w + np.concatenate([0 * tor, tor], -1),
                            w - np.concatenate([0 * tor, tor], -1)], axis=2)
    np.testing.assert_allclose(pw.wrenches, w.reshape(6, -1, 6), atol=1e-12)
    assert pw.contact_index.shape == (pw.wrenches.shape[1],)
