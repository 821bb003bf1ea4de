"""The generalized-alpha scheme on plain matrices ``matrices(t) -> (M, G, K, f)``: the textbook
form of the equations in :mod:`sdsm.solve.generalized_alpha` (dense products and LU solves, no
kernel), the reference the tests hold the kernel implementations and the stacked groups to, and
the integrator of the tests' single-degree-of-freedom and manufactured problems."""
from __future__ import annotations

from typing import Callable

import numpy as np
import scipy.linalg

from sdsm.errors import PhysicsError
from sdsm.solve.generalized_alpha import parameters, step_counts


def _frame(times, max_step, z0, start, out, end):
    """What every integrator here starts from: ``(times, sub-step counts, end, n, z, z')``,
    with the output arrays ``out`` (or new ones)."""
    times = np.asarray(times, dtype=float)
    counts = step_counts(times, max_step)
    end = times.size if end is None else int(end)
    n = (start[1] if start is not None else z0).size
    z_out, zd_out = out if out is not None else (np.empty((times.size, n)),
                                                 np.empty((times.size, n)))
    return times, counts, end, n, z_out, zd_out


def integrate(matrices: Callable, times: np.ndarray, z0: np.ndarray, zd0: np.ndarray,
              rho_inf: float = 0.9, max_step: float | None = None, *,
              progress: Callable[[float], None] | None = None, label: str = "generalized_alpha",
              matvec: Callable | None = None, solve: Callable | None = None,
              stop: Callable[[], bool] | None = None, start=None, out=None,
              end: int | None = None):
    """Integrate ``M z'' + G z' + K z = f`` from ``times[0]`` and return ``(z, z', stats)`` at
    ``times``; ``matrices(t) -> (M, G, K, f)``.

    ``matvec(A, x)`` and ``solve(A, b)`` default to dense products and LU solves; structured
    matrices (banded, sparse) pass their own (the matrices are only ever scaled, added,
    multiplied with vectors and solved with).
    ``stats``: ``nfev`` matrix evaluations, ``nlu`` LU decompositions, ``steps``.

    Interruption and continuation: ``stop()`` is asked before each output interval and, when
    true, :class:`Stopped` is raised with the state ``(k, d, v, a, stats)`` at output ``k - 1``;
    ``start`` is such a tuple to continue from (bitwise the same as not stopping), with ``out``
    the ``(z, z')`` arrays whose first ``k`` rows are filled. ``end`` limits the run to the
    first ``end`` output times. A :class:`PhysicsError` carries ``reached``: the number of
    output rows filled before the failure.
    """
    if matvec is None:
        matvec = np.dot
    if solve is None:
        solve = np.linalg.solve
    am, af, gamma, beta = parameters(rho_inf)
    times, counts, end, n, z_out, zd_out = _frame(times, max_step, z0, start, out, end)
    if start is not None:
        first, d, v, a, stats = start
        d, v, a = (np.array(x, dtype=float) for x in (d, v, a))
        nfev, steps = int(stats.get("nfev", 0)), int(stats.get("steps", 0))
    else:
        d = np.array(z0, dtype=float)
        v = np.array(zd0, dtype=float)
        t = float(times[0])
        M, G, K, f = matrices(t)
        nfev, steps, first = 1, 0, 1
        try:
            a = solve(M, f - matvec(G, v) - matvec(K, d))
        except (np.linalg.LinAlgError, scipy.linalg.LinAlgError, ValueError) as exc:
            raise _failure(f"{label}: singular mass matrix at t = {t:.6g} s ({exc})", t, 0)
        z_out[0], zd_out[0] = d, v
    for k in range(first, end):
        if stop is not None and stop():
            raise Stopped(k, d, v, a, dict(nfev=nfev, njev=0, nlu=steps, steps=steps))
        m = int(counts[k - 1])
        h = (times[k] - times[k - 1]) / m
        for j in range(m):
            t_n = times[k - 1] + j * h
            ts = t_n + (1.0 - af) * h
            M, G, K, f = matrices(ts)
            nfev += 1
            dp = d + h * v + (h * h * (0.5 - beta)) * a
            vp = v + (h * (1.0 - gamma)) * a
            lhs = (1.0 - am) * M + ((1.0 - af) * h * gamma) * G + ((1.0 - af) * h * h * beta) * K
            rhs = (f - am * matvec(M, a) - matvec(G, (1.0 - af) * vp + af * v)
                   - matvec(K, (1.0 - af) * dp + af * d))
            try:
                a_new = solve(lhs, rhs)
            except (np.linalg.LinAlgError, scipy.linalg.LinAlgError, ValueError) as exc:
                raise _failure(f"{label}: singular iteration matrix at t = {ts:.6g} s "
                               f"({exc})", ts, k)
            d = dp + (h * h * beta) * a_new
            v = vp + (h * gamma) * a_new
            a = a_new
            steps += 1
        if not (np.all(np.isfinite(d)) and np.all(np.isfinite(v))):
            raise _failure(f"state became non-finite at t = {times[k]:.6g} s ({label})",
                           float(times[k]), k, np.concatenate((d, v)))
        z_out[k], zd_out[k] = d, v
        if progress is not None:
            progress(float(times[k]))
    return z_out, zd_out, dict(nfev=nfev, njev=0, nlu=steps, steps=steps)


class Stopped(Exception):
    """A stop request between two output intervals: the state to continue from (``start``)."""

    def __init__(self, k, d, v, a, stats):
        super().__init__(f"stopped before output {k}")
        self.start = (k, d, v, a, stats)


def _failure(message: str, t: float, reached: int, state=None) -> PhysicsError:
    """The error at output ``reached``; ``state``: the non-finite ``[z, z']`` (for
    :func:`sdsm.solve.diagnose.locate`)."""
    exc = PhysicsError(message, time=t)
    exc.reached = reached
    if state is not None:
        exc.quantity, exc.state = "state", state
    return exc


