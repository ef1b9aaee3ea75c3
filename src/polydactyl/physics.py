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

from ._typing import FloatArray
from ._validate import make_rng, real_scalar
from .errors import InvalidInputError, MissingDependencyError
from .units import physics_size_warnings

__all__ = ["PhysicsSettings", "ShakeResult", "ShakeSettings", "Verification", "build_model", "shake_test",
           "verify", "verify_many"]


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


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise MissingDependencyError(
            "physics verification needs MuJoCo: pip install 'polydactyl[physics]'"
        ) from exc
    return mujoco


# ------------------------------------------------------------------------------------------ the grasp


def _grasp_arrays(grasp: Any) -> tuple[FloatArray, FloatArray, FloatArray, str, FloatArray, float]:
    """points, normals, mu (k,), model, torsion (k,), finger radius from any grasp form."""
    from .io import GraspDocument, parse_grasp, read_grasp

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
        from ._validate import real_array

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
    from .closure import force_closure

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


_PIECES: dict[tuple[str, int, bytes], list[tuple[FloatArray, Any]]] = {}


def _collision_meshes(obj: Any, decompose: bool) -> tuple[list[tuple[FloatArray, Any]], bool]:
    """Convex pieces (vertices, faces) of the object for MuJoCo, and whether it is convex itself.

    Decompositions are cached per process (by the mesh's name, size and a digest of its vertices).
    """
    import hashlib

    V = np.asarray(obj.vertices, dtype=np.float64)
    F = np.asarray(obj.faces, dtype=np.int64)
    tm = obj.trimesh
    hull_vol = float(tm.convex_hull.volume)
    vol = float(obj.volume)
    if hull_vol <= vol * (1 + 1e-6):
        return [(V, F)], True
    if not decompose:
        raise InvalidInputError(
            f"{obj.name} is not convex (volume {vol:.4g}, hull {hull_vol:.4g}): MuJoCo collides meshes as "
            "convex hulls, so it must be decomposed into convex pieces (decompose=True, needs coacd) to be "
            "simulated"
        )
    try:
        import coacd
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise MissingDependencyError(
            f"{obj.name} is not convex and needs a convex decomposition: pip install 'polydactyl[physics]' "
            "(coacd)"
        ) from exc
    key = (str(obj.name), len(V), hashlib.sha1(V.tobytes()).digest())
    if key not in _PIECES:
        coacd.set_log_level("error")
        parts = coacd.run_coacd(coacd.Mesh(V, F), threshold=COACD_THRESHOLD, seed=0)
        _PIECES[key] = [(np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64)) for v, f in parts]
    return _PIECES[key], False


COACD_THRESHOLD = 0.03
"""CoACD's concavity threshold (a fraction of the object's size): smaller is closer to the surface, slower."""


def build_model(obj: Any, points: FloatArray, normals: FloatArray, preloads: FloatArray, *, mu: FloatArray,
                model: str, torsion: FloatArray, tip_radius: float,
                settings: PhysicsSettings = PhysicsSettings(), decompose: bool = True
                ) -> tuple[Any, int, float]:
    """The MuJoCo model of a grasp (``MjModel``), the object's convex pieces, the largest placement shift.

    The shift is how far a fingertip had to move along its normal to touch the decomposed collision model
    (0 for convex objects).

    Bodies: ``object`` (free joint, the object's centroid at the origin of its frame) and ``finger{i}``,
    each on a slide joint ``slide{i}`` along its inward normal.
    """
    mujoco = _mujoco()
    s = settings
    c0 = np.asarray(obj.centroid, dtype=np.float64)
    pieces, _convex = _collision_meshes(obj, decompose)
    condim = {"frictionless": 1, "hard": 3, "soft": 4}[model]
    spec = mujoco.MjSpec()
    spec.option.timestep = s.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.solver = mujoco.mjtSolver.mjSOL_NEWTON
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = s.impratio
    spec.option.noslip_iterations = s.noslip_iterations if model != "frictionless" else 0
    spec.option.gravity = [0.0, 0.0, -9.81 if s.gravity else 0.0]
    body = spec.worldbody.add_body(name="object", pos=[0.0, 0.0, 0.0])
    body.add_freejoint(name="free")
    total = sum(max(float(_volume(v, f)), 1e-300) for v, f in pieces)
    for j, (v, f) in enumerate(pieces):
        spec.add_mesh(name=f"piece{j}", uservert=(v - c0).ravel().tolist(), userface=f.ravel().tolist())
        g = body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"piece{j}", contype=2, conaffinity=1,
                          condim=condim, mass=s.object_mass * max(float(_volume(v, f)), 1e-300) / total)
        g.friction = [float(mu.max()) if len(mu) else 0.0, float(torsion.max()) if len(torsion) else 0.0,
                      0.0]
        g.solref = [2.0 * s.timestep, 1.0]
        g.solimp = [0.95, 0.99, 0.001, 0.5, 2.0]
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
        fg.solref = [2.0 * s.timestep, 1.0]
        fg.solimp = [0.95, 0.99, 0.001, 0.5, 2.0]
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


