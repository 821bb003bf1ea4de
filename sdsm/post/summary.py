"""The run summary: the few numbers an engineer reads first after a run, each with where and
when it happened and, where a limit exists, whether it is met (what ``sdsm run`` prints;
``--strict`` turns a failed check into exit code 6, :class:`sdsm.errors.EngineeringFailure`).

:class:`SummaryPass` accumulates it from blocks of output times, on the same output grids and
through the same field and body recovery as the result file (:mod:`sdsm.output.hdf5`, whose
writer feeds it the blocks it writes), so memory stays bounded; :func:`run_summary` computes it
from a :class:`~sdsm.solve.result.Result` in memory. Both return data (:class:`RunSummary`)
and print nothing. The lines, in order:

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

from sdsm.blas import one_blas_thread
from sdsm.post.heap import retained_heap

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


def summary_grids(case, model) -> dict:
    """The output grid of every distributed component of ``model``, ``{id: xi}``: ``case.output``
    ``grid`` or ``grid_points`` (the grids of the result file)."""
    output = case.output
    return {comp.id: np.linspace(0.0, 1.0, int(output.grid.get(comp.id, output.grid_points)))
            for comp, _ in model.components}


class SummaryPass:
    """The :class:`RunSummary` of a run of ``case`` accumulated from blocks of output times
    (:meth:`update`), each given as the result file's writer recovers it: the coordinates,
    the fields on the grids and the body motions. :meth:`begin` gives the model, the output
    times and the grids first. The writer does both for the blocks it writes
    (:func:`sdsm.output.hdf5.write_result`, ``summary``), so a run that is written is
    summarized without recovering its fields again; :func:`run_summary` feeds it blocks of
    its own."""

    def __init__(self, case):
        self.case = case
        self.time = np.empty(0)
        self.rows = 0
        self.begun = False

    def begin(self, model, time, grids) -> None:
        """Start the pass over the run of ``model`` at the output ``time`` [s], with the
        grids ``{component id: xi}`` the blocks' fields are on (:func:`summary_grids`)."""
        from sdsm.assembly.nonlinear import NonlinearSystem
        from sdsm.case.schema import DISTRIBUTED

        if isinstance(model, NonlinearSystem):
            return  # planar bodies are summarized from the whole result (run_summary)
        case = self.case
        self.model = model
        self.time = np.asarray(time, dtype=float)
        self.grids = dict(grids)
        self.rows = 0
        self.begun = True
        nt = self.time.size
        self.ropes = [c.id for c in case.components if isinstance(c, DISTRIBUTED)
                      and not (c.type == "beam" and c.tension is None) and c.id in grids]
        self.lateral = [comp.id for comp, _ in model.components if comp.direction == "lateral"]
        self.car = car_id(case, {name for name, _, _ in model.bodies})
        # running extremes (value, time index, grid index); whole histories only for the
        # traction checks, which combine the end tensions of several ropes at each time
        self.sway = {r: _Peak(np.argmax) for r in self.lateral}
        self.sway_length: dict[str, float] = {}
        self.end_peaks = {r: {(end, pick): _Peak(pick) for end in ("start", "end")
                              for pick in (np.argmin, np.argmax)} for r in self.ropes}
        self.lowest = {r: _Peak(np.argmin) for r in self.ropes}
        self.highest = {r: _Peak(np.argmax) for r in self.ropes}
        self.acc: dict[str, _Peak] = {}
        traction = bool(case.results.traction)
        self.lengths = {r: np.empty(nt) for r in grids} if traction else {}
        self.rates = {r: np.empty(nt) for r in grids} if traction else {}
        self.ends = ({r: {"start": np.empty(nt), "end": np.empty(nt)} for r in self.ropes}
                     if traction else {})

    @property
    def complete(self) -> bool:
        """Whether every output time of the run has been given."""
        return self.begun and self.rows == self.time.size

    def update(self, start: int, coords, fields, bodies) -> None:
        """Rows ``start:start + rows`` of the run: ``coords`` ``(Q, Q', Q'')`` of every
        component (:meth:`~sdsm.solve.result.Result.coordinates`), ``fields`` per component
        on its grid (:meth:`~sdsm.solve.result.Result.fields`) and ``bodies`` the body motions
        (:meth:`~sdsm.solve.result.Result.bodies`) of those rows."""
        if not self.begun:
            return
        stop = start + coords[0].shape[0]
        rows = stop - start
        self.rows += rows
        for rope in self.lengths:
            self.lengths[rope][start:stop] = np.broadcast_to(fields[rope]["length"], (rows,))
            self.rates[rope][start:stop] = np.broadcast_to(fields[rope]["length_rate"], (rows,))
        for rope in self.lateral:
            w = np.asarray(fields[rope]["displacement"], dtype=float)
            u = _building_at_ends(self.case, self.model, rope, coords[0])
            if u is not None:
                xi = self.grids[rope][None, :]
                w = w - ((1.0 - xi) * u[0][:, None] + xi * u[1][:, None])
            peak = self.sway[rope]
            peak.update(start, np.abs(w))
            if start <= peak.k < stop:  # a new peak in this block: the length then
                length = np.broadcast_to(fields[rope]["length"], (rows,))
                self.sway_length[rope] = float(length[peak.k - start])
        for rope in self.ropes:
            p = np.asarray(fields[rope]["tension"], dtype=float)
            for (end, _), peak in self.end_peaks[rope].items():
                peak.update(start, p[:, 0 if end == "start" else -1])
            if self.ends:
                self.ends[rope]["start"][start:stop] = p[:, 0]
                self.ends[rope]["end"][start:stop] = p[:, -1]
            self.lowest[rope].update(start, p)
            self.highest[rope].update(start, p.max(axis=1))
        if self.car is not None:
            per = bodies[self.car]
            if "lateral" in per:
                self.acc.setdefault("lateral", _Peak(np.argmax)).update(
                    start, np.abs(per["lateral"]["acceleration"]))
            if "axial" in per:
                self.acc.setdefault("axial", _Peak(np.argmax)).update(start, np.abs(
                    per["axial"]["nominal_acceleration"] + per["axial"]["acceleration"]))

    def summary(self) -> RunSummary:
        """The summary of the run (module docstring), once every output time was given
        (:attr:`complete`)."""
        from sdsm.case.results import rope_limit
        from sdsm.post.safety import safety_factor

        if not self.begun or self.time.size == 0:
            return RunSummary()
        if not self.complete:
            raise ValueError(f"the summary has {self.rows} of the run's {self.time.size} "
                             "output times")
        case, time, grids = self.case, self.time, self.grids
        by_id = {c.id: c for c in case.components}
        lines = []
        for rope in self.lateral:
            peak = self.sway[rope]
            xi = float(grids[rope][peak.j])
            lines.append(SummaryLine(SWAY, peak.value, "m", float(time[peak.k]), rope,
                                     f"x = {xi * self.sway_length[rope]:.4g} m "
                                     f"(xi = {xi:g})"))
        for direction in ("lateral", "axial"):
            if direction in self.acc:
                peak = self.acc[direction]
                lines.append(SummaryLine(f"peak car acceleration, {direction}", peak.value,
                                         "m/s^2", float(time[peak.k]), self.car))
        for rope in self.ropes:
            for end in ("start", "end"):
                low = self.end_peaks[rope][end, np.argmin]
                high = self.end_peaks[rope][end, np.argmax]
                where = f"xi = {0 if end == 'start' else 1} ({end})"
                lines.append(SummaryLine("min end tension", low.value, "N",
                                         float(time[low.k]), rope, where))
                lines.append(SummaryLine("max end tension", high.value, "N",
                                         float(time[high.k]), rope, where))
            low = self.lowest[rope]
            lines.append(SummaryLine("min tension along the rope", low.value, "N",
                                     float(time[low.k]), rope, f"xi = {grids[rope][low.j]:g}",
                                     limit=0.0, bound=">=", check="compression"))
            comp = by_id[rope]
            highest = self.highest[rope]
            n = 1 if comp.rope_set is None else comp.rope_set.count
            if comp.rope_set is not None:
                lines.append(SummaryLine("max tension per rope", highest.value / n, "N",
                                         float(time[highest.k]), rope, f"{n} ropes"))
            limit = rope_limit(case, comp)
            if limit is not None:
                # the smallest factor is that of the largest tension (inf, at the first
                # time, when the rope is never in tension)
                sf = float(safety_factor(np.array([highest.value / n]), limit.per_rope)[0])
                k = highest.k if np.isfinite(sf) else 0
                required = limit.required_factor
                name = "min safety factor per rope" if comp.rope_set is not None \
                    else "min safety factor"
                lines.append(SummaryLine(name, sf, "1", float(time[k]), rope,
                                         limit=None if required is None else float(required),
                                         bound="" if required is None else ">=",
                                         check="" if required is None else "safety"))
        if case.results.traction:
            from sdsm.post.traction_results import traction_group

            for spec in case.results.traction:
                g = traction_group(case, spec, time, self.ends, self.rates,
                                   self.lengths).attr_dict()
                lines.append(SummaryLine("min traction margin", float(g["worst_margin"]), "1",
                                         float(g["worst_time"]), spec.sheave, limit=0.0,
                                         bound=">=", check="traction"))
        return RunSummary(tuple(lines))


