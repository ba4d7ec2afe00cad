"""Aggregation over synthetic run directories (known numbers), refusals, and the rendered report."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import matplotlib.pyplot as plt
import pytest
from pypdf import PdfReader

from harness.analysis.aggregate import aggregate_claim
from harness.analysis.claim_design import DESIGN_RATE_CHECK
from harness.spec.claims import load_claim
from harness.report.figures.common import PAPER_CAPTION, paper_lines
from harness.report.render import render_report
from harness.spec.run_files import CHECKSUM_FILE, RunOutputError, write_checksums
from harness.run.runner import RunError, _finished_data_run
from harness.spec.runs import config_hash, expand_runs, resolved_config, run_dir
from tests.conftest import aggregate_and_draw, write_claim
from harness.analysis.stats_file import read_stats
from harness.run.synthetic import write_synthetic_runs as fake_runs


@pytest.fixture
def claim(claims_dir: Path):
    return load_claim(claims_dir / "tiny.yaml")


@pytest.fixture
def claim5(tmp_path: Path, claim_data: dict):
    """The tiny claim with 5 reduced seeds: the fewest at which supported_if (P(improvement) on one task, ci_low >
    0.3) decides, its design false-verdict rate within 5% (at 4, where the interval can first reach 95%, it is 5.3%)."""
    claim_data["budgets"]["reduced"]["seeds"] = 5
    return load_claim(write_claim(tmp_path / "claims5", claim_data))


def test_aggregation_computes_known_numbers_and_is_byte_identical(claim, tmp_path: Path) -> None:
    results = tmp_path / "results"
    # Reduced budget, 2 seeds: sac scores 900 and 1000, sb3 scores 100 and 200 -> sac always better.
    fake_runs(claim, "reduced", results, lambda c, s: (900 if c == "sac" else 100) + 100 * s)
    path = aggregate_and_draw(claim, "reduced", results)
    first = path.read_bytes()
    stats = json.loads(first)
    assert stats["scores"]["sac"]["InvertedPendulum-v5"] == [900.0, 1000.0]
    assert stats["aggregates"]["sac"]["mean"]["point"] == pytest.approx(950.0)
    assert stats["comparisons"][0]["probability_of_improvement"]["point"] == pytest.approx(1.0)
    # P = 1, but 2 vs 2 on one task cannot reach 95% (the most extreme ranking has probability 1/6).
    assert stats["verdict"]["outcome"] == "not judged"
    assert ("2 seeds per condition on 1 task(s) cannot reach 95% on probability_of_improvement (the exact test's "
            "smallest p is 0.167 > 0.025); 4 would") in stats["verdict"]["text"]
    # supported_if (ci_low > 0.3) held, but at 2 seeds its design rate is above 5%: that check fails too.
    assert [(c["name"], c["passed"]) for c in stats["controls"]] == [
        ("design-can-reach-95%-sac-vs-sb3", False), (DESIGN_RATE_CHECK, False)]
    assert stats["controls"][1]["measured"]["supported_if.design_false_verdict_rate"] > 0.05
    assert stats["design_rates"]["supported_if"]["decides"] is False
    assert stats["bootstrap_reps"] == 300  # the budget's override (the smoke test below checks a default)
    assert stats["budget_fraction"]["seeds"] == pytest.approx(2 / 5)
    assert (path.parent / "figures" / "learning_curves.png").stat().st_size > 1000
    aggregate_claim(claim, "reduced", results, force=True)  # computed again, not kept
    assert path.read_bytes() == first


def test_a_claim_can_come_out_supported_and_contradicted(claim5, tmp_path: Path, claim_data: dict) -> None:
    fake_runs(claim5, "reduced", tmp_path / "a", lambda c, s: (900 if c == "sac" else 100) + 100 * s)
    stats = json.loads(aggregate_claim(claim5, "reduced", tmp_path / "a").read_text())
    assert stats["verdict"]["outcome"] == "supported" and stats["controls"][0]["passed"]
    assert stats["statistics"]["probability_of_improvement.ci_low"] > 0.5  # a score interval, never [1, 1]
    assert stats["statistics"]["probability_of_improvement.ci_high"] == 1.0
    assert stats["power"] is None  # a decided verdict needs no power analysis
    fake_runs(claim5, "reduced", tmp_path / "b", lambda c, s: (100 if c == "sac" else 900) + 100 * s)
    stats = json.loads(aggregate_claim(claim5, "reduced", tmp_path / "b").read_text())
    # P = 0, yet 5 vs 5 cannot show P < 0.3 at 95% (the interval reaches 0.42): honest, so inconclusive.
    assert stats["verdict"]["outcome"] == "inconclusive"
    assert 0.3 < stats["statistics"]["probability_of_improvement.ci_high"] < 0.5
    claim_data["budgets"]["reduced"]["seeds"] = 10
    claim10 = load_claim(write_claim(tmp_path / "claims10", claim_data))
    fake_runs(claim10, "reduced", tmp_path / "c", lambda c, s: (100 if c == "sac" else 2000) + 100 * s)
    stats = json.loads(aggregate_claim(claim10, "reduced", tmp_path / "c").read_text())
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


def test_a_file_changed_after_its_run_fails_its_checksum(claim, tmp_path: Path) -> None:
    fake_runs(claim, "smoke", tmp_path, lambda c, s: 1.0)
    summary = run_dir(tmp_path, expand_runs(claim, "smoke")[0]) / "summary.json"
    summary.write_text(summary.read_text()[:40])
    with pytest.raises(RunOutputError, match="checksum mismatch") as caught:
        aggregate_claim(claim, "smoke", tmp_path)
    assert str(summary) in str(caught.value)
    assert not (tmp_path / "smoke" / "claims").exists()  # nothing half-written


def test_published_runs_verify_without_their_unpublished_pt_files(claim, tmp_path: Path) -> None:
    # Published results leave checkpoints, replays and snapshots (*.pt) out; a run sealed with one still
    # verifies without it, but not with it changed, nor without a file that is published.
    fake_runs(claim, "smoke", tmp_path, lambda c, s: 1.0)
    victim = run_dir(tmp_path, expand_runs(claim, "smoke")[0])
    (victim / "replay.pt").write_bytes(b"replay")
    write_checksums(victim)
    (victim / "replay.pt").unlink()
    aggregate_claim(claim, "smoke", tmp_path)
    (victim / "replay.pt").write_bytes(b"changed")
    with pytest.raises(RunOutputError, match="replay.pt: checksum mismatch"):
        aggregate_claim(claim, "smoke", tmp_path)
    (victim / "replay.pt").unlink()
    (victim / "curve.csv").unlink()
    with pytest.raises(RunOutputError, match="curve.csv.. are not as SHA256SUMS lists them"):
        aggregate_claim(claim, "smoke", tmp_path)


def test_a_run_building_on_a_published_data_run_asks_for_its_missing_pt_files(claim, tmp_path: Path) -> None:
    # Enough to aggregate is not enough to build on: a model fit or an LSP arm reads the data run's .pt files.
    fake_runs(claim, "smoke", tmp_path, lambda c, s: 1.0)
    data = run_dir(tmp_path, expand_runs(claim, "smoke")[0])
    (data / "final_state.pt").write_bytes(b"state")
    write_checksums(data)
    digest = json.loads((data / "summary.json").read_text())["config_hash"]
    assert _finished_data_run(data, digest).path == data
    (data / "final_state.pt").unlink()
    with pytest.raises(RunError, match="final_state.pt are not here .*remove the folder to rerun"):
        _finished_data_run(data, digest)


def test_a_run_without_checksums_is_refused(claim, tmp_path: Path) -> None:
    fake_runs(claim, "smoke", tmp_path, lambda c, s: 1.0)
    victim = run_dir(tmp_path, expand_runs(claim, "smoke")[0])
    (victim / CHECKSUM_FILE).unlink()
    with pytest.raises(RunOutputError, match=CHECKSUM_FILE) as caught:
        aggregate_claim(claim, "smoke", tmp_path)
    assert str(victim) in str(caught.value)


def test_corrupt_run_output_names_the_file(claim, tmp_path: Path) -> None:
    # Re-sealed after the damage, so the checksums pass and the schema check must catch it.
    fake_runs(claim, "smoke", tmp_path, lambda c, s: 1.0)
    summary = run_dir(tmp_path, expand_runs(claim, "smoke")[0]) / "summary.json"
    summary.write_text(summary.read_text()[:40])
    write_checksums(summary.parent)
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


def test_report_has_a_row_per_claim_and_every_section_in_the_pdf(tmp_path: Path, claim_data: dict,
                                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    folder = tmp_path / "claims"
    claims = []
    for claim_id in ("tiny", "second"):
        claims.append(load_claim(write_claim(folder, {**claim_data, "id": claim_id,
                                                      "title": f"Claim <b>{claim_id}</b> & co"})))
        fake_runs(claims[-1], "smoke", tmp_path / "results", lambda c, s: 10.0 * (s + 1))
        aggregate_and_draw(claims[-1], "smoke", tmp_path / "results")
    monkeypatch.chdir(tmp_path)  # relative folders, as the Snakefile passes them
    html_path, pdf_path = render_report(claims, "smoke", Path("results"), Path("report"))
    figures = sorted((tmp_path / "report" / "figures").rglob("*.png"))
    embedded = {image.name for page in PdfReader(pdf_path).pages for image in page.images}
    assert len(figures) >= 8 and len(embedded) == len(figures)  # every figure is in the PDF, none dropped
    # The HTML shows a claim's headline figures first and folds the rest with the detailed tables.
    section = html_path.read_text().split('<section class="claim" id="tiny">')[1].split("</section>")[0]
    shown, folded = section.split('<details class="evidence">')
    assert re.findall(r"figures/tiny/(\w+)\.png", shown) == ["learning_curves", "probability_of_improvement"]
    assert "figures/tiny/interval_estimates.png" in folded and "<h3>Controls" in folded
    html = html_path.read_text()
    assert html.count('<tr class="claim-row">') == 2
    assert "Claim &lt;b&gt;tiny&lt;/b&gt; &amp; co" in html  # claim text is escaped, never markup
    assert (tmp_path / "report" / "figures" / "tiny" / "learning_curves.png").exists()
    text = "".join(page.extract_text() for page in PdfReader(pdf_path).pages)
    for claim_id in ("tiny", "second"):
        assert f"Claim <b>{claim_id}</b> & co" in text
    assert "smoke budget" in text


def test_the_papers_numbers_are_drawn_where_the_claim_gives_them(tmp_path: Path, claim_data: dict) -> None:
    claim_data["paper_result"]["values"] = [
        {"task": "InvertedPendulum-v5", "value": 1000.0, "steps": 30000, "where": "Fig. 3"},
        {"task": "InvertedPendulum-v5", "condition": "sb3", "value": 640.0, "where": "Table 1"}]
    claim = load_claim(write_claim(tmp_path / "claims", claim_data))
    fake_runs(claim, "reduced", tmp_path / "results", lambda c, s: 100.0 * (s + 1))
    stats = read_stats(aggregate_and_draw(claim, "reduced", tmp_path / "results"))
    assert stats.paper_values == claim.paper_result.values
    figures = json.loads((tmp_path / "results/reduced/claims/tiny/figures/index.json").read_text())
    caption = next(f["caption"] for f in figures if f["name"] == "learning_curves")
    assert caption.endswith(PAPER_CAPTION)

    fig, ax = plt.subplots()
    colors = {"sac": "red", "sb3": "blue"}
    assert paper_lines(ax, stats, "InvertedPendulum-v5", colors)
    assert [(line.get_ydata()[0], line.get_linestyle(), line.get_color()) for line in ax.lines] == [
        (1000.0, "--", "#555555"), (640.0, "--", "blue")]
    assert [t.get_text() for t in ax.texts] == ["paper: 1000 at 30k steps",
                                                f"paper ({claim.label('sb3')}): 640"]
    assert not paper_lines(ax, stats, "Hopper-v5", colors)
    plt.close(fig)


def test_an_inconclusive_verdict_says_how_many_seeds_to_run(claim5, tmp_path: Path) -> None:
    # Overlapping scores: sac {900, ..., 1300} vs sb3 {950, ..., 1350}: P = 10/25, neither rule holds at 5 seeds.
    fake_runs(claim5, "reduced", tmp_path, lambda c, s: (900 if c == "sac" else 950) + 100 * s)
    stats = json.loads(aggregate_claim(claim5, "reduced", tmp_path).read_text())
    assert stats["verdict"]["outcome"] == "inconclusive"
    assert "reduced budget: InvertedPendulum-v5 3% of the paper's env steps; 5 of its 5 seeds" in stats["verdict"]["text"]
    assert stats["statistics"]["probability_of_improvement.point"] == pytest.approx(10 / 25)
    power = stats["power"]
    assert power["seeds_now"] == 5
    assert [p["statistic"] for p in power["projections"]] == ["probability_of_improvement.ci_low",
                                                              "probability_of_improvement.ci_high"]
    assert power["welch"]["effect"] == pytest.approx(-50.0)  # raw scores: the tiny claim is not normalized
    assert power["welch"]["seeds_needed"] > 5
    # And what the paper budget would take: its runs at the cost per step the (synthetic: 60 s) manifests measured.
    settling = stats["settling_budget"]
    task = claim5.tasks_for("paper")[0]
    per_run = 60.0 * claim5.budget("paper").steps_for(task) / claim5.budget("reduced").steps_for(task)
    assert settling["runs"] == len(expand_runs(claim5, "paper"))
    assert settling["cpu_hours"] == pytest.approx(round(settling["runs"] * per_run / 3600, 1))
    assert settling["commands"][0] == f"snakemake --cores 2 --config claims={claim5.id} budget=paper"
    # The fewest seeds at which each rule's design decides: supported_if does at 5; contradicted_if (P below 0.3)
    # cannot fire at 5, and its runs at the seeds that can are priced at the reduced budget's own 60 s per run.
    assert power["design_seeds"]["supported_if"] == 5 and "supported_if" not in power["design_seeds_cost"]
    more = power["design_seeds"]["contradicted_if"]
    assert more > 5 and power["design_seeds_cost"]["contradicted_if"] == {
        "seeds": more, "runs": 2 * more, "cpu_hours": round(2 * more * 60.0 / 3600, 1), "unpriced": [],
        "scaled_by": ["env steps"]}


def test_every_declared_pair_gets_a_probability_of_improvement(tmp_path: Path, claim_data: dict) -> None:
    claim_data["experiment"]["conditions"]["sac-b"] = claim_data["experiment"]["conditions"]["sac"]
    claim_data["experiment"]["comparisons"] = [{"x": "sac-b", "y": "sb3"}]
    claim_data["verdict"]["supported_if"] = "probability_of_improvement.sac-b.sb3.ci_low > 0.3"
    claim_data["verdict"]["contradicted_if"] = "probability_of_improvement.sac-b.sb3.ci_high < 0.3"
    claim = load_claim(write_claim(tmp_path / "claims", claim_data))
    fake_runs(claim, "smoke", tmp_path, lambda c, s: {"sac": 3, "sac-b": 2, "sb3": 1}[c] + 0.1 * s)
    stats = json.loads(aggregate_claim(claim, "smoke", tmp_path).read_text())
    assert [(p["x"], p["y"]) for p in stats["comparisons"]] == [("sac", "sb3"), ("sac-b", "sb3")]
    assert stats["statistics"]["probability_of_improvement.sac-b.sb3.point"] == pytest.approx(1.0)
    assert stats["statistics"]["probability_of_improvement.point"] == pytest.approx(1.0)  # the primary pair
    assert stats["verdict"]["supported_rule_held"]


def test_normalized_claims_get_an_optimality_gap_and_a_sample_efficiency_curve(tmp_path: Path,
                                                                               claim_data: dict) -> None:
    claim_data["experiment"]["tasks"] = ["InvertedPendulum-v5", "Hopper-v5"]
    claim_data["metric"]["normalize"] = {"InvertedPendulum-v5": {"min": 0.0, "max": 1000.0, "source": "t"},
                                         "Hopper-v5": {"min": 0.0, "max": 100.0, "source": "t"}}
    claim = load_claim(write_claim(tmp_path / "claims", claim_data))
    fake_runs(claim, "smoke", tmp_path, lambda c, s: 50.0)
    stats = json.loads(aggregate_and_draw(claim, "smoke", tmp_path).read_text())
    # Scores 50 normalize to 0.05 and 0.5: optimality gap = 1 - mean(0.05, 0.5) = 0.725.
    assert stats["aggregates"]["sac"]["optimality_gap"]["point"] == pytest.approx(0.725)
    assert stats["sample_efficiency"]["sac"]["steps"] == [300, 600]
    figures = tmp_path / "smoke" / "claims" / "tiny" / "figures"
    names = [f["name"] for f in json.loads((figures / "index.json").read_text())]
    assert names == ["learning_curves", "sample_efficiency", "interval_estimates", "probability_of_improvement",
                     "performance_profile"]
    assert all((figures / f"{n}.svg").stat().st_size > 1000 for n in names)


def test_figures_are_byte_identical_across_drawings(claim, tmp_path: Path) -> None:
    fake_runs(claim, "smoke", tmp_path, lambda c, s: 10.0 * s)
    folder = aggregate_and_draw(claim, "smoke", tmp_path).parent / "figures"
    first = {p.name: p.read_bytes() for p in folder.iterdir()}
    assert "provenance.json" in first and len(first) > 5
    aggregate_and_draw(claim, "smoke", tmp_path, force=True)
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == first


def test_figures_without_an_aggregate_get_one_line_and_exit_2(claims_dir: Path, tmp_path: Path, capsys) -> None:
    from harness.cli import main

    assert main(["figures", "--claim", "tiny", "--budget", "smoke", "--claims", str(claims_dir),
                 "--results", str(tmp_path)]) == 2
    error = capsys.readouterr().err.strip()
    assert error.endswith("stats.json: missing (aggregate first: harness aggregate --claim tiny --budget smoke)")
    assert "\n" not in error and not (tmp_path / "smoke/claims/tiny/figures").exists()


def test_a_kind_without_figures_stops_the_figures_stage_with_one_line(claim, tmp_path: Path, monkeypatch) -> None:
    import harness.report.figures as figures
    from harness.report.figure_stage import draw_figures

    fake_runs(claim, "smoke", tmp_path, lambda c, s: 1.0 + s)
    aggregate_claim(claim, "smoke", tmp_path)
    monkeypatch.delitem(figures.KIND_FIGURES, "rl")
    with pytest.raises(RunOutputError, match=r"^experiment kind 'rl' has no figures: add its entry to KIND_FIGURES "
                                             r"in harness/report/figures/__init__.py \(docs/extending.md\)$"):
        draw_figures(claim, "smoke", tmp_path)


def test_the_figures_stage_redraws_only_what_changed(claim, tmp_path: Path, monkeypatch) -> None:
    import harness.report.figures as figures
    from harness.report.figure_stage import draw_figures, figures_digest

    fake_runs(claim, "smoke", tmp_path, lambda c, s: 10.0 * s)
    stats = aggregate_and_draw(claim, "smoke", tmp_path)
    drawn = []
    real = figures.draw_claim_figures
    monkeypatch.setattr(figures, "draw_claim_figures", lambda *a: drawn.append(a) or real(*a))
    draw_figures(claim, "smoke", tmp_path)
    assert drawn == []  # stats.json and the figures' code unchanged: kept
    names = figures_digest(stats, [])[1]
    assert "report/figures/rl.py" in names and "analysis/stats_file.py" in names
    assert not {"analysis/aggregate.py", "report/render.py", "cli.py"} & set(names)
    aggregate_claim(claim, "smoke", tmp_path, force=True)  # the same numbers: the same stats.json bytes
    draw_figures(claim, "smoke", tmp_path)
    assert drawn == []
    stats.write_text(stats.read_text().replace('"smoke"', '"smoke" ', 1))  # other bytes: drawn again
    draw_figures(claim, "smoke", tmp_path)
    assert len(drawn) == 1


def test_an_aggregation_whose_inputs_did_not_change_is_kept_not_repeated(claim, tmp_path: Path, claim_data: dict,
                                                                        monkeypatch) -> None:
    import harness.analysis.aggregate as aggregate

    fake_runs(claim, "smoke", tmp_path, lambda c, s: 10.0 * s)
    stats = aggregate_claim(claim, "smoke", tmp_path)
    first, provenance = stats.read_bytes(), stats.parent / "provenance.json"
    digest = json.loads(provenance.read_text())["inputs_digest"]
    computed = []
    real = aggregate.compute_stats
    monkeypatch.setattr(aggregate, "compute_stats", lambda *a, **k: computed.append(a) or real(*a, **k))
    old = stats.stat().st_mtime_ns - 10**9
    for path in (stats, provenance):
        os.utime(path, ns=(old, old))
    aggregate_claim(claim, "smoke", tmp_path)
    assert computed == [] and stats.read_bytes() == first
    assert stats.stat().st_mtime_ns > old and provenance.stat().st_mtime_ns > old  # as new as a rerun's, for Snakemake
    # A changed run, a changed claim and --force each compute it again.
    run = next(p for p in (tmp_path / "smoke" / "runs").rglob("seed0") if p.is_dir())
    manifest = json.loads((run / "manifest.json").read_text())
    (run / "manifest.json").write_text(json.dumps({**manifest, "wall_time_s": manifest["wall_time_s"] + 1}))
    write_checksums(run)
    aggregate_claim(claim, "smoke", tmp_path)
    assert len(computed) == 1 and json.loads(provenance.read_text())["inputs_digest"] != digest
    claim_data["verdict"]["rationale"] = "Reworded."
    aggregate_claim(load_claim(write_claim(tmp_path / "claims2", claim_data)), "smoke", tmp_path)
    assert len(computed) == 2
    aggregate_claim(load_claim(write_claim(tmp_path / "claims2", claim_data)), "smoke", tmp_path, force=True)
    assert len(computed) == 3
    # An aggregation that stops half-way leaves no digest to vouch for what it left.
    monkeypatch.setattr(aggregate, "compute_stats", lambda *a, **k: 1 / 0)
    with pytest.raises(ZeroDivisionError):
        aggregate_claim(claim, "smoke", tmp_path)
    assert not provenance.exists()


def test_mixed_code_versions_are_flagged_and_strict_refuses_them(claim, tmp_path: Path) -> None:
    fake_runs(claim, "smoke", tmp_path, lambda c, s: 1.0, git_sha=lambda c, s: ("a" if s == 0 else "b") * 40)
    out = aggregate_claim(claim, "smoke", tmp_path).parent
    provenance = json.loads((out / "provenance.json").read_text())
    assert provenance["mixed_code_versions"] and provenance["git_shas"] == ["a" * 40, "b" * 40]
    with pytest.raises(RunOutputError, match="2 code versions .* --strict refuses the mix"):
        aggregate_claim(claim, "smoke", tmp_path, strict=True)


def test_an_algorithms_own_table_is_pooled_per_condition_and_drawn(tmp_path: Path) -> None:
    # vaml-mbac's runs write model_fits.csv (an mbac table, whatever the task): mean over seeds per refit step.
    from harness.spec.algorithms import MODEL_FITS_TABLE
    from harness.spec.run_files import table_csv

    claim = load_claim(Path(__file__).resolve().parent.parent / "claims" / "vaml-mbac.yaml")
    results = tmp_path / "results"
    fake_runs(claim, "smoke", results, lambda c, s: 1000.0 - s)
    columns = MODEL_FITS_TABLE.keys + MODEL_FITS_TABLE.values
    for spec in expand_runs(claim, "smoke"):
        folder = run_dir(results, spec)
        offset = 10.0 if spec.condition == "mle" else 0.0
        rows = [(step, offset + spec.seed + step / 100, 2.0 * spec.seed, 0.5, 5, 1.0) for step in (300, 400)]
        (folder / "model_fits.csv").write_text(table_csv(columns, rows))
        write_checksums(folder)
    stats = json.loads(aggregate_claim(claim, "smoke", results).read_text())
    pooled = stats["tables"]["model_fits"]["invertedpendulum-v5"]
    assert [row["step"] for row in pooled["mle"]] == ["300", "400"]
    assert pooled["mle"][1]["value_aware_error"]["point"] == pytest.approx(10.0 + 0.5 + 4.0)  # seeds 0 and 1
    assert pooled["reg-vaml"][0]["value_aware_error"]["point"] == pytest.approx(0.5 + 3.0)
    assert pooled["reg-vaml"][0]["nll"]["point"] == pytest.approx(1.0)
    assert set(stats["tables"]["model_fits"]) == {t.lower() for t in claim.tasks_for("smoke")}  # every task has it
    figures = json.loads((aggregate_and_draw(claim, "smoke", results).parent / "figures" / "index.json").read_text())
    assert "model_diagnostics" in [f["name"] for f in figures]


def test_a_claim_without_algorithm_tables_gets_no_model_figure(claim, tmp_path: Path) -> None:
    fake_runs(claim, "smoke", tmp_path / "results", lambda c, s: 500.0)
    path = aggregate_and_draw(claim, "smoke", tmp_path / "results")
    assert "model_fits" not in json.loads(path.read_text())["tables"]
    figures = json.loads((path.parent / "figures" / "index.json").read_text())
    assert "model_diagnostics" not in [f["name"] for f in figures]


def test_on_an_error_metric_improving_means_scoring_lower(tmp_path: Path, claim_data: dict) -> None:
    claim_data["budgets"]["reduced"]["seeds"] = 5
    claim_data["metric"]["higher_is_better"] = False
    error_claim = load_claim(write_claim(tmp_path / "claims", claim_data))
    plain = load_claim(write_claim(tmp_path / "plain", {**claim_data, "metric": {"name": "final_return"}}))
    spec = expand_runs(error_claim, "reduced")[0]  # the direction changes comparisons, not what a run computes
    assert config_hash(resolved_config(error_claim, spec)) == config_hash(resolved_config(plain, spec))
    fake_runs(error_claim, "reduced", tmp_path, lambda c, s: (100 if c == "sac" else 900) + 100 * s)
    stats = json.loads(aggregate_claim(error_claim, "reduced", tmp_path).read_text())
    assert stats["statistics"]["probability_of_improvement.point"] == 1.0  # sac's errors are all lower
    assert stats["statistics"]["iqm_difference.point"] == pytest.approx(800.0)  # IQM(sb3) - IQM(sac)
    assert stats["verdict"]["outcome"] == "supported"


def test_controls_read_the_data_condition_and_a_failed_one_means_not_judged(tmp_path: Path) -> None:
    # lsp-behaviour-policy's arms build on a pretrained low level (its data condition, never compared): the
    # control reads that run's mean final return, mean_t.final_return.pretrain.ant-v5 (the t interval over seeds).
    claim = load_claim(Path(__file__).resolve().parent.parent / "claims" / "lsp-behaviour-policy.yaml")
    results = tmp_path / "results"
    fake_runs(claim, "reduced", results, lambda c, s: (200.0 + 10 * s) if c == "pretrain" else 500.0 + s)
    stats = json.loads(aggregate_claim(claim, "reduced", results).read_text())
    low = stats["statistics"]
    assert low["mean_t.final_return.pretrain.ant-v5.point"] == pytest.approx(210.0)  # seeds 0, 1, 2
    half = 4.302653 * 10.0 / 3 ** 0.5  # t_{0.975, 2} s / sqrt(n), s = 10
    assert low["mean_t.final_return.pretrain.ant-v5.ci_high"] == pytest.approx(210.0 + half, rel=1e-6)
    assert low["mean_t.final_return_stochastic.fresh.ant-v5.point"] == pytest.approx(501.0)
    control = next(c for c in stats["controls"] if c["name"] == "low-level-is-competent")
    assert control["passed"] is False
    assert stats["verdict"]["outcome"] == "not judged" and "low-level-is-competent" in stats["verdict"]["text"]
    assert "pretrain" not in stats["conditions"]  # reported for controls only, not compared
    # A data run made before its algorithm reported a scalar: that mean is left out, the rest stay.
    old_run = next(run_dir(results, s) for s in expand_runs(claim, "reduced") if s.condition == "pretrain")
    summary = json.loads((old_run / "summary.json").read_text())
    del summary["scalars"]["final_return_stochastic"]
    (old_run / "summary.json").write_text(json.dumps(summary))
    write_checksums(old_run)
    again = json.loads(aggregate_claim(claim, "reduced", results).read_text())
    assert "mean_t.final_return_stochastic.pretrain.ant-v5.point" not in again["statistics"]
    assert again["statistics"]["mean_t.final_return.pretrain.ant-v5.point"] == pytest.approx(210.0)
    assert "missing" in again["verdict"]["text"]  # the control reads it: not judged, and says why
    # A compared arm's run without it is refused, by name: it would leave a hole in every comparison.
    arm_run = next(run_dir(results, s) for s in expand_runs(claim, "reduced") if s.condition == "fresh")
    summary = json.loads((arm_run / "summary.json").read_text())
    del summary["scalars"]["final_return_stochastic"]
    (arm_run / "summary.json").write_text(json.dumps(summary))
    write_checksums(arm_run)
    with pytest.raises(RunOutputError, match="made before the harness reported final_return_stochastic"):
        aggregate_claim(claim, "reduced", results)



def test_the_area_under_the_curve_gets_its_own_probability_of_improvement(claim5, tmp_path: Path) -> None:
    # Synthetic curves rise linearly to the final return, so the mean return over evaluations ranks the runs as
    # the final return does: the same P (10 of 25 pairs), until one run's area alone is changed.
    fake_runs(claim5, "reduced", tmp_path, lambda c, s: (900 if c == "sac" else 950) + 100 * s)
    stats = json.loads(aggregate_claim(claim5, "reduced", tmp_path).read_text())
    assert stats["statistics"]["area_probability_of_improvement.sac.sb3.point"] == pytest.approx(10 / 25)
    assert stats["comparisons"][0]["area_probability_of_improvement"]["point"] == pytest.approx(10 / 25)
    slowest = next(run_dir(tmp_path, s) for s in expand_runs(claim5, "reduced") if (s.condition, s.seed) == ("sac", 0))
    summary = json.loads((slowest / "summary.json").read_text())
    summary["scalars"]["mean_return"] = 1e6  # seed 0 of sac now has the largest area: it beats all 5 sb3 runs
    (slowest / "summary.json").write_text(json.dumps(summary))
    write_checksums(slowest)
    again = json.loads(aggregate_claim(claim5, "reduced", tmp_path).read_text())
    assert again["statistics"]["area_probability_of_improvement.sac.sb3.point"] == pytest.approx(15 / 25)
    assert again["statistics"]["probability_of_improvement.point"] == pytest.approx(10 / 25)


def test_a_control_reads_a_scalar_off_the_runs_own_table(tmp_path: Path) -> None:
    # vaml-sac-data's control asks VAML's last-snapshot fits to converge (last_fit_converged), read off each
    # fit's snapshot_fit table: a first-snapshot fit at the epoch cap does not fail it, a last-snapshot one does.
    claim = load_claim(Path(__file__).resolve().parent.parent / "claims" / "vaml-sac-data.yaml")
    results = tmp_path / "results"
    fake_runs(claim, "reduced", results, lambda c, s: 1.0)

    def write_fit_tables(unconverged_row: int | None) -> None:
        for spec in expand_runs(claim, "reduced"):
            if spec.condition == claim.experiment.data_condition:
                continue
            rows = [[15000, 1.0, -2.0, 0.1, 40, 1.0], [30000, 1.0, -2.0, 0.1, 40, 1.0]]
            if (spec.condition, spec.task, spec.seed) == ("vaml", "Hopper-v5", 2) and unconverged_row is not None:
                rows[unconverged_row][5] = 0.0
            folder = run_dir(results, spec)
            (folder / "snapshot_fit.csv").write_text(
                "step,value_aware_error,nll,mean_std,epochs,converged\n"
                + "".join(",".join(str(v) for v in row) + "\n" for row in rows))
            write_checksums(folder)

    def control() -> dict:
        stats = json.loads(aggregate_claim(claim, "reduced", results).read_text())
        return next(c for c in stats["controls"] if c["name"] == "fits-converged")

    write_fit_tables(unconverged_row=0)
    assert control()["passed"] is True
    write_fit_tables(unconverged_row=1)
    assert control()["passed"] is False


_LOADED_BY_AN_AGGREGATION = """
import json, sys
from pathlib import Path
{first}
from harness.analysis.aggregate import aggregate_claim
from harness.analysis.inputs_digest import aggregation_digest
from harness.spec.claims import load_claim
from harness.analysis.aggregate import collect_runs
claim = load_claim(Path(sys.argv[1]))
results = Path(sys.argv[2])
aggregate_claim(claim, "smoke", results, force=True)
digest = aggregation_digest(claim, "smoke", collect_runs(claim, "smoke", results))[0]
print(json.dumps({{"loaded": sorted(m for m in sys.modules if m.split(".")[0] == "harness"), "digest": digest}}))
"""


def _aggregate_in_a_fresh_process(claims_dir: Path, results: Path, first: str = "") -> dict:
    import subprocess
    import sys

    script = _LOADED_BY_AN_AGGREGATION.format(first=first)
    done = subprocess.run([sys.executable, "-c", script, str(claims_dir / "tiny.yaml"), str(results)],
                          capture_output=True, text=True, check=True, cwd=Path(__file__).parent.parent)
    return json.loads(done.stdout.strip().splitlines()[-1])


def _module(path: Path) -> str:
    from harness.analysis.code_closure import PACKAGE_ROOT

    parts = ("harness", *path.relative_to(PACKAGE_ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def test_an_aggregation_loads_no_harness_module_outside_the_code_its_digest_reads(claims_dir: Path,
                                                                                  tmp_path: Path) -> None:
    from harness.analysis.inputs_digest import aggregation_code

    fake_runs(load_claim(claims_dir / "tiny.yaml"), "smoke", tmp_path, lambda c, s: 1.0 + s)
    inputs = {_module(path) for path in aggregation_code()}
    alone = _aggregate_in_a_fresh_process(claims_dir, tmp_path)
    assert set(alone["loaded"]) <= inputs, "the digest misses code the aggregation runs"
    # The command line and the report's renderer import far more; the digest is the same (it was not, when it
    # hashed whatever sys.modules held), and editing them keeps every aggregate.
    after_cli = _aggregate_in_a_fresh_process(claims_dir, tmp_path,
                                              first="import harness.cli, harness.report.render, "
                                                    "harness.pipeline.workflow")
    assert set(after_cli["loaded"]) > set(alone["loaded"]) and after_cli["digest"] == alone["digest"]
    assert not {"harness.cli", "harness.pipeline.workflow", "harness.report.render", "harness.report.glance",
                "harness.run.runner", "harness.algorithms.sac"} & inputs
    assert {"harness.analysis.aggregate", "harness.statistics.intervals", "harness.spec.rules"} <= inputs
    assert not {m for m in inputs if m.startswith("harness.report")}  # the figures are their own stage
