"""What deciding would cost: each planned run priced by the committed runs of its own condition and task."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from harness.analysis.design_plan import price_runs, run_work, settling_budget
from harness.run.synthetic import write_synthetic_runs
from harness.spec.claims import load_claim
from harness.spec.runs import RunSpec, expand_runs, run_dir
from tests.conftest import write_claim


@pytest.fixture
def two_task_claim(tmp_path: Path, claim_data: dict):
    """The tiny claim on two tasks, of which the reduced budget runs one; sac's reduced runs use a smaller batch
    than its paper runs (another setting), sb3's only a shorter random start (an offset, not flagged)."""
    claim_data["experiment"]["tasks"] = ["InvertedPendulum-v5", "Hopper-v5"]
    claim_data["budgets"]["reduced"] |= {"tasks": ["InvertedPendulum-v5"],
                                         "overrides": {"sac": {"batch_size": 32}, "sb3": {"start_steps": 100, "update_after": 100}}}
    claim_data["budgets"]["smoke"]["tasks"] = ["InvertedPendulum-v5"]
    return load_claim(write_claim(tmp_path / "claims", claim_data))


def test_a_run_is_priced_by_its_own_condition_and_task_and_scaled_by_steps(two_task_claim, tmp_path: Path) -> None:
    results = tmp_path / "results"
    write_synthetic_runs(two_task_claim, "reduced", results, lambda c, s: 1.0)  # 60 s each, 3,000 steps
    slow = run_dir(results, expand_runs(two_task_claim, "reduced")[0])  # sac, seed 0: 180 s and 2 threads
    manifest = json.loads((slow / "manifest.json").read_text())
    (slow / "manifest.json").write_text(json.dumps(manifest | {"wall_time_s": 180.0, "threads": 2}))
    prices = price_runs(two_task_claim, "paper", results)
    scale = 100_000 / 3_000  # the paper's steps over the reduced budget's
    sac_run, sb3_run = (360.0 + 60.0) / 2 * scale, 60.0 * scale
    assert prices.runs == 2 * 2 * 5 and prices.priced == 2 * 5
    assert prices.cpu_seconds == pytest.approx(5 * (sac_run + sb3_run))
    assert prices.by_task == {"InvertedPendulum-v5": round(5 * (sac_run + sb3_run) / 3600, 1)}
    # Hopper never ran: not priced at InvertedPendulum's cost, named instead.
    assert prices.unpriced == ("Hopper-v5, every condition",)
    assert prices.other_settings == ("sac: batch_size",)
    assert prices.scaled_by == ("env steps",)
    # More seeds at the reduced budget: the same runs' cost, no step scaling.
    assert price_runs(two_task_claim, "reduced", results, seeds=6).cpu_seconds == pytest.approx(
        6 * ((360.0 + 60.0) / 2 + 60.0))


def test_the_settling_budget_records_what_is_priced_and_what_is_not(two_task_claim, tmp_path: Path) -> None:
    results = tmp_path / "results"
    assert price_runs(two_task_claim, "paper", results).priced == 0  # nothing committed: nothing priced
    write_synthetic_runs(two_task_claim, "reduced", results, lambda c, s: 1.0)
    settling = settling_budget(two_task_claim, "reduced", results)
    assert settling is not None
    assert (settling.runs, settling.priced_runs, settling.unpriced) == (20, 10, ["Hopper-v5, every condition"])
    assert settling.cpu_hours == pytest.approx(10 * 60.0 * 100_000 / 3_000 / 3600, abs=0.05)
    assert settling_budget(two_task_claim, "paper", results) is None


def test_a_fit_on_snapshots_is_priced_by_the_transitions_its_fits_read() -> None:
    claim = load_claim("claims/vaml-sac-data.yaml")
    fit, data = (RunSpec(claim.id, condition, "Hopper-v5", 0, budget)
                 for condition, budget in (("mle", "reduced"), ("sac", "reduced")))
    assert run_work(claim, fit) == (15_000 + 30_000, "transitions fitted")  # snapshots at 15k and 30k
    assert run_work(claim, data) == (30_000, "env steps")
    paper = RunSpec(claim.id, "mle", "Hopper-v5", 0, "paper")
    assert run_work(claim, paper) == (10_000 * 20 * 21 // 2, "transitions fitted")  # 20 snapshots, 10k apart
