"""``output.store: coordinates``: a result that stores the generalized coordinates and their
rates instead of the grid fields, which the readers reconstruct (sdsm.output.fields)."""
from __future__ import annotations

import csv
import io
import re
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import sdsm
from sdsm.cli.app import app
from sdsm.output import fields as F

README = Path(__file__).resolve().parents[1] / "README.md"

CASE = """\
name: store
components:
  - {id: rope, type: string, length: 30.0, linear_density: 1.0, tension: {type: gravity, end_mass: car}, trials: 8}
  - {id: rod, type: rod, length: 12.0, linear_density: 1.0, axial_stiffness: 2.0e5, trials: 3}
  - {id: car, type: point_mass, mass: 500}
  - {id: shoe, type: spring, stiffness: 5000, direction: lateral, ends: [car, ground]}
  - {id: top, type: support}
laws: {sway: {type: harmonic, amplitude: 0.01, frequency: 0.5}}
interfaces:
  - {type: join, points: [rope.start, top]}
  - {type: join, points: [rope.end, car]}
  - {type: join, points: [rod.start, top]}
  - {type: join, points: [rod.end, car]}
excitations: [{type: motion, support: top, direction: lateral, displacement: sway}]
solver: {end_time: 1.0, output_step: 0.01}
output: {grid_points: 21}
"""
GRID_FIELDS = {"displacement", "velocity", "slope", "tension", "x"}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """The same run written with the default ``fields`` and with ``coordinates``."""
    d = tmp_path_factory.mktemp("store")
    (d / "case.yaml").write_text(CASE, encoding="utf-8")
    out = {}
    for store in ("fields", "coordinates"):
        path = d / f"{store}.h5"
        res = CliRunner().invoke(app, ["run", str(d / "case.yaml"), "-o", str(path), "--set",
                                       f"output.store={store}"])
        assert res.exit_code == 0, res.output
        out[store] = path
    return out


def _export(path) -> tuple[list[str], np.ndarray]:
    res = CliRunner().invoke(app, ["export", str(path), "--csv"])
    assert res.exit_code == 0, res.output
    rows = list(csv.reader(io.StringIO(res.stdout)))
    return rows[0], np.array(rows[1:], dtype=float)


def test_coordinates_file_stores_no_grid_field_but_q_and_qdot(files):
    with h5py.File(files["coordinates"]) as f, h5py.File(files["fields"]) as g:
        for comp in ("rope", "rod"):
            c = f[f"components/{comp}"]
            assert not GRID_FIELDS & set(c), comp
            assert GRID_FIELDS <= set(g[f"components/{comp}"]), comp
            assert c.attrs["store"] == "coordinates"
            assert set(F.reconstructed(c)) == GRID_FIELDS
            np.testing.assert_array_equal(c["q"][:], g[f"components/{comp}/q"][:])
            assert c["qdot"].shape == c["q"].shape and c["qdot"].attrs["units"] == "m/s"
            assert list(c["qdot"].attrs["labels"]) == list(c["q"].attrs["labels"])
        # what is not a grid field is stored as in a fields file
        for name in ("bodies/car/lateral/acceleration", "components/rope/tension_max",
                     "components/rope/length"):
            np.testing.assert_array_equal(f[name][:], g[name][:])
        assert _values(f["components"]) < 0.5 * _values(g["components"])
        # one storage rule for both (README, Output storage): a dataset stored by both files
        # is compressed in both or in neither
        for name in ("components/rope/q", "components/rope/tension_max",
                     "components/rope/length", "bodies/car/lateral/acceleration"):
            assert f[name].compression == g[name].compression, name


def _values(group) -> int:
    sizes = []
    group.visititems(lambda _, o: sizes.append(o.size) if isinstance(o, h5py.Dataset) else None)
    return sum(sizes)


