"""The interactive pages (polydactyl.viz.web, `polydactyl view`, `--html`), in Python and in a real browser.

The browser tests drive Debian's chromium through Playwright: each kind of page loads without console errors,
and its screenshot has the object's pixels in the middle of the plot (not a blank page). When chromium or
Playwright is missing they are skipped, unless POLYDACTYL_REQUIRE_BROWSER=1 (CI sets it), where they fail.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import sys

import numpy as np
import pytest

import polydactyl as pd
from polydactyl.cli import main
from polydactyl.errors import InvalidInputError, MissingDependencyError

pytest.importorskip("plotly")
from polydactyl.viz.web import result_kind, view  # noqa: E402


def _run(argv, capsys):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def docs(tmp_path_factory):
    """The --json output of every command that draws, on small objects."""
    d = tmp_path_factory.mktemp("docs")
    cmds = {
        "grip": ["grip", "box:2,1,0.5"],
        "grip2d": ["grip", "rectangle:2,1"],
        "plan": ["plan", "box:2,1,0.5", "--fingers", "3", "--budget", "1", "--top", "2"],
        "pairs2d": ["antipodal", "rectangle:2,1"],
        "pairs3d": ["antipodal", "box:2,1,0.5", "--top", "3"],
        "pairs_smooth": ["antipodal", "ellipsoid:3,2,1"],
        "concurrent": ["concurrent", "ellipse:2,1", "--family", "3"],
        "regions": ["regions", "octahedron", "--top", "2"],
        "triangle": ["triangle", "regular-polygon:5"],
        "groping": ["grope", "rectangle:3,1", "--rotation", "17"],
        "jaws": ["grope", "regular-polygon:5", "--fingers", "2"],
        "gait": ["gait", "ellipse:2,1", "--rotate", "90"],
        "poses": ["poses", "box:0.06,0.04,0.03", "--top", "3"],
        "icr": ["regions", "box:2,1,1", "--method", "icr", "--fingers", "4", "--mu", "0.5"],
    }
    out = {}
    for name, argv in cmds.items():
        buf = io.StringIO()
        saved = sys.stdout
        sys.stdout = buf
        try:
            assert main([*argv, "--json"]) == 0, name
        finally:
            sys.stdout = saved
        out[name] = (argv[1], json.loads(buf.getvalue()))
        (d / f"{name}.json").write_text(buf.getvalue(), encoding="utf-8")
    out["_dir"] = d
    return out


KINDS = {"grip": "grasp", "grip2d": "grasp", "plan": "grasps", "pairs2d": "pairs", "pairs3d": "pairs",
         "pairs_smooth": "pairs", "concurrent": "concurrent", "regions": "regions", "triangle": "triangle",
         "groping": "groping", "jaws": "jaws", "gait": "gait", "poses": "poses",
         "icr": "icr"}


@pytest.mark.parametrize("name", sorted(KINDS))
def test_every_command_document_is_recognised_and_drawn(docs, name):
    obj, doc = docs[name]
    assert result_kind(doc) == KINDS[name]
    fig = view(obj, doc)
    assert len(fig.data) >= 2  # the object and something on it
    dim = pd.load(obj).dimension
    assert all((t.type in ("scatter",)) == (dim == 2) for t in fig.data if t.type != "cone")
    if KINDS[name] in ("gait", "groping"):
        assert len(fig.frames) >= 2 and fig.layout.sliders


def test_grasp_page_draws_contacts_cones_and_forces_where_they_are():
    pts = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]]
    nrm = [[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0]]
    doc = {"contacts": [{"point": p, "normal": n, "force": 1.0} for p, n in zip(pts, nrm, strict=True)],
           "mu": 0.5}
    fig = view("cube:2", doc)
    contacts = next(t for t in fig.data if t.name == "contacts")
    assert np.allclose(np.c_[contacts.x, contacts.y, contacts.z], pts)
    cones = next(t for t in fig.data if t.name == "friction cones")
    apex = np.c_[cones.x, cones.y, cones.z][::25]  # apex first, then 24 rim points, per contact
    assert np.allclose(apex, pts)
    rim = np.c_[cones.x, cones.y, cones.z].reshape(4, 25, 3)[:, 1:] - np.asarray(pts)[:, None]
    out = -np.asarray(nrm, dtype=float)[:, None]
    cos = np.sum(rim * out, axis=2) / np.linalg.norm(rim, axis=2)
    assert np.allclose(cos, 1 / np.sqrt(1 + 0.5**2))  # half-angle atan(mu), outside the object
    forces = next(t for t in fig.data if t.name == "contact forces")
    seg = np.c_[forces.x, forces.y, forces.z].reshape(4, 3, 3)
    d = seg[:, 1] - seg[:, 0]
    assert np.allclose(seg[:, 1], pts) and np.allclose(d / np.linalg.norm(d, axis=1)[:, None], nrm)


def test_frictionless_grasp_has_no_cones_and_2d_cones_have_two_edges():
    doc = {"contacts": [{"point": [1, 0], "normal": [-1, 0]}, {"point": [-1, 0], "normal": [1, 0]}],
           "mu": 0.0}
    assert not [t for t in view("disc", doc).data if t.name == "friction cones"]
    doc["mu"] = 1.0
    edges = [t for t in view("disc", doc).data if t.name == "friction cones"]
    assert len(edges) == 2
    e = np.c_[edges[0].x, edges[0].y].reshape(2, 3, 2)
    v = e[:, 1] - e[:, 0]
    cos = np.sum(v * np.array([[1, 0], [-1, 0]]), axis=1) / np.linalg.norm(v, axis=1)
    assert np.allclose(cos, np.cos(np.pi / 4))


def test_gait_frames_move_the_object(docs):
    obj, doc = docs["gait"]
    fig = view(obj, doc)
    sampled = doc["states"][:: max(1, len(doc["states"]) // 150)]
    assert len(fig.frames) == len(sampled)

    def rot(a):
        return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])

    s0, s1 = sampled[0], sampled[-1]
    first = np.c_[fig.frames[0].data[0].x, fig.frames[0].data[0].y][:-1]
    last = np.c_[fig.frames[-1].data[0].x, fig.frames[-1].data[0].y][:-1]
    expect = (first - s0["position"]) @ rot(s0["angle"]) @ rot(s1["angle"]).T + s1["position"]
    assert abs(s1["angle"] - s0["angle"]) > 1.0 and np.allclose(last, expect, atol=1e-9)
    fingers = np.c_[fig.frames[-1].data[1].x, fig.frames[-1].data[1].y]
    assert np.allclose(fingers, [f["point"] for f in s1["fingers"]])


def test_bad_documents_and_outputs_are_refused(docs, tmp_path):
    with pytest.raises(InvalidInputError, match="not a result polydactyl can draw"):
        view("cube", {"hello": 1})
    with pytest.raises(InvalidInputError, match="2D result cannot be drawn on the 3D object"):
        view("cube", docs["triangle"][1])
    with pytest.raises(InvalidInputError, match="malformed"):
        view("regular-polygon:5", {"vertices": [[0, 0]], "midpoints": "x", "area": 1})
    with pytest.raises(InvalidInputError, match="contact"):
        view("cube", {"contacts": [{"normal": [1, 0, 0]}]})
    with pytest.raises(InvalidInputError, match="unsupported format"):
        view("cube", None, html=tmp_path / "page.png")
    with pytest.raises(InvalidInputError, match="cannot view a"):
        view("cube", object())


def test_missing_plotly_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "plotly", None)
    monkeypatch.setitem(sys.modules, "plotly.graph_objects", None)
    with pytest.raises(MissingDependencyError, match=r"polydactyl\[viz\]"):
        view("cube")


def test_page_is_self_contained(tmp_path):
    out = tmp_path / "cube.html"
    view("cube", None, html=out)
    text = out.read_text(encoding="utf-8")
    assert "<script src=\"http" not in text and "cdn.plot.ly" not in text.split("</script>")[-1]
    assert len(text) > 1_000_000  # plotly.js is inlined


def test_pages_can_share_one_plotly_js(tmp_path):
    from polydactyl.viz.web import write_html

    for name in ("a", "b"):
        write_html(view("cube", None), tmp_path / f"{name}.html", plotly_js="beside")
    lib = tmp_path / "plotly.min.js"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.html", "b.html", "plotly.min.js"]
    for name in ("a", "b"):
        text = (tmp_path / f"{name}.html").read_text(encoding="utf-8")
        assert 'src="plotly.min.js"' in text and len(text) < lib.stat().st_size / 10
    with pytest.raises(InvalidInputError, match="plotly_js"):
        write_html(view("cube", None), tmp_path / "c.html", plotly_js="cdn")


def test_cli_view_and_html_options(docs, tmp_path, capsys):
    d = docs["_dir"]
    code, out, err = _run(["view", "box:2,1,0.5", str(d / "grip.json"), "--html", str(tmp_path / "v.html")],
                          capsys)
    assert code == 0 and "wrote" in out and (tmp_path / "v.html").stat().st_size > 1e6
    code, out, err = _run(["view", "cube", str(d / "triangle.json"), "--html", str(tmp_path / "w.html")],
                          capsys)
    assert code == 2 and "cannot be drawn" in err and not (tmp_path / "w.html").exists()
    code, out, err = _run(["view", "cube", "--html", str(tmp_path / "w.png")], capsys)
    assert code == 2 and "unsupported format" in err
    page = tmp_path / "t.html"
    code, out, err = _run(["triangle", "regular-polygon:6", "--html", str(page)], capsys)
    assert code == 0 and f"wrote {page}" in err and page.exists()
    page = tmp_path / "g.html"
    code, out, err = _run(["grip", "box:2,1,0.5", "--json", "--html", str(page)], capsys)
    assert code == 0 and json.loads(out)["force_closure"] and page.exists()  # --json stays clean


def test_every_plot_command_takes_html():
    from polydactyl.cli import cli

    for name, cmd in cli.commands.items():
        opts = {o for p in cmd.params for o in getattr(p, "opts", [])}
        if "--plot" in opts or "--animate" in opts:
            assert "--html" in opts, name


# ---------------------------------------------------------------------------------------------- the browser

def _browser_or_skip():
    required = os.environ.get("POLYDACTYL_REQUIRE_BROWSER") == "1"
    exe = os.environ.get("POLYDACTYL_BROWSER") or shutil.which("chromium") or shutil.which("chromium-browser")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        if required:
            raise
        pytest.skip("Playwright is not installed")
    if exe is None:
        if required:
            pytest.fail("POLYDACTYL_REQUIRE_BROWSER=1 but no chromium on PATH (apt-get install chromium)")
        pytest.skip("no chromium on PATH")
    return sync_playwright, exe


@pytest.fixture(scope="module")
def browser():
    sync_playwright, exe = _browser_or_skip()
    with sync_playwright() as p:
        flags = ["--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader",
                 "--ignore-gpu-blocklist"]
        b = p.chromium.launch(executable_path=exe, args=flags)
        yield b
        b.close()


def _load_page(browser, path, wait_ms=1200):
    page = browser.new_page(viewport={"width": 900, "height": 700})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.route("http*://**", lambda route: (errors.append(f"network request {route.request.url}"),
                                            route.abort()))
    page.goto(path.as_uri())
    page.wait_for_selector(".plotly-graph-div .main-svg", timeout=60_000)
    page.wait_for_timeout(wait_ms)
    return page, errors


def _pixels(page):
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB")).astype(int)


def _object_fraction(img):
    """The share of the plot's middle that is the object's blue-grey (flat 2D fill or shaded 3D mesh)."""
    h, w, _ = img.shape
    mid = img[int(0.25 * h):int(0.75 * h), int(0.15 * w):int(0.6 * w)]
    r, g, b = mid[..., 0], mid[..., 1], mid[..., 2]
    grey_blue = (b >= g) & (g >= r - 2) & (b - r < 60) & (b - r > 4) & (mid.mean(axis=2) < 225) & \
        (mid.mean(axis=2) > 60)
    return float(grey_blue.mean())


PAGES = ["grip", *(pytest.param(n, marks=pytest.mark.slow) for n in [
    "grip2d", "plan", "pairs3d", "pairs_smooth", "concurrent", "regions", "triangle", "groping", "jaws",
    "gait", "poses", "icr"])]


@pytest.mark.parametrize("name", PAGES)
def test_pages_render_in_chromium(browser, docs, tmp_path, name):
    obj, doc = docs[name]
    out = tmp_path / f"{name}.html"
    view(obj, doc, html=out)
    page, errors = _load_page(browser, out)
    try:
        img = _pixels(page)
        assert errors == []
        frac = _object_fraction(img)
        assert frac > 0.02, f"{name}: no object pixels in the middle of the page"
        assert page.locator(".legendtext").count() >= 2  # the legend explains what is drawn
    finally:
        page.close()


def test_a_blank_page_fails_the_pixel_check(browser, tmp_path):
    """The pixel check can fail: the same page without the object has no object pixels."""
    doc = {"contacts": [{"point": [1, 0, 0], "normal": [-1, 0, 0]},
                        {"point": [-1, 0, 0], "normal": [1, 0, 0]}], "mu": 0.0}
    out = tmp_path / "bare.html"
    view(None, doc, html=out)
    page, errors = _load_page(browser, out)
    try:
        assert errors == [] and _object_fraction(_pixels(page)) < 0.01
    finally:
        page.close()


@pytest.mark.slow
def test_animation_plays_in_chromium(browser, docs, tmp_path):
    obj, doc = docs["gait"]
    out = tmp_path / "gait.html"
    view(obj, doc, html=out)
    page, errors = _load_page(browser, out)
    try:
        before = _pixels(page)
        page.get_by_text("play", exact=True).click()
        page.wait_for_timeout(2500)
        after = _pixels(page)
        assert errors == []
        assert np.abs(after - before).sum(axis=2).astype(bool).mean() > 0.005  # the object turned
    finally:
        page.close()


@pytest.mark.slow
def test_demo_pages_open_in_chromium(browser, tmp_path):
    from polydactyl.demo import run_demo

    report = run_demo(tmp_path / "demo", physics=False)
    page, errors = _load_page_plain(browser, tmp_path / "demo" / "index.html")
    try:
        assert errors == [] and page.locator("section").count() == len(report["tour"])
        assert page.locator("img").count() == sum(1 for t in report["tour"] if t["figure"])
    finally:
        page.close()
    pages = [t for t in report["tour"] if t["page"]]
    assert len(pages) >= 10
    lib = tmp_path / "demo" / "plotly.min.js"  # the pages share one plotly.js, so each weighs little
    assert lib.stat().st_size > 1_000_000
    for t in pages:
        text = (tmp_path / "demo" / t["page"]).read_text(encoding="utf-8")
        assert 'src="plotly.min.js"' in text and len(text) < 0.5 * lib.stat().st_size + 4e6, t["name"]
    # in the browser: the pages whose kinds no render test above draws, and one that one does (a few
    # seconds each in software WebGL)
    for t in pages:
        if t["name"] in ("decisions", "passive", "hand", "grip"):
            pg, errs = _load_page(browser, tmp_path / "demo" / t["page"], wait_ms=300)
            pg.close()
            assert errs == [], t["name"]


def _load_page_plain(browser, path):
    page = browser.new_page(viewport={"width": 1100, "height": 900})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(path.as_uri())
    page.wait_for_load_state("load")
    broken = page.evaluate(
        "Array.from(document.images).filter(i => !i.complete || i.naturalWidth === 0).length")
    if broken:
        errors.append(f"{broken} images failed to load")
    return page, errors
