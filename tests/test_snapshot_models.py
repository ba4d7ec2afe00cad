"""Models fit on a SAC run's snapshots (claim kind model_fit_on_runs): schema, data flow, the soft value, bytes."""

from __future__ import annotations

import copy
import hashlib
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
import torch

from harness.algorithms.sac import SACAgent
from harness.spec.claims import ClaimError, load_claim
from harness.experiments.snapshot_models import SoftValue, snapshot_paths
from harness.spec.hyperparameters import SACHyperparameters
from harness.spec.run_files import read_run
from harness.run.context import REPLAY_FILE
from harness.run.runner import RunError, run_one
from harness.spec.runs import RunSpec, config_hash, resolved_config, run_dir
from harness.pipeline.workflow import Pipeline
from tests.conftest import TINY_CLAIM, write_claim

FIT = {"max_epochs": 2, "eval_samples": 5, "hidden_sizes": [16, 16]}
SNAPSHOT_CLAIM: dict[str, Any] = {
    **copy.deepcopy(TINY_CLAIM),
    "id": "snap",
    "title": "Models on SAC snapshots",
    "experiment": {
        "kind": "model_fit_on_runs",
        "tasks": ["InvertedPendulum-v5"],
        "data_condition": "sac",
        "conditions": {
            "sac": {"algorithm": "sac", "hyperparameters": {"start_steps": 100, "update_after": 100,
                                                           "batch_size": 32, "hidden_sizes": [32, 32]}},
            "mle": {"algorithm": "vaml_snapshot_fit", "hyperparameters": {"mle_coefficient": 1.0, **FIT}},
            "vaml": {"algorithm": "vaml_snapshot_fit", "hyperparameters": {"mle_coefficient": 0.0, **FIT}},
        },
    },
    "metric": {"name": "value_aware_error_last"},
    "budgets": {
        name: {"seeds": 2, "steps": 400, "eval_every": 200, "eval_episodes": 1, "snapshot_every": 200}
        for name in ("smoke", "reduced", "paper")
    },
    "verdict": {
        "supported_if": "mean_t.value_aware_error_last.vaml.invertedpendulum-v5.ci_high < "
                        "mean_t.value_aware_error_last.mle.invertedpendulum-v5.ci_low",
        "contradicted_if": "mean_t.value_aware_error_last.vaml.invertedpendulum-v5.ci_low > "
                           "mean_t.value_aware_error_last.mle.invertedpendulum-v5.ci_high",
        "rationale": "test",
    },
}


def _claim(tmp_path: Path, data: dict[str, Any] | None = None):  # type: ignore[no-untyped-def]
    return load_claim(write_claim(tmp_path / "claims", data or copy.deepcopy(SNAPSHOT_CLAIM)))


def _spec(condition: str, seed: int = 0) -> RunSpec:
    return RunSpec("snap", condition, "InvertedPendulum-v5", seed, "smoke")


@pytest.mark.parametrize("edit, field", [
    (lambda d: d["experiment"].pop("data_condition"), "experiment.data_condition"),
    (lambda d: d["experiment"].update(data_condition="mle"), "experiment.conditions.mle.algorithm"),
    (lambda d: d["budgets"]["paper"].pop("snapshot_every"), "budgets.paper.snapshot_every"),
    (lambda d: d["experiment"]["conditions"]["sac"]["hyperparameters"].update(buffer_size=300),
     "experiment.conditions.sac.hyperparameters.buffer_size"),
    (lambda d: d["budgets"]["smoke"].update(conditions=["mle", "vaml"]), "budgets.smoke.conditions"),
    (lambda d: d["verdict"].update(supported_if="final_return.sac.invertedpendulum-v5.point > 0"),
     "verdict.supported_if"),
])
def test_malformed_snapshot_claims_name_the_field(tmp_path: Path, edit, field: str) -> None:  # type: ignore[no-untyped-def]
    data = copy.deepcopy(SNAPSHOT_CLAIM)
    edit(data)
    with pytest.raises(ClaimError, match=field.replace(".", r"\.")):
        _claim(tmp_path, data)


def test_an_rl_claims_data_condition_is_a_fresh_lsp(tmp_path: Path, claim_data: dict[str, Any]) -> None:
    # rl claims may pretrain what others build on (tests/test_lsp_claims.py), but only latent space policies.
    claim_data["experiment"]["data_condition"] = "sac"
    with pytest.raises(ClaimError, match=r"experiment\.conditions\.sac: an rl claim's data condition"):
        _claim(tmp_path, claim_data)


