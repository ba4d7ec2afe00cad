"""The latent space policy's math (RealNVP bijection, exact log-density), stacking and the behaviour phase."""

from __future__ import annotations


import numpy as np
import pytest
import torch

from harness.algorithms.lsp import LatentSpaceActor, LSPAgent
from harness.algorithms.off_policy import Behaviour, train_off_policy
from harness.algorithms.realnvp import ConditionalRealNVP
from harness.algorithms.replay_buffer import ReplayBuffer
from harness.spec.hyperparameters import LSPHyperparameters, StackedLSPHyperparameters
from tests.contexts import make_context


def _flow(dim: int, seed: int = 0) -> ConditionalRealNVP:
    torch.manual_seed(seed)
    flow = ConditionalRealNVP(dim, condition_dim=3, layers=4, hidden_sizes=(8,)).double()
    with torch.no_grad():  # non-trivial scales and shifts: random output layers instead of near-zero ones
        for coupling in flow.couplings:
            for net in (coupling.scale_net, coupling.translation_net):
                net[-1].weight.normal_(0.0, 0.5)
                net[-1].bias.normal_(0.0, 0.5)
    return flow


@pytest.mark.parametrize("dim", [1, 2, 5, 8])
def test_realnvp_inverse_undoes_forward(dim: int) -> None:
    flow = _flow(dim)
    h = torch.randn(64, dim, dtype=torch.float64)
    c = torch.randn(64, 3, dtype=torch.float64)
    x, _ = flow(h, c)
    assert not torch.allclose(x, h)  # the flow is not the identity here
    assert torch.max(torch.abs(flow.inverse(x, c) - h)) < 1e-5


@pytest.mark.parametrize("dim", [1, 2, 5])
def test_realnvp_log_det_equals_the_autograd_jacobian(dim: int) -> None:
    flow = _flow(dim, seed=1)
    for _ in range(5):
        h = torch.randn(dim, dtype=torch.float64)
        c = torch.randn(3, dtype=torch.float64)
        jacobian = torch.autograd.functional.jacobian(lambda v: flow(v.unsqueeze(0), c.unsqueeze(0))[0][0], h)
        _, log_det = flow(h.unsqueeze(0), c.unsqueeze(0))
        assert float(log_det[0].detach()) == pytest.approx(float(torch.linalg.slogdet(jacobian)[1]), abs=1e-10)


def _actor(act_dim: int, squash: bool = True, seed: int = 0, **overrides) -> LatentSpaceActor:  # type: ignore[no-untyped-def]
    torch.manual_seed(seed)
    hp = LSPHyperparameters(embedding_sizes=(16,), squash=squash, **overrides)
    return LatentSpaceActor(obs_dim=3, act_dim=act_dim, hp=hp).double()


@torch.no_grad()
def test_lsp_density_integrates_to_one_in_1d_and_2d() -> None:
    obs = torch.tensor([[0.3, -0.2, 0.5]], dtype=torch.float64)
    # 1-D: midpoint rule on (-1, 1); the squashed density vanishes at both ends, so a fine grid is accurate.
    actor = _actor(1)
    grid = (torch.arange(20_000, dtype=torch.float64) + 0.5) / 20_000 * 2 - 1
    density = actor.log_prob(obs.expand(len(grid), -1), grid.unsqueeze(1)).exp()
    assert float(density.sum() * (2 / 20_000)) == pytest.approx(1.0, abs=2e-3)
    # 2-D: a 600 x 600 grid on (-1, 1)^2.
    actor = _actor(2)
    n = 600
    axis = (torch.arange(n, dtype=torch.float64) + 0.5) / n * 2 - 1
    a = torch.cartesian_prod(axis, axis)
    density = actor.log_prob(obs.expand(len(a), -1), a).exp()
    assert float(density.sum() * (2 / n) ** 2) == pytest.approx(1.0, abs=1e-2)


def test_sampled_log_prob_matches_the_density_by_inversion() -> None:
    actor = _actor(4)
    obs = torch.randn(32, 3, dtype=torch.float64)
    action, log_prob = actor.sample(obs)
    torch.testing.assert_close(actor.log_prob(obs, action), log_prob, atol=1e-7, rtol=1e-7)


