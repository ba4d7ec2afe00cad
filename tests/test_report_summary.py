"""The summary cells a reader sees first: the number that decided leads, and a failed control is not offered
more seeds as its remedy."""

from __future__ import annotations

from harness.report.summary import measured_lines, seeds_table_lead, settled_by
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
                                              "reason": ""}], "welch": None, "design_seeds": {},
             "design_seeds_cost": {}}
    rules = {"supported_if": "a.x.t.ci_low > 0", "contradicted_if": "a.x.t.ci_high < 0"}
    failed = minimal_stats(verdict=_verdict("not judged", False, False, ["baseline-learned"]), power=power)
    assert settled_by(failed).startswith("first the failed control baseline-learned: no number of seeds")
    design_only = minimal_stats(verdict=_verdict("not judged", False, False, ["design-can-reach-95%-a-vs-b"]),
                                power=power, rules=rules)
    assert settled_by(design_only) == ("about 5 seeds per condition and task (now 3), if the observed effect "
                                        "and spread held and the rule's design decides there")


def test_a_part_not_tested_is_settled_by_running_it_not_by_seeds() -> None:
    power = {"seeds_now": 3, "projections": [{"rule": "supported_if", "statistic": "a.x.t.ci_low",
                                              "comparator": ">", "threshold": 0.0, "seeds_needed": 3,
                                              "reason": ""}], "welch": None, "design_seeds": {},
             "design_seeds_cost": {}}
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


_COMMANDS = ["snakemake --cores 2 --config claims=tiny budget=paper",
             "snakemake --profile profiles/slurm --config claims=tiny budget=paper",
             "snakemake --cores 8 --resources gpu=1 --config claims=tiny budget=paper device=cuda"]
_RUN_IT = ("run it with snakemake --cores 2 --config claims=tiny budget=paper (on SLURM: snakemake --profile "
           "profiles/slurm --config claims=tiny budget=paper; on a GPU machine: snakemake --cores 8 --resources "
           "gpu=1 --config claims=tiny budget=paper device=cuda)")


def _settling(**fields) -> dict:
    return {"budget": "paper", "decides": True, "runs": 12, "priced_runs": 12, "cpu_hours": 90.2,
            "cpu_hours_by_task": {"task-a": 90.2}, "unpriced": [], "other_settings": [], "scaled_by": ["env steps"],
            "commands": _COMMANDS} | fields


def _power(projections: list[dict] | None = None, design_seeds: dict | None = None,
           design_seeds_cost: dict | None = None) -> dict:
    return {"seeds_now": 3, "projections": projections or [], "welch": None, "design_seeds": design_seeds or {},
            "design_seeds_cost": design_seeds_cost or {}}


def test_an_undecided_verdict_says_what_the_paper_budget_would_cost_and_how_to_run_it() -> None:
    stats = minimal_stats(verdict=_verdict("not judged", False, False, ["baseline-learned"]),
                          settling_budget=_settling(), power=_power())
    # A failed control: the paper budget's design decides only if its controls pass there.
    assert settled_by(stats).endswith(
        "(see the controls for what was needed). The paper budget, whose rules can decide at its design if its "
        "controls pass there: 12 runs, about 90.2 CPU-hours at the cost the committed runs of each condition and "
        f"task measured, scaled by env steps; {_RUN_IT}")
    decided = minimal_stats(verdict=_verdict("supported", True, False, []), settling_budget=_settling())
    assert settled_by(decided) is None


def test_the_paper_budget_prices_only_what_committed_runs_measured_and_names_the_rest() -> None:
    settling = _settling(runs=20, priced_runs=5, cpu_hours=10.0, cpu_hours_by_task={"task-a": 4.0, "task-b": 6.0},
                         unpriced=["task-c, every condition", "x on task-a"], other_settings=["x: svgd_steps"])
    stats = minimal_stats(settling_budget=settling, power=_power())
    assert settled_by(stats) == (
        "The paper budget, whose rules can decide at its design: 20 runs, the 5 whose condition and task ran here "
        "about 10 CPU-hours (task-a 4, task-b 6) at the cost the committed runs of each condition and task "
        "measured, scaled by env steps; the other 15 not priced, no committed run having measured task-c, every condition; x on "
        "task-a; indicative only, measured with other settings (x: svgd_steps) than the paper budget's; "
        f"{_RUN_IT}")
    nothing = minimal_stats(settling_budget=_settling(priced_runs=0, cpu_hours=None, cpu_hours_by_task={}),
                            power=_power())
    assert "12 runs, none priced (no committed run of their conditions and tasks measured a cost)" in settled_by(nothing)
    # A study with no environment is priced per run, and says so.
    study = minimal_stats(settling_budget=_settling(scaled_by=[]), power=_power())
    assert "12 runs, about 90.2 CPU-hours at the cost the committed runs of each condition and task measured per run;" \
        in settled_by(study)


def _projection(rule: str, statistic: str, comparator: str, threshold: float, seeds: int | None) -> dict:
    return {"rule": rule, "statistic": statistic, "comparator": comparator, "threshold": threshold,
            "seeds_needed": seeds, "reason": "r"}


