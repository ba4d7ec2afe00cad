"""Coverage of the Student-t intervals verdict rules read (`mean_t`, `paired_difference`, `paired_log_ratio`), by
simulation at the seeds claims run, on normal, skewed (log-normal) and ceiling-tied scores.

The paired families' case: the two arms of a seed share its environment and data, and with no effect (or an
additive one for the difference, a multiplicative one for the log ratio) the arms' noise is exchangeable, so the
per-seed difference is symmetric about the truth however skewed each arm is. The t interval holds its coverage on
symmetric data; the one-sample `mean_t` on skewed data does not, and docs/statistics.md says so.
"""

from __future__ import annotations

import numpy as np

from harness.statistics.intervals import t_interval

REPLICATIONS = 3000
SEEDS = (3, 5, 10)


def _arm(kind: str, rng: np.random.Generator, shape) -> np.ndarray:
    """One arm's per-seed scores: positive in every case, so the log ratio exists."""
    if kind == "normal":
        return rng.normal(10.0, 1.0, shape)
    if kind == "lognormal":
        return rng.lognormal(0.0, 1.0, shape)
    return np.minimum(rng.normal(10.0, 1.0, shape), 10.5)  # tied: about 31% of seeds sit at the ceiling


def _coverage(values: np.ndarray, truth: float) -> tuple[float, float]:
    """(share of rows whose interval holds the truth, share whose ci_low > truth) for (replications, n) values."""
    intervals = [t_interval(row) for row in values]
    covered = np.mean([i.ci_low <= truth <= i.ci_high for i in intervals])
    return float(covered), float(np.mean([i.ci_low > truth for i in intervals]))


def _truth(function, kind: str, rng: np.random.Generator) -> float:
    return float(function(*(_arm(kind, rng, 1_000_000) for _ in range(2))).mean())


def test_t_interval_by_hand() -> None:
    # mean 2, s = 1, n = 3: half-width t_{0.975, 2} / sqrt(3) = 4.302653 / 1.732051 = 2.484138
    interval = t_interval([1.0, 2.0, 3.0])
    assert abs(interval.point - 2.0) < 1e-12 and abs(interval.ci_high - 2.0 - 2.484138) < 1e-6
    assert t_interval([5.0]) is None  # no interval from one seed


def test_paired_intervals_cover_on_normal_skewed_and_tied_arms() -> None:
    """Difference under an additive effect (x = arm + 0.7) and log ratio under a multiplicative one
    (x = 0.8 arm): coverage >= 93% at n = 3, 5 and 10 on every score shape; with no effect, "ci_low > 0" fires
    at most 5% of the time (nominal 2.5%)."""
    rng = np.random.default_rng(20261216)
    effects = {
        "paired_difference": (lambda a, b: (a + 0.7) - b, lambda a, b: a - b),
        "paired_log_ratio": (lambda a, b: np.log(0.8 * a / b), lambda a, b: np.log(a / b)),
    }
    coverage, false_rate = {}, {}
    for family, (with_effect, without) in effects.items():
        for kind in ("normal", "lognormal", "tied"):
            truth = _truth(with_effect, kind, rng)
            for n in SEEDS:
                shape = (REPLICATIONS, n)
                coverage[(family, kind, n)] = _coverage(with_effect(_arm(kind, rng, shape), _arm(kind, rng, shape)),
                                                        truth)[0]
                false_rate[(family, kind, n)] = _coverage(without(_arm(kind, rng, shape), _arm(kind, rng, shape)),
                                                          0.0)[1]
    print("coverage:", coverage, "false 'ci_low > 0' rate:", false_rate)
    assert min(coverage.values()) >= 0.93, {k: v for k, v in coverage.items() if v < 0.93}
    assert max(false_rate.values()) <= 0.05, false_rate


def test_relative_difference_and_one_sample_mean_fall_short_on_skewed_scores() -> None:
    """Why rules may not read `paired_relative_difference` bounds, and docs/statistics.md's caveat on `mean_t`: on
    log-normal scores (x - y) / |y| is skewed and its t interval covers well under 93% (its mean is also ruled by
    the tail: E[x / y] - 1 = 0.8 e - 1 = 1.17 while the typical seed is 20% lower); the one-sample t interval
    covers 93% or more on normal scores only."""
    rng = np.random.default_rng(7)
    relative = lambda a, b: (0.8 * a - b) / np.abs(b)  # noqa: E731
    truth = _truth(relative, "lognormal", rng)
    assert abs(truth - (0.8 * np.e - 1)) < 0.1
    for n in SEEDS:
        shape = (REPLICATIONS, n)
        assert _coverage(relative(_arm("lognormal", rng, shape), _arm("lognormal", rng, shape)), truth)[0] < 0.85
    one_sample = {}
    for kind, truth in (("normal", 10.0), ("lognormal", float(np.exp(0.5)))):
        for n in SEEDS:
            one_sample[(kind, n)] = _coverage(_arm(kind, rng, (REPLICATIONS, n)), truth)[0]
    print("one-sample mean_t coverage:", one_sample)
    assert min(v for (kind, _), v in one_sample.items() if kind == "normal") >= 0.93
    assert max(v for (kind, _), v in one_sample.items() if kind == "lognormal") < 0.93