def _volume(v: FloatArray, f: Any) -> float:
    t = v[np.asarray(f)]
    return abs(float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum()) / 6.0)


def _directions(n_random: int, seed: int) -> FloatArray:
    axes = np.concatenate([np.eye(6), -np.eye(6)])
    rng = make_rng(seed)
    r = rng.normal(size=(n_random, 6))
    r /= np.linalg.norm(r, axis=1, keepdims=True)
    return np.concatenate([axes, r]) if n_random else axes


def _as_object(obj: Any) -> Any:
    from .objects import Mesh, load

    o = load(obj)
    if hasattr(o, "to_mesh") and not isinstance(o, Mesh):
        o = o.to_mesh(3)
    if int(getattr(o, "dimension", 3)) != 3 or not hasattr(o, "faces"):
        raise InvalidInputError(
            f"physics verification simulates 3D objects (meshes and surfaces); "
            f"{getattr(o, 'name', o)} is planar: decide planar grasps with force_closure"
        )
    return o


VERIFY_DISTANCE = 1e-3
"""How far (relative to the object's largest radius) a verified contact may be from the simulated surface
(looser than the analysis's 1e-4: a smooth object is simulated as its mesh approximation)."""


def _check_grasp(o: Any, P: FloatArray, N: FloatArray) -> None:
    """The grasp is 3D, has contacts, and they are on the object (the shared check of every reader)."""
    from .objects.surface_check import require_on_object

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
    from .objects import load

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
        from ._workers import process_pool

        with process_pool(min(workers, n)) as pool:
            for i, r in enumerate(pool.map(_verify_one, jobs)):
                out.append(r)
                tick(i + 1)
    if progress:
        sys.stderr.write("\n")
    return out


# ------------------------------------------------------------------------- compliant grasps (passive)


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
    from .passive import PassiveSpec, decide, parse_spec, read_spec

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
    spc = mujoco.MjSpec()
    spc.option.timestep = dt
    spc.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spc.option.solver = mujoco.mjtSolver.mjSOL_NEWTON
    spc.option.gravity = [0.0, 0.0, 0.0]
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


def _quat_of(R: FloatArray) -> FloatArray:
    """(w, x, y, z) of a rotation matrix (proper: a reflection is flipped)."""
    if np.linalg.det(R) < 0:
        R = R.copy()
        R[:, 0] = -R[:, 0]
    w = math.sqrt(max(0.0, 1 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    q = np.array([w, x, y, z])
    return q / np.linalg.norm(q)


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


# ------------------------------------------------------------------------------------- jaw shake test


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


def _axis_angle(axis: FloatArray, angle: float) -> FloatArray:
    a = axis / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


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

    from .grippers.spec import GripperSpec, load_gripper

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
    spec = mujoco.MjSpec()
    spec.option.timestep = s.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.solver = mujoco.mjtSolver.mjSOL_NEWTON
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = s.impratio
    spec.option.noslip_iterations = s.noslip_iterations
    spec.option.gravity = [0.0, 0.0, 0.0]
    body = spec.worldbody.add_body(name="object")
    body.add_freejoint(name="free")
    vol = float(o.volume)
    total = sum(max(float(_volume(v, f)), 1e-300) for v, f in pieces)
    mass = s.density * vol
    for j, (v, f) in enumerate(pieces):
        spec.add_mesh(name=f"piece{j}", uservert=np.asarray(v).ravel().tolist(),
                      userface=np.asarray(f).ravel().tolist())
        gm = body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"piece{j}", contype=2, conaffinity=1,
                           condim=3, mass=mass * max(float(_volume(v, f)), 1e-300) / total)
        gm.friction = [float(mu), 0.005, 0.0001]
        gm.solref = [2.0 * s.timestep, 1.0]
        gm.solimp = [0.95, 0.99, 0.001, 0.5, 2.0]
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
        fg.solref = [2.0 * s.timestep, 1.0]
        fg.solimp = [0.95, 0.99, 0.001, 0.5, 2.0]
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
