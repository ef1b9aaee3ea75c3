"""Every snippet in README.md and docs/ runs as written.

Python blocks (```python) run in order, one namespace per file, in a fresh folder. Shell blocks (```bash) run
line by line through ``polydactyl.cli.main`` (``VAR="$(python -c ...)"`` assignments, ``$VAR``, globs and
``> FILE`` work as in a shell) in a folder holding ``meshes/`` and ``urdfs/`` (two small meshes, one URDF),
the folders the dataset examples assume. Install, lint, test and docs-build commands (pip, pytest, ruff,
mypy, mkdocs, ``bash .ci/run``) are what CI itself runs, so they are skipped here. Usage synopses are
```text blocks.
"""

from __future__ import annotations

import contextlib
import glob
import io
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SKIP_PREFIXES = (
    "python -m pip", "pip ", "ruff ", "mypy", "python -m pytest", "bash .ci/run", "mkdocs ",
    "python benchmarks/",  # measurements, minutes each: run by hand, never in the tests
)
SLOW_PYTHON = {"datasets.md"}  # builds a dataset with worker processes
SLOW_SHELL = {"README.md", "grippers.md", "physics.md", "datasets.md", "synthesis.md"}


def _blocks(path: Path, lang: str) -> list[str]:
    return re.findall(rf"^```{lang}\n(.*?)^```", path.read_text(encoding="utf-8"), flags=re.S | re.M)


def test_every_fenced_block_has_a_language():
    for path in DOCS:
        opening = re.findall(r"^```(\S*)$", path.read_text(encoding="utf-8"), flags=re.M)
        langs = opening[0::2]  # opening fences alternate with closing ones
        assert all(lang in ("python", "bash", "text", "json", "sql") for lang in langs), (path.name, langs)


def _python_cases():
    for path in DOCS:
        if _blocks(path, "python"):
            marks = [pytest.mark.slow] if path.name in SLOW_PYTHON else []
            yield pytest.param(path, id=path.name, marks=marks)


@pytest.mark.parametrize("path", list(_python_cases()))
def test_python_snippets_run(path, tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    monkeypatch.chdir(tmp_path)
    ns: dict = {"__name__": "__docs__"}
    for i, code in enumerate(_blocks(path, "python")):
        try:
            exec(compile(code, f"{path.name}[python block {i + 1}]", "exec"), ns)
        except Exception as exc:
            raise AssertionError(f"{path.name}, python block {i + 1} fails: {type(exc).__name__}: "
                                 f"{exc}") from exc


@pytest.fixture
def shell_folder(tmp_path):
    import trimesh

    (tmp_path / "meshes").mkdir()
    trimesh.creation.box(extents=(0.1, 0.06, 0.04)).export(tmp_path / "meshes" / "box.stl")
    trimesh.creation.icosphere(2, radius=0.05).export(tmp_path / "meshes" / "ball.stl")
    pb = pytest.importorskip("pybullet_data")
    shutil.copytree(Path(pb.getDataPath()) / "random_urdfs" / "000", tmp_path / "urdfs")
    shutil.copytree(ROOT / "examples", tmp_path / "examples")  # the docs cite the repository's examples
    return tmp_path


def _shell_cases():
    for path in DOCS:
        if _blocks(path, "bash"):
            marks = [pytest.mark.slow] if path.name in SLOW_SHELL else []
            yield pytest.param(path, id=path.name, marks=marks)


def _expand(word: str, env: dict[str, str]) -> list[str]:
    word = re.sub(r"\$\{?(\w+)\}?", lambda m: env.get(m.group(1), m.group(0)), word)
    return sorted(glob.glob(word)) or [word] if any(c in word for c in "*?[") else [word]


@pytest.mark.parametrize("path", list(_shell_cases()))
def test_shell_snippets_run(path, shell_folder, monkeypatch):
    from polydactyl.cli import main

    monkeypatch.chdir(shell_folder)
    env: dict[str, str] = {}
    ran = skipped = 0
    for block in _blocks(path, "bash"):
        for raw in block.splitlines():
            line = re.split(r"\s+#", raw)[0].strip()
            if not line or line.startswith("#"):
                continue
            if line.startswith(SKIP_PREFIXES):
                skipped += 1
                continue
            m = re.fullmatch(r'(\w+)="\$\(python -c \'(.*)\'\)"', line)
            if m:
                out = subprocess.run([sys.executable, "-c", m.group(2)], capture_output=True, text=True,
                                     check=True)
                env[m.group(1)] = out.stdout.strip()
                continue
            target = None
            if " > " in line:
                line, target = (x.strip() for x in line.split(" > ", 1))
            words = [w for part in shlex.split(line) for w in _expand(part, env)]
            assert words[0] == "polydactyl", f"{path.name}: cannot run {raw!r} (not a polydactyl command)"
            buf = io.StringIO()
            with contextlib.redirect_stdout(buf):
                code = main(words[1:])
            assert code == 0, f"{path.name}: {raw!r} exits {code}"
            if target is not None:
                Path(target).write_text(buf.getvalue(), encoding="utf-8")
            ran += 1
    assert ran + skipped > 0
    assert os.getcwd() == str(shell_folder)


def test_cli_synopsis_lists_every_command_and_option():
    """docs/cli.md's synopsis cannot drift from the click definitions."""
    from polydactyl.cli import cli

    text = _blocks(ROOT / "docs" / "cli.md", "text")[0]
    entries: dict[str, str] = {}
    current = None
    for line in text.splitlines():
        if line.startswith("polydactyl "):
            current = line.split()[1]
            entries[current] = entries.get(current, "") + " " + line
        elif line.startswith(" ") and current:
            entries[current] += " " + line
    groups = {"FINGERS": {"--finger-radius", "--clearance", "--point-fingers"},
              "OBJECT-OPTIONS": {"--repair", "--body", "--clean", "--units", "--scale"}}
    for name, cmd in cli.commands.items():
        assert name in entries, f"docs/cli.md does not list `polydactyl {name}`"
        listed = set(re.findall(r"--[a-z][a-z0-9-]*", entries[name]))
        for token, opts in groups.items():
            if token in entries[name]:
                listed |= opts
        have = {o for p in cmd.params for o in getattr(p, "opts", []) if o.startswith("--")} - {"--help"}
        assert have <= listed, f"docs/cli.md: `polydactyl {name}` misses {sorted(have - listed)}"
        assert listed - have - {"--points"} <= set(), f"docs/cli.md: `polydactyl {name}` lists unknown " \
            f"{sorted(listed - have)}"
