"""Build runtime laws from their case-file specs."""
from __future__ import annotations

import math
from pathlib import Path

from sdsm.laws.base import Law
from sdsm.laws.harmonic import Harmonic
from sdsm.laws.polynomial import Polynomial, constant, linear
from sdsm.laws.profiles import JerkLimitedProfile
from sdsm.laws.specs import (
    ConstantLaw,
    HarmonicLaw,
    JerkLimitedLaw,
    LinearLaw,
    PolynomialLaw,
    RaisedCosineLaw,
    TabulatedLaw,
)
from sdsm.laws.tabulated import load_tabulated


def make_law(spec: object, base_dir: Path) -> Law:
    """Build the runtime law described by ``spec``.

    Parameters
    ----------
    spec : LawSpec
        A validated law model (one of the classes of :mod:`sdsm.laws.specs`).
    base_dir : pathlib.Path
        Directory that relative file paths (tabulated laws) are resolved against, normally
        the case file's directory.

    Returns
    -------
    Law
        The immutable runtime law.

    Raises
    ------
    CaseError
        A tabulated law's file cannot be read or holds an invalid table.
    TypeError
        ``spec`` is not a law spec.
    """
    if isinstance(spec, ConstantLaw):
        return constant(spec.value)
    if isinstance(spec, LinearLaw):
        return linear(spec.initial, spec.speed, spec.start_time)
    if isinstance(spec, PolynomialLaw):
        return Polynomial(spec.coefficients, spec.start_time)
    if isinstance(spec, HarmonicLaw):
        fields = ("amplitude", "frequency", "phase", "offset", "start_time", "ramp_time")
        return Harmonic(**{name: getattr(spec, name) for name in fields})
    if isinstance(spec, RaisedCosineLaw):
        # A (1 - cos w tau) = A + A sin(w tau - pi/2)
        return Harmonic(amplitude=spec.amplitude, frequency=spec.frequency,
                        phase=-0.5 * math.pi, offset=spec.offset + spec.amplitude,
                        start_time=spec.start_time)
    if isinstance(spec, JerkLimitedLaw):
        return JerkLimitedProfile(
            distance=spec.distance,
            max_speed=spec.max_speed,
            max_acceleration=spec.max_acceleration,
            max_jerk=spec.max_jerk,
            start_time=spec.start_time,
            initial=spec.initial,
        )
    if isinstance(spec, TabulatedLaw):
        return load_tabulated(
            Path(base_dir) / spec.file,
            time_column=spec.time_column,
            value_column=spec.value_column,
            skip_header=spec.skip_header,
            scale=spec.scale,
            time_offset=spec.time_offset,
        )
    raise TypeError(f"not a law spec: {type(spec).__name__}")
