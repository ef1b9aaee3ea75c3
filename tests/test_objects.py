import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.path import Path as MplPath
from scipy.special import ellipe

import polydactyl as pd
from conftest import random_rotation
from polydactyl.errors import DegenerateGeometryError, InvalidInputError
from polydactyl.objects import (
    SHAPES,
    Ellipse,
    Ellipsoid,
    FourierCurve,
    Mesh,
    MultiBodyError,
    PeriodicSpline,
    Polygon,
    Sphere,
    Superellipse,
    Superquadric,
    SurfaceOfRevolution,
)

trimesh = pytest.importorskip("trimesh")

# ------------------------------------------------------------------------------------------- polygons

L_SHAPE = [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]


def test_polygon_closed_forms():
    p = Polygon.create(L_SHAPE)
    assert p.area == pytest.approx(3.0)
    # L = unit squares at (0.5,0.5), (1.5,0.5), (0.5,1.5)
    np.testing.assert_allclose(p.centroid, [2.5 / 3, 2.5 / 3])
    assert p.perimeter == pytest.approx(8.0)
    assert not p.is_convex
    assert p.largest_radius == pytest.approx(np.linalg.norm(np.array([2, 0]) - 2.5 / 3))
    np.testing.assert_allclose(p.inward_normals[0], [0, 1])
    hull = p.convex_hull()
    assert hull.area == pytest.approx(3.5) and hull.is_convex


def test_polygon_orientation_normalised():
    p = Polygon.create(L_SHAPE[::-1])
    assert p.area > 0 and p.changes == ("reversed the vertex order to counter-clockwise",)


def test_polygon_inward_normals_point_inside(rng):
    p = Polygon.create(L_SHAPE)
    pts, nrm = p.sample_boundary(500, seed=rng)
    inside = MplPath(p.vertices).contains_points(pts + 1e-6 * nrm)
    outside = MplPath(p.vertices).contains_points(pts - 1e-6 * nrm)
    assert inside.all() and not outside.any()


def test_polygon_boundary_parametrisation():
    p = Polygon.create(L_SHAPE)
    q, n = p.boundary([0.0, 1.0, 2.5, 8.0, -0.5])
    np.testing.assert_allclose(q, [[0, 0], [1, 0], [2, 0.5], [0, 0], [0, 0.5]])
    np.testing.assert_allclose(n[2], [-1, 0])


def test_polygon_sampling_uniform_by_length():
    p = Polygon.create([[0, 0], [3, 0], [3, 1], [0, 1]])
    pts, _ = p.sample_boundary(80_000, seed=1)
    on_long = np.isclose(pts[:, 1], 0) | np.isclose(pts[:, 1], 1)
    assert on_long.mean() == pytest.approx(6 / 8, abs=0.01)
    a, _ = p.sample_boundary(10, seed=3)
    b, _ = p.sample_boundary(10, seed=3)
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    "verts,err,match",
    [
        ([[0, 0], [1, 1], [1, 0], [0, 1]], DegenerateGeometryError, "intersect"),
        ([[0, 0], [1, 0], [1, 0], [0, 1]], InvalidInputError, "coincide"),
        ([[0, 0], [1, 0], [2, 0], [1, 1]], InvalidInputError, "collinear"),
        ([[0, 0], [1, 0]], InvalidInputError, "at least 3"),
        ([[0, 0], [1, np.nan], [0, 1]], InvalidInputError, "NaN"),
        ([[0, 0], [1, 0], [0, 1], [0, 0]], InvalidInputError, "repeats the first"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], InvalidInputError, "shape"),
        ([[0, 0], [2, 0], [2, 2], [1, 0], [0, 2]], DegenerateGeometryError, "intersect|touches"),
    ],
)
def test_polygon_bad_input(verts, err, match):
    with pytest.raises(err, match=match):
        Polygon.create(verts)


def test_polygon_clean_reports_changes():
    p = Polygon.create([[0, 0], [1, 0], [1, 0], [2, 0], [2, 1], [0, 1]], clean=True)
    assert p.n == 4
    assert any("repeated" in c for c in p.changes) and any("collinear" in c for c in p.changes)


@given(st.integers(0, 2**31 - 1), st.floats(0.01, 100))
def test_polygon_rigid_motion(seed, s):
    rng = np.random.default_rng(seed)
    p = Polygon.create(L_SHAPE)
    R = random_rotation(rng, 2)
    t = rng.normal(size=2)
    q = Polygon.create(s * p.vertices @ R.T + t)
    assert q.area == pytest.approx(s * s * p.area)
    np.testing.assert_allclose(q.centroid, s * p.centroid @ R.T + t, atol=1e-9 * s)
    np.testing.assert_allclose(q.inward_normals, p.inward_normals @ R.T, atol=1e-12)


def test_polygon_is_not_exceptional():
    assert pd.load("regular-polygon:50").wrench_rank() == 3


# ------------------------------------------------------------------------------------------- meshes


