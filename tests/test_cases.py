"""The shipped cases (`cases/*.yaml`): each validates, runs to completion through the API, and
gives the numbers its physics demands.

Every case is run once per test session (full length, no overrides) and the result is shared
by the tests below. Parameters are read from the loaded case objects, never repeated here.
"""
from __future__ import annotations

import dataclasses
import fcntl
import functools
import os
import pickle
from pathlib import Path

import numpy as np
import pytest

import sdsm
import sdsm.reference as ref
from sdsm.case.kinds import is_planar
from sdsm.case.schema import Spring
from sdsm.errors import BuildError
from sdsm.laws import make_law

CASES_DIR = Path(__file__).resolve().parents[1] / "cases"
CASE_FILES = sorted(CASES_DIR.glob("*.yaml"))
SCHEMA_LINE = "# yaml-language-server: $schema=../schemas/case.schema.json"


# --------------------------------------------------------------------------- helpers
@functools.lru_cache(maxsize=None)
def loaded(name: str):
    """``(doc, model)`` of ``cases/<name>.yaml``."""
    doc = sdsm.load_case(CASES_DIR / f"{name}.yaml")
    return doc, sdsm.build(doc)


#: Under pytest-xdist, a directory all workers of the session share (see ``_shared_runs``):
#: a case's full run is computed once per session, by the first worker that needs it, and
#: read back (pickled) by the others, instead of once per worker.
SHARED_RUNS: Path | None = None


@pytest.fixture(scope="session", autouse=True)
def _shared_runs(tmp_path_factory):
    global SHARED_RUNS
    if os.environ.get("PYTEST_XDIST_WORKER"):
        SHARED_RUNS = tmp_path_factory.getbasetemp().parent / "case_runs"
        SHARED_RUNS.mkdir(exist_ok=True)
    yield
    SHARED_RUNS = None


