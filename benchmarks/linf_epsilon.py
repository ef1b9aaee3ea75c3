"""L-infinity Ferrari–Canny epsilon: polydactyl's support-point method vs the Qhull Minkowski-sum baseline.

Same process, same inputs: 3D grasps with 4 to 7 contacts, 8-sided inscribed pyramids, mu 0.5, contacts on a
sphere with normals perturbed from radial; only force-closure grasps are kept (epsilon is 0 otherwise).
A 7-finger grasp of a box (the minimal grip, as `polydactyl quality` met it) is measured too.

* ``qhull``: the textbook method: every sum of one point per contact (``{0} u edges``, 9 per contact), then
  ``scipy.spatial.ConvexHull`` of the ``9^k`` points and its smallest facet offset. Run where the sum has at
  most ``--max-points`` points (4 contacts: 6,561); beyond that its time is not measured (5 contacts: 59,049
  points in 6D).
* ``support``: ``pd.epsilon(..., norm="linf")`` (default method: support queries and an inner polytope
  grown until its nearest facet supports the sum; :func:`polydactyl.quality.linf_epsilon_support`).
* ``minkowski_hull``: our exact hull of the incrementally pruned Minkowski sum (``method="hull"``), the
  previous default, on the first ``--hull-grasps`` 4-contact grasps (minutes each).

Agreement: relative difference to Qhull wherever it ran. Run: ``python benchmarks/linf_epsilon.py``; writes
``results/linf_epsilon.json``.
"""

from __future__ import annotations

import argparse
import itertools
import os
import platform
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
from scipy.spatial import ConvexHull

import polydactyl as pd
from polydactyl.contact import as_contact_arrays
from polydactyl.io import write_json
from polydactyl.wrench import primitive_wrenches

RESULTS = Path(__file__).parent / "results"


def grasps(k: int, count: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        p = rng.normal(size=(k, 3))
        p /= np.linalg.norm(p, axis=1, keepdims=True)
        n = -p + 0.35 * rng.normal(size=(k, 3))
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        if pd.force_closure(p, n, 0.5, cone="pyramid:8").closure:
            out.append((p, n))
    return out


def qhull_minkowski(p: np.ndarray, n: np.ndarray) -> float:
    pw = primitive_wrenches(as_contact_arrays(p, n, 0.5), "pyramid:8")
    W, ci = pw.wrenches[0], pw.contact_index
    parts = [np.vstack([np.zeros((1, 6)), W[ci == i]]) for i in range(len(p))]
    S = np.array([np.sum(c, axis=0) for c in itertools.product(*parts)])
    h = ConvexHull(S)
    return max(0.0, -float(h.equations[:, -1].max()))


def timed(f, *a, **k):  # type: ignore[no-untyped-def]
    t = time.perf_counter()
    r = f(*a, **k)
    return r, time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--grasps", type=int, default=20, help="Grasps per contact count.")
    ap.add_argument("--max-points", type=int, default=7000, help="Largest Minkowski sum given to Qhull.")
    ap.add_argument("--hull-grasps", type=int, default=3, help="Grasps for the (slow) Minkowski hull.")
    args = ap.parse_args()
    g = pd.grip("box:2,1,0.5", "minimal")
    pd.epsilon(g.points, g.normals, 0.5, norm="linf")  # compile / warm up
    rows = []
    for k in (4, 5, 6, 7):
        ts, tq, tm, rel = [], [], [], []
        for j, (p, n) in enumerate(grasps(k, args.grasps, seed=k)):
            e, t = timed(pd.epsilon, p, n, 0.5, norm="linf", cone="pyramid:8")
            ts.append(t)
            if 9**k <= args.max_points:
                ref, t = timed(qhull_minkowski, p, n)
                tq.append(t)
                rel.append(abs(float(e.value) - ref) / ref)
                if j < args.hull_grasps:
                    em, t = timed(pd.epsilon, p, n, 0.5, norm="linf", cone="pyramid:8", method="hull")
                    tm.append(t)
                    rel.append(abs(float(em.value) - ref) / ref)
        row = {"contacts": k, "grasps": len(ts), "minkowski_points": 9**k,
               "support_ms": {"median": 1e3 * float(np.median(ts)), "max": 1e3 * float(np.max(ts))}}
        if tq:
            row["qhull_ms"] = {"median": 1e3 * float(np.median(tq)), "max": 1e3 * float(np.max(tq))}
            if tm:
                row["minkowski_hull_ms"] = {"median": 1e3 * float(np.median(tm)),
                                            "max": 1e3 * float(np.max(tm))}
            row["speedup_vs_qhull_median"] = float(np.median(tq) / np.median(ts))
            row["max_relative_difference"] = float(np.max(rel))
        else:
            row["qhull_ms"] = None
            row["note"] = f"Qhull baseline not run: the Minkowski sum has {9**k:,} points in 6D"
        rows.append(row)
        print(row)
    e, t = timed(pd.epsilon, g.points, g.normals, 0.5, norm="linf", cone="pyramid:8")
    box = {"object": "box:2,1,0.5", "grip": "minimal", "contacts": int(g.fingers),
           "epsilon_linf": float(e.value), "support_ms": 1e3 * t}
    print(box)
    out = {"benchmark": "linf_epsilon", "machine": platform.processor() or platform.machine(),
           "python": platform.python_version(), "polydactyl": pd.__version__, "rows": rows, "box_grip": box,
           "target_ms": {"median": 20, "max": 100}}
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "linf_epsilon.json", out)


if __name__ == "__main__":
    main()
