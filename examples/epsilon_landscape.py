"""Where should fingers 2 and 3 go? The epsilon landscape of an ellipse, and the planned optimum.

Finger 1 sits at the end of the major axis; fingers 2 and 3 range over the boundary. The batched exact L1
epsilon (mu 0.4, torques about the centre over the largest radius) of all 120 x 120 placements is drawn as a
map (0 where not force closure); the right panel shows the best 3-finger grasp ``pd.plan`` finds anywhere.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import polydactyl as pd
from polydactyl.viz import plot_grasp_2d


def main(out):
    e = pd.load("ellipse:2,1")
    mu = 0.4
    t = np.linspace(0, e.period, 120, endpoint=False) + 1e-3
    t2, t3 = np.meshgrid(t, t, indexing="ij")
    tt = np.stack([np.zeros(t2.size), t2.ravel(), t3.ravel()], axis=1)
    keep = (np.abs(tt[:, 1] - tt[:, 2]) > 1e-9)
    pts = e.point(tt[keep])
    nrm = e.normal(tt[keep])
    frame = {"torque_reference": e.centroid, "torque_scale": e.largest_radius}
    eps = np.zeros(t2.size)
    eps[keep] = pd.epsilon(pts, nrm, mu, **frame).value
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9, 3.8))
    im = ax.imshow(eps.reshape(t2.shape).T, origin="lower", extent=(0, 360, 0, 360), cmap="viridis")
    fig.colorbar(im, ax=ax, label="epsilon (L1)")
    ax.set_xlabel("finger 2 parameter (degrees)")
    ax.set_ylabel("finger 3 parameter (degrees)")
    ax.set_title(f"ellipse 2 x 1, mu = {mu}, finger 1 at (2, 0)", fontsize=9)
    res = pd.plan(e, 3, mu, budget=1.0, seed=0)
    g = res.best
    outline = e.point(np.linspace(0, e.period, 400, endpoint=False))
    plot_grasp_2d(g.points, g.normals, mu, forces=np.asarray(g.certificate.forces), outline=outline,
                  ax=bx, title=f"planned: epsilon {g.epsilon:.3f} (map best {eps.max():.3f})")
    fig.tight_layout()
    path = Path(out) / "epsilon_landscape.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


if __name__ == "__main__":
    print(main(sys.argv[1] if len(sys.argv) > 1 else "."))
