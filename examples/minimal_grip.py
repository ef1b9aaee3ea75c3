"""Seven frictionless fingers holding a box in force closure (one figure).

The minimal grip of Markenscoff, Ni and Papadimitriou's bound (D + 1 = 7 fingers in 3D), found by one LP per
face tuple seeded by the Mishra-Schwartz-Sharir 12-finger grip, and certified by the closure LP.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import polydactyl as pd
from polydactyl.viz import plot_grip


def main(out):
    g = pd.grip("box:2,1,0.5", "minimal", budget=5)
    path = Path(out) / "minimal_grip.png"
    plot_grip(g, g.solid, path)
    return path


if __name__ == "__main__":
    print(main(sys.argv[1] if len(sys.argv) > 1 else "."))
