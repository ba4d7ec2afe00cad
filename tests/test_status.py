"""`harness status`: runs done, missing, out of date or unreadable; an aggregate current or stale, by content."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from harness.analysis.aggregate import aggregate_claim
from harness.spec.claims import load_claim
from harness.cli import main
from harness.run.diagnostics import COLUMNS as DIAGNOSTICS_COLUMNS, DIAGNOSTICS_FILE
from harness.spec.run_files import table_csv, write_checksums
from harness.spec.runs import expand_runs, run_dir
from harness.pipeline.status import claim_status, status_table
from harness.run.synthetic import write_synthetic_runs
from tests.conftest import write_claim


def _score(condition: str, seed: int) -> float:
    return (900 if condition == "sac" else 100) + 100 * seed


def test_status_follows_runs_and_aggregate(tmp_path: Path, claim_data: dict) -> None:
    folder, results = tmp_path / "claims", tmp_path / "results"
    claim = load_claim(write_claim(folder, claim_data))
    specs = expand_runs(claim, "reduced")
    empty = claim_status(claim, "reduced", results)
    assert (empty.runs_done, empty.runs_planned, empty.verdict, empty.aggregate) == (0, len(specs), None, "missing")
    assert empty.steps_planned == sum(claim.budget("reduced").steps_for(s.task) for s in specs)

    write_synthetic_runs(claim, "reduced", results, _score)
    aggregate_claim(claim, "reduced", results)
    done = claim_status(claim, "reduced", results)
    assert (done.runs_done, done.missing, done.aggregate) == (len(specs), [], "current")
    assert done.verdict == "not judged" and done.controls == 2 and done.controls_passed == 0
    assert done.steps_done == done.steps_planned > 0 and done.diverged == []

    # A run whose critic went to NaN at its second evaluation is flagged, with where.
    nan_run = run_dir(results, specs[-1])
    (nan_run / DIAGNOSTICS_FILE).write_text(table_csv(DIAGNOSTICS_COLUMNS, [
        (500, 10, 1.5, -3.0, 0.2, 1.1, 4.0), (1000, 10, float("nan"), -3.0, 0.2, 1.1, 4.0)]))
    write_checksums(nan_run)
    flagged = claim_status(claim, "reduced", results)
    assert flagged.diverged == [f"sb3/InvertedPendulum-v5/seed{specs[-1].seed}: critic_loss is nan at step 1000"]
    assert "1 runs diverged: sb3/" in status_table([flagged])

    # One run lost, one whose file changed after it was sealed: both listed, and the aggregate no longer matches.
    shutil.rmtree(run_dir(results, specs[0]))
    (run_dir(results, specs[1]) / "curve.csv").write_text("changed\n")
    broken = claim_status(claim, "reduced", results)
    assert broken.runs_done == len(specs) - 2
    assert broken.missing[0].endswith(": missing") and "unreadable: " in broken.missing[1]
    assert broken.aggregate.startswith("out of date: ")

    # The paper's numbers the figures draw are the aggregate's too: new ones make it out of date.
    claim_data["paper_result"]["values"] = [{"task": "InvertedPendulum-v5", "value": 1000.0, "where": "Fig. 1"}]
    with_values = claim_status(load_claim(write_claim(folder, claim_data)), "reduced", results)
    assert with_values.aggregate == "out of date: the claim's paper values changed"

    # A changed hyperparameter makes every run out of date; a changed rule makes the aggregate so.
    claim_data["experiment"]["conditions"]["sac"]["hyperparameters"]["gamma"] = 0.98
    claim_data["verdict"]["supported_if"] = "probability_of_improvement.ci_low > 0.35"
    changed = load_claim(write_claim(folder, claim_data))
    stale = claim_status(changed, "reduced", results)
    assert sum("out of date (config changed)" in m for m in stale.missing) == claim.budget("reduced").seeds - 2
    # Changed after the aggregate with no amendment entry: flagged as such (harness/analysis/preregistration.py)...
    assert stale.aggregate == "changed without an amendment: verdict.supported_if"
    # ...and with one, merely out of date.
    claim_data["amendments"] = [{"date": "2026-12-18", "what": "supported_if at 0.35", "why": "a test"}]
    stale = claim_status(load_claim(write_claim(folder, claim_data)), "reduced", results)
    assert stale.aggregate == "out of date: the claim's rules changed"
    table = status_table([stale])
    assert table.splitlines()[1].split()[:2] == ["tiny", "reduced"] and "runs not done" in table


def test_status_command_prints_a_table_or_json(tmp_path: Path, claims_dir: Path, capsys) -> None:
    results = tmp_path / "results"
    assert main(["status", "--claims", str(claims_dir), "--results", str(results), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [(r["claim"], r["aggregate"], r["runs_done"]) for r in rows] == [("tiny", "missing", 0)]
    assert main(["status", "--claims", str(claims_dir), "--results", str(results), "--budget", "smoke"]) == 0
    assert capsys.readouterr().out.startswith("claim ")
    assert main(["status", "--claims", str(claims_dir), "--claim", "absent"]) == 2
