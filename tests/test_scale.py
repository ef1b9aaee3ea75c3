"""Scale and translation robustness: every algorithm gives the same answer for the object scaled by
1e-6..1e6 and moved far from the origin (lengths scale, margins and verdicts do not), to 1e-9 relative.

Generic objects (hulls of random points) are used: symmetric ones have exact ties that rounding breaks one
way or the other, which changes which (equally valid) grasp is returned, not its correctness. A translation
of ``t`` costs the coordinates ``t / size`` of their 16 digits; the tests move objects by up to 1e3 times
their size (1e-13 of them).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import trimesh
from scipy.spatial import ConvexHull

import polydactyl as pd
from polydactyl.objects import Mesh, Polygon
from polydactyl.regions import force_closure_regions
from polydactyl.synthesis.antipodal import antipodal_edge_pairs, antipodal_face_pairs

_rng = np.random.default_rng(3)
_H = trimesh.convex.convex_hull(_rng.normal(size=(30, 3)))
SOLID = Mesh.create(_H.vertices, _H.faces, name="hull30")
_P = _rng.normal(size=(40, 2))
POLY = Polygon.create(_P[ConvexHull(_P).vertices], name="hull40")
CASES = [(1e-6, 0.0), (1e6, 0.0), (1e-3, 1.0), (1e4, -3e6), (1.0, 1e3)]


def _moved(o, s, t):
    if o.kind == "mesh":
        return Mesh.create(o.vertices * s + t, o.faces, name=f"{o.name}*{s:g}+{t:g}")
    return Polygon.create(o.vertices * s + t, name=f"{o.name}*{s:g}+{t:g}")


@pytest.mark.slow
@pytest.mark.parametrize("s,t", CASES)
@pytest.mark.parametrize("kind", ["equilibrium", "closure", "minimal"])
@pytest.mark.parametrize("obj", [SOLID, POLY], ids=["mesh", "polygon"])
def test_grips(obj, kind, s, t):
    a = pd.grip(obj, kind, budget=1)
    b = pd.grip(_moved(obj, s, t), kind, budget=1)
    assert a.fingers == b.fingers and bool(a.closure) == bool(b.closure)
    if kind == "minimal":  # a randomised search within a time budget: the same kind of answer, not the same
        assert b.closure and b.fingers == (4 if obj.dimension == 2 else 7)  # D + 1, D the wrench dimension
        return
    assert b.margin == pytest.approx(a.margin, rel=1e-9, abs=1e-12)
    np.testing.assert_allclose((b.points - t) / s, a.points, atol=1e-9 * obj.largest_radius)


@pytest.mark.parametrize("s,t", CASES)
def test_enclosing_triangle(s, t):
    a = pd.min_enclosing_triangle(POLY)
    b = pd.min_enclosing_triangle(_moved(POLY, s, t))
    assert b.area == pytest.approx(a.area * s * s, rel=1e-9)
    np.testing.assert_allclose(np.sort((b.vertices - t) / s, axis=0), np.sort(a.vertices, axis=0),
                               atol=1e-9 * POLY.largest_radius)


@pytest.mark.parametrize("s,t", CASES)
def test_antipodal_pairs(s, t):
    a = antipodal_face_pairs(SOLID, 0.3)
    b = antipodal_face_pairs(_moved(SOLID, s, t), 0.3)
    assert a.total == b.total
    np.testing.assert_allclose(b.margin, a.margin, rtol=1e-9, atol=1e-12)
    e = antipodal_edge_pairs(POLY, 0.3)
    f = antipodal_edge_pairs(_moved(POLY, s, t), 0.3)
    assert len(e.points) == len(f.points)
    np.testing.assert_allclose((f.points - t) / s, e.points, atol=1e-9 * POLY.largest_radius)


@functools.lru_cache(maxsize=1)
def _jittered_regions():
    reg = pd.load("icosahedron:1")
    jit = reg.vertices * (1 + 0.03 * np.random.default_rng(1).normal(size=(len(reg.vertices), 1)))
    ico = Mesh.create(jit, reg.faces, name="jittered icosahedron")
    return ico, force_closure_regions(ico, fingers=4, mu=0.2)


@pytest.mark.slow
@pytest.mark.parametrize("s,t", [(1e-6, 0.0), (1e4, 1e3)])
def test_force_closure_regions(s, t):
    """Regression: at 1e-6 m HiGHS's absolute tolerances changed the regions by 10%; 1e6 m from the origin
    the icosahedron had none. (An icosahedron with jittered vertices: the regular one has exact ties.)"""
    ico, a = _jittered_regions()
    b = force_closure_regions(_moved(ico, s, t), fingers=4, mu=0.2)
    assert len(a.results) == len(b.results) > 0
    np.testing.assert_allclose(sorted(r.min_side / s for r in b.results),
                               sorted(r.min_side for r in a.results), rtol=1e-9)
    r = b.results[0]
    P = r.sample(200, seed=0)
    assert pd.force_closure(P, np.broadcast_to(r.normals, P.shape), 0.2, cone="pyramid:8").closure.all()


@pytest.mark.parametrize("s", [1e-6, 1e6])
def test_quality_metrics(s):
    g = pd.grip(SOLID, "minimal")
    kw = {"cone": "pyramid:8"}
    for norm in ("l1", "linf"):
        a = pd.epsilon(g.points, g.normals, 0.5, norm=norm, **kw)
        b = pd.epsilon(g.points * s, g.normals, 0.5, norm=norm, **kw)
        assert b.value == pytest.approx(a.value, rel=1e-9)
    assert pd.min_singular_value(g.points * s, g.normals, 0.5).value == pytest.approx(
        pd.min_singular_value(g.points, g.normals, 0.5).value, rel=1e-9)
