"""Exact antipodal edge pairs of a polygon vs a Dex-Net-style antipodal rejection sampler, at equal time.

The sampler (as in Dex-Net's antipodal grasp sampler): a uniform boundary point p, a direction d uniform in
the friction cone at p, the ray from p along d cast to the boundary point q it exits through, accepted if
-d lies in the cone at q. Coverage: the fraction of the true antipodal edge pairs it has hit at least once
when given the time the exact method took.

Run: ``python benchmarks/antipodal_pairs.py``; writes ``results/antipodal_pairs.json``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from numba import njit

import polydactyl as pd
from polydactyl.io import write_json
from polydactyl.synthesis.antipodal import antipodal_edge_pairs

RESULTS = Path(__file__).parent / "results"


@njit(cache=True)
def cast(V, p, d, skip):
    """Farthest edge hit by the ray p + s d (s > 0): the exit of a convex polygon."""
    n = V.shape[0]
    best, bs = -1, 0.0
    for j in range(n):
        if j == skip:
            continue
        ax, ay = V[j, 0], V[j, 1]
        bx, by = V[(j + 1) % n, 0], V[(j + 1) % n, 1]
        ex, ey = bx - ax, by - ay
        den = d[0] * ey - d[1] * ex
        if abs(den) < 1e-300:
            continue
        wx, wy = ax - p[0], ay - p[1]
        s = (wx * ey - wy * ex) / den
        t = (wx * d[1] - wy * d[0]) / den
        if s > 1e-12 and 0.0 <= t <= 1.0 and s > bs:
            best, bs = j, s
    return best


def sampler(poly, mu, seconds, rng):
    th = np.arctan(mu)
    n = poly.inward_normals
    hit = set()
    tried = 0
    t0 = time.perf_counter()
    V = np.ascontiguousarray(poly.vertices)
    while time.perf_counter() - t0 < seconds:
        s = rng.uniform(0, poly.perimeter, 256)
        P, _ = poly.boundary(s)
        idx = np.clip(np.searchsorted(poly._cum, np.mod(s, poly.perimeter), side="right") - 1, 0, poly.n - 1)
        ang = np.arctan2(n[idx, 1], n[idx, 0]) + rng.uniform(-th, th, 256)
        D = np.c_[np.cos(ang), np.sin(ang)]
        for k in range(256):
            j = cast(V, P[k], D[k], idx[k])
            tried += 1
            if j >= 0 and -D[k] @ n[j] > np.cos(th):
                hit.add((min(idx[k], j), max(idx[k], j)))
    return hit, tried


def main():
    out = {"benchmark": "antipodal edge pairs: exact vs rejection sampling at equal time", "cases": []}
    rng = np.random.default_rng(0)
    antipodal_edge_pairs("square", 0.5)
    cast(np.ascontiguousarray(pd.load("square").vertices), np.zeros(2), np.array([1.0, 0.0]), -1)
    for edges, mu in ((1000, 0.5), (10000, 0.5), (10000, 0.2)):
        poly = pd.load("superellipse:2,1,3").to_polygon(edges)
        t0 = time.perf_counter()
        e = antipodal_edge_pairs(poly, mu)
        t_exact = time.perf_counter() - t0
        truth = {tuple(x) for x in e.edges.tolist()}
        hit, tried = sampler(poly, mu, t_exact, rng)
        cov = len(hit & truth) / max(len(truth), 1)
        false = len(hit - truth)
        assert e.total == len(truth), "raise the cap: the exact list was truncated"
        row = {"edges": poly.n, "mu": mu, "exact_pairs": len(truth), "exact_s": t_exact,
               "sampler_rays": tried, "sampler_pairs_found": len(hit), "sampler_coverage": cov,
               "sampler_pairs_not_in_exact": false}
        out["cases"].append(row)
        print(f"{poly.n} edges, mu {mu}: exact {len(truth):,} pairs in {t_exact:.2f}s; sampler at equal time "
              f"{tried:,} rays, coverage {100 * cov:.2f}% ({false} not in the exact set)")
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "antipodal_pairs.json", out)
    print(f"wrote {RESULTS / 'antipodal_pairs.json'}")


if __name__ == "__main__":
    main()
