"""The VAML study's dynamics model: losses with known answers, early stopping, a fit that recovers known noise."""

from __future__ import annotations

import math

import pytest
import torch

from harness.algorithms.dynamics_model import (
    EarlyStopping, FitConfig, GaussianDynamicsModel, Transitions, fit_model, gaussian_nll, mle_loss, model_loss,
    score_model, split, vaml_loss,
)


def _data(n: int, obs_dim: int = 3, act_dim: int = 2, seed: int = 0) -> Transitions:
    g = torch.Generator().manual_seed(seed)
    return Transitions(torch.randn(n, obs_dim, generator=g), torch.rand(n, act_dim, generator=g) * 2 - 1,
                       torch.randn(n, obs_dim, generator=g))


def test_gaussian_nll_is_the_closed_form():
    g = torch.Generator().manual_seed(1)
    mean, logvar, x = torch.randn(5, 4, generator=g), torch.randn(5, 4, generator=g), torch.randn(5, 4, generator=g)
    expected = -torch.distributions.Normal(mean, (0.5 * logvar).exp()).log_prob(x).sum(-1)
    assert torch.allclose(gaussian_nll(mean, logvar, x), expected, atol=1e-5)
    # At the mean with unit variance: d/2 log(2 pi) per row.
    assert gaussian_nll(torch.zeros(4), torch.zeros(4), torch.zeros(4)).item() == pytest.approx(2 * math.log(2 * math.pi))


def test_log_variance_stays_inside_the_soft_bounds():
    model = GaussianDynamicsModel(3, 2, (16,), min_logvar=-5.0, max_logvar=1.0)
    with torch.no_grad():
        model.layers[-1].bias[3:] = 100.0  # raw log-variance far above the bound
    _, high = model(*_data(8)[:2])
    with torch.no_grad():
        model.layers[-1].bias[3:] = -100.0
    _, low = model(*_data(8)[:2])
    # Soft: the two softplus steps overshoot a bound by at most softplus(-(max - min)) = 0.0025 here.
    assert high.max().item() == pytest.approx(1.0, abs=0.003)
    assert low.min().item() == pytest.approx(-5.0, abs=1e-6)


def test_vaml_loss_is_zero_for_a_model_that_returns_the_true_next_state():
    torch.manual_seed(0)
    model = GaussianDynamicsModel(3, 2, (16, 16), min_logvar=-80.0, max_logvar=-70.0)  # std ~ e^-35: no noise
    data = _data(64)
    with torch.no_grad():
        true_next, _ = model(data.obs, data.act)
    value = torch.nn.Sequential(torch.nn.Linear(3, 8), torch.nn.ReLU(), torch.nn.Linear(8, 1))
    v = lambda s: value(s).squeeze(-1)  # noqa: E731
    exact = Transitions(data.obs, data.act, true_next)
    assert vaml_loss(model, v, exact, samples=10).item() < 1e-12
    # ... and positive when the observed next state is not the model's.
    assert vaml_loss(model, v, data, samples=10).item() > 1e-3


def test_model_loss_mixes_the_two_losses():
    torch.manual_seed(0)
    model, data = GaussianDynamicsModel(3, 2, (8,)), _data(32)
    value = lambda s: s.sum(-1)  # noqa: E731
    g = lambda: torch.Generator().manual_seed(5)  # noqa: E731
    mle, vaml = mle_loss(model, data), vaml_loss(model, value, data, 10, g())
    mixed = model_loss(model, value, data, 0.25, 10, g())
    assert mixed.item() == pytest.approx(0.25 * mle.item() + 0.75 * vaml.item(), rel=1e-5)
    assert model_loss(model, None, data, 1.0, 10).item() == pytest.approx(mle.item())
    with pytest.raises(ValueError, match="value function"):
        model_loss(model, None, data, 0.5, 10)


def test_vaml_gradient_is_pathwise_through_the_samples():
    """The VAML loss reaches the log-variance head: only through reparameterized samples can it."""
    torch.manual_seed(0)
    model, data = GaussianDynamicsModel(3, 2, (8,)), _data(32)
    vaml_loss(model, lambda s: s.pow(2).sum(-1), data, 10).backward()
    head = model.layers[-1]
    assert head.weight.grad[3:].abs().sum().item() > 0  # log-variance rows


def test_early_stopping_stops_at_the_epoch_the_validation_curve_says():
    curve = [5.0, 4.0, 3.0, 3.0, 3.5, 2.9, 3.1, 3.2, 2.95, 1.0]
    stopper = EarlyStopping(patience=3)
    stop = next(epoch for epoch, loss in enumerate(curve) if stopper.update(epoch, loss))
    # Best 2.9 at epoch 5; epochs 6, 7, 8 do not decrease it; an equal loss (epoch 3) is no improvement.
    assert stop == 8 and stopper.best_epoch == 5


def test_fit_stops_when_the_validation_loss_stalls():
    torch.manual_seed(0)
    model, data = GaussianDynamicsModel(3, 2, (32,)), _data(600)
    train, validation = split(data, (0.8, 0.2), torch.Generator().manual_seed(0))
    result = fit_model(model, train, validation, None, FitConfig(1.0, patience=2, max_epochs=500),
                       torch.Generator().manual_seed(1))
    losses = result.validation_losses
    best = min(range(len(losses)), key=lambda i: (losses[i], i))
    assert result.stopped_early and result.epochs < 500
    assert result.epochs == best + 1 + 2  # two epochs without a decrease after the best one
    assert result.best_epoch == best


def test_mle_fit_recovers_a_known_linear_gaussian_system():
    """s' = s + 0.5 a_pad + 0.3 xi: MLE must learn std 0.3 and the residual mean (not luck: 4k samples, the
    NLL's optimum is the true Gaussian, and the test NLL is within 0.1 nats of the true model's)."""
    g = torch.Generator().manual_seed(0)
    n, d = 4000, 3
    obs, act = torch.randn(n, d, generator=g), torch.rand(n, d, generator=g) * 2 - 1
    next_obs = obs + 0.5 * act + 0.3 * torch.randn(n, d, generator=g)
    train, validation, test = split(Transitions(obs, act, next_obs), (0.7, 0.2, 0.1), g)
    torch.manual_seed(0)
    model = GaussianDynamicsModel(d, d, (32, 32))
    fit_model(model, train, validation, None, FitConfig(1.0, learning_rate=3e-3, patience=5, max_epochs=300),
              torch.Generator().manual_seed(2))
    scores = score_model(model, lambda s: s.sum(-1), test, samples=200, generator=torch.Generator().manual_seed(3))
    true_nll = float(gaussian_nll(test.obs + 0.5 * test.act, torch.full_like(test.obs, math.log(0.09)),
                                  test.next_obs).mean())
    assert scores.mean_std == pytest.approx(0.3, abs=0.03)
    assert scores.nll < true_nll + 0.1
    # Value-aware error with V = sum(s): the irreducible part is Var(sum of 3 noises) = 3 * 0.09 = 0.27.
    assert scores.value_aware_error == pytest.approx(0.27, rel=0.25)


def test_fit_is_reproducible_from_its_generator():
    def once():
        torch.manual_seed(0)
        model, data = GaussianDynamicsModel(3, 2, (16,)), _data(300)
        fit_model(model, data, data, lambda s: s.sum(-1), FitConfig(0.5, max_epochs=3),
                  torch.Generator().manual_seed(4))
        return torch.cat([p.detach().flatten() for p in model.parameters()])

    assert torch.equal(once(), once())
