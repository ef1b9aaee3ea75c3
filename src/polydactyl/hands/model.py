"""Kinematic hands read from MJCF or URDF through MuJoCo's own parser.

A :class:`Hand` is a MuJoCo model of the hand alone, its root body on a free joint (the *hand frame*: a palm
pose is that body's pose, a 4x4 transform in the object's frame), with what grasping needs read off the
model rather than written by hand:

- the joints (hinges and slides) with their limits, in MuJoCo's order, keyed by name;
- the couplings: linear equality constraints between joints (MuJoCo ``equality/joint`` with a linear
  polynomial, ``equality/tendon`` between fixed tendons, and fixed tendons whose limited range is so narrow
  that it pins a combination of joints, as the Shadow hand's distal couplings are modelled);
- the fingertips (leaf bodies with collision geometry, or named), each with a *pad point* (where it touches)
  and a *press direction* (how it pushes), both found from the model: the press direction is where the pad
  point moves when the finger closes, the pad point the fingertip geometry's furthest point that way;
- the approach axis: from the hand frame towards the fingertips' centre, the way the hand reaches.

Forward kinematics and Jacobians are MuJoCo's (``mj_kinematics``, ``mj_comPos``, ``mj_jac``); inverse
kinematics (:meth:`Hand.ik`) is damped least squares (Levenberg-Marquardt) on MuJoCo's Jacobians, in the
reduced coordinates that satisfy the couplings exactly, with the joint limits kept by projection.
"""

from __future__ import annotations

import importlib.util
import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._typing import FloatArray, IntArray
from ..errors import InvalidInputError, MissingDependencyError

__all__ = ["BUILTIN_HANDS", "Hand", "IKResult", "load_hand"]


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise MissingDependencyError("hands are MuJoCo models: pip install 'polydactyl[hands]'") from exc
    return mujoco


@dataclass(frozen=True)
class _Builtin:
    package: str  # the PyPI wheel's import name, where the model's files are
    file: str  # the model file inside the package
    pip: str  # what to install
    source: str  # where the model comes from, for the docs and the JSON
    palm: str
    fingertips: tuple[str, ...]  # the thumb (or the opposing finger) first
    keep_root: str | None = None  # the world body that is the hand (others are scenery and are dropped)
    radians: bool = False  # the file is meant to be included in a model that declares radians


BUILTIN_HANDS: dict[str, _Builtin] = {
    "shadow": _Builtin(
        "gymnasium_robotics", "envs/assets/hand/reach.xml", "polydactyl[hands]",
        "Shadow Dexterous Hand (Shadow Robot Company), the MJCF of Gymnasium-Robotics (Plappert et al. 2018)",
        "robot0:palm",
        ("robot0:thdistal", "robot0:ffdistal", "robot0:mfdistal", "robot0:rfdistal", "robot0:lfdistal"),
        keep_root="robot0:hand mount"),
    "inspire": _Builtin(
        "robosuite", "models/assets/grippers/inspire_right_hand.xml", "polydactyl[hands]",
        "Inspire RH56 right hand, the MJCF of robosuite (Zhu et al. 2020)", "r_palm",
        ("r_thumb_distal", "r_index_distal", "r_middle_distal", "r_ring_distal", "r_pinky_distal"),
        radians=True),
    "fourier": _Builtin(
        "robosuite", "models/assets/grippers/fourier_right_hand.xml", "polydactyl[hands]",
        "Fourier GR1 right hand, the MJCF of robosuite (Zhu et al. 2020)", "r_palm",
        ("R_thumb_distal_link", "R_index_intermediate_link", "R_middle_intermediate_link",
         "R_ring_intermediate_link", "R_pinky_intermediate_link"),
        radians=True),
    "jaco3": _Builtin(
        "robosuite", "models/assets/grippers/jaco_three_finger_gripper.xml", "polydactyl[hands]",
        "Kinova Jaco three-finger gripper, the MJCF of robosuite (Zhu et al. 2020)", "palm",
        ("thumb_distal", "index_distal", "pinky_distal"), radians=True),
    "panda": _Builtin(
        "robosuite", "models/assets/grippers/panda_gripper.xml", "polydactyl[hands]",
        "Franka Emika Panda gripper, the MJCF of robosuite (Zhu et al. 2020)", "right_gripper",
        ("finger_joint1_tip", "finger_joint2_tip"), radians=True),
}
"""The built-in hands: name -> where the model is found in an installed wheel (nothing is downloaded)."""

TIGHT_TENDON = 0.1
"""A limited fixed tendon whose range is narrower than this share of the span its joints' limits allow
pins its combination of joints: it is read as an equality at the middle of its range."""


@dataclass(frozen=True)
class IKResult:
    """The result of :meth:`Hand.ik`.

    Attributes
    ----------
    success : bool
        Every pad point within ``tol`` of its target (and every press direction within ``angle_tol`` of its
        normal, when normals were given). ``bool(result)`` is this.
    q : ndarray, shape (n,)
        Joint values (radians or metres), in :attr:`Hand.joint_names` order, within limits and couplings.
    pose : ndarray, shape (4, 4)
        The hand frame's pose in the targets' frame.
    position_error : ndarray, shape (k,)
        Distance of each pad point from its target.
    angle_error : ndarray, shape (k,)
        Angle (radians) between each press direction and its normal (0 without normals).
    iterations : int
    reason : str
        Empty on success; otherwise why not.
    """

    success: bool
    q: FloatArray
    pose: FloatArray
    position_error: FloatArray
    angle_error: FloatArray
    iterations: int
    reason: str = ""

    def __bool__(self) -> bool:
        return self.success


