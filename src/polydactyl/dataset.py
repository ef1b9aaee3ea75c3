r"""Grasp datasets at scale: label a collection of objects into a Parquet dataset, resumably.

:func:`build_dataset` takes files, folders and globs (meshes, URDFs, polygon and smooth-shape JSON), runs the
requested tasks on every object — its ``info``; frictionless grips; planned k-finger grasps; antipodal face
pairs; MuJoCo verification when the physics extra is there — in a local process pool (default) or on an
existing Dask distributed cluster, and writes two Parquet tables under ``OUT/``:

* ``objects/<key>.parquet``: one row per object (its info, content hash, options, timings, status);
* ``grasps/<key>.parquet``: one row per grasp (contacts as list columns, certificate, margin, epsilon).

``<key>`` is a digest of the file's content, the options and the package version. Each object's results are
written by the driver alone, atomically (a temporary file beside the target, then a rename), grasps first and
the object row last, so a finished object is exactly one whose object file exists. ``resume=True`` skips
those and redoes the rest; a failure goes to ``failures/<key>.json`` with its reason and never stops the
run; ``manifest.json`` summarises the run. Read the tables with pandas, pyarrow or DuckDB
(``read_parquet('OUT/grasps/*.parquet')``); see docs/datasets.md for the schema.
"""

from __future__ import annotations

import glob
import hashlib
import json
import math
import os
import signal
import sys
import time
from collections.abc import Iterable, Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InvalidInputError, MissingDependencyError, NoGraspExists

__all__ = [
    "DatasetOptions", "build_dataset", "dataset_grasp", "expand_inputs", "label_object", "read_dataset",
]

TASKS = ("grips", "minimal", "plan:3", "plan:4", "antipodal", "poses", "relabel", "verify")
DEFAULT_TASKS = ("grips", "plan:3", "antipodal")
INPUT_EXTENSIONS = (".stl", ".obj", ".ply", ".off", ".glb", ".urdf", ".json")
SCHEMA_VERSION = 3

OBJECT_COLUMNS = (
    "object_key", "path", "sha256", "version", "options", "schema", "name", "kind", "dimension", "vertices",
    "faces", "volume", "area", "centroid", "largest_radius", "exceptional", "wrench_rank", "model", "repairs",
    "units", "scale", "finger_radius", "clearance", "task_errors", "timings", "no_grasp_exists", "grasps",
    "seconds", "table")
"""The columns of ``objects/*.parquet`` (docs/datasets.md); an empty dataset reads as frames with them."""
GRASP_COLUMNS = (
    "object_key", "task", "rank", "fingers", "dimension", "points", "normals", "forces", "mu", "model",
    "cone", "torsion", "torque_reference", "torque_scale", "equilibrium", "force_closure", "margin",
    "epsilon", "finger_radius", "clearance", "min_edge_distance", "seconds", "verify_holds", "verify_held",
    "verify_escaped", "gripper", "pose", "width", "opening", "robustness", "label", "reason", "sampling",
    "source_rank", "robust_epsilon", "robust_q05", "robust_q25", "robust_q50", "robust_closure",
    "robust_lost_contact", "contact_radius", "mu_min", "com_radius", "source_label", "joints", "penetration")
"""The columns of ``grasps/*.parquet``."""
ROBUST_COLUMNS = ("robust_epsilon", "robust_q05", "robust_q25", "robust_q50", "robust_closure",
                  "robust_lost_contact", "contact_radius", "mu_min", "com_radius")
NEGATIVE_REASONS = ("no_equilibrium", "not_closure", "collides", "unreachable", "fails_physics")
"""Why a ``negative`` row fails (docs/datasets.md)."""


def _need(module: str) -> Any:
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(
            f"polydactyl dataset needs {module}: pip install 'polydactyl[scale]'"
        ) from exc


