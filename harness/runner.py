"""Run one (claim, condition, task, seed, budget) and write its run directory atomically, resuming if it can."""

from __future__ import annotations

import logging
import os
import shutil
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

from harness.algorithms import get_algorithm
from harness.claims import Claim
from harness.provenance import git_state, host_info, package_versions
from harness.results import (
    CURVE_FILE, MANIFEST_FILE, SUMMARY_FILE, TIMING_FILE, Manifest, MetricValue, RunOutputError, Summary,
    curve_csv, dumps_json, read_summary, timing_csv, write_text_atomic,
)
from harness.run_context import RunContext
from harness.runspec import RunSpec, checkpoint_interval, config_hash, partial_dir, resolved_config, run_dir
from harness.seeding import configure_torch, seed_everything

log = logging.getLogger("harness.run")
CHECKPOINT_FILE = "checkpoint.pt"


class RunError(Exception):
    """A run that cannot start (its directory is taken by another configuration, say)."""


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def run_one(claim: Claim, spec: RunSpec, results: Path | str, *, threads: int = 1, device: str = "cpu",
            show_progress: bool | None = None) -> Path:
    """Train one run and return its finished directory (returned at once if it is already complete)."""
    final = run_dir(results, spec)
    config = resolved_config(claim, spec)
    digest = config_hash(config)
    if final.exists():
        try:
            existing = read_summary(final / SUMMARY_FILE).config_hash
        except RunOutputError as error:
            raise RunError(f"{final}: exists but is not a valid run ({error}); remove it to rerun") from None
        if existing != digest:
            raise RunError(f"{final}: exists with config {existing}, this claim now gives {digest}; remove it to rerun")
        log.info("%s is already complete", final)
        return final

    condition = claim.experiment.conditions[spec.condition]
    algorithm = get_algorithm(condition.algorithm)
    hyperparameters = claim.hyperparameters_for(spec.condition, spec.budget)
    budget = claim.budget(spec.budget)
    work = partial_dir(final)
    work.mkdir(parents=True, exist_ok=True)

    configure_torch(threads)
    seed_everything(spec.seed)
    train = algorithm.load_train()
    started_at, started = _now(), time.perf_counter()
    ctx = RunContext(
        seed=spec.seed, env_id=spec.task, env_kwargs=dict(config["env_kwargs"]), total_steps=config["steps"],
        eval_every=budget.eval_every, eval_episodes=budget.eval_episodes,
        checkpoint_every=checkpoint_interval(claim, spec), checkpoint_path=work / CHECKPOINT_FILE,
        config_hash=digest, device=device, log=log, show_progress=show_progress, resumable=algorithm.resumable,
    )
    log.info("run %s: %s, config %s, %d steps", spec.label(), condition.algorithm, digest, config["steps"])
    try:
        train(ctx, hyperparameters)
    finally:
        ctx.close()
    wall = time.perf_counter() - started

    expected = ctx.total_steps // ctx.eval_every + (1 if ctx.total_steps % ctx.eval_every else 0)
    if len(ctx.curve) != expected:
        raise RunError(f"{spec.label()}: the training loop made {len(ctx.curve)} evaluations, expected {expected}")
    last = ctx.curve[-claim.metric.last_evals:]
    summary = Summary(
        claim=spec.claim, condition=spec.condition, task=spec.task, seed=spec.seed, budget=spec.budget,
        config_hash=digest, steps=ctx.total_steps, evaluations=len(ctx.curve),
        metric=MetricValue(name=claim.metric.name, last_evals=claim.metric.last_evals,
                           value=sum(p.return_mean for p in last) / len(last)),
        final_return_mean=ctx.curve[-1].return_mean, best_return_mean=max(p.return_mean for p in ctx.curve),
    )
    steps_run = ctx.total_steps - (ctx.resumed_from_step or 0)
    manifest = Manifest(
        claim=spec.claim, condition=spec.condition, algorithm=condition.algorithm, task=spec.task,
        env_kwargs=config["env_kwargs"], seed=spec.seed, budget=spec.budget, config_hash=digest, config=config,
        hyperparameters=hyperparameters.model_dump(mode="json"), **git_state(), versions=package_versions(),
        host=host_info(), threads=threads, device=device, started_at=started_at, finished_at=_now(),
        wall_time_s=ctx.elapsed(), steps_per_second=steps_run / wall if wall > 0 else 0.0,
        resumed_from_step=ctx.resumed_from_step, command=sys.argv,
    )
    write_text_atomic(work / CURVE_FILE, curve_csv(ctx.curve))
    write_text_atomic(work / TIMING_FILE, timing_csv(ctx.timing))
    write_text_atomic(work / SUMMARY_FILE, dumps_json(summary.model_dump(mode="json")))
    write_text_atomic(work / MANIFEST_FILE, dumps_json(manifest.model_dump(mode="json")))
    for leftover in work.iterdir():
        if leftover.name not in (CURVE_FILE, TIMING_FILE, SUMMARY_FILE, MANIFEST_FILE):
            leftover.unlink() if leftover.is_file() else shutil.rmtree(leftover)
    os.rename(work, final)  # the atomic step: a run directory that exists is complete
    log.info("finished %s in %.1f s: %s = %.2f", spec.label(), wall, claim.metric.name, summary.metric.value)
    return final
