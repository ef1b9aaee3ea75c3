import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import polydactyl as pd
from conftest import random_rotation
from polydactyl.errors import InvalidInputError
from polydactyl.objects import Mesh, load
from polydactyl.regions import (
    force_closure_regions,
    prop2,
    prop3,
    prop4,
    prop5,
    prop6,
    prop7,
    prop8,
    region_box,
    theta_positively_span,
)


def _cases(k, count, seed, spread=0.6, mu_range=(0.05, 0.6)):
    """Contacts on random ellipsoids, normals inward with random tilts: both closure and non-closure."""
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(count, k, 3))
    p /= np.linalg.norm(p, axis=-1, keepdims=True)
    p *= rng.uniform(0.5, 2.0, size=(count, 1, 3))
    n = -p / np.linalg.norm(p, axis=-1, keepdims=True)
    n = n + rng.normal(size=n.shape) * rng.uniform(0, spread, size=(count, 1, 1))
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return p, n, rng.uniform(*mu_range, size=count)


def _closure(p, n, mu):
    return np.array([pd.force_closure(p[i], n[i], mu[i]).closure for i in range(len(p))])


@pytest.mark.slow
@pytest.mark.parametrize("prop,k,kind", [(prop2, 3, "necessary"), (prop3, 3, "sufficient"),
                                         (prop5, 4, "necessary"), (prop6, 4, "sufficient")])
def test_conditions_against_the_exact_closure_decision(prop, k, kind):
    p, n, mu = _cases(k, 800, seed=k)
    fc = _closure(p, n, mu)
    holds = np.array([prop(p[i], n[i], mu[i]).holds for i in range(len(p))])
    assert 50 < fc.sum() < len(p) - 50  # both outcomes present
    if kind == "necessary":
        assert not np.any(fc & ~holds)  # never fails on a closure grasp
        assert np.any(holds & ~fc)  # and is not sufficient
    else:
        assert not np.any(holds & ~fc)  # never holds on a non-closure grasp
        assert holds.sum() > 0.5 * fc.sum()


def _tetra_like(count, seed, jitter):
    """Contacts near the face centres of a regular tetrahedron (normals theta-positively spanning)."""
    rng = np.random.default_rng(seed)
    V = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float)
    faces = [(1, 2, 3), (0, 2, 3), (0, 1, 3), (0, 1, 2)]
    c = np.array([V[list(f)].mean(0) for f in faces])
    n0 = -c / np.linalg.norm(c, axis=1, keepdims=True)
    out_p, out_n = [], []
    for _ in range(count):
        R = random_rotation(rng, 3)
        p = (c + rng.normal(size=(4, 3)) * jitter) @ R.T
        n = (n0 + rng.normal(size=(4, 3)) * 0.05) @ R.T
        out_p.append(p)
        out_n.append(n / np.linalg.norm(n, axis=1, keepdims=True))
    return np.array(out_p), np.array(out_n), rng.uniform(0.02, 0.2, size=count)


def test_prop7_linear_sufficient_against_closure():
    p, n, mu = _tetra_like(500, 1, jitter=0.05)
    fc = _closure(p, n, mu)
    holds = np.array([prop7(p[i], n[i], mu[i]).holds for i in range(len(p))])
    assert holds.sum() > 30 and not np.any(holds & ~fc)
    # it is stronger than prop6 (sufficient): whenever 7 holds, 6 holds
    for i in np.flatnonzero(holds)[:50]:
        assert prop6(p[i], n[i], mu[i]).holds


def test_prop4_linear_sufficient_against_closure():
    # three contacts with normals nearly in their plane (the condition's setting), pointing inward
    rng = np.random.default_rng(4)
    hold = total = 0
    for _ in range(400):
        ang = np.arange(3) * 2 * np.pi / 3 + rng.normal(size=3) * 0.4
        x = np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], 1) * rng.uniform(0.5, 1.5, (3, 1))
        n = -x / np.linalg.norm(x, axis=1, keepdims=True) + rng.normal(size=(3, 3)) * [0.08, 0.08, 0.02]
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        R = random_rotation(rng, 3)
        mu = rng.uniform(0.3, 1.0)
        c = prop4(x @ R.T, n @ R.T, mu)
        fc = pd.force_closure(x @ R.T, n @ R.T, mu).closure
        assert not (c.holds and not fc)
        hold += c.holds
        total += fc
    assert hold > 20


