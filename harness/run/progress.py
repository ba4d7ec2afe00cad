"""Progress of a long run: a tqdm bar on a terminal, a periodic log line (step, return, steps/s, ETA) otherwise."""

from __future__ import annotations

import logging
import os
import sys
import time
from datetime import timedelta

from tqdm import tqdm


def seconds_since_process_start() -> float | None:
    """Wall seconds since this process was started (Linux: /proc), interpreter start-up and imports included."""
    try:
        fields = open("/proc/self/stat").read().rsplit(")", 1)[1].split()
        started = int(fields[19]) / os.sysconf("SC_CLK_TCK")  # field 22 of stat(5): start time after boot
        return time.clock_gettime(time.CLOCK_BOOTTIME) - started
    except (OSError, ValueError, IndexError, AttributeError):
        return None


def _duration(seconds: float) -> str:
    return str(timedelta(seconds=int(max(seconds, 0))))


class Progress:
    def __init__(self, total_steps: int, log: logging.Logger, show_bar: bool | None = None,
                 interval_s: float = 30.0):
        self.total_steps = total_steps
        self.log = log
        self.interval_s = interval_s
        self.start_step = 0
        self.start_time = time.perf_counter()
        self.last_log_time = self.start_time
        self.last_return: float | None = None
        self.bar_step = 0
        show_bar = sys.stderr.isatty() if show_bar is None else show_bar
        self.bar = tqdm(total=total_steps, unit="step", dynamic_ncols=True, file=sys.stderr) if show_bar else None

    def restart_from(self, step: int) -> None:
        """Resumed runs measure their speed from the resume point."""
        self.start_step = self.bar_step = step
        self.start_time = time.perf_counter()
        if self.bar is not None:
            self.bar.n = step
            self.bar.refresh()

    def rate(self, step: int) -> float:
        elapsed = time.perf_counter() - self.start_time
        return (step - self.start_step) / elapsed if elapsed > 0 else 0.0

    def tick(self, step: int) -> None:
        if step & 127:  # checked every 128 steps: the clock is not free
            return
        if self.bar is not None:
            self.bar.update(step - self.bar_step)
            self.bar_step = step
        if time.perf_counter() - self.last_log_time >= self.interval_s:
            self.line(step)

    def line(self, step: int) -> None:
        rate = self.rate(step)
        eta = (self.total_steps - step) / rate if rate > 0 else float("nan")
        last = "n/a" if self.last_return is None else f"{self.last_return:.1f}"
        message = (f"step {step}/{self.total_steps} ({100 * step / self.total_steps:.1f}%) | last eval return {last}"
                   f" | {rate:.1f} steps/s | ETA {_duration(eta) if eta == eta else 'n/a'}")
        if self.bar is not None:
            self.bar.set_postfix_str(f"eval {last}")
        else:
            self.log.info(message)
        self.last_log_time = time.perf_counter()

    def evaluation(self, step: int, return_mean: float) -> None:
        self.last_return = return_mean
        self.line(step)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
