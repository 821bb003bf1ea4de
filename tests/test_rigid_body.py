"""The planar rigid body: attachment points at offsets from the centre of mass couple lateral
motion and rotation. Checked against closed forms (numbers asserted), the point mass it
reduces to, energy conservation, and bad input.

Sign convention (sdsm.assembly.dofs): axial is positive downward; the rotation theta is
positive when it turns the lateral axis towards the axial axis; a point at offset
(e_lat, e_ax) moves u_lat - e_ax theta laterally and u_ax + e_lat theta axially.
"""
import h5py
import numpy as np
import pytest
import scipy.linalg

import sdsm
from sdsm.assembly.dofs import number, point_directions
from sdsm.errors import CaseError
from sdsm.output.hdf5 import write_result

from helpers import hanging_rope

M, J, H1, H2, K1, K2 = 1500.0, 2600.0, 1.2, 1.7, 3.0e4, 5.0e4

FREE_CAR = f"""
name: free_car
components:
  - {{id: car, type: rigid_body, mass: {M}, inertia: {J}, points: {{top: [0.0, {-H1}], bottom: [0.0, {H2}]}}}}
  - {{id: shoe_top, type: spring, stiffness: {K1}, direction: lateral, ends: [car.top, ground]}}
  - {{id: shoe_bottom, type: spring, stiffness: {K2}, direction: lateral, ends: [ground, car.bottom]}}
solver: {{end_time: 1.0, output_step: 0.01}}
"""


def _pair_frequencies(Kmat, Mmat):
    return np.sqrt(scipy.linalg.eigh(Kmat, Mmat, eigvals_only=True))


def test_point_maps_follow_the_stated_sign_convention():
    doc = sdsm.case_from_text("""
name: maps
components:
  - {id: car, type: rigid_body, mass: 10, inertia: 2, points: {top: [0.3, -1.5], side: [0.4, 0.0]}}
  - {id: a, type: spring, stiffness: 1, direction: lateral, ends: [car.top, ground]}
  - {id: b, type: spring, stiffness: 1, direction: axial, ends: [car.side, ground]}
solver: {end_time: 1.0, output_step: 0.1}
""")
    dirs = point_directions(doc.case, {})
    dofs = number(doc.case, {}, dirs)
    assert dofs.labels == ("car.lateral", "car.axial", "car.rotation")
    # lateral: u - e_ax theta (a point 1.5 m above the centre moves u + 1.5 theta)
    assert dofs.maps[("car.top", "lateral")] == {0: 1.0, 2: 1.5}
    # axial (down): v + e_lat theta (theta turns the lateral axis downward)
    assert dofs.maps[("car.top", "axial")] == {1: 1.0, 2: 0.3}
    assert dofs.maps[("car.side", "axial")] == {1: 1.0, 2: 0.4}
    assert dofs.maps[("car.side", "lateral")] == {0: 1.0}
    assert dofs.maps[("car", "lateral")] == {0: 1.0}


def test_free_car_on_two_guide_shoes_matches_the_two_dof_closed_form():
    """V = k1 (u + h1 theta)^2 / 2 + k2 (u - h2 theta)^2 / 2, T = m u'^2 / 2 + J theta'^2 / 2:
    K = [[k1 + k2, k1 h1 - k2 h2], [., k1 h1^2 + k2 h2^2]] (the opposite sign of theta flips
    the off-diagonal term, not the frequencies)."""
    model = sdsm.build(sdsm.case_from_text(FREE_CAR))
    assert model.labels == ("car.lateral", "car.rotation")
    got = sdsm.modes(model, count=2)
    Kmat = np.array([[K1 + K2, K1 * H1 - K2 * H2], [K1 * H1 - K2 * H2, K1 * H1**2 + K2 * H2**2]])
    exact = _pair_frequencies(Kmat, np.diag([M, J]))
    np.testing.assert_allclose(got.omega, exact, rtol=1e-10)
    assert abs(K1 * H1 - K2 * H2) > 1e4  # really coupled
    # the mode shapes: K phi = omega^2 M phi in (u, theta)
    for w, phi in zip(got.omega, got.shapes):
        np.testing.assert_allclose(Kmat @ phi, w**2 * np.diag([M, J]) @ phi,
                                   atol=1e-9 * np.abs(Kmat @ phi).max())


