"""A claim's summary in words, from its stats.json alone: what we measured (each failed control's value against
its rule, then the rules' statistics, the deciding one first), the verdict in words, the budget used, and what
would settle a verdict the rules did not reach. The report's scoreboard and the generated doc blocks
(harness/report/doc_blocks.py) both print these, so a doc cannot say other than the report. No torch."""

from __future__ import annotations

from harness.analysis.claim_design import DESIGN_RATE_CHECK
from harness.report.numbers import interval, number, separating_decimals, significant_places
from harness.spec.rule_logic import leaves
from harness.statistics.intervals import Interval
from harness.analysis.stats_file import StatsFile
from harness.spec.rules import INTERVAL_FIELDS, evaluate_rule, oriented, parse_rule, rule_statistics

BUILT_IN_CHECKS = (DESIGN_RATE_CHECK,)
DESIGN_CHECK_PREFIX = "design-can-reach-"

Thresholds = dict[str, list[tuple[str, str, float]]]


def own_failed_controls(stats: StatsFile) -> list[str]:
    """The failed controls the claim declared (the experiment could not test it), not the built-in design checks."""
    return [name for name in stats.verdict.failed_controls
            if name not in BUILT_IN_CHECKS and not name.startswith(DESIGN_CHECK_PREFIX)]


def statistic_interval(stats: StatsFile, family: str) -> Interval | None:
    """`<family>.point|ci_low|ci_high` of the statistics as an Interval; None where any of them is absent (a
    statistic the runs did not give, e.g. a mean over fewer than two seeds)."""
    point, low, high = (stats.statistics.get(f"{family}.{field}") for field in INTERVAL_FIELDS)
    return None if point is None or low is None or high is None else Interval(point, low, high)


def _deciding_families(stats: StatsFile) -> list[str]:
    """The statistics of the comparisons that made the held rule hold (for a verdict by `or`, the branch that
    fired), so the summary leads with the number that decided, not the first in alphabetical order."""
    held = [text for text, flag in ((stats.rules.supported_if, stats.verdict.supported_rule_held),
                                    (stats.rules.contradicted_if, stats.verdict.contradicted_rule_held)) if flag]
    found = []
    for text in held:
        for leaf in leaves(parse_rule(text)):
            if evaluate_rule(leaf, stats.statistics):
                found += [str(side).rsplit(".", 1)[0] for side in (leaf.left, leaf.right) if isinstance(side, str)]
    return list(dict.fromkeys(found))


def measured_lines(stats: StatsFile) -> list[str]:
    """The 'what we measured' lines: what stopped a verdict first (each failed control's measured values against
    its rule), then every statistic the verdict rules name, with its CI, those that decided first."""
    return _failed_control_lines(stats) + _rule_lines(stats)


def _failed_control_lines(stats: StatsFile) -> list[str]:
    lines = []
    for control in stats.controls:
        if control.passed or control.name in BUILT_IN_CHECKS or control.name.startswith(DESIGN_CHECK_PREFIX):
            continue
        compared = thresholds_of([control.rule])
        for statistic, value in control.measured.items():
            family, field = statistic.rsplit(".", 1)
            against = [(op, threshold) for compared_field, op, threshold in compared.get(family, [])
                       if compared_field == field]
            shown = "missing" if value is None else number(value)
            if value is not None and against:
                decimals = significant_places(value)
                for _, threshold in against:
                    decimals = separating_decimals(value, threshold, decimals)
                shown = number(value, decimals)
            rule = ", ".join(f"{op} {threshold:g}" for op, threshold in against)
            lines.append(f"{pretty_name(statistic, stats)} = {shown} (control {control.name}: {rule})")
    return lines


def _rule_lines(stats: StatsFile) -> list[str]:
    names = rule_statistics(parse_rule(stats.rules.supported_if)) | rule_statistics(
        parse_rule(stats.rules.contradicted_if))
    deciding = _deciding_families(stats)
    families = deciding + sorted({name.rsplit(".", 1)[0] for name in names} - set(deciding))
    compared_by_family = rule_thresholds(stats)
    lines = []
    for family in families:
        value = statistic_interval(stats, family)
        if value is None:
            continue
        compared = compared_by_family.get(family, [])
        against = {field: threshold for field, _, threshold in compared}
        rule = ", ".join(f"{field} {comparator} {threshold:g}" for field, comparator, threshold in compared)
        shown = f"{pretty_name(family, stats)} = {interval(value, against)}"
        lines.append(shown + (f" (rule: {rule})" if rule else ""))
    return lines


def rule_thresholds(stats: StatsFile) -> Thresholds:
    """{statistic family: [(field, comparator, threshold), ...]} of every comparison of a field with a number in
    the verdict rules, in the order the rules give them, each once."""
    return thresholds_of([stats.rules.supported_if, stats.rules.contradicted_if])


