"""One claim's runs -> results/<budget>/claims/<id>/stats.json (+ provenance.json, figures). No torch.

stats.json is a pure function of the runs' summaries and curves (no wall-clock, host or version data), so the
same runs give the same bytes wherever they were aggregated; provenance.json holds everything machine-specific.
"""

from __future__ import annotations

import json
import logging
import os
import zlib
from collections import defaultdict
from pathlib import Path
from typing import Any, cast

import numpy as np

from harness.aggregate_inputs import aggregation_digest, analysis_versions
from harness.claims import RULE_FIELDS, Claim, reads_data_run, rules_at, parts_tested
from harness.diagnostics import pooled_diagnostics
from harness.distribution_free import median_interval, signed_rank_interval
from harness.design_plan import settling_budget
from harness.design_rates import (
    DESIGN_RATE_RATIONALE, claim_design, claim_design_rates, design_rate_check, part_design_rates,
)
from harness.error_rates import Source, verdict_error_rates
from harness.results import (
    RunOutputError, RunRecord, dumps_json, read_run, read_table, with_table_scalars, write_text_atomic,
)
from harness.runspec import claim_dir, config_hash, expand_runs, resolved_config, run_dir
from harness.preregistration import pre_registration
from harness.power import project_rule, welch_seeds_needed
from harness.stats import (
    CONFIDENCE, DEFAULT_BOOTSTRAP_REPS, Interval, aggregate_intervals, group_mean_intervals, iqm_curve,
    iqm_difference, normalize, performance_profile, t_interval,
)
from harness.stats_file import (
    BudgetFraction, Comparison, ConditionInfo, Control, Curve, DataCondition, ErrorRate, Look,
    PartResult, PerformanceProfile, Power, ProfileCurve, Rules, Sequential, StatsFile, TableRow, TrainingDiagnostics,
    Welch, STATS_SCHEMA_VERSION, write_stats,
)
from harness.rank_interval import design_shortfall, probability_of_improvement_interval, smallest_exact_p
from harness.tasks import TableSpec, task_slug
from harness.verdict import (
    AREA_POI, AREA_SCALAR, MEDIAN_EXACT, NOT_JUDGED, PAIRED_BY_SEED, PAIRED_SIGNED_RANK, T_MEAN, TASK_POI,
    ControlResult, decide, evaluate_controls, evaluate_rule, parse_rule, reports_area,
)

log = logging.getLogger("harness.aggregate")
STATS_FILE, PROVENANCE_FILE, FIGURES_DIR = "stats.json", "provenance.json", "figures"


def collect_runs(claim: Claim, budget: str, results: Path | str, seeds: int | None = None
                 ) -> dict[tuple[str, str], list[RunRecord]]:
    """Every run of the claim at this budget (`seeds`: only seeds below it, a staged budget's look), validated;
    refuses missing, corrupt or mismatched runs."""
    missing, broken, mismatched = [], [], []
    runs: dict[tuple[str, str], list[RunRecord]] = defaultdict(list)
    for spec in expand_runs(claim, budget):
        if seeds is not None and spec.seed >= seeds:
            continue
        path = run_dir(results, spec)
        if not path.is_dir():
            missing.append(str(path))
            continue
        try:
            record = with_table_scalars(read_run(path), claim.table_scalars_of(spec.condition, spec.task),
                                        claim.tables_of(spec.condition, spec.task))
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
        elif spec.condition != claim.experiment.data_condition and (
                lacking := sorted(set(claim.scalars_of(spec.condition, spec.task)) - set(s.scalars))):
            # Same configuration, older harness: a scalar added since (the data condition's are read by controls
            # only, which see a missing one as missing).
            mismatched.append(f"{path}: made before the harness reported {', '.join(lacking)} (rerun it)")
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


def _add(statistics: dict[str, float], prefix: str, interval: Interval) -> None:
    for field, value in interval.as_dict().items():
        statistics[f"{prefix}.{field}"] = value


