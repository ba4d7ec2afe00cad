"""What the Snakefile sees: run targets, rerun triggers, resources; the DAG builds fast and lints clean."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml

from harness.spec.claims import load_claim
from harness.run.synthetic import write_synthetic_runs
from harness.pipeline.workflow import Pipeline, WorkflowError
from tests.conftest import REPO, write_claim
from tests.projects import make_project, project_env, run_snakemake


def _wildcards(**values) -> SimpleNamespace:
    base = {"claim": "tiny", "condition": "sac", "task": "invertedpendulum-v5", "seed": "0", "budget": "smoke"}
    return SimpleNamespace(**{**base, **values})


def test_runs_expand_over_conditions_tasks_and_seeds(claims_dir: Path) -> None:
    pipeline = Pipeline({"budget": "smoke"}, claims_dir=claims_dir, results="results")
    dirs = pipeline.run_dirs_of_claim(_wildcards())
    assert len(dirs) == 2 * 1 * 2  # conditions x tasks x seeds
    assert "results/smoke/runs/tiny/sac/invertedpendulum-v5/seed0" in dirs
    assert pipeline.stats_files() == ["results/smoke/claims/tiny/stats.json"]
    assert Pipeline({}, claims_dir=claims_dir).budget == "reduced"  # the default budget


def test_one_selected_claim_keeps_the_others_results_in_the_report(tmp_path: Path, claim_data: dict) -> None:
    folder, results = tmp_path / "claims", tmp_path / "results"
    write_claim(folder, claim_data)
    write_claim(folder, {**claim_data, "id": "other"})
    write_claim(folder, {**claim_data, "id": "never-run"})
    (results / "smoke" / "claims" / "other").mkdir(parents=True)
    (results / "smoke" / "claims" / "other" / "stats.json").write_text("{}")
    pipeline = Pipeline({"budget": "smoke", "claims": "tiny"}, claims_dir=folder, results=results)
    assert list(pipeline.claims) == ["tiny"]  # only its runs and aggregate are built
    # The report still shows the claim that has results, in claim-file order whichever is selected (the order
    # `harness report` gives), so that refreshing one claim never reorders the published report.
    assert pipeline.report_claims == ["other", "tiny"]
    assert pipeline.claim_arguments() == "--claim other --claim tiny"
    assert pipeline.stats_files()[0] == str(results / "smoke" / "claims" / "other" / "stats.json")
    assert Pipeline({"budget": "reduced", "claims": "tiny"}, claims_dir=folder, results=results).report_claims == ["tiny"]


def test_only_the_default_budget_writes_the_published_report(claims_dir: Path) -> None:
    assert Pipeline({}, claims_dir=claims_dir).report_files == ["report/index.html", "report/report.pdf"]
    smoke = Pipeline({"budget": "smoke"}, claims_dir=claims_dir)
    assert smoke.report_files == ["report/smoke/index.html", "report/smoke/report.pdf"]
    assert smoke.report_figures == "report/smoke/figures"


def test_config_hash_tracks_what_a_run_computes_not_the_prose(tmp_path: Path, claim_data: dict) -> None:
    folder = tmp_path / "claims"
    write_claim(folder, claim_data)
    base = Pipeline({"budget": "smoke"}, claims_dir=folder).config_hash(_wildcards())
    claim_data["title"] = "A new title"
    claim_data["verdict"]["rationale"] = "changed"
    write_claim(folder, claim_data)
    assert Pipeline({"budget": "smoke"}, claims_dir=folder).config_hash(_wildcards()) == base
    claim_data["experiment"]["conditions"]["sac"]["hyperparameters"]["gamma"] = 0.98
    write_claim(folder, claim_data)
    assert Pipeline({"budget": "smoke"}, claims_dir=folder).config_hash(_wildcards()) != base
    other_seed = Pipeline({"budget": "smoke"}, claims_dir=folder).config_hash(_wildcards(seed="1"))
    assert other_seed == Pipeline({"budget": "smoke"}, claims_dir=folder).config_hash(_wildcards())


def test_resources_scale_with_the_budget(claims_dir: Path) -> None:
    pipeline = Pipeline({"budget": "paper"}, claims_dir=claims_dir)
    smoke = Pipeline({"budget": "smoke"}, claims_dir=claims_dir)
    assert pipeline.runtime(_wildcards(budget="paper")) > smoke.runtime(_wildcards())
    assert pipeline.mem_mb(_wildcards(budget="paper")) > smoke.mem_mb(_wildcards())


def test_training_runs_ask_for_a_gpu_only_with_device_cuda() -> None:
    claims = {"claims": "sac-reference,s2ac-entropy-estimate"}
    training = _wildcards(claim="sac-reference", condition="harness-sac")
    study = _wildcards(claim="s2ac-entropy-estimate", condition="svgd", task="entropy-gaussian")
    on_cpu = Pipeline(claims, claims_dir=REPO / "claims")
    on_gpu = Pipeline({**claims, "device": "cuda:1"}, claims_dir=REPO / "claims")
    assert (on_cpu.gpu(training), on_cpu.run_device(training)) == (0, "cpu")
    assert (on_gpu.gpu(training), on_gpu.run_device(training)) == (1, "cuda:1")
    assert (on_gpu.gpu(study), on_gpu.run_device(study)) == (0, "cpu")  # the studies stay on CPU


@pytest.mark.parametrize("config,message", [
    ({"budget": "huge"}, "budget=huge: must be one of smoke, reduced, paper"),
    ({"claims": "nope"}, "no claim file for id 'nope'"),
    ({"bugdet": "smoke"}, "unknown key 'bugdet'"),
    ({"device": "tpu"}, "device=tpu: must be cpu, cuda or cuda:N"),
    ({"matmul_precision": "bf16"}, "matmul_precision=bf16: must be one of highest, high, medium"),
])
def test_bad_config_is_refused(claims_dir: Path, config: dict, message: str) -> None:
    with pytest.raises(WorkflowError, match=re.escape(message)):
        Pipeline(config, claims_dir=claims_dir)


def test_claim_selection(tmp_path: Path, claim_data: dict) -> None:
    folder = tmp_path / "claims"
    write_claim(folder, claim_data)
    write_claim(folder, {**claim_data, "id": "other"})
    assert list(Pipeline({"claims": "other"}, claims_dir=folder).claims) == ["other"]
    assert sorted(Pipeline({"claims": "tiny,other"}, claims_dir=folder).claims) == ["other", "tiny"]
    assert sorted(Pipeline({}, claims_dir=folder).claims) == ["other", "tiny"]


def _snakemake(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snakemake", *args], cwd=REPO, capture_output=True, text=True,
                          timeout=120)


def test_dag_at_the_paper_budget_builds() -> None:
    # How long it takes is a measurement (`harness bench`: dag_build_s), not a unit test.
    done = _snakemake("-n", "--quiet", "--config", "budget=paper")
    assert done.returncode == 0, done.stderr


def test_one_claim_selected_reads_the_others_stats_as_they_stand(tmp_path: Path) -> None:
    # The repository's committed reduced results: selecting one claim plans its own aggregate, its figures and the
    # report, and reads every other claim's stats.json and figures without planning anything for them.
    # --forceall: everything that has a rule is planned whatever the file times, so only the other claims having
    # no rule (their stats.json are plain inputs) keeps them out.
    # --quiet host: the profile's quiet rules would hide the planned jobs' wildcards read here.
    done = _snakemake("-n", "--forceall", "--quiet", "host", "--config", "claims=lsp-tabular-lemma", "budget=reduced")
    assert done.returncode == 0, done.stdout + done.stderr
    planned = re.findall(r"^rule (\w+):\n(?:.*\n)*?    wildcards: (.*)$", done.stdout, flags=re.M)
    assert {rule for rule, _ in planned} == {"run", "aggregate", "figures"}, done.stdout
    assert all("claim=lsp-tabular-lemma" in wildcards for rule, wildcards in planned
               if rule in ("run", "aggregate", "figures"))


def test_committed_fits_are_not_rerun_when_their_data_runs_look_newer(tmp_path: Path) -> None:
    # As in a fresh clone, where checkout order decides folder times: the committed vaml-sac-data runs, with
    # every SAC data run touched after its fits. Nothing may be planned for them (the data runs' snapshots are
    # not committed, so a fit could not even rerun).
    project = make_project(tmp_path / "project", [REPO / "claims" / "vaml-sac-data.yaml"])
    runs = Path("results") / "reduced" / "runs" / "vaml-sac-data"
    shutil.copytree(REPO / runs, project / runs)
    later = time.time() + 60
    for path in (project / runs / "sac").rglob("*"):
        os.utime(path, (later, later))
    done = run_snakemake(project, "-n", "--workflow-profile", "none", "--config", "budget=reduced")
    assert done.returncode == 0, done.stdout[-4000:]
    assert "rule run:" not in done.stdout and "rule aggregate:" in done.stdout, done.stdout[-4000:]


def test_snakemake_lint_reports_nothing() -> None:
    done = _snakemake("--lint")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Lints for" not in done.stdout + done.stderr


def test_conda_environment_lists_the_package_dependencies() -> None:
    pyproject = tomllib.loads((REPO / "pyproject.toml").read_text())
    environment = yaml.safe_load((REPO / "profiles" / "conda" / "environment.yaml").read_text())
    pip = next(d["pip"] for d in environment["dependencies"] if isinstance(d, dict))
    assert sorted(pip) == sorted(pyproject["project"]["dependencies"])


def test_the_dag_and_the_report_never_import_torch() -> None:
    code = ("import sys, harness.pipeline.workflow, harness.analysis.aggregate, harness.report.figure_stage, "
            "harness.report.figures, harness.report.render, harness.pipeline.status, harness.cli; "
            "print('torch' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "False"


def test_an_aggregate_snakemake_reruns_keeps_its_outputs_when_no_input_changed(tmp_path: Path,
                                                                              claims_dir: Path) -> None:
    # As in a fresh clone: the claim file looks newer than its stats.json, so Snakemake plans the aggregate; the
    # outputs are flagged update, so they survive to the job, which finds its inputs digest unchanged.
    project = make_project(tmp_path / "project", [claims_dir / "tiny.yaml"])
    claim = load_claim(project / "claims" / "tiny.yaml")
    write_synthetic_runs(claim, "reduced", project / "results", lambda c, s: 100.0 * (s + 1))
    # The command, not aggregate_claim: the digest covers the harness modules imported, which a test process has
    # more of than the command that Snakemake runs.
    subprocess.run([sys.executable, "-m", "harness", "aggregate", "--claim", "tiny", "--budget", "reduced"],
                   cwd=project, env=project_env(), check=True, capture_output=True)
    stats = project / "results" / "reduced" / "claims" / "tiny" / "stats.json"
    before = stats.read_bytes()
    earlier = time.time() - 60
    for output in stats.parent.rglob("*"):
        os.utime(output, (earlier, earlier))
    done = run_snakemake(project, "--cores", "1", str(stats.relative_to(project)))
    assert done.returncode == 0, done.stdout[-4000:]
    log = (project / "results" / "reduced" / "logs" / "tiny" / "aggregate.log").read_text()
    assert "outputs kept" in log, log[-2000:]
    assert stats.read_bytes() == before
