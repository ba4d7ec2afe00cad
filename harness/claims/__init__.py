"""Claim files: their pydantic schema (schema), cross-field checks (consistency), and a safe YAML loader with
errors that name the file and the field (loading). Every public name is re-exported here."""

from harness.claims.schema import (
    BUDGET_NAMES, SCHEMA_VERSION, Amendment, Budget, Budgets, Claim, Compare, Condition, Control, Experiment, Metric,
    Normalization, PaperResult, PathName, Source, StrictModel, VerdictRules,
)
from harness.claims.consistency import MAX_NOMINAL_RATE, reads_data_run, rule_vocabulary
from harness.claims.loading import (
    MAX_CLAIM_BYTES, MAX_FLOW_DEPTH, ClaimError, claim_paths, load_claim, load_claims, parse_yaml, validate_claim_data,
)

__all__ = [
    "BUDGET_NAMES", "SCHEMA_VERSION", "Amendment", "Budget", "Budgets", "Claim", "Compare", "Condition", "Control",
    "Experiment", "Metric", "Normalization", "PaperResult", "PathName", "Source", "StrictModel", "VerdictRules",
    "MAX_NOMINAL_RATE", "reads_data_run", "rule_vocabulary",
    "MAX_CLAIM_BYTES", "MAX_FLOW_DEPTH", "ClaimError", "claim_paths", "load_claim", "load_claims", "parse_yaml",
    "validate_claim_data",
]
