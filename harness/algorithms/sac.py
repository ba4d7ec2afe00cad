"""Soft Actor-Critic (Haarnoja et al. 2018b, arXiv:1812.05905): twin clipped critics, automatic temperature.

Read top to bottom: the agent (networks, one update), then `train`, the whole loop. Hyperparameters and their
sources: harness/spec/hyperparameters/sac.py::SACHyperparameters. Speed without changing the math: twin critics as one
batched ensemble, fused Adam, foreach Polyak, a preallocated replay buffer, inference-mode acting, and no
critic-weight gradients in the actor loss.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import torch

from harness.algorithms.critic_ensemble import EnsembleQ, polyak_update, soft_bellman_target
from harness.algorithms.layers import PolicyNetwork
from harness.algorithms.off_policy import train_off_policy
from harness.algorithms.replay_buffer import Transitions
from harness.algorithms.tanh_gaussian import TanhGaussianActor
from harness.algorithms.temperature import Temperature, make_adam
from harness.spec.hyperparameters import SACHyperparameters
from harness.run.context import RunContext


class SACAgent:
    def __init__(self, obs_dim: int, act_dim: int, hp: SACHyperparameters, device: torch.device):
        self.hp = hp
        self.device = device
        self.actor = self.make_actor(obs_dim, act_dim).to(device)
        self.critic = EnsembleQ(obs_dim, act_dim, hp.hidden_sizes, hp.activation, n_members=2).to(device)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.actor_optimizer = make_adam(self.actor.parameters(), hp.learning_rate, device)
        self.critic_optimizer = make_adam(self.critic.parameters(), hp.learning_rate, device)
        self.temperature = Temperature(hp.alpha, hp.initial_alpha, hp.target_entropy, act_dim, hp.learning_rate,
                                       device)

    def make_actor(self, obs_dim: int, act_dim: int) -> PolicyNetwork:
        """The policy network (the latent space policy, lsp.py, replaces only this)."""
        hp = self.hp
        return TanhGaussianActor(obs_dim, act_dim, hp.hidden_sizes, hp.activation, hp.log_std_bounds)

    def alpha(self) -> torch.Tensor:
        return self.temperature.value()

    @torch.inference_mode()
    def act(self, obs: np.ndarray) -> np.ndarray:
        action, _ = self.actor.sample(torch.as_tensor(obs, dtype=torch.float32, device=self.device).unsqueeze(0))
        return action[0].cpu().numpy()

    @torch.inference_mode()
    def act_deterministic(self, obs: np.ndarray) -> np.ndarray:
        return self.actor.deterministic(
            torch.as_tensor(obs, dtype=torch.float32, device=self.device).unsqueeze(0)
        )[0].cpu().numpy()

    def critic_target_values(self, batch: Transitions, alpha: torch.Tensor) -> torch.Tensor:
        """Clipped double-Q soft Bellman target (batch,) from the Polyak-averaged critics at the replay's s'.
        The model-based actor-critic (mbac.py) replaces only this."""
        next_action, next_log_prob = self.actor.sample(batch.next_obs)
        next_q = torch.amin(self.critic_target(batch.next_obs, next_action), dim=0)
        return soft_bellman_target(batch.reward, batch.terminated, next_q, next_log_prob, alpha, self.hp.gamma)

    def critic_batch(self, batch: Transitions) -> Transitions:
        """The transitions the critic learns from: the replay's (the model-based actor-critic may change actions)."""
        return batch

    def update(self, batch: Transitions) -> dict[str, torch.Tensor]:
        """One gradient step of critic, actor and temperature; returns the diagnostics (harness/run/diagnostics.py)."""
        hp = self.hp
        alpha = self.alpha()

        critic_batch = self.critic_batch(batch)
        with torch.no_grad():
            target = self.critic_target_values(critic_batch, alpha)
        q = self.critic(critic_batch.obs, critic_batch.act)  # (2, batch)
        critic_loss = 0.5 * (q - target).pow(2).mean(dim=1).sum()
        self.critic_optimizer.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_optimizer.step()

        # Actor: E[alpha log pi(a|s) - min_i Q_i(s, a)], a reparameterized; critic weights get no gradient.
        action, log_prob = self.actor.sample(batch.obs)
        q_pi = torch.amin(self.critic(batch.obs, action, detach_params=True), dim=0)
        actor_loss = (alpha * log_prob - q_pi).mean()
        self.actor_optimizer.zero_grad(set_to_none=True)
        actor_loss.backward()
        self.actor_optimizer.step()

        self.temperature.update(log_prob.detach())

        polyak_update(self.critic_target, self.critic, hp.tau)
        return {"critic_loss": critic_loss.detach(), "actor_loss": actor_loss.detach(), "alpha": alpha.detach(),
                "entropy": -log_prob.detach().mean(), "mean_q": q.detach().mean()}

    def soft_value(self, obs: torch.Tensor, actions: int = 1) -> torch.Tensor:
        """V(s) = E_{a~pi}[min_i Qbar_i(s, a) - alpha log pi(a|s)], the mean over `actions` reparameterized
        samples per state: (..., obs_dim) -> (...). Differentiable in `obs` (through the policy's sample too);
        the target critics' parameters never get gradients."""
        flat = obs.reshape(-1, obs.shape[-1])
        repeated = flat.repeat(actions, 1) if actions > 1 else flat  # (actions * n, obs_dim)
        action, log_prob = self.actor.sample(repeated)
        soft_q = torch.amin(self.critic_target(repeated, action, detach_params=True), dim=0) - self.alpha() * log_prob
        return soft_q.reshape(actions, -1).mean(dim=0).reshape(obs.shape[:-1])

    def snapshot(self) -> dict[str, Any]:
        """What a soft value V(s) = E_pi[min Q_target - alpha log pi] needs (harness/experiments/snapshot_models.py)."""
        return {"actor": self.actor.state_dict(), "critic_target": self.critic_target.state_dict(),
                "alpha": self.alpha().clone()}

    def state_dict(self) -> dict[str, Any]:
        state = {
            "actor": self.actor.state_dict(), "critic": self.critic.state_dict(),
            "critic_target": self.critic_target.state_dict(),
            "actor_optimizer": self.actor_optimizer.state_dict(),
            "critic_optimizer": self.critic_optimizer.state_dict(),
        }
        return state | self.temperature.state_dict()

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.actor.load_state_dict(state["actor"])
        self.critic.load_state_dict(state["critic"])
        self.critic_target.load_state_dict(state["critic_target"])
        self.actor_optimizer.load_state_dict(state["actor_optimizer"])
        self.critic_optimizer.load_state_dict(state["critic_optimizer"])
        self.temperature.load_state_dict(state)


def train(ctx: RunContext, hp: SACHyperparameters) -> SACAgent:
    return train_off_policy(ctx, hp, lambda obs_dim, act_dim: SACAgent(obs_dim, act_dim, hp, ctx.device), "sac")
