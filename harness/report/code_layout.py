"""README.md's layout, rendered from the code: each layer of harness/layers.py with its packages, what each holds
(the first sentence of its docstring) and how many modules it has, so the layout cannot go stale."""

from __future__ import annotations

import ast
from pathlib import Path
from typing import Any

from harness.analysis.code_closure import harness_modules
from harness.layers import LAYERS


def _first_sentence(path: Path) -> str:
    text = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
    flat = " ".join(text.split())
    end = flat.find(". ")
    return (flat if end < 0 else flat[:end + 1]).rstrip(":")


def layout_table(published: Any, doc: Path) -> str:
    """A markdown table, bottom layer first."""
    modules = harness_modules()
    lines = ["| layer | package | what it holds | modules |", "|---|---|---|---|"]
    for level, packages in enumerate(LAYERS, start=1):
        for package in packages:
            count = sum(1 for name in modules if name == package or name.startswith(package + "."))
            folder = package.replace(".", "/") + ("/" if modules[package].name == "__init__.py" else ".py")
            lines.append(f"| {level} | `{folder}` | {_first_sentence(modules[package])} | {count} |")
    return "\n".join(lines)
