"""SVGD's closed-form density against autograd and against an exactly Gaussian pushforward (float64)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from harness.algorithms.svgd import rbf_kernel, stein_direction, stein_divergence, svgd_unroll



@pytest.fixture(autouse=True)
def float64():
    """These checks are about exactness: float64, restored afterwards so no other test is affected."""
    previous = torch.get_default_dtype()
    torch.set_default_dtype(torch.float64)
    yield
    torch.set_default_dtype(previous)


def _random_q(d: int, seed: int = 0):
    """A random tanh MLP Q(a) for one state: its score and Laplacian by autograd."""
    generator = torch.Generator().manual_seed(seed)
    w1, b1 = torch.randn(d, 16, generator=generator), torch.randn(16, generator=generator)
    w2, b2 = torch.randn(16, 16, generator=generator) / 4, torch.randn(16, generator=generator)
    w3 = torch.randn(16, 1, generator=generator) / 4

    def q(x: torch.Tensor) -> torch.Tensor:
        return (torch.tanh(torch.tanh(x @ w1 + b1) @ w2 + b2) @ w3).squeeze(-1)

    def score(x: torch.Tensor) -> torch.Tensor:
        if not x.requires_grad:
            x = x.detach().requires_grad_(True)
        return torch.autograd.grad(q(x).sum(), x, create_graph=True)[0]

    def laplacian(x: torch.Tensor) -> torch.Tensor:
        x = x.detach().requires_grad_(True)
        g = torch.autograd.grad(q(x).sum(), x, create_graph=True)[0]
        return sum(torch.autograd.grad(g[..., k].sum(), x, retain_graph=True)[0][..., k] for k in range(d))

    return score, laplacian


def _autograd_jacobians(x: torch.Tensor, score_fn, bandwidth) -> torch.Tensor:
    """d phi(x_i) / d x_i for each particle, the others held fixed: (m, d, d)."""
    x = x.detach().requires_grad_(True)
    phi = stein_direction(score_fn(x), rbf_kernel(x, bandwidth))
    m, d = x.shape
    jacobians = torch.zeros(m, d, d)
    for i in range(m):
        for k in range(d):
            jacobians[i, k] = torch.autograd.grad(phi[i, k], x, retain_graph=True)[0][i]
    return jacobians


@pytest.mark.parametrize("bandwidth", ["authors", "median", 0.7])
def test_jacobian_estimator_equals_the_autograd_trace(bandwidth) -> None:
    m, d = 6, 3
    score_fn, laplacian_fn = _random_q(d)
    x = torch.randn(m, d, generator=torch.Generator().manual_seed(1))
    expected = torch.diagonal(_autograd_jacobians(x, score_fn, bandwidth), dim1=-2, dim2=-1).sum(-1)
    kernel = rbf_kernel(x, bandwidth)
    closed_form = stein_divergence(score_fn(x), kernel, "jacobian", laplacian_fn(x))
    torch.testing.assert_close(closed_form, expected, atol=1e-5, rtol=0)
    assert (closed_form - expected).abs().max() < 1e-10  # in float64 it is exact, not merely close


def test_the_three_estimators_differ_by_their_self_terms() -> None:
    # (a) sums j != i over m - 1; (b) adds the kernel's self term 2 gamma d over m; (c) adds Laplacian(Q) / m.
    m, d = 6, 3
    score_fn, laplacian_fn = _random_q(d)
    x = torch.randn(m, d, generator=torch.Generator().manual_seed(2))
    kernel = rbf_kernel(x, "authors")
    score, laplacian = score_fn(x), laplacian_fn(x)
    authors = stein_divergence(score, kernel, "authors")
    mean_field = stein_divergence(score, kernel, "mean_field")
    jacobian = stein_divergence(score, kernel, "jacobian", laplacian)
    cross = authors * (m - 1)
    torch.testing.assert_close(mean_field, (cross + 2 * kernel.gamma.squeeze() * d) / m)
    torch.testing.assert_close(jacobian, (cross + laplacian) / m)
    assert not torch.allclose(authors, jacobian)


def _exact_and_first_order_log_det(step_size: float, steps: int = 4) -> tuple[float, float]:
    """Summed over an unrolled trajectory: exact log|det(I + eps J_i)| and its first-order eps Tr J_i."""
    m, d = 5, 2
    score_fn, laplacian_fn = _random_q(d, seed=3)
    x = torch.randn(m, d, generator=torch.Generator().manual_seed(4))
    exact = first_order = 0.0
    for _ in range(steps):
        jacobians = _autograd_jacobians(x, score_fn, "authors")
        exact += torch.logdet(torch.eye(d) + step_size * jacobians).sum().item()
        kernel = rbf_kernel(x, "authors")
        score = score_fn(x)
        first_order += (step_size * stein_divergence(score, kernel, "jacobian", laplacian_fn(x))).sum().item()
        x = (x + step_size * stein_direction(score, kernel)).detach()
    return exact, first_order


def test_summed_trace_matches_the_exact_log_det_to_second_order() -> None:
    errors = []
    for step_size in (0.2, 0.1, 0.05):
        exact, first_order = _exact_and_first_order_log_det(step_size)
        errors.append(abs(exact - first_order))
    # O(eps^2): halving eps divides the error by about 4 (at least 3 here), and at eps = 0.05 it is small.
    assert errors[1] < errors[0] / 3 and errors[2] < errors[1] / 3, errors
    assert errors[2] < 1e-2


PAPER_MEAN = torch.tensor([-0.6871, 0.8010], dtype=torch.float64)
PAPER_COVARIANCE = 5 * torch.tensor([[0.2260, 0.1652], [0.1652, 0.6779]], dtype=torch.float64)


def _gaussian_log_pdf(x: torch.Tensor, mean: torch.Tensor, covariance: torch.Tensor) -> torch.Tensor:
    return torch.distributions.MultivariateNormal(mean, covariance).log_prob(x)


@pytest.mark.parametrize("step_size", [0.1, 0.05])
def test_one_particle_svgd_keeps_a_gaussian_gaussian_and_the_bookkeeping_is_exact(step_size: float) -> None:
    # With m = 1, SVGD is gradient ascent on log p; for a Gaussian target the step is the linear map
    # x -> A x + eps Sigma^-1 mu with A = I - eps Sigma^-1, so q_l stays Gaussian with mean m_l and covariance
    # A^l C0 A^l^T, and log q_L(x_L) is known exactly at every particle.
    d, steps, n = 2, 10, 500
    precision = torch.linalg.inv(PAPER_COVARIANCE)
    mean0, covariance0 = torch.tensor([1.0, -2.0]), 2.0 * torch.eye(d)
    x0 = torch.distributions.MultivariateNormal(mean0, covariance0).sample((n,)).unsqueeze(1)  # (n, 1, d)
    log_q0 = _gaussian_log_pdf(x0.squeeze(1), mean0, covariance0).unsqueeze(1)

    def score_fn(x: torch.Tensor) -> torch.Tensor:
        return (PAPER_MEAN - x) @ precision

    a = torch.eye(d) - step_size * precision
    mean, covariance = mean0, covariance0
    for _ in range(steps):
        mean, covariance = a @ mean + step_size * precision @ PAPER_MEAN, a @ covariance @ a.T
    laplacian = -torch.trace(precision)

    first_order = svgd_unroll(x0, log_q0, score_fn, steps, step_size, estimator="jacobian",
                              laplacian_fn=lambda x: torch.full(x.shape[:-1], laplacian.item()))
    truth = _gaussian_log_pdf(first_order.particles.squeeze(1), mean, covariance)
    exact_bookkeeping = log_q0.squeeze(1) - steps * torch.logdet(a)
    torch.testing.assert_close(exact_bookkeeping, truth, atol=1e-8, rtol=0)

    # First order: per step log det(I - eps P) + eps Tr P = -eps^2 Tr(P^2) / 2 + O(eps^3).
    error = (first_order.log_density.squeeze(1) - truth).abs().max().item()
    predicted = steps * step_size**2 * torch.trace(precision @ precision).item() / 2
    assert error == pytest.approx(predicted, rel=0.25)


def test_mean_field_estimators_are_biased_or_undefined_with_one_particle() -> None:
    x = torch.zeros(1, 2)
    kernel = rbf_kernel(x, 1.0)
    score = torch.ones(1, 2)
    with pytest.raises(ValueError, match="needs m >= 2"):
        stein_divergence(score, kernel, "authors")
    # (b) keeps the kernel's self term 2 gamma d = 2 (sigma = 1): not the Jacobian trace (the Laplacian, 0 here).
    assert stein_divergence(score, kernel, "mean_field").item() == pytest.approx(2.0, rel=1e-6)
    assert stein_divergence(score, kernel, "jacobian", torch.zeros(1)).item() == 0.0


def test_many_particles_reach_a_gaussian_target() -> None:
    # Implementation sanity, not the claim: 20 particles from the paper's far initialization N(4, 0.2 I) with
    # its step size 0.5 end centred on the target after 300 steps (the mean; SVGD's spread is the study's topic).
    precision = torch.linalg.inv(PAPER_COVARIANCE)
    generator = torch.Generator().manual_seed(0)
    x = 4.0 + math.sqrt(0.2) * torch.randn(20, 2, generator=generator)
    result = svgd_unroll(x, torch.zeros(20), lambda y: (PAPER_MEAN - y) @ precision, 300, 0.5)
    np.testing.assert_allclose(result.particles.mean(0).numpy(), PAPER_MEAN.numpy(), atol=0.05)


def test_closed_form_jacobian_matrix_equals_autograd() -> None:
    from harness.algorithms.svgd import stein_jacobian

    m, d = 5, 3
    score_fn, _ = _random_q(d, seed=7)
    x = torch.randn(m, d, generator=torch.Generator().manual_seed(8))
    xg = x.detach().requires_grad_(True)
    g = score_fn(xg)
    hessian = torch.stack([torch.autograd.grad(g[:, k].sum(), xg, retain_graph=True)[0] for k in range(d)], dim=1)
    closed = stein_jacobian(score_fn(x), rbf_kernel(x, "authors"), hessian)
    torch.testing.assert_close(closed, _autograd_jacobians(x, score_fn, "authors"), atol=1e-10, rtol=0)
