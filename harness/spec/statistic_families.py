"""The families of statistics a claim's stats.json holds: one table that yields both the names a rule may read
(`statistic_vocabulary`, checked when a claim is loaded) and their values (each family's `compute` entry point,
run by the aggregation, harness/analysis/aggregate.py).

A statistic is named `<family prefix>.<field>`, the field one of point / ci_low / ci_high. A family's `names`
gives its prefixes for a claim's scope (its compared conditions, pairs, tasks and per-run scalars); its `compute`
(`module:function`, imported only to aggregate: the spec stays free of numpy) yields a `Value` per statistic
(harness/analysis/statistic_values.py): its interval, how the diagnostic error rates resample it, and where
stats.json's nested sections hold it too. Each family also says its range, its design-rate model and whether a
rule may read its bounds. The entry point is called only from the aggregation, a higher layer.
A value may be missing where its interval does not exist (too few seeds), never the other way round: every name
computed is in the vocabulary (tests/test_statistic_families.py).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Callable, Iterable, Literal, Mapping, cast

from harness.spec.rules import (
    AREA_POI, AREA_SCALAR, INTERVAL_FIELDS, MEDIAN_EXACT, PAIRED_BY_SEED, PAIRED_SIGNED_RANK, T_MEAN, TASK_POI, Rule,
    rule_statistics,
)
from harness.spec.statistic_ranges import UNBOUNDED, UNIT, Range, scalar_range


@dataclass(frozen=True, kw_only=True)
class StatisticScope:
    """What a claim's statistics are indexed by, at one budget (or at any)."""

    conditions: tuple[str, ...]
    """The compared conditions (the data condition excluded)."""
    primary: tuple[str, str] | None = None
    """verdict.compare, when both arms are compared: its pair's statistics also go unqualified."""
    pairs: tuple[tuple[str, str], ...] = ()
    """Every compared pair, the primary's included."""
    normalized: bool = False
    scalars: Mapping[str, Mapping[str, Iterable[str]]] = field(default_factory=dict)
    """task slug -> condition -> the per-run scalars its runs report."""
    data_condition: str | None = None
    data_scalars: Mapping[str, Iterable[str]] = field(default_factory=dict)
    """task slug -> the data condition's per-run scalars."""

    def reported(self, task: str, condition: str) -> set[str]:
        return set(self.scalars.get(task, {}).get(condition, ()))


def reports_area(scalars: Mapping[str, Mapping[str, Iterable[str]]], x: str, y: str) -> bool:
    """Whether both arms report AREA_SCALAR on every task (`scalars`: task slug -> condition -> scalars)."""
    return bool(scalars) and all(AREA_SCALAR in by_condition.get(c, ()) for by_condition in scalars.values()
                                 for c in (x, y))


Scaling = Literal["unit", "unbounded", "scalar", "scalar_difference"]
Simulation = Literal["poi", "t", "paired_t", "median", "signed_rank", "mean"]


@dataclass(frozen=True, kw_only=True)
class StatisticFamily:
    name: str
    """The first component of its statistics' names (the scalar's own name for SCALAR_MEANS)."""
    pattern: str
    """How its statistics are named (before `.<field>`), for the docs and error messages."""
    description: str
    names: Callable[[StatisticScope], set[str]]
    compute: str
    """`module:function`: (FamilyInputs) -> iterable of Values (harness/analysis/statistic_values.py)."""
    scaling: Scaling = "unbounded"
    """Its range (statistic_range below; a scalar's own range is harness/spec/statistic_ranges.py's): [0, 1];
    unbounded; its scalar's range (a mean or median of it); or the range of a difference of two of its scalar's
    values."""
    simulation: Simulation = "mean"
    """How the design's false-verdict rate simulates its interval (harness/analysis/design_rates.py): a score
    interval on P(improvement), a Student-t or paired-t interval, the exact median or signed-rank interval, or
    (any other) a point estimate of a mean."""
    calibrated: bool = False
    """Whether a rule may read its interval bounds for a verdict: its coverage at 3-10 seeds is simulated in the
    suite (tests/test_rank_interval.py, tests/test_t_intervals.py, tests/test_distribution_free.py)."""

    def load_compute(self) -> Callable:
        module, function = self.compute.split(":")
        return getattr(importlib.import_module(module), function)


_COMPUTE = "harness.analysis.statistic_values"


