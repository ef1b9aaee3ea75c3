import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import polydactyl as pd
from conftest import random_grasps, random_rotation
from polydactyl.contact import friction_edges, tangent_basis
from polydactyl.errors import InvalidInputError

RECT_P = [[1, 0], [0, 0.5], [-1, 0], [0, -0.5]]
RECT_N = [[-1, 0], [0, -1], [1, 0], [0, 1]]


# ---------------------------------------------------------------- closed forms from the seeds


def test_rectangle_midpoints_equilibrium_not_closure():
    e = pd.equilibrium(RECT_P, RECT_N)
    assert e.equilibrium and bool(e)
    f = np.asarray(e.forces)
    assert f.sum() == pytest.approx(1.0)
    assert f[0] == pytest.approx(f[2]) and f[1] == pytest.approx(f[3])
    assert e.residual < 1e-12
    c = pd.force_closure(RECT_P, RECT_N)
    assert not c.closure and c.boundary and c.rank == 2
    # certificate: a wrench none of the contacts can touch (pure torque), c . w_i = 0
    W = c.primitive_wrenches
    assert np.allclose(W @ c.direction, 0.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(c.direction), [0, 0, 1], atol=1e-12)


@pytest.mark.parametrize("k", [2, 3, 4, 5, 8, 20])
def test_disc_never_frictionless_closure(k, rng):
    a = np.sort(rng.uniform(0, 2 * np.pi, size=k))
    p = np.c_[np.cos(a), np.sin(a)]
    r = pd.force_closure(p, -p)
    assert not r.closure
    assert r.rank <= 2
    assert np.allclose(r.primitive_wrenches @ r.direction, 0.0, atol=1e-12) or np.all(
        r.primitive_wrenches @ r.direction >= -1e-9
    )


def test_disc_evenly_spaced_is_equilibrium_on_the_boundary():
    a = np.linspace(0, 2 * np.pi, 6, endpoint=False)
    p = np.c_[np.cos(a), np.sin(a)]
    r = pd.force_closure(p, -p)
    assert r.equilibrium and not r.closure and r.boundary


def _in_open_cone(d, n, mu):
    d = d / np.linalg.norm(d)
    return np.arccos(np.clip(d @ n, -1, 1)) < np.arctan(mu)


@given(
    st.floats(0, 2 * np.pi), st.floats(0, 2 * np.pi), st.floats(-0.9, 0.9), st.floats(-0.9, 0.9),
    st.floats(0.01, 2.0),
)
def test_two_frictional_contacts_2d_closed_form(a1, a2, d1, d2, mu):
    # two contacts on a unit circle with inward normals tilted by d1, d2 radians
    p1 = np.array([np.cos(a1), np.sin(a1)])
    p2 = np.array([np.cos(a2), np.sin(a2)])
    assume(np.linalg.norm(p1 - p2) > 1e-3)
    def rot(v, t):
        return np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]]) @ v
    n1, n2 = rot(-p1, d1), rot(-p2, d2)
    seg = p2 - p1
    th = np.arctan(mu)
    g1 = np.arccos(np.clip(seg @ n1 / np.linalg.norm(seg), -1, 1))
    g2 = np.arccos(np.clip(-seg @ n2 / np.linalg.norm(seg), -1, 1))
    assume(abs(g1 - th) > 1e-6 and abs(g2 - th) > 1e-6)
    expected = g1 < th and g2 < th
    r = pd.force_closure([p1, p2], [n1, n2], mu=mu)
    assert not r.boundary
    assert r.closure == expected


@pytest.mark.parametrize("cone", ["exact", "pyramid:4", "pyramid:16:circumscribed"])
@pytest.mark.parametrize("mu", [0.1, 0.5, 2.0])
def test_two_contacts_3d_never_closure(rng, cone, mu):
    p, n = random_grasps(rng, 30, 2, 3)
    p[:, 1] = -p[:, 0]
    n[:, 0] = -p[:, 0] / np.linalg.norm(p[:, 0], axis=-1, keepdims=True)
    n[:, 1] = -n[:, 0]
    r = pd.force_closure(p, n, mu=mu, cone=cone)
    assert not r.closure.any()
    assert (r.rank <= 5).all()


