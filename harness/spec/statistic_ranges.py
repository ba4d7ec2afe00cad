"""The range of values every statistic a rule may read can take, so that a comparison true (or false) over the
whole range is refused as a tautology, and a comparison at the range's end is known to be exact.

A run scalar's range is declared here by its name, bounded in SCALAR_RANGES or unbounded in UNBOUNDED_SCALARS
(tests/test_statistic_ranges.py checks that every scalar a task or algorithm reports is in one of them); each
statistic family says how it maps it on (StatisticFamily.scaling, harness/spec/statistic_families.py): the mean,
median or bootstrap mean of a scalar keeps its range, a paired difference spans [low - high, high - low], a log
ratio is unbounded, and a probability of improvement lies in [0, 1].
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Range:
    low: float = -math.inf
    high: float = math.inf


UNBOUNDED = Range()
UNIT = Range(0.0, 1.0)
NON_NEGATIVE = Range(0.0, math.inf)

SCALAR_RANGES: dict[str, Range] = {
    # shares, fractions, probabilities and rates of cells, goals or episodes
    **{name: UNIT for name in (
        "reached_fraction", "left_share", "stated_bound_violation_rate", "stated_reachable_bound_violation_rate",
        "corrected_bound_violation_rate", "stated_bound_above_one_rate", "visit_count_above_one_share",
        "reachable_fraction", "all_states_reachable_share", "exact_success", "empirical_success",
        "empirical_mismatch_rate", "fits_converged", "first_fit_converged",
        "last_fit_converged", "max_empirical_error")},
    **{f"goal_share_{i}": UNIT for i in range(4)},
    **{f"{name}_{mode}": UNIT for mode in ("resampled", "fixed", "deterministic")
       for name in ("mean_resultant_length", "rayleigh_p", "weighted_resultant_length", "moved_fraction",
                    "concentrated")},
    # counts, distances, errors, spreads and entropies
    **{name: NON_NEGATIVE for name in (
        "goals_covered", "goals_explored", "goal_entropy", "abs_error", "abs_error_last", "mean_abs_error",
        "max_visit_count", "value_aware_error_first", "value_aware_error_last", "value_aware_error_mean",
        "value_aware_error_max", "mean_std_last", "value_aware_error_realizable", "value_aware_error_unrealizable",
        "value_aware_error_true", "mean_std_realizable", "mean_std_unrealizable", "mean_std_true",
        "epochs_realizable", "epochs_unrealizable")},
    **{f"{name}_{mode}": NON_NEGATIVE for mode in ("resampled", "fixed", "deterministic")
       for name in ("sector_entropy", "circular_std", "mean_distance")},
    **{f"mean_abs_state_{when}": NON_NEGATIVE for when in ("step_1", "step_20", "last_step")},
}
UNBOUNDED_SCALARS = frozenset({
    # returns, log-likelihoods, entropies and their estimates, signed gaps and excesses, headings in radians
    "final_return", "best_return", "mean_return", "final_return_stochastic", "estimate", "truth", "nll_gap",
    "nll_realizable", "nll_unrealizable", "nll_true", "nll_last", "log_error_growth", "corrected_bound_slack",
    "max_stated_bound_excess", "max_stated_reachable_bound_excess",
    # an unbiased estimate of a non-negative error: negative where the noise outweighs it
    *(f"value_aware_error_unbiased_{model}" for model in ("realizable", "unrealizable", "true")),
    *(f"mean_heading_{mode}" for mode in ("resampled", "fixed", "deterministic")),
})

def scalar_range(name: str) -> Range:
    return SCALAR_RANGES.get(name, UNBOUNDED)
