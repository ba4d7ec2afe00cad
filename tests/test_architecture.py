"""The code's shape: harness/ imports itself without a cycle, even counting imports made inside functions (a lazy
import is how a cycle hides); its packages stand in layers, a lower one never importing a higher one; and no block
of six code lines is written twice.

`python -m tests.test_architecture` prints the evidence: modules, edges, cycles, repeated blocks, largest modules.
"""

from __future__ import annotations

import ast
import sys
from collections import defaultdict
from pathlib import Path

from harness.analysis import code_closure
from harness.analysis.code_closure import imported_modules, type_checking_imports
from harness.layers import LAYERS, OUTSIDE_LAYERS, layer_of

HARNESS = Path(__file__).resolve().parent.parent / "harness"
BLOCK_LINES = 6


def module_name(path: Path) -> str:
    parts = path.relative_to(HARNESS.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def harness_modules() -> dict[str, Path]:
    return code_closure.harness_modules(HARNESS)


def upward_imports() -> list[str]:
    """Every executed import of a higher layer's module, as 'importer (layer) -> imported (layer)'."""
    modules = harness_modules()
    known = set(modules)
    found = []
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        annotations_only = type_checking_imports(tree)
        for node in ast.walk(tree):
            if id(node) in annotations_only:
                continue
            for target in imported_modules(node, name, path.name == "__init__.py", known):
                low, high = layer_of(name), layer_of(target)
                if low is not None and high is not None and high > low:
                    found.append(f"{name} ({LAYERS[low][0]}) -> {target} ({LAYERS[high][0]})")
    return sorted(set(found))


def import_graph() -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """(module-level edges, edges from imports inside functions or type-checking blocks), harness to harness."""
    modules = harness_modules()
    known = set(modules)
    top: dict[str, set[str]] = defaultdict(set)
    inner: dict[str, set[str]] = defaultdict(set)
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        top_level = {id(node) for node in tree.body if isinstance(node, (ast.Import, ast.ImportFrom))}
        for node in ast.walk(tree):
            for target in imported_modules(node, name, path.name == "__init__.py", known):
                if target != name:
                    (top if id(node) in top_level else inner)[name].add(target)
    return top, inner


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Every strongly connected group of two or more modules (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10_000))

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in sorted(edges.get(node, ())):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            group = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                group.append(member)
                if member == node:
                    break
            if len(group) > 1:
                found.append(sorted(group))

    for node in sorted(set(edges) | {t for targets in edges.values() for t in targets}):
        if node not in index:
            visit(node)
    return found


def _code_lines(path: Path) -> list[tuple[int, str]]:
    """(line number, stripped text) of the lines that are code: no blank lines, comments, docstrings or imports."""
    source = path.read_text(encoding="utf-8")
    skipped: set[int] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            skipped.update(range(node.lineno, (node.end_lineno or node.lineno) + 1))
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr) \
                and isinstance(body[0].value, ast.Constant) and isinstance(body[0].value.value, str):
            skipped.update(range(body[0].lineno, (body[0].end_lineno or body[0].lineno) + 1))
    lines = []
    for number, text in enumerate(source.splitlines(), start=1):
        stripped = text.strip()
        if number not in skipped and stripped and not stripped.startswith("#"):
            lines.append((number, stripped))
    return lines


def _boilerplate(block: tuple[str, ...]) -> bool:
    """Closing brackets, decorators and bare keywords carry no logic of their own."""
    return sum(len(line) > 3 and not line.startswith("@") for line in block) < BLOCK_LINES // 2


def repeated_blocks(paths: list[Path] | None = None, root: Path = HARNESS.parent) -> list[list[tuple[str, int]]]:
    """Each block of BLOCK_LINES consecutive code lines found at more than one place: its (file, line) places,
    files named relative to `root`."""
    places: dict[tuple[str, ...], list[tuple[str, int]]] = defaultdict(list)
    for path in paths if paths is not None else sorted(HARNESS.rglob("*.py")):
        lines = _code_lines(path)
        for start in range(len(lines) - BLOCK_LINES + 1):
            block = tuple(text for _, text in lines[start:start + BLOCK_LINES])
            if not _boilerplate(block):
                places[block].append((str(path.relative_to(root)), lines[start][0]))
    return [where for where in places.values() if len(where) > 1]


