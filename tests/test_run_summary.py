"""The run summary of ``sdsm run`` (sdsm.post.summary): its values against a direct
computation from the Result, the printed line format, and ``--strict`` exiting 6 on a failed
engineering check (safety factor, compression, traction) while a run without it exits 0."""
from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import sdsm
from sdsm.case import case_from_text
from sdsm.cli.app import app
from sdsm.cli.common import summary_text
from sdsm.errors import EngineeringFailure
from sdsm.post.summary import SWAY, car_id, end_anchors, run_summary

CASES = Path(__file__).resolve().parents[1] / "cases"
REL = 1e-12  # the summary and the direct computation take the same recovery, in blocks or not

# the rope hangs from a moving machine room (`top`) and the car's guide shoe runs on a
# support `rail` with its own (larger, faster) motion: the building moves at both rope ends
TWO_ENDS = """\
name: two_ends
components:
  - {id: rope, type: string, length: 30.0, linear_density: 1.0, tension: {type: gravity, end_mass: car}, trials: 8}
  - {id: car, type: point_mass, mass: 500}
  - {id: shoe, type: spring, stiffness: 5000, direction: lateral, ends: [car, rail]}
  - {id: top, type: support}
  - {id: rail, type: support}
laws:
  sway: {type: harmonic, amplitude: 0.01, frequency: 0.5}
  rail_sway: {type: harmonic, amplitude: 0.03, frequency: 1.5}
interfaces:
  - {type: join, points: [rope.start, top]}
  - {type: join, points: [rope.end, car]}
excitations:
  - {type: motion, support: top, direction: lateral, displacement: sway}
  - {type: motion, support: rail, direction: lateral, displacement: rail_sway}
solver: {end_time: 1.0, output_step: 0.01}
"""

PUSHED = """\
name: pushed
laws: {ramp: {type: linear, speed: -1000.0}}
components:
  - {id: rope, type: rod, length: 10.0, linear_density: 1.0, axial_stiffness: 2.0e6, trials: 2}
  - {id: car, type: point_mass, mass: 500}
interfaces:
  - {type: fixed, point: rope.start, directions: [axial]}
  - {type: join, points: [rope.end, car]}
excitations:
  - {type: force, point: car, direction: axial, force: ramp}   # upward, growing 1000 N/s
solver: {end_time: 5.5, output_step: 0.01, method: generalized_alpha, max_step: 0.005}
"""


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def by_quantity(summary, quantity, component, where=None):
    found = [line for line in summary.lines if line.quantity == quantity
             and line.component == component and (where is None or line.where == where)]
    assert len(found) == 1, (quantity, component, where, summary.lines)
    return found[0]


def direct_checks(result, case, rope, car, building):
    """Every summary value of ``rope`` and ``car`` recomputed at once from ``result`` (no
    blocks): ``building(q)`` gives ``(u_start, u_end)`` of the building from the coordinates."""
    summary = run_summary(result, case)
    time = result.time
    grid = np.linspace(0.0, 1.0, case.output.grid.get(rope, case.output.grid_points))
    q, qd, qdd = result.coordinates()
    fields = result.fields(grid, (q, qd, qdd))[rope]
    u0, u1 = building(q)
    rel = np.abs(fields["displacement"] - ((1 - grid) * u0[:, None] + grid * u1[:, None]))
    k, j = np.unravel_index(np.argmax(rel), rel.shape)
    line = by_quantity(summary, SWAY, rope)
    assert line.value == pytest.approx(rel.max(), rel=REL, abs=0.0)
    assert line.time == time[k] and line.units == "m"
    assert line.where == f"x = {grid[j] * fields['length'][k]:.4g} m (xi = {grid[j]:g})"
    assert line.limit is None and line.ok is None
    a = np.abs(result.bodies()[car]["lateral"]["acceleration"])
    line = by_quantity(summary, "peak car acceleration, lateral", car)
    assert line.value == pytest.approx(a.max(), rel=REL, abs=0.0)
    assert line.time == time[np.argmax(a)]
    p = fields["tension"]
    for col, where in ((0, "xi = 0 (start)"), (-1, "xi = 1 (end)")):
        lo = by_quantity(summary, "min end tension", rope, where)
        hi = by_quantity(summary, "max end tension", rope, where)
        assert lo.value == pytest.approx(p[:, col].min(), rel=REL, abs=0.0)
        assert hi.value == pytest.approx(p[:, col].max(), rel=REL, abs=0.0)
        assert (lo.time, hi.time) == (time[np.argmin(p[:, col])], time[np.argmax(p[:, col])])
    low = by_quantity(summary, "min tension along the rope", rope)
    assert low.value == pytest.approx(p.min(), rel=REL, abs=0.0) and low.ok
    return summary, rel, fields


