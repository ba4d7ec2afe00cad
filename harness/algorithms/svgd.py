"""SVGD as an invertible sampler whose density is known in closed form (Messaoud et al. 2024, S2AC, Sec. 3).

Particles `x` have shape (..., m, d): any batch of states in front, m particles of dimension d. One step:

    x_i <- x_i + eps * phi(x_i),   phi(x_i) = (1/m) sum_j [ k(x_j, x_i) score(x_j) + grad_{x_j} k(x_j, x_i) ]

with the RBF kernel k(x, y) = exp(-gamma |x - y|^2), gamma = 1 / (2 sigma^2). By the change of variables, to first
order in eps, log q_{l+1}(x_i') = log q_l(x_i) - eps * Tr(d phi(x_i) / d x_i) (Eq. 10-11). Three estimators of
that trace are implemented (the authors': SafaMessaoud/S2AC-Energy-Based-RL-with-Stein-Soft-Actor-Critic@07b7e7c
STAC/actors/actor_svgd.py:77-78):

- "authors":    the S2AC code's sum over j != i, divided by m - 1;
- "mean_field": every j with 1/m, the expectation variable held apart from x_i (the self term adds 2 gamma d / m);
- "jacobian":   the exact trace of d phi(x_i) / d x_i with the other particles fixed (what autograd of phi_i gives):
                the j != i terms over m plus the self term Laplacian(log p)(x_i) / m.

Only first derivatives and dot products are needed for the first two; "jacobian" needs the Laplacian of the
log-target, which the caller supplies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Literal, Union

import torch

Bandwidth = Union[Literal["authors", "median"], float]
Estimator = Literal["authors", "mean_field", "jacobian"]
ScoreFunction = Callable[[torch.Tensor], torch.Tensor]
"""x (..., m, d) -> grad_x log p(x) (..., m, d); may keep a graph (for the actor loss)."""
LaplacianFunction = Callable[[torch.Tensor], torch.Tensor]
"""x (..., m, d) -> Laplacian of log p at x (..., m)."""


@dataclass(frozen=True)
class Kernel:
    value: torch.Tensor  # (..., m, m): k(x_i, x_j)
    difference: torch.Tensor  # (..., m, m, d): x_i - x_j
    squared_distance: torch.Tensor  # (..., m, m)
    gamma: torch.Tensor  # (..., 1, 1): 1 / (2 sigma^2)


def squared_bandwidth(squared_distance: torch.Tensor, rule: Bandwidth) -> torch.Tensor:
    """sigma^2 per particle set, (..., 1, 1), from detached distances (the bandwidth is not differentiated).

    "authors": (mean of the m x m squared distances / 2) / (2 log(m + 1)), the S2AC code's default rule;
    "median":  median of the m x m squared distances / (2 log(m + 1)) (Liu & Wang 2016's heuristic, in the
               code's normalization); a number fixes sigma itself.
    """
    m = squared_distance.shape[-1]
    if isinstance(rule, (int, float)):
        return torch.full_like(squared_distance[..., :1, :1], float(rule) ** 2)
    flat = squared_distance.detach().flatten(-2)
    if rule == "authors":
        spread = flat.mean(-1) / 2.0
    elif rule == "median":
        spread = flat.median(-1).values
    else:
        raise ValueError(f"unknown bandwidth rule {rule!r}")
    return (spread / (2.0 * math.log(m + 1.0)))[..., None, None]


def rbf_kernel(x: torch.Tensor, bandwidth: Bandwidth) -> Kernel:
    difference = x.unsqueeze(-2) - x.unsqueeze(-3)  # (..., m, m, d)
    squared_distance = difference.pow(2).sum(-1)
    # The code adds 1e-8 so identical particles do not divide by zero.
    gamma = 1.0 / (2.0 * squared_bandwidth(squared_distance, bandwidth) + 1e-8)
    return Kernel(torch.exp(-gamma * squared_distance), difference, squared_distance, gamma)


def stein_direction(score: torch.Tensor, kernel: Kernel) -> torch.Tensor:
    """phi(x_i) (..., m, d): kernel-weighted scores (attraction) plus kernel gradients (repulsion)."""
    m = score.shape[-2]
    attraction = kernel.value @ score  # sum_j k_ij score_j (k is symmetric)
    # sum_j grad_{x_j} k(x_j, x_i) = sum_j 2 gamma (x_i - x_j) k_ij
    repulsion = 2.0 * kernel.gamma * (kernel.value.unsqueeze(-1) * kernel.difference).sum(-2)
    return (attraction + repulsion) / m


def stein_divergence(score: torch.Tensor, kernel: Kernel, estimator: Estimator,
                     laplacian: torch.Tensor | None = None) -> torch.Tensor:
    """Tr(d phi(x_i) / d x_i) per particle (..., m), by the chosen estimator (module docstring)."""
    m, d = score.shape[-2], score.shape[-1]
    gamma = kernel.gamma
    # For j != i: grad_{x_i} k_ij . score_j = -2 gamma k_ij (x_i - x_j) . score_j
    drift = -2.0 * gamma * kernel.value * (kernel.difference * score.unsqueeze(-3)).sum(-1)  # (..., m, m)
    # For j != i: Tr grad_{x_i} [2 gamma (x_i - x_j) k_ij] = k_ij (2 gamma d - 4 gamma^2 |x_i - x_j|^2)
    spread = kernel.value * (2.0 * gamma * d - 4.0 * gamma**2 * kernel.squared_distance)
    off_diagonal = 1.0 - torch.eye(m, dtype=score.dtype, device=score.device)
    cross = ((drift + spread) * off_diagonal).sum(-1)  # (..., m), j != i
    if estimator == "authors":
        if m < 2:
            raise ValueError("the 'authors' estimator averages over the other particles: it needs m >= 2")
        return cross / (m - 1)
    if estimator == "mean_field":
        return (cross + 2.0 * gamma.squeeze(-1) * d) / m
    if estimator == "jacobian":
        if laplacian is None:
            raise ValueError("the 'jacobian' estimator needs the Laplacian of the log-target")
        return (cross + laplacian) / m
    raise ValueError(f"unknown estimator {estimator!r}")


@dataclass(frozen=True)
class SVGDResult:
    particles: torch.Tensor  # (..., m, d) after the last step
    log_density: torch.Tensor  # (..., m): log q_L of each final particle
    score: torch.Tensor  # (..., m, d): the score at the particles before the last step (reused by callers)


def svgd_unroll(x: torch.Tensor, log_q0: torch.Tensor, score_fn: ScoreFunction, steps: int, step_size: float,
                bandwidth: Bandwidth = "authors", estimator: Estimator = "authors",
                laplacian_fn: LaplacianFunction | None = None) -> SVGDResult:
    """Run `steps` SVGD steps from particles x (..., m, d) with densities log_q0 (..., m), tracking log q.

    The score is computed once per step and serves both the particle update and the density update. Whether
    gradients flow through the unrolled steps (the S2AC actor loss needs them) is up to `score_fn`: it must
    build its graph (`create_graph=True`) when they should.
    """
    if steps < 0 or step_size <= 0:
        raise ValueError("steps must be >= 0 and step_size > 0")
    log_q = log_q0
    score = torch.zeros_like(x)
    for _ in range(steps):
        score = score_fn(x)
        kernel = rbf_kernel(x, bandwidth)
        laplacian = laplacian_fn(x) if estimator == "jacobian" and laplacian_fn is not None else None
        log_q = log_q - step_size * stein_divergence(score, kernel, estimator, laplacian)
        x = x + step_size * stein_direction(score, kernel)
    return SVGDResult(x, log_q, score)


def stein_jacobian(score: torch.Tensor, kernel: Kernel, hessian: torch.Tensor) -> torch.Tensor:
    """d phi(x_i) / d x_i with the other particles fixed, (..., m, d, d), in closed form:

    (1/m) [ sum_{j != i} k_ij ( -2 gamma score_j (x_i - x_j)^T + 2 gamma I - 4 gamma^2 (x_i - x_j)(x_i - x_j)^T )
            + Hessian(log p)(x_i) ].
    Its trace is the "jacobian" estimator; its log-determinant gives the exact per-step log-density change.
    """
    m, d = score.shape[-2], score.shape[-1]
    gamma = kernel.gamma.unsqueeze(-1)  # (..., 1, 1, 1)
    off_diagonal = (1.0 - torch.eye(m, dtype=score.dtype, device=score.device)).unsqueeze(-1).unsqueeze(-1)
    k = kernel.value.unsqueeze(-1).unsqueeze(-1) * off_diagonal  # (..., m, m, 1, 1), zero for j = i
    diff = kernel.difference  # (..., i, j, d): x_i - x_j
    score_j = score.unsqueeze(-3).expand_as(diff)  # (..., i, j, d): score_j
    eye = torch.eye(d, dtype=score.dtype, device=score.device)
    terms = k * (-2.0 * gamma * score_j.unsqueeze(-1) * diff.unsqueeze(-2)
                 + 2.0 * gamma * eye - 4.0 * gamma**2 * diff.unsqueeze(-1) * diff.unsqueeze(-2))
    return (terms.sum(-3) + hessian) / m
