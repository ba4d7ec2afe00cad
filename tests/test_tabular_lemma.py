"""The tabular-lemma study (LSP report Sec. 3.5): Monte-Carlo Q-learning recovers pi* where the hand computation
says, the exact success probability matches enumeration and simulation, Eq. 13's p behaves as stated, the corrected
bound holds, runs are reproducible, and the claim's pre-registered rules decide as written."""

from __future__ import annotations

import itertools
import logging
from pathlib import Path

import numpy as np
import pytest

from harness.spec.claims import load_claim
from harness.experiments.tabular_lemma import (
    TABLE, UNDETERMINED, TabularMDP, exact_success, make_mdp, make_random_mdp, make_time_indexed_mdp,
    monte_carlo_q_learning, optimal_policy, path_from, pessimistic_init, reachable_states, run_study, study_mdp,
    union_bound, visit_statistics,
)
from harness.spec.hyperparameters import TabularLemmaHyperparameters
from harness.report.figures import KIND_FIGURES, draw_claim_figures
from harness.spec.run_files import dumps_json
from harness.run.context import StudyContext
from harness.statistics.intervals import Interval
from harness.spec.tasks import TABULAR_LEMMA_SCALARS, TABULAR_LEMMA_TABLES, task_info
from harness.analysis.verdict import decide, evaluate_controls
from tests.conftest import REPO
from tests.stats_files import minimal_stats

# A 3-state chain, gamma = 0.9. By hand: at s1 both actions go to s2, so pi*(s1) = 1 (0.9 > -0.2); at s2 staying
# pays 1 forever (V = 10) against 0.1 + 0.9 V(s0) = 8.569; at s0 moving on gives 0.5 + 0.9 V(s1) = 9.41.
CHAIN = TabularMDP(
    next_state=np.array([[1, 0], [2, 2], [2, 0]]),
    reward=np.array([[0.5, -1.0], [-0.2, 0.9], [1.0, 0.1]]),
    rho0=np.array([1.0, 0.0, 0.0]),
)
CHAIN_PI_STAR = np.array([0, 1, 0])


def test_value_iteration_finds_the_hand_computed_optimal_policy() -> None:
    assert optimal_policy(CHAIN, 0.9).tolist() == CHAIN_PI_STAR.tolist()


def test_one_episode_of_pi_star_with_pessimistic_init_recovers_pi_star_on_every_visited_state() -> None:
    init = pessimistic_init(horizon=3, reward_bound=1.0)
    assert init < -3 * 1.0  # strictly below the lemma's -T R
    rng = np.random.default_rng(0)
    (greedy,) = monte_carlo_q_learning(CHAIN, CHAIN_PI_STAR, 3, 0.9, init, np.array([1]), rng)
    assert greedy.tolist() == CHAIN_PI_STAR.tolist()  # the path 0 -> 1 -> 2 acts at all three states
    # With T = 2, s2 is reached only as s_T, where no action is taken: nothing is derived there.
    (greedy,) = monte_carlo_q_learning(CHAIN, CHAIN_PI_STAR, 2, 0.9, pessimistic_init(2, 1.0), np.array([1]), rng)
    assert greedy.tolist() == [0, 1, UNDETERMINED]
    assert reachable_states(CHAIN, CHAIN_PI_STAR, 2).tolist() == [0, 1]


def test_the_derived_action_wins_even_when_its_return_is_the_worst_possible() -> None:
    # Every reward -1 = -R: the visited pair's return (about -T R) still beats the unvisited one's init.
    mdp = CHAIN._replace(reward=-np.ones((3, 2)))
    behaviour = np.array([1, 0, 1])
    (greedy,) = monte_carlo_q_learning(mdp, behaviour, 3, 1.0, pessimistic_init(3, 1.0), np.array([1]),
                                       np.random.default_rng(0))
    assert greedy.tolist() == [1, UNDETERMINED, UNDETERMINED]  # 0 -(a1)-> 0 -(a1)-> 0: only s0 is visited


