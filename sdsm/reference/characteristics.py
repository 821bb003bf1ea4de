"""Exact lateral motion of an axially moving string of varying length (README, The method §7.4).

Problem: a string of constant tension ``P`` and linear density ``rho`` (wave speed
``c = sqrt(P / rho)``) spans ``0 <= x <= l(t) = l0 + S(t)``. The entry ``x = 0`` is fixed in space
(the point where the rope leaves the sheave); the far end ``x = l(t)`` is attached to the material,
which moves with speed ``v = dS/dt`` toward it, ``|v| < c``. In the material coordinate
``s = x - S(t)`` the span is ``-S(t) <= s <= l0`` and the lateral displacement obeys the plain
wave equation ``w_tt|_s = c^2 w_ss`` (Eulerian form:
``rho (w_tt + 2 v w_xt + v^2 w_xx + v_t w_x) = P w_xx``), with

    w(-S(t), t) = 0,    w(l0, t) = 0,    w(s, 0) = w0(s),    w_t|_s(s, 0) = 0,    S(0) = 0.

Its solution is ``w = F(s - c t) + G(s + c t)``: ``F = G = w0 / 2`` on ``[0, l0]``; the attached
end reflects ``G(xi) = -F(2 l0 - xi)`` for ``xi > l0``; the entry reflects
``F(-S(tau) - c tau) = -G(-S(tau) + c tau)`` for ``tau > 0``. Following the characteristics back
(each entry reflection solves the monotone equation ``-S(tau) - c tau = eta`` for ``tau`` with
brentq) until the argument lies in ``[0, l0]`` gives ``w`` to round-off.

``travel`` is a callable ``S(t) -> (S, dS/dt)`` in metres and m/s that accepts a float time.
"""
from __future__ import annotations

from typing import Callable

import numpy as np
from scipy import optimize

__all__ = ["moving_string_displacement", "moving_string_velocity", "moving_string_slope"]

Travel = Callable[[float], tuple[float, float]]
Profile = Callable[[np.ndarray], np.ndarray]

_RTOL = 4.0 * np.finfo(float).eps


def _entry_time(eta: float, c: float, travel: Travel) -> tuple[float, float, float]:
    """Time ``tau > 0`` with ``-S(tau) - c tau = eta < 0``; returns ``(tau, S, dS/dt)``."""

    def h(tau: float) -> float:
        return -float(travel(tau)[0]) - c * tau - eta

    tau_hi = -eta / c
    # h(0) > 0 and h <= 0 at the query time (the chain runs back in time), so this ends;
    # more than one doubling only when the string retracts (S < 0)
    for _ in range(100):
        if h(tau_hi) <= 0.0:
            break
        tau_hi *= 2.0
    else:
        raise ValueError(f"no entry time reaches eta = {eta!r} m: travel must keep |dS/dt| < c")
    tau = optimize.brentq(h, 0.0, tau_hi, xtol=1e-300, rtol=_RTOL, maxiter=400)
    s_tau, v_tau = (float(value) for value in travel(tau))
    if not abs(v_tau) < c:
        raise ValueError(
            f"|dS/dt| = {abs(v_tau)!r} m/s at t = {tau!r} s is not below c = {c!r} m/s"
        )
    return tau, s_tau, v_tau


def _trace(arg: float, is_f: bool, l0: float, c: float, travel: Travel) -> tuple[float, ...]:
    """Follow a characteristic of F (``is_f``) or G back to ``[0, l0]``.

    Returns ``(base, sign, jac)`` with ``F(arg)`` (or ``G(arg)``) ``= sign * w0(base) / 2`` and its
    derivative ``= sign * jac * w0'(base) / 2``.
    """
    sign, jac = 1.0, 1.0
    while True:
        if is_f and arg < 0.0:  # entry reflection
            tau, s_tau, v_tau = _entry_time(arg, c, travel)
            arg = -s_tau + c * tau
            jac *= -(c - v_tau) / (c + v_tau)
        elif not is_f and arg > l0:  # attached-end reflection
            arg = 2.0 * l0 - arg
            jac = -jac
        else:
            return min(max(arg, 0.0), l0), sign, jac
        sign, is_f = -sign, not is_f


