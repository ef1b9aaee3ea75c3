"""MuJoCo verification: physics as a test oracle for the certified decisions."""

import json
import sys

import numpy as np
import pytest

import polydactyl as pd
from polydactyl.cli import main
from polydactyl.errors import InvalidInputError, MissingDependencyError
from polydactyl.physics import PhysicsSettings, verify, verify_many, verify_passive

pytest.importorskip("mujoco", reason="the physics extra (pip install -e '.[physics]') runs these")

BOX = "box:0.1,0.06,0.04"
R = 0.0025  # the CLI's default finger radius on this box (4% of its largest radius, rounded)


@pytest.fixture(scope="module")
def box():
    return pd.load(BOX)


def test_a_closure_grip_holds_every_load(box):
    g = pd.grip(box, "closure", finger_radius=R, clearance=R)
    v = verify(box, g)
    assert g.closure and v.settled and v.holds
    assert v.counts() == {"held": v.verdicts.size, "soft": 0, "escaped": 0}
    # held means elastic: the displacement at the smallest load is far below the springs' pre-compression
    assert v.displacement[:, 0].max() < 0.1 * v.settings.preload / v.settings.stiffness * 10
    assert v.decomposed == 1 and v.placement_shift == 0


def test_figures_of_a_verification(box):
    import matplotlib

    matplotlib.use("Agg")
    from polydactyl.viz import plot_load_response, plot_verification

    v = verify(box, pd.grip(box, "closure", finger_radius=R, clearance=R))
    assert len(plot_verification(v)) == len(v.directions)
    assert len(plot_load_response(v)) == len(v.directions)


def test_an_equilibrium_only_grip_escapes(box):
    g = pd.grip(box, "equilibrium")
    assert g.equilibrium and not g.closure
    v = verify(box, g)
    assert not v.holds
    assert v.counts()["escaped"] > 0
    # the certificate c (c . w >= 0 for every contact wrench w) names the loads the grasp cannot resist:
    # balancing a load w_ext needs contact wrenches summing to -w_ext, impossible when c . w_ext > 0
    c = np.asarray(g.certificate.direction, dtype=np.float64)
    c = np.concatenate([c[:3], c[3:] * v.length / g.torque_scale])  # into the test's (F, tau / L)
    c /= np.linalg.norm(c)
    worst = v.directions @ c
    escaped = v.verdicts[:, 0] == "escaped"
    assert escaped[np.argmax(worst)]


def test_point_fingers_on_edges_do_not_hold_and_sized_fingers_do(box):
    # the report: two fingers at one edge point with different normals (one per face)
    e = np.array([-0.01, 0.03, 0.02])
    edge = {"contacts": [{"point": e.tolist(), "normal": [0, -1, 0]},
                         {"point": e.tolist(), "normal": [0, 0, -1]},
                         {"point": [0.02, -0.03, -0.01], "normal": [0, 1, 0]},
                         {"point": [0.0, 0.0, -0.02], "normal": [0, 0, 1]}], "mu": 0.0}
    assert not verify(box, edge).holds
    sized = pd.grip(box, "minimal", finger_radius=R, clearance=R, budget=5)
    v = verify(box, sized)
    assert sized.closure and v.holds


