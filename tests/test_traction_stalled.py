"""Traction traced through joins of rope ends, and the EN 81-50 car-stalled condition."""
from __future__ import annotations

import math
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from sdsm.case import case_from_text
from sdsm.case.results import sheave_ropes
from sdsm.cli.app import app
from sdsm.errors import CaseError
from sdsm.post.traction_results import stalled_check

CASES = Path(__file__).resolve().parents[1] / "cases"
G = 9.81
BETA, GAMMA = 1.745, 0.524
BASE = (CASES / "traction_elevator_axial.yaml").read_text().split("\nresults:\n")[0] + "\n"
GROOVE = "groove: {type: undercut, angle: 1.745, seat_angle: 0.524}"
STRUCTURAL = ("  method: generalized_alpha\n  max_step: 0.002\n  spectral_radius: 0.8\n")


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def results(extra=""):
    return ("results:\n  traction:\n    - {sheave: traction, wrap_angle: 3.14159, "
            f"{GROOVE}{extra}}}\n")


def fixed_step(text, end_time):
    """The same run on a fixed step (an adaptive step would differ with the coordinates)."""
    text = text.replace("end_time: 14.0", f"end_time: {end_time}")
    return text.replace("  method: Radau\n  rtol: 1.0e-6\n  atol: 1.0e-6\n", STRUCTURAL)


def split_car_rope(text):
    """The car's hoist rope as two parallel ropes of half the density, stiffness and damping
    (two of its set of four ropes each); the second reaches the sheave only through the first
    one's start (and the car through its end)."""
    start = text.index("  - type: rod\n    id: hoist_car\n")
    end = text.index("  - type: rod\n    id: hoist_cw\n")
    rope = text[start:end]
    assert rope.count("{count: 4, ") == 1 and rope.count("damping: 10.0") == 1
    rope = rope.replace("{count: 4, ", "{count: 2, ").replace("damping: 10.0", "damping: 5.0")
    text = text[:start] + rope.replace("id: hoist_car", "id: hoist_a") + rope.replace(
        "id: hoist_car", "id: hoist_b") + text[end:]
    return text.replace(
        "  - {type: join, points: [traction.left, hoist_car.start]}\n",
        "  - {type: join, points: [traction.left, hoist_a.start]}\n"
        "  - {type: join, points: [hoist_b.start, hoist_a.start]}\n").replace(
        "  - {type: join, points: [hoist_car.end, car]}\n",
        "  - {type: join, points: [hoist_a.end, car]}\n"
        "  - {type: join, points: [hoist_b.end, hoist_a.end]}\n")


def run(tmp_path, name, text, *sets):
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    out = tmp_path / f"{name}.h5"
    res = invoke("run", path, "-o", out, "--quiet", *[a for s in sets for a in ("--set", s)])
    assert res.exit_code == 0, res.output
    return out, res


# --------------------------------------------------------------------------- tracing
def test_ropes_reached_through_a_chain_of_rope_end_joins():
    text = split_car_rope(BASE).replace(
        "  - {type: join, points: [hoist_b.start, hoist_a.start]}\n",
        "  - {type: join, points: [hoist_b.start, hoist_c.start]}\n"
        "  - {type: join, points: [hoist_c.start, hoist_a.start]}\n")
    text = text.replace("  - type: rod\n    id: hoist_cw\n", "  - {type: rod, id: hoist_c, "
                        "length: 2.0, linear_density: 0.1, axial_stiffness: 1.0e6}\n"
                        "  - type: rod\n    id: hoist_cw\n")
    case = case_from_text(text + results()).case
    assert sheave_ropes(case, "traction") == {
        "left": [("hoist_a", "start"), ("hoist_c", "start"), ("hoist_b", "start")],
        "right": [("hoist_cw", "start")]}


def test_parallel_ropes_through_joins_match_the_single_rope(tmp_path):
    """Two half ropes (one reaching the sheave only through the other's start) are the same
    system as the one rope: the traced tensions on both sides, the ratio and the margin agree
    with the direct-join case to round-off over the first 2.5 s (the car accelerates from
    t = 1 s): within 5e-9 (measured 4.6e-10 on the tensions and ratio, 9e-10 on the
    margin; the two models reduce and solve different systems of equations)."""
    one, _ = run(tmp_path, "one", fixed_step(BASE, 2.5) + results())
    two, _ = run(tmp_path, "two", fixed_step(split_car_rope(BASE), 2.5) + results())
    with h5py.File(one) as f, h5py.File(two) as g:
        a, b = f["traction/traction"], g["traction/traction"]
        assert b.attrs["ropes"] == '{"left": ["hoist_a.start", "hoist_b.start"], ' \
                                   '"right": ["hoist_cw.start"]}'
        for key in ("tension_left", "tension_right", "ratio", "margin"):
            np.testing.assert_allclose(b[key][:], a[key][:], rtol=5e-9, err_msg=key)
        assert a["ratio"][:].max() > a["ratio"][0] + 0.05   # the dynamics are in the check
        # each half rope carries half the car side
        half = g["components/hoist_b/tension"][:, 0]
        np.testing.assert_allclose(2 * half, a["tension_left"][:], rtol=5e-9)


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace("  - {type: join, points: [traction.right, hoist_cw.start]}\n",
                         "  - {type: join, points: [hoist_cw.start, car_shackle]}\n"
                         "  - {type: join, points: [car_shackle, traction.right]}\n")
     .replace("  - {type: point_mass, id: cw,", "  - {type: point_mass, id: car_shackle, "
              "mass: 5.0}\n  - {type: point_mass, id: cw,"),
     "results.traction[0].sheave: sheave 'traction': its right point ('traction.right') is "
     "joined to 'car_shackle', which is not a rope end"),
    (lambda t: t.replace("  - {type: join, points: [traction.right, hoist_cw.start]}\n", ""),
     "results.traction[0].sheave: sheave 'traction' has no rope joined to its right point "
     "('traction.right', directly or through other rope ends)"),
])
def test_a_side_no_rope_reaches_is_one_line_naming_the_sheave(edit, message):
    with pytest.raises(CaseError) as err:
        case_from_text(edit(BASE) + results(), name="case.yaml")
    text = str(err.value)
    assert text.startswith("case.yaml:") and message in text and "\n" not in text


