"""Shapiro, Rimon and Burdick's (2001) ellipse grasps: preload destabilises; a stiff fix's closure set.

Left: the smallest eigenvalue of D^2 U at the initial grasp as the preloads are scaled, for the paper's two-
and three-finger settings (K = I; preloads 50 and 25/25/50 are scale 1) and for K = 30 I. The geometric term
of the rotation makes squeezing destabilise: at K = I both of the paper's settings are far past the limit.
Right: W_passive of the stiff three-finger grasp (projected on forces), the wrenches it balances passively.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from polydactyl.passive import PassiveGrasp, decide, passive_sets, read_spec

HERE = Path(__file__).parent / "passive"


def main(out="."):
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    scales = np.linspace(0.005, 1.2, 200)
    for name, style in (("seed_two_fingers.json", "-"), ("seed_three_fingers.json", "--")):
        g = read_spec(str(HERE / name)).grasp
        for k, color in ((1.0, "C3"), (30.0, "C0")):
            lam = []
            for s in scales:
                gs = PassiveGrasp.create(g.points, g.normals, g.mu, s * g.preload, stiffness=k * g.stiffness)
                lam.append(decide(gs).hessian_eigenvalues.min())
            ax.plot(scales, lam, style, color=color, label=f"{name.split('_')[1]} fingers, K = {k:g} I")
    ax.axhline(0, color="0.4", lw=0.8)
    ax.axvline(1, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("preload scale (1 = the paper's preloads)")
    ax.set_ylabel("smallest eigenvalue of D^2 U(0)")
    ax.set_yscale("symlog", linthresh=1)
    ax.legend(fontsize=7)
    ax.set_title("stable above 0: preload destabilises", fontsize=9)
    spec = read_spec(str(HERE / "three_fingers_stiff.json"))
    S = passive_sets(spec.grasp, resolution=24)
    w = S.boundary_w
    bx.scatter(w[:, 0], w[:, 1], c=w[:, 2], s=2, cmap="viridis")
    bx.plot(0, 0, "o", color="C3")
    bx.set_xlabel("f_x")
    bx.set_ylabel("f_y")
    bx.set_aspect("equal")
    bx.set_title(f"W_passive boundary (K = 30 I), colour: torque; wrench margin {S.wrench_margin:.3g}",
                 fontsize=9)
    fig.tight_layout()
    path = Path(out) / "passive_ellipse.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


if __name__ == "__main__":
    print(main(sys.argv[1] if len(sys.argv) > 1 else "."))
