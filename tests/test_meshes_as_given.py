"""Meshes as users have them: duplicated OBJ vertices, URDFs with scales and origins, multi-body files."""

import os

import numpy as np
import pytest

import polydactyl as pd
from polydactyl.errors import InvalidInputError
from polydactyl.objects import Mesh

trimesh = pytest.importorskip("trimesh")


def _split_vertices(tm):
    """Every face its own three vertices, as OBJ exporters write per-face-group normals and UVs."""
    v = tm.vertices[tm.faces].reshape(-1, 3)
    return v, np.arange(len(v)).reshape(-1, 3)


def test_exactly_coincident_vertices_are_merged_losslessly(tmp_path):
    tm = trimesh.creation.icosphere(2)
    v, f = _split_vertices(tm)
    m = Mesh.create(v, f, name="soup")
    assert len(m.vertices) == len(tm.vertices) and m.volume == pytest.approx(tm.volume, rel=1e-12)
    assert any("exactly coincident" in r for r in m.repairs)
    assert "exactly coincident" in " ".join(m.info()["repairs"])
    # nearly coincident vertices are not merged without repair=True: that would change the geometry
    v2 = v.copy()
    v2[0] += 1e-7
    with pytest.raises(pd.PolydactylError):
        Mesh.create(v2, f, name="nearly")
    with pytest.raises(pd.PolydactylError):
        Mesh.create(v, f, name="unmerged", merge=False)
    path = tmp_path / "split.obj"
    trimesh.Trimesh(v, f, process=False).export(path)
    assert pd.load(str(path)).volume == pytest.approx(tm.volume, rel=1e-6)  # OBJ keeps 8 digits


def test_overlapping_bodies_become_their_union():
    a = trimesh.creation.box(extents=(2, 1, 1))
    b = trimesh.creation.box(extents=(1, 2, 1))
    b.apply_translation([0.25, 0.5, 0])  # no vertex in common (touching bodies: see the note in objects.md)
    both = trimesh.util.concatenate([a, b])
    m = Mesh.create(both.vertices, both.faces, name="plus")
    # closed form: 2 + 2 - the 1 x 1 x 1 overlap
    assert m.model == "union of 2 bodies" and m.volume == pytest.approx(3.0, rel=1e-9)
    assert m.info()["model"] == "union of 2 bodies"
    g = pd.grip(m, "closure")
    assert g.closure


def test_inside_out_and_convex_defective_pieces():
    a = trimesh.creation.box(extents=(1, 1, 1))
    b = trimesh.creation.box(extents=(1, 1, 1))
    b.apply_translation([0.5, 0.25, 0.25])
    b.invert()  # an inward-facing piece
    both = trimesh.util.concatenate([a, b])
    m = Mesh.create(both.vertices, both.faces, name="inverted piece")
    assert m.volume == pytest.approx(2 - 0.5 * 0.75 * 0.75, rel=1e-9)
    # a convex piece with a degenerate sliver face is its hull
    c = trimesh.creation.box(extents=(1, 1, 1))
    v = np.vstack([c.vertices, (c.vertices[c.faces[0, 0]] + c.vertices[c.faces[0, 1]]) / 2])
    i, j, k = c.faces[0]
    mid = len(v) - 1
    f = np.vstack([c.faces[1:], [[i, mid, k], [mid, j, k], [i, j, mid]]])
    d = trimesh.creation.box(extents=(1, 1, 1))
    d.apply_translation([0.1, 0.5, 0.2])
    V = np.vstack([v, d.vertices])
    F = np.vstack([f, d.faces + len(v)])
    m2 = Mesh.create(V, F, name="sliver piece")
    assert m2.volume == pytest.approx(2 - 0.9 * 0.5 * 0.8, rel=1e-9)
    assert any("convex hulls" in r for r in m2.repairs)


def test_urdf_with_scale_and_origin(tmp_path):
    box = trimesh.creation.box(extents=(2, 4, 6))
    box.export(tmp_path / "part.obj")
    (tmp_path / "thing.urdf").write_text("""<robot name="thing"><link name="base">
      <collision><origin xyz="0.1 0.2 0.3" rpy="0 0 0"/>
        <geometry><mesh filename="package://part.obj" scale="0.015 0.015 0.015"/></geometry></collision>
      <collision><origin xyz="0.1 0.2 0.3" rpy="0 0 0"/><geometry><box size="0.03 0.01 0.01"/></geometry>
      </collision></link></robot>""")
    m = pd.load(str(tmp_path / "thing.urdf"))
    lo, hi = m.vertices.min(axis=0), m.vertices.max(axis=0)
    assert np.allclose(lo, [0.085, 0.17, 0.255]) and np.allclose(hi, [0.115, 0.23, 0.345])
    # the box primitive lies inside the scaled mesh but for its x ends: the union
    assert m.volume == pytest.approx(0.03 * 0.06 * 0.09, rel=1e-9)
    (tmp_path / "missing.urdf").write_text("""<robot name="m"><link name="l"><collision><geometry>
      <mesh filename="nowhere.obj"/></geometry></collision></link></robot>""")
    with pytest.raises(InvalidInputError, match="not found"):
        pd.load(str(tmp_path / "missing.urdf"))
    (tmp_path / "bad.urdf").write_text("<robot")
    with pytest.raises(InvalidInputError, match="could not read"):
        pd.load(str(tmp_path / "bad.urdf"))


