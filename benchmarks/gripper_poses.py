"""Gripper poses on real objects: ours (exact antipodal face pairs) against a Dex-Net-style antipodal sampler.

Objects: pybullet_data's URDFs at their real scale (the mug, the duck, the teddy, the small cube, the sphere,
and random_urdfs 000-019), every one attempted (none dropped). Gripper: the Franka Hand, mu = 0.5.

Ours: ``gripper_poses`` with default settings, on one core; seconds per object include everything (face
pairs, witness chords, collision, epsilon, robustness).

Baseline, at equal time on the same object (Mahler et al. 2017's antipodal sampler, as Dex-Net 2.0 and
GPD generate candidates): sample a surface point (area-weighted), a direction inside its friction cone, cast
the line through the object to where it leaves, keep the pair if the far normal is inside its cone too and
the width fits the stroke; then the same approach sweep (24 angles) and the same FCL collision check. It
runs as long as ours spent on candidates and collision checks on that object (the scoring of both is not
counted). A pose is valid for both by the same rules: collision-free, both contacts in their cones, and
both contacts the pad clearance away from sharp edges (checked afterwards for the sampler, which does not
look). Its valid poses are then scored with the same quality, so both top-10 lists are chosen the same way.

Shake test: the top 10 of each method per object in MuJoCo (``shake_test``: close with 70 N, lift 10 cm,
shake along and about each axis). Run: ``python benchmarks/gripper_poses.py``; writes
``results/gripper_poses.json``.
"""

from __future__ import annotations

import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import polydactyl as pd
from polydactyl.fingers import edge_distance
from polydactyl.grippers import load_gripper
from polydactyl.grippers.poses import (
    GripperPose,
    _Collider,
    _first_hits,
    _frames,
    _perturbations,
    _robustness,
    _two_finger_epsilon,
)
from polydactyl.io import write_json
from polydactyl.physics import shake_test

HERE = Path(__file__).parent
RESULTS = HERE / "results"
MU = 0.5
OBJECTS = (["cube_small.urdf", "sphere_small.urdf", "objects/mug.urdf", "duck_vhacd.urdf", "teddy_vhacd.urdf"]
           + [f"random_urdfs/{i:03d}/{i:03d}.urdf" for i in range(20)])


def sampler(m, g, budget: float, angles: int = 24, margin: float = 0.01, seed: int = 0):
    """Dex-Net-style antipodal rejection sampling with our collision check, for ``budget`` seconds."""
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    tri = np.ascontiguousarray(m._tri)
    inward = m.inward_normals
    areas = m.face_areas / m.face_areas.sum()
    col = _Collider(m.vertices, m.faces)
    theta = math.atan(MU)
    ang = np.arange(angles, dtype=np.float64) * (2 * np.pi / angles)
    found = []
    samples = 0
    while time.perf_counter() - t0 < budget:
        n = 64
        f = rng.choice(len(tri), size=n, p=areas)
        r1, r2 = rng.uniform(size=(2, n))
        s1 = np.sqrt(r1)
        p1 = ((1 - s1)[:, None] * tri[f, 0] + (s1 * (1 - r2))[:, None] * tri[f, 1]
              + (s1 * r2)[:, None] * tri[f, 2])
        # a direction uniformly inside the friction cone about the inward normal
        nrm = inward[f]
        cos_t = rng.uniform(math.cos(theta), 1.0, size=n)
        phi = rng.uniform(0, 2 * np.pi, size=n)
        R = _frames(nrm, np.zeros(1))[:, 0]
        d = (cos_t[:, None] * nrm + np.sqrt(1 - cos_t ** 2)[:, None]
             * (np.cos(phi)[:, None] * R[:, :, 1] + np.sin(phi)[:, None] * R[:, :, 2]))
        hit, dist = _first_hits(tri, np.ascontiguousarray(p1 + 1e-7 * d), np.ascontiguousarray(d),
                                g.max_opening)
        samples += n
        for k in np.flatnonzero(hit >= 0):
            if inward[hit[k]] @ -d[k] < math.cos(theta) or dist[k] < g.min_opening:
                continue
            p2 = p1[k] + dist[k] * d[k]
            c = 0.5 * (p1[k] + p2)
            w = float(dist[k])
            opening = min(g.max_opening, w + 2 * margin)
            boxes = g.boxes(opening)
            Rs = _frames(d[k][None], ang)[0]
            for a in range(angles):
                Ra = Rs[a]
                if not any(col.box_hits(Ra, c + Ra @ boxes[b][1], boxes[b][2]) for b in (1, 2, 0)):
                    found.append((np.stack([p1[k], p2]), np.stack([nrm[k], inward[hit[k]]]),
                                  np.array([f[k], hit[k]]), Ra, c, w, opening, float(ang[a])))
            if time.perf_counter() - t0 >= budget:
                break
    return found, samples, time.perf_counter() - t0


