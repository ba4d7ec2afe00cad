"""The pipeline's one progress line (plan, fraction of the estimated work, ETA) and a failed command's log shown."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from harness.pipeline_progress import main, progress_line, write_plan
from harness.results import MANIFEST_FILE
from harness.workflow import FAILED_LOG_LINES, Pipeline, logged


def _finish(folder: Path, wall_seconds: float, startup: float | None = None) -> None:
    folder.mkdir(parents=True)
    (folder / "manifest.json").write_text(json.dumps({"wall_time_s": wall_seconds, "startup_seconds": startup}))


def test_the_eta_predicts_each_run_from_its_finished_siblings_else_from_the_scaled_estimates(tmp_path: Path) -> None:
    a, b = tmp_path / "runs" / "claim" / "a" / "task", tmp_path / "runs" / "claim" / "b" / "task"
    _finish(a / "seed0", 1.0)  # done before: not planned
    runs = [(str(a / "seed0"), 50.0), (str(a / "seed1"), 10.0), (str(a / "seed2"), 10.0), (str(b / "seed0"), 30.0)]
    summary = write_plan(tmp_path / "plan.json", runs, "manifest.json", now=1000.0)
    assert summary.startswith("plan: 3 runs to do, 1 already done;")
    assert progress_line(tmp_path / "plan.json", now=1100.0) == (
        "progress: 0 of 3 runs done, 0:01:40 elapsed, ETA unknown")
    # a/seed1 took 120 s (3 of them starting up) against its 10-minute estimate: a/seed2 should take 120 s too (its sibling's time) and
    # b/seed0 30 minutes x 120/600 = 360 s; 480 s of work left after 120 s done in 200 s: 800 s more.
    _finish(a / "seed1", 117.0, startup=3.0)
    assert progress_line(tmp_path / "plan.json", now=1200.0) == (
        "progress: 1 of 3 runs done, 0:03:20 elapsed, ETA 0:13:20")
    _finish(a / "seed2", 130.0)
    _finish(b / "seed0", 300.0)
    assert progress_line(tmp_path / "plan.json", now=1600.0) == (
        "progress: 3 of 3 runs done, 0:10:00 elapsed, ETA 0:00:00")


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
    assert plan["manifest"] == MANIFEST_FILE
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
