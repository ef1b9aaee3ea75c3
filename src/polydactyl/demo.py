"""The built-in demonstration: a handful of classical grasps, decided, summarised and reported."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .closure import force_closure
from .io import atomic_write_text, write_json

__all__ = ["DEMO_GRASPS", "DemoGrasp", "run_demo"]


@dataclass(frozen=True)
class DemoGrasp:
    """A named grasp with the verdicts the theory predicts."""

    name: str
    description: str
    points: list[list[float]]
    normals: list[list[float]]
    mu: float
    model: str | None = None
    torsion: float = 0.0
    expect_equilibrium: bool = True
    expect_closure: bool = False
    outline: list[list[float]] | None = None


_RECT = [[1, 0.5], [-1, 0.5], [-1, -0.5], [1, -0.5]]
_CIRCLE = [[float(np.cos(a)), float(np.sin(a))] for a in np.linspace(0, 2 * np.pi, 64, endpoint=False)]
_c, _s = float(np.cos(2 * np.pi / 3)), float(np.sin(2 * np.pi / 3))

DEMO_GRASPS: tuple[DemoGrasp, ...] = (
    DemoGrasp(
        "rectangle-midpoints", "2x1 rectangle, frictionless fingers at the four edge midpoints",
        [[1, 0], [0, 0.5], [-1, 0], [0, -0.5]], [[-1, 0], [0, -1], [1, 0], [0, 1]], 0.0,
        expect_equilibrium=True, expect_closure=False, outline=_RECT,
    ),
    DemoGrasp(
        "rectangle-offset-4", "2x1 rectangle, four frictionless fingers offset to resist torque",
        [[1, 0.2], [-1, -0.2], [0.5, 0.5], [-0.5, -0.5]], [[-1, 0], [1, 0], [0, -1], [0, 1]], 0.0,
        expect_equilibrium=True, expect_closure=True, outline=_RECT,
    ),
    DemoGrasp(
        "disc-4-frictionless", "unit disc, four frictionless fingers: no torque can be resisted",
        [[1, 0], [0, 1], [-1, 0], [0, -1]], [[-1, 0], [0, -1], [1, 0], [0, 1]], 0.0,
        expect_equilibrium=True, expect_closure=False, outline=_CIRCLE,
    ),
    DemoGrasp(
        "disc-antipodal-mu0.3", "unit disc, two antipodal fingers with friction 0.3",
        [[1, 0], [-1, 0]], [[-1, 0], [1, 0]], 0.3,
        expect_equilibrium=True, expect_closure=True, outline=_CIRCLE,
    ),
    DemoGrasp(
        "triangle-3-frictionless", "three frictionless fingers can never give planar closure",
        [[1, 0], [_c, _s], [_c, -_s]], [[-1, 0], [-_c, -_s], [-_c, _s]], 0.0,
        expect_equilibrium=True, expect_closure=False, outline=_CIRCLE,
    ),
    DemoGrasp(
        "box-antipodal-hard", "box, two antipodal hard fingers (mu 0.5): torque about the axis escapes",
        [[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5,
        expect_equilibrium=True, expect_closure=False,
    ),
    DemoGrasp(
        "box-antipodal-soft", "box, two antipodal soft fingers (mu 0.5, torsion 0.05)",
        [[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5, model="soft", torsion=0.05,
        expect_equilibrium=True, expect_closure=True,
    ),
    DemoGrasp(
        "sphere-tripod-hard", "unit sphere, three hard fingers 120 degrees apart (mu 0.3)",
        [[1, 0, 0], [_c, _s, 0], [_c, -_s, 0]], [[-1, 0, 0], [-_c, -_s, 0], [-_c, _s, 0]], 0.3,
        expect_equilibrium=True, expect_closure=True,
    ),
)


def _decide(g: DemoGrasp, cone: str) -> Any:
    return force_closure(
        g.points, g.normals, g.mu, cone=cone, model=g.model,  # type: ignore[arg-type]
        torsion=g.torsion,
    )


def run_demo(out_dir: str | os.PathLike[str] | None = "polydactyl-demo", *,
             figure: bool = True, pages: bool = True, physics: bool = True) -> dict[str, Any]:
    """Tour the package: one result per capability, each certified, with its figure and its 3D page.

    The tour: the classical decisions (with certificates), a Mishra-Schwartz-Sharir grip, a minimal
    ``D + 1``-finger grip, an epsilon-optimal plan, Ponce et al.'s independent regions, antipodal pairs,
    concurrent-normal grasps, a finger gait, the minimal enclosing triangle and the groping hand, passive
    force closure of a compliant grasp, (with the ``physics`` extra) MuJoCo verification of the grip, and
    (with the ``hands`` extra) the Inspire hand's grasp of a box, replayed with the hand in MuJoCo.

    Parameters
    ----------
    out_dir : path-like or None
        Where ``index.html`` (linking everything), ``report.json``, ``report.md``, the figures (PNG) and the
        pages (HTML, with the ``viz`` extra) go; None writes nothing.
    figure : bool
        Draw the figures.
    pages : bool
        Write the interactive pages (skipped, and said so, without plotly).
    physics : bool
        Verify the grip in MuJoCo when it is installed.

    Returns
    -------
    dict
        ``{"grasps": [...], "grips": [...], "tour": [...], "all_as_expected": bool, "files": [...]}``; each
        tour step has ``name``, ``title``, ``summary``, ``as_expected``, ``seconds``, ``figure`` and ``page``.
    """
    import time

    out = Path(out_dir) if out_dir is not None else None
    if out is not None:
        from ._output import check_output_dir

        check_output_dir(out, "out_dir")
        out.mkdir(exist_ok=True)
    figure = figure and out is not None
    pages = pages and out is not None and _have("plotly")
    t_start = time.perf_counter()
    rows = [_decision_row(g) for g in DEMO_GRASPS]
    tour: list[dict[str, Any]] = []
    grips: list[dict[str, Any]] = []
    ctx = _Tour(out, figure, pages, physics and _have("mujoco"))
    for step in _STEPS:
        t0 = time.perf_counter()
        entry = step(ctx, rows, grips)
        entry["seconds"] = time.perf_counter() - t0
        tour.append(entry)
    report: dict[str, Any] = {
        "grasps": rows,
        "grips": grips,
        "tour": tour,
        "all_as_expected": all(r["as_expected"] for r in rows) and all(t["as_expected"] for t in tour),
        "pages": "written" if pages else ("not written: pip install 'polydactyl[viz]'" if out is not None
                                          and not _have("plotly") else "not written"),
        "seconds": time.perf_counter() - t_start,
        "files": [],
    }
    if out is not None:
        write_json(out / "report.json", report)
        atomic_write_text(out / "report.md", _markdown(rows, tour))
        atomic_write_text(out / "index.html", _index_html(report))
        report["files"] = [str(out / "index.html"), str(out / "report.json"), str(out / "report.md"),
                           *ctx.files]
    return report


def _decision_row(g: DemoGrasp) -> dict[str, Any]:
    r = _decide(g, "exact")
    rp = _decide(g, "pyramid:8")
    return {
        "name": g.name,
        "description": g.description,
        "dimension": len(g.points[0]),
        "fingers": len(g.points),
        "mu": g.mu,
        "model": r.model,
        "equilibrium": bool(r.equilibrium),
        "force_closure": bool(r.closure),
        "margin": float(r.margin),
        "boundary": bool(r.boundary),
        "rank": int(r.rank),
        "pyramid8_force_closure": bool(rp.closure),
        "expected_closure": g.expect_closure,
        "as_expected": bool(r.closure) == g.expect_closure and bool(r.equilibrium) == g.expect_equilibrium,
        "certificate": r.to_dict()["certificate"],
        "forces": np.asarray(r.forces).tolist(),
    }


class _Tour:
    """Where a step's figure and page go (and which of them are written)."""

    def __init__(self, out: Path | None, figure: bool, pages: bool, physics: bool) -> None:
        self.out, self.figure, self.pages, self.physics = out, figure, pages, physics
        self.files: list[str] = []
        self.grip: tuple[Any, Any, dict[str, Any]] | None = None  # object, grip, its row (for physics)

    def save(self, name: str, draw: Any) -> str | None:
        """Draw a figure with ``draw(path)``; return its file name."""
        if not self.figure or self.out is None:
            return None
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        path = self.out / f"{name}.png"
        fig = draw(path)
        if fig is not None:
            plt.close(fig)
        self.files.append(str(path))
        return path.name

    def page(self, name: str, obj: Any, result: Any, title: str | None = None) -> str | None:
        """Write the interactive page of ``result`` on ``obj``; return its file name."""
        if not self.pages or self.out is None:
            return None
        from .viz.web import view, write_html

        path = self.out / f"{name}.html"
        # the pages share one plotly.min.js in the folder (a page inlining it weighs 4.8 MB)
        write_html(view(obj, result, title=title), path, plotly_js="beside")
        self.files.append(str(path))
        return path.name


