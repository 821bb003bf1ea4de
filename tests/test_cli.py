"""The ``sdsm`` command line: commands, one-line errors, exit codes, nothing left behind."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import sdsm
from sdsm.case import case_json_schema
from sdsm.cli.app import app

DEMO = """\
name: demo
components:
  - {id: rope, type: string, length: 30.0, linear_density: 1.0, tension: {type: gravity, end_mass: car}, trials: 8}
  - {id: car, type: point_mass, mass: 500}
  - {id: shoe, type: spring, stiffness: 5000, direction: lateral, ends: [car, ground]}
  - {id: top, type: support}
laws: {sway: {type: harmonic, amplitude: 0.01, frequency: 0.5}}
interfaces:
  - {type: join, points: [rope.start, top]}
  - {type: join, points: [rope.end, car]}
excitations: [{type: motion, support: top, direction: lateral, displacement: sway}]
solver: {end_time: 2.0, output_step: 0.01}
"""
ROPE_TENSION = "tension: {type: gravity, end_mass: car}"
SHORT = ["--set", "solver.end_time=0.2"]


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def write_case(directory: Path, text: str = DEMO, name: str = "case.yaml") -> Path:
    path = directory / name
    path.write_text(text, encoding="utf-8")
    return path


def assert_one_line_error(res, code: int, *fragments: str) -> str:
    """Exit ``code``, exactly one line ``error: ...`` on stderr containing ``fragments``, nothing
    on stdout, no traceback."""
    assert res.exit_code == code, (res.exit_code, res.stdout, res.stderr)
    lines = res.stderr.splitlines()
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith("error: "), lines[0]
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
    assert "Traceback" not in res.stderr + res.stdout
    assert res.stdout == ""
    return lines[0]


def assert_only(directory: Path, *names: str) -> None:
    """No result, temporary or probe file left: the directory holds only ``names``."""
    assert sorted(p.name for p in directory.rglob("*")) == sorted(names)


# --------------------------------------------------------------------------- basics
def test_help_and_version():
    res = invoke("--help")
    assert res.exit_code == 0
    for command in ("run", "validate", "modes", "schema"):
        assert command in res.stdout
    res = invoke("--version")
    assert res.exit_code == 0 and res.stdout.strip() == f"sdsm {sdsm.__version__}"
    assert invoke("run", "--help").exit_code == 0


def test_entry_point_subprocess(tmp_path):
    """The installed ``sdsm`` script (or ``python -m sdsm.cli.app``): real exit codes, real
    streams."""
    exe = shutil.which("sdsm")
    cmd = [exe] if exe else [sys.executable, "-m", "sdsm.cli.app"]
    res = subprocess.run(cmd + ["--help"], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0 and "validate" in res.stdout
    res = subprocess.run([sys.executable, "-m", "sdsm.cli.app", "--version"],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0 and sdsm.__version__ in res.stdout
    case = write_case(tmp_path, DEMO + "bogus: 1\n")
    res = subprocess.run(cmd + ["run", str(case), "-o", str(tmp_path / "x.h5")],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == [
        f"error: {case}:13: unknown key 'bogus' (expected one of: schema_version, name, "
        "description, gravity, laws, components, interfaces, excitations, actuators, initial, "
        "solver, output, modes, results)"]
    assert_only(tmp_path, "case.yaml")


def test_run_prints_one_summary_line(tmp_path):
    case = write_case(tmp_path)
    out = tmp_path / "r.h5"
    res = invoke("run", case, "-o", out, *SHORT, "--quiet")
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    # the run line, one indented line per engineering result of the file (here none: the
    # rope's tensions are lines of the run summary), then the run summary (sdsm.post.summary;
    # values in tests/test_run_summary.py)
    assert res.stderr == ""
    assert [line.split(":")[0] for line in lines[1:]] == [
        "  peak rope sway relative to the building", "  peak car acceleration, lateral",
        "  min end tension", "  max end tension", "  min end tension", "  max end tension",
        "  min tension along the rope"]
    assert lines[-1].endswith(": >= 0 ok")
    assert lines[0].startswith(f"{out}: 11 coordinates, 0.2 s simulated in ")
    assert "function evaluations (DOP853)" in lines[0]
    assert_only(tmp_path, "case.yaml", "r.h5")


def test_run_default_output_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_case(tmp_path)
    res = invoke("run", "case.yaml", *SHORT)
    assert res.exit_code == 0, res.output
    assert res.stdout.startswith("outputs/demo.h5: ")
    assert (tmp_path / "outputs" / "demo.h5").is_file()


# --------------------------------------------------------------------------- bad input
def test_unknown_key(tmp_path):
    case = write_case(tmp_path, DEMO + "bogus: 1\n")
    res = invoke("run", case, "-o", tmp_path / "x.h5")
    assert_one_line_error(res, 2, f"{case}:13: unknown key 'bogus'")
    assert_only(tmp_path, "case.yaml")


@pytest.mark.parametrize("where", ["under_a_file", "missing_dir", "absolute_missing"])
def test_unwritable_output(tmp_path, where, monkeypatch):
    case = write_case(tmp_path)
    called = []
    monkeypatch.setattr("sdsm.solve.integrate.run", lambda *a, **k: called.append(1))
    if where == "under_a_file":
        (tmp_path / "afile").write_text("not a directory")
        out = tmp_path / "afile" / "x.h5"
        names = ("case.yaml", "afile")
        fragment = "is not a directory"
    elif where == "missing_dir":
        out = tmp_path / "nope" / "x.h5"
        names = ("case.yaml",)
        fragment = "does not exist"
    else:
        out = Path("/nonexistent_dir_sdsm_test/x.h5")
        names = ("case.yaml",)
        fragment = "directory /nonexistent_dir_sdsm_test does not exist"
    res = invoke("run", case, "-o", out)
    assert_one_line_error(res, 4, f"cannot write result to {out}", fragment)
    assert called == []  # checked before integrating
    assert_only(tmp_path, *names)
    assert not Path("/nonexistent_dir_sdsm_test").exists()


def test_slack_string(tmp_path):
    text = DEMO.replace(ROPE_TENSION,
                        "orientation: up, tension: {type: gravity, end_mass: 0, end_force: 0}")
    case = write_case(tmp_path, text)
    res = invoke("run", case, "-o", tmp_path / "x.h5")
    assert_one_line_error(
        res, 3, "component rope: tension falls to -294.3 N at x = 0 (start) at t = 0 s",
        "slack")
    assert_only(tmp_path, "case.yaml")


def test_length_reaches_zero(tmp_path):
    text = DEMO.replace("length: 30.0", "length: {offset: 5, terms: [{law: down}]}").replace(
        "laws: {", "laws: {down: {type: linear, speed: -5}, ")
    case = write_case(tmp_path, text)
    res = invoke("run", case, "-o", tmp_path / "x.h5", "--set", "solver.end_time=10",
                 "--set", "solver.output_step=0.25")
    assert_one_line_error(res, 3, "component rope: length reaches 0 m at t = 1 s",
                          "the result up to t = 0.75 s is kept in")
    # the output up to the last output time before the failure is kept, flagged incomplete
    assert_only(tmp_path, "case.yaml", "x.h5")
    import h5py

    with h5py.File(tmp_path / "x.h5", "r") as f:
        assert not f.attrs["complete"] and f.attrs["outcome"] == "failed"
        assert f.attrs["status"] == 3 and f.attrs["time_reached"] == f["time"][-1]
        assert f["time"][-1] == 0.75  # output step 0.25, length 0 at t = 1 s
        assert f.attrs["message"].startswith("component rope: length reaches 0 m at t = 1 s")


def test_set_missing_path(tmp_path):
    case = write_case(tmp_path)
    res = invoke("run", case, "-o", tmp_path / "x.h5", "--set", "solver.nothere.x=1")
    assert_one_line_error(
        res, 2, "--set solver.nothere.x=1: no key 'nothere' in solver (keys: end_time, "
        "output_step)")
    res = invoke("run", case, "-o", tmp_path / "x.h5", "--set", "components.nope.mass=1")
    assert_one_line_error(res, 2, "no item 'nope' in components (known ids: rope, car, shoe, top)")
    assert_only(tmp_path, "case.yaml")


UNRESTRAINED = DEMO.replace(
    "  - {id: top, type: support}",
    "  - {id: top, type: support}\n  - {id: box, type: point_mass, mass: 10}").replace(
    "excitations: [", "excitations: [{type: force, point: box, direction: lateral, force: 1.0}, ")


def test_modes_unrestrained(tmp_path):
    case = write_case(tmp_path, UNRESTRAINED)
    res = invoke("modes", case, "-o", tmp_path / "m.h5")
    assert_one_line_error(res, 2, "unrestrained rigid-body motion", "'box.lateral'")
    assert_only(tmp_path, "case.yaml")
    res = invoke("run", case, "-o", tmp_path / "x.h5")
    assert_one_line_error(res, 2, "no static equilibrium", "unrestrained")
    assert_only(tmp_path, "case.yaml")


def test_free_body_without_distributed_components(tmp_path):
    """A point mass on a spring, nothing else: no time-dependent matrices (regression: the
    model used to fail with a numpy reshape error)."""
    text = """\
