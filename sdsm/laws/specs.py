"""Pydantic models of the motion laws as written in a YAML case file.

The ``type`` key selects the law; :data:`LawSpec` is the discriminated union. The models only
describe and validate; :func:`sdsm.laws.make_law` builds the runtime law.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Literal, Union

from pydantic import (BaseModel, BeforeValidator, ConfigDict, Field, field_validator,
                      model_validator)
from pydantic_core import PydanticCustomError


def refuse_bool(value):
    """A number field's guard: YAML reads `yes`, `on`, `true` as booleans, and pydantic would
    take them as 1 (``mass: yes`` a 1 kg car); a boolean given for a number is an error."""
    if isinstance(value, bool):
        raise PydanticCustomError("bool_number", "expected a number, got a boolean")
    return value


NotBool = BeforeValidator(refuse_bool)
"""Metadata of every numeric field of a case: booleans refused (see :func:`refuse_bool`)."""
FiniteFloat = Annotated[float, Field(allow_inf_nan=False), NotBool]
"""A finite number (no inf, NaN or boolean)."""
Count = Annotated[int, NotBool]
"""An integer (no boolean)."""

MAX_RATE = 1e100
"""Largest angular frequency or ramp rate of a law [1/s]: its cube, in the law's jerk, stays
far inside the float range (with room for the amplitude)."""


def _cube_finite(rate: float) -> bool:
    return math.isfinite(rate) and rate <= MAX_RATE


class _LawModel(BaseModel):
    """Common configuration: immutable, unknown keys rejected."""

    model_config = ConfigDict(frozen=True, extra="forbid", defer_build=True)


class ConstantLaw(_LawModel):
    """Constant position (a fixed rope length, a fixed support)."""

    type: Literal["constant"] = Field("constant", description="Law type discriminator.")
    value: FiniteFloat = Field(description="Position [m] (or [rad] for a rotation).")


class LinearLaw(_LawModel):
    """Motion at constant speed: position = initial + speed * (t - start_time) for all t."""

    type: Literal["linear"] = Field("linear", description="Law type discriminator.")
    initial: FiniteFloat = Field(0.0, description="Position at start_time [m].")
    speed: FiniteFloat = Field(description="Constant speed [m/s].")
    start_time: FiniteFloat = Field(0.0, description="Time where position = initial [s].")


class PolynomialLaw(_LawModel):
    """Polynomial position sum_k c_k (t - start_time)^k for all t."""

    type: Literal["polynomial"] = Field("polynomial", description="Law type discriminator.")
    coefficients: tuple[FiniteFloat, ...] = Field(
        min_length=1,
        description="Coefficients c0, c1, c2, ... in [m], [m/s], [m/s^2], ... (at least one).",
    )
    start_time: FiniteFloat = Field(0.0, description="Time origin of the powers [s].")


def representable_frequency(value: float) -> float:
    """A frequency [Hz] whose law's jerk ``(2 pi f)^3`` is a float."""
    if not _cube_finite(2.0 * math.pi * value):
        raise ValueError("too high: the law's jerk (2 pi frequency)^3 would overflow; "
                         f"expected at most {MAX_RATE / (2 * math.pi):.3g} Hz")
    return value


class HarmonicLaw(_LawModel):
    """Sinusoid offset + amplitude * r(t) * sin(2 pi frequency (t - start_time) + phase).

    With ramp_time > 0 the amplitude factor r(t) rises smoothly (C3 septic smoothstep) from 0
    at start_time to 1 at start_time + ramp_time, and the position is offset before start_time;
    with ramp_time = 0, r = 1 for all t. Used for building sway.
    """

    type: Literal["harmonic"] = Field("harmonic", description="Law type discriminator.")
    amplitude: FiniteFloat = Field(description="Amplitude [m].")
    frequency: FiniteFloat = Field(gt=0.0, description="Frequency [Hz], > 0 (not rad/s).")
    phase: FiniteFloat = Field(0.0, description="Phase at start_time [rad].")
    offset: FiniteFloat = Field(0.0, description="Mean position [m].")
    start_time: FiniteFloat = Field(0.0, description="Time origin of phase and ramp [s].")
    ramp_time: FiniteFloat = Field(
        0.0, ge=0.0, description="Duration of the smooth amplitude ramp [s]; 0 for no ramp."
    )

    # The law hands on its jerk, (2 pi f)^3 and (1 / ramp_time)^3: both must be floats.
    @field_validator("frequency")
    @classmethod
    def _representable_frequency(cls, value: float) -> float:
        return representable_frequency(value)

    @field_validator("ramp_time")
    @classmethod
    def _representable_ramp(cls, value: float) -> float:
        if value > 0.0 and not _cube_finite(1.0 / value):
            raise ValueError("too short: the ramp's jerk scale (1 / ramp_time)^3 would "
                             f"overflow; expected 0 (no ramp) or at least {1 / MAX_RATE:.3g} s")
        return value