def _aggregate(name: str) -> Callable[[StatisticScope], set[str]]:
    def names(scope: StatisticScope) -> set[str]:
        shown = name != "optimality_gap" or scope.normalized  # the gap to 1 exists on normalized scores only
        return {f"{name}.{c}" for c in scope.conditions} if shown else set()
    return names


def _task_poi(scope: StatisticScope) -> set[str]:
    return {f"{TASK_POI}.{x}.{y}.{task}" for task in scope.scalars for x, y in scope.pairs}


def _pairwise(name: str) -> Callable[[StatisticScope], set[str]]:
    def names(scope: StatisticScope) -> set[str]:
        return {f"{name}.{x}.{y}" for x, y in scope.pairs} | ({name} if scope.primary else set())
    return names


def _area(scope: StatisticScope) -> set[str]:
    return {f"{AREA_POI}.{x}.{y}" for x, y in scope.pairs if reports_area(scope.scalars, x, y)}


def _per_condition_scalars(prefix: str, with_data: bool) -> Callable[[StatisticScope], set[str]]:
    def names(scope: StatisticScope) -> set[str]:
        found = {f"{prefix}{s}.{c}.{task}" for task in scope.scalars for c in scope.conditions
                 for s in scope.reported(task, c)}
        if with_data and scope.data_condition is not None:
            found |= {f"{prefix}{s}.{scope.data_condition}.{task}" for task, reported in scope.data_scalars.items()
                      for s in reported}
        return found
    return names


def _paired(family: str) -> Callable[[StatisticScope], set[str]]:
    def names(scope: StatisticScope) -> set[str]:
        return {f"{family}.{s}.{x}.{y}.{task}" for task in scope.scalars for x, y in scope.pairs
                for s in scope.reported(task, x) & scope.reported(task, y)}
    return names


_AGGREGATE_TEXT = {
    "iqm": "the interquartile mean", "mean": "the mean", "median": "the median",
    "optimality_gap": "the optimality gap to 1 (normalized scores only)"}
_PAIRED_TEXT = (
    "The per-seed difference x - y of a scalar both arms report, paired t interval.",
    "The per-seed log(x / y) (both arms positive), paired t interval.",
    "The per-seed (x - y) / |y|, t interval (descriptive: not symmetric).",
    "The Hodges-Lehmann centre of the per-seed x - y, exact Wilcoxon interval; absent below 6 seeds.")

SCALAR_MEANS = StatisticFamily(
    name="<scalar>", pattern="<scalar>.<condition>.<task>", names=_per_condition_scalars("", with_data=False),
    compute=f"{_COMPUTE}:scalar_means", scaling="scalar",
    description="A per-run scalar's mean over seeds, percentile-bootstrap CI (its name begins with the scalar's).")

FAMILIES: tuple[StatisticFamily, ...] = (
    *(StatisticFamily(
        name=name, pattern=f"{name}.<condition>", names=_aggregate(name), compute=f"{_COMPUTE}:aggregates",
        description=f"rliable's {text} of the final scores over runs and tasks, percentile-bootstrap CI.")
      for name, text in _AGGREGATE_TEXT.items()),
    StatisticFamily(
        name="probability_of_improvement", pattern="probability_of_improvement[.<x>.<y>]",
        names=_pairwise("probability_of_improvement"), compute=f"{_COMPUTE}:pairwise", scaling="unit",
        simulation="poi", calibrated=True,
        description="P(x > y) pooled over tasks, score interval; verdict.compare's pair also unqualified."),
    StatisticFamily(
        name="iqm_difference", pattern="iqm_difference[.<x>.<y>]", names=_pairwise("iqm_difference"),
        compute=f"{_COMPUTE}:pairwise",
        description="The IQM difference x - y, percentile bootstrap; verdict.compare's pair also unqualified."),
    StatisticFamily(
        name=TASK_POI, pattern=f"{TASK_POI}.<x>.<y>.<task>", names=_task_poi, compute=f"{_COMPUTE}:task_poi",
        scaling="unit", simulation="poi", calibrated=True,
        description="P(x > y) on one task, with the pooled probability of improvement's score interval."),
    StatisticFamily(
        name=AREA_POI, pattern=f"{AREA_POI}.<x>.<y>", names=_area, compute=f"{_COMPUTE}:area_poi",
        scaling="unit", simulation="poi", calibrated=True,
        description=f"P(x > y) on each run's {AREA_SCALAR}, where both arms report it on every task."),
    SCALAR_MEANS,
    StatisticFamily(
        name=T_MEAN, pattern=f"{T_MEAN}.<scalar>.<condition>.<task>",
        names=_per_condition_scalars(f"{T_MEAN}.", with_data=True), compute=f"{_COMPUTE}:t_means",
        scaling="scalar", simulation="t", calibrated=True,
        description="A per-run scalar's mean over seeds, Student-t interval (the data condition's too)."),
    StatisticFamily(
        name=MEDIAN_EXACT, pattern=f"{MEDIAN_EXACT}.<scalar>.<condition>.<task>",
        names=_per_condition_scalars(f"{MEDIAN_EXACT}.", with_data=True), compute=f"{_COMPUTE}:medians",
        scaling="scalar", simulation="median", calibrated=True,
        description="A per-run scalar's median over seeds, exact order-statistic interval (the data "
                    "condition's too); absent where the seeds cannot reach the confidence."),
    *(StatisticFamily(
        name=family, pattern=f"{family}.<scalar>.<x>.<y>.<task>", names=_paired(family),
        compute=f"{_COMPUTE}:paired", description=text, scaling=scaling, simulation=simulation,
        calibrated=simulation != "mean")
      for family, text, scaling, simulation in zip(
          (*PAIRED_BY_SEED, PAIRED_SIGNED_RANK), _PAIRED_TEXT,
          cast(tuple[Scaling, ...], ("scalar_difference", "unbounded", "unbounded", "scalar_difference")),
          cast(tuple[Simulation, ...], ("paired_t", "paired_t", "mean", "signed_rank")))),
)
"""Every family, in the order the aggregation computes them (families sharing a computation run it once)."""

