"""The ``results:`` section of a case: engineering checks computed when the result is written.

::

    results:
      traction:                         # one entry per traction sheave
        - {sheave: traction, wrap_angle: 3.1416, groove: {type: undercut, angle: 1.745,
           seat_angle: 0.524}, stalled: {counterweight: cw, masses: {car: 1100}}}
      safety:                           # per rope: minimum breaking load [N]
        hoist_car: {minimum_breaking_load: 1.6e5, required_factor: 12}
        hoist_cw: {required_factor: 12}   # a rope set with minimum_breaking_load_per_rope
      fatigue: {positions: [0.5]}       # rainflow tables at these xi besides the two ends
      ride: {car: car}                  # ISO 18738-1 measures of the car

Every rope (string, rod, beam with a tension) always gets its minimum and maximum tension over
time and rainflow tables at its two ends; the rest is written only when asked for here.
References (sheave, rope and car ids, ropes reaching both sides of each traction sheave through
joins, a stalled car whose tensions follow statically) are checked with the rest of the case
(:func:`results_errors`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from sdsm.case.kinds import is_body, is_distributed, kind, split_point
from sdsm.case.rope_graph import (axial_neighbours, leaves_downward, reached_rope_ends,
                                  ropes_by_id)
from sdsm.case.stalled import StalledError, stalled_tensions
from sdsm.laws.specs import NotBool

_Id = Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_\-]*$", max_length=64)]
_Positive = Annotated[float, Field(gt=0, allow_inf_nan=False), NotBool]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, defer_build=True)


class Groove(_Model):
    """A sheave groove of EN 81-50 (the friction factor follows from its shape and ``mu``)."""

    type: Literal["semicircular", "undercut", "v_hardened", "v_undercut"] = Field(
        description="Groove shape: semicircular (no undercut), undercut (semicircular with an "
        "undercut), v_hardened (V-groove, hardened), v_undercut (V-groove not hardened, with "
        "an undercut).")
    angle: Annotated[float, Field(ge=0, lt=math.pi, allow_inf_nan=False), NotBool] = Field(
        description="[rad] semicircular: the seat angle gamma; undercut and v_undercut: the "
        "undercut angle beta; v_hardened: the V angle gamma (> 0).")
    seat_angle: Annotated[float, Field(ge=0, lt=math.pi, allow_inf_nan=False), NotBool] = Field(
        0.0, description="Seat angle gamma [rad] of an undercut groove (0 otherwise).")


class StalledSpec(_Model):
    """EN 81-50 car stalled: the counterweight rests on its buffers and the machine turns in
    the lifting direction; traction must not hold (``T1 / T2 >= exp(f alpha)``, ``f`` from the
    groove with ``mu = 0.2``). Static, at the output time where the counterweight is lowest
    (see `sdsm.case.stalled`)."""

    counterweight: _Id = Field(description="Id of the counterweight (point mass or rigid body) "
                               "that rests on its buffers; its side carries only its ropes.")
    masses: dict[_Id, _Positive] = Field(
        {}, description="Masses [kg] of point masses or rigid bodies replacing the case's for "
        "this check (EN 81-50 takes the empty car: give the car's mass without load).")
    friction_coefficient: _Positive = Field(
        0.2, description="Rope-groove friction coefficient mu [-] of the stalled condition "
        "(EN 81-50: 0.2).")


class TractionSpec(_Model):
    """Traction check at one traction sheave over the whole run: the ratio of the larger to the
    smaller rope tension on its two sides against ``exp(f alpha)`` (EN 81-50)."""

    sheave: _Id = Field(description="Id of the traction sheave (a `sheave` component with "
                        "ropes joined to its left and right points).")
    wrap_angle: Annotated[float, Field(gt=0, le=4 * math.pi, allow_inf_nan=False), NotBool] = Field(
        description="Wrap angle alpha of the ropes on the sheave [rad] (pi for a single wrap "
        "with vertical ropes).")
    friction_factor: _Positive | None = Field(
        None, description="Friction factor f [-] of the rope in the groove, given directly; "
        "give it or `groove`, not both.")
    groove: Groove | None = Field(
        None, description="Groove shape, from which f follows with the friction coefficient.")
    friction_coefficient: _Positive | None = Field(
        None, description="Rope-groove friction coefficient mu [-] (with `groove`); default "
        "EN 81-50 for `condition`: 0.1 for car loading, 0.1 / (1 + v/10) for emergency "
        "braking with v the largest rope speed [m/s] over the run.")
    condition: Literal["loading", "emergency_braking"] = Field(
        "loading", description="EN 81-50 design condition giving the default friction "
        "coefficient (with `groove`).")
    stalled: StalledSpec | None = Field(
        None, description="Also check the EN 81-50 car-stalled condition (static; needs "
        "`groove`): the counterweight resting on its buffers, the ropes must slip.")


class RopeSafetySpec(_Model):
    """Rope safety: the minimum breaking load and, optionally, the safety factor required."""

    minimum_breaking_load: _Positive | None = Field(
        None, description="Minimum breaking load of the rope (all its strands together; of a "
        "rope set, all its ropes) [N], > 0; leave it out for a rope set that gives "
        "minimum_breaking_load_per_rope.")
    required_factor: _Positive | None = Field(
        None, description="Safety factor required [-] (EN 81-20: 12 with three or more ropes, "
        "16 with two); a run falling below it is flagged.")


class FatigueSpec(_Model):
    """Rainflow (ASTM E1049) tables of the tension history of every rope."""

    positions: tuple[
        Annotated[float, Field(ge=0, le=1, allow_inf_nan=False), NotBool], ...
    ] = Field(
        (), description="Positions xi = x / l [-] (0..1) counted besides the two ends.")


class RideSpec(_Model):
    """ISO 18738-1 ride-quality measures of a car (see `sdsm.post.ride`)."""

    car: _Id = Field(description="Id of the car: a point mass or rigid body.")
    speed_from: _Id | None = Field(
        None, description="Distributed component whose length rate is the car speed [m/s], for "
        "a car without an axial coordinate (default: the car's nominal axial velocity).")
    rated_speed: _Positive | None = Field(
        None, description="Rated speed [m/s]; default the largest |speed| of the run.")
    speed_band: Annotated[float, Field(gt=0, lt=1), NotBool] = Field(
        0.01, description="Constant-speed phase: |speed| within this fraction [-] of the rated "
        "speed.")
    acceleration_tolerance: _Positive = Field(
        0.01, description="Constant-speed phase: largest |d speed/dt| [m/s^2].")
    min_duration: _Positive = Field(
        1.0, description="Shortest constant-speed phase [s] for the vibration measures.")
    a95_fraction: Annotated[float, Field(gt=0, lt=1), NotBool] = Field(
        0.1, description="Acceleration A95 over the samples at least this fraction [-] of the "
        "maximum.")
    lowpass: _Positive | None = Field(
        10.0, description="Cut-off [Hz] of the low-pass filter (2nd-order Butterworth, causal) "
        "applied to the vertical acceleration before the acceleration and jerk measures; null: "
        "no filter; ignored when at or above the Nyquist frequency of the output step.")


class Results(_Model):
    """Engineering checks written to the result file (traction, rope safety, fatigue, ride)."""

    traction: tuple[TractionSpec, ...] = Field(
        (), description="Traction checks, one per traction sheave.")
    safety: dict[_Id, RopeSafetySpec] = Field(
        {}, description="Per rope id: minimum breaking load [N] and required safety factor.")
    fatigue: FatigueSpec = Field(FatigueSpec(), description="Rainflow tables of the tensions.")
    ride: RideSpec | None = Field(None, description="Ride quality of a car (ISO 18738-1).")


@dataclass(frozen=True)
class RopeLimit:
    """The breaking load of a rope and the safety factor it needs: ``minimum_breaking_load``
    [N] of the whole component, ``count`` [-] ropes sharing its tension (1 without a rope set),
    ``required_factor`` [-] or None."""

    minimum_breaking_load: float
    count: int
    required_factor: float | None

    @property
    def per_rope(self) -> float:
        """Minimum breaking load of one rope [N]."""
        return self.minimum_breaking_load / self.count


def rope_limit(case, comp) -> RopeLimit | None:
    """The :class:`RopeLimit` of the rope ``comp``: its minimum breaking load from its rope set
    (``count`` times the per-rope value) or from ``results.safety``, or None when neither gives
    one (no safety factor is then computed)."""
    spec = case.results.safety.get(comp.id)
    rs = getattr(comp, "rope_set", None)
    count = 1 if rs is None else rs.count
    if rs is not None and rs.minimum_breaking_load_per_rope is not None:
        mbl = count * rs.minimum_breaking_load_per_rope
    elif spec is not None and spec.minimum_breaking_load is not None:
        mbl = spec.minimum_breaking_load
    else:
        return None
    return RopeLimit(float(mbl), count, None if spec is None else spec.required_factor)


def tangent_rope_ends(case, sheave_id: str):
    """Yield ``(side, rope id, "start"|"end")`` for every rope end joined to a tangent point
    (``left``, ``right``) of the sheave ``sheave_id``, in the order of the case's joins."""
    kinds = {c.id: c for c in case.components}
    for itf in case.interfaces:
        if kind(itf) != "join":
            continue
        for a, b in (itf.points, itf.points[::-1]):
            name, side = split_point(a)
            rope, end = split_point(b)
            if name == sheave_id and side in ("left", "right") \
                    and is_distributed(kinds.get(rope)) and end in ("start", "end"):
                yield side, rope, end


