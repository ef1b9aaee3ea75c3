"""A hand grasp replayed with the hand itself in MuJoCo (polydactyl.physics.verify_hand)."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("mujoco")

from click.testing import CliRunner  # noqa: E402

from polydactyl.cli import cli, main  # noqa: E402
from polydactyl.errors import InvalidInputError  # noqa: E402
from polydactyl.hands import hand_grasps  # noqa: E402
from polydactyl.physics import HandSimSettings, verify_hand  # noqa: E402

BOX = "box:0.06,0.05,0.04"


@pytest.fixture(scope="module")
def result():
    return hand_grasps(BOX, "inspire", top=2, contact_sets=8)


def test_a_certified_hand_grasp_holds_and_opened_fingers_drop_the_object(result):
    assert len(result) >= 1
    v = verify_hand(BOX, result)
    assert v.holds, v.directions
    assert [d["direction"] for d in v.directions] == ["+x", "-x", "+y", "-y", "+z", "-z"]
    s = v.settings
    assert all(d["held"] and d["displacement"] <= s.translation and d["rotation"] <= s.rotation
               for d in v.directions)
    assert len(v.touching) >= 2 and v.penetration <= 1e-3
    # the same palm pose with the fingers left at the pregrasp: nothing holds the object
    doc = result.to_dict()["grasps"][0]
    opened = dict(doc, joints=doc["pregrasp"], squeeze=doc["pregrasp"])
    w = verify_hand(BOX, opened, "inspire")
    assert not w.holds and not w.touching
    assert all(not d["held"] for d in w.directions)
    # a free body pushed by a t^2 / 2 passes 5 cm between the first check (0.1 s: 5 cm) and the second
    # (some directions run into the open hand on the way, and turn past 15 degrees)
    assert all(d["seconds"] <= 0.2 + 1e-9 for d in w.directions)
    assert max(d["displacement"] for d in w.directions) == pytest.approx(0.5 * 10 * 0.2 ** 2, rel=0.02)


def test_a_load_far_beyond_the_squeeze_breaks_the_grasp(result):
    """Servo forces are bounded by kp times the squeeze: 30 g lateral loads pull the object out."""
    v = verify_hand(BOX, result, settings=HandSimSettings(acceleration=30 * 9.81))
    assert not v.holds
    assert any(d["displacement"] > 0.02 for d in v.directions)


def test_hand_verification_cli_and_refusals(result, tmp_path, capsys):
    path = tmp_path / "g.json"
    path.write_text(json.dumps(result.to_dict()))
    r = CliRunner().invoke(cli, ["verify", BOX, str(path), "--index", "0", "--json"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["hand"] == "inspire" and doc["holds"] == 1 and len(doc["results"]) == 1
    with pytest.raises(InvalidInputError, match="made for the hand 'inspire'"):
        verify_hand(BOX, result.to_dict(), "fourier")
    with pytest.raises(InvalidInputError, match="out of range"):
        verify_hand(BOX, result.to_dict(), index=99)
    bad = dict(result.to_dict()["grasps"][0])
    bad["joints"] = {"nope": 0.0}
    with pytest.raises(InvalidInputError, match="do not match the hand"):
        verify_hand(BOX, bad, "inspire")
    with pytest.raises(InvalidInputError, match="does not name its hand"):
        verify_hand(BOX, result.to_dict()["grasps"][0])
    with pytest.raises(InvalidInputError, match="positive number"):
        HandSimSettings(kp=-1.0)
    assert main(["verify", BOX, str(path), "--index", "9"]) == 2
    assert "out of range" in capsys.readouterr().err


def test_the_hand_stays_where_the_palm_pose_puts_it(result):
    """The simulation's fixed hand and the kinematic model agree on every fingertip (same FK)."""
    import mujoco

    from polydactyl.physics._model import _as_object
    from polydactyl.physics.hand import _build_sim

    g = result[0]
    m, qadr = _build_sim(_as_object(BOX), result.hand, g.palm_pose, 0.5, HandSimSettings(), True)
    d = mujoco.MjData(m)
    d.qpos[[qadr[n] for n in result.hand.joint_names]] = g.q
    mujoco.mj_kinematics(m, d)
    poses = result.hand.body_poses(g.q, g.palm_pose)
    for tip in result.hand.fingertips:
        assert np.allclose(d.xpos[m.body(tip).id], poses[tip][:3, 3], atol=1e-12)


