"""Physics agreement study: polydactyl's force-closure verdicts against MuJoCo (``polydactyl.verify``).

Objects: a 10 x 6 x 4 cm box, a tetrahedron and an icosphere ellipsoid (5 x 4 x 3 cm), five real meshes
from pybullet_data (the Stanford bunny, the duck's largest convex VHACD piece, three random_urdfs objects at
their URDF scale 0.015; loaded with trimesh merging duplicated OBJ vertices), and 22 more real objects
loaded as users load them (``polydactyl.load`` of the URDF, at its real size): the mug, the tray and the
tray box (thin walls), jenga, lego and domino pieces, the VHACD duck, the teddy, the soccer ball, small
cubes and blocks, and random_urdfs objects; these get a lighter grasp set (closure, minimal and equilibrium
grips, 3 planned 3- and 4-finger grasps, 3 antipodal pairs, default finger size). Grasps per object, each with
the CLI's default finger size (radius = clearance = 4% of the largest radius) unless marked ``point``:

* frictionless MSS closure grips and minimal D+1 grips (also with point fingers);
* planned 3- and 4-finger hard-contact grasps (mu 0.5, 8-sided pyramids; also with point fingers);
* 2-finger soft antipodal pairs from the mesh's face pairs (mu 0.5, torsion 1% of the largest radius);
* grasps sampled from Ponce regions (tetrahedron and icosahedron, 4 fingers);
* negatives: equilibrium-only grips, and planned grasps with one contact moved until closure is lost.

Every grasp is decided by ``force_closure`` (its own contact model) and verified in MuJoCo with the default
settings (docs/physics.md). Reported: the confusion table, agreement by source, by margin and by finger
size, the issue's two targets, timings, and the disagreements.
Run: ``python benchmarks/physics_agreement.py [--sources "minimal grip,plan 3"] [--out FILE]``; writes
``results/physics_agreement.json``. ``--sources`` verifies only the grasps whose source starts with one of the
given names (every grasp is still synthesised, so the random draws and the kept grasps are the same as in a
full run): a synthesis change re-checks its own grasps in minutes.
"""

from __future__ import annotations

import os
import platform
import time
from pathlib import Path
from typing import Any

import numpy as np

import polydactyl as pd
from polydactyl.fingers import FingerSize
from polydactyl.io import write_json
from polydactyl.physics import verify, verify_many
from polydactyl.regions import force_closure_regions
from polydactyl.synthesis.antipodal import antipodal_face_pairs

HERE = Path(__file__).parent
RESULTS = HERE / "results"
MU = 0.5


def real_meshes() -> list[pd.Mesh]:
    import pybullet_data
    import trimesh

    root = pybullet_data.getDataPath()
    out = []
    for rel, scale in [("bunny.obj", 0.05), ("duck_vhacd.obj", 0.05), ("random_urdfs/000/000.obj", 0.015),
                       ("random_urdfs/003/003.obj", 0.015), ("random_urdfs/008/008.obj", 0.015)]:
        t = trimesh.load(os.path.join(root, rel), force="mesh", process=True)
        out.append(pd.Mesh.create(t.vertices * scale, t.faces, name=f"pybullet_data/{rel}", body="largest"))
    return out


USER_OBJECTS = ["objects/mug.urdf", "tray/tray.urdf", "tray/traybox.urdf", "jenga/jenga.urdf",
                "lego/lego.urdf", "domino/domino.urdf", "duck_vhacd.urdf", "teddy_vhacd.urdf",
                "soccerball.urdf", "cube_small.urdf", "block.urdf",
                *[f"random_urdfs/{i:03d}/{i:03d}.urdf" for i in (10, 25, 40, 55, 70, 85, 100, 130, 160, 190,
                                                                 220, 250, 280, 310)]]


def user_objects() -> list[Any]:
    """Real objects as a user loads them; the first 22 that load with default options."""
    import pybullet_data

    root = pybullet_data.getDataPath()
    out = []
    for rel in USER_OBJECTS:
        try:
            out.append(pd.load(os.path.join(root, rel)))
        except pd.PolydactylError as exc:
            print(f"  {rel}: not loaded ({exc})")
        if len(out) == 22:
            break
    return out


def objects() -> list[pd.Mesh]:
    tet = pd.load("tetrahedron")
    ell = pd.load("ellipsoid:0.05,0.04,0.03").to_mesh(3)
    return [pd.load("box:0.1,0.06,0.04"),
            pd.Mesh.create(tet.vertices * 0.05, tet.faces, name="tetrahedron*0.05"),
            pd.Mesh.create(ell.vertices, ell.faces, name="icosphere ellipsoid 5x4x3 cm"), *real_meshes()]


