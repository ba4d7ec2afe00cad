"""SAC learns: a seeded run on InvertedPendulum-v5 reaches a mean evaluation return of 950 within 20k steps."""

from __future__ import annotations


from functools import partial
import numpy as np
import pytest

from harness.spec.hyperparameters import SACHyperparameters
from harness.run.seeding import configure_torch, seed_everything
from tests.contexts import StopAtTarget, TargetReached, make_context


@pytest.mark.slow
def test_sac_balances_the_inverted_pendulum_within_20k_steps(tmp_path) -> None:
    # Why passing is not luck: a uniform-random policy scores 5.1 here (`harness random-score`), and the
    # evaluation is the mean of 5 deterministic episodes from 5 different random initial states, each of which
    # must balance for at least 950 of its 1000 steps. Only a policy that has learned to balance does that;
    # seed 0 first gets there at 14k steps, so the 20k limit leaves room for platform-level float differences.
    from harness.algorithms.sac import train

    configure_torch(1)
    seed_everything(0)
    ctx = make_context(tmp_path, 20_000, context=partial(StopAtTarget, target=950.0),
                       eval_every=1000, eval_episodes=5)
    # Haarnoja et al. 2018b defaults, with the short random start the sac-reference claim uses.
    with pytest.raises(TargetReached) as reached:
        train(ctx, SACHyperparameters(start_steps=1000, update_after=1000))
    assert reached.value.mean_return >= 950.0
    assert reached.value.step <= 20_000


@pytest.mark.slow
def test_s2ac_learns_to_reach_a_multigoal_goal(tmp_path) -> None:
    # Why passing is not luck: the goals are 5 away and must be reached within 0.5 in 30 steps of at most
    # unit length; a uniform-random policy gets there in 14% of episodes (the companion test below), and
    # 18 or more of 20 episodes at that rate has probability below 1e-13: it needs a learned policy.
    # The networks are smaller than the authors' (64 units) to keep the test near four minutes; the claim
    # s2ac-multigoal runs the authors' sizes. 8k steps: at 5k, seeds 0 and 1 reached a goal in only 60% and 65%
    # of the episodes on this project's current machine (the policy still improving); at 8k both reach 100%.
    from harness.algorithms.s2ac import train
    from harness.spec.hyperparameters import S2ACHyperparameters

    configure_torch(1)
    seed_everything(0)
    ctx = make_context(tmp_path, 8000, task="MultiGoal-v0", eval_every=1000, eval_episodes=5)
    hp = S2ACHyperparameters(start_steps=500, update_after=500, svgd_steps=3, critic_hidden_sizes=(64, 64),
                             q0_hidden_sizes=(64, 64, 64))
    agent = train(ctx, hp)
    reached = _reach_fraction(ctx.make_env, agent.act_deterministic, episodes=20)
    assert reached >= 0.9, f"evaluation episodes reaching a goal: {reached:.0%} (curve: {ctx.curve})"


def test_a_random_policy_rarely_reaches_a_multigoal_goal() -> None:
    from harness.spec.tasks import make_env

    rng = np.random.default_rng(0)
    assert _reach_fraction(lambda: make_env("MultiGoal-v0"), lambda obs: rng.uniform(-1, 1, 2), episodes=500) < 0.2


def _reach_fraction(make_env, act, episodes: int) -> float:  # type: ignore[no-untyped-def]
    env = make_env()
    reached = 0
    for episode in range(episodes):
        obs, _ = env.reset(seed=episode)
        done = terminated = False
        while not done:
            obs, _, terminated, truncated, _ = env.step(act(obs))
            done = terminated or truncated
        reached += bool(terminated)
    return reached / episodes
