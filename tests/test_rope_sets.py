"""Rope sets (``rope_set`` on a string, rod or beam): a set of ``n`` identical ropes is the model
of one rope with ``n`` times the density, EA and EI; the result file and the run summary report
the per-rope tension and the per-rope safety factor; bad input gives one-line messages naming
the key path."""
from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

import sdsm
from sdsm.case import case_from_text
from sdsm.case.schema import STEEL_ROPE_DENSITY
from sdsm.errors import CaseError
from sdsm.post.summary import run_summary

CASES = Path(__file__).resolve().parents[1] / "cases"
N = 7
D = 0.013
RHO, EA, EI, MBL = 0.61, 7.3e6, 3.7, 8.9e4  # per rope [kg/m, N, N m^2, N]

CASE = """\
name: ropes
laws:
  travel: {{type: jerk_limited, distance: 4.0, max_speed: 2.0, max_acceleration: 1.0, max_jerk: 2.0, start_time: 0.2}}
components:
  - type: {kind}
    id: hoist
    length: {{offset: 8.0, terms: [{{law: travel}}]}}
{rope}
    damping: 2.0
    trials: 5
{extra}
  - {{type: point_mass, id: car, mass: 800.0}}
  - {{type: support, id: top}}
  - {{type: spring, id: shoe, stiffness: 2.0e4, direction: lateral, ends: [car, ground]}}
interfaces:
  - {{type: join, points: [hoist.end, car]}}
  - {{type: fixed, point: hoist.start}}
solver:
  end_time: {end}
  output_step: 0.01
{results}
"""
EXTRA = {"string": "    tension: {type: gravity, end_mass: car}",
         "rod": "",
         "beam": "    tension: {type: gravity, end_mass: car}"}
STIFF = {"string": (), "rod": (("axial_stiffness", EA),), "beam": (("bending_stiffness", EI),)}


def rope_set(kind: str, **change) -> str:
    keys = {"count": N, "diameter": D, "linear_density_per_rope": RHO}
    keys.update({f"{k}_per_rope": v for k, v in STIFF[kind]})
    keys.update(change)
    return "    rope_set: {" + ", ".join(f"{k}: {v!r}" for k, v in keys.items()) + "}"


def totals(kind: str) -> str:
    rows = [("linear_density", N * RHO)] + [(k, N * v) for k, v in STIFF[kind]]
    return "\n".join(f"    {k}: {v!r}" for k, v in rows)


def text(kind: str, rope: str, end: float = 1.0, results: str = "") -> str:
    return CASE.format(kind=kind, rope=rope, extra=EXTRA[kind], end=end, results=results)


# --------------------------------------------------------------------------- the model
@pytest.mark.parametrize("kind", ["string", "rod", "beam"])
def test_a_set_of_n_ropes_is_one_rope_with_n_times_the_totals(kind):
    """M, G, K and f of the set equal those of one rope with n times rho, EA, EI (to 1e-14
    relative of each matrix's largest entry) at rest, during the acceleration and the cruise."""
    one = sdsm.build(case_from_text(text(kind, totals(kind))))
    ropes_doc = case_from_text(text(kind, rope_set(kind)))
    ropes = sdsm.build(ropes_doc)
    comp = ropes_doc.case.components[0]
    assert comp.linear_density == pytest.approx(N * RHO, rel=1e-15)
    for t in (0.0, 0.9, 2.3):
        for a, b in zip(one.matrices(t), ropes.matrices(t)):
            scale = max(float(np.max(np.abs(a))), 1e-300)
            assert np.max(np.abs(a - b)) <= 1e-14 * scale


# --------------------------------------------------------------------------- results
SAFETY = "results:\n  safety:\n    hoist: {required_factor: 12}"


