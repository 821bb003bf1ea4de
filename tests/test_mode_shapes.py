"""Mode shapes in physical coordinates (:mod:`sdsm.post.mode_shapes`): the displacement along
every rope against ``x`` [m] and the body motions, written by ``sdsm modes -o`` in ``/modes``
and drawn by ``sdsm plot``.

References: the string of fixed length between fixed ends (tension P, density rho, material
speed v, ``c = sqrt(P/rho)``) has the modes ``phi_n(x) = e^{i omega_n v x / (c^2 - v^2)}
sin(n pi x / l)`` with ``omega_n = n pi c (1 - v^2/c^2) / l`` (derivation in
tests/test_modes_transport.py): real sines at rest, travelling waves when moving. On the sine
basis the string at rest is diagonal, so its shapes are the sines to round-off; the moving
one converges with the trials. A car joined to a rope end moves with it: the join is a
matching condition, exact in every mode.
"""
from __future__ import annotations

import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import sdsm
from sdsm.case import case_from_text
from sdsm.cli.app import app
from sdsm.errors import InputError
from sdsm.output.integrity import check_file
from sdsm.post.mode_shapes import mode_shapes

sys.path.insert(0, str(Path(__file__).resolve().parent))
from helpers import L as BEAM_LENGTH, beam, hanging_rope  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
L, RHO, P = 10.0, 2.0, 2.0e4
C = (P / RHO) ** 0.5
BELT = """
name: belt
laws:
  belt: {{type: linear, speed: {speed}}}
components:
  - {{id: s, type: string, length: {length}, material_speed: {{terms: [{{law: belt}}]}}, linear_density: {rho}, tension: {{type: constant, value: {tension}}}, trials: {trials}}}
interfaces:
  - {{type: fixed, point: s.start}}
  - {{type: fixed, point: s.end}}
solver: {{end_time: 1.0, output_step: 0.1}}
modes: {{count: 4}}
"""


def belt(ratio: float, trials: int):
    return sdsm.build(case_from_text(BELT.format(speed=ratio * C, length=L, rho=RHO,
                                                 tension=P, trials=trials)))


def shape_error(w: np.ndarray, exact: np.ndarray) -> float:
    """``max |w - a exact| / max |a exact|`` with ``a`` the (complex) least-squares factor:
    the difference after the arbitrary sign, scale and phase are taken out."""
    a = np.vdot(exact, w) / np.vdot(exact, exact)
    return float(np.abs(w - a * exact).max() / np.abs(a * exact).max())


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_fixed_fixed_string_shapes_are_the_sines():
    """At rest the shapes are ``sin(n pi x / l)`` to 1e-8 (measured 1e-14 to 4e-14) after the
    sign and scale are taken out, on x from 0 to l = 10 m (to 1e-12) on 101 points, and real."""
    model = belt(0.0, 16)
    shapes = mode_shapes(model, sdsm.modes(model, count=4), points=101)
    (s,) = shapes.components
    assert s.id == "s" and s.direction == "lateral" and s.x.size == 101
    assert s.x[0] == 0.0 and abs(s.x[-1] - L) <= 1e-12 * L and s.length == L
    assert not np.iscomplexobj(s.displacement)
    for n in range(1, 5):
        assert shape_error(s.displacement[n - 1], np.sin(n * np.pi * s.x / L)) < 1e-8
    assert shapes.holders == ("s",) and np.allclose(shapes.energy_share, 1.0, atol=1e-12)
    assert shapes.labels == ("s n=1", "s n=2", "s n=3", "s n=4")


def test_pinned_beam_shapes_are_the_sines():
    """The tensioned beam pinned at both ends has the modes ``sin(n pi x / l)``, which lie in
    its Hermite span: the first 6 to 1e-10 (measured 4e-13 to 1.2e-12) after sign and scale."""
    model = sdsm.build(beam(10, ends="pinned"))
    (b,) = mode_shapes(model, sdsm.modes(model), points=101).components
    assert b.kind == "beam" and b.direction == "lateral"
    assert abs(b.x[-1] - BEAM_LENGTH) <= 1e-12 * BEAM_LENGTH
    for n in range(1, 7):
        assert shape_error(b.displacement[n - 1], np.sin(n * np.pi * b.x / BEAM_LENGTH)) < 1e-10


def test_moving_string_shapes_are_travelling_waves():
    """At v = 0.5 c the shapes are complex, ``e^{i omega_n v x / (c^2 - v^2)} sin(n pi x / l)``
    after the complex factor is taken out: the first 4 to 3e-6 at 64 trials (measured 5.3e-9,
    8.2e-8, 4.3e-7, 1.4e-6), converging as trials^-4 (each error at least 10 times smaller at
    128 trials; measured 16), and their imaginary part is not small."""
    ratio, v = 0.5, 0.5 * C
    errors = {}
    for trials in (64, 128):
        model = belt(ratio, trials)
        (s,) = mode_shapes(model, sdsm.modes(model, count=4), points=201).components
        assert np.iscomplexobj(s.displacement)
        errors[trials] = []
        for n in range(1, 5):
            omega = n * np.pi * C * (1.0 - ratio**2) / L
            exact = np.exp(1j * omega * v * s.x / (C**2 - v**2)) * np.sin(n * np.pi * s.x / L)
            w = s.displacement[n - 1]
            errors[trials].append(shape_error(w, exact))
            assert np.abs(w.imag).max() > 0.1 * np.abs(w).max()
    assert max(errors[64]) < 3e-6, errors
    assert all(e128 < e64 / 10.0 for e64, e128 in zip(errors[64], errors[128])), errors


