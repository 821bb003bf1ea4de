"""Engineering results of a run, computed from its output arrays block by block while they
are written.

:class:`Evaluation` takes the arrays of every block of output times (the dataset paths of
the result file and their values, as :mod:`sdsm.output.hdf5` computes them) and returns
(:meth:`Evaluation.results`) the engineering results as a tree of named arrays with units
(:mod:`sdsm.post.tree`), which the output layer writes (layout in README "Output file layout
(HDF5)"):

* for every rope (string, rod, beam with a tension): ``tension_min`` / ``tension_max`` over
  its grid at each time, the minimum tension anywhere and when, a ``compression`` flag (an
  axial model reports compression, it does not stop), the safety factor over time when
  ``results.safety`` or its rope set gives its minimum breaking load (a rope set of ``n``
  ropes: the per-rope tension ``tension_max_per_rope = tension_max / n`` and the factor of one
  rope, ``MBL_rope / (P_max / n)``, which equals the set's), and rainflow tables (ASTM E1049) of the
  tension at both ends and at ``results.fatigue.positions``;
* ``/traction/<sheave>``: the traction check of every ``results.traction`` entry, from the
  tensions of the rope ends that reach the sheave's left and right points through joins, and
  the car-stalled condition when asked for (:mod:`sdsm.post.traction_results`);
* ``/ride/<car>``: the ISO 18738-1 measures of ``results.ride``.

Only the reductions are kept between blocks (per time the min and max of each tension field
and its histories at the fatigue positions, and the few ``(nt,)`` series the checks need), so
memory does not grow with the grid however long the run.

:func:`scalars` and :func:`summary_lines` read them back from a written file as the values
``sdsm run`` prints and study metrics use (:data:`SCALARS`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from sdsm.errors import CaseError
from sdsm.post.tree import Array, Group, nan_if_none


@dataclass(frozen=True)
class EngineeringResults:
    """The engineering results of a run: groups below the file root, in writing order (a
    group that exists already, ``components/<rope>``, gets the arrays and attributes added)."""

    groups: tuple[Group, ...] = ()


# --------------------------------------------------------------------------- ropes
def _ropes(case) -> list:
    from sdsm.case.schema import DISTRIBUTED

    return [c for c in case.components if isinstance(c, DISTRIBUTED)
            and not (c.type == "beam" and c.tension is None)]


def _fatigue_tables(case) -> list[tuple[str, float]]:
    """``(name, xi)`` of the rainflow tables of every rope: both ends, then
    ``results.fatigue.positions`` (a position given twice: one table, the first)."""
    tables = [("top", 0.0), ("end", 1.0)] + [
        (f"{p:g}", p) for p in case.results.fatigue.positions if p not in (0.0, 1.0)]
    named: dict[str, float] = {}
    for name, pos in tables:
        named.setdefault(name, pos)
    return list(named.items())


class TensionPass:
    """One pass over a tension field given in blocks of output times: per time the min and max
    over the grid and the grid index of the min, and the history at each of ``positions`` (as
    the channels ``<rope>.tension@<xi>`` read it)."""

    def __init__(self, grid: np.ndarray, positions, nt: int):
        from sdsm.post.channels import grid_weights

        self.grid = np.asarray(grid, dtype=float)
        self.lo, self.hi = np.empty(nt), np.empty(nt)
        self.where = np.empty(nt, dtype=int)
        self.weights = [grid_weights(self.grid, p) for p in positions]
        self.histories = [np.empty(nt) for _ in positions]

    def update(self, start: int, v: np.ndarray) -> None:
        """Rows ``start:start + len(v)`` of the field."""
        from sdsm.post.channels import at_weights

        b = start + v.shape[0]
        j = np.argmin(v, axis=1)
        self.where[start:b] = j
        self.lo[start:b] = v[np.arange(v.shape[0]), j]
        self.hi[start:b] = v.max(axis=1)
        for history, (k, w) in zip(self.histories, self.weights):
            history[start:b] = at_weights(v[:, k:k + 2], w)


def _rope_group(case, comp, tp: TensionPass, time) -> Group:
    """``components/<rope>``: tension extremes, safety factor and fatigue tables."""
    from sdsm.case.results import rope_limit
    from sdsm.post.rainflow import rainflow
    from sdsm.post.safety import safety_factor

    lo, hi, xi = tp.lo, tp.hi, tp.grid
    k, m = int(np.argmin(lo)), int(np.argmax(hi))
    compressed = np.flatnonzero(lo < 0.0)
    arrays = [Array("tension_min", lo, "N", "smallest tension along the rope at each time (min "
                    "over the grid; negative: compression)"),
              Array("tension_max", hi, "N", "largest tension along the rope at each time")]
    attrs = dict(min_tension=float(lo[k]), min_tension_time=float(time[k]),
                 min_tension_xi=float(xi[tp.where[k]]), max_tension=float(hi[m]),
                 max_tension_time=float(time[m]), compression=bool(compressed.size),
                 first_compression_time=float(time[compressed[0]]) if compressed.size
                 else float("nan"))
    rs = comp.rope_set
    n = 1 if rs is None else rs.count
    if rs is not None:
        per = hi / n
        arrays.append(Array("tension_max_per_rope", per, "N", f"largest tension along the rope "
                            f"at each time in one of the {n} ropes of the set (tension_max / "
                            f"{n})"))
        attrs.update(rope_count=n, rope_diameter=float(rs.diameter),
                     min_tension_per_rope=float(lo[k]) / n,
                     max_tension_per_rope=float(hi[m]) / n)
    limit = rope_limit(case, comp)
    if limit is not None:
        # one rope of a set: its breaking load over its share of the tension (the set's factor)
        sf = safety_factor(hi / n, limit.per_rope)
        j = int(np.argmin(sf))
        arrays.append(Array("safety_factor", sf, "1", "minimum breaking load over the largest "
                            "tension along the rope at each time (inf: no tension); of a rope "
                            "set, per rope: the breaking load of one rope over its share "
                            "tension_max / rope_count, equal to the set's factor"))
        required = limit.required_factor
        ok = required is None or bool(sf[j] >= required)
        attrs.update(minimum_breaking_load=limit.minimum_breaking_load,
                     min_safety_factor=float(sf[j]), min_safety_factor_time=float(time[j]),
                     required_factor=nan_if_none(required), safety_ok=ok)
        if rs is not None:
            attrs["minimum_breaking_load_per_rope"] = limit.per_rope
    tables = []
    for (name, pos), history in zip(_fatigue_tables(case), tp.histories):
        table = rainflow(history)
        cols = [Array("cycle", np.arange(table.shape[0]), "1",
                      "cycle index (dimension scale of the table)", series=False, scale="cycle")]
        for col, (key, units, text) in enumerate((
                ("range", "N", "tension range of the cycle"),
                ("mean", "N", "mean tension of the cycle"),
                ("count", "1", "1 for a full cycle, 0.5 for a half cycle"))):
            cols.append(Array(key, table[:, col], units, text, series=False, dims=("cycle",)))
        tables.append(Group(name, arrays=tuple(cols), attrs=(("xi", float(pos)),)))
    fatigue = Group("fatigue", attrs=(("description", "rainflow cycle counts (ASTM E1049) of "
                                       "the tension history at the rope ends and "
                                       "results.fatigue.positions"),), groups=tuple(tables))
    return Group(f"components/{comp.id}", arrays=tuple(arrays), attrs=tuple(attrs.items()),
                 groups=(fatigue,))


# --------------------------------------------------------------------------- ride
def _uniform(time) -> int:
    """Number of leading samples on a uniform step (the last output time may be shorter)."""
    dt = np.diff(time)
    n = time.size
    while n > 3 and not np.isclose(dt[n - 2], dt[0], rtol=1e-6, atol=0.0):
        n -= 1
    return n


def lowpass(time, signal, cutoff):
    """2nd-order Butterworth low-pass (causal, from rest) at ``cutoff`` [Hz]; the signal
    itself when ``cutoff`` is None or not below the Nyquist frequency."""
    import scipy.signal

    fs = 1.0 / (time[1] - time[0])
    if cutoff is None or cutoff >= 0.5 * fs:
        return np.asarray(signal, dtype=float)
    sos = scipy.signal.butter(2, cutoff, fs=fs, output="sos")
    return scipy.signal.sosfilt(sos, signal)


@dataclass(frozen=True)
class RideSignals:
    """The signals the ISO 18738-1 measures of ``results.ride`` are taken from, and the
    measures (:func:`ride_signals`; what ``/ride/<car>`` stores and ``sdsm plot`` draws).

    ``time`` is the uniformly spaced leading part of the output times [s]; ``speed`` the car
    speed [m/s] defining the trip phases; ``motion`` the low-passed vertical acceleration
    [m/s^2] of the acceleration, deceleration and jerk measures; ``vibration`` the weighted
    acceleration [m/s^2] per direction (Wk axial, Wd lateral) of the peak-to-peak measures;
    ``base`` the measures of ``motion`` alone and ``measures`` those with each direction's
    vibration (both without a constant-speed phase: ``vibration`` and ``measures`` empty)."""

    time: np.ndarray
    speed: np.ndarray
    motion: np.ndarray
    vibration: dict
    base: object
    measures: dict
    options: dict


def ride_signals(series: Mapping[str, np.ndarray], spec, time) -> RideSignals:
    """The ride signals and measures of the car ``spec.car`` (a :class:`RideSpec`) from its
    ``(nt,)`` series ``{"bodies/<car>/<direction>/<key>": values}`` and the length rate
    ``components/<spec.speed_from>/length_rate`` when the spec names one.

    The speed is the car's nominal axial velocity, else the length rate of
    ``spec.speed_from``; the vertical acceleration is the nominal plus the vibration axial
    acceleration, else (no axial coordinate) the derivative of the speed. The vertical one is
    low-passed (:func:`lowpass`, ``spec.lowpass``) for the motion measures; the vibration
    measures take each direction's acceleration (axial: the vertical one, unfiltered)
    frequency-weighted (:func:`sdsm.post.ride.weighted_vibration`)."""
    from sdsm.post.ride import ride_quality, weighted_vibration

    prefix = f"bodies/{spec.car}/"
    directions = {p[len(prefix):].split("/")[0] for p in series if p.startswith(prefix)}
    if not directions:
        raise CaseError(f"car '{spec.car}' has no coordinates in the model "
                        "(nothing attaches to it), so it has no motion to rate",
                        key=("results", "ride"))
    n = _uniform(time)
    if n < 3:
        raise CaseError(f"the run has {time.size} output times; the ride measures "
                        "need at least 3 (lengthen the run or shorten solver.output_step)",
                        key=("results", "ride"))
    t = time[:n]

    def body(path):
        return series[prefix + path][:n]

    axial = "axial" in directions
    if axial and spec.speed_from is None:
        speed = body("axial/nominal_velocity")
        vertical = body("axial/nominal_acceleration") + body("axial/acceleration")
    elif spec.speed_from is not None:
        speed = series[f"components/{spec.speed_from}/length_rate"][:n]
        vertical = (body("axial/nominal_acceleration") + body("axial/acceleration")
                    if axial else np.gradient(speed, t))
    else:
        raise CaseError(f"car '{spec.car}' has no axial coordinate, so its speed is "
                        "unknown: give results.ride.speed_from (the hoist rope whose length "
                        "rate is the car speed)", key=("results", "ride"))
    motion = lowpass(t, vertical, spec.lowpass)
    options = dict(rated_speed=spec.rated_speed, speed_band=spec.speed_band,
                   acceleration_tolerance=spec.acceleration_tolerance,
                   min_duration=spec.min_duration, a95_fraction=spec.a95_fraction,
                   require_constant_speed=False)
    base = ride_quality(t, motion, speed, **options)
    vibration, measures = {}, {}
    for direction in ("axial", "lateral"):
        if direction not in directions or base.constant_speed is None:
            continue
        acc = vertical if direction == "axial" else body("lateral/acceleration")
        vibration[direction] = weighted_vibration(t, acc, direction)
        measures[direction] = ride_quality(t, motion, speed, vibration=vibration[direction],
                                           **options)
    return RideSignals(t, speed, motion, vibration, base, measures, options)


def _ride(series: Mapping[str, np.ndarray], spec, time) -> Group:
    """``ride/<car>`` from the car's ``(nt,)`` series (``bodies/<car>/<direction>/<key>``) and
    the length rate of ``spec.speed_from`` (:func:`ride_signals`)."""
    signals = ride_signals(series, spec, time)
    base = signals.base
    arrays = []
    for key, units, text in (("max_acceleration", "m/s^2", "largest acceleration along the "
                              "travel before the constant-speed phase"),
                             ("max_deceleration", "m/s^2", "largest deceleration after it"),
                             ("a95_acceleration", "m/s^2", "A95 of the acceleration region"),
                             ("a95_deceleration", "m/s^2", "A95 of the deceleration region"),
                             ("max_jerk", "m/s^3", "largest |jerk|")):
        arrays.append(Array(key, np.asarray(getattr(base, key)), units,
                            text + " (low-passed vertical acceleration)", series=False))
    attrs = [("lowpass", nan_if_none(spec.lowpass)),
             ("constant_speed", base.constant_speed is not None)]
    if base.constant_speed is not None:
        attrs += [("constant_speed_start", base.constant_speed[0]),
                  ("constant_speed_end", base.constant_speed[1])]
    for direction, rq in signals.measures.items():
        label = "Wk-weighted vertical" if direction == "axial" else "Wd-weighted lateral"
        arrays.append(Array(f"max_peak_to_peak_{direction}", np.asarray(rq.max_peak_to_peak),
                            "m/s^2", f"largest peak-to-peak {label} vibration in the "
                            "constant-speed phase", series=False))
        arrays.append(Array(f"a95_peak_to_peak_{direction}", np.asarray(rq.a95_peak_to_peak),
                            "m/s^2", f"A95 peak-to-peak {label} vibration in the "
                            "constant-speed phase", series=False))
    return Group(f"ride/{spec.car}", arrays=tuple(arrays), attrs=tuple(attrs))


# --------------------------------------------------------------------------- the evaluation
class Evaluation:
    """The engineering results of a run of ``case`` at the output ``time``, accumulated from
    the run's arrays block by block (:meth:`update`) and returned by :meth:`results`.

    The arrays of a block are ``{dataset path: values for the block's rows}`` as the result
    file has them (``components/<id>/tension`` (rows, ng) on the grid ``grids[id]``,
    ``components/<id>/length``, ``bodies/<car>/axial/acceleration``, ...). A rope has results
    when its tension field is among the arrays (``output.fields`` may leave it out)."""

    def __init__(self, case, time, grids: Mapping[str, np.ndarray]):
        self.case = case
        self.time = np.asarray(time, dtype=float)
        self.grids = dict(grids)
        self.passes: dict[str, TensionPass] = {}
        self.series: dict[str, np.ndarray] = {}
        self._ends: dict[str, np.ndarray] = {}  # tension end columns of other traction ropes
        self.terminations: dict = {}  # beam id -> TerminationPass (wire bending stress)
        self._started = False

    def _series_wanted(self, path: str) -> bool:
        """The ``(nt,)`` series the checks read: the car's motions for the ride, the length
        rate of ``results.ride.speed_from``, and the lengths and length rates of the ropes
        for the traction checks (speeds and the car-stalled condition)."""
        results = self.case.results
        parts = path.split("/")
        ride = results.ride
        if ride is not None and parts[0] == "bodies" and parts[1] == ride.car:
            return True
        if parts[0] != "components":
            return False
        if ride is not None and parts[1] == ride.speed_from and parts[-1] == "length_rate":
            return True
        return bool(results.traction) and parts[-1] in ("length", "length_rate")

    def _start(self, arrays) -> None:
        from sdsm.case.results import sheave_ropes

        nt = self.time.size
        positions = [p for _, p in _fatigue_tables(self.case)]
        for comp in _ropes(self.case):
            if f"components/{comp.id}/tension" in arrays:
                self.passes[comp.id] = TensionPass(self.grids[comp.id], positions, nt)
        for spec in self.case.results.traction:
            for side_ends in sheave_ropes(self.case, spec.sheave).values():
                for rope, _ in side_ends:
                    if rope not in self.passes and f"components/{rope}/tension" in arrays:
                        self._ends[rope] = np.empty((nt, 2))
        from sdsm.post.termination import TerminationPass, termination_beams

        for comp in termination_beams(self.case):
            if f"components/{comp.id}/bending_moment" in arrays:
                self.terminations[comp.id] = TerminationPass(self.grids[comp.id], nt)
        for path, values in arrays.items():
            if np.ndim(values) == 1 and self._series_wanted(path):
                self.series[path] = np.empty(nt)
        self._started = True

    def update(self, start: int, arrays: Mapping[str, np.ndarray]) -> None:
        """The arrays of rows ``start:start + rows`` of the run."""
        if not self._started:
            self._start(arrays)
        for rope, tp in self.passes.items():
            tp.update(start, np.asarray(arrays[f"components/{rope}/tension"]))
        for rope, cols in self._ends.items():
            v = np.asarray(arrays[f"components/{rope}/tension"])
            cols[start:start + v.shape[0]] = v[:, [0, -1]]
        for path, out in self.series.items():
            v = np.asarray(arrays[path])
            out[start:start + v.shape[0]] = v
        for beam, tp in self.terminations.items():
            base = f"components/{beam}/"
            ends = None
            if base + "end_moment_start" in arrays:
                ends = (np.asarray(arrays[base + "end_moment_start"]),
                        np.asarray(arrays[base + "end_moment_end"]))
            tp.update(start, np.asarray(arrays[base + "bending_moment"]), ends)

    def results(self) -> EngineeringResults:
        """The groups to write (see the module docstring)."""
        from sdsm.post.traction_results import traction_group

        time = self.time
        groups = []
        ends: dict[str, dict] = {}
        by_id = {c.id: c for c in self.case.components}
        for rope, tp in self.passes.items():
            groups.append(_rope_group(self.case, by_id[rope], tp, time))
            if tp.grid[0] == 0.0 and tp.grid[-1] == 1.0:  # "top" and "end" are the columns
                ends[rope] = {"start": tp.histories[0], "end": tp.histories[1]}
        for rope, cols in self._ends.items():
            ends[rope] = {"start": cols[:, 0], "end": cols[:, 1]}
        lengths = {p.split("/")[1]: v for p, v in self.series.items()
                   if p.startswith("components/") and p.endswith("/length")}
        rates = {p.split("/")[1]: v for p, v in self.series.items()
                 if p.startswith("components/") and p.endswith("/length_rate")}
        for spec in self.case.results.traction:
            groups.append(traction_group(self.case, spec, time, ends, rates, lengths))
        if self.case.results.ride is not None:
            groups.append(_ride(self.series, self.case.results.ride, time))
        from sdsm.post.termination import termination_group

        for beam, tp in self.terminations.items():
            groups.append(termination_group(by_id[beam], tp))
        return EngineeringResults(tuple(groups))


# --------------------------------------------------------------------------- reading back
RIDE_MOTION = ("max_acceleration", "max_deceleration", "a95_acceleration", "a95_deceleration",
               "max_jerk")
RIDE_VIBRATION = ("max_peak_to_peak", "a95_peak_to_peak")
SCALARS = {
    "traction_margin": "smallest traction margin 1 - ratio / exp(f alpha) over the run [-]",
    "traction_lost": "1 when the traction margin falls below 0 at any instant, else 0",
    "stalled_margin": "EN 81-50 car stalled: 1 - exp(f alpha) / ratio [-] (>= 0: the ropes slip "
                      "as required)",
    "min_safety_factor": "smallest rope safety factor over the run [-]",
    "min_tension": "smallest tension anywhere in the rope over the run [N]",
    "max_tension": "largest tension anywhere in the rope over the run [N]",
    "compression": "1 when the rope is in compression anywhere at any time, else 0",
}
"""Engineering scalars; each also per sheave or rope as ``<name>.<id>`` (without: the worst
over all sheaves or ropes). Ride measures are ``ride.<measure>`` (m/s^2, m/s^3) and
``ride.<max|a95>_peak_to_peak.<axial|lateral>``."""


def scalars(f) -> dict[str, float]:
    """Every engineering scalar of the open result file ``f`` (see :data:`SCALARS`)."""
    out: dict[str, float] = {}

    def worst(name, value, pick):
        out[name] = value if name not in out else pick(out[name], value)

    for sheave, g in f.get("traction", {}).items():
        margin, lost = float(g.attrs["worst_margin"]), float(not g.attrs["holds"])
        out[f"traction_margin.{sheave}"], out[f"traction_lost.{sheave}"] = margin, lost
        worst("traction_margin", margin, min)
        worst("traction_lost", lost, max)
        if "stalled" in g:
            value = float(g["stalled/margin"][()])
            out[f"stalled_margin.{sheave}"] = value
            worst("stalled_margin", value, min)
    for rope, g in f.get("components", {}).items():
        if "min_tension" not in g.attrs:
            continue
        for key, attr, pick in (("min_tension", "min_tension", min),
                                ("max_tension", "max_tension", max),
                                ("compression", "compression", max),
                                ("min_safety_factor", "min_safety_factor", min)):
            if attr in g.attrs:
                value = float(g.attrs[attr])
                out[f"{key}.{rope}"] = value
                worst(key, value, pick)
    for car, g in f.get("ride", {}).items():
        for key in RIDE_MOTION:
            out[f"ride.{key}"] = float(g[key][()])
        for direction in ("axial", "lateral"):
            for key in RIDE_VIBRATION:
                if f"{key}_{direction}" in g:
                    out[f"ride.{key}.{direction}"] = float(g[f"{key}_{direction}"][()])
    return out


def summary_lines(f) -> list[str]:
    """A few lines on the engineering results of the open result file ``f`` (for ``sdsm run``):
    traction, compression, ride quality; only what the run has (the rope tensions and safety
    factors are in the run summary, :mod:`sdsm.post.summary`)."""
    lines = []
    for sheave, g in f.get("traction", {}).items():
        a = g.attrs
        state = "holds" if a["holds"] else "LOST (the rope would slip)"
        lines.append(f"traction at {sheave}: worst ratio {a['worst_ratio']:.4g} against "
                     f"exp(f alpha) = {a['limit']:.4g} (f = {a['friction_factor']:.4g}, alpha = "
                     f"{a['wrap_angle']:.4g} rad), margin {a['worst_margin']:.3g} at t = "
                     f"{a['worst_time']:g} s: traction {state}")
        if "stalled" in g:
            s = g["stalled"]
            state = ("the ropes slip, as EN 81-50 requires" if s.attrs["slips"] else
                     "traction still HOLDS (EN 81-50 requires the ropes to slip)")
            lines.append(f"car stalled at {sheave} (counterweight on its buffers, t = "
                         f"{s.attrs['time']:g} s): ratio {s['ratio'][()]:.4g} against exp(f "
                         f"alpha) = {s.attrs['limit']:.4g} (mu = "
                         f"{s.attrs['friction_coefficient']:g}): {state}")
    for rope, g in f.get("components", {}).items():
        # the tension extremes and safety factors are lines of the run summary
        # (sdsm.post.summary); the first time of compression is the file's alone
        a = g.attrs
        if a.get("compression", False):
            lines.append(f"rope {rope}: COMPRESSION from t = {a['first_compression_time']:g} s "
                         "(an axial model carries it; a real rope goes slack)")
    for car, g in f.get("ride", {}).items():
        text = (f"ride of {car}: max acceleration {g['max_acceleration'][()]:.3g} m/s^2, max "
                f"deceleration {g['max_deceleration'][()]:.3g} m/s^2, max jerk "
                f"{g['max_jerk'][()]:.3g} m/s^3")
        for direction in ("axial", "lateral"):
            if f"a95_peak_to_peak_{direction}" in g:
                text += (f", {direction} vibration A95 "
                         f"{g[f'a95_peak_to_peak_{direction}'][()]:.3g} / max "
                         f"{g[f'max_peak_to_peak_{direction}'][()]:.3g} m/s^2 peak-to-peak")
        if not g.attrs["constant_speed"]:
            text += " (no constant-speed phase: no vibration measures)"
        lines.append(text)
    return lines


def file_summary_lines(path) -> list[str]:
    """:func:`summary_lines` of the result file at ``path``."""
    import h5py

    with h5py.File(path, "r") as f:
        return summary_lines(f)