def test_box_closed_forms():
    m = pd.load("box:2,1,0.5")
    assert m.volume == pytest.approx(1.0) and m.area == pytest.approx(7.0)
    np.testing.assert_allclose(m.centroid, 0, atol=1e-12)
    assert m.largest_radius == pytest.approx(np.sqrt(1 + 0.25 + 0.0625))
    assert len(m.facets) == 6
    areas = sorted(f.area for f in m.facets)
    np.testing.assert_allclose(areas, [0.5, 0.5, 1, 1, 2, 2])
    for f in m.facets:
        np.testing.assert_allclose(np.cross(f.a, f.b), f.normal, atol=1e-12)
        assert f.polygon.n == 4 and f.polygon.area == pytest.approx(f.area)
        world = f.to_world(f.polygon.vertices)
        # the facet's corners are box corners, and lie in its plane
        assert np.allclose(np.abs(world), [1, 0.5, 0.25])
        np.testing.assert_allclose(f.to_uv(world), f.polygon.vertices, atol=1e-12)
        np.testing.assert_allclose(f.inward_normal @ (world[0] - m.centroid) < 0, True)


def test_tetrahedron_and_icosphere():
    t = pd.load("tetrahedron:2")
    assert t.volume == pytest.approx(8 / (6 * np.sqrt(2)))
    assert len(t.facets) == 4 and all(f.polygon.n == 3 for f in t.facets)
    ico = pd.load("icosphere:4")
    assert ico.volume == pytest.approx(4 / 3 * np.pi, rel=5e-3)
    assert not ico.exceptional


def test_cylinder_is_exceptional_analytically():
    c = pd.load("cylinder:1,2")
    assert c.exceptional and c.wrench_rank() == 6  # its 64-gon mesh is, barely, not
    assert c.volume == pytest.approx(np.pi * 2, rel=0.01)


def _box_tm():
    return trimesh.creation.box(extents=(1, 2, 3))


def test_file_refusals_say_whether_repair_loads_them(tmp_path):
    """A refused file's message says, having tried, whether repair=True loads it and what it changes."""
    tm = _box_tm()
    v, f = np.asarray(tm.vertices), np.asarray(tm.faces)
    open_box = tmp_path / "open.obj"
    trimesh.Trimesh(v, f[1:], process=False).export(open_box)
    with pytest.raises(DegenerateGeometryError, match=r"open .*repair=True \(CLI: --repair\) loads it, "
                                                      r"changing: .*filled") as exc:
        pd.load(str(open_box))
    assert "to attempt a repair" not in str(exc.value)
    assert pd.load(str(open_box), repair=True).volume == pytest.approx(6.0)
    # a flat sheet encloses nothing: repair cannot make it a solid, and says so
    sheet = tmp_path / "sheet.obj"
    trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 0]],
                    [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]], process=False).export(sheet)
    with pytest.raises(DegenerateGeometryError, match=r"repair=True \(CLI: --repair\) does not fix it: "):
        pd.load(str(sheet))
    with pytest.raises(DegenerateGeometryError) as plain:
        pd.load(str(sheet), repair=True)
    assert "does not fix it" not in str(plain.value)


def test_mesh_validation_errors_and_repair():
    tm = _box_tm()
    v, f = np.asarray(tm.vertices), np.asarray(tm.faces)
    with pytest.raises(DegenerateGeometryError, match="open"):
        Mesh.create(v, f[1:])
    rep = Mesh.create(v, f[1:], repair=True)
    assert rep.volume == pytest.approx(6.0) and any("filled" in r for r in rep.repairs)
    flipped = f.copy()
    flipped[0] = flipped[0, ::-1]
    with pytest.raises(DegenerateGeometryError, match="consistently oriented"):
        Mesh.create(v, flipped)
    fixed = Mesh.create(v, flipped, repair=True)
    assert fixed.volume == pytest.approx(6.0) and any("winding" in r for r in fixed.repairs)
    with pytest.raises(DegenerateGeometryError, match="inward"):
        Mesh.create(v, f[:, ::-1])
    assert Mesh.create(v, f[:, ::-1], repair=True).volume == pytest.approx(6.0)
    bad = v.copy()
    bad[0, 0] = np.nan
    with pytest.raises(InvalidInputError, match="NaN"):
        Mesh.create(bad, f)
    with pytest.raises(InvalidInputError, match="face indices"):
        Mesh.create(v, f + 100)
    with pytest.raises(InvalidInputError, match="shape"):
        Mesh.create(v[:, :2], f)


def test_degenerate_face_detected():
    tm = _box_tm()
    v, f = np.asarray(tm.vertices), np.asarray(tm.faces)
    a, b, c = f[0]
    m = len(v)
    v2 = np.vstack([v, (v[a] + v[b]) / 2])
    # split face (a, b, c) at the midpoint m of a-b and close the seam with the sliver (a, b, m)
    f2 = np.vstack([f[1:], [[a, m, c], [m, b, c], [a, b, m]]])
    with pytest.raises(DegenerateGeometryError, match="1 degenerate"):
        Mesh.create(v2, f2, exact_union=False)
    pytest.importorskip("igl")
    # by default the solid it bounds (the box: the sliver has no area) is taken exactly
    box = Mesh.create(v2, f2)
    assert box.model == "exact union of the solid it bounds"
    assert box.volume == pytest.approx(float(tm.volume), rel=1e-12)


