"""Docs whose numbers cannot go stale. Every number or verdict that README.md and docs/*.md take from the results
sits in a generated block,

    <!-- BEGIN GENERATED KIND [claim-id ...] (harness docs) -->
    ...
    <!-- END GENERATED KIND -->

whose body is rendered from the claim files and the committed results (stats.json, provenance.json,
results/bench/bench.json). `harness docs` rewrites every block of every doc; tests/test_docs_current.py fails
where a committed doc differs from what the committed results render to. Writing prose around a block is free;
a number copied by hand outside one is what the test's lint refuses. No torch."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any, Callable

from harness.spec.runs import PROVENANCE_FILE, STATS_FILE, claim_dir
from harness.report.bench_text import BENCH_FILE
from harness.spec.claims import claim_paths, load_claim
from harness.report import glance
from harness.report.code_layout import layout_table
from harness.analysis.stats_file import read_stats

BLOCK = re.compile(r"<!-- BEGIN GENERATED (?P<kind>[A-Z]+)(?P<args>(?: [a-z0-9-]+)*) \(harness docs\) -->\n"
                   r"(?P<body>.*?)<!-- END GENERATED (?P=kind) -->", re.S)
DOCS = ("README.md", "docs/*.md")
"""The docs, relative to the project root, whose blocks `harness docs` renders."""

class DocBlockError(ValueError):
    """A doc's block that cannot be rendered: an unknown kind, a missing argument, a claim that does not exist."""


def _bench_block(published: glance.Published, doc: Path) -> str:
    from harness.report.bench_text import markdown

    if published.bench is None:
        return "No `harness bench` measurement is committed (`results/bench/bench.json`)."
    title, *rest = markdown(published.bench).rstrip("\n").split("\n")
    return f"**{title.lstrip('# ')}**\n" + "\n".join(rest)


# kind -> (renderer, whether it takes claim ids)
RENDERERS: dict[str, tuple[Callable[..., str], bool]] = {
    "VERDICTS": (glance.verdicts_table, False),
    "CLAIMS": (glance.claims_table, False),
    "MEASURED": (glance.measured_table, False),
    "RESULTS": (glance.results_list, True),
    "COSTS": (glance.costs_table, False),
    "TOTALCOST": (glance.total_cost_sentence, False),
    "BENCH": (_bench_block, False),
    "LAYOUT": (layout_table, False),
}


def _read_json(path: Path) -> dict[str, Any]:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as error:
        raise DocBlockError(f"{path}: cannot be read as JSON ({error})") from None


def load_published(claims: Path | str, results: Path | str, budget: str) -> glance.Published:
    """The claim files and their committed results at `budget`; a stale or broken stats.json stops it (read_stats
    says which): a doc must not silently lose a claim."""
    loaded = [load_claim(path) for path in claim_paths(claims)]
    stats, provenance = {}, {}
    for claim in loaded:
        folder = claim_dir(Path(results), budget, claim.id)
        if (folder / STATS_FILE).exists():
            stats[claim.id] = read_stats(folder / STATS_FILE)
        if (folder / PROVENANCE_FILE).exists():
            provenance[claim.id] = _read_json(folder / PROVENANCE_FILE)
    bench_path = Path(results) / "bench" / BENCH_FILE  # `harness bench`'s default output folder
    return glance.Published(claims=loaded, budget=budget, stats=stats, provenance=provenance,
                            bench=_read_json(bench_path) if bench_path.exists() else None)


def render_doc(text: str, published: glance.Published, doc: Path) -> str:
    """`text` with every generated block's body rendered anew; `doc` is its path relative to the project root."""
    def render(match: re.Match[str]) -> str:
        kind, args = match.group("kind"), match.group("args").split()
        if kind not in RENDERERS:
            raise DocBlockError(f"{doc}: unknown generated block {kind!r} (known: {', '.join(sorted(RENDERERS))})")
        renderer, takes_claims = RENDERERS[kind]
        if takes_claims != bool(args):
            raise DocBlockError(f"{doc}: block {kind} " + ("names the claims it lists" if takes_claims else
                                                           "takes no arguments"))
        known = {c.id for c in published.claims}
        if unknown := [a for a in args if a not in known]:
            raise DocBlockError(f"{doc}: block {kind} names {', '.join(unknown)}, not a claim in claims/")
        body = renderer(published, doc, args) if takes_claims else renderer(published, doc)
        begin = match.group(0).split("\n", 1)[0]
        return f"{begin}\n\n{body}\n\n<!-- END GENERATED {kind} -->"

    return BLOCK.sub(render, text)


def doc_paths(root: Path) -> list[Path]:
    """The docs with generated blocks may live in, relative to `root`."""
    found = [path.relative_to(root) for pattern in DOCS for path in sorted(root.glob(pattern))]
    return list(dict.fromkeys(found))


def stale_docs(root: Path, published: glance.Published) -> list[Path]:
    """The docs under `root` whose committed text differs from what `published` renders to."""
    return [doc for doc in doc_paths(root)
            if render_doc((root / doc).read_text(encoding="utf-8"), published, doc)
            != (root / doc).read_text(encoding="utf-8")]


def write_docs(root: Path, published: glance.Published) -> list[Path]:
    """Render every doc's blocks under `root` (all docs first, so a bad block writes nothing); the docs changed."""
    rendered = {doc: render_doc((root / doc).read_text(encoding="utf-8"), published, doc) for doc in doc_paths(root)}
    changed = [doc for doc, text in rendered.items() if text != (root / doc).read_text(encoding="utf-8")]
    for doc in changed:
        (root / doc).write_text(rendered[doc], encoding="utf-8")
    return changed


def blocks_of(text: str) -> list[tuple[int, int]]:
    """The (start, end) character spans of the generated blocks in `text`."""
    return [match.span() for match in BLOCK.finditer(text)]
