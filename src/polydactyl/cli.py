"""The ``polydactyl`` command: parse, load, one API call, write output.

User errors (any :class:`~polydactyl.errors.PolydactylError`, bad options) exit with code 2 and one line on
stderr, no traceback.
"""

from __future__ import annotations

import json
import sys
from typing import Any

import click
import numpy as np

from . import __version__
from .errors import InvalidInputError, PolydactylError

__all__ = ["main"]


class _Output(click.ParamType):
    """An output file or folder, checked when the command line is parsed (before any work is done)."""

    name = "output"

    def __init__(self, kind: str) -> None:
        self.kind = kind

    def convert(self, value: Any, param: Any, ctx: Any) -> str:
        from ._output import ANIMATION_FORMATS, FIGURE_FORMATS, HTML_FORMATS, check_output, check_output_dir
        from .errors import InvalidInputError

        opt = param.opts[0] if param is not None and param.opts else "output"
        try:
            if self.kind == "dir":
                check_output_dir(value, opt)
            else:
                formats = {"figure": FIGURE_FORMATS, "animation": ANIMATION_FORMATS, "html": HTML_FORMATS}
                check_output(value, formats[self.kind], opt)
        except InvalidInputError as exc:
            raise click.UsageError(str(exc), ctx) from None
        return str(value)


class _Real(click.ParamType):
    """A finite real number in a range (click's FloatRange lets NaN and infinity through)."""

    name = "number"

    def __init__(self, lo: float | None = None, hi: float | None = None, *, lo_open: bool = False) -> None:
        self.lo, self.hi, self.lo_open = lo, hi, lo_open

    def convert(self, value: Any, param: Any, ctx: Any) -> float:
        import math

        try:
            x = float(value)
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number", param, ctx)
        if not math.isfinite(x):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        if self.lo is not None and (x <= self.lo if self.lo_open else x < self.lo):
            self.fail(f"{value} must be {'>' if self.lo_open else '>='} {self.lo:g}", param, ctx)
        if self.hi is not None and x > self.hi:
            self.fail(f"{value} must be <= {self.hi:g}", param, ctx)
        return x


_MU = _Real(0.0)
_SECONDS = _Real(0.0, 86400.0, lo_open=True)
_ANGLE = _Real(-1e6, 1e6)
_COUNT = click.IntRange(1, 10**6)
_FIGURE = _Output("figure")
_ANIMATION = _Output("animation")
_FOLDER = _Output("dir")
_HTML = _Output("html")


def _html_option(f: Any) -> Any:
    """``--html FILE``: the result as an interactive page (every command with ``--plot`` has it)."""
    return click.option("--html", "html_path", default=None, metavar="FILE.html", type=_HTML,
                        help="Write an interactive 3D/2D page of the result (self-contained HTML; the viz "
                        "extra).")(f)


def _write_view(obj: Any, doc: Any, path: str | None) -> None:
    """Write the page of ``doc`` on ``obj`` to ``path`` (nothing when ``path`` is None)."""
    if path is None:
        return
    from .viz.web import view

    view(obj, doc, html=path)
    click.echo(f"wrote {path}", err=True)


_UNITS_HELP = ("The unit of the object's coordinates (a mesh file's or a spec's numbers): converted to "
               "metres. A URDF is in metres already. [default: undeclared, the file's own numbers]")


def _object_options(f: Any) -> Any:
    """The options of every command that takes an OBJECT: --repair, --body, --clean, --units, --scale."""

    def keep(ctx: Any, param: Any, value: Any) -> Any:
        ctx.meta.setdefault("object_options", {})[param.name] = value
        return value

    f = click.option("--scale", type=_Real(0.0, 1e12, lo_open=True), default=None, expose_value=False,
                     callback=keep, metavar="S",
                     help="Multiply the object's coordinates by S (after --units).")(f)
    f = click.option("--units", type=click.Choice(["m", "cm", "mm", "in"]), default=None, expose_value=False,
                     callback=keep, help=_UNITS_HELP)(f)
    f = click.option("--clean", is_flag=True, expose_value=False, callback=keep,
                     help="Polygons: drop repeated and collinear vertices.")(f)
    f = click.option("--body", default=None, expose_value=False, callback=keep, metavar="INDEX|largest|union",
                     help="Meshes with several bodies: which one (default: their union if all are valid).")(f)
    f = click.option("--repair", is_flag=True, expose_value=False, callback=keep,
                     help="Meshes: repair (merge vertices, fill holes, fix winding).")(f)
    return f


def _load(spec: str) -> Any:
    """Load OBJECT with the command's object options."""
    from .objects import load

    ctx = click.get_current_context(silent=True)
    opts = dict(ctx.meta.get("object_options", {})) if ctx is not None else {}
    body = opts.get("body")
    body_arg: int | str | None = None
    if body is not None:
        body_arg = body if body in ("largest", "union") else _int_option("--body", body)
    o = load(spec, repair=bool(opts.get("repair")), body=body_arg, clean=bool(opts.get("clean")),
             units=opts.get("units"), scale=opts.get("scale"))
    if ctx is not None:
        ctx.meta["loaded"] = o
    return o


def _echo_json(obj: Any) -> None:
    """Print one JSON document; a document about a loaded object records its units and scale."""
    from .io import dumps

    ctx = click.get_current_context(silent=True)
    o = None if ctx is None else ctx.meta.get("loaded")
    if isinstance(obj, dict) and o is not None:
        obj = {**obj, "units": obj.get("units", getattr(o, "units", None) or "undeclared"),
               "scale": obj.get("scale", float(getattr(o, "scale", 1.0)))}
    click.echo(dumps(obj))


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="polydactyl")
@click.option("--debug", is_flag=True, expose_value=False, is_eager=True,
              help="Show the full traceback of an unexpected error (for bug reports).")
def cli() -> None:
    """Decide, measure and synthesise multi-finger grasps (certified equilibrium and force closure)."""


@cli.command()
def shapes() -> None:
    """List the built-in shapes and their spec strings."""
    from .objects import SHAPES

    for sh in SHAPES.values():
        click.echo(f"{sh.usage:38s} {sh.dimension}D {sh.kind:8s} {sh.summary}")


@cli.command()
@click.argument("obj", metavar="OBJECT")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
@click.option("--repair", is_flag=True, help="Meshes: repair (merge vertices, fill holes, fix winding).")
@click.option("--body", default=None, help="Meshes with several bodies: an index, 'largest' or 'union'. "
              "Without it their union is taken when every body is valid, else they are described body by "
              "body.")
@click.option("--clean", is_flag=True, help="Polygons: drop repeated and collinear vertices.")
@click.option("--units", type=click.Choice(["m", "cm", "mm", "in"]), default=None, help=_UNITS_HELP)
@click.option("--scale", type=_Real(0.0, 1e12, lo_open=True), default=None, metavar="S",
              help="Multiply the object's coordinates by S (after --units).")
def info(obj: str, as_json: bool, repair: bool, body: str | None, clean: bool, units: str | None,
         scale: float | None) -> None:
    """Describe OBJECT (a spec string such as box:2,1,0.5, or a file)."""
    from .objects import MultiBodyError, load

    body_arg: int | str | None = None
    if body is not None:
        body_arg = body if body in ("largest", "union") else _int_option("--body", body)
    try:
        out = load(obj, repair=repair, body=body_arg, clean=clean, units=units, scale=scale).info()
    except MultiBodyError:
        if body_arg is not None:
            raise
        from .objects.mesh import mesh_bodies

        bodies: list[dict[str, Any]] = []
        for i, m in enumerate(mesh_bodies(obj, repair=repair)):
            if isinstance(m, PolydactylError):
                bodies.append({"body": i, "valid": False, "error": str(m)})
            else:
                bodies.append({"body": i, "valid": True} | m.info(facets=False))
        out = {"object": obj, "dimension": 3, "kind": "mesh", "bodies": len(bodies),
               "valid_bodies": sum(bool(b["valid"]) for b in bodies), "body_info": bodies,
               "note": "several separate bodies; pick one with --body INDEX or --body largest"}
    none_valid = out.get("valid_bodies") == 0
    if as_json:
        _echo_json(out)
    else:
        _print_info(out)
    if none_valid:
        from .errors import DegenerateGeometryError

        raise DegenerateGeometryError(f"{obj}: none of its {out['bodies']} bodies is a valid solid (see "
                                      "above; --repair may fix open or mis-oriented ones)")


@cli.command("view")
@click.argument("obj", metavar="OBJECT")
@click.argument("result", metavar="[RESULT.json]", required=False)
@_object_options
@click.option("--html", "html_path", required=True, metavar="FILE.html", type=_HTML,
              help="The page to write (self-contained HTML; needs the viz extra).")
@click.option("--title", default=None, help="The page's title (default: the object and the result).")
@click.option("--object", "object_key", default=None, metavar="KEY",
              help="OBJECT is a dataset folder: the object whose grasp to draw (its key, a unique prefix of "
                   "it, or its file's name; default: the only one).")
@click.option("--task", default=None, metavar="TASK",
              help="Dataset: the grasp's task, e.g. grip:closure or plan:3 (default: the object's first).")
@click.option("--rank", default=0, show_default=True, type=int, help="Dataset: the grasp's rank in its task.")
def view_cmd(obj: str, result: str | None, html_path: str, title: str | None, object_key: str | None,
             task: str | None, rank: int) -> None:
    """Write an interactive page of OBJECT and a result on it.

    RESULT.json is a grasp document or the --json output of grip, plan, antipodal, concurrent, regions,
    triangle, grope, gait or poses. Meshes and surfaces turn in 3D; gaits and groping play as animations.
    OBJECT may also be a dataset folder: --object, --task and --rank pick one stored grasp, drawn on its
    object as it was labelled (same file, units and scale).
    """
    from pathlib import Path

    from .io import read_grasp_dicts, read_json
    from .viz.web import view

    if Path(obj).is_dir() and (Path(obj) / "objects").is_dir():
        from .dataset import dataset_grasp

        ctx = click.get_current_context()
        given = [k for k, v in ctx.meta.get("object_options", {}).items() if v not in (None, False)]
        if result is not None or given:
            what = "a RESULT file" if result is not None else "--" + given[0]
            raise PolydactylError(f"{obj} is a dataset: it records its objects and their loading options, "
                                  f"so {what} does not apply; pick a grasp with --object, --task, --rank")
        o, row_doc, row = dataset_grasp(obj, object_key, task, rank)
        name = Path(str(row["path"])).name
        view(o, row_doc, html=html_path, title=title or f"{name}: {row_doc['task']}, rank {rank}")
        click.echo(f"wrote {html_path} ({name}, {row_doc['task']}, rank {rank})")
        return
    if object_key is not None or task is not None or rank != 0:
        raise PolydactylError("--object, --task and --rank pick a grasp of a dataset; OBJECT is not a "
                              "dataset folder (one with objects/ and grasps/)")
    doc: Any = None
    if result is not None and result.lower().endswith((".jsonl", ".ndjson")):
        doc = read_grasp_dicts(result)  # a list of grasp documents: view draws them as grasps
    elif result is not None:
        doc = read_json(result, "a grasp document or a command's --json output")
    view(_load(obj), doc, html=html_path, title=title)
    click.echo(f"wrote {html_path}")


def _print_info(out: dict[str, Any]) -> None:
    for k, v in out.items():
        if k == "body_info":
            for d in v:
                click.echo(f"  body {d.get('body')}: " + ", ".join(
                    f"{kk}={_short(vv)}" for kk, vv in d.items() if kk not in ("object", "body")))
            continue
        click.echo(f"{k:15s} {_short(v)}")


