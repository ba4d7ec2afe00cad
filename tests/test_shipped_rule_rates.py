"""Each shipped claim's verdict rules: how often they fire wrongly at their least favourable truth, by simulation
from known score distributions at 3, 5 and 10 seeds per arm (normal, skewed and ceiling-tied scores).

Every statistic a rule reads is drawn from a large pool standing for the distribution (for the paired families,
per-seed differences or log ratios of two exchangeable arms; for P(improvement), two arms on the claim's
reduced-budget tasks) and put on the rule's boundary by harness/error_rates.py, which then combines the parts
over every way the rule can be wrong. The stats.json rates do the same from a claim's own runs; here the truth
is known.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from harness.claims import load_claims
from harness.error_rates import Source, combined_rate, leaf_fires
from harness.rule_logic import leaves
from harness.verdict import CALIBRATED_FAMILIES, T_MEAN, parse_rule

CLAIMS = load_claims(Path(__file__).parent.parent / "claims")
SHAPES = ("normal", "lognormal", "tied")
SEEDS = (3, 5, 10)
POOL = 200
SIMULATIONS = 2000
ALLOWED = 0.06  # the aim, 5%, plus Monte Carlo error (sd 0.5% at 2000 draws)


def _scores(shape: str, rng: np.random.Generator, size) -> np.ndarray:
    """Positive scores: normal, log-normal (skewed right), or normal capped half an sd above its mean (about
    31% of seeds tied at the ceiling, skewed left)."""
    if shape == "normal":
        return rng.normal(10.0, 1.0, size)
    if shape == "lognormal":
        return rng.lognormal(0.0, 1.0, size)
    return np.minimum(rng.normal(10.0, 1.0, size), 10.5)


def _source(family: str, shape: str, seeds: int, tasks: int, confidence: float, rng: np.random.Generator) -> Source:
    if family == "probability_of_improvement":
        x, y = (_scores(shape, rng, (POOL, tasks)) for _ in range(2))
        return Source("poi", x, y, seeds=seeds, confidence=confidence)
    x, y = (_scores(shape, rng, POOL) for _ in range(2))
    per_seed = {"paired_difference": x - y, "paired_log_ratio": np.log(x / y)}.get(family, x)
    return Source("t", per_seed, seeds=seeds, confidence=confidence)


def _families(rule) -> set[str]:
    return {side.split(".")[0] for leaf in leaves(rule) for side in (leaf.left, leaf.right) if isinstance(side, str)}


def _rate(claim_id: str, rule_name: str, shape: str, seeds: int) -> float | None:
    claim = CLAIMS[claim_id]
    rule = parse_rule(getattr(claim.verdict, rule_name))
    rng = np.random.default_rng([seeds, SHAPES.index(shape), len(claim_id), len(rule_name)])
    tasks = len(claim.tasks_for("reduced"))
    sources = {}
    for leaf in leaves(rule):
        for side in (leaf.left, leaf.right):
            if isinstance(side, str) and side.rpartition(".")[0] not in sources:
                sources[side.rpartition(".")[0]] = _source(side.split(".")[0], shape, seeds, tasks,
                                                           claim.verdict.confidence, rng)
    fires = [leaf_fires(leaf, sources, seed=17 + i, simulations=SIMULATIONS) for i, leaf in enumerate(leaves(rule))]
    return combined_rate(rule, fires)


RULES = [(cid, name) for cid, claim in CLAIMS.items() for name in ("supported_if", "contradicted_if")
         if _families(parse_rule(getattr(claim.verdict, name))) <= set(CALIBRATED_FAMILIES)]


def test_every_noisy_claim_has_rules_on_calibrated_intervals_only() -> None:
    """The claims left out here judge exact computations or point estimates (their rules read no interval)."""
    left_out = sorted({cid for cid in CLAIMS} - {cid for cid, _ in RULES})
    assert left_out == ["ant-skill-diversity", "lsp-tabular-lemma"], left_out


@pytest.mark.parametrize("claim_id,rule_name", RULES)
def test_shipped_rule_fires_wrongly_at_most_five_percent_on_symmetric_scores(claim_id: str, rule_name: str) -> None:
    rates = {(shape, n): _rate(claim_id, rule_name, shape, n) for shape in SHAPES for n in SEEDS}
    print(claim_id, rule_name, {f"{s}{n}": r for (s, n), r in rates.items()})
    assert all(r is not None for r in rates.values()), rates
    assert max(rates[("normal", n)] for n in SEEDS) <= ALLOWED, rates
    one_sample = T_MEAN in _families(parse_rule(getattr(CLAIMS[claim_id].verdict, rule_name)))
    if not one_sample:  # paired differences, log ratios and ranks are symmetric or exact whatever the arms' shape
        assert max(rates.values()) <= ALLOWED, rates
