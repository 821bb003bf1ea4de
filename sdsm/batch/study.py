"""Study files: a base case, parameters to vary and the scalar metrics to compute.

A study is one YAML document::

    base: ../hanging_rope_lateral.yaml      # the case, relative to the study file
    seed: 1                                 # for random and latin_hypercube values
    combine: grid                           # grid (every combination) or zip (row by row)
    parameters:
      - path: components.car.mass           # a key path as in --set
        values: [1500, 2000, 2500]
      - path: components.hoist.linear_density
        values: {linspace: [2.0, 3.0, 3]}
    metrics:
      - {name: car_max, quantity: bodies.car.lateral.displacement, reduce: max_abs}
      - {name: top_tension, quantity: components.hoist.tension, at: 0.0, reduce: max}
      - {name: f1, quantity: first_frequency}

:func:`load_study` reads and validates it (one-line messages ``<file>:<line>: <key.path>: ...``
as for case files), :func:`expand` turns it into ``(index, overrides)`` and :func:`plan_study`
validates every case before anything runs (an invalid combination is reported with its index).
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Optional, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from pydantic_core import PydanticCustomError

from sdsm.case.loader import MAX_CASE_BYTES, CaseDocument, case_variants
from sdsm.case.messages import error_of, validation_messages
from sdsm.case.yamlio import dump_yaml, format_key_path, item_id, parse_yaml
from sdsm.errors import CaseError, SdsmError
from sdsm.laws.files import read_regular

STUDY_SCHEMA_ID = "urn:sdsm:study-schema:v1"
JSON_SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"
MAX_CASES = 100_000
"""Most cases one study may expand to."""

RESERVED_COLUMNS = ("index", "status", "exit_code", "error")
"""Columns of the summary table beside the parameters and metrics."""

BODY_FIELDS = ("displacement", "velocity", "acceleration", "nominal_position",
               "nominal_velocity", "nominal_acceleration")
COMPONENT_FIELDS = ("displacement", "velocity", "slope", "tension", "bending_moment",
                    "shear_force", "rotation", "length", "length_rate", "material_speed", "x",
                    "tension_min", "tension_max", "safety_factor")
SERIES_FIELDS = ("length", "length_rate", "material_speed", "tension_min", "tension_max",
                 "safety_factor")
ENGINEERING = ("traction_margin", "traction_lost", "min_safety_factor", "min_tension",
               "max_tension", "compression", "stalled_margin")
"""Engineering scalars (``sdsm.post.evaluate.SCALARS``), alone or as ``<name>.<id>``."""
RIDE_MEASURES = ("max_acceleration", "max_deceleration", "a95_acceleration",
                 "a95_deceleration", "max_jerk", "max_peak_to_peak.axial",
                 "max_peak_to_peak.lateral", "a95_peak_to_peak.axial",
                 "a95_peak_to_peak.lateral")
"""Ride-quality scalars, ``ride.<measure>``."""
_ID = r"[A-Za-z_][A-Za-z0-9_\-]*"
NAME_PATTERN = re.compile(r"[A-Za-z0-9._-]{1,64}", re.ASCII)
"""A study name (it goes into job names and file names): 1 to 64 letters, digits, '.', '_', '-'."""


def is_engineering(quantity: str) -> bool:
    """Whether a metric quantity is an engineering or ride scalar (no reduction)."""
    return quantity.split(".")[0] in ENGINEERING + ("ride",)
"""Component quantities that are time series only (no grid axis): ``at`` must be null."""


class StudyError(CaseError):
    """The study file is invalid, or a case it expands to is (exit code 2).

    :attr:`errors` lists every message (one per problem, per case for invalid cases).
    """


def _error(messages: list[str]) -> StudyError:
    return error_of(messages, StudyError)


# --------------------------------------------------------------------------- the model
class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Linspace(_Model):
    """Evenly spaced values from a to b inclusive (numpy.linspace)."""

    linspace: tuple[float, float, int] = Field(
        description="[a, b, n]: first value, last value (in the parameter's units) and the "
        "number of values n >= 1.")


class Logspace(_Model):
    """Values evenly spaced on a log scale from a to b inclusive (numpy.geomspace)."""

    logspace: tuple[float, float, int] = Field(
        description="[a, b, n]: first and last value (> 0, in the parameter's units; the values "
        "themselves, not their exponents) and the number of values n >= 1.")


class RandomRange(_Model):
    """Bounds and count of sampled values."""

    low: float = Field(description="Lower bound (in the parameter's units).")
    high: float = Field(description="Upper bound (in the parameter's units); must exceed low.")
    n: int = Field(ge=1, le=MAX_CASES, description="Number of values [-].")


class RandomValues(_Model):
    """Independent uniform samples in [low, high) from the study seed."""

    random: RandomRange = Field(description="Uniform random values: low, high, n.")


class LatinHypercube(_Model):
    """Latin hypercube samples in [low, high): one value in each of n equal strata, in random
    order (parameters zipped together form a Latin hypercube design)."""

    latin_hypercube: RandomRange = Field(description="Latin hypercube values: low, high, n.")


Values = Union[Linspace, Logspace, RandomValues, LatinHypercube, tuple[Any, ...]]


class Parameter(_Model):
    """One varied case value."""

    path: str = Field(
        pattern=r"^[^.=\s][^=\s]*$", max_length=300,
        description="Dotted key path in the base case, as in `--set` (list items by id or index), "
        "e.g. components.car.mass. It must exist in the base case.")
    values: Values = Field(
        description="The values (in the units of the case key): a list of YAML values, or "
        "{linspace: [a, b, n]}, {logspace: [a, b, n]}, {random: {low, high, n}} or "
        "{latin_hypercube: {low, high, n}}.")


class Metric(_Model):
    """A named scalar computed from each case's result."""

    name: str = Field(pattern=r"^[A-Za-z_][A-Za-z0-9_\-]*$", max_length=64,
                      description="Column name in the summary table.")
    quantity: str = Field(
        pattern=r"^(first_frequency|bodies\.[A-Za-z_][A-Za-z0-9_\-]*\.(lateral|axial)\.[a-z_]+"
        r"|components\.[A-Za-z_][A-Za-z0-9_\-]*\.[a-z_]+"
        r"|(traction_margin|traction_lost|min_safety_factor|min_tension|max_tension|compression"
        r"|stalled_margin)"
        r"(\.[A-Za-z_][A-Za-z0-9_\-]*)?"
        r"|ride\.(max_acceleration|max_deceleration|a95_acceleration|a95_deceleration|max_jerk"
        r"|(max|a95)_peak_to_peak\.(axial|lateral)))$",
        description="What to reduce: bodies.<id>.<lateral|axial>.<displacement|velocity|"
        "acceleration|nominal_*> (m, m/s, m/s^2), components.<id>.<displacement|velocity|slope|"
        "tension|length|tension_min|safety_factor|...> (m, m/s, 1, N, ...: the units of the "
        "HDF5 dataset), first_frequency: the lowest natural frequency [Hz] of the system "
        "frozen at `time`; or an engineering result of the case's `results:` section (no "
        "reduce): traction_margin [-] (smallest 1 - ratio/exp(f alpha)), traction_lost (1 or "
        "0), stalled_margin [-] (EN 81-50 car stalled: 1 - exp(f alpha)/ratio, >= 0 when the "
        "ropes slip as required), min_safety_factor [-], min_tension [N], max_tension [N], "
        "compression (1 or 0), "
        "each the worst over all sheaves or ropes or `.<id>` for one; ride.<max_acceleration|"
        "max_deceleration|a95_acceleration|a95_deceleration> [m/s^2], ride.max_jerk [m/s^3], "
        "ride.<max|a95>_peak_to_peak.<axial|lateral> [m/s^2] (ISO 18738-1).")
    at: Optional[float] = Field(
        None, ge=0.0, le=1.0,
        description="Position xi = x / l(t) [-] (0..1) along a component for its grid fields "
        "(linear interpolation between grid points); null: every grid point. Null for bodies.")
    reduce: Optional[Literal["max", "min", "max_abs", "rms", "value_at"]] = Field(
        None,
        description="Reduction over time (and over the grid when `at` is null): max, min, "
        "max_abs (largest |value|), rms (root mean square over the output samples) or value_at "
        "(linear interpolation at `time`). Required except for first_frequency (null).")
    time: Optional[float] = Field(
        None,
        description="Time [s]: the instant of value_at, or the frozen instant of first_frequency "
        "(default: the solver start time). Null otherwise.")


