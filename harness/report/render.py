"""Render report/index.html and report/report.pdf from the claims' stats.json files only. No torch."""

from __future__ import annotations

import json
import logging
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

from jinja2 import Environment, PackageLoader, StrictUndefined, select_autoescape

from harness.aggregate import FIGURES_DIR, PROVENANCE_FILE, STATS_FILE
from harness.claims import Claim
from harness.results import RunOutputError
from harness.runspec import claim_dir
from harness.tasks import task_info

log = logging.getLogger("harness.report")
HTML_FILE, PDF_FILE = "index.html", "report.pdf"


def _read_json(path: Path) -> dict[str, Any]:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise RunOutputError(f"{path}: missing (run `harness aggregate` for this claim first)") from None
    except (OSError, json.JSONDecodeError) as error:
        raise RunOutputError(f"{path}: not valid JSON ({error})") from None


def _interval(value: dict[str, float], digits: int = 2) -> str:
    return f"{value['point']:.{digits}f} [{value['ci_low']:.{digits}f}, {value['ci_high']:.{digits}f}]"


def _measured(stats: dict[str, Any]) -> list[str]:
    """The one or two lines of the summary table's 'what we measured' cell."""
    lines = []
    comparison = stats.get("comparison")
    if comparison:
        x = stats["conditions"][comparison["x"]]["label"]
        y = stats["conditions"][comparison["y"]]["label"]
        lines.append(f"P({x} > {y}) = {_interval(comparison['probability_of_improvement'])}")
    for c, info in stats["conditions"].items():
        lines.append(f"IQM {info['label']}: {_interval(stats['aggregates'][c]['iqm'])}")
    return lines


def _claim_context(claim: Claim, budget: str, results: Path, output: Path) -> dict[str, Any]:
    folder = claim_dir(results, budget, claim.id)
    stats = _read_json(folder / STATS_FILE)
    provenance = _read_json(folder / PROVENANCE_FILE)
    if stats.get("claim") != claim.id or stats.get("budget") != budget:
        raise RunOutputError(f"{folder / STATS_FILE}: is for {stats.get('claim')!r} at {stats.get('budget')!r}")
    figures = []
    source_figures = folder / FIGURES_DIR
    target = output / "figures" / claim.id
    target.mkdir(parents=True, exist_ok=True)
    for png in sorted(source_figures.glob("*.png")):
        shutil.copyfile(png, target / png.name)
        figures.append(f"figures/{claim.id}/{png.name}")
    used = claim.budget(budget)
    deviations = list(claim.deviations) + [f"{t}: {task_info(t).version_notes} (paper: {task_info(t).paper_versions})"
                                           for t in claim.tasks_for(budget)]
    per_task = {
        c: {t: _mean_sd(stats["scores"][c][t]) for t in stats["tasks"]} for c in stats["conditions"]
    }
    return {
        "claim": claim, "stats": stats, "provenance": provenance, "figures": figures, "measured": _measured(stats),
        "deviations": deviations, "per_task": per_task, "budget": used, "paper_budget": claim.budgets.paper,
        "steps_used": {t: used.steps_for(t) for t in claim.tasks_for(budget)},
        "command": f"snakemake --cores 2 --config budget={budget} claims={claim.id}",
        "interval": _interval,
    }


def _mean_sd(values: list[float]) -> str:
    n = len(values)
    mean = sum(values) / n
    sd = (sum((v - mean) ** 2 for v in values) / (n - 1)) ** 0.5 if n > 1 else 0.0
    return f"{mean:.1f} ± {sd:.1f} (n={n})"


def render_report(claims: list[Claim], budget: str, results: Path | str, output: Path | str) -> tuple[Path, Path]:
    """Write index.html, report.pdf and figures/ under `output`; the two documents appear atomically."""
    results, output = Path(results), Path(output)
    output.mkdir(parents=True, exist_ok=True)
    contexts = [_claim_context(claim, budget, results, output) for claim in claims]
    env = Environment(loader=PackageLoader("harness.report", "templates"), autoescape=select_autoescape(["j2", "html"]),
                      undefined=StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    css = (Path(__file__).parent / "style.css").read_text(encoding="utf-8")
    html = env.get_template("index.html.j2").render(claims=contexts, budget=budget, css=css,
                                                    interval=_interval)
    html_path, pdf_path = output / HTML_FILE, output / PDF_FILE
    with tempfile.TemporaryDirectory(dir=output) as tmp:
        tmp_html, tmp_pdf = Path(tmp) / HTML_FILE, Path(tmp) / PDF_FILE
        tmp_html.write_text(html, encoding="utf-8")
        from weasyprint import HTML

        HTML(string=html, base_url=str(output)).write_pdf(tmp_pdf)
        os.replace(tmp_html, html_path)
        os.replace(tmp_pdf, pdf_path)
    log.info("report: %s and %s (%d claims, budget %s)", html_path, pdf_path, len(claims), budget)
    return html_path, pdf_path
