"""The machinery every claim kind's figures share: deterministic PNG/SVG output, palette, labels, axes, CI bands,
and `scalar_intervals`, a figure several kinds draw."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import matplotlib.pyplot as plt
import matplotlib.text
import matplotlib.ticker
import numpy as np
import seaborn as sns

from harness.analysis.stats_file import StatsFile, TableRow
from harness.statistics.intervals import Interval

plt.switch_backend("Agg")  # figures are files: no display is needed or used, whatever the machine's default

INDEX_FILE = "index.json"
# Fixed metadata keeps a figure's bytes a function of its data (no software version, no date).
_METADATA = {"png": {"Software": None}, "svg": {"Date": None, "Creator": None}}
plt.rcParams["svg.hashsalt"] = "claims-harness"  # SVG element ids are otherwise random
plt.rcParams["font.size"] = 8.0  # ticks, labels and legends; titles 9.6

# The PDF shows every figure at its own size (style.css: image-resolution), so once a figure fits A4's text block
# (21 cm less two 1.3 cm margins) its fonts print at their sizes: one that is larger is scaled down to fit first.
PRINT_WIDTH_IN, PRINT_HEIGHT_IN = 7.0, 9.0  # 17.8 cm: room for the figure margin beside it
MIN_FONT_PT = 7.0
DPI = 120


@dataclass(frozen=True)
class Figure:
    name: str
    caption: str


FigureFunction = Callable[[StatsFile, Path], Figure | None]


def palette(conditions: list[str]) -> dict[str, Any]:
    return dict(zip(conditions, sns.color_palette("colorblind", len(conditions))))


def condition_label(stats: StatsFile, condition: str) -> str:
    return stats.conditions[condition].label


def fit_to_print(fig: plt.Figure) -> None:
    """Scale the figure into the PDF's text block and raise any text below MIN_FONT_PT to it."""
    width, height = fig.get_size_inches()
    scale = min(1.0, PRINT_WIDTH_IN / width, PRINT_HEIGHT_IN / height)
    fig.set_size_inches(width * scale, height * scale)
    fig.canvas.draw()  # makes the tick labels, whose sizes are then known
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            labels = axis.get_ticklabels(which="both")
            if labels and min(float(label.get_fontsize()) for label in labels) < MIN_FONT_PT:
                axis.set_tick_params(which="both", labelsize=MIN_FONT_PT)  # ticks made later too
    for text in fig.findobj(matplotlib.text.Text):
        if float(text.get_fontsize()) < MIN_FONT_PT:  # points, once drawn
            text.set_fontsize(MIN_FONT_PT)


def save_figure(fig: plt.Figure, folder: Path, name: str, caption: str) -> Figure:
    fit_to_print(fig)
    for extension in ("png", "svg"):
        fig.savefig(folder / f"{name}.{extension}", dpi=DPI, metadata=_METADATA[extension])
    plt.close(fig)
    return Figure(name, caption)


def steps_axis(ax: plt.Axes) -> None:
    """Environment steps as 20k, 1.5M: full numbers collide on narrow panels."""
    ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda value, _position: _steps_text(value)))
    ax.set_xlabel("environment steps")


def _steps_text(steps: float) -> str:
    return f"{steps / 1e6:g}M" if abs(steps) >= 1e6 else f"{steps / 1e3:g}k" if abs(steps) >= 1e3 else f"{steps:g}"


PAPER_CAPTION = ("Dashed lines: the paper's numbers (claim file `paper_result.values`), labelled with the steps "
                 "they were read at, which may lie beyond this budget's.")


def paper_color(colors: dict[str, Any], condition: str | None) -> Any:
    """A paper value's colour: its condition's, grey for a value of every condition (or of none compared here)."""
    return colors.get(condition, "#555555") if condition is not None else "#555555"