def test_identity_initialized_high_level_is_its_prior() -> None:
    # With g = t = 0 and a normal action prior, pi(h'|s) = N(h') exactly: log pi - log prior = 0.
    high = _actor(3, squash=False, identity_init=True, action_prior="normal", alpha=0.3)
    obs = torch.randn(10, 3, dtype=torch.float64)
    torch.manual_seed(5)
    latent, log_prob = high.sample(obs)
    torch.manual_seed(5)
    assert torch.equal(latent, torch.randn(10, 3, dtype=torch.float64))
    assert torch.all(log_prob == 0)


def test_stacked_identity_high_level_reproduces_the_low_level_actions() -> None:
    from harness.envs.latent_action import LatentActionWrapper
    from harness.spec.tasks import make_env

    torch.manual_seed(0)
    low = LatentSpaceActor(11, 3, LSPHyperparameters()).requires_grad_(False)
    high = LatentSpaceActor(11, 3, StackedLSPHyperparameters())
    wrapped = LatentActionWrapper(make_env("Hopper-v5"), low)
    obs, _ = wrapped.reset(seed=0)
    for step in range(20):
        state = torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0)
        torch.manual_seed(100 + step)
        with torch.no_grad():
            latent, _ = high.sample(state)
        torch.manual_seed(100 + step)
        with torch.no_grad():
            direct, _ = low.sample(state)  # the low level's own draw from the same noise
        obs, _, terminated, truncated, info = wrapped.step(latent[0].numpy())
        assert np.array_equal(info["low_level_action"], direct[0].numpy())
        if terminated or truncated:
            obs, _ = wrapped.reset()
    assert wrapped.action_space.shape == (3,) and np.all(np.isinf(wrapped.action_space.high))


def test_lsp_hyperparameters_refuse_contradictions() -> None:
    with pytest.raises(ValueError, match="alpha"):
        LSPHyperparameters(action_prior="normal")  # auto temperature has no target for a KL to a prior
    with pytest.raises(ValueError, match="behaviour_steps"):
        LSPHyperparameters(initialize_from_pretrained=True, behaviour_steps=10)
    assert StackedLSPHyperparameters().reads_pretrained and not LSPHyperparameters().reads_pretrained


def test_replay_extend_from_keeps_fifo_order_of_a_wrapped_replay() -> None:
    small = ReplayBuffer(1, 1, capacity=4)
    for i in range(6):  # rows 2..5 remain, stored as [4, 5, 2, 3]
        small.add(np.array([i], np.float32), np.zeros(1, np.float32), float(i), np.zeros(1, np.float32), False)
    big = ReplayBuffer(1, 1, capacity=10)
    big.extend_from(small.state_dict())
    assert big.size == 4 and big.position == 4
    assert big.reward[:4].tolist() == [2.0, 3.0, 4.0, 5.0]


def test_behaviour_phase_mixes_episodes_and_then_stops(tmp_path) -> None:
    hp = LSPHyperparameters(embedding_sizes=(8,), hidden_sizes=(8,), update_after=10**9)  # no updates: fast
    marker = np.full(1, 0.123, dtype=np.float32)  # the behaviour policy's constant action, recognizable in the replay
    behaviour = Behaviour(lambda obs: marker, probability=0.5, steps=400)
    ctx = make_context(tmp_path, 2000, keep_final_state=True)
    train_off_policy(ctx, hp, lambda o, a: LSPAgent(o, a, hp, ctx.device), "lsp", behaviour=behaviour)
    state = torch.load(tmp_path / "final_state.pt", weights_only=False)
    by_behaviour = np.isclose(state["buffer"]["act"][:, 0].numpy(), 0.123)
    # Episodes end where the pendulum falls (poor policies fall within tens of steps): label each by its start.
    ends = np.flatnonzero(state["buffer"]["terminated"].numpy())
    starts = np.concatenate([[0], ends[:-1] + 1])
    in_phase = [bool(by_behaviour[s]) for s in starts if s < 400]
    assert True in in_phase and False in in_phase  # both kinds of episode during the phase
    assert 0.2 < np.mean(in_phase) < 0.8  # about the Bernoulli probability (0.5) over the phase's episodes
    assert not any(by_behaviour[s] for s in starts if s >= 400)  # afterwards only the agent acts
    for start, end in zip(starts, ends):  # an episode is all one or all the other
        assert len(set(by_behaviour[start:end + 1].tolist())) == 1


