import doctest
import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

import polydactyl as pd
import polydactyl.quality as quality
from conftest import random_grasps, random_rotation
from polydactyl._hull import HULL_DEGENERATE, HULL_FAILED, HULL_OK, hull_offsets
from polydactyl.contact import as_contact_arrays
from polydactyl.errors import InvalidInputError
from polydactyl.wrench import primitive_wrenches


def _wrenches(p, n, mu, cone="pyramid:8", **kw):
    return primitive_wrenches(as_contact_arrays(p, n, mu), cone, **kw)


def _qhull_eps(W):
    h = ConvexHull(W)
    return max(0.0, -float(h.equations[:, -1].max()))


def test_doctests():
    assert doctest.testmod(quality).failed == 0


# ---------------------------------------------------------------- the hull itself


@pytest.mark.slow
@pytest.mark.parametrize("D", [2, 3, 4, 6])
def test_hull_matches_qhull_on_random_points(D, rng):
    for _ in range(20):
        P = rng.normal(size=(rng.integers(D + 1, 60), D))
        st_, off, nrm, vol, mask, nf = hull_offsets(P, want_volume=True)
        h = ConvexHull(P)
        assert st_ == HULL_OK
        assert off == pytest.approx(-h.equations[:, -1].max(), abs=1e-12)
        assert vol == pytest.approx(h.volume, rel=1e-10)
        assert set(np.flatnonzero(mask)) == set(h.vertices)
        # the weakest facet supports every point
        assert np.all(P @ nrm <= off + 1e-12)


def test_hull_cube_with_coplanar_points():
    g = np.array(list(itertools.product([-1.0, 0.0, 1.0], repeat=3)))  # 27 points, many coplanar
    st_, off, _, vol, mask, _ = hull_offsets(g, want_volume=True)
    assert st_ == HULL_OK and off == pytest.approx(1.0) and vol == pytest.approx(8.0)
    # every corner is kept; coplanar boundary points may be too (a superset of the vertices), never interior
    assert set(np.flatnonzero(np.all(np.abs(g) == 1, axis=1))) <= set(np.flatnonzero(mask))
    assert np.all(np.abs(g[mask]).max(axis=1) == 1)


def test_hull_outgrowing_its_workspace_is_computed_again(rng, monkeypatch):
    """A hull that creates more facets than its workspace holds is computed again with a larger one: the
    results equal those of an ample first workspace, one set and batched, in 3 and 6 dimensions."""
    import polydactyl._hull as hull

    sets = {D: rng.normal(size=(5, 40, D)) for D in (3, 6)}
    ample = {D: hull.hull_offsets_batch(W, want_volume=True) for D, W in sets.items()}
    one = {D: [hull.hull_offsets(P, want_volume=True) for P in W] for D, W in sets.items()}
    monkeypatch.setattr(hull, "_cap", lambda N, D: D + 1)  # the first simplex only
    for D, W in sets.items():
        for a, b in zip(hull.hull_offsets_batch(W, want_volume=True), ample[D], strict=True):
            np.testing.assert_array_equal(a, b)
        for P, ref in zip(W, one[D], strict=True):
            got = hull.hull_offsets(P, want_volume=True)
            assert got[0] == HULL_OK and got[1] == ref[1] and got[3] == ref[3] and got[5] == ref[5]
            np.testing.assert_array_equal(got[4], ref[4])


@pytest.mark.parametrize("D", [3, 6])
def test_incremental_hull_equals_the_hull_of_all_points(D, rng, monkeypatch):
    """Points added a few at a time give the hull of them all (Qhull's offsets and vertices), also when the
    workspace must grow between and inside the additions."""
    import polydactyl._hull as hull

    P = rng.normal(size=(150, D))
    q = ConvexHull(P)
    for cap in (None, D + 1):
        if cap is not None:
            monkeypatch.setattr(hull, "_cap", lambda N, D: D + 1)
        h = hull.IncrementalHull(P[:D + 5])
        for k in range(D + 5, len(P), 13):
            assert h.add(P[k:k + 13]) == HULL_OK
        nrm, off, verts = h.facets()
        assert off.min() == pytest.approx(-q.equations[:, -1].max(), abs=1e-12)
        assert set(np.unique(verts)) == set(q.vertices)
        assert np.all(P @ nrm.T <= off + 1e-9)  # every facet supports every point
        n0, d0 = h.plane(verts[np.argmin(off)])
        assert d0 == pytest.approx(off.min(), abs=1e-12) and np.allclose(n0, nrm[np.argmin(off)], atol=1e-9)


