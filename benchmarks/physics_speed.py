"""Speed of MuJoCo verification: one grasp on one core, and the batch form against the number of workers.

Single: best of 5 (after a warm-up) for the 10 x 6 x 4 cm box's closure grip (12 fingers), minimal grip (7)
and best planned 3-finger grasp, default settings (20 directions x 3 loads, 20,400 steps). Batch: 40 planned
box grasps through ``verify_many`` with 1 and 2 workers (process start-up included), and the same grasps
one after another in this process. Run: ``python benchmarks/physics_speed.py``; writes
``results/physics_speed.json``.
"""

from __future__ import annotations

import os
import platform
import time
from pathlib import Path

import polydactyl as pd
from polydactyl.io import write_json
from polydactyl.physics import verify, verify_many

HERE = Path(__file__).parent
RESULTS = HERE / "results"
BOX = "box:0.1,0.06,0.04"


def best_of(f, n=5):
    f()
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return min(ts)


def main() -> None:
    box = pd.load(BOX)
    s = pd.FingerSize.auto(box)
    kw = {"finger_radius": s.radius, "clearance": s.clearance}
    closure = pd.grip(box, "closure", **kw)
    minimal = pd.grip(box, "minimal", budget=5, **kw)
    plan = pd.plan(box, 3, 0.5, budget=3, top=40, **kw)
    planned = [g.to_dict(BOX, 0.5, plan.size) for g in plan.grasps]
    single = {
        "closure grip (12 fingers, frictionless)": best_of(lambda: verify(box, closure)),
        "minimal grip (7 fingers, frictionless)": best_of(lambda: verify(box, minimal)),
        "planned 3-finger grasp (hard contacts)": best_of(lambda: verify(box, planned[0])),
    }
    batch = []
    grasps = (planned * 2)[:40]
    t = time.perf_counter()
    for g in grasps:
        verify(box, g)
    batch.append({"workers": "in process", "grasps": len(grasps), "seconds": time.perf_counter() - t})
    for w in (1, 2):
        t = time.perf_counter()
        res = verify_many(BOX, grasps, workers=w)
        dt = time.perf_counter() - t
        batch.append({"workers": w, "grasps": len(grasps), "seconds": dt,
                      "holds": sum(r["ok"] and r["result"]["holds"] for r in res)})
    seq = batch[1]["seconds"]
    for b in batch[1:]:
        b["speedup_vs_1_worker"] = seq / b["seconds"]
    out = {"machine": {"python": platform.python_version(), "cpus": os.cpu_count()},
           "single_seconds_best_of_5": single, "batch": batch}
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "physics_speed.json", out)
    print(out)


if __name__ == "__main__":
    main()
