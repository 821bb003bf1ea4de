"""Jerk-limited (7-phase S-curve) point-to-point travel profile of an elevator car.

The seven phases have jerk ``+J, 0, -J, 0, -J, 0, +J``: jerk-up, constant acceleration,
jerk-down, cruise, and the mirrored deceleration. With jerk time ``tj``, constant-acceleration
time ``ta`` and cruise time ``tv``::

    a_peak = J tj,    v_peak = a_peak (tj + ta),    D = v_peak (2 tj + ta) + v_peak tv

Three regimes give the exact distance ``D`` in closed form:

(i)   speed limit reached: ``v_peak = V``; ``tj = A/J`` and ``ta = V/A - A/J`` if
      ``V J >= A^2``, otherwise ``tj = sqrt(V/J)``, ``ta = 0``; then ``tv = D/V - (2 tj + ta)``.
(ii)  speed limit not reached, acceleration reached (``D >= 2 A^3/J^2``): ``tj = A/J``,
      ``tv = 0`` and ``ta`` is the positive root of ``A (tj + ta)(2 tj + ta) = D``.
(iii) neither reached: ``ta = tv = 0``, ``D = 2 J tj^3``, so ``tj = (D / 2J)^(1/3)`` and
      ``a_peak = (D J^2 / 2)^(1/3)``.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np

from sdsm.laws.base import Law

_JERK_SIGNS = (1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0)


def s_curve_times(
    distance: float, max_speed: float, max_acceleration: float, max_jerk: float
) -> tuple[float, float, float]:
    """Jerk, constant-acceleration and cruise times of a rest-to-rest S-curve.

    Parameters
    ----------
    distance : float
        Travel distance [m], > 0.
    max_speed, max_acceleration, max_jerk : float
        Limits V [m/s], A [m/s^2], J [m/s^3], all > 0.

    Returns
    -------
    tuple of float
        ``(tj, ta, tv)`` [s], all >= 0, such that the profile covers exactly ``distance``.
    """
    d, v, a, j = distance, max_speed, max_acceleration, max_jerk
    if v * j >= a * a:
        tj, ta = a / j, max(v / a - a / j, 0.0)
    else:
        tj, ta = math.sqrt(v / j), 0.0
    d_full = v * (2.0 * tj + ta)
    if d >= d_full:  # (i) cruise at max speed
        return tj, ta, (d - d_full) / v
    tj = a / j
    if d >= 2.0 * a * tj * tj:  # (ii) stable root of ta^2 + 3 tj ta + 2 tj^2 - d/a = 0
        ta = 2.0 * (d / a - 2.0 * tj * tj) / (3.0 * tj + math.sqrt(tj * tj + 4.0 * d / a))
        return tj, max(ta, 0.0), 0.0
    return (d / (2.0 * j)) ** (1.0 / 3.0), 0.0, 0.0  # (iii)


def _integrate_phases(durations: tuple[float, ...], jerks: tuple[float, ...]) -> tuple:
    """Position, velocity and acceleration at the start of each constant-jerk phase.

    Returns
    -------
    tuple of tuple of float
        ``(p0, v0, a0)``, each with one entry per phase, starting from rest at 0.
    """
    p, v, a = 0.0, 0.0, 0.0
    p0, v0, a0 = [], [], []
    for h, jerk in zip(durations, jerks):
        p0.append(p)
        v0.append(v)
        a0.append(a)
        p += h * (v + h * (a / 2.0 + h * jerk / 6.0))
        v += h * (a + h * jerk / 2.0)
        a += h * jerk
    return tuple(p0), tuple(v0), tuple(a0)


@dataclass(frozen=True)
class JerkLimitedProfile(Law):
    """Rest-to-rest travel from ``initial`` to ``initial + distance`` with an S-curve.

    Parameters
    ----------
    distance : float
        Signed travel [m], nonzero; negative mirrors the profile.
    max_speed, max_acceleration, max_jerk : float
        Limits [m/s], [m/s^2], [m/s^3], > 0; never exceeded.
    start_time : float
        Departure time [s].
    initial : float
        Position before departure [m].

    Attributes
    ----------
    phases : tuple of float
        The seven phase durations [s] (some may be zero).
    duration : float
        Total trip time [s].
    """

    distance: float
    max_speed: float
    max_acceleration: float
    max_jerk: float
    start_time: float = 0.0
    initial: float = 0.0
    phases: tuple[float, ...] = field(init=False)
    _starts: tuple[float, ...] = field(init=False, repr=False)
    _states: tuple = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.distance) and self.distance != 0.0):
            raise ValueError(f"travel distance must be finite and nonzero, got {self.distance}")
        limits = (self.max_speed, self.max_acceleration, self.max_jerk)
        if not all(math.isfinite(x) and x > 0.0 for x in limits):
            raise ValueError(f"speed, acceleration and jerk limits must be > 0, got {limits}")
        tj, ta, tv = s_curve_times(abs(self.distance), *limits)
        phases = (tj, ta, tj, tv, tj, ta, tj)
        jerks = tuple(s * self.max_jerk for s in _JERK_SIGNS)
        starts = tuple(float(x) for x in self.start_time + np.cumsum((0.0,) + phases))
        object.__setattr__(self, "phases", phases)
        object.__setattr__(self, "_starts", starts)
        object.__setattr__(self, "_states", _integrate_phases(phases, jerks) + (jerks,))
        # the cubic of every stretch of time between two of the starts: at rest at 0 before
        # the first, the seven phases, at rest at |distance| after the last; each is
        # (start, p0, v0, a0, jerk, a0 / 2), as floats (one instant) and as the columns of one
        # array (arrays of times)
        p0, v0, a0, jerk = self._states
        segments = ((starts[0], 0.0, 0.0, 0.0, 0.0, 0.0),)
        segments += tuple(zip(starts, p0, v0, a0, jerk, [a / 2.0 for a in a0]))
        segments += ((starts[-1], abs(self.distance), 0.0, 0.0, 0.0, 0.0),)
        object.__setattr__(self, "_segments", segments)
        object.__setattr__(self, "_segment_table", np.array(segments).T.copy())
        object.__setattr__(self, "_sign", math.copysign(1.0, self.distance))

    @property
    def duration(self) -> float:
        """Total trip time [s]."""
        return float(sum(self.phases))

    @property
    def end_time(self) -> float:
        """Arrival time [s]."""
        return self._starts[-1]

    @property
    def peak_speed(self) -> float:
        """Highest speed magnitude reached [m/s]."""
        tj, ta = self.phases[0], self.phases[1]
        return self.max_jerk * tj * (tj + ta)

    @property
    def peak_acceleration(self) -> float:
        """Highest acceleration magnitude reached [m/s^2]."""
        return self.max_jerk * self.phases[0]

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Times [s] where the jerk jumps: departure, arrival and the switches between them.

        A zero-length phase between two phases of equal jerk (no cruise) gives no breakpoint.
        """
        jerks = self._states[3]
        segments = [(-math.inf, 0.0)]
        segments += [(s, j) for s, j, h in zip(self._starts, jerks, self.phases) if h > 0.0]
        segments.append((self.end_time, 0.0))
        pairs = zip(segments[:-1], segments[1:])
        return tuple(time for (_, before), (time, after) in pairs if after != before)

    def rows(self, t):
        """Profile rows (right-continuous jerk; at rest before and after); see
        :meth:`Law.rows`. The stretch of ``t`` is found by bisection among the phase starts."""
        if isinstance(t, float):
            t0, p0, v0, a0, jerk, half_a0 = self._segments[bisect.bisect_right(self._starts, t)]
        else:
            k = np.searchsorted(self._starts, t, side="right")
            t0, p0, v0, a0, jerk, half_a0 = self._segment_table[:, k]
        dt = t - t0
        sign = self._sign
        pos = sign * (p0 + dt * (v0 + dt * (half_a0 + dt * jerk / 6.0)))
        rates = (sign * (v0 + dt * (a0 + dt * jerk / 2.0)), sign * (a0 + dt * jerk), sign * jerk)
        return (self.initial + pos,) + rates
