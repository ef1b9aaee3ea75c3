"""Epsilon-optimal planning vs a Dex-Net-style baseline at the same time budget, on 50 objects.

* baseline (Dex-Net's recipe): antipodal rejection sampling (random surface point pairs whose segment lies
  inside both friction cones), the remaining fingers uniformly random on the surface, keep the force-closure
  ones and rank them by epsilon; fresh samples every batch until the budget is spent;
* polydactyl: :func:`polydactyl.plan` (the same kinds of candidates, then coordinate ascent of the contacts on
  the surface).

Both score with the same exact epsilon (L1, object frame, 8-sided pyramids in 3D), fingers 3, mu 0.5.
Objects: every catalog shape that admits a frictional 3-finger grasp plus real meshes from pybullet_data,
50 in all. Reported: the ratio of best epsilons per object and its distribution.
Run: ``python benchmarks/planner_vs_baseline.py [--budget 2] [--objects 50]``.
"""

from __future__ import annotations

import argparse
import glob
import os
import platform
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

import polydactyl as pd
from polydactyl.errors import PolydactylError
from polydactyl.io import write_json
from polydactyl.objects.mesh import mesh_bodies
from polydactyl.synthesis.planner import antipodal_pool_pairs

RESULTS = Path(__file__).parent / "results"

CATALOG = [
    "rectangle:2,1", "rectangle:3,1", "regular-polygon:3", "regular-polygon:4", "regular-polygon:5",
    "regular-polygon:6", "regular-polygon:8", "ellipse:2,1", "ellipse:3,1", "superellipse:2,1,4",
    "superellipse:1,1,6", "disc", "box:2,1,0.5", "box:1,1,3", "cube", "tetrahedron", "icosphere:2",
    "cylinder:1,2", "ellipsoid:3,2,1", "ellipsoid:2,1,1", "sphere",
]


def real_meshes(n):
    import pybullet_data

    root = pybullet_data.getDataPath()
    files = sorted(glob.glob(os.path.join(root, "random_urdfs", "**", "*.obj"), recursive=True))
    files = [os.path.join(root, f) for f in ("duck_vhacd.obj", "teddy_vhacd.obj")] + files
    got = 0
    for f in files:
        if got >= n:
            return
        try:
            bodies = [b for b in mesh_bodies(f) if not isinstance(b, PolydactylError)]
        except (PolydactylError, OSError, ValueError):
            continue
        if bodies and len(bodies[0].faces) >= 20:
            got += 1
            yield os.path.relpath(f, root) + " (largest body)", bodies[0]


def baseline(obj, k, mu, budget, seed):
    """Dex-Net style: antipodal rejection sampling + random extra fingers, ranked by epsilon."""
    rng = np.random.default_rng(seed)
    c0, rho = obj.centroid, obj.largest_radius
    t0 = time.perf_counter()
    best = 0.0
    evaluated = 0
    while time.perf_counter() - t0 < budget:
        P, N = obj.sample_boundary(2000, seed=rng)
        pairs = antipodal_pool_pairs(P, N, mu, 256, rng)
        if len(pairs) == 0:
            continue
        extra = rng.integers(0, len(P), size=(len(pairs), k - 2))
        idx = np.concatenate([pairs, extra], axis=1)
        srt = np.sort(idx, axis=1)
        idx = idx[~np.any(srt[:, 1:] == srt[:, :-1], axis=1)]
        e = pd.epsilon(P[idx], N[idx], mu, torque_reference=c0, torque_scale=rho)
        evaluated += len(idx)
        best = max(best, float(np.max(e.value)) if len(idx) else 0.0)
    return best, evaluated


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--budget", type=float, default=2.0)
    ap.add_argument("--objects", type=int, default=50)
    ap.add_argument("--fingers", type=int, default=3)
    ap.add_argument("--mu", type=float, default=0.5)
    args = ap.parse_args()
    objs = [(s, pd.load(s)) for s in CATALOG]
    objs += list(real_meshes(args.objects - len(objs)))
    pd.plan("ellipse:2,1", 3, 0.5, budget=0.3)  # warm up numba
    rows = []
    for i, (name, obj) in enumerate(objs):
        t = time.perf_counter()
        try:
            res = pd.plan(obj, args.fingers, args.mu, budget=args.budget, top=1, seed=i)
            ours, n_ours = res.best.epsilon, res.evaluated
        except PolydactylError as exc:
            ours, n_ours = 0.0, 0
            print(f"  plan failed on {name}: {exc}")
        t_ours = time.perf_counter() - t
        base, n_base = baseline(obj, args.fingers, args.mu, t_ours, seed=1000 + i)
        ratio = ours / base if base > 0 else (np.inf if ours > 0 else 1.0)
        rows.append({"object": name, "dimension": obj.dimension, "epsilon_polydactyl": ours,
                     "epsilon_baseline": base, "ratio": ratio, "seconds": t_ours,
                     "evaluated_polydactyl": n_ours, "evaluated_baseline": n_base})
        print(f"{i + 1:2d} {name:50s} ours {ours:.4f}  baseline {base:.4f}  ratio {ratio:.3f}", flush=True)
    r = np.array([row["ratio"] for row in rows])
    fin = r[np.isfinite(r)]
    out = {
        "benchmark": "planner_vs_baseline",
        "machine": {"python": platform.python_version(),
                    "processor": platform.processor() or platform.machine()},
        "fingers": args.fingers, "mu": args.mu, "budget_seconds": args.budget, "objects": len(rows),
        "fraction_at_least_as_high": float(np.mean(r >= 1.0 - 1e-12)),
        "ratio_quantiles": {q: float(np.quantile(fin, float(q))) for q in ("0", "0.1", "0.25", "0.5", "0.75",
                                                                          "0.9", "1")},
        "ratio_mean": float(fin.mean()),
        "rows": rows,
    }
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "planner_vs_baseline.json", out)
    print("at least as high on", out["fraction_at_least_as_high"], "ratio quantiles", out["ratio_quantiles"])


if __name__ == "__main__":
    main()
