"""One claim's runs -> results/<budget>/claims/<id>/stats.json (+ provenance.json). No torch, no figures (the
figures are their own stage, harness/report/figure_stage.py, which reads stats.json).

stats.json is a pure function of the runs' summaries and curves (no wall-clock, host or version data), so the
same runs give the same bytes wherever they were aggregated; provenance.json holds everything machine-specific.
"""

from __future__ import annotations

import json
import logging
import os
import zlib
from pathlib import Path
from typing import Any, cast

import numpy as np

from harness.analysis.collect import collect_runs, score_matrix
from harness.analysis.descriptive import learning_curves, performance_profile_of, run_tables
from harness.analysis.statistic_values import FamilyInputs, Value
from harness.analysis.inputs_digest import aggregation_digest, analysis_versions
from harness.spec.statistic_families import FAMILIES
from harness.spec.claims import RULE_FIELDS, Claim, reads_data_run, rules_at, parts_tested
from harness.run.diagnostics import pooled_diagnostics
from harness.analysis.design_plan import price_runs, settling_budget
from harness.analysis.claim_design import (
    DESIGN_RATE_RATIONALE, claim_design, claim_design_rates, design_rate_check, part_design_rates, seeds_to_decide,
)
from harness.analysis.design_rates import DesignRate
from harness.analysis.error_rates import verdict_error_rates
from harness.spec.run_files import (
    RunOutputError, RunRecord, dumps_json, write_text_atomic,
)
from harness.spec.runs import PROVENANCE_FILE, STATS_FILE, claim_dir, expand_runs, run_dir
from harness.analysis.preregistration import pre_registration
from harness.analysis.power import project_rule, welch_seeds_needed
from harness.statistics.intervals import (
    CONFIDENCE, DEFAULT_BOOTSTRAP_REPS, normalize,
)
from harness.analysis.stats_file import (
    BudgetFraction, Comparison, ConditionInfo, Control, Curve, DataCondition, ErrorRate, Look,
    PartResult, Power, Rules, SeedsCost, Sequential, StatsFile, TrainingDiagnostics,
    Welch, STATS_SCHEMA_VERSION, write_stats,
)
from harness.statistics.rank_interval import design_shortfall, smallest_exact_p
from harness.spec.rules import (
    AREA_POI, evaluate_rule,
    parse_rule,
)
from harness.analysis.verdict import NOT_JUDGED, ControlResult, decide, evaluate_controls

log = logging.getLogger("harness.analysis.aggregate")


def budget_fraction(claim: Claim, budget: str) -> BudgetFraction:
    """How far this budget is below the paper budget: steps per task and seeds, as fractions."""
    used, paper = claim.budget(budget), claim.budgets.paper
    tasks = claim.tasks_for(budget)
    return BudgetFraction(
        steps={t: used.steps_for(t) / paper.steps_for(t) for t in tasks
               if t in claim.tasks_for("paper") and paper.steps_for(t) > 0},
        seeds=used.seeds / paper.seeds,
        tasks=len(tasks) / len(claim.tasks_for("paper")),
    )


def budget_note(claim: Claim, budget: str) -> str:
    """One line for a verdict below the paper's budget, e.g. 'reduced budget: 5% of the paper's env steps ...'."""
    if budget == "paper":
        return ""
    fraction = budget_fraction(claim, budget)
    used, paper = claim.budget(budget), claim.budgets.paper
    parts = []
    if fraction.steps:
        steps = ", ".join(f"{task} {100 * share:.3g}%" for task, share in fraction.steps.items())
        parts.append(f"{steps} of the paper's env steps")
    parts.append(f"{used.seeds} of its {paper.seeds} seeds ({100 * fraction.seeds:.3g}%)")
    parts.append(f"{len(claim.tasks_for(budget))} of {len(claim.tasks_for('paper'))} tasks")
    return f"{budget} budget: " + "; ".join(parts)