def _step(name: str, title: str, summary: str, ok: bool, fig: str | None, page: str | None,
          **extra: Any) -> dict[str, Any]:
    return {"name": name, "title": title, "summary": summary, "as_expected": bool(ok), "figure": fig,
            "page": page, **extra}


def _tour_decisions(ctx: _Tour, rows: list[dict[str, Any]], grips: list[dict[str, Any]]) -> dict[str, Any]:
    fig = ctx.save("decisions", lambda p: _figure(p))
    g = next(x for x in DEMO_GRASPS if x.name == "sphere-tripod-hard")
    r = _decide(g, "exact")
    doc = {"dimension": 3, "mu": g.mu, "force_closure": bool(r.closure), "margin": float(r.margin),
           "contacts": [{"point": p, "normal": n, "force": f} for p, n, f in
                        zip(g.points, g.normals, np.asarray(r.forces).tolist(), strict=True)]}
    page = ctx.page("decisions", "sphere", doc, title="unit sphere, three hard fingers (mu 0.3): force "
                    f"closure {bool(r.closure)}, margin {float(r.margin):.3g}; arrows: the certificate")
    ok = all(x["as_expected"] for x in rows)
    n_ok = sum(x["as_expected"] for x in rows)
    return _step("decisions", "Equilibrium and force closure, with certificates",
                 f"{n_ok} of {len(rows)} classical grasps decided as the theory predicts (exact cones and "
                 "8-sided pyramids; margins and certificates in report.json)", ok, fig, page)


