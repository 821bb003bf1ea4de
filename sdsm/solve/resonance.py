"""The resonance map: the modes of a travelling system followed through the trip by their shape,
labelled, and where their frequencies meet the excitation frequencies (``sdsm modes --along
T0:T1:N --excite F``).

Tracking by shape
    At every time of the map the modes come from :func:`sdsm.solve.modal.modes`, ascending in
    frequency. Sorting mixes two modes whose frequencies cross (a rope mode falling past the car
    on its guides as the rope pays out): the second frequency of one time is then not the same
    mode as the second of the next. The tracks are the lowest ``count`` oscillating modes at
    the first time; at each next time every track takes the mode whose shape is closest to the
    track's shape at the time before, by the mass-weighted modal assurance criterion

        MAC(a, b) = |a^H M b|^2 / ((a^H M a) (b^H M b)),

    ``a``, ``b`` the shapes in the independent coordinates ``z`` and ``M`` the mean of the mass
    matrices at the two times (positive definite; the shapes of the sine bases are functions of
    ``xi = x / l``, so neighbouring times compare like with like). MAC is 1 for the same shape
    (any scale and phase: complex shapes of the transport terms too) and 0 for M-orthogonal
    shapes. Overdamped modes (a real ``lambda``, ``omega = 0``: the transport terms or strong
    damping can make some) do not oscillate, so no excitation frequency meets them: they are
    left out of the tracks. The candidates are the lowest ``count + extra`` oscillating modes
    of the next time (a mode rising out of the lowest ``count`` is still found) and the tracks
    take distinct candidates maximising the sum of their MACs: a linear assignment, solved by
    the Hungarian method of ``scipy.optimize.linear_sum_assignment``. The MAC of each track
    between neighbours is kept: a low one (below :data:`MAC_WARNING`) says the times are too far
    apart for the shapes to be followed (refine ``N``), or two close modes exchange their shapes
    there (a veering).

Labels
    A mode is named by where its kinetic energy lies. With the mode shape ``Q = T z`` in every
    component's coordinates, a distributed component ``c`` holds ``E_c = Re(Q_c^H M_c Q_c)``
    (``M_c`` its own mass matrix at the time, ``rho l int N N^T dxi`` for a string or rod) and
    the coordinates of the bodies (every coordinate in no distributed component) the rest, split
    by the body mass ``D`` recovered from the reduced mass matrix,
    ``T_B^T D T_B = M - sum_c T_c^T M_c T_c`` (``D = pinv(T_B)^T (...) pinv(T_B)``: exact for
    bodies whose coordinates are independent, a minimum-norm split for rigidly joined ones). The
    shares are normalised to sum to 1. The largest share names the mode: a distributed
    component as ``<id> n=<order>`` with the order the number of half-waves of the displacement
    about the chord between its ends (a car at the end that moves against the rope makes no
    extra node; a complex shape, a travelling wave, turned first to the phase of its largest
    real part, its standing part) on 201 points of ``xi`` (sign changes + 1, values below 1e-3
    of the largest ignored), a body coordinate as ``<body> <direction>`` (``car lateral``,
    ``car rotation``).

Position and lengths
    Next to each time the map gives the length ``l(t)`` [m] of every distributed component and a
    position [m]: the nominal downward position of the first body with a nominal (axial) motion
    (the car hung on rods), else the length of the first distributed component whose length
    changes over the map (the depth of its far end below its start: where a car hangs on it),
    else of the first one. ``position_name`` says which.

Crossings
    For an excitation frequency ``f`` [Hz] and a relative half-width ``b`` of its band
    ``[f (1 - b), f (1 + b)]``, a track's frequency, linear between neighbouring times, is in
    the band over intervals. Each time in an interval where the track's frequency equals ``f``
    is a crossing row (``kind='crossing'``, linear interpolation between the two neighbouring
    times); an interval where it stays on one side of ``f`` is one row at the sample closest
    to ``f`` (``kind='band'``). A row has the times the track enters and leaves the band and
    the position and lengths at its time (linear interpolation too).
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

from sdsm.assembly.model import Model
from sdsm.errors import BuildError, InputError

MAC_WARNING = 0.8
"""MAC between neighbouring times below which a track is uncertain (the times too sparse)."""

DEFAULT_BAND = 0.05
"""Default relative half-width of an excitation band (``--band``): +-5 % of the frequency."""

ORDER_POINTS = 201
"""Points of ``xi`` on which the half-waves of a distributed component's mode are counted."""


