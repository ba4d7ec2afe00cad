"""Training diagnostics: the interval means, what SAC reports against its own loss, and a run's diagnostics.csv."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import torch

from harness.algorithms.sac import SACAgent
from harness.spec.claims import load_claim
from harness.algorithms.update_diagnostics import TrainingDiagnostics
from harness.run.diagnostics import DIAGNOSTICS_FILE, diverged, read_diagnostics
from harness.spec.hyperparameters import SACHyperparameters
from harness.spec.run_files import read_run
from harness.run.runner import run_one
from harness.spec.runs import RunSpec, expand_runs, run_dir
from tests.test_sac_math import _random_buffer


def test_an_interval_row_holds_the_means_since_the_last_evaluation_and_survives_a_checkpoint() -> None:
    diagnostics = TrainingDiagnostics()
    for loss in (1.0, 2.0, 6.0):
        diagnostics.add({"critic_loss": torch.tensor(loss), "alpha": torch.tensor(0.5)})
    restored = TrainingDiagnostics()
    restored.load_state_dict(diagnostics.state_dict())
    for d in (diagnostics, restored):
        d.close_interval(300)
        d.close_interval(600)  # no update in between: counted as none, values empty
    assert diagnostics.rows == restored.rows == [(300, 3, 3.0, None, 0.5, None, None), (600, 0, None, None, None,
                                                                                            None, None)]
    restored.load_state_dict(None)  # a checkpoint from before diagnostics existed changes nothing
    assert len(restored.rows) == 2


def test_divergence_is_a_non_finite_or_huge_value() -> None:
    row = {"step": 300.0, "updates": 10.0, "critic_loss": 1.0, "actor_loss": None, "alpha": 0.2, "entropy": -1.0,
           "mean_q": 5.0}
    assert diverged([row]) is None
    assert diverged([row, {**row, "step": 600.0, "mean_q": math.nan}]) == "mean_q is nan at step 600"
    assert "critic_loss" in diverged([{**row, "critic_loss": 3e9}])


def test_sac_reports_the_loss_it_optimizes_the_q_it_fits_and_its_policy_entropy() -> None:
    log_std = -3.0  # a narrow state-independent policy: tanh is nearly the identity, the entropy nearly Gaussian
    hp = SACHyperparameters(batch_size=64, hidden_sizes=(16, 16), learning_rate=1e-3)
    agent = SACAgent(3, 2, hp, torch.device("cpu"))
    with torch.no_grad():
        agent.actor.head.weight.zero_()
        agent.actor.head.bias[:2] = 0.0
        agent.actor.head.bias[2:] = log_std
    batch = _random_buffer(3, 2, 200, reward=1.0).sample(64, np.random.default_rng(1))
    alpha = agent.alpha().detach().clone()
    torch.manual_seed(7)
    with torch.no_grad():
        target = agent.critic_target_values(batch, alpha)
        q = agent.critic(batch.obs, batch.act)
    torch.manual_seed(7)  # the update draws the same next actions
    values = agent.update(batch)
    assert values["critic_loss"].item() == pytest.approx(0.5 * (q - target).pow(2).mean(dim=1).sum().item(), rel=1e-6)
    assert values["mean_q"].item() == pytest.approx(q.mean().item(), rel=1e-6)
    assert values["alpha"].item() == pytest.approx(alpha.item())
    gaussian_entropy = 2 * (0.5 * math.log(2 * math.pi * math.e) + log_std)  # -3.16 nats; tanh takes ~2 sigma^2
    assert values["entropy"].item() == pytest.approx(gaussian_entropy, abs=0.6)  # 3 s.e. of a 64-sample mean
    assert all(v.dim() == 0 and not v.requires_grad for v in values.values())


@pytest.mark.parametrize("condition", ["sac", "sb3"])
def test_a_run_writes_one_diagnostics_row_per_evaluation_counting_its_updates(claims_dir: Path, tmp_path: Path,
                                                                              condition: str) -> None:
    claim = load_claim(claims_dir / "tiny.yaml")
    folder = run_one(claim, RunSpec("tiny", condition, "InvertedPendulum-v5", 0, "smoke"), tmp_path,
                     show_progress=False)
    rows, curve = read_diagnostics(folder / DIAGNOSTICS_FILE), read_run(folder).curve
    assert [row["step"] for row in rows] == [p.step for p in curve]
    hp = claim.hyperparameters_for(condition, "smoke")
    # The harness updates after storing step s; SB3 after the callback that evaluates at s, and only once
    # num_timesteps > learning_starts (stable_baselines3/common/off_policy_algorithm.py, learn()).
    def update_steps(first: int, last: int) -> list[int]:
        if condition == "sb3":
            return [s for s in range(first - 1, last) if s > hp.update_after and s % hp.update_every == 0]
        return [s for s in range(first, last + 1) if s >= hp.update_after and s % hp.update_every == 0]

    previous = 0
    for row in rows:
        assert row["updates"] == len(update_steps(previous + 1, int(row["step"]))) * hp.gradient_steps
        previous = int(row["step"])
    updated = [row for row in rows if row["updates"]]
    assert updated and diverged(rows) is None
    for row in updated:
        assert row["critic_loss"] >= 0 and row["alpha"] > 0
        assert (row["entropy"] is None) == (condition == "sb3")  # SB3 logs no entropy and no Q


def test_aggregation_pools_each_seeds_diagnostics_and_draws_them(claim_data: dict, tmp_path: Path) -> None:
    from harness.analysis.aggregate import aggregate_claim
    from harness.report.figures import read_figure_index
    from harness.spec.run_files import table_csv, write_checksums
    from harness.run.diagnostics import COLUMNS
    from harness.run.synthetic import write_synthetic_runs
    from tests.conftest import write_claim

    claim = load_claim(write_claim(tmp_path / "claims", claim_data))
    results = tmp_path / "results"
    write_synthetic_runs(claim, "smoke", results, lambda c, s: 10.0 * s)
    without = aggregate_claim(claim, "smoke", results)
    assert json.loads(without.read_text())["training_diagnostics"] is None  # runs from before diagnostics
    for spec in expand_runs(claim, "smoke"):
        folder = run_dir(results, spec)
        loss = float("inf") if (spec.condition, spec.seed) == ("sb3", 1) else 1.0 + spec.seed
        (folder / DIAGNOSTICS_FILE).write_text(table_csv(COLUMNS, [(300, 0, None, None, None, None, None),
                                                                   (600, 20, loss, -2.0, 0.1, 0.5, 3.0)]))
        write_checksums(folder)
    from tests.conftest import aggregate_and_draw

    stats = json.loads(aggregate_and_draw(claim, "smoke", results).read_text())
    pooled = stats["training_diagnostics"]
    sac = pooled["by_condition"]["sac"]["InvertedPendulum-v5"]
    assert sac["steps"] == [300, 600] and sac["seeds"] == [0, 1]
    assert sac["critic_loss"] == [[None, 1.0], [None, 2.0]]
    assert pooled["by_condition"]["sb3"]["InvertedPendulum-v5"]["critic_loss"][1] == [None, None]  # inf: not drawn
    assert pooled["diverged"] == ["sb3/InvertedPendulum-v5/seed1: critic_loss is inf at step 600"]
    figures = {f.name: f.caption for f in read_figure_index(without.parent / "figures")}
    assert "Diverged: sb3/InvertedPendulum-v5/seed1" in figures["training_diagnostics"]
