"""The verification table: sdsm against the exact solutions of README, The method §7.

``sdsm verify`` prints it (``--markdown`` for the README). Each row is one quantity computed
through the public API from a case written as a user would write it.
"""
from __future__ import annotations

import math

import numpy as np

ROD = dict(length=100.0, rho=1.5, ea=2.0e7, mass=1000.0)
ROPE = dict(length=120.0, rho=1.2, mass=1500.0, spring=2.0e4)
MOVING = dict(A=2.0, f=0.5, l0=10.0, P=1.0e4, rho=1.0, amp=0.01)
GUIDED = dict(mass=8000.0, inertia=2.0e4, rho=4.0, depth=60.0, above=(10.2, 13.8),
              tension=(1.0e5, 1.2e5), offset=(-1.8, 1.8))


def _rod_case(trials: int) -> str:
    p = ROD
    return f"""
name: verify_rod
components:
  - {{id: rope, type: rod, length: {p['length']}, linear_density: {p['rho']}, axial_stiffness: {p['ea']}, trials: {trials}}}
  - {{id: car, type: point_mass, mass: {p['mass']}}}
interfaces: [{{type: fixed, point: rope.start}}, {{type: join, points: [rope.end, car]}}]
solver: {{end_time: 1.0, output_step: 0.1}}
"""


def _rope_case(trials: int) -> str:
    p = ROPE
    return f"""
name: verify_rope
components:
  - {{id: rope, type: string, length: {p['length']}, linear_density: {p['rho']}, tension: {{type: gravity, end_mass: car}}, trials: {trials}}}
  - {{id: car, type: point_mass, mass: {p['mass']}}}
  - {{id: shoe, type: spring, stiffness: {p['spring']}, direction: lateral, ends: [car, ground]}}
interfaces: [{{type: fixed, point: rope.start}}, {{type: join, points: [rope.end, car]}}]
solver: {{end_time: 1.0, output_step: 0.1}}
"""


def _moving_case(trials: int) -> str:
    p = MOVING
    return f"""
name: verify_moving
laws:
  h1: {{type: harmonic, amplitude: {-2 * p['A']}, frequency: {p['f']}, phase: {math.pi / 2}}}
  h2: {{type: harmonic, amplitude: {p['A'] / 2}, frequency: {2 * p['f']}, phase: {math.pi / 2}}}
components:
  - {{id: s, type: string, length: {{offset: {p['l0'] + 1.5 * p['A']}, terms: [{{law: h1}}, {{law: h2}}]}}, linear_density: {p['rho']}, tension: {{type: constant, value: {p['P']}}}, trials: {trials}}}
interfaces: [{{type: fixed, point: s.start}}, {{type: fixed, point: s.end}}]
initial: {{type: coordinates, internal: {{s: [{p['amp']}]}}}}
solver: {{end_time: 1.0, output_step: 0.5, rtol: 1.0e-11, atol: 1.0e-13}}
"""


def _guided_case(trials: int) -> str:
    """A conveyance joined rigidly to two guide ropes of different tensions (stationary
    material, each split at its guide point, the spans' ends joined to each other and the
    upper one to the conveyance), no gravity in the tensions (constant)."""
    p = GUIDED
    lines = [f"  - {{id: conv, type: rigid_body, mass: {p['mass']}, inertia: {p['inertia']}, "
             f"points: {{a: [-0.9, {p['offset'][0]}], b: [0.9, {p['offset'][1]}]}}}}"]
    joins = []
    for g, tension, above in zip("ab", p["tension"], p["above"]):
        for span, length, orientation in ((f"{g}_up", above, "down"),
                                          (f"{g}_lo", p["depth"] - above, "up")):
            lines.append(f"  - {{id: {span}, type: string, length: {length}, material_speed: "
                         f"zero, linear_density: {p['rho']}, tension: {{type: constant, value: "
                         f"{tension}}}, orientation: {orientation}, trials: {trials}}}")
            joins.append(f"{{type: fixed, point: {span}.start}}")
        joins += [f"{{type: join, points: [{g}_up.end, {g}_lo.end]}}",
                  f"{{type: join, points: [{g}_up.end, conv.{g}]}}"]
    return ("name: verify_guided\ncomponents:\n" + "\n".join(lines) + "\ninterfaces: ["
            + ", ".join(joins) + "]\nsolver: {end_time: 1.0, output_step: 0.1}\n")