@dataclass(frozen=True)
class ResonanceMap:
    """The tracked modes at ``times`` (see the module). Arrays ``(nt, count)`` have column
    ``k`` for track ``k`` (the ``k``-th lowest mode at the first time)."""

    times: np.ndarray
    omega: np.ndarray
    """Tracked natural circular frequencies [rad/s]."""
    damping_ratio: np.ndarray
    """Damping ratio of each tracked mode [-]."""
    mac: np.ndarray
    """``(nt - 1, count)``: MAC of each track between times ``i`` and ``i + 1`` [-]."""
    labels: np.ndarray
    """``(nt, count)`` str: the label of each tracked mode at each time."""
    shares: np.ndarray
    """``(nt, count, len(share_names))``: kinetic-energy shares [-] (sum 1 over the last axis)."""
    share_names: tuple[str, ...]
    """The energy holders: distributed component ids, then ``<body>.<direction>``."""
    position: np.ndarray
    """``(nt,)`` position [m] (module: Position and lengths)."""
    position_name: str
    lengths: np.ndarray
    """``(nt, n_components)`` length of every distributed component [m]."""
    length_names: tuple[str, ...]
    transport: str = "full"
    ascending: np.ndarray | None = None
    """``(nt, count)``: the lowest ``count`` circular frequencies of each time, ascending (the
    sorted map, :func:`sdsm.solve.modal.frequency_map`) [rad/s]."""

    @property
    def frequency(self) -> np.ndarray:
        return self.omega / (2.0 * np.pi)

    @property
    def track_labels(self) -> tuple[str, ...]:
        """The label each track has most often along the map (ties: the earliest)."""
        out = []
        for column in self.labels.T:
            counts = Counter(column.tolist())
            best = max(counts.values())
            out.append(next(str(v) for v in column if counts[v] == best))
        return tuple(out)

    @property
    def changing(self) -> bool:
        """Whether some length changes over the map (by more than 1e-9 of the longest)."""
        if self.lengths.size == 0:
            return False
        spread = self.lengths.max(axis=0) - self.lengths.min(axis=0)
        return bool(np.any(spread > 1e-9 * max(np.abs(self.lengths).max(), 1e-300)))


@dataclass(frozen=True)
class Crossing:
    """A tracked mode in an excitation band (see the module)."""

    excitation: float
    """The excitation frequency [Hz]."""
    source: str
    """Where the frequency comes from: ``--excite`` or ``laws.<name>``."""
    band: tuple[float, float]
    """The band [Hz]."""
    track: int
    """Track index (0-based)."""
    label: str
    """The track's label at the time nearest ``time`` of the map."""
    kind: str
    """``crossing`` (the frequency passes the excitation) or ``band`` (only enters the band)."""
    time: float
    """[s]"""
    enter: float
    """Time the track enters the band (the map's first time if it starts inside) [s]."""
    leave: float
    """Time it leaves the band (the map's last time if it ends inside) [s]."""
    position: float
    """[m] at ``time``"""
    lengths: tuple[float, ...]
    """[m] at ``time``, as ``ResonanceMap.length_names``"""
    frequency: float
    """The track's frequency at ``time`` [Hz] (``excitation`` for a crossing)."""


