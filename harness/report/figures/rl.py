"""Figures of RL claims: learning curves, sample efficiency, aggregate intervals, probability of improvement,
performance profiles, multi-goal trajectories and shares, and the latent-space-policy figures."""

from __future__ import annotations

from pathlib import Path

from .common import (PAPER_CAPTION, Figure, band, cell_int, cell_interval, ci_percent, condition_label, palette,
                     save_figure,
                     score_axis, steps_axis, verdict_ci_percent, paper_lines)
import matplotlib.pyplot as plt
import numpy as np

from harness.report.numbers import interval
from harness.spec.env_ids import env_kwargs
from harness.analysis.stats_file import DataCondition, StatsFile


def _return_curves(stats: StatsFile, folder: Path, name: str, caption: str,
                   pretraining: DataCondition | None = None) -> Figure:
    """Evaluation return per task and condition; with `pretraining` (the data condition's curves) drawn first
    and every arm that builds on it shifted to start where it ended (an unaided arm starts at 0)."""
    tasks, conditions = stats.tasks, list(stats.conditions)
    assert stats.curves is not None  # the callers draw only claims whose agents train
    colors = palette(conditions)
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.4 * len(tasks), 3.4), squeeze=False, layout="constrained")
    drew_paper = False
    for ax, task in zip(axes[0], tasks):
        offset = 0
        if pretraining is not None:
            pre = pretraining.curves[task]
            band(ax, pre.steps, pre.iqm, pre.ci_low, pre.ci_high, "#444444", pretraining.label)
            offset = pre.steps[-1]
            ax.axvline(offset, color="#444444", lw=0.8, ls=":")
        for c in conditions:
            curve = stats.curves[c][task]
            shift = offset if pretraining is None or c in pretraining.readers else 0
            band(ax, [shift + s for s in curve.steps], curve.iqm, curve.ci_low, curve.ci_high,
                  colors[c], condition_label(stats, c))
        drew_paper |= paper_lines(ax, stats, task, colors)
        ax.set_title(task)
        steps_axis(ax)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("evaluation return")
    axes[0][-1].legend(loc="best", fontsize=8)
    return save_figure(fig, folder, name, f"{caption} {PAPER_CAPTION}" if drew_paper else caption)


def learning_curves(stats: StatsFile, folder: Path) -> Figure:
    return _return_curves(stats, folder, "learning_curves", "Evaluation return per task: IQM over seeds with "
                          f"{ci_percent(stats)}% stratified bootstrap CIs.")


def sample_efficiency(stats: StatsFile, folder: Path) -> Figure | None:
    curves = stats.sample_efficiency
    if not curves or len(stats.tasks) < 2:
        return None
    conditions = list(stats.conditions)
    colors = palette(conditions)
    fig, ax = plt.subplots(figsize=(5.2, 3.4), layout="constrained")
    for c in conditions:
        curve = curves[c]
        band(ax, curve.steps, curve.iqm, curve.ci_low, curve.ci_high, colors[c], condition_label(stats, c))
    steps_axis(ax)
    ax.set_ylabel(f"IQM {score_axis(stats)}")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return save_figure(fig, folder, "sample_efficiency",
                 f"Sample efficiency: IQM over all runs and tasks at each evaluation, {ci_percent(stats)}% CIs.")


def interval_estimates(stats: StatsFile, folder: Path) -> Figure:
    conditions = list(stats.conditions)
    colors = palette(conditions)
    names = [n for n in ("iqm", "mean", "median", "optimality_gap") if n in stats.aggregates[conditions[0]]]
    titles = {"iqm": "IQM", "mean": "Mean", "median": "Median", "optimality_gap": "Optimality gap"}
    fig, axes = plt.subplots(1, len(names), figsize=(3.2 * len(names), 0.45 * len(conditions) + 1.5),
                             squeeze=False, layout="constrained")
    for ax, name in zip(axes[0], names):
        for row, c in enumerate(conditions):
            estimate = stats.aggregates[c][name]
            ax.plot([estimate.ci_low, estimate.ci_high], [row, row], color=colors[c], lw=6, alpha=0.6,
                    solid_capstyle="butt")
            ax.plot([estimate.point], [row], marker="|", color="black", ms=14)
        ax.set_yticks(range(len(conditions)))
        ax.set_ylim(-0.6, len(conditions) - 0.4)
        labels = [condition_label(stats, c) for c in conditions]
        ax.set_yticklabels(labels if name == names[0] else [""] * len(conditions))
        ax.set_title(titles[name])
        ax.set_xlabel(score_axis(stats))
        ax.grid(axis="x", alpha=0.3)
    return save_figure(fig, folder, "interval_estimates",
                 f"Aggregate {score_axis(stats)} per condition: point estimate (black) and {ci_percent(stats)}% "
                 "stratified bootstrap CI (bar).")


