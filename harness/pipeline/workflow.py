"""Everything the Snakefile asks: which budget and claims, which runs exist, their resources. No torch.

The Snakefile stays a table of contents; each function here takes Snakemake's `wildcards` and is unit-tested.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any, Mapping

from harness.spec.algorithms import get_algorithm
from harness.spec.claims import BUDGET_NAMES, Claim, ClaimError, claim_paths, load_claims
from harness.spec.runs import (
    RunSpec, claim_dir, config_hash, data_run, expand_runs, resolved_config, run_dir, run_steps,
)
from harness.pipeline.progress import write_plan
from harness.spec.run_files import MANIFEST_FILE
from harness.run.seeding import MATMUL_PRECISIONS
from harness.spec.tasks import PATH_COMPONENT, StudyInfo, task_info

DEFAULT_BUDGET = "reduced"
NAME_PATTERN = PATH_COMPONENT.pattern.strip("^$")
EVAL_SECONDS_PER_STEP = 3e-4  # a policy forward pass + one MuJoCo step, generously
MODEL_FIT_MINUTES = 240  # every snapshot of a paper-budget run fit to convergence, VAML's value passes included


FAILED_LOG_LINES = 20


def logged(command: str) -> str:
    """A rule's shell command with its output in the rule's log. The profile keeps Snakemake quiet about rules,
    which hides its error block (the one that names the log), so a failed command shows the log's end itself."""
    return (f"{command} > {{log}} 2>&1 || {{{{ code=$?; echo \"failed with exit code $code; the last lines of "
            f"{{log}}:\" >&2; tail -n {FAILED_LOG_LINES} {{log}} >&2; exit $code; }}}}")


class WorkflowError(Exception):
    """A bad `--config` value."""


def _claim_ids(value: Any) -> list[str] | None:
    if value in (None, "", "all"):
        return None
    items = value if isinstance(value, (list, tuple)) else str(value).split(",")
    return [str(item).strip() for item in items if str(item).strip()]


DEVICE_PATTERN = re.compile(r"cpu|cuda(:\d+)?")


def report_folder(budget: str, root: str | Path = "report") -> Path:
    """Where a budget's report goes: the default budget's (the published one) at the root, every other budget's
    in a folder of its own, so a smoke check (CI's) never overwrites the published report."""
    return Path(root) if budget == DEFAULT_BUDGET else Path(root) / budget


