"""Budgets: evaluation budgets are deterministic, time budgets are caps that hold whatever ``top`` is.

1. ``plan`` with a time cap of 1 s and 3 s (``evaluations=None``) at ``top`` 1, 100 and 1,000: the wall time
   against the cap (target: within 10% + 0.5 s).
2. ``plan`` and the minimal grip with their default evaluation budgets, run three times, once with a second
   process keeping the other core busy: the grasps must be identical bit for bit.

Run: ``python benchmarks/budgets.py``; writes ``results/budgets.json``.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import platform
import time
from pathlib import Path

import numpy as np

import polydactyl as pd
from polydactyl.io import write_json

HERE = Path(__file__).parent
OBJ = "box:2,1,0.5"


def _busy(stop: float) -> None:
    x = 0.0
    while time.time() < stop:
        x += sum(i * i for i in range(10_000))


def main() -> None:
    pd.plan(OBJ, 4, 0.5, evaluations=300)  # compile the kernels first
    caps = []
    for cap in (1.0, 3.0):
        for top in (1, 100, 1000):
            t = time.perf_counter()
            r = pd.plan(OBJ, 4, 0.5, top=top, budget=cap, evaluations=None)
            wall = time.perf_counter() - t
            caps.append({"budget_s": cap, "top": top, "wall_s": wall, "grasps": len(r.grasps),
                         "evaluated": r.evaluated, "within_10pct_plus_0.5s": wall <= 1.1 * cap + 0.5})
            print(caps[-1])
    runs = []
    for busy in (False, False, True):
        proc = None
        if busy:
            proc = mp.get_context("spawn").Process(target=_busy, args=(time.time() + 120,))
            proc.start()
        try:
            t = time.perf_counter()
            p = pd.plan(OBJ, 4, 0.5)
            g = pd.grip(OBJ, "minimal")
            runs.append({"busy": busy, "seconds": time.perf_counter() - t, "evaluated": p.evaluated,
                         "plan": np.stack([x.points for x in p.grasps]), "minimal": g.points})
        finally:
            if proc is not None:
                proc.terminate()
                proc.join()
    same = all(np.array_equal(r["plan"], runs[0]["plan"]) and np.array_equal(r["minimal"], runs[0]["minimal"])
               for r in runs)
    plain = [{k: v for k, v in r.items() if k not in ("plan", "minimal")} for r in runs]
    result = {"machine": {"python": platform.python_version(), "cpus": os.cpu_count()}, "object": OBJ,
              "time_caps": caps, "deterministic_runs": plain, "identical_bit_for_bit": bool(same)}
    write_json(HERE / "results" / "budgets.json", result)
    print({"identical": same, "runs": result["deterministic_runs"]})


if __name__ == "__main__":
    main()
