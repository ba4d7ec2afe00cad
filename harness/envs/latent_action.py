"""Stacking (the LSP report's Sec. 3.3): a frozen latent space policy embedded in the env, its latent h the action.

The new MDP has dynamics p(s'|s, h) = p(s'|s, f(s, h)) and reward r(s, f(s, h)); a higher-level policy trained on
it with SAC is the next level. The wrapper's action space is unbounded (latents are N(0, I) under the low level).
"""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
import torch


class LatentActionWrapper(gym.Wrapper):
    def __init__(self, env: gym.Env, low_level: Any):
        """`low_level`: a frozen harness.algorithms.lsp.LatentSpaceActor of this env's observations and actions."""
        super().__init__(env)
        self.low_level = low_level
        shape = env.action_space.shape
        self.action_space = gym.spaces.Box(-np.inf, np.inf, shape=shape, dtype=np.float32)
        self._obs: np.ndarray | None = None

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._obs = np.asarray(obs, dtype=np.float32)
        return obs, info

    @torch.inference_mode()
    def low_level_action(self, latent: np.ndarray) -> np.ndarray:
        obs = torch.as_tensor(self._obs, dtype=torch.float32).unsqueeze(0)
        h = torch.as_tensor(np.asarray(latent, dtype=np.float32)).unsqueeze(0)
        return self.low_level.action_for_latent(obs, h)[0].numpy()

    def step(self, latent: np.ndarray) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        action = self.low_level_action(latent)
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._obs = np.asarray(obs, dtype=np.float32)
        return obs, reward, terminated, truncated, {**info, "low_level_action": action}
