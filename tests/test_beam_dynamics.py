"""The beam in time: a length-variant beam with vanishing EI against the exact moving string
(README, The method §7.4), energy conservation (§7.5), a hoisting run with a car, and the HDF5 fields."""
import math

import numpy as np
import pytest

import sdsm
from sdsm.reference import moving_string_displacement

from helpers import MOVING, moving_string, moving_travel

XI = np.linspace(0.0, 1.0, 41)


def _moving_beam_error(trials: int, ei: float) -> float:
    """The moving string of helpers.moving_string as a beam of bending stiffness ``ei``
    (pinned ends), started from the first internal function phi_1 = sin(pi xi) -
    sin(3 pi xi)/3: largest |w - w_string| over the grid at t = 0.25 .. 1 s relative to the
    amplitude."""
    text = moving_string(trials).text.replace(
        "type: string", f"type: beam\n    bending_stiffness: {ei}")
    result = sdsm.run(sdsm.build(sdsm.case_from_text(text)))
    fields = result.fields(XI)["s"]
    c = math.sqrt(MOVING["P"] / MOVING["rho"])
    l0, amp = MOVING["l0"], MOVING["amp"]

    def shape(s):
        return amp * (np.sin(np.pi * s / l0) - np.sin(3 * np.pi * s / l0) / 3.0)

    worst = 0.0
    for k, t in enumerate(result.time):
        exact = moving_string_displacement(XI * fields["length"][k], t, initial_length=l0,
                                           wave_speed=c, travel=moving_travel,
                                           initial_shape=shape)
        worst = max(worst, np.abs(fields["displacement"][k] - exact).max())
    return worst / amp


def test_moving_beam_with_vanishing_bending_stiffness_follows_the_string():
    """Length-variant beam (l(t) = l0 + S(t), material speed dS/dt, 10 wave transits) with
    EI -> 0: the Eulerian terms of the beam basis (slope coordinates dw/dxi, scaled end
    derivatives) reproduce the exact moving string to 2e-5 of the amplitude (measured
    1.1e-5 at 12 trials); a stiffer beam departs from it."""
    assert _moving_beam_error(12, 1.0e-3) < 2e-5
    assert _moving_beam_error(12, 1.0e3) > 1e-3


def test_energy_conserved_for_clamped_beam():
    """Constant length, stationary material, no damping: the energy of a clamped tensioned
    beam is conserved to the integrator tolerance over many periods."""
    doc = sdsm.case_from_text("""
name: clamped
components:
  - {id: b, type: beam, length: 10.0, linear_density: 2.0, bending_stiffness: 2.0e3, tension: {type: constant, value: 2.0e4}, trials: 6}
interfaces:
  - {type: fixed, point: b.start}
  - {type: fixed_slope, point: b.start}
  - {type: fixed, point: b.end}
  - {type: fixed_slope, point: b.end}
initial: {type: coordinates, internal: {b: [0.05, 0.0, 0.01]}}
solver: {end_time: 2.0, output_step: 0.25, rtol: 1.0e-10, atol: 1.0e-12}
""")
    model = sdsm.build(doc)
    result = sdsm.run(model)
    energy = np.array([model.energy(t, z, zd) for t, z, zd in
                       zip(result.time, result.z, result.zdot)])
    assert energy[0] > 0
    assert np.abs(energy / energy[0] - 1.0).max() < 1e-7


HOIST = """
name: hoist_beam
laws:
  trip: {type: harmonic, amplitude: -10.0, frequency: 0.05, phase: 1.5707963267948966}
  h1: {type: harmonic, amplitude: -0.04, frequency: 0.3, phase: 1.5707963267948966}
  h2: {type: harmonic, amplitude: 0.01, frequency: 0.6, phase: 1.5707963267948966}
components:
  - {id: rope, type: beam, length: {offset: 60.0, terms: [{law: trip}]}, linear_density: 1.2, bending_stiffness: 50.0, tension: {type: gravity, end_mass: car}, damping: 0.2, trials: 8}
  - {id: car, type: point_mass, mass: 1500.0}
  - {id: shoe, type: spring, stiffness: 2.0e4, direction: lateral, ends: [car, ground]}
  - {id: top, type: support}
interfaces:
  - {type: join, points: [rope.start, top]}
  - {type: fixed_slope, point: rope.start}
  - {type: join, points: [rope.end, car]}
excitations:
  - {type: motion, support: top, direction: lateral, displacement: {offset: 0.03, terms: [{law: h1}, {law: h2}]}}
solver: {end_time: 4.0, output_step: 0.5}
"""


