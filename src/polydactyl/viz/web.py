"""Interactive views: one self-contained HTML page per result (plotly, its JavaScript inlined; no network).

:func:`view` draws an object (mesh, polygon, smooth curve or surface) with what a command computed on it:
contacts, friction cones and contact forces; Ponce et al.'s region patches; antipodal chords;
concurrent-normal triples; enclosing triangles; gripper poses; and plays finger gaits and groping
trajectories as animations. The page turns, zooms and pans in any browser and needs the ``viz`` extra
(``pip install 'polydactyl[viz]'``).

What is drawn comes from a result's JSON document (the ``--json`` output of the command that made it), so
``polydactyl view OBJECT RESULT.json`` and ``polydactyl.viz.view(obj, result)`` draw the same page.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from .._output import short_name
from .._typing import FloatArray
from ..errors import InvalidInputError, MissingDependencyError

__all__ = ["VIEW_KINDS", "view", "write_html"]

VIEW_KINDS = ("grasp", "grasps", "regions", "icr", "pairs", "concurrent", "triangle", "groping", "jaws",
              "gait", "poses", "object")
"""The kinds of result a page can show (:func:`result_kind` tells which one a document is)."""

_OBJECT = "#b9c2cc"
_EDGE = "#4d5866"
_COLORS = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf",
           "#bcbd22", "#7f7f7f"]


def _go() -> Any:
    try:
        import plotly.graph_objects as go
    except ImportError:
        raise MissingDependencyError(
            "interactive views need plotly: pip install 'polydactyl[viz]' (or pip install plotly)"
        ) from None
    return go


def _document(result: Any) -> Any:
    if result is None or isinstance(result, (dict, list, tuple)):
        return result
    if hasattr(result, "to_dict"):
        return result.to_dict()
    raise InvalidInputError(
        f"cannot view a {type(result).__name__}: give a result with to_dict() or its JSON document (a dict)"
    )


def result_kind(doc: Any) -> str:
    """Which of :data:`VIEW_KINDS` a result document is (``object`` for None).

    Raises
    ------
    InvalidInputError
        A document none of the commands writes.
    """
    if doc is None:
        return "object"
    if isinstance(doc, (list, tuple)):
        if doc and all(isinstance(d, dict) and "concurrency" in d for d in doc):
            return "concurrent"
        raise InvalidInputError("a list can be viewed only as concurrent-normal triples "
                                "(`polydactyl concurrent --family N --json`)")
    if not isinstance(doc, dict):
        raise InvalidInputError(f"a result document must be a JSON object, got {type(doc).__name__}")
    if "states" in doc:
        return "gait"
    if "trajectory" in doc and isinstance(doc.get("final"), dict):
        return "groping" if "triangle" in doc["final"] else "jaws"
    if "poses" in doc:
        return "poses"
    gs = doc.get("grasps")
    if isinstance(gs, list) and gs and isinstance(gs[0], dict) and "palm_pose" in gs[0]:
        return "hand"
    if doc.get("method") == "icr" and "regions" in doc:
        return "icr"
    if "results" in doc:
        rs = doc["results"]
        return "regions" if rs and "patches" in rs[0] or "stats" in doc else "grasps"
    if "pairs" in doc:
        return "pairs"
    if "concurrency" in doc and "points" in doc:
        return "concurrent"
    if "midpoints" in doc and "vertices" in doc:
        return "triangle"
    if "contacts" in doc:
        return "grasp"
    raise InvalidInputError(
        "not a result polydactyl can draw: expected a grasp document (contacts) or the --json output of "
        "grip, plan, antipodal, concurrent, regions, triangle, grope, gait or poses"
    )


class _Page:
    """The traces of one page, in 2D (``Scatter``) or 3D (``Scatter3d``, ``Mesh3d``, ``Cone``)."""

    def __init__(self, dimension: int, size: float) -> None:
        self.go = _go()
        self.dim = dimension
        self.size = size if size > 0 and math.isfinite(size) else 1.0
        self.traces: list[Any] = []
        self.legend: set[str] = set()
        self.ranges: tuple[list[float], list[float]] | None = None  # fixed axes (animations)

    def _show(self, group: str) -> bool:
        first = group not in self.legend
        self.legend.add(group)
        return first

    # ---- geometry
    def outline(self, xy: FloatArray, name: str = "object") -> None:
        c = np.vstack([xy, xy[:1]])
        self.traces.append(self.go.Scatter(x=c[:, 0], y=c[:, 1], mode="lines", fill="toself", name=name,
                                           fillcolor=_OBJECT, line={"color": _EDGE, "width": 1.5}))

    def mesh(self, V: FloatArray, F: Any, name: str = "object", opacity: float = 0.55) -> None:
        F = np.asarray(F)
        self.traces.append(self.go.Mesh3d(
            x=V[:, 0], y=V[:, 1], z=V[:, 2], i=F[:, 0], j=F[:, 1], k=F[:, 2], name=name, color=_OBJECT,
            opacity=opacity, flatshading=True, showlegend=True, hoverinfo="skip",
            lighting={"ambient": 0.55, "diffuse": 0.8, "specular": 0.1}))

    def table(self, up: Any, height: float, centre: Any) -> None:
        """The support plane ``up . x = height``: a square (a segment in 2D) under ``centre``."""
        u = np.asarray(up, dtype=float)
        u = u / np.linalg.norm(u)
        c = np.asarray(centre, dtype=float)
        foot = c - (c @ u - float(height)) * u
        half = 1.25 * self.size
        if self.dim == 2:
            t = np.array([-u[1], u[0]])
            ends = np.array([foot - half * t, foot + half * t])
            self.traces.append(self.go.Scatter(x=ends[:, 0], y=ends[:, 1], mode="lines", name="table",
                                               line={"color": "#8c7b6b", "width": 4}))
            return
        a = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        e1 = a - (a @ u) * u
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(u, e1)
        C = np.array([foot + half * (s1 * e1 + s2 * e2) for s1, s2 in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
        self.traces.append(self.go.Mesh3d(x=C[:, 0], y=C[:, 1], z=C[:, 2], i=[0, 0], j=[1, 2], k=[2, 3],
                                          name="table", color="#8c7b6b", opacity=0.35, showlegend=True,
                                          hoverinfo="name"))

    def points(self, P: FloatArray, name: str, color: str, size: float = 7, symbol: str = "circle",
               text: Sequence[str] | None = None) -> None:
        P = np.atleast_2d(np.asarray(P, dtype=float))
        kw: dict[str, Any] = {"mode": "markers", "name": name, "legendgroup": name,
                              "showlegend": self._show(name), "marker": {"color": color, "size": size,
                                                                         "symbol": symbol}}
        if text is not None:
            kw["text"], kw["hoverinfo"] = list(text), "text+name"
        if self.dim == 2:
            self.traces.append(self.go.Scatter(x=P[:, 0], y=P[:, 1], **kw))
        else:
            kw["marker"]["size"] = size * 0.7
            self.traces.append(self.go.Scatter3d(x=P[:, 0], y=P[:, 1], z=P[:, 2], **kw))

    def segments(self, A: FloatArray, B: FloatArray, name: str, color: str, width: float = 2,
                 dash: str | None = None) -> None:
        A, B = np.atleast_2d(A), np.atleast_2d(B)
        nan = np.full((len(A), A.shape[1]), np.nan)
        P = np.stack([A, B, nan], axis=1).reshape(-1, A.shape[1])
        line: dict[str, Any] = {"color": color, "width": width}
        if dash:
            line["dash"] = dash
        kw = {"mode": "lines", "name": name, "legendgroup": name, "showlegend": self._show(name),
              "line": line, "hoverinfo": "name"}
        if self.dim == 2:
            self.traces.append(self.go.Scatter(x=P[:, 0], y=P[:, 1], **kw))
        else:
            self.traces.append(self.go.Scatter3d(x=P[:, 0], y=P[:, 1], z=P[:, 2], **kw))

    def arrows(self, start: FloatArray, vec: FloatArray, name: str, color: str) -> None:
        """Arrows from ``start`` along ``vec`` (a shaft and a head)."""
        start, vec = np.atleast_2d(start), np.atleast_2d(vec)
        self.segments(start, start + vec, name, color, width=3)
        if self.dim == 2:
            ends, gap = start + vec, np.full(len(start), np.nan)
            self.traces.append(self.go.Scatter(
                x=np.stack([start[:, 0] + 0.8 * vec[:, 0], ends[:, 0], gap], 1).ravel(),
                y=np.stack([start[:, 1] + 0.8 * vec[:, 1], ends[:, 1], gap], 1).ravel(),
                mode="lines+markers", legendgroup=name, showlegend=False, hoverinfo="skip",
                marker={"symbol": "arrow", "angleref": "previous", "size": 11, "color": color},
                line={"color": color, "width": 3}))
        else:
            tip = start + vec
            self.traces.append(self.go.Cone(
                x=tip[:, 0], y=tip[:, 1], z=tip[:, 2], u=vec[:, 0], v=vec[:, 1], w=vec[:, 2], anchor="tip",
                sizemode="absolute", sizeref=0.035 * self.size, showscale=False, legendgroup=name,
                colorscale=[[0, color], [1, color]], hoverinfo="skip", showlegend=False))

    def cones(self, P: FloatArray, N: FloatArray, mu: FloatArray, name: str = "friction cones") -> None:
        """Friction cones of half-angle atan(mu), drawn outside the object (2D: the two edges).

        The apex is at the contact and the cone opens along the outward normal: the finger pushes inward
        along any direction of this cone.
        """
        h = 0.22 * self.size
        N = -N
        keep = mu > 0
        if not np.any(keep):
            return
        P, N, mu = P[keep], N[keep], mu[keep]
        if self.dim == 2:
            a = np.arctan(mu)
            for s in (1.0, -1.0):
                c, sn = np.cos(s * a), np.sin(s * a)
                E = np.stack([c * N[:, 0] - sn * N[:, 1], sn * N[:, 0] + c * N[:, 1]], axis=1)
                self.segments(P, P + h * E / np.cos(a)[:, None], name, "#e6a23c", width=1.5)
            return
        m = 24
        X: list[float] = []
        Y: list[float] = []
        Z: list[float] = []
        Ii: list[int] = []
        Jj: list[int] = []
        Kk: list[int] = []
        for p, n, f in zip(P, N, mu, strict=True):
            t1 = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
            t1 /= np.linalg.norm(t1)
            t2 = np.cross(n, t1)
            ang = np.linspace(0, 2 * np.pi, m, endpoint=False)
            rim = np.cos(ang)[:, None] * t1 + np.sin(ang)[:, None] * t2
            ring = p + h * (n + f * rim) / math.sqrt(1 + f * f)
            base = len(X)
            X += [p[0], *ring[:, 0]]
            Y += [p[1], *ring[:, 1]]
            Z += [p[2], *ring[:, 2]]
            for k in range(m):
                Ii.append(base)
                Jj.append(base + 1 + k)
                Kk.append(base + 1 + (k + 1) % m)
        self.traces.append(self.go.Mesh3d(x=X, y=Y, z=Z, i=Ii, j=Jj, k=Kk, color="#e6a23c", opacity=0.3,
                                          name=name, showlegend=True, hoverinfo="skip"))

    def patch(self, poly: FloatArray, name: str, color: str) -> None:
        poly = np.asarray(poly, dtype=float)
        if len(poly) <= 2 or self.dim == 2:
            self.segments(poly[:-1], poly[1:], name, color, width=8)
            return
        n = len(poly)
        self.traces.append(self.go.Mesh3d(
            x=poly[:, 0], y=poly[:, 1], z=poly[:, 2], i=[0] * (n - 2), j=list(range(1, n - 1)),
            k=list(range(2, n)), color=color, opacity=0.95, name=name, legendgroup=name,
            showlegend=self._show(name), hoverinfo="name"))

    def grasp(self, doc: dict[str, Any], label: str = "", color: str = _COLORS[0]) -> None:
        """Contacts (points, normals), friction cones and contact forces of a grasp document."""
        cs = doc.get("contacts") or []
        if not cs:
            return
        P = np.array([c["point"] for c in cs], dtype=float)
        N = np.array([c.get("normal", np.zeros(self.dim)) for c in cs], dtype=float)
        mu_default = float(doc.get("mu") or 0.0)
        mu = np.array([float(c.get("mu", mu_default) or 0.0) for c in cs])
        tag = f" ({label})" if label else ""
        self.points(P, f"contacts{tag}", color, size=9,
                    text=[f"contact {i}: mu {mu[i]:g}" for i in range(len(P))])
        self.cones(P, N, mu)
        forces = [c.get("force") for c in cs]
        if all(f is not None for f in forces):
            F = np.array([np.asarray(f, dtype=float) * n if np.ndim(f) == 0 else np.asarray(f, dtype=float)
                          for f, n in zip(forces, N, strict=True)])
            top = float(np.max(np.linalg.norm(F, axis=1))) if len(F) else 0.0
            if top > 0:
                V = F / top * 0.3 * self.size
                self.arrows(P - V, V, f"contact forces{tag}", "#2f6fd6")
        elif np.any(N):
            self.arrows(P - 0.2 * self.size * N, 0.2 * self.size * N, f"inward normals{tag}", "#2f6fd6")

    # ---- the page
    def figure(self, title: str, frames: list[Any] | None = None, frame_labels: Sequence[str] = ()) -> Any:
        go = self.go
        fig = go.Figure(data=self.traces)
        layout: dict[str, Any] = {
            "title": {"text": title, "font": {"size": 15}, "x": 0.02},
            "legend": {"itemsizing": "constant", "bgcolor": "rgba(255,255,255,0.7)"},
            "margin": {"l": 10, "r": 10, "t": 50, "b": 110 if frames else 10}, "template": "plotly_white",
            "paper_bgcolor": "white",
        }
        if self.dim == 2:
            layout["xaxis"] = {"title": "x", "zeroline": False}
            layout["yaxis"] = {"title": "y", "scaleanchor": "x", "scaleratio": 1, "zeroline": False}
            if self.ranges is not None:
                layout["xaxis"]["range"], layout["yaxis"]["range"] = self.ranges
        else:
            layout["scene"] = {"aspectmode": "data", "xaxis": {"title": "x"}, "yaxis": {"title": "y"},
                               "zaxis": {"title": "z"}}
        fig.update_layout(**layout)
        if frames:
            fig.frames = frames
            names = [f.name for f in frames]
            play = {"args": [None, {"frame": {"duration": 120, "redraw": self.dim == 3},
                                    "fromcurrent": True, "transition": {"duration": 0}}],
                    "label": "play", "method": "animate"}
            pause = {"args": [[None], {"frame": {"duration": 0, "redraw": False}, "mode": "immediate"}],
                     "label": "pause", "method": "animate"}
            fig.update_layout(
                updatemenus=[{"type": "buttons", "buttons": [play, pause], "x": 0.0, "y": -0.06,
                              "xanchor": "left", "yanchor": "top", "direction": "left"}],
                sliders=[{"active": 0, "x": 0.18, "len": 0.8, "y": -0.04, "yanchor": "top",
                          "currentvalue": {"prefix": ""},
                          "steps": [{"label": lab, "method": "animate",
                                     "args": [[nm], {"frame": {"duration": 0, "redraw": self.dim == 3},
                                                     "mode": "immediate"}]}
                                    for nm, lab in zip(names, frame_labels or names, strict=True)]}])
        return fig


def _geometry(obj: Any) -> tuple[int, FloatArray | None, Any]:
    """(dimension, vertices or outline, faces or None) of an object, for drawing."""
    from ..objects import Mesh, Polygon
    from ..objects.smooth import Curve, Surface

    if isinstance(obj, Polygon):
        return 2, np.asarray(obj.vertices, dtype=float), None
    if isinstance(obj, Curve):
        return 2, np.asarray(obj.point(np.linspace(0, obj.period, 400, endpoint=False)), dtype=float), None
    if isinstance(obj, Mesh):
        return 3, np.asarray(obj.vertices, dtype=float), np.asarray(obj.faces)
    if isinstance(obj, Surface):
        m = obj.to_mesh()
        return 3, np.asarray(m.vertices, dtype=float), np.asarray(m.faces)
    raise InvalidInputError(f"cannot draw a {type(obj).__name__}")


def _extent(*arrays: Any) -> float:
    pts = [np.asarray(a, dtype=float).reshape(-1, np.asarray(a).shape[-1]) for a in arrays if a is not None
           and np.size(a)]
    if not pts:
        return 1.0
    allp = np.concatenate(pts)
    allp = allp[np.all(np.isfinite(allp), axis=1)]
    return float(np.max(allp.max(axis=0) - allp.min(axis=0))) if len(allp) else 1.0


def _rot2(angle: float) -> FloatArray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def view(obj: Any = None, result: Any = None, *, html: str | os.PathLike[str] | None = None,
         title: str | None = None) -> Any:
    """An interactive page of ``obj`` and a result on it (a plotly figure; written as HTML with ``html``).

    Parameters
    ----------
    obj : object, spec string, path or None
        Anything :func:`polydactyl.load` takes. None for results that carry their own geometry (an enclosing
        triangle of a point set) or bare grasps.
    result : result object, dict, list or None
        A result (anything with ``to_dict()``) or its JSON document: a grasp (``contacts``), or the ``--json``
        output of ``grip``, ``plan``, ``antipodal``, ``concurrent``, ``regions``, ``triangle``, ``grope``,
        ``gait`` or ``poses``. None draws the object alone.
    html : path, optional
        Write one self-contained page (plotly's JavaScript inlined, about 5 MB; no network when viewed).
    title : str, optional

    Returns
    -------
    plotly.graph_objects.Figure

    Raises
    ------
    MissingDependencyError
        plotly is not installed (the ``viz`` extra).
    InvalidInputError
        A document none of the commands writes, or a 3D result on a 2D object (and vice versa).
    """
    _go()
    if title is not None and not isinstance(title, str):
        raise InvalidInputError(f"title must be a string, got {type(title).__name__}")
    if html is not None:
        from .._output import HTML_FORMATS, check_output

        check_output(html, HTML_FORMATS, "html")
    doc = _document(result)
    try:
        kind = result_kind(doc)
    except InvalidInputError:
        # any other document holding grasps (a dataset row, a list of grasp documents): drawn as grasps
        from ..io import grasp_documents

        try:
            grasps = grasp_documents(doc, "the document")
        except InvalidInputError:
            raise InvalidInputError("not a result polydactyl can draw: expected a grasp document (contacts), "
                                    "a dataset row, or the --json output of grip, plan, antipodal, "
                                    "concurrent, regions, triangle, grope, gait or poses") from None
        doc = grasps[0] if len(grasps) == 1 else {"results": grasps}
        kind = result_kind(doc)
    o = None
    if obj is not None:
        from ..objects import load

        o = load(obj)
    elif isinstance(doc, dict) and isinstance(doc.get("object"), str) and kind not in ("grasp", "triangle"):
        from ..objects import load

        try:
            o = load(doc["object"])
        except (InvalidInputError, OSError):
            o = None
    dim, G, F = _geometry(o) if o is not None else (_doc_dimension(doc), None, None)
    name = getattr(o, "name", None) or (doc.get("object") if isinstance(doc, dict) else None) or "object"
    pts = _doc_points(doc)
    dims = {int(a.shape[-1]) for a in pts}
    if dims - {dim}:
        raise InvalidInputError(f"a {max(dims)}D result cannot be drawn on the {dim}D object {name!r}: give "
                                "the object the result was computed on")
    for a in pts:
        if not np.all(np.isfinite(a)):
            bad = a[~np.all(np.isfinite(a), axis=1)][0]
            raise InvalidInputError(f"the {kind} document has a point with NaN or infinity ({bad.tolist()}); "
                                    "fix or drop it")
    if o is not None:
        contacts = _doc_contacts(doc)
        if len(contacts):
            from ..objects.surface_check import require_on_object

            # the same check as every command that reads a grasp for an object (looser: drawing only)
            require_on_object(o, contacts, np.full_like(contacts, np.nan), source=f"the {kind} document",
                              target=str(name), distance_tol=1e-3, angle_tol=None)
    page = _Page(dim, _extent(G, *_doc_points(doc)))
    if G is not None:
        if F is None:
            page.outline(G, short_name(str(name), 48))
        else:
            page.mesh(G, F, short_name(str(name), 48))
    if kind == "grasp":
        from ..io import parse_grasp

        parse_grasp(doc, "the grasp document", normals_optional=True)  # a clear error for a malformed one
    try:
        heading, frames, labels = _draw(page, kind, doc, o, G)
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise InvalidInputError(f"a malformed {kind} document ({type(exc).__name__}: {exc}); view the "
                                "unedited --json output of the command that made it") from None
    tab = doc.get("table") or (doc.get("settings") or {}).get("table") if isinstance(doc, dict) else None
    if isinstance(tab, dict) and "up" in tab and "height" in tab and len(tab["up"]) == dim:
        page.table(tab["up"], float(tab["height"]), o.centroid if o is not None else np.zeros(dim))
        heading += ", on its table"
    fig = page.figure(title or f"{short_name(str(name), 48)}: {heading}", frames, labels)
    if html is not None:
        write_html(fig, html)
    return fig


def _doc_dimension(doc: Any) -> int:
    for p in _doc_points(doc):
        return int(np.asarray(p).shape[-1])
    raise InvalidInputError("nothing to draw: give the object, or a result with points")


def _collect(doc: Any, pick: Any) -> list[FloatArray]:
    """Walk a document; ``pick(key, value)`` gives an array to keep, or None to look inside the value."""
    out: list[FloatArray] = []

    def walk(x: Any) -> None:
        if isinstance(x, dict):
            for k, v in x.items():
                a = pick(k, v)
                if a is not None:
                    out.append(a)
                else:
                    walk(v)
        elif isinstance(x, list):
            for v in x[:2000]:
                walk(v)

    walk(doc)
    return out


_POINT_KEYS = ("point", "points", "vertices", "triangle", "fingers", "patches", "midpoints", "concurrency",
               "contacts", "hull")


def _doc_points(doc: Any) -> list[Any]:
    """Every point array of a document (for the extent of the page)."""

    def pick(k: str, v: Any) -> FloatArray | None:
        if k not in _POINT_KEYS:
            return None
        try:
            a = np.asarray(v if k != "contacts" else [c["point"] for c in v], dtype=float)
        except (TypeError, ValueError, KeyError):
            return None
        return a.reshape(-1, a.shape[-1]) if a.ndim >= 1 and a.shape[-1] in (2, 3) and a.size else None

    return _collect(doc, pick)


def _doc_contacts(doc: Any) -> FloatArray:
    """Every contact point of a document (``contacts`` lists of grasps, plans and poses), as one array."""

    def pick(k: str, v: Any) -> FloatArray | None:
        if k != "contacts" or not isinstance(v, list) or not v:
            return None
        try:
            a = np.asarray([c["point"] if isinstance(c, dict) else c for c in v], dtype=float)
        except (TypeError, ValueError, KeyError):
            return np.empty((0, 0))
        return a if a.ndim == 2 and a.shape[1] in (2, 3) else np.empty((0, 0))

    out = [a for a in _collect(doc, pick) if a.size]
    if not out or len({a.shape[1] for a in out}) != 1:
        return np.empty((0, 3))
    return np.concatenate(out)


def _draw(page: _Page, kind: str, doc: Any, o: Any, G: Any) -> tuple[str, list[Any] | None, list[str]]:
    """Add the result's traces; return a heading and the animation frames (if any)."""
    if kind == "object":
        return "the object", None, []
    if kind == "grasp":
        page.grasp(doc)
        verdict = doc.get("force_closure")
        marg = doc.get("margin")
        extra = "" if verdict is None else f", force closure {verdict}"
        extra += "" if marg is None else f", margin {float(marg):.3g}"
        return f"{len(doc['contacts'])}-contact grasp, mu {float(doc.get('mu') or 0):g}{extra}", None, []
    if kind == "grasps":
        for i, g in enumerate(doc["results"][:10]):
            page.grasp(g, f"#{i + 1}, epsilon {float(g.get('epsilon', float('nan'))):.3g}", _COLORS[i % 10])
        for t in page.traces[1:]:
            if "#1," not in (t.name or "") and t.legendgroup is not None and "#1," not in t.legendgroup:
                t.visible = "legendonly"
        best = doc["results"][0] if doc["results"] else {}
        return (f"the {len(doc['results'])} best {doc.get('fingers', '')}-finger grasps (best epsilon "
                f"{float(best.get('epsilon', float('nan'))):.3g}; click the legend for the others)"), None, []
    if kind == "regions":
        rs = doc["results"]
        if not rs:
            return f"no region ({doc.get('reason', '')})", None, []
        for i, r in enumerate(rs[:5]):
            tag = f"region {i + 1}, facets {r['facets']}"
            for j, p in enumerate(r["patches"]):
                page.patch(np.asarray(p), f"{tag}: finger {j}", _COLORS[j % 10])
            if i == 0 and r.get("grasp"):
                page.grasp(r["grasp"], "a grasp of region 1")
        for t in page.traces[1:]:
            if t.name and t.name.startswith("region ") and not t.name.startswith("region 1,"):
                t.visible = "legendonly"
        heading = (f"{len(rs)} set{'s' if len(rs) > 1 else ''} of independent contact regions (region 1: "
                   f"smallest box side {float(rs[0]['min_side']):.3g}; one contact per patch: force closure)")
        return heading, None, []
    if kind == "icr":
        for r in doc["regions"]:
            col = _COLORS[int(r["contact"]) % 10]
            for piece in r["pieces"]:
                page.patch(np.asarray(piece, dtype=float), f"region {int(r['contact']) + 1}", col)
        page.grasp({**doc["grasp"], "mu": doc.get("mu", 0)}, "the grasp the regions grew from")
        heading = (f"{len(doc['regions'])} independent contact regions ({100 * float(doc['fraction']):.2g}% "
                   f"of the surface); every choice keeps epsilon >= {float(doc['worst_case_epsilon']):.3g}")
        return heading, None, []
    if kind == "pairs":
        pairs = doc["pairs"]
        kinds = sorted({p.get("kind", "pair") for p in pairs})
        for p in pairs[:200]:
            P = np.asarray(p["points"], dtype=float)
            k = p.get("kind", "pair")
            page.segments(P[:1], P[1:], f"{k} chords", _COLORS[kinds.index(k) % 10], width=3)
            page.points(P, f"{k} contacts", _COLORS[kinds.index(k) % 10], size=6)
        if doc.get("four_finger"):
            ff = doc["four_finger"]
            page.grasp({"contacts": [{"point": p, "normal": n} for p, n in zip(ff["points"], ff["normals"],
                                                                                strict=True)],
                        "mu": doc.get("mu", 0)}, "four fingers", "#9467bd")
        return f"{len(pairs)} antipodal / double-normal pairs at mu {doc.get('mu', 0)}", None, []
    if kind == "concurrent":
        items = doc if isinstance(doc, list) else [doc]
        for i, g in enumerate(items):
            P = np.asarray(g["points"], dtype=float)
            c = np.asarray(g["concurrency"], dtype=float)
            col = _COLORS[i % 10]
            lab = f"alpha {float(g['alpha']):.2g}"
            page.segments(P, np.repeat(c[None], len(P), 0), f"normals meet ({lab})", col, dash="dot")
            page.points(P, f"contacts ({lab})", col, size=9)
            page.points(c[None], f"concurrency point ({lab})", col, size=8, symbol="x")
        return f"{len(items)} concurrent-normal three-finger grasp(s)", None, []
    if kind == "triangle":
        T = np.asarray(doc["vertices"], dtype=float)
        page.segments(T, np.roll(T, -1, axis=0), "enclosing triangle", "#1f77b4", width=3)
        M = np.asarray(doc["midpoints"], dtype=float)
        page.points(M, "side midpoints (touch the object)", "#d62728", size=9)
        if doc.get("grasp"):
            page.grasp(doc["grasp"], "midpoint grasp")
        return f"minimal enclosing triangle, area {float(doc['area']):.5g}", None, []
    if kind == "groping":
        traj = doc["trajectory"]
        return _animate(page, [(np.asarray(s["triangle"]), np.asarray(s["fingers"]), None) for s in traj],
                        [f"step {i}: area {float(s['area']):.5g}" for i, s in enumerate(traj)],
                        f"the groping hand, {len(traj) - 1} steps (area {float(doc['final']['area']):.5g})")
    if kind == "jaws":
        f = doc["final"]
        page.grasp({"contacts": [{"point": p, "normal": n} for p, n in zip(f["points"], f["normals"],
                                                                            strict=True)], "mu": 0})
        return (f"reactive parallel jaws: converged {f['converged']}, closing direction "
                f"{math.degrees(float(f['direction'])) % 360:.4g} deg"), None, []
    if kind == "gait":
        if G is None or page.dim != 2:
            raise InvalidInputError("a gait is drawn on its planar object: give OBJECT")
        states = doc["states"]
        step = max(1, len(states) // 150)
        seq = []
        for s in states[::step]:
            R = _rot2(float(s["angle"]))
            shape = G @ R.T + np.asarray(s["position"], dtype=float)
            P = np.array([fi["point"] for fi in s["fingers"]], dtype=float)
            touch = np.array([bool(fi.get("contact", True)) for fi in s["fingers"]])
            seq.append((shape, P, touch))
        labels = [f"{math.degrees(float(s['angle'])):.1f} deg" for s in states[::step]]
        page.traces = page.traces[:0]  # the object moves: it is part of every frame
        heading = (f"a {doc.get('style', '')} finger gait turning "
                   f"{math.degrees(float(doc['total_rotation'])):.0f} deg, mu {doc.get('mu')}")
        return _animate(page, seq, labels, heading, moving=True)
    if kind == "poses":
        return _poses(page, doc), None, []
    if kind == "hand":
        return _hand(page, doc), None, []
    raise InvalidInputError(f"cannot draw a {kind!r} result")  # pragma: no cover - result_kind is exhaustive


def _animate(page: _Page, seq: list[tuple[Any, Any, Any]], labels: list[str], heading: str,
             moving: bool = False) -> tuple[str, list[Any], list[str]]:
    """Frames of a polygon (a triangle, or the moving object) with finger dots; the first frame is shown."""
    go = page.go
    static = list(page.traces)
    frames = []
    for i, (shape, fingers, touch) in enumerate(seq):
        c = np.vstack([shape, shape[:1]])
        poly = go.Scatter(x=c[:, 0], y=c[:, 1], mode="lines", name="object" if moving else "triangle",
                          fill="toself" if moving else None, fillcolor=_OBJECT,
                          line={"color": _EDGE if moving else "#1f77b4", "width": 2})
        col = (["#d62728" if t else "#999999" for t in touch] if touch is not None else "#d62728")
        dots = go.Scatter(x=fingers[:, 0], y=fingers[:, 1], mode="markers", name="fingers",
                          marker={"color": col, "size": 11})
        frames.append(go.Frame(data=[*static, poly, dots], name=str(i)))
    page.traces = list(frames[0].data)
    allp = np.concatenate([np.vstack([s, f]) for s, f, _ in seq])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.08 * float(np.max(hi - lo))
    page.ranges = ([float(lo[0] - pad), float(hi[0] + pad)], [float(lo[1] - pad), float(hi[1] + pad)])
    return heading, frames, labels


_BOX_FACES = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1], [2, 3, 7],
                       [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])