def test_hand_grasps_in_a_dataset_and_verified_with_the_hand(tmp_path):
    """The hand:NAME task stores palm poses and joint targets; verify replays them with the hand."""
    pytest.importorskip("pyarrow")
    import pandas as pd
    import trimesh

    from polydactyl.dataset import DatasetOptions, build_dataset

    box = tmp_path / "box.stl"
    trimesh.creation.box(extents=(0.06, 0.05, 0.04)).export(box)
    out = tmp_path / "ds"
    build_dataset([str(box)], str(out), DatasetOptions(tasks=("hand:inspire", "verify"), top=2), workers=1)
    g = pd.read_parquet(out / "grasps")
    assert len(g) >= 1 and set(g["task"]) == {"hand:inspire"} and set(g["gripper"]) == {"inspire"}
    for _, r in g.iterrows():
        j = json.loads(r["joints"])
        assert len(j["names"]) == len(j["grasp"]) == len(j["pregrasp"]) == len(j["squeeze"]) == 12
        assert np.stack(list(r["pose"])).shape == (4, 4) and r["penetration"] <= 1e-3
        assert r["force_closure"] and r["verify_holds"] is not None
        assert (r["label"] == "positive") == bool(r["verify_holds"])
    # the stored configuration is the one hand_grasps returns for the same object and seed
    res = hand_grasps(str(box), "inspire", top=2)
    first = json.loads(g.sort_values("rank").iloc[0]["joints"])
    assert np.allclose(first["grasp"], res[0].q)


def test_hand_grasp_figure_and_page(result, tmp_path):
    pytest.importorskip("plotly")
    from polydactyl import load
    from polydactyl.viz.hands import plot_hand_grasp
    from polydactyl.viz.web import result_kind, view

    png = tmp_path / "h.png"
    plot_hand_grasp(load(BOX), result, str(png))
    assert png.stat().st_size > 10_000
    doc = {**result.to_dict(), "object": BOX}
    assert result_kind(doc) == "hand"
    fig = view(BOX, doc)
    meshes = [t for t in fig.data if t.type == "mesh3d" and (t.name or "").startswith("inspire")]
    assert len(meshes) == len(result) and meshes[0].visible is not False
    # the drawn hand is the hand in the grasp: its vertices are the model's geoms placed by FK
    parts = result.hand.triangles(result[0].q, result[0].palm_pose)
    assert len(meshes[0].x) == sum(len(v) for _, v, _ in parts)
    assert np.allclose(np.c_[meshes[0].x, meshes[0].y, meshes[0].z][: len(parts[0][1])], parts[0][1])


def _rest(hand_name, q, settings, steps=1500):
    """Where the servoed joints of a hand far from the object come to rest with targets ``q``."""
    import mujoco

    from polydactyl.hands import load_hand
    from polydactyl.physics._model import _as_object
    from polydactyl.physics.hand import _build_sim, _servo_targets

    h = load_hand(hand_name)
    far = np.eye(4)
    far[:3, 3] = [1.0, 0.0, 0.0]  # a metre away: nothing touches
    m, qadr = _build_sim(_as_object(BOX), h, far, 0.5, settings, True)
    d = mujoco.MjData(m)
    adr = [qadr[n] for n in h.joint_names]
    dofs = [int(m.jnt_dofadr[m.joint(n).id]) for n in h.joint_names]
    gains = m.actuator_gainprm[:, 0].copy()
    d.qpos[adr] = q
    d.ctrl[:] = _servo_targets(m, adr, dofs, gains, q, settings.compensate_springs)
    for _ in range(steps):
        mujoco.mj_step(m, d)
    return h, m, d.qpos[adr].copy()


