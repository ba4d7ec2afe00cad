"""The VAML realizability study: its environment is a function of (seed, h), its models have the stated shapes, the
true model scores the known floor, a run reports every scalar reproducibly, and the pre-registered rules decide
as written. Nothing here tests the paper's conclusion."""

from __future__ import annotations

import logging
import math
from pathlib import Path

import pytest
import torch

from harness.algorithms.dynamics_model import FIXED_BOUNDS, HALF_SQUARE, score_model
from harness.spec.claims import load_claim
from harness.envs.artificial import (
    ACT_DIM, HORIZON, OBS_DIM, collect, make_artificial_environment, rollout,
)
from harness.experiments.vaml_realizability import make_model, run_study, width_of
from harness.spec.hyperparameters import VAMLRealizabilityHyperparameters
from harness.report.figures import KIND_FIGURES, draw_claim_figures
from harness.spec.run_files import dumps_json
from harness.run.context import StudyContext
from harness.statistics.intervals import Interval
from harness.spec.tasks import VAML_REALIZABILITY_SCALARS, VAML_WIDTHS, task_info
from harness.analysis.verdict import decide, evaluate_controls
from tests.conftest import REPO
from tests.stats_files import minimal_stats

TINY = dict(train_transitions=600, test_transitions=100, max_epochs=2, eval_samples=10)


def _shapes(module: torch.nn.Module) -> list[tuple[int, ...]]:
    return [tuple(p.shape) for p in module.parameters()]


def test_the_environment_and_its_data_are_a_function_of_seed_and_width() -> None:
    a, b = make_artificial_environment(3, 32), make_artificial_environment(3, 32)
    for x, y in zip(list(a.dynamics.parameters()) + list(a.value.parameters()),
                    list(b.dynamics.parameters()) + list(b.value.parameters())):
        assert torch.equal(x, y)
    train_a, test_a, _ = collect(a, 500, 50)
    train_b, test_b, _ = collect(b, 500, 50)
    for x, y in zip((*train_a, *test_a), (*train_b, *test_b)):
        assert torch.equal(x, y)
    other = make_artificial_environment(4, 32)
    assert not torch.equal(other.dynamics.layers[0].weight, a.dynamics.layers[0].weight)
    assert not torch.equal(collect(other, 500, 50)[0].obs, train_a.obs)
    # The global torch stream neither feeds nor is consumed by the environment.
    torch.manual_seed(0)
    before = torch.rand(1)
    torch.manual_seed(0)
    make_artificial_environment(3, 32)
    assert torch.equal(torch.rand(1), before)


def test_every_condition_starts_from_the_same_model_weights() -> None:
    mle = VAMLRealizabilityHyperparameters(mle_coefficient=1.0)
    vaml = VAMLRealizabilityHyperparameters(mle_coefficient=0.0)
    for model in ("realizable", "unrealizable"):
        for x, y in zip(make_model(0, 64, model, mle).parameters(), make_model(0, 64, model, vaml).parameters()):
            assert torch.equal(x, y)


def test_realizable_model_has_the_true_architecture_and_unrealizable_one_layer_fewer() -> None:
    h, hp = 64, VAMLRealizabilityHyperparameters()
    true = make_artificial_environment(0, h).dynamics
    realizable, unrealizable = make_model(0, h, "realizable", hp), make_model(0, h, "unrealizable", hp)
    assert _shapes(realizable) == _shapes(true)
    assert [tuple(layer.weight.shape) for layer in true.layers] == [(h, OBS_DIM + ACT_DIM), (h, h), (2 * OBS_DIM, h)]
    assert [tuple(layer.weight.shape) for layer in unrealizable.layers] == [(h, OBS_DIM + ACT_DIM), (2 * OBS_DIM, h)]
    assert not torch.equal(realizable.layers[0].weight, true.layers[0].weight)  # a different init
    # The authors' script keeps the bounds fixed (buffers, not parameters).
    assert not realizable.learns_bounds and not true.learns_bounds


