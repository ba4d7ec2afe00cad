"""`harness bench`: training-loop throughput against Stable-Baselines3 and a CleanRL-style loop, update costs,
and the pipeline's own overheads, written as results/bench/bench.json + bench.md (the report's appendix shows it).

Each measurement is its own process (`harness bench-one`), so thread counts do not leak between loops, and the
loops are interleaved (A B C A B C ...) so that a machine getting slower or faster shifts them all alike.
"""

from __future__ import annotations

import json
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

from harness.report.bench_text import BENCH_FILE, LOOP_NAMES, TABLE_FILE, checks, markdown
from harness.spec.run_files import dumps_json, write_text_atomic

def _one(arguments: list[str], threads: int, timeout: float) -> dict[str, Any]:
    command = [sys.executable, "-m", "harness", "bench-one", "--threads", str(threads), *arguments]
    done = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def _spread(values: list[float]) -> dict[str, Any]:
    return {"median": statistics.median(values), "min": min(values), "max": max(values), "runs": values}


def measure_loops(steps: int, warmup: int, repeats: int, threads: list[int],
                  log: Callable[[str], None]) -> dict[str, Any]:
    rates: dict[str, dict[int, list[float]]] = {name: {t: [] for t in threads} for name in LOOP_NAMES}
    for repeat in range(repeats):
        for t in threads:
            for name in LOOP_NAMES:
                started = time.perf_counter()
                result = _one(["--loop", name, "--steps", str(steps), "--warmup", str(warmup),
                               "--seed", str(repeat)], t, timeout=3600)
                rates[name][t].append(result["steps_per_second"])
                log(f"repeat {repeat + 1}/{repeats}, {t} thread(s), {name}: {result['steps_per_second']:.1f} "
                    f"env steps/s ({time.perf_counter() - started:.0f} s)")
    return {name: {str(t): _spread(v) for t, v in by_threads.items()} for name, by_threads in rates.items()}


def measure_overheads(log: Callable[[str], None]) -> dict[str, Any]:
    """DAG build at the paper budget, `harness run` start-up (process start to first env step), aggregation."""
    out: dict[str, Any] = {}
    started = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--quiet", "--config", "budget=paper"],
                          capture_output=True, text=True, timeout=600)
    out["dag_build_s"] = time.perf_counter() - started
    if done.returncode != 0:
        raise RuntimeError(f"snakemake -n failed:\n{done.stdout[-2000:]}{done.stderr[-2000:]}")
    log(f"DAG build, all claims at the paper budget: {out['dag_build_s']:.1f} s")

    startups = []
    with tempfile.TemporaryDirectory() as results:
        for seed in (0, 1):
            subprocess.run([sys.executable, "-m", "harness", "run", "--claim", "sac-reference", "--condition",
                            "harness-sac", "--task", "invertedpendulum-v5", "--seed", str(seed), "--budget", "smoke",
                            "--results", results], capture_output=True, text=True, timeout=600, check=True)
            manifest = next(Path(results).rglob(f"seed{seed}/manifest.json"))
            startups.append(json.loads(manifest.read_text())["startup_seconds"])
    out["startup_s"] = _spread(startups)
    log(f"harness run start-up: {statistics.median(startups):.2f} s")

    out.update(_one(["--aggregate"], 1, timeout=1200))
    log(f"aggregation, {out['aggregate_shape']}: {out['aggregate_s']:.1f} s; its figures {out['figures_s']:.1f} s")
    return out


def run_bench(out_dir: Path, *, steps: int, warmup: int, repeats: int, threads: list[int], update_repeats: int,
              log: Callable[[str], None] = print, compile_networks: bool = False) -> Path:
    started = time.perf_counter()
    report: dict[str, Any] = {
        "schema_version": 1,
        "machine": {"platform": platform.platform(), "processor": platform.processor(),
                    "python": platform.python_version()},
        "settings": {"task": "Hopper-v5", "steps": steps, "warmup": warmup, "repeats": repeats, "threads": threads,
                     "update_repeats": update_repeats},
    }
    report["loops"] = measure_loops(steps, warmup, repeats, threads, log)
    report["updates"] = _one(["--updates", "--repeats", str(update_repeats), *(["--compile"] if compile_networks else [])],
                             1, timeout=3600)
    log(f"updates: {report['updates']}")
    report["overheads"] = measure_overheads(log)
    report["checks"] = checks(report)
    report["wall_time_s"] = time.perf_counter() - started
    out_dir.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out_dir / BENCH_FILE, dumps_json(report))
    write_text_atomic(out_dir / TABLE_FILE, markdown(report))
    return out_dir / BENCH_FILE
