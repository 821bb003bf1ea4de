"""Planar bodies from case files (sdsm.assembly.planar): the pendulum case through `sdsm run`'s
path to the result file, and its bad input as one-line errors naming the key path.

The physics of the full pendulum case (two periods against the exact large swing) is in
tests/test_cases.py; here a shortened run (end_time 0.5 s) checks the file layout.
"""
from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

import sdsm
from sdsm.digest import verify
from sdsm.errors import CaseError

from test_cli import assert_one_line_error, assert_only, invoke

CASE = Path(__file__).resolve().parents[1] / "cases" / "pendulum_90deg.yaml"


def _text(**changes) -> str:
    text = CASE.read_text(encoding="utf-8")
    for old, new in changes.values():
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    return text


def test_the_pendulum_case_writes_the_usual_layout(tmp_path):
    """`sdsm run`'s path (sdsm.run_case): bodies/<id>/{x,y,rotation} with units, /mechanism
    (joint force, residual, energy), the solver statistics of the DAE path; the file verifies
    (`sdsm check`) and its numbers are the run's: the pivot force balances the bar
    (m a = m g + F), the energy is conserved."""
    doc = sdsm.load_case(CASE, overrides=["solver.end_time=0.5"])
    path, result = sdsm.run_case(doc, tmp_path / "p.h5", handle_signals=False)
    bar = doc.case.components[0]
    with h5py.File(path, "r") as f:
        assert f.attrs["complete"] and verify(f) == ""
        assert f.attrs["solver_method"] == "dae_RK45" and f.attrs["solver_rank"] == 2
        assert f.attrs["solver_residual_max"] < 1e-9
        units = {name: f[name].attrs["units"] for name in (
            "bodies/bar/x/position", "bodies/bar/y/acceleration", "bodies/bar/rotation/angle",
            "bodies/bar/rotation/velocity", "mechanism/joints/pin/force", "mechanism/residual",
            "mechanism/energy")}
        assert units == {"bodies/bar/x/position": "m", "bodies/bar/y/acceleration": "m/s^2",
                         "bodies/bar/rotation/angle": "rad",
                         "bodies/bar/rotation/velocity": "rad/s",
                         "mechanism/joints/pin/force": "N", "mechanism/residual": "m",
                         "mechanism/energy": "J"}
        time = f["time"][()]
        np.testing.assert_array_equal(f["bodies/bar/rotation/angle"][()], result.q[:, 2])
        force = f["mechanism/joints/pin/force"][()]
        acc = np.column_stack([f["bodies/bar/x/acceleration"][()],
                               f["bodies/bar/y/acceleration"][()]])
        energy = f["mechanism/energy"][()]
    assert time[-1] == pytest.approx(0.5) and force.shape == (time.size, 2)
    weight = np.array([0.0, -bar.mass * doc.case.gravity])
    np.testing.assert_allclose(bar.mass * acc, weight + force, rtol=0, atol=1e-8)
    assert np.abs(energy - energy[0]).max() < 1e-9 * bar.mass * doc.case.gravity


@pytest.mark.parametrize("command", ["validate", "run"])
def test_joints_not_met_at_the_start_are_named_with_their_residual(tmp_path, command):
    """`sdsm validate` and `sdsm run`: exit 2, one line naming the file, the joint's line and
    key path and its residual; nothing written."""
    case = tmp_path / "p.yaml"
    case.write_text(_text(pos=("position: [0.5, 0.0]", "position: [0.5, 0.03]")),
                    encoding="utf-8")
    res = invoke(command, case)
    assert_one_line_error(res, 2, "p.yaml:", ": interfaces.pin: ",
                          "cannot be satisfied at the start", "(residual 0.03 m)")
    assert_only(tmp_path, "p.yaml")


@pytest.mark.parametrize("old, new, expected", [
    ("method: dae_RK45", "method: DOP853", "solver.method: planar bodies need dae_RK45"),
    ("points: [bar.pivot, ground]", "points: [bar.hinge, ground]",
     "interfaces.pin.points[0]: unknown point 'bar.hinge': planar body 'bar' has no point "
     "'hinge' (known points: pivot)"),
    ("    at: [0.0, 0.0]             # m\n", "",
     "interfaces.pin.at: required with `ground`: the ground point [x, y] [m]"),
])
def test_bad_planar_input_is_one_line_naming_the_key(old, new, expected):
    with pytest.raises(CaseError) as err:
        sdsm.case_from_text(_text(x=(old, new)), name="p.yaml")
    msg = str(err.value)
    assert "\n" not in msg.strip() and expected in msg, msg


