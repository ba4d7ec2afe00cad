"""A claim's summary in words, from its stats.json alone: what we measured (each failed control's value against
its rule, then the rules' statistics, the deciding one first), the verdict in words, the budget used, and what
would settle a verdict the rules did not reach. The report's scoreboard and the generated doc blocks
(harness/report/doc_blocks.py) both print these, so a doc cannot say other than the report. No torch."""

from __future__ import annotations

from harness.analysis.claim_design import DESIGN_RATE_CHECK
from harness.analysis.design_plan import scaled
from harness.analysis.power import NOT_COMPUTED, Projection
from harness.report.numbers import interval, number, separating_decimals, significant_places
from harness.spec.rule_logic import leaves
from harness.statistics.intervals import Interval
from harness.analysis.stats_file import SettlingBudget, StatsFile
from harness.spec.rules import (INTERVAL_FIELDS, BoolOp, Rule, evaluate_rule, oriented, parse_rule,
                                rule_statistics)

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
    if not lines and families and stats.power is not None:  # say why nothing shows, not only that
        seeds = stats.power.seeds_now
        lines = [f"{pretty_name(family, stats)}: no interval at {seeds} seeds (the rule's "
                 f"{100 * stats.verdict_confidence:.4g}% interval needs more)" for family in families]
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
    design = ("whose rules can decide at its design" if settling.decides else
              "whose rules cannot decide at its design either (harness validate says what would)")
    if settling.decides and own_failed_controls(stats):  # its design decides only an experiment that can test
        design += " if its controls pass there"
    local, cluster, gpu = settling.commands
    return (f"The {settling.budget} budget, {design}: {settling.runs} runs, {_priced(settling)}; run it with "
            f"{local} (on SLURM: {cluster}; on a GPU machine: {gpu})")


def _priced(settling: SettlingBudget) -> str:
    """What the runs cost where the committed runs measured it, and what nothing measured."""
    if not settling.priced_runs or settling.cpu_hours is None:
        return "none priced (no committed run of their conditions and tasks measured a cost)"
    hours = f"{settling.cpu_hours:g} CPU-hours"
    if len(settling.cpu_hours_by_task) > 1:
        hours += " (" + ", ".join(f"{task} {h:g}" for task, h in settling.cpu_hours_by_task.items()) + ")"
    measured = f"at the cost the committed runs of each condition and task measured{scaled(settling.scaled_by)}"
    if settling.priced_runs == settling.runs:
        text = f"about {hours} {measured}"
    else:
        text = (f"the {settling.priced_runs} whose condition and task ran here about {hours} {measured}; the other "
                f"{settling.runs - settling.priced_runs} not priced, no committed run having measured "
                f"{'; '.join(settling.unpriced)}")
    if settling.other_settings:
        text += (f"; indicative only, measured with other settings ({'; '.join(settling.other_settings)}) than "
                 f"the {settling.budget} budget's")
    return text


def _untested_parts(stats: StatsFile) -> list[str]:
    return [part.name for part in stats.parts if part.outcome == "not tested"]


def seeds_table_lead(stats: StatsFile) -> str:
    """The lead of the report's table of seeds per interval bound: what the table can say, and what it cannot."""
    table = ("the seeds at which each interval bound the rules read would meet its threshold if the observed "
             "effect and spread held")
    own = own_failed_controls(stats)
    if own:
        return (f"No number of seeds settles a verdict while a control fails ({', '.join(own)}); for reference "
                f"only, {table}")
    untested = _untested_parts(stats)
    if untested:
        return (f"The parts not tested ({', '.join(untested)}) need a budget that runs their tasks, not more seeds; "
                f"on the tasks run, {table}")
    power = stats.power
    lead = f"The rules gave no verdict; {table} ({power.seeds_now if power else '?'} seeds per condition and task now)"
    if power and power.design_seeds:
        lead += ". A rule decides only where its design does too: " + "; ".join(
            f"{name} from {seeds} seeds" if seeds is not None else f"{name} at no number of seeds searched"
            for name, seeds in power.design_seeds.items())
    return lead


