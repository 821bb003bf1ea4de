"""Plausibility of a valid case: values far outside what elevators and hoists have.

A case can be valid (every value of the right type and sign, every reference resolved) and
still describe nothing real: a rope of 3600 kg/m, a car of 1.5 kg, a trip at 600 m/s. Such
values run and give plausible-looking output, so they are reported as warnings: the value, the
typical range and where the range comes from. The ranges (:data:`TYPICAL`) are deliberately
wide (beyond the extremes of practice, often by an order of magnitude) so that only nonsense,
a wrong unit or a slipped exponent, triggers them; a deliberate extreme case stays possible, and
``--strict`` (``sdsm validate``, ``sdsm run``) turns the warnings into errors.

Contradictions (a body named as the end mass of a rope it is not joined to) are errors, found
with the references (:func:`sdsm.case.schema.reference_errors`); warnings that need the model
(a stiff model under an explicit method) come from :mod:`sdsm.assembly.plausibility`, which
adds them to these: every warning of a case comes from
:func:`sdsm.assembly.plausibility.plausibility`.

>>> from sdsm.case import case_from_text
>>> doc = case_from_text('''
... name: light
... components:
...   - {type: string, id: hoist, length: 50, linear_density: 0.8,
...      tension: {type: gravity, end_mass: car}}
...   - {type: point_mass, id: car, mass: 1.5}
... interfaces:
...   - {type: fixed, point: hoist.start}
...   - {type: join, points: [hoist.end, car]}
... solver: {end_time: 1, output_step: 0.1}
... ''')
>>> for w in case_warnings(doc.case): print(w)  # doctest: +NORMALIZE_WHITESPACE +ELLIPSIS
components.car.mass: 1.5 kg is far below a typical mass of a car, counterweight or
conveyance (10-1e5 kg: cars of EN 81-20 passenger lifts weigh about 500-5000 kg ...)
"""
from __future__ import annotations

from dataclasses import dataclass, replace

from sdsm.case.locate import key_line
from sdsm.case.messages import error_of
from sdsm.case.schema import (
    DISTRIBUTED, Affine, Case, GravityTension, HarmonicProfile, Join, MotionExcitation,
    PointMass, RailExcitation, RigidBody, RodComponent, Spring, Support,
)
from sdsm.errors import CaseError, key_text
from sdsm.laws.specs import HarmonicLaw, JerkLimitedLaw, LinearLaw


@dataclass(frozen=True)
class CaseWarning:
    """One plausibility warning: the key path of the value (list items by ``id``, as
    :attr:`sdsm.errors.SdsmError.key`) and what is implausible about it."""

    key: tuple
    message: str

    def __str__(self) -> str:
        return f"{key_text(self.key)}: {self.message}"

    def located(self, doc) -> str:
        """The warning as ``file:line: key.path: message`` for a case read from a file (as
        errors read), the bare ``key.path: message`` otherwise."""
        path = getattr(doc, "path", None)
        if path is None:
            return str(self)
        line = key_line(doc, self.key)
        return f"{path}:{line}: {self}" if line else f"{path}: {self}"


def strict_error(doc, warnings) -> CaseError | None:
    """The :class:`~sdsm.errors.CaseError` (exit 2) that ``--strict`` makes of ``warnings``
    (one message each, located in the case file), or ``None`` when there are none."""
    if not warnings:
        return None
    return error_of([f"{w.located(doc)} (--strict: warnings are errors)" for w in warnings],
                    CaseError)


@dataclass(frozen=True)
class Typical:
    """The typical range of a quantity (``None``: no bound on that side) and its source."""

    quantity: str
    unit: str
    low: float | None
    high: float | None
    source: str

    def check(self, key: tuple, value: float) -> CaseWarning | None:
        """A warning when ``|value|`` is outside the range, else ``None``."""
        size = abs(value)
        if self.low is not None and size < self.low:
            side = "below"
        elif self.high is not None and size > self.high:
            side = "above"
        else:
            return None
        return CaseWarning(key, f"{short_number(value)} {self.unit} is far {side} a typical "
                                f"{self.quantity} ({self.range_text()}: {self.source})")

    def range_text(self) -> str:
        if self.low is None:
            return f"up to {short_number(self.high)} {self.unit}"
        if self.high is None:
            return f"at least {short_number(self.low)} {self.unit}"
        return f"{short_number(self.low)}-{short_number(self.high)} {self.unit}"


