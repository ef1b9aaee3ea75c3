"""Finger size: clearance from sharp edges and finger spacing, honoured by every synthesis."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import polydactyl as pd
from conftest import random_rotation
from polydactyl.cli import main
from polydactyl.errors import InfeasibleError, InvalidInputError
from polydactyl.fingers import FingerSize, edge_distance, min_spacing, sharp_edges, shrink_triangles
from polydactyl.objects import Mesh
from polydactyl.regions import force_closure_regions
from polydactyl.synthesis.antipodal import antipodal_face_pairs

BOX = "box:0.1,0.06,0.04"


def _box_edge_distance(p, half):
    """Closed form: distance from a point on the surface of an axis-aligned box to its 12 edges."""
    p = np.atleast_2d(p)
    out = []
    for q in p:
        face = int(np.argmax(np.abs(q) / half))  # the axis of the face the point lies on
        others = [a for a in range(3) if a != face]
        out.append(min(half[a] - abs(q[a]) for a in others))
    return np.array(out)


def test_sharp_edges_of_a_box_and_a_polygon():
    m = pd.load(BOX)
    S = sharp_edges(m)
    # 12 box edges, each split in two by the triangulation's diagonals? no: diagonals are flat (0 degrees)
    lengths = np.linalg.norm(S[:, 1] - S[:, 0], axis=1)
    assert len(S) == 12 and sorted(np.round(lengths, 9)) == sorted([0.1] * 4 + [0.06] * 4 + [0.04] * 4)
    assert len(sharp_edges(pd.load("rectangle:2,1"))) == 4
    # a 512-gon approximating an ellipse has no sharp corner (each turns by well under a degree)
    assert len(sharp_edges(pd.load("ellipse:2,1").to_polygon(512))) == 0


def test_edge_distance_matches_the_closed_form_on_a_box(rng):
    m = pd.load(BOX)
    p, _ = m.sample_boundary(500, seed=rng)
    half = np.array([0.05, 0.03, 0.02])
    assert np.allclose(edge_distance(m, p), _box_edge_distance(p, half), atol=1e-12)


@settings(max_examples=20)
@given(st.integers(0, 10**6), st.floats(0.1, 10.0))
def test_edge_distance_is_invariant_under_rigid_motion_and_scales(seed, scale):
    rng = np.random.default_rng(seed)
    m = pd.load("tetrahedron")
    p, _ = m.sample_boundary(50, seed=rng)
    R = random_rotation(rng, 3)
    t = rng.normal(size=3)
    m2 = Mesh.create(scale * m.vertices @ R.T + t, m.faces)
    d1 = edge_distance(m, p)
    d2 = edge_distance(m2, scale * p @ R.T + t)
    assert np.allclose(scale * d1, d2, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("spec", ["box:0.1,0.06,0.04", "tetrahedron", "icosahedron:1"])
def test_shrunk_triangles_clear_the_edges_everywhere(spec, rng):
    m = pd.load(spec)
    cl = 0.1 * m.largest_radius
    T, s = shrink_triangles(m, cl)
    live = np.flatnonzero(s > 0)
    assert len(live) > 0
    # uniform samples of every shrunk triangle: all at least the clearance from every sharp edge
    r1 = np.sqrt(rng.uniform(size=(len(live), 200)))
    r2 = rng.uniform(size=(len(live), 200))
    t = T[live]
    pts = ((1 - r1)[..., None] * t[:, None, 0] + (r1 * (1 - r2))[..., None] * t[:, None, 1]
           + (r1 * r2)[..., None] * t[:, None, 2]).reshape(-1, 3)
    assert edge_distance(m, pts).min() >= cl * (1 - 1e-9)


@pytest.mark.parametrize("kind", ["equilibrium", "closure", "minimal"])
@pytest.mark.parametrize("spec", [BOX, "tetrahedron", "rectangle:2,1", "regular-polygon:5"])
def test_grips_keep_the_clearance_and_the_spacing(spec, kind):
    o = pd.load(spec)
    size = FingerSize.auto(o)
    g = pd.grip(o, kind, budget=5, finger_radius=size.radius, clearance=size.clearance)
    assert g.equilibrium
    if kind != "equilibrium":
        assert g.closure
    assert edge_distance(o, g.points).min() >= size.clearance * (1 - 1e-6)
    if g.fingers > 1:
        assert min_spacing(g.points) >= 2 * size.radius * (1 - 1e-9)
    # the certificate is independent: the foundation decides the returned contacts again
    again = pd.force_closure(g.points, g.normals, torque_reference=g.torque_reference,
                             torque_scale=g.torque_scale)
    assert bool(again.closure) == g.closure
    doc = g.to_dict()
    assert doc["finger_radius"] == size.radius and doc["clearance"] == size.clearance
    assert all(c["edge_distance"] >= size.clearance * (1 - 1e-6) for c in doc["contacts"])


@pytest.mark.slow
def test_minimal_grips_with_and_without_finger_size():
    g = pd.grip(BOX, "minimal", budget=5, finger_radius=0)
    assert g.fingers == 7 and g.closure and g.size.point
    sized = pd.grip(BOX, "minimal", budget=5, finger_radius=0.004, clearance=0.004)
    assert sized.fingers == 7 and sized.closure
    assert edge_distance(pd.load(BOX), sized.points).min() >= 0.004 * (1 - 1e-6)


def test_a_clearance_the_object_cannot_give_is_refused_with_the_reason():
    with pytest.raises(InfeasibleError, match="lower clearance|clearance 0 allows|a clearance below"):
        pd.grip(BOX, "closure", clearance=0.05)
    with pytest.raises(InfeasibleError, match="clearance"):
        pd.grip(BOX, "minimal", clearance=0.0201, budget=1)
    with pytest.raises(InvalidInputError, match="finger clearance"):
        pd.grip(BOX, "closure", clearance=-1.0)
    with pytest.raises(InvalidInputError, match="finger radius"):
        FingerSize(float("nan"), 0.0)


def test_plan_keeps_contacts_clear_of_the_edges():
    o = pd.load("box:2,1,0.5")
    bare = pd.plan(o, 3, 0.5, budget=1.5, seed=1, finger_radius=0)
    sized = pd.plan(o, 3, 0.5, budget=1.5, seed=1, finger_radius=0.05, clearance=0.1)
    for g in sized.grasps:
        assert edge_distance(o, g.points).min() >= 0.1
        assert min_spacing(g.points) >= 0.1
        assert pd.force_closure(g.points, g.normals, 0.5, cone="pyramid:8").closure
    # epsilon-optimal point contacts run to the borders, where torque arms are longest
    assert min(edge_distance(o, g.points).min() for g in bare.grasps) < 0.1
    doc = sized.to_dict()
    assert doc["clearance"] == 0.1 and doc["results"][0]["clearance"] == 0.1


def test_antipodal_face_pairs_keep_the_clearance():
    m = pd.load(BOX)
    fp = antipodal_face_pairs(m, 0.3, clearance=0.005, finger_radius=0.005)
    assert len(fp.points) == 12
    assert edge_distance(m, fp.points.reshape(-1, 3)).min() >= 0.005 * (1 - 1e-9)
    assert fp.closure.all()
    with pytest.raises(InvalidInputError):
        antipodal_face_pairs(m, 0.3, clearance=-1)


def test_regions_keep_the_clearance(rng):
    m = pd.load("tetrahedron")
    big = force_closure_regions(m, fingers=4, mu=0.2, clearance=0.25)
    assert big.results
    for r in big.results:
        assert edge_distance(m, r.sample(500, seed=1).reshape(-1, 3)).min() >= 0.25 * (1 - 1e-6)
    assert not force_closure_regions(m, fingers=4, mu=0.2, clearance=0.3).results


def test_auto_size_and_cli_defaults(capsys):
    o = pd.load(BOX)
    s = FingerSize.auto(o)
    assert s.radius == pytest.approx(0.04 * o.largest_radius) and s.clearance == s.radius
    assert FingerSize.auto(o, radius=0.01).clearance == 0.01
    assert main(["grip", BOX, "--minimal", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["finger_radius"] == pytest.approx(s.radius) and doc["fingers"] == 7
    assert min(c["edge_distance"] for c in doc["contacts"]) >= s.clearance * (1 - 1e-6)
    assert main(["grip", BOX, "--minimal", "--json", "--point-fingers"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["finger_radius"] == 0 and doc["clearance"] == 0
    assert main(["grip", BOX, "--point-fingers", "--clearance", "0.01"]) == 2
    assert "point-fingers" in capsys.readouterr().err


def test_sharp_angle_is_validated():
    with pytest.raises(InvalidInputError, match="sharp_angle"):
        FingerSize(0.0, 0.0, sharp_angle=math.pi)


def test_indexed_edge_distance_is_exact():
    """The k-d tree path for many points and edges gives the brute-force distances (long edges cut)."""
    from polydactyl.fingers import _indexed_segment_distance, _segment_distance

    rng = np.random.default_rng(5)
    a = rng.normal(size=(400, 3))
    S = np.stack([a, a + rng.normal(size=(400, 3)) * rng.uniform(0.01, 3.0, (400, 1))], axis=1)
    P = rng.normal(size=(3000, 3)) * 1.5
    assert np.allclose(_indexed_segment_distance(P, S), _segment_distance(P, S), rtol=0, atol=1e-12)


def test_a_rod_too_thin_for_the_clearance_says_how_deep_its_facets_are():
    """A thin faceted rod (every facet within the default clearance of a sharp edge) is refused with the depth
    of its deepest facet; below that clearance the facets hold fingers (the refusal, if any, is another)."""
    import re

    import trimesh

    m = trimesh.creation.capsule(height=0.2, radius=0.005, count=[8, 8])
    rod = Mesh(m.vertices, m.faces)
    with pytest.raises(InfeasibleError, match="too thin or too coarsely faceted") as exc:
        pd.grip(rod)
    deep = float(re.search(r"clearance below ([0-9.e-]+)", str(exc.value)).group(1))
    assert 0 < deep < 0.04 * rod.largest_radius
    try:
        pd.grip(rod, clearance=0.9 * deep)
    except InfeasibleError as e:
        assert "no facet can hold" not in str(e)
    assert pd.grip(rod, finger_radius=0).closure


# ------------------------------------------------------------------ the fingertip ball fits (fingertip_clear)


def _step():
    """An L-shaped step: a 2 x 1 x 1 block with a 1 x 1 x 1 block on its left half (a 90-degree concave edge
    along x = 1, z = 1)."""
    import trimesh

    a = trimesh.creation.box((2.0, 1.0, 1.0))
    a.apply_translation((1.0, 0.5, 0.5))
    b = trimesh.creation.box((1.0, 1.0, 1.0))
    b.apply_translation((0.5, 0.5, 1.5))
    u = trimesh.boolean.union([a, b], engine="manifold")
    return Mesh.create(u.vertices, u.faces)


@pytest.mark.parametrize("r", [0.05, 0.2])
def test_fingertip_fits_beside_a_concave_edge_iff_the_wall_is_a_radius_away(r):
    """Closed form: on the step's floor (z = 1) at x = 1 + d, the ball of radius r touching from above is d
    from the wall x = 1: it fits exactly when d >= r."""
    from polydactyl.fingers import FINGERTIP_SLACK, fingertip_clear

    m = _step()
    assert m.volume == pytest.approx(3.0)
    d = r * np.array([0.3, 0.9, 0.995, 1.0 - 0.5 * FINGERTIP_SLACK, 1.01, 1.5, 3.0])
    P = np.c_[1.0 + d, np.full(len(d), 0.5), np.ones(len(d))]
    N = np.tile([0.0, 0.0, -1.0], (len(d), 1))
    np.testing.assert_array_equal(fingertip_clear(m, P, N, r), d >= r * (1 - FINGERTIP_SLACK))
    # on the wall itself (normal +x inward), at height 1 + h: the floor is h below the ball's centre
    h = r * np.array([0.5, 2.0])
    Pw = np.c_[np.ones(2), np.full(2, 0.5), 1.0 + h]
    np.testing.assert_array_equal(fingertip_clear(m, Pw, np.tile([-1.0, 0, 0], (2, 1)), r), h >= r)
    assert fingertip_clear(m, P, N, 0.0).all()  # point fingers always fit
    # where a ball that does not fit meets the object: the wall point level with its centre (x = 1)
    from polydactyl.fingers import fingertip_obstacles

    Q = fingertip_obstacles(m, P, N, r)
    bad = d < r * (1 - FINGERTIP_SLACK)
    np.testing.assert_allclose(Q[bad], np.c_[np.ones(bad.sum()), np.full(bad.sum(), 0.5),
                                             np.full(bad.sum(), 1.0 + r)], atol=1e-12)
    assert np.isnan(Q[~bad]).all()


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), scale=st.sampled_from([1e-3, 1.0, 50.0]))
def test_fingertip_fit_agrees_with_trimesh_and_is_invariant_under_rigid_motion(seed, scale):
    """An independent oracle (trimesh's closest points) away from the rounding band, on the duck's
    VHACD union; and the same answers for the object moved and scaled."""
    from polydactyl.fingers import fingertip_clear

    duck = _duck()
    rng = np.random.default_rng(seed)
    P, N = duck.sample_boundary(300, seed=seed)
    r = float(rng.uniform(0.01, 0.1)) * duck.largest_radius
    ok = fingertip_clear(duck, P, N, r)
    _, dist, _ = duck.trimesh.nearest.on_surface(P - r * N)
    sure = np.abs(dist - r) > 1e-2 * r  # trimesh is not exact at the border (a face at r within 1e-7)
    np.testing.assert_array_equal(ok[sure], dist[sure] >= r)
    R = random_rotation(rng, 3)
    t = rng.normal(size=3)
    moved = Mesh.create((duck.vertices @ R.T + t) * scale, duck.faces, check_self_intersection=False)
    again = fingertip_clear(moved, (P @ R.T + t) * scale, N @ R.T, r * scale)
    assert (again == ok).mean() >= 0.99  # points within rounding of the border may flip


def _duck():
    import pybullet_data

    return pd.load(f"{pybullet_data.getDataPath()}/duck_vhacd.urdf")


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_every_fingertip_fits_on_a_convex_object(seed):
    """Theorem: a ball touching a convex body from outside at a boundary point, along the face's normal,
    lies in the face's supporting half-space: it meets the body only there."""
    import trimesh

    from polydactyl.fingers import fingertip_clear

    rng = np.random.default_rng(seed)
    h = trimesh.convex.convex_hull(rng.normal(size=(40, 3)) * rng.uniform(0.5, 2.0, size=3))
    m = Mesh.create(h.vertices, h.faces)
    P, N = m.sample_boundary(400, seed=seed)
    assert fingertip_clear(m, P, N, float(rng.uniform(0.01, 0.5)) * m.largest_radius).all()


def test_fingertip_fit_on_polygons():
    """2D: an L-shaped polygon's inner corner; the disc on the floor at x = 1 + d fits iff d >= r."""
    from polydactyl.fingers import fingertip_clear

    L = pd.Polygon.create([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]])
    r = 0.1
    d = r * np.array([0.5, 1.5])
    P = np.c_[1.0 + d, np.ones(2)]
    np.testing.assert_array_equal(fingertip_clear(L, P, np.tile([0.0, -1.0], (2, 1)), r), [False, True])


