"""What every component gives the assembly.

A component contributes to the system ``M(t) Q'' + G(t) Q' + K(t) Q = F(t)`` on its own
coordinates ``dofs`` (indices into the global coordinate vector ``Q``) as short linear
combinations of constant matrices:

    M(t) = sum_a cM_a(t) M_a,   G(t) = sum_a cG_a(t) G_a,
    K(t) = sum_a cK_a(t) K_a,   F(t) = sum_a cF_a(t) F_a.

``coefficients(t, frozen)`` returns the factors ``cM + cG + cK + cF``, ``count`` values: floats
at one instant ``t`` (plain-float arithmetic, the per-step path of :mod:`sdsm.assembly.kernel`),
arrays of the shape of ``t`` for an array of times (a table: the same operations elementwise,
so its rows equal the instants' values; a factor that does not change may stay a float, which
broadcasts). ``frozen=True`` asks for the configuration at ``t`` held still (lengths fixed, no rates:
what a modal analysis uses). ``coefficients is None`` means every coefficient is 1 (springs,
masses).

The builder collects contributions in component order; the assembly embeds, reduces (with the
matching conditions eliminated) and stacks the matrices once.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np



@dataclass(frozen=True)
class Contribution:
    name: str
    dofs: tuple[int, ...]
    M: tuple[np.ndarray, ...] = ()
    G: tuple[np.ndarray, ...] = ()
    K: tuple[np.ndarray, ...] = ()
    F: tuple[np.ndarray, ...] = ()
    coefficients: Callable[..., list] | None = None

    @property
    def sizes(self) -> tuple[int, int, int, int]:
        """How many factors of each kind ``(nM, nG, nK, nF)`` :attr:`coefficients` returns."""
        return len(self.M), len(self.G), len(self.K), len(self.F)


def two_point(k: float, signs: tuple[float, ...]) -> np.ndarray:
    """The matrix of a spring (or damper) of rate ``k`` acting on ``s_a Q_a - s_b Q_b`` (or on
    ``s_a Q_a`` alone when its other end is the ground)."""
    e = np.array(signs, dtype=float)
    if e.size == 2:
        e[1] = -e[1]
    return k * np.outer(e, e)


def combination(k: float, coefficients: dict) -> tuple[tuple[int, ...], np.ndarray]:
    """``(coordinates, k e e^T)`` of a spring (or damper) of rate ``k`` acting on the linear
    combination ``e . Q`` of coordinates, ``coefficients = {coordinate: e_i}`` (the difference
    of the maps of its two points, see :mod:`sdsm.assembly.dofs`). A single coordinate with
    coefficient ``s`` is :func:`two_point` with one sign."""
    dofs = tuple(coefficients)
    e = np.array([coefficients[i] for i in dofs], dtype=float)
    return dofs, k * np.outer(e, e)


def rigid_body(name: str, dofs: tuple[int, ...], kinds: tuple[str, ...], mass: float,
               inertia: float) -> Contribution:
    """Inertia of a planar rigid body: ``m`` on its translations, ``J`` on its rotation."""
    diag = [inertia if k == "rotation" else mass for k in kinds]
    return Contribution(name, dofs, M=(np.diag(diag),))


def point_mass(name: str, dofs: tuple[int, ...], mass: float) -> Contribution:
    """Inertia ``m`` on each of the body's coordinates."""
    return Contribution(name, dofs, M=(mass * np.eye(len(dofs)),))


def weight(name: str, dof: int, mass: float, gravity: float, nominal) -> Contribution:
    """Weight and the inertia of the nominal (rigid) motion on an axial body coordinate
    measured downward from its nominal position: ``F = m (g - a_nominal(t))``."""

    def coefficients(t, frozen=False):
        a = 0.0 if (frozen or nominal is None) else nominal.rows(t)[2]
        return [mass * (gravity - a)]

    return Contribution(name, (dof,), F=(np.ones(1),), coefficients=coefficients)


def spring(name: str, dofs: tuple[int, ...], stiffness: float, signs) -> Contribution:
    return Contribution(name, dofs, K=(two_point(stiffness, signs),))


def damper(name: str, dofs: tuple[int, ...], damping: float, signs) -> Contribution:
    return Contribution(name, dofs, G=(two_point(damping, signs),))


def spring_on(name: str, stiffness: float, coefficients: dict) -> Contribution:
    """A spring on the linear combination ``coefficients`` (see :func:`combination`)."""
    dofs, K = combination(stiffness, coefficients)
    return Contribution(name, dofs, K=(K,))


def damper_on(name: str, damping: float, coefficients: dict) -> Contribution:
    """A damper on the linear combination ``coefficients`` (see :func:`combination`)."""
    dofs, G = combination(damping, coefficients)
    return Contribution(name, dofs, G=(G,))


def pendulum(name: str, dof: int, levers: tuple, ends: tuple) -> Contribution:
    """Geometric stiffness of a rigid body's rotation under the axial pull of the ropes hung
    on it (small rotations, second order in ``theta``).

    A point at axial offset ``e_ax`` moves axially by ``-e_ax theta^2 / 2`` to second order; a
    downward force ``F`` there does the work ``-F e_ax theta^2 / 2``, so the potential gains
    ``F e_ax theta^2 / 2``. A string above the body pulling up with its tension ``P`` at a point
    ``e_ax = -h`` gives ``P h`` (the physical pendulum ``m g h`` of a car hung at its top).
    ``levers[a]`` is the factor on the pull of ``ends[a]``: the stiffness is
    ``sum_a levers[a] P_a(t)``. ``ends[a]`` is ``(component, xi)`` for a string or beam (its
    quasi-static tension there) or a callable ``P(t, frozen)``."""

    def coefficients(t, frozen=False):
        total = 0.0
        for lever, end in zip(levers, ends):
            if callable(end):
                total = total + lever * end(t, frozen)
                continue
            comp, xi = end
            p0, p1 = comp.tension_coefficients(comp.kinematics(t, frozen))
            total = total + lever * (p0 + p1 * xi)
        return [total]

    return Contribution(name, (dof,), K=(np.ones((1, 1)),), coefficients=coefficients)


def support_pull(mass: float, gravity: float, nominal):
    """``P(t, frozen) = m (g - a_nominal)``: the quasi-static upward pull of the one axial
    support of a body of mass ``m`` (for :func:`pendulum`)."""

    def pull(t, frozen=False):
        a = 0.0 if (frozen or nominal is None) else nominal.rows(t)[2]
        return mass * (gravity - a)

    return pull


def force(name: str, dof: int, signal) -> Contribution:
    """A prescribed force ``signal(t)`` [N] on one coordinate (zero when frozen)."""

    def coefficients(t, frozen=False):
        value = 0.0 if frozen else signal.rows(t)[0]
        return [value]

    return Contribution(name, (dof,), F=(np.ones(1),), coefficients=coefficients)


def distributed(component, dofs: tuple[int, ...]) -> Contribution:
    """The string or rod blocks (see :mod:`sdsm.components.distributed`)."""
    M, G, K, F = component.blocks()
    return Contribution(component.id, dofs, M, G, K, F, coefficients=component.coefficients)
