"""The MuJoCo model pieces every simulation shares.

Solver options, the object as a free body of convex pieces, and small rotation helpers.

All of polydactyl's simulations (fingertips on springs, compliant grasps, the parallel-jaw shake test, a
kinematic hand) build their models with :func:`new_spec` and :func:`add_object`, so a setting (the
integrator, the elliptic friction cone, the contact stiffness) means the same in every one.
"""

from __future__ import annotations

import hashlib
import math
import os
from typing import Any

import numpy as np

from .._typing import FloatArray
from ..errors import InvalidInputError, MissingDependencyError


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise MissingDependencyError(
            "physics verification needs MuJoCo: pip install 'polydactyl[physics]'"
        ) from exc
    return mujoco


_PIECES: dict[tuple[str, int, bytes], list[tuple[FloatArray, Any]]] = {}


def _collision_meshes(obj: Any, decompose: bool) -> tuple[list[tuple[FloatArray, Any]], bool]:
    """Convex pieces (vertices, faces) of the object for MuJoCo, and whether it is convex itself.

    A mesh loaded as the union of convex bodies (:attr:`polydactyl.objects.Mesh.convex_pieces`, a VHACD
    decomposition) is simulated as those bodies, whatever ``decompose`` says: they are its solid exactly.

    Decompositions are cached per process (by the mesh's name, size and a digest of its vertices) and on
    disk between processes (:func:`cache_dir`, keyed by the vertices, faces, CoACD's version and settings).
    """
    V = np.asarray(obj.vertices, dtype=np.float64)
    F = np.asarray(obj.faces, dtype=np.int64)
    tm = obj.trimesh
    hull_vol = float(tm.convex_hull.volume)
    vol = float(obj.volume)
    if hull_vol <= vol * (1 + 1e-6):
        return [(V, F)], True
    given = getattr(obj, "convex_pieces", None)
    if given is not None:
        # the union of convex bodies it was loaded as (VHACD's pieces): exact, no decomposition needed
        return given, False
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
        path = _cache_path(V, F, getattr(coacd, "__version__", "?"))
        pieces = _read_pieces(path) if path is not None else None
        if pieces is None:
            coacd.set_log_level("error")
            parts = coacd.run_coacd(coacd.Mesh(V, F), threshold=COACD_THRESHOLD, seed=0)
            pieces = [(np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64)) for v, f in parts]
            if path is not None:
                _write_pieces(path, pieces)
        _PIECES[key] = pieces
    return _PIECES[key], False


def cache_dir() -> str | None:
    """Where convex decompositions are kept between runs, or None when the disk cache is off.

    ``POLYDACTYL_CACHE_DIR`` if set (an empty value turns the cache off), else ``$XDG_CACHE_HOME/polydactyl``
    (``~/.cache/polydactyl``). CoACD takes seconds to minutes per object; every process used to redo it.
    """
    d = os.environ.get("POLYDACTYL_CACHE_DIR")
    if d is not None:
        return d or None
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "polydactyl")


def _cache_path(V: FloatArray, F: Any, version: str) -> str | None:
    d = cache_dir()
    if d is None:
        return None
    h = hashlib.sha256()
    for part in (np.ascontiguousarray(V, dtype=np.float64).tobytes(),
                 np.ascontiguousarray(F, dtype=np.int64).tobytes(),
                 f"coacd {version} threshold {COACD_THRESHOLD!r} seed 0".encode()):
        h.update(part)
    return os.path.join(d, "coacd", h.hexdigest() + ".npz")


def _read_pieces(path: str) -> list[tuple[FloatArray, Any]] | None:
    """A cached decomposition, or None when absent or unreadable (then it is computed again)."""
    if not os.path.isfile(path):
        return None
    try:
        with np.load(path) as z:
            n = int(z["n"])
            return [(np.asarray(z[f"v{i}"], dtype=np.float64), np.asarray(z[f"f{i}"], dtype=np.int64))
                    for i in range(n)]
    except (OSError, ValueError, KeyError, EOFError):
        return None


def _write_pieces(path: str, pieces: list[tuple[FloatArray, Any]]) -> None:
    """Save a decomposition atomically (a reader sees the whole file or none); a full disk is no error."""
    from .._output import atomic_output

    arrays: dict[str, Any] = {"n": np.array(len(pieces))}
    for i, (v, f) in enumerate(pieces):
        arrays[f"v{i}"] = v
        arrays[f"f{i}"] = f
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with atomic_output(path) as tmp, open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
    except OSError:
        pass  # the cache is an optimisation: an unwritable cache directory only costs the next run time


