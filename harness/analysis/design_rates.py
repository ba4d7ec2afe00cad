"""How often a verdict rule fires wrongly at a claim's design, computed before anything runs.

A rule such as `mean_t.x.c.t.ci_low > 0.3` rejects "the mean is at most 0.3"; its false-verdict rate is how often
it holds when the truth sits on that boundary, the least favourable case. That rate belongs to the design (the
seeds per arm, the tasks, the interval family and its confidence), not to the runs: here it is simulated from a
declared family of score shapes, never from the claim's own 3-10 values, whose skew is itself chance.

Every shape is simulated with the truth on each comparison's boundary, each way up (the shape and its mirror
image, so that a data set and its mirror meet the same gate):

- `normal`: N(0, 1);
- `lognormal`: exp(N(0, 1)), sigma = 1 (skewness 6.2);
- `ceiling-tied`: min(N(0, 1), 0.5), so about 31% of seeds tie at a ceiling;
- `heavy-tailed`: Student t with 3 degrees of freedom;
- `failing-seeds`: a mixture in which 20% of seeds fail (N(-6, 1)) and the rest succeed (N(0, 1)).

How a shape becomes a family's per-seed values, with the truth on the boundary b:
- one-sample families (`mean_t.…`, a run scalar's bootstrap mean `<scalar>.…`): the shape shifted to mean b;
  `median_exact.…`: shifted to median b;
- paired families (`paired_difference.…`, `paired_log_ratio.…`, `paired_signed_rank.…`): each arm's seed draws
  its own noise from the shape and the per-seed difference is b + e_x - e_y (two arms of one design differ by a
  shift; the difference is then symmetric, whatever the shape);
- `probability_of_improvement`: per task, x from the shape and y from the shape shifted until
  P(x > y) + P(x = y) / 2 = b (every task at the boundary), the arms' seeds independent.
A point estimate of any other family is simulated as a one-sample mean. A comparison at the end of its
statistic's declared range (`point > 0` for a rate that is never negative) holds of no data when the truth is
there (a point mass), so it never fires wrongly: a violation found is a proof, and its rate is exact (0).

A rule's rate under one shape is its worst case over the truths it rejects (harness/spec/rule_logic.py's
enumeration, as in harness/analysis/error_rates.py): each comparison true (then it may hold every time) or false on its
boundary. Comparisons are simulated independently (exact where they read different runs). The design rate is
the worst shape's, with its Monte Carlo standard error; it gates a verdict (within the aim by two standard
errors) and is what the report prints. A rule that holds on no simulated data set at any shape with its
comparisons true cannot fire at this design: the budget is descriptive.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable, Iterable

import numpy as np
from pydantic import ConfigDict
from pydantic.dataclasses import dataclass as pydantic_dataclass
from scipy import stats as scipy_stats
from scipy.optimize import brentq

from harness.statistics.distribution_free import order_statistic_ranks, signed_rank_ranks
from harness.statistics.rank_interval import design_can_reach, score_interval
from harness.statistics.sequential import Spending, look_confidences
from harness.spec.rule_logic import evaluate, leaves, rejects_a_hypothesis
from harness.spec.statistic_families import family_of, statistic_range
from harness.spec.rules import (
    COMPARATORS, FALSE_VERDICT_AIM, TASK_POI, Comparison, Rule, oriented, parse_rule,
)

SIMULATIONS = 20_000
"""Simulated data sets per comparison and shape: a rate near the 5% aim has a Monte Carlo s.e. of 0.15%."""
FAILING_SHARE, FAILING_AT = 0.2, -6.0
CEILING = 0.5


def _failing(rng: np.random.Generator, size: tuple[int, ...]) -> np.ndarray:
    fails = rng.random(size) < FAILING_SHARE
    return rng.standard_normal(size) + np.where(fails, FAILING_AT, 0.0)


SHAPE_DRAWS: dict[str, Callable[[np.random.Generator, tuple[int, ...]], np.ndarray]] = {
    "normal": lambda rng, size: rng.standard_normal(size),
    "lognormal": lambda rng, size: np.exp(rng.standard_normal(size)),
    "ceiling-tied": lambda rng, size: rng.standard_normal(size),  # clipped after any shift (Shape.draw)
    "heavy-tailed": lambda rng, size: rng.standard_t(3, size),
    "failing-seeds": _failing,
}


def _failing_cdf(x: float) -> float:
    return (1 - FAILING_SHARE) * scipy_stats.norm.cdf(x) + FAILING_SHARE * scipy_stats.norm.cdf(x - FAILING_AT)


SHAPE_MEAN = {"normal": 0.0, "lognormal": math.exp(0.5), "heavy-tailed": 0.0,
              "ceiling-tied": CEILING * scipy_stats.norm.sf(CEILING) - scipy_stats.norm.pdf(CEILING),
              "failing-seeds": FAILING_SHARE * FAILING_AT}
SHAPE_MEDIAN = {"normal": 0.0, "lognormal": 1.0, "heavy-tailed": 0.0, "ceiling-tied": 0.0,
                "failing-seeds": brentq(lambda x: _failing_cdf(x) - 0.5, -10, 10)}


@dataclass(frozen=True)
class Shape:
    name: str
    mirrored: bool = False

    @property
    def label(self) -> str:
        return f"{self.name} (mirrored)" if self.mirrored else self.name

    def draw(self, rng: np.random.Generator, size: tuple[int, ...], shift: float = 0.0) -> np.ndarray:
        """Draws moved by `shift`; a tied shape is clipped after the move, so that two arms still tie at the
        ceiling (the floor, mirrored) however far apart they are."""
        values = SHAPE_DRAWS[self.name](rng, size) + (-shift if self.mirrored else shift)
        if self.name == "ceiling-tied":
            values = np.minimum(values, CEILING)
        return -values if self.mirrored else values

    def centre(self, of: str) -> float:
        value = (SHAPE_MEAN if of == "mean" else SHAPE_MEDIAN)[self.name]
        return -value if self.mirrored else value


SHAPES: tuple[Shape, ...] = tuple(Shape(name, mirrored) for name in SHAPE_DRAWS for mirrored in (False, True))
"""Every shape as drawn and negated, the symmetric ones too: the negated draws are the same numbers, so a rule and
its mirror image meet exactly the same data sets, and the gate cannot tell them apart."""


@dataclass(frozen=True)
class Design:
    """What a rule's false-verdict rate depends on: seeds per arm, tasks pooled by P(improvement), the
    confidence of the intervals it reads (with the declared ranges of its statistics,
    harness/spec/statistic_families.py)
    and, for seeds in stages, the seeds at each look and the spending function that sets each look's confidence."""

    seeds: int
    tasks: int
    confidence: float
    stages: tuple[int, ...] | None = None
    spending: Spending = "obrien-fleming"

    def looks(self) -> tuple[tuple[int, float], ...]:
        """(seeds per arm, confidence) at each look: one look at `seeds` without stages."""
        if not self.stages:
            return ((self.seeds, self.confidence),)
        return tuple(zip(self.stages, look_confidences(self.confidence, self.stages, self.spending)))


