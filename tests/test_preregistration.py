"""Amendments that cannot be forgotten (harness/analysis/preregistration.py): a rule, control or design changed since
the
committed aggregate with no new amendment entry is flagged, on the case that prompted it (ant-skill-diversity's
>= 10 m requirement, added to both rules after the first reduced run, at 8973871, with no amendment)."""

from __future__ import annotations

from pathlib import Path

from harness.spec.runs import STATS_FILE
from harness.spec.claims import load_claim
from harness.cli import main
from harness.analysis.preregistration import pre_registration, unamended_changes
from harness.spec.runs import claim_dir
from harness.analysis.stats_file import write_stats
from tests.stats_files import minimal_stats

REPO = Path(__file__).parent.parent
# The rules as first committed (f26bc7e), before the distance requirement was added.
FIRST_RULES = {
    "supported_if": "concentrated_fixed.lsp.antanydirection-v5.point >= 0.8",
    "contradicted_if": "mean_resultant_length_fixed.lsp.antanydirection-v5.point <= 0.3 "
                       "and moved_fraction_fixed.lsp.antanydirection-v5.point >= 0.5",
}


def _ant(rules: dict[str, str] | None = None, amendments: int | None = None, seeds: int | None = None):
    claim = load_claim(REPO / "claims" / "ant-skill-diversity.yaml")
    verdict = claim.verdict.model_copy(update=rules or {})
    budgets = claim.budgets
    if seeds is not None:
        budgets = budgets.model_copy(update={"reduced": budgets.reduced.model_copy(update={"seeds": seeds})})
    kept = claim.amendments if amendments is None else claim.amendments[:amendments]
    return claim.model_copy(update={"verdict": verdict, "amendments": kept, "budgets": budgets})


def test_the_ant_rule_change_without_an_amendment_is_flagged() -> None:
    recorded = pre_registration(_ant(FIRST_RULES, amendments=0), "reduced")  # the first reduced aggregate
    as_changed = _ant(amendments=0)  # the rules with the 10 m requirement, and still no amendment entry
    assert unamended_changes(as_changed, "reduced", recorded) == [
        "verdict.contradicted_if changed since the reduced aggregate (no new entry in amendments)",
        "verdict.supported_if changed since the reduced aggregate (no new entry in amendments)"]
    # With an entry added since (the claim file now has three), the change is on the record.
    assert unamended_changes(_ant(), "reduced", recorded) == []
    # Nothing changed: nothing flagged; whitespace alone is no change.
    folded = {name: "  " + text.replace(" and ", "\n and ") for name, text in FIRST_RULES.items()}
    assert unamended_changes(_ant(folded, amendments=0), "reduced", recorded) == []


def test_a_design_change_without_an_amendment_is_flagged() -> None:
    recorded = pre_registration(_ant(), "reduced")
    assert unamended_changes(_ant(seeds=10), "reduced", recorded) == [
        "design changed since the reduced aggregate (no new entry in amendments)"]
    assert unamended_changes(_ant(seeds=10), "paper", pre_registration(_ant(), "paper")) == []  # another budget


def test_validate_refuses_a_claim_changed_since_its_committed_aggregate(tmp_path: Path, capsys) -> None:
    claims = tmp_path / "claims"
    claims.mkdir()
    text = (REPO / "claims" / "ant-skill-diversity.yaml").read_text(encoding="utf-8")
    (claims / "ant-skill-diversity.yaml").write_text(text, encoding="utf-8")
    results = tmp_path / "results"
    folder = claim_dir(results, "reduced", "ant-skill-diversity")
    folder.mkdir(parents=True)
    recorded = pre_registration(_ant(FIRST_RULES), "reduced")  # as many amendments as the file has now
    write_stats(folder / STATS_FILE, minimal_stats(claim="ant-skill-diversity", pre_registration=recorded))
    assert main(["validate", str(claims / "ant-skill-diversity.yaml"), "--results", str(results)]) == 2
    errors = capsys.readouterr().err.splitlines()
    assert errors == [f"{claims / 'ant-skill-diversity.yaml'}: amendments: verdict.{name} changed since the reduced "
                      "aggregate (no new entry in amendments): add an entry saying what changed and what had been seen"
                      for name in ("contradicted_if", "supported_if")]
