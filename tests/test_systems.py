"""Complete elevator systems with sheaves: numbers asserted against independent models.

Sign convention (sdsm.case.schema.Sheave): axial is positive downward; a sheave's rotation
phi moves its left tangent point down by R phi and its right one up by R phi (plus the axle
translation when the axle moves).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse
import scipy.sparse.linalg

import sdsm
from sdsm.errors import BuildError, CaseError

CASES = Path(__file__).resolve().parents[1] / "cases"

R, J, KD, RHO, EA, L1, L2, M1, M2 = 0.4, 60.0, 1.0e6, 2.5, 4.0e7, 40.0, 60.0, 2000.0, 2200.0

TRACTION_REST = f"""
name: traction_rest
components:
  - {{id: sheave, type: sheave, radius: {R}, inertia: {J}}}
  - {{id: hoist_car, type: rod, length: {L1}, linear_density: {RHO}, axial_stiffness: {EA}, trials: 12}}
  - {{id: hoist_cw, type: rod, length: {L2}, linear_density: {RHO}, axial_stiffness: {EA}, trials: 12}}
  - {{id: car, type: point_mass, mass: {M1}}}
  - {{id: cw, type: point_mass, mass: {M2}}}
  - {{id: drive, type: spring, stiffness: {KD}, direction: axial, ends: [sheave.left, ground]}}
interfaces:
  - {{type: join, points: [sheave.left, hoist_car.start]}}
  - {{type: join, points: [sheave.right, hoist_cw.start]}}
  - {{type: join, points: [hoist_car.end, car]}}
  - {{type: join, points: [hoist_cw.end, cw]}}
solver: {{end_time: 1.0, output_step: 0.01, method: Radau, rtol: 1.0e-6, atol: 1.0e-7}}
modes: {{count: 6}}
"""


def lumped_traction(n: int, count: int = 6) -> np.ndarray:
    """Independent lumped-mass model of the traction system at rest: each rope ``n`` equal
    segments (springs ``EA/h``, half the segment mass at either node), the sheave (``J``, its
    tangent points at ``+R phi`` on the car side, ``-R phi`` on the counterweight side, all
    displacements downward), car, counterweight and the drive spring ``k (R phi)^2 / 2``.
    Coordinates: phi, car, cw, then the interior nodes of each rope."""
    nq = 3 + 2 * (n - 1)
    rows, cols, kv, mv = [], [], [], []

    def add(e: dict, k: float, m: float):
        for i, a in e.items():
            for j, b in e.items():
                rows.append(i), cols.append(j), kv.append(k * a * b), mv.append(m * a * b)

    add({0: 1.0}, 0.0, J)
    add({1: 1.0}, 0.0, M1)
    add({2: 1.0}, 0.0, M2)
    add({0: R}, KD, 0.0)
    for length, s, end, base in ((L1, 1.0, 1, 3), (L2, -1.0, 2, 3 + n - 1)):
        nodes = [{0: s * R}] + [{base + k: 1.0} for k in range(n - 1)] + [{end: 1.0}]
        h = length / n
        for a, b in zip(nodes[:-1], nodes[1:]):
            d = dict(b)
            for i, c in a.items():
                d[i] = d.get(i, 0.0) - c
            add(d, EA / h, 0.0)
            add(a, 0.0, 0.5 * RHO * h)
            add(b, 0.0, 0.5 * RHO * h)
    K = scipy.sparse.csc_matrix((kv, (rows, cols)), shape=(nq, nq))
    M = scipy.sparse.csc_matrix((mv, (rows, cols)), shape=(nq, nq))
    w2 = scipy.sparse.linalg.eigsh(K, count, M, sigma=0.0, which="LM",
                                   return_eigenvectors=False)
    return np.sqrt(np.sort(w2))


def test_traction_system_at_rest_matches_a_converged_lumped_mass_chain():
    got = sdsm.modes(sdsm.build(sdsm.case_from_text(TRACTION_REST)), count=6).omega
    w200, w400 = lumped_traction(200), lumped_traction(400)
    # the chain converges as h^2: halving h changes the six frequencies by < 5e-5 here ...
    assert np.abs(w400 / w200 - 1.0).max() < 5e-5
    # ... and sdsm agrees with the 400-segment chain to ~1e-5 (its own discretization error)
    np.testing.assert_allclose(got, w400, rtol=1e-4)
    assert np.abs(got / w400 - 1.0).max() < 2e-5  # measured 1.2e-5 (the 6th mode)
    # and with the h^2 (Richardson) extrapolation of the chain far better
    np.testing.assert_allclose(got, (4.0 * w400 - w200) / 3.0, rtol=1e-8)  # measured 2e-10


# --------------------------------------------------------------------------- energy
ENERGY = """
name: traction_energy
components:
  - {id: traction, type: sheave, radius: 0.4, inertia: 60.0}
  - {id: hoist_car, type: rod, length: 30.0, linear_density: 2.5, axial_stiffness: 2.0e6, trials: 4}
  - {id: hoist_cw, type: rod, length: 50.0, linear_density: 2.5, axial_stiffness: 2.0e6, trials: 4}
  - {id: car, type: point_mass, mass: 2000.0}
  - {id: cw, type: point_mass, mass: 2200.0}
  - {id: comp_car, type: rod, length: 45.0, linear_density: 1.5, axial_stiffness: 1.5e6, orientation: up, trials: 4}
  - {id: comp_cw, type: rod, length: 25.0, linear_density: 1.5, axial_stiffness: 1.5e6, orientation: up, trials: 4}
  - {id: pit, type: sheave, radius: 0.3, inertia: 8.0, mass: 60.0}
  - {id: tension_weight, type: point_mass, mass: 600.0}
  - {id: drive, type: spring, stiffness: 5.0e5, direction: axial, ends: [traction.left, ground]}
