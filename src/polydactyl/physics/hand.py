r"""A kinematic hand's grasp in MuJoCo, DexGraspBench's test (:func:`verify_hand`).

The hand (:func:`polydactyl.hands.load_hand`) is fixed in space at the grasp's palm pose; every joint is
driven by a position servo; the object is a free body of ``object_mass`` (100 g, as DexGraspBench), its
non-convex meshes as CoACD convex pieces (MuJoCo collides meshes as convex hulls). Gravity is off: the loads
are the question.

1. **Replay.** The joints start at the pregrasp targets with the object at rest in its own frame; the servo
   targets move linearly to the grasp over ``close`` seconds, then to the squeeze over ``squeeze``
   seconds, then hold for ``settle`` seconds (pregrasp -> grasp and grasp -> squeeze are separate
   stages, as in DexGraspBench: one interpolation from pregrasp to squeeze closes fingers out of order).
2. **Loads.** From that state, one run per direction: a force of ``acceleration`` times the object's mass
   (10 m/s^2, DexGraspBench's, about the object's weight) at its centre of mass along +x, -x, +y, -y, +z,
   -z of the object frame, held for ``hold`` seconds.
3. **Verdict.** A direction is **held** when, at every check (each ``check`` seconds) and at the end, the
   centre of mass is within ``translation`` (5 cm) of where it started (before the replay) and the object
   has turned by at most ``rotation`` (15 degrees), DexGraspBench's thresholds. The grasp **holds** when
   every direction is held.

The servos, not the file's actuators, drive the joints: the wheels' hands were tuned for their own tasks
(gymnasium-robotics' Shadow hand has ``kp = 1`` on the fingers; robosuite's grippers drive coupled
tendons from a robot's controller). One servo per joint, with the couplings' equality constraints kept and
the targets satisfying them, makes hands comparable; ``kp`` is a stiffness per joint (N m/rad for hinges,
``kp_slide`` N/m for slides). The object's geoms have contact priority, so their friction (``mu`` sliding
and DexGraspBench's torsional 0.02, ``condim`` 4; ``torsion=0`` gives the hard fingers the certificate
assumes), the elliptic cone and the stiff contact ``solref`` (two time steps) set every hand-object
contact. ``impratio`` and ``noslip_iterations`` keep static
friction from creeping (MuJoCo's soft contacts creep under a sustained load, mujoco issue 3328).
"""

from __future__ import annotations

import copy
import json
import math
import os
import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .._typing import FloatArray
from ..errors import InvalidInputError
from ._model import _as_object, _collision_meshes, _mujoco, add_object, configure

__all__ = ["HandSimSettings", "HandVerification", "verify_hand"]

DIRECTIONS = ("+x", "-x", "+y", "-y", "+z", "-z")


