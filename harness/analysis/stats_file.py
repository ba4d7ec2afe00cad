"""stats.json as one strict model: what aggregation writes and the report, the figures and `harness status` read.

Every key is always present (null where a claim has none of it), so a reader never guesses with `.get`. The file
is canonical JSON (sorted keys, floats as Python's repr), so the same model gives the same bytes. No torch.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Literal, Union

from pydantic import BaseModel, ConfigDict, ValidationError

from harness.spec.claims.schema import Amendment, PaperValue
from harness.spec.run_files import RunOutputError, dumps_json, first_problem, write_text_atomic
from harness.analysis.design_rates import DesignRate
from harness.analysis.power import Projection
from harness.statistics.intervals import Interval
from harness.analysis.verdict import Verdict

STATS_SCHEMA_VERSION = 5
"""1: the untyped dict, with `training_diagnostics` and `verdict_confidence` sometimes absent; 2: no
`paper_values`."""


class StatsFileError(RunOutputError):
    """A stats.json that is missing, not JSON or not this schema; the message is one line starting with the path."""


class StaleStatsFile(StatsFileError):
    """A stats.json written by a harness with another schema version: aggregate the claim again."""

    def __init__(self, path: Path, version: object) -> None:
        super().__init__(f"{path}: schema_version {version!r}, this harness reads {STATS_SCHEMA_VERSION} "
                         "(run `harness aggregate` for this claim again)")
        self.version = version


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class ConditionInfo(_Strict):
    label: str
    algorithm: str
    runs_per_task: int


class Comparison(_Strict):
    """"x improves on y" (on an error metric: x scores lower)."""

    x: str
    y: str
    probability_of_improvement: Interval
    iqm_difference: Interval
    area_probability_of_improvement: Interval | None = None
    """P(x > y) by each run's mean return over its evaluations (the area under its curve); rl claims only."""


class Control(_Strict):
    """harness.spec.rules.ControlResult as written, with the claim's (or the built-in check's) rationale."""

    name: str
    kind: str
    rule: str
    passed: bool
    measured: dict[str, float | None]
    """None: the statistic was missing (the control then fails)."""
    rationale: str


class Rules(_Strict):
    supported_if: str
    contradicted_if: str


class ErrorRate(_Strict):
    rate: float | None
    """The rule's false-verdict rate at its least favourable truth; None where it cannot be bounded."""
    simulations: int


class PartResult(_Strict):
    """One part of a claim stated in parts (claim file `verdict.parts`), as judged at this budget."""

    name: str
    statement: str
    outcome: Literal["supported", "contradicted", "inconclusive", "not judged", "not tested"]
    """"not judged": a rule held but cannot decide at this design; "not tested": the budget does not run it."""
    supported_rule_held: bool
    contradicted_rule_held: bool
    design_rates: dict[str, DesignRate]
    """Empty where the part is not tested (or at the smoke budget)."""


class Look(_Strict):
    look: int
    seeds: int
    """Seeds per arm the look read."""
    confidence: float
    """Of the intervals the rules read at this look (harness/statistics/sequential.py)."""
    outcome: str


class Sequential(_Strict):
    """A budget whose seeds run in stages: each look made, where it stopped, and the compute that saved."""

    stages: list[int]
    spending: str
    looks: list[Look]
    """The looks made, in order; the last is the one this file's verdict comes from."""
    stopped_at: int
    """The look (1-based) at which the verdict decided, or the last stage."""
    runs_made: int
    runs_every_stage: int
    """Runs had every stage been run: runs_every_stage - runs_made is the compute saved."""


class PreRegistration(_Strict):
    """Digests of what the claim fixed before its runs, as aggregated (harness/analysis/preregistration.py): a later
    change
    to any of them without a new amendment entry is flagged by `harness status` and `harness validate`."""

    digests: dict[str, str]
    """`verdict.supported_if`, `verdict.contradicted_if`, `controls.<name>` and `design` -> a digest of its text."""
    amendments: int
    """How many amendment entries the claim had."""


