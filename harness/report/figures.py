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
import numpy as np  # noqa: E402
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


INTERVAL_KEYS = ("point", "ci_low", "ci_high")


def _band(ax: plt.Axes, x: list[Any], point: list[float], low: list[float], high: list[float], color: Any,
          label: str, marker: Optional[str] = None) -> None:
    """A point estimate as a line over its confidence band."""
    ax.plot(x, point, color=color, label=label, lw=1.8, marker=marker)
    ax.fill_between(x, low, high, color=color, alpha=0.2, lw=0)


def _ci_percent(stats: dict[str, Any]) -> int:
    return int(round(stats["confidence"] * 100))


def _verdict_ci_percent(stats: dict[str, Any]) -> str:
    """The confidence of the intervals rules read (Student-t, P(improvement)), e.g. "95" or "98.3"."""
    return f"{100 * stats.get('verdict_confidence', stats['confidence']):.3g}"


def _score_axis(stats: dict[str, Any]) -> str:
    return "normalized score" if stats["normalized"] else stats["metric"].replace("_", " ")


def _return_curves(stats: dict[str, Any], folder: Path, name: str, caption: str,
                   pretraining: Optional[dict[str, Any]] = None) -> Figure:
    """Evaluation return per task and condition; with `pretraining` (the data condition's curves) drawn first
    and every arm that builds on it shifted to start where it ended (an unaided arm starts at 0)."""
    tasks, conditions = stats["tasks"], list(stats["conditions"])
    colors = _palette(conditions)
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.4 * len(tasks), 3.4), squeeze=False, layout="constrained")
    for ax, task in zip(axes[0], tasks):
        offset = 0
        if pretraining is not None:
            pre = pretraining["curves"][task]
            _band(ax, pre["steps"], pre["iqm"], pre["ci_low"], pre["ci_high"], "#444444", pretraining["label"])
            offset = pre["steps"][-1]
            ax.axvline(offset, color="#444444", lw=0.8, ls=":")
        for c in conditions:
            curve = stats["curves"][c][task]
            shift = offset if pretraining is None or c in pretraining.get("readers", conditions) else 0
            _band(ax, [shift + s for s in curve["steps"]], curve["iqm"], curve["ci_low"], curve["ci_high"],
                  colors[c], _label(stats, c))
        ax.set_title(task)
        _steps_axis(ax)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("evaluation return")
    axes[0][-1].legend(loc="best", fontsize=8)
    return _save(fig, folder, name, caption)


def learning_curves(stats: dict[str, Any], folder: Path) -> Figure:
    return _return_curves(stats, folder, "learning_curves", "Evaluation return per task: IQM over seeds with "
                          f"{_ci_percent(stats)}% stratified bootstrap CIs.")


def sample_efficiency(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    curves = stats.get("sample_efficiency")
    if not curves or len(stats["tasks"]) < 2:
        return None
    conditions = list(stats["conditions"])
    colors = _palette(conditions)
    fig, ax = plt.subplots(figsize=(5.2, 3.4), layout="constrained")
    for c in conditions:
        curve = curves[c]
        _band(ax, curve["steps"], curve["iqm"], curve["ci_low"], curve["ci_high"], colors[c], _label(stats, c))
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
                 f"{_verdict_ci_percent(stats)}% CIs; 0.5 (dashed) means no difference.")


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




# -- entropy estimation --------------------------------------------------------------------------------------


