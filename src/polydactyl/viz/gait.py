"""Animation of a finger gait: the object turning, fingers in contact (filled) or free (hollow), forces."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..wrench import rotation

__all__ = ["animate_gait"]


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
