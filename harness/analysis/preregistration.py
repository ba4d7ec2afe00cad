"""What a claim fixed before its runs, as digests, and the changes to it that no amendment records.

The aggregate keeps a digest of each verdict rule's and control's text (whitespace folded) and of the budget's
design (seeds, tasks, conditions, the intervals' confidence, the metric). A claim whose rule, control or design
differs from its committed aggregate's while its amendments list has no new entry has been changed after its
results were seen without saying so: `harness status` shows it, and `harness validate` refuses it.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from harness.spec.claims import Claim
from harness.spec.runs import claim_dir
from harness.analysis.stats_file import PreRegistration, StaleStatsFile, StatsFile, StatsFileError, read_stats


def _digest(text: str) -> str:
    return hashlib.sha256(" ".join(text.split()).encode()).hexdigest()[:16]


def design_text(claim: Claim, budget: str) -> str:
    """The design a budget's verdict rests on, as canonical text."""
    used = claim.budget(budget)
    return json.dumps({"seeds": used.seeds, "stages": used.stages, "spending": used.spending,
                       "tasks": claim.tasks_for(budget),
                       "conditions": claim.compared_conditions(budget), "confidence": claim.verdict.confidence,
                       "metric": claim.metric.model_dump(mode="json")}, sort_keys=True)


def pre_registration(claim: Claim, budget: str) -> PreRegistration:
    digests = {f"verdict.{name}": _digest(getattr(claim.verdict, name)) for name in ("supported_if",
                                                                                       "contradicted_if")}
    digests |= {f"verdict.parts.{name}.{field}": _digest(getattr(part, field))
                for name, part in claim.verdict.parts.items() for field in ("supported_if", "contradicted_if")}
    digests |= {f"controls.{name}": _digest(control.rule) for name, control in claim.controls.items()}
    digests["design"] = _digest(design_text(claim, budget))
    return PreRegistration(digests=dict(sorted(digests.items())), amendments=len(claim.amendments))


def unamended_changes(claim: Claim, budget: str, recorded: PreRegistration) -> list[str]:
    """What changed since `recorded` (a committed aggregate's) with no amendment entry added since: one line each."""
    if len(claim.amendments) > recorded.amendments:
        return []
    now = pre_registration(claim, budget).digests
    changed = sorted(name for name in set(now) | set(recorded.digests) if now.get(name) != recorded.digests.get(name))
    return [f"{name} changed since the {budget} aggregate (no new entry in amendments)" for name in changed]


def committed_stats(claim_id: str, budget: str, results: Path | str) -> StatsFile | None:
    """The claim's stats.json at `budget` under `results`; None where it is missing, unreadable or of an older
    format (which records no digests or design rates to compare)."""
    try:
        return read_stats(claim_dir(Path(results), budget, claim_id) / "stats.json")
    except (StaleStatsFile, StatsFileError):
        return None


def committed_changes(claim: Claim, results: Path | str, budgets: tuple[str, ...] = ("reduced", "paper")
                      ) -> list[str]:
    """`unamended_changes` against each budget's committed stats.json under `results`."""
    found = []
    for budget in budgets:
        stats = committed_stats(claim.id, budget, results)
        if stats is not None:
            found += unamended_changes(claim, budget, stats.pre_registration)
    return found
