"""The families of statistics a claim's stats.json holds: one table that yields both the names a rule may read
(`statistic_vocabulary`, checked when a claim is loaded) and their values (each family's `compute` entry point,
run by the aggregation, harness/analysis/aggregate.py).

A statistic is named `<family prefix>.<field>`, the field one of point / ci_low / ci_high. A family's `names`
gives its prefixes for a claim's scope (its compared conditions, pairs, tasks and per-run scalars); its `compute`
(`module:function`, imported only to aggregate: the spec stays free of numpy) yields `(prefix, interval, source)`
for the runs, `source` saying how the interval can be resampled for the diagnostic error rates (None: it is not).
A value may be missing where its interval does not exist (too few seeds), never the other way round: every name
computed is in the vocabulary (tests/test_statistic_families.py).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping

from harness.spec.rules import (
    AREA_POI, AREA_SCALAR, INTERVAL_FIELDS, MEDIAN_EXACT, PAIRED_BY_SEED, PAIRED_SIGNED_RANK, PAIRWISE,
    PER_CONDITION_AGGREGATES, T_MEAN, TASK_POI,
)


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


@dataclass(frozen=True, kw_only=True)
class StatisticFamily:
    name: str
    pattern: str
    """How its statistics are named (before `.<field>`), for the docs and error messages."""
    description: str
    names: Callable[[StatisticScope], set[str]]
    compute: str
    """`module:function`: (FamilyInputs) -> iterable of (prefix, Interval, Source | None)."""

    def load_compute(self) -> Callable:
        module, function = self.compute.split(":")
        return getattr(importlib.import_module(module), function)


_COMPUTE = "harness.analysis.statistic_values"


def _aggregates(scope: StatisticScope) -> set[str]:
    aggregates = PER_CONDITION_AGGREGATES if scope.normalized else PER_CONDITION_AGGREGATES[:3]
    return {f"{a}.{c}" for a in aggregates for c in scope.conditions}


def _task_poi(scope: StatisticScope) -> set[str]:
    return {f"{TASK_POI}.{x}.{y}.{task}" for task in scope.scalars for x, y in scope.pairs}


def _pairwise(scope: StatisticScope) -> set[str]:
    qualified = {f"{p}.{x}.{y}" for p in PAIRWISE for x, y in scope.pairs}
    return qualified | (set(PAIRWISE) if scope.primary else set())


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


FAMILIES: tuple[StatisticFamily, ...] = (
    StatisticFamily(
        name="aggregates", pattern="iqm|mean|median|optimality_gap.<condition>", names=_aggregates,
        compute=f"{_COMPUTE}:aggregates",
        description="rliable's aggregates of the final scores over runs and tasks, percentile-bootstrap CIs "
                    "(the optimality gap only on normalized scores)."),
    StatisticFamily(
        name=TASK_POI, pattern=f"{TASK_POI}.<x>.<y>.<task>", names=_task_poi, compute=f"{_COMPUTE}:task_poi",
        description="P(x > y) on one task, with the pooled probability of improvement's score interval."),
    StatisticFamily(
        name="pairwise", pattern="probability_of_improvement|iqm_difference[.<x>.<y>]", names=_pairwise,
        compute=f"{_COMPUTE}:pairwise",
        description="P(x > y) pooled over tasks (score interval) and the IQM difference (bootstrap) of every pair; "
                    "verdict.compare's pair also unqualified."),
    StatisticFamily(
        name=AREA_POI, pattern=f"{AREA_POI}.<x>.<y>", names=_area, compute=f"{_COMPUTE}:area_poi",
        description=f"P(x > y) on each run's {AREA_SCALAR}, where both arms report it on every task."),
    StatisticFamily(
        name="scalar_bootstrap", pattern="<scalar>.<condition>.<task>",
        names=_per_condition_scalars("", with_data=False), compute=f"{_COMPUTE}:scalar_means",
        description="A per-run scalar's mean over seeds, percentile-bootstrap CI."),
    StatisticFamily(
        name=T_MEAN, pattern=f"{T_MEAN}.<scalar>.<condition>.<task>",
        names=_per_condition_scalars(f"{T_MEAN}.", with_data=True), compute=f"{_COMPUTE}:t_means",
        description="A per-run scalar's mean over seeds, Student-t interval (the data condition's too)."),
    StatisticFamily(
        name=MEDIAN_EXACT, pattern=f"{MEDIAN_EXACT}.<scalar>.<condition>.<task>",
        names=_per_condition_scalars(f"{MEDIAN_EXACT}.", with_data=True), compute=f"{_COMPUTE}:medians",
        description="A per-run scalar's median over seeds, exact order-statistic interval (the data "
                    "condition's too); absent where the seeds cannot reach the confidence."),
    *(StatisticFamily(
        name=family, pattern=f"{family}.<scalar>.<x>.<y>.<task>", names=_paired(family),
        compute=f"{_COMPUTE}:paired", description=text)
      for family, text in zip((*PAIRED_BY_SEED, PAIRED_SIGNED_RANK), (
          "The per-seed difference x - y of a scalar both arms report, paired t interval.",
          "The per-seed log(x / y) (both arms positive), paired t interval.",
          "The per-seed (x - y) / |y|, t interval (descriptive: not symmetric).",
          "The Hodges-Lehmann centre of the per-seed x - y, exact Wilcoxon interval; absent below 6 seeds."))),
)
"""Every family, in the order the aggregation computes them. The four paired families share one computation."""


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
