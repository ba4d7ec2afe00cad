"""Learned dynamics for the VAML study (Voelcker-style value-aware model learning, shared/protocols/vaml.md).

The model is a residual diagonal Gaussian: s' = s + mu(s, a) + sigma(s, a) * xi, an MLP with Swish and an
input-dependent log-variance held inside learnable soft bounds (the authors' code, after PETS). Three losses:
- MLE (Eq. 6): the Gaussian negative log-likelihood of the observed s', plus the bounds penalty;
- VAML (Eq. 9): (V(s') - mean_k V(s'_k))^2, s'_k reparameterized model samples (pathwise gradients);
- the mixture (Eq. 10): alpha * MLE + (1 - alpha) * VAML, alpha "the MLE coefficient".
The value-aware error (Eq. 8) is the VAML loss evaluated on test transitions, with more samples.

`fit_model` trains with Adam, a validation set and early stopping by patience (PyTorch Lightning's
EarlyStopping as the authors used it: any decrease counts as an improvement, and the last weights are kept).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, NamedTuple, Optional

import torch
from torch import nn
from torch.nn import functional as F

ValueFunction = Callable[[torch.Tensor], torch.Tensor]
"""States (..., obs_dim) -> values (...,); differentiable in its input (its own parameters frozen)."""

LOG_2PI = math.log(2 * math.pi)


class Transitions(NamedTuple):
    obs: torch.Tensor  # (n, obs_dim)
    act: torch.Tensor  # (n, act_dim)
    next_obs: torch.Tensor  # (n, obs_dim)

    def __len__(self) -> int:
        return self.obs.shape[0]

    def subset(self, index: torch.Tensor) -> "Transitions":
        return Transitions(self.obs[index], self.act[index], self.next_obs[index])


def _linear_stack(sizes: list[int]) -> nn.ModuleList:
    return nn.ModuleList(nn.Linear(a, b) for a, b in zip(sizes[:-1], sizes[1:]))


class GaussianDynamicsModel(nn.Module):
    """P(s' | s, a) = N(s + mu(s, a), diag(exp(logvar(s, a)))), logvar softly inside [min_logvar, max_logvar]."""

    def __init__(self, obs_dim: int, act_dim: int, hidden_sizes: tuple[int, ...], min_logvar: float = -20.0,
                 max_logvar: float = 2.0, init: str = "default"):
        super().__init__()
        self.obs_dim = obs_dim
        self.layers = _linear_stack([obs_dim + act_dim, *hidden_sizes, 2 * obs_dim])
        # Learnable soft bounds, initialized at the protocol's [-20, 2] (authors' code; PETS, Chua et al. 2018).
        self.max_logvar = nn.Parameter(torch.full((obs_dim,), float(max_logvar)))
        self.min_logvar = nn.Parameter(torch.full((obs_dim,), float(min_logvar)))
        if init == "orthogonal":
            for layer in self.layers:
                nn.init.orthogonal_(layer.weight)
                nn.init.zeros_(layer.bias)
        elif init == "glorot":
            for layer in self.layers:
                nn.init.xavier_uniform_(layer.weight)
                nn.init.zeros_(layer.bias)
        elif init != "default":
            raise ValueError(f"unknown init {init!r} (default, orthogonal, glorot)")

    def forward(self, obs: torch.Tensor, act: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(mean of s', log-variance of s'), each (..., obs_dim)."""
        x = torch.cat([obs, act], dim=-1)
        last = len(self.layers) - 1
        for i, layer in enumerate(self.layers):
            x = layer(x)
            if i < last:
                x = F.silu(x)  # Swish
        delta, raw_logvar = x.split(self.obs_dim, dim=-1)
        logvar = self.max_logvar - F.softplus(self.max_logvar - raw_logvar)
        logvar = self.min_logvar + F.softplus(logvar - self.min_logvar)
        return obs + delta, logvar

    def sample(self, obs: torch.Tensor, act: torch.Tensor, n: int,
               generator: Optional[torch.Generator] = None) -> torch.Tensor:
        """n reparameterized next states per row: (n, batch, obs_dim), differentiable in the model's parameters."""
        mean, logvar = self(obs, act)
        noise = torch.randn((n, *mean.shape), generator=generator, dtype=mean.dtype, device=mean.device)
        return mean + (0.5 * logvar).exp() * noise

    def freeze_logvar_bounds(self) -> None:
        """Keep the soft bounds where they were initialized (the authors' supervised experiments do)."""
        self.max_logvar.requires_grad_(False)
        self.min_logvar.requires_grad_(False)

    def bounds_penalty(self) -> torch.Tensor:
        """0.01 sum(max_logvar) - 0.01 sum(min_logvar): keeps the learnable bounds tight (authors' code)."""
        return 0.01 * self.max_logvar.sum() - 0.01 * self.min_logvar.sum()


# -- losses ------------------------------------------------------------------------------------------------


def gaussian_nll(mean: torch.Tensor, logvar: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Per-row -log N(target; mean, diag(exp(logvar))), summed over dimensions (nats): shape (...,)."""
    return 0.5 * (logvar + (target - mean).pow(2) * torch.exp(-logvar) + LOG_2PI).sum(dim=-1)


def mle_loss(model: GaussianDynamicsModel, batch: Transitions) -> torch.Tensor:
    """Eq. 6 as the authors optimize it: mean NLL of s' plus the log-variance bounds penalty."""
    mean, logvar = model(batch.obs, batch.act)
    return gaussian_nll(mean, logvar, batch.next_obs).mean() + model.bounds_penalty()


def value_gaps(model: GaussianDynamicsModel, value: ValueFunction, batch: Transitions, samples: int,
               generator: Optional[torch.Generator] = None,
               observed_value: Optional[ValueFunction] = None) -> torch.Tensor:
    """Per row: V(s') - (1/K) sum_k V(s'_k), s'_k ~ P_hat(s, a) reparameterized (the bracket of Eq. 8/9).

    `observed_value` (default `value`) scores the observed s': a stochastic V (a soft value by policy samples)
    may average more samples there, where nothing else averages its noise.
    """
    predicted = value(model.sample(batch.obs, batch.act, samples, generator)).mean(dim=0)
    with torch.no_grad():
        observed = (observed_value or value)(batch.next_obs)
    return observed - predicted


def vaml_loss(model: GaussianDynamicsModel, value: ValueFunction, batch: Transitions, samples: int,
              generator: Optional[torch.Generator] = None) -> torch.Tensor:
    """Eq. 9: the mean squared value gap. (The authors' code halves it; Eq. 9 and Eq. 8 do not, nor does this.)"""
    return value_gaps(model, value, batch, samples, generator).pow(2).mean()


def model_loss(model: GaussianDynamicsModel, value: Optional[ValueFunction], batch: Transitions,
               mle_coefficient: float, samples: int, generator: Optional[torch.Generator] = None) -> torch.Tensor:
    """Eq. 10: alpha * L_MLE + (1 - alpha) * L_VAML; alpha = 1 needs no value function."""
    loss = torch.zeros((), dtype=batch.obs.dtype, device=batch.obs.device)
    if mle_coefficient > 0:
        loss = loss + mle_coefficient * mle_loss(model, batch)
    if mle_coefficient < 1:
        if value is None:
            raise ValueError("a VAML loss (MLE coefficient < 1) needs a value function")
        loss = loss + (1 - mle_coefficient) * vaml_loss(model, value, batch, samples, generator)
    return loss


# -- evaluation --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ModelScores:
    value_aware_error: float
    """Eq. 8 on the given transitions: mean over rows of (V(s') - E_P_hat V)^2, E by `samples` draws."""
    nll: float
    """Mean Gaussian NLL of s' (nats per transition, no bounds penalty)."""
    mean_std: float
    """Mean over rows and dimensions of the predicted standard deviation (does VAML's variance collapse?)."""


@torch.no_grad()
def score_model(model: GaussianDynamicsModel, value: Optional[ValueFunction], data: Transitions, samples: int,
                generator: Optional[torch.Generator] = None, chunk: int = 4096,
                observed_value: Optional[ValueFunction] = None) -> ModelScores:
    squared, nll, std, n = 0.0, 0.0, 0.0, len(data)
    for start in range(0, n, chunk):
        part = data.subset(torch.arange(start, min(start + chunk, n)))
        mean, logvar = model(part.obs, part.act)
        nll += float(gaussian_nll(mean, logvar, part.next_obs).sum())
        std += float((0.5 * logvar).exp().mean(dim=-1).sum())
        if value is not None:
            squared += float(value_gaps(model, value, part, samples, generator, observed_value).pow(2).sum())
    return ModelScores(squared / n if value is not None else float("nan"), nll / n, std / n)


# -- training ----------------------------------------------------------------------------------------------


class EarlyStopping:
    """Stop when the validation loss has not decreased for `patience` consecutive epochs (min_delta = 0)."""

    def __init__(self, patience: int):
        self.patience = patience
        self.best = math.inf
        self.best_epoch = -1
        self.bad_epochs = 0

    def update(self, epoch: int, loss: float) -> bool:
        """Record epoch `epoch`'s validation loss; True when training should stop after it."""
        if loss < self.best:
            self.best, self.best_epoch, self.bad_epochs = loss, epoch, 0
        else:
            self.bad_epochs += 1
        return self.bad_epochs >= self.patience


@dataclass(frozen=True)
class FitConfig:
    mle_coefficient: float
    learning_rate: float = 1e-3
    weight_decay: float = 0.0
    batch_size: int = 128
    max_epochs: int = 1000
    max_steps: Optional[int] = None
    """Stop after this many gradient steps as well (the MBAC refits: 20 epochs or 200 steps)."""
    patience: int = 3
    samples: int = 10
    """K, model samples per transition in the VAML loss (protocol: 10)."""


@dataclass
class FitResult:
    epochs: int
    steps: int
    best_epoch: int
    stopped_early: bool
    validation_losses: list[float] = field(default_factory=list)


def fit_model(model: GaussianDynamicsModel, train: Transitions, validation: Transitions,
              value: Optional[ValueFunction], config: FitConfig, generator: torch.Generator,
              optimizer: Optional[torch.optim.Optimizer] = None,
              on_epoch: Optional[Callable[[int, float], None]] = None) -> FitResult:
    """Minimize Eq. 10 by Adam on shuffled minibatches; validate (the same loss) after every epoch.

    All randomness (shuffling, model samples) comes from `generator`, so a fit is reproducible. A caller that
    refits the same model repeatedly (the model-based actor-critic) passes its optimizer to keep Adam's state.
    `on_epoch(epochs_done, validation_loss)` is called after every validation (progress logging).
    """
    if optimizer is None:
        optimizer = torch.optim.Adam(model.parameters(), lr=config.learning_rate, weight_decay=config.weight_decay)
    stopper = EarlyStopping(config.patience)
    result = FitResult(epochs=0, steps=0, best_epoch=-1, stopped_early=False)
    n = len(train)
    for epoch in range(config.max_epochs):
        order = torch.randperm(n, generator=generator, device=generator.device)
        for start in range(0, n, config.batch_size):
            batch = train.subset(order[start:start + config.batch_size])
            loss = model_loss(model, value, batch, config.mle_coefficient, config.samples, generator)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            result.steps += 1
            if config.max_steps is not None and result.steps >= config.max_steps:
                break
        result.epochs = epoch + 1
        val = validation_loss(model, value, validation, config, generator)
        result.validation_losses.append(val)
        if on_epoch is not None:
            on_epoch(result.epochs, val)
        if stopper.update(epoch, val):
            result.stopped_early = True
            break
        if config.max_steps is not None and result.steps >= config.max_steps:
            break
    result.best_epoch = stopper.best_epoch
    return result


def validation_loss(model: GaussianDynamicsModel, value: Optional[ValueFunction], data: Transitions,
                    config: FitConfig, generator: torch.Generator, chunk: int = 4096) -> float:
    total = 0.0
    with torch.no_grad():
        for start in range(0, len(data), chunk):
            part = data.subset(torch.arange(start, min(start + chunk, len(data))))
            total += float(model_loss(model, value, part, config.mle_coefficient, config.samples, generator)) * len(part)
    return total / len(data)


def split(data: Transitions, fractions: tuple[float, ...], generator: torch.Generator) -> list[Transitions]:
    """Shuffle once and cut into consecutive parts of the given fractions (the last part takes the rest)."""
    order = torch.randperm(len(data), generator=generator, device=generator.device)
    parts, start = [], 0
    for i, fraction in enumerate(fractions):
        end = len(data) if i == len(fractions) - 1 else start + int(round(fraction * len(data)))
        parts.append(data.subset(order[start:end]))
        start = end
    return parts
