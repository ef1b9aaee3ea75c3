"""Compliant grasps in MuJoCo: passive closure checked by small kicks (:func:`verify_passive`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._typing import FloatArray
from .._validate import make_rng
from ..errors import InvalidInputError
from ._model import _mujoco, _quat_of, new_spec
from .fingertips import _disp

__all__ = ["PassiveVerification", "verify_passive"]


@dataclass(frozen=True)
class PassiveVerification:
    """MuJoCo's verdict on a compliant grasp (:func:`verify_passive`).

    Attributes
    ----------
    stable : bool
        Every small kick died away (the object returned to ``q = 0``).
    slipped : bool
        Some contact force left its friction cone during the runs (the model's contacts stick; this says
        the real fingers would have slipped).
    growth : (n,) float
        Per kick, the largest displacement over the run divided by the kick's expected amplitude.
    final : (n,) float
        Per kick, the displacement at the end, divided by the same amplitude.
    amplitude : float
        The kicks' expected amplitude (length units; rotations times the grasp's length).
    duration, timestep : float
    decision : dict
        :func:`polydactyl.passive.decide` on the same grasp, for comparison.
    agrees : bool
        MuJoCo's ``stable`` equals the decision's ``stable``.
    """

    stable: bool
    slipped: bool
    growth: FloatArray
    final: FloatArray
    amplitude: float
    duration: float
    timestep: float
    decision: dict[str, Any]
    agrees: bool

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {"stable": self.stable, "slipped": self.slipped, "growth": self.growth.tolist(),
                "final": self.final.tolist(), "amplitude": self.amplitude, "duration": self.duration,
                "timestep": self.timestep, "agrees": self.agrees,
                "decision_stable": bool(self.decision["stable"])}


def verify_passive(spec: Any, *, kicks: int = 6, seed: int = 0, max_steps: int = 40_000
                   ) -> PassiveVerification:
    """Simulate a compliant grasp in MuJoCo and decide its stability by small kicks.

    The model follows the passive-closure mechanics (compliant and fixed-force contacts at body-fixed
    points): each compliant contact is a light finger on slide joints along the eigenvectors of its
    stiffness ``K_i`` (stiffness the eigenvalues, rest positions giving the preload ``F_i0``), attached to
    the object at the contact point by a ``connect`` constraint (the contact sticks, as the theory
    assumes); a fixed-force contact is a constant world-frame force at its body-fixed point. Planar grasps
    move in the plane (two slides and a hinge). From ``q = 0`` the object gets ``kicks`` small random
    velocity kicks (one run each, light damping on the fingers); the grasp is stable when every run
    returns, unstable when one grows a hundredfold. Time step and duration follow the grasp's own natural
    frequencies (from its mass, inertia and the Hessian's scale). Contact forces are checked against their
    friction cones along the way (``slipped``).

    Parameters
    ----------
    spec : PassiveSpec, dict or path
        A passive-grasp document (see docs/passive.md).
    kicks : int
    seed : int
    max_steps : int
        Most simulation steps per run.

    Returns
    -------
    PassiveVerification

    Raises
    ------
    InvalidInputError
        Rigid (Hertz) contacts, which this model does not build; bad arguments.
    """
    from ..passive import PassiveSpec, decide, parse_spec, read_spec

    mujoco = _mujoco()
    if isinstance(spec, (str, bytes)) or hasattr(spec, "__fspath__"):
        spec = read_spec(str(spec))
    elif isinstance(spec, dict):
        spec = parse_spec(spec)
    if not isinstance(spec, PassiveSpec):
        raise InvalidInputError(f"verify_passive takes a passive spec (dict, path or PassiveSpec), got "
                                f"{type(spec).__name__}")
    if isinstance(kicks, bool) or not isinstance(kicks, int) or not 1 <= kicks <= 100:
        raise InvalidInputError(f"kicks must be an integer in [1, 100], got {kicks!r}")
    if isinstance(max_steps, bool) or not isinstance(max_steps, int) or not 1 <= max_steps <= 10**8:
        raise InvalidInputError(f"max_steps must be an integer in [1, 1e8], got {max_steps!r}")
    make_rng(seed)  # a bad seed is refused before any simulation
    g = spec.grasp
    if "rigid" in g.kinds:
        raise InvalidInputError(
            "verify_passive builds compliant and fixed-force contacts; rigid (Hertz) contacts are not "
            "modelled in MuJoCo here (decide them with polydactyl.passive.decide)"
        )
    dec = decide(g)
    d = g.points.shape[1]
    P = np.asarray(g.points, dtype=np.float64)
    mass = float(spec.mass)
    com = np.asarray(spec.center_of_mass, dtype=np.float64)
    L = float(np.linalg.norm(P - com, axis=1).max()) or 1.0
    if d == 2:
        Jz = float(spec.inertia)
        inertia = np.array([Jz / 2, Jz / 2, Jz])
        Mdiag = np.array([mass, mass, Jz])
    else:
        Iw, Rv = np.linalg.eigh(np.asarray(spec.inertia, dtype=np.float64))
        inertia = Iw
        Mdiag = np.concatenate([[mass] * 3, Iw])
    H = np.asarray(dec.hessian, dtype=np.float64)
    lam = np.abs(np.linalg.eigvals(np.diag(1 / np.sqrt(Mdiag)) @ H @ np.diag(1 / np.sqrt(Mdiag))))
    lam = lam[lam > 1e-12 * max(lam.max(), 1e-300)] if lam.max() > 0 else np.array([1.0])
    w_max, w_min = float(np.sqrt(lam.max())), float(np.sqrt(lam.min()))
    dt = min(1e-3, 0.02 * 2 * math.pi / w_max)
    duration = min(max(8 * 2 * math.pi / w_min, 0.5), max_steps * dt)
    nsteps = int(round(duration / dt))
    need = math.ceil(2 * math.pi / w_min / dt)
    if nsteps < need:  # a run shorter than the slowest mode's period decides nothing
        raise InvalidInputError(
            f"max_steps={max_steps} covers {max_steps * dt:.3g} s, less than one period of the grasp's "
            f"slowest mode ({2 * math.pi / w_min:.3g} s at the time step {dt:.3g} s); pass max_steps >= "
            f"{need}")
    fm = 1e-3 * mass
    # no contacts (the fingers are attached by connect constraints): friction options do not apply
    spc = new_spec(timestep=dt, impratio=1.0, noslip_iterations=0)
    body = spc.worldbody.add_body(name="object")
    if d == 2:
        body.add_joint(name="x", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
        body.add_joint(name="y", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 1, 0])
        body.add_joint(name="theta", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1])
        body.ipos = [float(com[0]), float(com[1]), 0.0]
    else:
        body.add_freejoint(name="free")
        body.ipos = com.tolist()
        q = _quat_of(Rv)
        body.iquat = q.tolist()
    body.mass = mass
    body.inertia = inertia.tolist()
    body.explicitinertial = True
    fixed: list[tuple[FloatArray, FloatArray]] = []
    P3 = np.c_[P, np.zeros(len(P))] if d == 2 else P
    for i, kind in enumerate(g.kinds):
        F0 = np.asarray(g.preload[i], dtype=np.float64)
        if kind == "fixed":
            fixed.append((P3[i], np.r_[F0, 0.0] if d == 2 else F0))
            continue
        K = np.asarray(g.stiffness[i], dtype=np.float64)
        kw, kv = np.linalg.eigh(0.5 * (K + K.T))
        fb = spc.worldbody.add_body(name=f"finger{i}", pos=P3[i].tolist())
        for j in range(d):
            axis = np.r_[kv[:, j], 0.0] if d == 2 else kv[:, j]
            kj = max(float(kw[j]), 0.0)
            fj = float(F0 @ kv[:, j])
            # the spring pushes the finger (and the object it holds) with F0 . e_j at q = 0
            c = 2.0 * math.sqrt(max(kj, 1e-12) * mass)
            if kj > 1e-12 * max(float(kw.max()), 1e-300):
                fb.add_joint(name=f"f{i}_{j}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis.tolist(),
                             stiffness=kj, springref=fj / kj, damping=0.05 * c)
            else:  # a zero-stiffness direction carries its preload as a constant force
                fb.add_joint(name=f"f{i}_{j}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis.tolist(),
                             damping=0.05 * c)
                fixed.append((P3[i], fj * axis))
        fb.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[1e-3 * L, 0, 0], mass=fm, contype=0,
                    conaffinity=0)
        eq = spc.add_equality(type=mujoco.mjtEq.mjEQ_CONNECT, name1=f"finger{i}", name2="object",
                              objtype=mujoco.mjtObj.mjOBJ_BODY)
        eq.data[:3] = [0.0, 0.0, 0.0]
        eq.solref = [2 * dt, 1.0]
    m = spc.compile()
    data = mujoco.MjData(m)
    rng = make_rng(seed)
    amp = 1e-4 * L
    nq_obj = 3 if d == 2 else 7
    growth, final = np.zeros(kicks), np.zeros(kicks)
    slipped = False
    eq_rows = None
    for r in range(kicks):
        mujoco.mj_resetData(m, data)
        v = rng.normal(size=3 if d == 2 else 6)
        v /= np.linalg.norm(v)
        # a velocity giving the amplitude ``amp`` in the slowest mode: v = amp * w_min (rotations / L)
        scale = amp * w_min
        qv = np.concatenate([v[: d], v[d:] / L]) * scale if d == 3 else np.r_[v[:2], v[2] / L] * scale
        data.qvel[: len(qv)] = qv
        peak = 0.0
        chunk = 10
        for step in range(0, nsteps, chunk):
            if fixed:
                _apply_fixed(m, data, fixed, d)
            mujoco.mj_step(m, data, nstep=chunk)
            disp = _passive_disp(data.qpos[:nq_obj], d, L)
            peak = max(peak, disp)
            if eq_rows is None:
                eq_rows = np.flatnonzero(data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY)
            if not slipped and step % 100 == 0:
                slipped = _outside_cones(m, data, g, d)
            if peak > 1e3 * amp:
                break
        growth[r] = peak / amp
        final[r] = _passive_disp(data.qpos[:nq_obj], d, L) / amp
    stable = bool(np.all(growth < 100.0) and np.all(final < 10.0))
    return PassiveVerification(stable, bool(slipped), growth, final, amp, duration, dt, dec.to_dict(),
                               stable == bool(dec.stable))


def _object_pose(qpos: FloatArray, d: int) -> tuple[FloatArray, FloatArray]:
    """Translation (3,) and rotation (3, 3) of the object from its joint coordinates."""
    if d == 2:
        c, s = math.cos(qpos[2]), math.sin(qpos[2])
        return np.array([qpos[0], qpos[1], 0.0]), np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    w, x, y, z = qpos[3:7] / np.linalg.norm(qpos[3:7])
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    return np.asarray(qpos[:3], dtype=np.float64), R


def _apply_fixed(m: Any, data: Any, fixed: list[tuple[FloatArray, FloatArray]], d: int) -> None:
    """Constant world-frame forces at body-fixed points, as a wrench at the object's centre of mass."""
    t, R = _object_pose(data.qpos, d)
    com = data.xipos[1]
    F = np.zeros(3)
    tau = np.zeros(3)
    for r, f in fixed:
        x = t + R @ r
        F += f
        tau += np.cross(x - com, f)
    data.xfrc_applied[1, :3] = F
    data.xfrc_applied[1, 3:] = tau


def _passive_disp(q: FloatArray, d: int, L: float) -> float:
    if d == 2:
        return float(max(math.hypot(q[0], q[1]), L * abs(q[2])))
    return float(_disp(np.asarray(q)[None], L)[0])


def _outside_cones(m: Any, data: Any, g: Any, d: int) -> bool:
    """Whether a connect constraint's force (on the object) has left its contact's friction cone."""
    mujoco = _mujoco()
    _, R = _object_pose(data.qpos, d)
    rows = np.flatnonzero(data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY)
    compliant = [i for i, k in enumerate(g.kinds) if k == "compliant"]
    for e, i in enumerate(compliant):
        if 3 * e + 3 > len(rows):
            break
        # the force on body 2 (the object) of a connect is minus the constraint force on body 1 (the finger)
        f = -np.asarray(data.efc_force[rows[3 * e: 3 * e + 3]])
        n = np.asarray(g.normals[i], dtype=np.float64)
        n3 = R @ (np.r_[n, 0.0] if d == 2 else n)
        fn = float(f @ n3)
        ft = float(np.linalg.norm(f - fn * n3))
        if fn <= 0 or ft > float(g.mu[i]) * fn * (1 + 1e-6):
            return True
    return False