def _grip_row(o: Any, spec: str, kind: str, budget: float) -> tuple[Any, dict[str, Any]]:
    from .fingers import FingerSize
    from .synthesis import grip

    size = FingerSize.auto(o)  # the command line's default finger size
    gr = grip(o, kind, budget=budget, finger_radius=size.radius,  # type: ignore[arg-type]
              clearance=size.clearance)
    row: dict[str, Any] = {"object": spec, "kind": kind, "fingers": gr.fingers, "force_closure": gr.closure,
                           "margin": gr.margin, "seconds": gr.seconds, **size.to_dict(),
                           "nearest_sharp_edge": float(np.min(gr._edge_distances()))}
    return gr, row


def _tour_grip(ctx: _Tour, rows: list[dict[str, Any]], grips: list[dict[str, Any]]) -> dict[str, Any]:
    from .objects import load
    from .viz import plot_grip

    spec = "box:0.1,0.06,0.04"
    o = load(spec)
    gr, row = _grip_row(o, spec, "closure", 5.0)
    ok = gr.closure and gr.fingers <= 12
    grips.append(row)
    ctx.grip = (o, gr, row)
    fig = ctx.save("grip", lambda p: _fig_of(plot_grip(gr, gr.solid, p)))
    page = ctx.page("grip", o, gr)
    return _step("grip", "Mishra-Schwartz-Sharir grip (at most 2D fingers, linear time)",
                 f"{gr.fingers} frictionless fingers on a 10 x 6 x 4 cm box, force closure {gr.closure}, "
                 f"margin {gr.margin:.3g}, fingers of radius {gr.size.radius * 1000:.1f} mm kept off the "
                 "edges", ok, fig, page)


