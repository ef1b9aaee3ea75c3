"""Run every benchmark in this folder; each writes its JSON into benchmarks/results/.

Usage: ``python benchmarks/run.py [name ...]`` (default: all), then the summary table;
``python benchmarks/run.py --table`` writes the table only, from the JSON already in ``results/``.
Benchmarks are measurements, not tests: they compare polydactyl with named peers side by side, in one
process, on the same inputs.

The table (``results/summary.json``, and the section of ``docs/performance.md`` between its markers) has
one row per figure that the performance targets name: today's value, the peer's, the target, and the JSON
it comes from, so that a regression shows on the next run.
"""

from __future__ import annotations

import json
import runpy
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

HERE = Path(__file__).parent
BENCHMARKS = [
    "closure_throughput", "objects_throughput", "grip_scaling", "finger_counts", "antipodal_pairs",
    "epsilon_throughput", "planner_vs_baseline", "grip_retention", "antipodal_face_pairs",
    "enclosing_triangle", "groping", "passive_dynamics", "gait_acceptance", "regions", "projection",
    "physics_agreement", "physics_speed", "gripper_poses", "linf_epsilon", "startup", "icr", "budgets",
    "corpus_synthesis", "memory_audit", "cold_start", "robust_epsilon",
    "relabel", "hand_grasps",
]
RESULTS = HERE / "results"
DOC = HERE.parent / "docs" / "performance.md"
START, END = "<!-- summary:start -->", "<!-- summary:end -->"


def _load(name: str) -> Any:
    path = RESULTS / f"{name}.json"
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else None


def _measured(path: Path) -> str:
    """The day a result was written: its last commit, or its file time if it changed since (or no git)."""
    try:
        dirty = subprocess.run(["git", "status", "--porcelain", "--", str(path)], capture_output=True,
                               text=True, cwd=HERE, check=True).stdout.strip()
        day = subprocess.run(["git", "log", "-1", "--format=%cs", "--", str(path)], capture_output=True,
                             text=True, cwd=HERE, check=True).stdout.strip()
        if day and not dirty:
            return day
    except (OSError, subprocess.CalledProcessError):
        pass
    return time.strftime("%Y-%m-%d", time.gmtime(path.stat().st_mtime))


