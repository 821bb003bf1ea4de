"""Named channels read from result files written by sdsm.run / sdsm.write."""
import h5py
import numpy as np
import pytest

import sdsm
from sdsm.post.channels import ChannelError, list_channels, read_channel, read_channels
from sdsm.post.rainflow import rainflow
from sdsm.post.safety import rope_safety

LATERAL = """
name: post_lateral
laws:
  sway: {type: harmonic, amplitude: 0.01, frequency: 1.0}
  travel: {type: jerk_limited, distance: 2.0, max_speed: 1.0, max_acceleration: 1.0,
           max_jerk: 2.0, start_time: 0.1}
components:
  - {id: hoist, type: string, length: {offset: 20.0, terms: [{law: travel}]},
     linear_density: 1.2, tension: {type: gravity, end_mass: car}, trials: 4}
  - {id: car, type: point_mass, mass: 1500}
  - {id: top, type: support}
  - {id: shoe, type: spring, stiffness: 2.0e4, direction: lateral, ends: [car, ground]}
interfaces:
  - {type: join, points: [top, hoist.start], directions: [lateral]}
  - {type: join, points: [hoist.end, car]}
excitations:
  - {type: motion, support: top, direction: lateral, displacement: sway}
solver: {end_time: 1.0, output_step: 0.01}
output: {grid_points: 5}
"""

AXIAL = """
name: post_axial
laws:
  travel: {type: jerk_limited, distance: 1.0, max_speed: 1.0, max_acceleration: 1.0,
           max_jerk: 4.0, start_time: 0.1}
components:
  - {id: hoist, type: rod, length: {offset: 50.0, terms: [{law: travel}]},
     linear_density: 1.5, axial_stiffness: 2.0e7, trials: 3}
  - {id: car, type: point_mass, mass: 1000}
interfaces:
  - {type: fixed, point: hoist.start}
  - {type: join, points: [hoist.end, car]}
solver: {end_time: 2.5, output_step: 0.01, method: generalized_alpha}
output: {grid_points: 3}
"""


def _write(text, path):
    doc = sdsm.case_from_text(text)
    return sdsm.write(sdsm.run(sdsm.build(doc)), doc, path)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("post")
    return _write(LATERAL, d / "lateral.h5"), _write(AXIAL, d / "axial.h5")


def test_lateral_channels_are_the_datasets(files):
    path = files[0]
    names = list_channels(path)
    for name in ("time", "car.acceleration.lateral", "car.displacement.lateral",
                 "hoist.tension@top", "hoist.tension@end", "hoist.displacement@end",
                 "hoist.length"):
        assert name in names
    with h5py.File(path) as f:
        assert np.array_equal(read_channel(path, "time"), f["time"][:])
        assert np.array_equal(read_channel(path, "car.acceleration.lateral"),
                              f["bodies/car/lateral/acceleration"][:])
        tension = f["components/hoist/tension"][:]
        assert np.array_equal(read_channel(path, "hoist.tension@top"), tension[:, 0])
        assert np.array_equal(read_channel(path, "hoist.tension@end"), tension[:, -1])
        assert np.array_equal(read_channel(path, "hoist.tension@0.5"), tension[:, 2])
        xi = f["components/hoist/xi"][:]
        expected = [np.interp(0.6, xi, row) for row in tension]
        assert np.allclose(read_channel(path, "hoist.tension@0.6"), expected, rtol=1e-14)
        assert np.array_equal(read_channel(path, "hoist.length"),
                              f["components/hoist/length"][:])


def test_axial_channels_and_total_acceleration(files):
    path = files[1]
    with h5py.File(path) as f:
        car = f["bodies/car/axial"]
        assert np.array_equal(read_channel(path, "car.displacement.axial"),
                              car["displacement"][:])
        total = read_channel(path, "car.total_acceleration.axial")
        assert np.array_equal(total, car["nominal_acceleration"][:] + car["acceleration"][:])
    got = read_channels(path, ["time", "hoist.tension@top"])
    assert set(got) == {"time", "hoist.tension@top"}
    assert got["hoist.tension@top"].shape == got["time"].shape


def test_post_processing_on_channels(files):
    path = files[1]
    t, top = read_channel(path, "time"), read_channel(path, "hoist.tension@top")
    safety = rope_safety(t, top, 1.0e6)
    assert safety.min_factor == pytest.approx(1.0e6 / top.max())
    assert not safety.compression and top.min() > 0
    assert rainflow(top).shape[1] == 3


@pytest.mark.parametrize("name", ["car.acceleration.vertical", "hoist.tension",
                                  "hoist.tension@1.5", "hoist.tension@middle",
                                  "hoist.length@top", "rope.tension@top", ""])
def test_missing_channel_lists_the_valid_ones(files, name):
    with pytest.raises(ChannelError, match="no channel") as err:
        read_channel(files[0], name)
    message = str(err.value)
    assert "car.acceleration.lateral" in message and "hoist.tension@top" in message
    assert isinstance(err.value, KeyError)


def test_a_file_without_time_is_not_a_result(tmp_path):
    path = tmp_path / "modes.h5"
    with h5py.File(path, "w") as f:
        f["modes/omega"] = np.ones(2)
    with pytest.raises(ChannelError, match="not a run result"):
        list_channels(path)


def test_ride_quality_from_the_channels_of_a_run(files):
    from sdsm.laws.profiles import JerkLimitedProfile
    from sdsm.post.ride import RideQualityError, ride_quality

    path = files[1]
    ch = read_channels(path, ["time", "car.nominal_velocity.axial",
                              "car.nominal_acceleration.axial", "car.total_acceleration.axial"])
    t, v = ch["time"], ch["car.nominal_velocity.axial"]
    law = JerkLimitedProfile(1.0, 1.0, 1.0, 4.0, start_time=0.1)  # the case law: no cruise
    with pytest.raises(RideQualityError, match="no constant-speed phase"):
        ride_quality(t, ch["car.total_acceleration.axial"], v)
    rq = ride_quality(t, ch["car.nominal_acceleration.axial"], v, require_constant_speed=False)
    assert rq.max_acceleration == pytest.approx(law.peak_acceleration, rel=1e-9)
    assert rq.max_deceleration == pytest.approx(law.peak_acceleration, rel=1e-9)
    assert rq.max_jerk == pytest.approx(4.0, rel=1e-6)
