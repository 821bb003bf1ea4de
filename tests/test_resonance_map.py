"""The resonance map (``sdsm modes --along T0:T1:N --excite F``, :mod:`sdsm.solve.resonance`):
modes tracked by shape, labelled, and their crossings of excitation frequencies.

Two fixed-fixed strings of the same wave speed ``c = sqrt(P / rho) = 20 m/s``, uncoupled:
``held`` of fixed length 16 m and ``pay`` paying out, ``l(t) = 10 + 2 t`` m. Held still
(``transport frozen``) their frequencies are exactly ``n c / (2 l)`` (the sines of the basis are
the modes; measured to 2e-14 Hz with 12 trials), so ``pay``'s modes fall through ``held``'s:
sorting swaps them where they cross, the shapes do not change at all (MAC 1 to round-off), and
``pay n`` crosses an excitation ``f`` at ``l(t*) = n c / (2 f)``.
"""
from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import sdsm
from sdsm.case import case_from_text
from sdsm.cli.app import app
from sdsm.errors import InputError
from sdsm.solve.modal import frequency_map
from sdsm.solve.resonance import check_band, crossings, excitations, resonance_map

ROOT = Path(__file__).resolve().parents[1]
TRAVEL = str(ROOT / "cases" / "travel_lateral.yaml")
runner = CliRunner()
C, L0, SPEED, HELD = 20.0, 10.0, 2.0, 16.0
TWO = f"""
name: two_strings
laws:
  pay: {{type: linear, initial: {L0}, speed: {SPEED}}}
  shake: {{type: harmonic, amplitude: 0.01, frequency: 0.8}}
components:
  - {{id: held, type: string, length: {HELD}, linear_density: 1.0, tension: {{type: constant, value: 400.0}}, trials: 12}}
  - {{id: pay, type: string, length: {{terms: [{{law: pay}}]}}, linear_density: 1.0, tension: {{type: constant, value: 400.0}}, trials: 12}}
  - {{id: top, type: support}}
interfaces:
  - {{type: join, points: [top, held.start]}}
  - {{type: fixed, point: held.end}}
  - {{type: fixed, point: pay.start}}
  - {{type: fixed, point: pay.end}}
excitations:
  - {{type: motion, support: top, direction: lateral, displacement: shake}}
solver: {{end_time: 10.0, output_step: 0.1}}
modes: {{count: 5}}
"""


def pay_hz(n, t):
    return n * C / (2.0 * (L0 + SPEED * np.asarray(t)))


@pytest.fixture(scope="module")
def two():
    return sdsm.build(case_from_text(TWO))


def test_tracks_keep_their_shape_where_sorting_swaps_them(two):
    """Frozen: each track is one exact string mode to 1e-12 Hz at every time and keeps its
    label, MAC 1 to 1e-12 between neighbours, while the sorted map's first column is held's
    mode at the start and pay's at the end."""
    times = np.linspace(0.0, 10.0, 30)
    r = resonance_map(two, times, 5, transport="frozen")
    assert r.track_labels == ("held n=1", "pay n=1", "held n=2", "held n=3", "pay n=2")
    for k, label in enumerate(r.track_labels):
        assert set(r.labels[:, k]) == {label}
    held = np.array([1, 2, 3]) * C / (2.0 * HELD)
    np.testing.assert_allclose(r.frequency[:, [0, 2, 3]], np.broadcast_to(held, (30, 3)),
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.frequency[:, 1], pay_hz(1, times), rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.frequency[:, 4], pay_hz(2, times), rtol=0, atol=1e-12)
    assert np.abs(r.mac - 1.0).max() < 1e-12
    sorted_hz = r.ascending / (2 * np.pi)
    assert sorted_hz[0, 0] == pytest.approx(held[0], abs=1e-12)  # held's mode first ...
    assert sorted_hz[-1, 0] == pytest.approx(pay_hz(1, 10.0), abs=1e-12)  # ... pay's last
    np.testing.assert_array_equal(r.ascending, frequency_map(two, times, 5, "frozen"))
    # energy: all of it in the string the label names
    assert np.abs(r.shares.max(axis=2) - 1.0).max() < 1e-12
    # the position is the length of the string whose length changes (held is listed first)
    assert r.position_name == "pay length"
    np.testing.assert_allclose(r.position, L0 + SPEED * times, rtol=1e-14)
    np.testing.assert_allclose(r.lengths[:, 0], HELD, rtol=1e-14)


