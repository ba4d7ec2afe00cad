"""How often each verdict rule would fire wrongly at this claim's design, by simulation from its own runs.

A rule such as `probability_of_improvement.ci_low > 0.3` rejects "P <= 0.3"; its false-verdict rate is how often
it holds when the truth sits on that boundary, the least favourable case. Each comparison of a statistic with a
number is simulated under its boundary from the runs behind it (pooled-run resampling, as the verdicts issue
asks): the per-seed values are recentred on the boundary (a shifted pool) and redrawn with replacement at the
claim's numbers of seeds; for P(improvement) each task's pooled runs are split into an arm and a copy shifted
until P(X > Y) in the resampling world reaches the boundary. The statistic is recomputed on every draw exactly
as the aggregation computes it (the same interval method), and the comparison evaluated.

A rule's rate combines its comparisons' rates: `a and b` can only fire wrongly where a part that is false fires,
so the rate is at most the largest part's; `a or b` at most the sum (a union bound). Comparisons that exclude
nothing (`ci_low <= 0.3` beside a `ci_high < 0.5`: "not established") and comparisons of two statistics are not
simulated, nor are statistics whose runs show no spread at all: inside `and` they are left out (which can only
overstate the rate), inside `or` the rule's rate is unknown. Rates are upper bounds in that sense, estimated from the observed spread, so a design with 3 seeds
resamples from 3 values: a rough guide, which the report says.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Optional

import numpy as np
from scipy import stats as scipy_stats

from harness.rank_interval import probability_of_improvement_interval
from harness.stats import CONFIDENCE
from harness.verdict import COMPARATORS, Comparison, Rule, oriented, parse_rule

SIMULATIONS = 1000
BOOTSTRAP_INNER = 200  # per simulated data set, for the bootstrap-interval families (a cheaper percentile CI)


@dataclass(frozen=True)
class Source:
    """What a statistic is computed from: `kind` "t" (Student-t over per-seed values), "bootstrap" (percentile
    bootstrap of the mean of per-seed values) or "poi" (P(improvement) of two `(runs, tasks)` matrices)."""

    kind: str
    values: np.ndarray
    other: Optional[np.ndarray] = None


def _excludes(field: str, comparator: str) -> bool:
    """Whether `field comparator number` rejects a hypothesis: a lower bound above it, an upper bound below it,
    or a point estimate on either side. `ci_low <= b` and `ci_high >= b` reject nothing."""
    if field == "ci_low":
        return comparator in (">", ">=")
    if field == "ci_high":
        return comparator in ("<", "<=")
    return field == "point"


def _t_bounds(draws: np.ndarray) -> dict[str, np.ndarray]:
    n = draws.shape[1]
    mean = draws.mean(axis=1)
    half = scipy_stats.t.ppf(0.5 + CONFIDENCE / 2, n - 1) * draws.std(axis=1, ddof=1) / math.sqrt(n)
    return {"point": mean, "ci_low": mean - half, "ci_high": mean + half}


def _bootstrap_bounds(draws: np.ndarray, rng: np.random.Generator) -> dict[str, np.ndarray]:
    n = draws.shape[1]
    inner = np.take_along_axis(draws[:, None, :], rng.integers(0, n, (draws.shape[0], BOOTSTRAP_INNER, n)), axis=2)
    means = inner.mean(axis=2)
    tail = (1 - CONFIDENCE) / 2
    return {"point": draws.mean(axis=1), "ci_low": np.quantile(means, tail, axis=1),
            "ci_high": np.quantile(means, 1 - tail, axis=1)}


def _mean_rate(source: Source, field: str, comparator: str, boundary: float, rng: np.random.Generator,
               simulations: int) -> float:
    values = np.asarray(source.values, dtype=float)
    pool = values - values.mean() + boundary  # the shifted pool: its mean is the boundary
    draws = pool[rng.integers(0, values.size, (simulations, values.size))]
    bounds = _t_bounds(draws) if source.kind == "t" else _bootstrap_bounds(draws, rng)
    return float(np.mean(COMPARATORS[comparator](bounds[field], boundary)))


def _shift_to(pool: np.ndarray, boundary: float, below: bool) -> float:
    """The shift d for which P(Z > Z' + d) (Z, Z' drawn from the pool, ties half) is nearest the boundary from
    the side the rule's hypothesis holds on: at most it when `below` (a rule rejecting P <= b), else at least."""
    differences = (pool[:, None] - pool[None, :]).ravel()
    candidates = np.unique(np.concatenate([differences, differences - 1e-9, differences + 1e-9]))

    def p_at(shift: float) -> float:
        return float(np.mean(differences > shift) + 0.5 * np.mean(differences == shift))

    achieved = np.array([p_at(s) for s in candidates])
    allowed = achieved <= boundary + 1e-12 if below else achieved >= boundary - 1e-12
    if not allowed.any():
        return float(candidates[0] if not below else candidates[-1])
    index = np.argmin(np.where(allowed, np.abs(achieved - boundary), np.inf))
    return float(candidates[index])