@dataclass(frozen=True)
class DatasetOptions:
    """What every object is labelled with.

    Parameters
    ----------
    tasks : tuple of str
        Any of ``grips`` (MSS equilibrium and closure grips), ``minimal`` (D + 1-finger closure grips),
        ``plan:K`` (the ``top`` best K-finger hard-contact grasps by epsilon), ``antipodal`` (the ``top`` best
        antipodal face pairs of a mesh as soft two-finger grasps), ``poses`` (the ``top`` best collision-free
        poses of ``gripper`` on a mesh, :func:`polydactyl.gripper_poses`), ``hand:NAME`` (the ``top`` best
        configurations of a kinematic hand, :func:`polydactyl.hands.hand_grasps`: palm pose in ``pose``,
        joint targets in ``joints``) and ``verify`` (every grasp in MuJoCo; hand grasps with the hand).
    mu : float
        Friction of planned grasps and antipodal pairs.
    top : int
        Grasps kept per planning task.
    evaluations : int
        Grasps the planner scores per planning task (deterministic: the same dataset on any machine, with
        any number of workers, resumed or not). Minimal grips try the library's default number of face
        tuples.
    budget : float, optional
        A cap in seconds per planning task and minimal search, beside ``evaluations`` (default: none). With
        a cap, planned grasps depend on the machine's speed and load.
    time_limit : float
        Seconds per object; tasks not started in time are skipped and the object is recorded as a failure.
    finger_fraction : float
        Finger radius and clearance as a fraction of the object's largest radius (0: point fingers).
    gripper : str
        The gripper of the ``poses`` task (a built-in name or a spec file).
    seed : int
    negatives : int
        Failing grasps kept per stored positive (0 to 100), each with its ``reason``: half near misses (the
        positive's fingers perturbed until the grasp fails), half random contacts that fail; for ``poses``,
        refused poses (``collides``, ``unreachable``). See docs/datasets.md.
    robust : int
        Perturbations per positive for the robustness labels (0: none): robust epsilon's mean and
        quantiles, and the certified tolerances (:mod:`polydactyl.robust`).
    relabel : str, optional
        ``FORMAT:PATH`` for the ``relabel`` task: certify the grasps another dataset made for each object
        (:mod:`polydactyl.formats`; FORMAT a key of its registry, PATH a grasp file, or a folder where the
        file with the object's file name stem is taken), with ``gripper``, or with ``hand`` for the hand
        formats (DexGraspNet, DexGraspBench).
    hand : str, optional
        The hand of a hand-format ``relabel`` task (a built-in name or an MJCF/URDF file): its palm pose goes
        in ``pose``, its joints and the links touching in ``joints``.
    table : str, optional
        Every object stands on a table (:func:`polydactyl.table.table_for`: ``stable``, ``stable:K``, an up
        direction ``"ux,uy,uz"`` or ``"ux,uy,uz,h"``): planned contacts and gripper poses stay above it, and
        grips or antipodal pairs with a contact a finger cannot reach there become ``unreachable``
        negatives.
    units : {"m", "cm", "mm", "in"}, optional
        The unit of the mesh files' coordinates (see :func:`polydactyl.load`): every object is converted to
        metres. URDFs are in metres already. Undeclared (the default), each file keeps its own numbers; the
        objects table's ``units`` column says which.
    scale : float
        A further factor on every object's coordinates (recorded in the ``scale`` column).
    """

    tasks: tuple[str, ...] = DEFAULT_TASKS
    mu: float = 0.5
    top: int = 5
    evaluations: int = 1000
    budget: float | None = None
    time_limit: float = 120.0
    finger_fraction: float = 0.04
    seed: int = 0
    gripper: str = "franka"
    units: str | None = None
    scale: float = 1.0
    negatives: int = 0
    robust: int = 0
    table: str | None = None
    relabel: str | None = None
    hand: str | None = None

    def __post_init__(self) -> None:
        bad = [t for t in self.tasks if t not in TASKS and not (t.startswith("plan:") and t[5:].isdigit())
               and not (t.startswith("hand:") and len(t) > 5)]
        if bad or not self.tasks:
            raise InvalidInputError(f"unknown tasks {bad}; choose from {', '.join(TASKS)} (plan:K, K = 2..5; "
                                    "hand:NAME, a built-in hand or an MJCF/URDF file)")
        for t in self.tasks:
            if t.startswith("plan:") and not 2 <= int(t[5:]) <= 5:
                raise InvalidInputError(f"{t}: planning takes 2 to 5 fingers")
        if not (isinstance(self.mu, (int, float)) and math.isfinite(self.mu) and self.mu > 0):
            raise InvalidInputError(f"mu must be a positive number, got {self.mu!r}")
        if not (isinstance(self.top, int) and 1 <= self.top <= 1000):
            raise InvalidInputError(f"top must be an integer in [1, 1000], got {self.top!r}")
        if self.table is not None:
            t = self.table
            ok = isinstance(t, str) and (t == "stable" or (t.startswith("stable:") and t[7:].isdigit()))
            if isinstance(t, str) and not ok:
                try:
                    ok = 2 <= len([float(x) for x in t.split(",")]) <= 4
                except ValueError:
                    ok = False
            if not ok:
                raise InvalidInputError(f"table must be stable, stable:K, an up direction 'ux,uy,uz' or "
                                        f"'ux,uy,uz,h', got {t!r}")
        for name, hi in (("negatives", 100), ("robust", 10_000)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= hi:
                raise InvalidInputError(f"{name} must be an integer in [0, {hi}], got {v!r}")
        ev = self.evaluations
        if isinstance(ev, bool) or not isinstance(ev, int) or not 1 <= ev <= 10**9:
            raise InvalidInputError(f"evaluations must be an integer in [1, 1e9], got {ev!r}")
        for name in ("budget", "time_limit"):
            v = getattr(self, name)
            if name == "budget" and v is None:
                continue
            real = isinstance(v, (int, float)) and not isinstance(v, bool)
            if not (real and math.isfinite(v) and 0 < v <= 86400):
                raise InvalidInputError(f"{name} must be a number of seconds in (0, 86400], got {v!r}")
        from .objects.catalog import UNITS

        if self.units is not None and self.units not in UNITS:
            raise InvalidInputError(f"units must be one of {', '.join(UNITS)}, got {self.units!r}")
        sc = self.scale
        if isinstance(sc, bool) or not (isinstance(sc, (int, float)) and math.isfinite(sc) and sc > 0):
            raise InvalidInputError(f"scale must be a number > 0, got {sc!r}")
        if not (isinstance(self.finger_fraction, (int, float)) and 0 <= self.finger_fraction < 0.5):
            raise InvalidInputError(f"finger_fraction must be in [0, 0.5), got {self.finger_fraction!r}")
        if not isinstance(self.gripper, str):
            raise InvalidInputError(f"gripper must be a built-in name or a spec file's path, got "
                                    f"{self.gripper!r}")
        if ("relabel" in self.tasks) != (self.relabel is not None):
            raise InvalidInputError("the relabel task and relabel='FORMAT:PATH' (CLI: polydactyl relabel, or "
                                    "--tasks relabel --relabel FORMAT:PATH) go together")
        if self.relabel is not None:
            from .formats import REGISTRY

            fmt, _, where = str(self.relabel).partition(":")
            if fmt not in REGISTRY:
                raise InvalidInputError(f"relabel format {fmt!r}: choose from {', '.join(REGISTRY)}")
            if (REGISTRY[fmt].kind == "hand") != (self.hand is not None):
                raise InvalidInputError(
                    f"relabel format {fmt!r} holds hand configurations: name their hand (hand='shadow', CLI "
                    "--hand)" if self.hand is None else
                    f"hand={self.hand!r} is for hand formats; {fmt} holds parallel-jaw poses (gripper=)")
            if not where or not Path(where).exists():
                raise InvalidInputError(f"relabel {self.relabel!r}: {where or 'PATH'} is no grasp file or "
                                        "folder")
        if "poses" in self.tasks or self.gripper != "franka":
            # refused now, not as one task failure per object after the whole run
            from .grippers import GripperSpec, load_gripper

            g = load_gripper(self.gripper)
            if not isinstance(g, GripperSpec):
                raise InvalidInputError(f"gripper {self.gripper!r} is a hand; the poses task places "
                                        "parallel-jaw grippers (franka, robotiq_2f85 or a parallel_jaw spec)")
            if "poses" not in self.tasks and "relabel" not in self.tasks:
                raise InvalidInputError(f"gripper {self.gripper!r} is used only by the poses task, which is "
                                        f"not among the tasks {', '.join(self.tasks)}: add it (--tasks "
                                        "...,poses) or drop --gripper")


def expand_inputs(inputs: Iterable[str | os.PathLike[str]] | str | os.PathLike[str]) -> list[Path]:
    """Files, folders (searched recursively for object files) and globs, as a sorted list without repeats.

    A single path is one input (a string is never iterated character by character).

    Raises
    ------
    InvalidInputError
        An input that matches nothing.
    """
    out: set[Path] = set()
    for item in _input_list(inputs):
        s = str(item)
        p = Path(s)
        if p.is_dir():
            found = [q for q in p.rglob("*") if q.is_file() and q.suffix.lower() in INPUT_EXTENSIONS]
        elif p.is_file():
            found = [p]
        else:
            found = [Path(q) for q in glob.glob(s, recursive=True) if Path(q).is_file()]
        if not found:
            raise InvalidInputError(f"{s}: matches no object file ({', '.join(INPUT_EXTENSIONS)})")
        out.update(q.resolve() for q in found)
    return sorted(out)


def _version() -> str:
    from . import __version__

    return __version__


def object_key(path: Path, options: DatasetOptions) -> tuple[str, str]:
    """``(key, content sha256)``: the key digests the content, the options and the package version."""
    content = hashlib.sha256(path.read_bytes()).hexdigest()
    h = hashlib.sha256()
    h.update(content.encode())
    h.update(json.dumps(asdict(options), sort_keys=True).encode())
    h.update(_version().encode())
    h.update(str(SCHEMA_VERSION).encode())
    return h.hexdigest()[:24], content


class _Timeout(Exception):
    pass


def _alarm(_signum: int, _frame: Any) -> None:
    raise _Timeout


def _grasp_row(key: str, task: str, rank: int, points: Any, normals: Any, *, mu: float, model: str,
               cone: str, torsion: float, closure: Any, epsilon: float | None, ref: Any, scale: float,
               size: Any, seconds: float, edge_distance: Any = None) -> dict[str, Any]:
    P = np.asarray(points, dtype=np.float64)
    forces = np.asarray(closure.forces, dtype=np.float64)
    ed = None if edge_distance is None else np.asarray(edge_distance, dtype=np.float64)
    return {
        "object_key": key, "task": task, "rank": rank, "fingers": int(len(P)), "dimension": int(P.shape[1]),
        "points": P.tolist(), "normals": np.asarray(normals, dtype=np.float64).tolist(),
        "forces": (forces if forces.ndim == 2 else forces[:, None]).tolist(),
        "mu": float(mu), "model": model, "cone": cone, "torsion": float(torsion),
        "torque_reference": np.asarray(ref, dtype=np.float64).tolist(), "torque_scale": float(scale),
        "equilibrium": bool(closure.equilibrium), "force_closure": bool(closure.closure),
        "margin": float(closure.margin) if np.isfinite(closure.margin) else None,
        "epsilon": None if epsilon is None else float(epsilon),
        "finger_radius": float(size.radius), "clearance": float(size.clearance),
        "min_edge_distance": None if ed is None or not np.isfinite(ed).any() else float(np.min(ed)),
        "seconds": float(seconds), "verify_holds": None, "verify_held": None, "verify_escaped": None,
        "gripper": None, "pose": None, "width": None, "opening": None, "robustness": None,
        "label": "positive", "reason": None, "sampling": "synthesis", "source_rank": None,
        "source_label": None, "joints": None, "penetration": None,
        **dict.fromkeys(ROBUST_COLUMNS),
    }


def label_object(path: str | os.PathLike[str], options: DatasetOptions) -> dict[str, Any]:
    """Run the tasks on one object: ``{"key", "object": row, "grasps": [rows], "error": str | None}``.

    Pure (writes nothing); runs in a worker process. Task failures are recorded per task in the object row
    (``task_errors``); an object that cannot be loaded, or runs out of time, sets ``error``.
    """
    from .closure import force_closure
    from .fingers import FingerSize
    from .objects import load
    from .quality import epsilon

    p = Path(path)
    t0 = time.perf_counter()
    key, content = object_key(p, options)
    row: dict[str, Any] = {"object_key": key, "path": str(p), "sha256": content, "version": _version(),
                           "options": json.dumps(asdict(options), sort_keys=True),
                           "schema": SCHEMA_VERSION}
    grasps: list[dict[str, Any]] = []
    errors: dict[str, str] = {}
    none_exist: dict[str, str] = {}
    timings: dict[str, float] = {}
    deadline = t0 + options.time_limit
    use_alarm = hasattr(signal, "SIGALRM") and _in_main_thread()
    if use_alarm:
        old = signal.signal(signal.SIGALRM, _alarm)
        # a backstop for code that overruns its budget; the deadline checks between tasks come first (an
        # alarm can land anywhere, even in a finaliser, where its exception is lost)
        signal.setitimer(signal.ITIMER_REAL, 1.5 * options.time_limit + 5.0)
    try:
        try:
            o = load(str(p), units=options.units, scale=None if options.scale == 1.0 else options.scale)
            info = o.info() if hasattr(o, "info") else {}
        except Exception as exc:  # noqa: BLE001 - recorded, never raised
            return {"key": key, "object": row, "grasps": [], "error": f"{type(exc).__name__}: {exc}"}
        row.update(_object_columns(o, info))
        try:
            from .table import table_for

            tab = table_for(o, options.table)
        except Exception as exc:  # noqa: BLE001 - recorded, never raised
            return {"key": key, "object": row, "grasps": [], "error": f"table: {type(exc).__name__}: {exc}"}
        row["table"] = None if tab is None else json.dumps(tab.to_dict())
        timings["load"] = time.perf_counter() - t0
        size = FingerSize.auto(o, radius=options.finger_fraction * float(o.largest_radius)) \
            if options.finger_fraction > 0 else FingerSize()
        row.update(finger_radius=size.radius, clearance=size.clearance)
        ref = np.asarray(o.centroid, dtype=np.float64)
        scale = float(o.largest_radius)
        for task in options.tasks:
            if task == "verify":
                continue
            if time.perf_counter() > deadline:
                raise _Timeout
            ts = time.perf_counter()
            try:
                rows = _run_task(task, o, key, options, size, ref, scale, deadline, force_closure, epsilon,
                                 none_exist, tab, p)
                if tab is not None:
                    _unreachable(rows, tab, scale)
                if options.robust:
                    _robust_rows(o, rows, options)
                if options.negatives:
                    rows += _negatives(o, key, rows, options, ref, scale, tab)
                grasps += rows
            except _Timeout:
                raise
            except NoGraspExists as exc:  # a proof that none exists: an answer, not a failure
                none_exist[task] = str(exc)
            except Exception as exc:  # noqa: BLE001 - one task failing does not lose the others
                errors[task] = f"{type(exc).__name__}: {exc}"
            timings[task] = time.perf_counter() - ts
        if "verify" in options.tasks:
            ts = time.perf_counter()
            try:
                _verify_rows(o, grasps)
            except _Timeout:
                raise
            except Exception as exc:  # noqa: BLE001
                errors["verify"] = f"{type(exc).__name__}: {exc}"
            timings["verify"] = time.perf_counter() - ts
    except _Timeout:
        row.update(task_errors=json.dumps(errors), timings=json.dumps(timings),
                   seconds=time.perf_counter() - t0)
        return {"key": key, "object": row, "grasps": [],
                "error": f"time limit of {options.time_limit:g} s exceeded (finished: "
                         f"{', '.join(k for k in timings if k != 'load') or 'none'})"}
    finally:
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old)
    row.update(task_errors=json.dumps(errors), timings=json.dumps(timings), grasps=len(grasps),
               seconds=time.perf_counter() - t0, no_grasp_exists=json.dumps(none_exist))
    return {"key": key, "object": row, "grasps": grasps, "error": None}