def test_crossing_times_against_the_exact_string():
    """``pay n`` crosses f = 0.8 Hz at l = n c / (2 f): t* = 1.25 s and 7.5 s. Linear
    interpolation between the 30 times misses t* by at most h^2/8 max|f''| / min|f'| over the
    step (the interpolation error of f over its slope), met here; band edges the same way."""
    model = sdsm.build(case_from_text(TWO))
    times = np.linspace(0.0, 10.0, 30)
    h = times[1] - times[0]
    r = resonance_map(model, times, 5, transport="frozen")
    found = crossings(r, [(0.8, "--excite")], band=0.05)
    assert [(c.label, c.kind, c.track) for c in found] == [
        ("pay n=1", "crossing", 1), ("pay n=2", "crossing", 4)]

    def bound(n, t):
        i = np.searchsorted(times, t) - 1
        s = np.linspace(times[i], times[i + 1], 101)
        l = L0 + SPEED * s
        d1 = n * C * SPEED / (2.0 * l**2)  # |f'|
        d2 = 2.0 * n * C * SPEED**2 / (2.0 * l**3)  # |f''|
        return h**2 / 8.0 * d2.max() / d1.min()

    for c, n in zip(found, (1, 2)):
        exact = (n * C / (2.0 * 0.8) - L0) / SPEED
        assert abs(c.time - exact) <= bound(n, exact)
        assert abs(c.time - exact) > 0.0  # not a sample: the interpolation is exercised
        for when, f in ((c.enter, 0.84), (c.leave, 0.76)):
            edge = (n * C / (2.0 * f) - L0) / SPEED
            assert abs(when - edge) <= bound(n, edge)
        assert c.lengths[1] == pytest.approx(L0 + SPEED * c.time, rel=1e-14)
        assert c.position == c.lengths[1] and c.lengths[0] == pytest.approx(HELD, rel=1e-14)
        assert c.frequency == pytest.approx(0.8, rel=1e-12)
    # a band the tracks only enter: held n=1 at 0.625 Hz inside 0.64 +- 5 % but never at 0.64
    only = [c for c in crossings(r, [(0.64, "x")]) if c.track == 0]
    assert [(c.kind, c.time, c.enter, c.leave) for c in only] == [("band", 0.0, 0.0, 10.0)]


def test_travel_lateral_car_and_rope_cross_by_shape():
    """travel_lateral (transport full): between 26 s and 31 s the car on its guides (about
    0.79 Hz) and the falling second rope mode cross; sorting swaps them, the tracks keep
    their shapes (MAC > 0.99 between neighbours, measured 0.997) and labels."""
    model = sdsm.build(sdsm.load_case(TRAVEL))
    times = np.linspace(26.0, 31.0, 41)
    r = resonance_map(model, times, 4)
    assert r.track_labels == ("hoist n=1", "car lateral", "hoist n=2", "hoist n=3")
    assert set(r.labels[:, 1]) == {"car lateral"}
    assert r.mac.min() > 0.99
    gap = r.frequency[:, 1] - r.frequency[:, 2]
    assert gap[0] < -0.05 and gap[-1] > 0.05  # the tracks cross ...
    sorted_hz = r.ascending / (2 * np.pi)
    assert np.all(sorted_hz[:, 1] < sorted_hz[:, 2])  # ... the sorted columns never do
    car = r.share_names.index("car.lateral")
    assert np.all(r.shares[:, 1, car] > 0.5) and np.all(r.shares[:, 2, car] < 0.5)
    np.testing.assert_allclose(r.ascending, frequency_map(model, times, 4), rtol=1e-12)
    assert r.position_name == "hoist length"


def test_cli_table_json_file_check_and_plot(tmp_path):
    out = tmp_path / "map.h5"
    res = runner.invoke(app, ["modes", TRAVEL, "--along", "4.5:57:36", "-n", "4",
                              "--excite", "0.8", "--excite", "laws", "-o", str(out)])
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    assert lines[2].split() == ["t", "[s]", "position", "[m]", "hoist", "[m]", "hoist",
                                "n=1", "car", "lateral", "hoist", "n=2", "hoist", "n=3"]
    assert "crossings of the excitation bands (+-5 %): 4" in res.stdout
    with h5py.File(out) as f:
        g = f["frequency_map"]
        c = g["crossings"]
        assert c.attrs["band"] == 0.05
        np.testing.assert_allclose(c.attrs["excitation_hz"], [0.8, 1.0 / 6.0], rtol=1e-15)
        assert list(c.attrs["excitation_source"]) == ["--excite", "laws.sway"]
        assert c["time"].shape == (4,) and np.all(np.abs(c["frequency"][:] - 0.8) < 1e-12)
        assert [s.decode() for s in c["kind"][:]] == ["crossing"] * 4
        np.testing.assert_allclose(c["length"][:, 0], c["position"][:], rtol=1e-15)
        t = g["tracks"]
        assert t["frequency"].shape == (36, 4) and t["mac"].shape == (35, 4)
        assert list(t.attrs["labels"]) == ["hoist n=1", "car lateral", "hoist n=2",
                                           "hoist n=3"]
        assert g["position"].attrs["position_name"] == "hoist length"
        assert g["length"].attrs["units"] == "m"
    check = runner.invoke(app, ["check", str(out)])
    assert check.exit_code == 0 and check.stdout.startswith("ok "), check.output
    plot = runner.invoke(app, ["plot", str(out), "-o", str(tmp_path)])
    assert plot.exit_code == 0, plot.output
    png = tmp_path / "map_frequency_map.png"
    assert png.read_bytes().startswith(b"\x89PNG")
    # JSON: the same crossings
    res = runner.invoke(app, ["modes", TRAVEL, "--along", "4.5:57:36", "-n", "4",
                              "--excite", "0.8", "--json"])
    data = json.loads(res.stdout)
    with h5py.File(out) as f:
        np.testing.assert_allclose([x["time_s"] for x in data["crossings"]],
                                   f["frequency_map/crossings/time"][:], rtol=1e-15)
    assert data["tracks"]["labels"][1] == "car lateral" and data["band"] == 0.05


