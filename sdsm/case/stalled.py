"""EN 81-50 car-stalled traction condition, computed statically from the case's masses.

The condition: the counterweight rests on its buffers and the machine keeps turning in the
lifting direction (car up). Traction must then *not* hold: the ropes must slip on the sheave,
``T1 / T2 >= exp(f alpha)``, with ``f`` from the groove and the stalled friction coefficient
``mu = 0.2`` (:func:`sdsm.post.traction.friction_from_groove`, the same formulas as the other
conditions). At that instant nothing moves (static), and

* the counterweight side carries only its ropes: ``T2 = g sum(rho l)`` over the ropes from
  the sheave down to the counterweight (the buffer carries the counterweight and whatever hangs
  below it: its compensating rope, its share of the tension weight);
* the car side carries everything hanging from it: ``T1 = g (sum(rho l) + m_car + ...)``, the
  ropes down to the car, the car, and what hangs below the car (compensating ropes and, through
  a free tension sheave, half of its axle load: mass, tension weight).

The weight hanging from a point is summed along the axial interface graph (joins with
``axial``; a rigid body's points are one body): a rope leaving a point downward adds its weight
``rho g l`` and the weight hanging at its lower end; a point mass or rigid body adds ``m g``; a
tangent point of a free sheave (no drive, its axle joined to something, both its ropes going
up) carries half of the weight hanging on its axle (equal tensions on both sides at rest). A
support, a fixed point, an axial spring, a driven sheave or a body hung from a further rope
makes the split statically indeterminate: an error (one line naming the point). The instant is
the output time where the counterweight is lowest (its ropes longest), the rope lengths those
of that time; ``masses`` replace the case's (EN 81-50 checks the empty car).
"""
from __future__ import annotations

from dataclasses import dataclass

from sdsm.case.kinds import body_points
from sdsm.case.rope_graph import axial_neighbours, leaves_downward, rope_end, ropes_by_id


class StalledError(ValueError):
    """The stalled-car tensions are not statically determined by the case."""


@dataclass(frozen=True)
class StalledTensions:
    """Static rope tensions [N] on the two sides of the sheave, car stalled."""

    car_side: str
    tension_car: float
    tension_counterweight: float
    counterweight_ropes: tuple[str, ...]


