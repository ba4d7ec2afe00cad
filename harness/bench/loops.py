"""The timed loops of `harness bench`, each run in its own process (so its thread count is its own).

Every loop does the same work per env step on the same task with the same hyperparameters (Haarnoja et al.
2018b: batch 256, 256x256 ReLU, Adam 3e-4, one update per env step, learned temperature): act, step the env,
store the transition, update. A warm-up of uniform-random steps fills the replay buffer first; only the steps
after it are timed.
"""

from __future__ import annotations

import contextlib
import time
from typing import Any, Callable, Iterator, cast

import gymnasium
import numpy as np
import torch
from torch import nn
from torch.utils.flop_counter import FlopCounterMode

from harness.algorithms.replay_buffer import ReplayBuffer
from harness.algorithms.s2ac import S2ACAgent
from harness.algorithms.sac import SACAgent
from harness.spec.hyperparameters import S2ACHyperparameters, SACHyperparameters, SB3SACHyperparameters
from harness.spec.tasks import make_env

BENCH_TASK = "Hopper-v5"


def _timed_env_loop(env, act: Callable[[np.ndarray], np.ndarray], learn: Callable[..., None], warmup: int,
                    steps: int, seed: int) -> float:
    """Env steps/s over `steps` steps after `warmup` random ones; `learn(obs, action, reward, next_obs, term)`."""
    rng = np.random.default_rng(seed)
    act_dim = env.action_space.shape[0]
    obs, _ = env.reset(seed=seed)
    started = 0.0
    for step in range(warmup + steps):
        if step == warmup:
            started = time.perf_counter()
        action = rng.uniform(-1, 1, act_dim).astype(np.float32) if step < warmup else act(obs)
        next_obs, reward, terminated, truncated, _ = env.step(action)
        learn(obs, action, float(reward), next_obs, terminated, update=step >= warmup)
        obs = next_obs
        if terminated or truncated:
            obs, _ = env.reset()
    return steps / (time.perf_counter() - started)


def harness_sac(warmup: int, steps: int, seed: int) -> float:
    """The harness's SAC agent and replay buffer (harness/algorithms/sac.py), as `train` drives them."""
    env = make_env(BENCH_TASK, {})
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    hp = SACHyperparameters()
    agent = SACAgent(obs_dim, act_dim, hp, torch.device("cpu"))
    buffer = ReplayBuffer(obs_dim, act_dim, warmup + steps)
    rng = np.random.default_rng(seed)

    def learn(obs: np.ndarray, action: np.ndarray, reward: float, next_obs: np.ndarray, terminated: bool,
              update: bool) -> None:
        buffer.add(np.asarray(obs, np.float32), action, reward, np.asarray(next_obs, np.float32), terminated)
        if update:
            agent.update(buffer.sample(hp.batch_size, rng))

    return _timed_env_loop(env, lambda o: agent.act(np.asarray(o, np.float32)), learn, warmup, steps, seed)