def test_linf_support_is_the_same_with_qhulls_incremental_hull(rng, monkeypatch):
    """Where our incremental hull gives up, Qhull's goes on: forcing that path gives the same epsilon."""
    import polydactyl._hull as hull
    from polydactyl.quality import linf_epsilon_support

    p, n = random_grasps(rng, 6, 5, 3)
    pw = primitive_wrenches(as_contact_arrays(p, n, 0.5), "pyramid:8")
    ours = [linf_epsilon_support(W, pw.contact_index)[0] for W in pw.wrenches]
    monkeypatch.setattr(hull.IncrementalHull, "add", lambda self, Q: HULL_FAILED)
    theirs = [linf_epsilon_support(W, pw.contact_index)[0] for W in pw.wrenches]
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-13)


def test_the_expanding_polytope_finds_the_hulls_nearest_facet(rng, monkeypatch):
    """The nearest facet by support queries (what epsilon uses) is the whole hull's: offsets to 1e-15 and
    the same normals on friction-pyramid wrench sets of closure grasps; sets whose hull misses the origin,
    or flat ones, get the whole hull's answer; a workspace that is too small is grown."""
    import polydactyl._hull as hull

    p, n = random_grasps(rng, 400, 4, 3, spread=0.3)
    ok = pd.force_closure(p, n, 0.5, cone="pyramid:8").closure
    W = _wrenches(p[ok], n[ok], 0.5).wrenches
    mixed = np.concatenate([W, W[:3] + 5.0, np.c_[W[:2, :, :5], np.zeros((2, W.shape[1], 1))]])
    ref = hull.hull_offsets_batch(mixed)
    for cap in (None, 8):
        if cap is not None:
            monkeypatch.setattr(hull, "_cap", lambda N, D: 8)
        got = hull.nearest_facets_batch(mixed)
        np.testing.assert_array_equal(got[0], ref[0])
        np.testing.assert_allclose(got[1], ref[1], rtol=0, atol=1e-14)
        ok2 = ref[0] == HULL_OK
        np.testing.assert_allclose(got[2][ok2], ref[2][ok2], atol=1e-9)
        one = hull.nearest_facets_batch(mixed[:1])
        assert one[0][0] == ref[0][0] and abs(one[1][0] - ref[1][0]) <= 1e-14
    assert len(W) > 100 and np.all(ref[1][: len(W)] > 0) and np.all(ref[1][len(W): len(W) + 3] < 0)


def test_hull_flat_point_set_is_degenerate():
    P = np.c_[np.random.default_rng(0).normal(size=(20, 2)), np.zeros(20)]
    assert hull_offsets(P)[0] == HULL_DEGENERATE


# ---------------------------------------------------------------- epsilon against qhull


@pytest.mark.parametrize("d,k", [(2, 3), (2, 4), (3, 3), (3, 4), (3, 5)])
def test_epsilon_equals_qhull(d, k, rng):
    p, n = random_grasps(rng, 150, k, d)
    e = pd.epsilon(p, n, 0.5)
    W = _wrenches(p, n, 0.5).wrenches
    ref = np.array([_qhull_eps(w) for w in W])
    closure = np.asarray(pd.force_closure(p, n, 0.5, cone="pyramid:8").closure)
    np.testing.assert_array_equal(e.closure, closure)
    np.testing.assert_allclose(e.value, np.where(closure, ref, 0.0), rtol=1e-9, atol=1e-13)
    assert np.all((e.value > 0) == closure)
    # and the qhull method of our API agrees too
    np.testing.assert_allclose(pd.epsilon(p, n, 0.5, method="qhull").value, e.value, rtol=1e-9, atol=1e-13)


