"""Kirkpatrick–Mishra–Yap retention of the linear-time grips: epsilon(grip) / epsilon(all candidates).

The Mishra–Schwartz–Sharir construction starts from every boundary candidate contact (two per polygon edge,
three per mesh triangle) and keeps at most 2D of them in frictionless force closure. The quantitative Steinitz
question asks how much of the candidates' epsilon such a subset keeps. Frictionless, L1, torques about the
object's centroid over its largest radius. Objects: small catalog shapes (the full candidate hull must be
computable) and random convex polygons.
Run: ``python benchmarks/grip_retention.py``.
"""

from __future__ import annotations

import platform
from pathlib import Path

import numpy as np

import polydactyl as pd
from polydactyl.io import write_json
from polydactyl.synthesis import boundary_wrenches

RESULTS = Path(__file__).parent / "results"
SHAPES = ["rectangle:2,1", "rectangle:3,1", "regular-polygon:3", "regular-polygon:5", "regular-polygon:8",
          "superellipse:2,1,4", "cube", "box:2,1,0.5", "box:1,1,3", "tetrahedron"]


def random_convex_polygon(rng, n):
    from scipy.spatial import ConvexHull

    p = rng.normal(size=(4 * n, 2)) * [2.0, 1.0]
    h = ConvexHull(p)
    return pd.Polygon.create(p[h.vertices])


def retention_of(obj, name):
    g = pd.grip(obj, "closure")
    solid = g.solid
    pts, nrm, _, _, _ = boundary_wrenches(solid)
    c0, rho = solid.centroid, solid.largest_radius
    e_all = pd.epsilon(pts, nrm, torque_reference=c0, torque_scale=rho).value
    e_grip = pd.epsilon(g.points, g.normals, torque_reference=c0, torque_scale=rho).value
    D = 3 if solid.dimension == 2 else 6
    return {"object": name, "dimension": solid.dimension, "candidates": len(pts), "fingers": g.fingers,
            "bound_2D": 2 * D, "epsilon_all": e_all, "epsilon_grip": e_grip,
            "retention": e_grip / e_all if e_all > 0 else None}


def main():
    rows = []
    for s in SHAPES:
        rows.append(retention_of(pd.load(s), s))
        r = rows[-1]
        print(f"{s:22s} {r['candidates']:5d} candidates -> {r['fingers']:2d} fingers  "
              f"retention {r['retention']:.3f}")
    rng = np.random.default_rng(7)
    for i in range(20):
        poly = random_convex_polygon(rng, 12)
        rows.append(retention_of(poly, f"random-convex-polygon-{i} ({poly.n} edges)"))
    r = np.array([row["retention"] for row in rows if row["retention"] is not None])
    out = {"benchmark": "grip_retention", "machine": {"python": platform.python_version()},
           "objects": len(rows), "retention_min": float(r.min()), "retention_median": float(np.median(r)),
           "retention_max": float(r.max()), "rows": rows}
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "grip_retention.json", out)
    print(f"retention over {len(r)} objects: min {r.min():.3f}, median {np.median(r):.3f}, max {r.max():.3f}")


if __name__ == "__main__":
    main()