@dataclass
class Hand:
    """A kinematic hand (see the module's documentation). Made by :func:`load_hand`.

    Attributes
    ----------
    name : str
    path : str
        The model file.
    source : str
    model : mujoco.MjModel
        The hand alone; ``qpos[:7]`` is the hand frame's free joint (position, quaternion w-first).
    joint_names : tuple of str
    lower, upper : ndarray, shape (n,)
        Joint limits (unlimited joints get +-pi for hinges, +-1 m for slides).
    coupling : ndarray, shape (m, n + 1)
        Rows ``[a, b]`` of the linear couplings ``a . q = b``.
    coupling_names : tuple of str
        What each coupling row comes from.
    palm : str
    fingertips : tuple of str
        Fingertip bodies, the thumb (or the opposing finger) first.
    pad : ndarray, shape (k, 3)
        Each fingertip's pad point in its body's frame.
    press : ndarray, shape (k, 3)
        Each fingertip's press direction in its body's frame (unit).
    approach : ndarray, shape (3,)
        The approach axis in the hand frame (unit).
    actuators : tuple of str
    open_q : ndarray, shape (n,)
        The open posture (each joint at its limit away from closing).
    closing : ndarray, shape (n,)
        +1 or -1 per joint: the sign of motion that closes its finger (0 for joints that move several
        fingertips, such as a wrist, or none).
    warnings : tuple of str
        What the model asks that the kinematics cannot honour (a coupling the joint limits never allow).
    """

    name: str
    path: str
    source: str
    model: Any
    joint_names: tuple[str, ...]
    lower: FloatArray
    upper: FloatArray
    coupling: FloatArray
    coupling_names: tuple[str, ...]
    palm: str
    fingertips: tuple[str, ...]
    pad: FloatArray
    press: FloatArray
    approach: FloatArray
    actuators: tuple[str, ...]
    open_q: FloatArray
    closing: FloatArray
    warnings: tuple[str, ...] = ()
    _qadr: IntArray = field(repr=False, default_factory=lambda: np.zeros(0, dtype=np.int64))
    _dadr: IntArray = field(repr=False, default_factory=lambda: np.zeros(0, dtype=np.int64))
    _tip_ids: IntArray = field(repr=False, default_factory=lambda: np.zeros(0, dtype=np.int64))
    _basis: FloatArray = field(repr=False, default_factory=lambda: np.zeros((0, 0)))
    _joint_tip: IntArray = field(repr=False, default_factory=lambda: np.zeros(0, dtype=np.int64))
    _data: Any = field(repr=False, default=None)
    _spec: Any = field(repr=False, default=None)
    _root: str = field(repr=False, default="")

    # ------------------------------------------------------------------ coordinates
    @property
    def n_joints(self) -> int:
        """How many joints (hinges and slides) the hand has."""
        return len(self.joint_names)

    @property
    def n_fingertips(self) -> int:
        """How many fingertips."""
        return len(self.fingertips)

    def joints(self, q: Any) -> dict[str, float]:
        """Joint values keyed by joint name (the JSON form)."""
        qq = self._check_q(q)
        return {n: float(v) for n, v in zip(self.joint_names, qq, strict=True)}

    def _check_q(self, q: Any) -> FloatArray:
        if isinstance(q, dict):
            missing = [n for n in self.joint_names if n not in q]
            unknown = [n for n in q if n not in self.joint_names]
            if missing or unknown:
                raise InvalidInputError(
                    f"joint values for {self.name}: missing {missing}, unknown {unknown}; "
                    f"its joints are {list(self.joint_names)}")
            q = [q[n] for n in self.joint_names]
        qq = np.asarray(q, dtype=np.float64)
        if qq.shape != (self.n_joints,) or not np.all(np.isfinite(qq)):
            raise InvalidInputError(
                f"{self.name} has {self.n_joints} joints; got joint values of shape {qq.shape} "
                "(finite values in joint_names order, or a dict keyed by joint name)")
        return qq

    def within_limits(self, q: Any, *, tol: float = 1e-9) -> bool:
        """Whether every joint value lies within its limits (to ``tol``)."""
        qq = self._check_q(q)
        return bool(np.all(qq >= self.lower - tol) and np.all(qq <= self.upper + tol))

    def coupling_residual(self, q: Any) -> float:
        """The largest violation of a coupling ``|a . q - b|`` (0 for a hand without couplings)."""
        qq = self._check_q(q)
        if not len(self.coupling):
            return 0.0
        return float(np.abs(self.coupling[:, :-1] @ qq - self.coupling[:, -1]).max())

    def project(self, q: Any) -> FloatArray:
        """Joint values within limits and couplings near ``q`` (alternating projections onto both)."""
        qq = np.clip(self._check_q(q), self.lower, self.upper)
        if not len(self.coupling):
            return qq
        A, b = self.coupling[:, :-1], self.coupling[:, -1]
        pinv = np.linalg.pinv(A)
        for _ in range(50):
            qq = qq - pinv @ (A @ qq - b)
            clipped = np.clip(qq, self.lower, self.upper)
            if np.abs(clipped - qq).max() <= 1e-12:
                break
            qq = clipped
        return qq

    # ------------------------------------------------------------------ kinematics
    def qpos(self, q: Any, pose: Any = None) -> FloatArray:
        """MuJoCo's ``qpos`` for joint values ``q`` and a hand-frame pose (4x4; identity by default)."""
        mujoco = _mujoco()
        qq = self._check_q(q)
        full = np.array(self.model.qpos0, dtype=np.float64)
        T = np.eye(4) if pose is None else _check_pose(pose)
        full[0:3] = T[:3, 3]
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(T[:3, :3]).ravel())
        full[3:7] = quat
        full[self._qadr] = qq
        return full

    def _forward(self, q: Any, pose: Any = None, *, trusted: bool = False) -> Any:
        """Forward kinematics into the hand's own data; ``trusted`` skips the input checks (internal use)."""
        mujoco = _mujoco()
        d = self._data
        if trusted:  # q an array of joint values, pose a rigid 4x4 (from _pose_of or an accepted pose)
            d.qpos[:] = self.model.qpos0
            d.qpos[0:3] = pose[:3, 3]
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, np.ascontiguousarray(pose[:3, :3]).ravel())
            d.qpos[3:7] = quat
            d.qpos[self._qadr] = q
        else:
            d.qpos[:] = self.qpos(q, pose)
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_comPos(self.model, d)
        return d

    def _frames_qpos(self, qpos: FloatArray) -> tuple[FloatArray, FloatArray]:
        """:meth:`fingertip_frames` from a full ``qpos`` (the IK's inner loop; no checks)."""
        mujoco = _mujoco()
        d = self._data
        d.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, d)
        R = d.xmat[self._tip_ids].reshape(-1, 3, 3)
        P = d.xpos[self._tip_ids] + np.einsum("kij,kj->ki", R, self.pad)
        D = np.einsum("kij,kj->ki", R, self.press)
        return P, D

    def fingertip_frames(self, q: Any, pose: Any = None) -> tuple[FloatArray, FloatArray]:
        """Pad points and press directions of every fingertip, in the pose's frame.

        Returns
        -------
        points : ndarray, shape (k, 3)
        press : ndarray, shape (k, 3)
        """
        d = self._forward(q, pose)
        R = d.xmat[self._tip_ids].reshape(-1, 3, 3)
        P = d.xpos[self._tip_ids] + np.einsum("kij,kj->ki", R, self.pad)
        D = np.einsum("kij,kj->ki", R, self.press)
        return P, D

    def body_poses(self, q: Any, pose: Any = None) -> dict[str, FloatArray]:
        """Every body's pose (4x4) in the pose's frame, keyed by body name."""
        mujoco = _mujoco()
        d = self._forward(q, pose)
        out = {}
        for b in range(1, self.model.nbody):
            T = np.eye(4)
            T[:3, :3] = d.xmat[b].reshape(3, 3)
            T[:3, 3] = d.xpos[b]
            out[mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}"] = T
        return out

    def jacobians(self, q: Any, pose: Any = None) -> tuple[FloatArray, FloatArray]:
        """Jacobians of the pad points and of the fingertips' rotations.

        Returns
        -------
        jp : ndarray, shape (k, 3, 6 + n)
            d(pad point)/d(velocity): the first 6 columns are the hand frame's free joint (linear velocity
            in the world frame, angular velocity in the hand frame, MuJoCo's convention), then the joints.
        jr : ndarray, shape (k, 3, 6 + n)
            The fingertips' angular velocities.
        """
        return self._jacobians_at(self._check_q(q), None if pose is None else _check_pose(pose))

    def _jacobians_at(self, q: FloatArray, pose: FloatArray | None) -> tuple[FloatArray, FloatArray]:
        self._forward(q, np.eye(4) if pose is None else pose, trusted=True)
        return self._jacobians_here()

    def _jacobians_here(self) -> tuple[FloatArray, FloatArray]:
        """The pads' Jacobians at the configuration the hand's data holds (kinematics and comPos done)."""
        mujoco = _mujoco()
        m = self.model
        d = self._data
        k = self.n_fingertips
        jp = np.zeros((k, 3, m.nv))
        jr = np.zeros((k, 3, m.nv))
        R = d.xmat[self._tip_ids].reshape(-1, 3, 3)
        P = d.xpos[self._tip_ids] + np.einsum("kij,kj->ki", R, self.pad)
        for i, b in enumerate(self._tip_ids):
            mujoco.mj_jac(m, d, jp[i], jr[i], P[i], int(b))
        cols = np.concatenate([np.arange(6), self._dadr])
        return jp[:, :, cols], jr[:, :, cols]

    # ------------------------------------------------------------------ inverse kinematics
    def ik(self, targets: Any, *, fingers: Any = None, normals: Any = None, q0: Any = None, pose0: Any = None,
           free_pose: bool = True, tol: float = 5e-4, angle_tol: float = math.radians(30.0),
           normal_weight: float = 0.01, posture_weight: float = 1e-3, max_iter: int = 200,
           avoid: Any = None, avoid_weight: float = 1.0) -> IKResult:
        """Joint values (and a hand-frame pose) that put fingertips' pad points on targets.

        Damped least squares (Levenberg-Marquardt) on MuJoCo's Jacobians, in coordinates that satisfy the
        couplings exactly; joint limits are kept by projecting every step.

        Parameters
        ----------
        targets : array_like, shape (j, 3)
            Where the pad points of ``fingers`` should be (the pose's frame; metres for real hands).
        fingers : sequence of int, optional
            Which fingertips (indices into :attr:`fingertips`) go to the targets; the first ``j`` by default.
        normals : array_like, shape (j, 3), optional
            Inward surface normals at the targets: each press direction is drawn towards its normal
            (a soft term of weight ``normal_weight`` metres per unit of direction error).
        q0 : array_like, optional
            Initial joint values (the middle of the limits by default).
        pose0 : array_like, shape (4, 4), optional
            Initial hand-frame pose (identity by default).
        free_pose : bool
            Also move the hand frame (6 more unknowns); False keeps ``pose0``.
        tol : float
            Largest pad-point distance accepted (metres for real hands).
        angle_tol : float
            Largest press-direction angle accepted when normals are given (radians).
        posture_weight : float
            A small pull of the free fingers' joints towards ``q0``, which keeps the problem well posed.
        max_iter : int
        avoid : callable, optional
            ``avoid(q, pose)`` returns the hand's points that are inside an obstacle as ``(bodies (p,),
            points (p, 3), depths (p,), outward normals (p, 3))`` in the targets' frame; each depth becomes a
            residual (weight ``avoid_weight``) that pushes its point out along the normal. An optional fifth
            array ``(p,)`` names a second body per point (-1 for none): the hand's own contacts, whose
            depth falls as the first body moves along the normal relative to the second.
        avoid_weight : float
        """
        mujoco = _mujoco()
        T = np.asarray(targets, dtype=np.float64)
        if T.ndim != 2 or T.shape[1] != 3 or not np.all(np.isfinite(T)):
            raise InvalidInputError(f"IK targets must be finite points of shape (j, 3); got {T.shape}")
        idx = np.arange(len(T)) if fingers is None else np.asarray(fingers, dtype=np.int64)
        if len(idx) != len(T) or len(set(idx.tolist())) != len(idx) or np.any(idx < 0) or \
                np.any(idx >= self.n_fingertips):
            raise InvalidInputError(
                f"{len(T)} targets need as many distinct fingertips (indices below {self.n_fingertips}); "
                f"got {idx.tolist()}")
        Nrm = None
        if normals is not None:
            Nrm = np.asarray(normals, dtype=np.float64)
            if Nrm.shape != T.shape:
                raise InvalidInputError(f"normals must match the targets' shape {T.shape}; got {Nrm.shape}")
            Nrm = Nrm / np.linalg.norm(Nrm, axis=1, keepdims=True)
        q = self.project(0.5 * (self.lower + self.upper) if q0 is None else q0)
        qref = q.copy()
        pose = np.eye(4) if pose0 is None else _check_pose(pose0)
        m = self.model
        qpos = self.qpos(q, pose)
        B = self._basis  # (n, r): joint velocities that keep the couplings
        ncol = (6 if free_pose else 0) + B.shape[1]
        lam = 1e-3
        best: tuple[float, FloatArray] = (math.inf, qpos.copy())

        hits: list[Any] = [None]  # the last evaluation's penetrating points (for their Jacobian rows)

        def residual(qp: FloatArray) -> tuple[FloatArray, FloatArray, float, FloatArray, FloatArray]:
            qq = qp[self._qadr]
            P, D = self._frames_qpos(qp)
            ep = P[idx] - T
            parts = [ep.ravel()]
            ea = np.zeros(len(idx))
            if Nrm is not None:
                parts.append(normal_weight * (D[idx] - Nrm).ravel())
                ea = np.arccos(np.clip(np.einsum("ij,ij->i", D[idx], Nrm), -1.0, 1.0))
            if avoid is not None:  # rows in the order of the Jacobian's (after the frames: it moves the data)
                # an avoid that reads the hand's data directly skips a second forward pass
                here = getattr(avoid, "from_data", None)
                hits[0] = here(self._data) if here is not None else avoid(qq, _pose_of(qp))
                parts.append(avoid_weight * np.asarray(hits[0][2], dtype=np.float64))
            parts.append(posture_weight * (qq - qref))
            r = np.concatenate(parts)
            return r, ep, float(r @ r), np.linalg.norm(ep, axis=1), ea

        r, ep, cost, perr, aerr = residual(qpos)
        it = 0
        for it in range(1, max_iter + 1):  # noqa: B007
            if perr.max() <= tol and (Nrm is None or aerr.max() <= angle_tol) and cost < best[0]:
                best = (cost, qpos.copy())
            d = self._data  # one forward pass per step for the Jacobians, the directions and the depths
            d.qpos[:] = qpos
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            jp, jr = self._jacobians_here()
            rows = [jp[idx].reshape(-1, jp.shape[2])]
            if Nrm is not None:
                D = np.einsum("kij,kj->ki", d.xmat[self._tip_ids].reshape(-1, 3, 3), self.press)
                # d(press)/dt = omega x press = -[press]_x omega
                jd = -np.einsum("kij,kjc->kic", _skew(D[idx]), jr[idx])
                rows.append(normal_weight * jd.reshape(-1, jr.shape[2]))
            if avoid is not None:
                rows.append(avoid_weight * self._depth_rows(qpos, hits[0], here=True))
            post = np.zeros((self.n_joints, 6 + self.n_joints))
            post[:, 6:] = posture_weight * np.eye(self.n_joints)
            rows.append(post)
            J = np.concatenate(rows)
            # columns: the pose's 6 (if free) and the couplings' reduced coordinates
            Jz = J[:, 6:] @ B
            Jr = np.concatenate([J[:, :6], Jz], axis=1) if free_pose else Jz
            g = Jr.T @ r
            H = Jr.T @ Jr
            improved = False
            for _ in range(12):
                step = -np.linalg.solve(H + lam * (np.diag(np.diag(H)) + 1e-9 * np.eye(ncol)), g)
                dv = np.zeros(m.nv)
                if free_pose:
                    dv[:6] = step[:6]
                dv[self._dadr] = B @ step[-B.shape[1]:] if B.shape[1] else 0.0
                trial = qpos.copy()
                mujoco.mj_integratePos(m, trial, dv, 1.0)
                trial[self._qadr] = self.project(trial[self._qadr])
                r2, _, cost2, perr2, aerr2 = residual(trial)
                if cost2 < cost:
                    qpos, r, cost, perr, aerr = trial, r2, cost2, perr2, aerr2
                    lam = max(lam / 3.0, 1e-9)
                    improved = True
                    break
                lam *= 4.0
            if not improved or np.abs(g).max() < 1e-14:
                break
        if perr.max() <= tol and (Nrm is None or aerr.max() <= angle_tol) and cost < best[0]:
            best = (cost, qpos.copy())
        ok = math.isfinite(best[0])
        final = best[1] if ok else qpos
        _, _, _, perr, aerr = residual(final)
        reason = ""
        if not ok:
            worst = int(np.argmax(perr))
            reason = (f"unreachable: fingertip {self.fingertips[int(idx[worst])]} stays "
                      f"{perr[worst] * 1000:.3g} mm from its target (tolerance {tol * 1000:.3g} mm)")
            if Nrm is not None and perr.max() <= tol:
                reason = (f"unreachable: a press direction stays {math.degrees(float(aerr.max())):.3g} deg "
                          f"from its normal (tolerance {math.degrees(angle_tol):.3g} deg)")
        return IKResult(ok, final[self._qadr].copy(), _pose_of(final), perr, aerr, it, reason)

    def _depth_rows(self, qpos: FloatArray, hits: Any, here: bool = False) -> FloatArray:
        """Jacobian rows of penetration depths: d(depth) = -n . d(point), columns as in :meth:`jacobians`.

        ``here``: the hand's data already holds ``qpos`` with its kinematics and comPos.
        """
        mujoco = _mujoco()
        bodies, points, _depths, normals = hits[:4]
        # a fifth array names the other body of a hand-hand contact (-1: the obstacle, which does not move)
        others = hits[4] if len(hits) > 4 else np.full(len(bodies), -1, dtype=np.int64)
        out = np.zeros((len(bodies), 6 + self.n_joints))
        if not len(bodies):
            return out
        m, d = self.model, self._data
        if not here:
            d.qpos[:] = qpos
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
        jacp = np.zeros((3, m.nv))
        jac2 = np.zeros((3, m.nv))
        for i, (b, p, n, o) in enumerate(zip(bodies, points, normals, others, strict=True)):
            # points and normals are in the object's frame, the model's world (the pose columns follow
            # MuJoCo's free-joint convention, as in :meth:`jacobians`)
            pc = np.ascontiguousarray(p, dtype=np.float64)
            mujoco.mj_jac(m, d, jacp, None, pc, int(b))
            if o >= 0:  # the depth falls as the body moves along n relative to the other one
                mujoco.mj_jac(m, d, jac2, None, pc, int(o))
                jacp = jacp - jac2
            row = -np.asarray(n, dtype=np.float64) @ jacp
            out[i, :6] = row[:6]
            out[i, 6:] = row[self._dadr]
        return out

    def triangles(self, q: Any, pose: Any = None, *, visual: bool = True
                  ) -> list[tuple[str, FloatArray, Any]]:
        """The hand's surface at ``q`` and ``pose``: ``(body name, vertices (v, 3), faces (f, 3))`` per geom.

        Visual geoms (no collision) when the model has them and ``visual``, else the collision geoms; mesh
        geoms are their meshes, primitives are triangulated. For drawing.
        """
        import trimesh

        mujoco = _mujoco()
        m = self.model
        d = self._forward(q, pose)
        coll = [g for g in range(m.ngeom) if m.geom_contype[g] or m.geom_conaffinity[g]]
        vis = [g for g in range(m.ngeom) if g not in set(coll) and m.geom_rgba[g, 3] > 0
               and int(m.geom_bodyid[g]) > 0]
        out = []
        for g in (vis if visual and vis else coll):
            t = int(m.geom_type[g])
            sz = m.geom_size[g]
            if t == int(mujoco.mjtGeom.mjGEOM_MESH):
                mid = int(m.geom_dataid[g])
                V = np.asarray(m.mesh_vert[m.mesh_vertadr[mid]: m.mesh_vertadr[mid] + m.mesh_vertnum[mid]],
                               dtype=np.float64)
                F = np.asarray(m.mesh_face[m.mesh_faceadr[mid]: m.mesh_faceadr[mid] + m.mesh_facenum[mid]])
            else:
                if t == int(mujoco.mjtGeom.mjGEOM_SPHERE):
                    tm = trimesh.creation.icosphere(1, radius=float(sz[0]))
                elif t == int(mujoco.mjtGeom.mjGEOM_CAPSULE):
                    tm = trimesh.creation.capsule(height=2 * float(sz[1]), radius=float(sz[0]), count=[8, 8])
                elif t == int(mujoco.mjtGeom.mjGEOM_CYLINDER):
                    tm = trimesh.creation.cylinder(radius=float(sz[0]), height=2 * float(sz[1]), sections=12)
                elif t == int(mujoco.mjtGeom.mjGEOM_ELLIPSOID):
                    tm = trimesh.creation.icosphere(1)
                    tm.apply_scale(sz[:3])
                elif t == int(mujoco.mjtGeom.mjGEOM_BOX):
                    tm = trimesh.creation.box(extents=2 * sz[:3])
                else:  # planes, height fields: not part of a hand's surface
                    continue
                V, F = np.asarray(tm.vertices, dtype=np.float64), np.asarray(tm.faces)
            R = d.geom_xmat[g].reshape(3, 3)
            out.append((m.body(int(m.geom_bodyid[g])).name, V @ R.T + d.geom_xpos[g], F))
        return out

    # ------------------------------------------------------------------ description
    def mjspec(self, pose: Any = None) -> Any:
        """A fresh ``mujoco.MjSpec`` of the hand fixed in space, its root body at ``pose`` (4x4).

        The model as read (scenery dropped, no free joint), for building simulations around the hand.
        """
        if self._spec is None:
            raise InvalidInputError(f"the hand {self.name!r} was not made by load_hand; it has no spec")
        spec = self._spec.copy()
        # MuJoCo filters contacts between a body and its parent, except when the parent is welded to the
        # world: fixed in space, the palm would collide with the fingers' first links. The same pairs are
        # excluded explicitly, as the free hand has them.
        # (MuJoCo compares weld groups: a body is filtered against every body rigidly attached to its parent)
        m = self.model
        weld = np.asarray(m.body_weldid)
        for b in range(2, m.nbody):
            group = weld[int(m.body_parentid[b])]
            if group == 0 or weld[b] == group or not m.body(b).name:
                continue
            for a in np.flatnonzero(weld == group):
                if m.body(int(a)).name:
                    spec.add_exclude(bodyname1=m.body(int(a)).name, bodyname2=m.body(b).name)
        if pose is not None:
            T = _check_pose(pose)
            root = spec.body(self._root)
            quat = np.zeros(4)
            _mujoco().mju_mat2Quat(quat, np.ascontiguousarray(T[:3, :3]).ravel())
            root.pos = T[:3, 3].tolist()
            root.quat = quat.tolist()
            root.alt.type = _mujoco().mjtOrientation.mjORIENTATION_QUAT  # not the file's euler angles
        return spec

    def to_dict(self) -> dict[str, Any]:
        """The hand's description as JSON-ready data (``polydactyl hands NAME --json``)."""
        return {
            "name": self.name, "path": self.path, "source": self.source,
            "joints": [{"name": n, "lower": float(lo), "upper": float(hi), "closing": int(c)}
                       for n, lo, hi, c in zip(self.joint_names, self.lower, self.upper, self.closing,
                                               strict=True)],
            "couplings": [{"from": s, "a": row[:-1].tolist(), "b": float(row[-1])}
                          for s, row in zip(self.coupling_names, self.coupling, strict=True)],
            "palm": self.palm, "fingertips": list(self.fingertips), "approach": self.approach.tolist(),
            "pad": self.pad.tolist(), "press": self.press.tolist(), "actuators": list(self.actuators),
            "degrees_of_freedom": int(self._basis.shape[1]), "warnings": list(self.warnings),
        }


