"""`sdsm plot` of a run for engineers: rope envelopes against x [m], the tension at both rope
ends against time and car position, the car acceleration with the ISO 18738-1 measures of
sdsm.post.ride marked, a two-parameter study as one line per value of the second parameter,
and `-o` creating a missing directory. Figures are inspected through the figures
sdsm.batch.plot saves (their artists' data), values compared to 1e-12 relative unless said."""
from __future__ import annotations

import re
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from sdsm.cli.app import app

pytest.importorskip("matplotlib")

ROOT = Path(__file__).resolve().parents[1]
RTOL = 1e-12


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    """The first 20 s of travel_lateral (the rope from 10 m to 75.8 m; fields and
    coordinates stores) and traction_elevator_axial (results.ride of the car), by fixed-step
    generalized-alpha (what is drawn is checked against the files themselves)."""
    d = tmp_path_factory.mktemp("engineering")
    out = {"lateral": d / "lateral.h5", "coordinates": d / "coordinates.h5",
           "axial": d / "axial.h5"}
    for key, case, extra in (("lateral", "travel_lateral", ()),
                             ("coordinates", "travel_lateral",
                              ("--set", "output.store=coordinates")),
                             ("axial", "traction_elevator_axial", ())):
        sets = ("--set", "solver.end_time=20") if case == "travel_lateral" else ()
        sets += ("--set", "solver.method=generalized_alpha")
        res = invoke("run", ROOT / "cases" / f"{case}.yaml", *sets, *extra, "-o", out[key],
                     "-q")
        assert res.exit_code == 0, res.output
    return out


@pytest.fixture
def figures(monkeypatch) -> dict:
    """``{file name: figure}`` of every PNG sdsm.batch.plot saves in the test."""
    import sdsm.batch.plot as plot

    saved = {}
    real = plot._save

    def save(fig, path):
        saved[Path(path).name] = fig
        return real(fig, path)

    monkeypatch.setattr(plot, "_save", save)
    return saved


def _plot_once(source: Path, directory: Path) -> tuple[list[str], dict]:
    """One `sdsm plot` of ``source``: the names written and ``{file name: figure}``."""
    import sdsm.batch.plot as plot

    saved = {}
    real = plot._save

    def save(fig, path):
        saved[Path(path).name] = fig
        return real(fig, path)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(plot, "_save", save)
        written = plot_to(source, directory)
    return [p.name for p in written], saved


@pytest.fixture(scope="module")
def plotted(runs, tmp_path_factory) -> dict[str, tuple[list[str], dict]]:
    """The plots of the lateral and axial runs, drawn once for the module (drawing the axial
    run's figures is the expensive part; each test inspects the same figures)."""
    return {key: _plot_once(runs[key], tmp_path_factory.mktemp(f"plot_{key}"))
            for key in ("lateral", "axial")}


def plot_shared(plotted, key: str, figures: dict) -> list[str]:
    """The names `sdsm plot` wrote for run ``key``; its figures are added to ``figures``."""
    names, saved = plotted[key]
    figures.update(saved)
    return names


def plot_to(source: Path, directory: Path) -> list[Path]:
    res = invoke("plot", source, "-o", directory)
    assert res.exit_code == 0, res.output
    written = [Path(line) for line in res.stdout.splitlines()]
    for path in written:
        assert path.is_file() and path.read_bytes()[:4] == b"\x89PNG", path
    return written


def by_gid(ax, gid):
    lines = [line for line in ax.get_lines() if line.get_gid() == gid]
    assert len(lines) == 1, (gid, [line.get_gid() for line in ax.get_lines()])
    return lines[0]


def brute_envelope(path, comp, name, x):
    """The envelope on the fixed grid ``x`` one output time at a time with np.interp."""
    from sdsm.output.fields import read_field

    field = read_field(path, comp, name)
    with h5py.File(path, "r") as f:
        xi, length = f[f"components/{comp}/xi"][:], f[f"components/{comp}/length"][:]
    lo, hi = np.full(x.size, np.inf), np.full(x.size, -np.inf)
    for row, l in zip(field, length):
        inside = x <= l * (1 + 1e-12)
        v = np.interp(np.minimum(x[inside] / l, 1.0), xi, row)
        lo[inside], hi[inside] = np.minimum(lo[inside], v), np.maximum(hi[inside], v)
    return lo, hi


