"""Units per generalized coordinate in result files: a beam clamped into a rigid car
(``slope_join``) has displacement coordinates [m], the car's rotation [rad] and the clamped
end's physical slope w_x [1]; ``q`` and the mode shapes list them in ``coordinate_units`` (attribute
and dataset along ``coordinate``) and say ``units: mixed``; a plain string rope stays ``m``."""
import h5py
import numpy as np
import pytest

import sdsm
from sdsm.case import case_from_text
from sdsm.assembly.coordinates import common_unit, coordinate_units

from test_beam_slope_join import clamped_into_car


def _pushed_car(trials=4, end_time=1.0):
    text = clamped_into_car(trials).text.replace(
        "solver:", "excitations: [{type: force, point: car, direction: lateral, force: 500}]\n"
        "initial: {type: rest}\nsolver:").replace("end_time: 1.0", f"end_time: {end_time}")
    return case_from_text(text)


def test_units_of_every_coordinate():
    model = sdsm.build(_pushed_car())
    units = dict(zip(model.labels, coordinate_units(model)))
    assert units["car.rotation"] == "rad" and units["car.lateral"] == "m"
    assert units["b.end_slope"] == "1"      # physical slope w_x (follows the car)
    assert units["b.start_slope"] == "m"    # dw/dxi of the clamped start: a length
    assert {units[k] for k in units if k not in ("car.rotation", "b.end_slope")} == {"m"}
    assert common_unit(["m", "m"]) == "m" and common_unit(["m", "rad"]) == "mixed"


@pytest.fixture(scope="module")
def pushed_car_file(tmp_path_factory):
    """One run of the pushed car, written with 3 modes; shared by the tests that read it. The
    first 0.3 s (3 output steps) suffice: the car's rotation reaches 1e-3 rad."""
    doc = _pushed_car(end_time=0.3)
    model = sdsm.build(doc)
    result = sdsm.run(model)
    modes = sdsm.modes(model, count=3)
    path = sdsm.write(result, doc, tmp_path_factory.mktemp("clamp") / "clamp.h5", modes=modes)
    return model, path


def test_q_and_mode_shapes_carry_coordinate_units(pushed_car_file):
    model, path = pushed_car_file
    with h5py.File(path, "r") as f:
        q = f["components/b/q"]
        labels = [str(v) for v in q.attrs["labels"]]
        units = [str(v) for v in q.attrs["coordinate_units"]]
        assert q.attrs["units"] == "mixed"
        assert dict(zip(labels, units))["b.end_slope"] == "1"
        assert [v.decode() for v in f["components/b/coordinate_units"][()]] == units
        assert f["components/b/coordinate_units"].dims[0][0].name == "/components/b/coordinate"
        # the slope coordinate really is dimensionless: it is minus the rotation [rad]
        end_slope = q[:, labels.index("b.end_slope")]
        theta = f["bodies/car/rotation/displacement"][()]
        assert np.abs(theta).max() > 1e-6
        np.testing.assert_allclose(end_slope, -theta, rtol=1e-9, atol=1e-12 * np.abs(theta).max())
        shapes = f["modes/shapes"]
        per = dict(zip([str(v) for v in shapes.attrs["labels"]],
                       [str(v) for v in shapes.attrs["coordinate_units"]]))
        assert per["car.rotation"] == "rad" and per["b.end_slope"] == "1"
        assert per["car.lateral"] == "m" and shapes.attrs["units"] == "mixed"
        assert len(f["modes/coordinate_units"]) == len(model.labels)


def test_xarray_reads_the_units_along_the_coordinate(pushed_car_file):
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    _, path = pushed_car_file
    with xr.open_dataset(path, engine="h5netcdf", group="components/b") as ds:
        assert ds["coordinate_units"].dims == ("coordinate",)
        assert str(ds["coordinate_units"].sel(coordinate="b.end_slope").item()) == "1"
        assert str(ds["coordinate_units"].sel(coordinate="b.end").item()) == "m"


def test_a_string_rope_has_metres_only(tmp_path):
    from test_output import DEMO

    doc = case_from_text(DEMO)
    model = sdsm.build(doc)
    path = sdsm.write(sdsm.run(model), doc, tmp_path / "demo.h5")
    with h5py.File(path, "r") as f:
        for cid in f["components"]:
            q = f["components"][cid]["q"]
            assert q.attrs["units"] == "m"
            assert set(str(v) for v in q.attrs["coordinate_units"]) == {"m"}
