"""Shared fixtures: a small valid claim (as data and as a file) and a temporary project layout."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
import yaml

REPO = Path(__file__).resolve().parent.parent

TINY_CLAIM: dict[str, Any] = {
    "schema_version": 1,
    "id": "tiny",
    "title": "A tiny claim for tests",
    "source": {"document": None, "reference": "tests", "statement": "SAC learns InvertedPendulum."},
    "paper_result": {"summary": "n/a"},
    "experiment": {
        "kind": "rl",
        "tasks": ["InvertedPendulum-v5"],
        "conditions": {
            "sac": {"algorithm": "sac", "hyperparameters": {"start_steps": 200, "update_after": 200,
                                                           "batch_size": 64, "hidden_sizes": [32, 32]}},
            "sb3": {"algorithm": "sb3_sac", "hyperparameters": {"start_steps": 200, "update_after": 200,
                                                               "batch_size": 64, "hidden_sizes": [32, 32]}},
        },
    },
    "metric": {"name": "final_return", "last_evals": 1},
    "budgets": {
        "smoke": {"seeds": 2, "steps": 600, "eval_every": 300, "eval_episodes": 2},
        # 300 bootstrap replications, not the reduced default 2,000: aggregation tests then take seconds, not tens.
        # descriptive: 2 seeds per arm cannot decide P(improvement), nor can 5 exclude 0.3 from above; validate
        # would otherwise refuse the design (tests/test_design_rates.py checks that it does).
        "reduced": {"seeds": 2, "steps": 3000, "eval_every": 500, "eval_episodes": 2, "checkpoint_every": 400,
                    "bootstrap_reps": 300, "descriptive": True},
        "paper": {"seeds": 5, "steps": 100000, "eval_every": 5000, "eval_episodes": 10, "descriptive": True},
    },
    "verdict": {
        "compare": {"x": "sac", "y": "sb3"},
        "supported_if": "probability_of_improvement.ci_low > 0.3",
        "contradicted_if": "probability_of_improvement.ci_high < 0.3",
        "rationale": "test",
    },
}


@pytest.fixture
def claim_data() -> dict[str, Any]:
    return copy.deepcopy(TINY_CLAIM)


class _NoAliasDumper(yaml.SafeDumper):
    """Claim files refuse YAML aliases, so test data shared between keys is written out in full."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


def write_claim(folder: Path, data: dict[str, Any], name: str | None = None) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name or data.get('id', 'claim')}.yaml"
    path.write_text(yaml.dump(data, Dumper=_NoAliasDumper, sort_keys=False, allow_unicode=True), encoding="utf-8")
    return path


@pytest.fixture
def claims_dir(tmp_path: Path, claim_data: dict[str, Any]) -> Path:
    folder = tmp_path / "claims"
    write_claim(folder, claim_data)
    return folder


def aggregate_and_draw(claim: Any, budget: str, results: Path, **options: Any) -> Path:
    """Both stages a report reads, in the pipeline's order: stats.json, then the figures drawn from it."""
    from harness.analysis.aggregate import aggregate_claim
    from harness.report.figure_stage import draw_figures

    path = aggregate_claim(claim, budget, results, **options)
    draw_figures(claim, budget, results, force=bool(options.get("force")))
    return path