def _in_main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def _object_columns(o: Any, info: dict[str, Any]) -> dict[str, Any]:
    dim = int(o.dimension)
    return {
        "name": str(getattr(o, "name", "")), "kind": str(getattr(o, "kind", type(o).__name__)),
        "dimension": dim, "vertices": int(info.get("vertices", 0) or 0),
        "faces": int(info.get("faces", 0) or 0),
        "volume": float(info.get("volume", info.get("area", 0.0)) or 0.0),
        "area": float(info.get("area", info.get("perimeter", 0.0)) or 0.0),
        "centroid": np.asarray(o.centroid, dtype=np.float64).tolist(),
        "largest_radius": float(o.largest_radius), "exceptional": bool(info.get("exceptional", False)),
        "wrench_rank": int(info.get("wrench_rank", 0) or 0), "model": str(info.get("model", "as given")),
        "repairs": [str(r) for r in info.get("repairs", [])],
        "units": getattr(o, "units", None) or "as in the file",
        "scale": float(getattr(o, "scale", 1.0)),
    }


def _run_task(task: str, o: Any, key: str, opt: DatasetOptions, size: Any, ref: Any, scale: float,
              deadline: float, force_closure: Any, epsilon: Any,
              none_exist: dict[str, str] | None = None, tab: Any = None, path: Path | None = None
              ) -> list[dict[str, Any]]:
    from .synthesis import grip, plan

    rows: list[dict[str, Any]] = []
    if task in ("grips", "minimal"):
        kinds = ("equilibrium", "closure") if task == "grips" else ("minimal",)
        for kind in kinds:
            ts = time.perf_counter()
            try:
                g = grip(o, kind, budget=opt.budget, seed=opt.seed,  # type: ignore[arg-type]
                         finger_radius=size.radius, clearance=size.clearance)
            except NoGraspExists as exc:
                # an exceptional object: the equilibrium grip is kept, the proof recorded per kind
                if none_exist is None:
                    raise
                none_exist[f"grip:{kind}"] = str(exc)
                continue
            eps = epsilon(g.points, g.normals, 0.0, torque_reference=ref, torque_scale=scale).value \
                if g.closure else 0.0
            rows.append(_grasp_row(key, f"grip:{kind}", 0, g.points, g.normals, mu=0.0, model="frictionless",
                                   cone="frictionless", torsion=0.0, closure=g.certificate, epsilon=eps,
                                   ref=ref, scale=scale, size=size, seconds=time.perf_counter() - ts,
                                   edge_distance=g.edge_distance))
        return rows
    if task.startswith("plan:"):
        k = int(task[5:])
        if int(o.dimension) == 3 and k == 2:
            return rows
        ts = time.perf_counter()
        # what is left of the object's time caps the plan; a plan the cap cut short (not its own budget cap)
        # would not be deterministic, so it is a time-limit failure instead
        left = max(1e-3, deadline - time.perf_counter())
        cap = left if opt.budget is None else min(opt.budget, left)
        res = plan(o, k, opt.mu, top=opt.top, budget=cap, evaluations=opt.evaluations, seed=opt.seed,
                   finger_radius=size.radius, clearance=size.clearance, table=tab)
        if res.capped and (opt.budget is None or left < opt.budget):
            raise _Timeout
        dt = (time.perf_counter() - ts) / max(1, len(res.grasps))
        for r, pg in enumerate(res.grasps):
            rows.append(_grasp_row(key, task, r, pg.points, pg.normals, mu=opt.mu, model="hard",
                                   cone=res.cone, torsion=0.0, closure=pg.certificate, epsilon=pg.epsilon,
                                   ref=ref, scale=scale, size=size, seconds=dt,
                                   edge_distance=pg.edge_distance))
        return rows
    if task == "antipodal":
        if getattr(o, "kind", None) != "mesh":
            return rows
        from .fingers import edge_distance
        from .synthesis.antipodal import antipodal_face_pairs

        ts = time.perf_counter()
        fp = antipodal_face_pairs(o, opt.mu, top=opt.top, finger_radius=size.radius, clearance=size.clearance)
        dt = (time.perf_counter() - ts) / max(1, len(fp.points))
        for r in range(len(fp.points)):
            P, N = fp.points[r], fp.normals[r]
            c = force_closure(P, N, opt.mu, model="soft", torsion=fp.torsion, cone="pyramid:8",
                              torque_reference=ref, torque_scale=scale)
            e = epsilon(P, N, opt.mu, model="soft", torsion=fp.torsion, torque_reference=ref,
                        torque_scale=scale).value
            rows.append(_grasp_row(key, task, r, P, N, mu=opt.mu, model="soft", cone="pyramid:8",
                                   torsion=fp.torsion, closure=c, epsilon=e, ref=ref, scale=scale, size=size,
                                   seconds=dt, edge_distance=edge_distance(o, P)))
        return rows
    if task == "poses":
        if getattr(o, "kind", None) != "mesh":
            return rows
        from .fingers import FingerSize, edge_distance
        from .grippers import gripper_poses

        ts = time.perf_counter()
        gp = gripper_poses(o, opt.gripper, mu=opt.mu, top=opt.top, seed=opt.seed,
                           rejected=opt.negatives * min(opt.top, 1000), table=tab)
        dt = (time.perf_counter() - ts) / max(1, len(gp))
        torsion = float(gp.settings["torsion"])
        n = opt.negatives * len(gp.poses)
        labelled = [(p, None) for p in gp.poses] + gp.rejected[:n]
        tn = time.perf_counter()
        first = len(gp.poses)
        for i, (p, why) in enumerate(labelled):
            if i == first:
                tn = time.perf_counter()
            c = force_closure(p.contacts, p.normals, opt.mu, model="soft", torsion=torsion, cone="pyramid:8",
                              torque_reference=ref, torque_scale=scale)
            row = _grasp_row(key, task, i if why is None else i - first, p.contacts, p.normals, mu=opt.mu,
                             model="soft", cone="pyramid:8", torsion=torsion, closure=c, epsilon=p.epsilon,
                             ref=ref, scale=scale, size=FingerSize(0.0, float(gp.settings["pad_clearance"])),
                             seconds=dt, edge_distance=edge_distance(o, p.contacts))
            row.update(gripper=gp.gripper.name, pose=p.pose.tolist(), width=p.width, opening=p.opening,
                       robustness=p.robustness)
            if why is not None:
                row.update(label="negative", reason=why, sampling="refused_pose", forces=None)
            rows.append(row)
        for row in rows[first:]:  # what labelling them cost (refusing them was part of the search)
            row["seconds"] = (time.perf_counter() - tn) / (len(rows) - first)
        return rows
    if task == "relabel":
        return _relabel_rows(o, key, opt, ref, scale, path)
    if task.startswith("hand:"):
        return _hand_rows(o, key, task, opt, ref, scale)
    raise InvalidInputError(f"unknown task {task!r}")


