"""ISO 18738-1 ride-quality measures on signals with known answers."""
import math

import numpy as np
import pytest

from sdsm.laws.profiles import JerkLimitedProfile
from sdsm.post.ride import (MOTION_MEASURES, RideQualityError, a95, constant_speed_region,
                            half_cycle_peaks, peak_to_peak, ride_quality, weighted_vibration)
from sdsm.post.weighting import weighting_response


def test_a95_is_the_value_95_percent_are_at_or_below():
    assert a95(np.arange(1, 101)) == 95
    assert a95(np.arange(20, 0, -1)) == 19
    assert a95([3.0]) == 3.0
    with pytest.raises(RideQualityError):
        a95([])


def test_pure_sine_peak_to_peak_is_twice_the_amplitude():
    t = np.linspace(0, 10, 10001)
    x = 0.03 * np.sin(2 * np.pi * 1.3 * t + 0.4)
    pp = peak_to_peak(x)
    assert pp.size == 24     # 27 runs of one sign, the first and last cut by the record
    assert peak_to_peak(x, complete=False).size == 26
    assert np.allclose(pp, 0.06, rtol=1e-4)
    assert a95(pp) == pytest.approx(0.06, rel=1e-4)


def test_sum_of_two_sines():
    # x = sin t + sin(2t)/2 = sin t (1 + cos t): zeros only at k pi, extremes +-3 sqrt(3)/4
    t = np.linspace(0, 10 * np.pi, 200001)
    x = np.sin(t) + 0.5 * np.sin(2 * t)
    peaks = half_cycle_peaks(x)
    assert np.allclose(np.abs(peaks), 3 * math.sqrt(3) / 4, rtol=1e-6)
    assert np.all(peaks[::2] > 0) and np.all(peaks[1::2] < 0)
    assert np.allclose(peak_to_peak(x), 3 * math.sqrt(3) / 2, rtol=1e-6)
    # y = sin t + sin(3t)/5 = sin t (1.6 - 0.8 sin^2 t): extreme at sin t = sqrt(2/3)
    y = np.sin(t) + 0.2 * np.sin(3 * t)
    assert np.allclose(peak_to_peak(y), 2 * math.sqrt(2 / 3) * 3.2 / 3, rtol=1e-6)


def test_alternating_amplitudes_give_the_sum_of_adjacent_peaks():
    x = np.array([0, 1, 0, -3, 0, 2, 0, -1, 0], dtype=float)
    assert list(half_cycle_peaks(x)) == [1, -3, 2, -1]
    assert list(peak_to_peak(x)) == [4, 5, 3]
    assert a95(peak_to_peak(x)) == 5


def test_noise_free_step():
    step = np.where(np.arange(100) < 50, -0.2, 0.5)
    assert peak_to_peak(step).size == 0               # both runs cut by the record
    assert list(peak_to_peak(step, complete=False)) == [pytest.approx(0.7)]
    pulse = np.concatenate([np.zeros(5), np.full(20, -0.2), np.full(20, 0.5), np.zeros(5)])
    assert list(peak_to_peak(pulse)) == [pytest.approx(0.7)]
    assert peak_to_peak(np.full(10, 0.5)).size == 0   # one sign: no half-cycle pair
    assert peak_to_peak(np.zeros(10)).size == 0


def _trip(distance, v=5.0, a=1.0, j=1.5, dt=0.01):
    law = JerkLimitedProfile(distance, v, a, j, start_time=2.0)
    t = np.arange(0.0, law.end_time + 2.0, dt)
    rows = law.evaluate(t)
    return law, t, rows[1], rows[2]


@pytest.mark.parametrize("distance", [240.0, -240.0])
def test_closed_form_trip_gives_the_law_limits(distance):
    law, t, v, acc = _trip(distance)
    rq = ride_quality(t, acc, v)
    assert rq.max_acceleration == pytest.approx(1.0, abs=1e-12)
    assert rq.max_deceleration == pytest.approx(1.0, abs=1e-12)
    assert rq.a95_acceleration == pytest.approx(1.0, abs=1e-12)
    assert rq.a95_deceleration == pytest.approx(1.0, abs=1e-12)
    assert rq.max_jerk == pytest.approx(1.5, rel=1e-9)
    cruise_start = 2.0 + sum(law.phases[:3])
    cruise_end = cruise_start + law.phases[3]
    assert rq.constant_speed[0] == pytest.approx(cruise_start, abs=0.02)
    assert rq.constant_speed[1] == pytest.approx(cruise_end, abs=0.02)
    assert rq.max_peak_to_peak == 0.0 and rq.a95_peak_to_peak == 0.0


def test_vibration_in_the_constant_speed_region_only():
    law, t, v, acc = _trip(240.0)
    region = constant_speed_region(t, v)
    vib = np.zeros_like(t)
    vib[region] = 0.02 * np.sin(2 * np.pi * 2.5 * (t[region] - t[region][0]))
    vib[t < 3.0] = 0.5 * np.sin(2 * np.pi * 2.0 * t[t < 3.0])   # outside: ignored
    rq = ride_quality(t, acc + vib, v, vibration=vib)
    assert rq.max_peak_to_peak == pytest.approx(0.04, rel=1e-3)
    assert rq.a95_peak_to_peak == pytest.approx(0.04, rel=1e-3)


def test_trip_without_cruise_raises_and_names_the_measures_that_apply():
    law, t, v, acc = _trip(0.5)       # reaches neither 5 m/s nor 1 m/s^2
    assert law.phases[3] == 0.0
    with pytest.raises(RideQualityError, match="no constant-speed phase") as err:
        ride_quality(t, acc, v)
    for measure in MOTION_MEASURES:
        assert measure in str(err.value)
    rq = ride_quality(t, acc, v, require_constant_speed=False)
    assert rq.max_peak_to_peak is None and rq.constant_speed is None
    assert rq.max_acceleration == pytest.approx(law.peak_acceleration, rel=1e-3)
    assert rq.max_acceleration < 1.0
    assert rq.max_jerk == pytest.approx(1.5, rel=1e-9)


def test_rated_speed_not_reached_is_no_constant_speed_phase():
    law, t, v, acc = _trip(240.0)
    with pytest.raises(RideQualityError):
        ride_quality(t, acc, v, rated_speed=6.0)


def test_mismatched_arrays():
    with pytest.raises(RideQualityError, match="same length"):
        ride_quality(np.arange(5.0), np.zeros(5), np.zeros(4))


@pytest.mark.parametrize("direction, name", [("axial", "Wk"), ("lateral", "Wd")])
def test_weighted_vibration_of_a_steady_sine(direction, name):
    fs, f0 = 50.0, 1.5
    t = np.arange(0.0, 40.0, 1.0 / fs)
    w = weighted_vibration(t, 0.1 * np.sin(2 * np.pi * f0 * t), direction)
    pp = peak_to_peak(w[t > 20.0])
    assert np.allclose(pp, 0.2 * weighting_response(name, f0), rtol=0.03)
    with pytest.raises(RideQualityError, match="uniformly spaced"):
        weighted_vibration(t ** 2, t, direction)
    with pytest.raises(RideQualityError, match="unknown direction"):
        weighted_vibration(t, t, "z")
