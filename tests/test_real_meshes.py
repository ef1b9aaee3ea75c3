"""Synthesis on the meshes users have (issue 27): pinched and holed facets, spacing by construction, one
default finger size, deterministic budgets.

Every grip here is checked independently of the code that made it: the certificate by
:func:`polydactyl.force_closure` on the returned contacts, the spacing by pairwise distances, the clearance by
:func:`polydactyl.fingers.edge_distance`.
"""

import os

import numpy as np
import pytest

import polydactyl as pd
from polydactyl.fingers import AUTO_FRACTION, FingerSize, edge_distance, min_spacing
from polydactyl.objects import Mesh, load

pybullet_data = pytest.importorskip("pybullet_data", reason="pybullet (a test extra) ships the meshes")
D = pybullet_data.getDataPath()


def _urdf(i):
    return os.path.join(D, "random_urdfs", f"{i:03d}", f"{i:03d}.urdf")


def _check(o, g, kind):
    """The grip's claims, re-derived from its contacts alone."""
    size = FingerSize.auto(o)
    assert g.size.radius == pytest.approx(size.radius) and g.size.clearance == pytest.approx(size.clearance)
    r = pd.force_closure(g.points, g.normals, torque_reference=o.centroid, torque_scale=o.largest_radius)
    assert bool(r.equilibrium)
    if kind != "equilibrium":
        assert bool(r.closure)
    assert min_spacing(g.points) >= 2 * size.radius * (1 - 1e-9)
    assert edge_distance(o, g.points).min() >= size.clearance * (1 - 1e-6)
    bound = {"equilibrium": 7, "closure": 12, "minimal": 7}[kind]
    assert g.fingers <= bound


def _tower():
    """A 2 x 2 x 1 block with a 0.6 x 0.6 x 1 tower on top: the block's top facet has a hole."""
    import trimesh

    base = trimesh.creation.box(extents=(2, 2, 1))
    top = trimesh.creation.box(extents=(0.6, 0.6, 1))
    top.apply_translation((0, 0, 1))
    u = trimesh.boolean.union([base, top], engine="manifold")
    return Mesh.create(u.vertices, u.faces, name="tower")


def test_a_facet_with_a_hole_is_triangles_not_a_polygon():
    m = _tower()
    holed = [f for f in m.facets if len(f.loops) > 1]
    assert len(holed) == 1 and not holed[0].convex
    f = holed[0]
    assert f.area == pytest.approx(4 - 0.36)
    # the triangles tile the facet: their areas add up, and they lie in its plane
    t = f.triangles
    area = 0.5 * np.abs(np.cross(np.c_[t[:, 1] - t[:, 0], np.zeros(len(t))],
                                 np.c_[t[:, 2] - t[:, 0], np.zeros(len(t))])[:, 2]).sum()
    assert area == pytest.approx(f.area)
    assert np.allclose((f.to_world(t.reshape(-1, 2)) - f.origin) @ f.normal, 0, atol=1e-12)
    for kind in ("equilibrium", "closure", "minimal"):
        _check(m, pd.grip(m, kind), kind)


@pytest.mark.parametrize("i", [6, 7])
def test_pinched_and_self_touching_facets_of_real_meshes(i):
    """random_urdfs 006 and 007 have facets whose boundary crosses or touches itself in the facet's plane
    (001, the first such case, has none since its hulls' hairline gaps are closed); such facets were refused
    by every default grip: 'the boundary touches itself'."""
    o = load(_urdf(i))
    bad = []
    for f in o.facets:
        try:
            assert f.polygon.n >= 3
        except pd.PolydactylError:
            bad.append(f)
    assert bad, "these meshes have facets whose boundary is not a simple polygon"
    assert not any(f.convex for f in bad)
    for kind in ("equilibrium", "closure", "minimal"):
        _check(o, pd.grip(o, kind), kind)


@pytest.mark.parametrize("i", [0, 2])
def test_fingers_on_different_facets_are_spaced_by_construction(i):
    """random_urdfs 000 and 002: the reduction put two fingers of different facets closer than two radii
    and the closure grip was refused; now the candidates near the stronger finger are left out and the rest
    re-balanced."""
    o = load(_urdf(i))
    _check(o, pd.grip(o, "closure"), "closure")