def _poses(page: _Page, doc: dict[str, Any]) -> str:
    from ..grippers import load_gripper
    from .grippers import _box_corners

    spec = None
    gname = doc.get("gripper", {}).get("name") if isinstance(doc.get("gripper"), dict) else doc.get("gripper")
    if gname:
        try:
            spec = load_gripper(str(gname))
        except (InvalidInputError, OSError):
            spec = None
    poses = doc["poses"][:5]
    for i, p in enumerate(poses):
        T = np.asarray(p["pose"], dtype=float)
        col = _COLORS[i % 10]
        tag = f"pose {i + 1}, quality {float(p.get('quality', p.get('epsilon', 0))):.3g}"
        if spec is not None and hasattr(spec, "boxes") and "opening" in p:
            for _, centre, ext in spec.boxes(float(p["opening"])):
                C = _box_corners(T, np.asarray(centre), np.asarray(ext))
                Fa = _BOX_FACES
                page.traces.append(page.go.Mesh3d(
                    x=C[:, 0], y=C[:, 1], z=C[:, 2], i=Fa[:, 0], j=Fa[:, 1], k=Fa[:, 2], color=col,
                    opacity=0.35 if i else 0.6, name=tag, legendgroup=tag, showlegend=page._show(tag),
                    hoverinfo="name", visible=True if i == 0 else "legendonly"))
        if p.get("contacts"):
            page.points(np.asarray(p["contacts"], dtype=float), f"contacts ({tag})", col, size=8)
            if i:
                page.traces[-1].visible = "legendonly"
        a = T[:3, 3]
        page.arrows(a - 0.4 * page.size * T[:3, 2], 0.3 * page.size * T[:3, 2], f"approach ({tag})", col)
        if i:
            for t in page.traces[-2:]:
                t.visible = "legendonly"
    name = doc.get("gripper", {}).get("name", "gripper") if isinstance(doc.get("gripper"), dict) else "palm"
    return f"the {len(poses)} best {name} poses (pose 1 shown; click the legend for the others)"