def doc(points: Any, normals: Any, mu: float, model: str, size: FingerSize, torsion: float = 0.0) -> dict:
    return {"contacts": [{"point": np.asarray(p).tolist(), "normal": np.asarray(n).tolist()}
                         for p, n in zip(points, normals, strict=True)],
            "mu": mu, "model": model, "torsion": torsion, "finger_radius": size.radius,
            "clearance": size.clearance}


def decide(d: dict, obj: pd.Mesh) -> tuple[bool, bool, float, float]:
    """Equilibrium, closure, margin and Ferrari-Canny epsilon (L1, object frame) of a grasp document."""
    P = np.array([c["point"] for c in d["contacts"]])
    N = np.array([c["normal"] for c in d["contacts"]])
    kw = {"torque_reference": obj.centroid, "torque_scale": obj.largest_radius}
    if d["model"] == "frictionless":
        r = pd.force_closure(P, N, **kw)
        e = pd.epsilon(P, N, 0.0, **kw)
    elif d["model"] == "soft":
        r = pd.force_closure(P, N, d["mu"], model="soft", torsion=d["torsion"], cone="pyramid:8", **kw)
        e = pd.epsilon(P, N, d["mu"], model="soft", torsion=d["torsion"], **kw)
    else:
        r = pd.force_closure(P, N, d["mu"], cone="pyramid:8", **kw)
        e = pd.epsilon(P, N, d["mu"], **kw)
    return bool(r.equilibrium), bool(r.closure), float(r.margin), float(e.value)


def light_grasps_for(obj: Any) -> list[tuple[str, dict]]:
    """Closure, minimal and equilibrium grips, 3 plans of 3 and 4 fingers, 3 antipodal pairs; default size."""
    size = FingerSize.auto(obj)
    out: list[tuple[str, dict]] = []
    for kind in ("closure", "minimal", "equilibrium"):
        try:
            g = pd.grip(obj, kind)  # type: ignore[arg-type]
        except pd.PolydactylError as exc:
            print(f"  {obj.name}: no {kind} grip ({exc})")
            continue
        out.append((f"{kind} grip", doc(g.points, g.normals, 0.0, "frictionless", size)))
    for k in (3, 4):
        try:
            p = pd.plan(obj, k, MU, top=3, seed=k, evaluations=2000)
        except pd.PolydactylError as exc:
            print(f"  {obj.name}: no {k}-finger plan ({exc})")
            continue
        out += [(f"plan {k}", doc(g.points, g.normals, MU, "hard", size)) for g in p.grasps]
    try:
        fp = antipodal_face_pairs(obj, MU, top=3)
        gamma = 0.01 * obj.largest_radius
        out += [("antipodal soft pair", doc(fp.points[t], fp.normals[t], MU, "soft", size, gamma))
                for t in range(min(3, len(fp.points)))]
    except pd.PolydactylError as exc:
        print(f"  {obj.name}: no antipodal pairs ({exc})")
    return out


def grasps_for(obj: pd.Mesh, rng: np.random.Generator) -> list[tuple[str, dict]]:
    size = FingerSize.auto(obj)
    point = FingerSize()
    out: list[tuple[str, dict]] = []

    def grip(kind: str, s: FingerSize, tag: str) -> None:
        try:
            g = pd.grip(obj, kind, finger_radius=s.radius,  # type: ignore[arg-type]
                        clearance=s.clearance)
        except pd.PolydactylError as exc:
            print(f"  {obj.name}: no {tag} ({exc})")
            return
        out.append((tag, doc(g.points, g.normals, 0.0, "frictionless", s)))

    grip("closure", size, "closure grip")
    grip("minimal", size, "minimal grip")
    grip("equilibrium", size, "equilibrium grip")
    grip("closure", point, "closure grip, point")
    grip("minimal", point, "minimal grip, point")
    for k in (3, 4):
        for s, tag in ((size, ""), (point, ", point")):
            try:
                p = pd.plan(obj, k, MU, evaluations=2000, top=5, seed=k, finger_radius=s.radius,
                            clearance=s.clearance)
            except pd.PolydactylError as exc:
                print(f"  {obj.name}: no {k}-finger plan{tag} ({exc})")
                continue
            for g in p.grasps[: 5 if not tag else 3]:
                out.append((f"plan {k}{tag}", doc(g.points, g.normals, MU, "hard", s)))
            if not tag:
                # negatives: move one contact of a planned grasp elsewhere until closure is lost
                P, N = obj.sample_boundary(2000, seed=rng)
                for g in p.grasps[:3]:
                    for _ in range(200):
                        q, n = g.points.copy(), g.normals.copy()
                        j, i = rng.integers(k), rng.integers(len(P))
                        q[j], n[j] = P[i], N[i]
                        if not pd.force_closure(q, n, MU, cone="pyramid:8").closure:
                            out.append((f"plan {k}, perturbed", doc(q, n, MU, "hard", s)))
                            break
    fp = antipodal_face_pairs(obj, MU, top=5, finger_radius=size.radius, clearance=size.clearance)
    gamma = 0.01 * obj.largest_radius
    for t in range(min(5, len(fp.points))):
        out.append(("antipodal soft pair", doc(fp.points[t], fp.normals[t], MU, "soft", size, gamma)))
    return out