interfaces:
  - {type: join, points: [traction.left, hoist_car.start]}
  - {type: join, points: [traction.right, hoist_cw.start]}
  - {type: join, points: [hoist_car.end, car]}
  - {type: join, points: [hoist_cw.end, cw]}
  - {type: join, points: [comp_car.end, car]}
  - {type: join, points: [comp_cw.end, cw]}
  - {type: join, points: [pit.left, comp_car.start]}
  - {type: join, points: [pit.right, comp_cw.start]}
  - {type: join, points: [pit, tension_weight]}
initial: {type: coordinates, internal: {hoist_car: [0.01, -0.004], comp_cw: [0.006]}}
solver: {end_time: 0.5, output_step: 0.01, method: DOP853, rtol: 1.0e-10, atol: 1.0e-12}
"""


def test_energy_is_conserved_for_the_traction_system_with_fixed_lengths():
    """Fixed lengths, no damping, constant gravity: E = z'Mz'/2 + zKz/2 - f.z is constant."""
    model = sdsm.build(sdsm.case_from_text(ENERGY))
    assert {"traction.rotation", "pit.rotation", "pit.axial", "tension_weight.axial"} <= set(
        model.labels)
    result = sdsm.run(model)
    M, _, K, f = model.matrices(0.0, frozen=True)
    e = np.array([0.5 * zd @ M @ zd + 0.5 * z @ K @ z - f @ z
                  for z, zd in zip(result.z, result.zdot)])
    kinetic = np.array([0.5 * zd @ M @ zd for zd in result.zdot])
    assert kinetic.max() > 1.0  # it really vibrates (J)
    assert np.abs(e - e[0]).max() < 1e-8 * kinetic.max()
    rot = result.bodies()["pit"]["rotation"]["displacement"]
    assert np.abs(rot - rot[0]).max() > 1e-5  # the pit sheave takes part


# --------------------------------------------------------------------------- static tensions
def compensated_at_rest(l_h=20.0, l_c=30.0, rho_h=1.6, rho_c=2.2, m_car=1500.0, m_w=400.0):
    return sdsm.case_from_text(f"""
name: compensated_rest
components:
  - {{id: hoist, type: rod, length: {l_h}, linear_density: {rho_h}, axial_stiffness: 2.4e7, trials: 6}}
  - {{id: car, type: point_mass, mass: {m_car}}}
  - {{id: comp, type: rod, length: {l_c}, linear_density: {rho_c}, axial_stiffness: 2.0e7, orientation: up, trials: 6}}
  - {{id: tension_weight, type: point_mass, mass: {m_w}}}
interfaces:
  - {{type: fixed, point: hoist.start, directions: [axial]}}
  - {{type: join, points: [hoist.end, car]}}
  - {{type: join, points: [comp.end, car]}}
  - {{type: join, points: [comp.start, tension_weight]}}