def test_car_on_a_light_rope_at_its_top_point_is_a_double_pendulum_on_springs():
    """A car hung at its top point (offset -h1) from a string of negligible density and
    length l, fixed at the top, with guide shoes: the rope acts as a lateral spring P/l
    (P = m g) on the top point, and the car's weight below the hanging point adds the
    physical-pendulum stiffness m g h1 to its rotation:

        V = (P/l) (u + h1 th)^2/2 + m g h1 th^2/2 + k1 (u + h1 th)^2/2 + k2 (u - h2 th)^2/2."""
    length, g, k1, k2 = 25.0, 9.81, 2.0e3, 3.0e3
    case = f"""
name: car_on_rope
components:
  - {{id: rope, type: string, length: {length}, linear_density: 1.0e-6, tension: {{type: gravity, end_mass: car}}, trials: 2}}
  - {{id: car, type: rigid_body, mass: {M}, inertia: {J}, points: {{top: [0.0, {-H1}], bottom: [0.0, {H2}]}}}}
  - {{id: shoe_top, type: spring, stiffness: {k1}, direction: lateral, ends: [car.top, ground]}}
  - {{id: shoe_bottom, type: spring, stiffness: {k2}, direction: lateral, ends: [car.bottom, ground]}}
interfaces:
  - {{type: fixed, point: rope.start}}
  - {{type: join, points: [rope.end, car.top]}}
solver: {{end_time: 1.0, output_step: 0.01}}
"""
    model = sdsm.build(sdsm.case_from_text(case))
    got = sdsm.modes(model, count=2).omega
    P = M * g
    kr = P / length
    Kmat = np.array([
        [kr + k1 + k2, (kr + k1) * H1 - k2 * H2],
        [(kr + k1) * H1 - k2 * H2, (kr + k1) * H1**2 + k2 * H2**2 + M * g * H1],
    ])
    exact = _pair_frequencies(Kmat, np.diag([M, J]))
    np.testing.assert_allclose(got, exact, rtol=1e-6)
    # without guide shoes: the double pendulum (rope of length l, car hung h1 above its centre)
    bare = case.replace(f"  - {{id: shoe_top, type: spring, stiffness: {k1}, direction: lateral, "
                        "ends: [car.top, ground]}\n", "").replace(
        f"  - {{id: shoe_bottom, type: spring, stiffness: {k2}, direction: lateral, "
        "ends: [car.bottom, ground]}\n", "")
    # (its lowest omega^2 is below sdsm.modes' rigid-body threshold next to the light rope's
    # very stiff internal terms, so solve the frozen system directly)
    Mz, _, Kz, _ = sdsm.build(sdsm.case_from_text(bare)).matrices(0.0, frozen=True)
    got = np.sqrt(scipy.linalg.eigh(Kz, Mz, eigvals_only=True)[:2])
    Kmat = np.array([[kr, kr * H1], [kr * H1, kr * H1**2 + M * g * H1]])
    np.testing.assert_allclose(got, _pair_frequencies(Kmat, np.diag([M, J])), rtol=1e-6)


def test_rigid_body_with_all_points_at_the_centre_is_the_point_mass():
    ref = sdsm.modes(sdsm.build(hanging_rope(10))).omega
    doc = hanging_rope(10)
    text = doc.text.replace(
        "  - {id: car, type: point_mass, mass: 1500.0}",
        "  - {id: car, type: rigid_body, mass: 1500.0, inertia: 777.0, "
        "points: {hook: [0.0, 0.0], shoe: [0.0, 0.0]}}").replace(
        "ends: [car, ground]", "ends: [car.shoe, ground]").replace(
        "points: [rope.end, car]", "points: [rope.end, car.hook]")
    assert text.count("car.") == 2
    model = sdsm.build(sdsm.case_from_text(text))
    assert "car.rotation" not in model.labels
    got = sdsm.modes(model).omega
    np.testing.assert_allclose(got, ref, rtol=1e-10)