def _aligned_curves(claim: Claim, runs: dict[tuple[str, str], list[RunRecord]], condition: str, tasks: list[str],
                    bounds: dict[str, tuple[float, float]] | None) -> tuple[list[int], np.ndarray] | None:
    """`(num_seeds, num_tasks, num_points)` normalized returns when every task shares evaluation steps."""
    per_task = [_curve_arrays(runs[(condition, t)]) for t in tasks]
    steps = per_task[0][0]
    if any(s != steps for s, _ in per_task):
        return None
    stacked = np.stack([returns for _, returns in per_task], axis=1)  # (seeds, tasks, points)
    if bounds is not None:
        low = np.array([bounds[t][0] for t in tasks])[None, :, None]
        high = np.array([bounds[t][1] for t in tasks])[None, :, None]
        stacked = (stacked - low) / (high - low)
    return steps, stacked


def _profile_taus(scores: dict[str, np.ndarray], normalized: bool) -> np.ndarray:
    values = np.concatenate([s.ravel() for s in scores.values()])
    low, high = float(values.min()), float(values.max())
    if normalized:
        low, high = min(low, 0.0), max(high, 1.0)
    if high == low:
        high = low + 1.0
    return np.linspace(low, high, 81)


def compute_stats(claim: Claim, budget: str, runs: dict[tuple[str, str], list[RunRecord]], *,
                  results: Path | str, look: int | None = None) -> StatsFile:
    """`look`: of a budget in stages, which look (1-based; default the last) these runs are, which sets the
    confidence of the intervals the rules read (harness/sequential.py); `results`: where the committed runs'
    manifests are read for the cost of a budget that would settle the verdict."""
    reps = claim.budget(budget).bootstrap_reps or DEFAULT_BOOTSTRAP_REPS[budget]
    tasks, conditions = claim.tasks_for(budget), claim.compared_conditions(budget)
    norm = claim.metric.normalize
    normalized = norm is not None
    bounds = {t: (norm[t].min, norm[t].max) for t in tasks} if norm else None
    label = f"{claim.id}/{budget}"
    raw = {c: _score_matrix(claim, budget, runs, c, tasks) for c in conditions}
    scores = {c: normalize(raw[c], tasks, bounds) for c in conditions}
    statistics: dict[str, float] = {}

    aggregates = {c: aggregate_intervals(scores[c], reps, f"{label}/aggregates/{c}", optimality_gap=normalized)
                  for c in conditions}
    for c, named in aggregates.items():
        for name, interval in named.items():
            _add(statistics, f"{name}.{c}", interval)

    pairs = [(x, y) for x, y in claim.pairs() if x in conditions and y in conditions]
    comparisons = []
    # Comparisons read "x improves on y": on an error metric that is x scoring lower, so they see -score.
    better = scores if claim.metric.higher_is_better else {c: -scores[c] for c in conditions}
    # Of the intervals rules read (at a look of a staged budget, the look's); rliable's descriptive ones stay at 95%.
    confidence = claim_design(claim, budget).looks()[(look or 0) - 1][1]
    sources: dict[str, Source] = {}  # what each verdict statistic is computed from, for the error rates
    for x, y in pairs:
        for i, task in enumerate(tasks):  # task by task, for claims the paper states per task
            one = probability_of_improvement_interval(better[x][:, [i]], better[y][:, [i]], confidence)
            _add(statistics, f"{TASK_POI}.{x}.{y}.{task_slug(task)}", one)
        poi = probability_of_improvement_interval(better[x], better[y], confidence)
        sources[f"probability_of_improvement.{x}.{y}"] = Source("poi", better[x], better[y], confidence=confidence)
        diff = iqm_difference(better[x], better[y], reps, f"{label}/iqm_difference/{x}/{y}")
        area = _area_probability_of_improvement(claim, runs, x, y, tasks, confidence, statistics, sources)
        comparisons.append(Comparison(x=x, y=y, probability_of_improvement=poi, iqm_difference=diff,
                                      area_probability_of_improvement=area))
        for name, interval in (("probability_of_improvement", poi), ("iqm_difference", diff)):
            _add(statistics, f"{name}.{x}.{y}", interval)
            if claim.verdict.compare and (x, y) == (claim.verdict.compare.x, claim.verdict.compare.y):
                _add(statistics, name, interval)
                sources["probability_of_improvement"] = sources[f"probability_of_improvement.{x}.{y}"]

    scalars = _scalar_intervals(claim, runs, conditions, tasks, reps, label, statistics, sources)
    paired = _paired_intervals(claim, runs, pairs, tasks, statistics, sources, confidence)
    data = claim.experiment.data_condition
    # The data condition (what the arms build on) is never compared, but controls may read its means.
    _t_means(claim, runs, conditions + ([data] if data else []), tasks, statistics, sources, confidence)
    tables = _tables(claim, runs, conditions, tasks, reps, label)
    curves = sample_efficiency = profile = data_curves = None
    if data is not None:  # the training runs behind the models (the VAML report's Fig. 4)
        data_curves, _ = _learning_curves(claim, runs, [data], tasks, None, reps, label)
    if claim.experiment_kind.trains_agents:
        curves, sample_efficiency = _learning_curves(claim, runs, conditions, tasks, bounds, reps, label)
        taus = _profile_taus(scores, normalized)
        profile_curves = {}
        for c in conditions:
            point, low, high = performance_profile(scores[c], taus, reps, f"{label}/profile/{c}")
            profile_curves[c] = ProfileCurve(fraction=point.tolist(), ci_low=low.tolist(), ci_high=high.tolist())
        profile = PerformanceProfile(taus=taus.tolist(), conditions=profile_curves)

    controls = evaluate_controls({name: (c.kind, c.rule) for name, c in claim.controls.items()}, statistics)
    rationales = {name: c.rationale for name, c in claim.controls.items()}
    for check in _rank_design_checks(claim, pairs, scores, confidence):
        controls.append(check)
        rationales[check.name] = RANK_DESIGN_RATIONALE
    rules = rules_at(claim, budget)  # a claim in parts: the parts this budget tests, joined
    untested = [name for name in claim.verdict.parts if name not in parts_tested(claim, budget)]
    # The resampled rates are a diagnostic of the runs' own spread; the design's rates gate (harness/design_rates.py).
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
        power = _power_analysis(claim, conditions, better, statistics)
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
        normalized=normalized,
        tasks=tasks,
        conditions={c: ConditionInfo(label=claim.label(c), algorithm=claim.experiment.conditions[c].algorithm,
                                     runs_per_task=int(raw[c].shape[0])) for c in conditions},
        scores={c: {t: raw[c][:, i].tolist() for i, t in enumerate(tasks)} for c in conditions},
        aggregates=aggregates,
        comparisons=comparisons,
        primary_comparison=(compare.x, compare.y) if compare and (compare.x, compare.y) in pairs else None,
        statistics=dict(sorted(statistics.items())),
        verdict=verdict,
        controls=[Control.model_validate(dict(c.as_dict(), rationale=rationales[c.name])) for c in controls],
        amendments=list(claim.amendments),
        paper_values=list(claim.paper_result.values),
        paired=paired,
        rules=Rules(**rules),
        error_rates={name: ErrorRate.model_validate(e) for name, e in error_rates.items()},
        design_rates=design_rates,
        pre_registration=pre_registration(claim, budget),
        parts=_part_results(claim, budget, statistics, untested),
        sequential=None,  # set by harness/looks.py for a budget in stages
        power=power,
        settling_budget=settling,
        budget_fraction=budget_fraction(claim, budget),
        scalars=scalars,
        tables=tables,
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