def _short_name(obj: str, width: int = 40) -> str:
    from ._output import short_name

    return short_name(obj, width)


def _int_option(name: str, value: str) -> int:
    try:
        return int(value)
    except ValueError:
        raise PolydactylError(f"{name} must be an integer or 'largest', got {value!r}") from None


def _short(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list) and v and all(isinstance(x, float) for x in v):
        return "[" + ", ".join(f"{x:.6g}" for x in v) + "]"
    return str(v)


def _on_object(o: Any, doc: Any, target: str, grasp: str) -> Any:
    """Check a grasp document against its object; refuse naming the first contacts that are off.

    Contacts must be on the surface and their normals inward there (filled in where the document omits
    them): :func:`polydactyl.objects.surface_check.require_on_object`, the check every reader shares.
    """
    import dataclasses

    from .objects.surface_check import require_on_object

    normals = require_on_object(o, doc.points, doc.normals, source=grasp, target=target)
    return dataclasses.replace(doc, normals=normals)


@cli.command()
@click.argument("target", metavar="GRASP.json | OBJECT")
@_object_options
@click.option("--grasp", "grasp_path", default=None, metavar="FILE.json",
              help="The grasp document, when the first argument is the OBJECT it grasps (its centroid and "
              "largest radius become the torque reference and scale).")
@click.option("--mu", type=_MU, default=None, help="Friction coefficient for every contact "
              "(overrides the document).")
@click.option("--cone", default=None, help="exact | pyramid:M | pyramid:M:circumscribed "
              "(default: the document's, else exact).")
