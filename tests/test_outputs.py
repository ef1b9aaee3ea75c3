"""Output files: checked before any work, written atomically, no stray temporaries after a kill."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from polydactyl._output import atomic_output, check_output, check_output_dir, save_figure, sweep_stale
from polydactyl.cli import main
from polydactyl.errors import InvalidInputError


def test_check_output_refuses_before_work(tmp_path):
    with pytest.raises(InvalidInputError, match="unsupported format .xyz"):
        check_output(tmp_path / "g.xyz", ("png", "svg"), "--plot")
    with pytest.raises(InvalidInputError, match="does not exist; create it first"):
        check_output(tmp_path / "missing" / "g.png", ("png",), "--plot")
    with pytest.raises(InvalidInputError, match="is a folder"):
        check_output(tmp_path, ("png",), "--plot")
    assert not (tmp_path / "missing").exists()  # nothing created
    with pytest.raises(InvalidInputError, match="is a file"):
        (tmp_path / "f").write_text("x")
        check_output_dir(tmp_path / "f")
    with pytest.raises(InvalidInputError, match="parent"):
        check_output_dir(tmp_path / "a" / "b")


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    target = tmp_path / "g.png"
    fig = plt.figure()
    save_figure(fig, target)
    good = target.read_bytes()
    assert good[:4] == b"\x89PNG"

    class Boom(Exception):
        pass

    with pytest.raises(Boom), atomic_output(target) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(b"half")
        raise Boom
    assert target.read_bytes() == good
    assert sorted(os.listdir(tmp_path)) == ["g.png"]


def test_stale_temporaries_of_dead_processes_are_swept(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".polydactyl-tmp-{dead.pid}-abc.png"
    stale.write_bytes(b"x")
    live = tmp_path / f".polydactyl-tmp-{os.getpid()}-abc.png"
    live.write_bytes(b"x")
    assert sweep_stale(tmp_path) == [stale]
    assert live.exists() and not stale.exists()


@pytest.mark.slow
def test_killing_a_plot_leaves_the_previous_figure_intact(tmp_path):
    """Regression: killing `grip --plot g.png` left an empty or truncated file 8 times in 10."""
    target = tmp_path / "g.png"
    assert main(["grip", "box:2,1,0.5", "--plot", str(target)]) == 0
    good = target.read_bytes()
    for delay in (0.5, 1.0, 1.5, 2.0):
        p = subprocess.Popen([sys.executable, "-m", "polydactyl", "grip", "sphere", "--minimal", "--plot",
                              str(target)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(delay)
        p.send_signal(signal.SIGKILL)
        p.wait()
        data = target.read_bytes()
        assert data[:4] == b"\x89PNG" and len(data) > 1000
        if data != good:  # the run finished before the kill: a complete new figure
            good = data
    # the killed runs' temporaries are swept by the next write
    assert main(["grip", "box:2,1,0.5", "--plot", str(target)]) == 0
    assert sorted(os.listdir(tmp_path)) == ["g.png"]


def test_every_command_takes_the_object_options(tmp_path, capsys):
    from polydactyl.cli import cli

    for name, cmd in cli.commands.items():
        params = {p.name for p in cmd.params}
        takes_object = any(getattr(p, "metavar", None) and "OBJECT" in str(p.metavar) for p in cmd.params)
        if takes_object and name not in ("dataset", "relabel"):  # both label with the dataset loader
            assert {"repair", "body", "clean"} <= params, name
    # two disjoint boxes in one file: by default their union, --body picks one
    import numpy as np
    import trimesh

    a = trimesh.creation.box((1, 1, 1))
    b = trimesh.creation.box((1, 1, 1))
    b.apply_translation((3, 0, 0))
    path = tmp_path / "two.stl"
    trimesh.util.concatenate([a, b]).export(path)
    assert main(["grip", str(path), "--body", "0", "--json"]) == 0
    out = capsys.readouterr().out
    import json

    pts = np.array([c["point"] for c in json.loads(out)["contacts"]])
    assert pts[:, 0].max() < 1.0 or pts[:, 0].min() > 2.0  # all on one body
    assert main(["grip", str(path), "--body", "7"]) == 2
