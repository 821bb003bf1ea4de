"""Control coupling: actuators in the case and the step-by-step API (``sdsm.Simulation``).

The physics check is a velocity-feedback damper on a single-mode system: a rigid car on two
symmetric guide shoes (springs and dampers to ground, no rope), free lateral decay from a 10 mm
offset. Its rotation is not excited (the shoes and actuators are symmetric), so the lateral
motion is exactly one mode, ``m u'' + (c0 + c) u' + k u = 0`` in the limit of continuous
feedback, decay rate ``sigma = (c0 + c) / (2 m) = zeta omega`` with
``zeta = (c0 + c) / (2 sqrt(k m))``.

With the input held over each step (zero-order hold) the loop is the exact discrete-time map
``x_{k+1} = (Phi - Gamma c e_v^T) x_k`` (``Phi = exp(A dt)``, ``Gamma`` the held-input map).
Its decay rate differs from the continuous one by the hold's effective half-step delay: to
leading order ``sigma (1 + c dt / (2 m))``, so the first-order bound ``c dt / (2 m)`` is the
tolerance against the closed form, and the error halves with dt.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import h5py
import numpy as np
import pytest
import scipy.linalg

import sdsm
from sdsm.errors import BuildError, CaseError, InputError, PhysicsError
from sdsm.post.channels import ChannelError

CASES = Path(__file__).resolve().parents[1] / "cases"
M, J, K_SHOE, C0_SHOE, E = 1500.0, 3000.0, 6.0e4, 300.0, 1.5
C_ACTIVE = 1000.0  # feedback gain per shoe [N s/m]; total 2000 N s/m


def car_text(c0=C0_SHOE, extra="", method="DOP853"):
    """The single-mode car: rigid body on symmetric top/bottom shoes, one actuator per shoe."""
    dampers = "" if c0 == 0 else f"""
  - {{type: damper, id: d_top, damping: {c0}, direction: lateral, ends: [car.top_shoe, ground]}}
  - {{type: damper, id: d_bottom, damping: {c0}, direction: lateral, ends: [car.bottom_shoe, ground]}}"""
    step = ", max_step: 0.001" if method == "generalized_alpha" else ""
    return f"""
name: car_shoes
components:
  - {{type: rigid_body, id: car, mass: {M}, inertia: {J}, points: {{top_shoe: [0.0, -{E}], bottom_shoe: [0.0, {E}]}}}}
  - {{type: spring, id: shoe_top, stiffness: {K_SHOE}, direction: lateral, ends: [car.top_shoe, ground]}}
  - {{type: spring, id: shoe_bottom, stiffness: {K_SHOE}, direction: lateral, ends: [car.bottom_shoe, ground]}}{dampers}