def test_the_seeds_to_settle_read_the_rule_through_its_ands_and_ors() -> None:
    statistics = _interval("a", 0.1, 0.5, 0.9) | _interval("b", 0.2, 0.6, 1.0)
    projections = [_projection("supported_if", "a.ci_low", ">", 0.3, 7),
                   _projection("supported_if", "b.ci_low", ">", 0.3, 12),
                   _projection("contradicted_if", "a.ci_high", "<", 0.3, None)]
    both = {"supported_if": "a.ci_low > 0.3 and b.ci_low > 0.3", "contradicted_if": "a.ci_high < 0.3"}
    stats = minimal_stats(rules=both, statistics=statistics, power=_power(projections))
    assert settled_by(stats) == ("about 12 seeds per condition and task (now 3), if the observed effect and spread "
                                 "held and the rule's design decides there")
    either = {"supported_if": "a.ci_low > 0.3 or b.ci_low > 0.3", "contradicted_if": "a.ci_high < 0.3"}
    assert "about 7 seeds" in settled_by(minimal_stats(rules=either, statistics=statistics, power=_power(projections)))
    # No fewer than the rule's design needs to decide.
    later = _power(projections, design_seeds={"supported_if": 20, "contradicted_if": 5})
    assert "about 20 seeds" in settled_by(minimal_stats(rules=either, statistics=statistics, power=later))
    # A design that decides at no number of seeds searched: seeds are not offered.
    never = _power(projections, design_seeds={"supported_if": None, "contradicted_if": None})
    assert settled_by(minimal_stats(rules=either, statistics=statistics, power=never)) == (
        "no number of seeds at this design: neither rule's false-verdict rate comes within the aim at any number of "
        "seeds searched (harness validate says what would)")


def test_where_no_interval_exists_yet_the_design_says_how_many_seeds_and_what_they_cost() -> None:
    # At 3 seeds a 98.75% exact interval does not exist: nothing to project, but the design decides from 8.
    projections = [_projection("supported_if", "a.ci_low", ">", 0.0, None) | {"reason": "statistic not computed"},
                   _projection("contradicted_if", "a.ci_high", "<", 0.0, None) | {"reason": "statistic not computed"}]
    cost = {"seeds": 8, "runs": 48, "cpu_hours": 15.5, "unpriced": [], "scaled_by": ["env steps"]}
    power = _power(projections, design_seeds={"supported_if": 8, "contradicted_if": 9},
                   design_seeds_cost={"supported_if": cost, "contradicted_if": cost | {"seeds": 9, "runs": 54}})
    stats = minimal_stats(rules={"supported_if": "a.ci_low > 0", "contradicted_if": "a.ci_high < 0"}, power=power)
    assert settled_by(stats) == (
        "at least 8 seeds per condition and task (now 3), the fewest at which the rule's design decides; nothing in "
        "these runs projects whether the effect would show there (an interval that does not exist at 3 seeds, or "
        "two statistics compared) (48 runs in all, about 15.5 CPU-hours at the cost the committed runs measured, "
        "scaled by env steps)")
    # Two intervals compared: no projection follows them, so an `and` with one waits on the design's seeds too.
    apart = {"supported_if": "a.ci_low > 0 and a.ci_low > b.ci_high", "contradicted_if": "a.ci_high < 0"}
    statistics = _interval("a", 0.1, 0.5, 0.9) | _interval("b", 0.2, 0.6, 1.0)
    known = [_projection("supported_if", "a.ci_low", ">", 0.0, 3), _projection("contradicted_if", "a.ci_high", "<",
                                                                            0.0, None)]
    power = _power(known, design_seeds={"supported_if": 8, "contradicted_if": 8},
                   design_seeds_cost={"supported_if": cost, "contradicted_if": cost})
    assert settled_by(minimal_stats(rules=apart, statistics=statistics, power=power)).startswith("at least 8 seeds")
    # A point on the wrong side: no number of seeds moves it, and nothing is offered.
    point = {"supported_if": "a.point > 0.7", "contradicted_if": "a.point < 0.1"}
    assert settled_by(minimal_stats(rules=point, statistics=statistics, power=_power())) is None


def test_the_seeds_table_does_not_suggest_seeds_settle_a_failed_control_or_an_untested_part() -> None:
    failed = minimal_stats(verdict=_verdict("not judged", False, False, ["baseline-learned"]), power=_power())
    assert seeds_table_lead(failed).startswith("No number of seeds settles a verdict while a control fails "
                                               "(baseline-learned); for reference only")
    untested = minimal_stats(parts=[{"name": "pusher", "statement": "s", "outcome": "not tested",
                                     "supported_rule_held": False, "contradicted_rule_held": False,
                                     "design_rates": {}}], power=_power())
    assert seeds_table_lead(untested).startswith("The parts not tested (pusher) need a budget that runs their tasks, "
                                                 "not more seeds")
    plain = minimal_stats(power=_power(design_seeds={"supported_if": 3, "contradicted_if": None}))
    assert seeds_table_lead(plain).endswith("(3 seeds per condition and task now). A rule decides only where its "
                                            "design does too: supported_if from 3 seeds; contradicted_if at no number "
                                            "of seeds searched")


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


def test_rule_statistics_that_do_not_exist_yet_say_why() -> None:
    rules = {"supported_if": "m.x.t.ci_low > 0", "contradicted_if": "m.x.t.ci_high < 0"}
    absent = minimal_stats(rules=rules, statistics={}, verdict_confidence=0.9875, power=_power())
    assert _plain(measured_lines(absent)) == ["m.x.t: no interval at 3 seeds (the rule's 98.75% interval needs more)"]
    present = minimal_stats(rules=rules, statistics=_interval("m.x.t", -1.0, 0.5, 2.0), power=_power())
    assert _plain(measured_lines(present))[0].startswith("m.x.t = ")
