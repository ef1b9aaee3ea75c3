import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polydactyl.errors import InvalidInputError
from polydactyl.passive import (
    PassiveGrasp,
    decide,
    dynamic_check,
    mass_properties,
    parse_spec,
    passive_sets,
    rotation,
    simulate,
)


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _random_grasp(rng, k, d, kinds=("compliant",)):
    p = rng.normal(size=(k, d))
    n = _unit(rng.normal(size=(k, d)))
    A = rng.normal(size=(k, d, d))
    K = np.einsum("kij,klj->kil", A, A) + 0.1 * np.eye(d)
    F = rng.normal(size=(k, d))
    kd = [kinds[i % len(kinds)] for i in range(k)]
    mu = np.full(k, 0.5)
    c = np.zeros(k)
    for i, t in enumerate(kd):
        if t != "compliant":
            K[i] = 0
        if t == "rigid":
            F[i] = rng.uniform(0.5, 2.0) * n[i]
            mu[i] = 0.0
            c[i] = rng.uniform(1.0, 5.0)
    return PassiveGrasp.create(p, n, mu, F, kinds=kd, stiffness=K, hertz=c)


def _fd_grad(f, x, h=1e-6):
    g = np.zeros_like(x)
    for a in range(len(x)):
        e = np.zeros_like(x)
        e[a] = h
        g[a] = (f(x + e) - f(x - e)) / (2 * h)
    return g


def _fd_hess(f, x, h=1e-3):
    # h = 1e-3: the roundoff of a second difference, eps |f| / h^2, is 2e-10 |f| (at 1e-4 it reached the
    # tolerance on a potential of 0.09 with a Hessian entry of 8e-5); the truncation, h^2 f'''' / 12, less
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


KIND_SETS = [("compliant",), ("compliant", "fixed"), ("compliant", "rigid"), ("fixed", "rigid", "compliant")]


@given(st.integers(0, 2**31 - 1), st.integers(1, 4), st.sampled_from(KIND_SETS))
def test_2d_wrench_is_minus_gradient_and_hessian_matches_finite_differences(seed, k, kinds):
    rng = np.random.default_rng(seed)
    g = _random_grasp(rng, k, 2, kinds)
    q = rng.normal(size=3) * 0.05  # small: rigid contacts stay pressed
    np.testing.assert_allclose(g.wrench(q), -_fd_grad(g.potential, q), rtol=1e-6, atol=1e-7)
    H = g.hessian(q)
    np.testing.assert_allclose(H, _fd_hess(g.potential, q), rtol=1e-6, atol=1e-5 * np.abs(H).max())
    np.testing.assert_allclose(H, H.T, atol=1e-12)


@given(st.integers(0, 2**31 - 1), st.integers(1, 4), st.sampled_from(KIND_SETS))
def test_3d_hessian_in_left_trivialised_coordinates(seed, k, kinds):
    rng = np.random.default_rng(seed)
    g = _random_grasp(rng, k, 3, kinds)
    q = np.concatenate([rng.normal(size=3) * 0.05, rng.normal(size=3) * 0.05])

    def U(dq):
        return g.local_potential(q, dq)

    np.testing.assert_allclose(g.wrench(q), -_fd_grad(U, np.zeros(6)), rtol=1e-6, atol=1e-7)
    H = g.hessian(q)
    np.testing.assert_allclose(H, _fd_hess(U, np.zeros(6)), rtol=1e-6, atol=1e-5 * np.abs(H).max())


def test_batch_evaluation_equals_single():
    rng = np.random.default_rng(3)
    for d in (2, 3):
        g = _random_grasp(rng, 3, d, ("compliant", "rigid", "fixed"))
        Q = rng.normal(size=(5, g.n_coords)) * 0.05
        H = g.hessian(Q)
        for i in range(5):
            np.testing.assert_allclose(H[i], g.hessian(Q[i]), rtol=1e-13, atol=1e-13)
            np.testing.assert_allclose(g.wrench(Q)[i], g.wrench(Q[i]), rtol=1e-13, atol=1e-13)
            assert g.potential(Q)[i] == pytest.approx(g.potential(Q[i]), rel=1e-13, abs=1e-13)


def _squeeze(k_stiff, r, P, mu=0.3, kinds="compliant"):
    K = k_stiff * np.eye(2) if kinds == "compliant" else None
    return PassiveGrasp.create([[r, 0], [-r, 0]], [[-1, 0], [1, 0]], mu, [[-P, 0], [P, 0]], kinds=kinds,
                               stiffness=K)