def test_prop8_with_gravity_as_a_fourth_finger():
    rng = np.random.default_rng(8)
    held = 0
    for _ in range(400):
        # fingers above a focus on the weight's half-line, pushing roughly at it
        ang = np.arange(3) * 2 * np.pi / 3 + rng.normal(size=3) * 0.3
        x = np.stack([np.cos(ang), np.sin(ang), rng.uniform(0.3, 1.2, 3)], 1)
        f = np.array([0, 0, rng.uniform(0.0, 0.4)])
        n = (f - x) / np.linalg.norm(f - x, axis=1, keepdims=True) + rng.normal(size=(3, 3)) * 0.03
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        c, g = np.zeros(3), np.array([0, 0, 1.0])
        mu = rng.uniform(0.05, 0.3)
        cond = prop8(x, n, mu, c, g)
        # closure with gravity: a frictionless "contact" at the centre of mass pushing along the weight
        fc = pd.force_closure(np.vstack([x, c]), np.vstack([n, g]), [mu, mu, mu, 0.0]).closure
        assert not (cond.holds and not fc)
        held += cond.holds
    assert held > 20


@given(st.integers(0, 2**31 - 1))
@settings(max_examples=25, deadline=None)
def test_theta_positive_spanning_is_rotation_invariant_and_monotone(seed):
    rng = np.random.default_rng(seed)
    U = rng.normal(size=(4, 3))
    U /= np.linalg.norm(U, axis=1, keepdims=True)
    R = random_rotation(rng, 3)
    for th in (0.02, 0.1, 0.2):
        assert theta_positively_span(U, th) == theta_positively_span(U @ R.T, th)
    # a smaller theta is easier: spanning at theta implies spanning at any smaller theta
    if theta_positively_span(U, 0.2):
        assert theta_positively_span(U, 0.1) and theta_positively_span(U, 0.02)


def test_regular_tetrahedron_normals_span_for_small_theta_only():
    V = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float)
    U = -V / np.linalg.norm(V, axis=1, keepdims=True)
    assert theta_positively_span(U, math.atan(0.1))
    assert not theta_positively_span(U, math.atan(1.0))
    assert not theta_positively_span(np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0.0]]), 0.01)


def test_regions_on_the_icosahedron_are_force_closure_everywhere():
    res = force_closure_regions("icosahedron:1", mu=0.2, top=3)
    assert res.stats["quadruples"] == 4845 and res.results
    assert res.stats["spanning"] < res.stats["quadruples"]
    mesh = load("icosahedron:1")
    for reg in res.results:
        G = reg.sample(1000, seed=1)
        fc = pd.force_closure(G, np.broadcast_to(reg.normals, G.shape), 0.2)
        assert np.all(fc.closure)
        # the patches lie on their facets
        for j, f in enumerate(reg.facets):
            F = mesh.facets[f]
            d = (reg.patches[j] - F.origin) @ F.normal
            assert np.abs(d).max() < 1e-9
        assert reg.min_side == pytest.approx(reg.box_sides.min())
    # a focus per box vertex is at least as large as one common focus
    q = res.results[0].facets
    assert region_box(mesh, q, 0.2, method="vertices").min_side >= \
        region_box(mesh, q, 0.2, method="focus").min_side * (1 - 1e-9)


def test_region_search_honest_empties_and_bad_input():
    assert not force_closure_regions("box:2,1.5,1", mu=0.2).results  # no 4 box normals span R^3
    r = force_closure_regions("icosahedron:1", mu=0.0)
    assert not r.results and "mu = 0" in r.reason
    r = force_closure_regions("icosahedron:1", fingers=3, mu=0.3)
    assert not r.results and "Proposition 4" in r.reason
    with pytest.raises(InvalidInputError, match="polyhedral mesh"):
        force_closure_regions("ellipse:2,1")
    # an L-shaped prism: its top and bottom facets are not convex
    L = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], float)
    V = np.vstack([np.c_[L, np.zeros(6)], np.c_[L, np.ones(6)]])
    tri = [(3, 0, 1), (3, 1, 2), (3, 4, 5), (3, 5, 0)]
    faces = [(a, c, b) for a, b, c in tri] + [(a + 6, b + 6, c + 6) for a, b, c in tri]
    for i in range(6):
        j = (i + 1) % 6
        faces += [(i, j, j + 6), (i, j + 6, i + 6)]
    m = Mesh.create(V, faces, repair=True)
    top = next(i for i, f in enumerate(m.facets) if abs(f.normal[2]) > 0.9)
    others = tuple(i for i in range(len(m.facets)) if i != top)
    with pytest.raises(InvalidInputError, match=f"facet {top} is not convex"):
        region_box(m, (top, *others[:3]), 0.05)
    with pytest.raises(InvalidInputError, match="is not convex .* split it"):
        force_closure_regions(m, mu=0.1)


def test_cli_regions(tmp_path, capsys):
    from polydactyl.cli import main

    assert main(["regions", "icosahedron:1", "--mu", "0.2", "--top", "2", "--json",
                 "--plot", str(tmp_path / "r.png")]) == 0
    d = json.loads(capsys.readouterr().out)
    r = d["results"][0]
    assert set(r) >= {"facets", "patches", "normals", "box_sides", "grasp"}
    assert np.array(r["patches"]).shape == (4, 4, 3) and len(r["box_sides"]) == 8
    g = r["grasp"]["contacts"]
    assert pd.force_closure([c["point"] for c in g], [c["normal"] for c in g], 0.2).closure
    assert (tmp_path / "r.png").stat().st_size > 5000


def test_cli_regions_projection(capsys):
    from polydactyl.cli import main

    assert main(["regions", "tetrahedron:1", "--mu", "0.2", "--pyramid", "4", "--projection", "--json"]) == 0
    out = capsys.readouterr()
    assert "projecting the region" in out.err
    r = json.loads(out.out)["results"][0]
    p = r["projection"]
    A, b, V = np.array(p["A"]), np.array(p["b"]), np.array(p["vertices"])
    assert p["coordinates"][0] == "u1" and A.shape[1] == 8 and V.shape[1] == 8
    assert np.all(A @ V.T <= b[:, None] + 1e-9)
    # the representative grasp's contact parameters are inside the whole region
    mesh = load("tetrahedron:1")
    uv = np.concatenate([mesh.facets[f].to_uv(c["point"]) for f, c in zip(r["facets"], r["grasp"]["contacts"],
                                                                             strict=True)])
    assert np.all(A @ uv <= b + 1e-9)
    assert main(["regions", "tetrahedron:1", "--mu", "0.2", "--pyramid", "4", "--projection"]) == 0
    assert "whole region" in capsys.readouterr().out
    assert main(["regions", "tetrahedron:1", "--fingers", "3", "--projection"]) == 2
    assert "--fingers 4" in capsys.readouterr().err


def test_the_box_vertices_lie_in_the_projection_of_the_lifted_polytope():
    from scipy.optimize import linprog

    from polydactyl.regions import region_polytope

    mesh = load("icosahedron:1")
    reg = force_closure_regions(mesh, mu=0.2, top=1).results[0]
    A, b = region_polytope(mesh, reg.facets, 0.2)
    assert A.shape[1] == 11
    lo, hi = reg.box_lo, reg.box_hi
    rng = np.random.default_rng(0)
    for _ in range(20):  # random box vertices: some focus x0 satisfies every row
        pick = rng.integers(0, 2, size=(4, 2))
        uv = np.where(pick == 1, hi, lo).ravel()
        res = linprog(np.zeros(3), A_ub=A[:, :3], b_ub=b - A[:, 3:] @ uv, bounds=[(None, None)] * 3,
                      method="highs")
        assert res.status == 0
    # and a point well outside a facet is not in it
    uv = (hi + 10.0).ravel()
    res = linprog(np.zeros(3), A_ub=A[:, :3], b_ub=b - A[:, 3:] @ uv, bounds=[(None, None)] * 3,
                  method="highs")
    assert res.status == 2