@pytest.fixture(scope="module")
def rod_run(tmp_path_factory):
    """A rod rope set with its per-rope breaking load, run and written."""
    doc = case_from_text(text("rod", rope_set("rod", minimum_breaking_load_per_rope=MBL),
                              end=1.0, results=SAFETY))
    result = sdsm.run(sdsm.build(doc))
    out = tmp_path_factory.mktemp("ropes") / "ropes.h5"
    sdsm.write(result, doc, out)
    return doc, result, out


def test_result_file_reports_per_rope_tension_and_safety_factor(rod_run):
    """``tension_max_per_rope = tension_max / n`` and ``safety_factor = MBL_rope /
    (tension_max / n)``, which equals the set's ``n MBL_rope / tension_max`` (1e-12)."""
    _, _, out = rod_run
    with h5py.File(out) as f:
        g = f["components/hoist"]
        hi = g["tension"][:].max(axis=1)
        np.testing.assert_allclose(g["tension_max_per_rope"][:], hi / N, rtol=1e-12, atol=0)
        np.testing.assert_allclose(g["safety_factor"][:], MBL / (hi / N), rtol=1e-12, atol=0)
        np.testing.assert_allclose(g["safety_factor"][:], N * MBL / hi, rtol=1e-12, atol=0)
        a = g.attrs
        assert a["rope_count"] == N and a["rope_diameter"] == D
        assert a["max_tension_per_rope"] == pytest.approx(hi.max() / N, rel=1e-12)
        assert a["minimum_breaking_load_per_rope"] == MBL
        assert a["minimum_breaking_load"] == pytest.approx(N * MBL, rel=1e-15)
        assert a["min_safety_factor"] == pytest.approx(MBL / (hi.max() / N), rel=1e-12)
        assert a["required_factor"] == 12 and bool(a["safety_ok"]) == (a["min_safety_factor"]
                                                                      >= 12)


def test_run_summary_reports_per_rope_tension_and_safety_factor(rod_run):
    doc, result, _ = rod_run
    summary = run_summary(result, doc.case)
    lines = {line.quantity: line for line in summary.lines if line.component == "hoist"}
    fields = result.fields({"hoist": np.linspace(0.0, 1.0, doc.case.output.grid_points)})
    hi = np.asarray(fields["hoist"]["tension"]).max(axis=1)
    per = lines["max tension per rope"]
    assert per.value == pytest.approx(hi.max() / N, rel=1e-12) and per.units == "N"
    assert per.where == f"{N} ropes"
    sf = lines["min safety factor per rope"]
    assert sf.value == pytest.approx(MBL / (hi.max() / N), rel=1e-12)
    assert sf.value == pytest.approx(N * MBL / hi.max(), rel=1e-12)
    assert sf.limit == 12.0 and sf.check == "safety"


def test_shipped_traction_elevator_takes_the_breaking_load_from_its_rope_sets():
    doc = sdsm.load_case(CASES / "traction_elevator_axial.yaml")
    by_id = {c.id: c for c in doc.case.components}
    for rope in ("hoist_car", "hoist_cw"):
        rs = by_id[rope].rope_set
        assert rs is not None and doc.case.results.safety[rope].minimum_breaking_load is None
        assert rs.count * rs.minimum_breaking_load_per_rope == 2.4e5
        assert by_id[rope].linear_density == 1.6 and by_id[rope].axial_stiffness == 2.4e7


# --------------------------------------------------------------------------- bad input
ROD = text("rod", rope_set("rod"))
LINE = ROD.splitlines().index(rope_set("rod")) + 1


def error(case_text: str) -> str:
    with pytest.raises(CaseError) as info:
        case_from_text(case_text, name="case.yaml")
    return str(info.value)


def test_the_set_case_loads():
    case_from_text(ROD, name="case.yaml")


