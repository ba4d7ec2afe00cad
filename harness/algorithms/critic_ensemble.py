"""Twin soft Q-functions as one batched ensemble, the Polyak update, and the soft Bellman target."""

from __future__ import annotations

import math

import torch
from torch import nn

# In place: every caller applies them to a fresh layer output that no backward pass reads, so this saves an
# allocation per layer and lets the backward pass work from the output (ELU's backward: 1.4x faster here;
# ReLU's and tanh's results are bit-identical to the out-of-place ops').
ACTIVATIONS = {"relu": torch.relu_, "elu": nn.functional.elu_, "tanh": torch.tanh_}

# Each activation's derivative written in terms of its output h = f(z), so a backward pass needs no stored z:
# relu' = 1{h > 0}; elu' = 1 for z > 0 and e^z = h + 1 below, i.e. 1 + min(h, 0) = 1 - relu(-h) (the relu
# form's own backward is one fused kernel, 2.4x faster here than clamp's); tanh' = 1 - h^2. Differentiated
# again by autograd these give the exact second derivatives (relu'' = 0, elu'' = e^z below 0, tanh'' = -2 h tanh').
ACTIVATION_DERIVATIVES = {
    "relu": lambda h: (h > 0).to(h.dtype),
    "elu": lambda h: 1.0 - torch.relu(-h),
    "tanh": lambda h: 1.0 - h * h,
}


class EnsembleQ(nn.Module):
    """`n_members` independent MLPs Q(s, a) evaluated in one batched matmul per layer (baddbmm).

    Each member is initialized exactly as an `nn.Linear` stack would be (uniform +-1/sqrt(fan_in) weights and
    biases), so the ensemble is the same function class and prior as separate critics, only faster.
    """

    def __init__(self, obs_dim: int, act_dim: int, hidden_sizes: tuple[int, ...], activation: str, n_members: int = 2):
        super().__init__()
        self.n_members = n_members
        self.obs_dim = obs_dim
        self.activation = ACTIVATIONS[activation]
        self.activation_derivative = ACTIVATION_DERIVATIVES[activation]
        sizes = [obs_dim + act_dim, *hidden_sizes, 1]
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
            bound = 1.0 / math.sqrt(fan_in)
            self.weights.append(nn.Parameter(torch.empty(n_members, fan_in, fan_out).uniform_(-bound, bound)))
            self.biases.append(nn.Parameter(torch.empty(n_members, 1, fan_out).uniform_(-bound, bound)))

    def forward(self, obs: torch.Tensor, act: torch.Tensor, detach_params: bool = False) -> torch.Tensor:
        """Q-values (n_members, batch). `detach_params` keeps gradients w.r.t. the inputs only (actor losses)."""
        x = torch.cat([obs, act], dim=-1)  # (batch, obs_dim + act_dim)
        x = x.unsqueeze(0).expand(self.n_members, *x.shape)  # (n_members, batch, in)
        last = len(self.weights) - 1
        for i, (weight, bias) in enumerate(zip(self.weights, self.biases)):
            if detach_params:
                weight, bias = weight.detach(), bias.detach()
            x = torch.baddbmm(bias, x, weight)
            if i < last:
                x = self.activation(x)
        return x.squeeze(-1)

    def min_and_action_gradient(self, obs: torch.Tensor, act: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """min_k Q_k(s, a) (batch, m) and its gradient w.r.t. a (batch, m, act_dim), for m actions per state:
        obs (batch, obs_dim), act (batch, m, act_dim). Critic weights are treated as constants.

        The backward pass is written out instead of asking autograd, for S2AC's sampler, which needs this
        gradient 2 L times per update and differentiates through half of them (Hessian-vector products):
        - the states' share of the first layer is computed once per state, not once per action;
        - each action is back-propagated through its minimizing member only (what the gradient of the min
          is; at an exact tie autograd's amin would split it evenly, this takes the first member);
        - the result is made of plain differentiable ops, so autograd's pass through it for the actor loss
          is first order, not a double backward through the activation.
        tests/test_sac_math.py checks value, gradient and second derivatives against autograd, and
        tests/test_s2ac.py whole S2AC updates against updates whose score comes from autograd.
        """
        batch, m, act_dim = act.shape
        weights = [w.detach() for w in self.weights]
        biases = [b.detach() for b in self.biases]
        members = self.n_members
        state_part = torch.baddbmm(biases[0], obs.unsqueeze(0).expand(members, -1, -1),
                                   weights[0][:, : self.obs_dim])  # (K, batch, H)
        action_part = torch.bmm(act.reshape(1, batch * m, act_dim).expand(members, -1, -1),
                                weights[0][:, self.obs_dim:])  # (K, batch m, H)
        hidden = [self.activation((action_part.view(members, batch, m, -1) + state_part.unsqueeze(2))
                                  .view(members, batch * m, -1))]
        for weight, bias in zip(weights[1:-1], biases[1:-1]):  # bmm then add_: 10% faster here than baddbmm
            hidden.append(self.activation(torch.bmm(hidden[-1], weight).add_(bias)))
        q = torch.baddbmm(biases[-1], hidden[-1], weights[-1]).squeeze(-1)  # (K, batch m)
        q_min, chosen = q.min(dim=0)
        # Rows grouped by their minimizing member: one gather per layer for all members, then one matmul per
        # member on its contiguous block (split's backward is a concatenation, not a zero-filled scatter).
        order = torch.argsort(chosen, stable=True)
        counts = torch.bincount(chosen, minlength=members).tolist()
        flat_rows = chosen.index_select(0, order) * (batch * m) + order
        slopes = [self.activation_derivative(h.reshape(members * batch * m, -1).index_select(0, flat_rows))
                  .split(counts) for h in hidden]
        blocks = []
        for k in range(members):
            g = slopes[-1][k] * weights[-1][k].squeeze(-1)
            for layer in range(len(hidden) - 1, 0, -1):
                g = (g @ weights[layer][k].T) * slopes[layer - 1][k]
            blocks.append(g @ weights[0][k, self.obs_dim:].T)
        gradient = torch.cat(blocks).index_select(0, torch.argsort(order))
        return q_min.view(batch, m), gradient.view(batch, m, act_dim)


@torch.no_grad()
def polyak_update(target: nn.Module, source: nn.Module, tau: float) -> None:
    """target <- (1 - tau) target + tau source, in place; tau = 1 copies, tau = 0 leaves target unchanged."""
    target_params: list[torch.Tensor] = list(target.parameters())
    source_params: list[torch.Tensor] = list(source.parameters())
    torch._foreach_lerp_(target_params, source_params, tau)


def soft_bellman_target(
    reward: torch.Tensor, terminated: torch.Tensor, next_q: torch.Tensor, next_log_prob: torch.Tensor,
    alpha: torch.Tensor | float, gamma: float,
) -> torch.Tensor:
    """y = r + gamma (1 - terminated) (Q'(s', a') - alpha log pi(a'|s')); time-limit truncation still bootstraps."""
    return reward + gamma * (1.0 - terminated) * (next_q - alpha * next_log_prob)
