"""The beam basis with boundary-layer terms: :mod:`sdsm.basis.hermite`'s span plus decaying
exponentials at the ends, for tensioned beams whose bending is confined to thin end layers.

Why
---
A clamped end of a tensioned beam ``EI w'''' - P w'' + rho w_tt = q`` has a boundary layer: the
string-like outer solution meets the clamp through a term ``exp(-kappa x)``,
``kappa = sqrt(P / EI)``, of width ``1 / kappa``. In ``xi = x / l`` its rate is
``K = kappa l``; a hoist rope has ``K`` from ``1e2`` to ``1e4``. The end bending moment
``EI w_xx(0) ~ sqrt(EI P) w_x(outer)`` lives entirely in that layer, so a sine series needs
about ``K`` terms for it (the moment error at 10 internal terms is 0.33 at ``K = 100``). The
exponentials themselves are in this span, and the Galerkin solution then carries the layer with
a few coordinates whatever ``K`` is.

The span
--------
``{E_k(1 - xi), E_k(xi) (k = 0..even_terms), sin(j pi xi) (j = 1..n + 2),
exp(-K_a xi) (a: start rates), exp(-K_b (1 - xi)) (b: end rates)}``, the first two groups as
in :class:`~sdsm.basis.hermite.BeamBasis`. The rates are fixed numbers in ``xi``: the
component's matrices stay constant dimensionless integrals times scalar factors of ``l(t)``.
A length or a tension that changes during a run changes ``K(t) = l(t) sqrt(P_end(t) / EI)``;
:func:`layer_rates` then spreads the rates of each end geometrically over the range the run
covers, and the exponential sums approximate every ``exp(-K xi)`` with ``K`` in between.

Shape functions, in this order:

    N_0, N_1          w at the start / end        (unit there, zero value and slope elsewhere)
    N_2, N_3          dw/dxi at the start / end
    N_4 .. N_{3+r}    boundary-layer terms: zero value and slope at both ends
    N_{4+r+j}         phi_j = sin(j pi xi) - j / (j + 2) sin((j + 2) pi xi), j = 1..n

so the first four coordinates are the end displacements and slopes, exactly as for the Hermite
basis, and every interface and ``slope_join`` works unchanged. The ``r <= 2 even_terms +
(number of rates)`` terms in between span everything else with zero end values and slopes
(the even-derivative polynomials and the exponentials); they are ``L2``-orthonormal and
orthogonal to the internal terms, and ``N_0 .. N_3`` are orthogonal to all functions with zero
end values and slopes. The mass matrix is therefore block diagonal (4 | r | n) with an identity
middle block, whatever the rates: a layer term with zero end value and slope must contain a
smooth part ``K`` times larger than its layer (``exp(-K xi) - 1 + K xi`` near the end), and
plain end-quantity terms as in the Hermite basis would make it nearly parallel to the slope
term (mass-matrix condition ``~ K^3``). No interface acts on the middle coordinates; bending
moment and shear force are recovered from the fields.

A rate below ``MIN_RATE`` is dropped: there the layer is as wide as the beam, the
polynomials hold it (measured end-moment error 2.4e-6 at ``K = 1`` with 6 internal terms and
no layer term) and the exponential would be nearly in their span.

How far fixed rates reach
-------------------------
With the rate equal to ``K`` the Galerkin solution of the clamped beam's static problem has
the end moment to 1e-10 for any ``K`` from 2 to 1e4. With ``K`` between fixed rates the
exponential sums approximate the layer only so well: with 20 functions (4 rates per end, 4
internal terms) over ``K_max / K_min`` = 1.2, 1.5, 2, 4, 30 the end moment ``EI w''`` of the
expansion is off by 1e-6, 2.4e-5, 2.1e-4, 3.2e-3, 8e-2 (measured). The end moment as the
reaction at the slope coordinate (:func:`sdsm.assembly.reactions.end_moments`) converges with
the square of that approximation: with 5 rates per end and 2 internal terms (20 functions)
over a hoist's travel, 8 to 298 m (``K_max / K_min`` = 37), it is within 7e-4 of the exact
static moment at ``kappa`` = 5 to 33 1/m, where ``EI w''`` is 3 to 4 % off. A run whose
``K`` changes more than tenfold therefore needs 5 or 6 rates per end, and its end moments are
the reactions.

Near-dependent directions (a rate below about 5, which the polynomials already nearly span,
or two close rates) are dropped by an SVD of the middle block: the span is the same to
``DEPENDENT``, and the basis then has fewer functions.

Integrals
---------
``int xi^p N_i^(a) N_k^(b) dxi`` are sums of products of exponentials, polynomials and sines
(closed forms exist but are long; the product of two layers alone has ``exp(-(K_a + K_b) xi)``).
They are computed by composite Gauss-Legendre quadrature, ``PANEL_NODES`` nodes per panel, on
panels graded geometrically towards both ends: the first panel has width ``1 / K_max``, each
next one twice the width of everything before it, up to the width ``1 / (2 (n + 2))``; then
equal panels to the middle. On a panel ``[a, 2a]`` ``exp(-K x)`` is ``exp(-K a)`` times an
entire function of ``K a`` whose polynomial approximation of degree ``2 * PANEL_NODES - 1``
is accurate to round-off relative to the panel's share of ``int exp(-K x) = 1 / K`` (the
Bernstein-ellipse bound of Gauss quadrature, with the factor ``exp(-K a)``), and a sine turns
by at most ``pi / 2`` across a middle panel. Every exponential is evaluated with a non-positive
argument (``exp(-K xi)``, ``exp(-K (1 - xi))``), so nothing overflows for any ``K``; below
``1e-308`` it underflows to 0, which is its value to round-off. The test module checks the
quadrature against the closed forms of ``int exp(-2 K xi)``, ``int xi^2 exp(-2 K xi)``,
``int exp(-K xi) sin(j pi xi)`` and ``int exp(-K xi) exp(-K (1 - xi))`` for ``K`` up to 1e5.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.polynomial import Polynomial

from sdsm.basis.hermite import even_polynomials
from sdsm.basis.quadrature import SINE_DERIVATIVE, QuadratureBasis

MAX_DERIVATIVE = 4
PANEL_NODES = 20
MIN_RATE = 2.0
"""Rates ``K`` [-] below this are left to the polynomials (see the module docstring)."""
MAX_RATES = 6
"""Most rates per end [-]."""
DEPENDENT = 1e-8
"""Relative size [-] below which a middle direction counts as in the span of the others."""


def graded_quadrature(rate: float, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights on ``[0, 1]``: composite Gauss-Legendre on panels graded towards both
    ends for the largest rate ``rate`` and ``m`` sines (see the module docstring)."""
    x, w = np.polynomial.legendre.leggauss(PANEL_NODES)
    x, w = 0.5 * (x + 1.0), 0.5 * w
    wide = 0.5 / (m + 2)
    edges = [0.0]
    step = min(1.0 / max(rate, 1.0), wide)
    while edges[-1] + step < 0.5:
        edges.append(edges[-1] + step)
        step = min(2.0 * edges[-1], wide)
    edges.append(0.5)
    half = np.array(edges)
    edges = np.concatenate([half, 1.0 - half[-2::-1]])
    a, h = edges[:-1, None], np.diff(edges)[:, None]
    return (a + h * x).ravel(), (h * w).ravel()


