"""Hyperparameter models of every algorithm (torch-free, so claims validate and the DAG builds fast).

Every default cites its source; every departure from a paper is marked DEVIATION.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, model_validator

from harness.validation import FieldError

HAARNOJA = "Haarnoja et al. 2018b, 'Soft Actor-Critic Algorithms and Applications' (arXiv:1812.05905), Table 1"
SOFTLEARNING = "softlearning (the authors' code), examples/development/variants.py"


def _list_to_tuple(value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


# YAML has lists, not tuples; the items stay strictly typed.
IntTuple = Annotated[tuple[int, ...], BeforeValidator(_list_to_tuple)]
FloatPair = Annotated[tuple[float, float], BeforeValidator(_list_to_tuple)]
FloatTriple = Annotated[tuple[float, float, float], BeforeValidator(_list_to_tuple)]


class Hyperparameters(BaseModel):
    """Base: unknown keys are errors, types are strict (true is not 1), NaN/inf are refused, immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False, validate_default=True)


class SACHyperparameters(Hyperparameters):
    """Soft Actor-Critic with clipped double-Q and (by default) automatic temperature.

    Defaults are Haarnoja et al. 2018b. The S2AC authors' fixed-temperature baseline is the same model with
    `alpha: 0.2, learning_rate: 1e-3, batch_size: 100, update_every: 50, gradient_steps: 50`
    (the S2AC authors' code, SafaMessaoud/S2AC-Energy-Based-RL-with-Stein-Soft-Actor-Critic@07b7e7c:
    STAC/main.py:39-40, 47, 52-54 and STAC/core.py:297-300).
    """

    learning_rate: float = Field(3e-4, gt=0, description=f"Adam step size for actor, critics and alpha. {HAARNOJA}.")
    gamma: float = Field(0.99, gt=0, le=1, description=f"Discount. {HAARNOJA}.")
    tau: float = Field(0.005, gt=0, le=1, description=f"Polyak coefficient of the target critics. {HAARNOJA}.")
    batch_size: int = Field(256, ge=1, description=f"Minibatch size. {HAARNOJA}.")
    buffer_size: int = Field(1_000_000, ge=1, description=f"Replay capacity. {HAARNOJA}.")
    hidden_sizes: IntTuple = Field(
        (256, 256), min_length=1, description=f"Hidden layers of actor and each critic. {HAARNOJA}."
    )
    activation: Literal["relu", "elu", "tanh"] = Field("relu", description=f"Hidden nonlinearity. {HAARNOJA}.")
    alpha: Union[Literal["auto"], float] = Field(
        "auto",
        description=(
            "Temperature: 'auto' learns it towards `target_entropy` (Haarnoja et al. 2018b, Sec. 5); a number fixes "
            "it (0.2 is the S2AC authors' SpinningUp-style baseline)."
        ),
    )
    initial_alpha: float = Field(
        1.0, gt=0, description="Starting temperature when alpha is 'auto' (softlearning: log_alpha starts at 0)."
    )
    target_entropy: Union[Literal["auto"], float] = Field(
        "auto", description=f"Entropy target when alpha is 'auto'; 'auto' = -dim(A). {HAARNOJA}."
    )
    start_steps: int = Field(
        10_000,
        ge=0,
        description=(
            "Env steps with uniform-random actions before the policy acts. "
            f"{SOFTLEARNING}: n_initial_exploration_steps = 10 x max_path_length."
        ),
    )
    update_after: int = Field(
        1000, ge=0, description=f"Env steps before the first update. {SOFTLEARNING}: min_pool_size = max_path_length."
    )
    update_every: int = Field(1, ge=1, description=f"Env steps between update phases. {HAARNOJA} (1 step/update).")
    gradient_steps: int = Field(1, ge=1, description=f"Gradient steps per update phase. {HAARNOJA}.")
    log_std_bounds: FloatPair = Field(
        (-20.0, 2.0), description="Clamp of the policy's log std (softlearning and SB3: LOG_STD_MIN/MAX)."
    )

    @model_validator(mode="after")
    def _check(self) -> "SACHyperparameters":
        if isinstance(self.alpha, float) and self.alpha < 0:
            raise FieldError("alpha", "must be 'auto' or a number ≥ 0")
        lo, hi = self.log_std_bounds
        if not lo < hi:
            raise FieldError("log_std_bounds", "the lower bound must be below the upper bound")
        if any(h < 1 for h in self.hidden_sizes):
            raise FieldError("hidden_sizes", "every layer must have ≥ 1 unit")
        return self