@pydantic_dataclass(frozen=True, config=ConfigDict(extra="forbid", allow_inf_nan=False))
class DesignRate:
    """A rule's design false-verdict rate, as stats.json stores it (`design_rates`) and the gate reads it."""

    rate: float
    """The worst shape's rate at the rule's least favourable truth."""
    mc_error: float
    """Its Monte Carlo standard error."""
    worst_shape: str
    shapes: int
    simulations: int
    can_fire: bool
    """False where no data set at this design makes the rule hold (the budget cannot decide by it)."""
    decides: bool
    """can_fire, and within the 5% aim by two Monte Carlo standard errors (one lucky batch of draws never decides)."""
    text: str
    """As the report prints it, e.g. '3.1% ± 0.2 (design, worst of 5 shapes: lognormal)'."""


def _design_rate_of(rate: float, mc_error: float, worst_shape: str, shapes: int, simulations: int,
                    can_fire: bool) -> DesignRate:
    return DesignRate(rate=rate, mc_error=mc_error, worst_shape=worst_shape, shapes=shapes, simulations=simulations,
                      can_fire=can_fire, decides=can_fire and rate + 2 * mc_error <= FALSE_VERDICT_AIM,
                      text=f"{100 * rate:.1f}% ± {100 * mc_error:.2g} (design, worst of {shapes} shapes: "
                           f"{worst_shape})")


# -- one statistic's bounds on simulated data sets -----------------------------------------------------------

