"""One look of a budget whose seeds run in stages, as Snakemake's checkpoint `look` writes it: the verdict at that
look and whether the next stage's runs are needed.

Look k reads the runs of seeds 0..n_k - 1 at the confidence its share of the error gives it
(harness/statistics/sequential.py); the final aggregate walks the looks the same way (harness/analysis/aggregate.py,
`sequential_stats`), stopping at the first that decides or at the last stage. No torch.
"""

from __future__ import annotations

from pathlib import Path

from harness.analysis.aggregate import DECIDED, compute_stats
from harness.analysis.collect import collect_runs
from harness.spec.claims import Claim
from harness.analysis.claim_design import claim_design
from harness.spec.run_files import dumps_json, write_text_atomic
from harness.spec.runs import claim_dir
from harness.analysis.stats_file import StatsFile

LOOKS_DIR = "looks"


def look_file(results: Path | str, budget: str, claim_id: str, look: int) -> Path:
    return claim_dir(Path(results), budget, claim_id) / LOOKS_DIR / f"look{look}.json"


def look_stats(claim: Claim, budget: str, results: Path | str, look: int) -> StatsFile:
    """The claim's statistics and verdict at `look` (1-based), from the runs of that stage's seeds."""
    seeds = claim_design(claim, budget).looks()[look - 1][0]
    return compute_stats(claim, budget, collect_runs(claim, budget, results, seeds=seeds), results=results,
                         look=look)


def write_look(claim: Claim, budget: str, results: Path | str, look: int) -> Path:
    """The look's outcome as JSON (`decided`: whether the next stage is needed), for the pipeline's checkpoint."""
    stats = look_stats(claim, budget, results, look)
    path = look_file(results, budget, claim.id, look)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, dumps_json({"claim": claim.id, "budget": budget, "look": look,
                                        "seeds": stats.conditions[next(iter(stats.conditions))].runs_per_task,
                                        "outcome": stats.verdict.outcome,
                                        "decided": stats.verdict.outcome in DECIDED}))
    return path
