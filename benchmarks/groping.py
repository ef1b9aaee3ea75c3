"""The sensor-only groping hand: how often and how far above the global minimum it ends; the schedules.

Objects: 20 random convex polygons (8-30 hull vertices), regular 5- to 9-gons, and smooth curves (ellipses,
a superellipse). Each is groped from 10 random approach rotations and palm positions (near the centre), with
both schedules. Reported per schedule: the fraction that converged (every midpoint within 1e-6 of the size),
the fraction ending more than 1e-6 above the global minimum (a different local minimum), the distribution of
that excess, steps and sensor readings.
Run: ``python benchmarks/groping.py``; writes ``results/groping.json``.
"""

from __future__ import annotations

import platform
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull

import polydactyl as pd
from polydactyl.errors import PolydactylError
from polydactyl.io import write_json

RESULTS = Path(__file__).parent / "results"


def objects(rng):
    out = []
    for i in range(20):
        p = rng.normal(size=(int(rng.integers(10, 40)), 2)) * [rng.uniform(0.5, 2.0), 1.0]
        h = ConvexHull(p)
        out.append((f"random-convex-{i}", pd.Polygon.create(p[h.vertices] - p[h.vertices].mean(axis=0))))
    out += [(f"regular-polygon:{n}", pd.load(f"regular-polygon:{n}")) for n in range(5, 10)]
    out += [(s, pd.load(s)) for s in ("ellipse:2,1", "ellipse:3,1", "superellipse:2,1,4")]
    return out


def main():
    rng = np.random.default_rng(7)
    rows = []
    for name, obj in objects(rng):
        for schedule in ("synchronous", "asynchronous"):
            for _ in range(10):
                rot = float(rng.uniform(0, 2 * np.pi))
                center = rng.uniform(-0.1, 0.1, 2)
                try:
                    r = pd.grope(obj, schedule=schedule, rotation=rot, center=center)
                except PolydactylError as exc:
                    rows.append({"object": name, "schedule": schedule, "error": str(exc)})
                    continue
                f = r.final
                rows.append({"object": name, "schedule": schedule, "converged": f["converged"],
                             "above": f["above_global_minimum"], "steps": f["steps"], "readings": r.readings,
                             "gap": f["midpoint_gap"]})
        print(name, flush=True)
    summary = {}
    for schedule in ("synchronous", "asynchronous"):
        rs = [r for r in rows if r["schedule"] == schedule]
        ok = [r for r in rs if "error" not in r]
        above = np.array([r["above"] for r in ok])
        summary[schedule] = {
            "runs": len(rs), "errors": len(rs) - len(ok),
            "converged": float(np.mean([r["converged"] for r in ok])),
            "above_global_minimum_fraction": float(np.mean(above > 1e-6)),
            "above_quantiles": {q: float(np.quantile(above, float(q))) for q in ("0.5", "0.9", "0.99", "1")},
            "mean_steps": float(np.mean([r["steps"] for r in ok])),
            "mean_readings": float(np.mean([r["readings"] for r in ok])),
        }
    out = {"benchmark": "groping", "machine": {"python": platform.python_version()}, "summary": summary,
           "rows": rows}
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "groping.json", out)
    print(summary)


if __name__ == "__main__":
    main()