def test_exported_channels_equal_those_of_a_fields_file(files):
    head_f, data_f = _export(files["fields"])
    head_c, data_c = _export(files["coordinates"])
    assert head_c == head_f and "rope.tension@top [N]" in head_f and "rod.x@end [m]" in head_f
    scale = np.maximum(np.abs(data_f).max(axis=0), 1e-300)
    assert np.max(np.abs(data_c - data_f) / scale) <= 1e-12
    # any position, between grid points too
    names = ["rope.displacement@0.33", "rod.tension@0.5", "rope.velocity@end"]
    a, b = F.read_channels(files["fields"], names), F.read_channels(files["coordinates"], names)
    for n in names:
        np.testing.assert_allclose(b[n], a[n], rtol=0, atol=1e-12 * np.abs(a[n]).max())


def test_read_field_reconstructs_the_stored_fields(files):
    with h5py.File(files["fields"]) as g:
        for comp in ("rope", "rod"):
            for name in GRID_FIELDS:
                stored = g[f"components/{comp}/{name}"][:]
                got = F.read_field(files["coordinates"], comp, name)
                assert got.shape == stored.shape
                assert np.max(np.abs(got - stored)) <= 1e-12 * np.abs(stored).max(), (comp, name)
                lo, hi = F.field_envelope(files["coordinates"], comp, name)
                np.testing.assert_allclose(lo, stored.min(axis=0), rtol=1e-12, atol=1e-300)
                np.testing.assert_allclose(hi, stored.max(axis=0), rtol=1e-12, atol=1e-300)
    with pytest.raises(KeyError, match="no field 'bending_moment'"):
        F.read_field(files["coordinates"], "rope", "bending_moment")


def test_unknown_channel_of_a_coordinates_file_lists_the_reconstructed_ones(files):
    res = CliRunner().invoke(app, ["export", str(files["coordinates"]), "--csv", "rope.nope@top"])
    assert res.exit_code == 2
    assert "no channel 'rope.nope@top'" in res.output and "rope.tension@top" in res.output


def test_coordinates_file_passes_check(files):
    res = CliRunner().invoke(app, ["check", str(files["coordinates"])])
    assert res.exit_code == 0, res.output
    assert res.output.startswith("ok")


def test_coordinates_file_plots(files, tmp_path):
    pytest.importorskip("matplotlib", reason="sdsm plot needs matplotlib (the plot extra)")
    res = CliRunner().invoke(app, ["plot", str(files["coordinates"]), "-o", str(tmp_path)])
    assert res.exit_code == 0, res.output
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert pngs == ["coordinates_bodies.png", "coordinates_rod.png",
                    "coordinates_rod_end_tensions.png", "coordinates_rope.png",
                    "coordinates_rope_end_tensions.png"]


def test_coordinates_file_opens_in_xarray(files):
    xr = pytest.importorskip("xarray", reason="the documented reading needs xarray and h5netcdf")
    pytest.importorskip("h5netcdf", reason="the documented reading needs h5netcdf")
    with xr.open_dataset(files["coordinates"], engine="h5netcdf", group="components/rope") as ds:
        assert ds["q"].dims == ("time", "coordinate") and ds["qdot"].dims == ds["q"].dims
        assert ds["qdot"].attrs["units"] == "m/s" and ds["time"].size == 101
        assert "tension" not in ds and ds["tension_max"].dims == ("time",)


def test_coordinates_datasets_are_documented(files):
    """Every dataset of a coordinates file has its row in the README layout (the rows of a
    coordinates file only are marked ``[output.store: coordinates]``)."""
    text = README.read_text(encoding="utf-8").split("## Output file layout (HDF5)", 1)[1]
    block = re.search(r"```text\n(.*?)```", text, re.S).group(1)
    rows = {re.split(r"\s{2,}", line.strip())[0] for line in block.splitlines()
            if line.strip().startswith("/")}
    assert "/components/<id>/qdot" in rows
    found = []
    with h5py.File(files["coordinates"]) as f:
        f.visititems(lambda n, o: found.append(n) if isinstance(o, h5py.Dataset) else None)
    for name in found:
        generic = re.sub(r"^components/[^/]+/", "components/<id>/", name)
        generic = re.sub(r"^bodies/[^/]+/[^/]+/", "bodies/<id>/<direction>/", generic)
        generic = generic.replace("bodies/<id>/<direction>/nominal", "bodies/<id>/axial/nominal")
        assert "/" + generic in rows, name
