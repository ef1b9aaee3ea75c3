import json

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

import polydactyl as pd
from conftest import random_rotation
from polydactyl.cli import main
from polydactyl.errors import DegenerateGeometryError, InfeasibleError
from polydactyl.objects import Mesh, Polygon
from polydactyl.synthesis import boundary_wrenches

POLYS = ["rectangle:2,1", "regular-polygon:5", "ellipse:2,1", "superellipse:2,1,4"]
MESHES = ["box:2,1,0.5", "tetrahedron", "octahedron", "icosphere:2", "ellipsoid:3,2,1"]
BOUND = {2: {"equilibrium": 4, "closure": 6, "minimal": 4},
         3: {"equilibrium": 7, "closure": 12, "minimal": 7}}


def _on_boundary(g):
    s = g.solid
    if isinstance(s, Polygon):
        e = s.edges[g.faces]
        d = e[:, 1] - e[:, 0]
        u = np.einsum("ij,ij->i", g.points - e[:, 0], d) / np.einsum("ij,ij->i", d, d)
        off = np.abs((g.points[:, 0] - e[:, 0, 0]) * d[:, 1] - (g.points[:, 1] - e[:, 0, 1]) * d[:, 0])
        return np.all((u > -1e-9) & (u < 1 + 1e-9)) and off.max() < 1e-9 * s.largest_radius
    tri = s.vertices[s.faces[g.faces]]
    n = s.face_normals[g.faces]
    plane = np.abs(np.einsum("ij,ij->i", g.points - tri[:, 0], n))
    return plane.max() < 1e-7 * s.largest_radius and np.allclose(g.normals, -n, atol=1e-9)


@pytest.mark.parametrize("spec", POLYS + MESHES)
@pytest.mark.parametrize("kind", ["equilibrium", "closure", "minimal"])
def test_grips_respect_bounds_and_certificates(spec, kind):
    g = pd.grip(spec, kind, budget=5)
    d = g.dimension
    assert g.fingers <= BOUND[d][kind]
    if kind == "minimal":
        assert g.fingers == BOUND[d][kind]
    assert g.equilibrium and g.residual < 1e-9
    assert g.forces.sum() == pytest.approx(1.0) and np.all(g.forces > 0)
    if kind != "equilibrium":
        assert g.closure and g.margin > 1e-6
    # the certificate is the foundation's independent decision on the returned contacts
    again = pd.force_closure(g.points, g.normals, torque_reference=g.torque_reference,
                             torque_scale=g.torque_scale)
    assert bool(again.closure) == g.closure
    assert _on_boundary(g)
    doc = g.to_dict()
    assert len(doc["contacts"]) == g.fingers and doc["cone"] == "frictionless"


def test_boundary_weights_balance_by_divergence():
    for spec in ["rectangle:2,1", "box:2,1,0.5", "icosphere:3"]:
        s = pd.load(spec)
        _, _, W, w, _ = boundary_wrenches(s)
        assert np.linalg.norm(w @ W) < 1e-12 * w.sum()


@pytest.mark.parametrize("spec", ["disc", "sphere", "cylinder:1,2", "ellipsoid:2,2,1"])
def test_exceptional_objects_have_no_closure_grip(spec):
    for kind in ("closure", "minimal"):
        with pytest.raises(InfeasibleError, match="exceptional"):
            pd.grip(spec, kind)
    assert pd.grip(spec, "equilibrium").equilibrium


def test_surface_of_revolution_is_refused():
    v = np.linspace(0, np.pi, 33)
    sor = pd.SurfaceOfRevolution(np.c_[np.sin(v) * (1 + 0.3 * np.cos(2 * v)), -np.cos(v)])
    with pytest.raises(InfeasibleError, match="surface of revolution"):
        pd.grip(sor, "closure")


def test_near_exceptional_mesh_reports_tiny_margin(tmp_path):
    path = tmp_path / "fine_cylinder.stl"
    trimesh.creation.cylinder(radius=1, height=2, sections=256).export(path)
    fine = pd.grip(str(path), "closure")
    box = pd.grip("box:2,1,0.5", "closure")
    # the scale-free margin cannot see the weak direction (torque about the axis); the conditioning can
    assert fine.closure and fine.margin > 0
    assert 0 < fine.conditioning < 0.1 * box.conditioning