def _learning_curves(claim: Claim, runs: dict[tuple[str, str], list[RunRecord]], conditions: list[str],
                     tasks: list[str], bounds: dict[str, tuple[float, float]] | None, reps: int,
                     label: str) -> tuple[dict[str, dict[str, Curve]], dict[str, Curve] | None]:
    """Per task: IQM over seeds at each evaluation; across tasks (when they share evaluation steps): the IQM
    of normalized returns over all runs and tasks (rliable's sample-efficiency curve)."""
    curves: dict[str, dict[str, Curve]] = {c: {} for c in conditions}
    sample_efficiency: dict[str, Curve] | None = {}
    for c in conditions:
        for t in tasks:
            steps, returns = _curve_arrays(runs[(c, t)])
            point, low, high = iqm_curve(returns[:, None, :], reps, f"{label}/curve/{c}/{t}")
            curves[c][t] = Curve(steps=steps, iqm=point.tolist(), ci_low=low.tolist(), ci_high=high.tolist())
        aligned = _aligned_curves(claim, runs, c, tasks, bounds)
        if aligned is None or sample_efficiency is None:
            sample_efficiency = None
        else:
            steps, stacked = aligned
            point, low, high = iqm_curve(stacked, reps, f"{label}/sample_efficiency/{c}")
            sample_efficiency[c] = Curve(steps=steps, iqm=point.tolist(), ci_low=low.tolist(),
                                         ci_high=high.tolist())
    return curves, sample_efficiency


