"""Boundary-induced terms for end displacements, slopes and even end derivatives, plus internal
trial functions, on ``xi in [0, 1]``: the basis of the Euler-Bernoulli beam (README, The method §3).

The shape functions, in this order, are

    N_0, N_1                                 w at the start (x = 0) / end (x = l)
    N_2, N_3                                 dw/dxi at the start / end
    N_4, N_5                                 d2w/dxi2 at the start / end    (``even_terms >= 1``)
    N_6, N_7                                 d4w/dxi4 at the start / end    (``even_terms >= 2``)
    N_{nb-1+j} = phi_j = sin(j pi xi) - j / (j + 2) sin((j + 2) pi xi),  j = 1..n  (internal)

Every function has the value 1 in its own end quantity and 0 in all the others (end values,
end slopes, and the even end derivatives carried, the latter up to a fixed scale, see below),
so the boundary coordinates *are* those end quantities of ``w(xi)`` and a clamped end is simply
"displacement coordinate = 0 and slope coordinate = 0" (README, The method §3). The internal functions
vanish at both ends together with their slope and every even derivative.

Slope coordinates are xi-derivatives
------------------------------------
The slope coordinates are ``dw/dxi`` [m] at the ends, not ``w_x``: the physical slope is
``w_x = (dw/dxi) / l(t)``. With that choice every shape function depends on ``xi`` only, so the
Eulerian Galerkin form of :mod:`sdsm.components.distributed` (constant dimensionless integrals
times scalar functions of ``l(t)`` and its rates) holds unchanged. A zero slope (clamped end,
the ``fixed_slope`` interface) is the same condition in either unit. Coupling the end slope
to a body rotation ``theta`` would be the relation ``Q_slope = -l(t) theta``, whose coefficient
depends on time (the constraint elimination assumes constant coefficients), so such an end
(``slope_join``) gets the physical slope ``w_x`` as coordinate instead, its shape function
carrying the factor ``l(t)`` (:mod:`sdsm.components.physical_slope`). Likewise the even-derivative
coordinates are ``d2w/dxi2 = l^2 w_xx`` and ``d4w/dxi4 = l^4 w_xxxx``.

Scaled coordinates of the even derivatives
------------------------------------------
The functions that carry ``d2w/dxi2`` and ``d4w/dxi4`` at the ends are tiny: within the span
they can be localised at the ends and oscillate at the highest sine frequency, so a unit fourth
derivative costs a displacement of order ``(pi (n + 2))^-4``. With the end derivatives
themselves as coordinates the stiffness matrix would have a condition number of ``1e15`` at
``n = 10`` (the same effect as in :mod:`sdsm.basis.sine`, one derivative order higher). The
functions are therefore normalised to unit ``L2`` norm, and their coordinates are
``coordinate_scale[b] * d(2k)w/dxi(2k)`` at the end (``coordinate_scale`` is 1 for the
displacement, slope and internal terms). No interface acts on these coordinates; the end
bending moment and shear force are recovered from the fields, which is where they converge.

Why this span
-------------
The span is ``{1 - xi, xi, E_1 .. E_K (at both ends), sin(pi xi) .. sin((n + 2) pi xi)}``;
the slopes need no polynomial of their own because the ``n + 2`` sines have end slopes. A sine
series only "sees" the even end derivatives of the function it expands (its odd extension is
smooth up to the first even derivative that does not vanish at an end), so the polynomials
``E_k`` carry the end values of ``w, w'', w'''', ...``: ``E_k`` has ``E_k^(2i) = E_(k-i)``, zero at both ends
except ``E_k^(2k) = 1`` at one end (``E_0 = xi`` or ``1 - xi``). With the end values of
``w, w'', w''''`` carried the remainder's sine coefficients fall like ``j^-7``, so the series
for ``w''`` (bending moment) and ``w'''`` (shear force) converge uniformly (measured on the
static clamped tensioned beam: end moment error ~ N^-3.7, end shear ~ N^-2.8). With
``even_terms = 0`` (the plain Hermite form) every shape function has zero curvature at both
ends, so a clamped end moment is never represented and the frequencies of a clamped beam
converge only like ``1/N``.

The boundary-induced terms are taken in the ``L2`` orthogonal complement of the internal span
(so the mass matrix is block diagonal between boundary and internal terms): that complement is
spanned by the polynomials with their projection onto the ``n + 2`` sines removed (as
:mod:`sdsm.basis.sine` does, for the same reason: the raw polynomials are almost in the span of
the sines and would make the mass matrix ill-conditioned) and by the two sine series
``sum_j j sin(j pi xi)``, ``sum_j (-1)^j j sin(j pi xi)`` that carry the end slopes; each
boundary term is the combination of those with the required end quantities. The internal
``phi_j`` are the simple combinations ``sin(j pi xi) - j/(j+2) sin((j+2) pi xi)`` of that span
with zero end slopes (mass-matrix condition number of order ``n^2``).

Values and derivatives are evaluated once at Gauss-Legendre nodes; the dimensionless integrals
``int xi^p N_i^(a) N_k^(b) dxi`` are memoised.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.polynomial import Polynomial
from sdsm.basis.quadrature import SINE_DERIVATIVE, QuadratureBasis

MAX_DERIVATIVE = 6


def even_polynomials(levels: int) -> list[Polynomial]:
    """``E_0 = xi`` and ``E_k`` with ``E_k'' = E_(k-1)``, ``E_k(0) = E_k(1) = 0``."""
    out = [Polynomial([0.0, 1.0])]
    for _ in range(levels):
        p = out[-1].integ(2)  # zero value and slope at 0
        out.append(p - Polynomial([0.0, p(1.0)]))
    return out


class BeamBasis(QuadratureBasis):
    """Hermite-type boundary-induced terms plus ``n`` internal functions (see module docstring).

    Parameters
    ----------
    n : int
        Number of internal trial functions (the span holds ``n + 2`` sines).
    even_terms : int
        How many even end derivatives (``w''``, ``w''''``, ...) are carried as boundary
        coordinates, ``0 .. 2``; default 2 (curvature and fourth derivative).
    quadrature : int, optional
        Number of Gauss-Legendre nodes; default ``2 (n + 2) + 40``.
    """

    def __init__(self, n: int, even_terms: int = 2, quadrature: int | None = None):
        self.n = int(n)
        self.even_terms = int(even_terms)
        if self.n < 1 or not 0 <= self.even_terms <= 2:
            raise ValueError("BeamBasis needs n >= 1 and 0 <= even_terms <= 2")
        m = self.n + 2
        self.n_sines = m
        labels = ["start", "end", "start_slope", "end_slope"]
        for k in range(1, self.even_terms + 1):
            name = "curvature" if k == 1 else f"d{2 * k}"
            labels += [f"start_{name}", f"end_{name}"]
        self.boundary_labels = tuple(labels)
        self.n_boundary = len(labels)
        self.size = self.n_boundary + self.n
        # raw functions: polynomials (start, end) for each level k = 0..K, then m sines
        even = even_polynomials(self.even_terms)
        self._polys = []
        for p in even:
            self._polys += [p(Polynomial([1.0, -1.0])), p]  # start: p(1 - xi), end: p(xi)
        n_p = len(self._polys)
        nq = quadrature or 2 * m + 40
        x, w = np.polynomial.legendre.leggauss(nq)
        self.nodes = 0.5 * (x + 1.0)
        self.weights = 0.5 * w
        raw_nodes = self._raw(self.nodes, 0)
        sines = raw_nodes[:, n_p:]
        A = np.zeros((n_p + m, self.size))
        # internal terms phi_j: zero end values, slopes and even derivatives
        for j in range(1, self.n + 1):
            col = self.n_boundary + j - 1
            A[n_p + j - 1, col] = 1.0
            A[n_p + j + 1, col] = -j / (j + 2.0)
        # the orthogonal complement of the internal span: the polynomials with their sine
        # projection removed, and the two sine series that carry the end slopes
        Z = np.zeros((n_p + m, n_p + 2))
        for r in range(n_p):
            Z[r, r] = 1.0
            Z[n_p:, r] = -2.0 * (sines * self.weights[:, None]).T @ raw_nodes[:, r]
        k = np.arange(1, m + 1)
        Z[n_p:, n_p] = k / np.linalg.norm(k)
        Z[n_p:, n_p + 1] = (-1.0) ** k * k / np.linalg.norm(k)
        C = self._end_functionals() @ Z
        rows = 1.0 / np.abs(C).max(axis=1)  # equilibrate: the end derivatives differ in scale
        A[:, : self.n_boundary] = Z @ np.linalg.solve(C * rows[:, None], np.diag(rows))
        # the even-derivative terms are normalised to unit L2 norm (see "Scaled coordinates")
        self.coordinate_scale = np.ones(self.size)
        for col in range(4, self.n_boundary):
            norm = np.sqrt(self.weights @ (raw_nodes @ A[:, col]) ** 2)
            A[:, col] /= norm
            self.coordinate_scale[col] = norm
        self._A = A
        self._table = np.stack([self.evaluate(self.nodes, d) for d in range(3)])

    @property
    def labels(self) -> tuple[str, ...]:
        return self.boundary_labels + tuple(f"phi{j}" for j in range(1, self.n + 1))

    def _end_functionals(self) -> np.ndarray:
        """Rows: the boundary quantities (labels order) of the raw functions."""
        ends = np.array([0.0, 1.0])
        rows = [self._raw(ends, 0), self._raw(ends, 1)]
        rows += [self._raw(ends, 2 * k) for k in range(1, self.even_terms + 1)]
        return np.concatenate(rows)

    def _raw(self, xi: np.ndarray, d: int) -> np.ndarray:
        j = np.arange(1, self.n_sines + 1)
        k = np.pi * j
        # near xi = 1 evaluate through the reflection xi -> 1 - xi, so that the sines and their
        # even derivatives vanish to round-off at the end too (sin(j pi) is not 0 in floating
        # point, and the fourth derivative multiplies it by (j pi)^4)
        far = (xi > 0.5)[:, None]
        near = SINE_DERIVATIVE[d % 4](np.outer(xi, k))
        reflected = SINE_DERIVATIVE[d % 4](np.outer(1.0 - xi, k)) * (
            (-1.0) ** (j + 1 + d))[None, :]
        sines = (k**d) * np.where(far, reflected, near)
        polys = np.stack([p.deriv(d)(xi) if d else p(xi) for p in self._polys], axis=1)
        return np.concatenate([polys, sines], axis=1)

    def evaluate(self, xi, derivative: int = 0) -> np.ndarray:
        """Shape functions (or their ``derivative``-th xi-derivative) at ``xi``: shape
        ``(len(xi), size)``."""
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        if not 0 <= derivative <= MAX_DERIVATIVE:
            raise ValueError(f"derivatives up to order {MAX_DERIVATIVE} are available")
        return self._raw(xi, derivative) @ self._A





@lru_cache(maxsize=64)
def beam_basis(n: int, even_terms: int = 2) -> BeamBasis:
    """A shared, cached beam basis with ``n`` internal functions."""
    return BeamBasis(n, even_terms)
