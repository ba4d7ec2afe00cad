"""What a training loop gets from the runner: its envs, evaluation, checkpoints and progress, behind one object.

Loops stay whole in their own files (harness/algorithms/*.py); everything a reproduction needs to be exact and
comparable across algorithms (seeding of the evaluation env, the evaluation schedule, checkpoint contents) is here.
"""

from __future__ import annotations

import logging
import random
import shutil
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Protocol, Sequence

import numpy as np
import torch

from harness.run.checkpoint import load_checkpoint, remove_checkpoint, save_checkpoint, write_torch_file
from harness.run.evaluation import ActFunction, run_episodes
from harness.run.progress import Progress, seconds_since_process_start
from harness.spec.run_files import CurvePoint, table_csv
from harness.run.seeding import derive_seed
from harness.spec.tasks import TableSpec, make_env


REPLAY_FILE = "replay.pt"
FINAL_STATE_FILE = "final_state.pt"
"""A data run's last agent and replay, which the runs that build on it read (harness/algorithms/lsp.py)."""


def snapshot_name(step: int) -> str:
    return f"snapshot-step{step:09d}.pt"


class Policy(Protocol):
    """What a training loop returns: the learned policy, acting as in training and as in evaluation."""

    def act(self, obs: np.ndarray) -> np.ndarray: ...

    def act_deterministic(self, obs: np.ndarray) -> np.ndarray: ...


def env_rng_state(env) -> dict[str, Any]:
    """The env's own generator (reset noise), saved at an episode boundary so the next reset is reproduced."""
    return env.unwrapped.np_random.bit_generator.state


def restore_env_rng(env, state: dict[str, Any]) -> None:
    generator = np.random.Generator(getattr(np.random, state["bit_generator"])())
    generator.bit_generator.state = state
    env.unwrapped.np_random = generator


CHECKPOINT_FILE = "checkpoint.pt"
"""A run's checkpoint, in its folder (the runner's work folder, sealed into the run once it finishes)."""


@dataclass(frozen=True)
class RunSettings:
    """What the runner fixes for one training run: the claim's budget and config, resolved."""

    seed: int
    task: str
    total_steps: int
    eval_every: int
    eval_episodes: int
    checkpoint_every: int
    config_hash: str
    """The digest of the run's configuration: a checkpoint of another configuration is not resumed."""
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    device: str = "cpu"
    resumable: bool = True
    snapshot_every: int | None = None
    keep_final_state: bool = False
    discard_stale_outputs: bool = False
    """Whether a fresh start empties the folder first (the runner's own work folder only)."""

    def make_env(self) -> Any:
        """The run's env as its task registers it, before any wrapper the run's context adds."""
        return make_env(self.task, dict(self.env_kwargs))


class StudyContext:
    """What any run gets from the runner: its seed and task, a folder for its tables, progress logging, and the
    finished data run (harness.spec.run_files.RunRecord) it builds on, else None."""

    def __init__(self, seed: int, task: str, folder: Path, log: logging.Logger, *, show_progress: bool | None = None,
                 data: Any = None):
        self.seed = seed
        self.task = task
        self.folder = folder
        self.log = log
        self.show_progress = show_progress
        self.data = data

    def write_table(self, spec: TableSpec, rows: Sequence[tuple[Any, ...]]) -> Path:
        """The table `spec` declares, as `<name>.csv` in the run's folder (harness/spec/run_files.py::table_csv), its
        rows checked against the declared columns. Rows a training loop logs must be in its checkpointed state, so
        that a resumed run writes them all."""
        spec.check_rows(rows)
        path = self.folder / spec.file_name
        path.write_text(table_csv(spec.columns, rows), encoding="utf-8")
        return path