def _tour_physics(ctx: _Tour, rows: list[dict[str, Any]], grips: list[dict[str, Any]]) -> dict[str, Any]:
    title = "Physics verification (MuJoCo)"
    if not ctx.physics or ctx.grip is None:
        return _step("physics", title, "skipped: pip install 'polydactyl[physics]' to check the grip in "
                     "MuJoCo", True, None, None, skipped=True)
    from .physics import verify
    from .viz import plot_verification

    o, gr, row = ctx.grip
    v = verify(o, gr)
    counts = v.counts()
    row["physics"] = {"holds": v.holds, **counts, "seconds": v.seconds}
    fig = ctx.save("physics", lambda p: _saved(_fig_of(plot_verification(v, title=(
        "the 12-finger box grip in MuJoCo: displacement under test loads"))), p))
    return _step("physics", title,
                 f"the 12-finger grip under {sum(counts.values())} test loads: {counts['held']} "
                 f"held, {counts['soft']} soft, {counts['escaped']} escaped; verdict "
                 f"{'holds' if v.holds else 'FAILS'}", bool(v.holds), fig, None)


def _tour_minimal(ctx: _Tour, rows: list[dict[str, Any]], grips: list[dict[str, Any]]) -> dict[str, Any]:
    from .objects import load
    from .viz import plot_grip

    spec = "rectangle:2,1"
    o = load(spec)
    gr, row = _grip_row(o, spec, "minimal", 5.0)
    grips.append(row)
    fig = ctx.save("minimal-grip", lambda p: _fig_of(plot_grip(gr, gr.solid, p)))
    page = ctx.page("minimal-grip", o, gr)
    return _step("minimal-grip", "Minimal grip (D + 1 frictionless fingers)",
                 f"{gr.fingers} fingers on a 2 x 1 rectangle, force closure {gr.closure}, margin "
                 f"{gr.margin:.3g}",
                 gr.closure and gr.fingers == 4, fig, page)


def _tour_plan(ctx: _Tour, rows: list[dict[str, Any]], grips: list[dict[str, Any]]) -> dict[str, Any]:
    from .objects import load
    from .synthesis import plan
    from .viz.results import plot_plan

    o = load("box:2,1,0.5")
    res = plan(o, 3, 0.5, top=3, budget=1.0, seed=0)
    best = res.best
    fig = ctx.save("plan", lambda p: plot_plan(o, res, path=p))
    page = ctx.page("plan", o, res)
    return _step("plan", "Epsilon-optimal frictional grasps (Ferrari-Canny)",
                 f"best of {res.evaluated} three-finger grasps on a 2 x 1 x 0.5 box at mu 0.5: epsilon "
                 f"{best.epsilon:.3g}, certified force closure", bool(best.certificate.closure), fig, page)


def _tour_regions(ctx: _Tour, rows: list[dict[str, Any]], grips: list[dict[str, Any]]) -> dict[str, Any]:
    from .objects import load
    from .regions import force_closure_regions
    from .viz.results import plot_regions

    o = load("octahedron")
    res = force_closure_regions(o, fingers=4, mu=0.2, top=2)
    fig = ctx.save("regions", lambda p: plot_regions(o, res, path=p))
    page = ctx.page("regions", o, res)
    side = res.results[0].min_side if res.results else 0.0
    return _step("regions", "Independent contact regions (Ponce et al. 1993)",
                 f"{len(res.results)} four-finger region sets on the octahedron at mu 0.2 (smallest box side "
                 f"{side:.3g}): any one contact in each patch is force closure",
                 bool(res.results) and res.stats.get("failed_check", 0) == 0, fig, page)


def _tour_icr(ctx: _Tour, rows: list[dict[str, Any]], grips: list[dict[str, Any]]) -> dict[str, Any]:
    from .closure import force_closure
    from .icr import icr
    from .objects import load
    from .synthesis import plan
    from .viz.results import plot_icr

    o = load("box:2,1,1")
    g = plan(o, 4, 0.5, top=1, budget=1.0, seed=0).best
    res = icr(o, g, mu=0.5)
    P, N = res.sample(2000)
    sampled = bool(force_closure(P, N, 0.5, cone="pyramid:8").closure.all())
    fig = ctx.save("icr", lambda p: plot_icr(o, res, path=p, title="box 2 x 1 x 1: independent contact "
                                             f"regions, {100 * res.fraction:.2g}% of the surface"))
    page = ctx.page("icr", o, res)
    return _step("icr", "Independent contact regions around any grasp (certified)",
                 "four regions around the planner's best grasp on a 2 x 1 x 1 box at mu 0.5, where Ponce et "
                 f"al.'s conditions find none: {100 * res.fraction:.2g}% of the surface, every grasp keeping "
                 f"epsilon >= {res.worst_case_epsilon:.3g}; 2,000 sampled grasps all force closure", sampled,
                 fig, page)


