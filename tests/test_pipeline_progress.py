"""The pipeline's one progress line (plan, fraction of the estimated work, ETA) and a failed command's log shown."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from harness.pipeline.progress import main, progress_line, running_for, seconds_left, write_plan
from harness.spec.run_files import MANIFEST_FILE
from harness.pipeline.workflow import FAILED_LOG_LINES, Pipeline, logged


def _finish(folder: Path, wall_seconds: float, startup: float | None = None) -> None:
    folder.mkdir(parents=True)
    (folder / "manifest.json").write_text(json.dumps({"wall_time_s": wall_seconds, "startup_seconds": startup}))


def _start(folder: Path) -> None:
    (folder.parent / f".{folder.name}.partial").mkdir(parents=True)  # as the runner keeps a run in progress


def test_the_eta_predicts_each_run_from_its_finished_siblings_else_from_the_scaled_estimates(tmp_path: Path) -> None:
    a, b = tmp_path / "runs" / "claim" / "a" / "task", tmp_path / "runs" / "claim" / "b" / "task"
    _finish(a / "seed0", 1.0)  # done before: not planned
    runs = [(str(a / "seed0"), 50.0), (str(a / "seed1"), 10.0), (str(a / "seed2"), 10.0), (str(b / "seed0"), 30.0)]
    summary = write_plan(tmp_path / "plan.json", runs, "manifest.json", now=1000.0)
    assert summary.startswith("plan: 3 runs to do, 1 already done;")
    assert progress_line(tmp_path / "plan.json", now=1100.0) == (
        "progress: 0 of 3 runs done, 0:01:40 elapsed, ETA unknown")
    # One slot. a/seed1 took 120 s (3 of them starting up) against its 10-minute estimate: a/seed2 should take
    # 120 s too (its sibling's time) and b/seed0 30 minutes x 120/600 = 360 s, one after the other: 480 s.
    _finish(a / "seed1", 117.0, startup=3.0)
    assert progress_line(tmp_path / "plan.json", now=1120.0) == (
        "progress: 1 of 3 runs done, 0:02:00 elapsed, ETA 0:08:00")
    assert progress_line(tmp_path / "plan.json", now=1121.0) is None  # that count was printed: not again
    _finish(a / "seed2", 130.0)
    _finish(b / "seed0", 300.0)
    assert progress_line(tmp_path / "plan.json", now=1600.0) == (
        "progress: 3 of 3 runs done, 0:10:00 elapsed, ETA 0:00:00")


def test_the_eta_lays_the_runs_left_on_the_slots_and_counts_the_work_in_progress(tmp_path: Path) -> None:
    a, b = tmp_path / "runs" / "claim" / "a" / "task", tmp_path / "runs" / "claim" / "b" / "task"
    runs = [(str(a / "seed1"), 10.0), (str(b / "seed0"), 30.0), (str(a / "seed2"), 10.0)]
    write_plan(tmp_path / "plan.json", runs, "manifest.json", now=1000.0, slots=2)
    _start(b / "seed0")  # both slots started at 1000: a/seed1 and b/seed0
    _finish(a / "seed1", 120.0)
    # b/seed0 (predicted 360 s) has run 120 s: 240 s left on its slot; a/seed2 (120 s) takes the freed one.
    # Counting the finished work only, the ETA would be 480 s (1 of 3 done: 2x the truth).
    assert progress_line(tmp_path / "plan.json", now=1120.0) == (
        "progress: 1 of 3 runs done, 0:02:00 elapsed, ETA 0:04:00")


def test_the_runs_left_go_each_to_the_first_slot_free() -> None:
    # in progress: 100 s predicted, 40 s run; then 50 + 50 on the free slot, the third 50 on the busy one once it
    # frees at 60: the last ends at 110
    assert seconds_left([100.0, 50.0, 50.0, 50.0], [40.0, None, None, None], 2) == 110.0
    assert seconds_left([30.0, 30.0], [None, None], 1) == 60.0
    assert seconds_left([10.0], [50.0], 2) == 0.0  # overdue: ends now, not in the past
    assert running_for([0.0, 0.0, 70.0], 1, 2, now=100.0) == [30.0]  # the newest slot start first
    assert running_for([0.0, 0.0], 3, 2, now=10.0) == [10.0, 10.0, 0.0]


def test_the_slots_are_the_cores_locally_and_the_jobs_on_a_cluster() -> None:
    class Local:
        cores, nodes = 2, sys.maxsize

    class Cluster:
        nodes = 100

        @property
        def cores(self) -> int:
            raise RuntimeError("Workflow requires a total number of cores to be defined")

    assert Pipeline.job_slots(Local()) == 2 and Pipeline.job_slots(Cluster()) == 100
    assert Pipeline.job_slots(object()) == 1


def test_no_plan_or_a_broken_one_prints_nothing_and_never_fails(tmp_path: Path, capsys) -> None:
    assert progress_line(tmp_path / "absent.json") is None
    (tmp_path / "broken.json").write_text('{"started": 1, "manifest": "m.json", "runs": [{"folder": 3}]}')
    assert main([str(tmp_path / "broken.json")]) == 0 and main([]) == 0
    assert capsys.readouterr().out == ""


def test_the_pipeline_plans_every_run_of_its_claims(claims_dir: Path, tmp_path: Path) -> None:
    pipeline = Pipeline({"budget": "smoke"}, claims_dir=claims_dir, results=tmp_path / "results")
    pipeline.write_progress_plan()
    plan = json.loads(pipeline.progress_plan.read_text())
    assert [run["folder"] for run in plan["runs"]] == pipeline.run_dirs_of_claim(type("W", (), {"claim": "tiny"}))
    assert plan["manifest"] == MANIFEST_FILE and plan["slots"] == 1
    assert all(run["minutes"] >= 5 for run in plan["runs"])  # the scheduler's runtime request, in minutes


def _as_snakemake_runs_it(command: str, log: Path) -> subprocess.CompletedProcess:
    shell = command.replace("{log}", str(log)).replace("{{", "{").replace("}}", "}")
    return subprocess.run(["bash", "-c", f"set -euo pipefail; {shell}"], capture_output=True, text=True)


def test_a_failed_command_shows_the_end_of_its_log_and_keeps_its_exit_code(tmp_path: Path) -> None:
    log = tmp_path / "job.log"
    failed = _as_snakemake_runs_it(logged("bash -c 'seq 1 100; echo the error >&2; exit 3'"), log)
    assert failed.returncode == 3
    shown = failed.stderr.splitlines()
    assert shown[0] == f"failed with exit code 3; the last lines of {log}:"
    assert shown[1:] == [str(n) for n in range(82, 101)] + ["the error"] and len(shown) == FAILED_LOG_LINES + 1
    assert log.read_text().endswith("100\nthe error\n")

    succeeded = _as_snakemake_runs_it(logged("echo fine") + "; echo next", log)
    assert (succeeded.returncode, succeeded.stdout, succeeded.stderr) == (0, "next\n", "")
    assert log.read_text() == "fine\n"
