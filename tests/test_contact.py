import numpy as np
import pytest

import polydactyl as pd
from polydactyl.contact import as_contact_arrays, friction_edges, parse_cone, tangent_basis
from polydactyl.errors import InvalidInputError

P2 = [[1.0, 0.0], [-1.0, 0.0]]
N2 = [[-1.0, 0.0], [1.0, 0.0]]


class TestBadInput:
    def test_nan(self):
        with pytest.raises(InvalidInputError, match="NaN or inf"):
            pd.force_closure([[np.nan, 0], [-1, 0]], N2)

    def test_inf_normal(self):
        with pytest.raises(InvalidInputError, match="normals contains NaN or inf"):
            pd.force_closure(P2, [[np.inf, 0], [1, 0]])

    def test_wrong_dimension(self):
        with pytest.raises(InvalidInputError, match="d = 2 or 3"):
            pd.force_closure([[1, 0, 0, 0]], [[1, 0, 0, 0]])

    def test_mismatched_counts(self):
        with pytest.raises(InvalidInputError, match="same shape"):
            pd.force_closure(P2, [[1.0, 0.0]])

    def test_2d_3d_mix(self):
        with pytest.raises(InvalidInputError, match="2D/3D mix"):
            pd.force_closure(P2, [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])

    def test_ragged(self):
        with pytest.raises(InvalidInputError, match="ragged"):
            pd.force_closure([[1.0, 0.0], [1.0, 0.0, 0.0]], N2)

    def test_zero_normal(self):
        with pytest.raises(InvalidInputError, match="is zero"):
            pd.force_closure(P2, [[0.0, 0.0], [1.0, 0.0]])

    def test_non_unit_normal(self):
        with pytest.raises(InvalidInputError, match="normalize=True"):
            pd.force_closure(P2, [[-2.0, 0.0], [1.0, 0.0]])

    def test_normalize_opt_in(self):
        r = pd.force_closure(P2, [[-2.0, 0.0], [3.0, 0.0]], mu=0.3, normalize=True)
        assert r.closure

    def test_negative_mu(self):
        with pytest.raises(InvalidInputError, match="mu must be >= 0"):
            pd.force_closure(P2, N2, mu=-0.1)

    def test_mu_shape(self):
        with pytest.raises(InvalidInputError, match="one value per contact"):
            pd.force_closure(P2, N2, mu=[0.1, 0.2, 0.3])

    def test_duplicates(self):
        with pytest.raises(InvalidInputError, match="duplicates"):
            pd.force_closure([[1, 0], [1, 0], [-1, 0]], [[-1, 0], [-1, 0], [1, 0]])

    def test_same_point_different_normal_is_fine(self):
        pd.force_closure([[1, 0], [1, 0], [-1, 0]], [[-1, 0], [0, 1], [1, 0]])

    def test_empty(self):
        with pytest.raises(InvalidInputError, match="at least one contact"):
            pd.force_closure(np.zeros((0, 2)), np.zeros((0, 2)))

    def test_soft_in_2d(self):
        with pytest.raises(InvalidInputError, match="only in 3D"):
            pd.force_closure(P2, N2, mu=0.2, model="soft", torsion=0.1)

    def test_frictionless_with_mu(self):
        with pytest.raises(InvalidInputError, match="model='frictionless'"):
            pd.force_closure(P2, N2, mu=0.2, model="frictionless")

    def test_torsion_without_soft(self):
        with pytest.raises(InvalidInputError, match="model='soft'"):
            pd.force_closure([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], mu=0.2, torsion=0.1)

    def test_bad_cone(self):
        with pytest.raises(InvalidInputError, match="unknown cone"):
            pd.force_closure(P2, N2, cone="circle")
        with pytest.raises(InvalidInputError, match="at least 3 edges"):
            parse_cone("pyramid:2")
        with pytest.raises(InvalidInputError, match="not an integer"):
            parse_cone("pyramid:x")

    def test_bad_method(self):
        with pytest.raises(InvalidInputError, match="method must be"):
            pd.force_closure(P2, N2, method="magic")  # type: ignore[arg-type]
        with pytest.raises(InvalidInputError, match="need method='socp'"):
            pd.force_closure([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], mu=0.3,
                             method="simplex")

    def test_bad_torque_scale(self):
        with pytest.raises(InvalidInputError, match="torque_scale"):
            pd.force_closure(P2, N2, torque_scale=0.0)

    def test_errors_are_value_errors(self):
        with pytest.raises(ValueError):
            pd.force_closure(P2, N2, mu=-1)