class SB3SACHyperparameters(SACHyperparameters):
    """Stable-Baselines3's SAC driven with the same hyperparameters as the harness's SAC.

    SB3 has one `learning_starts` that is both the random-action phase and the update delay, so a claim must set
    `start_steps == update_after` for the two to be comparable.
    """

    @model_validator(mode="after")
    def _check_sb3(self) -> "SB3SACHyperparameters":
        if self.start_steps != self.update_after:
            raise FieldError(
                "update_after",
                f"must equal start_steps ({self.start_steps}): SB3 has one learning_starts for both",
            )
        if tuple(self.log_std_bounds) != (-20.0, 2.0):
            raise FieldError("log_std_bounds", "SB3 fixes them to (-20, 2)")
        return self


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


VAML = "The VAML report (Sec. 5, App. C) and the authors' code (0xangelo/daml-for-ac at d69471e)"
RAYLAB_NORMAL_PARAMS = "raylab 0.14.17 (the authors' library, pinned by daml-for-ac's poetry.lock), raylab/torch/nn/modules/dist_params.py"
VALUE_GAP_SCALE_SOURCE = ("0.5 as the authors' code (daml-for-ac vmac/policy/losses/vaml.py:38; their logged "
                          "value-aware error is the same halved loss), 1 as Eq. 8 and 9 print it.")
RAYLAB_FIXED_BOUNDS = ("raylab 0.14.17, raylab/policy/modules/model/stochastic/single.py:203-205 (fixed bounds filled "
                       "with -20 and 2)")


class ModelFitHyperparameters(Hyperparameters):
    """How a dynamics model is fit (harness/algorithms/dynamics_model.py); each VAML claim's study adds its data."""

    mle_coefficient: float = Field(
        1.0, ge=0, le=1, description=f"alpha of Eq. 10: 1 = MLE, 0 = VAML, 0.001 = 'regularized VAML'. {VAML}."
    )
    learning_rate: float = Field(1e-3, gt=0, description=f"Adam step size. {VAML}: Sec. 5.1 / 5.2, 1e-3.")
    weight_decay: float = Field(0.0, ge=0, description=f"Adam L2 penalty. {VAML}: none in Sec. 5.1 / 5.2.")
    batch_size: int = Field(128, ge=1, description=f"Minibatch size. {VAML}: 128.")
    max_epochs: int = Field(1000, ge=1, le=100_000, description=f"Epoch limit. {VAML}: 1000.")
    patience: int = Field(3, ge=1, description=f"Epochs without a validation decrease before stopping. {VAML}: 3 (Sec. 5.1).")
    vaml_samples: int = Field(10, ge=1, le=10_000, description=f"K, model samples per transition in Eq. 9. {VAML}: 10.")
    eval_samples: int = Field(
        10, ge=1, le=100_000, description="Model samples per test transition for the value-aware error (Eq. 8). "
        "The authors' test loss is the training loss, K = 10 (daml-for-ac experiments/models.py:69-78, "
        "experiments/experiment2.py:246-255); its sample mean inside the square adds c sum w^2 sigma^2 / K, so "
        "more samples score a lower error."
    )
    value_gap_scale: float = Field(
        0.5, gt=0, le=1, description=f"c in the VAML loss and the value-aware error, c (V(s') - mean_k V(s'_k))^2: "
        f"{VALUE_GAP_SCALE_SOURCE}"
    )
    log_scale_bounds: FloatPair = Field(
        (-20.0, 2.0), description=f"Soft bounds (min, max) of the model's log std. {RAYLAB_FIXED_BOUNDS}. (raylab "
        "calls them min/max_logvar but bounds the log std; learned bounds start at (-10, 0.5) there, "
        "dist_params.py:97-101.)"
    )
    learn_log_scale_bounds: bool = Field(
        False, description="Learn the bounds, with raylab's penalty 0.01 (sum max - sum min) (raylab 0.14.17, "
        "raylab/policy/losses/mle.py:23-46). The authors' scripts keep them fixed: daml-for-ac "
        "experiments/experiment2.py:274 (Sec. 5.1) and experiments/experiment1.py:93 (Sec. 5.2) set "
        "`fix_logvar_bounds = True`."
    )
    bounded: Literal["log_std", "log_variance"] = Field(
        "log_std", description=f"What the bounds hold: the log std, as raylab's NormalParams "
        f"({RAYLAB_NORMAL_PARAMS}:113-118), or the log-variance, as the report's Table 1 names them."
    )

    @model_validator(mode="after")
    def _check_bounds(self) -> "ModelFitHyperparameters":
        low, high = self.log_scale_bounds
        if not low < high:
            raise FieldError("log_scale_bounds", "the lower bound must be below the upper one")
        return self