def _travel(t: float):
    A, w = MOVING["A"], 2.0 * math.pi * MOVING["f"]
    return A * (1.0 - math.cos(w * t)) ** 2, 2.0 * A * w * (1.0 - math.cos(w * t)) * math.sin(w * t)


def rows(trials: int = 10) -> list[tuple[str, float, float]]:
    """``(quantity, exact, sdsm)`` rows."""
    import sdsm
    from sdsm.reference import (GuideRope, guided_conveyance_frequencies, hanging_rod_static,
                                hanging_rope_frequencies, moving_string_displacement,
                                rod_end_mass_frequencies)
    from sdsm.solve.integrate import initial_state
    from sdsm.solve.result import Result

    out = []
    model = sdsm.build(sdsm.case_from_text(_rod_case(trials)))
    exact = rod_end_mass_frequencies(ROD["length"], ROD["rho"], ROD["ea"], ROD["mass"], 3)
    for k, (e, s) in enumerate(zip(exact, sdsm.modes(model, count=3).omega), 1):
        out.append((f"rod + car, axial omega_{k} [rad/s] (§7.1)", e, s))
    z0, zd0 = initial_state(model)
    fields = Result(model, np.array([0.0]), z0[None], zd0[None]).fields(np.array([0.0, 1.0]))
    u, force = hanging_rod_static(np.array([0.0, ROD["length"]]), length=ROD["length"],
                                  linear_density=ROD["rho"], axial_stiffness=ROD["ea"],
                                  mass=ROD["mass"], gravity=9.81)
    out.append(("rod + car, static stretch at the car [m]", u[1],
                fields["rope"]["displacement"][0, 1]))
    out.append(("rod + car, static tension at the top [N]", force[0],
                fields["rope"]["tension"][0, 0]))
    model = sdsm.build(sdsm.case_from_text(_rope_case(trials)))
    exact = hanging_rope_frequencies(ROPE["length"], ROPE["rho"], ROPE["mass"], ROPE["spring"],
                                     9.81, 6)
    for k, (e, s) in enumerate(zip(exact, sdsm.modes(model, count=6).omega), 1):
        out.append((f"hanging rope + car + guide spring, lateral omega_{k} [rad/s] (§7.2)", e, s))
    p = GUIDED
    guides = [GuideRope(e, a, p["depth"] - a, t, p["rho"])
              for e, a, t in zip(p["offset"], p["above"], p["tension"])]
    exact = guided_conveyance_frequencies(mass=p["mass"], inertia=p["inertia"], guides=guides,
                                          count=2, omega_max=5.0)
    model = sdsm.build(sdsm.case_from_text(_guided_case(trials)))
    for k, (e, s) in enumerate(zip(exact, sdsm.modes(model, count=2).omega), 1):
        out.append((f"conveyance on two guide ropes (T_B = 1.2 T_A), omega_{k} [rad/s] (§7.6)",
                    e, s))
    result = sdsm.run(sdsm.build(sdsm.case_from_text(_moving_case(trials))))
    f = result.fields(np.array([0.5]))["s"]
    x = 0.5 * f["length"][-1]
    exact = moving_string_displacement(
        np.array([x]), result.time[-1], initial_length=MOVING["l0"],
        wave_speed=math.sqrt(MOVING["P"] / MOVING["rho"]), travel=_travel,
        initial_shape=lambda s: MOVING["amp"] * np.sin(np.pi * s / MOVING["l0"]))[0]
    out.append(("moving string, w(l/2, t = 1 s) [m] (§7.4, 10 wave transits)", exact,
                f["displacement"][-1, 0]))
    return out


def table(trials: int = 10, markdown: bool = False) -> str:
    lines = []
    if markdown:
        lines += [f"| quantity ({trials} internal terms) | exact | sdsm | relative error |",
                  "|---|---|---|---|"]
    for name, exact, got in rows(trials):
        err = abs(got - exact) / abs(exact)
        if markdown:
            lines.append(f"| {name} | {exact:.10g} | {got:.10g} | {err:.1e} |")
        else:
            lines.append(f"{name:72s} {exact:18.10g} {got:18.10g} {err:9.1e}")
    return "\n".join(lines)