class JerkLimitedLaw(_LawModel):
    """Elevator travel: rest-to-rest 7-phase S-curve with limited speed, acceleration, jerk.

    Position is initial before start_time and initial + distance after arrival; the limits
    are never exceeded and the distance is exact also for short trips.
    """

    type: Literal["jerk_limited"] = Field("jerk_limited", description="Law type discriminator.")
    distance: FiniteFloat = Field(
        description="Signed travel distance [m], nonzero; negative travels downwards."
    )
    max_speed: FiniteFloat = Field(gt=0.0, description="Speed limit [m/s], > 0.")
    max_acceleration: FiniteFloat = Field(gt=0.0, description="Acceleration limit [m/s^2], > 0.")
    max_jerk: FiniteFloat = Field(gt=0.0, description="Jerk limit [m/s^3], > 0.")
    start_time: FiniteFloat = Field(0.0, description="Departure time [s].")
    initial: FiniteFloat = Field(0.0, description="Position before departure [m].")

    @field_validator("distance")
    @classmethod
    def _nonzero_distance(cls, value: float) -> float:
        if value == 0.0:
            raise ValueError("distance must be nonzero [m]")
        return value


class RaisedCosineLaw(_LawModel):
    """offset + amplitude * (1 - cos(2 pi frequency (t - start_time))): from rest at start_time
    with the acceleration amplitude (2 pi frequency)^2 at once (a sway or a start that is not
    ramped); a harmonic with phase -pi/2 about offset + amplitude."""

    type: Literal["raised_cosine"] = Field("raised_cosine", description="Law type discriminator.")
    amplitude: FiniteFloat = Field(description="Amplitude A of A (1 - cos) [m].")
    frequency: FiniteFloat = Field(gt=0.0, description="Frequency [Hz], > 0 (not rad/s).")
    offset: FiniteFloat = Field(0.0, description="Position at start_time [m].")
    start_time: FiniteFloat = Field(0.0, description="Time origin [s].")

    @field_validator("frequency")
    @classmethod
    def _representable_frequency(cls, value: float) -> float:
        return representable_frequency(value)


class TabulatedLaw(_LawModel):
    """Position samples (time, value) read from a CSV file, interpolated by a quintic spline.

    The law is defined between the first and last tabulated time (after time_offset).
    """

    type: Literal["tabulated"] = Field("tabulated", description="Law type discriminator.")
    file: Path = Field(description="CSV file path, relative to the case file's directory.")
    time_column: Count = Field(0, ge=0, description="Zero-based column of the time [s].")
    value_column: Count = Field(1, ge=0, description="Zero-based column of the position [m].")
    skip_header: Count | None = Field(
        None,
        ge=0,
        description="Leading lines to skip [-]; default: skip lines that are not numeric.",
    )
    scale: FiniteFloat = Field(1.0, description="Factor applied to the values [-].")
    time_offset: FiniteFloat = Field(0.0, description="Added to the tabulated times [s].")

    @model_validator(mode="after")
    def _distinct_columns(self) -> TabulatedLaw:
        if self.time_column == self.value_column:
            raise ValueError("time_column and value_column must differ")
        return self


LawSpec = Annotated[
    Union[ConstantLaw, LinearLaw, PolynomialLaw, HarmonicLaw, RaisedCosineLaw, JerkLimitedLaw,
          TabulatedLaw],
    Field(discriminator="type"),
]
"""Any motion law of a case file, selected by its ``type`` key."""
