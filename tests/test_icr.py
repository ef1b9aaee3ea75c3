"""Independent contact regions (polydactyl.icr): certified, checked against the exact decision and epsilon."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import polydactyl as pd
from polydactyl.errors import InfeasibleError, InvalidInputError
from polydactyl.icr import icr

CONE = "pyramid:8"


def _check(res, mu, n=10_000, seed=0):
    """Every sampled grasp with one contact per region is force closure, and keeps the certified epsilon."""
    P, N = res.sample(n, seed=seed)
    fc = pd.force_closure(P, N, mu, cone=CONE)
    assert fc.closure.all(), f"{int((~fc.closure).sum())} of {n} sampled grasps are not force closure"
    e = pd.epsilon(P[:300], N[:300], mu, cone=CONE, torque_reference=res.torque_reference,
                   torque_scale=res.torque_scale)
    assert np.all(e.value >= res.worst_case_epsilon * (1 - 1e-9))
    assert 0 < res.worst_case_epsilon <= res.epsilon and res.g <= 1 - res.keep + 1e-9
    for r in res.regions:
        assert r.measure > 0 and len(r.faces) == len(r.pieces)


def _planned(obj, k, mu, budget=1.5):
    return pd.plan(obj, k, mu, budget=budget, top=1, seed=0).best


@pytest.mark.parametrize("spec,k,mu", [("box:2,1,1", 4, 0.5), ("box:2,1,1", 3, 0.5), ("tetrahedron", 4, 0.6),
                                        ("icosahedron", 3, 0.5), ("icosphere:3", 4, 0.3)])
def test_regions_around_planned_grasps_are_force_closure(spec, k, mu):
    o = pd.load(spec)
    res = icr(o, _planned(o, k, mu), mu=mu)
    _check(res, mu)
    assert len(res.regions) == k and res.fraction > 1e-3


def test_the_issue_box_gets_regions_for_4_and_3_fingers_and_7_frictionless():
    """box 2 x 1 x 1: Ponce et al.'s conditions find no 4-finger region at mu 0.5; ICR does, and for 3
    fingers at mu 0.5 and 7 frictionless fingers."""
    from polydactyl.regions import force_closure_regions

    box = pd.load("box:2,1,1")
    assert not force_closure_regions(box, fingers=4, mu=0.5, top=1).results
    for k, mu in ((4, 0.5), (3, 0.5)):
        _check(icr(box, _planned(box, k, mu), mu=mu), mu)
    g = pd.grip(box, "minimal", budget=3)
    res = icr(box, g, mu=0.0)
    assert len(res.regions) == 7
    _check(res, 0.0)


def test_convex_hull_of_random_points_and_real_meshes():
    import trimesh

    rng = np.random.default_rng(3)
    hull = trimesh.convex.convex_hull(rng.normal(size=(40, 3)))
    o = pd.load((hull.vertices, hull.faces))
    _check(icr(o, _planned(o, 4, 0.5), mu=0.5), 0.5, n=5000)
    pb = pytest.importorskip("pybullet_data")
    root = Path(pb.getDataPath())
    for name in ("random_urdfs/000/000.urdf", "random_urdfs/001/001.urdf"):
        m = pd.load(str(root / name))
        _check(icr(m, _planned(m, 3, 0.5), mu=0.5), 0.5)


@pytest.mark.parametrize("spec,k,mu", [("rectangle:2,1", 3, 0.3), ("regular-polygon:5", 3, 0.2),
                                        ("rectangle:2,1", 4, 0.0)])
def test_polygon_regions(spec, k, mu):
    o = pd.load(spec)
    g = pd.grip(o, "minimal", budget=2) if mu == 0 else _planned(o, k, mu)
    res = icr(o, g, mu=mu)
    _check(res, mu)
    assert all(len(p) == 2 for r in res.regions for p in r.pieces)  # intervals along edges
    assert 0 < res.fraction < 1


def test_smaller_keep_gives_larger_regions_and_a_smaller_guarantee():
    box = pd.load("box:2,1,1")
    g = _planned(box, 4, 0.5)
    a, b = icr(box, g, mu=0.5, keep=0.5), icr(box, g, mu=0.5, keep=0.1)
    assert b.fraction >= a.fraction and b.worst_case_epsilon <= a.worst_case_epsilon
    _check(b, 0.5, n=3000)


def test_regions_are_invariant_under_scaling_and_motion():
    box = pd.load("box:2,1,1")
    g = _planned(box, 4, 0.5)
    base = icr(box, g, mu=0.5)
    s, t = 3.0, np.array([5.0, -2.0, 1.0])
    moved = pd.load(((box.vertices * s + t), box.faces))
    res = icr(moved, (g.points * s + t, g.normals), mu=0.5)
    assert res.fraction == pytest.approx(base.fraction, rel=1e-6)
    assert res.epsilon == pytest.approx(base.epsilon, rel=1e-9)
    for r0, r1 in zip(base.regions, res.regions, strict=True):
        assert r1.measure == pytest.approx(r0.measure * s * s, rel=1e-6)


def test_compared_with_ponce_regions_on_the_octahedron():
    """Where both apply: ICR around the centre grasp of Ponce et al.'s best region is certified too."""
    from polydactyl.regions import force_closure_regions

    o = pd.load("octahedron")
    pr = force_closure_regions(o, fingers=4, mu=0.2, top=1)
    assert pr.results
    doc = {**pr.results[0].grasp(), "mu": 0.2}
    _check(icr(o, doc, mu=0.2), 0.2)


