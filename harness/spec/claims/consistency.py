"""Cross-field checks of a claim whose every field is valid (tasks, conditions, budgets, data condition, verdict
rules), run by harness/spec/claims/loading.py after the schema's; each failure is a FieldError naming the field."""

from __future__ import annotations

import math
from typing import Union, cast

from pydantic import ValidationError

from harness.spec.algorithms import ALGORITHMS
from harness.spec.claims.errors import describe_error
from harness.spec.claims.schema import BUDGET_NAMES, Budget, Claim, Compare, joined_rules
from harness.spec.tasks import (
    CONDITION_NAME, SNAPSHOT_FIT_SCALARS, TaskInfo, UnknownTask, is_task, task_info, task_slug,
)
from harness.spec.field_error import FieldError
from harness.spec.rule_logic import (
    can_fail, can_hold, can_hold_together, every_branch_tests, leaves, nominal_false_verdict_rate, reads_points_only,
    rejects_a_hypothesis,
)
from harness.spec.rules import FALSE_VERDICT_AIM, Comparison, Rule, RuleError, parse_rule, check_rule, rule_statistics
from harness.spec.statistic_families import (
    CALIBRATED_FAMILIES, statistic_range, statistic_vocabulary, uncalibrated_bounds,
)


def check_consistency(claim: Claim) -> None:
    """Raise a FieldError (its field from the claim's root) at the first check the claim fails."""
    _check_tasks(claim)
    _check_conditions(claim)
    for budget_name in BUDGET_NAMES:
        _check_budget(claim, budget_name)
    _check_data_condition(claim)
    _check_verdict(claim)
    _check_paper_values(claim)


def _check_tasks(claim: Claim) -> None:
    slugs: dict[str, str] = {}
    for i, task in enumerate(claim.experiment.tasks):
        try:
            info = task_info(task)
        except UnknownTask as error:
            raise FieldError(f"experiment.tasks[{i}]", str(error)) from None
        task_kind = claim.experiment_kind.task_kind
        if info.kind != task_kind:
            raise FieldError(f"experiment.tasks[{i}]", f"{task!r} is a {info.kind} task, not {task_kind}")
        scalars = SNAPSHOT_FIT_SCALARS if claim.experiment_kind.fits_on_runs else info.scalars
        if claim.metric.name not in scalars:
            raise FieldError("metric.name", f"{claim.metric.name!r} is not a scalar of task {task!r} "
                             f"(it has: {', '.join(scalars)})")
        slug = task_slug(task)
        if slug in slugs:
            raise FieldError(f"experiment.tasks[{i}]", f"{task!r} repeats {slugs[slug]!r} (same path component)")
        slugs[slug] = task
    for task in claim.experiment.env_kwargs:
        if task not in claim.experiment.tasks:
            raise FieldError(f"experiment.env_kwargs.{task}", "not one of experiment.tasks")
    if claim.metric.normalize is not None:
        missing = [t for t in claim.experiment.tasks if t not in claim.metric.normalize]
        extra = [t for t in claim.metric.normalize if t not in claim.experiment.tasks]
        if extra:
            raise FieldError(f"metric.normalize.{extra[0]}", "not one of experiment.tasks")
        if missing:
            raise FieldError("metric.normalize", f"missing task {missing[0]!r} (normalize every task or none)")
        for task, norm in claim.metric.normalize.items():
            if not norm.max > norm.min:
                raise FieldError(f"metric.normalize.{task}", "max must be greater than min")


def _check_data_condition(claim: Claim) -> None:
    data = claim.experiment.data_condition
    if not claim.experiment_kind.fits_on_runs:
        for name in BUDGET_NAMES:
            if claim.budget(name).snapshot_every is not None:
                raise FieldError(f"budgets.{name}.snapshot_every", "only model_fit_on_runs claims have it")
        if claim.experiment_kind.trains_agents:
            _check_pretraining(claim)
        elif data is not None:
            raise FieldError("experiment.data_condition", "only rl and model_fit_on_runs claims have one")
        return
    assert data is not None  # _check_conditions, which runs first, requires it of a model_fit_on_runs claim
    for name in BUDGET_NAMES:
        budget = claim.budget(name)
        if budget.snapshot_every is None:
            raise FieldError(f"budgets.{name}.snapshot_every", "required field missing (model_fit_on_runs)")
        if budget.conditions is not None and data not in budget.conditions:
            raise FieldError(f"budgets.{name}.conditions", f"must include the data condition {data!r}")
        for task in claim.tasks_for(name):
            if getattr(claim.hyperparameters_for(data, name), "buffer_size", 0) < budget.steps_for(task):
                raise FieldError(f"experiment.conditions.{data}.hyperparameters.buffer_size",
                                 f"must hold every step of budget {name!r} (snapshots index the final replay)")


