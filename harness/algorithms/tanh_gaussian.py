"""The tanh-squashed diagonal Gaussian policy of SAC, with the exact change-of-variables log-probability."""

from __future__ import annotations

import math

import torch
from torch import nn

from harness.algorithms.layers import ACTIVATIONS, PolicyNetwork, linear_stack

_LOG_SQRT_2PI = 0.5 * math.log(2 * math.pi)


def tanh_log_det_jacobian(pre_tanh: torch.Tensor) -> torch.Tensor:
    """sum_i log(1 - tanh(u_i)^2), computed as 2 (log 2 - u - softplus(-2u)) so it stays finite for large |u|."""
    return (2.0 * (math.log(2.0) - pre_tanh - nn.functional.softplus(-2.0 * pre_tanh))).sum(-1)


def gaussian_log_prob(noise: torch.Tensor, log_std: torch.Tensor | float | None = None) -> torch.Tensor:
    """log N(x; mean, std) of a diagonal Gaussian, summed over the last dimension, from the standardized
    noise = (x - mean) / std (which samplers have exactly, so no division is needed) and log std (a tensor
    broadcasting with noise or one number; None for the standard normal)."""
    log_density = -0.5 * noise.pow(2)
    if log_std is not None:
        log_density = log_density - log_std
    return (log_density - _LOG_SQRT_2PI).sum(-1)


class TanhGaussianActor(PolicyNetwork):
    """pi(a|s): a = tanh(u), u ~ N(mean(s), std(s)); log pi(a|s) = log N(u) - sum log(1 - tanh(u)^2)."""

    def __init__(self, obs_dim: int, act_dim: int, hidden_sizes: tuple[int, ...], activation: str,
                 log_std_bounds: tuple[float, float]):
        super().__init__()
        self.hidden = linear_stack([obs_dim, *hidden_sizes])
        self.activation = ACTIVATIONS[activation]
        self.head = nn.Linear(hidden_sizes[-1] if hidden_sizes else obs_dim, 2 * act_dim)  # mean and log std
        self.log_std_min, self.log_std_max = log_std_bounds

    def distribution(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        x = obs
        for layer in self.hidden:
            x = self.activation(layer(x))
        mean, log_std = self.head(x).chunk(2, dim=-1)
        return mean, log_std.clamp(self.log_std_min, self.log_std_max)

    def sample(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Reparameterized action (batch, act_dim) in (-1, 1) and its log-probability (batch,)."""
        mean, log_std = self.distribution(obs)
        noise = torch.randn_like(mean)
        pre_tanh = mean + log_std.exp() * noise
        log_prob = gaussian_log_prob(noise, log_std) - tanh_log_det_jacobian(pre_tanh)
        return torch.tanh(pre_tanh), log_prob

    def deterministic(self, obs: torch.Tensor) -> torch.Tensor:
        """The mean action tanh(mean(s)), used for evaluation."""
        mean, _ = self.distribution(obs)
        return torch.tanh(mean)
