"""Learning tests stop training at the first evaluation that reaches their target (a run context, no more)."""

from __future__ import annotations

from harness.run_context import RunContext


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
