"""Tests of the motion laws (sdsm.laws): derivatives, S-curve profile, tables, specs."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from pydantic import TypeAdapter, ValidationError

from sdsm.errors import CaseError
from sdsm.laws import (
    Affine,
    ConstantLaw,
    HarmonicLaw,
    JerkLimitedLaw,
    Law,
    LawSpec,
    LinearLaw,
    PolynomialLaw,
    TabulatedLaw,
    make_law,
)
from sdsm.laws.harmonic import Harmonic
from sdsm.laws.polynomial import Polynomial
from sdsm.laws.profiles import JerkLimitedProfile

HERE = Path(".")
ADAPTER = TypeAdapter(LawSpec)


def build(**data) -> Law:
    """Validate a YAML-like mapping as a LawSpec and build its runtime law."""
    return make_law(ADAPTER.validate_python(data), HERE)


def assert_fd_consistent(law: Law, t: np.ndarray, h: float, rtol: float) -> None:
    """Rows 1..3 equal central differences of rows 0..2, to ``rtol`` of each row's max."""
    rows = law.evaluate(t)
    fd = (law.evaluate(t + h) - law.evaluate(t - h)) / (2.0 * h)
    for k in range(3):
        scale = max(np.max(np.abs(rows[k + 1])), 1.0)
        error = np.max(np.abs(fd[k] - rows[k + 1]))
        assert error <= rtol * scale, f"row {k + 1}: error {error:.3e} > {rtol * scale:.3e}"


def away_from(t: np.ndarray, breakpoints: tuple[float, ...], gap: float) -> np.ndarray:
    """The times of ``t`` farther than ``gap`` from every breakpoint."""
    if not breakpoints:
        return t
    distance = np.min(np.abs(t[:, None] - np.asarray(breakpoints)[None, :]), axis=1)
    return t[distance > gap]


# ---------------------------------------------------------------- constant / linear / polynomial


def test_constant_rows_and_shape():
    law = build(type="constant", value=2.5)
    t = np.linspace(-3.0, 3.0, 12).reshape(3, 4)
    rows = law.evaluate(t)
    assert rows.shape == (4, 3, 4)
    np.testing.assert_array_equal(rows[0], 2.5)
    np.testing.assert_array_equal(rows[1:], 0.0)
    assert law.evaluate(1.0).shape == (4,)
    assert law.domain == (-math.inf, math.inf)
    assert law.breakpoints == ()


def test_linear_is_straight_line_for_all_t():
    law = build(type="linear", initial=1.0, speed=-0.75, start_time=2.0)
    t = np.array([-5.0, 0.0, 2.0, 7.5])
    rows = law.evaluate(t)
    np.testing.assert_allclose(rows[0], 1.0 - 0.75 * (t - 2.0), rtol=0, atol=1e-14)
    np.testing.assert_array_equal(rows[1], -0.75)
    np.testing.assert_array_equal(rows[2:], 0.0)


def test_polynomial_closed_form_and_fd():
    c = (0.5, -1.0, 0.25, 0.125, -0.02)
    law = build(type="polynomial", coefficients=list(c), start_time=1.0)
    t = np.linspace(-2.0, 4.0, 41)
    tau = t - 1.0
    rows = law.evaluate(t)
    expected = (
        c[0] + c[1] * tau + c[2] * tau**2 + c[3] * tau**3 + c[4] * tau**4,
        c[1] + 2 * c[2] * tau + 3 * c[3] * tau**2 + 4 * c[4] * tau**3,
        2 * c[2] + 6 * c[3] * tau + 12 * c[4] * tau**2,
        6 * c[3] + 24 * c[4] * tau,
    )
    np.testing.assert_allclose(rows, np.array(expected), rtol=1e-13, atol=1e-13)
    assert_fd_consistent(law, t, h=1e-4, rtol=1e-7)


def test_short_polynomial_has_zero_higher_rates():
    law = build(type="polynomial", coefficients=[3.0])
    rows = law.evaluate(np.array([0.0, 10.0]))
    np.testing.assert_array_equal(rows[0], 3.0)
    np.testing.assert_array_equal(rows[1:], 0.0)


# ---------------------------------------------------------------- harmonic