def _headline_rows(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The rows of each run's headline estimator (the one behind its scalars)."""
    return [r for r in rows if r["headline"]["point"] > 0.5]


def entropy_estimates(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    tables = stats.get("tables", {}).get("entropy")
    if not tables:
        return None
    conditions = list(stats["conditions"])
    colors = _palette(conditions)
    studies = list(tables)
    fig, axes = plt.subplots(len(studies), 1, figsize=(11, 3.1 * len(studies)), squeeze=False, layout="constrained")
    for ax, study in zip(axes[:, 0], studies):
        settings = None
        for offset, c in enumerate(conditions):
            rows = _headline_rows(tables[study][c])
            settings = [r["setting"] for r in rows]
            x = np.arange(len(rows)) + (offset - (len(conditions) - 1) / 2) * 0.12
            point = np.array([r["estimate"]["point"] for r in rows])
            low = np.array([r["estimate"]["ci_low"] for r in rows])
            high = np.array([r["estimate"]["ci_high"] for r in rows])
            ax.errorbar(x, point, yerr=[point - low, high - point], fmt="o", ms=4, color=colors[c],
                        label=_label(stats, c), capsize=2)
        truth_rows = _headline_rows(tables[study][conditions[0]])
        ax.scatter(np.arange(len(truth_rows)), [r["truth"]["point"] for r in truth_rows], marker="_", s=600,
                   color="black", label="ground truth", zorder=3)
        ax.set_xticks(np.arange(len(settings)))
        ax.set_xticklabels(settings, rotation=30 if len(settings) > 6 else 0, ha="right" if len(settings) > 6 else "center",
                           fontsize=7)
        ax.set_ylabel("entropy (nats)")
        ax.set_title(study)
        ax.set_yscale("symlog", linthresh=10)
        ax.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.grid(alpha=0.3)
    axes[0][0].legend(loc="best", fontsize=8)
    return _save(fig, folder, "entropy_estimates",
                 "Each sampler's entropy estimate (its headline estimator: the authors' closed form for SVGD, the "
                 "first-order change of variables for the others), mean over seeds with "
                 f"{_ci_percent(stats)}% bootstrap CIs, against the "
                 "ground truth (black); symmetric-log axis.")


def entropy_by_step(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    """Per start: each sampler's estimate at every step of a continued trajectory (top) and how far its
    particles moved in that step (bottom, log scale)."""
    tables = stats.get("tables", {}).get("entropy_steps")
    if not tables:
        return None
    conditions = list(stats["conditions"])
    colors = _palette(conditions)
    study = next(iter(tables))
    settings = list(dict.fromkeys(r["setting"] for r in tables[study][conditions[0]]))
    fig, axes = plt.subplots(2, len(settings), figsize=(5.5 * len(settings), 6.4), squeeze=False, sharex=True,
                             layout="constrained")
    for column, setting in enumerate(settings):
        top, bottom = axes[0, column], axes[1, column]
        for c in conditions:
            rows = [r for r in tables[study][c] if r["setting"] == setting]
            steps = [int(r["step"]) for r in rows]
            for ax, value in ((top, "estimate"), (bottom, "movement")):
                _band(ax, steps, [r[value]["point"] for r in rows], [r[value]["ci_low"] for r in rows],
                      [r[value]["ci_high"] for r in rows], colors[c], _label(stats, c))
        top.axhline(rows[0]["truth"]["point"], color="black", linestyle="--", linewidth=1, label="ground truth")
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
    return _save(fig, folder, "entropy_by_step",
                 "Each sampler's headline entropy estimate along a trajectory continued to "
                 f"{len(steps)} steps from each start of the paper's Gaussian (top, a symmetric-log axis, linear within "
                 "±10 nats, hence the bend at -10; dashed: the truth), and the "
                 "mean distance its particles moved in each step (bottom, log scale); means over seeds with "
                 f"{_ci_percent(stats)}% CIs. The judged estimates are read at each sampler's own step count "
                 "(SVGD 30 from the wide start, 100 from the far one). An estimate that keeps changing once the "
                 "particles have stopped moving is no longer tracking their distribution.")


def svgd_estimators(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    tables = stats.get("tables", {}).get("entropy")
    svgd = [c for c, info in stats["conditions"].items() if info["algorithm"] == "svgd_sampler"]
    if not tables or not svgd:
        return None
    condition = svgd[0]
    studies = [s for s in ("entropy-gaussian", "entropy-particles-steps", "entropy-dimension") if s in tables]
    estimators = ["authors", "mean_field", "jacobian", "exact"]
    colors = dict(zip(estimators, sns.color_palette("colorblind", len(estimators))))
    fig, axes = plt.subplots(1, len(studies), figsize=(4.6 * len(studies), 3.6), squeeze=False, layout="constrained")
    for ax, study in zip(axes[0], studies):
        rows = tables[study][condition]
        settings = list(dict.fromkeys(r["setting"] for r in rows))
        for offset, estimator in enumerate(estimators):
            chosen = [next(r for r in rows if r["setting"] == s and r["estimator"] == estimator) for s in settings]
            x = np.arange(len(settings)) + (offset - 1.5) * 0.15
            point = np.array([r["estimate"]["point"] for r in chosen])
            low = np.array([r["estimate"]["ci_low"] for r in chosen])
            high = np.array([r["estimate"]["ci_high"] for r in chosen])
            ax.errorbar(x, point, yerr=[point - low, high - point], fmt="o", ms=4, color=colors[estimator],
                        label=estimator, capsize=2)
        truth = [next(r for r in rows if r["setting"] == s)["truth"]["point"] for s in settings]
        ax.scatter(np.arange(len(settings)), truth, marker="_", s=600, color="black", label="ground truth", zorder=3)
        ax.set_xticks(np.arange(len(settings)))
        ax.set_xticklabels(settings, rotation=20, ha="right", fontsize=7)
        ax.set_title(f"{study} ({_label(stats, condition)})", fontsize=9)
        ax.set_yscale("symlog", linthresh=10)
        ax.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("entropy (nats)")
    axes[0][0].legend(loc="best", fontsize=7)
    return _save(fig, folder, "svgd_estimators",
                 "SVGD's four estimates on the same trajectories: the authors' closed form (j != i over m - 1), the "
                 "mean-field form, the finite-particle Jacobian trace, and the exact per-particle log-determinant.")


def scalar_intervals(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    """The claim's metric per condition and task, mean over seeds with CIs (non-RL kinds)."""
    scalar = stats["scalars"].get(stats["metric"])
    if not scalar:
        return None
    conditions = list(stats["conditions"])
    colors = _palette(conditions)
    tasks = [task for task in next(iter(scalar.values()))]
    fig, ax = plt.subplots(figsize=(1.6 * len(tasks) * len(conditions) / 2 + 3, 3.4), layout="constrained")
    for offset, c in enumerate(conditions):
        values = [scalar[c][t] for t in tasks]
        x = np.arange(len(tasks)) + (offset - (len(conditions) - 1) / 2) * 0.15
        point = np.array([v["point"] for v in values])
        ax.errorbar(x, point, yerr=[point - [v["ci_low"] for v in values], [v["ci_high"] for v in values] - point],
                    fmt="o", color=colors[c], label=_label(stats, c), capsize=3)
    ax.set_xticks(np.arange(len(tasks)))
    ax.set_xticklabels(tasks, fontsize=8)
    ax.set_ylabel(stats["metric"].replace("_", " "))
    ax.set_yscale("symlog", linthresh=1)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return _save(fig, folder, "metric_by_task",
                 f"{stats['metric'].replace('_', ' ')} per condition and task: mean over seeds with "
                 f"{_ci_percent(stats)}% bootstrap CIs (symmetric-log axis).")


# -- Multi-goal ------------------------------------------------------------------------------------------


def goal_trajectories(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    tables = stats.get("tables", {}).get("trajectories")
    if not tables:
        return None
    from harness.envs.multigoal import BOUND, GOALS

    tasks, conditions = list(tables), list(stats["conditions"])
    goals_by_task = {t: GOALS["asymmetric" if "asymmetric" in t else "symmetric"] for t in tasks}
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
            for episode in sorted({p["episode"] for p in points}, key=int):
                path = [p for p in points if p["episode"] == episode]
                ax.plot([p["x"] for p in path], [p["y"] for p in path], lw=0.8, color="#1f77b4", alpha=0.7)
            ax.scatter(goals[:, 0], goals[:, 1], color="red", s=30, zorder=3)
            ax.set_xlim(-BOUND, BOUND)
            ax.set_ylim(-BOUND, BOUND)
            ax.set_aspect("equal")
            ax.set_title(f"{_label(stats, c)} — {task}", fontsize=8)
    return _save(fig, folder, "goal_trajectories",
                 "Rollouts of the stochastic policy (seed 0, the first 30 analysis episodes) over the cost "
                 "landscape (contours: squared distance to the nearest goal; red: goals).")


def goal_shares(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    tables = stats.get("tables", {}).get("goal_hits")
    if not tables:
        return None
    tasks, conditions = list(tables), list(stats["conditions"])
    colors = _palette(conditions)
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.4 * len(tasks), 3.2), squeeze=False, layout="constrained")
    for ax, task in zip(axes[0], tasks):
        for offset, c in enumerate(conditions):
            rows = tables[task][c]
            x = np.arange(len(rows)) + (offset - (len(conditions) - 1) / 2) * 0.25
            point = np.array([r["share"]["point"] for r in rows])
            low = np.array([r["share"]["ci_low"] for r in rows])
            high = np.array([r["share"]["ci_high"] for r in rows])
            ax.bar(x, point, width=0.24, color=colors[c], label=_label(stats, c))
            ax.errorbar(x, point, yerr=[point - low, high - point], fmt="none", color="black", capsize=2)
        ax.set_xticks(np.arange(len(tables[task][conditions[0]])))
        ax.set_xticklabels([f"goal {r['goal']}" for r in tables[task][conditions[0]]])
        ax.set_ylabel("share of episodes")
        ax.set_title(task)
        ax.grid(axis="y", alpha=0.3)
    axes[0][-1].legend(loc="best", fontsize=8)
    return _save(fig, folder, "goal_shares",
                 f"Share of analysis episodes ending at each goal, mean over seeds with {_ci_percent(stats)}% CIs.")

# -- model learning (VAML) --------------------------------------------------------------------------------


def _width_of_slug(slug: str) -> int:
    """`vaml-artificial-h512` -> 512 (the x axis of the model-learning figures)."""
    return int(slug.rsplit("-h", 1)[1])


def _by_width(values: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(widths, point, ci_low, ci_high) of one condition's per-task intervals, sorted by width."""
    slugs = sorted(values, key=_width_of_slug)
    return (np.array([_width_of_slug(s) for s in slugs]), np.array([values[s]["point"] for s in slugs]),
            np.array([values[s]["ci_low"] for s in slugs]), np.array([values[s]["ci_high"] for s in slugs]))


def _width_errorbars(ax: plt.Axes, values: dict[str, Any], color: Any, label: str, linestyle: str = "-",
                     shift: float = 0.0) -> None:
    """One condition's per-width intervals as error bars; `shift` moves them sideways (x is log2)."""
    widths, point, low, high = _by_width(values)
    ax.errorbar(widths * 2 ** shift, point, yerr=[point - low, high - point], marker="o", ms=4, ls=linestyle,
                capsize=3, color=color, label=label)


def _width_axis(ax: plt.Axes) -> None:
    ax.set_xscale("log", base=2)
    ax.set_xlabel("hidden width h of the true dynamics")
    ax.grid(alpha=0.3)


def _width_lines(ax: plt.Axes, stats: dict[str, Any], scalar: str, colors: dict[str, Any]) -> None:
    for offset, c in enumerate(stats["conditions"]):
        # Conditions side by side at each width, so overlapping bars stay readable.
        _width_errorbars(ax, stats["scalars"][scalar][c], colors[c], _label(stats, c),
                         shift=(offset - (len(stats["conditions"]) - 1) / 2) * 0.06)
    _width_axis(ax)


def value_aware_error_by_width(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    scalars = stats.get("scalars", {})
    names = ["value_aware_error_realizable", "value_aware_error_unrealizable"]
    if not all(n in scalars for n in names):
        return None
    colors = _palette(list(stats["conditions"]))
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 3.6), sharey=True, squeeze=False, layout="constrained")
    for ax, name, title in zip(axes[0], names, ("realizable", "unrealizable")):
        _width_lines(ax, stats, name, colors)
        if "value_aware_error_true" in scalars:
            first = next(iter(stats["conditions"]))
            widths, point, _, _ = _by_width(scalars["value_aware_error_true"][first])
            ax.plot(widths, point, color="black", ls=":", marker="x", lw=1.2, label="true dynamics (noise floor)")
        ax.set_title(title)
        ax.set_yscale("log")
    axes[0][0].set_ylabel("test value-aware error (Eq. 8)")
    axes[0][1].legend(loc="best", fontsize=8)
    return _save(fig, folder, "value_aware_error_by_width",
                 f"Test value-aware error against the true dynamics' width, one panel per realizability (the "
                 f"report's Fig. 1): mean over seeds with {_ci_percent(stats)}% bootstrap CIs (bars), log axis. "
                 "Look for a VAML line below MLE's with bands apart at every width (a clear, consistent advantage) "
                 "versus overlapping bands; the dotted line is the true model's error, the floor no model can beat "
                 "except by chance.")


def nll_gap_by_width(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    scalars = stats.get("scalars", {})
    if not all(n in scalars for n in ("nll_realizable", "nll_unrealizable")):
        return None
    conditions = list(stats["conditions"])
    colors = _palette(conditions)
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
        ax.set_title(_label(stats, c), fontsize=9)
    axes[0][0].set_ylabel("test NLL (nats per transition)")
    axes[0][0].legend(loc="best", fontsize=8)
    return _save(fig, folder, "nll_gap_by_width",
                 f"Test NLL of the realizable (solid) and unrealizable (dashed) model per condition, mean over seeds "
                 f"with {_ci_percent(stats)}% CIs, symmetric-log axis. The realizable/unrealizable split is real only "
                 "where the dashed line sits above the solid one (nll_gap > 0); the dotted line is the true "
                 "dynamics' NLL.")


def predicted_std_by_width(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    scalars = stats.get("scalars", {})
    names = ["mean_std_realizable", "mean_std_unrealizable"]
    if not all(n in scalars for n in names):
        return None
    colors = _palette(list(stats["conditions"]))
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 3.4), sharey=True, squeeze=False, layout="constrained")
    for ax, name, title in zip(axes[0], names, ("realizable", "unrealizable")):
        _width_lines(ax, stats, name, colors)
        if "mean_std_true" in scalars:
            widths, point, _, _ = _by_width(scalars["mean_std_true"][next(iter(stats["conditions"]))])
            ax.plot(widths, point, color="black", ls=":", marker="x", lw=1.2, label="true dynamics")
        ax.set_yscale("log")
        ax.set_title(title)
    axes[0][0].set_ylabel("mean predicted std on test")
    axes[0][1].legend(loc="best", fontsize=8)
    return _save(fig, folder, "predicted_std_by_width",
                 f"The fitted models' mean predicted standard deviation on the test transitions, mean over seeds "
                 f"with {_ci_percent(stats)}% CIs, log axis; the dotted line is the true dynamics' std. The report's "
                 "sub-claim is that VAML's variance collapses toward zero: look for the VAML line far below the "
                 "true std. The K-sample VAML loss rewards that: its expectation exceeds Eq. 9 by "
                 "c sum w^2 sigma^2 / K for a locally linear value function.")


def paired_differences_by_width(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    """Each arm's paired per-seed log ratio to MLE in test value-aware error, per width and realizability: what
    the verdict rules read."""
    family = stats.get("paired", {}).get("paired_log_ratio", {})
    names = ["value_aware_error_realizable", "value_aware_error_unrealizable"]
    if not all(n in family for n in names):
        return None
    pairs = sorted(family[names[0]])
    colors = _palette(list(stats["conditions"]))
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 3.4), sharey=True, squeeze=False, layout="constrained")
    for ax, name, title in zip(axes[0], names, ("realizable", "unrealizable")):
        for offset, pair in enumerate(pairs):
            x, y = pair.split(".")
            _width_errorbars(ax, family[name][pair], colors[x], f"{_label(stats, x)} vs {_label(stats, y)}",
                             shift=(offset - (len(pairs) - 1) / 2) * 0.06)
        ax.axhline(0.0, color="black", lw=0.8)
        ax.axhline(np.log(0.9), color="grey", lw=0.8, ls="--", label="ln 0.9: a clear (10%) advantage")
        _width_axis(ax)
        ax.set_title(title)
    axes[0][0].set_ylabel("ln(arm / MLE), same seed")
    axes[0][1].legend(loc="best", fontsize=8)
    return _save(fig, folder, "paired_differences_by_width",
                 "Log ratio of each arm's test value-aware error to MLE's at the same seed (same environment, data and "
                 f"initial model), mean over seeds with paired Student-t {_verdict_ci_percent(stats)}% intervals. "
                 "Below 0: the arm's error is "
                 "lower than MLE's. The verdict reads the VAML intervals against the dashed line, ln 0.9 (an error "
                 "10% below MLE's).")


# -- models fit on training runs' snapshots (VAML Sec. 5.2) ---------------------------------------------------


def _per_step_table(stats: dict[str, Any], folder: Path, table: str, panels: tuple[tuple[str, str, str], ...],
                    name: str, caption: str) -> Optional[Figure]:
    """A per-run table keyed by env step, pooled over seeds: one row of panels per value column (its label and
    y scale), one column per task, a line with its CI band per condition."""
    tables = stats.get("tables", {}).get(table)
    if not tables:
        return None
    tasks, conditions = list(tables), list(stats["conditions"])
    colors = _palette(conditions)
    fig, axes = plt.subplots(len(panels), len(tasks), figsize=(4.4 * len(tasks), 2.8 * len(panels)),
                             squeeze=False, layout="constrained", sharex="col")
    for col, task in enumerate(tasks):
        for row, (value, ylabel, scale) in enumerate(panels):
            ax = axes[row][col]
            for c in conditions:
                rows = tables[task].get(c)
                if rows:
                    _band(ax, [int(r["step"]) for r in rows], *([r[value][k] for r in rows] for k in INTERVAL_KEYS),
                          colors[c], _label(stats, c), marker="o" if len(rows) < 10 else None)
            if scale == "symlog":
                ax.set_yscale("symlog", linthresh=1e-2)  # errors can grow by orders of magnitude (Fig. 2)
            else:
                ax.set_yscale(scale)
            ax.grid(alpha=0.3)
            if col == 0:
                ax.set_ylabel(ylabel)
            if row == 0:
                ax.set_title(task)
        _steps_axis(axes[-1][col])
    axes[0][-1].legend(loc="best", fontsize=8)
    return _save(fig, folder, name, caption)


def snapshot_fits(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    return _per_step_table(
        stats, folder, "snapshot_fit",
        (("value_aware_error", "test value-aware error", "log"), ("nll", "test NLL (nats, symmetric log)", "symlog"),
         ("mean_std", "mean predicted std", "log")),
        "snapshot_fits",
        "Models fit on each snapshot of the SAC runs (x: the snapshot's step; the data are the replay up to it), "
        "scored on held-out transitions under that snapshot's soft value: value-aware error (Eq. 8; the report's "
        f"Fig. 2), NLL and mean predicted std. Mean over seeds with {_ci_percent(stats)}% bootstrap CIs.",
    )


def data_run_curves(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    data = stats.get("data_condition")
    if not data:
        return None
    tasks = list(data["curves"])
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.2 * len(tasks), 3.2), squeeze=False, layout="constrained")
    for ax, task in zip(axes[0], tasks):
        curve = data["curves"][task]
        _band(ax, curve["steps"], curve["iqm"], curve["ci_low"], curve["ci_high"], "#444444", data["label"])
        ax.set_title(task)
        _steps_axis(ax)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("evaluation return")
    return _save(fig, folder, "data_run_curves",
                 f"The training runs whose snapshots the models are fit on ({data['label']}): evaluation return, "
                 f"IQM over seeds with {_ci_percent(stats)}% CIs (the report's Fig. 4).")


# -- Model-based actor-critic -------------------------------------------------------------------------------


def model_diagnostics(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    """The VAML report's Fig. 3 (model panels): held-out value-aware error and NLL at each refit, per condition."""
    return _per_step_table(
        stats, folder, "model_fits",
        (("value_aware_error", "value-aware error (Eq. 8)", "symlog"), ("nll", "NLL (nats / transition)", "linear")),
        "model_diagnostics",
        "Dynamics model at each refit, on the refit's 20% holdout: value-aware error under the agent's current "
        f"soft value (top) and NLL (bottom); mean over seeds with {_ci_percent(stats)}% CIs.",
    )


# -- Latent space policies ----------------------------------------------------------------------------------


def pretrained_then_arms(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    """The LSP report's Fig. 8: the pretraining run, then each arm's curve from where the pretraining ended."""
    data = stats.get("data_condition")
    if not data or stats.get("curves") is None:
        return None
    return _return_curves(
        stats, folder, "pretrained_then_arms",
        f"The pretraining run ({data['label']}, grey), then each arm that builds on it from the step it ended "
        f"(dotted): those arms' total budgets are equal; an unaided arm starts at 0. IQM over seeds with "
        f"{_ci_percent(stats)}% CIs (the report's Fig. 8).", data)


HEADING_MODE_TITLES = {"resampled": "h redrawn every step", "fixed": "h fixed per episode",
                       "deterministic": "evaluation action"}


def heading_polar(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    """Where the rollouts go: one polar panel per (training seed, sampling mode), a dot per rollout at its
    heading and distance (the LSP report's Fig. 4 as numbers)."""
    tables = stats.get("tables", {}).get("headings")
    if not tables:
        return None
    task = next(iter(tables))
    condition = next(iter(tables[task]))
    from harness.circular_stats import mean_resultant_length
    from harness.envs.ant_directions import MIN_DISTANCE

    rows = tables[task][condition]
    seeds = sorted({int(r["seed"]) for r in rows})
    modes = [m for m in HEADING_MODE_TITLES if any(r["mode"] == m for r in rows)]
    fig, axes = plt.subplots(len(modes), len(seeds), figsize=(2.3 * len(seeds), 2.5 * len(modes)),
                             subplot_kw={"projection": "polar"}, squeeze=False, layout="constrained")
    scalars = stats.get("scalars", {})
    for i, mode in enumerate(modes):
        for j, seed in enumerate(seeds):
            ax = axes[i][j]
            points = [r for r in rows if r["mode"] == mode and int(r["seed"]) == seed]
            dx, dy = np.array([p["dx"] for p in points]), np.array([p["dy"] for p in points])
            heading, distance = np.arctan2(dy, dx), np.hypot(dx, dy)
            ax.scatter(heading, distance, s=8, color="#1f77b4", alpha=0.7)
            ax.set_yticklabels([])
            ax.tick_params(labelsize=6)
            moved = distance >= MIN_DISTANCE
            r = mean_resultant_length(heading[moved])
            reach = float(distance.max()) if len(distance) else 0.0
            ax.set_title(f"seed {seed}: {HEADING_MODE_TITLES[mode]}\nR-bar {r:.2f}, {moved.mean():.0%} moved, "
                         f"rim {reach:.1f} m", fontsize=7)
    r_bar = scalars.get("mean_resultant_length_fixed", {}).get(condition, {}).get(task)
    note = f" Mean R-bar (h fixed) over seeds: {r_bar['point']:.2f}." if r_bar else ""
    return _save(fig, folder, "heading_polar",
                 "Headings of final - initial torso position, one dot per rollout (radius: distance travelled, the "
                 "rim the farthest), per training seed (columns) and latent sampling mode (rows); R-bar over the "
                 "rollouts that moved 1 m."
                 f"{note}")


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


def tabular_bounds(stats: dict[str, Any], folder: Path) -> Optional[Figure]:
    """Success probability vs D per task, with Lemma 1's bound as stated and corrected; bounds leaving [0, 1] are
    clipped to the axis and marked there (the stated one alternates sign with D where p(s) > 1)."""
    tables = stats.get("tables", {}).get("tabular_bounds")
    if not tables:
        return None
    tasks = list(tables)
    condition = next(iter(tables[tasks[0]]))
    fig, axes = plt.subplots(1, len(tasks), figsize=(5.2 * len(tasks), 3.8), squeeze=False, layout="constrained")
    clipped_any = False
    for ax, task in zip(axes[0], tasks):
        rows = tables[task][condition]
        episodes = [int(r["episodes"]) for r in rows]
        for column, label, color, style in _TABULAR_LINES:
            point = np.array([r[column]["point"] for r in rows])
            if style == "o":
                low, high = (np.array([r[column][k] for r in rows]) for k in ("ci_low", "ci_high"))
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
    return _save(fig, folder, "tabular_bounds",
                 "Lemma 1 (LSP report Sec. 3.5): the exact probability that Monte-Carlo Q-learning from D episodes "
                 "of pi* derives pi* on every reachable state (black), the measured success rate of the "
                 f"implementation ({_ci_percent(stats)}% CIs over seeds), and the bound: corrected (visit "
                 "probabilities over reachable states) and as stated (Eq. 13's expected visit counts, over the "
                 "reachable states and over all N states; success on all N states is 0 unless pi* reaches every "
                 "state). Means over each run's random MDPs, then over seeds; y-axis clipped to [-0.05, 1.05]."
                 + note)


FIGURES_BY_KIND: dict[str, list[FigureFunction]] = {
    "rl": [learning_curves, sample_efficiency, interval_estimates, probability_of_improvement, performance_profile,
           goal_trajectories, goal_shares, model_diagnostics, pretrained_then_arms, heading_polar],
    "entropy_estimation": [entropy_estimates, entropy_by_step, svgd_estimators, scalar_intervals],
    "model_fit_on_runs": [snapshot_fits, data_run_curves, scalar_intervals],
    # No probability-of-improvement figure: it reads "higher is better", and these metrics are errors.
    "model_learning": [value_aware_error_by_width, paired_differences_by_width, nll_gap_by_width,
                       predicted_std_by_width],
    "tabular": [tabular_bounds],
}


def draw_claim_figures(stats: dict[str, Any], folder: Path) -> list[Figure]:
    """Draw every figure the claim's kind has and write `index.json` (names and captions, in order)."""
    folder.mkdir(parents=True, exist_ok=True)
    figures = [f for draw in FIGURES_BY_KIND[stats["kind"]] if (f := draw(stats, folder)) is not None]
    (folder / INDEX_FILE).write_text(json.dumps([asdict(f) for f in figures], indent=2) + "\n", encoding="utf-8")
    return figures


def read_figure_index(folder: Path) -> list[Figure]:
    return [Figure(**item) for item in json.loads((folder / INDEX_FILE).read_text(encoding="utf-8"))]
