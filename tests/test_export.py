"""`harness export` and its Python entry points: the committed runs as one tidy table, and the score matrices
rliable's functions take, equal to what aggregation computed from."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from rliable import metrics

from harness.analysis.aggregate import aggregate_claim
from harness.spec.claims import load_claim
from harness.cli import main
from harness.analysis.export import RUN_COLUMNS, runs_frame, score_dict
from harness.run.synthetic import write_synthetic_runs


@pytest.fixture
def aggregated(claims_dir: Path, tmp_path: Path) -> tuple[Path, Path, dict]:
    claim = load_claim(claims_dir / "tiny.yaml")
    results = tmp_path / "results"
    write_synthetic_runs(claim, "smoke", results, lambda c, s: (900.0 if c == "sac" else 800.0) + 10 * s)
    stats = json.loads(aggregate_claim(claim, "smoke", results).read_text())
    return claims_dir, results, stats


def test_the_table_has_a_row_per_evaluation_with_its_runs_scalars(aggregated) -> None:
    claims_dir, results, stats = aggregated
    frame = runs_frame(results, "smoke", claims_dir)
    assert list(frame.columns[:len(RUN_COLUMNS)]) == list(RUN_COLUMNS)
    assert {"final_return", "mean_return", "best_return"} <= set(frame.columns)
    runs = frame.groupby(["condition", "task", "seed"])
    evaluations = len(frame) // runs.ngroups
    assert runs.ngroups == sum(c["runs_per_task"] for c in stats["conditions"].values()) * len(stats["tasks"])
    assert (runs.size() == evaluations).all() and evaluations > 1
    last = frame.sort_values("step").groupby(["condition", "seed"]).tail(1)
    # The synthetic curve rises to the final return: the last evaluation is it, as the run's scalar says.
    assert np.allclose(last["return"], last["final_return"])
    assert frame.equals(runs_frame(results, "smoke", claims_dir))  # the same files, the same table


def test_the_score_dict_is_what_the_aggregate_was_computed_from(aggregated) -> None:
    claims_dir, results, stats = aggregated
    scores = score_dict("tiny", "smoke", results, claims_dir)
    assert set(scores) == set(stats["conditions"])
    for condition, matrix in scores.items():
        assert matrix.shape == (stats["conditions"][condition]["runs_per_task"], len(stats["tasks"]))
        assert matrix[:, 0].tolist() == stats["scores"][condition][stats["tasks"][0]]
    # rliable's own function on it gives the aggregate's probability of improvement point.
    poi = metrics.probability_of_improvement(scores["sac"], scores["sb3"])
    assert poi == pytest.approx(stats["statistics"]["probability_of_improvement.point"])


def test_export_writes_csv_whole_and_refuses_what_it_cannot_write(aggregated, tmp_path: Path, capsys) -> None:
    claims_dir, results, _ = aggregated
    out = tmp_path / "runs.csv"
    arguments = ["export", "--budget", "smoke", "--claims", str(claims_dir), "--results", str(results)]
    assert main([*arguments, "--output", str(out)]) == 0
    assert pd.read_csv(out).shape == runs_frame(results, "smoke", claims_dir).shape
    assert main([*arguments, "--claim", "nosuch"]) == 2
    assert capsys.readouterr().err.strip().startswith("--claim nosuch: no claim file (known: tiny)")
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        assert main([*arguments, "--output", str(tmp_path / "runs.parquet")]) == 2
        assert "needs pyarrow" in capsys.readouterr().err
        assert not list(tmp_path.glob("*parquet*"))  # nothing half-written
