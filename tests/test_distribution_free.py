"""The distribution-free intervals (harness/statistics/distribution_free.py): ranks by hand, and coverage by
simulation beside
the Student-t interval on the same normal, skewed, tied and heavy-tailed scores."""

from __future__ import annotations

from itertools import product
from math import comb

import numpy as np
import pytest

from harness.statistics.distribution_free import (
    median_interval, order_statistic_ranks, signed_rank_interval, signed_rank_null, signed_rank_ranks,
)
from harness.statistics.intervals import t_interval

REPLICATIONS = 4000


def test_order_statistic_ranks_by_hand() -> None:
    # n = 10: P(Bin(10, 1/2) <= 1) = 11/1024 = 0.0107 <= 0.025, P(<= 2) = 56/1024 = 0.0547 > 0.025: k = 2.
    assert order_statistic_ranks(10, 0.95) == (1, 8)
    # n = 5: P(<= 0) = 1/32 = 0.031 > 0.025: no 95% interval; at 90% (tail 0.05) k = 1, the range.
    assert order_statistic_ranks(5, 0.95) is None and order_statistic_ranks(5, 0.90) == (0, 4)
    assert order_statistic_ranks(6, 0.95) == (0, 5)  # 1/64 = 0.016
    interval = median_interval([5.0, 1.0, 4.0, 2.0, 3.0, 6.0], 0.95)
    assert (interval.point, interval.ci_low, interval.ci_high) == (3.5, 1.0, 6.0)
    assert median_interval([1.0, 2.0, 3.0], 0.95) is None


def test_signed_rank_null_against_enumeration() -> None:
    for n in (1, 4, 7):
        counts = np.zeros(n * (n + 1) // 2 + 1)
        for signs in product((0, 1), repeat=n):
            counts[sum(rank for rank, positive in zip(range(1, n + 1), signs) if positive)] += 1
        assert np.allclose(signed_rank_null(n), counts / 2 ** n)
    # n = 6: P(T+ <= 0) = 1/64 <= 0.025 and P(T+ <= 1) = 2/64 > 0.025: the extreme Walsh averages.
    assert signed_rank_ranks(6, 0.95) == (0, 20) and signed_rank_ranks(5, 0.95) is None
    # Hollander, Wolfe & Chicken's table: n = 10 at 95% uses k = 9 (P(T+ <= 8) = 0.0244).
    assert signed_rank_ranks(10, 0.95) == (8, 46)


def test_hodges_lehmann_by_hand() -> None:
    d = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0]
    walsh = sorted((d[i] + d[j]) / 2 for i in range(6) for j in range(i, 6))
    interval = signed_rank_interval(d, 0.95)
    assert interval.point == pytest.approx(float(np.median(walsh)))
    assert (interval.ci_low, interval.ci_high) == (walsh[0], walsh[-1])


def _scores(shape: str, rng: np.random.Generator, size: tuple[int, int]) -> tuple[np.ndarray, float, float]:
    """(values, true median, true mean)."""
    if shape == "normal":
        return rng.normal(0.0, 1.0, size), 0.0, 0.0
    if shape == "lognormal":
        return rng.lognormal(0.0, 1.0, size), 1.0, float(np.exp(0.5))
    if shape == "heavy-tailed":
        return rng.standard_t(3, size), 0.0, 0.0
    return np.minimum(rng.normal(0.0, 1.0, size), 0.5), 0.0, 0.5 * 0.3085375 - 0.3520653  # ceiling-tied


@pytest.mark.parametrize("shape", ["normal", "lognormal", "heavy-tailed", "ceiling-tied"])
@pytest.mark.parametrize("n", [6, 10])
def test_the_median_interval_covers_whatever_the_shape_where_the_t_interval_may_not(shape: str, n: int) -> None:
    rng = np.random.default_rng([n, len(shape)])
    values, median, mean = _scores(shape, rng, (REPLICATIONS, n))
    ranks = order_statistic_ranks(n, 0.95)
    exact_miss = sum(comb(n, i) for i in range(ranks[0] + 1)) / 2 ** n  # each side, continuous scores
    intervals = [median_interval(row, 0.95) for row in values]
    below = np.mean([i.ci_high < median for i in intervals])
    above = np.mean([i.ci_low > median for i in intervals])
    # A one-sided miss at most its exact rate (plus 3 Monte Carlo s.e.); ties at the ceiling only cover more.
    slack = 3 * np.sqrt(exact_miss / REPLICATIONS)
    assert below <= exact_miss + slack and above <= exact_miss + slack, (below, above, exact_miss)
    t_below = np.mean([t.ci_high < mean for t in (t_interval(row) for row in values)])
    print(shape, n, f"median misses {below:.3f}/{above:.3f} (exact {exact_miss:.3f}); t misses below {t_below:.3f}")
    if shape == "lognormal":  # the t interval's upper bound misses a skewed mean far more than 2.5%
        assert t_below > 0.05


@pytest.mark.parametrize("shape", ["normal", "lognormal", "heavy-tailed", "ceiling-tied"])
def test_the_signed_rank_interval_covers_paired_differences_of_any_arm_shape(shape: str) -> None:
    rng = np.random.default_rng(len(shape))
    n = 8
    x, _, _ = _scores(shape, rng, (REPLICATIONS, n))
    y, _, _ = _scores(shape, rng, (REPLICATIONS, n))
    effect = 0.7
    intervals = [signed_rank_interval(row, 0.95) for row in x + effect - y]
    covered = np.mean([i.ci_low <= effect <= i.ci_high for i in intervals])
    nominal = 1 - 2 * sum(signed_rank_null(n)[:signed_rank_ranks(n, 0.95)[0] + 1])
    assert covered >= nominal - 3 * np.sqrt(nominal * (1 - nominal) / REPLICATIONS), (covered, nominal)