class Study(_Model):
    """A parameter study of one base case."""

    name: Optional[str] = Field(
        None, pattern=r"^[A-Za-z_][A-Za-z0-9_\-]*$", max_length=64,
        description="Study name (default: the study file name without .yaml).")
    description: str = Field("", description="What the study is for.")
    base: str = Field(min_length=1, description="The base case file, relative to the study file.")
    seed: int = Field(0, ge=0, description="Seed of random and latin_hypercube values [-].")
    combine: Literal["grid", "zip"] = Field(
        "grid", description="grid: every combination of the parameters' values (the first "
        "parameter varies slowest); zip: the i-th values of all parameters together (equal "
        "lengths).")
    parameters: tuple[Parameter, ...] = Field(
        (), description="The varied values (none: the base case alone).")
    metrics: tuple[Metric, ...] = Field((), description="Scalar metrics of each case's result.")

    @model_validator(mode="after")
    def _check(self) -> "Study":
        seen: dict[str, int] = {}
        for i, p in enumerate(self.parameters):
            if p.path in seen:
                raise PydanticCustomError(
                    "reference", "'{p}' is already varied by parameters[{j}]",
                    {"path": ("parameters", i, "path"), "p": p.path, "j": seen[p.path]})
            seen[p.path] = i
            for msg, where in _values_problems(p.values):
                raise PydanticCustomError("reference", msg,
                                          {"path": ("parameters", i, "values") + where})
        if self.combine == "zip" and self.parameters:
            counts = [len(_sample_count(p.values)) for p in self.parameters]
            if len(set(counts)) > 1:
                i = next(k for k, c in enumerate(counts) if c != counts[0])
                raise PydanticCustomError(
                    "reference",
                    "combine: zip needs the same number of values for every parameter: "
                    "parameters[0] has {a}, parameters[{i}] has {b}",
                    {"path": ("parameters", i, "values"), "a": counts[0], "i": i, "b": counts[i]})
        names: dict[str, int] = {}
        modal_times = set()
        for i, m in enumerate(self.metrics):
            where = ("metrics", i)
            if m.name in names:
                raise PydanticCustomError("reference", "metric name '{n}' is already used by "
                                          "metrics[{j}]",
                                          {"path": where + ("name",), "n": m.name,
                                           "j": names[m.name]})
            if m.name in RESERVED_COLUMNS or m.name in seen:
                raise PydanticCustomError("reference", "metric name '{n}' is a column of the "
                                          "summary already (index, status, exit_code, error, "
                                          "parameter paths)",
                                          {"path": where + ("name",), "n": m.name})
            names[m.name] = i
            if is_engineering(m.quantity):
                for key in ("reduce", "at", "time"):
                    if getattr(m, key) is not None:
                        raise PydanticCustomError(
                            "reference", "must be null for {q} (a single number of the run)",
                            {"path": where + (key,), "q": m.quantity})
                continue
            if m.quantity == "first_frequency":
                if m.reduce is not None:
                    raise PydanticCustomError("reference", "must be null for first_frequency "
                                              "(a single number)", {"path": where + ("reduce",)})
                if m.at is not None:
                    raise PydanticCustomError("reference", "must be null for first_frequency",
                                              {"path": where + ("at",)})
                modal_times.add(m.time)
                continue
            if m.reduce is None:
                raise PydanticCustomError(
                    "reference", "required for {q}: one of max, min, max_abs, rms, value_at",
                    {"path": where + ("reduce",), "q": m.quantity})
            if m.reduce == "value_at" and m.time is None:
                raise PydanticCustomError("reference", "reduce: value_at needs a time [s]",
                                          {"path": where + ("time",)})
            if m.reduce != "value_at" and m.time is not None:
                raise PydanticCustomError("reference", "only used with reduce: value_at (and "
                                          "first_frequency); remove it",
                                          {"path": where + ("time",)})
            parts = m.quantity.split(".")
            if parts[0] == "bodies":
                if parts[3] not in BODY_FIELDS:
                    raise PydanticCustomError(
                        "reference", "unknown body quantity '{f}' (one of: {k})",
                        {"path": where + ("quantity",), "f": parts[3],
                         "k": ", ".join(BODY_FIELDS)})
                if m.at is not None:
                    raise PydanticCustomError("reference", "must be null for a body quantity",
                                              {"path": where + ("at",)})
            else:
                if parts[2] not in COMPONENT_FIELDS:
                    raise PydanticCustomError(
                        "reference", "unknown component quantity '{f}' (one of: {k})",
                        {"path": where + ("quantity",), "f": parts[2],
                         "k": ", ".join(COMPONENT_FIELDS)})
                if parts[2] not in SERIES_FIELDS and m.reduce == "value_at" and m.at is None:
                    raise PydanticCustomError("reference", "reduce: value_at of a field on the "
                                              "grid needs a position at (0..1)",
                                              {"path": where + ("at",)})
                if parts[2] in SERIES_FIELDS and m.at is not None:
                    raise PydanticCustomError("reference", "must be null for {f} (one value per "
                                              "time, no grid)",
                                              {"path": where + ("at",), "f": parts[2]})
        if len(modal_times) > 1:
            raise PydanticCustomError("reference", "all first_frequency metrics must use the "
                                      "same time (one modal analysis per case)",
                                      {"path": ("metrics",)})
        n = 1
        counts = [len(_sample_count(p.values)) for p in self.parameters]
        if self.combine == "grid":
            for c in counts:
                n *= c
        else:
            n = counts[0] if counts else 1
        if n > MAX_CASES:
            raise PydanticCustomError("reference", "the study expands to {n} cases, more than "
                                      "{m}", {"path": ("parameters",), "n": n, "m": MAX_CASES})
        return self

    @property
    def modal_time(self) -> tuple[bool, float | None]:
        """(whether a modal metric exists, its frozen time or None for the start time)."""
        for m in self.metrics:
            if m.quantity == "first_frequency":
                return True, m.time
        return False, None


