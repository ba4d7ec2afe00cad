"""A kind's own table in a claim's section, beside the generic ones: STUDY_TABLES maps an experiment kind to the
function that builds it (columns and rows of text) from the claim and its stats, or None."""

from __future__ import annotations

from typing import Any, Callable

from harness.analysis.stats_file import StatsFile
from harness.report.numbers import interval
from harness.report.summary import statistic_interval
from harness.spec.claims import Claim
from harness.spec.hyperparameters import ModelFitHyperparameters
from harness.spec.tasks import study_width


def _t_mean(stats: StatsFile, scalar: str, condition: str, task: str) -> str:
    """`mean_t.<scalar>.<condition>.<task>` as 'point [low, high]', or an en dash where it was not computed."""
    value = statistic_interval(stats, f"mean_t.{scalar}.{condition}.{task}")
    return "–" if value is None else interval(value)


def model_learning_table(claim: Claim, stats: StatsFile, budget: str) -> dict[str, Any] | None:
    """Per width h: the true dynamics' value-aware error and each arm's (the authors' K-sample estimator), per realizability; the
    unrealizable - realizable NLL gap of the MLE fits; the rollouts' mean |s| after steps 1, 20 and 200. Means over
    seeds with Student-t 95% intervals. The environment depends on (seed, h) only, so its columns are read once."""
    if not stats.conditions:
        return None
    conditions = list(stats.conditions)
    first = conditions[0]
    # The NLL gap is the MLE fits' (mle_coefficient 1: Eq. 6 alone) where an arm is one, else the first arm's.
    mle = next((c for c in conditions if _is_mle(claim.hyperparameters_for(c, budget))), None)
    columns = ["h"]
    for realizability in ("realizable", "unrealizable"):
        columns += [f"{realizability}: true"] + [f"{realizability}: {stats.conditions[c].label}"
                                                         for c in conditions]
    columns += ["NLL gap (MLE fits)" if mle else f"NLL gap ({first})",
                "mean |s| step 1", "mean |s| step 20", "mean |s| step 200"]
    rows = []
    for task in sorted(stats.tasks, key=study_width):
        row = [str(study_width(task))]
        for realizability in ("realizable", "unrealizable"):
            row.append(_t_mean(stats, "value_aware_error_true", first, task))
            row += [_t_mean(stats, f"value_aware_error_{realizability}", c, task) for c in conditions]
        row.append(_t_mean(stats, "nll_gap", mle or first, task))
        row += [_t_mean(stats, name, first, task) for name in
                ("mean_abs_state_step_1", "mean_abs_state_step_20", "mean_abs_state_last_step")]
        rows.append(row)
    return {"columns": columns, "rows": rows}


def _is_mle(hp: object) -> bool:
    return isinstance(hp, ModelFitHyperparameters) and hp.mle_coefficient == 1.0


STUDY_TABLES: dict[str, Callable[[Claim, StatsFile, str], dict[str, Any] | None]] = {
    "model_learning": model_learning_table,
}


def study_table(claim: Claim, stats: StatsFile, budget: str) -> dict[str, Any] | None:
    """The claim's kind's own table, where its kind has one."""
    build = STUDY_TABLES.get(stats.kind)
    return None if build is None else build(claim, stats, budget)
