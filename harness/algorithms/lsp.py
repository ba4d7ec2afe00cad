"""Latent space policies (Haarnoja et al. 2018a, "Latent Space Policies for Hierarchical Reinforcement Learning").

a = tanh(f(h; s)), h ~ N(0, I), with f a conditional RealNVP (realnvp.py) whose couplings are conditioned on an
embedding of s. The change of variables gives log pi(a|s) exactly (the LSP report's Eq. 8):

    log pi(a|s) = log N(h; 0, I) - log|det df/dh| - sum_i log(1 - a_i^2).

Training is SAC's (sac.py): only the actor changes. A higher level is the same policy on an env whose action is
the frozen lower level's latent (harness/envs/latent_action.py); its max-ent objective is relative to the latents'
normal prior, so its `log_prob` is log pi(h'|s) - log N(h'), the integrand of KL(pi || prior).

The three one-level ways to train (fresh, continued from a pretrained run, with a pretrained behaviour policy) and
the stacked level are the arms of the report's Sec. 4.2; hyperparameters and sources: LSPHyperparameters.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import torch

from harness.algorithms.layers import PolicyNetwork, sequential_mlp
from harness.algorithms.off_policy import Behaviour, train_off_policy
from harness.algorithms.realnvp import ConditionalRealNVP
from harness.algorithms.sac import SACAgent
from harness.algorithms.tanh_gaussian import gaussian_log_prob, tanh_log_det_jacobian
from harness.spec.hyperparameters import LSPHyperparameters, StackedLSPHyperparameters
from harness.spec.run_files import RunRecord
from harness.run.context import FINAL_STATE_FILE, RunContext, RunSettings
from harness.run.seeding import derive_seed


class LatentSpaceActor(PolicyNetwork):
    def __init__(self, obs_dim: int, act_dim: int, hp: LSPHyperparameters):
        super().__init__()
        # ReLU after every layer, the output included (the code)
        self.embedding = sequential_mlp([obs_dim, *hp.embedding_sizes, 2 * act_dim], "relu", activate_output=True)
        self.flow = ConditionalRealNVP(act_dim, 2 * act_dim, hp.coupling_layers,
                                       tuple(hp.coupling_hidden_sizes or (act_dim,)), hp.identity_init)
        self.act_dim = act_dim
        self.squash = hp.squash
        self.normal_prior = hp.action_prior == "normal"

    def transform(self, obs: torch.Tensor, latent: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The action for each latent and log|det da/dh| (flow and squashing together)."""
        x, log_det = self.flow(latent, self.embedding(obs))
        if not self.squash:
            return x, log_det
        return torch.tanh(x), log_det + tanh_log_det_jacobian(x)

    def _log_prob(self, latent: torch.Tensor, action: torch.Tensor, log_det: torch.Tensor) -> torch.Tensor:
        log_prob = gaussian_log_prob(latent) - log_det
        return log_prob - gaussian_log_prob(action) if self.normal_prior else log_prob

    def sample(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Reparameterized actions (batch, act_dim) and their log-probability (relative to the prior)."""
        latent = torch.randn(*obs.shape[:-1], self.act_dim, dtype=obs.dtype, device=obs.device)
        action, log_det = self.transform(obs, latent)
        return action, self._log_prob(latent, action, log_det)

    def action_for_latent(self, obs: torch.Tensor, latent: torch.Tensor) -> torch.Tensor:
        return self.transform(obs, latent)[0]

    def log_prob(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """log pi(a|s) of given actions, by inverting the flow (for checks; training never needs it)."""
        x = torch.atanh(action) if self.squash else action
        latent = self.flow.inverse(x, self.embedding(obs))
        _, log_det = self.transform(obs, latent)
        return self._log_prob(latent, action, log_det)

    def deterministic(self, obs: torch.Tensor) -> torch.Tensor:
        """The prior's mode mapped through the flow (the agent evaluates with its critics instead)."""
        return self.action_for_latent(obs, torch.zeros(*obs.shape[:-1], self.act_dim, dtype=obs.dtype,
                                                       device=obs.device))


class LSPAgent(SACAgent):
    hp: LSPHyperparameters
    actor: LatentSpaceActor

    def make_actor(self, obs_dim: int, act_dim: int) -> LatentSpaceActor:
        return LatentSpaceActor(obs_dim, act_dim, self.hp)

    @torch.inference_mode()
    def act_deterministic(self, obs: np.ndarray) -> np.ndarray:
        """Of `deterministic_candidates` sampled actions, the one the (clipped twin) critics rate highest."""
        state = torch.as_tensor(obs, dtype=torch.float32, device=self.device).unsqueeze(0)
        states = state.expand(self.hp.deterministic_candidates, -1)
        actions, _ = self.actor.sample(states)
        q = torch.amin(self.critic(states, actions), dim=0)
        return actions[int(torch.argmax(q))].cpu().numpy()

    @torch.inference_mode()
    def act_with_latent(self, obs: np.ndarray, latent: np.ndarray) -> np.ndarray:
        """The action for a given latent (the skill-diversity analysis holds h fixed for an episode)."""
        state = torch.as_tensor(obs, dtype=torch.float32, device=self.device).unsqueeze(0)
        h = torch.as_tensor(latent, dtype=torch.float32, device=self.device).unsqueeze(0)
        return self.actor.action_for_latent(state, h)[0].cpu().numpy()


# Fields that fix the networks' shapes: a run that loads a pretrained agent must agree on all of them.
ARCHITECTURE_FIELDS = ("hidden_sizes", "activation", "embedding_sizes", "coupling_layers", "coupling_hidden_sizes",
                       "squash", "action_prior")


@dataclass
class Pretrained:
    """The claim's data run: its hyperparameters and final state (agent and replay)."""

    hp: LSPHyperparameters
    state: dict[str, Any]

    def frozen_actor(self, settings: RunSettings) -> LatentSpaceActor:
        """The pretrained policy network for this run's env (a CPU module without gradients)."""
        env = settings.make_env()  # the env's own spaces, which the pretrained policy acts in
        obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
        env.close()
        actor = LatentSpaceActor(obs_dim, act_dim, self.hp)
        actor.load_state_dict(self.state["agent"]["actor"])
        return actor.eval().requires_grad_(False)


def load_pretrained(data: RunRecord | None) -> Pretrained:
    if data is None:
        raise ValueError("this LSP run reads a pretrained policy: its claim needs a data condition")
    hp = LSPHyperparameters.model_validate(data.manifest.hyperparameters, strict=False)
    state = torch.load(data.path / FINAL_STATE_FILE, map_location="cpu", weights_only=True)  # data, never code
    return Pretrained(hp, state)


def pretrained_lower_level(settings: RunSettings, data: RunRecord | None) -> Callable[[Any], Any]:
    """The stacked LSP's env wrapper: the claim's pretrained LSP, frozen, turns the new level's latent into the
    env's action (the registry's `env_wrapper` for lsp_stacked)."""
    from harness.envs.latent_action import LatentActionWrapper

    low_level = load_pretrained(data).frozen_actor(settings)
    return lambda env: LatentActionWrapper(env, low_level)


def _check_same_architecture(hp: LSPHyperparameters, pretrained: LSPHyperparameters) -> None:
    for name in ARCHITECTURE_FIELDS:
        if getattr(hp, name) != getattr(pretrained, name):
            raise ValueError(f"hyperparameters.{name} = {getattr(hp, name)!r} differs from the pretrained run's "
                             f"{getattr(pretrained, name)!r}: a continued policy keeps its networks")


def _stochastic_policy(actor: LatentSpaceActor) -> Callable[[np.ndarray], np.ndarray]:
    @torch.inference_mode()
    def act(obs: np.ndarray) -> np.ndarray:
        action, _ = actor.sample(torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0))
        return action[0].numpy()
    return act


