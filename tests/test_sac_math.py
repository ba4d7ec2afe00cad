"""The pieces of SAC checked against independent computations (torch.distributions, plain nn.Linear, autograd)."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from torch import nn
from torch.distributions import Normal, TanhTransform, TransformedDistribution

from harness.algorithms.critic_ensemble import EnsembleQ, polyak_update, soft_bellman_target
from harness.algorithms.replay_buffer import ReplayBuffer
from harness.algorithms.s2ac_critic_gradient import min_and_action_gradient
from harness.algorithms.sac import SACAgent
from harness.algorithms.tanh_gaussian import TanhGaussianActor, gaussian_log_prob, tanh_log_det_jacobian
from harness.spec.hyperparameters import SACHyperparameters


def test_gaussian_log_prob_from_standardized_noise_matches_torch_distributions() -> None:
    generator = torch.Generator().manual_seed(1)
    mean, log_std, x = (torch.randn(4, 3, generator=generator, dtype=torch.float64) for _ in range(3))
    expected = Normal(mean, log_std.exp()).log_prob(x).sum(-1)
    assert torch.allclose(gaussian_log_prob((x - mean) / log_std.exp(), log_std), expected, atol=1e-12)
    assert torch.allclose(gaussian_log_prob(x / 0.5, np.log(0.5)), Normal(0.0, 0.5).log_prob(x).sum(-1), atol=1e-12)
    assert torch.allclose(gaussian_log_prob(x), Normal(0.0, 1.0).log_prob(x).sum(-1), atol=1e-12)


def test_tanh_gaussian_log_prob_matches_torch_distributions() -> None:
    torch.manual_seed(0)
    actor = TanhGaussianActor(5, 3, (16, 16), "relu", (-20.0, 2.0)).double()
    obs = torch.randn(64, 5, dtype=torch.float64)
    torch.manual_seed(1)
    action, log_prob = actor.sample(obs)
    mean, log_std = actor.distribution(obs)
    reference = TransformedDistribution(Normal(mean, log_std.exp()), [TanhTransform()])
    # Recover the pre-tanh sample the same way the actor drew it, to avoid atanh's instability near +-1.
    torch.manual_seed(1)
    pre_tanh = mean + log_std.exp() * torch.randn_like(mean)
    expected = Normal(mean, log_std.exp()).log_prob(pre_tanh).sum(-1) - torch.log1p(-torch.tanh(pre_tanh) ** 2).sum(-1)
    torch.testing.assert_close(action, torch.tanh(pre_tanh))
    torch.testing.assert_close(log_prob, expected, atol=1e-9, rtol=1e-9)
    inside = action.abs().max(-1).values < 0.999  # where atanh is well conditioned, torch's own density agrees
    torch.testing.assert_close(log_prob[inside], reference.log_prob(action[inside]).sum(-1), atol=1e-6, rtol=1e-6)


def test_tanh_log_det_is_finite_and_exact_for_large_inputs() -> None:
    u = torch.tensor([[-30.0, 0.0, 0.5, 30.0]], dtype=torch.float64)
    value = tanh_log_det_jacobian(u)
    assert torch.isfinite(value).all()
    exact_middle = torch.log1p(-torch.tanh(torch.tensor([0.0, 0.5], dtype=torch.float64)) ** 2).sum()
    # log(1 - tanh(30)^2) = log(4) - 60 + O(e^-60), exactly representable in the stable form.
    expected = exact_middle + 2 * (np.log(4.0) - 60.0)
    assert value.item() == pytest.approx(expected.item(), abs=1e-9)


def test_ensemble_q_equals_independent_linear_critics() -> None:
    torch.manual_seed(0)
    ensemble = EnsembleQ(4, 2, (8, 8), "relu", n_members=2).double()
    obs, act = torch.randn(10, 4, dtype=torch.float64), torch.randn(10, 2, dtype=torch.float64)
    q = ensemble(obs, act)
    assert q.shape == (2, 10)
    for member in range(2):
        layers = []
        for i, (w, b) in enumerate(zip(ensemble.weights, ensemble.biases)):
            linear = nn.Linear(w.shape[1], w.shape[2]).double()
            with torch.no_grad():
                linear.weight.copy_(w[member].T)
                linear.bias.copy_(b[member, 0])
            layers.append(linear)
            if i < len(ensemble.weights) - 1:
                layers.append(nn.ReLU())
        reference = nn.Sequential(*layers)(torch.cat([obs, act], -1)).squeeze(-1)
        torch.testing.assert_close(q[member], reference)


def test_ensemble_members_are_initialized_independently_like_nn_linear() -> None:
    torch.manual_seed(0)
    ensemble = EnsembleQ(11, 3, (256, 256), "relu")
    w = ensemble.weights[0]
    assert not torch.equal(w[0], w[1])
    bound = 1 / np.sqrt(14)
    assert w.abs().max() <= bound and w.std().item() == pytest.approx(bound / np.sqrt(3), rel=0.02)


def test_detached_critic_passes_gradients_to_actions_only() -> None:
    ensemble = EnsembleQ(3, 2, (8,), "relu")
    obs = torch.randn(5, 3)
    act = torch.randn(5, 2, requires_grad=True)
    ensemble(obs, act, detach_params=True).sum().backward()
    assert act.grad is not None and act.grad.abs().sum() > 0
    assert all(p.grad is None for p in ensemble.parameters())


def _per_member_q(ensemble: EnsembleQ, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
    """Q_k(s, a) (members, batch m) through the ordinary forward pass, m actions per state."""
    batch, m, act_dim = act.shape
    obs_rep = obs.unsqueeze(1).expand(-1, m, -1).reshape(batch * m, -1)
    return ensemble(obs_rep, act.reshape(batch * m, act_dim), detach_params=True)


@pytest.mark.parametrize("activation", ["relu", "elu", "tanh"])
@pytest.mark.parametrize("hidden", [(16,), (16, 12), (8, 8, 8)])
def test_closed_form_min_q_gradient_matches_autograd(activation, hidden) -> None:
    torch.manual_seed(0)
    ensemble = EnsembleQ(5, 3, hidden, activation).double()
    obs = 3 * torch.randn(20, 5, dtype=torch.float64)  # wide inputs, so that each member is the minimum somewhere
    act = (3 * torch.randn(20, 8, 3, dtype=torch.float64)).requires_grad_(True)
    q_min, gradient = min_and_action_gradient(ensemble, obs, act)
    reference = torch.amin(_per_member_q(ensemble, obs, act), 0).view(20, 8)
    reference_gradient = torch.autograd.grad(reference.sum(), act, create_graph=True)[0]
    torch.testing.assert_close(q_min, reference, atol=1e-12, rtol=0)
    torch.testing.assert_close(gradient, reference_gradient, atol=1e-12, rtol=0)
    # Both members are the minimum somewhere, so both of the closed form's per-member blocks were exercised.
    minimizer = _per_member_q(ensemble, obs, act).argmin(0)
    assert 0 < minimizer.sum() < minimizer.numel()
    if activation == "relu":  # piecewise linear: its second derivative is zero, nothing to compare
        return
    # Second derivatives (what S2AC's actor loss needs): Hessian-vector products through the closed form.
    direction = torch.randn_like(act)
    hvp = torch.autograd.grad((gradient * direction).sum(), act, retain_graph=True)[0]
    reference_hvp = torch.autograd.grad((reference_gradient * direction).sum(), act)[0]
    torch.testing.assert_close(hvp, reference_hvp, atol=1e-12, rtol=0)


def test_closed_form_min_q_gradient_ignores_critic_weights() -> None:
    ensemble = EnsembleQ(3, 2, (8,), "elu")
    _, gradient = min_and_action_gradient(ensemble, torch.randn(4, 3), torch.randn(4, 2, 2, requires_grad=True))
    gradient.sum().backward()
    assert all(p.grad is None for p in ensemble.parameters())


def test_polyak_update_contract() -> None:
    source, target = nn.Linear(3, 2), nn.Linear(3, 2)
    before = [p.clone() for p in target.parameters()]
    polyak_update(target, source, 0.0)
    assert all(torch.equal(a, b) for a, b in zip(target.parameters(), before))
    polyak_update(target, source, 0.5)
    for t, s, b in zip(target.parameters(), source.parameters(), before):
        torch.testing.assert_close(t, 0.5 * s + 0.5 * b)
    polyak_update(target, source, 1.0)
    assert all(torch.equal(t, s) for t, s in zip(target.parameters(), source.parameters()))


def test_soft_bellman_target_stops_at_termination_but_bootstraps_through_truncation() -> None:
    reward = torch.tensor([1.0, 1.0])
    terminated = torch.tensor([1.0, 0.0])  # the second transition was cut by the time limit: not terminal
    next_q, next_log_prob = torch.tensor([10.0, 10.0]), torch.tensor([-2.0, -2.0])
    target = soft_bellman_target(reward, terminated, next_q, next_log_prob, alpha=0.5, gamma=0.9)
    torch.testing.assert_close(target, torch.tensor([1.0, 1.0 + 0.9 * (10.0 + 1.0)]))


def test_replay_buffer_samples_what_was_added_and_round_trips() -> None:
    buffer = ReplayBuffer(2, 1, capacity=3)
    for i in range(5):  # wraps around: keeps the last three
        buffer.add(np.full(2, i, np.float32), np.full(1, i, np.float32), float(i), np.full(2, i + 1, np.float32),
                   terminated=i == 4)
    assert buffer.size == 3
    batch = buffer.sample(100, np.random.default_rng(0))
    assert set(batch.reward.tolist()) == {2.0, 3.0, 4.0}
    torch.testing.assert_close(batch.next_obs[:, 0], batch.obs[:, 0] + 1)
    torch.testing.assert_close(batch.terminated, (batch.reward == 4.0).float())
    copy = ReplayBuffer(2, 1, capacity=3)
    copy.load_state_dict(buffer.state_dict())
    a, b = buffer.sample(7, np.random.default_rng(5)), copy.sample(7, np.random.default_rng(5))
    assert all(torch.equal(x, y) for x, y in zip(a, b))


def _random_buffer(obs_dim: int, act_dim: int, size: int, reward: float) -> ReplayBuffer:
    buffer = ReplayBuffer(obs_dim, act_dim, size)
    rng = np.random.default_rng(0)
    for _ in range(size):
        buffer.add(rng.normal(size=obs_dim).astype(np.float32), rng.uniform(-1, 1, act_dim).astype(np.float32),
                   reward, rng.normal(size=obs_dim).astype(np.float32), False)
    return buffer


@pytest.mark.parametrize("log_std,direction", [(np.log(0.8), -1), (-5.0, +1)])
def test_temperature_moves_towards_the_entropy_target(log_std: float, direction: int) -> None:
    # Pre-tanh std 0.8 makes the squashed policy nearly uniform on (-1, 1)^2: entropy about 2 log 2 = 1.39 nats,
    # above the target -dim(A) = -2, so alpha must fall. Std e^-5 gives entropy far below -2: alpha must rise.
    torch.manual_seed(0)
    hp = SACHyperparameters(batch_size=32, hidden_sizes=(16, 16), learning_rate=1e-2)
    agent = SACAgent(3, 2, hp, torch.device("cpu"))
    buffer = _random_buffer(3, 2, 100, reward=0.0)
    with torch.no_grad():  # a state-independent policy with mean 0 and the chosen std
        agent.actor.head.weight.zero_()
        agent.actor.head.bias[:2] = 0.0
        agent.actor.head.bias[2:] = log_std
    alpha_before = agent.alpha().item()
    agent.update(buffer.sample(32, np.random.default_rng(1)))
    assert np.sign(agent.alpha().item() - alpha_before) == direction


def test_fixed_temperature_stays_fixed() -> None:
    hp = SACHyperparameters(alpha=0.2, hidden_sizes=(8,), batch_size=8)
    agent = SACAgent(3, 2, hp, torch.device("cpu"))
    agent.update(_random_buffer(3, 2, 20, reward=1.0).sample(8, np.random.default_rng(1)))
    assert agent.alpha().item() == pytest.approx(0.2)
    assert "log_alpha" not in agent.state_dict() and "alpha_optimizer" not in agent.state_dict()