def _values_problems(values) -> list[tuple[str, tuple]]:
    if isinstance(values, tuple):
        if not values:
            return [("must have at least 1 item", ())]
        for k, v in enumerate(values):
            if isinstance(v, float) and not math.isfinite(v):
                return [("must be a finite number", (k,))]
            if not _plain_value(v):  # written as --set text into manifests and summaries
                return [("must be a number, a text, a boolean, null or a list or mapping of "
                         f"them, got {type(v).__name__}", (k,))]
        return []
    if isinstance(values, (Linspace, Logspace)):
        key = "linspace" if isinstance(values, Linspace) else "logspace"
        a, b, n = getattr(values, key)
        if not (math.isfinite(a) and math.isfinite(b)):
            return [("a and b must be finite numbers", (key,))]
        if n < 1 or n > MAX_CASES:
            return [(f"n must be from 1 to {MAX_CASES}, got {n}", (key, 2))]
        if key == "logspace" and (a <= 0 or b <= 0):
            return [("a and b must be > 0 (the values, not exponents)", (key,))]
        return []
    spec = values.random if isinstance(values, RandomValues) else values.latin_hypercube
    key = "random" if isinstance(values, RandomValues) else "latin_hypercube"
    if not (math.isfinite(spec.low) and math.isfinite(spec.high)) or spec.high <= spec.low:
        return [(f"high must exceed low (finite numbers), got low {spec.low!r}, "
                 f"high {spec.high!r}", (key,))]
    return []


