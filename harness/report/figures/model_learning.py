"""Figures of model-learning claims (VAML): errors, NLL and predicted std by the true dynamics' width, models fit
on training runs' snapshots, their data runs, and the model-based actor-critic's refits."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .common import (Figure, band, cell_int, cell_interval, ci_percent, condition_label, palette, save_figure,
                     steps_axis,
                     verdict_ci_percent, paper_color)
import matplotlib.pyplot as plt
import numpy as np

from harness.statistics.intervals import Interval
from harness.analysis.stats_file import StatsFile
from harness.spec.tasks import study_width, task_slug


# -- model learning (VAML) --------------------------------------------------------------------------------


def _by_width(values: dict[str, Interval]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(widths, point, ci_low, ci_high) of one condition's per-task intervals, sorted by width."""
    slugs = sorted(values, key=study_width)
    return (np.array([study_width(s) for s in slugs]), np.array([values[s].point for s in slugs]),
            np.array([values[s].ci_low for s in slugs]), np.array([values[s].ci_high for s in slugs]))


def _width_errorbars(ax: plt.Axes, values: dict[str, Interval], color: Any, label: str, linestyle: str = "-",
                     shift: float = 0.0) -> None:
    """One condition's per-width intervals as error bars; `shift` moves them sideways (x is log2)."""
    widths, point, low, high = _by_width(values)
    ax.errorbar(widths * 2 ** shift, point, yerr=[point - low, high - point], marker="o", ms=4, ls=linestyle,
                capsize=3, color=color, label=label)


def _width_axis(ax: plt.Axes) -> None:
    ax.set_xscale("log", base=2)
    ax.set_xlabel("hidden width h of the true dynamics")
    ax.grid(alpha=0.3)


def _width_lines(ax: plt.Axes, stats: StatsFile, scalar: str, colors: dict[str, Any]) -> None:
    for offset, c in enumerate(stats.conditions):
        # Conditions side by side at each width, so overlapping bars stay readable.
        _width_errorbars(ax, stats.scalars[scalar][c], colors[c], condition_label(stats, c),
                         shift=(offset - (len(stats.conditions) - 1) / 2) * 0.06)
    _width_axis(ax)


def _paper_marks(ax: plt.Axes, stats: StatsFile, colors: dict[str, Any]) -> bool:
    """The source's values of the claim's metric as stars at their widths, in their conditions' colours."""
    for v in stats.paper_values:
        ax.plot([study_width(task_slug(v.task))], [v.value], marker="*", ms=9, ls="none",
                color=paper_color(colors, v.condition),
                markeredgecolor="black", markeredgewidth=0.5)
    if stats.paper_values:
        ax.plot([], [], marker="*", ms=9, ls="none", color="white", markeredgecolor="black", label="paper's value")
    return bool(stats.paper_values)


def value_aware_error_by_width(stats: StatsFile, folder: Path) -> Figure | None:
    scalars = stats.scalars
    names = ["value_aware_error_realizable", "value_aware_error_unrealizable"]
    if not all(n in scalars for n in names):
        return None
    colors = palette(list(stats.conditions))
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 3.6), sharey=True, squeeze=False, layout="constrained")
    drew_paper = False
    for ax, name, title in zip(axes[0], names, ("realizable", "unrealizable")):
        _width_lines(ax, stats, name, colors)
        if name == stats.metric:  # the paper's values are of the claim's metric
            drew_paper = _paper_marks(ax, stats, colors)
        if "value_aware_error_true" in scalars:
            first = next(iter(stats.conditions))
            widths, point, _, _ = _by_width(scalars["value_aware_error_true"][first])
            ax.plot(widths, point, color="black", ls=":", marker="x", lw=1.2, label="true dynamics")
        ax.set_title(title)
        ax.set_yscale("log")
    axes[0][0].set_ylabel("test value-aware error (Eq. 8)")
    axes[0][1].legend(loc="best", fontsize=8)
    return save_figure(fig, folder, "value_aware_error_by_width",
                 f"Test value-aware error against the true dynamics' width, one panel per realizability (the "
                 f"report's Fig. 1): mean over seeds with {ci_percent(stats)}% bootstrap CIs (bars), log axis. "
                 "Look for a VAML line below MLE's with bands apart at every width (a clear, consistent advantage) "
                 "versus overlapping bands. The dotted line is the true dynamics' error under the same K-sample "
                 "estimator, which is not a floor: the estimator adds each model's own predicted variance over K, so "
                 "a model predicting less noise than the truth can score below it (the rules read the estimate "
                 "with that bias removed)." + (" Stars: the paper's values (claim file `paper_result.values`), in their "
                                        "conditions' colours." if drew_paper else ""))


