"""Stein Soft Actor-Critic (Messaoud et al., ICLR 2024): the policy is an SVGD sampler on exp(Q(s, .)).

For a batch of states: m initial particles from q0(.|s) = N(mu(s), sigma(s)) (kept inside mu +- 3 sigma by
resampling), L SVGD steps towards exp(Q(s, .)) with the log-density tracked in closed form
(harness/algorithms/svgd.py), then a = tanh(u_L) with the tanh correction. The critic target uses the sampler's
entropy estimate; the actor loss differentiates through the unrolled steps (second derivatives of Q). The
amortized variant also trains f(s, xi) along the Stein direction and acts with it in evaluation.
Hyperparameters and their sources: harness/spec/hyperparameters/s2ac.py::S2ACHyperparameters. Everything is vectorized
over (batch, particles): no Python loop over states or particles.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Any, Callable, cast

import numpy as np
import torch
from torch import nn

from harness.algorithms.critic_ensemble import EnsembleQ, polyak_update, soft_bellman_target
from harness.algorithms.layers import MLP
from harness.algorithms.off_policy import train_off_policy
from harness.algorithms.replay_buffer import Transitions
from harness.algorithms.s2ac_critic_gradient import min_and_action_gradient
from harness.algorithms.temperature import Temperature, make_adam
from harness.algorithms.svgd import rbf_kernel, svgd_unroll
from harness.algorithms.tanh_gaussian import gaussian_log_prob, tanh_log_det_jacobian
from harness.spec.hyperparameters import S2ACHyperparameters
from harness.run.context import RunContext


@dataclass
class Sample:
    """The sampler's output for a batch of states."""

    pre_tanh: torch.Tensor  # (batch, m, d): u_L
    action: torch.Tensor  # (batch, m, d): tanh(u_L)
    log_prob: torch.Tensor  # (batch, m): log pi(a_i | s), change of variables through q0, L steps and tanh


