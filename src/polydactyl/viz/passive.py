"""Figures of passive closure sets (like Figures 5 and 6 of Shapiro, Rimon and Burdick 2001)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["plot_passive_sets"]


def plot_passive_sets(
    sets: Any, path: Any = None, *, outline: Any = None, title: str | None = None
) -> Any:
    """Draw a grasp's configuration set ``FQ ∩ P`` and its passive closure set ``W_passive``.

    Three panels: the grasp (2D: the outline, contacts, friction cones and preloads), the boundary of the
    component of ``FQ ∩ P`` at ``q = 0`` in ``(d_x, d_y, theta)`` (3D grasps: the translation part), and the
    boundary of ``W_passive`` in ``(f_x, f_y, torque)`` (3D: the force part), coloured by the third
    coordinate.

    Parameters
    ----------
    sets : PassiveSets
    path : str or path-like, optional
        Write the figure there (PNG, SVG, PDF); otherwise return it.
    outline : (n, 2) float, optional
        2D object outline for the first panel.
    title : str, optional
    """
    import matplotlib

    if path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plot2d import plot_grasp_2d

    g = sets.grasp
    d = g.dimension
    fig = plt.figure(figsize=(13, 4.4))
    ax0: Any = fig.add_subplot(1, 3, 1) if d == 2 else fig.add_subplot(1, 3, 1, projection="3d")
    if d == 2:
        plot_grasp_2d(g.points, g.normals, g.mu, forces=g.preload, outline=outline, ax=ax0)
        ax0.set_title("grasp and preloads", fontsize=9)
    else:
        ax0.scatter(*g.points.T, color="C3")
        sc = 0.3 * g.scale / max(float(np.linalg.norm(g.preload, axis=1).max()), 1e-300)
        for p, f in zip(g.points, g.preload, strict=True):
            ax0.quiver(*(p - sc * f), *(sc * f), color="C3", arrow_length_ratio=0.2)
        lim = 1.2 * g.scale
        ax0.set_xlim(-lim, lim)
        ax0.set_ylim(-lim, lim)
        ax0.set_zlim(-lim, lim)
        ax0.set_title("contacts and preloads", fontsize=9)
    labels_q = ["$d_x$", "$d_y$", r"$\theta$"] if d == 2 else ["$d_x$", "$d_y$", "$d_z$"]
    labels_w = ["$f_x$", "$f_y$", r"$\tau$"] if d == 2 else ["$f_x$", "$f_y$", "$f_z$"]
    rng = np.random.default_rng(0)
    m = len(sets.boundary_q)
    pick = rng.choice(m, size=min(m, 6000), replace=False) if m else np.zeros(0, dtype=int)
    for j, (pts, lab, name) in enumerate(((sets.boundary_q, labels_q, r"FQ $\cap$ P (component at q = 0)"),
                                          (sets.boundary_w, labels_w, r"$W_{passive}$ = w(FQ $\cap$ P)"))):
        ax = fig.add_subplot(1, 3, 2 + j, projection="3d")
        P = pts[pick][:, :3]
        if len(P):
            ax.scatter(P[:, 0], P[:, 1], P[:, 2], c=P[:, 2], cmap="viridis", s=1.5, alpha=0.6, linewidths=0)
        ax.scatter([0], [0], [0], color="C3", s=20)
        ax.set_xlabel(lab[0])
        ax.set_ylabel(lab[1])
        ax.set_zlabel(lab[2])
        ax.set_title(name, fontsize=9)
        ax.tick_params(labelsize=7)
    s = sets
    fig.suptitle(title or f"volume {s.volume:.4g} (config.), {s.wrench_volume:.4g} (wrench); wrench margin "
                 f"{s.wrench_margin:.4g}; grid {'x'.join(map(str, s.shape))}", fontsize=10)
    fig.tight_layout()
    if path is not None:
        from .._output import save_figure

        save_figure(fig, path)
        return None
    return fig