def resonance_map(model: Model, times, count: int | None = None, transport: str = "full",
                  extra: int | None = None) -> ResonanceMap:
    """The lowest ``count`` oscillating modes of ``model`` at the first of ``times`` tracked by
    shape through the others and labelled (see the module); ``extra`` candidate modes beyond
    ``count`` at each time (default ``count``, within the model's size). Raises as
    :func:`sdsm.solve.modal.modes` does, and :class:`BuildError` where fewer than ``count``
    modes oscillate."""
    import scipy.optimize

    from sdsm.solve.modal import modes

    times = np.atleast_1d(np.asarray(times, dtype=float))
    count = count or model.meta.modes.count
    count = min(count, model.n)
    pool = min(model.n, count + (count if extra is None else extra))
    T = model.reduction.T
    holders = _holders(model)
    nt = times.size
    omega = np.zeros((nt, count))
    ascending = np.zeros((nt, count))
    zeta = np.zeros((nt, count))
    mac = np.ones((max(nt - 1, 0), count))
    labels = np.empty((nt, count), dtype=object)
    shares = np.zeros((nt, count, len(holders.names)))
    previous = M_previous = None
    for i, t in enumerate(times):
        m = modes(model, at=float(t), count=model.n, transport=transport)
        ascending[i] = m.omega[:count]
        swinging = np.flatnonzero(m.omega > 0.0)[:pool]  # no overdamped modes (module)
        if swinging.size < count:
            raise BuildError(f"resonance map at t = {float(t):g} s: {swinging.size} of the "
                             f"modes oscillate (the others are overdamped), {count} asked "
                             "for; ask fewer modes (--count)")
        M = model.matrices(float(t), frozen=True)[0]
        M = 0.5 * (M + M.T)
        z = T.T @ m.shapes[swinging].T  # T is orthonormal: z = T^T Q
        if previous is None:
            pick = np.arange(count)
        else:
            W = 0.5 * (M + M_previous)
            values = _mac(previous, z, W)
            rows, pick = scipy.optimize.linear_sum_assignment(values, maximize=True)
            pick = pick[np.argsort(rows)]
            mac[i - 1] = values[np.arange(count), pick]
        pick = swinging[pick]
        omega[i] = m.omega[pick]
        zeta[i] = m.damping_ratio[pick]
        for k, j in enumerate(pick):
            labels[i, k], shares[i, k] = holders.label(model, float(t), m.shapes[j], M)
        previous, M_previous = T.T @ m.shapes[pick].T, M
    lengths = np.array([[comp.length.evaluate(float(t))[0] for comp, _ in model.components]
                        for t in times]).reshape(nt, len(model.components))
    names = tuple(comp.id for comp, _ in model.components)
    position, position_name = _position(model, times, lengths, names)
    return ResonanceMap(times=times, omega=omega, damping_ratio=zeta, mac=mac,
                        labels=labels.astype(str), shares=shares, share_names=holders.names,
                        position=position, position_name=position_name, lengths=lengths,
                        length_names=names, transport=transport, ascending=ascending)


def energy_shares(model: Model, t: float, shapes) -> tuple[tuple[str, ...], np.ndarray,
                                                              tuple[str, ...]]:
    """Where the kinetic energy of each mode shape lies at ``t`` (module: Labels): the holder
    names (distributed component ids, then ``<body>.<direction>``), the shares ``(count,
    holders)`` [-] (each row sums to 1) and each mode's label (``hoist n=2``, ``car lateral``).
    ``shapes`` ``(count, n_Q)`` in every component's coordinates, as ``Modes.shapes``."""
    holders = _holders(model)
    M = model.matrices(float(t), frozen=True)[0]
    M = 0.5 * (M + M.T)
    rows = [holders.label(model, float(t), shape, M) for shape in np.atleast_2d(shapes)]
    shares = np.array([share for _, share in rows], dtype=float).reshape(
        len(rows), len(holders.names))
    return holders.names, shares, tuple(label for label, _ in rows)


