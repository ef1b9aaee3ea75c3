"""Units and scale (issue 27): declared at load, recorded in every document, warned about when implausible."""

import json
import os

import numpy as np
import pytest

import polydactyl as pd
from polydactyl.cli import main
from polydactyl.units import extent, physics_size_warnings, size_warnings


def test_units_convert_to_metres_and_are_recorded():
    a = pd.load("box:100,60,40")
    b = pd.load("box:100,60,40", units="mm")
    assert a.units is None and a.scale == 1.0
    assert b.units == "m" and b.scale == pytest.approx(1e-3)
    assert np.allclose(b.vertices, a.vertices * 1e-3, rtol=0, atol=1e-15)
    c = pd.load("box:100,60,40", units="cm", scale=2.0)
    assert c.scale == pytest.approx(0.02) and extent(c) == pytest.approx(2.0)
    p = pd.load("rectangle:2,1", units="in")
    assert p.units == "m" and p.largest_radius == pytest.approx(0.0254 * np.hypot(1, 0.5))
    info = b.info()
    assert info["units"] == "m" and info["scale"] == pytest.approx(1e-3)


def test_bad_units_and_scales_are_refused_with_the_fix():
    with pytest.raises(pd.InvalidInputError, match="units must be one of m, cm, mm, in"):
        pd.load("cube", units="furlong")
    with pytest.raises(pd.InvalidInputError, match="scale"):
        pd.load("cube", scale=0.0)
    with pytest.raises(pd.InvalidInputError, match="scale"):
        pd.load("cube", scale=float("nan"))
    with pytest.raises(pd.InvalidInputError, match="smooth shape.*spec"):
        pd.load("ellipse:2,1", units="mm")
    pybullet_data = pytest.importorskip("pybullet_data")
    urdf = os.path.join(pybullet_data.getDataPath(), "random_urdfs", "000", "000.urdf")
    assert pd.load(urdf).units == "m"
    with pytest.raises(pd.InvalidInputError, match="URDF is in metres"):
        pd.load(urdf, units="mm")
    assert pd.load(urdf, scale=2.0).scale == pytest.approx(2.0)


def test_grips_scale_with_the_declared_units(capsys):
    assert main(["grip", "box:100,60,40", "--json"]) == 0
    raw = json.loads(capsys.readouterr().out)
    assert main(["grip", "box:100,60,40", "--units", "mm", "--json"]) == 0
    mm = json.loads(capsys.readouterr().out)
    assert raw["units"] == "undeclared" and raw["scale"] == 1.0
    assert mm["units"] == "m" and mm["scale"] == pytest.approx(1e-3)
    P = np.array([c["point"] for c in raw["contacts"]])
    Q = np.array([c["point"] for c in mm["contacts"]])
    assert np.allclose(Q, 1e-3 * P, rtol=0, atol=1e-12)
    assert mm["finger_radius"] == pytest.approx(1e-3 * raw["finger_radius"])
    assert main(["info", "box:100,60,40", "--units", "mm", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["units"] == "m"


def test_size_warnings_name_the_mismatch_and_the_fix():
    from polydactyl.grippers import load_gripper

    franka = load_gripper("franka")
    big = pd.load("box:100,60,40")  # 100 file units: read as metres, far too big
    (w,) = size_warnings(big, franka)
    assert "more than 10x" in w and "--units mm" in w
    assert size_warnings(pd.load("box:100,60,40", units="mm"), franka) == []
    (small,) = size_warnings(pd.load("box:5,4,3", units="mm"), franka)
    assert "smaller than" in small and "--scale" in small
    hand = load_gripper("hand3")
    assert size_warnings(pd.load("box:60,40,30", units="mm"), hand) == []
    assert size_warnings(pd.load("box:60,40,30"), hand)
    assert physics_size_warnings(pd.load("box:0.1,0.06,0.04")) == []
    (p,) = physics_size_warnings(pd.load("box:100,60,40"))
    assert "more than the 2 m" in p and "--units mm" in p


def test_poses_warn_on_stderr_and_in_the_json(capsys):
    pytest.importorskip("fcl", reason="gripper poses need the grippers extra")
    assert main(["poses", "box:100,60,40", "--gripper", "franka", "--top", "1", "--json"]) in (0, 2)
    cap = capsys.readouterr()
    assert "polydactyl: warning:" in cap.err and "--units mm" in cap.err
    if cap.out.strip():
        assert json.loads(cap.out)["warnings"]
    args = ["poses", "box:100,60,40", "--units", "mm", "--gripper", "franka", "--top", "1", "--json"]
    assert main(args) == 0
    cap = capsys.readouterr()
    doc = json.loads(cap.out)
    assert doc["warnings"] == [] and "warning" not in cap.err and doc["units"] == "m"


def test_a_dataset_records_units_and_scale(tmp_path):
    pytest.importorskip("pyarrow")
    import trimesh

    from polydactyl.dataset import DatasetOptions, build_dataset, read_dataset

    folder = tmp_path / "objs"
    folder.mkdir()
    trimesh.creation.box(extents=(60, 40, 30)).export(folder / "box_mm.stl")
    opts = DatasetOptions(tasks=("grips",), units="mm")
    build_dataset([folder], tmp_path / "ds", opts, workers=1)
    objects, grasps = read_dataset(tmp_path / "ds")
    assert objects["units"].tolist() == ["m"] and objects["scale"].tolist() == pytest.approx([1e-3])
    assert objects["largest_radius"].iloc[0] == pytest.approx(0.5e-3 * np.linalg.norm([60, 40, 30]))
    with pytest.raises(pd.InvalidInputError, match="units"):
        DatasetOptions(units="yd")