solver: {{end_time: 0.002, output_step: 0.001, method: Radau, rtol: 1.0e-6, atol: 1.0e-7}}
""")


def test_compensated_car_at_rest_has_the_closed_form_static_tensions():
    g, l_h, l_c, rho_h, rho_c, m_car, m_w = 9.81, 20.0, 30.0, 1.6, 2.2, 1500.0, 400.0
    result = sdsm.run(sdsm.build(compensated_at_rest()))
    xi = np.linspace(0.0, 1.0, 11)
    f = result.fields(xi)
    comp = f["comp"]["tension"][0]       # x up from the pit
    hoist = f["hoist"]["tension"][0]     # x down from the top
    np.testing.assert_allclose(comp, m_w * g + rho_c * g * l_c * xi, rtol=1e-9)
    at_car = (m_car + m_w + rho_c * l_c) * g
    np.testing.assert_allclose(hoist, at_car + rho_h * g * l_h * (1.0 - xi), rtol=1e-9)
    assert abs(hoist[0] - (m_car + m_w + rho_h * l_h + rho_c * l_c) * g) < 1e-6 * hoist[0]
    # and it stays at rest there
    assert np.abs(result.bodies()["car"]["axial"]["displacement"]
                  - result.bodies()["car"]["axial"]["displacement"][0]).max() < 1e-9


def test_traction_case_starts_with_the_closed_form_tensions_on_both_sides():
    doc = sdsm.load_case(CASES / "traction_elevator_axial.yaml",
                         overrides=["solver.end_time=0.002", "solver.output_step=0.001"])
    result = sdsm.run(sdsm.build(doc))
    f = result.fields(np.array([0.0, 1.0]))
    g, rho, rho_c = 9.81, 1.6, 1.6
    pit = (600.0 + 60.0) * g / 2.0              # the free pit sheave splits the weight equally
    comp_car = pit + rho_c * g * 36.0
    comp_cw = pit + rho_c * g * 4.0
    np.testing.assert_allclose(f["comp_car"]["tension"][0], [pit, comp_car], rtol=1e-9)
    np.testing.assert_allclose(f["comp_cw"]["tension"][0], [pit, comp_cw], rtol=1e-9)
    np.testing.assert_allclose(f["hoist_car"]["tension"][0],
                               [1500.0 * g + comp_car + rho * g * 8.0, 1500.0 * g + comp_car],
                               rtol=1e-9)
    np.testing.assert_allclose(f["hoist_cw"]["tension"][0],
                               [1700.0 * g + comp_cw + rho * g * 32.0, 1700.0 * g + comp_cw],
                               rtol=1e-9)


# --------------------------------------------------------------------------- messages
def test_inconsistent_rope_lengths_around_a_sheave_is_one_line_naming_them():
    text = (CASES / "traction_elevator_axial.yaml").read_text().replace(
        "length: {offset: 32.0, terms: [{law: travel, scale: -1.0}]}",
        "length: {offset: 32.0, terms: [{law: travel, scale: -0.5}]}")
    assert "scale: -0.5" in text
    with pytest.raises(BuildError) as err:
        sdsm.build(sdsm.case_from_text(text))
    msg = str(err.value)
    assert "\n" not in msg
    assert "inconsistent total rope length around a sheave" in msg
    assert "'traction'" in msg and "'hoist_car'" in msg and "'hoist_cw'" in msg


def test_a_sheave_driven_by_rotation_and_torque_is_one_line():
    text = (CASES / "traction_elevator_axial.yaml").read_text().replace(
        "  - {type: rotation, sheave: traction, angle: 0.0}",
        "  - {type: rotation, sheave: traction, angle: 0.0}\n"
        "  - {type: torque, sheave: traction, torque: 100.0}")
    with pytest.raises(CaseError) as err:
        sdsm.case_from_text(text)
    msg = str(err.value)
    assert "\n" not in msg.strip()
    assert "traction" in msg and "both by a prescribed rotation and by a torque" in msg


def test_a_torque_on_a_sheave_balances_the_rope_pulls_with_the_stated_signs():
    """Static equilibrium of the sheave on its drive spring: the car-side rope (left) pulls its
    tangent point down (phi > 0 direction), the counterweight side (right) the other way, and
    a torque T acts on phi: k R^2 phi = T + R g (m_car + rho l_1 - m_cw - rho l_2)."""
    g, T = 9.81, 2000.0
    text = TRACTION_REST.replace("solver:", "excitations:\n  - {type: torque, sheave: sheave, "
                                 f"torque: {T}}}\ninitial: {{type: static}}\nsolver:")
    text = text.replace("end_time: 1.0, output_step: 0.01", "end_time: 0.002, output_step: 0.001")
    result = sdsm.run(sdsm.build(sdsm.case_from_text(text)))
    phi = result.bodies()["sheave"]["rotation"]["displacement"]
    exact = (T + R * g * (M1 + RHO * L1 - M2 - RHO * L2)) / (KD * R**2)
    assert exact > 0.0 and abs(exact - T / (KD * R**2)) > 0.1 * exact  # both parts matter
    np.testing.assert_allclose(phi, exact, rtol=1e-6)


# --------------------------------------------------------------------------- assumed modes
def rod_car(trials: int, discretization: str):
    return sdsm.case_from_text(f"""
