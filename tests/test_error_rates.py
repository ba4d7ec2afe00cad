"""The resampled false-verdict rates (a diagnostic): each family at its boundary, and how a rule's parts combine."""

from __future__ import annotations

import numpy as np
import pytest

from harness.analysis.error_rates import (
    REJECTS_NOTHING, Source, combined_rate, comparison_fires, comparison_rate, rule_rate,
)
from harness.spec.rules import parse_rule


@pytest.fixture
def normal_values() -> np.ndarray:
    return np.random.default_rng(0).normal(3.0, 1.0, 10)


def test_a_t_interval_bound_fires_near_its_nominal_rate_at_the_boundary(normal_values: np.ndarray) -> None:
    rate = comparison_rate(Source("t", normal_values), "ci_low", ">", 0.0, seed=1)
    assert 0.0 < rate <= 0.06  # nominal 2.5%; the resampling world of 10 values is a little rougher
    far = comparison_rate(Source("t", normal_values), "ci_high", "<", 0.0, seed=1)
    assert far == pytest.approx(rate, abs=0.03)  # symmetric data: either side alike


def test_a_point_rule_is_a_coin_flip_at_its_boundary(normal_values: np.ndarray) -> None:
    # "x.point >= b" rejects "mean < b"; with the truth at b, the mean of the draws lands above b half the time.
    rate = comparison_rate(Source("bootstrap", normal_values), "point", ">=", 5.0, seed=2)
    assert 0.35 < rate < 0.65


def test_probability_of_improvement_rule_at_no_difference() -> None:
    rng = np.random.default_rng(4)
    x, y = rng.normal(0.0, 1.0, (5, 2)), rng.normal(0.0, 1.0, (5, 2))
    rate = comparison_rate(Source("poi", x, y), "ci_low", ">", 0.5, seed=3, simulations=1000)
    assert rate <= 0.06


def test_a_rule_fires_wrongly_as_often_as_its_worst_case_allows() -> None:
    # Two comparisons' outcomes on four draws. "a and b" is false wherever one part is false; with b true (it may
    # then hold every time) the rule holds whenever a does: the worse part's rate. "a or b" is false only with both
    # false, and then holds on any draw where either does.
    a, b = np.array([True, True, False, False]), np.array([True, False, True, False])
    assert combined_rate(parse_rule("a.ci_low > 0 and b.ci_low > 0"), [a, b]) == 0.5
    assert combined_rate(parse_rule("a.ci_low > 0 or b.ci_low > 0"), [a, b]) == 0.75
    # (a or b) and c with c true every time: as "a or b"; with c on its boundary and rarely firing, lower.
    c = np.array([False, False, False, True])
    assert combined_rate(parse_rule("(a.ci_low > 0 or b.ci_low > 0) and c.ci_low > 0"), [a, b, c]) == 0.75
    # A part that rejects nothing never makes a false verdict: only the other part's rate counts. An unknown part
    # may hold every time even when false, which leaves either rule's rate unknown.
    assert combined_rate(parse_rule("a.ci_low > 0 and b.ci_low <= 0"), [a, REJECTS_NOTHING]) == 0.5
    # ...but under `or` it is a branch without a test, which fires whatever the truth: no rate bounds it.
    assert combined_rate(parse_rule("a.ci_low > 0 or b.ci_low <= 0"), [a, REJECTS_NOTHING]) is None
    assert combined_rate(parse_rule("a.ci_low > 0 and b.ci_low > 0"), [a, None]) is None
    assert combined_rate(parse_rule("a.ci_low > 0 or b.ci_low > 0"), [a, None]) is None


def test_rule_rates_come_from_each_comparisons_simulation(normal_values: np.ndarray) -> None:
    sources = {"a.x.t": Source("t", normal_values), "b.x.t": Source("bootstrap", normal_values)}
    low = comparison_fires(sources["a.x.t"], "ci_low", ">", 10.0, seed=5)
    point = comparison_fires(sources["b.x.t"], "point", ">=", 10.0, seed=6)  # the second part's seed: 5 + 1
    assert rule_rate(parse_rule("a.x.t.ci_low > 10 and b.x.t.point >= 10"), sources, seed=5) == \
        max(low.mean(), point.mean())
    assert rule_rate(parse_rule("a.x.t.ci_low > 10 or b.x.t.point >= 10"), sources, seed=5) == \
        pytest.approx((low | point).mean())
    # A comparison that excludes nothing is left out; one of a statistic the claim does not produce is unknown.
    assert rule_rate(parse_rule("a.x.t.ci_low > 10 and a.x.t.ci_low <= 20"), sources, seed=5) == low.mean()
    assert rule_rate(parse_rule("a.x.t.ci_low > 10 and missing.x.t.ci_low > 1"), sources, seed=5) is None


def test_two_statistics_compare_at_equal_means() -> None:
    # Non-overlapping 95% t intervals of two arms with the same mean: rarer than either bound's 2.5%.
    rng = np.random.default_rng(8)
    sources = {"a.x.t": Source("t", rng.normal(0.0, 1.0, 400), seeds=5),
               "b.x.t": Source("t", rng.normal(7.0, 2.0, 400), seeds=5)}
    separated = rule_rate(parse_rule("a.x.t.ci_high < b.x.t.ci_low"), sources, seed=1, simulations=4000)
    assert 0.0 < separated < 0.02
    assert rule_rate(parse_rule("a.x.t.point < b.x.t.point"), sources, seed=1, simulations=4000) == \
        pytest.approx(0.5, abs=0.04)
    # Overlapping intervals reject nothing: alone, such a rule fires whatever the truth, so it has no rate.
    assert rule_rate(parse_rule("a.x.t.ci_low < b.x.t.ci_high"), sources, seed=1) is None


def test_runs_without_spread_give_no_rate_and_non_strict_bounds_are_judged_strictly() -> None:
    # Identical values: resampling them says nothing about how the statistic varies.
    assert comparison_rate(Source("t", np.zeros(5)), "ci_high", "<=", 0.0, seed=1) is None
    assert rule_rate(parse_rule("a.x.t.ci_high <= 0"), {"a.x.t": Source("bootstrap", np.ones(3))}, seed=1) is None
    values = np.random.default_rng(2).normal(0.0, 1.0, 8)
    strict = comparison_rate(Source("t", values), "ci_high", "<", 0.0, seed=3)
    assert comparison_rate(Source("t", values), "ci_high", "<=", 0.0, seed=3) == strict
