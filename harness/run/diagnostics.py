"""Training diagnostics: what the updates saw between two evaluations, one row per evaluation in diagnostics.csv
(written by harness/algorithms/update_diagnostics.py), read back here for the report and `harness status`.

A failed reproduction is diagnosed from its losses, Q-values, temperature and entropy before anything else
(SB3 and CleanRL log the same). No torch.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

from harness.spec.run_files import RunOutputError, RunRecord
from harness.spec.tasks import TableSpec

VALUES = ("critic_loss", "actor_loss", "alpha", "entropy", "mean_q")
"""Means over the updates since the previous evaluation: the critic's and actor's losses as optimized, the
temperature, the policy entropy estimate -E[log pi(a|s)] on the batch's states, and the critics' mean Q(s, a)
on the batch. An algorithm without one of them leaves it empty."""
DIAGNOSTICS_TABLE = TableSpec("diagnostics", keys=("step",), values=("updates", *VALUES))
"""Written by every off-policy learner; read by its own reader (read_diagnostics: empty and NaN cells are kept),
not as one of a claim's tables."""
DIAGNOSTICS_FILE = DIAGNOSTICS_TABLE.file_name
COLUMNS = DIAGNOSTICS_TABLE.columns


def read_diagnostics(path: Path) -> list[dict[str, float | None]]:
    """diagnostics.csv as rows of floats (None where the algorithm has no such value; NaN kept: it diverged)."""
    try:
        rows = list(csv.DictReader(io.StringIO(path.read_text(encoding="utf-8"))))
        return [{name: (float(row[name]) if row.get(name) not in (None, "") else None) for name in COLUMNS}
                for row in rows]
    except (OSError, UnicodeDecodeError, csv.Error, ValueError) as error:
        raise RunOutputError(f"{path}: cannot read ({error})") from None


def diverged(rows: list[dict[str, float | None]], limit: float = 1e8) -> str | None:
    """Why a run's diagnostics look diverged (a NaN or infinite value, or a loss or Q beyond `limit`), else None."""
    for row in rows:
        for name in VALUES:
            value = row[name]
            if value is None:
                continue
            if not math.isfinite(value):
                return f"{name} is {value} at step {int(row['step'] or 0)}"
            if abs(value) > limit:
                return f"|{name}| = {value:.3g} > {limit:.0e} at step {int(row['step'] or 0)}"
    return None


def run_diagnostics(record: RunRecord) -> list[dict[str, float | None]] | None:
    """A finished run's diagnostics; None for a run without them (a study, or made before they existed)."""
    path = record.path / DIAGNOSTICS_FILE
    return read_diagnostics(path) if path.is_file() else None


def pooled_diagnostics(runs: dict[tuple[str, str], list[RunRecord]]) -> dict[str, Any] | None:
    """stats.json's `training_diagnostics`: per condition and task the evaluation steps and, per value, one
    series per seed (None where a seed has no value there or it is not finite), and the runs that diverged.
    None where no run has diagnostics, so the stats of claims whose runs predate them are unchanged."""
    by_condition: dict[str, dict[str, Any]] = {}
    diverged_runs = []
    for (condition, task), records in sorted(runs.items()):
        tables = [(r.summary.seed, rows) for r in sorted(records, key=lambda r: r.summary.seed)
                  if (rows := run_diagnostics(r)) is not None]
        if not tables:
            continue
        for seed, rows in tables:
            if (why := diverged(rows)) is not None:
                diverged_runs.append(f"{condition}/{task}/seed{seed}: {why}")
        steps = sorted({int(row["step"] or 0) for _, rows in tables for row in rows})
        entry: dict[str, Any] = {"steps": steps, "seeds": [seed for seed, _ in tables]}
        for name in VALUES:
            series = []
            for _, rows in tables:
                at = {int(row["step"] or 0): row[name] for row in rows}
                series.append([v if v is not None and math.isfinite(v) else None for v in map(at.get, steps)])
            if any(v is not None for values in series for v in values):
                entry[name] = series
        by_condition.setdefault(condition, {})[task] = entry
    if not by_condition:
        return None
    return {"by_condition": by_condition, "diverged": diverged_runs}
