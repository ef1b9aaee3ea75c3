import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

import polydactyl as pd
from polydactyl._triangle import brute_force_triangle
from polydactyl.cli import main
from polydactyl.errors import DegenerateGeometryError, InvalidInputError


def _random_points(rng, m, scale=1.0):
    return (rng.normal(size=(m, 2)) * [rng.uniform(0.3, 3), 1.0] + rng.normal(size=2) * 3) * scale


def _brute(t):
    H = t.hull - t.hull.mean(axis=0)
    size = np.abs(H).max()
    return brute_force_triangle(np.ascontiguousarray(H[::-1]), 1e-9 * size)[1]


@pytest.mark.parametrize("scale", [1e-6, 1e-3, 1.0, 1e3, 1e6])
def test_equals_brute_force_at_every_scale(scale):
    rng = np.random.default_rng(int(np.log10(scale)) + 10)
    for _ in range(40):
        t = pd.min_enclosing_triangle(_random_points(rng, int(rng.integers(4, 18)), scale))
        if len(t.hull) <= 3:
            continue
        assert t.area == pytest.approx(_brute(t), rel=1e-9)


@pytest.mark.parametrize("kind", ["regular", "flat", "near-parallel"])
def test_equals_brute_force_on_near_degenerate_polygons(kind):
    for m in (5, 6, 7, 8, 12, 17, 24):
        a = np.linspace(0, 2 * np.pi, m, endpoint=False)
        if kind == "regular":
            p = np.c_[np.cos(a), np.sin(a)]
        elif kind == "flat":
            p = np.c_[np.cos(a), 1e-5 * np.sin(a)]  # nearly collinear
        else:
            p = np.c_[np.cos(a + 1e-3 * np.sin(7 * a)), np.sin(a)]  # many nearly parallel edges in pairs
        t = pd.min_enclosing_triangle(p)
        assert t.area == pytest.approx(_brute(t), rel=1e-9)


def test_closed_forms():
    # square: area 2 (twice the square); regular n-gon: known minimal triangles; ellipse: 3 sqrt(3) a b
    assert pd.min_enclosing_triangle([[0, 0], [1, 0], [1, 1], [0, 1]]).area == pytest.approx(2.0)
    hexagon = pd.min_enclosing_triangle("regular-polygon:6")
    # the hexagon's best triangle extends three alternate sides: area = 1.5 x the hexagon's area
    area_hex = 6 * np.sqrt(3) / 4
    assert hexagon.area == pytest.approx(1.5 * area_hex, rel=1e-12)
    e = pd.min_enclosing_triangle("ellipse:2,1", samples=8192)
    assert e.area == pytest.approx(3 * np.sqrt(3) * 2 * 1, rel=1e-6)
    assert e.area >= 3 * np.sqrt(3) * 2 - 1e-9  # circumscribed: never below the curve's own minimum


