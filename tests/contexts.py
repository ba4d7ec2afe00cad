"""Run contexts for tests that train: the runner's settings with test defaults, and one that stops at a target."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from harness.run_context import RunContext


def make_context(folder: Path, total_steps: int, *, context: type[RunContext] = RunContext,
                 **settings: Any) -> RunContext:
    """A context for one run in `folder` (its checkpoint path): seed 0 on InvertedPendulum, one evaluation at the
    end, no checkpoints, on the CPU, quiet. `settings` override any RunContext argument."""
    defaults: dict[str, Any] = dict(
        seed=0, env_id="InvertedPendulum-v5", env_kwargs={}, eval_every=total_steps, eval_episodes=1,
        checkpoint_every=10**9, checkpoint_path=folder / "checkpoint.pt", config_hash="test", device="cpu",
        log=logging.getLogger("test"), show_progress=False,
    )
    return context(total_steps=total_steps, **{**defaults, **settings})


class TargetReached(Exception):
    def __init__(self, step: int, mean_return: float):
        self.step, self.mean_return = step, mean_return


class StopAtTarget(RunContext):
    """The runner's context, except that it ends training at the first evaluation at or above `target`."""

    def __init__(self, *, target: float, **kwargs):  # type: ignore[no-untyped-def]
        super().__init__(**kwargs)
        self.target = target

    def evaluate(self, step, act):  # type: ignore[no-untyped-def]
        point = super().evaluate(step, act)
        if point.return_mean >= self.target:
            raise TargetReached(step, point.return_mean)
        return point