def test_travel_lateral_summary_equals_the_result():
    """The shipped trip, 6 s: the machine room sways, the guides are on `ground`, so the
    building's motion along the rope falls linearly from the sway at x = 0 to 0 at the car."""
    doc = sdsm.load_case(CASES / "travel_lateral.yaml", overrides=["solver.end_time=6"])
    case = doc.case
    assert end_anchors(case, "hoist", "start") == ["top"]
    assert end_anchors(case, "hoist", "end") == ["ground"]
    assert car_id(case, {"car"}) == "car"
    model = sdsm.build(doc)
    result = sdsm.run(model)
    top = model.labels.index("top.lateral")
    summary, rel, fields = direct_checks(
        result, case, "hoist", "car", lambda q: (q[:, top], np.zeros(q.shape[0])))
    # the sway is relative: at x = 0 the rope moves with the machine room, so its relative
    # sway is zero there although its own displacement is the sway itself
    assert np.max(rel[:, 0]) < 1e-12 < 0.05 < np.max(np.abs(fields["displacement"][:, 0]))
    assert [line.quantity for line in summary.lines] == [
        SWAY, "peak car acceleration, lateral"] + [
        "min end tension", "max end tension"] * 2 + [
        "min tension along the rope", "max tension per rope"]  # hoist: a set of 6 ropes
    assert summary.failures == ()


def test_building_moving_at_both_ends_is_interpolated_along_the_rope():
    doc = case_from_text(TWO_ENDS)
    case = doc.case
    assert end_anchors(case, "rope", "end") == ["rail"]
    model = sdsm.build(doc)
    result = sdsm.run(model)
    top, rail = model.labels.index("top.lateral"), model.labels.index("rail.lateral")
    summary, rel, fields = direct_checks(result, case, "rope", "car",
                                         lambda q: (q[:, top], q[:, rail]))
    absolute = np.abs(fields["displacement"]).max()
    assert abs(by_quantity(summary, SWAY, "rope").value - absolute) > 1e-3  # it is relative


def test_car_rule():
    case = case_from_text(TWO_ENDS.replace("id: car,", "id: cabin,").replace(
        "end_mass: car", "end_mass: cabin").replace("[car, rail]", "[cabin, rail]").replace(
        "[rope.end, car]", "[rope.end, cabin]")).case
    assert car_id(case, {"cabin"}) == "cabin"        # the first point mass or rigid body
    assert car_id(case, set()) is None               # without coordinates: no car lines
    case = case_from_text(TWO_ENDS + "results: {ride: {car: car, speed_from: rope}}\n").case
    assert car_id(case, {"car"}) == "car"


# --------------------------------------------------------------------------- the CLI
DEMO = TWO_ENDS.replace("solver: {end_time: 1.0", "solver: {end_time: 0.2") + (
    "results: {safety: {rope: {minimum_breaking_load: 1.0e5, required_factor: 12}}}\n")
LOW_SAFETY = ["--set", "results.safety.rope.required_factor=100"]


def test_safety_factor_below_the_required_one_fails_exit_6_only_with_strict(tmp_path):
    case = tmp_path / "demo.yaml"
    case.write_text(DEMO)
    out = tmp_path / "r.h5"
    plain = invoke("run", case, "-o", out, "--quiet", *LOW_SAFETY)
    assert plain.exit_code == 0, plain.output
    with h5py.File(out) as f:
        sf = f["components/rope/safety_factor"][:]
        k = int(np.argmin(sf))
        assert f["components/rope"].attrs["min_safety_factor"] == sf[k]
        # a 30 m rope of 1 kg/m under a 500 kg car: MBL / P_max = 1e5 / (530 g) = 19.2 < 100
        assert sf[k] == pytest.approx(1.0e5 / (530 * 9.81), rel=2e-3)
        expected = (f"  min safety factor: {sf[k]:.6g} at t = {f['time'][k]:.6g} s, rope: "
                    ">= 100 FAIL")
        tension = f["components/rope/tension"][:]
        i, j = np.unravel_index(np.argmin(tension), tension.shape)
        along = (f"  min tension along the rope: {tension[i, j]:.6g} N at t = "
                 f"{f['time'][i]:.6g} s, rope xi = {f['components/rope/xi'][j]:g}: >= 0 ok")
    lines = plain.stdout.splitlines()
    assert expected in lines and along in lines
    assert sum(line.endswith(" FAIL") for line in lines) == 1
    assert plain.stderr == ""

    strict = invoke("run", case, "-o", out, "--quiet", "--strict", *LOW_SAFETY)
    assert strict.exit_code == EngineeringFailure.exit_code == 6, strict.output
    assert expected in strict.stdout.splitlines()
    assert strict.stderr.splitlines() == [
        f"error: --strict: 1 engineering check failed (safety: {expected.strip()}); the "
        "result is written"]
    with h5py.File(out) as f:
        assert f.attrs["complete"]


