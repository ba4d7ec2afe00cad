"""Synthetic run directories with known numbers, written through the real run-directory contract.

For tests (known answers) and for `harness bench` (aggregation cost at a claim's real shape); never for results."""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from harness.run.provenance import host_info, package_versions
from harness.spec.run_files import CurvePoint, Manifest, MetricValue, Summary, write_checksums, write_run_files
from harness.spec.runs import config_hash, expand_runs, resolved_config, run_dir


def write_synthetic_runs(claim, budget: str, results: Path, final_return: Callable[[str, int], float],
                         git_sha: Callable[[str, int], str] = lambda condition, seed: "0" * 40) -> None:
    """Write run directories whose metric is `final_return(condition, seed)` (the curve rises to it linearly);
    every other scalar the run's summary declares takes the same value (tables, and the scalars read off them,
    are the caller's to write)."""
    for spec in expand_runs(claim, budget):
        config = resolved_config(claim, spec)
        digest = config_hash(config)
        value = float(final_return(spec.condition, spec.seed))
        read_off_tables = {scalar.name for scalar in claim.table_scalars_of(spec.condition, spec.task)}
        reported = [name for name in claim.scalars_of(spec.condition, spec.task) if name not in read_off_tables]
        steps = config["steps"]
        every = claim.budget(budget).eval_every
        curve = [CurvePoint(s, value * s / steps, 1.0, 100.0) for s in range(every, steps + 1, every)]
        summary = Summary(claim=claim.id, condition=spec.condition, task=spec.task, seed=spec.seed, budget=budget,
                          config_hash=digest, steps=steps, evaluations=len(curve),
                          metric=MetricValue(name="final_return", value=value),
                          scalars={**{name: value for name in reported},
                                   "final_return": value, "best_return": value,
                                   "mean_return": sum(p.return_mean for p in curve) / len(curve)})
        manifest = Manifest(
            claim=claim.id, condition=spec.condition, algorithm="sac", task=spec.task, env_kwargs={}, seed=spec.seed,
            budget=budget, config_hash=digest, config=config, hyperparameters=config["hyperparameters"],
            git_sha=git_sha(spec.condition, spec.seed), git_dirty=False, versions=package_versions(),
            host=host_info(), threads=1, device="cpu",
            started_at="2026-01-01T00:00:00+00:00", finished_at="2026-01-01T00:01:00+00:00", wall_time_s=60.0,
            steps_per_second=10.0, resumed_from_step=None, command=["test"],
        )
        folder = run_dir(results, spec)
        folder.mkdir(parents=True)
        write_run_files(folder, summary, manifest, curve)
        write_checksums(folder)