def _plain_value(value) -> bool:
    """Whether ``value`` is plain JSON data (no YAML binary, timestamp or set)."""
    if value is None or isinstance(value, (bool, int, float, str)):
        return True
    if isinstance(value, (list, tuple)):
        return all(_plain_value(v) for v in value)
    if isinstance(value, dict):
        return all(isinstance(k, str) and _plain_value(v) for k, v in value.items())
    return False


def _sample_count(values) -> range:
    if isinstance(values, tuple):
        return range(len(values))
    if isinstance(values, Linspace):
        return range(values.linspace[2])
    if isinstance(values, Logspace):
        return range(values.logspace[2])
    spec = values.random if isinstance(values, RandomValues) else values.latin_hypercube
    return range(spec.n)


def parameter_values(study: Study, i: int) -> list:
    """The concrete values of ``study.parameters[i]`` (plain Python numbers or YAML values)."""
    values = study.parameters[i].values
    if isinstance(values, tuple):
        return list(values)
    if isinstance(values, Linspace):
        a, b, n = values.linspace
        return [float(v) for v in np.linspace(a, b, n)]
    if isinstance(values, Logspace):
        a, b, n = values.logspace
        return [float(v) for v in np.geomspace(a, b, n)]
    rng = np.random.default_rng([study.seed, i])
    if isinstance(values, RandomValues):
        s = values.random
        return [float(v) for v in rng.uniform(s.low, s.high, s.n)]
    s = values.latin_hypercube
    u = (rng.permutation(s.n) + rng.uniform(size=s.n)) / s.n
    return [float(v) for v in s.low + (s.high - s.low) * u]


