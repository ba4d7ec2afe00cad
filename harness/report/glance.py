"""The docs' generated blocks, each rendered from the claim files and the committed results only: the verdicts
at a glance, the README's claims table, what each claim measured, a doc's results per claim, and what each
claim's runs cost. harness/report/doc_blocks.py finds the blocks in a doc and calls these. No torch."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from harness.spec.claims import Claim
from harness.report.numbers import number
from harness.report.summary import budget_summary, measured_lines, settled_by, verdict_reason
from harness.analysis.stats_file import StatsFile


@dataclass(frozen=True)
class Published:
    """What the blocks render from: the claims in claim-file order, and each one's committed stats.json and
    provenance.json at one budget (a claim without results has neither)."""
    claims: list[Claim]
    budget: str
    stats: dict[str, StatsFile]
    provenance: dict[str, dict[str, Any]]
    bench: dict[str, Any] | None

    def claim(self, claim_id: str) -> Claim:
        for claim in self.claims:
            if claim.id == claim_id:
                return claim
        raise KeyError(claim_id)


def _plain(text: str) -> str:
    return text.replace("\u200b", "")  # markdown wraps where it likes; the report's wrap hints are noise here


def _link(claim: Claim, doc: Path) -> str:
    """The claim's id linked to its file, relative to the doc (README.md at the top, docs/*.md one below)."""
    target = os.path.relpath(Path("claims") / f"{claim.id}.yaml", doc.parent)
    return f"[`{claim.id}`]({Path(target).as_posix()})"


def _verdict_with_parts(stats: StatsFile) -> str:
    parts = "; ".join(f"{p.name}: {p.outcome}" for p in stats.parts)
    return stats.verdict.outcome + (f" ({parts})" if parts else "")


def _rates(stats: StatsFile) -> str:
    if not stats.design_rates:
        return "—"
    cells = []
    for name in ("supported_if", "contradicted_if"):
        rate = stats.design_rates.get(name)
        cells.append("—" if rate is None else f"{100 * rate.rate:.1f}%" + ("" if rate.can_fire else " (cannot fire)"))
    return " / ".join(cells)


def _seeds(stats: StatsFile) -> str:
    seeds = "/".join(str(n) for n in sorted({c.runs_per_task for c in stats.conditions.values()}))
    if stats.sequential is not None:
        seeds += f" (look {stats.sequential.stopped_at} of {len(stats.sequential.stages)})"
    return seeds


def verdicts_table(published: Published, doc: Path) -> str:
    """One row per claim: verdict (with its parts), failed controls, design false-verdict rates, seeds."""
    lines = ["| claim | verdict | failed controls | false-verdict rate at the design (supported / contradicted) "
             "| seeds per arm |",
             "|---|---|---|---|---|"]
    for claim in published.claims:
        stats = published.stats.get(claim.id)
        if stats is None:
            continue
        failed = ", ".join(f"`{name}`" for name in stats.verdict.failed_controls) or "none"
        lines.append(f"| `{stats.claim}` | {_verdict_with_parts(stats)} | {failed} | {_rates(stats)} "
                     f"| {_seeds(stats)} |")
    return "\n".join(lines)


def claims_table(published: Published, doc: Path) -> str:
    """The README's table: each claim file with its question and its verdict at the published budget."""
    lines = [f"| claim | question | verdict ({published.budget} budget) |", "|---|---|---|"]
    for claim in published.claims:
        stats = published.stats.get(claim.id)
        verdict = "no results yet" if stats is None else stats.verdict.outcome + verdict_reason(stats)
        lines.append(f"| {_link(claim, doc)} | {claim.question or claim.title} | {verdict} |")
    return "\n".join(lines)


def _budget_text(published: Published, claim: Claim) -> str:
    stats = published.stats[claim.id]
    return budget_summary(stats, claim.budget(published.budget).seeds, claim.budgets.paper.seeds)


