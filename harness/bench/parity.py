"""`harness bench-parity`: does SAC learn as well with bf16 matmuls as with fp32? The evidence behind offering
`--matmul-precision medium` at all (a faster precision is offered only as a recorded option, with learning parity).

Each (precision, seed) trains the harness's SAC on InvertedPendulum-v5 (the learning test's setting: 20k steps,
1000 random, evaluation of 5 episodes every 1000 steps) in its own process; the table gives the first step with a
mean evaluation return >= 950, the final return and the env steps per second, per precision.
"""

from __future__ import annotations

import statistics
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, Callable

from harness.spec.run_files import dumps_json, write_text_atomic

PRECISIONS = ("highest", "medium")
TARGET = 950.0
PARITY_FILE, PARITY_TABLE = "parity.json", "parity.md"


def train_one(precision: str, seed: int, steps: int, threads: int = 1) -> dict[str, Any]:
    """One seeded run in this process (called by `harness bench-one --parity`)."""
    import logging
    import tempfile
    import time

    from harness.algorithms.sac import train
    from harness.spec.hyperparameters import SACHyperparameters
    from harness.run.context import RunContext, RunSettings
    from harness.run.seeding import configure_torch, seed_everything

    configure_torch(threads, "cpu", precision)
    seed_everything(seed)
    with tempfile.TemporaryDirectory() as folder:
        settings = RunSettings(seed=seed, task="InvertedPendulum-v5", total_steps=steps, eval_every=1000,
                               eval_episodes=5, checkpoint_every=10**9, config_hash="parity")
        ctx = RunContext(settings, Path(folder), logging.getLogger("parity"), show_progress=False)
        started = time.perf_counter()
        train(ctx, SACHyperparameters(start_steps=1000, update_after=1000))
        seconds = time.perf_counter() - started
    first = next((p.step for p in ctx.curve if p.return_mean >= TARGET), None)
    return {"precision": precision, "seed": seed, "first_step_at_target": first,
            "final_return": ctx.curve[-1].return_mean, "steps_per_second": steps / seconds}


def run_parity(out_dir: Path, seeds: int, steps: int, jobs: int, log: Callable[[str], None] = print) -> Path:
    from harness.bench.run import _one as bench_one

    def one(job: tuple[str, int]) -> dict[str, Any]:
        precision, seed = job
        result = bench_one(["--parity", precision, "--seed", str(seed), "--steps", str(steps)], 1, timeout=7200)
        log(f"{precision} seed {seed}: target at {result['first_step_at_target']}, final {result['final_return']:.0f}")
        return result

    with ThreadPoolExecutor(max_workers=jobs) as pool:  # each job is its own one-thread process
        runs = list(pool.map(one, [(p, s) for s in range(seeds) for p in PRECISIONS]))
    report = {"schema_version": 1, "task": "InvertedPendulum-v5", "steps": steps, "target": TARGET, "runs": runs}
    out_dir.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out_dir / PARITY_FILE, dumps_json(report))
    write_text_atomic(out_dir / PARITY_TABLE, parity_markdown(report))
    return out_dir / PARITY_FILE


def parity_markdown(report: dict[str, Any]) -> str:
    lines = [f"# Learning parity of bf16 matmuls (SAC, {report['task']}, {report['steps']} steps, target "
             f"{report['target']:g})", "",
             "| precision | seeds reaching the target | first step at target, per seed | final return, per seed | "
             "env steps/s, median |", "|---|---|---|---|---|"]
    for precision in PRECISIONS:
        runs = sorted((r for r in report["runs"] if r["precision"] == precision), key=lambda r: r["seed"])
        reached = sum(r["first_step_at_target"] is not None for r in runs)
        firsts = ", ".join(str(r["first_step_at_target"]) for r in runs)
        finals = ", ".join(f"{r['final_return']:.0f}" for r in runs)
        rate = statistics.median(r["steps_per_second"] for r in runs)
        lines.append(f"| {precision} | {reached}/{len(runs)} | {firsts} | {finals} | {rate:.1f} |")
    return "\n".join(lines) + "\n"