def test_self_intersection_detected():
    ico = trimesh.creation.icosphere(3)
    v = np.asarray(ico.vertices).copy()
    v[0] = -1.5 * v[0]  # pull one vertex through the far side: its fan crosses the surface
    with pytest.raises(DegenerateGeometryError, match="crosses itself"):
        Mesh.create(v, ico.faces, exact_union=False)
    m = Mesh.create(v, ico.faces, check_self_intersection=False)
    assert not m.self_intersection_checked
    assert pd.load("icosphere:3").self_intersection_checked


def _winding_numbers(p, v, f):
    """Generalised winding number of points w.r.t. a triangle surface (Van Oosterom-Strackee solid angles)."""
    a, b, c = (v[f[:, k]][None] - p[:, None] for k in range(3))
    la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
    num = np.einsum("pfi,pfi->pf", a, np.cross(b, c))
    den = (la * lb * lc + np.einsum("pfi,pfi->pf", a, b) * lc + np.einsum("pfi,pfi->pf", b, c) * la
           + np.einsum("pfi,pfi->pf", c, a) * lb)
    return (2 * np.arctan2(num, den)).sum(axis=1) / (4 * np.pi)


def test_self_crossing_surface_becomes_the_solid_of_winding_number_at_least_one():
    pytest.importorskip("igl")
    ico = trimesh.creation.icosphere(2)
    v = np.asarray(ico.vertices).copy()
    v[0] = -1.5 * v[0]
    m = Mesh.create(v, ico.faces)
    assert m.model.startswith("exact union")
    # independent check: points inside the result (trimesh's ray test on the valid surface) are exactly
    # those of winding number >= 1 about the crossing input (solid angles), away from the surface
    rng = np.random.default_rng(0)
    p = rng.uniform(-1.6, 1.6, size=(3000, 3))
    w = _winding_numbers(p, v, np.asarray(ico.faces))
    clear = np.abs(w - np.round(w)) < 1e-6
    inside = trimesh.Trimesh(m.vertices, m.faces, process=False).contains(p)
    assert clear.mean() > 0.95
    assert np.array_equal(inside[clear], np.round(w[clear]) >= 1)
    assert np.any(np.round(w) != 0) and np.any(np.round(w) >= 1)


@pytest.mark.slow
def test_tri_tri_cases():
    from polydactyl.objects._selfx import tri_tri

    T = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    crossing = np.array([[0.2, 0.2, -1], [0.2, 0.2, 1], [0.3, 0.25, 1]], float)
    above = crossing + [0, 0, 1.5]
    beside = crossing + [2, 0, 0]
    coplanar_overlap = T + [0.3, 0.3, 0]
    coplanar_apart = T + [3, 0, 0]
    touching_edge = np.array([[1, 0, 0], [0, 1, 0], [1, 1, 0]], float) + [0, 0, 0]
    assert tri_tri(T, crossing, 1e-12) and tri_tri(crossing, T, 1e-12)
    assert not tri_tri(T, above, 1e-12)
    assert not tri_tri(T, beside, 1e-12)
    assert tri_tri(T, coplanar_overlap, 1e-12)
    assert not tri_tri(T, coplanar_apart, 1e-12)
    assert not tri_tri(T, touching_edge + [1e-3, 1e-3, 0], 1e-12)
    # coplanar and facing the other way: solids touching face to face, not a crossing
    assert not tri_tri(T, coplanar_overlap[::-1], 1e-12)
    # a face cutting through T's plane along T's edge x = 0, in the plane x = x0 + (x1 - x0) y: each face is
    # strictly on both sides of the other's plane and their intervals on the common line overlap, but the
    # cut runs 2.5e-8 outside T (rounding after an exact boolean): touching, not crossing; 1e-3 inside, it
    # crosses
    def cut(x0, x1):
        return np.array([[x0 + (x1 - x0) * 0.2, 0.2, -1], [x0 + (x1 - x0) * 0.8, 0.8, 1], [-1, 0.5, 0.2]])

    assert not tri_tri(T, cut(1e-13, -5e-8), 1e-8) and not tri_tri(cut(1e-13, -5e-8), T, 1e-8)
    assert tri_tri(T, cut(2e-3, 1e-3), 1e-8) and tri_tri(cut(2e-3, 1e-3), T, 1e-8)


def test_multibody():
    a = trimesh.creation.box(extents=(1, 1, 1))
    b = trimesh.creation.box(extents=(2, 2, 2))
    b.apply_translation([5, 0, 0])
    both = trimesh.util.concatenate([a, b])
    u = Mesh.create(both.vertices, both.faces, name="two")
    assert u.model.startswith("union of 2 bodies") and u.volume == pytest.approx(9.0)
    assert any("union" in r for r in u.repairs)
    # with a body that is not a closed surface there is no union: the bodies are listed
    c = trimesh.creation.box(extents=(1, 1, 1))
    c.apply_translation([0, 9, 0])
    c.update_faces(np.arange(len(c.faces)) != 0)
    bad = trimesh.util.concatenate([a, b, c])
    with pytest.raises(MultiBodyError, match="3 separate bodies") as exc:
        Mesh.create(bad.vertices, bad.faces, name="three")
    assert [d["volume"] for d in exc.value.bodies][:2] == pytest.approx([8.0, 1.0])
    with pytest.raises(DegenerateGeometryError, match="open"):
        Mesh.create(bad.vertices, bad.faces, name="three", body="union")
    assert Mesh.create(both.vertices, both.faces, body="largest").volume == pytest.approx(8.0)
    assert Mesh.create(both.vertices, both.faces, body=1).volume == pytest.approx(1.0)
    with pytest.raises(InvalidInputError, match="body must be"):
        Mesh.create(both.vertices, both.faces, body=5)


