"""Claim files: the repository's own validate; every kind of bad file gets one line naming file and field, exit 2."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from harness.spec.claims import ClaimError, claim_paths, load_claim
from harness.cli import main
from harness.report.schema_docs import REFERENCE_BEGIN, REFERENCE_END, claim_markdown_reference
from tests.conftest import REPO, write_claim


def test_every_claim_in_the_repository_validates() -> None:
    paths = claim_paths(REPO / "claims")
    assert paths, "the repository has no claims"
    for path in paths:
        claim = load_claim(path)
        assert claim.id == path.stem


def test_a_valid_claim_loads_with_resolved_defaults(claims_dir: Path) -> None:
    claim = load_claim(claims_dir / "tiny.yaml")
    hp = claim.hyperparameters_for("sac", "smoke")
    assert hp.batch_size == 64 and hp.hidden_sizes == (32, 32)
    assert hp.learning_rate == 3e-4 and hp.tau == 0.005 and hp.alpha == "auto"  # Haarnoja et al. defaults
    assert claim.tasks_for("smoke") == ["InvertedPendulum-v5"]


def test_yaml_1_2_exponent_numbers_are_floats(tmp_path: Path, claim_data: dict) -> None:
    path = write_claim(tmp_path, claim_data)
    path.write_text(path.read_text().replace("batch_size: 64", "batch_size: 64\n        learning_rate: 1e-3", 1))
    assert load_claim(path).hyperparameters_for("sac", "smoke").learning_rate == pytest.approx(1e-3)


def test_budget_overrides_are_validated_and_applied(tmp_path: Path, claim_data: dict) -> None:
    claim_data["budgets"]["smoke"]["overrides"] = {"sac": {"batch_size": 16}}
    claim = load_claim(write_claim(tmp_path, claim_data))
    assert claim.hyperparameters_for("sac", "smoke").batch_size == 16
    assert claim.hyperparameters_for("sac", "reduced").batch_size == 64


def _mutations():
    """(name, mutate(data) or raw text, expected 'field: message' fragment)."""

    def set_path(path, value):
        def mutate(data):
            node = data
            for key in path[:-1]:
                node = node[key]
            node[path[-1]] = value
            return data
        return mutate

    def delete(path):
        def mutate(data):
            node = data
            for key in path[:-1]:
                node = node[key]
            del node[path[-1]]
            return data
        return mutate

    return [
        ("seeds below one", set_path(["budgets", "smoke", "seeds"], 0), "budgets.smoke.seeds: must be ≥ 1"),
        ("wrong type", set_path(["budgets", "smoke", "seeds"], "five"), "budgets.smoke.seeds: must be an integer"),
        ("bool is not int", set_path(["budgets", "smoke", "eval_episodes"], True),
         "budgets.smoke.eval_episodes: must be an integer"),
        ("missing field", delete(["title"]), "title: required field missing"),
        ("missing nested field", delete(["budgets", "paper", "eval_every"]),
         "budgets.paper.eval_every: required field missing"),
        ("unknown key", set_path(["budgets", "smoke", "sedes"], 3), "budgets.smoke.sedes: unknown key (did you mean 'seeds'?)"),
        ("unknown hyperparameter", set_path(["experiment", "conditions", "sac", "hyperparameters", "batch_sise"], 3),
         "experiment.conditions.sac.hyperparameters.batch_sise: unknown key (did you mean 'batch_size'?)"),
        ("bad hyperparameter value", set_path(["experiment", "conditions", "sac", "hyperparameters", "gamma"], 1.5),
         "experiment.conditions.sac.hyperparameters.gamma: must be ≤ 1"),
        ("NaN", set_path(["experiment", "conditions", "sac", "hyperparameters", "tau"], float("nan")),
         "experiment.conditions.sac.hyperparameters.tau: must be a finite number"),
        ("unknown algorithm", set_path(["experiment", "conditions", "sac", "algorithm"], "ppo"),
         "experiment.conditions.sac: unknown algorithm 'ppo'"),
        ("unknown task", set_path(["experiment", "tasks"], ["InvertedPendulum-v5", "Pong-v9"]),
         "experiment.tasks[1]: unknown task 'Pong-v9': neither the harness's nor registered with gymnasium"),
        ("task with discrete actions", set_path(["experiment", "tasks"], ["InvertedPendulum-v5", "CartPole-v1"]),
         "experiment.tasks[1]: task 'CartPole-v1' has action space Discrete(2); the harness's algorithms need a "
         "1-D Box"),
        ("budget task not in experiment", set_path(["budgets", "smoke", "tasks"], ["Hopper-v5"]),
         "budgets.smoke.tasks[0]: 'Hopper-v5' is not one of experiment.tasks"),
        ("condition name with capitals", lambda d: {**d, "experiment": {**d["experiment"], "conditions": {
            "SAC": d["experiment"]["conditions"]["sac"], "sb3": d["experiment"]["conditions"]["sb3"]}},
            "verdict": {**d["verdict"], "compare": {"x": "SAC", "y": "sb3"}}},
         "experiment.conditions.SAC: condition names must match"),
        ("rule with unknown statistic", set_path(["verdict", "supported_if"], "iqm.ppo.point > 0.5"),
         "verdict.supported_if: unknown statistic 'iqm.ppo.point'"),
        ("rule that does not parse", set_path(["verdict", "contradicted_if"], "iqm.sac.point >"),
         "verdict.contradicted_if: rule ends too early"),
        ("compare names an unknown condition", set_path(["verdict", "compare", "y"], "td3"),
         "verdict.compare.y: 'td3' is not a condition"),
        ("sb3 cannot split start and update", set_path(
            ["experiment", "conditions", "sb3", "hyperparameters", "update_after"], 500),
         "experiment.conditions.sb3.hyperparameters.update_after: must equal start_steps (200)"),
        ("bad override", set_path(["budgets", "smoke", "overrides"], {"sac": {"batch_size": -1}}),
         "budgets.smoke.overrides.sac.batch_size: must be ≥ 1"),
        ("id differs from file name", set_path(["id"], "other"), "id: 'other' must equal the file name 'tiny'"),
        ("path traversal id", set_path(["id"], "../escape"), "id: must match [a-z0-9][a-z0-9._-]*"),
        ("eval after the end", set_path(["budgets", "smoke", "eval_every"], 10_000),
         "budgets.smoke.eval_every: is larger than the steps"),
        ("paper value of a task not claimed", set_path(["paper_result", "values"], [
            {"task": "Hopper-v5", "value": 3370.0, "where": "Fig. 1"}]),
         "paper_result.values[0].task: 'Hopper-v5' is not one of experiment.tasks"),
        ("paper value of an unknown condition", set_path(["paper_result", "values"], [
            {"task": "InvertedPendulum-v5", "condition": "td3", "value": 1000.0, "where": "Fig. 1"}]),
         "paper_result.values[0].condition: 'td3' is not one of experiment.conditions"),
        ("paper value without its source", set_path(["paper_result", "values"], [
            {"task": "InvertedPendulum-v5", "value": 1000.0}]),
         "paper_result.values[0].where: required field missing"),
        ("analysis reads a replay the algorithm does not keep", set_path(["experiment", "tasks"], ["MultiGoal-v0"]),
         "experiment.conditions.sb3.algorithm: 'sb3_sac' keeps no replay buffer, which MultiGoal-v0's analysis "
         "goal_coverage reads"),
    ]


@pytest.mark.parametrize("name,mutate,expected", _mutations(), ids=[m[0] for m in _mutations()])
def test_bad_claim_gives_one_line_naming_file_and_field(tmp_path: Path, claim_data: dict, capsys, name, mutate,
                                                        expected) -> None:
    path = write_claim(tmp_path, mutate(claim_data), name="tiny")
    assert main(["validate", str(path)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"{path}: {expected}"), lines[0]


@pytest.mark.parametrize("text,expected", [
    ("", "the file is empty"),
    ("id: [unclosed", "not valid YAML"),
    ("- a\n- list\n", "the file must be a YAML mapping of fields, found a list"),
    ("a: &x [1]\nb: *x\n", "YAML aliases are not allowed"),
    ("id: tiny\nid: tiny\n", "duplicate key 'id'"),
    ("a: 1\n---\nb: 2\n", "not valid YAML"),
])
def test_unusable_files_give_one_line(tmp_path: Path, capsys, text: str, expected: str) -> None:
    path = tmp_path / "tiny.yaml"
    path.write_text(text)
    assert main(["validate", str(path)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{path}: ") and expected in lines[0], lines


def test_binary_file_is_refused(tmp_path: Path, capsys) -> None:
    path = tmp_path / "tiny.yaml"
    path.write_bytes(b"\xff\xfe\x00junk")
    assert main(["validate", str(path)]) == 2
    assert capsys.readouterr().err.strip() == f"{path}: not UTF-8 text"


def test_validate_is_a_real_exit_code_and_runs_nothing(tmp_path: Path, claim_data: dict) -> None:
    claim_data["budgets"]["smoke"]["seeds"] = 0
    path = write_claim(tmp_path / "claims", claim_data)
    done = subprocess.run([sys.executable, "-m", "harness", "validate", str(path)], capture_output=True, text=True,
                          cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.strip() == f"{path}: budgets.smoke.seeds: must be ≥ 1"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["claims"]  # nothing written


def test_validate_refuses_a_design_that_cannot_decide_unless_it_is_declared_descriptive(
        tmp_path: Path, claim_data: dict, capsys) -> None:
    # The tiny claim's rules read P(improvement): 2 reduced seeds on one task cannot fire at 95%, and at the
    # paper's 5 no ranking excludes 0.3 from above.
    for budget in ("reduced", "paper"):
        del claim_data["budgets"][budget]["descriptive"]
    path = write_claim(tmp_path / "claims", claim_data)
    assert main(["validate", str(path)]) == 2
    errors = capsys.readouterr().err.splitlines()
    assert errors[0].startswith(f"{path}: budgets.reduced: supported_if fires wrongly ")
    assert errors[1].startswith(f"{path}: budgets.reduced: contradicted_if cannot fire at 2 seeds per arm")
    assert "7 seeds per arm would" in errors[1]
    assert "(no committed run of their conditions and tasks to measure their cost)" in errors[1]
    assert errors[2].startswith(f"{path}: budgets.paper: contradicted_if cannot fire at 5 seeds per arm")
    assert all(line.endswith(("descriptive: true",)) for line in errors) and len(errors) == 3
    # Declared descriptive, the same design is valid, and each rule that cannot decide is named at plan time.
    for budget in ("reduced", "paper"):
        claim_data["budgets"][budget]["descriptive"] = True
    write_claim(tmp_path / "claims", claim_data)
    assert main(["validate", str(path)]) == 0
    notes = capsys.readouterr().out.splitlines()
    assert notes[1].startswith(f"{path}: budgets.reduced (descriptive): supported_if fires wrongly")
    assert len(notes) == 4

def test_run_refuses_a_bad_claim_before_training(tmp_path: Path, claim_data: dict, capsys) -> None:
    claim_data["experiment"]["conditions"]["sac"]["algorithm"] = "ppo"
    folder = tmp_path / "claims"
    write_claim(folder, claim_data)
    code = main(["run", "--claims", str(folder), "--results", str(tmp_path / "results"), "--claim", "tiny",
                 "--condition", "sac", "--task", "invertedpendulum-v5", "--seed", "0", "--budget", "smoke"])
    assert code == 2
    assert "unknown algorithm 'ppo'" in capsys.readouterr().err
    assert not (tmp_path / "results").exists()


def test_schema_is_json_and_the_readme_reference_is_current(capsys) -> None:
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["title"] == "Claim" and "budgets" in schema["properties"]
    readme = (REPO / "claims" / "README.md").read_text(encoding="utf-8")
    start, end = readme.index(REFERENCE_BEGIN), readme.index(REFERENCE_END) + len(REFERENCE_END)
    assert readme[start:end] + "\n" == claim_markdown_reference(), (
        "claims/README.md is stale: regenerate it with `harness schema --readme claims/README.md`"
    )


def test_claim_error_lists_every_problem(tmp_path: Path, claim_data: dict) -> None:
    claim_data["budgets"]["smoke"]["seeds"] = 0
    claim_data["budgets"]["reduced"]["eval_episodes"] = 0
    with pytest.raises(ClaimError) as caught:
        load_claim(write_claim(tmp_path, claim_data))
    assert [field for field, _ in caught.value.problems] == ["budgets.smoke.seeds", "budgets.reduced.eval_episodes"]


def test_every_algorithm_and_task_belongs_to_an_experiment_kind() -> None:
    from harness.spec.algorithms import ALGORITHMS
    from harness.spec.kinds import EXPERIMENT_KINDS
    from harness.spec.tasks import TASKS

    assert {a.kind for a in ALGORITHMS.values()} <= set(EXPERIMENT_KINDS)
    assert {t.kind for t in TASKS.values()} <= {k.task_kind for k in EXPERIMENT_KINDS.values()}
    # Exactly the kinds whose runs step environments take rl budget fields; a kind fits on runs or trains, not both.
    assert {k.name for k in EXPERIMENT_KINDS.values() if k.runs_in_env} == {"rl", "model_fit_on_runs"}
    assert not any(k.trains_agents and k.fits_on_runs for k in EXPERIMENT_KINDS.values())


def test_validate_takes_a_folder_and_an_empty_one_is_bad_input(tmp_path: Path, capsys) -> None:
    assert main(["validate", str(REPO / "claims")]) == 0
    ok_lines = [line for line in capsys.readouterr().out.splitlines() if ": ok (" in line]
    # One ok line per claim file, however many a researcher has added.
    assert [line.split(':')[0] for line in ok_lines] == [str(p) for p in claim_paths(REPO / "claims")]
    assert main(["validate", str(tmp_path)]) == 2
    assert capsys.readouterr().err.strip() == f"{tmp_path}: no claim files (*.yaml)"


def test_random_score_of_an_unknown_task_is_one_line_and_bad_input(capsys) -> None:
    assert main(["random-score", "Hopper-v9"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    # One short line naming the nearest known tasks, not gymnasium's list of every version.
    assert lines == ["task: unknown task 'Hopper-v9': neither the harness's nor registered with gymnasium; did you "
                     "mean Hopper-v5, Hopper-v4, Hopper-v3?"]


def test_a_tab_in_a_claim_file_is_named_as_such(tmp_path: Path, capsys) -> None:
    path = tmp_path / "tabbed.yaml"
    path.write_text("id: tabbed\n\tschema_version: 1\n")
    assert main(["validate", str(path)]) == 2
    assert capsys.readouterr().err.strip() == (f"{path}: not valid YAML: a tab character; YAML indents with "
                                               "spaces only (line 2, column 1)")


def test_any_gymnasium_task_with_box_spaces_can_be_claimed_and_run(tmp_path: Path, claim_data: dict) -> None:
    from harness.spec.run_files import read_run
    from harness.run.runner import run_one
    from harness.spec.runs import RunSpec
    from harness.spec.tasks import task_info

    claim_data["experiment"]["tasks"] = ["Pendulum-v1"]
    claim = load_claim(write_claim(tmp_path / "claims", claim_data))
    info = task_info("Pendulum-v1")
    assert (info.obs_dim, info.act_dim, info.max_episode_steps) == (3, 1, 200)  # gymnasium's Pendulum
    assert "no notes" in info.version_notes  # the report's deviations say the harness knows nothing of it
    run = read_run(run_one(claim, RunSpec("tiny", "sac", "Pendulum-v1", 0, "smoke"), tmp_path / "results",
                           show_progress=False))
    assert run.summary.evaluations == 2 and all(p.episode_length_mean == 200 for p in run.curve)


def test_version_is_the_installed_package_version(capsys) -> None:
    from importlib.metadata import version

    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0 and capsys.readouterr().out.strip() == f"harness {version('harness')}"


def test_whole_numbers_may_be_written_with_exponents(tmp_path: Path, capsys) -> None:
    text = (REPO / "claims" / "s2ac-vs-sac-mujoco.yaml").read_text(encoding="utf-8")
    assert "    steps: 15000\n" in text
    path = tmp_path / "s2ac-vs-sac-mujoco.yaml"
    path.write_text(text.replace("    steps: 15000\n", "    steps: 1.5e4\n"), encoding="utf-8")
    assert load_claim(path).budget("reduced").steps == 15000
    path.write_text(text.replace("    steps: 15000\n", "    steps: 1.5e0\n"), encoding="utf-8")  # not whole
    assert main(["validate", str(path)]) == 2
    assert "budgets.reduced.steps: must be an integer" in capsys.readouterr().err


def test_no_rationale_states_a_confidence_other_than_the_rules() -> None:
    """A rationale that says "95% interval" where the rules read 98.3% ones misleads the reader."""
    stated = re.compile(r"(\d+(?:\.\d+)?)% (?:Student-t |t-|stratified bootstrap |order-statistic )?"
                        r"(?:intervals?|CIs?|t-intervals?)\b")
    for path in claim_paths(REPO / "claims"):
        claim = load_claim(path)
        texts = [claim.verdict.rationale] + [c.rationale for c in claim.controls.values()]
        for text in texts:
            for match in stated.finditer(" ".join(text.split())):
                assert float(match.group(1)) == pytest.approx(100 * claim.verdict.confidence, abs=0.06), (
                    f"{path.name}: {match.group(0)!r}, but verdict.confidence is {claim.verdict.confidence}")
