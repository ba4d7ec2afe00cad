"""rl claims whose arms build on a pretrained LSP (the data condition): schema, data flow, bytes, a learning check."""

from __future__ import annotations

from functools import partial
import copy
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest

from harness.spec.claims import ClaimError, load_claim
from harness.spec.run_files import read_run
from harness.run.context import FINAL_STATE_FILE
from harness.run.runner import RunError, run_one
from harness.spec.runs import RunSpec, config_hash, resolved_config
from harness.pipeline.workflow import Pipeline
from tests.conftest import TINY_CLAIM, write_claim

SMALL = {"embedding_sizes": [16], "hidden_sizes": [16, 16], "update_after": 100}
LSP_CLAIM: dict[str, Any] = {
    **copy.deepcopy(TINY_CLAIM),
    "id": "stack",
    "experiment": {
        "kind": "rl",
        "tasks": ["Hopper-v5"],
        "data_condition": "pretrain",
        "conditions": {
            "pretrain": {"algorithm": "lsp", "hyperparameters": {**SMALL, "start_steps": 100}},
            "one-level": {"algorithm": "lsp", "hyperparameters": {**SMALL, "initialize_from_pretrained": True}},
            "stacked": {"algorithm": "lsp_stacked", "hyperparameters": SMALL},
            "behaviour": {"algorithm": "lsp", "hyperparameters": {**SMALL, "behaviour_steps": 150}},
        },
    },
    "budgets": {
        **{name: {"seeds": 1, "data_steps": 300, "steps": 200, "eval_every": 100, "eval_episodes": 1}
           for name in ("smoke", "reduced")},
        "paper": {"seeds": 5, "data_steps": 300_000, "steps": 200_000, "eval_every": 10_000, "eval_episodes": 10},
    },
    "verdict": {**TINY_CLAIM["verdict"], "compare": {"x": "behaviour", "y": "stacked"}},
}


def _claim(tmp_path: Path, data: dict[str, Any] | None = None):  # type: ignore[no-untyped-def]
    return load_claim(write_claim(tmp_path / "claims", data or copy.deepcopy(LSP_CLAIM)))


def _spec(condition: str) -> RunSpec:
    return RunSpec("stack", condition, "Hopper-v5", 0, "smoke")


@pytest.mark.parametrize("edit, field", [
    (lambda d: d["experiment"].pop("data_condition"), "experiment.conditions.one-level.hyperparameters"),
    (lambda d: d["experiment"].update(data_condition="behaviour"), "experiment.conditions.behaviour"),
    (lambda d: d["experiment"].update(data_condition="stacked"), "experiment.conditions.stacked"),
    (lambda d: d["budgets"]["smoke"].update(conditions=["stacked"]), "budgets.smoke.conditions"),
    (lambda d: d["budgets"]["paper"].update(data_steps=0), "budgets.paper.data_steps"),
    (lambda d: d["budgets"]["paper"].update(data_steps={"Ant-v5": 10}), "budgets.paper.data_steps.Ant-v5"),
    (lambda d: d["budgets"]["paper"].update(data_steps=500), "budgets.paper.data_steps"),  # below eval_every
])
def test_malformed_pretraining_claims_name_the_field(tmp_path: Path, edit, field: str) -> None:  # type: ignore[no-untyped-def]
    data = copy.deepcopy(LSP_CLAIM)
    edit(data)
    with pytest.raises(ClaimError, match=rf"stack\.yaml: {field.replace('.', chr(92) + '.')}: "):
        _claim(tmp_path, data)


def test_data_steps_need_a_data_condition(tmp_path: Path, claim_data: dict[str, Any]) -> None:
    claim_data["budgets"]["smoke"]["data_steps"] = 100
    with pytest.raises(ClaimError, match=r"budgets\.smoke\.data_steps: only claims with a data condition"):
        load_claim(write_claim(tmp_path / "claims", claim_data))


