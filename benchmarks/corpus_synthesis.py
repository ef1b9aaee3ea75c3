"""Synthesis on real meshes: the tasks users type first, on pybullet_data's objects, default finger size.

For each object that loads with default options, with the default finger size (4% of the largest radius):
MSS equilibrium and closure grips, a minimal (D + 1)-finger closure grip, planned 3- and 4-finger grasps
(mu 0.5), antipodal face pairs (mu 0.5) and independent contact regions around the planner's best 3-finger
grasp. A task succeeds when it returns a certified answer, or a result saying that none exists (an
exceptional object has no frictionless closure grip); anything else is a failure, kept with its message.
Each answer also records whether every fingertip ball fits at its contact (``fits``,
``polydactyl.fingers.fingertip_clear``), and the summary counts the answers where one does not.

Budgets: the library's deterministic evaluation budgets where it has them (minimal grips: 300 face tuples,
plans: 1,000 grasps scored, as in ``polydactyl dataset``); on a version without them (to measure "before"),
2 s per minimal search and 1 s per plan.

Run: ``python benchmarks/corpus_synthesis.py [--sample N] [--glob PATTERN] [--workers 2] [--out FILE]``.
Results are appended per object to a JSON-lines file beside the output (``.partial.jsonl``) and the run
resumes from it, so an interrupted run loses nothing.
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import platform
import signal
import sys
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

HERE = Path(__file__).parent
TASKS = ("grip:equilibrium", "grip:closure", "grip:minimal", "plan:3", "plan:4", "antipodal", "icr")
TASK_CAP = 60.0  # seconds: a task over this is a failure ("timeout")


def corpus() -> list[str]:
    import pybullet_data

    root = pybullet_data.getDataPath()
    return sorted(glob.glob(os.path.join(root, "**", "*.obj"), recursive=True)
                  + glob.glob(os.path.join(root, "**", "*.stl"), recursive=True)
                  + glob.glob(os.path.join(root, "**", "*.urdf"), recursive=True))


class _Cap(Exception):
    pass


def _alarm(*_a: object) -> None:
    raise _Cap


def _one(path: str, tasks: tuple[str, ...]) -> dict:
    import polydactyl as pd
    from polydactyl.errors import InfeasibleError
    from polydactyl.fingers import FingerSize
    from polydactyl.synthesis import grip, plan
    from polydactyl.synthesis.antipodal import antipodal_face_pairs

    out: dict = {"path": path, "tasks": {}}
    try:
        o = pd.load(path)
    except Exception as exc:  # noqa: BLE001 - the denominator is what loads by default
        out["load_error"] = f"{type(exc).__name__}: {exc}"
        return out
    out["faces"] = int(len(getattr(o, "faces", [])))
    size = FingerSize.auto(o)
    import inspect

    evals = "evaluations" in inspect.signature(plan).parameters
    gkw = {} if evals else {"budget": 2.0}
    pkw = {"evaluations": 1000} if evals else {"budget": 1.0}
    best3 = None
    signal.signal(signal.SIGALRM, _alarm)
    for t in tasks:
        t0 = time.perf_counter()
        signal.setitimer(signal.ITIMER_REAL, TASK_CAP)
        try:
            if t.startswith("grip:"):
                g = grip(o, t[5:], finger_radius=size.radius, clearance=size.clearance, **gkw)
                ok = g.closure if t != "grip:equilibrium" else g.equilibrium
                res = {"ok": bool(ok), "fingers": g.fingers, "fits": _fits(o, g.points, g.normals, size)}
            elif t.startswith("plan:"):
                r = plan(o, int(t[5:]), 0.5, top=5, finger_radius=size.radius, clearance=size.clearance,
                         **pkw)
                if t == "plan:3":
                    best3 = r.best
                res = {"ok": True, "epsilon": float(r.best.epsilon),
                       "fits": all(_fits(o, q.points, q.normals, size) for q in r.grasps)}
            elif t == "antipodal":
                fp = antipodal_face_pairs(o, 0.5, top=5, finger_radius=size.radius, clearance=size.clearance)
                res = {"ok": len(fp.points) > 0, "pairs": len(fp.points),
                       "fits": all(_fits(o, fp.points[i], fp.normals[i], size)
                                   for i in range(len(fp.points)))}
            elif t == "icr":
                if best3 is None:
                    best3 = plan(o, 3, 0.5, top=1, finger_radius=size.radius, clearance=size.clearance,
                                 **pkw).best
                reg = pd.icr(o, best3, mu=0.5)
                res = {"ok": True, "fraction": float(reg.fraction)}
            else:
                raise ValueError(t)
        except _Cap:
            res = {"ok": False, "error": f"timeout: over {TASK_CAP:g} s"}
        except InfeasibleError as exc:
            # a result that says no answer of this kind exists counts as an answer only when it is a proof
            msg = str(exc)
            proof = "exceptional" in msg or "span only" in msg
            res = {"ok": proof, "none_exists": proof, "error": f"InfeasibleError: {msg}"}
        except Exception as exc:  # noqa: BLE001 - a failure is data here
            res = {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        res["seconds"] = time.perf_counter() - t0
        out["tasks"][t] = res
    return out


def _fits(o: object, points: object, normals: object, size: object) -> bool | None:
    """Every fingertip ball fits at its contact (None on a version without the check)."""
    try:
        from polydactyl.fingers import fingertip_clear
    except ImportError:
        return None
    return bool(fingertip_clear(o, points, normals, size.radius).all())  # type: ignore[attr-defined]


def _reason(msg: str) -> str:
    """A short class of a failure message (for the table of reasons)."""
    for key in ("touches itself", "intersect", "apart, closer than two finger radii", "keeps its fingers",
                "does not fit", "room for a fingertip", "no 7-finger", "no 4-finger", "within the", "timeout",
                "clearance", "no force-closure", "facet"):
        if key in msg:
            return key
    return msg.split(":")[0][:60]


def summarise(rows: list[dict], tasks: tuple[str, ...]) -> dict:
    loaded = [r for r in rows if "load_error" not in r]
    per_task = {}
    for t in tasks:
        got = [r["tasks"][t] for r in loaded if t in r["tasks"]]
        fails = [g for g in got if not g["ok"]]
        per_task[t] = {
            "objects": len(got), "succeeded": len(got) - len(fails),
            "success_rate": (len(got) - len(fails)) / max(1, len(got)),
            "none_exists": sum(1 for g in got if g.get("none_exists")),
            "median_seconds": sorted(g["seconds"] for g in got)[len(got) // 2] if got else None,
            "failure_reasons": dict(Counter(_reason(g.get("error", "no answer")) for g in fails)),
            "answers_whose_fingertips_do_not_fit": sum(1 for g in got if g["ok"] and g.get("fits") is False),
        }
    failures = [{"path": r["path"], "task": t, "error": g.get("error", "no answer")}
                for r in loaded for t, g in r["tasks"].items() if not g["ok"]]
    return {"inputs": len(rows), "loaded": len(loaded), "tasks": per_task, "failures": failures}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sample", type=int, default=0, help="every k-th input so that about N are taken")
    ap.add_argument("--offset", type=int, default=0, help="with --sample: start at the k-th input")
    ap.add_argument("--glob", default=None, help="inputs matching this pattern instead of the whole corpus")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--tasks", default=",".join(TASKS))
    ap.add_argument("--out", default=str(HERE / "results" / "corpus_synthesis.json"))
    a = ap.parse_args(argv)
    tasks = tuple(a.tasks.split(","))
    files = sorted(glob.glob(a.glob)) if a.glob else corpus()
    if a.sample:
        files = files[a.offset:: max(1, len(files) // a.sample)][: a.sample]
    out = Path(a.out)
    partial = out.with_suffix(".partial.jsonl")
    done: dict[str, dict] = {}
    if partial.exists():
        for line in partial.read_text().splitlines():
            r = json.loads(line)
            done[r["path"]] = r
    todo = [f for f in files if f not in done]
    t0 = time.time()
    with ProcessPoolExecutor(a.workers) as ex, partial.open("a") as fh:
        futs = {ex.submit(_one, f, tasks): f for f in todo}
        for i, fu in enumerate(as_completed(futs)):
            r = fu.result()
            done[r["path"]] = r
            fh.write(json.dumps(r) + "\n")
            fh.flush()
            print(f"{i + 1}/{len(todo)} {time.time() - t0:.0f}s {Path(r['path']).name}", file=sys.stderr)
    rows = [done[f] for f in files]
    res = {"machine": {"python": platform.python_version(), "cpus": os.cpu_count()},
           "budgets": {"new": "minimal 300 face tuples, plan 1000 evaluations",
                       "old": "minimal 2 s, plan 1 s", "task_cap_seconds": TASK_CAP},
           "finger_size": "4% of the largest radius (radius and clearance)", "mu": 0.5,
           "selection": a.glob or ("corpus" if not a.sample else
                                   f"every k-th of the corpus from input {a.offset}, {a.sample}"),
           **summarise(rows, tasks)}
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    tmp.write_text(json.dumps(res, indent=1))
    os.replace(tmp, out)
    for t, s in res["tasks"].items():
        print(f"{t:18s} {s['succeeded']:5d}/{s['objects']:<5d} {100 * s['success_rate']:6.1f}%  "
              f"{s['failure_reasons']}")


if __name__ == "__main__":
    main()
