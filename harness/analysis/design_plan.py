"""Before anything runs: can each verdict rule decide at each budget's design, and what deciding would cost.

A rule decides at a design where it can fire and its design false-verdict rate is within the aim
(harness/analysis/design_rates.py). Where it cannot, the plan says so ("descriptive: cannot decide") and names the
fewest
seeds per arm that would, with their compute: each run priced by the CPU time the claim's committed runs of its
own condition and task measured (scaled by env steps where the budgets differ in steps); a condition and task no
committed run measured is named as not priced, never guessed from another task's cost. No torch.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from harness.spec.claims import Claim, rules_at
from harness.analysis.design_rates import DesignRate
from harness.analysis.claim_design import RULE_NAMES, claim_design, claim_design_rates, seeds_to_decide, shortfall
from harness.spec.runs import RunSpec, expand_runs, run_dir, run_steps
from harness.analysis.stats_file import SettlingBudget

MEASURED_FROM = "reduced"
SETTLING_BUDGET = "paper"
"""The budget whose committed runs' manifests give the measured cost per run."""


@dataclass(frozen=True)
class RulePlan:
    rule: str
    rate: DesignRate
    line: str
    """'' where the rule decides; else why not and what would (seeds, CPU-hours)."""


SCHEDULE_KEYS = frozenset({"start_steps", "update_after"})
"""Offsets into a run's steps (random actions first, updates later): they change its cost by at most their share
of its steps, so a run priced from one with other offsets is not flagged as priced from other settings."""


@dataclass(frozen=True)
class RunPrices:
    """What a budget's runs would cost at the CPU time per env step measured in the claim's committed runs."""

    runs: int
    priced: int
    """The runs whose condition and task have a committed `MEASURED_FROM` run to measure."""
    cpu_seconds: float
    """Of the priced runs."""
    unpriced: tuple[str, ...]
    """What no committed run measured, so its cost is not guessed: a task none of whose conditions ran ('Ant-v5,
    every condition'), else 'condition on task'."""
    by_task: dict[str, float]
    """CPU-hours of the priced runs per task."""
    other_settings: tuple[str, ...]
    """'condition: key, ...' where the measured runs' hyperparameters differ from the priced ones (besides
    SCHEDULE_KEYS): their cost is indicative only."""
    scaled_by: tuple[str, ...]
    """The units the measured costs were scaled by ('env steps', 'transitions fitted'); none: priced per run."""

    @property
    def cpu_hours(self) -> float | None:
        """Of the priced runs, to a tenth (None: none priced), as stats.json records it."""
        return round(self.cpu_seconds / 3600, 1) if self.priced else None


def run_work(claim: Claim, spec: RunSpec) -> tuple[int, str]:
    """What a run's cost grows with, and its unit: its env steps; for a fit on a data run's snapshots, the
    transitions its fits read (one fit per snapshot on everything up to it: 45k for snapshots at 15k and 30k); a
    study with no environment, 0 (its runs are priced per run)."""
    steps = run_steps(claim, spec)
    every = claim.budget(spec.budget).snapshot_every
    if claim.experiment_kind.fits_on_runs and spec.condition != claim.experiment.data_condition and every:
        snapshots = steps // every
        return every * snapshots * (snapshots + 1) // 2, "transitions fitted"
    return steps, "env steps"


def _measured_seconds(claim: Claim, results: Path | str) -> dict[tuple[str, str], list[tuple[float, int]]]:
    """{(condition, task): [(CPU seconds, work)]} of the committed `MEASURED_FROM` runs with a manifest (wall time
    with start-up, times threads; work as run_work counts it)."""
    measured: dict[tuple[str, str], list[tuple[float, int]]] = {}
    for spec in expand_runs(claim, MEASURED_FROM):
        try:
            manifest = json.loads((run_dir(results, spec) / "manifest.json").read_text(encoding="utf-8"))
            seconds = ((float(manifest["wall_time_s"]) + float(manifest.get("startup_seconds") or 0.0))
                       * int(manifest.get("threads") or 1))
        except (OSError, ValueError, KeyError, TypeError):
            continue
        measured.setdefault((spec.condition, spec.task), []).append((seconds, run_work(claim, spec)[0]))
    return measured


