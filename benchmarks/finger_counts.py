"""The finger-count study: every catalog shape and 200+ real meshes, in all three grip modes.

Prints a table like Table 1 of the seeds (max and median fingers per mode and dimension) and checks the
bounds: equilibrium <= D + 1, closure <= 2D, minimal exactly D + 1 wherever it succeeds.

Run: ``python benchmarks/finger_counts.py [--meshes 200] [--budget 2]``; writes
``results/finger_counts.json``.
"""

from __future__ import annotations

import argparse
import glob
import os
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

import polydactyl as pd
from polydactyl.errors import PolydactylError
from polydactyl.io import write_json
from polydactyl.objects import SHAPES
from polydactyl.objects.mesh import mesh_bodies

RESULTS = Path(__file__).parent / "results"
SPEC_ARGS = {"box": "2,1,0.5", "ellipsoid": "3,2,1", "superquadric": "1,1,1", "regular-polygon": "6",
             "rectangle": "2,1", "ellipse": "2,1", "superellipse": "2,1"}


def catalog():
    for name, sh in SHAPES.items():
        req = len(sh.args) - len(sh.defaults)
        yield name if not req else f"{name}:{SPEC_ARGS[name]}", pd.load(name if not req else
                                                                           f"{name}:{SPEC_ARGS[name]}")


def real_meshes(n):
    try:
        import pybullet_data
    except ImportError:
        return
    files = sorted(glob.glob(os.path.join(pybullet_data.getDataPath(), "**", "*.obj"), recursive=True))
    got = 0
    for f in files:
        if got >= n:
            return
        try:
            bodies = [b for b in mesh_bodies(f) if not isinstance(b, PolydactylError)]
        except PolydactylError:
            continue
        if bodies:
            got += 1
            yield os.path.relpath(f, pybullet_data.getDataPath()) + " (largest body)", bodies[0]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshes", type=int, default=200)
    ap.add_argument("--budget", type=float, default=2.0)
    args = ap.parse_args()
    rows = []
    t0 = time.time()
    objects = list(catalog()) + list(real_meshes(args.meshes))
    print(f"{len(objects)} objects ({time.time() - t0:.0f} s to load)", flush=True)
    for i, (name, obj) in enumerate(objects):
        row = {"object": name, "dimension": obj.dimension}
        for kind in ("equilibrium", "closure", "minimal"):
            try:
                g = pd.grip(obj, kind, budget=args.budget)
                row[kind] = {"fingers": g.fingers, "closure": g.closure, "equilibrium": g.equilibrium,
                             "margin": g.margin, "seconds": g.seconds}
            except PolydactylError as exc:
                row[kind] = {"fingers": None, "error": str(exc)[:200]}
        rows.append(row)
        if (i + 1) % 25 == 0:
            print(f"  {i + 1}/{len(objects)} objects ({time.time() - t0:.0f} s)", flush=True)
    table = defaultdict(dict)
    violations = []
    for d in (2, 3):
        D = 3 if d == 2 else 6
        bound = {"equilibrium": D + 1, "closure": 2 * D, "minimal": D + 1}
        for kind in ("equilibrium", "closure", "minimal"):
            ks = [r[kind]["fingers"] for r in rows if r["dimension"] == d and r[kind]["fingers"]]
            fails = sum(1 for r in rows if r["dimension"] == d and not r[kind]["fingers"])
            table[f"{d}D"][kind] = {"objects": len(ks), "no_grip": fails,
                                    "max": int(max(ks)) if ks else None,
                                    "median": float(np.median(ks)) if ks else None, "bound": bound[kind]}
            violations += [r["object"] for r in rows if r["dimension"] == d and r[kind]["fingers"]
                           and (r[kind]["fingers"] > bound[kind]
                                or (kind == "minimal" and r[kind]["fingers"] != D + 1)
                                or (kind != "equilibrium" and not r[kind]["closure"]))]
    print(f"\n{'':4s} {'mode':12s} {'objects':>8s} {'no grip':>8s} {'max':>4s} {'median':>7s} {'bound':>6s}")
    for dim, modes in table.items():
        for kind, t in modes.items():
            print(f"{dim:4s} {kind:12s} {t['objects']:8d} {t['no_grip']:8d} {t['max'] or '-':>4} "
                  f"{t['median'] if t['median'] is not None else '-':>7} {t['bound']:6d}")
    print(f"bound violations or uncertified grips: {violations or 'none'}")
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "finger_counts.json", {"table": table, "violations": violations, "rows": rows,
                                                "budget_s": args.budget})
    print(f"wrote {RESULTS / 'finger_counts.json'} ({time.time() - t0:.0f} s)")


if __name__ == "__main__":
    main()
