import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import polydactyl as pd
from polydactyl.cli import main
from polydactyl.errors import InvalidInputError
from polydactyl.synthesis.antipodal import concurrent_grasp, double_normals


@given(st.floats(1.1, 4.0), st.floats(0.3, 1.0))
@settings(max_examples=15, deadline=None)
def test_ellipse_axes_are_the_double_normals(a, b):
    pairs = double_normals(pd.Ellipse(a, b))
    assert [p.kind for p in pairs] == ["max", "saddle"]
    assert pairs[0].distance == pytest.approx(2 * a, rel=1e-10)
    assert pairs[1].distance == pytest.approx(2 * b, rel=1e-10)
    for p in pairs:
        assert p.antipodal and p.closure
        chord = p.points[1] - p.points[0]
        # the chord is normal to the curve at both ends, to 1e-9
        assert abs(pd.cross2(chord, p.normals[0])) < 1e-9 * p.distance
        assert abs(pd.cross2(chord, p.normals[1])) < 1e-9 * p.distance


def test_superellipse_symmetry_axes_and_diagonals():
    pairs = double_normals("superellipse:2,1,4")
    d = sorted(round(p.distance, 6) for p in pairs)
    assert d[:2] == [2.0, 4.0]  # the two symmetry axes
    diag = [p for p in pairs if p.kind == "max"]
    assert len(diag) == 2  # mirror images of the diameter
    for p in diag:
        np.testing.assert_allclose(p.points[0], -p.points[1], atol=1e-9)  # central symmetry


def test_fourier_curve_has_diameter_and_mountain_pass():
    f = pd.FourierCurve([[1.0, 0.0], [0.0, 0.0], [0.15, 0.0]], [[0.0, 1.0], [0.0, 0.0], [0.0, 0.1]])
    kinds = [p.kind for p in double_normals(f)]
    assert kinds[0] == "max" and "saddle" in kinds
    assert all(p.antipodal for p in double_normals(f))


def test_disc_is_a_degenerate_family():
    pairs = double_normals("disc:2")
    assert len(pairs) == 1 and pairs[0].kind == "degenerate" and pairs[0].distance == pytest.approx(4)


@pytest.mark.parametrize("alpha", [1.0, 0.5, 0.2])
def test_concurrent_normals_meet_inside(alpha):
    g = concurrent_grasp("ellipse:2,1", alpha)
    assert g.normal_miss < 1e-7 and g.inside and g.closure
    # the meeting point lies on each inward normal ray (not behind the contact)
    for p, n in zip(g.points, g.normals, strict=True):
        assert (g.concurrency - p) @ n > 0


def test_non_curves_are_refused():
    with pytest.raises(InvalidInputError, match="smooth closed curve"):
        double_normals("box:1,1,1")
    with pytest.raises(InvalidInputError, match=r"\(0, 1\]"):
        concurrent_grasp("ellipse:2,1", alpha=1.5)


