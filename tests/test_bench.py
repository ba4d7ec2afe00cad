"""`harness bench` end to end at a tiny size (the numbers are the machine's; the test checks the plumbing and the
arithmetic of the checks), and the start-up clock it relies on."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from harness.bench.loops import LOOPS
from harness.report.bench_text import LOOP_NAMES, TARGETS, checks, markdown
from harness.spec.claims import load_claim
from harness.report.render import render_report
from harness.run.synthetic import write_synthetic_runs
from tests.conftest import REPO, aggregate_and_draw


def test_loop_names_match_the_loops() -> None:
    assert tuple(LOOPS) == LOOP_NAMES


def test_process_clock_counts_from_process_start() -> None:
    code = "import time; time.sleep(0.6); from harness.run.progress import seconds_since_process_start as s; print(s())"
    seconds = float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                                   cwd=REPO).stdout)
    assert 0.6 <= seconds < 5.0


def _report(harness_rate: float, sb3_rate: float) -> dict:
    spread = lambda v: {"median": v, "min": v, "max": v, "runs": [v]}  # noqa: E731
    return {
        "machine": {"platform": "test", "python": "3"}, "settings": {"task": "Hopper-v5", "steps": 1, "warmup": 1,
                                                                    "repeats": 1, "threads": [1]},
        "loops": {"harness-sac": {"1": spread(harness_rate)}, "sb3-sac": {"1": spread(sb3_rate)},
                  "cleanrl-style-sac": {"1": spread(70.0)}},
        "updates": {"sac_update_ms": 7.0, "sac_floor_ms": 5.0, "sac_at_s2ac_batch_update_ms": 4.0,
                    "s2ac_update_ms": 40.0, "floor_target_ms": 1.0, "floor_critic_ms": 2.0, "floor_actor_ms": 2.0,
                    "s2ac_m": 10.0, "s2ac_svgd_steps": 3.0, "s2ac_batch": 100.0, "gemm_gflops": 100.0,
                    "sac_update_gflop": 0.5, "sac_at_s2ac_batch_update_gflop": 0.2, "s2ac_update_gflop": 4.0,
                    "s2ac_act_ms": 2.0, "s2ac_amortized_act_ms": 0.5},
        "overheads": {"dag_build_s": 2.0, "startup_s": {"median": 2.5}, "aggregate_s": 12.0,
                      "aggregate_shape": "test"},
    }


def test_checks_compare_each_measurement_with_its_target() -> None:
    report = _report(harness_rate=100.0, sb3_rate=80.0)
    rows = {row["check"]: row for row in checks(report)}
    assert "sac_vs_sb3_2_threads" not in rows  # not measured, so not judged
    assert rows["sac_vs_sb3_1_thread"]["value"] == pytest.approx(1.25) and rows["sac_vs_sb3_1_thread"]["met"]
    assert rows["sac_update_over_floor"]["value"] == pytest.approx(1.4) and rows["sac_update_over_floor"]["met"]
    assert rows["s2ac_update_over_sac"]["value"] == pytest.approx(40 / 7) and rows["s2ac_update_over_sac"]["met"]
    assert rows["s2ac_update_over_sac_same_batch"]["value"] == pytest.approx(10.0)
    assert not rows["s2ac_update_over_sac_same_batch"]["met"]
    assert rows["s2ac_unrolled_over_amortized_acting"]["value"] == pytest.approx(4.0)
    assert rows["s2ac_unrolled_over_amortized_acting"]["met"]  # higher is better: 4x against the paper's 3x
    slower = {row["check"]: row for row in checks(_report(harness_rate=90.0, sb3_rate=80.0))}
    assert not slower["sac_vs_sb3_1_thread"]["met"]
    assert set(rows) == set(TARGETS) - {"sac_vs_sb3_2_threads"}
    report["checks"] = checks(report)
    table = markdown(report)
    assert "| sac_vs_sb3_1_thread | 1.25 | >= 1.25 | yes |" in table
    # The arithmetic floor: GFLOP at the measured matmul speed, and the S2AC/SAC ratio it implies.
    assert "SAC 0.50 GFLOP (5.0 ms)" in table and "S2AC 4.00 GFLOP (40.0 ms)" in table
    assert "S2AC's arithmetic alone is 8.0× SAC's and 20.0× SAC's at the same batch" in table
    assert "run at 71 (SAC) and 100 (S2AC) GFLOP/s" in table


def test_bench_runs_end_to_end_and_the_report_shows_it(tmp_path: Path) -> None:
    out = tmp_path / "results" / "bench"
    done = subprocess.run([sys.executable, "-m", "harness", "bench", "--steps", "30", "--warmup", "300",
                           "--repeats", "1", "--threads", "1", "--update-repeats", "3", "--output", str(out)],
                          capture_output=True, text=True, cwd=REPO, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    bench = json.loads((out / "bench.json").read_text())
    assert set(bench["loops"]) == set(LOOP_NAMES)
    assert all(bench["loops"][name]["1"]["median"] > 0 for name in LOOP_NAMES)
    assert bench["updates"]["s2ac_update_ms"] > bench["updates"]["sac_update_ms"] > 0
    # Counted, not estimated: S2AC's matmuls (1,000 particle rows, 3 SVGD steps, second derivatives) outnumber
    # SAC's several times over, and both are positive.
    assert bench["updates"]["s2ac_update_gflop"] > 4 * bench["updates"]["sac_update_gflop"] > 0
    assert bench["updates"]["s2ac_act_ms"] > 0 and bench["updates"]["s2ac_amortized_act_ms"] > 0
    assert 0 < bench["overheads"]["startup_s"]["median"] < 60
    assert "| harness-sac | 1 |" in (out / "bench.md").read_text() and "| check |" in done.stdout

    claim = load_claim(REPO / "claims" / "sac-reference.yaml")
    write_synthetic_runs(claim, "smoke", tmp_path / "results", lambda c, s: 100.0 + s)
    aggregate_and_draw(claim, "smoke", tmp_path / "results")
    html, _ = render_report([claim], "smoke", tmp_path / "results", tmp_path / "report")
    assert "harness bench" in html.read_text() and "sb3-sac" in html.read_text()


def test_parity_table_counts_seeds_at_target_per_precision() -> None:
    from harness.bench.parity import parity_markdown

    runs = [{"precision": p, "seed": s, "first_step_at_target": step, "final_return": 1000.0 if step else 80.0,
             "steps_per_second": rate}
            for p, rate in (("highest", 90.0), ("medium", 110.0))
            for s, step in enumerate((14000, None if p == "medium" else 12000))]
    table = parity_markdown({"task": "InvertedPendulum-v5", "steps": 20000, "target": 950.0, "runs": runs})
    assert "| highest | 2/2 | 14000, 12000 | 1000, 1000 | 90.0 |" in table
    assert "| medium | 1/2 | 14000, None | 1000, 80 | 110.0 |" in table
