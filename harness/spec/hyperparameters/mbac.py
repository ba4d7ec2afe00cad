"""The VAML model-based actor-critic's hyperparameters, each default cited."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from harness.spec.field_error import FieldError
from harness.spec.hyperparameters.base import IntTuple, FloatPair
from harness.spec.hyperparameters.sac import SACHyperparameters
from harness.spec.hyperparameters.model_fits import RAYLAB_NORMAL_PARAMS, VALUE_GAP_SCALE_SOURCE, RAYLAB_FIXED_BOUNDS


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