def compute_stats(claim: Claim, budget: str, runs: dict[tuple[str, str], list[RunRecord]], *,
                  results: Path | str, look: int | None = None) -> StatsFile:
    """`look`: of a budget in stages, which look (1-based; default the last) these runs are, which sets the
    confidence of the intervals the rules read (harness/statistics/sequential.py); `results`: where the committed
    runs' manifests are read for the cost of a budget that would settle the verdict."""
    reps = claim.budget(budget).bootstrap_reps or DEFAULT_BOOTSTRAP_REPS[budget]
    tasks, conditions = claim.tasks_for(budget), claim.compared_conditions(budget)
    norm = claim.metric.normalize
    bounds = {t: (norm[t].min, norm[t].max) for t in tasks} if norm else None
    label = f"{claim.id}/{budget}"
    raw = {c: score_matrix(claim, budget, runs, c, tasks) for c in conditions}
    scores = {c: normalize(raw[c], tasks, bounds) for c in conditions}
    # Comparisons read "x improves on y": on an error metric that is x scoring lower, so they see -score.
    better = scores if claim.metric.higher_is_better else {c: -scores[c] for c in conditions}
    pairs = [(x, y) for x, y in claim.pairs() if x in conditions and y in conditions]
    # Of the intervals rules read (at a look of a staged budget, the look's); rliable's descriptive ones stay at 95%.
    confidence = claim_design(claim, budget).looks()[(look or 0) - 1][1]
    inputs = FamilyInputs(claim=claim, runs=runs, conditions=conditions, tasks=tasks, pairs=pairs, scores=scores,
                          better=better, reps=reps, label=label, confidence=confidence)
    values = family_values(inputs)
    intervals = {v.prefix: v.interval for v in values}
    statistics = {f"{v.prefix}.{field}": number for v in values for field, number in v.interval.as_dict().items()}
    sources = {v.prefix: v.source for v in values if v.source is not None}  # for the diagnostic error rates
    views = structured_views(values)
    comparisons = [Comparison(x=x, y=y, probability_of_improvement=intervals[f"probability_of_improvement.{x}.{y}"],
                              iqm_difference=intervals[f"iqm_difference.{x}.{y}"],
                              area_probability_of_improvement=intervals.get(f"{AREA_POI}.{x}.{y}"))
                   for x, y in pairs]
    curves = sample_efficiency = profile = data_curves = None
    data = claim.experiment.data_condition
    if data is not None:  # the training runs behind the models (the VAML report's Fig. 4)
        data_curves, _ = learning_curves(claim, runs, [data], tasks, None, reps, label)
    if claim.experiment_kind.trains_agents:
        curves, sample_efficiency = learning_curves(claim, runs, conditions, tasks, bounds, reps, label)
        profile = performance_profile_of(scores, conditions, norm is not None, reps, label)

    controls = evaluate_controls({name: (c.kind, c.rule) for name, c in claim.controls.items()}, statistics)
    rationales = {name: c.rationale for name, c in claim.controls.items()}
    for check in _rank_design_checks(claim, pairs, scores, confidence):
        controls.append(check)
        rationales[check.name] = RANK_DESIGN_RATIONALE
    rules = rules_at(claim, budget)  # a claim in parts: the parts this budget tests, joined
    untested = [name for name in claim.verdict.parts if name not in parts_tested(claim, budget)]
    # The resampled rates are a diagnostic of the runs' own spread; the design's rates gate
    # (harness/analysis/design_rates.py).
    error_rates = verdict_error_rates(rules, sources, seed=zlib.crc32(f"{label}/error_rates".encode()))
    held = {name: text for name, text in rules.items() if evaluate_rule(parse_rule(text), statistics)}
    design_rates = claim_design_rates(claim, budget) if budget != "smoke" else {}
    rate_check = design_rate_check(held, design_rates, claim_design(claim, budget)) if budget != "smoke" else None
    if rate_check is not None:
        controls.append(rate_check)
        rationales[rate_check.name] = DESIGN_RATE_RATIONALE
    verdict = decide(rules["supported_if"], rules["contradicted_if"], statistics, budget,
                     budget_note(claim, budget), controls, untested)
    power = settling = None
    if verdict.rules_outcome in ("inconclusive", NOT_JUDGED):  # what would settle it
        power = _power_analysis(claim, budget, rules, conditions, better, statistics, design_rates, results)
        settling = settling_budget(claim, budget, results)
    compare = claim.verdict.compare
    diagnostics = pooled_diagnostics(runs)
    return StatsFile(
        schema_version=STATS_SCHEMA_VERSION,
        claim=claim.id,
        kind=claim.experiment.kind,
        budget=budget,
        bootstrap_reps=reps,
        confidence=CONFIDENCE,
        verdict_confidence=confidence,
        metric=claim.metric.name,
        normalized=norm is not None,
        tasks=tasks,
        conditions={c: ConditionInfo(label=claim.label(c), algorithm=claim.experiment.conditions[c].algorithm,
                                     runs_per_task=int(raw[c].shape[0])) for c in conditions},
        scores={c: {t: raw[c][:, i].tolist() for i, t in enumerate(tasks)} for c in conditions},
        aggregates=views.get("aggregates", {}),
        comparisons=comparisons,
        primary_comparison=(compare.x, compare.y) if compare and (compare.x, compare.y) in pairs else None,
        statistics=dict(sorted(statistics.items())),
        verdict=verdict,
        controls=[Control.model_validate(dict(c.as_dict(), rationale=rationales[c.name])) for c in controls],
        amendments=list(claim.amendments),
        paper_values=list(claim.paper_result.values),
        paired=views.get("paired", {}),
        rules=Rules(**rules),
        error_rates={name: ErrorRate.model_validate(e) for name, e in error_rates.items()},
        design_rates=design_rates,
        pre_registration=pre_registration(claim, budget),
        parts=_part_results(claim, budget, statistics, untested),
        sequential=None,  # set by sequential_stats for a budget in stages
        power=power,
        settling_budget=settling,
        budget_fraction=budget_fraction(claim, budget),
        scalars=views.get("scalars", {}),
        tables=run_tables(claim, runs, conditions, tasks, reps, label),
        curves=curves,
        # cast: data_curves is set above whenever there is a data condition.
        data_condition=(DataCondition(name=data, label=claim.label(data),
                                      curves=cast(dict[str, dict[str, Curve]], data_curves)[data],
                                      readers=[c for c in conditions if reads_data_run(claim, c, budget)])
                        if data is not None else None),
        sample_efficiency=sample_efficiency,
        performance_profile=profile,
        training_diagnostics=(TrainingDiagnostics.model_validate(diagnostics) if diagnostics is not None else None),
    )


