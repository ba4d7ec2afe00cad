"""One overall progress line with an ETA for a Snakemake invocation, printed as each training run finishes.

At the start the Snakefile writes a plan: every run of the selected claims not yet done, with the runtime the
scheduler is asked for. After each run, `python -m harness.pipeline_progress PLAN` compares the plan with the
run folders (a run folder that exists is complete: the runner renames it into place last) and prints the runs
done and an ETA. The scheduler's runtimes are cautious upper bounds (a study's is its worst case whatever the
budget), so the ETA trusts them only where nothing better is known: a run still to do is predicted by the wall
time its finished siblings took (same claim, condition and task), else by its runtime scaled by how the
finished runs compared with theirs; the elapsed time is then scaled by the work still to do over the work done.

Standard library only: it runs once per finished run, and must never fail the run it follows.
"""

from __future__ import annotations

import json
import sys
import time
from collections import defaultdict
from datetime import timedelta
from pathlib import Path
from typing import Sequence


def write_plan(path: Path, runs: Sequence[tuple[str, float]], manifest: str, now: float | None = None) -> str:
    """Record (run folder, runtime in minutes) of each run not yet done, the name of a run's manifest (which holds
    its `wall_time_s` and `startup_seconds`) and the start time; return a one-line summary of the plan."""
    todo = [(folder, minutes) for folder, minutes in runs if not Path(folder).is_dir()]
    plan = {"started": time.time() if now is None else now, "manifest": manifest,
            "runs": [{"folder": folder, "minutes": minutes} for folder, minutes in todo]}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(plan, indent=1) + "\n", encoding="utf-8")
    return (f"plan: {len(todo)} runs to do, {len(runs) - len(todo)} already done; a progress line with an ETA "
            f"follows each finished run")


def _duration(seconds: float) -> str:
    return str(timedelta(seconds=int(max(seconds, 0))))


def _wall_seconds(folder: str, manifest: str) -> float | None:
    """The run's wall time with its start-up (interpreter, imports, env: seconds per run, which a short run's
    own timing leaves out), as its manifest recorded them."""
    try:
        recorded = json.loads((Path(folder) / manifest).read_text(encoding="utf-8"))
        return float(recorded["wall_time_s"]) + float(recorded.get("startup_seconds") or 0.0)
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None


def _seconds_left(done: dict[str, tuple[float, float]], todo: list[tuple[str, float]]) -> float | None:
    """Predicted wall seconds of the runs in `todo` ((folder, runtime minutes)), from `done` (folder -> (wall
    seconds, runtime minutes)); None before any run has finished."""
    if not done:
        return None
    by_group: dict[str, list[float]] = defaultdict(list)
    for folder, (wall, _) in done.items():
        by_group[str(Path(folder).parent)].append(wall)
    pace = sum(wall for wall, _ in done.values()) / max(sum(60 * minutes for _, minutes in done.values()), 1e-9)
    left = 0.0
    for folder, minutes in todo:
        siblings = by_group.get(str(Path(folder).parent))
        left += sum(siblings) / len(siblings) if siblings else 60 * minutes * pace
    return left


def progress_line(path: Path, now: float | None = None) -> str | None:
    """The line for the plan at `path` as its run folders now stand; None where there is no plan or nothing to do."""
    try:
        plan = json.loads(path.read_text(encoding="utf-8"))
        runs = [(str(run["folder"]), float(run["minutes"])) for run in plan["runs"]]
        started, manifest = float(plan["started"]), str(plan["manifest"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if not runs:
        return None
    finished: list[tuple[str, float]] = []
    todo: list[tuple[str, float]] = []
    for run in runs:
        (finished if Path(run[0]).is_dir() else todo).append(run)
    done = {folder: (wall, minutes) for folder, minutes in finished
            if (wall := _wall_seconds(folder, manifest)) is not None}
    elapsed = (time.time() if now is None else now) - started
    left = _seconds_left(done, todo)
    worked = sum(wall for wall, _ in done.values())
    eta = _duration(elapsed * left / worked) if left is not None and worked > 0 else "unknown"
    return f"progress: {len(finished)} of {len(runs)} runs done, {_duration(elapsed)} elapsed, ETA {eta}"


def main(argv: Sequence[str]) -> int:
    if len(argv) == 1:
        line = progress_line(Path(argv[0]))
        if line is not None:
            print(line, flush=True)
    return 0  # whatever happened: the run it follows succeeded


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
