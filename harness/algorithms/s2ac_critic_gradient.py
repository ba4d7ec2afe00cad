"""S2AC's critic backward pass, written out: min_k Q_k(s, a) and its gradient w.r.t. the actions, for the sampler's
2 L gradient evaluations per update (harness/algorithms/s2ac.py)."""

from __future__ import annotations

import torch

from harness.algorithms.critic_ensemble import EnsembleQ

# Each activation's derivative written in terms of its output h = f(z), so a backward pass needs no stored z:
# relu' = 1{h > 0}; elu' = 1 for z > 0 and e^z = h + 1 below, i.e. 1 + min(h, 0) = 1 - relu(-h) (the relu
# form's own backward is one fused kernel, 2.4x faster here than clamp's); tanh' = 1 - h^2. Differentiated
# again by autograd these give the exact second derivatives (relu'' = 0, elu'' = e^z below 0, tanh'' = -2 h tanh').
ACTIVATION_DERIVATIVES = {
    "relu": lambda h: (h > 0).to(h.dtype),
    "elu": lambda h: 1.0 - torch.relu(-h),
    "tanh": lambda h: 1.0 - h * h,
}


def min_and_action_gradient(critic: EnsembleQ, obs: torch.Tensor,
                            act: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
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
    activation, derivative = critic.activation, ACTIVATION_DERIVATIVES[critic.activation_name]
    weights = [w.detach() for w in critic.weights]
    biases = [b.detach() for b in critic.biases]
    members = critic.n_members
    state_part = torch.baddbmm(biases[0], obs.unsqueeze(0).expand(members, -1, -1),
                               weights[0][:, : critic.obs_dim])  # (K, batch, H)
    action_part = torch.bmm(act.reshape(1, batch * m, act_dim).expand(members, -1, -1),
                            weights[0][:, critic.obs_dim:])  # (K, batch m, H)
    hidden = [activation((action_part.view(members, batch, m, -1) + state_part.unsqueeze(2))
                         .view(members, batch * m, -1))]
    for weight, bias in zip(weights[1:-1], biases[1:-1]):  # bmm then add_: 10% faster here than baddbmm
        hidden.append(activation(torch.bmm(hidden[-1], weight).add_(bias)))
    q = torch.baddbmm(biases[-1], hidden[-1], weights[-1]).squeeze(-1)  # (K, batch m)
    q_min, chosen = q.min(dim=0)
    # Rows grouped by their minimizing member: one gather per layer for all members, then one matmul per
    # member on its contiguous block (split's backward is a concatenation, not a zero-filled scatter).
    order = torch.argsort(chosen, stable=True)
    counts = torch.bincount(chosen, minlength=members).tolist()
    flat_rows = chosen.index_select(0, order) * (batch * m) + order
    slopes = [derivative(h.reshape(members * batch * m, -1).index_select(0, flat_rows))
              .split(counts) for h in hidden]
    blocks = []
    for k in range(members):
        g = slopes[-1][k] * weights[-1][k].squeeze(-1)
        for layer in range(len(hidden) - 1, 0, -1):
            g = (g @ weights[layer][k].T) * slopes[layer - 1][k]
        blocks.append(g @ weights[0][k, critic.obs_dim:].T)
    gradient = torch.cat(blocks).index_select(0, torch.argsort(order))
    return q_min.view(batch, m), gradient.view(batch, m, act_dim)