@pytest.mark.parametrize("width", [32, 128, 512])
def test_the_true_dynamics_are_close_to_a_random_walk(width: int) -> None:
    """Derived bound: with raylab's head (gain 0.01, zero biases) the residual is ~0 and the log std ~ the
    soft-bounded 0, so s_t ~ s_0 + sum of t N(0, s0^2 I) steps and E|s_t,i| = sqrt(2/pi) sqrt(1 + t s0^2), with
    s0 = exp(-20 + softplus(2 - softplus(2) + 20)) = 0.881 (9.97 at t = 200). Measured over 250 episodes
    (Monte-Carlo error ~1%), within 10%: what gain 0.01 leaves of drift and variance change. (PyTorch's default
    head, the old bug, gave 2e4-1e12 at t = 200.)"""
    low, high = FIXED_BOUNDS
    softplus = lambda x: math.log1p(math.exp(x))  # noqa: E731
    s0 = math.exp(low + softplus(high - softplus(high) - low))
    for seed in (0, 1):
        env = make_artificial_environment(seed, width)
        _, magnitude = rollout(env.dynamics, 250, torch.Generator().manual_seed(seed))
        for t in (1, 20, HORIZON):
            derived = math.sqrt(2 / math.pi) * math.sqrt(1 + t * s0 ** 2)
            assert float(magnitude[t - 1]) == pytest.approx(derived, rel=0.10), (seed, t)


def test_true_model_scores_the_noise_floor_and_the_best_nll() -> None:
    # Five steps from s0 ~ N(0, I): states stay of order 1, so the Monte-Carlo check is well conditioned.
    env = make_artificial_environment(0, 32)
    data, _ = rollout(env.dynamics, 400, torch.Generator().manual_seed(1), horizon=5)
    samples = 100
    scores = score_model(env.dynamics, env.value, data, samples, torch.Generator().manual_seed(2))
    # E[(V(s') - mean_K V(s'_k))^2] = Var[V(s') | s, a] (1 + 1/K) for s', s'_k independent draws of P*.
    with torch.no_grad():
        draws = env.dynamics.sample(data.obs, data.act, 4000, torch.Generator().manual_seed(3))
        variance = env.value(draws).var(dim=0).mean().item()
    assert scores.value_aware_error == pytest.approx(HALF_SQUARE * variance * (1 + 1 / samples), rel=0.08)
    # Without the K-sample bias the truth scores the noise term alone: the floor of Eq. 8 in expectation.
    assert scores.value_aware_error_unbiased == pytest.approx(HALF_SQUARE * variance, rel=0.08)
    # Expected NLL of the true Gaussian = its entropy, 0.5 sum(logvar + 1 + log 2 pi) per row.
    with torch.no_grad():
        _, logvar = env.dynamics(data.obs, data.act)
    entropy = (0.5 * (logvar + 1 + math.log(2 * math.pi))).sum(-1).mean().item()
    assert scores.nll == pytest.approx(entropy, abs=0.1)
    # Any other model's expected NLL is higher by its KL from the truth. A fresh model is nearly the truth (both
    # start close to a random walk); shifting its residual by 0.3 in every dimension costs a KL of about
    # 0.5 * 11 * 0.3^2 / 0.881^2 = 0.64 nats, many paired standard errors (~0.02 over 2,000 rows) above 0.1.
    other = make_model(0, 32, "realizable", VAMLRealizabilityHyperparameters())
    with torch.no_grad():
        other.layers[-1].bias[:OBS_DIM] = 0.3
    assert score_model(other, env.value, data, samples, torch.Generator().manual_seed(2)).nll > scores.nll + 0.1


def _run(tmp_path: Path, seed: int = 0, **overrides) -> dict[str, float]:
    ctx = StudyContext(seed, "vaml-artificial-h32", tmp_path, logging.getLogger("test"))
    return run_study(ctx, VAMLRealizabilityHyperparameters(**{**TINY, **overrides}))


def test_smoke_a_run_reports_every_scalar(tmp_path: Path) -> None:
    scalars = _run(tmp_path, mle_coefficient=0.001)
    assert set(scalars) == set(VAML_REALIZABILITY_SCALARS)
    assert all(math.isfinite(v) for v in scalars.values())
    assert scalars["nll_gap"] == scalars["nll_unrealizable"] - scalars["nll_realizable"]
    assert 1 <= scalars["epochs_realizable"] <= TINY["max_epochs"]


def test_same_seed_same_bytes_other_seed_other_numbers(tmp_path: Path) -> None:
    first, second = _run(tmp_path / "a"), _run(tmp_path / "b")
    assert dumps_json(first) == dumps_json(second)
    assert _run(tmp_path / "c", seed=1)["value_aware_error_true"] != first["value_aware_error_true"]


