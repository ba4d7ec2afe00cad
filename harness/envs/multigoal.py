"""The Multi-goal 2-D point mass (Haarnoja et al. 2017, SQL; the S2AC authors' variant) and its goal analysis.

State: position in [-7, 7]^2, starting at the origin. Action: velocity in [-1, 1]^2, s' = clip(s + a).
Reward: -30 |a|^2 - min_g |s' - g|^2, plus 10 on reaching a goal; the episode terminates within 0.5 of a goal
and is truncated after 30 steps (the S2AC authors' STAC/envs/multigoal_env.py; SQL used a 1.0 radius, no goal
bonus and a start drawn from N(0, 0.1^2 I)).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from harness.spec.run_files import table_csv

GOALS = {
    "symmetric": np.array([(5.0, 0.0), (-5.0, 0.0), (0.0, 5.0), (0.0, -5.0)]),
    # S2AC Sec. 4.2: two goals on the left, one on the right.
    "asymmetric": np.array([(5.0, 0.0), (-4.0, 3.0), (-4.0, -3.0)]),
}
ACTION_COST = 30.0
DISTANCE_COST = 1.0
GOAL_REWARD = 10.0
GOAL_RADIUS = 0.5
BOUND = 7.0
COVERED_SHARE = 0.05
"""A goal counts as covered when at least 5% of the analysis episodes end there (one lucky hit is not a mode)."""
EXAMPLE_TRAJECTORIES = 30


class MultiGoalEnv(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self, goals: str = "symmetric"):
        self.goals = GOALS[goals]
        self.observation_space = spaces.Box(-BOUND, BOUND, shape=(2,), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.position = np.zeros(2)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.position = np.zeros(2)  # deterministic start: the policy alone chooses the mode
        return self.position.astype(np.float32), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        action = np.clip(np.asarray(action, dtype=np.float64).ravel(), -1.0, 1.0)
        self.position = np.clip(self.position + action, -BOUND, BOUND)
        distances = np.linalg.norm(self.goals - self.position, axis=1)
        reward = -ACTION_COST * float(action @ action) - DISTANCE_COST * float(np.min(distances) ** 2)
        goal = int(np.argmin(distances))
        terminated = bool(distances[goal] < GOAL_RADIUS)
        if terminated:
            reward += GOAL_REWARD
        return self.position.astype(np.float32), reward, terminated, False, {"goal": goal if terminated else -1}


def goals_explored(goals: np.ndarray, replay: Any) -> float:
    """How many goals training reached at least once: the goals within GOAL_RADIUS of a terminal state in the
    run's replay (an episode terminates only at a goal). A goal never reached in training cannot be in what
    the critic learned, so a policy that skips it says nothing about whether the algorithm finds modes."""
    n = replay.size
    ends = replay.next_obs[:n][replay.terminated[:n] > 0].double().numpy()
    if ends.size == 0:
        return 0.0
    distances = np.linalg.norm(ends[:, None, :] - goals[None, :, :], axis=2)  # (terminal states, goals)
    return float(np.sum((distances < GOAL_RADIUS + 1e-6).any(axis=0)))


def goal_coverage(make_env: Callable[[], gym.Env], policy: Any, episodes: int, seed: int,
                  out_dir: Path, replay: Any) -> dict[str, float]:
    """Roll out the stochastic policy: which goals do its episodes end at, and how evenly?

    Writes goal_hits.csv (share of episodes ending at each goal) and trajectories.csv (the first
    EXAMPLE_TRAJECTORIES episodes, for the figure). Scalars: reached_fraction, goal_share_<i>, goal_entropy
    (nats, of the distribution over the goals reached), goals_covered (goals with share >= COVERED_SHARE),
    left_share (of the goal-reaching episodes, those ending at a goal with x < 0; 0.5 when none reach one);
    goals_explored (goals that training reached at least once, from the run's replay).
    """
    env = make_env()
    goals = cast(MultiGoalEnv, env.unwrapped).goals  # the task's env is a multi-goal one
    n_goals = len(goals)
    hits = np.zeros(n_goals)
    rows = []
    for episode in range(episodes):
        obs, _ = env.reset(seed=seed * 100_003 + episode)
        path = [obs]
        done, info = False, {"goal": -1}
        while not done:
            obs, _, terminated, truncated, info = env.step(policy.act(obs))
            path.append(obs)
            done = terminated or truncated
        if info["goal"] >= 0:
            hits[info["goal"]] += 1
        if episode < EXAMPLE_TRAJECTORIES:
            rows += [(episode, t, float(p[0]), float(p[1])) for t, p in enumerate(path)]
    env.close()
    shares = hits / episodes
    reached = hits.sum()
    entropy = 0.0
    if reached > 0:
        p = hits[hits > 0] / reached
        entropy = float(-(p * np.log(p)).sum()) + 0.0  # + 0.0: one goal gives 0.0, not -0.0
    (out_dir / "goal_hits.csv").write_text(table_csv(("goal", "share"), [(i, float(s)) for i, s in enumerate(shares)]))
    (out_dir / "trajectories.csv").write_text(table_csv(("episode", "t", "x", "y"), rows))
    left = goals[:, 0] < 0
    scalars = {
        "reached_fraction": float(reached / episodes),
        "goal_entropy": entropy,
        "goals_covered": float(np.sum(shares >= COVERED_SHARE)),
        # Of the episodes that reach a goal, the share ending left of the start (x < 0): the side with two goals
        # in the asymmetric variant, where a MaxEnt policy should go more often (S2AC Sec. 4.2).
        "left_share": float(hits[left].sum() / reached) if reached > 0 else 0.5,
    }
    scalars.update({f"goal_share_{i}": float(s) for i, s in enumerate(shares)})
    scalars["goals_explored"] = goals_explored(goals, replay)
    return scalars
