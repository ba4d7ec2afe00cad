"""One claim's runs -> results/<budget>/claims/<id>/stats.json (+ provenance.json, figures). No torch.

stats.json is a pure function of the runs' summaries and curves (no wall-clock, host or version data), so the
same runs give the same bytes wherever they were aggregated; provenance.json holds everything machine-specific.
"""

from __future__ import annotations

import logging
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from harness.claims import Claim
from harness.results import RunOutputError, RunRecord, dumps_json, read_run, write_text_atomic
from harness.runspec import claim_dir, config_hash, expand_runs, resolved_config, run_dir
from harness.stats import (
    CONFIDENCE, DEFAULT_BOOTSTRAP_REPS, aggregate_intervals, iqm_curve, iqm_difference, normalize,
    probability_of_improvement,
)
from harness.verdict import decide

log = logging.getLogger("harness.aggregate")
STATS_SCHEMA_VERSION = 1
STATS_FILE, PROVENANCE_FILE, FIGURES_DIR = "stats.json", "provenance.json", "figures"


def collect_runs(claim: Claim, budget: str, results: Path | str) -> dict[tuple[str, str], list[RunRecord]]:
    """Every run of the claim at this budget, validated; refuses missing, corrupt or mismatched runs."""
    missing, broken, mismatched = [], [], []
    runs: dict[tuple[str, str], list[RunRecord]] = defaultdict(list)
    for spec in expand_runs(claim, budget):
        path = run_dir(results, spec)
        if not path.is_dir():
            missing.append(str(path))
            continue
        try:
            record = read_run(path)
        except RunOutputError as error:
            broken.append(str(error))
            continue
        expected = config_hash(resolved_config(claim, spec))
        s = record.summary
        if (s.claim, s.condition, s.task, s.seed, s.budget) != (spec.claim, spec.condition, spec.task, spec.seed,
                                                                 spec.budget):
            mismatched.append(f"{path}: summary.json describes another run ({s.claim}/{s.condition}/{s.task}/"
                              f"seed{s.seed}, {s.budget})")
        elif s.config_hash != expected:
            mismatched.append(f"{path}: made with config {s.config_hash}, the claim now gives {expected} (rerun it)")
        else:
            runs[(spec.condition, spec.task)].append(record)
    problems = []
    if missing:
        problems.append(f"{len(missing)} run(s) missing:\n  " + "\n  ".join(missing))
    if broken:
        problems.append(f"{len(broken)} run(s) unreadable:\n  " + "\n  ".join(broken))
    if mismatched:
        problems.append(f"{len(mismatched)} run(s) disagree with the claim's configuration:\n  " +
                        "\n  ".join(mismatched))
    if problems:
        raise RunOutputError(f"cannot aggregate claim {claim.id!r} at budget {budget!r}: " + "\n".join(problems))
    return runs


def _score_matrix(claim: Claim, budget: str, runs: dict[tuple[str, str], list[RunRecord]], condition: str,
                  tasks: list[str]) -> np.ndarray:
    """`(num_seeds, num_tasks)`: row k holds seed k on every task (rliable stratifies by task column)."""
    columns = []
    for task in tasks:
        by_seed = sorted(runs[(condition, task)], key=lambda r: r.summary.seed)
        columns.append([r.summary.metric.value for r in by_seed])
    return np.array(columns, dtype=float).T


def _curve_arrays(runs: list[RunRecord]) -> tuple[list[int], np.ndarray]:
    ordered = sorted(runs, key=lambda r: r.summary.seed)
    steps = [p.step for p in ordered[0].curve]
    for record in ordered[1:]:
        if [p.step for p in record.curve] != steps:
            raise RunOutputError(f"{record.path}: evaluation steps differ from {ordered[0].path}")
    return steps, np.array([[p.return_mean for p in r.curve] for r in ordered], dtype=float)


def budget_fraction(claim: Claim, budget: str) -> dict[str, Any]:
    """How far this budget is below the paper budget: steps per task and seeds, as fractions."""
    used, paper = claim.budget(budget), claim.budgets.paper
    tasks = claim.tasks_for(budget)
    return {
        "steps": {t: used.steps_for(t) / paper.steps_for(t) for t in tasks if t in claim.tasks_for("paper")},
        "seeds": used.seeds / paper.seeds,
        "tasks": len(tasks) / len(claim.tasks_for("paper")),
    }


