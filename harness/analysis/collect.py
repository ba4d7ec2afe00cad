"""A claim's runs at a budget, read and checked against the claim, as the aggregation reads them: every run present,
readable and made with the claim's configuration, or one error naming every one that is not."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from harness.spec.claims import Claim
from harness.spec.run_files import RunOutputError, RunRecord, read_run, with_table_scalars
from harness.spec.runs import config_hash, expand_runs, resolved_config, run_dir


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


def score_matrix(claim: Claim, budget: str, runs: dict[tuple[str, str], list[RunRecord]], condition: str,
                  tasks: list[str]) -> np.ndarray:
    """`(num_seeds, num_tasks)`: row k holds seed k on every task (rliable stratifies by task column)."""
    columns = []
    for task in tasks:
        by_seed = sorted(runs[(condition, task)], key=lambda r: r.summary.seed)
        columns.append([r.summary.metric.value for r in by_seed])
    return np.array(columns, dtype=float).T


def curve_arrays(runs: list[RunRecord]) -> tuple[list[int], np.ndarray]:
    ordered = sorted(runs, key=lambda r: r.summary.seed)
    steps = [p.step for p in ordered[0].curve]
    for record in ordered[1:]:
        if [p.step for p in record.curve] != steps:
            raise RunOutputError(f"{record.path}: evaluation steps differ from {ordered[0].path}")
    return steps, np.array([[p.return_mean for p in r.curve] for r in ordered], dtype=float)
