"""Engineering results written with a run: traction tied to the model's sheaves, rope safety,
compression of axial models, fatigue tables, CSV export and xarray access."""
from __future__ import annotations

import csv
import math
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import sdsm
from sdsm.case import case_from_text
from sdsm.cli.app import app
from sdsm.errors import CaseError
from sdsm.post.channels import read_channel
from sdsm.post.evaluate import scalars
from sdsm.post.rainflow import rainflow

CASES = Path(__file__).resolve().parents[1] / "cases"
G = 9.81
BETA, GAMMA = 1.745, 0.524          # undercut and seat angle [rad] of the groove below
# the shipped case's results: section: undercut groove, hoist ropes of 2.4e5 N breaking load
# with 12 required, rainflow tables at xi = 0.5, ride of the car


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def traction_run(tmp_path_factory):
    """The traction elevator case with a results: section, run through the CLI."""
    d = tmp_path_factory.mktemp("traction")
    case = d / "traction.yaml"
    case.write_text((CASES / "traction_elevator_axial.yaml").read_text())
    out = d / "traction.h5"
    res = invoke("run", case, "-o", out, "--quiet")
    assert res.exit_code == 0, res.output
    return case, out, res


# --------------------------------------------------------------------------- traction
def test_traction_from_the_sheaves_ropes_static_ratio_by_hand(traction_run):
    _, out, res = traction_run
    with h5py.File(out) as f:
        g = f["traction/traction"]
        left, right, ratio = g["tension_left"][:], g["tension_right"][:], g["ratio"][:]
        # at rest: each side carries its body, its hoist rope below the sheave and its
        # compensating rope, and half of the tension weight plus pit sheave (600 + 60 kg)
        car_side = 1500 + 1.6 * 8 + 1.6 * 36 + 660 / 2
        cw_side = 1700 + 1.6 * 32 + 1.6 * 4 + 660 / 2
        assert left[0] == pytest.approx(car_side * G, rel=1e-6)
        assert right[0] == pytest.approx(cw_side * G, rel=1e-6)
        assert ratio[0] == pytest.approx(cw_side / car_side, rel=1e-6)   # 1.0985
        # EN 81-50 undercut groove with mu = 0.1 (car loading)
        f_groove = 0.1 * 4 * (math.cos(GAMMA / 2) - math.sin(BETA / 2)) / (
            math.pi - BETA - GAMMA - math.sin(BETA) + math.sin(GAMMA))
        limit = math.exp(f_groove * 3.14159)
        assert g.attrs["friction_factor"] == pytest.approx(f_groove, rel=1e-12)
        assert g.attrs["limit"] == pytest.approx(limit, rel=1e-12)
        np.testing.assert_allclose(ratio, np.maximum(left, right) / np.minimum(left, right))
        np.testing.assert_allclose(g["margin"][:], 1 - ratio / limit)
        k = int(np.argmax(ratio))
        assert g.attrs["worst_time"] == f["time"][k]
        assert g.attrs["worst_margin"] == pytest.approx(1 - ratio[k] / limit, rel=1e-12)
        assert ratio[k] > ratio[0] + 0.1       # the trip's dynamics raise the ratio
        assert g.attrs["holds"]
        assert scalars(f)["traction_margin"] == g.attrs["worst_margin"]
    assert "traction at traction: worst ratio" in res.stdout and "traction holds" in res.stdout


def test_a_trip_that_would_slip_is_flagged(traction_run, tmp_path):
    case, _, _ = traction_run
    out = tmp_path / "slip.h5"
    # f alpha = 0.03 pi: exp = 1.099 is above the static ratio 1.0985 but below the ratio
    # while the car accelerates
    res = invoke("run", case, "-o", out, "--quiet", "--set", "solver.end_time=3.0",
                 "--set", "results.traction.0={sheave: traction, wrap_angle: 3.14159, "
                 "friction_factor: 0.03}")
    assert res.exit_code == 0, res.output
    assert "traction LOST (the rope would slip)" in res.stdout
    with h5py.File(out) as f:
        g = f["traction/traction"]
        assert g["margin"][0] > 0 and g.attrs["worst_margin"] < 0 and not g.attrs["holds"]
        assert scalars(f)["traction_lost"] == 1.0


