"""The value-aware model-based actor-critic: known rewards, its critic target, the reg-VAML schedule, refits,
determinism and resume. (The learning test is tests/test_mbac_learning.py.)"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import torch

from harness.algorithms.mbac import MBACAgent, glorot_init, mle_coefficient, raylab_init, refit_due, train
from harness.algorithms.replay_buffer import ReplayBuffer, Transitions
from harness.algorithms.sac import SACAgent
from harness.envs.known_rewards import KNOWN_REWARDS, known_reward
from harness.spec.hyperparameters import MBACHyperparameters
from harness.run.context import RunContext
from harness.run.seeding import configure_torch, seed_everything
from harness.spec.tasks import make_env
from tests.contexts import make_context

configure_torch(1)


def _real_transitions(env_id: str, steps: int, seed: int = 0) -> tuple[np.ndarray, ...]:
    """(obs, agent action, reward, next_obs, terminated) of uniform-random steps on the real env (float64)."""
    env = make_env(env_id)
    rng = np.random.default_rng(seed)
    rows = []
    obs, _ = env.reset(seed=seed)
    for _ in range(steps):
        action = rng.uniform(-1, 1, env.action_space.shape[0])
        next_obs, reward, terminated, truncated, _ = env.step(action)
        rows.append((obs, action, reward, next_obs, float(terminated)))
        obs = env.reset()[0] if terminated or truncated else next_obs
    env.close()
    return tuple(np.array(column, dtype=np.float64) for column in zip(*rows))


@pytest.mark.parametrize("env_id", sorted(KNOWN_REWARDS))
def test_known_reward_and_termination_equal_the_envs(env_id: str) -> None:
    obs, action, reward, next_obs, terminated = _real_transitions(env_id, 600)
    known = known_reward(env_id)
    as_torch = [torch.from_numpy(x) for x in (obs, action, next_obs)]
    np.testing.assert_allclose(known.reward(*as_torch).numpy(), reward, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(known.terminated(*as_torch).numpy(), terminated)
    # The float32 tensors training uses agree to float32 rounding.
    as_float = [t.float() for t in as_torch]
    np.testing.assert_allclose(known.reward(*as_float).numpy(), reward, rtol=0, atol=1e-4)
    high = make_env(env_id).unwrapped.action_space.high
    assert np.all(high == known.action_scale)
    if env_id == "InvertedPendulum-v5":
        assert terminated.sum() >= 5  # random actions topple it: the termination branch was exercised
        assert np.all(reward[terminated == 1] == 0.0) and np.all(reward[terminated == 0] == 1.0)


class _ReplayNextState(torch.nn.Module):
    """A zero-variance 'model' whose every sample is the replay's next state."""

    def __init__(self, next_obs: torch.Tensor):
        super().__init__()
        self.next_obs = next_obs

    def sample(self, obs: torch.Tensor, act: torch.Tensor, n: int, generator: object = None) -> torch.Tensor:
        return self.next_obs.expand(n, *self.next_obs.shape)


def _batch(env_id: str, n: int) -> Transitions:
    obs, action, reward, next_obs, terminated = _real_transitions(env_id, n)
    return Transitions(*(torch.from_numpy(x).float() for x in (obs, action, reward, next_obs, terminated)))


@pytest.mark.parametrize("env_id", sorted(KNOWN_REWARDS))
def test_with_the_replay_next_state_as_model_the_target_is_sacs_averaged_over_k(env_id: str) -> None:
    # Known answer: if every model sample is s' itself and r, done are the env's, Eq. 7's target is SAC's
    # target with K policy samples at s' averaged; with the same noise the two agree to float rounding.
    batch = _batch(env_id, 200)
    k = 10
    hp = MBACHyperparameters(model_samples=k, hidden_sizes=(32, 32))
    obs_dim, act_dim = batch.obs.shape[1], batch.act.shape[1]
    torch.manual_seed(0)
    agent = MBACAgent(obs_dim, act_dim, hp, torch.device("cpu"), known_reward(env_id), 1000, 0)
    agent.model = _ReplayNextState(batch.next_obs)
    sac = SACAgent(obs_dim, act_dim, hp, torch.device("cpu"))
    sac.load_state_dict(agent.state_dict())
    alpha = torch.tensor(0.3)
    repeated = Transitions(*(t.repeat(k, *([1] * (t.dim() - 1))) for t in batch))  # sample-major, as MBAC's
    with torch.no_grad():
        torch.manual_seed(1)
        mbac_target = agent.critic_target_values(batch, alpha)
        torch.manual_seed(1)
        sac_target = sac.critic_target_values(repeated, alpha).view(k, -1).mean(dim=0)
    assert mbac_target.shape == (200,)
    torch.testing.assert_close(mbac_target, sac_target, rtol=1e-5, atol=1e-5)
    # And it is not SAC's single-sample target: averaging K draws changes the number.
    torch.manual_seed(1)
    with torch.no_grad():
        single = sac.critic_target_values(batch, alpha)
    assert not torch.allclose(single, mbac_target, atol=1e-4)