@pytest.mark.parametrize("k_stiff,r", [(1.0, 1.0), (3.0, 0.5), (10.0, 2.0)])
def test_two_finger_squeeze_is_stable_only_below_k_r(k_stiff, r):
    # fingers at (+-r, 0) pushing inward with preload P: d2U/dtheta2 = 2 k r^2 - 2 P r
    for P, stable in ((0.5 * k_stiff * r, True), (1.5 * k_stiff * r, False)):
        g = _squeeze(k_stiff, r, P)
        H = g.hessian(np.zeros(3))
        assert H[2, 2] == pytest.approx(2 * k_stiff * r * r - 2 * P * r)
        assert (np.linalg.eigvalsh(H).min() > 0) == stable
        np.testing.assert_allclose(g.wrench(np.zeros(3)), 0.0, atol=1e-12)
        d = decide(g)
        # the stability limits are the closed form: preload factor k r / P, stiffness factor P / (k r)
        assert d.preload_limit == pytest.approx(k_stiff * r / P)
        assert d.stiffness_limit == pytest.approx(P / (k_stiff * r))


def test_rotation_and_bad_input():
    np.testing.assert_allclose(rotation(np.pi / 2) @ [1, 0], [0, 1], atol=1e-15)
    R = rotation([0, 0, np.pi / 2])
    np.testing.assert_allclose(R @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)
    pts, nrm, F0 = [[1, 0], [-1, 0]], [[-1, 0], [1, 0]], [[-1, 0], [1, 0]]
    with pytest.raises(InvalidInputError, match="contact 1: the stiffness matrix is not symmetric"):
        PassiveGrasp.create(pts, nrm, 0.3, F0, stiffness=[np.eye(2), [[1, 2], [0, 1]]])
    with pytest.raises(InvalidInputError, match="contact 0: the stiffness matrix is not positive"):
        PassiveGrasp.create([[1, 0]], [[-1, 0]], 0.3, [[0, 0]], stiffness=[[[-1, 0], [0, 1]]])
    with pytest.raises(InvalidInputError, match="NaN"):
        PassiveGrasp.create([[np.nan, 0]], [[-1, 0]], 0.3, [[0, 0]], stiffness=np.eye(2))
    with pytest.raises(InvalidInputError, match="contact 1: the normal is not a unit vector"):
        PassiveGrasp.create(pts, [[-1, 0], [2, 0]], 0.3, F0, stiffness=np.eye(2))
    with pytest.raises(InvalidInputError, match="contact 0: rigid contacts are frictionless"):
        PassiveGrasp.create(pts, nrm, 0.3, F0, kinds="rigid", hertz=1.0)
    with pytest.raises(InvalidInputError, match="contact 1: a frictionless rigid contact pushes along"):
        PassiveGrasp.create(pts, nrm, 0.0, [[-1, 0], [1, 0.5]], kinds="rigid", hertz=1.0)
    with pytest.raises(InvalidInputError, match="contact 0: a rigid contact needs a Hertz constant"):
        PassiveGrasp.create(pts, nrm, 0.0, F0, kinds="rigid")
    with pytest.raises(InvalidInputError, match="contact 0: a fixed contact has no stiffness"):
        PassiveGrasp.create(pts, nrm, 0.3, F0, kinds="fixed", stiffness=np.eye(2))
    with pytest.raises(InvalidInputError, match="contact 1: unknown type 'spring'"):
        PassiveGrasp.create(pts, nrm, 0.3, F0, kinds=["compliant", "spring"], stiffness=np.eye(2))
    g = _squeeze(1.0, 1.0, 0.5)
    with pytest.raises(InvalidInputError, match="configuration"):
        g.hessian([0, 0])


