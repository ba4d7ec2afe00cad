"""What each `experiment.kind` means for a claim's tasks, runs and data: the one place the rest of the harness asks,
instead of comparing kind names."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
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
    ExperimentKind("rl", "rl", trains_agents=True, fits_on_runs=False),
    ExperimentKind("entropy_estimation", "entropy_estimation", trains_agents=False, fits_on_runs=False),
    ExperimentKind("model_learning", "model_learning", trains_agents=False, fits_on_runs=False),
    ExperimentKind("model_fit_on_runs", "rl", trains_agents=False, fits_on_runs=True),  # the data runs' tasks
    ExperimentKind("tabular", "tabular", trains_agents=False, fits_on_runs=False),
)}
