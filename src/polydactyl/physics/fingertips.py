r"""Physics verification of grasps in MuJoCo (the optional ``physics`` extra).

A certified grasp is a statement about ideal point fingers. :func:`verify` asks a rigid-body simulator the
question grasp datasets are judged by: does the grasp hold the object against disturbances?

**The model.** The object is a free body (gravity off by default). Each contact is a spherical fingertip of
radius ``r`` on a slide joint along the contact's inward normal, its sphere touching the object at the
contact point; the joint is a stiff spring (stiffness ``k``) whose rest position lies ``f_i / k`` inside the
object, so it presses with the preload ``f_i``. The preloads are the grasp's own balanced normal forces (the
certificate's strictly positive combination, from :func:`polydactyl.force_closure`), scaled to a mean of
``preload``: the settled state is the certified equilibrium. Frictionless, hard and soft contacts are
MuJoCo's ``condim`` 1, 3 and 4 (torsional friction ``torsion``, a length). Meshes collide as convex hulls in
MuJoCo, so a non-convex object is decomposed into convex pieces (CoACD) or refused with that reason, never
silently simulated as its hull.

**The test.** After settling, every test wrench is applied from the settled state: ramped over ``ramp``
seconds, then held for ``hold`` seconds. The wrenches are the 12 signed axes of ``(F, tau / L)`` plus
``random`` seeded random unit directions (and, for a grasp that is not force closure, the wrench its
certificate says it cannot resist), each at the magnitudes ``ladder`` times the mean preload (torques
times ``L``, the largest distance from the centre of mass to a contact). The object's displacement is
``d = max(|dx|, L * angle)``. A test is

* **held** when ``d`` at the end stays within the elastic compliance (``compliance`` times the preload over
  the stiffness, i.e. a fraction of the springs' pre-compression) and has stopped growing;
* **escaped** when ``d`` exceeds the escape distance (``escape`` times the tip radius) or grows past the
  springs' pre-compression without stopping;
* **soft** otherwise (it moved further than elastic deformation, but slowly and bounded).

The grasp **holds** when every direction is held at the smallest magnitude of the ladder; the largest
magnitude held per direction is its strength.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from .._typing import FloatArray
from .._validate import make_rng, real_scalar
from ..errors import InvalidInputError
from ..units import physics_size_warnings
from ._model import (
    COACD_THRESHOLD,
    CONTACT_SOLIMP,
    _as_object,
    _collision_meshes,
    _mujoco,
    add_object,
    contact_solref,
    new_spec,
)

__all__ = ["PhysicsSettings", "Verification", "build_model", "verify", "verify_many"]


@dataclass(frozen=True)
class PhysicsSettings:
    """Every setting of the MuJoCo model and test (SI units). The defaults give clean verdicts.

    Parameters
    ----------
    stiffness : float
        Finger spring stiffness, N/m (1e5: stiff, so elastic displacements are tens of micrometres).
    finger_mass : float
        Mass of each fingertip, kg.
    tip_radius : float
        Fingertip radius, m, when the grasp records none (capped at 5% of the object's largest radius).
    preload : float
        Mean normal preload, N.
    object_mass : float
        Mass of the object, kg (its inertia follows from its shape, uniform density).
    timestep : float
        Seconds (1 ms).
    impratio : float
        Frictional-to-normal constraint impedance ratio (10: stiff friction, little creep).
    noslip_iterations : int
        Post-solve no-slip iterations for frictional contacts (>= 10 keeps static friction from creeping;
        frictionless models skip them, having no friction to hold).
    settle : float
        Seconds of settling before any load (up to three more when the object still moves: a weakly held
        object settles slowly).
    ramp, hold : float
        Seconds the load ramps up over, and is then held.
    ladder : tuple of float
        Load magnitudes as fractions of the preload.
    random : int
        Random load directions added to the 12 signed axes.
    compliance : float
        Held if the final displacement is at most ``compliance * preload / stiffness``.
    escape : float
        Escaped if the displacement exceeds ``escape * tip_radius``.
    finger_damping : float
        Damping of the finger joints as a fraction of critical damping.
    gravity : bool
        Gravity along -z (off by default: the grasp's own balance is the question).
    """

    stiffness: float = 1e5
    finger_mass: float = 0.2
    tip_radius: float = 0.004
    preload: float = 5.0
    object_mass: float = 0.5
    timestep: float = 1e-3
    impratio: float = 10.0
    noslip_iterations: int = 10
    settle: float = 0.15
    ramp: float = 0.04
    hold: float = 0.3
    ladder: tuple[float, ...] = (0.02, 0.05, 0.2)
    random: int = 8
    compliance: float = 10.0
    escape: float = 0.5
    finger_damping: float = 1.0
    gravity: bool = False

    def __post_init__(self) -> None:
        for name in ("stiffness", "finger_mass", "tip_radius", "preload", "object_mass", "timestep",
                     "impratio", "settle", "ramp", "hold", "compliance", "escape"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
                raise InvalidInputError(f"PhysicsSettings.{name} must be a positive number, got {v!r}")
        if not self.ladder or any(not (isinstance(x, (int, float)) and x > 0) for x in self.ladder):
            raise InvalidInputError(f"PhysicsSettings.ladder must be positive fractions, got {self.ladder!r}")
        if not isinstance(self.random, int) or not 0 <= self.random <= 1000:
            raise InvalidInputError(
                f"PhysicsSettings.random must be an integer in [0, 1000], got {self.random!r}")
        if not isinstance(self.noslip_iterations, int) or self.noslip_iterations < 0:
            raise InvalidInputError("PhysicsSettings.noslip_iterations must be an integer >= 0")
        if self.timestep > 0.01 or self.ramp < 2 * self.timestep:
            raise InvalidInputError("PhysicsSettings: timestep at most 10 ms, ramp at least two steps")


@dataclass(frozen=True)
class Verification:
    """The outcome of :func:`verify`.

    Attributes
    ----------
    holds : bool
        Every direction held at the smallest load of the ladder.
    settled : bool
        The object came to rest in the fingers before any load (False: not even an equilibrium).
    directions : (n, 6) float
        Unit test directions in ``(F, tau / L)``.
    magnitudes : (m,) float
        Load magnitudes, N (the ladder times the mean preload).
    verdicts : (n, m) str
        ``"held"``, ``"soft"`` or ``"escaped"`` per direction and magnitude.
    displacement : (n, m) float
        Final displacement ``max(|dx|, L angle)``, m.
    strength : (n,) float
        Largest magnitude held per direction (0 if none), N.
    traces : (n, m, s) float
        Displacement at every sample time (``times``) of every test.
    times : (s,) float
    preloads : (k,) float
        Finger preloads, N.
    settle_displacement : float
        How far the object moved while settling, m.
    length : float
        ``L``: torques are divided by it (m).
    tip_radius : float
    model : str
        Contact model (frictionless, hard or soft).
    decomposed : int
        Convex pieces of the object's collision model (1: convex).
    placement_shift : float
        Largest distance a fingertip was moved along its normal to touch the decomposed model (m).
    seconds : float
    settings : PhysicsSettings
    """

    holds: bool
    settled: bool
    directions: FloatArray
    magnitudes: FloatArray
    verdicts: Any
    displacement: FloatArray
    strength: FloatArray
    traces: FloatArray = field(repr=False)
    times: FloatArray = field(repr=False)
    preloads: FloatArray = field(repr=False)
    settle_displacement: float = 0.0
    length: float = 1.0
    tip_radius: float = 0.0
    model: str = "frictionless"
    decomposed: int = 1
    placement_shift: float = 0.0
    seconds: float = 0.0
    settings: PhysicsSettings = field(default_factory=PhysicsSettings, repr=False)
    warnings: tuple[str, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.holds)

    def counts(self) -> dict[str, int]:
        """How many tests ended held, soft and escaped."""
        v = np.asarray(self.verdicts)
        return {k: int(np.sum(v == k)) for k in ("held", "soft", "escaped")}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no traces)."""
        return {
            "holds": bool(self.holds), "settled": bool(self.settled), "model": self.model,
            "warnings": list(self.warnings), "counts": self.counts(), "magnitudes": self.magnitudes.tolist(),
            "directions": self.directions.tolist(), "verdicts": np.asarray(self.verdicts).tolist(),
            "displacement": self.displacement.tolist(), "strength": self.strength.tolist(),
            "preloads": self.preloads.tolist(), "settle_displacement": self.settle_displacement,
            "length": self.length, "tip_radius": self.tip_radius, "decomposed": self.decomposed,
            "placement_shift": self.placement_shift, "seconds": self.seconds,
            "settings": asdict(self.settings),
        }


# ------------------------------------------------------------------------------------------ the grasp


def _grasp_arrays(grasp: Any) -> tuple[FloatArray, FloatArray, FloatArray, str, FloatArray, float]:
    """points, normals, mu (k,), model, torsion (k,), finger radius from any grasp form."""
    from ..io import GraspDocument, parse_grasp, read_grasp

    radius = 0.0
    if isinstance(grasp, (str, bytes)) or hasattr(grasp, "__fspath__"):
        grasp = read_grasp(grasp)
    if hasattr(grasp, "quality") and hasattr(grasp, "points"):  # a PlannedGrasp: hard contacts, its mu
        mu_q = np.broadcast_to(np.asarray(grasp.quality.mu, dtype=np.float64), (len(grasp.points),))
        r = float(getattr(getattr(grasp, "size", None), "radius", 0.0) or 0.0)
        return (np.asarray(grasp.points, dtype=np.float64), np.asarray(grasp.normals, dtype=np.float64),
                mu_q.copy(), "hard", np.zeros(len(grasp.points)), r)
    if hasattr(grasp, "to_dict") and hasattr(grasp, "points") and not isinstance(grasp, GraspDocument):
        size = getattr(grasp, "size", None)
        radius = float(getattr(size, "radius", 0.0) or 0.0)
        grasp = grasp.to_dict()
    if isinstance(grasp, dict):
        radius = float(grasp.get("finger_radius") or radius or 0.0)
        model = grasp.get("model")
        doc = parse_grasp(grasp)
    elif isinstance(grasp, GraspDocument):
        doc, model = grasp, grasp.model
    elif isinstance(grasp, tuple) and len(grasp) == 2:
        from .._validate import real_array

        p = real_array(grasp[0], "grasp points", ndim=2, last=3, what="a (k, 3) array of contact points")
        n = real_array(grasp[1], "grasp normals", ndim=2, last=3, what="a (k, 3) array of contact normals")
        if len(p) != len(n):
            raise InvalidInputError(f"the grasp has {len(p)} points but {len(n)} normals")
        return p, n, np.zeros(len(p)), "frictionless", np.zeros(len(p)), 0.0
    else:
        raise InvalidInputError(
            "a grasp is a grasp document (dict or path), a Grip / PlannedGrasp, or a (points, normals) pair; "
            f"got {type(grasp).__name__}"
        )
    mu = np.asarray(doc.mu, dtype=np.float64)
    if model is None:
        model = "frictionless" if (doc.cone == "frictionless" or not np.any(mu > 0)) else (
            "soft" if np.any(doc.torsion > 0) else "hard")
    return doc.points, doc.normals, mu, str(model), doc.torsion, radius


def _preloads(points: FloatArray, normals: FloatArray, mu: FloatArray, model: str, torsion: FloatArray,
              ref: FloatArray, scale: float) -> tuple[FloatArray, bool, FloatArray | None]:
    """Balanced normal forces (the certificate's), or uniform ones when no equilibrium exists.

    Also the unresisted wrench of a grasp that is not force closure (in ``(F, tau / scale)``), or None.
    """
    from ..closure import force_closure

    kw: dict[str, Any] = {"torque_reference": ref, "torque_scale": scale}
    if model == "frictionless":
        r = force_closure(points, normals, **kw)
    elif model == "soft":
        r = force_closure(points, normals, mu, model="soft", torsion=np.maximum(torsion, 1e-6 * scale),
                          cone="pyramid:8", **kw)
    else:
        r = force_closure(points, normals, mu, cone="pyramid:8", **kw)
    weak = None if r.closure else np.asarray(r.direction, dtype=np.float64)
    if not r.equilibrium:
        return np.ones(len(points)), False, weak
    f = np.asarray(r.forces, dtype=np.float64)
    fn = f if f.ndim == 1 else np.einsum("ij,ij->i", f[:, :3] if f.shape[1] > 3 else f, normals)
    fn = np.clip(fn, 0.0, None)
    if fn.max() <= 0:
        return np.ones(len(points)), False, weak
    # fingers the balance does not use still touch: a small floor keeps them in contact
    fn = np.maximum(fn, 0.05 * fn.max())
    return fn, True, weak


# ------------------------------------------------------------------------------------------ the model


def build_model(obj: Any, points: FloatArray, normals: FloatArray, preloads: FloatArray, *, mu: FloatArray,
                model: str, torsion: FloatArray, tip_radius: float,
                settings: PhysicsSettings | None = None, decompose: bool = True
                ) -> tuple[Any, int, float]:
    """The MuJoCo model of a grasp (``MjModel``), the object's convex pieces, the largest placement shift.

    The shift is how far a fingertip had to move along its normal to touch the decomposed collision model
    (0 for convex objects).

    Bodies: ``object`` (free joint, the object's centroid at the origin of its frame) and ``finger{i}``,
    each on a slide joint ``slide{i}`` along its inward normal.
    """
    mujoco = _mujoco()
    s = settings or PhysicsSettings()
    c0 = np.asarray(obj.centroid, dtype=np.float64)
    pieces, _convex = _collision_meshes(obj, decompose)
    condim = {"frictionless": 1, "hard": 3, "soft": 4}[model]
    spec = new_spec(timestep=s.timestep, impratio=s.impratio,
                    noslip_iterations=s.noslip_iterations if model != "frictionless" else 0,
                    gravity=s.gravity)
    add_object(spec, pieces, mass=s.object_mass, condim=condim, timestep=s.timestep, offset=c0,
               friction=[float(mu.max()) if len(mu) else 0.0, float(torsion.max()) if len(torsion) else 0.0,
                         0.0])
    crit = 2.0 * math.sqrt(s.stiffness * s.finger_mass)
    surface = points - c0
    if len(pieces) > 1:
        surface = _on_collision_model(spec, surface, normals, float(obj.largest_radius))
    for i, (p, n) in enumerate(zip(surface, normals, strict=True)):
        fb = spec.worldbody.add_body(name=f"finger{i}", pos=(p - tip_radius * n).tolist())
        fb.add_joint(name=f"slide{i}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=n.tolist(),
                     stiffness=s.stiffness, springref=float(preloads[i] / s.stiffness),
                     damping=s.finger_damping * crit)
        fg = fb.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[tip_radius, 0, 0], mass=s.finger_mass,
                         contype=1, conaffinity=2, condim=condim, group=1)
        fg.friction = [float(mu[i]), float(torsion[i]), 0.0]
        fg.priority = 1  # the finger's friction (per contact) wins over the object's
        # the stiffest contact the time step allows (time constant two steps, critically damped): the
        # springs, not the contacts, should set the compliance
        fg.solref = contact_solref(s.timestep)
        fg.solimp = list(CONTACT_SOLIMP)
    shift = float(np.linalg.norm(surface - (points - c0), axis=1).max()) if len(points) else 0.0
    return spec.compile(), len(pieces), shift


def _on_collision_model(spec: Any, points: FloatArray, normals: FloatArray, size: float) -> FloatArray:
    """Where the line through each contact along its normal first meets the decomposed collision model.

    A convex decomposition approximates the surface; a fingertip placed on the true surface would start
    inside or off a piece. It is placed where the simulator's geometry is (the shift is reported as the
    decomposition's error at that contact).
    """
    mujoco = _mujoco()
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    out = points.copy()
    gid = np.zeros(1, dtype=np.int32)
    mask = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)
    reach = 2.0 * COACD_THRESHOLD * size  # farther than the decomposition strays from the surface
    for i, (p, n) in enumerate(zip(points, normals, strict=True)):
        start = p - reach * n
        dist = mujoco.mj_ray(m, d, start, n, mask, 1, -1, gid)
        if 0 <= dist <= 2 * reach:  # a hit near the contact (not another part of the object)
            out[i] = start + dist * n
    return out