COACD_THRESHOLD = 0.03
"""CoACD's concavity threshold (a fraction of the object's size): smaller is closer to the surface, slower."""


def _volume(v: FloatArray, f: Any) -> float:
    t = v[np.asarray(f)]
    return abs(float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum()) / 6.0)


def _as_object(obj: Any) -> Any:
    from ..objects import Mesh, load

    o = load(obj)
    if hasattr(o, "to_mesh") and not isinstance(o, Mesh):
        o = o.to_mesh(3)
    if int(getattr(o, "dimension", 3)) != 3 or not hasattr(o, "faces"):
        raise InvalidInputError(
            f"physics verification simulates 3D objects (meshes and surfaces); "
            f"{getattr(o, 'name', o)} is planar: decide planar grasps with force_closure"
        )
    return o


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


def _axis_angle(axis: FloatArray, angle: float) -> FloatArray:
    a = axis / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


# ------------------------------------------------------------------------------ the shared model builder


CONTACT_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)
"""MuJoCo ``solimp`` of every contact geom: impedance 0.95-0.99 within 1 mm of penetration."""


def contact_solref(timestep: float) -> list[float]:
    """The stiffest contact the time step allows: time constant two steps, critically damped.

    Springs, joints and actuators, not the contacts, should set a simulated grasp's compliance.
    """
    return [2.0 * timestep, 1.0]


def new_spec(*, timestep: float, impratio: float, noslip_iterations: int, gravity: bool = False) -> Any:
    """An empty ``MjSpec`` with the options every simulation here uses.

    Implicit-fast integration (stable with stiff springs and position servos), the Newton solver, the
    elliptic friction cone (the exact Coulomb cone, as the certificates assume), ``impratio`` (stiffer
    friction than normal constraints: less creep of static friction) and ``noslip_iterations`` post-solve
    no-slip sweeps (MuJoCo's soft contacts otherwise creep under a sustained tangential load).
    """
    return configure(_mujoco().MjSpec(), timestep=timestep, impratio=impratio,
                     noslip_iterations=noslip_iterations, gravity=gravity)


def configure(spec: Any, *, timestep: float, impratio: float, noslip_iterations: int,
              gravity: bool = False) -> Any:
    """Set :func:`new_spec`'s options on an existing spec (a hand read from its file); returns it."""
    mujoco = _mujoco()
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.solver = mujoco.mjtSolver.mjSOL_NEWTON
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = impratio
    spec.option.noslip_iterations = noslip_iterations
    spec.option.gravity = [0.0, 0.0, -9.81 if gravity else 0.0]
    return spec


def add_object(spec: Any, pieces: list[tuple[FloatArray, Any]], *, mass: float, friction: Any, condim: int,
               timestep: float, offset: Any = None, name: str = "object", pos: Any = None,
               quat: Any = None) -> Any:
    """The object as a free body of convex mesh pieces (mass split by volume), on ``spec``'s world.

    ``offset`` is subtracted from the pieces' vertices (the body's origin in the object's frame); geoms
    collide with ``contype`` 2 / ``conaffinity`` 1, so they touch fingers (``contype`` 1 /
    ``conaffinity`` 2) and not each other.
    """
    mujoco = _mujoco()
    body = spec.worldbody.add_body(name=name, pos=[0.0, 0.0, 0.0] if pos is None else list(pos))
    if quat is not None:
        body.quat = list(quat)
    body.add_freejoint(name="free")
    off = np.zeros(3) if offset is None else np.asarray(offset, dtype=np.float64)
    vols = [max(float(_volume(v, f)), 1e-300) for v, f in pieces]
    total = sum(vols)
    for j, ((v, f), vol) in enumerate(zip(pieces, vols, strict=True)):
        spec.add_mesh(name=f"piece{j}", uservert=(np.asarray(v) - off).ravel().tolist(),
                      userface=np.asarray(f).ravel().tolist())
        g = body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"piece{j}", contype=2, conaffinity=1,
                          condim=condim, mass=mass * vol / total)
        g.friction = [float(x) for x in friction]
        g.solref = contact_solref(timestep)
        g.solimp = list(CONTACT_SOLIMP)
    return body