def reads_data_run(claim: Claim, condition: str, budget: str) -> bool:
    """Whether a condition's runs read the data condition's runs (same task, seed and budget)."""
    data = claim.experiment.data_condition
    if data is None or condition == data:
        return False
    return claim.experiment_kind.fits_on_runs or _reads_pretrained(claim, condition, budget)


def _reads_pretrained(claim: Claim, condition: str, budget: str) -> bool:
    """Whether a condition's hyperparameters ask for its data condition's trained policy."""
    return claim.hyperparameters_for(condition, budget).reads_pretrained


def _check_pretraining(claim: Claim) -> None:
    """An rl claim's data condition pretrains an LSP that the conditions reading it continue or build on."""
    data = claim.experiment.data_condition
    for name in BUDGET_NAMES:
        budget = claim.budget(name)
        readers = [c for c in claim.conditions_for(name) if c != data and _reads_pretrained(claim, c, name)]
        if data is None:
            if readers:
                raise FieldError(f"experiment.conditions.{readers[0]}.hyperparameters",
                                 "reads a pretrained policy: the claim needs experiment.data_condition")
            if budget.data_steps is not None:
                raise FieldError(f"budgets.{name}.data_steps", "only claims with a data condition have it")
            continue
        if readers and data not in claim.conditions_for(name):
            raise FieldError(f"budgets.{name}.conditions", f"must include the data condition {data!r}")
        _check_steps(f"budgets.{name}.data_steps", budget.data_steps, claim.tasks_for(name))
        for task in claim.tasks_for(name):
            if budget.eval_every is not None and budget.eval_every > budget.data_steps_for(task):
                raise FieldError(f"budgets.{name}.data_steps", f"is below eval_every for {task!r}")
    if data is None:
        return
    if data not in claim.experiment.conditions:
        raise FieldError("experiment.data_condition", f"{data!r} is not one of experiment.conditions")
    condition = claim.experiment.conditions[data]
    if not ALGORITHMS[condition.algorithm].pretrains_for_others or condition.hyperparameters.reads_pretrained:
        able = ", ".join(a.name for a in ALGORITHMS.values() if a.pretrains_for_others)
        raise FieldError(f"experiment.conditions.{data}",
                         f"an rl claim's data condition must be a fresh run of {able} (it is what the others build on)")


def _check_steps(field: str, steps: Union[int, dict[str, int], None], tasks: list[str]) -> None:
    if steps is None:
        return
    if isinstance(steps, int):
        if steps < 1:
            raise FieldError(field, "must be ≥ 1")
        return
    for task, value in steps.items():
        if task not in tasks:
            raise FieldError(f"{field}.{task}", "not one of this budget's tasks")
        if value < 1:
            raise FieldError(f"{field}.{task}", "must be ≥ 1")
    missing = [t for t in tasks if t not in steps]
    if missing:
        raise FieldError(field, f"missing task {missing[0]!r}")


def _check_conditions(claim: Claim) -> None:
    data = claim.experiment.data_condition
    fits_on_runs = claim.experiment_kind.fits_on_runs
    if fits_on_runs and data not in claim.experiment.conditions:
        raise FieldError("experiment.data_condition", "required field missing (a model_fit_on_runs claim needs it)"
                         if data is None else f"{data!r} is not one of experiment.conditions")
    # cast: a model_fit_on_runs claim's data condition was just checked to be one of the conditions (not None).
    if fits_on_runs and not ALGORITHMS[claim.experiment.conditions[cast(str, data)].algorithm].snapshots_for_fits:
        able = ", ".join(a.name for a in ALGORITHMS.values() if a.snapshots_for_fits)
        raise FieldError(f"experiment.conditions.{data}.algorithm",
                         f"the data condition must run {able} (its snapshots hold a soft actor-critic's networks)")
    for name, condition in claim.experiment.conditions.items():
        if not CONDITION_NAME.match(name) or len(name) > 64:
            raise FieldError(f"experiment.conditions.{name}", "condition names must match [a-z0-9][a-z0-9_-]*")
        if fits_on_runs and name == data:
            continue
        if ALGORITHMS[condition.algorithm].kind != claim.experiment.kind:
            raise FieldError(
                f"experiment.conditions.{name}.algorithm",
                f"{condition.algorithm!r} runs {ALGORITHMS[condition.algorithm].kind!r} experiments, "
                f"not {claim.experiment.kind!r}",
            )
        for task in claim.experiment.tasks if claim.experiment_kind.trains_agents else ():
            info = task_info(task)
            assert isinstance(info, TaskInfo)  # rl tasks are checked to exist before this (_check_tasks)
            analysis = info.analysis
            if analysis is not None and analysis.reads_replay and not ALGORITHMS[condition.algorithm].keeps_replay:
                raise FieldError(f"experiment.conditions.{name}.algorithm",
                                 f"{condition.algorithm!r} keeps no replay buffer, which {task}'s analysis "
                                 f"{analysis.name} reads (algorithms with keeps_replay: "
                                 f"{', '.join(a.name for a in ALGORITHMS.values() if a.keeps_replay)})")


