"""Error-controlled generalized-alpha (method ``GA``) for ``M(t) z'' + G(t) z' + K(t) z = f(t)``.

The step is the one of :mod:`sdsm.solve.generalized_alpha` (Chung & Hulbert 1993, parameters
:func:`~sdsm.solve.generalized_alpha.parameters` from ``rho_inf``): from ``(d, v, a)`` at
``t_n`` and a step ``h``, with ``t* = t_n + (1 - alpha_f) h``,

    d_p = d + h v + h^2 (1/2 - beta) a,          v_p = v + h (1 - gamma) a,
    [(1 - alpha_m) M + (1 - alpha_f) gamma h G + (1 - alpha_f) beta h^2 K](t*) a_{n+1}
        = f - M (alpha_m a) - G ((1 - alpha_f) v_p + alpha_f v) - K ((1 - alpha_f) d_p + alpha_f d),
    d_{n+1} = d_p + beta h^2 a_{n+1},            v_{n+1} = v_p + gamma h a_{n+1},

assembled and solved through :meth:`sdsm.assembly.kernel.Kernel.structural` (the model's own
coefficient path: one matrix evaluation and one LU solve per attempted step).

Local error estimate (Zienkiewicz & Xie 1991, "A simple error estimator and adaptive time
stepping procedure for dynamic analysis", Earthquake Eng. Struct. Dyn. 20, 871-887, eq. 9,
extended to generalized-alpha). The balance equation makes ``a`` a shifted acceleration: if
``a_k = z''(t_k + delta h) + O(h^2)`` then ``(1 - alpha_m) a_{n+1} + alpha_m a_n =
z''(t_n + (delta + 1 - alpha_m) h)``, which must be ``z''(t*)``, so ``delta = alpha_m -
alpha_f``. Expanding the displacement update with ``a_n = z'' + delta h z''' + O(h^2)``,
``a_{n+1} = z'' + (1 + delta) h z''' + O(h^2)`` (all at ``t_n``):

    d_{n+1} - z(t_{n+1}) = h^2 [(1/2 - beta) a_n + beta a_{n+1}] - h^2/2 z'' - h^3/6 z''' + O(h^4)
                         = C h^3 z''' + O(h^4),     C = beta - 1/6 + (alpha_m - alpha_f) / 2,

and ``h z''' = a_{n+1} - a_n + O(h^2)``, hence the estimate

    e_{n+1} = C h^2 (a_{n+1} - a_n).

For Newmark's average acceleration (``rho_inf = 1``: ``alpha_m = alpha_f``, ``beta = 1/4``)
``C = 1/12``, Zienkiewicz and Xie's ``(beta - 1/6)``; ``C = 0.084`` for ``rho_inf = 0.9`` and
``1/3`` for ``rho_inf = 0`` (:func:`error_constant`). The velocity update
``h [(1 - gamma) a_n + gamma a_{n+1}] = h z'' + h^2/2 z''' + O(h^3)`` is consistent to the
same order for ``gamma = 1/2 - alpha_m + alpha_f``; its error follows that of the
displacements, which the estimate measures (the tests find the velocity error proportional to
the tolerance as well).

Error norm and tolerance. As in scipy's ``solve_ivp``: the weighted RMS norm
``||e / (atol + rtol max(|d_n|, |d_{n+1}|))||``. A second-order method whose local error were
held at the tolerance would accumulate a global error of about the step count times the
tolerance (the phase error of an oscillation grows linearly with time), so the estimate is
taken per unit step of the run (Shampine, "Numerical solution of ordinary differential
equations", 1994, sec. 6.3): a step may spend ``h / T`` of the tolerance, ``T`` the span of the
run, and is accepted when

    err = ||e||_w * T / h  <=  1.

Then ``err`` scales as ``h^2``, the step count as ``tol^(-1/2)``, and the global error at the end
is of the order of the tolerance (``tests/test_adaptive_alpha.py`` measures both: 1.2 to 1.5
tolerances from rtol 1e-3 to 1e-7 on two exact modes). Held per step instead (``err =
||e||_w``), the step count would grow only as ``tol^(-1/3)`` and the global error as
``tol^(2/3)``: on the same modes 17 tolerances at rtol 1e-3 and 580 at 1e-7, an error that
seems to stop following the tolerance.

Step control as scipy's Runge-Kutta methods: the next step ``h * min(5, max(0.2,
0.9 err^(-1/2)))``, no growth right after a rejection, failure when the step falls below
``10 eps |t|``, never more than ``max_step``. The first step follows the idea of scipy's
``select_initial_step`` (Hairer, Norsett & Wanner I, sec. II.4): the smaller of ``100 h0``,
``h0 = 0.01 ||z|| / ||z'||``, and the step for which the error model (with ``z'''`` from one
explicit probe ``h0`` ahead) gives ``err = 0.01``.

Dense output: cubic Hermite interpolation of ``(d, v)`` at both ends of the step. It is the
exact cubic through the step's end values, so its own error is ``O(h^4)`` in ``z`` and
``O(h^3)`` in ``z'`` inside the step, below the method's ``O(h^3)`` local error, and it is
continuous with continuous first derivative across steps; the accelerations ``a`` are not
used (they lag ``z''`` by ``(alpha_m - alpha_f) h``, which would make a quintic worse).

A law breakpoint ends a segment, as for the scipy methods: a new integrator starts there from
``(z, z')`` with the acceleration of the equations of motion.

The integrator implements the contract of :mod:`sdsm.solve.integrators` (scipy's ``OdeSolver``
interface plus ``values``, ``state`` and ``nsteps``), so the loop of :mod:`sdsm.solve.integrate`
drives it as it drives the scipy methods; ``state`` is the checkpoint state ``(z, z', a)`` from
which a resumed run repeats the uninterrupted one exactly.

>>> from sdsm.solve.adaptive_alpha import error_constant
>>> round(error_constant(1.0) * 12, 12)
1.0
"""
from __future__ import annotations

