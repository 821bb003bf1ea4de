"""Study files: validation messages, expansion (grid, zip, spaced and sampled values), per-case
validation at plan time, and the committed JSON Schema."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sdsm.batch.study import (
    StudyError,
    expand,
    load_study,
    parameter_values,
    plan_study,
    study_json_schema,
)

ROOT = Path(__file__).resolve().parents[1]
SCHEMA_FILE = ROOT / "schemas" / "study.schema.json"
BASE_CASE = ROOT / "cases" / "hanging_short.yaml"


def write_study(tmp_path: Path, text: str, name: str = "study.yaml") -> Path:
    (tmp_path / "base.yaml").write_text(BASE_CASE.read_text(encoding="utf-8"), encoding="utf-8")
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def errors_of(path: Path, *, plan: bool = False) -> list[str]:
    with pytest.raises(StudyError) as info:
        doc = load_study(path)
        if plan:
            plan_study(doc)
    assert info.value.exit_code == 2
    return info.value.errors


GRID = """\
base: base.yaml
parameters:
  - path: components.car.mass
    values: [1500, 2500]
  - path: components.hoist.linear_density
    values: {linspace: [2.0, 3.0, 3]}
metrics:
  - {name: car_max, quantity: bodies.car.lateral.displacement, reduce: max_abs}
"""


def test_grid_expansion_first_parameter_slowest(tmp_path):
    doc = load_study(write_study(tmp_path, GRID))
    cases = expand(doc)
    assert [i for i, _ in cases] == list(range(6))
    assert cases[0][1] == ("components.car.mass=1500", "components.hoist.linear_density=2.0")
    assert cases[1][1] == ("components.car.mass=1500", "components.hoist.linear_density=2.5")
    assert cases[5][1] == ("components.car.mass=2500", "components.hoist.linear_density=3.0")
    plan = plan_study(doc)
    assert [c.doc.case.components[1].mass for c in plan.cases] == [1500, 1500, 1500,
                                                                   2500, 2500, 2500]
    assert len({c.sha256 for c in plan.cases}) == 6
    assert doc.name == "study"


def test_zip_logspace_and_exact_float_overrides(tmp_path):
    doc = load_study(write_study(tmp_path, """\
base: base.yaml
combine: zip
parameters:
  - path: components.guide.stiffness
    values: {logspace: [1.0e3, 1.0e5, 3]}
  - path: components.car.mass
    values: [1000.1, 2000.2, 3000.3]
"""))
    cases = expand(doc)
    assert len(cases) == 3
    stiffness = [c.doc.case.components[2].stiffness for c in plan_study(doc).cases]
    assert stiffness == pytest.approx([1e3, 1e4, 1e5], rel=1e-14)
    assert [c.doc.case.components[1].mass for c in plan_study(doc).cases] == [1000.1, 2000.2,
                                                                              3000.3]


def test_random_and_latin_hypercube_are_seeded(tmp_path):
    text = """\
base: base.yaml
seed: {seed}
combine: zip
parameters:
  - path: components.car.mass
    values: {{random: {{low: 1000, high: 2000, n: 8}}}}
  - path: components.hoist.linear_density
    values: {{latin_hypercube: {{low: 2.0, high: 3.0, n: 8}}}}
"""
    a = load_study(write_study(tmp_path, text.format(seed=7), "a.yaml"))
    b = load_study(write_study(tmp_path, text.format(seed=7), "b.yaml"))
    c = load_study(write_study(tmp_path, text.format(seed=8), "c.yaml"))
    assert expand(a) == expand(b)
    assert expand(a) != expand(c)
    masses = parameter_values(a.study, 0)
    assert all(1000 <= m < 2000 for m in masses)
    lhs = np.array(parameter_values(a.study, 1))
    # one sample in each of the 8 strata of [2, 3)
    assert sorted(np.floor((lhs - 2.0) * 8).astype(int)) == list(range(8))


def test_no_parameters_is_the_base_case(tmp_path):
    doc = load_study(write_study(tmp_path, "base: base.yaml\n"))
    assert expand(doc) == [(0, ())]
    assert plan_study(doc).cases[0].doc.text == BASE_CASE.read_text(encoding="utf-8")


@pytest.mark.parametrize("text, expected", [
    pytest.param("base: base.yaml\nparameters:\n  - path: components.car.mass\n",
                 "study.yaml:3: parameters[0].values: required key missing",
                 id="values-missing"),
    pytest.param("base: base.yaml\ncombine: cross\n",
                 "study.yaml:2: combine: expected one of: grid, zip, got 'cross'",
                 id="bad-combine"),
    pytest.param("base: base.yaml\nseeds: 3\n",
                 "study.yaml:2: unknown key 'seeds'", id="unknown-key"),
    pytest.param("base: base.yaml\ncombine: zip\nparameters:\n"
                 "  - {path: components.car.mass, values: [1, 2]}\n"
                 "  - {path: components.guide.stiffness, values: [1, 2, 3]}\n",
                 "study.yaml:5: parameters[1].values: combine: zip needs the same number of "
                 "values for every parameter: parameters[0] has 2, parameters[1] has 3",
                 id="zip-lengths"),
    pytest.param("base: base.yaml\nparameters:\n"
                 "  - {path: components.car.mass, values: {logspace: [0, 10, 3]}}\n",
                 "study.yaml:3: parameters[0].values.logspace: a and b must be > 0 (the values, "
                 "not exponents)", id="logspace-zero"),
    pytest.param("base: base.yaml\nmetrics:\n"
                 "  - {name: m, quantity: bodies.car.lateral.displacement}\n",
                 "study.yaml:3: metrics[0].reduce: required for bodies.car.lateral.displacement: "
                 "one of max, min, max_abs, rms, value_at", id="metric-no-reduce"),
    pytest.param("base: base.yaml\nmetrics:\n"
                 "  - {name: m, quantity: components.hoist.tension, reduce: value_at, at: 0.5}\n",
                 "study.yaml:3: metrics[0].time: reduce: value_at needs a time [s]",
                 id="value-at-without-time"),
    pytest.param("base: base.yaml\nmetrics:\n"
                 "  - {name: m, quantity: components.hoist.tension, reduce: max, at: 1.5}\n",
                 "study.yaml:3: metrics[0].at: must be <= 1, got 1.5", id="at-outside"),
    pytest.param("base: base.yaml\nmetrics:\n"
                 "  - {name: f, quantity: first_frequency, reduce: max}\n",
                 "study.yaml:3: metrics[0].reduce: must be null for first_frequency (a single "
                 "number)", id="modal-reduce"),
    pytest.param("base: missing.yaml\n",
                 "study.yaml:1: base: no such case file", id="base-missing"),
])
def test_bad_study_messages(tmp_path, monkeypatch, text, expected):
    monkeypatch.chdir(tmp_path)
    write_study(tmp_path, text)
    errors = errors_of(Path("study.yaml"))
    assert errors[0].startswith(expected), errors


def test_parameter_path_missing_in_base_case(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_study(tmp_path, """\
base: base.yaml
parameters:
  - path: components.car.mas
    values: [1, 2]
  - path: components.cab.mass
    values: [1, 2]
