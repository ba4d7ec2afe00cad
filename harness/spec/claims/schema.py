"""The claim file format: pydantic models of every field, with a claim's resolved views per budget."""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model, model_validator

from harness.spec.algorithms import ALGORITHMS
from harness.spec.kinds import EXPERIMENT_KINDS, ExperimentKind
from harness.spec.hyperparameters import Hyperparameters
from harness.spec.tasks import (
    PATH_COMPONENT, SNAPSHOT_FIT_SCALARS, SNAPSHOT_FIT_TABLE_SCALARS, SNAPSHOT_FIT_TABLES, TableScalar,
    TableSpec, task_info, task_slug,
)
from harness.spec.rules import INTERVAL_FIELDS, parse_rule, rule_statistics

SCHEMA_VERSION = 1
BUDGET_NAMES = ("smoke", "reduced", "paper")


class StrictModel(BaseModel):
    # strict: YAML `true` is not the integer 1 and "5" is not 5; NaN and inf are never valid claim numbers.
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


PathName = Annotated[str, Field(pattern=PATH_COMPONENT.pattern, max_length=64)]


class Source(StrictModel):
    document: str | None = Field(
        description="The source document's file name, or null for the harness's own checks."
    )
    reference: str = Field(min_length=1, description="Citation, with the figure/table/section the claim is from.")
    statement: str = Field(min_length=1, description="The claim in the source's own words (or a faithful summary).")


class PaperValue(StrictModel):
    """One number the source reports for the claim's metric, drawn as a reference line or mark in its figures."""

    task: str = Field(description="The claim's task it corresponds to (one of experiment.tasks).")
    condition: str | None = Field(None, description="The condition it is of; null: every condition (e.g. the "
                                  "task's maximum, which the source says all arms reach).")
    value: float = Field(description="In the metric's raw units (evaluation return, error), never normalized.")
    steps: int | None = Field(None, ge=1, description="The environment steps it was read at, for training curves.")
    where: str = Field(min_length=1, description="The figure, table or section it is read from, and how.")


class PaperResult(StrictModel):
    summary: str = Field(min_length=1, description="What the source reports, for the side-by-side table.")
    seeds: int | None = Field(None, ge=1, description="Seeds the source used, if stated.")
    values: list[PaperValue] = Field(default_factory=list, description="Its numbers, where the source gives them "
                                     "(read off a plot counts, and says so in `where`).")


def _condition_model(name: str, hyperparameters: type[Hyperparameters]) -> type[BaseModel]:
    return create_model(
        f"Condition_{name}",
        __base__=StrictModel,
        # A Literal of a runtime value: pydantic builds it, a static checker cannot type it.
        algorithm=(Literal[name], Field(description=ALGORITHMS[name].description)),  # type: ignore[arg-type]
        label=(str | None, Field(None, description="Display name in the report (default: the condition key).")),
        hyperparameters=(hyperparameters, Field(default_factory=hyperparameters)),
        notes=(str | None, Field(None, description="Why this condition is in the claim.")),
    )


_CONDITION_MODELS = tuple(_condition_model(a.name, a.hyperparameters) for a in ALGORITHMS.values())
if TYPE_CHECKING:
    class Condition(StrictModel):
        """What every condition model above has, for the type checker (the union is built at runtime)."""

        algorithm: str
        label: str | None
        hyperparameters: Hyperparameters
        notes: str | None
else:
    Condition = Annotated[Union[_CONDITION_MODELS], Field(discriminator="algorithm")]


class Compare(StrictModel):
    x: str = Field(description="The condition the claim says is better (or not worse).")
    y: str = Field(description="The condition it is compared with.")


