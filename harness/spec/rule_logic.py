"""What a pair of verdict rules can and cannot do, decided exactly, before anything runs.

A rule compares statistics with numbers or with each other (harness/spec/rules.py). Over the statistics' joint
space, in which every interval satisfies ci_low <= point <= ci_high, we ask: can the rule hold (else it can never
fire)? can it fail (else it is a tautology)? can `supported_if` and `contradicted_if` hold together (else the
verdict would be ambiguous)?

Every atom is an order constraint between two terms (statistics or constants), so a conjunction of atoms is
satisfiable over the reals exactly when the graph of its constraints, with the constants chained in their own
order and the interval orderings added, has no cycle through a strict edge. Each statistic also lies in its declared range
(P(improvement) in [0, 1], a count at least 0: harness/spec/statistic_families.py::statistic_range), added as
constraints on it, so a
comparison true or false for every value of its range is seen too. A rule is put in disjunctive normal form and
each conjunction tested that way; no grid, no sampling.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass
from itertools import product
from typing import Any, Callable, Iterator, Sequence, Union

from harness.spec.statistic_families import statistic_range
from harness.spec.rules import INTERVAL_FIELDS, BoolOp, Comparison, Rule, RuleError

Term = Union[str, float]
MAX_CONJUNCTIONS = 20_000
_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<="}
_NEGATE = {"<": ">=", "<=": ">", ">": "<=", ">=": "<"}


@dataclass(frozen=True)
class Atom:
    """left < right (strict) or left <= right."""

    left: Term
    right: Term
    strict: bool


def _atom(comparison: Comparison) -> Atom:
    left, op, right = comparison.left, comparison.comparator, comparison.right
    if op in (">", ">="):
        left, right, op = right, left, _FLIP[op]
    return Atom(left, right, op == "<")


def negate(rule: Rule) -> Rule:
    """not rule, pushed down to the comparisons (De Morgan)."""
    if isinstance(rule, Comparison):
        return Comparison(rule.left, _NEGATE[rule.comparator], rule.right)
    return BoolOp("or" if rule.op == "and" else "and", tuple(negate(term) for term in rule.terms))


def conjunctions(rule: Rule) -> Iterator[tuple[Atom, ...]]:
    """The rule in disjunctive normal form, one conjunction of atoms at a time."""
    if isinstance(rule, Comparison):
        yield (_atom(rule),)
        return
    if rule.op == "or":
        for term in rule.terms:
            yield from conjunctions(term)
        return
    parts = [list(conjunctions(term)) for term in rule.terms]
    count = 1
    for part in parts:
        count *= len(part)
    if count > MAX_CONJUNCTIONS:
        raise RuleError(f"too many cases to check ({count} conjunctions; simplify the rule)")
    for combination in product(*parts):
        yield tuple(atom for conjunction in combination for atom in conjunction)


def _interval_atoms(terms: set[Term]) -> list[Atom]:
    """ci_low <= point <= ci_high for every interval a statistic of `terms` belongs to."""
    families = {t.rsplit(".", 1)[0] for t in terms if isinstance(t, str) and t.rsplit(".", 1)[-1] in INTERVAL_FIELDS}
    atoms = []
    for family in families:
        low, point, high = (f"{family}.{field}" for field in ("ci_low", "point", "ci_high"))
        atoms += [Atom(low, point, False), Atom(point, high, False)]
    return atoms


def _range_atoms(terms: set[Term]) -> list[Atom]:
    """low <= s <= high for every statistic of `terms` whose declared range has finite ends."""
    atoms = []
    for term in terms:
        if isinstance(term, str):
            value_range = statistic_range(term)
            if math.isfinite(value_range.low):
                atoms.append(Atom(value_range.low, term, False))
            if math.isfinite(value_range.high):
                atoms.append(Atom(term, value_range.high, False))
    return atoms


def satisfiable(atoms: tuple[Atom, ...]) -> bool:
    """Whether values exist for the statistics, each within its declared range
    (harness/spec/statistic_families.py::statistic_range),
    that make every atom (and every interval ordering) true."""
    terms = {t for a in atoms for t in (a.left, a.right)}
    edges = list(atoms) + _interval_atoms(terms)
    terms |= {t for a in edges for t in (a.left, a.right)}
    edges += _range_atoms(terms)
    terms |= {t for a in edges for t in (a.left, a.right)}
    constants = sorted({t for t in terms if isinstance(t, float)})
    edges += [Atom(a, b, True) for a, b in zip(constants, constants[1:])]
    nodes = sorted(terms, key=repr)
    index = {node: i for i, node in enumerate(nodes)}
    graph: list[list[int]] = [[] for _ in nodes]
    for edge in edges:
        graph[index[edge.left]].append(index[edge.right])
    component = _components(graph)
    return not any(edge.strict and component[index[edge.left]] == component[index[edge.right]] for edge in edges)


def _components(graph: list[list[int]]) -> list[int]:
    """Strongly connected components (Tarjan, iterative): component id per node."""
    n = len(graph)
    order, low, component = [-1] * n, [0] * n, [-1] * n
    stack: list[int] = []
    on_stack = [False] * n
    counter = found = 0
    for root in range(n):
        if order[root] != -1:
            continue
        work = [(root, 0)]
        while work:
            node, child = work.pop()
            if child == 0:
                order[node] = low[node] = counter
                counter += 1
                stack.append(node)
                on_stack[node] = True
            if child < len(graph[node]):
                work.append((node, child + 1))
                target = graph[node][child]
                if order[target] == -1:
                    work.append((target, 0))
                elif on_stack[target]:
                    low[node] = min(low[node], order[target])
                continue
            if low[node] == order[node]:
                while True:
                    member = stack.pop()
                    on_stack[member] = False
                    component[member] = found
                    if member == node:
                        break
                found += 1
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
    return component


def can_hold(rule: Rule) -> bool:
    return any(satisfiable(c) for c in conjunctions(rule))


def can_fail(rule: Rule) -> bool:
    return can_hold(negate(rule))


def can_hold_together(first: Rule, second: Rule) -> bool:
    return can_hold(BoolOp("and", (first, second)))


# -- how often a rule can fire wrongly --------------------------------------------------------------------------
# A rule rejects the truths under which it is false. Its false-verdict rate is the largest chance it holds under
# any of them: each comparison either true (it may then hold every time) or false, at worst on its boundary
# (where it holds as often as its interval errs), in every combination that leaves the rule false.

MAX_LEAVES = 16  # the worst case enumerates 2^leaves combinations of true and false comparisons


def leaves(rule: Rule) -> list[Comparison]:
    """The rule's comparisons, left to right: the numbering `evaluate` and `falsifying_truths` use."""
    return [rule] if isinstance(rule, Comparison) else [leaf for term in rule.terms for leaf in leaves(term)]