def _tour_antipodal(ctx: _Tour, rows: list[dict[str, Any]], grips: list[dict[str, Any]]) -> dict[str, Any]:
    from .objects import load
    from .synthesis.antipodal import surface_double_normals
    from .viz.plot3d import plot_contact_groups_3d

    o = load("ellipsoid:3,2,1")
    pairs = surface_double_normals(o)
    m = o.to_mesh()
    doc = {"object": "ellipsoid:3,2,1", "mu": 0.1, "pairs": [p.to_dict() for p in pairs]}
    fig = ctx.save("antipodal", lambda p: plot_contact_groups_3d(
        m.vertices, m.faces, [q.points for q in pairs], p,
        labels=[f"{q.kind}, distance {q.distance:.3g}" for q in pairs],
        title="ellipsoid 3, 2, 1: double normals"))
    page = ctx.page("antipodal", o, doc)
    dist = sorted(round(2 * q.distance) / 2 for q in pairs)
    return _step("antipodal", "Antipodal pairs (double normals of a smooth surface)",
                 f"{len(pairs)} double normals of the 3 x 2 x 1 ellipsoid: its axes, lengths "
                 f"{', '.join(f'{x:g}' for x in dist)}", len(pairs) == 3 and dist == [2.0, 4.0, 6.0], fig,
                 page)


def _tour_concurrent(ctx: _Tour, rows: list[dict[str, Any]], grips: list[dict[str, Any]]) -> dict[str, Any]:
    from .objects import load
    from .synthesis.antipodal import concurrent_grasp
    from .viz.results import plot_concurrent

    o = load("superellipse:2,1,4")
    gs = [concurrent_grasp(o, a, mu=0.01) for a in (1.0, 0.5)]
    outline = o.point(np.linspace(0, o.period, 400, endpoint=False))
    fig = ctx.save("concurrent", lambda p: plot_concurrent(outline, gs, path=p,
                                                          title="superellipse: concurrent-normal triples"))
    page = ctx.page("concurrent", o, [g.to_dict() for g in gs])
    return _step("concurrent", "Concurrent-normal three-finger grasps",
                 f"{len(gs)} triples on a superellipse whose normals meet inside their triangle; force "
                 f"closure at mu 0.01: {all(g.closure for g in gs)}", all(g.inside and g.closure for g in gs),
                 fig, page)


def _tour_gait(ctx: _Tour, rows: list[dict[str, Any]], grips: list[dict[str, Any]]) -> dict[str, Any]:
    import math

    from .gaits import check, plan_gait
    from .objects import load
    from .viz.gait import plot_gait

    o = load("ellipse:2,1")
    g = plan_gait(o, fingers=3, rotate=math.radians(180), range=math.radians(190), mu=0.3, style="three")
    chk = check(g)
    fig = ctx.save("gait", lambda p: plot_gait(g, path=p))
    page = ctx.page("gait", o, g)
    return _step("gait", "A finger gait (Hong, Lafferriere, Mishra and Tan 1990)",
                 f"three fingers turn an ellipse by 180 degrees in {len(g.states)} states, force closure at "
                 f"every one (checked), needing a range of {math.degrees(g.needed_range):.0f} degrees",
                 chk.ok, fig, page)


def _tour_triangle(ctx: _Tour, rows: list[dict[str, Any]], grips: list[dict[str, Any]]) -> dict[str, Any]:
    from .objects import load
    from .reactive import grope, min_enclosing_triangle
    from .viz.results import plot_triangle

    o = load("rectangle:3,1")
    t = min_enclosing_triangle(o)
    r = grope(o, rotation=0.3)
    fig = ctx.save("groping", lambda p: plot_triangle(t, path=p, title="rectangle 3 x 1: minimal enclosing "
                                                      f"triangle, area {t.area:.4g}"))
    page = ctx.page("groping", o, r, title=f"the groping hand on a 3 x 1 rectangle: {r.final['steps']} steps "
                    f"to area {r.final['area']:.4g} (minimum {t.area:.4g}); press play")
    above = r.final["above_global_minimum"]
    return _step("groping", "Minimal enclosing triangle (Klee, O'Rourke) and the groping hand",
                 f"triangle area {t.area:.4g} with every side's midpoint on the rectangle; the sensing-only "
                 f"hand reaches it in {r.final['steps']} steps ({100 * above:.2g}% above)",
                 t.midpoint_gap < 1e-6 and bool(r.final["converged"]) and above < 1e-3, fig, page)