def family_values(inputs: FamilyInputs) -> list[Value]:
    """Every statistic family's values (FAMILIES, harness/spec/statistic_families.py), each computation once."""
    computations = dict.fromkeys(family.compute for family in FAMILIES)
    loaded = {family.compute: family.load_compute() for family in FAMILIES}
    return [value for compute in computations for value in loaded[compute](inputs)]


def structured_views(values: list[Value]) -> dict[str, Any]:
    """stats.json's nested sections (aggregates, scalars, paired) from the values that name a place in them."""
    views: dict[str, Any] = {}
    for value in values:
        if value.view:
            *path, last = value.view
            node = views
            for key in path:
                node = node.setdefault(key, {})
            node[last] = value.interval
    return views


def _part_results(claim: Claim, budget: str, statistics: dict[str, float], untested: list[str]) -> list[PartResult]:
    """Each part of a claim stated in parts: which of its rules held and whether that decides at this design."""
    results = []
    for name, part in claim.verdict.parts.items():
        held = {field: evaluate_rule(parse_rule(getattr(part, field)), statistics) for field in RULE_FIELDS}
        rates = part_design_rates(claim, budget, name) if budget != "smoke" and name not in untested else {}
        outcome: str
        if name in untested:
            outcome = "not tested"
        elif held["supported_if"] == held["contradicted_if"]:
            outcome = "inconclusive"
        else:
            field = "supported_if" if held["supported_if"] else "contradicted_if"
            decided = budget == "smoke" or rates[field].decides
            outcome = ("supported" if held["supported_if"] else "contradicted") if decided else NOT_JUDGED
        results.append(PartResult(name=name, statement=" ".join(part.statement.split()), outcome=outcome,
                                  supported_rule_held=held["supported_if"],
                                  contradicted_rule_held=held["contradicted_if"],
                                  design_rates=rates))
    return results


