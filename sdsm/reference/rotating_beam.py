"""Independent references for the rotating Timoshenko beam (:mod:`sdsm.components.timoshenko`).

**The rotating Euler-Bernoulli cantilever** (Wright, Smith, Thompson and Green 1982, *Vibration
modes of centrifugally stiffened beams*, J. Appl. Mech. 49, 197-202; Yoo and Shin 1998,
*Vibration analysis of rotating cantilever beams*, J. Sound Vib. 212, 807-828), clamped at
radius ``R`` to a hub at speed ``Omega``: with ``xi = x / L``, ``delta = R / L``, the
dimensionless speed ``T = Omega sqrt(rho A L^4 / EI)`` and frequency
``Lambda = omega sqrt(rho A L^4 / EI)``,

    w'''' - T^2 (p w')' - mu w = 0,   p(xi) = delta (1 - xi) + (1 - xi^2) / 2,
    w(0) = w'(0) = 0,   w''(1) = 0,   w'''(1) = 0            (p(1) = 0: no tip force),

``mu = Lambda^2`` out of the plane of rotation (flapwise) and ``mu = Lambda^2 + T^2`` in it
(chordwise, inextensible: the in-plane softening ``- rho A Omega^2 w``). It is solved by the
Frobenius power series of Wright et al. about the clamp: ``w = sum a_k xi^k`` with

    (k+1)(k+2)(k+3)(k+4) a_{k+4} = T^2 [(delta + 1/2)(k+1)(k+2) a_{k+2} - delta (k+1)^2 a_{k+1}
                                        - k (k+1) a_k / 2] + mu a_k,

two solutions from ``(a_2, a_3) = (1, 0)`` and ``(0, 1)`` (``a_0 = a_1 = 0``), and the
frequencies are the roots of the 2 x 2 determinant of the tip conditions (bracketed on a scan,
refined by Brent's method). The coefficients are polynomial, so the series is entire; it is
summed until the terms fall below 1e-17 of the largest (the largest term at ``T = 12``, third
mode, is ~1e4 times the sum: about 12 digits remain).

**The non-rotating Timoshenko cantilever**: ``rho A w_tt = kGA (w'' - psi')``,
``rho I psi_tt = EI psi'' + kGA (w' - psi)``, clamped (``w = psi = 0``) at ``x = 0``, free
(``kGA (w' - psi) = 0``, ``EI psi' = 0``) at ``x = L``. Below the cut-off ``omega^2 <
kGA / rho I`` the general solution is ``w = C1 cosh(a x) + C2 sinh(a x) + C3 cos(b x) +
C4 sin(b x)`` with ``a^2, -b^2`` the roots in ``lambda^2`` of

    kGA EI lambda^4 + omega^2 (kGA rho I + EI rho A) lambda^2 + rho A omega^2 (rho I omega^2
    - kGA) = 0,

``psi`` from ``psi' = w'' + (rho A omega^2 / kGA) w``; the frequency equation is the 4 x 4
determinant of the four end conditions (the classical closed form of Huang 1961, *The effect
of rotatory inertia and of shear deformation on the frequency and normal mode equations of
uniform beams with simple end conditions*, J. Appl. Mech. 28, 579-584, written as a
determinant), its roots again bracketed and refined.
"""
from __future__ import annotations

import numpy as np


def _series_tip(T: float, delta: float, mu, terms: int = 600):
    """The tip values ``((w''_a, w'''_a), (w''_b, w'''_b))`` at ``xi = 1`` of the two clamped
    solutions at ``mu`` (a float: plain-float arithmetic; or an array, elementwise)."""
    T2, c0 = T * T, delta + 0.5
    scalar = np.ndim(mu) == 0
    larger = max if scalar else np.maximum
    every = bool if scalar else np.all
    out = []
    for sol in (0, 1):
        a = [0.0 * mu, 0.0 * mu, 0.0 * mu, 0.0 * mu]
        a[2 + sol] = 1.0 + 0.0 * mu
        d2 = d3 = 0.0 * mu
        biggest = 1.0
        for k in range(terms):
            ak = a[k]
            t2, t3 = k * (k - 1) * ak, k * (k - 1) * (k - 2) * ak
            d2, d3 = d2 + t2, d3 + t3
            biggest = larger(biggest, abs(t3) + abs(t2))
            a.append((T2 * (c0 * (k + 1) * (k + 2) * a[k + 2] - delta * (k + 1) ** 2 * a[k + 1]
                            - 0.5 * k * (k + 1) * ak) + mu * ak)
                     / ((k + 1) * (k + 2) * (k + 3) * (k + 4)))
            # the next four terms, and so all after them, below 1e-17 of the largest
            if k > 8 and every((abs(a[k + 1]) + abs(a[k + 2]) + abs(a[k + 3])
                                + abs(a[k + 4])) * (k + 4) ** 3 <= 1e-17 * biggest):
                break
        else:
            raise RuntimeError("power series did not converge")
        out.append((d2, d3))
    return out