def probability_of_improvement(stats: StatsFile, folder: Path) -> Figure | None:
    comparisons = stats.comparisons
    if not comparisons:
        return None
    fig, ax = plt.subplots(figsize=(6.4, 0.5 * len(comparisons) + 1.3), layout="constrained")
    for row, pair in enumerate(comparisons):
        poi = pair.probability_of_improvement
        ax.plot([poi.ci_low, poi.ci_high], [row, row], color="#4c72b0", lw=6, alpha=0.6, solid_capstyle="butt")
        # A dot, not a tick: at P = 0 or 1 with a zero-width interval the bar vanishes and a tick sits on the frame.
        ax.plot([poi.point], [row], marker="o", color="black", ms=5, clip_on=False, zorder=3)
        ax.annotate(interval(poi), (1.02, row), xycoords=("axes fraction", "data"), va="center", fontsize=7.5,
                    annotation_clip=False)
    ax.axvline(0.5, color="gray", ls="--", lw=1)
    ax.set_xlim(-0.02, 1.02)
    ax.set_ylim(-0.6, len(comparisons) - 0.4)
    ax.set_yticks(range(len(comparisons)))
    ax.set_yticklabels([f"P({condition_label(stats, p.x)} > {condition_label(stats, p.y)})" for p in comparisons])
    ax.set_xlabel("probability of improvement")
    ax.grid(axis="x", alpha=0.3)
    return save_figure(fig, folder, "probability_of_improvement",
                 f"Probability that a run of X beats a run of Y on the same task, averaged over tasks, with "
                 f"{verdict_ci_percent(stats)}% CIs; 0.5 (dashed) means no difference.")


def performance_profile(stats: StatsFile, folder: Path) -> Figure:
    profile = stats.performance_profile
    assert profile is not None  # drawn only for claims whose agents train
    conditions = list(stats.conditions)
    colors = palette(conditions)
    fig, ax = plt.subplots(figsize=(5.2, 3.4), layout="constrained")
    for c in conditions:
        curve = profile.conditions[c]
        ax.plot(profile.taus, curve.fraction, color=colors[c], label=condition_label(stats, c), lw=1.8)
        ax.fill_between(profile.taus, curve.ci_low, curve.ci_high, color=colors[c], alpha=0.2, lw=0)
    ax.set_xlabel(f"{score_axis(stats)} τ")
    ax.set_ylabel("fraction of runs with score > τ")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return save_figure(fig, folder, "performance_profile",
                 f"Performance profile (score distribution over all runs and tasks) with {ci_percent(stats)}% CIs.")


# -- Multi-goal ------------------------------------------------------------------------------------------


def goal_trajectories(stats: StatsFile, folder: Path) -> Figure | None:
    tables = stats.tables.get("trajectories")
    if not tables:
        return None
    from harness.envs.multigoal import BOUND, GOALS

    tasks, conditions = list(tables), list(stats.conditions)
    goals_by_task = {t: GOALS[str(env_kwargs(t)["goals"])] for t in tasks}
    fig, axes = plt.subplots(len(tasks), len(conditions), figsize=(3.4 * len(conditions), 3.4 * len(tasks)),
                             squeeze=False, layout="constrained")
    grid = np.linspace(-BOUND, BOUND, 141)
    xx, yy = np.meshgrid(grid, grid)
    for row, task in enumerate(tasks):
        goals = goals_by_task[task]
        cost = np.min([(xx - gx) ** 2 + (yy - gy) ** 2 for gx, gy in goals], axis=0)
        for col, c in enumerate(conditions):
            ax = axes[row][col]
            ax.contour(xx, yy, cost, levels=12, cmap="Greys", linewidths=0.6)
            points = tables[task][c]
            for episode in sorted({str(p["episode"]) for p in points}, key=int):
                path = [p for p in points if str(p["episode"]) == episode]
                ax.plot([p["x"] for p in path], [p["y"] for p in path], lw=0.8, color="#1f77b4", alpha=0.7)
            ax.scatter(goals[:, 0], goals[:, 1], color="red", s=30, zorder=3)
            ax.set_xlim(-BOUND, BOUND)
            ax.set_ylim(-BOUND, BOUND)
            ax.set_aspect("equal")
            ax.set_title(f"{condition_label(stats, c)}\n{task}", fontsize=8)
    return save_figure(fig, folder, "goal_trajectories",
                 "Rollouts of the stochastic policy (seed 0, the first 30 analysis episodes) over the cost "
                 "landscape (contours: squared distance to the nearest goal; red: goals).")


