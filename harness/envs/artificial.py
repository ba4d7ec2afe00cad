"""The VAML report's artificial environment (Sec. 5.1, App. C): random stochastic dynamics, a random value function.

State in R^11, action in [-1, 1]^3 (Hopper's spaces), horizon 200, s0 ~ N(0, I), reward 0, a uniform-random policy.
The true dynamics are a randomly initialized GaussianDynamicsModel with two hidden layers of width h (Swish), built
as the authors' script builds it, and transitions are sampled from it; the value function is a fixed random MLP (64 ReLU units, orthogonal init, gain 1).
Everything is a function of (seed, h) alone, so every condition of one seed and width sees the same environment,
data and value function.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from harness.algorithms.dynamics_model import GaussianDynamicsModel, ModelTransitions
from harness.run.seeding import derive_seed

OBS_DIM = 11  # Hopper-v3's observation size (App. C)
ACT_DIM = 3  # Hopper-v3's action size (App. C)
HORIZON = 200  # App. C
VALUE_HIDDEN = 64  # App. C: "a single-layer MLP with 64 hidden units and ReLU nonlinearities"


def true_hidden_sizes(width: int) -> tuple[int, ...]:
    """The true dynamics' hidden layers: two of width h (Sec. 5.1, 'a randomly initialized 2-layer MLP')."""
    return (width, width)


def make_true_dynamics(seed: int, width: int, bounded: str = "log_std") -> GaussianDynamicsModel:
    """As the authors' script builds it (daml-for-ac experiments/experiment2.py:257-277, raylab 0.14.17): no
    encoder initializer named (PyTorch's weights, zero biases), raylab's NormalParams head (orthogonal gain 0.01),
    log std softly in the fixed [-20, 2]. Drawn from its own (seed, h) stream."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(derive_seed(seed, "vaml-true-dynamics", width))
        model = GaussianDynamicsModel(OBS_DIM, ACT_DIM, true_hidden_sizes(width), bounded=bounded)
    model.requires_grad_(False)
    return model


class RandomValue(nn.Module):
    """V(s): 11 -> 64 ReLU -> 1, orthogonal weights with gain 1 (App. C), zero biases; never trained."""

    def __init__(self, seed: int, width: int):
        super().__init__()
        with torch.random.fork_rng(devices=[]):  # nn.Linear's own init draws from the global stream; keep it untouched
            self.hidden = nn.Linear(OBS_DIM, VALUE_HIDDEN)
            self.out = nn.Linear(VALUE_HIDDEN, 1)
        generator = torch.Generator().manual_seed(derive_seed(seed, "vaml-value", width))
        for layer in (self.hidden, self.out):
            nn.init.orthogonal_(layer.weight, gain=1.0, generator=generator)
            nn.init.zeros_(layer.bias)
        self.requires_grad_(False)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """(..., obs_dim) -> (...,); differentiable in obs (the VAML loss's pathwise gradient goes through it)."""
        return self.out(torch.relu(self.hidden(obs))).squeeze(-1)


@dataclass(frozen=True)
class ArtificialEnvironment:
    seed: int
    width: int
    dynamics: GaussianDynamicsModel
    value: RandomValue


def make_artificial_environment(seed: int, width: int, bounded: str = "log_std") -> ArtificialEnvironment:
    """`bounded`: what the head's bounds hold (GaussianDynamicsModel); the models fit to it use the same."""
    return ArtificialEnvironment(seed, width, make_true_dynamics(seed, width, bounded), RandomValue(seed, width))


@torch.no_grad()
def rollout(dynamics: GaussianDynamicsModel, episodes: int, generator: torch.Generator,
            horizon: int = HORIZON) -> tuple[ModelTransitions, torch.Tensor]:
    """`episodes` uniform-random-policy episodes side by side; (transitions in time-major order, the
    per-step mean |s| over episodes and dimensions, shape (horizon,), for the state-magnitude check)."""
    obs = torch.randn(episodes, OBS_DIM, generator=generator)  # s0 ~ N(0, I)
    all_obs, all_act, all_next = [], [], []
    magnitude = torch.empty(horizon)
    for t in range(horizon):
        act = torch.rand(episodes, ACT_DIM, generator=generator) * 2 - 1  # (episodes, act_dim), U[-1, 1]
        next_obs = dynamics.sample(obs, act, 1, generator)[0]  # (episodes, obs_dim)
        all_obs.append(obs)
        all_act.append(act)
        all_next.append(next_obs)
        magnitude[t] = next_obs.abs().mean()
        obs = next_obs
    return ModelTransitions(torch.cat(all_obs), torch.cat(all_act), torch.cat(all_next)), magnitude


def collect(env: ArtificialEnvironment, train_size: int, test_size: int,
            horizon: int = HORIZON) -> tuple[ModelTransitions, ModelTransitions, torch.Tensor]:
    """Train and test transitions as the authors' script draws them: whole episodes from one pool, shuffled,
    then cut into train and test. Returns (train, test, per-step mean |s|)."""
    generator = torch.Generator().manual_seed(derive_seed(env.seed, "vaml-rollout", env.width))
    needed = train_size + test_size
    episodes = -(-needed // horizon)
    pool, magnitude = rollout(env.dynamics, episodes, generator, horizon)
    order = torch.randperm(len(pool), generator=generator)[:needed]
    return pool.subset(order[:train_size]), pool.subset(order[train_size:]), magnitude
