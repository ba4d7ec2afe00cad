"""Aggregation over synthetic run directories (known numbers), refusals, and the rendered report."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from pypdf import PdfReader

from harness.aggregate import aggregate_claim
from harness.claims import load_claim
from harness.provenance import git_state, host_info, package_versions
from harness.report.render import render_report
from harness.results import (
    CurvePoint, Manifest, MetricValue, RunOutputError, Summary, curve_csv, dumps_json,
)
from harness.runspec import config_hash, expand_runs, resolved_config, run_dir
from tests.conftest import write_claim


def fake_runs(claim, budget: str, results: Path, final_return) -> None:
    """Write run directories whose metric is `final_return(condition, seed)`."""
    for spec in expand_runs(claim, budget):
        config = resolved_config(claim, spec)
        digest = config_hash(config)
        value = float(final_return(spec.condition, spec.seed))
        steps = config["steps"]
        every = claim.budget(budget).eval_every
        curve = [CurvePoint(s, value * s / steps, 1.0, 100.0) for s in range(every, steps + 1, every)]
        summary = Summary(claim=claim.id, condition=spec.condition, task=spec.task, seed=spec.seed, budget=budget,
                          config_hash=digest, steps=steps, evaluations=len(curve),
                          metric=MetricValue(name="final_return", last_evals=1, value=value),
                          final_return_mean=value, best_return_mean=value)
        manifest = Manifest(
            claim=claim.id, condition=spec.condition, algorithm="sac", task=spec.task, env_kwargs={}, seed=spec.seed,
            budget=budget, config_hash=digest, config=config, hyperparameters=config["hyperparameters"],
            **git_state(), versions=package_versions(), host=host_info(), threads=1, device="cpu",
            started_at="2026-01-01T00:00:00+00:00", finished_at="2026-01-01T00:01:00+00:00", wall_time_s=60.0,
            steps_per_second=10.0, resumed_from_step=None, command=["test"],
        )
        folder = run_dir(results, spec)
        folder.mkdir(parents=True)
        (folder / "curve.csv").write_text(curve_csv(curve))
        (folder / "summary.json").write_text(dumps_json(summary.model_dump(mode="json")))
        (folder / "manifest.json").write_text(dumps_json(manifest.model_dump(mode="json")))


@pytest.fixture
def claim(claims_dir: Path):
    return load_claim(claims_dir / "tiny.yaml")


def test_aggregation_computes_known_numbers_and_is_byte_identical(claim, tmp_path: Path) -> None:
    results = tmp_path / "results"
    # Reduced budget, 2 seeds: sac scores 900 and 1000, sb3 scores 100 and 200 -> sac always better.
    fake_runs(claim, "reduced", results, lambda c, s: (900 if c == "sac" else 100) + 100 * s)
    path = aggregate_claim(claim, "reduced", results)
    first = path.read_bytes()
    stats = json.loads(first)
    assert stats["scores"]["sac"]["InvertedPendulum-v5"] == [900.0, 1000.0]
    assert stats["aggregates"]["sac"]["mean"]["point"] == pytest.approx(950.0)
    assert stats["comparison"]["probability_of_improvement"]["point"] == pytest.approx(1.0)
    assert stats["verdict"]["outcome"] == "supported"  # P = 1 with a CI of [1, 1] passes the tiny claim's rule
    assert stats["bootstrap_reps"] == 2000
    assert stats["budget_fraction"]["seeds"] == pytest.approx(2 / 5)
    assert (path.parent / "figures" / "learning_curves.png").stat().st_size > 1000
    aggregate_claim(claim, "reduced", results)
    assert path.read_bytes() == first


def test_a_claim_can_come_out_contradicted(claim, tmp_path: Path) -> None:
    fake_runs(claim, "reduced", tmp_path, lambda c, s: (100 if c == "sac" else 900) + 100 * s)
    stats = json.loads(aggregate_claim(claim, "reduced", tmp_path).read_text())
    assert stats["verdict"]["outcome"] == "contradicted"


def test_smoke_aggregation_is_never_evidence(claim, tmp_path: Path) -> None:
    fake_runs(claim, "smoke", tmp_path, lambda c, s: 1000 if c == "sac" else 0)
    stats = json.loads(aggregate_claim(claim, "smoke", tmp_path).read_text())
    assert stats["verdict"]["outcome"] == "smoke"
    assert stats["verdict"]["text"].startswith("smoke budget — not evidence")
    assert stats["bootstrap_reps"] == 200


def test_missing_runs_are_listed(claim, tmp_path: Path) -> None:
    fake_runs(claim, "smoke", tmp_path, lambda c, s: 1.0)
    victim = run_dir(tmp_path, expand_runs(claim, "smoke")[1])
    for item in victim.iterdir():
        item.unlink()
    victim.rmdir()
    with pytest.raises(RunOutputError, match="1 run\\(s\\) missing") as caught:
        aggregate_claim(claim, "smoke", tmp_path)
    assert str(victim) in str(caught.value)
    assert not (tmp_path / "smoke" / "claims").exists()  # nothing half-written


def test_corrupt_run_output_names_the_file(claim, tmp_path: Path) -> None:
    fake_runs(claim, "smoke", tmp_path, lambda c, s: 1.0)
    summary = run_dir(tmp_path, expand_runs(claim, "smoke")[0]) / "summary.json"
    summary.write_text(summary.read_text()[:40])
    with pytest.raises(RunOutputError, match="not valid JSON") as caught:
        aggregate_claim(claim, "smoke", tmp_path)
    assert str(summary) in str(caught.value)


def test_runs_from_another_configuration_are_refused(tmp_path: Path, claim_data: dict) -> None:
    old = load_claim(write_claim(tmp_path / "claims", claim_data))
    fake_runs(old, "smoke", tmp_path / "results", lambda c, s: 1.0)
    claim_data["experiment"]["conditions"]["sac"]["hyperparameters"]["gamma"] = 0.9
    new = load_claim(write_claim(tmp_path / "claims", claim_data))
    with pytest.raises(RunOutputError, match="disagree with the claim's configuration") as caught:
        aggregate_claim(new, "smoke", tmp_path / "results")
    assert "seed0" in str(caught.value) and "seed1" in str(caught.value)


def test_report_has_a_row_per_claim_and_every_section_in_the_pdf(tmp_path: Path, claim_data: dict) -> None:
    folder = tmp_path / "claims"
    claims = []
    for claim_id in ("tiny", "second"):
        claims.append(load_claim(write_claim(folder, {**claim_data, "id": claim_id,
                                                      "title": f"Claim <b>{claim_id}</b> & co"})))
        fake_runs(claims[-1], "smoke", tmp_path / "results", lambda c, s: 10.0 * (s + 1))
        aggregate_claim(claims[-1], "smoke", tmp_path / "results")
    html_path, pdf_path = render_report(claims, "smoke", tmp_path / "results", tmp_path / "report")
    html = html_path.read_text()
    assert html.count('<tr class="claim-row">') == 2
    assert "Claim &lt;b&gt;tiny&lt;/b&gt; &amp; co" in html  # claim text is escaped, never markup
    assert (tmp_path / "report" / "figures" / "tiny" / "learning_curves.png").exists()
    text = "".join(page.extract_text() for page in PdfReader(pdf_path).pages)
    for claim_id in ("tiny", "second"):
        assert f"Claim <b>{claim_id}</b> & co" in text
    assert "smoke budget" in text
