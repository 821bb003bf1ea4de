"""Plausibility: implausible magnitudes and a stiff model under an explicit method are warnings
(printed by ``validate`` and ``run``, recorded in the result, errors with ``--strict``); a body
named as a rope's end mass but not joined to it is an error; unknown keys get a suggestion."""
from __future__ import annotations

import doctest
import json
import re
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

import sdsm
from sdsm.assembly.plausibility import highest_frequency
from sdsm.case.methods import METHODS
from sdsm.case import plausibility
from sdsm.cli.app import app
from sdsm.validation import validate

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted((ROOT / "cases").glob("*.yaml"))

# A plausible small lift: every value inside its typical range, so it has no warning; each
# reproduction below changes one value (line numbers are those of this text).
BASE = """\
name: lift
laws:
  travel: {type: jerk_limited, distance: 20.0, max_speed: 2.5, max_acceleration: 1.0, max_jerk: 1.0}
  sway: {type: harmonic, amplitude: 0.05, frequency: 0.2}
components:
  - {id: rope, type: string, length: {offset: 30.0, terms: [{law: travel, scale: -1}]}, linear_density: 1.0, tension: {type: gravity, end_mass: car}, trials: 6}
  - {id: car, type: point_mass, mass: 800.0}
  - {id: shoe, type: spring, stiffness: 5.0e4, direction: lateral, ends: [car, ground]}
  - {id: top, type: support}
interfaces:
  - {type: join, points: [rope.start, top]}
  - {type: join, points: [rope.end, car]}
excitations: [{type: motion, support: top, direction: lateral, displacement: sway}]
solver: {end_time: 0.2, output_step: 0.01}
"""

