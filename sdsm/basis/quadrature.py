"""What every basis shares: cached dimensionless integrals from values at quadrature nodes."""
from __future__ import annotations

import numpy as np


class QuadratureBasis:
    """Mixin for a basis on ``xi in [0, 1]`` that has set ``nodes``, ``weights`` (Gauss
    points mapped to [0, 1]) and ``_table[d, q, i]``, the ``d``-th derivative of function ``i``
    at node ``q`` (d = 0, 1, 2), evaluated once."""

    def integral(self, power: int, da: int, db: int) -> np.ndarray:
        """``I[i, k] = int_0^1 xi^power N_i^(da) N_k^(db) dxi`` (memoised)."""
        cache = self.__dict__.setdefault("_integrals", {})
        key = (power, da, db)
        if key not in cache:
            wp = self.weights * self.nodes**power
            cache[key] = np.einsum("q,qi,qk->ik", wp, self._table[da], self._table[db])
        return cache[key]

    def load(self, power: int = 0, derivative: int = 0) -> np.ndarray:
        """``f[i] = int_0^1 xi^power N_i^(derivative) dxi``."""
        return (self.weights * self.nodes**power) @ self._table[derivative]


SINE_DERIVATIVE = (np.sin, np.cos, lambda a: -np.sin(a), lambda a: -np.cos(a))
"""``d^k/da^k sin(a)`` for k = 0..3."""
