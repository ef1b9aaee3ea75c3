"""Robustness labels: robust epsilon under perturbations and certified tolerances, checked independently."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import polydactyl as pd
from polydactyl.errors import InvalidInputError

NONE = pd.Perturbation(0.0, 0.0, 0.0, 0.0, 0.0)


@pytest.fixture(scope="module")
def box_grasps():
    box = pd.load("box:2,1,0.5")
    pl = pd.plan(box, 3, 0.5, top=3, seed=0, evaluations=1500)
    P = np.stack([g.points for g in pl.grasps])
    N = np.stack([g.normals for g in pl.grasps])
    return box, P, N


@pytest.fixture(scope="module")
def rectangle_grasp():
    rect = pd.Polygon(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]))
    g = pd.plan(rect, 3, 0.5, top=1, seed=0, evaluations=1500).best
    return rect, g.points, g.normals


def _on_mesh(mesh, Q):
    import trimesh

    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    _, dist, _ = trimesh.proximity.closest_point(tm, Q.reshape(-1, 3))
    return dist


def test_no_perturbation_gives_the_nominal_epsilon(box_grasps):
    box, P, N = box_grasps
    r = pd.robust_epsilon(box, P, N, 0.5, samples=8, perturbation=NONE)
    nominal = pd.epsilon(P, N, 0.5, torque_reference=box.centroid, torque_scale=box.largest_radius).value
    assert np.allclose(r.values, np.asarray(nominal)[:, None], rtol=1e-9, atol=1e-12)
    assert np.allclose(r.nominal, nominal)
    assert np.all(r.closure_probability == 1.0) and np.all(r.lost_contact == 0.0)


def test_draws_are_contacts_on_the_surface_and_on_the_finger_lines(box_grasps):
    box, P, N = box_grasps
    d = pd.perturb(box, P, N, 0.5, samples=30, seed=3)
    Q = d.points[d.hit]
    assert len(Q) > 0.9 * d.hit.size
    assert _on_mesh(box, Q).max() < 1e-9  # on the surface (trimesh's closest point, not our ray cast)
    # each normal is the inward normal of the face the contact lies on: the box's faces are axis-aligned
    M = d.normals[d.hit]
    assert np.allclose(np.abs(M).max(axis=1), 1.0)
    assert np.all(d.mu >= 0) and d.mu.std() > 0
    # with no rotation and no placement error, a finger only slides along its own line
    t = pd.Perturbation(translation=0.05, rotation=0.0, placement=0.0, friction=0.0, com=0.0)
    dt = pd.perturb(box, P, N, 0.5, perturbation=t, samples=20, seed=1)
    for g in range(len(P)):
        off = dt.points[g] - P[g][None]
        along = np.einsum("ski,ki->sk", off, N[g])
        perp = off - along[..., None] * N[g][None]
        ok = dt.hit[g]
        # on a face the line meets it again: the contact moves by the translation's part along the normal
        assert np.all(np.linalg.norm(perp[ok], axis=-1) < 0.2)


def test_each_draw_is_the_epsilon_of_its_perturbed_grasp(box_grasps):
    """The robust values are plain epsilons of the drawn grasps (an independent call per draw, Qhull)."""
    box, P, N = box_grasps
    r = pd.robust_epsilon(box, P[:1], N[:1], 0.5, samples=12, seed=5)
    d = pd.perturb(box, P[:1], N[:1], 0.5, samples=12, seed=5)
    for s in range(12):
        if not d.valid[0, s]:
            assert r.values[0, s] == 0.0
            continue
        ref = box.centroid + d.com_shift[0, s]
        e = pd.epsilon(d.points[0, s], d.normals[0, s], d.mu[0, s], torque_reference=ref,
                       torque_scale=box.largest_radius, method="qhull").value
        assert r.values[0, s] == pytest.approx(e, rel=1e-7, abs=1e-10)


def test_seed_reproduces_and_batches_match_single_grasps(box_grasps):
    box, P, N = box_grasps
    a = pd.robust_epsilon(box, P, N, 0.5, samples=20, seed=11)
    b = pd.robust_epsilon(box, P, N, 0.5, samples=20, seed=11)
    assert np.array_equal(a.values, b.values)
    c = pd.robust_epsilon(box, P, N, 0.5, samples=20, seed=12)
    assert not np.array_equal(a.values, c.values)
    assert a.to_dict()["quantiles"].keys() == {"q05", "q25", "q50"}
    assert np.all(np.asarray(a.quantiles[0.05]) <= np.asarray(a.quantiles[0.5]) + 1e-15)


def test_larger_perturbations_lose_more_contacts(rectangle_grasp):
    rect, P, N = rectangle_grasp
    small = pd.robust_epsilon(rect, P, N, 0.5, samples=400, perturbation=pd.Perturbation(placement=0.01))
    large = pd.robust_epsilon(rect, P, N, 0.5, samples=400, perturbation=pd.Perturbation(placement=0.4))
    assert large.lost_contact > small.lost_contact
    assert large.mean < small.mean


@settings(max_examples=8, deadline=None)
@given(shift=st.lists(st.floats(-5, 5), min_size=3, max_size=3), scale=st.floats(0.2, 5.0))
def test_invariant_under_translation_and_scaling(shift, scale):
    """Relative perturbations: moving and scaling object and grasp together changes no draw's epsilon."""
    box = pd.load("box:2,1,0.5")
    g = pd.plan(box, 3, 0.5, top=1, seed=0, evaluations=600).best
    base = pd.robust_epsilon(box, g.points, g.normals, 0.5, samples=16, seed=2)
    v = np.asarray(shift)
    moved = pd.Mesh(box.vertices * scale + v, box.faces)
    r = pd.robust_epsilon(moved, g.points * scale + v, g.normals, 0.5, samples=16, seed=2)
    assert np.allclose(r.values, base.values, rtol=1e-6, atol=1e-9)


