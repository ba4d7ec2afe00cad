"""Design false-verdict rates (harness/analysis/design_rates.py): against exact answers where one exists, the
mirror-image
property the gate needs, which designs can fire, and the gate itself."""

from __future__ import annotations

import math
from math import comb

import numpy as np
import pytest

from harness.analysis import design_rates
from harness.analysis.design_rates import SHAPES, Design, comparison_fires, design_rate
from harness.analysis.claim_design import DESIGN_RATE_CHECK, design_rate_check, seeds_to_decide
from harness.statistics.distribution_free import median_interval
from harness.analysis.error_rates import Source, rule_rate
from harness.statistics.intervals import t_interval
from harness.spec.rules import FALSE_VERDICT_AIM, evaluate_rule, parse_rule
from harness.analysis.verdict import NOT_JUDGED, decide

MEAN = "mean_t.score.a.task"
MEDIAN = "median_exact.score.a.task"


def _within(rate: float, exact: float, simulations: int) -> bool:
    return abs(rate - exact) <= 3 * math.sqrt(exact * (1 - exact) / simulations) + 1e-12


@pytest.mark.parametrize("n", [3, 5, 10])
def test_a_t_bound_on_normal_scores_fires_at_its_exact_rate(n: int) -> None:
    fires = comparison_fires(parse_rule(f"{MEAN}.ci_low > 2"), design_rates.Shape("normal"), Design(n, 1, 0.95), 1)
    assert _within(fires.mean(), 0.025, fires.size)


@pytest.mark.parametrize("n", [6, 10])
def test_the_median_bound_fires_at_most_its_exact_binomial_rate_on_every_shape(n: int) -> None:
    exact = comb(n, 0) / 2 ** n if n == 6 else (comb(10, 0) + comb(10, 1)) / 2 ** 10
    rate = design_rate(f"{MEDIAN}.ci_low > 0", Design(n, 1, 0.95))
    assert rate.rate <= exact + 3 * math.sqrt(exact / rate.simulations) and rate.decides
    normal = comparison_fires(parse_rule(f"{MEDIAN}.ci_low > 0"), design_rates.Shape("normal"), Design(n, 1, 0.95), 2)
    assert _within(normal.mean(), exact, normal.size)


def test_an_or_of_two_bounds_adds_their_rates() -> None:
    # Two independent statistics each on its boundary: 1 - (1 - 0.025)^2 = 4.94% on normal scores.
    rule = f"{MEAN}.ci_low > 0 or mean_t.score.b.task.ci_low > 0"
    normal = design_rate(rule, Design(10, 1, 0.95), shapes=[design_rates.Shape("normal")])
    assert _within(normal.rate, 1 - 0.975 ** 2, normal.simulations)


def test_a_skewed_one_sample_mean_is_refused_where_the_median_is_not() -> None:
    t_rate = design_rate(f"{MEAN}.ci_high < 1", Design(10, 1, 0.95))
    assert t_rate.rate > 0.1 and "lognormal" in t_rate.worst_shape and not t_rate.decides
    assert design_rate(f"{MEDIAN}.ci_high < 1", Design(10, 1, 0.95)).decides


def _mirror(rule: str) -> str:
    """The same rule on negated values: numbers negated, bounds and comparators swapped."""
    swapped = {"ci_low": "ci_high", "ci_high": "ci_low", ">": "<", "<": ">"}
    words = []
    for word in rule.split():
        if word in swapped:
            words.append(swapped[word])
        elif word.rpartition(".")[2] in swapped:
            base, _, field = word.rpartition(".")
            words.append(f"{base}.{swapped[field]}")
        else:
            try:
                words.append(repr(-float(word)))
            except ValueError:
                words.append(word)
    return " ".join(words)


def test_the_gate_decides_identically_on_a_data_set_and_its_mirror_image() -> None:
    # vaml-mbac's kind of design: 3 paired per-seed differences, one seed far from the other two.
    rules = {"supported_if": "paired_difference.r.x.y.t.ci_high < 50",
             "contradicted_if": "paired_difference.r.x.y.t.ci_low > 50"}
    mirrored = {name: _mirror(text) for name, text in rules.items()}
    assert mirrored["supported_if"] == "paired_difference.r.x.y.t.ci_low > -50.0"
    design = Design(3, 1, 0.95)
    rates = {name: design_rate(text, design) for name, text in rules.items()}
    mirror_rates = {name: design_rate(text, design) for name, text in mirrored.items()}
    assert {n: r.rate for n, r in rates.items()} == {n: r.rate for n, r in mirror_rates.items()}  # exactly
    rng = np.random.default_rng(3)
    for _ in range(50):
        data = rng.lognormal(3.0, 1.0, 3) - 40.0
        outcomes = []
        for values, texts, design_rates_ in ((data, rules, rates), (-data, mirrored, mirror_rates)):
            interval = t_interval(values)
            statistics = {f"paired_difference.r.x.y.t.{f}": v for f, v in interval.as_dict().items()}
            held = {name: text for name, text in texts.items() if evaluate_rule(parse_rule(text), statistics)}
            check = design_rate_check(held, design_rates_, design)
            verdict = decide(texts["supported_if"], texts["contradicted_if"], statistics, "reduced",
                             controls=[check] if check else [])
            outcomes.append(verdict.outcome)
        assert outcomes[0] == outcomes[1]
    # The resampled rate (the diagnostic) does not have this property: on a skewed data set and its mirror it
    # swaps between the two rules, as the gate it replaces did (0.033 / 0.294 against 0.294 / 0.033 here).
    data = np.array([10.0, 12.0, 140.0])
    resampled = [rule_rate(parse_rule(rules["contradicted_if"]), {"paired_difference.r.x.y.t": Source("t", v)}, 1)
                 for v in (data, 100.0 - data)]
    assert abs(resampled[0] - resampled[1]) > 0.1