def test_tasks_name_their_width() -> None:
    assert [width_of(f"vaml-artificial-h{h}") for h in VAML_WIDTHS] == list(VAML_WIDTHS)
    assert all(task_info(f"vaml-artificial-h{h}").kind == "model_learning" for h in VAML_WIDTHS)
    with pytest.raises(ValueError):
        width_of("entropy-gaussian")
    assert HORIZON == 200


# -- the claim's pre-registered rules on hand-made statistics ---------------------------------------------

_WIDTHS = (32, 128, 512)


def _statistics(log_ratio: dict[str, tuple[float, float, float]], gap_low: float = 0.2) -> dict[str, float]:
    """log_ratio[realizability]: (ci_low, point, ci_high) of VAML's paired log ratio to MLE of the unbiased
    value-aware error (what the rules read), the same at every judged width; gap_low: the lower end of MLE's
    unrealizable - realizable NLL gap at every width."""
    stats = {}
    for h in _WIDTHS:
        task = f"vaml-artificial-h{h}"
        for realizability, interval in log_ratio.items():
            for field, value in zip(("ci_low", "point", "ci_high"), interval):
                stats[f"paired_log_ratio.value_aware_error_unbiased_{realizability}.vaml.mle.{task}.{field}"] = value
        stats[f"mean_t.nll_gap.mle.{task}.ci_low"] = gap_low
    return stats


def _decide(stats: dict[str, float]):  # type: ignore[no-untyped-def]
    claim = load_claim(REPO / "claims" / "vaml-realizability.yaml")
    controls = evaluate_controls({n: (c.kind, c.rule) for n, c in claim.controls.items()}, stats)
    return decide(claim.verdict.supported_if, claim.verdict.contradicted_if, stats, "reduced", controls=controls)


@pytest.mark.parametrize("log_ratio,expected", [
    ({"realizable": (-0.4, -0.3, -0.2), "unrealizable": (-0.05, 0.0, 0.05)}, "contradicted"),  # clear, everywhere
    ({"realizable": (-0.05, 0.0, 0.05), "unrealizable": (-0.10, -0.04, 0.0)}, "supported"),  # any edge under 10%
    ({"realizable": (-0.11, -0.05, 0.0), "unrealizable": (-0.05, 0.0, 0.05)}, "inconclusive"),  # below ln 0.9
    ({"realizable": (-0.3, -0.05, 0.2), "unrealizable": (-0.05, 0.0, 0.05)}, "inconclusive"),  # too wide to say
])
def test_the_claims_rules_decide_as_written(log_ratio, expected) -> None:
    assert _decide(_statistics(log_ratio)).outcome == expected


def test_an_unrealizable_model_that_fits_as_well_means_not_judged() -> None:
    verdict = _decide(_statistics({"realizable": (-0.05, 0.0, 0.05), "unrealizable": (-0.05, 0.0, 0.05)},
                                  gap_low=0.01))
    assert verdict.outcome == "not judged"
    assert verdict.failed_controls == ("unrealizable-model-is-misspecified",)
    assert "mean_t.nll_gap.mle.vaml-artificial-h32.ci_low = 0.01" in verdict.text and "> 0.05" in verdict.text


def test_model_learning_figures_are_drawn_from_stats_alone(tmp_path: Path) -> None:
    conditions = {"mle": "MLE", "vaml": "VAML"}
    interval = lambda p: Interval(p, p * 0.9, p * 1.1)  # noqa: E731
    scalars = {name: {c: {f"vaml-artificial-h{h}": interval(0.05 + 0.001 * h) for h in _WIDTHS} for c in conditions}
               for name in VAML_REALIZABILITY_SCALARS}
    paired = {"paired_log_ratio": {
        name: {"vaml.mle": {f"vaml-artificial-h{h}": Interval(-0.02, -0.08, 0.04) for h in _WIDTHS}}
        for name in ("value_aware_error_realizable", "value_aware_error_unrealizable")}}
    stats = minimal_stats(kind="model_learning", scalars=scalars, paired=paired,
                          conditions={c: {"label": label, "algorithm": "vaml", "runs_per_task": 3}
                                      for c, label in conditions.items()})
    figures = draw_claim_figures(stats, tmp_path)
    assert [f.name for f in figures] == ["value_aware_error_by_width", "paired_differences_by_width",
                                         "nll_gap_by_width", "predicted_std_by_width"]
    assert len(KIND_FIGURES["model_learning"].figures) == 4
    assert all((tmp_path / f"{f.name}.png").stat().st_size > 1000 for f in figures)
