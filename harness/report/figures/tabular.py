"""Figures of the tabular lemma (LSP report Sec. 3.5): success probability against Lemma 1's bound."""

from __future__ import annotations

from pathlib import Path

from .common import Figure, cell_int, cell_interval, ci_percent, save_figure
import matplotlib.pyplot as plt
import numpy as np

from harness.analysis.stats_file import StatsFile


# -- The tabular lemma (LSP report Sec. 3.5) ------------------------------------------------------------------

_TABULAR_LINES = (
    # (table column, label, colour, style): the exact probability is the reference, the bounds are claims about it.
    ("exact_success", "exact P(derived = pi* on reachable states)", "black", "-"),
    ("empirical_success", "MC Q-learning, measured", "#0173b2", "o"),
    ("exact_success_all_states", "exact P(derived = pi* on all N states)", "0.55", "-"),
    ("corrected_bound", "corrected bound (visit probabilities)", "#029e73", "--"),
    ("stated_bound_reachable", "stated bound, Eq. 13 p, reachable states", "#d55e00", ":"),
    ("stated_bound", "stated bound, Eq. 13 p, all N states", "#cc78bc", "-."),
)
_TABULAR_YLIM = (-0.05, 1.05)


def tabular_bounds(stats: StatsFile, folder: Path) -> Figure | None:
    """Success probability vs D per task, with Lemma 1's bound as stated and corrected; bounds leaving [0, 1] are
    clipped to the axis and marked there (the stated one alternates sign with D where p(s) > 1)."""
    tables = stats.tables.get("tabular_bounds")
    if not tables:
        return None
    tasks = list(tables)
    condition = next(iter(tables[tasks[0]]))
    fig, axes = plt.subplots(1, len(tasks), figsize=(5.2 * len(tasks), 3.8), squeeze=False, layout="constrained")
    clipped_any = False
    for ax, task in zip(axes[0], tasks):
        rows = tables[task][condition]
        episodes = [cell_int(r, "episodes") for r in rows]
        for column, label, color, style in _TABULAR_LINES:
            cells = [cell_interval(r, column) for r in rows]
            point = np.array([c.point for c in cells])
            if style == "o":
                low, high = np.array([c.ci_low for c in cells]), np.array([c.ci_high for c in cells])
                ax.errorbar(episodes, point, yerr=[point - low, high - point], fmt="o", ms=4, color=color,
                            label=label, capsize=2, zorder=3)
                continue
            shown = np.clip(point, *_TABULAR_YLIM)
            ax.plot(episodes, shown, style, color=color, label=label, lw=1.6)
            outside = (point > 1) | (point < 0)
            if outside.any() and column.startswith("stated"):
                clipped_any = True
                ax.scatter(np.array(episodes)[point > 1], shown[point > 1], marker="^", color=color, s=30, zorder=4)
                ax.scatter(np.array(episodes)[point < 0], shown[point < 0], marker="v", color=color, s=30, zorder=4)
        ax.axhspan(1, _TABULAR_YLIM[1], color="0.9", zorder=0)
        ax.axhspan(_TABULAR_YLIM[0], 0, color="0.9", zorder=0)
        ax.set_ylim(*_TABULAR_YLIM)
        ax.set_xlabel("D, episodes of pi*")
        ax.set_title(task, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("probability (mean over MDPs and seeds)")
    axes[0][-1].legend(loc="lower right", fontsize=7)
    note = (" Triangles: a stated bound outside [0, 1], drawn at the axis edge (up: above 1, not a probability; "
            "down: below 0, vacuous)." if clipped_any else "")
    return save_figure(fig, folder, "tabular_bounds",
                 "Lemma 1 (LSP report Sec. 3.5): the exact probability that Monte-Carlo Q-learning from D episodes "
                 "of pi* derives pi* on every reachable state (black), the measured success rate of the "
                 f"implementation ({ci_percent(stats)}% CIs over seeds), and the bound: corrected (visit "
                 "probabilities over reachable states) and as stated (Eq. 13's expected visit counts, over the "
                 "reachable states and over all N states; success on all N states is 0 unless pi* reaches every "
                 "state). Means over each run's random MDPs, then over seeds; y-axis clipped to [-0.05, 1.05]."
                 + note)
