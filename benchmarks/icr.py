"""Independent contact regions (polydactyl.icr): time and size against mesh size, against Ponce et al.'s
regions where both apply, and against growing regions by sampling at equal time.

1. Scaling: icospheres of 320 to 81,920 faces (10^2.5 to 10^5) and a box; the planner's best 3-finger grasp at
   mu 0.5 (same seed); time of one region set, area fraction, worst-case epsilon; 10,000 sampled grasps
   checked with the exact decision.
2. Ponce et al. 1993: on the octahedron and the tetrahedron (4 fingers), their best region set (time of the
   whole facet-tuple search) against ICR grown around that set's centre grasp: areas, and whether one
   contains the other (every patch corner inside the other method's region of the same finger).
3. Sampling baseline (the usual way to get regions without a certificate): grow each region face by face
   over the mesh adjacency, accepting a face when S random grasps with that contact on it (the other
   contacts in their current regions) are all force closure; given the same time as ICR and 20x more.
   Then 10,000 grasps from its regions are checked: the share that is not force closure is what the lack of
   a certificate costs.

Writes ``results/icr.json``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import polydactyl as pd
from polydactyl.icr import _locate_mesh, _mesh_adjacency, icr

HERE = Path(__file__).parent
MU = 0.5
CONE = "pyramid:8"


def _closure_rate(P, N, mu):
    return float(pd.force_closure(P, N, mu, cone=CONE).closure.mean())


def scaling(samples: int) -> list[dict]:
    rows = []
    for spec in ["box:2,1,1", "icosphere:2", "icosphere:3", "icosphere:4", "icosphere:5", "icosphere:6"]:
        o = pd.load(spec)
        g = pd.plan(o, 3, MU, budget=2.0, top=1, seed=0).best
        icr(o, g, mu=MU)  # warm
        t0 = time.perf_counter()
        res = icr(o, g, mu=MU)
        dt = time.perf_counter() - t0
        P, N = res.sample(samples)
        rows.append({"object": spec, "faces": int(len(o.faces)), "seconds": dt, "fraction": res.fraction,
                     "faces_per_region": [int(len(r.faces)) for r in res.regions],
                     "epsilon": res.epsilon, "worst_case_epsilon": res.worst_case_epsilon,
                     "sampled_closure": _closure_rate(P, N, MU), "samples": samples})
        print(f"{spec:12s} {len(o.faces):7d} faces: {dt * 1000:8.1f} ms, {100 * res.fraction:6.2f}% of the "
              f"surface, faces/region {rows[-1]['faces_per_region']}, sampled closure "
              f"{rows[-1]['sampled_closure']:.4f}")
    return rows


def _poly_area(p):
    s = np.zeros(3)
    for b, c in zip(p[1:-1], p[2:], strict=True):
        s += np.cross(b - p[0], c - p[0])
    return float(0.5 * np.linalg.norm(s))


def _inside(x, poly, normal, tol=1e-9):
    """Is ``x`` in the convex planar polygon ``poly`` (3D)?"""
    if abs(float(np.dot(x - poly[0], normal))) > 1e-7:
        return False
    n = len(poly)
    signs = [float(np.dot(np.cross(poly[(k + 1) % n] - poly[k], x - poly[k]), normal)) for k in range(n)]
    return all(s >= -tol for s in signs) or all(s <= tol for s in signs)


def versus_ponce(samples: int) -> list[dict]:
    from polydactyl.regions import force_closure_regions

    rows = []
    for spec, mu in (("octahedron", 0.2), ("octahedron", 0.3), ("tetrahedron", 0.6), ("box:2,1,1", 0.5)):
        o = pd.load(spec)
        t0 = time.perf_counter()
        pr = force_closure_regions(o, fingers=4, mu=mu, top=1)
        t_ponce = time.perf_counter() - t0
        if not pr.results:
            g = pd.plan(o, 4, mu, budget=2.0, top=1, seed=0).best
            t0 = time.perf_counter()
            res = icr(o, g, mu=mu)
            t_icr = time.perf_counter() - t0
            P, N = res.sample(samples)
            rows.append({"object": spec, "mu": mu, "ponce_seconds": t_ponce, "ponce": None,
                         "reason": pr.reason, "icr_seconds": t_icr,
                         "icr_area": [r.measure for r in res.regions],
                         "icr_fraction": res.fraction, "icr_sampled_closure": _closure_rate(P, N, mu)})
            print(f"{spec} mu {mu}: Ponce et al. find no region ({pr.reason}); ICR around the planner's best "
                  f"grasp: {100 * res.fraction:.2f}% of the surface in {t_icr * 1000:.0f} ms")
            continue
        best = pr.results[0]
        t0 = time.perf_counter()
        res = icr(o, {**best.grasp(), "mu": mu}, mu=mu)
        t_icr = time.perf_counter() - t0
        ponce_area = [float(_poly_area(p)) if len(p) > 2 else 0.0 for p in best.patches]
        icr_area = [r.measure for r in res.regions]
        pairs = list(enumerate(zip(best.patches, res.regions, strict=True)))
        p_in_i = all(any(_inside(c, piece, n)
                         for piece, n in zip(r.pieces, res.stats["piece_normals"][i], strict=True))
                     for i, (patch, r) in pairs for c in patch)
        i_in_p = all(_inside(v, patch, best.normals[i])
                     for i, (patch, r) in pairs for piece in r.pieces for v in piece)
        P, N = res.sample(samples)
        Pp = best.sample(samples, seed=1)
        Np = np.broadcast_to(best.normals, Pp.shape)
        rows.append({"object": spec, "mu": mu, "ponce_seconds": t_ponce, "icr_seconds": t_icr,
                     "ponce_area": ponce_area, "icr_area": icr_area,
                     "ponce_inside_icr": bool(p_in_i), "icr_inside_ponce": bool(i_in_p),
                     "icr_sampled_closure": _closure_rate(P, N, mu),
                     "ponce_sampled_closure": _closure_rate(Pp, Np, mu)})
        print(f"{spec} mu {mu}: Ponce {t_ponce:.2f} s, areas {np.round(ponce_area, 4).tolist()}; "
              f"ICR {t_icr * 1000:.0f} ms, areas {np.round(icr_area, 4).tolist()}; Ponce inside ICR "
              f"{p_in_i}, ICR inside Ponce {i_in_p}")
    return rows


def sampling_baseline(o, grasp, mu, seconds: float, per_face: int, seed: int = 0) -> dict:
    """Grow regions by sampling: accept a face when ``per_face`` random grasps with it are force closure."""
    rng = np.random.default_rng(seed)
    V, F = np.asarray(o.vertices), np.asarray(o.faces)
    normals = np.asarray(o.inward_normals)
    adj = _mesh_adjacency(F)
    P0, N0 = np.asarray(grasp.points), np.asarray(grasp.normals)
    regions = [[_locate_mesh(V, F, normals, p, n)] for p, n in zip(P0, N0, strict=True)]
    frontier = [list(adj[r[0]]) for r in regions]
    seen = [set(r) for r in regions]
    area = np.asarray(o.face_areas)

    def draw(faces, m):
        f = rng.choice(faces, size=m, p=area[faces] / area[faces].sum())
        u, v = rng.random((2, m))
        flip = u + v > 1
        u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
        tri = V[F[f]]
        pts = tri[:, 0] + u[:, None] * (tri[:, 1] - tri[:, 0]) + v[:, None] * (tri[:, 2] - tri[:, 0])
        return pts, normals[f]

    t0 = time.perf_counter()
    checked = 0
    while time.perf_counter() - t0 < seconds and any(frontier):
        for i in range(len(regions)):
            if not frontier[i] or time.perf_counter() - t0 >= seconds:
                continue
            f = frontier[i].pop(0)
            if f in seen[i]:
                continue
            seen[i].add(f)
            P = np.empty((per_face, len(regions), 3))
            N = np.empty_like(P)
            for j, r in enumerate(regions):
                P[:, j], N[:, j] = draw([f] if j == i else r, per_face)
            checked += per_face
            if pd.force_closure(P, N, mu, cone=CONE).closure.all():
                regions[i].append(f)
                frontier[i].extend(h for h in adj[f] if h not in seen[i])
    total = float(area.sum())
    P = np.empty((10_000, len(regions), 3))
    N = np.empty_like(P)
    for j, r in enumerate(regions):
        P[:, j], N[:, j] = draw(r, 10_000)
    return {"seconds": seconds, "fraction": float(sum(area[r].sum() for r in regions) / total),
            "grasps_checked": checked, "faces_per_region": [len(r) for r in regions],
            "not_closure_share": 1.0 - _closure_rate(P, N, mu)}


def versus_sampling() -> list[dict]:
    rows = []
    for spec in ["icosphere:4", "icosphere:5"]:
        o = pd.load(spec)
        g = pd.plan(o, 3, MU, budget=2.0, top=1, seed=0).best
        t0 = time.perf_counter()
        res = icr(o, g, mu=MU)
        t = time.perf_counter() - t0
        row = {"object": spec, "icr_seconds": t, "icr_fraction": res.fraction,
               "icr_faces_per_region": [int(len(r.faces)) for r in res.regions]}
        for factor in (1, 20):
            b = sampling_baseline(o, g, MU, factor * t, per_face=50)
            row[f"sampling_{factor}x"] = b
            print(f"{spec}: ICR {t * 1000:.0f} ms, {100 * res.fraction:.2f}%; sampling at {factor}x time: "
                  f"{100 * b['fraction']:.2f}%, {b['grasps_checked']} grasps checked, "
                  f"{100 * b['not_closure_share']:.2f}% of its grasps not force closure")
        rows.append(row)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--samples", type=int, default=10_000)
    ap.add_argument("--out", default=str(HERE / "results" / "icr.json"))
    args = ap.parse_args()
    doc = {"benchmark": "icr", "mu": MU, "cone": CONE, "scaling": scaling(args.samples),
           "ponce": versus_ponce(args.samples), "sampling": versus_sampling()}
    Path(args.out).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