REPRODUCTIONS = [
    pytest.param(
        ("linear_density: 1.0", "linear_density: 3600.0"),
        "6: components.rope.linear_density: 3600 kg/m is far above a typical linear density "
        "of a rope or of a set of ropes (0.05-200 kg/m: steel wire ropes of 6-60 mm weigh "
        "about 0.13-15 kg/m each in manufacturers' catalogues", id="rope-3600-kg-per-m"),
    pytest.param(
        ("mass: 800.0", "mass: 1.5"),
        "7: components.car.mass: 1.5 kg is far below a typical mass of a car, counterweight or "
        "conveyance (10-1e5 kg: cars of EN 81-20 passenger lifts weigh about 500-5000 kg",
        id="car-1.5-kg"),
    pytest.param(
        ("max_speed: 2.5", "max_speed: 600.0"),
        "3: laws.travel.max_speed: 600 m/s is far above a typical rated speed (up to 25 m/s: "
        "EN 81-20 passenger lifts run at up to a few m/s, the fastest high-rise lifts at about "
        "20 m/s", id="speed-600-m-per-s"),
    pytest.param(
        ("amplitude: 0.05", "amplitude: 150.0"),
        "4: laws.sway.amplitude: 150 m is far above a typical building sway amplitude (up to "
        "2 m: the tops of the tallest buildings sway by up to about 1 m in storms)",
        id="sway-150-m"),
    pytest.param(
        ("stiffness: 5.0e4", "stiffness: 60.0"),
        "8: components.shoe.stiffness: 60 N/m is far below a typical guide shoe (lateral "
        "spring) stiffness (1000-1e9 N/m: roller and sliding guide shoes of lifts have about "
        "1e4-1e7 N/m", id="guide-shoe-60-N-per-m"),
    pytest.param(
        ("  - {id: top, type: support}\n",
         "  - {id: top, type: support}\n  - {id: spare, type: support}\n"),
        "10: components.spare: support 'spare' is attached to nothing (no interface, spring, "
        "damper or actuator names it): it has no effect", id="support-used-by-nothing"),
]


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def write(tmp_path: Path, text: str, name: str = "case.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def changed(*replacements) -> str:
    text = BASE
    for old, new in replacements:
        assert old in text
        text = text.replace(old, new, 1)
    return text


def test_the_base_case_and_the_shipped_cases_have_no_warning(tmp_path):
    base = write(tmp_path, BASE)
    res = invoke("validate", "--strict", base, *SHIPPED)
    assert res.exit_code == 0, res.stderr
    assert res.stderr == ""
    assert res.stdout.splitlines() == [f"ok  {p}" for p in [base, *SHIPPED]]
    for path in SHIPPED:
        doc = sdsm.load_case(path)
        assert validate(doc) == ()


@pytest.mark.parametrize("replacement, expected", REPRODUCTIONS)
def test_each_reproduction_warns_with_the_value_and_the_typical_range(tmp_path, replacement,
                                                                      expected):
    case = write(tmp_path, changed(replacement))
    res = invoke("validate", case)
    assert res.exit_code == 0, res.stderr
    assert res.stdout == f"ok  {case}\n"
    lines = res.stderr.splitlines()
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith(f"warning: {case}:{expected}"), lines[0]
    # --strict: the same text as an error, exit 2
    res = invoke("validate", "--strict", case)
    assert res.exit_code == 2
    assert res.stdout == ""
    line, = res.stderr.splitlines()
    assert line.startswith(f"error: {case}:{expected}") and line.endswith(
        "(--strict: warnings are errors)"), line


def test_run_prints_the_warning_and_records_it_in_the_result(tmp_path):
    case = write(tmp_path, changed(("mass: 800.0", "mass: 1.5")))
    out = tmp_path / "r.h5"
    res = invoke("run", case, "-o", out, "--quiet")
    assert res.exit_code == 0, res.stderr
    line, = res.stderr.splitlines()
    assert line.startswith(f"warning: {case}:7: components.car.mass: 1.5 kg is far below a "
                           "typical mass of a car"), line
    doc = sdsm.load_case(case)
    expected = [str(w) for w in validate(doc)]
    assert len(expected) == 1 and expected[0].startswith("components.car.mass: 1.5 kg ")
    with h5py.File(out, "r") as f:
        assert json.loads(f.attrs["warnings"]) == expected
    # a clean case records an empty list
    clean = write(tmp_path, BASE, "clean.yaml")
    res = invoke("run", clean, "-o", tmp_path / "clean.h5", "--quiet")
    assert res.exit_code == 0 and res.stderr == ""
    with h5py.File(tmp_path / "clean.h5", "r") as f:
        assert json.loads(f.attrs["warnings"]) == []


def test_run_strict_refuses_before_writing_anything(tmp_path):
    case = write(tmp_path, changed(("linear_density: 1.0", "linear_density: 3600.0"),
                                   ("mass: 800.0", "mass: 1.5")))
    out = tmp_path / "r.h5"
    res = invoke("run", "--strict", case, "-o", out, "--quiet")
    assert res.exit_code == 2
    assert res.stdout == ""
    lines = res.stderr.splitlines()
    assert [line.split(": ")[2] for line in lines] == ["components.rope.linear_density",
                                                      "components.car.mass"]
    assert all(line.startswith(f"error: {case}:") and line.endswith(
        "(--strict: warnings are errors)") for line in lines)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.yaml"]


def test_the_python_api_gives_the_same_warnings(tmp_path):
    doc = sdsm.case_from_text(changed(("max_speed: 2.5", "max_speed: 600.0")))
    warnings = sdsm.build(doc).warnings
    assert warnings == sdsm.api.validate(doc)
    w, = warnings
    assert w.key == ("laws", "travel", "max_speed")
    assert w.located(doc) == str(w)  # a case given as text: no file and line
    assert str(w).startswith("laws.travel.max_speed: 600 m/s is far above")


# --------------------------------------------------------------------------- contradictions
def test_end_mass_not_joined_to_the_rope_end_is_an_error_naming_both(tmp_path):
    text = changed(("  - {type: join, points: [rope.end, car]}\n", ""))
    case = write(tmp_path, text)
    expected = (f"error: {case}:6: components.rope.tension.end_mass: 'car' (components.car) "
                "is named as the mass at the end of 'rope' but is not joined to 'rope.end': "
                "join them in interfaces ({type: join, points: [rope.end, car]}) or give the "
                "end mass in kg")
    for command in ("validate", "run"):
        res = invoke(command, case, *(["-o", tmp_path / "r.h5"] if command == "run" else []))
        assert res.exit_code == 2
        assert res.stderr.splitlines() == [expected]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.yaml"]


def test_end_mass_reached_through_a_hitch_spring_or_a_body_point_is_accepted(tmp_path):
    # rope end -> hitch (a small mass) -> spring -> car: the car's weight hangs on the rope
    hitch = changed(
        ("  - {id: top, type: support}\n", "  - {id: top, type: support}\n"
         "  - {id: hitch, type: point_mass, mass: 20.0}\n"
         "  - {id: hitch_spring, type: spring, stiffness: 1.0e6, direction: lateral, "
         "ends: [hitch, car]}\n"),
        ("points: [rope.end, car]", "points: [rope.end, hitch]"))
    assert validate(sdsm.case_from_text(hitch)) == ()
    # the car as a rigid body, the rope joined to one of its points
    body = changed(("{id: car, type: point_mass, mass: 800.0}",
                    "{id: car, type: rigid_body, mass: 800.0, inertia: 900.0, "
                    "points: {hitch: [0.0, 0.0]}}"),
                   ("points: [rope.end, car]", "points: [rope.end, car.hitch]"))
    assert validate(sdsm.case_from_text(body)) == ()


# --------------------------------------------------------------------------- stiff + explicit
STIFF = ["components.hoist.rope_set.axial_stiffness_per_rope=1.6666666666666666e11",
         "solver.method=DOP853"]  # EA = 1e12 N for the set of 6 ropes


def test_stiff_rod_under_an_explicit_method_warns_and_names_an_implicit_one(tmp_path):
    case = ROOT / "cases" / "rope_car_axial.yaml"
    doc = sdsm.load_case(case, STIFF + ["solver.end_time=10"])
    texts = [w.located(doc) for w in validate(doc)]
    assert texts[0].startswith(f"{case}:44: components.hoist.rope_set.axial_stiffness_per_rope: "
                               "1.667e11 N is far "
                               "above a typical axial stiffness EA of a rope or of a set of "
                               "ropes (1e5-5e9 N: ")
    assert texts[1] == (
        f"{case}:64: solver.method: DOP853 is explicit and the model is stiff: its highest "
        "frequency is about 7.948e4 rad/s (components.hoist: 10 trials, shortest length 250 m, "
        "wave speed sqrt(EA / rho) = 6.325e5 m/s), so DOP853 needs at least about 1.3e5 steps "
        "for the 10 s run for stability alone (more than 1e5); an implicit method steps by "
        "accuracy only: use solver.method: Radau (or BDF, generalized_alpha)")
    assert len(texts) == 2
    # the implicit method it suggests: only the magnitude is left
    doc = sdsm.load_case(case, STIFF[:1] + ["solver.end_time=10"])
    assert [w.key for w in validate(doc)] == [("components", "hoist", "rope_set",
                                               "axial_stiffness_per_rope")]
    res = invoke("run", "--strict", case, "--set", STIFF[0], "--set", STIFF[1],
                 "--set", "solver.end_time=10", "-o", tmp_path / "r.h5")
    assert res.exit_code == 2
    assert len(res.stderr.splitlines()) == 2 and "solver.method: DOP853 is explicit" in res.stderr
    assert list(tmp_path.iterdir()) == []


def test_the_frequency_and_step_estimates_are_lower_bounds_within_a_factor_of_three():
    """The estimate against the assembled model's highest frozen frequency and the steps
    DOP853 actually takes (a 0.05 s run of the stiff rope, about a second)."""
    doc = sdsm.load_case(ROOT / "cases" / "rope_car_axial.yaml",
                         STIFF + ["solver.end_time=0.05", "solver.output_step=0.01"])
    model = sdsm.build(doc)
    omega, name, _ = highest_frequency(doc.case, {c.id: c for c, _ in model.components},
                                       model.t_span)
    assert name == "hoist"
    exact = float(sdsm.modes(model, count=model.n).omega.max())
    assert omega <= exact < 3.0 * omega, (omega, exact)
    estimate = omega * 0.05 / METHODS["DOP853"].stability
    steps = sdsm.run(model).stats["steps"]
    assert estimate <= steps < 3.0 * estimate, (estimate, steps)


# --------------------------------------------------------------------------- item 9
def test_run_reports_every_error_as_validate_does_and_suggests_the_closest_key(tmp_path):
    text = changed(("length: {offset", "lenght: {offset"),
                   ("solver: {end_time: 0.2", "solver: {endtime: 0.2"))
    case = write(tmp_path, text)
    expected = [
        f"error: {case}:6: components.rope.length: required key missing",
        f"error: {case}:6: components.rope: unknown key 'lenght'; did you mean 'length'? "
        "(expected one of: id, description, length, material_speed, linear_density, rope_set, "
        "damping, trials, curvature_terms, boundary_layer, orientation, discretization, type, "
        "tension)",
        f"error: {case}:14: solver.end_time: required key missing",
        f"error: {case}:14: solver: unknown key 'endtime'; did you mean 'end_time'? (expected "
        "one of: start_time, end_time, output_step, method, rtol, atol, max_step, "
        "spectral_radius, max_steps)",
    ]
    for command in ("validate", "run"):
        res = invoke(command, case)
        assert res.exit_code == 2
        assert res.stderr.splitlines() == expected, command
    # no close key: no suggestion
    res = invoke("run", write(tmp_path, changed(("solver: {", "solver: {colour: red, "))))
    assert res.stderr.splitlines() == [
        f"error: {tmp_path / 'case.yaml'}:14: solver: unknown key 'colour' (expected one of: "
        "start_time, end_time, output_step, method, rtol, atol, max_step, spectral_radius, "
        "max_steps)"]


def test_the_readme_annotated_case_has_no_warning():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("## A case file, annotated"):]
    text = re.search(r"```yaml\n(.*?)```", section, re.S).group(1)
    assert validate(sdsm.case_from_text(text, base_dir=ROOT)) == ()