def test_unknown_body_point_is_named_with_the_known_points():
    bad = FREE_CAR.replace("ends: [car.top, ground]", "ends: [car.middle, ground]")
    with pytest.raises(CaseError) as err:
        sdsm.case_from_text(bad, name="case.yaml")
    message = str(err.value)
    assert "\n" not in message
    assert message.endswith("components.shoe_top.ends[0]: unknown point 'car.middle': rigid body "
                            "'car' has no point 'middle' (known points: bottom, top)")


def test_join_to_a_missing_offset_is_an_input_error():
    bad = """
name: bad
components:
  - {id: rope, type: string, length: 10, linear_density: 1, tension: {type: gravity, end_mass: car}}
  - {id: car, type: rigid_body, mass: 100, inertia: 10, points: {top: [0, -1]}}
interfaces:
  - {type: fixed, point: rope.start}
  - {type: join, points: [rope.end, car.topp]}
solver: {end_time: 1.0, output_step: 0.1}
"""
    with pytest.raises(CaseError, match=r"interfaces\[1\]\.points\[1\]: unknown point 'car.topp': "
                       r"rigid body 'car' has no point 'topp' \(known points: top\)"):
        sdsm.case_from_text(bad, name="case.yaml")
    with pytest.raises(CaseError, match="rigid body 'car' has no point 'x' \\(known points: "
                       "none defined\\)"):
        sdsm.case_from_text(bad.replace("points: {top: [0, -1]}", "points: {}").replace(
            "car.topp", "car.x"), name="case.yaml")


ENERGY_CASE = f"""
name: energy
components:
  - {{id: rope, type: string, length: 30.0, linear_density: 2.0, tension: {{type: gravity, end_mass: car}}, trials: 8}}
  - {{id: car, type: rigid_body, mass: {M}, inertia: {J}, points: {{top: [0.0, {-H1}], bottom: [0.0, {H2}]}}}}
  - {{id: shoe_top, type: spring, stiffness: {K1}, direction: lateral, ends: [car.top, ground]}}
  - {{id: shoe_bottom, type: spring, stiffness: {K2}, direction: lateral, ends: [car.bottom, ground]}}
interfaces:
  - {{type: fixed, point: rope.start}}
  - {{type: join, points: [rope.end, car.top]}}
initial: {{type: coordinates, internal: {{rope: [0.05, -0.02, 0.01]}}}}
solver: {{end_time: 4.0, output_step: 0.02, rtol: 1.0e-11, atol: 1.0e-13}}
"""


@pytest.fixture(scope="module")
def energy_run():
    doc = sdsm.case_from_text(ENERGY_CASE)
    model = sdsm.build(doc)
    return doc, model, sdsm.run(model)


def test_energy_is_conserved_for_a_car_on_a_stationary_rope(energy_run):
    _, model, result = energy_run
    e = np.array([model.energy(t, z, zd) for t, z, zd in zip(result.time, result.z, result.zdot)])
    assert e[0] > 0
    assert np.abs(e - e[0]).max() < 1e-7 * e[0]
    rot = result.bodies()["car"]["rotation"]["displacement"]
    assert np.abs(rot).max() > 1e-4  # the car really rotates


def test_rotation_is_written_in_radians(energy_run, tmp_path):
    doc, model, result = energy_run
    out = write_result(result, doc, tmp_path / "e.h5")
    bodies = result.bodies()
    assert set(bodies["car"]) == {"lateral", "rotation"}
    with h5py.File(out, "r") as f:
        for key, units in (("displacement", "rad"), ("velocity", "rad/s"),
                           ("acceleration", "rad/s^2")):
            ds = f[f"bodies/car/rotation/{key}"]
            assert ds.attrs["units"] == units
            np.testing.assert_array_equal(ds[:], bodies["car"]["rotation"][key])
        assert f["bodies/car/lateral/displacement"].attrs["units"] == "m"