def sheave_ropes(case, sheave_id: str) -> dict[str, list[tuple[str, str]]]:
    """``{"left": [(rope id, "start"|"end"), ...], "right": [...]}``: the rope ends that reach
    the sheave's two tangent points through joins, directly or through other rope ends
    (:func:`sdsm.case.rope_graph.reached_rope_ends`)."""
    neighbours, ropes = axial_neighbours(case), ropes_by_id(case)
    return {side: reached_rope_ends(case, f"{sheave_id}.{side}", neighbours, ropes)[0]
            for side in ("left", "right")}


def _side_errors(case, sheave_id: str):
    """Messages on the ropes reaching each tangent point of a traction sheave."""
    ropes = ropes_by_id(case)
    for side in ("left", "right"):
        point = f"{sheave_id}.{side}"
        ends, blockers = reached_rope_ends(case, point, ropes=ropes)
        if blockers:
            yield (f"sheave '{sheave_id}': its {side} point ('{point}') is joined to "
                   f"'{blockers[0]}', which is not a rope end: the traction check sums the "
                   "rope tensions at the tangent points, so join ropes there (directly or "
                   "through other rope ends)")
        elif not ends:
            yield (f"sheave '{sheave_id}' has no rope joined to its {side} point ('{point}', "
                   "directly or through other rope ends), so it is not a traction sheave")
        elif len({leaves_downward(ropes[r], e) for r, e in ends}) > 1:
            names = ", ".join(f"{r}.{e}" for r, e in ends)
            yield (f"sheave '{sheave_id}': the ropes reaching its {side} point ({names}) leave "
                   "it both downward and upward; a tangent point's ropes all leave one way")