# --------------------------------------------------------------------------- rope safety
def test_safety_factor_and_min_tension_of_every_rope(traction_run):
    _, out, res = traction_run
    with h5py.File(out) as f:
        g = f["components/hoist_car"]
        tension = g["tension"][:]
        np.testing.assert_array_equal(g["tension_min"][:], tension.min(axis=1))
        np.testing.assert_array_equal(g["tension_max"][:], tension.max(axis=1))
        np.testing.assert_allclose(g["safety_factor"][:], 2.4e5 / tension.max(axis=1))
        assert g.attrs["min_safety_factor"] == pytest.approx(2.4e5 / tension.max(), rel=1e-12)
        assert g.attrs["min_safety_factor"] < 12 and not g.attrs["safety_ok"]
        i, j = np.unravel_index(np.argmin(tension), tension.shape)
        assert g.attrs["min_tension"] == tension[i, j]
        assert g.attrs["min_tension_time"] == f["time"][i] and not g.attrs["compression"]
        assert f["components/hoist_cw"].attrs["min_safety_factor"] < 12
        for rope in ("comp_car", "comp_cw"):   # no breaking load: tensions only
            assert "min_tension" in f[f"components/{rope}"].attrs
            assert "safety_factor" not in f[f"components/{rope}"]
        # static tension at the car end of the car's hoist rope: everything below the hitch
        assert g["tension"][0, -1] == pytest.approx((1500 + 1.6 * 36 + 330) * G, rel=1e-6)
    shown = [line for line in res.stdout.splitlines() if "min safety factor" in line]
    assert any("hoist_car" in line and line.endswith(": >= 12 FAIL") for line in shown), shown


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
solver: {end_time: 10.0, output_step: 0.01, method: generalized_alpha, max_step: 0.005}
"""


def test_axial_model_in_compression_runs_to_the_end_and_flags_it(tmp_path):
    case = tmp_path / "pushed.yaml"
    case.write_text(PUSHED)
    out = tmp_path / "pushed.h5"
    res = invoke("run", case, "-o", out, "--quiet")
    assert res.exit_code == 0, res.output
    with h5py.File(out) as f:
        assert f["time"][-1] == 10.0
        g = f["components/rope"]
        # car on a spring k = EA/l: the car end carries T = m g - r t + (r/w) sin(w t) with
        # r = 1000 N/s, w = sqrt(k/m) = 20 rad/s; it crosses zero near t = 4.905 s and ends
        # within r/w = 50 N of m g - 10000 N = -5095 N
        assert g.attrs["compression"]
        assert g.attrs["min_tension"] == pytest.approx(500 * G - 10000, abs=1000 / 20 + 5)
        assert g.attrs["min_tension"] < 500 * G - 10000 + 1000 / 20 - 5 < 0
        assert g.attrs["min_tension_xi"] == 1.0 and g.attrs["min_tension_time"] > 9.8
        assert g.attrs["first_compression_time"] == pytest.approx(4.905, abs=0.06)
        np.testing.assert_array_equal(g["tension_min"][:] < 0, f["time"][:] >=
                                      g.attrs["first_compression_time"])
        assert scalars(f)["compression"] == 1.0
    assert "COMPRESSION from t = " in res.stdout


# --------------------------------------------------------------------------- fatigue
def test_rainflow_tables_at_the_ends_and_chosen_positions(traction_run):
    _, out, _ = traction_run
    with h5py.File(out) as f:
        fat = f["components/hoist_car/fatigue"]
        assert sorted(fat) == ["0.5", "end", "top"]
        for name, channel in (("top", "hoist_car.tension@top"), ("end", "hoist_car.tension@end"),
                              ("0.5", "hoist_car.tension@0.5")):
            table = rainflow(read_channel(out, channel))
            g = fat[name]
            assert table.shape[0] > 10
            np.testing.assert_array_equal(np.column_stack([g["range"][:], g["mean"][:],
                                                           g["count"][:]]), table)
            assert [g[k].attrs["units"] for k in ("range", "mean", "count")] == ["N", "N", "1"]
            assert g["range"].dims[0][0] == g["cycle"]


# --------------------------------------------------------------------------- exports
def test_export_csv_of_named_channels(traction_run, tmp_path):
    _, out, _ = traction_run
    target = tmp_path / "x.csv"
    res = invoke("export", out, "--csv", "car.acceleration.axial", "hoist_car.tension@0.5",
                 "traction.traction_margin", "-o", target)
    assert res.exit_code == 0, res.output
    rows = list(csv.reader(target.open()))
    assert rows[0] == ["time [s]", "car.acceleration.axial [m/s^2]",
                       "hoist_car.tension@0.5 [N]", "traction.traction_margin [1]"]
    values = np.array(rows[1:], dtype=float)
    np.testing.assert_array_equal(values[:, 0], read_channel(out, "time"))
    np.testing.assert_array_equal(values[:, 2], read_channel(out, "hoist_car.tension@0.5"))
    with h5py.File(out) as f:
        np.testing.assert_array_equal(values[:, 3], f["traction/traction/margin"][:])


def test_export_bad_channel_and_missing_format(traction_run, tmp_path):
    _, out, _ = traction_run
    res = invoke("export", out, "--csv", "car.bogus", "-o", tmp_path / "x.csv")
    assert res.exit_code == 2
    assert "no channel 'car.bogus'" in res.stderr and "valid channels: car.acceleration.axial" \
        in res.stderr and "hoist_car.tension@top" in res.stderr
    assert not (tmp_path / "x.csv").exists()
    res = invoke("export", out, "car.acceleration.axial")
    assert res.exit_code == 2 and "give the format: --csv" in res.stderr


def test_result_groups_open_in_xarray(traction_run):
    xr = pytest.importorskip("xarray")
    _, out, _ = traction_run
    kw = dict(engine="h5netcdf")
    with xr.open_dataset(out, **kw) as ds:
        assert dict(ds.sizes) == {"time": 701} and ds["time"].attrs["units"] == "s"
    with xr.open_dataset(out, group="components/hoist_car", **kw) as ds:
        assert dict(ds.sizes) == {"time": 701, "xi": 51, "coordinate": 10}
        assert {"time", "xi", "coordinate"} <= set(ds.coords)
        assert ds["tension"].dims == ("time", "xi") and ds["tension"].attrs["units"] == "N"
        assert ds["q"].dims == ("time", "coordinate") and ds["tension_min"].dims == ("time",)
        assert list(ds["coordinate"].values[:2]) == ["hoist_car.start", "hoist_car.end"]
        np.testing.assert_array_equal(ds["tension"].sel(xi=0.0).values,
                                      read_channel(out, "hoist_car.tension@top"))
    with xr.open_dataset(out, group="bodies/car/axial", **kw) as ds:
        assert ds["acceleration"].dims == ("time",) and "time" in ds.coords
        assert ds["acceleration"].attrs["units"] == "m/s^2"
    with xr.open_dataset(out, group="traction/traction", **kw) as ds:
        assert ds["margin"].dims == ("time",) and ds["margin"].attrs["units"] == "1"
    with xr.open_dataset(out, group="components/hoist_car/fatigue/top", **kw) as ds:
        assert ds["range"].dims == ("cycle",) and ds["range"].attrs["units"] == "N"
    with h5py.File(out) as f:   # every axis of every dataset has a dimension scale
        def named(name, obj):
            if isinstance(obj, h5py.Dataset) and not obj.is_scale:
                assert all(len(obj.dims[k]) for k in range(obj.ndim)), name
        f.visititems(named)


# --------------------------------------------------------------------------- bad input
AXIAL = (CASES / "rope_car_axial.yaml").read_text()
TRACTION = (CASES / "traction_elevator_axial.yaml").read_text().split("\nresults:\n")[0] + "\n"


@pytest.mark.parametrize("text, message", [
    (AXIAL + "results:\n  traction:\n    - {sheave: traction, wrap_angle: 3.14, "
     "friction_factor: 0.2}\n",
     "results.traction[0].sheave: 'traction' is not a sheave: the case has no sheave, so there "
     "is no traction to check"),
    (AXIAL + "results:\n  safety:\n    hoist: {minimum_breaking_load: 0}\n",
     "results.safety.hoist.minimum_breaking_load: must be > 0, got 0.0"),
    (AXIAL + "results:\n  safety:\n    hoist: {minimum_breaking_load: -5.0e4}\n",
     "results.safety.hoist.minimum_breaking_load: must be > 0, got -50000.0"),
    (AXIAL + "results:\n  safety:\n    car: {minimum_breaking_load: 1.0e5}\n",
     "results.safety.car: 'car' is not a rope (ropes: hoist)"),
    (TRACTION + "results:\n  traction:\n    - {sheave: car, wrap_angle: 3.14, "
     "friction_factor: 0.2}\n",
     "results.traction[0].sheave: 'car' is not a sheave id (sheaves: pit, traction)"),
    (TRACTION + "results:\n  traction:\n    - {sheave: traction, wrap_angle: 3.14}\n",
     "results.traction[0]: give either friction_factor or groove (exactly one of them)"),
    (TRACTION.replace("  - {type: join, points: [traction.right, hoist_cw.start]}\n",
                      "  - {type: fixed, point: hoist_cw.start, directions: [axial]}\n")
     + "results:\n  traction:\n    - {sheave: traction, wrap_angle: 3.14, friction_factor: 0.2}\n",
     "results.traction[0].sheave: sheave 'traction' has no rope joined to its right point"),
])
def test_bad_results_input(text, message):
    with pytest.raises(CaseError) as err:
        case_from_text(text, name="case.yaml")
    assert str(err.value).startswith("case.yaml:") and message in str(err.value)


def test_api_write_has_the_same_results(traction_run, tmp_path):
    """sdsm.write (the API) writes the same engineering results as the CLI."""
    case, out, _ = traction_run
    doc = sdsm.load_case(case, ["solver.end_time=0.5"])
    path = sdsm.write(sdsm.run(sdsm.build(doc)), doc, tmp_path / "api.h5")
    with h5py.File(path) as f, h5py.File(out) as g:
        n = f["time"].shape[0]
        np.testing.assert_allclose(f["traction/traction/ratio"][:], g["traction/traction/ratio"][:n],
                                   rtol=1e-5)


# --------------------------------------------------------------------------- study metrics
STUDY = """\
base: base.yaml
parameters:
  - {path: components.car.mass, values: [1300.0, 1500.0]}