def test_unbalanced_boundary_is_refused():
    tm = trimesh.creation.box()
    open_mesh = Mesh(np.asarray(tm.vertices), np.asarray(tm.faces)[1:], name="open box")  # unvalidated
    with pytest.raises(DegenerateGeometryError, match="do not balance"):
        pd.grip(open_mesh, "equilibrium")


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_grips_on_random_convex_meshes_and_rigid_motion(seed):
    rng = np.random.default_rng(seed)
    hull = trimesh.convex.convex_hull(rng.normal(size=(40, 3)))
    m = Mesh.create(hull.vertices, hull.faces)
    R = random_rotation(rng, 3)
    moved = Mesh.create(np.asarray(hull.vertices) @ R.T * 3 + 1, hull.faces)
    for obj in (m, moved):
        eq = pd.grip(obj, "equilibrium")
        cl = pd.grip(obj, "closure")
        assert eq.equilibrium and eq.fingers <= 7
        assert cl.closure and cl.fingers <= 12


def test_cli_grip(tmp_path, capsys):
    png = tmp_path / "g.png"
    assert main(["grip", "rectangle:2,1", "--minimal", "--json", "--plot", str(png)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["fingers"] == 4 and doc["force_closure"] is True and doc["kind"] == "minimal"
    assert all({"point", "normal", "force"} <= set(c) for c in doc["contacts"])
    assert png.stat().st_size > 1000
    assert main(["grip", "box:2,1,0.5", "--equilibrium", "--plot", str(tmp_path / "b.png")]) == 0
    assert "equilibrium grip" in capsys.readouterr().out
    # a proof that none exists is an answer (issue 27), not a failure
    assert main(["grip", "disc", "--closure"]) == 0
    out = capsys.readouterr().out
    assert "no closure grip exists" in out and "exceptional" in out


def test_real_mesh_regression_degenerate_pivots():
    pybullet_data = pytest.importorskip("pybullet_data")
    import os

    from polydactyl.objects.mesh import mesh_bodies

    body = mesh_bodies(os.path.join(pybullet_data.getDataPath(), "random_urdfs/015/015.obj"))[0]
    for kind in ("equilibrium", "closure", "minimal"):
        g = pd.grip(body, kind, budget=3)
        assert g.equilibrium and (kind == "equilibrium" or g.closure)


@pytest.mark.parametrize("scale,shift", [(1e-6, 1e6), (1e3, -1e6)])
def test_grips_and_plans_far_from_the_origin(scale, shift):
    """Regression: the bunny scaled by 1e-6 and moved by 1e6 was refused by grip (boundary wrenches 'do not
    balance', residual 3e-6) because midpoints were formed in absolute coordinates; now every construction
    works relative to the centroid and the verdicts are those at the origin."""
    pybullet_data = pytest.importorskip("pybullet_data")
    import os

    from polydactyl.objects import Mesh, load

    m0 = load(os.path.join(pybullet_data.getDataPath(), "bunny.obj"))
    m = Mesh.create(m0.vertices * scale + shift, m0.faces)
    assert m.info()["volume"] == pytest.approx(m0.info()["volume"] * scale**3, rel=1e-3)
    assert not m.info()["exceptional"]
    for kind in ("closure", "minimal"):
        g = pd.grip(m, kind, budget=5)
        assert g.closure and g.fingers <= (12 if kind == "closure" else 7)
        # an independent check of the certificate: the grasp moved back to the origin is force closure too
        back = (g.points - shift) / scale
        assert pd.force_closure(back, g.normals).closure
    p = pd.plan(m, 3, 0.5, budget=2)
    assert p.grasps and all(q.certificate.closure for q in p.grasps)


@pytest.mark.parametrize("spec", ["regular-polygon:6", "regular-polygon:8", "box:2,1,0.5",
                                  "box:0.1,0.06,0.04", "icosahedron", "octahedron:1", "ellipse:2,1"])
@pytest.mark.parametrize("kind", ["equilibrium", "closure", "minimal"])
def test_every_finger_of_a_grip_pushes(spec, kind):
    """No grip lists a finger that carries nothing (a hexagon's equilibrium grip had one at 2.5e-12 of the
    largest force): idle fingers leave an equilibrium grip, and a closure grip reports forces in which every
    finger pushes; the forces still balance."""
    import polydactyl as pd

    o = pd.load(spec)
    g = pd.grip(o, kind)
    f = np.asarray(g.forces, dtype=float)
    assert f.min() > 1e-6 * f.max(), f
    w = pd.wrench(g.points, g.normals, torque_reference=o.centroid, torque_scale=o.largest_radius)
    assert np.linalg.norm(f @ w) <= 1e-9 * np.abs(w).max()
    assert g.equilibrium and (kind == "equilibrium" or g.closure)
