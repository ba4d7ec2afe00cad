"""The tasks a claim may name: a static table (no gymnasium import) plus the one factory that builds them."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

# Claim ids, condition names and task slugs become path components: nothing else is allowed.
PATH_COMPONENT = re.compile(r"^[a-z0-9][a-z0-9._-]*$")
# Condition names also appear inside dotted statistic names (`iqm.<condition>.point`), so no dots.
CONDITION_NAME = re.compile(r"^[a-z0-9][a-z0-9_-]*$")


@dataclass(frozen=True)
class TaskInfo:
    """What the harness knows about a task before creating it."""

    env_id: str
    obs_dim: int
    act_dim: int
    max_episode_steps: int
    paper_versions: str
    """The environment versions the source papers used, for the report's deviations list."""
    version_notes: str
    """How this version differs from the papers' (rewards, observations, termination)."""
    env_kwargs: dict[str, Any] = field(default_factory=dict)

    @property
    def slug(self) -> str:
        return task_slug(self.env_id)


def task_slug(env_id: str) -> str:
    """`Hopper-v5` -> `hopper-v5`: the path component a task gets under results/."""
    return env_id.lower()


_V5 = "gymnasium 1.x MuJoCo v5 on mujoco>=3 (the papers: mujoco-py)"
_HEALTHY_FIX = "the healthy reward is now paid only while healthy (v2-v4 paid it on the terminating step too)"

# Notes summarize the 'Version History' in gymnasium's own env docstrings (gymnasium/envs/mujoco/*_v5.py).
TASKS: dict[str, TaskInfo] = {
    info.env_id: info
    for info in [
        TaskInfo("InvertedPendulum-v5", 4, 1, 1000, "v2", f"{_V5}; {_HEALTHY_FIX}; action range [-3, 3]."),
        TaskInfo("Hopper-v5", 11, 3, 1000, "v2/v3", f"{_V5}; {_HEALTHY_FIX}."),
        TaskInfo(
            "Walker2d-v5", 17, 6, 1000, "v2/v3",
            f"{_V5}; {_HEALTHY_FIX}; both feet now have friction 1.9 (v2-v4: right foot 0.9), "
            "so the right foot slides less.",
        ),
        TaskInfo("HalfCheetah-v5", 17, 6, 1000, "v2/v3", f"{_V5}; reward unchanged, no termination."),
        TaskInfo(
            "Ant-v5", 105, 8, 1000, "v2 or rllab Ant",
            f"{_V5}; {_HEALTHY_FIX}; contact cost always in the reward; observation drops the "
            "always-zero worldbody contact forces (105-dim; v2: 111).",
        ),
        TaskInfo(
            "Humanoid-v5", 348, 17, 1000, "v2 or rllab Humanoid",
            f"{_V5}; {_HEALTHY_FIX}; contact cost restored as in v3 (removed in v4); observation drops "
            "always-zero worldbody/root terms (348-dim; v2: 376); action range [-0.4, 0.4].",
        ),
        TaskInfo(
            "Pusher-v5", 23, 7, 100, "v2",
            f"{_V5}; object density raised above air's; distance rewards now use the state after the "
            "physics step (v2-v4: before); action range [-2, 2].",
        ),
    ]
}


def task_info(env_id: str) -> TaskInfo:
    try:
        return TASKS[env_id]
    except KeyError:
        known = ", ".join(sorted(TASKS))
        raise KeyError(f"unknown task {env_id!r}; known tasks: {known}") from None


def make_env(env_id: str, env_kwargs: dict[str, Any] | None = None):
    """Build a task for training or evaluation, with actions rescaled to [-1, 1].

    Policies act in [-1, 1] (softlearning and SB3 do the same); the rescaling is affine, so it only shifts
    log-probabilities by a constant and leaves every algorithm's optimum unchanged.
    """
    import gymnasium as gym
    import numpy as np
    from gymnasium.wrappers import RescaleAction

    info = task_info(env_id)
    kwargs = {**info.env_kwargs, **(env_kwargs or {})}
    env = gym.make(env_id, **kwargs)
    low, high = env.action_space.low, env.action_space.high
    if not (np.all(low == -1.0) and np.all(high == 1.0)):
        ones = np.ones(env.action_space.shape, dtype=np.float32)
        env = RescaleAction(env, min_action=-ones, max_action=ones)
    return env
