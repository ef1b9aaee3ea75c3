"""Start-up time of ``import polydactyl`` and of every ``polydactyl`` command (``--help``), beside
``python -c "import numpy"`` and ``import numpy, scipy.optimize`` measured in the same run.

Each is a fresh interpreter, timed wall-clock from spawn to exit; the median of ``--repeat`` runs (after one
warm-up run, so the OS file cache is warm as it is for a user who has just installed the package).
Writes ``results/startup.json``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).parent


def _time(argv: list[str], repeat: int) -> dict[str, float]:
    subprocess.run(argv, capture_output=True, check=False)
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(argv, capture_output=True, check=False)
        runs.append(time.perf_counter() - t0)
    return {"median_s": statistics.median(runs), "min_s": min(runs), "max_s": max(runs)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--out", default=str(HERE / "results" / "startup.json"))
    args = ap.parse_args()
    py = sys.executable
    cli = [py, "-m", "polydactyl"]
    from polydactyl.cli import cli as group

    cases: dict[str, list[str]] = {
        "python -c pass": [py, "-c", "pass"],
        "import numpy": [py, "-c", "import numpy"],
        "import numpy, scipy.optimize": [py, "-c", "import numpy, scipy.optimize"],
        "import polydactyl": [py, "-c", "import polydactyl"],
        "polydactyl --help": [*cli, "--help"],
        "polydactyl shapes": [*cli, "shapes"],
        "polydactyl --version": [*cli, "--version"],
    }
    for name in sorted(group.commands):
        cases[f"polydactyl {name} --help"] = [*cli, name, "--help"]
    cases["polydactyl info box:2,1,0.5"] = [*cli, "info", "box:2,1,0.5"]
    cases["import polydactyl; force_closure (cached kernels)"] = [
        py, "-c", "import polydactyl as pd; pd.force_closure([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], mu=0.3)"]
    results = {}
    for name, argv in cases.items():
        results[name] = _time(argv, args.repeat)
        print(f"{name:55s} {results[name]['median_s'] * 1000:7.0f} ms")
    doc = {"benchmark": "startup", "repeat": args.repeat, "python": sys.version.split()[0],
           "targets": {"polydactyl --help": 0.5, "polydactyl shapes": 0.5, "import polydactyl": 1.0},
           "results": results}
    Path(args.out).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
