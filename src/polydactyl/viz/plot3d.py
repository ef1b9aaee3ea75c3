"""Spatial grasp figures: a mesh with contacts and force arrows."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._typing import ArrayLike
from ..errors import InvalidInputError

__all__ = ["plot_contact_groups_3d", "plot_grasp_3d", "plot_grip"]


def plot_grasp_3d(
    points: ArrayLike,
    normals: ArrayLike,
    *,
    forces: ArrayLike | None = None,
    mu: ArrayLike = 0.0,
    vertices: ArrayLike | None = None,
    faces: ArrayLike | None = None,
    ax: Any = None,
    max_faces: int = 20000,
    title: str | None = None,
) -> list[Any]:
    """Draw a spatial grasp: the object's mesh, the contacts and the fingers' pushes.

    Parameters
    ----------
    points, normals : (k, 3) float
        Contacts and inward unit normals.
    forces : (k,) float, optional
        Normal force magnitudes; arrows are scaled to the largest.
    mu : float or (k,) float
        Friction coefficients: cones of half-angle ``atan(mu)`` are drawn outside the object (apex at the
        contact, opening along the outward normal), as 12 rim lines each.
    vertices : (n, 3) float, optional
    faces : (m, 3) int, optional
        The object's mesh (faces beyond ``max_faces`` are subsampled for drawing).
    ax : matplotlib 3D Axes, optional
        Default: a new figure's 3D axes.
    max_faces : int
    title : str, optional

    Returns
    -------
    list
        The matplotlib artists created.
    """
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    p = np.asarray(points, dtype=float)
    n = np.asarray(normals, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or n.shape != p.shape:
        raise InvalidInputError(f"plot_grasp_3d needs (k, 3) points and normals, got {p.shape}")
    if ax is None:
        fig = plt.figure(figsize=(5, 5))
        ax = fig.add_subplot(projection="3d")
    artists: list[Any] = []
    extent = 1.0
    if vertices is not None and faces is not None:
        v = np.asarray(vertices, dtype=float)
        f = np.asarray(faces)
        if len(f) > max_faces:
            f = f[:: int(np.ceil(len(f) / max_faces))]
        coll = Poly3DCollection(v[f], facecolor=(0.8, 0.8, 0.85, 0.35), edgecolor=(0.3, 0.3, 0.3, 0.15),
                                linewidths=0.3)
        artists.append(ax.add_collection3d(coll))
        extent = float(np.ptp(v, axis=0).max())
        lo, hi = v.min(axis=0), v.max(axis=0)
        c = 0.5 * (lo + hi)
        for setter, ci in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), c, strict=True):
            setter(ci - 0.6 * extent, ci + 0.6 * extent)
    f_arr = np.ones(len(p)) if forces is None else np.asarray(forces, dtype=float)
    scale = 0.35 * extent * f_arr / max(float(f_arr.max()), 1e-300)
    start = p - scale[:, None] * n
    artists.append(ax.quiver(start[:, 0], start[:, 1], start[:, 2], *(scale[:, None] * n).T, color="C3",
                             linewidth=1.5, arrow_length_ratio=0.25,
                             label="finger force" if forces is not None else "inward normal"))
    artists.append(ax.scatter(p[:, 0], p[:, 1], p[:, 2], color="k", s=14, label="contacts"))
    mu_a = np.broadcast_to(np.asarray(mu, dtype=float), (len(p),))
    h = 0.25 * extent
    first = True
    for pi, ni, mi in zip(p, n, mu_a, strict=True):
        if mi <= 0:
            continue
        t1 = np.cross(ni, [1.0, 0, 0] if abs(ni[0]) < 0.9 else [0, 1.0, 0])
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(ni, t1)
        for a in np.linspace(0, 2 * np.pi, 12, endpoint=False):
            d = (-ni + mi * (np.cos(a) * t1 + np.sin(a) * t2)) / np.sqrt(1 + mi * mi)
            artists.extend(ax.plot(*np.array([pi, pi + h * d]).T, color="C1", lw=0.6, alpha=0.7,
                                   label="friction cone" if first else "_nolegend_"))
            first = False
    for lab in "xyz":
        getattr(ax, f"set_{lab}label")(lab)
    ax.legend(fontsize=7, loc="upper left")
    if title:
        ax.set_title(title, fontsize=9, wrap=True)
    try:
        ax.set_box_aspect((1, 1, 1))
    except AttributeError:  # pragma: no cover - old matplotlib
        pass
    return artists


def plot_contact_groups_3d(vertices: ArrayLike, faces: ArrayLike, groups: list[Any], path: Any = None, *,
                           centers: list[Any] | None = None, labels: list[str] | None = None,
                           title: str | None = None, max_faces: int = 20000) -> Any:
    """Draw groups of contacts on a mesh: antipodal pairs as chords, or grasps joined to a common point.

    The common point (``centers``) is, e.g., the concurrency point of a concurrent-normal grasp.

    Parameters
    ----------
    vertices, faces : the object's mesh
    groups : list of (k, 3) arrays
        Contact points of each grasp or pair.
    path : path-like, optional
        Write the figure there (atomically; format by extension) and close it.
    centers : list of (3,) arrays, optional
        Per group, a point the contacts are joined to (else consecutive contacts are joined).
    labels : list of str, optional
        Legend entries per group.

    Returns
    -------
    matplotlib Figure (None when written to ``path``)
    """
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces)
    if len(f) > max_faces:
        f = f[:: int(np.ceil(len(f) / max_faces))]
    fig = plt.figure(figsize=(5.5, 5))
    ax = fig.add_subplot(projection="3d")
    ax.add_collection3d(Poly3DCollection(v[f], facecolor=(0.8, 0.8, 0.85, 0.3),
                                         edgecolor=(0.3, 0.3, 0.3, 0.12), linewidths=0.3))
    for i, g in enumerate(groups):
        q = np.asarray(g, dtype=float)
        col = f"C{i % 10}"
        lab = labels[i] if labels else None
        if centers is not None:
            c = np.asarray(centers[i], dtype=float)
            for pt in q:
                ax.plot(*np.c_[pt, c], "-", color=col, lw=1)
            ax.scatter(*c, marker="x", color=col, s=20)
        else:
            ax.plot(q[:, 0], q[:, 1], q[:, 2], "-", color=col, lw=1.2)
        ax.scatter(q[:, 0], q[:, 1], q[:, 2], color=col, s=14, label=lab)
    lo, hi = v.min(axis=0), v.max(axis=0)
    c0, ext = 0.5 * (lo + hi), float(np.ptp(v, axis=0).max())
    for setter, ci in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), c0, strict=True):
        setter(ci - 0.6 * ext, ci + 0.6 * ext)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    if labels:
        ax.legend(fontsize=7, loc="upper left")
    if title:
        ax.set_title(title, fontsize=9)
    ax.set_box_aspect((1, 1, 1))
    if path is not None:
        from .._output import save_figure

        save_figure(fig, path)
        return None
    return fig


def plot_grip(grip: Any, solid: Any, path: Any = None, *, ax: Any = None) -> list[Any]:
    """Draw a :class:`~polydactyl.synthesis.Grip` on its polygon or mesh; save to ``path`` if given.

    Parameters
    ----------
    grip : Grip
    solid : Polygon or Mesh
        The object the grip was computed on.
    path : path-like, optional
        Write the figure there (PNG, SVG or PDF by extension).
    ax : matplotlib Axes, optional

    Returns
    -------
    list
        The artists.
    """
    import matplotlib.pyplot as plt

    from .plot2d import plot_grasp_2d

    title = (f"{grip.kind} grip: {grip.fingers} fingers, closure={grip.closure}, "
             f"margin={grip.margin:.3g}")
    if grip.dimension == 2:
        artists = plot_grasp_2d(grip.points, grip.normals, 0.0, forces=grip.forces,
                                outline=solid.vertices, ax=ax, title=title)
    else:
        artists = plot_grasp_3d(grip.points, grip.normals, forces=grip.forces, vertices=solid.vertices,
                                faces=solid.faces, ax=ax, title=title)
    if path is not None:
        fig = artists[-1].figure if artists else plt.gcf()
        from .._output import save_figure

        save_figure(fig, path)
    return artists
