"""The pipeline's one progress line (plan, fraction of the estimated work, ETA) and a failed command's log shown."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from harness.pipeline_progress import main, progress_line, write_plan
from harness.workflow import FAILED_LOG_LINES, Pipeline, logged


def test_the_eta_scales_the_estimates_by_the_pace_measured(tmp_path: Path) -> None:
    folders = [tmp_path / name for name in ("done-before", "a", "b", "c")]
    folders[0].mkdir()
    summary = write_plan(tmp_path / "plan.json", [(str(f), m) for f, m in zip(folders, (50.0, 10.0, 30.0, 60.0))],
                         now=1000.0)
    assert summary.startswith("plan: 3 runs to do, 1 already done;")
    assert progress_line(tmp_path / "plan.json", now=1100.0) == (
        "progress: 0 of 3 runs, 0% of the estimated work, 0:01:40 elapsed, ETA unknown")
    folders[1].mkdir()
    folders[2].mkdir()  # 40 of 100 estimated minutes in 600 s: the other 60 take 900 s more
    assert progress_line(tmp_path / "plan.json", now=1600.0) == (
        "progress: 2 of 3 runs, 40% of the estimated work, 0:10:00 elapsed, ETA 0:15:00")


def test_no_plan_or_a_broken_one_prints_nothing_and_never_fails(tmp_path: Path, capsys) -> None:
    assert progress_line(tmp_path / "absent.json") is None
    (tmp_path / "broken.json").write_text('{"started": 1, "runs": [{"folder": 3}]}')
    assert main([str(tmp_path / "broken.json")]) == 0 and main([]) == 0
    assert capsys.readouterr().out == ""


def test_the_pipeline_plans_every_run_of_its_claims(claims_dir: Path, tmp_path: Path) -> None:
    pipeline = Pipeline({"budget": "smoke"}, claims_dir=claims_dir, results=tmp_path / "results")
    pipeline.write_progress_plan()
    plan = json.loads(pipeline.progress_plan.read_text())
    assert [run["folder"] for run in plan["runs"]] == pipeline.run_dirs_of_claim(type("W", (), {"claim": "tiny"}))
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
