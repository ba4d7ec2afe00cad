"""S2AC's entropy study (Sec. 4.1, Fig. 4): samplers estimate the entropy of their own particles by the change
of variables, on targets whose entropy is known (analytic for Gaussians, a large Monte-Carlo estimate for
mixtures).

For every sampler the estimate is H = -mean_i log q_L(x_L,i) with log q_L = log q0(x0) - sum_l log|det J_l|:
- SVGD: J_l = I + eps d phi(x_i)/d x_i (others fixed); the table has the authors' closed form (a), the
  mean-field form (b), the finite-particle Jacobian trace (c), and the exact log-det of that Jacobian;
- SGLD, DLD, HMC: J_l = d x_{l+1} / d x_l by autograd (the noise held fixed), its trace ("trace", the paper's
  first-order formula) and its exact log-det ("exact").
Whether SVGD's estimate matches the truth and the others' do not is the claim's measured result.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass
from typing import Callable, Union

import numpy as np
import torch

from harness.algorithms.svgd import rbf_kernel, stein_direction, stein_divergence, stein_jacobian
from harness.algorithms.tanh_gaussian import gaussian_log_prob
from harness.spec.hyperparameters import (
    DLDHyperparameters, HMCHyperparameters, SamplerHyperparameters, SGLDHyperparameters, SVGDSamplerHyperparameters,
)
from harness.run.context import StudyContext
from harness.run.seeding import derive_seed
from harness.spec.tasks import ENTROPY_TABLE, ENTROPY_TRACE_TABLE, TASKS

TRACE_STEPS = 300
"""Studies whose task declares the `entropy_steps` table (harness/spec/tasks.py) continue each trajectory to this many
steps, recording the headline estimate and how far the particles moved at every step: an estimate that keeps
changing after the particles have stopped is not tracking their distribution."""
StepHook = Callable[[dict[str, torch.Tensor], torch.Tensor, torch.Tensor], None]
MONTE_CARLO_SAMPLES = 200_000
DTYPE = torch.float64

# -- targets ----------------------------------------------------------------------------------------------


class Gaussian:
    def __init__(self, mean: torch.Tensor, covariance: torch.Tensor):
        self.mean, self.covariance = mean, covariance
        self.precision = torch.linalg.inv(covariance)
        self.dim = mean.numel()

    def log_prob(self, x: torch.Tensor) -> torch.Tensor:
        return torch.distributions.MultivariateNormal(self.mean, self.covariance).log_prob(x)

    def score(self, x: torch.Tensor) -> torch.Tensor:
        return (self.mean - x) @ self.precision

    def hessian(self, x: torch.Tensor) -> torch.Tensor:
        return (-self.precision).expand(*x.shape[:-1], self.dim, self.dim)

    def entropy(self) -> float:
        """0.5 log det(2 pi e Sigma), analytic."""
        return float(0.5 * (self.dim * math.log(2 * math.pi * math.e) + torch.logdet(self.covariance)))


class Mixture:
    """Equal-weight isotropic Gaussian mixture; means 4 (sin, cos)(2 pi i / n) in the first two dimensions and
    U[-1, 1] in the others (the protocol), drawn from a fixed generator so every run sees the same target."""

    def __init__(self, dim: int, components: int, std: float):
        generator = np.random.default_rng(derive_seed(0, "entropy-mixture", dim, components, int(std * 1000)))
        angles = 2 * np.pi * np.arange(components) / components
        means = np.zeros((components, dim))
        means[:, 0], means[:, 1] = 4 * np.sin(angles), 4 * np.cos(angles)
        means[:, 2:] = generator.uniform(-1, 1, size=(components, dim - 2))
        self.means = torch.tensor(means, dtype=DTYPE)
        self.std, self.dim, self.components = std, dim, components

    def log_prob(self, x: torch.Tensor) -> torch.Tensor:
        # (..., components): each component's log-density; the dimension enters the normalizer (the
        # authors' notebook wrote 0.5 log(2 pi s^2) without the factor d: not copied).
        sq = ((x.unsqueeze(-2) - self.means) ** 2).sum(-1)
        log_components = -sq / (2 * self.std**2) - 0.5 * self.dim * math.log(2 * math.pi * self.std**2)
        return torch.logsumexp(log_components, dim=-1) - math.log(self.components)

    def score(self, x: torch.Tensor) -> torch.Tensor:
        x = x.detach().requires_grad_(True)
        return torch.autograd.grad(self.log_prob(x).sum(), x)[0]

    def hessian(self, x: torch.Tensor) -> torch.Tensor:
        return per_particle_jacobian(self.score_differentiable, x)

    def score_differentiable(self, x: torch.Tensor) -> torch.Tensor:
        return torch.autograd.grad(self.log_prob(x).sum(), x, create_graph=True)[0]

    def entropy(self) -> float:
        """-E log p(x) from MONTE_CARLO_SAMPLES exact draws (standard error ~ sd / 450, printed nowhere)."""
        generator = torch.Generator().manual_seed(derive_seed(0, "entropy-truth", self.dim, self.components))
        index = torch.randint(self.components, (MONTE_CARLO_SAMPLES,), generator=generator)
        draws = self.means[index] + self.std * torch.randn(MONTE_CARLO_SAMPLES, self.dim, generator=generator,
                                                            dtype=DTYPE)
        return float(-self.log_prob(draws).mean())


PAPER_TARGET = (  # S2AC Sec. 4.1: N(mu, Sigma), analytic entropy about 3.411 nats (computed, not hard-coded)
    [-0.6871, 0.8010], [[5 * 0.2260, 5 * 0.1652], [5 * 0.1652, 5 * 0.6779]],
)


Target = Union[Gaussian, Mixture]


def paper_gaussian() -> Gaussian:
    return Gaussian(torch.tensor(PAPER_TARGET[0], dtype=DTYPE), torch.tensor(PAPER_TARGET[1], dtype=DTYPE))


# -- study settings ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Setting:
    name: str
    target: Callable[..., Target]  # `...`: the lambdas below bind their loop variables as defaults
    init_mean: float
    init_variance: float
    far: bool = False
    particles: int | None = None
    steps: int | None = None
    kernel_sigma: float | None = None


_PAIRS = [(10, 20), (20, 20), (100, 100), (200, 200)]
STUDIES: dict[str, list[Setting]] = {
    "entropy-gaussian": [
        Setting("init N(0, 6I)", paper_gaussian, 0.0, 6.0),
        Setting("init N(4, 0.2I)", paper_gaussian, 4.0, 0.2, far=True),
    ],
    "entropy-kernel-sigma": [
        Setting(f"sigma={s:g}, particles={p}, steps={n}", paper_gaussian, 0.0, 6.0, particles=p, steps=n, kernel_sigma=s)
        for s in (0.1, 1, 3, 5, 7, 10, 100) for p, n in _PAIRS
    ],
    "entropy-particles-steps": [
        Setting(f"particles={p}, steps={n}", paper_gaussian, 0.0, 6.0, particles=p, steps=n) for p, n in _PAIRS
    ],
    "entropy-dimension": [
        Setting(f"dimension={d}", lambda d=d: Mixture(d, 1, 1.0), 0.0, 6.0) for d in (2, 10, 20, 100)
    ],
    "entropy-gmm": [
        Setting(f"components={n}, std={s:g}", lambda n=n, s=s: Mixture(2, n, s), 0.0, 6.0)
        for n in (1, 2, 4, 6) for s in (0.5, 1.0, 2.0, 5.0)
    ],
}

# -- samplers ---------------------------------------------------------------------------------------------


def per_particle_jacobian(fn: Callable[[torch.Tensor], torch.Tensor], x: torch.Tensor) -> torch.Tensor:
    """d fn(x)_i / d x_i for a map acting on each particle separately: (m, d, d), d backward passes."""
    x = x.detach().requires_grad_(True)
    y = fn(x)
    rows = [torch.autograd.grad(y[:, k].sum(), x, retain_graph=k < x.shape[1] - 1)[0] for k in range(x.shape[1])]
    return torch.stack(rows, dim=1)


def _initial(setting: Setting, dim: int, particles: int, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    std = math.sqrt(setting.init_variance)
    noise = torch.randn(particles, dim, generator=generator, dtype=DTYPE)
    x0 = setting.init_mean + std * noise
    log_q0 = gaussian_log_prob(noise, math.log(std))
    return x0, log_q0


def run_svgd(target, x: torch.Tensor, log_q0: torch.Tensor, steps: int, hp: SVGDSamplerHyperparameters,
             kernel_sigma: float | None, on_step: StepHook | None = None) -> dict[str, torch.Tensor]:
    """Final log q per particle under each of the four estimators, along one SVGD trajectory; `on_step` sees
    the estimates and the particles before and after each step."""
    bandwidth = kernel_sigma if kernel_sigma is not None else hp.bandwidth
    estimates = {name: log_q0.clone() for name in ("authors", "mean_field", "jacobian", "exact")}
    eye = torch.eye(x.shape[1], dtype=DTYPE)
    for _ in range(steps):
        score = target.score(x)
        kernel = rbf_kernel(x, bandwidth)
        hessian = target.hessian(x)
        laplacian = torch.diagonal(hessian, dim1=-2, dim2=-1).sum(-1)
        if x.shape[0] > 1:
            estimates["authors"] -= hp.step_size * stein_divergence(score, kernel, "authors")
        else:
            estimates["authors"] = torch.full_like(log_q0, float("nan"))  # undefined for one particle
        estimates["mean_field"] -= hp.step_size * stein_divergence(score, kernel, "mean_field")
        estimates["jacobian"] -= hp.step_size * stein_divergence(score, kernel, "jacobian", laplacian)
        jacobian = stein_jacobian(score, kernel, hessian)
        estimates["exact"] -= torch.linalg.slogdet(eye + hp.step_size * jacobian).logabsdet
        moved = x + hp.step_size * stein_direction(score, kernel)
        if on_step is not None:
            on_step(estimates, x, moved)
        x = moved
    return estimates


def run_baseline(target, x: torch.Tensor, log_q0: torch.Tensor, steps: int, hp: SamplerHyperparameters,
                 generator: torch.Generator, on_step: StepHook | None = None) -> dict[str, torch.Tensor]:
    """SGLD, DLD or HMC: each step is a per-particle map (noise drawn first, then held fixed) whose Jacobian
    autograd gives; "trace" is the first-order change of variables, "exact" the log-determinant."""
    estimates = {"trace": log_q0.clone(), "exact": log_q0.clone()}
    eps = hp.step_size
    eye = torch.eye(x.shape[1], dtype=DTYPE)
    score = target.score_differentiable if isinstance(target, Mixture) else target.score
    for _ in range(steps):
        noise = torch.randn(x.shape, generator=generator, dtype=DTYPE)
        update: Callable[[torch.Tensor], torch.Tensor]  # SGLD's and HMC's also bind this step's noise
        if isinstance(hp, SGLDHyperparameters):
            def update(y, noise=noise):
                return y + eps * score(y) + 2.0 * math.sqrt(eps * hp.noise_variance) * noise
        elif isinstance(hp, HMCHyperparameters):
            def update(y, noise=noise):
                momentum = hp.momentum_std * noise + 0.5 * eps * score(y)  # half kick, then a full drift
                return y + eps * momentum
        elif isinstance(hp, DLDHyperparameters):
            def update(y):
                return y + eps * score(y)
        else:
            raise TypeError(f"no baseline sampler for {type(hp).__name__}")
        jacobian = per_particle_jacobian(update, x)
        estimates["trace"] -= torch.diagonal(jacobian - eye, dim1=-2, dim2=-1).sum(-1)
        estimates["exact"] -= torch.linalg.slogdet(jacobian).logabsdet
        moved = update(x.detach().requires_grad_(True)).detach()
        if on_step is not None:
            on_step(estimates, x, moved)
        x = moved
    return estimates


# -- the study --------------------------------------------------------------------------------------------


def _trace(setting: str, truth: float, headline: str, sample: Callable[[StepHook], object]) -> list[tuple]:
    """One row per step of a continued trajectory: the headline estimate and the particles' mean movement."""
    rows: list[tuple] = []

    def record(estimates: dict[str, torch.Tensor], before: torch.Tensor, after: torch.Tensor) -> None:
        movement = float((after - before).norm(dim=1).mean())
        rows.append((setting, len(rows) + 1, float(-estimates[headline].mean()), truth, movement))

    sample(record)
    return rows


