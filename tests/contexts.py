"""Run contexts for tests that train: the runner's settings with test defaults, and one that stops at a target."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Callable

from harness.run.context import RunContext, RunSettings


def make_context(folder: Path, total_steps: int, *, context: Callable[..., RunContext] = RunContext,
                 data: Any = None, **settings: Any) -> RunContext:
    """A context for one run in `folder`: seed 0 on InvertedPendulum, one evaluation at the end, no checkpoints, on
    the CPU, quiet. `settings` override any RunSettings field; `data` is the finished run it builds on;
    `context` is RunContext or a subclass (with its own arguments bound: functools.partial(StopAtTarget, ...))."""
    defaults: dict[str, Any] = dict(seed=0, task="InvertedPendulum-v5", eval_every=total_steps, eval_episodes=1,
                                    checkpoint_every=10**9, config_hash="test")
    folder.mkdir(parents=True, exist_ok=True)
    return context(RunSettings(total_steps=total_steps, **{**defaults, **settings}), folder,
                   logging.getLogger("test"), show_progress=False, data=data)


class TargetReached(Exception):
    def __init__(self, step: int, mean_return: float):
        self.step, self.mean_return = step, mean_return


class StopAtTarget(RunContext):
    """The runner's context, except that it ends training at the first evaluation at or above `target`."""

    def __init__(self, *args: Any, target: float, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.target = target

    def evaluate(self, step, act):  # type: ignore[no-untyped-def]
        point = super().evaluate(step, act)
        if point.return_mean >= self.target:
            raise TargetReached(step, point.return_mean)
        return point
