"""Claims in parts (claim file `verdict.parts`): each part's own rules, the claim's verdict as their conjunction,
and a part a budget does not run reported "not tested", never folded into "supported"."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from harness.analysis.aggregate import aggregate_claim
from harness.spec.claims import ClaimError, load_claim, rules_at, parts_tested
from harness.run.synthetic import write_synthetic_runs as fake_runs
from harness.analysis.verdict import decide
from tests.conftest import write_claim

POI = "probability_of_improvement.sac.sb3"


@pytest.fixture
def parted(claim_data: dict) -> dict:
    """The tiny claim on two tasks, one part per task; the reduced budget runs only InvertedPendulum."""
    claim_data["experiment"]["tasks"] = ["InvertedPendulum-v5", "Hopper-v5"]
    claim_data["budgets"]["reduced"] |= {"tasks": ["InvertedPendulum-v5"], "seeds": 6}
    claim_data["budgets"]["reduced"].pop("descriptive")
    claim_data["budgets"]["paper"]["seeds"] = 10
    claim_data["budgets"]["paper"].pop("descriptive")
    del claim_data["verdict"]["supported_if"], claim_data["verdict"]["contradicted_if"]
    claim_data["verdict"]["confidence"] = 0.975
    claim_data["verdict"]["parts"] = {
        "pendulum": {"statement": "sac is as good on InvertedPendulum",
                     "supported_if": "paired_difference.final_return.sac.sb3.invertedpendulum-v5.ci_low > -100",
                     "contradicted_if": "paired_difference.final_return.sac.sb3.invertedpendulum-v5.ci_high < -100"},
        "hopper": {"statement": "sac is better on Hopper",
                   "supported_if": "paired_difference.final_return.sac.sb3.hopper-v5.ci_low > 0",
                   "contradicted_if": "paired_difference.final_return.sac.sb3.hopper-v5.ci_high < 0"},
    }
    return claim_data


def test_the_claims_rules_are_its_parts_joined(tmp_path: Path, parted: dict) -> None:
    claim = load_claim(write_claim(tmp_path / "claims", parted))
    assert parts_tested(claim, "reduced") == ["pendulum"] and parts_tested(claim, "paper") == ["pendulum", "hopper"]
    paper = rules_at(claim, "paper")
    assert paper["supported_if"] == ("(paired_difference.final_return.sac.sb3.invertedpendulum-v5.ci_low > -100) "
                                     "and (paired_difference.final_return.sac.sb3.hopper-v5.ci_low > 0)")
    assert " or " in paper["contradicted_if"] and claim.verdict.supported_if == paper["supported_if"]
    assert rules_at(claim, "reduced")["supported_if"] == \
        "(paired_difference.final_return.sac.sb3.invertedpendulum-v5.ci_low > -100)"


def test_a_part_file_with_the_claims_own_rules_too_is_refused(tmp_path: Path, parted: dict) -> None:
    parted["verdict"]["supported_if"] = POI + ".ci_low > 0.5"
    with pytest.raises(ClaimError, match="with `parts`, leave out supported_if and contradicted_if"):
        load_claim(write_claim(tmp_path / "claims", parted))


def test_a_budget_that_tests_no_part_is_refused(tmp_path: Path, parted: dict) -> None:
    parted["verdict"]["parts"].pop("pendulum")
    with pytest.raises(ClaimError, match="budgets.reduced: tests no part of the claim"):
        load_claim(write_claim(tmp_path / "claims", parted))


def test_a_part_not_tested_is_never_folded_into_supported() -> None:
    statistics = {"a.ci_low": 1.0, "a.point": 2.0, "a.ci_high": 3.0}
    assert decide("a.ci_low > 0", "a.ci_high < 0", statistics, "reduced").outcome == "supported"
    partly = decide("a.ci_low > 0", "a.ci_high < 0", statistics, "reduced", untested=["hopper"])
    assert partly.outcome == "inconclusive" and "hopper is not tested" in partly.text
    contradicted = decide("a.ci_low > 5", "a.ci_high < 5", statistics, "reduced", untested=["hopper"])
    assert contradicted.outcome == "contradicted"  # one part contradicted contradicts the conjunction


def test_aggregation_reports_each_part(tmp_path: Path, parted: dict) -> None:
    claim = load_claim(write_claim(tmp_path / "claims", parted))
    # sac and sb3 within a few points at every seed: the pendulum part holds, the hopper part is not run.
    fake_runs(claim, "reduced", tmp_path / "results", lambda c, s: 500.0 + 10 * s + (3.0 * s if c == "sac" else 0))
    stats = json.loads(aggregate_claim(claim, "reduced", tmp_path / "results").read_text())
    parts = {p["name"]: p for p in stats["parts"]}
    assert parts["pendulum"]["outcome"] == "supported" and parts["pendulum"]["design_rates"]["supported_if"]["decides"]
    assert parts["hopper"] == {"name": "hopper", "statement": "sac is better on Hopper", "outcome": "not tested",
                               "supported_rule_held": False, "contradicted_rule_held": False, "design_rates": {}}
    assert stats["verdict"]["outcome"] == "inconclusive"
    assert stats["rules"]["supported_if"] == rules_at(claim, "reduced")["supported_if"]
    assert "verdict.parts.hopper.supported_if" in stats["pre_registration"]["digests"]