def run_study(ctx: StudyContext, hp: SamplerHyperparameters) -> dict[str, float]:
    """Every setting of the task's study for one seed; writes entropy.csv and returns the per-run scalars."""
    settings = STUDIES[ctx.task]
    headline = hp.headline_estimator if isinstance(hp, SVGDSamplerHyperparameters) else "trace"
    rows, headline_errors, truths, trace_rows = [], [], {}, []
    traced = ENTROPY_TRACE_TABLE in TASKS[ctx.task].tables
    first: tuple[float, float] | None = None
    for index, setting in enumerate(settings):
        target = setting.target()
        if setting.name not in truths:
            truths[setting.name] = target.entropy()
        truth = truths[setting.name]
        particles = setting.particles or hp.particles
        steps = setting.steps if setting.steps is not None else (hp.far_steps if setting.far else hp.steps)
        # Initial particles depend on (seed, setting) only: every sampler starts from the same draws.
        init_seed = derive_seed(ctx.seed, "entropy-init", index, zlib.crc32(ctx.task.encode()))

        def sample(n_steps: int, on_step: StepHook | None = None) -> dict[str, torch.Tensor]:
            generator = torch.Generator().manual_seed(init_seed)  # the same draws and noise on every call
            x0, log_q0 = _initial(setting, target.dim, particles, generator)
            if isinstance(hp, SVGDSamplerHyperparameters):
                return run_svgd(target, x0, log_q0, n_steps, hp, setting.kernel_sigma, on_step)
            return run_baseline(target, x0, log_q0, n_steps, hp, generator, on_step)

        log_q = sample(steps)
        if traced:
            trace_rows += _trace(setting.name, truth, headline, lambda hook: sample(max(TRACE_STEPS, steps), hook))
        for estimator, values in log_q.items():
            estimate = float(-values.mean())
            rows.append((setting.name, estimator, estimate, truth, estimate - truth, float(estimator == headline)))
        estimate = float(-log_q[headline].mean())
        headline_errors.append(abs(estimate - truth))
        if first is None:
            first = (estimate, truth)
        ctx.log.info("%s | %s: %s estimate %.3f, truth %.3f", ctx.task, setting.name, headline, estimate, truth)
    ctx.write_table(ENTROPY_TABLE, rows)
    if traced:
        ctx.write_table(ENTROPY_TRACE_TABLE, trace_rows)
    finite = [e for e in headline_errors if math.isfinite(e)]
    assert first is not None  # every study has settings
    estimate, truth = first
    return {
        "estimate": estimate,
        "truth": truth,
        "abs_error": abs(estimate - truth),
        # The last setting on its own: on the paper's Gaussian, the far start N(4, 0.2 I), whose error the
        # mean over settings would otherwise hide behind the near start's.
        "abs_error_last": headline_errors[-1],
        "mean_abs_error": float(np.mean(finite)) if finite else float("nan"),
    }