def test_a_passing_run_exits_0_with_strict(tmp_path):
    case = tmp_path / "demo.yaml"
    case.write_text(DEMO)
    res = invoke("run", case, "-o", tmp_path / "r.h5", "--quiet", "--strict")
    assert res.exit_code == 0, res.output
    assert "rope: >= 12 ok" in res.stdout and "FAIL" not in res.stdout


def test_plausibility_strict_is_unchanged(tmp_path):
    case = tmp_path / "demo.yaml"
    case.write_text(DEMO.replace("mass: 500", "mass: 1.5"))
    res = invoke("run", case, "-o", tmp_path / "r.h5", "--quiet", "--strict")
    assert res.exit_code == 2 and "far below a typical mass" in res.stderr
    assert not (tmp_path / "r.h5").exists()


def test_compression_fails(tmp_path):
    """An axial rod pushed up by a growing force: the car end goes into compression near
    t = 4.905 s (tests/test_results_run.py derives it), which an axial model carries."""
    case = tmp_path / "pushed.yaml"
    case.write_text(PUSHED)
    out = tmp_path / "p.h5"
    res = invoke("run", case, "-o", out, "--quiet", "--strict")
    assert res.exit_code == 6, res.output
    with h5py.File(out) as f:
        tension = f["components/rope/tension"][:]
        i, j = np.unravel_index(np.argmin(tension), tension.shape)
        assert tension[i, j] < 0 and f["components/rope"].attrs["compression"]
        line = (f"min tension along the rope: {tension[i, j]:.6g} N at t = "
                f"{f['time'][i]:.6g} s, rope xi = {f['components/rope/xi'][j]:g}: >= 0 FAIL")
        acc = np.abs(f["bodies/car/axial/acceleration"][:]
                     + f["bodies/car/axial/nominal_acceleration"][:])
    assert f"  {line}" in res.stdout.splitlines()
    assert res.stderr.strip() == (f"error: --strict: 1 engineering check failed (compression: "
                                  f"{line}); the result is written")
    # the car's axial line: the total acceleration (here no nominal motion), from the file
    k = int(np.argmax(acc))
    assert f"  peak car acceleration, axial: {acc[k]:.6g} m/s^2 at t = " in res.stdout
    assert "lateral" not in res.stdout  # neither a lateral rope nor a lateral car


def test_traction_lost_fails(tmp_path):
    """f alpha = 0.03 pi: the traction elevator's ratio exceeds exp(f alpha) = 1.099 while
    the car accelerates (tests/test_results_run.py)."""
    case = tmp_path / "traction.yaml"
    case.write_text((CASES / "traction_elevator_axial.yaml").read_text())
    out = tmp_path / "t.h5"
    res = invoke("run", case, "-o", out, "--quiet", "--strict", "--set", "solver.end_time=3.0",
                 "--set", "results.traction.0={sheave: traction, wrap_angle: 3.14159, "
                 "friction_factor: 0.03}")
    assert res.exit_code == 6, res.output
    with h5py.File(out) as f:
        a = f["traction/traction"].attrs
        line = (f"  min traction margin: {a['worst_margin']:.6g} at t = {a['worst_time']:.6g} s, "
                "traction: >= 0 FAIL")
    assert line in res.stdout.splitlines()
    assert "traction: min traction margin" in res.stderr
    assert "safety: min safety factor" in res.stderr   # the shipped case's hoist_cw, too


def test_summary_text_format():
    from sdsm.post.summary import SummaryLine

    line = SummaryLine("min safety factor", 10.92019, "1", 2.76, "hoist_cw", limit=12.0,
                       bound=">=", check="safety")
    assert summary_text(line) == "min safety factor: 10.9202 at t = 2.76 s, hoist_cw: >= 12 FAIL"
    line = SummaryLine(SWAY, 0.1234567, "m", 41.0, "hoist", "x = 125 m (xi = 0.5)")
    assert summary_text(line) == ("peak rope sway relative to the building: 0.123457 m at "
                                  "t = 41 s, hoist x = 125 m (xi = 0.5)")
