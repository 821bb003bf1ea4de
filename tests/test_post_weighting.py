"""ISO 2631-1 / ISO 8041 frequency weightings against their defining transfer functions."""
import math

import numpy as np
import pytest
import scipy.signal

from sdsm.post.weighting import (PARAMETERS, apply_weighting, weighting_response,
                                 weighting_sos)

F = np.array([0.1, 0.3, 0.5, 1.0, 2.0, 3.0, 4.0, 6.3, 8.0, 12.5, 20.0, 50.0, 100.0, 250.0])


def _defining(name, f):
    """|H| as the product of the ISO 2631-1 Annex A factors, written out independently."""
    p = PARAMETERS[name]
    s = 2j * np.pi * f
    w = {k: 2 * np.pi * p[k] for k in ("f1", "f2", "f3", "f4")}
    q = 1 / math.sqrt(2)
    hh = 1 / (1 + w["f1"] / (q * s) + (w["f1"] / s) ** 2)
    hl = 1 / (1 + s / (q * w["f2"]) + (s / w["f2"]) ** 2)
    ht = (1 + s / w["f3"]) / (1 + s / (p["Q4"] * w["f4"]) + (s / w["f4"]) ** 2)
    h = p["K"] * hh * hl * ht
    if p["f5"] is not None:
        w5, w6 = 2 * np.pi * p["f5"], 2 * np.pi * p["f6"]
        h = h * ((1 + s / (p["Q5"] * w5) + (s / w5) ** 2)
                 / (1 + s / (p["Q6"] * w6) + (s / w6) ** 2) * (w5 / w6) ** 2)
    return np.abs(h)


def test_parameters_are_those_of_iso_2631_1_table_a2():
    wk, wd = PARAMETERS["Wk"], PARAMETERS["Wd"]
    assert (wk["f1"], wk["f2"], wk["f3"], wk["f4"], wk["Q4"]) == (0.4, 100.0, 12.5, 12.5, 0.63)
    assert (wk["f5"], wk["Q5"], wk["f6"], wk["Q6"], wk["K"]) == (2.37, 0.91, 3.35, 0.91, 1.0)
    assert (wd["f1"], wd["f2"], wd["f3"], wd["f4"], wd["Q4"]) == (0.4, 100.0, 2.0, 2.0, 0.63)
    assert wd["f5"] is None and wd["f6"] is None and wd["K"] == 1.0


@pytest.mark.parametrize("name", ["Wk", "Wd", "Wb"])
def test_analog_magnitude_is_the_product_of_the_defining_factors(name):
    assert np.allclose(weighting_response(name, F), _defining(name, F), rtol=1e-12)


# ISO 2631-1 Table 3 (x 1000), at the exact one-third-octave frequencies 10^(n/10).
TABLE = {"Wk": {-10: 31.2, -3: 418, 0: 482, 7: 1039, 8: 1054, 9: 1036, 10: 988, 20: 88.7},
         "Wd": {-10: 62.4, -3: 853, 0: 1011, 3: 890}}


@pytest.mark.parametrize("name", TABLE)
def test_known_table_values(name):
    n = np.array(list(TABLE[name]))
    expected = np.array(list(TABLE[name].values())) / 1000
    assert np.allclose(weighting_response(name, 10.0 ** (n / 10)), expected, rtol=5e-3)


def test_wk_is_about_one_between_4_and_8_hz_and_wd_about_one_at_1_hz():
    assert np.all(np.abs(weighting_response("Wk", np.linspace(4.5, 8, 20)) - 1.02) < 0.04)
    assert weighting_response("Wd", 1.0) == pytest.approx(1.0, abs=0.02)


@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_digital_filter_matches_analog_within_one_percent(name):
    fs = 1000.0
    f = np.geomspace(0.5, 20.0, 200)
    sos = weighting_sos(name, fs)
    _, h = scipy.signal.sosfreqz(sos, worN=f, fs=fs)
    assert np.max(np.abs(np.abs(h) / weighting_response(name, f) - 1)) < 0.01


def test_apply_weighting_scales_a_steady_sine_by_the_weighting():
    fs, f0 = 1000.0, 5.0
    t = np.arange(0, 20, 1 / fs)
    y = apply_weighting(np.sin(2 * np.pi * f0 * t), fs, "Wk")
    steady = y[t > 10]
    assert np.max(np.abs(steady)) == pytest.approx(weighting_response("Wk", f0), rel=5e-3)


def test_bad_name_and_sampling_rate():
    with pytest.raises(ValueError, match="unknown frequency weighting 'Wz'"):
        weighting_response("Wz", 1.0)
    with pytest.raises(ValueError, match="must be > 200 Hz"):
        weighting_sos("Wk", 150.0, band_limit=True)
    with pytest.raises(ValueError, match="too low"):
        weighting_sos("Wk", 5.0)


@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_low_sampling_rate_leaves_out_the_band_limit(name):
    fs = 50.0                                    # a result with output_step 0.02 s
    assert weighting_sos(name, fs).shape[0] == weighting_sos(name, 1000.0).shape[0] - 1
    f = np.geomspace(0.5, 5.0, 50)
    _, h = scipy.signal.sosfreqz(weighting_sos(name, fs), worN=f, fs=fs)
    analog = weighting_response(name, f, band_limit=False)
    assert np.max(np.abs(np.abs(h) / analog - 1)) < 0.03
    assert np.allclose(analog, weighting_response(name, f), rtol=2e-3)   # f2 = 100 Hz: tiny
