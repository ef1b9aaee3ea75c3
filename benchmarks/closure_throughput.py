"""Batched force-closure decisions: polydactyl vs HiGHS (linprog and a reused highspy model) vs qhull.

Same process, same inputs: 3- and 4-contact 3D grasps with 8-sided inscribed friction pyramids (24 and 32
primitive wrenches), contacts on a sphere with normals perturbed from radial (about 10-30% closure).
Peers decide one grasp at a time (that is how they are used); we decide the batch. Verdicts are compared
with the linprog reference on every grasp; disagreements are counted separately for grasps our result
marks ``boundary`` (allowed) and the rest (must be zero).

A second part times exact friction cones (``cone="exact"``, the default) on the same kind of grasps:
the SOCP for every grasp (``margin=True``) against ``margin=False``, where the inscribed and circumscribed
pyramids settle most grasps and only the rest go to the SOCP; verdicts are compared grasp by grasp.

Run: ``python benchmarks/closure_throughput.py [--grasps 10000] [--peer-grasps 1000] [--exact-grasps 4000]``;
results go to ``benchmarks/results/closure_throughput.json``.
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
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

import polydactyl as pd
from polydactyl.contact import as_contact_arrays
from polydactyl.io import write_json
from polydactyl.wrench import primitive_wrenches

RESULTS = Path(__file__).parent / "results"


def make_grasps(rng, b, k):
    p = rng.normal(size=(b, k, 3))
    n = -p / np.linalg.norm(p, axis=-1, keepdims=True)
    n = n + 0.5 * rng.normal(size=n.shape)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return p, n


def standard_lp(W):
    """max t s.t. W^T a = 0, sum a = 1, a_i >= t (the LP every peer solves); returns t*."""
    N, D = W.shape
    c = np.zeros(N + 1)
    c[-1] = -1.0
    A_eq = np.zeros((D + 1, N + 1))
    A_eq[:D, :N] = W.T
    A_eq[D, :N] = 1.0
    b_eq = np.zeros(D + 1)
    b_eq[D] = 1.0
    A_ub = np.hstack([-np.eye(N), np.ones((N, 1))])
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(N), A_eq=A_eq, b_eq=b_eq,
                  bounds=[(None, None)] * (N + 1), method="highs")
    return -res.fun if res.status == 0 else -np.inf


def highspy_runner(N, D):
    """A reused Highs object; the LP's sparsity pattern is built once, only the values change."""
    import highspy

    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    # tuned for many tiny LPs: presolve costs more than it saves at this size
    h.setOptionValue("presolve", "off")
    inf = highspy.kHighsInf
    lp = highspy.HighsLp()
    lp.num_col_ = N + 1
    lp.num_row_ = D + 1 + N
    lp.col_cost_ = np.r_[np.zeros(N), -1.0]
    lp.col_lower_ = np.full(N + 1, -inf)
    lp.col_upper_ = np.full(N + 1, inf)
    # rows: D balance rows, one sum row, N rows a_i - t >= 0
    lp.row_lower_ = np.r_[np.zeros(D), 1.0, np.zeros(N)]
    lp.row_upper_ = np.r_[np.zeros(D), 1.0, np.full(N, inf)]
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    idx = np.concatenate([np.r_[np.arange(D + 1), D + 1 + j] for j in range(N)] + [D + 1 + np.arange(N)])
    lp.a_matrix_.start_ = np.r_[np.arange(N + 1) * (D + 2), N * (D + 2) + N].astype(np.int32)
    lp.a_matrix_.index_ = idx.astype(np.int32)
    vals = np.empty((N, D + 2))
    vals[:, D:] = 1.0
    tail = -np.ones(N)

    def solve(W):
        vals[:, :D] = W
        lp.a_matrix_.value_ = np.concatenate([vals.ravel(), tail])
        h.passModel(lp)
        h.run()
        if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
            return -np.inf
        return -h.getInfo().objective_function_value

    return solve


def qhull_closure(W):
    """0 strictly inside conv W (qhull facets: normal . x + offset <= 0 inside)."""
    try:
        hull = ConvexHull(W)
    except QhullError:
        return False
    return bool(np.all(hull.equations[:, -1] < 0))


