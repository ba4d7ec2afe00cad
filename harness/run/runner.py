"""Run one (claim, condition, task, seed, budget) and write its run directory atomically, resuming if it can."""

from __future__ import annotations

import importlib
import logging
import os
import shutil
import sys
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Callable, Mapping

from harness.spec.algorithms import get_algorithm
from harness.spec.claims import Claim
from harness.spec.kinds import EXPERIMENT_KINDS
from harness.spec.hyperparameters import Hyperparameters
from harness.run.progress import seconds_since_process_start
from harness.run.provenance import git_state, host_info, package_versions
from harness.run.checkpoint import remove_checkpoint
from harness.spec.run_files import (
    SUMMARY_FILE, CurvePoint, Manifest, MetricValue, RunOutputError, RunRecord, Summary, read_run, read_summary,
    unpublished_absent, verify_checksums, write_checksums, write_run_files,
)
from harness.run.context import CHECKPOINT_FILE, Policy, RunContext, RunSettings, StudyContext
from harness.spec.runs import (
    RunSpec, checkpoint_interval, config_hash, data_run, partial_dir, resolved_config, run_dir,
)
from harness.run.seeding import configure_torch, seed_everything
from harness.spec.tasks import TaskInfo, task_info

log = logging.getLogger("harness.run")


class RunError(Exception):
    """A run that cannot start (its directory is taken by another configuration, say)."""


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def run_one(claim: Claim, spec: RunSpec, results: Path | str, *, threads: int = 1, device: str = "cpu",
            show_progress: bool | None = None, matmul_precision: str = "highest") -> Path:
    """Train one run and return its finished directory (returned at once if it is already complete)."""
    final = run_dir(results, spec)
    config = resolved_config(claim, spec)
    digest = config_hash(config)
    if final.exists():
        try:
            existing = read_summary(final / SUMMARY_FILE).config_hash
            verify_checksums(final)  # every file, not only the summary: a damaged run is not "complete"
        except RunOutputError as error:
            raise RunError(f"{final}: exists but is not a valid run ({error}); remove it to rerun") from None
        if existing != digest:
            raise RunError(f"{final}: exists with config {existing}, this claim now gives {digest}; remove it to rerun")
        log.info("%s is already complete", final)
        return final

    condition = claim.experiment.conditions[spec.condition]
    algorithm = get_algorithm(condition.algorithm)
    hyperparameters = claim.hyperparameters_for(spec.condition, spec.budget)
    work = partial_dir(final)
    if work.exists() and not EXPERIMENT_KINDS[algorithm.kind].trains_agents:
        shutil.rmtree(work)  # a study never resumes: an earlier attempt's files are stale
    work.mkdir(parents=True, exist_ok=True)

    configure_torch(threads, device, matmul_precision)
    seed_everything(spec.seed)
    entry = algorithm.load_train()
    started_at = _now()
    log.info("run %s: %s, config %s", spec.label(), condition.algorithm, digest)
    if EXPERIMENT_KINDS[algorithm.kind].trains_agents:
        outcome = _train_rl(entry, claim, spec, config, digest, hyperparameters, work, algorithm.resumable,
                            device, show_progress, results)
        missing = [t.name for t in algorithm.tables if not (work / f"{t.name}.csv").is_file()]
        if missing:
            raise RunError(f"{spec.label()}: {condition.algorithm} wrote no {', '.join(missing)} table")
    else:
        outcome = _run_study(entry, claim, spec, config, results, hyperparameters, work, show_progress)
    scalars = outcome.scalars
    # A data condition's runs are training runs whatever the claim compares: their metric is the return.
    metric_name = "final_return" if spec.condition == claim.experiment.data_condition else claim.metric.name
    if metric_name not in scalars:
        raise RunError(f"{spec.label()}: the run reported no {metric_name!r} (it has {sorted(scalars)})")
    summary = Summary(
        claim=spec.claim, condition=spec.condition, task=spec.task, seed=spec.seed, budget=spec.budget,
        config_hash=digest, steps=config["steps"], evaluations=len(outcome.curve),
        metric=MetricValue(name=metric_name, value=scalars[metric_name]),
        scalars=dict(sorted(scalars.items())),
    )
    manifest = Manifest(
        claim=spec.claim, condition=spec.condition, algorithm=condition.algorithm, task=spec.task,
        env_kwargs=config["env_kwargs"], seed=spec.seed, budget=spec.budget, config_hash=digest, config=config,
        hyperparameters=hyperparameters.model_dump(mode="json"), **git_state(), versions=package_versions(),
        host=host_info(), threads=threads, device=device, matmul_precision=matmul_precision,
        started_at=started_at, finished_at=_now(),
        wall_time_s=outcome.wall_time_s, steps_per_second=outcome.steps_per_second,
        resumed_from_step=outcome.resumed_from_step, startup_seconds=outcome.startup_seconds, command=sys.argv,
    )
    write_run_files(work, summary, manifest, outcome.curve, outcome.timing)
    remove_checkpoint(work / CHECKPOINT_FILE)
    write_checksums(work)
    os.rename(work, final)  # the atomic step: a run directory that exists is complete
    log.info("finished %s in %.1f s: %s = %.4g", spec.label(), outcome.wall_time_s, summary.metric.name,
             summary.metric.value)
    return final