def _directions(n_random: int, seed: int) -> FloatArray:
    axes = np.concatenate([np.eye(6), -np.eye(6)])
    rng = make_rng(seed)
    r = rng.normal(size=(n_random, 6))
    r /= np.linalg.norm(r, axis=1, keepdims=True)
    return np.concatenate([axes, r]) if n_random else axes


VERIFY_DISTANCE = 1e-3
"""How far (relative to the object's largest radius) a verified contact may be from the simulated surface
(looser than the analysis's 1e-4: a smooth object is simulated as its mesh approximation)."""


def _check_grasp(o: Any, P: FloatArray, N: FloatArray) -> None:
    """The grasp is 3D, has contacts, and they are on the object (the shared check of every reader)."""
    from ..objects.surface_check import require_on_object

    if P.ndim != 2 or P.shape[1] != 3:
        raise InvalidInputError("physics verification needs a 3D grasp (points with 3 coordinates)")
    if len(P) == 0:
        raise InvalidInputError("the grasp has no contacts; verify needs at least one")
    require_on_object(o, P, N, distance_tol=VERIFY_DISTANCE, angle_tol=None)


def verify(obj: Any, grasp: Any, *, settings: PhysicsSettings | None = None, model: str | None = None,
           mu: float | None = None, torsion: float | None = None, decompose: bool = True,
           seed: int = 0) -> Verification:
    """Verify a grasp in MuJoCo: settle with the grasp's balanced preloads, then load and classify.

    Parameters
    ----------
    obj : Mesh, Surface or str
        The object (spec string or path loaded); smooth surfaces use a mesh approximation.
    grasp : dict, path, Grip, PlannedGrasp or (points, normals)
        The grasp (contacts with point and normal; friction, model and finger radius when recorded).
    settings : PhysicsSettings, optional
    model : {"frictionless", "hard", "soft"}, optional
        Contact model (``condim`` 1 / 3 / 4). Default: as the grasp says (frictionless without friction).
    mu, torsion : float, optional
        Override the grasp's friction coefficient and torsional friction length.
    decompose : bool
        Decompose a non-convex object into convex pieces (CoACD); False refuses it.
    seed : int
        Seed of the random load directions.

    Returns
    -------
    Verification

    Raises
    ------
    MissingDependencyError
        Without ``mujoco`` (``pip install 'polydactyl[physics]'``).
    InvalidInputError
        Planar objects, malformed grasps, bad settings.
    """
    mujoco = _mujoco()
    t0 = time.perf_counter()
    if settings is not None and not isinstance(settings, PhysicsSettings):
        raise InvalidInputError(f"settings must be a PhysicsSettings, got {type(settings).__name__}")
    s = settings or PhysicsSettings()
    from ..objects import load

    src = load(obj)
    o = _as_object(src)
    P, N, mus, mdl, tors, radius = _grasp_arrays(grasp)
    _check_grasp(src, P, N)  # on the object itself (a smooth surface, not its simulated mesh)
    N = N / np.linalg.norm(N, axis=1, keepdims=True)
    if mu is not None:
        mus = np.full(len(P), real_scalar(mu, "mu", lo=0.0))
    if torsion is not None:
        tors = np.full(len(P), real_scalar(torsion, "torsion", lo=0.0))
    if model is not None:
        mdl = model
    if mdl not in ("frictionless", "hard", "soft"):
        raise InvalidInputError(f"model must be frictionless, hard or soft, got {mdl!r}")
    if mdl == "soft" and not np.any(tors > 0):
        tors = np.full(len(P), 0.01 * float(o.largest_radius))
    c0 = np.asarray(o.centroid, dtype=np.float64)
    L = float(np.linalg.norm(P - c0, axis=1).max())
    tip = radius if radius > 0 else min(s.tip_radius, 0.05 * float(o.largest_radius))
    fn, balanced, weak = _preloads(P, N, mus, mdl, tors, c0, L)
    pre = fn * (s.preload / fn.mean())
    m, pieces, shift = build_model(o, P, N, pre, mu=mus, model=mdl, torsion=tors, tip_radius=tip, settings=s,
                            decompose=decompose)
    d = mujoco.MjData(m)
    n_settle = max(1, round(s.settle / s.timestep))
    # settle; a weakly held object (a slow mode) gets up to three more settling periods to come to rest
    speed_tol = s.escape * tip / 1.0  # would leave within a second at this speed
    for _ in range(4):
        mujoco.mj_step(m, d, nstep=n_settle)
        speed = max(float(np.linalg.norm(d.qvel[:3])), L * float(np.linalg.norm(d.qvel[3:6])))
        if speed < speed_tol:
            break
    settle_disp = _disp(d.qpos[:7][None], L)[0]
    settled = bool(settle_disp <= s.escape * tip and speed < speed_tol and balanced)
    dirs = _directions(s.random, seed)
    if weak is not None and np.all(np.isfinite(weak)) and weak.shape == (6,):
        # the certificate names the one load a boundary grasp cannot resist: test it too
        dirs = np.vstack([dirs, weak / np.linalg.norm(weak)])
    mags = np.array(s.ladder, dtype=np.float64) * s.preload
    n_ramp = max(2, round(s.ramp / s.timestep))
    n_hold = max(1, round(s.hold / s.timestep))
    nstep = n_ramp + n_hold
    ramp = np.minimum(1.0, np.arange(1, nstep + 1) / n_ramp)
    # xfrc_applied per body: (F, tau) in the world frame at the centre of mass; only the object is loaded
    W = np.concatenate([dirs[:, :3], dirs[:, 3:] * L], axis=1)
    B = len(dirs) * len(mags)
    ctrl = np.zeros((B, nstep, 6 * m.nbody))
    loads = (W[:, None, :] * mags[None, :, None]).reshape(B, 6)
    ctrl[:, :, 6:12] = ramp[None, :, None] * loads[:, None, :]
    spec_bits = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.empty(mujoco.mj_stateSize(m, spec_bits))
    mujoco.mj_getState(m, d, state0, spec_bits)
    q0 = d.qpos[:7].copy()  # before the rollout, which steps ``d``
    from mujoco import rollout

    states, _ = rollout.rollout(m, d, state0[None], ctrl,
                                control_spec=mujoco.mjtState.mjSTATE_XFRC_APPLIED.value)
    # qpos starts after time (1 value) in the full-physics state
    q = states[:, :, 1:8]
    every = max(1, nstep // 60)
    sample = np.arange(every - 1, nstep, every)
    trace = _disp(q[:, sample].reshape(-1, 7), L, q0).reshape(B, len(sample))
    final = trace[:, -1]
    late = trace[:, max(0, len(sample) - 1 - max(1, round(0.1 / (every * s.timestep))))]
    elastic = s.compliance * s.preload / s.stiffness
    growing = (final - late) > 0.1 * elastic + 0.1 * np.abs(late)
    verdict = np.where((final <= elastic) & ~growing, "held",
                       np.where((final > s.escape * tip) | (growing & (final > 3 * elastic)), "escaped",
                                "soft"))
    if not settled:
        verdict[:] = "escaped"
    verdict = verdict.reshape(len(dirs), len(mags))
    held = verdict == "held"
    strength = np.array([mags[np.flatnonzero(h)].max() if h.any() else 0.0 for h in held])
    return Verification(
        holds=bool(settled and held[:, 0].all()), settled=settled, directions=dirs, magnitudes=mags,
        verdicts=verdict, displacement=final.reshape(len(dirs), len(mags)), strength=strength,
        traces=trace.reshape(len(dirs), len(mags), -1),
        times=np.asarray((sample + 1) * s.timestep, dtype=np.float64), preloads=pre,
        settle_displacement=float(settle_disp), length=L, tip_radius=tip, model=mdl, decomposed=pieces,
        placement_shift=shift, seconds=time.perf_counter() - t0, settings=s,
        warnings=tuple(physics_size_warnings(o)),
    )


def _disp(q: FloatArray, L: float, q0: FloatArray | None = None) -> FloatArray:
    """``max(|dx|, L * angle)`` of free-joint poses ``(n, 7)`` (position, quaternion) from ``q0``."""
    if q0 is None:
        q0 = np.array([0, 0, 0, 1.0, 0, 0, 0])
    dx = np.linalg.norm(q[:, :3] - q0[:3], axis=1)
    dot = np.abs(q[:, 3:7] @ q0[3:7]) / np.linalg.norm(q[:, 3:7], axis=1)
    ang = 2.0 * np.arccos(np.clip(dot, -1.0, 1.0))
    return np.asarray(np.maximum(dx, L * ang))


def _verify_one(args: tuple[Any, ...]) -> dict[str, Any]:
    obj, grasp, kw = args
    try:
        return {"ok": True, "result": verify(obj, grasp, **kw).to_dict()}
    except Exception as exc:  # noqa: BLE001 - a batch records every failure and goes on
        return {"ok": False, "error": f"{type(exc).__name__}: {exc}"}


def verify_many(obj: Any, grasps: list[Any], *, workers: int | None = None, progress: bool = False,
                **kwargs: Any) -> list[dict[str, Any]]:
    """Verify many grasps of one object in a process pool.

    Parameters
    ----------
    obj : str or object
        Passed to every worker (a spec string or path is cheapest to send).
    grasps : list
        Grasp documents (dicts).
    workers : int, optional
        Processes (default: all cores; 1 runs in this process).
    progress : bool
        A progress line on stderr.
    **kwargs
        Passed to :func:`verify`.

    Returns
    -------
    list of dict
        Per grasp, in order: ``{"ok": True, "result": Verification.to_dict()}`` or ``{"ok": False,
        "error": ...}``.
    """
    import os
    import sys

    _mujoco()
    n = len(grasps)
    workers = os.cpu_count() or 1 if workers is None else int(workers)
    if workers < 1:
        raise InvalidInputError(f"workers must be >= 1, got {workers}")
    jobs = [(obj, g, kwargs) for g in grasps]
    out: list[dict[str, Any]] = []

    def tick(i: int) -> None:
        if progress:
            sys.stderr.write(f"\rverify: {i}/{n} grasps")
            sys.stderr.flush()

    if workers == 1 or n <= 1:
        for i, j in enumerate(jobs):
            out.append(_verify_one(j))
            tick(i + 1)
    else:
        from .._workers import process_pool

        with process_pool(min(workers, n)) as pool:
            for i, r in enumerate(pool.map(_verify_one, jobs)):
                out.append(r)
                tick(i + 1)
    if progress:
        sys.stderr.write("\n")
    return out


# ------------------------------------------------------------------------- compliant grasps (passive)
