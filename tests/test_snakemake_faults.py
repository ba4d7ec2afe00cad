"""Faults at the level the user meets them: the whole `snakemake` process tree SIGKILLed mid-run (a node lost, a
job preempted), then `snakemake --unlock` and `--rerun-incomplete`; a run that fails every time fails with its log shown."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

from harness.spec.claims import load_claim
from harness.run.runner import CHECKPOINT_FILE, run_one
from harness.spec.runs import RunSpec, partial_dir, run_dir
from tests.projects import make_project, project_env, run_snakemake, snakemake_command

SPEC = RunSpec("tiny", "sac", "InvertedPendulum-v5", 0, "reduced")
TARGET = "results/reduced/runs/tiny/sac/invertedpendulum-v5/seed0"


def test_sigkilled_pipeline_resumes_from_the_checkpoint_to_the_uninterrupted_curve(claims_dir: Path,
                                                                                  tmp_path: Path) -> None:
    reference = run_one(load_claim(claims_dir / "tiny.yaml"), SPEC, tmp_path / "uninterrupted", show_progress=False)

    project = make_project(tmp_path / "project", [claims_dir / "tiny.yaml"])
    pipeline = subprocess.Popen(snakemake_command("--cores", "1", TARGET), cwd=project, env=project_env(),
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    sidecar = partial_dir(run_dir(project / "results", SPEC)) / (CHECKPOINT_FILE + ".sha256")
    deadline = time.monotonic() + 180
    while not sidecar.exists():
        assert pipeline.poll() is None, pipeline.stdout.read()
        assert time.monotonic() < deadline, "no checkpoint within 180 s"
        time.sleep(0.02)
    os.killpg(pipeline.pid, signal.SIGKILL)  # snakemake and its job, as a preempted node would
    pipeline.wait()
    assert not (project / TARGET).exists()

    # What a user does after a crash: the lock the killed snakemake left, then the rerun.
    unlocked = run_snakemake(project, "--unlock", TARGET)
    assert unlocked.returncode == 0, unlocked.stdout[-4000:]
    resumed = run_snakemake(project, "--cores", "1", "--rerun-incomplete", TARGET)
    assert resumed.returncode == 0, resumed.stdout[-4000:]
    log = (project / "results/reduced/logs/tiny/sac/invertedpendulum-v5/seed0.log").read_text()
    assert "resuming from checkpoint" in log
    for name in ("curve.csv", "summary.json"):
        assert (project / TARGET / name).read_bytes() == (reference / name).read_bytes(), name


def test_a_run_that_always_fails_is_retried_then_fails_with_its_log_shown(claims_dir: Path, tmp_path: Path) -> None:
    project = make_project(tmp_path / "project", [claims_dir / "tiny.yaml"])
    # Where the run keeps its work in progress there is a file: every attempt fails the same way.
    blocker = partial_dir(run_dir(project / "results", SPEC))
    blocker.parent.mkdir(parents=True)
    blocker.write_text("in the way")
    failed = run_snakemake(project, "--cores", "1", TARGET)
    assert failed.returncode != 0
    assert failed.stdout.count("Trying to restart job") == 2, failed.stdout[-4000:]  # the rule's retries: 2
    # The quiet profile hides Snakemake's error block; the rule's command shows the end of the log itself.
    shown = "\nfailed with exit code 1; the last lines of results/reduced/logs/tiny/sac/invertedpendulum-v5/seed0.log:"
    assert failed.stdout.count(shown) == 3, failed.stdout[-4000:]  # each attempt
    assert str(blocker.name) in failed.stdout.split(shown, 1)[1]  # the run's own error, shown
    assert not (project / TARGET).exists()


def test_bad_input_to_snakemake_is_one_line_and_exit_2(claims_dir: Path, tmp_path: Path) -> None:
    # A bad --config value, an unknown claim id and a bad claim file each print the harness's one line, with
    # none of the Snakefile's file/line traceback around it.
    project = make_project(tmp_path / "project", [claims_dir / "tiny.yaml"])
    for arguments, line in [
        (("--config", "budget=tiny"), "--config budget=tiny: must be one of smoke, reduced, paper"),
        (("--config", "claims=nosuch"), "claims: no claim file for id 'nosuch' (known: tiny)"),
    ]:
        failed = run_snakemake(project, "-n", *arguments, timeout=120)
        assert failed.returncode == 2, failed.stdout
        assert line in failed.stdout.splitlines() and "Traceback" not in failed.stdout
        assert "Snakefile" not in failed.stdout, failed.stdout
    (project / "claims" / "tiny.yaml").write_text("id: tiny\n\tschema_version: 1\n")
    failed = run_snakemake(project, "-n", timeout=120)
    assert failed.returncode == 2 and "a tab character; YAML indents with spaces only" in failed.stdout
    assert "Snakefile" not in failed.stdout, failed.stdout