def _characteristics(x, t, l0, c, travel):
    """Traced F and G characteristics through the points ``x`` at time ``t``.

    Returns ``(base_f, sign_f, jac_f, base_g, sign_g, jac_g)`` as arrays shaped like ``x``.
    """
    _check_inputs(t, l0, c, travel)
    x = np.asarray(x, dtype=float)
    s_t = float(travel(t)[0]) if t > 0.0 else 0.0
    length = l0 + s_t
    if not length > 0.0:
        raise ValueError(f"the span l(t) = l0 + S(t) = {length!r} m at t = {t!r} s is not > 0")
    tol = 1e-12 * max(length, l0)
    if np.any(x < -tol) or np.any(x > length + tol):
        raise ValueError(f"x must lie in [0, l(t)] = [0, {length!r}] m at t = {t!r} s")
    s = np.clip(x, 0.0, length) - s_t
    f = [_trace(eta, True, l0, c, travel) for eta in (s - c * t).ravel()]
    g = [_trace(xi, False, l0, c, travel) for xi in (s + c * t).ravel()]
    columns = np.array(f, dtype=float).reshape(-1, 3).T, np.array(g, dtype=float).reshape(-1, 3).T
    return tuple(col.reshape(x.shape) for part in columns for col in part)


def _check_inputs(t: float, l0: float, c: float, travel: Travel) -> None:
    if not (np.isfinite(l0) and l0 > 0.0 and np.isfinite(c) and c > 0.0):
        raise ValueError(f"initial_length and wave_speed must be > 0, got {l0!r}, {c!r}")
    if not (np.isfinite(t) and t >= 0.0):
        raise ValueError(f"t must be finite and >= 0, got {t!r}")
    s0 = float(travel(0.0)[0])
    if abs(s0) > 1e-12 * l0:
        raise ValueError(f"travel must start at S(0) = 0, got {s0!r} m")


def moving_string_displacement(
    x, t: float, *, initial_length: float, wave_speed: float, travel: Travel, initial_shape: Profile
) -> np.ndarray:
    """Exact lateral displacement ``w(x, t)`` [m] of the moving string of the module docstring.

    Parameters
    ----------
    x : array_like
        Space-fixed positions in ``[0, l(t)]`` [m], measured from the entry.
    t : float
        Time [s], ``t >= 0``.
    initial_length : float
        ``l0 = l(0)`` [m].
    wave_speed : float
        ``c = sqrt(P / rho)`` [m/s].
    travel : callable
        ``travel(t) -> (S, dS/dt)``: the far end is at ``l0 + S(t)`` and the material speed is
        ``dS/dt`` (toward the far end when positive); ``S(0) = 0`` and ``|dS/dt| < c``.
    initial_shape : callable
        ``w0(s)`` on ``[0, l0]`` (vectorised), ``w0(0) = w0(l0) = 0``; the material starts at
        rest laterally.

    Returns
    -------
    numpy.ndarray
        ``w`` shaped like ``x``.
    """
    bf, sf, _, bg, sg, _ = _characteristics(x, t, initial_length, wave_speed, travel)
    return 0.5 * (sf * initial_shape(bf) + sg * initial_shape(bg))


def moving_string_velocity(
    x, t: float, *, initial_length: float, wave_speed: float, travel: Travel, initial_slope: Profile
) -> np.ndarray:
    """Exact material lateral velocity ``Dw/Dt = w_t + v w_x`` [m/s] of the moving string.

    ``Dw/Dt = c (G'(s + c t) - F'(s - c t))``. Arguments as for
    :func:`moving_string_displacement`, with ``initial_slope`` the derivative ``w0'(s)`` of the
    initial shape. The Eulerian rate at fixed ``x`` is ``Dw/Dt - v w_x`` (see
    :func:`moving_string_slope`).
    """
    f_prime, g_prime = _derivatives(x, t, initial_length, wave_speed, travel, initial_slope)
    return wave_speed * (g_prime - f_prime)


def moving_string_slope(
    x, t: float, *, initial_length: float, wave_speed: float, travel: Travel, initial_slope: Profile
) -> np.ndarray:
    """Exact slope ``w_x = F'(s - c t) + G'(s + c t)`` [-] of the moving string.

    Arguments as for :func:`moving_string_velocity`.
    """
    f_prime, g_prime = _derivatives(x, t, initial_length, wave_speed, travel, initial_slope)
    return f_prime + g_prime


def _derivatives(x, t, l0, c, travel, initial_slope):
    """``F'(s - c t)`` and ``G'(s + c t)`` at the points ``x`` and time ``t``."""
    bf, sf, jf, bg, sg, jg = _characteristics(x, t, l0, c, travel)
    return 0.5 * sf * jf * initial_slope(bf), 0.5 * sg * jg * initial_slope(bg)
