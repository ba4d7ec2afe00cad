"""Each shipped claim's verdict rules at their reduced and paper designs: a budget not declared descriptive must
decide by both rules (design false-verdict rate within 5% by two Monte Carlo errors, and able to fire), as
`harness validate` requires; the rates themselves are harness/analysis/design_rates.py's (tests/test_design_rates.py
checks
that machinery against exact answers)."""

from __future__ import annotations

from pathlib import Path

import pytest

from harness.spec.claims import load_claims
from harness.analysis.claim_design import RULE_NAMES, claim_design_rates

CLAIMS = load_claims(Path(__file__).parent.parent / "claims")
CASES = [(cid, budget) for cid in CLAIMS for budget in ("reduced", "paper")]


@pytest.mark.parametrize("claim_id,budget", CASES)
def test_a_shipped_budget_decides_or_says_it_is_descriptive(claim_id: str, budget: str) -> None:
    claim = CLAIMS[claim_id]
    rates = claim_design_rates(claim, budget)
    print(claim_id, budget, {name: rates[name].text for name in RULE_NAMES})
    if not claim.budget(budget).descriptive:
        assert all(rates[name].decides for name in RULE_NAMES), rates
    else:  # a budget declared descriptive is one where some rule really cannot decide
        assert not all(rates[name].decides for name in RULE_NAMES), rates
