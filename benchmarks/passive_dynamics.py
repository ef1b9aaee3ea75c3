"""Passive closure sets against damped simulations: Shapiro et al.'s (2001) ellipse examples and a 3D grasp.

For each passive force-closure grasp in ``examples/passive/``: the sets (time, volumes with bounds, margins),
then 100 external wrenches (50 predicted reachable, 50 not, all at least 5% of the set's half-widths from the
sampled boundary) simulated with the damped dynamics, the wrench ramped in over 30 slow time constants and
also applied at once. Reported: agreement of the path prediction (``PassiveSets.reachable``) and of the bare
image test (``PassiveSets.contains``) with the ramped runs, and of the path prediction with the step runs.
The paper's own settings (K = I, preloads 50 and 25/25/50) are unstable and have no sets; they are recorded
with their Hessians. Run: ``python benchmarks/passive_dynamics.py``; writes ``results/passive_dynamics.json``.
"""

from __future__ import annotations

import platform
import time
from pathlib import Path

from polydactyl.io import write_json
from polydactyl.passive import decide, dynamic_check, passive_sets, read_spec

HERE = Path(__file__).parent
RESULTS = HERE / "results"
EXAMPLES = HERE.parent / "examples" / "passive"
CASES = [
    ("seed_two_fingers.json", 0), ("seed_three_fingers.json", 0),
    ("two_fingers_low_preload.json", 100), ("two_fingers_stiff.json", 100), ("three_fingers_stiff.json", 100),
    ("rigid_and_compliant.json", 60), ("sphere_three_fingers.json", 40),
]


def main() -> None:
    out = []
    for name, n in CASES:
        spec = read_spec(str(EXAMPLES / name))
        d = decide(spec.grasp)
        row = {"spec": name, "passive_force_closure": d.passive_force_closure, "stable": d.stable,
               "hessian_eigenvalues": d.hessian_eigenvalues.tolist(), "preload_limit": d.preload_limit,
               "stiffness_limit": d.stiffness_limit}
        if d.passive_force_closure and n:
            t = time.perf_counter()
            S = passive_sets(spec.grasp)
            row["sets_seconds"] = time.perf_counter() - t
            row["sets"] = S.summary()
            t = time.perf_counter()
            c = dynamic_check(S, samples=n, mass=spec.mass, inertia=spec.inertia, step=True, seed=1)
            row["check_seconds"] = time.perf_counter() - t
            row["dynamic_check"] = c.to_dict()
            print(f"{name}: sets {row['sets_seconds']:.1f} s, volume {S.volume:.4g} "
                  f"[{S.volume_bounds[0]:.3g}, {S.volume_bounds[1]:.3g}], wrench margin "
                  f"{S.wrench_margin:.4g}; "
                  f"{n} sims {row['check_seconds']:.0f} s: agreement {c.agreement:.1%} (image "
                  f"{c.agreement_image:.1%}, step {c.agreement_step:.1%}) {c.outcomes}")
        else:
            print(f"{name}: passive force closure {d.passive_force_closure}, eigenvalues "
                  f"{d.hessian_eigenvalues.round(4).tolist()}")
        out.append(row)
    write_json(RESULTS / "passive_dynamics.json", {"machine": platform.processor() or platform.machine(),
                                                    "cases": out})


if __name__ == "__main__":
    main()
