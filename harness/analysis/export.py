"""The committed runs for one's own analysis: one tidy table (pandas), and the score matrices rliable's functions
take, read through the same validation as aggregation (a stale or corrupt run is refused, not exported). No torch.

    from harness.analysis.export import runs_frame, score_dict
    frame = runs_frame(budget="reduced")                  # every evaluation of every run, with its run's scalars
    scores = score_dict("sac-reference", budget="reduced")  # {condition: (runs x tasks)}, as stats.json's scores
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from harness.analysis.collect import collect_runs
from harness.spec.claims import Claim, claim_paths, load_claim
from harness.spec.runs import claim_dir
from harness.statistics.intervals import normalize

RUN_COLUMNS = ("claim", "condition", "task", "seed", "budget", "step", "return")
"""The columns every row has; each run's scalars follow, one column per scalar name (sorted), empty where a run
does not report it. A run without evaluations (a study, a model fit) is one row with no step or return."""


def exported_claims(claims_dir: Path | str = "claims", results: Path | str = "results", budget: str = "reduced",
                    claim_ids: list[str] | None = None) -> list[Claim]:
    """The selected claims (default: every claim file whose aggregate exists at `budget`: its runs are complete)."""
    paths = claim_paths(claims_dir)
    if claim_ids:
        known = {path.stem: path for path in paths}
        unknown = [i for i in claim_ids if i not in known]
        if unknown:
            raise ValueError(f"--claim {unknown[0]}: no claim file (known: {', '.join(known)})")
        return [load_claim(known[i]) for i in claim_ids]
    return [load_claim(path) for path in paths if (claim_dir(results, budget, path.stem) / "stats.json").is_file()]


def runs_frame(results: Path | str = "results", budget: str = "reduced", claims_dir: Path | str = "claims",
               claim_ids: list[str] | None = None) -> pd.DataFrame:
    """Every evaluation of every run of the selected claims as one long table (RUN_COLUMNS, then the scalars)."""
    rows: list[dict[str, object]] = []
    for claim in exported_claims(claims_dir, results, budget, claim_ids):
        runs = collect_runs(claim, budget, results)
        for (condition, task), records in sorted(runs.items(), key=lambda item: (
                claim.conditions_for(budget).index(item[0][0]), claim.tasks_for(budget).index(item[0][1]))):
            for record in sorted(records, key=lambda r: r.summary.seed):
                base = {"claim": claim.id, "condition": condition, "task": task, "seed": record.summary.seed,
                        "budget": budget, **record.summary.scalars}
                points: list[tuple[int | None, float | None]] = [(p.step, p.return_mean) for p in record.curve]
                rows += [{**base, "step": step, "return": value} for step, value in points or [(None, None)]]
    scalars = sorted({key for row in rows for key in row} - set(RUN_COLUMNS))
    frame = pd.DataFrame(rows, columns=[*RUN_COLUMNS, *scalars])
    return frame.astype({"seed": "int64", "step": "Int64", "return": "float64"})


def score_dict(claim_id: str, budget: str = "reduced", results: Path | str = "results",
               claims_dir: Path | str = "claims", normalized: bool = True) -> dict[str, np.ndarray]:
    """{condition: (runs x tasks)} of the claim's metric, rows in seed order and columns in the claim's task
    order, normalized as the claim's metric says (where it does and `normalized`): what rliable's
    `get_interval_estimates` and `probability_of_improvement` take, and what stats.json's aggregates came from."""
    claim = exported_claims(claims_dir, results, budget, [claim_id])[0]
    runs = collect_runs(claim, budget, results)
    tasks = claim.tasks_for(budget)
    norm = claim.metric.normalize
    bounds = {t: (norm[t].min, norm[t].max) for t in tasks} if norm and normalized else None
    scores = {}
    for condition in claim.compared_conditions(budget):
        columns = [[r.summary.metric.value for r in sorted(runs[(condition, t)], key=lambda r: r.summary.seed)]
                   for t in tasks]
        scores[condition] = normalize(np.array(columns, dtype=float).T, tasks, bounds)
    return scores


def write_frame(frame: pd.DataFrame, path: Path | str) -> None:
    """CSV (any other suffix) or Parquet (`.parquet`, needs pyarrow); written whole to a temporary file first, so a
    failed export leaves nothing half-written."""
    path = Path(path)
    partial = path.with_name(f".{path.name}.partial")
    try:
        if path.suffix == ".parquet":
            try:
                frame.to_parquet(partial, index=False)
            except ImportError:
                raise ValueError(f"{path}: writing Parquet needs pyarrow (pip install pyarrow); or export to .csv")
        else:
            frame.to_csv(partial, index=False)
        partial.replace(path)
    finally:
        partial.unlink(missing_ok=True)
