"""Figures drawn from a claim's stats.json alone, as PNG and SVG with an index the report reads: a figure function
takes (stats, folder) and returns a `Figure` (or None); `FIGURES_BY_KIND` lists them per `experiment.kind`."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

# .common first: it selects the Agg backend before any module of the package imports pyplot.
from .common import INDEX_FILE, Figure, FigureFunction, scalar_intervals
from .diagnostics import training_diagnostics
from .entropy import entropy_by_step, entropy_estimates, svgd_estimators
from .model_learning import (data_run_curves, model_diagnostics, nll_gap_by_width, paired_differences_by_width,
                             predicted_std_by_width, snapshot_fits, value_aware_error_by_width)
from .rl import (goal_shares, goal_trajectories, heading_polar, interval_estimates, learning_curves,
                 performance_profile, pretrained_then_arms, probability_of_improvement, sample_efficiency)
from .tabular import tabular_bounds
from harness.analysis.stats_file import StatsFile

FIGURES_BY_KIND: dict[str, list[FigureFunction]] = {
    "rl": [learning_curves, sample_efficiency, interval_estimates, probability_of_improvement, performance_profile,
           goal_trajectories, goal_shares, model_diagnostics, pretrained_then_arms, heading_polar, training_diagnostics],
    "entropy_estimation": [entropy_estimates, entropy_by_step, svgd_estimators, scalar_intervals],
    "model_fit_on_runs": [snapshot_fits, data_run_curves, scalar_intervals, training_diagnostics],
    # No probability-of-improvement figure: it reads "higher is better", and these metrics are errors.
    "model_learning": [value_aware_error_by_width, paired_differences_by_width, nll_gap_by_width,
                       predicted_std_by_width],
    "tabular": [tabular_bounds],
}


def draw_claim_figures(stats: StatsFile, folder: Path) -> list[Figure]:
    """Draw every figure the claim's kind has and write `index.json` (names and captions, in order)."""
    folder.mkdir(parents=True, exist_ok=True)
    figures = [f for draw in FIGURES_BY_KIND[stats.kind] if (f := draw(stats, folder)) is not None]
    (folder / INDEX_FILE).write_text(json.dumps([asdict(f) for f in figures], indent=2) + "\n", encoding="utf-8")
    return figures


def read_figure_index(folder: Path) -> list[Figure]:
    return [Figure(**item) for item in json.loads((folder / INDEX_FILE).read_text(encoding="utf-8"))]