def test_synthesis_puts_fingertips_only_where_they_fit():
    """The duck's VHACD union has concave creases between hulls: sized grips, plans and regions keep every
    fingertip ball out of the object (it was reaching into the neighbouring hull, and those grasps never
    settled in MuJoCo)."""
    from polydactyl.fingers import fingertip_clear

    duck = _duck()
    size = FingerSize.auto(duck)
    for kind in ("equilibrium", "closure", "minimal"):
        g = pd.grip(duck, kind)
        assert fingertip_clear(duck, g.points, g.normals, size.radius).all(), kind
    for g in pd.plan(duck, 4, 0.5, evaluations=500, top=5, seed=0).grasps:
        assert fingertip_clear(duck, g.points, g.normals, size.radius).all()
    # the check matters here: point fingers do not keep out of the creases
    bare = pd.plan(duck, 4, 0.5, evaluations=500, top=20, seed=0, finger_radius=0)
    P = np.concatenate([g.points for g in bare.grasps])
    N = np.concatenate([g.normals for g in bare.grasps])
    assert not fingertip_clear(duck, P, N, size.radius).all()


def test_minimal_grips_cut_fingertips_out_of_creases():
    """random_urdfs 303 (seven VHACD hulls): no 7-face tuple of its closure grip holds a minimal grip whose
    fingertips fit; the search moves to random tuples after half its budget, and the tuple LP's positions
    are cut away from where a ball meets the object (fingertip_obstacles), so a fitting grip is found."""
    import pybullet_data

    from polydactyl.fingers import fingertip_clear

    o = pd.load(f"{pybullet_data.getDataPath()}/random_urdfs/303/303.obj")
    g = pd.grip(o, "minimal")
    assert g.fingers == 7 and g.closure
    assert fingertip_clear(o, g.points, g.normals, g.size.radius).all()
    assert pd.force_closure(g.points, g.normals, torque_reference=g.torque_reference,
                            torque_scale=g.torque_scale).closure