def _first_to_settle(stats: StatsFile) -> str | None:
    """A failed control, an untested part, or the fewest seeds a rule's projection needs, where one does."""
    if stats.verdict.outcome not in ("inconclusive", "not judged") or stats.power is None:
        return None
    own_controls = own_failed_controls(stats)
    if own_controls:  # seeds do not mend an experiment that cannot test the claim
        return (f"first the failed control{'s' if len(own_controls) > 1 else ''} {', '.join(own_controls)}: no "
                "number of seeds settles a verdict while a control fails (see the controls for what was needed)")
    untested = _untested_parts(stats)
    if untested:  # no number of seeds on the tasks run tests a part on tasks not run
        return (f"the part{'s' if len(untested) > 1 else ''} not tested at this budget ({', '.join(untested)}): "
                f"a budget that runs {'their' if len(untested) > 1 else 'its'} tasks (the paper budget runs every "
                "task)")
    power = stats.power
    per_rule = {name: _seeds_to_settle(stats, name) for name in ("supported_if", "contradicted_if")}
    reachable = [seeds for seeds in per_rule.values() if isinstance(seeds, int)]
    if reachable:
        if min(reachable) <= power.seeds_now:
            return None
        return (f"about {min(reachable)} seeds per condition and task (now {power.seeds_now}), if the observed "
                "effect and spread held and the rule's design decides there")
    if power.design_seeds and all(power.design_seeds.get(name) is None for name in per_rule):
        return ("no number of seeds at this design: neither rule's false-verdict rate comes within the aim at any "
                "number of seeds searched (harness validate says what would)")
    return _seeds_the_design_needs(stats, [name for name, seeds in per_rule.items() if seeds is UNKNOWN])


class _Unknown:
    """No projection follows the comparison: its interval does not exist at these seeds, or it compares two
    statistics (both intervals narrow with seeds)."""


UNKNOWN = _Unknown()
Seeds = int | None | _Unknown
"""A number of seeds, None where no number would, or UNKNOWN."""


def _seeds_the_design_needs(stats: StatsFile, rules: list[str]) -> str | None:
    """Where nothing projects the rules: the fewest seeds at which one's design decides, and what the budget's
    runs cost there; None where the design decides already (nothing to add to the seeds run)."""
    power = stats.power
    assert power is not None
    costs = [power.design_seeds_cost[name] for name in rules if name in power.design_seeds_cost]
    if not costs:
        return None
    cost = min(costs, key=lambda c: c.seeds)
    priced = (f"{cost.runs} runs in all, about {cost.cpu_hours:g} CPU-hours at the cost the committed runs "
              f"measured{scaled(cost.scaled_by)}" if cost.cpu_hours is not None else
              f"{cost.runs} runs in all, not priced")
    if cost.unpriced and cost.cpu_hours is not None:
        priced += f" (not priced: {'; '.join(cost.unpriced)})"
    return (f"at least {cost.seeds} seeds per condition and task (now {power.seeds_now}), the fewest at which the "
            "rule's design decides; nothing in these runs projects whether the effect would show there (an "
            f"interval that does not exist at {power.seeds_now} seeds, or two statistics compared) ({priced})")


def _seeds_to_settle(stats: StatsFile, rule_name: str) -> Seeds:
    """The seeds at which the rule would hold if the observed effect and spread held, read through its `and`s
    (every comparison must hold: the most any needs) and `or`s (the fewest), and no fewer than its design needs
    to decide; None where no number would, UNKNOWN where no projection follows it."""
    power = stats.power
    assert power is not None
    design = power.design_seeds.get(rule_name, power.seeds_now)  # none recorded (smoke): the seeds run
    if design is None:
        return None
    projected = {(p.statistic, p.comparator, p.threshold): p for p in power.projections if p.rule == rule_name}
    needed = _projected_seeds(parse_rule(getattr(stats.rules, rule_name)), projected, stats)
    return max(needed, design) if isinstance(needed, int) else needed


def _projected_seeds(rule: Rule, projected: dict[tuple[str, str, float], Projection], stats: StatsFile) -> Seeds:
    if isinstance(rule, BoolOp):
        terms = [_projected_seeds(term, projected, stats) for term in rule.terms]
        known = [t for t in terms if isinstance(t, int)]
        if rule.op == "and":
            return None if None in terms else UNKNOWN if UNKNOWN in terms else max(known)
        return min(known) if known else UNKNOWN if UNKNOWN in terms else None
    key = oriented(rule)
    if key is not None and key in projected:
        projection = projected[key]
        if projection.seeds_needed is None and projection.reason == NOT_COMPUTED:
            return UNKNOWN
        return projection.seeds_needed
    assert stats.power is not None
    if evaluate_rule(rule, stats.statistics):
        return stats.power.seeds_now
    # A point on the wrong side stays there as the projections assume; two statistics compared narrow together.
    return UNKNOWN if key is None else None
