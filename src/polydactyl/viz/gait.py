"""Animation of a finger gait: the object turning, fingers in contact (filled) or free (hollow), forces."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..wrench import rotation

__all__ = ["animate_gait", "plot_gait"]


def animate_gait(gait: Any, path: str, *, frames: int = 240, fps: int = 20) -> None:
    """Write an animation of ``gait`` to ``path`` (``.gif``; ``.mp4`` needs ffmpeg on the PATH).

    Every ``len(states) / frames``-th state is drawn (and every contact change): the object at its pose,
    fingers filled when in contact and hollow when free, and at contacts a balancing set of forces (the
    closure decision's combination, scaled to the largest).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    from .._output import ANIMATION_FORMATS, check_output, save_animation
    from ..closure import force_closure

    p = str(path)
    check_output(p, ANIMATION_FORMATS, "the animation")
    c = gait.curve
    outline = c.point(np.linspace(0, c.period, 400))
    states = gait.states
    n = len(states)
    keep = set(np.linspace(0, n - 1, min(frames, n)).round().astype(int).tolist())
    for i in range(1, n):
        if [f["contact"] for f in states[i]["fingers"]] != [f["contact"] for f in states[i - 1]["fingers"]]:
            keep.add(i)
    idx = sorted(keep)
    r = float(np.linalg.norm(outline, axis=1).max()) * 1.25
    fig, ax = plt.subplots(figsize=(5, 5))
    colors = [f"C{j}" for j in range(gait.fingers)]

    def draw(j: int) -> None:
        s = states[idx[j]]
        ax.clear()
        a = s["angle"]
        R = rotation(a)
        o = outline @ R.T + np.asarray(s["position"])
        ax.fill(o[:, 0], o[:, 1], fc="0.88", ec="0.3")
        ax.plot([s["position"][0], s["position"][0] + 0.3 * r * math.cos(a)],
                [s["position"][1], s["position"][1] + 0.3 * r * math.sin(a)], color="0.5", lw=1)
        P = np.array([f["point"] for f in s["fingers"]])
        C = np.array([f["contact"] for f in s["fingers"]])
        for k, (pt, con) in enumerate(zip(P, C, strict=True)):
            ax.plot(pt[0], pt[1], "o", ms=8, mfc=colors[k] if con else "none", mec=colors[k], mew=2)
        if C.sum() >= 2:
            N = np.array([R @ c.normal(f["s"]) for f, con in zip(s["fingers"], C, strict=True) if con])
            res = force_closure(P[C], N, gait.mu)
            F = np.asarray(res.forces)
            top = max(float(np.linalg.norm(F, axis=1).max()), 1e-300)
            for pt, f in zip(P[C], F, strict=True):
                v = 0.35 * r * f / top
                ax.annotate("", xy=pt, xytext=pt - v, arrowprops={"arrowstyle": "->", "color": "C3"})
        ax.set_xlim(-r, r)
        ax.set_ylim(-r, r)
        ax.set_aspect("equal")
        ax.set_title(f"{gait.style} gait, {gait.fingers} fingers: {math.degrees(a):.0f} of "
                     f"{math.degrees(gait.total_rotation):.0f} degrees", fontsize=9)

    anim = FuncAnimation(fig, draw, frames=len(idx), interval=1000 // fps)
    try:
        save_animation(anim, p, fps)
    finally:
        plt.close(fig)


def plot_gait(gait: Any, *, snapshots: int = 6, ax: Any = None, title: str | None = None,
              path: Any = None) -> Any:
    """A still of ``gait``: the object at ``snapshots`` evenly spaced states (darker as it turns), fingers.

    Parameters
    ----------
    gait : Gait
    snapshots : int
        States drawn (the first and the last among them).
    ax : matplotlib Axes, optional
    title : str, optional
    path : path-like, optional
        Write the figure (atomically).

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    from .._output import save_figure

    c = gait.curve
    outline = c.point(np.linspace(0, c.period, 400))
    states = gait.states
    idx = np.linspace(0, len(states) - 1, max(2, int(snapshots))).round().astype(int)
    if ax is None:
        fig, ax = plt.subplots(figsize=(5, 5))
    else:
        fig = ax.figure
    for rank, i in enumerate(idx):
        s = states[int(i)]
        shade = 0.15 + 0.75 * rank / (len(idx) - 1)
        o = outline @ rotation(s["angle"]).T + np.asarray(s["position"])
        ax.plot(o[:, 0], o[:, 1], color=(0.2, 0.3, 0.5, shade), lw=1.2,
                label=f"object at {math.degrees(s['angle']):.0f} deg" if rank in (0, len(idx) - 1)
                else "_nolegend_")
        for k, f in enumerate(s["fingers"]):
            ax.plot(*f["point"], "o", ms=6, mfc=f"C{k}" if f["contact"] else "none", mec=f"C{k}",
                    alpha=0.3 + 0.7 * rank / (len(idx) - 1),
                    label=f"finger {k}" if rank == len(idx) - 1 else "_nolegend_")
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title(title or f"{gait.style} gait, {gait.fingers} fingers, "
                 f"{math.degrees(gait.total_rotation):.0f} degrees (filled: in contact)", fontsize=9)
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path)
    return fig
