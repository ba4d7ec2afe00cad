"""The summary cells a reader sees first: the number that decided leads, and a failed control is not offered
more seeds as its remedy."""

from __future__ import annotations

from harness.report.summary import measured_lines, settled_by
from tests.stats_files import minimal_stats


def _verdict(outcome: str, supported: bool, contradicted: bool, failed: list[str]) -> dict:
    return {"outcome": outcome, "text": outcome, "supported_rule_held": supported,
            "contradicted_rule_held": contradicted, "rules_outcome": outcome, "failed_controls": failed}


def _plain(lines: list[str]) -> list[str]:
    """Without the zero-width spaces that let a long statistic id wrap after its dots."""
    return [line.replace("\u200b", "") for line in lines]


def _interval(prefix: str, low: float, point: float, high: float) -> dict[str, float]:
    return {f"{prefix}.ci_low": low, f"{prefix}.point": point, f"{prefix}.ci_high": high}


def test_the_statistic_that_decided_leads_the_summary() -> None:
    statistics = _interval("a.x.t", 0.1, 0.2, 0.3) | _interval("b.x.t", 11.0, 12.0, 13.0)
    stats = minimal_stats(rules={"supported_if": "a.x.t.ci_high < 5 and b.x.t.ci_high < 5",
                                 "contradicted_if": "a.x.t.ci_low > 5 or b.x.t.ci_low > 5"},
                          statistics=statistics, verdict=_verdict("contradicted", False, True, []))
    assert _plain(measured_lines(stats)) == ["b.x.t = 12.0 [11.0, 13.0] (rule: ci_high < 5, ci_low > 5)",
                                        "a.x.t = 0.20 [0.10, 0.30] (rule: ci_high < 5, ci_low > 5)"]
    undecided = minimal_stats(rules=stats.rules, statistics=statistics,
                              verdict=_verdict("inconclusive", False, False, []))
    assert _plain(measured_lines(undecided))[0].startswith("a.x.t")  # no rule held: alphabetical


def test_a_failed_control_is_not_settled_by_seeds() -> None:
    power = {"seeds_now": 3, "projections": [{"rule": "supported_if", "statistic": "a.x.t.ci_low",
                                              "comparator": ">", "threshold": 0.0, "seeds_needed": 5,
                                              "reason": ""}], "welch": None}
    failed = minimal_stats(verdict=_verdict("not judged", False, False, ["baseline-learned"]), power=power)
    assert settled_by(failed).startswith("first the failed control baseline-learned: no number of seeds")
    design_only = minimal_stats(verdict=_verdict("not judged", False, False, ["design-can-reach-95%-a-vs-b"]),
                                power=power)
    assert settled_by(design_only) == ("about 5 seeds per condition and task (now 3), if the observed effect "
                                        "and spread held")


def test_a_part_not_tested_is_settled_by_running_it_not_by_seeds() -> None:
    power = {"seeds_now": 3, "projections": [{"rule": "supported_if", "statistic": "a.x.t.ci_low",
                                              "comparator": ">", "threshold": 0.0, "seeds_needed": 3,
                                              "reason": ""}], "welch": None}
    part = {"name": "pusher", "statement": "MLE better on Pusher", "outcome": "not tested",
            "supported_rule_held": False, "contradicted_rule_held": False, "design_rates": {}}
    stats = minimal_stats(verdict=_verdict("inconclusive", True, False, []), power=power, parts=[part])
    assert settled_by(stats) == ("the part not tested at this budget (pusher): a budget that runs its tasks "
                                  "(the paper budget runs every task)")
    # A projection at the seeds already run says nothing.
    assert settled_by(minimal_stats(verdict=_verdict("inconclusive", False, False, []), power=power)) is None


def test_a_bound_next_to_its_threshold_shows_which_side_it_is_on() -> None:
    # 0.4953 prints as 0.50 at the two places the interval's width justifies; the rule reads ci_high < 0.5.
    statistics = _interval("p.x.t", 0.02, 0.26, 0.4953)
    stats = minimal_stats(rules={"supported_if": "p.x.t.ci_low > 0.3", "contradicted_if": "p.x.t.ci_high < 0.5"},
                          statistics=statistics, verdict=_verdict("contradicted", False, True, []))
    assert _plain(measured_lines(stats)) == ["p.x.t = 0.26 [0.02, 0.495] (rule: ci_low > 0.3, ci_high < 0.5)"]


def test_an_undecided_verdict_says_what_the_paper_budget_would_cost_and_how_to_run_it() -> None:
    settling = {"budget": "paper", "decides": True, "runs": 12, "cpu_hours": 90.2,
                "commands": ["snakemake --cores 2 --config claims=tiny budget=paper",
                             "snakemake --profile profiles/slurm --config claims=tiny budget=paper",
                             "snakemake --cores 8 --resources gpu=1 --config claims=tiny budget=paper device=cuda"]}
    stats = minimal_stats(verdict=_verdict("not judged", False, False, ["baseline-learned"]), settling_budget=settling,
                          power={"seeds_now": 3, "projections": [], "welch": None})
    assert settled_by(stats).endswith(
        "(see the controls for what was needed). The paper budget, whose design can decide: 12 runs, about 90.2 "
        "CPU-hours at the cost per step measured in the committed runs; run it with snakemake --cores 2 --config "
        "claims=tiny budget=paper (on SLURM: snakemake --profile profiles/slurm --config claims=tiny budget=paper; "
        "on a GPU machine: snakemake --cores 8 --resources gpu=1 --config claims=tiny budget=paper device=cuda)")
    decided = minimal_stats(verdict=_verdict("supported", True, False, []), settling_budget=settling)
    assert settled_by(decided) is None


def test_a_failed_control_leads_the_summary_with_its_measured_value_and_rule() -> None:
    control = {"name": "low-level-is-competent", "kind": "adequacy", "rule": "d.x.t.point >= 10", "passed": False,
               "measured": {"d.x.t.point": 9.996}, "rationale": "why"}
    statistics = _interval("a.x.t", 0.1, 0.2, 0.3) | _interval("d.x.t", 9.99, 9.996, 10.0)
    stats = minimal_stats(rules={"supported_if": "a.x.t.ci_low > 0.5", "contradicted_if": "a.x.t.ci_high < 0.5"},
                          statistics=statistics, controls=[control],
                          verdict=_verdict("not judged", False, True, ["low-level-is-competent"]))
    # 9.996 would print as "10.0" at three significant digits: it gets the places that show it is below 10.
    assert _plain(measured_lines(stats)) == ["d.x.t.point = 9.996 (control low-level-is-competent: >= 10)",
                                        "a.x.t = 0.20 [0.10, 0.30] (rule: ci_low > 0.5, ci_high < 0.5)"]
