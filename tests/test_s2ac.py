"""S2AC's sampler-policy: the initial-particle constraint, the density bookkeeping, gradients through the
unrolled SVGD steps (against finite differences), and action selection. (The amortized network's speed is a
measurement, not a unit test: `harness bench`.)"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from harness.algorithms.replay_buffer import ReplayBuffer, Transitions
from harness.algorithms.s2ac import S2ACAgent
from harness.algorithms.tanh_gaussian import tanh_log_det_jacobian
from harness.spec.hyperparameters import S2ACHyperparameters

SMALL = dict(critic_hidden_sizes=(16, 16), q0_hidden_sizes=(16, 16), amortized_hidden_sizes=(16, 16),
             n_particles=5, svgd_steps=2, batch_size=8)


def _agent(**overrides) -> S2ACAgent:
    torch.manual_seed(0)
    return S2ACAgent(3, 2, S2ACHyperparameters(**{**SMALL, **overrides}), torch.device("cpu"))


def test_initial_particles_respect_the_three_sigma_constraint_by_resampling() -> None:
    agent = _agent(n_particles=50, candidates_per_particle=1)  # 1 candidate each: most states must redraw
    noise = agent._constrained_noise(batch=64, device=torch.device("cpu"))
    assert noise.shape == (64, 50, 2)
    assert noise.abs().max() < 3.0
    # Not truncation: values near the boundary occur (a clamp would pile mass exactly at +-3 instead).
    assert (noise.abs() > 2.5).any() and not (noise.abs() == 3.0).any()


def test_zero_svgd_steps_leave_the_q0_density_and_the_tanh_correction() -> None:
    agent = _agent(svgd_steps=0)
    obs = torch.randn(4, 3)
    torch.manual_seed(1)
    sample = agent.sample(obs, differentiable=False)
    mean, log_std = agent.q0(obs).chunk(2, dim=-1)
    std = log_std.clamp(-20, 2).exp().clamp(0.1, 1.0)
    normal = torch.distributions.Normal(mean.unsqueeze(1), std.unsqueeze(1))
    expected = normal.log_prob(sample.pre_tanh).sum(-1) - tanh_log_det_jacobian(sample.pre_tanh)
    torch.testing.assert_close(sample.log_prob, expected, atol=1e-5, rtol=1e-5)
    torch.testing.assert_close(sample.action, torch.tanh(sample.pre_tanh))


def test_actor_loss_gradient_through_the_unrolled_steps_matches_finite_differences() -> None:
    previous = torch.get_default_dtype()
    torch.set_default_dtype(torch.float64)
    try:
        # A fixed kernel width: the adaptive rules are detached on purpose (as in the authors' code), so a finite
        # difference would also see the bandwidth move with theta while the gradient does not.
        agent = _agent(svgd_steps=3, bandwidth=0.7)
        obs = torch.randn(6, 3)
        parameter = agent.q0.layers[0].bias

        def actor_loss() -> torch.Tensor:
            torch.manual_seed(7)  # the same initial noise every call: the loss is a smooth function of theta
            sample = agent.sample(obs, differentiable=True)
            obs_rep = obs.unsqueeze(1).expand(-1, 5, -1).reshape(30, -1)
            q = torch.amin(agent.critic(obs_rep, sample.action.reshape(30, -1), detach_params=True), 0)
            return 0.2 * sample.log_prob.mean() - q.mean()

        gradient = torch.autograd.grad(actor_loss(), parameter)[0]
        h = 1e-6
        for i in range(3):
            with torch.no_grad():
                parameter[i] += h
            up = actor_loss().item()
            with torch.no_grad():
                parameter[i] -= 2 * h
            down = actor_loss().item()
            with torch.no_grad():
                parameter[i] += h
            assert gradient[i].item() == pytest.approx((up - down) / (2 * h), rel=1e-4, abs=1e-8)
        assert gradient.abs().sum() > 0
    finally:
        torch.set_default_dtype(previous)


def _autograd_score_function(agent: S2ACAgent):
    """The score by autograd through the critic (the closed form's reference)."""
    def score_function(obs: torch.Tensor, create_graph: bool):
        m = agent.hp.n_particles
        obs_rep = obs.unsqueeze(1).expand(-1, m, -1).reshape(-1, obs.shape[-1])
        scale = 1.0 / agent.alpha() if agent.hp.score_temperature == "alpha" else 1.0

        def score(u: torch.Tensor) -> torch.Tensor:
            if not u.requires_grad:
                u = u.detach().requires_grad_(True)
            inputs = u if agent.hp.score_input == "pre_tanh" else torch.tanh(u)
            q = torch.amin(agent.critic(obs_rep, inputs.reshape(-1, inputs.shape[-1]), detach_params=True), 0)
            return torch.autograd.grad(q.sum(), u, create_graph=create_graph)[0] * scale

        return score

    return score_function


@pytest.mark.parametrize("overrides", [{}, {"score_input": "action", "score_temperature": "alpha"},
                                       {"amortized": True}, {"divergence_estimator": "jacobian"}])
def test_updates_with_the_closed_form_score_equal_updates_with_an_autograd_score(overrides) -> None:
    previous = torch.get_default_dtype()
    torch.set_default_dtype(torch.float64)
    try:
        closed, reference = _agent(**overrides), _agent(**overrides)
        reference._score_function = _autograd_score_function(reference)
        rng = np.random.default_rng(0)
        batches = []
        for _ in range(3):
            obs, act, next_obs = (torch.as_tensor(rng.normal(size=shape)) for shape in ((8, 3), (8, 2), (8, 3)))
            batches.append(Transitions(obs, act.tanh(), torch.as_tensor(rng.normal(size=8)), next_obs,
                                       torch.zeros(8)))
        for agent in (closed, reference):
            torch.manual_seed(1)
            for batch in batches:
                agent.update(batch)
        modules = ["critic", "critic_target", "q0"] + (["amortized"] if closed.hp.amortized else [])
        for name in modules:
            for a, b in zip(getattr(closed, name).parameters(), getattr(reference, name).parameters()):
                torch.testing.assert_close(a, b, atol=1e-10, rtol=0, msg=name)
        untrained = _agent(**overrides).q0.layers[0].weight.double()
        assert (closed.q0.layers[0].weight - untrained).abs().max() > 1e-4  # the updates did move the actor
    finally:
        torch.set_default_dtype(previous)


def test_critic_weights_get_no_gradient_from_the_actor_loss() -> None:
    agent = _agent()
    sample = agent.sample(torch.randn(4, 3), differentiable=True)
    sample.log_prob.sum().backward()
    assert all(p.grad is None for p in agent.critic.parameters())
    assert any(p.grad is not None and p.grad.abs().sum() > 0 for p in agent.q0.parameters())


def test_max_selection_picks_the_highest_q_particle() -> None:
    agent = _agent()
    obs = torch.randn(3, 3)
    actions = torch.rand(3, 5, 2) * 2 - 1
    chosen = agent._select(obs, actions, "max")
    q = torch.amin(agent.critic(obs.unsqueeze(1).expand(-1, 5, -1).reshape(15, -1), actions.reshape(15, -1)), 0)
    best = q.reshape(3, 5).argmax(-1)
    torch.testing.assert_close(chosen, actions[torch.arange(3), best])


@pytest.mark.parametrize("overrides", [{}, {"amortized": True}, {"alpha": "auto"},
                                       {"initial_distribution": "fixed"}, {"divergence_estimator": "jacobian"}])
def test_an_update_runs_and_changes_the_critic(overrides) -> None:
    agent = _agent(**overrides)
    buffer = ReplayBuffer(3, 2, 64)
    rng = np.random.default_rng(0)
    for _ in range(64):
        buffer.add(rng.normal(size=3).astype(np.float32), rng.uniform(-1, 1, 2).astype(np.float32), 1.0,
                   rng.normal(size=3).astype(np.float32), False)
    before = [p.clone() for p in agent.critic.parameters()]
    agent.update(buffer.sample(8, rng))
    assert any(not torch.equal(a, b) for a, b in zip(before, agent.critic.parameters()))
    restored = _agent(**overrides)
    restored.load_state_dict(agent.state_dict())
    assert all(torch.equal(a, b) for a, b in zip(agent.critic.parameters(), restored.critic.parameters()))
