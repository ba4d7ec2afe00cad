"""Pre-registered verdict rules: a small grammar (never `eval`), the statistics a rule may name, the verdict.

Grammar::

    rule       := or_expr
    or_expr    := and_expr ("or" and_expr)*
    and_expr   := atom ("and" atom)*
    atom       := "(" or_expr ")" | operand COMPARATOR operand
    operand    := STATISTIC | NUMBER
    COMPARATOR := "<" | "<=" | ">" | ">="

e.g. ``probability_of_improvement.ci_low > 0.3 and iqm.sac.point >= 0.5``.
"""

from __future__ import annotations

import math
import operator
import re
from dataclasses import dataclass
from typing import Callable, Iterable, Mapping, Union

SMOKE_TEXT = "smoke budget — not evidence"
OUTCOMES = ("supported", "contradicted", "inconclusive", "smoke")
INTERVAL_FIELDS = ("point", "ci_low", "ci_high")
PER_CONDITION_AGGREGATES = ("iqm", "mean", "median", "optimality_gap")
PAIRWISE = ("probability_of_improvement", "iqm_difference")

_TOKEN = re.compile(
    r"\s*(?:(?P<number>-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"
    r"|(?P<comparator><=|>=|<|>)"
    r"|(?P<paren>[()])"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_.\-]*))"
)
COMPARATORS: dict[str, Callable[[float, float], bool]] = {
    "<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge,
}


class RuleError(ValueError):
    """A rule that does not parse or names a statistic the claim does not produce."""


@dataclass(frozen=True)
class Comparison:
    left: Union[str, float]
    comparator: str
    right: Union[str, float]


@dataclass(frozen=True)
class BoolOp:
    op: str  # "and" | "or"
    terms: tuple["Rule", ...]


Rule = Union[Comparison, BoolOp]


def _tokenize(text: str) -> list[tuple[str, str]]:
    tokens, position = [], 0
    text = text.rstrip()
    while position < len(text):
        match = _TOKEN.match(text, position)
        if match is None or match.end() == position:
            raise RuleError(f"unexpected character {text[position:].lstrip()[:1]!r} at position {position}")
        kind = match.lastgroup
        value = match.group(kind)
        if kind == "name" and value in ("and", "or"):
            kind = value
        tokens.append((kind, value))
        position = match.end()
    return tokens


class _Parser:
    def __init__(self, text: str):
        self.tokens = _tokenize(text)
        self.index = 0

    def peek(self) -> tuple[str, str] | None:
        return self.tokens[self.index] if self.index < len(self.tokens) else None

    def take(self, kind: str | None = None) -> tuple[str, str]:
        token = self.peek()
        if token is None:
            raise RuleError("rule ends too early" + (f": expected {kind}" if kind else ""))
        if kind is not None and token[0] != kind:
            raise RuleError(f"expected {kind}, found {token[1]!r}")
        self.index += 1
        return token

    def parse(self) -> Rule:
        if not self.tokens:
            raise RuleError("empty rule")
        rule = self.or_expr()
        if self.peek() is not None:
            raise RuleError(f"unexpected {self.peek()[1]!r} after a complete rule")
        return rule

    def or_expr(self) -> Rule:
        return self.joined("or", self.and_expr)

    def and_expr(self) -> Rule:
        return self.joined("and", self.atom)

    def joined(self, keyword: str, term: Callable[[], Rule]) -> Rule:
        """term (keyword term)*, flattened into one BoolOp."""
        terms = [term()]
        while self.peek() and self.peek()[0] == keyword:
            self.take(keyword)
            terms.append(term())
        return terms[0] if len(terms) == 1 else BoolOp(keyword, tuple(terms))

    def atom(self) -> Rule:
        token = self.peek()
        if token and token[0] == "paren" and token[1] == "(":
            self.take()
            inner = self.or_expr()
            closing = self.take("paren")
            if closing[1] != ")":
                raise RuleError("expected ')'")
            return inner
        left = self.operand()
        comparator = self.take("comparator")[1]
        right = self.operand()
        if isinstance(left, float) and isinstance(right, float):
            raise RuleError("a comparison must name at least one statistic")
        return Comparison(left, comparator, right)

    def operand(self) -> Union[str, float]:
        kind, value = self.take()
        if kind == "number":
            return float(value)
        if kind == "name":
            return value
        raise RuleError(f"expected a statistic or a number, found {value!r}")


def parse_rule(text: str) -> Rule:
    """Parse a rule; raises RuleError with a readable reason."""
    return _Parser(text).parse()


def rule_statistics(rule: Rule) -> set[str]:
    """Every statistic name a rule mentions."""
    if isinstance(rule, Comparison):
        return {side for side in (rule.left, rule.right) if isinstance(side, str)}
    return set().union(*(rule_statistics(term) for term in rule.terms))


