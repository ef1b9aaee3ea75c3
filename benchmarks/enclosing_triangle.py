"""Minimal enclosing triangles: polydactyl's O(n) sweep vs OpenCV's ``cv2.minEnclosingTriangle``.

Same process for timings (OpenCV in float32 on the same hulls); OpenCV runs in a worker process with a time
limit for the robustness suites, because it can loop forever (e.g. on hulls at coordinates ~1e-6).

* timing at 100 / 1,000 / 10,000 hull vertices (points on an ellipse), and ours up to 10^6 (linear scaling);
* scales 1e-6 ... 1e6: random hulls; OpenCV failures (no triangle, an internal error, or a hang) counted;
* a 10,000-polygon random suite in the style of Parvu and Gilbert (random points, 3-1000 per polygon, hull):
  ours must return a valid triangle (encloses the hull, every midpoint on it) every time; areas are compared
  with OpenCV where OpenCV returns one.
Run: ``python benchmarks/enclosing_triangle.py``; writes ``results/enclosing_triangle.json``.
"""

from __future__ import annotations

import multiprocessing as mp
import platform
import time
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull

import polydactyl as pd
from polydactyl.io import write_json

RESULTS = Path(__file__).parent / "results"


def _cv_area(P):
    import cv2

    try:
        area, tri = cv2.minEnclosingTriangle(P.astype(np.float32).reshape(-1, 1, 2))
    except cv2.error as exc:
        return "error: " + str(exc).strip().splitlines()[-1][:80]
    if tri is None or not area > 0:
        return "no triangle"
    return float(area)


class CvWorker:
    """OpenCV in a child process with a time limit (it can hang)."""

    def __init__(self):
        self.pool = mp.get_context("spawn").Pool(1)

    def area(self, P, timeout=5.0):
        r = self.pool.apply_async(_cv_area, (P,))
        try:
            return r.get(timeout)
        except mp.TimeoutError:
            self.pool.terminate()
            self.pool = mp.get_context("spawn").Pool(1)
            return "hang"


def valid(t):
    H, T = t.hull, t.vertices
    size = np.abs(H - H.mean(0)).max()
    for k in range(3):
        e = T[(k + 1) % 3] - T[k]
        s = (e[0] * (H[:, 1] - T[k, 1]) - e[1] * (H[:, 0] - T[k, 0])) / np.linalg.norm(e)
        if np.any(s < -1e-8 * size):
            return False
    return t.midpoint_gap < 1e-8


def main():
    import cv2

    rng = np.random.default_rng(2026)
    out = {"benchmark": "enclosing_triangle", "machine": {"python": platform.python_version()},
           "opencv": cv2.__version__}
    # timing, same process
    timing = []
    pd.min_enclosing_triangle(np.c_[np.cos(np.arange(10)), np.sin(np.arange(10))])
    for m in (100, 1000, 10000, 100000, 1000000):
        a = np.sort(rng.uniform(0, 2 * np.pi, m))
        pts = np.c_[2 * np.cos(a), np.sin(a)]
        H = pts[ConvexHull(pts).vertices]
        reps = max(1, 2000 // m)
        t0 = time.perf_counter()
        for _ in range(reps):
            t = pd.min_enclosing_triangle(H)
        ours = (time.perf_counter() - t0) / reps
        row = {"hull_vertices": len(H), "polydactyl_seconds": ours, "polydactyl_area": t.area,
               "ellipse_minimum": 3 * np.sqrt(3) * 2}
        if m <= 10000:
            Hf = H.astype(np.float32).reshape(-1, 1, 2)
            t0 = time.perf_counter()
            try:
                for _ in range(reps):
                    a_cv, _ = cv2.minEnclosingTriangle(Hf)
                row["opencv_seconds"] = (time.perf_counter() - t0) / reps
                row["opencv_area"] = float(a_cv)
            except cv2.error as exc:
                row["opencv"] = "error: " + str(exc).strip().splitlines()[-1][:80]
        timing.append(row)
        print(row, flush=True)
    out["timing"] = timing
    worker = CvWorker()
    scales = []
    for s in (1e-6, 1e-3, 1.0, 1e3, 1e6):
        fails = 0
        ok_ours = 0
        agree = 0
        for _ in range(50):
            p = (rng.normal(size=(int(rng.integers(5, 40)), 2)) + 3) * s
            t = pd.min_enclosing_triangle(p)
            ok_ours += valid(t)
            r = worker.area(p[ConvexHull(p).vertices], timeout=1.0)
            if isinstance(r, str):
                fails += 1
            elif abs(r - t.area) <= 1e-5 * t.area:
                agree += 1
        scales.append({"scale": s, "polygons": 50, "polydactyl_valid": ok_ours, "opencv_failed": fails,
                       "opencv_agrees_within_1e-5": agree})
        print(scales[-1], flush=True)
    out["scales"] = scales
    # the random suite
    n_ok = 0
    cv_fail = 0
    cv_worse = 0
    cv_better = 0
    kinds: dict[str, int] = {}
    t0 = time.perf_counter()
    for i in range(10000):
        m = int(rng.integers(3, 1000))
        p = rng.uniform(-1, 1, size=(m, 2)) * rng.uniform(0.1, 100)
        t = pd.min_enclosing_triangle(p)
        n_ok += valid(t)
        if i % 10 == 0:  # OpenCV (through the worker) on every tenth polygon
            r = worker.area(p[ConvexHull(p).vertices], timeout=2.0)
            if isinstance(r, str):
                cv_fail += 1
                kinds[r.split(":")[0]] = kinds.get(r.split(":")[0], 0) + 1
            elif r > t.area * (1 + 1e-5):
                cv_worse += 1
            elif r < t.area * (1 - 1e-5):
                cv_better += 1
    out["random_suite"] = {"polygons": 10000, "polydactyl_valid": n_ok, "seconds": time.perf_counter() - t0,
                           "opencv_checked": 1000, "opencv_failed": cv_fail, "opencv_failure_kinds": kinds,
                           "opencv_larger_area": cv_worse, "opencv_smaller_area": cv_better}
    print(out["random_suite"], flush=True)
    worker.pool.terminate()
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "enclosing_triangle.json", out)


if __name__ == "__main__":
    main()
