"""Loading a case: YAML reading, one-line messages, overrides, the JSON Schema.

Each bad input is a mutation of one valid case and the exact one-line message a user sees.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest
import yaml

from sdsm.case import (
    Case,
    CaseDocument,
    apply_overrides,
    case_from_text,
    case_json_schema,
    load_case,
    write_case_schema,
)
from sdsm.errors import CaseError

SCHEMA_FILE = Path(__file__).resolve().parents[1] / "schemas" / "case.schema.json"

# A hoist rope (string) with the car at its far end and a swaying support. Line numbers matter:
# the expected messages below name them.
BASE = """\
schema_version: 1
name: demo
description: A string on a car, for loader tests.
laws:
  travel: {type: linear, speed: 1.0}
components:
  - type: string
    id: hoist
    length: 30
    tension: {type: constant, value: 1000}
    linear_density: 1.0
    trials: 8
  - type: point_mass
    id: car
    mass: 500
  - type: support
    id: top
interfaces:
  - type: join
    points: [hoist.end, car]
  - type: fixed
    point: hoist.start
    directions: [lateral]
excitations:
  - type: motion
    support: top
    direction: lateral
    displacement: 0.0
solver:
  end_time: 1
  output_step: 0.01
"""

TOP_KEYS = (
    "schema_version, name, description, gravity, laws, components, interfaces, excitations, "
    "actuators, initial, solver, output, modes, results"
)
COMPONENT_TYPES = ("string, rod, beam, point_mass, rigid_body, support, spring, damper, sheave, "
                   "timoshenko_beam, planar_body, plate, membrane")
LAW_TYPES = "constant, linear, polynomial, harmonic, raised_cosine, jerk_limited, tabulated"


def mutate(old: str, new: str) -> str:
    assert BASE.count(old) == 1, f"mutation target {old!r} must occur once in BASE"
    return BASE.replace(old, new)


def case_error(text: str, **kwargs) -> CaseError:
    with pytest.raises(CaseError) as info:
        case_from_text(text, name="case.yaml", **kwargs)
    return info.value


# --------------------------------------------------------------------------- the valid case
def test_base_case_loads():
    doc = case_from_text(BASE, name="case.yaml", base_dir=Path("/some/dir"))
    assert isinstance(doc, CaseDocument) and isinstance(doc.case, Case)
    hoist, car, top = doc.case.components
    assert (hoist.id, hoist.linear_density, hoist.trials, hoist.length) == ("hoist", 1.0, 8, 30.0)
    assert (car.type, car.mass, top.type) == ("point_mass", 500.0, "support")
    assert doc.case.interfaces[0].points == ("hoist.end", "car")
    assert doc.text == doc.source == BASE
    assert doc.sha256 == hashlib.sha256(BASE.encode()).hexdigest()
    assert doc.path is None and doc.overrides == () and doc.base_dir == Path("/some/dir")
    assert doc.lines[("components", 0, "linear_density")] == 11


def test_case_from_text_defaults_to_cwd():
    assert case_from_text(BASE).base_dir == Path.cwd()


def test_load_case_from_file(tmp_path):
    path = tmp_path / "cases" / "demo.yaml"
    path.parent.mkdir()
    path.write_text(BASE, encoding="utf-8")
    doc = load_case(path)
    assert doc.path == path and doc.base_dir == path.parent and doc.text == BASE
    assert doc.sha256 == hashlib.sha256(BASE.encode()).hexdigest()
    assert doc.case.name == "demo"


def test_exponent_numbers_are_floats():
    """PyYAML alone reads `1e-3` as a string; cases (and overrides) read it as a number."""
    doc = case_from_text(mutate("output_step: 0.01", "output_step: 1e-3\n  atol: 1E-12"))
    assert doc.case.solver.output_step == 1e-3 and doc.case.solver.atol == 1e-12


# --------------------------------------------------------------------------- bad inputs
BAD = [
    pytest.param(
        "name: demo", "name: demo\ncolour: blue",
        f"case.yaml:3: unknown key 'colour' (expected one of: {TOP_KEYS})",
        id="unknown-top-level-key",
    ),
    pytest.param(
        "type: point_mass", "type: point_mas",
        "case.yaml:13: components.car.type: unknown type 'point_mas' "
        f"(expected one of: {COMPONENT_TYPES})",
        id="unknown-component-type",
    ),
    pytest.param(
        "mass: 500", "mass: 500\n    colour: red",
        "case.yaml:16: components.car: unknown key 'colour' "
        "(expected one of: type, id, description, mass)",
        id="unknown-key-in-component",
    ),
    pytest.param(
        "linear_density: 1.0", "linear_density: -1.2",
        "case.yaml:11: components.hoist.linear_density: must be > 0, got -1.2",
        id="negative-linear-density",
    ),
    pytest.param(
        "linear_density: 1.0", "linear_density: abc",
        "case.yaml:11: components.hoist.linear_density: expected a number, got 'abc'",
        id="linear-density-not-a-number",
    ),
    pytest.param(
        "mass: 500", "mass: 0",
        "case.yaml:15: components.car.mass: must be > 0, got 0.0",
        id="zero-mass",
    ),
    pytest.param(
        "trials: 8", "trials: 0",
        "case.yaml:12: components.hoist.trials: must be >= 1, got 0",
        id="trials-0",
    ),
    pytest.param(
        "trials: 8", "trials: 100000",
        "case.yaml:12: components.hoist.trials: must be <= 400, got 100000",
        id="trials-100000",
    ),
    pytest.param(
        "    linear_density: 1.0\n", "",
        "case.yaml:7: components.hoist.linear_density: required key missing "
        "(or give rope_set with linear_density_per_rope)",
        id="missing-key-points-at-parent",
    ),
    pytest.param(
        "points: [hoist.end, car]", "points: [hoist.end, cab]",
        "case.yaml:20: interfaces[0].points[1]: unknown point 'cab': no component 'cab' "
        "(known: car, hoist, top)",
        id="interface-names-missing-component",
    ),
    pytest.param(
        "points: [hoist.end, car]", "points: [hoist, car]",
        "case.yaml:20: interfaces[0].points[0]: 'hoist' is a string: name an end, "
        "'hoist.start' or 'hoist.end'",
        id="interface-names-distributed-without-end",
    ),
    pytest.param(
        "points: [hoist.end, car]", "points: [hoist.end, car.end]",
        "case.yaml:20: interfaces[0].points[1]: 'car.end': a point_mass has no ends, write 'car'",
        id="end-on-point-mass",
    ),
    pytest.param(
        "points: [hoist.end, car]", "points: [hoist.end]",
        "case.yaml:20: interfaces[0].points[1]: required item missing",
        id="join-with-one-point",
    ),
    pytest.param(
        "point: hoist.start", "point: hoist.middle",
        "case.yaml:22: interfaces[1].point: must be a point: a component id, or an id with "
        ".start or .end (a letter or _, then letters, digits, _ or -), got 'hoist.middle'",
        id="bad-point-syntax",
    ),
    pytest.param(
        "  - type: fixed\n    point: hoist.start\n    directions: [lateral]",
        "  - type: slope_join\n    point: hoist.start\n    body: car",
        "case.yaml:22: interfaces[1].point: 'hoist.start' is not a beam end: only beams have "
        "slopes",
        id="slope-join-on-a-string",
    ),
    pytest.param(
        "    displacement: 0.0", "    displacement: 0.0\n  - {type: rail, support: car, position: "
        "travel, profile: {type: harmonic, amplitude: 0.001, wavelength: 5.0}}",
        "case.yaml:29: excitations[1].support: 'car' is not a support id",
        id="rail-on-a-point-mass",
    ),
    pytest.param(
        "    displacement: 0.0", "    displacement: 0.0\n  - {type: rail, support: top, position: "
        "travel, profile: {type: sine, amplitude: 0.001}}",
        "case.yaml:29: excitations[1].profile.type: unknown type 'sine' (expected one of: "
        "harmonic, tabulated)",
        id="rail-unknown-profile",
    ),
    pytest.param(
        "length: 30", "length: {offset: 5, terms: [{law: trvel}]}",
        "case.yaml:9: components.hoist.length.terms[0].law: unknown law 'trvel' (known: travel)",
        id="unknown-law-in-length",
    ),
    pytest.param(
        "length: 30", "length: {offset: 5, terms: [{law: travel, scale: x}]}",
        "case.yaml:9: components.hoist.length.terms[0].scale: expected a number, got 'x'",
        id="union-reports-the-mapping-member",
    ),
    pytest.param(
        "length: 30", "length: -30",
        "case.yaml:9: components.hoist.length: must be > 0, got -30.0",
        id="union-reports-the-constraint",
    ),
    pytest.param(
        "length: 30", "length: [1, 2]",
        "case.yaml:9: components.hoist.length: expected a number or a mapping, got [1, 2]",
        id="union-lists-alternatives",
    ),
    pytest.param(
        "support: top", "support: car",
        "case.yaml:26: excitations[0].support: 'car' is not a support id",
        id="excitation-on-non-support",
    ),
    pytest.param(
        "direction: lateral", "direction: sideways",
        "case.yaml:27: excitations[0].direction: expected one of: lateral, axial, got 'sideways'",
        id="bad-literal",
    ),
    pytest.param(
        "displacement: 0.0", "displacement: 1abc",
        "case.yaml:28: excitations[0].displacement: must be an id (a letter or _, then letters, "
        "digits, _ or -), got '1abc'",
        id="signal-bad-law-name",
    ),
    pytest.param(
        "id: top", "id: car",
        "case.yaml:17: components.car.id: duplicate component id 'car'",
        id="duplicate-component-ids",
    ),
    pytest.param(
        "end_time: 1", "end_time: 0",
        "case.yaml:30: solver.end_time: must exceed solver.start_time (0.0), got 0",
        id="end-time-not-after-start",
    ),
    pytest.param(
        "schema_version: 1", "schema_version: 2",
        "case.yaml:1: schema_version: must be 1, got 2",
        id="future-schema-version",
    ),
    pytest.param(
        "travel: {type: linear, speed: 1.0}", "travel: {type: lineer, speed: 1.0}",
        f"case.yaml:5: laws.travel.type: unknown type 'lineer' (expected one of: {LAW_TYPES})",
        id="unknown-law-type",
    ),
    pytest.param(
        "travel: {type: linear, speed: 1.0}", "travel: {speed: 1.0}",
        f"case.yaml:5: laws.travel: required key 'type' missing (one of: {LAW_TYPES})",
        id="law-without-type",
    ),
    pytest.param(
        "travel: {type: linear, speed: 1.0}",
        "travel: {type: jerk_limited, distance: 0, max_speed: 1, max_acceleration: 1, "
        "max_jerk: 1}",
        "case.yaml:5: laws.travel.distance: distance must be nonzero [m], got 0",
        id="law-value-error",
    ),
    pytest.param(
        "mass: 500", "mass: -1\n    colour: red",
        "case.yaml:15: components.car.mass: must be > 0, got -1.0 (and 1 more error)",
        id="several-errors-one-line",
    ),
    pytest.param(
        "components:\n", "components: []\nunused:\n",
        "case.yaml:6: components: must have at least 1 item, got [] (and 1 more error)",
        id="no-components",
    ),
    # YAML itself
    pytest.param(
        "end_time: 1", "end_time: [1",
        "case.yaml:31: invalid YAML: expected ',' or ']', but got ':' "
        "(while parsing a flow sequence at line 30)",
        id="yaml-syntax-error",
    ),
    pytest.param(
        "output_step: 0.01", "output_step: 0.01\n  end_time: 2",
        "case.yaml:32: solver: duplicate key 'end_time' (first at line 30)",
        id="duplicate-key",
    ),
    pytest.param(
        "name: demo", "name: demo\nname: other",
        "case.yaml:3: duplicate key 'name' (first at line 2)",
        id="duplicate-top-level-key",
    ),
    pytest.param(
        "displacement: 0.0", "displacement: !!python/object/apply:os.system ['echo pwned']",
        "case.yaml:28: unsupported YAML tag '!!python/object/apply:os.system' (a case holds "
        "plain data only: mappings, lists, strings, numbers, booleans, null)",
        id="python-object-tag",
    ),
    pytest.param(
        "displacement: 0.0", "displacement: !include other.yaml",
        "case.yaml:28: unsupported YAML tag '!include' (a case holds plain data only: "
        "mappings, lists, strings, numbers, booleans, null)",
        id="custom-tag",
    ),
]


@pytest.mark.parametrize("old, new, expected", BAD)
def test_bad_input_message(old, new, expected):
    error = case_error(mutate(old, new))
    assert str(error) == expected
    assert error.errors[0] == expected.split(" (and ")[0]
    assert error.exit_code == 2


@pytest.mark.parametrize(
    "text, expected",
    [
        ("- name: demo\n- solver: {}\n", "case.yaml:1: a case must be a mapping of keys (name, "
         "components, solver, ...), got a list"),
        ("just text\n", "case.yaml:1: a case must be a mapping of keys (name, components, "
         "solver, ...), got the text 'just text'"),
        ("", "case.yaml: the case file is empty"),
        ("# nothing but a comment\n", "case.yaml: the case file is empty"),
        ("a: 1\n---\nb: 2\n", "case.yaml:2: invalid YAML: a case is one YAML document, found "
         "a second one"),
    ],
    ids=["list", "scalar", "empty", "comment-only", "two-documents"],
)
def test_not_a_case_document(text, expected):
    assert str(case_error(text)) == expected


def test_all_errors_are_kept():
    error = case_error(mutate("mass: 500", "mass: -1\n    colour: red"))
    assert error.errors == [
        "case.yaml:15: components.car.mass: must be > 0, got -1.0",
        "case.yaml:16: components.car: unknown key 'colour' "
        "(expected one of: type, id, description, mass)",
    ]


def test_python_tag_is_not_executed(tmp_path):
    marker = tmp_path / "marker"
    text = mutate("displacement: 0.0", f"displacement: !!python/object/apply:os.system "
                                       f"['touch {marker}']")
    with pytest.raises(CaseError, match="unsupported YAML tag"):
        case_from_text(text)
    assert not marker.exists()


def test_merge_keys_are_plain_yaml():
    text = mutate("  - type: point_mass\n    id: car\n    mass: 500\n",
                  "  - &heavy {type: point_mass, id: car, mass: 500}\n"
                  "  - {<<: *heavy, id: cwt, mass: -5}\n")
    assert str(case_error(text)) == "case.yaml:14: components.cwt.mass: must be > 0, got -5.0"


# --------------------------------------------------------------------------- reading files
def test_missing_file(tmp_path):
    path = tmp_path / "nope.yaml"
    with pytest.raises(CaseError) as info:
        load_case(path)
    assert str(info.value) == f"{path}: no such case file"
    assert info.value.errors == [str(info.value)]


def test_directory(tmp_path):
    with pytest.raises(CaseError, match="is a directory, not a case file"):
        load_case(tmp_path)


def test_not_utf8(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes(BASE.replace("A string", "Ein Stra\xdfenseil").encode("latin-1"))
    with pytest.raises(CaseError) as info:
        load_case(path)
    assert str(info.value) == (
        f"{path}:3: not UTF-8 text (byte 0xdf); save the case file as UTF-8"
    )


def test_too_large(tmp_path):
    path = tmp_path / "big.yaml"
    path.write_text(BASE + "#" * (5 * 2**20), encoding="utf-8")
    with pytest.raises(CaseError, match=r"big.yaml: case file is 5.0 MB, more than 5 MB"):
        load_case(path)
    with pytest.raises(CaseError, match=r"<string>: case text is larger than 5 MB"):
        case_from_text(BASE + "#" * (5 * 2**20))


def test_file_errors_name_the_file(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(mutate("linear_density: 1.0", "linear_density: -1.2"), encoding="utf-8")
    with pytest.raises(CaseError) as info:
        load_case(path)
    assert str(info.value) == f"{path}:11: components.hoist.linear_density: must be > 0, got -1.2"


# --------------------------------------------------------------------------- overrides
def test_apply_overrides_by_id_and_index():
    data = yaml.safe_load(BASE)
    out = apply_overrides(data, [
        "components.hoist.linear_density=1.3",
        "interfaces.0.points.1=car",
        "components.2.description=the top",
        "solver.method=Radau",
        "components.hoist.tension={type: constant, value: 3}",
        "excitations.0.displacement=1e3",
        "output={grid_points: 11}",
    ])
    assert data == yaml.safe_load(BASE), "the input must not change"
    assert out["components"][0]["linear_density"] == 1.3
    assert out["components"][0]["tension"] == {"type": "constant", "value": 3}
    assert out["components"][2]["description"] == "the top"
    assert out["interfaces"][0]["points"] == ["hoist.end", "car"]
    assert out["solver"]["method"] == "Radau"
    assert out["excitations"][0]["displacement"] == 1000.0
    assert out["output"] == {"grid_points": 11}


@pytest.mark.parametrize(
    "override, expected",
    [
        ("solver.end_time", "--set solver.end_time: expected key.path=value"),
        ("=3", "--set =3: bad key path '' (expected names joined by dots)"),
        ("solver..end_time=3", "--set solver..end_time=3: bad key path 'solver..end_time' "
         "(expected names joined by dots)"),
        ("solver.limits.max=3", "--set solver.limits.max=3: no key 'limits' in solver "
         "(keys: end_time, output_step)"),
        ("modes.count=3", "--set modes.count=3: no key 'modes' in the case (keys: "
         "schema_version, name, description, laws, components, interfaces, excitations, solver)"),
        ("components.hose.mass=3", "--set components.hose.mass=3: no item 'hose' in components "
         "(known ids: hoist, car, top)"),
        ("interfaces.5.point=car", "--set interfaces.5.point=car: index 5 out of range "
         "(interfaces has 2 items)"),
        ("interfaces.join.point=car", "--set interfaces.join.point=car: no item 'join' in "
         "interfaces (its items have no ids: use an index)"),
        ("name.first=x", "--set name.first=x: name is a string, not a mapping or a list"),
        ("solver.end_time=[1", "--set solver.end_time=[1: value is not valid YAML: expected "
         "',' or ']', but got '<stream end>'"),
        ("solver.end_time=!!python/object/apply:os.system ['echo pwned']",
         "--set solver.end_time=!!python/object/apply:os.system ['echo pwned']: value is not "
         "valid YAML: unsupported YAML tag '!!python/object/apply:os.system'"),
    ],
)
def test_bad_override(override, expected):
    with pytest.raises(CaseError) as info:
        apply_overrides(yaml.safe_load(BASE), [override])
    assert str(info.value) == expected
    assert str(case_error(BASE, overrides=[override])) == expected


def test_override_with_bad_value_names_the_override():
    error = case_error(BASE, overrides=["components.hoist.linear_density=-1"])
    assert str(error) == (
        "case.yaml:11: --set components.hoist.linear_density=-1: "
        "components.hoist.linear_density: must be > 0, got -1.0"
    )


def test_override_adding_an_unknown_key_names_the_override():
    error = case_error(BASE, overrides=["solver.colour=red"])
    assert str(error) == (
        "case.yaml:29: --set solver.colour=red: solver: unknown key 'colour' (expected one of: "
        "start_time, end_time, output_step, method, rtol, atol, max_step, spectral_radius, "
        "max_steps)"
    )


def test_override_changes_value_text_and_hash():
    doc = case_from_text(BASE, overrides=["components.hoist.linear_density=1.3",
                                          "solver.end_time=2"])
    assert doc.case.components[0].linear_density == 1.3
    assert doc.case.solver.end_time == 2.0
    assert doc.overrides == ("components.hoist.linear_density=1.3", "solver.end_time=2")
    assert doc.source == BASE and doc.text != BASE
    assert doc.sha256 == hashlib.sha256(doc.text.encode()).hexdigest()
    assert doc.sha256 != case_from_text(BASE).sha256
    stored = yaml.safe_load(doc.text)
    assert list(stored) == list(yaml.safe_load(BASE)), "key order is kept"
    assert stored["components"][0]["linear_density"] == 1.3
    assert case_from_text(doc.text).case == doc.case, "the stored text reproduces the case"


def test_load_case_with_overrides(tmp_path):
    path = tmp_path / "demo.yaml"
    path.write_text(BASE, encoding="utf-8")
    doc = load_case(path, overrides=["components.car.mass=800"])
    assert doc.case.components[1].mass == 800.0 and doc.path == path


# --------------------------------------------------------------------------- JSON Schema
def test_schema_file_is_current():
    """Regenerate with `sdsm schema` (or `write_case_schema('schemas/case.schema.json')`)."""
    assert json.loads(SCHEMA_FILE.read_text(encoding="utf-8")) == case_json_schema()


def test_write_case_schema(tmp_path):
    path = write_case_schema(tmp_path / "case.schema.json")
    text = path.read_text(encoding="utf-8")
    assert text == json.dumps(case_json_schema(), indent=2) + "\n"
    assert text == SCHEMA_FILE.read_text(encoding="utf-8")


def test_schema_header():
    schema = case_json_schema()
    assert list(schema)[:3] == ["$schema", "$id", "title"]
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"


def _properties(node, where="#"):
    """Yield ``(where, name, property schema)`` of every object property in the schema."""
    if isinstance(node, dict):
        for name, prop in (node.get("properties") or {}).items():
            yield f"{where}/properties/{name}", name, prop
        for key, value in node.items():
            yield from _properties(value, f"{where}/{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _properties(value, f"{where}/{i}")


def test_every_field_has_a_description():
    schema = case_json_schema()

    def described(prop):
        if "description" in prop:
            return True
        # pydantic drops a field description equal to the referenced model's docstring
        ref = prop.get("$ref", "")
        return ref.startswith("#/$defs/") and "description" in schema["$defs"][ref[8:]]

    missing = [where for where, _, prop in _properties(schema) if not described(prop)]
    assert not missing, f"fields without a description: {missing}"


def test_schema_accepts_the_base_case_and_rejects_a_bad_one():
    jsonschema = pytest.importorskip("jsonschema")
    schema = case_json_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    validator.validate(yaml.safe_load(BASE))
    bad = yaml.safe_load(mutate("linear_density: 1.0", "linear_density: -1.2"))
    assert not validator.is_valid(bad)


def test_every_schema_method_is_in_the_method_table():
    """``solver.method``'s choices are the table of :mod:`sdsm.case.methods`, in its order, and
    every explicit method has a stability extent."""
    import typing

    from sdsm.case.methods import EXPLICIT, METHODS
    from sdsm.case.schema import Solver

    assert typing.get_args(Solver.model_fields["method"].annotation) == tuple(METHODS)
    assert all(METHODS[m].stability > 0 for m in EXPLICIT)
