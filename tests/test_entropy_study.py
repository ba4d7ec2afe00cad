"""The entropy study's targets and samplers against closed forms; a study run writes its table."""

from __future__ import annotations

import csv
import logging
import math
from pathlib import Path

import numpy as np
import pytest
import torch

from harness.experiments.entropy import (
    STUDIES, TRACE_STEPS, Mixture, paper_gaussian, per_particle_jacobian, run_baseline, run_study,
)
from harness.spec.hyperparameters import DLDHyperparameters, SVGDSamplerHyperparameters
from harness.run.context import StudyContext


def test_paper_gaussian_entropy_is_the_analytic_value() -> None:
    # 0.5 log det(2 pi e Sigma) for Sigma = 5 [[0.2260, 0.1652], [0.1652, 0.6779]].
    determinant = 25 * (0.2260 * 0.6779 - 0.1652**2)
    assert paper_gaussian().entropy() == pytest.approx(math.log(2 * math.pi * math.e) + 0.5 * math.log(determinant))
    assert paper_gaussian().entropy() == pytest.approx(3.411, abs=1e-3)


def test_mixture_density_integrates_to_one_and_its_monte_carlo_entropy_is_right() -> None:
    mixture = Mixture(2, 4, 1.0)
    grid = torch.linspace(-12, 12, 481, dtype=torch.float64)
    xx, yy = torch.meshgrid(grid, grid, indexing="ij")
    density = mixture.log_prob(torch.stack([xx, yy], -1)).exp()
    cell = (grid[1] - grid[0]) ** 2
    assert float(density.sum() * cell) == pytest.approx(1.0, abs=1e-3)
    # One component is a Gaussian: the Monte-Carlo entropy must match 0.5 d log(2 pi e s^2).
    single = Mixture(10, 1, 2.0)
    assert single.entropy() == pytest.approx(0.5 * 10 * math.log(2 * math.pi * math.e * 4.0), abs=0.02)


def test_mixture_score_is_the_gradient_of_its_log_density() -> None:
    mixture = Mixture(3, 2, 0.7)
    x = torch.randn(5, 3, dtype=torch.float64)
    eps = 1e-6
    for k in range(3):
        step = torch.zeros(3, dtype=torch.float64)
        step[k] = eps
        numeric = (mixture.log_prob(x + step) - mixture.log_prob(x - step)) / (2 * eps)
        torch.testing.assert_close(mixture.score(x)[:, k], numeric, atol=1e-6, rtol=1e-6)


def test_dld_jacobian_is_identity_plus_eps_hessian_on_a_gaussian() -> None:
    target = paper_gaussian()
    x = torch.randn(4, 2, dtype=torch.float64)
    jacobian = per_particle_jacobian(lambda y: y + 0.5 * target.score(y), x)
    expected = torch.eye(2, dtype=torch.float64) - 0.5 * target.precision
    torch.testing.assert_close(jacobian, expected.expand(4, 2, 2))


def test_dld_entropy_bookkeeping_is_exact_for_its_linear_map() -> None:
    # DLD on a Gaussian target is x -> A x + b with A = I - eps P: exact log-det = L log|det A| per particle.
    target = paper_gaussian()
    x0 = torch.randn(7, 2, dtype=torch.float64)
    log_q0 = torch.zeros(7, dtype=torch.float64)
    hp = DLDHyperparameters(step_size=0.1)
    estimates = run_baseline(target, x0, log_q0, 5, hp, torch.Generator().manual_seed(0))
    a = torch.eye(2, dtype=torch.float64) - 0.1 * target.precision
    torch.testing.assert_close(estimates["exact"], torch.full((7,), -5 * torch.logdet(a).item(), dtype=torch.float64))


def test_smoke_a_study_writes_a_row_per_setting_and_estimator(tmp_path: Path) -> None:
    ctx = StudyContext(0, "entropy-gaussian", tmp_path, logging.getLogger("test"))
    scalars = run_study(ctx, SVGDSamplerHyperparameters())
    rows = list(csv.DictReader(open(tmp_path / "entropy.csv")))
    assert len(rows) == len(STUDIES["entropy-gaussian"]) * 4
    assert sum(float(r["headline"]) for r in rows) == len(STUDIES["entropy-gaussian"])
    assert scalars["truth"] == pytest.approx(paper_gaussian().entropy())
    assert scalars["abs_error"] == pytest.approx(abs(scalars["estimate"] - scalars["truth"]))
    assert np.isfinite(scalars["mean_abs_error"])
    last = [r for r in rows if float(r["headline"]) == 1.0][-1]  # the far start, N(4, 0.2 I), on its own
    assert scalars["abs_error_last"] == pytest.approx(abs(float(last["estimate"]) - float(last["truth"])))
    assert scalars["mean_abs_error"] == pytest.approx((scalars["abs_error"] + scalars["abs_error_last"]) / 2)
    # The continued trajectory retraces the judged one: at SVGD's 30 steps from the wide start, the same estimate.
    trace = list(csv.DictReader(open(tmp_path / "entropy_steps.csv")))
    assert len(trace) == len(STUDIES["entropy-gaussian"]) * TRACE_STEPS
    wide = [r for r in trace if r["setting"] == STUDIES["entropy-gaussian"][0].name]
    assert float(wide[SVGDSamplerHyperparameters().steps - 1]["estimate"]) == pytest.approx(scalars["estimate"])
    assert all(float(r["movement"]) > 0 for r in trace)


def test_the_drift_caption_names_where_an_estimate_crosses_the_truth_and_moves_on() -> None:
    from types import SimpleNamespace

    from harness.report.figures.entropy import _truth_crossings
    from harness.statistics.intervals import Interval

    def rows(estimates: list[float]) -> list[dict]:
        return [{"setting": "wide", "step": str(i + 1), "estimate": Interval(e, e, e), "truth": Interval(3.4, 3.4, 3.4)}
                for i, e in enumerate(estimates)]

    stats = SimpleNamespace(conditions={"svgd": SimpleNamespace(label="SVGD"), "hmc": SimpleNamespace(label="HMC")})
    # SVGD falls through the truth between steps 3 and 4 and keeps falling; HMC stays above it throughout.
    caption = _truth_crossings(stats, {"svgd": rows([4.6, 4.0, 3.5, 3.3, -17.8]), "hmc": rows([5.0, 4.0, 3.9, 3.8, 3.7])},
                               ["svgd", "hmc"], ["wide"])
    assert "SVGD from wide at step 4 (ending at -17.8 nats, step 5)" in caption and "HMC" not in caption
    assert _truth_crossings(stats, {"hmc": rows([5.0, 4.0, 3.9, 3.8, 3.7])}, ["hmc"], ["wide"]) == ""
