"""Dynamics-model fits' hyperparameters (on a SAC run's snapshots; on the artificial environment), each
default cited."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from harness.spec.field_error import FieldError
from harness.spec.hyperparameters.base import IntTuple, FloatPair, FloatTriple, Hyperparameters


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