def lengths_change(model: Model, times) -> bool:
    """Whether the length of some distributed component changes over ``times`` (by more than
    1e-9 of the longest): what a resonance map needs."""
    times = np.atleast_1d(np.asarray(times, dtype=float))
    if not model.components:
        return False
    lengths = np.array([comp.length.evaluate(times)[0] * np.ones(times.shape)
                        for comp, _ in model.components])
    spread = lengths.max(axis=1) - lengths.min(axis=1)
    return bool(np.any(spread > 1e-9 * max(np.abs(lengths).max(), 1e-300)))


def _mac(a: np.ndarray, b: np.ndarray, M: np.ndarray) -> np.ndarray:
    """``MAC[i, j]`` between the columns ``a[:, i]`` and ``b[:, j]`` weighted by ``M``."""
    cross = a.conj().T @ M @ b
    na = np.einsum("ik,ij,jk->k", a.conj(), M, a).real
    nb = np.einsum("ik,ij,jk->k", b.conj(), M, b).real
    return np.abs(cross) ** 2 / np.outer(na, nb)


@dataclass(frozen=True)
class _Holders:
    """Who holds a mode's kinetic energy: the distributed components, then the coordinates of
    the bodies (every coordinate outside them that the independent coordinates move)."""

    names: tuple[str, ...]
    body_rows: np.ndarray
    body_pinv: np.ndarray

    def label(self, model: Model, t: float, shape: np.ndarray, M: np.ndarray):
        T = model.reduction.T
        energy, rest = [], M.copy()
        for comp, sl in model.components:
            Mc = _component_mass(comp, t)
            Tc = T[sl]
            rest -= Tc.T @ Mc @ Tc
            q = shape[sl]
            energy.append(float(np.real(q.conj() @ Mc @ q)))
        for plate, sl in model.plates:
            Mc = plate.mass
            Tc = T[sl]
            rest -= Tc.T @ Mc @ Tc
            q = shape[sl]
            energy.append(float(np.real(q.conj() @ Mc @ q)))
        if self.body_rows.size:
            P = self.body_pinv
            D = P.T @ rest @ P
            qb = shape[self.body_rows]
            energy.extend(np.real(qb.conj() * (D @ qb)).tolist())
        share = np.clip(np.array(energy, dtype=float), 0.0, None)
        share = share / max(share.sum(), 1e-300)
        top = int(np.argmax(share))
        if top < len(model.components):
            comp, sl = model.components[top]
            return f"{comp.id} n={_half_waves(comp, shape[sl])}", share
        if top < len(model.components) + len(model.plates):
            plate, sl = model.plates[top - len(model.components)]
            m, n = _plate_half_waves(plate, shape[sl])
            return f"{plate.id} m={m},n={n}", share
        return self.names[top].replace(".", " ", 1), share


def _holders(model: Model) -> _Holders:
    inside = np.zeros(len(model.labels), dtype=bool)
    for _, sl in model.components + model.plates:
        inside[sl] = True
    T = np.abs(model.reduction.T)
    moved = T.max(axis=1) > 1e-12 * max(T.max(), 1e-300)
    rows = np.flatnonzero(~inside & moved)
    names = (tuple(comp.id for comp, _ in model.components + model.plates)
             + tuple(model.labels[r] for r in rows))
    return _Holders(names, rows, np.linalg.pinv(model.reduction.T[rows]))


def _component_mass(comp, t: float) -> np.ndarray:
    """The mass matrix of one distributed component at ``t``: its mass coefficients times its
    dimensionless mass blocks (:meth:`sdsm.components.distributed.Distributed.blocks`)."""
    blocks = comp.blocks()[0]
    cM = comp.coefficients(float(t), frozen=True)[: len(blocks)]  # cM + cG + cK + cF
    return sum(c * B for c, B in zip(cM, blocks))


def _half_waves(comp, q: np.ndarray) -> int:
    """Half-waves of the displacement of a distributed component's mode (module: Labels)."""
    xi = np.linspace(0.0, 1.0, ORDER_POINTS)
    w = comp.basis.evaluate(xi) @ q
    if np.iscomplexobj(w):  # the phase with the largest real part: the mode's standing part
        w = (w * np.exp(-0.5j * np.angle(np.sum(w * w)))).real
    w = w - (w[0] * (1.0 - xi) + w[-1] * xi)  # about the chord: ends that move do not count
    w = w[np.abs(w) > 1e-3 * max(np.abs(w).max(), 1e-300)]
    return int(np.count_nonzero(np.diff(np.sign(w)) != 0)) + 1