class SnapshotFitHyperparameters(ModelFitHyperparameters):
    """A model fit on one training-run snapshot's replay, scored under that snapshot's soft value (Sec. 5.2)."""

    hidden_sizes: IntTuple = Field((32, 32), min_length=1, description=f"Model hidden layers (Swish). {VAML}: 32 x 32.")
    init: Literal["orthogonal", "glorot", "default"] = Field(
        "orthogonal", description=f"Model weight initialization. {VAML}: orthogonal (Sec. 5.2's models)."
    )
    patience: int = Field(
        10, ge=1, description=f"Epochs without a validation decrease before stopping. {VAML}: 10 (Sec. 5.2; "
        "daml-for-ac experiments/experiment1.py:187)."
    )
    plateau_window: int | None = Field(
        None, ge=1, le=10_000, description="Also stop, and count the fit as converged, once the best validation loss "
        "improved by less than `plateau_tolerance` (relative) over the last `plateau_window` epochs. Not in the "
        "authors' code (patience alone, up to 1000 epochs); a claim whose epoch cap is below what patience needs "
        "sets it, as a listed deviation."
    )
    plateau_tolerance: float = Field(
        0.01, gt=0, lt=1, description="Relative improvement of the best validation loss over `plateau_window` "
        "epochs below which a fit has converged."
    )
    split: FloatTriple = Field(
        (0.7, 0.2, 0.1), description=f"Train / validation / test fractions of the snapshot's replay. {VAML}: 70/20/10."
    )
    value_actions: int = Field(
        1, ge=1, le=1000, description="Policy samples per state in the soft value V(s) = E_pi[min Q_target - alpha "
        "log pi] while training (the report does not say; one reparameterized sample is the unbiased minimum)."
    )
    eval_value_actions: int = Field(
        1, ge=1, le=1000, description="Policy samples averaged in V(s') of the observed next state when scoring the "
        "value-aware error. The authors' test loss is the training loss, one sample (SoftValue with "
        "deterministic=False, daml-for-ac experiments/utils.py:98-108, experiments/experiment1.py:72-76); more "
        "keeps the policy's own noise out of the model's score."
    )

    @model_validator(mode="after")
    def _check_split(self) -> "SnapshotFitHyperparameters":
        if any(f <= 0 for f in self.split) or abs(sum(self.split) - 1.0) > 1e-9:
            raise FieldError("split", "three positive fractions summing to 1")
        return self