def train(ctx: RunContext, hp: LSPHyperparameters) -> LSPAgent:
    initial_state = behaviour = None
    if hp.reads_pretrained:
        pretrained = load_pretrained(ctx.data)
        if hp.initialize_from_pretrained:
            _check_same_architecture(hp, pretrained.hp)
            initial_state = pretrained.state
        else:
            policy = _stochastic_policy(pretrained.frozen_actor(ctx.settings))
            behaviour = Behaviour(policy, hp.behaviour_probability, hp.behaviour_steps)
    agent = train_off_policy(ctx, hp, lambda obs_dim, act_dim: LSPAgent(obs_dim, act_dim, hp, ctx.device), "lsp",
                             initial_state=initial_state, behaviour=behaviour)
    _report_stochastic_return(ctx, agent)
    return agent


def train_stacked(ctx: RunContext, hp: StackedLSPHyperparameters) -> LSPAgent:
    """The new level on the env its context wraps (pretrained_lower_level)."""
    agent = train_off_policy(ctx, hp, lambda obs_dim, act_dim: LSPAgent(obs_dim, act_dim, hp, ctx.device),
                             "lsp-stacked")
    _report_stochastic_return(ctx, agent)
    return agent


def _report_stochastic_return(ctx: RunContext, agent: LSPAgent) -> None:
    """The curve shows the best of 100 sampled actions by the critics (the authors' deterministic mode); the
    report does not say which mode its curves show, so the final policy's own stochastic return goes beside it.
    Its own torch seed, so it does not depend on how training consumed the generator, inside a forked generator,
    so what runs after it (an analysis) draws what it drew before this existed. Its episodes are its own
    (seeded from "stochastic-return"), not the last evaluation's, and final_return averages the last
    `metric.last_evals` evaluations: compare the two as modes, not episode by episode."""
    with torch.random.fork_rng():
        torch.manual_seed(derive_seed(ctx.seed, "stochastic-return-torch"))
        ctx.scalars["final_return_stochastic"] = ctx.final_return_of(agent.act, "stochastic-return")