def test_readme_documents_the_rotation_datasets(energy_run, tmp_path):
    """The README layout lists /bodies/<id>/rotation/... with the units the writer uses."""
    from pathlib import Path
    import re

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    block = re.search(r"```text\n(.*?)```", readme.split("## Output file layout (HDF5)", 1)[1],
                      re.S).group(1)
    listed = {}
    for line in block.splitlines():
        cols = re.split(r"\s{2,}|\s(?=\[)", line.strip())
        if (cols[0].startswith("/bodies/<id>/rotation/") and "[sheaves" not in line
                and "[planar bodies" not in line):
            listed[cols[0].replace("<id>", "car")] = cols[2]
    assert len(listed) == 4   # displacement, velocity, acceleration and the time link
    doc, _, result = energy_run
    out = write_result(result, doc, tmp_path / "r.h5")
    with h5py.File(out, "r") as f:
        for path, units in listed.items():
            assert f[path].attrs["units"] == units, path
        assert set(f["bodies/car/rotation"]) == {p.rsplit("/", 1)[1] for p in listed}


def test_rigid_body_on_a_rod_is_the_point_mass_axially():
    """Hung at a point straight above its centre, the body's axial motion is the point mass's:
    same frequencies and static stretch (its weight acts on its axial coordinate)."""
    from helpers import rod_with_car

    ref_doc = rod_with_car(8)
    text = ref_doc.text.replace(
        "  - {id: car, type: point_mass, mass: 1000.0}",
        "  - {id: car, type: rigid_body, mass: 1000.0, inertia: 50.0, points: {hook: [0.0, -2.0]}}"
    ).replace("points: [rope.end, car]", "points: [rope.end, car.hook]")
    assert "car.hook" in text
    ref, body = sdsm.build(ref_doc), sdsm.build(sdsm.case_from_text(text))
    assert "car.rotation" not in body.labels and "car.axial" in body.labels
    np.testing.assert_allclose(sdsm.modes(body, count=3).omega, sdsm.modes(ref, count=3).omega,
                               rtol=1e-12)
    _, _, Kr, fr = ref.matrices(0.0)
    _, _, Kb, fb = body.matrices(0.0)
    np.testing.assert_allclose(np.linalg.solve(Kb, fb), np.linalg.solve(Kr, fr), rtol=1e-12)


def test_car_between_a_rope_above_and_a_rope_below():
    """Light ropes above (at the top point, tension m g + F) and below (at the bottom point,
    tension F, fixed at the pit): lateral springs P/l at both points and the rotation's
    geometric stiffness (m g + F) h1 + F h2 (both pulls act through lever arms that restore)."""
    g, l1, l2, F = 9.81, 20.0, 15.0, 4.0e3
    case = f"""
name: between
components:
  - {{id: up, type: string, length: {l1}, linear_density: 1.0e-6, tension: {{type: gravity, end_mass: car, end_force: {F}}}, trials: 2}}
  - {{id: car, type: rigid_body, mass: {M}, inertia: {J}, points: {{top: [0.0, {-H1}], bottom: [0.0, {H2}]}}}}
  - {{id: down, type: string, length: {l2}, linear_density: 1.0e-6, tension: {{type: gravity_from_start, start_force: {F}}}, trials: 2}}
interfaces:
  - {{type: fixed, point: up.start}}
  - {{type: join, points: [car.top, up.end]}}
  - {{type: join, points: [down.start, car.bottom]}}
  - {{type: fixed, point: down.end}}
solver: {{end_time: 1.0, output_step: 0.01}}
"""
    Mz, _, Kz, _ = sdsm.build(sdsm.case_from_text(case)).matrices(0.0, frozen=True)
    got = np.sqrt(scipy.linalg.eigh(Kz, Mz, eigvals_only=True)[:2])
    k1, k2 = (M * g + F) / l1, F / l2
    Kmat = np.array([
        [k1 + k2, k1 * H1 - k2 * H2],
        [k1 * H1 - k2 * H2, k1 * H1**2 + k2 * H2**2 + (M * g + F) * H1 + F * H2],
    ])
    np.testing.assert_allclose(got, _pair_frequencies(Kmat, np.diag([M, J])), rtol=1e-6)


