"""The Multi-goal environment's dynamics and reward by hand, and the goal analysis on scripted policies."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from harness.algorithms.replay_buffer import ReplayBuffer
from harness.envs.multigoal import GOALS, goal_coverage, goals_explored
from harness.spec.tasks import make_env


def test_dynamics_reward_and_termination_by_hand() -> None:
    env = make_env("MultiGoal-v0")
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(obs, [0.0, 0.0])
    obs, reward, terminated, truncated, _ = env.step(np.array([1.0, 0.5]))
    np.testing.assert_allclose(obs, [1.0, 0.5])
    # -30 |a|^2 - min_g |s' - g|^2 with the nearest goal (5, 0): -30 * 1.25 - (16 + 0.25)
    assert reward == pytest.approx(-37.5 - 16.25)
    assert not terminated and not truncated
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(np.array([1.0, -0.5 / 3]))
    np.testing.assert_allclose(obs, [4.0, 0.0], atol=1e-6)
    obs, reward, terminated, _, info = env.step(np.array([0.8, 0.0]))
    # Within 0.5 of (5, 0): terminated, +10 on top of the costs.
    assert terminated and info["goal"] == 0
    assert reward == pytest.approx(-30 * 0.64 - 0.2**2 + 10.0, abs=1e-6)


def test_positions_are_clipped_and_episodes_truncate_after_30_steps() -> None:
    env = make_env("MultiGoal-v0")
    env.reset(seed=0)
    truncated = False
    for step in range(30):
        obs, _, terminated, truncated, _ = env.step(np.array([1.0, 1.0]))
        assert not terminated
    assert truncated and np.all(obs <= 7.0)
    np.testing.assert_allclose(obs, [7.0, 7.0])


def _replay(transitions) -> ReplayBuffer:  # type: ignore[no-untyped-def]
    """A replay of (next position, terminated) transitions, as training would have stored them."""
    buffer = ReplayBuffer(2, 2, capacity=max(len(transitions), 1))
    for position, terminated in transitions:
        buffer.add(np.zeros(2, np.float32), np.zeros(2, np.float32), 0.0, np.array(position, np.float32), terminated)
    return buffer


def test_goals_explored_counts_the_goals_training_reached() -> None:
    goals = GOALS["symmetric"]
    assert goals_explored(goals, _replay([])) == 0.0
    # Terminal states near (5, 0) twice and (0, -5) once; a non-terminal pass near (-5, 0) does not count.
    replay = _replay([((4.7, 0.1), True), ((4.9, -0.2), True), ((0.3, -4.8), True), ((-5.0, 0.1), False),
                      ((2.0, 2.0), False)])
    assert goals_explored(goals, replay) == 2.0
    # A terminal state at the radius's edge counts; one just outside does not.
    assert goals_explored(goals, _replay([((0.0, 4.5), True), ((-4.49, 0.0), True)])) == 1.0


class Scripted:
    """A policy object (what an analysis gets) around an action function."""

    def __init__(self, act):  # type: ignore[no-untyped-def]
        self.act = act


def test_goal_coverage_of_scripted_policies(tmp_path: Path) -> None:
    right = goal_coverage(lambda: make_env("MultiGoal-v0"), Scripted(lambda obs: np.array([1.0, 0.0])), 20, 0,
                          tmp_path, _replay([]))
    assert right["reached_fraction"] == 1.0 and right["goal_share_0"] == 1.0
    assert right["goals_covered"] == 1.0 and right["goal_entropy"] == 0.0 and right["left_share"] == 0.0
    rng = np.random.default_rng(0)
    directions = [np.array(d) for d in ((1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0))]
    state = {"direction": directions[0]}

    def four_ways(obs):  # a fresh direction at the start of each episode: the four goals equally often
        if np.allclose(obs, 0.0):
            state["direction"] = directions[rng.integers(4)]
        return state["direction"]

    even = goal_coverage(lambda: make_env("MultiGoal-v0"), Scripted(four_ways), 400, 0, tmp_path, _replay([]))
    assert even["goals_covered"] == 4.0
    assert even["goal_entropy"] == pytest.approx(np.log(4), abs=0.02)
    assert (tmp_path / "trajectories.csv").read_text().startswith("episode,t,x,y\n")
    left = goal_coverage(lambda: make_env("MultiGoalAsymmetric-v0"), Scripted(lambda obs: np.array([-0.8, 0.6])), 5,
                         0, tmp_path, _replay([((-4.2, 2.9), True)]))
    assert left["goals_explored"] == 1.0
    assert left["goal_share_1"] == 1.0 and left["left_share"] == 1.0
