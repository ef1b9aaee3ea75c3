"""Run every example script and check that each wrote its figure (used by CI and the docs' gallery).

Usage: ``python examples/run_all.py [--out DIR]`` (default: a temporary folder). Exits 1 if an example wrote
no figure.
"""

import argparse
import runpy
import sys
import tempfile
from pathlib import Path

here = Path(__file__).parent


def run(out: Path) -> list[tuple[Path, Path]]:
    """Run every example into ``out``; return (script, figure) pairs (the figure may be missing)."""
    done = []
    for script in sorted(here.glob("*.py")):
        if script.name == "run_all.py":
            continue
        mod = runpy.run_path(str(script))
        done.append((script, Path(mod["main"](str(out)))))
    return done


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default=None, help="keep the figures in this folder")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out) if args.out else Path(tmp)
        out.mkdir(parents=True, exist_ok=True)
        failures = 0
        for script, path in run(out):
            ok = path.exists() and path.stat().st_size > 1000
            print(f"{script.name}: {'ok' if ok else 'NO FIGURE'} -> {path.name}")
            failures += not ok
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