def _scalar_intervals(claim: Claim, runs: dict[tuple[str, str], list[RunRecord]], conditions: list[str],
                      tasks: list[str], reps: int, label: str, statistics: dict[str, float],
                      sources: dict[str, Source]) -> dict[str, dict[str, dict[str, Interval]]]:
    """Mean over seeds, with a 95% bootstrap CI, of every per-run scalar, per condition and task."""
    result: dict[str, dict[str, dict[str, Interval]]] = {}
    for t in tasks:
        for c in conditions:
            for name in claim.scalars_of(c, t):
                values = np.array([[r.summary.scalars[name]] for r in sorted(runs[(c, t)],
                                                                              key=lambda r: r.summary.seed)])
                point, low, high = group_mean_intervals(values, reps, f"{label}/scalar/{name}/{c}/{t}")
                interval = Interval(float(point[0]), float(low[0]), float(high[0]))
                result.setdefault(name, {}).setdefault(c, {})[task_slug(t)] = interval
                _add(statistics, f"{name}.{c}.{task_slug(t)}", interval)
                sources[f"{name}.{c}.{task_slug(t)}"] = Source("bootstrap", values[:, 0])
    return result


def _area_probability_of_improvement(claim: Claim, runs: dict[tuple[str, str], list[RunRecord]], x: str, y: str,
                                     tasks: list[str], confidence: float, statistics: dict[str, float],
                                     sources: dict[str, Source]) -> Interval | None:
    """`area_probability_of_improvement.<x>.<y>`: P(x > y) on each run's mean return over all its evaluations
    (rank-based per task, so no normalization is needed); None where an arm does not report it on every task."""
    by_task = {task_slug(t): {c: claim.scalars_of(c, t) for c in (x, y)} for t in tasks}
    if not reports_area(by_task, x, y):
        return None
    sign = 1.0 if claim.metric.higher_is_better else -1.0
    area = {c: sign * np.array([[r.summary.scalars[AREA_SCALAR] for r in sorted(runs[(c, t)],
                                                                           key=lambda r: r.summary.seed)]
                                for t in tasks], dtype=float).T for c in (x, y)}
    interval = probability_of_improvement_interval(area[x], area[y], confidence)
    _add(statistics, f"{AREA_POI}.{x}.{y}", interval)
    sources[f"{AREA_POI}.{x}.{y}"] = Source("poi", area[x], area[y], confidence=confidence)
    return interval


def _by_seed(records: list[RunRecord], name: str) -> dict[int, float]:
    return {r.summary.seed: float(r.summary.scalars[name]) for r in records}


def _t_means(claim: Claim, runs: dict[tuple[str, str], list[RunRecord]], conditions: list[str], tasks: list[str],
             statistics: dict[str, float], sources: dict[str, Source], confidence: float) -> None:
    """`mean_t.<scalar>.<c>.<task>`: every scalar's mean over seeds with a Student-t interval, and
    `median_exact.…` its median with the exact order-statistic interval; nothing where no interval exists (fewer
    than two seeds for the mean; too few to reach the confidence for the median), nor for a scalar some run lacks
    (a data run made before its algorithm reported it: a rule reading it then sees it missing)."""
    for t in tasks:
        for c in conditions:
            for name in claim.scalars_of(c, t):
                if not all(name in r.summary.scalars for r in runs[(c, t)]):
                    continue
                values = list(_by_seed(runs[(c, t)], name).values())
                interval = t_interval(values, confidence)
                if interval is not None:
                    _add(statistics, f"{T_MEAN}.{name}.{c}.{task_slug(t)}", interval)
                    sources[f"{T_MEAN}.{name}.{c}.{task_slug(t)}"] = Source("t", np.array(values),
                                                                             confidence=confidence)
                median = median_interval(values, confidence)
                if median is not None:
                    _add(statistics, f"{MEDIAN_EXACT}.{name}.{c}.{task_slug(t)}", median)