def test_reg_vaml_coefficient_is_one_in_the_warm_up_then_decays_linearly_from_0_001_to_zero() -> None:
    reg = MBACHyperparameters(mle_coefficient=0.001, mle_coefficient_schedule="linear_decay",
                              mle_coefficient_decay_end=None)
    total = 30_000  # warm-up: 10k random steps, the first fit at 10k
    assert mle_coefficient(reg, 5_000, total) == 1.0
    assert mle_coefficient(reg, 10_000, total) == 1.0
    assert mle_coefficient(reg, 10_200, total) == pytest.approx(0.001 * (1 - 200 / 20_000))
    assert mle_coefficient(reg, 20_000, total) == pytest.approx(0.0005)
    assert mle_coefficient(reg, 30_000, total) == 0.0
    # The authors' schedule ends at 60k whatever the run's length: at 30k it is still 0.001 * 30/50.
    authors = MBACHyperparameters(mle_coefficient=0.001, mle_coefficient_schedule="linear_decay")
    assert mle_coefficient(authors, 30_000, total) == pytest.approx(0.001 * 30_000 / 50_000)
    assert mle_coefficient(authors, 70_000, 80_000) == 0.0
    mle = MBACHyperparameters()
    assert {mle_coefficient(mle, s, total) for s in (10_000, 10_200, 20_000, 30_000)} == {1.0}


def test_refits_fall_on_the_first_update_step_and_then_every_m_steps() -> None:
    hp = MBACHyperparameters()
    due = [s for s in range(1, 11_001) if refit_due(hp, s)]
    assert due == [10_000, 10_200, 10_400, 10_600, 10_800, 11_000]


def test_glorot_init_bounds_weights_and_zeroes_biases() -> None:
    from harness.algorithms.critic_ensemble import EnsembleQ

    torch.manual_seed(0)
    critic = EnsembleQ(4, 1, (256, 256), "relu", n_members=2)
    glorot_init(critic)
    for weight, bias in zip(critic.weights, critic.biases):
        fan_in, fan_out = weight.shape[1:]
        bound = math.sqrt(6 / (fan_in + fan_out))
        assert weight.abs().max() <= bound and weight.abs().max() > 0.9 * bound
        assert torch.all(bias == 0)
        assert not torch.equal(weight[0], weight[1])  # members stay independent


def test_raylab_init_uses_the_relu_gain_on_hidden_layers_and_keeps_the_critic_output_default() -> None:
    from harness.algorithms.critic_ensemble import EnsembleQ
    from harness.algorithms.tanh_gaussian import TanhGaussianActor

    torch.manual_seed(0)
    critic = EnsembleQ(4, 1, (256, 256), "relu", n_members=2)
    last_before = critic.weights[-1].detach().clone()
    raylab_init(critic)
    for weight, bias in list(zip(critic.weights, critic.biases))[:-1]:
        fan_in, fan_out = weight.shape[1:]
        bound = math.sqrt(2) * math.sqrt(6 / (fan_in + fan_out))
        assert bound * 0.9 < weight.abs().max() <= bound and torch.all(bias == 0)
    assert torch.equal(critic.weights[-1], last_before)  # PyTorch's default stays on the output layer
    actor = TanhGaussianActor(4, 3, (256, 256), "relu", (-20.0, 2.0))
    raylab_init(actor)
    for layer in actor.hidden:
        bound = math.sqrt(2) * math.sqrt(6 / sum(layer.weight.shape))
        assert bound * 0.9 < layer.weight.abs().max() <= bound and torch.all(layer.bias == 0)
    head_bound = math.sqrt(6 / (256 + 3))  # mean and log std: each its own 256 -> 3 layer, gain 1
    assert head_bound * 0.8 < actor.head.weight.abs().max() <= head_bound and torch.all(actor.head.bias == 0)


@pytest.mark.parametrize("critic_actions", ["policy", "replay"])
def test_the_critic_learns_at_policy_actions_as_the_authors_code(critic_actions: str) -> None:
    """With `critic_actions: policy` the replay's actions never reach the critic update (the same update from two
    batches that differ only in their actions); with `replay` they do."""
    hp = MBACHyperparameters(critic_actions=critic_actions)
    updated = []
    for act_seed in (1, 2):
        torch.manual_seed(0)
        agent = MBACAgent(4, 1, hp, torch.device("cpu"), known_reward("InvertedPendulum-v5"), 1000, seed=0)
        g = torch.Generator().manual_seed(0)
        n = 32
        obs = torch.randn(n, 4, generator=g)
        batch = Transitions(obs, torch.rand(n, 1, generator=torch.Generator().manual_seed(act_seed)) * 2 - 1,
                                  torch.zeros(n), obs + 0.01, torch.zeros(n))
        torch.manual_seed(5)
        agent.update(batch)
        updated.append(torch.cat([p.detach().flatten() for p in agent.critic.parameters()]))
    assert torch.equal(updated[0], updated[1]) == (critic_actions == "policy")