name: box
components:
  - {id: car, type: point_mass, mass: 500}
  - {id: k, type: spring, stiffness: 100, direction: lateral, ends: [car, ground]}
excitations: [{type: force, point: car, direction: lateral, force: 1.0}]
solver: {end_time: 0.5, output_step: 0.1}
"""
    case = write_case(tmp_path, text)
    res = invoke("modes", case, "--json")
    assert res.exit_code == 0, res.output
    np.testing.assert_allclose(json.loads(res.stdout)["frequency_hz"],
                               [np.sqrt(100 / 500) / (2 * np.pi)])
    res = invoke("run", case, "-o", tmp_path / "x.h5")
    assert res.exit_code == 0, res.output


# --------------------------------------------------------------------------- internal errors
def test_internal_error_and_interrupt(tmp_path, monkeypatch):
    case = write_case(tmp_path)

    def broken(*args, **kwargs):
        raise ValueError("something odd")

    monkeypatch.setattr("sdsm.solve.integrate.run", broken)
    res = invoke("run", case, "-o", tmp_path / "x.h5")
    assert res.exit_code == 70
    assert res.stderr.splitlines() == [
        "internal error: ValueError: something odd (rerun with --debug for a traceback)"]

    res = invoke("run", "--debug", case, "-o", tmp_path / "x.h5")
    assert res.exit_code == 70
    assert "Traceback (most recent call last)" in res.stderr
    assert res.stderr.splitlines()[-1] == "internal error: ValueError: something odd"

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("sdsm.solve.integrate.run", interrupted)
    res = invoke("run", case, "-o", tmp_path / "x.h5")
    assert res.exit_code == 130 and res.stderr.strip() == "interrupted"
    assert_only(tmp_path, "case.yaml")


@pytest.mark.parametrize("position", ["global", "command"])
def test_debug_shows_traceback(tmp_path, position):
    case = write_case(tmp_path, DEMO + "bogus: 1\n")
    args = ["run", case, "--debug"] if position == "command" else ["--debug", "run", case]
    res = invoke(*args)
    assert res.exit_code == 2
    assert "Traceback (most recent call last)" in res.stderr and "CaseError" in res.stderr
    assert res.stderr.splitlines()[-1].startswith(f"error: {case}:13: unknown key 'bogus'")


# --------------------------------------------------------------------------- validate
def test_validate_good_and_bad(tmp_path):
    good = write_case(tmp_path, DEMO, "good.yaml")
    bad = write_case(tmp_path, DEMO.replace("mass: 500", "mass: -5") + "bogus: 1\n", "bad.yaml")
    slack = write_case(tmp_path, DEMO.replace(
        ROPE_TENSION, "tension: {type: gravity, end_mass: 0, end_force: 0}"), "slack.yaml")
    res = invoke("validate", good, bad, slack)
    assert res.exit_code == 2
    assert res.stdout.splitlines() == [f"ok  {good}"]
    err = res.stderr.splitlines()
    assert len(err) == 3, err  # both errors of bad.yaml, then slack.yaml
    assert err[0] == f"error: {bad}:4: components.car.mass: must be > 0, got -5.0"
    assert err[1].startswith(f"error: {bad}:13: unknown key 'bogus'")
    assert err[2].startswith(f"error: {slack}: component rope: tension falls to 0 N")
    assert "slack" in err[2] and "Traceback" not in res.stderr
    res = invoke("validate", good)
    assert res.exit_code == 0 and res.stdout == f"ok  {good}\n"
    res = invoke("validate", slack, good)
    assert res.exit_code == 3 and res.stdout == f"ok  {good}\n"
    assert_only(tmp_path, "good.yaml", "bad.yaml", "slack.yaml")


def test_validate_missing_file(tmp_path):
    res = invoke("validate", tmp_path / "none.yaml")
    assert res.exit_code == 2
    assert res.stderr.strip() == f"error: {tmp_path / 'none.yaml'}: no such case file"


# --------------------------------------------------------------------------- modes
def test_modes_json_equals_api(tmp_path):
    case = write_case(tmp_path)
    res = invoke("modes", case, "--json", "--at", "1.5", "--count", "4")
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    expected = sdsm.modes(sdsm.build(sdsm.load_case(case)), at=1.5, count=4)
    assert data["case"] == "demo" and data["time"] == 1.5
    np.testing.assert_allclose(data["frequency_hz"], expected.frequency, rtol=1e-12)
    np.testing.assert_allclose(data["omega_rad_s"], expected.omega, rtol=1e-12)
    assert len(data["frequency_hz"]) == 4


def test_modes_table_and_file(tmp_path):
    import h5py

    case = write_case(tmp_path)
    out = tmp_path / "m.h5"
    res = invoke("modes", case, "-o", out, "--set", "components.car.mass=400")
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    assert lines[0] == ("demo: 6 modes of the system at t = 0 s (transport full: with the "
                        "transport terms and damping)")
    assert lines[1].split() == ["mode", "frequency", "[Hz]", "omega", "[rad/s]", "damping",
                                "ratio"]
    assert len(lines) == 8
    expected = sdsm.modes(sdsm.build(sdsm.load_case(case, ["components.car.mass=400"])))
    assert float(lines[2].split()[1]) == pytest.approx(expected.frequency[0], rel=1e-7)
    assert res.stderr.strip() == f"wrote {out}"
    with h5py.File(out, "r") as f:
        assert set(f) == {"modes"} and f.attrs["complete"]
        assert json.loads(f.attrs["overrides"]) == ["components.car.mass=400"]
        np.testing.assert_allclose(f["modes/frequency"][:], expected.frequency)


def test_modes_asked_for_more_than_the_coordinates_says_so(tmp_path):
    case = write_case(tmp_path)
    n = sdsm.build(sdsm.load_case(case)).n
    res = invoke("modes", case, "--count", n + 3)
    assert res.exit_code == 0, res.output
    assert res.stdout.splitlines()[0].startswith(f"demo: {n} modes of the system at t = 0 s")
    assert res.stderr.strip() == (f"note: {n + 3} modes asked for (--count), the model has {n} "
                                  f"independent coordinates: {n} modes")


def test_modes_time_outside_the_run(tmp_path):
    case = write_case(tmp_path)
    res = invoke("modes", case, "--at", "7")
    assert_one_line_error(res, 2, "--at 7: outside the run [0, 2] s")


# --------------------------------------------------------------------------- schema
def test_schema(tmp_path, monkeypatch):
    out = tmp_path / "tmp" / "x.json"
    res = invoke("schema", "-o", out)
    assert res.exit_code == 0 and res.stdout.strip() == str(out)
    assert json.loads(out.read_text(encoding="utf-8")) == case_json_schema()
    monkeypatch.chdir(tmp_path)
    res = invoke("schema")
    assert res.exit_code == 0 and res.stdout.strip() == os.path.join("schemas", "case.schema.json")
    assert json.loads((tmp_path / "schemas" / "case.schema.json").read_text()) == case_json_schema()
    (tmp_path / "afile").write_text("x")
    res = invoke("schema", "-o", tmp_path / "afile" / "s.json")
    assert_one_line_error(res, 4, f"cannot write the schema to {tmp_path / 'afile' / 's.json'}")
