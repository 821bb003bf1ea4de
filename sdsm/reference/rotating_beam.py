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


def _series_tip(T, delta: float, mu, terms: int = 64):
    """The tip values ``((w''_a, w'''_a), (w''_b, w'''_b))`` at ``xi = 1`` of the two clamped
    solutions at ``mu`` (an array; ``T`` a float or an array broadcasting with it): every
    value is advanced together term by term; ``terms`` doubles until the last four terms fall
    below 1e-17 of the largest."""
    mu = np.asarray(mu, dtype=float)
    T2 = np.broadcast_to(np.asarray(T, dtype=float) ** 2, mu.shape)
    c0 = delta + 0.5
    while terms <= 4096:
        a = np.zeros((terms, 2) + mu.shape)
        a[2, 0] = a[3, 1] = 1.0
        for k in range(terms - 4):
            a[k + 4] = (T2 * (c0 * (k + 1) * (k + 2) * a[k + 2] - delta * (k + 1) ** 2 * a[k + 1]
                              - 0.5 * k * (k + 1) * a[k]) + mu * a[k]) / (
                (k + 1) * (k + 2) * (k + 3) * (k + 4))
        n = np.arange(terms, dtype=float).reshape((terms, 1) + (1,) * mu.ndim)
        t2, t3 = n * (n - 1) * a, n * (n - 1) * (n - 2) * a
        biggest = np.abs(t2).max(axis=0) + np.abs(t3).max(axis=0)
        tail = np.abs(t2[-4:]).sum(axis=0) + np.abs(t3[-4:]).sum(axis=0)
        if np.all(tail <= 1e-17 * biggest):
            d2, d3 = t2.sum(axis=0), t3.sum(axis=0)
            return (d2[0], d3[0]), (d2[1], d3[1])
        terms *= 2
    raise RuntimeError("power series did not converge")


def _determinant(T, delta, mu):
    (a2, a3), (b2, b3) = _series_tip(T, delta, mu)
    return a2 * b3 - b2 * a3


def _roots(fun, rows: int, count: int, start: float, step: float, limit: float,
           window: int = 200) -> np.ndarray:
    """The first ``count`` sign changes of each of ``rows`` functions, ``fun(x)`` mapping an
    array ``(rows, m)`` of arguments to their values, on a scan from ``start`` in steps
    ``step``, ``window`` points at a time; all refined together by the Illinois variant of
    regula falsi (superlinear; one vectorized evaluation per step for every root) until each
    bracket is within 1e-15 relative, or after 60 steps (the determinants' round-off);
    shape ``(rows, count)``."""
    found = [[] for _ in range(rows)]
    lo = start
    while min(len(f) for f in found) < count:
        if lo > limit:
            raise RuntimeError(f"fewer than {count} roots below {limit}")
        grid = lo + step * np.arange(window + 1)
        vals = fun(np.broadcast_to(grid, (rows, grid.size)))
        for r in range(rows):
            change = np.flatnonzero(np.sign(vals[r, :-1]) != np.sign(vals[r, 1:]))
            for i in change[:count - len(found[r])]:
                found[r].append((grid[i], grid[i + 1], vals[r, i], vals[r, i + 1]))
        lo = grid[-1]
    a, b, fa, fb = np.moveaxis(np.array(found, dtype=float), -1, 0)
    side = np.zeros_like(a)
    for _ in range(60):
        if np.all((np.abs(b - a) <= 1e-15 * np.abs(b)) | (fa == 0.0) | (fb == 0.0)):
            break
        c = (a * fb - b * fa) / (fb - fa)
        inside = (c > np.minimum(a, b)) & (c < np.maximum(a, b))
        c = np.where(inside, c, 0.5 * (a + b))
        fc = fun(c)
        keep_b = np.sign(fc) == np.sign(fa)  # the root lies between c and b
        # Illinois: halve the value at the end kept twice in a row, so neither end stalls
        fb = np.where(keep_b & (side == 1), 0.5 * fb, fb)
        fa = np.where(~keep_b & (side == -1), 0.5 * fa, fa)
        a, fa, b, fb = (np.where(keep_b, c, a), np.where(keep_b, fc, fa),
                        np.where(keep_b, b, c), np.where(keep_b, fb, fc))
        side = np.where(keep_b, 1.0, -1.0)
    return np.where(np.abs(fa) < np.abs(fb), a, b)


def rotating_cantilever(T, delta: float = 0.0, count: int = 3,
                        plane: str = "flapwise") -> np.ndarray:
    """The first ``count`` dimensionless frequencies ``Lambda = omega sqrt(rho A L^4 / EI)``
    of the rotating Euler-Bernoulli cantilever at ``T`` and hub radius ratio ``delta = R / L``
    (``plane`` ``flapwise`` or ``chordwise``; see the module). ``T`` a float: shape
    ``(count,)``; an array of speeds, all solved together: ``(len(T), count)``."""
    Ts = np.atleast_1d(np.asarray(T, dtype=float))
    col = Ts[:, None]
    shift = col * col if plane == "chordwise" else 0.0 * col

    def det(lam):
        return _determinant(col, delta, lam * lam + shift)

    # a scan from just above zero in steps of 1, finer than the spacing of the roots (the
    # first above 3.5, the next more than 18 apart), 40 points at a time
    out = _roots(det, Ts.size, count, 1e-3, 1.0, 1e4, window=40)
    return out[0] if np.ndim(T) == 0 else out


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
    # steps of 0.25 of the Euler-Bernoulli frequency scale: the roots are more than 10 apart
    return _roots(np.vectorize(det, otypes=[float]), 1, count, 0.5 * scale, 0.25 * scale,
                  0.999 * cutoff)[0]


__all__ = ["rotating_cantilever", "timoshenko_cantilever"]
