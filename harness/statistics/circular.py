"""Circular statistics of movement headings (the skill-diversity claim: the LSP report, Sec. 4.1, Figs. 4-5).

Headings are angles of displacement vectors. R-bar = |mean of e^{i theta}| is 1 when every heading is the same
and about sqrt(pi / 4N) for N uniform headings; the Rayleigh test asks whether headings are uniform.
"""

from __future__ import annotations

import math

import numpy as np

SECTORS = 8


def mean_resultant_length(angles: np.ndarray) -> float:
    if len(angles) == 0:
        return 0.0
    return float(np.abs(np.mean(np.exp(1j * np.asarray(angles)))))


def rayleigh_p(n: int, r_bar: float) -> float:
    """P-value of the Rayleigh test of uniformity, Z = n R-bar^2 (Zar, Biostatistical Analysis, Eq. 27.4:
    p = exp(sqrt(1 + 4n + 4(n^2 - R^2)) - (1 + 2n)) with R = n R-bar), accurate for n >= 10 and clipped to [0, 1]."""
    if n == 0:
        return 1.0
    resultant = n * r_bar
    p = math.exp(math.sqrt(1 + 4 * n + 4 * (n * n - resultant * resultant)) - (1 + 2 * n))
    return min(1.0, max(0.0, p))


def sector_entropy(angles: np.ndarray, sectors: int = SECTORS) -> float:
    """Entropy of the headings' histogram over `sectors` equal sectors, divided by log(sectors): 0 = one sector."""
    if len(angles) == 0:
        return 0.0
    index = np.floor(np.mod(angles, 2 * np.pi) / (2 * np.pi / sectors)).astype(int) % sectors
    p = np.bincount(index, minlength=sectors) / len(angles)
    p = p[p > 0]
    return float(-(p * np.log(p)).sum() / math.log(sectors)) + 0.0


def heading_statistics(displacements: np.ndarray, min_distance: float = 1.0) -> dict[str, float]:
    """Statistics of (N, 2) displacements; those shorter than `min_distance` have no meaningful heading and are
    dropped (their share is reported). R-bar_w = |sum of displacements| / sum of their lengths weighs far runs."""
    displacements = np.asarray(displacements, dtype=float).reshape(-1, 2)
    distance = np.linalg.norm(displacements, axis=1)
    moved = displacements[distance >= min_distance]
    angles = np.arctan2(moved[:, 1], moved[:, 0])
    n = len(angles)
    r_bar = mean_resultant_length(angles)
    total = float(distance.sum())
    return {
        "rollouts": float(len(displacements)),
        "moved_fraction": float(n / len(displacements)) if len(displacements) else 0.0,
        "mean_distance": float(distance.mean()) if len(distance) else 0.0,
        "mean_resultant_length": r_bar,
        # R-bar = 0 has no finite s.d.; 1e-12 keeps it a (large, finite) number for JSON.
        "circular_std": float(math.sqrt(-2 * math.log(min(max(r_bar, 1e-12), 1.0)))),  # rounding: R-bar > 1
        "rayleigh_z": n * r_bar * r_bar,
        "rayleigh_p": rayleigh_p(n, r_bar),
        "sector_entropy": sector_entropy(angles),
        "weighted_resultant_length": float(np.linalg.norm(displacements.sum(axis=0)) / total) if total > 0 else 0.0,
        "mean_heading": float(np.angle(np.mean(np.exp(1j * angles)))) if n else 0.0,
    }
