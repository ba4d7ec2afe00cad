"""The latent-space-policy report's tabular lemma (Sec. 3.5, Lemma 1), checked exactly on small random MDPs.

Lemma 1: on a deterministic tabular MDP, Monte-Carlo Q-learning from D episodes of the optimal policy pi*, with Q
initialized pessimistically, derives pi* with probability >= 1 - sum_i (1 - p(s_i))^D, p from Eq. 13. Per MDP and D
this module computes the exact probability that the derived policy equals pi* (inclusion-exclusion over the states
pi* can reach), measures the actual algorithm's success rate over independent trials, and evaluates three bounds:
the lemma as stated over all N states, Eq. 13's p over the reachable states only, and the corrected union bound
(q(s) = P(an episode visits s)) over the reachable states.

Conventions (each is a reading of the report, named in claims/lsp-tabular-lemma.yaml):
- an episode takes T actions, at t = 0..T-1; Eq. 13 sums p(s_t = s) up to t = T, but s_T has no action, so its Q
  is never learned: p(s) here sums t = 0..T-1, the visits that update Q;
- pi* is the discounted (gamma < 1) optimum, stationary and deterministic (ties have probability 0 with continuous
  rewards); the lemma's argument needs only that the behaviour policy is deterministic and equal to pi*;
- a state whose actions are all tied at the init has no derived action (greedy = UNDETERMINED): counting argmax's
  tie-break as "recovered" would make success depend on the tie-break rule, not on learning.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from harness.spec.hyperparameters import TabularLemmaHyperparameters
from harness.run.context import StudyContext
from harness.run.seeding import derive_seed
from harness.spec.tasks import TABULAR_LEMMA_TABLES

TASKS = ("tabular-random-mdp", "tabular-time-indexed")
TABLE = TABULAR_LEMMA_TABLES[0]
UNDETERMINED = -1
MAX_REACHABLE = 20  # 2^20 subsets: the inclusion-exclusion stays exact and fast below this
TOLERANCE = 1e-9  # a bound "violated" by less than float rounding of the alternating sum is not violated


class TabularMDP(NamedTuple):
    """A deterministic finite MDP: s' = next_state[s, a], reward[s, a] in [-R, R], s_0 ~ rho0."""

    next_state: np.ndarray  # (N, M) int
    reward: np.ndarray  # (N, M) float
    rho0: np.ndarray  # (N,) float, sums to 1


def make_random_mdp(rng: np.random.Generator, n_states: int, n_actions: int, n_start: int,
                    reward_bound: float) -> TabularMDP:
    """Every (s, a) goes to a uniform random state: pi*'s paths end in cycles, whose states are revisited."""
    next_state = rng.integers(n_states, size=(n_states, n_actions))
    reward = rng.uniform(-reward_bound, reward_bound, size=(n_states, n_actions))
    rho0 = np.zeros(n_states)
    rho0[rng.choice(n_states, size=n_start, replace=False)] = rng.dirichlet(np.ones(n_start))
    return TabularMDP(next_state, reward, rho0)


def make_time_indexed_mdp(rng: np.random.Generator, horizon: int, width: int, n_actions: int, n_start: int,
                          reward_bound: float) -> TabularMDP:
    """States (t, j) = t * width + j: every action moves from layer t to a random state of layer t + 1 (the last
    layer wraps to layer 0, reached only at t = T, where no action is taken), so no episode revisits a state."""
    n_states = horizon * width
    layer = np.arange(n_states) // width
    next_layer = (layer + 1) % horizon
    next_state = next_layer[:, None] * width + rng.integers(width, size=(n_states, n_actions))
    reward = rng.uniform(-reward_bound, reward_bound, size=(n_states, n_actions))
    rho0 = np.zeros(n_states)
    rho0[rng.choice(width, size=n_start, replace=False)] = rng.dirichlet(np.ones(n_start))
    return TabularMDP(next_state, reward, rho0)


def optimal_policy(mdp: TabularMDP, gamma: float, tol: float = 1e-12) -> np.ndarray:
    """pi*(s) by value iteration on the discounted problem: `(N,)` actions."""
    value = np.zeros(len(mdp.rho0))
    while True:
        q = mdp.reward + gamma * value[mdp.next_state]
        new = q.max(axis=1)
        if np.max(np.abs(new - value)) < tol:
            return q.argmax(axis=1)
        value = new