@pytest.mark.parametrize("mu", [0.1, 0.5])
def test_proposition_2_1_on_a_two_finger_squeeze(mu):
    r, k = 1.0, 2.0
    d = decide(_squeeze(k, r, 1.0, mu))
    assert d.equilibrium and d.non_marginal and d.stable and d.passive_force_closure
    np.testing.assert_allclose(d.cone_margins, np.arctan(mu))
    # above k r: unstable (the squeeze buckles), not passive force closure although still active closure
    d = decide(_squeeze(k, r, 3.0, mu))
    assert d.non_marginal and not d.stable and not d.passive_force_closure
    # a preload tilted outside its friction cone is marginal
    tilt = 1.2 * np.arctan(mu)
    F = [[-np.cos(tilt), np.sin(tilt)], [np.cos(tilt), -np.sin(tilt)]]
    d = decide(PassiveGrasp.create([[r, 0], [-r, 0]], [[-1, 0], [1, 0]], mu, F, stiffness=k * np.eye(2)))
    assert not d.non_marginal and not d.passive_force_closure
    # unbalanced preloads are no equilibrium
    g = PassiveGrasp.create([[r, 0], [-r, 0]], [[-1, 0], [1, 0]], mu, [[-1.0, 0], [2.0, 0]],
                            stiffness=k * np.eye(2))
    d = decide(g)
    assert not d.equilibrium and d.residual == pytest.approx(1.0)
    with pytest.raises(InvalidInputError, match="not in equilibrium.*fx 1"):
        passive_sets(g)


def test_the_seeds_figure_3_contact_types():
    # (a) two fixed-force contacts on opposite sides cannot resist a sideways force: not stable
    d = decide(_squeeze(0.0, 1.0, 1.0, kinds="fixed"))
    assert d.equilibrium and d.non_marginal and not d.stable
    assert np.linalg.eigvalsh(d.hessian).min() <= 0
    # (b) compliant only along the normal (horizontal): no stiffness sideways, not stable
    Kx = np.diag([1.0, 0.0])
    g = PassiveGrasp.create([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], 0.3, [[-0.1, 0], [0.1, 0]], stiffness=Kx)
    assert not decide(g).stable
    # a frictionless rigid contact adds stiffness only along its normal (the Hertz law's slope
    # 3/2 c delta0^(1/2) = 3/2 c^(2/3) f0^(1/3)); opposite one compliant finger, rotating about that finger is
    # resisted by nothing but the (destabilising) geometric term: never stable
    c, f0 = 8.0, 0.5
    g = PassiveGrasp.create([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], [0.3, 0.0], [[-f0, 0], [f0, 0]],
                            kinds=["compliant", "rigid"], stiffness=[2 * np.eye(2), np.zeros((2, 2))],
                            hertz=[0, c])
    H = g.hessian(np.zeros(3))
    assert H[0, 0] == pytest.approx(2 + 1.5 * c ** (2 / 3) * f0 ** (1 / 3))
    assert H[1, 1] == pytest.approx(2.0)
    about_finger = np.array([0.0, 1.0, -1.0])  # rotation about (1, 0)
    assert about_finger @ H @ about_finger == pytest.approx(-2 * f0 * 1.0)
    assert not decide(g).stable
    # two stiff compliant fingers against one rigid contact: stable (about (1, 0): 10 x 0.5 > 2 f0 x 2)
    g = PassiveGrasp.create([[1, 0.5], [1, -0.5], [-1, 0]], [[-1, 0], [-1, 0], [1, 0]], [0.3, 0.3, 0.0],
                            [[-f0, 0], [-f0, 0], [2 * f0, 0]], kinds=["compliant", "compliant", "rigid"],
                            stiffness=[10 * np.eye(2), 10 * np.eye(2), np.zeros((2, 2))], hertz=[0, 0, c])
    assert decide(g).passive_force_closure


def test_the_seeds_ellipse_examples():
    # ellipse with axes 4 and 2, mu 0.3, K = I. Two fingers at the ends of the major axis, preloads 50.
    seed2 = decide(_squeeze(1.0, 2.0, 50.0))
    assert seed2.equilibrium and seed2.non_marginal and not seed2.stable  # d2U/dtheta2 = 8 - 200 < 0
    assert seed2.hessian[2, 2] == pytest.approx(2 * 1 * 4 - 2 * 50 * 2)
    assert seed2.preload_limit == pytest.approx(2 / 50) and seed2.stiffness_limit == pytest.approx(25)
    for k, P in ((1.0, 1.0), (30.0, 50.0)):  # below k r = 2, or a stiffness above P / r = 25
        assert decide(_squeeze(k, 2.0, P)).passive_force_closure
    # three fingers, preloads 25/25/50 (parallel, so they balance): unstable at K = I, stable at 30 I
    spec = _three_finger_spec(1.0)
    d = decide(parse_spec(spec).grasp)
    assert d.equilibrium and d.non_marginal and not d.stable
    assert d.stiffness_limit > 1
    spec = _three_finger_spec(30.0)
    assert decide(parse_spec(spec).grasp).passive_force_closure


