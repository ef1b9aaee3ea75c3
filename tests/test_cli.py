import json

import numpy as np
import pytest

from polydactyl.cli import main

GRASP = {
    "dimension": 2,
    "object": "rectangle:2,1",
    "mu": 0.0,
    "cone": "frictionless",
    "contacts": [
        {"point": [1, 0.2], "normal": [-1, 0]},
        {"point": [-1, -0.2], "normal": [1, 0]},
        {"point": [0.5, 0.5], "normal": [0, -1]},
        {"point": [-0.5, -0.5], "normal": [0, 1]},
    ],
}


@pytest.fixture
def grasp_file(tmp_path):
    path = tmp_path / "g.json"
    path.write_text(json.dumps(GRASP))
    return path


def test_analyze_json(grasp_file, capsys):
    assert main(["analyze", str(grasp_file), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["force_closure"] is True and out["equilibrium"] is True
    assert out["dimension"] == 2 and out["object"] == "rectangle:2,1"
    assert len(out["contacts"]) == 4 and all("force" in c for c in out["contacts"])
    assert out["certificate"]["kind"] == "positive_combination"
    assert sum(c["force"] for c in out["contacts"]) == pytest.approx(1.0)
    for key in ("torque_reference", "torque_scale", "margin", "cone", "mu"):
        assert key in out


def test_analyze_text_and_overrides(grasp_file, capsys):
    assert main(["analyze", str(grasp_file), "--mu", "0.3", "--cone", "exact"]) == 0
    text = capsys.readouterr().out
    assert "closure      True" in text and "mu=0.3" in text


def test_analyze_3d_pyramid(tmp_path, capsys):
    g = {"contacts": [{"point": [0, 0, 1], "normal": [0, 0, -1]},
                      {"point": [0, 0, -1], "normal": [0, 0, 1]}], "mu": 0.5}
    path = tmp_path / "g3.json"
    path.write_text(json.dumps(g))
    assert main(["analyze", str(path), "--cone", "pyramid:8", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["force_closure"] is False and out["boundary"] is True
    assert out["certificate"]["kind"] == "unresisted_wrench"
    assert len(out["contacts"][0]["force"]) == 3


@pytest.mark.parametrize(
    "content,match",
    [
        ("{not json", "not valid JSON"),
        ('{"contacts": []}', "non-empty 'contacts'"),
        ('{"contacts": [{"point": [0, 1]}]}', "needs 'point' and 'normal'"),
        ('{"contacts": [{"point": [0, 1], "normal": [0, -2]}]}', "normalize"),
        ('{"mu": -1, "contacts": [{"point": [0, 1], "normal": [0, -1]}]}', "mu must be >= 0"),
        ('{"contacts": [{"point": [0, 1], "normal": [0, -1, 0]}]}', "coordinates"),
    ],
)
def test_analyze_bad_documents(tmp_path, capsys, content, match):
    path = tmp_path / "bad.json"
    path.write_text(content)
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err
    assert match in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_missing_file(capsys):
    assert main(["analyze", "/nonexistent/g.json"]) == 2
    assert "no such file" in capsys.readouterr().err


def test_bad_option(grasp_file, capsys):
    assert main(["analyze", str(grasp_file), "--cone", "sphere"]) == 2
    assert "unknown cone" in capsys.readouterr().err
    assert main(["analyze", str(grasp_file), "--mu", "abc"]) == 2
    assert main(["frobnicate"]) == 2


def test_version_and_help(capsys):
    assert main(["--version"]) == 0
    assert "polydactyl" in capsys.readouterr().out
    assert main(["--help"]) == 0


def test_demo(tmp_path, capsys):
    out_dir = tmp_path / "demo"
    assert main(["demo", "--out", str(out_dir)]) == 0
    text = capsys.readouterr().out
    assert "rectangle-midpoints" in text and " NO" not in text and "index.html" in text
    report = json.loads((out_dir / "report.json").read_text())
    assert report["all_as_expected"] is True
    names = [t["name"] for t in report["tour"]]
    assert names == ["decisions", "grip", "physics", "minimal-grip", "plan", "regions", "icr", "antipodal",
                     "concurrent", "gait", "groping", "passive", "hand"]
    index = (out_dir / "index.html").read_text(encoding="utf-8")
    for t in report["tour"]:
        assert t["as_expected"], t
        if t["name"] not in ("physics", "hand") or not t.get("skipped"):
            assert t["figure"] and (out_dir / t["figure"]).stat().st_size > 1000, t["name"]
            assert f'src="{t["figure"]}"' in index
        if t["name"] != "physics" and not t.get("skipped"):
            page = (out_dir / t["page"]).read_text(encoding="utf-8") if t["page"] else ""
            assert len(page) > 5_000 and 'src="plotly.min.js"' in page, t["name"]  # the shared plotly.js
            assert f'href="{t["page"]}"' in index
    assert (out_dir / "plotly.min.js").stat().st_size > 1e6
    assert (out_dir / "report.md").exists()


def test_demo_json_without_figures(tmp_path, capsys, monkeypatch):
    import polydactyl.demo as demo_mod

    # two steps of the tour stand for all of it (test_demo runs the whole tour once)
    monkeypatch.setattr(demo_mod, "_STEPS", [demo_mod._tour_minimal, demo_mod._tour_antipodal])
    assert main(["demo", "--out", str(tmp_path / "demo"), "--json", "--no-figure"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["all_as_expected"] is True
    assert [t["name"] for t in doc["tour"]] == ["minimal-grip", "antipodal"]
    assert all(t["figure"] is None and t["page"] is None for t in doc["tour"])


def test_demo_without_plotly_says_how_to_get_the_pages(tmp_path, capsys, monkeypatch):
    import polydactyl.demo as demo_mod

    real = demo_mod._have
    monkeypatch.setattr(demo_mod, "_have", lambda m: False if m == "plotly" else real(m))
    # two steps of the tour, each with a page when plotly is there (test_demo runs the whole tour)
    monkeypatch.setattr(demo_mod, "_STEPS", [demo_mod._tour_minimal, demo_mod._tour_antipodal])
    out_dir = tmp_path / "demo"
    assert main(["demo", "--out", str(out_dir)]) == 0
    assert "pip install 'polydactyl[viz]'" in capsys.readouterr().out
    assert not list(out_dir.glob("*.html"))[1:]  # index.html only
    assert "pip install &#x27;polydactyl[viz]&#x27;" in (out_dir / "index.html").read_text() or \
        "polydactyl[viz]" in (out_dir / "index.html").read_text()


def test_module_entry_point():
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "polydactyl", "--version"], capture_output=True,
                       text=True, check=False)
    assert r.returncode == 0 and "polydactyl" in r.stdout


def test_shapes_lists_everything(capsys):
    from polydactyl.objects import SHAPES

    assert main(["shapes"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == len(SHAPES)
    assert any(line.startswith("box:x,y,z") for line in out)


@pytest.mark.parametrize("spec,kind,key", [
    ("box:2,1,0.5", "mesh", "facets"), ("ellipse:2,1", "curve", "area"),
    ("disc", "curve", "exceptional"), ("sphere", "surface", "volume"),
    ("rectangle:2,1", "polygon", "vertices"),
])
def test_info_json(spec, kind, key, capsys):
    assert main(["info", spec, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["kind"] == kind and key in out
    assert out["dimension"] in (2, 3) and out["largest_radius"] > 0


def test_info_values(capsys):
    assert main(["info", "box:2,1,0.5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["volume"] == pytest.approx(1.0) and out["facets"] == 6 and out["faces"] == 12
    assert out["exceptional"] is False and out["wrench_rank"] == 6
    assert main(["info", "disc", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["exceptional"] is True


def test_info_errors(tmp_path, capsys):
    assert main(["info", "box:1,2"]) == 2
    assert "takes 3" in capsys.readouterr().err
    assert main(["info", str(tmp_path / "nope.stl")]) == 2
    assert "no such file" in capsys.readouterr().err
    import trimesh

    tm = trimesh.creation.box()
    open_mesh = trimesh.Trimesh(tm.vertices, tm.faces[1:], process=False)
    path = tmp_path / "open.stl"
    open_mesh.export(path)
    assert main(["info", str(path)]) == 2
    err = capsys.readouterr().err
    assert "open" in err and "repair" in err and str(path) in err
    assert main(["info", str(path), "--repair", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["repairs"]


def test_info_multibody(tmp_path, capsys):
    import trimesh

    a = trimesh.creation.box()
    b = trimesh.creation.box(extents=(2, 2, 2))
    b.apply_translation([5, 0, 0])
    path = tmp_path / "two.ply"
    trimesh.util.concatenate([a, b]).export(path)
    assert main(["info", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    # two valid bodies: their union, held as one rigid object, and info says so
    assert out["model"].startswith("union of 2 bodies") and out["volume"] == pytest.approx(9.0)
    # a body that is not a closed surface: described body by body
    c = trimesh.creation.box(extents=(1, 1, 1))
    c.apply_translation([0, 9, 0])
    c.update_faces(np.arange(len(c.faces)) != 0)
    trimesh.util.concatenate([a, b, c]).export(path)
    assert main(["info", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["bodies"] == 3 and out["valid_bodies"] == 2
    assert main(["info", str(path), "--body", "largest", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["volume"] == pytest.approx(8.0)
    assert main(["info", str(path), "--body", "x"]) == 2


def test_analyze_with_object(grasp_file, capsys):
    assert main(["analyze", "rectangle:2,1", "--grasp", str(grasp_file), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["object"] == "rectangle:2,1"
    assert out["torque_reference"] == pytest.approx([0, 0])
    assert out["torque_scale"] == pytest.approx(np.hypot(1, 0.5))
    assert out["force_closure"] is True
    assert main(["analyze", "box:1,1,1", "--grasp", str(grasp_file)]) == 2
    assert "3D" in capsys.readouterr().err


def test_3d_plots_are_written_not_ignored(tmp_path, capsys):
    """Regression: `antipodal bunny.obj --plot x.png` and 3D `concurrent --plot` ignored --plot (exit 0)."""
    for argv in (["antipodal", "box:2,1,0.5"], ["antipodal", "ellipsoid:3,2,1"],
                 ["concurrent", "ellipsoid:3,2,1"]):
        out = tmp_path / f"{argv[0]}-{argv[1].split(':')[0]}.png"
        assert main([*argv, "--plot", str(out)]) == 0
        assert f"wrote {out}" in capsys.readouterr().out
        assert out.read_bytes()[:4] == b"\x89PNG"


def test_info_fails_when_no_body_is_valid(tmp_path, capsys):
    import trimesh

    a = trimesh.creation.box((1, 1, 1))
    b = a.copy()
    b.apply_translation((3, 0, 0))
    opened = [trimesh.Trimesh(m.vertices, m.faces[:-1]) for m in (a, b)]
    path = tmp_path / "two-open.stl"
    trimesh.util.concatenate(opened).export(path)
    assert main(["info", str(path)]) == 2
    cap = capsys.readouterr()
    assert "valid_bodies    0" in cap.out and "none of its 2 bodies" in cap.err


def test_exclusive_grip_kinds_are_refused(capsys):
    assert main(["grip", "box:1,1,1", "--minimal", "--closure"]) == 2
    assert "exclude each other" in capsys.readouterr().err