# --------------------------------------------------------------------------- loading
@dataclass(frozen=True)
class StudyDocument:
    """A validated study with its text, file and base case."""

    study: Study
    text: str
    path: Path
    sha256: str
    base_path: Path
    base_text: str
    name: str
    lines: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def base_sha256(self) -> str:
        return hashlib.sha256(self.base_text.encode("utf-8")).hexdigest()


def load_study(path: str | Path) -> StudyDocument:
    """Read and validate a study file and read its base case text.

    Raises
    ------
    StudyError
        ``<file>:<line>: <key.path>: <problem>`` (all problems in :attr:`StudyError.errors`).
    """
    path = Path(path)
    name = str(path)
    try:  # a regular file of bounded size only: /dev/zero reads forever, a FIFO blocks
        raw = read_regular(path, MAX_CASE_BYTES, name, "study file")
    except CaseError as exc:
        raise _error([str(exc)]) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise _error([f"{name}: not UTF-8 text; save the study file as UTF-8"]) from None
    return study_from_text(text, path=path)


def study_from_text(text: str, *, path: Path) -> StudyDocument:
    """Validate a study given as text; ``path`` names it and anchors its ``base``."""
    name = str(path)
    try:
        data, lines = parse_yaml(text.removeprefix("\ufeff"), name)
    except CaseError as exc:
        raise _error([str(exc)]) from None
    if data is None:
        raise _error([f"{name}: the study file is empty"])
    if not isinstance(data, dict):
        raise _error([f"{name}:{lines.get((), 1)}: a study must be a mapping of keys (base, "
                      "parameters, metrics, ...)"])
    try:
        study = Study.model_validate(data)
    except ValidationError as exc:
        raise _error(validation_messages(exc, data, name=name, lines=lines, model=Study)) from None
    base_path = path.parent / study.base
    line = lines.get(("base",), 1)
    try:
        base_text = read_regular(base_path, MAX_CASE_BYTES, str(base_path),
                                 "case file").decode("utf-8")
    except CaseError as exc:
        reason = getattr(exc, "reason", str(exc))
        shown = (f"{reason} {base_path}" if reason.startswith("no such")
                 else f"{base_path}: {reason}")
        raise _error([f"{name}:{line}: base: {shown}"]) from None
    except UnicodeDecodeError as exc:
        raise _error([f"{name}:{line}: base: cannot read {base_path} ({exc})"]) from None
    study_name = study.name or path.stem
    if not NAME_PATTERN.fullmatch(study_name):
        shown = name if name.isprintable() else repr(name)
        raise _error([f"{shown}: the file name gives the study name {study_name!r}, not a safe "
                      "name (1 to 64 letters, digits, '.', '_' or '-'; it goes into job "
                      "scripts and file names): rename the file or set name: in the study"])
    return StudyDocument(study=study, text=text, path=path,
                         sha256=hashlib.sha256(text.encode("utf-8")).hexdigest(),
                         base_path=base_path, base_text=base_text,
                         name=study_name, lines=lines)


def validate_cases(doc: StudyDocument, overrides: tuple[str, ...] = ()):
    """Yield ``(index, shown overrides, error or None)`` for every case of the study, checked
    as ``sdsm validate`` checks a case (:func:`sdsm.validation.validate`); ``overrides`` are
    applied to the base case before the study's parameters."""
    from sdsm.validation import validate

    check_paths(doc)
    variant = case_variants(doc.base_text, name=str(doc.base_path), base_dir=doc.base_path.parent)
    for index, (paths, row) in enumerate(_rows(doc.study)):
        own = tuple(override_text(p, v) for p, v in zip(paths, row))
        try:
            validate(variant(tuple(overrides) + own))
        except SdsmError as exc:
            yield index, _shown(own), exc
            continue
        yield index, _shown(own), None


# --------------------------------------------------------------------------- expansion
def override_text(path: str, value: Any) -> str:
    """``path=value`` with the value as YAML (JSON flow; floats round-trip exactly)."""
    if isinstance(value, np.generic):
        value = value.item()
    return f"{path}={json.dumps(value)}"