def nll_gap_by_width(stats: StatsFile, folder: Path) -> Figure | None:
    scalars = stats.scalars
    if not all(n in scalars for n in ("nll_realizable", "nll_unrealizable")):
        return None
    conditions = list(stats.conditions)
    colors = palette(conditions)
    fig, axes = plt.subplots(1, len(conditions), figsize=(3.6 * len(conditions), 3.4), sharey=True, squeeze=False,
                             layout="constrained")
    for ax, c in zip(axes[0], conditions):
        for name, style, text in (("nll_realizable", "-", "realizable"), ("nll_unrealizable", "--", "unrealizable")):
            _width_errorbars(ax, scalars[name][c], colors[c], text, linestyle=style)
        if "nll_true" in scalars:
            widths, point, _, _ = _by_width(scalars["nll_true"][c])
            ax.plot(widths, point, color="black", ls=":", marker="x", lw=1.2, label="true dynamics")
        _width_axis(ax)
        ax.set_yscale("symlog", linthresh=10)
        ax.set_title(condition_label(stats, c), fontsize=9)
    axes[0][0].set_ylabel("test NLL (nats per transition)")
    axes[0][0].legend(loc="best", fontsize=8)
    return save_figure(fig, folder, "nll_gap_by_width",
                 f"Test NLL of the realizable (solid) and unrealizable (dashed) model per condition, mean over seeds "
                 f"with {ci_percent(stats)}% CIs, symmetric-log axis. The realizable/unrealizable split is real only "
                 "where the dashed line sits above the solid one (nll_gap > 0); the dotted line is the true "
                 "dynamics' NLL.")


def predicted_std_by_width(stats: StatsFile, folder: Path) -> Figure | None:
    scalars = stats.scalars
    names = ["mean_std_realizable", "mean_std_unrealizable"]
    if not all(n in scalars for n in names):
        return None
    colors = palette(list(stats.conditions))
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 3.4), sharey=True, squeeze=False, layout="constrained")
    for ax, name, title in zip(axes[0], names, ("realizable", "unrealizable")):
        _width_lines(ax, stats, name, colors)
        if "mean_std_true" in scalars:
            widths, point, _, _ = _by_width(scalars["mean_std_true"][next(iter(stats.conditions))])
            ax.plot(widths, point, color="black", ls=":", marker="x", lw=1.2, label="true dynamics")
        ax.set_yscale("log")
        ax.set_title(title)
    axes[0][0].set_ylabel("mean predicted std on test")
    axes[0][1].legend(loc="best", fontsize=8)
    return save_figure(fig, folder, "predicted_std_by_width",
                 f"The fitted models' mean predicted standard deviation on the test transitions, mean over seeds "
                 f"with {ci_percent(stats)}% CIs, log axis; the dotted line is the true dynamics' std. The report's "
                 "sub-claim is that VAML's variance collapses toward zero: look for the VAML line far below the "
                 "true std. The K-sample VAML loss rewards that: its expectation exceeds Eq. 9 by "
                 "c sum w^2 sigma^2 / K for a locally linear value function.")


def paired_differences_by_width(stats: StatsFile, folder: Path) -> Figure | None:
    """Each arm's paired per-seed log ratio to MLE in test value-aware error, per width and realizability: what
    the verdict rules read."""
    family = stats.paired.get("paired_log_ratio", {})
    names = ["value_aware_error_realizable", "value_aware_error_unrealizable"]
    if not all(n in family for n in names):
        return None
    pairs = sorted(family[names[0]])
    colors = palette(list(stats.conditions))
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 3.4), sharey=True, squeeze=False, layout="constrained")
    for ax, name, title in zip(axes[0], names, ("realizable", "unrealizable")):
        for offset, pair in enumerate(pairs):
            x, y = pair.split(".")
            label = f"{condition_label(stats, x)} vs {condition_label(stats, y)}"
            _width_errorbars(ax, family[name][pair], colors[x], label,
                             shift=(offset - (len(pairs) - 1) / 2) * 0.06)
        ax.axhline(0.0, color="black", lw=0.8)
        ax.axhline(np.log(0.9), color="grey", lw=0.8, ls="--", label="ln 0.9: a clear (10%) advantage")
        _width_axis(ax)
        ax.set_title(title)
    axes[0][0].set_ylabel("ln(arm / MLE), same seed")
    axes[0][1].legend(loc="best", fontsize=8)
    return save_figure(fig, folder, "paired_differences_by_width",
                 "Log ratio of each arm's test value-aware error to MLE's at the same seed (same environment, data and "
                 f"initial model), mean over seeds with paired Student-t {verdict_ci_percent(stats)}% intervals. "
                 "Below 0: the arm's error is "
                 "lower than MLE's. The verdict reads the VAML intervals against the dashed line, ln 0.9 (an error "
                 "10% below MLE's).")