def test_errors():
    box = pd.load("box:2,1,1")
    pts = np.array([[1, 0, 0], [-1, 0, 0.0]])
    nrm = np.array([[-1.0, 0, 0], [1, 0, 0]])
    with pytest.raises(InfeasibleError, match="not force closure"):
        icr(box, (pts, nrm), mu=0.5)
    with pytest.raises(InvalidInputError, match="off the object's surface"):
        icr(box, (pts * 3, nrm), mu=0.5)
    with pytest.raises(InvalidInputError, match="polygons and meshes"):
        icr("ellipse:2,1", (pts[:, :2], nrm[:, :2]), mu=0.5)
    g = _planned(box, 4, 0.5)
    for keep in (0, 1, 1.5, float("nan")):
        with pytest.raises(InvalidInputError, match="keep"):
            icr(box, g, mu=0.5, keep=keep)
    with pytest.raises(InvalidInputError, match="pyramid"):
        icr(box, g, mu=0.5, cone="exact")


def test_to_dict_and_statement():
    box = pd.load("box:2,1,1")
    res = icr(box, _planned(box, 3, 0.5), mu=0.5)
    d = res.to_dict()
    assert d["method"] == "icr" and len(d["regions"]) == 3 and "force closure" in d["statement"]
    assert d["worst_case_epsilon"] == pytest.approx(res.worst_case_epsilon)


def test_cli(tmp_path, capsys):
    import json

    from polydactyl.cli import main

    assert main(["regions", "box:2,1,1", "--method", "icr", "--fingers", "3", "--mu", "0.5", "--json",
                 "--plot", str(tmp_path / "r.png")]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["method"] == "icr" and len(doc["regions"]) == 3 and doc["worst_case_epsilon"] > 0
    assert (tmp_path / "r.png").stat().st_size > 1000
    g = tmp_path / "g.json"
    assert main(["grip", "rectangle:2,1", "--minimal", "--json"]) == 0
    g.write_text(capsys.readouterr().out)
    assert main(["regions", "rectangle:2,1", "--method", "icr", "--from", str(g), "--mu", "0"]) == 0
    assert "force closure" in capsys.readouterr().out
    assert main(["regions", "box:2,1,1", "--fingers", "5"]) == 2
    assert "--method icr" in capsys.readouterr().err
    assert main(["regions", "box:2,1,1", "--from", str(g)]) == 2


@pytest.mark.slow
@pytest.mark.parametrize("name", ["random_urdfs/002/002.urdf", "random_urdfs/003/003.urdf",
                                  "random_urdfs/004/004.urdf"])
def test_more_real_meshes(name):
    pb = pytest.importorskip("pybullet_data")
    m = pd.load(str(Path(pb.getDataPath()) / name))
    _check(icr(m, _planned(m, 3, 0.5), mu=0.5), 0.5)


# ------------------------------------------------------------------ the finger size (#30: regions hug edges)


def _region_points(res, n=4000):
    """Every region vertex and ``n`` points sampled in the regions (one per region each)."""
    V = np.concatenate([p for r in res.regions for p in r.pieces])
    P, _ = res.sample(n, seed=1)
    return np.concatenate([V, P.reshape(-1, res.dimension)])


@pytest.mark.parametrize("spec,k,mu", [("box:0.1,0.06,0.04", 3, 0.5), ("box:2,1,1", 4, 0.5),
                                        ("icosahedron", 3, 0.5), ("regular-polygon:6", 3, 0.4)])
def test_regions_keep_the_finger_clearance_from_sharp_edges(spec, k, mu):
    """Every point of every region is at least the clearance from the sharp edges (it was 0.0 mm on the
    box: regions ran up to the faces' borders); the regions are still certified."""
    from polydactyl.fingers import FingerSize, edge_distance

    o = pd.load(spec)
    size = FingerSize.auto(o)
    g = pd.plan(o, k, mu, budget=1.5, top=1, seed=0, finger_radius=size.radius,
                clearance=size.clearance).best
    res = icr(o, g, mu=mu)
    assert res.clearance == pytest.approx(size.clearance) and res.clearance > 0
    d = edge_distance(o, _region_points(res))
    assert d.min() >= size.clearance * (1 - 1e-9), (d.min(), size.clearance)
    _check(res, mu, n=3000)
    # point fingers: the regions reach the edges, and cover more
    pts = icr(o, g, mu=mu, finger_radius=0)
    assert pts.clearance == 0 and pts.fraction > res.fraction
    assert edge_distance(o, _region_points(pts)).min() < 0.1 * size.clearance


def test_a_grasp_closer_to_an_edge_than_the_clearance_is_refused():
    box = pd.load("box:2,1,1")
    g = pd.plan(box, 4, 0.5, budget=1, top=1, seed=0, finger_radius=0).best
    from polydactyl.fingers import edge_distance

    c = 2 * float(edge_distance(box, g.points).min()) + 1e-3
    with pytest.raises(InvalidInputError, match="closer than the finger clearance"):
        icr(box, g, mu=0.5, finger_radius=c, clearance=c)
