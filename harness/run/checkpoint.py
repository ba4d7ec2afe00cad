"""Checkpoint files with a SHA-256 sidecar: written atomically, verified before anything is resumed from them."""

from __future__ import annotations

import hashlib
import io
import logging
from pathlib import Path
from typing import Any

import torch

from harness.spec.run_files import write_bytes_atomic, write_text_atomic

log = logging.getLogger(__name__)


def _sidecar(path: Path) -> Path:
    return path.with_name(path.name + ".sha256")


def write_torch_file(path: Path, state: Any) -> str:
    """torch.save, written atomically (write_bytes_atomic); returns the SHA-256."""
    buffer = io.BytesIO()
    torch.save(state, buffer)
    payload = buffer.getvalue()
    write_bytes_atomic(path, payload)
    return hashlib.sha256(payload).hexdigest()


def save_checkpoint(path: Path, state: dict[str, Any]) -> None:
    """write_torch_file, then the sidecar. A crash leaves the old pair or no valid pair."""
    sidecar = _sidecar(path)
    # Remove the old sidecar first: a checkpoint without a matching sidecar is never trusted.
    sidecar.unlink(missing_ok=True)
    digest = write_torch_file(path, state)
    write_text_atomic(sidecar, f"{digest}  {path.name}\n")


def load_checkpoint(path: Path) -> dict[str, Any] | None:
    """The saved state, or None when there is none or it fails its checksum (logged; the files are removed)."""
    sidecar = _sidecar(path)
    if not path.exists():
        return None
    try:
        expected = sidecar.read_text().split()[0]
        payload = path.read_bytes()
    except (OSError, IndexError):
        log.warning("checkpoint %s has no readable checksum sidecar: ignoring it and starting from scratch", path)
        remove_checkpoint(path)
        return None
    actual = hashlib.sha256(payload).hexdigest()
    if actual != expected:
        log.warning("checkpoint %s is corrupt (sha256 %s, sidecar says %s): starting from scratch",
                    path, actual[:12], expected[:12])
        remove_checkpoint(path)
        return None
    return torch.load(io.BytesIO(payload), weights_only=False)


def remove_checkpoint(path: Path) -> None:
    path.unlink(missing_ok=True)
    _sidecar(path).unlink(missing_ok=True)