class Pipeline:
    """The selected claims at the selected budget, as Snakemake sees them."""

    def __init__(self, config: Mapping[str, Any], claims_dir: str | Path = "claims", results: str | Path = "results",
                 report: str | Path = "report"):
        unknown = sorted(set(config) - {"budget", "claims", "device", "matmul_precision"})
        if unknown:
            raise WorkflowError(f"--config: unknown key {unknown[0]!r} (known: budget, claims, device, matmul_precision)")
        self.budget = str(config.get("budget", DEFAULT_BUDGET))
        if self.budget not in BUDGET_NAMES:
            raise WorkflowError(f"--config budget={self.budget}: must be one of {', '.join(BUDGET_NAMES)}")
        self.device = str(config.get("device", "cpu"))
        if not DEVICE_PATTERN.fullmatch(self.device):
            raise WorkflowError(f"--config device={self.device}: must be cpu, cuda or cuda:N")
        self.matmul_precision = str(config.get("matmul_precision", "highest"))
        if self.matmul_precision not in MATMUL_PRECISIONS:
            raise WorkflowError(f"--config matmul_precision={self.matmul_precision}: must be one of "
                                f"{', '.join(MATMUL_PRECISIONS)}")
        self.claims_dir = Path(claims_dir)
        self.results = Path(results)
        self.report_dir = report_folder(self.budget, report)
        try:
            self.claims: dict[str, Claim] = load_claims(claims_dir, _claim_ids(config.get("claims")))
        except ClaimError as error:
            raise WorkflowError(str(error)) from None
        if not self.claims:
            raise WorkflowError(f"{claims_dir}: no claim files")

    # -- targets ------------------------------------------------------------------------------------------
    @property
    def report_files(self) -> list[str]:
        return [str(self.report_dir / "index.html"), str(self.report_dir / "report.pdf")]

    @property
    def report_figures(self) -> str:
        return str(self.report_dir / "figures")

    def runs(self, claim_id: str) -> list[RunSpec]:
        return expand_runs(self.claims[claim_id], self.budget)

    def run_dirs_of_claim(self, wildcards: Any, checkpoints: Any = None) -> list[str]:
        """The runs a claim's aggregate reads. For a budget in stages, only the stages its looks call for: each
        undecided look's checkpoint output (harness/analysis/looks.py) adds the next stage's seeds."""
        claim = self.claims[wildcards.claim]
        stages = claim.budget(self.budget).stages
        seeds = claim.budget(self.budget).seeds
        if stages:
            seeds = stages[0]
            for look in range(1, len(stages)):
                output = checkpoints.look.get(budget=self.budget, claim=claim.id, look=str(look)).output[0]
                # harness/analysis/looks.py wrote it
                if json.loads(Path(output).read_text(encoding="utf-8"))["decided"]:
                    break
                seeds = stages[look]
        return [str(run_dir(self.results, spec)) for spec in self.runs(claim.id) if spec.seed < seeds]

    def run_dirs_of_look(self, wildcards: Any) -> list[str]:
        """The runs look k reads: the seeds of its stage."""
        stages = self.claims[wildcards.claim].budget(self.budget).stages or []
        seeds = stages[int(wildcards.look) - 1]
        return [str(run_dir(self.results, spec)) for spec in self.runs(wildcards.claim) if spec.seed < seeds]

    @property
    def selected_claims_pattern(self) -> str:
        """The `claim` wildcard of the rules that build runs and aggregates: the selected claims only, so that the
        other claims' stats.json, read by the report, are inputs as they stand, never rebuilt."""
        return "|".join(re.escape(claim_id) for claim_id in self.claims)

    @property
    def report_claims(self) -> list[str]:
        """The claims the report shows, in claim-file order (as `harness report` shows them): the selected ones
        and every other claim file that already has results at this budget, so that `--config claims=ID`
        refreshes one claim without dropping or reordering the rest."""
        selected = set(self.claims)
        return [path.stem for path in claim_paths(self.claims_dir) if path.stem in selected
                or (claim_dir(self.results, self.budget, path.stem) / "stats.json").is_file()]

    def stats_files(self, wildcards: Any = None) -> list[str]:
        return [str(claim_dir(self.results, self.budget, claim_id) / "stats.json") for claim_id in self.report_claims]

    def figure_dirs(self, wildcards: Any = None) -> list[str]:
        return [str(claim_dir(self.results, self.budget, claim_id) / "figures") for claim_id in self.report_claims]

    def claim_files(self, wildcards: Any = None) -> list[str]:
        return [str(Path(self.claims_dir) / f"{claim_id}.yaml") for claim_id in self.report_claims]

    def claim_arguments(self, wildcards: Any = None) -> str:
        return " ".join(f"--claim {claim_id}" for claim_id in self.report_claims)

    @property
    def progress_plan(self) -> Path:
        return self.results / self.budget / "logs" / "progress.json"

    def write_progress_plan(self, slots: int = 1) -> str:
        """Start the invocation's progress line (harness/pipeline/progress.py), `slots` runs side by side; the
        plan's summary, to print, with a line for each selected claim whose rules cannot decide at this budget
        (harness/analysis/design_plan.py)."""
        from harness.analysis.design_plan import descriptive_notes  # simulation code: only at the start of a real run

        runs = [(str(run_dir(self.results, spec)), float(self._runtime(spec)))
                for claim_id in self.claims for spec in self.runs(claim_id)]
        notes = [line for claim in self.claims.values() for line in descriptive_notes(claim, self.budget,
                                                                                       self.results)]
        return "\n".join([write_plan(self.progress_plan, runs, MANIFEST_FILE, slots=slots), *notes])

    @staticmethod
    def job_slots(workflow: Any) -> int:
        """How many one-thread runs Snakemake keeps going at once: --cores locally, --jobs on a cluster (where
        Snakemake has no total of cores)."""
        counts = []
        for name in ("cores", "nodes"):
            try:
                value = getattr(workflow, name)
            except Exception:  # snakemake raises WorkflowError for cores it was not given
                continue
            if isinstance(value, int) and 0 < value < 1_000_000:
                counts.append(value)
        return min(counts) if counts else 1

    # -- one run ------------------------------------------------------------------------------------------
    def spec(self, wildcards: Any) -> RunSpec:
        claim = self.claims[wildcards.claim]
        return RunSpec(claim.id, wildcards.condition, claim.task_for_slug(wildcards.task), int(wildcards.seed),
                       wildcards.budget)

    def data_run_inputs(self, wildcards: Any) -> list[str]:
        """A model-fitting run's input: the data run whose snapshots it reads (none for other runs)."""
        source = data_run(self.claims[wildcards.claim], self.spec(wildcards))
        return [] if source is None else [str(run_dir(self.results, source))]

    def config_hash(self, wildcards: Any) -> str:
        """A run's params: Snakemake reruns the run when the claim changes what the run would compute."""
        return config_hash(resolved_config(self.claims[wildcards.claim], self.spec(wildcards)))

    def mem_mb(self, wildcards: Any) -> int:
        spec = self.spec(wildcards)
        claim = self.claims[spec.claim]
        info = task_info(spec.task)
        if isinstance(info, StudyInfo):
            return 2048
        source = data_run(claim, spec)
        if self._is_model_fit(claim, spec):  # a model fit holds the data run's replay and a small model
            return 2048
        hyperparameters = claim.hyperparameters_for(spec.condition, spec.budget)
        steps = run_steps(claim, spec)
        if source is not None and getattr(hyperparameters, "initialize_from_pretrained", False):
            steps += run_steps(claim, source)  # a continued run holds its data run's replay too
        capacity = min(getattr(hyperparameters, "buffer_size", steps), steps)
        buffer_bytes = capacity * (2 * info.obs_dim + info.act_dim + 2) * 4
        # Buffer, its copy in a checkpoint and the serialized checkpoint, on top of torch + MuJoCo (~1 GB).
        return int(1024 + 3 * buffer_bytes / 2**20)

    def run_device(self, wildcards: Any) -> str:
        """The torch device of one run: --config device for training runs; the (numpy-sized) studies stay on CPU."""
        spec = self.spec(wildcards)
        if isinstance(task_info(spec.task), StudyInfo) or self._is_model_fit(self.claims[spec.claim], spec):
            return "cpu"  # studies and model fits are small models on CPU tensors
        return self.device

    @staticmethod
    def _is_model_fit(claim: Claim, spec: RunSpec) -> bool:
        return claim.experiment_kind.fits_on_runs and data_run(claim, spec) is not None

    def gpu(self, wildcards: Any) -> int:
        """GPUs a run asks the scheduler for (Snakemake's standard `gpu` resource; SLURM's --gpus)."""
        return int(self.run_device(wildcards).startswith("cuda"))

    def runtime(self, wildcards: Any) -> int:
        """Minutes, from the algorithm's cautious one-core throughput plus evaluation, with a 1.5x margin."""
        return self._runtime(self.spec(wildcards))

    def _runtime(self, spec: RunSpec) -> int:
        claim = self.claims[spec.claim]
        info = task_info(spec.task)
        if isinstance(info, StudyInfo):
            return info.minutes
        if self._is_model_fit(claim, spec):
            return MODEL_FIT_MINUTES
        budget = claim.budget(spec.budget)
        assert budget.eval_every is not None and budget.eval_episodes is not None  # an rl budget's (validated)
        steps = run_steps(claim, spec)
        algorithm = get_algorithm(claim.experiment.conditions[spec.condition].algorithm)
        evaluations = -(-steps // budget.eval_every)
        eval_seconds = evaluations * budget.eval_episodes * info.max_episode_steps * EVAL_SECONDS_PER_STEP
        seconds = steps / algorithm.steps_per_second + eval_seconds
        return max(5, int(1.5 * seconds / 60) + 5)