def _rows() -> list[dict[str, str]]:
    """Every row of the summary: (work, ours, peer, target, source); '-' where a result is missing."""
    rows: list[dict[str, str]] = []

    def row(work: str, source: str, fn: Callable[[Any], tuple[str, str, str]]) -> None:
        data = _load(source)
        try:
            ours, peer, target = fn(data) if data is not None else ("not measured", "-", "-")
        except (KeyError, IndexError, TypeError, ValueError):
            ours, peer, target = "not in this result", "-", "-"
        when = "-" if data is None else _measured(RESULTS / f"{source}.json")
        rows.append({"work": work, "ours": ours, "peer": peer, "target": target,
                     "source": f"{source}.json", "measured": when})

    def closure(k: int) -> Callable[[Any], tuple[str, str, str]]:
        def f(d: Any) -> tuple[str, str, str]:
            c = next(c for c in d["cases"] if c["contacts"] == k)
            hs = c["peers_per_s"]["highspy passModel"]
            return (f"{c['polydactyl_batch_per_s']:,.0f} /s",
                    f"highspy {hs:,.0f} /s (x{c['polydactyl_batch_per_s'] / hs:.0f})",
                    ">= 250,000 /s and >= 100x highspy")
        return f

    def exact(k: int) -> Callable[[Any], tuple[str, str, str]]:
        def f(d: Any) -> tuple[str, str, str]:
            c = next(c for c in d["exact_cones"] if c["contacts"] == k)
            return (f"{c['margin_false_us_per_grasp']:.0f} us/grasp, {c['verdict_mismatches']} mismatches",
                    f"SOCP every grasp {c['socp_us_per_grasp']:.0f} us (x{c['speedup']:.0f})",
                    "<= 100 us/grasp")
        return f

    def eps(d: Any) -> tuple[str, str, str]:
        sp = d["seconds_per_grasp"]
        x = d["speedup_vs_qhull"]["epsilon_api_mixed"]
        one = d.get("one_grasp_per_call")
        single = (f"; one grasp per call {one['polydactyl_epsilon_ms']:.2f} ms" if one else "")
        peer = (f"; per call {one['qhull_ms']:.2f} ms (x{one['speedup']:.0f})" if one else "")
        return (f"{sp['polydactyl_epsilon_mixed'] * 1e3:.2f} ms/grasp (batched){single}",
                f"qhull {sp['qhull_every_grasp'] * 1e3:.2f} ms (x{x:.0f}){peer}",
                ">= 10x qhull; one epsilon <= 0.4 ms")

    def linf(d: Any) -> tuple[str, str, str]:
        med = "/".join(f"{r['support_ms']['median']:.0f}" for r in d["rows"])
        mx = "/".join(f"{r['support_ms']['max']:.0f}" for r in d["rows"])
        ks = "/".join(str(r["contacts"]) for r in d["rows"])
        return (f"median {med} ms, max {mx} ms at {ks} contacts", "Qhull of the Minkowski sum",
                "median <= 20 ms, max <= 100 ms")

    def grip(d: Any) -> tuple[str, str, str]:
        s = d["side_by_side"]
        return (f"{s['polydactyl_fast_s']:.2f} s on {s['wrenches']:,} wrenches",
                f"HiGHS basic solution {s['highs_bfs_s']:.1f} s (x{s['speedup_vs_highs']:.0f})",
                ">= 3x HiGHS")

    def memory(d: Any) -> tuple[str, str, str]:
        parts = [f"{c['function']}: {c['kb_per_unit_at_largest']:.1f} kB/{c['size'][:-1]}"
                 + (f", slope {c['loglog_slope']:.2f}" if c["loglog_slope"] else "") for c in d["cases"]]
        return "<br>".join(parts), "-", "linear (slope <= 1.1)"

    def dataset(d: Any) -> tuple[str, str, str]:
        one = d["subset"]["1 worker"]
        mini = d["subset"]["1 worker, with minimal grips"]
        full = d.get("full corpus, 2 workers")
        text = (f"{one['objects_per_second_per_core']:.2f} objects/s/core; with minimal grips "
                f"{mini['objects_per_second_per_core']:.2f} (60 objects, 1 worker)")
        if full:
            text += (f"; full corpus, 2 workers: {full['objects_per_hour_per_core'] / 3600:.2f} per core"
                     + (" (an earlier version)" if full.get("from_an_earlier_run") else ""))
        return text, "-", ">= 1 object/s/core; >= 0.5 with minimal grips"

    def cold(d: Any) -> tuple[str, str, str]:
        return (f"cold {d['cold_s']:.0f} s, warm {d['warm_s']:.0f} s ({d['cached_kernels']} kernels)", "-",
                f"<= {d['target_s']:.0f} s cold")

    def startup(d: Any) -> tuple[str, str, str]:
        r = d["results"]
        imp, hlp = r["import polydactyl"]["median_s"], r["polydactyl --help"]["median_s"]
        return (f"import {imp:.2f} s, --help {hlp:.2f} s",
                f"import numpy, scipy.optimize {r['import numpy, scipy.optimize']['median_s']:.2f} s",
                "import <= 1 s, --help <= 0.5 s")

    def intake(d: Any) -> tuple[str, str, str]:
        return (f"{100 * d['default_share']:.1f}% / {100 * d['repair_share']:.1f}% of {d['files']:,} files "
                f"({len(d['refusals_with_a_wrong_repair_verdict'])} wrong repair verdicts)", "-",
                ">= 99.5% with repair")

    row("batched force-closure decisions, 3 contacts x 8-edge pyramids", "closure_throughput", closure(3))
    row("batched force-closure decisions, 4 contacts x 8-edge pyramids", "closure_throughput", closure(4))
    row("exact cones, margin=False (pyramids, then the SOCP), 3 contacts", "closure_throughput", exact(3))
    row("exact cones, margin=False (pyramids, then the SOCP), 4 contacts", "closure_throughput", exact(4))
    row("exact L1 epsilon, 4 contacts x 8-edge pyramids", "epsilon_throughput", eps)
    row("L-infinity epsilon", "linf_epsilon", linf)
    row("MSS grip reduction on one big wrench set", "grip_scaling", grip)
    row("peak memory against input size", "memory_audit", memory)
    def robust(d: Any) -> tuple[str, str, str]:
        by = d["evaluations_per_second"]["by_fingers"]
        dex = sorted(r["dexnet_ms_per_evaluation"] for r in d["rows"])[len(d["rows"]) // 2]
        return (f"{by['3']:,.0f} / {by['4']:,.0f} perturbed evaluations/s (3 / 4 contacts); "
                f"{d['negatives']['negatives_per_second']:.0f} negatives/s",
                f"Dex-Net's recipe {dex:.0f} ms per evaluation", ">= 10,000 evaluations/s")

    row("dataset, default tasks", "dataset", dataset)
    row("robust epsilon, 100 perturbations per grasp", "robust_epsilon", robust)

    def relabel(d: Any) -> tuple[str, str, str]:
        g = d["grasps_per_second"]
        return (f"{g['median']:,.0f} grasps/s (median; {g['min']:,.0f}-{g['max']:,.0f})", "-", "reported")

    row("relabel 2,000 ACRONYM-style Franka poses per object", "relabel", relabel)

    def hands(d: Any) -> tuple[str, str, str]:
        parts = [f"{h} {s['success_rate'] * 100:.0f}% ({s['held']}/{s['simulated']}), "
                 f"{s['grasps_per_second_per_core']:.2f}/s" for h, s in d["summary"].items() if s]
        return ("; ".join(parts) + " (MuJoCo success, certified grasps per second per core)",
                "BODex 49.8 grasps/s per RTX 3090, > 75% success",
                ">= 80% success, >= 10 grasps per object in 10 s")

    row("dexterous hand grasps on 24 objects, replayed with the hand in MuJoCo", "hand_grasps", hands)
    row("first polydactyl demo without compiled kernels", "cold_start", cold)
    row("start-up", "startup", startup)
    row("pybullet_data loaded by default / with repair=True", "mesh_intake", intake)
    return rows


#: figures the performance page shows: results/<name> -> docs/images/<name>
FIGURES = {"memory_audit.png": "performance-memory.png", "grip_scaling.png": "performance-grip-scaling.png"}


def write_table() -> None:
    rows = _rows()
    for src, dst in FIGURES.items():
        if (RESULTS / src).is_file():
            shutil.copyfile(RESULTS / src, DOC.parent / "images" / dst)
    (RESULTS / "summary.json").write_text(json.dumps({"rows": rows}, indent=2) + "\n", encoding="utf-8")
    lines = ["| work | polydactyl | peer | target | measured | result |", "|---|---|---|---|---|---|"]
    lines += [f"| {r['work']} | {r['ours']} | {r['peer']} | {r['target']} | {r['measured']} | "
              f"`benchmarks/results/{r['source']}` |" for r in rows]
    if DOC.is_file():
        text = DOC.read_text(encoding="utf-8")
        if START in text and END in text:
            head, _, rest = text.partition(START)
            _, _, tail = rest.partition(END)
            DOC.write_text(head + START + "\n" + "\n".join(lines) + "\n" + END + tail, encoding="utf-8")
    print("\n".join(lines))


def main(argv: list[str]) -> int:
    if argv == ["--table"]:
        write_table()
        return 0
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
    write_table()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
