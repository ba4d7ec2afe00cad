"""A throwaway project folder for tests that run Snakemake itself: the repository's Snakefile and profiles, a
claims/ folder of the test's choosing, and nothing else (results/ and report/ appear there, never in the repo)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from tests.conftest import REPO


def make_project(folder: Path, claim_files: list[Path]) -> Path:
    folder.mkdir(parents=True)
    shutil.copy(REPO / "Snakefile", folder / "Snakefile")
    shutil.copytree(REPO / "profiles", folder / "profiles")
    (folder / "claims").mkdir()
    for path in claim_files:
        shutil.copy(path, folder / "claims" / path.name)
    return folder


def snakemake_command(*arguments: str) -> list[str]:
    return [sys.executable, "-m", "snakemake", *arguments]


def project_env() -> dict[str, str]:
    """Jobs import this checkout's harness (not whatever else is installed), one thread each."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH")]))
    return env


def run_snakemake(project: Path, *arguments: str, timeout: float = 900) -> subprocess.CompletedProcess:
    return subprocess.run(snakemake_command(*arguments), cwd=project, env=project_env(), text=True,
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
