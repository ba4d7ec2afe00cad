"""The report of the committed reduced-budget results on A4: the scoreboard names every claim and its verdict on
the first pages, and no table is wider than the page."""

from __future__ import annotations

import json
from pathlib import Path

from pypdf import PdfReader

from harness.claims import load_claim
from harness.report.render import render_report
from tests.conftest import REPO

RESULTS = REPO / "results"


def _table_overflow(pdf_source: Path) -> list[str]:
    """Tables whose border box reaches beyond the page's content box (WeasyPrint's layout: `_page_box` is not
    public API, but it is the layout the PDF was drawn from)."""
    from weasyprint import HTML
    from weasyprint.formatting_structure import boxes

    def walk(box):  # type: ignore[no-untyped-def]
        yield box
        for child in getattr(box, "children", None) or []:
            yield from walk(child)

    wide = []
    for number, page in enumerate(HTML(filename=str(pdf_source)).render().pages, start=1):
        right = page._page_box.margin_left + page._page_box.width
        for box in walk(page._page_box):
            if isinstance(box, boxes.TableBox) and box.position_x + box.border_width() > right + 0.5:
                wide.append(f"page {number}: a table {box.border_width():.0f} pt wide")
    return wide


def test_the_published_report_fits_a4_and_opens_with_every_verdict(tmp_path: Path) -> None:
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
