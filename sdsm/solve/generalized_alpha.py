"""Generalized-alpha fixed-step integrator (Chung & Hulbert 1993) for the reduced model

    M(t) z'' + G(t) z' + K(t) z = f(t).

Parameters from the spectral radius at infinite ``omega h``, ``rho_inf`` in ``[0, 1]``:

    alpha_m = (2 rho_inf - 1) / (rho_inf + 1),   alpha_f = rho_inf / (rho_inf + 1),
    gamma   = 1/2 - alpha_m + alpha_f,           beta    = (1 - alpha_m + alpha_f)^2 / 4.

Newmark updates with the acceleration-like variable ``a``:

    z_{n+1}  = z_n + h z'_n + h^2 [(1/2 - beta) a_n + beta a_{n+1}]
    z'_{n+1} = z'_n + h [(1 - gamma) a_n + gamma a_{n+1}]

and the balance enforced at the intermediate time ``t_{n+1-alpha_f} = t_n + (1 - alpha_f) h``:

    M(t*) [(1 - alpha_m) a_{n+1} + alpha_m a_n]
      + G(t*) [(1 - alpha_f) z'_{n+1} + alpha_f z'_n]
      + K(t*) [(1 - alpha_f) z_{n+1} + alpha_f z_n] = f(t*),      t* = t_{n+1-alpha_f}.

All four matrices are evaluated at ``t*``: with ``gamma = 1/2 - alpha_m + alpha_f`` the weighted
acceleration ``a_{n+1-alpha_m}`` is a second-order approximation of ``z''(t*)`` (not of
``z''(t_{n+1-alpha_m})``), so this is the choice that keeps the method second-order accurate
when ``M`` depends on time (evaluating ``M`` at ``t_{n+1-alpha_m}`` would leave an ``O(h)``
residual ``(alpha_f - alpha_m) h M' z''``). One matrix evaluation and one dense LU solve per
step; ``a_0`` is the true initial acceleration (one extra evaluation at ``t0``).

``rho_inf = 1`` is the trapezoidal (average-acceleration) rule: no numerical dissipation.
``rho_inf = 0`` annihilates the highest modes in a few steps (asymptotic annihilation) while the
low modes keep second-order accurate, barely damped amplitudes.

Step size: the integrator steps on the output grid; each output interval is divided into the
fewest equal sub-steps not larger than ``solver.max_step`` (default: one step per output
interval), so outputs are step values, never interpolated.
"""
from __future__ import annotations

from typing import Callable

import numpy as np
import scipy.linalg

from sdsm.errors import PhysicsError


def parameters(rho_inf: float) -> tuple[float, float, float, float]:
    """``(alpha_m, alpha_f, gamma, beta)`` for the spectral radius at infinity ``rho_inf``."""
    rho = float(rho_inf)
    if not 0.0 <= rho <= 1.0:
        raise ValueError(f"spectral radius must lie in [0, 1], got {rho_inf!r}")
    am = (2.0 * rho - 1.0) / (rho + 1.0)
    af = rho / (rho + 1.0)
    gamma = 0.5 - am + af
    beta = 0.25 * (1.0 - am + af) ** 2
    return am, af, gamma, beta


def step_counts(times: np.ndarray, max_step: float | None) -> np.ndarray:
    """Sub-steps per output interval: the fewest equal steps not larger than ``max_step``."""
    dt = np.diff(times)
    if max_step is None:
        return np.ones(dt.size, dtype=int)
    return np.maximum(1, np.ceil(dt / max_step - 1e-9).astype(int))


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