def _paired_intervals(claim: Claim, runs: dict[tuple[str, str], list[RunRecord]], pairs: list[tuple[str, str]],
                      tasks: list[str], statistics: dict[str, float], sources: dict[str, Source],
                      confidence: float) -> dict[str, dict[str, dict[str, dict[str, Interval]]]]:
    """Per pair, task and scalar both arms report: the mean over seeds of x - y, of log(x / y) (both arms
    positive) and of (x - y) / |y| at the same seed, with Student-t intervals (paired t). Seeds of one task
    share the environment, data and initial model across arms, so the per-seed difference removes what the seed
    alone decides; and with no effect the two arms of a seed are exchangeable, so x - y and log(x / y) are
    symmetric about their truth however skewed each arm is, where the t interval holds its coverage (simulated
    in tests/test_t_intervals.py). (x - y) / |y| is not symmetric, so it stays descriptive. Nothing is written
    for fewer than two seeds (no interval exists)."""
    result: dict[str, dict[str, dict[str, dict[str, Interval]]]] = {}
    for t in tasks:
        slug = task_slug(t)
        for x, y in pairs:
            for name in sorted(set(claim.scalars_of(x, t)) & set(claim.scalars_of(y, t))):
                xs, ys = _by_seed(runs[(x, t)], name), _by_seed(runs[(y, t)], name)
                seeds = sorted(set(xs) & set(ys))
                absolute, log_ratio, relative = PAIRED_BY_SEED
                families = [(absolute, [xs[k] - ys[k] for k in seeds])]
                if all(xs[k] > 0 and ys[k] > 0 for k in seeds):
                    families.append((log_ratio, [float(np.log(xs[k] / ys[k])) for k in seeds]))
                if all(ys[k] != 0 for k in seeds):
                    families.append((relative, [(xs[k] - ys[k]) / abs(ys[k]) for k in seeds]))
                centre = signed_rank_interval(families[0][1], confidence)
                if centre is not None:  # the difference's centre with its exact interval (statistics only)
                    _add(statistics, f"{PAIRED_SIGNED_RANK}.{name}.{x}.{y}.{slug}", centre)
                for family, values in families:
                    interval = t_interval(values, confidence)
                    if interval is None:
                        continue
                    _add(statistics, f"{family}.{name}.{x}.{y}.{slug}", interval)
                    sources[f"{family}.{name}.{x}.{y}.{slug}"] = Source("t", np.array(values), confidence=confidence)
                    result.setdefault(family, {}).setdefault(name, {}).setdefault(f"{x}.{y}", {})[slug] = interval
    return result


def _tables(claim: Claim, runs: dict[tuple[str, str], list[RunRecord]], conditions: list[str], tasks: list[str],
            reps: int, label: str) -> dict[str, dict[str, dict[str, list[TableRow]]]]:
    """Each run's tables: "grouped" ones pooled over seeds (mean and CI per key), "first_seed" ones kept as
    seed 0 wrote them, "per_seed" ones kept whole with a `seed` column."""
    result: dict[str, dict[str, dict[str, list[TableRow]]]] = {}
    for t in tasks:
        for c in conditions:
            for spec in claim.tables_of(c, t):
                records = sorted(runs[(c, t)], key=lambda r: r.summary.seed)
                tables = [read_table(r.path / f"{spec.name}.csv", spec.keys, spec.values) for r in records]
                if spec.summary == "first_seed":
                    rows = tables[0]
                elif spec.summary == "per_seed":
                    rows = [dict(row, seed=r.summary.seed) for r, table in zip(records, tables) for row in table]
                else:
                    rows = _grouped_rows(spec, tables, reps, f"{label}/table/{spec.name}/{c}/{t}",
                                         [r.path for r in records])
                # cast: read_table gives key columns as text and values as floats, _grouped_rows values as Intervals.
                result.setdefault(spec.name, {}).setdefault(task_slug(t), {})[c] = cast(list[TableRow], rows)
    return result