""")
    assert errors_of(Path("study.yaml"), plan=True) == [
        "study.yaml:3: parameters[0].path: 'components.car.mas' does not exist in the base "
        "case base.yaml (no key 'mas' in components.car; keys: type, id, mass)",
        "study.yaml:5: parameters[1].path: 'components.cab.mass' does not exist in the base "
        "case base.yaml (no item 'cab' in components; known ids: hoist, car, guide)",
    ]


def test_invalid_cases_reported_per_case_before_running(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_study(tmp_path, """\
base: base.yaml
parameters:
  - path: components.car.mass
    values: [2000, -5]
  - path: solver.end_time
    values: [1.0, -1.0]
""")
    errors = errors_of(Path("study.yaml"), plan=True)
    assert errors == [
        "case 1 (components.car.mass=2000, solver.end_time=-1.0): base.yaml:42: --set "
        "solver.end_time=-1.0: solver.end_time: must exceed solver.start_time (0.0), got -1.0",
        "case 2 (components.car.mass=-5, solver.end_time=1.0): base.yaml:23: --set "
        "components.car.mass=-5: components.car.mass: must be > 0, got -5.0",
        "case 3 (components.car.mass=-5, solver.end_time=-1.0): base.yaml:23: --set "
        "components.car.mass=-5: components.car.mass: must be > 0, got -5.0",
    ]


def test_metric_naming_an_unknown_component(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_study(tmp_path, "base: base.yaml\nmetrics:\n"
                "  - {name: m, quantity: components.rope.tension, reduce: max}\n"
                "  - {name: n, quantity: bodies.car.axial.displacement, reduce: max}\n")
    assert errors_of(Path("study.yaml"), plan=True) == [
        "study.yaml:3: metrics[0].quantity: no distributed component 'rope' in the base case "
        "(components: hoist)",
        "study.yaml:4: metrics[1].quantity: body 'car' has no axial motion (it has: lateral)",
    ]


def test_example_studies_plan():
    for name in ("hanging_sweep.yaml", "travel_bench.yaml"):
        plan = plan_study(load_study(ROOT / "cases" / "studies" / name))
        assert len(plan.cases) == {"hanging_sweep.yaml": 4, "travel_bench.yaml": 200}[name]


def test_study_schema_file_is_current():
    """Regenerate with `python -c "from sdsm.batch.study import write_study_schema;
    write_study_schema('schemas/study.schema.json')"`."""
    assert json.loads(SCHEMA_FILE.read_text(encoding="utf-8")) == study_json_schema()


def test_study_schema_describes_every_property_and_accepts_the_examples():
    schema = study_json_schema()
    for name, definition in [("Study", schema), *schema["$defs"].items()]:
        for key, prop in definition.get("properties", {}).items():
            assert "description" in prop, f"{name}.{key}"
    jsonschema = pytest.importorskip("jsonschema")
    from sdsm.case.yamlio import parse_yaml

    validator = jsonschema.Draft202012Validator(schema)
    for name in ("hanging_sweep.yaml", "travel_bench.yaml"):
        data, _ = parse_yaml((ROOT / "cases" / "studies" / name).read_text(encoding="utf-8"), name)
        validator.validate(data)
    assert not validator.is_valid({"base": "x.yaml", "combine": "cross"})


def test_case_text_is_the_python_emitters_text():
    """The text a study writes for each case (libyaml's emitter, sdsm.batch.study.case_text)
    is byte for byte the text of sdsm.case.yamlio.dump_yaml, on every shipped case under an
    override and on the cases of the shipped studies (else a study's case hashes would not be
    those of the same case text run alone)."""
    from sdsm.batch.study import case_text
    from sdsm.case.loader import load_case
    from sdsm.case.yamlio import dump_yaml

    docs = [load_case(p, overrides=("solver.end_time=0.5",))
            for p in sorted((ROOT / "cases").glob("*.yaml"))]
    for study in sorted((ROOT / "cases" / "studies").glob("*.yaml")):
        docs += [c.doc for c in plan_study(load_study(study), check=False).cases[:3]]
    assert len(docs) >= 15
    for doc in docs:
        assert case_text(doc.data) == dump_yaml(doc.data), doc.overrides