def path_from(mdp: TabularMDP, policy: np.ndarray, start: int | np.integer, horizon: int) -> np.ndarray:
    """The states s_0..s_{T-1} where `policy` acts from `start` (deterministic dynamics: one path per start)."""
    states = np.empty(horizon, dtype=int)
    s = start
    for t in range(horizon):
        states[t] = s
        s = mdp.next_state[s, policy[s]]
    return states


def visit_statistics(mdp: TabularMDP, policy: np.ndarray, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """(p, q), each `(N,)`: p(s) = sum_t P(s_t = s), Eq. 13 (an expected visit count, > 1 on a revisited state);
    q(s) = P(the episode visits s at all), the probability the lemma's proof needs."""
    p, q = np.zeros(len(mdp.rho0)), np.zeros(len(mdp.rho0))
    for start in np.flatnonzero(mdp.rho0):
        path = path_from(mdp, policy, start, horizon)
        np.add.at(p, path, mdp.rho0[start])
        q[np.unique(path)] += mdp.rho0[start]
    return p, q


def reachable_states(mdp: TabularMDP, policy: np.ndarray, horizon: int) -> np.ndarray:
    """The states where pi* acts with positive probability: the only ones Q can be learned on."""
    starts = np.flatnonzero(mdp.rho0)
    return np.unique(np.concatenate([path_from(mdp, policy, s, horizon) for s in starts]))


def exact_success(mdp: TabularMDP, policy: np.ndarray, horizon: int, episodes: np.ndarray) -> np.ndarray:
    """P(D i.i.d. episodes visit every reachable state), per D in `episodes`: by inclusion-exclusion,
    sum over subsets A of the reachable set of (-1)^|A| P(one episode avoids A)^D. `(len(episodes),)`."""
    reachable = reachable_states(mdp, policy, horizon)
    if len(reachable) > MAX_REACHABLE:
        raise ValueError(f"{len(reachable)} reachable states: inclusion-exclusion needs 2^{len(reachable)} terms")
    bit = {s: 1 << i for i, s in enumerate(reachable)}
    starts = np.flatnonzero(mdp.rho0)
    masks = np.array([sum(bit[s] for s in set(path_from(mdp, policy, s0, horizon).tolist())) for s0 in starts])
    subsets = np.arange(1 << len(reachable))  # (2^|R|,) every A as a bitmask
    avoids = (subsets[:, None] & masks[None, :]) == 0  # (2^|R|, k): does the path from start j miss A?
    avoid_probability = avoids @ mdp.rho0[starts]  # (2^|R|,)
    sign = np.where(np.array([bin(a).count("1") for a in subsets]) % 2 == 0, 1.0, -1.0)
    return np.array([float(sign @ avoid_probability ** d) for d in episodes])


def union_bound(visit: np.ndarray, states: np.ndarray, episodes: np.ndarray) -> np.ndarray:
    """1 - sum_{s in states} (1 - visit(s))^D per D: the lemma's Eq. 14 with whatever `visit` is plugged in."""
    return np.array([1.0 - float(np.sum((1.0 - visit[states]) ** d)) for d in episodes])


def greedy_policy(q_hat: np.ndarray) -> np.ndarray:
    """argmax_a Q-hat(s, a), UNDETERMINED where the maximum is tied (an unvisited state: every action at the init)."""
    top = q_hat.max(axis=1, keepdims=True)
    greedy = q_hat.argmax(axis=1)
    greedy[(q_hat == top).sum(axis=1) > 1] = UNDETERMINED
    return greedy


def pessimistic_init(horizon: int, reward_bound: float) -> float:
    """Strictly below -T R, every return's lower bound (the lemma: Q-hat <= -T R), so a pair seen once always beats
    an unseen one, even at a return of exactly -T R."""
    return -horizon * reward_bound - 1.0


def monte_carlo_q_learning(mdp: TabularMDP, behaviour: np.ndarray, horizon: int, gamma: float, init: float,
                           checkpoints: np.ndarray, rng: np.random.Generator) -> list[np.ndarray]:
    """First-visit Monte-Carlo Q-learning from episodes of `behaviour`: Q-hat(s, a) is the mean of the discounted
    returns recorded after the first visit of (s, a) in each episode, `init` where none was recorded. Returns the
    greedy policy after each checkpoint's number of episodes (one learning run, read at increasing D)."""
    n_states, n_actions = mdp.reward.shape
    return_sum, return_count = np.zeros((n_states, n_actions)), np.zeros((n_states, n_actions))
    greedy_at: list[np.ndarray] = []
    for episode in range(1, int(checkpoints[-1]) + 1):
        s = int(rng.choice(n_states, p=mdp.rho0))
        states, actions, rewards = [], [], []
        for _ in range(horizon):
            a = int(behaviour[s])
            states.append(s)
            actions.append(a)
            rewards.append(float(mdp.reward[s, a]))
            s = int(mdp.next_state[s, a])
        returns, g = [0.0] * horizon, 0.0
        for t in reversed(range(horizon)):
            g = rewards[t] + gamma * g
            returns[t] = g
        seen: set[tuple[int, int]] = set()
        for t in range(horizon):
            pair = (states[t], actions[t])
            if pair not in seen:
                seen.add(pair)
                return_sum[pair] += returns[t]
                return_count[pair] += 1
        if episode in checkpoints:
            q_hat = np.where(return_count > 0, return_sum / np.maximum(return_count, 1), init)
            greedy_at.append(greedy_policy(q_hat))
    return greedy_at


class MDPResult(NamedTuple):
    """One MDP's numbers, each `(len(episodes),)` except the scalars."""

    exact: np.ndarray  # P(derived policy = pi* on the reachable states)
    exact_all: np.ndarray  # P(derived policy = pi* on all N states): 0 unless every state is reachable
    empirical: np.ndarray
    empirical_all: np.ndarray
    stated: np.ndarray  # the lemma as written: Eq. 13's p over all N states
    stated_reachable: np.ndarray  # Eq. 13's p over the reachable states
    corrected: np.ndarray  # q over the reachable states: a valid union bound
    max_visit_count: float
    reachable_fraction: float


def study_mdp(mdp: TabularMDP, hp: TabularLemmaHyperparameters, rng: np.random.Generator) -> MDPResult:
    episodes = np.array(hp.episodes)
    pi_star = optimal_policy(mdp, hp.gamma)
    p, q = visit_statistics(mdp, pi_star, hp.horizon)
    reachable = reachable_states(mdp, pi_star, hp.horizon)
    every_state = np.arange(len(mdp.rho0))
    exact = exact_success(mdp, pi_star, hp.horizon, episodes)
    init = pessimistic_init(hp.horizon, hp.reward_bound)
    wins, wins_all = np.zeros(len(episodes)), np.zeros(len(episodes))
    for _ in range(hp.trials):
        for i, greedy in enumerate(monte_carlo_q_learning(mdp, pi_star, hp.horizon, hp.gamma, init, episodes, rng)):
            wins[i] += np.array_equal(greedy[reachable], pi_star[reachable])
            wins_all[i] += np.array_equal(greedy, pi_star)
    return MDPResult(
        exact=exact, exact_all=exact if len(reachable) == len(every_state) else np.zeros(len(episodes)),
        empirical=wins / hp.trials, empirical_all=wins_all / hp.trials,
        stated=union_bound(p, every_state, episodes), stated_reachable=union_bound(p, reachable, episodes),
        corrected=union_bound(q, reachable, episodes),
        max_visit_count=float(p.max()), reachable_fraction=len(reachable) / len(every_state),
    )


def make_mdp(task: str, rng: np.random.Generator, hp: TabularLemmaHyperparameters) -> TabularMDP:
    if task == "tabular-random-mdp":
        return make_random_mdp(rng, hp.n_states, hp.n_actions, hp.n_start_states, hp.reward_bound)
    if task == "tabular-time-indexed":
        return make_time_indexed_mdp(rng, hp.horizon, hp.layer_width, hp.n_actions, hp.n_start_states,
                                     hp.reward_bound)
    raise ValueError(f"{task!r} is not a tabular-lemma task ({', '.join(TASKS)})")


def _violated(exact: np.ndarray, bound: np.ndarray) -> np.ndarray:
    return exact < bound - TOLERANCE


def _mismatch(empirical: np.ndarray, exact: np.ndarray, trials: int) -> np.ndarray:
    """Beyond 4 binomial standard errors (+ one trial's worth, for exact 0 or 1): about 6e-5 per cell by chance."""
    exact = np.clip(exact, 0.0, 1.0)  # the alternating sum can land 1e-17 outside [0, 1]
    return np.abs(empirical - exact) > 4 * np.sqrt(exact * (1 - exact) / trials) + 1.0 / trials


def summarize(results: list[MDPResult], trials: int) -> dict[str, float]:
    """Per-run scalars over every (MDP, D) cell of the run."""
    stack = {name: np.stack([getattr(r, name) for r in results]) for name in MDPResult._fields[:7]}  # (mdps, D)
    errors = np.concatenate([np.abs(stack["empirical"] - stack["exact"]).ravel(),
                             np.abs(stack["empirical_all"] - stack["exact_all"]).ravel()])
    mismatches = np.concatenate([_mismatch(stack["empirical"], stack["exact"], trials).ravel(),
                                 _mismatch(stack["empirical_all"], stack["exact_all"], trials).ravel()])
    return {
        "stated_bound_violation_rate": float(_violated(stack["exact_all"], stack["stated"]).mean()),
        "stated_reachable_bound_violation_rate": float(_violated(stack["exact"], stack["stated_reachable"]).mean()),
        "corrected_bound_violation_rate": float(_violated(stack["exact"], stack["corrected"]).mean()),
        "max_stated_bound_excess": float(np.max(stack["stated"] - stack["exact_all"])),
        "max_stated_reachable_bound_excess": float(np.max(stack["stated_reachable"] - stack["exact"])),
        "stated_bound_above_one_rate": float((stack["stated"] > 1 + TOLERANCE).mean()),
        "corrected_bound_slack": float((stack["exact"] - stack["corrected"]).mean()),
        "visit_count_above_one_share": float(np.mean([r.max_visit_count > 1 + TOLERANCE for r in results])),
        "max_visit_count": float(np.mean([r.max_visit_count for r in results])),
        "reachable_fraction": float(np.mean([r.reachable_fraction for r in results])),
        "all_states_reachable_share": float(np.mean([r.reachable_fraction == 1.0 for r in results])),
        "exact_success": float(stack["exact"].mean()),
        "empirical_success": float(stack["empirical"].mean()),
        "max_empirical_error": float(errors.max()),
        "empirical_mismatch_rate": float(mismatches.mean()),
    }


def table_rows(results: list[MDPResult], episodes: tuple[int, ...]) -> list[tuple[object, ...]]:
    """One row per D: means over the run's MDPs (bounds included: an average bound the average success obeys if
    every MDP's does), and the share of MDPs where each bound is violated."""
    stack = {name: np.stack([getattr(r, name) for r in results]) for name in MDPResult._fields[:7]}
    mean = {name: values.mean(axis=0) for name, values in stack.items()}
    shares = (_violated(stack["exact_all"], stack["stated"]).mean(axis=0),
              _violated(stack["exact"], stack["stated_reachable"]).mean(axis=0),
              _violated(stack["exact"], stack["corrected"]).mean(axis=0))
    return [
        (d, *(float(mean[n][i]) for n in ("exact", "empirical", "exact_all", "empirical_all", "stated",
                                           "stated_reachable", "corrected")), *(float(s[i]) for s in shares))
        for i, d in enumerate(episodes)
    ]


def run_study(ctx: StudyContext, hp: TabularLemmaHyperparameters) -> dict[str, float]:
    if ctx.task not in TASKS:
        raise ValueError(f"{ctx.task!r} is not a tabular-lemma task ({', '.join(TASKS)})")
    task_index = TASKS.index(ctx.task)
    results = []
    for m in range(hp.mdps):
        # One stream per (seed, task, MDP) for the MDP and one for its learning trials: adding trials never
        # changes the MDPs.
        mdp = make_mdp(ctx.task, np.random.default_rng(derive_seed(ctx.seed, "tabular-mdp", task_index, m)), hp)
        results.append(study_mdp(mdp, hp, np.random.default_rng(derive_seed(ctx.seed, "tabular-trials", task_index, m))))
    ctx.write_table(TABLE, table_rows(results, hp.episodes))
    scalars = summarize(results, hp.trials)
    ctx.log.info("%s: %d MDPs x %d D values, %d trials each: stated-bound violations %.3f, corrected %.3f, "
                 "max |empirical - exact| %.3g", ctx.task, hp.mdps, len(hp.episodes), hp.trials,
                 scalars["stated_bound_violation_rate"], scalars["corrected_bound_violation_rate"],
                 scalars["max_empirical_error"])
    broken = sorted(name for name, value in scalars.items() if not math.isfinite(value))
    if broken:
        raise FloatingPointError(f"{ctx.task} seed {ctx.seed}: non-finite {', '.join(broken)}")
    return scalars
