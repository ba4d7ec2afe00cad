"""The rule language of a claim file: a small grammar (never `eval`), the names of the statistic families it
reads, and what a rule says of given statistics. Which statistics exist is harness/spec/statistic_families.py's;
deciding a verdict from rules and controls is harness/analysis/verdict.py.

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

import difflib
import math
import operator
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, Mapping, Protocol, Union, overload


if TYPE_CHECKING:  # annotations only: rules are judged without numpy
    import numpy as np

FALSE_VERDICT_AIM = 0.05
"""The most often a rule may fire wrongly: `harness validate` holds its nominal rate to it, and a verdict whose rule
was simulated above it at the claim's design is not printed (harness/analysis/error_rates.py)."""
INTERVAL_FIELDS = ("point", "ci_low", "ci_high")
TASK_POI = "task_probability_of_improvement"
"""P(x > y) on one task, with the same score interval as the pooled `probability_of_improvement`: for a claim
the paper states task by task ("as good on four tasks, better on Humanoid")."""
AREA_POI = "area_probability_of_improvement"
"""P(x > y) on each run's mean return over all its evaluations (the area under its learning curve), pooled over
tasks with the score interval of `probability_of_improvement`: the learning-speed view beside the final one."""
AREA_SCALAR = "mean_return"
"""The per-run scalar `area_probability_of_improvement` ranks; a pair gets it where both arms report it on every
task."""
PAIRED_BY_SEED = ("paired_difference", "paired_log_ratio", "paired_relative_difference")
"""Per-seed x - y, log(x / y) and (x - y) / |y| of a per-run scalar, for arms that share each seed's environment
and data."""
T_MEAN = "mean_t"
"""A per-run scalar's mean over seeds with a Student-t interval (the plain `<scalar>.<c>.<task>` uses the bootstrap)."""
MEDIAN_EXACT = "median_exact"
"""A per-run scalar's median over seeds with the exact order-statistic interval
(harness/statistics/distribution_free.py):
calibrated whatever the shape of the per-seed values; absent where the seeds cannot reach the confidence."""
PAIRED_SIGNED_RANK = "paired_signed_rank"
"""The Hodges-Lehmann centre of the per-seed differences x - y with the exact Wilcoxon signed-rank interval."""
_TOKEN = re.compile(
    r"\s*(?:(?P<number>-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"
    r"|(?P<comparator><=|>=|<|>)"
    r"|(?P<paren>[()])"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_.\-]*))"
)
class Comparator(Protocol):
    """A rule's comparison: on numbers, and elementwise on arrays (harness/analysis/error_rates.py simulates with
    it)."""

    @overload
    def __call__(self, a: float, b: float, /) -> bool: ...
    @overload
    def __call__(self, a: np.ndarray, b: float | np.ndarray, /) -> np.ndarray: ...


COMPARATORS: dict[str, Comparator] = {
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
    tokens: list[tuple[str, str]] = []
    position = 0
    text = text.rstrip()
    while position < len(text):
        match = _TOKEN.match(text, position)
        if match is None or match.end() == position:
            raise RuleError(f"unexpected character {text[position:].lstrip()[:1]!r} at position {position}")
        kind = str(match.lastgroup)  # every alternative of _TOKEN is a named group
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
        left = self.peek()
        if left is not None:
            raise RuleError(f"unexpected {left[1]!r} after a complete rule")
        return rule

    def or_expr(self) -> Rule:
        return self.joined("or", self.and_expr)

    def and_expr(self) -> Rule:
        return self.joined("and", self.atom)

    def joined(self, keyword: str, term: Callable[[], Rule]) -> Rule:
        """term (keyword term)*, flattened into one BoolOp."""
        terms = [term()]
        while (token := self.peek()) is not None and token[0] == keyword:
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
            number = float(value)
            if not math.isfinite(number):
                raise RuleError(f"the number {value} is not finite")
            return number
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


def oriented(comparison: Comparison) -> tuple[str, str, float] | None:
    """(statistic, comparator, number) as `statistic OP number` (a `number OP statistic` is turned around);
    None for a comparison of two statistics."""
    flipped = {"<": ">", "<=": ">=", ">": "<", ">=": "<="}
    left, comparator, right = comparison.left, comparison.comparator, comparison.right
    if isinstance(left, float) and isinstance(right, str):
        left, comparator, right = right, flipped[comparator], left
    if isinstance(left, str) and isinstance(right, float):
        return left, comparator, right
    return None


def interval_thresholds(rule: Rule) -> list[tuple[str, str, float]]:
    """(statistic, comparator, threshold) for every comparison of a CI bound with a number, as written
    `bound OP number` (a `number OP bound` is turned around)."""
    if isinstance(rule, BoolOp):
        return [item for term in rule.terms for item in interval_thresholds(term)]
    found = oriented(rule)
    return [found] if found is not None and found[0].endswith((".ci_low", ".ci_high")) else []


def check_rule(text: str, vocabulary: set[str]) -> Rule:
    rule = parse_rule(text)
    unknown = sorted(rule_statistics(rule) - vocabulary)
    if unknown:
        close = difflib.get_close_matches(unknown[0], sorted(vocabulary), n=3, cutoff=0.6)
        hint = f"did you mean {', '.join(repr(c) for c in close)}?" if close else "claims/README.md lists the families"
        raise RuleError(f"unknown statistic {unknown[0]!r} ({hint})")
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
