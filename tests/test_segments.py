"""The integrator restarts at every law breakpoint (where a law's jerk jumps), so no step
straddles the start of a trip and no motion leaks into the output before it."""
from pathlib import Path

import numpy as np

import sdsm

CASES = Path(__file__).resolve().parents[1] / "cases"


def test_no_motion_before_departure_at_loose_tolerance():
    doc = sdsm.load_case(CASES / "travel_axial.yaml",
                         overrides=["solver.atol=1e-6", "solver.end_time=8"])
    model = sdsm.build(doc)
    departure = model.meta.breakpoints[0]
    result = sdsm.run(model)
    assert result.stats["segments"] == len(model.meta.breakpoints) + 1 >= 3
    comp = model.components[0][0].id
    tension = result.fields(np.array([0.0]))[comp]["tension"][:, 0]
    before = result.time < departure
    # before the restart at departure this reached 12 N at atol 1e-6
    assert np.abs(tension[before] - tension[0]).max() < 1e-6
    assert np.abs(tension[~before] - tension[0]).max() > 10.0


def test_overflowing_law_values_are_physics_errors_not_crashes():
    """Found by the fuzz test: a ramp time of 1e308 s used to raise OverflowError."""
    from helpers import hanging_rope
    text = hanging_rope(4).text + (
        "laws: {sway: {type: harmonic, amplitude: 0.01, frequency: 0.5, ramp_time: 1.0e308}}\n"
        "excitations: [{type: force, point: car, direction: lateral, force: sway}]\n")
    result = sdsm.run(sdsm.build(sdsm.case_from_text(text)))
    assert np.all(np.isfinite(result.z))