def expand(study: Study | StudyDocument) -> list[tuple[int, tuple[str, ...]]]:
    """The cases of a study: ``(index, overrides)``, index from 0, in grid or zip order."""
    if isinstance(study, StudyDocument):
        study = study.study
    return [(i, tuple(override_text(p, v) for p, v in zip(paths, row)))
            for i, (paths, row) in enumerate(_rows(study))]


def _rows(study: Study):
    paths = [p.path for p in study.parameters]
    columns = [parameter_values(study, i) for i in range(len(paths))]
    if not columns:
        yield paths, ()
        return
    rows = itertools.product(*columns) if study.combine == "grid" else zip(*columns)
    for row in rows:
        yield paths, tuple(row)


@dataclass(frozen=True)
class PlannedCase:
    """One validated case of a study."""

    index: int
    overrides: tuple[str, ...]
    values: tuple
    doc: CaseDocument
    problem: Optional[str] = None
    """The physics problem found when planning (a rope going slack, a length reaching zero):
    the case still runs, as ``sdsm run`` would, keeping its result up to the failure, and is
    recorded as failed with that message (exit code 3)."""

    @property
    def sha256(self) -> str:
        return self.doc.sha256


@dataclass(frozen=True)
class StudyPlan:
    """Every case of a study, each validated."""

    study: StudyDocument
    cases: tuple[PlannedCase, ...]

    @property
    def parameter_paths(self) -> tuple[str, ...]:
        return tuple(p.path for p in self.study.study.parameters)

    @property
    def problems(self) -> list[str]:
        """``case <index> (<overrides>): <physics problem>`` of every case that has one."""
        return [f"case {c.index} ({_shown(c.overrides)}): {c.problem}"
                for c in self.cases if c.problem]


def _shown(overrides) -> str:
    return ", ".join(overrides) if overrides else "the base case"


def check_paths(doc: StudyDocument) -> None:
    """Every parameter path must exist in the base case (else a :class:`StudyError` naming it)."""
    data, _ = parse_yaml(doc.base_text.removeprefix("\ufeff"), str(doc.base_path))
    problems = []
    for i, p in enumerate(doc.study.parameters):
        problem = _missing(data, p.path)
        if problem:
            line = doc.lines.get(("parameters", i, "path"), doc.lines.get(("parameters", i), 1))
            problems.append(f"{doc.path}:{line}: parameters[{i}].path: '{p.path}' does not exist "
                            f"in the base case {doc.base_path} ({problem})")
    if problems:
        raise _error(problems)


def _missing(data: Any, path: str) -> str | None:
    node = data
    done: list = []
    for seg in path.split("."):
        where = format_key_path(data, tuple(done)) or "the case"
        if isinstance(node, dict):
            if seg not in node:
                keys = ", ".join(str(k) for k in node) or "none"
                return f"no key '{seg}' in {where}; keys: {keys}"
            done.append(seg)
            node = node[seg]
        elif isinstance(node, list):
            index = next((k for k, item in enumerate(node) if item_id(item) == seg), None)
            if index is None and seg.isdigit() and int(seg) < len(node):
                index = int(seg)
            if index is None:
                ids = [i for i in map(item_id, node) if i]
                known = f"known ids: {', '.join(ids)}" if ids else f"{len(node)} items"
                return f"no item '{seg}' in {where}; {known}"
            done.append(index)
            node = node[index]
        else:
            return f"{where} is a single value, not a mapping or a list"
    return None


UNKNOWN_UNITS = "unknown"


def key_units(case: BaseModel, path: str) -> str:
    """The units of the case key ``path`` (dotted, list items by id or index) as the case
    schema states them (the first ``[unit]`` of the field's description; ``[-]`` is ``1``),
    or ``unknown`` for a key whose description gives none.

    >>> from sdsm.case.schema import Solver
    >>> key_units(Solver(end_time=2.0, output_step=0.1), "end_time")
    's'
    """
    import re

    node: Any = case
    owner = name = None
    for seg in path.split("."):
        if isinstance(node, BaseModel):
            if seg not in type(node).model_fields:
                return UNKNOWN_UNITS
            owner, name, node = type(node), seg, getattr(node, seg)
        elif isinstance(node, dict):
            node = node.get(seg)
        elif isinstance(node, (list, tuple)):
            node = next((x for x in node if getattr(x, "id", None) == seg),
                        node[int(seg)] if seg.isdigit() and int(seg) < len(node) else None)
        else:
            return UNKNOWN_UNITS
    if owner is None:
        return UNKNOWN_UNITS
    found = re.search(r"\[([^\]\s,]+)\]", owner.model_fields[name].description or "")
    if found is None:
        return UNKNOWN_UNITS
    return "1" if found.group(1) == "-" else found.group(1)


