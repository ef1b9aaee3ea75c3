"""Relabelling foreign grasp sets: ACRONYM-style files of 2,000 Franka poses per object, on one core.

For each object (pybullet_data URDFs at their real size), 2,000 poses are written as an ACRONYM HDF5 file:
every collision-free pose ``gripper_poses`` finds, the rest the same poses moved by a random 1 cm / 10 degree
error (ACRONYM's own sets mix successes and failures, 2,000 per object). ``polydactyl relabel``'s library
path reads the file and certifies every pose: collision check, closing the pads on the mesh, closure and
epsilon. Reported: grasps per second (reading included), the share certified, reasons, and the faces.

Run: ``python benchmarks/relabel.py``; writes ``results/relabel.json``.
"""

from __future__ import annotations

import os
import platform
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np

import polydactyl as pd
from polydactyl import formats as F
from polydactyl.io import write_json

RESULTS = Path(__file__).parent / "results"
OBJECTS = ["objects/mug.urdf", "duck_vhacd.urdf", "random_urdfs/000/000.urdf", "random_urdfs/003/003.urdf",
           "random_urdfs/007/007.urdf", "random_urdfs/012/012.urdf"]


def main() -> int:
    import pybullet_data

    root = Path(pybullet_data.getDataPath())
    rng = np.random.default_rng(0)
    rows = []
    warm = pd.load(str(root / OBJECTS[0]))
    F.relabel(F.JawGrasps(np.eye(4)[None], np.full(1, np.nan), np.full(1, np.nan)), warm)
    with tempfile.TemporaryDirectory() as tmp:
        for name in OBJECTS:
            o = pd.load(str(root / name))
            gp = pd.gripper_poses(o, "franka")
            base = np.stack([p.pose for p in gp.poses])
            n = 2000
            idx = rng.integers(0, len(base), n)
            T = base[idx].copy()
            moved = np.arange(n) >= min(len(base), n // 2)
            ang = rng.normal(0, np.radians(10) / np.sqrt(3), (n, 3))
            for i in np.flatnonzero(moved):
                th = np.linalg.norm(ang[i])
                k = ang[i] / th
                K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
                T[i, :3, :3] = (np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K) @ T[i, :3, :3]
                T[i, :3, 3] += rng.normal(0, 0.01 / np.sqrt(3), 3)
            labels = (~moved).astype(float)
            path = Path(tmp) / f"{Path(name).stem}.h5"
            F.write_grasps(F.JawGrasps(T, np.full(n, np.nan), labels, "franka", name, 1.0), path, "acronym")
            t = time.perf_counter()
            g = F.read_grasps(path, "acronym")
            rec = F.relabel(g, o)
            dt = time.perf_counter() - t
            reasons = {r: sum(x["reason"] == r for x in rec)
                       for r in ("collides", "no_equilibrium", "not_closure")}
            pos = sum(x["label"] == "positive" for x in rec)
            agree = sum((x["label"] == "positive") == (x["source_label"] == 1.0) for x in rec)
            rows.append({"object": name, "faces": int(len(o.faces)), "grasps": n, "seconds": dt,
                         "grasps_per_second": n / dt, "positives": pos, "reasons": reasons,
                         "agree_with_file_labels": agree})
            print(f"{name:28s} {len(o.faces):6d} faces: {n / dt:7.0f} grasps/s, {pos} certified, {reasons}",
                  flush=True)
    rates = [r["grasps_per_second"] for r in rows]
    out = {"benchmark": "relabel",
           "machine": {"python": platform.python_version(), "cores_used": 1,
                       "processor": platform.processor() or platform.machine()},
           "rows": rows, "grasps_per_second": {"min": min(rates), "median": float(np.median(rates)),
                                               "max": max(rates)}}
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "relabel.json", out)
    print(f"median {out['grasps_per_second']['median']:.0f} grasps/s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