def test_designs_that_cannot_fire_are_known_before_anything_runs() -> None:
    poi = "probability_of_improvement.ci_low > 0.5"
    assert not design_rate(poi, Design(3, 1, 0.95)).can_fire  # 3 v 3: the exact p is at best 1/20 > 0.025
    assert design_rate(poi, Design(4, 1, 0.95)).can_fire
    assert not design_rate(f"{MEDIAN}.ci_low > 0", Design(5, 1, 0.95)).can_fire  # 1/32 > 0.025
    assert design_rate(f"{MEDIAN}.ci_low > 0", Design(6, 1, 0.95)).can_fire
    found = seeds_to_decide(poi, Design(3, 1, 0.95))
    assert found is not None and found[0] >= 4 and found[1].decides
    # Two intervals compared with each other: a median interval that does not exist at 5 seeds is never apart
    # from anything, however the comparison reads (it rejects no hypothesis alone, so only existence can say).
    apart = f"{MEDIAN}.ci_low >= median_exact.s.other.t.ci_high"
    assert not design_rate(apart, Design(5, 1, 0.95)).can_fire
    assert design_rate(apart, Design(6, 1, 0.95)).can_fire
    assert not design_rate(f"{MEDIAN}.ci_high < 0 or {apart}", Design(5, 1, 0.95)).can_fire
    # Nor its point, which the aggregation does not write without the interval.
    assert not design_rate(f"{MEDIAN}.point > 0", Design(5, 1, 0.95)).can_fire
    assert design_rate(f"{MEDIAN}.point > 0", Design(6, 1, 0.95)).can_fire


def test_a_comparison_at_its_statistics_range_end_is_exact() -> None:
    # A violation rate is never negative: with the truth at 0 no data set shows a violation, so "> 0" is a proof.
    exact = design_rate("stated_bound_violation_rate.c.t.point > 0", Design(3, 1, 0.95))
    assert exact.rate == 0.0 and exact.decides
    # "<= 0" cannot prove there is none: with violations rare, no sample shows them.
    assert not design_rate("stated_bound_violation_rate.c.t.point <= 0", Design(3, 1, 0.95)).decides


def test_the_rate_is_the_same_number_every_time() -> None:
    rule = "probability_of_improvement.ci_low > 0.3"
    first = design_rate(rule, Design(5, 2, 0.95))
    design_rates._design_rate.cache_clear()
    design_rates._poi_shift.cache_clear()
    assert design_rate(rule, Design(5, 2, 0.95)) == first
    assert first.shapes == len(SHAPES) / 2 == 5


def test_the_gate_passes_a_deciding_rule_and_stops_one_that_does_not() -> None:
    design = Design(3, 1, 0.95)
    skewed = f"{MEAN}.ci_high < 1"
    rates = {"supported_if": design_rate(skewed, design)}
    check = design_rate_check({"supported_if": skewed}, rates, design)
    assert check.name == DESIGN_RATE_CHECK and not check.passed
    assert "fires wrongly" in check.reason and "no number of seeds up to 30 would" in check.reason
    assert check.measured == {"supported_if.design_false_verdict_rate": rates["supported_if"].rate}
    paired = "paired_difference.r.x.y.t.ci_high < 50"
    passed = design_rate_check({"supported_if": paired}, {"supported_if": design_rate(paired, design)}, design)
    assert passed.passed and passed.reason == ""
    unknown = design_rate_check({"supported_if": paired}, {}, design)
    assert not unknown.passed and "unknown" in unknown.reason
    assert design_rate_check({}, rates, design) is None  # no rule held: no verdict to guard
    verdict = decide(f"{MEAN}.ci_low > 5", skewed, {f"{MEAN}.ci_high": 0.5}, "reduced", controls=[check])
    assert verdict.outcome == NOT_JUDGED and FALSE_VERDICT_AIM == 0.05
    assert median_interval([1.0, 2.0], 0.95) is None
