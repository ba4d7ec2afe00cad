"""Every statistic declares its range (harness/spec/statistic_ranges.py): each scalar a task or algorithm reports is
bounded or declared unbounded, and the families map the range on as stated."""

from __future__ import annotations

import math

import harness.spec.tasks as tasks
from harness.spec.algorithms import ALGORITHMS
from harness.spec.statistic_ranges import SCALAR_RANGES, UNBOUNDED_SCALARS, UNIT
from harness.spec.statistic_families import statistic_range


def _reported_scalars() -> set[str]:
    names = set(tasks.RL_SCALARS) | set(tasks.SNAPSHOT_FIT_SCALARS)
    names |= {scalar.name for scalar in tasks.SNAPSHOT_FIT_TABLE_SCALARS}
    for value in vars(tasks).values():
        for item in value if isinstance(value, list) else []:
            names |= set(getattr(item, "scalars", ()))
    for algorithm in ALGORITHMS.values():
        names |= set(algorithm.scalars)
    return names


def test_every_reported_scalar_declares_its_range() -> None:
    undeclared = sorted(_reported_scalars() - set(SCALAR_RANGES) - UNBOUNDED_SCALARS)
    assert undeclared == [], f"declare these scalars' ranges in harness/spec/statistic_ranges.py: {undeclared}"
    assert not set(SCALAR_RANGES) & UNBOUNDED_SCALARS


def test_families_map_the_scalar_range() -> None:
    assert statistic_range("probability_of_improvement.ci_low") == UNIT
    assert statistic_range("task_probability_of_improvement.x.y.hopper-v5.point") == UNIT
    assert statistic_range("median_exact.left_share.s2ac.multigoal-v0.ci_high") == UNIT
    assert statistic_range("paired_difference.left_share.a.b.t.point").low == -1.0
    assert statistic_range("paired_log_ratio.goals_covered.a.b.t.point").low == -math.inf
    assert statistic_range("mean_t.final_return.sac.hopper-v5.point").high == math.inf
