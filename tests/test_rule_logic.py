"""Rules that can fail, can fire and cannot both hold: the exact order-constraint check against brute force, and
`harness validate` refusing each defect with one line naming the field."""

from __future__ import annotations

import copy
import itertools
import random
from pathlib import Path

import pytest

from harness.cli import main
from harness.spec.rule_logic import (
    Atom, can_fail, can_hold, can_hold_together, conjunctions, every_branch_tests, nominal_false_verdict_rate,
    satisfiable,
)
from harness.spec.rules import RuleError, parse_rule
from tests.conftest import TINY_CLAIM, write_claim


def _brute_force(atoms: tuple[Atom, ...], variables: list[str], constants: list[float]) -> bool:
    """Try every assignment from a grid with room for every variable in each gap between constants: order
    constraints over the reals are satisfiable iff some such assignment satisfies them."""
    points = sorted(constants)
    n = len(variables)
    grid = [points[0] - 1 - i for i in range(n)] + [points[-1] + 1 + i for i in range(n)]
    for a, b in zip(points, points[1:]):
        grid += [a + (b - a) * (i + 1) / (n + 1) for i in range(n)]
    grid += points
    for values in itertools.product(grid, repeat=n):
        env = dict(zip(variables, values))
        value = lambda t: t if isinstance(t, float) else env[t]  # noqa: E731
        if all((value(a.left) < value(a.right)) if a.strict else (value(a.left) <= value(a.right)) for a in atoms):
            return True
    return False


def test_satisfiability_agrees_with_brute_force_on_random_conjunctions() -> None:
    rng = random.Random(0)
    variables, constants = ["x", "y", "z"], [0.3, 0.5]
    seen = {True: 0, False: 0}
    for _ in range(400):
        atoms = []
        for _ in range(rng.randint(1, 5)):
            left, right = rng.sample(variables + constants, 2)
            if isinstance(left, float) and isinstance(right, float):
                continue
            atoms.append(Atom(left, right, rng.random() < 0.5))
        atoms_t = tuple(atoms)
        expected = _brute_force(atoms_t, variables, constants)
        assert satisfiable(atoms_t) == expected, atoms_t
        seen[expected] += 1
    assert seen[True] > 50 and seen[False] > 50  # both answers exercised


def test_interval_fields_are_ordered_in_the_joint_space() -> None:
    assert not can_hold(parse_rule("p.ci_low > 0.5 and p.ci_high < 0.4"))
    assert not can_hold(parse_rule("p.point > p.ci_high"))
    assert can_hold(parse_rule("p.ci_low > 0.5 and q.ci_high < 0.4"))  # different intervals


@pytest.mark.parametrize("supported,contradicted,together", [
    ("p.ci_low > 0.3", "p.ci_high < 0.5", True),  # the audit's sac-reference pair: [0.35, 0.45] satisfies both
    ("p.ci_low > 0.3", "p.ci_high < 0.5 and p.ci_low <= 0.3", False),
    ("a.ci_low >= b.point", "a.ci_high < b.ci_low", False),  # statistic against statistic
    ("(a.point > 1 or b.point > 1) and c.point > 0", "a.point < 0 and b.point < 0", False),
    ("(a.point > 1 or b.point > 1) and c.point > 0", "a.point < 0 or b.point < 0", True),
])
def test_rules_that_can_hold_together(supported: str, contradicted: str, together: bool) -> None:
    assert can_hold_together(parse_rule(supported), parse_rule(contradicted)) == together


def test_tautologies_and_unsatisfiable_rules() -> None:
    assert not can_fail(parse_rule("a.point > 0.5 or a.point <= 0.5"))
    assert not can_fail(parse_rule("a.ci_low <= a.ci_high"))
    assert can_fail(parse_rule("a.point > 0.5 or a.point < 0.4"))
    assert not can_hold(parse_rule("a.point > 0.5 and a.point < 0.4"))


def test_a_rule_too_big_to_check_is_refused() -> None:
    text = " and ".join(f"(a{i}.point > 1 or b{i}.point > 1 or c{i}.point > 1)" for i in range(12))  # 3**12 cases
    with pytest.raises(RuleError, match="too many cases"):
        list(conjunctions(parse_rule(text)))


def test_infinite_numbers_are_refused() -> None:
    with pytest.raises(RuleError, match="1e999 is not finite"):
        parse_rule("a.point > 1e999")


def _validate(tmp_path: Path, capsys, **verdict: str) -> tuple[int, str]:  # type: ignore[no-untyped-def]
    data = copy.deepcopy(TINY_CLAIM)
    data["verdict"].update(verdict)
    path = write_claim(tmp_path / "claims", data)
    code = main(["validate", str(path)])
    return code, capsys.readouterr().err.strip()