def _plate_half_waves(plate, c: np.ndarray) -> tuple[int, int]:
    """Half-waves of a plate mode along x and y: sign changes of ``w`` along the grid lines
    through its largest value (module: Labels)."""
    x = np.linspace(0.0, plate.a, ORDER_POINTS)
    y = np.linspace(0.0, plate.b, ORDER_POINTS)
    w = plate.derivative(c, x, y)
    if np.iscomplexobj(w):
        w = (w * np.exp(-0.5j * np.angle(np.sum(w * w)))).real
    i, j = np.unravel_index(int(np.argmax(np.abs(w))), w.shape)
    out = []
    for line in (w[:, j], w[i, :]):
        line = line[np.abs(line) > 1e-3 * max(np.abs(line).max(), 1e-300)]
        out.append(int(np.count_nonzero(np.diff(np.sign(line)) != 0)) + 1)
    return out[0], out[1]


def _position(model: Model, times, lengths, names) -> tuple[np.ndarray, str]:
    for body, _, nominal in model.bodies:
        if nominal is not None:
            return np.asarray(nominal.evaluate(times)[0], dtype=float).reshape(times.shape), \
                f"{body} nominal position"
    if not names:
        return np.zeros(times.shape), "none"
    spread = lengths.max(axis=0) - lengths.min(axis=0)
    k = int(np.argmax(spread > 1e-9 * max(np.abs(lengths).max(), 1e-300)))
    return lengths[:, k].copy(), f"{names[k]} length"


# --------------------------------------------------------------------------- crossings
def excitations(case, given=()) -> list[tuple[float, str]]:
    """``(frequency [Hz], source)``: the values of ``given`` (``--excite``), where the word
    ``laws`` stands for every harmonic law of the case (``laws.<name>``). Raises
    :class:`InputError` naming ``--excite`` for a value that is not a positive frequency or
    ``laws`` in a case without a harmonic law. ``case``: a validated case or its document."""
    case = getattr(case, "case", case)
    out = []
    for text in given:
        if str(text).strip() == "laws":
            found = [(float(spec.frequency), f"laws.{name}")
                     for name, spec in (case.laws or {}).items()
                     if getattr(spec, "type", "") == "harmonic"]
            if not found:
                raise InputError("--excite laws: the case has no harmonic law (give the "
                                 "frequency in Hz, e.g. --excite 0.12)")
            out.extend(found)
            continue
        try:
            value = float(text)
        except ValueError:
            raise InputError(f"--excite {text}: expected a frequency in Hz (e.g. 0.12) or "
                             "'laws' (the case's harmonic laws)") from None
        if not (np.isfinite(value) and value > 0.0):
            raise InputError(f"--excite {text}: an excitation frequency must be positive and "
                             "finite [Hz]")
        out.append((value, "--excite"))
    return out


def check_band(band: float) -> float:
    """``band`` if it is a positive relative half-width below 1, else :class:`InputError`
    naming ``--band``."""
    if not (np.isfinite(band) and 0.0 < band < 1.0):
        raise InputError(f"--band {band:g}: the excitation band must be positive and below 1 "
                         "(a relative half-width: 0.05 for +-5 % of the frequency)")
    return float(band)