class VAMLRealizabilityHyperparameters(ModelFitHyperparameters):
    """One run of the realizable-vs-unrealizable study (harness/experiments/vaml_realizability.py)."""

    train_transitions: int = Field(
        50_000, ge=10, le=10_000_000, description=f"Transitions the models are fit on (holdout included). {VAML}: "
        "App. C, 50,000."
    )
    test_transitions: int = Field(
        1_000, ge=1, le=1_000_000, description=f"Transitions the fitted models are scored on. {VAML}: App. C, 1,000."
    )
    holdout_fraction: float = Field(
        0.2, gt=0, lt=1, description=f"Share of the training transitions held out for early stopping. {VAML}: App. C, 20%."
    )
    horizon: int = Field(
        200, ge=1, le=100_000, description=f"Steps per episode of the artificial environment. {VAML}: App. C, 200. "
        "(Its random residual dynamics blow states up over 200 steps; a shorter horizon is the knob a claim would "
        "turn, as a named deviation, to keep them bounded.)"
    )


VAML_TABLE = "VAML report, Table 1"
VAML_APPB = "VAML report, App. B"


class MBACHyperparameters(SACHyperparameters):
    """The value-aware model-based actor-critic (VAML report, Algorithm 1): SAC whose critic target averages
    over one-step model samples, with a dynamics model refit every `model_every` env steps.

    Inherited SAC fields keep Haarnoja et al.'s defaults where the report's Table 1 agrees (learning rate, gamma,
    tau = 1 - polyak 0.995, batch 256, 256x256 ReLU, initial alpha 1.0, target entropy -dim A, log std bounds
    [-20, 2], one env step and one gradient step per iteration); the rest are overridden here with their source.
    Table 1's "actor max/min logvar 2/-20" is read as SAC's log-std clamp (an interpretation, listed in the claim).
    """

    buffer_size: int = Field(100_000, ge=1, description=f"Replay capacity. {VAML_TABLE}: 1e5.")
    start_steps: int = Field(10_000, ge=0, description=f"Uniform-random env steps first. {VAML_APPB}: 10000.")
    update_after: int = Field(
        10_000, ge=2, description=f"Env steps before the first model fit and the first actor-critic update: the "
        f"critic target needs a model, first fit 'after the initial 10000 random uniform transitions'. {VAML_APPB}."
    )
    network_init: Literal["raylab", "glorot", "default"] = Field(
        "raylab", description="Actor and critic init. 'raylab', the authors' code (daml-for-ac "
        "experiments/experiment5.py:71, :78 through raylab 0.14.17's initialize_): Glorot-uniform hidden layers "
        "with the ReLU gain sqrt(2), zero biases, the critic's output layer PyTorch's default, the actor's mean "
        f"and log-std layers Glorot gain 1. 'glorot': {VAML_APPB}'s 'Glorot initialization with default "
        "parameters' on every layer (gain 1, zero biases). 'default': PyTorch's / SAC's init."
    )
    model_hidden_sizes: IntTuple = Field((128, 128), min_length=1, description=f"Model layers. {VAML_TABLE}.")
    model_init: Literal["glorot", "orthogonal", "default"] = Field(
        "glorot", description=f"Model encoder init (zero biases; the head is raylab's NormalParams, orthogonal gain "
        f"0.01). {VAML_APPB}; daml-for-ac experiments/experiment5.py:62 (`initializer = xavier_uniform`)."
    )
    model_log_scale_bounds: FloatPair = Field(
        (-20.0, 2.0), description=f"Soft bounds (min, max) of the model's log std. {VAML_TABLE} ('model max/min "
        f"logvar 2/-20'); {RAYLAB_FIXED_BOUNDS}, which bounds the log std."
    )
    model_learn_log_scale_bounds: bool = Field(
        False, description="Learn the model's bounds (with raylab's penalty). daml-for-ac "
        "experiments/experiment5.py:59 sets `fix_logvar_bounds = True`."
    )
    model_value_gap_scale: float = Field(
        0.5, gt=0, le=1, description=f"c of the model's VAML loss and logged value-aware error: {VALUE_GAP_SCALE_SOURCE}"
    )
    model_restore_best: bool = Field(
        True, description="Each refit ends with the weights of its best validation epoch, as raylab's model trainer "
        "(raylab 0.14.17, raylab/policy/model_based/lightning.py:226-229, :420-425); false keeps the last weights."
    )
    critic_actions: Literal["policy", "replay"] = Field(
        "policy", description="Actions at which the critic learns: fresh samples a ~ pi(s), as the authors' code "
        "(daml-for-ac experiments/experiment5.py:20 `old_actions: False`; raylab 0.14.17 "
        "raylab/policy/losses/dyna.py:110-123), or the replay's, as the report's Eq. 7 ((s, a) ~ D)."
    )
    model_bounded: Literal["log_std", "log_variance"] = Field(
        "log_std", description=f"What the model's bounds hold: the log std ({RAYLAB_NORMAL_PARAMS}:113-118) or, "
        "as Table 1 names them, the log-variance."
    )
    model_every: int = Field(200, ge=1, description=f"M: env steps between model refits. {VAML_TABLE}.")
    model_samples: int = Field(
        10, ge=1, le=1000, description=f"Model samples per transition in the critic target and in Eq. 9. {VAML_APPB} "
        "(critic target: 'we sample 10 future states'); daml-for-ac experiments/experiment5.py:19 (critic target and "
        "Eq. 9 alike)."
    )
    model_holdout_fraction: float = Field(
        0.2, gt=0, lt=1, description=f"Share of the replay held out at each refit for early stopping. {VAML_APPB}."
    )
    model_holdout_max: int = Field(5000, ge=1, description=f"At most this many held-out transitions. {VAML_APPB}.")
    model_first_max_epochs: int = Field(
        1000, ge=1, le=100_000, description=f"Epoch limit of the first fit. {VAML_APPB}."
    )
    model_max_epochs: int = Field(20, ge=1, le=100_000, description=f"Epoch limit of later refits. {VAML_APPB}.")
    model_max_steps: int = Field(200, ge=1, description=f"Gradient-step limit of later refits. {VAML_APPB}.")
    model_patience: int = Field(
        5, ge=1, description=f"Epochs without a validation decrease before stopping. {VAML_APPB}."
    )
    model_batch_size: int = Field(
        256, ge=1, description="Model minibatch. daml-for-ac experiments/experiment5.py:89 (256; Table 1's replay batch)."
    )
    model_learning_rate: float = Field(1e-4, gt=0, description=f"Model Adam step size. {VAML_TABLE}.")
    model_weight_decay: float = Field(1e-5, ge=0, description=f"Model L2 penalty (Adam weight_decay). {VAML_TABLE}.")
    mle_coefficient: float = Field(
        1.0, ge=0, le=1, description="alpha of Eq. 10 after the warm-up: 1 = MLE arm, 0.001 = regularized VAML "
        "(VAML report Sec. 5.3)."
    )
    mle_coefficient_schedule: Literal["constant", "linear_decay"] = Field(
        "constant", description="'linear_decay': alpha falls linearly from `mle_coefficient` (first refit after "
        "the warm-up) to 0 at `mle_coefficient_decay_end`, as the report's reg-VAML arm ('0.001, linearly "
        "decaying towards 0 throughout training', Sec. 5.3)."
    )
    mle_coefficient_decay_end: int | None = Field(
        60_000, ge=1, description="Env step at which the linear decay reaches 0: 60k whatever the task in the "
        "authors' code (daml-for-ac experiments/experiment5.py:13, :24, timesteps_total = 6e4); null: the run's "
        "last step (the report's 'throughout training')."
    )
    warmup_mle_coefficient: float = Field(
        1.0, ge=0, le=1, description="alpha of the first fit, on the random warm-up data before any critic "
        "update (daml-for-ac experiments/experiment5.py:24: the schedule is 1.0 until the warm-up ends; the critic is "
        "still untrained)."
    )
    diagnostic_samples: int = Field(
        10, ge=1, le=1000, description="Model samples per held-out transition for the logged value-aware error "
        "(Eq. 8). The report does not say; 10 as in training keeps each refit's diagnostic cheap."
    )

    @model_validator(mode="after")
    def _check_mbac(self) -> "MBACHyperparameters":
        if not self.model_log_scale_bounds[0] < self.model_log_scale_bounds[1]:
            raise FieldError("model_log_scale_bounds", "the lower bound must be below the upper one")
        if any(h < 1 for h in self.model_hidden_sizes):
            raise FieldError("model_hidden_sizes", "every layer must have ≥ 1 unit")
        return self