class Experiment(StrictModel):
    kind: Literal[tuple(EXPERIMENT_KINDS)] = Field(  # type: ignore[valid-type]
        description="What the runs are: `rl` = training runs scored by evaluation return; `entropy_estimation` = "
        "sampler studies scored against a known entropy (harness/experiments/entropy.py); `model_learning` = "
        "dynamics models fit and scored on held-out transitions (harness/experiments/vaml_realizability.py); "
        "`model_fit_on_runs` = dynamics models fit on the snapshots of the `data_condition`'s training runs "
        "(harness/experiments/snapshot_models.py); `tabular` = exact and simulated studies of Monte-Carlo "
        "Q-learning on small random deterministic MDPs (harness/experiments/tabular_lemma.py)."
    )
    tasks: list[str] = Field(min_length=1, max_length=64,
                             description="Task ids: the harness's (harness/spec/tasks.py, with notes on how each "
                                         "differs from the papers' versions), any other gymnasium id with 1-D Box "
                                         "spaces and a time limit, or a study name.")
    env_kwargs: dict[str, dict[str, Union[bool, int, float, str]]] = Field(
        default_factory=dict, description="Per-task keyword arguments for gymnasium.make."
    )
    conditions: dict[str, Condition] = Field(
        min_length=1, max_length=64, description="Named arms of the experiment, each an algorithm + hyperparameters."
    )
    comparisons: list[Compare] = Field(
        default_factory=list, max_length=64,
        description="Pairs reported with a probability of improvement besides verdict.compare.",
    )
    data_condition: str | None = Field(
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
        description="The per-run scalar aggregated across tasks (one of every task's scalars, harness/spec/tasks.py), "
        "e.g. `final_return`: the mean evaluation return over the last `last_evals` evaluations."
    )
    last_evals: int = Field(1, ge=1, le=1000, description="rl: how many final evaluations `final_return` averages.")
    normalize: dict[str, Normalization] | None = Field(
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
    eval_every: int | None = Field(None, ge=1, description="rl (required): env steps between evaluations.")
    eval_episodes: int | None = Field(None, ge=1, le=1000, description="rl (required): episodes per evaluation.")
    analysis_episodes: int = Field(
        100, ge=1, le=100_000, description="rl tasks with an analysis (harness/spec/tasks.py): episodes it rolls out."
    )
    tasks: list[str] | None = Field(None, min_length=1, description="Subset of experiment.tasks (default: all).")
    conditions: list[str] | None = Field(
        None, min_length=1, description="Subset of experiment.conditions (default: all)."
    )
    checkpoint_every: int | None = Field(
        None, ge=1, description="Env steps between checkpoints (taken at the next episode end); default steps/10."
    )
    data_steps: Union[int, dict[str, int], None] = Field(
        None, description="rl claims with a data condition: env steps of its (pretraining) runs, or a mapping "
        "task -> steps (default: `steps`)."
    )
    snapshot_every: int | None = Field(
        None, ge=1, description="model_fit_on_runs (required): env steps between the data runs' snapshots "
        "(policy, critics, temperature; the replay is saved once)."
    )
    overrides: dict[str, dict[str, Any]] = Field(
        default_factory=dict, description="condition -> hyperparameters replaced at this budget (say why in notes)."
    )
    bootstrap_reps: int | None = Field(
        None, ge=10, le=1_000_000, description="Bootstrap replications (default: smoke 200, reduced 2000, paper 50000)."
    )
    stages: list[int] | None = Field(
        None, min_length=2, max_length=8, description="Seeds per arm at each look of a group-sequential design, "
        "increasing, the last equal to `seeds` (e.g. [3, 6, 10]): the pipeline runs the first stage, and the next "
        "only where the verdict has not decided, stopping at a verdict or the last stage. Each look reads its "
        "intervals at the confidence `spending` gives it (harness/statistics/sequential.py), so the error across "
        "looks stays within the rule's."
    )
    spending: Literal["obrien-fleming", "pocock"] = Field(
        "obrien-fleming", description="With `stages`: the alpha-spending function (Lan & DeMets 1983; Jennison & "
        "Turnbull 2000): O'Brien-Fleming spends little at early looks, Pocock about evenly."
    )
    descriptive: bool = Field(
        False, description="True: this budget is run to describe, not to decide; `harness validate` then accepts "
        "rules that cannot fire, or fire wrongly above 5%, at its design (each is named at plan time and its "
        "verdict is not printed). False (the default): such a design is refused, with what would decide."
    )
    notes: str | None = Field(None, description="Why this budget is what it is.")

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


class Part(StrictModel):
    """One part of a claim the paper states in parts ("as good on four tasks, better on Humanoid"), with its own
    pre-registered rules."""

    statement: str = Field(min_length=1, description="This part of the claim, as the paper states it.")
    supported_if: str = Field(min_length=1, description="Rule under which this part holds.")
    contradicted_if: str = Field(min_length=1, description="Rule under which this part is contradicted.")
    rationale: str | None = Field(None, description="Why these thresholds, where the claim's rationale does not say.")


def joined_rules(parts: dict[str, Part]) -> tuple[str, str]:
    """The claim's rules from its parts: supported when every part is, contradicted when any part is."""
    supported = " and ".join(f"({' '.join(p.supported_if.split())})" for p in parts.values())
    contradicted = " or ".join(f"({' '.join(p.contradicted_if.split())})" for p in parts.values())
    return supported, contradicted


class VerdictRules(StrictModel):
    compare: Compare | None = Field(None, description="The pair whose probability of improvement P(x > y) is computed.")
    supported_if: str = Field(min_length=1, description="Rule (harness/spec/rules.py grammar) under which the claim "
                              "holds. With `parts`, leave it out: it is every part's supported_if joined by `and`.")
    contradicted_if: str = Field(min_length=1, description="Rule under which the claim is contradicted. With "
                                 "`parts`, leave it out: it is every part's contradicted_if joined by `or`.")
    parts: dict[str, Part] = Field(
        default_factory=dict, max_length=16, description="The claim as its paper states it, in parts, each with "
        "its own rules: the claim is supported when every part is, contradicted when any part is. A part whose "
        "statistics a budget does not produce (its tasks not run) is 'not tested' there, and a claim with a part "
        "not tested is never 'supported' at that budget.")
    rationale: str = Field(min_length=1, description="Why these thresholds, written before anything ran.")
    confidence: float = Field(
        0.95, gt=0.5, lt=1.0, allow_inf_nan=False,
        description="Confidence of every interval the rules and controls read (mean_t, paired_difference, "
        "paired_log_ratio, P(improvement)). A rule whose `or` joins k bounds, each erring at (1 - confidence) / 2 "
        "on its boundary, errs up to k times as often; validate refuses one above 5%, and 1 - 0.05 / k "
        "(Bonferroni) keeps it at one bound's 2.5%. The descriptive rliable intervals stay at 95%.")

    @model_validator(mode="before")
    @classmethod
    def _rules_from_parts(cls, data: Any) -> Any:
        """With parts, the claim's own rules are theirs joined (writing them too would say one thing twice)."""
        if not isinstance(data, dict) or not data.get("parts"):
            return data
        if "supported_if" in data or "contradicted_if" in data:
            raise ValueError("with `parts`, leave out supported_if and contradicted_if: they are the parts' rules "
                             "joined (every part supported; any part contradicted)")
        try:
            parts = {name: Part.model_validate(part) for name, part in data["parts"].items()}
        except (AttributeError, ValidationError):
            return data  # the parts' own errors are reported by their fields
        supported, contradicted = joined_rules(parts)
        return {**data, "supported_if": supported, "contradicted_if": contradicted}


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
    question: str | None = Field(
        None, min_length=1, max_length=300, description="The claim as a reader's yes/no question, e.g. 'Is the "
        "harness's SAC as good as SB3's with identical hyperparameters?': the report's scoreboard leads with it."
    )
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

    # -- resolved views -------------------------------------------------------------------------------------
    @property
    def experiment_kind(self) -> ExperimentKind:
        return EXPERIMENT_KINDS[self.experiment.kind]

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
        if EXPERIMENT_KINDS[algorithm.kind].fits_on_runs:
            return SNAPSHOT_FIT_SCALARS + tuple(scalar.name for scalar in SNAPSHOT_FIT_TABLE_SCALARS)
        return task_info(task).scalars + algorithm.scalars

    def table_scalars_of(self, condition: str, task: str) -> tuple[TableScalar, ...]:
        """The scalars of `scalars_of` that are read off the run's tables, not its summary."""
        algorithm = ALGORITHMS[self.experiment.conditions[condition].algorithm]
        return SNAPSHOT_FIT_TABLE_SCALARS if EXPERIMENT_KINDS[algorithm.kind].fits_on_runs else ()

    def tables_of(self, condition: str, task: str) -> tuple[TableSpec, ...]:
        """The per-run tables a (condition, task) run writes."""
        algorithm = ALGORITHMS[self.experiment.conditions[condition].algorithm]
        if EXPERIMENT_KINDS[algorithm.kind].fits_on_runs:
            return SNAPSHOT_FIT_TABLES
        return task_info(task).tables + algorithm.tables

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

