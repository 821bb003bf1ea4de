"""The wire bending stress at a beam rope's terminations in the result file (GitHub issue 13,
item 5): sigma_b = E_w (delta / 2) M / EI at both ends, against the exact clamped tensioned
beam, with its rainflow tables."""
import h5py
import numpy as np

import sdsm
from sdsm.case import case_from_text
from sdsm.post.rainflow import rainflow
from sdsm.reference.exact import tensioned_clamped_beam_static

L, EI, P, Q, DELTA, EW = 20.0, 1.0e3, 2.5e7, 50.0, 0.8e-3, 1.96e11  # kappa l = 3162

CASE = f"""
name: hitch_stress
laws:
  shake: {{type: harmonic, amplitude: 0.002, frequency: 3.0, ramp_time: 0.2}}
components:
  - {{id: rope, type: beam, length: {L}, linear_density: 1.0, bending_stiffness: {EI}, tension: {{type: constant, value: {P}}}, lateral_load: {Q}, trials: 4, boundary_layer: {{rates: 1}}, termination: {{wire_diameter: {DELTA}}}}}
  - {{id: top, type: support}}
interfaces:
  - {{type: fixed, point: rope.start}}
  - {{type: fixed_slope, point: rope.start}}
  - {{type: join, points: [rope.end, top]}}
  - {{type: fixed_slope, point: rope.end}}
excitations:
  - {{type: motion, support: top, direction: lateral, displacement: shake}}
solver: {{end_time: 0.6, output_step: 0.02, method: generalized_alpha, max_step: 2.5e-4}}
"""


def test_termination_bending_stress_and_rainflow(tmp_path):
    """At t = 0 (static equilibrium under the load, before the ramp moves the end) the stress
    at both ends is the exact end moment's to 1e-3 (measured 1e-8); over the run the written
    stress is E_w (delta / 2) M / EI of the written end moments (the reactions at the slope
    coordinates), which the moment field at the ends matches to 2e-4 (measured 6e-5, the
    time-step error), and each end's rainflow table is that of its history (largest range =
    max - min)."""
    doc = case_from_text(CASE)
    path = sdsm.write(sdsm.run(sdsm.build(doc)), doc, tmp_path / "hitch.h5")
    exact = tensioned_clamped_beam_static(np.array([0.0]), length=L, bending_stiffness=EI,
                                          tension=P, load=Q)["bending_moment"][0]
    with h5py.File(path) as f:
        g = f["components/rope/termination"]
        moment = f["components/rope/bending_moment"][:]
        xi = f["components/rope/xi"][:]
        assert xi[0] == 0.0 and xi[-1] == 1.0
        for name, col in (("start", 0), ("end", -1)):
            sigma = g[f"bending_stress_{name}"][:]
            assert g[f"bending_stress_{name}"].attrs["units"] == "Pa"
            assert abs(sigma[0] / (EW * DELTA / 2 * exact / EI) - 1.0) < 1e-3
            reaction = f[f"components/rope/end_moment_{name}"][:]
            assert f[f"components/rope/end_moment_{name}"].attrs["units"] == "N*m"
            assert np.allclose(sigma, EW * DELTA / 2 * reaction / EI, rtol=1e-12)
            # the layer is in the span (constant kappa l): the moment field at the end, an
            # independent recovery, agrees with the reaction over the whole run
            assert np.abs(moment[:, col] - reaction).max() < 2e-4 * np.abs(reaction).max()
            table = rainflow(sigma)
            assert np.array_equal(g[f"rainflow_{name}/range"][:], table[:, 0])
            assert np.isclose(table[:, 0].max(), np.ptp(sigma), rtol=1e-12)
            assert np.ptp(sigma) > 0.01 * abs(sigma[0])  # the end motion bends the rope
