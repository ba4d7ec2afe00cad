"""The registry of algorithms a claim may name (torch-free: the training code, harness/algorithms/ and
harness/experiments/, is imported only to run, by its `module:function` entry point)."""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

from harness.spec.hyperparameters import (
    DLDHyperparameters, HMCHyperparameters, Hyperparameters, LSPHyperparameters, MBACHyperparameters,
    S2ACHyperparameters, StackedLSPHyperparameters,
    SACHyperparameters, SB3SACHyperparameters, SGLDHyperparameters, SnapshotFitHyperparameters,
    SVGDSamplerHyperparameters, TabularLemmaHyperparameters, VAMLRealizabilityHyperparameters,
)
from harness.spec.tasks import TableSpec

if TYPE_CHECKING:  # the registry stays torch-free
    from harness.spec.run_files import RunRecord
    from harness.run.context import RunSettings


@dataclass(frozen=True, kw_only=True)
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

    pretrains_for_others: bool = False
    """Whether its runs may be an rl claim's data condition, the trained policy other conditions continue or build
    on (a fresh run of it: its hyperparameters must not themselves read a pretrained policy)."""
    snapshots_for_fits: bool = False
    """Whether its runs may be a model_fit_on_runs claim's data condition: its snapshots hold the soft
    actor-critic networks the fits are scored under (harness/experiments/snapshot_models.py)."""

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
            name="sac", kind="rl", hyperparameters=SACHyperparameters, entry_point="harness.algorithms.sac:train",
            resumable=True, steps_per_second=60.0,
            description="Soft Actor-Critic (Haarnoja et al. 2018b), the harness's own implementation.",
            keeps_replay=True, snapshots_for_fits=True,
        ),
        Algorithm(
            name="sb3_sac", kind="rl", hyperparameters=SB3SACHyperparameters,
            entry_point="harness.algorithms.sb3_sac:train", resumable=False, steps_per_second=45.0,
            description="Stable-Baselines3's SAC with the same hyperparameters, through the harness's runner.",
        ),
        Algorithm(
            name="s2ac", kind="rl", hyperparameters=S2ACHyperparameters, entry_point="harness.algorithms.s2ac:train",
            resumable=True, steps_per_second=8.0,
            description="Stein Soft Actor-Critic (Messaoud et al. 2024): an SVGD sampler on exp(Q) as the policy.",
            keeps_replay=True,
        ),
        Algorithm(
            name="mbac", kind="rl", hyperparameters=MBACHyperparameters, entry_point="harness.algorithms.mbac:train",
            resumable=True, steps_per_second=10.0,
            description="Value-aware model-based actor-critic (VAML report, Algorithm 1): SAC with model-sampled "
                        "critic targets and an MLE / VAML dynamics model.",
            tables=(MODEL_FITS_TABLE,), keeps_replay=True,
        ),
        Algorithm(
            name="lsp", kind="rl", hyperparameters=LSPHyperparameters, entry_point="harness.algorithms.lsp:train",
            resumable=True, steps_per_second=60.0,
            description="Latent space policy (Haarnoja et al. 2018a): a = tanh(RealNVP(h; s)), h ~ N(0, I), trained "
                        "with SAC; fresh, continued from the claim's pretrained run, or with that run as behaviour "
                        "policy.",
            scalars=LSP_SCALARS, keeps_replay=True, pretrains_for_others=True,
        ),
        Algorithm(
            name="lsp_stacked", kind="rl", hyperparameters=StackedLSPHyperparameters,
            entry_point="harness.algorithms.lsp:train_stacked", resumable=True, steps_per_second=50.0,
            description="A new LSP level on the env with the claim's pretrained LSP frozen inside it (its latent is "
                        "the action): the LSP report's stacked two-level policy.",
            scalars=LSP_SCALARS, keeps_replay=True, env_wrapper="harness.algorithms.lsp:pretrained_lower_level",
        ),
        Algorithm(
            name="vaml_snapshot_fit", kind="model_fit_on_runs", hyperparameters=SnapshotFitHyperparameters,
            entry_point="harness.experiments.snapshot_models:run_study", resumable=False, steps_per_second=0.0,
            description="Dynamics models (MLE / VAML / mixed, Eq. 10) fit on the snapshots of a SAC run, scored under "
                        "its soft value.",
        ),
        *(
            Algorithm(name=name, kind="entropy_estimation", hyperparameters=model,
                      entry_point="harness.experiments.entropy:run_study", resumable=False, steps_per_second=0.0,
                      description=text)
            for name, model, text in _SAMPLERS
        ),
        Algorithm(
            name="vaml_model_fit", kind="model_learning", hyperparameters=VAMLRealizabilityHyperparameters,
            entry_point="harness.experiments.vaml_realizability:run_study", resumable=False, steps_per_second=0.0,
            description="Fit a realizable and an unrealizable Gaussian dynamics model by Eq. 10 (alpha x MLE + (1 - "
                        "alpha) x VAML) on the VAML report's artificial environment and score their test value-aware "
                        "error (Sec. 5.1).",
        ),
        Algorithm(
            name="mc_q_learning", kind="tabular", hyperparameters=TabularLemmaHyperparameters,
            entry_point="harness.experiments.tabular_lemma:run_study", resumable=False, steps_per_second=0.0,
            description="First-visit Monte-Carlo Q-learning with pessimistic init from D episodes of the optimal "
                        "policy, on random deterministic tabular MDPs, against the exact success probability and Lemma"
                        " 1's bound (LSP report Sec. 3.5).",
        ),
    ]
}


def get_algorithm(name: str) -> Algorithm:
    try:
        return ALGORITHMS[name]
    except KeyError:
        raise KeyError(f"unknown algorithm {name!r}; known: {', '.join(sorted(ALGORITHMS))}") from None
