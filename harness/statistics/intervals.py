"""rliable's estimators over `(num_runs, num_tasks)` score matrices, seeded so the same runs give the same bytes.

rliable's bootstrap draws from NumPy's global generator whatever `random_state` says, so every call here seeds
the global generator right before it, from a label naming the statistic. No torch import.
"""

from __future__ import annotations

import zlib
from typing import Callable, Mapping

import numpy as np
from pydantic import ConfigDict
from pydantic.dataclasses import dataclass
from rliable import library as rly
from rliable import metrics
from scipy import stats as scipy_stats

CONFIDENCE = 0.95
DEFAULT_BOOTSTRAP_REPS = {"smoke": 200, "reduced": 2000, "paper": 50000}


@dataclass(frozen=True, config=ConfigDict(extra="forbid", allow_inf_nan=False))
class Interval:
    """A point estimate and its confidence interval: the one shape of every interval stats.json holds."""

    point: float
    ci_low: float
    ci_high: float

    def as_dict(self) -> dict[str, float]:
        return {"point": self.point, "ci_low": self.ci_low, "ci_high": self.ci_high}


def t_interval(values: np.ndarray | list[float], confidence: float = CONFIDENCE) -> Interval | None:
    """The mean of independent values with its Student-t interval, mean +- t_{(1+c)/2, n-1} s / sqrt(n).

    Exact coverage for normal data at any n >= 2 (the percentile bootstrap's falls to ~77% at n = 3); for the
    per-seed differences of paired runs (same seed, same environment) it is the paired t-interval. None below
    2 values, where no interval exists."""
    x = np.asarray(values, dtype=float)
    if x.size < 2:
        return None
    mean = float(x.mean())
    half = float(scipy_stats.t.ppf(0.5 + confidence / 2, x.size - 1) * x.std(ddof=1) / np.sqrt(x.size))
    return Interval(mean, mean - half, mean + half)


def _seed_global_rng(label: str) -> None:
    np.random.seed(zlib.crc32(label.encode()))


def _interval(scores: np.ndarray | list[np.ndarray], func: Callable[..., np.ndarray], reps: int,
              label: str) -> tuple[np.ndarray, np.ndarray]:
    """(point estimates, (2, k) CI bounds) of `func` by rliable's stratified bootstrap, percentile method."""
    _seed_global_rng(label)
    points, intervals = rly.get_interval_estimates(
        {label: scores}, func, reps=reps, confidence_interval_size=CONFIDENCE
    )
    return np.asarray(points[label], dtype=float), np.asarray(intervals[label], dtype=float)


def aggregate_intervals(scores: np.ndarray, reps: int, label: str, optimality_gap: bool = False) -> dict[str, Interval]:
    """IQM, mean, median (and, for normalized scores, the optimality gap at 1) of a `(num_runs, num_tasks)`
    matrix, each with a stratified-bootstrap 95% CI."""
    _check_matrix(scores)
    names = ("iqm", "mean", "median") + (("optimality_gap",) if optimality_gap else ())

    def func(x: np.ndarray) -> np.ndarray:
        values = [metrics.aggregate_iqm(x), metrics.aggregate_mean(x), metrics.aggregate_median(x)]
        if optimality_gap:
            values.append(metrics.aggregate_optimality_gap(x, gamma=1.0))
        return np.array(values)

    points, bounds = _interval(scores, func, reps, label)
    return {name: Interval(float(points[i]), float(bounds[0, i]), float(bounds[1, i])) for i, name in enumerate(names)}


def improvement_probability(x: np.ndarray, y: np.ndarray) -> float:
    """rliable's `metrics.probability_of_improvement`, vectorized: per task P(X > Y) + P(X = Y) / 2 over all run
    pairs (the Mann-Whitney U statistic over n_x n_y), averaged over tasks. Equal to rliable's (tested), and
    about 20x faster, which matters inside a 50,000-replication bootstrap."""
    greater = (x[:, None, :] > y[None, :, :]).mean(axis=(0, 1))
    ties = (x[:, None, :] == y[None, :, :]).mean(axis=(0, 1))
    return float(np.mean(greater + 0.5 * ties))


def interquartile_mean(x: np.ndarray, axis: int = 0) -> np.ndarray:
    """scipy's trim_mean(x, 0.25, axis) (rliable's IQM) without its per-call overhead: the mean of the middle
    half of the sorted values, cutting int(n / 4) from each end."""
    n = x.shape[axis]
    cut = int(0.25 * n)
    return np.sort(x, axis=axis).take(range(cut, n - cut), axis=axis).mean(axis=axis)


def iqm_difference(x: np.ndarray, y: np.ndarray, reps: int, label: str) -> Interval:
    """IQM(X) - IQM(Y), runs of X and Y resampled independently within each task."""
    points, bounds = _interval(
        [x, y], lambda a, b: np.array([metrics.aggregate_iqm(a) - metrics.aggregate_iqm(b)]), reps, label
    )
    return Interval(float(points[0]), float(bounds[0, 0]), float(bounds[1, 0]))


def iqm_curve(curves: np.ndarray, reps: int, label: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """IQM over runs x tasks at each evaluation point of a `(num_runs, num_tasks, num_points)` array, with CIs."""
    if curves.ndim != 3:
        raise ValueError(f"expected (num_runs, num_tasks, num_points), got shape {curves.shape}")
    n_points = curves.shape[2]

    def func(x: np.ndarray) -> np.ndarray:
        return interquartile_mean(x.reshape(-1, n_points), axis=0)

    points, bounds = _interval(curves, func, reps, label)
    return points, bounds[0], bounds[1]


def performance_profile(scores: np.ndarray, taus: np.ndarray, reps: int,
                        label: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Score distribution: the fraction of runs (over all tasks) scoring above each tau, with 95% CIs."""
    _check_matrix(scores)
    _seed_global_rng(label)
    points, intervals = rly.create_performance_profile(
        {label: scores}, taus, reps=reps, confidence_interval_size=CONFIDENCE
    )
    bounds = np.asarray(intervals[label], dtype=float)
    return np.asarray(points[label], dtype=float), bounds[0], bounds[1]


def group_mean_intervals(matrix: np.ndarray, reps: int, label: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over runs of each column of a `(num_runs, num_groups)` matrix, with 95% CIs: rliable's stratified
    bootstrap with each group as a stratum, so one call serves every cell of a table."""
    _check_matrix(matrix)
    points, bounds = _interval(matrix, lambda x: x.mean(axis=0), reps, label)
    return points, bounds[0], bounds[1]


def scalar_interval(values: np.ndarray, reps: int, label: str) -> dict[str, Interval]:
    """Point estimate and bootstrap CI of any per-run scalar (an entropy error, a heading concentration)."""
    return aggregate_intervals(np.asarray(values, dtype=float).reshape(-1, 1), reps, label)


def normalize(scores: np.ndarray, tasks: list[str], normalization: Mapping[str, tuple[float, float]] | None) -> np.ndarray:
    """(score - min) / (max - min) per task column; unchanged when there is no normalization."""
    if normalization is None:
        return scores.astype(float)
    low = np.array([normalization[t][0] for t in tasks], dtype=float)
    high = np.array([normalization[t][1] for t in tasks], dtype=float)
    return (scores - low) / (high - low)


def _check_matrix(scores: np.ndarray) -> None:
    if scores.ndim != 2 or scores.shape[0] < 1 or scores.shape[1] < 1:
        raise ValueError(f"expected a (num_runs, num_tasks) matrix, got shape {scores.shape}")
    if not np.all(np.isfinite(scores)):
        raise ValueError("score matrix has non-finite entries")