def _determinant(T, delta, mu):
    (a2, a3), (b2, b3) = _series_tip(T, delta, mu)
    return a2 * b3 - b2 * a3


def _roots(fun, count: int, start: float, step: float, limit: float) -> np.ndarray:
    """The first ``count`` sign changes of ``fun`` (vectorized: an array of arguments to an
    array of values) on a scan from ``start`` in steps ``step``, 200 points at a time, each
    refined by Brent's method."""
    from scipy.optimize import brentq

    found, lo = [], start
    while len(found) < count:
        if lo > limit:
            raise RuntimeError(f"only {len(found)} roots below {limit}")
        grid = lo + step * np.arange(201)
        vals = fun(grid)
        for i in np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[:count - len(found)]:
            found.append(brentq(lambda x: float(fun(float(x))), grid[i], grid[i + 1],
                                xtol=1e-15, rtol=1e-15, maxiter=200))
        lo = grid[-1]
    return np.array(found)


def rotating_cantilever(T: float, delta: float = 0.0, count: int = 3,
                        plane: str = "flapwise") -> np.ndarray:
    """The first ``count`` dimensionless frequencies ``Lambda = omega sqrt(rho A L^4 / EI)``
    of the rotating Euler-Bernoulli cantilever at ``T`` and hub radius ratio ``delta = R / L``
    (``plane`` ``flapwise`` or ``chordwise``; see the module)."""
    shift = T * T if plane == "chordwise" else 0.0

    def det(lam):
        return _determinant(T, delta, lam * lam + shift)

    # a scan from just above zero, finer than the spacing of the roots (> 10 here)
    return _roots(det, count, 1e-3, 0.25, 1e4)


def timoshenko_cantilever(length: float, linear_density: float, rotary_inertia: float,
                          bending_stiffness: float, shear_stiffness: float,
                          count: int = 3) -> np.ndarray:
    """The first ``count`` natural frequencies ``omega`` [rad/s] of the non-rotating
    Timoshenko cantilever (see the module); all below the cut-off ``sqrt(kGA / rho I)``, else
    :class:`ValueError`."""
    L, rA, rI, EI, kGA = length, linear_density, rotary_inertia, bending_stiffness, \
        shear_stiffness

    def det(om):
        w2 = om * om
        A, B, C = kGA * EI, w2 * (kGA * rI + EI * rA), rA * w2 * (rI * w2 - kGA)
        disc = np.sqrt(B * B - 4.0 * A * C)
        a = np.sqrt((-B + disc) / (2.0 * A))
        b = np.sqrt((B + disc) / (2.0 * A))
        k = rA * w2 / kGA
        ca, cb = (a * a + k) / a, (k - b * b) / b
        # psi of the four terms: ca sinh, ca cosh, cb sin, -cb cos (times C1..C4);
        # columns C1..C4, rows w(0), psi(0), w'(L) - psi(L), psi'(L); hyperbolic columns
        # scaled by exp(-a L) so that the determinant stays of order one
        e = np.exp(-a * L)
        ch, sh = 0.5 * (1.0 + e * e), 0.5 * (1.0 - e * e)
        c, s = np.cos(b * L), np.sin(b * L)
        m = np.array([
            [e, 0.0, 1.0, 0.0],
            [0.0, ca * e, 0.0, -cb],
            [(a - ca) * sh, (a - ca) * ch, -(b + cb) * s, (b + cb) * c],
            [ca * a * ch, ca * a * sh, cb * b * c, cb * b * s],
        ])
        return float(np.linalg.det(m))

    cutoff = np.sqrt(kGA / rI) if rI > 0.0 else np.inf
    scale = np.sqrt(EI / (rA * L**4))
    return _roots(np.vectorize(det, otypes=[float]), count, 0.5 * scale, 0.02 * scale, 0.999 * cutoff)


__all__ = ["rotating_cantilever", "timoshenko_cantilever"]
