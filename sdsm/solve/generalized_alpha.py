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

:class:`FixedAlpha` is the reference implementation of the method ``generalized_alpha`` under
the integrator contract (:mod:`sdsm.solve.integrators`), one step at a time;
:class:`sdsm.solve.batched.BatchedAlpha` takes the same steps with the algebra of many steps
done at once.
"""
from __future__ import annotations

import numpy as np
from scipy.linalg.lapack import dgesv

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


def start_state(kernel, t0: float, y0, load=None) -> tuple[np.ndarray, int]:
    """``(s = [d, v, a], evaluations)`` at ``t0``: ``y0`` as given when it is already a
    ``[z, z', a]`` state, else ``[z, z']`` with the acceleration of the equations of motion
    (one evaluation)."""
    n = kernel.n
    y0 = np.asarray(y0, dtype=float)
    if y0.size == 3 * n:
        return y0.copy(), 0
    return np.concatenate((y0[: 2 * n], kernel.acceleration(t0, y0[: 2 * n], load))), 1


def output_grid(grid, t0: float, t_bound: float) -> np.ndarray:
    """The output times a fixed-step integrator steps on, checked against its segment."""
    if grid is None:
        raise ValueError("a fixed-step integrator needs the output grid of its segment")
    grid = np.asarray(grid, dtype=float)
    if grid.size < 1 or grid[0] != t0 or grid[-1] != t_bound:
        raise ValueError(f"the output grid must run from t0 = {t0!r} to t_bound = "
                         f"{t_bound!r}, got {grid[:1]} .. {grid[-1:]}")
    return grid


class AlphaState:
    """``y`` and ``state`` (contract item 4) of a generalized-alpha integrator that holds its
    state ``s = [d, v, a]`` of ``n`` coordinates each."""

    s: np.ndarray
    n: int

    @property
    def y(self) -> np.ndarray:
        return self.s[: 2 * self.n].copy()

    @property
    def state(self) -> np.ndarray:
        return self.s.copy()


class FixedAlpha(AlphaState):
    """Method ``generalized_alpha``: fixed steps that divide each output interval, one step of
    :meth:`step` per output interval (its sub-steps ``solver.max_step`` apart at most), under
    the integrator contract (:mod:`sdsm.solve.integrators`).

    The Newmark predictors and updates are two preassembled linear maps of the state
    ``s = [d, v, a]`` (:func:`newmark_maps`); the step system comes from
    :meth:`sdsm.assembly.kernel.Kernel.structural` (one product each for the matrix and the
    residual) and is solved by LAPACK ``dgesv``. Counters: ``nfev`` matrix evaluations (one per
    step, one more for the initial acceleration), ``nlu`` = ``nsteps`` LU solves.
    """

    def __init__(self, model, settings, t0: float, y0, t_bound: float, *, grid=None,
                 span=None, first_step=None, load=None):
        kernel = model.kernel
        self.kernel, self.n = kernel, kernel.n
        self.am, self.af, self.gamma, self.beta = parameters(
            getattr(settings, "spectral_radius", 0.9))
        self.grid = output_grid(grid, t0, t_bound)
        self.counts = step_counts(self.grid, settings.max_step)
        self.t_bound = float(t_bound)
        self.load = None if load is None else np.asarray(load, dtype=float)
        self.s, self.nfev = start_state(kernel, t0, y0, self.load)
        self.njev = self.nlu = self.nsteps = 0
        self.j = 0
        self.h_abs = None
        self.status = "running" if self.grid.size > 1 else "finished"
        self._maps = {}

    @property
    def t(self) -> float:
        return float(self.grid[self.j])

    @property
    def t_old(self) -> float:
        return float(self.grid[max(0, self.j - 1)])

    def step(self) -> None:
        """The sub-steps of the next output interval."""
        j, n = self.j, self.n
        m = int(self.counts[j])
        h = (self.grid[j + 1] - self.grid[j]) / m
        maps = self._maps.get(h)
        if maps is None:
            maps = self._maps[h] = newmark_maps(n, h, self.am, self.af, self.gamma, self.beta)
        bar, update, weights = maps
        s, t0 = self.s, self.grid[j]
        for i in range(m):
            ts = float(t0 + i * h + (1.0 - self.af) * h)
            A, r = self.kernel.structural(ts, *weights, bar @ s)
            if self.load is not None:
                r = r + self.load
            _, _, a_new, info = dgesv(A, r)
            self.nfev += 1
            self.nlu += 1
            if info != 0:
                raise PhysicsError(f"generalized_alpha: singular iteration matrix at "
                                   f"t = {ts:.6g} s (LAPACK dgesv info {info})", time=ts)
            s = update @ np.concatenate((s, a_new))
            self.nsteps += 1
        self.s, self.j = s, j + 1
        if self.j == self.grid.size - 1:
            self.status = "finished"
        return None

    def values(self, times) -> np.ndarray:
        """``[z; z']`` at the end of the last step (the only output time inside it)."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        if times.size and not np.all(times == self.grid[self.j]):
            raise ValueError(f"generalized_alpha gives values at its step ends only "
                             f"(t = {self.t!r}), asked for {times}")
        return np.repeat(self.s[: 2 * self.n, None], times.size, axis=1)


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


__all__ = ["AlphaState", "FixedAlpha", "amplification_matrix", "newmark_maps", "output_grid", "parameters",
           "spectral_radius", "start_state", "step_counts"]
