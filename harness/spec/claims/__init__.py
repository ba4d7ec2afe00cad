"""Claim files: their pydantic schema (schema), cross-field checks (consistency), a hardened YAML reader
(yaml_loader), errors that name the file and the field (errors), and the loading that runs them in that order
(loading). Every public name is re-exported here."""

from harness.spec.claims.schema import (
    BUDGET_NAMES, SCHEMA_VERSION, Amendment, Budget, Budgets, Claim, Compare, Condition, Control, Experiment, Metric,
    Normalization, PaperResult, PaperValue, Part, PathName, Source, StrictModel, VerdictRules,
)
from harness.spec.claims.consistency import (
    MAX_NOMINAL_RATE, RULE_FIELDS, reads_data_run, rule_vocabulary, rules_at, parts_tested,
)
from harness.spec.claims.errors import ClaimError
from harness.spec.claims.loading import MAX_CLAIM_BYTES, claim_paths, load_claim, load_claims, validate_claim_data
from harness.spec.claims.yaml_loader import MAX_FLOW_DEPTH, parse_yaml

__all__ = [
    "BUDGET_NAMES", "SCHEMA_VERSION", "Amendment", "Budget", "Budgets", "Claim", "Compare", "Condition", "Control",
    "Experiment", "Metric", "Normalization", "PaperResult", "PaperValue", "Part", "PathName", "Source", "StrictModel", "VerdictRules",
    "MAX_NOMINAL_RATE", "RULE_FIELDS", "reads_data_run", "rule_vocabulary", "rules_at", "parts_tested",
    "MAX_CLAIM_BYTES", "MAX_FLOW_DEPTH", "ClaimError", "claim_paths", "load_claim", "load_claims", "parse_yaml",
    "validate_claim_data",
]
