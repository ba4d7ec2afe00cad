"""Figures drawn from a claim's stats.json alone, as PNG and SVG with an index the report reads: a figure function
takes (stats, folder) and returns a `Figure` (or None); `KIND_FIGURES` lists them per `experiment.kind`, with the
ones a claim's section shows first.

The public API a figure module (or a newcomer's kind, docs/extending.md) draws with: `Figure`, `FigureFunction`,
`save_figure` (deterministic PNG and SVG, fitted to print), `palette`, `condition_label`, `band`, `steps_axis`,
`score_axis`, `cell_interval`, `cell_int`, `ci_percent`, `verdict_ci_percent`, `paper_lines`, `paper_color`."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

from .common import (  # noqa: F401 (the public API, re-exported)
    INDEX_FILE, PAPER_CAPTION, Figure, FigureFunction, band, cell_int, cell_interval, ci_percent, condition_label,
    palette, paper_color, paper_lines, save_figure, scalar_intervals, score_axis, steps_axis, verdict_ci_percent,
)
from .diagnostics import training_diagnostics
from .entropy import entropy_by_step, entropy_estimates, svgd_estimators
from .model_learning import (data_run_curves, model_diagnostics, nll_gap_by_width, paired_differences_by_width,
                             predicted_std_by_width, snapshot_fits, value_aware_error_by_width)
from .rl import (goal_shares, goal_trajectories, heading_polar, interval_estimates, learning_curves,
                 performance_profile, pretrained_then_arms, probability_of_improvement, sample_efficiency)
from .tabular import tabular_bounds
from harness.analysis.stats_file import StatsFile


@dataclass(frozen=True, kw_only=True)
class KindFigures:
    figures: tuple[FigureFunction, ...]
    """Drawn in this order (a function returning None draws nothing for this claim)."""
    headline: tuple[str, ...] = ()
    """The figures a claim's section shows before its details, by name in order of preference (the report shows
    at most two); the rest are folded with the detailed tables."""


KIND_FIGURES: dict[str, KindFigures] = {
    "rl": KindFigures(
        figures=(learning_curves, sample_efficiency, interval_estimates, probability_of_improvement,
                 performance_profile, goal_trajectories, goal_shares, model_diagnostics, pretrained_then_arms,
                 heading_polar, training_diagnostics),
        headline=("goal_trajectories", "heading_polar", "learning_curves", "probability_of_improvement")),
    "entropy_estimation": KindFigures(
        figures=(entropy_estimates, entropy_by_step, svgd_estimators, scalar_intervals),
        headline=("entropy_estimates", "entropy_by_step")),
    "model_fit_on_runs": KindFigures(
        figures=(snapshot_fits, data_run_curves, scalar_intervals, training_diagnostics),
        headline=("snapshot_fits", "data_run_curves")),
    # No probability-of-improvement figure: it reads "higher is better", and these metrics are errors.
    "model_learning": KindFigures(
        figures=(value_aware_error_by_width, paired_differences_by_width, nll_gap_by_width, predicted_std_by_width),
        headline=("value_aware_error_by_width", "paired_differences_by_width")),
    "tabular": KindFigures(figures=(tabular_bounds,), headline=("tabular_bounds",)),
}
"""Every experiment kind's figures (harness/spec/kinds.py lists the kinds; a test checks each has an entry)."""


class UnknownKind(ValueError):
    """A claim kind with no KIND_FIGURES entry."""


def figures_of(kind: str) -> KindFigures:
    try:
        return KIND_FIGURES[kind]
    except KeyError:
        raise UnknownKind(f"experiment kind {kind!r} has no figures: add its entry to KIND_FIGURES in "
                         f"harness/report/figures/__init__.py (docs/extending.md)") from None


def draw_claim_figures(stats: StatsFile, folder: Path) -> list[Figure]:
    """Draw every figure the claim's kind has and write `index.json` (names and captions, in order)."""
    folder.mkdir(parents=True, exist_ok=True)
    figures = [f for draw in figures_of(stats.kind).figures if (f := draw(stats, folder)) is not None]
    (folder / INDEX_FILE).write_text(json.dumps([asdict(f) for f in figures], indent=2) + "\n", encoding="utf-8")
    return figures


def read_figure_index(folder: Path) -> list[Figure]:
    return [Figure(**item) for item in json.loads((folder / INDEX_FILE).read_text(encoding="utf-8"))]