@click.option("--method", default="auto", type=click.Choice(["auto", "simplex", "highs", "socp"]),
              help="Solver (default: simplex for linear cones, socp for exact 3D cones).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
def analyze(target: str, grasp_path: str | None, mu: float | None, cone: str | None, method: str,
            as_json: bool) -> None:
    """Decide equilibrium and force closure of a grasp, with margins and certificates.

    Either `analyze GRASP.json` or `analyze OBJECT --grasp GRASP.json`.
    """
    import dataclasses

    from .analysis import analyze_grasp

    if grasp_path is None:
        grasp = target
        doc = _one_grasp(grasp)
    else:
        grasp = grasp_path
        doc = _one_grasp(grasp, normals_optional=True)
        o = _load(target)
        doc = _on_object(o, doc, target, grasp)
        doc = dataclasses.replace(
            doc, object=target,
            torque_reference=doc.torque_reference if doc.torque_reference is not None else o.centroid,
            torque_scale=doc.torque_scale if doc.torque_scale is not None else o.largest_radius,
        )
    out = analyze_grasp(doc, mu=mu, cone=cone, method=method)
    if as_json:
        _echo_json(out)
        return
    click.echo(f"grasp        {grasp} ({out['dimension']}D, {len(out['contacts'])} contacts, "
               f"{out['model']}, mu={out['mu']}, cone={out['cone']})")
    click.echo(f"equilibrium  {out['equilibrium']}   (margin {_fmt(out['equilibrium_margin'])})")
    bnd = "  [boundary: within tolerance of the closure boundary]" if out["boundary"] else ""
    click.echo(f"closure      {out['force_closure']}   (margin {_fmt(out['margin'])}, "
               f"rank {out['rank']}){bnd}")
    cert = out["certificate"]
    if cert["kind"] == "positive_combination":
        click.echo("certificate  strictly positive combination of the primitive wrenches "
                   f"(min weight {min(cert['alpha']):.3g})")
    else:
        w = ", ".join(f"{x:.4g}" for x in cert["wrench"])
        click.echo(f"certificate  unresisted external wrench c = ({w})")
    click.echo(f"torque ref   {out['torque_reference']}  scale {out['torque_scale']:.6g}")
    for i, c in enumerate(out["contacts"]):
        f = c["force"]
        fs = f"{f:.4g}" if isinstance(f, float) else "(" + ", ".join(f"{x:.4g}" for x in f) + ")"
        click.echo(f"  contact {i}: point {c['point']} force target {fs}")


def _finger_options(f: Any) -> Any:
    """``--finger-radius``, ``--clearance`` and ``--point-fingers`` (see :mod:`polydactyl.fingers`)."""
    f = click.option("--point-fingers", is_flag=True,
                     help="Ideal point fingers (radius and clearance 0: the papers' grasps, edge contacts "
                          "allowed).")(f)
    f = click.option("--clearance", type=float, default=None, metavar="D",
                     help="Keep contacts D from the object's sharp edges [default: the finger radius].")(f)
    f = click.option("--finger-radius", type=float, default=None, metavar="R",
                     help="Fingertip radius: contacts at least 2R apart [default: 4% of the object's "
                          "largest radius].")(f)
    return f


def _finger_size(o: Any, radius: float | None, clearance: float | None, point: bool) -> Any:
    from .fingers import FingerSize

    if point:
        if radius is not None or clearance is not None:
            raise click.UsageError("--point-fingers takes no --finger-radius or --clearance")
        return FingerSize()
    return FingerSize.auto(o, radius=radius, clearance=clearance)


def _fmt(x: float | None) -> str:
    return "-inf (0 is not in the affine hull)" if x is None else f"{x:.6g}"


@cli.command("grip")
@click.argument("obj", metavar="OBJECT")
@_object_options
@click.option("--equilibrium", "k_eq", is_flag=True, help="At most D+1 fingers in equilibrium.")
@click.option("--closure", "k_cl", is_flag=True, help="At most 2D fingers in force closure (default).")
@click.option("--minimal", "k_min", is_flag=True, help="D+1 fingers in force closure, best margin.")
@click.option("--evaluations", type=_COUNT, default=300, show_default=True,
              help="Face tuples the minimal search may try (deterministic).")
@click.option("--budget", type=_SECONDS, default=None,
              help="A cap in seconds on the minimal search (the result then depends on the machine's load).")
@click.option("--json", "as_json", is_flag=True, help="Print the grasp JSON document on stdout.")
@click.option("--plot", "plot_path", default=None, metavar="FILE", type=_FIGURE,
              help="Draw the grip (PNG, SVG, PDF).")
@_html_option
@_finger_options
def grip_cmd(obj: str, k_eq: bool, k_cl: bool, k_min: bool, evaluations: int, budget: float | None,
             as_json: bool,
             plot_path: str | None, html_path: str | None, finger_radius: float | None,
             clearance: float | None, point_fingers: bool) -> None:
    """Synthesise a frictionless grip on OBJECT (Mishra-Schwartz-Sharir; minimal D+1-finger grips).

    By default the fingers have a size (4% of the object's largest radius) and keep that far from sharp
    edges; --point-fingers gives the papers' point-finger grips.
    """
    from .synthesis import grip

    kinds = [k for k, on in (("equilibrium", k_eq), ("closure", k_cl), ("minimal", k_min)) if on]
    if len(kinds) > 1:
        raise click.UsageError(f"--{' and --'.join(kinds)} exclude each other: pick one kind of grip")
    kind = kinds[0] if kinds else "closure"

    from .errors import NoGraspExists

    o = _load(obj)
    size = _finger_size(o, finger_radius, clearance, point_fingers)
    try:
        g = grip(o, kind, budget=budget, evaluations=evaluations,  # type: ignore[arg-type]
                 finger_radius=size.radius, clearance=size.clearance)
    except NoGraspExists as none:
        # a proof that no grip of this kind exists is an answer, not a failure
        if as_json:
            _echo_json({"object": obj, "kind": kind, "exists": False, "reason": str(none)})
        else:
            click.echo(f"no {kind} grip exists: {none}")
        return
    if plot_path is not None:
        from .viz import plot_grip

        plot_grip(g, g.solid, plot_path)
    _write_view(o, g, html_path)
    if as_json:
        _echo_json(g.to_dict())
        return
    click.echo(f"{g.kind} grip on {g.object}: {g.fingers} fingers from {g.candidates} candidates "
               f"in {g.seconds:.3f} s")
    click.echo(f"equilibrium {g.equilibrium}  closure {g.closure}  margin {g.margin:.4g}  "
               f"conditioning {g.conditioning:.3g}  residual {g.residual:.2e}")
    if g.closure:
        note = "" if g.executable else (" (below 0.02: certified, but too weak to execute; see "
                                        "docs/physics.md)")
        click.echo(f"epsilon {g.epsilon:.4g}{note}")
    click.echo(f"finger radius {g.size.radius:.4g}  clearance {g.size.clearance:.4g}  "
               f"nearest sharp edge {float(np.min(g._edge_distances())):.4g}")
    if g.faceting is not None and g.faceting.sensitive:
        fr = g.faceting
        kept = "is not force closure" if not fr.closure_smooth else f"keeps {fr.ratio:.0%} of its epsilon"
        click.echo(f"FACETING-SENSITIVE: with the normals of the smooth surface this mesh approximates, "
                   f"the grip {kept} (epsilon {fr.epsilon_mesh:.3g} on the mesh, {fr.epsilon_smooth:.3g} "
                   "smooth): its closure rests on the facets' tilts; add friction (polydactyl plan) or check "
                   "a finer mesh")
    for p, n, f, i in zip(g.points, g.normals, g.forces, g.faces, strict=True):
        click.echo(f"  face {int(i):6d}  point {_short(p.tolist())}  normal {_short(n.tolist())}  "
                   f"force {f:.4g}")
    if plot_path:
        click.echo(f"wrote {plot_path}")


@cli.command()
@click.argument("obj", metavar="OBJECT")
@_object_options
@click.option("--all", "show_all", is_flag=True, help="Every double normal, not only the antipodal ones.")
@click.option("--mu", type=_MU, default=0.1, show_default=True, help="Friction of the closure check.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
@click.option("--top", type=_COUNT, default=20, show_default=True,
              help="Polygons and meshes: how many edge / face pairs to list.")
@click.option("--plot", "plot_path", default=None, metavar="FILE", type=_FIGURE,
              help="Draw the pairs (PNG, SVG, PDF).")
@_html_option
@_finger_options
def antipodal(obj: str, show_all: bool, mu: float, as_json: bool, top: int, plot_path: str | None,
              html_path: str | None,
              finger_radius: float | None, clearance: float | None, point_fingers: bool) -> None:
    """Antipodal pairs: double normals of smooth shapes; edge or face pairs within atan(mu)."""
    from .objects import Polygon
    from .synthesis.antipodal import antipodal_edge_pairs, double_normals

    o = _load(obj)
    if isinstance(o, Polygon):
        ep = antipodal_edge_pairs(o, mu, top=top)
        docs = [{"points": ep.points[k].tolist(), "normals": ep.normals[k].tolist(),
                 "edges": ep.edges[k].tolist(), "kind": "edge-pair", "antipodal": True,
                 "margin": float(ep.margin[k])} for k in range(len(ep))]
        if plot_path:
            from .viz.results import plot_pairs

            plot_pairs(o.vertices, [d["points"] for d in docs], [d["kind"] for d in docs], path=plot_path,
                       title=f"{_short_name(obj)}: {ep.total} antipodal edge pairs at mu={mu} "
                       f"(best {len(docs)} shown)")
        _write_view(o, {"object": obj, "mu": mu, "pairs": docs}, html_path)
        if as_json:
            _echo_json({"object": obj, "mu": mu, "pairs": docs})
            return
        for d in docs:
            click.echo(f"edges {d['edges']}  margin {d['margin']:.4g} rad  "
                       f"{_short(d['points'][0])} <-> {_short(d['points'][1])}")
        if plot_path:
            click.echo(f"wrote {plot_path}")
        return
    from .objects import Ellipsoid, Mesh, Superquadric

    if isinstance(o, Mesh):
        from .synthesis.antipodal import antipodal_face_pairs

        size = _finger_size(o, finger_radius, clearance, point_fingers)
        fp = antipodal_face_pairs(o, mu, top=top, finger_radius=size.radius, clearance=size.clearance)
        fdocs = [{"points": fp.points[k].tolist(), "normals": fp.normals[k].tolist(),
                  "faces": fp.faces[k].tolist(), "kind": "face-pair", "antipodal": True,
                  "margin": float(fp.margin[k])} for k in range(len(fp.points))]
        if plot_path:
            from .viz.plot3d import plot_contact_groups_3d

            plot_contact_groups_3d(o.vertices, o.faces, [d["points"] for d in fdocs], plot_path,
                                   labels=[f"faces {d['faces']}" if k < 10 else "_nolegend_"
                                           for k, d in enumerate(fdocs)],
                                   title=f"{_short_name(obj)}: {len(fdocs)} antipodal face pairs, mu={mu}")
        _write_view(o, {"object": obj, "mu": mu, "pairs": fdocs}, html_path)
        if as_json:
            _echo_json({"object": obj, "mu": mu, "total": fp.total, **size.to_dict(), "pairs": fdocs})
            return
        click.echo(f"{fp.total} antipodal face pairs at mu={mu} ({fp.exact_tests} needed the exact test); "
                   f"best {len(fdocs)}:")
        for d in fdocs:
            click.echo(f"faces {d['faces']}  margin {d['margin']:.4g} rad  "
                       f"{_short(d['points'][0])} <-> {_short(d['points'][1])}")
        if plot_path:
            click.echo(f"wrote {plot_path}")
        return
    if isinstance(o, (Ellipsoid, Superquadric)):
        from .synthesis.antipodal import four_finger_grasp, surface_double_normals

        spairs = surface_double_normals(o)
        doc: dict[str, Any] = {"object": obj, "mu": mu, "pairs": [p.to_dict() for p in spairs]}
        if len(spairs) >= 2 and spairs[0].kind != "degenerate":
            pts, nrm, ok = four_finger_grasp(o, mu=mu)
            doc["four_finger"] = {"points": pts.tolist(), "normals": nrm.tolist(), "force_closure": ok}
        if plot_path:
            from .viz.plot3d import plot_contact_groups_3d

            m = o.to_mesh()
            plot_contact_groups_3d(m.vertices, m.faces, [p.points for p in spairs], plot_path,
                                   labels=[f"{p.kind}, distance {p.distance:.3g}" for p in spairs],
                                   title=f"{_short_name(obj)}: double normals")
        _write_view(o, doc, html_path)
        if as_json:
            _echo_json(doc)
            return
        for sp in spairs:
            click.echo(f"{sp.kind:10s} distance {sp.distance:.6g}  {_short(sp.points[0].tolist())} <-> "
                       f"{_short(sp.points[1].tolist())}")
        if "four_finger" in doc:
            click.echo(f"four fingers on two antipodal pairs: closure {doc['four_finger']['force_closure']}")
        if plot_path:
            click.echo(f"wrote {plot_path}")
        return
    pairs = [p for p in double_normals(o, mu=mu) if show_all or p.antipodal]
    if plot_path:
        outline = o.point(np.linspace(0, o.period, 400, endpoint=False))
        from .viz.results import plot_pairs

        plot_pairs(outline, [p.points.tolist() for p in pairs], [p.kind for p in pairs], path=plot_path,
                   title=f"{_short_name(obj)}: double normals")
    _write_view(o, {"object": obj, "mu": mu, "pairs": [p.to_dict() for p in pairs]}, html_path)
    if as_json:
        _echo_json({"object": obj, "mu": mu, "pairs": [p.to_dict() for p in pairs]})
        return
    for p in pairs:
        click.echo(f"{p.kind:10s} distance {p.distance:.6g}  antipodal {p.antipodal}  closure {p.closure}  "
                   f"{_short(p.points[0].tolist())} <-> {_short(p.points[1].tolist())}")
    if plot_path:
        click.echo(f"wrote {plot_path}")


@cli.command()
@click.argument("obj", metavar="OBJECT")
@_object_options
@click.option("--alpha", type=_Real(0.0, 1.0, lo_open=True), default=1.0, show_default=True,
              help="psi(x) = x^alpha, 0 < alpha <= 1.")
@click.option("--family", type=click.IntRange(1, 1000), default=None,
              help="A family of N triples for alpha from 1 down to 1/N.")
@click.option("--mu", type=_MU, default=0.01, show_default=True, help="Friction of the closure check.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
@click.option("--plot", "plot_path", default=None, metavar="FILE", type=_FIGURE,
              help="Draw the triples (PNG, SVG, PDF).")
@_html_option
def concurrent(obj: str, alpha: float, family: int | None, mu: float, as_json: bool,
               plot_path: str | None, html_path: str | None) -> None:
    """Three-finger grasps whose inward normals meet inside the triangle (smooth curves and surfaces)."""
    from .objects.smooth import Surface
    from .synthesis.antipodal import concurrent_grasp, three_finger_grasp

    alphas = [alpha] if family is None else [1.0 - k / family for k in range(family)]
    if family is not None and family < 1:
        raise PolydactylError("--family must be a positive integer")
    o3 = _load(obj)
    if isinstance(o3, Surface):
        gs = [three_finger_grasp(o3, a, mu=mu) for a in alphas]
        if plot_path:
            from .viz.plot3d import plot_contact_groups_3d

            m = o3.to_mesh()
            plot_contact_groups_3d(m.vertices, m.faces, [g.points for g in gs], plot_path,
                                   centers=[g.concurrency for g in gs],
                                   labels=[f"alpha={g.alpha:.2g}, closure {g.closure}" for g in gs],
                                   title=f"{_short_name(obj)}: concurrent-normal grasps")
        _write_view(o3, [g.to_dict() for g in gs], html_path)
        if as_json:
            _echo_json(gs[0].to_dict() if family is None else [g.to_dict() for g in gs])
            return
        for g in gs:
            click.echo(f"alpha {g.alpha:.3g}: concurrency {_short(g.concurrency.tolist())} inside {g.inside} "
                       f"closure {g.closure}  no antipodal pair (min angle {g.antipodal_angle:.3g} rad)  "
                       "points " + "; ".join(_short(p.tolist()) for p in g.points))
        if plot_path:
            click.echo(f"wrote {plot_path}")
        return
    out = [concurrent_grasp(o3, a, mu=mu) for a in alphas]
    if plot_path:
        o = o3
        from .viz.results import plot_concurrent

        plot_concurrent(o.point(np.linspace(0, o.period, 400, endpoint=False)), out, path=plot_path,
                        title=f"{_short_name(obj)}: concurrent-normal grasps")
    _write_view(o3, [c.to_dict() for c in out], html_path)
    if as_json:
        _echo_json(out[0].to_dict() if family is None else [c.to_dict() for c in out])
        return
    for cg in out:
        click.echo(f"alpha {cg.alpha:.3g}: concurrency {_short(cg.concurrency.tolist())} inside {cg.inside} "
                   f"closure {cg.closure}  points " + "; ".join(_short(p.tolist()) for p in cg.points))
    if plot_path:
        click.echo(f"wrote {plot_path}")


@cli.command()
@click.argument("grasp", metavar="GRASP.json")
@click.option("--object", "obj", default=None, metavar="OBJECT",
              help="The grasped object: its centroid and largest radius become the torque reference and "
              "scale (unless the document fixes them).")
@_object_options
@click.option("--mu", type=_MU, default=None, help="Friction coefficient for every contact (overrides).")
@click.option("--cone", default="pyramid:8", show_default=True,
              help="3D pyramid model: pyramid:M or pyramid:M:circumscribed (2D cones are exact).")
@click.option("--task", default=None, metavar="W1,W2,...",
              help="Also report the largest resistible external wrench along this direction (D numbers).")
@click.option("--robust", is_flag=True,
              help="Also robust epsilon (perturbed object pose, finger placement, friction, centre of mass) "
              "and the certified tolerances (contact radii, smallest friction, centre-of-mass radius); needs "
              "--object.")
@click.option("--samples", type=_COUNT, default=100, show_default=True, help="Perturbations for --robust.")
@click.option("--seed", type=click.IntRange(0, 2**32 - 1), default=0, show_default=True,
              help="Seed of the perturbations.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
def quality(grasp: str, obj: str | None, mu: float | None, cone: str, task: str | None, robust: bool,
            samples: int, seed: int, as_json: bool) -> None:
    """Grasp quality of GRASP.json: epsilon (L1, L-infinity), volume, smallest singular value."""
    from .quality import quality_report

    if robust and obj is None:
        raise PolydactylError("--robust perturbs the grasp on its object: give --object OBJECT")
    doc = _one_grasp(grasp, normals_optional=obj is not None)
    if obj is not None:
        import dataclasses

        o = _load(obj)
        doc = _on_object(o, doc, obj, grasp)
        doc = dataclasses.replace(
            doc, object=obj,
            torque_reference=doc.torque_reference if doc.torque_reference is not None else o.centroid,
            torque_scale=doc.torque_scale if doc.torque_scale is not None else o.largest_radius,
        )
    direction = None
    if task is not None:
        try:
            direction = [float(x) for x in task.split(",")]
        except ValueError:
            raise PolydactylError(f"--task must be comma-separated numbers, got {task!r}") from None
    out = quality_report(doc, mu=mu, cone=cone, task=direction)
    if robust:
        out.update(_robust_report(o, doc, mu, cone, samples, seed))
    if as_json:
        _echo_json(out)
        return
    click.echo(f"grasp            {grasp} ({out['dimension']}D, {out['fingers']} contacts, mu={out['mu']}, "
               f"cone={out['cone']})")
    click.echo(f"force closure    {out['force_closure']}")
    for key in ("epsilon_l1", "epsilon_linf", "volume_l1", "min_singular_value"):
        val = out[key]
        click.echo(f"{key:16s} " + (f"{val:.6g}" if val is not None else
                                    f"not computed: {out.get(key + '_reason', '')}"))
    if out.get("reason"):
        click.echo(f"reason           {out['reason']}")
    if "resistance" in out:
        res = out["resistance"]
        click.echo(f"resistance       {res['value']:.6g} along {res['direction']}")
    click.echo(f"torque ref       {_short(out['torque_reference'])}  scale {out['torque_scale']:.6g}")
    if robust:
        r, t = out["robust"], out["tolerances"]
        q = r["quantiles"]
        click.echo(f"robust epsilon   mean {r['mean']:.6g}  q05 {q['q05']:.6g}  q25 {q['q25']:.6g}  "
                   f"median {q['q50']:.6g}  closure in {100 * r['closure_probability']:.3g}% of "
                   f"{r['samples']} perturbations ({100 * r['lost_contact']:.3g}% lost a contact)")
        radii = "not certified for soft contacts" if t["contact_radius"] is None else \
            ", ".join("whole surface" if x is None else f"{x:.4g}" for x in t["contact_radius"])
        click.echo(f"contact radii    {radii}  (keeping {100 * t['keep']:.3g}% of epsilon)")
        click.echo(f"smallest mu      {t['mu_min']:.4g} (closure there; within {t['mu_precision']:.2g})")
        com = "any" if t["com_radius"] is None else f"{t['com_radius']:.4g}"
        click.echo(f"com radius       {com}  (epsilon keeps {100 * t['keep']:.3g}%)")


def _robust_report(o: Any, doc: Any, mu: float | None, cone: str, samples: int, seed: int
                   ) -> dict[str, Any]:
    """``quality --robust``: robust epsilon and certified tolerances in the object's frame."""
    from .robust import certified_tolerances, robust_epsilon

    mus = np.unique(np.asarray(doc.mu, dtype=float)) if mu is None else np.array([mu])
    if len(mus) > 1:
        raise PolydactylError("--robust needs one friction coefficient for every contact: pass --mu")
    m = float(mus[0]) if len(mus) else 0.0
    soft = doc.model == "soft" or bool(np.any(np.asarray(doc.torsion) > 0))
    tors = float(np.max(doc.torsion)) if soft else 0.0
    kw: dict[str, Any] = {"model": "soft" if soft else "hard", "torsion": tors, "cone": cone}
    r = robust_epsilon(o, doc.points, doc.normals, m, samples=samples, seed=seed, **kw)
    t = certified_tolerances(o, doc.points, doc.normals, m, **kw)
    return {"robust": r.to_dict(), "tolerances": t.to_dict(),
            "robust_frame": "torques about the object's centroid over its largest radius"}


_TABLE_HELP = ("The object stands on a table: stable (its most probable resting pose), stable:K, an up "
               "direction UX,UY,UZ (resting on its lowest point) or UX,UY,UZ,H; unreachable contacts and "
               "poses that meet the table are excluded.")


@cli.command("plan")
@click.argument("obj", metavar="OBJECT")
@_object_options
@click.option("--fingers", type=click.IntRange(2, 5), default=3, show_default=True,
              help="Number of fingers, 2 to 5.")
@click.option("--mu", type=_MU, default=0.5, show_default=True, help="Friction coefficient.")
@click.option("--top", type=_COUNT, default=5, show_default=True, help="How many distinct grasps to return.")
@click.option("--evaluations", type=_COUNT, default=5000, show_default=True,
              help="Grasps to score (deterministic: the same grasps for the same seed on any machine).")
@click.option("--budget", type=_SECONDS, default=None,
              help="A cap in seconds (the result then depends on the machine's speed and load).")
@click.option("--norm", type=click.Choice(["l1", "linf"]), default="l1", show_default=True,
              help="The epsilon to maximise.")
@click.option("--cone", default="pyramid:8", show_default=True, help="3D pyramid model.")
@click.option("--seed", type=click.IntRange(0, 2**32 - 1), default=0, show_default=True)
@click.option("--table", "table", default=None, metavar="SPEC", help=_TABLE_HELP)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
@click.option("--plot", "plot_path", default=None, metavar="FILE", type=_FIGURE,
              help="Draw the best grasp (PNG, SVG, PDF).")
@_html_option
@_finger_options
def plan_cmd(obj: str, fingers: int, mu: float, top: int, evaluations: int, budget: float | None, norm: str,
             cone: str, seed: int, table: str | None,
             as_json: bool, plot_path: str | None, html_path: str | None, finger_radius: float | None,
             clearance: float | None, point_fingers: bool) -> None:
    """Plan the k-finger frictional grasps of largest epsilon on OBJECT, certified force closure.

    Fingers have a size by default (4% of the object's largest radius) and keep clear of sharp edges.
    """
    from .synthesis import plan

    o = _load(obj)
    size = _finger_size(o, finger_radius, clearance, point_fingers)
    res = plan(o, fingers, mu, top=top, budget=budget, evaluations=evaluations, norm=norm, cone=cone,
               seed=seed, finger_radius=size.radius, clearance=size.clearance, table=table)
    if plot_path is not None:
        from .viz.results import plot_plan

        plot_plan(o, res, path=plot_path, title=f"{_short_name(obj)}: best {res.fingers}-finger grasp, "
                  f"epsilon {res.best.epsilon:.4g} (mu={res.mu})")
    _write_view(o, res, html_path)
    if as_json:
        _echo_json(res.to_dict())
        return
    click.echo(f"{res.fingers}-finger grasps on {res.object}, mu={res.mu}, epsilon {res.norm} "
               f"({res.evaluated} evaluated in {res.seconds:.2f} s, pool {res.pool})")
    for r, g in enumerate(res.grasps):
        click.echo(f"  #{r + 1}  epsilon {g.epsilon:.5g}  closure {bool(g.certificate.closure)}  points "
                   + "; ".join(_short(p.tolist()) for p in g.points))
    if plot_path:
        click.echo(f"wrote {plot_path}")


@cli.command()
@click.argument("obj", metavar="OBJECT")
@_object_options
@click.option("--mu", type=_MU, default=0.1, show_default=True,
              help="Friction of the midpoint grasp's closure check.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
@click.option("--plot", "plot_path", default=None, metavar="FILE", type=_FIGURE,
              help="Draw the triangle (PNG, SVG, PDF).")
@_html_option
@click.option("--points", "as_points", is_flag=True,
              help="OBJECT is a file of 2D points in any order (.json list, .npy, .csv or .txt): enclose "
              "them (their convex hull), as OpenCV's minEnclosingTriangle does.")
def triangle(obj: str, mu: float, as_json: bool, plot_path: str | None, html_path: str | None,
             as_points: bool) -> None:
    """Minimal-area enclosing triangle of OBJECT (2D) and its midpoint grasp (Klee)."""
    from .reactive import min_enclosing_triangle

    if as_points:
        from .io import read_points

        t = min_enclosing_triangle(read_points(obj))
    else:
        t = min_enclosing_triangle(_load(obj))
    doc = t.to_dict(mu)
    if plot_path is not None:
        from .viz.results import plot_triangle

        plot_triangle(t, path=plot_path, title=f"{_short_name(obj)}: minimal enclosing triangle, area "
                      f"{t.area:.5g}")
    _write_view(None if as_points else obj, doc, html_path)
    if as_json:
        _echo_json(doc)
        return
    click.echo(f"minimal enclosing triangle of {t.source} ({len(t.hull)} hull vertices, {t.method}): "
               f"area {t.area:.10g}")
    for v in t.vertices:
        click.echo(f"  vertex {_short(v.tolist())}")
    g = doc["grasp"]
    click.echo(f"midpoints touch the hull (gap {t.midpoint_gap:.2e} of its size); midpoint grasp: "
               f"equilibrium {g['equilibrium']}, force closure at mu={mu} {g['force_closure']}, normals meet "
               f"at {_short(g['concurrency'])}")
    if plot_path:
        click.echo(f"wrote {plot_path}")


@cli.command()
@click.argument("obj", metavar="OBJECT")
@_object_options
@click.option("--fingers", type=click.Choice(["3", "2"]), default="3", show_default=True,
              help="3: the groping hand; 2: the reactive parallel-jaw gripper.")
@click.option("--schedule", type=click.Choice(["synchronous", "asynchronous"]), default="synchronous",
              show_default=True, help="Groping: all fingers move each step, or one at a time.")
@click.option("--rotation", type=_ANGLE, default=0.0, show_default=True,
              help="Angle (degrees) of the first approach line (or the jaws' first closing direction).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
@click.option("--animate", "animate_path", default=None, metavar="FILE.gif", type=_ANIMATION,
              help="Animate the trajectory (GIF).")
@_html_option
def grope(obj: str, fingers: str, schedule: str, rotation: float, as_json: bool,
          animate_path: str | None, html_path: str | None) -> None:
    """Simulate the sensor-only groping hand (3 fingers) or reactive parallel jaws (2) on OBJECT."""
    from .reactive import grope as grope_fn
    from .reactive import min_enclosing_triangle, parallel_jaw

    if fingers == "2":
        j = parallel_jaw(_load(obj), direction=np.deg2rad(rotation))
        doc: dict[str, Any] = {"trajectory": [{"direction": d} for d in j.directions], "final": j.to_dict()}
        _write_view(obj, doc, html_path)
        if as_json:
            _echo_json(doc)
            return
        click.echo(f"parallel jaws on {obj}: converged {j.converged} after {len(j.directions) - 1} turns, "
                   f"closing direction {np.degrees(j.direction) % 360:.6g} deg, contacts "
                   + "; ".join(_short(p.tolist()) for p in j.points))
        return
    r = grope_fn(_load(obj), schedule=schedule, rotation=np.deg2rad(rotation))
    if animate_path is not None:
        from .viz.results import animate_groping

        animate_groping(min_enclosing_triangle(_load(obj)).hull, r, animate_path)
    _write_view(obj, r, html_path)
    if as_json:
        _echo_json(r.to_dict())
        return
    f = r.final
    click.echo(f"groping hand on {obj} ({schedule}): {f['steps']} steps, converged {f['converged']}, "
               f"area {f['area']:.8g} (global minimum {f['global_minimum_area']:.8g}, "
               f"{100 * f['above_global_minimum']:.3g}% above), midpoint gap {f['midpoint_gap']:.2e}, "
               f"{r.readings} sensor readings")
    if animate_path:
        click.echo(f"wrote {animate_path}")


@cli.command()
@click.option("--out", "out_dir", default="polydactyl-demo", show_default=True, type=_FOLDER,
              help="Folder for index.html, report.json, report.md, the figures and the pages.")
@click.option("--no-figure", is_flag=True, help="Skip the figures and the pages.")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON on stdout.")
def demo(out_dir: str, no_figure: bool, as_json: bool) -> None:
    """Tour the package: one certified result per capability, with figures and interactive pages."""
    from .demo import run_demo

    report = run_demo(out_dir, figure=not no_figure, pages=not no_figure)
    if as_json:
        _echo_json(report)
        return
    click.echo("polydactyl demo: classical grasps, decided with certificates\n")
    click.echo(f"{'grasp':26s} {'D':>2s} {'k':>2s} {'mu':>5s}  {'equil':5s} {'closure':7s} "
               f"{'margin':>9s}  expected")
    for r in report["grasps"]:
        click.echo(
            f"{r['name']:26s} {r['dimension']:2d} {r['fingers']:2d} {r['mu']:5.2f}  "
            f"{str(r['equilibrium']):5s} {str(r['force_closure']):7s} {r['margin']:9.4g}  "
            f"{'yes' if r['as_expected'] else 'NO'}"
        )
    click.echo("\nthe tour: one result per capability, each certified (figures and interactive pages):")
    for t in report["tour"]:
        click.echo(f"  {'ok ' if t['as_expected'] else 'NO '} {t['name']:13s} {t['summary']} "
                   f"({t['seconds']:.2f} s)")
    if report["pages"] != "written":
        click.echo(f"  interactive pages {report['pages']}")
    click.echo("")
    if report["files"]:
        click.echo(f"wrote {report['files'][0]} (open it in a browser), report.json, report.md and "
                   f"{len(report['files']) - 3} figures and pages in {out_dir} ({report['seconds']:.1f} s)")
    if not report["all_as_expected"]:
        raise PolydactylError("some demo verdicts differ from the theory; please report this")



@cli.command()
@click.argument("spec_path", metavar="SPEC.json")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
@click.option("--plot", "plot_path", default=None, metavar="FILE", type=_FIGURE,
              help="Draw the grasp, FQ ∩ P and W_passive (PNG, SVG, PDF).")
@_html_option
@click.option("--resolution", type=click.IntRange(2, 400), default=None,
              help="Grid cells per axis (default 40 in 2D, 9 in 3D).")
@click.option("--no-sets", is_flag=True, help="Only the decision at q = 0 (no sets).")
@click.option("--simulate", "n_sim", type=click.IntRange(0, 10**5), default=0, show_default=True, metavar="N",
              help="Check the sets against N damped simulations (ramped loads; about 1 s each).")
@click.option("--mujoco", "use_mujoco", is_flag=True,
              help="Also ask MuJoCo: small kicks from q = 0 die away or grow (needs the physics extra).")
def passive(spec_path: str, as_json: bool, plot_path: str | None, html_path: str | None,
            resolution: int | None, no_sets: bool,
            n_sim: int, use_mujoco: bool) -> None:
    """Passive force closure of a compliant grasp (SPEC.json: dimension, object, contacts)."""
    from .passive import decide, dynamic_check, passive_sets, read_spec

    spec = read_spec(spec_path)
    g = spec.grasp
    dec = decide(g)
    doc: dict[str, Any] = {"spec": spec_path, "dimension": g.dimension,
                           "kinds": list(g.kinds), **dec.to_dict()}
    if use_mujoco:
        from .physics import verify_passive

        doc["mujoco"] = verify_passive(spec).to_dict()
    sets = None
    if no_sets:
        doc["sets"] = None
    elif not dec.equilibrium:
        doc["sets"] = {"empty": True, "reason": "the preloads are not in equilibrium"}
    elif not (dec.stable and bool(np.all(g.cone_margins(np.zeros(g.n_coords)) > 0))):
        why = "q = 0 is unstable" if not dec.stable else "a preload is outside its friction cone"
        doc["sets"] = {"empty": True, "reason": why}
    else:
        sets = passive_sets(g, resolution=resolution)
        doc["sets"] = {"empty": False, **sets.summary()}
    if n_sim:
        if sets is None:
            raise PolydactylError("--simulate needs the sets (a passive force-closure grasp, no --no-sets)")
        com = spec.center_of_mass
        if float(np.linalg.norm(com)) > 1e-6 * g.scale:
            raise PolydactylError(f"the dynamic check puts the centre of mass at the reference origin; the "
                                  f"object's is at {com.round(9).tolist()}: translate the spec's points by "
                                  f"{(-com).round(9).tolist()}")
        with click.progressbar(length=n_sim, label="simulating", file=sys.stderr,
                               hidden=as_json or not sys.stderr.isatty()) as bar:
            chk = dynamic_check(sets, samples=n_sim, mass=spec.mass, inertia=spec.inertia,
                                on_sample=lambda: bar.update(1))
        doc["dynamic_check"] = chk.to_dict()
    if plot_path is not None:
        if sets is None:
            raise PolydactylError("--plot draws the sets: the grasp has none (see the decision)")
        from .viz import plot_passive_sets

        outline = None
        if spec.object is not None and g.dimension == 2:
            o = spec.object
            outline = o.vertices if hasattr(o, "vertices") else o.to_polygon(256).vertices
        plot_passive_sets(sets, plot_path, outline=outline)
    if html_path is not None:
        contacts = [{"point": p.tolist(), "normal": n.tolist(), "mu": float(m)}
                    for p, n, m in zip(g.points, g.normals, g.mu, strict=True)]
        _write_view(spec.object, {"contacts": contacts, "force_closure": dec.passive_force_closure},
                    html_path)
    if as_json:
        _echo_json(doc)
        return
    click.echo(f"{spec_path}: {len(g.points)} contacts ({', '.join(g.kinds)}), {g.dimension}D")
    click.echo(f"  equilibrium {dec.equilibrium} (residual {dec.residual:.2e}), non-marginal "
               f"{dec.non_marginal}, stable {dec.stable}")
    click.echo(f"  passive force closure: {dec.passive_force_closure}")
    if use_mujoco:
        mj = doc["mujoco"]
        click.echo(f"  MuJoCo: {'stable' if mj['stable'] else 'unstable'} (kicks grew at most "
                   f"{max(mj['growth']):.3g}x){', a contact would slip' if mj['slipped'] else ''}; "
                   f"{'agrees' if mj['agrees'] else 'DISAGREES'} with the decision")
    click.echo(f"  Hessian eigenvalues {_short(dec.hessian_eigenvalues.tolist())}; stable for preloads below "
               f"{dec.preload_limit:.4g}x and stiffnesses above {dec.stiffness_limit:.4g}x the given ones")
    sd = doc["sets"]
    if sd is None:
        pass
    elif sd["empty"]:
        click.echo(f"  sets: empty ({sd['reason']})")
    else:
        fq = sd["fq_and_p"]
        wp = sd["w_passive"]
        click.echo(f"  FQ ∩ P: volume {fq['volume']:.5g} (bounds {fq['volume_bounds'][0]:.4g}..."
                   f"{fq['volume_bounds'][1]:.4g}; grid {'x'.join(map(str, sd['resolution']['cells']))}), "
                   f"displacement margin {fq['config_margin']:.4g}")
        click.echo(f"  W_passive: volume {wp['volume']:.5g}, wrench margin {wp['wrench_margin']:.4g}, "
                   f"box {_short(wp['lo'])} .. {_short(wp['hi'])}")
    if "dynamic_check" in doc:
        c = doc["dynamic_check"]
        click.echo(f"  dynamic check: {c['n_inside'] + c['n_outside']} simulations, agreement "
                   f"{c['agreement']:.1%} (image test {c['agreement_image']:.1%}); outcomes {c['outcomes']}")
    if plot_path:
        click.echo(f"wrote {plot_path}")



@cli.command()
@click.argument("obj", metavar="OBJECT")
@_object_options
@click.option("--fingers", type=click.Choice(["3", "4"]), default="3", show_default=True)
@click.option("--rotate", "rotate_deg", type=_ANGLE, default=720.0, show_default=True,
              help="Target rotation in degrees (negative: clockwise).")
@click.option("--range", "range_deg", type=_ANGLE, default=None,
              help="The hand's limit on every finger-pair direction, degrees (default 190 for 3 fingers, 100 "
                   "for 4 by pairs, 180 for cyclic).")
@click.option("--mu", type=_MU, default=0.3, show_default=True)
@click.option("--style", type=click.Choice(["pairs", "cyclic"]), default=None,
              help="4 fingers: by antipodal pairs (default) or cyclic replacement.")
@click.option("--json", "as_json", is_flag=True, help="Print the gait as one JSON document on stdout.")
@click.option("--animate", "animate_path", default=None, metavar="FILE", type=_ANIMATION,
              help="Write an animation (.gif, or .mp4 with ffmpeg).")
@_html_option
def gait(obj: str, fingers: str, rotate_deg: float, range_deg: float | None, mu: float, style: str | None,
         as_json: bool, animate_path: str | None, html_path: str | None) -> None:
    """Plan and check a finger gait turning OBJECT (a smooth convex curve) by --rotate degrees."""
    import math

    from .gaits import check, plan_gait

    k = int(fingers)
    st = "three" if k == 3 else (style or "pairs")
    if k == 3 and style is not None:
        raise PolydactylError("--style is for 4 fingers (3 fingers use the three-finger gait)")
    default = {"three": 190.0, "pairs": 100.0, "cyclic": 180.0}[st]
    g = plan_gait(_load(obj), fingers=k, rotate=math.radians(rotate_deg),
                  range=math.radians(range_deg if range_deg is not None else default), mu=mu, style=st)
    chk = check(g)
    if not chk.ok:  # the planner only returns checked gaits; this guards the guard
        raise PolydactylError(f"internal: the planned gait fails its check: {chk.errors[0]}")
    if animate_path is not None:
        from .viz import animate_gait

        animate_gait(g, animate_path)
    _write_view(obj, g, html_path)
    if as_json:
        _echo_json(g.to_dict())
        return
    click.echo(f"{st} gait on {g.object}: {k} fingers, mu {mu}, turns {rotate_deg:g} degrees in "
               f"{len(g.states)} states")
    click.echo(f"  needs a range of {math.degrees(g.needed_range):.2f} degrees (limit "
               f"{math.degrees(g.range):g}); checked: contacts on the object, no sliding, force closure at "
               f"every state, cyclic order, pair windows")
    for pair, (lo, hi) in sorted(chk.pair_windows.items()):
        click.echo(f"  fingers {pair}: direction within {math.degrees(hi - lo):7.2f} degrees while both "
                   f"touch")
    if animate_path:
        click.echo(f"wrote {animate_path}")



@cli.command()
@click.argument("obj", metavar="OBJECT")
@_object_options
@click.option("--method", type=click.Choice(["ponce", "icr"]), default="ponce", show_default=True,
              help="ponce: Ponce et al.'s linear conditions (3 or 4 fingers squeezing toward a point); icr: "
              "regions around any force-closure grasp (any finger count, polygons and meshes).")
@click.option("--from", "from_path", default=None, metavar="GRASP.json",
              help="icr: grow the regions around this grasp (default: the planner's best, or a minimal "
              "grip when frictionless).")
@click.option("--keep", type=_Real(0.0, 1.0, lo_open=True), default=0.25, show_default=True,
              help="icr: the share of the grasp's epsilon every grasp of the regions keeps (< 1; smaller: "
              "larger regions).")
@click.option("--fingers", type=click.IntRange(2, 12), default=4, show_default=True,
              help="Fingers (ponce: 3 or 4).")
@click.option("--mu", type=_MU, default=0.2, show_default=True)
@click.option("--pyramid", type=click.IntRange(3, 1024), default=8, show_default=True,
              help="Sides of the inscribed pyramids.")
@click.option("--top", type=_COUNT, default=5, show_default=True)
@click.option("--projection", is_flag=True,
              help="Also each result's whole region in the 8 contact parameters (H and V; 4 fingers).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
@click.option("--plot", "plot_path", default=None, metavar="FILE", type=_FIGURE,
              help="Draw the best patches on the object.")
@_html_option
@_finger_options
def regions(obj: str, method: str, from_path: str | None, keep: float, fingers: int, mu: float, pyramid: int,
            top: int, projection: bool, as_json: bool, plot_path: str | None, html_path: str | None,
            finger_radius: float | None, clearance: float | None, point_fingers: bool) -> None:
    """Independent contact regions: every choice of one contact per region is force closure.

    --method ponce (default): Ponce et al.'s regions on the facets of a polyhedron, 3 or 4 fingers; they keep
    the finger clearance from sharp edges (default 4% of the largest radius). --method icr: regions around
    any force-closure grasp of a polygon or mesh (--from GRASP.json, or the planner's best), certified, also
    keeping the finger clearance.
    """
    if method == "icr":
        _regions_icr(obj, from_path, keep, fingers, mu, pyramid, as_json, plot_path, html_path,
                     (finger_radius, clearance, point_fingers))
        return
    if from_path is not None:
        raise click.UsageError("--from is for --method icr (Ponce et al.'s regions search every facet tuple)")
    if fingers not in (3, 4):
        raise click.UsageError("--method ponce takes --fingers 3 or 4 (use --method icr for other counts)")
    from .regions import force_closure_regions, region_projection

    if projection and fingers != 4:
        raise click.UsageError("--projection is for --fingers 4 (three-finger regions are segments)")
    o = _load(obj)
    size = _finger_size(o, finger_radius, clearance, point_fingers)
    res = force_closure_regions(o, fingers=int(fingers), mu=mu, pyramid=pyramid, top=top,
                                finger_radius=size.radius, clearance=size.clearance)
    projs = []
    for i, r in enumerate(res.results if projection else []):
        click.echo(f"projecting the region of facets {list(r.facets)} ({i + 1}/{len(res.results)}) ...",
                   err=True)
        projs.append(region_projection(o, r.facets, mu, pyramid=pyramid))
    if plot_path is not None:
        from .viz.results import plot_regions

        plot_regions(o, res, path=plot_path, title=f"{_short_name(obj)}: best region" + (
            f", smallest side {res.results[0].min_side:.3g}" if res.results else f" - none ({res.reason})"))
    _write_view(o, res, html_path)
    if as_json:
        doc = res.to_dict()
        for r, p in zip(doc["results"], projs, strict=False):
            r["projection"] = {"coordinates": ["u1", "v1", "u2", "v2", "u3", "v3", "u4", "v4"],
                               "A": p.A.tolist(), "b": p.b.tolist(), "vertices": p.vertices.tolist()}
        _echo_json(doc)
        return
    st = res.stats
    click.echo(f"{obj}: {st['facets']} facets, {fingers} fingers, mu {mu}, {pyramid}-sided pyramids")
    if "quadruples" in st:
        click.echo(f"  {st['quadruples']} facet quadruples; {st['spanning']} with theta-positively spanning "
                   f"normals; {st['with_region']} with a region; {st['seconds']:.2f} s")
    if not res.results:
        click.echo(f"  no region: {res.reason}")
    for r in res.results:
        click.echo(f"  facets {list(r.facets)}: smallest box side {r.min_side:.4g} ({r.method}); sides "
                   f"{_short([float(x) for x in r.box_sides])}")
    for r, p in zip(res.results, projs, strict=False):
        click.echo(f"  facets {list(r.facets)}: whole region {len(p.A)} facets, {len(p.vertices)} vertices "
                   f"({p.lps} LPs)")
    if plot_path:
        click.echo(f"wrote {plot_path}")


def _regions_icr(obj: str, from_path: str | None, keep: float, fingers: int, mu: float, pyramid: int,
                 as_json: bool, plot_path: str | None, html_path: str | None,
                 finger: tuple[Any, ...]) -> None:
    """``regions --method icr``: grow certified regions around a grasp."""
    from .icr import icr

    o = _load(obj)
    size = _finger_size(o, *finger)  # the regions (and the grasp they grow from) keep the finger clearance
    if from_path is not None:
        grasp: Any = _one_grasp(from_path, parsed=False)
        source = from_path
    elif mu == 0:
        from .synthesis import grip

        grasp = grip(o, "minimal", finger_radius=size.radius, clearance=size.clearance)
        source = f"a minimal {grasp.fingers}-finger frictionless grip"
    else:
        from .synthesis import plan

        grasp = plan(o, fingers, mu, top=1, cone=f"pyramid:{pyramid}", finger_radius=size.radius,
                     clearance=size.clearance).best
        source = f"the planner's best {fingers}-finger grasp (epsilon {grasp.epsilon:.4g})"
    res = icr(o, grasp, mu=mu, keep=keep, cone=f"pyramid:{pyramid}", finger_radius=size.radius,
              clearance=size.clearance)
    doc = {"object": obj, **res.to_dict(), "source": source}
    if plot_path is not None:
        from .viz.results import plot_icr

        plot_icr(o, res, path=plot_path, title=f"{_short_name(obj)}: independent contact regions, "
                 f"{100 * res.fraction:.2g}% of the surface")
    _write_view(o, doc, html_path)
    if as_json:
        _echo_json(doc)
        return
    unit = "area" if res.dimension == 3 else "length"
    click.echo(f"{obj}: {len(res.regions)} independent contact regions around {source}, mu {mu} "
               f"({res.seconds:.2f} s)")
    for r in res.regions:
        kind = "faces" if res.dimension == 3 else "edges"
        click.echo(f"  contact {r.contact}: {len(r.faces)} {kind}, {unit} {r.measure:.4g}, g {r.g:.3f}, "
                   f"around {_short(r.point.tolist())}")
    click.echo(f"  {res.statement}")
    if plot_path:
        click.echo(f"wrote {plot_path}")


@cli.command("dataset")
@click.argument("inputs", nargs=-1, required=True, metavar="INPUTS...")
@click.option("--out", "out_dir", required=True, metavar="DIR", type=_FOLDER,
              help="The dataset folder (Parquet tables).")
@click.option("--tasks", default="grips,plan:3,antipodal", show_default=True,
              help="Comma-separated: grips, minimal, plan:K, antipodal, poses, relabel, hand:NAME, verify.")
@click.option("--gripper", default="franka", show_default=True, help="The gripper of the poses task.")
@click.option("--units", type=click.Choice(["m", "cm", "mm", "in"]), default=None, help=_UNITS_HELP)
@click.option("--scale", type=_Real(0.0, 1e12, lo_open=True), default=1.0, metavar="S",
              help="Multiply every object's coordinates by S (after --units).")
@click.option("--mu", type=_MU, default=0.5, show_default=True, help="Friction of plans and pairs.")
@click.option("--top", type=_COUNT, default=5, show_default=True, help="Grasps kept per planning task.")
@click.option("--evaluations", type=_COUNT, default=1000, show_default=True,
              help="Grasps scored per planning task (deterministic).")
@click.option("--budget", type=_SECONDS, default=None,
              help="A cap in seconds per planning task (results then depend on the machine's load).")
@click.option("--time-limit", type=_SECONDS, default=120.0, show_default=True, help="Seconds per object.")
@click.option("--negatives", type=click.IntRange(0, 100), default=0, show_default=True, metavar="R",
              help="Failing grasps kept per positive, each with its reason (near misses and random ones).")
@click.option("--table", "table", default=None, metavar="SPEC", help=_TABLE_HELP)
@click.option("--relabel", "relabel_src", default=None, metavar="FORMAT:PATH",
              help="For the relabel task: another dataset's grasp file, or a folder of them named like the "
              "objects (formats: polydactyl formats).")
@click.option("--hand", default=None, metavar="HAND",
              help="For the relabel task on hand configurations: their hand (a built-in name or an "
              "MJCF/URDF).")
@click.option("--robust", type=click.IntRange(0, 10_000), default=0, show_default=True, metavar="N",
              help="Robustness labels from N perturbations per positive (robust epsilon, certified "
              "tolerances); 0: none.")
@click.option("--workers", type=click.IntRange(1, 1024), default=None,
              help="Local processes [default: all cores].")
@click.option("--scheduler", default=None, metavar="tcp://HOST:PORT",
              help="Run on an existing Dask distributed cluster instead.")
@click.option("--resume", is_flag=True, help="Continue a dataset: skip objects already finished.")
@click.option("--json", "as_json", is_flag=True, help="Print the run's summary as JSON.")
def dataset_cmd(inputs: tuple[str, ...], out_dir: str, tasks: str, gripper: str, units: str | None,
                scale: float, mu: float, top: int,
                evaluations: int, budget: float | None, time_limit: float, negatives: int,
                table: str | None, relabel_src: str | None, hand: str | None, robust: int,
                workers: int | None,
                scheduler: str | None, resume: bool,
                as_json: bool) -> None:
    """Label objects (files, folders, globs) into a resumable Parquet grasp dataset.

    Needs the scale extra (pip install 'polydactyl[scale]'); see docs/datasets.md for the tables.
    """
    from .dataset import DatasetOptions, build_dataset

    if workers is not None and scheduler is not None:
        raise click.UsageError("--workers and --scheduler exclude each other")
    opts = DatasetOptions(tasks=tuple(t.strip() for t in tasks.split(",") if t.strip()), mu=mu, top=top,
                          evaluations=evaluations, budget=budget, time_limit=time_limit, gripper=gripper,
                          units=units, scale=scale, negatives=negatives, robust=robust, table=table,
                          relabel=relabel_src, hand=hand)
    summary = build_dataset(inputs, out_dir, opts, workers=workers, scheduler=scheduler, resume=resume)
    if as_json:
        _echo_json(summary.to_dict())
        return
    click.echo(f"{summary.out}: {summary.objects} objects: {summary.done} labelled, {summary.skipped} "
               f"already done, {summary.failed} failed; {summary.failed_tasks} failed tasks; "
               f"{summary.grasps} grasps in {summary.seconds:.1f} s")
    if summary.task_seconds:
        click.echo("  worker time by task: "
                   + ", ".join(f"{k} {v:.3g} s" for k, v in summary.task_seconds.items()))
    if summary.task_failures:
        click.echo("  failed tasks: " + ", ".join(f"{k} {v}" for k, v in summary.task_failures.items())
                   + " (each object's task_errors column says why)")
    for f in summary.failures[:10]:
        click.echo(f"  failed: {f['path']}: {f['error']}")
    if len(summary.failures) > 10:
        click.echo(f"  ... and {len(summary.failures) - 10} more (see {summary.out}/failures/)")


@cli.command("formats")
@click.option("--json", "as_json", is_flag=True, help="Print the registry as JSON.")
def formats_cmd(as_json: bool) -> None:
    """The grasp file formats polydactyl reads and writes, with their frames and sources."""
    from .formats import REGISTRY

    if as_json:
        _echo_json({k: c.to_dict() for k, c in REGISTRY.items()})
        return
    for c in REGISTRY.values():
        click.echo(f"{c.name} ({c.kind.replace('_', '-')})\n  source  {c.source}\n  files   {c.files}\n"
                   f"  frame   {c.frame}\n  scale   {c.scale}\n  object  {c.object_pose}")


@cli.command("convert")
@click.argument("src", metavar="IN")
@click.argument("dst", metavar="OUT")
@click.option("--from", "from_fmt", required=True, metavar="FORMAT", help="IN's format (polydactyl formats).")
@click.option("--to", "to_fmt", required=True, metavar="FORMAT", help="OUT's format.")
@click.option("--gripper", default="franka", show_default=True,
              help="The parallel-jaw gripper of the poses (its TCP offset places the frames).")
@click.option("--object-pose", default=None, metavar="16 NUMBERS",
              help="GraspNet-1Billion: the object's 4x4 pose in the file's camera frame, row-major, commas.")
@click.option("--joint-names", default=None, metavar="A,B,...",
              help="Hand formats whose files name no joints (DexGraspBench): the joints' names, in order.")
def convert_cmd(src: str, dst: str, from_fmt: str, to_fmt: str, gripper: str, object_pose: str | None,
                joint_names: str | None) -> None:
    """Convert a grasp file between dataset formats (the same physical grasps, each format's frame)."""
    from .formats import convert

    pose = None
    if object_pose is not None:
        try:
            pose = np.array([float(x) for x in object_pose.split(",")]).reshape(4, 4)
        except ValueError:
            raise PolydactylError("--object-pose takes 16 comma-separated numbers (row-major 4x4)") from None
    names = [x.strip() for x in joint_names.split(",")] if joint_names else None
    n = convert(src, dst, from_fmt, to_fmt, gripper=gripper, object_pose=pose, joint_names=names)
    click.echo(f"wrote {n} grasps to {dst} ({from_fmt} -> {to_fmt})")


@cli.command("relabel")
@click.argument("grasps", metavar="GRASPS")
@click.option("--format", "fmt", required=True, metavar="FORMAT",
              help="GRASPS's format (polydactyl formats).")
@click.option("--object", "obj", required=True, metavar="OBJECT", help="The object the grasps are of.")
@click.option("--out", "out_dir", required=True, metavar="DIR", type=_FOLDER, help="The dataset folder.")
@click.option("--gripper", default="franka", show_default=True, help="The parallel-jaw gripper of the poses.")
@click.option("--hand", default=None, metavar="HAND",
              help="The hand of hand configurations (DexGraspNet, DexGraspBench): a built-in name or an "
              "MJCF/URDF.")
@click.option("--mu", type=_MU, default=0.5, show_default=True, help="Friction of the certification.")
@click.option("--units", type=click.Choice(["m", "cm", "mm", "in"]), default=None, help=_UNITS_HELP)
@click.option("--scale", type=_Real(0.0, 1e12, lo_open=True), default=None, metavar="S",
              help="Multiply the object's coordinates by S [default: the grasp file's object scale].")
@click.option("--robust", type=click.IntRange(0, 10_000), default=0, show_default=True, metavar="N",
              help="Robustness labels from N perturbations per certified grasp.")
@click.option("--json", "as_json", is_flag=True, help="Print the run's summary as JSON.")
def relabel_cmd(grasps: str, fmt: str, obj: str, out_dir: str, gripper: str, hand: str | None, mu: float,
                units: str | None, scale: float | None, robust: int, as_json: bool) -> None:
    """Certify another dataset's grasps of OBJECT into a polydactyl dataset (Parquet).

    Each pose is placed open on the mesh, checked for collision and closed along its line of action until
    both pads touch; the two contacts are then decided (force closure, epsilon), like polydactyl's own poses.
    Hand configurations (with --hand) are posed with the hand itself: the links within 2 mm of the object
    make the contacts, decided the same way, with the penetration and the joint limits checked.
    """
    from .dataset import DatasetOptions, build_dataset
    from .formats import read_grasps

    if scale is None:
        g = read_grasps(grasps, fmt, gripper=gripper)
        scale = float(g.object_scale)
    opts = DatasetOptions(tasks=("relabel",), relabel=f"{fmt}:{grasps}", gripper=gripper, mu=mu, units=units,
                          scale=scale, robust=robust, hand=hand)
    summary = build_dataset([obj], out_dir, opts, workers=1)
    if as_json:
        _echo_json(summary.to_dict())
        return
    click.echo(f"{summary.out}: {summary.grasps} grasps relabelled in {summary.seconds:.1f} s "
               f"({summary.failed} failed objects; read it with polydactyl.dataset.read_dataset)")
    for f in summary.failures[:3]:
        click.echo(f"  failed: {f['path']}: {f['error']}")


def _read_grasps(path: str) -> list[Any]:
    """Every grasp of a document of any kind a command writes, as dicts.

    A grasp, plan results, JSON lines, poses or a dataset row (:data:`polydactyl.io.GRASP_DOCUMENT_KINDS`).
    """
    from .io import read_grasp_dicts

    return read_grasp_dicts(path)


def _one_grasp(path: str, normals_optional: bool = False, *, parsed: bool = True) -> Any:
    """The grasp of ``path`` for a command that takes one.

    The first (a plan's best) when the document holds several, said on stderr. ``parsed=False`` gives the
    document's dict instead of a validated :class:`~polydactyl.io.GraspDocument`.
    """
    from .io import parse_grasp

    docs = _read_grasps(path)
    if len(docs) > 1:
        _warn([f"{path} holds {len(docs)} grasps; using the first (a plan's best); verify takes them all"])
    return parse_grasp(docs[0], path, normals_optional=normals_optional) if parsed else docs[0]


@cli.command("verify")
@click.argument("obj", metavar="OBJECT")
@_object_options
@click.argument("grasp_path", metavar="GRASP.json | GRASPS.jsonl")
@click.option("--model", type=click.Choice(["frictionless", "hard", "soft"]), default=None,
              help="Contact model (MuJoCo condim 1 / 3 / 4) [default: as the grasp says].")
@click.option("--mu", type=_MU, default=None, help="Friction coefficient (overrides the grasp's).")
@click.option("--gravity", is_flag=True, help="Gravity along -z (off by default).")
@click.option("--preload", type=_Real(0.0, 1e6, lo_open=True), default=5.0, show_default=True,
              help="Mean finger preload, N.")
@click.option("--workers", type=click.IntRange(1, 1024), default=None,
              help="Processes for a batch [default: all cores].")
@click.option("--seed", type=click.IntRange(0, 2**32 - 1), default=0, show_default=True,
              help="Seed of the random load directions.")
@click.option("--hand", default=None,
              help="Replay a hand grasp (polydactyl grasp --hand ... --json) with this hand in MuJoCo "
                   "[default: the hand the document names].")
@click.option("--index", type=click.IntRange(0, None), default=None,
              help="With a hand-grasp document, verify only this grasp [default: all].")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
def verify_cmd(obj: str, grasp_path: str, model: str | None, mu: float | None, gravity: bool, preload: float,
               workers: int | None, seed: int, hand: str | None, index: int | None, as_json: bool) -> None:
    """Verify grasps on OBJECT in MuJoCo: spring fingertips, balanced preloads, a ladder of loads.

    Needs the physics extra (pip install 'polydactyl[physics]'). A JSON-lines file (or a plan result) is
    verified as a batch in a process pool, with progress on stderr. A hand-grasp document (from polydactyl
    grasp --hand) is replayed with the hand itself: pregrasp, grasp, squeeze, then the object's weight along
    +-x, +-y, +-z (docs/hands.md).
    """
    from .physics import PhysicsSettings, verify, verify_many

    hand_doc = _hand_grasp_document(grasp_path)
    if hand_doc is not None or hand is not None:
        _verify_hand_cmd(obj, grasp_path, hand_doc, hand, index, mu, as_json)
        return

    settings = PhysicsSettings(preload=preload, gravity=gravity)
    docs = _read_grasps(grasp_path)
    kw: dict[str, Any] = {"settings": settings, "model": model, "mu": mu, "seed": seed}
    from .units import physics_size_warnings

    target: Any = _load(obj)
    _warn(physics_size_warnings(target))
    if len(docs) == 1:
        v = verify(target, docs[0], **kw)
        if as_json:
            _echo_json({"object": obj, "grasp": grasp_path, **v.to_dict()})
            return
        c = v.counts()
        click.echo(f"{obj}: {'HOLDS' if v.holds else 'DOES NOT HOLD'} ({v.model} contacts, "
                   f"{len(v.preloads)} fingers, settled {v.settled}, {v.seconds:.2f} s)")
        click.echo(f"  {len(v.directions)} directions x loads {_short(v.magnitudes.tolist())} N: "
                   f"{c['held']} held, {c['soft']} soft, {c['escaped']} escaped")
        click.echo(f"  weakest direction holds up to {float(v.strength.min()):.3g} N; largest displacement "
                   f"at the smallest load {float(v.displacement[:, 0].max()) * 1e6:.3g} um")
        return
    res = verify_many(target, docs, workers=workers, progress=True, **kw)
    held = sum(1 for r in res if r["ok"] and r["result"]["holds"])
    failed = sum(1 for r in res if not r["ok"])
    if as_json:
        _echo_json({"object": obj, "grasps": grasp_path, "holds": held, "failed": failed, "results": res})
        return
    click.echo(f"{obj}: {held} of {len(res)} grasps hold ({failed} could not be verified)")
    for i, r in enumerate(res):
        if r["ok"]:
            c = r["result"]["counts"]
            click.echo(f"  #{i + 1}: {'holds' if r['result']['holds'] else 'fails'}  {c['held']} held, "
                       f"{c['soft']} soft, {c['escaped']} escaped")
        else:
            click.echo(f"  #{i + 1}: error: {r['error']}")


def _hand_grasp_document(path: str) -> dict[str, Any] | None:
    """The JSON document at ``path`` if it holds hand grasps (palm poses and joints), else None."""
    if not path.endswith(".json"):
        return None
    try:
        with open(path) as fh:
            doc = json.load(fh)
    except (OSError, ValueError):
        return None  # the grasp readers give the precise error
    gs = doc.get("grasps") if isinstance(doc, dict) else None
    if isinstance(gs, list) and gs and isinstance(gs[0], dict) and "palm_pose" in gs[0]:
        return doc
    return None


def _verify_hand_cmd(obj: str, path: str, doc: dict[str, Any] | None, hand: str | None, index: int | None,
                     mu: float | None, as_json: bool) -> None:
    from .physics import verify_hand

    if doc is None:
        raise InvalidInputError(
            f"{path} is not a hand-grasp document (polydactyl grasp OBJECT --hand NAME --json writes one); "
            "--hand replays hand grasps")
    target: Any = _load(obj)
    n = len(doc["grasps"])
    which = range(n) if index is None else [index]
    if index is not None and index >= n:
        raise InvalidInputError(f"--index {index} is out of range: {path} holds {n} grasps")
    rows = []
    for k, i in enumerate(which):
        v = verify_hand(target, doc, hand, index=i, mu=mu)
        rows.append({"index": i, **v.to_dict()})
        if len(which) > 1:
            click.echo(f"\rverified {k + 1}/{len(which)}", err=True, nl=k + 1 == len(which))
    held = sum(r["holds"] for r in rows)
    if as_json:
        _echo_json({"object": obj, "grasps": path, "hand": rows[0]["hand"] if rows else hand,
                    "holds": held, "results": rows})
        return
    click.echo(f"{obj}: {held} of {len(rows)} {rows[0]['hand'] if rows else ''} grasps hold (the object's "
               "weight along +-x, +-y, +-z, hand under position control)")
    for r in rows:
        failed = [d["direction"] for d in r["directions"] if not d["held"]]
        worst = max(d["displacement"] for d in r["directions"])
        click.echo(f"  #{r['index']}: {'holds' if r['holds'] else 'fails ' + ','.join(failed)}; largest "
                   f"displacement {worst * 1e3:.3g} mm, penetration {r['penetration'] * 1e3:.3g} mm, "
                   f"touching {len(r['touching'])} links")


@cli.command("hands")
@click.argument("name", required=False, default=None)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
def hands_cmd(name: str | None, as_json: bool) -> None:
    """The built-in kinematic hands, or one hand's joints, couplings and fingertips (NAME or an MJCF/URDF).

    Built-in hands are MuJoCo models found in installed wheels (the hands extra); nothing is downloaded.
    """
    from .hands import BUILTIN_HANDS, load_hand
    from .hands.model import builtin_path

    if name is None:
        rows = []
        for n, b in BUILTIN_HANDS.items():
            try:
                path: str | None = builtin_path(n)
            except PolydactylError:
                path = None
            rows.append({"name": n, "source": b.source, "installed": path is not None, "path": path,
                         "install": b.pip})
        if as_json:
            _echo_json({"hands": rows})
            return
        for r in rows:
            state = "installed" if r["installed"] else f"not installed: pip install '{r['install']}'"
            click.echo(f"{r['name']:8s} {r['source']} ({state})")
        return
    h = load_hand(name)
    if as_json:
        _echo_json(h.to_dict())
        return
    click.echo(f"{h.name}: {h.n_joints} joints, {h.to_dict()['degrees_of_freedom']} independent, "
               f"{len(h.actuators)} actuators, fingertips {', '.join(h.fingertips)} (palm {h.palm})")
    for w in h.warnings:
        click.echo(f"  warning: {w}")


@cli.command("grasp")
@click.argument("obj", metavar="OBJECT")
@_object_options
@click.option("--hand", default="inspire", show_default=True,
              help="inspire, fourier, jaco3, shadow, or an MJCF/URDF file (see docs/hands.md).")
@click.option("--mu", type=_MU, default=0.5, show_default=True, help="Friction of the fingertips.")
@click.option("--fingers", type=click.IntRange(3, 5), default=3, show_default=True,
              help="Fingertips in contact (the thumb first).")
@click.option("--top", type=_COUNT, default=10, show_default=True, help="How many configurations to report.")
@click.option("--contact-sets", type=_COUNT, default=24, show_default=True,
              help="Certified contact sets to try.")
@click.option("--contacts", type=click.Choice(["hand", "planner"]), default="hand", show_default=True,
              help="Contact sets shaped like the hand's grasp, or the planner's best by epsilon.")
@click.option("--seed", type=int, default=0, show_default=True, help="Random seed (deterministic results).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
@click.option("--plot", "plot_path", default=None, metavar="FILE", type=_FIGURE,
              help="Draw the best grasp: the hand's meshes, the contacts made and their cones.")
@_html_option
def grasp_cmd(obj: str, hand: str, mu: float, fingers: int, top: int, contact_sets: int, contacts: str,
              seed: int, as_json: bool, plot_path: str | None, html_path: str | None) -> None:
    """Hand configurations (palm pose and joint angles) that make certified grasps on OBJECT.

    OBJECT at its real size (metres). Every configuration has its fingertips on the surface, no link
    inside the object or another link (1 mm), its joints within limits and couplings, and the contacts it
    makes certified force closure with the fingertips' friction; with pregrasp and squeeze joint targets.
    """
    from .hands import hand_grasps

    o = _load(obj)
    res = hand_grasps(o, hand, mu=mu, fingers=fingers, top=top, contact_sets=contact_sets, contacts=contacts,
                      seed=seed)
    if (plot_path or html_path) and not len(res):
        _warn([f"no configuration of {res.hand.name} was found on {obj}: nothing to draw"])
    elif plot_path is not None:
        from .viz.hands import plot_hand_grasp

        plot_hand_grasp(o if hasattr(o, "faces") else o.to_mesh(3), res, plot_path)
        click.echo(f"wrote {plot_path}", err=True)
    if html_path is not None and len(res):
        _write_view(o, {**res.to_dict(), "object": obj}, html_path)
    if as_json:
        _echo_json({**res.to_dict(), "object": obj})
        return
    click.echo(f"{obj}: {len(res)} configurations of {res.hand.name} ({', '.join(res.fingers)}) from "
               f"{res.contact_sets} certified contact sets, {res.attempts} attempts, {res.seconds:.2f} s")
    refused = {k: v for k, v in res.rejected.items() if v}
    if refused:
        click.echo("  refused: " + ", ".join(f"{v} {k.replace('_', ' ')}" for k, v in refused.items()))
    for i, g in enumerate(res.grasps):
        click.echo(f"  #{i + 1}: epsilon {g.epsilon:.4g}  palm at {_short(g.palm_pose[:3, 3].tolist())}  "
                   f"penetration {g.penetration * 1000:.2g} mm  tips within "
                   f"{float(g.tip_distance.max()) * 1000:.2g} mm")


@cli.command("poses")
@click.argument("obj", metavar="OBJECT")
@_object_options
@click.option("--gripper", default="franka", show_default=True,
              help="franka, robotiq_2f85, hand3, or a spec JSON file (see docs/grippers.md).")
@click.option("--mu", type=_MU, default=0.5, show_default=True, help="Friction coefficient.")
@click.option("--top", type=_COUNT, default=10, show_default=True, help="How many poses to report.")
@click.option("--angles", type=click.IntRange(1, 360), default=24, show_default=True,
              help="Approach directions per chord.")
@click.option("--geometry", type=click.Choice(["boxes", "model"]), default="boxes", show_default=True,
              help="What collides: the spec's boxes, or the gripper's own MJCF geometry (franka: robosuite's "
                   "Panda; the hands extra).")
@click.option("--shake", is_flag=True, help="Shake-test the reported poses in MuJoCo (the physics extra).")
@click.option("--table", "table", default=None, metavar="SPEC", help=_TABLE_HELP)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document on stdout.")
@click.option("--plot", "plot_path", default=None, metavar="FILE", type=_FIGURE,
              help="Draw the best poses (PNG, SVG, PDF).")
@_html_option
def poses_cmd(obj: str, gripper: str, mu: float, top: int, angles: int, geometry: str, shake: bool,
              table: str | None, as_json: bool, plot_path: str | None, html_path: str | None) -> None:
    """Collision-free gripper poses on OBJECT (a mesh or URDF at its real size, in metres).

    Parallel jaws: poses from the exact antipodal face pairs, the approach swept about each chord, checked
    free of collision (FCL; the grippers extra), ranked by epsilon x robustness to 5 mm / 5 degree pose
    errors. A hand spec (kind "hand"): palm poses from which every fingertip reaches the planner's contacts.
    """
    from .grippers import GripperSpec, gripper_poses, hand_poses, load_gripper
    from .units import size_warnings

    g = load_gripper(gripper)
    o = _load(obj)
    warned = _warn(size_warnings(o, g))
    if not isinstance(g, GripperSpec):
        ctx = click.get_current_context()
        given = [opt for opt, name in (("--shake", "shake"), ("--plot", "plot_path"), ("--angles", "angles"),
                                       ("--geometry", "geometry"))
                 if ctx.get_parameter_source(name) not in (None, click.core.ParameterSource.DEFAULT)]
        if given:
            raise click.UsageError(
                f"{', '.join(given)} {'apply' if len(given) > 1 else 'applies'} only to parallel-jaw "
                f"grippers; {g.name} is a hand (palm poses: the shake test closes two jaws, the figure and "
                "--angles sweep a jaw chord); drop "
                f"{'them' if len(given) > 1 else 'it'}, or use --html to see the hand's poses")
        from .table import table_for

        tab = table_for(o, table)
        hp = hand_poses(o, g, mu=mu, table=tab)
        doc = {"object": obj, **hp.to_dict(), "warnings": warned,
               **({} if tab is None else {"table": tab.to_dict()})}
        doc["poses"] = doc["poses"][:top]
        _write_view(o, doc, html_path)
        if as_json:
            _echo_json(doc)
            return
        click.echo(f"{obj}: {len(hp)} palm poses for {g.name} ({g.fingers} fingertips, reach {g.reach:g} m) "
                   f"over {hp.grasps_reached} of {hp.grasps} planned grasps, {hp.seconds:.2f} s")
        for i, hpose in enumerate(hp.poses[:top]):
            # the palm's x axis too: poses differing only by the roll about the approach are distinct
            click.echo(f"  #{i + 1}: palm at {_short(hpose.pose[:3, 3].tolist())}  approach "
                       f"{_short(hpose.pose[:3, 2].tolist())}  palm x {_short(hpose.pose[:3, 0].tolist())}  "
                       f"epsilon {hpose.epsilon:.4g}")
        return
    res = gripper_poses(o, g, mu=mu, top=top, angles=angles, table=table, geometry=geometry)
    shaken: list[Any] = []
    if shake:
        from .physics import shake_test

        shaken = [shake_test(o, p, g, mu=mu, geometry=geometry) for p in res.poses]
    if plot_path:
        from .viz.grippers import plot_gripper_poses

        plot_gripper_poses(o, res, g, plot_path, n=len(res.poses))  # every reported pose (--top)
    _write_view(o, {"object": obj, **res.to_dict()}, html_path)
    if as_json:
        doc = {"object": obj, **res.to_dict(), "warnings": warned}
        if shaken:
            for d, r in zip(doc["poses"], shaken, strict=True):
                d["shake"] = r.to_dict()
        _echo_json(doc)
        return
    click.echo(f"{obj}: {res.collision_free} collision-free {g.name} poses from {res.chords} antipodal "
               f"chords ({res.checked} checked) in {res.seconds:.2f} s; best {len(res)}:")
    for i, p in enumerate(res.poses):
        extra = f"  shake {'held' if shaken[i].held else 'lost at ' + shaken[i].stage}" if shaken else ""
        click.echo(f"  #{i + 1}: width {p.width * 1000:.1f} mm  quality {p.quality:.4g} "
                   f"(epsilon {p.epsilon:.4g}, robustness {p.robustness:.2f})  "
                   f"TCP {_short(p.pose[:3, 3].tolist())}  approach {_short(p.pose[:3, 2].tolist())}{extra}")
    if plot_path:
        click.echo(f"wrote {plot_path}")


def _warn(lines: list[str]) -> list[str]:
    """Print each warning as one line on stderr; return them (for the JSON document's ``warnings``)."""
    for line in lines:
        click.echo(f"polydactyl: warning: {line}", err=True)
    return lines


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _on_sigterm(signum: int, frame: Any) -> None:
    raise SystemExit(128 + signum)  # unwinds, so half-written outputs are removed


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit code (0 ok, 2 user error, 1 internal error).

    Every :class:`~polydactyl.errors.PolydactylError`, usage error, file-system error, undecodable or
    too deeply nested input and memory exhaustion prints one line ``polydactyl: error: ...`` and exits 2;
    anything else is a bug: one line, a request to report it, exit 1 (``--debug`` shows the traceback).
    """
    import os
    import signal

    args = sys.argv[1:] if argv is None else list(argv)
    debug = "--debug" in args
    os.environ.setdefault("MPLBACKEND", "Agg")  # figures are files: no window, whatever the platform
    old = None
    try:
        old = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:  # not the main thread (a test runner, an embedding application)
        old = None
    try:
        cli.main(args=args, prog_name="polydactyl", standalone_mode=False)
    except PolydactylError as exc:
        click.echo(f"polydactyl: error: {_one_line(exc)}", err=True)
        return 2
    except click.exceptions.Exit as exc:
        return int(exc.exit_code)
    except click.ClickException as exc:
        msg = exc.format_message().strip().splitlines()[0] if exc.format_message() else str(exc)
        click.echo(f"polydactyl: error: {msg}", err=True)
        return 2
    except click.exceptions.Abort:
        click.echo("polydactyl: aborted", err=True)
        return 130
    except UnicodeDecodeError as exc:
        click.echo(f"polydactyl: error: an input file is not UTF-8 text ({exc.reason} at byte {exc.start}); "
                   "give a file in the documented format", err=True)
        return 2
    except json.JSONDecodeError as exc:
        click.echo(f"polydactyl: error: an input file is not valid JSON ({exc.msg}, line {exc.lineno})",
                   err=True)
        return 2
    except RecursionError:
        click.echo("polydactyl: error: an input is nested too deeply to read (more than ~900 levels); "
                   "give a file in the documented format", err=True)
        return 2
    except MemoryError:
        click.echo("polydactyl: error: out of memory; the input is too large for this machine (reduce its "
                   "size or the resolution asked for)", err=True)
        return 2
    except OSError as exc:
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        click.echo(f"polydactyl: error: {where}{exc.strerror or _one_line(exc)}", err=True)
        return 2
    except KeyboardInterrupt:
        click.echo("polydactyl: interrupted", err=True)
        return 130
    except Exception as exc:  # a bug: say so in one line
        if debug:
            import traceback

            traceback.print_exc()
        click.echo(f"polydactyl: internal error: {type(exc).__name__}: {_one_line(exc)}", err=True)
        click.echo("  this is a bug in polydactyl; please report it with the command line"
                   + ("" if debug else " and the output of the same command with --debug"), err=True)
        return 1
    finally:
        if old is not None:
            signal.signal(signal.SIGTERM, old)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
