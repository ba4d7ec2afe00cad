"""A fresh clone: its `snakemake --cores 2` (the README's main job) plans no training run, because the committed
reduced-budget run folders are complete, and so only re-aggregates and renders the report."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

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
