"""A grasp that holds and one that escapes, in MuJoCo (one figure; needs the physics extra).

On a 10 x 6 x 4 cm box: the closure grip with the default finger size holds every test load; the
equilibrium-only grip (4 frictionless fingers, certified not force closure) lets the box escape in the
directions its certificate names. Top: final displacement against the load (0.1, 0.25 and 1 N: 2%, 5% and
20% of the 5 N preload), one line per direction; bottom: displacement over time at 0.1 N.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import polydactyl as pd
from polydactyl.viz import plot_load_response, plot_verification


def main(out_dir="."):
    box = pd.load("box:0.1,0.06,0.04")
    size = pd.FingerSize.auto(box)
    held = pd.verify(box, pd.grip(box, "closure", finger_radius=size.radius, clearance=size.clearance))
    escaped = pd.verify(box, pd.grip(box, "equilibrium", finger_radius=size.radius, clearance=size.clearance))
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharey="row")
    plot_load_response(held, axes[0, 0], title=f"closure grip ({len(held.preloads)} fingers): holds")
    plot_load_response(escaped, axes[0, 1],
                       title=f"equilibrium grip ({len(escaped.preloads)} fingers): escapes")
    plot_verification(held, axes[1, 0])
    plot_verification(escaped, axes[1, 1])
    fig.tight_layout()
    path = Path(out_dir) / "physics_verification.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


if __name__ == "__main__":
    print(main(sys.argv[1] if len(sys.argv) > 1 else "."))