import math

import numpy as np
from scipy.linalg.lapack import dgesv

from sdsm.errors import PhysicsError
from sdsm.solve.generalized_alpha import parameters

NAME = "GA"
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 5.0


def error_constant(rho_inf: float) -> float:
    """``C = beta - 1/6 + (alpha_m - alpha_f) / 2`` of the local error ``C h^3 z'''``."""
    am, af, _, beta = parameters(rho_inf)
    return beta - 1.0 / 6.0 + 0.5 * (am - af)


def _rms(x: np.ndarray) -> float:
    return math.sqrt(float(np.dot(x, x)) / x.size) if x.size else 0.0


class AdaptiveAlpha:
    """Generalized-alpha with error control on one segment ``[t0, t_bound]``.

    Parameters (the integrator contract, :mod:`sdsm.solve.integrators`)
    ----------
    model : Model
        Its :attr:`~sdsm.assembly.model.Model.kernel` is integrated (anything with the
        kernel's ``n``, ``fill``, ``residual``, ``solve`` and ``structural``).
    settings : Solver
        ``rtol``, ``atol`` (as for scipy's methods, see the module docstring; ``atol`` in the
        units of the coordinates), ``spectral_radius`` (``rho_inf``), ``max_step``.
    t0, t_bound : float
        Start and end of the segment [s].
    y0 : array
        ``[z, z']`` (the acceleration from the equations of motion) or ``[z, z', a]`` (a
        checkpoint state, continued as is).
    span : float
        ``T`` of the error per unit step (default: ``t_bound - t0``): the run's span.
    first_step : float, optional
        The first step [s] (a resumed run's).
    load : array, optional
        A constant load added to ``f`` (the held actuator inputs of a controlled step).
    grid
        Not used (the steps are chosen by the error estimate, outputs interpolated).
    """

    def __init__(self, model, settings, t0: float, y0, t_bound: float, *, grid=None,
                 span: float | None = None, first_step: float | None = None, load=None):
        kernel = model.kernel
        n = kernel.n
        self.kernel, self.n = kernel, n
        self.am, self.af, self.gamma, self.beta = parameters(
            getattr(settings, "spectral_radius", 0.9))
        self.C = error_constant(getattr(settings, "spectral_radius", 0.9))
        self.rtol, self.atol = float(settings.rtol), float(settings.atol)
        self.t = self.t_old = float(t0)
        self.t_bound = float(t_bound)
        self.direction = 1.0
        self.span = float(span) if span is not None else self.t_bound - self.t
        max_step = settings.max_step
        self.max_step = math.inf if max_step is None else float(max_step)
        self.load = None if load is None else np.asarray(load, dtype=float)
        self.nfev = self.njev = self.nlu = self.nrejected = self.nsteps = 0
        y0 = np.asarray(y0, dtype=float)
        self.d, self.v = y0[:n].copy(), y0[n:2 * n].copy()
        self.a = y0[2 * n:3 * n].copy() if y0.size == 3 * n else self._acceleration(
            self.t, self.d, self.v)
        self.d_old, self.v_old = self.d, self.v
        self.status = "running" if self.t_bound > self.t else "finished"
        if first_step is not None:
            self.h_abs = min(float(first_step), self.max_step)
        elif self.status == "running":
            self.h_abs = self._initial_step()
        else:
            self.h_abs = 0.0

    # ------------------------------------------------------------------ the contract
    @property
    def y(self) -> np.ndarray:
        """``[z, z']`` at :attr:`t`."""
        return np.concatenate((self.d, self.v))

    @property
    def state(self) -> np.ndarray:
        """``[z, z', a]`` at :attr:`t`: what a checkpoint stores to continue exactly."""
        return np.concatenate((self.d, self.v, self.a))

    def step(self) -> str | None:
        """Advance one accepted step (rejected attempts included); returns a message when the
        integrator failed (``status == "failed"``), else None."""
        t, h = self.t, min(self.h_abs, self.max_step)
        rejected = False
        while True:
            min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
            if h < min_step and self.t_bound - t > min_step:
                self.status = "failed"
                return f"step size fell below {min_step:.3g} s (the error estimate stays above " \
                       f"the tolerance rtol = {self.rtol:g}, atol = {self.atol:g})"
            last = t + h >= self.t_bound - min_step
            if last:
                h = self.t_bound - t
            d, v, a = self._attempt(t, h)
            scale = self.atol + self.rtol * np.maximum(np.abs(self.d), np.abs(d))
            err = _rms((self.C * h * h) * (a - self.a) / scale) * (self.span / h)
            if err <= 1.0:
                factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR,
                                                            SAFETY * err ** -0.5)
                if rejected:
                    factor = min(1.0, factor)
                break
            rejected = True
            self.nrejected += 1
            h *= max(MIN_FACTOR, SAFETY * err ** -0.5)
        self.t_old, self.d_old, self.v_old = t, self.d, self.v
        self.t = self.t_bound if last else t + h
        self.d, self.v, self.a = d, v, a
        self.h_abs = h * factor
        self.nsteps += 1
        if last:
            self.status = "finished"
        return None

    def dense_output(self) -> "Hermite":
        """The cubic Hermite interpolant of the last step."""
        return Hermite(self.t_old, self.t, self.d_old, self.v_old, self.d, self.v)

    def values(self, times) -> np.ndarray:
        """``[z; z']`` at ``times`` inside the last step (:meth:`dense_output`)."""
        return self.dense_output()(times)

    # ------------------------------------------------------------------ internals
    def _attempt(self, t: float, h: float):
        """``(d, v, a)`` one step ``h`` after ``t`` (the state at ``t`` unchanged)."""
        am, af, gamma, beta = self.am, self.af, self.gamma, self.beta
        d, v, a = self.d, self.v, self.a
        dp = d + h * v + (h * h * (0.5 - beta)) * a
        vp = v + (h * (1.0 - gamma)) * a
        ts = t + (1.0 - af) * h
        bar = np.concatenate(((1.0 - af) * dp + af * d, (1.0 - af) * vp + af * v, am * a))
        A, r = self.kernel.structural(ts, 1.0 - am, (1.0 - af) * h * gamma,
                                      (1.0 - af) * h * h * beta, bar)
        if self.load is not None:
            r = r + self.load
        self.nfev += 1
        self.nlu += 1
        _, _, a_new, info = dgesv(A, r)
        if info != 0:
            raise PhysicsError(f"{NAME}: singular iteration matrix at t = {ts:.6g} s (LAPACK "
                               f"dgesv info {info})", time=ts)
        return dp + (h * h * beta) * a_new, vp + (h * gamma) * a_new, a_new

    def _acceleration(self, t: float, d, v) -> np.ndarray:
        """``z''`` from the equations of motion at ``t``."""
        kernel = self.kernel
        kernel.fill(t)
        r = kernel.residual(t, np.concatenate((d, v)))
        if self.load is not None:
            r = r + self.load
        self.nfev += 1
        return kernel.solve(t, r)

    def _initial_step(self) -> float:
        """The first step (see the module docstring)."""
        t, d, v, a = self.t, self.d, self.v, self.a
        interval = self.t_bound - t
        scale = self.atol + self.rtol * np.abs(d)
        d0, d1 = _rms(d / scale), _rms(v / scale)
        h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
        h0 = min(h0, interval)
        a1 = self._acceleration(t + h0, d + h0 * v, v + h0 * a)
        # err(h) = ||C h^2 z'''||_w T / h  ~  d2 h^2 with z''' ~ (a1 - a) / h0
        d2 = _rms(self.C * (a1 - a) / (h0 * scale)) * self.span
        h1 = max(1e-6, h0 * 1e-3) if d2 <= 1e-15 else math.sqrt(0.01 / d2)
        return min(100.0 * h0, h1, interval, self.max_step)