RANK_DESIGN_RATIONALE = (
    "built in: a rule reads P(improvement), and with few runs per arm no ranking of the scores can reach the "
    "interval's confidence (the exact permutation test's smallest p-value, prod over tasks of 1 / C(n_x + n_y, "
    "n_x), must be at most (1 - confidence) / 2)")


def _rank_design_checks(claim: Claim, pairs: list[tuple[str, str]], scores: dict[str, np.ndarray],
                        confidence: float) -> list[ControlResult]:
    """One check per pair whose P(improvement) a rule reads: can this many runs per arm reach the rules'
    confidence at all?"""
    checks = []
    for x, y in claim.pairs_read_by_rules():
        if (x, y) not in pairs:
            continue
        sizes = [(scores[x].shape[0], scores[y].shape[0])] * scores[x].shape[1]
        reason = design_shortfall(sizes, confidence)
        checks.append(ControlResult(
            f"design-can-reach-{100 * confidence:.3g}%-{x}-vs-{y}", "adequacy",
            f"smallest exact p <= {(1 - confidence) / 2:.3g}", not reason,
            {"smallest_exact_p": smallest_exact_p(sizes)}, reason))
    return checks


def _power_analysis(claim: Claim, budget: str, rules: dict[str, str], conditions: list[str],
                    scores: dict[str, np.ndarray], statistics: dict[str, float],
                    design_rates: dict[str, DesignRate], results: Path | str) -> Power:
    """Seeds the observed effect and spread would need, for each interval bound the rules this budget tests read,
    and the seeds at which each rule's design decides."""
    seeds = min(scores[c].shape[0] for c in conditions)
    projections = [p for rule, text in rules.items() for p in project_rule(rule, text, statistics, seeds)]
    design = claim_design(claim, budget)
    design_seeds: dict[str, int | None] = {}
    for rule, text in rules.items() if design_rates else ():  # none at the smoke budget: nothing to search
        rate = design_rates.get(rule)
        if rate is not None and rate.decides:
            design_seeds[rule] = design.seeds
        else:
            found = seeds_to_decide(text, design)
            design_seeds[rule] = found[0] if found else None
    more = {needed for needed in design_seeds.values() if needed is not None and needed > design.seeds}
    prices = {needed: price_runs(claim, budget, results, seeds=needed) for needed in more}  # each count once
    costs = {rule: SeedsCost(seeds=needed, runs=prices[needed].runs, cpu_hours=prices[needed].cpu_hours,
                             unpriced=list(prices[needed].unpriced), scaled_by=list(prices[needed].scaled_by))
             for rule, needed in design_seeds.items() if needed in prices}
    welch = None
    compare = claim.verdict.compare
    if compare is not None and compare.x in scores and compare.y in scores:
        # Per-seed score averaged over tasks: one number per seed index and condition (Colas et al. 2018).
        x, y = scores[compare.x].mean(axis=1), scores[compare.y].mean(axis=1)
        welch = Welch(x=compare.x, y=compare.y, effect=float(x.mean() - y.mean()),
                      sd_x=float(x.std(ddof=1)) if x.size > 1 else 0.0,
                      sd_y=float(y.std(ddof=1)) if y.size > 1 else 0.0,
                      seeds_needed=welch_seeds_needed(x, y), alpha=0.05, power=0.8)
    return Power(seeds_now=seeds, projections=projections, welch=welch, design_seeds=design_seeds,
                 design_seeds_cost=costs)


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
        "matmul_precisions": sorted({r.manifest.matmul_precision for r in records}),
        "runs": len(records),
        "wall_time_s_total": sum(r.manifest.wall_time_s for r in records),
        "wall_time_s_by_condition": {
            c: sum(r.manifest.wall_time_s for (cond, _), group in runs.items() if cond == c for r in group)
            for c in sorted({c for c, _ in runs})
        },
    }


