"""MkDocs hook: run the examples and write the gallery page (docs/gallery.md and docs/gallery/*.png).

Every example in ``examples/`` makes one figure; the gallery shows each with its docstring and source, so the
gallery cannot show a figure the current code does not make.
"""

from __future__ import annotations

import ast
import os
import runpy
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]


def on_pre_build(config: Any, **kwargs: Any) -> None:
    """Run every example into docs/gallery/ and write docs/gallery.md."""
    os.environ.setdefault("MPLBACKEND", "Agg")
    out = ROOT / "docs" / "gallery"
    out.mkdir(exist_ok=True)
    parts = ["# Gallery", "",
             "Each example in `examples/` makes one figure; this page is rebuilt from them with the docs.",
             ""]
    for script in sorted((ROOT / "examples").glob("*.py")):
        if script.name == "run_all.py":
            continue
        source = script.read_text(encoding="utf-8")
        doc = ast.get_docstring(ast.parse(source)) or script.stem
        figure = Path(runpy.run_path(str(script))["main"](str(out)))
        if not figure.is_file() or figure.stat().st_size < 1000:
            raise RuntimeError(f"examples/{script.name} wrote no figure ({figure})")
        title, _, rest = doc.partition("\n")
        parts += [f"## {title.strip()}", "", rest.strip(), "",
                  f"![{script.stem}](gallery/{figure.name})", "",
                  f"??? example \"{script.name}\"", "", "    ```python",
                  *[f"    {line}" if line else "" for line in source.splitlines()], "    ```", ""]
    (ROOT / "docs" / "gallery.md").write_text("\n".join(parts) + "\n", encoding="utf-8")
