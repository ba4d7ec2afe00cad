"""Models fit on a SAC run's own data, scored under that run's soft value (VAML report Sec. 5.2, Fig. 2).

One run = (an MLE coefficient, a task, a seed): for every snapshot of the data run (same task and seed) it fits
a fresh model on the replay the agent had at that step (70/20/10 split) and scores the test value-aware error
(Eq. 8) under the snapshot's soft value V(s) = E_{a ~ pi}[min_i Qbar_i(s, a) - alpha log pi(a|s)], with the
test NLL and the mean predicted std. Whether MLE's error grows over training while VAML's stays bounded is
the claim's measured result.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import torch

from harness.algorithms.dynamics_model import (
    FitConfig, GaussianDynamicsModel, ModelTransitions, fit_model, score_model, split,
)
from harness.algorithms.sac import SACAgent
from harness.spec.hyperparameters import SACHyperparameters, SnapshotFitHyperparameters
from harness.run.context import REPLAY_FILE, StudyContext
from harness.run.seeding import derive_seed
from harness.spec.tasks import SNAPSHOT_FIT_TABLE



class SoftValue:
    """A frozen snapshot's soft value (SACAgent.soft_value) averaged over `actions` policy samples per state."""

    def __init__(self, agent: SACAgent, actions: int):
        self.agent, self.actions = agent, actions
        agent.actor.requires_grad_(False)

    def __call__(self, states: torch.Tensor) -> torch.Tensor:
        return self.agent.soft_value(states, self.actions)


def snapshot_paths(run_dir: Path) -> list[Path]:
    return sorted(run_dir.glob("snapshot-step*.pt"))


def load_agent(run_dir: Path, snapshot: dict, hyperparameters: dict, obs_dim: int, act_dim: int) -> SACAgent:
    agent = SACAgent(obs_dim, act_dim, SACHyperparameters.model_validate(hyperparameters), torch.device("cpu"))
    networks = snapshot["networks"]
    agent.actor.load_state_dict(networks["actor"])
    agent.critic_target.load_state_dict(networks["critic_target"])
    agent.temperature.set(networks["alpha"])
    return agent


def fit_snapshot(ctx: StudyContext, hp: SnapshotFitHyperparameters, replay: dict, snapshot: dict,
                 hyperparameters: dict) -> tuple[float, float, float, int, float]:
    step = int(snapshot["step"])
    data = ModelTransitions(replay["obs"][:step], replay["act"][:step], replay["next_obs"][:step])
    obs_dim, act_dim = data.obs.shape[1], data.act.shape[1]
    agent = load_agent(ctx.data.path, snapshot, hyperparameters, obs_dim, act_dim)
    # The split depends on the seed and step only: every MLE coefficient sees the same train/test rows.
    train, validation, test = split(data, hp.split, torch.Generator().manual_seed(derive_seed(ctx.seed, "split", step)))
    torch.manual_seed(derive_seed(ctx.seed, "model-init", step))
    model = GaussianDynamicsModel(obs_dim, act_dim, hp.hidden_sizes, hp.log_scale_bounds, hp.learn_log_scale_bounds,
                                  hp.init, hp.bounded)
    config = FitConfig(hp.mle_coefficient, hp.learning_rate, hp.weight_decay, hp.batch_size, hp.max_epochs,
                       patience=hp.patience, samples=hp.vaml_samples, value_gap_scale=hp.value_gap_scale,
                       plateau_window=hp.plateau_window, plateau_tolerance=hp.plateau_tolerance)
    started = time.perf_counter()

    def progress(epochs: int, loss: float) -> None:
        if epochs % 5 == 0:
            ctx.log.info("step %d: epoch %d/%d, validation loss %.4g, %.1f s/epoch", step, epochs, hp.max_epochs,
                         loss, (time.perf_counter() - started) / epochs)

    fit = fit_model(model, train, validation, SoftValue(agent, hp.value_actions), config,
                    torch.Generator().manual_seed(derive_seed(ctx.seed, "fit", step)), on_epoch=progress)
    # E over model samples of V needs one policy sample per model sample (the K draws average both); the
    # observed V(s') averages eval_value_actions of them.
    scores = score_model(model, SoftValue(agent, 1), test, hp.eval_samples,
                         torch.Generator().manual_seed(derive_seed(ctx.seed, "score", step)), chunk=1024,
                         observed_value=SoftValue(agent, hp.eval_value_actions), value_gap_scale=hp.value_gap_scale)
    ctx.log.info("step %d: %d transitions, %d epochs (best %d), value-aware error %.4g, NLL %.4g, mean std %.3g",
                 step, len(data), fit.epochs, fit.best_epoch, scores.value_aware_error, scores.nll, scores.mean_std)
    # Converged: patience or the plateau criterion ended the fit, not the epoch limit.
    return scores.value_aware_error, scores.nll, scores.mean_std, fit.epochs, float(fit.converged)


def run_study(ctx: StudyContext, hp: SnapshotFitHyperparameters) -> dict[str, float]:
    if ctx.data is None:
        raise ValueError("a snapshot fit needs its data run (experiment.data_condition)")
    paths = snapshot_paths(ctx.data.path)
    if not paths:
        raise ValueError(f"{ctx.data.path}: no snapshots (is budgets.<budget>.snapshot_every set?)")
    replay = torch.load(ctx.data.path / REPLAY_FILE, weights_only=True)
    hyperparameters = ctx.data.manifest.hyperparameters
    rows = []
    for path in paths:
        snapshot = torch.load(path, weights_only=True)
        rows.append((int(snapshot["step"]), *fit_snapshot(ctx, hp, replay, snapshot, hyperparameters)))
    ctx.write_table(SNAPSHOT_FIT_TABLE, rows)
    errors = [row[1] for row in rows]
    return {
        "value_aware_error_first": errors[0],
        "value_aware_error_last": errors[-1],
        "value_aware_error_mean": sum(errors) / len(errors),
        "value_aware_error_max": max(errors),
        "log_error_growth": math.log(max(errors[-1], 1e-300) / max(errors[0], 1e-300)),
        "nll_last": rows[-1][2],
        "mean_std_last": rows[-1][3],
        "fits_converged": sum(row[5] for row in rows) / len(rows),
    }