# --------------------------------------------------------------------------- stalled car
def f_groove(mu):
    return mu * 4 * (math.cos(GAMMA / 2) - math.sin(BETA / 2)) / (
        math.pi - BETA - GAMMA - math.sin(BETA) + math.sin(GAMMA))


def test_stalled_car_by_hand_on_the_shipped_case(tmp_path):
    """Counterweight on its buffers at the top of the trip (t = 0: car side ropes 8 m hoist +
    36 m compensating, counterweight side 32 m hoist): T1 = (m_car + 1.6 (8 + 36) + 660 / 2) g
    (the free pit sheave splits its 60 kg and the 600 kg tension weight equally), T2 =
    1.6 x 32 g; f from the undercut groove with mu = 0.2. With the case's 1500 kg car the
    ratio is 37.12, the empty 1100 kg car 29.30, both far above exp(f pi) = 3.650: the ropes
    slip as EN 81-50 requires."""
    text = BASE.replace("end_time: 14.0", "end_time: 0.2")
    out, res = run(tmp_path, "stalled", text + results(
        ", stalled: {counterweight: cw, masses: {car: 1100.0}}"))
    car, cw = (1100 + 1.6 * (8 + 36) + 330) * G, 1.6 * 32 * G
    limit = math.exp(f_groove(0.2) * 3.14159)
    assert limit == pytest.approx(3.650, abs=1e-3)
    with h5py.File(out) as f:
        s = f["traction/traction/stalled"]
        assert s["tension_car"][()] == pytest.approx(car, rel=1e-12)
        assert s["tension_counterweight"][()] == pytest.approx(cw, rel=1e-12)
        assert s["ratio"][()] == pytest.approx(1500.4 / 51.2, rel=1e-12)
        assert s["margin"][()] == pytest.approx(1 - limit / (1500.4 / 51.2), rel=1e-12)
        assert s.attrs["friction_factor"] == pytest.approx(f_groove(0.2), rel=1e-12)
        assert s.attrs["friction_factor"] == pytest.approx(2 * f["traction/traction"].attrs[
            "friction_factor"], rel=1e-12)
        assert s.attrs["limit"] == pytest.approx(limit, rel=1e-12)
        assert s.attrs["slips"] and s.attrs["car_side"] == "left" and s.attrs["time"] == 0.0
        assert [s[k].attrs["units"] for k in ("tension_car", "tension_counterweight", "ratio",
                                              "margin")] == ["N", "N", "1", "1"]
        readme = {}   # the README layout block documents every dataset with its units
        for line in (CASES.parent / "README.md").read_text().splitlines():
            cols = line.split()
            if cols and cols[0].startswith("/traction/<sheave>/stalled/"):
                readme[cols[0].replace("<sheave>", "traction")] = cols[2]
        assert "/traction/traction/stalled/" in readme
        for name, ds in s.items():
            assert readme[ds.name] == ds.attrs["units"], name
    assert "car stalled at traction (counterweight on its buffers, t = 0 s): ratio 29.3" \
        in res.stdout and "the ropes slip, as EN 81-50 requires" in res.stdout
    out, res = run(tmp_path, "held", text + results(
        ", stalled: {counterweight: cw, friction_coefficient: 1.5}"))
    with h5py.File(out) as f:
        s = f["traction/traction/stalled"]
        assert s["ratio"][()] == pytest.approx(1900.4 / 51.2, rel=1e-12)
        assert not s.attrs["slips"] and s["margin"][()] < 0   # exp(f pi) = 720
    assert "traction still HOLDS (EN 81-50 requires the ropes to slip)" in res.stdout