class Hermite:
    """Cubic Hermite interpolation of ``(z, z')`` on ``[t0, t1]``; called with times returns
    ``[z; z']`` as an array of shape ``(2 n, len(times))`` (scipy's ``OdeSolution`` layout).

    >>> import numpy as np
    >>> p = Hermite(0.0, 2.0, np.array([0.0]), np.array([0.0]), np.array([8.0]),
    ...             np.array([12.0]))          # z = t^3
    >>> p(np.array([1.0])).ravel().tolist()
    [1.0, 3.0]
    """

    def __init__(self, t0, t1, d0, v0, d1, v1):
        self.t0, self.h = float(t0), float(t1) - float(t0)
        self.d0, self.v0, self.d1, self.v1 = d0, v0, d1, v1

    def __call__(self, times) -> np.ndarray:
        h = self.h
        s = (np.atleast_1d(np.asarray(times, dtype=float)) - self.t0) / h if h > 0 else \
            np.zeros(np.size(times))
        s2, s3 = s * s, s * s * s
        h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
        g00, g10, g01, g11 = 6 * s2 - 6 * s, 3 * s2 - 4 * s + 1, -6 * s2 + 6 * s, 3 * s2 - 2 * s
        d0, v0, d1, v1 = (x[:, None] for x in (self.d0, self.v0, self.d1, self.v1))
        z = h00 * d0 + (h * h10) * v0 + h01 * d1 + (h * h11) * v1
        if h > 0:
            zd = (g00 * d0 + g01 * d1) / h + g10 * v0 + g11 * v1
        else:
            zd = np.broadcast_to(v1, z.shape)
        return np.vstack((z, zd))


__all__ = ["AdaptiveAlpha", "Hermite", "NAME", "error_constant"]
