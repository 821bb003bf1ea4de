"""Exact natural frequencies (and Levy mode shapes) of rectangular membranes and Kirchhoff plates.

These are the references of the plate tests, the benchmark and the README; they share no code
with :mod:`sdsm.components.plate`. SI throughout: side lengths ``a`` (along x) and ``b`` (along y)
[m], tension per length ``T`` [N/m], flexural rigidity ``D = E h^3 / (12 (1 - nu^2))`` [N m],
mass per area ``rho_h`` [kg/m^2], edge beam bending stiffness ``EI`` [N m^2] and mass per length
``m_b`` [kg/m], angular frequencies [rad/s].

Membrane, all edges fixed: ``omega_mn = pi sqrt(T / rho_h) sqrt((m/a)^2 + (n/b)^2)``.

Plate, all edges simply supported (Navier): ``omega_mn = pi^2 sqrt(D / rho_h) ((m/a)^2 +
(n/b)^2)``.

Plate with ``x = 0, a`` and ``y = 0`` simply supported and ``y = b`` free, or carrying an
Euler-Bernoulli edge beam (Levy). With ``w = sin(alpha x) Y(y) cos(omega t)``,
``alpha = m pi / a`` and ``k = omega sqrt(rho_h / D)``, the plate equation
``D lap^2 w + rho_h w_tt = 0`` becomes ``Y'''' - 2 alpha^2 Y'' + (alpha^4 - k^2) Y = 0`` whose
characteristic roots are ``s^2 = alpha^2 +- k``. Let ``s1 = sqrt(k + alpha^2)`` and
``mu = k - alpha^2`` (either sign). The solution that meets ``Y(0) = Y''(0) = 0`` (the
simply supported ``y = 0``) is

    Y = A sinh(s1 y) + C S(y),     S(y) = sin(sqrt(mu) y) / sqrt(mu)

with ``S`` continued analytically through ``mu = 0`` (``S = y``) and below it
(``sinh(sqrt(-mu) y) / sqrt(-mu)``); ``S'' = -mu S`` and, with ``Cs = S'``, ``Cs'' = -mu Cs``.
Writing ``S`` this way keeps the determinant an entire function of ``k``: no branch switch at
``k = alpha^2``, where the lowest root of a wide plate (the edge wave, ``k ~ 0.998 alpha^2`` for
``nu = 0.3``) lies. At ``y = b`` the bending moment vanishes (a beam of no torsional stiffness
carries no moment) and the effective shear force balances the beam:

    w_yy + nu w_xx = 0                         ->  Y'' - nu alpha^2 Y = 0,
    D (w_yyy + (2 - nu) w_xxy) = EI w_xxxx + m_b w_tt
                                               ->  Y''' - (2 - nu) alpha^2 Y' - beta Y = 0,

``beta = (EI alpha^4 - m_b omega^2) / D`` (zero for a free edge). The 2 x 2 determinant in
``(A, C)`` is the characteristic function. Its first column is divided by ``cosh(s1 b)`` and,
for ``mu < 0``, its second by ``cosh(sqrt(-mu) b)``: positive factors, so the sign changes stay
where they are, and the entries stay O(1) for any ``alpha b``.

Roots: for each ``m`` the determinant is sampled on a uniform grid of ``s = sign(mu)
sqrt(|mu|)`` with spacing ``pi / (64 b)`` (the roots in ``s`` are about ``pi / b`` apart, as for
``sin(s b)``) and, near ``k = 0`` where a heavy beam puts a root, on a geometric grid down to
``1e-8 alpha^2`` (``k = 0`` itself is a spurious zero: both columns become ``sinh(alpha y)``,
so the determinant is rounding noise below ~1e-12 alpha^2);
every sign change is polished with :func:`scipy.optimize.brentq`. The search
for ``k`` stops at ``k_n`` of the all-simply-supported plate: that plate's first ``n`` modes
vanish on ``y = b``, so they are admissible for the free or beam edge with the same Rayleigh
quotient (the beam adds neither energy nor mass to them) and the ``n``-th root lies below it.
Families ``m = 1, 2, ...`` are taken until one has no root below that bound (the lowest root
of a family rises with ``alpha``). Published values: Leissa (1973), "The free vibration of
rectangular plates", J. Sound Vib. 31, 257-293, SS-SS-SS-F, ``nu = 0.3``, square:
``omega a^2 sqrt(rho_h / D) = 11.685, 27.756, 41.197, 59.066, 61.861, 90.294``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

__all__ = ["LevyMode", "levy_modes", "levy_frequencies", "membrane_frequencies",
           "navier_static", "simply_supported_plate_frequencies"]

_RTOL = 4.0 * np.finfo(float).eps
_SAMPLES_PER_ROOT = 64
_SIN_DERIVATIVE = (np.sin, np.cos, lambda u: -np.sin(u), lambda u: -np.cos(u),
                   np.sin)


def _positive(**values: float) -> None:
    for name, value in values.items():
        if not np.isfinite(value) or value <= 0.0:
            raise ValueError(f"{name} must be finite and > 0, got {value!r}")


def _pairs_lowest(a: float, b: float, n: int) -> np.ndarray:
    """``(m/a)^2 + (j/b)^2`` for the ``n`` smallest, ascending (both indices from 1)."""
    top = n + 1
    m, j = np.meshgrid(np.arange(1, top + 1), np.arange(1, top + 1), indexing="ij")
    return np.sort(((m / a) ** 2 + (j / b) ** 2).ravel())[:n]


def membrane_frequencies(a: float, b: float, tension: float, density: float,
                         n: int) -> np.ndarray:
    """First ``n`` angular frequencies [rad/s] of a membrane with fixed edges (tension per
    length ``tension`` [N/m], mass per area ``density`` [kg/m^2])."""
    _positive(a=a, b=b, tension=tension, density=density)
    return np.pi * np.sqrt(tension / density) * np.sqrt(_pairs_lowest(a, b, int(n)))


def simply_supported_plate_frequencies(a: float, b: float, D: float, rho_h: float,
                                       n: int) -> np.ndarray:
    """First ``n`` angular frequencies [rad/s] of a plate simply supported on all edges."""
    _positive(a=a, b=b, D=D, rho_h=rho_h)
    return np.pi**2 * np.sqrt(D / rho_h) * _pairs_lowest(a, b, int(n))


@dataclass(frozen=True)
class LevyMode:
    """One Levy mode ``w = sin(alpha x) Y(y)`` of the plate of :func:`levy_modes`:
    ``Y = A sinh(s1 y) / cosh(s1 b) + C S(y) / c_b`` with ``c_b = cosh(sqrt(-mu) b)`` for
    ``mu < 0`` and 1 otherwise (the scaled columns of the module)."""

    m: int
    omega: float
    alpha: float
    s1: float
    mu: float
    A: float
    C: float
    b: float

    def Y(self, y, d: int = 0) -> np.ndarray:
        """``d``-th derivative (d = 0..3) of ``Y`` at ``y``."""
        y = np.asarray(y, dtype=float)
        s1, mu, b = self.s1, self.mu, self.b
        first = s1**d * _hyperbolic_ratio(s1, y, b, odd=d % 2 == 1)
        s_part, c_part = _s_functions(mu, y, b)
        second = (s_part, c_part, -mu * s_part, -mu * c_part)[d]
        return self.A * first + self.C * second

    def derivative(self, x, y, dx: int = 0, dy: int = 0) -> np.ndarray:
        """``d^(dx+dy) w / dx^dx dy^dy`` on the grid ``x`` (rows) x ``y`` (columns)."""
        x = np.asarray(x, dtype=float)
        xs = self.alpha**dx * _SIN_DERIVATIVE[dx](self.alpha * x)
        return np.multiply.outer(xs, self.Y(y, dy))


def _hyperbolic_ratio(r: float, y, b: float, odd: bool):
    """``sinh(r y) / cosh(r b)`` (``odd``: ``cosh(r y) / cosh(r b)``) for ``0 <= y <= b``,
    from exponentials that cannot overflow."""
    y = np.asarray(y, dtype=float)
    sign = 1.0 if odd else -1.0
    return (np.exp(r * (y - b)) + sign * np.exp(-r * (y + b))) / (1.0 + np.exp(-2.0 * r * b))


def _s_functions(mu: float, y, b: float):
    """``(S(y), S'(y))`` divided by ``cosh(sqrt(-mu) b)`` when ``mu < 0``."""
    y = np.asarray(y, dtype=float)
    if mu > 0.0:
        r = np.sqrt(mu)
        return np.sin(r * y) / r, np.cos(r * y)
    if mu == 0.0:
        return y.copy(), np.ones_like(y)
    r = np.sqrt(-mu)
    return (_hyperbolic_ratio(r, y, b, odd=False) / r, _hyperbolic_ratio(r, y, b, odd=True))


def _matrix(k: float, alpha: float, b: float, nu: float, D: float, rho_h: float, EI: float,
            m_b: float, GJ: float = 0.0) -> np.ndarray:
    """The scaled 2 x 2 matrix of the edge conditions at ``y = b`` (module); ``EI < 0``
    stands for a clamped edge (``Y = Y' = 0``). A beam of torsional stiffness ``GJ`` resists
    the edge's twist ``w_xy``: its moment ``GJ w_xxy`` balances the plate's, ``D (w_yy + nu
    w_xx) = GJ w_xxy``, i.e. ``Y'' - nu alpha^2 Y + (GJ / D) alpha^2 Y' = 0`` (the shear
    condition is unchanged: the twist energy varies only with ``w_y``)."""
    s1 = np.sqrt(k + alpha**2)
    mu = k - alpha**2
    th = np.tanh(s1 * b)
    S, Cs = (float(v) for v in _s_functions(mu, b, b))
    if EI < 0.0:
        return np.array([[th, S], [s1, Cs]])
    omega2 = D * k**2 / rho_h
    beta = (EI * alpha**4 - m_b * omega2) / D
    a2 = alpha**2
    g = GJ / D
    return np.array([
        [(s1**2 - nu * a2) * th + g * a2 * s1, (-mu - nu * a2) * S + g * a2 * Cs],
        [s1 * (s1**2 - (2.0 - nu) * a2) - beta * th, (-mu - (2.0 - nu) * a2) * Cs - beta * S],
    ])


def _determinant(k, *args) -> float:
    return float(np.linalg.det(_matrix(k, *args)))


def levy_modes(a: float, b: float, D: float, rho_h: float, nu: float, n: int,
               beam_EI: float = 0.0, beam_mass: float = 0.0,
               clamped: bool = False, beam_GJ: float = 0.0) -> list[LevyMode]:
    """First ``n`` modes, by ascending ``omega``, of the plate simply supported on
    ``x = 0, a`` and ``y = 0`` and free on ``y = b`` (``beam_EI = beam_mass = 0``) or carrying
    an edge beam of bending stiffness ``beam_EI`` [N m^2] and mass per length ``beam_mass``
    [kg/m] there (see the module), and torsional stiffness ``beam_GJ`` [N m^2]
    (:func:`_matrix`); ``clamped``: ``y = b`` clamped instead (``Y(b) = Y'(b) =
    0``; its roots lie above the simply supported ones, so the search runs up to the ``n``-th
    ``pi^2 ((m/a)^2 + (2 j / b)^2)``, a generous bound; fewer than ``n`` roots below it would
    raise, so it can never drop a root silently)."""
    _positive(a=a, b=b, D=D, rho_h=rho_h)
    if not -1.0 < nu < 0.5:
        raise ValueError(f"nu must lie in (-1, 0.5), got {nu!r}")
    if beam_EI < 0.0 or beam_mass < 0.0:
        raise ValueError("beam_EI and beam_mass must be >= 0")
    if clamped:
        beam_EI, beam_mass = -1.0, 0.0
    n = int(n)
    # a beam's torsion stiffens the simply supported plate's modes (they twist the edge),
    # so the bound is then the clamped one's: those modes neither bend nor twist the beam
    wide = clamped or beam_GJ > 0.0
    k_cap = np.pi**2 * _pairs_lowest(a, b / 2.0 if wide else b, n)[-1] * (1.0 + 1e-9)
    found: list[LevyMode] = []
    for m in range(1, 10_000):
        alpha = m * np.pi / a
        if k_cap <= 0.0:
            break
        args = (alpha, b, nu, D, rho_h, beam_EI, beam_mass, beam_GJ)
        # s = sign(mu) sqrt(|mu|) from k -> 0+ (s -> -alpha) to k_cap
        s_hi = np.sign(k_cap - alpha**2) * np.sqrt(abs(k_cap - alpha**2))
        h = np.pi / (_SAMPLES_PER_ROOT * b)
        s = np.linspace(-alpha, s_hi, max(int(np.ceil((s_hi + alpha) / h)), 8) + 1)[1:]
        k = alpha**2 + np.sign(s) * s**2
        # a heavy beam puts a root close to k = 0, where the uniform grid in s is coarse
        k = np.union1d(k, np.geomspace(1e-8, 1.0, 161)[:-1] * min(alpha**2, k_cap))
        k = k[k <= k_cap]
        values = np.array([_determinant(kk, *args) for kk in k])
        roots = []
        for i in np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0.0):
            roots.append(optimize.brentq(_determinant, k[i], k[i + 1], args=args,
                                         xtol=1e-300, rtol=_RTOL, maxiter=400))
        if not roots:
            break
        for kk in roots:
            found.append(_mode(m, kk, *args))
    found.sort(key=lambda mode: mode.omega)
    if len(found) < n:
        raise ValueError(f"found {len(found)} roots below the bound, expected {n}")
    return found[:n]