_BY_NAME = {family.name: family for family in FAMILIES}
CALIBRATED_FAMILIES = tuple(family.name for family in FAMILIES if family.calibrated)
"""The families whose interval bounds a rule may read for a verdict (the rest are descriptive: rliable's
percentile bootstrap covers ~77% at n = 3 even on normal scores, and the mean relative difference's t interval
~72% on skewed ones). Whether a rule reading them may print a verdict is decided by its false-verdict rate at the
claim's design (harness/analysis/design_rates.py), computed before anything runs."""


def family_of(statistic: str) -> StatisticFamily:
    """The family a statistic's name (`<family>.….<field>`) belongs to: a run scalar's bootstrap mean where its
    first component names no family."""
    return _BY_NAME.get(statistic.split(".")[0], SCALAR_MEANS)


def statistic_range(statistic: str) -> Range:
    """The range of `<family>.….<field>` (any of point, ci_low, ci_high: the bounds lie in the range too)."""
    parts = statistic.split(".")
    family = family_of(statistic)
    if family.scaling == "unit":
        return UNIT
    if family.scaling == "unbounded" or len(parts) < 3:
        return UNBOUNDED
    scalar = scalar_range(parts[0] if family is SCALAR_MEANS else parts[1])
    if family.scaling == "scalar_difference":
        return Range(scalar.low - scalar.high, scalar.high - scalar.low)
    return scalar


def family_prefixes(scope: StatisticScope) -> set[str]:
    return set().union(*(family.names(scope) for family in FAMILIES))


def statistic_vocabulary(conditions: Iterable[str], primary: tuple[str, str] | None,
                         pairs: Iterable[tuple[str, str]] = (), normalized: bool = False,
                         scalars: Mapping[str, Mapping[str, Iterable[str]]] | None = None,
                         data_condition: str | None = None,
                         data_scalars: Mapping[str, Iterable[str]] | None = None) -> set[str]:
    """The statistics stats.json provides for a claim, hence the names its rules may use: every family's
    prefixes (FAMILIES) with each interval field."""
    all_pairs = tuple(dict.fromkeys([*pairs, *([primary] if primary else [])]))
    scope = StatisticScope(conditions=tuple(conditions), primary=primary, pairs=all_pairs, normalized=normalized,
                           scalars=scalars or {}, data_condition=data_condition, data_scalars=data_scalars or {})
    return {f"{prefix}.{f}" for prefix in family_prefixes(scope) for f in INTERVAL_FIELDS}


def uncalibrated_bounds(rule: Rule) -> list[str]:
    """The CI bounds a rule reads from a family outside CALIBRATED_FAMILIES (point estimates are fine)."""
    return sorted(name for name in rule_statistics(rule)
                  if name.endswith((".ci_low", ".ci_high")) and not family_of(name).calibrated)
