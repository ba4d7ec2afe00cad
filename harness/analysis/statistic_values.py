"""The values of every statistic family harness/spec/statistic_families.py declares, from a claim's runs: each
function takes the FamilyInputs of one aggregation and yields the family's Values."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

import numpy as np

from harness.analysis.error_rates import Source
from harness.spec.claims import Claim
from harness.spec.rules import AREA_POI, AREA_SCALAR, MEDIAN_EXACT, PAIRED_BY_SEED, PAIRED_SIGNED_RANK, T_MEAN, TASK_POI
from harness.spec.run_files import RunRecord
from harness.spec.statistic_families import reports_area
from harness.spec.tasks import task_slug
from harness.statistics.distribution_free import median_interval, signed_rank_interval
from harness.statistics.intervals import (
    Interval, aggregate_intervals, group_mean_intervals, iqm_difference, t_interval,
)
from harness.statistics.rank_interval import probability_of_improvement_interval

Runs = dict[tuple[str, str], list[RunRecord]]


@dataclass(frozen=True)
class FamilyInputs:
    """What one aggregation's families read: the runs, and the scores as every family sees them."""

    claim: Claim
    runs: Runs
    conditions: list[str]
    """The compared conditions at this budget."""
    tasks: list[str]
    pairs: list[tuple[str, str]]
    """Every compared pair whose arms are both compared here, verdict.compare's first."""
    scores: dict[str, np.ndarray]
    """condition -> (seeds, tasks) final scores, normalized where the claim normalizes."""
    better: dict[str, np.ndarray]
    """`scores` turned so that higher is better (negated on an error metric)."""
    reps: int
    label: str
    """`<claim>/<budget>`: each bootstrap's seed is derived from its label."""
    confidence: float
    """Of the intervals rules read (at a look of a staged budget, the look's)."""

    @property
    def primary(self) -> tuple[str, str] | None:
        compare = self.claim.verdict.compare
        return (compare.x, compare.y) if compare and (compare.x, compare.y) in self.pairs else None


@dataclass(frozen=True)
class Value:
    prefix: str
    """The statistic's name before `.<field>`."""
    interval: Interval
    source: Source | None = None
    """How the diagnostic error rates resample it (None: they do not)."""
    view: tuple[str, ...] = ()
    """Where stats.json's structured sections hold it too (e.g. ("scalars", name, condition, task)); () nowhere."""


def _by_seed(records: list[RunRecord], name: str) -> dict[int, float]:
    return {r.summary.seed: float(r.summary.scalars[name]) for r in records}


def aggregates(inputs: FamilyInputs) -> Iterator[Value]:
    normalized = inputs.claim.metric.normalize is not None
    for c in inputs.conditions:
        named = aggregate_intervals(inputs.scores[c], inputs.reps, f"{inputs.label}/aggregates/{c}",
                                    optimality_gap=normalized)
        for name, interval in named.items():
            yield Value(f"{name}.{c}", interval, view=("aggregates", c, name))


def task_poi(inputs: FamilyInputs) -> Iterator[Value]:
    """Task by task, for claims the paper states per task."""
    for x, y in inputs.pairs:
        for i, task in enumerate(inputs.tasks):
            one = probability_of_improvement_interval(inputs.better[x][:, [i]], inputs.better[y][:, [i]],
                                                      inputs.confidence)
            yield Value(f"{TASK_POI}.{x}.{y}.{task_slug(task)}", one)


def pairwise(inputs: FamilyInputs) -> Iterator[Value]:
    """P(x > y) over tasks and the IQM difference, of every pair; the primary pair's also unqualified."""
    better = inputs.better
    for x, y in inputs.pairs:
        source = Source("poi", better[x], better[y], confidence=inputs.confidence)
        poi = probability_of_improvement_interval(better[x], better[y], inputs.confidence)
        diff = iqm_difference(better[x], better[y], inputs.reps, f"{inputs.label}/iqm_difference/{x}/{y}")
        yield Value(f"probability_of_improvement.{x}.{y}", poi, source)
        yield Value(f"iqm_difference.{x}.{y}", diff)
        if (x, y) == inputs.primary:
            yield Value("probability_of_improvement", poi, source)
            yield Value("iqm_difference", diff)


def area_poi(inputs: FamilyInputs) -> Iterator[Value]:
    """P(x > y) on each run's mean return over all its evaluations (rank-based per task, so no normalization is
    needed), where both arms report it on every task."""
    claim, runs = inputs.claim, inputs.runs
    sign = 1.0 if claim.metric.higher_is_better else -1.0
    for x, y in inputs.pairs:
        by_task = {task_slug(t): {c: claim.scalars_of(c, t) for c in (x, y)} for t in inputs.tasks}
        if not reports_area(by_task, x, y):
            continue
        area = {c: sign * np.array([[r.summary.scalars[AREA_SCALAR]
                                     for r in sorted(runs[(c, t)], key=lambda r: r.summary.seed)]
                                    for t in inputs.tasks], dtype=float).T for c in (x, y)}
        interval = probability_of_improvement_interval(area[x], area[y], inputs.confidence)
        yield Value(f"{AREA_POI}.{x}.{y}", interval, Source("poi", area[x], area[y], confidence=inputs.confidence))