@pytest.mark.parametrize("cone", ["exact", "pyramid:8"])
def test_two_soft_contacts_3d_can_be_closure(cone):
    p = [[0, 0, 1], [0, 0, -1]]
    n = [[0, 0, -1], [0, 0, 1]]
    hard = pd.force_closure(p, n, mu=0.5, cone=cone)
    soft = pd.force_closure(p, n, mu=0.5, cone=cone, model="soft", torsion=0.1)
    assert not hard.closure and hard.boundary and hard.rank == 5
    assert soft.closure and soft.rank == 6 and not soft.boundary
    # hard certificate: pure torque about the axis through both contacts
    np.testing.assert_allclose(np.abs(hard.direction), [0, 0, 0, 0, 0, 1], atol=1e-9)


def test_three_frictionless_planar_never_closure(rng):
    p, n = random_grasps(rng, 500, 3, 2, spread=1.0)
    r = pd.force_closure(p, n)
    assert not r.closure.any()


def test_six_frictionless_spatial_never_closure(rng):
    p, n = random_grasps(rng, 300, 6, 3, spread=1.0)
    r = pd.force_closure(p, n)
    assert not r.closure.any()


def test_seven_frictionless_spatial_can_be_closure(rng):
    p, n = random_grasps(rng, 3000, 7, 3, spread=1.0)
    r = pd.force_closure(p, n)
    assert r.closure.any()


def test_four_frictionless_planar_closure_closed_form():
    p = [[1, 0.2], [-1, -0.2], [0.5, 0.5], [-0.5, -0.5]]
    n = [[-1, 0], [1, 0], [0, -1], [0, 1]]
    r = pd.force_closure(p, n, torque_reference=[0, 0], torque_scale=1.0)
    assert r.closure
    a = np.asarray(r.combination)
    # the LP optimum: a1 = a2 = a, a3 = a4 = 0.4 a (torque balance), sum 1
    np.testing.assert_allclose(a, np.array([1, 1, 0.4, 0.4]) / 2.8, atol=1e-12)
    assert r.margin == pytest.approx(4 * 0.4 / 2.8)


# ---------------------------------------------------------------- certificates


def _check_certificates(res, tol=1e-7):
    W = res.primitive_wrenches
    for b in range(len(res)):
        if res.closure[b]:
            a = res.combination[b]
            assert (a > 0).all()
            assert np.abs(a @ W[b]).max() < 1e-9
            assert a.sum() == pytest.approx(1.0)
        else:
            c = res.direction[b]
            assert np.linalg.norm(c) == pytest.approx(1.0)
            scale = np.abs(W[b]).max() * np.abs(c).sum()
            if np.isfinite(res.equilibrium_margin[b]):
                slack = max(res.equilibrium_margin[b], 0) / W.shape[1]
            else:
                slack = 0.0
            assert (W[b] @ c >= -slack * scale - tol * scale).all()


@pytest.mark.parametrize("d,k,mu,cone", [(2, 3, 0.3, "exact"), (2, 4, 0.0, "exact"),
                                         (3, 3, 0.5, "pyramid:8"), (3, 4, 0.3, "pyramid:6"),
                                         (3, 7, 0.0, "exact")])
def test_certificates(rng, d, k, mu, cone):
    p, n = random_grasps(rng, 400, k, d)
    res = pd.force_closure(p, n, mu=mu, cone=cone)
    assert res.closure.any() and (~res.closure).any()
    _check_certificates(res)


def test_not_equilibrium_has_strict_separating_certificate(rng):
    # all normals in one half-plane: no balance possible
    p = rng.normal(size=(50, 3, 2))
    n = np.tile([0.0, 1.0], (50, 3, 1))
    e = pd.equilibrium(p, n)
    assert not e.equilibrium.any()
    W = e.primitive_wrenches
    assert (np.einsum("bnd,bd->bn", W, e.direction) > 0).all()


# ---------------------------------------------------------------- independent methods agree


@pytest.mark.parametrize("k", [3, 4])
def test_simplex_matches_highs(rng, k):
    p, n = random_grasps(rng, 600, k, 3)
    a = pd.force_closure(p, n, mu=0.5, cone="pyramid:8")
    b = pd.force_closure(p, n, mu=0.5, cone="pyramid:8", method="highs")
    clear = ~a.boundary & ~b.boundary
    assert clear.mean() > 0.9
    assert (a.closure[clear] == b.closure[clear]).all()
    fin = np.isfinite(a.equilibrium_margin) & np.isfinite(b.equilibrium_margin)
    np.testing.assert_allclose(a.equilibrium_margin[fin], b.equilibrium_margin[fin], atol=1e-7)