def _data_record(claim: Claim, spec: RunSpec, config: dict, results: Path | str) -> RunRecord | None:
    """The finished data run this run reads (snapshots, a pretrained policy), or None if it reads none."""
    source = data_run(claim, spec)
    return None if source is None else _finished_data_run(run_dir(results, source), config["data_config_hash"])


def _finished_data_run(path: Path, expected_hash: str) -> RunRecord:
    """The data run a model-fitting run reads: complete, intact, and of the configuration the claim gives now."""
    try:
        record = read_run(path)
    except RunOutputError as error:
        raise RunError(f"the data run is not usable: {error}") from None
    if record.summary.config_hash != expected_hash:
        raise RunError(f"{path}: the data run has config {record.summary.config_hash}, the claim now gives "
                       f"{expected_hash}; rerun it first")
    absent = unpublished_absent(path)
    if absent:  # published results leave them out: enough to aggregate, not to build on
        raise RunError(f"{path}: the data run's {', '.join(absent)} are not here (published results leave .pt "
                       "files out); remove the folder to rerun the data run first")
    return record


@dataclass
class Outcome:
    scalars: dict[str, float]
    curve: list[CurvePoint] = field(default_factory=list)
    timing: list[tuple[int, float]] = field(default_factory=list)
    wall_time_s: float = 0.0
    steps_per_second: float = 0.0
    resumed_from_step: int | None = None
    startup_seconds: float | None = None


def _train_rl(train: Callable[[RunContext, Hyperparameters], Policy], claim: Claim, spec: RunSpec, config: dict,
              digest: str, hyperparameters: Hyperparameters, work: Path, resumable: bool, device: str,
              show_progress: bool | None, results: Path | str) -> Outcome:
    budget = claim.budget(spec.budget)
    assert budget.eval_every is not None and budget.eval_episodes is not None  # an rl budget's (validated)
    data = _data_record(claim, spec, config, results)
    started = time.perf_counter()
    settings = RunSettings(
        seed=spec.seed, task=spec.task, total_steps=config["steps"], eval_every=budget.eval_every,
        eval_episodes=budget.eval_episodes, checkpoint_every=checkpoint_interval(claim, spec), config_hash=digest,
        env_kwargs=dict(config["env_kwargs"]), device=device, resumable=resumable,
        snapshot_every=config.get("snapshot_every"), keep_final_state=config.get("keep_final_state", False),
        discard_stale_outputs=True,
    )
    algorithm = get_algorithm(claim.experiment.conditions[spec.condition].algorithm)
    wrap_env = algorithm.load_env_wrapper(settings, data)
    ctx = RunContext(settings, work, log, show_progress=show_progress, data=data, wrap_env=wrap_env)
    try:
        policy = train(ctx, hyperparameters)
    finally:
        ctx.close()
    wall = time.perf_counter() - started
    total, every = settings.total_steps, settings.eval_every
    expected = total // every + (1 if total % every else 0)
    if len(ctx.curve) != expected:
        raise RunError(f"{spec.label()}: the training loop made {len(ctx.curve)} evaluations, expected {expected}")
    last = ctx.curve[-claim.metric.last_evals:]
    scalars = {
        "final_return": sum(p.return_mean for p in last) / len(last),
        "best_return": max(p.return_mean for p in ctx.curve),
        "mean_return": sum(p.return_mean for p in ctx.curve) / len(ctx.curve),
    }
    declared = algorithm.scalars
    if sorted(ctx.scalars) != sorted(declared):
        raise RunError(f"{spec.label()}: the training loop reported scalars {sorted(ctx.scalars)}, its algorithm "
                       f"declares {sorted(declared)}")
    scalars.update(ctx.scalars)
    info = task_info(spec.task)
    assert isinstance(info, TaskInfo)  # an rl run's task (validated)
    analysis = info.analysis
    if analysis is not None:
        module_name, function_name = analysis.entry_point.split(":")
        analyze = getattr(importlib.import_module(module_name), function_name)
        log.info("analysis %s: %d episodes (budget.analysis_episodes)", analysis.name, budget.analysis_episodes)
        if analysis.reads_replay and ctx.replay is None:  # validate refuses the claim unless keeps_replay says so
            raise RunError(f"{spec.label()}: the analysis {analysis.name} reads the run's replay, which the "
                           "training loop did not keep, though its algorithm declares keeps_replay")
        replay = {"replay": ctx.replay} if analysis.reads_replay else {}
        scalars.update(analyze(ctx.make_env, policy, budget.analysis_episodes, spec.seed, work, **replay))
    steps_run = total - (ctx.resumed_from_step or 0)
    return Outcome(scalars, ctx.curve, ctx.timing, ctx.elapsed(), steps_run / wall if wall > 0 else 0.0,
                   ctx.resumed_from_step, ctx.startup_seconds)


def _run_study(run: Callable[[StudyContext, Hyperparameters], Mapping[str, float]], claim: Claim, spec: RunSpec,
               config: dict, results: Path | str, hyperparameters: Hyperparameters, work: Path,
               show_progress: bool | None) -> Outcome:
    startup = seconds_since_process_start()  # a study's run is seconds: its start-up is a large part of its cost
    started = time.perf_counter()
    data = _data_record(claim, spec, config, results)
    ctx = StudyContext(spec.seed, spec.task, work, log, show_progress=show_progress, data=data)
    scalars = run(ctx, hyperparameters)
    return Outcome(dict(scalars), wall_time_s=time.perf_counter() - started, startup_seconds=startup)
