"""What a case will cost before it runs: output size, memory and integrator steps.

:func:`estimate` computes, from the validated case alone (no build, no scipy), the number of
output times, the values written per output time, the state the integrator holds per output
time and the integrator steps known in advance; :func:`check_budget` refuses a case over
``output.max_bytes`` or ``solver.max_steps`` with a message naming the keys that drive the
estimate. ``sdsm validate``, ``sdsm run`` (:func:`sdsm.runner.run_case`, :func:`sdsm.api.run`),
``sdsm.check`` and the study planner all call it, so a case is refused the same way
everywhere. The numbers are upper estimates within a few values per output time:

- output times ``rows = floor((end_time - start_time) / output_step) + 2``;
- per output time, ``1`` (time) + for each distributed component with ``g`` grid points
  ``g`` (``x``) + ``g`` per grid field written + 3 (length, rate, material speed) + its
  coordinates (when ``coordinates`` are written); 6 values per direction of a body (3
  directions of a rigid body, 2 of a point mass, an axle and a rotation of a sheave); for a
  plate (membrane) on an ``nx x ny`` grid ``7`` (``2``) fields ``x nx ny`` + its
  ``(trials_x + 6)(trials_y + 6)`` coefficients ``q``;
- memory: the integrator keeps ``2 n`` values (coordinates and velocities) per output time
  until the result is written; ``n`` is the sum of the trial functions and boundary terms of
  the distributed components and the directions of the bodies;
- steps: a ``generalized_alpha`` run takes ``ceil(output_step / max_step)`` steps per output
  interval; an adaptive method with ``max_step`` at least ``(end_time - start_time) /
  max_step``.

Example::

    >>> from sdsm.case import case_from_text
    >>> doc = case_from_text('''
    ... name: c
    ... components: [{type: point_mass, id: car, mass: 1},
    ...              {type: spring, id: s, stiffness: 1, direction: lateral, ends: [car, ground]}]
    ... solver: {end_time: 10, output_step: 0.5}
    ... ''')
    >>> e = estimate(doc.case)
    >>> (e.rows, e.values, e.coordinates)
    (22, 13, 2)
    >>> e.output_bytes
    2288.0
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from sdsm.case.methods import FIXED_STEP
from sdsm.case.schema import (BeamComponent, Case, MembraneComponent, PlateComponent,
                              plate_grid, PointMass, RigidBody, RodComponent, Sheave,
                              StringComponent)
from sdsm.errors import CaseError

_FLOAT = 8  # bytes per value (float64)

_GRID_FIELDS = {
    "string": ("displacement", "velocity", "slope", "tension"),
    "rod": ("displacement", "velocity", "slope", "tension"),
    "beam": ("displacement", "velocity", "slope", "tension", "bending_moment", "shear_force"),
}
_BODY_DIRECTIONS = {"point_mass": 2, "rigid_body": 3, "sheave": 2}
_BODY_VALUES = 6  # displacement, velocity, acceleration and the three nominal motions

MAX_ALONG = 100_000
"""Most times of a frequency map (``sdsm modes --along T0:T1:N``): one eigen-analysis each."""


@dataclass(frozen=True)
class Estimate:
    """The cost of a run, from :func:`estimate` (floats where a count may be astronomical)."""

    rows: float
    """Output times."""
    values: int
    """Values written per output time."""
    grid_values: int
    """Of :attr:`values`, those on the grids of the distributed components."""
    coordinates: int
    """Generalized coordinates ``n`` (the integrator holds ``2 n`` values per output time)."""
    steps: float | None
    """Integrator steps known before the run (at least this many), or None."""

    @property
    def output_bytes(self) -> float:
        """Bytes of the result's time series, uncompressed."""
        return float(self.rows) * self.values * _FLOAT

    @property
    def memory_bytes(self) -> float:
        """Bytes the integrator holds for the output times."""
        return float(self.rows) * 2 * self.coordinates * _FLOAT


def estimate(case: Case, solver=None) -> Estimate:
    """The :class:`Estimate` of a run of ``case`` (with ``solver``, default the case's)."""
    s = solver if solver is not None else case.solver
    span = s.end_time - s.start_time
    ratio = span / s.output_step if math.isfinite(span) else math.inf
    rows = math.floor(ratio) + 2 if math.isfinite(ratio) else math.inf
    out = case.output
    wanted = None if out.fields is None else set(out.fields)
    values, grid_values, coordinates = 1, 0, 0
    for comp in case.components:
        if isinstance(comp, (StringComponent, RodComponent, BeamComponent)):
            n = _coordinates(comp)
            g = int(out.grid.get(comp.id, out.grid_points))
            fields = [f for f in _GRID_FIELDS[comp.type] if wanted is None or f in wanted]
            grid_values += g * (1 + len(fields))
            values += g * (1 + len(fields)) + 3
            if wanted is None or "coordinates" in wanted:
                values += n
            coordinates += n
        elif isinstance(comp, (PlateComponent, MembraneComponent)):
            nx, ny = plate_grid(out, comp)
            n = (comp.trials_x + 6) * (comp.trials_y + 6)
            fields = 2 if isinstance(comp, MembraneComponent) else 7
            grid_values += nx * ny * fields
            values += nx * ny * fields + n
            coordinates += n
        elif isinstance(comp, (PointMass, RigidBody, Sheave)):
            directions = _BODY_DIRECTIONS[comp.type]
            values += _BODY_VALUES * directions
            coordinates += directions
    steps = None
    if s.method in FIXED_STEP:
        per_output = math.ceil(s.output_step / s.max_step) if s.max_step else 1
        steps = (rows - 1) * per_output
    elif s.max_step is not None:
        steps = span / s.max_step
    return Estimate(rows, values, grid_values, max(coordinates, 1), steps)


