"""A claim at a budget expands into RunSpecs; each has one directory and one configuration hash. No torch."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from harness.spec.claims import Claim, reads_data_run
from harness.spec.run_files import RUN_SCHEMA_VERSION
from harness.spec.tasks import task_slug


@dataclass(frozen=True, order=True)
class RunSpec:
    """One seeded training run: (claim, condition, task, seed) at a budget."""

    claim: str
    condition: str
    task: str
    """The gymnasium id, e.g. `Hopper-v5` (its slug `hopper-v5` names the directory)."""
    seed: int
    budget: str

    @property
    def task_slug(self) -> str:
        return task_slug(self.task)

    def label(self) -> str:
        return f"{self.claim}/{self.condition}/{self.task}/seed{self.seed} ({self.budget})"


def expand_runs(claim: Claim, budget: str) -> list[RunSpec]:
    seeds = claim.budget(budget).seeds
    return [
        RunSpec(claim.id, condition, task, seed, budget)
        for condition in claim.conditions_for(budget)
        for task in claim.tasks_for(budget)
        for seed in range(seeds)
    ]


def runs_root(results: Path | str, budget: str) -> Path:
    return Path(results) / budget / "runs"


def run_dir(results: Path | str, spec: RunSpec) -> Path:
    """results/<budget>/runs/<claim>/<condition>/<task-slug>/seed<k>"""
    return runs_root(results, spec.budget) / spec.claim / spec.condition / spec.task_slug / f"seed{spec.seed}"


def partial_dir(final: Path) -> Path:
    """Where a run lives (checkpoint included) until it is complete and renamed to `final`."""
    return final.parent / f".{final.name}.partial"


STATS_FILE, PROVENANCE_FILE, FIGURES_DIR = "stats.json", "provenance.json", "figures"
"""What a claim's folder holds: the aggregation's numbers and provenance, and the figures stage's folder."""


def claim_dir(results: Path | str, budget: str, claim_id: str) -> Path:
    return Path(results) / budget / "claims" / claim_id


def data_run(claim: Claim, spec: RunSpec) -> RunSpec | None:
    """The run a run reads (same task, seed and budget): the snapshots a model fit reads, the pretrained policy
    an lsp run continues or builds on; None for runs that read nothing."""
    if not reads_data_run(claim, spec.condition, spec.budget):
        return None
    data = claim.experiment.data_condition
    assert data is not None  # reads_data_run is False without one
    return RunSpec(spec.claim, data, spec.task, spec.seed, spec.budget)


def run_steps(claim: Claim, spec: RunSpec) -> int:
    """Env steps of an rl run (a data condition's may differ: budgets.<name>.data_steps)."""
    budget = claim.budget(spec.budget)
    if spec.condition == claim.experiment.data_condition:
        return budget.data_steps_for(spec.task)
    return budget.steps_for(spec.task)


def resolved_config(claim: Claim, spec: RunSpec) -> dict[str, Any]:
    """Everything that determines a run's numbers except its seed (and the machine)."""
    condition = claim.experiment.conditions[spec.condition]
    budget = claim.budget(spec.budget)
    config = _own_config(claim, spec, condition, budget)
    if spec.condition == claim.experiment.data_condition:
        if claim.experiment_kind.fits_on_runs:
            config["snapshot_every"] = budget.snapshot_every
        else:
            config["keep_final_state"] = True
    source = data_run(claim, spec)
    if source is not None:  # a new data run means new fits
        config["data_config_hash"] = config_hash(resolved_config(claim, source))
    return config


def _own_config(claim: Claim, spec: RunSpec, condition: Any, budget: Any) -> dict[str, Any]:
    return {
        "schema_version": RUN_SCHEMA_VERSION,
        "claim": claim.id,
        "condition": spec.condition,
        "algorithm": condition.algorithm,
        "hyperparameters": claim.hyperparameters_for(spec.condition, spec.budget).model_dump(mode="json"),
        "task": spec.task,
        "env_kwargs": claim.experiment.env_kwargs.get(spec.task, {}),
        "steps": run_steps(claim, spec),
        "eval_every": budget.eval_every,
        "eval_episodes": budget.eval_episodes,
        # What a run computes; normalization and direction only change how runs are compared.
        "metric": claim.metric.model_dump(mode="json", exclude={"normalize", "higher_is_better"}),
    }


def config_hash(config: dict[str, Any]) -> str:
    canonical = json.dumps(config, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canonical.encode()).hexdigest()[:16]


def checkpoint_interval(claim: Claim, spec: RunSpec) -> int:
    budget = claim.budget(spec.budget)
    return budget.checkpoint_every or max(1, run_steps(claim, spec) // 10)
