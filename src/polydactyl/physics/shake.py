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
               settings: ShakeSettings | None = None, decompose: bool = True,
               geometry: str = "boxes") -> ShakeResult:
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
    geometry : {"boxes", "model"}
        ``boxes`` (default): the spec's palm and finger boxes. ``model``: the gripper's own kinematic model
        (the spec's ``model``, robosuite's Panda MJCF for ``franka``): its bodies, masses and collision
        geoms, a free hand dragged by the same weld, its finger joints coupled and each pushed closed by
        ``grip_force``; the pose is then a pose of ``gripper_poses(..., geometry="model")``, whose
        ``model_pose`` and ``joints`` place it.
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
    body = add_object(spec, pieces, mass=mass, friction=[float(mu), 0.005, 0.0001], condim=3,
                      timestep=s.timestep)
    if geometry == "model":
        return _shake_model(spec, body, pose, g, force, s, mass, t0)
    if geometry != "boxes":
        raise InvalidInputError(f"geometry must be 'boxes' or 'model', got {geometry!r}")
    hand = spec.worldbody.add_body(name="hand", pos=c0.tolist(), quat=_quat_of(R0).tolist(), gravcomp=1.0)
    hand.add_freejoint(name="hand_free")
    hand.mass = 1.0
    hand.inertia = [0.01, 0.01, 0.01]
    hand.explicitinertial = True
    _drag(spec, "hand", c0, R0)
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

    return _stages(m, d, s, c0, R0, rel, touching, mass, t0)


def _drag(spec: Any, body: str, pos: FloatArray, R: FloatArray) -> None:
    """A kinematic (mocap) target, the first mocap body, that drags ``body`` by a stiff weld.

    The dragged body then has a real velocity, which friction at the pads needs (a mocap body itself is
    teleported with zero velocity).
    """
    mujoco = _mujoco()
    spec.worldbody.add_body(name="target", mocap=True, pos=np.asarray(pos).tolist(),
                            quat=_quat_of(R).tolist())
    weld = spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name1="target", name2=body,
                             objtype=mujoco.mjtObj.mjOBJ_BODY)
    weld.solref = [0.01, 1.0]


def _stages(m: Any, d: Any, s: ShakeSettings, c0: FloatArray, R0: FloatArray, rel: Any, touching: Any,
            mass: float, t0: float, tcp: FloatArray | None = None) -> ShakeResult:
    """Close, then hold, lift, shake and twist (mocap body 0 drags the gripper by its weld); the verdict.

    ``c0, R0`` is the dragged frame's pose; ``tcp`` the TCP in that frame (its origin by default), the point
    the twists turn about.
    """
    import time as _time

    mujoco = _mujoco()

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
    pivot = lifted + (R0 @ tcp if tcp is not None else 0.0)
    for ax, name in enumerate("xyz"):
        e = np.eye(3)[ax]

        def twist(u: float, e: FloatArray = e) -> tuple[FloatArray, FloatArray]:
            A = _axis_angle(e, s.twist_amplitude * math.sin(2 * math.pi * s.cycles * u))
            return pivot + A @ (lifted - pivot), A @ R0

        stages.append((f"twist {name}", s.cycles / s.twist_frequency, twist))
    slip = 0.0
    for name, dur, motion in stages:
        run(dur, motion)
        slip = float(np.linalg.norm(rel() - ref))
        if not touching() or slip > s.slip:
            return ShakeResult(False, name, slip, mass, _time.perf_counter() - t0)
    return ShakeResult(True, "held", slip, mass, _time.perf_counter() - t0)

