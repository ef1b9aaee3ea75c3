"""Ponce et al.'s conditions against the exact closure decision, and the region search on an icosahedron.

1. Each condition (Propositions 2-8) on 10,000 random grasps (contacts on random ellipsoids with tilted
   normals; Props. 4, 7, 8 on generators of their setting so that they hold often enough to be tested)
   against ``polydactyl.force_closure`` with exact cones: a sufficient condition must never hold on a
   non-closure grasp, a necessary one never fail on a closure grasp. Reported: counts, violations, time
   per decision.
2. All 4,845 facet quadruples of a regular icosahedron, 8-sided pyramids, mu 0.1 and 0.2: the search with
   its pruning statistics and time (target <= 10 s), and 1,000 sampled grasps from the best regions.
Run: ``python benchmarks/regions.py``; writes ``results/regions.json``.
"""

from __future__ import annotations

import platform
import sys
import time
from pathlib import Path

import numpy as np

import polydactyl as pd
from polydactyl.io import write_json
from polydactyl.objects import load
from polydactyl.regions import force_closure_regions, prop2, prop3, prop4, prop5, prop6, prop7, prop8

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parent / "tests"))
from conftest import random_rotation  # noqa: E402

N = 10_000


def ellipsoid_cases(k, count, rng):
    p = rng.normal(size=(count, k, 3))
    p /= np.linalg.norm(p, axis=-1, keepdims=True)
    p *= rng.uniform(0.5, 2.0, size=(count, 1, 3))
    n = -p / np.linalg.norm(p, axis=-1, keepdims=True)
    n = n + rng.normal(size=n.shape) * rng.uniform(0, 0.6, size=(count, 1, 1))
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return p, n, rng.uniform(0.05, 0.6, size=count)


def planar_cases(count, rng):
    out = []
    for _ in range(count):
        ang = np.arange(3) * 2 * np.pi / 3 + rng.normal(size=3) * 0.4
        x = np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], 1) * rng.uniform(0.5, 1.5, (3, 1))
        n = -x / np.linalg.norm(x, axis=1, keepdims=True) + rng.normal(size=(3, 3)) * [0.08, 0.08, 0.02]
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        R = random_rotation(rng, 3)
        out.append((x @ R.T, n @ R.T, rng.uniform(0.3, 1.0)))
    return out


def tetra_cases(count, rng):
    V = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float)
    faces = [(1, 2, 3), (0, 2, 3), (0, 1, 3), (0, 1, 2)]
    c = np.array([V[list(f)].mean(0) for f in faces])
    n0 = -c / np.linalg.norm(c, axis=1, keepdims=True)
    out = []
    for _ in range(count):
        R = random_rotation(rng, 3)
        n = (n0 + rng.normal(size=(4, 3)) * 0.05) @ R.T
        out.append(((c + rng.normal(size=(4, 3)) * 0.05) @ R.T, n / np.linalg.norm(n, axis=1, keepdims=True),
                    rng.uniform(0.02, 0.2)))
    return out


def gravity_cases(count, rng):
    out = []
    for _ in range(count):
        ang = np.arange(3) * 2 * np.pi / 3 + rng.normal(size=3) * 0.3
        x = np.stack([np.cos(ang), np.sin(ang), rng.uniform(0.3, 1.2, 3)], 1)
        f = np.array([0, 0, rng.uniform(0.0, 0.4)])
        n = (f - x) / np.linalg.norm(f - x, axis=1, keepdims=True) + rng.normal(size=(3, 3)) * 0.03
        out.append((x, n / np.linalg.norm(n, axis=1, keepdims=True), rng.uniform(0.05, 0.3)))
    return out


def run(name, kind, cases, decide, closure):
    t = time.perf_counter()
    holds = np.array([decide(*c) for c in cases])
    dt = (time.perf_counter() - t) / len(cases)
    fc = np.array([closure(*c) for c in cases])
    bad = int(np.sum(fc & ~holds)) if kind == "necessary" else int(np.sum(holds & ~fc))
    row = {"condition": name, "kind": kind, "cases": len(cases), "closure": int(fc.sum()),
           "holds": int(holds.sum()), "violations": bad, "ms_per_decision": 1e3 * dt}
    print(f"{name} ({kind}): {len(cases)} cases, closure {fc.sum()}, holds {holds.sum()}, violations {bad}, "
          f"{1e3 * dt:.2f} ms each", flush=True)
    return row


def main() -> None:
    rng = np.random.default_rng(2026)
    rows = []
    exact = lambda p, n, mu: bool(pd.force_closure(p, n, mu).closure)  # noqa: E731
    for name, k, f, kind in (("prop2", 3, prop2, "necessary"), ("prop3", 3, prop3, "sufficient"),
                             ("prop5", 4, prop5, "necessary"), ("prop6", 4, prop6, "sufficient")):
        p, n, mu = ellipsoid_cases(k, N, rng)
        cases = list(zip(p, n, mu, strict=True))
        rows.append(run(name, kind, cases, lambda a, b, c, f=f: f(a, b, c).holds, exact))
    rows.append(run("prop4", "sufficient", planar_cases(N, rng), lambda a, b, c: prop4(a, b, c).holds, exact))
    rows.append(run("prop7", "sufficient", tetra_cases(N, rng), lambda a, b, c: prop7(a, b, c).holds, exact))

    def grav(x, n, mu):
        return bool(pd.force_closure(np.vstack([x, np.zeros(3)]), np.vstack([n, [0, 0, 1.0]]),
                                     [mu, mu, mu, 0.0]).closure)

    rows.append(run("prop8", "sufficient", gravity_cases(N, rng),
                    lambda x, n, mu: prop8(x, n, mu, np.zeros(3), [0, 0, 1.0]).holds, grav))
    search = []
    mesh = load("icosahedron:1")
    for mu in (0.1, 0.2):
        t = time.perf_counter()
        res = force_closure_regions(mesh, mu=mu, pyramid=8, top=5)
        dt = time.perf_counter() - t
        sampled = []
        for reg in res.results:
            G = reg.sample(1000, seed=0)
            fc = pd.force_closure(G, np.broadcast_to(reg.normals, G.shape), mu).closure
            sampled.append(float(np.mean(fc)))
        search.append({"mu": mu, "seconds": dt, "stats": res.stats,
                       "min_sides": [r.min_side for r in res.results], "sampled_closure": sampled})
        print(f"icosahedron mu {mu}: {dt:.2f} s, {res.stats}, best sides "
              f"{[round(r.min_side, 4) for r in res.results]}, sampled closure {sampled}", flush=True)
    write_json(HERE / "results" / "regions.json", {"machine": platform.processor() or platform.machine(),
                                                   "conditions": rows, "icosahedron": search})


if __name__ == "__main__":
    main()
