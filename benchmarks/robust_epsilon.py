"""Robustness labels and negatives: their cost per grasp, beside Dex-Net's recipe, on one core.

* **Robust epsilon** (``pd.robust_epsilon``, 100 perturbations per grasp, the default ``Perturbation``): the
  planner's 5 best 3- and 4-finger grasps (mu 0.5, 8-edge pyramids) on objects at their own size: a box, the
  duck (``pybullet_data/duck_vhacd``'s mesh) and five ``random_urdfs``. Reported: perturbed evaluations per
  second for the whole call (draws, finger lines cast on the mesh, exact batched epsilons) and the share the
  epsilons take.
* **Dex-Net's recipe** for the same draws: each perturbed grasp's epsilon by Dex-Net's
  ``ferrari_canny_L1`` (Qhull's facets, then a cvxopt QP per facet for its min-norm point;
  ``epsilon_throughput.dexnet_eps``) and by Qhull alone (its lower bound), on a subset of the draws; the
  values are compared with ours.
* **Certified tolerances** (``pd.certified_tolerances``): seconds per grasp.
* **Negatives** (``dataset --negatives 2``, tasks grips, plan:3, antipodal, poses): negatives per second (the
  seconds the labeller spends on them, recorded per row), and their reasons.

Run: ``python benchmarks/robust_epsilon.py [--samples 100] [--dexnet-draws 20]``; writes
``results/robust_epsilon.json``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np

import polydactyl as pd
from epsilon_throughput import dexnet_eps, qhull_eps
from polydactyl.contact import as_contact_arrays
from polydactyl.io import write_json
from polydactyl.wrench import primitive_wrenches

RESULTS = Path(__file__).parent / "results"


def objects() -> list[tuple[str, str]]:
    import pybullet_data

    d = Path(pybullet_data.getDataPath())
    out = [("box:2,1,0.5", "box:2,1,0.5"), ("duck", str(d / "duck_vhacd.urdf"))]
    out += [(f"random_urdfs/{i:03d}", str(d / "random_urdfs" / f"{i:03d}" / f"{i:03d}.urdf"))
            for i in (0, 3, 7, 12, 21)]
    return out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=100)
    ap.add_argument("--dexnet-draws", type=int, default=20)
    ap.add_argument("--negatives-only", action="store_true",
                    help="Measure the negatives again, keeping the robust-epsilon rows of the results file.")
    args = ap.parse_args()
    S = args.samples
    warm = pd.load("box:2,1,0.5")
    g0 = pd.plan(warm, 3, 0.5, top=1, evaluations=300).best
    pd.robust_epsilon(warm, g0.points, g0.normals, 0.5, samples=4)  # compile outside the measurement
    pd.certified_tolerances(warm, g0.points, g0.normals, 0.5)
    rows = []
    if args.negatives_only:
        import json

        rows = json.loads((RESULTS / "robust_epsilon.json").read_text(encoding="utf-8"))["rows"]
    for name, src in [] if args.negatives_only else objects():
        o = pd.load(src)
        for k in (3, 4):
            pl = pd.plan(o, k, 0.5, top=5, seed=0)
            P = np.stack([g.points for g in pl.grasps])
            N = np.stack([g.normals for g in pl.grasps])
            t = time.perf_counter()
            r = pd.robust_epsilon(o, P, N, 0.5, samples=S, seed=0)
            t_all = time.perf_counter() - t
            t = time.perf_counter()
            d = pd.perturb(o, P, N, 0.5, samples=S, seed=0)
            t_draws = time.perf_counter() - t
            # Dex-Net's recipe on the first grasp's first valid draws (same wrenches, frame and pyramids)
            v = np.flatnonzero(d.valid[0])[: args.dexnet_draws]
            ours = r.values[0, v]
            Q = d.points[0, v] - d.com_shift[0, v, None]
            mus = np.repeat(d.mu[0, v, None], k, axis=1)
            W = primitive_wrenches(as_contact_arrays(Q, d.normals[0, v], mus), "pyramid:8",
                                   torque_reference=o.centroid, torque_scale=o.largest_radius).wrenches
            t = time.perf_counter()
            dex = np.array([dexnet_eps(w) for w in W])
            t_dex = (time.perf_counter() - t) / max(1, len(v))
            t = time.perf_counter()
            qh = np.array([qhull_eps(w) for w in W])
            t_qh = (time.perf_counter() - t) / max(1, len(v))
            pos = qh > 1e-9
            t = time.perf_counter()
            tols = [pd.certified_tolerances(o, P[i], N[i], 0.5) for i in range(len(P))]
            t_tol = (time.perf_counter() - t) / len(P)
            per_eval = t_all / (len(P) * S)
            rows.append({
                "object": name, "faces": int(len(o.faces)), "fingers": k, "grasps": int(len(P)),
                "samples": S, "evaluations_per_second": 1.0 / per_eval,
                "draw_share": t_draws / t_all,
                "nominal_epsilon": np.asarray(r.nominal).tolist(), "robust_mean": np.asarray(r.mean).tolist(),
                "closure_probability": np.asarray(r.closure_probability).tolist(),
                "dexnet_ms_per_evaluation": 1e3 * t_dex, "qhull_ms_per_evaluation": 1e3 * t_qh,
                "ours_ms_per_evaluation": 1e3 * per_eval,
                "speedup_vs_dexnet": t_dex / per_eval, "speedup_vs_qhull": t_qh / per_eval,
                "max_rel_diff_vs_qhull": float(np.max(np.abs(ours[pos] - qh[pos]) / qh[pos])) if pos.any()
                else 0.0,
                "max_rel_diff_vs_dexnet": float(np.max(np.abs(ours[pos] - dex[pos]) / qh[pos])) if pos.any()
                else 0.0,
                "tolerances_seconds_per_grasp": t_tol,
                "contact_radius_median": float(np.median(np.concatenate(
                    [t_.contact_radius for t_ in tols if t_.contact_radius is not None]))),
                "mu_min": [t_.mu_min for t_ in tols],
            })
            print(f"{name:18s} k={k}: {1 / per_eval:8.0f} evaluations/s "
                  f"(draws {100 * t_draws / t_all:.0f}%), "
                  f"Dex-Net {1e3 * t_dex:.1f} ms/evaluation ({t_dex / per_eval:.0f}x), "
                  f"tolerances {1e3 * t_tol:.0f} ms/grasp", flush=True)
    # negatives, from the dataset's labeller
    from polydactyl.dataset import DatasetOptions, label_object

    neg_rows = []
    neg_opt = DatasetOptions(tasks=("grips", "plan:3", "antipodal", "poses"), negatives=2)
    label_object(objects()[1][1], neg_opt)  # compile outside the measurement
    for name, src in objects()[1:]:
        res = label_object(src, neg_opt)
        negs = [g for g in res["grasps"] if g["label"] == "negative"]
        reasons = {r: sum(g["reason"] == r for g in negs) for r in pd.dataset.NEGATIVE_REASONS}
        neg_rows.append({"object": name, "negatives": len(negs), "seconds": sum(g["seconds"] for g in negs),
                         "task_errors": res["object"].get("task_errors"), "reasons": reasons,
                         "sampling": {s_: sum(g["sampling"] == s_ for g in negs)
                                      for s_ in ("near_miss", "random", "refused_pose")}})
        print(f"{name:18s} {len(negs)} negatives in {neg_rows[-1]['seconds']:.2f} s", flush=True)
    n_neg = sum(r["negatives"] for r in neg_rows)
    extra = sum(r["seconds"] for r in neg_rows)
    eps_rate = [r["evaluations_per_second"] for r in rows]
    by_k = {str(k): float(np.median([r["evaluations_per_second"] for r in rows if r["fingers"] == k]))
            for k in (3, 4)}
    out = {
        "benchmark": "robust_epsilon",
        "machine": {"python": platform.python_version(), "cores_used": 1,
                    "processor": platform.processor() or platform.machine()},
        "perturbation": pd.Perturbation().to_dict(), "samples_per_grasp": S,
        "rows": rows,
        "evaluations_per_second": {"min": min(eps_rate), "median": float(np.median(eps_rate)),
                                   "max": max(eps_rate),
                                   "by_fingers": by_k},
        "target_evaluations_per_second": 10_000,
        "negatives": {"rows": neg_rows, "negatives_per_second": n_neg / extra},
    }
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "robust_epsilon.json", out)
    print(f"median {out['evaluations_per_second']['median']:.0f} evaluations/s; "
          f"negatives {out['negatives']['negatives_per_second']:.1f}/s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
