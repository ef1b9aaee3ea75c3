"""Real meshes no one here made: pybullet_data's watertight meshes must load and validate.

Measured (see docs/objects.md): of 1,037 watertight files holding 8,543 bodies, 99.3% of the bodies and
94.5% of the files validate; the rest have degenerate (zero-area) faces or a surface that crosses itself
(e.g. VHACD pieces with an inward-facing face lying across another face), each reported precisely.
"""

import glob
import os

import pytest

from polydactyl.errors import PolydactylError
from polydactyl.objects.mesh import mesh_bodies

pybullet_data = pytest.importorskip(
    "pybullet_data", reason="pybullet (a test extra: pip install -e '.[test]') ships the mesh corpus"
)
trimesh = pytest.importorskip("trimesh")


def _watertight_files():
    root = pybullet_data.getDataPath()
    files = sorted(glob.glob(os.path.join(root, "**", "*.obj"), recursive=True)
                   + glob.glob(os.path.join(root, "**", "*.stl"), recursive=True))
    out = []
    for f in files:
        try:
            m = trimesh.load(f, force="mesh")
        except Exception:  # noqa: BLE001 - unreadable files are not part of the denominator
            continue
        if isinstance(m, trimesh.Trimesh) and len(m.faces) and m.is_watertight:
            out.append(f)
    return out


@pytest.mark.slow
def test_pybullet_watertight_meshes_validate():
    files = _watertight_files()
    assert len(files) > 900, "pybullet_data should ship about a thousand watertight meshes"
    ok, failures, bodies, good_bodies = 0, [], 0, 0
    for f in files:
        results = mesh_bodies(f)
        errors = [r for r in results if isinstance(r, PolydactylError)]
        bodies += len(results)
        good_bodies += len(results) - len(errors)
        if errors:
            failures.append((f, str(errors[0])))
        else:
            ok += 1
    assert good_bodies / bodies >= 0.95, failures[:10]
    assert ok / len(files) >= 0.90, failures[:10]
    # every failure names the file and a precise reason
    for f, msg in failures:
        assert os.path.basename(f) in msg
        assert any(w in msg for w in ("degenerate", "open", "non-manifold", "oriented", "volume",
                                      "crosses itself"))


@pytest.mark.slow
def test_pybullet_files_and_urdfs_load_with_default_options():
    """Every mesh file and URDF of pybullet_data through ``load`` with default options.

    Measured: 1,128 of 1,188 mesh files and 1,069 of 1,095 URDFs (96.2% in all; 7% of the mesh files loaded
    before exact vertex merging and unions, 91.9% with manifold3d's unions but without the exact union of
    self-crossing surfaces). The rest are refused with the reason (see docs/objects.md).
    """
    import polydactyl as pd

    pytest.importorskip("igl", reason="the exact union of self-crossing surfaces needs the meshes extra")
    root = pybullet_data.getDataPath()
    files = sorted(glob.glob(os.path.join(root, "**", "*.obj"), recursive=True)
                   + glob.glob(os.path.join(root, "**", "*.stl"), recursive=True)
                   + glob.glob(os.path.join(root, "**", "*.urdf"), recursive=True))
    assert len(files) > 2200
    ok, failures = 0, []
    for f in files:
        try:
            pd.load(f)
            ok += 1
        except PolydactylError as exc:
            failures.append((f, str(exc)))
    assert ok / len(files) >= 0.96, failures[:10]
    for f, msg in failures:
        assert os.path.basename(f) in msg
        assert any(w in msg for w in ("degenerate", "open", "non-manifold", "oriented", "volume", "intersect",
                                      "bodies", "triangle", "URDF", "not found", "collision")), msg


@pytest.mark.slow
def test_default_synthesis_succeeds_on_random_objects():
    """The issue's objects (random_urdfs 000-011, default finger size): every MSS equilibrium, closure and
    minimal grip and every antipodal search succeeds, each grip certified and spaced.

    Before: 4 of random_urdfs 000-011 failed the default ``grip`` (non-simple facets, spacing refusals). The
    whole corpus is measured by ``benchmarks/corpus_synthesis.py`` (docs/objects.md)."""
    import polydactyl as pd
    from polydactyl.fingers import FingerSize, edge_distance, min_spacing
    from polydactyl.synthesis.antipodal import antipodal_face_pairs

    root = pybullet_data.getDataPath()
    failures = []
    for i in range(12):
        o = pd.load(os.path.join(root, "random_urdfs", f"{i:03d}", f"{i:03d}.urdf"))
        size = FingerSize.auto(o)
        for kind in ("equilibrium", "closure", "minimal"):
            try:
                g = pd.grip(o, kind)
            except PolydactylError as exc:
                failures.append((i, kind, str(exc)))
                continue
            assert g.equilibrium and (kind == "equilibrium" or g.closure)
            assert min_spacing(g.points) >= 2 * size.radius * (1 - 1e-9)
            assert edge_distance(o, g.points).min() >= size.clearance * (1 - 1e-6)
        if len(antipodal_face_pairs(o, 0.5, top=5).points) == 0:
            failures.append((i, "antipodal", "no pair"))
    assert not failures, failures