def rate(fn, items):
    t0 = time.perf_counter()
    out = [fn(x) for x in items]
    return len(items) / (time.perf_counter() - t0), out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--grasps", type=int, default=10000)
    ap.add_argument("--peer-grasps", type=int, default=1000)
    ap.add_argument("--exact-grasps", type=int, default=4000)
    ap.add_argument("--socp-grasps", type=int, default=400, help="grasps timed on the SOCP-for-all path")
    ap.add_argument("--out", default=str(RESULTS / "closure_throughput.json"))
    args = ap.parse_args()
    rng = np.random.default_rng(2026)
    results = {
        "benchmark": "batched force-closure decisions, 3D, 8-sided inscribed pyramids",
        "machine": {"python": platform.python_version(), "processor": platform.machine(),
                    "cores_used": 1, "numpy": np.__version__},
        "cases": [],
    }
    pd.force_closure(*make_grasps(rng, 4, 3), mu=0.5, cone="pyramid:8")  # compile / load the cache
    for k in (3, 4):
        p, n = make_grasps(rng, args.grasps, k)
        best = 0.0
        for _ in range(3):
            t0 = time.perf_counter()
            res = pd.force_closure(p, n, mu=0.5, cone="pyramid:8")
            best = max(best, args.grasps / (time.perf_counter() - t0))
        W = primitive_wrenches(as_contact_arrays(p, n, 0.5), "pyramid:8").wrenches
        m = args.peer_grasps
        r_lp, _ = rate(standard_lp, list(W[:m]))
        try:
            hs = highspy_runner(W.shape[1], W.shape[2])
        except ImportError:
            hs = None
        r_hs, t_hs = rate(hs, list(W[:m])) if hs is not None else (None, None)
        r_qh, qh = rate(qhull_closure, list(W[:m]))
        # verdict agreement with the linprog reference on every grasp
        t_ref = np.array([standard_lp(w) for w in W])
        ref_closure = t_ref > 1e-9
        diff = ref_closure != res.closure
        qh_diff = np.array(qh) != res.closure[:m]
        if t_hs is not None:  # the highspy model solves the same LP: same optimum
            hs_gap = float(np.nanmax(np.abs(np.array(t_hs) - t_ref[:m])))
        else:
            hs_gap = None
        peers = {"scipy.linprog(highs)": r_lp, "highspy passModel": r_hs, "qhull ConvexHull": r_qh}
        best_peer = max(v for v in peers.values() if v is not None)
        case = {
            "contacts": k,
            "primitive_wrenches": int(W.shape[1]),
            "grasps": args.grasps,
            "closure_fraction": float(res.closure.mean()),
            "boundary_count": int(res.boundary.sum()),
            "polydactyl_batch_per_s": best,
            "peers_per_s": peers,
            "peer_grasps_timed": m,
            "speedup_vs_best_peer": best / best_peer,
            "verdict_mismatches_vs_linprog_outside_boundary": int((diff & ~res.boundary).sum()),
            "verdict_mismatches_vs_linprog_on_boundary": int((diff & res.boundary).sum()),
            "qhull_mismatches_outside_boundary": int((qh_diff & ~res.boundary[:m]).sum()),
            "highspy_vs_linprog_max_t_gap": hs_gap,
        }
        results["cases"].append(case)
        print(f"k={k}: ours {best:,.0f}/s | linprog {r_lp:,.0f}/s | highspy "
              f"{(r_hs or 0):,.0f}/s | qhull {r_qh:,.0f}/s | x{case['speedup_vs_best_peer']:.1f} "
              f"vs best | mismatches outside boundary "
              f"{case['verdict_mismatches_vs_linprog_outside_boundary']} "
              f"(boundary {case['boundary_count']})")
    results["exact_cones"] = exact_cones(rng, args.exact_grasps, args.socp_grasps)
    write_json(args.out, results)
    print(f"wrote {args.out}")


def exact_cones(rng, grasps, socp_grasps):
    """Exact cones: the SOCP for every grasp vs margin=False (pyramids first), same grasps, same process."""
    out = []
    pd.force_closure(*make_grasps(rng, 4, 4), mu=0.5, margin=False)  # compile / load the cache
    for k in (3, 4):
        p, n = make_grasps(rng, grasps, k)
        t0 = time.perf_counter()
        fast = pd.force_closure(p, n, mu=0.5, margin=False)
        t_fast = (time.perf_counter() - t0) / grasps
        ins = pd.force_closure(p, n, mu=0.5, cone="pyramid:8")
        cir = pd.force_closure(p, n, mu=0.5, cone="pyramid:8:circumscribed")
        t0 = time.perf_counter()
        ex = pd.force_closure(p, n, mu=0.5)  # every grasp through the SOCP: the reference verdicts
        t_all = (time.perf_counter() - t0) / grasps
        m = min(socp_grasps, grasps)
        t0 = time.perf_counter()
        pd.force_closure(p[:m], n[:m], mu=0.5)
        t_socp = (time.perf_counter() - t0) / m
        ok = ~ins.boundary & ~cir.boundary & ~ex.boundary
        case = {
            "contacts": k,
            "grasps": grasps,
            "closure_fraction": float(ex.closure.mean()),
            "socp_us_per_grasp": t_all * 1e6,
            "socp_us_per_grasp_small_batch": t_socp * 1e6,
            "margin_false_us_per_grasp": t_fast * 1e6,
            "speedup": t_all / t_fast,
            "solved_by_socp": int(np.isfinite(fast.margin).sum()),
            "pyramids_8_agree": float((ins.closure == cir.closure).mean()),
            "bracket_exceptions": int(((ins.closure & ~ex.closure) | (ex.closure & ~cir.closure))[ok].sum()),
            "verdict_mismatches": int((fast.closure != ex.closure).sum()),
            "equilibrium_mismatches": int((fast.equilibrium != ex.equilibrium).sum()),
            "boundary_mismatches": int((fast.boundary != ex.boundary).sum()),
        }
        out.append(case)
        print(f"exact k={k}: SOCP {case['socp_us_per_grasp']:.0f} us/grasp | margin=False "
              f"{case['margin_false_us_per_grasp']:.1f} us/grasp (x{case['speedup']:.0f}; "
              f"{case['solved_by_socp']} of {grasps} to the SOCP) | 8-edge pyramids agree "
              f"{100 * case['pyramids_8_agree']:.1f}% | mismatches {case['verdict_mismatches']}")
    return out


if __name__ == "__main__":
    main()