def test_closure_matches_qhull_interior(rng):
    from scipy.spatial import ConvexHull

    p, n = random_grasps(rng, 150, 4, 2)
    r = pd.force_closure(p, n, mu=0.4)
    for b in range(150):
        if r.boundary[b]:
            continue
        hull = ConvexHull(r.primitive_wrenches[b])
        inside = bool(np.all(hull.equations[:, -1] < -1e-9))  # offsets < 0: origin strictly inside
        assert inside == bool(r.closure[b])


def test_exact_is_bracketed_by_pyramids(rng):
    p, n = random_grasps(rng, 120, 3, 3)
    mu = 0.4
    ins = pd.force_closure(p, n, mu=mu, cone="pyramid:8")
    ex = pd.force_closure(p, n, mu=mu, cone="exact")
    out = pd.force_closure(p, n, mu=mu, cone="pyramid:8:circumscribed")
    ok = ~ins.boundary & ~ex.boundary & ~out.boundary
    assert not (ins.closure & ~ex.closure & ok).any()
    assert not (ex.closure & ~out.closure & ok).any()
    assert ex.closure.any() and (~ex.closure).any()
    # a fine inscribed pyramid approaches the exact cone
    fine = pd.force_closure(p, n, mu=mu, cone="pyramid:64")
    okf = ok & ~fine.boundary
    assert (fine.closure[okf] == ex.closure[okf]).mean() > 0.97


def test_exact_certificate_is_dual_to_the_cones(rng):
    p, n = random_grasps(rng, 60, 3, 3)
    mu = 0.3
    r = pd.force_closure(p, n, mu=mu)
    many = friction_edges(n, mu, "pyramid:90")  # points on the exact cone's boundary
    for b in np.flatnonzero(~r.closure):
        c = r.direction[b]
        w = pd.wrench(p[b][:, None, :], many[b], torque_reference=r.torque_reference[b],
                      torque_scale=r.torque_scale[b])
        slack = max(r.equilibrium_margin[b], 0) if np.isfinite(r.equilibrium_margin[b]) else 0
        assert (w @ c >= -slack - 1e-6).all()


@pytest.mark.parametrize("k", [2, 3, 4, 5])
def test_margin_false_gives_the_socp_verdicts_and_valid_certificates(rng, k):
    """Pyramids settle most grasps (margin=False); verdicts equal the SOCP's, certificates hold exactly."""
    p, n = random_grasps(rng, 300, k, 3, spread=0.4)
    mu = rng.choice([0.0, 0.2, 0.5, 1.0], size=(300, k))
    mu[:, 0] = 0.3
    ex = pd.force_closure(p, n, mu=mu)
    fast = pd.force_closure(p, n, mu=mu, margin=False)
    np.testing.assert_array_equal(fast.closure, ex.closure)
    np.testing.assert_array_equal(fast.equilibrium, ex.equilibrium)
    np.testing.assert_array_equal(fast.boundary, ex.boundary)
    np.testing.assert_array_equal(fast.rank, ex.rank)
    eq_ex = pd.equilibrium(p, n, mu=mu)
    eq_fast = pd.equilibrium(p, n, mu=mu, margin=False)
    np.testing.assert_array_equal(eq_fast.equilibrium, eq_ex.equilibrium)
    np.testing.assert_array_equal(eq_fast.boundary, eq_ex.boundary)
    settled = np.isnan(fast.margin)
    assert settled.mean() > 0.9 and fast.method == "pyramids+socp"
    # where the SOCP ran, its margin is reported
    np.testing.assert_allclose(fast.margin[~settled], ex.margin[~settled], atol=1e-7)
    # closure: balancing forces inside every exact cone (normal parts sum to 1)
    f = fast.forces
    fn = np.einsum("bkd,bkd->bk", f, n)
    ft = np.linalg.norm(f - fn[..., None] * n, axis=-1)
    c = fast.closure
    if c.any():
        assert (ft[c] <= mu[c] * fn[c] + 1e-12).all() and (fn[c] > 0).all()
        assert fast.residual[c].max() < 1e-9
        np.testing.assert_allclose(fn[c].sum(axis=1), 1.0, atol=1e-9)
        np.testing.assert_allclose(fast.combination[c], fn[c], atol=1e-12)
    # no closure: no wrench of the exact cones has c . w < 0 (sampled on the cones' boundary)
    many = friction_edges(n, mu, "pyramid:90")
    for b in np.flatnonzero(~fast.closure & ~fast.boundary)[:60]:
        w = pd.wrench(p[b][:, None, :], many[b], torque_reference=fast.torque_reference[b],
                      torque_scale=fast.torque_scale[b])
        assert (w @ fast.direction[b] >= -1e-9).all()


