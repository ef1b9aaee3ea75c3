"""Two frictional fingers on a square: where can the second finger go? (one figure)

Finger 1 is fixed on the left edge; finger 2 sweeps the boundary. The batched decision gives the closure
margin at every position for two friction coefficients: closure exactly where the segment between the
fingers lies inside both friction cones.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import polydactyl as pd


def square_boundary(s):
    """Point and inward normal at arc length s on the square [-1, 1]^2 (perimeter 8)."""
    s = np.mod(s, 8.0)
    edge = np.floor(s / 2).astype(int)
    u = s - 2 * edge - 1
    corners = np.array([[1, -1], [1, 1], [-1, 1], [-1, -1]], float)
    dirs = np.array([[0, 1], [-1, 0], [0, -1], [1, 0]], float)
    p = corners[edge] + (u + 1)[:, None] * dirs[edge]
    n = np.stack([-dirs[edge][:, 1], dirs[edge][:, 0]], axis=1)  # inward: turn the direction left
    return p, n


def main(out):
    s = np.linspace(0, 8, 801, endpoint=False) + 0.005
    p2, n2 = square_boundary(s)
    p1 = np.array([-1.0, 0.2])
    n1 = np.array([1.0, 0.0])
    fig, ax = plt.subplots(figsize=(6, 3))
    for mu in (0.2, 0.5):
        pts = np.stack([np.broadcast_to(p1, p2.shape), p2], axis=1)
        nrm = np.stack([np.broadcast_to(n1, n2.shape), n2], axis=1)
        r = pd.force_closure(pts, nrm, mu=mu)
        m = np.where(np.isfinite(r.margin), r.margin, np.nan)
        ax.plot(s, np.clip(m, -1, 1), label=f"mu = {mu}")
        ax.fill_between(s, 0, 1, where=r.closure, alpha=0.15)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("arc length of finger 2 (right edge starts at 0)")
    ax.set_ylabel("closure margin (clipped)")
    ax.set_title("finger 1 at (-1, 0.2): closure where shaded", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = Path(out) / "two_finger_margin.png"
    fig.savefig(path, dpi=110)
    return path


if __name__ == "__main__":
    print(main(sys.argv[1] if len(sys.argv) > 1 else "."))