def test_pybullet_objects_at_their_real_scale():
    pybullet_data = pytest.importorskip("pybullet_data")
    root = pybullet_data.getDataPath()
    duck = pd.load(os.path.join(root, "duck_vhacd.obj"))
    assert duck.model.startswith("union of 5 bodies")
    obj = pd.load(os.path.join(root, "random_urdfs", "000", "000.urdf"))
    raw = trimesh.load(os.path.join(root, "random_urdfs", "000", "000.obj"), force="mesh")
    # the URDF scales its mesh by 0.015; its VHACD hulls' hairline gaps were closed by moving every face
    # outward by delta (the repair says how far); a vertex moves by at most a few delta (sharp ones are
    # bevelled), so each extent grows by at most 2 x 6 delta
    note = [r for r in obj.repairs if r.startswith("closed the hairline gaps")]
    delta = float(note[0].split("(")[2].split(")")[0]) if note else 0.0
    want = 0.015 * np.ptp(raw.vertices, axis=0)
    grown = np.ptp(obj.vertices, axis=0) - want
    assert np.all(grown >= -1e-9 * want) and np.all(grown <= 12 * delta + 1e-9 * want)


def _need_igl():
    pytest.importorskip("igl", reason="the exact union needs the meshes extra (libigl)")


def test_a_surface_listed_twice_is_its_solid_once():
    _need_igl()
    # winding number 2 inside: the solid is the cube itself (closed form: volume 1, 12 faces)
    a = trimesh.creation.box(extents=(1, 1, 1))
    v = np.vstack([a.vertices, a.vertices])
    f = np.vstack([a.faces, a.faces + 8])
    m = Mesh.create(v, f, name="twice")
    assert m.model == "exact union of the solid it bounds"
    assert m.volume == pytest.approx(1.0, rel=1e-12) and len(m.faces) == 12
    assert any("winding number" in r for r in m.repairs)
    # asked for one body, nothing is unioned: the defect is reported instead
    with pytest.raises(pd.PolydactylError, match="non-manifold"):
        Mesh.create(v, f, name="twice", body=0)


def test_solids_touching_along_an_edge_are_split_by_index():
    from polydactyl.objects.mesh import _split_nonmanifold, validate_surface

    a = trimesh.creation.box(extents=(1, 1, 1))
    b = trimesh.creation.box(extents=(1, 1, 1))
    b.apply_translation([1, 1, 0])
    c = trimesh.util.concatenate([a, b])
    m = Mesh.create(c.vertices, c.faces, name="edge")
    # loaded, the two cubes are joined along the edge by moving their faces out by a hairline (1e-5 of the
    # size; see test_objects.py::test_hairline_gaps_between_convex_bodies_are_closed)
    assert m.model == "union of 2 bodies" and m.volume == pytest.approx(2.0, rel=1e-3)
    v, f = c.vertices, c.faces
    # the same surface with the two shared vertices merged has 4 faces at the shared edge ...
    key = np.unique(np.round(v, 12), axis=0, return_inverse=True)[1].reshape(-1)
    uv = np.zeros((key.max() + 1, 3))
    uv[key] = v
    fm = key[f]
    assert validate_surface(uv, fm, 1e-9).nonmanifold_edges == 1
    # ... and splitting gives each solid its own copy again
    v2, f2, copies = _split_nonmanifold(uv, fm)
    rep = validate_surface(v2, f2, 1e-9)
    assert copies == 2 and rep.closed and rep.oriented and rep.volume == pytest.approx(2.0, rel=1e-12)


def test_self_crossing_real_mesh_is_its_exact_union():
    _need_igl()
    pybullet_data = pytest.importorskip("pybullet_data")
    from polydactyl.objects._selfx import first_self_intersection
    from polydactyl.objects.mesh import read_mesh_arrays, validate_surface

    path = os.path.join(pybullet_data.getDataPath(), "duck.obj")
    v, f = read_mesh_arrays(path)
    raw = validate_surface(*_merged(v, f), 1e-9)
    assert raw.closed and raw.oriented  # it only crosses itself
    m = pd.load(path)
    assert m.model == "exact union of the solid it bounds"
    # an independent check of the result: trimesh sees a closed, consistently wound surface, and no two
    # faces cross
    tm = trimesh.Trimesh(m.vertices, m.faces, process=False)
    assert tm.is_watertight and tm.is_winding_consistent
    assert first_self_intersection(m.vertices, m.faces, 1e-9) is None
    # the crossings are small: the solid's volume is the signed volume up to the overlap
    assert m.volume == pytest.approx(raw.volume, rel=1e-2)


def _merged(v, f):
    from polydactyl.objects.mesh import _merge_exact

    return _merge_exact(v, f, [])


def test_without_the_meshes_extra_the_refusal_names_it(monkeypatch):
    import sys

    a = trimesh.creation.box(extents=(1, 1, 1))
    v = np.vstack([a.vertices, a.vertices])
    f = np.vstack([a.faces, a.faces + 8])
    monkeypatch.setitem(sys.modules, "igl", None)
    monkeypatch.setitem(sys.modules, "igl.copyleft", None)
    with pytest.raises(pd.PolydactylError, match=r"polydactyl\[meshes\]"):
        Mesh.create(v, f, name="twice")