def simulation_of(statistic: str) -> str:
    """The simulation model of a statistic (`<family>.….<field>`): its family's (StatisticFamily.simulation)."""
    return family_of(statistic).simulation


def t_bounds(values: np.ndarray, confidence: float) -> dict[str, np.ndarray]:
    """The Student-t interval of each row of (draws, n) values, as harness/statistics/intervals.py's t_interval
    computes it."""
    n = values.shape[1]
    mean = values.mean(axis=1)
    half = scipy_stats.t.ppf(0.5 + confidence / 2, n - 1) * values.std(axis=1, ddof=1) / math.sqrt(n)
    return {"point": mean, "ci_low": mean - half, "ci_high": mean + half}


def _median_bounds(values: np.ndarray, confidence: float) -> dict[str, np.ndarray]:
    ordered = np.sort(values, axis=1)
    n = values.shape[1]
    ranks = order_statistic_ranks(n, confidence)
    nan = np.full(values.shape[0], np.nan)  # no interval at this confidence: the bound is missing
    low, high = (ordered[:, ranks[0]], ordered[:, ranks[1]]) if ranks else (nan, nan)
    # The aggregation writes no point either where the interval is missing (statistic_values.medians).
    return {"point": np.median(values, axis=1) if ranks else nan, "ci_low": low, "ci_high": high}


def _signed_rank_bounds(values: np.ndarray, confidence: float) -> dict[str, np.ndarray]:
    n = values.shape[1]
    i, j = np.triu_indices(n)
    walsh = np.sort((values[:, i] + values[:, j]) / 2, axis=1)  # (draws, n (n + 1) / 2) Walsh averages
    ranks = signed_rank_ranks(n, confidence)
    nan = np.full(values.shape[0], np.nan)
    low, high = (walsh[:, ranks[0]], walsh[:, ranks[1]]) if ranks else (nan, nan)
    return {"point": np.median(walsh, axis=1) if ranks else nan, "ci_low": low, "ci_high": high}


@lru_cache(maxsize=256)
def _poi_shift(shape: Shape, boundary: float) -> float:
    """The shift d of y (drawn at shift d) at which P(x > y) + P(x = y) / 2 = boundary (a large fixed sample)."""
    rng = np.random.default_rng(zlib.crc32(f"poi-shift/{shape.label}".encode()))
    x = shape.draw(rng, (200_000,))
    state = rng.bit_generator.state

    def theta(d: float) -> float:
        rng.bit_generator.state = state  # the same y noise at every d: theta is then monotone in d
        y = shape.draw(rng, (200_000,), d)
        return float(np.mean(x > y) + 0.5 * np.mean(x == y)) - boundary

    low, high = -50.0, 50.0
    for _ in range(80):  # theta falls as d rises; ties make it a step function, so bisect rather than root-find
        middle = (low + high) / 2
        low, high = (middle, high) if theta(middle) > 0 else (low, middle)
    return (low + high) / 2


def _poi_bounds(x: np.ndarray, y: np.ndarray, tasks: int, confidence: float) -> dict[str, np.ndarray]:
    """P(improvement) with the score interval on (draws, n, 1, tasks) and (draws, 1, n, tasks) arms."""
    n = x.shape[1]
    theta = ((x > y).mean(axis=(1, 2)) + 0.5 * (x == y).mean(axis=(1, 2))).mean(axis=1)  # (draws,)
    sizes = tuple((n, n) for _ in range(tasks))
    reachable = design_can_reach(sizes, confidence)
    values, inverse = np.unique(np.round(theta, 12), return_inverse=True)
    low, high = np.empty(values.size), np.empty(values.size)
    for k, value in enumerate(values):
        low[k], high[k] = score_interval(float(value), sizes, confidence)
        if not reachable:  # as probability_of_improvement_interval widens it
            low[k], high[k] = min(low[k], 0.5), max(high[k], 0.5)
    return {"point": theta, "ci_low": low[inverse], "ci_high": high[inverse]}


def _bounds(family: str, values: np.ndarray, confidence: float) -> dict[str, np.ndarray]:
    """One look's point and bounds of a mean-type family on (draws, n) per-seed values."""
    if family == "median":
        return _median_bounds(values, confidence)
    if family == "signed_rank":
        return _signed_rank_bounds(values, confidence)
    if values.shape[1] < 2:
        nan = np.full(values.shape[0], np.nan)
        return {"point": values[:, 0], "ci_low": nan, "ci_high": nan}
    return t_bounds(values, confidence)