actuators:
  - {{id: top, point: car.top_shoe, direction: lateral}}
  - {{id: bottom, point: car.bottom_shoe, direction: lateral}}
{extra}
solver: {{end_time: 4.0, output_step: 0.01, method: {method}, rtol: 1.0e-10, atol: 1.0e-12{step}}}
"""


def car_case(**kwargs):
    return sdsm.case_from_text(car_text(**kwargs))


def skyhook(gain):
    def controller(sim):
        return {"top": -gain * sim["car.top_shoe.velocity.lateral"],
                "bottom": -gain * sim["car.bottom_shoe.velocity.lateral"]}
    return controller


def free_decay(model, gain, dt):
    """Stepped free decay from u = 10 mm; returns the result."""
    assert np.array_equal(model.reduction.T, np.eye(2))  # z = (u, theta): no constraints
    sim = sdsm.Simulation(model, state=(np.array([0.01, 0.0]), np.zeros(2)))
    sim.run(skyhook(gain), dt)
    return sim.result()


def identified_pole(result, dt):
    """``s = ln(lambda) / dt`` of the one-step map of (u, u') fitted to the trajectory (exact
    for a linear time-invariant sampled loop)."""
    S = np.column_stack([result.z[:, 0], result.zdot[:, 0]])
    A = np.linalg.lstsq(S[:-1], S[1:], rcond=None)[0].T
    lam = np.linalg.eigvals(A)
    return np.log(lam[np.argmax(lam.imag)]) / dt


def zoh_pole(c0_total, gain_total, dt):
    """The exact pole of the sampled loop with the input held over each step."""
    k = 2.0 * K_SHOE
    A = np.array([[0.0, 1.0], [-k / M, -c0_total / M]])
    B = np.array([[0.0], [1.0 / M]])
    aug = scipy.linalg.expm(np.block([[A, B], [np.zeros((1, 3))]]) * dt)
    Phi, Gamma = aug[:2, :2], aug[:2, 2:]
    lam = np.linalg.eigvals(Phi - Gamma @ np.array([[0.0, gain_total]]))
    return np.log(lam[np.argmax(lam.imag)]) / dt


@pytest.fixture(scope="module")
def model():
    return sdsm.build(car_case())


def test_velocity_feedback_gives_the_closed_form_damping(model):
    c0, c = 2.0 * C0_SHOE, 2.0 * C_ACTIVE
    k = 2.0 * K_SHOE
    sigma_passive, sigma = c0 / (2.0 * M), (c0 + c) / (2.0 * M)
    zeta = (c0 + c) / (2.0 * np.sqrt(k * M))
    # passive (zero input): the plain damped oscillator, no hold involved
    s0 = identified_pole(free_decay(model, 0.0, 0.01), 0.01)
    assert -s0.real == pytest.approx(sigma_passive, rel=1e-7)
    errors, sigmas = [], []
    for dt in (0.02, 0.01, 0.005):
        result = free_decay(model, C_ACTIVE, dt)
        assert np.abs(result.z[:, 1]).max() < 1e-12  # the rotation stays at rest: one mode
        s = identified_pole(result, dt)
        # the integration is exact: the pole is that of the sampled (held-input) loop
        assert s.real == pytest.approx(zoh_pole(c0, c, dt).real, rel=1e-6)
        # against the closed form, within the hold's first-order effect c dt / (2 m)
        error = -s.real / sigma - 1.0
        assert abs(error) <= c * dt / (2.0 * M), (dt, error)
        assert abs(-s.real / abs(s) / zeta - 1.0) <= c * dt / (2.0 * M)
        # the reduction of the vibration: the decay rate the feedback adds, c / (2 m)
        added = -s.real - sigma_passive
        assert added == pytest.approx(c / (2.0 * M), rel=1.5 * c * dt / (2.0 * M) * sigma
                                      / (c / (2.0 * M)))
        errors.append(abs(error))
        sigmas.append(-s.real)
    # the error falls with dt at first order, and the extrapolation to dt -> 0 is the closed form
    for coarse, fine in zip(errors, errors[1:]):
        assert 0.45 < fine / coarse < 0.65
    assert 2.0 * sigmas[2] - sigmas[1] == pytest.approx(sigma, rel=1e-3)


def test_amplitude_after_a_time_is_reduced_by_the_closed_form_factor(model):
    """The car's vibration amplitude at t = 3 s, controlled over passive, against
    exp(-c t / (2 m)). The amplitude is the envelope ``A = sqrt(u^2 + ((u' + sigma u) /
    omega_d)^2)``, which is exactly ``A0 exp(-sigma t)`` for the damped oscillator of decay rate
    ``sigma`` (its own closed form for each run). Tolerance: the hold's error on the decay rate,
    ``sigma (c dt / 2 m)``, over the time t."""
    dt, t, k = 0.005, 3.0, 2.0 * K_SHOE

    def amplitude(gain):
        r = free_decay(model, gain, dt)
        sigma = (2.0 * C0_SHOE + 2.0 * gain) / (2.0 * M)
        omega_d = np.sqrt(k / M - sigma ** 2)
        i = int(np.argmin(np.abs(r.time - t)))
        assert r.time[i] == pytest.approx(t)
        u, v = r.z[[0, i], 0], r.zdot[[0, i], 0]
        a = np.sqrt(u ** 2 + ((v + sigma * u) / omega_d) ** 2)
        return a[1] / a[0]

    c = 2.0 * C_ACTIVE
    passive = amplitude(0.0)
    assert passive == pytest.approx(np.exp(-2.0 * C0_SHOE / (2.0 * M) * t), rel=1e-7)
    ratio = amplitude(C_ACTIVE) / passive
    sigma = (2.0 * C0_SHOE + c) / (2.0 * M)
    tol = sigma * t * c * dt / (2.0 * M)
    assert ratio == pytest.approx(np.exp(-c / (2.0 * M) * t), rel=tol)
    assert ratio < 0.15  # a real reduction: about 7x in 3 s


def test_moment_actuator_on_the_rotation_gives_the_exact_step_response():
    """A constant moment M0 on the undamped car's rotation: theta = M0/k_r (1 - cos w_r t)."""
    case = car_case(c0=0, extra="  - {id: turn, point: car.top_shoe, direction: rotation}")
    model = sdsm.build(case)
    B = model.meta.control.B
    np.testing.assert_allclose(B, [[1.0, 1.0, 0.0], [E, -E, 1.0]])  # u_lat - e_ax theta
    sim = sdsm.Simulation(model, state=(np.zeros(2), np.zeros(2)))
    m0 = 250.0
    sim.run(lambda s: {"turn": m0}, 0.05, until=2.0)
    r = sim.result()
    k_r = 2.0 * K_SHOE * E ** 2
    exact = m0 / k_r * (1.0 - np.cos(np.sqrt(k_r / J) * r.time))
    np.testing.assert_allclose(r.z[:, 1], exact, rtol=0, atol=1e-8 * np.abs(exact).max())
    assert np.abs(r.z[:, 0]).max() < 1e-14
    assert sim["car.displacement.rotation"] == pytest.approx(exact[-1], rel=1e-7)


def test_generalized_alpha_steps_the_same_loop(model):
    case = car_case(method="generalized_alpha")
    result = free_decay(sdsm.build(case), C_ACTIVE, 0.01)
    s = identified_pole(result, 0.01)
    assert s.real == pytest.approx(zoh_pole(2 * C0_SHOE, 2 * C_ACTIVE, 0.01).real, rel=1e-4)


# --------------------------------------------------------------------------- the example case
@pytest.fixture(scope="module")
def example():
    doc = sdsm.load_case(CASES / "active_damper_lateral.yaml",
                         overrides=["solver.end_time=1.5", "solver.rtol=1.0e-10",
                                    "solver.atol=1.0e-12", "components.hoist.trials=4"])
    model = sdsm.build(doc)
    return doc, model, sdsm.run(model)


def test_zero_input_stepped_run_equals_run(example):
    doc, model, reference = example
    sim = sdsm.Simulation(model)
    sim.run(lambda s: {}, doc.case.solver.output_step)
    stepped = sim.result()
    np.testing.assert_allclose(stepped.time, reference.time, rtol=0, atol=1e-12)
    for a, b in ((stepped.z, reference.z), (stepped.zdot, reference.zdot)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-7 * np.abs(b).max())
    car_s = stepped.bodies()["car"]["lateral"]["acceleration"]
    car_r = reference.bodies()["car"]["lateral"]["acceleration"]
    np.testing.assert_allclose(car_s, car_r, rtol=0, atol=1e-6 * np.abs(car_r).max())


def test_example_actuator_force_is_a_damper_to_ground_as_dt_shrinks(example):
    """Feedback F = -c v_shoe at both shoes of the roped car against the same c as passive
    dampers to ground: the difference is the hold's, first order in dt."""
    doc, model, _ = example
    c = 3.0e3
    text = (CASES / "active_damper_lateral.yaml").read_text(encoding="utf-8").replace(
        "\ninterfaces:\n", f"""
  - {{type: damper, id: sky_top, damping: {c}, direction: lateral, ends: [car.top_shoe, ground]}}
  - {{type: damper, id: sky_bottom, damping: {c}, direction: lateral, ends: [car.bottom_shoe, ground]}}
interfaces:
""", 1)
    loose = list(doc.overrides) + ["solver.rtol=1.0e-8", "solver.atol=1.0e-10"]
    damped = sdsm.case_from_text(text, overrides=loose)
    passive = sdsm.run(sdsm.build(damped))
    target = passive.bodies()["car"]["lateral"]["displacement"]
    errors = []
    for dt in (0.02, 0.01):
        sim = sdsm.Simulation(model, damped.case.solver)
        sim.run(lambda s: {"top_damper": -c * s["car.top_shoe.velocity.lateral"],
                           "bottom_damper": -c * s["car.bottom_shoe.velocity.lateral"]}, dt)
        r = sim.result()
        k = np.searchsorted(r.time, passive.time[::5] - 1e-9)
        errors.append(np.abs(r.bodies()["car"]["lateral"]["displacement"][k]
                             - target[::5]).max() / np.abs(target).max())
    assert errors[0] < 0.02
    assert 0.4 < errors[1] / errors[0] < 0.6


def test_stepped_result_writes_inputs_with_units(example, tmp_path):
    doc, model, _ = example
    sim = sdsm.Simulation(model)
    forces = []

    def controller(s):
        f = -2.0e3 * s["car.top_shoe.velocity.lateral"]
        forces.append(f)
        return {"top_damper": f}

    sim.run(controller, 0.05, until=1.0)
    assert sim.t == pytest.approx(1.0) and sim.inputs["bottom_damper"] == 0.0
    path = sdsm.write(sim.result(), doc, tmp_path / "stepped.h5")
    with h5py.File(path, "r") as f:
        top = f["inputs/top_damper"]
        assert top.attrs["units"] == "N" and "zero-order hold" in top.attrs["description"]
        assert top.attrs["point"] == "car.top_shoe" and top.attrs["reaction"] == "rail_top"
        assert top.dims[0][0] == f["time"] and top.shape == f["time"].shape == (21,)
        np.testing.assert_allclose(top[:-1], forces)
        assert top[-1] == forces[-1]
        np.testing.assert_array_equal(f["inputs/bottom_damper"][:], 0.0)
        assert f.attrs["solver_control_steps"] == 20


def test_written_acceleration_includes_the_input(model, tmp_path):
    """In the file, m u'' = -k u - c0 u' + F at every sample (F applied from that time on)."""
    doc = car_case()
    r = free_decay(model, C_ACTIVE, 0.01)
    path = sdsm.write(r, doc, tmp_path / "car.h5")
    with h5py.File(path, "r") as f:
        lat = f["bodies/car/lateral"]
        force = f["inputs/top"][:] + f["inputs/bottom"][:]
        balance = M * lat["acceleration"][:] + 2 * K_SHOE * lat["displacement"][:] \
            + 2 * C0_SHOE * lat["velocity"][:] - force
    assert np.abs(balance).max() < 1e-9 * 2 * K_SHOE * 0.01


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("old, new, expected", [
    ("point: car.top_shoe, direction: lateral}", "point: car.middle, direction: lateral}",
     "actuators.top.point: unknown point 'car.middle': rigid body 'car' has no point 'middle' "
     "(known points: bottom_shoe, top_shoe)"),
    ("point: car.top_shoe, direction: lateral}", "point: cab.top, direction: lateral}",
     "actuators.top.point: unknown point 'cab.top': no component 'cab'"),
    ("{id: bottom,", "{id: top,", "actuators.top.id: duplicate actuator id 'top'"),
    ("point: car.top_shoe, direction: lateral}", "point: shoe_top, direction: rotation}",
     "actuators.top.point: 'shoe_top' is a spring, not a point"),
])
def test_bad_actuator_is_a_one_line_error(old, new, expected):
    text = car_text()
    assert text.count(old) == 1
    with pytest.raises(CaseError) as info:
        sdsm.case_from_text(text.replace(old, new))
    message = str(info.value)
    assert "\n" not in message and expected in message and message.startswith("<string>:1")


def test_actuator_point_must_fit_its_direction(tmp_path):
    base = (CASES / "active_damper_lateral.yaml").read_text(encoding="utf-8")
    for old, new, expected in [
        ("point: car.top_shoe, direction: lateral, reaction: rail_top",
         "point: rail_top, direction: lateral", "'rail_top' is a support"),
        ("point: car.top_shoe, direction: lateral, reaction: rail_top",
         "point: hoist.end, direction: axial", "which moves lateral only"),
        ("point: car.top_shoe, direction: lateral, reaction: rail_top",
         "point: hoist.end, direction: rotation", "'hoist.end' is a beam: a `rotation` "
         "actuator \\(a moment\\) acts on a rigid body or a sheave"),
        ("reaction: rail_top", "reaction: rail_middle", "actuators.top_damper.reaction: unknown "
         "point 'rail_middle'"),
    ]:
        path = tmp_path / "case.yaml"
        path.write_text(base.replace(old, new, 1), encoding="utf-8")
        with pytest.raises(CaseError, match=expected) as info:
            sdsm.load_case(path)
        assert str(info.value).startswith(f"{path}:") and "actuators.top_damper" in str(
            info.value)


def test_bad_step_calls_are_clear_errors(model):
    sim = sdsm.Simulation(model)
    with pytest.raises(InputError, match=r"'damper' is not an actuator of case 'car_shoes' "
                                         r"\(actuators: top, bottom\)"):
        sim.step(0.01, {"damper": 1.0})
    with pytest.raises(InputError, match="inputs.top: expected a finite number"):
        sim.step(0.01, {"top": float("nan")})
    with pytest.raises(InputError, match="dt: must be a finite step > 0 s"):
        sim.step(0.0)
    with pytest.raises(InputError, match=r"passes the end of the run \(solver.end_time = 4 s\)"):
        sim.step(5.0)
    with pytest.raises(ChannelError, match="valid channels: car.acceleration.lateral"):
        sim["car.speed.lateral"]
    assert sim.t == 0.0 and len(sim.result().time) == 1  # nothing was stepped
    assert isinstance(InputError("x"), ValueError) and InputError.exit_code == 2


def test_cli_run_of_the_example_has_zero_actuator_forces(example):
    """Without a controller the actuators are absent from the equations: the run equals the
    same case without them."""
    doc, model, reference = example
    text = (CASES / "active_damper_lateral.yaml").read_text(encoding="utf-8")
    start, stop = text.index("\nactuators:\n"), text.index("\nexcitations:\n")
    bare = sdsm.build(sdsm.case_from_text(text[:start] + text[stop:], overrides=doc.overrides))
    assert not bare.meta.control.ids and len(model.meta.control.ids) == 2
    np.testing.assert_array_equal(reference.z, sdsm.run(bare).z)


# --------------------------------------------------------------------------- the README
def test_readme_controller_loop_runs_and_its_file_matches_the_layout(monkeypatch, tmp_path):
    import re

    readme = (CASES.parent / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("## A controller in the loop"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    case = '"cases/active_damper_lateral.yaml"'
    assert case in code
    code = code.replace(case, repr(str(CASES / "active_damper_lateral.yaml")))
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)
    path = namespace["path"]
    assert path == tmp_path / "outputs" / "active_damper_lateral.h5"
    layout = section[section.index("## Output file layout"):] if "## Output file layout" in \
        section else readme[readme.index("## Output file layout"):]
    documented = {line.split()[0]: line.split()[2] for line in layout.splitlines()
                  if line.startswith("/inputs/")}
    with h5py.File(path, "r") as f:
        assert f.attrs["solver_control_steps"] == 100
        assert f["inputs/time"] == f["time"]              # the group's netCDF time coordinate
        for name, ds in f["inputs"].items():
            if name == "time":
                continue
            assert ds.attrs["units"] == documented["/inputs/<id>"] and ds.shape == (101,)
            assert ds.dims[0][0] == f["time"]
        assert np.abs(f["inputs/top_damper"][:]).max() > 0.0


# --------------------------------------------------------------------------- other points
def test_sheave_and_rod_end_actuators_map_like_point_loads():
    """A torque on a sheave is 1 on its rotation; an axial force at a tangent point is
    ``u_axle +- R phi`` (left +R); an axial force at a rod end follows the rod's sign."""
    text = (CASES / "traction_elevator_axial.yaml").read_text(encoding="utf-8").replace(
        "\nexcitations:\n", """
actuators:
  - {id: motor, point: pit, direction: rotation}
  - {id: belt, point: pit.left, direction: axial}
  - {id: pull, point: comp_car.end, direction: axial}
excitations:
""", 1)
    model = sdsm.build(sdsm.case_from_text(text))
    labels, T = model.labels, model.reduction.T
    rot, axle = labels.index("pit.rotation"), labels.index("pit.axial")
    B = model.meta.control.B
    np.testing.assert_allclose(B[:, 0], T[rot], atol=1e-14)
    np.testing.assert_allclose(B[:, 1], 0.3 * T[rot] + T[axle], atol=1e-14)
    end, car = labels.index("comp_car.end"), labels.index("car.axial")
    # comp_car runs up from the pit: its end coordinate is measured up (sign -1 downward); the
    # end is joined to the car, so a downward force there is a downward force on the car
    np.testing.assert_allclose(B[:, 2], -T[end], atol=1e-14)
    np.testing.assert_allclose(B[:, 2], T[car], atol=1e-12)
    # with the car as its reaction the force cancels: a clear error, not a silent no-op
    with pytest.raises(BuildError, match="actuators.pull: it acts on no free coordinate"):
        sdsm.build(sdsm.case_from_text(text.replace(
            "point: comp_car.end, direction: axial}",
            "point: comp_car.end, direction: axial, reaction: car}")))


def test_physics_errors_are_those_of_run():
    text = """
name: e
laws:
  travel: {type: jerk_limited, distance: 50, max_speed: 10, max_acceleration: 12, max_jerk: 20}
components:
  - {id: rope, type: string, length: {offset: 5, terms: [{law: travel}]}, linear_density: 1, tension: {type: gravity, end_mass: car}}
  - {id: car, type: point_mass, mass: 1000}
  - {id: shoe, type: spring, stiffness: 1.0e4, direction: lateral, ends: [car, ground]}
interfaces:
  - {type: fixed, point: rope.start}
  - {type: join, points: [rope.end, car]}
actuators:
  - {id: push, point: car, direction: lateral}
solver: {end_time: 20, output_step: 0.1}
"""
    slack = sdsm.build(sdsm.case_from_text(text))
    with pytest.raises(PhysicsError) as stepped:
        sdsm.Simulation(slack)
    with pytest.raises(PhysicsError) as ran:
        sdsm.run(slack)
    assert str(stepped.value) == str(ran.value) and stepped.value.component == "rope"
    gentle = sdsm.build(sdsm.case_from_text(text.replace("max_speed: 10, max_acceleration: 12",
                                                         "max_speed: 4, max_acceleration: 1")))
    sim = sdsm.Simulation(gentle)
    sim.step(0.1, {"push": 10.0})
    state = sim.z
    with pytest.raises(PhysicsError, match=r"at t = 0\.1\d* s") as failed, \
            np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        sim.step(0.1, {"push": 1.0e308})  # the state overflows: the integrator fails
    assert failed.value.time >= 0.1
    assert sim.t == pytest.approx(0.1) and np.array_equal(sim.z, state)
    sim.step(0.1, {"push": 10.0})  # and the run goes on from where it was
    assert sim.t == pytest.approx(0.2) and len(sim.result().time) == 3
