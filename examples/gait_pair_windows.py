"""A three-finger gait turning an ellipse by 720 degrees: the hand's limit on every finger pair (one figure).

The object angle and, for each pair of fingers, the unwrapped direction of P_i - P_j over the states where
both touch (the states the hand's limit A4 constrains); the shaded band is each pair's window, about pi wide.
"""

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from polydactyl.gaits import check, plan_gait


def main(out="."):
    g = plan_gait("ellipse:2,1", fingers=3, rotate=math.radians(720), range=math.radians(190), mu=0.3)
    c = check(g)
    P = np.array([[f["point"] for f in s["fingers"]] for s in g.states])
    C = np.array([[f["contact"] for f in s["fingers"]] for s in g.states])
    ang = np.degrees([s["angle"] for s in g.states])
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(ang, color="0.3", lw=1, label="object angle")
    for j, (a, b) in enumerate(((0, 1), (0, 2), (1, 2))):
        v = P[:, a] - P[:, b]
        un = np.degrees(np.unwrap(np.arctan2(v[:, 1], v[:, 0])))
        both = C[:, a] & C[:, b]
        lo, hi = np.degrees(c.pair_windows[f"{a}-{b}"])
        ax.axhspan(lo, hi, color=f"C{j}", alpha=0.08)
        ax.plot(np.flatnonzero(both), un[both], ".", ms=1.5, color=f"C{j}",
                label=f"fingers {a}-{b}: window {hi - lo:.1f} deg")
    ax.set_xlabel("state")
    ax.set_ylabel("degrees")
    ax.legend(fontsize=7, markerscale=6)
    ax.set_title(f"three-finger gait on ellipse:2,1, needs {math.degrees(g.needed_range):.1f} degrees "
                 f"(checked: {c.ok})", fontsize=9)
    fig.tight_layout()
    path = Path(out) / "gait_pair_windows.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


if __name__ == "__main__":
    print(main(sys.argv[1] if len(sys.argv) > 1 else "."))
