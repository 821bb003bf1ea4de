"""``sdsm.solve.modal.frequency_map``: frequencies of the frozen configuration along a trip
(issue 3, kept beside the rigid-body tests)."""
from pathlib import Path

import numpy as np

import sdsm
from sdsm.solve.modal import frequency_map

ROOT = Path(__file__).resolve().parents[1]


def test_first_frequency_falls_as_the_rope_pays_out_and_equals_modes():
    model = sdsm.build(sdsm.load_case(ROOT / "cases" / "travel_lateral.yaml"))
    times = np.linspace(4.5, 57.0, 8)  # the car travels down: the rope lengthens throughout
    omega = frequency_map(model, times, count=3)
    assert omega.shape == (8, 3)
    assert np.all(np.diff(omega[:, 0]) < 0)
    assert omega[0, 0] > 2.0 * omega[-1, 0]
    for t, row in zip(times, omega):
        np.testing.assert_array_equal(row, sdsm.modes(model, at=t, count=3).omega)
    # at the bottom the lowest mode is the long rope's (about 0.19 Hz, see the case notes)
    assert 0.15 < omega[-1, 0] / (2 * np.pi) < 0.25
    # the default count is the case's
    assert frequency_map(model, [10.0]).shape == (1, model.meta.modes.count)
