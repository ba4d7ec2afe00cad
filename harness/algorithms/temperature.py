"""The entropy temperature alpha that SAC and S2AC share: a fixed number, or learned (Haarnoja et al. 2018b, Eq. 18)
in log space as softlearning learns it, with Adam at the agent's learning rate."""

from __future__ import annotations

import math
from typing import Any, Iterable, Union

import torch


def make_adam(params: Iterable[torch.Tensor], lr: float, device: torch.device) -> torch.optim.Adam:
    # fused=True is the same Adam arithmetic in one kernel per step (measured faster on CPU and GPU).
    return torch.optim.Adam(params, lr=lr, fused=device.type in ("cpu", "cuda"))


class Temperature:
    def __init__(self, alpha: Union[float, str], initial_alpha: float, target_entropy: Union[float, str],
                 act_dim: int, learning_rate: float, device: torch.device):
        self.learned = alpha == "auto"
        if self.learned:
            self.log_alpha = torch.tensor(math.log(initial_alpha), device=device, requires_grad=True)
            self.optimizer = make_adam([self.log_alpha], learning_rate, device)
            self.target_entropy = float(-act_dim if target_entropy == "auto" else target_entropy)
        else:
            self.fixed = torch.tensor(float(alpha), device=device)

    def value(self) -> torch.Tensor:
        """alpha, with no gradient."""
        return self.log_alpha.detach().exp() if self.learned else self.fixed

    def update(self, log_prob: torch.Tensor) -> None:
        """One step on J(alpha) = E[-alpha (log pi + target entropy)] (Eq. 18) for detached per-state log pi;
        nothing when alpha is fixed."""
        if not self.learned:
            return
        loss = -(self.log_alpha * (log_prob + self.target_entropy)).mean()
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.optimizer.step()

    def set(self, alpha: torch.Tensor) -> None:
        """Make alpha this value (a snapshot's): the learned one through its log."""
        if self.learned:
            with torch.no_grad():
                self.log_alpha.copy_(alpha.log())
        else:
            self.fixed = alpha.clone()

    def state_dict(self) -> dict[str, Any]:
        """The checkpoint entries (`log_alpha`, `alpha_optimizer`); none for a fixed alpha, which the
        hyperparameters already hold."""
        if not self.learned:
            return {}
        return {"log_alpha": self.log_alpha.detach().clone(), "alpha_optimizer": self.optimizer.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if self.learned:
            with torch.no_grad():
                self.log_alpha.copy_(state["log_alpha"])
            self.optimizer.load_state_dict(state["alpha_optimizer"])
