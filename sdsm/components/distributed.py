"""Length-variant distributed components: strings (lateral) and rods (axial).

Field equation on ``x in [0, l(t)]`` (README, The method §4), for ``w`` the lateral (string) or axial
(rod) displacement:

    rho D2w/Dt2 - (P w_x)_x + c Dw/Dt = f,      D/Dt = d/dt|xi + beta d/dxi,
    beta = (v - xi dl/dt) / l = b0 + b1 xi,

with ``P`` the tension (string) or ``EA`` (rod, ``f = rho (g_x - dv/dt)`` the weight and the
inertia of the rope's rigid motion). With ``w = sum_k N_k(xi) Q_k`` and Galerkin projection onto
``N_i`` the component contributes

    M = rho l I(0;0,0)
    G = 2 rho l [b0 I(0;0,1) + b1 I(1;0,1)] + c l I(0;0,0)
    K = rho l [c0 I(0;0,1) + c1 I(1;0,1) + b0^2 I(0;0,2) + 2 b0 b1 I(1;0,2) + b1^2 I(2;0,2)]
        + c l [b0 I(0;0,1) + b1 I(1;0,1)] + (1/l) [P0 I(0;1,1) + P1 I(1;1,1)]
    F = rho l (g_x - dv/dt) int N_i            (rods only)

where ``I(p;a,b) = int xi^p N_i^(a) N_k^(b) dxi``, ``P = P0 + P1 xi`` and
``beta_t + beta beta_xi = c0 + c1 xi``. Each matrix below is one of those integrals; the scalar
factors are the only thing computed per time step (:meth:`Distributed.coefficients`, at one
instant or on a table of times).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from sdsm.basis.sine import SineBasis
from sdsm.errors import PhysicsError

# The dimensionless integrals each kind of matrix is built from, in coefficient order.
M_TERMS = ((0, 0, 0),)
G_TERMS = ((0, 0, 0), (0, 0, 1), (1, 0, 1))
K_TERMS = ((0, 0, 1), (1, 0, 1), (0, 0, 2), (1, 0, 2), (2, 0, 2), (0, 1, 1), (1, 1, 1))


class Kinematics(NamedTuple):
    """Length and material motion at one instant (floats) or many (arrays broadcast over
    time)."""

    l: np.ndarray
    dl: np.ndarray
    ddl: np.ndarray
    v: np.ndarray
    dv: np.ndarray

    @property
    def beta(self):
        """``beta = b0 + b1 xi``: returns ``(b0, b1)``."""
        return self.v / self.l, -self.dl / self.l

    @property
    def beta_rate(self):
        """``beta_t + beta beta_xi = c0 + c1 xi``: returns ``(c0, c1)``."""
        l, dl = self.l, self.dl
        c0 = self.dv / l - 2.0 * self.v * dl / (l * l)
        c1 = -self.ddl / l + 2.0 * (dl * dl) / (l * l)
        return c0, c1


@dataclass(frozen=True)
class Tension:
    """``P(xi, t) = P0 + P1 xi`` from the quasi-static rope equilibrium (README, The method §5).

    ``kind``: ``constant`` (``P = value``), ``end`` (``(m + rho l (1 - xi)) (g_x - a) + F``) or
    ``start`` (``F - rho l xi (g_x - a)``), ``a`` the material acceleration.
    """

    kind: str
    force: float
    mass: float = 0.0

    def coefficients(self, rho: float, gx: float, l, dv):
        """``(P0, P1)`` for the density ``rho``, gravity ``gx``, length ``l`` and material
        acceleration ``dv`` (floats or arrays)."""
        if self.kind == "constant":
            return self.force + 0.0 * l, 0.0 * l
        load = rho * l * (gx - dv)
        if self.kind == "end":
            return (self.mass * (gx - dv) + self.force) + load, -load
        return self.force + 0.0 * l, -load


@dataclass(frozen=True)
class Distributed:
    """A string (``kind='string'``, lateral, ``tension`` given) or a rod (``kind='rod'``,
    axial, ``axial_stiffness`` given), discretized by ``basis``.

    ``length`` and ``material`` are laws (``evaluate(t) -> (pos, vel, acc, jerk)``); ``material``
    ``None`` means the material speed equals the length rate; ``gx`` is gravity along ``x``.
    """

    id: str
    kind: str
    basis: SineBasis
    length: object
    material: object | None
    linear_density: float
    damping: float
    gx: float
    orientation_sign: float
    tension: Tension | None = None
    axial_stiffness: float = 0.0

    @property
    def direction(self) -> str:
        return "lateral" if self.kind == "string" else "axial"

    # ------------------------------------------------------------------ time functions
    def motion(self, t, frozen: bool = False) -> tuple:
        """``(l, l', l'', v, v')`` at one instant (floats) or at an array of times (arrays);
        held still when ``frozen`` (rates zero)."""
        lrow = self.length.rows(t)
        if frozen:
            zero = 0.0 * lrow[0]
            return lrow[0], zero, zero, zero, zero
        if self.material is None:
            return lrow[0], lrow[1], lrow[2], lrow[1], lrow[2]
        mrow = self.material.rows(t)
        return lrow[0], lrow[1], lrow[2], mrow[1], mrow[2]

    def kinematics(self, t, frozen: bool = False) -> Kinematics:
        return Kinematics(*self.motion(t, frozen))

    def tension_coefficients(self, kin: Kinematics):
        """``(P0, P1)`` with ``P = P0 + P1 xi``: the string tension, or ``(EA, 0)`` for a rod
        (zero for a beam without tension model)."""
        return self._pull(kin.l, kin.dv)

    def _pull(self, l, dv):
        if self.kind == "rod":
            return self.axial_stiffness + 0.0 * l, 0.0 * l
        if self.tension is None:
            return 0.0 * l, 0.0 * l
        return self.tension.coefficients(self.linear_density, self.gx, l, dv)

    def check(self, t, kin: Kinematics, p0, p1) -> None:
        """Raise :class:`PhysicsError` where the length is not positive or a string is slack
        (written ``not > 0`` so that a NaN fails too)."""
        if not np.all(kin.l > 0.0):
            i = int(np.argmax(~(np.atleast_1d(kin.l) > 0.0)))
            ti = float(np.atleast_1d(t)[i])
            raise PhysicsError(
                f"component {self.id}: length reaches {float(np.atleast_1d(kin.l)[i]):.6g} m "
                f"at t = {ti:.6g} s (must stay > 0)", time=ti, component=self.id)
        if self.kind != "string":
            return
        pl = p0 + p1
        bad = ~(np.minimum(p0, pl) > 0.0)
        if np.any(bad):
            i = int(np.argmax(np.atleast_1d(bad)))
            ti = float(np.atleast_1d(t)[i])
            at_start = np.atleast_1d(p0)[i] <= np.atleast_1d(pl)[i]
            where = "x = 0 (start)" if at_start else f"x = {float(np.atleast_1d(kin.l)[i]):.6g} m (end)"
            value = float(min(np.atleast_1d(p0)[i], np.atleast_1d(pl)[i]))
            raise PhysicsError(
                f"component {self.id}: tension falls to {value:.6g} N at {where} at t = {ti:.6g} s: "
                "the rope goes slack and the string model is invalid", time=ti, component=self.id)

    def factors(self, t, frozen: bool = False) -> tuple[list, tuple]:
        """The factors of the string or rod blocks at ``t`` (one instant or an array of times),
        in the order of :meth:`blocks` (``cM + cG + cK + cF``, see the module docstring), after
        :meth:`check`; and the :meth:`motion` they come from."""
        motion = self.motion(t, frozen)
        l, dl, ddl, v, dv = motion
        p0, p1 = self._pull(l, dv)
        taut = (l > 0.0) & ((p0 > 0.0) & (p0 + p1 > 0.0) if self.kind == "string" else True)
        if not (taut is True or np.all(taut)):
            self.check(t, Kinematics(*motion), p0, p1)
        # squares as products: x * x is the same IEEE operation for a float and an array
        # (a float's x**2 is the C library's pow, an array's is x * x)
        rho, c, l2 = self.linear_density, self.damping, l * l
        b0, b1 = v / l, -dl / l
        c0 = dv / l - 2.0 * v * dl / l2
        c1 = -ddl / l + 2.0 * (dl * dl) / l2
        rl, cl = rho * l, c * l
        g0 = 2.0 * rl * b0
        out = [rl, cl, g0, 2.0 * rl * b1, rl * c0 + cl * b0, rl * c1 + cl * b1,
               rl * (b0 * b0), g0 * b1, rl * (b1 * b1), p0 / l, p1 / l]
        if self.kind == "rod":
            out.append(rl * (self.gx - dv))
        return out, motion

    def coefficients(self, t, frozen: bool = False) -> list:
        """The factors of the blocks at ``t`` (:meth:`factors`): a list of floats at one
        instant (plain-float arithmetic, the per-step path), of arrays of the shape of ``t``
        for an array of times (the same operations elementwise, so each time's values equal
        the instant's); ``numpy.asarray`` of it is the ``(count,) + shape(t)`` array."""
        return self.factors(t, frozen)[0]

    def blocks(self):
        """Constant dimensionless matrices, in the order of :meth:`coefficients`."""
        b = self.basis
        M = tuple(b.integral(*k) for k in M_TERMS)
        G = tuple(b.integral(*k) for k in G_TERMS)
        K = tuple(b.integral(*k) for k in K_TERMS)
        F = (b.load(0, 0),) if self.kind == "rod" else ()
        return M, G, K, F

    # ------------------------------------------------------------------ recovery
    def fields(self, times, q, qdot, xi):
        """Fields on the grid ``xi`` from coordinates ``q``, ``qdot`` of shape ``(nt, size)``.

        Returns a dict of arrays ``(nt, len(xi))`` (``displacement`` [m], ``velocity`` (material
        velocity ``Dw/Dt``) [m/s], ``slope`` ``w_x`` [-], ``tension`` [N]) and ``(nt,)`` arrays
        ``length`` [m], ``length_rate`` [m/s], ``material_speed`` [m/s].
        """
        kin = self.kinematics(times)
        n0 = self.basis.evaluate(xi, 0)
        n1 = self.basis.evaluate(xi, 1)
        w = q @ n0.T
        wxi = q @ n1.T
        b0, b1 = kin.beta
        l = kin.l[:, None]
        out = {
            "displacement": w,
            "velocity": qdot @ n0.T + (b0[:, None] + b1[:, None] * xi) * wxi,
            "slope": wxi / l,
        }
        if self.kind == "rod":
            out["tension"] = self.axial_stiffness * wxi / l
        else:
            p0, p1 = self.tension_coefficients(kin)
            out["tension"] = p0[:, None] + p1[:, None] * xi + 0.0 * w
        out.update(length=kin.l, length_rate=kin.dl, material_speed=kin.v)
        return out