class RunContext(StudyContext):
    """What a training loop gets from the runner: envs, evaluation, checkpoints, snapshots and progress."""

    def __init__(self, settings: RunSettings, folder: Path, log: logging.Logger, *, show_progress: bool | None = None,
                 data: Any = None, wrap_env: Callable[[Any], Any] | None = None):
        """`wrap_env` wraps the training and evaluation envs alike (a frozen lower level: the stacked LSP)."""
        super().__init__(settings.seed, settings.task, folder, log, show_progress=show_progress, data=data)
        self.settings = settings
        self.device = torch.device(settings.device)
        self.checkpoint_path = folder / CHECKPOINT_FILE
        self.wrap_env = wrap_env
        self.curve: list[CurvePoint] = []
        self.scalars: dict[str, float] = {}
        """Per-run scalars a training loop reports beyond the curve's (its algorithm declares them)."""
        self.replay: Any = None
        """The finished run's replay (harness.algorithms.replay_buffer.ReplayBuffer), set by the off-policy loop,
        for an analysis of what training saw (Analysis.reads_replay)."""
        self.timing: list[tuple[int, float]] = []
        self.resumed_from_step: int | None = None
        self.startup_seconds: float | None = None  # process start to the first env step (None off Linux)
        self._startup_measured = False
        self._elapsed_before = 0.0
        self._clock_start = time.perf_counter()
        self._last_checkpoint_step = 0
        self._eval_env = None
        self.progress = Progress(settings.total_steps, log, show_progress)

    # -- environments -------------------------------------------------------------------------------------
    def make_env(self):
        env = self.settings.make_env()
        return env if self.wrap_env is None else self.wrap_env(env)

    @property
    def train_env_seed(self) -> int:
        return derive_seed(self.seed, "train-env")

    def elapsed(self) -> float:
        return self._elapsed_before + time.perf_counter() - self._clock_start

    # -- evaluation ---------------------------------------------------------------------------------------
    def is_eval_step(self, step: int) -> bool:
        return step % self.settings.eval_every == 0 or step == self.settings.total_steps

    def evaluate(self, step: int, act: ActFunction) -> CurvePoint:
        """Run `eval_episodes` episodes with `act` on a separate env re-seeded from (seed, evaluation index)."""
        index = len(self.curve)
        returns, lengths = run_episodes(
            self._evaluation_env(), act,
            (derive_seed(self.seed, "eval", index, episode) for episode in range(self.settings.eval_episodes)),
        )
        point = CurvePoint(step, float(np.mean(returns)), float(np.std(returns)), float(np.mean(lengths)))
        self.curve.append(point)
        self.timing.append((step, self.elapsed()))
        self.progress.evaluation(step, point.return_mean)
        return point

    def final_return_of(self, act: ActFunction, label: str) -> float:
        """Mean return of `eval_episodes` episodes with `act` on the evaluation env, re-seeded from (seed, label):
        an evaluation of the final policy in another mode, kept off the learning curve."""
        episodes = range(self.settings.eval_episodes)
        returns, _ = run_episodes(self._evaluation_env(), act, (derive_seed(self.seed, label, e) for e in episodes))
        return float(np.mean(returns))

    def _evaluation_env(self):
        """The one evaluation env, made on first use (each episode re-seeds it)."""
        if self._eval_env is None:
            self._eval_env = self.make_env()
        return self._eval_env

    def tick(self, step: int) -> None:
        if not self._startup_measured:  # once: where /proc is missing, not again on every env step
            self._startup_measured = True
            self.startup_seconds = seconds_since_process_start()
            if self.startup_seconds is not None:
                self.log.info("first env step %.2f s after the process started", self.startup_seconds)
        self.progress.tick(step)

    # -- checkpoints --------------------------------------------------------------------------------------
    def checkpoint_due(self, step: int) -> bool:
        return (self.settings.resumable and step < self.settings.total_steps
                and step - self._last_checkpoint_step >= self.settings.checkpoint_every)

    def save_checkpoint(self, step: int, algorithm_state: dict[str, Any]) -> None:
        """Call at an episode boundary, before the env is reset; `algorithm_state` has everything else."""
        state = {
            "config_hash": self.settings.config_hash,
            "step": step,
            "algorithm": algorithm_state,
            "curve": [asdict(p) for p in self.curve],
            "timing": self.timing,
            "elapsed": self.elapsed(),
            "rng": {
                "torch": torch.get_rng_state(),
                "numpy_global": np.random.get_state(),
                "python": random.getstate(),
            },
        }
        started = time.perf_counter()
        save_checkpoint(self.checkpoint_path, state)
        self._last_checkpoint_step = step
        self.log.info("checkpoint at step %d (%.2f s)", step, time.perf_counter() - started)

    # -- snapshots (kept in the finished run, for models fit on its data: harness/experiments/snapshot_models.py)
    def snapshot_due(self, step: int) -> bool:
        every = self.settings.snapshot_every
        return every is not None and step % every == 0

    def save_snapshot(self, step: int, networks: dict[str, Any]) -> None:
        """The agent's networks at `step`; the replay is saved once at the end (its first `step` rows are the
        data the agent had then: data runs never evict, harness/spec/claims/consistency.py checks buffer_size)."""
        write_torch_file(self.folder / snapshot_name(step), {"step": step, "networks": networks})
        self.log.info("snapshot at step %d", step)

    # The two below take a function: a replay's state is a copy of it, made only for a run that keeps it.
    def save_replay(self, buffer_state: Callable[[], dict[str, Any]]) -> None:
        if self.settings.snapshot_every is not None:
            write_torch_file(self.folder / REPLAY_FILE, buffer_state())

    def save_final_state(self, state: Callable[[], dict[str, Any]]) -> None:
        if self.settings.keep_final_state:
            write_torch_file(self.folder / FINAL_STATE_FILE, state())

    def restore(self) -> tuple[int, dict[str, Any]] | None:
        """(step, algorithm state) from the last valid checkpoint of this configuration, or None to start fresh."""
        if not self.settings.resumable:
            if self.checkpoint_path.exists():
                self.log.info("this algorithm cannot resume: removing %s and starting from scratch",
                              self.checkpoint_path)
                remove_checkpoint(self.checkpoint_path)
            self._start_fresh()
            return None
        state = load_checkpoint(self.checkpoint_path)
        if state is None:
            self._start_fresh()
            return None
        if state.get("config_hash") != self.settings.config_hash:
            self.log.warning("checkpoint %s is for config %s, not %s: starting from scratch",
                             self.checkpoint_path, state.get("config_hash"), self.settings.config_hash)
            remove_checkpoint(self.checkpoint_path)
            self._start_fresh()
            return None
        step = int(state["step"])
        self.curve = [CurvePoint(**p) for p in state["curve"]]
        self.timing = [tuple(t) for t in state["timing"]]
        self._elapsed_before = float(state["elapsed"])
        self._clock_start = time.perf_counter()
        self._last_checkpoint_step = step
        torch.set_rng_state(state["rng"]["torch"])
        np.random.set_state(state["rng"]["numpy_global"])
        random.setstate(state["rng"]["python"])
        self.resumed_from_step = step
        self.progress.restart_from(step)
        self.log.info("resuming from checkpoint at step %d", step)
        return step, state["algorithm"]

    def _start_fresh(self) -> None:
        """Drop what an earlier attempt left in the run's folder (snapshots, tables: maybe of another
        configuration), which would otherwise be sealed into this run. Only the runner's own work folder."""
        stale = sorted(self.folder.iterdir()) if self.settings.discard_stale_outputs else []
        if stale:
            self.log.warning("starting from scratch: removing %s, left by an earlier attempt",
                             ", ".join(p.name for p in stale))
        for path in stale:
            shutil.rmtree(path) if path.is_dir() else path.unlink()
        return None

    def close(self) -> None:
        self.progress.close()
        if self._eval_env is not None:
            self._eval_env.close()


