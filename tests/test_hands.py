"""Kinematic hands (polydactyl.hands): loading through MuJoCo, kinematics, couplings, inverse kinematics."""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("mujoco")

from polydactyl.errors import InvalidInputError, MissingDependencyError  # noqa: E402
from polydactyl.hands import BUILTIN_HANDS, load_hand  # noqa: E402
from polydactyl.hands.model import builtin_path  # noqa: E402

EXPECTED = {"shadow": (24, 5), "inspire": (12, 5), "fourier": (11, 5), "jaco3": (6, 3), "panda": (2, 2)}


@pytest.fixture(scope="module")
def hands():
    return {n: load_hand(n) for n in EXPECTED}


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def test_builtin_hands_load_with_their_joints_and_fingertips(hands):
    assert set(BUILTIN_HANDS) == set(EXPECTED)
    for name, (n_joints, n_tips) in EXPECTED.items():
        h = hands[name]
        assert h.n_joints == n_joints and h.n_fingertips == n_tips, name
        assert np.all(h.lower < h.upper)
        assert h.within_limits(h.open_q) and h.coupling_residual(h.open_q) < 1e-9
        assert np.allclose(np.linalg.norm(h.press, axis=1), 1.0)
        json.dumps(h.to_dict())  # the description is JSON
        assert os.path.exists(h.path)
    # the Shadow hand's distal couplings (fixed tendons pinned to a narrow range) are read as equalities
    sh = hands["shadow"]
    assert len(sh.coupling) == 4 and all("J1c" in c for c in sh.coupling_names)
    assert sh.to_dict()["degrees_of_freedom"] == 20
    # the Jaco gripper's couplings contradict its joint limits in the shipped model: said, not enforced
    assert len(hands["jaco3"].warnings) == 3 and "never allow" in hands["jaco3"].warnings[0]


def test_jacobians_match_finite_differences(hands):
    rng = np.random.default_rng(3)
    for name, h in hands.items():
        q = h.project(rng.uniform(h.lower, h.upper))
        jp, _ = h.jacobians(q)
        P0, _ = h.fingertip_frames(q)
        eps = 1e-6
        for j in range(h.n_joints):
            dq = np.zeros(h.n_joints)
            dq[j] = eps
            P1, _ = h.fingertip_frames(q + dq)
            assert np.allclose((P1 - P0) / eps, jp[:, :, 6 + j], atol=1e-4), (name, j)
        # the hand frame's translation moves every pad point by the same amount
        assert np.allclose(jp[:, :, :3], np.eye(3)[None], atol=1e-12)


def test_ik_reaches_reachable_targets_within_limits_and_couplings(hands):
    rng = np.random.default_rng(0)
    for name, h in hands.items():
        reached = 0
        for _ in range(6):
            q = h.project(rng.uniform(h.lower, h.upper))
            P, _ = h.fingertip_frames(q)
            r = h.ik(P, free_pose=False, tol=5e-4)
            if r:
                reached += 1
                P2, _ = h.fingertip_frames(r.q, r.pose)
                assert np.linalg.norm(P2 - P, axis=1).max() <= 5e-4
                assert h.within_limits(r.q, tol=1e-9), name
                assert h.coupling_residual(r.q) < 1e-8, name
        assert reached >= 5, name  # a local method from the middle of the limits: nearly always


def test_ik_refuses_unreachable_targets(hands):
    for name, h in hands.items():
        far = np.full((h.n_fingertips, 3), 1.0)
        r = h.ik(far, free_pose=False)
        assert not r and r.reason.startswith("unreachable"), name
        # two fingertips asked to be 1 m apart: beyond any hand here even with a free palm
        r = h.ik(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]), fingers=[0, 1])
        assert not r and r.position_error.max() > 0.1


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_ik_with_a_free_palm_is_invariant_under_rigid_motion(hands, seed):
    h = hands["inspire"]
    rng = np.random.default_rng(seed)
    q = h.project(rng.uniform(h.lower, h.upper))
    P, D = h.fingertip_frames(q)
    T = np.eye(4)
    T[:3, :3] = _rotation(rng)
    T[:3, 3] = rng.normal(size=3)
    P2 = P @ T[:3, :3].T + T[:3, 3]
    D2 = D @ T[:3, :3].T
    r1 = h.ik(P, normals=D, fingers=range(len(P)))
    r2 = h.ik(P2, normals=D2, pose0=T)  # the same problem seen from another frame, started alike
    assert bool(r1) == bool(r2)
    if r1:
        assert np.allclose(r1.q, r2.q, atol=1e-5)
        assert np.allclose(T @ r1.pose, r2.pose, atol=1e-5)


def test_ik_with_normals_turns_the_pads_onto_them(hands):
    h = hands["shadow"]
    rng = np.random.default_rng(5)
    q = h.project(rng.uniform(h.lower, h.upper))
    P, D = h.fingertip_frames(q)
    r = h.ik(P[:3], fingers=[0, 1, 2], normals=D[:3], angle_tol=math.radians(5))
    assert r and r.angle_error.max() <= math.radians(5)


