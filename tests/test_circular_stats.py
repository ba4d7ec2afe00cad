"""Circular statistics of headings against analytic answers, and the skill-diversity analysis on a toy walker."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from harness.statistics.circular import heading_statistics, mean_resultant_length, rayleigh_p, sector_entropy


def test_identical_headings_have_unit_resultant_and_zero_entropy() -> None:
    angles = np.full(30, 2.0)
    assert mean_resultant_length(angles) == pytest.approx(1.0)
    assert sector_entropy(angles) == 0.0
    assert rayleigh_p(30, 1.0) < 1e-12


def test_uniform_headings_have_the_expected_resultant_length() -> None:
    # E[R-bar] for N uniform angles is about sqrt(pi / (4N)) (the Rayleigh distribution of the resultant).
    rng = np.random.default_rng(0)
    n = 30
    r = [mean_resultant_length(rng.uniform(0, 2 * np.pi, n)) for _ in range(4000)]
    assert np.mean(r) == pytest.approx(math.sqrt(math.pi / (4 * n)), rel=0.03)


def test_rayleigh_p_is_uniform_under_the_null_and_matches_its_limit() -> None:
    rng = np.random.default_rng(1)
    n = 30
    p = np.array([rayleigh_p(n, mean_resultant_length(rng.uniform(0, 2 * np.pi, n))) for _ in range(4000)])
    for level in (0.01, 0.05, 0.2, 0.5):
        assert np.mean(p < level) == pytest.approx(level, abs=0.02 + 0.15 * level)
    # For large n the test statistic Z = n R-bar^2 is exponential: p -> exp(-Z).
    z = 3.0
    assert rayleigh_p(100_000, math.sqrt(z / 100_000)) == pytest.approx(math.exp(-z), rel=1e-3)


def test_sector_entropy_of_evenly_spread_headings_is_one() -> None:
    angles = (np.arange(80) % 8) * (2 * np.pi / 8) + 0.1
    assert sector_entropy(angles) == pytest.approx(1.0)


def test_heading_statistics_drop_short_rollouts_and_weigh_by_distance() -> None:
    displacements = np.array([[5.0, 0.0], [0.0, 5.0], [0.1, 0.1], [10.0, 0.0]])
    stats = heading_statistics(displacements, min_distance=1.0)
    assert stats["moved_fraction"] == 0.75
    assert stats["mean_resultant_length"] == pytest.approx(abs(2 + 1j) / 3)
    assert stats["weighted_resultant_length"] == pytest.approx(np.hypot(15.1, 5.1) / (20 + np.hypot(0.1, 0.1)))
    assert stats["circular_std"] == pytest.approx(math.sqrt(-2 * math.log(abs(2 + 1j) / 3)))


class Walker(gym.Env):
    """A point that walks 0.02 per step in the direction of its action's first two components, 1000 steps."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (2,), np.float32)
    action_space = gym.spaces.Box(-1, 1, (8,), np.float32)

    def reset(self, *, seed=None, options=None):  # type: ignore[no-untyped-def]
        super().reset(seed=seed)
        self.position, self.t = self.np_random.normal(size=2), 0
        return self.position.astype(np.float32), self._info()

    def _info(self) -> dict:
        return {"x_position": self.position[0], "y_position": self.position[1]}

    def step(self, action):  # type: ignore[no-untyped-def]
        direction = np.asarray(action[:2], dtype=float)
        self.position = self.position + 0.02 * direction / (np.linalg.norm(direction) + 1e-12)
        self.t += 1
        return self.position.astype(np.float32), 0.0, False, self.t >= 1000, self._info()


class OneWayOrLatent:
    """Always east when acting normally; in the latent's direction when a latent is held fixed."""

    def act(self, obs):  # type: ignore[no-untyped-def]
        return np.array([1.0, 0.0, *np.zeros(6)], np.float32)

    act_deterministic = act

    def act_with_latent(self, obs, latent):  # type: ignore[no-untyped-def]
        return latent


def test_heading_diversity_tells_one_direction_from_many(tmp_path: Path) -> None:
    from harness.envs.ant_directions import heading_diversity

    scalars = heading_diversity(Walker, OneWayOrLatent(), 30, 0, tmp_path)
    for mode in ("resampled", "deterministic"):
        assert scalars[f"mean_resultant_length_{mode}"] == pytest.approx(1.0)
        assert scalars[f"concentrated_{mode}"] == 1.0 and scalars[f"moved_fraction_{mode}"] == 1.0
    # Fixed latents: directions of N(0, I) draws, uniform headings.
    assert scalars["mean_resultant_length_fixed"] < 0.5 and scalars["concentrated_fixed"] == 0.0
    assert scalars["sector_entropy_fixed"] > 0.8
    rows = (tmp_path / "headings.csv").read_text().splitlines()
    assert rows[0] == "mode,episode,dx,dy" and len(rows) == 1 + 3 * 30


def test_any_direction_ant_pays_speed_not_forward_progress() -> None:
    from harness.spec.tasks import make_env

    env = make_env("AntAnyDirection-v5")
    obs, _ = env.reset(seed=0)
    env.action_space.seed(0)  # unseeded random actions made this test flaky: an Ant that falls earns no survive bonus
    assert obs.shape == (107,)
    total_mismatch = 0.0
    for _ in range(20):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        expected = (np.hypot(info["x_velocity"], info["y_velocity"]) + info["reward_survive"]
                    + info["reward_ctrl"] + info["reward_contact"])
        total_mismatch += abs(reward - expected)
        assert info["reward_forward"] == 0.0
        assert info["reward_survive"] == pytest.approx(0.0 if terminated else 0.05)
        if terminated:
            break
    assert total_mismatch < 1e-6
