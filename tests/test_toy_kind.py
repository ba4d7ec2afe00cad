"""A kind registered from the test directory (tests/toy_kind.py) goes through every stage as a built-in one does:
validate, a smoke run of each condition, aggregation, its figures and the report."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from tests.conftest import REPO

CLAIM = {
    "schema_version": 1, "id": "toy-coins", "title": "A biased coin shows more heads", "question": "More heads?",
    "source": {"document": None, "reference": "tests/toy_kind.py", "statement": "A 0.7 coin beats a fair one."},
    "paper_result": {"summary": "n/a"},
    "experiment": {"kind": "toy_coins", "tasks": ["toy-coins"], "conditions": {
        "fair": {"algorithm": "toy_coin_flips", "hyperparameters": {"bias": 0.5}},
        "biased": {"algorithm": "toy_coin_flips", "hyperparameters": {"bias": 0.7}}}},
    "metric": {"name": "heads_share"},
    "budgets": {"smoke": {"seeds": 3}, "reduced": {"seeds": 3, "descriptive": True},
                "paper": {"seeds": 5, "descriptive": True}},
    "verdict": {"supported_if": "mean_t.heads_share.biased.toy-coins.ci_low > 0.5",
                "contradicted_if": "mean_t.heads_share.biased.toy-coins.ci_high < 0.5",
                "rationale": "A test of the plumbing, not of coins."},
}


def _harness(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    """The command line with the toy kind registered first (a plugin must come before the claim schema)."""
    code = f"import sys; sys.path.insert(0, {str(REPO)!r}); import tests.toy_kind; from harness.cli import main; " \
           "raise SystemExit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_a_kind_registered_outside_the_harness_runs_through_every_stage(tmp_path: Path) -> None:
    (tmp_path / "claims").mkdir()
    (tmp_path / "claims" / "toy-coins.yaml").write_text(yaml.safe_dump(CLAIM, sort_keys=False))
    common = ("--claims", "claims", "--results", "results")
    done = _harness("validate", "claims/toy-coins.yaml", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    for condition in ("fair", "biased"):
        for seed in range(3):
            done = _harness("run", "--claim", "toy-coins", "--condition", condition, "--task", "toy-coins",
                            "--seed", str(seed), "--budget", "smoke", *common, cwd=tmp_path)
            assert done.returncode == 0, done.stderr
    for stage in ("aggregate", "figures"):
        done = _harness(stage, "--claim", "toy-coins", "--budget", "smoke", *common, cwd=tmp_path)
        assert done.returncode == 0, done.stderr
    folder = tmp_path / "results/smoke/claims/toy-coins"
    stats = json.loads((folder / "stats.json").read_text())
    assert stats["kind"] == "toy_coins" and stats["verdict"]["outcome"] == "smoke"
    shares = stats["scalars"]["heads_share"]
    assert 0.55 < shares["biased"]["toy-coins"]["point"] < 0.85 and 0.35 < shares["fair"]["toy-coins"]["point"] < 0.65
    assert len(stats["tables"]["flips"]["toy-coins"]["fair"]) == 20  # 200 flips in blocks of 10
    assert [f["name"] for f in json.loads((folder / "figures/index.json").read_text())] == ["heads_share"]
    done = _harness("report", "--budget", "smoke", "--output", "report", "--claim", "toy-coins", *common, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    html = (tmp_path / "report/index.html").read_text()
    assert "A biased coin shows more heads" in html and "figures/toy-coins/heads_share.png" in html


def test_every_built_in_kind_has_figures_and_its_headline_names_figures_it_draws() -> None:
    from harness.report.figures import KIND_FIGURES, figures_of
    from harness.spec.kinds import EXPERIMENT_KINDS

    assert set(KIND_FIGURES) == set(EXPERIMENT_KINDS)
    for kind, entry in KIND_FIGURES.items():
        assert set(entry.headline) <= {draw.__name__ for draw in entry.figures}, kind
    with pytest.raises(ValueError, match="'nosuch' has no figures: add its entry to KIND_FIGURES"):
        figures_of("nosuch")
