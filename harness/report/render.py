"""Render report/index.html and report/report.pdf from the claims' stats.json files only. No torch."""

from __future__ import annotations

import json
import logging
import os
import re
import shutil
import tempfile
from pathlib import Path
from typing import Any

from jinja2 import Environment, PackageLoader, StrictUndefined, select_autoescape

from harness.spec.runs import FIGURES_DIR, PROVENANCE_FILE, STATS_FILE, claim_dir
from harness.spec.claims import Claim
from harness.report.figures import INDEX_FILE, figures_of, read_figure_index
from harness.report.study_tables import study_table
from harness.report.numbers import interval, number
from harness.report.summary import (budget_summary, found_text, measured_lines, rule_thresholds, seeds_table_lead,
                                    settled_by)
from harness.spec.run_files import RunOutputError
from harness.analysis.stats_file import StatsFile, read_stats
from harness.spec.tasks import task_info

log = logging.getLogger("harness.report")
HTML_FILE, PDF_FILE = "index.html", "report.pdf"


def _read_json(path: Path) -> dict[str, Any]:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise RunOutputError(f"{path}: missing (run `harness aggregate` for this claim first)") from None
    except (OSError, json.JSONDecodeError) as error:
        raise RunOutputError(f"{path}: not valid JSON ({error})") from None


def _area_texts(stats: StatsFile) -> list[str]:
    """Each comparison's area-under-the-curve P, with the digits that tell its bounds from the thresholds the
    rules set on P (the same margin is the reader's yardstick for it); "–" where there is none."""
    against = {field: threshold for field, _, threshold in rule_thresholds(stats).get("probability_of_improvement", [])}
    return ["–" if pair.area_probability_of_improvement is None else interval(pair.area_probability_of_improvement,
                                                                                against)
            for pair in stats.comparisons]


def _hyperparameter_rows(claim: Claim, condition: str, budget: str) -> list[dict[str, str]]:
    """Every hyperparameter of a condition: its value, whether the claim set it, and where the default is from."""
    declared = claim.experiment.conditions[condition].hyperparameters
    resolved = claim.hyperparameters_for(condition, budget)
    overridden = set(claim.budget(budget).overrides.get(condition, {}))
    rows = []
    for name, field in type(resolved).model_fields.items():
        origin = ("budget override" if name in overridden else "claim" if name in declared.model_fields_set
                  else "default")
        rows.append({"name": name, "value": repr(getattr(resolved, name)), "origin": origin,
                     "source": field.description or ""})
    return rows


def _first_sentence(text: str) -> str:
    """Up to the first full stop or semicolon that ends a sentence ("Fig. 4a" and "et al." do not)."""
    match = re.search(r"[.;](?=\s+[A-Z(])", text)
    if match is None:
        return text
    return text[:match.start()] + ("." if text[match.start()] == "." else " …")


HEADLINE_COUNT = 2
"""At most this many figures open a claim's section, its kind's preferred ones (KindFigures.headline)."""


def headline_figures(kind: str, names: list[str]) -> set[str]:
    """Which of a claim's figures (by name) its section shows before the details."""
    preference = figures_of(kind).headline
    return set(sorted((n for n in names if n in preference), key=preference.index)[:HEADLINE_COUNT])


def _claim_context(claim: Claim, budget: str, results: Path, output: Path) -> dict[str, Any]:
    folder = claim_dir(results, budget, claim.id)
    stats = read_stats(folder / STATS_FILE)
    provenance = _read_json(folder / PROVENANCE_FILE)
    if stats.claim != claim.id or stats.budget != budget:
        raise RunOutputError(f"{folder / STATS_FILE}: is for {stats.claim!r} at {stats.budget!r}")
    source_figures = folder / FIGURES_DIR
    if not (source_figures / INDEX_FILE).is_file():
        raise RunOutputError(f"{source_figures}: no figures drawn from {STATS_FILE} (harness figures --claim "
                             f"{claim.id} --budget {budget})")
    target = output / "figures" / claim.id
    target.mkdir(parents=True, exist_ok=True)
    figures = []
    for figure in read_figure_index(source_figures):
        for extension in ("png", "svg"):
            shutil.copyfile(source_figures / f"{figure.name}.{extension}", target / f"{figure.name}.{extension}")
        figures.append({"png": f"figures/{claim.id}/{figure.name}.png", "svg": f"figures/{claim.id}/{figure.name}.svg",
                        "caption": figure.caption, "name": figure.name})
    headline = headline_figures(stats.kind, [f["name"] for f in figures])
    used = claim.budget(budget)
    deviations = list(claim.deviations) + [f"{t}: {task_info(t).version_notes} (paper: {task_info(t).paper_versions})"
                                           for t in claim.tasks_for(budget)]
    per_task = {
        c: {t: _mean_sd(stats.scores[c][t]) for t in stats.tasks} for c in stats.conditions
    }
    hyperparameters = {c: _hyperparameter_rows(claim, c, budget) for c in stats.conditions}
    return {
        "claim": claim, "stats": stats, "provenance": provenance, "measured": measured_lines(stats),
        "area_texts": _area_texts(stats),
        "headline_figures": [f for f in figures if f["name"] in headline],
        "more_figures": [f for f in figures if f["name"] not in headline],
        "paper_headline": _first_sentence(claim.paper_result.summary), "found": found_text(stats),
        "budget_summary": budget_summary(stats, used.seeds, claim.budgets.paper.seeds),
        "controls_passed": sum(1 for k in stats.controls if k.passed), "settled_by": settled_by(stats),
        "seeds_table_lead": seeds_table_lead(stats),
        "set_hyperparameters": {c: [r for r in rows if r["origin"] != "default"]
                                for c, rows in hyperparameters.items()},
        "deviations": deviations, "per_task": per_task, "budget": used, "paper_budget": claim.budgets.paper,
        "steps_used": {t: used.steps_for(t) for t in claim.tasks_for(budget)},
        "hyperparameters": hyperparameters,
        "study_table": study_table(claim, stats, budget),
        "command": f"snakemake --cores 2 --config budget={budget} claims={claim.id}",
    }


