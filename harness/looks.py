"""The looks of a budget whose seeds run in stages: which stage's runs decide, and the verdict at each look.

Look k reads the runs of seeds 0..n_k - 1 at the confidence its share of the error gives it
(harness/sequential.py). The claim stops at the first look whose verdict decides (supported or contradicted)
or at the last stage; Snakemake's checkpoint `look` writes each look's outcome, so the next stage's runs are
scheduled only for a claim still undecided. No torch.
"""

from __future__ import annotations

from pathlib import Path

from harness.aggregate import collect_runs, compute_stats
from harness.claims import Claim
from harness.design_rates import claim_design
from harness.results import RunRecord, dumps_json, write_text_atomic
from harness.runspec import claim_dir, expand_runs, run_dir
from harness.stats_file import Look, Sequential, StatsFile

DECIDED = ("supported", "contradicted")
LOOKS_DIR = "looks"


def look_file(results: Path | str, budget: str, claim_id: str, look: int) -> Path:
    return claim_dir(Path(results), budget, claim_id) / LOOKS_DIR / f"look{look}.json"


def look_stats(claim: Claim, budget: str, results: Path | str, look: int) -> StatsFile:
    """The claim's statistics and verdict at `look` (1-based), from the runs of that stage's seeds."""
    seeds = claim_design(claim, budget).looks()[look - 1][0]
    return compute_stats(claim, budget, collect_runs(claim, budget, results, seeds=seeds), look=look)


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


def looks_to_make(claim: Claim, budget: str, results: Path | str) -> int:
    """How many stages' runs exist complete (0 where even the first stage's do not)."""
    stages = [n for n, _ in claim_design(claim, budget).looks()]
    done = 0
    for k, seeds in enumerate(stages, start=1):
        if not all(run_dir(results, s).is_dir() for s in expand_runs(claim, budget) if s.seed < seeds):
            break
        done = k
    return done


def sequential_stats(claim: Claim, budget: str, results: Path | str
                     ) -> tuple[StatsFile, dict[tuple[str, str], list[RunRecord]]]:
    """Walk the looks over the stages whose runs exist: the verdict of the first look that decides, or of the
    last look made; with what each look said and the compute the stop saved. Returns the stats and the runs
    they read."""
    looks = claim_design(claim, budget).looks()
    available = looks_to_make(claim, budget, results)
    if available == 0:
        collect_runs(claim, budget, results, seeds=looks[0][0])  # raises, naming the missing runs
    made: list[Look] = []
    for k in range(1, available + 1):
        runs = collect_runs(claim, budget, results, seeds=looks[k - 1][0])
        stats = compute_stats(claim, budget, runs, look=k)
        made.append(Look(look=k, seeds=looks[k - 1][0], confidence=looks[k - 1][1], outcome=stats.verdict.outcome))
        if stats.verdict.outcome in DECIDED:
            break
    per_seed = len(expand_runs(claim, budget)) // claim.budget(budget).seeds
    sequential = Sequential(stages=[n for n, _ in looks], spending=claim.budget(budget).spending, looks=made,
                            stopped_at=made[-1].look, runs_made=per_seed * made[-1].seeds,
                            runs_every_stage=per_seed * looks[-1][0])
    return stats.model_copy(update={"sequential": sequential}), runs

