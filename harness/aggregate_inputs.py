"""The digest of everything one claim's aggregation reads, so an unchanged aggregation is skipped, not repeated.

Snakemake decides by file times, and a fresh clone gives the published claim files and run folders later times
than the stats.json made from them; without this every aggregate (minutes each) would run again on every clone.
The digest covers the claim as validated, the budget, each run folder's SHA256SUMS (which lists every file the run
wrote), the source of every harness module the aggregation has imported, and the analysis libraries' versions.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import sys
from pathlib import Path

from harness.claims import Claim
from harness.results import CHECKSUM_FILE, RunRecord

ANALYSIS_PACKAGES = ("numpy", "scipy", "rliable", "arch", "pandas", "matplotlib", "weasyprint")
_PACKAGE_ROOT = Path(__file__).resolve().parent


def _loaded_harness_sources() -> list[Path]:
    """Source files of the harness modules imported so far (by the aggregation, which imports its figures first)."""
    files = set()
    for name, module in list(sys.modules.items()):
        source = getattr(module, "__file__", None)
        if (name == "harness" or name.startswith("harness.")) and source:
            path = Path(source).resolve()
            if path.is_relative_to(_PACKAGE_ROOT):
                files.add(path)
    return sorted(files)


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
    for path in _loaded_harness_sources():
        part(f"source {path.relative_to(_PACKAGE_ROOT).as_posix()}", path.read_bytes())
    for package, version in analysis_versions().items():
        part(f"package {package}", version.encode())
    return h.hexdigest()