def test_epsilon_equals_min_over_facets_of_simplex_distance(rng):
    """An independent definition: the min over hull facets of the distance from 0 to the facet (a QP each)."""
    from scipy.optimize import nnls

    p, n = random_grasps(rng, 8, 4, 3)
    e = pd.epsilon(p, n, 0.6, cone="pyramid:4")
    W = _wrenches(p, n, 0.6, cone="pyramid:4").wrenches
    for b in np.flatnonzero(e.closure):
        h = ConvexHull(W[b])
        best = np.inf
        for s in h.simplices:
            V = W[b][s]  # min |V^T lam| s.t. lam >= 0, sum lam = 1 by a heavily weighted NNLS row
            A = np.vstack([V.T, 1e4 * np.ones(len(s))])
            lam, _ = nnls(A, np.r_[np.zeros(V.shape[1]), 1e4])
            best = min(best, float(np.linalg.norm(V.T @ lam)))
        assert e.value[b] == pytest.approx(best, rel=1e-6)


def test_frictionless_3d_grip_epsilon():
    g = pd.grip("box:2,1,0.5")
    e = pd.epsilon(g.points, g.normals, torque_reference=g.torque_reference, torque_scale=g.torque_scale)
    W = pd.wrench_map(g.points, g.normals, torque_reference=g.torque_reference, torque_scale=g.torque_scale)
    assert e.value == pytest.approx(_qhull_eps(W), rel=1e-9) and e.value > 0


# ---------------------------------------------------------------- L-infinity


