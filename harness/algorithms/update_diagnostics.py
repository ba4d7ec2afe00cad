"""The running means behind diagnostics.csv (harness/run/diagnostics.py): an agent's `update` returns its values as
0-d tensors; they are summed as tensors and read out only at an evaluation, so an update pays no device sync.
Nothing here draws a random number or changes a computation the training makes, so a run's curve is what it was
without them."""

from __future__ import annotations

from typing import Any, Mapping

import torch

from harness.run.diagnostics import VALUES


class TrainingDiagnostics:
    def __init__(self) -> None:
        self._sums: dict[str, torch.Tensor] = {}
        self._counts: dict[str, int] = {}
        self.rows: list[tuple[Any, ...]] = []

    def add(self, values: Mapping[str, torch.Tensor]) -> None:
        for name, value in values.items():
            value = value.detach().to(torch.float64)
            if name in self._sums:
                self._sums[name].add_(value)
            else:
                self._sums[name] = value.clone()
            self._counts[name] = self._counts.get(name, 0) + 1

    def close_interval(self, step: int) -> None:
        """The row for the evaluation at `step`: means since the previous one (empty where no update ran)."""
        means = {name: float(self._sums[name].item()) / self._counts[name] for name in self._sums}
        self.rows.append((step, max(self._counts.values(), default=0), *(means.get(name) for name in VALUES)))
        self._sums, self._counts = {}, {}

    def state_dict(self) -> dict[str, Any]:
        return {"sums": {name: float(total.item()) for name, total in self._sums.items()},
                "counts": dict(self._counts), "rows": list(self.rows)}

    def load_state_dict(self, state: dict[str, Any] | None) -> None:
        """A checkpoint written before diagnostics existed has none: the rows start from the resume."""
        if state is None:
            return
        self._sums = {name: torch.tensor(total, dtype=torch.float64) for name, total in state["sums"].items()}
        self._counts = dict(state["counts"])
        self.rows = [tuple(row) for row in state["rows"]]