def _stalled_errors(case, by_id: dict, spec, where):
    """Messages on the car-stalled check of a traction entry (structure only: the walk of
    :mod:`sdsm.case.stalled` with every rope 1 m long)."""
    from collections import defaultdict


    st = spec.stalled
    if spec.groove is None:
        yield where, ("needs groove: the stalled friction factor follows from the groove with "
                      f"mu = {st.friction_coefficient:g}")
    if not is_body(by_id.get(st.counterweight)):
        yield where + ("counterweight",), (f"'{st.counterweight}' is not a point mass or rigid "
                                           "body id")
        return
    for body in st.masses:
        if not is_body(by_id.get(body)):
            yield where + ("masses", body), f"'{body}' is not a point mass or rigid body id"
            return
    try:
        stalled_tensions(case, spec.sheave, st.counterweight, defaultdict(lambda: 1.0),
                         st.masses)
    except StalledError as exc:
        yield where, f"sheave '{spec.sheave}': {exc}"


def results_errors(case, by_id: dict):
    """Yield ``(key_path, message)`` for each reference of ``case.results`` that fails."""
    res = case.results
    sheaves = sorted(c.id for c in case.components if kind(c) == "sheave")
    seen: dict[str, int] = {}
    for i, spec in enumerate(res.traction):
        if (spec.friction_factor is None) == (spec.groove is None):
            yield ("results", "traction", i), ("give either friction_factor or groove (exactly "
                                               "one of them)")
        if spec.groove is None and spec.friction_coefficient is not None:
            yield ("results", "traction", i, "friction_coefficient"), (
                "only used with groove (friction_factor is f itself)")
        where = ("results", "traction", i, "sheave")
        if kind(by_id.get(spec.sheave)) != "sheave":
            if not sheaves:
                yield where, (f"'{spec.sheave}' is not a sheave: the case has no sheave, so "
                              "there is no traction to check (a traction check needs a "
                              "`sheave` component with ropes joined to its left and right "
                              "points)")
            else:
                yield where, (f"'{spec.sheave}' is not a sheave id (sheaves: "
                              f"{', '.join(sheaves)})")
            continue
        if spec.sheave in seen:
            yield where, f"sheave '{spec.sheave}' is already checked by traction[{seen[spec.sheave]}]"
        seen[spec.sheave] = i
        for message in _side_errors(case, spec.sheave):
            yield where, message
        if spec.stalled is not None:
            yield from _stalled_errors(case, by_id, spec, ("results", "traction", i, "stalled"))
    for rope, spec in res.safety.items():
        comp = by_id.get(rope)
        if not is_distributed(comp) or (comp.type == "beam" and comp.tension is None):
            ropes = sorted(c.id for c in case.components if is_distributed(c))
            yield ("results", "safety", rope), (f"'{rope}' is not a rope (ropes: "
                                                f"{', '.join(ropes) or 'none'})")
            continue
        rs = comp.rope_set
        per_rope = rs is not None and rs.minimum_breaking_load_per_rope is not None
        if per_rope and spec.minimum_breaking_load is not None:
            yield ("results", "safety", rope, "minimum_breaking_load"), (
                f"'{rope}' is a rope set with minimum_breaking_load_per_rope: give the "
                "breaking load there or here, not both")
        elif not per_rope and spec.minimum_breaking_load is None:
            yield ("results", "safety", rope, "minimum_breaking_load"), (
                "required key missing (or give the rope set's "
                "minimum_breaking_load_per_rope)")
    if res.ride is not None:
        if not is_body(by_id.get(res.ride.car)):
            yield ("results", "ride", "car"), f"'{res.ride.car}' is not a point mass or rigid body id"
        if res.ride.speed_from is not None and not is_distributed(
                by_id.get(res.ride.speed_from)):
            yield ("results", "ride", "speed_from"), (f"'{res.ride.speed_from}' is not a "
                                                       "distributed component id")
    fields = case.output.fields
    if fields is not None and "tension" not in fields and (res.traction or res.safety):
        yield ("output", "fields"), ("must include tension: results.traction and "
                                     "results.safety are computed from the rope tensions")
