"""A beam end whose slope follows a rigid body's rotation (``slope_join``, GitHub issue 3): the
frozen system against the exact frequencies of a clamped beam clamped into a body on guide
springs; the physical-slope coordinates against the dw/dxi ones on a moving beam; energy and
convergence with a moving clamped hitch; the bad inputs."""
import dataclasses

import numpy as np
import pytest

import sdsm
import sdsm.assembly.build as build_module
import sdsm.components.beam as beam_module
from sdsm.case import case_from_text
from sdsm.errors import BuildError, CaseError
from sdsm.reference.beam_body import clamped_beam_body_frequencies

from test_beam_dynamics import HOIST, XI

L, RHO, EI, P = 10.0, 2.0, 2.0e5, 2.0e4
BODY = dict(mass=300.0, inertia=400.0, hitch=0.8, k_top=4.0e4, top=1.0, k_bottom=6.0e4,
            bottom=1.2)


def clamped_into_car(trials, *, slope=True, orientation="down"):
    """Beam clamped at x = 0, its end joined to the hitch of a car on two guide springs and
    (``slope``) clamped into it; constant tension, no gravity."""
    m, j, h = BODY["mass"], BODY["inertia"], BODY["hitch"]
    a, b = BODY["top"], BODY["bottom"]
    sj = "  - {type: slope_join, point: b.end, body: car.hitch}\n" if slope else ""
    return case_from_text(f"""
name: clamp
gravity: 0.0
components:
  - {{id: b, type: beam, length: {L}, linear_density: {RHO}, bending_stiffness: {EI}, tension: {{type: constant, value: {P}}}, trials: {trials}, orientation: {orientation}}}
  - {{id: car, type: rigid_body, mass: {m}, inertia: {j}, points: {{hitch: [0, {-h}], top: [0, {-a}], bottom: [0, {b}]}}}}
  - {{id: k1, type: spring, stiffness: {BODY["k_top"]}, direction: lateral, ends: [car.top, ground]}}
  - {{id: k2, type: spring, stiffness: {BODY["k_bottom"]}, direction: lateral, ends: [car.bottom, ground]}}
interfaces:
  - {{type: fixed, point: b.start}}
  - {{type: fixed_slope, point: b.start}}
  - {{type: join, points: [b.end, car.hitch]}}
{sj}solver: {{end_time: 1.0, output_step: 0.1}}
modes: {{count: 6}}
""")


def exact():
    return clamped_beam_body_frequencies(length=L, linear_density=RHO, bending_stiffness=EI,
                                         tension=P, **BODY)


def test_frozen_frequencies_match_the_exact_clamped_beam_on_the_body():
    """First 6 frequencies against the 4 x 4 determinant of the exact modes
    (sdsm.reference.beam_body): relative errors measured 1.6e-5 (4 trials), 2.9e-7 (8),
    1.9e-8 (12), 2.4e-9 (16) for the sixth, round-off for the first two; a pinned hitch
    (no slope_join) gives a different system (first frequency 16.09 instead of 18.19 rad/s)."""
    ref = exact()
    assert ref[0] == pytest.approx(18.1924738, rel=1e-7)
    errors = [np.abs(sdsm.modes(sdsm.build(clamped_into_car(n))).omega / ref - 1.0).max()
              for n in (4, 8, 12)]
    assert errors[2] < 1e-7
    assert errors[0] > errors[1] > errors[2]
    pinned = sdsm.modes(sdsm.build(clamped_into_car(12, slope=False))).omega
    assert pinned[0] < 0.9 * ref[0]


def test_slope_coordinate_is_minus_the_rotation_in_every_mode():
    """The slope coordinate of the clamped end is the physical slope w_x = -theta (x down) in
    every mode, and the field's slope at x = l agrees with it; orientation up flips the sign."""
    model = sdsm.build(clamped_into_car(8))
    modes = sdsm.modes(model)
    s, r = model.labels.index("b.end_slope"), model.labels.index("car.rotation")
    np.testing.assert_allclose(modes.shapes[:, s], -modes.shapes[:, r], atol=1e-12)
    beam = model.components[0][0]
    q = modes.shapes[:, model.components[0][1]]
    slope = beam.fields(np.zeros(6), q, 0.0 * q, np.array([1.0]))["slope"][:, 0]
    np.testing.assert_allclose(slope, modes.shapes[:, s], atol=1e-12)
    up = sdsm.build(clamped_into_car(8, orientation="up"))
    shapes = sdsm.modes(up).shapes
    np.testing.assert_allclose(shapes[:, s], shapes[:, r], atol=1e-12)


