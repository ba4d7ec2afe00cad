"""A diagnostic: how often each verdict rule would fire wrongly, by resampling the claim's own runs.

It gates nothing. The rate that decides whether a verdict may print belongs to the design and is computed before
anything runs (harness/analysis/design_rates.py); resampling 3-10 observed values makes a rate whose own noise decides
(at 3 seeds it can only be k/27, and mirroring the data can swap two rules' rates). It stays as a look at the
runs' actual spread, labelled as such in the report.

A rule such as `probability_of_improvement.ci_low > 0.3` rejects "P <= 0.3"; its false-verdict rate is how often
it holds when the truth sits on that boundary, the least favourable case. Each comparison of a statistic with a
number is simulated under its boundary from the runs behind it (pooled-run resampling): the per-seed values are
recentred on the boundary (a shifted pool) and redrawn with replacement at the claim's numbers of seeds; for
P(improvement) each task's pooled runs are split into an arm and a copy shifted until P(X > Y) in the
resampling world reaches the boundary. The statistic is recomputed on every draw exactly
as the aggregation computes it (the same interval method), and the comparison evaluated.

A rule's rate is its worst case over the truths it rejects: each comparison is either true (then it may hold
every time) or false, at worst on its boundary (then it holds as often as simulated), in any combination that
makes the rule false; the rule is evaluated on the simulated draws for each combination and the largest share
kept. So `a and b` fires wrongly about as often as its worse part, `a or b` about as often as either part
(1 - (1 - r_a)(1 - r_b) where their draws are independent; parts are simulated independently, exact where they
read different runs; the enumeration is harness/spec/rule_logic.py's). Two intervals compared with each other are
simulated at equal means. Comparisons that reject nothing (`ci_low <= 0.3` beside a `ci_high < 0.5`: "not
established") are left out: joined by `and` to a test they can only stop it firing (a rule with a branch of
them alone has no rate, and validate refuses it). A statistic that is missing, or whose runs show no spread
at all, may hold every time, true or false: where that alone makes the rule fire, its rate is unknown (None).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from harness.analysis.design_rates import t_bounds
from harness.statistics.rank_interval import probability_of_improvement_interval
from harness.statistics.intervals import CONFIDENCE
from harness.spec.rule_logic import evaluate, every_branch_tests, falsifying_truths, leaves, rejects_a_hypothesis
from harness.spec.rules import COMPARATORS, Comparison, Rule, oriented, parse_rule

SIMULATIONS = 1000
BOOTSTRAP_INNER = 200  # per simulated data set, for the bootstrap-interval families (a cheaper percentile CI)


@dataclass(frozen=True)
class Source:
    """What a statistic is computed from: `kind` "t" (Student-t over per-seed values), "bootstrap" (percentile
    bootstrap of the mean of per-seed values) or "poi" (P(improvement) of two `(runs, tasks)` matrices).
    `seeds`: how many seeds each simulated data set has; by default as many as there are values (the claim's
    design), fewer when the values are a large pool standing for a distribution."""

    kind: str
    values: np.ndarray
    other: np.ndarray | None = None
    seeds: int | None = None
    confidence: float = CONFIDENCE  # of the t and P(improvement) intervals; the bootstrap's is rliable's 95%


def _bootstrap_bounds(draws: np.ndarray, rng: np.random.Generator) -> dict[str, np.ndarray]:
    n = draws.shape[1]
    inner = np.take_along_axis(draws[:, None, :], rng.integers(0, n, (draws.shape[0], BOOTSTRAP_INNER, n)), axis=2)
    means = inner.mean(axis=2)
    tail = (1 - CONFIDENCE) / 2
    return {"point": draws.mean(axis=1), "ci_low": np.quantile(means, tail, axis=1),
            "ci_high": np.quantile(means, 1 - tail, axis=1)}


def _bounds_centred_on(source: Source, centre: float, rng: np.random.Generator,
                       simulations: int) -> dict[str, np.ndarray]:
    """The statistic's bounds on `simulations` data sets redrawn from its shifted pool (mean `centre`)."""
    values = np.asarray(source.values, dtype=float)
    pool = values - values.mean() + centre
    draws = pool[rng.integers(0, values.size, (simulations, source.seeds or values.size))]
    return t_bounds(draws, source.confidence) if source.kind == "t" else _bootstrap_bounds(draws, rng)