@pytest.mark.parametrize("d,k,m", [(2, 3, 8), (2, 4, 8), (3, 3, 4), (3, 4, 4)])
@pytest.mark.parametrize("include_zero", [True, False])
def test_linf_equals_qhull_of_the_full_minkowski_sum(d, k, m, include_zero, rng):
    p, n = random_grasps(rng, 6, k, d)
    e = pd.epsilon(p, n, 0.5, norm="linf", cone=f"pyramid:{m}", include_zero=include_zero)
    pw = _wrenches(p, n, 0.5, cone=f"pyramid:{m}")
    for b in range(len(p)):
        W = pw.wrenches[b]
        parts = [W[pw.contact_index == i] for i in range(k)]
        if include_zero:
            parts = [np.vstack([np.zeros((1, W.shape[1])), q]) for q in parts]
        S = np.array([np.sum(c, axis=0) for c in itertools.product(*parts)])
        ref = _qhull_eps(S) if e.closure[b] else 0.0
        assert e.value[b] == pytest.approx(ref, rel=1e-9, abs=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("model", ["hard", "soft"])
def test_linf_support_method_equals_the_minkowski_hull(model, rng):
    """The support-point method (default) against the exact hull of the Minkowski sum (method='hull')."""
    p, n = random_grasps(rng, 8, 3, 3)
    cone = "pyramid:8" if model == "hard" else "pyramid:4"  # soft: 2m + 1 points per contact in the sum
    kw = {"norm": "linf", "cone": cone, "model": model, "torsion": 0.05 if model == "soft" else 0.0}
    a = pd.epsilon(p, n, 0.5, **kw)
    b = pd.epsilon(p, n, 0.5, method="hull", **kw)
    assert a.method == "support" and b.method.startswith("hull")
    np.testing.assert_allclose(a.value, b.value, rtol=1e-9, atol=1e-12)
    ok = a.closure
    assert ok.any()
    # the weakest direction is a supporting facet normal: its support value equals epsilon
    from polydactyl.quality import linf_epsilon_support

    pw = primitive_wrenches(as_contact_arrays(p, n, 0.5, model=model, torsion=kw["torsion"]), cone)
    for i in np.flatnonzero(ok):
        eps, u, it = linf_epsilon_support(pw.wrenches[i], pw.contact_index)
        assert eps == pytest.approx(a.value[i], rel=1e-12) and it >= 1
        W, ci = pw.wrenches[i], pw.contact_index
        h = sum(max(0.0, float(np.max(W[ci == c] @ u))) for c in np.unique(ci))
        assert h == pytest.approx(eps, rel=1e-9)


def test_linf_volume_refuses_an_unbuildable_minkowski_sum(rng):
    p, n = random_grasps(rng, 1, 7, 3)
    with pytest.raises(pd.InvalidInputError, match="Minkowski sum"):
        pd.volume(p[0], n[0], 0.5, norm="linf", cone="pyramid:16")


def test_linf_at_least_l1_and_volumes(rng):
    p, n = random_grasps(rng, 20, 3, 2)
    l1 = pd.epsilon(p, n, 0.4).value
    li = pd.epsilon(p, n, 0.4, norm="linf").value
    assert np.all(li >= l1 - 1e-12)  # conv W is inside the L-infinity space (weights of one contact <= 1)
    v1 = pd.volume(p, n, 0.4).value
    vq = pd.volume(p, n, 0.4, method="qhull").value
    np.testing.assert_allclose(v1, vq, rtol=1e-10)
    assert np.all(pd.volume(p, n, 0.4, norm="linf").value >= v1)


# ---------------------------------------------------------------- the other metrics


def test_resistance_bounds_and_attains_epsilon(rng):
    p, n = random_grasps(rng, 30, 4, 3)
    e = pd.epsilon(p, n, 0.5)
    for b in np.flatnonzero(e.closure)[:8]:
        for u in rng.normal(size=(5, 6)):
            r = pd.resistance(p[b], n[b], 0.5, direction=u)
            assert r.value >= e.value[b] - 1e-9
            # the returned forces really balance the external wrench
            W = pd.wrench(p[b], r.forces, torque_reference=e.torque_reference[b],
                          torque_scale=e.torque_scale[b]).sum(axis=0)
            np.testing.assert_allclose(W, -r.value * u / np.linalg.norm(u), atol=1e-8)
        r = pd.resistance(p[b], n[b], 0.5, direction=-e.weakest_direction[b])
        assert r.value == pytest.approx(e.value[b], rel=1e-7)


def test_min_singular_value_closed_form():
    # two antipodal frictionless contacts at +-x on the unit sphere: G = [[-1, 1], [0, 0], ...]: rank 1
    r = pd.min_singular_value([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]])
    assert r.value == 0.0 and r.reason
    # three contacts of a planar equilateral grasp with friction: each (n, t) frame adds I to the force block
    # and each unit tangent a unit torque (rho = 1), so G G^T = 3 I
    a = np.deg2rad([90, 210, 330])
    p = np.c_[np.cos(a), np.sin(a)]
    G, _, _ = pd.grasp_matrix(p, -p, 0.3)
    np.testing.assert_allclose(G @ G.T, 3 * np.eye(3), atol=1e-12)
    assert pd.min_singular_value(p, -p, 0.3).value == pytest.approx(np.sqrt(3.0))
    # frictionless, the same contacts give only the force block 3/2 I and no torque
    assert pd.min_singular_value(p, -p).value == pytest.approx(0.0, abs=1e-12)


def test_retention_of_a_grip_subset():
    g = pd.grip("cube")
    e_all = pd.epsilon(g.points, g.normals, torque_reference=g.torque_reference, torque_scale=g.torque_scale)
    assert e_all.value > 0
    r = pd.retention(g.points, g.normals, subset=np.arange(g.fingers), torque_reference=g.torque_reference,
                     torque_scale=g.torque_scale)
    assert r.ratio == pytest.approx(1.0)
    with pytest.raises(InvalidInputError, match="epsilon 0"):
        pd.retention(g.points[:2], g.normals[:2], subset=[0])
    with pytest.raises(InvalidInputError, match="distinct contact indices"):
        pd.retention(g.points, g.normals, subset=[0, 0])


