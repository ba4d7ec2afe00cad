"""One overall progress line with an ETA for a Snakemake invocation, printed as each training run finishes.

At the start the Snakefile writes a plan: every run of the selected claims with its estimated cost (the runtime
the scheduler is asked for) and whether it was already done. After each run, `python -m harness.pipeline_progress
PLAN` compares the plan with the run folders (a run folder that exists is complete: the runner renames it into
place last) and prints how much of the estimated work is done and when the rest should end. The estimates are
cautious and uneven across algorithms, so the ETA scales them by this invocation's own pace.

Standard library only: it runs once per finished run, and must never fail the run it follows.
"""

from __future__ import annotations

import json
import sys
import time
from datetime import timedelta
from pathlib import Path
from typing import Sequence


def write_plan(path: Path, runs: Sequence[tuple[str, float]], now: float | None = None) -> str:
    """Record (run folder, estimated minutes) per run and the start time; return a one-line summary of the plan."""
    todo = [(folder, minutes) for folder, minutes in runs if not Path(folder).is_dir()]
    plan = {"started": time.time() if now is None else now,
            "runs": [{"folder": folder, "minutes": minutes} for folder, minutes in todo]}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(plan, indent=1) + "\n", encoding="utf-8")
    # No hours here: the estimates are upper bounds for the scheduler (a study's is its worst case), far above
    # a typical run; the ETA below rescales them by the pace measured.
    return (f"plan: {len(todo)} runs to do, {len(runs) - len(todo)} already done; a progress line with an ETA "
            f"follows each finished run")


def _duration(seconds: float) -> str:
    return str(timedelta(seconds=int(max(seconds, 0))))


def progress_line(path: Path, now: float | None = None) -> str | None:
    """The line for the plan at `path` as its run folders now stand; None where there is no plan or nothing to do."""
    try:
        plan = json.loads(path.read_text(encoding="utf-8"))
        runs = [(str(run["folder"]), float(run["minutes"])) for run in plan["runs"]]
        started = float(plan["started"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if not runs:
        return None
    done = [(folder, minutes) for folder, minutes in runs if Path(folder).is_dir()]
    total = sum(minutes for _, minutes in runs)
    fraction = sum(minutes for _, minutes in done) / total if total > 0 else len(done) / len(runs)
    elapsed = (time.time() if now is None else now) - started
    eta = _duration(elapsed * (1 - fraction) / fraction) if fraction > 0 else "unknown"
    return (f"progress: {len(done)} of {len(runs)} runs, {100 * fraction:.0f}% of the estimated work, "
            f"{_duration(elapsed)} elapsed, ETA {eta}")


def main(argv: Sequence[str]) -> int:
    if len(argv) == 1:
        line = progress_line(Path(argv[0]))
        if line is not None:
            print(line, flush=True)
    return 0  # whatever happened: the run it follows succeeded


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
