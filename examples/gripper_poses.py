"""Where does a Franka Hand go on a 6 x 4 x 3 cm box? Its five best collision-free poses.

``pd.gripper_poses`` turns the box's exact antipodal face pairs into poses (approach swept about each
chord, palm and fingers checked free of the box by FCL) ranked by soft-finger epsilon x robustness to a
5 mm / 5 degree pose error; the figure draws the gripper's boxes at the best five.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import polydactyl as pd
from polydactyl.viz.grippers import plot_gripper_poses


def main(out):
    box = pd.load("box:0.06,0.04,0.03")
    res = pd.gripper_poses(box, "franka", mu=0.5, top=5)
    path = Path(out) / "gripper_poses.png"
    plot_gripper_poses(box, res, res.gripper, str(path))
    print(f"{res.collision_free} collision-free poses from {res.chords} chords in {res.seconds:.2f} s; "
          f"best quality {res[0].quality:.4g} (robustness {res[0].robustness:.2f})")
    return path


if __name__ == "__main__":
    print(main(sys.argv[1] if len(sys.argv) > 1 else "."))
