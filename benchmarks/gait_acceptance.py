"""Finger gaits: the acceptance table (720 degrees both ways) and what each gait needs on each object.

For every object (the ellipse, two superellipses, three Fourier curves, a rounded rectangle) and every gait
(three fingers; four by pairs; four by cyclic replacement), both directions: plan, check independently, and
record the smallest range the gait needs, the number of states and the time. The acceptance limits are 190
degrees (three fingers) and 100 (pairs); the cyclic gait is planned with 180.
Run: ``python benchmarks/gait_acceptance.py``; writes ``results/gait_acceptance.json``.
"""

from __future__ import annotations

import math
import platform
import time
from pathlib import Path

from polydactyl.errors import PolydactylError
from polydactyl.gaits import check, plan_gait
from polydactyl.io import write_json

HERE = Path(__file__).parent
EX = HERE.parent / "examples" / "gaits"
OBJECTS = ["ellipse:2,1", "superellipse:2,1,4", "superellipse:1.5,1,3", str(EX / "fourier_lozenge.json"),
           str(EX / "fourier_egg.json"), str(EX / "fourier_pebble.json"), str(EX / "rounded_rectangle.json")]
GAITS = [(3, "three", 190.0), (4, "pairs", 100.0), (4, "cyclic", 180.0)]


def main() -> None:
    rows = []
    for obj in OBJECTS:
        for k, style, limit in GAITS:
            for sign in (1, -1):
                t = time.perf_counter()
                name = Path(obj).name if obj.endswith(".json") else obj
                row = {"object": name, "fingers": k, "style": style, "rotate_deg": sign * 720,
                       "limit_deg": limit}
                try:
                    g = plan_gait(obj, fingers=k, style=style, rotate=math.radians(sign * 720),
                                  range=math.radians(limit), mu=0.3)
                    c = check(g)
                    row.update(ok=c.ok, needed_deg=math.degrees(c.needed_range), states=c.states)
                except PolydactylError as e:
                    needed = math.degrees(getattr(e, "needed", math.nan))
                    row.update(ok=False, error=str(e), needed_deg=needed)
                row["seconds"] = time.perf_counter() - t
                rows.append(row)
                print(f"{row['object']:24s} {style:6s} {sign * 720:5d}: "
                      f"{'ok' if row['ok'] else 'FAIL'} needs {row['needed_deg']:.2f} deg "
                      f"({row.get('states', '-')} states, {row['seconds']:.1f} s) {row.get('error', '')}")
    write_json(HERE / "results" / "gait_acceptance.json",
               {"machine": platform.processor() or platform.machine(), "mu": 0.3, "rows": rows})


if __name__ == "__main__":
    main()