def _coordinates(comp) -> int:
    """Trial functions and boundary terms of a distributed component (at most)."""
    if comp.discretization == "assumed_modes":
        return comp.trials + 2
    per_end = 2 if isinstance(comp, BeamComponent) else 1  # displacement (and slope)
    if comp.curvature_terms:
        per_end *= 2  # and the curvature (and the fourth derivative) terms
    return comp.trials + 2 * per_end


def check_budget(case: Case, solver=None) -> Estimate:
    """Refuse a run over ``output.max_bytes`` (written or held in memory) or
    ``solver.max_steps``; returns the :class:`Estimate`.

    Raises
    ------
    CaseError
        Keyed ``output.max_bytes`` or ``solver.max_steps`` (so that ``sdsm.case.locate``
        names the file and line), giving the estimate and the keys that drive it.
    """
    s = solver if solver is not None else case.solver
    e = estimate(case, s)
    limit = case.output.max_bytes
    rows = (f"solver.end_time {s.end_time:g} s"
            + (f" - solver.start_time {s.start_time:g} s" if s.start_time else "")
            + f" / solver.output_step {s.output_step:g} s = {_count(e.rows)} rows")
    if e.output_bytes > limit:
        grid = ""
        if 2 * e.grid_values > e.values:
            grid = ", mostly grid fields: output.grid_points, output.grid, output.fields"
        raise CaseError(
            f"the run would write {_about(e.output_bytes)} ({rows} x {e.values} "
            f"values{grid}), over the limit {_size(limit)}; raise output.max_bytes or coarsen "
            "solver.output_step", key=("output", "max_bytes"))
    if e.memory_bytes > limit:
        raise CaseError(
            f"the run would hold {_about(e.memory_bytes)} in memory ({rows} x "
            f"2 x {e.coordinates} coordinates: components' trials), over the limit "
            f"{_size(limit)}; raise output.max_bytes or coarsen solver.output_step",
            key=("output", "max_bytes"))
    if e.steps is not None and e.steps > s.max_steps:
        if s.method in FIXED_STEP:
            how = (f"{_count(e.rows - 1)} output intervals"
                   + (f" x ceil(solver.output_step / solver.max_step {s.max_step:g} s)"
                      if s.max_step else ""))
        else:
            how = f"the run's {s.end_time - s.start_time:g} s / solver.max_step {s.max_step:g} s"
        raise CaseError(
            f"the run needs at least {_count(e.steps)} {s.method} steps ({how}), more than "
            f"the limit {_count(s.max_steps)}; raise solver.max_steps or shorten the run",
            key=("solver", "max_steps"))
    return e


def check_along(case: Case, n: int, count: int) -> None:
    """Refuse a frequency map of ``n`` times and ``count`` modes over :data:`MAX_ALONG` times or
    over ``output.max_bytes`` (``sdsm modes --along``)."""
    limit = case.output.max_bytes
    # per time: omega and the frequencies in Hz, sorted and tracked, the tracks' damping ratios
    # and MACs, their energy shares (at most three holders per component: a rigid body's
    # lateral, axial and rotation), a label of about 32 bytes each, the position and lengths
    parts = len(case.components)
    size = float(n) * (_FLOAT * (2 * (count + 1) + count * (4 + 3 * parts) + 1 + parts)
                       + 32 * count)
    if n > MAX_ALONG:
        raise CaseError(f"--along: {n} times, more than {MAX_ALONG} (one eigen-analysis each); "
                        "take fewer times")
    if size > limit:
        raise CaseError(f"--along: {n} times x {count} modes would take {_about(size)}, "
                        f"over output.max_bytes {_size(limit)}; take fewer times")


def _count(x: float) -> str:
    if not math.isfinite(x):
        return "inf"
    return f"{x:.0f}" if x < 1e7 and x == int(x) else f"{x:.3g}"


def _size(n: float) -> str:
    """``2 GiB``, ``37.3 GiB``, ``512 KiB`` (binary units)."""
    for unit, scale in (("PiB", 2**50), ("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20),
                        ("KiB", 2**10)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n:.0f} bytes"


def _about(n: float) -> str:
    """An estimate: ``about 37.3 GiB``, or ``without bound``."""
    return f"about {_size(n)}" if math.isfinite(n) else "without bound"
