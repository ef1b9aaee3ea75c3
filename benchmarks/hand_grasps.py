"""Dexterous grasps for the built-in hands on real objects at real size, checked with the hand in MuJoCo.

Objects (24, every one attempted, none dropped): three primitives (a 6 x 5 x 4 cm box, an ellipsoid of
semi-axes 3, 2.5, 2 cm, a 2 cm radius 8 cm cylinder), pybullet_data's URDFs at their scale (the small cube,
the small sphere, the mug, the duck, the teddy, random_urdfs 000-011) and robosuite's object meshes (bread,
cereal box, lemon, milk carton; metres). Hands: ``inspire``, ``fourier``, ``jaco3``, ``shadow``; mu 0.5,
three fingertips, ``hand_grasps`` defaults (``top=10``).

Per hand and object: valid grasps returned and the seconds ``hand_grasps`` took on one core (the object's
convex decomposition, computed once per object for the simulation and the IK's penetration term, is done
beforehand and reported separately), then every returned grasp replayed with the hand in MuJoCo
(``verify_hand``, DexGraspBench's test: 100 g, pregrasp -> grasp -> squeeze, 10 m/s^2 along +-x, +-y,
+-z, 5 cm and 15 degrees). Reported: success rate, penetration (ours and MuJoCo's at the grasp),
throughput in certified grasps per second per core beside BODex's 49.8 per second on one RTX 3090
(Chen et al. 2025) and DexGraspNet's (Wang et al. 2023: about 1,000 grasps in 30-45 minutes per GPU batch,
0.4-0.6 per second), and success by epsilon.

Run: ``OMP_NUM_THREADS=1 python benchmarks/hand_grasps.py [HAND ...]``; writes each hand's rows to
``results/hand_grasps_HAND.json`` (hands run as separate processes, one core each, two at a time) and the
summaries of every hand measured so far to ``results/hand_grasps.json``.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
RESULTS = HERE / "results"
HANDS = ("inspire", "fourier", "jaco3", "shadow")
BODEX_PER_SECOND = 49.8
DEXGRASPNET_PER_SECOND = (1000 / (45 * 60), 1000 / (30 * 60))


def objects() -> list[tuple[str, str]]:
    import importlib.util

    import pybullet_data

    root = pybullet_data.getDataPath()
    spec = importlib.util.find_spec("robosuite")
    rs = os.path.join(os.path.dirname(spec.origin), "models", "assets", "objects", "meshes") if spec else None
    out = [("box 6x5x4 cm", "box:0.06,0.05,0.04"), ("ellipsoid 3x2.5x2 cm", "ellipsoid:0.03,0.025,0.02"),
           ("cylinder r2 h8 cm", "cylinder:0.02,0.08")]
    for n in ("cube_small.urdf", "sphere_small.urdf", "objects/mug.urdf", "duck_vhacd.urdf",
              "teddy_vhacd.urdf"):
        out.append((n, os.path.join(root, n)))
    out += [(f"random_urdfs/{i:03d}", os.path.join(root, f"random_urdfs/{i:03d}/{i:03d}.urdf"))
            for i in range(12)]
    if rs:
        out += [(f"robosuite {n}", os.path.join(rs, f"{n}.stl"))
                for n in ("bread", "cereal", "lemon", "milk")]
    return out


def _decompose(item: tuple[str, str]) -> tuple[str, object, float]:
    """One object's convex pieces (CoACD), keyed as the simulation caches them, and the seconds taken."""
    import polydactyl as pd
    from polydactyl.physics import _model

    t = time.perf_counter()
    try:
        m = pd.load(item[1])
        if not hasattr(m, "faces"):
            m = m.to_mesh(3)
        _model._collision_meshes(m, True)
    except pd.PolydactylError:
        return item[0], {}, 0.0
    return item[0], dict(_model._PIECES), time.perf_counter() - t


def run_hand(hand: str) -> dict:
    import pickle

    import polydactyl as pd
    from polydactyl.hands import hand_grasps, load_hand
    from polydactyl.physics import _model, verify_hand
    from polydactyl.physics._model import _collision_meshes

    cache = os.environ.get("POLYDACTYL_BENCH_PIECES")
    decompose_s: dict[str, float] = {}
    if cache and os.path.exists(cache):
        with open(cache, "rb") as fh:
            pieces, decompose_s = pickle.load(fh)
        _model._PIECES.update(pieces)
    h = load_hand(hand)
    rows = []
    for label, src in objects():
        row: dict = {"object": label}
        try:
            m = pd.load(src)
            if not hasattr(m, "faces"):
                m = m.to_mesh(3)
        except pd.PolydactylError as exc:
            row["error"] = f"load: {exc}"
            rows.append(row)
            continue
        t = time.perf_counter()
        try:
            _collision_meshes(m, True)
        except pd.PolydactylError as exc:
            row["error"] = f"decompose: {exc}"
            rows.append(row)
            continue
        row["decompose_seconds"] = decompose_s.get(label, time.perf_counter() - t)
        row["extents_mm"] = (np.ptp(np.asarray(m.vertices), axis=0) * 1000).round(1).tolist()
        t = time.perf_counter()
        try:
            res = hand_grasps(m, h, mu=0.5)
        except pd.PolydactylError as exc:
            row["error"] = f"hand_grasps: {exc}"
            rows.append(row)
            continue
        row["seconds"] = time.perf_counter() - t
        row["grasps"] = len(res)
        row["rejected"] = res.rejected
        sims = []
        for i, g in enumerate(res):
            v = verify_hand(m, res, index=i)
            sims.append({"holds": v.holds, "epsilon": g.epsilon, "penetration": g.penetration,
                         "mujoco_penetration": v.penetration, "touching": len(v.touching),
                         "grasp_displacement": v.grasp_displacement, "grasp_rotation": v.grasp_rotation,
                         "worst_displacement": max(d["displacement"] for d in v.directions),
                         "sim_seconds": v.seconds})
        row["simulated"] = sims
        row["held"] = sum(s["holds"] for s in sims)
        rows.append(row)
        print(f"{hand} {label}: {len(res)} grasps in {row['seconds']:.1f} s, {row['held']}/{len(sims)} hold",
              file=sys.stderr, flush=True)
    from dataclasses import asdict

    from polydactyl.physics import HandSimSettings

    return {"hand": hand, "sim_settings": asdict(HandSimSettings()), "objects": rows,
            "summary": summarise(rows)}