def _hand_rows(o: Any, key: str, task: str, opt: DatasetOptions, ref: Any, scale: float
               ) -> list[dict[str, Any]]:
    """The ``hand:NAME`` task: hand configurations making certified grasps (polydactyl.hands)."""
    from .fingers import FingerSize, edge_distance
    from .hands import hand_grasps

    if int(o.dimension) != 3:
        return []
    ts = time.perf_counter()
    res = hand_grasps(o, task[5:], mu=opt.mu, top=opt.top, seed=opt.seed)
    dt = (time.perf_counter() - ts) / max(1, len(res))
    rows = []
    for r, g in enumerate(res):
        row = _grasp_row(key, task, r, g.points, g.normals, mu=opt.mu, model="hard", cone="exact",
                         torsion=0.0, closure=g.certificate, epsilon=g.epsilon, ref=ref, scale=scale,
                         size=FingerSize(0.0, 0.0), seconds=dt, edge_distance=edge_distance(o, g.points))
        names = list(res.hand.joint_names)
        row.update(gripper=res.hand.name, pose=np.asarray(g.palm_pose).tolist(), penetration=g.penetration,
                   joints=json.dumps({"names": names, "grasp": g.q.tolist(), "pregrasp": g.pregrasp.tolist(),
                                      "squeeze": g.squeeze.tolist(), "links": list(g.fingers)}))
        rows.append(row)
    return rows


def _relabel_source(opt: DatasetOptions, path: Path | None) -> tuple[str, Path]:
    fmt, _, where = str(opt.relabel).partition(":")
    src = Path(where)
    if src.is_dir():
        stem = path.stem if path is not None else ""
        hits = sorted(q for q in src.iterdir() if q.is_file() and q.stem == stem)
        if not hits:
            raise InvalidInputError(f"no grasp file named {stem}.* in {src} for this object")
        src = hits[0]
    return fmt, src