def _brute_force_success(mdp: TabularMDP, policy: np.ndarray, horizon: int, episodes: int) -> float:
    """Sum over every sequence of D start states of its probability x [its paths cover the reachable set]."""
    starts = np.flatnonzero(mdp.rho0)
    reachable = set(reachable_states(mdp, policy, horizon).tolist())
    paths = {s: set(path_from(mdp, policy, s, horizon).tolist()) for s in starts}
    total = 0.0
    for sequence in itertools.product(starts, repeat=episodes):
        if set().union(*(paths[s] for s in sequence)) == reachable:
            total += float(np.prod(mdp.rho0[list(sequence)]))
    return total


@pytest.mark.parametrize("seed", range(5))
def test_exact_success_equals_brute_force_enumeration(seed: int) -> None:
    rng = np.random.default_rng(seed)
    mdp = make_random_mdp(rng, n_states=6, n_actions=2, n_start=3, reward_bound=1.0)
    policy = optimal_policy(mdp, 0.9)
    episodes = np.array([1, 2, 3, 4, 5])
    expected = [_brute_force_success(mdp, policy, 5, d) for d in episodes]
    assert exact_success(mdp, policy, 5, episodes) == pytest.approx(expected, abs=1e-12)


def test_the_implemented_algorithm_succeeds_as_often_as_the_exact_probability_says() -> None:
    hp = TabularLemmaHyperparameters(trials=3000, episodes=(1, 2, 4, 8))
    mdp = make_mdp("tabular-random-mdp", np.random.default_rng(2), hp)  # exact: 0.26, 0.45, 0.70, 0.91
    result = study_mdp(mdp, hp, np.random.default_rng(8))
    assert np.any((result.exact > 0.05) & (result.exact < 0.95))  # cases where the check can fail
    # 4.5 binomial standard errors per D: about 3e-5 for each of the 4 values to fail by chance.
    sd = np.sqrt(result.exact * (1 - result.exact) / hp.trials)
    assert np.all(np.abs(result.empirical - result.exact) <= 4.5 * sd + 1 / hp.trials)


@pytest.mark.parametrize("task", ["tabular-random-mdp", "tabular-time-indexed"])
def test_the_corrected_bound_is_never_violated_on_random_mdps(task: str) -> None:
    hp = TabularLemmaHyperparameters()
    episodes = np.array(hp.episodes)
    for m in range(40):
        mdp = make_mdp(task, np.random.default_rng(m), hp)
        policy = optimal_policy(mdp, hp.gamma)
        _, q = visit_statistics(mdp, policy, hp.horizon)
        reachable = reachable_states(mdp, policy, hp.horizon)
        exact = exact_success(mdp, policy, hp.horizon, episodes)
        assert np.all(exact >= union_bound(q, reachable, episodes) - 1e-9)
        assert np.all((exact >= -1e-12) & (exact <= 1 + 1e-12))


def test_eq_13_counts_visits_on_a_cycle_and_is_the_visit_probability_without_revisits() -> None:
    cycle = TabularMDP(next_state=np.array([[1, 1], [0, 0]]), reward=np.array([[1.0, 0.0], [1.0, 0.0]]),
                       rho0=np.array([1.0, 0.0]))
    policy = optimal_policy(cycle, 0.9)
    p, q = visit_statistics(cycle, policy, horizon=4)  # 0 1 0 1
    assert p.tolist() == [2.0, 2.0] and q.tolist() == [1.0, 1.0]
    # The stated bound at D = 1 is 1 - 2 (1 - 2) = 3, above any probability; at D = 2 it is -1.
    assert union_bound(p, np.arange(2), np.array([1, 2])).tolist() == [3.0, -1.0]
    assert exact_success(cycle, policy, 4, np.array([1, 2])).tolist() == pytest.approx([1.0, 1.0])
    layered = make_time_indexed_mdp(np.random.default_rng(0), horizon=5, width=3, n_actions=2, n_start=2,
                                    reward_bound=1.0)
    p, q = visit_statistics(layered, optimal_policy(layered, 0.95), horizon=5)
    assert np.allclose(p, q) and p.max() <= 1.0 and p.sum() == pytest.approx(5.0)  # one state per time step


def _run(tmp_path: Path, task: str = "tabular-random-mdp", seed: int = 0) -> dict[str, float]:
    ctx = StudyContext(seed, task, tmp_path, logging.getLogger("test"))
    tmp_path.mkdir(parents=True, exist_ok=True)
    return run_study(ctx, TabularLemmaHyperparameters(mdps=4, trials=40))