def test_a_fit_run_depends_on_its_data_run(tmp_path: Path) -> None:
    claim = _claim(tmp_path)
    pipeline = Pipeline({"budget": "smoke"}, claims_dir=tmp_path / "claims", results="results")
    wildcards = SimpleNamespace(claim="snap", condition="mle", task="invertedpendulum-v5", seed="1", budget="smoke")
    assert pipeline.data_run_inputs(wildcards) == ["results/smoke/runs/snap/sac/invertedpendulum-v5/seed1"]
    assert pipeline.data_run_inputs(SimpleNamespace(**{**vars(wildcards), "condition": "sac"})) == []
    # A changed data run changes every fit's configuration (Snakemake reruns them).
    data = copy.deepcopy(SNAPSHOT_CLAIM)
    data["experiment"]["conditions"]["sac"]["hyperparameters"]["batch_size"] = 64
    other = _claim(tmp_path / "other", data)
    fit = _spec("mle")
    assert config_hash(resolved_config(claim, fit)) != config_hash(resolved_config(other, fit))
    assert claim.compared_conditions("smoke") == ["mle", "vaml"]


def test_soft_value_is_min_q_minus_alpha_log_pi_and_differentiable_in_the_state() -> None:
    torch.manual_seed(0)
    agent = SACAgent(4, 1, SACHyperparameters(hidden_sizes=(16, 16), alpha=0.3), torch.device("cpu"))
    states = torch.randn(5, 4, requires_grad=True)
    torch.manual_seed(1)
    value = SoftValue(agent, actions=1)(states)
    torch.manual_seed(1)
    action, log_prob = agent.actor.sample(states)
    expected = torch.amin(agent.critic_target(states, action), dim=0) - 0.3 * log_prob
    assert torch.allclose(value, expected, atol=1e-6)
    value.sum().backward()
    assert states.grad is not None and states.grad.abs().sum() > 0
    # More action samples average them: shape kept, any leading dimensions allowed.
    assert SoftValue(agent, actions=7)(torch.randn(3, 2, 4)).shape == (3, 2)


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_snapshots_and_fits_are_complete_and_reproducible(tmp_path: Path) -> None:
    claim = _claim(tmp_path)
    digests = []
    for results in (tmp_path / "a", tmp_path / "b"):
        data = run_one(claim, _spec("sac"), results, show_progress=False)
        fit = run_one(claim, _spec("vaml"), results, show_progress=False)
        digests.append([_sha(p) for p in (*snapshot_paths(data), data / REPLAY_FILE, fit / "snapshot_fit.csv",
                                          fit / "summary.json")])
    assert digests[0] == digests[1]
    data, fit = run_dir(tmp_path / "a", _spec("sac")), run_dir(tmp_path / "a", _spec("vaml"))
    assert [p.name for p in snapshot_paths(data)] == ["snapshot-step000000200.pt", "snapshot-step000000400.pt"]
    replay = torch.load(data / REPLAY_FILE, weights_only=True)
    assert replay["size"] == 400
    rows = (fit / "snapshot_fit.csv").read_text().splitlines()
    assert rows[0] == "step,value_aware_error,nll,mean_std,epochs,converged" and [r.split(",")[0] for r in rows[1:]] == ["200", "400"]
    record = read_run(fit)  # sealed: snapshots and tables are checksummed like every run file
    assert set(record.summary.scalars) >= {"value_aware_error_first", "value_aware_error_last", "log_error_growth"}
    assert read_run(data).summary.metric.name == "final_return"


def test_a_fit_without_its_data_run_or_with_a_stale_one_is_refused(tmp_path: Path) -> None:
    claim = _claim(tmp_path)
    with pytest.raises(RunError, match=r"seed0.*missing"):
        run_one(claim, _spec("mle"), tmp_path / "r", show_progress=False)
    data = copy.deepcopy(SNAPSHOT_CLAIM)
    data["experiment"]["conditions"]["sac"]["hyperparameters"]["batch_size"] = 64
    run_one(_claim(tmp_path / "old", data), _spec("sac"), tmp_path / "r", show_progress=False)
    with pytest.raises(RunError, match="rerun it first"):
        run_one(claim, _spec("mle"), tmp_path / "r", show_progress=False)