def test_harmonic_without_ramp_is_pure_sine():
    law = build(type="harmonic", amplitude=0.2, frequency=0.5, phase=0.3, offset=1.0,
                start_time=2.0)
    t = np.linspace(-4.0, 6.0, 101)
    theta = math.pi * (t - 2.0) + 0.3
    np.testing.assert_allclose(law.evaluate(t)[0], 1.0 + 0.2 * np.sin(theta), rtol=0, atol=1e-14)
    np.testing.assert_allclose(law.evaluate(t)[3], -0.2 * math.pi**3 * np.cos(theta), atol=1e-13)
    assert law.breakpoints == ()
    assert_fd_consistent(law, t, h=1e-4, rtol=1e-7)


def test_harmonic_ramp_value_before_start_is_offset():
    law = build(type="harmonic", amplitude=0.3, frequency=0.8, offset=-0.5, start_time=1.0,
                ramp_time=3.0)
    rows = law.evaluate(np.array([-10.0, 0.0, 1.0]))
    np.testing.assert_array_equal(rows[0], -0.5)
    np.testing.assert_array_equal(rows[1:], 0.0)
    assert law.breakpoints == (1.0, 4.0)


def test_harmonic_ramp_fd_consistent_and_joins_pure_sine():
    spec = dict(type="harmonic", amplitude=0.3, frequency=0.8, phase=0.4, offset=0.1,
                start_time=1.0)
    ramped, pure = build(**spec, ramp_time=3.0), build(**spec)
    t = away_from(np.linspace(-1.0, 8.0, 181), ramped.breakpoints, gap=1e-3)
    assert_fd_consistent(ramped, t, h=1e-4, rtol=1e-7)
    after = np.linspace(4.0, 9.0, 11)
    np.testing.assert_allclose(ramped.evaluate(after), pure.evaluate(after), rtol=0, atol=1e-12)


def test_harmonic_ramp_c3_across_ramp_ends():
    law = build(type="harmonic", amplitude=0.3, frequency=0.8, start_time=1.0, ramp_time=3.0)
    for b in law.breakpoints:
        left, right = law.evaluate(b - 1e-11), law.evaluate(b + 1e-11)
        np.testing.assert_allclose(left, right, rtol=0, atol=1e-8)


# ---------------------------------------------------------------- jerk-limited profile

LIMITS = dict(max_speed=4.0, max_acceleration=1.0, max_jerk=1.5)
TRIPS = {  # name: (distance, regime) with the LIMITS above
    "long": 200.0,  # (i) speed and acceleration reached
    "medium": 10.0,  # (ii) accel reached, speed not (needs 2A^3/J^2 <= D < A/J V + V^2/A)
    "short": 0.5,  # (iii) neither reached (D < 2 A^3/J^2 = 0.889 m)
}


def profile(distance: float, initial: float = 3.0, start_time: float = 1.5, **limits) -> Law:
    """A jerk-limited law built through its spec."""
    return build(type="jerk_limited", distance=distance, initial=initial, start_time=start_time,
                 **(limits or LIMITS))


def dense(law: Law, n: int = 200_001) -> np.ndarray:
    """Dense sample times from 1 s before departure to 1 s after arrival."""
    return np.linspace(law.start_time - 1.0, law.end_time + 1.0, n)


