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
    # the URDF scales its mesh by 0.015
    assert np.ptp(obj.vertices, axis=0) == pytest.approx(0.015 * np.ptp(raw.vertices, axis=0), rel=1e-9)
