"""The value-aware model-based actor-critic (VAML report, Algorithm 1): SAC whose critic target averages the
clipped soft value over fresh one-step model samples, with the model refit every M env steps.

Read top to bottom: the reg-VAML schedule, the agent (SAC plus a dynamics model; only the critic target and the
refit are new), then `train`. SAC's math (actor, twin critics, Polyak, temperature) is SACAgent's, unchanged.
Hyperparameters and sources: harness/spec/hyperparameters/mbac.py::MBACHyperparameters. Model losses and the
early-stopped fit: harness/algorithms/dynamics_model.py.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from typing import Any, Iterable, Iterator, cast

import torch
from torch import nn

from harness.spec.algorithms import MODEL_FITS_TABLE
from harness.algorithms.dynamics_model import (
    FitConfig, GaussianDynamicsModel, ModelTransitions, fit_model, score_model,
)
from harness.algorithms.critic_ensemble import EnsembleQ, soft_bellman_target
from harness.algorithms.off_policy import train_off_policy
from harness.algorithms.tanh_gaussian import TanhGaussianActor
from harness.algorithms.replay_buffer import ReplayBuffer, Transitions
from harness.algorithms.sac import SACAgent
from harness.envs.known_rewards import KnownReward, known_reward
from harness.spec.hyperparameters import MBACHyperparameters
from harness.run.context import RunContext
from harness.run.seeding import derive_seed


def mle_coefficient(hp: MBACHyperparameters, step: int, total_steps: int) -> float:
    """alpha of Eq. 10 for the refit at env step `step`: the warm-up value for fits on random-phase data, then
    `mle_coefficient`, constant or falling linearly to 0 at `mle_coefficient_decay_end` (default: the authors'
    60k) or, where that is null, at `total_steps` (reg-VAML, Sec. 5.3)."""
    warmup_end = max(hp.start_steps, hp.update_after)
    if step <= warmup_end:
        return hp.warmup_mle_coefficient
    if hp.mle_coefficient_schedule == "constant":
        return hp.mle_coefficient
    end = hp.mle_coefficient_decay_end or total_steps
    remaining = (end - step) / max(end - warmup_end, 1)
    return hp.mle_coefficient * max(remaining, 0.0)


def refit_due(hp: MBACHyperparameters, step: int) -> bool:
    """Algorithm 1, line 6: the first fit when the updates start, then every M env steps."""
    return step >= hp.update_after and (step - hp.update_after) % hp.model_every == 0


RELU_GAIN = math.sqrt(2.0)
"""raylab's `initialize_` passes torch's recommended gain for the layer's activation, sqrt(2) for ReLU
(raylab 0.14.17, raylab/torch/nn/init.py:28-34, 61-69), unless a gain is named."""


@torch.no_grad()
def raylab_init(module: nn.Module) -> None:
    """The authors' actor and critic init (daml-for-ac experiments/experiment5.py:71, :78, `initializer =
    xavier_uniform`, through raylab 0.14.17): Glorot-uniform hidden layers with the ReLU gain sqrt(2) and zero
    biases (init.py:61-76; the initializer reaches the encoders only); the critic's output layer keeps PyTorch's
    default (q_value.py:49), the actor's mean and log-std layers are Glorot with gain 1 and zero bias, each its
    own layer (PolicyNormalParams, raylab/torch/nn/modules/dist_params.py:50-56)."""
    if isinstance(module, EnsembleQ):
        for weight, bias in list(zip(module.weights, module.biases))[:-1]:
            for member in weight:  # (fan_in, fan_out) per member; the Glorot bound is symmetric in the fans
                nn.init.xavier_uniform_(member, gain=RELU_GAIN)
            bias.zero_()
        return
    if isinstance(module, TanhGaussianActor):
        for layer in cast("Iterable[nn.Linear]", module.hidden):  # a ModuleList yields plain Modules
            nn.init.xavier_uniform_(layer.weight, gain=RELU_GAIN)
            nn.init.zeros_(layer.bias)
        half = module.head.weight.shape[0] // 2
        nn.init.xavier_uniform_(module.head.weight[:half])  # mean
        nn.init.xavier_uniform_(module.head.weight[half:])  # log std
        nn.init.zeros_(module.head.bias)
        return
    raise TypeError(f"no raylab init for {type(module).__name__}")


@torch.no_grad()
def glorot_init(module: nn.Module) -> None:
    """Glorot-uniform weights and zero biases (VAML report, App. B: 'Glorot initialization for all networks')."""
    if isinstance(module, EnsembleQ):
        for weight, bias in zip(module.weights, module.biases):
            for member in weight:  # (fan_in, fan_out) per member; the Glorot bound is symmetric in the fans
                nn.init.xavier_uniform_(member)
            bias.zero_()
        return
    for layer in module.modules():
        if isinstance(layer, nn.Linear):
            nn.init.xavier_uniform_(layer.weight)
            nn.init.zeros_(layer.bias)


@contextmanager
def frozen(module: nn.Module) -> Iterator[None]:
    """No parameter gradients for `module` inside the block (the model loss must not train the actor)."""
    flags = [p.requires_grad for p in module.parameters()]
    module.requires_grad_(False)
    try:
        yield
    finally:
        for p, flag in zip(module.parameters(), flags):
            p.requires_grad_(flag)




class MBACAgent(SACAgent):
    def __init__(self, obs_dim: int, act_dim: int, hp: MBACHyperparameters, device: torch.device,
                 known: KnownReward, total_steps: int, seed: int):
        super().__init__(obs_dim, act_dim, hp, device)
        self.hp: MBACHyperparameters = hp
        if hp.network_init != "default":
            init = raylab_init if hp.network_init == "raylab" else glorot_init
            init(self.actor)
            init(self.critic)
            self.critic_target.load_state_dict(self.critic.state_dict())
        self.known = known
        self.total_steps = total_steps
        self.model = GaussianDynamicsModel(obs_dim, act_dim, hp.model_hidden_sizes, hp.model_log_scale_bounds,
                                           hp.model_learn_log_scale_bounds, hp.model_init, hp.model_bounded).to(device)
        # One optimizer across refits, so Adam's moments carry over as in one long Lightning fit per refit.
        self.model_optimizer = torch.optim.Adam(self.model.parameters(), lr=hp.model_learning_rate,
                                                weight_decay=hp.model_weight_decay)
        # Holdout splits, fit shuffling and model samples in the fit: one stream of their own.
        self.model_generator = torch.Generator(device=device).manual_seed(derive_seed(seed, "mbac-model"))
        self.model_fits: list[tuple[int, float, float, float, int, float]] = []

    def critic_batch(self, batch: Transitions) -> Transitions:
        """The critic learns at fresh policy actions a ~ pi(s) (the authors' code: raylab's DynaQLearning with
        `old_actions: False`, daml-for-ac experiments/experiment5.py:20, raylab 0.14.17
        raylab/policy/losses/dyna.py:110-123) unless `critic_actions: replay` (Eq. 7: (s, a) ~ D)."""
        if self.hp.critic_actions == "replay":
            return batch
        with torch.no_grad():
            action, _ = self.actor.sample(batch.obs)
        return batch._replace(act=action)

    def critic_target_values(self, batch: Transitions, alpha: torch.Tensor) -> torch.Tensor:
        """Eq. 7 with K model samples: mean_k [r(s, a, s'_k) + gamma (1 - done(s'_k)) (min_i Qbar_i(s'_k, a'_k)
        - alpha log pi(a'_k|s'_k))], s'_k ~ P_hat(s, a), a'_k ~ pi(s'_k) (App. B: the average of the clipped
        value). The replay's s', r and terminated are not used."""
        k = self.hp.model_samples
        next_obs = self.model.sample(batch.obs, batch.act, k)  # (k, batch, obs_dim)
        flat_next = next_obs.reshape(-1, next_obs.shape[-1])  # (k * batch, obs_dim), sample-major
        obs = batch.obs.expand(k, *batch.obs.shape).reshape(flat_next.shape)
        act = batch.act.expand(k, *batch.act.shape).reshape(-1, batch.act.shape[-1])
        next_action, next_log_prob = self.actor.sample(flat_next)
        next_q = torch.amin(self.critic_target(flat_next, next_action), dim=0)
        reward = self.known.reward(obs, act, flat_next)
        terminated = self.known.terminated(obs, act, flat_next)
        target = soft_bellman_target(reward, terminated, next_q, next_log_prob, alpha, self.hp.gamma)
        return target.view(k, -1).mean(dim=0)

    def refit_model(self, step: int, buffer: ReplayBuffer) -> None:
        """Algorithm 1, line 7 (App. B): hold out 20% of the replay (at most 5000), fit Eq. 10 with early
        stopping, then log the held-out value-aware error (Eq. 8) under the current V, NLL and mean std."""
        hp = self.hp
        n = buffer.size
        data = ModelTransitions(*(t[:n].to(self.device) for t in (buffer.obs, buffer.act, buffer.next_obs)))
        holdout_size = min(max(1, round(hp.model_holdout_fraction * n)), hp.model_holdout_max, n - 1)
        order = torch.randperm(n, generator=self.model_generator, device=self.device)
        holdout, train_part = data.subset(order[:holdout_size]), data.subset(order[holdout_size:])
        coefficient = mle_coefficient(hp, step, self.total_steps)
        first = step == hp.update_after
        config = FitConfig(
            mle_coefficient=coefficient, learning_rate=hp.model_learning_rate, weight_decay=hp.model_weight_decay,
            batch_size=hp.model_batch_size, max_epochs=hp.model_first_max_epochs if first else hp.model_max_epochs,
            max_steps=None if first else hp.model_max_steps, patience=hp.model_patience, samples=hp.model_samples,
            value_gap_scale=hp.model_value_gap_scale, restore_best=hp.model_restore_best,
        )
        with frozen(self.actor):
            value = self.soft_value if coefficient < 1 else None
            result = fit_model(self.model, train_part, holdout, value, config, self.model_generator,
                               optimizer=self.model_optimizer)
            scores = score_model(self.model, self.soft_value, holdout, hp.diagnostic_samples, self.model_generator,
                                 value_gap_scale=hp.model_value_gap_scale)
        self.model_fits.append((step, scores.value_aware_error, scores.nll, scores.mean_std, result.epochs,
                                coefficient))

    def on_step(self, step: int, buffer: ReplayBuffer) -> None:
        if refit_due(self.hp, step):
            self.refit_model(step, buffer)

    def state_dict(self) -> dict[str, Any]:
        return {
            **super().state_dict(), "model": self.model.state_dict(),
            "model_optimizer": self.model_optimizer.state_dict(),
            "model_generator": self.model_generator.get_state(), "model_fits": list(self.model_fits),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        super().load_state_dict(state)
        self.model.load_state_dict(state["model"])
        self.model_optimizer.load_state_dict(state["model_optimizer"])
        self.model_generator.set_state(state["model_generator"])
        self.model_fits = [tuple(row) for row in state["model_fits"]]


def train(ctx: RunContext, hp: MBACHyperparameters) -> MBACAgent:
    known = known_reward(ctx.task)
    agent = train_off_policy(
        ctx, hp,
        lambda obs_dim, act_dim: MBACAgent(obs_dim, act_dim, hp, ctx.device, known, ctx.settings.total_steps,
                                           ctx.seed),
        "mbac", on_step=lambda agent, step, buffer: agent.on_step(step, buffer),
    )
    ctx.write_table(MODEL_FITS_TABLE, agent.model_fits)
    return agent