def goal_shares(stats: StatsFile, folder: Path) -> Figure | None:
    tables = stats.tables.get("goal_hits")
    if not tables:
        return None
    tasks, conditions = list(tables), list(stats.conditions)
    colors = palette(conditions)
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.4 * len(tasks), 3.2), squeeze=False, layout="constrained")
    for ax, task in zip(axes[0], tasks):
        for offset, c in enumerate(conditions):
            rows = tables[task][c]
            x = np.arange(len(rows)) + (offset - (len(conditions) - 1) / 2) * 0.25
            shares = [cell_interval(r, "share") for r in rows]
            point = np.array([s.point for s in shares])
            low = np.array([s.ci_low for s in shares])
            high = np.array([s.ci_high for s in shares])
            ax.bar(x, point, width=0.24, color=colors[c], label=condition_label(stats, c))
            ax.errorbar(x, point, yerr=[point - low, high - point], fmt="none", color="black", capsize=2)
        ax.set_xticks(np.arange(len(tables[task][conditions[0]])))
        ax.set_xticklabels([f"goal {r['goal']}" for r in tables[task][conditions[0]]])
        ax.set_ylabel("share of episodes")
        ax.set_title(task)
        ax.grid(axis="y", alpha=0.3)
    axes[0][-1].legend(loc="best", fontsize=8)
    return save_figure(fig, folder, "goal_shares",
                 f"Share of analysis episodes ending at each goal, mean over seeds with {ci_percent(stats)}% CIs.")


# -- Latent space policies ----------------------------------------------------------------------------------


def pretrained_then_arms(stats: StatsFile, folder: Path) -> Figure | None:
    """The LSP report's Fig. 8: the pretraining run, then each arm's curve from where the pretraining ended."""
    data = stats.data_condition
    if data is None or stats.curves is None:
        return None
    return _return_curves(
        stats, folder, "pretrained_then_arms",
        f"The pretraining run ({data.label}, grey), then each arm that builds on it from the step it ended "
        f"(dotted): those arms' total budgets are equal; an unaided arm starts at 0. IQM over seeds with "
        f"{ci_percent(stats)}% CIs (the report's Fig. 8).", data)


HEADING_MODE_TITLES = {"resampled": "h redrawn every step", "fixed": "h fixed per episode",
                       "deterministic": "evaluation action"}


def heading_polar(stats: StatsFile, folder: Path) -> Figure | None:
    """Where the rollouts go: one polar panel per (training seed, sampling mode), a dot per rollout at its
    heading and distance (the LSP report's Fig. 4 as numbers)."""
    tables = stats.tables.get("headings")
    if not tables:
        return None
    task = next(iter(tables))
    condition = next(iter(tables[task]))
    from harness.statistics.circular import mean_resultant_length
    from harness.envs.ant_directions import MIN_DISTANCE

    rows = tables[task][condition]
    seeds = sorted({cell_int(r, "seed") for r in rows})
    modes = [m for m in HEADING_MODE_TITLES if any(r["mode"] == m for r in rows)]
    fig = plt.figure(figsize=(1.44 * len(seeds), 1.9 * len(modes)), layout="constrained")
    # A row per sampling mode, titled once, instead of the mode repeated over every narrow panel.
    row_figures = fig.subfigures(len(modes), 1, squeeze=False)
    assert isinstance(row_figures, np.ndarray)  # squeeze=False: always the grid
    for i, (mode, row_figure) in enumerate(zip(modes, row_figures[:, 0])):
        row_figure.suptitle(HEADING_MODE_TITLES[mode], fontsize=8, fontweight="bold")
        axes = row_figure.subplots(1, len(seeds), subplot_kw={"projection": "polar"}, squeeze=False)[0]
        for j, (ax, seed) in enumerate(zip(axes, seeds)):
            points = [r for r in rows if r["mode"] == mode and cell_int(r, "seed") == seed]
            dx, dy = np.array([p["dx"] for p in points]), np.array([p["dy"] for p in points])
            heading, distance = np.arctan2(dy, dx), np.hypot(dx, dy)
            ax.scatter(heading, distance, s=5, color="#1f77b4", alpha=0.7)
            ax.set_yticklabels([])
            ax.set_xticklabels([])  # angles run counter-clockwise from +x (the caption says so)
            moved = distance >= MIN_DISTANCE
            r = mean_resultant_length(heading[moved])
            reach = float(distance.max()) if len(distance) else 0.0
            seed_line = f"seed {seed}\n" if i == 0 else ""
            ax.set_title(f"{seed_line}R-bar {r:.2f}, {moved.mean():.0%} moved\nrim {reach:.1f} m", fontsize=7)
    r_bar = stats.scalars.get("mean_resultant_length_fixed", {}).get(condition, {}).get(task)
    note = f" Mean R-bar (h fixed) over seeds: {r_bar.point:.2f}." if r_bar else ""
    return save_figure(fig, folder, "heading_polar",
                 "Headings of final - initial torso position, one dot per rollout (radius: distance travelled, the "
                 "rim the farthest; angles counter-clockwise from +x), per training seed (columns) and latent "
                 "sampling mode (rows); R-bar over the rollouts that moved 1 m."
                 f"{note}")
