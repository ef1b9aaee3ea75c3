"""Polytope projection side by side: ours (outer cuts; inner hull up to 4-D) against cdd and pypoman.

The same polytopes go to every method in one process:

* ``cdd`` — pycddlib's own projection: block (Fourier-Motzkin) elimination, redundancy removal, then H to V;
* ``pypoman`` — ``pypoman.project_polytope`` (its cdd route: every vertex of the lifted polytope, projected;
  it returns a superset of the vertices and no H-representation), plus cdd's V to H on those points where
  that finishes;
* brute force (every n-subset of rows) for the small random polytopes, and qhull on pypoman's points (the
  projected vertices of the lifted polytope, a superset of the projection's vertices) up to 5-D.

Times are the best of three runs for anything under half a second. "Same" means: the same facets (unit
rows, to 1e-6) and the same vertices (to 1e-6) as cdd, and pypoman's points inside our H-representation
with every one of our vertices among them.

Cases: random polytopes ``{y : A y <= 1}`` in n dimensions projected onto d; the three-finger region
polytopes of a hexagonal prism (onto 4); the four-finger Ponce regions onto all 8 contact parameters.
Install the references with ``pip install pycddlib-standalone cvxopt && pip install --no-deps pypoman``
(pypoman's metadata asks for ``pycddlib``, whose wheel needs the cddlib system library; the standalone
build provides the same ``cdd`` module). Run: ``python benchmarks/projection.py [--big]``; writes
``results/projection.json``. ``--big`` adds the icosahedron quadruple with 8-sided pyramids.
"""

from __future__ import annotations

import itertools
import platform
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, cKDTree

from polydactyl.io import write_json
from polydactyl.objects import Mesh, load
from polydactyl.polytope import project_polytope
from polydactyl.regions import force_closure_regions, region_polytope, segment_polytope

HERE = Path(__file__).parent


def timed(fn):
    """(result, seconds): the best of three runs when one takes under half a second (warm caches)."""
    t = time.perf_counter()
    out = fn()
    best = time.perf_counter() - t
    if best < 0.5:
        for _ in range(2):
            t = time.perf_counter()
            out = fn()
            best = min(best, time.perf_counter() - t)
    return out, best


def bounded(A, b):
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


def same_points(P, Q, tol=1e-6):
    """The same point sets: every point of each has one of the other within tol (max norm)."""
    if len(P) != len(Q):
        return False
    return bool(cKDTree(Q).query(P, p=np.inf)[0].max() < tol and cKDTree(P).query(Q, p=np.inf)[0].max() < tol)


def run_cdd(cdd, A, b, keep) -> dict[str, Any]:
    def go():
        M = cdd.matrix_from_array(np.hstack([b[:, None], -A]))
        M.rep_type = cdd.RepType.INEQUALITY
        elim = {int(j) + 1 for j in np.setdiff1d(np.arange(A.shape[1]), keep)}
        R = cdd.block_elimination(M, elim) if elim else M
        rows_fm = len(R.array)
        cdd.matrix_redundancy_remove(R)
        H = np.array(R.array)
        G = np.array(cdd.copy_generators(cdd.polyhedron_from_matrix(R)).array)
        return rows_fm, H, G

    t = time.perf_counter()
    try:
        (rows_fm, H, G), sec = timed(go)
    except RuntimeError as exc:  # cdd's floating-point LPs can cycle
        return {"seconds": time.perf_counter() - t, "error": str(exc).strip()}
    nr = np.linalg.norm(H[:, 1:], axis=1)
    return {"seconds": sec, "rows_after_elimination": rows_fm, "facets": len(H), "vertices": len(G),
            "H": np.c_[-H[:, 1:], H[:, 0]] / nr[:, None],
            "V": G[:, 1:] if len(G) else np.zeros((0, len(keep)))}


def run_pypoman(pypoman, cdd, A, b, keep, hull: bool) -> dict[str, Any]:
    E = np.zeros((len(keep), A.shape[1]))
    E[np.arange(len(keep)), keep] = 1.0
    pts, sec = timed(lambda: np.array(pypoman.project_polytope((E, np.zeros(len(keep))), (A, b))))
    out: dict[str, Any] = {"seconds_vertices_only": sec, "points": len(pts), "P": pts}
    if hull:  # its points to an H-representation with cdd, as pypoman's documentation suggests
        def go():
            Mv = cdd.matrix_from_array(np.hstack([np.ones((len(pts), 1)), pts]))
            Mv.rep_type = cdd.RepType.GENERATOR
            return np.array(cdd.copy_inequalities(cdd.polyhedron_from_matrix(Mv)).array)

        try:
            Hh, sec_h = timed(go)
            out["seconds_with_hull"] = sec + sec_h
            out["hull_facets"] = len(Hh)
        except RuntimeError as exc:
            out["hull_error"] = str(exc).strip()
    return out