def test_parse_cone_forms():
    assert parse_cone("exact").kind == "exact"
    assert parse_cone("pyramid").edges == 8
    c = parse_cone("pyramid:12:circumscribed")
    assert (c.edges, c.side) == (12, "circumscribed")
    assert c.describe() == "pyramid:12:circumscribed"
    assert parse_cone("pyramid:5").describe() == "pyramid:5"


def test_tangent_basis_is_orthonormal_right_handed(rng):
    n = rng.normal(size=(200, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    t1, t2 = tangent_basis(n)
    frame = np.stack([n, t1, t2], axis=-1)
    np.testing.assert_allclose(frame.transpose(0, 2, 1) @ frame, np.broadcast_to(np.eye(3), (200, 3, 3)),
                               atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(frame), 1.0, atol=1e-12)


@pytest.mark.parametrize("side", ["inscribed", "circumscribed"])
def test_pyramid_edges(rng, side):
    n = rng.normal(size=(50, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    mu = 0.4
    m = 7
    e = friction_edges(n, mu, f"pyramid:{m}:{side}")
    assert e.shape == (50, m, 3)
    # unit normal component
    np.testing.assert_allclose(np.einsum("kmd,kd->km", e, n), 1.0, atol=1e-12)
    tang = np.linalg.norm(e - n[:, None, :], axis=-1)
    expect = mu if side == "inscribed" else mu / np.cos(np.pi / m)
    np.testing.assert_allclose(tang, expect, atol=1e-12)
    if side == "circumscribed":
        # the midpoint of each pyramid face touches the exact cone from outside
        mid = 0.5 * (e + np.roll(e, -1, axis=1))
        np.testing.assert_allclose(np.linalg.norm(mid - n[:, None, :], axis=-1), mu, atol=1e-12)


def test_2d_cone_has_two_exact_edges():
    e = friction_edges(np.array([[0.0, 1.0]]), 0.5, "exact")
    np.testing.assert_allclose(e[0], [[-0.5, 1.0], [0.5, 1.0]])


def test_contactset():
    cs = pd.ContactSet.create(P2, N2, mu=0.2)
    assert len(cs) == 2 and cs.dimension == 2 and cs.model == "hard"
    with pytest.raises(InvalidInputError, match="one grasp"):
        pd.ContactSet.create([P2], [N2])


def test_model_default():
    assert as_contact_arrays(P2, N2).model == "frictionless"
    assert as_contact_arrays(P2, N2, mu=[0.0, 0.1]).model == "hard"


def test_unbounded_work_is_refused_up_front():
    # each of these ran for minutes or exhausted memory before being validated
    import polydactyl as pd
    from polydactyl.errors import InvalidInputError
    from polydactyl.synthesis.antipodal import double_normals

    with pytest.raises(InvalidInputError, match="at most 1024 edges"):
        pd.parse_cone("pyramid:100000")
    assert pd.parse_cone("pyramid:1024").edges == 1024
    with pytest.raises(InvalidInputError, match="at most a day"):
        pd.plan("box:2,1,1", fingers=3, mu=0.5, budget=1e12)
    with pytest.raises(InvalidInputError, match="grid"):
        double_normals(pd.load("ellipse:2,1"), grid=10**9)


def test_more_unbounded_work_is_refused_up_front():
    import polydactyl as pd
    from polydactyl import passive
    from polydactyl.errors import InvalidInputError
    from polydactyl.gaits import plan_gait
    from polydactyl.synthesis.antipodal import concurrent_grasp, surface_double_normals

    with pytest.raises(InvalidInputError, match="at most 20 turns"):
        plan_gait("ellipse:2,1", rotate=1e300)
    with pytest.raises(InvalidInputError, match="starts must be <= 1000 "):
        concurrent_grasp(pd.load("ellipse:2,1"), starts=10**9)
    with pytest.raises(InvalidInputError, match="starts must be <= 4000 "):
        surface_double_normals(pd.load("ellipsoid:3,2,1"), starts=10**9)
    g = passive.PassiveGrasp.create([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], 0.5, [[-1, 0], [1, 0]],
                                    stiffness=np.eye(2))
    with pytest.raises(InvalidInputError, match="resolution must be <= 10000"):
        passive.passive_sets(g, resolution=10**9)
    with pytest.raises(InvalidInputError, match="over the limit"):  # 1000^3 cells in 2D
        passive.passive_sets(g, resolution=1000)
    with pytest.raises(InvalidInputError, match="max_time must be between"):
        passive.simulate(g, [0.0, 0.0, 0.0], max_time=1e-300)
