"""Behaviour guard: sha256 of what seed 0 of every claim's every condition writes at the smoke budget.

    python -m tests.smoke_run_hashes            # print them (JSON)
    python -m tests.smoke_run_hashes --record   # write tests/smoke_run_hashes.json

A refactoring that must not change behaviour leaves every hash as recorded (tests/test_smoke_run_hashes.py,
`pytest -m slow`, ~6 min on one core). The files are the ones a run's results are read from: curve.csv,
summary.json and the algorithm's tables; not manifest.json and timing.csv (host and wall time), nor
diagnostics.csv (added after the hashes were first recorded; tests/test_diagnostics.py checks what it holds). The hashes are
of one machine's floating point: another CPU may round differently, so record them where you compare them.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import tempfile
from pathlib import Path

from harness.spec.claims import load_claims
from harness.run.diagnostics import DIAGNOSTICS_FILE
from harness.spec.run_files import CHECKSUM_FILE, MANIFEST_FILE, TIMING_FILE
from harness.run.runner import run_one
from harness.spec.runs import data_run, expand_runs

RECORD = Path(__file__).with_name("smoke_run_hashes.json")
NOT_HASHED = {MANIFEST_FILE, TIMING_FILE, CHECKSUM_FILE, DIAGNOSTICS_FILE, ".snakemake_timestamp"}
CLAIMS = Path(__file__).resolve().parent.parent / "claims"


def smoke_run_hashes(results: Path) -> dict[str, dict[str, str]]:
    hashes: dict[str, dict[str, str]] = {}
    for claim in load_claims(CLAIMS).values():
        for spec in expand_runs(claim, "smoke"):
            if spec.seed != 0:
                continue
            source = data_run(claim, spec)
            if source is not None:
                run_one(claim, source, results)
            folder = run_one(claim, spec, results)
            hashes[f"{spec.claim}/{spec.condition}/{spec.task}"] = {
                p.name: hashlib.sha256(p.read_bytes()).hexdigest()
                for p in sorted(folder.iterdir())
                if p.is_file() and p.name not in NOT_HASHED and p.suffix != ".pt"
            }
    return hashes


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--record", action="store_true", help=f"write {RECORD.name}")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as results:
        hashes = smoke_run_hashes(Path(results))
    text = json.dumps(hashes, indent=1, sort_keys=True) + "\n"
    if args.record:
        RECORD.write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
