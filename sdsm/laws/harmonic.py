"""Harmonic law with an optional smooth amplitude ramp (building sway)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import polynomial as npoly

from sdsm.laws.base import Law

_SMOOTHSTEP = np.array([0.0, 0.0, 0.0, 0.0, 35.0, -84.0, 70.0, -20.0])
"""Septic smoothstep ``35s^4 - 84s^5 + 70s^6 - 20s^7``: 0 -> 1 with three zero end derivatives."""
_SMOOTHSTEP_ROWS = (_SMOOTHSTEP, npoly.polyder(_SMOOTHSTEP), npoly.polyder(_SMOOTHSTEP, 2),
                    npoly.polyder(_SMOOTHSTEP, 3))

_SMOOTHSTEP_FLOATS = tuple(tuple(c.tolist()) for c in _SMOOTHSTEP_ROWS)


def _horner(coefficients, u):
    """``sum_k c_k u^k`` by Horner's rule, ``u`` a float or an array (the operations of
    ``numpy.polynomial.polynomial.polyval``, so both give the same bits)."""
    value = 0.0
    for c in reversed(coefficients):
        value = value * u + c
    return value


def smoothstep_rows(u):
    """Septic smoothstep and its first three derivatives with respect to ``u``.

    Parameters
    ----------
    u : float or numpy.ndarray
        Normalised time; values outside ``[0, 1]`` are clipped, so the step is 0 before and 1
        after, with zero derivatives outside.

    Returns
    -------
    tuple
        ``S(u)`` and its first three derivatives (floats for a float ``u``).
    """
    if isinstance(u, float):
        s = min(max(u, 0.0), 1.0)
        ends = s == 1.0 or s == 0.0
    else:
        s = np.clip(u, 0.0, 1.0)
        ends = s.size and (np.all(s == 1.0) or np.all(s == 0.0))
    if ends:
        # what the polynomials give there, exactly (integer coefficients): (1, 0, 0, 0) after
        # the ramp, zeros before it
        zero = 0.0 * s
        return (zero + (s if isinstance(s, float) else s[(0,) * s.ndim]), zero, zero, zero)
    return tuple(_horner(c, s) for c in _SMOOTHSTEP_FLOATS)


@dataclass(frozen=True)
class Harmonic(Law):
    """``offset + amplitude * r(t) * sin(2 pi f (t - start_time) + phase)``.

    Parameters
    ----------
    amplitude : float
        Amplitude [m].
    frequency : float
        Frequency [Hz], > 0.
    phase : float
        Phase at ``start_time`` [rad].
    offset : float
        Constant position offset [m].
    start_time : float
        Time origin of the phase and of the ramp [s].
    ramp_time : float
        Ramp duration [s]. With 0, ``r = 1`` for all t (a pure sinusoid, also before
        ``start_time``); with > 0, ``r`` is the septic smoothstep from 0 at ``start_time`` to 1
        at ``start_time + ramp_time`` (C3), so the value before ``start_time`` is ``offset``.
    """

    amplitude: float
    frequency: float
    phase: float = 0.0
    offset: float = 0.0
    start_time: float = 0.0
    ramp_time: float = 0.0

    def __post_init__(self) -> None:
        if not self.frequency > 0.0:
            raise ValueError(f"Harmonic frequency must be > 0 Hz, got {self.frequency}")
        if not self.ramp_time >= 0.0:
            raise ValueError(f"Harmonic ramp_time must be >= 0 s, got {self.ramp_time}")
        omega = 2.0 * math.pi * self.frequency
        rate = 1.0 / self.ramp_time if self.ramp_time != 0.0 else 0.0
        object.__setattr__(self, "_constants", (omega, omega**2, omega**3, rate, rate**2,
                                                rate**3))

    def rows(self, t):
        """Rows with the exact product-rule terms of the ramp; see :meth:`Law.rows`."""
        tau = t - self.start_time
        omega, omega2, omega3, rate, rate2, rate3 = self._constants
        theta = omega * tau + self.phase
        sin, cos = np.sin(theta), np.cos(theta)  # NumPy's at one instant too: the same bits
        if isinstance(tau, float):
            sin, cos = float(sin), float(cos)
        s1, s2, s3 = omega * cos, -omega2 * sin, -omega3 * cos
        a = self.amplitude
        if self.ramp_time == 0.0:
            r0, r1, r2, r3 = 1.0, 0.0, 0.0, 0.0
        else:
            h0, h1, h2, h3 = smoothstep_rows(tau / self.ramp_time)
            # (1/T)^k underflows to 0 where T^k would overflow
            r0, r1, r2, r3 = h0 * 1.0, h1 * rate, h2 * rate2, h3 * rate3
        return (self.offset + a * r0 * sin, a * (r1 * sin + r0 * s1),
                a * (r2 * sin + 2.0 * r1 * s1 + r0 * s2),
                a * (r3 * sin + 3.0 * r2 * s1 + 3.0 * r1 * s2 + r0 * s3))

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Ramp start and end [s] (the fourth derivative jumps there); empty without ramp."""
        if self.ramp_time == 0.0:
            return ()
        return (self.start_time, self.start_time + self.ramp_time)
