"""The drive torque of a sheave with a prescribed rotation (GitHub issue 3): the reaction of
the drive, written with the body motions, against hand values at rest and under constant
acceleration of a car / counterweight system."""
from pathlib import Path

import h5py
import numpy as np
import pytest

import sdsm
from sdsm.output.hdf5 import write_result
from sdsm.solve.integrate import initial_state
from sdsm.solve.result import Result

from test_systems import J, L1, L2, M1, M2, R, RHO, TRACTION_REST

G, A = 9.81, 0.5
CASES = Path(__file__).resolve().parents[1] / "cases"
DRIVEN = TRACTION_REST.replace(
    "  - {id: drive, type: spring, stiffness: 1000000.0, direction: axial, ends: [sheave.left, "
    "ground]}\n", "").replace(
    "solver:", "excitations:\n  - {type: rotation, sheave: sheave, angle: 0.0}\n"
    "initial: {type: static}\nsolver:")


def accelerating(end_time=2.0):
    """The car side pays out with s(t) = a t^2 / 2 from rest (car down, counterweight up),
    starting quasi-statically (the tensions of the acceleration at t = 0)."""
    text = DRIVEN.replace("name: traction_rest", "name: traction_acc\nlaws:\n  s: {type: "
                          f"polynomial, coefficients: [0.0, 0.0, {A / 2}]}}")
    text = text.replace(f"length: {L1},", f"length: {{offset: {L1}, terms: [{{law: s}}]}},")
    text = text.replace(f"length: {L2},", f"length: {{offset: {L2}, terms: [{{law: s, scale: "
                        "-1.0}]},")
    text = text.replace("end_time: 1.0, output_step: 0.01",
                        f"end_time: {end_time}, output_step: 0.05")
    # it accelerates from t = 0: the quasi-static start carries the inertial loads then
    text = text.replace("initial: {type: static}", "initial: {type: quasi_static}")
    # the rods' own axial modes make Radau crawl (issue 2 note); the structural integrator
    # with a fixed 2 ms step damps them and keeps the low modes second-order accurate
    return text.replace("method: Radau, rtol: 1.0e-6, atol: 1.0e-7",
                        "method: generalized_alpha, max_step: 0.002, spectral_radius: 0.8")


def test_drive_torque_at_rest_is_the_tension_difference_times_the_radius():
    """At rest: tau = R (T_right - T_left) = R g ((m_cw + rho l_2) - (m_car + rho l_1)) =
    981 N m (the counterweight side is heavier), to round-off, and constant in time."""
    text = DRIVEN.replace("end_time: 1.0, output_step: 0.01", "end_time: 0.01, output_step: 0.005")
    result = sdsm.run(sdsm.build(sdsm.case_from_text(text)))
    tau = result.bodies()["sheave"]["rotation"]["drive_torque"]
    hand = R * G * ((M2 + RHO * L2) - (M1 + RHO * L1))
    assert hand == pytest.approx(981.0, rel=1e-12)
    np.testing.assert_allclose(tau, hand, rtol=1e-9)


def test_drive_torque_under_constant_acceleration():
    """Constant acceleration a = 0.5 m/s^2: the hand value
    tau = J a / R - R (T_left - T_right), T_left = (m_car + rho l_1)(g - a),
    T_right = (m_cw + rho l_2)(g + a) (quasi-static tensions at the tangent points, lengths
    l_1 = L_1 + s, l_2 = L_2 - s), 1946 N m at the start. The computed torque follows it within
    1e-3 (measured 4.7e-4: the axial vibration of the ropes), to 2e-5 at t = 0 (measured
    1.2e-5); and it equals the sheave's own balance with the rope end forces EA u_x(0) the
    fields give, J alpha - R (T_left - T_right), to 5e-5 (measured 6.4e-6)."""
    result = sdsm.run(sdsm.build(sdsm.case_from_text(accelerating())))
    tau = result.bodies()["sheave"]["rotation"]["drive_torque"]
    t = result.time
    s = A * t**2 / 2
    t_left, t_right = (M1 + RHO * (L1 + s)) * (G - A), (M2 + RHO * (L2 - s)) * (G + A)
    hand = J * A / R - R * (t_left - t_right)
    assert hand[0] == pytest.approx(1946.0, rel=1e-12)
    assert abs(tau[0] / hand[0] - 1.0) < 2e-5
    assert np.abs(tau / hand - 1.0).max() < 1e-3
    ends = result.fields(np.array([0.0]))
    fields_left, fields_right = (ends[r]["tension"][:, 0] for r in ("hoist_car", "hoist_cw"))
    balance = J * A / R - R * (fields_left - fields_right)
    assert np.abs(balance / tau - 1.0).max() < 5e-5


