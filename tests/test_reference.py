"""Exact references of README, The method §7 against independent numerical solutions.

Each reference is checked by a method that shares no code with it: linear finite elements for
the eigenvalue problems, finite differences for the moving string and the static rod, tabulated
roots and asymptotic limits for the rest.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy import sparse, special
from scipy.integrate import solve_ivp
from scipy.sparse.linalg import eigsh

from sdsm.reference import (
    clamped_clamped_beam_frequencies,
    hanging_rod_static,
    hanging_rope_frequencies,
    moving_string_displacement,
    moving_string_slope,
    moving_string_velocity,
    rod_end_mass_frequencies,
    tensioned_pinned_beam_frequencies,
)

G = 9.81


def fe_frequencies(length, stiffness, density, mass, spring, n_modes, n_el=2000):
    """Linear-element frequencies of ``(p U')' + rho omega^2 U = 0``, ``U(0) = 0``.

    ``stiffness(x)`` is ``p`` (``EA`` for a rod, tension ``P`` for a string), linear at most, so
    the element stiffness ``p(x_mid) / h`` is exact; consistent mass; the end body at ``x = l``
    adds ``mass`` to the last diagonal of M and ``spring`` to that of K.
    """
    h = length / n_el
    k_el = stiffness((np.arange(n_el) + 0.5) * h) / h
    m_el = density * h / 6.0
    k_diag = np.r_[k_el[:-1] + k_el[1:], k_el[-1] + spring]
    m_diag = np.r_[np.full(n_el - 1, 4.0 * m_el), 2.0 * m_el + mass]
    k_off, m_off = -k_el[1:], np.full(n_el - 1, m_el)
    stiff = sparse.diags([k_off, k_diag, k_off], [-1, 0, 1], format="csc")
    mass_matrix = sparse.diags([m_off, m_diag, m_off], [-1, 0, 1], format="csc")
    eig = eigsh(stiff, k=n_modes, M=mass_matrix, sigma=0.0, which="LM", return_eigenvectors=False)
    return np.sqrt(np.sort(eig))


# --- rod with end mass ----------------------------------------------------------------------


def test_rod_matches_finite_elements():
    l, rho, ea, m = 10.0, 5.0, 1.0e6, 20.0
    exact = rod_end_mass_frequencies(l, rho, ea, m, 3)
    fe = fe_frequencies(l, lambda x: np.full_like(x, ea), rho, m, 0.0, 3)
    np.testing.assert_allclose(exact, fe, rtol=1e-5)
    assert exact[0] == pytest.approx(51.08193786, rel=1e-8)


def test_rod_heavy_mass_is_a_spring_mass_oscillator():
    l, rho, ea = 10.0, 5.0, 1.0e6
    m = 1.0e4 * rho * l  # rho l / m = 1e-4: omega_1 = sqrt(EA / (l m)) (1 - rho l / (6 m))
    omega_1 = rod_end_mass_frequencies(l, rho, ea, m, 1)[0]
    assert omega_1 / np.sqrt(ea / (l * m)) - 1.0 == pytest.approx(-1e-4 / 6.0, rel=1e-3)


def test_rod_without_mass_is_fixed_free():
    l, rho, ea = 2.0, 3.0, 12.0
    omega = rod_end_mass_frequencies(l, rho, ea, 0.0, 4)
    fixed_free = (np.arange(4) + 0.5) * np.pi / l * np.sqrt(ea / rho)
    np.testing.assert_allclose(omega, fixed_free, rtol=1e-15)


# --- hanging rope with car and guide spring ------------------------------------------------


@pytest.mark.parametrize(
    ("length", "rho", "mass", "spring"),
    [
        (50.0, 1.0, 100.0, 0.0),
        (50.0, 1.0, 100.0, 2000.0),
        # heavy car whose spring-mass frequency sits on the second rope mode: two modes veer to
        # within 0.2 % of each other, far below the high-mode spacing of 139 rad/s
        (50.0, 1.0, 5.0e5, 5.0e5 * (2.0 * np.pi * np.sqrt(G * 5.0e5) / 50.0) ** 2),
    ],
)
def test_hanging_rope_matches_finite_elements(length, rho, mass, spring):
    exact = hanging_rope_frequencies(length, rho, mass, spring, G, 6)
    fe = fe_frequencies(length, lambda x: (mass + rho * (length - x)) * G, rho, mass, spring, 6)
    # FE frequencies are upper bounds in order: agreement term by term means none was missed
    np.testing.assert_allclose(exact, fe, rtol=1e-4)
    assert np.all(np.diff(exact) > 0.0)


def test_hanging_rope_light_rope_is_a_pendulum():
    l, m = 10.0, 100.0
    for rho in (1e-2, 1e-4):
        omega_1 = hanging_rope_frequencies(l, rho, m, 0.0, G, 1)[0]
        # Rayleigh quotient of w = x / l: omega^2 = (g / l) (1 + rho l / (6 m))
        assert omega_1 / np.sqrt(G / l) - 1.0 == pytest.approx(rho * l / (12.0 * m), rel=1e-2)


def test_hanging_rope_light_car_is_a_hanging_chain():
    l, rho = 20.0, 2.0
    omega = hanging_rope_frequencies(l, rho, 1e-9, 0.0, G, 8)
    chain = special.jn_zeros(0, 8) / 2.0 * np.sqrt(G / l)  # J0(2 omega sqrt(l / g)) = 0
    np.testing.assert_allclose(omega, chain, rtol=1e-9)


def test_hanging_rope_many_modes_are_increasing_with_asymptotic_spacing():
    l, rho, m = 100.0, 1.5, 800.0
    omega = hanging_rope_frequencies(l, rho, m, 5.0e4, G, 40)
    s_car, s_top = m / rho, m / rho + l
    spacing = np.pi * np.sqrt(G) / (2.0 * (np.sqrt(s_top) - np.sqrt(s_car)))
    gaps = np.diff(omega)
    assert np.all(gaps > 0.0)
    np.testing.assert_allclose(gaps[-10:], spacing, rtol=1e-3)


# --- beams ---------------------------------------------------------------------------------


def test_pinned_beam_limits():
    l, rho, ei = 3.0, 2.0, 50.0
    j = np.arange(1, 6)
    bending = (j * np.pi / l) ** 2 * np.sqrt(ei / rho)
    omega = tensioned_pinned_beam_frequencies(l, rho, ei, 0.0, 5)
    np.testing.assert_allclose(omega, bending, rtol=1e-15)
    p = 1.0e12  # tension-dominated: the taut string j pi c / l, bending adds < 1e-9
    string = j * np.pi / l * np.sqrt(p / rho)
    omega = tensioned_pinned_beam_frequencies(l, rho, ei, p, 5)
    np.testing.assert_allclose(omega, string, rtol=1e-9)


def test_clamped_beam_tabulated_roots():
    y = np.sqrt(clamped_clamped_beam_frequencies(1.0, 1.0, 1.0, 8))
    tabulated = [4.730040744862704, 7.853204624095838, 10.99560783800167]
    np.testing.assert_allclose(y[:3], tabulated, rtol=1e-12)
    # higher roots approach (j + 1/2) pi from alternate sides: cos y = 1 / cosh y ~ 2 exp(-y)
    offset = y - (np.arange(1, 9) + 0.5) * np.pi
    expected = -2.0 * np.exp(-y[3:7]) * (-1.0) ** np.arange(4)
    np.testing.assert_allclose(offset[3:7], expected, rtol=1e-3)
    # omega = (y / l)^2 sqrt(EI / rho)
    omega = clamped_clamped_beam_frequencies(2.0, 3.0, 12.0, 1)
    np.testing.assert_allclose(omega, (4.730040744862704 / 2.0) ** 2 * 2.0, rtol=1e-12)


# --- moving string -------------------------------------------------------------------------

L0, C = 1.0, 1.0


def sway(t):
    """S = A (1 - cos(Omega t)), max |S'| = 0.3 c."""
    return 0.3 * (1.0 - np.cos(t)), 0.3 * np.sin(t)


def retract(t):
    """The string shortens to 0.55 l0 and comes back."""
    return -0.225 * (1.0 - np.cos(1.3 * t)), -0.225 * 1.3 * np.sin(1.3 * t)


def bump(s):
    return np.sin(np.pi * s / L0) ** 4


def string_kwargs(travel, shape=bump):
    return dict(initial_length=L0, wave_speed=C, travel=travel, initial_shape=shape)


def test_fixed_length_string_is_a_standing_wave():
    still = lambda t: (0.0 * t, 0.0 * t)  # noqa: E731
    mode = lambda s: np.sin(np.pi * s / L0)  # noqa: E731
    x = np.linspace(0.0, L0, 41)
    for t in (0.0, 0.37, 1.0, 2.5, 7.3):
        w = moving_string_displacement(x, t, **string_kwargs(still, mode))
        np.testing.assert_allclose(w, mode(x) * np.cos(np.pi * C * t / L0), rtol=0, atol=1e-12)


@pytest.mark.parametrize("travel", [sway, retract])
def test_moving_string_boundary_conditions(travel):
    for t in (0.4, 1.7, 3.2, 4.0, 6.5, 9.9):
        ends = np.array([0.0, L0 + travel(t)[0]])
        w = moving_string_displacement(ends, t, **string_kwargs(travel))
        np.testing.assert_allclose(w, 0.0, rtol=0, atol=1e-12)


def fd_moving_string(n, times, travel, acceleration, shape):
    """Second-order finite differences on xi = x / l(t) of the Eulerian moving-string equation.

    w_tt + 2 v w_xt + (v^2 - c^2) w_xx + v_t w_x = 0, w(0) = w(l) = 0, with w(x, t) = u(x / l, t)
    expanded by the chain rule; method of lines with DOP853.
    """
    h = 1.0 / n
    xi = np.arange(1, n) * h

    def pad(u):  # u with the zero boundary values (np.pad costs ten times more per call)
        p = np.empty(u.size + 2)
        p[0] = p[-1] = 0.0
        p[1:-1] = u
        return p

    def d1(u):
        p = pad(u)
        return (p[2:] - p[:-2]) / (2.0 * h)

    def d2(u):
        p = pad(u)
        return (p[2:] - 2.0 * u + p[:-2]) / h**2

    def rhs(t, y):
        u, ut = y[: n - 1], y[n - 1 :]
        s, v = travel(t)
        a, l = acceleration(t), L0 + s
        xi_t, xi_tt = -xi * v / l, -xi * (a / l - 2.0 * v**2 / l**2)
        ux, uxx, uxt = d1(u), d2(u), d1(ut)
        wx, wxx = ux / l, uxx / l**2
        wxt = (uxt + xi_t * uxx) / l - v * ux / l**2
        wtt = (C**2 - v**2) * wxx - 2.0 * v * wxt - a * wx
        return np.concatenate([ut, wtt - 2.0 * xi_t * uxt - xi_t**2 * uxx - xi_tt * ux])

    y0 = np.concatenate([shape(xi * L0), np.zeros(n - 1)])  # S'(0) = 0: u_t = Dw/Dt = 0
    sol = solve_ivp(
        rhs, (0.0, times[-1]), y0, method="DOP853", rtol=1e-8, atol=1e-10, t_eval=times
    )
    return xi, sol.y[: n - 1]


def test_moving_string_matches_finite_differences():
    times = np.array([1.3, 2.7, 4.0, 6.0])  # up to six transit times l0 / c, S' changes sign
    coarse_xi, coarse = fd_moving_string(200, times, sway, lambda t: 0.3 * np.cos(t), bump)
    _, fine = fd_moving_string(400, times, sway, lambda t: 0.3 * np.cos(t), bump)
    richardson = (4.0 * fine[1::2] - coarse) / 3.0  # removes the O(h^2) error
    for k, t in enumerate(times):
        exact = moving_string_displacement(coarse_xi * (L0 + sway(t)[0]), t, **string_kwargs(sway))
        err_coarse, err_fine = (np.abs(u[:, k] - exact).max() for u in (coarse, fine[1::2]))
        assert err_fine < 3e-4 and err_coarse / err_fine == pytest.approx(4.0, rel=0.05)
        np.testing.assert_allclose(richardson[:, k], exact, rtol=0, atol=3e-5)


@pytest.mark.parametrize("travel", [sway, retract])
def test_moving_string_velocity_and_slope_are_derivatives(travel):
    shape = lambda s: np.sin(np.pi * s / L0)  # noqa: E731
    slope = lambda s: np.pi / L0 * np.cos(np.pi * s / L0)  # noqa: E731
    kwargs = dict(initial_length=L0, wave_speed=C, travel=travel)
    t, dt, dx = 3.1, 1e-5, 1e-5
    s = np.linspace(0.5, 0.95, 7)  # material points that stay inside the span
    x = s + travel(t)[0]

    def w(xx, tt):
        return moving_string_displacement(xx, tt, initial_shape=shape, **kwargs)

    material_rate = (w(s + travel(t + dt)[0], t + dt) - w(s + travel(t - dt)[0], t - dt)) / (2 * dt)
    spatial_slope = (w(x + dx, t) - w(x - dx, t)) / (2 * dx)
    velocity = moving_string_velocity(x, t, initial_slope=slope, **kwargs)
    np.testing.assert_allclose(velocity, material_rate, rtol=0, atol=1e-8)
    slope_x = moving_string_slope(x, t, initial_slope=slope, **kwargs)
    np.testing.assert_allclose(slope_x, spatial_slope, rtol=0, atol=1e-8)


def test_moving_string_rejects_bad_input():
    with pytest.raises(ValueError, match="x must lie"):
        moving_string_displacement(np.array([1.5]), 0.5, **string_kwargs(retract))
    with pytest.raises(ValueError, match="not below c"):
        moving_string_displacement(np.array([0.1]), 3.0, **string_kwargs(lambda t: (1.5 * t, 1.5)))
    with pytest.raises(ValueError, match="S\\(0\\) = 0"):
        moving_string_displacement(np.array([0.0]), 0.1, **string_kwargs(lambda t: (t + 0.1, 1.0)))


def test_frequency_functions_reject_bad_input():
    with pytest.raises(ValueError, match="mass must be finite and >= 0"):
        rod_end_mass_frequencies(1.0, 1.0, 1.0, -1.0, 2)
    with pytest.raises(ValueError, match="spring must be finite and >= 0"):
        hanging_rope_frequencies(1.0, 1.0, 1.0, -5.0, G, 2)
    with pytest.raises(ValueError, match="mass must be finite and > 0"):
        hanging_rope_frequencies(1.0, 1.0, 0.0, 0.0, G, 2)
    with pytest.raises(ValueError, match="n must be a positive integer"):
        clamped_clamped_beam_frequencies(1.0, 1.0, 1.0, 0)
    with pytest.raises(ValueError, match="buckles"):
        tensioned_pinned_beam_frequencies(1.0, 1.0, 1.0, -20.0, 2)  # P_cr = pi^2 EI / l^2


# --- hanging rod, static -------------------------------------------------------------------


def test_hanging_rod_static_equilibrium():
    l, rho, ea, m = 30.0, 4.0, 2.0e7, 500.0
    params = dict(length=l, linear_density=rho, axial_stiffness=ea, mass=m, gravity=G)
    x = np.linspace(0.0, l, 301)
    h = x[1] - x[0]
    u, force = hanging_rod_static(x, **params)
    # u is quadratic: central and one-sided 3-point differences are exact up to round-off
    curvature = (u[2:] - 2.0 * u[1:-1] + u[:-2]) / h**2
    np.testing.assert_allclose(ea * curvature, -rho * G, rtol=1e-6)
    assert u[0] == 0.0
    end_slope = (3.0 * u[-1] - 4.0 * u[-2] + u[-3]) / (2.0 * h)
    assert ea * end_slope == pytest.approx(m * G, rel=1e-9)
    np.testing.assert_allclose(force, ea * np.gradient(u, h, edge_order=2), rtol=1e-9)
    assert force[0] == pytest.approx((m + rho * l) * G, rel=1e-15)
