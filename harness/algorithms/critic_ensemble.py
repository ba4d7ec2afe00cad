"""Twin soft Q-functions as one batched ensemble, the Polyak update, and the soft Bellman target."""

from __future__ import annotations

import math

import torch
from torch import nn

from harness.algorithms.layers import ACTIVATIONS


class EnsembleQ(nn.Module):
    """`n_members` independent MLPs Q(s, a) evaluated in one batched matmul per layer (baddbmm).

    Each member is initialized exactly as an `nn.Linear` stack would be (uniform +-1/sqrt(fan_in) weights and
    biases), so the ensemble is the same function class and prior as separate critics, only faster.
    """

    def __init__(self, obs_dim: int, act_dim: int, hidden_sizes: tuple[int, ...], activation: str, n_members: int = 2):
        super().__init__()
        self.n_members = n_members
        self.obs_dim = obs_dim
        self.activation_name = activation
        self.activation = ACTIVATIONS[activation]
        sizes = [obs_dim + act_dim, *hidden_sizes, 1]
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
            bound = 1.0 / math.sqrt(fan_in)
            self.weights.append(nn.Parameter(torch.empty(n_members, fan_in, fan_out).uniform_(-bound, bound)))
            self.biases.append(nn.Parameter(torch.empty(n_members, 1, fan_out).uniform_(-bound, bound)))

    def forward(self, obs: torch.Tensor, act: torch.Tensor, detach_params: bool = False) -> torch.Tensor:
        """Q-values (n_members, batch). `detach_params` keeps gradients w.r.t. the inputs only (actor losses)."""
        x = torch.cat([obs, act], dim=-1)  # (batch, obs_dim + act_dim)
        x = x.unsqueeze(0).expand(self.n_members, *x.shape)  # (n_members, batch, in)
        last = len(self.weights) - 1
        for i, (weight, bias) in enumerate(zip(self.weights, self.biases)):
            if detach_params:
                weight, bias = weight.detach(), bias.detach()
            x = torch.baddbmm(bias, x, weight)
            if i < last:
                x = self.activation(x)
        return x.squeeze(-1)


@torch.no_grad()
def polyak_update(target: nn.Module, source: nn.Module, tau: float) -> None:
    """target <- (1 - tau) target + tau source, in place; tau = 1 copies, tau = 0 leaves target unchanged."""
    target_params: list[torch.Tensor] = list(target.parameters())
    source_params: list[torch.Tensor] = list(source.parameters())
    torch._foreach_lerp_(target_params, source_params, tau)


def soft_bellman_target(
    reward: torch.Tensor, terminated: torch.Tensor, next_q: torch.Tensor, next_log_prob: torch.Tensor,
    alpha: torch.Tensor | float, gamma: float,
) -> torch.Tensor:
    """y = r + gamma (1 - terminated) (Q'(s', a') - alpha log pi(a'|s')); time-limit truncation still bootstraps."""
    return reward + gamma * (1.0 - terminated) * (next_q - alpha * next_log_prob)