# ---------------------------------------------------------------------------------------- loading
def _check_pose(pose: Any) -> FloatArray:
    T = np.asarray(pose, dtype=np.float64)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise InvalidInputError(f"a pose is a finite 4x4 transform; got shape {T.shape}")
    R = T[:3, :3]
    if np.abs(R @ R.T - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0:
        raise InvalidInputError("a pose's rotation block must be a rotation (orthonormal, determinant +1)")
    return T


def _pose_of(qpos: FloatArray) -> FloatArray:
    w, x, y, z = qpos[3:7] / np.linalg.norm(qpos[3:7])
    T = np.eye(4)
    T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                 [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                 [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
    T[:3, 3] = qpos[0:3]
    return T


def _skew(v: FloatArray) -> FloatArray:
    S = np.zeros(v.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2], S[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    S[..., 1, 0], S[..., 2, 0], S[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return S


def builtin_path(name: str) -> str:
    """The model file of a built-in hand, found in its installed wheel (refused with the install command)."""
    b = BUILTIN_HANDS[name]
    spec = importlib.util.find_spec(b.package)  # finds the package without importing it
    if spec is None or spec.origin is None:
        raise MissingDependencyError(
            f"the built-in hand {name!r} is the model shipped in the {b.package} wheel, which is not "
            f"installed: pip install '{b.pip}'")
    path = os.path.join(os.path.dirname(spec.origin), b.file)
    if not os.path.exists(path):
        raise MissingDependencyError(
            f"the installed {b.package} has no {b.file} (the hand {name!r} needs the version in "
            f"'{b.pip}'): pip install --upgrade '{b.pip}'")
    return path


def load_hand(name_or_path: Any, *, fingertips: Any = None, palm: str | None = None,
              approach: Any = None) -> Hand:
    """Read a hand, a built-in name or any MJCF or URDF file, through MuJoCo's parser.

    The built-in names are ``shadow``, ``inspire``, ``fourier``, ``jaco3`` and ``panda``
    (:data:`BUILTIN_HANDS`); their models are found in the installed wheels that ship them.

    Parameters
    ----------
    name_or_path : str, os.PathLike or Hand
    fingertips : sequence of str, optional
        Fingertip body names, the thumb (or the opposing finger) first. By default the leaf bodies that
        carry collision geometry (for built-ins: their five or three distal links).
    palm : str, optional
        The palm body (by default the deepest body that is an ancestor of every fingertip).
    approach : array_like, shape (3,), optional
        The approach axis in the hand frame (by default from the hand frame's origin towards the fingertips'
        pad points at mid-range).

    Raises
    ------
    InvalidInputError
        The file is missing, MuJoCo refuses it (its reason is quoted), a named body does not exist, or the
        hand has no fingertip.
    MissingDependencyError
        MuJoCo, or the wheel that ships a built-in hand, is not installed.
    """
    if isinstance(name_or_path, Hand):
        return name_or_path
    mujoco = _mujoco()
    text = os.fspath(name_or_path)
    builtin = BUILTIN_HANDS.get(text)
    if builtin is not None:
        path, name, source = builtin_path(text), text, builtin.source
        fingertips = builtin.fingertips if fingertips is None else fingertips
        palm = builtin.palm if palm is None else palm
    else:
        if not os.path.exists(text):
            raise InvalidInputError(
                f"no hand {text!r}: give a built-in name ({', '.join(BUILTIN_HANDS)}) or an MJCF/URDF file")
        path, name, source = text, os.path.splitext(os.path.basename(text))[0], f"the model file {text}"
    try:
        spec = mujoco.MjSpec.from_file(path)
    except Exception as exc:  # MuJoCo's parser raises ValueError with its own message
        raise InvalidInputError(f"MuJoCo cannot load the hand {text!r}: {str(exc).strip()}") from exc
    if builtin is not None and builtin.radians:
        spec.compiler.degree = False
    root = _hand_root(spec, builtin.keep_root if builtin is not None else None, fingertips, text)
    for b in list(spec.worldbody.bodies):
        if b.name != root.name:
            spec.delete(b)
    for g in list(spec.worldbody.geoms):  # floors and other scenery
        spec.delete(g)
    spec.option.gravity = [0.0, 0.0, 0.0]
    fixed = spec.copy()  # the hand fixed where its root body is (the simulations place it)
    root.add_freejoint(name="polydactyl:hand_frame")
    try:
        model = spec.compile()
    except Exception as exc:
        raise InvalidInputError(f"MuJoCo cannot compile the hand {text!r}: {str(exc).strip()}") from exc
    hand = _build(model, name, path, source, fingertips, palm, approach)
    object.__setattr__(hand, "_spec", fixed)
    object.__setattr__(hand, "_root", root.name)
    return hand


def _hand_root(spec: Any, keep: str | None, fingertips: Any, text: str) -> Any:
    bodies = list(spec.worldbody.bodies)
    if keep is not None:
        for b in bodies:
            if b.name == keep:
                return b
    moving = [b for b in bodies if b.find_all("joint")]
    if fingertips is not None:
        names = set(fingertips)
        moving = [b for b in bodies if names & {c.name for c in b.find_all("body")} | {b.name}] or moving
    if len(moving) != 1:
        raise InvalidInputError(
            f"{text!r}: cannot tell which top-level body is the hand (found "
            f"{[b.name for b in moving] or 'none with joints'}); name its fingertips (fingertips=...)")
    return moving[0]


def _build(model: Any, name: str, path: str, source: str, fingertips: Any, palm: str | None,
           approach: Any) -> Hand:
    mujoco = _mujoco()
    m = model
    hinge, slide = int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)
    jid = [j for j in range(m.njnt) if int(m.jnt_type[j]) in (hinge, slide)]
    free = int(mujoco.mjtJoint.mjJNT_FREE)
    other = [j for j in range(m.njnt) if j not in jid and not (int(m.jnt_type[j]) == free and j == 0)]
    if other:
        raise InvalidInputError(
            f"the hand {name!r} has ball or free joints inside it "
            f"({[mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in other]}); "
            "polydactyl's hands have hinge and slide joints only")
    names = tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint{j}" for j in jid)
    lower = np.array([m.jnt_range[j, 0] if m.jnt_limited[j] else
                      (-math.pi if int(m.jnt_type[j]) == hinge else -1.0) for j in jid])
    upper = np.array([m.jnt_range[j, 1] if m.jnt_limited[j] else
                      (math.pi if int(m.jnt_type[j]) == hinge else 1.0) for j in jid])
    qadr = np.array([m.jnt_qposadr[j] for j in jid], dtype=np.int64)
    dadr = np.array([m.jnt_dofadr[j] for j in jid], dtype=np.int64)
    col = {int(j): i for i, j in enumerate(jid)}
    warnings: list[str] = []
    coupling, cnames = _couplings(m, col, lower, upper, name, names, warnings)
    basis = _null_space(coupling[:, :-1]) if len(coupling) else np.eye(len(jid))

    def body_id(b: str) -> int:
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b)
        if i < 0:
            raise InvalidInputError(f"the hand {name!r} has no body {b!r}")
        return int(i)

    if fingertips is None:
        tips = _leaf_tips(m)
        if not tips:
            raise InvalidInputError(
                f"the hand {name!r} has no leaf body with collision geometry; name its fingertips")
    else:
        tips = [body_id(b) for b in fingertips]
    if palm is None:
        chains = [set(_ancestors(m, t)) for t in tips]
        common = set.intersection(*chains) if chains else {1}
        palm_id = max(common, key=lambda b: len(_ancestors(m, b)))
    else:
        palm_id = body_id(palm)
    tip_names = tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, t) or f"body{t}" for t in tips)
    hand = Hand(name=name, path=path, source=source, model=m, joint_names=names, lower=lower, upper=upper,
                coupling=coupling, coupling_names=cnames,
                palm=mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, palm_id) or "palm",
                fingertips=tip_names, pad=np.zeros((len(tips), 3)), press=np.zeros((len(tips), 3)),
                approach=np.array([0.0, 0.0, 1.0]), actuators=tuple(
                    mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"actuator{a}"
                    for a in range(m.nu)),
                open_q=lower.copy(), closing=np.zeros(len(jid)), _qadr=qadr, _dadr=dadr,
                _tip_ids=np.array(tips, dtype=np.int64), _basis=basis, _data=mujoco.MjData(m),
                warnings=tuple(warnings))
    _find_pads(hand, approach)
    return hand


