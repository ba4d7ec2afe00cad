"""Which harness source files a stage can run, read from the import statements, not from what one process happens
to have loaded: the closure of the stage's entry module under its imports (at module level and inside
functions; not those under `if TYPE_CHECKING:`, which never run), with each module's parent packages. A stage's
digest covers these files by name, so editing a file outside a stage's closure never makes its outputs stale.
`module:function` entry points are strings, not imports, and are not followed: a stage that calls some (the
aggregation calls the statistic families') names them among its roots."""

from __future__ import annotations

import ast
import hashlib
import importlib.metadata
from pathlib import Path

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
"""harness/: module names are read relative to its parent."""


def harness_modules(root: Path = PACKAGE_ROOT) -> dict[str, Path]:
    """{dotted module name: its source file} for every module of the package at `root`."""
    modules = {}
    for path in sorted(root.rglob("*.py")):
        parts = (root.name, *path.relative_to(root).with_suffix("").parts)
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return modules


def imported_modules(node: ast.AST, importer: str, is_package: bool, known: set[str]) -> list[str]:
    """The known modules an import statement loads (a `from package import submodule` loads the submodule)."""
    if isinstance(node, ast.Import):
        return [alias.name for alias in node.names if alias.name in known]
    if not isinstance(node, ast.ImportFrom):
        return []
    base = node.module or ""
    if node.level:  # relative to the importer's package (a package's __init__ is its own package)
        parts = importer.split(".")
        package = parts[: len(parts) - node.level + is_package]
        base = ".".join([*package, base] if base else package)
    found = [base] if base in known else []
    return found + [f"{base}.{alias.name}" for alias in node.names if f"{base}.{alias.name}" in known]


def type_checking_imports(tree: ast.Module) -> set[int]:
    """ids of the import statements under `if TYPE_CHECKING:`: annotations only, never executed."""
    found: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
            found |= {id(inner) for inner in ast.walk(node) if isinstance(inner, (ast.Import, ast.ImportFrom))}
    return found


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    is_package = path.name == "__init__.py"
    tree = ast.parse(path.read_text(encoding="utf-8"))
    annotations_only = type_checking_imports(tree)
    return {target for node in ast.walk(tree) if id(node) not in annotations_only
            for target in imported_modules(node, name, is_package, known)}


def code_closure(roots: tuple[str, ...]) -> list[Path]:
    """The source files of every harness module the `roots` can import, sorted; a root outside harness/ (a module
    registered from elsewhere) is refused, since its file would go undigested."""
    modules = harness_modules()
    if outside := [root for root in roots if root not in modules]:
        raise ValueError(f"{', '.join(outside)}: not a module of harness/, so no digest can cover its code "
                         "(docs/extending.md)")
    known = set(modules)
    seen: set[str] = set()
    todo = list(roots)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        parents = {".".join(name.split(".")[:n]) for n in range(1, name.count(".") + 1)}
        todo += sorted((_imports(name, modules[name], known) | parents) - seen)
    return sorted(modules[name] for name in seen)


def code_names(files: list[Path]) -> list[str]:
    """The files as the digests and provenance records name them: relative to harness/, POSIX."""
    return [path.relative_to(PACKAGE_ROOT).as_posix() for path in files]


def package_version(package: str) -> str:
    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


class InputsDigest:
    """A stage's sha256 over labelled parts (each length-prefixed, so no two sequences of parts collide), with
    the two parts every stage has: its code files by name, and its libraries' versions."""

    def __init__(self) -> None:
        self._hash = hashlib.sha256()

    def part(self, label: str, data: bytes) -> None:
        self._hash.update(f"{label}\0{len(data)}\0".encode())
        self._hash.update(data)

    def sources(self, files: list[Path]) -> list[str]:
        """Each file's bytes under its name; returns the names (provenance lists them)."""
        names = code_names(files)
        for path, name in zip(files, names):
            self.part(f"source {name}", path.read_bytes())
        return names

    def versions(self, versions: dict[str, str]) -> None:
        for package, version in versions.items():
            self.part(f"package {package}", version.encode())

    def hexdigest(self) -> str:
        return self._hash.hexdigest()
