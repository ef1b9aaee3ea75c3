"""Parallel-jaw poses checked with the gripper's own geometry (the Panda's MJCF; geometry="model")."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("robosuite")
pytest.importorskip("fcl")

from polydactyl.errors import InvalidInputError  # noqa: E402
from polydactyl.grippers import gripper_poses, load_gripper  # noqa: E402
from polydactyl.grippers.geometry import model_geometry  # noqa: E402

BOX = "box:0.05,0.04,0.03"


@pytest.fixture(scope="module")
def panda():
    return model_geometry("panda")


@pytest.fixture(scope="module")
def model_poses():
    return gripper_poses(BOX, "franka", geometry="model", rejected=60)


def _mujoco_depth(hand, q, model_pose, extents):
    """The deepest contact of the gripper model fixed at ``model_pose`` with a box (MuJoCo's collision)."""
    import mujoco

    spec = hand.mjspec(model_pose)
    body = spec.worldbody.add_body(name="object")  # free: MuJoCo skips contacts between two fixed bodies
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.5 * e for e in extents], name="object",
                  contype=1, conaffinity=1)
    m = spec.compile()
    d = mujoco.MjData(m)
    for name, v in zip(hand.joint_names, q, strict=True):
        d.qpos[m.joint(name).qposadr[0]] = v
    mujoco.mj_forward(m, d)
    obj = m.geom("object").id
    return max([-float(c.dist) for c in d.contact[: d.ncon] if obj in (int(c.geom1), int(c.geom2))],
               default=-np.inf)


def test_the_model_sets_the_stroke_and_the_gripper_frame(panda):
    """robosuite's Panda: 40 mm per finger slide; its pads' inner faces overlap 1 mm when closed."""
    assert panda.min_opening == 0.0 and panda.max_opening == pytest.approx(0.079, abs=1e-9)
    for w in (0.0, 0.02, 0.05, 0.079):
        q, _ = panda.at(w)
        assert q[0] == pytest.approx(-q[1], abs=1e-9)  # the two slides move alike
        assert q[0] == pytest.approx(0.5 * (w + 0.001), abs=1e-9)  # opening = 2 s - 1 mm
        d = panda.hand._forward(q)
        G = np.linalg.inv(panda.root(w))
        for i, sign in ((0, -1.0), (1, 1.0)):  # each pad's inner face at x = -+ w / 2 in the gripper frame
            b = panda.hand._tip_ids[i]
            face = panda._face[i] @ d.xmat[b].reshape(3, 3).T + d.xpos[b]
            local = (face - G[:3, 3]) @ G[:3, :3]
            assert np.allclose(local[:, 0], sign * 0.5 * w, atol=1e-9)
            assert np.allclose(0.5 * (local.min(0) + local.max(0))[1:], 0.0, atol=1e-9)  # centred on the TCP
    assert panda.tcp_offset() == pytest.approx(0.0934, abs=1e-6)  # robosuite's pad centres
    assert np.allclose(panda.pad_extent, [0.016, 0.016])


def test_model_poses_are_free_by_mujocos_collision_and_refused_ones_collide(model_poses, panda):
    """An independent check: MuJoCo's own collision of the posed Panda model with the box."""
    assert len(model_poses) > 100 and model_poses.settings["geometry"] == "model"
    ext = (0.05, 0.04, 0.03)
    rng = np.random.default_rng(0)
    for i in rng.choice(len(model_poses), 40, replace=False):
        p = model_poses[int(i)]
        assert p.joints is not None and p.model_pose is not None
        assert _mujoco_depth(panda.hand, p.joints, p.model_pose, ext) <= 1e-6
        # the pads, closed to the contacts' width, put their face centres on the contacts
        _, placed = panda.at(p.width)
        q, _ = panda.at(p.width)
        d = panda.hand._forward(q, p.pose @ panda.root(p.width))
        for j, b in enumerate(panda.hand._tip_ids):
            face = panda._face[j] @ d.xmat[b].reshape(3, 3).T + d.xpos[b]
            centre = 0.5 * (face.min(0) + face.max(0))
            assert np.linalg.norm(centre - p.contacts[j]) < 1e-6
    refused = [r for r, why in model_poses.rejected if why == "collides"]
    assert len(refused) >= 20
    collide = 0
    for r in refused:
        q, _ = panda.at(r.opening)
        collide += _mujoco_depth(panda.hand, q, r.pose @ panda.root(r.opening), ext) > 0
    assert collide == len(refused)


def test_poses_the_boxes_accept_can_collide_with_the_true_geometry(panda):
    """The spec's boxes come from the datasheet's outer dimensions; robosuite's finger meshes are thicker
    (26.5 mm across the closing axis, against the boxes' 20) and reach 12.8 mm past the TCP (the boxes 9):
    poses the boxes accept that the model refuses do collide, by MuJoCo's collision of the model."""
    boxes = gripper_poses(BOX, "franka", angles=12)
    model = gripper_poses(BOX, "franka", angles=12, geometry="model")
    key = lambda p: (tuple(np.round(p.contacts.ravel(), 9)), round(p.angle, 9))  # noqa: E731
    free = {key(p) for p in model}
    only_boxes = [p for p in boxes if key(p) not in free and p.opening <= panda.max_opening]
    assert len(only_boxes) > 50
    rng = np.random.default_rng(1)
    for i in rng.choice(len(only_boxes), 20, replace=False):
        p = only_boxes[int(i)]
        q, _ = panda.at(p.opening)
        assert _mujoco_depth(panda.hand, q, p.pose @ panda.root(p.opening), (0.05, 0.04, 0.03)) > 0
    assert boxes.settings["geometry"] == "boxes" and "model" not in boxes.settings


def test_model_geometry_refusals():
    spec = load_gripper("robotiq_2f85")
    assert spec.model is None
    with pytest.raises(InvalidInputError, match="names no kinematic model"):
        gripper_poses(BOX, "robotiq_2f85", geometry="model")
    with pytest.raises(InvalidInputError, match="geometry must be"):
        gripper_poses(BOX, "franka", geometry="cad")
    with pytest.raises(InvalidInputError, match="two"):
        model_geometry("inspire")
    d = {**load_gripper("franka").to_dict(), "model": 3}
    with pytest.raises(InvalidInputError, match="model must be"):
        load_gripper(d)


def test_the_shake_test_closes_the_model_itself(model_poses):
    """The Panda MJCF, posed by the model pose and closed by the spec's 70 N per finger, holds the box through
    the lift, shakes and twists. Made of something 20 times denser than water (1.2 kg, 11.8 N), it is still
    held at 70 N (friction up to 2 mu F = 70 N) and drops at 5 N per finger (at most 5 N of friction; the
    file's finger joints also have 1 N of dry friction)."""
    from polydactyl.physics import ShakeSettings, shake_test

    p = model_poses[0]
    r = shake_test(BOX, p, "franka", geometry="model")
    assert r.held and r.slip < 0.01, r
    assert r.mass == pytest.approx(500 * 0.05 * 0.04 * 0.03)
    heavy = ShakeSettings(density=20_000.0)
    assert shake_test(BOX, p, "franka", geometry="model", settings=heavy).held
    weak = shake_test(BOX, p, "franka", geometry="model",
                      settings=ShakeSettings(density=20_000.0, grip_force=5.0))
    assert not weak.held and weak.stage in ("hold", "lift"), weak
    with pytest.raises(InvalidInputError, match="geometry must be"):
        shake_test(BOX, p, "franka", geometry="cad")