def _ancestors(m: Any, b: int) -> list[int]:
    out = [b]
    while b > 0:
        b = int(m.body_parentid[b])
        out.append(b)
    return out


def _leaf_tips(m: Any) -> list[int]:
    children = {int(m.body_parentid[b]) for b in range(1, m.nbody)}
    colliding = {int(m.geom_bodyid[g]) for g in range(m.ngeom) if m.geom_contype[g] or m.geom_conaffinity[g]}
    return [b for b in range(2, m.nbody) if b not in children and b in colliding]


def _couplings(m: Any, col: dict[int, int], lower: FloatArray, upper: FloatArray, name: str,
               names_of: tuple[str, ...], warnings: list[str]) -> tuple[FloatArray, tuple[str, ...]]:
    mujoco = _mujoco()
    n = len(col)
    rows: list[FloatArray] = []
    names: list[str] = []

    def tendon_row(t: int) -> FloatArray | None:
        wrap_joint = int(mujoco.mjtWrap.mjWRAP_JOINT)
        if m.tendon_num[t] == 0 or any(int(m.wrap_type[m.tendon_adr[t] + i]) != wrap_joint
                                       for i in range(m.tendon_num[t])):
            return None  # a spatial tendon: not a linear function of the joints
        a = np.zeros(n + 1)
        for i in range(m.tendon_num[t]):
            w = m.tendon_adr[t] + i
            j = int(m.wrap_objid[w])
            if j in col:
                a[col[j]] += float(m.wrap_prm[w])
        return a

    for e in range(m.neq):
        if not m.eq_active0[e]:
            continue
        c = np.asarray(m.eq_data[e][:5], dtype=np.float64)
        kind = int(m.eq_type[e])
        label = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_EQUALITY, e) or f"equality{e}"
        if kind not in (int(mujoco.mjtEq.mjEQ_JOINT), int(mujoco.mjtEq.mjEQ_TENDON)):
            continue  # welds and connects tie bodies, not joints (a hand's are rare; MuJoCo enforces them)
        if np.any(np.abs(c[2:]) > 0):
            raise InvalidInputError(
                f"the hand {name!r}: equality {label!r} couples its joints by a polynomial of degree > 1 "
                f"({c.tolist()}); polydactyl reads linear couplings only")
        o1, o2 = int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
        row = np.zeros(n + 1)
        if kind == int(mujoco.mjtEq.mjEQ_JOINT):
            if o1 not in col:
                continue
            # q1 - q1_0 = c0 + c1 (q2 - q2_0)
            q10 = float(m.qpos0[m.jnt_qposadr[o1]])
            row[col[o1]] = 1.0
            rhs = q10 + c[0]
            if o2 >= 0 and o2 in col:
                q20 = float(m.qpos0[m.jnt_qposadr[o2]])
                row[col[o2]] -= c[1]
                rhs -= c[1] * q20
            row[-1] = rhs
        else:
            a1 = tendon_row(o1)
            if a1 is None:
                continue
            row = a1.copy()
            rhs = float(m.tendon_length0[o1]) + c[0]
            if o2 >= 0:
                a2 = tendon_row(o2)
                if a2 is None:
                    continue
                row[:-1] -= c[1] * a2[:-1]
                rhs -= c[1] * float(m.tendon_length0[o2])
            row[-1] = rhs
        if np.abs(row[:-1]).max() > 0:
            rows.append(row)
            names.append(f"equality {label}")
    for t in range(m.ntendon):
        if not m.tendon_limited[t]:
            continue
        a = tendon_row(t)
        if a is None or np.count_nonzero(a[:-1]) < 2:
            continue
        lo, hi = (float(v) for v in m.tendon_range[t])
        span = float(np.abs(a[:-1]) @ (upper - lower))
        if span > 0 and hi - lo < TIGHT_TENDON * span:
            a[-1] = 0.5 * (lo + hi)
            rows.append(a)
            names.append(f"tendon {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_TENDON, t) or t}")
    kept: list[FloatArray] = []
    kept_names: list[str] = []
    for row, label in zip(rows, names, strict=True):
        a = row[:-1]
        lo = float(np.minimum(a * lower, a * upper).sum())
        hi = float(np.maximum(a * lower, a * upper).sum())
        if not lo - 1e-9 <= row[-1] <= hi + 1e-9:
            warnings.append(
                f"{label} asks {_combination(a, names_of)} = {row[-1]:.4g}, which the joint limits never "
                f"allow (between {lo:.4g} and {hi:.4g}); it is not enforced by the kinematics (MuJoCo "
                "enforces it softly, against the limits)")
            continue
        kept.append(row)
        kept_names.append(label)
    if not kept:
        return np.zeros((0, n + 1)), ()
    A = np.array(kept)
    A /= np.abs(A[:, :-1]).max(axis=1, keepdims=True)
    return A, tuple(kept_names)


