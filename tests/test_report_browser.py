"""The HTML report in a real browser (headless Chromium): every image loads, one summary row per claim,
claim text is escaped. A screenshot is saved under results/."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from harness.spec.claims import load_claim
from harness.report.figures import read_figure_index
from harness.report.render import render_report
from tests.conftest import REPO, aggregate_and_draw, write_claim
from harness.run.synthetic import write_synthetic_runs as fake_runs

CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def _chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        if path := shutil.which(name):
            return path
    pytest.skip("no Chromium on PATH (Debian: apt-get install chromium; .ci/run installs it)")


def test_report_loads_in_chromium(tmp_path: Path, claim_data: dict) -> None:
    playwright = pytest.importorskip("playwright.sync_api", reason="playwright is in the [test] extra")
    executable = _chromium()
    claims = []
    for claim_id, title in (("tiny", "<script>window.injected = 1</script> tiny"), ("second", "Second claim")):
        claims.append(load_claim(write_claim(tmp_path / "claims", {**claim_data, "id": claim_id, "title": title})))
        fake_runs(claims[-1], "reduced", tmp_path / "results", lambda c, s: (900 if c == "sac" else 100) + 10 * s)
        aggregate_and_draw(claims[-1], "reduced", tmp_path / "results")
    html, _ = render_report(claims, "reduced", tmp_path / "results", tmp_path / "report")

    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        page.goto(html.as_uri(), wait_until="load")
        images = page.evaluate("Array.from(document.images).map(i => [i.src, i.complete && i.naturalWidth > 0])")
        rows = page.locator("#summary tbody tr").count()
        injected = page.evaluate("window.injected === undefined")
        heading = page.locator("section#tiny h2").inner_text()
        screenshot = REPO / "results" / "report-screenshot.png"
        screenshot.parent.mkdir(exist_ok=True)
        page.screenshot(path=str(screenshot), full_page=True)
        browser.close()
    expected = sum(len(read_figure_index(tmp_path / "results" / "reduced" / "claims" / c.id / "figures")) for c in claims)
    assert expected >= 8 and len(images) == expected, images  # every indexed figure is on the page
    assert all(loaded for _, loaded in images), [src for src, loaded in images if not loaded]
    assert rows == 2
    assert injected, "a claim title was executed as script"
    assert heading.startswith("<script>window.injected = 1</script> tiny")
    assert screenshot.stat().st_size > 10_000
