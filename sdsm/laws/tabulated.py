"""Tabulated law: (time, position) samples from a CSV file, smoothly interpolated.

The interpolant is an interpolating B-spline of degree ``min(5, n - 1)`` (quintic when there
are at least 6 samples) so that position, velocity, acceleration and jerk are continuous.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sdsm.errors import CaseError
from sdsm.laws.base import N_ROWS, Law, as_times, is_instant
from sdsm.laws.files import MAX_TABLE_BYTES, read_regular

MAX_DEGREE = 5
"""Spline degree used when the table has enough samples (quintic: C4 interpolant)."""


def sample_problem(times: np.ndarray, values: np.ndarray) -> tuple[int, str] | None:
    """First problem of a sample table, or ``None`` when it is valid.

    Parameters
    ----------
    times, values : numpy.ndarray
        One-dimensional arrays of equal length.

    Returns
    -------
    tuple of (int, str) or None
        ``(index, text)``: the offending sample index (-1 for the whole table) and what was
        expected.
    """
    if times.ndim != 1 or times.shape != values.shape:
        shapes = f"{times.shape} and {values.shape}"
        return -1, f"time and value arrays must be 1-D of equal length, got {shapes}"
    if times.size < 2:
        return -1, f"has {times.size} data rows, expected at least 2 (time, value) rows"
    for name, array in (("time", times), ("value", values)):
        bad = np.flatnonzero(~np.isfinite(array))
        if bad.size:
            i = int(bad[0])
            return i, f"{name} {float(array[i])!r} is not finite, expected a finite number"
    steps = np.flatnonzero(np.diff(times) <= 0.0)
    if steps.size:
        i = int(steps[0]) + 1
        now, previous = float(times[i]), float(times[i - 1])
        return i, (
            f"time {now!r} is not greater than the previous time {previous!r}; "
            "times must be strictly increasing"
        )
    return None


def _split(line: str) -> list[str]:
    """Fields of one table line: comma, semicolon or whitespace separated."""
    for delimiter in (",", ";"):
        if delimiter in line:
            return [item.strip() for item in line.split(delimiter)]
    return line.split()


def _parse_row(fields: list[str], columns: tuple[int, int]) -> tuple[float, float] | str:
    """The two numbers of a row, or a description of why they cannot be read."""
    if len(fields) <= max(columns):
        return f"has {len(fields)} columns, expected at least {max(columns) + 1}"
    numbers = []
    for column in columns:
        try:
            numbers.append(float(fields[column]))
        except ValueError:
            return f"column {column} ({fields[column]!r}) is not a number"
    return numbers[0], numbers[1]


def read_table(
    path: Path, time_column: int = 0, value_column: int = 1, skip_header: int | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read (time, value) rows from a delimited text file.

    Blank lines and lines starting with ``#`` are ignored. Only a regular file of at most
    :data:`~sdsm.laws.files.MAX_TABLE_BYTES` is read (not a device, FIFO or directory).

    Parameters
    ----------
    path : pathlib.Path
        The file.
    time_column, value_column : int
        Zero-based column indices.
    skip_header : int or None
        Number of leading lines to skip; ``None`` skips the leading lines whose columns do
        not parse as numbers.

    Returns
    -------
    tuple of numpy.ndarray
        Times, values and the 1-based line number of each row.

    Raises
    ------
    CaseError
        The file cannot be read or a data line cannot be parsed (names file and line).
    """
    where = f"tabulated law file '{path}'"
    try:
        lines = read_regular(path, MAX_TABLE_BYTES, where).decode("utf-8").splitlines()
    except (CaseError, UnicodeDecodeError) as exc:
        reason = getattr(exc, "reason", None) or str(exc)
        raise CaseError(
            f"{where}: cannot be read ({reason}); expected a CSV file of time, value rows"
        ) from None
    columns = (time_column, value_column)
    rows, numbers, in_header = [], [], skip_header is None
    for number, line in enumerate(lines[skip_header or 0:], start=(skip_header or 0) + 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        parsed = _parse_row(_split(line), columns)
        if isinstance(parsed, str) and in_header:
            continue
        if isinstance(parsed, str):
            raise CaseError(f"{where}: line {number} {parsed}; expected numeric time, value rows")
        in_header = False
        rows.append(parsed)
        numbers.append(number)
    table = np.array(rows, dtype=float).reshape(-1, 2)
    return table[:, 0].copy(), table[:, 1].copy(), np.array(numbers, dtype=int)


def _read_only(array: np.ndarray) -> np.ndarray:
    """A read-only float copy of ``array``."""
    out = np.array(array, dtype=float)
    out.flags.writeable = False
    return out


@dataclass(frozen=True, eq=False)
class Tabulated(Law):
    """Interpolating B-spline through (time, position) samples.

    Parameters
    ----------
    times : numpy.ndarray
        Sample times [s], finite and strictly increasing, at least 2.
    values : numpy.ndarray
        Sample positions [m], finite.

    Notes
    -----
    Outside :attr:`domain` the end value is held with zero rates; callers must keep the run
    span inside the domain. The spline degree is ``min(5, n - 1)``.
    """

    times: np.ndarray
    values: np.ndarray
    _spline: object = field(init=False, repr=False)  # scipy.interpolate.BSpline

    def __post_init__(self) -> None:
        times, values = _read_only(self.times), _read_only(self.values)
        problem = sample_problem(times, values)
        if problem is not None:
            raise ValueError(f"tabulated samples: sample {problem[0]}: {problem[1]}")
        degree = min(MAX_DEGREE, times.size - 1)
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "values", values)
        from scipy.interpolate import make_interp_spline  # lazily: not needed to load a case

        object.__setattr__(self, "_spline", make_interp_spline(times, values, k=degree))

    @property
    def degree(self) -> int:
        """Degree of the interpolating spline."""
        return int(self._spline.k)

    @property
    def domain(self) -> tuple[float, float]:
        """First and last sample time [s]."""
        return (float(self.times[0]), float(self.times[-1]))

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """The domain ends [s] (the rates drop to zero outside); interior knots are not listed."""
        return self.domain

    def rows(self, t):
        """Spline rows, end values held outside the domain; see :meth:`Law.rows`."""
        times = as_times(t)
        lo, hi = self.domain
        clipped = np.clip(times, lo, hi)
        inside = (times >= lo) & (times <= hi)
        rows = [self._spline(clipped)]
        for order in range(1, N_ROWS):
            rate = self._spline(clipped, nu=order) if order <= self.degree else 0.0
            rows.append(np.where(inside, rate, 0.0))
        if is_instant(t):
            return tuple(float(r) for r in rows)
        return tuple(rows)


