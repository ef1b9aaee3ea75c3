"""Gripper specs, collision-free parallel-jaw poses, hand palm poses, the shake test."""

import json
import math
import sys

import numpy as np
import pytest

import polydactyl as pd
from polydactyl.errors import InvalidInputError, MissingDependencyError
from polydactyl.grippers import GripperSpec, HandSpec, gripper_poses, hand_poses, load_gripper
from polydactyl.grippers.spec import parse_gripper

pytest.importorskip("fcl", reason="gripper poses need python-fcl (the grippers extra)")
manifold3d = pytest.importorskip("manifold3d")


def _box_manifold(pose, centre, ext):
    """An independent collision check: the gripper box as a manifold3d solid in the object frame."""
    M = np.eye(4)
    M[:3, :3] = pose[:3, :3]
    M[:3, 3] = pose[:3, :3] @ centre + pose[:3, 3]
    return manifold3d.Manifold.cube(tuple(float(x) for x in ext), center=True).transform(M[:3, :])


def _solid(mesh):
    return manifold3d.Manifold(manifold3d.Mesh64(vert_properties=np.ascontiguousarray(mesh.vertices),
                                                 tri_verts=np.ascontiguousarray(mesh.faces, dtype=np.uint32)))


def test_builtin_specs_and_the_generic_template():
    f = load_gripper("franka")
    r = load_gripper("robotiq_2f85")
    assert isinstance(f, GripperSpec) and f.max_opening == 0.08 and r.max_opening == 0.085
    assert isinstance(load_gripper("hand3"), HandSpec)
    # the palm reaches back to the flange: tcp_offset is the flange-to-TCP distance
    for g in (f, r):
        palm = g.boxes(0.05)[0]
        assert palm[1][2] - palm[2][2] / 2 == pytest.approx(-g.tcp_offset)
    # a spec round-trips through its JSON form
    assert parse_gripper(json.loads(json.dumps(f.to_dict()))).to_dict() == f.to_dict()


def test_bad_specs_name_the_problem(tmp_path):
    d = load_gripper("generic").to_dict()
    del d["max_opening"]
    with pytest.raises(InvalidInputError, match="missing field 'max_opening'"):
        parse_gripper(d)
    d = load_gripper("generic").to_dict()
    d["min_opening"] = 0.5
    with pytest.raises(InvalidInputError, match="min_opening"):
        parse_gripper(d)
    d = load_gripper("generic").to_dict()
    d["palm"] = {"extents": [0.1, -1, 0.1]}
    with pytest.raises(InvalidInputError, match="extents"):
        parse_gripper(d)
    with pytest.raises(InvalidInputError, match="neither a built-in"):
        load_gripper("no-such-gripper")
    p = tmp_path / "g.json"
    p.write_bytes(b"\xff\xfe not json")
    with pytest.raises(InvalidInputError, match="not a JSON gripper spec"):
        load_gripper(str(p))


def test_poses_frame_contacts_and_collision_against_an_independent_check():
    m = pd.load("box:0.05,0.04,0.03")
    g = load_gripper("franka")
    res = gripper_poses(m, g, mu=0.5, angles=12)
    assert res.collision_free >= 50 and len(res) == res.collision_free
    solid = _solid(m)
    for p in res.poses[:40]:
        R, c = p.pose[:3, :3], p.pose[:3, 3]
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-12) and np.linalg.det(R) == pytest.approx(1.0)
        # x is the closing axis through both contacts, the TCP their midpoint
        assert np.allclose(c, p.contacts.mean(axis=0), atol=1e-12)
        x = (p.contacts[1] - p.contacts[0]) / p.width
        assert np.allclose(R[:, 0], x, atol=1e-12)
        # both contacts inside their friction cones along the closing line
        assert p.normals[0] @ x >= math.cos(math.atan(0.5)) - 1e-12
        assert p.normals[1] @ -x >= math.cos(math.atan(0.5)) - 1e-12
        assert p.width <= g.max_opening
        # no box of the open gripper overlaps the object (manifold3d's exact boolean)
        for _, centre, ext in g.boxes(p.opening):
            assert (solid ^ _box_manifold(p.pose, centre, ext)).volume() < 1e-12


def test_rejected_poses_collide_by_the_independent_check():
    from polydactyl.grippers.poses import _Collider

    m = pd.load("box:0.05,0.04,0.03")
    g = load_gripper("franka")
    col = _Collider(m.vertices, m.faces)
    solid = _solid(m)
    rng = np.random.default_rng(3)
    agree = 0
    for _ in range(60):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        w, a, b, cc = q
        R = np.array([[1 - 2 * (b * b + cc * cc), 2 * (a * b - w * cc), 2 * (a * cc + w * b)],
                      [2 * (a * b + w * cc), 1 - 2 * (a * a + cc * cc), 2 * (b * cc - w * a)],
                      [2 * (a * cc - w * b), 2 * (b * cc + w * a), 1 - 2 * (a * a + b * b)]])
        pose = np.eye(4)
        pose[:3, :3] = R
        pose[:3, 3] = rng.uniform(-0.06, 0.06, size=3)
        for _, centre, ext in g.boxes(0.06):
            fcl_hit = col.box_hits(R, pose[:3, 3] + R @ centre, ext)
            vol = (solid ^ _box_manifold(pose, centre, ext)).volume()
            if vol > 1e-10 or vol == 0.0:
                assert fcl_hit == (vol > 0), (fcl_hit, vol)
                agree += 1
    assert agree > 100


