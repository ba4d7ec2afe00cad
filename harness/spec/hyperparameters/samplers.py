"""The entropy-estimation samplers' hyperparameters (SVGD, SGLD, DLD, HMC), each default cited."""

from __future__ import annotations

from typing import Literal, Union

from pydantic import Field

from harness.spec.hyperparameters.base import Hyperparameters
from harness.spec.hyperparameters.s2ac import A2


class SamplerHyperparameters(Hyperparameters):
    """A particle sampler of the entropy study (harness/experiments/entropy.py); a study's setting may fix
    the particles, steps or kernel sigma itself (the sweeps)."""

    particles: int = Field(20, ge=1, le=100_000, description=f"Particles. {A2}.")
    step_size: float = Field(0.5, gt=0, description=f"Step size epsilon. {A2}.")
    steps: int = Field(20, ge=0, le=100_000, description=f"Steps from the wide initialization N(0, 6 I). {A2}: SGLD/DLD 20.")
    far_steps: int = Field(20, ge=0, le=100_000, description="Steps from the far initialization N(4, 0.2 I).")


class SVGDSamplerHyperparameters(SamplerHyperparameters):
    steps: int = Field(30, ge=0, le=100_000, description=f"SVGD steps from N(0, 6 I). {A2}.")
    far_steps: int = Field(100, ge=0, le=100_000, description=f"SVGD steps from N(4, 0.2 I). {A2}.")
    bandwidth: Union[Literal["authors", "median"], float] = Field(
        "authors", description="RBF bandwidth rule (harness/algorithms/svgd.py); the kernel-sigma sweep fixes sigma."
    )
    headline_estimator: Literal["authors", "mean_field", "jacobian", "exact"] = Field(
        "authors", description="The estimate behind the per-run scalars (all four are in the table): the authors' "
        "closed form, as the paper reports."
    )


class SGLDHyperparameters(SamplerHyperparameters):
    noise_variance: float = Field(
        0.05, gt=0, description="x <- x + eps grad log p + 2 sqrt(eps) xi, xi ~ N(0, v I): v = 0.05 in the authors' "
        "ToyExperiments notebook (its LD update)."
    )


class DLDHyperparameters(SamplerHyperparameters):
    """Deterministic Langevin dynamics: x <- x + eps grad log p(x) (the notebook's LD without noise)."""


class HMCHyperparameters(SamplerHyperparameters):
    steps: int = Field(15, ge=0, le=100_000, description=f"HMC steps from N(0, 6 I). {A2}: 15.")
    far_steps: int = Field(15, ge=0, le=100_000, description="HMC steps from N(4, 0.2 I) (as from the wide one).")
    momentum_std: float = Field(1.0, gt=0, description="Fresh momentum v ~ N(0, s^2 I) at every step.")