@dataclass(frozen=True)
class HandSimSettings:
    """Every setting of the hand simulation (SI units); the defaults follow DexGraspBench where it has one.

    Parameters
    ----------
    object_mass : float
        kg (0.1, DexGraspBench's); the inertia follows from the shape at uniform density.
    kp, kp_slide : float
        Position-servo stiffness per hinge joint (N m/rad) and per slide joint (N/m).
    damping_time : float
        Servo damping as ``kv = damping_time * kp`` (seconds).
    armature : float
        The smallest armature (reflected rotor inertia) of every hand joint, kg m^2 (kg for slides): a joint
        whose file gives less gets this. The wheels' grippers give none, and robosuite's Jaco fingertips
        weigh 10 g with 8e-7 kg m^2 of inertia; MuJoCo's soft contacts are scaled by the effective mass at
        the contact, so under such weightless links they give way millimetres and the object squirts out.
        1e-3 is the Shadow hand file's own smallest value (Gymnasium-Robotics).
    compensate_springs : bool
        The servo targets feed forward the hand's passive spring torques at the target (joint and tendon
        stiffness: robosuite's Jaco has return springs of 3 N/m on its coupling tendons, which pull a
        position servo of ``kp`` 5 about 0.06 rad off its target), so an unloaded joint rests at its
        target, as a hand controller with spring compensation does.
    timestep : float
        Seconds (2 ms).
    impratio : float
    noslip_iterations : int
    close, squeeze, settle : float
        Seconds from pregrasp to grasp targets, from grasp to squeeze targets, and holding the squeeze (at
        least five of the servos' slowest time constants, ``(joint damping + kv) / kp``: a hand file's
        joint damping can make them slow).
    torsion : float
        Torsional friction coefficient (a length, m: torque per unit normal force), DexGraspBench's 0.02;
        0 gives hard-finger contacts (``condim`` 3) as the certificate assumes.
    acceleration : float
        The external force per unit mass, m/s^2 (DexGraspBench's 10, about the object's weight).
    hold : float
        Seconds each load is held.
    check : float
        Seconds between displacement checks (a run stops at the first failed check).
    translation : float
        Largest displacement of the centre of mass that counts as held, m (DexGraspBench's 5 cm).
    rotation : float
        Largest rotation that counts as held, radians (DexGraspBench's 15 degrees).
    """

    object_mass: float = 0.1
    kp: float = 5.0
    kp_slide: float = 500.0
    damping_time: float = 0.02
    armature: float = 1e-3
    compensate_springs: bool = True
    timestep: float = 2e-3
    impratio: float = 10.0
    noslip_iterations: int = 10
    close: float = 0.3
    squeeze: float = 0.2
    settle: float = 0.1
    torsion: float = 0.02
    acceleration: float = 10.0
    hold: float = 1.0
    check: float = 0.1
    translation: float = 0.05
    rotation: float = math.radians(15.0)

    def __post_init__(self) -> None:
        for name in ("object_mass", "kp", "kp_slide", "damping_time", "timestep", "impratio", "close",
                     "squeeze", "settle", "acceleration", "hold", "check", "translation", "rotation"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
                raise InvalidInputError(f"HandSimSettings.{name} must be a positive number, got {v!r}")
        if isinstance(self.armature, bool) or not isinstance(self.armature, (int, float)) or not (
                math.isfinite(self.armature) and self.armature >= 0):
            raise InvalidInputError(f"HandSimSettings.armature must be >= 0 (kg m^2), got {self.armature!r}")
        if not isinstance(self.compensate_springs, bool):
            raise InvalidInputError("HandSimSettings.compensate_springs must be True or False")
        if not isinstance(self.noslip_iterations, int) or self.noslip_iterations < 0:
            raise InvalidInputError("HandSimSettings.noslip_iterations must be an integer >= 0")
        if not (isinstance(self.torsion, (int, float)) and math.isfinite(self.torsion) and self.torsion >= 0):
            raise InvalidInputError(f"HandSimSettings.torsion must be >= 0, got {self.torsion!r}")
        if self.timestep > 0.01 or self.check < self.timestep:
            raise InvalidInputError("HandSimSettings: timestep at most 10 ms, check at least one step")


@dataclass(frozen=True)
class HandVerification:
    """The outcome of :func:`verify_hand`.

    Attributes
    ----------
    holds : bool
        Every load direction held.
    directions : list of dict
        Per direction: ``direction`` (``"+x"``, ...), ``held``, ``displacement`` (m) and ``rotation``
        (radians) at the end of the run or at the check that failed, ``seconds`` it lasted.
    grasp_displacement, grasp_rotation : float
        How far the replay itself moved the object before any load.
    touching : list of str
        Hand bodies touching the object after the squeeze.
    penetration : float
        The deepest hand-object penetration at the grasp configuration before simulating (MuJoCo's signed
        distance on the collision model), m.
    hand, mu : str, float
    seconds : float
        Wall time.
    settings : HandSimSettings
    """

    holds: bool
    directions: list[dict[str, Any]]
    grasp_displacement: float
    grasp_rotation: float
    touching: list[str]
    penetration: float
    hand: str
    mu: float
    seconds: float
    settings: HandSimSettings

    def __bool__(self) -> bool:
        return self.holds

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {"holds": self.holds, "directions": self.directions,
                "grasp_displacement": self.grasp_displacement, "grasp_rotation": self.grasp_rotation,
                "touching": self.touching, "penetration": self.penetration, "hand": self.hand, "mu": self.mu,
                "seconds": self.seconds, "settings": asdict(self.settings)}


def _targets(hand: Any, doc: Any, key: str) -> FloatArray:
    """Joint values of one stage from a grasp document (a dict keyed by joint name) or an array."""
    v = doc.get(key) if isinstance(doc, dict) else None
    if v is None:
        raise InvalidInputError(f"the hand grasp has no {key!r} joint targets")
    try:
        return np.asarray(hand._check_q(v), dtype=np.float64)
    except InvalidInputError as exc:
        raise InvalidInputError(f"the grasp's {key!r} joints do not match the hand {hand.name!r} (was it "
                                f"made for another hand?): {exc}") from None


def _grasp_doc(grasp: Any, index: int) -> tuple[dict[str, Any], Any, float | None]:
    """One grasp as a dict (palm_pose, joints, pregrasp, squeeze), its hand (or name) and mu if recorded."""
    from ..hands.grasps import HandGrasp, HandGrasps

    if isinstance(grasp, (str, bytes)) or hasattr(grasp, "__fspath__"):
        path = os.fspath(grasp)
        try:
            with open(path) as fh:
                grasp = json.load(fh)
        except (OSError, ValueError) as exc:
            raise InvalidInputError(f"cannot read the hand grasp {path!r}: {exc}") from exc
    if isinstance(grasp, HandGrasps):
        if not len(grasp):
            raise InvalidInputError("the hand grasps are empty: there is no grasp to verify")
        if not -len(grasp) <= index < len(grasp):
            raise InvalidInputError(f"grasp index {index} is out of range: there are {len(grasp)}")
        return grasp[index].to_dict(grasp.hand), grasp.hand, float(grasp.mu)
    if isinstance(grasp, HandGrasp):
        return {"palm_pose": grasp.palm_pose, "joints": grasp.q, "pregrasp": grasp.pregrasp,
                "squeeze": grasp.squeeze}, None, None
    if isinstance(grasp, dict) and "grasps" in grasp:
        gs = grasp["grasps"]
        if not isinstance(gs, list) or not gs:
            raise InvalidInputError("the hand-grasp document lists no grasps")
        if not -len(gs) <= index < len(gs):
            raise InvalidInputError(f"grasp index {index} is out of range: the document has {len(gs)}")
        mu = grasp.get("mu")
        return gs[index], grasp.get("hand"), None if mu is None else float(mu)
    if isinstance(grasp, dict) and "palm_pose" in grasp:
        return grasp, None, None
    raise InvalidInputError(
        "a hand grasp is a HandGrasp, the result of hand_grasps, or its JSON (polydactyl grasp --hand --json)"
        f"; got {type(grasp).__name__}")


def _angle(q0: FloatArray, q1: FloatArray) -> float:
    """Rotation angle between two unit quaternions."""
    return float(2.0 * math.acos(min(1.0, abs(float(np.dot(q0, q1))) / float(np.linalg.norm(q1)))))


def _build_sim(o: Any, hand: Any, palm_pose: FloatArray, mu: float, s: HandSimSettings,
               decompose: bool) -> tuple[Any, dict[str, int]]:
    mujoco = _mujoco()
    spec = hand.mjspec(palm_pose)
    configure(spec, timestep=s.timestep, impratio=s.impratio, noslip_iterations=s.noslip_iterations)
    for a in list(spec.actuators):
        spec.delete(a)
    keep = set(hand.coupling_names)
    for e in list(spec.equalities):  # couplings the joint limits never allow are not enforced (hand.warnings)
        kinds = (int(mujoco.mjtEq.mjEQ_JOINT), int(mujoco.mjtEq.mjEQ_TENDON))
        if int(e.type) in kinds and e.name and f"equality {e.name}" not in keep:
            spec.delete(e)
    for name in hand.joint_names:
        j = spec.joint(name)
        slide = int(j.type) == int(mujoco.mjtJoint.mjJNT_SLIDE)
        kp = s.kp_slide if slide else s.kp
        j.armature = max(float(j.armature), s.armature)
        a = spec.add_actuator(name=f"servo:{name}", target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        a.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        a.gainprm[0] = kp
        a.biasprm[:3] = [0.0, -kp, -s.damping_time * kp]
    pieces, _ = _collision_meshes(o, decompose)
    body = add_object(spec, pieces, mass=s.object_mass, friction=[mu, s.torsion, 0.0],
                      condim=4 if s.torsion > 0 else 3,
                      timestep=s.timestep, name="polydactyl:object")
    for g in body.geoms:
        g.priority = 2  # the object's friction and contact parameters win over the hand file's
    m = spec.compile()
    return m, {n: int(m.joint(n).qposadr[0]) for n in hand.joint_names}


def _servo_targets(m: Any, adr: Any, dofs: list[int], gains: FloatArray, q: FloatArray,
                   compensate: bool) -> FloatArray:
    """The servos' controls that hold joints ``q`` at rest: ``q`` less the passive torques there over ``kp``.

    The hand's springs (joint and tendon stiffness) are linear in the joints, so compensating the stages'
    end targets compensates every target interpolated between them.
    """
    if not compensate:
        return q.copy()
    mujoco = _mujoco()
    d = mujoco.MjData(m)
    d.qpos[adr] = q
    mujoco.mj_forward(m, d)
    return np.asarray(q - d.qfrc_passive[dofs] / gains, dtype=np.float64)


def verify_hand(obj: Any, grasp: Any, hand: Any = None, *, index: int = 0, mu: float | None = None,
                settings: HandSimSettings | None = None, decompose: bool = True) -> HandVerification:
    """Replay a hand grasp in MuJoCo and load the object along six directions (see the module's text).

    Parameters
    ----------
    obj : Mesh or str
        The object, in the frame the grasp was made in.
    grasp : HandGrasp, HandGrasps, dict or path
        A grasp (palm pose, joints, pregrasp and squeeze targets), a :func:`~polydactyl.hands.hand_grasps`
        result or its JSON (``index`` picks the grasp).
    hand : str, path or Hand, optional
        The hand (by default the one the document names).
    index : int
    mu : float, optional
        Friction between the hand and the object (by default the grasp's, else 0.5).
    settings : HandSimSettings
    decompose : bool
        Decompose a non-convex object into convex pieces (CoACD), or refuse it.

    Returns
    -------
    HandVerification
    """
    from ..hands.model import load_hand

    mujoco = _mujoco()
    t0 = time.perf_counter()
    if settings is not None and not isinstance(settings, HandSimSettings):
        raise InvalidInputError(f"settings must be a HandSimSettings, got {type(settings).__name__}")
    s = settings or HandSimSettings()
    if isinstance(index, bool) or not isinstance(index, int):
        raise InvalidInputError(f"index must be an integer, got {index!r}")
    doc, doc_hand, doc_mu = _grasp_doc(grasp, index)
    if hand is None:
        if doc_hand is None:
            raise InvalidInputError("the grasp does not name its hand: pass hand=...")
        hand = doc_hand
    h = load_hand(hand)
    if isinstance(doc_hand, str) and doc_hand != h.name:
        raise InvalidInputError(f"the grasp was made for the hand {doc_hand!r}, not {h.name!r}")
    mu = doc_mu if mu is None else mu
    mu = 0.5 if mu is None else mu
    if isinstance(mu, bool) or not isinstance(mu, (int, float)) or not (math.isfinite(mu) and mu > 0):
        raise InvalidInputError(f"mu must be a positive number, got {mu!r}")
    T = np.asarray(doc["palm_pose"], dtype=np.float64)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)) or not np.allclose(T[:3, :3].T @ T[:3, :3], np.eye(3),
                                                                        atol=1e-6):
        raise InvalidInputError("the grasp's palm_pose must be a 4x4 rigid transform")
    q_grasp = _targets(h, doc, "joints")
    q_pre = _targets(h, doc, "pregrasp")
    q_sq = _targets(h, doc, "squeeze")
    o = _as_object(obj)
    m, qadr = _build_sim(o, h, T, float(mu), s, decompose)
    d = mujoco.MjData(m)
    adr = np.array([qadr[n] for n in h.joint_names], dtype=np.int64)
    obj_id = m.body("polydactyl:object").id
    obj_geoms = {g for g in range(m.ngeom) if int(m.geom_bodyid[g]) == obj_id}
    free_adr = int(m.jnt_qposadr[m.body_jntadr[obj_id]])

    # penetration at the grasp configuration itself
    d.qpos[adr] = q_grasp
    mujoco.mj_forward(m, d)
    pen = 0.0
    for c in d.contact[: d.ncon]:
        if {int(c.geom1), int(c.geom2)} & obj_geoms:
            pen = max(pen, -float(c.dist))
    mujoco.mj_resetData(m, d)
    d.qpos[adr] = q_pre
    d.ctrl[:] = q_pre
    mujoco.mj_forward(m, d)
    com0 = d.xipos[obj_id].copy()
    quat0 = d.qpos[free_adr + 3: free_adr + 7].copy()

    gains = np.array([float(m.actuator_gainprm[a, 0]) for a in range(m.nu)])
    dofs = [int(m.jnt_dofadr[m.joint(n).id]) for n in h.joint_names]
    ctrl_pre, ctrl_grasp, ctrl_sq = (_servo_targets(m, adr, dofs, gains, q, s.compensate_springs)
                                     for q in (q_pre, q_grasp, q_sq))
    d.ctrl[:] = ctrl_pre

    def run(seconds: float, a: FloatArray | None = None, b: FloatArray | None = None) -> None:
        n = max(1, int(round(seconds / s.timestep)))
        for i in range(n):
            if a is not None and b is not None:
                d.ctrl[:] = a + (b - a) * ((i + 1) / n)
            mujoco.mj_step(m, d)

    def moved() -> tuple[float, float]:
        return (float(np.linalg.norm(d.xipos[obj_id] - com0)),
                _angle(quat0, d.qpos[free_adr + 3: free_adr + 7]))

    run(s.close, ctrl_pre, ctrl_grasp)
    run(s.squeeze, ctrl_grasp, ctrl_sq)
    # the joints' own damping (the file's) slows the servos: settle for five of their slowest time constants
    lag = float(np.max((m.dof_damping[dofs] + s.damping_time * gains) / gains)) if len(dofs) else 0.0
    run(max(s.settle, 5.0 * lag))
    gdisp, grot = moved()
    touching = sorted({
        mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(m.geom_bodyid[g])) or str(g)
        for c in d.contact[: d.ncon] for g in (int(c.geom1), int(c.geom2))
        if {int(c.geom1), int(c.geom2)} & obj_geoms and g not in obj_geoms})
    squeezed = copy.copy(d)
    weight = s.acceleration * float(m.body_subtreemass[obj_id])
    rows = []
    for k, name in enumerate(DIRECTIONS):
        d = copy.copy(squeezed)
        f = np.zeros(3)
        f[k // 2] = weight if k % 2 == 0 else -weight
        d.xfrc_applied[obj_id, :3] = f
        held, t = True, 0.0
        dx, ang = moved()
        while t < s.hold - 1e-12:
            step = min(s.check, s.hold - t)
            run(step)
            t += step
            dx, ang = moved()
            if dx > s.translation or ang > s.rotation:
                held = False
                break
        rows.append({"direction": name, "held": held, "displacement": dx, "rotation": ang, "seconds": t})
    holds = all(r["held"] for r in rows)
    return HandVerification(holds, rows, gdisp, grot, touching, pen, h.name, float(mu),
                            time.perf_counter() - t0, s)
