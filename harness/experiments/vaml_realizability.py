"""The VAML report's realizable-vs-unrealizable study (Sec. 5.1, Fig. 1, App. C): one (MLE coefficient, h, seed).

On the artificial environment of width h (harness/envs/artificial.py), two models are fit by Eq. 10 with the
condition's MLE coefficient on the same training transitions: a realizable one (the true architecture, two hidden
layers of h, another init) and an unrealizable one (one hidden layer of h). Each is scored on the test transitions:
value-aware error (Eq. 8) by the authors' K-sample estimator and with its bias removed, NLL and mean predicted std;
the true dynamics are scored too (under the unbiased estimator they are the floor in expectation: their error is the
irreducible noise term; under the authors' a model predicting less noise than the truth can score below it). Whether the unrealizable model really fits worse is measured
(`nll_gap`), not assumed.
"""

from __future__ import annotations

import copy
import math
import time

import torch

from harness.algorithms.dynamics_model import (
    FitConfig, GaussianDynamicsModel, ModelScores, ModelTransitions, fit_model, score_model, split,
)
from harness.envs.artificial import ACT_DIM, OBS_DIM, collect, make_artificial_environment, true_hidden_sizes
from harness.spec.hyperparameters import VAMLRealizabilityHyperparameters
from harness.run.context import StudyContext
from harness.run.seeding import derive_seed

TASK_PREFIX = "vaml-artificial-h"
MODELS = ("realizable", "unrealizable")
LOG_EVERY_S = 30.0


def width_of(task: str) -> int:
    """`vaml-artificial-h512` -> 512."""
    if not task.startswith(TASK_PREFIX):
        raise ValueError(f"{task!r} is not a VAML artificial-environment task ({TASK_PREFIX}<h>)")
    return int(task[len(TASK_PREFIX):])


def model_hidden_sizes(width: int, model: str) -> tuple[int, ...]:
    """Realizable: the true architecture; unrealizable: one hidden layer fewer (Sec. 5.1)."""
    sizes = true_hidden_sizes(width)
    return sizes if model == "realizable" else sizes[:-1]


def make_model(seed: int, width: int, model: str, hp: VAMLRealizabilityHyperparameters) -> GaussianDynamicsModel:
    """A fresh model whose init depends on (seed, h, model) only: every condition starts from the same weights,
    so the arms of one seed are paired (the authors' script resets one initial state only across its data sizes,
    daml-for-ac experiments/experiment2.py:342-354; each of its arms draws its own)."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(derive_seed(seed, "vaml-model", width, MODELS.index(model)))
        return GaussianDynamicsModel(OBS_DIM, ACT_DIM, model_hidden_sizes(width, model), hp.log_scale_bounds,
                                     hp.learn_log_scale_bounds, bounded=hp.bounded)


def fit_config(hp: VAMLRealizabilityHyperparameters) -> FitConfig:
    return FitConfig(mle_coefficient=hp.mle_coefficient, learning_rate=hp.learning_rate,
                     weight_decay=hp.weight_decay, batch_size=hp.batch_size, max_epochs=hp.max_epochs,
                     patience=hp.patience, samples=hp.vaml_samples, value_gap_scale=hp.value_gap_scale)


def _score(model: GaussianDynamicsModel, value, test: ModelTransitions, hp: VAMLRealizabilityHyperparameters,
           seed: int, width: int) -> ModelScores:
    """Test scores in float64 (blown-up states square past float32's range); one evaluation stream per (seed, h),
    so every model is scored with the same draws."""
    generator = torch.Generator().manual_seed(derive_seed(seed, "vaml-eval", width))
    as_double = ModelTransitions(*(x.double() for x in test))
    return score_model(copy.deepcopy(model).double(), copy.deepcopy(value).double(), as_double, hp.eval_samples,
                       generator, value_gap_scale=hp.value_gap_scale)


MAGNITUDE_STEPS = (1, 20)
"""Steps whose mean |s| a run reports besides the last one (is the random walk bounded?)."""


def state_magnitudes(magnitude: torch.Tensor) -> dict[str, float]:
    """Mean |s| after steps 1 and 20 and after the last step (`magnitude[t]` is after step t + 1)."""
    found = {f"mean_abs_state_step_{t}": float(magnitude[min(t, len(magnitude)) - 1]) for t in MAGNITUDE_STEPS}
    return {**found, "mean_abs_state_last_step": float(magnitude[-1])}


def run_study(ctx: StudyContext, hp: VAMLRealizabilityHyperparameters) -> dict[str, float]:
    width = width_of(ctx.task)
    env = make_artificial_environment(ctx.seed, width, hp.bounded)
    train_pool, test, magnitude = collect(env, hp.train_transitions, hp.test_transitions, hp.horizon)
    train, validation = split(train_pool, (1 - hp.holdout_fraction, hp.holdout_fraction),
                              torch.Generator().manual_seed(derive_seed(ctx.seed, "vaml-holdout", width)))
    ctx.log.info("h=%d: %d train, %d validation, %d test transitions; mean |s| at the last step %.3g",
                 width, len(train), len(validation), len(test), float(magnitude[-1]))
    truth = _score(env.dynamics, env.value, test, hp, ctx.seed, width)
    scalars: dict[str, float] = {
        "value_aware_error_true": truth.value_aware_error, "nll_true": truth.nll, "mean_std_true": truth.mean_std,
        "value_aware_error_unbiased_true": truth.value_aware_error_unbiased,
        **state_magnitudes(magnitude),
    }
    config = fit_config(hp)
    for model_name in MODELS:
        model = make_model(ctx.seed, width, model_name, hp)
        generator = torch.Generator().manual_seed(derive_seed(ctx.seed, "vaml-fit", width, MODELS.index(model_name)))
        started, last_log = time.perf_counter(), [time.perf_counter()]

        def log_epoch(epoch: int, loss: float, model_name: str = model_name) -> None:
            now = time.perf_counter()
            if now - last_log[0] >= LOG_EVERY_S or epoch == 1:
                last_log[0] = now
                ctx.log.info("%s model, epoch %d: validation loss %.5g (%.0f s)", model_name, epoch, loss, now - started)

        result = fit_model(model, train, validation, env.value, config, generator, on_epoch=log_epoch)
        scores = _score(model, env.value, test, hp, ctx.seed, width)
        ctx.log.info("%s model: %d epochs (best %d, early stop %s) in %.0f s; test value-aware error %.4g, NLL %.4g, "
                     "mean std %.3g", model_name, result.epochs, result.best_epoch + 1, result.stopped_early,
                     time.perf_counter() - started, scores.value_aware_error, scores.nll, scores.mean_std)
        scalars[f"value_aware_error_{model_name}"] = scores.value_aware_error
        scalars[f"value_aware_error_unbiased_{model_name}"] = scores.value_aware_error_unbiased
        scalars[f"nll_{model_name}"] = scores.nll
        scalars[f"mean_std_{model_name}"] = scores.mean_std
        scalars[f"epochs_{model_name}"] = float(result.epochs)
    scalars["nll_gap"] = scalars["nll_unrealizable"] - scalars["nll_realizable"]
    broken = sorted(name for name, value in scalars.items() if not math.isfinite(value))
    if broken:
        raise FloatingPointError(f"{ctx.task} seed {ctx.seed}: non-finite {', '.join(broken)} (states up to "
                                 f"{float(magnitude.max()):.3g}; see the deviations of claims/vaml-realizability.yaml)")
    return scalars