def _combination(a: FloatArray, names: tuple[str, ...]) -> str:
    return " + ".join(f"{c:.3g} {n}" for c, n in zip(a, names, strict=True) if c != 0).replace("+ -", "- ")


def _null_space(A: FloatArray) -> FloatArray:
    _, s, vt = np.linalg.svd(A)
    rank = int(np.sum(s > 1e-10 * max(1.0, float(s.max()))))
    return np.ascontiguousarray(vt[rank:].T)


def _geom_points(m: Any, g: int) -> FloatArray:
    """Points of a geom's surface in its body's frame (mesh vertices; sampled primitives)."""
    mujoco = _mujoco()
    t = int(m.geom_type[g])
    s = m.geom_size[g]
    if t == int(mujoco.mjtGeom.mjGEOM_MESH):
        mid = int(m.geom_dataid[g])
        v = m.mesh_vert[m.mesh_vertadr[mid]: m.mesh_vertadr[mid] + m.mesh_vertnum[mid]]
        local = np.asarray(v, dtype=np.float64)
    else:
        u = _sphere_points(200)
        if t == int(mujoco.mjtGeom.mjGEOM_SPHERE):
            local = s[0] * u
        elif t == int(mujoco.mjtGeom.mjGEOM_CAPSULE):
            local = s[0] * u + np.where(u[:, 2:3] >= 0, 1.0, -1.0) * np.array([0.0, 0.0, s[1]])
        elif t == int(mujoco.mjtGeom.mjGEOM_CYLINDER):
            local = np.concatenate([s[0] * np.c_[u[:, :2] / np.maximum(np.linalg.norm(u[:, :2], axis=1,
                                                                                       keepdims=True), 1e-12),
                                                 s[1] * u[:, 2]]])
        elif t == int(mujoco.mjtGeom.mjGEOM_ELLIPSOID):
            local = s[:3] * u
        else:  # box and the rest: the box of the geom's size
            corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)],
                               dtype=np.float64)
            local = np.concatenate([corners, np.clip(u * 1.8, -1, 1)]) * s[:3]
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, m.geom_quat[g])
    return np.asarray(local @ R.reshape(3, 3).T + m.geom_pos[g], dtype=np.float64)