def _differing_settings(claim: Claim, condition: str, budget: str) -> list[str]:
    if budget == MEASURED_FROM:
        return []
    here = claim.hyperparameters_for(condition, MEASURED_FROM).model_dump(mode="json")
    there = claim.hyperparameters_for(condition, budget).model_dump(mode="json")
    return sorted(k for k in here.keys() | there.keys() if k not in SCHEDULE_KEYS and here.get(k) != there.get(k))


def price_runs(claim: Claim, budget: str, results: Path | str, seeds: int | None = None) -> RunPrices:
    """Each of `budget`'s runs (at `seeds` per condition and task, default the budget's) priced by the committed
    runs of its own condition and task, scaled by env steps; a pair no committed run measured stays unpriced."""
    measured = _measured_seconds(claim, results)
    per_seed = seeds if seeds is not None else claim.budget(budget).seeds
    runs = priced = 0
    cpu_seconds = 0.0
    unpriced: list[tuple[str, str]] = []
    by_task: dict[str, float] = {}
    other: dict[str, list[str]] = {}
    scaled_by: set[str] = set()
    for condition in claim.conditions_for(budget):
        for task in claim.tasks_for(budget):
            runs += per_seed
            samples = measured.get((condition, task))
            if not samples:
                unpriced.append((condition, task))
                continue
            planned, unit = run_work(claim, RunSpec(claim.id, condition, task, 0, budget))
            one_run = sum(s * (planned / m if m else 1.0) for s, m in samples) / len(samples)
            if planned and all(m for _, m in samples):
                scaled_by.add(unit)
            priced += per_seed
            cpu_seconds += per_seed * one_run
            by_task[task] = by_task.get(task, 0.0) + per_seed * one_run / 3600
            if condition not in other:
                other[condition] = _differing_settings(claim, condition, budget)
    return RunPrices(runs=runs, priced=priced, cpu_seconds=cpu_seconds,
                     unpriced=_grouped_by_task(claim, budget, unpriced),
                     by_task={task: round(hours, 1) for task, hours in by_task.items()},
                     other_settings=tuple(f"{c}: {', '.join(keys)}" for c, keys in other.items() if keys),
                     scaled_by=tuple(sorted(scaled_by)))


def scaled(units: tuple[str, ...] | list[str]) -> str:
    """', scaled by env steps' (and the like), or ' per run' where nothing was scaled: how a price was made."""
    return f", scaled by {' and '.join(units)}" if units else " per run"


def _grouped_by_task(claim: Claim, budget: str, unpriced: list[tuple[str, str]]) -> tuple[str, ...]:
    """'task, every condition' where no condition of a task was measured, else 'condition on task'."""
    conditions = claim.conditions_for(budget)
    grouped = []
    for task in claim.tasks_for(budget):
        missing = [condition for condition, of in unpriced if of == task]
        if len(conditions) > 1 and len(missing) == len(conditions):
            grouped.append(f"{task}, every condition")
        else:
            grouped.extend(f"{condition} on {task}" for condition in missing)
    return tuple(grouped)


def _cost_phrase(prices: RunPrices) -> str:
    """'<n> runs in all, <h> CPU-hours ...' with what is not priced, for harness validate's line."""
    if not prices.priced:
        return f"{prices.runs} runs in all (no committed run of their conditions and tasks to measure their cost)"
    text = (f"{prices.runs} runs in all, {prices.cpu_seconds / 3600:.1f} CPU-hours at the measured "
            f"cost{scaled(prices.scaled_by)}")
    if prices.unpriced:
        text += f" for the {prices.priced} priced (not priced: {'; '.join(prices.unpriced)})"
    return text


