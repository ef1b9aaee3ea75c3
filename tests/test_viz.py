"""The matplotlib figures: one call from Python each, with legends and axis labels, written atomically."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import polydactyl as pd  # noqa: E402
from polydactyl import viz  # noqa: E402
from polydactyl.reactive import min_enclosing_triangle  # noqa: E402
from polydactyl.regions import force_closure_regions  # noqa: E402
from polydactyl.synthesis.antipodal import antipodal_edge_pairs, concurrent_grasp  # noqa: E402


def _legend_labels(fig):
    return [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]


def test_result_figures_from_python(tmp_path):
    rect = pd.load("rectangle:2,1")
    ep = antipodal_edge_pairs(rect, 0.2)
    fig = viz.plot_pairs(rect.vertices, list(ep.points), ["edge-pair"] * len(ep), path=tmp_path / "p.png")
    assert "edge-pair chord" in _legend_labels(fig) and (tmp_path / "p.png").stat().st_size > 1000
    ell = pd.load("ellipse:2,1")
    gs = [concurrent_grasp(ell, a) for a in (1.0, 0.5)]
    fig = viz.plot_concurrent(ell.point(np.linspace(0, ell.period, 100)), gs)
    assert {"normals", "concurrency point"} <= set(_legend_labels(fig))
    t = min_enclosing_triangle(pd.load("regular-polygon:5"))
    fig = viz.plot_triangle(t, path=tmp_path / "t.svg")
    assert "side midpoints (contacts)" in _legend_labels(fig) and fig.axes[0].get_xlabel() == "x"
    res = pd.plan("box:2,1,0.5", 3, 0.5, budget=0.5, top=1)
    fig = viz.plot_plan(pd.load("box:2,1,0.5"), res)
    ax = fig.axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x", "y", "z")
    assert {"finger force", "contacts", "friction cone"} <= set(_legend_labels(fig))
    octa = pd.load("octahedron")
    fig = viz.plot_regions(octa, force_closure_regions(octa, fingers=4, mu=0.2, top=1))
    assert "finger 1: patch" in _legend_labels(fig)


def test_groping_animation(tmp_path):
    obj = pd.load("rectangle:3,1")
    r = pd.grope(obj, rotation=0.3)
    viz.animate_groping(min_enclosing_triangle(obj).hull, r, tmp_path / "g.gif")
    from PIL import Image

    with Image.open(tmp_path / "g.gif") as im:
        assert im.n_frames == len(r.trajectory)


def test_3d_friction_cones_open_outward_at_atan_mu():
    import matplotlib.pyplot as plt

    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    arts = viz.plot_grasp_3d([[1, 0, 0]], [[-1, 0, 0]], mu=0.5, ax=ax)
    rims = [a for a in arts if getattr(a, "get_label", lambda: "")() in ("friction cone", "_nolegend_")
            and hasattr(a, "get_data_3d")]
    assert len(rims) == 12
    for line in rims:
        x, y, z = (np.asarray(c) for c in line.get_data_3d())
        d = np.array([x[1] - x[0], y[1] - y[0], z[1] - z[0]])
        assert d[0] > 0 and np.isclose(d[0] / np.linalg.norm(d), 1 / np.sqrt(1.25))


def test_plot_functions_refuse_bad_shapes():
    with pytest.raises(pd.InvalidInputError, match=r"\(k, 3\)"):
        viz.plot_grasp_3d([[1, 0]], [[-1, 0]])


def test_figures_number_contacts_as_the_text_and_json_do():
    """Figure legends use the 0-based contact numbers of the printed text and the JSON (they were 1-based)."""
    import matplotlib

    matplotlib.use("Agg")
    import polydactyl as pd
    from polydactyl.icr import icr
    from polydactyl.viz.results import plot_icr

    box = pd.load("box:2,1,1")
    res = icr(box, pd.plan(box, 3, 0.5, budget=1, top=1, seed=0).best, mu=0.5)
    fig = plot_icr(box, res)
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    labels = {t.get_text() for lg in legends for t in lg.get_texts()}
    assert {f"contact {r.contact}" for r in res.regions} <= labels, labels
    assert "contact 3" not in labels
