"""rliable wrappers on matrices small enough to check by hand, and their reproducibility."""

from __future__ import annotations

import numpy as np
import pytest

from harness.statistics.intervals import (
    aggregate_intervals, improvement_probability, iqm_curve, iqm_difference, normalize, performance_profile,
    scalar_interval,
)


def test_iqm_of_rliables_own_example_is_one_and_a_half() -> None:
    scores = np.array([[1, 2], [2, 2], [1, 1], [2, 1]], dtype=float)
    intervals = aggregate_intervals(scores, reps=200, label="t")
    assert intervals["iqm"].point == pytest.approx(1.5)
    assert intervals["mean"].point == pytest.approx(1.5)
    assert intervals["median"].point == pytest.approx(1.5)
    assert intervals["iqm"].ci_low <= 1.5 <= intervals["iqm"].ci_high


def test_iqm_drops_the_outer_quartiles() -> None:
    # One task, 8 runs: the IQM is the mean of the middle four (3, 4, 5, 6) whatever the extremes are.
    scores = np.array([[-1000.0], [1], [3], [4], [5], [6], [8], [1000.0]])
    assert aggregate_intervals(scores, reps=50, label="t")["iqm"].point == pytest.approx(4.5)


def test_probability_of_improvement_examples() -> None:
    low = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])
    high = low + 10.0
    assert improvement_probability(high, low) == pytest.approx(1.0)
    assert improvement_probability(low, high) == pytest.approx(0.0)
    assert improvement_probability(low, low.copy()) == pytest.approx(0.5)
    # Task 1: x wins 2 of 4 pairings ({1,3} vs {2,2}); task 2: x always wins -> mean of 0.5 and 1.0.
    x = np.array([[1.0, 5.0], [3.0, 6.0]])
    y = np.array([[2.0, 0.0], [2.0, 1.0]])
    assert improvement_probability(x, y) == pytest.approx(0.75)


def test_iqm_difference_point_is_the_difference_of_iqms() -> None:
    x = np.array([[3.0], [4.0], [5.0], [6.0]])
    y = np.array([[1.0], [1.0], [2.0], [2.0]])
    interval = iqm_difference(x, y, 200, "d")
    assert interval.point == pytest.approx(4.5 - 1.5)
    assert interval.ci_low <= interval.point <= interval.ci_high


def test_bootstrap_is_reproducible_whatever_the_global_rng_did_before() -> None:
    rng = np.random.default_rng(0)
    scores = rng.normal(size=(10, 3))
    first = aggregate_intervals(scores, reps=300, label="same")
    np.random.seed(12345)
    np.random.random(1000)
    second = aggregate_intervals(scores, reps=300, label="same")
    assert first == second
    assert aggregate_intervals(scores, reps=300, label="other") != first  # labels give independent streams


def test_iqm_curve_matches_per_point_iqm() -> None:
    rng = np.random.default_rng(1)
    curves = rng.normal(size=(8, 2, 5))
    point, low, high = iqm_curve(curves, reps=100, label="c")
    for j in range(5):
        expected = aggregate_intervals(curves[:, :, j], reps=10, label="x")["iqm"].point
        assert point[j] == pytest.approx(expected)
    assert np.all(low <= point + 1e-12) and np.all(point <= high + 1e-12)


def test_normalize_maps_min_to_zero_and_max_to_one() -> None:
    scores = np.array([[5.0, 100.0], [10.0, 300.0]])
    result = normalize(scores, ["a", "b"], {"a": (5.0, 10.0), "b": (100.0, 500.0)})
    np.testing.assert_allclose(result, [[0.0, 0.0], [1.0, 0.5]])
    np.testing.assert_array_equal(normalize(scores, ["a", "b"], None), scores)


def test_non_finite_scores_are_refused() -> None:
    with pytest.raises(ValueError, match="non-finite"):
        aggregate_intervals(np.array([[1.0], [np.nan]]), reps=10, label="n")


def test_optimality_gap_by_hand() -> None:
    # gap = 1 - mean(min(score, 1)): scores 0.5 and 1.5 -> 1 - (0.5 + 1) / 2 = 0.25.
    intervals = aggregate_intervals(np.array([[0.5], [1.5]]), reps=50, label="g", optimality_gap=True)
    assert intervals["optimality_gap"].point == pytest.approx(0.25)
    assert "optimality_gap" not in aggregate_intervals(np.array([[0.5], [1.5]]), reps=50, label="g")


def test_performance_profile_is_the_fraction_above_each_tau() -> None:
    scores = np.array([[0.1], [0.5], [0.9]])
    point, low, high = performance_profile(scores, np.array([0.0, 0.5, 1.0]), reps=100, label="p")
    np.testing.assert_allclose(point, [1.0, 1 / 3, 0.0])
    assert np.all(low <= point) and np.all(point <= high)


def test_scalar_interval_of_per_run_values() -> None:
    values = np.array([1.0, 2.0, 3.0, 4.0])
    intervals = scalar_interval(values, reps=500, label="s")
    assert intervals["mean"].point == pytest.approx(2.5)
    assert 1.0 <= intervals["mean"].ci_low < 2.5 < intervals["mean"].ci_high <= 4.0


def test_fast_estimators_equal_rliables() -> None:
    from rliable import metrics

    from harness.statistics.intervals import improvement_probability, interquartile_mean

    rng = np.random.default_rng(3)
    for runs_x, runs_y, tasks in [(5, 5, 1), (10, 7, 5), (3, 4, 2)]:
        x = rng.integers(0, 4, size=(runs_x, tasks)).astype(float)  # small integers: many ties
        y = rng.integers(0, 4, size=(runs_y, tasks)).astype(float)
        assert improvement_probability(x, y) == pytest.approx(metrics.probability_of_improvement(x, y), abs=1e-12)
        z = rng.normal(size=(runs_x * tasks, 6))
        for j in range(6):
            assert interquartile_mean(z, axis=0)[j] == pytest.approx(metrics.aggregate_iqm(z[:, j]), abs=1e-12)
    same = np.array([[1.0, 2.0], [3.0, 4.0]])
    assert improvement_probability(same, same.copy()) == 0.5