def test_the_library_uses_the_command_lines_finger_size(capsys):
    import json

    from polydactyl.cli import main

    o = load("box:0.1,0.06,0.04")
    g = pd.grip(o, "closure")
    assert g.size.radius == pytest.approx(AUTO_FRACTION * o.largest_radius)
    assert main(["grip", "box:0.1,0.06,0.04", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert np.allclose([c["point"] for c in doc["contacts"]], g.points)
    assert doc["finger_radius"] == pytest.approx(g.size.radius)
    # zero gives the papers' point fingers, with their finger counts
    p = pd.grip(o, "minimal", finger_radius=0)
    assert p.size.point and p.fingers == 7
    q = pd.plan(o, 3, 0.5, evaluations=600)
    assert q.size.radius == pytest.approx(g.size.radius)
    assert all(edge_distance(o, x.points).min() >= q.size.clearance * (1 - 1e-9) for x in q.grasps)


@pytest.mark.parametrize("scale", [1e-4, 1.0, 1e3])
def test_sized_grips_are_similar_under_scaling_and_translation(scale):
    o = _tower()
    shift = np.array([5.0, -3.0, 2.0]) * scale
    m = Mesh.create(o.vertices * scale + shift, o.faces)
    assert np.array_equal(m.faces, o.faces)
    for kind in ("closure", "minimal"):
        a = pd.grip(o, kind)
        b = pd.grip(m, kind)
        assert b.fingers == a.fingers
        assert np.allclose((b.points - shift) / scale, a.points, atol=1e-9 * o.largest_radius)
        assert b.margin == pytest.approx(a.margin, rel=1e-9, abs=1e-12)


def test_evaluation_budgets_do_not_look_at_the_clock(monkeypatch):
    """With an evaluation budget the planner and the minimal search never read the clock to decide: a clock
    that runs a thousand times faster (a slow machine) gives the same grasps, bit for bit."""
    import time as _time

    from polydactyl.synthesis import mss, planner

    ref_plan = pd.plan("box:2,1,0.5", 4, 0.5, evaluations=1500, seed=3)
    ref_min = pd.grip("box:2,1,0.5", "minimal", evaluations=40, seed=3)
    real = _time.perf_counter
    start = real()

    class Fast:
        @staticmethod
        def perf_counter():
            return start + 1000.0 * (real() - start)

    monkeypatch.setattr(planner, "time", Fast)
    monkeypatch.setattr(mss, "time", Fast)
    p = pd.plan("box:2,1,0.5", 4, 0.5, evaluations=1500, seed=3)
    g = pd.grip("box:2,1,0.5", "minimal", evaluations=40, seed=3)
    assert p.evaluated == ref_plan.evaluated
    assert [x.epsilon for x in p.grasps] == [x.epsilon for x in ref_plan.grasps]
    assert all(np.array_equal(x.points, y.points) for x, y in zip(p.grasps, ref_plan.grasps, strict=True))
    assert np.array_equal(g.points, ref_min.points)
    # and a time budget is a cap: with the fast clock a 1 s cap stops the plan early
    q = pd.plan("box:2,1,0.5", 4, 0.5, evaluations=1500, budget=1.0, seed=3)
    assert q.evaluated < ref_plan.evaluated


def test_budgets_are_validated():
    with pytest.raises(pd.InvalidInputError, match="evaluations"):
        pd.plan("box:2,1,0.5", 3, 0.5, evaluations=0)
    with pytest.raises(pd.InvalidInputError, match="give a budget"):
        pd.plan("box:2,1,0.5", 3, 0.5, evaluations=None)
    with pytest.raises(pd.InvalidInputError, match="evaluations"):
        pd.grip("box:2,1,0.5", "minimal", evaluations=1.5)
    with pytest.raises(pd.InvalidInputError, match="finger radius"):
        pd.grip("box:2,1,0.5", finger_radius=-1.0)


def test_a_proof_that_no_grip_exists_is_a_result(tmp_path, capsys):
    """An exceptional object has no frictionless closure grip: the CLI says so and exits 0, a dataset keeps
    its equilibrium grip and records the proof instead of a failed task."""
    import json

    from polydactyl.cli import main

    with pytest.raises(pd.NoGraspExists, match="exceptional"):
        pd.grip("sphere", "closure")
    assert issubclass(pd.NoGraspExists, pd.InfeasibleError)
    assert main(["grip", "cylinder:1,2", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["exists"] is False and "surface of revolution" in doc["reason"]
    assert main(["grip", "sphere", "--minimal"]) == 0
    assert "no minimal grip exists" in capsys.readouterr().out
    pytest.importorskip("pyarrow")
    from polydactyl.dataset import DatasetOptions, build_dataset, read_dataset

    folder = tmp_path / "objs"
    folder.mkdir()
    (folder / "ball.json").write_text(json.dumps({"type": "sphere", "r": 0.04}))
    s = build_dataset([folder], tmp_path / "ds", DatasetOptions(tasks=("grips", "minimal")), workers=1)
    assert s.done == 1 and s.failed_tasks == 0
    objects, grasps = read_dataset(tmp_path / "ds")
    proofs = json.loads(objects["no_grasp_exists"].iloc[0])
    assert set(proofs) == {"grip:closure", "grip:minimal"}
    assert json.loads(objects["task_errors"].iloc[0]) == {}
    assert grasps["task"].tolist() == ["grip:equilibrium"] and bool(grasps["equilibrium"].iloc[0])


@pytest.mark.parametrize("name", ["TwoJointRobot_w_fixedJoints.urdf"])
def test_repair_never_refuses_what_loads_as_given(name):
    """These load by default (the union of their bodies); repair=True used to drop faces first and then
    refuse them as several bodies. A mesh that loads as given is returned as given."""
    path = os.path.join(D, name)
    plain = pd.load(path)
    fixed = pd.load(path, repair=True)
    assert fixed.volume == pytest.approx(plain.volume)
    assert fixed.repairs == plain.repairs and fixed.model == plain.model