def _relabel_rows(o: Any, key: str, opt: DatasetOptions, ref: Any, scale: float, path: Path | None
                  ) -> list[dict[str, Any]]:
    """The ``relabel`` task: another dataset's grasps of this object, certified (polydactyl.formats)."""
    from .fingers import FingerSize, edge_distance
    from .formats import read_grasps, relabel

    fmt, src = _relabel_source(opt, path)
    if opt.hand is not None:
        return _relabel_hand_rows(o, key, opt, ref, scale, fmt, src)
    ts = time.perf_counter()
    g = read_grasps(src, fmt, gripper=opt.gripper)
    recs = relabel(g, o, mu=opt.mu)
    dt = (time.perf_counter() - ts) / max(1, len(recs))
    rows = []
    for r in recs:
        # decided by relabel in the object's frame, the dataset's too (a ClosureResult is falsy unless closed)
        c = _NoContact() if r["certificate"] is None else r["certificate"]
        row = _grasp_row(key, f"relabel:{fmt}", r["index"], r["contacts"], r["normals"], mu=opt.mu,
                         model="soft", cone="pyramid:8", torsion=r["torsion"], closure=c,
                         epsilon=r["epsilon"], ref=ref, scale=scale, size=FingerSize(0.0, 0.0), seconds=dt,
                         edge_distance=edge_distance(o, r["contacts"]) if r["touches"] else None)
        row.update(gripper=opt.gripper, pose=np.asarray(r["pose"]).tolist(), width=r["width"],
                   opening=r["opening"], label=r["label"], reason=r["reason"], sampling="foreign",
                   source_label=r["source_label"])
        if row["label"] == "negative":
            row["forces"] = None
        rows.append(row)
    return rows


def _relabel_hand_rows(o: Any, key: str, opt: DatasetOptions, ref: Any, scale: float, fmt: str, src: Path
                       ) -> list[dict[str, Any]]:
    """The ``relabel`` task on hand configurations, certified with the hand itself (polydactyl.formats)."""
    from .fingers import FingerSize, edge_distance
    from .formats import HandGrasps, _hand_joint_values, read_grasps, relabel
    from .hands import load_hand

    h = load_hand(str(opt.hand))
    ts = time.perf_counter()
    g = read_grasps(src, fmt)
    if not isinstance(g, HandGrasps):
        raise InvalidInputError(f"{src}: {fmt} holds parallel-jaw poses, not hand configurations")
    recs = relabel(g, o, mu=opt.mu, hand=h)
    stages = {s: _hand_joint_values(g, h, s) for s in ("pregrasp", "squeeze") if s in g.stages}
    dt = (time.perf_counter() - ts) / max(1, len(recs))
    rows = []
    for r in recs:
        i = r["index"]
        c = _NoContact() if r["certificate"] is None else r["certificate"]
        row = _grasp_row(key, f"relabel:{fmt}", i, r["contacts"], r["normals"], mu=opt.mu, model="hard",
                         cone="exact", torsion=0.0, closure=c,
                         epsilon=r["epsilon"], ref=ref, scale=scale, size=FingerSize(0.0, 0.0), seconds=dt,
                         edge_distance=edge_distance(o, r["contacts"]) if r["touches"] else None)
        joints: dict[str, Any] = {"hand": str(opt.hand), "names": list(h.joint_names),
                                  "grasp": r["q"].tolist(), "links": r["links"]}
        joints.update({s: v[i].tolist() for s, v in stages.items()})
        row.update(gripper=h.name, pose=np.asarray(r["pose"]).tolist(), penetration=r["penetration"],
                   joints=json.dumps(joints), label=r["label"], reason=r["reason"], sampling="foreign")
        if row["label"] == "negative":
            row["forces"] = None
        rows.append(row)
    return rows


class _NoContact:
    """The decision of a grasp whose pads touch nothing: neither equilibrium nor closure."""

    closure = False
    equilibrium = False
    margin = float("nan")
    forces = np.zeros((2, 3))


def _unreachable(rows: list[dict[str, Any]], tab: Any, scale: float) -> None:
    """Positives with a contact no finger of their size can reach above the table become negatives."""
    for r in rows:
        if r["label"] != "positive" or r["task"] == "poses":
            continue  # gripper poses are placed above the table already
        ok = tab.reachable(np.asarray(r["points"]), np.asarray(r["normals"]), r["finger_radius"],
                           tol=1e-9 * scale)
        if not np.all(ok):
            r.update(label="negative", reason="unreachable")


def _robust_rows(o: Any, rows: list[dict[str, Any]], opt: DatasetOptions) -> None:
    """Fill the robustness columns of a task's positives (polygons and meshes; see polydactyl.robust)."""
    from .errors import PolydactylError
    from .objects import Mesh, Polygon
    from .robust import certified_tolerances, robust_epsilon

    if not isinstance(o, (Polygon, Mesh)):
        return
    groups: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for r in rows:
        if r["label"] == "positive":
            g = (r["task"], r["fingers"], r["mu"], r["model"], r["torsion"], r["cone"])
            groups.setdefault(g, []).append(r)
    for (_, _, mu, model, torsion, cone), grp in groups.items():
        P = np.array([r["points"] for r in grp])
        N = np.array([r["normals"] for r in grp])
        pyr = cone if str(cone).startswith("pyramid") else "pyramid:8"
        soft = model == "soft"
        re = robust_epsilon(o, P, N, mu, model="soft" if soft else "hard", torsion=torsion, cone=pyr,
                            samples=opt.robust, seed=opt.seed)
        for i, r in enumerate(grp):
            r.update(robust_epsilon=float(re.mean[i]), robust_q05=float(re.quantiles[0.05][i]),
                     robust_q25=float(re.quantiles[0.25][i]), robust_q50=float(re.quantiles[0.5][i]),
                     robust_closure=float(re.closure_probability[i]),
                     robust_lost_contact=float(re.lost_contact[i]))
            if not r["force_closure"]:
                continue
            try:
                t = certified_tolerances(o, P[i], N[i], mu, model=model, torsion=torsion, cone=pyr,
                                         finger_radius=r["finger_radius"], clearance=r["clearance"])
            except PolydactylError:  # a contact closer to a sharp edge than the finger's clearance
                t = certified_tolerances(o, P[i], N[i], mu, model=model, torsion=torsion, cone=pyr,
                                         finger_radius=0.0, clearance=0.0)
                t = type(t)(None if t.contact_radius is None else np.zeros(len(P[i])), t.mu_min,
                            t.mu_precision, t.com_radius, t.keep, t.epsilon, t.seconds)
            d = t.to_dict()
            r.update(contact_radius=None if d["contact_radius"] is None else
                     [math.inf if x is None else x for x in d["contact_radius"]],
                     mu_min=t.mu_min, com_radius=t.com_radius)


