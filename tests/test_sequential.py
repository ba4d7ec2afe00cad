"""Seeds in stages (harness/statistics/sequential.py, harness/analysis/looks.py): the spending functions, the error
across looks by
simulation, and the whole design run through Snakemake, where the second stage is scheduled only for the claim
its first look left undecided."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import pytest
import yaml

from harness.analysis.design_rates import Design, Shape, design_rate
from harness.statistics.sequential import look_confidences, spent
from tests.conftest import REPO
from tests.projects import make_project, run_snakemake


def test_spending_functions_spend_alpha_by_the_last_look() -> None:
    for spending in ("obrien-fleming", "pocock"):
        assert spent(1.0, 0.025, spending) == pytest.approx(0.025)
        assert spent(0.5, 0.025, spending) < 0.025
    # O'Brien-Fleming spends almost nothing at a third of the information (Jennison & Turnbull, Table 7.6's shape).
    assert spent(1 / 3, 0.025, "obrien-fleming") < 0.001 < spent(1 / 3, 0.025, "pocock")
    confidences = look_confidences(0.95, [3, 6, 10], "pocock")
    assert sum((1 - c) / 2 for c in confidences) == pytest.approx(0.025)  # the looks share the bound's error
    assert look_confidences(0.95, [10], "pocock") == pytest.approx((0.95,))


@pytest.mark.parametrize("spending", ["obrien-fleming", "pocock"])
def test_the_error_across_looks_stays_within_the_nominal_rate(spending: str) -> None:
    # A one-sided 95% t bound read at 3 looks (4, 7 and 10 seeds) on normal scores: at most 2.5% across them
    # (the union bound), and more than the last look's share alone.
    rule = "mean_t.score.a.task.ci_low > 0"
    staged = design_rate(rule, Design(10, 1, 0.95, stages=(4, 7, 10), spending=spending),
                         shapes=[Shape("normal")])
    last_share = (1 - look_confidences(0.95, [4, 7, 10], spending)[-1]) / 2
    assert last_share < staged.rate <= 0.025 + 3 * math.sqrt(0.025 / staged.simulations), staged


def _staged_claim(tmp_path: Path, name: str, threshold: float) -> Path:
    """The tabular lemma's study as a one-part claim on `reachable_fraction`'s median, its reduced budget in two
    stages of 6 seeds (Pocock): each run takes a second or two."""
    data = yaml.safe_load((REPO / "claims" / "lsp-tabular-lemma.yaml").read_text(encoding="utf-8"))
    data = copy.deepcopy(data)
    statistic = "median_exact.reachable_fraction.mc-q-learning.tabular-random-mdp"
    data["id"] = name
    data["verdict"].update(supported_if=f"{statistic}.ci_low > {threshold}",
                           contradicted_if=f"{statistic}.ci_high < {threshold}", confidence=0.9)
    data["budgets"]["reduced"] = {"seeds": 12, "stages": [6, 12], "spending": "pocock",
                                  "tasks": ["tabular-random-mdp"],
                                  "overrides": {"mc-q-learning": {"mdps": 3, "trials": 50}}}
    data["budgets"]["paper"]["descriptive"] = True
    data["controls"] = {}
    data["amendments"] = []
    path = tmp_path / "claims" / f"{name}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def test_a_staged_design_runs_the_next_stage_only_where_the_first_look_is_undecided(tmp_path: Path) -> None:
    # Far below every seed's reachable fraction, the first look decides; at the seeds' median it cannot.
    files = [_staged_claim(tmp_path, "staged-clear", 0.05), _staged_claim(tmp_path, "staged-close", 0.7)]
    project = make_project(tmp_path / "project", files)
    done = run_snakemake(project, "--cores", "2", "--config", "budget=reduced", timeout=600)
    assert done.returncode == 0, done.stdout[-3000:]
    runs = project / "results" / "reduced" / "runs"
    seeds = {name: sorted(p.name for p in (runs / name / "mc-q-learning" / "tabular-random-mdp").iterdir())
             for name in ("staged-clear", "staged-close")}
    assert seeds["staged-clear"] == [f"seed{k}" for k in range(6)]  # stage 2 never scheduled
    assert len(seeds["staged-close"]) == 12
    claims = project / "results" / "reduced" / "claims"
    clear = json.loads((claims / "staged-clear" / "stats.json").read_text())
    close = json.loads((claims / "staged-close" / "stats.json").read_text())
    assert clear["verdict"]["outcome"] == "supported" and clear["sequential"]["stopped_at"] == 1
    assert clear["sequential"]["runs_made"] == 6 and clear["sequential"]["runs_every_stage"] == 12
    assert [look["outcome"] for look in close["sequential"]["looks"]][0] == "inconclusive"
    assert close["sequential"]["stopped_at"] == 2 and close["conditions"]["mc-q-learning"]["runs_per_task"] == 12
    assert json.loads((claims / "staged-clear" / "looks" / "look1.json").read_text())["decided"] is True
    assert not (claims / "staged-close" / "looks" / "look2.json").exists()  # the last stage needs no look file