def run_summary(result, case) -> RunSummary:
    """The :class:`RunSummary` of ``result``, a run of ``case`` (its ``output`` chooses the
    grids as for the result file), recovered in blocks of output times (:class:`SummaryPass`;
    :func:`sdsm.output.hdf5.write_result` gives the same summary from the blocks it writes)."""
    from sdsm.assembly.nonlinear import NonlinearSystem

    model = result.model
    if isinstance(model, NonlinearSystem):  # planar bodies: a summary of their own
        return _mechanism_summary(result) if np.asarray(result.time).size else RunSummary()
    grids = summary_grids(case, model)
    nt = np.asarray(result.time).size
    summary = SummaryPass(case)
    summary.begin(model, result.time, grids)
    width = sum(6 * g.size for g in grids.values()) + 3 * len(model.labels) + 1
    block = max(1, BLOCK_VALUES // width)
    with one_blas_thread(nt * width, BLOCK_VALUES), retained_heap(nt * width, BLOCK_VALUES):
        for start in range(0, nt, block):
            stop = min(nt, start + block)
            part = replace(result, time=result.time[start:stop], z=result.z[start:stop],
                           zdot=result.zdot[start:stop])
            coords = part.coordinates()
            bodies = part.bodies(coords) if summary.car is not None else {}
            summary.update(start, coords, part.fields(grids, coords), bodies)
    return summary.summary()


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


__all__ = ["BLOCK_VALUES", "RunSummary", "SummaryLine", "SummaryPass", "car_id", "end_anchors",
           "run_summary", "summary_grids"]
