"""``initial: static`` is the equilibrium at rest (no inertial load of the excitation at the
start time); ``initial: quasi_static`` keeps the loads of the equations of motion at t0. A
string of fixed length and tension between a swaying top support and a fixed bottom, the top
moving as A (1 - cos w t), whose acceleration at t = 0 is A w^2."""
import math

import numpy as np
import pytest

import sdsm
from sdsm.solve.integrate import initial_state

A, F, L, T, RHO = 0.02, 0.5, 30.0, 2.0e4, 1.5


def _case(initial: str, trials: int = 24):
    return sdsm.case_from_text(f"""
name: sway_start
laws:
  sway: {{type: raised_cosine, amplitude: {A}, frequency: {F}}}
components:
  - {{id: top, type: support}}
  - {{id: rope, type: string, length: {L}, linear_density: {RHO}, tension: {{type: constant, value: {T}}}, trials: {trials}}}
interfaces:
  - {{type: join, points: [top, rope.start], directions: [lateral]}}
  - {{type: fixed, point: rope.end}}
excitations:
  - {{type: motion, support: top, direction: lateral, displacement: sway}}
initial: {{type: {initial}}}
solver: {{end_time: 0.1, output_step: 0.05}}
""")


def _bow(initial: str, trials: int = 24) -> float:
    """Midspan lateral displacement at t = 0 [m]."""
    model = sdsm.build(_case(initial, trials))
    z0, zd0 = initial_state(model)
    result = sdsm.solve.result.Result(model=model, time=np.array([0.0]), z=z0[None],
                                      zdot=zd0[None], stats={})
    field = result.fields(np.array([0.5]))["rope"]
    return float(np.ravel(field["displacement"])[0])


def test_static_start_is_straight():
    """Top at 0 at t = 0 and no inertial load: every coordinate is zero (exact)."""
    model = sdsm.build(_case("static"))
    z0, zd0 = initial_state(model)
    assert np.array_equal(z0, np.zeros(model.n)) and np.array_equal(zd0, np.zeros(model.n))
    assert _bow("static") == 0.0


def test_quasi_static_start_carries_the_inertial_bow():
    """``K z = f(t0)`` with the support's acceleration a0 = A w^2: the mapped string's
    internal part solves T w'' = rho a0 (1 - x/l) with w(0) = w(l) = 0, whose midspan value is
    rho a0 l^2 / (16 T) in magnitude (the boundary-induced part is zero at t = 0); to 1e-4
    relative at 24 sine trials (the load's sine coefficients fall as 1/j, the solution's as
    1/j^3)."""
    a0 = A * (2 * math.pi * F) ** 2
    exact = RHO * a0 * L**2 / (16 * T)
    got = _bow("quasi_static")
    assert abs(abs(got) / exact - 1.0) < 1e-4, (got, exact)


def test_initial_types_are_named_in_the_error():
    from sdsm.errors import CaseError

    with pytest.raises(CaseError, match=r"^<string>:13: initial\.type: unknown type "
                       r"'quasistatic' \(expected one of: static, quasi_static, rest, "
                       r"coordinates\)$"):
        _case("quasistatic")


def test_raised_cosine_law_values_rates_and_acceleration():
    """A (1 - cos w (t - t0)) + offset: value, rate, acceleration and jerk against the formula
    to 1e-15 of their scales; from rest at t0 with acceleration A w^2."""
    from sdsm.laws.factory import make_law
    from sdsm.laws.specs import RaisedCosineLaw

    spec = RaisedCosineLaw(type="raised_cosine", amplitude=0.02, frequency=0.5, offset=0.1,
                           start_time=1.0)
    law = make_law(spec, None)
    w = 2 * math.pi * 0.5
    t = np.linspace(0.0, 5.0, 41)
    tau = t - 1.0
    exact = (0.1 + 0.02 * (1 - np.cos(w * tau)), 0.02 * w * np.sin(w * tau),
             0.02 * w**2 * np.cos(w * tau), -0.02 * w**3 * np.sin(w * tau))
    got = law.rows(t)
    for k, (g, e) in enumerate(zip(got, exact)):
        assert np.abs(np.asarray(g) - e).max() <= 1e-15 * 0.02 * w**k * 10, k
    p, v, a, _ = law.rows(1.0)
    assert p == pytest.approx(0.1, abs=1e-17) and abs(v) < 1e-17
    assert a == pytest.approx(0.02 * w**2, rel=1e-15)


def test_a_frequency_below_zero_says_hz():
    from sdsm.errors import CaseError

    text = _case("static").text.replace("frequency: 0.5", "frequency: -3.14")
    with pytest.raises(CaseError, match=r"^<string>:4: laws\.sway\.frequency: must be > 0 Hz "
                       r"\(frequencies are in Hz, not rad/s\), got -3\.14$"):
        sdsm.case_from_text(text)
