"""Power analysis: Welch power against its textbook value and a simulation; CI projection by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as scipy_stats

from harness.analysis.power import project_rule, seeds_for_bound, welch_power, welch_seeds_needed
from harness.spec.rules import interval_thresholds, parse_rule


def test_welch_seeds_for_a_one_sd_effect_is_the_textbook_seventeen() -> None:
    # Two samples with means 1 and 0 and sample sd exactly 1: Cohen's d = 1 needs 17 per group for
    # power 0.8 at alpha 0.05 (two-sided), the classic table value (Cohen 1988, Table 2.4.1).
    half = 1 / math.sqrt(2)
    x, y = np.array([1 - half, 1 + half]), np.array([-half, half])
    assert welch_seeds_needed(x, y) == 17
    assert welch_power(1.0, 1.0, 1.0, 16) < 0.8 <= welch_power(1.0, 1.0, 1.0, 17)


def test_welch_power_matches_a_simulation() -> None:
    rng = np.random.default_rng(0)
    n, effect, trials = 10, 1.0, 4000
    rejections = sum(
        scipy_stats.ttest_ind(rng.normal(effect, 1, n), rng.normal(0, 2, n), equal_var=False).pvalue < 0.05
        for _ in range(trials)
    )
    assert welch_power(effect, 1.0, 2.0, n) == pytest.approx(rejections / trials, abs=0.03)


def test_no_observed_difference_needs_no_finite_number_of_seeds() -> None:
    assert welch_seeds_needed(np.array([1.0, 2.0]), np.array([2.0, 1.0])) is None


def test_ci_projection_by_hand() -> None:
    # Point 0.6, lower bound 0.4 with 5 seeds: half-width 0.2 must shrink to 0.1 -> 5 * (0.2 / 0.1)^2 = 20 seeds.
    assert seeds_for_bound(0.6, 0.4, 5, ">", 0.5) == (20, "CI half-width shrinks as 1/sqrt(seeds)")
    needed, reason = seeds_for_bound(0.45, 0.3, 5, ">", 0.5)
    assert needed is None and "wrong side" in reason
    assert seeds_for_bound(0.6, 0.55, 5, ">", 0.5)[1] == "already satisfied"
    assert seeds_for_bound(0.3, 0.6, 10, "<", 0.5) == (23, "CI half-width shrinks as 1/sqrt(seeds)")


def test_rule_thresholds_are_found_and_turned_around() -> None:
    rule = parse_rule("(a.ci_low > 0.3 and 0.9 >= b.ci_high) or c.point > 1 or d.ci_low > e.ci_high")
    assert interval_thresholds(rule) == [("a.ci_low", ">", 0.3), ("b.ci_high", "<=", 0.9)]


def test_project_rule_reads_point_and_bound_from_the_statistics() -> None:
    stats = {"p.point": 0.6, "p.ci_low": 0.4, "p.ci_high": 0.8}
    (projection,) = project_rule("supported_if", "p.ci_low > 0.5", stats, seeds=5)
    assert projection.seeds_needed == 20 and projection.statistic == "p.ci_low"
