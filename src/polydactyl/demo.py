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
             figure: bool = True) -> dict[str, Any]:
    """Decide every demo grasp (exact cones and 8-sided pyramids), write a report, return it.

    Parameters
    ----------
    out_dir : path-like or None
        Where ``report.json``, ``report.md`` and ``grasps-2d.png`` go; None writes nothing.
    figure : bool
        Draw the planar grasps.

    Returns
    -------
    dict
        ``{"grasps": [...], "all_as_expected": bool, "files": [...]}``.
    """
    if out_dir is not None:
        from ._output import check_output_dir

        check_output_dir(out_dir, "out_dir")
    rows = []
    for g in DEMO_GRASPS:
        r = _decide(g, "exact")
        rp = _decide(g, "pyramid:8")
        rows.append({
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
            "as_expected": bool(r.closure) == g.expect_closure
            and bool(r.equilibrium) == g.expect_equilibrium,
            "certificate": r.to_dict()["certificate"],
            "forces": np.asarray(r.forces).tolist(),
        })
    grips = []
    from .fingers import FingerSize
    from .objects import load
    from .synthesis import grip

    for spec, kind in (("rectangle:2,1", "minimal"), ("box:0.1,0.06,0.04", "closure"),
                       ("box:0.1,0.06,0.04", "minimal")):
        o = load(spec)
        size = FingerSize.auto(o)  # the command line's default finger size
        gr = grip(o, kind, budget=5, finger_radius=size.radius,  # type: ignore[arg-type]
                  clearance=size.clearance)
        row: dict[str, Any] = {"object": spec, "kind": kind, "fingers": gr.fingers,
                               "force_closure": gr.closure, "margin": gr.margin, "seconds": gr.seconds,
                               **size.to_dict(), "nearest_sharp_edge": float(np.min(gr._edge_distances()))}
        if gr.dimension == 3 and _have_mujoco():
            from .physics import verify

            v = verify(o, gr)
            row["physics"] = {"holds": v.holds, **v.counts(), "seconds": v.seconds}
        grips.append(row)
    report: dict[str, Any] = {
        "grasps": rows,
        "grips": grips,
        "all_as_expected": all(r["as_expected"] for r in rows) and all(x["force_closure"] for x in grips)
        and all(x["physics"]["holds"] for x in grips if "physics" in x),
        "files": [],
    }
    if out_dir is not None:
        out = Path(out_dir)
        write_json(out / "report.json", report)
        atomic_write_text(out / "report.md", _markdown(rows))
        report["files"] = [str(out / "report.json"), str(out / "report.md")]
        if figure:
            png = out / "grasps-2d.png"
            _figure(png)
            report["files"].append(str(png))
    return report


def _have_mujoco() -> bool:
    import importlib.util

    return importlib.util.find_spec("mujoco") is not None


def _markdown(rows: list[dict[str, Any]]) -> str:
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
