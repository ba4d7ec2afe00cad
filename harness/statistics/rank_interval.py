"""The interval verdict rules read for P(improvement): a score interval with honest coverage at a few seeds, and
the exact limit on what a rank statistic can show at a given design.

The percentile bootstrap of P(X > Y) covers far less than 95% at 3-5 runs per arm (and gives [0, 0] when every
pair goes one way). Here, per task, the Mann-Whitney estimate theta = P(X > Y) + P(X = Y) / 2 gets the variance
Hanley & McNeil (1982, Radiology 143:29, eq. 2) derive under exponential placements, written as a function of
the true theta, and the interval is every theta the estimate is within z standard errors of — Newcombe's
"Method 5" (Newcombe 2006, Statistics in Medicine 25:559-573, Part 2), which keeps its coverage near nominal
down to 5 runs per arm and never collapses to a point. Tasks are averaged: theta_bar with variance
sum_t V_t(theta) / T^2 (one theta for all tasks, as the rule reads the average).

No interval can do better than the exact permutation test of "no difference" allows: with n_x and n_y runs per
task the most extreme ranking has probability 1 / C(n_x + n_y, n_x) per task, so at 3 vs 3 on one task
(1/20 = 0.05) no 95% interval can exclude 0.5 whatever the scores. `design_can_reach` says so, and how many
seeds would.
"""

from __future__ import annotations

from functools import lru_cache
from math import comb, prod
from typing import Sequence

import numpy as np
from scipy.optimize import brentq
from scipy.stats import norm

from harness.statistics.intervals import CONFIDENCE, Interval, improvement_probability


def hanley_mcneil_variance(theta: float, n_x: int, n_y: int) -> float:
    """Var(theta_hat) at the true theta, Newcombe's Method 5 form: both arms' sizes replaced by their mean N*,
    so the variance is symmetric in the arms, Var = theta (1 - theta) [1 + (N* - 1)((1 - theta) / (2 - theta)
    + theta / (1 + theta))] / (n_x n_y)."""
    n_star = (n_x + n_y) / 2
    spread = (n_star - 1) * ((1 - theta) / (2 - theta) + theta / (1 + theta))
    return theta * (1 - theta) * (1 + spread) / (n_x * n_y)


@lru_cache(maxsize=4096)
def score_interval(theta_hat: float, sizes: tuple[tuple[int, int], ...], confidence: float = CONFIDENCE
                   ) -> tuple[float, float]:
    """Every theta with (theta_hat - theta)^2 <= z^2 V(theta), V the task average of Hanley-McNeil variances.

    `sizes` holds (n_x, n_y) per task. The bounds are the two roots around theta_hat; at theta_hat = 0 or 1 the
    near bound is theta_hat itself (V vanishes there, so the interval still has width on the other side)."""
    z = float(norm.ppf(0.5 + confidence / 2))
    tasks = len(sizes)

    def excess(theta: float) -> float:
        variance = sum(hanley_mcneil_variance(theta, n_x, n_y) for n_x, n_y in sizes) / tasks ** 2
        return (theta_hat - theta) ** 2 - z * z * variance

    gap = 1e-12  # excess(theta_hat) = -z^2 V <= 0, and 0 at the ends: bracket just beside theta_hat
    low = 0.0 if theta_hat <= gap else brentq(excess, 0.0, theta_hat - gap, xtol=1e-12)
    high = 1.0 if theta_hat >= 1 - gap else brentq(excess, theta_hat + gap, 1.0, xtol=1e-12)
    return float(low), float(high)


def probability_of_improvement_interval(x: np.ndarray, y: np.ndarray, confidence: float = CONFIDENCE) -> Interval:
    """P(X > Y) averaged over task columns of `(runs, tasks)` matrices, with the score interval above.

    Where the design cannot reach `confidence` (`design_can_reach`), the interval is widened to hold 0.5: the
    score interval alone would exclude it at 3 vs 3 when every pair goes one way (an exact p of 0.05)."""
    theta = improvement_probability(x, y)
    sizes = tuple((x.shape[0], y.shape[0]) for _ in range(x.shape[1]))
    low, high = score_interval(round(theta, 12), sizes, confidence)
    if not design_can_reach(sizes, confidence):
        low, high = min(low, 0.5), max(high, 0.5)
    return Interval(theta, low, high)


def smallest_exact_p(sizes: Sequence[tuple[int, int]]) -> float:
    """The smallest one-sided p-value the exact stratified permutation test of 'no difference' can give: every
    task ranked at its most extreme, prod_t 1 / C(n_x + n_y, n_x) (ties only make it larger)."""
    return prod(1 / comb(n_x + n_y, n_x) for n_x, n_y in sizes)


def design_can_reach(sizes: Sequence[tuple[int, int]], confidence: float = CONFIDENCE) -> bool:
    """Whether a two-sided interval at `confidence` can exclude 'no difference' at all at this design."""
    return smallest_exact_p(sizes) <= (1 - confidence) / 2


def seeds_to_reach(tasks: int, confidence: float = CONFIDENCE) -> int:
    """The fewest runs per arm (the same in each arm and task) at which the design can reach `confidence`."""
    n = 1
    while not design_can_reach([(n, n)] * tasks, confidence):
        n += 1
    return n


def design_shortfall(sizes: Sequence[tuple[int, int]], confidence: float = CONFIDENCE) -> str:
    """'' where the design can reach `confidence`; else why not and how many seeds would, in one line."""
    if design_can_reach(sizes, confidence):
        return ""
    seeds = min(min(n_x, n_y) for n_x, n_y in sizes)
    return (f"{seeds} seeds per condition on {len(sizes)} task(s) cannot reach {100 * confidence:.0f}% on "
            f"probability_of_improvement (the exact test's smallest p is {smallest_exact_p(sizes):.3g} > "
            f"{(1 - confidence) / 2:.3g}); {seeds_to_reach(len(sizes), confidence)} would")