def crossings(rmap: ResonanceMap, excite, band: float = DEFAULT_BAND) -> list[Crossing]:
    """Every interval a tracked mode spends in an excitation band (see the module), ordered
    by time; ``excite`` as :func:`excitations` returns it."""
    check_band(band)
    t, hz = rmap.times, rmap.frequency
    out = []
    for f, source in excite:
        lo, hi = f * (1.0 - band), f * (1.0 + band)
        for k in range(hz.shape[1]):
            for enter, leave, i0, i1 in _intervals(t, hz[:, k], lo, hi):
                found = [(when, "crossing") for when in _crossings_in(t, hz[:, k], f, enter,
                                                                       leave)]
                if not found:  # the first sample closest to f (to round-off)
                    if i1 >= i0:
                        gap = np.abs(hz[i0:i1 + 1, k] - f)
                        j = i0 + int(np.flatnonzero(gap <= gap.min() + 1e-12 * f)[0])
                    else:
                        j = int(np.argmin(np.abs(t - 0.5 * (enter + leave))))
                    found = [(float(t[j]), "band")]
                for when, kind in found:
                    out.append(Crossing(
                        excitation=f, source=source, band=(lo, hi), track=k,
                        label=str(rmap.labels[int(np.argmin(np.abs(t - when))), k]),
                        kind=kind, time=when, enter=float(enter), leave=float(leave),
                        position=float(np.interp(when, t, rmap.position)),
                        lengths=tuple(float(np.interp(when, t, col)) for col in rmap.lengths.T),
                        frequency=float(np.interp(when, t, hz[:, k]))))
    out.sort(key=lambda c: (c.time, c.excitation, c.track))
    return out


def _intervals(t, y, lo, hi):
    """``(enter, leave, first, last)``: the intervals where the piecewise-linear ``y(t)`` lies
    in ``[lo, hi]``, with the indices of the samples inside (``first > last``: none)."""
    inside = (y >= lo) & (y <= hi)
    out, start, first = [], None, None
    for i in range(t.size):
        if inside[i] and start is None:
            start = t[0] if i == 0 else _edge(t, y, i - 1, lo, hi)
            first = i
        elif not inside[i] and start is None and i > 0 and _passes(y[i - 1], y[i], lo, hi):
            a, b = _edge(t, y, i - 1, lo, hi), _edge_back(t, y, i - 1, lo, hi)
            out.append((min(a, b), max(a, b), i, i - 1))  # through the band within one step
        elif not inside[i] and start is not None:
            out.append((start, _edge(t, y, i - 1, lo, hi), first, i - 1))
            start = None
    if start is not None:
        out.append((start, float(t[-1]), first, t.size - 1))
    return out


def _passes(a, b, lo, hi) -> bool:
    return (a < lo and b > hi) or (a > hi and b < lo)


def _edge(t, y, i, lo, hi) -> float:
    """The time in ``[t_i, t_i+1]`` where the segment meets the band edge it crosses first
    going forward."""
    a, b = y[i], y[i + 1]
    inside_a = lo <= a <= hi
    if inside_a:  # leaving
        level = hi if b > hi else lo
    else:  # entering
        level = lo if a < lo else hi
    return float(t[i] + (level - a) / (b - a) * (t[i + 1] - t[i]))


def _edge_back(t, y, i, lo, hi) -> float:
    a, b = y[i], y[i + 1]
    level = hi if b > hi else lo
    return float(t[i] + (level - a) / (b - a) * (t[i + 1] - t[i]))


def _crossings_in(t, y, f, enter, leave) -> list[float]:
    """Every time in ``[enter, leave]`` where the piecewise-linear ``y`` passes ``f`` (or
    touches it at a sample)."""
    out = []
    for i in range(t.size - 1):
        if t[i + 1] < enter or t[i] > leave:
            continue
        a, b = y[i] - f, y[i + 1] - f
        if a == 0.0:
            when = float(t[i])
        elif a * b < 0.0:
            when = float(t[i] + a / (a - b) * (t[i + 1] - t[i]))
        else:
            continue
        if enter <= when <= leave and (not out or when > out[-1]):
            out.append(when)
    if y[-1] == f and enter <= t[-1] <= leave and (not out or t[-1] > out[-1]):
        out.append(float(t[-1]))
    return out


__all__ = ["DEFAULT_BAND", "MAC_WARNING", "Crossing", "ResonanceMap", "check_band",
           "crossings", "excitations", "lengths_change", "resonance_map"]
