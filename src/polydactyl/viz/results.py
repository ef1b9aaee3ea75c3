"""Figures of the commands' results: pairs, triples, plans, regions, triangles and groping.

Antipodal pairs, concurrent-normal triples, planned grasps, Ponce et al.'s regions, enclosing triangles and
the groping hand's trajectory.

Each function draws one result with matplotlib: it takes ``ax=None`` (a new figure when None), an optional
``path`` to write (PNG, SVG, PDF, ...; atomically) and returns the figure. ``polydactyl`` commands call these
for ``--plot``; the same figure is one call from Python.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from .._output import save_animation, save_figure
from .._typing import ArrayLike

__all__ = ["animate_groping", "plot_concurrent", "plot_icr", "plot_pairs", "plot_plan", "plot_regions",
           "plot_triangle"]

_PAIR_COLORS = {"max": "C3", "saddle": "C0", "min": "C2", "degenerate": "C4", "edge-pair": "C1"}
Path = str | os.PathLike[str] | None


def _axes(ax: Any, projection: str | None = None, size: tuple[float, float] = (5, 4)) -> tuple[Any, Any]:
    import matplotlib.pyplot as plt

    if ax is not None:
        return ax.figure, ax
    fig = plt.figure(figsize=size)
    return fig, fig.add_subplot(projection=projection)


def _finish(fig: Any, ax: Any, title: str | None, path: Path, *, equal: bool = True) -> Any:
    if equal:
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    if title:
        ax.set_title(title, fontsize=9, wrap=True)
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path)
    return fig


def _outline(ax: Any, outline: ArrayLike, label: str = "object") -> None:
    from matplotlib.patches import Polygon as MplPolygon

    ax.add_patch(MplPolygon(np.asarray(outline, dtype=float), closed=True, fc="0.92", ec="0.3", label=label))


def plot_pairs(outline: ArrayLike, pairs: list[Any], kinds: list[str] | None = None, *, ax: Any = None,
               title: str | None = None, path: Path = None) -> Any:
    """Antipodal pairs (or double normals) as chords across a planar outline.

    Parameters
    ----------
    outline : (n, 2) float
        The object's boundary.
    pairs : list of (2, 2) float
        The two contacts of each pair.
    kinds : list of str, optional
        Each pair's kind (``edge-pair``, ``max``, ``saddle``, ``min``, ...): one colour and legend entry each.
    ax, title, path
        See the module.

    Returns
    -------
    matplotlib Figure
    """
    fig, ax = _axes(ax)
    _outline(ax, outline)
    kinds = kinds if kinds is not None else ["pair"] * len(pairs)
    seen: set[str] = set()
    for pts, kind in zip(pairs, kinds, strict=True):
        q = np.asarray(pts, dtype=float)
        ax.plot(q[:, 0], q[:, 1], "-o", color=_PAIR_COLORS.get(kind, "k"), lw=1.2, ms=3,
                label=f"{kind} chord" if kind not in seen else "_nolegend_")
        seen.add(kind)
    ax.legend(fontsize=8)
    return _finish(fig, ax, title, path)


def plot_concurrent(outline: ArrayLike, grasps: list[Any], *, ax: Any = None, title: str | None = None,
                    path: Path = None) -> Any:
    """Concurrent-normal three-finger grasps: contacts, and their normals meeting at the concurrency point.

    Parameters
    ----------
    outline : (n, 2) float
    grasps : list of ConcurrentGrasp
        Each with ``points`` (3, 2), ``concurrency`` (2,) and ``alpha``.
    ax, title, path
        See the module.
    """
    fig, ax = _axes(ax)
    _outline(ax, outline)
    for k, g in enumerate(grasps):
        col = f"C{k % 10}"
        for i, p in enumerate(g.points):
            ax.plot([p[0], g.concurrency[0]], [p[1], g.concurrency[1]], "-", color=col, lw=1,
                    label="normals" if k == 0 and i == 0 else "_nolegend_")
        ax.plot(g.points[:, 0], g.points[:, 1], "o", color=col, ms=4, label=f"contacts, alpha={g.alpha:.2g}")
        ax.plot(*g.concurrency, "x", color=col, label="concurrency point" if k == 0 else "_nolegend_")
    ax.legend(fontsize=7)
    return _finish(fig, ax, title, path)


def plot_triangle(triangle: Any, *, ax: Any = None, title: str | None = None, path: Path = None) -> Any:
    """A minimal enclosing triangle with the object's hull, the side midpoints and their normals.

    Parameters
    ----------
    triangle : EnclosingTriangle
    ax, title, path
        See the module.
    """
    from matplotlib.patches import Polygon as MplPolygon

    fig, ax = _axes(ax)
    _outline(ax, triangle.hull, "convex hull")
    ax.add_patch(MplPolygon(triangle.vertices, closed=True, fill=False, ec="C0", lw=1.5,
                            label="enclosing triangle"))
    cc = triangle.circumcenter
    for i, m in enumerate(triangle.midpoints):
        ax.plot([m[0], cc[0]], [m[1], cc[1]], "--", color="C3", lw=0.8,
                label="midpoint normals" if i == 0 else "_nolegend_")
    ax.plot(triangle.midpoints[:, 0], triangle.midpoints[:, 1], "o", color="C3", ms=4,
            label="side midpoints (contacts)")
    ax.legend(fontsize=7)
    return _finish(fig, ax, title or f"minimal enclosing triangle, area {triangle.area:.5g}", path)


def animate_groping(hull: ArrayLike, result: Any, path: str | os.PathLike[str], *, fps: int = 4) -> None:
    """Animate the groping hand: the enclosing triangle and the fingers at each step (GIF or MP4).

    Parameters
    ----------
    hull : (n, 2) float
        The object's convex hull.
    result : GropingResult
        ``trajectory`` is a list of steps with ``triangle`` (3, 2), ``fingers`` (3, 2) and ``area``.
    path : path-like
    fps : int
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    H = np.asarray(hull, dtype=float)
    fig, ax = plt.subplots(figsize=(4.5, 4))
    allp = np.concatenate([s["triangle"] for s in result.trajectory] + [H])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.05 * (hi - lo).max()

    def draw(i: int) -> list[Any]:
        ax.clear()
        ax.fill(H[:, 0], H[:, 1], fc="0.85", ec="0.3", label="object")
        s = result.trajectory[i]
        T = np.vstack([s["triangle"], s["triangle"][:1]])
        ax.plot(T[:, 0], T[:, 1], "-", color="C0", label="triangle")
        ax.plot(s["fingers"][:, 0], s["fingers"][:, 1], "o", color="C3", label="fingers")
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_aspect("equal")
        ax.legend(fontsize=7, loc="upper right")
        ax.set_title(f"step {i}: area {s['area']:.6g}", fontsize=9)
        return []

    anim = FuncAnimation(fig, draw, frames=len(result.trajectory), interval=1000 // max(fps, 1))
    try:
        save_animation(anim, path, fps)
    finally:
        plt.close(fig)


def plot_plan(obj: Any, plan: Any, *, title: str | None = None, path: Path = None) -> Any:
    """The best grasp of a plan on its object: contacts, friction cones and the certificate's forces.

    Parameters
    ----------
    obj : Polygon, Mesh, Curve or Surface
    plan : Plan
    title, path
        See the module.
    """
    import matplotlib.pyplot as plt

    from ..objects import Mesh, Polygon
    from .plot2d import plot_grasp_2d
    from .plot3d import plot_grasp_3d

    g = plan.best
    title = title or f"best {plan.fingers}-finger grasp, epsilon {g.epsilon:.4g} (mu={plan.mu})"
    F = np.asarray(g.certificate.forces)
    if obj.dimension == 2:
        outline = obj.vertices if isinstance(obj, Polygon) else obj.point(np.linspace(0, obj.period, 400,
                                                                                     endpoint=False))
        fig, ax = plt.subplots(figsize=(5, 4))
        plot_grasp_2d(g.points, g.normals, plan.mu, forces=F, outline=outline, ax=ax, title=title)
    else:
        m = obj if isinstance(obj, Mesh) else obj.to_mesh()
        fig = plt.figure(figsize=(5, 5))
        ax = fig.add_subplot(projection="3d")
        plot_grasp_3d(g.points, g.normals, forces=np.einsum("ij,ij->i", F, g.normals), mu=plan.mu,
                      vertices=m.vertices, faces=m.faces, ax=ax, title=title)
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_regions(obj: Any, regions: Any, *, title: str | None = None, path: Path = None) -> Any:
    """The best set of Ponce et al.'s independent regions: one patch (or segment) per finger, with normals.

    Parameters
    ----------
    obj : Mesh
    regions : RegionsResult
        From :func:`polydactyl.regions.force_closure_regions`.
    title, path
        See the module.
    """
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d")
    tri = obj.vertices[obj.faces]
    ax.add_collection3d(Poly3DCollection(tri, facecolor="0.85", edgecolor="0.5", linewidths=0.3, alpha=0.35))
    if regions.results:
        r = regions.results[0]
        for j, p in enumerate(r.patches):
            if len(p) == 2:  # a segment (three fingers in a common plane)
                ax.plot(*p.T, color=f"C{j}", lw=4, label=f"finger {j}: segment")
            else:
                ax.add_collection3d(Poly3DCollection([p], facecolor=f"C{j}", edgecolor="k", alpha=0.9,
                                                     label=f"finger {j}: patch"))
            c = p.mean(axis=0)
            ax.quiver(*c, *(0.3 * obj.largest_radius * r.normals[j]), color=f"C{j}",
                      label="inward normal" if j == 0 else "_nolegend_")
        ax.legend(fontsize=7, loc="upper left")
    default = ("best region" + (f", smallest side {regions.results[0].min_side:.3g}" if regions.results
                                else f" - none ({regions.reason})"))
    return _finish_3d(fig, ax, obj, title or default, path)


def _finish_3d(fig: Any, ax: Any, obj: Any, title: str, path: Path) -> Any:
    """Equal axes about the object's bounding box, axis labels, the title; write ``path``."""
    lim = obj.largest_radius
    c = 0.5 * (obj.vertices.min(axis=0) + obj.vertices.max(axis=0))
    for f, ci, lab in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), c, "xyz", strict=True):
        f(ci - lim, ci + lim)
        getattr(ax, f"set_{lab}label")(lab)
    ax.set_box_aspect((1, 1, 1))
    ax.set_title(title, fontsize=9, wrap=True)
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_icr(obj: Any, result: Any, *, title: str | None = None, path: Path = None) -> Any:
    """Independent contact regions (:func:`polydactyl.icr.icr`): each contact's region in its colour.

    Parameters
    ----------
    obj : Polygon or Mesh
    result : ICRResult
    title, path
        See the module.
    """
    import matplotlib.pyplot as plt

    title = title or f"independent contact regions, {100 * result.fraction:.2g}% of the surface"
    if result.dimension == 2:
        fig, ax = _axes(None)
        _outline(ax, obj.vertices)
        for r in result.regions:
            for j, piece in enumerate(r.pieces):
                ax.plot(piece[:, 0], piece[:, 1], "-", color=f"C{r.contact % 10}", lw=5, alpha=0.8,
                        label=f"contact {r.contact}" if j == 0 else "_nolegend_")
            ax.plot(*r.point, "o", color="k", ms=4, label="grasp" if r.contact == 0 else "_nolegend_")
        ax.legend(fontsize=7)
        return _finish(fig, ax, title, path)
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d")
    tri = obj.vertices[obj.faces]
    if len(tri) > 20000:
        tri = tri[:: int(np.ceil(len(tri) / 20000))]
    ax.add_collection3d(Poly3DCollection(tri, facecolor="0.85", edgecolor="0.6", linewidths=0.2, alpha=0.25))
    for r in result.regions:
        ax.add_collection3d(Poly3DCollection(r.pieces, facecolor=f"C{r.contact % 10}", edgecolor="none",
                                             alpha=0.9, label=f"contact {r.contact}"))
        ax.scatter(*r.point, color="k", s=12)
    ax.legend(fontsize=7, loc="upper left")
    return _finish_3d(fig, ax, obj, title, path)
