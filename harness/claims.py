"""Claim files: their pydantic schema, a safe YAML loader, and errors that name the file and the field."""

from __future__ import annotations

import difflib
import math
import re
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model, model_validator

from harness.algorithms import ALGORITHMS
from harness.hyperparameters import Hyperparameters
from harness.tasks import (
    CONDITION_NAME, PATH_COMPONENT, SNAPSHOT_FIT_SCALARS, SNAPSHOT_FIT_TABLES, TASKS, TableSpec, task_slug,
)
from harness.validation import FieldError
from harness.rule_logic import (
    can_fail, can_hold, can_hold_together, every_branch_tests, leaves, nominal_false_verdict_rate, reads_points_only,
    rejects_a_hypothesis,
)
from harness.verdict import (
    CALIBRATED_FAMILIES, INTERVAL_FIELDS, Rule, RuleError, check_rule, parse_rule, rule_statistics,
    statistic_vocabulary, uncalibrated_bounds,
)

SCHEMA_VERSION = 1
BUDGET_NAMES = ("smoke", "reduced", "paper")
MAX_CLAIM_BYTES = 128_000  # a claim is a few kB; a big file is refused before YAML sees it


class ClaimError(Exception):
    """A claim file that cannot be used; `str()` is one line per problem: `file: field.path: message`."""

    def __init__(self, path: Path | str, problems: list[tuple[str, str]]):
        self.path = str(path)
        self.problems = problems
        super().__init__("\n".join(_one_line(f"{self.path}: {field}: {message}" if field else f"{self.path}: {message}")
                                   for field, message in problems))


def _one_line(text: str) -> str:
    """Control characters (a key may hold any) escaped, so each problem stays one line of the message."""
    return "".join(c if c.isprintable() or c == " " else c.encode("unicode_escape").decode("ascii") for c in text)


class StrictModel(BaseModel):
    # strict: YAML `true` is not the integer 1 and "5" is not 5; NaN and inf are never valid claim numbers.
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


PathName = Annotated[str, Field(pattern=PATH_COMPONENT.pattern, max_length=64)]


class Source(StrictModel):
    document: Optional[str] = Field(
        description="The source document's file name, or null for the harness's own checks."
    )
    reference: str = Field(min_length=1, description="Citation, with the figure/table/section the claim is from.")
    statement: str = Field(min_length=1, description="The claim in the source's own words (or a faithful summary).")


class PaperResult(StrictModel):
    summary: str = Field(min_length=1, description="What the source reports, for the side-by-side table.")
    seeds: Optional[int] = Field(None, ge=1, description="Seeds the source used, if stated.")


def _condition_model(name: str, hyperparameters: type[Hyperparameters]) -> type[BaseModel]:
    return create_model(
        f"Condition_{name}",
        __base__=StrictModel,
        algorithm=(Literal[name], Field(description=ALGORITHMS[name].description)),
        label=(Optional[str], Field(None, description="Display name in the report (default: the condition key).")),
        hyperparameters=(hyperparameters, Field(default_factory=hyperparameters)),
        notes=(Optional[str], Field(None, description="Why this condition is in the claim.")),
    )


_CONDITION_MODELS = tuple(_condition_model(a.name, a.hyperparameters) for a in ALGORITHMS.values())
Condition = Annotated[Union[_CONDITION_MODELS], Field(discriminator="algorithm")]  # type: ignore[valid-type]


class Compare(StrictModel):
    x: str = Field(description="The condition the claim says is better (or not worse).")
    y: str = Field(description="The condition it is compared with.")