def test_mu_min_brackets_the_closure_threshold(box_grasps):
    box, P, N = box_grasps
    kw = {"torque_reference": box.centroid, "torque_scale": box.largest_radius, "cone": "pyramid:8"}
    for g in range(len(P)):
        t = pd.certified_tolerances(box, P[g], N[g], 0.5)
        assert bool(pd.force_closure(P[g], N[g], t.mu_min, **kw).closure)
        lower = t.mu_min - t.mu_precision
        if lower > 0:
            assert not bool(pd.force_closure(P[g], N[g], lower, **kw).closure)
        # monotone in mu: closure everywhere above
        for m in np.linspace(t.mu_min, 0.5, 7):
            assert bool(pd.force_closure(P[g], N[g], m, **kw).closure)


def test_frictionless_closure_has_mu_min_zero():
    box = pd.load("box:2,1,0.5")
    g = pd.grip(box, "closure")
    t = pd.certified_tolerances(box, g.points, g.normals, 0.0)
    assert t.mu_min == 0.0
    assert t.contact_radius is not None and np.all(t.contact_radius >= 0)


def test_com_radius_keeps_the_share_of_epsilon(box_grasps):
    """Sound: every centre of mass within the radius keeps `keep` of epsilon (sampled directions)."""
    box, P, N = box_grasps
    rng = np.random.default_rng(0)
    rho = box.largest_radius
    for g in range(len(P)):
        t = pd.certified_tolerances(box, P[g], N[g], 0.5, keep=0.5)
        assert 0 < t.com_radius < np.inf
        u = rng.normal(size=(200, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        refs = box.centroid + 0.999 * t.com_radius * u
        e = pd.epsilon(np.repeat(P[g][None], 200, 0), np.repeat(N[g][None], 200, 0), 0.5,
                       torque_reference=refs, torque_scale=rho).value
        assert np.min(e) >= 0.5 * t.epsilon * (1 - 1e-6)


def test_com_radius_is_tight_in_the_plane(rectangle_grasp):
    """In 2D the worst shift is found by a fine sweep of directions: just beyond the radius epsilon drops."""
    rect, P, N = rectangle_grasp
    t = pd.certified_tolerances(rect, P, N, 0.5, keep=0.5)
    a = np.linspace(0, 2 * np.pi, 3601)
    u = np.stack([np.cos(a), np.sin(a)], 1)
    kw = {"torque_scale": rect.largest_radius}
    n = len(a)
    inside = pd.epsilon(np.repeat(P[None], n, 0), np.repeat(N[None], n, 0), 0.5,
                        torque_reference=rect.centroid + 0.999 * t.com_radius * u, **kw).value
    beyond = pd.epsilon(np.repeat(P[None], n, 0), np.repeat(N[None], n, 0), 0.5,
                        torque_reference=rect.centroid + 1.01 * t.com_radius * u, **kw).value
    assert np.min(inside) >= 0.5 * t.epsilon * (1 - 1e-6)
    assert np.min(beyond) < 0.5 * t.epsilon


def test_contact_radius_is_certified_on_the_faces(box_grasps):
    """Contacts moved anywhere within their radii (staying on their faces) keep `keep` of epsilon."""
    box, P, N = box_grasps
    rng = np.random.default_rng(1)
    half = np.array([1.0, 0.5, 0.25])
    for g in range(len(P)):
        t = pd.certified_tolerances(box, P[g], N[g], 0.5, keep=0.25)
        assert t.contact_radius is not None and np.all(t.contact_radius > 0)
        moved = []
        for _ in range(300):
            Q = P[g].copy()
            for i in range(3):
                u = rng.normal(size=3)
                u -= (u @ N[g, i]) * N[g, i]
                u /= np.linalg.norm(u)
                Q[i] = P[g, i] + rng.uniform(0, 0.999) * t.contact_radius[i] * u
            if np.all(np.abs(Q) <= half + 1e-12):  # still on the box (on the contact's own face)
                moved.append(Q)
        moved = np.array(moved)
        assert len(moved) > 50
        e = pd.epsilon(moved, np.repeat(N[g][None], len(moved), 0), 0.5, torque_reference=box.centroid,
                       torque_scale=box.largest_radius).value
        assert np.min(e) >= 0.25 * t.epsilon * (1 - 1e-6)


def test_contact_radius_in_2d_reaches_the_region_boundary(rectangle_grasp):
    rect, P, N = rectangle_grasp
    t = pd.certified_tolerances(rect, P, N, 0.5, keep=0.25)
    reg = pd.icr(rect, (P, N), 0.5, keep=0.25, finger_radius=0.0)
    for i, r in enumerate(reg.regions):
        ends = np.concatenate(r.pieces)
        # the radius is the distance to one of the region's ends, and no end is closer
        dist = np.linalg.norm(ends - P[i], axis=1)
        assert t.contact_radius[i] <= dist.max() + 1e-12
        assert t.contact_radius[i] > 0


def test_soft_grasps_have_no_contact_radius_and_bad_input_is_refused():
    box = pd.load("box:2,1,0.5")
    P = np.array([[0.0, 0.0, 0.25], [0.0, 0.0, -0.25]])
    N = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]])
    t = pd.certified_tolerances(box, P, N, 0.5, model="soft", torsion=0.1)
    assert t.contact_radius is None and t.mu_min > 0 and t.com_radius > 0
    r = pd.robust_epsilon(box, P, N, 0.5, model="soft", torsion=0.1, samples=20)
    assert r.nominal > 0 and r.mean > 0
    with pytest.raises(InvalidInputError, match="polygon or a mesh"):
        pd.robust_epsilon(pd.load("sphere:1"), P, N)
    with pytest.raises(InvalidInputError, match="samples"):
        pd.robust_epsilon(box, P, N, samples=0)
    with pytest.raises(InvalidInputError, match="translation"):
        pd.Perturbation(translation=-1.0)
    with pytest.raises(InvalidInputError, match="keep"):
        pd.certified_tolerances(box, P, N, keep=1.0)


