"""Output times and the configuration check over a run (numpy only: what ``sdsm validate``
needs without the integrators)."""
from __future__ import annotations

import math

import numpy as np

from sdsm.errors import CaseError

MAX_OUTPUT_TIMES = 2**32
"""More output times than any memory holds: refused here whatever the caller
(:func:`sdsm.case.budget.check_budget` refuses far fewer, by ``output.max_bytes``)."""


def output_times(t0: float, t1: float, step: float) -> np.ndarray:
    """``t0, t0 + step, ...`` up to and including ``t1`` (the last sample is ``t1``)."""
    ratio = (t1 - t0) / step
    if not ratio < MAX_OUTPUT_TIMES:  # also inf and NaN
        raise CaseError(f"{ratio:.3g} output times from {t0:g} s to {t1:g} s, more than "
                        f"{MAX_OUTPUT_TIMES}; coarsen solver.output_step",
                        key=("solver", "output_step"))
    n = int(math.floor(ratio + 1e-9))
    times = t0 + step * np.arange(n + 1)
    return times if np.isclose(times[-1], t1, rtol=0, atol=1e-9 * step) else np.append(times, t1)


def check_configuration(model, times: np.ndarray) -> None:
    """Lengths positive and strings taut at ``times`` and at every law breakpoint (before any
    integration; raises :class:`PhysicsError` saying when and where). ``model`` is anything
    with ``components`` (a :class:`~sdsm.assembly.model.Model` or a checked case)."""
    t0, t1 = times[0], times[-1]
    for comp, _ in model.components:
        extra = [b for law in (comp.length, comp.material) if law is not None
                 for b in law.breakpoints if t0 <= b <= t1]
        grid = _union(times, np.linspace(t0, t1, 4001), np.asarray(extra, dtype=float))
        kin = comp.kinematics(grid)
        comp.check(grid, kin, *comp.tension_coefficients(kin))


def _union(*arrays) -> np.ndarray:
    """Sorted distinct values of ``arrays``: ``np.union1d`` without its import of ``numpy.ma``
    (about 0.1 s of ``sdsm validate``'s start-up)."""
    grid = np.sort(np.concatenate(arrays))
    return grid[np.concatenate(([True], grid[1:] != grid[:-1]))]