def test_car_moves_with_the_rope_end():
    """The car's lateral displacement in every mode equals the rope's at x = l (the join) to
    1e-10 of the mode's largest displacement (measured 1e-16 to 6e-16), and the car holds a
    share of the kinetic energy: most of it in its own mode on the guide spring."""
    model = sdsm.build(hanging_rope(16))
    shapes = mode_shapes(model, sdsm.modes(model))
    (rope,) = shapes.components
    car = {b.name: b for b in shapes.bodies}["car"]
    assert set(car.values) == {"lateral"} and car.units == {"lateral": "m"}
    largest = np.abs(rope.displacement).max(axis=1)
    assert np.all(np.abs(car.values["lateral"] - rope.displacement[:, -1]) <= 1e-10 * largest)
    assert np.all(np.abs(rope.displacement[:, 0]) <= 1e-12 * largest)   # the fixed top
    assert shapes.holders == ("rope", "car.lateral")
    np.testing.assert_allclose(shapes.energy_share.sum(axis=1), 1.0, rtol=1e-12)
    car_mode = int(np.argmax(shapes.energy_share[:, 1]))
    assert shapes.labels[car_mode] == "car lateral" and shapes.energy_share[car_mode, 1] > 0.5


def test_grid_points_bad():
    model = belt(0.0, 4)
    with pytest.raises(InputError, match="mode shape grid of s: 1 points"):
        mode_shapes(model, sdsm.modes(model), points=1)


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("shapes") / "hanging.h5"
    res = invoke("modes", ROOT / "cases" / "hanging_rope_lateral.yaml", "-o", path,
                 "--points", 101)
    assert res.exit_code == 0, res.output
    return path


def test_modes_file_holds_the_shapes_and_passes_check(written):
    """``/modes/fields/hoist`` has ``x`` 0..250 m and the displacement (mode, x) in m, the
    car its lateral motion per mode equal to the rope end's (1e-10), the energy shares sum
    to 1 (1e-12), every dataset has units, and ``sdsm check`` passes."""
    assert check_file(written).ok, check_file(written).line()
    with h5py.File(written, "r") as f:
        g = f["modes"]
        hoist = g["fields/hoist"]
        x, w = hoist["x"][()], hoist["displacement"][()]
        assert x.shape == (101,) and x[0] == 0.0 and abs(x[-1] - 250.0) < 1e-9
        assert w.shape == (6, 101) and hoist["displacement_imaginary"].shape == (6, 101)
        assert hoist.attrs["direction"] == "lateral" and hoist.attrs["length"] == 250.0
        car = g["bodies/car/lateral"][()]
        assert np.all(np.abs(car - w[:, -1]) <= 1e-10 * np.abs(w).max(axis=1))
        holders = [h.decode() if isinstance(h, bytes) else h for h in g["holder"][()]]
        assert holders == ["hoist", "car.lateral"]
        share = g["energy_share"][()]
        assert share.shape == (6, 2) and np.allclose(share.sum(axis=1), 1.0, atol=1e-12)
        assert share[:, 1].max() > 0.5                          # a car mode
        units = {}
        g.visititems(lambda name, obj: units.update({name: obj.attrs.get("units")})
                     if isinstance(obj, h5py.Dataset) else None)
        assert all(units.values()), units
        assert units["fields/hoist/x"] == "m" and units["fields/hoist/displacement"] == "m"
        assert units["bodies/car/lateral"] == "m" and units["energy_share"] == "1"
        assert [s.name for s in hoist["displacement"].dims[0].values()] == ["/modes/mode"]
        assert [s.name for s in hoist["displacement"].dims[1].values()] == [
            "/modes/fields/hoist/xi"]
        np.testing.assert_allclose(g["shapes"][()][:, -1], car, rtol=0, atol=1e-15)


def test_modes_file_changed_is_corrupt(written, tmp_path):
    """The shape datasets are sealed: a changed value fails ``sdsm check``."""
    import shutil

    copy = tmp_path / "changed.h5"
    shutil.copy(written, copy)
    with h5py.File(copy, "r+") as f:
        f["modes/fields/hoist/displacement"][0, 5] += 1e-6
    verdict = check_file(copy)
    assert verdict.status == "corrupt" and "/modes/fields/hoist/displacement" in verdict.detail


def test_plot_draws_the_shapes_into_a_new_directory(written, tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib.image

    out = tmp_path / "new" / "plots"
    res = invoke("plot", written, "-o", out)
    assert res.exit_code == 0, res.output
    paths = [Path(line) for line in res.stdout.splitlines()]
    assert [p.name for p in paths] == ["hanging_modes.png", "hanging_mode_shapes.png"]
    image = matplotlib.image.imread(out / "hanging_mode_shapes.png")
    assert image.shape[0] > 400 and image.shape[1] > 600
    assert image[..., :3].std() > 0.05                           # not blank


def test_points_needs_output():
    res = invoke("modes", ROOT / "cases" / "hanging_rope_lateral.yaml", "--points", 11)
    assert res.exit_code != 0 and "--points" in res.output
