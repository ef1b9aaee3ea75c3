"""Process pools: no worker outlives a ``kill -9`` of its command, and scripts need no ``__main__`` guard."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

pytest.importorskip("pyarrow")
trimesh = pytest.importorskip("trimesh")


def _objects(folder: Path, n: int) -> Path:
    folder.mkdir()
    for i in range(n):
        m = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
        m.apply_scale([1.0 + 0.1 * i, 0.8, 0.6])
        m.export(folder / f"e{i}.obj")
    return folder


def _descendants(pid: int) -> set[int]:
    out: set[int] = set()
    todo = [pid]
    while todo:
        p = todo.pop()
        for task in Path(f"/proc/{p}/task").glob("*"):
            try:
                kids = (task / "children").read_text().split()
            except OSError:
                continue
            for k in map(int, kids):
                if k not in out:
                    out.add(k)
                    todo.append(k)
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _kill_and_watch(cmd: list[str], cwd: Path, want: int) -> tuple[set[int], list[int]]:
    proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    kids: set[int] = set()
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and proc.poll() is None:
        kids = _descendants(proc.pid)
        if len(kids) >= want:
            break
        time.sleep(0.2)
    assert proc.poll() is None, "the command ended before its workers started"
    assert len(kids) >= want, f"only {len(kids)} child processes appeared"
    time.sleep(1.0)  # the workers are busy
    kids |= _descendants(proc.pid)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    time.sleep(5.0)
    left = [k for k in kids if _alive(k)]
    for k in left:  # do not leak them into the rest of the run
        os.kill(k, signal.SIGKILL)
    return kids, left


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_dataset_workers_exit_after_kill_9(tmp_path):
    src = _objects(tmp_path / "objs", 8)
    exe = [sys.executable, "-m", "polydactyl", "dataset", str(src), "--out", str(tmp_path / "ds"),
           "--workers", "2", "--tasks", "grips,minimal"]
    kids, left = _kill_and_watch(exe, tmp_path, want=3)  # two workers and the resource tracker
    assert not left, f"{len(left)} of {len(kids)} child processes still alive 5 s after kill -9"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_verify_workers_exit_after_kill_9(tmp_path):
    pytest.importorskip("mujoco")
    r = subprocess.run([sys.executable, "-m", "polydactyl", "grip", "box:0.1,0.06,0.04", "--json"],
                       capture_output=True, text=True, check=True)
    line = json.dumps(json.loads(r.stdout))
    (tmp_path / "g.jsonl").write_text((line + "\n") * 40)
    exe = [sys.executable, "-m", "polydactyl", "verify", "box:0.1,0.06,0.04", str(tmp_path / "g.jsonl"),
           "--workers", "2"]
    kids, left = _kill_and_watch(exe, tmp_path, want=2)
    assert not left, f"{len(left)} of {len(kids)} child processes still alive 5 s after kill -9"


def test_script_without_main_guard(tmp_path):
    """The docs' dataset snippet runs as a plain script with two workers (no ``__main__`` guard)."""
    src = _objects(tmp_path / "objs", 2)
    script = tmp_path / "label.py"
    script.write_text(textwrap.dedent(f"""
        from polydactyl.dataset import DatasetOptions, build_dataset
        s = build_dataset([{str(src)!r}], {str(tmp_path / 'ds')!r}, DatasetOptions(tasks=("grips",)),
                          workers=2)
        print("LABELLED", s.done, s.failed)
    """))
    r = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.count("LABELLED") == 1 and "LABELLED 2 0" in r.stdout, r.stdout