def test_a_run_reports_every_scalar_and_its_table(tmp_path: Path) -> None:
    scalars = _run(tmp_path)
    assert set(scalars) == set(TABULAR_LEMMA_SCALARS)
    assert scalars["corrected_bound_violation_rate"] == 0.0
    assert scalars["visit_count_above_one_share"] > 0  # random maps make cycles
    header = (tmp_path / TABLE.file_name).read_text().splitlines()[0].split(",")
    assert header == ["episodes", *TABULAR_LEMMA_TABLES[0].values]
    assert all(task_info(t).kind == "tabular" for t in ("tabular-random-mdp", "tabular-time-indexed"))


def test_same_seed_same_bytes_other_seed_other_numbers(tmp_path: Path) -> None:
    first, second = _run(tmp_path / "a"), _run(tmp_path / "b")
    assert dumps_json(first) == dumps_json(second)
    assert (tmp_path / "a" / TABLE.file_name).read_bytes() == (tmp_path / "b" / TABLE.file_name).read_bytes()
    assert _run(tmp_path / "c", seed=1)["exact_success"] != first["exact_success"]


def test_unknown_task_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="not a tabular-lemma task"):
        _run(tmp_path, task="entropy-gaussian")


# -- the claim's pre-registered rules on hand-made statistics ---------------------------------------------

_TASKS = ("tabular-random-mdp", "tabular-time-indexed")


def _statistics(violations: tuple[float, float], ci_high: tuple[float, float], mismatch: float) -> dict[str, float]:
    stats = {}
    for task, point, high in zip(_TASKS, violations, ci_high):
        stats |= {f"stated_bound_violation_rate.mc-q-learning.{task}.point": point,
                  f"stated_bound_violation_rate.mc-q-learning.{task}.ci_low": 0.0,
                  f"stated_bound_violation_rate.mc-q-learning.{task}.ci_high": high}
        stats |= {f"empirical_mismatch_rate.mc-q-learning.{task}.{field}": mismatch
                  for field in ("point", "ci_low", "ci_high")}
    return stats


@pytest.mark.parametrize("violations,ci_high,mismatch,expected", [
    ((0.2, 0.0), (0.3, 0.0), 0.0, "contradicted"),  # one task violates the stated bound
    ((0.0, 0.0), (0.0, 0.0), 0.0, "supported"),  # no seed finds a violation on either task
    ((0.2, 0.0), (0.3, 0.0), 0.05, "not judged"),  # the implementation disagrees with the exact formula
])
def test_the_claims_rules_and_control_decide_as_written(violations, ci_high, mismatch, expected) -> None:
    claim = load_claim(REPO / "claims" / "lsp-tabular-lemma.yaml")
    statistics = _statistics(violations, ci_high, mismatch)
    controls = evaluate_controls({name: (c.kind, c.rule) for name, c in claim.controls.items()}, statistics)
    verdict = decide(claim.verdict.supported_if, claim.verdict.contradicted_if, statistics, "reduced",
                     controls=controls)
    assert verdict.outcome == expected
    assert verdict.failed_controls == (("exact-formula-describes-the-algorithm",) if mismatch else ())


def test_the_tabular_figure_is_drawn_from_stats_alone(tmp_path: Path) -> None:
    interval = lambda p: Interval(p, p - 0.02, p + 0.02)  # noqa: E731
    rows = [{"episodes": str(d), **{v: interval(1 - 0.5 ** d) for v in TABULAR_LEMMA_TABLES[0].values}}
            for d in (1, 2, 3, 4)]
    for row, stated in zip(rows, (3.0, -1.0, 5.0, -7.0)):  # a stated bound alternating outside [0, 1]
        row["stated_bound"] = interval(stated)
    stats = minimal_stats(kind="tabular", metric="stated_bound_violation_rate",
                          conditions={"mc-q-learning": {"label": "MC", "algorithm": "mc_q_learning",
                                                        "runs_per_task": 3}},
                          tables={TABLE.name: {t: {"mc-q-learning": rows} for t in _TASKS}})
    figures = draw_claim_figures(stats, tmp_path)
    assert [f.name for f in figures] == ["tabular_bounds"] and len(KIND_FIGURES["tabular"].figures) == 1
    assert "outside [0, 1]" in figures[0].caption
    assert (tmp_path / "tabular_bounds.png").stat().st_size > 1000