def _negatives(o: Any, key: str, rows: list[dict[str, Any]], opt: DatasetOptions, ref: Any, scale: float,
               tab: Any = None) -> list[dict[str, Any]]:
    """``opt.negatives`` failing grasps per positive of a contact task: near misses, then random ones.

    Near misses: the positive's fingers perturbed (:func:`polydactyl.perturb`: object pose and finger
    placement, no friction or centre-of-mass change) at doubling sizes until enough draws fail, each walked
    back along its own perturbation to within an eighth of where it starts to fail; random: k
    contacts drawn from a uniform sample of the surface, also making up any shortfall of near misses. A draw
    fails when it is not in equilibrium (``grip:equilibrium``) or not force closure (every other task) at the
    task's own friction.
    """
    from .closure import force_closure
    from .objects import Mesh, Polygon
    from .robust import Perturbation, perturb

    pos = [r for r in rows if r["label"] == "positive" and r["task"] != "poses"]
    if not pos:
        return []
    R = opt.negatives
    n_near = (R + 1) // 2 if isinstance(o, (Polygon, Mesh)) else 0
    n_rand = R - n_near
    pool_P, pool_N = o.sample_boundary(4000, seed=opt.seed) if n_rand else (None, None)
    out: list[dict[str, Any]] = []
    count: dict[str, int] = {}
    for ir, r in enumerate(pos):
        ts = time.perf_counter()
        P = np.asarray(r["points"], dtype=np.float64)
        N = np.asarray(r["normals"], dtype=np.float64)
        k = len(P)
        kw: dict[str, Any] = {"torque_reference": ref, "torque_scale": scale}
        if str(r["cone"]).startswith("pyramid"):
            kw["cone"] = r["cone"]
        if r["model"] == "soft":
            kw.update(model="soft", torsion=r["torsion"])
        need_eq = r["task"] == "grip:equilibrium"
        found: list[tuple[Any, Any, Any, str]] = []

        def take(Q: Any, M: Any, how: str, want: int, found: list[tuple[Any, Any, Any, str]] = found,
                 kw: dict[str, Any] = kw, need_eq: bool = need_eq, mu: float = r["mu"]) -> None:
            c = force_closure(Q, M, mu, **kw)
            ok = np.atleast_1d(c.equilibrium if need_eq else c.closure)
            for j in np.flatnonzero(~ok)[: max(0, want)]:
                found.append((Q[j], M[j], c[int(j)], how))

        if n_near:
            size = 1.0
            S = 8 * n_near
            for attempt in range(6):
                # the same seed at a fraction t of the size draws the same normal variates scaled by t: each
                # draw moves along its own direction, so a failing draw is walked back to the smallest of 8
                # equally spaced fractions at which it still fails (within 1/8 of where it starts to)
                first = np.full(S, -1)
                draws = []
                for step, t in enumerate(np.arange(1, 9) / 8.0):
                    pert = Perturbation(0.02 * size * t, 0.02 * size * t, 0.02 * size * t, 0.0, 0.0)
                    d = perturb(o, P, N, r["mu"], perturbation=pert, samples=S, seed=opt.seed + attempt)
                    v = np.flatnonzero(d.valid[0])  # draws that lose a contact are no grasps
                    fails = np.zeros(S, dtype=bool)
                    c = None
                    if len(v):
                        c = force_closure(d.points[0, v], d.normals[0, v], r["mu"], **kw)
                        fails[v] = ~np.atleast_1d(c.equilibrium if need_eq else c.closure)
                    first[(first < 0) & fails] = step
                    draws.append((d, c, v))
                for j in np.flatnonzero(first >= 0)[: n_near - len(found)]:
                    d, c, v = draws[int(first[j])]
                    assert c is not None  # a draw fails only where closure was decided
                    cj = c[int(np.searchsorted(v, j))]
                    found.append((d.points[0, j], d.normals[0, j], cj, "near_miss"))
                if len(found) >= n_near:
                    break
                size *= 2.0
        if n_rand and pool_P is not None and pool_N is not None:
            rng = np.random.default_rng([opt.seed, ir, k])
            want = R - len(found)
            for _ in range(4):
                idx = rng.integers(0, len(pool_P), size=(16 * want, k))
                srt = np.sort(idx, axis=1)
                idx = idx[np.all(srt[:, 1:] != srt[:, :-1], axis=1)] if k > 1 else idx
                if len(idx):
                    take(pool_P[idx], pool_N[idx], "random", R - len(found))
                if len(found) >= R:
                    break
        dt = (time.perf_counter() - ts) / max(1, len(found))
        for Q, M, c, how in found:
            rank = count.get(r["task"], 0)
            count[r["task"]] = rank + 1
            row = _grasp_row(key, r["task"], rank, Q, M, mu=r["mu"], model=r["model"], cone=r["cone"],
                             torsion=r["torsion"], closure=c, epsilon=0.0, ref=ref, scale=scale,
                             size=_Size(r["finger_radius"], r["clearance"]), seconds=dt)
            why = "no_equilibrium" if not bool(c.equilibrium) else "not_closure"
            if tab is not None and not np.all(tab.reachable(Q, M, r["finger_radius"], tol=1e-9 * scale)):
                why = "unreachable"
            row.update(label="negative", reason=why, sampling=how, source_rank=r["rank"], forces=None)
            out.append(row)
    return out


@dataclass(frozen=True)
class _Size:
    radius: float
    clearance: float


def _verify_rows(o: Any, rows: list[dict[str, Any]]) -> None:
    from .physics import verify, verify_hand

    for r in rows:
        if r["dimension"] != 3 or r["label"] != "positive":
            continue
        j = json.loads(r["joints"]) if r["joints"] else {}
        if "pregrasp" in j and "squeeze" in j:  # a hand's configuration, replayed with the hand itself
            hdoc = {"palm_pose": r["pose"], "joints": j["grasp"], "pregrasp": j["pregrasp"],
                    "squeeze": j["squeeze"]}
            hand = r["task"][5:] if str(r["task"]).startswith("hand:") else j["hand"]
            hv = verify_hand(o, hdoc, hand, mu=r["mu"])
            held = sum(d["held"] for d in hv.directions)
            r.update(verify_holds=bool(hv.holds), verify_held=held, verify_escaped=len(hv.directions) - held)
            if not hv.holds:
                r.update(label="negative", reason="fails_physics")
            continue
        doc = {"contacts": [{"point": p, "normal": n}
                            for p, n in zip(r["points"], r["normals"], strict=True)],
               "mu": r["mu"], "torsion": r["torsion"], "model": r["model"],
               "finger_radius": r["finger_radius"]}
        v = verify(o, doc)
        c = v.counts()
        r.update(verify_holds=bool(v.holds), verify_held=c["held"], verify_escaped=c["escaped"])
        if not v.holds:  # certified, but the simulation lets it go: a negative for a learner
            r.update(label="negative", reason="fails_physics")


# ------------------------------------------------------------------------------------------ writing


