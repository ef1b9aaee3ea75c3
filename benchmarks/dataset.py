"""Dataset throughput: the whole pybullet_data corpus through ``polydactyl dataset``, on this machine.

1. Every mesh file and URDF of pybullet_data (2,283 inputs) with the default tasks (MSS equilibrium and
   closure grips, the 5 best planned 3-finger grasps at 1 s, the 5 best antipodal face pairs; default finger
   size), 2 local workers: objects per hour per core, grasps per second, failures by reason.
2. The same on a subset of 60 objects with 1 and with 2 local workers (the speedup), and through a Dask
   ``LocalCluster`` of 2 worker processes (the same tasks on the cluster path). The 1-worker run gives
   objects/s/core directly, with the worker seconds of each task; a second 1-worker run adds minimal grips.

Run: ``python benchmarks/dataset.py [--subset-only]``; writes ``results/dataset.json`` (``--subset-only``
keeps the full-corpus entry of the previous run).
"""

from __future__ import annotations

import glob
import os
import platform
import shutil
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

from polydactyl.dataset import DatasetOptions, build_dataset, read_dataset
from polydactyl.io import write_json

HERE = Path(__file__).parent
RESULTS = HERE / "results"


def corpus() -> list[str]:
    import pybullet_data

    root = pybullet_data.getDataPath()
    return sorted(glob.glob(os.path.join(root, "**", "*.obj"), recursive=True)
                  + glob.glob(os.path.join(root, "**", "*.stl"), recursive=True)
                  + glob.glob(os.path.join(root, "**", "*.urdf"), recursive=True))


def run(files: list[str], options: DatasetOptions | None = None, **kw) -> dict:
    out = Path(tempfile.mkdtemp(prefix="pd-dataset-"))
    try:
        s = build_dataset(files, out, options or DatasetOptions(), progress=False, **kw)
        objects, grasps = read_dataset(out)
        reasons = Counter(f["error"].split(":")[0] for f in s.failures)
        per_task = grasps.groupby("task")["seconds"].sum().to_dict() if len(grasps) else {}
        return {"objects": s.objects, "done": s.done, "failed": s.failed, "grasps": s.grasps,
                "seconds": s.seconds, "objects_per_hour": 3600 * s.objects / s.seconds,
                "grasps_per_second": s.grasps / s.seconds, "failure_kinds": dict(reasons),
                "grasp_seconds_by_task": per_task, "worker_seconds_by_task": dict(s.task_seconds),
                "failed_tasks": s.failed_tasks,
                "force_closure_fraction": float(grasps["force_closure"].mean()) if len(grasps) else None}
    finally:
        shutil.rmtree(out, ignore_errors=True)


def main() -> None:
    files = corpus()
    cores = os.cpu_count() or 1
    result: dict = {"machine": {"python": platform.python_version(), "cpus": cores}, "inputs": len(files)}
    subset = files[:: max(1, len(files) // 60)][:60]
    one = run(subset, workers=1)
    one["objects_per_second_per_core"] = one["objects"] / one["seconds"]
    two = run(subset, workers=2)
    result["subset"] = {"1 worker": one, "2 workers": two, "speedup": one["seconds"] / two["seconds"]}
    tasks = (*DatasetOptions().tasks, "minimal")
    mini = run(subset, DatasetOptions(tasks=tasks), workers=1)
    mini["objects_per_second_per_core"] = mini["objects"] / mini["seconds"]
    result["subset"]["1 worker, with minimal grips"] = mini
    print("subset:", {k: (v["seconds"] if isinstance(v, dict) else v) for k, v in result["subset"].items()})
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        t = time.perf_counter()
        result["subset"]["dask LocalCluster (2 workers)"] = run(subset, scheduler=client)
        result["subset"]["dask seconds incl. nothing else"] = time.perf_counter() - t
    print("dask:", result["subset"]["dask LocalCluster (2 workers)"]["seconds"])
    if "--subset-only" in sys.argv and (RESULTS / "dataset.json").is_file():
        import json

        old = json.loads((RESULTS / "dataset.json").read_text(encoding="utf-8"))
        if "full corpus, 2 workers" in old:
            result["full corpus, 2 workers"] = {**old["full corpus, 2 workers"], "from_an_earlier_run": True}
    if "--subset-only" not in sys.argv:
        full = run(files, workers=2)
        full["objects_per_hour_per_core"] = full["objects_per_hour"] / 2
        result["full corpus, 2 workers"] = full
        print("full:", {k: v for k, v in full.items() if k != "grasp_seconds_by_task"})
    RESULTS.mkdir(exist_ok=True)
    write_json(RESULTS / "dataset.json", result)


if __name__ == "__main__":
    main()
