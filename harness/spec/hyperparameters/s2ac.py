"""S2AC's hyperparameters, each default cited."""

from __future__ import annotations

from typing import Literal, Union

from pydantic import Field, model_validator

from harness.spec.field_error import FieldError
from harness.spec.hyperparameters.base import IntTuple, FloatPair, Hyperparameters

S2AC_REPO = "SafaMessaoud/S2AC-Energy-Based-RL-with-Stein-Soft-Actor-Critic@07b7e7c"
S2AC_CODE = f"the S2AC authors' code defaults ({S2AC_REPO}, STAC/main.py:31-64)"
S2AC_TRACE = f"the S2AC code's estimator: {S2AC_REPO} STAC/actors/actor_svgd.py:77-78"
S2AC_FIXED_Q0 = ("the S2AC code's svgd_sigma_p0 = 0.5 (STAC/main.py:62), a variance in its log-density "
                 "(STAC/actors/actor_svgd.py:134; it samples with 0.5 as the std, L34: the harness uses the variance "
                 "consistently)")


class S2ACHyperparameters(Hyperparameters):
    """Stein Soft Actor-Critic (Messaoud et al., ICLR 2024): an SVGD sampler on exp(Q) as the policy.

    Defaults are the authors' public code (the paper's hyperparameter table was not available); where the code
    and the paper's equations differ, a switch keeps both and the default is the code's.
    """

    learning_rate: float = Field(1e-3, gt=0, description=f"Adam step size, actor and critic. {S2AC_CODE}.")
    gamma: float = Field(0.99, gt=0, le=1, description=f"Discount. {S2AC_CODE}.")
    tau: float = Field(0.005, gt=0, le=1, description=f"Polyak coefficient (code: polyak 0.995). {S2AC_CODE}.")
    batch_size: int = Field(100, ge=1, description=f"Minibatch size. {S2AC_CODE}.")
    buffer_size: int = Field(1_000_000, ge=1, description=f"Replay capacity. {S2AC_CODE}.")
    critic_hidden_sizes: IntTuple = Field((256, 256), min_length=1, description=f"Each critic's layers. {S2AC_CODE}.")
    critic_activation: Literal["relu", "elu", "tanh"] = Field("elu", description=f"Critic nonlinearity. {S2AC_CODE}.")
    alpha: Union[Literal["auto"], float] = Field(
        0.2, description=f"Entropy temperature: fixed 0.2 in {S2AC_CODE}; 'auto' learns it as in SAC."
    )
    initial_alpha: float = Field(1.0, gt=0, description="Starting temperature when alpha is 'auto' (as SAC).")
    target_entropy: Union[Literal["auto"], float] = Field(
        "auto", description="Entropy target when alpha is 'auto'; 'auto' = -dim(A) (as SAC)."
    )
    start_steps: int = Field(10_000, ge=0, description=f"Uniform-random env steps first. {S2AC_CODE}.")
    update_after: int = Field(1000, ge=0, description=f"Env steps before the first update. {S2AC_CODE}.")
    update_every: int = Field(50, ge=1, description=f"Env steps between update phases. {S2AC_CODE}.")
    gradient_steps: int = Field(50, ge=1, description=f"Gradient steps per update phase. {S2AC_CODE}.")
    n_particles: int = Field(10, ge=2, le=1000, description=f"SVGD particles per state (m). {S2AC_CODE}.")
    svgd_steps: int = Field(
        3, ge=0, le=100, description="SVGD steps (L): 3 in the authors' MuJoCo README (code default 5; Multi-goal 10)."
    )
    svgd_step_size: float = Field(0.1, gt=0, description=f"SVGD step size (epsilon). {S2AC_CODE}.")
    bandwidth: Union[Literal["authors", "median"], float] = Field(
        "authors", description="RBF bandwidth: 'authors' = (mean squared distance / 2) / (2 log(m+1)) (the code's); "
        "'median' = the median heuristic; a number fixes sigma."
    )
    divergence_estimator: Literal["authors", "mean_field", "jacobian"] = Field(
        "authors", description=f"Trace estimator of the log-density update (harness/algorithms/svgd.py). {S2AC_TRACE}: "
        "the MuJoCo runs use the authors' (j != i, over m - 1)."
    )
    initial_distribution: Literal["parametrized", "fixed"] = Field(
        "parametrized", description="q0 = N(mu(s), sigma(s)) learned (S2AC(phi, theta)) or fixed N(0, v I) (S2AC(phi))."
    )
    fixed_initial_variance: float = Field(0.5, gt=0, description=f"v of the fixed q0 = N(0, v I). {S2AC_FIXED_Q0}.")
    q0_hidden_sizes: IntTuple = Field((256, 256, 256), min_length=1, description=f"q0 network layers. {S2AC_CODE}.")
    q0_activation: Literal["relu", "elu", "tanh"] = Field("elu", description=f"q0 nonlinearity. {S2AC_CODE}.")
    q0_log_std_bounds: FloatPair = Field((-20.0, 2.0), description=f"Clamp of q0's log std. {S2AC_CODE}.")
    q0_std_bounds: FloatPair = Field((0.1, 1.0), description=f"Clamp of q0's std after exp. {S2AC_CODE}.")
    constraint_sigmas: float = Field(
        3.0, gt=0, description="Initial particles lie within mu +- 3 sigma (Eq. 9), by resampling, not truncation."
    )
    candidates_per_particle: int = Field(
        3, ge=1, le=1000, description="Candidates drawn per particle before resampling rows short of m. DEVIATION: "
        "the code draws 2000 per state; 3 m already leave P(inside) = 0.9973^d of each (protocol)."
    )
    score_temperature: Literal["none", "alpha"] = Field(
        "none", description="SVGD target exp(Q) ('none', the code) or exp(Q / alpha) ('alpha', the paper's text)."
    )
    score_input: Literal["pre_tanh", "action"] = Field(
        "pre_tanh", description="Q is evaluated on the pre-tanh particle u ('pre_tanh', the code) or on tanh(u)."
    )
    train_action: Literal["random", "softmax", "max"] = Field(
        "random", description=f"Which particle acts during training: a uniformly random one. {S2AC_CODE}."
    )
    eval_action: Literal["softmax", "max"] = Field(
        "max", description="Which particle acts in evaluation: the max-Q one, or one drawn with p ~ exp(Q - max Q) "
        "(the code evaluates both)."
    )
    amortized: bool = Field(False, description="Also train f(s, xi) along the Stein direction and act with it in "
                            "evaluation (amortized S2AC, the paper's Sec. 3.4 / Alg. 2).")
    amortized_hidden_sizes: IntTuple = Field((256, 256), min_length=1, description="f(s, xi) layers (as q0).")

    @model_validator(mode="after")
    def _check(self) -> "S2ACHyperparameters":
        if isinstance(self.alpha, float) and self.alpha < 0:
            raise FieldError("alpha", "must be 'auto' or a number ≥ 0")
        if isinstance(self.bandwidth, float) and self.bandwidth <= 0:
            raise FieldError("bandwidth", "a fixed sigma must be > 0")
        for name in ("q0_log_std_bounds", "q0_std_bounds"):
            low, high = getattr(self, name)
            if not low < high:
                raise FieldError(name, "the lower bound must be below the upper bound")
        return self


A2 = (f"S2AC Sec. 4.1 / Fig. 4 and the authors' ToyExperiments.ipynb ({S2AC_REPO}: lr = 0.5, "
      "num_particles = 20, num_steps = [30, 20, 15], sigma_init = 6)")