def _physical_everywhere(case, distributed):
    """Physical slope coordinates at both ends of every beam, whatever the interfaces say."""
    return {k: (dataclasses.replace(v, physical_slopes=(2, 3)) if v.kind == "beam" else v)
            for k, v in distributed.items()}


def _moving_differences(ref, model):
    got = sdsm.run(model)
    car, car_ref = (r.bodies()["car"]["lateral"]["displacement"] for r in (got, ref))
    f, f_ref = got.fields(XI)["rope"], ref.fields(XI)["rope"]
    out = {"car": np.abs(car - car_ref).max() / np.abs(car_ref).max()}
    for name in ("displacement", "slope", "bending_moment"):
        out[name] = np.abs(f[name] - f_ref[name]).max() / np.abs(f_ref[name]).max()
    return got, f, out


def test_physical_slope_coordinates_give_the_same_moving_beam(monkeypatch):
    """The change to physical slope coordinates (shape functions l(t) N(xi), with the l', l''
    terms it brings into G and K) is exact: on the moving hoist beam of test_beam_dynamics
    (l = 60 - 10 cos(wt), material speed dl/dt, gravity tension, damping, swaying top), with
    the slopes free, the car motion and the rope fields agree with the dw/dxi coordinates to
    the integrator tolerance (measured relative differences: car 1.6e-12, displacement 1.2e-10,
    slope 1.5e-8, bending moment 1.9e-6). Without the l' and l'' terms they do not (car 1.3e-4,
    bending moment 1.3e-3)."""
    pinned = case_from_text(HOIST.replace("  - {type: fixed_slope, point: rope.start}\n", ""))
    ref = sdsm.run(sdsm.build(pinned))
    assert np.abs(ref.bodies()["car"]["lateral"]["displacement"]).max() > 1e-3
    monkeypatch.setattr(build_module, "with_physical_slopes", _physical_everywhere)
    model = sdsm.build(pinned)
    assert model.components[0][0].physical_slopes == (2, 3)
    got, f, diff = _moving_differences(ref, model)
    assert diff["car"] < 1e-9 and diff["displacement"] < 1e-8
    assert diff["slope"] < 1e-6 and diff["bending_moment"] < 2e-5
    q, _, _ = got.coordinates()
    np.testing.assert_allclose(q[:, model.labels.index("rope.end_slope")], f["slope"][:, -1],
                               atol=1e-12)
    original = beam_module.transform_coefficients
    monkeypatch.setattr(beam_module, "transform_coefficients",
                        lambda c, sizes, l, dl, ddl: original(c, sizes, l, 0.0 * dl, 0.0 * ddl))
    _, _, dropped = _moving_differences(ref, sdsm.build(pinned))
    assert dropped["car"] > 1e-5 and dropped["bending_moment"] > 1e-4


CLAMPED_HITCH = """
name: clamped_hitch
laws:
  travel: {{type: jerk_limited, distance: 12.0, max_speed: 2.5, max_acceleration: 1.0, max_jerk: 1.5, start_time: 0.5}}
  sway: {{type: harmonic, amplitude: 0.03, frequency: 0.7, ramp_time: 1.0}}
components:
  - {{type: support, id: top}}
  - {{type: beam, id: hoist, length: {length}, linear_density: 1.6, bending_stiffness: 2.0e3, tension: {{type: gravity, end_mass: car}}, trials: {trials}}}
  - {{type: rigid_body, id: car, mass: 1500.0, inertia: 3000.0, points: {{hitch: [0.0, -1.6], top_shoe: [0.0, -1.5], bottom_shoe: [0.0, 1.5]}}}}
  - {{type: spring, id: shoe_top, stiffness: 6.0e4, direction: lateral, ends: [car.top_shoe, ground]}}
  - {{type: spring, id: shoe_bottom, stiffness: 6.0e4, direction: lateral, ends: [car.bottom_shoe, ground]}}
interfaces:
  - {{type: join, points: [top, hoist.start], directions: [lateral]}}
  - {{type: fixed_slope, point: hoist.start}}
  - {{type: join, points: [hoist.end, car.hitch], directions: [lateral]}}
  - {{type: slope_join, point: hoist.end, body: car.hitch}}
excitations:
  - {{type: motion, support: top, direction: lateral, displacement: {sway}}}
initial: {initial}
solver: {{end_time: {end}, output_step: 0.05, rtol: 1.0e-10, atol: 1.0e-12}}
"""


