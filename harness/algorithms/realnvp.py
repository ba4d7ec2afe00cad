"""A conditional RealNVP flow (Dinh et al. 2016), the bijection of the latent space policy (Haarnoja et al. 2018a).

Each affine coupling layer keeps one set of dimensions and scales and shifts the others by functions of the kept
ones and of a condition c (the state embedding): y_keep = x_keep, y_move = x_move * exp(g(x_keep, c)) + t(x_keep, c).
Consecutive layers swap the sets, so after two layers every dimension has been transformed. The sets alternate
dimension by dimension (a checkerboard, as the authors' code, haarnoja/sac sac/distributions/real_nvp_bijector.py);
with one dimension there is nothing to keep and every layer is an affine map of x conditioned on c alone.
"""

from __future__ import annotations

from typing import cast

import torch
from torch import nn

from harness.algorithms.layers import sequential_mlp


def coupling_masks(dim: int, layers: int) -> list[torch.Tensor]:
    """Per layer, 1.0 where the layer transforms a dimension and 0.0 where it keeps it."""
    if dim == 1:
        return [torch.ones(1) for _ in range(layers)]
    parity = torch.arange(dim) % 2
    return [(parity == (i % 2)).float() for i in range(layers)]


class AffineCoupling(nn.Module):
    mask: torch.Tensor  # a registered buffer (nn.Module's __getattr__ types it Tensor | Module)

    def __init__(self, mask: torch.Tensor, condition_dim: int, hidden_sizes: tuple[int, ...],
                 identity_init: bool = False):
        super().__init__()
        self.register_buffer("mask", mask)
        dim = mask.numel()

        def net() -> nn.Sequential:
            layers = sequential_mlp([dim + condition_dim, *hidden_sizes, dim], "tanh")  # tanh, as the authors' code
            if identity_init:
                # g = t = 0: the layer starts as the identity (the report's Sec. 3.3 initialization of a new level).
                out = cast(nn.Linear, layers[-1])
                nn.init.zeros_(out.weight)
                nn.init.zeros_(out.bias)
            return layers

        self.scale_net = net()
        self.translation_net = net()

    def _scale_and_shift(self, kept: torch.Tensor, condition: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        inputs = torch.cat([kept, condition], dim=-1)
        # Only the moved dimensions are scaled or shifted: masking makes the kept ones exactly identity.
        return self.scale_net(inputs) * self.mask, self.translation_net(inputs) * self.mask

    def forward(self, x: torch.Tensor, condition: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """y and log|det dy/dx| (batch,)."""
        log_scale, shift = self._scale_and_shift(x * (1 - self.mask), condition)
        return x * torch.exp(log_scale) + shift, log_scale.sum(-1)

    def inverse(self, y: torch.Tensor, condition: torch.Tensor) -> torch.Tensor:
        log_scale, shift = self._scale_and_shift(y * (1 - self.mask), condition)  # kept dims of y equal x's
        return (y - shift) * torch.exp(-log_scale)


class ConditionalRealNVP(nn.Module):
    """f(h; c): a stack of affine couplings with alternating masks, with its exact log-determinant."""

    def __init__(self, dim: int, condition_dim: int, layers: int, hidden_sizes: tuple[int, ...],
                 identity_init: bool = False):
        super().__init__()
        self.couplings = nn.ModuleList(
            AffineCoupling(mask, condition_dim, hidden_sizes, identity_init) for mask in coupling_masks(dim, layers)
        )

    def forward(self, h: torch.Tensor, condition: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        log_det = torch.zeros(h.shape[:-1], dtype=h.dtype, device=h.device)
        x = h
        for coupling in self.couplings:
            x, layer_log_det = coupling(x, condition)
            log_det = log_det + layer_log_det
        return x, log_det

    def inverse(self, x: torch.Tensor, condition: torch.Tensor) -> torch.Tensor:
        for coupling in reversed(self.couplings):
            x = cast(AffineCoupling, coupling).inverse(x, condition)  # a ModuleList yields plain Modules
        return x
