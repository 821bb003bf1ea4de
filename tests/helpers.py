"""Small case builders shared by the physics tests (cases as YAML text, as a user writes them)."""
from __future__ import annotations

import math

from sdsm.case import case_from_text


def rod_with_car(trials: int, *, length=100.0, rho=1.5, ea=2.0e7, mass=1000.0, curvature=True,
                 extra=""):
    """A rod fixed at the top with a car (point mass) at its end, axial."""
    return case_from_text(f"""
name: rod_car
components:
  - {{id: rope, type: rod, length: {length}, linear_density: {rho}, axial_stiffness: {ea}, trials: {trials}, curvature_terms: {str(curvature).lower()}}}
  - {{id: car, type: point_mass, mass: {mass}}}
interfaces:
  - {{type: fixed, point: rope.start}}
  - {{type: join, points: [rope.end, car]}}
solver: {{end_time: 1.0, output_step: 0.01}}
{extra}
""")


def hanging_rope(trials: int, *, length=120.0, rho=1.2, mass=1500.0, spring=2.0e4, extra=""):
    """A string hanging from a fixed top, tension from gravity, car at its end on a lateral
    guide spring."""
    return case_from_text(f"""
name: hanging
components:
  - {{id: rope, type: string, length: {length}, linear_density: {rho}, tension: {{type: gravity, end_mass: car}}, trials: {trials}}}
  - {{id: car, type: point_mass, mass: {mass}}}
  - {{id: shoe, type: spring, stiffness: {spring}, direction: lateral, ends: [car, ground]}}
interfaces:
  - {{type: fixed, point: rope.start}}
  - {{type: join, points: [rope.end, car]}}
solver: {{end_time: 1.0, output_step: 0.01}}
modes: {{count: 6}}
{extra}
""")


# The moving string of README, The method §7.4: l(t) = l0 + S(t), S(t) = A (1 - cos w t)^2, which starts
# from rest with zero acceleration (so the exact solution is smooth: S''(0) = 0 keeps the
# corner at x = 0, t = 0 compatible with a sine initial shape).
MOVING = dict(A=2.0, f=0.5, l0=10.0, P=1.0e4, rho=1.0, amp=0.01)


def moving_travel(t: float):
    A, w = MOVING["A"], 2.0 * math.pi * MOVING["f"]
    return A * (1.0 - math.cos(w * t)) ** 2, 2.0 * A * w * (1.0 - math.cos(w * t)) * math.sin(w * t)


def moving_string(trials: int, *, end_time=1.0, output_step=0.25, curvature_note=""):
    """Constant-tension string, both ends fixed laterally, far end attached to the material
    (material speed = dl/dt), S(t) = A(1 - cos wt)^2 = A (3/2 - 2 cos wt + cos(2wt)/2)."""
    A, f, l0, P, rho, amp = (MOVING[k] for k in ("A", "f", "l0", "P", "rho", "amp"))
    return case_from_text(f"""
name: moving_string
laws:
  h1: {{type: harmonic, amplitude: {-2 * A}, frequency: {f}, phase: {math.pi / 2}}}
  h2: {{type: harmonic, amplitude: {A / 2}, frequency: {2 * f}, phase: {math.pi / 2}}}
components:
  - id: s
    type: string
    length: {{offset: {l0 + 1.5 * A}, terms: [{{law: h1}}, {{law: h2}}]}}
    linear_density: {rho}
    tension: {{type: constant, value: {P}}}
    trials: {trials}
interfaces:
  - {{type: fixed, point: s.start}}
  - {{type: fixed, point: s.end}}
initial: {{type: coordinates, internal: {{s: [{amp}]}}}}
solver: {{end_time: {end_time}, output_step: {output_step}, rtol: 1.0e-11, atol: 1.0e-13}}
""")


# the tensioned beam of the beam tests and benchmark (h)
L, RHO, EI, P, Q = 10.0, 2.0, 2.0e5, 2.0e4, 100.0  # k l = sqrt(P/EI) l = 3.16