LSP_CODE = "haarnoja/sac@b23478e (the LSP authors' code), examples/mujoco_all_sac_real_nvp.py (renamed since)"
LSP_HIGH_LEVEL = ("the code's higher level, haarnoja/sac@8258e33 examples/mujoco_all_sac_lsp_hierarchy.py "
                  "(squash=False L320, action_prior 'normal' L51, scale_reward 3.0 L149, width, batch and tau L38-40)")
LSP_MAP_ACTION = ("haarnoja/sac@8258e33 sac/policies/latent_space_policy.py:29, 158-163 "
                  "(n_map_action_candidates=100, argmax of Q)")
LSP_REPORT = "the LSP report (10-708 Final Report, Investigating Max-Entropy Latent-Space Policies for HRL)"


class LSPHyperparameters(SACHyperparameters):
    """The latent space policy (Haarnoja et al. 2018a): a = tanh(f(h; s)), h ~ N(0, I), f a conditional RealNVP,
    trained with SAC's losses (harness/algorithms/lsp.py).

    Network and optimizer defaults are the authors' code's; the update rule is the harness's SAC (twin clipped
    critics and no separate V network, Haarnoja et al. 2018b), as the report states it follows SAC: DEVIATION
    from the code's SAC v1 (one Q and a V network). The code's fixed reward scale (Ant 10, Humanoid 3, i.e. a
    temperature of 0.1 / 0.33) is replaced by SAC's learned temperature so that one claim serves both tasks:
    DEVIATION; a claim sets `alpha: 0.1` for the code's Ant value.

    One algorithm serves the three one-level arms of the report's Sec. 4.2: a fresh policy (the low level, which
    the claim's data condition pretrains), the same policy continued from the pretrained run
    (`initialize_from_pretrained`), and the report's baseline, a fresh policy whose first `behaviour_steps`
    steps act, episode by episode, with the pretrained policy with probability `behaviour_probability`.
    """

    learning_rate: float = Field(3e-4, gt=0, description=f"Adam step size. {LSP_CODE}: lr = policy_lr = 3e-4.")
    tau: float = Field(0.01, gt=0, le=1, description=f"Polyak coefficient. {LSP_CODE}: tau = 1e-2.")
    batch_size: int = Field(128, ge=1, description=f"Minibatch size. {LSP_CODE}: batch_size = 128.")
    hidden_sizes: IntTuple = Field(
        (128, 128), min_length=1, description=f"Critic hidden layers. {LSP_CODE}: layer_size M = 128, [M, M]."
    )
    embedding_sizes: IntTuple = Field(
        (128, 128), min_length=1, description=f"State embedding MLP before its 2|A|-wide ReLU output (the "
        f"condition of every coupling). {LSP_CODE}: preprocessing_hidden_sizes (128, 128, 2|A|), output ReLU."
    )
    coupling_layers: int = Field(2, ge=1, le=16, description=f"RealNVP coupling layers. {LSP_CODE}: 2.")
    coupling_hidden_sizes: IntTuple | None = Field(
        None, description=f"Hidden layers (tanh) of each coupling's scale and shift nets; None = one layer of |A| "
        f"units. {LSP_CODE}: policy_s_t_layers 1, policy_s_t_units = |A|."
    )
    squash: bool = Field(True, description="a = tanh(f(h; s)), as the code's RealNVPPolicy(squash=True).")
    action_prior: Literal["uniform", "normal"] = Field(
        "uniform", description=f"The max-ent objective's action prior: 'uniform' (plain entropy) for an env's "
        f"bounded actions; 'normal' for a higher level whose actions are latents h ~ N(0, I) ({LSP_HIGH_LEVEL})."
    )
    identity_init: bool = Field(
        False, description=f"Start the flow as the identity (last layers of g and t zero): a higher level then "
        f"acts exactly as the level below. {LSP_REPORT}, Sec. 3.3 ('initialize the parameters of g and t to be "
        "all close to 0')."
    )
    deterministic_candidates: int = Field(
        100, ge=1, le=10_000, description=f"Evaluation action: of this many latent samples, the one the critics "
        f"rate highest. {LSP_MAP_ACTION}."
    )
    initialize_from_pretrained: bool = Field(
        False, description="Start from the data condition's final agent (networks, optimizers, temperature) and "
        "replay, and keep training: the 'continued one-level' arm. No random-action phase (the replay is full)."
    )
    behaviour_probability: float = Field(
        0.5, ge=0, le=1, description=f"Per-episode probability of acting with the pretrained policy during the "
        f"behaviour phase. Not stated in {LSP_REPORT} (Sec. 4.2 'sample a Bernoulli random variable'): 0.5 is a "
        "harness choice, a claim parameter."
    )
    behaviour_steps: int = Field(
        0, ge=0, description=f"Length of the behaviour phase in env steps (0: no behaviour policy). {LSP_REPORT}, "
        "Sec. 4.2: 1M. Its episodes replace the random-action phase."
    )

    @property
    def reads_pretrained(self) -> bool:
        """Whether a run needs the claim's data condition (the pretrained policy)."""
        return self.initialize_from_pretrained or self.behaviour_steps > 0

    @model_validator(mode="after")
    def _check_lsp(self) -> "LSPHyperparameters":
        if self.action_prior == "normal" and self.alpha == "auto":
            raise FieldError("alpha", "must be a number with a normal action prior (the entropy target of 'auto' "
                             "has no meaning for a KL to the prior)")
        if self.initialize_from_pretrained and self.behaviour_steps > 0:
            raise FieldError("behaviour_steps", "a continued policy has no behaviour phase (choose one arm)")
        if any(h < 1 for h in self.embedding_sizes + (self.coupling_hidden_sizes or ())):
            raise FieldError("embedding_sizes", "every layer must have ≥ 1 unit")
        return self


