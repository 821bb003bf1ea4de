"""sdsm modes --along: natural frequencies of the frozen system along the trip, printed and
written to the output file as a frequency map."""
import json
from pathlib import Path

import h5py
import numpy as np
from typer.testing import CliRunner

import sdsm
from sdsm.cli.app import app
from sdsm.solve.modal import frequency_map

CASE = str(Path(__file__).resolve().parents[1] / "cases" / "travel_lateral.yaml")
runner = CliRunner()


def test_frequency_map_json_and_file(tmp_path):
    out = tmp_path / "map.h5"
    res = runner.invoke(app, ["modes", CASE, "--along", "5:55:4", "-n", "2", "--json",
                              "-o", str(out)])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    expected = frequency_map(sdsm.build(sdsm.load_case(CASE)), data["times"], 2)
    assert np.allclose(data["omega_rad_s"], expected, rtol=1e-12)
    assert np.all(np.diff(np.array(data["frequency_hz"])[:, 0]) < 0)  # rope lengthens
    with h5py.File(out) as f:
        g = f["frequency_map"]
        assert f.attrs["complete"]
        assert np.allclose(g["time"][:], [5.0, 5.0 + 50.0 / 3, 5.0 + 100.0 / 3, 55.0])
        assert np.allclose(g["omega"][:], expected, rtol=1e-12)
        assert g["frequency"].attrs["units"] == "Hz" and g["time"].attrs["units"] == "s"


def test_bad_along_values():
    res = runner.invoke(app, ["modes", CASE, "--along", "5:55"])
    assert res.exit_code == 2
    assert "error: --along 5:55: expected T0:T1:N, e.g. 0:60:31" in res.stderr
    res = runner.invoke(app, ["modes", CASE, "--along", "5:500:3"])
    assert res.exit_code == 2 and "need N >= 2 and 0 <= T0 < T1 <= 62 s" in res.stderr
    res = runner.invoke(app, ["modes", CASE, "--along", "5:50:3", "--at", "3"])
    assert res.exit_code == 2 and "--at and --along exclude each other" in res.stderr
