"""The figures stage: one claim's figures drawn from its stats.json, skipped where nothing it reads has changed.

Aggregation writes numbers only (stats.json); this stage reads them, and from the claim only the order it lists
its conditions, tasks, scalars and pairs in (stats.json's keys are sorted; a figure draws its arms and panels in
the claim's order). Its digest covers stats.json's bytes, that order, the source of every module the figures and
this stage can import (CODE_ROOTS's closure, harness/analysis/code_closure.py) and the drawing libraries'
versions. Editing a figure re-draws that kind's figures and re-aggregates nothing. The digest and the code files it covers, by name, are written last, to
figures/provenance.json: a folder without it is unfinished.
"""

from __future__ import annotations

import json
import logging
import os
from pathlib import Path

from typing import TYPE_CHECKING

from harness.analysis.code_closure import InputsDigest, code_closure, package_version
from harness.spec.claims import Claim
from harness.spec.run_files import RunOutputError, dumps_json, write_text_atomic
from harness.spec.runs import FIGURES_DIR, STATS_FILE, claim_dir
from harness.spec.tasks import task_slug

if TYPE_CHECKING:  # the stats model (pydantic, scipy underneath) is imported only to draw
    from harness.analysis.stats_file import StatsFile

log = logging.getLogger("harness.report.figures")
CODE_ROOTS = ("harness.report.figures", "harness.report.figure_stage")
"""The figures package and this stage (it orders what is drawn); their import closure is the stage's code."""
DRAWING_PACKAGES = ("matplotlib", "seaborn", "numpy")
FIGURES_PROVENANCE = "provenance.json"


def claim_order(claim: Claim, budget: str) -> list[str]:
    """The names stats.json keys its sections by, in the order the claim gives them."""
    tasks = claim.tasks_for(budget)
    conditions = list(claim.experiment.conditions)
    scalars = [s for c in conditions for t in tasks for s in claim.scalars_of(c, t)]
    tables = [spec.name for c in conditions for t in tasks for spec in claim.tables_of(c, t)]
    pairs = [f"{x}.{y}" for x, y in claim.pairs()]
    return list(dict.fromkeys([*conditions, *tasks, *map(task_slug, tasks), *scalars, *tables, *pairs]))


def in_claim_order(stats: StatsFile, order: list[str]) -> StatsFile:
    """The stats with every mapping whose keys the claim orders (conditions, tasks, ...) in that order; other
    mappings keep stats.json's sorted order."""
    rank = {name: i for i, name in enumerate(order)}

    def reorder(value: object) -> object:
        if isinstance(value, dict):
            items = [(key, reorder(item)) for key, item in value.items()]
            if items and all(key in rank for key, _ in items):
                items.sort(key=lambda pair: rank[pair[0]])
            return dict(items)
        if isinstance(value, list):
            return [reorder(item) for item in value]
        return value

    return type(stats).model_validate(reorder(stats.model_dump(mode="python")))


def figures_digest(stats_path: Path, order: list[str]) -> tuple[str, list[str]]:
    """(sha256 over the stage's inputs, the code files it covers by name)."""
    digest = InputsDigest()
    digest.part("stats", stats_path.read_bytes())
    digest.part("order", json.dumps(order).encode())
    names = digest.sources(code_closure(CODE_ROOTS))
    digest.versions({package: package_version(package) for package in DRAWING_PACKAGES})
    return digest.hexdigest(), names


def _recorded_digest(folder: Path) -> str | None:
    try:
        return json.loads((folder / FIGURES_PROVENANCE).read_text(encoding="utf-8")).get("inputs_digest")
    except (OSError, ValueError):
        return None


def draw_figures(claim: Claim, budget: str, results: Path | str, force: bool = False) -> Path:
    """Draw the claim's figures into results/<budget>/claims/<id>/figures/; kept (their times renewed) where the
    last drawing recorded the same inputs digest. A missing stats.json is a RunOutputError naming it."""
    claim_id = claim.id
    out = claim_dir(results, budget, claim_id)
    folder = out / FIGURES_DIR
    if not (out / STATS_FILE).is_file():
        raise RunOutputError(f"{out / STATS_FILE}: missing (aggregate first: harness aggregate --claim {claim_id} "
                             f"--budget {budget})")
    order = claim_order(claim, budget)
    digest, names = figures_digest(out / STATS_FILE, order)
    if not force and _recorded_digest(folder) == digest:
        for path in folder.iterdir():
            os.utime(path)  # Snakemake judges by times: the kept figures are as new as a redraw's
        os.utime(folder)
        log.info("claim %s (%s): figures' inputs unchanged (digest %s), figures kept", claim_id, budget, digest[:12])
        return folder
    # Only now: a job whose figures are kept (a fresh clone's every one) pays for none of matplotlib, scipy or
    # pydantic's stats model.
    from harness.analysis.stats_file import read_stats
    from harness.report.figures import UnknownKind, draw_claim_figures, figures_of

    try:
        figures_of(claim.experiment.kind)
    except UnknownKind as error:  # a kind registered without its figures: one line, as any bad input
        raise RunOutputError(str(error)) from None
    (folder / FIGURES_PROVENANCE).unlink(missing_ok=True)  # none while the figures change
    figures = draw_claim_figures(in_claim_order(read_stats(out / STATS_FILE), order), folder)
    write_text_atomic(folder / FIGURES_PROVENANCE, dumps_json({"inputs_digest": digest, "code_files": names}))
    log.info("claim %s (%s): %d figure(s) drawn", claim_id, budget, len(figures))
    return folder