def statistic_bounds(statistic: str, shape: Shape, boundary: float, design: Design, rng: np.random.Generator,
                     simulations: int = SIMULATIONS) -> dict[str, np.ndarray]:
    """The statistic's point and bounds, (looks, simulations) each, on data sets drawn under `shape` with its
    truth (the family's estimand) at `boundary`: every look reads the first seeds of the same draws, at its own
    confidence (one look without stages)."""
    family, n = simulation_of(statistic), design.seeds
    looks = design.looks()
    if family == "poi":
        tasks = 1 if statistic.startswith(TASK_POI) else design.tasks  # one task's P, or the pooled one
        x = shape.draw(rng, (simulations, n, 1, tasks))
        y = shape.draw(rng, (simulations, 1, n, tasks), _poi_shift(shape, boundary))
        per_look = [_poi_bounds(x[:, :k], y[:, :, :k], tasks, c) for k, c in looks]
    else:
        if family in ("paired_t", "signed_rank"):
            values = boundary + shape.draw(rng, (simulations, n)) - shape.draw(rng, (simulations, n))
        else:
            values = shape.draw(rng, (simulations, n)) - shape.centre("median" if family == "median" else "mean") \
                + boundary
        kind = "t" if family in ("paired_t", "t", "mean") else family
        per_look = [_bounds(kind, values[:, :k], c) for k, c in looks]
    return {field: np.stack([b[field] for b in per_look]) for field in ("point", "ci_low", "ci_high")}


# -- one comparison, then the rule ---------------------------------------------------------------------------