def evaluate(rule: Rule, outcomes: Sequence[Any], combine_and: Callable, combine_or: Callable) -> Any:
    """The rule with leaf i replaced by outcomes[i] and `and` / `or` by the given binary functions (booleans,
    arrays of draws, probabilities of independent events)."""
    position = iter(range(len(outcomes)))

    def walk(node: Rule) -> Any:
        if isinstance(node, Comparison):
            return outcomes[next(position)]
        parts = [walk(term) for term in node.terms]
        combine = combine_and if node.op == "and" else combine_or
        result = parts[0]
        for part in parts[1:]:
            result = combine(result, part)
        return result

    return walk(rule)


def rejects_a_hypothesis(comparison: Comparison) -> bool:
    """Whether the comparison holds of the truth, not only of the data: a lower bound above a number, an upper
    bound below it, a point on either side, two intervals apart, two points ordered. The rest (`ci_low <= b`,
    "not established"; overlapping intervals) reject nothing: joined by `and` to a test they can only stop it
    firing, but on their own they fire whatever the truth (see `every_branch_tests`)."""
    left, op, right = comparison.left, comparison.comparator[0], comparison.right
    if isinstance(left, float):
        left, op, right = right, _FLIP[op], left
    field = str(left).rpartition(".")[2]
    if isinstance(right, float):
        return field == "point" or (field, op) in (("ci_low", ">"), ("ci_high", "<"))
    return (field, op, str(right).rpartition(".")[2]) in (
        ("ci_high", "<", "ci_low"), ("ci_low", ">", "ci_high"), ("point", "<", "point"), ("point", ">", "point"))


def every_branch_tests(rule: Rule, rejecting: Sequence[bool]) -> bool:
    """Whether every way the rule can hold (each conjunction of its disjunctive normal form) includes a comparison
    that rejects a hypothesis (`rejecting[i]` for leaf i). Otherwise some branch fires on comparisons that
    reject nothing, whatever the truth, and no false-verdict rate bounds it."""
    # A conjunction tests if any of its parts does; a disjunction only if each of its branches does.
    return bool(evaluate(rule, [bool(r) for r in rejecting], combine_and=operator.or_, combine_or=operator.and_))


def falsifying_truths(rule: Rule, free: Sequence[int]) -> Iterator[list[bool]]:
    """Every truth value of the comparisons (those not in `free` held true) under which the rule is false."""
    count = len(leaves(rule))
    if len(free) > MAX_LEAVES:
        raise RuleError(f"{len(free)} comparisons are too many to check every way the rule can be wrong "
                        f"(at most {MAX_LEAVES})")
    for combination in range(2 ** len(free)):
        truth = [True] * count
        for k, leaf in enumerate(free):
            truth[leaf] = bool(combination >> k & 1)
        if not evaluate(rule, truth, lambda a, b: a and b, lambda a, b: a or b):
            yield truth


def reads_points_only(rule: Rule) -> bool:
    """Whether every statistic the rule reads is a point estimate (no interval bound)."""
    return all(str(side).endswith(".point") for leaf in leaves(rule) for side in (leaf.left, leaf.right)
               if isinstance(side, str))


def nominal_false_verdict_rate(rule: Rule, confidence: float) -> float:
    """The rule's worst-case false-verdict rate if each interval bound on its boundary errs at (1 - confidence) / 2
    and each point estimate half the time (a coin flip), independently: exact for normal scores and separate
    runs. Comparisons that reject nothing add nothing where every branch has a test; where one has not, the rule
    can fire whatever the truth: 1."""
    parts = leaves(rule)
    free = [i for i, leaf in enumerate(parts) if rejects_a_hypothesis(leaf)]
    if not every_branch_tests(rule, [i in free for i in range(len(parts))]):
        return 1.0
    errs = [0.5 if reads_points_only(leaf) else (1 - confidence) / 2 for leaf in parts]
    worst = 0.0
    for truth in falsifying_truths(rule, free):
        chances = [1.0 if truth[i] else errs[i] for i in range(len(parts))]
        worst = max(worst, evaluate(rule, chances, lambda a, b: a * b, lambda a, b: 1 - (1 - a) * (1 - b)))
    return worst
