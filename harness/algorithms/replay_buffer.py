"""A preallocated torch replay buffer of transitions (the same for every off-policy algorithm here)."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import torch


class Transitions(NamedTuple):
    obs: torch.Tensor  # (batch, obs_dim)
    act: torch.Tensor  # (batch, act_dim)
    reward: torch.Tensor  # (batch,)
    next_obs: torch.Tensor  # (batch, obs_dim)
    terminated: torch.Tensor  # (batch,) 1.0 where the episode ended by termination, not by the time limit


class ReplayBuffer:
    """FIFO buffer; `sample` draws indices uniformly with replacement from a NumPy generator the caller owns."""

    def __init__(self, obs_dim: int, act_dim: int, capacity: int, device: torch.device | str = "cpu"):
        self.capacity = capacity
        self.device = torch.device(device)
        # Stored on the CPU: appends are per step and cheap there; batches move to the device when sampled.
        self.obs = torch.zeros((capacity, obs_dim), dtype=torch.float32)
        self.act = torch.zeros((capacity, act_dim), dtype=torch.float32)
        self.reward = torch.zeros(capacity, dtype=torch.float32)
        self.next_obs = torch.zeros((capacity, obs_dim), dtype=torch.float32)
        self.terminated = torch.zeros(capacity, dtype=torch.float32)
        self.position = 0
        self.size = 0

    def add(self, obs: np.ndarray, act: np.ndarray, reward: float, next_obs: np.ndarray, terminated: bool) -> None:
        i = self.position
        self.obs[i] = torch.from_numpy(obs)
        self.act[i] = torch.from_numpy(act)
        self.reward[i] = float(reward)
        self.next_obs[i] = torch.from_numpy(next_obs)
        self.terminated[i] = float(terminated)
        self.position = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int, rng: np.random.Generator) -> Transitions:
        index = torch.from_numpy(rng.integers(0, self.size, size=batch_size))
        batch = Transitions(
            self.obs[index], self.act[index], self.reward[index], self.next_obs[index], self.terminated[index]
        )
        if self.device.type != "cpu":
            batch = Transitions(*(t.to(self.device, non_blocking=True) for t in batch))
        return batch

    def state_dict(self) -> dict[str, Any]:
        n = self.size
        return {
            "obs": self.obs[:n].clone(), "act": self.act[:n].clone(), "reward": self.reward[:n].clone(),
            "next_obs": self.next_obs[:n].clone(), "terminated": self.terminated[:n].clone(),
            "position": self.position, "size": self.size, "capacity": self.capacity,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state["capacity"] != self.capacity:
            raise ValueError(f"replay capacity {state['capacity']} in checkpoint, {self.capacity} configured")
        n = int(state["size"])
        for name in ("obs", "act", "reward", "next_obs", "terminated"):
            getattr(self, name)[:n] = state[name]
        self.position, self.size = int(state["position"]), n

    def extend_from(self, state: dict[str, Any]) -> None:
        """Start from another run's replay (a continued run's buffer is larger: the old rows, then room)."""
        n = int(state["size"])
        if n > self.capacity:
            raise ValueError(f"replay of {n} transitions does not fit a capacity of {self.capacity}")
        # A replay that wrapped around is stored oldest-first from `position`: unroll it so FIFO order holds.
        shift = int(state["position"]) if n == int(state["capacity"]) else 0
        for name in ("obs", "act", "reward", "next_obs", "terminated"):
            getattr(self, name)[:n] = torch.roll(state[name], -shift, dims=0)
        self.position, self.size = n % self.capacity, n