class Experiment(StrictModel):
    kind: Literal["rl", "entropy_estimation", "model_learning", "model_fit_on_runs", "tabular"] = Field(
        description="What the runs are: `rl` = training runs scored by evaluation return; `entropy_estimation` = "
        "sampler studies scored against a known entropy (harness/experiments/entropy.py); `model_learning` = "
        "dynamics models fit and scored on held-out transitions (harness/experiments/vaml_realizability.py); "
        "`model_fit_on_runs` = dynamics models fit on the snapshots of the `data_condition`'s training runs "
        "(harness/experiments/snapshot_models.py); `tabular` = exact and simulated studies of Monte-Carlo "
        "Q-learning on small random deterministic MDPs (harness/experiments/tabular_lemma.py)."
    )
    tasks: list[str] = Field(min_length=1, max_length=64,
                             description="Task ids (gymnasium ids or study names), see harness/tasks.py.")
    env_kwargs: dict[str, dict[str, Union[bool, int, float, str]]] = Field(
        default_factory=dict, description="Per-task keyword arguments for gymnasium.make."
    )
    conditions: dict[str, Condition] = Field(  # type: ignore[valid-type]
        min_length=1, max_length=64, description="Named arms of the experiment, each an algorithm + hyperparameters."
    )
    comparisons: list[Compare] = Field(
        default_factory=list, max_length=64,
        description="Pairs reported with a probability of improvement besides verdict.compare.",
    )
    data_condition: Optional[str] = Field(
        None, description="model_fit_on_runs (required): the rl condition whose runs write the snapshots that "
        "every other condition's runs fit models on (same task and seed). rl (optional): the condition that "
        "pretrains what other conditions build on (an lsp policy continued, stacked on or used as a behaviour "
        "policy; its runs keep their final agent and replay). Either way it is not one of the compared arms."
    )


class Normalization(StrictModel):
    min: float = Field(description="Score mapped to 0 (e.g. a uniform-random policy).")
    max: float = Field(description="Score mapped to 1 (e.g. a published reference).")
    source: str = Field(min_length=1, description="Where both numbers come from.")


class Metric(StrictModel):
    name: str = Field(
        description="The per-run scalar aggregated across tasks (one of every task's scalars, harness/tasks.py), "
        "e.g. `final_return`: the mean evaluation return over the last `last_evals` evaluations."
    )
    last_evals: int = Field(1, ge=1, le=1000, description="rl: how many final evaluations `final_return` averages.")
    normalize: Optional[dict[str, Normalization]] = Field(
        None, description="Per-task (score - min) / (max - min), applied before aggregating across tasks."
    )
    higher_is_better: bool = Field(
        True, description="False for an error metric: comparisons then read 'x improves on y' as x scoring lower, "
        "P(improvement) = P(x < y) and iqm_difference = IQM(y) - IQM(x)."
    )


class Budget(StrictModel):
    seeds: int = Field(ge=1, le=1000, description="Seeds per (condition, task); seeds are 0..seeds-1.")
    steps: Union[int, dict[str, int], None] = Field(
        None, description="rl (required): env steps per run, or a mapping task -> steps."
    )
    eval_every: Optional[int] = Field(None, ge=1, description="rl (required): env steps between evaluations.")
    eval_episodes: Optional[int] = Field(None, ge=1, le=1000, description="rl (required): episodes per evaluation.")
    analysis_episodes: int = Field(
        100, ge=1, le=100_000, description="rl tasks with an analysis (harness/tasks.py): episodes it rolls out."
    )
    tasks: Optional[list[str]] = Field(None, min_length=1, description="Subset of experiment.tasks (default: all).")
    conditions: Optional[list[str]] = Field(
        None, min_length=1, description="Subset of experiment.conditions (default: all)."
    )
    checkpoint_every: Optional[int] = Field(
        None, ge=1, description="Env steps between checkpoints (taken at the next episode end); default steps/10."
    )
    data_steps: Union[int, dict[str, int], None] = Field(
        None, description="rl claims with a data condition: env steps of its (pretraining) runs, or a mapping "
        "task -> steps (default: `steps`)."
    )
    snapshot_every: Optional[int] = Field(
        None, ge=1, description="model_fit_on_runs (required): env steps between the data runs' snapshots "
        "(policy, critics, temperature; the replay is saved once)."
    )
    overrides: dict[str, dict[str, Any]] = Field(
        default_factory=dict, description="condition -> hyperparameters replaced at this budget (say why in notes)."
    )
    bootstrap_reps: Optional[int] = Field(
        None, ge=10, le=1_000_000, description="Bootstrap replications (default: smoke 200, reduced 2000, paper 50000)."
    )
    notes: Optional[str] = Field(None, description="Why this budget is what it is.")

    def steps_for(self, task: str) -> int:
        """Env steps of an rl run (0 for studies, which have no environment)."""
        if self.steps is None:
            return 0
        return self.steps if isinstance(self.steps, int) else self.steps[task]

    def data_steps_for(self, task: str) -> int:
        """Env steps of a data condition's run."""
        if self.data_steps is None:
            return self.steps_for(task)
        return self.data_steps if isinstance(self.data_steps, int) else self.data_steps[task]


