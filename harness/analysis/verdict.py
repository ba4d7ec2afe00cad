"""The verdict: a claim's controls, then its two pre-registered rules (harness/spec/rules.py), over the statistics
an aggregation computed."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Literal, Mapping, get_args

from pydantic import ConfigDict
from pydantic.dataclasses import dataclass as pydantic_dataclass

from harness.spec.rules import evaluate_rule, parse_rule, rule_statistics

SMOKE_TEXT = "smoke budget — not evidence"
NOT_JUDGED: Literal["not judged"] = "not judged"
VerdictOutcome = Literal["supported", "contradicted", "inconclusive", "not judged", "smoke"]
OUTCOMES: tuple[str, ...] = get_args(VerdictOutcome)


@dataclass(frozen=True)
class ControlResult:
    """One pre-registered control, evaluated: the statistics its rule names, with the values measured."""

    name: str
    kind: str
    rule: str
    passed: bool
    measured: dict[str, float]
    reason: str = ""
    """What a failure means, where the rule text alone would not say (a built-in design check)."""

    def as_dict(self) -> dict[str, object]:
        measured = {name: None if math.isnan(value) else value for name, value in sorted(self.measured.items())}
        return {"name": self.name, "kind": self.kind, "rule": self.rule, "passed": self.passed, "measured": measured}

    def failure_text(self) -> str:
        if self.reason:
            return self.reason
        values = ", ".join(f"{name} = {_short(value)}" for name, value in sorted(self.measured.items()))
        return f"{self.name} failed (measured {values or 'nothing'}; needed {self.rule})"


def _short(value: float) -> str:
    return "missing" if math.isnan(value) else f"{value:.3g}"


def evaluate_controls(controls: Mapping[str, tuple[str, str]], statistics: Mapping[str, float]) -> list[ControlResult]:
    """`controls` maps name -> (kind, rule); each rule is evaluated like a verdict rule (a missing statistic
    fails it: what cannot be shown has not been shown)."""
    results = []
    for name, (kind, text) in controls.items():
        rule = parse_rule(text)
        measured = {s: float(statistics.get(s, math.nan)) for s in sorted(rule_statistics(rule))}
        results.append(ControlResult(name, kind, " ".join(text.split()), evaluate_rule(rule, statistics), measured))
    return results


@pydantic_dataclass(frozen=True, config=ConfigDict(extra="forbid"))
class Verdict:
    """The verdict and what decided it (stats.json's `verdict`)."""

    outcome: VerdictOutcome
    text: str
    supported_rule_held: bool
    contradicted_rule_held: bool
    rules_outcome: VerdictOutcome
    """What the controls and rules say (differs from `outcome` only at the smoke budget)."""
    failed_controls: tuple[str, ...] = ()


def decide(supported_if: str, contradicted_if: str, statistics: Mapping[str, float], budget: str,
           budget_note: str = "", controls: Iterable[ControlResult] = (), untested: Iterable[str] = ()) -> Verdict:
    """Apply a claim's controls, then its two pre-registered rules. A failed control means the experiment cannot
    judge the claim: "not judged", with what was measured and what was needed, whatever the rules say. At the
    smoke budget the answer is never evidence; below the paper's budget the text says how far below. `untested`:
    the claim's parts this budget does not test, so its rules cover only the rest: "supported" there is the
    tested parts' alone, and the claim is inconclusive."""
    supported = evaluate_rule(parse_rule(supported_if), statistics)
    contradicted = evaluate_rule(parse_rule(contradicted_if), statistics)
    untested = list(untested)
    failed = [c for c in controls if not c.passed]
    outcome: VerdictOutcome
    if failed:
        outcome, text = NOT_JUDGED, f"{NOT_JUDGED}: " + "; ".join(c.failure_text() for c in failed)
    elif supported and contradicted:
        outcome, text = "inconclusive", "both pre-registered rules held: the rules overlap, so no verdict"
    elif supported and untested:
        outcome, text = "inconclusive", (f"inconclusive: every part tested is supported, but {', '.join(untested)} "
                                         f"{'is' if len(untested) == 1 else 'are'} not tested at this budget")
    elif supported:
        outcome, text = "supported", f"supported: {supported_if}"
    elif contradicted:
        outcome, text = "contradicted", f"contradicted: {contradicted_if}"
    else:
        outcome, text = "inconclusive", "neither pre-registered rule held"
    names = tuple(c.name for c in failed)
    if budget == "smoke":
        return Verdict("smoke", f"{SMOKE_TEXT} (rules would say: {outcome})", supported, contradicted, outcome, names)
    if budget_note:
        text = f"{text} — {budget_note}"
    return Verdict(outcome, text, supported, contradicted, outcome, names)
