"""The report of the committed reduced-budget results on A4: the scoreboard names every claim and its verdict on
the first pages, no table is wider than the page, and every figure prints at its own size, so that its fonts
(7 pt or more) print at theirs."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt
import matplotlib.text
import pytest
from pypdf import PdfReader

from harness.spec.claims import load_claim
from harness.report.figures.common import DPI, MIN_FONT_PT, PRINT_HEIGHT_IN, PRINT_WIDTH_IN, fit_to_print
from harness.report.render import render_report
from tests.conftest import REPO

RESULTS = REPO / "results"


def _table_overflow(pdf_source: Path) -> list[str]:
    """Tables whose border box reaches beyond the page's content box (WeasyPrint's layout: `_page_box` is not
    public API, but it is the layout the PDF was drawn from)."""
    from weasyprint import HTML
    from weasyprint.formatting_structure import boxes

    wide = []
    for number, page in enumerate(HTML(filename=str(pdf_source)).render().pages, start=1):
        right = page._page_box.margin_left + page._page_box.width
        for box in _walk(page._page_box):
            if isinstance(box, boxes.TableBox) and box.position_x + box.border_width() > right + 0.5:
                wide.append(f"page {number}: a table {box.border_width():.0f} pt wide")
    return wide


def _walk(box):  # type: ignore[no-untyped-def]
    yield box
    for child in getattr(box, "children", None) or []:
        yield from _walk(child)


def _figure_print_scales(html: Path) -> list[float]:
    """Each image's printed width over its width at the figures' 120 dpi (CSS px are 1/96 in)."""
    from weasyprint import HTML
    from weasyprint.formatting_structure import boxes

    return [box.width / (box.replacement.width * 96 / DPI)
            for page in HTML(filename=str(html)).render().pages for box in _walk(page._page_box)
            if isinstance(box, boxes.ReplacedBox)]


def test_fit_to_print_scales_a_wide_figure_into_a4_and_raises_small_fonts(tmp_path: Path) -> None:
    fig, axes = plt.subplots(1, 5, figsize=(19.0, 3.4), layout="constrained")
    for ax in axes:
        ax.plot([0, 1], [0, 1])
        ax.tick_params(labelsize=5)
        ax.set_title("a title", fontsize=6)
        ax.set_xlabel("a label", fontsize=9)
    fit_to_print(fig)
    fig.savefig(tmp_path / "wide.png", dpi=DPI)
    fig.canvas.draw()  # as saved: ticks made at save time carry the raised size too
    width, height = fig.get_size_inches()
    assert width == pytest.approx(PRINT_WIDTH_IN) and height == pytest.approx(3.4 * PRINT_WIDTH_IN / 19.0)
    sizes = [t.get_fontsize() for t in fig.findobj(matplotlib.text.Text) if t.get_text()]
    sizes += [label.get_fontsize() for ax in axes for label in ax.get_xticklabels() + ax.get_yticklabels()]
    assert min(sizes) == MIN_FONT_PT and max(sizes) == 9  # raised where small, kept where not
    tall, _ = plt.subplots(figsize=(4.0, 12.0))
    fit_to_print(tall)
    assert tall.get_size_inches()[1] == pytest.approx(PRINT_HEIGHT_IN)
    plt.close("all")


def test_the_published_report_is_committed_fits_a4_and_opens_with_every_verdict(tmp_path: Path) -> None:
    claims = [load_claim(path) for path in sorted((REPO / "claims").glob("*.yaml"))
              if (RESULTS / "reduced" / "claims" / path.stem / "stats.json").exists()]
    assert len(claims) >= 7  # the committed results
    html, pdf = render_report(claims, "reduced", RESULTS, tmp_path / "report")
    pages = [page.extract_text() for page in PdfReader(pdf).pages]
    front = " ".join(" ".join(pages[:2]).split())  # the scoreboard, whitespace-normalized
    for claim in claims:
        outcome = json.loads((RESULTS / "reduced" / "claims" / claim.id / "stats.json").read_text())["verdict"]["outcome"]
        assert claim.id in front and outcome in front, (claim.id, outcome)
    assert _table_overflow(html) == []
    scales = _figure_print_scales(html)
    assert len(scales) >= 3 * len(claims) and min(scales) > 0.99, sorted(scales)[:5]
    # The committed report is this one (its PDF differs only in WeasyPrint's creation time and ids).
    published = REPO / "report"
    assert html.read_bytes() == (published / "index.html").read_bytes(), "report/index.html is out of date"
    def files(folder: Path) -> list[Path]:  # not Snakemake's .snakemake_timestamp
        return sorted(p.relative_to(folder.parent) for p in folder.rglob("*") if p.is_file()
                      and not p.name.startswith("."))

    rendered = files(html.parent / "figures")
    assert rendered == files(published / "figures")
    for name in rendered:
        assert (html.parent / name).read_bytes() == (published / name).read_bytes(), f"report/{name} is out of date"