def _three_finger_spec(k):
    y = float(np.sqrt(1 - 0.8**2 / 4))
    c = [{"point": [0.8, y], "mu": 0.3, "stiffness": k, "preload": [0, -25]},
         {"point": [-0.8, y], "mu": 0.3, "stiffness": k, "preload": [0, -25]},
         {"point": [0, -1], "mu": 0.3, "stiffness": k, "preload": [0, 50]}]
    return {"dimension": 2, "object": "ellipse:2,1", "contacts": c}


@given(st.integers(0, 2**31 - 1), st.floats(0.2, 5.0), st.floats(-3, 3))
@settings(max_examples=40)
def test_stability_is_invariant_under_rigid_motion_and_scaling(seed, scale, angle):
    rng = np.random.default_rng(seed)
    # a balanced three-finger grasp: two preloads random, the third balances the force; a random torque
    # is balanced by moving the third contact along its force's line
    p = rng.normal(size=(3, 2))
    F = rng.normal(size=(3, 2))
    F[2] = -F[0] - F[1]
    tau = sum(p[i, 0] * F[i, 1] - p[i, 1] * F[i, 0] for i in range(3))
    f2 = F[2]
    p[2] += tau / (f2 @ f2) * np.array([-f2[1], f2[0]])
    n = _unit(F)
    A = rng.normal(size=(3, 2, 2))
    K = np.einsum("kij,klj->kil", A, A) + 0.1 * np.eye(2)
    g = PassiveGrasp.create(p, n, 0.5, F, stiffness=K)
    d = decide(g)
    assert d.equilibrium
    R = rotation(angle)
    t = rng.normal(size=2)
    moved = PassiveGrasp.create(scale * p @ R.T + t, n @ R.T, 0.5, scale * F @ R.T,
                                stiffness=np.einsum("ij,kjl,ml->kim", R, K, R))
    dm = decide(moved)
    assert dm.equilibrium
    # (stability at an equilibrium is a property of the critical point, not of the coordinates)
    lo = d.hessian_eigenvalues.min() / np.abs(d.hessian_eigenvalues).max()
    if abs(lo) > 1e-6:
        assert dm.stable == d.stable
    if np.isfinite(d.preload_limit) and t @ t == 0:
        assert dm.preload_limit == pytest.approx(d.preload_limit, rel=1e-6)