class Budgets(StrictModel):
    smoke: Budget = Field(description="Plumbing only: seconds per run; its verdict is never evidence.")
    reduced: Budget = Field(description="What a 2-core machine runs in about two hours (the default).")
    paper: Budget = Field(description="The source's budget, for a cluster or a GPU machine.")


class VerdictRules(StrictModel):
    compare: Optional[Compare] = Field(None, description="The pair whose probability of improvement P(x > y) is computed.")
    supported_if: str = Field(min_length=1, description="Rule (harness/verdict.py grammar) under which the claim holds.")
    contradicted_if: str = Field(min_length=1, description="Rule under which the claim is contradicted.")
    rationale: str = Field(min_length=1, description="Why these thresholds, written before anything ran.")
    confidence: float = Field(
        0.95, gt=0.5, lt=1.0, allow_inf_nan=False,
        description="Confidence of every interval the rules and controls read (mean_t, paired_difference, "
        "paired_log_ratio, P(improvement)). A rule whose `or` joins k bounds, each erring at (1 - confidence) / 2 "
        "on its boundary, errs up to k times as often; validate refuses one above 5%, and 1 - 0.05 / k "
        "(Bonferroni) keeps it at one bound's 2.5%. The descriptive rliable intervals stay at 95%.")


class Control(StrictModel):
    kind: Literal["positive", "adequacy"] = Field(
        description="`positive`: the implementation reproduces a number its source (or the authors' code) gives "
        "where the claim is not in dispute; `adequacy`: the experiment can test the claim at this budget (the "
        "baseline learned, a metric is off its ceiling, the 'unrealizable' model is misspecified)."
    )
    rule: str = Field(min_length=1, description="A rule in the verdict grammar that holds when the control passes.")
    rationale: str = Field(min_length=1, description="Why the verdict means nothing without it, and why this threshold.")


class Amendment(StrictModel):
    date: str = Field(pattern=r"^\d{4}-\d{2}-\d{2}$", description="When the change was made (YYYY-MM-DD).")
    what: str = Field(min_length=1, description="What changed in the rules, controls, metric or budget.")
    why: str = Field(min_length=1, description="Why, and what had been seen when it was made.")