def _poi_rate(source: Source, field: str, comparator: str, boundary: float, rng: np.random.Generator,
              simulations: int) -> float:
    x, y = np.asarray(source.values, dtype=float), np.asarray(source.other, dtype=float)
    below = field == "ci_low" or (field == "point" and comparator in (">", ">="))
    pools = [np.concatenate([x[:, t], y[:, t]]) for t in range(x.shape[1])]
    shifts = [_shift_to(pool, boundary, below) for pool in pools]
    fires = 0
    for _ in range(simulations):
        xs = np.column_stack([pool[rng.integers(0, pool.size, x.shape[0])] for pool in pools])
        ys = np.column_stack([pool[rng.integers(0, pool.size, y.shape[0])] + shift
                              for pool, shift in zip(pools, shifts)])
        interval = probability_of_improvement_interval(xs, ys)
        fires += COMPARATORS[comparator](getattr(interval, field), boundary)
    return fires / simulations


STRICT = {"<=": "<", ">=": ">", "<": "<", ">": ">"}


def comparison_rate(source: Source, field: str, comparator: str, boundary: float, seed: int,
                    simulations: int = SIMULATIONS) -> Optional[float]:
    """How often `field comparator boundary` holds with the truth on the boundary; None where the runs show no
    spread at all (resampling them cannot say how the statistic varies).

    The comparison is evaluated strictly: `ci_high <= 0` rejects "the mean is above 0", whose least favourable
    truths lie just above 0, where `<=` and `<` fire alike."""
    rng = np.random.default_rng(seed)
    values = np.concatenate([np.ravel(source.values), np.ravel(source.other if source.other is not None else [])])
    if np.ptp(values) == 0:
        return None
    rate = _poi_rate if source.kind == "poi" else _mean_rate
    return rate(source, field, STRICT[comparator], boundary, rng, simulations)


def rule_rate(rule: Rule, sources: Mapping[str, Source], seed: int) -> Optional[float]:
    """Upper bound on the rule's false-verdict rate (see the module docstring); None where it cannot be bounded."""
    if isinstance(rule, Comparison):
        found = oriented(rule)
        if found is None:
            return None
        statistic, comparator, boundary = found
        base, _, field = statistic.rpartition(".")
        if base not in sources or not _excludes(field, comparator):
            return None
        return comparison_rate(sources[base], field, comparator, boundary, seed)
    parts = [rule_rate(term, sources, seed + i) for i, term in enumerate(rule.terms)]
    if rule.op == "and":
        known = [p for p in parts if p is not None]
        return max(known) if known else None
    if any(p is None for p in parts):
        return None
    return min(1.0, sum(parts))  # type: ignore[arg-type]


def verdict_error_rates(rules: Mapping[str, str], sources: Mapping[str, Source], seed: int) -> dict[str, object]:
    """{rule name: {"rate": bound or None, "simulations": n}} for the claim's two rules."""
    return {name: {"rate": rule_rate(parse_rule(text), sources, seed), "simulations": SIMULATIONS}
            for name, text in rules.items()}