def _mean_fires(source: Source, field: str, comparator: str, boundary: float, rng: np.random.Generator,
                simulations: int) -> np.ndarray:
    bounds = _bounds_centred_on(source, boundary, rng, simulations)  # the truth on the boundary
    return COMPARATORS[comparator](bounds[field], boundary)


def _shift_to(pool: np.ndarray, boundary: float, below: bool) -> float:
    """The shift d for which P(Z > Z' + d) (Z, Z' drawn from the pool, ties half) is nearest the boundary from
    the side the rule's hypothesis holds on: at most it when `below` (a rule rejecting P <= b), else at least."""
    differences = np.sort((pool[:, None] - pool[None, :]).ravel())
    candidates = np.unique(np.concatenate([differences, differences - 1e-9, differences + 1e-9]))
    above = differences.size - np.searchsorted(differences, candidates, side="right")
    equal = np.searchsorted(differences, candidates, side="right") - np.searchsorted(differences, candidates)
    achieved = (above + 0.5 * equal) / differences.size
    allowed = achieved <= boundary + 1e-12 if below else achieved >= boundary - 1e-12
    if not allowed.any():
        return float(candidates[0] if not below else candidates[-1])
    index = np.argmin(np.where(allowed, np.abs(achieved - boundary), np.inf))
    return float(candidates[index])


def _poi_fires(source: Source, field: str, comparator: str, boundary: float, rng: np.random.Generator,
               simulations: int) -> np.ndarray:
    x, y = np.asarray(source.values, dtype=float), np.asarray(source.other, dtype=float)
    below = field == "ci_low" or (field == "point" and comparator in (">", ">="))
    pools = [np.concatenate([x[:, t], y[:, t]]) for t in range(x.shape[1])]
    shifts = [_shift_to(pool, boundary, below) for pool in pools]
    n_x, n_y = (source.seeds, source.seeds) if source.seeds else (x.shape[0], y.shape[0])
    fires = np.zeros(simulations, dtype=bool)
    for i in range(simulations):
        xs = np.column_stack([pool[rng.integers(0, pool.size, n_x)] for pool in pools])
        ys = np.column_stack([pool[rng.integers(0, pool.size, n_y)] + shift for pool, shift in zip(pools, shifts)])
        interval = probability_of_improvement_interval(xs, ys, source.confidence)
        fires[i] = COMPARATORS[comparator](getattr(interval, field), boundary)
    return fires


STRICT = {"<=": "<", ">=": ">", "<": "<", ">": ">"}


def comparison_fires(source: Source, field: str, comparator: str, boundary: float, seed: int,
                     simulations: int = SIMULATIONS) -> np.ndarray | None:
    """Whether `field comparator boundary` holds, on each of `simulations` data sets drawn with the truth on the
    boundary; None where the runs show no spread at all (resampling them cannot say how the statistic varies).

    The comparison is evaluated strictly: `ci_high <= 0` rejects "the mean is above 0", whose least favourable
    truths lie just above 0, where `<=` and `<` fire alike."""
    rng = np.random.default_rng(seed)
    values = np.concatenate([np.ravel(source.values), np.ravel(source.other if source.other is not None else [])])
    if np.ptp(values) == 0:
        return None
    fires = _poi_fires if source.kind == "poi" else _mean_fires
    return fires(source, field, STRICT[comparator], boundary, rng, simulations)


def comparison_rate(source: Source, field: str, comparator: str, boundary: float, seed: int,
                    simulations: int = SIMULATIONS) -> float | None:
    """The share of `comparison_fires`: how often the comparison holds with the truth on its boundary."""
    fires = comparison_fires(source, field, comparator, boundary, seed, simulations)
    return None if fires is None else float(fires.mean())