def test_excitations_and_band_values():
    case = case_from_text(TWO)
    assert excitations(case, ["0.12", "laws"]) == [(0.12, "--excite"), (0.8, "laws.shake")]
    with pytest.raises(InputError, match=r"^--excite 0: an excitation frequency must be "):
        excitations(case, ["0"])
    with pytest.raises(InputError, match=r"^--band 0: the excitation band must be positive"):
        check_band(0.0)


@pytest.mark.parametrize("args, message", [
    (["--excite", "-0.12"], "error: --excite -0.12: an excitation frequency must be positive "
                            "and finite [Hz]"),
    (["--excite", "x"], "error: --excite x: expected a frequency in Hz (e.g. 0.12) or 'laws' "
                        "(the case's harmonic laws)"),
    (["--excite", "0.8", "--band", "-0.05"],
     "error: --band -0.05: the excitation band must be positive and below 1 (a relative "
     "half-width: 0.05 for +-5 % of the frequency)"),
    (["--excite", "0.8", "--band", "0"],
     "error: --band 0: the excitation band must be positive and below 1 (a relative "
     "half-width: 0.05 for +-5 % of the frequency)"),
])
def test_bad_excitation_input_one_line_nothing_written(tmp_path, args, message):
    out = tmp_path / "map.h5"
    res = runner.invoke(app, ["modes", TRAVEL, "--along", "5:55:4", "-o", str(out)] + args)
    assert res.exit_code == 2
    assert res.stderr == message + "\n"
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_a_resonance_map_needs_a_changing_length_and_along(tmp_path):
    fixed = tmp_path / "fixed.yaml"
    fixed.write_text(TWO.replace("{terms: [{law: pay}]}", "12.0"))
    out = tmp_path / "map.h5"
    res = runner.invoke(app, ["modes", str(fixed), "--along", "0:10:5", "--excite", "0.8",
                              "-o", str(out)])
    assert res.exit_code == 2
    assert res.stderr == ("error: --excite: no length changes over --along 0:10:5 (a "
                          "resonance map follows the frequencies as a rope's length changes; "
                          "give times of the trip, or a case with a length law)\n")
    assert not out.exists()
    res = runner.invoke(app, ["modes", str(fixed), "--along", "0:10:5"])  # a plain map: fine
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["modes", TRAVEL, "--excite", "0.8", "-o", str(out)])
    assert res.exit_code == 2 and not out.exists()
    assert res.stderr == ("error: --excite: a resonance map needs --along T0:T1:N (the times "
                          "of the trip)\n")
    res = runner.invoke(app, ["modes", str(ROOT / "cases" / "travel_axial.yaml"), "--along",
                              "0:10:3", "--excite", "laws"])
    assert res.exit_code == 2
    assert res.stderr == ("error: --excite laws: the case has no harmonic law (give the "
                          "frequency in Hz, e.g. --excite 0.12)\n")


def test_travel_lateral_crossing_time_against_a_dense_recomputation():
    """The second rope mode passes 0.8 Hz near 27.77 s: the map of the whole trip at 36 times
    (1.5 s apart) finds it within 0.02 s (measured 0.011 s) of a map of 81 times over its band
    interval +-1 s (0.05 s apart), which moves by less than 2e-3 s (measured 8.5e-4 s) from
    one of 21 times there: converged."""
    model = sdsm.build(sdsm.load_case(TRAVEL))

    def crossing(times):
        r = resonance_map(model, times, 4)
        found = [c for c in crossings(r, [(0.8, "--excite")]) if c.label == "hoist n=2"]
        assert len(found) == 1 and found[0].kind == "crossing"
        return found[0]

    coarse = crossing(np.linspace(4.5, 57.0, 36))
    window = (coarse.enter - 1.0, coarse.leave + 1.0)
    dense = crossing(np.linspace(*window, 81)).time
    assert abs(coarse.time - dense) < 0.02
    assert abs(crossing(np.linspace(*window, 21)).time - dense) < 2e-3
    assert 27.7 < dense < 27.85