# ---------------------------------------------------------------- bad and degenerate input


def test_not_closure_gives_zero_with_reason():
    r = pd.epsilon([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5)  # two hard contacts in 3D
    assert r.value == 0.0 and not r.closure and "span" in r.reason
    r = pd.epsilon([[1, 0], [0, 1]], [[-1, 0], [0, -1]], 0.1)
    assert r.value == 0.0 and "outside" in r.reason
    # coplanar frictionless wrenches (rank < D) handled without a qhull error
    sq = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], dtype=float)
    r = pd.epsilon(sq, -sq)
    assert r.value == 0.0 and "span" in r.reason
    assert pd.volume([[1, 0], [-1, 0]], [[-1, 0], [1, 0]]).value == 0.0


def test_bad_input_errors():
    with pytest.raises(InvalidInputError, match="NaN"):
        pd.epsilon([[np.nan, 0], [1, 0]], [[1, 0], [-1, 0]], 0.5)
    with pytest.raises(InvalidInputError, match="exact 3D friction cones"):
        pd.epsilon([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5, cone="exact")
    with pytest.raises(InvalidInputError, match="norm"):
        pd.epsilon([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], 0.5, norm="l2")
    with pytest.raises(InvalidInputError, match="direction"):
        pd.resistance([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], 0.5, direction=[0, 0, 0])


# ---------------------------------------------------------------- properties (theorems)


seeds = st.integers(0, 2**31 - 1)


@given(seeds, st.integers(3, 5))
def test_rigid_motion_invariance_2d(seed, k):
    rng = np.random.default_rng(seed)
    p, n = random_grasps(rng, 1, k, 2)
    p, n = p[0], n[0]
    R = random_rotation(rng, 2)
    t = rng.normal(size=2) * 3
    a = pd.epsilon(p, n, 0.4)
    b = pd.epsilon(p @ R.T + t, n @ R.T, 0.4)
    assert b.value == pytest.approx(a.value, rel=1e-9, abs=1e-12)
    assert pd.epsilon(p, n, 0.4, norm="linf").value == pytest.approx(
        pd.epsilon(p @ R.T + t, n @ R.T, 0.4, norm="linf").value, rel=1e-9, abs=1e-12)
    assert pd.min_singular_value(p, n, 0.4).value == pytest.approx(
        pd.min_singular_value(p @ R.T + t, n @ R.T, 0.4).value, rel=1e-9)


@given(seeds, st.integers(7, 9))
def test_rigid_motion_invariance_3d_frictionless(seed, k):
    rng = np.random.default_rng(seed)
    p, n = random_grasps(rng, 1, k, 3)
    p, n = p[0], n[0]
    R = random_rotation(rng, 3)
    t = rng.normal(size=3)
    a = pd.epsilon(p, n)
    b = pd.epsilon(p @ R.T + t, n @ R.T)
    assert b.value == pytest.approx(a.value, rel=1e-9, abs=1e-12)
    assert pd.min_singular_value(p, n, 0.5).value == pytest.approx(
        pd.min_singular_value(p @ R.T + t, n @ R.T, 0.5).value, rel=1e-9)


@given(seeds, st.floats(0.01, 100.0))
def test_scaling(seed, s):
    rng = np.random.default_rng(seed)
    p, n = random_grasps(rng, 1, 4, 3)
    p, n = p[0], n[0]
    a = pd.epsilon(p, n, 0.5)
    assert pd.epsilon(s * p, n, 0.5).value == pytest.approx(a.value, rel=1e-9, abs=1e-12)
    # fixed torque scale: the scaled grasp at rho * s is the original at rho
    ref = p.mean(axis=0)
    a1 = pd.epsilon(p, n, 0.5, torque_reference=ref, torque_scale=1.0)
    b1 = pd.epsilon(s * p, n, 0.5, torque_reference=s * ref, torque_scale=s)
    assert b1.value == pytest.approx(a1.value, rel=1e-9, abs=1e-12)
    assert b1.torque_scale == pytest.approx(s)


@given(seeds)
def test_monotone_in_mu_and_subsets(seed):
    rng = np.random.default_rng(seed)
    p, n = random_grasps(rng, 1, 4, 2)
    p, n = p[0], n[0]
    vals = [pd.epsilon(p, n, mu).value for mu in (0.1, 0.3, 0.6, 1.0)]
    assert all(b >= a - 1e-12 for a, b in zip(vals, vals[1:], strict=False))
    e = pd.epsilon(p, n, 1.0)
    if e.value > 0:
        r = pd.retention(p, n, 1.0, subset=[0, 1, 2])
        assert 0.0 <= r.ratio <= 1.0 + 1e-9


@given(seeds)
def test_permutation_invariance(seed):
    rng = np.random.default_rng(seed)
    p, n = random_grasps(rng, 1, 4, 3)
    perm = rng.permutation(4)
    a = pd.epsilon(p[0], n[0], 0.5).value
    assert pd.epsilon(p[0][perm], n[0][perm], 0.5).value == pytest.approx(a, rel=1e-9, abs=1e-12)


def test_hull_metrics_refuse_sizes_they_cannot_finish(rng):
    """Regression: `quality` on a 50,000-contact planar grasp ran for minutes; the hull is now refused past
    its size limit with the numbers, and the L-infinity support method stops at its time limit with a
    certified bracket."""
    from polydactyl.quality import MAX_HULL_WRENCHES, linf_epsilon_support

    t = np.linspace(0, 2 * np.pi, MAX_HULL_WRENCHES[3] // 2 + 1, endpoint=False)
    p = np.c_[np.cos(t), np.sin(t)]
    with pytest.raises(pd.InvalidInputError, match="primitive wrenches in R\\^3 exceed"):
        pd.epsilon(p, -p, 0.3)
    assert pd.force_closure(p, -p, 0.3).closure  # the decision itself is fast at any size
    q = rng.normal(size=(40, 3))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    pw = _wrenches(q, -q, 0.3)
    with pytest.raises(pd.SolverError, match=r"did not converge in 0.05 s .* it lies in \["):
        linf_epsilon_support(pw.wrenches[0], pw.contact_index, time_limit=0.05)


@pytest.mark.parametrize("k", [5, 6, 7])
def test_linf_epsilon_is_the_support_functions_minimum(k):
    """At 5-7 contacts (where the incremental hull meets Qhull's precision checks and is rebuilt), the value
    is the minimum over unit directions of the support function h(u) = sum_i max(0, max_j u . w_ij): attained
    in the returned direction, and no random direction goes below it (an independent check of the
    inradius, without any hull)."""
    from polydactyl.contact import as_contact_arrays
    from polydactyl.quality import linf_epsilon_support
    from polydactyl.wrench import primitive_wrenches

    rng = np.random.default_rng(k)
    done = 0
    while done < 3:
        p = rng.normal(size=(k, 3))
        p /= np.linalg.norm(p, axis=1, keepdims=True)
        n = -p + 0.35 * rng.normal(size=(k, 3))
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        if not pd.force_closure(p, n, 0.5, cone="pyramid:8").closure:
            continue
        pw = primitive_wrenches(as_contact_arrays(p, n, 0.5), "pyramid:8")
        W, ci = pw.wrenches[0], pw.contact_index
        eps, u, _ = linf_epsilon_support(W, ci)

        def h(U, W=W, ci=ci):
            V = U @ W.T
            return sum(np.maximum(0.0, V[:, ci == i].max(axis=1)) for i in range(k))

        assert h(u[None])[0] == pytest.approx(eps, rel=1e-9)
        U = rng.normal(size=(20000, 6))
        U /= np.linalg.norm(U, axis=1, keepdims=True)
        assert h(U).min() >= eps * (1 - 1e-9)
        done += 1
