"""Training diagnostics as small multiples: per task a row, per value a panel, one thin line per seed."""

from __future__ import annotations

from pathlib import Path

from .common import Figure, palette, save_figure, steps_axis
import matplotlib.pyplot as plt

from harness.run.diagnostics import VALUES
from harness.analysis.stats_file import StatsFile

TITLES = {"critic_loss": "critic loss", "actor_loss": "actor loss", "alpha": "temperature α",
          "entropy": "policy entropy (nats)", "mean_q": "mean Q(s, a)"}
POSITIVE = {"critic_loss", "alpha"}  # drawn on a log axis: they span decades while training


def _condition_label(stats: StatsFile, condition: str) -> str:
    if condition in stats.conditions:
        return stats.conditions[condition].label
    data = stats.data_condition
    return data.label if data is not None and data.name == condition else condition


def training_diagnostics(stats: StatsFile, folder: Path) -> Figure | None:
    pooled = stats.training_diagnostics
    if pooled is None:
        return None
    by_condition = pooled.by_condition
    conditions = list(by_condition)
    tasks = sorted({task for by_task in by_condition.values() for task in by_task})
    names = [n for n in VALUES if any(getattr(entry, n) is not None for by_task in by_condition.values()
                                      for entry in by_task.values())]
    colors = palette(conditions)
    fig, axes = plt.subplots(len(tasks), len(names), figsize=(2.5 * len(names), 1.9 * len(tasks) + 0.6),
                             squeeze=False, layout="constrained")
    for row, task in zip(axes, tasks):
        for ax, name in zip(row, names):
            for condition in conditions:
                entry = by_condition[condition].get(task)
                if entry is None:
                    continue
                for k, series in enumerate(getattr(entry, name) or []):
                    ax.plot(entry.steps, [float("nan") if v is None else v for v in series], lw=0.9,
                            alpha=0.75, color=colors[condition],
                            label=_condition_label(stats, condition) if k == 0 else None)
            if name in POSITIVE and ax.has_data() and all(y > 0 for line in ax.get_lines() for y in line.get_ydata()
                                                           if y == y):
                ax.set_yscale("log")
            ax.set_title(f"{TITLES[name]}" + (f" · {task}" if len(tasks) > 1 else ""), fontsize=8)
            ax.tick_params(labelsize=7)
            steps_axis(ax)
            ax.xaxis.label.set_size(7)
            ax.grid(alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside upper center", ncols=min(len(labels), 5), fontsize=8)
    caption = ("Training diagnostics at each evaluation: the mean over the gradient updates since the previous "
               "one, one line per seed. Entropy is the batch estimate −E[log π(a|s)]; SB3 reports no entropy or "
               "Q, and its losses are its last update phase's.")
    if pooled.diverged:
        caption += " Diverged: " + "; ".join(pooled.diverged) + "."
    return save_figure(fig, folder, "training_diagnostics", caption)
