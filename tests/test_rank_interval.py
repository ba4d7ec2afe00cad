"""The P(improvement) interval verdict rules read: its algebra, the exact design limit, and its coverage and
false-verdict rate by simulation at the seeds claims run."""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest
from scipy.stats import norm

from harness.statistics.rank_interval import (
    design_can_reach, hanley_mcneil_variance, probability_of_improvement_interval, score_interval,
    seeds_to_reach, smallest_exact_p,
)
from harness.statistics.intervals import improvement_probability


@pytest.mark.parametrize("theta", [0.1, 0.5, 0.77, 0.95])
@pytest.mark.parametrize("n", [3, 5, 10])
def test_variance_is_hanley_mcneils_at_equal_arms(theta: float, n: int) -> None:
    # Hanley & McNeil (1982) eq. 2 with Q1 = theta / (2 - theta), Q2 = 2 theta^2 / (1 + theta).
    q1, q2 = theta / (2 - theta), 2 * theta ** 2 / (1 + theta)
    expected = (theta * (1 - theta) + (n - 1) * (q1 - theta ** 2) + (n - 1) * (q2 - theta ** 2)) / (n * n)
    assert hanley_mcneil_variance(theta, n, n) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("theta_hat", [0.0, 0.25, 0.5, 8 / 9, 1.0])
def test_bounds_solve_the_score_equation_around_the_estimate(theta_hat: float) -> None:
    sizes = ((3, 3), (3, 3))
    low, high = score_interval(theta_hat, sizes)
    assert 0.0 <= low <= theta_hat <= high <= 1.0 and high - low > 0.1  # never a point, even at 0 or 1
    z2 = norm.ppf(0.975) ** 2
    for bound in (low, high):
        if 0 < bound < 1 and bound != theta_hat:
            variance = sum(hanley_mcneil_variance(bound, *s) for s in sizes) / len(sizes) ** 2
            assert (theta_hat - bound) ** 2 == pytest.approx(z2 * variance, rel=1e-6)


def test_smallest_exact_p_is_the_most_extreme_of_all_rankings() -> None:
    # Brute force over every split of 3 + 3 distinct scores: the share of splits whose U is at least the largest.
    pooled = np.arange(6.0)
    u = [improvement_probability(pooled[list(i)][:, None], np.delete(pooled, list(i))[:, None])
         for i in combinations(range(6), 3)]
    assert np.mean(np.array(u) >= max(u)) == pytest.approx(smallest_exact_p([(3, 3)])) == pytest.approx(1 / 20)
    assert not design_can_reach([(3, 3)]) and design_can_reach([(4, 4)]) and design_can_reach([(3, 3)] * 2)
    assert seeds_to_reach(1) == 4 and seeds_to_reach(2) == 3 and seeds_to_reach(5) == 2


def test_three_vs_three_on_one_task_never_excludes_no_difference() -> None:
    x, y = np.array([[10.0], [11.0], [12.0]]), np.array([[0.0], [1.0], [2.0]])
    interval = probability_of_improvement_interval(x, y)
    assert interval.point == 1.0 and interval.ci_low <= 0.5 < interval.ci_high
    four = probability_of_improvement_interval(np.vstack([x, [[13.0]]]), np.vstack([y, [[3.0]]]))
    assert four.ci_low > 0.5  # exact p = 1/70 < 0.025: reachable, and the interval says so


def test_skewed_scores_give_the_interval_of_their_ranks() -> None:
    # A rank statistic: any increasing transform of the scores (log-normal from normal) changes nothing, so
    # the normal scenarios below stand for skewed ones too.
    rng = np.random.default_rng(3)
    x, y = rng.normal(1.0, 1.0, (5, 2)), rng.normal(0.0, 1.0, (5, 2))
    assert probability_of_improvement_interval(np.exp(x), np.exp(y)) == probability_of_improvement_interval(x, y)


def _scenarios():
    """(name, draw(rng, shape, shifted)): normal and ceiling-tied scores, no difference and two shifts."""
    return [
        ("normal-null", lambda rng, shape, s: rng.normal(0.0, 1.0, shape)),
        ("normal-shift", lambda rng, shape, s: rng.normal(1.0 if s else 0.0, 1.0, shape)),
        ("normal-far", lambda rng, shape, s: rng.normal(2.5 if s else 0.0, 1.0, shape)),
        ("tied-null", lambda rng, shape, s: np.minimum(rng.normal(0.0, 1.0, shape), 0.5)),
        ("tied-shift", lambda rng, shape, s: np.minimum(rng.normal(0.7 if s else 0.0, 1.0, shape), 0.5)),
    ]


def _true_theta(draw, rng: np.random.Generator) -> float:
    x, y = draw(rng, 400_000, True), draw(rng, 400_000, False)
    return float(np.mean(x > y) + 0.5 * np.mean(x == y))


def test_coverage_and_false_verdict_rate_by_simulation() -> None:
    """At 3, 5 and 10 runs per arm, one and three tasks: wherever the design can reach 95%, the interval covers
    the true P(X > Y) at least 93% of the time; "ci_low > 0.5" fires at most 5% of the time when there is no
    difference (nominal 2.5%). At 3 vs 3 on one task (a design that cannot reach 95%, so its verdicts are "not
    judged") the coverage is reported, not promised: it falls to about 91% near P = 0.96."""
    rng = np.random.default_rng(20261216)
    reps = 1500
    coverage, false_rate = {}, {}
    for name, draw in _scenarios():
        theta = _true_theta(draw, rng)
        for tasks in (1, 3):
            for n in (3, 5, 10):
                hits = fires = 0
                for _ in range(reps):
                    interval = probability_of_improvement_interval(draw(rng, (n, tasks), True),
                                                                   draw(rng, (n, tasks), False))
                    hits += interval.ci_low <= theta <= interval.ci_high
                    fires += interval.ci_low > 0.5
                coverage[(name, tasks, n)] = hits / reps
                if name.endswith("null"):
                    false_rate[(name, tasks, n)] = fires / reps
    print("coverage:", coverage, "false 'ci_low > 0.5' rate:", false_rate)
    reachable = {k: v for k, v in coverage.items() if design_can_reach([(k[2], k[2])] * k[1])}
    assert len(reachable) == len(coverage) - len(_scenarios())  # only 3 vs 3 on one task is out of reach
    assert min(reachable.values()) >= 0.93, {k: v for k, v in reachable.items() if v < 0.93}
    assert max(false_rate.values()) <= 0.05, false_rate
