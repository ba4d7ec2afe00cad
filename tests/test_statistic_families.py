"""One registry of statistic families (harness/spec/statistic_families.py) yields both the names a rule may read
and the values the aggregation computes: every name computed is in the vocabulary, and a name of the vocabulary
is missing only where its interval cannot exist at the design."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from harness.analysis.inputs_digest import aggregation_code
from harness.spec.claims import load_claim, load_claims, rule_vocabulary
from harness.spec.rules import INTERVAL_FIELDS, MEDIAN_EXACT, PAIRED_BY_SEED, PAIRED_SIGNED_RANK
from harness.spec.statistic_families import FAMILIES, statistic_vocabulary
from harness.run.synthetic import write_synthetic_runs
from tests.conftest import REPO, write_claim

MAY_BE_ABSENT = (MEDIAN_EXACT, PAIRED_SIGNED_RANK, *PAIRED_BY_SEED[1:])
"""Families a claim's runs may lack: the exact intervals do not exist below 6 seeds at 95%
(tests/test_distribution_free.py), a log ratio needs both arms positive and a relative difference a nonzero y."""


def _prefixes(names: set[str]) -> set[str]:
    return {name.rsplit(".", 1)[0] for name in names}


def test_every_family_computes_from_a_module_the_aggregation_digest_covers() -> None:
    covered = {path.relative_to(REPO).with_suffix("").as_posix().replace("/", ".") for path in aggregation_code()}
    assert len({f.name for f in FAMILIES}) == len(FAMILIES)
    for family in FAMILIES:
        assert callable(family.load_compute()), family.name
        assert family.compute.split(":")[0] in covered, family.name


@pytest.mark.parametrize("claim_id", sorted(load_claims(REPO / "claims")))
def test_a_published_aggregate_holds_only_names_of_the_vocabulary(claim_id: str) -> None:
    claim = load_claim(REPO / "claims" / f"{claim_id}.yaml")
    statistics = set(json.loads((REPO / "results/reduced/claims" / claim_id / "stats.json").read_text())["statistics"])
    vocabulary = rule_vocabulary(claim, "reduced")
    assert statistics <= vocabulary
    missing = {name for name in _prefixes(vocabulary - statistics)
               if not name.startswith(MAY_BE_ABSENT) and not _a_data_run_lacks_it(claim, name)}
    assert missing == set()


def _a_data_run_lacks_it(claim, prefix: str) -> bool:
    """A `<family>.<scalar>.<data condition>.<task>` some committed data run predates: its runs then lack it."""
    parts = prefix.split(".")
    data = claim.experiment.data_condition
    if data is None or len(parts) != 4 or parts[2] != data:
        return False
    runs = REPO / "results/reduced/runs" / claim.id / data
    summaries = [p for task in runs.iterdir() if task.name.lower() == parts[3] for p in task.glob("seed*/summary.json")]
    return any(parts[1] not in json.loads(s.read_text())["scalars"] for s in summaries)


def test_the_aggregation_computes_exactly_the_vocabulary_where_every_interval_exists(claim_data: dict,
                                                                                     tmp_path: Path) -> None:
    from harness.analysis.aggregate import compute_stats
    from harness.analysis.collect import collect_runs

    # Two arms with a per-run scalar (mean_return) and 6 seeds: every family, the exact ones included, exists.
    claim_data["budgets"]["reduced"]["seeds"] = 6
    claim = load_claim(write_claim(tmp_path / "claims", claim_data))
    write_synthetic_runs(claim, "reduced", tmp_path / "results", lambda c, s: (2.0 if c == "sac" else 1.0) + s)
    runs = collect_runs(claim, "reduced", tmp_path / "results")
    stats = compute_stats(claim, "reduced", runs, results=tmp_path / "results")
    vocabulary = rule_vocabulary(claim, "reduced")
    assert set(stats.statistics) == vocabulary
    families_seen = {name.split(".")[0] for name in _prefixes(vocabulary)}
    assert {"probability_of_improvement", "mean_t", MEDIAN_EXACT, PAIRED_SIGNED_RANK, "paired_difference",
            "area_probability_of_improvement", "task_probability_of_improvement", "iqm"} <= families_seen


def test_the_vocabulary_of_a_scope_is_each_familys_prefixes_with_each_field() -> None:
    names = statistic_vocabulary(["a", "b"], primary=("a", "b"), scalars={"t": {"a": ["r"], "b": ["r"]}},
                                 data_condition="d", data_scalars={"t": ["r"]})
    assert {f"{MEDIAN_EXACT}.r.d.t.{f}" for f in INTERVAL_FIELDS} <= names  # the data condition's median too
    assert {f"probability_of_improvement.{f}" for f in INTERVAL_FIELDS} <= names
    assert "paired_log_ratio.r.a.b.t.point" in names and "mean_t.r.b.t.ci_low" in names
    assert not any(".d." in name and not name.startswith(("mean_t.", "median_exact.")) for name in names)