def layer_rates(k_min: float, k_max: float, count: int) -> tuple[float, ...]:
    """Rates for ``K`` in ``[k_min, k_max]`` [-]: one (their geometric mean) when the range is
    a point, else ``count`` Chebyshev points of ``log K`` over it (closer to the ends of the
    range than equal steps, which halves the largest error measured between the rates); the
    part of the range below :data:`MIN_RATE` dropped."""
    lo, hi = max(float(k_min), MIN_RATE), max(float(k_max), MIN_RATE)
    if hi <= MIN_RATE:
        return ()
    if count == 1 or hi <= lo * (1.0 + 1e-9):
        return (float(np.sqrt(lo * hi)),)
    t = np.cos((2.0 * np.arange(count) + 1.0) * np.pi / (2.0 * count))
    mid, half = 0.5 * np.log(lo * hi), 0.5 * np.log(hi / lo)
    return tuple(float(k) for k in np.exp(mid + half * t[::-1]))


class LayerBeamBasis(QuadratureBasis):
    """The beam basis with boundary-layer exponentials (see the module docstring).

    Parameters
    ----------
    n : int
        Number of internal trial functions (the span holds ``n + 2`` sines).
    start_rates, end_rates : tuple of float
        Rates ``K`` of ``exp(-K xi)`` (start) and ``exp(-K (1 - xi))`` (end), in ``xi``.
    even_terms : int
        Even-derivative polynomial levels (as in the Hermite basis), ``0 .. 2``; default 2.
    """

    assumed_modes = False

    def __init__(self, n: int, start_rates=(), end_rates=(), even_terms: int = 2):
        self.n = int(n)
        self.even_terms = int(even_terms)
        if self.n < 1 or not 0 <= self.even_terms <= 2:
            raise ValueError("LayerBeamBasis needs n >= 1 and 0 <= even_terms <= 2")
        self.start_rates = tuple(float(k) for k in start_rates)
        self.end_rates = tuple(float(k) for k in end_rates)
        if any(not (np.isfinite(k) and k > 0.0) for k in self.start_rates + self.end_rates):
            raise ValueError("boundary-layer rates must be finite and > 0")
        m = self.n + 2
        self.n_sines = m
        self._polys = []
        for p in even_polynomials(self.even_terms):
            self._polys += [p(Polynomial([1.0, -1.0])), p]
        n_p = len(self._polys)
        rates = self.start_rates + self.end_rates
        self.nodes, self.weights = graded_quadrature(max(rates, default=1.0), m)
        raw = self._raw(self.nodes, 0)
        nr = raw.shape[1]
        sines = raw[:, n_p:n_p + m]
        # the complement of the internal span: polynomials and exponentials with their sine
        # projection removed (2 int f sin(j pi xi), the sines being orthogonal), and the two
        # sine series that carry the end slopes
        smooth = [r for r in range(nr) if not n_p <= r < n_p + m]
        Z = np.zeros((nr, len(smooth) + 2))
        for c, r in enumerate(smooth):
            Z[r, c] = 1.0
            Z[n_p:n_p + m, c] = -2.0 * (sines * self.weights[:, None]).T @ raw[:, r]
        k = np.arange(1, m + 1)
        Z[n_p:n_p + m, -2] = k / np.linalg.norm(k)
        Z[n_p:n_p + m, -1] = (-1.0) ** k * k / np.linalg.norm(k)
        root = np.sqrt(self.weights)[:, None]
        F = root * (raw @ Z)
        Z = Z / np.linalg.norm(F, axis=0)
        F = root * (raw @ Z)
        # end values and slopes of the complement; its null space is the middle block
        ends = np.array([0.0, 1.0])
        E = np.concatenate([self._raw(ends, 0), self._raw(ends, 1)]) @ Z
        E = E / np.abs(E).max(axis=1, keepdims=True)
        _, s, vt = np.linalg.svd(E)
        if s[-1] < 1e-12 * s[0]:
            raise ValueError("boundary-layer basis: end conditions are degenerate")
        v_range, v_null = vt[:4].T, vt[4:].T
        # directions nearly in the span of the others (a small rate next to the polynomials,
        # two close rates) are dropped: they add nothing to the span and would amplify
        # round-off by 1 / s_k. The SVD (numpy: `sdsm validate` builds the bases without
        # scipy) gives the kept span's L2-orthonormal basis q_mid directly
        q_mid, sv, vt_mid = np.linalg.svd(F @ v_null, full_matrices=False)
        keep = int(np.count_nonzero(sv > DEPENDENT * sv[0]))
        q_mid = q_mid[:, :keep]
        mid = Z @ v_null @ (vt_mid[:keep].T / sv[:keep])
        # the end terms: orthogonal to everything with zero end values and slopes
        f_end = F @ v_range
        end = Z @ v_range - mid @ (q_mid.T @ f_end)
        ends4 = np.concatenate([self._raw(ends, 0), self._raw(ends, 1)]) @ end
        end = end @ np.linalg.inv(ends4)
        self.boundary_labels = ("start", "end", "start_slope", "end_slope") + tuple(
            f"layer{i}" for i in range(1, keep + 1))
        self.n_boundary = len(self.boundary_labels)
        self.size = self.n_boundary + self.n
        self.coordinate_scale = np.ones(self.size)
        internal = np.zeros((nr, self.n))
        for j in range(1, self.n + 1):
            internal[n_p + j - 1, j - 1] = 1.0
            internal[n_p + j + 1, j - 1] = -j / (j + 2.0)
        self._A = np.concatenate([end, mid, internal], axis=1)
        self._table = np.stack([self.evaluate(self.nodes, d) for d in range(3)])

    @property
    def labels(self) -> tuple[str, ...]:
        return self.boundary_labels + tuple(f"phi{j}" for j in range(1, self.n + 1))

    def _raw(self, xi: np.ndarray, d: int) -> np.ndarray:
        j = np.arange(1, self.n_sines + 1)
        k = np.pi * j
        # near xi = 1 through the reflection xi -> 1 - xi, so that the sines and their even
        # derivatives vanish to round-off at the end too (as in the Hermite basis)
        far = (xi > 0.5)[:, None]
        near = SINE_DERIVATIVE[d % 4](np.outer(xi, k))
        reflected = SINE_DERIVATIVE[d % 4](np.outer(1.0 - xi, k)) * (
            (-1.0) ** (j + 1 + d))[None, :]
        sines = (k**d) * np.where(far, reflected, near)
        polys = np.stack([p.deriv(d)(xi) if d else p(xi) for p in self._polys], axis=1)
        ka, kb = np.array(self.start_rates), np.array(self.end_rates)
        start = (-ka) ** d * np.exp(-np.outer(xi, ka))
        end = kb**d * np.exp(-np.outer(1.0 - xi, kb))
        return np.concatenate([polys, sines, start, end], axis=1)

    def evaluate(self, xi, derivative: int = 0) -> np.ndarray:
        """Shape functions (or their ``derivative``-th xi-derivative) at ``xi``: shape
        ``(len(xi), size)``."""
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        if not 0 <= derivative <= MAX_DERIVATIVE:
            raise ValueError(f"derivatives up to order {MAX_DERIVATIVE} are available")
        return self._raw(xi, derivative) @ self._A


@lru_cache(maxsize=64)
def layer_beam_basis(n: int, start_rates: tuple, end_rates: tuple,
                     even_terms: int = 2) -> LayerBeamBasis:
    """A shared, cached boundary-layer beam basis."""
    return LayerBeamBasis(n, start_rates, end_rates, even_terms)
