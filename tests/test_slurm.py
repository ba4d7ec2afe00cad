"""The pipeline on a real SLURM cluster: a one-node cluster on loopback (tests/slurm/start.sh), the smoke budget of
a real claim through `--executor slurm` with profiles/slurm, and the same statistics as a local run, to the byte."""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from pathlib import Path

import pytest

from harness.spec.claims import load_claim
from harness.spec.runs import expand_runs
from tests.conftest import REPO
from tests.projects import make_project, run_snakemake

# One claim of 4 cheap runs (seconds each): the SLURM plumbing, not training, is under test; the claim with the
# most runs at the smoke budget (s2ac-entropy-estimate, 16) made this the suite's fourth-slowest test.
CLAIMS = ("lsp-tabular-lemma",)
SLURM_SCRIPTS = REPO / "tests" / "slurm"

pytestmark = pytest.mark.skipif(
    not all(shutil.which(tool) for tool in ("slurmctld", "slurmd", "munged", "sbatch"))
    or not hasattr(os, "geteuid") or os.geteuid() != 0
    or shutil.which("snakemake") is None,
    reason="needs root and Debian's slurm-wlm + munge (.ci/run installs them)",
)


@pytest.fixture
def slurm_cluster(tmp_path: Path):
    state = tmp_path / "slurm"
    started = subprocess.run(["bash", str(SLURM_SCRIPTS / "start.sh"), str(state)], text=True,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=120)
    try:
        assert started.returncode == 0, started.stdout
        yield state / "slurm.conf"
    finally:
        pids = (state / "started.pids").read_text().split() if (state / "started.pids").exists() else []
        subprocess.run(["bash", str(SLURM_SCRIPTS / "stop.sh"), str(state)], timeout=60)
        for pid in pids:  # stopped, by the PIDs it started
            assert not Path(f"/proc/{pid}").exists() or "zombie" in Path(f"/proc/{pid}/status").read_text().lower()


def _stats(project: Path) -> dict[str, bytes]:
    return {claim: (project / "results" / "smoke" / "claims" / claim / "stats.json").read_bytes() for claim in CLAIMS}


def test_smoke_pipeline_through_slurm_matches_a_local_run(tmp_path: Path, slurm_cluster: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    claim_files = [REPO / "claims" / f"{claim}.yaml" for claim in CLAIMS]
    config = ["--config", "budget=smoke", "claims=" + ",".join(CLAIMS)]

    local = make_project(tmp_path / "local", claim_files)
    done = run_snakemake(local, "--cores", "2", *config)
    assert done.returncode == 0, done.stdout[-4000:]

    monkeypatch.setenv("SLURM_CONF", str(slurm_cluster))
    on_slurm = make_project(tmp_path / "on-slurm", claim_files)
    started = time.monotonic()
    done = run_snakemake(on_slurm, "--profile", "profiles/slurm", *config,
                         "--slurm-no-account", "--slurm-status-command", "squeue",
                         "--slurm-init-seconds-before-status-checks", "1", "--seconds-between-status-checks", "2",
                         "--latency-wait", "5")
    seconds = time.monotonic() - started
    assert done.returncode == 0, done.stdout[-4000:]
    print(f"smoke pipeline of {len(CLAIMS)} claims through SLURM: {seconds:.0f} s")

    submitted = done.stdout.count("has been submitted with SLURM jobid")
    runs = sum(len(expand_runs(load_claim(path), "smoke")) for path in claim_files)
    assert submitted == runs == 4, done.stdout[-4000:]  # every run was a SLURM job; aggregate/report ran locally
    assert (on_slurm / "report" / "smoke" / "index.html").exists()
    assert _stats(on_slurm) == _stats(local)
