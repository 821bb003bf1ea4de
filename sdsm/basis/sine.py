"""Boundary-induced terms plus an internal sine series on the mapped domain ``xi in [0, 1]``.

The shape functions, in this order, are

    N_0 = 1 - xi                         (boundary-induced: displacement of the start, x = 0)
    N_1 = xi                             (boundary-induced: displacement of the end,   x = l)
    N_2 = C_0(xi) - P_n C_0              (boundary-induced: d2w/dxi2 at the start)
    N_3 = C_1(xi) - P_n C_1              (boundary-induced: d2w/dxi2 at the end)
    N_{3+j} = sin(j pi xi)               (internal, j = 1..n; zero, with zero second
                                          derivative, at both ends)

so the first two generalized coordinates *are* the end displacements and every matching
condition at an end is a relation between generalized coordinates (README, The method §3). The two
curvature terms carry the end values of the second derivative, which the internal sines cannot
represent; with them the remainder the sines expand is smooth up to its second derivative at the
ends, its coefficients fall like ``j^-5`` and the series for the slope (and so the end force
``EA u_x`` or ``P w_x``) converges uniformly and fast. ``curvature=False`` keeps only the linear
terms (the plain form of The method §3 in the README).

Here ``C_0 = ((1 - xi)^3 - (1 - xi)) / 6`` and ``C_1 = (xi^3 - xi) / 6`` are the cubics with zero
end values and unit second derivative at one end, and ``P_n C`` their L2 projection onto the
``n`` internal sines. Removing the projection changes neither the span, nor the end values, nor
the end curvatures (the sines have none), but makes the curvature terms orthogonal to every
internal term: the raw cubics are almost in the span of the sines (their sine coefficients fall
like ``j^-3``) and would make the mass matrix ill-conditioned (condition number ~1e8 at n = 8).

Values and derivatives are evaluated once at Gauss-Legendre nodes; the dimensionless integrals
``int xi^p N_i^(a) N_k^(b) dxi`` are computed once per basis and memoised, so a time step only
combines cached arrays with scalar factors of ``l(t)`` and its rates.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from sdsm.basis.quadrature import SINE_DERIVATIVE, QuadratureBasis


class SineBasis(QuadratureBasis):
    """Linear boundary-induced terms plus ``n`` internal sines.

    Parameters
    ----------
    n : int
        Number of internal trial functions.
    quadrature : int, optional
        Number of Gauss-Legendre nodes; default ``2 n + 40``, which integrates every product
        of two basis functions and a polynomial weight of degree <= 2 to round-off.
    """

    def __init__(self, n: int, curvature: bool = True, quadrature: int | None = None):
        self.n = int(n)
        self.curvature = bool(curvature)
        self.boundary_labels = ("start", "end") + (
            ("start_curvature", "end_curvature") if curvature else ())
        self.n_boundary = len(self.boundary_labels)
        self.size = self.n_boundary + self.n
        nq = quadrature or 2 * self.n + 40
        x, w = np.polynomial.legendre.leggauss(nq)
        self.nodes = 0.5 * (x + 1.0)
        self.weights = 0.5 * w
        # sine coefficients of the two cubics: c[j, e] = 2 int C_e sin(j pi xi) dxi
        sines = np.sin(np.outer(self.nodes, np.pi * np.arange(1, self.n + 1)))
        self._projection = 2.0 * (sines * self.weights[:, None]).T @ _cubic(self.nodes, 0)
        # (derivative order, node, function)
        self._table = np.stack([self.evaluate(self.nodes, d) for d in range(3)])

    @property
    def labels(self) -> tuple[str, ...]:
        return self.boundary_labels + tuple(f"sin{j}" for j in range(1, self.n + 1))

    def evaluate(self, xi, derivative: int = 0) -> np.ndarray:
        """Shape functions (or their ``derivative``-th xi-derivative) at ``xi``: shape
        ``(len(xi), size)``."""
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        k = np.pi * np.arange(1, self.n + 1)
        arg = np.outer(xi, k)
        if not 0 <= derivative <= 3:
            raise ValueError("derivatives up to order 3 are available")
        internal = (k**derivative) * SINE_DERIVATIVE[derivative](arg)
        columns = [_linear(xi, derivative)]
        if self.curvature:
            columns.append(_cubic(xi, derivative) - internal @ self._projection)
        return np.concatenate(columns + [internal], axis=1)





def _linear(xi: np.ndarray, d: int) -> np.ndarray:
    """``(1 - xi, xi)`` and derivatives."""
    if d == 0:
        return np.stack([1.0 - xi, xi], axis=1)
    if d == 1:
        return np.stack([-np.ones_like(xi), np.ones_like(xi)], axis=1)
    return np.zeros((xi.size, 2))


def _cubic(xi: np.ndarray, d: int) -> np.ndarray:
    """``(((1-xi)^3 - (1-xi))/6, (xi^3 - xi)/6)`` and derivatives."""
    u = 1.0 - xi
    rows = (
        ((u**3 - u) / 6.0, (xi**3 - xi) / 6.0),
        (-(3.0 * u**2 - 1.0) / 6.0, (3.0 * xi**2 - 1.0) / 6.0),
        (u, xi),
        (-np.ones_like(xi), np.ones_like(xi)),
    )[d]
    return np.stack(rows, axis=1)


@lru_cache(maxsize=64)
def sine_basis(n: int, curvature: bool = True) -> SineBasis:
    """A shared, cached basis with ``n`` internal sines."""
    return SineBasis(n, curvature)