def load_tabulated(
    path: Path,
    *,
    time_column: int = 0,
    value_column: int = 1,
    skip_header: int | None = None,
    scale: float = 1.0,
    time_offset: float = 0.0,
) -> Tabulated:
    """Read and validate a CSV table and build its :class:`Tabulated` law.

    Parameters
    ----------
    path : pathlib.Path
        The CSV file (already resolved against the case directory).
    time_column, value_column, skip_header
        See :func:`read_table`.
    scale : float
        Factor applied to the values [-].
    time_offset : float
        Added to the tabulated times [s].

    Raises
    ------
    CaseError
        Unreadable file or invalid table; the message names the file and the line.
    """
    times, values, lines = read_table(path, time_column, value_column, skip_header)
    times, values = times + time_offset, values * scale
    problem = sample_problem(times, values)
    if problem is not None:
        index, text = problem
        line = f" line {lines[index]}:" if index >= 0 else ""
        raise CaseError(f"tabulated law file '{path}':{line} {text}")
    try:
        return Tabulated(times, values)
    except np.linalg.LinAlgError:  # finite samples whose spline system is singular
        raise CaseError(f"tabulated law file '{path}': the samples cannot be interpolated (times "
                        f"from {times[0]:g} to {times[-1]:g} s with steps down to "
                        f"{float(np.diff(times).min()):g} s: a singular spline system); "
                        "expected times of comparable spacing") from None
