"""Output times and the configuration check over a run (numpy only: what ``sdsm validate``
needs without the integrators)."""
from __future__ import annotations

import math

import numpy as np

from sdsm.errors import BuildError, CaseError

COEFFICIENT_SAMPLES = 401
"""Times of the run at which :func:`check_configuration` evaluates every coefficient."""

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
    integration; raises :class:`PhysicsError` saying when and where), and every length, rate,
    tension and coefficient a float (else a :class:`BuildError` keyed by the component).
    ``model`` is anything with ``components`` (a :class:`~sdsm.assembly.model.Model` or a
    checked case)."""
    t0, t1 = times[0], times[-1]
    for comp, _ in model.components:
        extra = [b for law in (comp.length, comp.material) if law is not None
                 for b in law.breakpoints if t0 <= b <= t1]
        grid = _union(times, np.linspace(t0, t1, 4001), np.asarray(extra, dtype=float))
        with np.errstate(all="ignore"):  # overflow is reported below, with where it is
            kin = comp.kinematics(grid)
            _check_finite(comp, grid, kin)
            tension = comp.tension_coefficients(kin)
            _check_range(comp, grid, kin, tension)
            comp.check(grid, kin, *tension)
            _check_coefficients(comp, grid, kin)


def _first_bad(grid, arrays) -> int | None:
    """Index into ``grid`` of the first time where one of ``arrays`` (each a scalar, or values
    over the grid, possibly stacked or flattened row by row) is not finite; None if all are."""
    bad = np.zeros(grid.size, dtype=bool)
    for a in arrays:
        a = np.asarray(a, dtype=float)
        if a.size == 0:
            continue
        if a.size % grid.size == 0:
            bad |= ~np.isfinite(a.reshape(-1, grid.size)).all(axis=0)
        elif not np.isfinite(a).all():
            bad[0] = True
    return int(np.argmax(bad)) if bad.any() else None


def _check_finite(comp, grid, kin) -> None:
    """The length and material motion of ``comp`` are floats over the run (a tabulated law of
    values near 1e308 overflows in its rates)."""
    for key, names in (("length", ("l", "dl", "ddl")), ("material_speed", ("v", "dv"))):
        i = _first_bad(grid, [getattr(kin, n) for n in names])
        if i is not None:
            shown = ", ".join(f"{n} = {float(np.broadcast_to(getattr(kin, n), grid.shape)[i]):g}"
                              for n in names)
            raise BuildError(f"out of floating-point range at t = {grid[i]:.6g} s ({shown}): "
                             "its law's values or rates overflow", key=("components", comp.id,
                                                                        key))


def _check_coefficients(comp, grid, kin) -> None:
    """The coefficients of ``comp``'s equations are floats at 401 of the times: one call of its
    coefficient function with the array of those times (each component kind has one, whose
    values at an array equal its values at each time, ``tests/test_kernel.py``); a non-float
    or an error there falls back to the one-time calls, which say where it fails."""
    picks = np.linspace(0, grid.size - 1, min(grid.size, COEFFICIENT_SAMPLES)).astype(int)
    picks = picks[np.concatenate(([True], picks[1:] != picks[:-1]))]  # distinct, increasing
    if _all_finite_at_once(comp, grid[picks]):
        return
    for i in picks:
        if not _all_finite(comp.coefficients(float(grid[i]))):
            _out_of_range(comp, grid, kin, int(i))


def _all_finite_at_once(comp, times) -> bool:
    """Whether ``comp.coefficients(times)`` (one call with the array: the component's one
    coefficient function, elementwise the same as its one-time calls) shows every coefficient
    a float at ``times``; an error falls back to the one-time calls, which say where."""
    try:
        return _all_finite(comp.coefficients(times))
    except Exception:  # noqa: BLE001 - the one-time calls repeat it and report it
        return False


def _all_finite(arrays) -> bool:
    """Every value of ``arrays`` (scalars or arrays of any shape) is a float."""
    return all(np.isfinite(np.asarray(a, dtype=float)).all() for a in arrays)


def _check_range(comp, grid, kin, coefficients) -> None:
    """Every one of ``coefficients`` (values over ``grid``) is a float: a density, length,
    gravity or stiffness near 1e308 overflows in products like ``rho l g`` (and a NaN would
    pass every ``> 0`` check downstream)."""
    i = _first_bad(grid, coefficients)
    if i is not None:
        _out_of_range(comp, grid, kin, i)


def _out_of_range(comp, grid, kin, i: int) -> None:
    p0, p1 = (np.broadcast_to(p, grid.shape)[i] for p in comp.tension_coefficients(kin))
    raise BuildError(
        f"model coefficients out of floating-point range at t = {grid[i]:.6g} s "
        f"(linear_density {comp.linear_density:g} kg/m, length "
        f"{float(np.broadcast_to(kin.l, grid.shape)[i]):g} m, tension {p0:g} to "
        f"{p0 + p1:g} N, gravity along x {comp.gx:g} m/s^2); scale the inputs to physical "
        "magnitudes", key=("components", comp.id))


def _union(*arrays) -> np.ndarray:
    """Sorted distinct values of ``arrays``: ``np.union1d`` without its import of ``numpy.ma``
    (about 0.1 s of ``sdsm validate``'s start-up)."""
    grid = np.sort(np.concatenate(arrays))
    return grid[np.concatenate(([True], grid[1:] != grid[:-1]))]
