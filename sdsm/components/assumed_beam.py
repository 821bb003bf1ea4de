"""The assumed-modes basis of a beam (for comparison with SDSM, README, The method §3).

Trial functions alone, no boundary-induced terms: the modes of the untensioned clamped-free
beam of a reference configuration (``cos(b) cosh(b) = -1``),

    phi_j(xi) = cosh(b_j xi) - cos(b_j xi) - s_j (sinh(b_j xi) - sin(b_j xi)),
    s_j = (cosh b_j + cos b_j) / (sinh b_j + sin b_j).

Every trial function has zero value and slope at the start (``x = 0``: the start is clamped
whatever the interfaces say) and zero curvature and third derivative at the end, so the end
displacement and slope are the combinations ``sum_j phi_j(1) q_j`` and ``sum_j phi_j'(1) q_j``
(made linear matching conditions by :mod:`sdsm.assembly.dofs`), while the end bending moment
``EI w_xx`` and shear force ``-EI w_xxx`` at ``x = l`` are zero for every ``N``: the series
converges in energy, not in the end forces (the beam analogue of
:class:`sdsm.components.assumed.AssumedModesBasis`).

Numerics: the hyperbolic terms are evaluated as ``((1 - s) e^{b xi} + (1 + s) e^{-b xi}) / 2``
with ``(1 - s) e^b`` computed without cancellation, so high modes stay accurate to round-off.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from sdsm.basis.quadrature import SINE_DERIVATIVE
from sdsm.components.assumed import TrialModesBasis


def cantilever_roots(n: int) -> np.ndarray:
    """The first ``n`` roots ``b_j`` of ``cos(b) cosh(b) = -1``."""
    from scipy.optimize import brentq  # scipy on use: validating a case never loads it

    out = []
    for j in range(1, n + 1):
        if j <= 8:
            out.append(brentq(lambda y: np.cos(y) + 1.0 / np.cosh(y), (j - 1) * np.pi + 0.1,
                              j * np.pi, xtol=1e-15))
        else:  # cos b = -1/cosh b is below round-off of the asymptote's correction
            out.append((j - 0.5) * np.pi)
    return np.array(out)


class AssumedModesBeamBasis(TrialModesBasis):
    """``n`` clamped-free beam modes; the interface of :class:`sdsm.basis.hermite.BeamBasis`
    with no boundary coordinates."""

    def __init__(self, n: int, quadrature: int | None = None):
        self._trials(n)
        self.even_terms = 0
        self.coordinate_scale = np.ones(self.n)
        b = cantilever_roots(self.n)
        self._b = b
        sh, ch = np.sinh(b), np.cosh(b)
        self._s = (ch + np.cos(b)) / (sh + np.sin(b))
        em = np.exp(-b)
        # (1 - s) e^b = 2 (sin b - cos b - e^-b) / (1 - e^-2b + 2 e^-b sin b)
        self._grow = 2.0 * (np.sin(b) - np.cos(b) - em) / (1.0 - em**2 + 2.0 * em * np.sin(b))
        self._tabulate(quadrature)

    def evaluate(self, xi, derivative: int = 0) -> np.ndarray:
        """``d^k phi_j / dxi^k`` at ``xi``: shape ``(len(xi), n)``."""
        xi = np.atleast_1d(np.asarray(xi, dtype=float))[:, None]
        b, s, d = self._b, self._s, derivative
        # hyperbolic part: ((1 - s) e^{b xi} + (1 + s) e^{-b xi}) / 2, differentiated d times
        hyper = 0.5 * (self._grow * np.exp(b * (xi - 1.0))
                       + (-1.0) ** d * (1.0 + s) * np.exp(-b * xi))
        trig = -SINE_DERIVATIVE[(d + 1) % 4](b * xi) + s * SINE_DERIVATIVE[d % 4](b * xi)
        return b**d * (hyper + trig)

    def end_slopes(self) -> tuple[np.ndarray, np.ndarray]:
        """``(phi_j'(0), phi_j'(1))`` (xi-derivatives)."""
        return self.evaluate(0.0, 1)[0], self.evaluate(1.0, 1)[0]


@lru_cache(maxsize=64)
def assumed_modes_beam_basis(n: int) -> AssumedModesBeamBasis:
    return AssumedModesBeamBasis(n)