@pytest.mark.parametrize("name", TRIPS)
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_profile_distance_exact(name, sign):
    distance = sign * TRIPS[name]
    law = profile(distance)
    target = 3.0 + distance
    assert law.evaluate(law.end_time)[0] == target
    just_before = np.nextafter(law.end_time, -math.inf)
    integrated = law.evaluate(just_before)[0]  # from the phase polynomials, not the end clamp
    assert abs(integrated - target) <= 1e-12 * abs(target)
    np.testing.assert_array_equal(law.evaluate(law.start_time - 1.0), [3.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(law.evaluate(law.end_time + 5.0), [target, 0.0, 0.0, 0.0])
    assert law.duration == pytest.approx(sum(law.phases), rel=1e-15)
    assert law.end_time == pytest.approx(1.5 + law.duration, rel=1e-15)


@pytest.mark.parametrize("name", TRIPS)
def test_profile_respects_limits(name):
    law = profile(-TRIPS[name])
    rows = law.evaluate(dense(law))
    for k, limit in enumerate((4.0, 1.0, 1.5), start=1):
        assert np.max(np.abs(rows[k])) <= limit * (1.0 + 1e-12), f"row {k}"
    np.testing.assert_array_equal(np.unique(np.abs(rows[3])), [0.0, 1.5])


def test_profile_regimes():
    long, medium, short = (profile(TRIPS[k]) for k in ("long", "medium", "short"))
    assert long.phases[3] > 0 and long.phases[1] > 0
    assert np.max(np.abs(long.evaluate(dense(long))[1])) == pytest.approx(4.0, rel=1e-12)
    assert np.max(np.abs(long.evaluate(dense(long))[2])) == pytest.approx(1.0, rel=1e-12)
    assert medium.phases[3] == 0.0 and medium.phases[1] > 0
    assert medium.peak_acceleration == pytest.approx(1.0, rel=1e-14)
    assert medium.peak_speed < 4.0
    assert short.phases[1] == 0.0 and short.phases[3] == 0.0
    assert short.peak_acceleration == pytest.approx((0.5 * 1.5**2 / 2.0) ** (1 / 3), rel=1e-13)
    assert short.peak_acceleration < 1.0


def test_profile_speed_reached_without_accel_limit():
    law = profile(20.0, max_speed=0.5, max_acceleration=1.0, max_jerk=1.5)  # V J < A^2
    rows = law.evaluate(dense(law))
    assert np.max(rows[1]) == pytest.approx(0.5, rel=1e-12)
    assert np.max(rows[2]) <= math.sqrt(0.5 * 1.5) * (1.0 + 1e-12)
    peak = law.evaluate(law.start_time + law.phases[0])[2]  # end of the jerk-up phase
    assert peak == pytest.approx(math.sqrt(0.5 * 1.5), rel=1e-12)
    assert law.peak_acceleration == pytest.approx(math.sqrt(0.5 * 1.5), rel=1e-12)
    assert law.phases[1] == 0.0 and law.phases[3] > 0


def test_profile_duration_closed_form_long_trip():
    law = profile(200.0)
    assert law.duration == pytest.approx(200.0 / 4.0 + 4.0 / 1.0 + 1.0 / 1.5, rel=1e-14)


@pytest.mark.parametrize("name", TRIPS)
def test_profile_continuous_across_breakpoints(name):
    law = profile(TRIPS[name])
    breakpoints = np.asarray(law.breakpoints)
    assert breakpoints[0] == law.start_time and breakpoints[-1] == law.end_time
    assert np.all(np.diff(breakpoints) > 0)
    left, right = law.evaluate(breakpoints - 1e-10), law.evaluate(breakpoints + 1e-10)
    np.testing.assert_allclose(left[:3], right[:3], rtol=0, atol=1e-9)
    jumps = np.abs(left[3] - right[3])
    assert np.all(jumps >= 1.5 - 1e-12)  # the jerk jumps at every listed breakpoint


@pytest.mark.parametrize("name", TRIPS)
def test_profile_fd_consistent(name):
    law = profile(TRIPS[name])
    t = away_from(np.linspace(law.start_time - 0.5, law.end_time + 0.5, 2001),
                  law.breakpoints, gap=1e-3)
    assert_fd_consistent(law, t, h=1e-5, rtol=1e-6)


@pytest.mark.parametrize("name", TRIPS)
def test_profile_negative_distance_mirrors(name):
    up, down = profile(TRIPS[name]), profile(-TRIPS[name])
    t = dense(up, 5001)
    rows_up, rows_down = up.evaluate(t), down.evaluate(t)
    np.testing.assert_allclose(rows_down[0] - 3.0, -(rows_up[0] - 3.0), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(rows_down[1:], -rows_up[1:])
    assert down.breakpoints == up.breakpoints and down.phases == up.phases


# ---------------------------------------------------------------- affine


def test_affine_is_sum_of_terms():
    travel = profile(TRIPS["medium"])
    sway = build(type="harmonic", amplitude=0.1, frequency=0.3, start_time=0.0, ramp_time=2.0)
    law = Affine(50.0, ((-1.0, travel), (2.0, sway)))
    t = np.linspace(-1.0, 20.0, 301)
    expected = -travel.evaluate(t) + 2.0 * sway.evaluate(t)
    expected[0] += 50.0
    np.testing.assert_allclose(law.evaluate(t), expected, rtol=0, atol=1e-13)
    assert law.evaluate(3.0).shape == (4,)
    assert law.breakpoints == tuple(sorted(set(travel.breakpoints) | {0.0, 2.0}))
    assert law.domain == (-math.inf, math.inf)


def test_affine_domain_is_intersection(tmp_path):
    t = np.linspace(2.0, 9.0, 30)
    (tmp_path / "a.csv").write_text("".join(f"{x},{x**2}\n" for x in t))
    table = make_law(TabulatedLaw(file="a.csv"), tmp_path)
    law = Affine(0.0, ((1.0, table), (1.0, build(type="constant", value=1.0))))
    assert law.domain == (2.0, 9.0)
    assert Affine(4.0).domain == (-math.inf, math.inf)
    np.testing.assert_array_equal(Affine(4.0).evaluate(np.zeros(3)), [[4.0] * 3] + [[0.0] * 3] * 3)


# ---------------------------------------------------------------- tabulated


def write_sine(path: Path, n: int = 201, header: str = "time,position\n") -> np.ndarray:
    """Write samples of sin on [0, 2 pi] and return the times."""
    t = np.linspace(0.0, 2.0 * math.pi, n)
    rows = zip(t.tolist(), np.sin(t).tolist())
    path.write_text(header + "".join(f"{a!r},{b!r}\n" for a, b in rows))
    return t


def test_tabulated_reproduces_sine(tmp_path):
    write_sine(tmp_path / "sine.csv")
    law = make_law(TabulatedLaw(file="sine.csv"), tmp_path)
    assert law.domain == (0.0, 2.0 * math.pi)
    assert law.degree == 5
    t = np.linspace(0.5, 2.0 * math.pi - 0.5, 997)
    rows = law.evaluate(t)
    assert np.max(np.abs(rows[0] - np.sin(t))) <= 1e-6
    assert np.max(np.abs(rows[1] - np.cos(t))) <= 1e-3
    assert np.max(np.abs(rows[2] + np.sin(t))) <= 1e-2
    assert_fd_consistent(law, t, h=1e-4, rtol=1e-5)


def test_tabulated_holds_end_values_outside_domain(tmp_path):
    write_sine(tmp_path / "sine.csv")
    law = make_law(TabulatedLaw(file="sine.csv"), tmp_path)
    rows = law.evaluate(np.array([-1.0, 10.0]))
    np.testing.assert_allclose(rows[0], [0.0, math.sin(2.0 * math.pi)], atol=1e-15)
    np.testing.assert_array_equal(rows[1:], 0.0)


def test_tabulated_columns_scale_offset_and_header(tmp_path):
    t = np.linspace(0.0, 3.0, 61)
    header = ["# comment", "index value time", ""]
    lines = header + [f"{i} {2 * x + 1} {x}" for i, x in enumerate(t)]
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "ws.txt").write_text("\n".join(lines) + "\n")
    spec = TabulatedLaw(file="sub/ws.txt", time_column=2, value_column=1, skip_header=2,
                        scale=0.5, time_offset=10.0)
    law = make_law(spec, tmp_path)
    assert law.domain == (10.0, 13.0)
    rows = law.evaluate(np.array([10.5, 12.0]))
    np.testing.assert_allclose(rows[0], 0.5 * (2 * np.array([0.5, 2.0]) + 1), atol=1e-12)
    np.testing.assert_allclose(rows[1], 1.0, atol=1e-9)


def test_tabulated_two_rows_is_linear(tmp_path):
    (tmp_path / "two.csv").write_text("0,1\n2,5\n")
    law = make_law(TabulatedLaw(file="two.csv"), tmp_path)
    assert law.degree == 1
    np.testing.assert_allclose(law.evaluate(1.0), [3.0, 2.0, 0.0, 0.0], atol=1e-14)


@pytest.mark.parametrize(
    ("text", "fragments"),
    [
        ("t,x\n0,0\n1,1\n1,2\n", ["line 4", "strictly increasing"]),
        ("t,x\n0,0\n2,1\n1,2\n", ["line 4", "strictly increasing"]),
        ("t,x\n0,0\n1,nan\n2,2\n", ["line 3", "value nan is not finite"]),
        ("t,x\n0,0\ninf,1\n", ["line 3", "time inf is not finite"]),
        ("t,x\n0,0\n1,abc\n", ["line 3", "is not a number"]),
        ("t,x\n0,0\n1\n", ["line 3", "expected at least 2"]),
        ("t,x\n0,0\n", ["at least 2 (time, value) rows"]),
    ],
)
def test_tabulated_bad_table_raises_case_error(tmp_path, text, fragments):
    (tmp_path / "bad.csv").write_text(text)
    with pytest.raises(CaseError) as info:
        make_law(TabulatedLaw(file="bad.csv"), tmp_path)
    message = str(info.value)
    assert "bad.csv" in message and "\n" not in message
    for fragment in fragments:
        assert fragment in message


def test_tabulated_missing_file_raises_case_error(tmp_path):
    with pytest.raises(CaseError, match=r"missing\.csv.*cannot be read.*CSV file"):
        make_law(TabulatedLaw(file="missing.csv"), tmp_path)


# ---------------------------------------------------------------- specs

JL = dict(type="jerk_limited", distance=10.0)
UNIT_LIMITS = dict(max_speed=1.0, max_acceleration=1.0, max_jerk=1.0)


@pytest.mark.parametrize(
    "data",
    [
        dict(type="constant", value=1.0, unit="m"),  # unknown key
        dict(type="linear"),  # speed missing
        dict(type="polynomial", coefficients=[]),
        dict(type="harmonic", amplitude=1.0, frequency=0.0),
        dict(type="harmonic", amplitude=1.0, frequency=1.0, ramp_time=-1.0),
        {**JL, **UNIT_LIMITS, "max_speed": 0.0},
        {**JL, **UNIT_LIMITS, "max_acceleration": -1.0},
        {**JL, **UNIT_LIMITS, "max_jerk": 0.0},
        {**JL, **UNIT_LIMITS, "distance": 0.0},
        {**JL, **UNIT_LIMITS, "distance": math.inf},
        {**JL, **UNIT_LIMITS, "max_speed": math.nan},
        {**JL, "max_speed": 1.0, "max_acceleration": 1.0},  # max_jerk missing
        dict(type="tabulated", file="a.csv", time_column=1, value_column=1),
        dict(type="tabulated", file="a.csv", skip_header=-1),
        dict(type="spline", file="a.csv"),  # unknown type
    ],
)
def test_spec_rejects_invalid(data):
    with pytest.raises(ValidationError):
        ADAPTER.validate_python(data)


def test_spec_frozen_defaults_and_schema():
    spec = ADAPTER.validate_python(dict(type="linear", speed=2.0))
    assert isinstance(spec, LinearLaw) and spec.initial == 0.0 and spec.start_time == 0.0
    assert isinstance(ADAPTER.validate_python({**JL, **UNIT_LIMITS}), JerkLimitedLaw)
    with pytest.raises(ValidationError):
        spec.speed = 3.0
    schema = ADAPTER.json_schema()
    for cls in (ConstantLaw, LinearLaw, PolynomialLaw, HarmonicLaw, JerkLimitedLaw, TabulatedLaw):
        definition = schema["$defs"][cls.__name__]
        assert definition["description"]
        assert all(p.get("description") for p in definition["properties"].values())


@pytest.mark.parametrize("law", [
    JerkLimitedProfile(200.0, 4.0, 1.0, 1.5, 1.0, 3.0),
    JerkLimitedProfile(-0.3, 4.0, 1.0, 1.5),
    Harmonic(0.1, 0.2, 0.3, 0.01, 1.0, 5.0),
    Harmonic(0.1, 0.2),
    Polynomial((1.0, 2.0, 3.0, 4.0), 0.5),
])
def test_instant_evaluation_equals_vectorised_evaluation(law):
    """A law's one function at one instant computes in plain floats (the per-step path); it
    must give the array's rows exactly."""
    times = np.linspace(-2.0, 70.0, 1001)
    scalar = np.array([law.evaluate(float(t)) for t in times]).T
    assert np.array_equal(scalar, law.evaluate(times))


def test_smoothstep_ends_skip_the_polynomials_with_the_same_bits():
    """Where the whole array is past the ramp (or not yet in it) the rows are set directly:
    exactly what the integer-coefficient polynomials give there, sign of zero included."""
    from numpy.polynomial import polynomial as npoly

    from sdsm.laws.harmonic import _SMOOTHSTEP_ROWS, smoothstep_rows

    for u in (np.linspace(1.0, 3.0, 9), np.linspace(-2.0, 0.0, 9), np.array([[1.5, 1.0]]),
              np.linspace(-0.5, 1.5, 9)):
        got = smoothstep_rows(u)
        for row, coefficients in zip(got, _SMOOTHSTEP_ROWS):
            ref = npoly.polyval(np.clip(u, 0.0, 1.0), coefficients)
            assert row.shape == u.shape
            assert np.array_equal(row, ref) and np.array_equal(np.signbit(row), np.signbit(ref))
