"""Exact clamped tensioned beams for the boundary-layer tests and benchmark: harmonic end
motion (this module) and the static uniform load (:func:`sdsm.reference.exact.
tensioned_clamped_beam_static`), written with decaying exponentials only, so that any
``kappa l = l sqrt(P / EI)`` (1 to 1e5 and beyond) evaluates without overflow.
"""
from __future__ import annotations

import numpy as np

__all__ = ["tensioned_clamped_beam_harmonic"]


def tensioned_clamped_beam_harmonic(
    x, *, length: float, linear_density: float, bending_stiffness: float, tension: float,
    omega: float, amplitude: float
) -> dict:
    """Steady harmonic response of a tensioned beam clamped at both ends, the end ``x = l``
    moved laterally by ``amplitude sin(omega t)`` (its slope held zero).

    Problem: ``rho w_tt + EI w'''' - P w'' = 0`` on ``0 <= x <= l``, ``w = w' = 0`` at ``x = 0``,
    ``w = a sin(omega t)``, ``w' = 0`` at ``x = l``. With ``w = W(x) sin(omega t)`` the roots of
    ``EI r^4 - P r^2 - rho omega^2 = 0`` are ``r = +-s`` and ``r = +-i beta``,

        s^2 = (P + D) / (2 EI),   beta^2 = 2 rho omega^2 / (P + D),   D = sqrt(P^2 + 4 EI rho omega^2)

    (``beta^2`` in the form without cancellation), and

        W = c1 exp(-s x) + c2 exp(-s (l - x)) + c3 cos(beta x) + c4 sin(beta x),

    every exponential decaying from its own end (``exp(-s l)`` underflows harmlessly to 0 for
    a thin layer). The four end conditions give a 4x4 system (the slope rows divided by ``s``),
    solved directly; it is singular only at a natural frequency of the clamped beam.

    Parameters
    ----------
    x : array_like
        Positions in ``[0, l]`` [m].
    length, linear_density, bending_stiffness, tension : float
        ``l`` [m], ``rho`` [kg/m], ``EI`` [N m^2], ``P`` [N], all > 0.
    omega : float
        Angular frequency [rad/s], > 0.
    amplitude : float
        End displacement amplitude ``a`` [m].

    Returns
    -------
    dict
        Amplitudes (multiply by ``sin(omega t)``) of ``displacement`` [m], ``slope`` [-],
        ``bending_moment`` ``EI W''`` [N m] and ``shear_force`` ``-EI W'''`` [N] at ``x``.
    """
    for name, value in (("length", length), ("linear_density", linear_density),
                        ("bending_stiffness", bending_stiffness), ("tension", tension),
                        ("omega", omega)):
        if not np.isfinite(value) or value <= 0.0:
            raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    x = np.asarray(x, dtype=float)
    l, ei, p = float(length), float(bending_stiffness), float(tension)
    d = np.hypot(p, 2.0 * np.sqrt(ei * linear_density) * omega)
    s = np.sqrt((p + d) / (2.0 * ei))
    beta = np.sqrt(2.0 * linear_density * omega**2 / (p + d))
    e = np.exp(-s * l)
    cb, sb = np.cos(beta * l), np.sin(beta * l)
    A = np.array([
        [1.0, e, 1.0, 0.0],                       # W(0) = 0
        [-1.0, e, 0.0, beta / s],                 # W'(0) / s = 0
        [e, 1.0, cb, sb],                         # W(l) = a
        [-e, 1.0, -beta / s * sb, beta / s * cb],  # W'(l) / s = 0
    ])
    c1, c2, c3, c4 = np.linalg.solve(A, np.array([0.0, 0.0, float(amplitude), 0.0]))
    g0, g1 = np.exp(-s * x), np.exp(-s * (l - x))
    cx, sx = np.cos(beta * x), np.sin(beta * x)

    def derivative(k: int):
        trig = (cx, -sx, -cx, sx)[k % 4] * c3 + (sx, cx, -sx, -cx)[k % 4] * c4
        return (-s) ** k * c1 * g0 + s**k * c2 * g1 + beta**k * trig

    return {"displacement": derivative(0), "slope": derivative(1),
            "bending_moment": ei * derivative(2), "shear_force": -ei * derivative(3)}
