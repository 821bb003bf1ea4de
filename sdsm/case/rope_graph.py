"""The axial interface graph of a case: which rope ends reach a point through joins.

Points joined axially (a ``join`` whose ``directions`` are absent or include ``axial``) move
together and, when nothing with mass sits between them, pass the rope forces on unchanged. A
rope end is such a massless point, so the pull on a sheave's tangent point is the sum over the
rope ends reached from it through joins of rope ends only: directly (``traction.left`` joined to
``hoist.start``), or through other rope ends (a second rope joined to the first one's start, any
chain of such joins). The trace stops at anything with mass or held (a point mass, rigid body
point, support, sheave point or axle): the force there is not the rope's.

Each rope end leaves its point either downward or upward: a rope whose ``x`` runs down
(``orientation: down``) leaves its ``start`` downward and its ``end`` upward; ``up`` the reverse.
"""
from __future__ import annotations

from sdsm.case.kinds import is_distributed, kind


def axial_neighbours(case) -> dict[str, list[str]]:
    """``{point: [points joined to it axially]}`` over the case's joins."""
    out: dict[str, list[str]] = {}
    for itf in case.interfaces:
        if kind(itf) == "join" and (itf.directions is None or "axial" in itf.directions):
            a, b = itf.points
            out.setdefault(a, []).append(b)
            out.setdefault(b, []).append(a)
    return out


def ropes_by_id(case) -> dict:
    """The components that carry a tension (strings, rods, beams with a tension), by id."""
    return {c.id: c for c in case.components if is_distributed(c)
            and not (c.type == "beam" and c.tension is None)}


def rope_end(ref: str, ropes: dict) -> tuple[str, str] | None:
    """``(rope id, "start"|"end")`` when ``ref`` is a rope end, else ``None``."""
    name, dot, end = ref.partition(".")
    return (name, end) if dot and name in ropes and end in ("start", "end") else None


def leaves_downward(rope, end: str) -> bool:
    """Whether the rope leaves its ``end`` point downward (see the module doc)."""
    up = getattr(rope, "orientation", "down") == "up"
    return (end == "start") != up


def reached_rope_ends(case, point: str, neighbours=None, ropes=None):
    """``(rope ends, blockers)`` reached from ``point`` through joins of rope ends only: the
    ``(rope id, end)`` pairs in the order found, and the points with mass (or held) the trace
    stopped at."""
    neighbours = axial_neighbours(case) if neighbours is None else neighbours
    ropes = ropes_by_id(case) if ropes is None else ropes
    seen, queue, ends, blockers = {point}, [point], [], []
    while queue:
        here = queue.pop(0)
        for other in neighbours.get(here, ()):
            if other in seen:
                continue
            seen.add(other)
            found = rope_end(other, ropes)
            if found is None:
                blockers.append(other)
            else:
                ends.append(found)
                queue.append(other)
    return ends, blockers
