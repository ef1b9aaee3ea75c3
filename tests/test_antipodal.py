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
    assert main(["antipodal", "box:1,1,1"]) == 2
