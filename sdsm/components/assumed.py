"""The assumed-modes basis (for comparison with SDSM, README, The method §3).

Trial functions alone, no boundary-induced terms: ``phi_j(xi) = sin((2j - 1) pi xi / 2)``, the
modes of a fixed-start / free-end string or rod of a reference configuration. Every trial
function vanishes at the start (``x = 0``) and has zero slope at the end: the end displacement
is the combination ``w(1) = sum_j phi_j(1) q_j = sum_j (-1)^(j+1) q_j`` (made a linear matching
condition by the point maps of :mod:`sdsm.assembly.dofs`), and the slope at the end, hence the
end force ``P w_x`` or ``EA u_x``, is zero for every ``N``: the series converges in energy but
not in the end force.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from sdsm.basis.quadrature import SINE_DERIVATIVE, QuadratureBasis


class TrialModesBasis(QuadratureBasis):
    """What the assumed-modes bases share: ``n`` trial functions ``mode1 .. mode<n>``, no
    boundary coordinates, Gauss tables of derivatives 0..2; a subclass defines ``evaluate``."""

    assumed_modes = True

    def _trials(self, n: int) -> None:
        self.n = int(n)
        self.boundary_labels = ()
        self.n_boundary = 0
        self.size = self.n

    def _tabulate(self, quadrature: int | None) -> None:
        x, w = np.polynomial.legendre.leggauss(quadrature or 2 * self.n + 40)
        self.nodes, self.weights = 0.5 * (x + 1.0), 0.5 * w
        self._table = np.stack([self.evaluate(self.nodes, d) for d in range(3)])

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(f"mode{j}" for j in range(1, self.n + 1))

    def end_values(self) -> tuple[np.ndarray, np.ndarray]:
        """``(phi_j(0), phi_j(1))``."""
        return self.evaluate(0.0)[0], self.evaluate(1.0)[0]


class AssumedModesBasis(TrialModesBasis):
    """``n`` trial functions ``sin((2j - 1) pi xi / 2)``, the same interface as
    :class:`sdsm.basis.sine.SineBasis` with no boundary coordinates."""

    def __init__(self, n: int, quadrature: int | None = None):
        self._trials(n)
        self.curvature = False
        self._tabulate(quadrature)

    def evaluate(self, xi, derivative: int = 0) -> np.ndarray:
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        k = 0.5 * np.pi * (2.0 * np.arange(1, self.n + 1) - 1.0)
        return (k**derivative) * SINE_DERIVATIVE[derivative](np.outer(xi, k))


@lru_cache(maxsize=64)
def assumed_modes_basis(n: int) -> AssumedModesBasis:
    return AssumedModesBasis(n)
