"""Before anything runs: can each verdict rule decide at each budget's design, and what deciding would cost.

A rule decides at a design where it can fire and its design false-verdict rate is within the aim
(harness/analysis/design_rates.py). Where it cannot, the plan says so ("descriptive: cannot decide") and names the
fewest
seeds per arm that would, with their compute: the per-run CPU time measured in the claim's committed manifests
(scaled by env steps where the budgets differ in steps), never a guessed constant. No torch.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from harness.spec.claims import Claim, rules_at
from harness.analysis.design_rates import DesignRate
from harness.analysis.claim_design import RULE_NAMES, claim_design, claim_design_rates, seeds_to_decide, shortfall
from harness.spec.runs import expand_runs, run_dir, run_steps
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


def measured_cpu_seconds(claim: Claim, budget: str, results: Path | str) -> float | None:
    """The mean CPU seconds of one run of the claim at `budget`, from the manifests of its committed
    `MEASURED_FROM` runs (wall time with start-up, times threads), scaled per run by the env steps the budgets
    give its task; None where no committed run has a manifest."""
    seconds, measured_steps, planned_steps = [], [], []
    for spec in expand_runs(claim, MEASURED_FROM):
        try:
            manifest = json.loads((run_dir(results, spec) / "manifest.json").read_text(encoding="utf-8"))
            seconds.append((float(manifest["wall_time_s"]) + float(manifest.get("startup_seconds") or 0.0))
                           * int(manifest.get("threads") or 1))
        except (OSError, ValueError, KeyError, TypeError):
            continue
        measured_steps.append(run_steps(claim, spec))
        target = next((s for s in expand_runs(claim, budget) if (s.condition, s.task) == (spec.condition, spec.task)),
                      None)
        planned_steps.append(run_steps(claim, target) if target is not None else run_steps(claim, spec))
    if not seconds:
        return None
    scaled = [s * (p / m if m else 1.0) for s, m, p in zip(seconds, measured_steps, planned_steps)]
    return sum(scaled) / len(scaled)


def plan_rules(claim: Claim, budget: str, results: Path | str = "results") -> list[RulePlan]:
    """Each verdict rule at `budget`: its design rate and, where it cannot decide, one line on what would."""
    design = claim_design(claim, budget)
    rates = claim_design_rates(claim, budget)
    arms = len(claim.compared_conditions(budget)) * len(claim.tasks_for(budget))
    per_run: float | None = None
    plans = []
    for name in RULE_NAMES:
        rate, text = rates[name], rules_at(claim, budget)[name]  # a claim in parts: the parts tested here
        if rate.decides:
            plans.append(RulePlan(name, rate, ""))
            continue
        line = shortfall(name, text, rate, design)
        found = seeds_to_decide(text, design)
        if found is not None:
            per_run = per_run or measured_cpu_seconds(claim, budget, results)
            runs = found[0] * arms
            line += (f"; {runs} runs in all, {runs * per_run / 3600:.1f} CPU-hours at the measured "
                     f"{per_run / 60:.1f} min per run" if per_run is not None else
                     f"; {runs} runs in all (no committed run to measure their cost)")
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
    their CPU-hours at the cost per step measured in the committed runs, and the commands that run it; None at
    the paper budget itself."""
    if budget == SETTLING_BUDGET:
        return None
    decides = all(rate.decides for rate in claim_design_rates(claim, SETTLING_BUDGET).values())
    runs = len(expand_runs(claim, SETTLING_BUDGET))
    per_run = measured_cpu_seconds(claim, SETTLING_BUDGET, results)
    config = f"--config claims={claim.id} budget={SETTLING_BUDGET}"
    return SettlingBudget(
        budget=SETTLING_BUDGET, decides=decides, runs=runs,
        cpu_hours=None if per_run is None else round(runs * per_run / 3600, 1),
        commands=[f"snakemake --cores 2 {config}", f"snakemake --profile profiles/slurm {config}",
                  f"snakemake --cores 8 --resources gpu=1 {config} device=cuda"])