class Claim(StrictModel):
    schema_version: Literal[1] = Field(description="Claim file format version.")
    id: PathName = Field(description="Equals the file name without .yaml; lower-case, [a-z0-9._-].")
    title: str = Field(min_length=1, max_length=300)
    source: Source
    paper_result: PaperResult
    experiment: Experiment
    metric: Metric
    budgets: Budgets
    verdict: VerdictRules
    controls: dict[str, Control] = Field(
        default_factory=dict, max_length=32, description="Named checks evaluated before the verdict; if any fails, "
        "the verdict is 'not judged' with what was measured and what was needed."
    )
    amendments: list[Amendment] = Field(
        default_factory=list, description="Every change to the rules, controls, metric or budget made after results "
        "were seen (the report shows them beside the verdict; the old wording stays in git history)."
    )
    deviations: list[str] = Field(default_factory=list, description="Every known departure from the source.")

    @model_validator(mode="after")
    def _check_consistency(self) -> "Claim":
        _check_tasks(self)
        _check_conditions(self)
        for budget_name in BUDGET_NAMES:
            _check_budget(self, budget_name)
        _check_data_condition(self)
        _check_verdict(self)
        return self

    # -- resolved views -------------------------------------------------------------------------------------
    def budget(self, name: str) -> Budget:
        if name not in BUDGET_NAMES:
            raise KeyError(f"unknown budget {name!r}; known: {', '.join(BUDGET_NAMES)}")
        return getattr(self.budgets, name)

    def tasks_for(self, budget_name: str) -> list[str]:
        return list(self.budget(budget_name).tasks or self.experiment.tasks)

    def conditions_for(self, budget_name: str) -> list[str]:
        """Every condition that has runs at this budget (a model_fit_on_runs claim's data condition included)."""
        return list(self.budget(budget_name).conditions or self.experiment.conditions)

    def compared_conditions(self, budget_name: str) -> list[str]:
        """The arms the statistics compare: every condition with runs except the data condition."""
        return [c for c in self.conditions_for(budget_name) if c != self.experiment.data_condition]

    def scalars_of(self, condition: str, task: str) -> tuple[str, ...]:
        """The per-run scalars a (condition, task) run reports."""
        algorithm = ALGORITHMS[self.experiment.conditions[condition].algorithm]
        if algorithm.kind == "model_fit_on_runs":
            return SNAPSHOT_FIT_SCALARS
        return TASKS[task].scalars + algorithm.scalars

    def tables_of(self, condition: str, task: str) -> tuple[TableSpec, ...]:
        """The per-run tables a (condition, task) run writes."""
        algorithm = ALGORITHMS[self.experiment.conditions[condition].algorithm]
        if algorithm.kind == "model_fit_on_runs":
            return SNAPSHOT_FIT_TABLES
        return TASKS[task].tables + algorithm.tables

    def task_for_slug(self, slug: str) -> str:
        for task in self.experiment.tasks:
            if task_slug(task) == slug or task == slug:
                return task
        raise KeyError(f"claim {self.id!r} has no task {slug!r}")

    def pairs(self) -> list[tuple[str, str]]:
        """Every compared pair: verdict.compare first, then experiment.comparisons, without repeats."""
        pairs = [(self.verdict.compare.x, self.verdict.compare.y)] if self.verdict.compare else []
        for pair in self.experiment.comparisons:
            if (pair.x, pair.y) not in pairs:
                pairs.append((pair.x, pair.y))
        return pairs

    def pairs_read_by_rules(self) -> list[tuple[str, str]]:
        """The pairs whose probability of improvement a verdict rule names (as `<x>.<y>` or, for verdict.compare,
        unqualified): those whose runs per arm must be able to reach the interval's confidence."""
        named = set()
        for text in (self.verdict.supported_if, self.verdict.contradicted_if):
            named |= rule_statistics(parse_rule(text))
        family = "probability_of_improvement"
        read = []
        for x, y in self.pairs():
            primary = self.verdict.compare is not None and (x, y) == (self.verdict.compare.x, self.verdict.compare.y)
            names = {f"{family}.{x}.{y}.{f}" for f in INTERVAL_FIELDS}
            names |= {f"{family}.{f}" for f in INTERVAL_FIELDS} if primary else set()
            if names & named:
                read.append((x, y))
        return read

    def label(self, condition: str) -> str:
        return self.experiment.conditions[condition].label or condition

    def hyperparameters_for(self, condition: str, budget_name: str) -> Hyperparameters:
        base = self.experiment.conditions[condition].hyperparameters
        override = self.budget(budget_name).overrides.get(condition)
        if not override:
            return base
        return type(base).model_validate({**base.model_dump(), **override})


