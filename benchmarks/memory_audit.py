"""Memory audit: the peak memory of public functions as a function of their input size.

Each measurement is a fresh interpreter: it imports polydactyl, runs the call once on a tiny input (so the
compiled kernels are loaded and counted in the baseline), records its peak resident set (``ru_maxrss``), then
runs the call at size ``n`` and reports the growth of the peak. RSS counts everything (numpy, numba's own
allocator, HiGHS, Clarabel), which tracemalloc does not. The slope of log(peak) against log(n) over the
largest sizes is the empirical order: 1 is linear in the input, 2 quadratic.

Run: ``python benchmarks/memory_audit.py [--quick]``; writes ``results/memory_audit.json`` and
``results/memory_audit.png`` (log-log).
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).parent / "results"

_PRELUDE = """
import os, resource, sys, json
os.environ.setdefault("OMP_NUM_THREADS", "1")
import numpy as np
import polydactyl as pd
def peak_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
"""

#: name -> (what n counts, sizes, setup(n) code defining `run(n)`)
CASES: dict[str, tuple[str, list[int], str]] = {
    "force_closure, batch of 4-contact pyramid grasps": ("grasps", [1_000, 10_000, 100_000, 300_000], """
        def run(n):
            rng = np.random.default_rng(0)
            p = rng.normal(size=(n, 4, 3)); nn = -p / np.linalg.norm(p, axis=-1, keepdims=True)
            nn = nn + 0.5 * rng.normal(size=nn.shape); nn /= np.linalg.norm(nn, axis=-1, keepdims=True)
            pd.force_closure(p, nn, mu=0.5, cone="pyramid:8")
    """),
    "force_closure, exact cones, margin=False": ("grasps", [1_000, 10_000, 50_000], """
        def run(n):
            rng = np.random.default_rng(0)
            p = rng.normal(size=(n, 4, 3)); nn = -p / np.linalg.norm(p, axis=-1, keepdims=True)
            nn = nn + 0.5 * rng.normal(size=nn.shape); nn /= np.linalg.norm(nn, axis=-1, keepdims=True)
            pd.force_closure(p, nn, mu=0.5, margin=False)
    """),
    "force_closure, one grasp of n planar contacts": ("contacts", [1_000, 10_000, 50_000, 200_000], """
        def run(n):
            a = np.linspace(0, 2 * np.pi, n, endpoint=False)
            p = np.c_[2 * np.cos(a), np.sin(a)]
            nn = -np.c_[np.cos(a), 2 * np.sin(a)]; nn /= np.linalg.norm(nn, axis=1, keepdims=True)
            pd.force_closure(p, nn, mu=0.3)
    """),
    "epsilon, batch of 4-contact grasps": ("grasps", [100, 1_000, 10_000, 30_000], """
        def run(n):
            rng = np.random.default_rng(0)
            p = rng.normal(size=(n, 4, 3)); nn = -p / np.linalg.norm(p, axis=-1, keepdims=True)
            pd.epsilon(p, nn, mu=0.5, cone="pyramid:8")
    """),
    "grip (closure, default finger size) on an ellipsoid mesh": ("faces", [1_280, 5_120, 20_480, 81_920], """
        import trimesh
        def run(n):
            sub = {1280: 3, 5120: 4, 20480: 5, 81920: 6, 327680: 7, 80: 1}[n]
            m = trimesh.creation.icosphere(subdivisions=sub)
            m.apply_scale([0.1, 0.07, 0.05])
            obj = pd.Mesh(m.vertices, m.faces)
            pd.grip(obj, kind="closure")
    """),
    "plan (3 fingers, 2,000 evaluations) on an ellipsoid mesh": ("faces", [1_280, 5_120, 20_480, 81_920], """
        import trimesh
        def run(n):
            sub = {1280: 3, 5120: 4, 20480: 5, 81920: 6, 80: 1}[n]
            m = trimesh.creation.icosphere(subdivisions=sub)
            m.apply_scale([0.1, 0.07, 0.05])
            pd.plan(pd.Mesh(m.vertices, m.faces), fingers=3, mu=0.5, evaluations=2000)
    """),
    "antipodal face pairs (top 100) on an ellipsoid mesh": ("faces", [1_280, 5_120, 20_480, 81_920], """
        import trimesh
        from polydactyl.synthesis.antipodal import antipodal_face_pairs
        def run(n):
            sub = {1280: 3, 5120: 4, 20480: 5, 81920: 6, 80: 1}[n]
            m = trimesh.creation.icosphere(subdivisions=sub)
            m.apply_scale([0.1, 0.07, 0.05])
            antipodal_face_pairs(pd.Mesh(m.vertices, m.faces), 0.5, top=100)
    """),
    "gripper_poses (franka, top 100) on an ellipsoid mesh": ("faces", [1_280, 5_120, 20_480, 81_920], """
        import trimesh
        def run(n):
            sub = {1280: 3, 5120: 4, 20480: 5, 81920: 6, 80: 1}[n]
            m = trimesh.creation.icosphere(subdivisions=sub)
            m.apply_scale([0.04, 0.03, 0.025])
            pd.gripper_poses(pd.Mesh(m.vertices, m.faces), "franka", top=100)
    """),
    "icr (around the planner's best 4-finger grasp) on an ellipsoid mesh": (
        "faces", [1_280, 5_120, 20_480, 81_920], """
        import trimesh
        def run(n):
            sub = {1280: 3, 5120: 4, 20480: 5, 81920: 6, 80: 1}[n]
            m = trimesh.creation.icosphere(subdivisions=sub)
            m.apply_scale([0.1, 0.07, 0.05])
            obj = pd.Mesh(m.vertices, m.faces)
            best = pd.plan(obj, fingers=4, mu=0.5, evaluations=500, top=1).grasps[0]
            pd.icr(obj, best, 0.5)
    """),
}
_TINY = {"grasps": 10, "contacts": 50, "faces": 80}


def _measure(code: str, unit: str, n: int) -> dict[str, float]:
    script = _PRELUDE + textwrap.dedent(code) + textwrap.dedent(f"""
        run({_TINY[unit]})
        base = peak_mb()
        import time
        t0 = time.perf_counter()
        run({n})
        print(json.dumps({{"base_mb": base, "peak_mb": peak_mb(), "seconds": time.perf_counter() - t0}}))
    """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=False)
    if out.returncode != 0:
        raise RuntimeError(f"memory audit case failed at n={n}:\n{out.stderr[-2000:]}")
    r = json.loads(out.stdout.strip().splitlines()[-1])
    r["growth_mb"] = max(r["peak_mb"] - r["base_mb"], 0.0)
    return r


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="the two smallest sizes of each case only")
    ap.add_argument("--out", default=str(RESULTS / "memory_audit.json"))
    ap.add_argument("--only", default=None,
                    help="measure only the cases whose name contains this text, keeping the others' rows")
    args = ap.parse_args()
    results: dict[str, object] = {
        "benchmark": "memory audit: peak RSS growth against input size, one fresh interpreter per point",
        "machine": {"python": platform.python_version(), "processor": platform.machine()},
        "cases": [],
    }
    old = {}
    if args.only is not None and Path(args.out).is_file():
        old = {c["function"]: c for c in json.loads(Path(args.out).read_text(encoding="utf-8"))["cases"]}
    for name, (unit, sizes, code) in CASES.items():
        if args.only is not None and args.only not in name:
            if name in old:
                results["cases"].append(old[name])  # type: ignore[union-attr]
            continue
        sizes = sizes[:2] if args.quick else sizes
        points = []
        for n in sizes:
            r = _measure(code, unit, n)
            r["n"] = n
            points.append(r)
            print(f"{name}: n={n:>7} {unit}: +{r['growth_mb']:8.1f} MB in {r['seconds']:.2f} s")
        big = [q for q in points if q["growth_mb"] > 5.0]  # below a few MB the RSS noise dominates
        slope = None
        if len(big) >= 2:
            x = np.log([q["n"] for q in big])
            y = np.log([q["growth_mb"] for q in big])
            slope = float(np.polyfit(x, y, 1)[0])
        per_unit = points[-1]["growth_mb"] * 1024 / points[-1]["n"]
        results["cases"].append({"function": name, "size": unit, "points": points,  # type: ignore[union-attr]
                                 "loglog_slope": slope, "kb_per_unit_at_largest": per_unit})
        print(f"  slope {slope if slope is None else round(slope, 2)}, {per_unit:.2f} kB per {unit[:-1]}")
    Path(args.out).write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    _figure(results, Path(args.out).with_suffix(".png"))
    print(f"wrote {args.out}")


def _figure(results: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for case in results["cases"]:
        pts = [q for q in case["points"] if q["growth_mb"] > 0]
        if not pts:
            continue
        s = case["loglog_slope"]
        label = f"{case['function']} (per {case['size'][:-1]}" + (f", slope {s:.2f})" if s else ")")
        ax.loglog([q["n"] for q in pts], [q["growth_mb"] for q in pts], "o-", label=label)
    ax.set_xlabel("input size (grasps, contacts or faces)")
    ax.set_ylabel("peak memory growth (MB)")
    ax.set_title("Peak memory against input size (slope 1 = linear)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