def integrate_model(kernel, times: np.ndarray, z0: np.ndarray, zd0: np.ndarray,
                    rho_inf: float = 0.9, max_step: float | None = None, *,
                    progress: Callable[[float], None] | None = None,
                    label: str = "generalized_alpha", stop: Callable[[], bool] | None = None,
                    start=None, out=None, end: int | None = None):
    """:func:`integrate` for an assembled model through its fused
    :class:`~sdsm.assembly.kernel.Kernel`: batched (:mod:`sdsm.solve.batched`, one stacked
    solve per chunk of steps and one matrix-vector product per step) for models of at most
    :data:`~sdsm.solve.batched.MAX_BATCHED_N` coordinates, :func:`integrate_stepwise` above.
    ``stop``, ``start``, ``out`` and ``end`` as in :func:`integrate` (``stop()`` is asked
    between chunks of steps; :class:`Stopped` then carries the state at the last output)."""
    from sdsm.solve import batched

    if kernel.n > batched.MAX_BATCHED_N:
        return integrate_stepwise(kernel, times, z0, zd0, rho_inf, max_step, progress=progress,
                                  label=label, stop=stop, start=start, out=out, end=end)
    times, counts, end, n, z_out, zd_out = _frame(times, max_step, z0, start, out, end)
    s0, first, nfev, steps = _kernel_start(kernel, times, z0, zd0, start, z_out, zd_out)
    base = first - 1  # the run continues from output ``base``
    if end - base > 1:
        try:
            _, _, done, halt = batched.integrate(
                kernel, times[base:end], s0, counts[base:end - 1], parameters(rho_inf),
                label=label, progress=progress, should_stop=stop,
                out=(z_out[base:end], zd_out[base:end]))
        except PhysicsError as exc:
            exc.reached = base + getattr(exc, "reached", 0)
            raise
        steps, nfev = steps + done, nfev + done
        if halt is not None:
            k, s = halt
            raise Stopped(base + k, s[:n], s[n:2 * n], s[2 * n:3 * n],
                          dict(nfev=nfev, njev=0, nlu=steps, steps=steps))
    return z_out, zd_out, dict(nfev=nfev, njev=0, nlu=steps, steps=steps)


def integrate_stepwise(kernel, times: np.ndarray, z0: np.ndarray, zd0: np.ndarray,
                       rho_inf: float = 0.9, max_step: float | None = None, *,
                       progress: Callable[[float], None] | None = None,
                       label: str = "generalized_alpha", stop: Callable[[], bool] | None = None,
                       start=None, out=None, end: int | None = None):
    """:func:`integrate` for an assembled model through its fused
    :class:`~sdsm.assembly.kernel.Kernel`, step by step: the same steps, with the Newmark
    predictors and updates as two preassembled linear maps of the state ``s = [d, v, a]`` and
    the step system from :meth:`Kernel.structural` (one product each for the matrix and the
    residual), solved by LAPACK ``dgesv``. Agrees with :func:`integrate` to round-off
    (``tests/test_generalized_alpha.py``); ``stop``, ``start``, ``out`` and ``end`` as there."""
    from scipy.linalg.lapack import dgesv

    am, af, gamma, beta = parameters(rho_inf)
    times, counts, end, n, z_out, zd_out = _frame(times, max_step, z0, start, out, end)
    s, first, nfev, steps = _kernel_start(kernel, times, z0, zd0, start, z_out, zd_out)
    maps = {}
    for k in range(first, end):
        if stop is not None and stop():
            raise Stopped(k, s[:n].copy(), s[n:2 * n].copy(), s[2 * n:].copy(),
                          dict(nfev=nfev, njev=0, nlu=steps, steps=steps))
        m = int(counts[k - 1])
        h = (times[k] - times[k - 1]) / m
        if h not in maps:
            maps[h] = newmark_maps(n, h, am, af, gamma, beta)
        bar, update, weights = maps[h]
        for j in range(m):
            ts = float(times[k - 1] + j * h + (1.0 - af) * h)
            A, r = kernel.structural(ts, *weights, bar @ s)
            _, _, a_new, info = dgesv(A, r)
            if info != 0:
                raise _failure(f"{label}: singular iteration matrix at t = {ts:.6g} s "
                               f"(LAPACK dgesv info {info})", ts, k)
            s = update @ np.concatenate((s, a_new))
            steps += 1
            nfev += 1
        if not np.all(np.isfinite(s[: 2 * n])):
            raise _failure(f"state became non-finite at t = {times[k]:.6g} s ({label})",
                           float(times[k]), k, s[: 2 * n].copy())
        z_out[k], zd_out[k] = s[:n], s[n: 2 * n]
        if progress is not None:
            progress(float(times[k]))
    return z_out, zd_out, dict(nfev=nfev, njev=0, nlu=steps, steps=steps)


