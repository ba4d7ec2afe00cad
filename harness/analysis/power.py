"""How many seeds an inconclusive comparison would need, from the observed effect and spread. No torch.

Two answers, both assuming the observed effect is the true one:
- Welch's t-test power (Colas et al. 2018, "How Many Random Seeds?"): the smallest number of seeds per
  condition at which a two-sided Welch test at level 0.05 detects the observed difference with power 0.8;
- CI projection: bootstrap CI half-widths shrink as 1/sqrt(n), so the seeds at which a rule's interval bound
  (e.g. `probability_of_improvement.ci_low > 0.3`) would clear its threshold if the point estimate held.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import ConfigDict
from pydantic.dataclasses import dataclass
from scipy import stats as scipy_stats

from harness.spec.rules import COMPARATORS, interval_thresholds, parse_rule

MAX_SEEDS = 10_000
NOT_COMPUTED = "statistic not computed"
"""A projection's reason where the bound does not exist at these seeds (an exact interval that needs more)."""


def welch_power(effect: float, sd_x: float, sd_y: float, n: int, alpha: float = 0.05) -> float:
    """Power of a two-sided Welch t-test with n runs per condition when the true difference is `effect`."""
    var_x, var_y = sd_x**2 / n, sd_y**2 / n
    standard_error = math.sqrt(var_x + var_y)
    if standard_error == 0.0:
        return 1.0 if effect != 0.0 else 0.0
    df = (var_x + var_y) ** 2 / (var_x**2 / (n - 1) + var_y**2 / (n - 1))
    critical = scipy_stats.t.ppf(1.0 - alpha / 2.0, df)
    noncentrality = effect / standard_error
    return float(scipy_stats.nct.sf(critical, df, noncentrality) + scipy_stats.nct.cdf(-critical, df, noncentrality))


def welch_seeds_needed(x: np.ndarray, y: np.ndarray, power: float = 0.8, alpha: float = 0.05) -> int | None:
    """Smallest n (runs per condition, ≥ 2) reaching `power`; None when no difference was observed."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    effect = float(x.mean() - y.mean())
    sd_x = float(x.std(ddof=1)) if x.size > 1 else 0.0
    sd_y = float(y.std(ddof=1)) if y.size > 1 else 0.0
    if effect == 0.0:
        return None
    n = 2
    while welch_power(effect, sd_x, sd_y, n, alpha) < power:
        n = n + 1 if n < 64 else int(n * 1.1)  # exact near the start, geometric beyond
        if n > MAX_SEEDS:
            return None
    return n


@dataclass(frozen=True, config=ConfigDict(extra="forbid"))
class Projection:
    """Seeds at which one bound a rule tests would meet its threshold (stats.json's power.projections)."""

    rule: str
    statistic: str
    comparator: str
    threshold: float
    seeds_needed: int | None
    reason: str


def seeds_for_bound(point: float, bound: float, seeds: int, comparator: str, threshold: float) -> tuple[int | None, str]:
    """Seeds at which a CI bound would satisfy `bound comparator threshold`, if the point estimate held."""
    if COMPARATORS[comparator](bound, threshold):
        return seeds, "already satisfied"
    distance = point - threshold if comparator in (">", ">=") else threshold - point
    if distance <= 0:
        return None, "the point estimate itself is on the wrong side of the threshold: more seeds would not help"
    half_width = abs(point - bound)
    needed = math.ceil(seeds * (half_width / distance) ** 2)
    if needed > MAX_SEEDS:
        return None, f"more than {MAX_SEEDS} seeds"
    return max(needed, seeds + 1), "CI half-width shrinks as 1/sqrt(seeds)"


def project_rule(rule_name: str, rule_text: str, statistics: dict[str, float], seeds: int) -> list[Projection]:
    """For each `<stat>.ci_low|ci_high OP number` in a rule: the seeds at which it would hold."""
    projections = []
    for statistic, comparator, threshold in interval_thresholds(parse_rule(rule_text)):
        family = statistic.rsplit(".", 1)[0]
        point, bound = statistics.get(f"{family}.point"), statistics.get(statistic)
        if point is None or bound is None or not (math.isfinite(point) and math.isfinite(bound)):
            needed, reason = None, NOT_COMPUTED
        else:
            needed, reason = seeds_for_bound(point, bound, seeds, comparator, threshold)
        projections.append(Projection(rule_name, statistic, comparator, threshold, needed, reason))
    return projections