def _mean_sd(values: list[float]) -> str:
    n = len(values)
    mean = sum(values) / n
    sd = (sum((v - mean) ** 2 for v in values) / (n - 1)) ** 0.5 if n > 1 else 0.0
    return f"{number(mean)} ± {number(sd)} (n={n})"


def _bench(results: Path) -> dict | None:
    """`harness bench`'s last measurement (results/bench/bench.json), shown in the appendix when there is one."""
    path = results / "bench" / "bench.json"
    if not path.exists():
        return None
    try:
        bench = json.loads(path.read_text(encoding="utf-8"))
        _ = bench["machine"], bench["settings"], bench["loops"]["sb3-sac"], bench["checks"]
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise RunOutputError(f"{path}: not a harness bench file ({error}); rerun `harness bench` or remove it") from None
    return bench


# WeasyPrint names each embedded image by a hash of its URL: a fixed base keeps the PDF's bytes free of the
# folder it was rendered in (a fresh clone renders the committed PDF byte for byte).
_PDF_BASE_URL = "file:///report/"


def _write_pdf(html: str, folder: Path, pdf: Path) -> None:
    from weasyprint import HTML, URLFetcher

    root = folder.resolve()  # as_uri needs an absolute path (and WeasyPrint drops an image it cannot fetch)

    class FromFolder(URLFetcher):  # the fixed base's files are the report folder's
        def fetch(self, url: str, headers: Any = None) -> Any:
            if url.startswith(_PDF_BASE_URL):
                url = (root / url[len(_PDF_BASE_URL):]).as_uri()
            return super().fetch(url, headers)

    HTML(string=html, base_url=_PDF_BASE_URL, url_fetcher=FromFolder()).write_pdf(pdf)


def render_report(claims: list[Claim], budget: str, results: Path | str, output: Path | str) -> tuple[Path, Path]:
    """Write index.html, report.pdf and figures/ under `output`; the two documents appear atomically."""
    results, output = Path(results), Path(output)
    output.mkdir(parents=True, exist_ok=True)
    contexts = [_claim_context(claim, budget, results, output) for claim in claims]
    env = Environment(loader=PackageLoader("harness.report", "templates"), autoescape=select_autoescape(["j2", "html"]),
                      undefined=StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    css = (Path(__file__).parent / "style.css").read_text(encoding="utf-8")
    env.filters["num"] = number
    builtin = sorted({k.rationale for c in contexts for k in c["stats"].controls if k.rationale.startswith("built in")})
    html = env.get_template("index.html.j2").render(claims=contexts, budget=budget, css=css, interval=interval,
                                                    bench=_bench(results), builtin_rationales=builtin)
    html_path, pdf_path = output / HTML_FILE, output / PDF_FILE
    with tempfile.TemporaryDirectory(dir=output) as tmp:
        tmp_html, tmp_pdf = Path(tmp) / HTML_FILE, Path(tmp) / PDF_FILE
        tmp_html.write_text(html, encoding="utf-8")
        _write_pdf(html, output, tmp_pdf)
        os.replace(tmp_html, html_path)
        os.replace(tmp_pdf, pdf_path)
    log.info("report: %s and %s (%d claims, budget %s)", html_path, pdf_path, len(claims), budget)
    return html_path, pdf_path