class Welch(_Strict):
    x: str
    y: str
    effect: float
    sd_x: float
    sd_y: float
    seeds_needed: int | None
    alpha: float
    power: float


class SeedsCost(_Strict):
    """A budget's runs at more seeds per condition and task, priced as settling_budget prices its runs."""

    seeds: int
    runs: int
    cpu_hours: float | None
    """Of the priced runs at those seeds, the committed ones included (None: nothing priced)."""
    unpriced: list[str]
    scaled_by: list[str]


class Power(_Strict):
    """What would settle an inconclusive or unjudged verdict."""

    seeds_now: int
    projections: list[Projection]
    welch: Welch | None
    design_seeds: dict[str, int | None]
    """Per verdict rule, the fewest seeds per arm at which its design decides (its false-verdict rate within the
    aim): the design's own seeds where it already does; None where no number searched does."""
    design_seeds_cost: dict[str, SeedsCost]
    """Per verdict rule whose design decides only at more seeds than now: the budget's runs at those seeds."""


class SettlingBudget(_Strict):
    """What running the claim's paper budget would take, for a verdict a smaller budget did not reach."""

    budget: str
    decides: bool
    """Whether its rules can decide at its design (each rule's design rate within the aim)."""
    runs: int
    priced_runs: int
    """The runs whose condition and task have committed runs at the reduced budget to measure their cost."""
    cpu_hours: float | None
    """Of the priced runs, at the cost their condition and task's committed runs measured, scaled by their work
    (`scaled_by`; None: none priced)."""
    cpu_hours_by_task: dict[str, float]
    """The priced runs' CPU-hours per task."""
    unpriced: list[str]
    """What no committed run measured, not priced rather than guessed: 'task, every condition' or 'condition on
    task'."""
    other_settings: list[str]
    """'condition: key, ...' where the measured runs' hyperparameters differ from the priced runs' (besides the
    random-start and first-update offsets): the price is indicative only."""
    scaled_by: list[str]
    """The units the measured costs were scaled by ('env steps', 'transitions fitted' for fits on a data run's
    snapshots); empty: priced per run (a study with no environment)."""
    commands: list[str]
    """The commands that run it: on this machine, on a SLURM cluster, on a GPU machine."""


class BudgetFraction(_Strict):
    steps: dict[str, float]
    """Per task of the paper's budget: this budget's env steps over the paper's."""
    seeds: float
    tasks: float


class Curve(_Strict):
    """IQM of evaluation returns at each step, with its confidence band."""

    steps: list[int]
    iqm: list[float]
    ci_low: list[float]
    ci_high: list[float]


class ProfileCurve(_Strict):
    fraction: list[float]
    ci_low: list[float]
    ci_high: list[float]


class PerformanceProfile(_Strict):
    taus: list[float]
    conditions: dict[str, ProfileCurve]


class DataCondition(_Strict):
    """The training runs the compared arms build on: reported, never compared."""

    name: str
    label: str
    curves: dict[str, Curve]
    readers: list[str]
    """The compared conditions that read the data run."""


class DiagnosticSeries(_Strict):
    """One condition and task: per value (harness.run.diagnostics.VALUES) one series per seed, None where a seed
    has no finite value at that step; the whole value None where no seed has one."""

    steps: list[int]
    seeds: list[int]
    critic_loss: list[list[float | None]] | None = None
    actor_loss: list[list[float | None]] | None = None
    alpha: list[list[float | None]] | None = None
    entropy: list[list[float | None]] | None = None
    mean_q: list[list[float | None]] | None = None


class TrainingDiagnostics(_Strict):
    by_condition: dict[str, dict[str, DiagnosticSeries]]
    diverged: list[str]


TableCell = Union[Interval, str, int, float]
"""Key columns as text, `seed` as an int, values as floats, or as an Interval in a table pooled over seeds."""
TableRow = dict[str, TableCell]