def sb3_sac(warmup: int, steps: int, seed: int) -> float:
    """Stable-Baselines3's SAC with the same hyperparameters (harness/algorithms/sb3_sac.py maps them)."""
    from stable_baselines3 import SAC
    from stable_baselines3.common.callbacks import BaseCallback

    from harness.algorithms.sb3_sac import sb3_keyword_arguments

    hp = SB3SACHyperparameters(start_steps=warmup, update_after=warmup)
    model = SAC("MlpPolicy", make_env(BENCH_TASK, {}), seed=seed, device="cpu", verbose=0,
                **sb3_keyword_arguments(hp, warmup + steps))
    marks: dict[str, float] = {}

    class Clock(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps == warmup:
                marks["start"] = time.perf_counter()
            return True

    model.learn(total_timesteps=warmup + steps, callback=Clock(), progress_bar=False)
    return steps / (time.perf_counter() - marks["start"])


class _CleanRLActor(nn.Module):
    """CleanRL's actor parametrization: log-std squashed into [-5, 2] by tanh, not clamped."""

    def __init__(self, obs_dim: int, act_dim: int):
        super().__init__()
        self.trunk = nn.Sequential(nn.Linear(obs_dim, 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU())
        self.mean = nn.Linear(256, act_dim)
        self.log_std = nn.Linear(256, act_dim)

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        h = self.trunk(obs)
        log_std = -5.0 + 0.5 * 7.0 * (torch.tanh(self.log_std(h)) + 1.0)
        normal = torch.distributions.Normal(self.mean(h), log_std.exp())
        u = normal.rsample()
        action = torch.tanh(u)
        log_prob = (normal.log_prob(u) - torch.log(1.0 - action.pow(2) + 1e-6)).sum(-1)
        return action, log_prob


def cleanrl_style_sac(warmup: int, steps: int, seed: int) -> float:
    """The structure of CleanRL's sac_continuous_action.py, written here (not copied) with the same
    hyperparameters as the other loops: two separate Q networks under one unfused Adam, SB3's numpy replay
    buffer with a host-to-tensor copy per batch, torch.distributions for the policy, and CleanRL's delayed
    actor schedule (every second step, two actor and temperature updates: the same number per env step)."""
    from stable_baselines3.common.buffers import ReplayBuffer as SB3ReplayBuffer

    env = make_env(BENCH_TASK, {})
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    torch.manual_seed(seed)

    def q_network() -> nn.Module:
        return nn.Sequential(nn.Linear(obs_dim + act_dim, 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU(),
                             nn.Linear(256, 1))

    actor = _CleanRLActor(obs_dim, act_dim)
    qf1, qf2, qf1_target, qf2_target = q_network(), q_network(), q_network(), q_network()
    qf1_target.load_state_dict(qf1.state_dict())
    qf2_target.load_state_dict(qf2.state_dict())
    q_optimizer = torch.optim.Adam(list(qf1.parameters()) + list(qf2.parameters()), lr=3e-4)
    actor_optimizer = torch.optim.Adam(actor.parameters(), lr=3e-4)
    log_alpha = torch.zeros(1, requires_grad=True)
    alpha_optimizer = torch.optim.Adam([log_alpha], lr=3e-4)
    target_entropy = -float(act_dim)
    # CleanRL stores observations as float32 (it overrides the space's float64 dtype before making the buffer).
    space = env.observation_space
    float32_space = gymnasium.spaces.Box(space.low.astype(np.float32), space.high.astype(np.float32), space.shape,
                                         np.float32)
    buffer = SB3ReplayBuffer(warmup + steps, float32_space, env.action_space, "cpu", handle_timeout_termination=False)
    counter = {"step": 0}

    def update_networks() -> None:
        data = buffer.sample(256)
        alpha = log_alpha.exp().item()
        with torch.no_grad():
            next_action, next_log_prob = actor(data.next_observations)
            next_in = torch.cat([data.next_observations, next_action], 1)
            next_q = torch.min(qf1_target(next_in), qf2_target(next_in)).view(-1) - alpha * next_log_prob
            target = data.rewards.flatten() + (1 - data.dones.flatten()) * 0.99 * next_q
        q_in = torch.cat([data.observations, data.actions], 1)
        q_loss = ((qf1(q_in).view(-1) - target) ** 2).mean() + ((qf2(q_in).view(-1) - target) ** 2).mean()
        q_optimizer.zero_grad()
        q_loss.backward()
        q_optimizer.step()
        if counter["step"] % 2 == 0:
            for _ in range(2):
                action, log_prob = actor(data.observations)
                pi_in = torch.cat([data.observations, action], 1)
                actor_loss = (log_alpha.exp().item() * log_prob - torch.min(qf1(pi_in), qf2(pi_in)).view(-1)).mean()
                actor_optimizer.zero_grad()
                actor_loss.backward()
                actor_optimizer.step()
                with torch.no_grad():
                    _, log_prob = actor(data.observations)
                alpha_loss = (-log_alpha.exp() * (log_prob + target_entropy)).mean()
                alpha_optimizer.zero_grad()
                alpha_loss.backward()
                alpha_optimizer.step()
        with torch.no_grad():
            for net, target_net in ((qf1, qf1_target), (qf2, qf2_target)):
                for p, tp in zip(net.parameters(), target_net.parameters()):
                    tp.data.copy_(0.005 * p.data + 0.995 * tp.data)

    def learn(obs: np.ndarray, action: np.ndarray, reward: float, next_obs: np.ndarray, terminated: bool,
              update: bool) -> None:
        buffer.add(obs, next_obs, action, np.array([reward]), np.array([terminated]), [{}])
        counter["step"] += 1
        if update:
            update_networks()

    def act(obs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            action, _ = actor(torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0))
        return action[0].numpy()

    return _timed_env_loop(env, act, learn, warmup, steps, seed)


LOOPS: dict[str, Callable[[int, int, int], float]] = {
    "harness-sac": harness_sac,
    "sb3-sac": sb3_sac,
    "cleanrl-style-sac": cleanrl_style_sac,
}


# -- updates without an env -------------------------------------------------------------------------------
def _filled_buffer(obs_dim: int, act_dim: int, size: int, seed: int) -> ReplayBuffer:
    rng = np.random.default_rng(seed)
    buffer = ReplayBuffer(obs_dim, act_dim, size)
    for _ in range(size):
        buffer.add(rng.standard_normal(obs_dim).astype(np.float32), rng.uniform(-1, 1, act_dim).astype(np.float32),
                   float(rng.standard_normal()), rng.standard_normal(obs_dim).astype(np.float32), False)
    return buffer


def _median_ms(fn: Callable[[], Any], repeats: int, warmup: int = 3) -> float:
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        fn()
        times.append(time.perf_counter() - started)
    return 1000.0 * float(np.median(times))


@contextlib.contextmanager
def _matmul_precision(precision: str) -> Iterator[None]:
    torch.set_float32_matmul_precision(precision)
    try:
        yield
    finally:
        torch.set_float32_matmul_precision("highest")


def _matmul_gflop(update: Callable[[], Any]) -> float:
    """Matrix-multiply GFLOP of one call, forward and backward passes, counted by torch.utils.flop_counter."""
    with FlopCounterMode(display=False) as counter:
        update()
    return counter.get_total_flops() / 1e9


def _gemm_gflops(repeats: int = 50) -> float:
    """This machine's fp32 matmul speed at the updates' main shape: both critics' 256x256 layer over 1,000 rows."""
    rows, weights = torch.randn(2, 1000, 256), torch.randn(2, 256, 256)
    milliseconds = _median_ms(lambda: torch.bmm(rows, weights), repeats)
    return 2 * rows.numel() * weights.shape[-1] / (milliseconds * 1e6)


def update_costs(repeats: int, seed: int, compile_networks: bool = False) -> dict[str, Any]:
    """Milliseconds per update of SAC and of S2AC (the s2ac-vs-sac-mujoco claim's conditions, Hopper sizes), the
    floor of a SAC update (its network passes, forward and backward, each timed on its own), and each update's
    arithmetic: its matmul GFLOP and this machine's matmul speed, which bound any implementation from below."""
    from harness.spec.claims import load_claim
    from harness.spec.tasks import TaskInfo, task_info

    info = task_info(BENCH_TASK)
    assert isinstance(info, TaskInfo)  # an rl task
    obs_dim, act_dim = info.obs_dim, info.act_dim
    buffer = _filled_buffer(obs_dim, act_dim, 5000, seed)
    rng = np.random.default_rng(seed)
    device = torch.device("cpu")
    torch.manual_seed(seed)

    claim = load_claim("claims/s2ac-vs-sac-mujoco.yaml")
    # The claim's conditions `s2ac` and `sac-fixed` (the S2AC authors' SAC: the same batch size) run s2ac and sac.
    s2ac_hp = cast(S2ACHyperparameters, claim.hyperparameters_for("s2ac", "paper"))
    s2ac_sac_hp = cast(SACHyperparameters, claim.hyperparameters_for("sac-fixed", "paper"))
    sac_hp = SACHyperparameters()
    sac = SACAgent(obs_dim, act_dim, sac_hp, device)
    agents: dict[str, tuple[SACAgent | S2ACAgent, int]] = {
        "sac": (sac, sac_hp.batch_size),
        "sac_at_s2ac_batch": (SACAgent(obs_dim, act_dim, s2ac_sac_hp, device), s2ac_sac_hp.batch_size),
        "s2ac": (S2ACAgent(obs_dim, act_dim, s2ac_hp, device), s2ac_hp.batch_size),
    }
    def timed(name: str) -> float:  # S2AC is ~10x slower: a tenth of the repetitions
        agent, batch_size = agents[name]
        return _median_ms(lambda: agent.update(buffer.sample(batch_size, rng)),
                          max(3, repeats // 10) if name == "s2ac" else repeats)

    costs = {}
    for name, (agent, batch_size) in agents.items():
        costs[f"{name}_update_gflop"] = _matmul_gflop(lambda: agent.update(buffer.sample(batch_size, rng)))
    for name in agents:
        costs[f"{name}_update_ms"] = timed(name)
    with _matmul_precision("medium"):  # the `--matmul-precision medium` option, measured before it is offered
        for name in ("sac", "s2ac"):
            costs[f"{name}_update_bf16_ms"] = timed(name)
    costs["gemm_gflops"] = _gemm_gflops()
    costs["s2ac_m"] = float(s2ac_hp.n_particles)
    costs["s2ac_svgd_steps"] = float(s2ac_hp.svgd_steps)
    costs["s2ac_batch"] = float(s2ac_hp.batch_size)
    costs.update(_sac_floor(sac, buffer, sac_hp.batch_size, repeats, rng))
    costs.update(_s2ac_acting(obs_dim, act_dim, s2ac_hp, repeats, seed))
    if compile_networks:
        costs.update(_sac_compiled_update(obs_dim, act_dim, sac_hp, buffer, repeats, rng))
    return costs


def _s2ac_acting(obs_dim: int, act_dim: int, hp: Any, repeats: int, seed: int) -> dict[str, float]:
    """Milliseconds per evaluation-time action of S2AC: the unrolled sampler (m particles, L SVGD steps) and the
    amortized network (the paper's Sec. 3.4, which reports it about 3x faster)."""
    device = torch.device("cpu")
    obs = np.zeros(obs_dim, dtype=np.float32)
    costs = {}
    for name, amortized in (("s2ac_act_ms", False), ("s2ac_amortized_act_ms", True)):
        torch.manual_seed(seed)
        agent = S2ACAgent(obs_dim, act_dim, hp.model_copy(update={"amortized": amortized}), device)
        costs[name] = _median_ms(lambda: agent.act_deterministic(obs), repeats)
    return costs


def _sac_compiled_update(obs_dim: int, act_dim: int, hp: SACHyperparameters, buffer: ReplayBuffer, repeats: int,
                         rng: np.random.Generator) -> dict[str, Any]:
    """The SAC update with torch.compile'd networks (asked for: compiling takes a minute), measured before it
    would be offered (it is not: it was slower here)."""
    device = torch.device("cpu")
    costs: dict[str, Any] = {}
    compiled = SACAgent(obs_dim, act_dim, hp, device)
    try:
        for name in ("actor", "critic", "critic_target"):
            setattr(compiled, name, torch.compile(getattr(compiled, name)))
        started = time.perf_counter()
        compiled.update(buffer.sample(hp.batch_size, rng))  # the first call compiles
        costs["sac_compile_s"] = time.perf_counter() - started
        costs["sac_update_compiled_ms"] = _median_ms(
            lambda: compiled.update(buffer.sample(hp.batch_size, rng)), repeats, warmup=10)
    except Exception as error:  # no C++ toolchain, an unsupported op: say so instead of failing the bench
        costs["sac_update_compiled_ms"] = None
        costs["sac_compile_error"] = f"{type(error).__name__}: {str(error)[:200]}"
    return costs


def _sac_floor(agent: SACAgent, buffer: ReplayBuffer, batch_size: int, repeats: int,
               rng: np.random.Generator) -> dict[str, float]:
    batch = buffer.sample(batch_size, rng)

    def target_pass() -> None:
        with torch.no_grad():
            next_action, _ = agent.actor.sample(batch.next_obs)
            agent.critic_target(batch.next_obs, next_action)

    def critic_pass() -> None:
        agent.critic(batch.obs, batch.act).sum().backward()

    def actor_pass() -> None:
        action, log_prob = agent.actor.sample(batch.obs)
        (log_prob - agent.critic(batch.obs, action, detach_params=True).sum(0)).sum().backward()

    passes = {name: _median_ms(fn, repeats) for name, fn in
              (("target", target_pass), ("critic", critic_pass), ("actor", actor_pass))}
    agent.actor.zero_grad(set_to_none=True)
    agent.critic.zero_grad(set_to_none=True)
    return {"floor_target_ms": passes["target"], "floor_critic_ms": passes["critic"],
            "floor_actor_ms": passes["actor"], "sac_floor_ms": sum(passes.values())}
