"""Grasp file formats: frames per each dataset's published convention, round trips, relabelling."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import polydactyl as pd
from polydactyl import formats as F
from polydactyl.errors import InvalidInputError

pytest.importorskip("fcl")
JAWS = [k for k, c in F.REGISTRY.items() if c.kind == "parallel_jaw"]
EXT = {"acronym": ".h5", "graspgen": ".json", "graspnet": ".npy", "multigrippergrasp": ".json",
       "polydactyl": ".json"}


@pytest.fixture(scope="module")
def box_poses():
    import trimesh

    tm = trimesh.creation.box(extents=(0.06, 0.04, 0.05))
    m = pd.Mesh(np.asarray(tm.vertices), np.asarray(tm.faces))
    gp = pd.gripper_poses(m, "franka", top=12)
    g = F.JawGrasps(np.stack([p.pose for p in gp.poses]), np.array([p.opening for p in gp.poses]),
                    np.array([1.0, 0.0] * 6), "franka", "box.stl", 1.0)
    return m, gp, g


def _write_read(g, tmp_path, fmt):
    pytest.importorskip("h5py")
    path = tmp_path / f"g{EXT[fmt]}"
    F.write_grasps(g, path, fmt)
    return path, F.read_grasps(path, fmt)


@pytest.mark.parametrize("fmt", JAWS)
def test_round_trips_keep_the_physical_grasp(box_poses, tmp_path, fmt):
    m, gp, g = box_poses
    _, h = _write_read(g, tmp_path, fmt)
    assert np.allclose(h.poses, g.poses, atol=1e-12)
    assert np.array_equal(h.labels > 0, g.labels > 0)
    # the same physical grasp gives the same contacts, whatever file it went through
    a = F.relabel(g, m)
    b = F.relabel(h, m)
    for ra, rb in zip(a, b, strict=True):
        assert np.allclose(ra["contacts"], rb["contacts"], atol=1e-9) and ra["label"] == rb["label"]


def test_files_follow_each_published_field_list_and_frame(box_poses, tmp_path):
    h5py = pytest.importorskip("h5py")
    m, gp, g = box_poses
    tcp = pd.load_gripper("franka").tcp_offset
    T = g.poses
    # ACRONYM: HDF5 fields; the panda_hand frame sits tcp_offset behind the TCP along the approach (z)
    path, _ = _write_read(g, tmp_path, "acronym")
    with h5py.File(path) as f:
        A = np.asarray(f["grasps/transforms"])
        assert set(f["grasps/qualities/flex"]) == {"object_in_gripper"} and "object/file" in f
        assert float(np.asarray(f["object/scale"])) == 1.0
    assert np.allclose(A[:, :3, :3], T[:, :3, :3])
    assert np.allclose(A[:, :3, 3] + tcp * A[:, :3, 2], T[:, :3, 3])
    # GraspNet-1Billion: (N, 17) rows; x approaches, y closes, the translation is the grasp centre
    path, _ = _write_read(g, tmp_path, "graspnet")
    G = np.load(path)
    assert G.shape == (len(T), 17)
    R = G[:, 4:13].reshape(-1, 3, 3)
    assert np.allclose(R[:, :, 0], T[:, :3, 2]) and np.allclose(R[:, :, 1], T[:, :3, 0])
    assert np.allclose(G[:, 13:16], T[:, :3, 3]) and np.allclose(G[:, 1], g.widths)
    # GraspGen: {"object": {file, scale}, "grasps": {transforms, object_in_gripper}}
    path, _ = _write_read(g, tmp_path, "graspgen")
    d = json.loads(path.read_text())
    assert set(d) == {"object", "grasps"} and set(d["grasps"]) == {"transforms", "object_in_gripper"}
    assert d["grasps"]["object_in_gripper"][:2] == [True, False]
    # MultiGripperGrasp: poses [x, y, z, qw, qx, qy, qz] of the base frame (Isaac Sim's w-first order)
    path, _ = _write_read(g, tmp_path, "multigrippergrasp")
    d = json.loads(path.read_text())
    q = np.asarray(d["pose"])[0, 3:]
    Rb = T[0, :3, :3]
    w = math.sqrt(1 + np.trace(Rb)) / 2
    assert q[0] == pytest.approx(w, abs=1e-9) and q[3] == pytest.approx((Rb[1, 0] - Rb[0, 1]) / (4 * w))


def test_relabelled_poses_agree_with_polydactyl_and_moved_poses_fail(box_poses):
    import trimesh

    m, gp, g = box_poses
    rec = F.relabel(g, m)
    assert all(r["label"] == "positive" for r in rec)  # collision-free closure poses stay so
    tm = trimesh.Trimesh(m.vertices, m.faces, process=False)
    P = np.concatenate([r["contacts"] for r in rec])
    assert trimesh.proximity.closest_point(tm, P)[1].max() < 1e-9  # the contacts are on the surface
    for r, p in zip(rec, gp.poses, strict=True):
        # closing along the line of action finds the very chord the pose was made from
        assert np.allclose(np.sort(r["contacts"], axis=0), np.sort(p.contacts, axis=0), atol=1e-9)
        assert r["epsilon"] == pytest.approx(p.epsilon, rel=1e-9)
        local = (r["contacts"] - r["pose"][:3, 3]) @ r["pose"][:3, :3]
        assert np.allclose(local[:, 1:], 0.0, atol=1e-9)  # on the closing axis through the TCP
    far = F.JawGrasps(g.poses.copy(), g.widths, g.labels, "franka")
    far.poses[:, :3, 3] += 1.0  # nowhere near the object: the pads close on nothing
    assert {r["reason"] for r in F.relabel(far, m)} == {"no_equilibrium"}
    deep = F.JawGrasps(g.poses.copy(), g.widths, g.labels, "franka")
    deep.poses[:, :3, 3] += 0.05 * deep.poses[:, :3, 2]  # pushed 5 cm along the approach: the palm hits
    assert {r["reason"] for r in F.relabel(deep, m)} == {"collides"}


def test_hand_formats_round_trip_by_joint_name(tmp_path):
    rng = np.random.default_rng(0)
    n = 4
    names = [f"robot0:FFJ{i}" for i in range(3)]
    R = F.quat_wxyz_to_matrix(rng.normal(size=(n, 4)))
    palms = np.tile(np.eye(4), (n, 1, 1))
    palms[:, :3, :3] = R
    palms[:, :3, 3] = rng.normal(size=(n, 3)) * 0.1
    J = rng.uniform(-1, 1, (n, 3))
    h = F.HandGrasps(palms, J, names, {"grasp": J}, "obj.obj", 0.08)
    F.write_grasps(h, tmp_path / "dgn.npy", "dexgraspnet")
    a = F.read_grasps(tmp_path / "dgn.npy", "dexgraspnet")
    assert np.allclose(a.palms, palms) and a.joint_names == names and np.allclose(a.joints, J)
    assert a.object_scale == 0.08
    F.convert(tmp_path / "dgn.npy", tmp_path / "bench.npy", "dexgraspnet", "dexgraspbench")
    d = np.load(tmp_path / "bench.npy", allow_pickle=True).item()
    assert d["grasp_qpos"].shape == (n, 7 + 3) and np.allclose(d["grasp_qpos"][:, 7:], J)
    with pytest.raises(InvalidInputError, match="joint_names"):
        F.convert(tmp_path / "bench.npy", tmp_path / "back.npy", "dexgraspbench", "dexgraspnet")
    F.convert(tmp_path / "bench.npy", tmp_path / "back.npy", "dexgraspbench", "dexgraspnet",
              joint_names=names)
    b = F.read_grasps(tmp_path / "back.npy", "dexgraspnet")
    assert np.allclose(b.palms, palms, atol=1e-12) and np.allclose(b.joints, J)
    with pytest.raises(InvalidInputError, match="hand they are for"):
        F.relabel(b, pd.load("box:0.05,0.04,0.03"))
    with pytest.raises(InvalidInputError, match="same kind"):
        F.convert(tmp_path / "dgn.npy", tmp_path / "x.h5", "dexgraspnet", "acronym")


def test_hand_configurations_relabel_with_the_hand_itself(tmp_path, capsys):
    """polydactyl's own Inspire grasps of a box, through a DexGraspBench and a DexGraspNet file, relabel as
    what they are: the same links touching, the same penetration (MuJoCo's), contacts within a millimetre of
    the pads, an epsilon Qhull agrees with; moved palms and joints outside the limits fail, with reasons."""
    pytest.importorskip("mujoco")
    from polydactyl.hands import hand_grasps

    box = "box:0.06,0.05,0.04"
    res = hand_grasps(box, "inspire", top=2, contact_sets=8)
    h = res.hand
    palms = np.array([g.palm_pose for g in res])
    J = np.array([g.q for g in res])
    stages = {"pregrasp": np.array([g.pregrasp for g in res]), "grasp": J,
              "squeeze": np.array([g.squeeze for g in res])}
    F.write_grasps(F.HandGrasps(palms, J, None, stages), tmp_path / "bench.npy", "dexgraspbench")
    F.write_grasps(F.HandGrasps(palms, J, list(h.joint_names), {"grasp": J}), tmp_path / "dgn.npy",
                   "dexgraspnet")
    # polydactyl's own hand-grasp JSON (polydactyl grasp --hand --json) reads as the same configurations
    from polydactyl.cli import main

    assert main(["grasp", box, "--hand", "inspire", "--top", "2", "--contact-sets", "8", "--json"]) == 0
    (tmp_path / "ours.json").write_text(capsys.readouterr().out)
    ours = F.read_grasps(tmp_path / "ours.json", "polydactyl-hand")
    assert np.allclose(ours.palms, palms) and np.allclose(ours.joints, J)
    assert ours.joint_names == list(h.joint_names)
    assert np.allclose(ours.stages["squeeze"], stages["squeeze"])
    F.write_grasps(ours, tmp_path / "again.json", "polydactyl-hand")
    back = F.read_grasps(tmp_path / "again.json", "polydactyl-hand")
    assert np.array_equal(back.palms, ours.palms) and all(np.array_equal(back.stages[k], v)
                                                          for k, v in ours.stages.items())
    bench = F.read_grasps(tmp_path / "bench.npy", "dexgraspbench")
    dgn = F.read_grasps(tmp_path / "dgn.npy", "dexgraspnet")
    recs = F.relabel(bench, box, hand="inspire", physics=True)
    again = F.relabel(dgn, box, hand=h)
    assert len(recs) == len(res) >= 1
    for g, r, r2 in zip(res, recs, again, strict=True):
        assert r["label"] == "positive" and r["reason"] is None, r["reason"]
        assert sorted(r["links"]) == sorted(g.fingers)
        assert abs(r["penetration"] - g.penetration) <= 1e-6
        d = np.linalg.norm(r["contacts"][:, None] - g.points[None], axis=2).min(axis=1)
        assert d.max() <= 1.5e-3
        q = pd.epsilon(r["contacts"], r["normals"], 0.5, method="qhull", torque_reference=[0, 0, 0],
                       torque_scale=float(np.linalg.norm([0.03, 0.025, 0.02])))
        assert abs(q.value - r["epsilon"]) <= 1e-9 and abs(r["epsilon"] - g.epsilon) <= 0.1 * g.epsilon
        assert r2["label"] == "positive" and np.allclose(r2["contacts"], r["contacts"])
    # the palm 10 cm back touches nothing (the fingers across the box hook it on the way: 1 cm back they cut
    # in); 8 mm towards it penetrates; joints past their limits are unreachable
    out = palms[:1].copy()
    back = out[0, :3, 3] - res[0].points.mean(axis=0)  # from the contacts to the palm: backing off
    back /= np.linalg.norm(back)
    out[0, :3, 3] += 0.1 * back
    pushed = palms[:1].copy()
    pushed[0, :3, 3] -= 0.008 * back
    bad = J[:1] + 10.0
    recs = F.relabel(F.HandGrasps(np.concatenate([out, pushed, palms[:1]]),
                                  np.concatenate([J[:1], J[:1], bad]), None), box, hand="inspire")
    assert [r["reason"] for r in recs] == ["no_equilibrium", "penetrates", "unreachable"]
    assert not recs[0]["touches"] and recs[1]["penetration"] > 1e-3
    with pytest.raises(InvalidInputError, match="no pregrasp or squeeze"):
        F.relabel(dgn, box, hand="inspire", physics=True)
    # the relabel command and the dataset task: rows with the palm pose, the joints and the links touching
    pytest.importorskip("pyarrow")
    import trimesh

    from polydactyl.dataset import DatasetOptions, read_dataset

    mesh = pd.load(box)
    trimesh.Trimesh(mesh.vertices, mesh.faces).export(tmp_path / "box.stl")
    assert main(["relabel", str(tmp_path / "bench.npy"), "--format", "dexgraspbench", "--object",
                 str(tmp_path / "box.stl"), "--out", str(tmp_path / "ds"), "--hand", "inspire",
                 "--json"]) == 0
    _, rows = read_dataset(tmp_path / "ds")
    assert list(rows.label) == ["positive"] * len(res) and set(rows.task) == {"relabel:dexgraspbench"}
    for (_, row), r in zip(rows.iterrows(), recs_ok := F.relabel(bench, box, hand="inspire"), strict=True):
        j = json.loads(row.joints)
        assert j["hand"] == "inspire" and j["links"] == r["links"] and np.allclose(j["grasp"], r["q"])
        # the STL holds float32 coordinates: equal to that precision
        assert np.allclose(np.array(row.points.tolist()), r["contacts"], atol=1e-7)
        assert row.epsilon == pytest.approx(r["epsilon"], rel=1e-5)
        assert np.allclose(np.array(row.pose.tolist()), r["pose"]) and "squeeze" in j
    assert len(recs_ok) == len(res)
    from polydactyl.dataset import build_dataset

    opts = DatasetOptions(tasks=("relabel", "verify"), relabel=f"dexgraspbench:{tmp_path / 'bench.npy'}",
                          hand="inspire")
    assert build_dataset([tmp_path / "box.stl"], tmp_path / "ds2", opts, workers=1).failed_tasks == 0
    _, rows = read_dataset(tmp_path / "ds2")
    assert list(rows.verify_holds) == [True] * len(res)  # replayed with the hand, as verify_hand does
    with pytest.raises(InvalidInputError, match="name their hand"):
        DatasetOptions(tasks=("relabel",), relabel=f"dexgraspbench:{tmp_path / 'bench.npy'}")
    with pytest.raises(InvalidInputError, match="joints"):
        F.relabel(F.HandGrasps(palms, J[:, :3], None), box, hand="inspire")


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3), st.lists(st.floats(-1, 1), min_size=4,
                                                                         max_size=4))
def test_rotation_conventions_invert(angles, quat):
    a = np.asarray(angles)
    a[1] = np.clip(a[1], -1.5, 1.5)
    R = F.euler_sxyz_to_matrix(a)
    assert np.allclose(F.euler_sxyz_to_matrix(F.matrix_to_euler_sxyz(R)), R, atol=1e-9)
    # sxyz is a rotation about x, then y, then z of the static frame
    c, s = np.cos, np.sin
    Rx = np.array([[1, 0, 0], [0, c(a[0]), -s(a[0])], [0, s(a[0]), c(a[0])]])
    Ry = np.array([[c(a[1]), 0, s(a[1])], [0, 1, 0], [-s(a[1]), 0, c(a[1])]])
    Rz = np.array([[c(a[2]), -s(a[2]), 0], [s(a[2]), c(a[2]), 0], [0, 0, 1]])
    assert np.allclose(R, Rz @ Ry @ Rx)
    q = np.asarray(quat)
    if np.linalg.norm(q) > 0.1:
        M = F.quat_wxyz_to_matrix(q)
        assert np.allclose(M @ M.T, np.eye(3), atol=1e-12)
        assert np.allclose(F.quat_wxyz_to_matrix(F.matrix_to_quat_wxyz(M)), M, atol=1e-9)


def test_bad_files_are_refused(tmp_path):
    (tmp_path / "x.json").write_text("{}")
    with pytest.raises(InvalidInputError, match="not a GraspGen file"):
        F.read_grasps(tmp_path / "x.json", "graspgen")
    np.save(tmp_path / "y.npy", np.zeros((3, 12)))
    with pytest.raises(InvalidInputError, match=r"\(N, 17\)"):
        F.read_grasps(tmp_path / "y.npy", "graspnet")
    with pytest.raises(InvalidInputError, match="unknown grasp format"):
        F.read_grasps(tmp_path / "y.npy", "contact-graspnet")
    bad = np.zeros((2, 17))
    bad[:, 4:13] = np.tile(np.arange(9.0), (2, 1))
    np.save(tmp_path / "z.npy", bad)
    with pytest.raises(InvalidInputError, match="orthonormal"):
        F.read_grasps(tmp_path / "z.npy", "graspnet")


def test_relabel_command_and_dataset_task(box_poses, tmp_path, capsys):
    pytest.importorskip("pyarrow")
    import trimesh

    from polydactyl.cli import main
    from polydactyl.dataset import DatasetOptions, build_dataset, read_dataset

    m, gp, g = box_poses
    folder = tmp_path / "objects"
    folder.mkdir()
    trimesh.Trimesh(m.vertices, m.faces).export(folder / "box.stl")
    grasps = tmp_path / "grasps"
    grasps.mkdir()
    F.write_grasps(g, grasps / "box.json", "graspgen")
    opts = DatasetOptions(tasks=("relabel",), relabel=f"graspgen:{grasps}")
    s = build_dataset([folder], tmp_path / "ds", opts, workers=1)
    assert s.done == 1 and s.failed_tasks == 0
    _, rows = read_dataset(tmp_path / "ds")
    assert len(rows) == len(g) and set(rows.task) == {"relabel:graspgen"} and set(rows.label) == {"positive"}
    assert list(rows.source_label) == [1.0, 0.0] * 6  # the source's own verdict kept beside ours
    assert main(["convert", str(grasps / "box.json"), str(tmp_path / "box.npy"), "--from", "graspgen",
                 "--to", "graspnet"]) == 0
    assert "wrote 12 grasps" in capsys.readouterr().out
    assert main(["relabel", str(tmp_path / "box.npy"), "--format", "graspnet", "--object",
                 str(folder / "box.stl"), "--out", str(tmp_path / "rl"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["grasps"] == len(g)
    assert main(["formats", "--json"]) == 0
    reg = json.loads(capsys.readouterr().out)
    assert set(reg) == set(F.REGISTRY)
    with pytest.raises(InvalidInputError, match="go together"):
        DatasetOptions(tasks=("relabel",))