def test_servos_compensate_the_hands_springs():
    """robosuite's Jaco couples each finger's joints with a tendon spring (stiffness 3 N/m, rest length 0.2,
    coefficients 0.4 and -0.4); uncompensated, a servo of stiffness kp rests where kp (target - q) equals
    the spring's torque. Compensated, every joint rests at its target."""
    pytest.importorskip("robosuite")
    from polydactyl.hands import load_hand

    h = load_hand("jaco3")
    q = h.project(0.5 * (h.lower + h.upper))
    _, _, rest = _rest("jaco3", q, HandSimSettings())
    assert np.abs(rest - q).max() < 0.02  # within the tendons' dry friction (0.4 x 0.4 / kp = 0.03)
    s = HandSimSettings(compensate_springs=False)
    _, m, off = _rest("jaco3", q, s)
    # the closed form: each finger's tendon length L = 0.4 (q_proximal - q_distal), torque -k L' (L - 0.2)
    for a, b in ((0, 1), (2, 3), (4, 5)):
        L = 0.4 * off[a] - 0.4 * off[b]
        tau = -3.0 * 0.4 * (L - 0.2)
        assert off[a] - q[a] == pytest.approx(tau / s.kp, abs=0.035)  # 0.035: the tendon's dry friction
        assert abs(off[a] - q[a]) > 0.03  # a real offset, which compensation removes


def test_every_hand_joint_gets_the_smallest_armature():
    pytest.importorskip("robosuite")
    _, m, _ = _rest("jaco3", load_hand_mid("jaco3"), HandSimSettings(armature=2e-3), steps=1)
    hinge = [j for j in range(m.njnt) if int(m.jnt_type[j]) == 3]
    assert hinge and all(m.dof_armature[m.jnt_dofadr[j]] == pytest.approx(2e-3) for j in hinge)
    _, m0, _ = _rest("jaco3", load_hand_mid("jaco3"), HandSimSettings(armature=0.0), steps=1)
    assert all(m0.dof_armature[m0.jnt_dofadr[j]] == 0.0 for j in hinge)  # robosuite's file gives none


def load_hand_mid(name):
    from polydactyl.hands import load_hand

    h = load_hand(name)
    return h.project(0.5 * (h.lower + h.upper))


def test_jaco_grasps_hold_with_inertia_under_its_fingertips():
    """The Jaco's 10 g fingertips: with the armature floor and spring compensation its certified grasps of
    the ellipsoid hold; with the file's weightless joints and springs the same grasps are squeezed out."""
    pytest.importorskip("robosuite")
    obj = "ellipsoid:0.03,0.025,0.02"
    res = hand_grasps(obj, "jaco3", top=3)
    assert len(res) >= 2
    held = [verify_hand(obj, res, index=i).holds for i in range(len(res))]
    assert all(held)
    bare = HandSimSettings(armature=0.0, compensate_springs=False)
    assert not any(verify_hand(obj, res, index=i, settings=bare).holds for i in range(len(res)))


@pytest.mark.slow
def test_the_approach_from_the_pregrasp_keeps_out_of_a_mug():
    """On pybullet's mug the Inspire hand's pregrasp at a quarter of the joint ranges opened its fingers
    2.4 mm into the mug, and MuJoCo threw the free mug before the fingers closed (0 of 3 held). The
    pregrasp is now the widest whose joint path stays out: checked here by MuJoCo's own collision of the
    posed hand with the mug's convex pieces along the path, and in the replay."""
    import mujoco
    import pybullet_data

    from polydactyl.objects import load
    from polydactyl.physics.hand import _build_sim

    mug = load(f"{pybullet_data.getDataPath()}/objects/mug.urdf")
    res = hand_grasps(mug, "inspire", top=3)
    assert len(res) >= 2
    h = res.hand
    for i, g in enumerate(res):
        m, adr = _build_sim(mug, h, g.palm_pose, 0.5, HandSimSettings(), True)
        d = mujoco.MjData(m)
        obj = {k for k in range(m.ngeom) if m.body(int(m.geom_bodyid[k])).name == "polydactyl:object"}
        for s in np.linspace(0.0, 1.0, 13):
            d.qpos[[adr[n] for n in h.joint_names]] = h.project(g.pregrasp + s * (g.q - g.pregrasp))
            mujoco.mj_forward(m, d)
            depth = max((-float(c.dist) for c in d.contact[: d.ncon] if {int(c.geom1), int(c.geom2)} & obj),
                        default=0.0)
            assert depth <= 1.2e-3, (i, s, depth)
        assert verify_hand(mug, res, index=i).holds, i