# -- models fit on training runs' snapshots (VAML Sec. 5.2) ---------------------------------------------------


def _per_step_table(stats: StatsFile, folder: Path, table: str, panels: tuple[tuple[str, str, str], ...],
                    name: str, caption: str) -> Figure | None:
    """A per-run table keyed by env step, pooled over seeds: one row of panels per value column (its label and
    y scale), one column per task, a line with its CI band per condition."""
    tables = stats.tables.get(table)
    if not tables:
        return None
    tasks, conditions = list(tables), list(stats.conditions)
    colors = palette(conditions)
    fig, axes = plt.subplots(len(panels), len(tasks), figsize=(4.4 * len(tasks), 2.8 * len(panels)),
                             squeeze=False, layout="constrained", sharex="col")
    for col, task in enumerate(tasks):
        for row, (value, ylabel, scale) in enumerate(panels):
            ax = axes[row][col]
            for c in conditions:
                rows = tables[task].get(c)
                if rows:
                    steps = [cell_int(r, "step") for r in rows]
                    cells = [cell_interval(r, value) for r in rows]
                    point, low, high = ([c.point for c in cells], [c.ci_low for c in cells],
                                        [c.ci_high for c in cells])
                    band(ax, steps, point, low, high, colors[c], condition_label(stats, c),
                          marker="o" if len(rows) < 10 else None)
            if scale == "symlog":
                ax.set_yscale("symlog", linthresh=1e-2)  # errors can grow by orders of magnitude (Fig. 2)
            else:
                ax.set_yscale(scale)
            ax.grid(alpha=0.3)
            if col == 0:
                ax.set_ylabel(ylabel)
            if row == 0:
                ax.set_title(task)
        steps_axis(axes[-1][col])
    axes[0][-1].legend(loc="best", fontsize=8)
    return save_figure(fig, folder, name, caption)


def snapshot_fits(stats: StatsFile, folder: Path) -> Figure | None:
    return _per_step_table(
        stats, folder, "snapshot_fit",
        (("value_aware_error", "test value-aware error", "log"), ("nll", "test NLL (nats, symmetric log)", "symlog"),
         ("mean_std", "mean predicted std", "log")),
        "snapshot_fits",
        "Models fit on each snapshot of the SAC runs (x: the snapshot's step; the data are the replay up to it), "
        "scored on held-out transitions under that snapshot's soft value: value-aware error (Eq. 8; the report's "
        f"Fig. 2), NLL and mean predicted std. Mean over seeds with {ci_percent(stats)}% bootstrap CIs.",
    )


def data_run_curves(stats: StatsFile, folder: Path) -> Figure | None:
    data = stats.data_condition
    if data is None:
        return None
    tasks = list(data.curves)
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.2 * len(tasks), 3.2), squeeze=False, layout="constrained")
    for ax, task in zip(axes[0], tasks):
        curve = data.curves[task]
        band(ax, curve.steps, curve.iqm, curve.ci_low, curve.ci_high, "#444444", data.label)
        ax.set_title(task)
        steps_axis(ax)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("evaluation return")
    return save_figure(fig, folder, "data_run_curves",
                 f"The training runs whose snapshots the models are fit on ({data.label}): evaluation return, "
                 f"IQM over seeds with {ci_percent(stats)}% CIs (the report's Fig. 4).")


# -- Model-based actor-critic -------------------------------------------------------------------------------


def model_diagnostics(stats: StatsFile, folder: Path) -> Figure | None:
    """The VAML report's Fig. 3 (model panels): held-out value-aware error and NLL at each refit, per condition."""
    return _per_step_table(
        stats, folder, "model_fits",
        (("value_aware_error", "value-aware error (Eq. 8)", "symlog"), ("nll", "NLL (nats / transition)", "linear")),
        "model_diagnostics",
        "Dynamics model at each refit, on the refit's 20% holdout: value-aware error under the agent's current "
        f"soft value (top) and NLL (bottom); mean over seeds with {ci_percent(stats)}% CIs.",
    )