def test_validation_agrees_with_trimesh(rng):
    from polydactyl.objects.mesh import validate_surface

    base = trimesh.creation.icosphere(2)
    for _ in range(30):
        f = np.asarray(base.faces).copy()
        k = rng.integers(0, 3)
        if k == 1:
            f = np.delete(f, rng.integers(len(f)), axis=0)
        elif k == 2:
            i = rng.integers(len(f))
            f[i] = f[i, ::-1]
        rep = validate_surface(np.asarray(base.vertices), f, 1e-9)
        tm = trimesh.Trimesh(base.vertices, f, process=False)
        assert rep.closed == tm.is_watertight
        assert (rep.closed and rep.oriented) == (tm.is_watertight and tm.is_winding_consistent)


@pytest.mark.parametrize("ext", [".stl", ".obj", ".ply", ".off", ".glb"])
def test_mesh_file_formats(tmp_path, ext):
    path = tmp_path / f"box{ext}"
    _box_tm().export(path)
    m = pd.load(str(path))
    assert m.volume == pytest.approx(6.0)
    assert m.name == str(path)


def test_mesh_file_errors(tmp_path):
    with pytest.raises(InvalidInputError, match="no such file"):
        pd.load(str(tmp_path / "missing.stl"))
    (tmp_path / "x.xyz").write_text("1 2 3")
    with pytest.raises(InvalidInputError, match="unknown file type"):
        pd.load(str(tmp_path / "x.xyz"))
    (tmp_path / "bad.ply").write_text("not a ply file at all")
    with pytest.raises(InvalidInputError, match="could not read|no triangle faces"):
        pd.load(str(tmp_path / "bad.ply"))


def test_mesh_sampling_area_uniform_on_faces():
    m = pd.load("box:3,1,1")
    p, n = m.sample_boundary(60_000, seed=0)
    # every sample lies on the face whose inward normal it carries
    axis = np.argmax(np.abs(n), 1)
    off = np.abs(np.einsum("ij,ij->i", p, -n) - np.abs(p)[np.arange(len(p)), axis])
    assert off.max() < 1e-12
    on_x = np.abs(n[:, 0]) > 0.5
    assert on_x.mean() == pytest.approx(2 / 14, abs=0.01)


# ------------------------------------------------------------------------------------------- curves


def test_ellipse_closed_forms():
    e = Ellipse(2.0, 1.0)
    t = np.linspace(0, 2 * np.pi, 101)
    k = e.curvature(t)
    np.testing.assert_allclose(k, 2 / (4 * np.sin(t) ** 2 + np.cos(t) ** 2) ** 1.5, rtol=1e-12)
    assert e.arc_length == pytest.approx(4 * 2 * ellipe(1 - 1 / 4), rel=1e-10)
    u = np.c_[np.cos(t), np.sin(t)]
    np.testing.assert_allclose(e.support(u), Curve_support_generic(e, u), rtol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(e.tangent(t), axis=1), 1)
    assert np.all(np.einsum("ij,ij->i", e.normal(t), -e.point(t)) > 0)
    assert not e.exceptional and Ellipse(1.5, 1.5).exceptional


def Curve_support_generic(curve, u):
    from polydactyl.objects.smooth import Curve

    return Curve.support(curve, u)


def test_arc_length_parametrisation_roundtrip():
    e = Superellipse(2, 1, 4)
    s = np.linspace(0, e.arc_length, 50, endpoint=False)
    np.testing.assert_allclose(e.arc_length_at(e.parameter_at(s)), s, atol=1e-9)


def test_superellipse():
    se = Superellipse(2.0, 1.0, 4.0)
    t = np.linspace(0, 2 * np.pi, 200)
    p = se.point(t)
    np.testing.assert_allclose(np.abs(p[:, 0] / 2) ** 4 + np.abs(p[:, 1]) ** 4, 1, atol=1e-12)
    gx = 4 * np.sign(p[:, 0]) * np.abs(p[:, 0] / 2) ** 3 / 2
    gy = 4 * np.sign(p[:, 1]) * np.abs(p[:, 1]) ** 3
    grad = np.c_[gx, gy]
    g = -grad / np.linalg.norm(grad, axis=1, keepdims=True)
    np.testing.assert_allclose(se.normal(t), g, atol=1e-9)
    from polydactyl.objects.smooth import Curve

    assert se.area == pytest.approx(Curve.area.func(se), rel=1e-9)
    # n = 2 is the ellipse (a different parametrisation of the same curve)
    q = Superellipse(2, 1, 2).point(t)
    np.testing.assert_allclose((q[:, 0] / 2) ** 2 + q[:, 1] ** 2, 1, atol=1e-12)
    with pytest.raises(InvalidInputError, match=">= 2"):
        Superellipse(1, 1, 1.5)