def one_blas_thread():
    """``threadpool_limits(1, 'blas')``, or nothing without ``threadpoolctl``: a study's
    parallelism is its worker processes, one per core, and a case's matrices are far too small
    to gain from threads, whose wake-ups on a busy machine cost more than the products they
    split (building a case's kernel: 4 ms with one thread, 20-30 ms with two on the 2-core
    test machine under load)."""
    import contextlib

    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # an installation without it runs with the BLAS default
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def case_text(data: Any) -> str:
    """The YAML text of a case document's ``data``: the text of
    :func:`sdsm.case.yamlio.dump_yaml` (the same options), emitted by libyaml where it is
    installed (the same text, ``tests/test_study.py``; a study writes one text per case, and
    the Python emitter takes about 25 ms for a shipped case, libyaml under 1 ms)."""
    import yaml

    if not getattr(yaml, "__with_libyaml__", False):
        return dump_yaml(data)
    return yaml.dump(data, Dumper=yaml.CSafeDumper, sort_keys=False, allow_unicode=True,
                     default_flow_style=False, width=100)


def with_text(doc: CaseDocument) -> CaseDocument:
    """``doc`` with its text (a cached property of the document, computed on first use) from
    :func:`case_text`: a variant's text is the dump of its data after the overrides."""
    if doc.overrides and "text" not in doc.__dict__:
        doc.__dict__["text"] = case_text(doc.data)
    return doc


def plan_study(doc: StudyDocument, *, check: bool = True) -> StudyPlan:
    """Expand the study and validate every case (load, build and configuration check).

    A physics problem of one case (a rope going slack, a length reaching zero: a
    :class:`~sdsm.errors.PhysicsError`) does not stop the study: it is recorded in that case's
    :attr:`PlannedCase.problem` and the case runs like the others (as ``sdsm run`` would).

    Raises
    ------
    StudyError
        For a parameter path missing in the base case, a metric naming an unknown component or
        body, or invalid cases (input errors): one message per case, ``case <index>
        (<overrides>): <message>``; nothing is run.
    """
    check_paths(doc)
    problems: list[str] = []
    cases: list[PlannedCase] = []
    rows = list(_rows(doc.study))
    first_model = first_case = None
    variant = case_variants(doc.base_text, name=str(doc.base_path), base_dir=doc.base_path.parent)
    with one_blas_thread():
        for index, (paths, row) in enumerate(rows):
            planned = _planned(doc, variant, index, paths, row, check)
            if isinstance(planned, list):
                problems.extend(planned)
                continue
            cases.append(planned[0])
            if planned[1] is not None and first_model is None:
                first_model, first_case = planned[1], planned[0].doc.case
    if problems:
        raise _error(problems)
    if first_model is not None:
        _check_metric_targets(doc, first_model, first_case)
    return StudyPlan(study=doc, cases=tuple(cases))


def _planned(doc: StudyDocument, variant, index: int, paths, row, check: bool):
    """``(PlannedCase, model or None)`` of case ``index`` (:func:`plan_study`), or the list of
    its problems."""
    from sdsm.api import build
    from sdsm.case.budget import check_budget
    from sdsm.errors import PhysicsError
    from sdsm.solve.integrate import check_configuration, check_steps, output_times

    overrides = tuple(override_text(p, v) for p, v in zip(paths, row))
    problem = model = None
    try:
        case = with_text(variant(overrides))
        check_budget(case.case)
        if check:
            model = build(case)
            s = model.meta.solver
            try:
                check_configuration(model, output_times(s.start_time, s.end_time,
                                                        s.output_step))
            except PhysicsError as exc:
                problem = " ".join(str(exc).split())
            check_steps(model, s)
        modal, at = doc.study.modal_time
        s = case.case.solver
        if modal and at is not None and not s.start_time <= at <= s.end_time:
            raise CaseError(f"first_frequency time {at:g} s is outside the run "
                            f"[{s.start_time:g}, {s.end_time:g}] s")
    except SdsmError as exc:
        shown = _shown(overrides)
        return [f"case {index} ({shown}): {' '.join(str(message).split())}"
                for message in getattr(exc, "errors", None) or [str(exc)]]
    return PlannedCase(index=index, overrides=overrides, values=tuple(row), doc=case,
                       problem=problem), model


