"""Command-line overrides ``--set key.path=value`` applied to case data before validation.

The key path is dotted. Items of a list are addressed by their ``id`` when they have one
(``components.hoist.linear_density=1.3``), else by integer index (``interfaces.0.points.1=car``).
The value is YAML (``1e3``, ``true``, ``[1, 2]``, ``{type: constant, value: 3}``).
"""
from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

import yaml

from sdsm.case.yamlio import KeyPath, format_key_path, item_id, parse_value
from sdsm.errors import CaseError


def apply_overrides(data: dict, overrides: Sequence[str]) -> dict:
    """Return a copy of ``data`` with each ``key.path=value`` override applied in order.

    Parameters
    ----------
    data : dict
        Case data as read from YAML (not modified).
    overrides : sequence of str
        ``key.path=value`` texts; later ones win.

    Returns
    -------
    dict
        New data. A key that does not exist may be set when its parent mapping exists (the
        validation then judges it).

    Raises
    ------
    CaseError
        ``--set <text>: <what is wrong>`` for a text without ``=``, a missing parent, an unknown
        list id or an index out of range (naming the known ids), or an invalid YAML value.
    """
    return apply_overrides_tracked(copy.deepcopy(data), overrides)[0]


def apply_overrides_tracked(
    data: dict, overrides: Sequence[str]
) -> tuple[dict, tuple[tuple[KeyPath, str], ...]]:
    """Like :func:`apply_overrides`, also returning ``(index key path, text)`` per override.

    Neither is ``data`` changed nor is the result a deep copy: the mappings and lists along each
    override's key path are copied as it descends, the rest is shared with ``data`` (for the
    loader, whose validation only reads the data: a study's cases are its base data under a few
    overrides each, and a deep copy of the whole case was the larger part of applying them)."""
    if isinstance(overrides, str):
        overrides = (overrides,)
    out = dict(data)
    applied = []
    for text in overrides:
        applied.append((_apply_one(out, text), text))
    return out, tuple(applied)


def _apply_one(data: dict, text: str) -> KeyPath:
    def fail(problem: str) -> CaseError:
        return CaseError(f"--set {text}: {problem}")

    if not isinstance(text, str) or "=" not in text:
        raise fail("expected key.path=value")
    key_text, _, value_text = text.partition("=")
    segments = key_text.strip().split(".")
    if not key_text.strip() or any(not s.strip() for s in segments):
        raise fail(f"bad key path '{key_text}' (expected names joined by dots)")
    segments = [s.strip() for s in segments]
    try:
        value = parse_value(value_text)
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise fail(f"value is not valid YAML: {problem}") from None

    node: Any = data
    path: list = []
    for depth, seg in enumerate(segments):
        last = depth == len(segments) - 1
        where = format_key_path(data, tuple(path)) or "the case"
        if isinstance(node, dict):
            if seg in node:
                key = seg
            elif last:
                node[seg] = value
                return tuple(path + [seg])
            else:
                known = ", ".join(str(k) for k in node) or "none"
                raise fail(f"no key '{seg}' in {where} (keys: {known})")
        elif isinstance(node, list):
            key = _list_index(node, seg)
            if key is None:
                raise fail(_no_item(node, seg, where))
        else:
            raise fail(f"{where} is {_kind(node)}, not a mapping or a list")
        path.append(key)
        if last:
            node[key] = value
            return tuple(path)
        child = node[key]
        if isinstance(child, (dict, list)):  # a copy to change, so that data stays as it was
            child = node[key] = dict(child) if isinstance(child, dict) else list(child)
        node = child
    raise AssertionError("unreachable")


def _list_index(items: list, seg: str) -> int | None:
    for i, item in enumerate(items):
        if item_id(item) == seg:
            return i
    if seg.lstrip("-").isdigit():
        index = int(seg)
        if 0 <= index < len(items):
            return index
    return None


def _no_item(items: list, seg: str, where: str) -> str:
    if seg.lstrip("-").isdigit():
        return f"index {seg} out of range ({where} has {len(items)} item{'s' * (len(items) != 1)})"
    ids = [i for i in map(item_id, items) if i]
    if ids:
        return f"no item '{seg}' in {where} (known ids: {', '.join(ids)})"
    return f"no item '{seg}' in {where} (its items have no ids: use an index)"


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    return f"a {type(value).__name__}"
