"""The parallel-jaw shake test in MuJoCo (:func:`shake_test`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._typing import FloatArray
from ..errors import InvalidInputError
from ._model import (
    CONTACT_SOLIMP,
    _as_object,
    _axis_angle,
    _collision_meshes,
    _mujoco,
    _quat_of,
    add_object,
    contact_solref,
    new_spec,
)

__all__ = ["ShakeResult", "ShakeSettings", "shake_test"]



@dataclass(frozen=True)
class ShakeSettings:
    """The parallel-jaw shake test (SI units).

    Parameters
    ----------
    density : float
        Object density, kg/m^3 (500: wood, a filled plastic part); the mass follows from the volume.
    grip_force : float, optional
        Closing force per finger, N (default: the gripper spec's).
    close, hold : float
        Seconds closing without gravity (up to a second more until both pads touch), then holding with
        gravity on.
    lift, lift_time : float
        Lift height (m) and its duration (s).
    shake_amplitude, shake_frequency : float
        Translation amplitude (m) and frequency (Hz) of the shakes along each world axis (peak
        acceleration ``amplitude (2 pi f)^2``, 3.2 m/s^2 by default).
    twist_amplitude, twist_frequency : float
        Rotation amplitude (radians) and frequency of the shakes about each world axis through the TCP.
    cycles : float
        Cycles per shake.
    slip : float
        The object counts as held when it ends at most this far (m) from where the closed fingers held it,
        in the gripper frame, and touches both fingers.
    timestep, impratio, noslip_iterations : as for :class:`PhysicsSettings`.
    finger_mass : float
        Mass of each finger, kg.
    """

    density: float = 500.0
    grip_force: float | None = None
    close: float = 0.3
    hold: float = 0.2
    lift: float = 0.1
    lift_time: float = 0.5
    shake_amplitude: float = 0.02
    shake_frequency: float = 2.0
    twist_amplitude: float = math.radians(15.0)
    twist_frequency: float = 1.0
    cycles: float = 1.0
    slip: float = 0.01
    timestep: float = 1e-3
    impratio: float = 10.0
    noslip_iterations: int = 10
    finger_mass: float = 0.05

    def __post_init__(self) -> None:
        for name in ("density", "close", "hold", "lift_time", "shake_frequency", "twist_frequency", "cycles",
                     "slip", "timestep", "impratio", "finger_mass"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
                raise InvalidInputError(f"ShakeSettings.{name} must be a positive number, got {v!r}")
        for name in ("lift", "shake_amplitude", "twist_amplitude"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise InvalidInputError(f"ShakeSettings.{name} must be >= 0, got {v!r}")
        if self.grip_force is not None and not (math.isfinite(self.grip_force) and self.grip_force > 0):
            raise InvalidInputError(f"ShakeSettings.grip_force must be > 0, got {self.grip_force!r}")


@dataclass(frozen=True)
class ShakeResult:
    """The outcome of :func:`shake_test`.

    Attributes
    ----------
    held : bool
        Still between the fingers, touching both, within ``slip`` of where they first held it.
    stage : str
        ``"held"`` or the stage at which it was lost (``close``, ``hold``, ``lift``, ``shake x``, ...).
    slip : float
        How far the object moved in the gripper frame after closing (m).
    mass : float
    seconds : float
    """

    held: bool
    stage: str
    slip: float
    mass: float
    seconds: float

    def __bool__(self) -> bool:
        return self.held

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {"held": self.held, "stage": self.stage, "slip": self.slip, "mass": self.mass,
                "seconds": self.seconds}


def shake_test(obj: Any, pose: Any, gripper: Any = "franka", *, mu: float = 0.5,
               settings: ShakeSettings | None = None, decompose: bool = True) -> ShakeResult:
    """Close a parallel-jaw gripper on an object, lift it against gravity and shake it, in MuJoCo.

    The object (a free body of uniform ``density``; non-convex meshes as their CoACD convex pieces, as in
    :func:`verify`) starts at rest in its own frame; the gripper's palm is a kinematic (mocap) body at the
    pose, its two fingers boxes on slide joints along the closing axis, opened to the pose's opening and
    pushed closed by a constant force each. Stages: close without gravity; hold with gravity (-z of the
    object frame); lift; shake along x, y, z and twist about x, y, z through the TCP (sinusoids, one cycle
    each). Held when the object still touches both fingers and moved at most ``slip`` in the gripper frame.

    Parameters
    ----------
    obj : Mesh or str
    pose : GripperPose or (4, 4) float
        A :class:`~polydactyl.grippers.GripperPose` (its opening is used) or a gripper pose matrix (then
        opened fully).
    gripper : str, path or GripperSpec
    mu : float
        Friction between pads and object.
    settings : ShakeSettings
    decompose : bool
        Decompose non-convex meshes (CoACD), or refuse them.
    """
    import time as _time

    from ..grippers.spec import GripperSpec, load_gripper

    mujoco = _mujoco()
    t0 = _time.perf_counter()
    if settings is not None and not isinstance(settings, ShakeSettings):
        raise InvalidInputError(f"settings must be a ShakeSettings, got {type(settings).__name__}")
    s = settings or ShakeSettings()
    g = load_gripper(gripper)
    if not isinstance(g, GripperSpec):
        raise InvalidInputError(f"the shake test needs a parallel-jaw gripper, got the hand {g.name!r}")
    o = _as_object(obj)
    T = np.asarray(getattr(pose, "pose", pose), dtype=np.float64)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise InvalidInputError(f"a gripper pose is a 4x4 matrix, got shape {T.shape}")
    R0, c0 = T[:3, :3], T[:3, 3]
    if not np.allclose(R0.T @ R0, np.eye(3), atol=1e-6):
        raise InvalidInputError("the pose's rotation is not orthonormal")
    opening = float(getattr(pose, "opening", g.max_opening))
    force = float(s.grip_force or g.grip_force)
    if not (isinstance(mu, (int, float)) and math.isfinite(mu) and mu > 0):
        raise InvalidInputError(f"mu must be > 0, got {mu!r}")
    pieces, _ = _collision_meshes(o, decompose)
    spec = new_spec(timestep=s.timestep, impratio=s.impratio, noslip_iterations=s.noslip_iterations)
    mass = s.density * float(o.volume)
    add_object(spec, pieces, mass=mass, friction=[float(mu), 0.005, 0.0001], condim=3, timestep=s.timestep)
    # a kinematic (mocap) target drags the hand by a stiff weld: the hand then has a real velocity, which
    # friction at the pads needs (a mocap body itself is teleported with zero velocity)
    spec.worldbody.add_body(name="target", mocap=True, pos=c0.tolist(), quat=_quat_of(R0).tolist())
    hand = spec.worldbody.add_body(name="hand", pos=c0.tolist(), quat=_quat_of(R0).tolist(), gravcomp=1.0)
    hand.add_freejoint(name="hand_free")
    hand.mass = 1.0
    hand.inertia = [0.01, 0.01, 0.01]
    hand.explicitinertial = True
    weld = spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name1="target", name2="hand",
                             objtype=mujoco.mjtObj.mjOBJ_BODY)
    weld.solref = [0.01, 1.0]
    boxes = g.boxes(opening)
    pc, pe = boxes[0][1], boxes[0][2]
    palm = hand.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=(0.5 * pe).tolist(), pos=pc.tolist(), contype=1,
                         conaffinity=2, condim=3)
    palm.friction = [float(mu), 0.005, 0.0001]
    travel = 0.5 * opening
    for k, (name, cen, ext) in enumerate(boxes[1:]):
        sign = 1.0 if k == 0 else -1.0  # finger- moves along +x, finger+ along -x
        fb = hand.add_body(name=name, pos=cen.tolist(), gravcomp=1.0)
        fb.add_joint(name=f"slide{k}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[sign, 0.0, 0.0],
                     range=[0.0, travel],
                     damping=8.0 * math.sqrt(force / max(travel, 1e-6) * s.finger_mass))
        fg = fb.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=(0.5 * ext).tolist(), mass=s.finger_mass,
                         contype=1, conaffinity=2, condim=3)
        fg.friction = [float(mu), 0.005, 0.0001]
        fg.priority = 1
        fg.solref = contact_solref(s.timestep)
        fg.solimp = list(CONTACT_SOLIMP)
        act = spec.add_actuator(name=f"close{k}", target=f"slide{k}", trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.gainprm[0] = 1.0
        act.ctrlrange = [0.0, force]
        act.ctrllimited = True
    # the fingers are coupled (one moves as the other does), as in the Franka Hand and the 2F-85's linkage:
    # the object's weight along the closing axis does not push the pair sideways
    couple = spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1="slide0", name2="slide1",
                               objtype=mujoco.mjtObj.mjOBJ_JOINT)
    couple.data[:5] = [0.0, 1.0, 0.0, 0.0, 0.0]
    couple.solref = [0.005, 1.0]
    m = spec.compile()
    d = mujoco.MjData(m)
    d.ctrl[:] = force
    obj_geoms = {i for i in range(m.ngeom) if m.geom_bodyid[i] == 1}
    finger_geoms = [{i for i in range(m.ngeom) if m.geom_bodyid[i] == m.body(n).id}
                    for n in ("finger-", "finger+")]

    def rel() -> FloatArray:
        # the object's origin in the gripper frame
        Rh = d.xmat[m.body("hand").id].reshape(3, 3)
        return Rh.T @ (d.xpos[1] - d.xpos[m.body("hand").id])

    def touching() -> bool:
        hit = [False, False]
        for c in d.contact[: d.ncon]:
            pair = {int(c.geom1), int(c.geom2)}
            if pair & obj_geoms:
                for k in (0, 1):
                    if pair & finger_geoms[k]:
                        hit[k] = True
        return hit[0] and hit[1]

    def run(seconds: float, motion: Any = None) -> None:
        n = max(1, int(round(seconds / s.timestep)))
        for i in range(n):
            if motion is not None:
                pos, R = motion((i + 1) / n)
                d.mocap_pos[0] = pos
                d.mocap_quat[0] = _quat_of(R)
            mujoco.mj_step(m, d)

    run(s.close)
    # a weak grip closes slowly: wait up to a second more for both pads to touch, then let it settle
    for _ in range(20):
        if touching():
            break
        run(0.05)
    run(0.05)
    ref = rel()
    if not touching():
        return ShakeResult(False, "close", 0.0, mass, _time.perf_counter() - t0)
    m.opt.gravity[:] = [0.0, 0.0, -9.81]
    stages: list[tuple[str, float, Any]] = [("hold", s.hold, None)]
    lifted = c0 + np.array([0.0, 0.0, s.lift])

    def lift(u: float) -> tuple[FloatArray, FloatArray]:
        w = 0.5 - 0.5 * math.cos(math.pi * u)
        return c0 + w * (lifted - c0), R0

    stages.append(("lift", s.lift_time, lift))
    for ax, name in enumerate("xyz"):
        e = np.eye(3)[ax]

        def shake(u: float, e: FloatArray = e) -> tuple[FloatArray, FloatArray]:
            return lifted + s.shake_amplitude * math.sin(2 * math.pi * s.cycles * u) * e, R0

        stages.append((f"shake {name}", s.cycles / s.shake_frequency, shake))
    for ax, name in enumerate("xyz"):
        e = np.eye(3)[ax]

        def twist(u: float, e: FloatArray = e) -> tuple[FloatArray, FloatArray]:
            return lifted, _axis_angle(e, s.twist_amplitude * math.sin(2 * math.pi * s.cycles * u)) @ R0

        stages.append((f"twist {name}", s.cycles / s.twist_frequency, twist))
    slip = 0.0
    for name, dur, motion in stages:
        run(dur, motion)
        slip = float(np.linalg.norm(rel() - ref))
        if not touching() or slip > s.slip:
            return ShakeResult(False, name, slip, mass, _time.perf_counter() - t0)
    return ShakeResult(True, "held", slip, mass, _time.perf_counter() - t0)