def test_grips_sample_where_fingers_fit_when_the_cells_cannot_hold_them():
    """microtaur's channel_4inch.stl: 5,610 of its cells have centroids within the default clearance of a
    sharp edge, and the cells left admit no closure; points sampled where a finger fits join them, and the
    grips keep the clearance, the spacing and the fit. A thin VHACD rod (random_urdfs 578), whose cleared
    surface holds only two spaced fingers, is refused with that reason."""
    import pybullet_data

    from polydactyl.fingers import fingertip_clear

    o = pd.load(f"{pybullet_data.getDataPath()}/quadruped/microtaur/channel_4inch.stl")
    size = FingerSize.auto(o)
    for kind in ("equilibrium", "closure"):
        g = pd.grip(o, kind)
        assert g.equilibrium and (g.closure or kind == "equilibrium")
        assert edge_distance(o, g.points, size.sharp_angle).min() >= size.clearance * (1 - 1e-9)
        assert min_spacing(g.points) >= 2 * size.radius * (1 - 1e-9)
        assert fingertip_clear(o, g.points, g.normals, size.radius).all()
        r = pd.force_closure(g.points, g.normals, torque_reference=g.torque_reference,
                             torque_scale=g.torque_scale)
        assert r.closure or kind == "equilibrium"
    rod = pd.load(f"{pybullet_data.getDataPath()}/random_urdfs/578/578.obj")
    with pytest.raises(InfeasibleError, match="holds only [0-6] fingers two radii apart, and a frictionless "
                                              "closure needs at least 7"):
        pd.grip(rod, "closure")


