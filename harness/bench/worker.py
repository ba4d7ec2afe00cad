"""`harness bench-one`: one measurement in a fresh process, printed as one JSON line."""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from harness.run.seeding import MATMUL_PRECISIONS

AGGREGATE_CLAIM = "claims/s2ac-vs-sac-mujoco.yaml"  # the largest claim: 5 tasks x 4 conditions, up to 2000 evaluations
AGGREGATE_REPS = 2000


def measure_aggregation() -> dict[str, object]:
    """Aggregate synthetic runs with the largest claim's real shape at its paper budget, 2000 replications, then
    draw its figures (each stage timed on its own)."""
    from harness.analysis.aggregate import aggregate_claim
    from harness.report.figure_stage import draw_figures
    from harness.spec.claims import parse_yaml, validate_claim_data
    from harness.run.synthetic import write_synthetic_runs

    data = parse_yaml(Path(AGGREGATE_CLAIM).read_text())
    data["budgets"]["paper"]["bootstrap_reps"] = AGGREGATE_REPS
    claim = validate_claim_data(data, AGGREGATE_CLAIM)
    with tempfile.TemporaryDirectory() as results:
        write_synthetic_runs(claim, "paper", Path(results), lambda c, s: 1000.0 + 100.0 * s + 10.0 * len(c))
        started = time.perf_counter()
        aggregate_claim(claim, "paper", Path(results))
        seconds = time.perf_counter() - started
        started = time.perf_counter()
        draw_figures(claim, "paper", Path(results))
        figure_seconds = time.perf_counter() - started
    budget = claim.budget("paper")
    assert budget.eval_every is not None  # an rl claim's budget
    tasks = budget.tasks or claim.experiment.tasks
    longest = max(budget.steps_for(t) for t in tasks) // budget.eval_every
    shape = (f"{claim.id} (paper budget: {len(tasks)} tasks × {len(claim.experiment.conditions)} conditions × "
             f"{budget.seeds} seeds, up to {longest} evaluations, {AGGREGATE_REPS} replications)")
    return {"aggregate_s": seconds, "figures_s": figure_seconds, "aggregate_shape": shape}


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="harness bench-one")
    parser.add_argument("--threads", type=int, default=1)
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--loop")
    what.add_argument("--updates", action="store_true")
    what.add_argument("--aggregate", action="store_true")
    what.add_argument("--parity", choices=MATMUL_PRECISIONS, help="one bench-parity run at this precision")
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--warmup", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--compile", action="store_true", help="--updates: also time torch.compile'd networks")
    args = parser.parse_args(argv)

    import torch

    torch.set_num_threads(args.threads)
    if args.parity:
        from harness.bench.parity import train_one

        result: dict[str, object] = train_one(args.parity, args.seed, args.steps, args.threads)
    elif args.aggregate:
        result = measure_aggregation()
    else:
        from harness.bench.loops import LOOPS, update_costs

        if args.updates:
            result = dict(update_costs(args.repeats, args.seed, args.compile))
        else:
            result = {"loop": args.loop, "steps_per_second": LOOPS[args.loop](args.warmup, args.steps, args.seed)}
    result["threads"] = args.threads
    print(json.dumps(result))
    return 0
