"""Scalar metrics of a case, computed from its HDF5 result file.

Metrics are always computed from the written file (never from the in-memory result), so a
sweep, a job array and a Dask run give the same numbers from the same files, and a resumed
case's metrics come from the output it already has.
"""
from __future__ import annotations

import numpy as np

from sdsm.batch.study import SERIES_FIELDS, Metric, is_engineering
from sdsm.errors import SdsmError


class MetricError(SdsmError):
    """A metric cannot be computed from a result file (exit code 1)."""


def compute_metrics(f, metrics) -> dict[str, float]:
    """``{name: value}`` of every metric from the open h5py file ``f``."""
    return {m.name: metric_value(f, m) for m in metrics}


ENGINEERING_UNITS = {"traction_margin": "1", "traction_lost": "1", "stalled_margin": "1",
                     "min_safety_factor": "1", "min_tension": "N", "max_tension": "N",
                     "compression": "1"}
"""Units of the engineering scalars (:data:`sdsm.post.evaluate.SCALARS`)."""


def metric_units(f, m: Metric) -> str:
    """The units of metric ``m``: those of the dataset it reduces in the result file ``f`` (an
    open h5py file, None: not known), Hz for first_frequency, the engineering scalar's or the
    ride measure's; ``unknown`` when no result can tell."""
    name = m.quantity.split(".")[0]
    if m.quantity == "first_frequency":
        return "Hz"
    if name == "ride":
        return "m/s^3" if m.quantity == "ride.max_jerk" else "m/s^2"
    if is_engineering(m.quantity):
        return ENGINEERING_UNITS[name]
    parts = m.quantity.split(".")
    key = ("/".join(["bodies"] + parts[1:4]) if parts[0] == "bodies"
           else f"{parts[0]}/{parts[1]}/{parts[2]}")
    if f is None or key not in f:
        return "unknown"
    units = f[key].attrs.get("units", "unknown")
    return units.decode() if isinstance(units, bytes) else str(units)


def metric_value(f, m: Metric) -> float:
    """One metric from the open h5py file ``f`` (see :class:`sdsm.batch.study.Metric`)."""
    if is_engineering(m.quantity):
        return _engineering_value(f, m)
    if m.quantity == "first_frequency":
        if "modes/frequency" not in f:
            raise MetricError(f"metric {m.name}: the result has no /modes (rerun the case)")
        return float(f["modes/frequency"][0])
    parts = m.quantity.split(".")
    if parts[0] == "bodies":
        key = f"bodies/{parts[1]}/{parts[2]}/{parts[3]}"
    else:  # components/<id>/<field>, rotating_beams/<id>/<field> or plates/<id>/<field>
        key = f"{parts[0]}/{parts[1]}/{parts[2]}"
    if key not in f:
        raise MetricError(f"metric {m.name}: no dataset /{key} in the result")
    data = np.asarray(f[key][...], dtype=float)
    time = np.asarray(f["time"][...], dtype=float)
    if data.ndim == 2:
        if m.at is not None:
            xi = np.asarray(f[f"{parts[0]}/{parts[1]}/xi"][...], dtype=float)
            data = np.array([np.interp(m.at, xi, row) for row in data])
    elif parts[0] == "components" and parts[2] not in SERIES_FIELDS and m.at is not None:
        raise MetricError(f"metric {m.name}: /{key} has no grid axis")
    if m.reduce == "value_at":
        t = float(m.time)
        if not time[0] - 1e-12 <= t <= time[-1] + 1e-12:
            raise MetricError(f"metric {m.name}: time {t:g} s is outside the output times "
                              f"[{time[0]:g}, {time[-1]:g}] s")
        if data.ndim != 1:
            raise MetricError(f"metric {m.name}: value_at of /{key} needs a position at")
        return float(np.interp(t, time, data))
    if m.reduce == "max":
        return float(np.max(data))
    if m.reduce == "min":
        return float(np.min(data))
    if m.reduce == "max_abs":
        return float(np.max(np.abs(data)))
    if m.reduce == "rms":
        return float(np.sqrt(np.mean(data * data)))
    raise MetricError(f"metric {m.name}: unknown reduction {m.reduce!r}")


def _engineering_value(f, m: Metric) -> float:
    """An engineering scalar of the file (:func:`sdsm.post.evaluate.scalars`)."""
    from sdsm.post.evaluate import RIDE_MOTION, scalars

    values = scalars(f)
    if m.quantity in values:
        return values[m.quantity]
    if m.quantity.startswith("ride.") and "ride" in f:
        applies = [f"ride.{k}" for k in RIDE_MOTION] + sorted(
            k for k in values if k.startswith("ride.") and "peak_to_peak" in k)
        car = next(iter(f["ride"]))
        if not f["ride"][car].attrs["constant_speed"]:
            raise MetricError(f"metric {m.name}: {m.quantity} does not apply: the trip has no "
                              f"constant-speed phase; the measures that apply: "
                              f"{', '.join(applies)}")
        raise MetricError(f"metric {m.name}: {m.quantity} does not apply (the car has no such "
                          f"direction); the measures that apply: {', '.join(applies)}")
    known = ", ".join(sorted(values)) or "none (the case has no results: section)"
    raise MetricError(f"metric {m.name}: {m.quantity} is not in the result (available: {known})")