@functools.lru_cache(maxsize=None)
def ran(name: str):
    """``(doc, model, result, coordinates)`` of the full run of ``cases/<name>.yaml``."""
    doc, model = loaded(name)
    if SHARED_RUNS is None:
        result = sdsm.run(model)
        return doc, model, result, result.coordinates()
    stored = SHARED_RUNS / f"{name}.pickle"
    with open(SHARED_RUNS / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # a second worker waits for the first one's run
        try:
            if stored.exists():  # the arrays of the run, on this worker's own model
                kind, fields, coords = pickle.loads(stored.read_bytes())
                result = kind(model=model, **fields)
            else:
                result = sdsm.run(model)
                coords = result.coordinates()
                fields = {f.name: getattr(result, f.name) for f in dataclasses.fields(result)
                          if f.name != "model"}
                partial = stored.with_suffix(".partial")
                partial.write_bytes(pickle.dumps((type(result), fields, coords)))
                partial.replace(stored)
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
    return doc, model, result, coords


def component(case, cid: str):
    return next(c for c in case.components if c.id == cid)


def lateral_ground_stiffness(case, body: str) -> float:
    """Sum of the lateral springs between ``body`` and the ground."""
    return sum(c.stiffness for c in case.components
               if isinstance(c, Spring) and c.direction == "lateral"
               and set(c.ends) == {body, "ground"})


def end_mass(case, string) -> float:
    m = string.tension.end_mass
    return component(case, m).mass if isinstance(m, str) else m


# --------------------------------------------------------------------------- every case
def test_cases_are_shipped():
    names = {p.stem for p in CASE_FILES}
    assert {"hanging_rope_lateral", "rope_car_axial", "travel_lateral", "travel_axial"} <= names


@pytest.mark.parametrize("path", CASE_FILES, ids=lambda p: p.stem)
def test_case_validates_and_runs(path):
    text = path.read_text(encoding="utf-8")
    assert text.splitlines()[0] == SCHEMA_LINE
    doc = sdsm.load_case(path)
    case = doc.case
    assert case.name == path.stem
    assert case.description.strip()  # what the case is and where its values come from
    sdsm.check(doc)
    _, model, result, (q, qd, qdd) = ran(path.stem)
    settings = case.solver
    assert result.stats["status"] == 0
    assert result.time[0] == settings.start_time
    assert result.time[-1] == pytest.approx(settings.end_time, abs=1e-12)
    assert np.allclose(np.diff(result.time)[:-1], settings.output_step, rtol=1e-9, atol=0.0)
    for array in (result.z, result.zdot, q, qd, qdd):
        assert np.all(np.isfinite(array))
    fields = result.fields(np.linspace(0.0, 1.0, case.output.grid_points), (q, qd, qdd))
    for f in fields.values():
        assert all(np.all(np.isfinite(v)) for v in f.values())
    if is_planar(case):  # large motion on the DAE path: the joints hold, no modes about it
        assert result.residual.max() < 1e-9
        with pytest.raises(BuildError, match="modal analysis of planar bodies"):
            sdsm.modes(model)
        return
    modes = sdsm.modes(model)
    assert modes.omega.size == case.modes.count
    assert np.all(np.diff(modes.omega) > 0.0) and modes.omega[0] > 0.0


@pytest.mark.parametrize("path", CASE_FILES, ids=lambda p: p.stem)
def test_case_matches_the_json_schema(path):
    """What the editor checks through the first line: the shipped JSON Schema accepts it."""
    jsonschema = pytest.importorskip("jsonschema")
    import json

    from sdsm.case.yamlio import parse_yaml

    schema_file = (path.parent / SCHEMA_LINE.split("$schema=", 1)[1]).resolve()
    data, _ = parse_yaml(path.read_text(encoding="utf-8"), str(path))
    jsonschema.validate(data, json.loads(schema_file.read_text(encoding="utf-8")))


# --------------------------------------------------------------------------- pendulum
def test_pendulum_90deg_follows_the_exact_large_swing():
    """The bar released at rest horizontal, against the exact motion of the pendulum:
    with ``phi = theta + pi/2`` from the hanging position, ``sin(phi / 2) = k sn(K - omega_0 t
    | k^2)``, ``k = sin(phi_0 / 2)``, ``omega_0^2 = m g d / I_O`` (``d`` the pivot to the centre
    of mass, ``I_O = I + m d^2``; Jacobi's sn, scipy.special.ellipj), period ``4 K(k^2) /
    omega_0``: the angle to 1e-8 rad at every output time over two periods, the rate to 1e-7
    rad/s, the energy to 1e-9 of ``m g d``."""
    from scipy.special import ellipj, ellipk

    doc, model, result, _ = ran("pendulum_90deg")
    case = doc.case
    bar = component(case, "bar")
    d = float(np.hypot(*bar.points["pivot"]))
    w0 = np.sqrt(bar.mass * case.gravity * d / (bar.inertia + bar.mass * d * d))
    phi0 = bar.angle + np.pi / 2
    m = np.sin(phi0 / 2) ** 2
    K = ellipk(m)
    t = result.time
    sn, cn, dn, _ = ellipj(K - w0 * t, m)
    phi = 2 * np.arcsin(np.sqrt(m) * sn)
    rate = -2 * np.sqrt(m) * w0 * cn * dn / np.cos(phi / 2)  # d/dt of the line above
    assert t[-1] > 2 * 4 * K / w0  # two whole periods
    np.testing.assert_allclose(result.q[:, 2] + np.pi / 2, phi, rtol=0, atol=1e-8)
    np.testing.assert_allclose(result.qd[:, 2], rate, rtol=0, atol=1e-7)
    E = result.energy
    assert np.abs(E - E[0]).max() < 1e-9 * bar.mass * case.gravity * d


# --------------------------------------------------------------------------- hanging rope
def test_hanging_rope_lateral_modes_are_exact():
    doc, model = loaded("hanging_rope_lateral")
    case = doc.case
    hoist = component(case, "hoist")
    omega = sdsm.modes(model, count=6).omega
    exact = ref.hanging_rope_frequencies(
        hoist.length, hoist.linear_density, end_mass(case, hoist),
        lateral_ground_stiffness(case, "car"), case.gravity, 6)
    np.testing.assert_allclose(omega, exact, rtol=1e-6, atol=0.0)


def test_hanging_rope_lateral_free_vibration_keeps_its_energy():
    """Fixed length, no damping, no excitation: the plucked rope's energy is conserved."""
    doc, model, result, _ = ran("hanging_rope_lateral")
    energy = np.array([model.energy(t, z, zd)
                       for t, z, zd in zip(result.time, result.z, result.zdot)])
    assert energy[0] > 0.0
    assert np.abs(energy / energy[0] - 1.0).max() < 1e-8
    # and it does vibrate: the car, at rest initially, is set moving by the rope
    car = result.bodies()["car"]["lateral"]["displacement"]
    assert abs(car[0]) < 1e-12 and np.abs(car).max() > 1e-4


# --------------------------------------------------------------------------- rope + car, axial
def test_rope_car_axial_modes_are_exact():
    doc, model = loaded("rope_car_axial")
    case = doc.case
    hoist, car = component(case, "hoist"), component(case, "car")
    omega = sdsm.modes(model, count=6).omega
    exact = ref.rod_end_mass_frequencies(hoist.length, hoist.linear_density,
                                         hoist.axial_stiffness, car.mass, 6)
    np.testing.assert_allclose(omega, exact, rtol=1e-6, atol=0.0)


def test_rope_car_axial_static_stretch_and_tension_are_exact():
    doc, model, result, coords = ran("rope_car_axial")
    case = doc.case
    hoist, car = component(case, "hoist"), component(case, "car")
    xi = np.linspace(0.0, 1.0, case.output.grid_points)
    f = result.fields(xi, coords)["hoist"]
    u, force = ref.hanging_rod_static(
        xi * hoist.length, length=hoist.length, linear_density=hoist.linear_density,
        axial_stiffness=hoist.axial_stiffness, mass=car.mass, gravity=case.gravity)
    np.testing.assert_allclose(f["displacement"][0], u, rtol=1e-9, atol=1e-9 * u.max())
    np.testing.assert_allclose(f["tension"][0], force, rtol=1e-9, atol=0.0)
    # the car sits at the rope end, and at the static equilibrium it stays there
    body = result.bodies(coords)["car"]["axial"]
    assert body["displacement"][0] == pytest.approx(u[-1], rel=1e-9)
    assert np.abs(f["displacement"] - u).max() < 1e-9 * u.max()
    assert np.abs(body["acceleration"]).max() < 1e-9 * case.gravity


# --------------------------------------------------------------------------- trip, axial
def _trip(doc):
    """The runtime travel law and its phase boundaries (departure, end of acceleration, start of
    deceleration, arrival) [s]."""
    spec = doc.case.laws["height"]
    law = make_law(spec, doc.base_dir)
    tj, ta, tv = law.phases[0], law.phases[1], law.phases[3]
    t0 = spec.start_time
    return spec, law, (t0, t0 + 2 * tj + ta, t0 + 2 * tj + ta + tv, law.end_time)


def test_travel_axial_car_acceleration_follows_the_profile():
    doc, model, result, coords = ran("travel_axial")
    spec, law, (depart, cruise, brake, arrive) = _trip(doc)
    t = result.time
    car = result.bodies(coords)["car"]["axial"]
    # rope length = offset - height: the car's nominal (downward) acceleration is -height''
    profile = -law.evaluate(t)[2]
    np.testing.assert_allclose(car["nominal_acceleration"], profile, rtol=0, atol=1e-12)
    total = car["nominal_acceleration"] + car["acceleration"]
    vibration = total - profile
    a_max = spec.max_acceleration
    assert np.abs(profile).max() == pytest.approx(a_max, rel=1e-12)  # the limit is reached
    # at rest before departure: no vibration at all (static initial state)
    assert np.abs(vibration[t < depart]).max() < 1e-6 * a_max
    # the vibration on top of the profile is small...
    assert np.abs(vibration).max() < 0.3 * a_max
    # ...but present in each of the four jerk phases (the jerk excites the car bounce)
    tj = law.phases[0]
    for start in (depart, cruise - tj, brake, arrive - tj):
        window = (t >= start) & (t <= start + tj)
        assert np.abs(vibration[window]).max() > 1e-3 * a_max
    # the total acceleration peaks near the profile's limit
    assert np.abs(total).max() == pytest.approx(a_max, rel=0.3)


def test_travel_axial_rope_tension():
    doc, model, result, coords = ran("travel_axial")
    case = doc.case
    hoist, car = component(case, "hoist"), component(case, "car")
    rho, m, g = hoist.linear_density, car.mass, case.gravity
    spec, law, (depart, cruise, brake, arrive) = _trip(doc)
    t = result.time
    xi = np.linspace(0.0, 1.0, 11)
    f = result.fields(xi, coords)["hoist"]
    l, top = f["length"], f["tension"][:, 0]
    quasi_static = (m + rho * l) * g
    # before departure: exactly static
    before = t < depart
    np.testing.assert_allclose(top[before], quasi_static[before], rtol=1e-9)
    # constant speed (1 s after the end of the acceleration, to the start of the braking):
    # the tension at the sheave is the weight of car and hanging rope
    steady = (t >= cruise + 1.0) & (t <= brake)
    assert steady.sum() > 100
    np.testing.assert_allclose(top[steady], quasi_static[steady], rtol=5e-3)
    # constant acceleration (downward a): the tension drops to (m + rho l)(g - a) while
    # starting and rises to (m + rho l)(g + a) while stopping
    a = -law.evaluate(t)[2]
    tj = law.phases[0]
    for lo, hi in ((depart + tj, cruise - tj), (brake + tj, arrive - tj)):
        window = (t >= lo + 1.0) & (t <= hi)
        assert window.sum() > 50
        np.testing.assert_allclose(top[window], ((m + rho * l) * (g - a))[window], rtol=1e-2)
    assert top.min() < (m + rho * l[t < cruise].max()) * (g - 0.9 * spec.max_acceleration)
    assert top.max() > (m + rho * l.max() * 0.9) * (g + 0.9 * spec.max_acceleration)
    # at rest at the end (from 2 s after arrival): back to the static tension along the rope,
    # (m + rho (l - x)) g, and the static stretch
    rest = t >= arrive + 2.0
    static = (m + rho * l[rest, None] * (1.0 - xi)) * g
    np.testing.assert_allclose(f["tension"][rest], static, rtol=1e-2)
    u, _ = ref.hanging_rod_static(xi * l[-1], length=l[-1], linear_density=rho,
                                  axial_stiffness=hoist.axial_stiffness, mass=m, gravity=g)
    np.testing.assert_allclose(f["displacement"][-1], u, rtol=0, atol=1e-2 * u[-1])
    assert l[-1] == pytest.approx(component(case, "hoist").length.offset - spec.initial
                                  - spec.distance, rel=1e-12)


# --------------------------------------------------------------------------- trip, lateral
def test_travel_lateral_top_follows_the_sway():
    doc, model, result, coords = ran("travel_lateral")
    sway = make_law(doc.case.laws["sway"], doc.base_dir)
    f = result.fields(np.array([0.0, 0.5, 1.0]), coords)["hoist"]
    np.testing.assert_allclose(f["displacement"][:, 0], sway.evaluate(result.time)[0],
                               rtol=0, atol=1e-12)


def test_travel_lateral_car_response_is_bounded():
    doc, model, result, coords = ran("travel_lateral")
    case = doc.case
    amplitude = case.laws["sway"].amplitude
    k = lateral_ground_stiffness(case, "car")
    xi = np.linspace(0.0, 1.0, case.output.grid_points)
    f = result.fields(xi, coords)["hoist"]
    # a taut rope of length l is a lateral spring of about P / l between sheave and car: with
    # the guides k in series, the quasi-static car displacement is A (P/l) / (P/l + k)
    k_rope = (f["tension"].max(axis=1) / f["length"]).max()
    quasi_static = amplitude * k_rope / (k_rope + k)
    car = result.bodies(coords)["car"]["lateral"]["displacement"]
    assert np.all(np.isfinite(car))
    assert 0.1 * quasi_static < np.abs(car).max() < 3.0 * quasi_static
    assert np.abs(car).max() < amplitude
    # the rope swings with the building, amplified (but boundedly) as its first frequency
    # approaches the sway frequency near the bottom
    w = f["displacement"]
    assert amplitude < np.abs(w).max() < 5.0 * amplitude
    # it really travels the whole trip, down (rope lengthening), and ends at rest
    spec = case.laws["height"]
    assert f["length"][0] == pytest.approx(component(case, "hoist").length.offset - spec.initial)
    assert f["length"][-1] - f["length"][0] == pytest.approx(-spec.distance, rel=1e-12)
    assert abs(spec.distance) >= 200.0
    law = make_law(spec, doc.base_dir)
    assert result.time[0] < spec.start_time and law.end_time < result.time[-1]


# --------------------------------------------------------------------------- plates
def _plate_properties(comp):
    from sdsm.components.plate import flexural_rigidity

    return flexural_rigidity(comp.youngs_modulus, comp.thickness, comp.poisson_ratio), \
        comp.density * comp.thickness


def test_plate_edge_beam_modes_are_the_levy_solution():
    """The seed's plate (SS-SS-SS with an edge beam on y = b): first six frequencies against
    the exact Levy solution to 1e-6 (measured 1e-9 with 6 x 10 sines)."""
    from sdsm.reference.plates import levy_frequencies

    doc, model = loaded("plate_edge_beam")
    panel = component(doc.case, "panel")
    D, rho_h = _plate_properties(panel)
    beam = panel.edges.yb.beam
    exact = levy_frequencies(panel.length_x, panel.length_y, D, rho_h, panel.poisson_ratio, 6,
                             beam.bending_stiffness, beam.linear_density)
    omega = sdsm.modes(model, count=6, transport="frozen").omega
    np.testing.assert_allclose(omega, exact, rtol=1e-6, atol=0.0)


def test_plate_edge_beam_step_load_follows_the_modal_solution():
    """Undamped, from rest, a constant point force: the first modal coordinate is exactly
    ``g (1 - cos omega_1 t) / omega_1^2`` (``g`` the modal force); the run follows it to 1 %
    (measured 0.6 %: the period error of generalized-alpha at omega_1 dt = 0.09)."""
    import scipy.linalg

    _, model, result, _ = ran("plate_edge_beam")
    M, _, K, f = model.matrices(0.0)
    w2, V = scipy.linalg.eigh(K, M)
    g = V[:, 0] @ f
    exact = g * (1.0 - np.cos(np.sqrt(w2[0]) * result.time)) / w2[0]
    got = result.z @ (M @ V[:, 0])
    assert np.abs(got - exact).max() < 1e-2 * np.abs(exact).max()


def test_door_panel_antisymmetric_modes_are_the_levy_solution():
    """Both vertical edges carry the same beam, so the modes antisymmetric about x = a/2 have
    w = w_xx = 0 there: those of the half panel simply supported at x = a/2, a Levy plate
    (SS on y = 0, b and at x = a/2, the beam with its torsion at x = 0). Its first five
    frequencies are among the panel's first twelve to 1e-6 (measured 3e-7 with 6 x 10 sines:
    the stiff torsion, GJ / (D a) = 75, slows the convergence; 5e-11 without it)."""
    from sdsm.reference.plates import levy_frequencies

    doc, model = loaded("door_panel")
    door = component(doc.case, "door")
    D, rho_h = _plate_properties(door)
    beam = door.edges.x0.beam
    half = levy_frequencies(door.length_y, door.length_x / 2, D, rho_h, door.poisson_ratio, 5,
                            beam.bending_stiffness, beam.linear_density,
                            beam_GJ=beam.torsional_stiffness)
    omega = sdsm.modes(model, count=12, transport="frozen").omega
    for value in half:
        assert np.abs(omega / value - 1.0).min() < 1e-6
