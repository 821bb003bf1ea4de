"""Rope safety: safety factor over time and minimum tension (compression of axial models).

The safety factor of a rope is its minimum breaking load divided by the largest tension in it
at each instant (EN 81-20 / EN 81-1 require at least 12 for traction drives with three or more
ropes and 16 with two; EN 81-50, formerly EN 81-1 Annex N, gives the required value from the
sheave geometry).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


class RopeSafetyError(ValueError):
    """Rope-safety inputs are invalid (breaking load not positive, bad tension array)."""


def _tension_2d(tension) -> np.ndarray:
    p = np.asarray(tension, dtype=float)
    p = p[:, None] if p.ndim == 1 else p
    if p.ndim != 2 or p.size == 0 or not np.all(np.isfinite(p)):
        raise RopeSafetyError(f"tension must be a finite (nt,) or (nt, ng) array, got shape "
                              f"{np.shape(tension)}")
    return p


def safety_factor(tension, minimum_breaking_load: float) -> np.ndarray:
    """Safety factor of a rope at each instant, ``MBL / max_x P(x, t)``.

    Parameters
    ----------
    tension : array_like
        Tension [N], ``(nt,)`` at one point or ``(nt, ng)`` along the rope.
    minimum_breaking_load : float
        Minimum breaking load of the rope [N], > 0.

    Returns
    -------
    ndarray
        ``(nt,)``; ``inf`` where no point of the rope is in tension.
    """
    mbl = float(minimum_breaking_load)
    if not (math.isfinite(mbl) and mbl > 0.0):
        raise RopeSafetyError(f"minimum breaking load must be > 0 N, got {minimum_breaking_load}")
    top = _tension_2d(tension).max(axis=1)
    with np.errstate(divide="ignore"):
        return np.where(top > 0.0, mbl / np.where(top > 0.0, top, 1.0), np.inf)


@dataclass(frozen=True)
class RopeSafety:
    """Rope safety over a run (times [s], tensions [N], ``grid_index`` into the rope's grid)."""

    factor: np.ndarray
    min_factor: float
    min_factor_time: float
    min_tension: float
    min_tension_time: float
    min_tension_grid_index: int
    compression: bool
    first_compression_time: float | None


def rope_safety(time, tension, minimum_breaking_load: float) -> RopeSafety:
    """Safety factor over time and its minimum; the minimum tension anywhere, and compression.

    Parameters
    ----------
    time : array_like
        Times [s], ``(nt,)``.
    tension : array_like
        Tension [N] ``(nt,)`` or ``(nt, ng)`` (rod: axial force, negative in compression).
    minimum_breaking_load : float
        [N], > 0.

    Returns
    -------
    RopeSafety
        ``compression`` is True when the tension is negative anywhere, at any time;
        ``first_compression_time`` is the first such output time.
    """
    t = np.asarray(time, dtype=float)
    p = _tension_2d(tension)
    if t.shape != (p.shape[0],):
        raise RopeSafetyError(f"time has shape {t.shape}, tension {np.shape(tension)}")
    factor = safety_factor(p, minimum_breaking_load)
    k = int(np.argmin(factor))
    i, j = np.unravel_index(int(np.argmin(p)), p.shape)
    compressed = np.flatnonzero((p < 0.0).any(axis=1))
    return RopeSafety(factor, float(factor[k]), float(t[k]), float(p[i, j]), float(t[i]),
                      int(j), bool(compressed.size), float(t[compressed[0]]) if compressed.size
                      else None)
