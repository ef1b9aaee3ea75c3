"""Planar grasp figures: contacts, friction cones and force targets."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._typing import ArrayLike
from ..errors import InvalidInputError

__all__ = ["plot_grasp_2d"]


def plot_grasp_2d(
    points: ArrayLike,
    normals: ArrayLike,
    mu: ArrayLike = 0.0,
    *,
    forces: ArrayLike | None = None,
    outline: ArrayLike | None = None,
    ax: Any = None,
    cone_length: float | None = None,
    title: str | None = None,
) -> list[Any]:
    """Draw a planar grasp.

    Parameters
    ----------
    points, normals : (k, 2) float
        Contacts and inward unit normals.
    mu : float or (k,) float
        Friction coefficients: cones drawn as wedges of half-angle ``atan(mu)``.
    forces : (k,) or (k, 2) float, optional
        Force targets (normal magnitudes or vectors), drawn as arrows scaled to the largest.
    outline : (n, 2) float, optional
        Closed object outline to draw underneath.
    ax : matplotlib Axes, optional
        Default: a new figure's axes.
    cone_length : float, optional
        Length of the drawn cones; default 0.25 of the contacts' extent.
    title : str, optional

    Returns
    -------
    list
        The matplotlib artists created.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon as MplPolygon

    p = np.asarray(points, dtype=float)
    n = np.asarray(normals, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or n.shape != p.shape:
        raise InvalidInputError(f"plot_grasp_2d needs (k, 2) points and normals, got {p.shape}")
    mu_a = np.broadcast_to(np.asarray(mu, dtype=float), (len(p),))
    if ax is None:
        _, ax = plt.subplots(figsize=(4, 4))
    artists: list[Any] = []
    extent = float(np.ptp(p, axis=0).max()) if len(p) > 1 else 1.0
    if outline is not None:
        o = np.asarray(outline, dtype=float)
        extent = max(extent, float(np.ptp(o, axis=0).max()))
        artists.append(ax.add_patch(MplPolygon(o, closed=True, fc="0.9", ec="0.3", lw=1, label="object")))
    L = cone_length if cone_length is not None else 0.25 * extent
    for i in range(len(p)):
        t = np.array([-n[i, 1], n[i, 0]])
        a = np.arctan(mu_a[i])
        if a > 0:
            e1 = np.cos(a) * n[i] + np.sin(a) * t
            e2 = np.cos(a) * n[i] - np.sin(a) * t
            wedge = np.array([p[i], p[i] + L * e1, p[i] + L * e2])
            artists.append(ax.add_patch(MplPolygon(wedge, closed=True, fc="C0", alpha=0.25, ec="C0",
                                                   label="friction cone" if i == 0 else "_nolegend_")))
        else:
            artists.extend(ax.plot(*np.array([p[i], p[i] + L * n[i]]).T, color="C0", lw=1,
                                   label="inward normal" if i == 0 else "_nolegend_"))
    artists.append(ax.scatter(p[:, 0], p[:, 1], color="k", zorder=3, s=18, label="contacts"))
    if forces is not None:
        f = np.asarray(forces, dtype=float)
        vec = f[:, None] * n if f.ndim == 1 else f
        big = float(np.linalg.norm(vec, axis=1).max())
        if big > 0:
            vec = vec / big * 0.8 * L
            for i in range(len(p)):
                artists.append(
                    ax.annotate("", xy=p[i] + vec[i], xytext=p[i],
                                arrowprops={"arrowstyle": "->", "color": "C3", "lw": 1.5})
                )
            artists.extend(ax.plot([], [], color="C3", marker=">", lw=1.5, label="finger force"))  # legend
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(fontsize=7, loc="best")
    if title:
        ax.set_title(title, fontsize=9, wrap=True)
    return artists
