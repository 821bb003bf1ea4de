"""A rail profile ``r(s)`` seen at a moving shoe's position ``s(t)``: a law of time.

With ``s(t)`` and its rates ``s', s'', s'''`` (an affine combination of laws plus the shoe's
offset) and the profile's derivatives ``r^(k)(s)``, the chain rule gives the four rows

    r(s),   r' s',   r'' s'^2 + r' s'',   r''' s'^3 + 3 r'' s' s'' + r' s''',

so the support displacement, rate and acceleration that the assembly needs are exact for the
given profile. Profiles: :class:`HarmonicRail` (``A sin(2 pi s / L + phase)``) or a
:class:`~sdsm.laws.tabulated.Tabulated` spline of (position, value) samples, whose rows are the
profile's derivatives in ``s``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sdsm.laws.base import Law, as_times, is_instant, stack_rows


@dataclass(frozen=True)
class HarmonicRail:
    """``r(s) = amplitude sin(2 pi s / wavelength + phase)``; :meth:`evaluate` gives ``r`` and
    its first three derivatives in ``s`` (rows, like a law of ``s``)."""

    amplitude: float
    wavelength: float
    phase: float = 0.0

    def evaluate(self, s):
        s = as_times(s)
        k = 2.0 * math.pi / self.wavelength
        a = k * s + self.phase
        sn, cs = np.sin(a), np.cos(a)
        amp = self.amplitude
        return stack_rows((amp * sn, amp * k * cs, -amp * k * k * sn, -amp * k**3 * cs),
                          s.shape)

    @property
    def domain(self) -> tuple[float, float]:
        return (-math.inf, math.inf)


@dataclass(frozen=True, eq=False)
class RailLaw(Law):
    """``r(s(t))`` with ``s(t) = offset + position(t)``; rows by the chain rule (module
    docstring). ``profile.evaluate(s)`` returns ``r`` and its derivatives in ``s``."""

    profile: object
    position: Law
    offset: float = 0.0

    def rows(self, t):
        """``r(s(t))`` and its time derivatives by the chain rule; see :meth:`Law.rows`."""
        p = self.position.rows(t)
        s, v, a, j = p[0] + self.offset, p[1], p[2], p[3]
        r = self.profile.evaluate(s)
        rows = (r[0], r[1] * v, r[2] * v * v + r[1] * a,
                r[3] * (v * v * v) + 3.0 * r[2] * v * a + r[1] * j)
        if is_instant(t):
            return tuple(float(x) for x in rows)
        return rows

    @property
    def domain(self) -> tuple[float, float]:
        return self.position.domain

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return self.position.breakpoints

    def positions(self, times) -> np.ndarray:
        """The shoe's positions ``s`` [m] along the rail at ``times``."""
        return self.position.rows(np.asarray(times, dtype=float))[0] + self.offset