def _check_metric_targets(doc: StudyDocument, model, case=None) -> None:
    components = {comp.id: comp for comp, _ in model.components}
    bodies = {name: dofs for name, dofs, _ in model.bodies}
    problems = []
    for i, m in enumerate(doc.study.metrics):
        parts = m.quantity.split(".")
        line = doc.lines.get(("metrics", i, "quantity"), doc.lines.get(("metrics", i), 1))
        where = f"{doc.path}:{line}: metrics[{i}].quantity: "
        if is_engineering(m.quantity):
            problem = _engineering_problem(m.quantity, case, components)
            if problem:
                problems.append(where + problem)
        elif parts[0] == "components" and parts[1] not in components:
            problems.append(f"{where}no distributed component '{parts[1]}' in the base case "
                            f"(components: {', '.join(components) or 'none'})")
        elif parts[0] == "bodies":
            if parts[1] not in bodies:
                problems.append(f"{where}no body '{parts[1]}' in the base case (bodies: "
                                f"{', '.join(bodies) or 'none'})")
            elif parts[2] not in bodies[parts[1]]:
                problems.append(f"{where}body '{parts[1]}' has no {parts[2]} motion (it has: "
                                f"{', '.join(bodies[parts[1]])})")
            elif parts[3].startswith("nominal_") and parts[2] != "axial":
                problems.append(f"{where}{parts[3]} exists only for the axial direction")
    if problems:
        raise _error(problems)


def _engineering_problem(quantity: str, case, components) -> str | None:
    """Why an engineering metric cannot come from the base case (None when it can)."""
    if case is None:
        return None
    name, _, target = quantity.partition(".")
    res = case.results
    if name == "ride":
        return None if res.ride is not None else (
            f"{quantity} needs results.ride in the base case (the car whose ride to rate)")
    if name == "stalled_margin":
        sheaves = [t.sheave for t in res.traction if t.stalled is not None]
        if not sheaves:
            return (f"{quantity} needs a car-stalled check in the base case "
                    "(results.traction[...].stalled); it has none")
        if target and target not in sheaves:
            return f"no car-stalled check at '{target}' (checked: {', '.join(sheaves)})"
        return None
    if name.startswith("traction"):
        sheaves = [t.sheave for t in res.traction]
        if not sheaves:
            return (f"{quantity} needs a traction check in the base case (results.traction: "
                    "a traction sheave, its wrap angle and groove); it has none")
        if target and target not in sheaves:
            return f"no traction check of '{target}' (checked: {', '.join(sheaves)})"
        return None
    if name == "min_safety_factor":
        from sdsm.case.results import rope_limit

        rated = [c.id for c in case.components
                 if c.type in ("string", "rod", "beam") and rope_limit(case, c) is not None]
        if not rated:
            return (f"{quantity} needs results.safety in the base case (the ropes' minimum "
                    "breaking loads) or a rope set with minimum_breaking_load_per_rope")
        if target and target not in rated:
            return f"no minimum breaking load for '{target}' (given: {', '.join(rated)})"
        return None
    if target and target not in components:
        return (f"no rope '{target}' in the base case (ropes: "
                f"{', '.join(components) or 'none'})")
    return None


# --------------------------------------------------------------------------- JSON Schema
def study_json_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a study file."""
    schema = Study.model_json_schema()
    schema.pop("title", None)
    return {"$schema": JSON_SCHEMA_DIALECT, "$id": STUDY_SCHEMA_ID,
            "title": "sdsm study file", **schema}


def study_schema_text() -> str:
    """:func:`study_json_schema` as written to ``schemas/study.schema.json``."""
    return json.dumps(study_json_schema(), indent=2) + "\n"


def write_study_schema(path: str | Path, *, force: bool = False) -> Path:
    """Write the study JSON Schema to ``path`` (:func:`sdsm.output.atomic.write_text`)."""
    from sdsm.output.atomic import SCHEMA, write_text

    return write_text(path, study_schema_text(), SCHEMA, force=force)