def _check_subset(field: str, values: list[str] | None, allowed: list[str], what: str) -> None:
    for i, value in enumerate(values or []):
        if value not in allowed:
            raise FieldError(f"{field}[{i}]", f"{value!r} is not one of {what}")
    if values and len(set(values)) != len(values):
        raise FieldError(field, "repeats an entry")


def _check_rl_budget(claim: Claim, name: str, budget: Budget, tasks: list[str]) -> None:
    prefix = f"budgets.{name}"
    for field in ("steps", "eval_every", "eval_episodes"):
        if getattr(budget, field) is None:
            raise FieldError(f"{prefix}.{field}", "required field missing (an rl budget needs it)")
    _check_steps(f"{prefix}.steps", budget.steps, tasks)
    assert budget.eval_every is not None  # checked just above
    for task in tasks:
        if budget.eval_every > budget.steps_for(task):
            raise FieldError(f"{prefix}.eval_every", f"is larger than the steps of {task!r}: no evaluation would run")
        evaluations = budget.steps_for(task) // budget.eval_every
        if claim.metric.last_evals > evaluations:
            raise FieldError(
                "metric.last_evals", f"{claim.metric.last_evals} > the {evaluations} evaluations of budget {name!r}"
            )


def _check_budget(claim: Claim, name: str) -> None:
    stages = claim.budget(name).stages
    if stages is not None and (any(b <= a for a, b in zip(stages, stages[1:])) or stages[0] < 2
                               or stages[-1] != claim.budget(name).seeds):
        raise FieldError(f"budgets.{name}.stages", "must increase, start at 2 seeds or more and end at the "
                         f"budget's seeds ({claim.budget(name).seeds})")
    budget: Budget = getattr(claim.budgets, name)
    prefix = f"budgets.{name}"
    _check_subset(f"{prefix}.tasks", budget.tasks, claim.experiment.tasks, "experiment.tasks")
    _check_subset(f"{prefix}.conditions", budget.conditions, list(claim.experiment.conditions),
                  "experiment.conditions")
    tasks = claim.tasks_for(name)
    if claim.experiment_kind.runs_in_env:
        _check_rl_budget(claim, name, budget, tasks)
    else:
        for field in ("steps", "eval_every", "eval_episodes"):
            if getattr(budget, field) is not None:
                raise FieldError(f"{prefix}.{field}", f"only rl budgets have it ({claim.experiment.kind} runs no env)")
    for condition, override in budget.overrides.items():
        if condition not in claim.experiment.conditions:
            raise FieldError(f"{prefix}.overrides.{condition}", "not one of experiment.conditions")
        try:
            claim.hyperparameters_for(condition, name)
        except ValidationError as error:
            field, message = describe_error(error.errors()[0], override)
            raise FieldError(f"{prefix}.overrides.{condition}.{field}".rstrip("."), message) from None


def _check_pair(field: str, pair: Compare, conditions: list[str]) -> None:
    for side in ("x", "y"):
        if getattr(pair, side) not in conditions:
            raise FieldError(f"{field}.{side}", f"{getattr(pair, side)!r} is not a condition")
    if pair.x == pair.y:
        raise FieldError(field, "x and y must differ")


