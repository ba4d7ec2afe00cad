"""A small, valid StatsFile to build figure and reader tests on: one condition, one task, nothing computed."""

from __future__ import annotations

from typing import Any

from harness.statistics.intervals import Interval
from harness.analysis.stats_file import STATS_SCHEMA_VERSION, StatsFile


def minimal_stats(**fields: Any) -> StatsFile:
    """A stats file for claim `tiny` at the reduced budget, every key present; `fields` replace any of them."""
    base: dict[str, Any] = {
        "schema_version": STATS_SCHEMA_VERSION, "claim": "tiny", "kind": "rl", "budget": "reduced",
        "bootstrap_reps": 2000, "confidence": 0.95, "verdict_confidence": 0.95, "metric": "final_return",
        "normalized": False, "tasks": ["task-a"],
        "conditions": {"a": {"label": "A", "algorithm": "sac", "runs_per_task": 2}},
        "scores": {"a": {"task-a": [1.0, 2.0]}},
        "aggregates": {"a": {"iqm": Interval(1.5, 1.0, 2.0)}},
        "comparisons": [], "primary_comparison": None, "statistics": {},
        "verdict": {"outcome": "inconclusive", "text": "neither pre-registered rule held",
                    "supported_rule_held": False, "contradicted_rule_held": False, "rules_outcome": "inconclusive",
                    "failed_controls": []},
        "controls": [], "amendments": [], "paper_values": [], "paired": {},
        "rules": {"supported_if": "x.ci_low > 0", "contradicted_if": "x.ci_high < 0"},
        "error_rates": {}, "design_rates": {}, "pre_registration": {"digests": {}, "amendments": 0}, "parts": [], "sequential": None, "power": None, "budget_fraction": {"steps": {}, "seeds": 0.5, "tasks": 1.0},
        "scalars": {}, "tables": {}, "curves": None, "data_condition": None, "sample_efficiency": None,
        "performance_profile": None, "training_diagnostics": None,
    }
    return StatsFile.model_validate(base | fields)
