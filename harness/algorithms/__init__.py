"""The registry of algorithms a claim may name (torch-free: the training code is imported only to run)."""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Callable

from harness.hyperparameters import Hyperparameters, SACHyperparameters, SB3SACHyperparameters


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

    def load_train(self) -> Callable:
        module_name, function_name = self.entry_point.split(":")
        return getattr(importlib.import_module(module_name), function_name)


ALGORITHMS: dict[str, Algorithm] = {
    a.name: a
    for a in [
        Algorithm(
            "sac", "rl", SACHyperparameters, "harness.algorithms.sac:train", True, 60.0,
            "Soft Actor-Critic (Haarnoja et al. 2018b), the harness's own implementation.",
        ),
        Algorithm(
            "sb3_sac", "rl", SB3SACHyperparameters, "harness.algorithms.sb3_sac:train", False, 45.0,
            "Stable-Baselines3's SAC with the same hyperparameters, through the harness's runner.",
        ),
    ]
}


def get_algorithm(name: str) -> Algorithm:
    try:
        return ALGORITHMS[name]
    except KeyError:
        raise KeyError(f"unknown algorithm {name!r}; known: {', '.join(sorted(ALGORITHMS))}") from None
