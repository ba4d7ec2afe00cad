"""False-verdict rates by simulation: each family at its boundary, and how a rule's parts combine."""

from __future__ import annotations

import numpy as np
import pytest

from harness.error_rates import Source, comparison_rate, rule_rate
from harness.verdict import parse_rule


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


def test_and_takes_the_largest_part_or_the_sum_and_unknowns_propagate(normal_values: np.ndarray) -> None:
    sources = {"a.x.t": Source("t", normal_values), "b.x.t": Source("bootstrap", normal_values)}
    low = rule_rate(parse_rule("a.x.t.ci_low > 10"), sources, seed=5)
    point = rule_rate(parse_rule("b.x.t.point >= 10"), sources, seed=6)
    assert rule_rate(parse_rule("a.x.t.ci_low > 10 and b.x.t.point >= 10"), sources, seed=5) == max(low, point)
    assert rule_rate(parse_rule("a.x.t.ci_low > 10 or b.x.t.point >= 10"), sources, seed=5) == \
        pytest.approx(min(1.0, low + point))
    # A comparison that excludes nothing, or of two statistics, is left out of `and` and unknown inside `or`.
    assert rule_rate(parse_rule("a.x.t.ci_low > 10 and a.x.t.ci_low <= 20"), sources, seed=5) == low
    assert rule_rate(parse_rule("a.x.t.ci_low > 10 or a.x.t.ci_high < b.x.t.ci_low"), sources, seed=5) is None
    assert rule_rate(parse_rule("missing.x.t.ci_low > 1"), sources, seed=5) is None


def test_runs_without_spread_give_no_rate_and_non_strict_bounds_are_judged_strictly() -> None:
    # Identical values: resampling them says nothing about how the statistic varies.
    assert comparison_rate(Source("t", np.zeros(5)), "ci_high", "<=", 0.0, seed=1) is None
    assert rule_rate(parse_rule("a.x.t.ci_high <= 0"), {"a.x.t": Source("bootstrap", np.ones(3))}, seed=1) is None
    values = np.random.default_rng(2).normal(0.0, 1.0, 8)
    strict = comparison_rate(Source("t", values), "ci_high", "<", 0.0, seed=3)
    assert comparison_rate(Source("t", values), "ci_high", "<=", 0.0, seed=3) == strict
