"""What each `experiment.kind` means for a claim's tasks, runs and data: the one place the rest of the harness asks,
instead of comparing kind names."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, kw_only=True)
class ExperimentKind:
    name: str
    task_kind: str
    """The kind of `harness.spec.tasks.TASKS` entry its tasks are."""
    trains_agents: bool
    """Its conditions train agents in environments and are scored by evaluation return (curves, profiles)."""
    fits_on_runs: bool
    """Its conditions fit models to the snapshots of a data condition's training runs."""

    @property
    def runs_in_env(self) -> bool:
        """Some of its runs step environments (rl budget fields apply): its own, or its data condition's."""
        return self.trains_agents or self.fits_on_runs


EXPERIMENT_KINDS: dict[str, ExperimentKind] = {kind.name: kind for kind in (
    ExperimentKind(name="rl", task_kind="rl", trains_agents=True, fits_on_runs=False),
    ExperimentKind(name="entropy_estimation", task_kind="entropy_estimation", trains_agents=False,
                   fits_on_runs=False),
    ExperimentKind(name="model_learning", task_kind="model_learning", trains_agents=False, fits_on_runs=False),
    # its tasks are the data runs' environments
    ExperimentKind(name="model_fit_on_runs", task_kind="rl", trains_agents=False, fits_on_runs=True),
    ExperimentKind(name="tabular", task_kind="tabular", trains_agents=False, fits_on_runs=False),
)}
