"""The verdicts-at-a-glance table of docs/claims.md, rendered from the committed stats.json files, so that the doc
cannot disagree with the results (`harness docs` writes it; tests/test_docs_current.py checks it)."""

from __future__ import annotations

from pathlib import Path
from typing import Iterable

from harness.stats_file import StatsFile

GLANCE_BEGIN = "<!-- BEGIN GENERATED VERDICTS (harness docs) -->"
GLANCE_END = "<!-- END GENERATED VERDICTS -->"


def _verdict(stats: StatsFile) -> str:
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


def glance_table(stats_files: Iterable[StatsFile]) -> str:
    """One row per claim: verdict (with its parts), failed controls, design false-verdict rates, seeds."""
    lines = [GLANCE_BEGIN, "",
             "| claim | verdict | failed controls | false-verdict rate at the design (supported / contradicted) "
             "| seeds per arm |",
             "|---|---|---|---|---|"]
    for stats in stats_files:
        failed = ", ".join(f"`{name}`" for name in stats.verdict.failed_controls) or "none"
        seeds = sorted({c.runs_per_task for c in stats.conditions.values()})
        seeds_text = "/".join(str(n) for n in seeds)
        if stats.sequential is not None:
            seeds_text += f" (look {stats.sequential.stopped_at} of {len(stats.sequential.stages)})"
        lines.append(f"| `{stats.claim}` | {_verdict(stats)} | {failed} | {_rates(stats)} | {seeds_text} |")
    return "\n".join(lines + ["", GLANCE_END]) + "\n"


def update_glance(doc: Path, stats_files: Iterable[StatsFile]) -> None:
    """Replace the generated block of `doc` with the table rendered from `stats_files`."""
    text = doc.read_text(encoding="utf-8")
    start, end = text.index(GLANCE_BEGIN), text.index(GLANCE_END) + len(GLANCE_END)
    doc.write_text(text[:start] + glance_table(stats_files).rstrip("\n") + text[end:], encoding="utf-8")
