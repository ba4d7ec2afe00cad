"""Behaviour unchanged: every claim's seed-0 smoke runs write what tests/smoke_run_hashes.json recorded."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.smoke_run_hashes import RECORD, smoke_run_hashes


@pytest.mark.slow
def test_every_smoke_run_writes_the_recorded_bytes(tmp_path: Path) -> None:
    recorded = json.loads(RECORD.read_text(encoding="utf-8"))
    now = smoke_run_hashes(tmp_path)
    assert sorted(now) == sorted(recorded)
    changed = {run: sorted(name for name in set(now[run]) | set(recorded[run])
                           if now[run].get(name) != recorded[run].get(name)) for run in now}
    assert {run: names for run, names in changed.items() if names} == {}
