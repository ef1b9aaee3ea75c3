"""Closure that rests on faceting (issue 27): tessellated curved surfaces against their smooth shapes.

A smooth torus, cylinder or sphere is exceptional (every inward normal meets its axis or centre: no
frictionless closure grasp); their meshes are not, because facets tilt. The smooth surface's normals at the
same contacts must take that closure away, and must keep a box's (whose edges are real) intact.
"""

import math

import numpy as np
import pytest

import polydactyl as pd
from polydactyl.faceting import faceting, smooth_normals
from polydactyl.objects import Mesh

trimesh = pytest.importorskip("trimesh")


def _mesh(tm, name):
    return Mesh.create(tm.vertices, tm.faces, name=name)


@pytest.mark.parametrize("sections", [16, 32, 64, 128])
def test_a_tessellated_torus_is_flagged_at_every_resolution(sections):
    o = _mesh(trimesh.creation.torus(0.05, 0.015, major_sections=sections, minor_sections=sections), "torus")
    assert not o.exceptional  # the mesh has a frictionless closure grip...
    g = pd.grip(o, "closure", finger_radius=0)
    assert g.closure
    # ...that resists torque about the axis only through the facets' tilt
    assert g.faceting is not None and g.faceting.sensitive
    assert g.faceting.epsilon_smooth < 0.05 * g.faceting.epsilon_mesh
    assert g.to_dict()["faceting_sensitive"] is True


@pytest.mark.parametrize("make", [lambda: trimesh.creation.cylinder(0.03, 0.1, sections=64),
                                  lambda: trimesh.creation.cylinder(0.03, 0.1, sections=256),
                                  lambda: trimesh.creation.icosphere(3)])
def test_tessellated_cylinders_and_spheres_are_flagged(make):
    o = _mesh(make(), "curved")
    g = pd.grip(o, "closure", finger_radius=0)
    assert g.faceting.sensitive


def test_real_edges_and_non_exceptional_smooth_shapes_are_not_flagged():
    box = pd.load("box:0.1,0.06,0.04")
    g = pd.grip(box, "minimal")
    assert not g.faceting.sensitive and g.faceting.ratio == pytest.approx(1.0)
    assert g.faceting.normal_change == pytest.approx(0.0, abs=1e-12)
    # a 16-sided prism turns by 22.5 degrees at its edges, more than the 20-degree sharp angle: real edges
    prism = _mesh(trimesh.creation.cylinder(0.03, 0.1, sections=16), "prism")
    assert not pd.grip(prism, "closure", finger_radius=0).faceting.sensitive
    # a tessellated ellipsoid 3:2:1 stands for a non-exceptional smooth shape: its closure survives
    ell = pd.load("ellipsoid:3,2,1").to_mesh(4)
    r = pd.grip(Mesh.create(ell.vertices, ell.faces), "closure", finger_radius=0).faceting
    assert r.closure_smooth and not r.sensitive


def test_smooth_normals_are_the_analytic_ones_on_a_sphere_and_a_cylinder():
    s = _mesh(trimesh.creation.icosphere(4, radius=1.0), "sphere")
    P, N = s.sample_boundary(500, seed=0)
    # the face of each sample: the nearest face centroid is not always right, so ask trimesh
    _, _, fi = trimesh.proximity.closest_point(s.trimesh, P)
    n = smooth_normals(s, P, fi)
    exact = -P / np.linalg.norm(P, axis=1, keepdims=True)
    assert np.degrees(np.arccos(np.clip((n * exact).sum(1), -1, 1))).max() < 0.5
    # faceted normals are off by up to the facets' angle
    assert np.degrees(np.arccos(np.clip((N * exact).sum(1), -1, 1))).max() > 1.0
    c = _mesh(trimesh.creation.cylinder(1.0, 2.0, sections=128), "cylinder")
    P, _ = c.sample_boundary(500, seed=1)
    _, _, fi = trimesh.proximity.closest_point(c.trimesh, P)
    n = smooth_normals(c, P, fi)
    side = np.abs(P[:, 2]) < 1 - 1e-9
    radial = -P[side, :2] / np.linalg.norm(P[side, :2], axis=1, keepdims=True)
    assert np.allclose(n[side, 2], 0, atol=1e-9)
    assert np.allclose(n[side, :2], radial, atol=math.radians(0.01))
    caps = ~side
    assert np.allclose(np.abs(n[caps, 2]), 1.0)  # the rim is a real edge: caps keep their normal


def test_faceting_is_invariant_under_rigid_motion_and_scaling():
    o = _mesh(trimesh.creation.torus(0.05, 0.015, major_sections=32, minor_sections=32), "torus")
    g = pd.grip(o, "closure", finger_radius=0)
    R = trimesh.transformations.random_rotation_matrix(np.random.default_rng(3).random(3))[:3, :3]
    m = Mesh.create(3.0 * o.vertices @ R.T + 1.0, o.faces)
    a = faceting(o, g.points, g.normals, g.faces)
    b = faceting(m, 3.0 * g.points @ R.T + 1.0, g.normals @ R.T, g.faces)
    assert a.sensitive == b.sensitive
    assert b.epsilon_mesh == pytest.approx(a.epsilon_mesh, rel=1e-6)
    assert b.normal_change == pytest.approx(a.normal_change, abs=1e-9)


def test_bad_input():
    box = pd.load("cube")
    with pytest.raises(pd.InvalidInputError, match="face"):
        smooth_normals(box, [[0.5, 0, 0]], [99])
    with pytest.raises(pd.InvalidInputError, match="keep"):
        faceting(box, [[0.5, 0, 0]], [[-1, 0, 0]], [0], keep=0.0)