_PASSIVE_SPEC = {"dimension": 2, "object": "ellipse:2,1", "contacts": [
    {"point": [2, 0], "mu": 0.3, "type": "compliant", "stiffness": [[30, 0], [0, 30]], "preload": [-50, 0]},
    {"point": [-2, 0], "mu": 0.3, "type": "compliant", "stiffness": [[30, 0], [0, 30]], "preload": [50, 0]}]}


def _tour_passive(ctx: _Tour, rows: list[dict[str, Any]], grips: list[dict[str, Any]]) -> dict[str, Any]:
    from .passive import decide, parse_spec, passive_sets
    from .viz import plot_passive_sets

    spec = parse_spec(_PASSIVE_SPEC, "the demo's spec")
    g = spec.grasp
    dec = decide(g)
    sets = passive_sets(g, resolution=24)
    summ = sets.summary()
    outline = spec.object.to_polygon(256).vertices
    fig = ctx.save("passive", lambda p: plot_passive_sets(sets, p, outline=outline))
    contacts = [{"point": p.tolist(), "normal": n.tolist(), "mu": float(m)}
                for p, n, m in zip(g.points, g.normals, g.mu, strict=True)]
    doc = {"contacts": contacts, "force_closure": dec.passive_force_closure}
    page = ctx.page("passive", spec.object, doc, title="two compliant fingers squeezing an ellipse: "
                    f"passive force closure {dec.passive_force_closure}")
    return _step("passive", "Passive force closure of a compliant grasp",
                 f"two springy fingers squeezing an ellipse: stable {dec.stable}, passive force closure "
                 f"{dec.passive_force_closure}; displacement margin {summ['fq_and_p']['config_margin']:.3g}",
                 bool(dec.passive_force_closure), fig, page)


def _tour_hand(ctx: _Tour, rows: list[dict[str, Any]], grips: list[dict[str, Any]]) -> dict[str, Any]:
    title = "A real hand's grasp (the Inspire hand), replayed in MuJoCo"
    if not (_have("mujoco") and _have("robosuite") and _have("coacd")):
        return _step("hand", title, "skipped: pip install 'polydactyl[hands]' to grasp with a kinematic hand",
                     True, None, None, skipped=True)
    from .hands import hand_grasps
    from .objects import load
    from .physics import verify_hand
    from .viz.hands import plot_hand_grasp

    spec = "box:0.06,0.05,0.04"
    o = load(spec)
    res = hand_grasps(o, "inspire", top=1, contact_sets=4)
    if not len(res):
        return _step("hand", title, "the Inspire hand found no grasp on the 6 x 5 x 4 cm box", False, None,
                     None)
    g = res[0]
    v = verify_hand(o, res) if ctx.physics else None
    fig = ctx.save("hand", lambda p: plot_hand_grasp(o, res, p))
    page = ctx.page("hand", o, {**res.to_dict(), "object": spec},
                    title="the Inspire hand on a 6 x 5 x 4 cm box: palm pose and joints from IK")
    held = "" if v is None else (f"; in MuJoCo (the hand's servos, a 100 g box, its weight along six axes) "
                                 f"it {'holds' if v.holds else 'FAILS'}")
    return _step("hand", title,
                 f"{len(g.fingers)} fingertips of the Inspire hand on a 6 x 5 x 4 cm box, force closure "
                 f"{g.force_closure}, epsilon {g.epsilon:.3g}, penetration {g.penetration * 1000:.2g} mm"
                 f"{held}", bool(g.force_closure) and (v is None or bool(v.holds)), fig, page)


