"""The length-variant, tensioned Euler-Bernoulli beam (lateral motion).

Field equation on ``x in [0, l(t)]`` (README, The method §4), ``w`` the lateral displacement:

    rho D2w/Dt2 - (P w_x)_x + (EI w_xx)_xx + c Dw/Dt = q,

with the kinematics (``l(t)``, material speed ``v(t)``, ``D/Dt = d/dt|xi + beta d/dxi``) and the
tension models ``P = P0 + P1 xi`` of the string (:mod:`sdsm.components.distributed`), uniform
``EI`` and a uniform lateral load ``q`` [N/m]. The Galerkin projection onto the shape functions
of :class:`~sdsm.basis.hermite.BeamBasis` (end displacements, end slopes ``dw/dxi``, scaled even
end derivatives, internal terms) gives the string's ``M``, ``G`` and ``K`` plus

    K += (EI / l^3) I(0;2,2),        F = q l int N_i dxi,

(the second integration by parts of the bending term; its boundary terms, the end shear force
and bending moment, are the forces on what is attached at the ends and cancel in the assembly).
So the beam is the string's short combination of cached dimensionless integrals with one more
stiffness block and, when loaded, one load vector.

Physical slopes
---------------
An end whose slope follows a body rotation (``slope_join``) has the physical slope ``w_x`` [-]
as coordinate instead of ``dw/dxi``: ``physical_slopes`` lists those basis indices (2 start, 3
end), and the blocks and factors are transformed by :mod:`sdsm.components.physical_slope`.

Unlike a string, a beam may carry zero or compressive tension (no tension model means
``P = 0``); its stability is then a matter of ``EI``: a buckled configuration shows as an
unstable mode in the modal analysis. Only the length is checked at run time.

Boundary layers
---------------
With a tension the clamped ends have layers of width ``1 / kappa``, ``kappa = sqrt(P / EI)``,
in which the whole end bending moment lives. :func:`with_boundary_layer` gives a beam the
basis of :mod:`sdsm.basis.boundary_layer` (where the method and its accuracy are stated),
whose exponentials ``exp(-K xi)``, ``K = kappa l``, carry them; the rates follow from the
range of ``K`` at each end over the run (:func:`layer_range`). The end moments themselves are
best taken as the reactions at the slope coordinates
(:func:`sdsm.assembly.reactions.end_moments`).
Nothing else changes: the basis has the same integrals, so the blocks and factors above hold.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from sdsm.basis.boundary_layer import layer_beam_basis, layer_rates
from sdsm.components.distributed import Distributed
from sdsm.components.physical_slope import scales, transform_blocks, transform_coefficients
from sdsm.laws.base import shape_of, stack_rows


@dataclass(frozen=True)
class Beam(Distributed):
    """A tensioned Euler-Bernoulli beam (``kind='beam'``), discretized by a
    :class:`~sdsm.basis.hermite.BeamBasis`; ``tension`` ``None`` means no tension."""

    bending_stiffness: float = 0.0
    lateral_load: float = 0.0
    physical_slopes: tuple[int, ...] = ()

    @property
    def direction(self) -> str:
        return "lateral"

    def coefficients(self, t, frozen: bool = False):
        """The string's factors, ``EI / l^3`` after its stiffness ones and ``q l`` (when
        loaded), in the order of :meth:`blocks` (floats or arrays, as
        :meth:`Distributed.coefficients`; with physical slopes one ``(count,) + shape(t)``
        array)."""
        out, (l, dl, ddl, _, _) = self.factors(t, frozen)
        out.append(self.bending_stiffness / (l * l * l))
        if self.lateral_load:
            out.append(self.lateral_load * l)
        if self.physical_slopes:
            sizes = (1, 3, 8, len(out) - 12)
            return transform_coefficients(stack_rows(out, shape_of(t)), sizes, l, dl, ddl)
        return out

    def blocks(self):
        M, G, K, _ = super().blocks()
        K = K + (self.basis.integral(0, 2, 2),)
        F = (self.basis.load(0, 0),) if self.lateral_load else ()
        if self.physical_slopes:
            return transform_blocks((M, G, K, F), self.basis.size, self.physical_slopes)
        return M, G, K, F

    def fields(self, times, q, qdot, xi):
        """The string's fields (``displacement``, ``velocity``, ``slope``, ``tension``, and the
        kinematics) plus ``bending_moment`` ``EI w_xx`` [N m] and ``shear_force``
        ``-(EI w_xx)_x = -EI w_xxx`` [N] on the grid ``xi``."""
        if self.physical_slopes:  # back to the dw/dxi coordinates of the basis
            kin = self.kinematics(times)
            a, da = scales(self.basis.size, self.physical_slopes, kin.l, kin.dl)
            q, qdot = q * a, qdot * a + q * da
        out = super().fields(times, q, qdot, xi)
        l = np.atleast_1d(self.kinematics(times).l)[:, None]
        ei = self.bending_stiffness
        out["bending_moment"] = ei * (q @ self.basis.evaluate(xi, 2).T) / l**2
        out["shear_force"] = -ei * (q @ self.basis.evaluate(xi, 3).T) / l**3
        return out


LAYER_SAMPLES = 2001
"""Times [-] at which :func:`layer_range` samples a run (the laws are smooth between their
breakpoints, and the rates need the range of ``K`` only to a few per cent)."""


def layer_range(beam: Beam, t_span) -> tuple[tuple[float, float], tuple[float, float]]:
    """``((K_min, K_max) at the start, (K_min, K_max) at the end)`` [-] of the layer rate
    ``K = l sqrt(P / EI)`` over ``t_span`` [s], moving and frozen (the modal analysis holds the
    configuration still, which drops the inertia of the material motion from the tension); a
    compressive end tension counts as 0."""
    times = np.linspace(float(t_span[0]), float(t_span[1]), LAYER_SAMPLES)
    out = []
    for frozen in (False, True):
        kin = beam.kinematics(times, frozen)
        p0, p1 = beam.tension_coefficients(kin)
        l = np.broadcast_to(kin.l, times.shape)
        for p in (p0, p0 + p1):
            k = l * np.sqrt(np.maximum(np.broadcast_to(p, times.shape), 0.0)
                            / beam.bending_stiffness)
            out.append((float(k.min()), float(k.max())))
    return tuple((min(a[0], b[0]), max(a[1], b[1])) for a, b in zip(out[:2], out[2:]))


def with_boundary_layer(beam: Beam, t_span, rates: int) -> Beam:
    """``beam`` on the boundary-layer basis: ``rates`` rates per end
    (:func:`sdsm.basis.boundary_layer.layer_rates`) over the range of ``K`` in ``t_span``."""
    (s0, s1), (e0, e1) = layer_range(beam, t_span)
    basis = layer_beam_basis(beam.basis.n, layer_rates(s0, s1, rates),
                             layer_rates(e0, e1, rates))
    return replace(beam, basis=basis)