def _check_tasks(claim: Claim) -> None:
    slugs: dict[str, str] = {}
    for i, task in enumerate(claim.experiment.tasks):
        if task not in TASKS:
            raise FieldError(f"experiment.tasks[{i}]", f"unknown task {task!r} (known: {', '.join(sorted(TASKS))})")
        task_kind = _task_kind(claim.experiment.kind)
        if TASKS[task].kind != task_kind:
            raise FieldError(f"experiment.tasks[{i}]", f"{task!r} is a {TASKS[task].kind} task, not {task_kind}")
        scalars = SNAPSHOT_FIT_SCALARS if claim.experiment.kind == "model_fit_on_runs" else TASKS[task].scalars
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


def _task_kind(experiment_kind: str) -> str:
    """Models fit on training runs' data have the runs' (rl) tasks."""
    return "rl" if experiment_kind == "model_fit_on_runs" else experiment_kind


def _check_data_condition(claim: Claim) -> None:
    data = claim.experiment.data_condition
    if claim.experiment.kind != "model_fit_on_runs":
        for name in BUDGET_NAMES:
            if claim.budget(name).snapshot_every is not None:
                raise FieldError(f"budgets.{name}.snapshot_every", "only model_fit_on_runs claims have it")
        if claim.experiment.kind == "rl":
            _check_pretraining(claim)
        elif data is not None:
            raise FieldError("experiment.data_condition", "only rl and model_fit_on_runs claims have one")
        return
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
    return claim.experiment.kind == "model_fit_on_runs" or _reads_pretrained(claim, condition, budget)


def _reads_pretrained(claim: Claim, condition: str, budget: str) -> bool:
    """Whether a condition's hyperparameters ask for a pretrained policy (lsp arms)."""
    return bool(getattr(claim.hyperparameters_for(condition, budget), "reads_pretrained", False))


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
    if condition.algorithm != "lsp" or condition.hyperparameters.reads_pretrained:
        raise FieldError(f"experiment.conditions.{data}",
                         "an rl claim's data condition must be a fresh lsp policy (it is what the others build on)")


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
    if claim.experiment.kind == "model_fit_on_runs" and data not in claim.experiment.conditions:
        raise FieldError("experiment.data_condition", "required field missing (a model_fit_on_runs claim needs it)"
                         if data is None else f"{data!r} is not one of experiment.conditions")
    if claim.experiment.kind == "model_fit_on_runs" and claim.experiment.conditions[data].algorithm != "sac":
        raise FieldError(f"experiment.conditions.{data}.algorithm",
                         "the data condition must run sac (its snapshots hold a soft actor-critic's networks)")
    for name, condition in claim.experiment.conditions.items():
        if not CONDITION_NAME.match(name) or len(name) > 64:
            raise FieldError(f"experiment.conditions.{name}", "condition names must match [a-z0-9][a-z0-9_-]*")
        if claim.experiment.kind == "model_fit_on_runs" and name == data:
            continue
        if ALGORITHMS[condition.algorithm].kind != claim.experiment.kind:
            raise FieldError(
                f"experiment.conditions.{name}.algorithm",
                f"{condition.algorithm!r} runs {ALGORITHMS[condition.algorithm].kind!r} experiments, "
                f"not {claim.experiment.kind!r}",
            )
        for task in claim.experiment.tasks if claim.experiment.kind == "rl" else ():
            analysis = TASKS[task].analysis  # rl tasks are checked to exist before this (_check_tasks)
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
    for task in tasks:
        if budget.eval_every > budget.steps_for(task):
            raise FieldError(f"{prefix}.eval_every", f"is larger than the steps of {task!r}: no evaluation would run")
        evaluations = budget.steps_for(task) // budget.eval_every
        if claim.metric.last_evals > evaluations:
            raise FieldError(
                "metric.last_evals", f"{claim.metric.last_evals} > the {evaluations} evaluations of budget {name!r}"
            )


