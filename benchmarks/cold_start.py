"""Cold start: the first ``polydactyl demo`` with no compiled kernels cached, the second with them.

numba compiles each kernel on its first call and caches it on disk; a fresh install has no cache. The cold
run points ``NUMBA_CACHE_DIR`` at an empty folder, so it compiles everything the demo uses; the warm run
reuses that folder. A third, in-process run records numba's compile events by kernel (inclusive of the
kernels each one calls), which says where the cold seconds go.

Run: ``python benchmarks/cold_start.py``; writes ``results/cold_start.json``. Target (issue #29): the first
demo in a fresh environment in <= 20 s.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RESULTS = Path(__file__).parent / "results"

_EVENTS = r"""
import collections, json, sys, time
from numba.core import event
inclusive = collections.defaultdict(float)
starts = {}
class Timer(event.Listener):
    def on_start(self, ev):
        starts[(id(ev.data["dispatcher"]), str(ev.data["args"]))] = time.perf_counter()
    def on_end(self, ev):
        d = ev.data["dispatcher"]
        t0 = starts.pop((id(d), str(ev.data["args"])), None)
        if t0 is not None:
            inclusive[d.py_func.__module__ + "." + d.py_func.__qualname__] += time.perf_counter() - t0
event.register("numba:compile", Timer())
from polydactyl.cli import main
try:
    main(["demo", "--out", sys.argv[1], "--no-figure"])
except SystemExit:
    pass
top = sorted(inclusive.items(), key=lambda kv: -kv[1])
print(json.dumps([[k, v] for k, v in top if k.startswith("polydactyl")][:15]))
"""


def _run(argv: list[str], env: dict[str, str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(argv, env=env, capture_output=True, check=True)
    return time.perf_counter() - t0


def main() -> None:
    exe = [sys.executable, "-m", "polydactyl"]
    results: dict[str, object] = {"benchmark": "cold start of polydactyl demo", "target_s": 20.0}
    with tempfile.TemporaryDirectory() as tmp:
        cache = Path(tmp) / "numba-cache"
        cache.mkdir()
        env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
        out = str(Path(tmp) / "demo")
        results["cold_s"] = _run([*exe, "demo", "--out", out], env)
        results["warm_s"] = _run([*exe, "demo", "--out", out], env)
        results["cached_kernels"] = len(list(cache.rglob("*.nbi")))
        results["cache_mb"] = sum(f.stat().st_size for f in cache.rglob("*") if f.is_file()) / 2**20
        events = Path(tmp) / "events"
        events.mkdir()
        env2 = {**os.environ, "NUMBA_CACHE_DIR": str(events)}
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-c", _EVENTS, str(Path(tmp) / "demo2")], env=env2,
                           capture_output=True, text=True, check=True)
        results["cold_no_figures_s"] = time.perf_counter() - t0
        results["compile_seconds_inclusive_top15"] = json.loads(r.stdout.strip().splitlines()[-1])
    print(json.dumps(results, indent=2))
    (RESULTS / "cold_start.json").write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