def compare(name: str, A, b, keep, cdd, pypoman, *, inner: bool, pypoman_hull: bool, reference=None):
    keep = np.asarray(keep)
    row: dict[str, Any] = {"case": name, "n": A.shape[1], "d": len(keep), "m": len(A)}
    pr, sec = timed(lambda: project_polytope(A, b, keep))
    row.update({"ours_s": sec, "lps": pr.lps, "facets": len(pr.A), "vertices": len(pr.vertices)})
    if inner:
        pi, row["ours_inner_s"] = timed(lambda: project_polytope(A, b, keep, method="inner"))
        row["inner_same"] = same_points(pi.vertices, pr.vertices)
    if reference is not None:
        t = time.perf_counter()
        H = reference()
        row["brute_force_s"] = time.perf_counter() - t
        row["brute_force_same"] = len(H.vertices) == len(pr.vertices) and \
            abs(ConvexHull(pr.vertices).volume - H.volume) <= 1e-9 * H.volume
    if cdd is not None:
        c = run_cdd(cdd, A, b, keep)
        row["cdd_s"] = c["seconds"]
        if "error" in c:
            row["cdd_error"] = c["error"]
        else:
            row.update({"cdd_rows_after_elimination": c["rows_after_elimination"], "cdd_facets": c["facets"],
                        "cdd_vertices": c["vertices"]})
            row["cdd_same_facets"] = same_points(np.c_[pr.A, pr.b], c["H"])
            row["cdd_same_vertices"] = same_points(pr.vertices, c["V"])
    if pypoman is not None:
        p = run_pypoman(pypoman, cdd, A, b, keep, pypoman_hull)
        P = p.pop("P")
        row.update({f"pypoman_{k}": v for k, v in p.items()})
        row["pypoman_points_inside_ours"] = bool((pr.A @ P.T - pr.b[:, None]).max() < 1e-7)
        D, _ = cKDTree(P).query(pr.vertices, p=np.inf)
        row["ours_vertices_among_pypoman_points"] = bool(D.max() < 1e-6)
        if len(keep) <= 5 or len(P) <= 500:  # the exact reference: qhull on pypoman's (superset) points
            H = ConvexHull(P)
            eq = np.unique(np.round(H.equations, 7), axis=0)
            row["qhull_same_vertices"] = same_points(pr.vertices, P[H.vertices])
            row["qhull_same_facets"] = same_points(np.c_[pr.A, pr.b], np.c_[eq[:, :-1], -eq[:, -1]], 1e-5)
    print({k: (round(v, 3) if isinstance(v, float) else v) for k, v in row.items()}, flush=True)
    return row


def main(argv: list[str]) -> None:
    A0 = np.array([[sx, sy, sz] for sx in (1, -1) for sy in (1, -1) for sz in (1, -1)], dtype=float)
    b0 = np.ones(8)  # an octahedron: its square shadow needs cuts
    project_polytope(A0, b0, range(2))  # load the compiled (cached) numba kernels before timing
    try:
        import cdd
    except ImportError:
        cdd = None
        print("cdd (pycddlib) not installed: pip install pycddlib-standalone", flush=True)
    try:
        import pypoman
    except ImportError:
        pypoman = None
        print("pypoman not installed: pip install cvxopt && pip install --no-deps pypoman", flush=True)
    rng = np.random.default_rng(7)
    rows = []
    for n, d, m in ((4, 2, 24), (5, 2, 28), (5, 3, 28), (6, 3, 24), (6, 4, 24), (7, 5, 18), (8, 5, 30)):
        while True:  # a bounded random polytope
            A = rng.normal(size=(m, n))
            A /= np.linalg.norm(A, axis=1, keepdims=True)
            b = np.ones(m)
            if bounded(A, b):
                break
        ref = (lambda A=A, b=b, d=d: brute(A, b, d)) if m <= 24 or n <= 5 else None
        rows.append(compare(f"random n={n} d={d} m={m}", A, b, range(d), cdd, pypoman, inner=d <= 4,
                            pypoman_hull=True, reference=ref))
    tm = trimesh.creation.cylinder(radius=1.0, height=1.0, sections=6)
    prism = Mesh.create(tm.vertices, tm.faces, repair=True)
    for reg in force_closure_regions(prism, fingers=3, mu=0.3, top=3).results:
        A, b = segment_polytope(prism, reg.facets, 0.3, (0, 0, 0))
        rows.append(compare(f"hexagonal prism, 3 fingers, facets {list(reg.facets)}", A, b, range(4), cdd,
                            pypoman, inner=True, pypoman_hull=True))
    four = [("tetrahedron:1", 0.2, 4), ("icosahedron:1", 0.2, 4), ("octahedron:1", 0.2, 4)]
    if "--big" in argv:
        four.append(("icosahedron:1", 0.2, 8))
    for spec, mu, pyr in four:
        mesh = load(spec)
        reg = force_closure_regions(mesh, mu=mu, top=1, pyramid=pyr).results[0]
        A, b = region_polytope(mesh, reg.facets, mu, pyramid=pyr)
        rows.append(compare(f"{spec} 4 fingers mu={mu} pyramid={pyr} facets {list(reg.facets)}", A, b,
                            range(3, 11), cdd, pypoman, inner=False,
                            pypoman_hull=spec.startswith("icosahedron") and pyr <= 4))
    write_json(HERE / "results" / "projection.json",
               {"machine": platform.processor() or platform.machine(), "cases": rows})


if __name__ == "__main__":
    main(sys.argv[1:])
