"""Exact natural frequencies and static solutions of fixed-length structures.

These are the closed-form (or characteristic-equation) references of The method §7 (README) that
the tests, the benchmarks and the README's verification table compare the discretised models
against. All quantities are SI: lengths [m], linear densities [kg/m], stiffnesses EA [N] and
EI [N m^2], tensions [N], masses [kg], springs [N/m], gravity [m/s^2], angular frequencies
[rad/s]. Every root is bracketed by an interval that provably holds exactly one root and is then
polished with :func:`scipy.optimize.brentq` to (nearly) full double precision.
"""
from __future__ import annotations

import numpy as np
from scipy import optimize, special

__all__ = [
    "rod_end_mass_frequencies",
    "hanging_rope_frequencies",
    "tensioned_pinned_beam_frequencies",
    "clamped_clamped_beam_frequencies",
    "hanging_rod_static",
    "tensioned_clamped_beam_static",
]

_RTOL = 4.0 * np.finfo(float).eps  # the smallest relative tolerance brentq accepts
_XTOL = 1e-300  # absolute tolerance left to rtol: roots are found to relative round-off
_MAXITER = 400


def _brentq(f, a: float, b: float) -> float:
    return optimize.brentq(f, a, b, xtol=_XTOL, rtol=_RTOL, maxiter=_MAXITER)


def _check_positive(**values: float) -> None:
    for name, value in values.items():
        if not np.isfinite(value) or value <= 0.0:
            raise ValueError(f"{name} must be finite and > 0, got {value!r}")


def _check_count(n: int) -> int:
    if int(n) != n or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    return int(n)


def rod_end_mass_frequencies(
    length: float, linear_density: float, axial_stiffness: float, mass: float, n: int
) -> np.ndarray:
    """First ``n`` axial natural angular frequencies of a fixed rod carrying an end mass.

    Problem: a uniform rod on ``0 <= x <= l`` with axial displacement ``u(x, t)``,

        rho u_tt = EA u_xx,      u(0, t) = 0,      m u_tt(l, t) = -EA u_x(l, t).

    With ``u = U(x) cos(omega t)``, ``U = sin(b x)`` and ``omega = b sqrt(EA / rho)`` the end
    condition gives the characteristic equation ``(b l) tan(b l) = rho l / m``. It is solved as
    ``y sin y - mu cos y = 0`` (``y = b l``, ``mu = rho l / m``), which has no poles and exactly
    one root in each interval ``((k - 1) pi, (k - 1/2) pi)``, k = 1, 2, ... ``mass = 0`` gives the
    fixed-free rod, ``y = (k - 1/2) pi``.

    Parameters
    ----------
    length, linear_density, axial_stiffness : float
        ``l`` [m], ``rho`` [kg/m] and ``EA`` [N], all > 0.
    mass : float
        End mass ``m`` [kg], >= 0.
    n : int
        Number of frequencies.

    Returns
    -------
    numpy.ndarray
        ``omega_1 < ... < omega_n`` [rad/s].
    """
    _check_positive(length=length, linear_density=linear_density, axial_stiffness=axial_stiffness)
    n = _check_count(n)
    if not np.isfinite(mass) or mass < 0.0:
        raise ValueError(f"mass must be finite and >= 0, got {mass!r}")
    k = np.arange(1, n + 1)
    if mass == 0.0:
        y = (k - 0.5) * np.pi
    else:
        mu = linear_density * length / mass

        def f(y: float) -> float:
            return y * np.sin(y) - mu * np.cos(y)

        y = np.array([_brentq(f, (j - 1) * np.pi, (j - 0.5) * np.pi) for j in k])
    return y / length * np.sqrt(axial_stiffness / linear_density)


def _hanging_rope_determinant(omega, s_top, s_car, mass, spring, gravity):
    """Characteristic determinant of the hanging rope, each row scaled to unit length.

    Rows: ``W = 0`` at the top and ``(k - m omega^2) W - m g W_s = 0`` at the car, acting on the
    coefficients ``(A, B)`` of ``W = A J0(z) + B Y0(z)``. With unit rows the determinant is the
    sine of the angle between them: bounded by 1, continuous in omega > 0 (the rows never vanish,
    by the Wronskian of J and Y) and zero exactly at the natural frequencies.
    """
    omega = np.asarray(omega, dtype=float)
    z_top = 2.0 * omega * np.sqrt(s_top / gravity)
    z_car = 2.0 * omega * np.sqrt(s_car / gravity)
    top = np.stack([special.j0(z_top), special.y0(z_top)])
    # m g dW/ds = m g (dz/ds) dW/dz = -(2 m omega^2 / z) (A J1 + B Y1)
    inertia = spring - mass * omega**2
    slope = 2.0 * mass * omega**2 / z_car
    car = np.stack(
        [
            inertia * special.j0(z_car) + slope * special.j1(z_car),
            inertia * special.y0(z_car) + slope * special.y1(z_car),
        ]
    )
    top = top / np.hypot(top[0], top[1])
    car = car / np.hypot(car[0], car[1])
    return top[0] * car[1] - top[1] * car[0]