def test_sets_of_a_squeeze_against_monte_carlo_and_a_closed_form_slice():
    g = _squeeze(1.0, 1.0, 0.5, mu=0.3)
    S = passive_sets(g, resolution=32)
    assert not S.truncated
    # Monte Carlo in the sampled box (an independent estimate of the component's volume; here FQ ∩ P is
    # connected so the whole intersection counts)
    rng = np.random.default_rng(0)
    Q = S.lo + rng.random((200000, 3)) * (S.hi - S.lo)
    fe, sb = g.classify(Q)
    mc = (fe & sb).mean() * np.prod(S.hi - S.lo)
    assert S.volume == pytest.approx(mc, rel=0.03)
    assert S.volume_bounds[0] <= mc <= S.volume_bounds[1]
    # the theta = 0 slice is |k dy| <= mu (P - k |dx|): a rhombus through (+-P/k, 0) and (0, +-mu P/k)
    for q in ([0.45, 0, 0], [-0.45, 0, 0], [0, 0.135, 0], [0, -0.135, 0], [0.25, 0.07, 0]):
        assert g.classify(np.array(q)) == (True, True)
    for q in ([0.52, 0, 0], [0, 0.155, 0], [0.25, 0.08, 0]):
        assert not g.classify(np.array(q))[0]
    # boundary points are on the boundary: the predicate changes within a tiny step along the grid edge
    for q in S.boundary_q[:: max(1, len(S.boundary_q) // 50)]:
        inside = np.all(g.cone_margins(q) > -1e-6) and g.classify(q)[1]
        assert inside
    assert 0 < S.wrench_margin and 0 < S.config_margin


def test_wrench_set_volume_and_margin_against_sampling():
    g = _squeeze(1.0, 1.0, 0.5, mu=0.5)
    S = passive_sets(g, resolution=28)
    rng = np.random.default_rng(1)
    W = S.wrench_lo + rng.random((600, 3)) * (S.wrench_hi - S.wrench_lo)
    hit = np.array([S.contains(w)[0] for w in W])
    mc = hit.mean() * np.prod(S.wrench_hi - S.wrench_lo)
    se = np.sqrt(hit.mean() * (1 - hit.mean()) / len(W)) * np.prod(S.wrench_hi - S.wrench_lo)
    assert abs(S.wrench_volume - mc) < 3 * se + 0.03 * mc
    # every wrench smaller than the margin is in the set (and reachable along its ray)
    for _ in range(20):
        u = _unit(rng.normal(size=3)) * 0.9 * S.wrench_margin
        u[2] *= g.scale
        assert S.contains(u)[0] and S.reachable(u)[0]
    # contains() returns a configuration whose wrench is the target
    ok, q = S.contains(W[np.flatnonzero(hit)[0]])
    np.testing.assert_allclose(g.wrench(q), W[np.flatnonzero(hit)[0]], atol=1e-7)


def test_volume_grows_with_friction():
    vols = [passive_sets(_squeeze(1.0, 1.0, 0.5, mu=mu), resolution=24).volume for mu in (0.2, 0.4, 0.8)]
    assert vols[0] < vols[1] < vols[2]


@pytest.mark.slow
def test_dynamic_check_agrees_on_the_fixed_seed_examples():
    spec = parse_spec(_three_finger_spec(30.0))
    S = passive_sets(spec.grasp, resolution=24)
    c = dynamic_check(S, samples=12, mass=spec.mass, inertia=spec.inertia, seed=2)
    assert c.n_inside == 6 and c.n_outside == 6
    assert c.agreement >= 0.95
    assert c.max_q_error < 1e-4
    # a suddenly applied wrench below the margin is held too
    sim = simulate(spec.grasp, -0.5 * S.boundary_w[np.argmin(np.linalg.norm(S.boundary_w, axis=1))],
                   mass=spec.mass, inertia=spec.inertia, load="step")
    assert sim.outcome == "held" and sim.residual < 1e-5
    # and twice the largest boundary wrench is not
    far = 2.0 * S.boundary_w[np.argmax(np.linalg.norm(S.boundary_w, axis=1))]
    out = simulate(spec.grasp, -far, mass=spec.mass, inertia=spec.inertia).outcome
    assert out in ("slipped", "separated")


def test_3d_sets_and_dynamics_on_a_three_finger_sphere_grasp():
    # three fingers 120 degrees apart on the equator of a unit sphere, squeezing with preload 1, K = 5 I
    ang = np.arange(3) * 2 * np.pi / 3
    p = np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], 1)
    g = PassiveGrasp.create(p, -p, 0.5, -p, stiffness=5 * np.eye(3))
    d = decide(g)
    assert d.passive_force_closure
    S = passive_sets(g, resolution=7, refine=1)
    assert S.volume > 0 and S.wrench_volume > 0 and S.wrench_margin > 0
    w = 0.5 * S.wrench_margin * _unit(np.array([1.0, -0.5, 0.3, 0, 0, 0]))
    assert S.reachable(w)[0]
    sim = simulate(g, -w, mass=4.19, inertia=1.68)
    assert sim.outcome == "held"
    np.testing.assert_allclose(g.wrench(sim.q), w, atol=1e-5 * np.abs(g.preload).max())
    far = 3 * S.boundary_w[np.argmax(np.linalg.norm(S.boundary_w[:, :3], axis=1))]
    assert simulate(g, -far, mass=4.19, inertia=1.68).outcome in ("slipped", "separated")