def _atomic_parquet(rows: list[dict[str, Any]], path: Path) -> None:
    pa = _need("pyarrow")
    pq = _need("pyarrow.parquet")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        pq.write_table(pa.Table.from_pylist(rows), tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _commit(out: Path, result: dict[str, Any]) -> None:
    from .io import write_json

    key = result["key"]
    if result["error"] is not None:
        write_json(out / "failures" / f"{key}.json", {"path": result["object"]["path"], "key": key,
                                                        "error": result["error"]})
        return
    if result["grasps"]:
        _atomic_parquet(result["grasps"], out / "grasps" / f"{key}.parquet")
    _atomic_parquet([result["object"]], out / "objects" / f"{key}.parquet")
    stale = out / "failures" / f"{key}.json"
    if stale.exists():
        stale.unlink()


@dataclass
class DatasetSummary:
    """What :func:`build_dataset` did."""

    out: str
    objects: int
    done: int
    skipped: int
    failed: int
    grasps: int
    seconds: float
    workers: Any
    failures: list[dict[str, str]] = field(default_factory=list)
    failed_tasks: int = 0
    task_failures: dict[str, int] = field(default_factory=dict)
    task_seconds: dict[str, float] = field(default_factory=dict)
    """Worker seconds spent per task over the objects labelled in this run (``load`` included): what the
    objects/s/core figure is made of."""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return asdict(self)


def build_dataset(
    inputs: Iterable[str | os.PathLike[str]],
    out: str | os.PathLike[str],
    options: DatasetOptions | None = None,
    *,
    workers: int | None = None,
    scheduler: str | Any = None,
    resume: bool = False,
    progress: bool | None = None,
) -> DatasetSummary:
    """Label every object of ``inputs`` into the Parquet dataset ``out``.

    Parameters
    ----------
    inputs : iterable of str or path
        Files, folders and globs.
    out : path
        The dataset folder (created).
    options : DatasetOptions
    workers : int, optional
        Local processes (default: all cores; 1 runs in this process).
    scheduler : str or dask.distributed.Client, optional
        An existing Dask cluster (``tcp://host:port``, or a client): the same tasks run there instead.
    resume : bool
        Skip objects already finished with the same content and options. Without it, a folder that already
        holds a dataset is refused (so nothing finished is overwritten by accident).
    progress : bool, optional
        A progress bar with rate and ETA on stderr (default: when stderr is a terminal).

    Returns
    -------
    DatasetSummary
    """
    _need("pyarrow")
    options = options or DatasetOptions()
    if not isinstance(options, DatasetOptions):
        raise InvalidInputError(f"options must be a DatasetOptions, got {type(options).__name__}")
    if isinstance(out, bytes) or not isinstance(out, (str, os.PathLike)):
        raise InvalidInputError(f"out must be a folder path (str or path), got {type(out).__name__}")
    outp = Path(out)
    if outp.exists() and not outp.is_dir():
        raise InvalidInputError(f"{outp}: is a file, not a folder; choose a folder for the dataset")
    paths = expand_inputs(inputs)
    if (outp / "objects").is_dir() and any((outp / "objects").iterdir()) and not resume:
        raise InvalidInputError(f"{outp}: already holds a dataset; pass resume=True (--resume) to continue "
                                "it or choose another folder")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or not 1 <= workers <= 1024):
        raise InvalidInputError(f"workers must be an integer in [1, 1024], got {workers!r}")
    for name, flag in (("resume", resume), ("progress", progress)):
        if not isinstance(flag, bool) and not (name == "progress" and flag is None):
            raise InvalidInputError(f"{name} must be True or False, got {flag!r}")
    # everything that can be refused is refused before the folder is made: a failed run leaves nothing
    client = _connect(scheduler) if scheduler is not None else None
    try:
        (outp / "objects").mkdir(parents=True, exist_ok=True)
        if not os.access(outp / "objects", os.W_OK):
            raise PermissionError(13, "not writable")
    except OSError as exc:
        if client is not None and client is not scheduler:
            client.close()
        raise InvalidInputError(f"{outp}: cannot create the dataset folder ({exc.strerror or exc}); choose a "
                                "writable location") from None
    try:
        return _build(paths, outp, options, workers, scheduler, client, resume, progress)
    finally:
        if client is not None and client is not scheduler:
            client.close()


def _input_list(inputs: Any) -> list[str | os.PathLike[str]]:
    """A single path is one input (a string is not iterated character by character); else paths."""
    if isinstance(inputs, (str, os.PathLike)):
        return [inputs]
    if isinstance(inputs, bytes) or not isinstance(inputs, Iterable):
        raise InvalidInputError(f"inputs must be a path or an iterable of paths (files, folders, globs), got "
                                f"{type(inputs).__name__}")
    items = list(inputs)
    bad = [x for x in items if isinstance(x, bytes) or not isinstance(x, (str, os.PathLike))]
    if bad:
        raise InvalidInputError(f"inputs must be paths (str or path objects); got {bad[0]!r} "
                                f"({type(bad[0]).__name__})")
    if not items:
        raise InvalidInputError("inputs is empty: give at least one file, folder or glob")
    return items


SCHEDULER_TIMEOUT = 5.0
"""Seconds to wait for a Dask scheduler before giving up (distributed's own default is 30)."""


def _connect(scheduler: Any) -> Any:
    """A connected ``dask.distributed.Client`` for an address, or the client given; else a clear error."""
    if hasattr(scheduler, "submit"):
        return scheduler
    if not isinstance(scheduler, str) or "://" not in scheduler or not scheduler.split("://", 1)[1]:
        raise InvalidInputError(f"scheduler must be a Dask scheduler address such as tcp://HOST:8786 (or a "
                                f"dask.distributed.Client), got {scheduler!r}")
    distributed = _need("distributed")
    try:
        return distributed.Client(scheduler, timeout=SCHEDULER_TIMEOUT)
    except (OSError, TimeoutError, ValueError, RuntimeError) as exc:
        why = str(exc).splitlines()[0][:160] if str(exc) else type(exc).__name__
        raise InvalidInputError(f"no Dask scheduler answered at {scheduler} within {SCHEDULER_TIMEOUT:g} s "
                                f"({why}); start one (dask scheduler; dask worker {scheduler}) or drop "
                                "--scheduler to use local processes") from None


def _build(paths: list[Path], outp: Path, options: DatasetOptions, workers: int | None, scheduler: Any,
           client: Any, resume: bool, progress: bool | None) -> DatasetSummary:
    from .io import write_json

    for stray in list(outp.rglob(".*.tmp")):  # a killed run's partial writes
        stray.unlink()
    todo: list[Path] = []
    skipped = 0
    for p in paths:
        key, _ = object_key(p, options)
        if resume and (outp / "objects" / f"{key}.parquet").exists():
            skipped += 1
        else:
            todo.append(p)
    t0 = time.perf_counter()
    done = failed = ngrasps = 0
    failures: list[dict[str, str]] = []
    task_failures: dict[str, int] = {}
    task_seconds: dict[str, float] = {}
    bar = _progress(len(todo), progress)
    used_workers: Any = None
    try:
        for result in _execute(todo, options, workers, client):
            _commit(outp, result)
            for task in json.loads(result["object"].get("task_errors") or "{}"):
                task_failures[task] = task_failures.get(task, 0) + 1
            for task, sec in json.loads(result["object"].get("timings") or "{}").items():
                task_seconds[task] = task_seconds.get(task, 0.0) + float(sec)
            if result["error"] is None:
                done += 1
                ngrasps += len(result["grasps"])
            else:
                failed += 1
                failures.append({"path": result["object"]["path"], "error": result["error"]})
            bar.update(1)
        used_workers = scheduler if isinstance(scheduler, str) else (
            "dask" if scheduler is not None else (workers or os.cpu_count() or 1))
    finally:
        bar.close()
    summary = DatasetSummary(str(outp), len(paths), done, skipped, failed, ngrasps,
                             time.perf_counter() - t0, used_workers, failures,
                             sum(task_failures.values()), dict(sorted(task_failures.items())),
                             {k: round(v, 6) for k, v in task_seconds.items()})
    fail_dir = outp / "failures"
    recorded = sorted(q.name for q in fail_dir.glob("*.json")) if fail_dir.is_dir() else []
    write_json(outp / "manifest.json", {**summary.to_dict(), "options": asdict(options),
                                        "version": _version(), "schema": SCHEMA_VERSION,
                                        "failure_files": recorded})
    return summary


