"""The runner's contract: byte-identical reruns, exact resume after SIGKILL, atomic run directories."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from harness.run.checkpoint import load_checkpoint
from harness.spec.claims import load_claim
from harness.spec.run_files import read_run
from harness.run.runner import CHECKPOINT_FILE, RunError, run_one
from harness.spec.runs import RunSpec, partial_dir, run_dir
from tests.conftest import write_claim

RUN_FILES = ("curve.csv", "summary.json", "diagnostics.csv")


def _spec(condition: str = "sac", budget: str = "smoke", seed: int = 0) -> RunSpec:
    return RunSpec("tiny", condition, "InvertedPendulum-v5", seed, budget)


# S2AC's sampler (the closed-form critic gradient: argsort, bincount, gathers) at test size.
TINY_S2AC = {"algorithm": "s2ac", "hyperparameters": {
    "start_steps": 200, "update_after": 200, "update_every": 50, "gradient_steps": 10, "batch_size": 64,
    "critic_hidden_sizes": [32, 32], "q0_hidden_sizes": [32, 32], "n_particles": 5, "svgd_steps": 2}}


@pytest.mark.parametrize("condition", ["sac", "sb3", "s2ac"])
def test_same_claim_and_seed_give_identical_bytes(claim_data: dict, tmp_path: Path, condition: str) -> None:
    claim_data["experiment"]["conditions"]["s2ac"] = TINY_S2AC
    claim = load_claim(write_claim(tmp_path / "claims", claim_data))
    first = run_one(claim, _spec(condition), tmp_path / "a", show_progress=False)
    second = run_one(claim, _spec(condition), tmp_path / "b", show_progress=False)
    for name in RUN_FILES:
        assert (first / name).read_bytes() == (second / name).read_bytes(), name
    record = read_run(first)
    assert record.summary.evaluations == 2 and record.curve[-1].step == 600
    assert record.manifest.threads == 1 and record.manifest.git_sha  # provenance is recorded
    assert record.manifest.hyperparameters["batch_size"] == 64


def test_a_faster_matmul_precision_is_recorded_and_restored(claims_dir: Path, tmp_path: Path) -> None:
    import torch

    claim = load_claim(claims_dir / "tiny.yaml")
    try:
        path = run_one(claim, _spec(), tmp_path, show_progress=False, matmul_precision="medium")
        assert read_run(path).manifest.matmul_precision == "medium"
        assert torch.get_float32_matmul_precision() == "medium"
    finally:
        torch.set_float32_matmul_precision("highest")  # the default every other test assumes
    fp32 = run_one(claim, _spec(seed=1), tmp_path, show_progress=False)
    assert read_run(fp32).manifest.matmul_precision == "highest"


def test_another_seed_gives_another_run(claims_dir: Path, tmp_path: Path) -> None:
    claim = load_claim(claims_dir / "tiny.yaml")
    a = run_one(claim, _spec(seed=0), tmp_path, show_progress=False)
    b = run_one(claim, _spec(seed=1), tmp_path, show_progress=False)
    assert (a / "curve.csv").read_bytes() != (b / "curve.csv").read_bytes()


def _harness_run(claims_dir: Path, results: Path, budget: str = "reduced") -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "harness", "run", "--claims", str(claims_dir), "--results", str(results),
         "--claim", "tiny", "--condition", "sac", "--task", "invertedpendulum-v5", "--seed", "0", "--budget", budget],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )


def test_sigkill_after_a_checkpoint_then_restart_gives_the_uninterrupted_curve(claims_dir: Path,
                                                                                tmp_path: Path) -> None:
    claim = load_claim(claims_dir / "tiny.yaml")
    spec = _spec(budget="reduced")
    reference = run_one(claim, spec, tmp_path / "uninterrupted", show_progress=False)

    results = tmp_path / "killed"
    work = partial_dir(run_dir(results, spec))
    process = _harness_run(claims_dir, results)
    sidecar = work / (CHECKPOINT_FILE + ".sha256")
    deadline = time.monotonic() + 120
    while not sidecar.exists():
        assert process.poll() is None, process.stdout.read()
        assert time.monotonic() < deadline, "no checkpoint within 120 s"
        time.sleep(0.02)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    assert not run_dir(results, spec).exists(), "a killed run must not leave a finished-looking directory"
    checkpoint_step = load_checkpoint(work / CHECKPOINT_FILE)["step"]
    assert 0 < checkpoint_step < 3000

    restarted = _harness_run(claims_dir, results)
    output, _ = restarted.communicate(timeout=300)
    assert restarted.returncode == 0, output
    assert "resuming from checkpoint" in output
    final = run_dir(results, spec)
    manifest = json.loads((final / "manifest.json").read_text())
    assert manifest["resumed_from_step"] is not None and manifest["resumed_from_step"] >= checkpoint_step
    for name in RUN_FILES:
        assert (final / name).read_bytes() == (reference / name).read_bytes(), name
    assert not work.exists() and not (final / CHECKPOINT_FILE).exists()


def test_a_corrupt_checkpoint_is_never_resumed_from(claims_dir: Path, tmp_path: Path, caplog) -> None:
    claim = load_claim(claims_dir / "tiny.yaml")
    spec = _spec(budget="reduced")
    reference = run_one(claim, spec, tmp_path / "clean", show_progress=False)
    work = partial_dir(run_dir(tmp_path / "corrupt", spec))
    work.mkdir(parents=True)
    (work / CHECKPOINT_FILE).write_bytes(b"not a checkpoint")
    (work / (CHECKPOINT_FILE + ".sha256")).write_text("0" * 64 + "  checkpoint.pt\n")
    final = run_one(claim, spec, tmp_path / "corrupt", show_progress=False)
    assert "is corrupt" in caplog.text
    assert json.loads((final / "manifest.json").read_text())["resumed_from_step"] is None
    assert (final / "curve.csv").read_bytes() == (reference / "curve.csv").read_bytes()


def test_a_finished_run_is_not_rerun_but_a_changed_claim_is_refused(tmp_path: Path, claim_data: dict) -> None:
    claim = load_claim(write_claim(tmp_path / "claims", claim_data))
    final = run_one(claim, _spec(), tmp_path / "results", show_progress=False)
    stamp = (final / "manifest.json").stat().st_mtime_ns
    assert run_one(claim, _spec(), tmp_path / "results", show_progress=False) == final
    assert (final / "manifest.json").stat().st_mtime_ns == stamp
    claim_data["experiment"]["conditions"]["sac"]["hyperparameters"]["batch_size"] = 32
    changed = load_claim(write_claim(tmp_path / "claims", claim_data))
    with pytest.raises(RunError, match="exists with config"):
        run_one(changed, _spec(), tmp_path / "results", show_progress=False)


def test_a_fresh_start_drops_what_an_earlier_attempt_left(tmp_path: Path, claim_data: dict, caplog) -> None:
    # A killed attempt of another configuration left a snapshot and a table; no checkpoint of this one exists,
    # so the run starts from scratch, and none of it may be sealed into the finished run.
    claim = load_claim(write_claim(tmp_path / "claims", claim_data))
    work = partial_dir(run_dir(tmp_path / "results", _spec()))
    work.mkdir(parents=True)
    (work / "snapshot-step100.pt").write_bytes(b"another configuration's networks")
    (work / "stale-table.csv").write_text("step,value\n100,1\n")
    final = run_one(claim, _spec(), tmp_path / "results", show_progress=False)
    assert not (final / "snapshot-step100.pt").exists() and not (final / "stale-table.csv").exists()
    assert "left by an earlier attempt" in caplog.text
    clean = run_one(claim, _spec(), tmp_path / "clean", show_progress=False)
    assert sorted(p.name for p in final.iterdir()) == sorted(p.name for p in clean.iterdir())
    assert (final / "SHA256SUMS").read_text().count("\n") == (clean / "SHA256SUMS").read_text().count("\n")


def test_a_finished_run_whose_files_changed_is_not_taken_as_complete(tmp_path: Path, claim_data: dict) -> None:
    claim = load_claim(write_claim(tmp_path / "claims", claim_data))
    final = run_one(claim, _spec(), tmp_path / "results", show_progress=False)
    (final / "curve.csv").write_text((final / "curve.csv").read_text() + "\n")
    with pytest.raises(RunError, match="exists but is not a valid run .*checksum mismatch"):
        run_one(claim, _spec(), tmp_path / "results", show_progress=False)


def test_a_study_run_records_its_start_up_as_a_training_run_does(tmp_path: Path) -> None:
    # A study's run takes seconds, so the interpreter's start-up is a large share of what the pipeline's ETA
    # must predict; the manifest records it as a training run's does.
    claim = load_claim(Path(__file__).parent.parent / "claims" / "lsp-tabular-lemma.yaml")
    spec = RunSpec(claim.id, "mc-q-learning", "tabular-time-indexed", 0, "smoke")
    from harness.run.progress import seconds_since_process_start

    manifest = read_run(run_one(claim, spec, tmp_path, show_progress=False)).manifest
    age = seconds_since_process_start()  # this test process's age now: the run started up inside it
    assert manifest.startup_seconds is not None and age is not None and 0 < manifest.startup_seconds <= age


def test_a_table_is_written_as_its_spec_declares_and_a_row_out_of_step_is_refused(tmp_path: Path) -> None:
    import logging

    from harness.run.context import StudyContext
    from harness.spec.run_files import read_table
    from harness.spec.tasks import TableSpec

    spec = TableSpec("fits", keys=("step",), values=("error", "nll"))
    ctx = StudyContext(0, "t", tmp_path, logging.getLogger("test"))
    ctx.write_table(spec, [(100, 0.5, 1.25), (200, 0.25, 1.0)])
    assert (tmp_path / "fits.csv").read_text().splitlines()[0] == "step,error,nll"
    assert read_table(tmp_path, spec) == [{"step": "100", "error": 0.5, "nll": 1.25},
                                          {"step": "200", "error": 0.25, "nll": 1.0}]
    with pytest.raises(ValueError, match=r"table 'fits': row 1 has 2 cells, but the table declares 3 columns"):
        ctx.write_table(spec, [(300, 0.1, 0.9), (400, 0.2)])
