"""The traction check of one ``results.traction`` entry, written to ``/traction/<sheave>``.

The tensions on each side are the sums over the rope ends that reach the sheave's tangent
point through joins (:func:`sdsm.case.results.sheave_ropes`), taken from the end histories the
one-pass tension evaluation already read (:func:`sdsm.post.evaluate._rope_results`); the
car-stalled condition (``stalled``) is static (:mod:`sdsm.case.stalled`).
"""
from __future__ import annotations

import json
import math

import numpy as np

from sdsm.post.evaluate import _nan, _put


def _end_history(f, ends, rope, end):
    """Tension history [N] at the rope's ``end``: the one read with the rope's other results,
    else (a rope without them) its column of the tension field."""
    known = ends.get(rope, {}).get(end)
    if known is not None:
        return known
    return f[f"components/{rope}/tension"][:, 0 if end == "start" else -1]


def write_traction(f, case, spec, time, ends) -> None:
    """Write the traction check ``spec`` (:class:`sdsm.case.results.TractionSpec`) of the run in
    the open file ``f``; ``ends[rope]["start"|"end"]`` are tension end histories already read."""
    from sdsm.case.results import sheave_ropes
    from sdsm.post.traction import friction_coefficient, friction_from_groove, traction_margin

    sides, speeds = {}, [0.0]
    ropes = sheave_ropes(case, spec.sheave)
    for side, side_ends in ropes.items():
        total = np.zeros(time.size)
        for rope, end in side_ends:
            total = total + _end_history(f, ends, rope, end)
            speeds.append(float(np.max(np.abs(f[f"components/{rope}/length_rate"][:]))))
        sides[side] = total
    mu = None
    if spec.friction_factor is not None:
        factor = float(spec.friction_factor)
    else:
        mu = spec.friction_coefficient or friction_coefficient(spec.condition, max(speeds))
        gr = spec.groove
        factor = friction_from_groove(gr.type, gr.angle, mu, seat_angle=gr.seat_angle)
    check = traction_margin(sides["left"], sides["right"], factor, spec.wrap_angle, time)
    g = f.require_group("traction").create_group(spec.sheave, track_order=True)
    _put(g, "tension_left", sides["left"], "N", "rope tension at the sheave's left tangent point "
         "(sum over the rope ends that reach it through joins)")
    _put(g, "tension_right", sides["right"], "N", "rope tension at the right tangent point")
    _put(g, "ratio", check.ratio, "1", "larger over smaller of the two tensions (inf: slack)")
    _put(g, "margin", check.margin, "1", "traction margin 1 - ratio / exp(f alpha) (< 0: the "
         "rope slips)")
    k = check.worst_index
    g.attrs.update(wrap_angle=float(spec.wrap_angle), friction_factor=factor,
                   friction_coefficient=_nan(mu), limit=float(check.limit),
                   worst_time=float(check.worst_time), worst_margin=float(check.worst_margin),
                   worst_ratio=float(check.ratio[k]), holds=bool(check.holds),
                   ropes=json.dumps({s: [f"{r}.{e}" for r, e in v] for s, v in ropes.items()}))
    if spec.stalled is not None:
        _write_stalled(f, g, case, spec, time)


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


def _write_stalled(f, g, case, spec, time) -> None:
    from sdsm.case.rope_graph import ropes_by_id

    names = [r for r in ropes_by_id(case) if f"components/{r}/length" in f]
    series = {r: f[f"components/{r}/length"][:] for r in names}

    def lengths_at(k):
        return series if k is None else {r: float(v[k]) for r, v in series.items()}

    k, t, factor, limit = stalled_check(case, spec, lengths_at)
    ratio = t.tension_car / t.tension_counterweight if t.tension_counterweight > 0 else math.inf
    s = g.create_group("stalled", track_order=True)
    _put(s, "tension_car", t.tension_car, "N", "static rope tension on the car side, car "
         "stalled (car, its ropes and what hangs below it)", series=False)
    _put(s, "tension_counterweight", t.tension_counterweight, "N", "static rope tension on the "
         "counterweight side, the counterweight resting on its buffers (its ropes only)",
         series=False)
    _put(s, "ratio", ratio, "1", "tension_car / tension_counterweight", series=False)
    _put(s, "margin", 1.0 - limit / ratio, "1", "1 - exp(f alpha) / ratio: >= 0 when the ropes "
         "slip as EN 81-50 requires, < 0 when traction would still hold", series=False)
    s.attrs.update(time=float(time[k]), car_side=t.car_side,
                   counterweight=spec.stalled.counterweight,
                   masses=json.dumps(dict(spec.stalled.masses)),
                   friction_coefficient=float(spec.stalled.friction_coefficient),
                   friction_factor=float(factor), limit=float(limit),
                   slips=bool(ratio >= limit))
