"""A claim kind a newcomer might add, registered from outside harness/ (tests/test_toy_kind.py runs it end to end):
a coin-flip study. Each run flips a coin of the condition's bias `flips` times and reports the share of heads;
its figure draws each condition's share. Importing this module registers it; it must be imported before the
claim schema (harness.spec.claims), which builds its models from the registries.

Adding a kind touches, as docs/extending.md says: the kind (harness/spec/kinds.py), its tasks
(harness/spec/tasks.py), its algorithm with its hyperparameters and code (harness/spec/algorithms.py,
harness/spec/hyperparameters/, harness/experiments/) and its figures (harness/report/figures/__init__.py). Here
each registry gets its entry at run time instead of in those files.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from pydantic import Field

from harness.spec.algorithms import ALGORITHMS, Algorithm
from harness.spec.hyperparameters import Hyperparameters
from harness.spec.kinds import EXPERIMENT_KINDS, ExperimentKind
from harness.spec.tasks import TASKS, StudyInfo, TableSpec

KIND, TASK, ALGORITHM = "toy_coins", "toy-coins", "toy_coin_flips"
FLIPS_TABLE = TableSpec("flips", keys=("block",), values=("heads",))


class CoinHyperparameters(Hyperparameters):
    bias: float = Field(0.5, ge=0.0, le=1.0, description="P(heads) of the coin.")
    flips: int = Field(200, ge=1, description="Flips per run, in blocks of 10.")


def run_study(ctx: Any, hp: CoinHyperparameters) -> dict[str, float]:
    rng = np.random.default_rng(ctx.seed)
    heads = rng.random(hp.flips) < hp.bias
    blocks = [(i, int(heads[10 * i:10 * i + 10].sum())) for i in range(hp.flips // 10)]
    ctx.write_table(FLIPS_TABLE, blocks)
    return {"heads_share": float(heads.mean())}


def heads_share(stats: Any, folder: Path) -> Any:
    import matplotlib.pyplot as plt

    from harness.report.figures import save_figure

    shares = stats.scalars["heads_share"]
    fig, ax = plt.subplots(figsize=(4, 3), layout="constrained")
    for i, (condition, by_task) in enumerate(shares.items()):
        interval = by_task[TASK]
        below, above = interval.point - interval.ci_low, interval.ci_high - interval.point
        ax.errorbar([i], [interval.point], yerr=[[below], [above]], fmt="o", capsize=3)
    ax.set_xticks(range(len(shares)), list(shares))
    ax.set_ylabel("share of heads")
    return save_figure(fig, folder, "heads_share", "Each condition's share of heads, mean over seeds (95% CI).")


def register() -> None:
    EXPERIMENT_KINDS[KIND] = ExperimentKind(name=KIND, task_kind=KIND, trains_agents=False, fits_on_runs=False)
    TASKS[TASK] = StudyInfo(TASK, KIND, "coin flips", ("heads_share",), (FLIPS_TABLE,), minutes=1)
    ALGORITHMS[ALGORITHM] = Algorithm(
        name=ALGORITHM, kind=KIND, hyperparameters=CoinHyperparameters, entry_point=f"{__name__}:run_study",
        resumable=False, steps_per_second=0.0, description="Flip a coin.")
    from harness.report.figures import KIND_FIGURES, KindFigures  # after the spec's entries: it loads the schema

    KIND_FIGURES[KIND] = KindFigures(figures=(heads_share,), headline=("heads_share",))


register()