def test_continued_run_starts_from_the_pretrained_agent_and_replay(tmp_path) -> None:
    hp = LSPHyperparameters(embedding_sizes=(8,), hidden_sizes=(8,), start_steps=100, update_after=100)
    first = make_context(tmp_path, 300, keep_final_state=True)
    agent = train_off_policy(first, hp, lambda o, a: LSPAgent(o, a, hp, first.device), "lsp")
    state = torch.load(tmp_path / "final_state.pt", weights_only=False)
    (tmp_path / "next").mkdir()
    second = make_context(tmp_path / "next", 200)
    continued = LSPHyperparameters(embedding_sizes=(8,), hidden_sizes=(8,), initialize_from_pretrained=True)
    seen = {}

    def before_first_update(agent, step, buffer):  # type: ignore[no-untyped-def]
        seen.setdefault("size", buffer.size)
        seen.setdefault("actor", {k: v.clone() for k, v in agent.actor.state_dict().items()})

    train_off_policy(second, continued, lambda o, a: LSPAgent(o, a, continued, second.device), "lsp",
                     on_step=before_first_update, initial_state=state)
    assert seen["size"] == 301  # the 300 inherited transitions and the first new one
    for name, value in agent.actor.state_dict().items():
        assert torch.equal(seen["actor"][name], value)


class Crash(Exception):
    pass


def test_a_behaviour_run_resumed_from_its_checkpoint_gives_the_uninterrupted_curve(tmp_path) -> None:
    # The Bernoulli draws continue from the checkpointed generator: a resumed run acts, episode by episode, with
    # the same policy as one that was never interrupted.
    from harness.run.seeding import seed_everything

    hp = LSPHyperparameters(embedding_sizes=(8,), hidden_sizes=(8,), update_after=100, batch_size=16,
                             deterministic_candidates=4)
    marker = np.full(1, 0.123, dtype=np.float32)

    def run(folder, crash_at=None):  # type: ignore[no-untyped-def]
        folder.mkdir()
        seed_everything(0)
        ctx = make_context(folder, 600, eval_every=300, checkpoint_every=200, keep_final_state=True)

        def crash(agent, step, buffer):  # type: ignore[no-untyped-def]
            if step == crash_at:
                raise Crash

        behaviour = Behaviour(lambda obs: marker, probability=0.5, steps=400)
        train_off_policy(ctx, hp, lambda o, a: LSPAgent(o, a, hp, ctx.device), "lsp", on_step=crash,
                         behaviour=behaviour)
        return ctx

    whole = run(tmp_path / "whole")
    with pytest.raises(Crash):
        run(tmp_path / "resumed", crash_at=450)
    assert (tmp_path / "resumed" / "checkpoint.pt").exists()
    seed_everything(123)  # whatever the process did since, the checkpoint restores every generator
    resumed = make_context(tmp_path / "resumed", 600, eval_every=300, checkpoint_every=200, keep_final_state=True)
    behaviour = Behaviour(lambda obs: marker, probability=0.5, steps=400)
    train_off_policy(resumed, hp, lambda o, a: LSPAgent(o, a, hp, resumed.device), "lsp", behaviour=behaviour)
    assert resumed.resumed_from_step is not None and resumed.resumed_from_step >= 200
    assert [p.return_mean for p in resumed.curve] == [p.return_mean for p in whole.curve]
    replays = [torch.load(tmp_path / name / "final_state.pt", weights_only=True)["buffer"]["act"]
               for name in ("whole", "resumed")]
    assert torch.equal(*replays)