def short_number(value: float) -> str:
    """``1.5``, ``3600``, ``1e5``, ``2.5e-3``: short, exponents without ``+`` and zeros."""
    text = f"{value:.4g}"
    if "e" not in text and abs(value) >= 1e5:
        text = f"{value:.4e}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        if "." in mantissa:
            mantissa = mantissa.rstrip("0").rstrip(".")
        text = f"{mantissa}e{int(exponent)}"
    return text


def _given(comp, base: tuple, key: str) -> tuple[tuple, float]:
    """``(key path, value)`` of the value the case gives for ``key``: the total, or for a rope
    set the per-rope value (the typical ranges hold for one rope as for a set)."""
    if comp.rope_set is None:
        return base + (key,), getattr(comp, key)
    return base + ("rope_set", f"{key}_per_rope"), getattr(comp.rope_set, f"{key}_per_rope")


TYPICAL = {
    "linear_density": Typical(
        "linear density of a rope or of a set of ropes", "kg/m", 0.05, 200.0,
        "steel wire ropes of 6-60 mm weigh about 0.13-15 kg/m each in manufacturers' "
        "catalogues, coated belts from 0.1 kg/m, and a set lumped into one component has up "
        "to about ten ropes"),
    "axial_stiffness": Typical(
        "axial stiffness EA of a rope or of a set of ropes", "N", 1e5, 5e9,
        "steel wire ropes of 6-60 mm have EA of about 2e6-2e8 N each (metallic area times a "
        "rope modulus of about 1e11 Pa, manufacturers' catalogues), up to about ten in a set"),
    "mass": Typical(
        "mass of a car, counterweight or conveyance", "kg", 10.0, 1e5,
        "cars of EN 81-20 passenger lifts weigh about 500-5000 kg with their rated load, "
        "tension weights from tens of kg, loaded mine skips up to tens of tonnes"),
    "speed": Typical(
        "rated speed", "m/s", None, 25.0,
        "EN 81-20 passenger lifts run at up to a few m/s, the fastest high-rise lifts at "
        "about 20 m/s, mine hoists at up to about 20 m/s"),
    "acceleration": Typical(
        "acceleration", "m/s^2", None, 10.0,
        "lifts accelerate at about 0.5-1.5 m/s^2 in service; safety gear stops a car at "
        "0.2-1 g (EN 81-20)"),
    "sway": Typical(
        "building sway amplitude", "m", None, 2.0,
        "the tops of the tallest buildings sway by up to about 1 m in storms"),
    "rail_irregularity": Typical(
        "guide rail irregularity amplitude", "m", None, 0.05,
        "installed guide rails deviate from straight by millimetres"),
    "guide_shoe_stiffness": Typical(
        "guide shoe (lateral spring) stiffness", "N/m", 1e3, 1e9,
        "roller and sliding guide shoes of lifts have about 1e4-1e7 N/m in the ride-quality "
        "literature"),
    "gravity": Typical(
        "gravitational acceleration", "m/s^2", 9.7, 9.9,
        "9.78-9.83 m/s^2 at the Earth's surface; 0 leaves gravity out"),
}
"""The typical ranges the magnitude warnings use, by quantity."""


