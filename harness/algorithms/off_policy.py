"""The off-policy training loop SAC and S2AC share: random start, replay, periodic updates, evaluation and
checkpoints at episode ends (so that a resumed run starts a fresh episode and ends with the same curve)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from harness.algorithms.replay_buffer import ReplayBuffer
from harness.algorithms.update_diagnostics import TrainingDiagnostics
from harness.run.diagnostics import DIAGNOSTICS_TABLE
from harness.run.context import RunContext, env_rng_state, restore_env_rng
from harness.run.seeding import derive_seed


StepHook = Callable[[Any, int, ReplayBuffer], None]
"""(agent, env steps so far, replay) after each transition is stored, before that step's updates."""


@dataclass(frozen=True)
class Behaviour:
    """A behaviour policy for the first `steps` env steps: each episode acts with it with `probability`, else
    with the agent (the LSP report's Sec. 4.2 baseline). Both kinds of episode fill the replay."""

    act: Callable[[np.ndarray], np.ndarray]
    probability: float
    steps: int


def train_off_policy(ctx: RunContext, hp: Any, make_agent: Callable[[int, int], Any], rng_label: str,
                     on_step: StepHook | None = None, initial_state: dict[str, Any] | None = None,
                     behaviour: Behaviour | None = None) -> Any:
    """`hp` has start_steps, update_after, update_every, gradient_steps, batch_size and buffer_size; the agent
    has act, act_deterministic, update, state_dict and load_state_dict. `on_step` is for work on the whole
    replay between updates (the model refits of mbac.py); whatever it changes must be in the agent's state.

    `initial_state` ({"agent", "buffer"}, another run's final state) continues that run: no random phase, no
    update delay. With a `behaviour` policy its episodes replace the random phase."""
    env = ctx.make_env()
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    agent = make_agent(obs_dim, act_dim)
    # Capacity beyond the run's length is never used; allocating only what is reachable saves memory.
    inherited = 0 if initial_state is None else int(initial_state["buffer"]["size"])
    buffer = ReplayBuffer(obs_dim, act_dim, min(hp.buffer_size, inherited + ctx.settings.total_steps), ctx.device)
    rng = np.random.default_rng(derive_seed(ctx.seed, rng_label))  # random-phase actions and minibatch indices
    behaviour_rng = np.random.default_rng(derive_seed(ctx.seed, f"{rng_label}-behaviour"))
    fresh = initial_state is None and behaviour is None
    random_steps = hp.start_steps if fresh else 0
    update_after = hp.update_after if initial_state is None else 0

    diagnostics = TrainingDiagnostics()
    restored = ctx.restore()
    if restored is None:
        step = 0
        if initial_state is not None:
            agent.load_state_dict(initial_state["agent"])
            buffer.extend_from(initial_state["buffer"])
        obs, _ = env.reset(seed=ctx.train_env_seed)
    else:
        step, state = restored
        agent.load_state_dict(state["agent"])
        buffer.load_state_dict(state["buffer"])
        rng.bit_generator.state = state["rng"]
        if "behaviour_rng" in state:  # checkpoints written before behaviour policies existed lack it
            behaviour_rng.bit_generator.state = state["behaviour_rng"]
        restore_env_rng(env, state["env_rng"])
        diagnostics.load_state_dict(state.get("diagnostics"))
        obs, _ = env.reset()  # checkpoints are taken at episode ends, so a resumed run starts a fresh episode
    obs = np.asarray(obs, dtype=np.float32)

    def behaviour_episode(step: int) -> bool:
        """The per-episode Bernoulli draw of the behaviour phase (no draw outside it)."""
        return behaviour is not None and step < behaviour.steps and behaviour_rng.random() < behaviour.probability

    by_behaviour = behaviour_episode(step)

    while step < ctx.settings.total_steps:
        if by_behaviour:
            action = np.asarray(behaviour.act(obs), dtype=np.float32)  # type: ignore[union-attr]
        elif step < random_steps:
            action = rng.uniform(-1.0, 1.0, act_dim).astype(np.float32)
        else:
            action = agent.act(obs)
        next_obs, reward, terminated, truncated, _ = env.step(action)
        next_obs = np.asarray(next_obs, dtype=np.float32)
        # Truncation by the time limit is not termination: the target still bootstraps there.
        buffer.add(obs, action, float(reward), next_obs, terminated)
        obs = next_obs
        step += 1

        if on_step is not None:
            on_step(agent, step, buffer)
        if step >= update_after and step % hp.update_every == 0:
            for _ in range(hp.gradient_steps):
                diagnostics.add(agent.update(buffer.sample(hp.batch_size, rng)))
        if ctx.snapshot_due(step):
            ctx.save_snapshot(step, agent.snapshot())
        if ctx.is_eval_step(step):
            ctx.evaluate(step, agent.act_deterministic)
            diagnostics.close_interval(step)
        ctx.tick(step)

        if terminated or truncated:
            if ctx.checkpoint_due(step):
                ctx.save_checkpoint(step, {
                    "agent": agent.state_dict(), "buffer": buffer.state_dict(),
                    "rng": rng.bit_generator.state, "behaviour_rng": behaviour_rng.bit_generator.state,
                    "env_rng": env_rng_state(env), "diagnostics": diagnostics.state_dict(),
                })
            obs, _ = env.reset()
            obs = np.asarray(obs, dtype=np.float32)
            by_behaviour = behaviour_episode(step)
    ctx.write_table(DIAGNOSTICS_TABLE, diagnostics.rows)
    ctx.save_replay(buffer.state_dict)
    ctx.replay = buffer
    ctx.save_final_state(lambda: {"agent": agent.state_dict(), "buffer": buffer.state_dict()})
    env.close()
    return agent
