"""One-line messages for pydantic validation errors of a case.

Each message reads ``<file>:<line>: <key.path>: <what was expected>, got <value>``, e.g.
``cases/x.yaml:14: components.hoist.linear_density: must be > 0, got -1.2``; an unknown key
names the closest allowed one (``components.hoist: unknown key 'lenght'; did you mean
'length'? (expected one of: ...)``, :func:`difflib.get_close_matches`). The key path is
the user's data path (pydantic's union tags dropped, list items shown by their ``id``); the line
is that of the deepest node on the path that exists in the file.
"""
from __future__ import annotations

import difflib
import math
import re
import types
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from sdsm.case.yamlio import KeyPath, format_key_path
from sdsm.errors import CaseError

_TYPE_ERRORS = {
    "float_type": "a number",
    "float_parsing": "a number",
    "int_type": "an integer",
    "int_parsing": "an integer",
    "int_from_float": "an integer",
    "string_type": "a string",
    "string_unicode": "a string",
    "bool_type": "true or false",
    "bool_parsing": "true or false",
    "model_type": "a mapping",
    "model_attributes_type": "a mapping",
    "dict_type": "a mapping",
    "list_type": "a list",
    "tuple_type": "a list",
    "none_required": "null",
    "path_type": "a file path",
    "literal_error": None,  # phrased from its values
}

_COMPARISONS = {
    "greater_than": ("gt", ">"),
    "greater_than_equal": ("ge", ">="),
    "less_than": ("lt", "<"),
    "less_than_equal": ("le", "<="),
}

_ID_HINT = "a letter or _, then letters, digits, _ or -"


@dataclass
class _Record:
    """One pydantic error mapped onto the case data."""

    type: str
    loc: tuple
    path: KeyPath
    input: Any
    ctx: Mapping[str, Any]
    msg: str
    labels: list[tuple[int, int]] = field(default_factory=list)  # (loc index, path length)
    alternatives: list[str] | None = None  # set on a merged union error


def validation_messages(
    exc: ValidationError,
    data: Any,
    *,
    name: str,
    lines: Mapping[KeyPath, int],
    overrides: Sequence[tuple[KeyPath, str]] = (),
    model: type[BaseModel] | None = None,
) -> list[str]:
    """The one-line messages for ``exc`` raised validating ``data``, in file order.

    Parameters
    ----------
    exc : pydantic.ValidationError
        The error of ``model.model_validate(data)``.
    data : Any
        The validated data (after overrides).
    name : str
        File name for the messages.
    lines : mapping
        Line of each key path of the original file.
    overrides : sequence of (key path, text)
        The applied overrides: messages about a path at or under one name it.
    model : type, optional
        The validated model (default :class:`sdsm.case.schema.Case`), to list allowed keys.
    """
    if model is None:
        from sdsm.case.schema import Case as model
    records = [_record(err, data) for err in exc.errors(include_url=False)]
    records = [r for r in records if not _is_consequence(r)]
    records = _reduce_unions(records, 0)
    located = []
    for r in records:
        shown, what = _describe(r, data, model, getattr(lines, "texts", {}))
        line = _line(lines, shown)
        text = ""
        for opath, otext in overrides:
            if shown[: len(opath)] == opath or (shown and opath[: len(shown)] == shown):
                text = f"--set {otext}: "
        # an unknown key is named in the message: show the mapping it is in
        named = r.type in ("extra_forbidden", "invalid_key")
        key = format_key_path(data, shown[:-1] if named else shown)
        where = f"{name}:{line}: " if line else f"{name}: "
        located.append((line or 0, f"{where}{text}{key + ': ' if key else ''}{what}"))
    located.sort(key=lambda item: item[0])
    out = []
    for _, message in located:
        if message not in out:
            out.append(message)
    return out