_STEPS = [_tour_decisions, _tour_grip, _tour_physics, _tour_minimal, _tour_plan, _tour_regions, _tour_icr,
          _tour_antipodal, _tour_concurrent, _tour_gait, _tour_triangle, _tour_passive, _tour_hand]


def _saved(fig: Any, path: Path) -> Any:
    from ._output import save_figure

    if fig is not None:
        fig.tight_layout()
        save_figure(fig, path, close=False)
    return fig


def _fig_of(artists: Any) -> Any:
    """The figure of a list of artists (or None)."""
    for a in artists or []:
        fig = getattr(a, "figure", None)
        if fig is not None:
            return fig
    return None


def _have(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


def _index_html(report: dict[str, Any]) -> str:
    """The demo's front page: every capability with its summary, verdict, figure and interactive page."""
    import html

    cards = []
    for t in report["tour"]:
        img = f'<img src="{t["figure"]}" alt="{html.escape(t["title"])}">' if t["figure"] else ""
        if t["page"]:
            img = f'<a href="{t["page"]}">{img or "open"}</a>'
            link = f'<a href="{t["page"]}">interactive page</a>'
        elif report["pages"] == "written":
            link = "no interactive page"
        else:
            link = "interactive page: pip install 'polydactyl[viz]'"
        mark = "as the theory predicts" if t["as_expected"] else "NOT as predicted: please report"
        cards.append(f'<section><h2>{html.escape(t["title"])}</h2>{img}<p>{html.escape(t["summary"])}</p>'
                     f'<p class="meta">{mark} &middot; {t["seconds"]:.2f} s &middot; {link}</p></section>')
    verdict = "every result as the theory predicts" if report["all_as_expected"] else "SOME RESULTS DIFFER"
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>polydactyl demo</title>
<style>
body {{ font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1100px; color: #222; }}
main {{ display: grid; grid-template-columns: repeat(auto-fill, minmax(320px, 1fr)); gap: 1.2em; }}
section {{ border: 1px solid #ddd; border-radius: 8px; padding: 0.8em; }}
h2 {{ font-size: 1.05em; margin: 0 0 0.5em; }} img {{ width: 100%; }}
.meta {{ color: #666; font-size: 0.85em; }}
</style></head><body>
<h1>polydactyl demo</h1>
<p>One result per capability, each certified ({verdict}; {report["seconds"]:.1f} s in all). Figures are
PNG; the interactive pages turn, zoom and play in the browser without a network. Numbers: report.json and
report.md.</p>
<main>
{chr(10).join(cards)}
</main></body></html>
"""


def _markdown(rows: list[dict[str, Any]], tour: list[dict[str, Any]] | None = None) -> str:
    lines = [
        "# polydactyl demo report", "",
        "| grasp | D | fingers | mu | equilibrium | closure | margin | boundary | as expected |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['name']} | {r['dimension']} | {r['fingers']} | {r['mu']} | {r['equilibrium']} | "
            f"{r['force_closure']} | {r['margin']:.4g} | {r['boundary']} | {r['as_expected']} |"
        )
    lines += ["", "Margins are scale-free (N t*, see `polydactyl.force_closure`).", ""]
    if tour:
        lines += ["## The tour", "", "| capability | result | as predicted | seconds | figure | page |",
                  "|---|---|---|---|---|---|"]
        for t in tour:
            lines.append(f"| {t['title']} | {t['summary']} | {t['as_expected']} | {t['seconds']:.2f} | "
                         f"{t['figure'] or ''} | {t['page'] or ''} |")
        lines.append("")
    return "\n".join(lines)


def _figure(path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from .viz import plot_grasp_2d

    planar = [g for g in DEMO_GRASPS if len(g.points[0]) == 2]
    fig, axes = plt.subplots(1, len(planar), figsize=(3.2 * len(planar), 3.4))
    for ax, g in zip(np.atleast_1d(axes), planar, strict=True):
        r = _decide(g, "exact")
        plot_grasp_2d(g.points, g.normals, g.mu, forces=r.forces, outline=g.outline, ax=ax,
                      title=f"{g.name}\nclosure={bool(r.closure)} margin={float(r.margin):.3g}")
        ax.set_xlim(-1.5, 1.5)
        ax.set_ylim(-1.5, 1.5)
    fig.tight_layout()
    from ._output import save_figure

    path.parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, path)