def test_fourier_curve():
    c = FourierCurve([[1.0, 0.0]], [[0.0, 1.0]], [3, 4])  # circle of radius 1 at (3, 4)
    np.testing.assert_allclose(c.centroid, [3, 4], atol=1e-9)
    assert c.area == pytest.approx(np.pi) and c.exceptional
    cw = FourierCurve([[1.0, 0.0]], [[0.0, -1.0]])
    assert cw.changes and cw.area == pytest.approx(np.pi)
    wobbly = FourierCurve([[1.0, 0.0], [0.0, 0.0], [0.1, 0.0]], [[0.0, 1.0], [0.0, 0.0], [0.0, 0.1]])
    assert not wobbly.exceptional
    with pytest.raises(DegenerateGeometryError, match="not simple"):
        FourierCurve([[0.0, 0.0], [1.0, 0.0]], [[0.0, 1.0], [0.0, 0.0]])  # a figure eight-ish


def test_periodic_spline_interpolates():
    a = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    pts = np.c_[2 * np.cos(a), np.sin(a)]
    sp = PeriodicSpline(pts)
    chord = np.r_[0, np.cumsum(np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1))]
    np.testing.assert_allclose(sp.point(chord[:-1]), pts, atol=1e-12)
    assert sp.area == pytest.approx(2 * np.pi, rel=0.01)
    np.testing.assert_allclose(sp.point(0.0), sp.point(sp.period), atol=1e-12)


# ------------------------------------------------------------------------------------------- surfaces


def test_ellipsoid():
    e = Ellipsoid(3, 2, 1)
    p, n = e.sample_boundary(5000, seed=0)
    np.testing.assert_allclose((p[:, 0] / 3) ** 2 + (p[:, 1] / 2) ** 2 + p[:, 2] ** 2, 1, atol=1e-12)
    g = p / np.array([9, 4, 1])
    np.testing.assert_allclose(n, -g / np.linalg.norm(g, axis=1, keepdims=True), atol=1e-12)
    assert e.volume == pytest.approx(8 * np.pi)
    assert not e.exceptional and Ellipsoid(2, 2, 1).exceptional


def test_sphere_sampling_is_area_uniform():
    from scipy.stats import kstest

    p, n = Sphere(2.0).sample_boundary(20_000, seed=5)
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 2)
    np.testing.assert_allclose(n, -p / 2, atol=1e-12)
    # Archimedes: z is uniform on [-r, r]
    assert kstest(p[:, 2], "uniform", args=(-2, 4)).pvalue > 1e-3
    assert Sphere(2.0).area == pytest.approx(16 * np.pi, rel=1e-5)


def test_superquadric():
    s = Superquadric(1, 2, 1.5, 0.4, 0.7)
    p, n = s.sample_boundary(3000, seed=0)
    np.testing.assert_allclose(s._implicit(p), 1, atol=1e-10)
    # normals are perpendicular to the surface: finite differences of the parametrisation
    u = np.random.default_rng(0).uniform(0.1, 1.4, 50)
    v = np.random.default_rng(1).uniform(0.1, 1.4, 50)
    h = 1e-6
    pu = (s.point(u + h, v) - s.point(u - h, v)) / (2 * h)
    pv = (s.point(u, v + h) - s.point(u, v - h)) / (2 * h)
    nn = s.normal(u, v)
    assert np.abs(np.einsum("ij,ij->i", nn, pu)).max() < 1e-6
    assert np.abs(np.einsum("ij,ij->i", nn, pv)).max() < 1e-6
    ell = Superquadric(3, 2, 1, 1, 1)
    assert ell.volume == pytest.approx(Ellipsoid(3, 2, 1).volume)
    assert ell.area == pytest.approx(Ellipsoid(3, 2, 1).area, rel=1e-4)
    assert not s.exceptional and Superquadric(1, 1, 2, 0.5, 1.0).exceptional
    with pytest.raises(InvalidInputError, match=r"\(0, 1\]"):
        Superquadric(1, 1, 1, 1.5, 0.5)


def test_surface_of_revolution_sphere_profile():
    v = np.linspace(0, np.pi, 41)
    s = SurfaceOfRevolution(np.c_[np.sin(v), -np.cos(v)])
    assert s.volume == pytest.approx(4 / 3 * np.pi, rel=1e-3)
    assert s.exceptional and s.wrench_rank() < 6
    p, n = s.sample_boundary(2000, seed=0)
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 1, atol=2e-3)
    assert np.all(np.einsum("ij,ij->i", n, -p) > 0.99)
    with pytest.raises(InvalidInputError, match="axis"):
        SurfaceOfRevolution([[1, 0], [1, 1], [0, 2]])


# ------------------------------------------------------------------------------------------- catalog


@pytest.mark.parametrize("name", list(SHAPES))
def test_every_catalog_shape_loads(name):
    sh = SHAPES[name]
    req = len(sh.args) - len(sh.defaults)
    args = {"box": "2,1,0.5", "ellipsoid": "3,2,1", "superquadric": "1,1,1",
            "regular-polygon": "6", "rectangle": "2,1", "ellipse": "2,1", "superellipse": "2,1"}
    spec = f"{name}:{args[name]}" if req else name
    o = pd.load(spec)
    assert o.dimension == sh.dimension and o.kind == sh.kind
    info = o.info()
    assert info["largest_radius"] > 0 and isinstance(info["exceptional"], bool)
    p, n = o.sample_boundary(100, seed=0)
    assert p.shape == (100, sh.dimension)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1)