def measured_table(published: Published, doc: Path) -> str:
    """What each claim asks and what its runs measured: the deciding number first, against the rule's threshold."""
    lines = [f"| claim | source | question | conditions | verdict ({published.budget} budget) | what we measured, "
             "the deciding number first | budget |", "|---|---|---|---|---|---|---|"]
    for claim in published.claims:
        stats = published.stats.get(claim.id)
        conditions = ", ".join(claim.label(c) for c in claim.conditions_for(published.budget))
        if stats is None:
            verdict, measured, used = "no results yet", "—", "—"
        else:
            verdict = _verdict_with_parts(stats)
            measured = "; ".join(_plain(line) for line in measured_lines(stats)) or "—"
            used = _budget_text(published, claim)
        lines.append(f"| {_link(claim, doc)} | {claim.source.reference} | {claim.question or claim.title} "
                     f"| {conditions} | {verdict} | {measured} | {used} |")
    return "\n".join(lines)


def _cost(provenance: dict[str, Any]) -> str:
    runs, seconds = provenance.get("runs"), provenance.get("wall_time_s_total")
    if not runs or seconds is None:
        return "no run recorded"
    return (f"{runs} runs, {number(seconds / 3600)} hours of one-thread run time as the manifests recorded it "
            f"({number(seconds / 60 / runs)} min per run on average)")


def results_list(published: Published, doc: Path, claim_ids: list[str]) -> str:
    """A doc's results, one item per named claim: verdict, budget, cost, what it measured, what would settle it."""
    items = []
    for claim_id in claim_ids:
        claim = published.claim(claim_id)
        stats = published.stats.get(claim_id)
        if stats is None:
            items.append(f"- {_link(claim, doc)}: no results yet at the {published.budget} budget.")
            continue
        provenance = published.provenance.get(claim_id, {})
        item = [f"- {_link(claim, doc)} ({_budget_text(published, claim)}; {_cost(provenance)}): "
                f"**{_verdict_with_parts(stats)}**{verdict_reason(stats) if stats.verdict.failed_controls else ''}."]
        item += [f"  - {_plain(line)}" for line in measured_lines(stats)]
        settling = settled_by(stats)
        if settling:
            item.append(f"  - What would settle it: {_plain(settling)}.")
        items.append("\n".join(item))
    return "\n".join(items)


def costs_table(published: Published, doc: Path) -> str:
    """Each claim's committed runs at the published budget: how many, their recorded run time, the CPUs."""
    lines = ["| claim | runs | hours of one-thread run time, as recorded | per run, mean | CPUs recorded |",
             "|---|---|---|---|---|"]
    total_runs, total_seconds = 0, 0.0
    for claim in published.claims:
        provenance = published.provenance.get(claim.id)
        if not provenance or not provenance.get("runs"):
            lines.append(f"| `{claim.id}` | 0 | — | — | — |")
            continue
        runs, seconds = int(provenance["runs"]), float(provenance["wall_time_s_total"])
        total_runs, total_seconds = total_runs + runs, total_seconds + seconds
        cpus = "; ".join(provenance.get("cpus") or []) or "—"
        lines.append(f"| `{claim.id}` | {runs} | {number(seconds / 3600)} | {number(seconds / 60 / runs)} min "
                     f"| {cpus} |")
    lines.append(f"| all | {total_runs} | {number(total_seconds / 3600)} | — | — |")
    return "\n".join(lines)


def total_cost_sentence(published: Published, doc: Path) -> str:
    """One sentence: what the published budget's committed runs took in all."""
    runs = sum(int(p.get("runs") or 0) for p in published.provenance.values())
    seconds = sum(float(p.get("wall_time_s_total") or 0.0) for p in published.provenance.values())
    return (f"The {published.budget} budget's {runs} committed runs took {number(seconds / 3600)} hours of "
            f"one-thread run time as their manifests recorded it, most with more runs than cores (per claim: "
            f"[`docs/benchmark.md`]({Path(os.path.relpath('docs/benchmark.md', doc.parent)).as_posix()}"
            f"#measured-budget-costs)).")
