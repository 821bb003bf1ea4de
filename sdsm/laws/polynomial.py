"""Polynomial laws in powers of ``t - start_time`` (also used for constant and linear laws)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial import polynomial as npoly

from sdsm.laws.base import N_ROWS, Law


@dataclass(frozen=True)
class Polynomial(Law):
    """Position ``sum_k c_k (t - start_time)**k`` for all t.

    Parameters
    ----------
    coefficients : tuple of float
        ``c0, c1, ...`` in m, m/s, m/s^2, ...; at least one.
    start_time : float
        Time origin of the powers [s].
    """

    coefficients: tuple[float, ...]
    start_time: float = 0.0

    def __post_init__(self) -> None:
        coefficients = tuple(float(c) for c in self.coefficients)
        if not coefficients:
            raise ValueError("Polynomial needs at least one coefficient")
        object.__setattr__(self, "coefficients", coefficients)
        object.__setattr__(self, "start_time", float(self.start_time))
        object.__setattr__(self, "_rows", self._derivative_coefficients())

    def _derivative_coefficients(self) -> tuple[np.ndarray, ...]:
        """Coefficients (plain floats) of the position and its first three derivatives."""
        rows = [np.asarray(self.coefficients, dtype=float)]
        for _ in range(N_ROWS - 1):
            rows.append(npoly.polyder(rows[-1]) if rows[-1].size > 1 else np.zeros(1))
        return tuple(tuple(r.tolist()) for r in rows)

    def rows(self, t):
        """Rows of the polynomial and its derivatives; see :meth:`Law.rows`."""
        tau = t - self.start_time
        return tuple(_horner(c, tau) for c in self._rows)


def _horner(coefficients: tuple[float, ...], x):
    """``sum_k c_k x^k`` by Horner's rule, ``x`` a float or an array (the operations of
    ``numpy.polynomial.polynomial.polyval``)."""
    value = 0.0
    for c in reversed(coefficients):
        value = value * x + c
    return value


def constant(value: float) -> Polynomial:
    """Constant position ``value`` [m]."""
    return Polynomial((value,))


def linear(initial: float, speed: float, start_time: float = 0.0) -> Polynomial:
    """Straight line ``initial + speed * (t - start_time)`` [m] for all t."""
    return Polynomial((initial, speed), start_time)
