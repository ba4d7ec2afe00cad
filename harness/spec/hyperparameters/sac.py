"""SAC's hyperparameters (the harness's and Stable-Baselines3's), each default cited."""

from __future__ import annotations

from typing import Literal, Union

from pydantic import Field, model_validator

from harness.spec.field_error import FieldError
from harness.spec.hyperparameters.base import HAARNOJA, SOFTLEARNING, IntTuple, FloatPair, Hyperparameters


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
