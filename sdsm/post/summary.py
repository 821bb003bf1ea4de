"""The run summary: the few numbers an engineer reads first after a run, each with where and
when it happened and, where a limit exists, whether it is met (what ``sdsm run`` prints;
``--strict`` turns a failed check into exit code 6, :class:`sdsm.errors.EngineeringFailure`).

:func:`run_summary` computes it from the :class:`~sdsm.solve.result.Result` in memory, on the
same output grids and through the same field and body recovery as the result file
(:mod:`sdsm.output.hdf5`), in blocks of output times so memory stays bounded; it returns data
(:class:`RunSummary`) and prints nothing. The lines, in order:

* ``peak rope sway relative to the building`` [m], per lateral rope (string, beam):
  ``max over t and the grid of |w(xi, t) - u_b(xi, t)|``. ``w`` is the rope's lateral
  displacement in the space-fixed frame (:meth:`sdsm.components.distributed.Distributed.fields`
  ``displacement``: it is *not* relative to the chord or the supports; at an end joined to a
  support it equals the support's motion). ``u_b`` is the building's lateral motion along the
  rope, linear in ``xi`` (so in ``x``) between its values at the two rope ends: at an end joined
  (in the lateral direction) to a support, that support's lateral displacement (0 when it has
  no lateral motion); at an end held by a ``fixed`` interface, 0; at an end joined to a point
  mass or rigid body (the car), the mean lateral displacement of the supports its lateral
  springs and dampers (its guides) connect it to, ``ground`` counting 0; at an end attached to
  nothing of these (another rope, a sheave), the other end's value; 0 when neither end has one.
* ``peak car acceleration, lateral`` and ``, axial`` [m/s^2]: ``max_t |a|`` of the car's
  lateral vibration acceleration and of its total axial acceleration (nominal plus vibration,
  positive down: what the passengers feel), for the directions the car has. The car is
  ``results.ride.car`` when given, else the point mass or rigid body with id ``car``, else the
  first point mass or rigid body of ``components``.
* per rope (string, rod, beam with a tension): ``min end tension`` and ``max end tension`` [N]
  at its start (``xi = 0``) and end (``xi = 1``); ``min tension along the rope`` [N] over the
  grid, checked ``>= 0`` (compression: an axial model carries it, a real rope goes slack);
  ``min safety factor`` [-] (minimum breaking load over the largest tension along the rope,
  :func:`sdsm.post.safety.safety_factor`) with ``results.safety``, checked against
  ``required_factor`` when the case gives one. A rope set of ``n`` ropes adds ``max tension per
  rope`` [N] (the largest tension along the rope over ``n``) and reports ``min safety factor per
  rope``, ``MBL_rope / (P_max / n)`` (equal to the set's ``n MBL_rope / P_max``), with the
  breaking load from the set or from ``results.safety``.
* per ``results.traction`` entry: ``min traction margin`` [-] ``1 - ratio / exp(f alpha)``
  (:func:`sdsm.post.traction_results.traction_group`), checked ``>= 0`` (below: traction lost).

A run of planar bodies on the DAE path (:class:`sdsm.solve.dae.DaeResult`) has instead
``max condition residual`` [m] (the largest ``|g|`` of the joints over the output times),
``max energy change`` [J] (``max_t |E(t) - E(t0)|``, zero up to the integrator's tolerance
without dampers or loads) and per joint ``peak joint force`` [N] (the largest magnitude of its
force on its first body).

The values equal those the result file holds (same grids, same recovery), and the checks the
file's ``safety_ok``, ``compression`` and ``holds`` attributes.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

BLOCK_VALUES = 500_000
"""About how many values (time samples x grid points) one block holds in memory."""

SWAY = "peak rope sway relative to the building"


@dataclass(frozen=True)
class SummaryLine:
    """One quantity of the run summary: ``value`` [``units``] at ``time`` [s] in ``component``
    (``where``: the end or position along it, ``""`` when none) and, when a limit exists, the
    check ``value >= limit`` (``bound`` ``">="``) that ``ok`` tells; ``check`` names the kind of
    engineering failure (``traction``, ``safety``, ``compression``; ``""`` without a limit)."""

    quantity: str
    value: float
    units: str
    time: float
    component: str
    where: str = ""
    limit: float | None = None
    bound: str = ""
    check: str = ""

    @property
    def ok(self) -> bool | None:
        """``None`` without a limit, else whether ``value >= limit``."""
        if self.limit is None:
            return None
        return bool(self.value >= self.limit)


@dataclass(frozen=True)
class RunSummary:
    """The summary lines of a run (see the module docstring for their order and meaning)."""

    lines: tuple[SummaryLine, ...] = ()

    @property
    def failures(self) -> tuple[SummaryLine, ...]:
        """The lines whose check fails."""
        return tuple(line for line in self.lines if line.ok is False)


# --------------------------------------------------------------------------- the car
def car_id(case, bodies) -> str | None:
    """The car: ``results.ride.car``, else the body with id ``car``, else the first point mass
    or rigid body of the case's components; ``None`` when that body has no coordinates
    (``bodies``: the ids of :meth:`~sdsm.solve.result.Result.bodies`) or the case has none."""
    from sdsm.case.kinds import is_body

    found = [c.id for c in case.components if is_body(c)]
    ride = case.results.ride
    car = (ride.car if ride is not None else
           "car" if "car" in found else found[0] if found else None)
    return car if car in bodies else None


# --------------------------------------------------------------------------- the building
def end_anchors(case, rope: str, end: str) -> list[str] | None:
    """The building points whose mean lateral displacement is the building's motion at the
    rope end ``rope.<end>`` (see the module docstring): support ids and ``"ground"`` (0);
    ``[]`` for a held end (0 too); ``None`` when the end is attached to none of them."""
    from sdsm.case.kinds import is_body, kind, split_point

    by_id = {c.id: c for c in case.components}
    point = f"{rope}.{end}"
    for itf in case.interfaces:
        if kind(itf) == "fixed" and itf.point == point and "lateral" in itf.directions:
            return []
        if kind(itf) != "join" or point not in itf.points:
            continue
        if itf.directions is not None and "lateral" not in itf.directions:
            continue
        other = itf.points[1] if itf.points[0] == point else itf.points[0]
        name = split_point(other)[0]
        comp = by_id.get(name)
        if kind(comp) == "support":
            return [name]
        if is_body(comp):
            guides = []
            for c in case.components:
                if kind(c) in ("spring", "damper") and c.direction == "lateral":
                    names = [split_point(p)[0] for p in c.ends]
                    if name in names:
                        far = names[1] if names[0] == name else names[0]
                        if far == "ground" or kind(by_id.get(far)) == "support":
                            guides.append(far)
            if guides:
                return sorted(set(guides))
    return None


def _building_at_ends(case, model, rope: str, q) -> tuple[np.ndarray, np.ndarray] | None:
    """``(u_start, u_end)`` ``(nt,)`` of the building at the two ends of ``rope`` from the full
    coordinates ``q`` (supports are coordinates ``<id>.lateral``), or None when neither end
    has one (the building then does not move along the rope)."""
    labels = list(model.labels)

    def motion(anchors):
        if anchors is None:
            return None
        cols = [q[:, labels.index(f"{a}.lateral")] if f"{a}.lateral" in labels else
                np.zeros(q.shape[0]) for a in anchors]
        return np.mean(cols, axis=0) if cols else np.zeros(q.shape[0])

    start = motion(end_anchors(case, rope, "start"))
    stop = motion(end_anchors(case, rope, "end"))
    if start is None and stop is None:
        return None
    return (start if start is not None else stop), (stop if stop is not None else start)


# --------------------------------------------------------------------------- accumulation
class _Peak:
    """The extreme of a quantity over blocks: its value, the time index and the grid index."""

    def __init__(self, pick):
        self.pick = pick  # np.argmax or np.argmin
        self.value, self.k, self.j = None, 0, 0

    def update(self, start: int, values: np.ndarray) -> None:
        v = values if values.ndim == 2 else values[:, None]
        flat = int(self.pick(v))
        i, j = np.unravel_index(flat, v.shape)
        x = float(v[i, j])
        better = self.value is None or (x > self.value if self.pick is np.argmax
                                        else x < self.value)
        if better:
            self.value, self.k, self.j = x, start + int(i), int(j)


def run_summary(result, case) -> RunSummary:
    """The :class:`RunSummary` of ``result``, a run of ``case`` (its ``output`` chooses the
    grids as for the result file)."""
    from sdsm.case.results import rope_limit
    from sdsm.case.schema import DISTRIBUTED
    from sdsm.post.safety import safety_factor

    from sdsm.assembly.nonlinear import NonlinearSystem

    model = result.model
    by_id = {c.id: c for c in case.components}
    time = np.asarray(result.time, dtype=float)
    nt = time.size
    if nt == 0:
        return RunSummary()
    if isinstance(model, NonlinearSystem):
        return _mechanism_summary(result)
    output = case.output
    grids = {comp.id: np.linspace(0.0, 1.0, int(output.grid.get(comp.id, output.grid_points)))
             for comp, _ in model.components}
    ropes = [c.id for c in case.components if isinstance(c, DISTRIBUTED)
             and not (c.type == "beam" and c.tension is None) and c.id in grids]
    lateral = [comp.id for comp, _ in model.components if comp.direction == "lateral"]
    car = car_id(case, {name for name, _, _ in model.bodies})

    sway = {r: _Peak(np.argmax) for r in lateral}
    lengths = {r: np.empty(nt) for r in grids}
    rates = {r: np.empty(nt) for r in grids}
    ends = {r: {"start": np.empty(nt), "end": np.empty(nt)} for r in ropes}
    lowest = {r: _Peak(np.argmin) for r in ropes}
    highest = {r: np.empty(nt) for r in ropes}
    acc = {}
    width = sum(6 * g.size for g in grids.values()) + 3 * len(model.labels) + 1
    block = max(1, BLOCK_VALUES // width)
    for start in range(0, nt, block):
        stop = min(nt, start + block)
        part = replace(result, time=result.time[start:stop], z=result.z[start:stop],
                       zdot=result.zdot[start:stop])
        coords = part.coordinates()
        fields = part.fields(grids, coords)
        for rope in grids:
            lengths[rope][start:stop] = np.broadcast_to(fields[rope]["length"], (stop - start,))
            rates[rope][start:stop] = np.broadcast_to(fields[rope]["length_rate"],
                                                      (stop - start,))
        for rope in lateral:
            w = np.asarray(fields[rope]["displacement"], dtype=float)
            u = _building_at_ends(case, model, rope, coords[0])
            if u is not None:
                xi = grids[rope][None, :]
                w = w - ((1.0 - xi) * u[0][:, None] + xi * u[1][:, None])
            sway[rope].update(start, np.abs(w))
        for rope in ropes:
            p = np.asarray(fields[rope]["tension"], dtype=float)
            ends[rope]["start"][start:stop] = p[:, 0]
            ends[rope]["end"][start:stop] = p[:, -1]
            lowest[rope].update(start, p)
            highest[rope][start:stop] = p.max(axis=1)
        if car is not None:
            per = part.bodies(coords)[car]
            if "lateral" in per:
                acc.setdefault("lateral", np.empty(nt))[start:stop] = per["lateral"]["acceleration"]
            if "axial" in per:
                acc.setdefault("axial", np.empty(nt))[start:stop] = (
                    per["axial"]["nominal_acceleration"] + per["axial"]["acceleration"])

    lines = []
    for rope in lateral:
        peak = sway[rope]
        xi = float(grids[rope][peak.j])
        lines.append(SummaryLine(SWAY, peak.value, "m", float(time[peak.k]), rope,
                                 f"x = {xi * lengths[rope][peak.k]:.4g} m (xi = {xi:g})"))
    for direction in ("lateral", "axial"):
        if direction in acc:
            a = np.abs(acc[direction])
            k = int(np.argmax(a))
            lines.append(SummaryLine(f"peak car acceleration, {direction}", float(a[k]),
                                     "m/s^2", float(time[k]), car))
    for rope in ropes:
        for end in ("start", "end"):
            p = ends[rope][end]
            k, m = int(np.argmin(p)), int(np.argmax(p))
            where = f"xi = {0 if end == 'start' else 1} ({end})"
            lines.append(SummaryLine("min end tension", float(p[k]), "N", float(time[k]),
                                     rope, where))
            lines.append(SummaryLine("max end tension", float(p[m]), "N", float(time[m]),
                                     rope, where))
        low = lowest[rope]
        lines.append(SummaryLine("min tension along the rope", low.value, "N",
                                 float(time[low.k]), rope, f"xi = {grids[rope][low.j]:g}",
                                 limit=0.0, bound=">=", check="compression"))
        comp = by_id[rope]
        n = 1 if comp.rope_set is None else comp.rope_set.count
        if comp.rope_set is not None:
            k = int(np.argmax(highest[rope]))
            lines.append(SummaryLine("max tension per rope", float(highest[rope][k]) / n, "N",
                                     float(time[k]), rope, f"{n} ropes"))
        limit = rope_limit(case, comp)
        if limit is not None:
            sf = safety_factor(highest[rope] / n, limit.per_rope)
            k = int(np.argmin(sf))
            required = limit.required_factor
            name = "min safety factor per rope" if comp.rope_set is not None \
                else "min safety factor"
            lines.append(SummaryLine(name, float(sf[k]), "1", float(time[k]),
                                     rope, limit=None if required is None else float(required),
                                     bound="" if required is None else ">=",
                                     check="" if required is None else "safety"))
    if case.results.traction:
        from sdsm.post.traction_results import traction_group

        for spec in case.results.traction:
            g = traction_group(case, spec, time, ends, rates, lengths).attr_dict()
            lines.append(SummaryLine("min traction margin", float(g["worst_margin"]), "1",
                                     float(g["worst_time"]), spec.sheave, limit=0.0,
                                     bound=">=", check="traction"))
    return RunSummary(tuple(lines))


def _mechanism_summary(result) -> RunSummary:
    """The summary of a run of planar bodies (module doc)."""
    time = np.asarray(result.time, dtype=float)
    k = int(np.argmax(result.residual))
    lines = [SummaryLine("max condition residual", float(result.residual[k]), "m",
                         float(time[k]), "joints")]
    change = np.abs(result.energy - result.energy[0])
    k = int(np.argmax(change))
    lines.append(SummaryLine("max energy change", float(change[k]), "J", float(time[k]),
                             "bodies"))
    for j, joint in enumerate(result.model.joints):
        force = np.hypot(result.lam[:, 2 * j], result.lam[:, 2 * j + 1])
        k = int(np.argmax(force))
        lines.append(SummaryLine("peak joint force", float(force[k]), "N", float(time[k]),
                                 joint.name, f"on {joint.first[0]}"))
    return RunSummary(tuple(lines))


__all__ = ["BLOCK_VALUES", "RunSummary", "SummaryLine", "car_id", "end_anchors",
           "run_summary"]
