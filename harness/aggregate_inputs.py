"""The digest of everything one claim's aggregation reads, so an unchanged aggregation is skipped, not repeated.

Snakemake decides by file times, and a fresh clone gives the published claim files and run folders later times
than the stats.json made from them; without this every aggregate (minutes each) would run again on every clone.
The digest covers the claim as validated, the budget, each run folder's SHA256SUMS (which lists every file the run
wrote), the source of every harness module the aggregation can import, and the analysis libraries' versions.

The modules are found by reading the code, not by asking which ones happen to be loaded: the closure of
`harness.aggregate` under its import statements (module-level and inside functions), with each module's parent
packages. The `module:function` entry points of the algorithm registry are not followed: the runner calls them,
the aggregation never does (tests/test_aggregate.py checks that an aggregation loads nothing outside the closure). Editing the command line or the report's renderer, which the
aggregation never imports, then keeps every aggregate; a digest taken from `sys.modules` changed with the
process's import history (the `harness` command imports more than the aggregation needs).
"""

from __future__ import annotations

import ast
import hashlib
import importlib.metadata
import json
from pathlib import Path

from harness.claims import Claim
from harness.results import CHECKSUM_FILE, RunRecord

ANALYSIS_PACKAGES = ("numpy", "scipy", "rliable", "arch", "pandas", "matplotlib", "weasyprint")
_PACKAGE_ROOT = Path(__file__).resolve().parent


CODE_ROOT = "harness.aggregate"
"""The module whose import closure is the aggregation's code."""

def _harness_modules() -> dict[str, Path]:
    modules = {}
    for path in sorted(_PACKAGE_ROOT.rglob("*.py")):
        parts = ("harness", *path.relative_to(_PACKAGE_ROOT).with_suffix("").parts)
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return modules


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The harness modules `name` can load: what its import statements name anywhere in the file (a lazy import
    is an import)."""
    found: set[str] = set()
    is_package = path.name == "__init__.py"
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names if alias.name in known}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative to the importer's package (a package's __init__ is its own package)
                package = name.split(".")[: len(name.split(".")) - node.level + is_package]
                base = ".".join([*package, base] if base else package)
            found |= {base} & known
            found |= {f"{base}.{alias.name}" for alias in node.names} & known
    return found


def aggregation_code() -> list[Path]:
    """The source files of every harness module the aggregation can import (CODE_ROOT's closure), sorted."""
    modules = _harness_modules()
    known = set(modules)
    seen: set[str] = set()
    todo = [CODE_ROOT]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        parents = {".".join(name.split(".")[:n]) for n in range(1, name.count(".") + 1)}
        todo += sorted((_imports(name, modules[name], known) | parents) - seen)
    return sorted(modules[name] for name in seen)


def _version(package: str) -> str:
    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def analysis_versions() -> dict[str, str]:
    """The analysis libraries' versions, as the digest covers them (provenance.json records them beside it)."""
    return {package: _version(package) for package in ANALYSIS_PACKAGES}


def aggregation_digest(claim: Claim, budget: str, runs: dict[tuple[str, str], list[RunRecord]]) -> str:
    """sha256 over the aggregation's inputs; equal digests mean the aggregation would write the same stats.json."""
    h = hashlib.sha256()

    def part(label: str, data: bytes) -> None:
        h.update(f"{label}\0{len(data)}\0".encode())
        h.update(data)

    part("claim", json.dumps(claim.model_dump(mode="json"), sort_keys=True).encode())
    part("budget", budget.encode())
    for key in sorted(runs):
        for record in sorted(runs[key], key=lambda r: r.summary.seed):
            part(f"run {key[0]}/{key[1]}/seed{record.summary.seed}", (record.path / CHECKSUM_FILE).read_bytes())
    for path in aggregation_code():
        part(f"source {path.relative_to(_PACKAGE_ROOT).as_posix()}", path.read_bytes())
    for package, version in analysis_versions().items():
        part(f"package {package}", version.encode())
    return h.hexdigest()