def _check_paper_values(claim: Claim) -> None:
    for i, value in enumerate(claim.paper_result.values):
        field = f"paper_result.values[{i}]"
        if value.task not in claim.experiment.tasks:
            raise FieldError(f"{field}.task", f"{value.task!r} is not one of experiment.tasks")
        if value.condition is not None and value.condition not in claim.experiment.conditions:
            raise FieldError(f"{field}.condition", f"{value.condition!r} is not one of experiment.conditions")
        if value.steps is not None and not claim.experiment_kind.trains_agents:
            raise FieldError(f"{field}.steps", f"a {claim.experiment.kind} claim has no training steps")


def _check_verdict(claim: Claim) -> None:
    conditions = [c for c in claim.experiment.conditions if c != claim.experiment.data_condition]
    for i, pair in enumerate(claim.experiment.comparisons):
        _check_pair(f"experiment.comparisons[{i}]", pair, conditions)
    if claim.verdict.compare is not None:
        _check_pair("verdict.compare", claim.verdict.compare, conditions)
    vocabulary = rule_vocabulary(claim)
    rules = {f"verdict.{field}": getattr(claim.verdict, field) for field in ("supported_if", "contradicted_if")}
    for name, control in claim.controls.items():
        if not CONDITION_NAME.match(name) or len(name) > 64:
            raise FieldError(f"controls.{name}", "control names must match [a-z0-9][a-z0-9_-]*")
        rules[f"controls.{name}.rule"] = control.rule
    for name, part in claim.verdict.parts.items():
        if not CONDITION_NAME.match(name) or len(name) > 64:
            raise FieldError(f"verdict.parts.{name}", "part names must match [a-z0-9][a-z0-9_-]*")
        rules |= {f"verdict.parts.{name}.{field}": getattr(part, field) for field in RULE_FIELDS}
    parsed = {}
    for field, text in rules.items():
        try:
            parsed[field] = check_rule(text, vocabulary)
            _check_can_hold_and_fail(parsed[field])
            _check_calibrated(parsed[field])
        except RuleError as error:
            raise FieldError(field, str(error)) from None
    for field in ("verdict.supported_if", "verdict.contradicted_if"):
        _check_nominal_rate(field, parsed[field], claim.verdict.confidence)
    for prefix in ["verdict."] + [f"verdict.parts.{name}." for name in claim.verdict.parts]:
        if can_hold_together(parsed[f"{prefix}supported_if"], parsed[f"{prefix}contradicted_if"]):
            raise FieldError(f"{prefix}contradicted_if", "can hold together with supported_if (some statistics, "
                             "with ci_low <= point <= ci_high, satisfy both): make the rules exclusive")
    for budget_name in (b for b in BUDGET_NAMES if b != "smoke"):  # smoke is plumbing: its verdict is never read
        produced = rule_vocabulary(claim, budget_name)
        if claim.verdict.parts and budget_name != "paper":  # a part whose tasks a budget leaves out is not tested
            if not parts_tested(claim, budget_name):
                raise FieldError(f"budgets.{budget_name}", "tests no part of the claim (none of its parts' "
                                 "statistics is produced at this budget)")
            continue
        for field, rule in parsed.items():
            if claim.verdict.parts and field in ("verdict.supported_if", "verdict.contradicted_if"):
                continue  # the parts' own rules are checked
            missing = sorted(rule_statistics(rule) - produced)
            if missing:
                raise FieldError(field, f"names {missing[0]!r}, which budget {budget_name!r} does not produce "
                                 "(its tasks or conditions leave it out): the rule could not be judged there")


MAX_NOMINAL_RATE = FALSE_VERDICT_AIM


def _check_nominal_rate(field: str, rule: Rule, confidence: float) -> None:
    """Refuse a rule that, with each interval bound erring at its nominal rate, can fire wrongly above 5%:
    an `or` of several bounds needs a higher verdict.confidence (claims/README.md)."""
    parts = leaves(rule)
    if not every_branch_tests(rule, [rejects_a_hypothesis(leaf) for leaf in parts]):
        raise FieldError(field, "can hold on comparisons that reject nothing (`ci_low <= b`, `ci_high >= b`, "
                         "overlapping intervals), whatever the truth: give every `or` branch a bound that excludes "
                         "its boundary (`ci_low > b`, `ci_high < b`)")
    if reads_points_only(rule):  # descriptive; validate warns
        return
    if any(reads_points_only(leaf) and rejects_a_hypothesis(leaf) for leaf in parts):
        raise FieldError(field, "mixes point estimates with interval bounds: a point on its boundary is a coin flip "
                         "(it fires wrongly half the time), so beside bounds it must be a bound too")
    rate = nominal_false_verdict_rate(rule, confidence)
    if rate <= MAX_NOMINAL_RATE + 1e-12:
        return
    low, high = confidence, 0.9999  # the rate falls as the confidence rises: bisect for the least that suffices
    for _ in range(30):
        middle = (low + high) / 2
        low, high = (middle, high) if nominal_false_verdict_rate(rule, middle) > MAX_NOMINAL_RATE else (low, middle)
    needed = math.ceil(high * 1e4) / 1e4
    raise FieldError(field, f"can fire wrongly {100 * rate:.1f}% of the time at {100 * confidence:.3g}% intervals "
                     f"(each bound on its boundary errs {50 * (1 - confidence):.3g}%; its parts join with `or`): "
                     f"set verdict.confidence to at least {needed:g} (aim: 5%)")