def test_icr_regions_keep_every_fingertip_out_of_the_object():
    """Independent contact regions on the duck's VHACD union: every point of every region (sampled, and
    every piece's vertices) has room for the fingertip; a grasp whose fingertip does not fit is refused
    with the reason; on a convex object nothing is cut (the same regions as with the check off)."""
    import importlib

    from polydactyl.fingers import fingertip_clear

    icr_mod = importlib.import_module("polydactyl.icr")
    duck = _duck()
    size = FingerSize.auto(duck)
    best = pd.plan(duck, 3, 0.5, evaluations=500, top=1, seed=0).best
    reg = pd.icr(duck, best, mu=0.5)
    P, N = reg.sample(300, seed=1)
    assert fingertip_clear(duck, P.reshape(-1, 3), N.reshape(-1, 3), size.radius).all()
    for i, r in enumerate(reg.regions):
        for j, piece in enumerate(r.pieces):
            n = np.tile(reg.stats["piece_normals"][i][j], (len(piece), 1))
            assert fingertip_clear(duck, piece, n, size.radius * (1 - 1e-6)).all()
    # a contact in a crease: refused
    bare = pd.plan(duck, 3, 0.5, evaluations=500, top=20, seed=0, finger_radius=0)
    unfit = next(g for g in bare.grasps if not fingertip_clear(duck, g.points, g.normals, size.radius).all())
    with pytest.raises(InvalidInputError, match="does not fit"):
        pd.icr(duck, (unfit.points, unfit.normals), mu=0.5, clearance=0.0)
    # convex: the check cuts nothing
    box = pd.load("box:0.1,0.06,0.04")
    g = pd.plan(box, 3, 0.5, evaluations=300, top=1, seed=0).best
    with_fit = pd.icr(box, g, mu=0.5)
    orig = icr_mod._Fit.clip
    try:
        icr_mod._Fit.clip = lambda self, poly, r, f: poly  # type: ignore[method-assign]
        without = pd.icr(box, g, mu=0.5)
    finally:
        icr_mod._Fit.clip = orig  # type: ignore[method-assign]
    assert [r.measure for r in with_fit.regions] == pytest.approx([r.measure for r in without.regions])