def test_triangle_returns_itself_and_bad_input():
    T = np.array([[0.0, 0], [2, 0], [0.5, 1.5]])
    t = pd.min_enclosing_triangle(T)
    assert t.method == "itself" and t.area == pytest.approx(1.5)
    assert {tuple(v) for v in np.round(t.vertices, 12)} == {tuple(v) for v in T}
    with pytest.raises(InvalidInputError, match="3 distinct"):
        pd.min_enclosing_triangle([[0, 0], [1, 1], [0, 0]])
    with pytest.raises(DegenerateGeometryError, match="collinear"):
        pd.min_enclosing_triangle([[0, 0], [1, 1], [2, 2], [3, 3]])
    with pytest.raises(InvalidInputError, match="NaN"):
        pd.min_enclosing_triangle([[0, 0], [1, np.nan], [0, 1]])
    with pytest.raises(InvalidInputError, match="shape"):
        pd.min_enclosing_triangle([[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    # a NaN tolerance returned a degenerate triangle that did not enclose the hexagon
    for tol in (float("nan"), -1.0, 0.5):
        with pytest.raises(InvalidInputError, match="tol"):
            pd.min_enclosing_triangle("regular-polygon:6", tol=tol)
    with pytest.raises(InvalidInputError, match="samples"):
        pd.min_enclosing_triangle("ellipse:2,1", samples=10**12)


def test_dense_hulls_scale_linearly():
    rng = np.random.default_rng(3)
    for m in (1000, 20000):
        a = np.sort(rng.uniform(0, 2 * np.pi, m))
        t = pd.min_enclosing_triangle(np.c_[2 * np.cos(a), np.sin(a)])
        assert t.method == "linear" and t.midpoint_gap < 1e-9
        assert t.area <= 3 * np.sqrt(3) * 2 + 1e-9  # an inscribed polygon needs at most the ellipse's area


def test_equals_opencv_where_opencv_works():
    cv2 = pytest.importorskip("cv2", reason="opencv-python (a test extra) is the independent peer")
    rng = np.random.default_rng(11)
    compared = 0
    for _ in range(200):
        p = _random_points(rng, int(rng.integers(4, 60)), 10.0)  # OpenCV's absolute tolerances want ~1-100
        t = pd.min_enclosing_triangle(p)
        h = ConvexHull(p)
        area_cv, tri_cv = cv2.minEnclosingTriangle(p[h.vertices].astype(np.float32).reshape(-1, 1, 2))
        if tri_cv is None or not area_cv > 0:
            continue
        compared += 1
        # float32 input: compare to 1e-5; where OpenCV is worse, it is worse (larger), never better
        assert t.area <= area_cv * (1 + 1e-5)
        if abs(area_cv - t.area) > 1e-4 * t.area:
            continue
        assert area_cv == pytest.approx(t.area, rel=1e-5)
    assert compared > 150


# ---------------------------------------------------------------- theorems as properties


@given(st.integers(0, 2**31 - 1), st.integers(4, 40))
def test_klee_midpoints_touch_and_the_triangle_encloses(seed, m):
    rng = np.random.default_rng(seed)
    t = pd.min_enclosing_triangle(_random_points(rng, m))
    assert t.midpoint_gap < 1e-8
    # every hull vertex inside (or on) the triangle
    T = t.vertices
    for k in range(3):
        e = T[(k + 1) % 3] - T[k]
        s = e[0] * (t.hull[:, 1] - T[k, 1]) - e[1] * (t.hull[:, 0] - T[k, 0])
        assert np.all(s >= -1e-9 * np.abs(t.hull).max() * np.linalg.norm(e))


@given(st.integers(0, 2**31 - 1), st.floats(0.01, 100.0), st.floats(0, 2 * np.pi))
def test_similarity_invariance(seed, s, ang):
    rng = np.random.default_rng(seed)
    p = _random_points(rng, 12)
    R = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    a = pd.min_enclosing_triangle(p).area
    b = pd.min_enclosing_triangle(s * p @ R.T + rng.normal(size=2)).area
    assert b == pytest.approx(s * s * a, rel=1e-9)


@given(st.integers(0, 2**31 - 1))
def test_midpoint_grasp_is_certified(seed):
    rng = np.random.default_rng(seed)
    t = pd.min_enclosing_triangle(_random_points(rng, 10))
    eq, fc = t.grasp(mu=0.05)
    assert eq.equilibrium and fc.closure
    # the normal lines meet at the circumcentre
    cc = t.circumcenter
    for m, n in zip(t.midpoints, t.normals, strict=True):
        r = cc - m
        assert abs(r[0] * n[1] - r[1] * n[0]) < 1e-8 * np.abs(t.vertices).max()


def test_cli_triangle(tmp_path, capsys):
    png = tmp_path / "t.png"
    assert main(["triangle", "regular-polygon:5", "--json", "--plot", str(png)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["vertices"]) == 3 and len(doc["midpoints"]) == 3 and doc["area"] > 0
    assert doc["grasp"]["equilibrium"] and doc["grasp"]["force_closure"] and png.stat().st_size > 1000
    assert main(["triangle", "box:1,1,1"]) == 2


# ---------------------------------------------------------------- the groping hand and the parallel jaw

from polydactyl.reactive import _grope, _Hand, grope, parallel_jaw  # noqa: E402


@pytest.mark.parametrize("spec", ["regular-polygon:5", "regular-polygon:8", "rectangle:2,1", "ellipse:2,1"])
@pytest.mark.parametrize("schedule", ["synchronous", "asynchronous"])
def test_groping_hand_ends_locally_minimal_with_shrinking_area(spec, schedule):
    r = grope(spec, schedule=schedule, rotation=0.3)
    areas = [s["area"] for s in r.trajectory]
    assert all(b <= a for a, b in zip(areas, areas[1:], strict=False))  # monotone
    if schedule == "asynchronous" or "polygon" in spec or "rectangle" in spec:
        assert r.final["converged"] and r.final["midpoint_gap"] <= 1e-6
    # a locally minimal triangle is never (beyond the sensing tolerance) below the global minimum
    assert r.final["above_global_minimum"] > -1e-6
    if "polygon" in spec:  # regular polygons: each local minimum is the global one (to sensing tolerance)
        assert abs(r.final["above_global_minimum"]) < 1e-6


class _Circle:
    """Sensors of a unit circle in closed form: a hand that works with these sees no polygon at all."""

    size = 1.0
    readings = 0

    def ray(self, origin, direction):
        o = np.asarray(origin, float)
        d = np.asarray(direction, float) / np.linalg.norm(direction)
        b = o @ d
        c = o @ o - 1.0
        disc = b * b - c
        if disc < 0:
            return float("inf")
        for s in (-b - np.sqrt(disc), -b + np.sqrt(disc)):
            if s >= 0:
                return float(s)
        return float("inf")

    def nearest(self, point):
        p = np.asarray(point, float)
        return abs(np.linalg.norm(p) - 1.0), float(np.arctan2(p[1], p[0]) + np.pi / 2)


def test_the_controller_needs_only_sensors():
    # the equilateral triangle around the unit circle has area 3 sqrt(3)
    r = _grope(_Hand(_Circle(), 1e-6), None, 0.2, "asynchronous", 2000)
    assert r.final["converged"]
    assert r.final["area"] == pytest.approx(3 * np.sqrt(3), rel=1e-5)


def test_groping_bad_input():
    with pytest.raises(InvalidInputError, match="schedule"):
        grope("regular-polygon:5", schedule="random")
    with pytest.raises(InvalidInputError, match="outside the object"):
        grope("regular-polygon:5", center=[10.0, 10.0])


def _normal_cone_contains(poly, p, u, tol=1e-9):
    """Is the outward direction u in the normal cone of the convex polygon at its boundary point p?"""
    V = poly.vertices
    h = V @ u
    return bool(p @ u >= h.max() - tol * np.abs(V).max())  # u supports the polygon at p


@pytest.mark.parametrize("spec", ["ellipse:2,1", "ellipse:3,1", "regular-polygon:5", "rectangle:2,1",
                                  "superellipse:2,1,4"])
@pytest.mark.parametrize("d0", [0.3, 1.2, 2.5])
def test_parallel_jaw_finds_antipodal_points(spec, d0):
    r = parallel_jaw(spec, direction=d0)
    assert r.converged
    p_plus, p_minus = r.points
    u = (p_plus - p_minus) / np.linalg.norm(p_plus - p_minus)
    obj = pd.load(spec)
    poly = obj if isinstance(obj, pd.Polygon) else obj.to_polygon(4096)
    # antipodal: the chord supports the object at both ends (outward at p+, inward at p-)
    assert _normal_cone_contains(poly, p_plus, u, 1e-6) and _normal_cone_contains(poly, p_minus, -u, 1e-6)
    assert pd.force_closure(r.points, r.normals, 0.05).closure
    if spec.startswith("ellipse"):  # the major axis
        np.testing.assert_allclose(np.abs(u), [1.0, 0.0], atol=1e-6)


def test_cli_grope(tmp_path, capsys):
    gif = tmp_path / "g.gif"
    assert main(["grope", "regular-polygon:5", "--rotation", "20", "--json", "--animate", str(gif)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["final"]["converged"] and len(doc["trajectory"]) >= 1 and gif.stat().st_size > 1000
    areas = [s["area"] for s in doc["trajectory"]]
    assert all(b <= a for a, b in zip(areas, areas[1:], strict=False))
    assert main(["grope", "ellipse:2,1", "--fingers", "2", "--json"]) == 0
    jaw = json.loads(capsys.readouterr().out)
    assert jaw["final"]["converged"]


@pytest.mark.parametrize("n", [20_000, 1_000_000])
def test_dense_circle_polygons_are_accepted(n):
    """Regression: a strictly convex 20,000-gon on the unit circle was refused ('vertex 8 is collinear'): the
    collinearity test was absolute, not relative to the local edges. The n-gon lies between the circles of
    radius cos(pi/n) and 1, so its minimal enclosing triangle lies between theirs, 3 sqrt(3) r^2."""
    from polydactyl.objects import Polygon

    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    poly = Polygon.create(np.c_[np.cos(t), np.sin(t)])
    assert poly.n == n
    tri = pd.min_enclosing_triangle(poly)
    r_in = np.cos(np.pi / n)  # the n-gon's inradius: its triangle lies between those of the two circles
    assert 3 * np.sqrt(3) * r_in**2 - 1e-9 <= tri.area <= 3 * np.sqrt(3) + 1e-9


def test_a_million_point_cloud_against_opencv(tmp_path):
    cv2 = pytest.importorskip("cv2")
    from polydactyl.cli import main

    rng = np.random.default_rng(5)
    P = rng.normal(size=(1_000_000, 2))
    tri = pd.min_enclosing_triangle(P)
    area_cv, _ = cv2.minEnclosingTriangle(P.astype(np.float32).reshape(-1, 1, 2))
    # OpenCV works in float32: equal to its precision, and never smaller than ours (ours is minimal)
    assert tri.area == pytest.approx(area_cv, rel=1e-5)
    np.save(tmp_path / "cloud.npy", P)
    assert main(["triangle", "--points", str(tmp_path / "cloud.npy")]) == 0


def test_large_non_convex_polygons_are_checked_for_crossings():
    """Beyond 4,000 vertices the simplicity check buckets edges in a grid; it must agree with the pairwise
    test: a 6,000-vertex star is simple, the same star with two vertices swapped is not."""
    from polydactyl.errors import DegenerateGeometryError
    from polydactyl.objects import Polygon

    n = 6_000
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = 1 + 0.3 * (np.arange(n) % 2)
    V = np.c_[r * np.cos(t), r * np.sin(t)]
    assert Polygon.create(V).n == n
    W = V.copy()
    W[[100, 3100]] = W[[3100, 100]]
    with pytest.raises(DegenerateGeometryError, match="intersect"):
        Polygon.create(W)
    # agreement with the pairwise test on a size both handle
    for m in (4_002, 4_006):
        t = np.linspace(0, 2 * np.pi, m, endpoint=False)
        r = 1 + 0.3 * (np.arange(m) % 2)
        V = np.c_[r * np.cos(t), r * np.sin(t)]
        V[[7, 2007]] = V[[2007, 7]]
        a, b = V, np.roll(V, -1, axis=0)
        with pytest.raises(DegenerateGeometryError):
            Polygon._check_simple_grid(a, b, 1e-12, "grid")
