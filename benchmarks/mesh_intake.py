"""Mesh intake: what share of pybullet_data loads by default and with ``repair=True``, and what repair did.

Every mesh file and URDF of pybullet_data (the dataset benchmark's corpus) is loaded twice, by default and
with ``repair=True`` (CLI ``--repair``). For each default refusal we check that its message gives the right
verdict on repair, which the loader finds by trying it: "loads it, changing: ..." exactly when the repair
load succeeds, "does not fix it" when it fails (refusals that repair does not address, such as several bodies
without ``body=``, say neither). Every repair load records what it changed in ``Mesh.repairs``.

Run: ``python benchmarks/mesh_intake.py [--workers 2]``; writes ``results/mesh_intake.json``. Each load is
capped at ``CAP_S`` seconds (recorded as "timeout"). Target (issue #31): >= 99.5% of the corpus loads with
repair, every repair recorded.
"""

from __future__ import annotations

import argparse
import json
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from dataset import corpus  # the same inputs as the dataset benchmark (benchmarks/ is on the path)

HERE = Path(__file__).parent
RESULTS = HERE / "results"


CAP_S = 60.0  # per load; a load that takes longer is recorded as "timeout"


class _Cap(Exception):
    pass


def _alarm(*_: object) -> None:
    raise _Cap


def one(path: str) -> dict:
    import signal
    import warnings

    import polydactyl as pd
    from polydactyl.errors import PolydactylError

    warnings.simplefilter("ignore")
    signal.signal(signal.SIGALRM, _alarm)
    row: dict = {"path": path}
    t0 = time.perf_counter()
    try:
        signal.setitimer(signal.ITIMER_REAL, CAP_S)
        pd.load(path)
        row["default"] = "ok"
    except _Cap:
        row["default"], row["says"] = "timeout", "neither"
    except PolydactylError as exc:
        msg = str(exc)
        row["default"] = type(exc).__name__
        row["message"] = msg
        row["says"] = ("loads" if "repair=True (CLI: --repair) loads it" in msg
                       else "does_not_fix" if "does not fix it" in msg else "neither")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
    row["default_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    try:
        signal.setitimer(signal.ITIMER_REAL, CAP_S)
        m = pd.load(path, repair=True)
        row["repair"] = "ok"
        row["repairs"] = list(getattr(m, "repairs", ()))
    except _Cap:
        row["repair"], row["repair_message"] = "timeout", f"over {CAP_S:g} s"
    except PolydactylError as exc:
        row["repair"] = type(exc).__name__
        row["repair_message"] = str(exc)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
    row["repair_s"] = time.perf_counter() - t0
    return row


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--limit", type=int, default=None, help="the first N files only")
    args = ap.parse_args()
    files = corpus()[: args.limit]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(one, files, chunksize=8))
    n = len(rows)
    default_ok = sum(r["default"] == "ok" for r in rows)
    repair_ok = sum(r["repair"] == "ok" for r in rows)
    refused = [r for r in rows if r["default"] != "ok"]
    # a verdict, when given, must be right; and every refusal that repair fixes must say so
    wrong = [r["path"] for r in refused
             if r["says"] != "neither" and (r["says"] == "loads") != (r["repair"] == "ok")]
    silent = [r["path"] for r in refused if r["repair"] == "ok" and r["says"] != "loads"]
    neither = Counter(r["default"] for r in refused if r["says"] == "neither")
    repaired = [r for r in rows if r["repair"] == "ok" and r["default"] != "ok"]
    kinds = Counter(x.split(" (")[0].split(":")[0] for r in repaired for x in r["repairs"])
    result = {
        "benchmark": "mesh intake of pybullet_data, by default and with repair=True",
        "files": n,
        "seconds": time.perf_counter() - t0,
        "workers": args.workers,
        "default_loads": default_ok,
        "default_share": default_ok / n,
        "repair_loads": repair_ok,
        "repair_share": repair_ok / n,
        "target_repair_share": 0.995,
        "rescued_by_repair": len(repaired),
        "rescued_without_recorded_repairs": sum(not r["repairs"] for r in repaired),
        "repairs_by_kind": dict(kinds.most_common()),
        "default_refusals_by_type": dict(Counter(r["default"] for r in refused)),
        "refusals_with_a_wrong_repair_verdict": wrong,
        "rescued_by_repair_without_saying_so": silent,
        "refusals_with_no_repair_verdict_by_type": dict(neither),
        "slowest_repair_loads_s": sorted(([round(r["repair_s"], 1), r["path"]] for r in rows),
                                         reverse=True)[:10],
        "still_refused_with_repair": [{"path": r["path"], "error": r.get("repair_message", "")[:300]}
                                      for r in rows if r["repair"] != "ok"],
    }
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "mesh_intake.json").write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    print(json.dumps({k: v for k, v in result.items() if k != "still_refused_with_repair"}, indent=2))
    print(f"still refused with repair: {len(result['still_refused_with_repair'])}")


if __name__ == "__main__":
    main()