def test_spec_parsing_and_contacts_off_the_object():
    spec = parse_spec(_three_finger_spec(30.0))
    n = spec.grasp.normals
    # normals filled in from the ellipse x^2/4 + y^2 = 1: inward gradient direction
    x, y = 0.8, np.sqrt(1 - 0.16)
    np.testing.assert_allclose(n[0], -_unit(np.array([x / 4, y])), atol=1e-9)
    m, J, c = mass_properties(spec.object)
    assert m == pytest.approx(2 * np.pi, rel=1e-5)  # pi a b
    assert J == pytest.approx(np.pi * 2 * 1 * (4 + 1) / 4, rel=1e-5)  # pi a b (a^2 + b^2) / 4
    bad = _three_finger_spec(30.0)
    bad["contacts"][1]["point"] = [-0.8, 0.95]
    with pytest.raises(InvalidInputError, match="contact 1: the point .* is off the object"):
        parse_spec(bad)
    bad = _three_finger_spec(30.0)
    bad["contacts"][2]["normal"] = [0.6, 0.8]
    with pytest.raises(InvalidInputError, match="contact 2: the normal .* is not the object's inward normal"):
        parse_spec(bad)
    bad = _three_finger_spec(30.0)
    bad["contacts"][0]["stiffness"] = [[30, 1], [0, 30]]
    with pytest.raises(InvalidInputError, match="contact 0: the stiffness matrix is not symmetric"):
        parse_spec(bad)
    bad = _three_finger_spec(30.0)
    del bad["contacts"][0]["mu"]
    with pytest.raises(InvalidInputError, match="contact 0: 'mu' is required"):
        parse_spec(bad)
    # polygon corners need an explicit normal, and it must lie in the corner's normal cone
    sq = {"dimension": 2, "object": "rectangle:2,2", "contacts": [
        {"point": [1, 1], "mu": 0.3, "stiffness": 1, "preload": [-1, -1]}]}
    with pytest.raises(InvalidInputError, match="contact 0 is at a corner"):
        parse_spec(sq)
    sq["contacts"][0]["normal"] = [-0.6, -0.8]
    assert parse_spec(sq).grasp.normals[0] == pytest.approx([-0.6, -0.8])
    json.dumps(decide(spec.grasp).to_dict())


def test_cli_passive(tmp_path, capsys):
    from pathlib import Path

    from polydactyl.cli import main

    ex = Path(__file__).resolve().parents[1] / "examples" / "passive"
    assert main(["passive", str(ex / "three_fingers_stiff.json"), "--json", "--resolution", "16",
                 "--plot", str(tmp_path / "sets.png")]) == 0
    doc = json.loads(capsys.readouterr().out)
    for key in ("equilibrium", "stable", "passive_force_closure", "hessian", "hessian_eigenvalues", "sets"):
        assert key in doc
    assert doc["passive_force_closure"] and doc["sets"]["fq_and_p"]["volume"] > 0
    assert (tmp_path / "sets.png").stat().st_size > 10000
    assert main(["passive", str(ex / "seed_two_fingers.json"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert not doc["stable"] and doc["sets"] == {"empty": True, "reason": "q = 0 is unstable"}
    assert doc["hessian"][2][2] == pytest.approx(8 - 200)
    bad = tmp_path / "bad.json"
    spec = _three_finger_spec(30.0)
    spec["contacts"][0]["preload"] = [0, -20]
    bad.write_text(json.dumps(spec))
    assert main(["passive", str(bad), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert not doc["equilibrium"] and doc["sets"]["reason"] == "the preloads are not in equilibrium"
    spec["contacts"][0]["point"] = [3, 3]
    bad.write_text(json.dumps(spec))
    assert main(["passive", str(bad)]) == 2
    assert "contact 0: the point [3.0, 3.0] is off the object" in capsys.readouterr().err


def test_spec_contacts_on_a_mesh_face_edge_and_corner():
    d = {"dimension": 3, "object": "box:2,2,2", "contacts": [
        {"point": [1, 0, 0], "mu": 0.5, "stiffness": 5, "preload": [-1, 0, 0]},  # on a triangles' diagonal
        {"point": [-1, 0.2, 0.1], "mu": 0.5, "stiffness": 5, "preload": [1, 0, 0]},
        {"point": [1, 1, 0], "normal": [-0.6, -0.8, 0], "mu": 0.5, "stiffness": 5, "preload": [0, 0, 0]}]}
    g = parse_spec(d).grasp
    np.testing.assert_allclose(g.normals[:2], [[-1, 0, 0], [1, 0, 0]], atol=1e-12)
    d["contacts"][2].pop("normal")  # an edge of the box needs an explicit normal
    with pytest.raises(InvalidInputError, match="contact 2 is at a corner"):
        parse_spec(d)
    d["contacts"][2]["normal"] = [0.6, -0.8, 0]  # outside the edge's normal cone
    with pytest.raises(InvalidInputError, match="contact 2: the normal .* is not the object's inward normal"):
        parse_spec(d)
    d["contacts"][2]["normal"] = [-0.6, -0.8, 0]
    d["contacts"][0]["point"] = [1.1, 0, 0]
    with pytest.raises(InvalidInputError, match="contact 0: the point .* is off the object"):
        parse_spec(d)