def test_catalog_sizes():
    assert pd.load("box:2,3,4").volume == pytest.approx(24)
    assert pd.load("cube:2").volume == pytest.approx(8)
    assert pd.load("rectangle:2,1").area == pytest.approx(2)
    assert pd.load("ellipse:2,1").area == pytest.approx(2 * np.pi)
    assert pd.load("disc:2").largest_radius == pytest.approx(2)
    assert pd.load("sphere:2").volume == pytest.approx(32 / 3 * np.pi)
    assert pd.load("regular-polygon:4,2").area == pytest.approx(8)


def test_exceptional_flags():
    assert pd.load("disc").exceptional and pd.load("sphere").exceptional
    assert pd.load("cylinder:1,2").exceptional
    assert not pd.load("ellipse:2,1").exceptional and not pd.load("ellipsoid:3,2,1").exceptional
    assert not pd.load("box:2,1,0.5").exceptional
    # numerically, for curves and surfaces
    assert pd.load("disc").wrench_rank() == 2
    assert pd.load("sphere").wrench_rank() == 3
    assert pd.load("ellipsoid:2,2,1").wrench_rank() == 5


@pytest.mark.parametrize(
    "spec,match",
    [
        ("boxx:1,2,3", "did you mean box"),
        ("box:1,2", "takes 3"),
        ("box:1,2,-3", "positive"),
        ("box:1,2,abc", "not a number"),
        ("sphere:1,2", "takes 0 to 1"),
        ("regular-polygon:5.5", "integer"),
        ("ellipse:0,1", "positive"),
        ("box:1,2,inf", "positive finite"),
    ],
)
def test_bad_specs(spec, match):
    with pytest.raises(InvalidInputError, match=match):
        pd.load(spec)


def test_json_objects(tmp_path):
    poly = tmp_path / "p.json"
    poly.write_text(json.dumps({"vertices": L_SHAPE}))
    assert pd.load(str(poly)).area == pytest.approx(3)
    ell = tmp_path / "e.json"
    ell.write_text(json.dumps({"type": "ellipse", "a": 2, "b": 1}))
    assert pd.load(str(ell)).area == pytest.approx(2 * np.pi)
    bad = tmp_path / "b.json"
    bad.write_text("{oops")
    with pytest.raises(InvalidInputError, match="not valid JSON"):
        pd.load(str(bad))
    missing = tmp_path / "m.json"
    missing.write_text(json.dumps({"type": "ellipse", "a": 2}))
    with pytest.raises(InvalidInputError, match="needs the key 'b'"):
        pd.load(str(missing))
    grasp = tmp_path / "g.json"
    grasp.write_text(json.dumps({"contacts": []}))
    with pytest.raises(InvalidInputError, match="grasp document"):
        pd.load(str(grasp))
    with pytest.raises(InvalidInputError, match="no such file"):
        pd.load(str(tmp_path / "none.json"))


def test_triangle_soup_is_refused_quickly(tmp_path):
    from polydactyl.objects.mesh import mesh_bodies

    rng = np.random.default_rng(0)
    tets = [trimesh.creation.box(extents=(0.1, 0.1, 0.1)).apply_translation(rng.normal(size=3) * 10)
            for _ in range(300)]
    path = tmp_path / "soup.ply"
    trimesh.util.concatenate(tets).export(path)
    out = mesh_bodies(path)
    assert len(out) == 1 and "triangle soup" in str(out[0])


@given(st.sampled_from([1.0, 1e3, 1e4, 1e6, -1e6]), st.integers(0, 2))
@settings(max_examples=15, deadline=None)
def test_mass_properties_are_invariant_under_translation_far_from_the_origin(offset, axis):
    # about the origin a 0.8-volume bunny at +1e6 read volume -335 and a centroid off by 7.5e5 (cancellation)
    ico = trimesh.creation.icosphere(2)
    base = Mesh.create(ico.vertices * 0.1, ico.faces, name="small")
    shift = np.zeros(3)
    shift[axis] = offset
    far = Mesh.create(ico.vertices * 0.1 + shift, ico.faces, name="far")
    assert far.volume == pytest.approx(base.volume, rel=1e-6)
    assert np.allclose(far.centroid - shift, base.centroid, atol=1e-6 * 0.1)
    assert far.info()["exceptional"] == base.info()["exceptional"]


def test_load_takes_objects_in_memory():
    """Regression: load(trimesh_mesh) said 'must be a spec string or a path' and plan(trimesh_mesh) raised
    AttributeError."""
    import trimesh

    import polydactyl as pd

    t = trimesh.creation.box((0.1, 0.06, 0.04))
    m = pd.load(t)
    assert m.kind == "mesh" and m.info()["volume"] == pytest.approx(0.1 * 0.06 * 0.04)
    assert pd.load(m) is m
    assert pd.load(trimesh.Scene([t])).info()["volume"] == pytest.approx(m.info()["volume"])
    assert pd.load((t.vertices, t.faces)).info()["volume"] == pytest.approx(m.info()["volume"])
    assert pd.load(np.array([[0, 0], [2, 0], [2, 1], [0, 1.0]])).kind == "polygon"
    p = pd.plan(t, 3, 0.5, budget=1)
    assert p.grasps and p.best.certificate.closure
    assert pd.grip(t).closure
    with pytest.raises(pd.InvalidInputError, match="a trimesh.Trimesh"):
        pd.load(object())