def test_cli(capsys):
    assert main(["antipodal", "ellipse:2,1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [p["kind"] for p in doc["pairs"]] == ["max", "saddle"]
    assert all(p["antipodal"] for p in doc["pairs"])
    assert main(["concurrent", "ellipse:2,1", "--family", "3", "--json"]) == 0
    fam = json.loads(capsys.readouterr().out)
    assert len(fam) == 3 and all(g["inside"] and g["force_closure"] for g in fam)
    # meshes: exact face pairs (a cube has 3 x 2 x 2 of them); surfaces: Theorem 6.3 triples
    assert main(["antipodal", "box:1,1,1", "--mu", "0.2", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["total"] == 12 and all(p["kind"] == "face-pair" for p in doc["pairs"])
    assert main(["concurrent", "ellipsoid:3,2,1", "--json"]) == 0
    g = json.loads(capsys.readouterr().out)
    assert g["force_closure"] and g["inside"] and g["antipodal_angle"] > 0
    assert main(["concurrent", "box:1,1,1"]) == 2


def test_rectangle_edge_pairs_closed_form():
    from polydactyl.synthesis.antipodal import antipodal_edge_pairs

    e = antipodal_edge_pairs("rectangle:2,1", 0.3)
    assert sorted(map(tuple, e.edges.tolist())) == [(0, 2), (1, 3)]
    np.testing.assert_allclose(e.margin, np.arctan(0.3))  # the chord can be exactly along both normals


@pytest.mark.parametrize("mu", [0.1, 0.4, 1.0])
def test_edge_pairs_match_dense_chord_sampling(mu):
    # independent check: sample chords densely on every edge pair of an irregular polygon
    from polydactyl.synthesis.antipodal import antipodal_edge_pairs

    rng = np.random.default_rng(1)
    a = np.sort(rng.uniform(0, 2 * np.pi, 14))
    r = rng.uniform(0.6, 1.4, 14)
    poly = pd.Polygon.create(np.c_[r * np.cos(a), r * np.sin(a)])
    found = {tuple(x) for x in antipodal_edge_pairs(poly, mu).edges.tolist()}
    th = np.arctan(mu)
    s = np.linspace(0, 1, 201)
    n = poly.inward_normals
    sampled = set()
    for i in range(poly.n):
        for j in range(i + 1, poly.n):
            if j == i + 1 or (i == 0 and j == poly.n - 1):
                continue
            P = poly.edges[i][0] + s[:, None] * (poly.edges[i][1] - poly.edges[i][0])
            Q = poly.edges[j][0] + s[:, None] * (poly.edges[j][1] - poly.edges[j][0])
            d = Q[None, :, :] - P[:, None, :]
            d /= np.linalg.norm(d, axis=-1, keepdims=True)
            ok = (d @ n[i] > np.cos(th)) & (-d @ n[j] > np.cos(th))
            if ok.any():
                sampled.add((i, j))
    assert sampled <= found  # sampling finds nothing the exact test misses
    # and the exact test's extra pairs are marginal (chord sets thinner than the sampling)
    e = antipodal_edge_pairs(poly, mu)
    extra = found - sampled
    margins = {tuple(k): m for k, m in zip(e.edges.tolist(), e.margin, strict=True)}
    assert all(margins[k] < 0.05 for k in extra)


def test_edge_pairs_are_certified_closure():
    from polydactyl.synthesis.antipodal import antipodal_edge_pairs

    e = antipodal_edge_pairs(pd.load("ellipse:2,1").to_polygon(400), 0.3)
    res = pd.force_closure(e.points, e.normals, mu=0.3)
    assert res.closure.all()


def test_cli_polygon_pairs(capsys):
    assert main(["antipodal", "regular-polygon:6", "--mu", "0.2", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["pairs"]) == 3 and all(p["kind"] == "edge-pair" for p in doc["pairs"])


def test_cli_plots(tmp_path):
    for args in (["antipodal", "ellipse:2,1"], ["antipodal", "regular-polygon:6", "--mu", "0.3"],
                 ["concurrent", "ellipse:2,1", "--family", "2"]):
        out = tmp_path / f"{args[0]}{len(args)}.png"
        assert main([*args, "--plot", str(out)]) == 0
        assert out.stat().st_size > 1000


@given(st.floats(0.2, 1.0), st.floats(0.2, 1.0), st.floats(0.2, 1.0))
@settings(max_examples=8, deadline=None)
def test_ellipsoid_double_normals_are_the_axes(x, y, z):
    from polydactyl.synthesis.antipodal import four_finger_grasp, surface_double_normals

    a, b, c = sorted([1 + x, 1 + x + y, 1 + x + y + z], reverse=True)
    pairs = surface_double_normals(pd.Ellipsoid(a, b, c))
    assert [p.kind for p in pairs] == ["max", "saddle", "min"]
    np.testing.assert_allclose([p.distance for p in pairs], [2 * a, 2 * b, 2 * c], rtol=1e-8)
    for p in pairs:
        # antipodal: each inward normal points at the other point
        chord = p.points[1] - p.points[0]
        assert p.normals[0] @ chord > 0.999999 * np.linalg.norm(chord)
    pts, nrm, ok = four_finger_grasp(pd.Ellipsoid(a, b, c), mu=0.05)
    assert ok


def test_superquadric_cube_diagonals_and_sphere():
    from polydactyl.synthesis.antipodal import surface_double_normals

    sq = pd.Superquadric(1, 1, 1, 0.5, 0.5)
    pairs = surface_double_normals(sq)
    maxima = [p for p in pairs if p.kind == "max"]
    assert len(maxima) == 4  # the four body diagonals of the rounded cube
    d = np.ones(3) / np.sqrt(3)
    r = sq._implicit(d[None])[0] ** (-0.25)
    np.testing.assert_allclose([p.distance for p in maxima], 2 * r, rtol=1e-8)
    sph = surface_double_normals("sphere:2")
    assert len(sph) == 1 and sph[0].kind == "degenerate" and sph[0].distance == pytest.approx(4)


def test_cli_surface_pairs(capsys):
    assert main(["antipodal", "ellipsoid:3,2,1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [p["kind"] for p in doc["pairs"]] == ["max", "saddle", "min"]
    assert doc["four_finger"]["force_closure"] is True


# ---------------------------------------------------------------- meshes: exact antipodal face pairs

from polydactyl.synthesis.antipodal import (  # noqa: E402
    antipodal_face_pairs,
    face_pair_witness,
    three_finger_grasp,
)


def _sampled_best(A, B, na, nb, n=24):
    """Best min(cos) over a dense barycentric grid of chords: an independent lower bound of the exact max."""
    w = np.array([(i, j, n - i - j) for i in range(n + 1) for j in range(n + 1 - i)], float) / n
    pa = w @ A
    pb = w @ B
    d = pb[None, :, :] - pa[:, None, :]
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    return float(np.minimum(d @ na, -(d @ nb)).max())


def test_face_pair_exact_test_against_dense_sampling():
    rng = np.random.default_rng(4)
    from polydactyl.synthesis.antipodal import _face_pair_exact

    checked = 0
    for _ in range(300):
        A = rng.normal(size=(3, 3)) * 0.3
        B = rng.normal(size=(3, 3)) * 0.3 + [0, 0, 2.0]
        na = np.cross(A[1] - A[0], A[2] - A[0])
        na /= np.linalg.norm(na)
        na = na if na[2] > 0 else -na
        nb = np.cross(B[1] - B[0], B[2] - B[0])
        nb /= np.linalg.norm(nb)
        nb = nb if nb[2] < 0 else -nb
        h, pa, pb = _face_pair_exact(A, B, na, nb)
        s = _sampled_best(A, B, na, nb)
        assert h >= s - 1e-12  # the exact maximum is never below a sampled chord
        assert h - s < 5e-3  # and the dense grid gets close to it
        # the witness chord is a real chord achieving h
        d = (pb - pa) / np.linalg.norm(pb - pa)
        assert min(d @ na, -(d @ nb)) == pytest.approx(h, abs=1e-9)
        checked += 1
    assert checked == 300


@pytest.mark.parametrize("spec,mu", [("icosphere:1", 0.3), ("ellipsoid:3,2,1", 0.3), ("box:2,1,0.5", 0.2)])
def test_face_pairs_equal_brute_force(spec, mu):
    o = pd.load(spec)
    m = o if isinstance(o, pd.Mesh) else o.to_mesh(1)
    fp = antipodal_face_pairs(m, mu, finger_radius=0)
    F = m.faces
    brute = set()
    for i in range(len(F)):
        for j in range(i + 1, len(F)):
            if set(F[i]) & set(F[j]):
                continue
            if face_pair_witness(m, i, j, mu)[0]:
                brute.add((i, j))
    assert set(map(tuple, fp.faces.tolist())) == brute and fp.total == len(brute)
    th = np.arctan(mu)
    for (a, b), (n1, n2) in zip(fp.points, fp.normals, strict=True):
        d = (b - a) / np.linalg.norm(b - a)
        assert d @ n1 >= np.cos(th) - 1e-9 and -(d @ n2) >= np.cos(th) - 1e-9
    assert np.all(np.diff(fp.margin) <= 0) and np.all(fp.margin >= 0)
    # every witness is certified: two soft fingers with torsional friction are force closure
    assert np.all(fp.closure)


@pytest.mark.parametrize("keep", [1, 7, 50])
def test_best_pairs_kept_in_bounded_memory_are_the_ranking_head(keep):
    """With ``top``, the kernel keeps only the best pairs (a heap): exactly the head of the full ranking."""
    from polydactyl.synthesis.antipodal import _face_pairs

    m = pd.load("ellipsoid:3,2,1").to_mesh(2)
    T = np.ascontiguousarray(m._tri)
    N = np.ascontiguousarray(m.inward_normals)
    F = np.ascontiguousarray(m.faces)
    th = float(np.arctan(0.4))
    ai, aj, am, aseq, total, _, _ = _face_pairs(T, N, F, th, 10**6, False, 0, 0, False)
    assert total == len(ai) > 10 * keep and np.array_equal(aseq, np.arange(total))
    full = np.argsort(-am, kind="stable")[:keep]
    bi, bj, bm, bseq, total2, _, _ = _face_pairs(T, N, F, th, keep, True, 0, 0, False)
    assert total2 == total and len(bi) == keep
    head = np.lexsort((bseq, -bm))
    assert np.array_equal(bseq[head], full)
    assert np.array_equal(bi[head], ai[full]) and np.array_equal(bj[head], aj[full])
    assert np.array_equal(bm[head], am[full])
    # the public call with ``top`` returns what the unbounded ranking gives
    fp_top = antipodal_face_pairs(m, 0.4, top=5, finger_radius=0)
    fp_all = antipodal_face_pairs(m, 0.4, finger_radius=0)
    assert np.array_equal(fp_top.faces, fp_all.faces[:5]) and np.array_equal(fp_top.points, fp_all.points[:5])


@pytest.mark.parametrize("chunk", [1, 10**7])
def test_pair_chunks_stream_every_pair_once_in_order(chunk):
    """The resumable kernel's chunks (each at most the larger of ``chunk`` and twice the faces) hold every
    pair of one whole call exactly once, in its order."""
    from polydactyl.synthesis.antipodal import _face_pairs, face_pair_chunks

    m = pd.load("ellipsoid:3,2,1").to_mesh(2)
    T = np.ascontiguousarray(m._tri)
    live = np.arange(len(m.faces))
    ai, aj, am, aseq, total, _, _ = _face_pairs(T, np.ascontiguousarray(m.inward_normals),
                                                np.ascontiguousarray(m.faces), float(np.arctan(0.4)), 10**6,
                                                False, 0, 0, False)
    parts = list(face_pair_chunks(m, 0.4, T, live, chunk=chunk))
    assert (len(parts) > 1) == (chunk == 1)
    assert all(len(p[0]) <= max(chunk, 2 * len(live)) for p in parts)
    bi, bj, bm, bseq = (np.concatenate(x) for x in zip(*parts, strict=True))
    assert np.array_equal(bseq, np.arange(total))
    assert np.array_equal(bi, ai) and np.array_equal(bj, aj) and np.array_equal(bm, am)


def test_thin_plates_are_pinched():
    """Fingertip balls across an antipodal chord sit on opposite sides: a plate thinner than two radii has
    pairs, every one with the balls (a radius outside each contact along its normal) at least 2r apart."""
    plate = pd.load("box:2,2,0.02")
    r = 0.1  # ten times the half thickness
    fp = antipodal_face_pairs(plate, 0.5, top=4, finger_radius=r, clearance=0.0)
    assert len(fp.points) == 4
    for (a, b), (n1, n2) in zip(fp.points, fp.normals, strict=True):
        assert np.linalg.norm(b - a) < 2 * r
        assert np.linalg.norm((b - r * n2) - (a - r * n1)) >= 2 * r


def test_box_face_pairs_closed_form():
    # opposite faces only: 3 face pairs x 2 x 2 triangles, for any mu > 0
    for mu in (0.05, 0.3):
        assert antipodal_face_pairs("box:2,1,0.5", mu, finger_radius=0).total == 12


def test_face_pairs_bad_input():
    with pytest.raises(InvalidInputError, match="mesh"):
        antipodal_face_pairs("rectangle:2,1", 0.3)
    with pytest.raises(InvalidInputError, match="mu > 0"):
        antipodal_face_pairs("cube", 0.0)


# ---------------------------------------------------------------- Theorem 6.3: three fingers, none antipodal


def test_three_fingers_on_a_sphere_is_an_inscribed_equilateral_triangle():
    g = three_finger_grasp("sphere")
    d = [np.linalg.norm(g.points[i] - g.points[j]) for i, j in ((0, 1), (0, 2), (1, 2))]
    np.testing.assert_allclose(d, np.sqrt(3.0), rtol=1e-6)
    np.testing.assert_allclose(g.concurrency, 0.0, atol=1e-6)
    assert g.closure and g.inside
    assert g.antipodal_angle == pytest.approx(np.pi / 6, abs=1e-5)


@pytest.mark.parametrize("spec", ["ellipsoid:3,2,1", "superquadric:2,1,1,0.6,0.8"])
@pytest.mark.parametrize("alpha", [1.0, 0.5])
def test_three_finger_grasp_theorem_6_3(spec, alpha):
    g = three_finger_grasp(spec, alpha, mu=0.01)
    assert g.closure and g.inside
    assert g.normal_miss < 1e-6 and g.out_of_plane < 1e-6  # normals concurrent, in the triangle's plane
    assert g.antipodal_angle > 0.05  # no two contacts antipodal
    # the contacts are on the surface
    s = pd.load(spec)
    np.testing.assert_allclose(s.point(g.params[:, 0], g.params[:, 1]), g.points, atol=1e-12)


def test_three_finger_grasp_bad_input():
    with pytest.raises(InvalidInputError, match="smooth closed surface"):
        three_finger_grasp("cube")
    with pytest.raises(InvalidInputError, match="alpha"):
        three_finger_grasp("sphere", 0.0)


def test_degenerate_families_say_so():
    assert "infinitely many" in double_normals("disc")[0].note
    from polydactyl.synthesis.antipodal import surface_double_normals

    assert "infinitely many" in surface_double_normals("sphere")[0].note


def test_self_intersecting_curve_is_refused():
    # a figure-eight-like Fourier curve crosses itself
    with pytest.raises(pd.DegenerateGeometryError, match="not simple"):
        pd.FourierCurve(cos_coeffs=[[1.0, 0.0], [0.0, 0.0]], sin_coeffs=[[0.0, 0.0], [0.0, 1.0]])
    # non-smooth input to a smooth-only method
    with pytest.raises(InvalidInputError, match="smooth closed curve"):
        double_normals("rectangle:2,1")


@pytest.mark.parametrize("n", [2.2, 2.5, 2.8, 4.0])
def test_superellipse_axis_pairs_are_found(n):
    # both symmetry axes are double normals for every exponent, including the C^2-only 2 < n < 3
    pairs = double_normals(f"superellipse:2,1,{n}")
    dists = sorted(p.distance for p in pairs)
    assert any(abs(d - 4.0) < 1e-9 for d in dists) and any(abs(d - 2.0) < 1e-9 for d in dists)
    assert all(p.antipodal for p in pairs)


def test_tiny_friction_finds_the_exactly_opposite_faces_without_exhausting_memory():
    # mu 1e-12 built a 2003^3 cell index (MemoryError); the icosahedron's 20 faces form 10 parallel pairs
    from polydactyl.synthesis.antipodal import antipodal_face_pairs

    ico = pd.load("icosahedron:1")
    fp = antipodal_face_pairs(ico, 1e-12)
    assert fp.total == 10
    n = ico.inward_normals[fp.faces]
    assert np.allclose(n[:, 0], -n[:, 1], atol=1e-12)