def summarise(rows: list[dict]) -> dict:
    done = [r for r in rows if "grasps" in r]
    sims = [s for r in done for s in r["simulated"]]
    total = sum(r["grasps"] for r in done)
    secs = sum(r["seconds"] for r in done)
    pen = np.array([s["penetration"] for s in sims]) if sims else np.zeros(0)
    mpen = np.array([s["mujoco_penetration"] for s in sims]) if sims else np.zeros(0)
    eps = np.array([s["epsilon"] for s in sims]) if sims else np.zeros(0)
    held = np.array([s["holds"] for s in sims], dtype=bool) if sims else np.zeros(0, dtype=bool)
    by_eps = []
    if len(eps):
        edges = np.quantile(eps, [0, 1 / 3, 2 / 3, 1])
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            sel = (eps >= lo) & (eps <= hi)
            by_eps.append({"epsilon": [float(lo), float(hi)], "grasps": int(sel.sum()),
                           "success": float(held[sel].mean()) if sel.any() else None})
    return {
        "objects_attempted": len(rows), "objects_with_grasps": sum(r["grasps"] > 0 for r in done),
        "objects_with_10_grasps_within_10_s": sum(r["grasps"] >= 10 and r["seconds"] <= 10 for r in done),
        "grasps": total, "simulated": len(sims), "held": int(held.sum()),
        "success_rate": float(held.mean()) if len(held) else None,
        "median_penetration_mm": float(np.median(pen) * 1e3) if len(pen) else None,
        "max_penetration_mm": float(pen.max() * 1e3) if len(pen) else None,
        "median_mujoco_penetration_mm": float(np.median(mpen) * 1e3) if len(mpen) else None,
        "median_seconds_per_object": float(np.median([r["seconds"] for r in done])) if done else None,
        "grasps_per_second_per_core": total / secs if secs else 0.0,
        "bodex_grasps_per_second_per_gpu": BODEX_PER_SECOND,
        "dexgraspnet_grasps_per_second_per_gpu": list(DEXGRASPNET_PER_SECOND),
        "success_by_epsilon_tercile": by_eps,
        "targets": {"success_rate": 0.8, "median_penetration_mm": 1.0, "grasps_per_object": 10,
                    "seconds_per_object": 10.0},
    }


def main(argv: list[str]) -> None:
    from polydactyl.io import write_json

    if len(argv) == 2 and argv[0] in HANDS and argv[1].endswith(".json"):  # a child: one hand, to a file
        write_json(argv[1], run_hand(argv[0]))
        return
    hands = argv or list(HANDS)
    # the objects' convex decompositions once (two processes), shared with every hand's process
    import pickle
    import tempfile
    from concurrent.futures import ProcessPoolExecutor

    pieces: dict = {}
    secs: dict[str, float] = {}
    with ProcessPoolExecutor(2) as ex:
        for label, p, dt in ex.map(_decompose, objects()):
            pieces.update(p)
            secs[label] = dt
    tmp = tempfile.mkdtemp(prefix="polydactyl-bench-")
    cache = os.path.join(tmp, "pieces.pkl")
    with open(cache, "wb") as fh:
        pickle.dump((pieces, secs), fh)
    print(f"decomposed {len(secs)} objects in {sum(secs.values()):.0f} s (CPU)", file=sys.stderr, flush=True)
    # one process per hand, two at a time (one core each); each writes its own results file
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
           "POLYDACTYL_BENCH_PIECES": cache}
    pending = list(hands)
    running: list[tuple[str, subprocess.Popen]] = []
    while pending or running:
        while pending and len(running) < 2:
            hname = pending.pop(0)
            out = RESULTS / f"hand_grasps_{hname}.json"
            running.append((hname, subprocess.Popen([sys.executable, __file__, hname, str(out)], env=env)))
        time.sleep(1.0)
        running = [(hname, p) for hname, p in running if p.poll() is None]
    # the summary of every hand measured so far (a hand's file is replaced when it is run again)
    results = {}
    for hname in HANDS:
        f = RESULTS / f"hand_grasps_{hname}.json"
        if f.exists():
            results[hname] = json.loads(f.read_text())
    write_json(RESULTS / "hand_grasps.json", {
        "benchmark": "hand_grasps", "machine": platform.processor() or platform.machine(),
        "python": platform.python_version(), "mu": 0.5, "fingers": 3,
        "per_hand_files": [f"hand_grasps_{h}.json" for h in results],
        "summary": {h: r.get("summary") for h, r in results.items()}})
    for h, r in results.items():
        print(h, json.dumps(r.get("summary"))[:600])


if __name__ == "__main__":
    main(sys.argv[1:])