def _check_budget(claim: Claim, name: str) -> None:
    budget: Budget = getattr(claim.budgets, name)
    prefix = f"budgets.{name}"
    _check_subset(f"{prefix}.tasks", budget.tasks, claim.experiment.tasks, "experiment.tasks")
    _check_subset(f"{prefix}.conditions", budget.conditions, list(claim.experiment.conditions),
                  "experiment.conditions")
    tasks = claim.tasks_for(name)
    if claim.experiment.kind in ("rl", "model_fit_on_runs"):  # the latter's data runs are rl runs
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
            field, message = _describe(error.errors()[0], override)
            raise FieldError(f"{prefix}.overrides.{condition}.{field}".rstrip("."), message) from None


def _check_pair(field: str, pair: Compare, conditions: list[str]) -> None:
    for side in ("x", "y"):
        if getattr(pair, side) not in conditions:
            raise FieldError(f"{field}.{side}", f"{getattr(pair, side)!r} is not a condition")
    if pair.x == pair.y:
        raise FieldError(field, "x and y must differ")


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
    if can_hold_together(parsed["verdict.supported_if"], parsed["verdict.contradicted_if"]):
        raise FieldError("verdict.contradicted_if", "can hold together with supported_if (some statistics, with "
                         "ci_low <= point <= ci_high, satisfy both): make the rules exclusive")
    for budget_name in ("reduced", "paper"):  # smoke is plumbing: its verdict is never read
        produced = rule_vocabulary(claim, budget_name)
        for field, rule in parsed.items():
            missing = sorted(rule_statistics(rule) - produced)
            if missing:
                raise FieldError(field, f"names {missing[0]!r}, which budget {budget_name!r} does not produce "
                                 "(its tasks or conditions leave it out): the rule could not be judged there")


MAX_NOMINAL_RATE = 0.05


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
    if not can_hold(rule):
        raise RuleError("can never hold (no statistics with ci_low <= point <= ci_high satisfy it)")
    if not can_fail(rule):
        raise RuleError("can never fail (it holds for every value of its statistics)")


def rule_vocabulary(claim: Claim, budget: Optional[str] = None) -> set[str]:
    """The statistics stats.json provides for the claim: at `budget` (its tasks and conditions), or at any."""
    compare = claim.verdict.compare
    conditions = [c for c in (claim.conditions_for(budget) if budget else claim.experiment.conditions)
                  if c != claim.experiment.data_condition]
    tasks = claim.tasks_for(budget) if budget else claim.experiment.tasks
    scalars = {task_slug(t): {c: claim.scalars_of(c, t) for c in conditions} for t in tasks if t in TASKS}
    present = lambda x, y: x in conditions and y in conditions  # noqa: E731
    data = claim.experiment.data_condition
    return statistic_vocabulary(
        conditions, (compare.x, compare.y) if compare and present(compare.x, compare.y) else None,
        [(p.x, p.y) for p in claim.experiment.comparisons if present(p.x, p.y)],
        normalized=claim.metric.normalize is not None, scalars=scalars, data_condition=data,
        data_scalars={task_slug(t): claim.scalars_of(data, t) for t in tasks if t in TASKS} if data else None,
    )


# -- loading ------------------------------------------------------------------------------------------------


class _ClaimLoader(yaml.SafeLoader):
    """SafeLoader that also rejects aliases (no 'billion laughs') and duplicate keys, and reads 1e-3 as a float."""

    def compose_node(self, parent, index):  # type: ignore[no-untyped-def]
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.MarkedYAMLError(None, None, "YAML aliases are not allowed in claim files", event.start_mark)
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):  # type: ignore[no-untyped-def]
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if isinstance(key, (list, dict)):
                raise yaml.MarkedYAMLError(None, None, "mapping keys must be plain values", key_node.start_mark)
            if key in seen:
                raise yaml.MarkedYAMLError(None, None, f"duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


# YAML 1.1 (PyYAML's default) reads `1e-3` as a string; claims use YAML 1.2 numbers.
_ClaimLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:\d[\d_]*)?(?:\.\d*)?[eE][-+]?\d+$"),
    list("-+0123456789."),
)


