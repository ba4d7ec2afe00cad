"""The tasks a claim may name: a static table (no gymnasium import), any other gymnasium task with Box spaces
(looked up only when a claim names one), and the one factory that builds them."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING, Any, Sequence, Union, cast

from harness.spec.env_ids import register_harness_envs

if TYPE_CHECKING:  # gymnasium is imported only to make an env
    from gymnasium.spaces import Box

# Claim ids, condition names and task slugs become path components: nothing else is allowed.
PATH_COMPONENT = re.compile(r"^[a-z0-9][a-z0-9._-]*$")
# Condition names also appear inside dotted statistic names (`iqm.<condition>.point`), so no dots.
CONDITION_NAME = re.compile(r"^[a-z0-9][a-z0-9_-]*$")


RL_SCALARS = ("final_return", "best_return", "mean_return")
"""Per-run scalars every `rl` run reports: the mean of the last `metric.last_evals` evaluations, the best one, and
the mean of all of them (the area under the learning curve per evaluation: it keeps ranking arms after both reach
a task's maximum return, where the final return ties)."""


@dataclass(frozen=True)
class TableSpec:
    """A per-run table (`<name>.csv` in the run directory) and how aggregation summarizes it.

    "grouped": rows with equal `keys` are pooled over seeds into a mean with a bootstrap CI per value column;
    "first_seed": the rows of seed 0 are kept as they are (example trajectories for a figure);
    "per_seed": every seed's rows are kept, each with its seed (a figure panel per training seed).
    """

    name: str
    keys: tuple[str, ...]
    values: tuple[str, ...]
    summary: str = "grouped"

    @property
    def columns(self) -> tuple[str, ...]:
        """The CSV header: the keys, then the values."""
        return self.keys + self.values

    @property
    def file_name(self) -> str:
        return f"{self.name}.csv"

    def check_rows(self, rows: Sequence[Sequence[Any]]) -> None:
        """Refuse a row whose cells do not match the columns (a writer out of step with its declared table)."""
        for number, row in enumerate(rows):
            if len(row) != len(self.columns):
                raise ValueError(f"table {self.name!r}: row {number} has {len(row)} cells, but the table declares "
                                 f"{len(self.columns)} columns ({', '.join(self.columns)})")


@dataclass(frozen=True)
class Analysis:
    """A measurement after training, with the stochastic policy (e.g. which goals the rollouts reach)."""

    name: str
    entry_point: str
    """`module:function(env_factory, policy, episodes, seed, out_dir) -> dict[str, float]`, `policy` the
    trained agent (harness.run.context.Policy: `act`, `act_deterministic`, and what else the analysis needs)."""
    scalars: tuple[str, ...]
    tables: tuple[TableSpec, ...] = ()
    reads_replay: bool = False
    """Whether the entry point also takes `replay=` (the run's replay buffer: what training saw)."""


@dataclass(frozen=True)
class TaskInfo:
    """What the harness knows about an RL task before creating it."""

    env_id: str
    obs_dim: int
    act_dim: int
    max_episode_steps: int
    paper_versions: str
    """The environment versions the source papers used, for the report's deviations list."""
    version_notes: str
    """How this version differs from the papers' (rewards, observations, termination)."""
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    analysis: Analysis | None = None
    kind: str = "rl"

    @property
    def slug(self) -> str:
        return task_slug(self.env_id)

    @property
    def scalars(self) -> tuple[str, ...]:
        return RL_SCALARS + (self.analysis.scalars if self.analysis else ())

    @property
    def tables(self) -> tuple[TableSpec, ...]:
        return self.analysis.tables if self.analysis else ()


@dataclass(frozen=True)
class StudyInfo:
    """A non-RL task: one run computes every setting of a study for one seed (no environment)."""

    env_id: str
    """The task's name (kept as `env_id` so every task has one id field)."""
    kind: str
    description: str
    scalars: tuple[str, ...]
    tables: tuple[TableSpec, ...] = ()
    paper_versions: str = "n/a"
    version_notes: str = "no environment"
    minutes: int = 10
    """A cautious one-core runtime for Snakemake's `runtime` resource (the slowest sampler measured x 5)."""
    width: int | None = None
    """The setting a study sweeps, where its tasks are one setting each (model learning: the true dynamics'
    hidden width, the x axis of its figures and the rows of its table)."""

    @property
    def slug(self) -> str:
        return task_slug(self.env_id)


def task_slug(env_id: str) -> str:
    """`Hopper-v5` -> `hopper-v5`: the path component a task gets under results/."""
    return env_id.lower()


_V5 = "gymnasium 1.x MuJoCo v5 on mujoco>=3 (the papers: mujoco-py)"
_HEALTHY_FIX = "the healthy reward is now paid only while healthy (v2-v4 paid it on the terminating step too)"

# Notes summarize the 'Version History' in gymnasium's own env docstrings (gymnasium/envs/mujoco/*_v5.py).
_MUJOCO_TASKS = [
    TaskInfo("InvertedPendulum-v5", 4, 1, 1000, "v2", f"{_V5}; {_HEALTHY_FIX}; action range [-3, 3]."),
    TaskInfo("Hopper-v5", 11, 3, 1000, "v2/v3", f"{_V5}; {_HEALTHY_FIX}."),
    TaskInfo(
        "Walker2d-v5", 17, 6, 1000, "v2/v3",
        f"{_V5}; {_HEALTHY_FIX}; both feet now have friction 1.9 (v2-v4: right foot 0.9), "
        "so the right foot slides less.",
    ),
    TaskInfo("HalfCheetah-v5", 17, 6, 1000, "v2/v3", f"{_V5}; reward unchanged, no termination."),
    TaskInfo(
        "Ant-v5", 105, 8, 1000, "v2 or rllab Ant",
        f"{_V5}; {_HEALTHY_FIX}; contact cost always in the reward; observation drops the "
        "always-zero worldbody contact forces (105-dim; v2: 111).",
    ),
    TaskInfo(
        "Humanoid-v5", 348, 17, 1000, "v2 or rllab Humanoid",
        f"{_V5}; {_HEALTHY_FIX}; contact cost restored as in v3 (removed in v4); observation drops "
        "always-zero worldbody/root terms (348-dim; v2: 376); action range [-0.4, 0.4].",
    ),
    TaskInfo(
        "Pusher-v5", 23, 7, 100, "v2",
        f"{_V5}; object density raised above air's; distance rewards now use the state after the "
        "physics step (v2-v4: before); action range [-2, 2].",
    ),
]


_GOAL_COVERAGE_TABLES = (
    TableSpec("goal_hits", keys=("goal",), values=("share",)),
    TableSpec("trajectories", keys=("episode", "t"), values=("x", "y"), summary="first_seed"),
)


def _goal_coverage(goals: int) -> Analysis:
    return Analysis(
        "goal_coverage", "harness.envs.multigoal:goal_coverage",
        scalars=("reached_fraction", "goal_entropy", "goals_covered", "left_share",
                 *(f"goal_share_{i}" for i in range(goals)), "goals_explored"),
        tables=_GOAL_COVERAGE_TABLES, reads_replay=True,
    )


_MULTIGOAL_TASKS = [
    TaskInfo(
        "MultiGoal-v0", 2, 2, 30, "SQL's multi-goal environment (Haarnoja et al. 2017), S2AC authors' variant",
        "harness/envs/multigoal.py: the S2AC variant (start at the origin, +10 on reaching a goal, done within 0.5)",
        analysis=_goal_coverage(4),
    ),
    TaskInfo(
        "MultiGoalAsymmetric-v0", 2, 2, 30, "S2AC Sec. 4.2 asymmetric three-goal variant",
        "harness/envs/multigoal.py: goals (5, 0), (-4, 3), (-4, -3)", analysis=_goal_coverage(3),
    ),
]

HEADING_MODES = ("resampled", "fixed", "deterministic")
HEADING_STATISTICS = ("mean_resultant_length", "rayleigh_p", "sector_entropy", "weighted_resultant_length",
                      "circular_std", "moved_fraction", "mean_distance", "mean_heading", "concentrated")
_HEADING_DIVERSITY = Analysis(
    "heading_diversity", "harness.envs.ant_directions:heading_diversity",
    scalars=tuple(f"{name}_{mode}" for mode in HEADING_MODES for name in HEADING_STATISTICS),
    tables=(TableSpec("headings", keys=("mode", "episode"), values=("dx", "dy"), summary="per_seed"),),
)
"""Where the rollouts of a trained policy go, per latent sampling mode (harness/envs/ant_directions.py)."""

_ANT_TASKS = [
    TaskInfo(
        "AntAnyDirection-v5", 107, 8, 1000, "the LSP authors' multi-direction ant (rllab Ant)",
        f"{_V5}; harness/envs/ant_directions.py: Ant-v5 with the xy speed as the progress reward and the "
        "authors' weights (survive 0.05, control 0.005, contact 5e-4); torso x, y kept in the observation as in "
        "rllab's; v5's contact forces and joint layout differ from rllab's ant.",
        analysis=_HEADING_DIVERSITY,
    ),
]

ENTROPY_TABLE = TableSpec("entropy", keys=("setting", "estimator"), values=("estimate", "truth", "error", "headline"))
_ENTROPY_SCALARS = ("abs_error", "abs_error_last", "estimate", "truth", "mean_abs_error")
"""The first setting's headline error (with its estimate and truth), the last setting's, and their mean over settings."""
ENTROPY_TRACE_TABLE = TableSpec("entropy_steps", keys=("setting", "step"), values=("estimate", "truth", "movement"))
"""Declared by the paper's Gaussian study only: its runs trace the estimate and the particles' movement per step
(harness/experiments/entropy.py::TRACE_STEPS)."""
_STUDIES = [
    StudyInfo(f"entropy-{name}", "entropy_estimation", description, _ENTROPY_SCALARS,
              (ENTROPY_TABLE,) + ((ENTROPY_TRACE_TABLE,) if name == "gaussian" else ()))
    for name, description in [
        ("gaussian", "the paper's 2-D Gaussian target from its two initial distributions (S2AC Sec. 4.1, Fig. 4a)"),
        ("kernel-sigma", "kernel sigma in {0.1, 1, 3, 5, 7, 10, 100} on the 2-D Gaussian (Fig. 4c)"),
        ("particles-steps", "(particles, steps) in {(10,20), (20,20), (100,100), (200,200)} on the 2-D Gaussian"),
        ("dimension", "Gaussian targets of dimension 2, 10, 20, 100"),
        ("gmm", "Gaussian mixtures: components {1, 2, 4, 6} x std {0.5, 1, 2, 5} (Fig. 4b)"),
    ]
]

SNAPSHOT_FIT_SCALARS = (
    "value_aware_error_first", "value_aware_error_last", "value_aware_error_mean", "value_aware_error_max",
    "log_error_growth", "nll_last", "mean_std_last", "fits_converged",
)
"""What a model fit on a training run's snapshots reports (harness/experiments/snapshot_models.py): the test
value-aware error at the first and last snapshot, its mean and max over snapshots, ln(last / first), the
last snapshot's test NLL and mean predicted std, and the share of snapshot fits that early stopping ended (the
others ran into the epoch limit: not converged)."""
SNAPSHOT_FIT_TABLE = TableSpec("snapshot_fit", keys=("step",),
                               values=("value_aware_error", "nll", "mean_std", "epochs", "converged"))
SNAPSHOT_FIT_TABLES = (SNAPSHOT_FIT_TABLE,)


@dataclass(frozen=True)
class TableScalar:
    """A per-run scalar read off one row of the run's own table when the run is read, not written by the run:
    a control can then name exactly the rows a rule reads, and the committed runs need no rerun to offer it."""

    name: str
    table: str
    column: str
    row: str
    """"first" or "last", in the table's row order."""


SNAPSHOT_FIT_TABLE_SCALARS = (
    TableScalar("first_fit_converged", "snapshot_fit", "converged", "first"),
    TableScalar("last_fit_converged", "snapshot_fit", "converged", "last"),
)
"""Whether the first (last) snapshot's fit converged: growth reads both snapshots, the last-snapshot comparison
only the last, so a control on the fits a rule reads needs each one alone (fits_converged is their share)."""
VAML_WIDTHS = (32, 64, 128, 256, 512, 1024)
"""h, the hidden width of the artificial environment's dynamics (VAML report Sec. 5.1; the authors' 2**5 .. 2**10)."""
VAML_REALIZABILITY_SCALARS = (
    *(f"{name}_{model}" for name in ("value_aware_error", "value_aware_error_unbiased", "nll", "mean_std", "epochs")
      for model in ("realizable", "unrealizable")),
    "nll_gap", "value_aware_error_true", "value_aware_error_unbiased_true", "nll_true", "mean_std_true",
    "mean_abs_state_step_1", "mean_abs_state_step_20", "mean_abs_state_last_step",
)
"""Per run (harness/experiments/vaml_realizability.py): each fitted model's test value-aware error (Eq. 8) by the
authors' K-sample estimator and without its bias (`_unbiased`: each row's squared gap less the K values' sample
variance / K), NLL, mean predicted std and epochs; nll_gap = unrealizable - realizable NLL; the true dynamics' error, NLL and mean std
(the floor); the rollouts' mean |s| after steps 1, 20 and the last (200)."""
# Cautious one-core minutes: the worst case, both models running all 1000 epochs, at the seconds per epoch measured
# on one core (40,000 training transitions: about 0.8 s at h = 32 and 3-6 s at h = 512, VAML and reg-VAML the
# slower), h = 1024 scaled by parameter count, x 1.5. Measured fits stopped early within 4-12 epochs.
_VAML_MINUTES = {32: 120, 64: 150, 128: 180, 256: 300, 512: 480, 1024: 1200}
_VAML_STUDIES = [
    StudyInfo(
        f"vaml-artificial-h{h}", "model_learning",
        f"the VAML report's artificial environment with true dynamics of two hidden layers of {h} (Sec. 5.1)",
        VAML_REALIZABILITY_SCALARS, paper_versions="the VAML report's artificial environment (Sec. 5.1, App. C)",
        version_notes="harness/envs/artificial.py", minutes=_VAML_MINUTES[h], width=h,
    )
    for h in VAML_WIDTHS
]

TABULAR_LEMMA_SCALARS = (
    "stated_bound_violation_rate", "stated_reachable_bound_violation_rate", "corrected_bound_violation_rate",
    "max_stated_bound_excess", "max_stated_reachable_bound_excess", "stated_bound_above_one_rate",
    "corrected_bound_slack", "visit_count_above_one_share", "max_visit_count", "reachable_fraction",
    "all_states_reachable_share", "exact_success", "empirical_success", "max_empirical_error",
    "empirical_mismatch_rate",
)
"""Per run (harness/experiments/tabular_lemma.py), over its (random MDP, D) cells: the share of cells where the exact
success probability is below the lemma's bound as stated (Eq. 13's p over all N states, against success on all N),
below Eq. 13's p over the reachable states, and below the corrected union bound (visit probabilities, reachable
states); the largest excess of each stated bound over the exact probability; the share of cells where the stated
bound is above 1; the mean gap exact - corrected bound; the share of MDPs with an Eq. 13 p(s) > 1 and the mean of
max_s p(s); the mean share of states pi* reaches (and of MDPs where it reaches all); the mean exact and empirical
success; max |empirical - exact| and the share of cells beyond 4 standard errors (is the algorithm what the exact
formula assumes?)."""
TABULAR_LEMMA_TABLES = (
    TableSpec("tabular_bounds", keys=("episodes",), values=(
        "exact_success", "empirical_success", "exact_success_all_states", "empirical_success_all_states",
        "stated_bound", "stated_bound_reachable", "corrected_bound", "stated_violation_share",
        "stated_reachable_violation_share", "corrected_violation_share",
    )),
)
_LSP_LEMMA = "the latent-space-policy report's tabular setting (Sec. 3.5): random instances, none given"
_TABULAR_STUDIES = [
    StudyInfo(task_id, "tabular", f"{description} (LSP report Sec. 3.5, Lemma 1)", TABULAR_LEMMA_SCALARS,
              TABULAR_LEMMA_TABLES, paper_versions=_LSP_LEMMA, version_notes="harness/experiments/tabular_lemma.py",
              minutes=10)
    for task_id, description in [
        ("tabular-random-mdp", "random deterministic MDPs (every (s, a) to a uniform random state): pi*'s paths end "
         "in cycles, so Eq. 13's p(s) exceeds 1 on revisited states"),
        ("tabular-time-indexed", "random deterministic MDPs whose states carry the time step (layer t to layer "
         "t + 1): no state is revisited within an episode, so Eq. 13's p(s) is the visit probability"),
    ]
]

_ALL_TASKS: list[Union[TaskInfo, StudyInfo]] = [*_MUJOCO_TASKS, *_ANT_TASKS, *_MULTIGOAL_TASKS, *_STUDIES,
                                                *_VAML_STUDIES, *_TABULAR_STUDIES]
TASKS: dict[str, Union[TaskInfo, StudyInfo]] = {info.env_id: info for info in _ALL_TASKS}


class UnknownTask(ValueError):
    """A task id that is neither in the harness's table nor a usable gymnasium registration."""


def _nearest_tasks(env_id: str, known: set[str], most: int = 3) -> str:
    """"; did you mean ...?" with the closest known ids (the harness's own first), or "" where none is close."""
    import difflib

    close = difflib.get_close_matches(env_id, sorted(known), n=most, cutoff=0.6)
    close = sorted(close, key=lambda name: name not in TASKS)  # stable: the closest first within each group
    return f"; did you mean {', '.join(close)}?" if close else ""


def task_info(env_id: str) -> Union[TaskInfo, StudyInfo]:
    """The harness's entry for a task, else that of a gymnasium-registered one (see `registered_task`)."""
    if env_id in TASKS:
        return TASKS[env_id]
    return registered_task(env_id)


def study_width(task: str) -> int:
    """A study task's swept width (StudyInfo.width), by its id or its slug."""
    info = TASKS.get(task) or next((i for i in TASKS.values() if i.slug == task), None)
    if not isinstance(info, StudyInfo) or info.width is None:
        raise ValueError(f"task {task!r} is not a study task with a width")
    return info.width


def is_task(env_id: str) -> bool:
    try:
        task_info(env_id)
    except UnknownTask:
        return False
    return True


@lru_cache(maxsize=None)
def registered_task(env_id: str) -> TaskInfo:
    """Any gymnasium task with a Box action space and a flat Box observation space, registered with a time limit
    (the harness's own table adds what the papers' versions were; for these a claim lists it in `deviations`).
    Building the env once is how its spaces are known: gymnasium's registry does not record them."""
    import gymnasium as gym

    register_harness_envs()

    try:
        spec = gym.spec(env_id)
    except gym.error.Error:
        raise UnknownTask(f"unknown task {env_id!r}: neither the harness's nor registered with gymnasium"
                          + _nearest_tasks(env_id, set(TASKS) | set(gym.registry))) from None
    if spec.max_episode_steps is None:
        raise UnknownTask(f"task {env_id!r} is registered without max_episode_steps; the harness needs a time limit")
    try:
        env = gym.make(env_id)
    except Exception as error:  # a missing optional dependency, a broken entry point: any is a bad task
        raise UnknownTask(f"task {env_id!r} cannot be made: {type(error).__name__}: {error}") from None
    try:
        act, obs = env.action_space, env.observation_space
        if not isinstance(act, gym.spaces.Box) or len(act.shape) != 1:
            raise UnknownTask(f"task {env_id!r} has action space {act}; the harness's algorithms need a 1-D Box")
        if not isinstance(obs, gym.spaces.Box) or len(obs.shape) != 1:
            raise UnknownTask(f"task {env_id!r} has observation space {obs}; the harness needs a 1-D Box")
    finally:
        env.close()
    return TaskInfo(env_id, int(obs.shape[0]), int(act.shape[0]), int(spec.max_episode_steps),
                    paper_versions="not recorded by the harness (list it in the claim's deviations)",
                    version_notes=f"gymnasium {gym.__version__}'s registration ({spec.entry_point}); the harness "
                                  "has no notes on how it differs from the source's version.")


def make_env(env_id: str, env_kwargs: dict[str, Any] | None = None):
    """Build a task for training or evaluation, with actions rescaled to [-1, 1].

    Policies act in [-1, 1] (softlearning and SB3 do the same); the rescaling is affine, so it only shifts
    log-probabilities by a constant and leaves every algorithm's optimum unchanged.
    """
    import gymnasium as gym
    import numpy as np
    from gymnasium.wrappers import RescaleAction

    register_harness_envs()

    info = task_info(env_id)
    if not isinstance(info, TaskInfo):
        raise ValueError(f"{env_id!r} is a {info.kind} study, not an environment")
    kwargs = {**info.env_kwargs, **(env_kwargs or {})}
    env = gym.make(env_id, **kwargs)
    action_space = cast("Box", env.action_space)  # every task here has continuous actions
    low, high = action_space.low, action_space.high
    if not (np.all(low == -1.0) and np.all(high == 1.0)):
        ones = np.ones(action_space.shape, dtype=np.float32)
        env = RescaleAction(env, min_action=-ones, max_action=ones)
    return env