def compute_stats(claim: Claim, budget: str, runs: dict[tuple[str, str], list[RunRecord]]) -> dict[str, Any]:
    reps = claim.budget(budget).bootstrap_reps or DEFAULT_BOOTSTRAP_REPS[budget]
    tasks, conditions = claim.tasks_for(budget), claim.conditions_for(budget)
    norm = claim.metric.normalize
    bounds = {t: (norm[t].min, norm[t].max) for t in tasks} if norm else None
    raw = {c: _score_matrix(claim, budget, runs, c, tasks) for c in conditions}
    scores = {c: normalize(raw[c], tasks, bounds) for c in conditions}

    aggregates = {c: aggregate_intervals(scores[c], reps, f"{claim.id}/{budget}/aggregates/{c}") for c in conditions}
    statistics: dict[str, float] = {}
    for c, named in aggregates.items():
        for name, interval in named.items():
            for field, value in interval.as_dict().items():
                statistics[f"{name}.{c}.{field}"] = value

    comparison = None
    compare = claim.verdict.compare
    if compare is not None and compare.x in conditions and compare.y in conditions:
        x, y = scores[compare.x], scores[compare.y]
        poi = probability_of_improvement(x, y, reps, f"{claim.id}/{budget}/poi")
        diff = iqm_difference(x, y, reps, f"{claim.id}/{budget}/iqm_difference")
        comparison = {"x": compare.x, "y": compare.y, "probability_of_improvement": poi.as_dict(),
                      "iqm_difference": diff.as_dict()}
        for name, interval in (("probability_of_improvement", poi), ("iqm_difference", diff)):
            for field, value in interval.as_dict().items():
                statistics[f"{name}.{field}"] = value

    curves: dict[str, dict[str, Any]] = {c: {} for c in conditions}
    for c in conditions:
        for t in tasks:
            steps, returns = _curve_arrays(runs[(c, t)])
            point, low, high = iqm_curve(returns[:, None, :], reps, f"{claim.id}/{budget}/curve/{c}/{t}")
            curves[c][t] = {"steps": steps, "iqm": point.tolist(), "ci_low": low.tolist(), "ci_high": high.tolist()}

    verdict = decide(claim.verdict.supported_if, claim.verdict.contradicted_if, statistics, budget)
    return {
        "schema_version": STATS_SCHEMA_VERSION,
        "claim": claim.id,
        "budget": budget,
        "bootstrap_reps": reps,
        "confidence": CONFIDENCE,
        "metric": claim.metric.name,
        "normalized": norm is not None,
        "tasks": tasks,
        "conditions": {c: {"label": claim.label(c), "algorithm": claim.experiment.conditions[c].algorithm,
                           "runs_per_task": int(raw[c].shape[0])} for c in conditions},
        "scores": {c: {t: raw[c][:, i].tolist() for i, t in enumerate(tasks)} for c in conditions},
        "aggregates": {c: {n: iv.as_dict() for n, iv in named.items()} for c, named in aggregates.items()},
        "comparison": comparison,
        "statistics": dict(sorted(statistics.items())),
        "verdict": verdict.as_dict(),
        "rules": {"supported_if": claim.verdict.supported_if, "contradicted_if": claim.verdict.contradicted_if},
        "budget_fraction": budget_fraction(claim, budget),
        "curves": curves,
    }


def compute_provenance(runs: dict[tuple[str, str], list[RunRecord]]) -> dict[str, Any]:
    records = [r for group in runs.values() for r in group]
    shas = sorted({r.manifest.git_sha for r in records})
    return {
        "git_shas": shas,
        "mixed_code_versions": len(shas) > 1,
        "any_dirty": any(bool(r.manifest.git_dirty) for r in records),
        "versions": sorted({tuple(sorted(r.manifest.versions.items())) for r in records}),
        "hosts": sorted({str(r.manifest.host.get("hostname")) for r in records}),
        "cpus": sorted({str(r.manifest.host.get("cpu")) for r in records}),
        "threads": sorted({r.manifest.threads for r in records}),
        "runs": len(records),
        "wall_time_s_total": sum(r.manifest.wall_time_s for r in records),
        "wall_time_s_by_condition": {
            c: sum(r.manifest.wall_time_s for (cond, _), group in runs.items() if cond == c for r in group)
            for c in sorted({c for c, _ in runs})
        },
    }


def aggregate_claim(claim: Claim, budget: str, results: Path | str, strict: bool = False) -> Path:
    runs = collect_runs(claim, budget, results)
    provenance = compute_provenance(runs)
    if strict and provenance["mixed_code_versions"]:
        raise RunOutputError(f"claim {claim.id!r}: runs come from {len(provenance['git_shas'])} code versions "
                             f"({', '.join(provenance['git_shas'])}) and --strict refuses the mix")
    if provenance["mixed_code_versions"]:
        log.warning("claim %s: runs come from several code versions: %s", claim.id, provenance["git_shas"])
    stats = compute_stats(claim, budget, runs)
    out = claim_dir(results, budget, claim.id)
    figures = out / FIGURES_DIR
    figures.mkdir(parents=True, exist_ok=True)
    from harness.report.figures import draw_claim_figures

    draw_claim_figures(stats, figures)
    write_text_atomic(out / PROVENANCE_FILE, dumps_json(provenance))
    write_text_atomic(out / STATS_FILE, dumps_json(stats))  # last: its presence marks a finished aggregation
    log.info("claim %s (%s): %s", claim.id, budget, stats["verdict"]["text"])
    return out / STATS_FILE