def _grouped_rows(spec: TableSpec, tables: list[list[dict[str, object]]], reps: int, label: str,
                  paths: list[Path]) -> list[dict[str, object]]:
    keys = [tuple(row[k] for k in spec.keys) for row in tables[0]]
    for table, path in zip(tables[1:], paths[1:]):
        if [tuple(row[k] for k in spec.keys) for row in table] != keys:
            raise RunOutputError(f"{path / (spec.name + '.csv')}: its rows differ from {paths[0]}'s")
    rows = [dict(zip(spec.keys, key)) for key in keys]
    for value in spec.values:
        matrix = np.array([[row[value] for row in table] for table in tables], dtype=float)  # (seeds, groups)
        point, low, high = group_mean_intervals(matrix, reps, f"{label}/{value}")
        for i, row in enumerate(rows):
            row[value] = Interval(float(point[i]), float(low[i]), float(high[i]))
    return rows


def _power_analysis(claim: Claim, conditions: list[str], scores: dict[str, np.ndarray],
                    statistics: dict[str, float]) -> Power:
    """Seeds the observed effect and spread would need, for each interval bound the rules test."""
    seeds = min(scores[c].shape[0] for c in conditions)
    projections = [p for rule in ("supported_if", "contradicted_if")
                   for p in project_rule(rule, getattr(claim.verdict, rule), statistics, seeds)]
    welch = None
    compare = claim.verdict.compare
    if compare is not None and compare.x in scores and compare.y in scores:
        # Per-seed score averaged over tasks: one number per seed index and condition (Colas et al. 2018).
        x, y = scores[compare.x].mean(axis=1), scores[compare.y].mean(axis=1)
        welch = Welch(x=compare.x, y=compare.y, effect=float(x.mean() - y.mean()),
                      sd_x=float(x.std(ddof=1)) if x.size > 1 else 0.0,
                      sd_y=float(y.std(ddof=1)) if y.size > 1 else 0.0,
                      seeds_needed=welch_seeds_needed(x, y), alpha=0.05, power=0.8)
    return Power(seeds_now=seeds, projections=projections, welch=welch)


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
    return recorded == digest and (out / STATS_FILE).is_file() and (out / FIGURES_DIR).is_dir()


def aggregate_claim(claim: Claim, budget: str, results: Path | str, strict: bool = False,
                    force: bool = False) -> Path:
    """Aggregate the claim's runs; skipped (outputs kept, their times renewed) where no input changed."""
    from harness.report.figures import draw_claim_figures  # lazily: matplotlib only where an aggregate is made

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
    digest = aggregation_digest(claim, budget, runs)
    if not force and _unchanged_since_last(out, digest):
        for path in (out / PROVENANCE_FILE, out / FIGURES_DIR, out / STATS_FILE):
            os.utime(path)  # Snakemake judges by times: the kept outputs are as new as a rerun's
        log.info("claim %s (%s): inputs unchanged since the last aggregation (digest %s), outputs kept",
                 claim.id, budget, digest[:12])
        return out / STATS_FILE
    (out / PROVENANCE_FILE).unlink(missing_ok=True)  # its digest vouches for the outputs: none while they change
    stats = sequential_stats(claim, budget, results)[0] if staged else compute_stats(claim, budget, runs, results=results)
    figures = out / FIGURES_DIR
    figures.mkdir(parents=True, exist_ok=True)
    draw_claim_figures(stats, figures)
    write_stats(out / STATS_FILE, stats)
    provenance["inputs_digest"] = digest
    provenance["analysis_versions"] = analysis_versions()
    write_text_atomic(out / PROVENANCE_FILE, dumps_json(provenance))  # last: it marks a finished aggregation
    log.info("claim %s (%s): %s", claim.id, budget, stats.verdict.text)
    return out / STATS_FILE


# -- a budget in stages (harness/sequential.py): the looks the runs made allow ---------------------------------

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
