"""A claim's rules at a budget as a design (harness/analysis/design_rates.py simulates its false-verdict rates),
the number of seeds that would let a rule decide, and the built-in gate a verdict must pass to be printed."""

from __future__ import annotations

from functools import lru_cache
from typing import Mapping

from harness.analysis.design_rates import Design, DesignRate, design_rate
from harness.analysis.verdict import ControlResult
from harness.spec.claims import Claim, rules_at
from harness.spec.rule_logic import reads_points_only
from harness.spec.rules import FALSE_VERDICT_AIM, parse_rule

RULE_NAMES = ("supported_if", "contradicted_if")
MOST_SEEDS_SEARCHED = 30


def claim_design(claim: Claim, budget: str) -> Design:
    """The design of the claim's rules at `budget`."""
    used = claim.budget(budget)
    return Design(seeds=used.seeds, tasks=len(claim.tasks_for(budget)), confidence=claim.verdict.confidence,
                  stages=tuple(used.stages) if used.stages else None, spending=used.spending)


def claim_design_rates(claim: Claim, budget: str) -> dict[str, DesignRate]:
    """{rule name: its design rate} for the claim's two verdict rules as `budget` reads them (for a claim in
    parts, the tested parts' rules joined: a contradicted_if of k parts fires wrongly about k times as often)."""
    design = claim_design(claim, budget)
    return {name: design_rate(text, design) for name, text in rules_at(claim, budget).items()}


def part_design_rates(claim: Claim, budget: str, part: str) -> dict[str, DesignRate]:
    """{rule name: its design rate} for one part's own rules at `budget`."""
    design = claim_design(claim, budget)
    return {name: design_rate(getattr(claim.verdict.parts[part], name), design) for name in RULE_NAMES}


SEARCH_SIMULATIONS = 2_000
"""Draws per comparison and shape while searching for a number of seeds; the one found is confirmed at the full
count (a candidate the confirmation rejects is passed over)."""


@lru_cache(maxsize=256)
def seeds_to_decide(text: str, design: Design, most: int = MOST_SEEDS_SEARCHED) -> tuple[int, DesignRate] | None:
    """The fewest seeds per arm above the design's at which the rule can fire and its design rate is within the
    aim (with that rate); None if no number up to `most` does, or the rule reads only point estimates (a point on
    its boundary fires wrongly about half the time at any number of seeds)."""
    if reads_points_only(parse_rule(text)):
        return None
    for seeds in range(design.seeds + 1, most + 1):
        candidate = Design(seeds, design.tasks, design.confidence)
        rough = design_rate(text, candidate, SEARCH_SIMULATIONS)
        if rough.can_fire and rough.rate <= FALSE_VERDICT_AIM + 2 * rough.mc_error:
            found = design_rate(text, candidate)
            if found.decides:
                return seeds, found
    return None


def shortfall(name: str, text: str, rate: DesignRate, design: Design) -> str:
    """Why the rule cannot decide at this design and what would, in one line."""
    found = seeds_to_decide(text, design)
    remedy = (f"{found[0]} seeds per arm would ({100 * found[1].rate:.1f}%)" if found else
              "a point estimate on its boundary fires wrongly about half the time at any number of seeds: read "
              "interval bounds" if reads_points_only(parse_rule(text)) else
              f"no number of seeds up to {MOST_SEEDS_SEARCHED} would: read a distribution-free family "
              "(median_exact, paired_signed_rank) or a higher verdict.confidence")
    if not rate.can_fire:
        return f"{name} cannot fire at {design.seeds} seeds per arm (no data set makes it hold): {remedy}"
    return (f"{name} fires wrongly {rate.text} at {design.seeds} seeds per arm, above the "
            f"{100 * FALSE_VERDICT_AIM:.0f}% aim: {remedy}")


DESIGN_RATE_CHECK = f"false-verdict-rate-within-{100 * FALSE_VERDICT_AIM:.0f}%"
DESIGN_RATE_RATIONALE = (
    f"built in: a verdict is printed only where the rule that gave it fires wrongly at most "
    f"{100 * FALSE_VERDICT_AIM:.0f}% of the time (within two Monte Carlo standard errors) at this claim's design — "
    "its "
    "seeds per arm, tasks, interval family and confidence — at the rule's least favourable truth, the worst of a "
    "family of score shapes (normal, log-normal, ceiling-tied, heavy-tailed, some seeds failing; skewed ones in "
    "both orientations), computed before anything ran (harness/analysis/design_rates.py). It never reads the runs, "
    "so a data set and its mirror image meet the same gate.")


def design_rate_check(held: Mapping[str, str], rates: Mapping[str, DesignRate | None], design: Design
                      ) -> ControlResult | None:
    """The built-in control on the verdict's own reliability: each rule that held (`held`: name -> text) must
    decide at this design. None where no rule held (no verdict to guard). A rule whose rate is unknown fails it."""
    if not held:
        return None
    measured, failures = {}, []
    for name, text in held.items():
        rate = rates.get(name)
        if rate is None:
            failures.append(f"{name} held, but its false-verdict rate at this design is unknown")
            continue
        measured[f"{name}.design_false_verdict_rate"] = rate.rate
        if not rate.decides:
            failures.append(f"{name} held, but " + shortfall(name, text, rate, design).split(" ", 1)[1])
    reason = f"{DESIGN_RATE_CHECK} failed: " + "; ".join(failures) if failures else ""
    return ControlResult(DESIGN_RATE_CHECK, "adequacy",
                         f"design false-verdict rate of the rule that held <= {FALSE_VERDICT_AIM:g}", not failures,
                         measured, reason)
