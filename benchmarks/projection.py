"""Polytope projection: our output-sensitive inner-hull method against brute-force vertex enumeration.

pypoman is not on the reachable package index and pycddlib only as a source distribution needing the GMP and
cddlib system libraries, so the issue's cdd/pypoman comparison cannot run here; the independent reference is
enumerating every vertex of the polytope (all n-subsets of constraints), projecting and taking the hull.
Random polytopes ``{y : A y <= 1}`` (unit rows) in n dimensions projected onto d, and the three-finger region
polytopes of a hexagonal prism. Run: ``python benchmarks/projection.py``; writes ``results/projection.json``.
"""

from __future__ import annotations

import itertools
import platform
import time
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial import ConvexHull

from polydactyl.io import write_json
from polydactyl.objects import Mesh
from polydactyl.regions import force_closure_regions, project_polytope, segment_polytope

HERE = Path(__file__).parent


def bounded(A, b):
    from scipy.optimize import linprog

    n = A.shape[1]
    return all(linprog(c, A_ub=A, b_ub=b, bounds=[(None, None)] * n, method="highs").status == 0
               for c in np.vstack([np.eye(n), -np.eye(n)]))


def brute(A, b, d):
    m, n = A.shape
    V = []
    for S in itertools.combinations(range(m), n):
        M = A[list(S)]
        if abs(np.linalg.det(M)) < 1e-12:
            continue
        y = np.linalg.solve(M, b[list(S)])
        if np.all(A @ y <= b + 1e-9):
            V.append(y[:d])
    return ConvexHull(np.array(V))


def main() -> None:
    rng = np.random.default_rng(7)
    rows = []
    for n, d, m in ((4, 2, 24), (5, 2, 28), (5, 3, 28), (6, 3, 24), (6, 4, 24)):
        while True:  # a bounded random polytope
            A = rng.normal(size=(m, n))
            A /= np.linalg.norm(A, axis=1, keepdims=True)
            b = np.ones(m)
            if bounded(A, b):
                break
        t = time.perf_counter()
        pr = project_polytope(A, b, range(d))
        ours = time.perf_counter() - t
        t = time.perf_counter()
        H = brute(A, b, d)
        ref = time.perf_counter() - t
        same = len(H.vertices) == len(pr.vertices) and abs(ConvexHull(pr.vertices).volume - H.volume) <= \
            1e-9 * H.volume
        rows.append({"n": n, "d": d, "m": m, "ours_s": ours, "lps": pr.lps, "facets": len(pr.A),
                     "vertices": len(pr.vertices), "brute_force_s": ref, "same": bool(same)})
        print(f"n={n} d={d} m={m}: ours {ours:.2f} s ({pr.lps} LPs, {len(pr.A)} facets, {len(pr.vertices)} "
              f"vertices), brute force {ref:.2f} s, same {same}", flush=True)
    tm = trimesh.creation.cylinder(radius=1.0, height=1.0, sections=6)
    mesh = Mesh.create(tm.vertices, tm.faces, repair=True)
    regions = []
    for reg in force_closure_regions(mesh, fingers=3, mu=0.3, top=5).results:
        A, b = segment_polytope(mesh, reg.facets, 0.3, (0, 0, 0))
        t = time.perf_counter()
        pr = project_polytope(A, b, range(4))
        regions.append({"facets": list(reg.facets), "seconds": time.perf_counter() - t, "lps": pr.lps,
                        "facets_out": len(pr.A), "vertices": len(pr.vertices)})
        print(f"hexagonal prism facets {list(reg.facets)}: region in (h, s1, s2, s3) with {len(pr.A)} "
              f"facets, {len(pr.vertices)} vertices, {pr.lps} LPs, {regions[-1]['seconds']:.2f} s",
              flush=True)
    write_json(HERE / "results" / "projection.json", {"machine": platform.processor() or platform.machine(),
                                                      "random": rows, "three_finger_regions": regions})


if __name__ == "__main__":
    main()
