"""Run every example script and check that each wrote its figure (used by CI)."""

import runpy
import sys
import tempfile
from pathlib import Path

here = Path(__file__).parent
failures = 0
with tempfile.TemporaryDirectory() as out:
    for script in sorted(here.glob("*.py")):
        if script.name == "run_all.py":
            continue
        mod = runpy.run_path(str(script))
        path = Path(mod["main"](out))
        ok = path.exists() and path.stat().st_size > 1000
        print(f"{script.name}: {'ok' if ok else 'NO FIGURE'} -> {path.name}")
        failures += not ok
sys.exit(1 if failures else 0)
