"""One overall progress line with an ETA for a Snakemake invocation, printed as each training run finishes.

At the start the Snakefile writes a plan: every run of the selected claims not yet done, with the runtime the
scheduler is asked for, and how many jobs run side by side. After each run, `python -m harness.pipeline.progress
PLAN` compares the plan with the run folders (a run folder that exists is complete: the runner renames it into
place last; a run in progress has its partial folder) and prints the runs done and an ETA.

The ETA is the time the remaining runs take on the plan's job slots. Each run still to do is predicted by the
wall time its finished siblings took (same claim, condition and task), else by its scheduler runtime (a cautious
upper bound) scaled by how the finished runs compared with theirs. A run in progress has already run since a slot
freed for it: the plan's start, or a finish this file recorded. The remaining runs are then laid on the slots in
plan order, each on the first one free. A run's time is its manifest's wall time with its start-up (process
start to work: seconds, a large part of a study's run). Counting only the finished runs' time, as an earlier
version did, made the ETA high by the work in progress: 1.5x with one of ten runs done on 2 cores.

Each printed line is recorded beside the plan, so a count already printed (two runs finishing together) is not
printed again. Standard library only: it runs once per finished run, and must never fail the run it follows.
"""

from __future__ import annotations

import heapq
import json
import sys
import time
from collections import defaultdict
from datetime import timedelta
from pathlib import Path
from typing import Sequence


def write_plan(path: Path, runs: Sequence[tuple[str, float]], manifest: str, now: float | None = None,
               slots: int = 1) -> str:
    """Record (run folder, runtime in minutes) of each run not yet done, the name of a run's manifest (which holds
    its `wall_time_s` and `startup_seconds`), the jobs that run side by side and the start time; return a one-line
    summary of the plan."""
    todo = [(folder, minutes) for folder, minutes in runs if not Path(folder).is_dir()]
    plan = {"started": time.time() if now is None else now, "manifest": manifest, "slots": max(int(slots), 1),
            "runs": [{"folder": folder, "minutes": minutes} for folder, minutes in todo]}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(plan, indent=1) + "\n", encoding="utf-8")
    _events_file(path).unlink(missing_ok=True)
    return (f"plan: {len(todo)} runs to do, {len(runs) - len(todo)} already done; a progress line with an ETA "
            f"follows each finished run")


def _events_file(plan: Path) -> Path:
    return plan.with_name(plan.name + ".printed")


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


def _predicted(done: dict[str, tuple[float, float]], todo: list[tuple[str, float]]) -> list[float] | None:
    """Predicted wall seconds of each run in `todo` ((folder, runtime minutes)), from `done` (folder -> (wall
    seconds, runtime minutes)); None before any run has finished."""
    if not done:
        return None
    by_group: dict[str, list[float]] = defaultdict(list)
    for folder, (wall, _) in done.items():
        by_group[str(Path(folder).parent)].append(wall)
    pace = sum(wall for wall, _ in done.values()) / max(sum(60 * minutes for _, minutes in done.values()), 1e-9)
    predicted = []
    for folder, minutes in todo:
        siblings = by_group.get(str(Path(folder).parent))
        predicted.append(sum(siblings) / len(siblings) if siblings else 60 * minutes * pace)
    return predicted


def _in_progress(folder: str) -> bool:
    final = Path(folder)
    return (final.parent / f".{final.name}.partial").is_dir()  # harness.spec.runs.partial_dir, without its imports


def running_for(slot_starts: list[float], running: int, slots: int, now: float) -> list[float]:
    """How long each of the `running` runs in progress has run: since the latest slot starts (the plan's start on
    every slot, then each recorded finish, which freed a slot for the next run), newest first; 0 past them."""
    starts = sorted(slot_starts)[-slots:]
    return [now - starts.pop() if starts else 0.0 for _ in range(running)]


def seconds_left(predicted: list[float], elapsed: list[float | None], slots: int) -> float:
    """When the last run ends, from now: a run in progress (`elapsed` not None: how long it has run) continues on
    its slot, the others follow in order, each on the first slot free (the run that just finished freed one)."""
    busy = [max(p - e, 0.0) for p, e in zip(predicted, elapsed) if e is not None]
    free = sorted(busy)[:slots] + [0.0] * max(slots - len(busy), 0)
    heapq.heapify(free)
    for p, e in zip(predicted, elapsed):
        if e is None:
            heapq.heappush(free, heapq.heappop(free) + p)
    return max(free) if free else 0.0


def _printed(plan: Path) -> list[tuple[int, float]]:
    try:
        lines = _events_file(plan).read_text(encoding="utf-8").splitlines()
        return [(int(count), float(at)) for count, at in (line.split() for line in lines)]
    except (OSError, ValueError):
        return []


def progress_line(path: Path, now: float | None = None) -> str | None:
    """The line for the plan at `path` as its run folders now stand; None where there is no plan, nothing to do,
    or this count of finished runs was printed already."""
    try:
        plan = json.loads(path.read_text(encoding="utf-8"))
        runs = [(str(run["folder"]), float(run["minutes"])) for run in plan["runs"]]
        started, manifest, slots = float(plan["started"]), str(plan["manifest"]), int(plan.get("slots", 1))
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if not runs:
        return None
    now = time.time() if now is None else now
    finished: list[tuple[str, float]] = []
    todo: list[tuple[str, float]] = []
    for run in runs:
        (finished if Path(run[0]).is_dir() else todo).append(run)
    printed = _printed(path)
    if printed and max(count for count, _ in printed) >= len(finished):
        return None
    done = {folder: (wall, minutes) for folder, minutes in finished
            if (wall := _wall_seconds(folder, manifest)) is not None}
    predicted = _predicted(done, todo)
    eta = "unknown"
    if predicted is not None:
        running = [_in_progress(folder) for folder, _ in todo]
        ran = iter(running_for([started] * slots + [at for _, at in printed], sum(running), slots, now))
        elapsed: list[float | None] = [next(ran) if r else None for r in running]
        eta = _duration(seconds_left(predicted, elapsed, slots))
    try:
        with _events_file(path).open("a", encoding="utf-8") as events:
            events.write(f"{len(finished)} {now}\n")
    except OSError:
        pass
    return f"progress: {len(finished)} of {len(runs)} runs done, {_duration(now - started)} elapsed, ETA {eta}"


def main(argv: Sequence[str]) -> int:
    if len(argv) == 1:
        line = progress_line(Path(argv[0]))
        if line is not None:
            print(line, flush=True)
    return 0  # whatever happened: the run it follows succeeded


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