def _hanging_rope_grid(omega_lo, omega_hi, length, s_top, s_car, mass, spring, gravity):
    """Scan grid on ``[omega_lo, omega_hi]`` that resolves every gap between natural frequencies.

    Three scales are resolved: the high-mode spacing ``pi sqrt(g) / (2 (sqrt(s_top) -
    sqrt(s_car)))`` (the Bessel phase ``z_top - z_car`` grows by pi per mode), the first
    (pendulum-like) mode, and, for a heavy car, the narrow band ``|omega - sqrt(k/m)| ~
    sqrt(g / s_car)`` where the car row turns by pi and two modes veer close together.
    """
    spacing = np.pi * np.sqrt(gravity) / (2.0 * (np.sqrt(s_top) - np.sqrt(s_car)))
    step = spacing / 40.0
    # Rayleigh quotient of the shape x / l: an upper bound of the first frequency.
    rho_l = mass * length / s_car
    omega_1_up = np.sqrt((gravity / length * (mass + rho_l / 2.0) + spring) / (mass + rho_l / 3.0))
    parts = [
        np.arange(omega_lo, omega_hi + step, step),
        np.linspace(omega_lo, min(omega_1_up, omega_hi), 201),
    ]
    width = np.sqrt(gravity / s_car)
    omega_car = np.sqrt(spring / mass)
    if spring > 0.0 and width / 50.0 < step:
        band = np.arange(omega_car - 25.0 * width, omega_car + 25.0 * width, width / 50.0)
        parts.append(band[(band > omega_lo) & (band < omega_hi)])
    return np.unique(np.concatenate(parts))


def hanging_rope_frequencies(
    length: float, linear_density: float, mass: float, spring: float, gravity: float, n: int
) -> np.ndarray:
    """First ``n`` lateral natural angular frequencies of a hanging rope with a guided car.

    Problem: a rope fixed at the top ``x = 0`` hangs under gravity with the car (point mass
    ``m``) at its lower end ``x = l``; the car is restrained laterally by a spring ``k >= 0``.
    The tension is ``P(x) = (m + rho (l - x)) g`` and the lateral displacement ``w(x, t)`` obeys

        rho w_tt = (P w_x)_x,     w(0, t) = 0,     m w_tt(l, t) = -P(l) w_x(l, t) - k w(l, t).

    With ``s = m/rho + l - x`` (so ``P = rho g s``) and ``w = W(s) cos(omega t)`` the field
    equation becomes ``g (s W_s)_s + omega^2 W = 0``, solved by ``W = A J0(z) + B Y0(z)``,
    ``z = 2 omega sqrt(s / g)``. The boundary conditions are ``W = 0`` at
    ``s_top = m/rho + l`` and ``(k - m omega^2) W - m g W_s = 0`` at ``s_car = m/rho``; the
    frequencies are the roots of their 2x2 determinant. They are found by scanning a grid that
    resolves the smallest possible gap between roots (see ``_hanging_rope_grid``) for sign
    changes of the row-normalised determinant, then polished with brentq. The scan starts at
    half the lower bound ``sqrt(m g / ((m + rho l) l))`` of the first frequency (Rayleigh
    quotient with ``P >= m g`` and ``w^2 <= l int w_x^2``), so no root is missed below it.

    Parameters
    ----------
    length, linear_density, mass, gravity : float
        ``l`` [m], ``rho`` [kg/m], car mass ``m`` [kg] and ``g`` [m/s^2], all > 0.
    spring : float
        Lateral guide stiffness ``k`` [N/m], >= 0.
    n : int
        Number of frequencies.

    Returns
    -------
    numpy.ndarray
        ``omega_1 < ... < omega_n`` [rad/s]; with ``k = 0`` and ``rho l << m`` the first one is
        the pendulum frequency ``sqrt(g / l)``.
    """
    _check_positive(length=length, linear_density=linear_density, mass=mass, gravity=gravity)
    n = _check_count(n)
    if not np.isfinite(spring) or spring < 0.0:
        raise ValueError(f"spring must be finite and >= 0, got {spring!r}")
    s_car = mass / linear_density
    s_top = s_car + length
    args = (s_top, s_car, mass, spring, gravity)
    omega_lo = 0.5 * np.sqrt(mass * gravity / ((mass + linear_density * length) * length))
    spacing = np.pi * np.sqrt(gravity) / (2.0 * (np.sqrt(s_top) - np.sqrt(s_car)))
    omega_hi = omega_lo + (n + 2) * spacing + np.sqrt(spring / mass)
    while True:
        grid = _hanging_rope_grid(omega_lo, omega_hi, length, *args)
        det = _hanging_rope_determinant(grid, *args)
        det[det == 0.0] = np.finfo(float).tiny  # a root on a grid point is bracketed once
        change = np.flatnonzero(np.sign(det[:-1]) != np.sign(det[1:]))
        if change.size >= n:
            break
        omega_hi *= 2.0
    roots = [
        _brentq(lambda w: float(_hanging_rope_determinant(w, *args)), grid[i], grid[i + 1])
        for i in change[:n]
    ]
    return np.array(roots)