def score(m, found, perturbations: int = 32, top: int = 10):
    """The same quality as gripper_poses (epsilon x robustness), for the sampler's poses."""
    if not found:
        return []
    P = np.stack([x[0] for x in found])
    N = np.stack([x[1] for x in found])
    eps = _two_finger_epsilon(m, P, N, MU, 0.01 * float(m.largest_radius))
    dR, dt = _perturbations(0, perturbations, (0.005, math.radians(5.0)))
    order = np.argsort(-eps, kind="stable")[:300]
    out = []
    for i in order:
        p, n, fc, R, c, w, opening, a = found[i]
        rob = _robustness(m._tri, m.inward_normals, R, c, opening, math.atan(MU), dR, dt)
        pose = np.eye(4)
        pose[:3, :3], pose[:3, 3] = R, c
        out.append(GripperPose(pose, w, opening, p, n, fc, float(eps[i]), rob, float(eps[i] * rob), a))
    out.sort(key=lambda x: (-x.quality, -x.epsilon))
    return out[:top]


def main() -> None:
    import pybullet_data

    root = pybullet_data.getDataPath()
    g = load_gripper("franka")
    rows = []
    for name in OBJECTS:
        row: dict = {"object": name}
        try:
            m = pd.load(os.path.join(root, name))
        except pd.PolydactylError as exc:
            row["error"] = f"load: {exc}"
            rows.append(row)
            continue
        row.update(faces=int(len(m.faces)), extents_mm=(np.ptp(m.vertices, axis=0) * 1000).round(1).tolist(),
                   model=m.model)
        try:
            t = time.perf_counter()
            res = pd.gripper_poses(m, g, mu=MU)
            ours_s = time.perf_counter() - t
        except pd.PolydactylError as exc:
            row["error"] = f"poses: {exc}"
            rows.append(row)
            print(name, "error", exc, file=sys.stderr)
            continue
        # equal time for candidates and collision checks (the scoring of both is not counted)
        budget = res.settings["timings"]["pairs"] + res.settings["timings"]["collision"]
        found, samples, sam_s = sampler(m, g, budget=budget)
        # valid as ours are: the pads' contacts clear the sharp edges by the same distance
        clear = res.settings["pad_clearance"]
        if found:
            ed = edge_distance(m, np.concatenate([x[0] for x in found]))
            ok = np.all(np.asarray(ed).reshape(-1, 2) >= clear - 1e-12, axis=1)
            found_all = len(found)
            found = [x for x, k in zip(found, ok, strict=True) if k]
        else:
            found_all = 0
        top_s = score(m, found)
        shake_ours = [shake_test(m, p, g, mu=MU).held for p in res.poses[:10]]
        shake_sam = [shake_test(m, p, g, mu=MU).held for p in top_s]
        row.update(
            ours={"poses": res.collision_free, "chords": res.chords, "checked": res.checked,
                  "seconds": ours_s, "top10_shake_held": int(sum(shake_ours)),
                  "top10_tested": len(shake_ours)},
            sampler={"poses": len(found), "poses_before_pad_check": found_all, "samples": samples,
                     "seconds": sam_s,
                     "top10_shake_held": int(sum(shake_sam)), "top10_tested": len(shake_sam)})
        rows.append(row)
        print(f"{name}: ours {res.collision_free} poses in {ours_s:.2f} s, shake "
              f"{sum(shake_ours)}/{len(shake_ours)}; sampler {len(found)} poses ({samples} samples), shake "
              f"{sum(shake_sam)}/{len(shake_sam)}",
              file=sys.stderr)
    done = [r for r in rows if "ours" in r]
    ours_held = sum(r["ours"]["top10_shake_held"] for r in done)
    ours_tested = sum(r["ours"]["top10_tested"] for r in done)
    sam_held = sum(r["sampler"]["top10_shake_held"] for r in done)
    sam_tested = sum(r["sampler"]["top10_tested"] for r in done)
    summary = {
        "objects_attempted": len(rows), "objects_with_poses": len(done),
        "median_poses_per_object": float(np.median([r["ours"]["poses"] for r in done])) if done else 0,
        "objects_with_at_least_50_poses": sum(r["ours"]["poses"] >= 50 for r in done),
        "median_seconds_per_object": float(np.median([r["ours"]["seconds"] for r in done])) if done else 0,
        "max_seconds_per_object": float(max(r["ours"]["seconds"] for r in done)) if done else 0,
        "ours_top10_shake_success": ours_held / max(ours_tested, 1),
        "sampler_median_poses_per_object": (float(np.median([r["sampler"]["poses"] for r in done]))
                                            if done else 0),
        "objects_where_ours_found_more": sum(r["ours"]["poses"] > r["sampler"]["poses"] for r in done),
        "sampler_top10_shake_success": sam_held / max(sam_tested, 1),
        "targets": {"poses_per_object": 50, "seconds_per_object": 2.0, "shake_success": 0.9},
    }
    write_json(RESULTS / "gripper_poses.json", {
        "benchmark": "gripper_poses", "machine": platform.processor() or platform.machine(),
        "python": platform.python_version(), "gripper": "franka", "mu": MU, "summary": summary,
        "objects": rows})
    print(summary)


if __name__ == "__main__":
    main()
