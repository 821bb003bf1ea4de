"""A conveyance must stay within the extent of its guiding ropes during the trip.

A guiding rope is stationary material (``material_speed: zero``) whose span changes length as
a conveyance slides along it; the conveyance is attached (spring, damper or join) at the span's
far end ``x = l(t)``. A rope split at the conveyance is two such spans whose far ends are
joined (to each other, or both to the conveyance's point): measured from the first span's
anchor the conveyance is at ``s(t) = l_1(t)`` and the rope extends over ``[0, l_1 + l_2]``.
The conveyance leaves the rope when ``s`` leaves that interval, i.e. when a span's length
would reach zero. :func:`check_guides` finds that before
anything is integrated (sampled at 2001 times over the run, the first crossing refined by
Brent's method) and names the conveyance, the rope, the time and the position.
"""
from __future__ import annotations

import numpy as np

from sdsm.case.kinds import body_points
from sdsm.case.schema import Damper, Join, PointMass, RigidBody, Spring, split_point
from sdsm.errors import BuildError

SAMPLES = 2001


def _attachments(case) -> list[tuple[str, str]]:
    """Pairs ``(a, b)`` of points connected by a join, spring or damper."""
    out = [tuple(itf.points) for itf in case.interfaces if isinstance(itf, Join)]
    out += [tuple(c.ends) for c in case.components if isinstance(c, (Spring, Damper))
            and "ground" not in c.ends]
    return out


def guiding_ropes(case, distributed: dict) -> list[tuple[tuple[str, ...], str, str]]:
    """``[(spans, conveyance, its point)]``: ``spans`` one or two stationary-material span ids
    (the first one's anchor is where positions are measured from), the body sliding at their
    far ends and the body point attached there."""
    stationary = {cid for cid, d in distributed.items()
                  if getattr(case_component(case, cid), "material_speed", None) == "zero"}
    bodies = {c.id for c in case.components if isinstance(c, (PointMass, RigidBody))}
    points = body_points(case)
    pairs = _attachments(case)
    joined = [tuple(itf.points) for itf in case.interfaces if isinstance(itf, Join)]
    out, seen = [], set()
    for cid in sorted(stationary, key=lambda c: _order(case, c)):
        if cid in seen:
            continue
        partner = _partner(cid, stationary, pairs, joined, points)
        spans = (cid,) if partner is None else (cid, partner)
        seen.update(spans)
        ends = {f"{s}.end" for s in spans}
        for a, b in pairs + [p[::-1] for p in pairs]:
            if a in ends and (b in points or b in bodies):
                body = points[b][0] if b in points else b
                out.append((spans, body, b))
                break
    return out


def _partner(cid: str, stationary: set, pairs: list, joined: list, points) -> str | None:
    """The other span of the rope split at ``cid``'s far end: a stationary span whose far end
    is attached to ``cid.end`` directly, or joined to the same body point as ``cid.end`` (both
    span ends joined to the conveyance: the same physical joint written the other way)."""
    end = f"{cid}.end"
    both = pairs + [p[::-1] for p in pairs]
    direct = next((split_point(b)[0] for a, b in both if a == end and b.endswith(".end")
                   and split_point(b)[0] in stationary and split_point(b)[0] != cid), None)
    if direct is not None:
        return direct
    joins = joined + [p[::-1] for p in joined]
    at = {b for a, b in joins if a == end and b in points}
    return next((split_point(a)[0] for a, b in joins if b in at and a.endswith(".end")
                 and split_point(a)[0] in stationary and split_point(a)[0] != cid), None)


def case_component(case, cid: str):
    return next(c for c in case.components if c.id == cid)


def _order(case, cid: str) -> int:
    return next(i for i, c in enumerate(case.components) if c.id == cid)


def check_guides(case, distributed: dict, t_span) -> None:
    """Raise :class:`BuildError` when a conveyance leaves the extent of a guiding rope (the
    earliest such event of the run), keyed on the length of the span that runs out."""
    times = np.linspace(t_span[0], t_span[1], SAMPLES)
    found = [event for rope in guiding_ropes(case, distributed)
             if (event := _leaves(rope, distributed, times)) is not None]
    if found:
        _, span, message = min(found)
        raise BuildError(message, key=("components", span, "length"))


def _leaves(rope, distributed: dict, times):
    """``(time, span, message)`` when the conveyance leaves the rope, else ``None``."""
    spans, body, point = rope
    lengths = np.array([distributed[s].length.evaluate(times)[0] for s in spans])
    bad = np.min(lengths, axis=0) <= 0.0
    if not bad.any():
        return None
    from scipy.optimize import brentq  # only for a rope left: validating never loads scipy

    k = int(np.argmax(bad))
    span = spans[int(np.argmin(lengths[:, k]))]
    law = distributed[span].length
    t_leave = float(times[k]) if k == 0 else brentq(
        lambda t: float(law.evaluate(t)[0]), times[k - 1], times[k], xtol=1e-12)
    position = lengths[0]
    far = int(np.argmin(position)) if span == spans[0] else int(np.argmax(position))
    inside = f"[0, {float(np.sum(lengths[:, 0])):.6g}] m" if len(spans) == 2 else "x >= 0"
    names = " + ".join(f"'{s}'" for s in spans)
    return t_leave, span, (
        f"conveyance '{body}' leaves its guiding rope {names} at "
        f"t = {t_leave:.6g} s: its point '{point}' reaches {position[far]:.6g} m along the "
        f"rope from '{spans[0]}.start' at t = {times[far]:.6g} s, outside the rope's extent "
        f"{inside} (shorten the trip or lengthen the rope)")