def paper_lines(ax: plt.Axes, stats: StatsFile, task: str, colors: dict[str, Any]) -> bool:
    """The source's numbers for `task` as dashed horizontal lines, a condition's in its colour (grey: every
    condition's), each labelled under it at the left edge; True where any was drawn."""
    values = [v for v in stats.paper_values if v.task == task]
    for v in values:
        color = paper_color(colors, v.condition)
        ax.axhline(v.value, color=color, ls="--", lw=1.0)
        who = f" ({condition_label(stats, v.condition)})" if v.condition in stats.conditions else ""
        at = f" at {_steps_text(v.steps)} steps" if v.steps is not None else ""
        # Below the line: above it, a value at the top of the axis (a task's maximum) would run into the frame.
        ax.annotate(f"paper{who}: {v.value:g}{at}", (0.02, v.value), xycoords=("axes fraction", "data"),
                    xytext=(0, -2), textcoords="offset points", va="top", fontsize=MIN_FONT_PT, color=color)
    return bool(values)


def cell_interval(row: TableRow, column: str) -> Interval:
    """A value column of a table pooled over seeds (`summary: grouped`): its mean with a CI."""
    value = row[column]
    if not isinstance(value, Interval):
        raise TypeError(f"table column {column!r} holds {value!r}, not an interval (is the table pooled over seeds?)")
    return value


def cell_int(row: TableRow, column: str) -> int:
    """A key column holding a whole number: text as the run's CSV wrote it, or the `seed` a per-seed table adds."""
    value = row[column]
    if isinstance(value, Interval):
        raise TypeError(f"table column {column!r} holds an interval, not a key")
    return int(value)


def band(ax: plt.Axes, x: list[Any], point: list[float], low: list[float], high: list[float], color: Any,
          label: str, marker: str | None = None) -> None:
    """A point estimate as a line over its confidence band."""
    ax.plot(x, point, color=color, label=label, lw=1.8, marker=marker)
    ax.fill_between(x, low, high, color=color, alpha=0.2, lw=0)


def ci_percent(stats: StatsFile) -> int:
    return int(round(stats.confidence * 100))


def verdict_ci_percent(stats: StatsFile) -> str:
    """The confidence of the intervals rules read (Student-t, P(improvement)), e.g. "95" or "98.3"."""
    return f"{100 * stats.verdict_confidence:.3g}"


def score_axis(stats: StatsFile) -> str:
    return "normalized score" if stats.normalized else stats.metric.replace("_", " ")


# -- a figure several kinds draw ----------------------------------------------------------------------------


def scalar_intervals(stats: StatsFile, folder: Path) -> Figure | None:
    """The claim's metric per condition and task, mean over seeds with CIs (non-RL kinds)."""
    scalar = stats.scalars.get(stats.metric)
    if not scalar:
        return None
    conditions = list(stats.conditions)
    colors = palette(conditions)
    tasks = [task for task in next(iter(scalar.values()))]
    fig, ax = plt.subplots(figsize=(1.6 * len(tasks) * len(conditions) / 2 + 3, 3.4), layout="constrained")
    for offset, c in enumerate(conditions):
        values = [scalar[c][t] for t in tasks]
        x = np.arange(len(tasks)) + (offset - (len(conditions) - 1) / 2) * 0.15
        point = np.array([v.point for v in values])
        ax.errorbar(x, point, yerr=[point - [v.ci_low for v in values], [v.ci_high for v in values] - point],
                    fmt="o", color=colors[c], label=condition_label(stats, c), capsize=3)
    ax.set_xticks(np.arange(len(tasks)))
    ax.set_xticklabels(tasks, fontsize=8)
    ax.set_ylabel(stats.metric.replace("_", " "))
    ax.set_yscale("symlog", linthresh=1)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return save_figure(fig, folder, "metric_by_task",
                 f"{stats.metric.replace('_', ' ')} per condition and task: mean over seeds with "
                 f"{ci_percent(stats)}% bootstrap CIs (symmetric-log axis).")