class _Walk:
    """Weights hanging from points of the axial interface graph (module doc)."""

    def __init__(self, case, lengths, masses, resting, gravity):
        self.case, self.lengths, self.g, self.resting = case, lengths, gravity, resting
        self.by_id = {c.id: c for c in case.components}
        self.masses = {cid: float(m) for cid, m in masses.items()}
        self.ropes = ropes_by_id(case)
        self.body = {p: b for p, (b, _, _) in body_points(case).items()}
        self.parent: dict[str, str] = {}
        for a, others in axial_neighbours(case).items():
            for b in others:
                self.parent[self._find(a)] = self._find(b)
        self.members: dict[str, set] = {}
        for p in set(self.parent) | set(self.body):
            self.members.setdefault(self.node(p), set()).add(p)
        self.held = {itf.point for itf in case.interfaces
                     if getattr(itf, "type", None) == "fixed" and "axial" in itf.directions}
        self.sprung = {p for c in case.components if getattr(c, "type", None) == "spring"
                       and c.direction == "axial" for p in c.ends}
        self.driven = {e.sheave for e in case.excitations if e.type in ("rotation", "torque")}
        self.visited: set[str] = set()
        self.reached_resting = False
        self.walked: list[str] = []

    def _find(self, p):
        p = self.body.get(p, p)
        while self.parent.setdefault(p, p) != p:
            p = self.parent[p]
        return p

    def node(self, p):
        return self._find(p)

    def points(self, p) -> set:
        return self.members.get(self.node(p), {p})

    def mass(self, cid) -> float:
        comp = self.by_id[cid]
        return self.masses.get(cid, float(getattr(comp, "mass", 0.0) or 0.0))

    def hanging(self, point, arrivals, sheave=None) -> float:
        """Weight [N] hanging from the node of ``point``, entered through the rope ends
        ``arrivals`` (lower ends of ropes from above) or the tangent point of ``sheave``."""
        key = self.node(point)
        if key in self.visited:
            raise StalledError(f"'{point}' is reached twice (a closed loop of ropes)")
        self.visited.add(key)
        pts = self.points(point)
        if any(self.body.get(p, p) == self.resting for p in pts):
            self.reached_resting = True
            return 0.0
        weight, down, bodies = 0.0, {}, set()
        for p in sorted(pts):
            if p in self.held or p in self.sprung:
                raise StalledError(f"'{p}' is held or on an axial spring: the weight it "
                                   "carries is not known statically")
            end = rope_end(p, self.ropes)
            if end is not None:
                rope = self.ropes[end[0]]
                if getattr(rope, "orientation", "down") == "horizontal":
                    raise StalledError(f"rope '{end[0]}' is horizontal")
                if leaves_downward(rope, end[1]):
                    other = f"{end[0]}.{'end' if end[1] == 'start' else 'start'}"
                    weight += self.g * rope.linear_density * self.lengths[end[0]]
                    self.walked.append(end[0])
                    down.setdefault(self.node(other), []).append(other)
                elif p not in arrivals:
                    raise StalledError(f"'{point}' also hangs from rope '{end[0]}': the split "
                                       "of its weight is not known statically")
                continue
            name, _, sub = p.partition(".")
            comp = self.by_id.get(self.body.get(p, name))
            kind = getattr(comp, "type", None)
            if kind in ("point_mass", "rigid_body"):
                bodies.add(comp.id)
            elif kind == "sheave" and sub in ("left", "right"):
                if name != sheave:
                    weight += self._tension_sheave(comp, p)
            elif kind == "sheave":
                weight += self.g * self.mass(name)
            else:
                raise StalledError(f"'{p}' is a {kind or 'point'} that carries part of the "
                                   "weight: not known statically")
        weight += self.g * sum(self.mass(b) for b in bodies)
        for lower, ends in down.items():
            weight += self.hanging(ends[0], set(ends))
        return weight

    def _tension_sheave(self, sheave, point) -> float:
        """Half the weight on the axle of a free sheave whose ropes both go up."""
        sid = sheave.id
        if sid in self.driven:
            raise StalledError(f"sheave '{sid}' is driven: its rope tensions are not "
                               "known statically")
        for side in ("left", "right"):
            for p in self.points(f"{sid}.{side}"):
                end = rope_end(p, self.ropes)
                if end is not None and leaves_downward(self.ropes[end[0]], end[1]):
                    raise StalledError(f"rope '{end[0]}' hangs from '{sid}.{side}': only a "
                                       "sheave with both ropes going up splits its load")
        if self.points(sid) == {sid} or sid in self.held:
            raise StalledError(f"the axle of sheave '{sid}' is fixed: it carries part of the "
                               "weight, not known statically")
        return 0.5 * self.hanging(sid, set(), sheave=sid)


def stalled_tensions(case, sheave_id: str, counterweight: str, lengths: dict,
                     masses=None) -> StalledTensions:
    """Static tensions [N] on the car and counterweight sides of ``sheave_id`` with the
    ``counterweight`` resting on its buffers (module doc), for the rope lengths ``lengths``
    [m] by rope id and the mass overrides ``masses`` [kg]."""
    sides = {}
    for side in ("left", "right"):
        walk = _Walk(case, lengths, masses or {}, counterweight, float(case.gravity))
        point = f"{sheave_id}.{side}"
        for p in walk.points(point):
            end = rope_end(p, walk.ropes)
            if end is not None and not leaves_downward(walk.ropes[end[0]], end[1]):
                raise StalledError(f"rope '{end[0]}' goes up from '{point}': the stalled check "
                                   "needs the ropes hanging down from the sheave")
        tension = walk.hanging(point, set(), sheave=sheave_id)
        sides[side] = (tension, walk.reached_resting, tuple(walk.walked))
    on = [s for s, v in sides.items() if v[1]]
    if len(on) != 1:
        raise StalledError(f"the counterweight '{counterweight}' hangs from "
                           f"{'both sides' if on else 'neither side'} of sheave '{sheave_id}'")
    cw_side = on[0]
    car_side = "left" if cw_side == "right" else "right"
    return StalledTensions(car_side, sides[car_side][0], sides[cw_side][0], sides[cw_side][2])