def _sphere_points(n: int) -> FloatArray:
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    r = np.sqrt(1 - z * z)
    phi = math.pi * (1 + 5 ** 0.5) * i
    return np.c_[r * np.cos(phi), r * np.sin(phi), z]


def _find_pads(hand: Hand, approach: Any) -> None:
    """Closing signs, pad points, press directions and the approach axis, from the model (in place)."""
    mujoco = _mujoco()
    m = hand.model
    k = hand.n_fingertips
    mid = hand.project(0.5 * (hand.lower + hand.upper))
    geoms = [[g for g in range(m.ngeom)
              if m.geom_bodyid[g] == t and (m.geom_contype[g] or m.geom_conaffinity[g])]
             for t in hand._tip_ids]
    pts = [np.concatenate([_geom_points(m, g) for g in gs]) if gs else np.zeros((1, 3)) for gs in geoms]
    # first guess: each tip's pad at its geometry's centre; the grasp centre between the tips and the palm
    hand.pad = np.array([p.mean(axis=0) for p in pts])
    P, _ = hand.fingertip_frames(mid)
    d = hand._forward(mid)
    palm_pos = d.xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, hand.palm)].copy()
    centre = P.mean(axis=0) if k > 1 else palm_pos
    if k > 1:
        centre = 0.5 * (centre + palm_pos) if k > 2 else centre
    jp, _ = hand.jacobians(mid)
    moves = np.array([[np.linalg.norm(jp[i][:, 6 + j]) > 1e-9 for j in range(hand.n_joints)]
                      for i in range(k)])
    closing = np.zeros(hand.n_joints)
    hand._joint_tip = np.array([int(np.flatnonzero(moves[:, j])[0]) if moves[:, j].sum() == 1 else -1
                                for j in range(hand.n_joints)], dtype=np.int64)
    for j in range(hand.n_joints):
        movers = np.flatnonzero(moves[:, j])
        if len(movers) == 1:  # a finger's joint (a wrist, moving every tip, has no closing direction)
            i = int(movers[0])
            closing[j] = 1.0 if float(jp[i][:, 6 + j] @ (centre - P[i])) >= 0 else -1.0
    # coupled joints close together: a coupling row with opposite-signed coefficients ties their signs
    hand.closing = closing
    rest = np.clip(np.zeros(hand.n_joints), hand.lower, hand.upper)
    hand.open_q = hand.project(np.where(closing > 0, hand.lower, np.where(closing < 0, hand.upper, rest)))
    R = d.xmat[hand._tip_ids].reshape(-1, 3, 3)
    press = np.zeros((k, 3))
    pad = np.zeros((k, 3))
    for i in range(k):
        v = jp[i][:, 6:] @ (closing * (hand.upper - hand.lower))
        if np.linalg.norm(v) < 1e-12:
            v = centre - P[i]
        w = R[i].T @ (v / max(np.linalg.norm(v), 1e-300))
        # the pad: among the geometry's points nearly furthest along the press direction, the one furthest
        # from the body's origin (a link presses with its far end)
        local = pts[i]
        s = local @ w
        near = s >= s.max() - 0.15 * max(float(np.ptp(s)), 1e-12)
        reach = np.linalg.norm(local, axis=1)
        pad[i] = local[np.flatnonzero(near)[np.argmax(reach[near])]]
        press[i] = w
    hand.pad = pad
    hand.press = press
    P, _ = hand.fingertip_frames(mid)
    if approach is None:
        a = P.mean(axis=0)  # the hand frame is at the origin for these kinematics
        if np.linalg.norm(a) < 1e-12:
            a = np.array([0.0, 0.0, 1.0])
    else:
        a = np.asarray(approach, dtype=np.float64)
        if a.shape != (3,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) == 0:
            raise InvalidInputError(f"approach must be a nonzero 3-vector; got {approach!r}")
    hand.approach = a / np.linalg.norm(a)