def test_rope_envelope_against_x_in_metres(runs, plotted, figures, tmp_path):
    written = plot_shared(plotted, "lateral", figures)
    assert written == ["lateral_hoist.png", "lateral_hoist_end_tensions.png",
                                         "lateral_car_ride.png", "lateral_bodies.png"]
    with h5py.File(runs["lateral"], "r") as f:
        l_max = float(f["components/hoist/length"][:].max())
        l_min = float(f["components/hoist/length"][:].min())
        tension = f["components/hoist/tension"][:]
    assert l_min == pytest.approx(10.0, rel=1e-12) and l_max > 75.0
    fig = figures["lateral_hoist.png"]
    for ax, key, unit in zip(fig.axes, ("displacement", "tension"), ("[m]", "[N]")):
        assert ax.get_xlim() == (0.0, l_max)                    # metres, not xi in [0, 1]
        assert ax.get_xlabel() == "position x from the space-fixed end [m]"
        assert ax.get_ylabel().endswith(unit)
        x = by_gid(ax, f"{key}_max").get_xdata()
        assert x[0] == 0.0 and x[-1] == l_max
        # grid spacing of the shortest rope: 10 m / 50
        assert np.diff(x).max() <= l_min / 50 * (1 + 1e-12)
        lo, hi = brute_envelope(runs["lateral"], "hoist", key, x)
        np.testing.assert_allclose(by_gid(ax, f"{key}_min").get_ydata(), lo, rtol=RTOL,
                                   atol=RTOL * np.abs(hi).max())
        np.testing.assert_allclose(by_gid(ax, f"{key}_max").get_ydata(), hi, rtol=RTOL,
                                   atol=RTOL * np.abs(hi).max())
    # x = 0 is the grid point xi = 0 at every time: its envelope is that column's extremes
    ax = fig.axes[1]
    assert by_gid(ax, "tension_max").get_ydata()[0] == tension[:, 0].max()
    assert by_gid(ax, "tension_min").get_ydata()[0] == tension[:, 0].min()


