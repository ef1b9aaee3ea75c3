"""Mesh intake with ``repair=True``: the winding-number remesh of last resort, lenient URDFs, capsules."""

import numpy as np
import pytest
import trimesh

import polydactyl as pd
from polydactyl.errors import DegenerateGeometryError, InvalidInputError
from polydactyl.objects import Mesh, MultiBodyError
from polydactyl.objects.urdf import lenient_urdf

pytest.importorskip("igl")


def _box_with_fin():
    """A 1 x 2 x 3 box with a fin triangle on one edge: a non-manifold edge no local repair removes."""
    tm = trimesh.creation.box(extents=(1, 2, 3))
    v, f = np.asarray(tm.vertices), np.asarray(tm.faces)
    a, b = f[0][0], f[0][1]
    return np.vstack([v, [[1.0, 1.5, 1.8]]]), np.vstack([f, [[a, b, len(v)]]])


def test_remesh_takes_the_solid_a_defective_surface_bounds():
    v, f = _box_with_fin()
    with pytest.raises(DegenerateGeometryError, match="non-manifold"):
        Mesh.create(v, f)
    m = Mesh.create(v, f, repair=True)
    assert m.model.startswith("solid of winding number >= 1/2, remeshed")
    note = m.repairs[0]
    assert "generalized winding number" in note and "marching cubes" in note
    h = float(note.split("grid of cell ")[1].split(",")[0])
    # the fin bounds no volume: the solid is the box, to about a cell
    assert m.volume == pytest.approx(6.0, rel=0.03)
    # independent check: points of the box (analytic) are inside the remeshed solid (trimesh's ray test)
    # and points outside are outside, except within two cells of the box's surface
    rng = np.random.default_rng(0)
    q = rng.uniform([-1, -1.5, -2], [1, 1.5, 2], size=(4000, 3))
    half = np.array([0.5, 1.0, 1.5])
    depth = np.min(half - np.abs(q), axis=1)  # > 0 inside the box, distance to its nearest face plane
    clear = np.abs(depth) > 2 * h
    inside = trimesh.Trimesh(m.vertices, m.faces, process=False).contains(q[clear])
    assert np.array_equal(inside, depth[clear] > 0)
    # every vertex of the new surface is within a cell of the box's surface
    out = np.abs(m.vertices) - half
    dist = np.where((out > 0).any(axis=1), np.linalg.norm(np.maximum(out, 0), axis=1), -out.max(axis=1))
    assert dist.max() <= h


def test_refusals_say_the_remesh_loads_them(tmp_path):
    v, f = _box_with_fin()
    path = tmp_path / "fin.obj"
    trimesh.Trimesh(v, f, process=False).export(path)
    with pytest.raises(DegenerateGeometryError,
                       match=r"repair=True \(CLI: --repair\) loads it, changing: remeshed as the solid"):
        pd.load(str(path))
    assert pd.load(str(path), repair=True).volume == pytest.approx(6.0, rel=0.03)
    # two bodies, one of them defective: no union by default; the remesh loads the whole file
    tm2 = trimesh.creation.box(extents=(1, 1, 1))
    v2 = np.vstack([v, np.asarray(tm2.vertices) + [3.0, 0, 0]])
    f2 = np.vstack([f, np.asarray(tm2.faces) + len(v)])
    two = tmp_path / "two.obj"
    trimesh.Trimesh(v2, f2, process=False).export(two)
    with pytest.raises(MultiBodyError, match=r"pick one .*repair=True \(CLI: --repair\) loads it as one "
                                             r"object, changing: remeshed"):
        pd.load(str(two))
    both = pd.load(str(two), repair=True)
    h = float(both.repairs[0].split("grid of cell ")[1].split(",")[0])
    # the surface moves by less than a cell: the volume by less than its area (22 + 6) times half a cell
    assert abs(both.volume - 7.0) <= 28 * h / 2 and "disjoint parts" in both.model
    # an explicit body keeps its own answer
    assert pd.load(str(two), body=1).volume == pytest.approx(1.0)


def test_remesh_of_an_open_sheet_is_empty():
    from polydactyl.objects.mesh import _remesh_winding

    # a wavy open sheet: its winding number is below 1/2 everywhere off it, so it bounds no solid
    x, y = np.meshgrid(np.linspace(0, 1, 8), np.linspace(0, 1, 8))
    v = np.c_[x.ravel(), y.ravel(), 0.1 * np.sin(6 * x.ravel()) + 0.013]
    i = np.arange(7)[:, None] * 8 + np.arange(7)[None, :]
    f = np.r_[np.c_[i.ravel(), i.ravel() + 1, i.ravel() + 9], np.c_[i.ravel(), i.ravel() + 9, i.ravel() + 8]]
    V, _, why = _remesh_winding(v, f)
    assert V is None and "bounds no solid" in why
    # a flat one is empty
    v[:, 2] = 0.0
    V, _, why = _remesh_winding(v, f)
    assert V is None and ("empty" in why or "bounds no solid" in why)


