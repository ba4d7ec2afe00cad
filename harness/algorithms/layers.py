"""The networks' building blocks: activations by name and the two ways the agents stack linear layers."""

from __future__ import annotations

import torch
from torch import nn

# In place: every caller applies them to a fresh layer output that no backward pass reads, so this saves an
# allocation per layer and lets the backward pass work from the output (ELU's backward: 1.4x faster here;
# ReLU's and tanh's results are bit-identical to the out-of-place ops').
ACTIVATIONS = {"relu": torch.relu_, "elu": nn.functional.elu_, "tanh": torch.tanh_}

ACTIVATION_MODULES: dict[str, type[nn.Module]] = {"relu": nn.ReLU, "elu": nn.ELU, "tanh": nn.Tanh}
"""The same activations as modules, for nn.Sequential stacks and Stable-Baselines3's `activation_fn`."""


def linear_stack(sizes: list[int]) -> nn.ModuleList:
    """Linear layers sizes[0] -> sizes[1] -> ... with torch's default initialization, made in order."""
    return nn.ModuleList(nn.Linear(a, b) for a, b in zip(sizes[:-1], sizes[1:]))


def sequential_mlp(sizes: list[int], activation: str, *, activate_output: bool = False) -> nn.Sequential:
    """Linear layers with an activation module between them (and after the last one if `activate_output`)."""
    layers: list[nn.Module] = []
    for index, layer in enumerate(linear_stack(sizes)):
        layers.append(layer)
        if activate_output or index < len(sizes) - 2:
            layers.append(ACTIVATION_MODULES[activation]())
    return nn.Sequential(*layers)


class MLP(nn.Module):
    """Linear layers with an in-place activation between them and none after the output."""

    def __init__(self, sizes: list[int], activation: str):
        super().__init__()
        self.layers = linear_stack(sizes)
        self.activation = ACTIVATIONS[activation]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for i, layer in enumerate(self.layers):
            x = layer(x)
            if i < len(self.layers) - 1:
                x = self.activation(x)
        return x


class PolicyNetwork(nn.Module):
    """What an off-policy agent's actor is: a reparameterized sample with its log-probability, and a deterministic
    action (harness/algorithms/tanh_gaussian.py, harness/algorithms/lsp.py)."""

    def sample(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        raise NotImplementedError

    def deterministic(self, obs: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError
