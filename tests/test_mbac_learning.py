"""MBAC learns: the MLE arm, seeded, balances InvertedPendulum-v5 (mean evaluation return >= 900) within 30k steps."""

from __future__ import annotations

from functools import partial
import logging
import time

import pytest

from harness.spec.hyperparameters import MBACHyperparameters
from harness.run.seeding import configure_torch, seed_everything
from tests.contexts import StopAtTarget, TargetReached, make_context

pytestmark = pytest.mark.slow


def test_mbac_mle_balances_the_inverted_pendulum_within_30k_steps(tmp_path) -> None:
    # Why passing is not luck: a uniform-random policy scores 5.1 here (`harness random-score`), and each
    # evaluation is the mean of 10 deterministic episodes from 10 random initial states, so >= 900 needs most
    # of them to balance for (nearly) all 1000 steps: only a learned policy does that. The report's Fig. 3 has
    # both arms at ~1000 by 30k steps; this is the reduced budget of claims/vaml-mbac.yaml with the paper's
    # hyperparameters unchanged (10k random steps, so at most 20k updates). Seed 0 scores 27-135 up to 24k
    # steps and 1000.0 (every episode balanced to the time limit) at 26k, after 490 s on one shared core
    # (~33 env steps/s with updates); 28k and 30k are the only slack left for platform float differences.
    from harness.algorithms.mbac import train

    configure_torch(1)
    seed_everything(0)
    ctx = make_context(tmp_path, 30_000, context=partial(StopAtTarget, target=900.0),
                       eval_every=2000, eval_episodes=10)
    started = time.perf_counter()
    with pytest.raises(TargetReached) as reached:
        train(ctx, MBACHyperparameters(mle_coefficient=1.0))
    logging.getLogger("test").warning("mbac learning test: %.1f at step %d after %.0f s", reached.value.mean_return,
                                      reached.value.step, time.perf_counter() - started)
    assert reached.value.mean_return >= 900.0
    assert reached.value.step <= 30_000
