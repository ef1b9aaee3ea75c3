"""Exact L1 Ferrari–Canny epsilon: polydactyl's hull vs scipy's ConvexHull (Qhull) vs Dex-Net's per-facet QP.

Same process, same inputs: 4-contact 3D grasps with 8-sided inscribed pyramids (32 primitive wrenches,
mu 0.5), contacts on a sphere with normals perturbed from radial (about half are force closure).

* ``qhull``: the usual method, the smallest facet offset of ``scipy.spatial.ConvexHull`` (0 if negative);
* ``dexnet``: Dex-Net's ``ferrari_canny_L1`` recipe: Qhull's facets, then per facet the min-norm point of the
  facet simplex by a cvxopt QP, the minimum over facets (slow reference, on fewer grasps);
* ``polydactyl``: ``pd.epsilon`` on the batch (closure LP first: non-closure grasps get 0 without a hull),
  and our hull alone on every grasp (``hull_all``, the like-for-like comparison with Qhull).

Agreement: relative difference to Qhull on every grasp Qhull finds positive; verdict (epsilon > 0) mismatches.
Run: ``python benchmarks/epsilon_throughput.py [--grasps 10000] [--dexnet-grasps 30]``.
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
from scipy.spatial import ConvexHull

import polydactyl as pd
from polydactyl._hull import hull_offsets_batch
from polydactyl.contact import as_contact_arrays
from polydactyl.io import write_json
from polydactyl.wrench import primitive_wrenches

RESULTS = Path(__file__).parent / "results"


def make_grasps(rng, b, k):
    p = rng.normal(size=(b, k, 3))
    p /= np.linalg.norm(p, axis=-1, keepdims=True)
    n = -p + 0.3 * rng.normal(size=p.shape)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return p, n


def qhull_eps(W):
    h = ConvexHull(W)
    return max(0.0, -float(h.equations[:, -1].max()))


def dexnet_eps(W):
    """Dex-Net's recipe (gqcnn/dex-net PointGraspMetrics3D.ferrari_canny_L1): hull, QP per facet."""
    import cvxopt

    cvxopt.solvers.options["show_progress"] = False
    h = ConvexHull(W)
    if np.any(h.equations[:, -1] > 0):  # origin outside
        return 0.0
    best = np.inf
    for s in h.simplices:
        V = W[s].T  # (D, m)
        m = V.shape[1]
        G = V.T @ V
        res = cvxopt.solvers.qp(
            cvxopt.matrix(2 * G + 1e-12 * np.eye(m)), cvxopt.matrix(np.zeros(m)),
            cvxopt.matrix(-np.eye(m)), cvxopt.matrix(np.zeros(m)),
            cvxopt.matrix(np.ones((1, m))), cvxopt.matrix(np.ones(1)),
        )
        lam = np.array(res["x"]).ravel()
        best = min(best, float(np.linalg.norm(V @ lam)))
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--grasps", type=int, default=10000)
    ap.add_argument("--dexnet-grasps", type=int, default=30)
    args = ap.parse_args()
    rng = np.random.default_rng(2026)
    p, n = make_grasps(rng, args.grasps, 4)
    W = primitive_wrenches(as_contact_arrays(p, n, 0.5), "pyramid:8").wrenches
    # warm up (numba compilation is not part of the measurement)
    pd.epsilon(p[:4], n[:4], 0.5)
    hull_offsets_batch(W[:4])

    t = time.perf_counter()
    ours = pd.epsilon(p, n, 0.5)
    t_ours = (time.perf_counter() - t) / args.grasps
    t = time.perf_counter()
    _, off_all, _, _, _ = hull_offsets_batch(W)
    t_hull_all = (time.perf_counter() - t) / args.grasps
    closure = np.asarray(ours.closure)
    idx_c = np.flatnonzero(closure)
    t = time.perf_counter()
    hull_offsets_batch(W[idx_c])
    t_hull_closure = (time.perf_counter() - t) / len(idx_c)

    t = time.perf_counter()
    ref = np.array([qhull_eps(w) for w in W])
    t_qhull = (time.perf_counter() - t) / args.grasps
    t = time.perf_counter()
    for b in idx_c[:1000]:
        qhull_eps(W[b])
    t_qhull_closure = (time.perf_counter() - t) / min(1000, len(idx_c))

    # one grasp per call, as a user calls pd.epsilon (validation, the closure LP, the nearest facet)
    one = idx_c[:300]
    pd.epsilon(p[one[0]], n[one[0]], 0.5)
    t = time.perf_counter()
    for b in one:
        pd.epsilon(p[b], n[b], 0.5)
    t_one = (time.perf_counter() - t) / len(one)
    t = time.perf_counter()
    for b in one:
        qhull_eps(W[b])
    t_one_qhull = (time.perf_counter() - t) / len(one)

    nd = args.dexnet_grasps
    t = time.perf_counter()
    dex = np.array([dexnet_eps(W[b]) for b in idx_c[:nd]])
    t_dex = (time.perf_counter() - t) / nd

    val = np.asarray(ours.value)
    # Qhull reports rounding noise (~1e-17) as a positive epsilon on grasps that are exactly on the closure
    # boundary (antipodal pairs plus a contact that cannot help); our decision calls those boundary, value 0.
    fc = pd.force_closure(p, n, 0.5, cone="pyramid:8")
    boundary = np.asarray(fc.boundary)
    noise = 1e-12
    pos = ref > noise
    rel = np.abs(val[pos] - ref[pos]) / ref[pos]
    rel_hull = np.abs(np.maximum(off_all[pos], 0) - ref[pos]) / ref[pos]
    dex_rel = np.abs(dex - ref[idx_c[:nd]]) / ref[idx_c[:nd]]
    mismatch = int(np.sum(((val > 0) != pos) & ~boundary))
    boundary_cases = int(np.sum(((val > 0) != (ref > 0)) & boundary))
    out = {
        "benchmark": "epsilon_throughput",
        "machine": {"python": platform.python_version(), "cores_used": 1,
                    "processor": platform.processor() or platform.machine()},
        "case": "4 contacts x 8-sided inscribed pyramids = 32 primitive wrenches in R^6, mu 0.5",
        "grasps": args.grasps,
        "closure_fraction": float(closure.mean()),
        "seconds_per_grasp": {
            "polydactyl_epsilon_mixed": t_ours,
            "polydactyl_hull_every_grasp": t_hull_all,
            "polydactyl_hull_closure_grasps": t_hull_closure,
            "qhull_every_grasp": t_qhull,
            "qhull_closure_grasps": t_qhull_closure,
            "dexnet_qp_closure_grasps": t_dex,
        },
        "speedup_vs_qhull": {
            "epsilon_api_mixed": t_qhull / t_ours,
            "hull_every_grasp": t_qhull / t_hull_all,
            "hull_closure_grasps": t_qhull_closure / t_hull_closure,
        },
        "speedup_vs_dexnet_closure_grasps": t_dex / t_hull_closure,
        "one_grasp_per_call": {"polydactyl_epsilon_ms": t_one * 1e3, "qhull_ms": t_one_qhull * 1e3,
                               "speedup": t_one_qhull / t_one, "grasps": len(one),
                               "target_ms": 0.4},
        "agreement": {
            "max_relative_difference_epsilon_api": float(rel.max()) if len(rel) else 0.0,
            "max_relative_difference_hull": float(rel_hull.max()) if len(rel_hull) else 0.0,
            "grasps_above_1e-9_relative": int(np.sum(rel > 1e-9)),
            "compared_on": f"grasps with qhull epsilon > {noise:g} (relative differences)",
            "verdict_mismatches_off_boundary": mismatch,
            "boundary_grasps_where_qhull_reports_rounding_noise": boundary_cases,
            "boundary_grasps": int(boundary.sum()),
            "dexnet_max_relative_difference": float(dex_rel.max()) if nd else 0.0,
            "dexnet_grasps": nd,
        },
    }
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "epsilon_throughput.json", out)
    for k, v in out["seconds_per_grasp"].items():
        print(f"{k:36s} {v * 1e3:9.3f} ms")
    print("speedups", {k: round(v, 1) for k, v in out["speedup_vs_qhull"].items()},
          "vs dexnet", round(out["speedup_vs_dexnet_closure_grasps"], 1))
    print("agreement", out["agreement"])


if __name__ == "__main__":
    main()
