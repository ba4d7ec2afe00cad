"""Docs whose numbers cannot go stale: docs/claims.md's verdict table is what the committed results render to
(`harness docs` regenerates it)."""

from __future__ import annotations

from pathlib import Path

from harness.claims import claim_paths
from harness.report.glance import GLANCE_BEGIN, GLANCE_END, glance_table
from harness.stats_file import read_stats

REPO = Path(__file__).parent.parent


def test_the_committed_verdict_table_is_what_the_committed_results_render_to() -> None:
    stats = [read_stats(path) for claim in claim_paths(REPO / "claims")
             if (path := REPO / "results" / "reduced" / "claims" / claim.stem / "stats.json").exists()]
    doc = (REPO / "docs" / "claims.md").read_text(encoding="utf-8")
    start, end = doc.index(GLANCE_BEGIN), doc.index(GLANCE_END) + len(GLANCE_END)
    assert doc[start:end] + "\n" == glance_table(stats), (
        "docs/claims.md's verdict table is stale: regenerate it with `harness docs`")
    assert len(stats) == len(claim_paths(REPO / "claims"))