def thresholds_of(rules: list[str]) -> Thresholds:
    found: Thresholds = {}
    for text in rules:
        for leaf in leaves(parse_rule(text)):
            oriented_leaf = oriented(leaf)
            if oriented_leaf is None:
                continue
            statistic, comparator, threshold = oriented_leaf
            family, field = statistic.rsplit(".", 1)
            entry = (field, comparator, threshold)
            if entry not in found.setdefault(family, []):
                found[family].append(entry)
    return found


def pretty_name(family: str, stats: StatsFile) -> str:
    """`probability_of_improvement` -> `P(x > y)` for the verdict's pair; other names as they are."""
    primary = stats.primary_comparison
    if family in ("probability_of_improvement", "iqm_difference") and primary:
        x, y = (stats.conditions[c].label for c in primary)
        return f"P({x} > {y})" if family == "probability_of_improvement" else f"IQM({x}) − IQM({y})"
    return family.replace(".", ".\u200b")  # a long id wraps after a dot, not inside a task or scalar name


def budget_summary(stats: StatsFile, used_seeds: int, paper_seeds: int) -> str:
    """'5–20% of the paper's steps, 5 of 10 seeds'; studies without env steps: 'the whole study, …'."""
    shares = stats.budget_fraction.steps.values()
    if not shares:
        steps = "the whole study"
    else:
        low, high = (f"{100 * share:.3g}" for share in (min(shares), max(shares)))
        steps = f"{low}% of the paper's steps" if low == high else f"{low}–{high}% of the paper's steps"
    return f"{steps}, {used_seeds} of {paper_seeds} seeds"


def found_text(stats: StatsFile) -> str:
    """The verdict in words: a held rule is named, not repeated (the rule table below gives it in full)."""
    outcome, text = stats.verdict.outcome, stats.verdict.text
    rules = {"supported": ("supported_if", stats.rules.supported_if),
             "contradicted": ("contradicted_if", stats.rules.contradicted_if)}
    if outcome not in rules:
        return text
    rule, rule_text = rules[outcome]
    if not text.startswith(f"{outcome}: {rule_text}"):
        return text
    return f"{outcome}: the pre-registered rule {rule} held" + text[len(f"{outcome}: {rule_text}"):]


def verdict_reason(stats: StatsFile) -> str:
    """A verdict's short reason, for one table cell: the failed control(s), or each part's outcome."""
    own = own_failed_controls(stats)
    if own:
        return f" (control{'s' if len(own) > 1 else ''} {', '.join(own)} failed)"
    if stats.verdict.failed_controls:
        return " (the design cannot decide at this budget)"
    if stats.parts:
        return " (" + "; ".join(f"{p.name}: {p.outcome}" for p in stats.parts) + ")"
    return ""


def settled_by(stats: StatsFile) -> str | None:
    """For a verdict the rules did not reach: what must change first, and what the paper budget would cost."""
    reason = _first_to_settle(stats)
    cost = _settling_cost(stats)
    if reason is None:
        return cost
    return reason + (f". {cost}" if cost else "")


def _settling_cost(stats: StatsFile) -> str | None:
    settling = stats.settling_budget
    if settling is None or stats.verdict.outcome not in ("inconclusive", "not judged"):
        return None
    cost = (f"about {settling.cpu_hours:g} CPU-hours at the cost per step measured in the committed runs"
            if settling.cpu_hours is not None else "no committed run to measure their cost")
    design = ("whose design can decide" if settling.decides else
              "whose design cannot decide either (harness validate says what would)")
    local, cluster, gpu = settling.commands
    return (f"The {settling.budget} budget, {design}: {settling.runs} runs, {cost}; run it with {local} (on SLURM: "
            f"{cluster}; on a GPU machine: {gpu})")


def _first_to_settle(stats: StatsFile) -> str | None:
    """A failed control, an untested part, or the fewest seeds a rule's projection needs, where one does."""
    if stats.verdict.outcome not in ("inconclusive", "not judged") or stats.power is None:
        return None
    own_controls = own_failed_controls(stats)
    if own_controls:  # seeds do not mend an experiment that cannot test the claim
        return (f"first the failed control{'s' if len(own_controls) > 1 else ''} {', '.join(own_controls)}: no "
                "number of seeds settles a verdict while a control fails (see the controls for what was needed)")
    untested = [part.name for part in stats.parts if part.outcome == "not tested"]
    if untested:  # no number of seeds on the tasks run tests a part on tasks not run
        return (f"the part{'s' if len(untested) > 1 else ''} not tested at this budget ({', '.join(untested)}): "
                f"a budget that runs {'their' if len(untested) > 1 else 'its'} tasks (the paper budget runs every "
                "task)")
    needed = [p.seeds_needed for p in stats.power.projections
              if p.seeds_needed is not None and p.seeds_needed > stats.power.seeds_now]
    if not needed:
        return None
    return (f"about {min(needed)} seeds per condition and task (now {stats.power.seeds_now}), if the "
            "observed effect and spread held")
