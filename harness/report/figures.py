"""Figures drawn from a claim's stats.json alone: learning curves with CI bands, interval estimates."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import seaborn as sns  # noqa: E402

LEARNING_CURVES, INTERVALS = "learning_curves.png", "intervals.png"
# Fixed metadata keeps the bytes of a figure a function of its data.
_PNG_METADATA = {"Software": None}


def _palette(conditions: list[str]) -> dict[str, Any]:
    return dict(zip(conditions, sns.color_palette("colorblind", len(conditions))))


def _save(fig: plt.Figure, path: Path) -> None:
    fig.savefig(path, dpi=120, bbox_inches="tight", metadata=_PNG_METADATA)
    plt.close(fig)


def draw_learning_curves(stats: dict[str, Any], path: Path) -> None:
    tasks, conditions = stats["tasks"], list(stats["conditions"])
    colors = _palette(conditions)
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.2 * len(tasks), 3.4), squeeze=False, layout="constrained")
    for ax, task in zip(axes[0], tasks):
        for c in conditions:
            curve = stats["curves"][c][task]
            label = stats["conditions"][c]["label"]
            ax.plot(curve["steps"], curve["iqm"], color=colors[c], label=label, lw=1.8)
            ax.fill_between(curve["steps"], curve["ci_low"], curve["ci_high"], color=colors[c], alpha=0.2, lw=0)
        ax.set_title(task)
        ax.set_xlabel("environment steps")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("evaluation return (IQM over seeds)")
    axes[0][-1].legend(loc="best", fontsize=8)
    fig.suptitle(f"{stats['claim']}: learning curves, {int(stats['confidence'] * 100)}% bootstrap CI", fontsize=10)
    _save(fig, path)


def draw_intervals(stats: dict[str, Any], path: Path) -> None:
    conditions = list(stats["conditions"])
    colors = _palette(conditions)
    names = ("iqm", "mean", "median")
    fig, axes = plt.subplots(1, len(names), figsize=(3.4 * len(names), 0.45 * len(conditions) + 1.5), squeeze=False,
                             layout="constrained")
    for ax, name in zip(axes[0], names):
        for row, c in enumerate(conditions):
            interval = stats["aggregates"][c][name]
            ax.plot([interval["ci_low"], interval["ci_high"]], [row, row], color=colors[c], lw=6, alpha=0.6,
                    solid_capstyle="butt")
            ax.plot([interval["point"]], [row], marker="|", color="black", ms=14)
        ax.set_yticks(range(len(conditions)))
        ax.set_ylim(-0.6, len(conditions) - 0.4)
        labels = [stats["conditions"][c]["label"] for c in conditions]
        ax.set_yticklabels(labels if name == names[0] else [""] * len(conditions))
        ax.set_title(name.upper() if name == "iqm" else name.capitalize())
        ax.set_xlabel("normalized score" if stats["normalized"] else stats["metric"])
        ax.grid(axis="x", alpha=0.3)
    fig.suptitle(f"{stats['claim']}: aggregate {stats['metric']} with {int(stats['confidence'] * 100)}% CIs",
                 fontsize=10)
    _save(fig, path)


def draw_claim_figures(stats: dict[str, Any], folder: Path) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    draw_learning_curves(stats, folder / LEARNING_CURVES)
    draw_intervals(stats, folder / INTERVALS)
    return [folder / LEARNING_CURVES, folder / INTERVALS]