@pytest.fixture(scope="module")
def hoist_run(tmp_path_factory):
    doc = sdsm.case_from_text(HOIST)
    result = sdsm.run(sdsm.build(doc))
    path = sdsm.write(result, doc, tmp_path_factory.mktemp("beam") / "hoist.h5")
    return doc, result, path


def test_hoisting_beam_with_car_and_swaying_clamp(hoist_run):
    """A hoist rope with a small bending stiffness clamped into a swaying top support, its far
    end pinned to the guided car, length changing during the run; the sway
    0.02 (1 - cos(wt))^2 starts from rest with zero acceleration, so the initial (static)
    state does not depend on the discretization: the coordinates follow the
    interfaces (end displacement = top motion and car, top slope zero) and the internal forces
    are finite. Against the same rope modelled as a string (length-variant, gravity tension,
    damping, support motion): pinned at the top the car motion agrees to 1e-5 (measured 3e-6;
    1e-8 with EI = 1e-3, so every Eulerian term of the beam basis matches the string's);
    clamped it differs by 0.5%, more than the physical effect of the 6 cm bending boundary
    layer (sqrt(EI/P)) because 8 trials cannot resolve that layer (documented limitation)."""
    doc, result, _ = hoist_run
    q, _, _ = result.coordinates()
    labels = result.model.labels
    w = 2 * np.pi * 0.3
    sway = 0.02 * (1.0 - np.cos(w * result.time)) ** 2
    assert np.allclose(q[:, labels.index("rope.start")], sway, atol=1e-12)
    assert np.allclose(q[:, labels.index("rope.start_slope")], 0.0, atol=1e-12)
    assert np.allclose(q[:, labels.index("rope.end")], q[:, labels.index("car.lateral")],
                       atol=1e-12)
    f = result.fields(XI)["rope"]
    assert np.allclose(f["length"], 60.0 - 10.0 * np.cos(2 * np.pi * 0.05 * result.time))
    assert np.all(np.isfinite(f["bending_moment"])) and np.all(np.isfinite(f["shear_force"]))
    assert np.abs(f["bending_moment"]).max() > 0
    text = doc.text.replace("type: beam", "type: string").replace(
        "bending_stiffness: 50.0, ", "").replace("  - {type: fixed_slope, point: rope.start}\n", "")
    string = sdsm.run(sdsm.build(sdsm.case_from_text(text)))
    car, car_string = result.bodies()["car"]["lateral"], string.bodies()["car"]["lateral"]
    scale = np.abs(car_string["displacement"]).max()
    assert scale > 1e-4
    difference = np.abs(car["displacement"] - car_string["displacement"]).max() / scale
    assert 1e-4 < difference < 1e-2
    pinned = doc.text.replace("  - {type: fixed_slope, point: rope.start}\n", "")
    car_pinned = sdsm.run(sdsm.build(sdsm.case_from_text(pinned))).bodies()["car"]["lateral"]
    assert np.abs(car_pinned["displacement"] - car_string["displacement"]).max() < 1e-5 * scale


def test_hdf5_has_bending_moment_and_shear_force(hoist_run):
    import h5py

    _, result, path = hoist_run
    with h5py.File(path, "r") as h5:
        g = h5["components/rope"]
        assert g.attrs["type"] == "beam"
        assert g["bending_moment"].attrs["units"] == "N*m"
        assert g["shear_force"].attrs["units"] == "N"
        assert g["bending_moment"].shape == (result.time.size, 51)
        fields = result.fields(np.linspace(0, 1, 51))["rope"]
        assert np.allclose(g["bending_moment"][()], fields["bending_moment"])
        assert np.allclose(g["shear_force"][()], fields["shear_force"])