def test_stalled_instant_is_where_the_counterweight_is_lowest():
    """Along a trip the instant is the output time with the counterweight's ropes longest;
    the tensions follow the lengths of that time."""
    spec = case_from_text(BASE + results(", stalled: {counterweight: cw}")).case
    lengths = {"hoist_car": np.array([20.0, 10.0, 4.0, 6.0]),
               "comp_car": np.array([24.0, 34.0, 40.0, 38.0])}
    lengths["hoist_cw"], lengths["comp_cw"] = 40 - lengths["hoist_car"], 40 - lengths["comp_car"]

    def at(k):
        return lengths if k is None else {r: float(v[k]) for r, v in lengths.items()}

    k, t, factor, limit = stalled_check(spec, spec.results.traction[0], at)
    assert k == 2 and t.counterweight_ropes == ("hoist_cw",)
    assert t.tension_car == pytest.approx((1500 + 1.6 * 44 + 330) * G, rel=1e-12)
    assert t.tension_counterweight == pytest.approx(1.6 * 36 * G, rel=1e-12)


@pytest.mark.parametrize("extra, edit, message", [
    (", stalled: {counterweight: cw}", lambda t: t.replace(GROOVE, "friction_factor: 0.2"),
     "results.traction[0].stalled: needs groove"),
    (", stalled: {counterweight: pit}", None,
     "results.traction[0].stalled.counterweight: 'pit' is not a point mass or rigid body id"),
    (", stalled: {counterweight: cw, masses: {hoist_car: 3.0}}", None,
     "results.traction[0].stalled.masses.hoist_car: 'hoist_car' is not a point mass"),
    (", stalled: {counterweight: tension_weight}", None,
     "results.traction[0].stalled: sheave 'traction': the counterweight 'tension_weight' hangs "
     "from both sides"),
    (", stalled: {counterweight: cw}",
     lambda t: t.replace("  - {type: join, points: [pit, tension_weight]}\n",
                         "  - {type: fixed, point: pit, directions: [axial]}\n").replace(
         "  - {type: point_mass, id: tension_weight, description: Tension weight on the pit "
         "sheave axle., mass: 600.0}\n", ""),
     "results.traction[0].stalled: sheave 'traction': the axle of sheave 'pit' is fixed"),
])
def test_bad_stalled_input(extra, edit, message):
    text = BASE + results(extra)
    with pytest.raises(CaseError) as err:
        case_from_text(edit(text) if edit else text, name="case.yaml")
    assert str(err.value).startswith("case.yaml:") and message in str(err.value)


# --------------------------------------------------------------------------- one read
def test_traction_reuses_the_tension_ends_of_the_one_pass_evaluation(tmp_path, monkeypatch):
    """Writing the results never reads a rope's tension field back from the file: the
    evaluation takes the blocks as they are computed, the traction check takes its end columns
    from that one pass, and its tensions are those columns."""
    import sdsm

    doc = sdsm.load_case(CASES / "traction_elevator_axial.yaml",
                         ["solver.end_time=0.3", "results.ride=null"])
    result = sdsm.run(sdsm.build(doc))
    reads = []
    original = h5py.Dataset.__getitem__

    def counted(self, key):
        reads.append(self.name)
        return original(self, key)

    monkeypatch.setattr(h5py.Dataset, "__getitem__", counted)
    path = sdsm.write(result, doc, tmp_path / "r.h5")
    monkeypatch.undo()
    for rope in ("hoist_car", "hoist_cw", "comp_car", "comp_cw"):
        assert reads.count(f"/components/{rope}/tension") == 0, rope
    with h5py.File(path) as f:
        g = f["traction/traction"]
        np.testing.assert_array_equal(g["tension_left"][:], f["components/hoist_car/tension"][:, 0])
        np.testing.assert_array_equal(g["tension_right"][:], f["components/hoist_cw/tension"][:, 0])


# --------------------------------------------------------------------------- study metric
def test_study_maps_the_stalled_margin_over_car_mass(tmp_path, monkeypatch):
    """stalled_margin = 1 - exp(f alpha) / ratio with ratio = (m_car + 1.6 x 44 + 330) / (1.6 x
    32), by hand for each car mass; a study without a stalled check is refused."""
    from sdsm.batch.summary import read_summary_csv

    monkeypatch.chdir(tmp_path)
    Path("base.yaml").write_text(BASE.replace("end_time: 14.0", "end_time: 0.1")
                                 + results(", stalled: {counterweight: cw}"))
    Path("study.yaml").write_text(
        "base: base.yaml\nparameters:\n  - {path: components.car.mass, values: [1300.0, 1500.0]}"
        "\nmetrics:\n  - {name: stalled, quantity: stalled_margin}\n"
        "  - {name: at_traction, quantity: stalled_margin.traction}\n")
    res = invoke("sweep", "study.yaml", "-o", "out")
    assert res.exit_code == 0, res.output
    limit = math.exp(f_groove(0.2) * 3.14159)
    for row, mass in zip(read_summary_csv("out/summary.csv"), (1300.0, 1500.0)):
        hand = 1 - limit / ((mass + 1.6 * 44 + 330) / (1.6 * 32))
        assert row["stalled"] == row["at_traction"] == pytest.approx(hand, rel=1e-12)
    Path("base.yaml").write_text(BASE + results())
    res = invoke("sweep", "study.yaml", "-o", "out2")
    assert res.exit_code == 2
    assert ("stalled_margin needs a car-stalled check in the base case "
            "(results.traction[...].stalled); it has none") in res.stderr