@pytest.mark.parametrize("verdict,message", [
    ({"supported_if": "probability_of_improvement.ci_low > 0.3",
      "contradicted_if": "probability_of_improvement.ci_high < 0.5"},
     "verdict.contradicted_if: can hold together with supported_if"),
    ({"supported_if": "iqm.sac.point > 0.5 or iqm.sac.point <= 0.5"}, "verdict.supported_if: can never fail"),
    ({"supported_if": "iqm.sac.ci_low > 0.6 and iqm.sac.ci_high < 0.5"}, "verdict.supported_if: can never hold"),
    ({"contradicted_if": "iqm.sac.point < 1e999"}, "verdict.contradicted_if: the number 1e999 is not finite"),
    ({"supported_if": "iqm.sac.ci_low > 0.5"},  # a percentile-bootstrap bound: ~77% coverage at 3 seeds
     "verdict.supported_if: reads 'iqm.sac.ci_low', a bound without calibrated coverage at few seeds"),
    ({"supported_if": "iqm_difference.ci_low > 0 and probability_of_improvement.ci_low > 0.5"},
     "verdict.supported_if: reads 'iqm_difference.ci_low'"),
    ({"supported_if": "probability_of_improvement.ci_low > 0.5",  # three bounds joined by `or`, at 95% each
      "contradicted_if": "probability_of_improvement.ci_high < 0.45 or probability_of_improvement.ci_high < 0.4 "
                         "or probability_of_improvement.ci_high < 0.35"},
     "verdict.contradicted_if: can fire wrongly 7.3% of the time at 95% intervals (each bound on its boundary errs "
     "2.5%; its parts join with `or`): set verdict.confidence to at least 0.9661 (aim: 5%)"),
    ({"supported_if": "probability_of_improvement.ci_low > 0.5",  # the second branch rejects nothing
      "contradicted_if": "probability_of_improvement.ci_high < 0.4 or probability_of_improvement.ci_low <= 0.2"},
     "verdict.contradicted_if: can hold on comparisons that reject nothing"),
    ({"supported_if": "probability_of_improvement.ci_low > 0.5 and iqm.sac.point > 0.1"},
     "verdict.supported_if: mixes point estimates with interval bounds"),
])
def test_validate_refuses_each_defect_in_one_line(tmp_path: Path, capsys, verdict, message) -> None:  # type: ignore[no-untyped-def]
    code, err = _validate(tmp_path, capsys, **verdict)
    assert code == 2 and message in err and len(err.splitlines()) == 1


def test_nominal_false_verdict_rate_takes_the_worst_way_to_be_wrong() -> None:
    rate = lambda text, confidence=0.95: nominal_false_verdict_rate(parse_rule(text), confidence)  # noqa: E731
    assert rate("a.ci_low > 0") == pytest.approx(0.025)
    assert rate("a.ci_low > 0 and b.ci_high < 1") == pytest.approx(0.025)  # the other part true: the worse one
    assert rate("a.ci_low > 0 or b.ci_high < 1") == pytest.approx(1 - 0.975 ** 2)  # both on their boundaries
    # (a or b) and (c or d): one `or` all on its boundary, the other true.
    assert rate("(a.ci_low > 0 or b.ci_low > 0) and (c.ci_low > 0 or d.ci_low > 0)") == pytest.approx(1 - 0.975 ** 2)
    # (a and b) or (c and d): each `and` one false part short.
    assert rate("(a.ci_low > 0 and b.ci_low > 0) or (c.ci_low > 0 and d.ci_low > 0)") == pytest.approx(1 - 0.975 ** 2)
    assert rate("a.ci_low > 0 or b.ci_low > 0 or c.ci_low > 0", 1 - 0.05 / 3) < 0.05  # Bonferroni
    # A point on its boundary is a coin flip; a comparison that rejects nothing adds nothing.
    assert rate("a.point > 0 or b.ci_low > 0") == pytest.approx(1 - 0.5 * 0.975)
    assert rate("a.point > 0 and b.point < 1") == pytest.approx(0.5)
    assert rate("a.ci_high < 0.5 and a.ci_low <= 0.3") == pytest.approx(0.025)
    assert rate("a.ci_high < b.ci_low or c.ci_low > 0") == pytest.approx(1 - 0.975 ** 2)
    # A comparison that rejects nothing restricts the branch it is joined to by `and`; as a branch of its own it
    # fires whatever the truth.
    assert rate("(a.ci_low > 0 and b.ci_low <= 0.3) or c.ci_high < 1") == pytest.approx(1 - 0.975 ** 2)
    assert rate("a.ci_low > 0.5 or b.ci_high > 0.2") == 1.0
    assert rate("a.ci_low < b.ci_high") == 1.0


@pytest.mark.parametrize("text, rejecting, expected", [
    ("x.ci_low > 0 and x.ci_low <= 1", [True, False], True),  # one testing part is enough for a conjunction
    ("x.ci_low > 0 or x.ci_low <= 1", [True, False], False),  # a disjunction needs every branch to test
    ("(x.ci_low > 0 or y.ci_low <= 1) and z.ci_low > 2", [False, False, True], True),
    ("(x.ci_low > 0 and y.ci_low <= 1) or z.ci_low <= 2", [True, False, False], False),
    ("(x.ci_low > 0 and y.ci_low <= 1) or z.ci_low > 2", [True, False, True], True),
])
def test_every_branch_tests_walks_leaves_in_order(text: str, rejecting: list[bool], expected: bool) -> None:
    assert every_branch_tests(parse_rule(text), rejecting) is expected