@pytest.mark.parametrize("sections", [3, 6])
def test_three_finger_segments_on_prisms_are_force_closure(sections):
    import trimesh

    tm = trimesh.creation.cylinder(radius=1.0, height=1.0, sections=sections)
    m = Mesh.create(tm.vertices, tm.faces, repair=True)
    res = force_closure_regions(m, fingers=3, mu=0.3, top=2)
    assert res.results
    for reg in res.results:
        assert reg.method == "segments" and reg.patches.shape == (3, 2, 3)
        # the three segments lie in one plane parallel to Pi (a common height)
        P = reg.patches.reshape(-1, 3)
        sv = np.linalg.svd(P - P.mean(axis=0), compute_uv=False)
        assert sv[2] < 1e-9 * sv[0]
        G = reg.sample(1000, seed=2)
        assert np.all(pd.force_closure(G, np.broadcast_to(reg.normals, G.shape), 0.3).closure)
        # and every contact triple on them passes Proposition 4 itself
        for g in G[:20]:
            assert prop4(g, reg.normals, 0.3).holds
    # mu large enough that the normals' angles exceed pi - 2 theta: no region, with the reason
    assert not force_closure_regions(m, fingers=3, mu=0.6).results


def test_three_finger_region_projection_contains_the_segments_and_is_closure():
    import trimesh
    from scipy.optimize import linprog

    from polydactyl.regions import project_polytope, segment_polytope

    tm = trimesh.creation.cylinder(radius=1.0, height=1.0, sections=6)
    m = Mesh.create(tm.vertices, tm.faces, repair=True)
    reg = force_closure_regions(m, fingers=3, mu=0.3).results[0]
    A, b = segment_polytope(m, reg.facets, 0.3, (0, 0, 0))
    pr = project_polytope(A, b, range(4))
    # every vertex of the projection has a focus (it is in the region) ...
    for z in pr.vertices:
        res = linprog(np.zeros(2), A_ub=A[:, 4:], b_ub=b - A[:, :4] @ z, bounds=[(None, None)] * 2,
                      method="highs")
        assert res.status == 0
    # ... and random points of the projection (convex combinations of its vertices) are force closure
    rng = np.random.default_rng(0)
    F = [m.facets[i] for i in reg.facets]
    from polydactyl.regions import _segment_setup

    geo = _segment_setup(m, reg.facets, 0.3)[6]
    for _ in range(200):
        w = rng.dirichlet(np.ones(len(pr.vertices)))
        h, *s = w @ pr.vertices
        pts = [F[i].to_world(geo[i][0] * (h - geo[i][2]) + s[i] * geo[i][1]) for i in range(3)]
        assert pd.force_closure(np.array(pts), reg.normals, 0.3).closure
    assert np.all(pr.A @ pr.vertices.T <= pr.b[:, None] + 1e-7)


def test_tiny_friction_refuses_instead_of_certifying():
    """Regression: at mu = 1e-12 the octahedron got two regions in which no grasp was force closure (the
    pyramid face normals, from cross products of nearly equal edges, had random signs)."""
    from polydactyl import force_closure
    from polydactyl.regions import force_closure_regions

    assert not force_closure_regions("octahedron:1", fingers=4, mu=1e-12).results
    for mu in (1e-5, 1e-3):
        res = force_closure_regions("octahedron:1", fingers=4, mu=mu)
        assert res.results and res.stats["failed_check"] == 0
        for r in res.results:
            P = r.sample(200, seed=3)
            assert force_closure(P, np.broadcast_to(r.normals, P.shape), mu, cone="pyramid:8").closure.all()


@pytest.mark.parametrize("mu", [1e-12, 1e-6, 0.3, 2.0])
def test_pyramid_face_normals_are_exact(mu):
    import math

    from polydactyl.regions import _pyramid

    n = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    E, F = _pyramid(n, math.atan(mu), 8, False)
    # each face holds its two edges, points inward, and is unit
    assert np.allclose(np.einsum("ij,ij->i", F, E), 0, atol=1e-15 * (1 + mu))
    assert np.allclose(np.einsum("ij,ij->i", F, np.roll(E, -1, axis=0)), 0, atol=1e-15 * (1 + mu))
    assert np.all(F @ n > 0) and np.allclose(np.linalg.norm(F, axis=1), 1)
