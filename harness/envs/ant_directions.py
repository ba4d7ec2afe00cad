"""Ant rewarded for speed in any direction, and the analysis of where its rollouts go (the LSP report's Sec. 4.1).

Reward (the authors' multi-direction ant: haarnoja/sac@8258e33 sac/envs/multi_direction_env.py:30-34, 41-51,
73-78, 110-127): r = |v_xy(torso)| + 0.05 - 0.005 |a|^2 - 0.0005 sum clip(cfrc_ext, -1, 1)^2, terminating when
the torso's z leaves [0.2, 1.0]. Built as Gymnasium's Ant-v5 with no forward reward, those weights, and the xy
speed added from `info`; the torso's x, y stay in the observation as in rllab's ant.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable, cast

import gymnasium as gym
import numpy as np

from harness.statistics.circular import heading_statistics
from harness.spec.run_files import table_csv
from harness.run.seeding import derive_seed
from harness.spec.tasks import HEADING_MODES, HEADING_STATISTICS

ANT_ANY_DIRECTION_KWARGS = {
    "forward_reward_weight": 0.0, "healthy_reward": 0.05, "ctrl_cost_weight": 0.005, "contact_cost_weight": 5e-4,
    "healthy_z_range": (0.2, 1.0), "exclude_current_positions_from_observation": False,
}
SAMPLING_MODES = HEADING_MODES
"""h redrawn every step (training), h drawn once per episode (what a higher level sees), the evaluation action."""
MIN_DISTANCE = 1.0  # metres: a rollout that moved less has no meaningful heading (protocol)
CONCENTRATED_R_BAR, CONCENTRATED_P = 0.9, 1e-3  # the protocol's pre-registered thresholds
MIN_MOVED_FRACTION = 0.5  # "non-trivial progress": at least half the rollouts moved MIN_DISTANCE (harness choice)


class AnyDirectionSpeed(gym.Wrapper):
    """Adds the torso's planar speed to the reward (Ant-v5 pays only x velocity, here weighted 0)."""

    def step(self, action: np.ndarray) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        speed = float(np.hypot(info["x_velocity"], info["y_velocity"]))
        return obs, float(reward) + speed, terminated, truncated, {**info, "reward_speed": speed}


def make_ant_any_direction(**kwargs: Any) -> gym.Env:
    return AnyDirectionSpeed(gym.make("Ant-v5", **{**ANT_ANY_DIRECTION_KWARGS, **kwargs}))


def _rollout_displacement(env: gym.Env, act: Callable[[np.ndarray], np.ndarray], seed: int) -> np.ndarray:
    obs, info = env.reset(seed=seed)
    start = np.array([info["x_position"], info["y_position"]])
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(act(obs))
        done = terminated or truncated
    return np.array([info["x_position"], info["y_position"]]) - start


def _mode_policy(policy: Any, mode: str, act_dim: int, rng: np.random.Generator) -> Callable[[], Callable]:
    """A factory of per-episode action functions for one sampling mode."""
    if mode == "resampled":
        return lambda: policy.act
    if mode == "deterministic":
        return lambda: policy.act_deterministic

    def fixed_latent_episode() -> Callable[[np.ndarray], np.ndarray]:
        latent = rng.standard_normal(act_dim).astype(np.float32)
        return lambda obs: policy.act_with_latent(obs, latent)
    return fixed_latent_episode


def heading_diversity(make_env: Callable[[], gym.Env], policy: Any, episodes: int, seed: int,
                      out_dir: Path) -> dict[str, float]:
    """Roll out `episodes` episodes per sampling mode on separately seeded envs; the circular statistics of the
    headings of final - initial torso xy. Writes headings.csv (mode, episode, dx, dy) for the polar figure.
    Scalars: <statistic>_<mode> and concentrated_<mode> (1.0 when R-bar >= 0.9, Rayleigh p < 1e-3 and at least
    half the rollouts moved 1 m: the protocol's "moves in one fixed direction" for this training seed)."""
    env = make_env()
    act_dim = cast(gym.spaces.Box, env.action_space).shape[0]  # Ant's actions are continuous
    scalars: dict[str, float] = {}
    rows = []
    for mode_index, mode in enumerate(SAMPLING_MODES):
        rng = np.random.default_rng(derive_seed(seed, "heading-latents"))
        episode_policy = _mode_policy(policy, mode, act_dim, rng)
        displacements = np.array([
            _rollout_displacement(env, episode_policy(), derive_seed(seed, "heading-rollout", episode))
            for episode in range(episodes)
        ])
        rows += [(mode, episode, float(d[0]), float(d[1])) for episode, d in enumerate(displacements)]
        stats = heading_statistics(displacements, MIN_DISTANCE)
        for name in HEADING_STATISTICS[:-1]:  # all but `concentrated`, the verdict's per-seed test below
            scalars[f"{name}_{mode}"] = stats[name]
        scalars[f"concentrated_{mode}"] = float(
            stats["mean_resultant_length"] >= CONCENTRATED_R_BAR and stats["rayleigh_p"] < CONCENTRATED_P
            and stats["moved_fraction"] >= MIN_MOVED_FRACTION
        )
    env.close()
    (out_dir / "headings.csv").write_text(table_csv(("mode", "episode", "dx", "dy"), rows), encoding="utf-8")
    return scalars