# --------------------------------------------------------------------------- mapping
def _record(err: Mapping[str, Any], data: Any) -> _Record:
    ctx = err.get("ctx") or {}
    loc = tuple(err.get("loc", ()))
    record = _Record(err["type"], loc, (), err.get("input"), ctx, err.get("msg", ""))
    explicit = ctx.get("path")
    if isinstance(explicit, (tuple, list)):  # a root-validator error that says where it is
        explicit = tuple(explicit)
        record.path = explicit
        record.input = _get(data, explicit, err.get("input"))
        return record
    path: list = []
    node = data
    exists = True
    for k, seg in enumerate(loc):
        last = k == len(loc) - 1
        if exists and isinstance(node, dict):
            if seg in node:
                path.append(seg)
                node = node[seg]
                continue
            if last and record.type == "missing":
                path.append(seg)
                exists = False
                continue
            if seg != node.get("type"):  # not a discriminator tag: a union member label
                record.labels.append((k, len(path)))
        elif exists and isinstance(node, list) and isinstance(seg, int):
            path.append(seg)
            if 0 <= seg < len(node):
                node = node[seg]
            else:
                exists = False
        elif exists:
            record.labels.append((k, len(path)))  # a label below a scalar or list
        else:
            path.append(seg)
    record.path = tuple(path)
    return record


def _is_consequence(r: _Record) -> bool:
    """A length error that only counts items that failed to validate."""
    if r.type in ("too_short", "too_long") and isinstance(r.input, (list, tuple, dict)):
        actual = r.ctx.get("actual_length")
        return actual is not None and actual != len(r.input)
    return False


def _reduce_unions(records: list[_Record], level: int) -> list[_Record]:
    """Keep, for each union, the errors of the member the input was meant for."""
    groups: dict[tuple, dict[Any, list[_Record]]] = {}
    order: list = []
    for r in records:
        if len(r.labels) <= level:
            order.append(r)
            continue
        index, _ = r.labels[level]
        key = r.loc[:index]
        if key not in groups:
            groups[key] = {}
            order.append(key)
        groups[key].setdefault(r.loc[index], []).append(r)
    out: list[_Record] = []
    for item in order:
        if isinstance(item, _Record):
            out.append(item)
        else:
            out.extend(_choose(groups[item], level))
    return out


def _choose(members: dict[Any, list[_Record]], level: int) -> list[_Record]:
    def deeper(rs):
        return any(len(r.path) > r.labels[level][1] for r in rs)

    def specific(rs):
        return any(r.type not in _TYPE_ERRORS for r in rs)

    for test in (deeper, specific):
        chosen = [rs for rs in members.values() if test(rs)]
        if chosen:
            return _reduce_unions(min(chosen, key=len), level + 1)
    # every member rejected the input's type: one message listing the alternatives
    first = next(iter(members.values()))[0]
    alternatives: list[str] = []
    for rs in members.values():
        for r in rs:
            for alt in _type_alternatives(r):
                if alt not in alternatives:
                    alternatives.append(alt)
    merged = _Record("union", first.loc, first.path[: first.labels[level][1]], first.input,
                     {}, first.msg, first.labels[:level], alternatives)
    return [merged]