def _kernel_start(kernel, times, z0, zd0, start, z_out, zd_out):
    """``(s = [d, v, a], first output to compute, nfev, steps)``: from ``start`` (a
    :class:`Stopped` state), or from ``z0``, ``z0'`` at ``times[0]`` with the acceleration of
    the equations of motion (then output 0 is filled)."""
    if start is not None:
        first, d, v, a, stats = start
        s = np.concatenate([d, v, a]).astype(float)
        return s, first, int(stats.get("nfev", 0)), int(stats.get("steps", 0))
    t = float(times[0])
    kernel.fill(t)
    a0 = kernel.solve(t, kernel.residual(t, np.concatenate([z0, zd0])))
    z_out[0], zd_out[0] = z0, zd0
    return np.concatenate([z0, zd0, a0]).astype(float), 1, 1, 0


def newmark_maps(n: int, h: float, am, af, gamma, beta):
    """``(bar, update, weights)``: the generalized-midpoint state ``bar @ s`` the step system is
    evaluated at, the Newmark update ``[s, a_new] -> s_new`` and the step system's weights."""
    eye, zero = np.eye(n), np.zeros((n, n))
    # predictors dp = d + h v + h^2 (1/2 - beta) a, vp = v + h (1 - gamma) a
    pd = np.hstack([eye, h * eye, (h * h * (0.5 - beta)) * eye])
    pv = np.hstack([zero, eye, (h * (1.0 - gamma)) * eye])
    bar = np.vstack([(1.0 - af) * pd + af * np.hstack([eye, zero, zero]),
                     (1.0 - af) * pv + af * np.hstack([zero, eye, zero]),
                     am * np.hstack([zero, zero, eye])])
    update = np.vstack([np.hstack([pd, (h * h * beta) * eye]),
                        np.hstack([pv, (h * gamma) * eye]),
                        np.hstack([zero, zero, zero, eye])])
    weights = (1.0 - am, (1.0 - af) * h * gamma, (1.0 - af) * h * h * beta)
    return np.ascontiguousarray(bar), np.ascontiguousarray(update), weights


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


def run(model, settings, times: np.ndarray, z0: np.ndarray, zd0: np.ndarray, *,
        progress: Callable[[float], None] | None = None, **options):
    """Integrate an assembled :class:`~sdsm.assembly.model.Model` on the output ``times`` with
    the case's ``settings`` (``spectral_radius``, ``max_step``); returns ``(z, z', stats)``.
    ``options`` (``stop``, ``start``, ``out``, ``end``) go to :func:`integrate`."""
    rho = getattr(settings, "spectral_radius", 0.9)
    return integrate_model(model.kernel, times, z0, zd0, rho, settings.max_step,
                           progress=progress, **options)


def amplification_matrix(omega_h: float, xi_h: float, rho_inf: float) -> np.ndarray:
    """The one-step amplification matrix of ``(h^2 a, h v, d)`` for ``d'' + 2 zeta omega d' +
    omega^2 d = 0`` (``xi_h = 2 zeta omega h``), for checks of the spectral radius."""
    am, af, gamma, beta = parameters(rho_inf)
    w2 = omega_h ** 2
    # unknowns x = (A1, V1, D1) with A = h^2 a, V = h v, D = d
    lhs = np.array([[1.0 - am, (1.0 - af) * xi_h, (1.0 - af) * w2],
                    [-gamma, 1.0, 0.0],
                    [-beta, 0.0, 1.0]])
    rhs = np.array([[-am, -af * xi_h, -af * w2],
                    [1.0 - gamma, 1.0, 0.0],
                    [0.5 - beta, 1.0, 1.0]])
    return np.linalg.solve(lhs, rhs)


def spectral_radius(omega_h: float, rho_inf: float, xi_h: float = 0.0) -> float:
    """Spectral radius of :func:`amplification_matrix`."""
    return float(np.max(np.abs(np.linalg.eigvals(amplification_matrix(omega_h, xi_h, rho_inf)))))


__all__ = ["Stopped", "amplification_matrix", "integrate", "integrate_model", "newmark_maps",
           "integrate_stepwise", "parameters", "run", "spectral_radius", "step_counts"]