def test_margin_false_on_linear_cones_changes_nothing(rng):
    p, n = random_grasps(rng, 50, 4, 3)
    a = pd.force_closure(p, n, mu=0.5, cone="pyramid:8")
    b = pd.force_closure(p, n, mu=0.5, cone="pyramid:8", margin=False)
    np.testing.assert_array_equal(a.margin, b.margin)
    soft = pd.force_closure(p, n, mu=0.5, model="soft", torsion=0.1, margin=False)
    assert soft.method == "socp" and np.isfinite(soft.margin).all()  # soft contacts: the SOCP for all
    with pytest.raises(InvalidInputError, match="margin must be True or False"):
        pd.force_closure(p, n, mu=0.5, margin="no")


def test_exact_soft_and_hard(rng):
    p, n = random_grasps(rng, 40, 2, 3, spread=0.05)
    hard = pd.force_closure(p, n, mu=0.8)
    soft = pd.force_closure(p, n, mu=0.8, model="soft", torsion=0.2)
    assert not hard.closure.any()
    assert (soft.closure >= hard.closure).all()


# ---------------------------------------------------------------- invariants (hypothesis)

seeds = st.integers(0, 2**31 - 1)


@given(seeds, st.integers(3, 6), st.floats(0.05, 1.0))
def test_rigid_motion_and_scaling_invariance_2d(seed, k, mu):
    rng = np.random.default_rng(seed)
    p, n = random_grasps(rng, 1, k, 2)
    p, n = p[0], n[0]
    R = random_rotation(rng, 2)
    s = float(rng.uniform(0.01, 100))
    t = rng.normal(size=2) * 10
    r0 = pd.force_closure(p, n, mu=mu)
    r1 = pd.force_closure(s * p @ R.T + t, n @ R.T, mu=mu)
    assume(not r0.boundary)
    assert r0.closure == r1.closure
    assert r0.margin == pytest.approx(r1.margin, abs=1e-8)


@given(seeds, st.integers(3, 4))
def test_rigid_motion_invariance_3d_exact(seed, k):
    rng = np.random.default_rng(seed)
    p, n = random_grasps(rng, 1, k, 3)
    p, n = p[0], n[0]
    R = random_rotation(rng, 3)
    t = rng.normal(size=3) * 5
    r0 = pd.force_closure(p, n, mu=0.4)
    r1 = pd.force_closure(p @ R.T + t, n @ R.T, mu=0.4)
    assume(abs(r0.margin) > 1e-5)
    assert r0.closure == r1.closure
    assert r0.margin == pytest.approx(r1.margin, abs=1e-6)


@given(seeds, st.integers(7, 10))
def test_rigid_motion_invariance_3d_frictionless(seed, k):
    rng = np.random.default_rng(seed)
    p, n = random_grasps(rng, 1, k, 3, spread=1.0)
    R = random_rotation(rng, 3)
    r0 = pd.force_closure(p[0], n[0])
    r1 = pd.force_closure(3.0 * p[0] @ R.T + 1.0, n[0] @ R.T)
    assume(not r0.boundary)
    assert r0.closure == r1.closure
    assert r0.margin == pytest.approx(r1.margin, rel=1e-9, abs=1e-8)  # margins reach 1e3


@given(seeds, st.integers(3, 5))
def test_translation_scaling_invariance_3d_pyramid(seed, k):
    # pyramid frames depend on the normals only, so translation and scaling leave the LP unchanged
    rng = np.random.default_rng(seed)
    p, n = random_grasps(rng, 1, k, 3)
    s = float(rng.uniform(0.01, 100))
    r0 = pd.force_closure(p[0], n[0], mu=0.5, cone="pyramid:8")
    r1 = pd.force_closure(s * p[0] + rng.normal(size=3), n[0], mu=0.5, cone="pyramid:8")
    assume(not r0.boundary)
    assert r0.closure == r1.closure
    assert r0.margin == pytest.approx(r1.margin, rel=1e-9, abs=1e-8)


@given(seeds, st.integers(3, 5))
def test_permutation_invariance(seed, k):
    rng = np.random.default_rng(seed)
    p, n = random_grasps(rng, 1, k, 3)
    perm = rng.permutation(k)
    r0 = pd.force_closure(p[0], n[0], mu=0.5, cone="pyramid:8")
    r1 = pd.force_closure(p[0][perm], n[0][perm], mu=0.5, cone="pyramid:8")
    assume(not r0.boundary)
    assert r0.closure == r1.closure
    assert r0.margin == pytest.approx(r1.margin, abs=1e-8)


