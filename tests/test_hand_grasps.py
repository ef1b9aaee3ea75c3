"""Dexterous grasps for kinematic hands (polydactyl.hands.hand_grasps), checked independently."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("mujoco")

from click.testing import CliRunner  # noqa: E402

import polydactyl as pd  # noqa: E402
from polydactyl.cli import cli  # noqa: E402
from polydactyl.errors import InvalidInputError  # noqa: E402
from polydactyl.hands import hand_grasps, load_hand  # noqa: E402
from polydactyl.hands.model import _geom_points  # noqa: E402

HALF = np.array([0.03, 0.025, 0.02])
BOX = "box:0.06,0.05,0.04"


@pytest.fixture(scope="module")
def result():
    return hand_grasps(BOX, "inspire", top=3, contact_sets=8)


def _box_depth(points: np.ndarray) -> float:
    """How deep points go into the box (analytic: the box is centred at the origin)."""
    inside = np.all(np.abs(points) < HALF, axis=1)
    if not inside.any():
        return 0.0
    return float(np.max(np.min(HALF - np.abs(points[inside]), axis=1)))


def test_every_returned_grasp_satisfies_its_constraints(result):
    h = result.hand
    assert len(result) >= 1
    m = h.model
    geoms = [g for g in range(m.ngeom) if m.geom_contype[g] or m.geom_conaffinity[g]]
    for g in result:
        assert h.within_limits(g.q) and h.coupling_residual(g.q) < 1e-8
        assert h.within_limits(g.pregrasp) and h.within_limits(g.squeeze)
        # contacts on the box's surface, with its faces' inward normals
        on_face = np.isclose(np.abs(g.points), HALF, atol=1e-9).any(axis=1)
        assert on_face.all() and np.all(np.abs(g.points) <= HALF + 1e-9)
        # every contact touched by its fingertip's collision geometry (within 1 mm), checked from the model
        body = h.body_poses(g.q, g.palm_pose)
        for p, link in zip(g.points, g.fingers, strict=True):
            T = body[link]
            pts = [_geom_points(m, gi) @ T[:3, :3].T + T[:3, 3] for gi in geoms
                   if m.body(m.geom_bodyid[gi]).name == link]
            assert np.linalg.norm(np.concatenate(pts) - p, axis=1).min() <= 1e-3
        # no hand geometry inside the box, by the box's own inequalities on every geom's points
        depth = 0.0
        for gi in geoms:
            T = body[m.body(m.geom_bodyid[gi]).name]
            depth = max(depth, _box_depth(_geom_points(m, gi) @ T[:3, :3].T + T[:3, 3]))
        assert depth <= 1e-3 + 1e-9 and g.penetration <= 1e-3
        # the approach too: the straight joint path from the pregrasp stays out of the box (the same
        # inequalities, at configurations between the eight the synthesis checks)
        assert np.any(np.abs(g.pregrasp - g.q) > 1e-3)  # it does open
        for s in (0.0, 0.3, 0.55, 0.8, 0.95):
            qs = h.project(g.pregrasp + s * (g.q - g.pregrasp))
            body_s = h.body_poses(qs, g.palm_pose)
            depth = max(_box_depth(_geom_points(m, gi) @ body_s[m.body(m.geom_bodyid[gi]).name][:3, :3].T
                                   + body_s[m.body(m.geom_bodyid[gi]).name][:3, 3]) for gi in geoms)
            assert depth <= 1e-3 + 1e-9
        # the certificate, re-decided by an independent method (Qhull's hull of the pyramids' wrenches)
        assert g.force_closure
        e = pd.epsilon(g.points, g.normals, 0.5, method="qhull", torque_reference=[0, 0, 0],
                       torque_scale=float(np.linalg.norm(HALF)))
        assert e.value > 0 and abs(e.value - g.epsilon) <= 1e-6 * max(1.0, g.epsilon)


def test_results_are_deterministic_and_ranked(result):
    again = hand_grasps(BOX, "inspire", top=3, contact_sets=8)
    assert [g.epsilon for g in again] == [g.epsilon for g in result]
    assert all(np.array_equal(a.q, b.q) for a, b in zip(again, result, strict=True))
    eps = [g.epsilon for g in result]
    assert eps == sorted(eps, reverse=True)
    doc = result.to_dict()
    json.dumps(doc)
    assert set(doc["grasps"][0]["joints"]) == set(result.hand.joint_names)


def test_cli_grasp_matches_the_library(result):
    r = CliRunner().invoke(cli, ["grasp", BOX, "--hand", "inspire", "--top", "3", "--contact-sets", "8",
                                 "--json"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    assert [g["epsilon"] for g in doc["grasps"]] == [g.epsilon for g in result]
    r = CliRunner().invoke(cli, ["hands", "--json"])
    assert r.exit_code == 0 and {h["name"] for h in json.loads(r.output)["hands"]} >= {"shadow", "inspire"}


def test_refusals():
    with pytest.raises(InvalidInputError, match="parallel-jaw"):
        hand_grasps(BOX, "panda")
    with pytest.raises(InvalidInputError, match="fingers must be"):
        hand_grasps(BOX, load_hand("jaco3"), fingers=4)
    with pytest.raises(InvalidInputError, match="mu must be"):
        hand_grasps(BOX, "inspire", mu=0.0)
    with pytest.raises(InvalidInputError, match="contacts must be"):
        hand_grasps(BOX, "inspire", contacts="nope")


def test_pushing_angles_match_the_pad_motions_measured_by_finite_differences():
    """A finger's pushing directions are its pad's motions under its own joints (couplings kept): measured by
    moving each reduced coordinate a little and watching the pad, independently of the Jacobians."""
    from polydactyl.hands.grasps import _push_angles

    h = load_hand("inspire")
    rng = np.random.default_rng(3)
    q = h.project(h.lower + rng.uniform(0.2, 0.8, h.n_joints) * (h.upper - h.lower))
    pose = np.eye(4)
    P0, _ = h.fingertip_frames(q, pose)
    B = h._basis
    for i in range(h.n_fingertips):
        own = h._joint_tip == i
        moves = []
        for c in range(B.shape[1]):
            dq = np.where(own, B[:, c], 0.0)
            if np.abs(dq).max() < 1e-12:
                continue
            P1, _ = h.fingertip_frames(q + 1e-6 * dq, pose)
            moves.append((P1[i] - P0[i]) / 1e-6)
        M = np.array(moves).T
        U, sv, _ = np.linalg.svd(M, full_matrices=False)
        span = U[:, sv > 1e-6 * sv.max()]
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        expect = np.arccos(min(1.0, np.linalg.norm(span.T @ n)))
        got = _push_angles(h, q, pose, [i], n[None])[0]
        assert got == pytest.approx(expect, abs=1e-4)
    # along a finger's own motion the angle is 0, either way (it can push or pull), across it 90 degrees
    jp, _ = h.jacobians(q, pose)
    v = jp[1][:, 6:] @ np.where(h._joint_tip == 1, B @ np.ones(B.shape[1]), 0.0)
    v /= np.linalg.norm(v)
    assert _push_angles(h, q, pose, [1], v[None])[0] == pytest.approx(0.0, abs=1e-6)
    assert _push_angles(h, q, pose, [1], -v[None])[0] == pytest.approx(0.0, abs=1e-6)


def test_shadow_fingers_drawn_into_each_other_are_polished_apart():
    """On a 5 cm cube the Shadow hand's first and middle fingers, drawn onto contacts across it, closed into
    each other (41 of 48 attempts were rejected as self-colliding, none returned); an IK polish with the
    hand's own contacts in its avoid term separates them. Every returned grasp is free of self-collision by
    MuJoCo's collision of the hand model, checked here directly."""
    import mujoco

    res = hand_grasps("box:0.05,0.05,0.05", "shadow", top=3, contact_sets=6)
    assert len(res) >= 1
    h = res.hand
    m, d = h.model, h._data
    for g in res:
        d.qpos[:] = h.qpos(g.q, g.palm_pose)
        mujoco.mj_fwdPosition(m, d)
        assert max([-c.dist for c in d.contact[: d.ncon]] + [0.0]) <= 1e-3
        assert h.within_limits(g.q) and g.force_closure