def test_frictional_plans_and_soft_antipodal_pairs(box):
    from polydactyl.synthesis.antipodal import antipodal_face_pairs

    plan = pd.plan(box, 3, 0.5, budget=1.0, finger_radius=R, clearance=R, top=2)
    for g in plan.grasps:
        v = verify(box, g.to_dict(BOX, 0.5, plan.size))
        assert v.model == "hard" and v.holds
    direct = verify(box, plan.grasps[0])  # a PlannedGrasp as it is: hard contacts, its friction and size
    assert direct.model == "hard" and direct.holds and direct.tip_radius == R
    fp = antipodal_face_pairs(box, 0.5, clearance=R, finger_radius=R, top=1)
    doc = {"contacts": [{"point": p.tolist(), "normal": n.tolist()}
                        for p, n in zip(fp.points[0], fp.normals[0], strict=True)],
           "mu": 0.5, "torsion": fp.torsion}
    soft = verify(box, doc, model="soft")
    hard = verify(box, doc, model="hard")
    # two soft fingers resist torque about their axis by torsional friction; two hard ones cannot (Nguyen)
    assert soft.holds and not hard.holds
    assert pd.force_closure(fp.points[0], fp.normals[0], 0.5, model="soft", torsion=fp.torsion).closure
    assert not pd.force_closure(fp.points[0], fp.normals[0], 0.5, cone="pyramid:8").closure


def test_gravity_and_settings(box):
    g = pd.grip(box, "closure", finger_radius=R, clearance=R)
    assert verify(box, g, settings=PhysicsSettings(gravity=True)).holds
    with pytest.raises(InvalidInputError, match="stiffness"):
        PhysicsSettings(stiffness=-1)
    with pytest.raises(InvalidInputError, match="ladder"):
        PhysicsSettings(ladder=())
    with pytest.raises(InvalidInputError, match="planar"):
        verify("rectangle:2,1", ([[1, 0], [-1, 0]], [[-1, 0], [1, 0]]))


def _l_prism(a=0.09, t=0.03, h=0.03):
    """An L-shaped prism (not convex): the L is star-shaped from its corner, so its caps are fans."""
    poly = np.array([[0, 0], [a, 0], [a, t], [t, t], [t, a], [0, a]], dtype=float) - a / 3
    n = len(poly)
    V = np.vstack([np.c_[poly, np.full(n, -h / 2)], np.c_[poly, np.full(n, h / 2)]])
    F = [[0, j + 1, j] for j in range(1, n - 1)] + [[n, n + j, n + j + 1] for j in range(1, n - 1)]
    for j in range(n):
        k = (j + 1) % n
        F += [[j, k, n + k], [j, n + k, n + j]]
    return pd.Mesh.create(V, np.array(F), name="L")


def test_non_convex_objects_are_decomposed_or_refused():
    m = _l_prism()
    assert m.trimesh.convex_hull.volume > 1.2 * m.volume
    grasp = pd.grip(m, "closure", finger_radius=0.002, clearance=0.002)
    with pytest.raises(InvalidInputError, match="convex"):
        verify(m, grasp, decompose=False)
    v = verify(m, grasp)
    assert v.decomposed >= 2 and v.holds


def test_convex_decompositions_are_kept_on_disk(tmp_path, monkeypatch):
    """A decomposition computed once is read back by a later process (the memory cache empty, CoACD not
    called) with identical pieces; a corrupt file is computed again; an empty directory name turns it off."""
    coacd = pytest.importorskip("coacd")
    from polydactyl.physics import _model

    monkeypatch.setenv("POLYDACTYL_CACHE_DIR", str(tmp_path))
    m = _l_prism()
    monkeypatch.setattr(_model, "_PIECES", {})
    first, convex = _model._collision_meshes(m, True)
    files = list((tmp_path / "coacd").glob("*.npz"))
    assert not convex and len(first) >= 2 and len(files) == 1
    real = coacd.run_coacd

    def refuse(*a, **k):
        raise AssertionError("CoACD ran again")

    monkeypatch.setattr(_model, "_PIECES", {})
    monkeypatch.setattr(coacd, "run_coacd", refuse)
    again, _ = _model._collision_meshes(m, True)
    assert len(again) == len(first)
    assert all(np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
               for a, b in zip(first, again, strict=True))
    files[0].write_bytes(b"not an npz")
    monkeypatch.setattr(_model, "_PIECES", {})
    with pytest.raises(AssertionError, match="ran again"):
        _model._collision_meshes(m, True)
    monkeypatch.setattr(coacd, "run_coacd", real)
    monkeypatch.setattr(_model, "_PIECES", {})
    fresh, _ = _model._collision_meshes(m, True)  # the corrupt file replaced by a good one
    assert len(fresh) == len(first) and _model._read_pieces(str(files[0])) is not None
    off = tmp_path / "off"
    monkeypatch.setenv("POLYDACTYL_CACHE_DIR", "")
    assert _model.cache_dir() is None
    monkeypatch.setattr(_model, "_PIECES", {})
    _model._collision_meshes(m, True)
    assert not off.exists() and len(list((tmp_path / "coacd").glob("*.npz"))) == 1