def test_no_import_cycle_even_through_lazy_imports():
    top, inner = import_graph()
    both = {name: top.get(name, set()) | inner.get(name, set()) for name in set(top) | set(inner)}
    assert len(harness_modules()) > 50 and sum(map(len, top.values())) > 100  # the graph was read
    assert cycles(top) == []
    assert cycles(both) == []


def test_every_module_is_in_a_layer_and_none_imports_upward():
    unplaced = [name for name in harness_modules() if name not in OUTSIDE_LAYERS and layer_of(name) is None]
    assert unplaced == []
    assert upward_imports() == []


def test_the_layer_check_finds_an_upward_import(tmp_path, monkeypatch):
    # A statistics module importing the spec is found; one doing so only for annotations is not.
    package = tmp_path / "harness"
    for folder in ("statistics", "spec"):
        (package / folder).mkdir(parents=True)
        (package / folder / "__init__.py").write_text("", encoding="utf-8")
    (package / "__init__.py").write_text("", encoding="utf-8")
    (package / "spec" / "tasks.py").write_text("TASKS = {}\n", encoding="utf-8")
    (package / "statistics" / "low.py").write_text("from harness.spec.tasks import TASKS\n", encoding="utf-8")
    (package / "statistics" / "typed.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from harness.spec.tasks import TASKS\n",
        encoding="utf-8")
    monkeypatch.setattr(sys.modules[__name__], "HARNESS", package)
    assert upward_imports() == ["harness.statistics.low (harness.statistics) -> harness.spec.tasks (harness.spec)"]


def test_the_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_no_block_of_six_code_lines_twice():
    assert repeated_blocks() == []


def test_the_repeat_finder_finds_a_repeat(tmp_path):
    body = "".join(f"    value_{i} = compute({i}, other_{i})\n" for i in range(BLOCK_LINES))
    for name in ("one.py", "two.py"):
        (tmp_path / name).write_text(f'def f():\n    """Doc."""\n{body}    return value_0\n', encoding="utf-8")
    (tmp_path / "three.py").write_text(f"def g():\n{body.replace('compute', 'other')}", encoding="utf-8")
    found = repeated_blocks(sorted(tmp_path.glob("*.py")), root=tmp_path)
    # 8 code lines (the docstring skipped) repeated: 3 windows of 6, each at the same line of both files
    assert found == [[("one.py", line), ("two.py", line)] for line in (1, 3, 4)]


def _evidence() -> None:
    top, inner = import_graph()
    both = {name: top.get(name, set()) | inner.get(name, set()) for name in set(top) | set(inner)}
    print(f"{len(harness_modules())} modules under harness/; {sum(map(len, top.values()))} module-level and "
          f"{sum(map(len, inner.values()))} function-level or type-checking imports among them")
    print(f"cycles: {len(cycles(top))} among module-level imports, {len(cycles(both))} counting the others too")
    print(f"imports of a higher layer: {len(upward_imports())}")
    for line in upward_imports():
        print("  ", line)
    for packages in LAYERS:
        counts = ", ".join(f"{p} {sum(1 for m in harness_modules() if m == p or m.startswith(p + '.'))}"
                           for p in packages)
        print(f"layer {packages[0]}: modules {counts}")
    for group in cycles(both):
        print("  cycle:", " -> ".join(group))
    repeats = repeated_blocks()
    print(f"blocks of {BLOCK_LINES} code lines written more than once: {len(repeats)}")
    for where in repeats:
        print("  ", ", ".join(f"{place}:{line}" for place, line in where))
    sizes = sorted(((len(p.read_text(encoding='utf-8').splitlines()), module_name(p))
                    for p in HARNESS.rglob("*.py")), reverse=True)[:8]
    print("largest modules (lines):", ", ".join(f"{name} {count}" for count, name in sizes))


if __name__ == "__main__":
    _evidence()