def _hand(page: _Page, doc: dict[str, Any]) -> str:
    """A hand-grasp document (``polydactyl grasp --hand --json``): the hand's meshes in the 5 best grasps."""
    from .hands import hand_grasp_triangles

    try:
        from ..hands import load_hand

        hand = load_hand(str(doc.get("hand")))
    except Exception:  # noqa: BLE001 - the contacts are still drawn without the hand's meshes
        hand = None
    grasps = doc["grasps"][:5]
    for i, g in enumerate(grasps):
        col = _COLORS[i % 10]
        tag = f"grasp {i + 1}, epsilon {float(g.get('epsilon', float('nan'))):.3g}"
        first = len(page.traces)
        if hand is not None:
            parts = hand_grasp_triangles(hand, g)
            V = np.concatenate([v for _, v, _ in parts]) if parts else np.zeros((0, 3))
            offs = np.cumsum([0] + [len(v) for _, v, _ in parts])[:-1]
            F = np.concatenate([f + o for (_, _, f), o in zip(parts, offs, strict=True)]) if parts else \
                np.zeros((0, 3), dtype=int)
            page.traces.append(page.go.Mesh3d(
                x=V[:, 0], y=V[:, 1], z=V[:, 2], i=F[:, 0], j=F[:, 1], k=F[:, 2], color=col, opacity=0.35,
                name=f"{hand.name} ({tag})", legendgroup=tag, showlegend=page._show(tag), hoverinfo="name",
                flatshading=True))
        page.grasp({"contacts": g.get("contacts", []), "mu": doc.get("mu", 0.0)}, tag, col)
        if i:
            for t in page.traces[first:]:
                t.visible = "legendonly"
    name = doc.get("hand", "hand")
    return (f"the {len(grasps)} best {name} grasps (grasp 1 shown; click the legend for the others)"
            + ("" if hand is not None else f"; the hand {name!r} could not be loaded to draw it"))