def tensioned_pinned_beam_frequencies(
    length: float, linear_density: float, bending_stiffness: float, tension: float, n: int
) -> np.ndarray:
    """First ``n`` natural angular frequencies of a tensioned, pinned-pinned Euler beam.

    Problem: ``rho w_tt + EI w_xxxx - P w_xx = 0`` on ``0 <= x <= l`` with uniform tension ``P``
    and ``w = w_xx = 0`` at both ends. The modes ``sin(j pi x / l)`` give

        omega_j = (j pi / l)^2 sqrt(EI / rho) sqrt(1 + P l^2 / (EI j^2 pi^2)).

    Parameters
    ----------
    length, linear_density, bending_stiffness : float
        ``l`` [m], ``rho`` [kg/m] and ``EI`` [N m^2], all > 0.
    tension : float
        ``P`` [N]; compressive (negative) values are accepted while ``omega_1^2 > 0``.
    n : int
        Number of frequencies.

    Returns
    -------
    numpy.ndarray
        ``omega_1 < ... < omega_n`` [rad/s].
    """
    _check_positive(
        length=length, linear_density=linear_density, bending_stiffness=bending_stiffness
    )
    n = _check_count(n)
    beta = np.arange(1, n + 1) * np.pi / length
    factor = 1.0 + tension / (bending_stiffness * beta**2)
    if factor[0] <= 0.0:
        raise ValueError(f"compressive tension {tension!r} N buckles the beam (first mode)")
    return beta**2 * np.sqrt(bending_stiffness / linear_density) * np.sqrt(factor)


def clamped_clamped_beam_frequencies(
    length: float, linear_density: float, bending_stiffness: float, n: int
) -> np.ndarray:
    """First ``n`` natural angular frequencies of a clamped-clamped Euler-Bernoulli beam.

    Problem: ``rho w_tt + EI w_xxxx = 0`` on ``0 <= x <= l`` with ``w = w_x = 0`` at both ends.
    The characteristic equation is ``cos(b l) cosh(b l) = 1`` and ``omega = b^2 sqrt(EI/rho)``.
    It is solved as ``cos y - 1/cosh y = 0`` (``y = b l``), which has exactly one root in each
    ``(j pi, (j + 1) pi)``, j = 1, 2, ...: ``y = 4.730040744862704, 7.853204624095838, ...``.

    Parameters
    ----------
    length, linear_density, bending_stiffness : float
        ``l`` [m], ``rho`` [kg/m] and ``EI`` [N m^2], all > 0.
    n : int
        Number of frequencies.

    Returns
    -------
    numpy.ndarray
        ``omega_1 < ... < omega_n`` [rad/s].
    """
    _check_positive(
        length=length, linear_density=linear_density, bending_stiffness=bending_stiffness
    )
    n = _check_count(n)

    def f(y: float) -> float:
        return np.cos(y) - 1.0 / np.cosh(y)

    y = np.array([_brentq(f, j * np.pi, (j + 1) * np.pi) for j in range(1, n + 1)])
    return (y / length) ** 2 * np.sqrt(bending_stiffness / linear_density)