class StackedLSPHyperparameters(LSPHyperparameters):
    """A new LSP level trained on the env with the data condition's final policy frozen inside it: its action is
    the low level's latent h (the report's Sec. 3.3, harness/envs/latent_action.py).

    Defaults: the code's high level (haarnoja/sac@8258e33 examples/mujoco_all_sac_lsp_hierarchy.py:38-40, 51,
    149, 320: no squashing, normal action prior, width 128, batch 128, tau 0.01, reward scale 3 = a temperature
    of 1/3), started as the identity so that it first acts exactly as the low level; for the same reason it has
    no random-action phase."""

    squash: bool = Field(False, description=f"No tanh: latents are unbounded. {LSP_HIGH_LEVEL}.")
    action_prior: Literal["uniform", "normal"] = Field(
        "normal", description=f"The latents' own prior N(0, I). {LSP_HIGH_LEVEL}."
    )
    alpha: Union[Literal["auto"], float] = Field(
        1.0 / 3.0, description=f"Fixed temperature 1/3 = the code's reward scale 3 for a high level ({LSP_HIGH_LEVEL})."
    )
    identity_init: bool = Field(True, description=f"Start as the identity. {LSP_REPORT}, Sec. 3.3.")
    start_steps: int = Field(
        0, ge=0, description="No uniform-random phase: the identity-initialized level already acts as the "
        "pretrained low level (uniform latents in [-1, 1] would be a worse, narrower exploration)."
    )

    @property
    def reads_pretrained(self) -> bool:
        return True

    @model_validator(mode="after")
    def _check_stacked(self) -> "StackedLSPHyperparameters":
        if self.initialize_from_pretrained or self.behaviour_steps > 0:
            raise FieldError("initialize_from_pretrained", "a stacked level is always fresh and acts itself")
        return self