def test_traction_case_starts_with_the_hand_drive_torque(tmp_path):
    """The shipped traction elevator at rest (static start): the pit sheave (60 kg) and its
    600 kg tension weight hang on the two compensating ropes, 330 kg each; the car side pulls
    (1500 + 1.6 x 8 + 330 + 1.6 x 36) g, the counterweight side (1700 + 1.6 x 32 + 330 +
    1.6 x 4) g, so the drive holds tau = 0.32 x 187.2 g = 587.7 N m. Written to the result
    file as bodies/traction/rotation/drive_torque in N*m."""
    # one output time: the ride measures of the case's results section need a trip
    doc = sdsm.load_case(CASES / "traction_elevator_axial.yaml", overrides=["results.ride=null"])
    model = sdsm.build(doc)
    z0, zd0 = initial_state(model)
    result = Result(model, np.array([0.0]), z0[None], zd0[None])
    tau = result.bodies()["traction"]["rotation"]["drive_torque"]
    hand = 0.32 * G * ((1700 + 1.6 * 32 + 330 + 1.6 * 4) - (1500 + 1.6 * 8 + 330 + 1.6 * 36))
    assert hand == pytest.approx(587.66, rel=1e-4)
    assert tau[0] == pytest.approx(hand, rel=1e-8)
    path = write_result(result, doc, tmp_path / "t.h5")
    with h5py.File(path, "r") as f:
        ds = f["bodies/traction/rotation/drive_torque"]
        assert ds.attrs["units"] == "N*m"
        assert "drive" in ds.attrs["description"]
        assert ds[0] == pytest.approx(hand, rel=1e-8)
        assert "drive_torque" not in f["bodies/pit/rotation"]  # the pit sheave is not driven


def test_traction_case_drive_torque_during_constant_acceleration():
    """The shipped traction trip accelerates at 0.8 m/s^2 between the jerk phases (about 1.67
    to 3.5 s). Compensated ropes keep the static part at 587.7 N m along the trip, and the
    acceleration adds a R (m_car + m_cw + rho (80 m of rope)) + J_t a / R + R J_pit a / R_pit^2
    = 852.0 + 125.0 + 22.8 N m: 1587.4 N m in all. The mean computed drive torque over the
    middle of that phase (2.0 .. 3.2 s) agrees within 2e-3 (measured 9.2e-4; the ropes' axial
    vibration adds +-25 N m about it, so the peak of the trip is 1.6 % above). The free pit
    sheave's nominal rotation costs the tension difference J_pit a / R_pit^2 = 71.1 N between
    its two compensating ropes (measured 71.2 N)."""
    from test_cases import ran

    _, model, result, coordinates = ran("traction_elevator_axial")
    tau = result.bodies(coordinates)["traction"]["rotation"]["drive_torque"]
    static = 0.32 * G * ((1700 + 1.6 * 32 + 330 + 1.6 * 4) - (1500 + 1.6 * 8 + 330 + 1.6 * 36))
    a = 0.8
    hand = static + a * 0.32 * (1500 + 1700 + 1.6 * 80) + 50.0 * a / 0.32 + 0.32 * 8.0 * a / 0.3**2
    assert hand == pytest.approx(1587.4, abs=0.05)
    window = (result.time >= 2.0) & (result.time <= 3.2)
    assert abs(tau[window].mean() / hand - 1.0) < 2e-3
    assert 0.0 < tau.max() / hand - 1.0 < 0.03
    ends = result.fields(np.array([0.0]), coordinates)
    pit = ends["comp_cw"]["tension"][window, 0] - ends["comp_car"]["tension"][window, 0]
    assert pit.mean() == pytest.approx(8.0 * a / 0.3**2, rel=1e-2)
