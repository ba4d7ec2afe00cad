"""The verdict-rule grammar: what parses, what is refused, how rules evaluate, and the smoke-budget rule."""

from __future__ import annotations

import math

import pytest

from harness.spec.rules import BoolOp, Comparison, RuleError, check_rule, evaluate_rule, parse_rule, rule_statistics
from harness.spec.statistic_families import statistic_vocabulary
from harness.analysis.verdict import SMOKE_TEXT, decide


def test_a_comparison_parses_to_its_parts() -> None:
    assert parse_rule("probability_of_improvement.ci_low > 0.3") == Comparison(
        "probability_of_improvement.ci_low", ">", 0.3
    )


def test_and_binds_tighter_than_or() -> None:
    rule = parse_rule("a.x < 1 or b.y >= 2 and c.z <= -3e-1")
    assert isinstance(rule, BoolOp) and rule.op == "or"
    assert rule.terms[0] == Comparison("a.x", "<", 1.0)
    assert rule.terms[1] == BoolOp("and", (Comparison("b.y", ">=", 2.0), Comparison("c.z", "<=", -0.3)))


def test_parentheses_override_precedence() -> None:
    rule = parse_rule("(a.x < 1 or b.y > 2) and c.z > 0")
    assert rule.op == "and" and rule.terms[0].op == "or"


def test_statistic_names_may_contain_condition_names_with_dashes() -> None:
    rule = parse_rule("iqm.harness-sac.ci_low > iqm.sb3-sac.ci_high")
    assert rule_statistics(rule) == {"iqm.harness-sac.ci_low", "iqm.sb3-sac.ci_high"}


@pytest.mark.parametrize("text,reason", [
    ("", "empty rule"),
    ("a.x >", "rule ends too early"),
    ("a.x > 1 and", "rule ends too early"),
    ("1 > 2", "at least one statistic"),
    ("a.x == 1", "unexpected character '='"),
    ("__import__('os').system('true') > 1", "unexpected character"),
    ("a.x > 1 b.y < 2", "unexpected 'b.y'"),
    ("(a.x > 1", "rule ends too early"),
    ("a.x > 1)", "unexpected ')'"),
    ("a.x > > 1", "expected a statistic or a number"),
    ("not a.x > 1", "expected comparator"),
])
def test_malformed_rules_are_refused_with_a_reason(text: str, reason: str) -> None:
    with pytest.raises(RuleError, match=None) as caught:
        parse_rule(text)
    assert reason in str(caught.value)


def test_unknown_statistics_are_refused() -> None:
    vocabulary = statistic_vocabulary(["sac", "sb3"], primary=("sac", "sb3"))
    assert "iqm.sac.ci_low" in vocabulary and "probability_of_improvement.point" in vocabulary
    check_rule("iqm.sac.ci_low > 0.5", vocabulary)
    with pytest.raises(RuleError, match="unknown statistic 'iqm.td3.point'"):
        check_rule("iqm.td3.point > 0.5", vocabulary)
    with pytest.raises(RuleError, match="unknown statistic"):
        check_rule("probability_of_improvement.point > 0.5", statistic_vocabulary(["sac"], primary=None))


def test_vocabulary_names_every_pair_and_the_optimality_gap_only_when_normalized() -> None:
    names = statistic_vocabulary(["a", "b", "c"], primary=("a", "b"), pairs=[("a", "c")])
    assert {"probability_of_improvement.a.b.ci_low", "probability_of_improvement.a.c.point",
            "iqm_difference.a.c.ci_high", "probability_of_improvement.ci_low"} <= names
    assert "probability_of_improvement.b.c.point" not in names
    assert "optimality_gap.a.point" not in names
    assert "optimality_gap.a.point" in statistic_vocabulary(["a"], primary=None, normalized=True)


def test_reduced_budget_verdicts_say_how_far_below_the_paper() -> None:
    verdict = decide("p > 0.3", "p < 0.1", {"p": 0.5}, budget="reduced", budget_note="reduced budget: 5% of steps")
    assert verdict.outcome == "supported" and verdict.text.endswith("— reduced budget: 5% of steps")


def test_evaluation_follows_the_comparisons() -> None:
    stats = {"a": 0.4, "b": 0.6}
    assert evaluate_rule(parse_rule("a < b"), stats)
    assert not evaluate_rule(parse_rule("a > 0.5 and b > 0.5"), stats)
    assert evaluate_rule(parse_rule("a > 0.5 or b > 0.5"), stats)
    assert evaluate_rule(parse_rule("a >= 0.4"), stats) and not evaluate_rule(parse_rule("a > 0.4"), stats)


def test_a_missing_or_nan_statistic_never_satisfies_a_comparison() -> None:
    assert not evaluate_rule(parse_rule("a > 0"), {"a": math.nan})
    assert not evaluate_rule(parse_rule("a < 0"), {"a": math.nan})
    assert not evaluate_rule(parse_rule("missing > 0"), {})


@pytest.mark.parametrize("poi_low,poi_high,outcome", [
    (0.45, 0.8, "supported"),
    (0.1, 0.4, "contradicted"),
    (0.2, 0.7, "inconclusive"),
])
def test_decide_applies_the_two_rules(poi_low: float, poi_high: float, outcome: str) -> None:
    stats = {"p.ci_low": poi_low, "p.ci_high": poi_high}
    verdict = decide("p.ci_low > 0.3", "p.ci_high < 0.5", stats, budget="reduced")
    assert verdict.outcome == outcome


def test_overlapping_rules_give_no_verdict() -> None:
    verdict = decide("p > 0", "p < 1", {"p": 0.5}, budget="paper")
    assert verdict.outcome == "inconclusive" and "overlap" in verdict.text


def test_smoke_budget_is_never_evidence_whatever_the_numbers() -> None:
    verdict = decide("p > 0.3", "p < 0.1", {"p": 0.99}, budget="smoke")
    assert verdict.outcome == "smoke"
    assert verdict.text.startswith(SMOKE_TEXT)
    assert verdict.supported_rule_held  # what the rule said is kept, for debugging the plumbing


def test_scalar_statistics_exist_only_for_the_conditions_that_report_them() -> None:
    # Condition a reports x and z, b reports z only: a rule naming b's x, or a's and b's paired x, could never
    # be judged, so it is not in the vocabulary.
    names = statistic_vocabulary(["a", "b"], primary=None, pairs=[("a", "b")],
                                 scalars={"t": {"a": ["x", "z"], "b": ["z"]}})
    assert {"mean_t.x.a.t.point", "x.a.t.ci_low", "mean_t.z.b.t.point", "paired_log_ratio.z.a.b.t.ci_high"} <= names
    assert not {"mean_t.x.b.t.point", "x.b.t.point", "paired_difference.x.a.b.t.point"} & names