@pytest.mark.parametrize("spec", ["box:2,1,0.5", "rectangle:2,1", "ellipse:2,1", "ellipsoid:3,2,1",
                                  "regular-polygon:7", "icosahedron:1"])
def test_contacts_on_the_surface_are_located_exactly(spec, rng):
    """check_contacts against the construction: boundary points sampled with their inward normals are at
    distance 0 and angle 0; moved outward by delta they are delta away and keep their nearest point."""
    import polydactyl as pd
    from polydactyl.objects.surface_check import check_contacts

    o = pd.load(spec)
    if o.kind in ("mesh", "polygon"):
        P, N = o.sample_boundary(20, seed=rng) if o.kind == "mesh" else _polygon_samples(o, rng)
    elif o.dimension == 2:
        t = rng.uniform(0, o.period, 20)
        P, N = o.point(t), o.normal(t)
    else:
        u, v = rng.uniform(0, 2 * np.pi, 20), rng.uniform(0.2, np.pi - 0.2, 20)
        P, N = o.point(u, v), o.normal(u, v)
    r = check_contacts(o, P, N)
    assert np.all(r.distance < 1e-9) and np.all(r.angle < 1e-5)
    delta = 1e-3 * o.largest_radius
    r2 = check_contacts(o, P - delta * N, N)
    np.testing.assert_allclose(r2.distance * o.largest_radius, delta, rtol=1e-4)
    assert np.all(check_contacts(o, P, -N).angle > 3.0)


def _polygon_samples(o, rng):
    e = rng.integers(0, o.n, 20)
    s = rng.uniform(0.05, 0.95, 20)
    return o.vertices[e] + s[:, None] * o.edge_vectors[e], o.inward_normals[e]


