"""Stable-Baselines3's SAC, driven by the harness's runner with the harness's hyperparameters and evaluation.

It is the reference a well-kept library gives; the `sac-reference` claim checks the harness's SAC against it.
DEVIATION from the run contract: SB3's `learn()` loop cannot be resumed exactly, so a killed SB3 run restarts
from scratch (its checkpoints are not written).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, TypedDict

import numpy as np

from harness.algorithms.layers import ACTIVATION_MODULES
from harness.run.diagnostics import DIAGNOSTICS_TABLE, VALUES as DIAGNOSTICS_VALUES
from harness.spec.hyperparameters import SB3SACHyperparameters
from harness.run.context import RunContext
from harness.run.seeding import derive_seed

if TYPE_CHECKING:  # imported when a run trains, not with the registry
    from stable_baselines3 import SAC



class SB3Arguments(TypedDict):
    """The keyword arguments of `stable_baselines3.SAC(...)` that the hyperparameters set."""

    learning_rate: float
    buffer_size: int
    learning_starts: int
    batch_size: int
    tau: float
    gamma: float
    train_freq: tuple[int, str]
    gradient_steps: int
    ent_coef: str | float
    target_entropy: str | float
    policy_kwargs: dict[str, Any]


def sb3_keyword_arguments(hp: SB3SACHyperparameters, total_steps: int) -> SB3Arguments:
    """The `stable_baselines3.SAC(...)` arguments equivalent to the harness's hyperparameters.

    SB3 hard-codes the log-std clamp to (-20, 2) (stable_baselines3/sac/policies.py); SB3SACHyperparameters
    refuses any other value, so it needs no argument here.
    """
    return {
        "learning_rate": hp.learning_rate,
        "buffer_size": min(hp.buffer_size, total_steps),
        "learning_starts": hp.start_steps,
        "batch_size": hp.batch_size,
        "tau": hp.tau,
        "gamma": hp.gamma,
        "train_freq": (hp.update_every, "step"),
        "gradient_steps": hp.gradient_steps,
        "ent_coef": f"auto_{hp.initial_alpha}" if hp.alpha == "auto" else float(hp.alpha),
        "target_entropy": hp.target_entropy,
        "policy_kwargs": {"net_arch": list(hp.hidden_sizes), "activation_fn": ACTIVATION_MODULES[hp.activation]},
    }


class SB3Policy:
    """An SB3 model behind the harness's Policy interface."""

    def __init__(self, model: SAC):
        self.model = model

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self.model.predict(obs, deterministic=False)[0]

    def act_deterministic(self, obs: np.ndarray) -> np.ndarray:
        return self.model.predict(obs, deterministic=True)[0]


def train(ctx: RunContext, hp: SB3SACHyperparameters) -> SB3Policy:
    from stable_baselines3 import SAC
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.logger import Logger

    ctx.restore()  # not resumable: this only clears a stale checkpoint
    env = ctx.make_env()
    model = SAC("MlpPolicy", env, seed=derive_seed(ctx.seed, "sb3"), device=ctx.device, verbose=0,
                **sb3_keyword_arguments(hp, ctx.settings.total_steps))
    # SB3's default logger at verbose=0 still makes an empty /tmp/SB3-<date> folder per run; the harness keeps
    # its own records, so SB3 gets a logger that writes nowhere.
    model.set_logger(Logger(folder=None, output_formats=[]))

    policy = SB3Policy(model)
    rows: list[tuple[object, ...]] = []
    updates_before = [0]

    class HarnessEvaluation(BaseCallback):
        def _on_step(self) -> bool:
            step = self.num_timesteps
            if ctx.is_eval_step(step):
                ctx.evaluate(step, policy.act_deterministic)
                rows.append(_sb3_diagnostics(model, step, updates_before))
            ctx.tick(step)
            return True

    # log_interval=None: SB3 never dumps (and so never clears) its logger, whose values the diagnostics read.
    # SAC.learn annotates it `int`, but passes it on to collect_rollouts, which takes `int | None`.
    model.learn(total_timesteps=ctx.settings.total_steps, callback=HarnessEvaluation(),
                log_interval=None,  # type: ignore[arg-type]
                progress_bar=False)
    ctx.write_table(DIAGNOSTICS_TABLE, rows)
    env.close()
    return policy


def _sb3_diagnostics(model: SAC, step: int, updates_before: list[int]) -> tuple[object, ...]:
    """SB3 logs, per `train` call, its losses' and temperature's means over that call's gradient steps; these
    are the last call's, not means since the previous evaluation. It logs neither entropy nor Q. The keys are
    SAC.train's (stable_baselines3/sac/sac.py, lines 301-303 in SB3 2.9.2: train/ent_coef, train/actor_loss,
    train/critic_loss)."""
    logged = model.logger.name_to_value
    updates = int(model._n_updates) - updates_before[0]
    updates_before[0] = int(model._n_updates)

    def value(key: str) -> float | None:
        return float(logged[key]) if updates and key in logged else None

    row = {"critic_loss": value("train/critic_loss"), "actor_loss": value("train/actor_loss"),
           "alpha": value("train/ent_coef")}
    return (step, updates, *(row.get(name) for name in DIAGNOSTICS_VALUES))