def test_quality_robust_on_the_command_line(tmp_path, capsys):
    """``quality --robust`` reports what the library computes for the same grasp and seed."""
    import json

    from polydactyl.cli import main

    box = pd.load("box:2,1,0.5")
    g = pd.plan(box, 3, 0.5, top=1, seed=0, evaluations=600).best
    f = tmp_path / "g.json"
    f.write_text(json.dumps(g.to_dict("box:2,1,0.5", 0.5)))
    assert main(["quality", str(f), "--object", "box:2,1,0.5", "--robust", "--samples", "30", "--seed", "4",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    r = pd.robust_epsilon(box, g.points, g.normals, 0.5, samples=30, seed=4)
    t = pd.certified_tolerances(box, g.points, g.normals, 0.5)
    assert out["robust"]["mean"] == pytest.approx(r.mean, rel=1e-9)
    assert out["tolerances"]["mu_min"] == pytest.approx(t.mu_min)
    assert np.allclose(out["tolerances"]["contact_radius"], t.contact_radius)
    assert main(["quality", str(f), "--robust"]) == 2
    assert "--object" in capsys.readouterr().err
    assert main(["quality", str(f), "--object", "box:2,1,0.5", "--robust", "--samples", "10"]) == 0
    text = capsys.readouterr().out
    assert "robust epsilon" in text and "contact radii" in text and "smallest mu" in text
