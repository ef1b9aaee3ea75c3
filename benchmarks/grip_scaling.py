"""Linear-time grips: scaling from 10^3 to 10^6 triangles, and the reduction side by side with its peers.

Targets (issue "Grip synthesis"): equilibrium grip of a 10^6-triangle mesh in <= 0.5 s and closure grip in
<= 1 s on one core, not counting loading; on the same 3N wrench set, >= 20x faster than extracting a basic
feasible solution with HiGHS, and faster than the plain pivot reduction.

Run: ``python benchmarks/grip_scaling.py``; writes ``results/grip_scaling.json`` and
``results/grip_scaling.png``.
"""

from __future__ import annotations

import os
import platform
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import trimesh
from scipy.optimize import linprog

import polydactyl as pd
from polydactyl.convex import caratheodory
from polydactyl.io import write_json
from polydactyl.objects import Mesh
from polydactyl.synthesis.mss import boundary_wrenches

RESULTS = Path(__file__).parent / "results"


def sphere_mesh(sub: int, extra: bool = False) -> Mesh:
    tm = trimesh.creation.icosphere(subdivisions=sub)
    if extra:
        tm = tm.subdivide()
    # an ellipsoid, so that nothing is symmetric by accident
    return Mesh.create(np.asarray(tm.vertices) * [1.0, 0.7, 0.45], tm.faces,
                       name=f"ellipsoid-{len(tm.faces)}", check_self_intersection=False)


def timed(fn, n=3):
    best, out = np.inf, None
    for _ in range(n):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def highs_bfs(W, w):
    """A basic feasible solution of {a >= 0, sum a = 1, W^T a = target} by HiGHS's dual simplex."""
    N, D = W.shape
    target = (w / w.sum()) @ W
    A = np.vstack([W.T, np.ones(N)])
    b = np.append(target, 1.0)
    res = linprog(np.zeros(N), A_eq=A, b_eq=b, bounds=(0, None), method="highs-ds")
    return int(np.sum(res.x > 1e-12)) if res.status == 0 else -1


def main():
    out = {"benchmark": "linear-time MSS grips on ellipsoid meshes", "machine": {
        "python": platform.python_version(), "processor": platform.machine(), "cores_used": 1}, "scaling": []}
    pd.grip(sphere_mesh(1), "closure")  # compile
    sizes = [(3, False), (4, False), (5, False), (6, False), (7, False), (7, True)]
    for sub, extra in sizes:
        m = sphere_mesh(sub, extra)
        te, ge = timed(lambda m=m: pd.grip(m, "equilibrium"))
        tc, gc = timed(lambda m=m: pd.grip(m, "closure"))
        row = {"triangles": int(len(m.faces)), "equilibrium_s": te, "closure_s": tc,
               "equilibrium_fingers": ge.fingers, "closure_fingers": gc.fingers,
               "equilibrium_certified": bool(ge.equilibrium), "closure_certified": bool(gc.closure),
               "closure_margin": gc.margin}
        out["scaling"].append(row)
        print(f"{len(m.faces):>9,} triangles: equilibrium {te:.3f}s ({ge.fingers} fingers), "
              f"closure {tc:.3f}s ({gc.fingers} fingers, margin {gc.margin:.3g})")
    # side by side on the same 3N wrench set at the largest size
    m = sphere_mesh(7, True)
    _, _, W, w, _ = boundary_wrenches(m)
    t_fast, red = timed(lambda: caratheodory(W, w), 3)
    t_highs, nnz = timed(lambda: highs_bfs(W, w), 1)
    k = 100_000
    t_piv, _ = timed(lambda: caratheodory(W[:k], w[:k], method="pivot"), 1)
    side = {"wrenches": int(len(W)), "polydactyl_fast_s": t_fast, "fingers": len(red),
            "highs_bfs_s": t_highs, "highs_bfs_support": nnz, "speedup_vs_highs": t_highs / t_fast,
            "pivot_reduction_s_at": {"wrenches": k, "seconds": t_piv},
            "pivot_reduction_s_extrapolated_linear": t_piv * len(W) / k,
            "speedup_vs_pivot_extrapolated": t_piv * len(W) / k / t_fast}
    out["side_by_side"] = side
    print(f"same {len(W):,} wrenches: ours {t_fast:.3f}s, HiGHS BFS {t_highs:.2f}s "
          f"(x{t_highs / t_fast:.0f}), pivot {t_piv:.2f}s at {k:,} "
          f"-> ~{t_piv * len(W) / k:.0f}s extrapolated")
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "grip_scaling.json", out)
    fig, ax = plt.subplots(figsize=(5, 3.4))
    n = [r["triangles"] for r in out["scaling"]]
    ax.loglog(n, [r["equilibrium_s"] for r in out["scaling"]], "o-", label="equilibrium grip")
    ax.loglog(n, [r["closure_s"] for r in out["scaling"]], "s-", label="closure grip")
    ax.loglog(n, np.array(n) * out["scaling"][-1]["closure_s"] / n[-1], "k:", lw=1, label="linear")
    ax.set_xlabel("triangles")
    ax.set_ylabel("seconds (one core)")
    ax.legend(fontsize=8)
    ax.set_title("MSS grips on ellipsoid meshes", fontsize=9)
    fig.tight_layout()
    fig.savefig(RESULTS / "grip_scaling.png", dpi=110)
    print(f"wrote {RESULTS / 'grip_scaling.json'} and grip_scaling.png")


if __name__ == "__main__":
    main()