def test_a_vaml_refit_trains_only_the_model() -> None:
    hp = MBACHyperparameters(hidden_sizes=(32, 32), model_hidden_sizes=(16, 16), start_steps=300, update_after=300,
                             model_first_max_epochs=3, mle_coefficient=0.001,
                             mle_coefficient_schedule="linear_decay")
    torch.manual_seed(0)
    agent = MBACAgent(4, 1, hp, torch.device("cpu"), known_reward("InvertedPendulum-v5"), 1000, 0)
    obs, action, reward, next_obs, terminated = _real_transitions("InvertedPendulum-v5", 500)
    buffer = ReplayBuffer(4, 1, 500)
    for row in zip(obs, action, reward, next_obs, terminated):
        buffer.add(row[0].astype(np.float32), row[1].astype(np.float32), row[2], row[3].astype(np.float32), row[4])
    before = {name: p.clone() for name, p in [*agent.actor.named_parameters(), *agent.critic.named_parameters()]}
    model_before = [p.clone() for p in agent.model.parameters()]
    agent.refit_model(500, buffer)  # after the warm-up: alpha < 1, so the VAML term and V are in the loss
    assert agent.model_fits[-1][0] == 500 and 0 < agent.model_fits[-1][-1] < 1
    for name, p in [*agent.actor.named_parameters(), *agent.critic.named_parameters()]:
        assert torch.equal(p, before[name]) and p.grad is None, name
    assert all(p.requires_grad for p in agent.actor.parameters())  # unfrozen again for the actor update
    assert any(not torch.equal(a, b) for a, b in zip(model_before, agent.model.parameters()))
    step, error, nll, std, epochs, coefficient = agent.model_fits[-1]
    assert error >= 0 and math.isfinite(nll) and std > 0 and 1 <= epochs <= hp.model_max_epochs


_TINY = dict(hidden_sizes=(32, 32), model_hidden_sizes=(32, 32), start_steps=300, update_after=300, model_every=100,
             model_first_max_epochs=20, batch_size=64, model_batch_size=64)


class _Killed(Exception):
    pass


class _KillAfterFirstCheckpoint(RunContext):
    def save_checkpoint(self, step, algorithm_state):  # type: ignore[no-untyped-def]
        super().save_checkpoint(step, algorithm_state)
        raise _Killed(step)


def _run(folder: Path, hp: MBACHyperparameters, context: type[RunContext] = RunContext,
         checkpoint_every: int = 10**9) -> tuple[list, str]:
    folder.mkdir(parents=True, exist_ok=True)
    seed_everything(0)
    ctx = make_context(folder, 700, context=context, eval_every=350, eval_episodes=2,
                       checkpoint_every=checkpoint_every)
    try:
        train(ctx, hp)
    finally:
        ctx.close()
    return ctx.curve, (folder / "model_fits.csv").read_text()


@pytest.mark.parametrize("arm", [dict(mle_coefficient=1.0),
                                 dict(mle_coefficient=0.001, mle_coefficient_schedule="linear_decay")])
def test_same_seed_same_bytes_and_refits_every_m_steps(tmp_path: Path, arm: dict) -> None:
    hp = MBACHyperparameters(**_TINY, **arm)
    curve_a, fits_a = _run(tmp_path / "a", hp)
    curve_b, fits_b = _run(tmp_path / "b", hp)
    assert curve_a == curve_b and fits_a == fits_b
    lines = fits_a.splitlines()
    assert lines[0] == "step,value_aware_error,nll,mean_std,epochs,mle_coefficient"
    assert [int(line.split(",")[0]) for line in lines[1:]] == [300, 400, 500, 600, 700]


def test_a_run_resumed_from_a_checkpoint_ends_as_the_uninterrupted_one(tmp_path: Path) -> None:
    hp = MBACHyperparameters(**_TINY, mle_coefficient=0.001, mle_coefficient_schedule="linear_decay")
    reference = _run(tmp_path / "reference", hp)
    with pytest.raises(_Killed):
        _run(tmp_path / "resumed", hp, _KillAfterFirstCheckpoint, checkpoint_every=400)
    assert (tmp_path / "resumed" / "checkpoint.pt").exists()
    assert _run(tmp_path / "resumed", hp, checkpoint_every=400) == reference