@pytest.mark.parametrize("change, expected", [
    ({"count": 0}, "rope_set.count: must be >= 1, got 0"),
    ({"count": 1.5}, "rope_set.count: expected an integer, got 1.5"),
    ({"diameter": 0.0013}, (
        "rope_set.diameter: disagrees with linear_density_per_rope = 0.61 kg/m by more than a "
        "factor 3: the density is 100 times that of a steel wire rope of this diameter (about "
        "0.00608 kg/m, 0.36 kg/m per cm^2 of d^2); check the units (d in m, density per rope "
        "in kg/m), got 0.0013")),
    ({"linear_density_per_rope": 0.061}, (
        "rope_set.diameter: disagrees with linear_density_per_rope = 0.061 kg/m by more than a "
        "factor 3: the density is 1/9.97 of that of a steel wire rope of this diameter (about "
        "0.608 kg/m, 0.36 kg/m per cm^2 of d^2); check the units (d in m, density per rope "
        "in kg/m), got 0.013")),
    ({"bending_stiffness_per_rope": 3.7}, (
        "rope_set.bending_stiffness_per_rope: a rod does not use the bending stiffness EI "
        "[N m^2]: leave bending_stiffness_per_rope out, got 3.7")),
])
def test_bad_rope_set(change, expected):
    assert error(text("rod", rope_set("rod", **change))) == \
        f"case.yaml:{LINE}: components.hoist.{expected}"


def test_diameter_check_bounds():
    """The check refuses only beyond a factor 3 of STEEL_ROPE_DENSITY d^2, both ways."""
    typical = STEEL_ROPE_DENSITY * D * D
    for rho in (typical * 2.99, typical / 2.99):
        case_from_text(text("rod", rope_set("rod", linear_density_per_rope=rho)))
    for rho in (typical * 3.01, typical / 3.01):
        with pytest.raises(CaseError, match=r"rope_set\.diameter: disagrees"):
            case_from_text(text("rod", rope_set("rod", linear_density_per_rope=rho)))


@pytest.mark.parametrize("change", [{"diameter": 1e-200}, {"linear_density_per_rope": 1e-300},
                                    {"diameter": 1e300}])
def test_extreme_diameters_and_densities_are_refused_by_the_check(change):
    """d^2 of a tiny diameter underflows and a ratio of extremes overflows: the check works in
    logarithms and still gives its one-line message (found by tests/test_fuzz.py)."""
    message = error(text("rod", rope_set("rod", **change)))
    assert message.startswith(f"case.yaml:{LINE}: components.hoist.rope_set.diameter: "
                              "disagrees with linear_density_per_rope = ")
    assert "\n" not in message


def test_set_and_totals_both_given():
    both = ROD.replace(rope_set("rod"), rope_set("rod") + "\n    linear_density: 4.27")
    assert error(both) == (
        f"case.yaml:{LINE}: components.hoist.rope_set: gives linear_density per rope besides "
        "the component's linear_density: give the total or the rope set, not both")


def test_set_without_the_stiffness_its_type_needs():
    bare = text("rod", rope_set("string"))
    assert error(bare) == (
        f"case.yaml:{LINE}: components.hoist.rope_set.axial_stiffness_per_rope: required key "
        "missing: a rod needs the axial stiffness EA [N] of one rope")


def test_breaking_load_in_both_places():
    case = text("rod", rope_set("rod", minimum_breaking_load_per_rope=MBL),
                results="results:\n  safety:\n    hoist: {minimum_breaking_load: 6.2e5}")
    line = case.splitlines().index("    hoist: {minimum_breaking_load: 6.2e5}") + 1
    assert error(case) == (
        f"case.yaml:{line}: results.safety.hoist.minimum_breaking_load: 'hoist' is a rope set "
        "with minimum_breaking_load_per_rope: give the breaking load there or here, not both, "
        "got 620000.0")


def test_breaking_load_in_neither_place():
    case = text("rod", rope_set("rod"), results=SAFETY)
    line = case.splitlines().index("    hoist: {required_factor: 12}") + 1
    assert error(case) == (
        f"case.yaml:{line}: results.safety.hoist.minimum_breaking_load: required key missing "
        "(or give the rope set's minimum_breaking_load_per_rope)")
