"""Tier 1-3 for time integration: the moving string against the exact characteristics
solution (README, The method §7.4), its convergence, and energy conservation (§7.5)."""
import math

import numpy as np
import pytest

import sdsm
from sdsm.reference import moving_string_displacement

from helpers import MOVING, hanging_rope, moving_string, moving_travel

XI = np.linspace(0.0, 1.0, 41)


def _moving_string_error(trials: int) -> float:
    """Largest |w - w_exact| over the grid at t = 0.25, 0.5, 0.75, 1 s (10 wave transits),
    relative to the initial amplitude."""
    result = sdsm.run(sdsm.build(moving_string(trials)))
    fields = result.fields(XI)["s"]
    c = math.sqrt(MOVING["P"] / MOVING["rho"])
    l0, amp = MOVING["l0"], MOVING["amp"]
    worst = 0.0
    for k, t in enumerate(result.time):
        exact = moving_string_displacement(
            XI * fields["length"][k], t, initial_length=l0, wave_speed=c, travel=moving_travel,
            initial_shape=lambda s: amp * np.sin(np.pi * s / l0))
        worst = max(worst, np.abs(fields["displacement"][k] - exact).max())
    return worst / amp


def test_length_follows_the_travel_law():
    result = sdsm.run(sdsm.build(moving_string(4)))
    fields = result.fields(XI)["s"]
    travel = np.array([moving_travel(t) for t in result.time])
    assert np.allclose(fields["length"], MOVING["l0"] + travel[:, 0], rtol=0, atol=1e-12)
    assert np.allclose(fields["material_speed"], travel[:, 1], rtol=0, atol=1e-12)


def test_moving_string_matches_characteristics_and_converges():
    """Error below 1e-4 of the amplitude and falling steadily with the trial count (observed
    about N^-4: the exact solution is smooth, its remainder after the boundary-induced terms
    has sine coefficients falling fast)."""
    trials = np.array([4, 8, 16])
    errors = np.array([_moving_string_error(int(n)) for n in trials])
    assert errors[0] < 1e-4
    assert np.all(np.diff(errors) < 0)
    slope = np.polyfit(np.log(trials), np.log(errors), 1)[0]
    assert slope < -3.0, errors


def _energy_history(doc):
    model = sdsm.build(doc)
    result = sdsm.run(model)
    return np.array([model.energy(t, z, zd) for t, z, zd in
                     zip(result.time, result.z, result.zdot)])


def test_energy_conserved_for_stationary_string():
    """Constant length, no material motion, no damping: the discrete energy is conserved to
    the integrator tolerance over many periods."""
    doc = hanging_rope(12, extra="initial: {type: coordinates, internal: {rope: [0.05, 0.0, 0.01]}}")
    doc = sdsm.case_from_text(doc.text, overrides=[
        "solver.end_time=20.0", "solver.output_step=0.5", "solver.rtol=1e-10",
        "solver.atol=1e-12"])
    energy = _energy_history(doc)
    assert energy[0] > 0
    assert np.abs(energy / energy[0] - 1.0).max() < 1e-7


def test_energy_decays_with_distributed_damping():
    """With distributed damping the energy decreases monotonically (a check that damping has
    the right sign)."""
    doc = hanging_rope(8, extra="initial: {type: coordinates, internal: {rope: [0.05]}}")
    doc = sdsm.case_from_text(doc.text, overrides=["components.rope.damping=0.5",
                                                   "solver.end_time=5.0", "solver.output_step=0.25"])
    energy = _energy_history(doc)
    assert np.all(np.diff(energy) < 0)
    assert energy[-1] < 0.9 * energy[0]


def test_car_on_a_massless_limit_rope_is_a_pendulum_on_a_spring():
    """A very light rope: the car swings as a pendulum on a spring, omega^2 = g/l + k/m."""
    doc = hanging_rope(6, rho=1e-4, mass=1500.0, spring=3000.0)
    omega = math.sqrt(9.81 / 120.0 + 3000.0 / 1500.0)
    assert sdsm.modes(sdsm.build(doc)).omega[0] == pytest.approx(omega, rel=1e-4)