MAX_FLOW_DEPTH = 64


def _flow_depth(text: str) -> int:
    """Deepest nesting of [ and { outside quoted scalars. PyYAML's pure-Python parser takes seconds on tens of
    thousands of nested brackets before its recursion limit stops it, so such files are refused first."""
    depth = deepest = 0
    quote = ""
    previous = ""
    for char in text:
        if char == "\n":
            quote = ""  # an apostrophe in a plain scalar ("the paper's") must not hide the lines after it
        elif quote:
            if char == quote and not (quote == '"' and previous == "\\"):
                quote = ""
        elif char in "'\"":
            quote = char
        elif char in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif char in "]}":
            depth = max(depth - 1, 0)
        previous = char
    return deepest


def parse_yaml(text: str) -> Any:
    if _flow_depth(text) > MAX_FLOW_DEPTH:
        raise yaml.YAMLError(f"nested more than {MAX_FLOW_DEPTH} levels deep")
    return yaml.load(text, Loader=_ClaimLoader)  # noqa: S506 - a SafeLoader subclass


_MESSAGES = {
    "missing": "required field missing",
    "int_type": "must be an integer",
    "int_parsing": "must be an integer",
    "int_from_float": "must be an integer",
    "float_type": "must be a number",
    "float_parsing": "must be a number",
    "finite_number": "must be a finite number",
    "string_type": "must be a string",
    "bool_type": "must be true or false",
    "list_type": "must be a list",
    "tuple_type": "must be a list",
    "dict_type": "must be a mapping",
    "model_type": "must be a mapping",
    "model_attributes_type": "must be a mapping",
    "none_required": "must be null",
}


def _known_keys() -> set[str]:
    keys: set[str] = set()
    models: list[type[BaseModel]] = [Claim, *_CONDITION_MODELS]
    models += [a.hyperparameters for a in ALGORITHMS.values()]
    for model in models:
        keys |= set(model.model_fields)
    for model in (Source, PaperResult, Experiment, Normalization, Metric, Budget, Budgets, Compare, VerdictRules,
                  Control, Amendment):
        keys |= set(model.model_fields)
    return keys


def _message(error: dict[str, Any]) -> str:
    kind, ctx = error["type"], error.get("ctx", {})
    if kind in _MESSAGES:
        return _MESSAGES[kind]
    if kind == "extra_forbidden":
        key = str(error["loc"][-1]) if error["loc"] else ""
        close = difflib.get_close_matches(key, sorted(_known_keys()), n=1)
        return "unknown key" + (f" (did you mean {close[0]!r}?)" if close else "")
    if kind in ("greater_than_equal", "greater_than", "less_than_equal", "less_than"):
        symbol = {"greater_than_equal": "≥", "greater_than": ">", "less_than_equal": "≤", "less_than": "<"}[kind]
        bound = next(iter(ctx.values()))
        return f"must be {symbol} {bound}"
    if kind in ("too_short", "too_long"):
        return error["msg"].replace("List", "list").replace("Dictionary", "mapping")
    if kind == "literal_error":
        return f"must be {ctx.get('expected')}"
    if kind == "union_tag_invalid":
        return f"unknown algorithm {ctx.get('tag')!r} (known: {', '.join(sorted(ALGORITHMS))})"
    if kind == "union_tag_not_found":
        return "required field missing: algorithm"
    if kind == "string_pattern_mismatch":
        return "must match [a-z0-9][a-z0-9._-]* (it becomes a path component)"
    if kind == "string_too_long":
        return f"must be at most {ctx.get('max_length')} characters"
    if kind == "string_too_short":
        return "must not be empty"
    if kind == "value_error":
        original = ctx.get("error")
        return original.message if isinstance(original, FieldError) else str(original)
    return error["msg"]