def _fires(bound: np.ndarray, comparator: str, boundary: float | np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        return np.asarray(COMPARATORS[comparator](bound, boundary)) & ~np.isnan(bound)


STRICT = {"<=": "<", ">=": ">", "<": "<", ">": ">"}


def _at_range_edge(statistic: str, comparator: str, boundary: float, design: Design) -> bool:
    """`point > low` (or `< high`) with the boundary at the end of the statistic's range: the truth there is a
    point mass, so no data set shows the comparison."""
    value_range = statistic_range(statistic)
    return ((comparator in (">", ">=") and boundary <= value_range.low) or
            (comparator in ("<", "<=") and boundary >= value_range.high))


def comparison_fires(comparison: Comparison, shape: Shape, design: Design, seed: int,
                     simulations: int = SIMULATIONS) -> np.ndarray:
    """Whether the comparison holds, (looks, simulations), on data sets simulated with its truth on the boundary
    (two statistics compared: at equal truths, drawn independently). Evaluated strictly: `ci_high <= 0` rejects
    "above 0", whose least favourable truths lie just above 0, where `<=` and `<` fire alike."""
    rng = np.random.default_rng(seed)
    found = oriented(comparison)
    if found is None:
        sides = [statistic_bounds(str(side), shape, 0.0, design, rng, simulations)[str(side).rpartition(".")[2]]
                 for side in (comparison.left, comparison.right)]
        return np.asarray(_fires(sides[0], STRICT[comparison.comparator], sides[1]) & ~np.isnan(sides[1]))
    statistic, comparator, boundary = found
    if _at_range_edge(statistic, comparator, boundary, design):
        return np.zeros((len(design.looks()), simulations), dtype=bool)
    bounds = statistic_bounds(statistic, shape, boundary, design, rng, simulations)
    return _fires(bounds[statistic.rpartition(".")[2]], STRICT[comparator], boundary)


def _holds_at_some_look(rule: Rule, outcomes: list[np.ndarray]) -> np.ndarray:
    """(simulations,): whether the rule holds at any look, given each comparison's (looks, simulations)."""
    return np.asarray(np.asarray(evaluate(rule, outcomes, np.logical_and, np.logical_or)).any(axis=0))


def _rate_under(rule: Rule, fires: list[np.ndarray | None]) -> float:
    """The largest share of data sets on which the rule holds at some look, over the truths it rejects (each
    comparison true, or false on its boundary; comparisons that reject nothing held true)."""
    from harness.spec.rule_logic import falsifying_truths

    count = len(fires)
    free = [i for i, f in enumerate(fires) if f is not None]
    always = np.ones(next(f.shape for f in fires if f is not None), dtype=bool)
    worst = 0.0
    for truth in falsifying_truths(rule, free):
        outcomes: list[np.ndarray] = []
        for i in range(count):
            found = fires[i]
            outcomes.append(found if found is not None and not truth[i] else always)
        worst = max(worst, float(_holds_at_some_look(rule, outcomes).mean()))
    return worst


def _interval_absent(statistic: str, design: Design) -> bool:
    """A field of an exact interval that needs more seeds than every look has (a 98.3% median interval at 3
    seeds): the aggregation writes none of its fields there, so no comparison with it holds, of a number or of
    another statistic."""
    ranks = {"median": order_statistic_ranks, "signed_rank": signed_rank_ranks}.get(simulation_of(statistic))
    return ranks is not None and all(not ranks(seeds, confidence) for seeds, confidence in design.looks())


def _can_fire(rule: Rule, design: Design, seed: int) -> bool:
    """Whether the rule can hold at this design when its comparisons are true by a wide margin: each bound's
    truth moved far past its boundary (10 shape units) under the normal shape. A rule that never holds even then
    (an order-statistic interval that needs more seeds, a rank interval that cannot exclude 0.5) cannot decide."""
    outcomes = []
    rng = np.random.default_rng(seed)
    looks = len(design.looks())
    for leaf in leaves(rule):
        if any(isinstance(side, str) and _interval_absent(side, design) for side in (leaf.left, leaf.right)):
            outcomes.append(np.zeros((looks, 1000), dtype=bool))  # a missing bound never shows a comparison
            continue
        found = oriented(leaf)
        if found is None or not rejects_a_hypothesis(leaf):
            outcomes.append(np.ones((looks, 1000), dtype=bool))
            continue
        statistic, comparator, boundary = found
        family = simulation_of(statistic)
        far = (0.999 if comparator in (">", ">=") else 0.001) if family == "poi" else \
            boundary + (10.0 if comparator in (">", ">=") else -10.0)
        bounds = statistic_bounds(statistic, Shape("normal"), far, design, rng, 1000)
        outcomes.append(_fires(bounds[statistic.rpartition(".")[2]], STRICT[comparator], boundary))
    return bool(_holds_at_some_look(rule, outcomes).mean() > 0.5)


REFINE = 10
"""Where the first estimate lies within three standard errors of the aim, it is redone with this many times the
draws, so that the gate rarely turns on Monte Carlo noise."""


def design_rate(text: str, design: Design, simulations: int = SIMULATIONS,
                shapes: Iterable[Shape] = SHAPES) -> DesignRate:
    """The rule's design false-verdict rate (see the module docstring), seeded from the rule's text and the
    design, so the same rule at the same design gives the same number everywhere."""
    found = _design_rate(" ".join(text.split()), design, simulations, tuple(shapes))
    if abs(found.rate - FALSE_VERDICT_AIM) < 3 * found.mc_error:
        found = _design_rate(" ".join(text.split()), design, simulations * REFINE, tuple(shapes))
    return found


@lru_cache(maxsize=512)
def _design_rate(text: str, design: Design, simulations: int, shapes: tuple[Shape, ...]) -> DesignRate:
    rule = parse_rule(text)
    parts = leaves(rule)
    worst, worst_shape = -1.0, ""
    for shape in shapes:
        fires: list[np.ndarray | None] = []
        for i, leaf in enumerate(parts):
            if not rejects_a_hypothesis(leaf):
                fires.append(None)
                continue
            # Seeded by the shape (not its orientation), the comparison's place and the design, never the rule's
            # text: a rule and its mirror image (numbers negated, bounds and comparators swapped) then meet the
            # same draws negated, so their rates are equal exactly.
            seed = zlib.crc32(f"{shape.name}/{i}/{design!r}".encode())
            fires.append(comparison_fires(leaf, shape, design, seed, simulations))
        rate = _rate_under(rule, fires) if any(f is not None for f in fires) else 1.0
        if rate > worst:
            worst, worst_shape = rate, shape.label
    mc_error = math.sqrt(max(worst * (1 - worst), 1 / simulations) / simulations)
    return _design_rate_of(rate=worst, mc_error=mc_error, worst_shape=worst_shape, shapes=len({s.name for s in shapes}),
                      simulations=simulations, can_fire=_can_fire(rule, design, zlib.crc32(repr(design).encode())))