class S2ACAgent:
    def __init__(self, obs_dim: int, act_dim: int, hp: S2ACHyperparameters, device: torch.device):
        self.hp = hp
        self.device = device
        self.act_dim = act_dim
        self.critic = EnsembleQ(obs_dim, act_dim, hp.critic_hidden_sizes, hp.critic_activation).to(device)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.critic_optimizer = make_adam(self.critic.parameters(), hp.learning_rate, device)
        actor_parameters: list[nn.Parameter] = []
        if hp.initial_distribution == "parametrized":
            self.q0 = MLP([obs_dim, *hp.q0_hidden_sizes, 2 * act_dim], hp.q0_activation).to(device)
            actor_parameters += list(self.q0.parameters())
        if hp.amortized:
            self.amortized = MLP([obs_dim + act_dim, *hp.amortized_hidden_sizes, act_dim], hp.q0_activation).to(device)
            self.amortized_optimizer = make_adam(self.amortized.parameters(), hp.learning_rate, device)
        self.actor_optimizer = make_adam(actor_parameters, hp.learning_rate, device) if actor_parameters else None
        self.temperature = Temperature(hp.alpha, hp.initial_alpha, hp.target_entropy, act_dim, hp.learning_rate,
                                       device)

    def alpha(self) -> torch.Tensor:
        return self.temperature.value()

    # -- the sampler --------------------------------------------------------------------------------------
    def _initial_particles(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """u0 (batch, m, d) and log q0(u0) (batch, m). Parametrized q0: within mu +- 3 sigma by resampling
        (Eq. 9 is not a truncation: that would not be invertible); log q0 is the untruncated density."""
        hp, m, d = self.hp, self.hp.n_particles, self.act_dim
        batch = obs.shape[0]
        if hp.initial_distribution == "fixed":
            std = math.sqrt(hp.fixed_initial_variance)
            noise = torch.randn(batch, m, d, device=obs.device)
            log_q0 = gaussian_log_prob(noise, math.log(std))
            return std * noise, log_q0
        mean, log_std = self.q0(obs).chunk(2, dim=-1)
        std = log_std.clamp(*hp.q0_log_std_bounds).exp().clamp(*hp.q0_std_bounds)
        noise = self._constrained_noise(batch, obs.device)  # (batch, m, d), |noise| < 3 everywhere
        u0 = mean.unsqueeze(1) + std.unsqueeze(1) * noise
        log_q0 = gaussian_log_prob(noise, torch.log(std).unsqueeze(1))
        return u0, log_q0

    def _constrained_noise(self, batch: int, device: torch.device) -> torch.Tensor:
        """Standard normal draws kept only if inside +-constraint_sigmas in every dimension: the first m per
        state among `candidates_per_particle * m` candidates; states short of m draw again."""
        m, d, limit = self.hp.n_particles, self.act_dim, self.hp.constraint_sigmas
        candidates = self.hp.candidates_per_particle * m
        noise = torch.empty(batch, m, d, device=device)
        pending = torch.arange(batch, device=device)
        while pending.numel():
            draws = torch.randn(pending.numel(), candidates, d, device=device)
            inside = (draws.abs() < limit).all(-1)  # (pending, candidates)
            enough = inside.sum(-1) >= m
            # Stable sort puts the inside candidates first, in their drawing order.
            order = torch.argsort((~inside).to(torch.int8), dim=1, stable=True)[:, :m]
            chosen = torch.gather(draws, 1, order.unsqueeze(-1).expand(-1, -1, d))
            noise[pending[enough]] = chosen[enough]
            pending = pending[~enough]
        return noise

    def _score_function(self, obs: torch.Tensor, create_graph: bool) -> Callable[[torch.Tensor], torch.Tensor]:
        """u (batch, m, d) -> grad_u log p(u | s) with log p = min_k Q_k(s, input(u)) [/ alpha]; critic weights
        get no gradient (the critic is frozen in the actor step). The gradient is the critic's closed-form
        backward pass (harness/algorithms/s2ac_critic_gradient.py); `create_graph` keeps it differentiable in u."""
        hp = self.hp
        scale = 1.0 / self.alpha() if hp.score_temperature == "alpha" else None

        def score(u: torch.Tensor) -> torch.Tensor:
            with torch.set_grad_enabled(create_graph and torch.is_grad_enabled()):
                if hp.score_input == "pre_tanh":
                    gradient = min_and_action_gradient(self.critic, obs, u)[1]
                else:  # chain rule through a = tanh(u)
                    action = torch.tanh(u)
                    gradient = min_and_action_gradient(self.critic, obs, action)[1] * (1.0 - action * action)
                return gradient * scale if scale is not None else gradient

        return score

    def _laplacian_function(self, obs: torch.Tensor,
                            differentiable: bool) -> Callable[[torch.Tensor], torch.Tensor] | None:
        """Only the 'jacobian' estimator needs the Laplacian of log p: d more backward passes per step."""
        if self.hp.divergence_estimator != "jacobian":
            return None
        score_fn = self._score_function(obs, create_graph=True)

        def laplacian(u: torch.Tensor) -> torch.Tensor:
            if not u.requires_grad:
                u = u.detach().requires_grad_(True)
            g = score_fn(u)
            if not g.requires_grad:  # a ReLU critic's gradient is piecewise constant: its Laplacian is 0
                return torch.zeros(u.shape[:-1], dtype=u.dtype, device=u.device)
            # sum's typed result includes its start 0, which only an empty range returns (u has >= 1 dimension).
            return cast(torch.Tensor, sum(
                torch.autograd.grad(g[..., k].sum(), u, retain_graph=True, create_graph=differentiable)[0][..., k]
                for k in range(u.shape[-1])))

        return laplacian

    def sample(self, obs: torch.Tensor, differentiable: bool) -> Sample:
        """Particles, actions and log-probabilities for states (batch, obs_dim).

        `differentiable`: keep the graph through q0 and the L steps (actor loss); else everything is detached
        (critic target, acting)."""
        hp = self.hp
        if differentiable:
            u0, log_q0 = self._initial_particles(obs)
        else:
            with torch.no_grad():
                u0, log_q0 = self._initial_particles(obs)
        result = svgd_unroll(u0, log_q0, self._score_function(obs, create_graph=differentiable), hp.svgd_steps,
                             hp.svgd_step_size, hp.bandwidth, hp.divergence_estimator,
                             self._laplacian_function(obs, differentiable))
        u = result.particles
        log_prob = result.log_density - tanh_log_det_jacobian(u)  # (batch, m): a = tanh(u)
        if not differentiable:
            u, log_prob = u.detach(), log_prob.detach()
        return Sample(u, torch.tanh(u), log_prob)

    def _select(self, obs: torch.Tensor, actions: torch.Tensor, rule: str) -> torch.Tensor:
        """One action per state (batch, d) from its particles (batch, m, d)."""
        batch, m, _ = actions.shape
        if rule == "random":
            index = torch.randint(m, (batch,), device=actions.device)
        else:
            obs_rep = obs.unsqueeze(1).expand(-1, m, -1).reshape(batch * m, -1)
            q = torch.amin(self.critic(obs_rep, actions.reshape(batch * m, -1)), dim=0).reshape(batch, m)
            if rule == "max":
                index = q.argmax(-1)
            else:  # softmax: p_i ~ exp(Q_i - max Q) (the code's temperature 1)
                index = torch.multinomial(torch.softmax(q, dim=-1), 1).squeeze(-1)
        return actions[torch.arange(batch, device=actions.device), index]

    def _obs_tensor(self, obs: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(obs, dtype=torch.float32, device=self.device).unsqueeze(0)

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Training-time acting: the unrolled sampler, one particle by `train_action`."""
        state = self._obs_tensor(obs)
        sample = self.sample(state, differentiable=False)
        with torch.no_grad():
            return self._select(state, sample.action, self.hp.train_action)[0].cpu().numpy()

    def act_deterministic(self, obs: np.ndarray) -> np.ndarray:
        """Evaluation-time acting by `eval_action` among m particles: the unrolled sampler's, or the amortized
        network's m samples when `amortized` (no SVGD steps at test time)."""
        state = self._obs_tensor(obs)
        if self.hp.amortized:
            with torch.no_grad():
                actions = torch.tanh(self._amortized_particles(state))
        else:
            actions = self.sample(state, differentiable=False).action
        with torch.no_grad():
            return self._select(state, actions, self.hp.eval_action)[0].cpu().numpy()

    def _amortized_particles(self, obs: torch.Tensor) -> torch.Tensor:
        """f(s, xi) for m draws xi ~ U[0, 1)^d per state (the code's noise): (batch, m, d) pre-tanh."""
        batch, m, d = obs.shape[0], self.hp.n_particles, self.act_dim
        noise = torch.rand(batch, m, d, device=obs.device)
        obs_rep = obs.unsqueeze(1).expand(-1, m, -1)
        return self.amortized(torch.cat([obs_rep, noise], dim=-1))

    # -- one update ---------------------------------------------------------------------------------------
    def update(self, batch: Transitions) -> dict[str, torch.Tensor]:
        """One gradient step of critic, sampler and temperature; returns the diagnostics (harness/run/diagnostics.py):
        the entropy is -mean log pi over the particles, the estimate the temperature reads."""
        hp = self.hp
        alpha = self.alpha()
        m = hp.n_particles
        batch_size = batch.obs.shape[0]

        # Critic: y = r + gamma (1 - terminated) [mean_i min_k Q'_k(s', a'_i) - alpha mean_i log pi(a'_i|s')].
        next_sample = self.sample(batch.next_obs, differentiable=False)
        with torch.no_grad():
            next_obs_rep = batch.next_obs.unsqueeze(1).expand(-1, m, -1).reshape(batch_size * m, -1)
            next_q = torch.amin(self.critic_target(next_obs_rep, next_sample.action.reshape(batch_size * m, -1)),
                                dim=0).reshape(batch_size, m).mean(-1)
            target = soft_bellman_target(batch.reward, batch.terminated, next_q, next_sample.log_prob.mean(-1),
                                         alpha, hp.gamma)
        q = self.critic(batch.obs, batch.act)
        # The code's loss: the sum of the two critics' mean squared errors.
        critic_loss = (q - target).pow(2).mean(dim=1).sum()
        self.critic_optimizer.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_optimizer.step()

        # Actor: E_s[alpha mean_i log pi(a_i|s) - mean_i min_k Q_k(s, a_i)], through q0 and the L steps.
        sample = None
        if self.actor_optimizer is not None or self.temperature.learned:
            sample = self.sample(batch.obs, differentiable=self.actor_optimizer is not None)
        if self.actor_optimizer is not None:
            assert sample is not None  # drawn just above whenever there is an actor optimizer
            obs_rep = batch.obs.unsqueeze(1).expand(-1, m, -1).reshape(batch_size * m, -1)
            q_pi = torch.amin(self.critic(obs_rep, sample.action.reshape(batch_size * m, -1), detach_params=True),
                              dim=0).reshape(batch_size, m)
            actor_loss = (alpha * sample.log_prob.mean(-1) - q_pi.mean(-1)).mean()
            self.actor_optimizer.zero_grad(set_to_none=True)
            actor_loss.backward()
            self.actor_optimizer.step()
        if sample is not None:  # a state's log density is the mean over its particles
            self.temperature.update(sample.log_prob.detach().mean(-1))
        if hp.amortized:
            self._update_amortized(batch.obs, sample if sample is not None else self.sample(batch.obs, False))

        polyak_update(self.critic_target, self.critic, hp.tau)
        diagnostics = {"critic_loss": critic_loss.detach(), "alpha": alpha.detach(), "mean_q": q.detach().mean()}
        if self.actor_optimizer is not None:
            diagnostics["actor_loss"] = actor_loss.detach()
        if sample is not None:
            diagnostics["entropy"] = -sample.log_prob.detach().mean()
        return diagnostics

    def _update_amortized(self, obs: torch.Tensor, sample: Sample) -> None:
        """Move f(s, xi) along the Stein direction defined by the unrolled sampler's particles (amortized
        SVGD, as in SQL): delta_i = (1/m) sum_j [k(u_j, f_i) grad log p(u_j) + grad_{u_j} k(u_j, f_i)]."""
        targets = sample.pre_tanh.detach()  # (batch, m, d): the j particles
        score = self._score_function(obs, create_graph=False)(targets).detach()
        outputs = self._amortized_particles(obs)  # (batch, m, d): the i particles, with graph
        with torch.no_grad():
            joint = rbf_kernel(torch.cat([targets, outputs.detach()], dim=1), self.hp.bandwidth)
            m = targets.shape[1]
            k = joint.value[:, m:, :m]  # (batch, i, j): k(f_i, u_j)
            difference = joint.difference[:, m:, :m]  # f_i - u_j
            direction = (k @ score + 2.0 * joint.gamma * (k.unsqueeze(-1) * difference).sum(-2)) / m
        loss = -(outputs * direction).sum(-1).mean()
        self.amortized_optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.amortized_optimizer.step()

    # -- checkpoints --------------------------------------------------------------------------------------
    def _modules(self) -> dict[str, Any]:
        parts: dict[str, Any] = {"critic": self.critic, "critic_target": self.critic_target,
                                 "critic_optimizer": self.critic_optimizer}
        if self.actor_optimizer is not None:
            parts["actor_optimizer"] = self.actor_optimizer
        if self.hp.initial_distribution == "parametrized":
            parts["q0"] = self.q0
        if self.hp.amortized:
            parts["amortized"] = self.amortized
            parts["amortized_optimizer"] = self.amortized_optimizer
        return parts

    def state_dict(self) -> dict[str, Any]:
        return {name: part.state_dict() for name, part in self._modules().items()} | self.temperature.state_dict()

    def load_state_dict(self, state: dict[str, Any]) -> None:
        for name, part in self._modules().items():
            part.load_state_dict(state[name])
        self.temperature.load_state_dict(state)


def train(ctx: RunContext, hp: S2ACHyperparameters) -> S2ACAgent:
    return train_off_policy(ctx, hp, lambda obs_dim, act_dim: S2ACAgent(obs_dim, act_dim, hp, ctx.device), "s2ac")
