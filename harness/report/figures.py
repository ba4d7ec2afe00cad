"""Figures drawn from a claim's stats.json alone, saved as PNG and SVG with an index the report reads.

One interface for every claim kind: a figure function takes (stats, folder), draws `<name>.png` and
`<name>.svg`, and returns a `Figure` (or None where the stats do not support it). `FIGURES_BY_KIND` lists
them per `experiment.kind`; claim kinds added later register their own there.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable, Optional

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import seaborn as sns  # noqa: E402

INDEX_FILE = "index.json"
# Fixed metadata keeps a figure's bytes a function of its data (no software version, no date).
_METADATA = {"png": {"Software": None}, "svg": {"Date": None, "Creator": None}}
plt.rcParams["svg.hashsalt"] = "claims-harness"  # SVG element ids are otherwise random


@dataclass(frozen=True)
class Figure:
    name: str
    caption: str


FigureFunction = Callable[[dict[str, Any], Path], Optional[Figure]]


def _palette(conditions: list[str]) -> dict[str, Any]:
    return dict(zip(conditions, sns.color_palette("colorblind", len(conditions))))


def _label(stats: dict[str, Any], condition: str) -> str:
    return stats["conditions"][condition]["label"]


def _save(fig: plt.Figure, folder: Path, name: str, caption: str) -> Figure:
    for extension in ("png", "svg"):
        fig.savefig(folder / f"{name}.{extension}", dpi=120, metadata=_METADATA[extension])
    plt.close(fig)
    return Figure(name, caption)


def _steps_axis(ax: plt.Axes) -> None:
    """Environment steps as 20k, 1.5M: full numbers collide on narrow panels."""
    def label(value: float, _position: int) -> str:
        if abs(value) >= 1e6:
            return f"{value / 1e6:g}M"
        return f"{value / 1e3:g}k" if abs(value) >= 1e3 else f"{value:g}"

    ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(label))
    ax.set_xlabel("environment steps")


def _ci_percent(stats: dict[str, Any]) -> int:
    return int(round(stats["confidence"] * 100))


def _score_axis(stats: dict[str, Any]) -> str:
    return "normalized score" if stats["normalized"] else stats["metric"].replace("_", " ")


def learning_curves(stats: dict[str, Any], folder: Path) -> Figure:
    tasks, conditions = stats["tasks"], list(stats["conditions"])
    colors = _palette(conditions)
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.2 * len(tasks), 3.4), squeeze=False, layout="constrained")
    for ax, task in zip(axes[0], tasks):
        for c in conditions:
            curve = stats["curves"][c][task]
            ax.plot(curve["steps"], curve["iqm"], color=colors[c], label=_label(stats, c), lw=1.8)
            ax.fill_between(curve["steps"], curve["ci_low"], curve["ci_high"], color=colors[c], alpha=0.2, lw=0)
        ax.set_title(task)
        _steps_axis(ax)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("evaluation return")
    axes[0][-1].legend(loc="best", fontsize=8)
    return _save(fig, folder, "learning_curves",
                 f"Evaluation return per task: IQM over seeds with {_ci_percent(stats)}% stratified bootstrap CIs.")


def sample_efficiency(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    curves = stats.get("sample_efficiency")
    if not curves or len(stats["tasks"]) < 2:
        return None
    conditions = list(stats["conditions"])
    colors = _palette(conditions)
    fig, ax = plt.subplots(figsize=(5.2, 3.4), layout="constrained")
    for c in conditions:
        curve = curves[c]
        ax.plot(curve["steps"], curve["iqm"], color=colors[c], label=_label(stats, c), lw=1.8)
        ax.fill_between(curve["steps"], curve["ci_low"], curve["ci_high"], color=colors[c], alpha=0.2, lw=0)
    _steps_axis(ax)
    ax.set_ylabel(f"IQM {_score_axis(stats)}")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return _save(fig, folder, "sample_efficiency",
                 f"Sample efficiency: IQM over all runs and tasks at each evaluation, {_ci_percent(stats)}% CIs.")


def interval_estimates(stats: dict[str, Any], folder: Path) -> Figure:
    conditions = list(stats["conditions"])
    colors = _palette(conditions)
    names = [n for n in ("iqm", "mean", "median", "optimality_gap") if n in stats["aggregates"][conditions[0]]]
    titles = {"iqm": "IQM", "mean": "Mean", "median": "Median", "optimality_gap": "Optimality gap"}
    fig, axes = plt.subplots(1, len(names), figsize=(3.2 * len(names), 0.45 * len(conditions) + 1.5),
                             squeeze=False, layout="constrained")
    for ax, name in zip(axes[0], names):
        for row, c in enumerate(conditions):
            interval = stats["aggregates"][c][name]
            ax.plot([interval["ci_low"], interval["ci_high"]], [row, row], color=colors[c], lw=6, alpha=0.6,
                    solid_capstyle="butt")
            ax.plot([interval["point"]], [row], marker="|", color="black", ms=14)
        ax.set_yticks(range(len(conditions)))
        ax.set_ylim(-0.6, len(conditions) - 0.4)
        ax.set_yticklabels([_label(stats, c) for c in conditions] if name == names[0] else [""] * len(conditions))
        ax.set_title(titles[name])
        ax.set_xlabel(_score_axis(stats))
        ax.grid(axis="x", alpha=0.3)
    return _save(fig, folder, "interval_estimates",
                 f"Aggregate {_score_axis(stats)} per condition: point estimate (black) and {_ci_percent(stats)}% "
                 "stratified bootstrap CI (bar).")


def probability_of_improvement(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    comparisons = stats.get("comparisons") or []
    if not comparisons:
        return None
    fig, ax = plt.subplots(figsize=(5.6, 0.5 * len(comparisons) + 1.3), layout="constrained")
    for row, pair in enumerate(comparisons):
        poi = pair["probability_of_improvement"]
        ax.plot([poi["ci_low"], poi["ci_high"]], [row, row], color="#4c72b0", lw=6, alpha=0.6, solid_capstyle="butt")
        ax.plot([poi["point"]], [row], marker="|", color="black", ms=14)
    ax.axvline(0.5, color="gray", ls="--", lw=1)
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.6, len(comparisons) - 0.4)
    ax.set_yticks(range(len(comparisons)))
    ax.set_yticklabels([f"P({_label(stats, p['x'])} > {_label(stats, p['y'])})" for p in comparisons])
    ax.set_xlabel("probability of improvement")
    ax.grid(axis="x", alpha=0.3)
    return _save(fig, folder, "probability_of_improvement",
                 f"Probability that a run of X beats a run of Y on the same task, averaged over tasks, with "
                 f"{_ci_percent(stats)}% CIs; 0.5 (dashed) means no difference.")


def performance_profile(stats: dict[str, Any], folder: Path) -> Figure:
    profile = stats["performance_profile"]
    conditions = list(stats["conditions"])
    colors = _palette(conditions)
    fig, ax = plt.subplots(figsize=(5.2, 3.4), layout="constrained")
    for c in conditions:
        curve = profile["conditions"][c]
        ax.plot(profile["taus"], curve["fraction"], color=colors[c], label=_label(stats, c), lw=1.8)
        ax.fill_between(profile["taus"], curve["ci_low"], curve["ci_high"], color=colors[c], alpha=0.2, lw=0)
    ax.set_xlabel(f"{_score_axis(stats)} τ")
    ax.set_ylabel("fraction of runs with score > τ")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return _save(fig, folder, "performance_profile",
                 f"Performance profile (score distribution over all runs and tasks) with {_ci_percent(stats)}% CIs.")


FIGURES_BY_KIND: dict[str, list[FigureFunction]] = {
    "rl": [learning_curves, sample_efficiency, interval_estimates, probability_of_improvement, performance_profile],
}


def draw_claim_figures(stats: dict[str, Any], folder: Path) -> list[Figure]:
    """Draw every figure the claim's kind has and write `index.json` (names and captions, in order)."""
    folder.mkdir(parents=True, exist_ok=True)
    figures = [f for draw in FIGURES_BY_KIND[stats["kind"]] if (f := draw(stats, folder)) is not None]
    (folder / INDEX_FILE).write_text(json.dumps([asdict(f) for f in figures], indent=2) + "\n", encoding="utf-8")
    return figures


def read_figure_index(folder: Path) -> list[Figure]:
    return [Figure(**item) for item in json.loads((folder / INDEX_FILE).read_text(encoding="utf-8"))]
