"""Episodes of a fixed policy on seeded resets: the one evaluation procedure every algorithm is scored by."""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable, Iterable

import numpy as np

from harness.run.seeding import derive_seed
from harness.spec.tasks import make_env

if TYPE_CHECKING:  # gymnasium is imported only to make an env
    import gymnasium as gym

ActFunction = Callable[[np.ndarray], np.ndarray]


def run_episodes(env: gym.Env, act: ActFunction, reset_seeds: Iterable[int]) -> tuple[list[float], list[int]]:
    """Undiscounted return and length of one episode per reset seed."""
    returns, lengths = [], []
    for reset_seed in reset_seeds:
        obs, _ = env.reset(seed=reset_seed)
        total, length, done = 0.0, 0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(act(obs))
            total += float(reward)
            length += 1
            done = terminated or truncated
        returns.append(total)
        lengths.append(length)
    return returns, lengths


def random_policy_score(env_id: str, episodes: int, seed: int) -> tuple[float, float]:
    """Mean and std of a uniform-random policy's return: the usual `min` of a normalized score."""
    env = make_env(env_id)
    rng = np.random.default_rng(derive_seed(seed, "random-policy"))
    act_dim = env.action_space.shape[0]
    returns, _ = run_episodes(
        env, lambda _obs: rng.uniform(-1.0, 1.0, act_dim).astype(np.float32),
        (derive_seed(seed, "random-policy-reset", i) for i in range(episodes)),
    )
    env.close()
    return float(np.mean(returns)), float(np.std(returns))