def test_envelope_of_a_coordinates_file_equals_the_fields_file(runs):
    """A reconstructed field equals the stored one to round-off (1e-12 of its scale)."""
    from sdsm.batch.plot import envelope_along_x

    for key in ("displacement", "tension"):
        with h5py.File(runs["lateral"], "r") as f:
            x, lo, hi = envelope_along_x(f, "hoist", key)
        with h5py.File(runs["coordinates"], "r") as f:
            assert "displacement" not in f["components/hoist"]
            xc, loc, hic = envelope_along_x(f, "hoist", key)
        scale = np.abs(hi).max()
        np.testing.assert_array_equal(xc, x)
        np.testing.assert_allclose(loc, lo, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(hic, hi, rtol=0, atol=1e-12 * scale)


def test_end_tensions_against_time_and_car_position(runs, plotted, figures, tmp_path):
    from sdsm.output.fields import read_channel

    plot_shared(plotted, "axial", figures)
    with h5py.File(runs["axial"], "r") as f:
        t = f["time"][:]
        car = f["bodies/car/axial/nominal_position"][:]
        l_comp = f["components/comp_car/length"][:]
    assert np.ptp(car) > 10.0                                    # the car travels
    fig = figures["axial_hoist_car_end_tensions.png"]
    by_time, by_car = fig.axes
    assert by_time.get_xlabel() == "time t [s]"
    assert by_car.get_xlabel() == "car position (car, nominal, positive down) [m]"
    for ax, along in ((by_time, t), (by_car, car)):
        assert ax.get_ylabel() == "tension [N]"
        for end in ("top", "end"):
            line = by_gid(ax, f"hoist_car.tension@{end}")
            np.testing.assert_array_equal(line.get_xdata(), along)
            np.testing.assert_array_equal(line.get_ydata(),
                                          read_channel(runs["axial"], f"hoist_car.tension@{end}"))
    # the compensating rope's tensions are against the car position too, not its own length
    line = by_gid(figures["axial_comp_car_end_tensions.png"].axes[1], "comp_car.tension@top")
    np.testing.assert_array_equal(line.get_xdata(), car)
    assert np.ptp(car - l_comp) > 10.0
    # without results.ride the rope's own length is the position
    plot_shared(plotted, "lateral", figures)
    by_car = figures["lateral_hoist_end_tensions.png"].axes[1]
    assert by_car.get_xlabel() == "rope length l(t) of hoist [m]"
    with h5py.File(runs["lateral"], "r") as f:
        np.testing.assert_array_equal(by_gid(by_car, "hoist.tension@end").get_xdata(),
                                      f["components/hoist/length"][:])


def test_ride_markers_are_the_iso_18738_measures_of_the_drawn_signal(runs, plotted, figures, tmp_path):
    """The lines drawn are the measures of sdsm.post.ride for the low-passed vertical
    acceleration (10 Hz, results.ride's default) and the Wk-weighted one, and equal what
    /ride/car stores (to 1e-12)."""
    from sdsm.post.evaluate import lowpass
    from sdsm.post.ride import peak_to_peak, ride_quality, weighted_vibration

    plot_shared(plotted, "axial", figures)
    with h5py.File(runs["axial"], "r") as f:
        t = f["time"][:]
        g = f["bodies/car/axial"]
        speed = g["nominal_velocity"][:]
        vertical = g["nominal_acceleration"][:] + g["acceleration"][:]
        stored = {k: float(v[()]) for k, v in f["ride/car"].items()}
    dt = np.diff(t)
    assert np.allclose(dt, dt[0], rtol=1e-9)                     # uniform: every sample used
    motion = lowpass(t, vertical, 10.0)
    vib = weighted_vibration(t, vertical, "axial")
    rq = ride_quality(t, motion, speed, vibration=vib, require_constant_speed=False)
    assert rq.constant_speed is not None
    fig = figures["axial_car_ride.png"]
    top, speed_ax, vib_ax, pp_ax = fig.axes[:4]
    d = np.sign(speed[np.argmax(np.abs(speed))])
    np.testing.assert_allclose(top.get_lines()[0].get_ydata(), d * motion, rtol=RTOL, atol=0)
    for key, sign in (("max_acceleration", 1), ("a95_acceleration", 1),
                      ("max_deceleration", -1), ("a95_deceleration", -1)):
        y = by_gid(top, key).get_ydata()
        assert y[0] == y[1]                                      # a horizontal line
        assert sign * y[0] == pytest.approx(getattr(rq, key), rel=RTOL, abs=0)
        assert sign * y[0] == pytest.approx(stored[key], rel=RTOL, abs=0)
    for key in ("max_peak_to_peak", "a95_peak_to_peak"):
        y = by_gid(pp_ax, f"{key}_axial").get_ydata()[0]
        assert y == pytest.approx(getattr(rq, key), rel=RTOL, abs=0)
        assert y == pytest.approx(stored[f"{key}_axial"], rel=RTOL, abs=0)
    region = (t >= rq.constant_speed[0]) & (t <= rq.constant_speed[1])
    np.testing.assert_allclose(pp_ax.get_lines()[0].get_ydata(), peak_to_peak(vib[region]),
                               rtol=RTOL, atol=0)
    np.testing.assert_allclose(vib_ax.get_lines()[0].get_ydata(), vib, rtol=RTOL, atol=0)
    assert top.get_ylabel() == "acceleration along the travel [m/s^2]"
    assert speed_ax.get_ylabel() == "car speed |v| [m/s]"
    assert vib_ax.get_ylabel() == "Wk-weighted axial acceleration [m/s^2]"
    assert pp_ax.get_ylabel() == "axial peak-to-peak [m/s^2]"
    for ax in fig.axes:
        assert "[" in ax.get_xlabel() and "[" in ax.get_ylabel(), ax


def test_every_axis_of_a_result_plot_has_a_unit(runs, plotted, figures, tmp_path):
    plot_shared(plotted, "axial", figures)
    res = invoke("modes", ROOT / "cases" / "traction_elevator_axial.yaml", "-o",
                 tmp_path / "m.h5")
    assert res.exit_code == 0, res.output
    plot_to(tmp_path / "m.h5", tmp_path)
    assert {"axial_bodies.png", "m_modes.png", "m_mode_shapes.png"} <= set(figures)
    for name, fig in figures.items():
        for ax in fig.axes:
            if ax.get_visible():
                for label in (ax.get_xlabel(), ax.get_ylabel()):
                    assert re.search(r" \[[^\]]+\]", label), (name, label)


GRID_STUDY = """\
base: {base}
combine: grid
parameters:
  - path: components.car.mass
    values: [1500.0, 2000.0, 2500.0]
  - path: components.hoist.linear_density
    values: [2.0, 3.0]
metrics:
  - name: car_max
    quantity: bodies.car.lateral.displacement
    reduce: max_abs
"""


def test_two_parameter_grid_is_one_line_per_value_of_the_second(figures, tmp_path):
    study = tmp_path / "grid.yaml"
    study.write_text(GRID_STUDY.format(base=ROOT / "cases" / "hanging_short.yaml"))
    res = invoke("sweep", study, "-o", tmp_path / "sweep", "--quiet")
    assert res.exit_code == 0, res.output
    with h5py.File(tmp_path / "sweep" / "summary.h5", "r") as f:
        mass = f["parameters/components.car.mass"][:]
        density = f["parameters/components.hoist.linear_density"][:]
        car_max = f["metrics/car_max"][:]
    for source in ("summary.h5", "summary.csv"):
        figures.clear()
        res = invoke("plot", tmp_path / "sweep" / source, "--x", "components.car.mass",
                     "--y", "components.hoist.linear_density", "--metric", "car_max",
                     "-o", tmp_path / "plots")
        assert res.exit_code == 0, res.output
        (fig,) = figures.values()
        (ax,) = fig.axes                                         # no colour bar
        lines = ax.get_lines()
        assert len(lines) == 2                                   # the values of the density
        for line, rho in zip(lines, (2.0, 3.0)):
            pick = density == rho
            order = np.argsort(mass[pick])
            np.testing.assert_array_equal(line.get_xdata(), mass[pick][order])
            np.testing.assert_allclose(line.get_ydata(), car_max[pick][order], rtol=1e-15)
            assert line.get_label() == f"{rho:g}"
        assert ax.get_legend().get_title().get_text() == "components.hoist.linear_density [kg/m]"
        assert ax.get_xlabel() == "components.car.mass [kg]"     # the CSV: units of the .h5
        assert ax.get_ylabel() == "car_max [m]"


def test_output_directory_is_created_with_its_parents(runs, tmp_path):
    target = tmp_path / "a" / "b" / "c"
    written = plot_to(runs["lateral"], target)
    assert target.is_dir() and {p.parent for p in written} == {target}
    blocker = tmp_path / "file"
    blocker.write_text("x")
    res = invoke("plot", runs["lateral"], "-o", blocker / "sub")
    assert res.exit_code == 2 and res.stderr.startswith("error: ") and "sub" in res.stderr
    res = invoke("plot", runs["lateral"], "-o", blocker)
    assert res.exit_code == 2 and res.stderr == f"error: {blocker}: no such directory\n"


def test_ride_of_a_lateral_car_without_results_ride(runs, plotted, figures, tmp_path):
    """travel_lateral has no results.ride: the car (lateral only) is drawn with the default
    parameters, its speed the length rate of the one rope that changes length; the markers
    are sdsm.post.ride's measures of d/dt of that speed low-passed at 10 Hz and of the
    Wd-weighted lateral acceleration (to 1e-12)."""
    from sdsm.post.evaluate import lowpass
    from sdsm.post.ride import ride_quality, weighted_vibration

    plot_shared(plotted, "lateral", figures)
    with h5py.File(runs["lateral"], "r") as f:
        t = f["time"][:]
        speed = f["components/hoist/length_rate"][:]
        lateral = f["bodies/car/lateral/acceleration"][:]
    motion = lowpass(t, np.gradient(speed, t), 10.0)
    vib = weighted_vibration(t, lateral, "lateral")
    rq = ride_quality(t, motion, speed, vibration=vib, require_constant_speed=False)
    assert rq.constant_speed is not None and rq.max_acceleration > 0.9   # 1 m/s^2 profile
    fig = figures["lateral_car_ride.png"]
    top, _, vib_ax, pp_ax = fig.axes[:4]
    assert "default results.ride parameters" in fig.get_suptitle()
    assert top.get_lines()[0].get_label() == "d/dt of hoist.length_rate, low-passed at 10 Hz"
    for key in ("max_acceleration", "a95_acceleration"):
        assert by_gid(top, key).get_ydata()[0] == pytest.approx(getattr(rq, key), rel=RTOL)
    for key in ("max_peak_to_peak", "a95_peak_to_peak"):
        assert by_gid(pp_ax, f"{key}_lateral").get_ydata()[0] == pytest.approx(
            getattr(rq, key), rel=RTOL)
    assert vib_ax.get_ylabel() == "Wd-weighted lateral acceleration [m/s^2]"