def write_html(fig: Any, path: str | os.PathLike[str], *, plotly_js: str = "inline") -> None:
    """Write ``fig`` as an HTML page, atomically.

    Parameters
    ----------
    fig : plotly.graph_objects.Figure
    path : str or path
    plotly_js : {"inline", "beside"}
        ``inline`` (default): one self-contained page with plotly's JavaScript in it (about 4.8 MB), to
        share or mail. ``beside``: the page loads ``plotly.min.js`` from its own folder, written there
        once; pages that share a folder (the demo's) then weigh kilobytes, not megabytes each.
    """
    from pathlib import Path

    from .._output import HTML_FORMATS, atomic_output, check_output
    from ..io import atomic_write_text

    check_output(path, HTML_FORMATS, "html")
    if plotly_js not in ("inline", "beside"):
        raise InvalidInputError(f"plotly_js must be 'inline' or 'beside', got {plotly_js!r}")
    include: Any = True
    if plotly_js == "beside":
        from plotly.offline import get_plotlyjs

        js = get_plotlyjs()
        lib = Path(path).parent / "plotly.min.js"
        if not lib.is_file() or lib.stat().st_size != len(js.encode("utf-8")):
            atomic_write_text(lib, js)
        include = "plotly.min.js"
    text = fig.to_html(include_plotlyjs=include, full_html=True,
                       config={"displaylogo": False, "responsive": True})
    with atomic_output(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