def test_damper_at_an_offset_damps_the_rotation():
    """A damper at the bottom shoe acts on u - h2 theta: the damping matrix is c e e^T."""
    c = 400.0
    text = FREE_CAR.replace("solver:", f"  - {{id: d, type: damper, damping: {c}, direction: "
                            "lateral, ends: [car.bottom, ground]}\nsolver:")
    model = sdsm.build(sdsm.case_from_text(text))
    _, G, _, _ = model.matrices(0.0)
    T = model.reduction.T  # z -> (u, theta)
    e = np.array([1.0, -H2])
    np.testing.assert_allclose(T @ G @ T.T, c * np.outer(e, e), atol=1e-10)


def test_force_on_a_rigid_body_acts_at_its_centre_of_mass():
    """A lateral force F at the centre of mass of the free car on its shoes: the static
    (u, theta) solves K [u, theta] = [F, 0]."""
    F = 500.0
    text = FREE_CAR.replace("solver:", "excitations: [{type: force, point: car, direction: "
                            f"lateral, force: {F}}}]\nsolver:")
    model = sdsm.build(sdsm.case_from_text(text))
    _, _, K, f = model.matrices(0.0)
    q = model.reduction.T @ np.linalg.solve(K, f)
    Kmat = np.array([[K1 + K2, K1 * H1 - K2 * H2], [K1 * H1 - K2 * H2, K1 * H1**2 + K2 * H2**2]])
    np.testing.assert_allclose(q, np.linalg.solve(Kmat, [F, 0.0]), rtol=1e-12)


@pytest.mark.parametrize("at", [0.0, 0.5])
def test_car_hung_from_a_rod_has_the_physical_pendulum_stiffness(at):
    """Hung from a rod at its top point with lateral shoes: the rod carries m (g - a) up at
    the top point, so the rotation gains m (g - a) h1 (frozen: m g h1); the lateral-rotation
    pair decouples from the axial motion (the point is straight above the centre)."""
    g = 9.81
    case = f"""
name: rod_car
laws: {{travel: {{type: linear, speed: 1.0}}}}
components:
  - {{id: rope, type: rod, length: {{offset: 30, terms: [{{law: travel}}]}}, linear_density: 1.5, axial_stiffness: 2.0e7, trials: 4}}
  - {{id: car, type: rigid_body, mass: {M}, inertia: {J}, points: {{top: [0.0, {-H1}], bottom: [0.0, {H2}]}}}}
  - {{id: shoe_top, type: spring, stiffness: {K1}, direction: lateral, ends: [car.top, ground]}}
  - {{id: shoe_bottom, type: spring, stiffness: {K2}, direction: lateral, ends: [car.bottom, ground]}}
interfaces:
  - {{type: fixed, point: rope.start}}
  - {{type: join, points: [rope.end, car.top]}}
solver: {{end_time: 1.0, output_step: 0.01, method: Radau}}
"""
    model = sdsm.build(sdsm.case_from_text(case))
    assert model.labels[-3:] == ("car.lateral", "car.axial", "car.rotation")
    got = sdsm.modes(model, at=at, count=8).omega
    Kmat = np.array([[K1 + K2, K1 * H1 - K2 * H2],
                     [K1 * H1 - K2 * H2, K1 * H1**2 + K2 * H2**2 + M * g * H1]])
    for w in _pair_frequencies(Kmat, np.diag([M, J])):
        assert np.abs(got / w - 1).min() < 1e-10, (w, got)