def scalar_means(inputs: FamilyInputs) -> Iterator[Value]:
    """Mean over seeds, with a 95% bootstrap CI, of every per-run scalar, per condition and task."""
    for t in inputs.tasks:
        for c in inputs.conditions:
            for name in inputs.claim.scalars_of(c, t):
                values = np.array([[r.summary.scalars[name]] for r in sorted(inputs.runs[(c, t)],
                                                                              key=lambda r: r.summary.seed)])
                point, low, high = group_mean_intervals(values, inputs.reps, f"{inputs.label}/scalar/{name}/{c}/{t}")
                interval = Interval(float(point[0]), float(low[0]), float(high[0]))
                yield Value(f"{name}.{c}.{task_slug(t)}", interval, Source("bootstrap", values[:, 0]),
                            view=("scalars", name, c, task_slug(t)))


def _reported_values(inputs: FamilyInputs) -> Iterator[tuple[str, str, str, list[float]]]:
    """(condition, task, scalar, values by seed) of every scalar every run of the compared conditions and the data
    condition reports (a data run made before its algorithm reported a scalar lacks it: a rule reading it then sees
    it missing)."""
    data = inputs.claim.experiment.data_condition
    for t in inputs.tasks:
        for c in inputs.conditions + ([data] if data else []):
            for name in inputs.claim.scalars_of(c, t):
                if all(name in r.summary.scalars for r in inputs.runs[(c, t)]):
                    yield c, t, name, list(_by_seed(inputs.runs[(c, t)], name).values())


def t_means(inputs: FamilyInputs) -> Iterator[Value]:
    """`mean_t.<scalar>.<c>.<task>`: a scalar's mean over seeds with a Student-t interval; none below 2 seeds."""
    for c, t, name, values in _reported_values(inputs):
        interval = t_interval(values, inputs.confidence)
        if interval is not None:
            yield Value(f"{T_MEAN}.{name}.{c}.{task_slug(t)}", interval,
                        Source("t", np.array(values), confidence=inputs.confidence))


def medians(inputs: FamilyInputs) -> Iterator[Value]:
    """`median_exact.<scalar>.<c>.<task>`: the median with the exact order-statistic interval; none where too few
    seeds reach the confidence."""
    for c, t, name, values in _reported_values(inputs):
        median = median_interval(values, inputs.confidence)
        if median is not None:
            yield Value(f"{MEDIAN_EXACT}.{name}.{c}.{task_slug(t)}", median)


def paired(inputs: FamilyInputs) -> Iterator[Value]:
    """Per pair, task and scalar both arms report: the mean over seeds of x - y, of log(x / y) (both arms
    positive) and of (x - y) / |y| at the same seed, with Student-t intervals (paired t), and the differences'
    Hodges-Lehmann centre with its exact interval. Seeds of one task share the environment, data and initial
    model across arms, so the per-seed difference removes what the seed alone decides; and with no effect the two
    arms of a seed are exchangeable, so x - y and log(x / y) are symmetric about their truth however skewed each
    arm is, where the t interval holds its coverage (simulated in tests/test_t_intervals.py). (x - y) / |y| is
    not symmetric, so it stays descriptive. Nothing is written for fewer than two seeds (no interval exists)."""
    claim, runs, confidence = inputs.claim, inputs.runs, inputs.confidence
    for t in inputs.tasks:
        slug = task_slug(t)
        for x, y in inputs.pairs:
            for name in sorted(set(claim.scalars_of(x, t)) & set(claim.scalars_of(y, t))):
                xs, ys = _by_seed(runs[(x, t)], name), _by_seed(runs[(y, t)], name)
                seeds = sorted(set(xs) & set(ys))
                absolute, log_ratio, relative = PAIRED_BY_SEED
                families = [(absolute, [xs[k] - ys[k] for k in seeds])]
                if all(xs[k] > 0 and ys[k] > 0 for k in seeds):
                    families.append((log_ratio, [float(np.log(xs[k] / ys[k])) for k in seeds]))
                if all(ys[k] != 0 for k in seeds):
                    families.append((relative, [(xs[k] - ys[k]) / abs(ys[k]) for k in seeds]))
                centre = signed_rank_interval(families[0][1], confidence)
                if centre is not None:
                    yield Value(f"{PAIRED_SIGNED_RANK}.{name}.{x}.{y}.{slug}", centre)
                for family, values in families:
                    interval = t_interval(values, confidence)
                    if interval is not None:
                        yield Value(f"{family}.{name}.{x}.{y}.{slug}", interval,
                                    Source("t", np.array(values), confidence=confidence),
                                    view=("paired", family, name, f"{x}.{y}", slug))
