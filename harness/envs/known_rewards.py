"""Reward and termination of a task as torch functions of (s, a, s'): what Algorithm 1 of the VAML report
assumes known (Sec. 4.1), so the critic target can score model-sampled next states.

Each function reproduces gymnasium's v5 `step` exactly (gymnasium/envs/mujoco/<task>_v5.py); the actions are
the agent's, in [-1, 1] (harness/spec/tasks.py::make_env rescales them), and `action_scale` maps them back.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import torch

TransitionFunction = Callable[[torch.Tensor, torch.Tensor, torch.Tensor], torch.Tensor]
"""(obs (..., obs_dim), agent action (..., act_dim), next_obs (..., obs_dim)) -> (...,) float."""


@dataclass(frozen=True)
class KnownReward:
    reward: TransitionFunction
    terminated: TransitionFunction
    """1.0 where the transition ends the episode by termination (never by the time limit), else 0.0."""
    action_scale: float
    """The env's symmetric action bound: env action = action_scale * agent action."""


def _pendulum_terminated(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    # v5: terminated = not isfinite(obs).all() or |obs[1]| > 0.2, on the post-step observation (obs[1]: hinge angle).
    finite = torch.isfinite(next_obs).all(dim=-1)
    return (~finite | (next_obs[..., 1].abs() > 0.2)).to(next_obs.dtype)


def _pendulum_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    # v5: reward = int(not terminated), so the terminating step pays 0 (v2-v4 paid 1).
    return 1.0 - _pendulum_terminated(obs, action, next_obs)


# Pusher-v5 observation: qpos[:7], qvel[:7], then the centres of mass of tips_arm [14:17], object [17:20],
# goal [20:23]; the reward reads them after the physics step (v5; v2-v4 before it).
_PUSHER_SCALE = 2.0
_PUSHER_NEAR, _PUSHER_DIST, _PUSHER_CONTROL = 0.5, 1.0, 0.1  # pusher_v5.py default reward weights


def _pusher_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    tips, item, goal = next_obs[..., 14:17], next_obs[..., 17:20], next_obs[..., 20:23]
    near = torch.linalg.vector_norm(item - tips, dim=-1)
    dist = torch.linalg.vector_norm(item - goal, dim=-1)
    control = (_PUSHER_SCALE * action).pow(2).sum(dim=-1)
    return -_PUSHER_DIST * dist - _PUSHER_NEAR * near - _PUSHER_CONTROL * control


def _never_terminated(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    return torch.zeros(next_obs.shape[:-1], dtype=next_obs.dtype, device=next_obs.device)


KNOWN_REWARDS: dict[str, KnownReward] = {
    "InvertedPendulum-v5": KnownReward(_pendulum_reward, _pendulum_terminated, action_scale=3.0),
    "Pusher-v5": KnownReward(_pusher_reward, _never_terminated, action_scale=_PUSHER_SCALE),
}


def known_reward(env_id: str) -> KnownReward:
    try:
        return KNOWN_REWARDS[env_id]
    except KeyError:
        raise KeyError(f"no known reward function for {env_id!r} (model-based runs need one; known: "
                       f"{', '.join(sorted(KNOWN_REWARDS))})") from None
