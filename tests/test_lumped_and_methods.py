"""Lumped springs, dampers and forces against the closed-form step response; explicit and
implicit integrators agree (the implicit ones use the analytic Jacobian)."""
import numpy as np
import pytest

import sdsm

from helpers import hanging_rope

OSCILLATOR = """
name: oscillator
laws: {{step: {{type: constant, value: 1.0}}}}
components:
  - {{id: car, type: point_mass, mass: {m}}}
  - {{id: k, type: spring, stiffness: {k}, direction: lateral, ends: [car, ground]}}
  - {{id: c, type: damper, damping: {c}, direction: lateral, ends: [ground, car]}}
excitations: [{{type: force, point: car, direction: lateral, force: {{terms: [{{law: step, scale: {f}}}]}}}}]
initial: {{type: rest}}
solver: {{end_time: 5.0, output_step: 0.05, method: {method}, rtol: 1.0e-9, atol: 1.0e-11}}
"""


@pytest.mark.parametrize("method", ["DOP853", "Radau"])
def test_damped_oscillator_step_response(method):
    """x(t) = F/k [1 - e^(-zeta w t) (cos wd t + zeta / sqrt(1 - zeta^2) sin wd t)]."""
    m, k, c, f = 200.0, 8.0e3, 160.0, 50.0
    doc = sdsm.case_from_text(OSCILLATOR.format(m=m, k=k, c=c, f=f, method=method))
    result = sdsm.run(sdsm.build(doc))
    body = result.bodies()["car"]["lateral"]
    w = np.sqrt(k / m)
    zeta = c / (2.0 * np.sqrt(k * m))
    wd = w * np.sqrt(1.0 - zeta**2)
    t = result.time
    exact = f / k * (1.0 - np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2)
                                                    * np.sin(wd * t)))
    assert np.abs(body["displacement"] - exact).max() < 1e-7 * f / k
    # the recovered acceleration satisfies the equation of motion
    residual = m * body["acceleration"] + c * body["velocity"] + k * body["displacement"] - f
    assert np.abs(residual).max() < 1e-8 * f
    if method == "Radau":
        assert result.stats["njev"] > 0


def test_explicit_and_implicit_methods_agree_on_a_swaying_rope():
    extra = """
laws: {sway: {type: harmonic, amplitude: 0.05, frequency: 0.3, ramp_time: 2.0}}
excitations: [{type: motion, support: top, direction: lateral, displacement: sway}]
"""
    text = hanging_rope(8).text.replace("  - {type: fixed, point: rope.start}",
                             "  - {type: join, points: [rope.start, top]}").replace(
        "components:\n", "components:\n  - {id: top, type: support}\n") + extra
    runs = {}
    for method in ("DOP853", "Radau", "BDF"):
        doc = sdsm.case_from_text(text, overrides=[
            f"solver.method={method}", "solver.end_time=5.0", "solver.output_step=0.1",
            "solver.rtol=1e-7", "solver.atol=1e-9"])
        result = sdsm.run(sdsm.build(doc))
        runs[method] = result.bodies()["car"]["lateral"]["displacement"]
        top = result.fields(np.array([0.0]))["rope"]["displacement"][:, 0]
        sway = doc.case.laws["sway"]
        assert np.abs(top).max() == pytest.approx(sway.amplitude, rel=0.05)
    scale = np.abs(runs["DOP853"]).max()
    assert scale > 1e-4
    assert np.abs(runs["Radau"] - runs["DOP853"]).max() < 1e-4 * scale
    assert np.abs(runs["BDF"] - runs["DOP853"]).max() < 1e-3 * scale