REJECTS_NOTHING = "rejects nothing"
"""A leaf's outcome for a comparison that holds of the data, not the truth (`ci_low <= 0.3`): never a false
verdict by itself, it can only stop the rule firing, so it is taken to hold every time."""


def combined_rate(rule: Rule, fires: list) -> float | None:
    """The rule's false-verdict rate from its comparisons' simulated outcomes (`fires`, one per leaf: an array,
    REJECTS_NOTHING, or None where unknown): the largest share of draws on which the rule holds, over every way of
    making each comparison true, or false on its boundary, that leaves the rule itself false. A true comparison
    may hold every time; so may an unknown one, true or false, which makes the rate None wherever it matters."""
    sizes = {f.size for f in fires if isinstance(f, np.ndarray)}
    if len(sizes) > 1:
        raise ValueError(f"comparisons simulated with different numbers of draws: {sorted(sizes)}")
    always = np.ones(sizes.pop() if sizes else 1, dtype=bool)
    free = [i for i, f in enumerate(fires) if not (isinstance(f, str) and f == REJECTS_NOTHING)]
    if not every_branch_tests(rule, [i in free for i in range(len(fires))]):
        return None  # a branch of comparisons that reject nothing fires whatever the truth
    worst = 0.0
    for truth in falsifying_truths(rule, free):
        outcomes = [f if isinstance(f, np.ndarray) and not true else always for f, true in zip(fires, truth)]
        rate = float(evaluate(rule, outcomes, np.logical_and, np.logical_or).mean())
        if rate == 1.0 and any(fires[i] is None and not truth[i] for i in free):
            return None  # an unknown comparison, false, is all that makes the rule hold
        worst = max(worst, rate)
    return worst


def _pair_fires(comparison: Comparison, sources: Mapping[str, Source], seed: int, simulations: int):
    """`a.f OP b.g` for two mean-type statistics: the truth on the boundary is equal means, so both pools are
    centred on zero and drawn independently (the arms' runs are separate)."""
    (left, left_field), (right, right_field) = (str(side).rpartition(".")[::2]
                                                for side in (comparison.left, comparison.right))
    if left not in sources or right not in sources or "poi" in (sources[left].kind, sources[right].kind):
        return None
    rng = np.random.default_rng(seed)
    bounds = []
    for source in (sources[left], sources[right]):
        if np.ptp(np.asarray(source.values, dtype=float)) == 0:
            return None
        bounds.append(_bounds_centred_on(source, 0.0, rng, simulations))
    return COMPARATORS[STRICT[comparison.comparator]](bounds[0][left_field], bounds[1][right_field])


def leaf_fires(comparison: Comparison, sources: Mapping[str, Source], seed: int, simulations: int):
    """One comparison's simulated outcomes at its boundary, REJECTS_NOTHING, or None where unknown."""
    if not rejects_a_hypothesis(comparison):
        return REJECTS_NOTHING
    found = oriented(comparison)
    if found is None:
        return _pair_fires(comparison, sources, seed, simulations)
    statistic, comparator, boundary = found
    base, _, field = statistic.rpartition(".")
    if base not in sources:
        return None
    return comparison_fires(sources[base], field, comparator, boundary, seed, simulations)


def rule_rate(rule: Rule, sources: Mapping[str, Source], seed: int, simulations: int = SIMULATIONS
              ) -> float | None:
    """The rule's false-verdict rate at its worst case (see the module docstring); None where it cannot be bounded."""
    fires = [leaf_fires(leaf, sources, seed + i, simulations) for i, leaf in enumerate(leaves(rule))]
    return combined_rate(rule, fires)


def verdict_error_rates(rules: Mapping[str, str], sources: Mapping[str, Source], seed: int
                        ) -> dict[str, dict[str, float | None]]:
    """{rule name: {"rate": bound or None, "simulations": n}} for the claim's two rules."""
    return {name: {"rate": rule_rate(parse_rule(text), sources, seed), "simulations": SIMULATIONS}
            for name, text in rules.items()}