def plan_rules(claim: Claim, budget: str, results: Path | str = "results") -> list[RulePlan]:
    """Each verdict rule at `budget`: its design rate and, where it cannot decide, one line on what would."""
    design = claim_design(claim, budget)
    rates = claim_design_rates(claim, budget)
    plans = []
    for name in RULE_NAMES:
        rate, text = rates[name], rules_at(claim, budget)[name]  # a claim in parts: the parts tested here
        if rate.decides:
            plans.append(RulePlan(name, rate, ""))
            continue
        line = shortfall(name, text, rate, design)
        found = seeds_to_decide(text, design)
        if found is not None:
            line += "; " + _cost_phrase(price_runs(claim, budget, results, seeds=found[0]))
        plans.append(RulePlan(name, rate, line))
    return plans


def design_problems(claim: Claim, results: Path | str = "results") -> tuple[list[tuple[str, str]], list[str]]:
    """(errors as (field, message), notes) for `harness validate`: a rule that cannot decide at a budget not
    declared descriptive is an error; at a descriptive budget it is a note."""
    errors, notes = [], []
    for budget in ("reduced", "paper"):
        descriptive = claim.budget(budget).descriptive
        for plan in plan_rules(claim, budget, results):
            if not plan.line:
                continue
            if descriptive:
                notes.append(f"budgets.{budget} (descriptive): {plan.line}")
            else:
                errors.append((f"budgets.{budget}", f"{plan.line}; or declare budgets.{budget}.descriptive: true"))
    return errors, notes


def _recorded_rates(claim: Claim, budget: str, results: Path | str) -> dict[str, bool] | None:
    """{rule: decides} from the committed aggregate where it was made under the same rules and design (its
    pre-registration digests equal the claim's now), so the plan need not simulate again; else None."""
    from harness.analysis.preregistration import committed_stats, pre_registration

    stats = committed_stats(claim.id, budget, results)
    if stats is None or stats.pre_registration.digests != pre_registration(claim, budget).digests \
            or not stats.design_rates:
        return None
    return {name: entry.decides for name, entry in stats.design_rates.items()}


def descriptive_notes(claim: Claim, budget: str, results: Path | str = "results") -> list[str]:
    """For the pipeline's plan, before any run: one line per verdict rule that cannot decide at this budget."""
    if budget == "smoke":
        return []
    recorded = _recorded_rates(claim, budget, results)
    if recorded is None:
        recorded = {name: rate.decides for name, rate in claim_design_rates(claim, budget).items()}
    cannot = [name for name in RULE_NAMES if not recorded.get(name, False)]
    if not cannot:
        return []
    return [f"plan: {claim.id} ({budget}) is descriptive for {' and '.join(cannot)}: "
            f"{'that rule cannot' if len(cannot) == 1 else 'neither rule can'} decide at this design "
            f"(`harness validate claims/{claim.id}.yaml` says what would)"]


def settling_budget(claim: Claim, budget: str, results: Path | str = "results") -> SettlingBudget | None:
    """For a verdict `budget` did not reach: the paper budget's design (whether its rules can decide), its runs,
    their CPU-hours where committed runs of their condition and task measured a cost, and the commands that run
    it; None at the paper budget itself."""
    if budget == SETTLING_BUDGET:
        return None
    decides = all(rate.decides for rate in claim_design_rates(claim, SETTLING_BUDGET).values())
    prices = price_runs(claim, SETTLING_BUDGET, results)
    config = f"--config claims={claim.id} budget={SETTLING_BUDGET}"
    return SettlingBudget(
        budget=SETTLING_BUDGET, decides=decides, runs=prices.runs, priced_runs=prices.priced,
        cpu_hours=prices.cpu_hours,
        cpu_hours_by_task=prices.by_task, unpriced=list(prices.unpriced), other_settings=list(prices.other_settings),
        scaled_by=list(prices.scaled_by),
        commands=[f"snakemake --cores 2 {config}", f"snakemake --profile profiles/slurm {config}",
                  f"snakemake --cores 8 --resources gpu=1 {config} device=cuda"])
