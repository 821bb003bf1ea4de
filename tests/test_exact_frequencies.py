"""Tier 1 and 2: natural frequencies against README, The method §7.1-7.2, and their convergence."""
import numpy as np
import pytest

import sdsm
from sdsm.reference import hanging_rod_static, hanging_rope_frequencies, rod_end_mass_frequencies
from sdsm.solve.integrate import initial_state
from sdsm.solve.result import Result

from helpers import hanging_rope, rod_with_car


def _rod_error(trials, n=4, curvature=True, rho=1.5):
    doc = rod_with_car(trials, curvature=curvature, rho=rho)
    exact = rod_end_mass_frequencies(100.0, rho, 2.0e7, 1000.0, n)
    return np.abs(sdsm.modes(sdsm.build(doc), count=n).omega / exact - 1.0)


def test_rod_with_end_mass_frequencies_to_1e6():
    """First 4 axial frequencies of rope + car within 1e-6 relative at 10 trials."""
    assert _rod_error(10).max() < 1e-6


def test_heavy_rope_light_car_rod_frequencies():
    """rho l / m = 3 (rope heavier than the car) still within 1e-6 at 20 trials."""
    doc = rod_with_car(20, rho=30.0, mass=1000.0)
    exact = rod_end_mass_frequencies(100.0, 30.0, 2.0e7, 1000.0, 4)
    got = sdsm.modes(sdsm.build(doc), count=4).omega
    assert np.abs(got / exact - 1.0).max() < 1e-6


@pytest.mark.parametrize("spring", [1e-6, 2.0e4])
def test_hanging_rope_car_guide_spring_lateral_frequencies(spring):
    """First 6 lateral frequencies (Bessel solution, §7.2) within 1e-6 at 10 trials; with a
    vanishing spring the first is the pendulum-like mode."""
    doc = hanging_rope(10, spring=spring)
    exact = hanging_rope_frequencies(120.0, 1.2, 1500.0, spring, 9.81, 6)
    got = sdsm.modes(sdsm.build(doc)).omega
    assert np.abs(got / exact - 1.0).max() < 1e-6
    if spring < 1:
        assert got[0] == pytest.approx(np.sqrt(9.81 / 120.0), rel=0.01)


def test_frequency_error_falls_with_trials_at_the_expected_rate():
    """Observed convergence: without the curvature terms the remainder expanded in sines has
    a nonzero second derivative at the ends, its coefficients fall like j^-3, the energy
    error like N^-3, and so the (Rayleigh-Ritz) frequency error like N^-3. With them the
    coefficients fall like j^-5 and the frequency error like N^-7 asymptotically (measured
    -6.5 over this range). Second mode of a heavy rope (rho l / m = 3), so that the errors
    stay above round-off; fit the log-log slope."""
    trials = np.array([6, 8, 12, 16])
    errors = {c: np.array([_rod_error(int(n), n=2, curvature=c, rho=30.0)[1] for n in trials])
              for c in (False, True)}
    slope_plain = np.polyfit(np.log(trials), np.log(errors[False]), 1)[0]
    slope_sdsm = np.polyfit(np.log(trials), np.log(errors[True]), 1)[0]
    assert slope_plain == pytest.approx(-3.0, abs=0.3)
    assert slope_sdsm < -5.5
    assert np.all(np.diff(errors[True]) < 0) and np.all(errors[True] < errors[False])


def test_static_stretch_and_tension_of_hanging_rod():
    """Static equilibrium of the rod with car under gravity against the closed form: the
    displacement is quadratic in x, which the boundary-induced cubic terms represent
    exactly, so displacement and axial force agree to round-off even at 2 trials."""
    for trials in (2, 8):
        model = sdsm.build(rod_with_car(trials))
        z0, zd0 = initial_state(model)
        fields = Result(model, np.array([0.0]), z0[None], zd0[None]).fields(np.linspace(0, 1, 11))
        u, force = hanging_rod_static(np.linspace(0, 100.0, 11), length=100.0, linear_density=1.5,
                                      axial_stiffness=2.0e7, mass=1000.0, gravity=9.81)
        assert np.abs(fields["rope"]["displacement"][0] - u).max() < 1e-9 * u.max()
        assert np.abs(fields["rope"]["tension"][0] / force - 1.0).max() < 1e-9