def test_too_large_for_the_stroke_and_wrong_inputs():
    with pytest.raises(InvalidInputError, match="no antipodal pair narrower than 80 mm"):
        gripper_poses(pd.load("box:0.2,0.2,0.2"), "franka")
    with pytest.raises(InvalidInputError, match="3D mesh"):
        gripper_poses(pd.load("regular-polygon:6"), "franka")
    with pytest.raises(InvalidInputError, match="hand spec"):
        gripper_poses(pd.load("box:0.05,0.04,0.03"), "hand3")
    with pytest.raises(InvalidInputError, match="angles"):
        gripper_poses(pd.load("box:0.05,0.04,0.03"), "franka", angles=0)


def test_robustness_falls_with_the_pose_error():
    m = pd.load("icosphere:3")
    g = load_gripper("franka")
    small = pd.Mesh.create(m.vertices * 0.03, m.faces, name="sphere 6 cm")
    rob = []
    for err in (1e-9, 0.005, 0.02):
        res = gripper_poses(small, g, mu=0.3, angles=4, pairs=20, robust_top=1000, chords_per_pair=1,
                            pose_error=(err, math.radians(5) * err / 0.005))
        rob.append(np.mean([p.robustness for p in res.poses if p.epsilon > 0]))
    # a perfectly placed gripper keeps the antipodal contacts; a sloppier one loses some
    assert rob[0] == pytest.approx(1.0)
    assert rob[0] >= rob[1] >= rob[2] and rob[2] < 0.9


def test_missing_fcl_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "fcl", None)
    with pytest.raises(MissingDependencyError, match=r"polydactyl\[grippers\]"):
        gripper_poses(pd.load("box:0.05,0.04,0.03"), "franka")


def test_hand_palm_poses_reach_every_contact_and_clear_the_object():
    m = pd.load("box:0.05,0.04,0.03")
    h = load_gripper("hand3")
    hp = hand_poses(m, h, mu=0.5, grasps=2, directions=24, rolls=4, budget=1.0)
    assert len(hp) > 0 and hp.grasps_reached >= 1
    solid = _solid(m)
    pc, pe = h.palm_box()
    for p in hp.poses[:30]:
        o, z = p.pose[:3, 3], p.pose[:3, 2]
        d = p.fingertips - o
        assert np.all(np.linalg.norm(d, axis=1) <= h.reach + 1e-12)
        assert np.all(d @ z >= -1e-12)  # on the palm's +z side
        assert (solid ^ _box_manifold(p.pose, pc, pe)).volume() < 1e-12
        # the fingertip spheres rest on their contacts, outside the object
        assert np.allclose(np.linalg.norm(p.fingertips - p.contacts, axis=1), h.fingertip_radius * 1.001)


def test_cli_poses_json(tmp_path):
    from polydactyl.cli import main

    out = tmp_path / "poses.png"
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["poses", "box:0.05,0.04,0.03", "--top", "3", "--json", "--plot", str(out)]) == 0
    doc = json.loads(buf.getvalue())
    assert len(doc["poses"]) == 3 and doc["gripper"]["name"] == "franka" and out.stat().st_size > 1000
    assert np.asarray(doc["poses"][0]["pose"]).shape == (4, 4)
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        assert main(["poses", "box:1,1,1"]) == 2
    assert "narrower than 80 mm" in err.getvalue()


def test_shake_test_holds_a_good_grasp_and_drops_a_weak_one():
    pytest.importorskip("mujoco")
    from polydactyl.physics import ShakeSettings, shake_test

    m = pd.load("box:0.05,0.04,0.03")
    res = gripper_poses(m, "franka", mu=0.5, top=3)
    for p in res.poses:
        assert shake_test(m, p, "franka", mu=0.5).held
    # friction 2 mu F must carry the weight (0.03 kg here): 0.05 N per finger cannot
    weak = shake_test(m, res.poses[0], "franka", mu=0.5, settings=ShakeSettings(grip_force=0.05))
    assert not weak.held and weak.stage in ("hold", "lift")
    # a pose closing on nothing is lost at once
    far = res.poses[0].pose.copy()
    far[:3, 3] += far[:3, 2] * -0.2
    assert shake_test(m, far, "franka", mu=0.5).stage == "close"


