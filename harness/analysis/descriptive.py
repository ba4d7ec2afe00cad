"""The descriptive sections of stats.json, which no rule reads: learning curves (per task, and rliable's
sample-efficiency curve across tasks), performance profiles, and the runs' own tables pooled over seeds."""

from __future__ import annotations

from pathlib import Path
from typing import cast

import numpy as np

from harness.analysis.collect import curve_arrays
from harness.analysis.stats_file import Curve, PerformanceProfile, ProfileCurve, TableRow
from harness.spec.claims import Claim
from harness.spec.run_files import RunOutputError, RunRecord, read_table
from harness.spec.tasks import TableSpec, task_slug
from harness.statistics.intervals import Interval, group_mean_intervals, iqm_curve, performance_profile


def _aligned_curves(claim: Claim, runs: dict[tuple[str, str], list[RunRecord]], condition: str, tasks: list[str],
                    bounds: dict[str, tuple[float, float]] | None) -> tuple[list[int], np.ndarray] | None:
    """`(num_seeds, num_tasks, num_points)` normalized returns when every task shares evaluation steps."""
    per_task = [curve_arrays(runs[(condition, t)]) for t in tasks]
    steps = per_task[0][0]
    if any(s != steps for s, _ in per_task):
        return None
    stacked = np.stack([returns for _, returns in per_task], axis=1)  # (seeds, tasks, points)
    if bounds is not None:
        low = np.array([bounds[t][0] for t in tasks])[None, :, None]
        high = np.array([bounds[t][1] for t in tasks])[None, :, None]
        stacked = (stacked - low) / (high - low)
    return steps, stacked


def _profile_taus(scores: dict[str, np.ndarray], normalized: bool) -> np.ndarray:
    values = np.concatenate([s.ravel() for s in scores.values()])
    low, high = float(values.min()), float(values.max())
    if normalized:
        low, high = min(low, 0.0), max(high, 1.0)
    if high == low:
        high = low + 1.0
    return np.linspace(low, high, 81)


def performance_profile_of(scores: dict[str, np.ndarray], conditions: list[str], normalized: bool, reps: int,
                         label: str) -> PerformanceProfile:
    taus = _profile_taus(scores, normalized)
    profile_curves = {}
    for c in conditions:
        point, low, high = performance_profile(scores[c], taus, reps, f"{label}/profile/{c}")
        profile_curves[c] = ProfileCurve(fraction=point.tolist(), ci_low=low.tolist(), ci_high=high.tolist())
    return PerformanceProfile(taus=taus.tolist(), conditions=profile_curves)


def learning_curves(claim: Claim, runs: dict[tuple[str, str], list[RunRecord]], conditions: list[str],
                     tasks: list[str], bounds: dict[str, tuple[float, float]] | None, reps: int,
                     label: str) -> tuple[dict[str, dict[str, Curve]], dict[str, Curve] | None]:
    """Per task: IQM over seeds at each evaluation; across tasks (when they share evaluation steps): the IQM
    of normalized returns over all runs and tasks (rliable's sample-efficiency curve)."""
    curves: dict[str, dict[str, Curve]] = {c: {} for c in conditions}
    sample_efficiency: dict[str, Curve] | None = {}
    for c in conditions:
        for t in tasks:
            steps, returns = curve_arrays(runs[(c, t)])
            point, low, high = iqm_curve(returns[:, None, :], reps, f"{label}/curve/{c}/{t}")
            curves[c][t] = Curve(steps=steps, iqm=point.tolist(), ci_low=low.tolist(), ci_high=high.tolist())
        aligned = _aligned_curves(claim, runs, c, tasks, bounds)
        if aligned is None or sample_efficiency is None:
            sample_efficiency = None
        else:
            steps, stacked = aligned
            point, low, high = iqm_curve(stacked, reps, f"{label}/sample_efficiency/{c}")
            sample_efficiency[c] = Curve(steps=steps, iqm=point.tolist(), ci_low=low.tolist(),
                                         ci_high=high.tolist())
    return curves, sample_efficiency


def run_tables(claim: Claim, runs: dict[tuple[str, str], list[RunRecord]], conditions: list[str], tasks: list[str],
            reps: int, label: str) -> dict[str, dict[str, dict[str, list[TableRow]]]]:
    """Each run's tables: "grouped" ones pooled over seeds (mean and CI per key), "first_seed" ones kept as
    seed 0 wrote them, "per_seed" ones kept whole with a `seed` column."""
    result: dict[str, dict[str, dict[str, list[TableRow]]]] = {}
    for t in tasks:
        for c in conditions:
            for spec in claim.tables_of(c, t):
                records = sorted(runs[(c, t)], key=lambda r: r.summary.seed)
                tables = [read_table(r.path, spec) for r in records]
                if spec.summary == "first_seed":
                    rows = tables[0]
                elif spec.summary == "per_seed":
                    rows = [dict(row, seed=r.summary.seed) for r, table in zip(records, tables) for row in table]
                else:
                    rows = _grouped_rows(spec, tables, reps, f"{label}/table/{spec.name}/{c}/{t}",
                                         [r.path for r in records])
                # cast: read_table gives key columns as text and values as floats, _grouped_rows values as Intervals.
                result.setdefault(spec.name, {}).setdefault(task_slug(t), {})[c] = cast(list[TableRow], rows)
    return result


def _grouped_rows(spec: TableSpec, tables: list[list[dict[str, object]]], reps: int, label: str,
                  paths: list[Path]) -> list[dict[str, object]]:
    keys = [tuple(row[k] for k in spec.keys) for row in tables[0]]
    for table, path in zip(tables[1:], paths[1:]):
        if [tuple(row[k] for k in spec.keys) for row in table] != keys:
            raise RunOutputError(f"{path / (spec.name + '.csv')}: its rows differ from {paths[0]}'s")
    rows = [dict(zip(spec.keys, key)) for key in keys]
    for value in spec.values:
        matrix = np.array([[row[value] for row in table] for table in tables], dtype=float)  # (seeds, groups)
        point, low, high = group_mean_intervals(matrix, reps, f"{label}/{value}")
        for i, row in enumerate(rows):
            row[value] = Interval(float(point[i]), float(low[i]), float(high[i]))
    return rows