# --------------------------------------------------------------------------- wording
def _describe(r: _Record, data: Any, model: type[BaseModel],
              texts: Mapping[KeyPath, str] = {}) -> tuple[KeyPath, str]:  # noqa: B006
    """The key path to show and what is wrong there (``texts``: the source spelling of
    booleans by key path)."""
    got = f", got {_value(r.input, r.ctx)}"
    t = r.type
    if t == "bool_number":
        unit = _unit(model, r.loc)
        spelled = texts.get(tuple(r.path), _value(r.input, {}))
        kind = "an integer" if _type_at(model, r.loc) is int else "a number"
        return r.path, f"expected {kind}{unit}, got a boolean ({spelled})"
    if r.alternatives is not None:
        return r.path, f"expected {_join(r.alternatives)}{got}"
    if t == "missing":
        if r.path and isinstance(r.path[-1], int):
            return r.path, "required item missing"
        return r.path, "required key missing"
    if t == "extra_forbidden":
        key = r.path[-1] if r.path else "?"
        allowed = _allowed_keys(model, r.loc[:-1])
        expected = f" (expected one of: {', '.join(allowed)})" if allowed else ""
        close = difflib.get_close_matches(str(key), allowed, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        return r.path, f"unknown key {_quote(key)}{hint}{expected}"
    if t == "invalid_key":
        return r.path, f"key {_value(r.input, {})} must be a string (quote it)"
    if t == "union_tag_invalid":
        disc = str(r.ctx.get("discriminator", "'type'")).strip("'\"")
        tags = re.findall(r"'([^']*)'", str(r.ctx.get("expected_tags", "")))
        shown = r.path + (disc,) if isinstance(_get(data, r.path), dict) else r.path
        return shown, (
            f"unknown {disc} {_quote(r.ctx.get('tag'))} (expected one of: {', '.join(tags)})"
        )
    if t == "union_tag_not_found":
        disc = str(r.ctx.get("discriminator", "'type'")).strip("'\"")
        tags = _literal_values(model, r.loc, disc)
        expected = f" (one of: {', '.join(tags)})" if tags else ""
        return r.path, f"required key '{disc}' missing{expected}"
    if t in _COMPARISONS:
        key, op = _COMPARISONS[t]
        # a frequency given in rad/s is the commonest slip: say which unit is meant
        hz = " Hz (frequencies are in Hz, not rad/s)" if _unit(model, r.loc) == " [Hz]" else ""
        return r.path, f"must be {op} {_number(r.ctx.get(key))}{hz}{got}"
    if t == "finite_number":
        return r.path, f"must be a finite number{got}"
    if t == "multiple_of":
        return r.path, f"must be a multiple of {_number(r.ctx.get('multiple_of'))}{got}"
    if t in ("too_short", "too_long"):
        bound = r.ctx.get("min_length" if t == "too_short" else "max_length")
        word = "least" if t == "too_short" else "most"
        return r.path, f"must have at {word} {bound} item{'s' * (bound != 1)}{got}"
    if t in ("string_too_short", "string_too_long"):
        bound = r.ctx.get("min_length" if t == "string_too_short" else "max_length")
        word = "least" if t == "string_too_short" else "most"
        return r.path, f"must be at {word} {bound} character{'s' * (bound != 1)}{got}"
    if t == "string_pattern_mismatch":
        return r.path, f"must be {_pattern_phrase(str(r.ctx.get('pattern', '')))}{got}"
    if t == "literal_error":
        values = _literal_phrases(r)
        if len(values) == 1:
            return r.path, f"must be {values[0]}{got}"
        return r.path, f"expected one of: {', '.join(v.strip(chr(39)) for v in values)}{got}"
    if t in _TYPE_ERRORS:
        return r.path, f"expected {_TYPE_ERRORS[t]}{got}"
    number = isinstance(r.input, (int, float)) and not isinstance(r.input, bool)
    if t == "reference":
        return r.path, r.msg + (got if number else "")
    if t in ("value_error", "assertion_error"):
        message = r.ctx.get("error")
        text = str(message) if message is not None else re.sub(r"^\w+ error, ", "", r.msg)
        return r.path, text + (got if number else "")
    return r.path, f"{r.msg[:1].lower()}{r.msg[1:]}{got}"


def _unit(model: type[BaseModel], loc: tuple) -> str:
    """`` [kg]``: the unit in the description of the field at ``loc`` (its first ``[...]``),
    or ``""``."""
    for k in range(len(loc), 0, -1):
        parent = _type_at(model, loc[:k - 1])
        if _is_model(parent) and isinstance(loc[k - 1], str):
            info = parent.model_fields.get(loc[k - 1])
            if info is not None:
                found = re.search(r"\[[^\]]*\]", info.description or "")
                return f" {found.group(0)}" if found else ""
    return ""


def _type_alternatives(r: _Record) -> list[str]:
    if r.type == "literal_error":
        return _literal_phrases(r)
    return [_TYPE_ERRORS.get(r.type) or r.msg]


def _literal_phrases(r: _Record) -> list[str]:
    expected = str(r.ctx.get("expected", ""))
    found = re.findall(r"'((?:[^'\\]|\\.)*)'|(-?\d+(?:\.\d+)?|True|False|None)", expected)
    return [f"'{q}'" if q else _value_word(v) for q, v in found] or [expected]


def _value_word(text: str) -> str:
    return {"True": "true", "False": "false", "None": "null"}.get(text, text)


def _pattern_phrase(pattern: str) -> str:
    if "start|end" in pattern:
        return f"a point: a component id, or an id with .start or .end ({_ID_HINT})"
    if pattern == r"^[A-Za-z_][A-Za-z0-9_\-]*$":
        return f"an id ({_ID_HINT})"
    return f"text matching the pattern {pattern}"


def _join(words: list[str]) -> str:
    if len(words) <= 1:
        return "".join(words)
    return ", ".join(words[:-1]) + " or " + words[-1]


def _quote(value: Any) -> str:
    return f"'{value}'" if isinstance(value, str) else _value(value, {})


def _number(value: Any) -> str:
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return str(value)


def _value(value: Any, ctx: Mapping[str, Any]) -> str:
    """The offending input as short YAML-like text (ints shown as floats for float bounds)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, int):
        if abs(value) > 10**40:  # an integer of hundreds of digits: its size is what matters
            return f"an integer of {len(str(abs(value)))} digits"
        if any(isinstance(ctx.get(k), float) for k in ("gt", "ge", "lt", "le")):
            return repr(float(value))
        return str(value)
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    if isinstance(value, str):
        text = value if len(value) <= 40 else value[:37] + "..."
        return repr(text)
    try:
        text = yaml.safe_dump(value, default_flow_style=True, width=10**6, sort_keys=False)
        text = text.strip().removesuffix("...").strip()
    except yaml.YAMLError:
        text = repr(value)
    text = " ".join(text.split())  # a block scalar (!!binary) spans lines; a message never does
    return text if len(text) <= 60 else text[:57] + "..."


def _get(data: Any, path: KeyPath, default: Any = None) -> Any:
    node = data
    for seg in path:
        if isinstance(node, dict) and seg in node:
            node = node[seg]
        elif isinstance(node, list) and isinstance(seg, int) and 0 <= seg < len(node):
            node = node[seg]
        else:
            return default
    return node


def _line(lines: Mapping[KeyPath, int], path: KeyPath) -> int | None:
    for n in range(len(path), -1, -1):
        line = lines.get(tuple(path[:n]))
        if line is not None:
            return line
    return None


# --------------------------------------------------------------------------- model lookup
def _allowed_keys(model: type[BaseModel], loc: tuple) -> list[str]:
    target = _type_at(model, loc)
    if _is_model(target):
        return [f.alias or n for n, f in target.model_fields.items()]
    return []


def _literal_values(model: type[BaseModel], loc: tuple, key: str) -> list[str]:
    target = _type_at(model, loc)
    out = []
    for member in _union_members(target):
        if _is_model(member) and key in member.model_fields:
            out.extend(str(v) for v in typing.get_args(member.model_fields[key].annotation))
    return out


def _type_at(tp: Any, loc: tuple) -> Any:
    """The annotation at a pydantic error location (following union tags and labels)."""
    for seg in loc:
        tp = _step(tp, seg)
        if tp is None:
            return None
    return _strip(tp)


def _step(tp: Any, seg: Any) -> Any:
    tp = _strip(tp)
    if _is_model(tp):
        f = tp.model_fields.get(seg) if isinstance(seg, str) else None
        return f.annotation if f is not None else None
    members = _union_members(tp)
    if len(members) > 1 or (members and members[0] is not tp):
        for member in members:
            if _is_model(member):
                if member.__name__ == seg:
                    return member
                tag = member.model_fields.get("type")
                if tag is not None and seg in typing.get_args(tag.annotation):
                    return member
        if len(members) == 1:
            return _step(members[0], seg)
        return None
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is tuple and args:
        if len(args) == 2 and args[1] is Ellipsis:
            return args[0]
        return args[seg] if isinstance(seg, int) and 0 <= seg < len(args) else None
    if origin in (list, Sequence) and args:
        return args[0]
    if origin in (dict, Mapping) and len(args) == 2:
        return args[1]
    return None


def _is_model(tp: Any) -> bool:
    return isinstance(tp, type) and issubclass(tp, BaseModel)


def _strip(tp: Any) -> Any:
    while typing.get_origin(tp) is typing.Annotated:
        tp = typing.get_args(tp)[0]
    return tp


def _union_members(tp: Any) -> list[Any]:
    tp = _strip(tp)
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        return [_strip(a) for a in typing.get_args(tp) if a is not type(None)]
    return [tp]


def error_of(messages: list[str], cls: type[CaseError] = CaseError) -> CaseError:
    """One error (of class ``cls``) for every message: its text is the first message, with
    ``(and N more errors)``, and its ``errors`` list holds them all (the CLI prints each)."""
    first = messages[0]
    more = len(messages) - 1
    if more:
        first += f" (and {more} more error{'s' * (more != 1)})"
    error = cls(first)
    error.errors = list(messages)
    return error