LSP_LEMMA = "the latent-space-policy report, Sec. 3.5.2, Lemma 1"


class TabularLemmaHyperparameters(Hyperparameters):
    """One run of the tabular-lemma study (harness/experiments/tabular_lemma.py): `mdps` random deterministic MDPs,
    on each the exact and the empirical success probability of Monte-Carlo Q-learning for every D in `episodes`."""

    n_states: int = Field(
        8, ge=2, le=16, description=f"N, states of the `tabular-random-mdp` task. {LSP_LEMMA} leaves N free; harness "
        "choice: small enough that inclusion-exclusion over the reachable states (2^|reachable| subsets) is exact."
    )
    layer_width: int = Field(
        2, ge=1, le=8, description="States per time step of the `tabular-time-indexed` task (N = horizon x width). "
        "Harness choice (not in the report): a no-revisit MDP, where Eq. 13's p(s) is a probability."
    )
    n_actions: int = Field(3, ge=2, le=16, description=f"M, actions. {LSP_LEMMA} leaves M free; harness choice.")
    n_start_states: int = Field(
        2, ge=1, le=16, description="k, the support of rho0 (a Dirichlet(1) over k random states). The report leaves "
        "rho0 free; harness choice: a small support leaves states that pi* never reaches, which the lemma counts."
    )
    horizon: int = Field(
        8, ge=1, le=64, description=f"T, actions per episode (decisions at t = 0..T-1). {LSP_LEMMA} leaves T free; "
        "harness choice: several times the cycle length of a random 8-state map, so cycle states are revisited."
    )
    gamma: float = Field(
        0.95, ge=0, lt=1, description=f"Discount of pi* (value iteration) and of the Monte-Carlo returns. {LSP_LEMMA}: "
        "gamma in [0, 1]; harness choice 0.95 (< 1, so the discounted pi* is unique and stationary)."
    )
    reward_bound: float = Field(
        1.0, gt=0, description=f"R: rewards are uniform in [-R, R] ({LSP_LEMMA}: |r| <= R); the value is a harness "
        "choice and changes nothing but the scale of Q."
    )
    episodes: IntTuple = Field(
        (1, 2, 3, 4, 5, 6, 8, 10, 15, 20), min_length=1, description="The D sweep: episodes of pi* that Q is learned "
        "from (odd and even D, since (1 - p)^D flips sign with D's parity where p > 1). Harness choice."
    )
    mdps: int = Field(50, ge=1, le=100_000, description="Random MDPs per run (every scalar is a mean over them).")
    trials: int = Field(
        2000, ge=1, le=1_000_000, description="Independent learning runs per MDP for the empirical success rate "
        "(standard error <= 0.5 / sqrt(trials)). Harness choice."
    )

    @model_validator(mode="after")
    def _check_tabular(self) -> "TabularLemmaHyperparameters":
        if any(d < 1 for d in self.episodes) or list(self.episodes) != sorted(set(self.episodes)):
            raise FieldError("episodes", "strictly increasing positive episode counts")
        if self.n_start_states > min(self.n_states, self.layer_width):
            raise FieldError("n_start_states", "at most n_states and layer_width (start states are distinct)")
        return self