class StatsFile(_Strict):
    """One claim at one budget, aggregated. `<task slug>` is harness.spec.tasks.task_slug(task)."""

    schema_version: int
    claim: str
    kind: str
    budget: str
    bootstrap_reps: int
    confidence: float
    """Of rliable's descriptive bootstrap intervals."""
    verdict_confidence: float
    """Of the intervals the rules read (Student-t, P(improvement))."""
    metric: str
    normalized: bool
    tasks: list[str]
    conditions: dict[str, ConditionInfo]
    """The compared conditions, in the claim's order."""
    scores: dict[str, dict[str, list[float]]]
    """condition -> task -> the metric's raw value per seed, in seed order."""
    aggregates: dict[str, dict[str, Interval]]
    """condition -> iqm, mean, median (and optimality_gap for normalized scores)."""
    comparisons: list[Comparison]
    primary_comparison: tuple[str, str] | None
    """The verdict's (x, y), where both are compared at this budget."""
    statistics: dict[str, float]
    """Every name a rule or control may read, `<family>.point|ci_low|ci_high` (harness.spec.rules)."""
    verdict: Verdict
    controls: list[Control]
    amendments: list[Amendment]
    paper_values: list[PaperValue]
    """The source's numbers (claim file `paper_result.values`), for the figures' reference marks."""
    paired: dict[str, dict[str, dict[str, dict[str, Interval]]]]
    """family -> scalar -> "x.y" -> task slug -> the mean per-seed difference (paired t)."""
    rules: Rules
    error_rates: dict[str, ErrorRate]
    """Per rule name: resampled from the runs' own values (a diagnostic; it gates nothing)."""
    design_rates: dict[str, DesignRate]
    """Per rule name: the rate at the claim's design, which gates the verdict; empty at the smoke budget."""
    pre_registration: PreRegistration
    parts: list[PartResult]
    """Per part of a claim stated in parts, in the claim file's order; empty for a claim in one piece."""
    sequential: Sequential | None
    """For a budget in stages; None otherwise."""
    power: Power | None
    settling_budget: SettlingBudget | None = None
    budget_fraction: BudgetFraction
    scalars: dict[str, dict[str, dict[str, Interval]]]
    """scalar -> condition -> task slug -> mean over seeds with a bootstrap CI."""
    tables: dict[str, dict[str, dict[str, list[TableRow]]]]
    """table -> task slug -> condition -> rows."""
    curves: dict[str, dict[str, Curve]] | None
    """condition -> task; None for kinds that train no agents."""
    data_condition: DataCondition | None
    sample_efficiency: dict[str, Curve] | None
    """Per condition, across tasks; None where the tasks' evaluation steps differ or no agents train."""
    performance_profile: PerformanceProfile | None
    training_diagnostics: TrainingDiagnostics | None
    """None where no run has diagnostics."""


def dumps_stats(stats: StatsFile) -> str:
    """The file's text: canonical JSON, so the same statistics give the same bytes."""
    return dumps_json(stats.model_dump(mode="json"))


def write_stats(path: Path, stats: StatsFile) -> None:
    write_text_atomic(path, dumps_stats(stats))


def read_stats(path: Path) -> StatsFile:
    """The stats.json at `path`, validated; StaleStatsFile for another schema version, StatsFileError for a
    missing, unreadable or malformed file (its first bad field named)."""
    try:
        data: Any = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise StatsFileError(f"{path}: missing (run `harness aggregate` for this claim first)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise StatsFileError(f"{path}: not valid JSON ({' '.join(str(error).split())})") from None
    if not isinstance(data, dict):
        raise StatsFileError(f"{path}: not a JSON object")
    version = data.get("schema_version")
    if version != STATS_SCHEMA_VERSION:
        raise StaleStatsFile(path, version)
    try:
        return StatsFile.model_validate(data)
    except ValidationError as error:
        raise StatsFileError(f"{path}: {first_problem(error)}") from None
