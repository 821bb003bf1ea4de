"""Exact frequencies of a rigid conveyance between guide ropes (string spans), the reference of
``cases/mine_conveyance*.yaml`` (GitHub issue 13, item 6).

The conveyance is the planar rigid body of :mod:`sdsm.assembly.dofs`: mass ``m``, inertia ``J``
about its centre of mass, lateral displacement ``u`` and in-plane rotation ``theta`` (the
rotation in the lateral-axial plane, the only one a planar model has); a point at axial offset
``e`` (positive downward) moves laterally by ``y = u - e theta``. Guide rope ``i`` is stationary
material of uniform tension ``T_i`` and density ``rho_i``, fixed at both ends of the shaft and
split at its guide point into spans of lengths ``a_i`` (above) and ``b_i`` (below). A string
span of length ``a`` fixed at its far end and moved by ``z`` at the guide point, harmonically
at ``omega``, has ``w = z sin(beta (a - s)) / sin(beta a)`` (``s`` from the guide point,
``beta = omega sqrt(rho / T)``) and pushes back with the force ``T beta cot(beta a) z``; the
rope at the guide point therefore has the dynamic stiffness

    k_i(omega) = T_i beta_i (cot(beta_i a_i) + cot(beta_i b_i)).

A rigid join makes ``z_i = y_i``; a shoe is a spring ``k_s`` between ``y_i`` and ``z_i``. The
stationary rope passes the guide point: it pulls the conveyance neither up nor down, so its
tension gives no pendulum stiffness to ``theta`` (a rope *hung* on the body would: the optional
hoisting rope below, tension ``P`` pulling up at the hitch at offset ``e_h``, adds
``-e_h P``, with its own dynamic stiffness ``P beta cot(beta c)`` at the hitch lateral
displacement ``u - e_h theta``, ``c`` its length, fixed at the top).

With the unknowns ``(u, theta)`` and, for shoes, the rope displacements ``z_i``, virtual work
gives ``D(omega) q = 0`` with

    D_uu = sum k_i' - m omega^2,   D_ut = -sum e_i k_i',   D_tt = sum e_i^2 k_i' + K_p - J omega^2

(rigid: ``k_i' = k_i``; shoes: ``k_i' = k_s`` and the rows ``(k_i + k_s) z_i - k_s y_i = 0``;
``K_p = -e_h P`` of a hung rope, which adds its own ``k`` at ``e_h`` like a rigid guide).
The frequencies are the roots of ``det D``. ``det D`` is affine in every rope's ``k`` (a
shoe's ``k_i`` sits in one diagonal entry; a rigid join's, and the hung rope's, is a rank-one
update ``k v v^T`` of the body block, ``v = (1, -e)``, and ``det(A + k v v^T) = det A +
k v^T adj(A) v``), and ``k`` times its spans' sines is entire, so

    f(omega) = det D(omega) * prod_spans sin(beta a)

is an entire real function of ``omega``: no poles. Its roots are bracketed by the sign changes
on a uniform grid of ``samples`` points in ``(0, omega_max]`` and refined by Brent's method. A
root of ``f`` where some ``sin(beta a) = 0`` would be spurious unless it is a true mode (then
both spans of that rope have a node at the guide point together, the body at rest); the
generic lengths of the tests avoid it. A double root (no sign change) would be missed: the
grid must resolve the closest pair; the tests compare every frequency with the model's, so a
missed root would show.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq


@dataclass(frozen=True)
class GuideRope:
    """One guide rope at its guide point: the point's axial offset ``offset`` [m] from the
    centre of mass (positive downward), the span lengths ``above`` and ``below`` [m], tension
    ``tension`` [N], density ``linear_density`` [kg/m], and the shoe stiffness ``shoe`` [N/m]
    (``None``: joined rigidly)."""

    offset: float
    above: float
    below: float
    tension: float
    linear_density: float
    shoe: float | None = None


@dataclass(frozen=True)
class HungRope:
    """A string hung from the body at axial offset ``offset`` [m] (the hitch), fixed at its
    other end ``length`` [m] away, tension ``tension`` [N], density ``linear_density``
    [kg/m]."""

    offset: float
    length: float
    tension: float
    linear_density: float


def _span(omega, tension, rho, length):
    """``(T beta cos(beta a), sin(beta a))``: the span's end stiffness is their ratio."""
    beta = omega * np.sqrt(rho / tension)
    return tension * beta * np.cos(beta * length), np.sin(beta * length)


def _scaled_matrix(omega, mass, inertia, guides, hung):
    """``(D(omega), prod sin(beta a))``: ``f`` is ``det D`` times the product (a span sine is
    exactly zero only on a set of measure zero the grid and Brent's method do not hit)."""
    n = 2 + sum(g.shoe is not None for g in guides)
    D = np.zeros((n, n))
    D[0, 0] -= mass * omega**2
    D[1, 1] -= inertia * omega**2
    scale = 1.0
    for h in hung:
        c, s = _span(omega, h.tension, h.linear_density, h.length)
        scale *= s
        k, e = c / s, h.offset
        D[0, 0] += k
        D[0, 1] -= e * k
        D[1, 0] -= e * k
        D[1, 1] += e * e * k - e * h.tension  # the rope pulls up at the hitch: pendulum
    row = 2
    for g in guides:
        ca, sa = _span(omega, g.tension, g.linear_density, g.above)
        cb, sb = _span(omega, g.tension, g.linear_density, g.below)
        num, den = ca * sb + cb * sa, sa * sb  # k = num / den
        scale *= den
        k = num / den
        e = g.offset
        body = k if g.shoe is None else g.shoe
        D[0, 0] += body
        D[0, 1] -= e * body
        D[1, 0] -= e * body
        D[1, 1] += e * e * body
        if g.shoe is not None:
            D[row, row] = k + g.shoe
            D[row, 0] = D[0, row] = -g.shoe
            D[row, 1] = D[1, row] = e * g.shoe
            row += 1
    return D, scale


def guided_conveyance_frequencies(*, mass, inertia, guides, hung=(), count=6, omega_max,
                                  samples=40000) -> np.ndarray:
    """The first ``count`` circular frequencies [rad/s] of the conveyance ``(mass [kg], inertia
    [kg m^2])`` on the :class:`GuideRope` s ``guides`` (and the :class:`HungRope` s ``hung``):
    sign changes of ``f(omega) = det D(omega) prod sin(beta a)`` on ``samples`` points in
    ``(0, omega_max]`` [rad/s], refined by Brent's method (see the module)."""
    guides, hung = tuple(guides), tuple(hung)

    def f(w):
        D, scale = _scaled_matrix(w, mass, inertia, guides, hung)
        return np.linalg.det(D) * scale

    grid = np.linspace(omega_max / samples, omega_max, samples)
    values = np.array([f(w) for w in grid])
    roots = []
    for k in np.nonzero(np.sign(values[:-1]) != np.sign(values[1:]))[0]:
        roots.append(brentq(f, grid[k], grid[k + 1], xtol=1e-13, rtol=1e-15))
        if len(roots) == count:
            break
    if len(roots) < count:
        raise ValueError(f"found {len(roots)} of {count} frequencies below omega_max = "
                         f"{omega_max:g} rad/s: raise omega_max")
    return np.array(roots)
