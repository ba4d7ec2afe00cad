"""The one place that turns a run's seed into seeds for every random source, and pins threads."""

from __future__ import annotations

import random
import zlib

import numpy as np


def derive_seed(seed: int, label: str, *indices: int) -> int:
    """A 32-bit seed for one named purpose of a run (e.g. `derive_seed(3, "eval", k, episode)`).

    Stable across platforms and Python versions (crc32 of the label, not `hash`), and independent streams for
    different labels/indices, so adding an evaluation never shifts the training stream.
    """
    sequence = np.random.SeedSequence(entropy=seed, spawn_key=(zlib.crc32(label.encode()), *indices))
    return int(sequence.generate_state(1, dtype=np.uint32)[0])


def seed_everything(seed: int) -> None:
    """Seed Python's, NumPy's global and torch's generators (libraries such as SB3 draw from them)."""
    import torch

    random.seed(derive_seed(seed, "python"))
    np.random.seed(derive_seed(seed, "numpy-global"))
    torch.manual_seed(derive_seed(seed, "torch"))


MATMUL_PRECISIONS = ("highest", "high", "medium")
"""torch.set_float32_matmul_precision: 'highest' is full fp32 (the default); 'high' allows TF32 on GPUs; 'medium'
allows bf16 (on CPUs with AMX / AVX512-BF16): faster, less exact, a recorded run option, never a default."""


def configure_torch(threads: int, device: str = "cpu", matmul_precision: str = "highest") -> None:
    """One intra-op thread per run by default: two one-thread jobs side by side beat one two-thread job."""
    import torch

    torch.set_num_threads(threads)
    torch.set_float32_matmul_precision(matmul_precision)
    if device != "cpu":
        # GPU kernels (scatter/index_add backward, ...) are nondeterministic unless asked; this makes the ones that
        # can be deterministic so, and warns about the rest. Not on CPU: its kernels are deterministic already (the
        # byte-identical rerun tests check it), and the call imports torch._inductor, 1.2 s of every job's start-up.
        torch.use_deterministic_algorithms(True, warn_only=True)