def _unchanged_since_last(out: Path, digest: str) -> bool:
    """The outputs exist and the last aggregation recorded this inputs digest."""
    try:
        recorded = json.loads((out / PROVENANCE_FILE).read_text(encoding="utf-8")).get("inputs_digest")
    except (OSError, ValueError):
        return False
    return recorded == digest and (out / STATS_FILE).is_file()


def aggregate_claim(claim: Claim, budget: str, results: Path | str, strict: bool = False,
                    force: bool = False) -> Path:
    """Aggregate the claim's runs; skipped (outputs kept, their times renewed) where no input changed."""
    staged = claim.budget(budget).stages is not None
    done_stages = looks_to_make(claim, budget, results) if staged else 0
    seeds = claim_design(claim, budget).looks()[done_stages - 1][0] if done_stages else None
    runs = collect_runs(claim, budget, results, seeds=seeds)
    provenance = compute_provenance(runs)
    if strict and provenance["mixed_code_versions"]:
        raise RunOutputError(f"claim {claim.id!r}: runs come from {len(provenance['git_shas'])} code versions "
                             f"({', '.join(provenance['git_shas'])}) and --strict refuses the mix")
    if provenance["mixed_code_versions"]:
        log.warning("claim %s: runs come from several code versions: %s", claim.id, provenance["git_shas"])
    out = claim_dir(results, budget, claim.id)
    digest, code_files = aggregation_digest(claim, budget, runs)
    if not force and _unchanged_since_last(out, digest):
        for path in (out / PROVENANCE_FILE, out / STATS_FILE):
            os.utime(path)  # Snakemake judges by times: the kept outputs are as new as a rerun's
        log.info("claim %s (%s): inputs unchanged since the last aggregation (digest %s), outputs kept",
                 claim.id, budget, digest[:12])
        return out / STATS_FILE
    out.mkdir(parents=True, exist_ok=True)
    (out / PROVENANCE_FILE).unlink(missing_ok=True)  # its digest vouches for the outputs: none while they change
    stats = sequential_stats(claim, budget, results)[0] if staged else compute_stats(claim, budget, runs, results=results)
    write_stats(out / STATS_FILE, stats)
    provenance["inputs_digest"] = digest
    provenance["analysis_versions"] = analysis_versions()
    provenance["code_files"] = code_files
    write_text_atomic(out / PROVENANCE_FILE, dumps_json(provenance))  # last: it marks a finished aggregation
    log.info("claim %s (%s): %s", claim.id, budget, stats.verdict.text)
    return out / STATS_FILE


# -- a budget in stages (harness/statistics/sequential.py): the looks the runs made allow --------------------

DECIDED = ("supported", "contradicted")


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
        stats = compute_stats(claim, budget, runs, results=results, look=k)
        made.append(Look(look=k, seeds=looks[k - 1][0], confidence=looks[k - 1][1], outcome=stats.verdict.outcome))
        if stats.verdict.outcome in DECIDED:
            break
    per_seed = len(expand_runs(claim, budget)) // claim.budget(budget).seeds
    sequential = Sequential(stages=[n for n, _ in looks], spending=claim.budget(budget).spending, looks=made,
                            stopped_at=made[-1].look, runs_made=per_seed * made[-1].seeds,
                            runs_every_stage=per_seed * looks[-1][0])
    return stats.model_copy(update={"sequential": sequential}), runs