def hanging_rod_static(
    x, *, length: float, linear_density: float, axial_stiffness: float, mass: float, gravity: float
) -> tuple[np.ndarray, np.ndarray]:
    """Static stretch of a rod hanging from ``x = 0`` with a mass at ``x = l``.

    Problem: ``EA u'' = -rho g`` on ``0 <= x <= l``, ``u(0) = 0``, ``EA u'(l) = m g``, with ``u``
    the axial displacement positive downward and ``x`` measured down from the fixed top. Then

        N(x) = EA u'(x) = (m + rho (l - x)) g,
        u(x) = g (m x + rho (l x - x^2 / 2)) / EA.

    Parameters
    ----------
    x : array_like
        Positions in ``[0, l]`` [m].
    length, linear_density, axial_stiffness, gravity : float
        ``l`` [m], ``rho`` [kg/m], ``EA`` [N] and ``g`` [m/s^2].
    mass : float
        Mass hanging at the lower end [kg].

    Returns
    -------
    u, axial_force : numpy.ndarray
        Displacement [m] and axial (tensile) force ``EA u_x`` [N] at ``x``.
    """
    x = np.asarray(x, dtype=float)
    force = (mass + linear_density * (length - x)) * gravity
    u = gravity * (mass * x + linear_density * (length * x - 0.5 * x**2)) / axial_stiffness
    return u, force


def tensioned_clamped_beam_static(
    x, *, length: float, bending_stiffness: float, tension: float, load: float
) -> dict:
    """Static deflection and internal forces of a clamped-clamped tensioned Euler beam.

    Problem: ``EI w'''' - P w'' = q`` on ``0 <= x <= l`` with uniform ``EI > 0``, tension
    ``P >= 0`` and lateral load ``q``, and ``w = w' = 0`` at both ends. With ``k = sqrt(P/EI)``,
    ``s = x - l/2`` and ``a = k l / 2`` the (symmetric) solution is

        w(x) = q (l^2/4 - s^2) / (2 P) + q l (cosh(k s) - cosh a) / (2 P k sinh a),
        M(x) = EI w''  = (q / k^2) ((k l / 2) cosh(k s) / sinh a - 1),
        V(x) = -EI w''' = -(q l / 2) sinh(k s) / sinh a,

    so the end shear forces are ``V(0) = q l / 2 = -V(l)`` (equilibrium; the slope is zero
    there) and the end moments ``M(0) = M(l) = (q/k^2) (a coth a - 1)``, which tends to the
    untensioned ``q l^2 / 12`` as ``P -> 0``. For ``k l > 40`` the ratios of hyperbolic
    functions are evaluated as exponentials of non-positive arguments, so large ``k l`` does
    not overflow. ``P = 0`` gives the polynomial ``w = q x^2 (l - x)^2 / (24 EI)``; for small
    ``k l > 0`` the relative round-off of ``M`` grows like ``eps / (k l)^2``.

    Parameters
    ----------
    x : array_like
        Positions in ``[0, l]`` [m].
    length, bending_stiffness : float
        ``l`` [m] and ``EI`` [N m^2], > 0.
    tension : float
        ``P`` [N], >= 0.
    load : float
        ``q`` [N/m] (positive in the direction of positive ``w``).

    Returns
    -------
    dict
        ``displacement`` [m], ``slope`` [-], ``bending_moment`` ``EI w''`` [N m] and
        ``shear_force`` ``-EI w'''`` [N] at ``x``.
    """
    _check_positive(length=length, bending_stiffness=bending_stiffness)
    if not np.isfinite(tension) or tension < 0.0:
        raise ValueError(f"tension must be finite and >= 0, got {tension!r}")
    x = np.asarray(x, dtype=float)
    l, ei, p, q = float(length), float(bending_stiffness), float(tension), float(load)
    if p == 0.0:
        return {
            "displacement": q * x**2 * (l - x) ** 2 / (24.0 * ei),
            "slope": q * x * (l - x) * (l - 2.0 * x) / (12.0 * ei),
            "bending_moment": q * (l**2 - 6.0 * l * x + 6.0 * x**2) / 12.0,
            "shear_force": q * (l - 2.0 * x) / 2.0,
        }
    k = np.sqrt(p / ei)
    a = 0.5 * k * l
    s = x - 0.5 * l
    if a < 20.0:
        ch, sh, coth = np.cosh(k * s) / np.sinh(a), np.sinh(k * s) / np.sinh(a), 1.0 / np.tanh(a)
    else:  # the same ratios without overflow
        e = np.exp(-2.0 * a)
        grow, decay = np.exp(k * np.abs(s) - a), np.exp(-k * np.abs(s) - a)
        ch = (grow + decay) / (1.0 - e)  # cosh(k s) / sinh(a)
        sh = np.sign(s) * (grow - decay) / (1.0 - e)  # sinh(k s) / sinh(a)
        coth = (1.0 + e) / (1.0 - e)
    return {
        "displacement": q * (0.25 * l**2 - s**2) / (2.0 * p) + q * l * (ch - coth) / (2.0 * p * k),
        "slope": -q * s / p + q * l * sh / (2.0 * p),
        "bending_moment": q / k**2 * (a * ch - 1.0),
        "shear_force": -0.5 * q * l * sh,
    }
