"""A sheave driven by a torque (issue 3): the torque is the machine's whole torque on
the sheave, nominal rotation included, and it is written as the sheave's drive torque. Against
closed forms: the constant acceleration of car and counterweight under a torque imbalance, and a
trip held by the torque a prescribed rotation needs."""
import h5py
import numpy as np
import pytest

import sdsm

from test_drive_torque import A, accelerating
from test_systems import EA, J, L1, L2, M1, M2, R, RHO, TRACTION_REST

G = 9.81
STIFF = 4.0e9          # rope EA [N]: the rest start's stretch transient 100 times smaller
INERTIA = J / R**2 + M1 + M2 + RHO * (L1 + L2)      # 4825 kg along the rope path


def torque_driven(text, torque):
    """``text`` with its drive replaced by ``torque`` (from rest: no static equilibrium for a
    free sheave), stiff ropes."""
    text = text.replace("  - {id: drive, type: spring, stiffness: 1000000.0, direction: axial, "
                        "ends: [sheave.left, ground]}\n", "")
    if "excitations:" in text:
        text = text.replace("{type: rotation, sheave: sheave, angle: 0.0}",
                            f"{{type: torque, sheave: sheave, torque: {torque}}}")
        for start in ("static", "quasi_static"):
            text = text.replace(f"initial: {{type: {start}}}", "initial: {type: rest}")
    else:
        text = text.replace("solver:", "excitations:\n  - {type: torque, sheave: sheave, torque: "
                            f"{torque}}}\ninitial: {{type: rest}}\nsolver:")
    return text.replace(f"axial_stiffness: {EA}", f"axial_stiffness: {STIFF}")


def test_constant_torque_accelerates_car_and_counterweight_in_closed_form(tmp_path):
    """Ropes of constant length, a constant torque tau = 2000 N m: the car side (left) moves
    down with a = (tau / R + g (m_car + rho l_1 - m_cw - rho l_2)) / (J / R^2 + m_car + m_cw +
    rho (l_1 + l_2)) = 0.5280 m/s^2, R phi = car = a t^2 / 2 (1.056 m at 2 s; a small motion
    about the nominal rest in this linear model). From rest the ropes' static stretch m g l / EA
    (2e-4 m car side, 3.2e-4 m counterweight side) settles on the way: R phi follows within
    3e-4 m (measured 1.7e-4 m), car and counterweight within 1e-3 m (measured 5.6e-4 m), and
    the acceleration a least-squares parabola fits to R phi within 1e-4 (measured 3.8e-5).
    The drive torque written is the torque given."""
    text = torque_driven(TRACTION_REST, 2000.0).replace(
        "end_time: 1.0, output_step: 0.01, method: Radau, rtol: 1.0e-6, atol: 1.0e-7",
        "end_time: 2.0, output_step: 0.01, method: generalized_alpha, max_step: 0.001, "
        "spectral_radius: 0.8")
    doc = sdsm.case_from_text(text)
    result = sdsm.run(sdsm.build(doc))
    a = (2000.0 / R + G * (M1 + RHO * L1 - M2 - RHO * L2)) / INERTIA
    assert a == pytest.approx(0.52798, abs=1e-5)
    t, bodies = result.time, result.bodies()
    exact = a * t**2 / 2
    phi = bodies["sheave"]["rotation"]["displacement"]
    assert np.abs(R * phi - exact).max() < 3e-4
    assert 2 * np.polyfit(t, R * phi, 2)[0] == pytest.approx(a, rel=1e-4)
    assert np.abs(bodies["car"]["axial"]["displacement"] - exact).max() < 1e-3
    assert np.abs(bodies["cw"]["axial"]["displacement"] + exact).max() < 1e-3
    path = sdsm.write(result, doc, tmp_path / "torque.h5")
    with h5py.File(path) as f:
        ds = f["bodies/sheave/rotation/drive_torque"]
        assert ds.attrs["units"] == "N*m" and "torque given" in ds.attrs["description"]
        np.testing.assert_array_equal(ds[:], np.full(t.size, 2000.0))


def test_the_drive_torque_of_a_prescribed_rotation_holds_the_trip():
    """The trip of test_drive_torque (car side pays out a t^2 / 2, a = 0.5 m/s^2) driven by the
    torque its prescribed rotation needs, in closed form tau(t) = J a / R - R (T_left - T_right)
    with the quasi-static tensions (1946 N m at t = 0, falling as rope moves to the car side):
    phi stays at zero up to the rest start's transient (|R phi| < 5e-4 m, measured 1.7e-4 m).
    Without the sheave's own nominal inertia J a / R (75 N m) the sheave lags by exactly
    R phi = -(J a / R^2) / (J / R^2 + masses) t^2 / 2, -0.0777 m at 2 s (within 5e-4 m)."""
    c0 = J * A / R - R * ((M1 + RHO * L1) * (G - A) - (M2 + RHO * L2) * (G + A))
    c2 = -R * RHO * A * G            # T_left gains, T_right loses rho a t^2 / 2 of rope
    assert c0 == pytest.approx(1946.0, rel=1e-12)
    for shift in (0.0, -J * A / R):
        text = torque_driven(accelerating(2.0), "tq").replace(
            "laws:\n", f"laws:\n  tq: {{type: polynomial, coefficients: [{c0 + shift}, 0.0, "
            f"{c2}]}}\n")
        result = sdsm.run(sdsm.build(sdsm.case_from_text(text)))
        t, rotation = result.time, result.bodies()["sheave"]["rotation"]
        np.testing.assert_allclose(rotation["drive_torque"], c0 + shift + c2 * t**2, rtol=1e-12)
        lag = (shift / R) / INERTIA * t**2 / 2
        assert np.abs(R * rotation["displacement"] - lag).max() < 5e-4
    assert lag[-1] == pytest.approx(-0.0777, abs=1e-4)