@pytest.mark.parametrize("spec", ["hull", "pentagon"])
def test_minimal_vertex_proposals_are_spaced_closure_grips(spec):
    """The minimal search's proposals are vertices of {alpha >= 0 : W^T alpha = 0, sum alpha = 1} over
    spaced, cleared samples: each has D + 1 points two radii apart and clear of the sharp edges, positive
    weights summing to one that balance the wrenches (to rounding), and is a force-closure grip by an
    independent LP. (On a box or a rectangle every vertex is a degenerate equilibrium of fewer points, the
    normals having few directions; the search has the closure grip's tuples and tuples by area there.)"""
    from polydactyl.synthesis.mss import _regions, _vertex_grips
    from polydactyl.wrench import wrench

    if spec == "pentagon":
        o = pd.Polygon(np.array([[0.0, 0.0], [2.0, 0.1], [2.3, 1.2], [1.0, 1.9], [-0.2, 1.1]]))
    else:
        import trimesh

        x = np.random.default_rng(5).normal(size=(40, 3)) * [0.05, 0.04, 0.03]
        h = trimesh.convex.convex_hull(x)
        o = Mesh(h.vertices, h.faces)
    size = FingerSize.auto(o)
    _, fmap, _ = _regions(o, size)
    k = 7 if o.dimension == 3 else 4
    gen = _vertex_grips(o, fmap, size, np.random.default_rng(3), o.centroid, o.largest_radius, k)
    props = [next(gen) for _ in range(5)]
    for tup, P, al in props:
        assert len(tup) == k and list(tup) == sorted(tup) and P.shape == (k, o.dimension)
        assert np.all(al > 0) and al.sum() == pytest.approx(1.0)
        N = np.array([o.inward_normals[i] for i in _faces_of(o, P)])
        W = wrench(P, N, torque_reference=o.centroid, torque_scale=o.largest_radius)
        assert np.linalg.norm(al @ W) < 1e-12
        assert min_spacing(P) >= 2 * size.radius
        assert edge_distance(o, P, size.sharp_angle).min() >= size.clearance
        assert pd.force_closure(P, N, torque_reference=o.centroid, torque_scale=o.largest_radius).closure
    # random costs give different vertices
    assert len({tuple(np.round(P, 12).ravel()) for _, P, _ in props}) > 1


