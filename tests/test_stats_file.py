"""stats.json as a model: a round trip loses nothing, the same statistics give the same bytes, and a malformed or
old file is refused in one line naming the file and the field."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from harness.analysis.aggregate import aggregate_claim, compute_stats
from harness.analysis.collect import collect_runs
from harness.spec.claims import Claim, load_claim
from harness.cli import main
from harness.statistics.intervals import Interval
from harness.analysis.stats_file import (STATS_SCHEMA_VERSION, StaleStatsFile, StatsFile, StatsFileError, dumps_stats,
                                read_stats, write_stats)
from harness.pipeline.status import claim_status
from harness.run.synthetic import write_synthetic_runs
from tests.stats_files import minimal_stats

BUDGET = "smoke"


def _aggregated(claims_dir: Path, results: Path) -> tuple[Claim, Path]:
    claim = load_claim(claims_dir / "tiny.yaml")
    write_synthetic_runs(claim, BUDGET, results, lambda c, s: (900.0 if c == "sac" else 100.0) + 100 * s)
    return claim, aggregate_claim(claim, BUDGET, results)


def _rewrite(path: Path, change) -> None:  # type: ignore[no-untyped-def]
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def test_an_aggregated_file_reads_back_as_the_model_that_wrote_it(claims_dir: Path, tmp_path: Path) -> None:
    results = tmp_path / "results"
    claim, path = _aggregated(claims_dir, results)
    stats = read_stats(path)
    assert stats == compute_stats(claim, BUDGET, collect_runs(claim, BUDGET, results), results=results)
    assert StatsFile.model_validate_json(dumps_stats(stats)) == stats
    assert dumps_stats(stats).encode() == path.read_bytes()  # reading and writing again changes no byte
    assert stats.schema_version == STATS_SCHEMA_VERSION == 5
    assert stats.scores["sac"]["InvertedPendulum-v5"] == [900.0, 1000.0]
    assert stats.aggregates["sac"]["mean"] == Interval(950.0, 900.0, 1000.0)
    # Keys a claim may lack are present and null, never absent.
    raw = json.loads(path.read_text())
    assert raw["training_diagnostics"] is None and raw["data_condition"] is None
    assert set(raw) == set(StatsFile.model_fields)


def test_table_cells_keep_their_types_through_a_round_trip() -> None:
    rows = [{"goal": "3", "seed": 0, "x": 2.0, "share": Interval(0.25, 0.0, 0.5)}]
    stats = minimal_stats(tables={"goal_hits": {"task-a": {"a": rows}}})
    again = StatsFile.model_validate_json(dumps_stats(stats))
    assert again == stats
    cell = again.tables["goal_hits"]["task-a"]["a"][0]
    assert [type(cell[k]) for k in ("goal", "seed", "x", "share")] == [str, int, float, Interval]


def test_the_same_runs_give_the_same_bytes(claims_dir: Path, tmp_path: Path) -> None:
    claim, path = _aggregated(claims_dir, tmp_path / "results")
    first = path.read_bytes()
    assert aggregate_claim(claim, BUDGET, tmp_path / "results", force=True).read_bytes() == first
    copy = tmp_path / "copy.json"
    write_stats(copy, read_stats(path))
    write_stats(copy, read_stats(copy))
    assert copy.read_bytes() == first


@pytest.mark.parametrize("change, field, message", [
    (lambda d: d["verdict"].update(outcome="maybe"), "verdict.outcome", "Input should be"),
    (lambda d: d.pop("training_diagnostics"), "training_diagnostics", "Field required"),
    (lambda d: d["aggregates"]["sac"]["mean"].pop("ci_low"), "aggregates.sac.mean.ci_low", "required"),
    (lambda d: d.update(extra_key=1), "extra_key", "Extra inputs are not permitted"),
])
def test_a_malformed_file_is_refused_in_one_line_naming_file_and_field(claims_dir: Path, tmp_path: Path, change,
                                                                      field: str, message: str) -> None:
    _, path = _aggregated(claims_dir, tmp_path / "results")
    _rewrite(path, change)
    with pytest.raises(StatsFileError) as error:
        read_stats(path)
    text = str(error.value)
    assert text.startswith(f"{path}: {field}: ") and message in text and "\n" not in text


def test_the_report_command_prints_the_error_and_exits_2(claims_dir: Path, tmp_path: Path, capsys) -> None:
    results = tmp_path / "results"
    _, path = _aggregated(claims_dir, results)
    path.write_text('{"schema_version": 2, "claim": ')
    code = main(["report", "--claims", str(claims_dir), "--results", str(results), "--budget", BUDGET,
                 "--output", str(tmp_path / "report")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith(f"{path}: not valid JSON (") and err.count("\n") == 1


def test_a_file_of_the_old_schema_is_out_of_date(claims_dir: Path, tmp_path: Path) -> None:
    results = tmp_path / "results"
    claim, path = _aggregated(claims_dir, results)
    assert claim_status(claim, BUDGET, results).aggregate == "current"
    _rewrite(path, lambda d: d.update(schema_version=2))
    with pytest.raises(StaleStatsFile, match=r"schema_version 2, this harness reads 5"):
        read_stats(path)
    status = claim_status(claim, BUDGET, results)
    assert status.aggregate == "out of date: schema version 2 (this harness writes 5)"
    assert status.verdict is None and status.runs_done == status.runs_planned