def test_analyze_checks_contacts_against_the_object(tmp_path, capsys):
    """Regression: `analyze box:2,1,0.5 --grasp g.json` accepted contacts 5 m off the box and outward
    normals and still said closure."""
    import json

    from polydactyl.cli import main

    assert main(["grip", "box:2,1,0.5", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    good = tmp_path / "g.json"
    good.write_text(json.dumps(doc))
    assert main(["analyze", "box:2,1,0.5", "--grasp", str(good)]) == 0
    capsys.readouterr()
    off = json.loads(json.dumps(doc))
    off["contacts"][0]["point"] = [6.0, 0.0, 0.0]
    (tmp_path / "off.json").write_text(json.dumps(off))
    assert main(["analyze", "box:2,1,0.5", "--grasp", str(tmp_path / "off.json")]) == 2
    assert "off the surface" in capsys.readouterr().err
    out = json.loads(json.dumps(doc))
    out["contacts"][1]["normal"] = [-x for x in out["contacts"][1]["normal"]]
    (tmp_path / "out.json").write_text(json.dumps(out))
    assert main(["quality", str(tmp_path / "out.json"), "--object", "box:2,1,0.5"]) == 2
    assert "outward?" in capsys.readouterr().err
    bare = json.loads(json.dumps(doc))
    for c in bare["contacts"]:
        del c["normal"]
    (tmp_path / "bare.json").write_text(json.dumps(bare))
    assert main(["analyze", "box:2,1,0.5", "--grasp", str(tmp_path / "bare.json"), "--json"]) == 0
    filled = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose([c["normal"] for c in filled["contacts"]],
                               [c["normal"] for c in doc["contacts"]], atol=1e-12)


def test_an_undecodable_mesh_file_is_named_not_a_missing_module(tmp_path, monkeypatch):
    """Regression: a junk .stl said "ModuleNotFoundError: No module named 'charset_normalizer'" (trimesh
    reaches for an encoding guesser on text it cannot decode)."""
    import trimesh

    import polydactyl as pd

    path = tmp_path / "random.stl"
    path.write_bytes(b"solid x\n\xff\xfe junk\n")

    def boom(*a, **k):
        raise ModuleNotFoundError("No module named 'charset_normalizer'")

    monkeypatch.setattr(trimesh, "load", boom)
    with pytest.raises(pd.InvalidInputError, match=r"not a readable \.stl mesh"):
        pd.load(path)


# ------------------------------------------------------------------ convex pieces of a union (VHACD-style)


def _two_boxes(offset=0.6):
    import trimesh

    a = trimesh.creation.box((1.0, 1.0, 1.0))
    b = trimesh.creation.box((1.0, 1.0, 1.0))
    b.apply_translation((offset, 0.2, 0.1))
    V = np.vstack([a.vertices, b.vertices])
    F = np.vstack([a.faces, b.faces + len(a.vertices)])
    return V, F


def _inside_pieces(pieces, X):
    from scipy.spatial import ConvexHull

    inside = np.zeros(len(X), dtype=bool)
    for v, _ in pieces:
        eq = ConvexHull(v).equations
        inside |= np.all(X @ eq[:, :3].T + eq[:, 3] <= 1e-9, axis=1)
    return inside


def test_a_union_of_convex_bodies_keeps_them_as_its_convex_pieces():
    V, F = _two_boxes()
    m = Mesh.create(V, F)
    assert m.model.startswith("union of 2 bodies")
    pieces = m.convex_pieces
    assert pieces is not None and len(pieces) == 2
    # the pieces' union is the mesh's solid: the same points inside (an independent inside test: trimesh's)
    X = np.random.default_rng(0).uniform(-1, 1.5, size=(4000, 3))
    np.testing.assert_array_equal(_inside_pieces(pieces, X), m.trimesh.contains(X))
    # the pieces are copies: changing one changes nothing kept
    pieces[0][0][:] = 0.0
    assert np.ptp(m.convex_pieces[0][0]) > 0
    # a copy with other vertices no longer has them; a rescaled load carries them scaled
    import dataclasses

    assert dataclasses.replace(m, vertices=m.vertices * 2).convex_pieces is None
    assert dataclasses.replace(m, name="renamed").convex_pieces is not None


def test_other_meshes_have_no_convex_pieces():
    assert pd.load("box:1,1,1").convex_pieces is None  # one body: it is its own piece, not a union
    import trimesh

    # a non-convex body in the union: no pieces (a physics engine needs a decomposition)
    a = trimesh.creation.annulus(0.3, 1.0, 0.5)
    b = trimesh.creation.box((0.5, 0.5, 2.0))
    V = np.vstack([a.vertices, b.vertices])
    F = np.vstack([a.faces, b.faces + len(a.vertices)])
    m = Mesh.create(V, F)
    assert m.model.startswith("union") and m.convex_pieces is None


def test_vhacd_objects_are_simulated_as_their_own_pieces(monkeypatch):
    """pybullet_data's duck_vhacd is 5 VHACD hulls: loaded as their union, simulated as those hulls (no
    CoACD: the import is made to fail), scaled with the object by --units/--scale."""
    import sys

    import pybullet_data

    from polydactyl.physics._model import _collision_meshes

    path = f"{pybullet_data.getDataPath()}/duck_vhacd.urdf"
    duck = pd.load(path)
    assert len(duck.convex_pieces) == 5
    monkeypatch.setitem(sys.modules, "coacd", None)
    pieces, convex = _collision_meshes(duck, decompose=False)
    assert not convex and len(pieces) == 5
    X = duck.sample_boundary(500, seed=0)[0]
    X = np.concatenate([X * 0.98 + 0.02 * duck.centroid, np.random.default_rng(1).uniform(
        duck.vertices.min(0), duck.vertices.max(0), size=(3000, 3))])
    assert (_inside_pieces(pieces, X) == duck.trimesh.contains(X)).mean() > 0.995
    big = pd.load(path, scale=2.0)
    np.testing.assert_allclose(big.convex_pieces[0][0], 2.0 * duck.convex_pieces[0][0])


@pytest.mark.parametrize("gap", [2e-6, 2e-5])
def test_hairline_gaps_between_convex_bodies_are_closed(gap):
    """VHACD's hulls leave hairline gaps: the walls facing across one are surface no finger can enter. Two
    unit boxes ``gap`` apart (of a 2.2 diagonal) load as one solid; every face of the union is outer
    surface (just outside its centroid is outside both pieces), and the pieces grew by the offset named."""
    V, F = _two_boxes(offset=1.0 + gap)
    m = Mesh.create(V, F)
    assert m.model == "union of 2 bodies", m.model
    note = next(r for r in m.repairs if r.startswith("closed the hairline gaps"))
    rel = float(note.split("outward by ")[1].split(" ")[0])
    diag = float(np.linalg.norm(np.ptp(V, axis=0)))
    assert rel * diag * 2 > gap
    pieces = m.convex_pieces
    assert pieces is not None and len(pieces) == 2
    # each piece is its box moved outward by rel * diag (a box's offset is a box)
    for (p, _), c in zip(pieces, (np.zeros(3), np.array([1.0 + gap, 0.2, 0.1])), strict=True):
        np.testing.assert_allclose(np.abs(p - (c + [0, 0, 0])).max(axis=0), 0.5 + rel * diag, rtol=1e-9)
    # no face of the union lies in the gap: a point just off each face (outward) is in no piece
    tri = m.vertices[m.faces]
    out = tri.mean(axis=1) + 1e-3 * m.face_normals
    assert not _inside_pieces(pieces, out).any()
    assert m.volume == pytest.approx(2.0 + gap, rel=1e-3)


def test_a_real_gap_between_bodies_is_kept():
    """Bodies 2% of the diagonal apart stay disjoint parts (fingers can enter that gap); nothing is grown."""
    V, F = _two_boxes(offset=1.05)
    m = Mesh.create(V, F)
    assert "2 disjoint parts" in m.model
    assert not any(r.startswith("closed the hairline gaps") for r in m.repairs)
    np.testing.assert_allclose(np.ptp(m.convex_pieces[0][0], axis=0), 1.0)
