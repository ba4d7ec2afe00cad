"""Figures of entropy-estimation claims: each sampler's estimates against the ground truth, along a trajectory,
and SVGD's four estimators side by side."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from .common import Figure, band, cell_int, cell_interval, ci_percent, condition_label, palette, save_figure
import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np
import seaborn as sns

from harness.analysis.stats_file import StatsFile, TableRow


# -- entropy estimation --------------------------------------------------------------------------------------


def _headline_rows(rows: list[TableRow]) -> list[TableRow]:
    """The rows of each run's headline estimator (the one behind its scalars)."""
    return [r for r in rows if cell_interval(r, "headline").point > 0.5]


def _points(rows: list[TableRow], column: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(point, ci_low, ci_high) of a pooled table's value column, row by row."""
    cells = [cell_interval(r, column) for r in rows]
    return (np.array([c.point for c in cells]), np.array([c.ci_low for c in cells]),
            np.array([c.ci_high for c in cells]))


def entropy_estimates(stats: StatsFile, folder: Path) -> Figure | None:
    tables = stats.tables.get("entropy")
    if not tables:
        return None
    conditions = list(stats.conditions)
    colors = palette(conditions)
    studies = list(tables)
    fig, axes = plt.subplots(len(studies), 1, figsize=(11, 3.1 * len(studies)), squeeze=False, layout="constrained")
    for ax, study in zip(axes[:, 0], studies):
        settings = None
        for offset, c in enumerate(conditions):
            rows = _headline_rows(tables[study][c])
            settings = [r["setting"] for r in rows]
            x = np.arange(len(rows)) + (offset - (len(conditions) - 1) / 2) * 0.12
            point, low, high = _points(rows, "estimate")
            ax.errorbar(x, point, yerr=[point - low, high - point], fmt="o", ms=4, color=colors[c],
                        label=condition_label(stats, c), capsize=2)
        truth_rows = _headline_rows(tables[study][conditions[0]])
        ax.scatter(np.arange(len(truth_rows)), _points(truth_rows, "truth")[0], marker="_", s=600,
                   color="black", label="ground truth", zorder=3)
        assert settings is not None  # conditions[0] exists (just above): the loop set it
        ax.set_xticks(np.arange(len(settings)))
        crowded = len(settings) > 6
        ax.set_xticklabels(settings, rotation=30 if crowded else 0, ha="right" if crowded else "center", fontsize=7)
        ax.set_ylabel("entropy (nats)")
        ax.set_title(study)
        ax.set_yscale("symlog", linthresh=10)
        ax.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.grid(alpha=0.3)
    axes[0][0].legend(loc="best", fontsize=8)
    return save_figure(fig, folder, "entropy_estimates",
                 "Each sampler's entropy estimate (its headline estimator: the authors' closed form for SVGD, the "
                 "first-order change of variables for the others), mean over seeds with "
                 f"{ci_percent(stats)}% bootstrap CIs, against the "
                 "ground truth (black); symmetric-log axis.")


def entropy_by_step(stats: StatsFile, folder: Path) -> Figure | None:
    """Per start: each sampler's estimate at every step of a continued trajectory (top) and how far its
    particles moved in that step (bottom, log scale)."""
    tables = stats.tables.get("entropy_steps")
    if not tables:
        return None
    conditions = list(stats.conditions)
    colors = palette(conditions)
    study = next(iter(tables))
    settings = list(dict.fromkeys(r["setting"] for r in tables[study][conditions[0]]))
    fig, axes = plt.subplots(2, len(settings), figsize=(5.5 * len(settings), 6.4), squeeze=False, sharex=True,
                             layout="constrained")
    for column, setting in enumerate(settings):
        top, bottom = axes[0, column], axes[1, column]
        for c in conditions:
            rows = [r for r in tables[study][c] if r["setting"] == setting]
            steps = [cell_int(r, "step") for r in rows]
            for ax, value in ((top, "estimate"), (bottom, "movement")):
                point, low, high = _points(rows, value)
                band(ax, steps, point.tolist(), low.tolist(), high.tolist(), colors[c], condition_label(stats, c))
        truth = cell_interval(rows[0], "truth").point
        top.axhline(truth, color="black", linestyle="--", linewidth=1, label="ground truth")
        top.set_title(f"{study}: {setting}")
        top.set_ylabel("entropy estimate (nats)")
        top.set_yscale("symlog", linthresh=10)
        top.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        bottom.set_yscale("log")
        bottom.set_ylabel("mean particle movement per step")
        bottom.set_xlabel("sampler step")
        for ax in (top, bottom):
            ax.grid(alpha=0.3)
    axes[0][0].legend(loc="best", fontsize=8)
    crossings = _truth_crossings(stats, tables[study], conditions, settings)
    return save_figure(fig, folder, "entropy_by_step",
                 "Each sampler's headline entropy estimate along a trajectory continued to "
                 f"{len(steps)} steps from each start of the paper's Gaussian (top, a symmetric-log axis, linear "
                 "within ±10 nats, hence the bend at -10; dashed: the truth), and the "
                 "mean distance its particles moved in each step (bottom, log scale); means over seeds with "
                 f"{ci_percent(stats)}% CIs. The judged estimates are read at each sampler's own step count "
                 "(SVGD 30 from the wide start, 100 from the far one). An estimate that keeps changing once the "
                 "particles have stopped moving is no longer tracking their distribution." + crossings)


def _truth_crossings(stats: StatsFile, rows_of: dict[str, list[TableRow]], conditions: list[str],
                     settings: Sequence[object]) -> str:
    """A sentence naming where each mean estimate first crosses the truth and where it ends: an estimate that
    passes through the truth and moves on matches it at one step only, by where its trajectory was stopped."""
    parts = []
    for c in conditions:
        for setting in settings:
            rows = [r for r in rows_of[c] if r["setting"] == setting]
            truth = cell_interval(rows[0], "truth").point
            errors = [cell_interval(r, "estimate").point - truth for r in rows]
            crossing = next((i for i in range(1, len(errors)) if (errors[i - 1] > 0) != (errors[i] > 0)), None)
            if crossing is not None:
                parts.append(f"{condition_label(stats, c)} from {setting} at step {cell_int(rows[crossing], 'step')} "
                             f"(ending at {cell_interval(rows[-1], 'estimate').point:.1f} nats, step "
                             f"{cell_int(rows[-1], 'step')})")
    if not parts:
        return ""
    return (" Mean estimates that cross the truth and move on: " + "; ".join(parts) + ". A match near a "
            "crossing is a stopping-time coincidence, not convergence.")


def svgd_estimators(stats: StatsFile, folder: Path) -> Figure | None:
    tables = stats.tables.get("entropy") or {}
    estimators = ["authors", "mean_field", "jacobian", "exact"]
    studies = [s for s in ("entropy-gaussian", "entropy-particles-steps", "entropy-dimension") if s in tables]
    # The sampler with a closed-form density (SVGD) is the one whose rows carry all four estimators.
    svgd = [c for c in stats.conditions if studies and c in tables[studies[0]]
            and set(estimators) <= {r["estimator"] for r in tables[studies[0]][c]}]
    if not svgd:
        return None
    condition = svgd[0]
    colors = dict(zip(estimators, sns.color_palette("colorblind", len(estimators))))
    fig, axes = plt.subplots(1, len(studies), figsize=(4.6 * len(studies), 3.6), squeeze=False, layout="constrained")
    for ax, study in zip(axes[0], studies):
        rows = tables[study][condition]
        settings = list(dict.fromkeys(r["setting"] for r in rows))
        for offset, estimator in enumerate(estimators):
            chosen = [next(r for r in rows if r["setting"] == s and r["estimator"] == estimator) for s in settings]
            x = np.arange(len(settings)) + (offset - 1.5) * 0.15
            point, low, high = _points(chosen, "estimate")
            ax.errorbar(x, point, yerr=[point - low, high - point], fmt="o", ms=4, color=colors[estimator],
                        label=estimator, capsize=2)
        truth = [cell_interval(next(r for r in rows if r["setting"] == s), "truth").point for s in settings]
        ax.scatter(np.arange(len(settings)), truth, marker="_", s=600, color="black", label="ground truth", zorder=3)
        assert settings is not None  # conditions[0] exists (just above): the loop set it
        ax.set_xticks(np.arange(len(settings)))
        ax.set_xticklabels(settings, rotation=20, ha="right", fontsize=7)
        ax.set_title(study, fontsize=8)
        ax.set_yscale("symlog", linthresh=10)
        ax.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("entropy (nats)")
    axes[0][0].legend(loc="best", fontsize=7)
    fig.suptitle(condition_label(stats, condition), fontsize=9)
    return save_figure(fig, folder, "svgd_estimators",
                 "SVGD's four estimates on the same trajectories: the authors' closed form (j != i over m - 1), the "
                 "mean-field form, the finite-particle Jacobian trace, and the exact per-particle log-determinant.")
