"""Objects: loading + validating a 1.3M-face mesh vs trimesh's own load; 10^6 smooth boundary points.

Targets (issue "Objects to grasp"): load + validate in at most 2x trimesh's load of the same file;
evaluate 10^6 boundary points with normals on any smooth catalog shape in under a second.

Run: ``python benchmarks/objects_throughput.py``; results go to
``benchmarks/results/objects_throughput.json``.
"""

from __future__ import annotations

import os
import platform
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
import trimesh

import polydactyl as pd
from polydactyl.io import write_json
from polydactyl.objects.mesh import load_mesh

RESULTS = Path(__file__).parent / "results"


def best_of(fn, n=3):
    best = np.inf
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main():
    out = {"benchmark": "objects: mesh loading and smooth boundary evaluation",
           "machine": {"python": platform.python_version(), "processor": platform.machine()},
           "meshes": [], "smooth": []}
    big = trimesh.creation.icosphere(subdivisions=7).subdivide()
    with tempfile.TemporaryDirectory() as tmp:
        for ext in (".ply", ".stl", ".obj"):
            path = str(Path(tmp) / f"big{ext}")
            big.export(path)
            load_mesh(path)  # warm numba and the file cache
            # interleaved runs, medians: this VM's page-fault cost makes single runs noisy
            tms, uss = [], []
            for _ in range(5):
                tms.append(best_of(lambda p=path: trimesh.load(p, force="mesh"), 1))
                uss.append(best_of(lambda p=path: load_mesh(p), 1))
            t_tm, t_us = float(np.median(tms)), float(np.median(uss))
            sx = [best_of(lambda p=path: load_mesh(p, check_self_intersection=True), 1) for _ in range(3)]
            t_sx = float(np.median(sx))
            row = {"format": ext, "faces": int(len(big.faces)), "trimesh_load_s_median": t_tm,
                   "polydactyl_load_validate_s_median": t_us, "ratio": t_us / t_tm, "target_ratio": 2.0,
                   "trimesh_runs_s": tms, "polydactyl_runs_s": uss,
                   "with_self_intersection_check_s_median": t_sx,
                   "ratio_with_self_intersection_check": t_sx / t_tm}
            out["meshes"].append(row)
            print(f"{ext}: {len(big.faces):,} faces  trimesh {t_tm:.2f}s  ours {t_us:.2f}s  "
                  f"ratio {t_us / t_tm:.2f} (target <= 2); with the self-intersection check {t_sx:.2f}s "
                  f"({t_sx / t_tm:.2f}x)")
    rng = np.random.default_rng(0)
    n = 10**6
    t = rng.uniform(0, 2 * np.pi, n)
    u, v = rng.uniform(0, 2 * np.pi, n), rng.uniform(0, np.pi, n)
    for spec in ("disc", "ellipse:2,1", "superellipse:2,1,4", "sphere", "ellipsoid:3,2,1",
                 "superquadric:1,1,1,0.5,0.5", "superquadric:2,1,1,0.2,0.3"):
        o = pd.load(spec)
        if o.dimension == 2:
            ev = best_of(lambda o=o: (o.point(t), o.normal(t)))
        else:
            ev = best_of(lambda o=o: (o.point(u, v), o.normal(u, v)))
        o.sample_boundary(10, seed=0)  # build the arc-length / rejection tables once
        sa = best_of(lambda o=o: o.sample_boundary(n, seed=1))
        out["smooth"].append({"shape": spec, "points": n, "evaluate_point_normal_s": ev,
                              "area_uniform_sample_s": sa, "target_s": 1.0})
        print(f"{spec:28s} evaluate {ev:.3f}s  uniform sample {sa:.3f}s (target < 1 s)")
    path = RESULTS / "objects_throughput.json"
    write_json(path, out)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
