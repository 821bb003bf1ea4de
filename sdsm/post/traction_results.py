"""The traction check of one ``results.traction`` entry: the group ``traction/<sheave>``.

The tensions on each side are the sums over the rope ends that reach the sheave's tangent
point through joins (:func:`sdsm.case.results.sheave_ropes`), taken from the end histories the
one-pass tension evaluation already has (:class:`sdsm.post.evaluate.Evaluation`); the
car-stalled condition (``stalled``) is static (:mod:`sdsm.case.stalled`).
"""
from __future__ import annotations

import json
import math

import numpy as np

from sdsm.post.tree import Array, Group, nan_if_none


def traction_group(case, spec, time, ends, rates, lengths) -> Group:
    """The traction check ``spec`` (:class:`sdsm.case.results.TractionSpec`) of the run:
    ``ends[rope]["start"|"end"]`` are the tension histories [N] at the rope ends,
    ``rates[rope]`` and ``lengths[rope]`` the length rates [m/s] and lengths [m] of the ropes."""
    from sdsm.case.results import sheave_ropes
    from sdsm.post.traction import friction_coefficient, friction_from_groove, traction_margin

    sides, speeds = {}, [0.0]
    ropes = sheave_ropes(case, spec.sheave)
    for side, side_ends in ropes.items():
        total = np.zeros(time.size)
        for rope, end in side_ends:
            total = total + ends[rope][end]
            speeds.append(float(np.max(np.abs(rates[rope]))))
        sides[side] = total
    mu = None
    if spec.friction_factor is not None:
        factor = float(spec.friction_factor)
    else:
        mu = spec.friction_coefficient or friction_coefficient(spec.condition, max(speeds))
        gr = spec.groove
        factor = friction_from_groove(gr.type, gr.angle, mu, seat_angle=gr.seat_angle)
    check = traction_margin(sides["left"], sides["right"], factor, spec.wrap_angle, time)
    arrays = (
        Array("tension_left", sides["left"], "N", "rope tension at the sheave's left tangent "
              "point (sum over the rope ends that reach it through joins)"),
        Array("tension_right", sides["right"], "N", "rope tension at the right tangent point"),
        Array("ratio", check.ratio, "1", "larger over smaller of the two tensions (inf: slack)"),
        Array("margin", check.margin, "1", "traction margin 1 - ratio / exp(f alpha) (< 0: the "
              "rope slips)"))
    k = check.worst_index
    attrs = dict(wrap_angle=float(spec.wrap_angle), friction_factor=factor,
                 friction_coefficient=nan_if_none(mu), limit=float(check.limit),
                 worst_time=float(check.worst_time), worst_margin=float(check.worst_margin),
                 worst_ratio=float(check.ratio[k]), holds=bool(check.holds),
                 ropes=json.dumps({s: [f"{r}.{e}" for r, e in v] for s, v in ropes.items()}))
    groups = () if spec.stalled is None else (_stalled_group(case, spec, time, lengths),)
    return Group(f"traction/{spec.sheave}", arrays=arrays, attrs=tuple(attrs.items()),
                 groups=groups)


def stalled_check(case, spec, lengths_at):
    """``(index, StalledTensions, friction factor, limit)`` of the car-stalled check of
    ``spec`` over a run whose rope lengths at output time ``k`` are ``lengths_at(k)`` (a dict
    by rope id): at the time where the counterweight's ropes are longest."""
    from sdsm.case.stalled import stalled_tensions
    from sdsm.post.traction import friction_from_groove, traction_limit

    st = spec.stalled
    first = stalled_tensions(case, spec.sheave, st.counterweight, lengths_at(0), st.masses)
    hanging = sum(lengths_at(None)[r] for r in first.counterweight_ropes)
    k = int(np.argmax(hanging))
    tensions = stalled_tensions(case, spec.sheave, st.counterweight, lengths_at(k), st.masses)
    gr = spec.groove
    factor = friction_from_groove(gr.type, gr.angle, st.friction_coefficient,
                                  seat_angle=gr.seat_angle)
    return k, tensions, factor, traction_limit(factor, spec.wrap_angle)


def _stalled_group(case, spec, time, lengths) -> Group:
    from sdsm.case.rope_graph import ropes_by_id

    series = {r: lengths[r] for r in ropes_by_id(case) if r in lengths}

    def lengths_at(k):
        return series if k is None else {r: float(v[k]) for r, v in series.items()}

    k, t, factor, limit = stalled_check(case, spec, lengths_at)
    ratio = t.tension_car / t.tension_counterweight if t.tension_counterweight > 0 else math.inf
    arrays = (
        Array("tension_car", np.asarray(t.tension_car), "N", "static rope tension on the car "
              "side, car stalled (car, its ropes and what hangs below it)", series=False),
        Array("tension_counterweight", np.asarray(t.tension_counterweight), "N", "static rope "
              "tension on the counterweight side, the counterweight resting on its buffers "
              "(its ropes only)", series=False),
        Array("ratio", np.asarray(ratio), "1", "tension_car / tension_counterweight",
              series=False),
        Array("margin", np.asarray(1.0 - limit / ratio), "1", "1 - exp(f alpha) / ratio: >= 0 "
              "when the ropes slip as EN 81-50 requires, < 0 when traction would still hold",
              series=False))
    attrs = dict(time=float(time[k]), car_side=t.car_side,
                 counterweight=spec.stalled.counterweight,
                 masses=json.dumps(dict(spec.stalled.masses)),
                 friction_coefficient=float(spec.stalled.friction_coefficient),
                 friction_factor=float(factor), limit=float(limit),
                 slips=bool(ratio >= limit))
    return Group("stalled", arrays=arrays, attrs=tuple(attrs.items()))