URDF = """<?xml version="1.0"?>
<robot name="twofinger">
  <link name="base"><visual><geometry><box size="0.06 0.02 0.02"/></geometry></visual>
    <collision><geometry><box size="0.06 0.02 0.02"/></geometry></collision>
    <inertial><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4"
      ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="left">
    <collision><origin xyz="0 0 0.03"/><geometry><box size="0.01 0.01 0.06"/></geometry></collision>
    <inertial><mass value="0.02"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5"
      ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="right">
    <collision><origin xyz="0 0 0.03"/><geometry><box size="0.01 0.01 0.06"/></geometry></collision>
    <inertial><mass value="0.02"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5"
      ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j_left" type="revolute"><parent link="base"/><child link="left"/><origin xyz="-0.03 0 0.01"/>
    <axis xyz="0 1 0"/><limit lower="-0.3" upper="0.8" effort="1" velocity="1"/></joint>
  <joint name="j_right" type="revolute"><parent link="base"/><child link="right"/><origin xyz="0.03 0 0.01"/>
    <axis xyz="0 1 0"/><limit lower="-0.8" upper="0.3" effort="1" velocity="1"/></joint>
</robot>
"""


def test_a_users_urdf_hand_loads_with_leaf_fingertips(tmp_path):
    path = tmp_path / "twofinger.urdf"
    path.write_text(URDF)
    h = load_hand(path)
    assert h.joint_names == ("j_left", "j_right") and set(h.fingertips) == {"left", "right"}
    assert np.allclose(h.lower, [-0.3, -0.8]) and np.allclose(h.upper, [0.8, 0.3])
    # closing turns the fingers towards each other: left about +y, right about -y
    i_left = h.fingertips.index("left")
    assert h.closing[h.joint_names.index("j_left")] == 1.0
    assert h.closing[h.joint_names.index("j_right")] == -1.0
    P, D = h.fingertip_frames(h.open_q)
    other = 1 - i_left
    assert D[i_left] @ (P[other] - P[i_left]) > 0  # each pad presses towards the other finger


def test_refusals_name_the_problem(tmp_path, monkeypatch):
    grippers = os.path.dirname(builtin_path("panda"))
    with pytest.raises(InvalidInputError, match="repeated name"):
        load_hand(os.path.join(grippers, "robotiq_gripper_85.xml"))
    with pytest.raises(InvalidInputError, match="built-in name"):
        load_hand(tmp_path / "nope.xml")
    h = load_hand("panda")
    with pytest.raises(InvalidInputError, match="has no body"):
        load_hand(builtin_path("panda"), fingertips=["nope"])
    with pytest.raises(InvalidInputError, match="2 joints"):
        h.fingertip_frames([0.0])
    with pytest.raises(InvalidInputError, match="missing"):
        h.joints({"finger_joint1": 0.0})
    import importlib.util

    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None)
    with pytest.raises(MissingDependencyError, match=r"pip install 'polydactyl\[hands\]'"):
        load_hand("shadow")


def _self_contacts(h, margin=0.0):
    """The hand's own contacts deeper than ``margin``, as IK ``avoid`` hits naming both bodies."""
    import mujoco

    m = h.model

    def hits(d):
        mujoco.mj_collision(m, d)
        rows = [(int(m.geom_bodyid[c.geom2]), int(m.geom_bodyid[c.geom1]), np.array(c.pos), -c.dist - margin,
                 np.array(c.frame[:3])) for c in d.contact[: d.ncon] if -c.dist > margin]
        if not rows:
            return (np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)),
                    np.zeros(0, dtype=np.int64))
        b2, b1, p, dep, n = zip(*rows, strict=True)
        return np.array(b2), np.array(p), np.array(dep), np.array(n), np.array(b1)

    return hits


def test_self_contact_depth_rows_match_finite_differences_and_ik_separates_the_fingers(hands):
    """Shadow's first and middle fingers abducted into each other (their proximal links 2.4 mm deep): the
    Jacobian rows of a hand-hand contact's depth (both bodies move) match finite differences of MuJoCo's
    own contact distance, and the IK with those rows as its avoid term separates the fingers while the
    thumb stays on its target."""
    import mujoco

    h = hands["shadow"]
    m, d = h.model, h._data
    q = h.project(0.5 * (h.lower + h.upper))
    q[2], q[6] = 0.2, 0.35  # FFJ3, MFJ3: the two fingers' abductions towards each other
    hits = _self_contacts(h)
    qp = h.qpos(q, np.eye(4))
    d.qpos[:] = qp
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    H = hits(d)
    ff, mf = m.body("robot0:ffproximal").id, m.body("robot0:mfproximal").id
    pair = [i for i in range(len(H[0])) if {int(H[0][i]), int(H[4][i])} == {ff, mf}]
    assert len(pair) == 1 and H[2][pair[0]] > 1e-3
    rows = h._depth_rows(qp, H, here=True)
    step = 1e-6
    for j in (2, 3, 6, 7):
        q2 = q.copy()
        q2[j] += step
        d.qpos[:] = h.qpos(q2, np.eye(4))
        mujoco.mj_kinematics(m, d)
        H2 = hits(d)
        k = [t for t in range(len(H2[0])) if {int(H2[0][t]), int(H2[4][t])} == {ff, mf}]
        assert (H2[2][k[0]] - H[2][pair[0]]) / step == pytest.approx(rows[pair[0], 6 + j], rel=1e-4, abs=1e-7)

    class Avoid:
        def __init__(self):
            self.f = _self_contacts(h, 1e-4)

        def __call__(self, qq, pose):
            d.qpos[:] = h.qpos(qq, pose)
            mujoco.mj_kinematics(m, d)
            return self.f(d)

    P, _ = h.fingertip_frames(q)
    r = h.ik(P[:1], fingers=[0], q0=q, free_pose=False, avoid=Avoid(), max_iter=100)
    assert r and r.position_error.max() <= 5e-4
    d.qpos[:] = h.qpos(r.q, np.eye(4))
    mujoco.mj_fwdPosition(m, d)
    assert max([-c.dist for c in d.contact[: d.ncon]] + [0.0]) <= 2e-4
    assert h.within_limits(r.q)
