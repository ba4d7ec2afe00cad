"""Intervals whose coverage needs no assumption about the shape of per-seed values: exact at any n.

- The median of independent values with the order-statistic interval [x_(k), x_(n+1-k)]: the number of values
  below the true median is Binomial(n, 1/2), so the interval misses it on each side with probability
  P(Bin(n, 1/2) <= k - 1) (Conover, *Practical Nonparametric Statistics*, 3rd ed., 1999, Sec. 3.2).
- The centre of symmetry of paired per-seed differences with the Wilcoxon signed-rank interval: the
  Hodges-Lehmann estimate (the median of the n (n + 1) / 2 Walsh averages (d_i + d_j) / 2, i <= j) and the
  Walsh averages of ranks k and M + 1 - k, k from the exact null distribution of the signed-rank statistic
  (Hollander, Wolfe & Chicken, *Nonparametric Statistical Methods*, 3rd ed., 2014, Sec. 3.3). Paired arms that
  differ by a shift have symmetric differences, whatever the shape of each arm's scores.

Each bound errs at most (1 - confidence) / 2. Where n is too small for any order statistic to reach that (the
median at n <= 5 for 95%: 2 / 2^n > 0.05), there is no interval: the statistic is absent and a rule reading it
cannot fire (harness validate says so at plan time). No numpy beyond arrays; no torch.
"""

from __future__ import annotations

from functools import lru_cache
from math import comb

import numpy as np

from harness.statistics.intervals import Interval


@lru_cache(maxsize=None)
def order_statistic_ranks(n: int, confidence: float) -> tuple[int, int] | None:
    """0-based ranks (k - 1, n - k) of the sorted values bounding the median at `confidence`, with the largest k
    whose one-sided miss P(Bin(n, 1/2) <= k - 1) is at most (1 - confidence) / 2; None where even k = 1 misses
    more often."""
    tail = (1 - confidence) / 2
    best = None
    cumulative = 0.0
    for k in range(1, n // 2 + 1):
        cumulative += comb(n, k - 1) / 2 ** n  # P(Bin(n, 1/2) <= k - 1)
        if cumulative > tail + 1e-12:
            break
        best = k
    return None if best is None else (best - 1, n - best)


@lru_cache(maxsize=None)
def signed_rank_null(n: int) -> tuple[float, ...]:
    """P(T+ = t) for t = 0..n (n + 1) / 2 under the null: every subset of ranks 1..n equally likely positive."""
    counts = [1] + [0] * (n * (n + 1) // 2)
    for rank in range(1, n + 1):
        for total in range(len(counts) - 1, rank - 1, -1):
            counts[total] += counts[total - rank]
    return tuple(c / 2 ** n for c in counts)


@lru_cache(maxsize=None)
def signed_rank_ranks(n: int, confidence: float) -> tuple[int, int] | None:
    """0-based ranks (k - 1, M - k) of the sorted Walsh averages bounding the centre at `confidence`
    (M = n (n + 1) / 2), the largest k with P(T+ <= k - 1) <= (1 - confidence) / 2; None where k = 1 misses."""
    tail = (1 - confidence) / 2
    null = signed_rank_null(n)
    total = n * (n + 1) // 2
    best, cumulative = None, 0.0
    for k in range(1, total // 2 + 1):
        cumulative += null[k - 1]
        if cumulative > tail + 1e-12:
            break
        best = k
    return None if best is None else (best - 1, total - best)


def median_interval(values: np.ndarray | list[float], confidence: float) -> Interval | None:
    """The sample median with its exact order-statistic interval; None where n cannot reach `confidence`."""
    x = np.sort(np.asarray(values, dtype=float))
    ranks = order_statistic_ranks(x.size, confidence) if x.size else None
    if ranks is None:
        return None
    return Interval(float(np.median(x)), float(x[ranks[0]]), float(x[ranks[1]]))


def walsh_averages(values: np.ndarray | list[float]) -> np.ndarray:
    """(d_i + d_j) / 2 for i <= j, sorted."""
    d = np.asarray(values, dtype=float)
    i, j = np.triu_indices(d.size)
    return np.sort((d[i] + d[j]) / 2)


def signed_rank_interval(differences: np.ndarray | list[float], confidence: float) -> Interval | None:
    """The Hodges-Lehmann centre of paired differences with its exact signed-rank interval; None where n cannot
    reach `confidence` (n <= 5 at 95%)."""
    walsh = walsh_averages(differences)
    n = np.asarray(differences).size
    ranks = signed_rank_ranks(n, confidence) if n else None
    if ranks is None:
        return None
    return Interval(float(np.median(walsh)), float(walsh[ranks[0]]), float(walsh[ranks[1]]))
