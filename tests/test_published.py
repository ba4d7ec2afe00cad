"""A fresh clone: its `snakemake --cores 2` (the README's main job) plans no training run, because the committed
reduced-budget run folders are complete, and so only re-aggregates and renders the report."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from harness.analysis.inputs_digest import analysis_versions
from tests.conftest import REPO


def _job_counts(dry_run_output: str) -> dict[str, int]:
    """Snakemake's 'Job stats' table: rule -> jobs planned."""
    lines = dry_run_output.splitlines()
    start = lines.index("Job stats:") + 3  # the header and its dashes
    counts: dict[str, int] = {}
    for line in lines[start:]:
        parts = line.split()
        if len(parts) != 2 or parts[0] == "total":
            break
        counts[parts[0]] = int(parts[1])
    return counts


@pytest.mark.skipif(shutil.which("git") is None or not (REPO / ".git").exists(), reason="needs a git checkout")
def test_a_fresh_clone_plans_no_training_run(tmp_path: Path) -> None:
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "--quiet", str(REPO), str(clone)], check=True)
    planned = subprocess.run([sys.executable, "-m", "snakemake", "--dry-run", "--cores", "2"], cwd=clone,
                             capture_output=True, text=True, check=True)
    counts = _job_counts(planned.stdout)
    claims = len(list((clone / "claims").glob("*.yaml")))
    assert "run" not in counts, counts
    assert counts.get("aggregate", 0) <= claims and "all" in counts, counts


def test_the_job_table_reader_reads_snakemakes_table() -> None:
    table = "Building DAG of jobs...\nJob stats:\njob          count\n---------  -------\naggregate       10\n" \
            "run              3\nall              1\ntotal           14\n\nReasons:\n"
    assert _job_counts(table) == {"aggregate": 10, "run": 3, "all": 1}


def test_every_committed_aggregate_is_current_with_the_code(tmp_path: Path) -> None:
    """Each committed claim's recorded inputs digest is what its aggregation computes now, so a fresh clone keeps
    every aggregate rather than redoing it and rewriting its provenance.json: after a change to aggregation or
    figure code, `harness aggregate --force` every claim and commit the results."""
    results = tmp_path / "results"
    shutil.copytree(REPO / "results" / "reduced", results / "reduced", ignore=shutil.ignore_patterns("*.pt"))
    claims = sorted(p.stem for p in (REPO / "claims").glob("*.yaml")
                    if (results / "reduced" / "claims" / p.stem / "provenance.json").exists())
    recorded = json.loads((results / "reduced" / "claims" / claims[0] / "provenance.json").read_text())
    if recorded.get("analysis_versions") not in (None, analysis_versions()):
        pytest.skip(f"the results were aggregated with other analysis libraries: {recorded['analysis_versions']}")
    redone = []
    for claim in claims:
        done = subprocess.run([sys.executable, "-m", "harness", "aggregate", "--claim", claim, "--budget", "reduced",
                               "--claims", str(REPO / "claims"), "--results", str(results)],
                              capture_output=True, text=True, cwd=tmp_path, check=True)
        if "outputs kept" not in done.stderr:
            redone.append(claim)
    assert redone == [], f"stale committed aggregates: {redone}"