@given(seeds, st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.sampled_from([2, 3]))
def test_mu_monotonicity(seed, mu_a, mu_b, d):
    lo, hi = sorted((mu_a, mu_b))
    rng = np.random.default_rng(seed)
    k = 3 if d == 3 else 2
    p, n = random_grasps(rng, 1, k, d, spread=0.3)
    cone = "exact" if d == 2 else "pyramid:8"
    r_lo = pd.force_closure(p[0], n[0], mu=lo, cone=cone)
    r_hi = pd.force_closure(p[0], n[0], mu=hi, cone=cone)
    if r_lo.closure:
        assert r_hi.closure or r_hi.boundary


@given(seeds, st.integers(3, 5), st.floats(0.0, 1.0), st.sampled_from([2, 3]))
def test_equilibrium_forces_balance(seed, k, mu, d):
    rng = np.random.default_rng(seed)
    p, n = random_grasps(rng, 1, k, d)
    e = pd.equilibrium(p[0], n[0], mu=mu, cone="exact" if d == 2 else "pyramid:8")
    if e.equilibrium and not e.boundary:
        f = np.asarray(e.forces)
        fv = f[:, None] * n[0] if f.ndim == 1 else f
        net = pd.wrench(p[0], fv, torque_reference=e.torque_reference,
                        torque_scale=e.torque_scale).sum(axis=0)
        assert np.abs(net).max() < 1e-9
        normal = fv @ np.eye(d) if False else np.einsum("kd,kd->k", fv, n[0])
        assert (normal >= -1e-12).all()
        assert normal.sum() == pytest.approx(1.0)
        tang = np.linalg.norm(fv - normal[:, None] * n[0], axis=1)
        assert (tang <= mu * normal + 1e-9).all()


@given(seeds)
def test_margin_independent_of_torque_frame(seed):
    rng = np.random.default_rng(seed)
    p, n = random_grasps(rng, 1, 4, 3)
    r0 = pd.force_closure(p[0], n[0], mu=0.4, cone="pyramid:6")
    r1 = pd.force_closure(p[0], n[0], mu=0.4, cone="pyramid:6",
                          torque_reference=rng.normal(size=3) * 3,
                          torque_scale=float(rng.uniform(0.01, 100)))
    assume(not r0.boundary)
    assert r0.closure == r1.closure
    assert r0.margin == pytest.approx(r1.margin, abs=1e-8)


# ---------------------------------------------------------------- batches and results


def test_batch_equals_singles(rng):
    p, n = random_grasps(rng, 25, 4, 3)
    batch = pd.force_closure(p, n, mu=0.3, cone="pyramid:8")
    assert batch.batched and len(batch) == 25
    for b in range(25):
        one = pd.force_closure(p[b], n[b], mu=0.3, cone="pyramid:8")
        assert one.closure == batch.closure[b]
        assert one.margin == pytest.approx(batch.margin[b], abs=1e-12)
        item = batch[b]
        assert item.closure == one.closure and not item.batched


def test_batch_truth_value_is_an_error(rng):
    p, n = random_grasps(rng, 3, 4, 2)
    r = pd.force_closure(p, n, mu=0.3)
    with pytest.raises(InvalidInputError, match="ambiguous"):
        bool(r)
    with pytest.raises(InvalidInputError, match="per grasp"):
        r.certificate  # noqa: B018


def test_results_record_their_frame():
    r = pd.force_closure([[2, 0], [0, 2], [-2, 0], [0, -2.0]], [[-1, 0], [0, -1], [1, 0], [0, 1]])
    np.testing.assert_allclose(r.torque_reference, [0, 0])
    assert r.torque_scale == pytest.approx(2.0)
    assert r.cone == "frictionless" and r.method == "simplex" and r.dimension == 2
    r2 = pd.force_closure([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], mu=0.2)
    assert r2.cone == "exact" and r2.method == "socp"
    d = r2.to_dict()
    assert d["force_closure"] is False and d["certificate"]["kind"] == "unresisted_wrench"


