"""Run every benchmark in this folder; each writes its JSON into benchmarks/results/.

Usage: ``python benchmarks/run.py [name ...]`` (default: all). Benchmarks are measurements, not tests: they
compare polydactyl with named peers side by side, in one process, on the same inputs.
"""

from __future__ import annotations

import runpy
import sys
from pathlib import Path

HERE = Path(__file__).parent
BENCHMARKS = [
    "closure_throughput", "objects_throughput", "grip_scaling", "finger_counts", "antipodal_pairs",
    "epsilon_throughput", "planner_vs_baseline", "grip_retention", "antipodal_face_pairs",
    "enclosing_triangle", "groping", "passive_dynamics", "gait_acceptance", "regions", "projection",
    "physics_agreement", "physics_speed", "gripper_poses", "linf_epsilon", "startup", "icr", "budgets",
    "corpus_synthesis",
]


def main(argv: list[str]) -> int:
    names = argv or BENCHMARKS
    for name in names:
        if name not in BENCHMARKS:
            print(f"unknown benchmark {name!r}; choose from {BENCHMARKS}", file=sys.stderr)
            return 2
        print(f"== {name}")
        saved = sys.argv
        sys.argv = [str(HERE / f"{name}.py")]
        try:
            runpy.run_path(str(HERE / f"{name}.py"), run_name="__main__")
        finally:
            sys.argv = saved
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
