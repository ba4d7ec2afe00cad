"""The registry of algorithms a claim may name (torch-free: the training code is imported only to run)."""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

from harness.hyperparameters import (
    DLDHyperparameters, HMCHyperparameters, Hyperparameters, LSPHyperparameters, MBACHyperparameters,
    S2ACHyperparameters, StackedLSPHyperparameters,
    SACHyperparameters, SB3SACHyperparameters, SGLDHyperparameters, SnapshotFitHyperparameters,
    SVGDSamplerHyperparameters, TabularLemmaHyperparameters, VAMLRealizabilityHyperparameters,
)
from harness.tasks import TableSpec

if TYPE_CHECKING:  # the registry stays torch-free
    from harness.results import RunRecord
    from harness.run_context import RunSettings


@dataclass(frozen=True)
class Algorithm:
    name: str
    kind: str
    """The experiment kind it serves (a claim's `experiment.kind`)."""
    hyperparameters: type[Hyperparameters]
    entry_point: str
    """`module:function` with signature `train(ctx: RunContext, hp) -> None`."""
    resumable: bool
    """Whether a killed run continues from its last checkpoint (else it restarts from scratch)."""
    steps_per_second: float
    """A cautious one-core throughput (env steps/s, updates included) for Snakemake's `runtime` resource."""
    description: str
    tables: tuple[TableSpec, ...] = ()
    """Per-run tables the algorithm writes whatever the task (aggregated with the task's own)."""
    scalars: tuple[str, ...] = ()
    """Per-run scalars the algorithm reports whatever the task (through RunContext.scalars)."""
    keeps_replay: bool = False
    """Whether its training loop leaves its replay buffer on the context (RunContext.replay) for an analysis of
    what training saw (Analysis.reads_replay): the loops of harness/algorithms/off_policy.py do."""

    env_wrapper: str | None = None
    """`module:function` with signature `f(settings: RunSettings, data: RunRecord | None) -> wrap(env) -> env`:
    what wraps the run's training and evaluation envs alike (the stacked LSP's frozen lower level)."""

    def load_train(self) -> Callable:
        return _load(self.entry_point)

    def load_env_wrapper(self, settings: RunSettings, data: RunRecord | None) -> Callable[[Any], Any] | None:
        return None if self.env_wrapper is None else _load(self.env_wrapper)(settings, data)


def _load(entry_point: str) -> Callable:
    module_name, function_name = entry_point.split(":")
    return getattr(importlib.import_module(module_name), function_name)


MODEL_FITS_TABLE = TableSpec(
    "model_fits", keys=("step",), values=("value_aware_error", "nll", "mean_std", "epochs", "mle_coefficient"),
)
"""mbac: one row per model refit, held-out scores under the agent's current soft value (the report's Fig. 3)."""

LSP_SCALARS = ("final_return_stochastic",)
"""lsp: its curve evaluates the best of 100 sampled actions by the critics (the authors' deterministic mode);
this is the final policy's own stochastic return, beside it."""

_SAMPLERS: list[tuple[str, type[Hyperparameters], str]] = [
    ("svgd_sampler", SVGDSamplerHyperparameters, "SVGD with its closed-form density (S2AC Eq. 10-11)."),
    ("sgld", SGLDHyperparameters, "Stochastic gradient Langevin dynamics."),
    ("dld", DLDHyperparameters, "Deterministic Langevin dynamics (gradient ascent on log p)."),
    ("hmc", HMCHyperparameters, "Hamiltonian Monte Carlo steps (fresh momentum, no accept/reject)."),
]
"""The entropy_estimation samplers: (name, hyperparameters, description)."""

ALGORITHMS: dict[str, Algorithm] = {
    a.name: a
    for a in [
        Algorithm(
            "sac", "rl", SACHyperparameters, "harness.algorithms.sac:train", True, 60.0,
            "Soft Actor-Critic (Haarnoja et al. 2018b), the harness's own implementation.", keeps_replay=True,
        ),
        Algorithm(
            "sb3_sac", "rl", SB3SACHyperparameters, "harness.algorithms.sb3_sac:train", False, 45.0,
            "Stable-Baselines3's SAC with the same hyperparameters, through the harness's runner.",
        ),
        Algorithm(
            "s2ac", "rl", S2ACHyperparameters, "harness.algorithms.s2ac:train", True, 8.0,
            "Stein Soft Actor-Critic (Messaoud et al. 2024): an SVGD sampler on exp(Q) as the policy.",
            keeps_replay=True,
        ),
        Algorithm(
            "mbac", "rl", MBACHyperparameters, "harness.algorithms.mbac:train", True, 10.0,
            "Value-aware model-based actor-critic (VAML report, Algorithm 1): SAC with model-sampled critic "
            "targets and an MLE / VAML dynamics model.",
            tables=(MODEL_FITS_TABLE,), keeps_replay=True,
        ),
        Algorithm(
            "lsp", "rl", LSPHyperparameters, "harness.algorithms.lsp:train", True, 60.0,
            "Latent space policy (Haarnoja et al. 2018a): a = tanh(RealNVP(h; s)), h ~ N(0, I), trained with SAC; "
            "fresh, continued from the claim's pretrained run, or with that run as behaviour policy.",
            scalars=LSP_SCALARS, keeps_replay=True,
        ),
        Algorithm(
            "lsp_stacked", "rl", StackedLSPHyperparameters, "harness.algorithms.lsp:train_stacked", True, 50.0,
            "A new LSP level on the env with the claim's pretrained LSP frozen inside it (its latent is the "
            "action): the LSP report's stacked two-level policy.",
            scalars=LSP_SCALARS, keeps_replay=True, env_wrapper="harness.algorithms.lsp:pretrained_lower_level",
        ),
        Algorithm(
            "vaml_snapshot_fit", "model_fit_on_runs", SnapshotFitHyperparameters,
            "harness.experiments.snapshot_models:run_study", False, 0.0,
            "Dynamics models (MLE / VAML / mixed, Eq. 10) fit on the snapshots of a SAC run, scored under its soft value.",
        ),
        *(
            Algorithm(name, "entropy_estimation", model, "harness.experiments.entropy:run_study", False, 0.0, text)
            for name, model, text in _SAMPLERS
        ),
        Algorithm(
            "vaml_model_fit", "model_learning", VAMLRealizabilityHyperparameters,
            "harness.experiments.vaml_realizability:run_study", False, 0.0,
            "Fit a realizable and an unrealizable Gaussian dynamics model by Eq. 10 (alpha x MLE + (1 - alpha) x VAML) "
            "on the VAML report's artificial environment and score their test value-aware error (Sec. 5.1).",
        ),
        Algorithm(
            "mc_q_learning", "tabular", TabularLemmaHyperparameters,
            "harness.experiments.tabular_lemma:run_study", False, 0.0,
            "First-visit Monte-Carlo Q-learning with pessimistic init from D episodes of the optimal policy, on random "
            "deterministic tabular MDPs, against the exact success probability and Lemma 1's bound (LSP report "
            "Sec. 3.5).",
        ),
    ]
}


def get_algorithm(name: str) -> Algorithm:
    try:
        return ALGORITHMS[name]
    except KeyError:
        raise KeyError(f"unknown algorithm {name!r}; known: {', '.join(sorted(ALGORITHMS))}") from None
