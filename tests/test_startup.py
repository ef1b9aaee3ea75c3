"""Start-up: lazy imports (``import polydactyl`` and ``polydactyl --help`` load no heavy library) and numba's
kernel cache with its fallback when no cache folder is writable."""

from __future__ import annotations

import ast
import importlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import polydactyl

HEAVY = ("numba", "scipy", "trimesh", "matplotlib", "mujoco", "fcl", "pyarrow", "dask")
LAZY_PACKAGES = ["polydactyl", "polydactyl.objects", "polydactyl.synthesis", "polydactyl.viz",
                 "polydactyl.grippers"]


def _modules_after(code: str, env: dict[str, str] | None = None) -> list[str]:
    code += "\nimport sys, json\nprint(json.dumps(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env,
                         timeout=120)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _heavy(mods: list[str]) -> list[str]:
    return sorted({m.split(".")[0] for m in mods if m.split(".")[0] in HEAVY})


def test_import_polydactyl_loads_no_heavy_library():
    assert _heavy(_modules_after("import polydactyl")) == []


@pytest.mark.parametrize("argv", [["--help"], ["shapes"], ["grip", "--help"], ["--version"]])
def test_cli_help_and_shapes_load_no_heavy_library(argv):
    code = (f"import sys\nfrom polydactyl.cli import main\ntry:\n    main({argv!r})\nexcept SystemExit:\n"
            "    pass\n")
    assert _heavy(_modules_after(code)) == []


@pytest.mark.parametrize("package", LAZY_PACKAGES)
def test_lazy_names_match_the_type_checking_imports(package):
    """The lazy table and the TYPE_CHECKING imports (what mypy and IDEs see) list the same names, from the
    same modules, and every name in __all__ resolves to the object its module defines."""
    mod = importlib.import_module(package)
    tree = ast.parse(Path(mod.__file__).read_text(encoding="utf-8"))
    block = next(n for n in tree.body
                 if isinstance(n, ast.If) and getattr(n.test, "id", "") == "TYPE_CHECKING")
    seen = {}
    for node in block.body:
        assert isinstance(node, ast.ImportFrom)
        for alias in node.names:
            seen[alias.asname or alias.name] = "." * node.level + (node.module or "")
    eager = {alias.asname or alias.name: "." * node.level + (node.module or "")
             for node in tree.body if isinstance(node, ast.ImportFrom) and node.level
             for alias in node.names if alias.name != "attach"}
    assert seen == {**mod._WHERE, **eager}
    assert set(mod.__all__) - {"__version__"} == set(seen)
    for name in mod.__all__:
        value = getattr(mod, name)
        if name in seen:
            home = importlib.import_module(seen[name], package)
            assert value is getattr(home, name)
        assert name in dir(mod)


