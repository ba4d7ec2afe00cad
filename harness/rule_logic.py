"""What a pair of verdict rules can and cannot do, decided exactly, before anything runs.

A rule compares statistics with numbers or with each other (harness/verdict.py). Over the statistics' joint
space, in which every interval satisfies ci_low <= point <= ci_high, we ask: can the rule hold (else it can never
fire)? can it fail (else it is a tautology)? can `supported_if` and `contradicted_if` hold together (else the
verdict would be ambiguous)?

Every atom is an order constraint between two terms (statistics or constants), so a conjunction of atoms is
satisfiable over the reals exactly when the graph of its constraints, with the constants chained in their own
order and the interval orderings added, has no cycle through a strict edge. A rule is put in disjunctive normal
form and each conjunction tested that way; no grid, no sampling.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from typing import Iterator, Union

from harness.verdict import INTERVAL_FIELDS, BoolOp, Comparison, Rule, RuleError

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


def satisfiable(atoms: tuple[Atom, ...]) -> bool:
    """Whether real values exist for the statistics that make every atom (and every interval ordering) true."""
    terms = {t for a in atoms for t in (a.left, a.right)}
    edges = list(atoms) + _interval_atoms(terms)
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