def test_a_body_used_by_nothing_is_an_error(tmp_path):
    """A point mass or rigid body nothing attaches to has no coordinate at all: an error of the
    build (a support attached to nothing only has no effect: a warning, above)."""
    for extra, expected in (
            ("{id: cw, type: point_mass, mass: 900.0}", "nothing is attached to point mass 'cw'"),
            ("{id: cw, type: rigid_body, mass: 900.0, inertia: 500.0}",
             "nothing is attached to rigid body 'cw'")):
        case = write(tmp_path, changed(("  - {id: top, type: support}\n",
                                        f"  - {{id: top, type: support}}\n  - {extra}\n")))
        res = invoke("validate", case)
        assert res.exit_code == 2
        assert res.stderr.splitlines() == [f"error: {case}:10: components.cw: {expected}"]


def test_doctest():
    assert doctest.testmod(plausibility).failed == 0


def test_a_light_body_off_the_ropes_is_not_a_car(tmp_path):
    """Only a body a rope carries gets the lower bound of a car's mass: a free 5 kg mass on a
    spring is fine, 2e5 kg is too heavy for any body."""
    extra = ("  - {id: top, type: support}\n", "  - {id: top, type: support}\n"
             "  - {id: box, type: point_mass, mass: 5.0}\n"
             "  - {id: box_spring, type: spring, stiffness: 1.0e4, direction: lateral, "
             "ends: [box, ground]}\n")
    assert validate(sdsm.case_from_text(changed(extra))) == ()
    heavy = (extra[0], extra[1].replace("mass: 5.0", "mass: 2.0e5"))
    w, = validate(sdsm.case_from_text(changed(heavy)))
    assert str(w).startswith("components.box.mass: 2e5 kg is far above a typical mass of a "
                             "car, counterweight or conveyance (up to 1e5 kg: ")