END_CONDITIONS = {
    "pinned": ["{type: fixed, point: b.start}", "{type: fixed, point: b.end}"],
    "clamped": ["{type: fixed, point: b.start}", "{type: fixed_slope, point: b.start}",
                "{type: fixed, point: b.end}", "{type: fixed_slope, point: b.end}"],
}


def beam(trials=10, *, ends="clamped", ei=EI, tension=P, load=0.0, curvature=True, extra="",
         discretization="sdsm"):
    """A tensioned beam of constant length between two supports, as a user writes it (the
    clamped beam under a uniform load is the static reference problem of the beam tests and
    of benchmark (h))."""
    t = f", tension: {{type: constant, value: {tension}}}" if tension else ""
    interfaces = "\n".join(f"  - {c}" for c in END_CONDITIONS[ends])
    return case_from_text(f"""
name: beam
components:
  - {{id: b, type: beam, length: {L}, linear_density: {RHO}, bending_stiffness: {ei}{t}, lateral_load: {load}, trials: {trials}, curvature_terms: {str(curvature).lower()}, discretization: {discretization}}}
interfaces:
{interfaces}
solver: {{end_time: 1.0, output_step: 0.01}}
modes: {{count: 6}}
{extra}
""")


# A car travelling down on a hoist rope (time-varying length and tension): lateral string and
# car on a guide spring and damper, excited through the rope's top; ``solver`` is the case's
# solver line.
TRAVEL_ROPE = """
name: travel
laws:
  travel: {{type: jerk_limited, distance: 8, max_speed: 2, max_acceleration: 1, max_jerk: 2, start_time: 0.2}}
  sway: {{type: harmonic, amplitude: 0.02, frequency: 0.7, ramp_time: 0.5}}
components:
  - {{id: rope, type: string, length: {{offset: 10, terms: [{{law: travel}}]}}, linear_density: 1.5, tension: {{type: gravity, end_mass: car}}, trials: 4}}
  - {{id: car, type: point_mass, mass: 800}}
  - {{id: top, type: support}}
  - {{id: shoe, type: spring, stiffness: 2.0e4, direction: lateral, ends: [car, ground]}}
  - {{id: dash, type: damper, damping: 300, direction: lateral, ends: [car, ground]}}
interfaces:
  - {{type: join, points: [rope.start, top]}}
  - {{type: join, points: [rope.end, car]}}
excitations:
  - {{type: motion, support: top, direction: lateral, displacement: sway}}
{solver}
output: {{grid_points: 11}}
"""


def alpha(model, times, rho=0.9, max_step=None, *, implementation=None, y0=None, loop=None):
    """``(z, z', counts)`` of ``generalized_alpha`` on the output ``times`` through the
    integrator contract (:func:`sdsm.solve.integrators.create`, ``implementation``
    ``"reference"``, ``"variant"`` or None for the registry's rule) and the run's loop
    (:func:`sdsm.solve.integrate.advance`); ``loop`` (a ``SimpleNamespace`` with ``counts``,
    ``y``, ``end`` and ``k``) keeps what was filled when the run fails."""
    from types import SimpleNamespace

    import numpy as np

    from sdsm.solve import integrators
    from sdsm.solve.integrate import advance, initial_state

    n = model.n
    times = np.asarray(times, dtype=float)
    settings = SimpleNamespace(method="generalized_alpha", spectral_radius=rho,
                               max_step=max_step, rtol=1e-3, atol=1e-6)
    y0 = np.concatenate(initial_state(model)) if y0 is None else np.asarray(y0, dtype=float)
    if loop is None:
        loop = SimpleNamespace()
    loop.counts, loop.y = dict(nfev=0, njev=0, nlu=0, steps=0), np.empty((times.size, 2 * n))
    loop.end, loop.k = times.size, 1
    loop.y[0] = y0[: 2 * n]
    integrator = integrators.create(model, settings, times[0], y0, times[-1], grid=times,
                                    implementation=implementation)
    advance(integrator, times, loop, "generalized_alpha", None, lambda: False)
    return loop.y[:, :n], loop.y[:, n:], dict(loop.counts)