def statistic_vocabulary(conditions: Iterable[str], primary: tuple[str, str] | None,
                         pairs: Iterable[tuple[str, str]] = (), normalized: bool = False,
                         scalars: Mapping[str, Iterable[str]] | None = None) -> set[str]:
    """The statistics stats.json provides for a claim, hence the names its rules may use.

    Per condition: `iqm|mean|median.<c>.<field>` (and `optimality_gap.<c>.<field>` on normalized scores).
    The primary pair (`verdict.compare`): `probability_of_improvement.<field>`, `iqm_difference.<field>`.
    Every pair, primary included: `probability_of_improvement.<x>.<y>.<field>`, `iqm_difference.<x>.<y>.<field>`.
    Per condition and task, the mean over seeds of every per-run scalar the task reports:
    `<scalar>.<c>.<task slug>.<field>` (`scalars` maps task slug -> its scalar names).
    """
    conditions = list(conditions)
    aggregates = PER_CONDITION_AGGREGATES if normalized else PER_CONDITION_AGGREGATES[:3]
    names = {f"{a}.{c}.{f}" for a in aggregates for c in conditions for f in INTERVAL_FIELDS}
    for task, task_scalars in (scalars or {}).items():
        names |= {f"{s}.{c}.{task}.{f}" for s in task_scalars for c in conditions for f in INTERVAL_FIELDS}
    all_pairs = list(pairs) + ([primary] if primary else [])
    names |= {f"{p}.{x}.{y}.{f}" for p in PAIRWISE for x, y in all_pairs for f in INTERVAL_FIELDS}
    if primary:
        names |= {f"{p}.{f}" for p in PAIRWISE for f in INTERVAL_FIELDS}
    return names


def interval_thresholds(rule: Rule) -> list[tuple[str, str, float]]:
    """(statistic, comparator, threshold) for every comparison of a CI bound with a number, as written
    `bound OP number` (a `number OP bound` is turned around)."""
    if isinstance(rule, BoolOp):
        return [item for term in rule.terms for item in interval_thresholds(term)]
    flipped = {"<": ">", "<=": ">=", ">": "<", ">=": "<="}
    left, comparator, right = rule.left, rule.comparator, rule.right
    if isinstance(left, float) and isinstance(right, str):
        left, comparator, right = right, flipped[comparator], left
    if isinstance(left, str) and isinstance(right, float) and left.endswith((".ci_low", ".ci_high")):
        return [(left, comparator, right)]
    return []


def check_rule(text: str, vocabulary: set[str]) -> Rule:
    rule = parse_rule(text)
    unknown = sorted(rule_statistics(rule) - vocabulary)
    if unknown:
        raise RuleError(f"unknown statistic {unknown[0]!r} (known: {', '.join(sorted(vocabulary))})")
    return rule


def evaluate_rule(rule: Rule, statistics: Mapping[str, float]) -> bool:
    """True where the rule holds; a comparison with a missing or NaN statistic is False (it cannot be shown)."""
    if isinstance(rule, BoolOp):
        results = (evaluate_rule(term, statistics) for term in rule.terms)
        return all(results) if rule.op == "and" else any(results)

    def value(side: Union[str, float]) -> float:
        if isinstance(side, float):
            return side
        found = statistics.get(side)
        return math.nan if found is None else float(found)

    left, right = value(rule.left), value(rule.right)
    if math.isnan(left) or math.isnan(right):
        return False
    return COMPARATORS[rule.comparator](left, right)


@dataclass(frozen=True)
class Verdict:
    outcome: str
    text: str
    supported_rule_held: bool
    contradicted_rule_held: bool
    rules_outcome: str
    """What the rules alone say (differs from `outcome` only at the smoke budget)."""

    def as_dict(self) -> dict[str, object]:
        return {
            "outcome": self.outcome,
            "text": self.text,
            "supported_rule_held": self.supported_rule_held,
            "contradicted_rule_held": self.contradicted_rule_held,
            "rules_outcome": self.rules_outcome,
        }


def decide(supported_if: str, contradicted_if: str, statistics: Mapping[str, float], budget: str,
           budget_note: str = "") -> Verdict:
    """Apply a claim's two pre-registered rules. At the smoke budget the answer is never evidence; below the
    paper's budget the text says how far below (`budget_note`)."""
    supported = evaluate_rule(parse_rule(supported_if), statistics)
    contradicted = evaluate_rule(parse_rule(contradicted_if), statistics)
    if supported and contradicted:
        outcome, text = "inconclusive", "both pre-registered rules held: the rules overlap, so no verdict"
    elif supported:
        outcome, text = "supported", f"supported: {supported_if}"
    elif contradicted:
        outcome, text = "contradicted", f"contradicted: {contradicted_if}"
    else:
        outcome, text = "inconclusive", "neither pre-registered rule held"
    if budget == "smoke":
        return Verdict("smoke", f"{SMOKE_TEXT} (rules would say: {outcome})", supported, contradicted, outcome)
    if budget_note:
        text = f"{text} — {budget_note}"
    return Verdict(outcome, text, supported, contradicted, outcome)