def test_a_function_named_like_its_module_is_not_shadowed():
    code = ("import polydactyl.closure, polydactyl.wrench, polydactyl.icr\nimport polydactyl as pd\n"
            "print(callable(pd.wrench) and callable(pd.icr))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.stdout.strip() == "True", out.stderr


def test_unknown_attribute_is_an_attribute_error():
    with pytest.raises(AttributeError, match="has no attribute 'nonsense'"):
        polydactyl.nonsense  # noqa: B018
    assert not hasattr(polydactyl, "also_nonsense")


def test_from_import_of_a_lazy_name():
    code = "from polydactyl import force_closure, Mesh\nfrom polydactyl.objects import load\nprint('ok')"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_numba_kernels_fall_back_when_no_cache_is_writable(tmp_path):
    """With no usable cache locator numba's njit(cache=True) raises at import; ours compiles in memory."""
    env = {**os.environ, "NUMBA_CACHE_LOCATOR_CLASSES": "IPythonCacheLocator"}
    probe = tmp_path / "probe.py"
    probe.write_text("from numba import njit\n@njit(cache=True)\ndef f(x):\n    return x + 1\n",
                     encoding="utf-8")
    raw = subprocess.run([sys.executable, str(probe)], capture_output=True, text=True, env=env, timeout=120)
    assert raw.returncode != 0 and "no locator available" in raw.stderr  # the failure the fallback avoids
    code = ("import polydactyl as pd\n"
            "r = pd.force_closure([[[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]]] * 3,"
            " [[[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0]]] * 3, mu=0.5, cone='pyramid:8')\n"
            "print(r.closure.tolist())\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "[True, True, True]"


def test_no_kernel_compiles_per_call():
    """After a warm-up, repeated calls of the hot paths compile nothing (a kernel dispatched through
    ``literally`` once went through numba's compile path, reloading from the disk cache, on every call:
    16 ms per epsilon). Counts every Dispatcher.compile across repeated calls."""
    import numpy as np
    from numba.core import dispatcher

    import polydactyl as pd

    box = pd.load("box:2,1,0.5")
    P3 = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]])
    T = np.linspace(0, 2 * np.pi, 4, endpoint=False)
    P2 = np.c_[np.cos(T), np.sin(T)]

    def work():
        pd.epsilon(P3, -P3, 0.5)
        pd.epsilon(P3[None].repeat(5, 0), -P3[None].repeat(5, 0), 0.5)
        pd.epsilon(P2, -P2, 0.3)
        pd.force_closure(P3, -P3, 0.5, cone="pyramid:8")
        pd.force_closure(P3[None].repeat(7, 0), -P3[None].repeat(7, 0), 0.5, cone="pyramid:8")
        pd.plan(box, 3, 0.5, top=1, evaluations=200, seed=0)
        pd.grip(box, "minimal")

    work()  # compiles (or loads from the cache) once
    calls = []
    orig = dispatcher.Dispatcher.compile

    def counting(self, sig):
        calls.append(getattr(self, "__name__", str(self)))
        return orig(self, sig)

    dispatcher.Dispatcher.compile = counting
    try:
        for _ in range(3):
            work()
    finally:
        dispatcher.Dispatcher.compile = orig
    assert not calls, f"{len(calls)} compilations in repeated calls: {sorted(set(calls))}"


def _njit_names(tree: ast.Module) -> set[str]:
    out = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            for d in node.decorator_list:
                f = d.func if isinstance(d, ast.Call) else d
                if isinstance(f, ast.Name) and f.id == "njit":
                    out.add(node.name)
    return out


def _int_constant(node: ast.AST) -> bool:
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        node = node.operand
    return isinstance(node, ast.Constant) and type(node.value) is int


def test_no_kernel_is_called_with_a_literal_integer():
    """numba compiles a kernel called from another with an integer constant for that constant's literal type:
    ``_f(x, -1)``, or ``row = -1`` before a loop reassigns it (type inference meets ``Literal[int](-1)``
    first and compiles the callee for it on the way). Every such call site was a second copy of a kernel in
    every cold start (about 7 s of the demo's). Such constants are typed (``np.int64(-1)``); this finds any
    call of a kernel with a plain integer constant or a variable that starts as one. (Checked against
    numba: with the old call sites, a cold subprocess compiled ``_pivot`` three times, and ``_insert``,
    ``_map_back``, ``_hi``, ``_gamma``, ``_residual`` and ``_sift`` twice.)"""
    src = Path(polydactyl.__file__).parent
    trees = {p: ast.parse(p.read_text(encoding="utf-8")) for p in src.rglob("*.py")}
    kernels = set().union(*(_njit_names(t) for t in trees.values()))
    found = []
    for path, tree in trees.items():
        for fn in tree.body:
            if not (isinstance(fn, ast.FunctionDef) and fn.name in _njit_names(tree)):
                continue
            first: dict[str, ast.AST] = {}
            for node in sorted((n for n in ast.walk(fn) if isinstance(n, (ast.Assign, ast.AnnAssign))),
                               key=lambda n: (n.lineno, n.col_offset)):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                for t in targets:
                    names = [t] if isinstance(t, ast.Name) else [e for e in getattr(t, "elts", [])
                                                                 if isinstance(e, ast.Name)]
                    for nm in names:
                        if nm.id not in first and node.value is not None:
                            first[nm.id] = node.value if nm is t else ast.Tuple(elts=[], ctx=ast.Load())
            for call in ast.walk(fn):
                if not (isinstance(call, ast.Call) and isinstance(call.func, ast.Name)
                        and call.func.id in kernels):
                    continue
                for a in call.args:
                    lit = _int_constant(a) or (isinstance(a, ast.Name) and a.id in first
                                               and _int_constant(first[a.id]))
                    if lit:
                        where = f"{path.name}:{call.lineno} {fn.name}"
                        found.append(f"{where} -> {call.func.id}({ast.unparse(a)})")
    assert not found, found
