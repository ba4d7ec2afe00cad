"""`harness status`: where each claim stands at a budget, from its claim file, run folders and stats.json only.

Per claim: the verdict and its controls as last aggregated, runs and env steps done against planned, the compute
the runs took, and what is missing or out of date. "Out of date" is decided by content, never by file times (a
fresh clone gives every file the same time): a run whose configuration hash differs from what the claim now asks,
a stats.json of another schema version, whose scores are not the done runs' metric values, or whose rules and
amendments (or the source's numbers it draws) are not the claim's. No torch.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Iterable

from harness.spec.runs import (
    STATS_FILE, RunSpec, claim_dir, config_hash, expand_runs, resolved_config, run_dir, run_steps,
)
from harness.spec.claims import Claim, rules_at
from harness.run.diagnostics import diverged, run_diagnostics
from harness.analysis.preregistration import unamended_changes
from harness.spec.run_files import RunOutputError, RunRecord, read_run
from harness.analysis.stats_file import STATS_SCHEMA_VERSION, StaleStatsFile, StatsFile, read_stats

MISSING_SHOWN = 3  # run ids listed per claim before "and N more"


@dataclass(frozen=True)
class ClaimStatus:
    claim: str
    budget: str
    verdict: str | None
    """The outcome in stats.json; None where the claim was never aggregated at this budget."""
    controls_passed: int
    controls: int
    failed_controls: list[str]
    runs_done: int
    runs_planned: int
    steps_done: int
    steps_planned: int
    cpu_hours: float
    """Wall time times threads of the done runs, as their manifests recorded it."""
    aggregate: str
    """"current", "missing" or "out of date: <why>"."""
    missing: list[str] = field(default_factory=list)
    """Runs not done, each with why: "missing", "out of date (config changed)" or "unreadable: <error>"."""
    diverged: list[str] = field(default_factory=list)
    """Done runs whose training diagnostics hold a NaN, an infinity or a loss or Q beyond 1e8, each with where."""

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def _run_id(spec: RunSpec) -> str:
    return f"{spec.condition}/{spec.task}/seed{spec.seed}"


def _read_done(claim: Claim, spec: RunSpec, results: Path) -> tuple[RunRecord | None, str]:
    """(the run, "") where it is done and current; else (None, why not)."""
    folder = run_dir(results, spec)
    if not folder.is_dir():
        return None, "missing"
    try:
        record = read_run(folder)
    except RunOutputError as error:
        return None, f"unreadable: {error}"
    if record.manifest.config_hash != config_hash(resolved_config(claim, spec)):
        return None, "out of date (config changed)"
    return record, ""


def _aggregate_state(claim: Claim, stats: StatsFile | None, done: dict[RunSpec, RunRecord],
                     specs: list[RunSpec]) -> str:
    if stats is None:
        return "missing"
    unamended = unamended_changes(claim, stats.budget, stats.pre_registration)
    if unamended:
        return f"changed without an amendment: {unamended[0].split(' changed')[0]}"
    if stats.rules.model_dump() != rules_at(claim, stats.budget):
        return "out of date: the claim's rules changed"
    if len(stats.amendments) != len(claim.amendments):
        return "out of date: the claim's amendments changed"
    if stats.paper_values != claim.paper_result.values:
        return "out of date: the claim's paper values changed"
    for condition, by_task in stats.scores.items():
        for task, values in by_task.items():
            runs = sorted((s for s in specs if s.condition == condition and s.task == task), key=lambda s: s.seed)
            current = [done[s].summary.metric.value for s in runs if s in done]
            if current != values:
                return f"out of date: {condition} on {task} has {len(current)} current runs unlike its scores"
    return "current"


def claim_status(claim: Claim, budget: str, results: Path | str) -> ClaimStatus:
    results = Path(results)
    specs = expand_runs(claim, budget)
    done: dict[RunSpec, RunRecord] = {}
    missing = []
    for spec in specs:
        record, why = _read_done(claim, spec, results)
        if record is None:
            missing.append(f"{_run_id(spec)}: {why}")
        else:
            done[spec] = record
    stats_path = claim_dir(results, budget, claim.id) / STATS_FILE
    stats: StatsFile | None = None
    stale = ""
    if stats_path.exists():
        try:
            stats = read_stats(stats_path)
        except StaleStatsFile as error:  # its verdict is of a harness that wrote another format: not shown
            stale = f"out of date: schema version {error.version!r} (this harness writes {STATS_SCHEMA_VERSION})"
    controls = stats.controls if stats is not None else []
    return ClaimStatus(
        claim=claim.id, budget=budget,
        verdict=stats.verdict.outcome if stats is not None else None,
        controls_passed=sum(1 for c in controls if c.passed), controls=len(controls),
        failed_controls=[c.name for c in controls if not c.passed],
        runs_done=len(done), runs_planned=len(specs),
        steps_done=sum(r.summary.steps for r in done.values()),
        steps_planned=sum(run_steps(claim, s) for s in specs) if claim.experiment_kind.runs_in_env else 0,
        cpu_hours=sum(r.manifest.wall_time_s * r.manifest.threads for r in done.values()) / 3600,
        aggregate=stale or _aggregate_state(claim, stats, done, specs),
        missing=missing,
        # `reason`, not `why`: a walrus in a comprehension binds in this function, where `why` is a str.
        diverged=[f"{_run_id(spec)}: {reason}" for spec, record in done.items()
                  if (rows := run_diagnostics(record)) is not None and (reason := diverged(rows)) is not None],
    )


def _steps(done: int, planned: int) -> str:
    return "—" if planned == 0 else f"{done / 1e6:.2f}M/{planned / 1e6:.2f}M" if planned >= 1e6 else \
        f"{done / 1e3:.0f}k/{planned / 1e3:.0f}k"


def status_table(rows: Iterable[ClaimStatus]) -> str:
    """A plain-text table, one line per claim, then what is missing or failed, indented under its claim."""
    rows = list(rows)
    header = ("claim", "budget", "verdict", "controls", "runs", "env steps", "CPU-h", "aggregate")
    cells = [header] + [(r.claim, r.budget, r.verdict or "—", f"{r.controls_passed}/{r.controls}" if r.controls
                         else "—", f"{r.runs_done}/{r.runs_planned}", _steps(r.steps_done, r.steps_planned),
                         f"{r.cpu_hours:.1f}", r.aggregate) for r in rows]
    widths = [max(len(line[i]) for line in cells) for i in range(len(header) - 1)]
    lines = ["  ".join(cell.ljust(width) for cell, width in zip(line, widths)) + "  " + line[-1] for line in cells]
    notes = []
    for r in rows:
        if r.failed_controls:
            notes.append(f"{r.claim} ({r.budget}): failed controls: {', '.join(r.failed_controls)}")
        if r.diverged:
            notes.append(f"{r.claim} ({r.budget}): {len(r.diverged)} runs diverged: " + "; ".join(r.diverged))
        if r.missing:
            more = len(r.missing) - MISSING_SHOWN
            notes.append(f"{r.claim} ({r.budget}): {len(r.missing)} runs not done: "
                         + "; ".join(r.missing[:MISSING_SHOWN]) + (f"; and {more} more" if more > 0 else ""))
    return "\n".join(lines + ([""] + notes if notes else [])) + "\n"