FOLD = """\
name: fold
description: two-crank parallelogram released at 30 degrees, falling through the aligned position
gravity: 9.81
components:
  - {type: planar_body, id: crank0, mass: 1.0, inertia: 0.013333333333333334,
     position: [0.17320508075688773, 0.1], angle: 0.5235987755982988,
     points: {base: [-0.2, 0.0], tip: [0.2, 0.0]}}
  - {type: planar_body, id: crank1, mass: 1.5, inertia: 0.02,
     position: [0.7732050807568877, 0.1], angle: 0.5235987755982988,
     points: {base: [-0.2, 0.0], tip: [0.2, 0.0]}}
  - {type: planar_body, id: coupler, mass: 3.0, inertia: 0.36,
     position: [0.6464101615137755, 0.2], points: {p0: [-0.3, 0.0], p1: [0.3, 0.0]}}
interfaces:
  - {type: revolute, id: ground0, points: [crank0.base, ground], at: [0.0, 0.0]}
  - {type: revolute, id: ground1, points: [crank1.base, ground], at: [0.6, 0.0]}
  - {type: revolute, id: pin0, points: [crank0.tip, coupler.p0]}
  - {type: revolute, id: pin1, points: [crank1.tip, coupler.p1]}
solver: {method: dae_RK45, end_time: 1.0, output_step: 0.01, rtol: 1.0e-8, atol: 1.0e-10}
"""


def test_a_singular_configuration_stops_sdsm_run_with_the_time_and_the_bodies(tmp_path):
    """The two-crank parallelogram (cranks 0.4 m, ground pivots 0.6 m apart) released at 30
    degrees: `sdsm run` exits 3 with one line giving the time of the aligned position (the
    crank angle's Lagrange equation, tests/test_dae.py, to 1e-4 s) and the bodies; the result
    up to it is kept, complete = false."""
    from test_dae import _lagrange

    case = tmp_path / "fold.yaml"
    case.write_text(FOLD, encoding="utf-8")
    out = tmp_path / "fold.h5"
    res = invoke("run", case, "-o", out)
    assert res.exit_code == 3, res.output
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and "singular configuration at t = " in lines[0], res.stderr
    assert "bodies coupler, crank0, crank1" in lines[0]
    t_stop = float(lines[0].split("t = ", 1)[1].split(" s", 1)[0])
    times = np.linspace(0.0, 0.5, 10001)
    phi, _ = _lagrange(0.4, (1.0, 1.5), 3.0, np.pi / 6, times)
    assert abs(t_stop - times[np.nonzero(phi < 0)[0][0]]) < 1e-4
    with h5py.File(out, "r") as f:
        assert not f.attrs["complete"] and f.attrs["outcome"] == "failed"
        assert verify(f) == "" and f["time"][-1] < t_stop


def test_a_stop_request_ends_the_run_with_the_result_so_far(tmp_path):
    """A stop between two steps (SIGTERM in `sdsm run`): Interrupted with the result so far,
    written complete = false, and no checkpoint (a dae_RK45 run keeps none)."""
    from sdsm.errors import Interrupted

    doc = sdsm.load_case(CASE, overrides=["solver.end_time=0.5"])
    calls = iter(range(30))
    with pytest.raises(Interrupted) as err:
        sdsm.run(sdsm.build(doc), stop=lambda: next(calls, None) is None)
    exc = err.value
    assert "\n" not in str(exc) and "keeps no checkpoint" in str(exc)
    assert exc.checkpoint is None and 0.0 < exc.time < 0.5
    partial = exc.partial
    assert partial.stats["outcome"] == "interrupted" and partial.time[-1] <= exc.time
    path = sdsm.write(partial, doc, tmp_path / "p.h5")
    with h5py.File(path, "r") as f:
        assert not f.attrs["complete"] and verify(f) == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.h5"]