def _shake_model(spec: Any, body: Any, pose: Any, g: Any, force: float, s: ShakeSettings, mass: float,
                 t0: float) -> ShakeResult:
    """:func:`shake_test` with the gripper's own model (``geometry="model"``)."""
    from ..grippers.geometry import model_geometry

    mujoco = _mujoco()
    if not g.model:
        raise InvalidInputError(f"the {g.name} spec names no kinematic model: the shake test with "
                                "geometry='model' needs one")
    geo = model_geometry(g.model)
    hand = geo.hand
    T = np.asarray(getattr(pose, "pose", pose), dtype=np.float64)
    opening = min(float(getattr(pose, "opening", geo.max_opening)), geo.max_opening)
    q0, _ = geo.at(opening)
    M = T @ geo.root(opening)  # the model's root frame in the object frame
    for gm in body.geoms:
        gm.contype = 3  # robosuite's finger meshes collide by conaffinity 1 only
        gm.priority = 2  # the object's friction and contact parameters win over the file's
    hs = hand._spec.copy()
    for a in list(hs.actuators):
        hs.delete(a)
    for e in list(hs.equalities):
        hs.delete(e)
    frame = spec.worldbody.add_frame()
    root = frame.attach_body(hs.body(hand._root), "gripper:", "")
    root.pos = M[:3, 3].tolist()
    root.quat = _quat_of(M[:3, :3]).tolist()
    root.alt.type = mujoco.mjtOrientation.mjORIENTATION_QUAT
    root.add_freejoint(name="gripper:free")
    _drag(spec, root.name, M[:3, 3], M[:3, :3])
    names = [f"gripper:{n}" for n in hand.joint_names]
    for k, n in enumerate(names):  # a constant closing force on each finger joint
        act = spec.add_actuator(name=f"close{k}", target=n, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.gainprm[0] = float(hand.closing[k])
        act.ctrlrange = [0.0, force]
        act.ctrllimited = True
    if len(names) == 2:  # the fingers coupled, as in the Franka Hand (the pair does not drift sideways)
        c = spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=names[0], name2=names[1],
                              objtype=mujoco.mjtObj.mjOBJ_JOINT)
        ratio = float(hand.closing[0] * hand.closing[1])  # both close together: dq0 / dq1 = c0 / c1
        c.data[:5] = [float(q0[0] - ratio * q0[1]), ratio, 0.0, 0.0, 0.0]
        c.solref = [0.005, 1.0]
    m = spec.compile()
    rid = m.body(root.name).id
    for b in range(m.nbody):  # the hand floats (gravity compensated): only the weld holds it
        a = b
        while a not in (rid, 0):
            a = int(m.body_parentid[a])
        if a == rid:
            m.body_gravcomp[b] = 1.0
    d = mujoco.MjData(m)
    for n, v in zip(names, q0, strict=True):
        d.qpos[m.joint(n).qposadr[0]] = v
    mujoco.mj_forward(m, d)
    d.ctrl[:] = force
    oid = m.body(body.name).id
    obj_geoms = {i for i in range(m.ngeom) if m.geom_bodyid[i] == oid}
    tips = [m.body(f"gripper:{t}").id for t in hand.fingertips]

    finger_bodies = []  # each fingertip and its links below the root (the finger that presses)
    for t in tips:
        chain, b = set(), t
        while b not in (rid, 0):
            chain.add(b)
            b = int(m.body_parentid[b])
        finger_bodies.append(chain)

    def rel() -> FloatArray:
        Rh = d.xmat[rid].reshape(3, 3)
        return Rh.T @ (d.xpos[oid] - d.xpos[rid])

    def touching() -> bool:
        hit = [False, False]
        for c in d.contact[: d.ncon]:
            a, b = int(c.geom1), int(c.geom2)
            if a in obj_geoms or b in obj_geoms:
                other = int(m.geom_bodyid[b if a in obj_geoms else a])
                for k in (0, 1):
                    if other in finger_bodies[k]:
                        hit[k] = True
        return hit[0] and hit[1]

    c0, R0 = M[:3, 3].copy(), M[:3, :3].copy()
    tcp = np.asarray(np.linalg.inv(geo.root(opening))[:3, 3], dtype=np.float64)  # the twists turn about it
    return _stages(m, d, s, c0, R0, rel, touching, mass, t0, tcp=tcp)