def _describe(error: dict[str, Any], data: Any) -> tuple[str, str]:
    """(field path, message) for one pydantic error, with the path walked through the user's own data.

    pydantic's locations include union-member labels (`int`, `dict[str,int]`, an algorithm tag) that are not in
    the file; a location element is kept only if it indexes into the data (or names the missing key).
    """
    parts: list[str] = []
    node = data
    loc = list(error["loc"])
    for position, element in enumerate(loc):
        last = position == len(loc) - 1
        if isinstance(node, dict) and element in node:
            node = node[element]
        elif isinstance(node, list) and isinstance(element, int) and 0 <= element < len(node):
            node = node[element]
        elif last and error["type"] == "missing":
            pass
        else:
            continue
        parts.append(f"[{element}]" if isinstance(element, int) else ("." if parts else "") + str(element))
    original = error.get("ctx", {}).get("error")
    if isinstance(original, FieldError):  # a cross-field check: its field is relative to where it was raised
        parts.append(("." if parts else "") + original.field)
    return "".join(parts), _message(error)


def _problems(error: ValidationError, data: Any) -> list[tuple[str, str]]:
    merged: dict[str, list[str]] = {}
    for item in error.errors():
        field, message = _describe(item, data)
        if message not in merged.setdefault(field, []):
            merged[field].append(message)
    return [(field, " or ".join(messages)) for field, messages in merged.items()]


def validate_claim_data(data: Any, path: Path | str = "<claim>") -> Claim:
    if data is None:
        raise ClaimError(path, [("", "the file is empty")])
    if not isinstance(data, dict):
        raise ClaimError(path, [("", f"the file must be a YAML mapping of fields, found a {type(data).__name__}")])
    try:
        return Claim.model_validate(data)
    except ValidationError as error:
        raise ClaimError(path, _problems(error, data)) from None
    except RecursionError:
        raise ClaimError(path, [("", "nested too deeply")]) from None


def load_claim(path: Path | str) -> Claim:
    """Read, parse and validate one claim file; every failure is a ClaimError naming the file and field."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as error:
        raise ClaimError(path, [("", f"cannot read the file ({error.strerror})")]) from None
    if len(raw) > MAX_CLAIM_BYTES:
        raise ClaimError(path, [("", f"the file is larger than {MAX_CLAIM_BYTES} bytes")])
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ClaimError(path, [("", "not UTF-8 text")]) from None
    try:
        data = parse_yaml(text)
    except RecursionError:
        raise ClaimError(path, [("", "not valid YAML: nested too deeply")]) from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        raise ClaimError(path, [("", f"not valid YAML: {problem}{where}")]) from None
    claim = validate_claim_data(data, path)
    if claim.id != path.stem:
        raise ClaimError(path, [("id", f"{claim.id!r} must equal the file name {path.stem!r}")])
    return claim


def claim_paths(claims_dir: Path | str) -> list[Path]:
    return sorted(Path(claims_dir).glob("*.yaml"))


def load_claims(claims_dir: Path | str, ids: list[str] | None = None) -> dict[str, Claim]:
    """Every claim in a folder (or the selected ids), validated; unknown ids are an error."""
    paths = {p.stem: p for p in claim_paths(claims_dir)}
    if ids:
        unknown = [i for i in ids if i not in paths]
        if unknown:
            raise ClaimError(claims_dir, [("", f"no claim file for id {unknown[0]!r} (known: {', '.join(paths)})")])
        paths = {i: paths[i] for i in ids}
    return {claim_id: load_claim(path) for claim_id, path in paths.items()}