def case_warnings(case: Case) -> tuple[CaseWarning, ...]:
    """The warnings of ``case`` alone: values far outside the ranges of :data:`TYPICAL` (rope
    densities and stiffnesses, the masses of bodies (a light one only when a rope carries
    it), lateral spring stiffnesses, the speed and acceleration of position laws, the
    amplitude of support motions and rail profiles, gravity), then the supports attached to
    nothing (:func:`unused_warnings`)."""
    out: list[CaseWarning | None] = []
    if case.gravity != 0.0:
        out.append(TYPICAL["gravity"].check(("gravity",), case.gravity))
    positions, sways = _position_laws(case)
    hung = _on_ropes(case)
    for name, spec in case.laws.items():
        base = ("laws", name)
        if name in positions and isinstance(spec, JerkLimitedLaw):
            out.append(TYPICAL["speed"].check(base + ("max_speed",), spec.max_speed))
            out.append(TYPICAL["acceleration"].check(base + ("max_acceleration",),
                                                     spec.max_acceleration))
        elif name in positions and isinstance(spec, LinearLaw):
            out.append(TYPICAL["speed"].check(base + ("speed",), spec.speed))
        if name in sways and isinstance(spec, HarmonicLaw):
            out.append(TYPICAL["sway"].check(base + ("amplitude",), spec.amplitude * sways[name]))
    for comp in case.components:
        base = ("components", comp.id)
        if isinstance(comp, DISTRIBUTED):
            out.append(TYPICAL["linear_density"].check(*_given(comp, base, "linear_density")))
        if isinstance(comp, RodComponent):
            out.append(TYPICAL["axial_stiffness"].check(*_given(comp, base, "axial_stiffness")))
        elif isinstance(comp, (PointMass, RigidBody)):
            # only a body on a rope is a car, counterweight or conveyance; any other (a hitch,
            # a free test mass) may be light
            typical = TYPICAL["mass"] if comp.id in hung else replace(TYPICAL["mass"], low=None)
            out.append(typical.check(base + ("mass",), comp.mass))
        elif isinstance(comp, Spring) and comp.direction == "lateral":
            out.append(TYPICAL["guide_shoe_stiffness"].check(base + ("stiffness",),
                                                             comp.stiffness))
    for i, exc in enumerate(case.excitations):
        if isinstance(exc, RailExcitation) and isinstance(exc.profile, HarmonicProfile):
            out.append(TYPICAL["rail_irregularity"].check(
                ("excitations", i, "profile", "amplitude"), exc.profile.amplitude))
    out.extend(unused_warnings(case))
    return tuple(w for w in out if w is not None)


def unused_warnings(case: Case) -> tuple[CaseWarning, ...]:
    """A support that no interface, spring, damper or actuator names: it has no effect (a
    body with nothing attached is an error of the build, a sheave's too)."""
    named = {ref.partition(".")[0] for ref in _point_refs(case)}
    out = []
    for comp in case.components:
        if isinstance(comp, Support) and comp.id not in named:
            moved = any(isinstance(e, (MotionExcitation, RailExcitation)) and e.support == comp.id
                        for e in case.excitations)
            out.append(CaseWarning(("components", comp.id), (
                f"support '{comp.id}' is attached to nothing (no interface, spring, damper or "
                "actuator names it)" + (", so its prescribed motion moves nothing" if moved
                                         else "") + ": it has no effect")))
    return tuple(out)


def _on_ropes(case: Case) -> set[str]:
    """The ids of the bodies a rope carries: named as a gravity tension's end mass, or joined
    to the end of a distributed component."""
    ropes = {c.id for c in case.components if isinstance(c, DISTRIBUTED)}
    out = {t.end_mass for c in case.components
           if isinstance(t := getattr(c, "tension", None), GravityTension)
           and isinstance(t.end_mass, str)}
    for itf in case.interfaces:
        if isinstance(itf, Join):
            names = [ref.partition(".")[0] for ref in itf.points]
            if any(n in ropes for n in names):
                out.update(n for n in names if n not in ropes)
    return out


def _point_refs(case: Case):
    for itf in case.interfaces:
        yield from getattr(itf, "points", None) or (itf.point,)
        if getattr(itf, "body", None):
            yield itf.body
    for comp in case.components:
        yield from (e for e in getattr(comp, "ends", ()) if e != "ground")
    for act in case.actuators:
        yield act.point
        if act.reaction is not None:
            yield act.reaction


def _position_laws(case: Case) -> tuple[set[str], dict[str, float]]:
    """The names of the laws used as positions [m] (lengths, material positions, rail
    positions, support motions), and of those moving a support with the largest ``|scale|``
    each is used with there."""
    positions: set[str] = set()
    sways: dict[str, float] = {}

    def terms(signal):
        if isinstance(signal, str):
            return ((signal, 1.0),)
        if isinstance(signal, Affine):
            return tuple((t.law, t.scale) for t in signal.terms)
        return ()

    for comp in case.components:
        if isinstance(comp, DISTRIBUTED):
            positions.update(name for name, _ in terms(comp.length))
            positions.update(name for name, _ in terms(comp.material_speed))
    for exc in case.excitations:
        if isinstance(exc, RailExcitation):
            positions.update(name for name, _ in terms(exc.position))
        elif isinstance(exc, MotionExcitation):
            for name, scale in terms(exc.displacement):
                positions.add(name)
                sways[name] = max(sways.get(name, 0.0), abs(scale))
    return positions, sways
