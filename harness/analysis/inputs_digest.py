"""The digest of everything one claim's aggregation reads, so an unchanged aggregation is skipped, not repeated.

Snakemake decides by file times, and a fresh clone gives the published claim files and run folders later times
than the stats.json made from them; without this every aggregate (minutes each) would run again on every clone.
The digest covers the claim as validated, the budget, each run folder's SHA256SUMS (which lists every file the run
wrote), the source of every harness module the aggregation can import, and the analysis libraries' versions.

The code is named, not guessed: CODE_ROOTS's closure under its import statements
(harness/analysis/code_closure.py), which provenance.json lists file by file. The figures are another stage with
a digest of its own (harness/report/figure_stage.py): editing a figure, the command line or the report's renderer
keeps every aggregate. (tests/test_aggregate.py checks that an aggregation loads nothing outside the closure.)
"""

from __future__ import annotations

import json
from pathlib import Path

from harness.analysis.code_closure import InputsDigest, code_closure, package_version
from harness.spec.claims import Claim
from harness.spec.statistic_families import FAMILIES
from harness.spec.run_files import CHECKSUM_FILE, RunRecord

ANALYSIS_PACKAGES = ("numpy", "scipy", "rliable", "arch", "pandas")
"""The libraries whose versions the aggregation's numbers may depend on (matplotlib is the figures' stage's)."""

CODE_ROOTS = ("harness.analysis.aggregate",)
"""The aggregation's entry module; with the statistic families' compute modules (named by string in
harness/spec/statistic_families.py, so no import reaches them), its import closure is the aggregation's code."""


def aggregation_code() -> list[Path]:
    """The source files of every harness module the aggregation can import, sorted."""
    computes = sorted({family.compute.split(":")[0] for family in FAMILIES})
    return code_closure((*CODE_ROOTS, *computes))


def analysis_versions() -> dict[str, str]:
    """The analysis libraries' versions, as the digest covers them (provenance.json records them beside it)."""
    return {package: package_version(package) for package in ANALYSIS_PACKAGES}


def aggregation_digest(claim: Claim, budget: str, runs: dict[tuple[str, str], list[RunRecord]]
                       ) -> tuple[str, list[str]]:
    """(sha256 over the aggregation's inputs, the code files it covers by name); equal digests mean the
    aggregation would write the same stats.json."""
    digest = InputsDigest()
    digest.part("claim", json.dumps(claim.model_dump(mode="json"), sort_keys=True).encode())
    digest.part("budget", budget.encode())
    for key in sorted(runs):
        for record in sorted(runs[key], key=lambda r: r.summary.seed):
            digest.part(f"run {key[0]}/{key[1]}/seed{record.summary.seed}",
                        (record.path / CHECKSUM_FILE).read_bytes())
    names = digest.sources(aggregation_code())
    digest.versions(analysis_versions())
    return digest.hexdigest(), names