def _check_calibrated(rule: Rule) -> None:
    uncalibrated = uncalibrated_bounds(rule)
    if uncalibrated:
        raise RuleError(f"reads {uncalibrated[0]!r}, a bound without calibrated coverage at few seeds: read the "
                        f"bounds of {', '.join(CALIBRATED_FAMILIES)} (claims/README.md)")


def _check_can_hold_and_fail(rule: Rule) -> None:
    for leaf in leaves(rule):  # each comparison on its own, within its statistics' ranges
        shown = f"`{leaf.left} {leaf.comparator} {leaf.right}`"
        if not can_hold(leaf):
            raise RuleError(f"{shown} can never hold: it is false for every value in the statistic's range "
                            f"({_range_text(leaf)})")
        if not can_fail(leaf):
            raise RuleError(f"{shown} can never fail: it is true for every value in the statistic's range "
                            f"({_range_text(leaf)})")
    if not can_hold(rule):
        raise RuleError("can never hold (no statistics with ci_low <= point <= ci_high satisfy it)")
    if not can_fail(rule):
        raise RuleError("can never fail (it holds for every value of its statistics)")


def _range_text(leaf: Comparison) -> str:
    names = [side for side in (leaf.left, leaf.right) if isinstance(side, str)]
    return "; ".join(f"{name} in [{statistic_range(name).low:g}, {statistic_range(name).high:g}]" for name in names)


def rule_vocabulary(claim: Claim, budget: str | None = None) -> set[str]:
    """The statistics stats.json provides for the claim: at `budget` (its tasks and conditions), or at any."""
    compare = claim.verdict.compare
    conditions = [c for c in (claim.conditions_for(budget) if budget else claim.experiment.conditions)
                  if c != claim.experiment.data_condition]
    tasks = claim.tasks_for(budget) if budget else claim.experiment.tasks
    scalars = {task_slug(t): {c: claim.scalars_of(c, t) for c in conditions} for t in tasks if is_task(t)}
    present = lambda x, y: x in conditions and y in conditions  # noqa: E731
    data = claim.experiment.data_condition
    return statistic_vocabulary(
        conditions, (compare.x, compare.y) if compare and present(compare.x, compare.y) else None,
        [(p.x, p.y) for p in claim.experiment.comparisons if present(p.x, p.y)],
        normalized=claim.metric.normalize is not None, scalars=scalars, data_condition=data,
        data_scalars={task_slug(t): claim.scalars_of(data, t) for t in tasks if is_task(t)} if data else None,
    )


RULE_FIELDS = ("supported_if", "contradicted_if")


def parts_tested(claim: Claim, budget: str) -> list[str]:
    """The claim's parts whose rules read only statistics `budget` produces (a part on tasks it leaves out is
    not tested there)."""
    produced = rule_vocabulary(claim, budget)
    return [name for name, part in claim.verdict.parts.items()
            if all(rule_statistics(parse_rule(getattr(part, field))) <= produced for field in RULE_FIELDS)]


def rules_at(claim: Claim, budget: str) -> dict[str, str]:
    """{supported_if, contradicted_if} as the verdict at `budget` reads them: the claim's own rules, or those of
    the parts tested there, joined (every part supported; any part contradicted)."""
    if not claim.verdict.parts:
        return {field: getattr(claim.verdict, field) for field in RULE_FIELDS}
    tested = {name: claim.verdict.parts[name] for name in parts_tested(claim, budget)}
    return dict(zip(RULE_FIELDS, joined_rules(tested)))