name: rod_car
components:
  - {{id: rope, type: rod, length: 100.0, linear_density: 1.5, axial_stiffness: 2.0e7, trials: {trials}, discretization: {discretization}}}
  - {{id: car, type: point_mass, mass: 1000.0}}
interfaces:
  - {{type: fixed, point: rope.start}}
  - {{type: join, points: [rope.end, car]}}
initial: {{type: static}}
solver: {{end_time: 0.001, output_step: 0.001, method: Radau, rtol: 1.0e-6, atol: 1.0e-7}}
""")


def test_assumed_modes_converge_in_energy_but_not_in_the_end_force():
    """Static rod with a car: exact end force m g = 9810 N at the car, (m + rho l) g at the top,
    car displacement (m g l + rho g l^2 / 2) / EA. SDSM is exact at any N; the assumed modes
    sin((2j-1) pi xi / 2) approach the displacement slowly (error ~ 1/N) and give an end force
    of zero at the car for every N (zero end slope of every trial function)."""
    g, m, rho, l, ea = 9.81, 1000.0, 1.5, 100.0, 2.0e7
    exact_u = (m * g * l + rho * g * l**2 / 2.0) / ea
    xi = np.array([0.0, 1.0])
    errors_u, errors_end, errors_top = [], [], []
    for n in (4, 8, 16):
        for disc in ("sdsm", "assumed_modes"):
            result = sdsm.run(sdsm.build(rod_car(n, disc)))
            top, end = result.fields(xi)["rope"]["tension"][0]
            u = result.bodies()["car"]["axial"]["displacement"][0]
            if disc == "sdsm":
                assert abs(end - m * g) < 1e-6 * m * g
                assert abs(top - (m + rho * l) * g) < 1e-6 * m * g
                assert abs(u - exact_u) < 1e-9 * exact_u
            else:
                errors_u.append(abs(u - exact_u) / exact_u)
                errors_end.append(abs(end - m * g) / (m * g))
                errors_top.append(abs(top - (m + rho * l) * g) / (m * g))
    # energy (displacement) converges, about as 1/N: 4.7 %, 2.4 %, 1.2 % measured
    assert errors_u[0] > errors_u[1] > errors_u[2]
    assert 1.7 < errors_u[0] / errors_u[1] < 2.3 and 1.7 < errors_u[1] / errors_u[2] < 2.3
    assert errors_u[2] < 0.02
    # the end force at the car stalls: zero for every N (100 % error)
    np.testing.assert_allclose(errors_end, 1.0, atol=1e-9)
    # the force at the top converges slowly (measured 7.5 %, 3.8 %, 1.9 % of m g)
    assert errors_top[2] > 0.01
    assert sdsm.modes(sdsm.build(rod_car(8, "assumed_modes")), count=1).omega[0] > 13.79814101


# --------------------------------------------------------------------------- mine conveyance
def test_mine_conveyance_guide_ropes_are_continuous_stationary_spans():
    """Each guiding rope is split at its shoe into two spans of stationary material whose
    lengths add up to the shaft depth, and whose quasi-static tensions agree at the shoe."""
    doc = sdsm.load_case(CASES / "mine_conveyance.yaml")
    model = sdsm.build(doc)
    assert {"conv.lateral", "conv.rotation"} <= set(model.labels)
    comps = {c.id: c for c, _ in model.components}
    times = np.linspace(*model.t_span, 7)
    for rope in ("guide_a", "guide_b"):
        up, low = comps[f"{rope}_upper"], comps[f"{rope}_lower"]
        for t in times:
            ku, kl = up.kinematics(t), low.kinematics(t)
            assert ku.v == 0.0 and kl.v == 0.0  # stationary material
            assert abs(ku.l + kl.l - 60.0) < 1e-9
            pu, pl = up.tension_coefficients(ku), low.tension_coefficients(kl)
            assert abs((pu[0] + pu[1]) - (pl[0] + pl[1])) < 1e-6 * pu[0]
    # the conveyance rotates in its lowest modes: the shoes at different heights couple it
    shapes = sdsm.modes(model, count=4).shapes
    rot = model.labels.index("conv.rotation")
    assert np.abs(shapes[:, rot]).max() > 1e-3 * np.abs(shapes).max()