def test_poses_are_distinct_grasps_modulo_the_jaw_symmetry():
    """No two poses are the same physical grasp: neither equal, nor equal after the half-turn about the
    approach that swaps the two jaws (a subdivided box repeated 24 of 1,000 through chords found from both
    faces of a pair)."""
    pytest.importorskip("fcl")
    import trimesh

    m = trimesh.creation.box(extents=(0.06, 0.05, 0.04)).subdivide().subdivide()
    res = pd.gripper_poses(pd.load((m.vertices, m.faces)), "franka", top=1000)
    assert len(res.poses) == 1000
    flip = np.diag([-1.0, -1.0, 1.0])
    keys = set()
    for p in res.poses:
        R, t = p.pose[:3, :3], p.pose[:3, 3]
        a = tuple(np.round(np.r_[t, R.ravel()] / 1e-9).astype(np.int64))
        b = tuple(np.round(np.r_[t, (R @ flip).ravel()] / 1e-9).astype(np.int64))
        keys.add(min(a, b))
    assert len(keys) == len(res.poses)


def test_reservoir_draws_uniformly_a_chunk_at_a_time():
    """Algorithm R by chunks: every row is kept with probability size / rows, whatever the chunking."""
    from polydactyl.grippers.poses import _Reservoir

    n, k, trials = 40, 5, 4000
    counts = np.zeros(n)
    for t in range(trials):
        r = _Reservoir(k, np.random.default_rng(t))
        rows = np.c_[np.zeros((n, 3)), np.arange(n)]
        for a, b in ((0, 3), (3, 4), (4, 25), (25, 40)):
            r.add(rows[a:b])
        assert r.seen == n and len(r.rows) == k and len(set(r.rows[:, 3])) == k
        counts[r.rows[:, 3].astype(int)] += 1
    p = k / n
    sd = np.sqrt(trials * p * (1 - p))
    assert np.all(np.abs(counts - trials * p) < 5 * sd)
    # fewer rows than its size: all of them, in order
    r = _Reservoir(10, np.random.default_rng(0))
    r.add(rows[:4])
    r.add(rows[4:7])
    assert np.array_equal(r.rows[:, 3], np.arange(7))


def test_stroke_pairs_streamed_select_as_from_all_pairs():
    """The streamed selection is the in-memory rule: all fitting pairs in ranking order when few; else the
    best half by margin and the rest distinct fitting pairs; the narrowest chord and the count of all."""
    from polydactyl.fingers import shrink_triangles
    from polydactyl.grippers.poses import _stroke_pairs, _triangle_gap
    from polydactyl.synthesis.antipodal import _face_pairs

    m = pd.load("ellipsoid:0.05,0.03,0.02").to_mesh(2)
    g = load_gripper("franka")
    T, fac = shrink_triangles(m, 0.002, np.deg2rad(30))
    live = np.flatnonzero(fac > 1e-9)
    oi, oj, om, oseq, total, _, _ = _face_pairs(np.ascontiguousarray(T[live]),
                                                np.ascontiguousarray(m.inward_normals[live]),
                                                np.ascontiguousarray(m.faces[live]), float(np.arctan(0.5)),
                                                10**7, False, 0, 0, False)
    oi, oj = live[oi], live[oj]
    rank = np.lexsort((oseq, -om))
    cw = _triangle_gap(T[oi[rank]], T[oj[rank]])
    fit = rank[(cw <= g.max_opening) & (cw >= g.min_opening)]
    assert len(fit) > 200
    all_fit = np.c_[oi[fit], oj[fit]]
    sel, miss, found, _ = _stroke_pairs(m, 0.5, T, live, g, len(fit) + 5, 3, seed=1)
    assert found == total and len(miss) == min(3, total - len(fit))
    assert np.array_equal(sel, all_fit)
    sel, _, _, _ = _stroke_pairs(m, 0.5, T, live, g, 100, 0, seed=1)
    assert len(sel) == 100 and np.array_equal(sel[:50], all_fit[:50])
    rest = {tuple(x) for x in all_fit[50:].tolist()}
    assert len({tuple(x) for x in sel[50:].tolist()} & rest) == 50
    assert not np.array_equal(sel, _stroke_pairs(m, 0.5, T, live, g, 100, 0, seed=2)[0])
    assert np.array_equal(sel, _stroke_pairs(m, 0.5, T, live, g, 100, 0, seed=1)[0])


def test_stroke_pairs_narrowest_chord_when_nothing_fits():
    """With nothing in the stroke, the narrowest chord the refusal quotes is the least exact gap of all."""
    from polydactyl.fingers import shrink_triangles
    from polydactyl.grippers.poses import _stroke_pairs, _triangle_gap
    from polydactyl.synthesis.antipodal import face_pair_chunks

    m = pd.load("ellipsoid:0.3,0.2,0.15").to_mesh(1)
    T, fac = shrink_triangles(m, 0.002, np.deg2rad(30))
    live = np.flatnonzero(fac > 1e-9)
    gaps = [_triangle_gap(T[i], T[j]) for i, j, _, _ in face_pair_chunks(m, 0.5, T, live)]
    sel, _, found, narrow = _stroke_pairs(m, 0.5, T, live, load_gripper("franka"), 100, 0, seed=0)
    assert len(sel) == 0 and found == sum(len(x) for x in gaps) > 0
    assert narrow == np.concatenate(gaps).min() > load_gripper("franka").max_opening