def _faces_of(o, P):
    """The face (edge) each boundary point lies on, by the smallest distance to its plane (line)."""
    if o.dimension == 2:
        n = o.inward_normals
        d = [np.abs(np.einsum("ij,ij->i", n, p - o.vertices)) for p in P]
    else:
        d = [np.abs(np.einsum("ij,ij->i", o.inward_normals, p - o.vertices[o.faces[:, 0]])) for p in P]
    return [int(np.argmin(x)) for x in d]


def test_minimal_grips_from_lp_vertices_where_random_tuples_miss():
    """random_urdfs 357: none of its closure grip's 7-face tuples, and hardly any random tuple (about 3,000
    were needed), holds a minimal grip with fingertips that fit; the equilibrium LP's vertices over cleared
    samples do, within the default 300 tuples. The forces are the wrenches' null vector (residual at
    rounding)."""
    import pybullet_data

    from polydactyl.fingers import fingertip_clear

    o = pd.load(f"{pybullet_data.getDataPath()}/random_urdfs/357/357.urdf")
    g = pd.grip(o, "minimal")
    assert g.fingers == 7 and g.closure and g.residual < 1e-12
    assert min_spacing(g.points) >= 2 * g.size.radius * (1 - 1e-9)
    assert fingertip_clear(o, g.points, g.normals, g.size.radius).all()
    assert pd.force_closure(g.points, g.normals, torque_reference=g.torque_reference,
                            torque_scale=g.torque_scale).closure


def test_a_grip_whose_merged_finger_does_not_fit_is_not_returned(monkeypatch):
    """Fingers of one cell closer than two radii are merged into their mean, a new point: the grip is
    returned only if every fingertip fits. A merge that lands in a crease of the duck's VHACD union
    (simulated by moving one finger there) is refused, not returned."""
    import dataclasses

    from polydactyl.errors import SolverError
    from polydactyl.fingers import fingertip_clear
    from polydactyl.synthesis import mss

    duck = _duck()
    size = FingerSize.auto(duck)
    P, N = duck.sample_boundary(4000, seed=0)
    bad = np.flatnonzero(~fingertip_clear(duck, P, N, size.radius))[0]
    real = mss._spaced

    def into_a_crease(g, solid, *args):
        g = real(g, solid, *args)
        # the construction runs at unit size: the crease point in its coordinates
        c0, s0 = np.asarray(duck.centroid), float(duck.largest_radius)
        pts, nrm = g.points.copy(), g.normals.copy()
        pts[0], nrm[0] = (P[bad] - c0) / s0, N[bad]
        return dataclasses.replace(g, points=pts, normals=nrm)

    monkeypatch.setattr(mss, "_spaced", into_a_crease)
    with pytest.raises(SolverError, match="has no room for a fingertip"):
        pd.grip(duck, "closure")
