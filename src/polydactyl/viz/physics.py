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
