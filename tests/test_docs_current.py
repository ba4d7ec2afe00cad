"""Docs whose numbers cannot go stale: every generated block of README.md and docs/*.md is what the committed
results render to (`harness docs` regenerates them), and outside the blocks no doc prints a verdict or an
interval by hand."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from harness.spec.claims import claim_paths, load_claim
from harness.report.doc_blocks import blocks_of, doc_paths, load_published, render_doc, stale_docs
from harness.report.summary import measured_lines

REPO = Path(__file__).parent.parent

# A verdict in bold or a "point [low, high]" interval, the shapes a number copied from a stats.json takes.
HAND_COPIED = re.compile(r"\*\*(supported|contradicted|inconclusive|not judged)\*\*|\d%? \[[−+-]?\d[^\]\n]*, [−+-]?\d")


@pytest.fixture(scope="module")
def published():
    return load_published(REPO / "claims", REPO / "results", "reduced")


def test_every_generated_block_is_what_the_committed_results_render_to(published) -> None:
    assert stale_docs(REPO, published) == [], "regenerate the docs' blocks with `harness docs`"
    with_blocks = {str(doc) for doc in doc_paths(REPO) if blocks_of((REPO / doc).read_text(encoding="utf-8"))}
    assert {"README.md", "docs/claims.md", "docs/s2ac.md", "docs/vaml.md", "docs/lsp.md",
            "docs/benchmark.md"} <= with_blocks
    assert len(published.stats) == len(claim_paths(REPO / "claims"))


@pytest.mark.parametrize("doc", [str(d) for d in doc_paths(REPO)])
def test_no_doc_prints_a_verdict_or_an_interval_outside_its_generated_blocks(doc: str) -> None:
    text = (REPO / doc).read_text(encoding="utf-8")
    for start, end in reversed(blocks_of(text)):
        text = text[:start] + text[end:]
    found = [match.group(0) for match in HAND_COPIED.finditer(text)]
    assert found == [], f"{doc}: {found} looks copied from the results: put it in a generated block"


def test_the_lint_catches_what_it_is_for() -> None:
    assert HAND_COPIED.search("SVGD 6.03 [5.59, 6.46] nats") and HAND_COPIED.search("P = **contradicted**")
    assert HAND_COPIED.search("−6.5% [−8.5, −4.5]")
    assert not HAND_COPIED.search("h ∈ {32, 128, 512}; soft bounds [−20, 2] of the log std")


def _project(tmp_path: Path, claims_dir: Path, blocks: str) -> Path:
    from harness.analysis.aggregate import aggregate_claim
    from harness.run.synthetic import write_synthetic_runs

    root = tmp_path / "project"
    (root / "docs").mkdir(parents=True)
    (root / "claims").mkdir()
    (root / "claims" / "tiny.yaml").write_text((claims_dir / "tiny.yaml").read_text())
    claim = load_claim(root / "claims" / "tiny.yaml")
    write_synthetic_runs(claim, "smoke", root / "results", lambda c, s: 1.0 + s)
    aggregate_claim(claim, "smoke", root / "results")
    (root / "README.md").write_text("# x\n<!-- BEGIN GENERATED CLAIMS (harness docs) -->\n| stale |\n"
                                    "<!-- END GENERATED CLAIMS -->\nmore\n")
    (root / "docs" / "claims.md").write_text(f"intro\n{blocks}outro\n")
    return root


def _docs(root: Path) -> list[str]:
    return ["docs", "--budget", "smoke", "--root", str(root), "--claims", str(root / "claims"),
            "--results", str(root / "results")]


def test_harness_docs_rewrites_every_block_from_the_claims_and_results(claims_dir: Path, tmp_path: Path) -> None:
    from harness.cli import main
    from harness.analysis.stats_file import read_stats

    root = _project(tmp_path, claims_dir, "<!-- BEGIN GENERATED VERDICTS (harness docs) -->\nold\n"
                    "<!-- END GENERATED VERDICTS -->\nmiddle\n<!-- BEGIN GENERATED RESULTS tiny (harness docs) -->\n"
                    "<!-- END GENERATED RESULTS -->\n")
    assert main(_docs(root)) == 0
    stats = read_stats(root / "results" / "smoke" / "claims" / "tiny" / "stats.json")
    outcome = stats.verdict.outcome
    doc = (root / "docs" / "claims.md").read_text()
    assert f"| `tiny` | {outcome} |" in doc and "\nold\n" not in doc and doc.endswith("outro\n")
    assert "- [`tiny`](../claims/tiny.yaml) (" in doc and f"**{outcome}**" in doc  # linked from docs/
    for line in measured_lines(stats):
        assert f"  - {line.replace(chr(0x200b), '')}" in doc
    readme = (root / "README.md").read_text()
    assert "| stale |" not in readme and readme.endswith("more\n")
    assert "| [`tiny`](claims/tiny.yaml) |" in readme  # linked from the top
    published = load_published(root / "claims", root / "results", "smoke")
    assert stale_docs(root, published) == []
    assert render_doc(doc, published, Path("docs/claims.md")) == doc  # rendering is idempotent


@pytest.mark.parametrize("block, message", [
    ("<!-- BEGIN GENERATED NOSUCH (harness docs) -->\n<!-- END GENERATED NOSUCH -->\n", "unknown generated block"),
    ("<!-- BEGIN GENERATED RESULTS (harness docs) -->\n<!-- END GENERATED RESULTS -->\n", "names the claims"),
    ("<!-- BEGIN GENERATED RESULTS nosuch (harness docs) -->\n<!-- END GENERATED RESULTS -->\n", "not a claim"),
    ("<!-- BEGIN GENERATED COSTS tiny (harness docs) -->\n<!-- END GENERATED COSTS -->\n", "takes no arguments"),
])
def test_a_bad_block_gets_one_line_exit_2_and_no_doc_is_written(claims_dir: Path, tmp_path: Path, capsys,
                                                                   block: str, message: str) -> None:
    from harness.cli import main

    root = _project(tmp_path, claims_dir, block)
    before = {doc: (root / doc).read_text() for doc in ("README.md", "docs/claims.md")}
    assert main(_docs(root)) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith("docs/claims.md: ") and message in error and "\n" not in error
    assert {doc: (root / doc).read_text() for doc in before} == before  # the stale README was not rewritten either


def test_an_unreadable_committed_file_gets_one_line_exit_2(claims_dir: Path, tmp_path: Path, capsys) -> None:
    from harness.cli import main

    root = _project(tmp_path, claims_dir, "")
    provenance = root / "results/smoke/claims/tiny/provenance.json"
    provenance.write_text("{not json")
    before = (root / "README.md").read_text()
    assert main(_docs(root)) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith(f"{provenance}: cannot be read as JSON") and "\n" not in error
    assert (root / "README.md").read_text() == before
