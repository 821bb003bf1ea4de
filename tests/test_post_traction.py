"""Traction at a sheave (EN 81-50 friction factors) and rope safety, synthetic tensions."""
import math

import numpy as np
import pytest

from sdsm.post.safety import RopeSafetyError, rope_safety, safety_factor
from sdsm.post.traction import (TractionError, friction_coefficient, friction_from_groove,
                                traction_limit, traction_margin, traction_ratio)


def test_ratio_is_larger_over_smaller_and_slack_is_infinite():
    t1 = np.array([2.0, 1.0, 3.0, 1.0])
    t2 = np.array([1.0, 4.0, 3.0, 0.0])
    assert np.array_equal(traction_ratio(t1, t2), [2.0, 4.0, 1.0, np.inf])
    with pytest.raises(TractionError, match="shape"):
        traction_ratio(t1, t2[:3])


def test_limit_is_euler_eytelwein():
    assert traction_limit(0.2, math.pi) == pytest.approx(math.exp(0.2 * math.pi))
    with pytest.raises(TractionError):
        traction_limit(0.2, 0.0)


def test_friction_factors_of_the_lift_standard_grooves():
    mu = 0.1
    assert friction_from_groove("semicircular", 0.0, mu) == pytest.approx(4 * mu / math.pi)
    gamma, beta = math.radians(30), math.radians(95)
    assert friction_from_groove("semicircular", gamma, mu) == pytest.approx(
        mu * 4 * math.cos(gamma / 2) / (math.pi - gamma + math.sin(gamma)))
    assert friction_from_groove("undercut", beta, mu, seat_angle=gamma) == pytest.approx(
        mu * 4 * (math.cos(gamma / 2) - math.sin(beta / 2))
        / (math.pi - beta - gamma - math.sin(beta) + math.sin(gamma)))
    assert friction_from_groove("v_undercut", beta, mu) == pytest.approx(
        friction_from_groove("undercut", beta, mu, seat_angle=0.0))
    assert friction_from_groove("v_hardened", math.radians(40), mu) == pytest.approx(
        mu / math.sin(math.radians(20)))
    # an undercut raises the friction factor
    assert friction_from_groove("undercut", beta, mu) > friction_from_groove(
        "semicircular", 0.0, mu)
    with pytest.raises(TractionError, match="unknown groove type 'u'"):
        friction_from_groove("u", 1.0)
    with pytest.raises(TractionError, match="friction coefficient"):
        friction_from_groove("v_hardened", 1.0, mu=0.0)


def test_friction_coefficients_of_en_81_50():
    assert friction_coefficient("loading") == 0.1
    assert friction_coefficient("emergency_braking", 5.0) == pytest.approx(0.1 / 1.5)
    assert friction_coefficient("stalled") == 0.2
    with pytest.raises(TractionError):
        friction_coefficient("braking")


def test_margin_over_time_and_worst_instant():
    time = np.linspace(0.0, 4 * np.pi, 161)           # holds pi/2
    car = 20000.0 + 3000.0 * np.sin(time)           # N
    cwt = np.full_like(time, 18000.0)
    f, alpha = 0.1, math.pi
    check = traction_margin(car, cwt, f, alpha, time=time)
    ratio = np.maximum(car, cwt) / np.minimum(car, cwt)
    assert np.allclose(check.margin, 1 - ratio / math.exp(f * alpha))
    assert check.worst_index == int(np.argmax(ratio))
    assert check.worst_time == pytest.approx(time[np.argmax(ratio)])
    assert check.worst_margin == pytest.approx(1 - 23000 / 18000 / math.exp(0.1 * math.pi),
                                               rel=1e-12)
    assert check.holds                               # 1.278 < exp(0.314) = 1.369
    lost = traction_margin(car, cwt, 0.05, alpha, time=time)
    assert not lost.holds and lost.worst_margin < 0
    slack = traction_margin(car, np.where(time > 5.0, 0.0, cwt), f, alpha)
    assert not slack.holds and slack.worst_margin == -np.inf and slack.worst_time is None


def test_safety_factor_over_time_and_minimum():
    time = np.array([0.0, 1.0, 2.0])
    tension = np.array([[10.0, 5.0], [20.0, 4.0], [8.0, 2.0]]) * 1e3   # (nt, ng) [N]
    factor = safety_factor(tension, 2.4e5)
    assert np.allclose(factor, [24.0, 12.0, 30.0])
    s = rope_safety(time, tension, 2.4e5)
    assert s.min_factor == 12.0 and s.min_factor_time == 1.0
    assert s.min_tension == 2000.0 and s.min_tension_time == 2.0
    assert s.min_tension_grid_index == 1
    assert not s.compression and s.first_compression_time is None


def test_compression_is_flagged_with_its_first_time():
    time = np.linspace(0.0, 1.0, 11)
    tension = 1000.0 * np.cos(2 * np.pi * time)[:, None] * np.array([1.0, 0.5])
    s = rope_safety(time, tension, 1.0e5)
    assert s.compression and s.first_compression_time == pytest.approx(0.3)
    assert s.min_tension == pytest.approx(-1000.0)
    assert s.min_factor == pytest.approx(100.0)


@pytest.mark.parametrize("mbl", [0.0, -1.0, float("nan")])
def test_breaking_load_must_be_positive(mbl):
    with pytest.raises(RopeSafetyError, match="minimum breaking load must be > 0"):
        safety_factor(np.ones(3), mbl)