def region_grasps(rng: np.random.Generator) -> list[tuple[pd.Mesh, str, dict]]:
    out = []
    for spec, mu in (("tetrahedron", 0.2), ("icosahedron:1", 0.1)):
        base = pd.load(spec)
        m = pd.Mesh.create(base.vertices * 0.05, base.faces, name=f"{spec}*0.05")
        size = FingerSize.auto(m)
        res = force_closure_regions(m, fingers=4, mu=mu, top=2, finger_radius=size.radius,
                                    clearance=size.clearance)
        for r in res.results:
            for pts in r.sample(20, seed=int(rng.integers(1 << 30))):
                out.append((m, f"region sample ({spec})", doc(pts, r.normals, mu, "hard", size)))
    return out


def main(argv: list[str] | None = None) -> None:
    import argparse

    ap = argparse.ArgumentParser()
    ap.add_argument("--sources", default="", help="comma-separated source-name prefixes (default: all)")
    ap.add_argument("--out", default=str(RESULTS / "physics_agreement.json"))
    a = ap.parse_args(argv)
    keep = tuple(x.strip() for x in a.sources.split(",") if x.strip())
    rng = np.random.default_rng(0)
    rows: list[dict[str, Any]] = []
    t_all = time.perf_counter()
    work: list[tuple[pd.Mesh, list[tuple[str, dict]]]] = []
    for obj in objects():
        t = time.perf_counter()
        gs = grasps_for(obj, rng)
        print(f"{obj.name}: {len(gs)} grasps synthesised in {time.perf_counter() - t:.1f} s")
        work.append((obj, gs))
    for obj in user_objects():
        t = time.perf_counter()
        gs = light_grasps_for(obj)
        print(f"{obj.name}: {len(gs)} grasps synthesised in {time.perf_counter() - t:.1f} s")
        work.append((obj, gs))
    by_obj: dict[str, tuple[pd.Mesh, list[tuple[str, dict]]]] = {}
    for m, tag, d in region_grasps(rng):
        by_obj.setdefault(m.name, (m, []))[1].append((tag, d))
    work += list(by_obj.values())
    if keep:
        work = [(obj, [(tag, d) for tag, d in gs if tag.startswith(keep)]) for obj, gs in work]
        work = [(obj, gs) for obj, gs in work if gs]
    for obj, gs in work:
        t = time.perf_counter()
        res = verify_many(obj, [d for _, d in gs], workers=2)
        dt = time.perf_counter() - t
        print(f"{obj.name}: {len(gs)} verified in {dt:.1f} s")
        for (tag, d), r in zip(gs, res, strict=True):
            eq, fc, margin, eps = decide(d, obj)
            row = {"object": obj.name, "source": tag, "model": d["model"], "fingers": len(d["contacts"]),
                   "finger_radius": d["finger_radius"], "equilibrium": eq, "force_closure": fc,
                   "margin": margin, "epsilon": eps}
            if r["ok"]:
                v = r["result"]
                row.update(holds=v["holds"], settled=v["settled"], counts=v["counts"], seconds=v["seconds"],
                           placement_shift=v["placement_shift"], decomposed=v["decomposed"],
                           weakest=min(v["strength"]))
            else:
                row.update(holds=None, error=r["error"])
            rows.append(row)
    ok = [r for r in rows if r["holds"] is not None]

    def table(sel: list[dict]) -> dict[str, int]:
        return {"closure_holds": sum(r["force_closure"] and r["holds"] for r in sel),
                "closure_fails": sum(r["force_closure"] and not r["holds"] for r in sel),
                "not_closure_holds": sum((not r["force_closure"]) and r["holds"] for r in sel),
                "not_closure_fails": sum((not r["force_closure"]) and not r["holds"] for r in sel),
                "n": len(sel)}

    def agreement(sel: list[dict]) -> float | None:
        return (sum(r["force_closure"] == r["holds"] for r in sel) / len(sel)) if sel else None

    bins = [(-np.inf, 0.0, "margin <= 0"), (0.0, 0.05, "0 < margin < 0.05"),
            (0.05, 0.2, "0.05 <= margin < 0.2"), (0.2, np.inf, "margin >= 0.2")]
    by_margin = {name: {**table(s), "agreement": agreement(s)}
                 for lo, hi, name in bins for s in [[r for r in ok if lo < r["margin"] <= hi or
                                                      (lo == -np.inf and r["margin"] <= 0)]]}
    ebins = [(0.0, 0.01, "closure, epsilon < 0.01"), (0.01, 0.02, "closure, 0.01 <= epsilon < 0.02"),
             (0.02, np.inf, "closure, epsilon >= 0.02")]
    by_epsilon = {name: {**table(s), "agreement": agreement(s)}
                  for lo, hi, name in ebins for s in [[r for r in ok if r["force_closure"] and
                                                       lo <= r["epsilon"] < hi]]}
    sources = sorted({r["source"] for r in ok})
    target1 = [r for r in ok if r["force_closure"] and r["margin"] >= 0.05 and r["finger_radius"] > 0]
    target2 = [r for r in ok if not r["equilibrium"]]
    target3 = [r for r in ok if r["force_closure"] and r["epsilon"] >= 0.02 and r["finger_radius"] > 0]
    t_box = [r["seconds"] for r in ok if r["object"] == "box:0.1,0.06,0.04"]
    g_box = pd.grip("box:0.1,0.06,0.04", "minimal", finger_radius=0.0025, clearance=0.0025)
    verify("box:0.1,0.06,0.04", g_box)
    single = []
    for _ in range(5):
        t = time.perf_counter()
        verify("box:0.1,0.06,0.04", g_box)
        single.append(time.perf_counter() - t)
    result = {
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count()},
        "grasps": len(rows), "verified": len(ok), "errors": [r for r in rows if r["holds"] is None],
        "confusion": table(ok), "agreement": agreement(ok),
        "by_source": {s: {**table(sel), "agreement": agreement(sel)}
                      for s in sources for sel in [[r for r in ok if r["source"] == s]]},
        "by_margin": by_margin, "by_epsilon": by_epsilon,
        "by_finger_size": {name: {**table(sel), "agreement": agreement(sel)}
                           for name, sel in (("default size", [r for r in ok if r["finger_radius"] > 0]),
                                             ("point fingers", [r for r in ok if r["finger_radius"] == 0]))},
        "target_closure_margin_0.05_default_clearance_holds": {
            "grasps": len(target1), "hold": sum(r["holds"] for r in target1),
            "failures": [r for r in target1 if not r["holds"]]},
        "target_closure_epsilon_0.02_default_size_holds": {
            "grasps": len(target3), "hold": sum(r["holds"] for r in target3),
            "objects": len({r["object"] for r in target3}),
            "failures": [r for r in target3 if not r["holds"]]},
        "by_object": {name: {**table(sel), "agreement": agreement(sel)}
                      for name in sorted({r["object"] for r in ok})
                      for sel in [[r for r in ok if r["object"] == name]]},
        "target_no_equilibrium_never_holds": {
            "grasps": len(target2), "hold": sum(r["holds"] for r in target2),
            "failures": [r for r in target2 if r["holds"]]},
        "disagreements": [r for r in ok if r["force_closure"] != r["holds"]],
        "seconds_per_box_verification": {"batch_median": float(np.median(t_box)) if t_box else None,
                                         "single_minimal_grip_best_of_5": min(single)},
        "seconds_total": time.perf_counter() - t_all,
        "rows": rows,
    }
    if keep:
        result["sources"] = list(keep)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    write_json(Path(a.out), result)
    print({k: result[k] for k in ("grasps", "confusion", "agreement")})
    print("target 1:", {k: v for k, v in result["target_closure_margin_0.05_default_clearance_holds"].items()
                        if k != "failures"})
    print("target 2:", {k: v for k, v in result["target_no_equilibrium_never_holds"].items()
                        if k != "failures"})
    t3 = result["target_closure_epsilon_0.02_default_size_holds"]
    print("target 3 (epsilon >= 0.02 holds):", {k: v for k, v in t3.items() if k != "failures"})


if __name__ == "__main__":
    main()