def _mode(m, k, alpha, b, nu, D, rho_h, EI, m_b, GJ=0.0) -> LevyMode:
    """The mode of root ``k``: ``(A, C)`` span the null space of the edge matrix."""
    mat = _matrix(k, alpha, b, nu, D, rho_h, EI, m_b, GJ)
    row = mat[int(np.argmax(np.abs(mat).sum(axis=1)))]
    A, C = -row[1], row[0]
    norm = np.hypot(A, C)
    return LevyMode(m=m, omega=float(np.sqrt(D / rho_h) * k), alpha=alpha,
                    s1=float(np.sqrt(k + alpha**2)), mu=float(k - alpha**2), A=A / norm,
                    C=C / norm, b=b)


def levy_frequencies(a: float, b: float, D: float, rho_h: float, nu: float, n: int,
                     beam_EI: float = 0.0, beam_mass: float = 0.0,
                     clamped: bool = False, beam_GJ: float = 0.0) -> np.ndarray:
    """The ``omega`` [rad/s] of :func:`levy_modes`."""
    return np.array([mode.omega for mode in levy_modes(a, b, D, rho_h, nu, n, beam_EI,
                                                       beam_mass, clamped, beam_GJ)])


def navier_static(a: float, b: float, D: float, nu: float, x: float, y: float, *,
                  pressure: float = 0.0, force: float = 0.0, at=(0.0, 0.0),
                  terms: int = 400) -> dict:
    """Static deflection ``w`` and moments ``Mx``, ``My`` at ``(x, y)`` of a plate simply
    supported on all edges (Navier's double sine series, Timoshenko and Woinowsky-Krieger
    1959, sec. 28-29) under a uniform ``pressure`` [Pa] and a point ``force`` [N] at ``at``:

        w = sum_{m,n} w_mn sin(alpha_m x) sin(beta_n y),   alpha_m = m pi / a, beta_n = n pi / b,
        w_mn = q_mn / (D (alpha_m^2 + beta_n^2)^2),
        q_mn = 16 p / (pi^2 m n)  (m, n odd)  +  4 F sin(alpha_m x0) sin(beta_n y0) / (a b),
        Mx = D sum w_mn (alpha_m^2 + nu beta_n^2) sin sin,  My likewise with alpha, beta swapped,

    ``terms`` x ``terms`` terms (the moments of a point force diverge at its point: ask them
    elsewhere)."""
    _positive(a=a, b=b, D=D)
    m = np.arange(1, terms + 1)[:, None]
    n = np.arange(1, terms + 1)[None, :]
    al, be = m * np.pi / a, n * np.pi / b
    odd = (m % 2 == 1) & (n % 2 == 1)
    q = np.where(odd, 16.0 * pressure / (np.pi**2 * m * n), 0.0)
    q = q + 4.0 * force * np.sin(al * at[0]) * np.sin(be * at[1]) / (a * b)
    wmn = q / (D * (al**2 + be**2) ** 2)
    s = np.sin(al * x) * np.sin(be * y)
    return {"w": float(np.sum(wmn * s)),
            "Mx": float(D * np.sum(wmn * (al**2 + nu * be**2) * s)),
            "My": float(D * np.sum(wmn * (be**2 + nu * al**2) * s))}
