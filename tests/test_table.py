"""Objects on a table: resting poses, reachable contacts, gripper poses above the plane, datasets, pages."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import polydactyl as pd
from polydactyl.errors import InvalidInputError
from polydactyl.table import Table, table_for


def test_a_box_rests_on_its_largest_faces():
    box = pd.load("box:2,1,0.5")
    t0, t1, t2 = (table_for(box, f"stable:{k}") for k in range(3))
    assert np.allclose(np.abs(t0.up), [0, 0, 1]) and np.allclose(np.abs(t1.up), [0, 0, 1])
    assert np.allclose(np.abs(t2.up), [0, 1, 0])
    assert t0.probability == pytest.approx(t1.probability) and t0.probability > t2.probability
    for t in (t0, t1, t2):
        h = box.vertices @ t.up - t.height
        assert h.min() == pytest.approx(0.0, abs=1e-12)  # touching, not cutting
        T = t.transform()
        z = (np.c_[box.vertices, np.ones(len(box.vertices))] @ T.T)[:, 2]
        assert np.allclose(z, h)  # the table's frame: the plane z = 0, up +z
        assert np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3))


def test_a_rectangle_rests_with_the_solid_angle_probability():
    """2D: the probability of an edge is the angle it subtends at the centroid (closed form)."""
    rect = pd.Polygon(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]))
    t = table_for(rect, "stable")
    assert t.probability == pytest.approx(2 * math.atan2(1.0, 0.5) / (2 * math.pi))
    assert np.allclose(np.abs(t.up), [0, 1])
    short = table_for(rect, "stable:2")
    assert short.probability == pytest.approx(2 * math.atan2(0.5, 1.0) / (2 * math.pi))
    total = sum(table_for(rect, f"stable:{k}").probability for k in range(4))
    assert total == pytest.approx(1.0)


@settings(max_examples=6, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.2))
def test_planned_contacts_are_reachable_above_any_table(up):
    box = pd.load("box:2,1,0.5")
    pl = pd.plan(box, 3, 0.5, top=3, evaluations=300, table=up)
    t = pl.table
    r = pl.size.radius
    for g in pl.grasps:
        centres = g.points - r * g.normals
        assert np.all(centres @ t.up - t.height >= r - 1e-9)
        assert bool(g.certificate.closure)


def test_gripper_poses_keep_every_box_above_the_table():
    pytest.importorskip("fcl")
    import trimesh

    from polydactyl.viz.grippers import _box_corners

    tm = trimesh.creation.box(extents=(0.06, 0.04, 0.05))
    m = pd.Mesh(np.asarray(tm.vertices), np.asarray(tm.faces))
    free = pd.gripper_poses(m, "franka", top=None)
    on_table = pd.gripper_poses(m, "franka", top=None, table="0,0,1")
    assert 0 < len(on_table) < len(free)
    g = pd.load_gripper("franka")
    for p in on_table.poses:
        for _, centre, ext in g.boxes(p.opening):
            C = _box_corners(p.pose, np.asarray(centre), np.asarray(ext))
            assert C[:, 2].min() >= -0.025 - 1e-9  # the table is z = -0.025, the box's bottom face
    # every pose the table removed had a box below it
    kept = {tuple(np.round(p.pose, 9).ravel()) for p in on_table.poses}
    for p in free.poses:
        if tuple(np.round(p.pose, 9).ravel()) in kept:
            continue
        low = min(_box_corners(p.pose, np.asarray(c), np.asarray(e))[:, 2].min()
                  for _, c, e in g.boxes(p.opening))
        assert low < -0.025


def test_bad_tables_are_refused():
    box = pd.load("box:2,1,0.5")
    with pytest.raises(InvalidInputError, match="cuts the object"):
        table_for(box, "0,0,1,0")
    with pytest.raises(InvalidInputError, match="stable resting poses"):
        table_for(box, "stable:99")
    with pytest.raises(InvalidInputError, match="polygon or a mesh"):
        table_for(pd.load("ellipsoid:1,0.8,0.6"), "stable")
    with pytest.raises(InvalidInputError, match="up direction"):
        table_for(box, "1,2")
    with pytest.raises(InvalidInputError, match="zero"):
        table_for(box, [0, 0, 0])
    with pytest.raises(InvalidInputError, match="2D table"):
        table_for(box, Table(np.array([0.0, 1.0]), 0.0))
    from polydactyl.dataset import DatasetOptions

    with pytest.raises(InvalidInputError, match="table must be"):
        DatasetOptions(table="sideways")


def test_a_dataset_on_tables_marks_unreachable_grasps(tmp_path):
    pytest.importorskip("pyarrow")
    import trimesh

    from polydactyl.dataset import DatasetOptions, build_dataset, read_dataset

    folder = tmp_path / "objects"
    folder.mkdir()
    trimesh.creation.box(extents=(0.08, 0.05, 0.03)).export(folder / "box.stl")
    opts = DatasetOptions(tasks=("grips", "plan:3", "antipodal"), top=3, evaluations=300, table="stable",
                          negatives=1)
    build_dataset([folder], tmp_path / "ds", opts, workers=1)
    objects, g = read_dataset(tmp_path / "ds")
    t = json.loads(objects.table.iloc[0])
    up, h = np.asarray(t["up"]), t["height"]
    assert t["source"] == "stable:0" and np.allclose(np.abs(up), [0, 0, 1])
    for _, r in g.iterrows():
        P, N = np.array(r.points.tolist()), np.array(r.normals.tolist())
        c = P - r.finger_radius * N
        reach = c @ up - h >= r.finger_radius - 1e-9 if r.finger_radius > 0 else P @ up - h > 1e-12
        if r.label == "positive":
            assert np.all(reach), r.task
        elif r.reason == "unreachable":
            assert not np.all(reach)
    # the frictionless grips touch every side, the bottom too: none is reachable on a table
    grips = g[g.task.str.startswith("grip:") & (g.sampling == "synthesis")]
    assert len(grips) and set(grips.reason) == {"unreachable"}
    assert (g[(g.task == "plan:3") & (g.label == "positive")].shape[0]) == 3


def test_pages_and_json_carry_the_table(tmp_path, capsys):
    pytest.importorskip("plotly")
    from polydactyl.cli import main
    from polydactyl.viz.web import view

    assert main(["plan", "box:2,1,0.5", "--table", "stable", "--top", "2", "--evaluations", "300",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["table"]["source"] == "stable:0"
    fig = view("box:2,1,0.5", doc)
    assert any(tr.name == "table" for tr in fig.data) and "on its table" in fig.layout.title.text
    tr = [tr for tr in fig.data if tr.name == "table"][0]
    corners = np.c_[tr.x, tr.y, tr.z]
    assert np.allclose(corners @ np.asarray(doc["table"]["up"]), doc["table"]["height"])  # on the plane