def test_missing_mujoco_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(MissingDependencyError, match=r"polydactyl\[physics\]"):
        verify(BOX, ([[0.05, 0, 0]], [[-1, 0, 0]]))


def test_compliant_grasps_agree_with_the_passive_decision():
    # the ellipse example: unstable at stiffness I and preload 50, stable with the stiff fix
    bad = verify_passive("examples/passive/seed_two_fingers.json")
    good = verify_passive("examples/passive/two_fingers_stiff.json")
    assert not bad.stable and bad.growth.max() > 100 and not bad.decision["stable"]
    assert good.stable and good.decision["stable"] and good.agrees and bad.agrees
    sphere = verify_passive("examples/passive/sphere_three_fingers.json")
    assert sphere.stable and sphere.agrees
    with pytest.raises(InvalidInputError, match="rigid"):
        verify_passive("examples/passive/rigid_and_compliant.json")


def test_batch_and_cli(tmp_path, capsys, box):
    g1 = pd.grip(box, "closure", finger_radius=R, clearance=R).to_dict()
    g2 = pd.grip(box, "equilibrium").to_dict()
    res = verify_many(BOX, [g1, g2, {"contacts": []}], workers=2)
    assert res[0]["ok"] and res[0]["result"]["holds"]
    assert res[1]["ok"] and not res[1]["result"]["holds"]
    assert not res[2]["ok"] and "contacts" in res[2]["error"]
    one = tmp_path / "g.json"
    one.write_text(json.dumps(g1))
    assert main(["verify", BOX, str(one), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["holds"] and doc["counts"]["escaped"] == 0
    many = tmp_path / "g.jsonl"
    many.write_text(json.dumps(g1) + "\n" + json.dumps(g2) + "\n")
    assert main(["verify", BOX, str(many), "--json", "--workers", "2"]) == 0
    out = capsys.readouterr()
    doc = json.loads(out.out)
    assert doc["holds"] == 1 and len(doc["results"]) == 2 and "2/2" in out.err
    bad = tmp_path / "bad.json"
    bad.write_bytes(b"\xff\xfe")
    assert main(["verify", BOX, str(bad)]) == 2
    assert "UTF-8" in capsys.readouterr().err
    assert main(["passive", "examples/passive/seed_two_fingers.json", "--no-sets", "--mujoco", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["mujoco"]["stable"] is False and doc["mujoco"]["agrees"] is True


def test_region_grasps_hold():
    from polydactyl.regions import force_closure_regions

    t = pd.load("tetrahedron")
    m = pd.Mesh.create(t.vertices * 0.05, t.faces, name="tetrahedron 5 cm")
    s = pd.FingerSize.auto(m)
    res = force_closure_regions(m, fingers=4, mu=0.2, finger_radius=s.radius, clearance=s.clearance, top=1)
    r = res.results[0]
    doc = {**r.grasp(), "finger_radius": s.radius}
    assert verify(m, doc, model="hard").holds
    for pts in r.sample(2, seed=3):
        g = {"contacts": [{"point": p.tolist(), "normal": n.tolist()}
                          for p, n in zip(pts, r.normals, strict=True)], "mu": 0.2}
        assert pd.force_closure(pts, r.normals, 0.2, cone="pyramid:8").closure
        assert verify(m, g).holds