def test_infeasible_affine_hull():
    # two frictionless planar contacts that are not antipodal: 0 is not even in the affine hull
    r = pd.force_closure([[1, 0], [0, 1]], [[-1, 0], [0, -1]])
    assert not r.closure and not r.equilibrium and r.margin == -np.inf
    W = r.primitive_wrenches
    assert (W @ r.direction > 0).all()
    assert r.to_dict()["margin"] is None


def test_tolerances_validation():
    with pytest.raises(InvalidInputError):
        pd.Tolerances(boundary=-1)
    # relative tolerances have ranges: rank 1.0 used to give a failure certificate that failed its own check
    for name, bad in (("rank", 1.0), ("boundary", 1.0), ("pivot", 0.1), ("geometry", 0.5), ("rank", True)):
        with pytest.raises(InvalidInputError, match=f"Tolerances.{name}"):
            pd.Tolerances(**{name: bad})
    wide = pd.Tolerances(boundary=0.9)
    p = [[1, 0.2], [-1, -0.2], [0.5, 0.5], [-0.5, -0.5]]
    n = [[-1, 0], [1, 0], [0, -1], [0, 1]]
    r = pd.force_closure(p, n, tolerances=wide)
    assert r.boundary and not r.closure


def test_tangent_basis_matches_numba_frame(rng):
    # the SOCP and pyramid paths share one tangent frame convention
    n = rng.normal(size=(1, 4, 3))
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    t1, t2 = tangent_basis(n)
    e = friction_edges(n, 1.0, "pyramid:4")
    np.testing.assert_allclose(e[..., 0, :], n + t1, atol=1e-12)
    np.testing.assert_allclose(e[..., 1, :], n + t2, atol=1e-12)


def test_hopeless_grasp_in_a_batch_is_reported_on_the_boundary():
    # near-frictionless 3D pyramids: both our simplex and HiGHS give up on this one (seed 0 of the
    # mu-monotonicity property test); alone it raises, inside a batch it is marked boundary
    rng = np.random.default_rng(0)
    p, n = random_grasps(rng, 1, 3, 3, spread=0.3)
    try:
        single = pd.force_closure(p[0], n[0], mu=1e-9, cone="pyramid:8")
    except pd.SolverError:
        single = None
    q, m = random_grasps(np.random.default_rng(1), 3, 3, 3)
    batch = pd.force_closure(np.concatenate([p, q]), np.concatenate([n, m]), mu=1e-9, cone="pyramid:8")
    if single is None:
        assert batch.boundary[0] and not batch.closure[0]
    else:
        assert batch.closure[0] == single.closure


def test_regression_degenerate_phase_one_falls_back_to_highs():
    # two exactly opposite frictional contacts whose normals are tilted 2.5 degrees from the chord, at
    # rounding-level asymmetry (found by the gait checker): the numba tableau once lost phase one and
    # reported "0 not in the affine hull" with an invalid Farkas certificate. Closure holds (chord inside
    # both cones); every claim of infeasibility is now verified and doubtful ones go to HiGHS.
    P = np.array([[1.9993670164162072, -9.950147682823644e-11],
                  [-1.9993670164123816, 1.1672640061068462e-11]])
    N = np.array([[-0.9990528233767572, -0.043513861043696735], [0.9990528233691353, 0.04351386121868949]])
    for method in ("simplex", "highs"):
        r = pd.force_closure(P, N, 0.3, method=method)
        assert r.closure and r.margin > 0.8
    r = pd.force_closure(np.stack([P, P]), np.stack([N, N]), 0.3)
    assert np.all(r.closure)


@given(st.floats(-90, 90))
@settings(max_examples=30, deadline=None)
def test_decisions_are_scale_invariant_over_the_supported_range(e):
    # three 2D contacts at 120 degrees with friction: closure at every scale (it broke past 1e154)
    a = np.deg2rad([0, 120, 240])
    P = np.c_[np.cos(a), np.sin(a)]
    assert pd.force_closure(P * 10.0 ** e, -P, 0.3).closure


def test_out_of_range_scales_are_refused_and_huge_normals_normalise():
    a = np.deg2rad([0, 120, 240])
    P = np.c_[np.cos(a), np.sin(a)]
    for s in (1e156, 1e-162):
        with pytest.raises(InvalidInputError, match="other units"):
            pd.force_closure(P * s, -P, 0.3)
    # normals of length 1e155 used to overflow to zero normals and still get a verdict
    r = pd.force_closure(P, -P * 1e155, 0.3, normalize=True)
    assert r.closure
    with pytest.raises(InvalidInputError, match="not 1"):
        pd.force_closure(P, -P * 1e155, 0.3)