def test_energy_is_conserved_with_a_clamped_hitch():
    """Fixed length, no damping, no excitation: a car clamped to a tensioned beam on two guide
    springs, started from internal amplitudes, keeps its energy over 0.8 s (about one period of
    the car modes at 1.4 and 1.6 Hz, several of the rope's; measured 2e-11)."""
    doc = case_from_text(CLAMPED_HITCH.format(
        length=10.0, trials=4, sway=0.0, end=0.8,
        initial="{type: coordinates, internal: {hoist: [0.02, 0.0, 0.005]}}"))
    model = sdsm.build(doc)
    result = sdsm.run(model)
    rotation = result.bodies()["car"]["rotation"]["displacement"]
    assert np.abs(rotation).max() > 1e-5  # the clamp turns the car
    energy = np.array([model.energy(t, z, zd) for t, z, zd in
                       zip(result.time, result.z, result.zdot)])
    assert np.abs(energy / energy[0] - 1.0).max() < 1e-8


@pytest.mark.slow
def test_moving_clamped_hitch_converges_with_the_trial_count():
    """A trip with the hitch clamped into the car under a swaying top (the first 1.5 s:
    departure at 0.5 s, jerk and acceleration phases, so l' and l'' are nonzero): the car's
    lateral displacement and rotation converge with the trial count (measured differences
    from 12 trials, relative to their amplitudes, at 4 and 8 trials: lateral 8.2e-5, 4.7e-6;
    rotation 3.5e-4, 1.9e-5, the same to four digits at rtol 1e-7 and 1e-9), and the rope's
    end slope equals minus the car rotation throughout."""
    runs = {}
    for n in (4, 8, 12):
        doc = case_from_text(CLAMPED_HITCH.format(
            length="{offset: 10.0, terms: [{law: travel}]}", trials=n, sway="sway", end=1.5,
            initial="{type: static}").replace("rtol: 1.0e-10, atol: 1.0e-12",
                                              "rtol: 1.0e-7, atol: 1.0e-9"))
        runs[n] = sdsm.run(sdsm.build(doc))
    bodies = {n: r.bodies()["car"] for n, r in runs.items()}
    for direction in ("lateral", "rotation"):
        ref = bodies[12][direction]["displacement"]
        scale = np.abs(ref).max()
        assert scale > 1e-4
        d = [np.abs(bodies[n][direction]["displacement"] - ref).max() / scale for n in (4, 8)]
        assert d[1] < 0.1 * d[0], direction
        assert d[1] < 5e-5, direction
    f = runs[8].fields(np.array([1.0]))["hoist"]
    np.testing.assert_allclose(f["slope"][:, 0], -bodies[8]["rotation"]["displacement"],
                               atol=1e-12)


SJ_BASE = """
name: bad
components:
  - {id: b, type: beam, length: 10.0, linear_density: 1.0, bending_stiffness: 10.0, tension: {type: constant, value: 100.0}%s}
  - {id: s, type: string, length: 10.0, linear_density: 1.0, tension: {type: constant, value: 100.0}}
  - {id: m, type: point_mass, mass: 10.0}
  - {id: car, type: rigid_body, mass: 10.0, inertia: 1.0, points: {hitch: [0, -0.5]}}
  - {id: k, type: spring, stiffness: 1.0e3, direction: lateral, ends: [car, ground]}
interfaces:
  - {type: fixed, point: b.start}
  - {type: fixed, point: s.start}
  - {type: fixed, point: s.end}
  - {type: join, points: [b.end, car.hitch]}
  - %s
solver: {end_time: 1.0, output_step: 0.1}
"""