metrics:
  - {name: margin, quantity: traction_margin}
  - {name: margin_traction, quantity: traction_margin.traction}
  - {name: lost, quantity: traction_lost}
  - {name: sf, quantity: min_safety_factor}
  - {name: tmin, quantity: min_tension.hoist_car}
  - {name: squeezed, quantity: compression}
  - {name: accel, quantity: ride.max_acceleration}
"""


def test_study_maps_traction_margin_over_car_mass(tmp_path, monkeypatch):
    from sdsm.batch.summary import read_summary_csv

    monkeypatch.chdir(tmp_path)
    base = (CASES / "traction_elevator_axial.yaml").read_text()
    Path("base.yaml").write_text(base.replace("end_time: 14.0", "end_time: 1.0"))
    Path("study.yaml").write_text(STUDY)
    res = invoke("sweep", "study.yaml", "-o", "out")
    assert res.exit_code == 0, res.output
    rows = read_summary_csv("out/summary.csv")
    for row, mass in zip(rows, (1300.0, 1500.0)):
        with h5py.File(f"out/cases/{int(row['index'])}.h5") as f:
            g = f["traction/traction"]
            assert row["margin"] == row["margin_traction"] == g.attrs["worst_margin"]
            assert row["sf"] == min(f[f"components/{r}"].attrs["min_safety_factor"]
                                    for r in ("hoist_car", "hoist_cw"))   # the worst rope
            assert row["tmin"] == f["components/hoist_car"].attrs["min_tension"]
            assert row["accel"] == f["ride/car/max_acceleration"][()]
        # at rest (the trip starts at t = 1 s) the ratio is (cw side) / (car side)
        ratio = (1700 + 1.6 * 36 + 330) / (mass + 1.6 * 44 + 330)
        assert row["margin"] == pytest.approx(1 - ratio / math.exp(
            0.1 * 4 * (math.cos(GAMMA / 2) - math.sin(BETA / 2)) / (
                math.pi - BETA - GAMMA - math.sin(BETA) + math.sin(GAMMA)) * 3.14159), rel=1e-6)
        assert row["lost"] == 0.0 and row["squeezed"] == 0.0
    assert rows[1]["margin"] > rows[0]["margin"]   # a heavier car balances the counterweight


def test_study_metric_needs_the_results_section(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("base.yaml").write_text(AXIAL)
    Path("study.yaml").write_text("base: base.yaml\nmetrics:\n"
                                  "  - {name: margin, quantity: traction_margin}\n"
                                  "  - {name: sf, quantity: min_safety_factor, reduce: min}\n")
    res = invoke("sweep", "study.yaml", "-o", "out")
    assert res.exit_code == 2
    assert "metrics[1].reduce: must be null for min_safety_factor" in res.stderr
    Path("study.yaml").write_text("base: base.yaml\nmetrics:\n"
                                  "  - {name: margin, quantity: traction_margin}\n")
    res = invoke("sweep", "study.yaml", "-o", "out")
    assert res.exit_code == 2
    assert ("metrics[0].quantity: traction_margin needs a traction check in the base case "
            "(results.traction: a traction sheave, its wrap angle and groove); it has none"
            ) in res.stderr


def test_ride_measure_without_constant_speed_phase(traction_run, tmp_path):
    """A trip cut before its constant-speed phase: the vibration measures do not apply."""
    from sdsm.batch.metrics import MetricError, metric_value
    from sdsm.batch.study import Metric

    case, _, _ = traction_run
    out = tmp_path / "short.h5"
    res = invoke("run", case, "-o", out, "--quiet", "--set", "solver.end_time=2.0")
    assert res.exit_code == 0, res.output
    assert "(no constant-speed phase: no vibration measures)" in res.stdout
    with h5py.File(out) as f:
        assert not f["ride/car"].attrs["constant_speed"]
        m = Metric(name="pp", quantity="ride.a95_peak_to_peak.axial")
        with pytest.raises(MetricError) as err:
            metric_value(f, m)
        assert str(err.value) == (
            "metric pp: ride.a95_peak_to_peak.axial does not apply: the trip has no "
            "constant-speed phase; the measures that apply: ride.max_acceleration, "
            "ride.max_deceleration, ride.a95_acceleration, ride.a95_deceleration, "
            "ride.max_jerk")
        assert metric_value(f, Metric(name="a", quantity="ride.max_acceleration")) == \
            f["ride/car/max_acceleration"][()]


def test_ride_of_the_car_over_the_trip(traction_run):
    """ISO 18738-1 measures of the car: the constant-speed phase of the jerk-limited trip
    (1 s start, 2 m/s, 0.8 m/s^2, 1.2 m/s^3, 20 m) and the acceleration measures near the
    nominal 0.8 m/s^2 (the car's axial vibration adds a little)."""
    from sdsm.post.evaluate import lowpass
    from sdsm.post.ride import ride_quality, weighted_vibration

    _, out, res = traction_run
    with h5py.File(out) as f:
        g = f["ride/car"]
        ramp = 2.0 / 0.8 + 0.8 / 1.2                      # 3.17 s to full speed
        assert g.attrs["constant_speed"]
        assert g.attrs["constant_speed_start"] == pytest.approx(1.0 + ramp, abs=0.03)
        assert g.attrs["constant_speed_end"] == pytest.approx(1.0 + 20 / 2.0, abs=0.03)
        for key in ("max_acceleration", "max_deceleration"):
            assert abs(g[key][()] - 0.8) < 0.1, key
        assert g["a95_acceleration"][()] <= g["max_acceleration"][()]
        assert g["max_jerk"][()] > 1.2
        assert "max_peak_to_peak_lateral" not in g      # the car moves only axially
        # the same numbers from the exported channels and the sdsm.post functions
        t = read_channel(out, "time")[:-1]             # the uniform part (last step 0.02 s too)
        a = read_channel(out, "car.total_acceleration.axial")[:t.size]
        v = read_channel(out, "car.nominal_velocity.axial")[:t.size]
        rq = ride_quality(t, lowpass(t, a, 10.0), v, require_constant_speed=False,
                          vibration=weighted_vibration(t, a, "axial"))
        assert g["max_acceleration"][()] == rq.max_acceleration
        assert g["a95_peak_to_peak_axial"][()] == rq.a95_peak_to_peak > 0
    assert "ride of car: max acceleration" in res.stdout


def test_modes_file_opens_in_xarray(traction_run, tmp_path):
    xr = pytest.importorskip("xarray")
    case, _, _ = traction_run
    out = tmp_path / "modes.h5"
    res = invoke("modes", case, "-o", out)
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out, group="modes", engine="h5netcdf") as ds:
        assert ds["shapes"].dims == ("mode", "coordinate") and list(ds["mode"].values) == \
            [1, 2, 3, 4, 5, 6]
        assert ds["frequency"].dims == ("mode",) and ds["frequency"].attrs["units"] == "Hz"


def test_ride_of_a_car_without_a_speed_is_refused_before_the_run():
    from sdsm.errors import BuildError

    text = (CASES / "travel_lateral.yaml").read_text() + "results:\n  ride: {car: car}\n"
    doc = case_from_text(text, name="case.yaml", base_dir=CASES)
    with pytest.raises(BuildError) as err:
        sdsm.build(doc)
    assert str(err.value) == (
        "results.ride: car 'car' has no axial coordinate, so its speed is unknown: give "
        "results.ride.speed_from (the hoist rope whose length rate is the car speed)")
    sdsm.build(case_from_text(text.replace("{car: car}", "{car: car, speed_from: hoist}"),
                              name="case.yaml", base_dir=CASES))


def test_export_all_channels_to_stdout(traction_run):
    from sdsm.post.channels import list_channels

    _, out, _ = traction_run
    res = invoke("export", out, "--csv")
    assert res.exit_code == 0, res.output
    rows = list(csv.reader(res.stdout.splitlines()))
    names = [h.rsplit(" [", 1)[0] for h in rows[0]]
    assert names == ["time"] + [n for n in list_channels(out) if n != "time"]
    assert "traction.traction_margin" in names and "hoist_car.safety_factor" in names
    assert len(rows) == 1 + 701