def test_lenient_urdf_fixes_only_slips():
    text = ('<origin rpy="0 0 0" xyz="0.07, 0, -0.69"/><limit lower="-1.57." upper="1.57"/>'
            '<origin xyz="$(optenv IMU_XYZ 0.19 0 0.149)"/><joint name="j" type="spherical"/>'
            '<link name="a.b,"/><limit lower="abc"/>')
    out, changes = lenient_urdf(text)
    assert 'xyz="0.07 0 -0.69"' in out and 'lower="-1.57"' in out and 'xyz="0.19 0 0.149"' in out
    assert 'type="fixed"' in out
    assert '<link name="a.b,"/>' in out and 'lower="abc"' in out  # not numbers: left for the parser
    assert len(changes) == 5
    clean, none = lenient_urdf('<origin xyz="1 2 3"/>')
    assert none == [] and clean == '<origin xyz="1 2 3"/>'


URDF = """<robot name="r">
  <link name="base"><collision><origin xyz="{x}" rpy="0 0 0"/><geometry><box size="1 1 1"/></geometry>
  </collision></link>
  <link name="arm"><collision><geometry><box size="0.5 0.5 2"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 1"/>
    <limit lower="{lo}" upper="1.57" effort="1" velocity="1"/></joint>
</robot>"""


def test_lenient_urdf_reading_is_a_recorded_repair(tmp_path):
    slip, clean = tmp_path / "slip.urdf", tmp_path / "clean.urdf"
    slip.write_text(URDF.format(x="0, 0, 0.", lo="-1.57."))
    clean.write_text(URDF.format(x="0 0 0", lo="-1.57"))
    with pytest.raises(InvalidInputError, match=r"could not read the URDF .*repair=True \(CLI: --repair\) "
                                                r"loads it, changing: read the URDF leniently"):
        pd.load(str(slip))
    fixed, ref = pd.load(str(slip), repair=True), pd.load(str(clean))
    assert any("leniently" in r for r in fixed.repairs)
    assert np.array_equal(fixed.vertices, ref.vertices) and np.array_equal(fixed.faces, ref.faces)


def test_capsules_are_their_cylinder_and_spheres(tmp_path):
    r, L = 0.05, 0.2
    path = tmp_path / "capsule.urdf"
    path.write_text('<robot name="c"><link name="a"><collision><origin xyz="0.1 0 0" '
                    'rpy="0 1.5707963267948966 0"/><geometry>'
                    f'<capsule radius="{r}" length="{L}"/></geometry></collision></link></robot>')
    o = pd.load(str(path))  # by default: pybullet's capsule is no slip
    exact = np.pi * r * r * L + 4.0 / 3.0 * np.pi * r**3
    assert o.volume == pytest.approx(exact, rel=0.02) and o.volume < exact  # inscribed tessellations
    # pitch pi/2 turns the capsule's z axis onto x: it spans 0.1 -+ (L/2 + r) there, and r across
    lo, hi = o.vertices.min(axis=0), o.vertices.max(axis=0)
    assert lo[0] == pytest.approx(0.1 - L / 2 - r) and hi[0] == pytest.approx(0.1 + L / 2 + r)
    assert np.all(hi[1:] <= r + 1e-12) and np.all(hi[1:] >= 0.95 * r)


def test_fix_winding_matches_trimesh():
    """Our compiled winding fix against trimesh's networkx traversal: the same faces on a connected surface;
    per component the same or all reversed (each keeps its own first face's winding) on several."""
    from polydactyl.objects.mesh import _face_labels, _fix_winding

    rng = np.random.default_rng(3)
    parts = [trimesh.creation.icosphere(2), trimesh.creation.torus(1.0, 0.3),
             trimesh.creation.box(extents=(1, 2, 3))]
    for tm in parts:
        f = np.asarray(tm.faces).copy()
        flip = rng.random(len(f)) < 0.4
        f[flip] = f[flip][:, ::-1]
        bad = trimesh.Trimesh(tm.vertices, f, process=False)
        ref = bad.copy()
        trimesh.repair.fix_winding(ref)
        ours = _fix_winding(f, np.asarray(bad.face_adjacency))
        assert np.array_equal(ours, np.asarray(ref.faces))
        assert trimesh.Trimesh(tm.vertices, ours, process=False).is_winding_consistent
    # three components at once
    v = np.vstack([np.asarray(p.vertices) + [4.0 * k, 0, 0] for k, p in enumerate(parts)])
    offs = np.cumsum([0] + [len(p.vertices) for p in parts])
    f = np.vstack([np.asarray(p.faces) + offs[k] for k, p in enumerate(parts)])
    flip = rng.random(len(f)) < 0.4
    f[flip] = f[flip][:, ::-1]
    bad = trimesh.Trimesh(v, f, process=False)
    ref = bad.copy()
    trimesh.repair.fix_winding(ref)
    ours = _fix_winding(f, np.asarray(bad.face_adjacency))
    lab, n = _face_labels(f, len(v))
    assert n == 3
    for c in range(n):
        a, b = ours[lab == c], np.asarray(ref.faces)[lab == c]
        assert np.array_equal(a, b) or np.array_equal(a, b[:, ::-1])


