"""Figures of MuJoCo verifications: the object's displacement under each test load."""

from __future__ import annotations

from typing import Any

import numpy as np


def plot_verification(v: Any, ax: Any = None, *, magnitude: int = 0, title: str | None = None) -> list[Any]:
    """Displacement against time for every test direction at one load magnitude.

    Parameters
    ----------
    v : Verification
        From :func:`polydactyl.verify`.
    ax : matplotlib Axes, optional
    magnitude : int
        Index into ``v.magnitudes``.
    title : str, optional

    Returns
    -------
    list of Line2D
        One line per direction, coloured by its verdict (held green, soft orange, escaped red), on a log
        scale with the held threshold (elastic compliance) and the escape distance drawn as dashed lines.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5, 3.4))
    colours = {"held": "tab:green", "soft": "tab:orange", "escaped": "tab:red"}
    lines = []
    t = np.asarray(v.times) * 1e3
    for i in range(len(v.directions)):
        verdict = str(v.verdicts[i, magnitude])
        y = np.maximum(np.asarray(v.traces[i, magnitude]) * 1e6, 1e-3)
        lines += ax.plot(t, y, color=colours[verdict], lw=1, alpha=0.8)
    s = v.settings
    ax.axhline(s.compliance * s.preload / s.stiffness * 1e6, ls="--", color="k", lw=0.8)
    ax.axhline(s.escape * v.tip_radius * 1e6, ls=":", color="k", lw=0.8)
    ax.axvline(s.ramp * 1e3, color="0.7", lw=0.8)
    ax.set_yscale("log")
    ax.set_xlabel("time since the load began (ms)")
    ax.set_ylabel("displacement (µm)")
    c = {k: int(np.sum(np.asarray(v.verdicts)[:, magnitude] == k)) for k in colours}
    ax.set_title(title or f"load {v.magnitudes[magnitude]:.3g} N: {c['held']} held, {c['soft']} soft, "
                 f"{c['escaped']} escaped", fontsize=9)
    return lines


def plot_load_response(v: Any, ax: Any = None, *, title: str | None = None) -> list[Any]:
    """Final displacement against load magnitude, one line per test direction.

    Parameters
    ----------
    v : Verification
    ax : matplotlib Axes, optional
    title : str, optional

    Returns
    -------
    list of Line2D
        One line per direction over the load ladder, coloured by its verdict at the smallest load; markers
        show each test's own verdict (circle held, triangle soft, cross escaped). Log-log, with the held
        bound and the escape distance dashed and dotted.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5, 3.4))
    colours = {"held": "tab:green", "soft": "tab:orange", "escaped": "tab:red"}
    marks = {"held": "o", "soft": "^", "escaped": "x"}
    x = np.asarray(v.magnitudes)
    lines = []
    for i in range(len(v.directions)):
        y = np.maximum(np.asarray(v.displacement[i]) * 1e6, 1e-3)
        lines += ax.plot(x, y, color=colours[str(v.verdicts[i, 0])], lw=0.8, alpha=0.7)
        for j in range(len(x)):
            vj = str(v.verdicts[i, j])
            ax.plot(x[j], y[j], marks[vj], color=colours[vj], ms=4)
    s = v.settings
    ax.axhline(s.compliance * s.preload / s.stiffness * 1e6, ls="--", color="k", lw=0.8)
    ax.axhline(s.escape * v.tip_radius * 1e6, ls=":", color="k", lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("load magnitude (N; torques times L)")
    ax.set_ylabel("final displacement (µm)")
    ax.set_title(title or "displacement against load, per direction", fontsize=9)
    return lines
