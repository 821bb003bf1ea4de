"""What every component gives the assembly.

A component contributes to the system ``M(t) Q'' + G(t) Q' + K(t) Q = F(t)`` on its own
coordinates ``dofs`` (indices into the global coordinate vector ``Q``) as short linear
combinations of constant matrices:

    M(t) = sum_a cM_a(t) M_a,   G(t) = sum_a cG_a(t) G_a,
    K(t) = sum_a cK_a(t) K_a,   F(t) = sum_a cF_a(t) F_a.

``coefficients(t, frozen)`` returns ``(cM, cG, cK, cF)``; ``frozen=True`` asks for the
configuration at ``t`` held still (lengths fixed, no rates: what a modal analysis uses).
``coefficients is None`` means every coefficient is 1 (springs, masses).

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
    coefficients: Callable[[float, bool], tuple] | None = None


def two_point(k: float, signs: tuple[float, ...]) -> np.ndarray:
    """The matrix of a spring (or damper) of rate ``k`` acting on ``s_a Q_a - s_b Q_b`` (or on
    ``s_a Q_a`` alone when its other end is the ground)."""
    e = np.array(signs, dtype=float)
    if e.size == 2:
        e[1] = -e[1]
    return k * np.outer(e, e)


def point_mass(name: str, dofs: tuple[int, ...], mass: float) -> Contribution:
    """Inertia ``m`` on each of the body's coordinates."""
    return Contribution(name, dofs, M=(mass * np.eye(len(dofs)),))


def weight(name: str, dof: int, mass: float, gravity: float, nominal) -> Contribution:
    """Weight and the inertia of the nominal (rigid) motion on an axial body coordinate
    measured downward from its nominal position: ``F = m (g - a_nominal(t))``."""

    def coefficients(t, frozen=False):
        a = 0.0 if (frozen or nominal is None) else float(nominal.evaluate(t)[2])
        return _E, _E, _E, np.array([mass * (gravity - a)])

    return Contribution(name, (dof,), F=(np.ones(1),), coefficients=coefficients)


def spring(name: str, dofs: tuple[int, ...], stiffness: float, signs) -> Contribution:
    return Contribution(name, dofs, K=(two_point(stiffness, signs),))


def damper(name: str, dofs: tuple[int, ...], damping: float, signs) -> Contribution:
    return Contribution(name, dofs, G=(two_point(damping, signs),))


def force(name: str, dof: int, signal) -> Contribution:
    """A prescribed force ``signal(t)`` [N] on one coordinate (zero when frozen)."""

    def coefficients(t, frozen=False):
        value = 0.0 if frozen else float(signal.evaluate(t)[0])
        return _E, _E, _E, np.array([value])

    return Contribution(name, (dof,), F=(np.ones(1),), coefficients=coefficients)


def distributed(component, dofs: tuple[int, ...]) -> Contribution:
    """The string or rod blocks (see :mod:`sdsm.components.distributed`)."""
    M, G, K, F = component.blocks()
    return Contribution(component.id, dofs, M, G, K, F, coefficients=component.coefficients)


_E = np.zeros(0)