@pytest.mark.parametrize("extra, itf, error, message", [
    ("", "{type: slope_join, point: b.end, body: m}", CaseError,
     r"interfaces\[4\]\.body.*'m' is not a rigid body point"),
    ("", "{type: slope_join, point: b.end, body: car.seat}", CaseError,
     r"rigid body 'car' has no point 'seat' \(known points: hitch\)"),
    ("", "{type: slope_join, point: s.end, body: car.hitch}", CaseError,
     r"'s.end' is not a beam end: only beams have slopes"),
    (", discretization: assumed_modes", "{type: slope_join, point: b.end, body: car.hitch}",
     BuildError, r"interfaces\[4\]: beam end 'b.end' cannot follow the rotation of 'car' "
     r"with discretization assumed_modes"),
    (", orientation: horizontal", "{type: slope_join, point: b.end, body: car.hitch}",
     BuildError, r"beam end 'b.end' has orientation horizontal"),
])
def test_bad_slope_joins_are_one_line_errors(extra, itf, error, message):
    with pytest.raises(error, match=message) as info:
        sdsm.build(case_from_text(SJ_BASE % (extra, itf)))
    assert "\n" not in str(info.value)


FREE_TURN = """
name: pinned_car
gravity: 0.0
components:
  - {id: b, type: beam, length: 10.0, linear_density: 2.0, bending_stiffness: 2.0e5, trials: 6}
  - {id: car, type: rigid_body, mass: 300.0, inertia: 400.0, points: {hitch: [0, -0.8]}}
interfaces:
  - {type: fixed, point: b.start}
  - {type: fixed_slope, point: b.start}
  - {type: join, points: [b.end, car.hitch]}
%ssolver: {end_time: 1.0, output_step: 0.1}
"""


def test_pinned_hitch_leaving_the_rotation_free_is_named_in_the_modal_analysis():
    """An untensioned beam pinned to the car's hitch and nothing else on the car: the car can
    turn about the hitch. The modal analysis names the body, the beam end, and what to add;
    with the slope_join it suggests, the system is restrained."""
    doc = case_from_text(FREE_TURN % "")
    with pytest.raises(BuildError) as info:
        sdsm.modes(sdsm.build(doc))
    assert str(info.value) == (
        "components.car: modal analysis at t = 0 s: rigid body 'car' turns freely: beam end 'b.end' is joined "
        "to 'car.hitch' with its slope free (a pin) and nothing else restrains the rotation; "
        "clamp it with {type: slope_join, point: b.end, body: car.hitch}, or add a guide shoe "
        "(spring) at another offset of 'car'")
    fixed = case_from_text(FREE_TURN % "  - {type: slope_join, point: b.end, body: car.hitch}\n")
    assert sdsm.modes(sdsm.build(fixed)).omega[0] > 1.0


def test_other_unrestrained_motions_keep_the_generic_message():
    """A free-free beam joined to nothing: the generic unrestrained-motion error."""
    doc = case_from_text("""
name: free
components:
  - {id: b, type: beam, length: 10.0, linear_density: 2.0, bending_stiffness: 2.0e5}
solver: {end_time: 1.0, output_step: 0.1}
""")
    with pytest.raises(BuildError, match="unrestrained rigid-body motion"):
        sdsm.modes(sdsm.build(doc))


def test_cli_modes_names_the_pinned_hitch_in_one_line(tmp_path):
    from test_cli import assert_one_line_error, assert_only, invoke

    case = tmp_path / "pinned.yaml"
    case.write_text(FREE_TURN % "", encoding="utf-8")
    res = invoke("modes", case, "-o", tmp_path / "modes.h5")
    line = assert_one_line_error(res, 2, "rigid body 'car' turns freely",
                                 "{type: slope_join, point: b.end, body: car.hitch}")
    assert line.startswith(f"error: {case}:{_line_of(FREE_TURN % '', '  - {id: car,')}: "
                           "components.car: modal analysis at t = 0 s: ")
    assert_only(tmp_path, "pinned.yaml")


def _line_of(text, start):
    return next(i for i, line in enumerate(text.splitlines(), 1) if line.startswith(start))