def _progress(total: int, progress: bool | None) -> Any:
    show = sys.stderr.isatty() if progress is None else progress
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is in the scale extra
        show = False
    if not show:
        class _Null:
            def update(self, n: int) -> None:
                pass

            def close(self) -> None:
                pass

        return _Null()
    return tqdm(total=total, unit="object", file=sys.stderr, dynamic_ncols=True)


def _execute(paths: list[Path], options: DatasetOptions, workers: int | None, client: Any
             ) -> Iterator[dict[str, Any]]:
    if not paths:
        return
    if client is not None:
        distributed = _need("distributed")
        futures = [client.submit(label_object, str(p), options, pure=False) for p in paths]
        for fut in distributed.as_completed(futures):
            yield fut.result()
        return
    n = os.cpu_count() or 1 if workers is None else int(workers)
    if n < 1:
        raise InvalidInputError(f"workers must be >= 1, got {workers}")
    if n == 1:
        for p in paths:
            yield label_object(p, options)
        return
    from concurrent.futures import as_completed

    from ._workers import process_pool

    with process_pool(n) as pool:
        futs = [pool.submit(label_object, str(p), options) for p in paths]
        for fut in as_completed(futs):
            yield fut.result()


def read_dataset(out: str | os.PathLike[str]) -> tuple[Any, Any]:
    """The dataset's two tables as pandas DataFrames: ``(objects, grasps)``."""
    pq = _need("pyarrow.parquet")
    outp = Path(out)
    if not (outp / "objects").is_dir():
        raise InvalidInputError(f"{outp}: not a dataset (no objects/ folder); build one with polydactyl "
                                "dataset or build_dataset")
    tables = []
    for name, columns in (("objects", OBJECT_COLUMNS), ("grasps", GRASP_COLUMNS)):
        files = sorted((outp / name).glob("*.parquet"))
        if files:
            import pyarrow as pa

            tables.append(pa.concat_tables([pq.read_table(f) for f in files], promote_options="default")
                          .to_pandas())
        else:
            import pandas as pd

            tables.append(pd.DataFrame(columns=list(columns)))
    return tables[0], tables[1]


def dataset_grasp(out: str | os.PathLike[str], object: str | None = None, task: str | None = None,
                  rank: int = 0) -> tuple[Any, dict[str, Any], dict[str, Any]]:
    """One stored grasp of a dataset with its object, loaded as it was labelled.

    Parameters
    ----------
    out : path-like
        The dataset folder.
    object : str, optional
        The object: its ``object_key`` (or a unique prefix of it), its file's name or path. May be left out
        when the dataset holds one object.
    task : str, optional
        The grasp's task (``grip:closure``, ``plan:3``, ...); default: the first task the object has.
    rank : int
        The grasp's rank within its task (0 is the best).

    Returns
    -------
    (object, grasp document, object row)
        The object loaded from its recorded path with the recorded units and scale; the grasp as a grasp
        document (what ``polydactyl view`` and every reader take); the object's row as a dict.

    Raises
    ------
    InvalidInputError
        No such dataset, object, task or rank (the message lists what there is), or the object's file
        changed since it was labelled (its sha256 differs).
    """
    from .objects import load

    objects, grasps = read_dataset(out)
    if not len(objects):
        raise InvalidInputError(f"{out}: the dataset holds no objects")
    keys = [str(k) for k in objects["object_key"]]
    paths = [str(p) for p in objects["path"]]
    if object is None:
        if len(keys) > 1:
            raise InvalidInputError(f"{out}: the dataset holds {len(keys)} objects; pick one with --object "
                                    f"KEY (a key, or a file name), e.g. {keys[0]} ({Path(paths[0]).name})")
        hit = [0]
    else:
        want = str(object)
        hit = [i for i, k in enumerate(keys) if k == want]
        hit = hit or [i for i, p in enumerate(paths) if p == want or Path(p).name == want]
        hit = hit or [i for i, k in enumerate(keys) if k.startswith(want)]
        if len(hit) != 1:
            some = ", ".join(f"{k} ({Path(p).name})" for k, p in list(zip(keys, paths, strict=True))[:5])
            what = "no object" if not hit else f"{len(hit)} objects"
            raise InvalidInputError(f"{out}: {what} match {want!r}; give a key or a file name, e.g. {some}")
    row = {k: v for k, v in objects.iloc[hit[0]].to_dict().items()}
    key = str(row["object_key"])
    mine = grasps[grasps["object_key"] == key]
    if not len(mine):
        errs = row.get("task_errors") or "{}"
        raise InvalidInputError(f"{out}: object {key} ({Path(str(row['path'])).name}) has no stored grasps "
                                f"(task errors: {errs})")
    tasks = list(dict.fromkeys(str(t) for t in mine["task"]))
    task = tasks[0] if task is None else str(task)
    if task not in tasks:
        raise InvalidInputError(f"{out}: object {key} has no grasps of task {task!r}; it has "
                                f"{', '.join(tasks)}")
    of_task = mine[mine["task"] == task]
    ranks = sorted(int(r) for r in of_task["rank"])
    if isinstance(rank, bool) or not isinstance(rank, (int, np.integer)) or int(rank) not in ranks:
        raise InvalidInputError(f"{out}: object {key}, task {task}: no grasp of rank {rank!r}; ranks "
                                f"{ranks[0]}..{ranks[-1]}")
    g = of_task[of_task["rank"] == int(rank)].iloc[0]
    path = Path(str(row["path"]))
    if not path.is_file():
        raise InvalidInputError(f"{out}: object {key}'s file {path} is gone; it was labelled from there")
    if hashlib.sha256(path.read_bytes()).hexdigest() != str(row["sha256"]):
        raise InvalidInputError(f"{out}: {path} changed since it was labelled (its sha256 differs); the "
                                "stored grasps belong to the old file")
    opts = json.loads(str(row["options"]))
    scale = opts.get("scale", 1.0)
    o = load(str(path), units=opts.get("units"), scale=None if scale == 1.0 else scale)
    doc = {k: _plain(v) for k, v in g.to_dict().items()}
    doc = {k: v for k, v in doc.items() if v is not None and not (isinstance(v, float) and math.isnan(v))}
    doc["object"] = str(path)
    return o, doc, row


def _plain(v: Any) -> Any:
    """A Parquet cell as plain Python (lists of floats, full precision; JSON text would round)."""
    if isinstance(v, np.ndarray):
        return [_plain(x) for x in v] if v.dtype == object else v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v