def test_arms_depend_on_the_pretraining_run(tmp_path: Path) -> None:
    claim = _claim(tmp_path)
    pipeline = Pipeline({"budget": "smoke"}, claims_dir=tmp_path / "claims", results="results")
    wildcards = SimpleNamespace(claim="stack", condition="stacked", task="hopper-v5", seed="0", budget="smoke")
    for arm in ("stacked", "one-level", "behaviour"):
        assert pipeline.data_run_inputs(SimpleNamespace(**{**vars(wildcards), "condition": arm})) == [
            "results/smoke/runs/stack/pretrain/hopper-v5/seed0"]
    assert pipeline.data_run_inputs(SimpleNamespace(**{**vars(wildcards), "condition": "pretrain"})) == []
    pretrain = resolved_config(claim, _spec("pretrain"))
    assert pretrain["keep_final_state"] is True and pretrain["steps"] == 300
    assert resolved_config(claim, _spec("stacked"))["steps"] == 200
    assert claim.compared_conditions("smoke") == ["one-level", "stacked", "behaviour"]
    # A changed pretraining run changes every arm's configuration (Snakemake reruns them).
    data = copy.deepcopy(LSP_CLAIM)
    data["experiment"]["conditions"]["pretrain"]["hyperparameters"]["batch_size"] = 64
    other = _claim(tmp_path / "other", data)
    assert config_hash(resolved_config(claim, _spec("stacked"))) != config_hash(resolved_config(other, _spec("stacked")))
    # The continued arm holds the pretraining replay as well as its own steps.
    paper = Pipeline({"budget": "paper"}, claims_dir=tmp_path / "claims", results="results")
    at_paper = {**vars(wildcards), "budget": "paper"}
    assert paper.mem_mb(SimpleNamespace(**{**at_paper, "condition": "one-level"})) > paper.mem_mb(
        SimpleNamespace(**{**at_paper, "condition": "stacked"}))


def test_arms_refuse_a_missing_pretraining_run_then_build_on_it_reproducibly(tmp_path: Path) -> None:
    claim = _claim(tmp_path)
    with pytest.raises(RunError, match="pretrain/hopper-v5/seed0"):
        run_one(claim, _spec("stacked"), tmp_path / "a", show_progress=False)
    for results in ("a", "b"):
        pre = run_one(claim, _spec("pretrain"), tmp_path / results, show_progress=False)
        assert (pre / FINAL_STATE_FILE).is_file()
        arms = {arm: run_one(claim, _spec(arm), tmp_path / results, show_progress=False)
                for arm in ("one-level", "stacked", "behaviour")}
    for arm, path in {"pretrain": pre, **arms}.items():
        record = read_run(path)  # sealed, with the step count of the arms (not the pretraining's)
        assert record.curve[-1].step == (300 if arm == "pretrain" else 200)
        assert (path / FINAL_STATE_FILE).exists() == (arm == "pretrain")
        twin = tmp_path / "a" / path.relative_to(tmp_path / "b")
        assert (path / "curve.csv").read_bytes() == (twin / "curve.csv").read_bytes(), arm
        # The stochastic policy's final return beside the curve's best-of-100-by-Q one, as reproducible.
        stochastic = record.summary.scalars["final_return_stochastic"]
        assert stochastic == read_run(twin).summary.scalars["final_return_stochastic"], arm
        assert stochastic != record.summary.scalars["final_return"], arm  # another mode, another number


@pytest.mark.slow
def test_lsp_balances_the_inverted_pendulum_within_20k_steps(tmp_path: Path) -> None:
    # Why passing is not luck: a uniform-random policy scores 5.1 here (`harness random-score`), and each
    # evaluation is the mean of 5 episodes from different initial states (the best of 100 sampled actions by the
    # critics), each balancing for at least 950 of 1000 steps. Seed 0 scores 59-198 up to 12k steps and 1000 at
    # 13k; 20k leaves room for platform float differences. The coupling nets are 64 units wide: the code's
    # |A|-unit default is a single tanh unit for this 1-D action, too narrow for the policy's state dependence
    # (seed 0 stays below 100 in 15k steps with it); the claims run on 8-D Ant with the code's widths.
    from harness.algorithms.lsp import train
    from harness.spec.hyperparameters import LSPHyperparameters
    from harness.run.seeding import configure_torch, seed_everything
    from tests.contexts import StopAtTarget, TargetReached, make_context

    configure_torch(1)
    seed_everything(0)
    ctx = make_context(tmp_path, 20_000, context=partial(StopAtTarget, target=950.0),
                       eval_every=1000, eval_episodes=5)
    with pytest.raises(TargetReached) as reached:
        train(ctx, LSPHyperparameters(start_steps=1000, update_after=1000, coupling_hidden_sizes=(64,)))
    assert reached.value.mean_return >= 950.0 and reached.value.step <= 20_000