def _open_cup_with_a_hole():
    """An open cup (a wall 0.1 thick, open at the top) with a hole in its bottom face."""
    outer = trimesh.creation.cylinder(radius=1.0, height=2.0, sections=24)
    inner = trimesh.creation.cylinder(radius=0.9, height=2.0, sections=24)
    inner.apply_translation([0, 0, 0.1])
    cup = outer.difference(inner, engine="manifold")
    v, f = np.asarray(cup.vertices), np.asarray(cup.faces)
    top = v[f].max(axis=1)[:, 2] < v[:, 2].max() - 1e-9  # drop the faces of the rim: open at the top
    return v, f[top][5:]  # and a few bottom faces: a hole


@pytest.mark.parametrize("shape", ["fin", "cup"])
def test_coarse_to_fine_winding_numbers_give_the_full_grid_surface(monkeypatch, shape):
    """The winding numbers evaluated near the surface only give marching cubes the full grid's input: the
    same signs everywhere and the same values at both ends of every sign-changing edge, so the same remesh."""
    import igl

    from polydactyl.objects import mesh as M

    v, f = _box_with_fin() if shape == "fin" else _open_cup_with_a_hole()
    v, f = np.ascontiguousarray(v, dtype=float), np.ascontiguousarray(f, dtype=np.int64)
    lo, hi = v.min(axis=0), v.max(axis=0)
    h = float((hi - lo).max()) / 96
    o = lo - 2 * h
    n = np.ceil((hi + 2 * h - o) / h).astype(np.int64) + 1
    g = M._winding_field(igl, v, f, o, h, n, 1)
    monkeypatch.setattr(M, "WINDING_DIRECT_POINTS", 10 ** 12)
    full = M._winding_field(igl, v, f, o, h, n, 1)
    assert np.array_equal(g > 0, full > 0)
    for ax in range(3):
        a, b = [slice(None)] * 3, [slice(None)] * 3
        a[ax], b[ax] = slice(0, -1), slice(1, None)
        change = (full[tuple(a)] > 0) != (full[tuple(b)] > 0)
        assert change.any()
        assert np.array_equal(g[tuple(a)][change], full[tuple(a)][change])
        assert np.array_equal(g[tuple(b)][change], full[tuple(b)][change])
    # far from the surface only a share of the points was evaluated (interpolated values differ there)
    assert (g != full).mean() > 0.3
    monkeypatch.setattr(M, "WINDING_DIRECT_POINTS", 32 ** 3)
    M._SOLID_MEMO.clear()
    a1 = M._remesh_of(igl, v, f, 64)
    monkeypatch.setattr(M, "WINDING_DIRECT_POINTS", 10 ** 12)
    a2 = M._remesh_of(igl, v, f, 64)
    assert a1[2] == a2[2] and np.array_equal(a1[0], a2[0]) and np.array_equal(a1[1], a2[1])


def test_a_refused_load_computes_the_exact_union_and_the_remesh_once(monkeypatch):
    """The refusal's verdict on repair meets the same surface as the default load: remembered, not redone;
    what is remembered cannot be changed through the arrays handed out."""
    from polydactyl.objects import mesh as M

    calls: list[str] = []
    union, remesh = M._exact_union_of, M._remesh_of
    monkeypatch.setattr(M, "_exact_union_of", lambda *a: (calls.append("union"), union(*a))[1])
    monkeypatch.setattr(M, "_remesh_of", lambda *a: (calls.append("remesh"), remesh(*a))[1])
    M._SOLID_MEMO.clear()
    v, f = _box_with_fin()
    m1 = Mesh.create(v, f, repair=True)
    m2 = Mesh.create(v, f, repair=True)
    assert calls.count("remesh") == 1
    assert np.array_equal(m1.vertices, m2.vertices) and m1.repairs == m2.repairs
    V, F, note = M._remesh_winding(v, f)
    kept = V.copy()
    V[:] = 0.0
    assert np.array_equal(M._remesh_winding(v, f)[0], kept) and np.abs(kept).max() > 0
    assert calls.count("remesh") == 1
