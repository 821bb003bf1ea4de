"""Safe YAML reading that remembers where every key is, and YAML writing of case data.

:func:`parse_yaml` has ``yaml.safe_load`` semantics (plain data only: no Python object tags)
and returns, beside the data, the 1-based line of every mapping key and sequence item, indexed
by its key path (``('components', 0, 'linear_density') -> 14``), so that validation messages
can point into the file. Duplicate keys in a mapping are an error, not "last one wins".

Numbers like ``1e3`` or ``2.5e-4`` are read as floats (YAML 1.2, as editors read them); plain
PyYAML would read them as strings.
"""
from __future__ import annotations

import copy
import functools
import re
from typing import Any

import yaml

from sdsm.errors import CaseError

KeyPath = tuple  # of str (mapping keys) and int (sequence indices)


class LineIndex(dict):
    """1-based line of each key path (a ``dict``), and :attr:`texts`: the source spelling of
    each boolean scalar by key path (``mass: yes`` -> ``'yes'``), so that a message can quote
    what the file says rather than ``true``."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.texts: dict[KeyPath, str] = {}

MAX_NODES = 1_000_000
"""Most nodes of a document counted as expanded: an alias counts as the size of what it
names, computed without expanding it (:func:`expanded_size`), so an alias bomb is refused
before anything is built."""

MAX_DEPTH = 64
"""Deepest nesting of mappings and lists (a case needs about eight levels)."""

MAX_INT_DIGITS = 400
"""Longest integer literal [characters]: beyond the float range (about 1.8e308) anyway."""

_MERGE_TAG = "tag:yaml.org,2002:merge"
_TAG_PREFIX = "tag:yaml.org,2002:"
_BOOL_TAG = "tag:yaml.org,2002:bool"


class LimitError(yaml.MarkedYAMLError):
    """A document over one of the limits (:data:`MAX_NODES`, :data:`MAX_DEPTH`,
    :data:`MAX_INT_DIGITS`); its ``problem`` says which."""

    def __init__(self, problem: str, mark):
        super().__init__(None, None, problem, mark)


def expanded_size(root: yaml.Node, limit: int = MAX_NODES, depth_limit: int = MAX_DEPTH) -> int:
    """Number of nodes of the document ``root`` once every alias is expanded, counted without
    expanding: each node's size is computed once (``1 +`` its children's sizes) and an alias
    adds the size of the node it names. A ``<<`` merge counts the whole merged mapping (an
    upper bound: merged keys may be overridden). Iterative, so no recursion limit applies.

    Raises
    ------
    LimitError
        When the size exceeds ``limit``, the nesting ``depth_limit``, or an alias names a
        node that contains it (a recursive document); marked at the node where it happens.
    """
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    open_nodes: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, children_done = stack.pop()
        key = id(node)
        if not children_done:
            if key in size:
                continue
            if key in open_nodes:
                raise LimitError("a recursive alias (a node containing itself); a case holds "
                                 "plain nested data", node.start_mark)
            open_nodes.add(key)
            if len(open_nodes) > depth_limit:
                raise LimitError(f"nested more than {depth_limit} levels deep",
                                 node.start_mark)
            stack.append((node, True))
            stack.extend((child, False) for child in _children(node) if id(child) not in size)
            continue
        children = _children(node)
        total = 1 + sum(size[id(child)] for child in children)
        size[key] = total
        depth[key] = 1 + max((depth[id(child)] for child in children), default=0)
        open_nodes.discard(key)
        if total > limit:
            raise LimitError(f"the document expands to more than {limit} nodes (through "
                             "aliases: each *name counts as what it names)", node.start_mark)
    return size[id(root)]


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [part for pair in node.value for part in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


class LineLoader(yaml.SafeLoader):
    """A :class:`yaml.SafeLoader` that records the line of every key and item.

    After :meth:`get_single_data`, :attr:`lines` maps key paths to 1-based lines,
    :attr:`texts` holds the source text of every boolean scalar by key path (``yes``, ``on``:
    for messages) and :attr:`duplicates` lists ``(parent_path, key, line, first_line)`` of
    repeated keys. The document is measured (:func:`expanded_size`) before it is indexed or
    constructed.
    """

    def __init__(self, stream: str):
        super().__init__(stream)
        self.lines: LineIndex = LineIndex()
        self.duplicates: list[tuple[KeyPath, Any, int, int]] = []
        self._visited = 0
        self._flattened: set[int] = set()

    def get_single_node(self) -> yaml.Node | None:
        self.get_event()  # stream start
        document = None
        if not self.check_event(yaml.StreamEndEvent):
            document = self.compose_document()
        if not self.check_event(yaml.StreamEndEvent):
            raise SecondDocumentError(self.get_event().start_mark)
        self.get_event()
        return document

    def construct_document(self, node: yaml.Node) -> Any:
        expanded_size(node)
        self.lines[()] = node.start_mark.line + 1
        self._index(node, (), set())
        return super().construct_document(node)

    def _index(self, node: yaml.Node, path: KeyPath, ancestors: set[int]) -> None:
        self._visited += 1
        if self._visited > MAX_NODES:  # merges can add a little to the measured size
            raise LimitError(f"the document expands to more than {MAX_NODES} nodes",
                             node.start_mark)
        if id(node) in ancestors:  # a recursive alias: construction handles it, indexing stops
            return
        if isinstance(node, yaml.ScalarNode):
            if node.tag == _BOOL_TAG:
                self.lines.texts[path] = node.value
        elif isinstance(node, yaml.MappingNode):
            if id(node) not in self._flattened:  # an aliased mapping is checked once
                self._check_duplicates(node, path)
                self.flatten_mapping(node)  # resolve `<<` merge keys, as construction will
                self._flattened.add(id(node))
            ancestors = ancestors | {id(node)}
            for key_node, value_node in node.value:
                key = self._key(key_node)
                if key is _UNHASHABLE:
                    continue
                self.lines[path + (key,)] = key_node.start_mark.line + 1
                self._index(value_node, path + (key,), ancestors)
        elif isinstance(node, yaml.SequenceNode):
            ancestors = ancestors | {id(node)}
            for i, item in enumerate(node.value):
                self.lines[path + (i,)] = item.start_mark.line + 1
                self._index(item, path + (i,), ancestors)

    def _key(self, key_node: yaml.Node) -> Any:
        if not isinstance(key_node, yaml.ScalarNode):
            return _UNHASHABLE  # complex keys: construction will reject them
        key = self.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError:
            return _UNHASHABLE
        return key

    def _check_duplicates(self, node: yaml.MappingNode, path: KeyPath) -> None:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            if key_node.tag == _MERGE_TAG:
                continue
            key = self._key(key_node)
            if key is _UNHASHABLE:
                continue
            line = key_node.start_mark.line + 1
            if key in seen:
                self.duplicates.append((path, key, line, seen[key]))
            else:
                seen[key] = line


_UNHASHABLE = object()


class UnsupportedTagError(yaml.constructor.ConstructorError):
    """A node has a tag outside plain YAML data (``!!python/object``, a custom ``!tag``)."""

    def __init__(self, tag: str, mark):
        if tag.startswith(_TAG_PREFIX):
            tag = "!!" + tag[len(_TAG_PREFIX):]
        super().__init__(None, None, f"unsupported YAML tag '{tag}'", mark)
        self.tag = tag


class SecondDocumentError(yaml.composer.ComposerError):
    """The stream holds more than one document."""

    def __init__(self, mark):
        super().__init__(None, None, "a case is one YAML document, found a second one", mark)


def _construct_undefined(loader: LineLoader, node: yaml.Node):
    raise UnsupportedTagError(node.tag, node.start_mark)


LineLoader.add_constructor(None, _construct_undefined)


def _construct_int(loader: LineLoader, node: yaml.Node):
    # Python refuses to read integers of more than 4300 digits (and a float field could not
    # hold one of more than 309): a bounded literal, refused with its line
    if len(node.value) > MAX_INT_DIGITS:
        raise LimitError(f"an integer of {len(node.value)} characters; at most "
                         f"{MAX_INT_DIGITS} (numbers end near 1.8e308)", node.start_mark)
    return yaml.constructor.SafeConstructor.construct_yaml_int(loader, node)


LineLoader.add_constructor("tag:yaml.org,2002:int", _construct_int)

# YAML 1.2 floats without a dot or without an exponent sign (`1e3`, `2.5e-4`, `1.0e3`).
LineLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


# The same loader on libyaml's parser (about ten times faster than PyYAML's pure-Python one;
# the constructor, resolvers and line index stay Python). parse_yaml uses it when libyaml is
# installed and the text cannot nest deeper than C's recursion handles safely (each level
# needs one of `[ { - ?` or a line break; libyaml's composer crashes past about 10^5 levels).
# Any error, or any other difference in what it accepts, falls back to LineLoader, so errors
# and their messages are exactly PyYAML's.
C_MAX_NESTING = 2000

if getattr(yaml, "__with_libyaml__", False):
    class _CLineLoader(yaml.cyaml.CParser, yaml.constructor.SafeConstructor,
                       yaml.resolver.Resolver):
        def __init__(self, stream: str):
            yaml.cyaml.CParser.__init__(self, stream)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
            self.lines: LineIndex = LineIndex()
            self.duplicates: list[tuple[KeyPath, Any, int, int]] = []
            self._visited = 0
            self._flattened: set[int] = set()

        def construct_document(self, node: yaml.Node) -> Any:
            expanded_size(node)
            self.lines[()] = node.start_mark.line + 1
            self._index(node, (), set())
            return yaml.constructor.SafeConstructor.construct_document(self, node)

        _index = LineLoader._index
        _key = LineLoader._key
        _check_duplicates = LineLoader._check_duplicates

    _CLineLoader.yaml_constructors = LineLoader.yaml_constructors
    _CLineLoader.yaml_implicit_resolvers = LineLoader.yaml_implicit_resolvers
else:  # pragma: no cover - PyYAML without libyaml
    _CLineLoader = None


def _c_loaded(text: str):
    """The libyaml loader after reading ``text`` (its data in ``.document``), or None."""
    if _CLineLoader is None or sum(map(text.count, "[{-?\n")) > C_MAX_NESTING:
        return None
    loader = _CLineLoader(text)
    try:
        loader.document = loader.get_single_data()
    except LimitError:  # measured on the same nodes the Python composer would build
        raise
    except Exception:  # noqa: BLE001 - LineLoader reads it again and reports the error
        return None
    finally:
        loader.dispose()
    return loader


def parse_yaml(text: str, name: str) -> tuple[Any, dict[KeyPath, int]]:
    """Parse one YAML document of plain data.

    Parameters
    ----------
    text : str
        The YAML text.
    name : str
        File name used in messages.

    Returns
    -------
    data : Any
        The document (``None`` when it is empty).
    lines : dict
        1-based line of every mapping key and sequence item by key path; ``()`` is the root.

    Raises
    ------
    CaseError
        ``<name>:<line>: invalid YAML: <problem>`` for syntax errors, unsupported tags and
        duplicate keys.
    """
    loader = None
    try:
        loader = _c_loaded(text)
        data = loader.document if loader is not None else None
        if loader is None:
            loader = LineLoader(text)
            data = loader.get_single_data()
    except LimitError as exc:
        raise CaseError(f"{_where(exc, name)}YAML over a limit: {exc.problem}") from None
    except UnsupportedTagError as exc:
        raise CaseError(
            f"{_where(exc, name)}unsupported YAML tag '{exc.tag}' (a case holds plain data "
            "only: mappings, lists, strings, numbers, booleans, null)"
        ) from None
    except yaml.MarkedYAMLError as exc:
        raise CaseError(f"{_where(exc, name)}invalid YAML: {_problem(exc)}") from None
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        raise CaseError(
            f"{name}:{line}: invalid YAML: control character U+{exc.character:04X} is not allowed"
        ) from None
    except yaml.YAMLError as exc:
        raise CaseError(f"{name}: invalid YAML: {exc}") from None
    except CaseError as exc:
        raise CaseError(f"{name}: {exc}") from None
    except RecursionError:  # PyYAML's composer recurses per level: find where, by events
        line = _too_deep(text)
        where = f"{name}:{line}: " if line else f"{name}: "
        raise CaseError(f"{where}YAML over a limit: nested more than {MAX_DEPTH} levels deep"
                        ) from None
    finally:
        if loader is not None:
            loader.dispose()
    if loader.duplicates:
        path, key, line, first = loader.duplicates[0]
        where = f"{format_key_path(data, path)}: " if path else ""
        raise CaseError(f"{name}:{line}: {where}duplicate key {key!r} (first at line {first})")
    return data, loader.lines


def _too_deep(text: str) -> int | None:
    """Line where the nesting of ``text`` first exceeds :data:`MAX_DEPTH` (the parser's events
    keep a stack, not a recursion), or None."""
    depth = 0
    try:
        for event in yaml.parse(text, Loader=yaml.SafeLoader):
            if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_DEPTH:
                    return event.start_mark.line + 1
            elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
    except yaml.YAMLError:
        return None
    return None


def parse_value(text: str) -> Any:
    """Parse a single YAML value (an override) with the same rules as case files.

    A study gives each of its cases a few overrides drawn from short lists of values, so the
    same texts come again and again: they are parsed once (a copy each time, the caller may
    change it; errors are not remembered and are raised again).

    Raises
    ------
    yaml.YAMLError
        When the text is not valid YAML or uses an unsupported tag.
    """
    return copy.deepcopy(_parsed(text))


@functools.lru_cache(maxsize=1024)
def _parsed(text: str) -> Any:
    loader = LineLoader(text)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


def dump_yaml(data: Any) -> str:
    """Block-style YAML of plain data, keys in their given order."""
    return yaml.safe_dump(
        data, sort_keys=False, allow_unicode=True, default_flow_style=False, width=100
    )


_ID = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")


def item_id(item: Any) -> str | None:
    """The ``id`` of a list item when it is a mapping with a well-formed string id."""
    if isinstance(item, dict):
        ident = item.get("id")
        if isinstance(ident, str) and _ID.match(ident):
            return ident
    return None


def format_key_path(data: Any, path: KeyPath) -> str:
    """The key path as users write it, list items with an ``id`` shown by their id.

    ``('components', 0, 'linear_density') -> 'components.hoist.linear_density'`` when item 0
    has ``id: hoist``; other items by index: ``'interfaces[2].points[1]'``.
    """
    out = ""
    node = data
    for seg in path:
        if isinstance(seg, int) and not isinstance(node, dict):
            ident = None
            if isinstance(node, list) and 0 <= seg < len(node):
                ident = item_id(node[seg])
                node = node[seg]
            else:
                node = None
            out += f".{ident}" if ident and out else f"[{seg}]"
        else:
            out += f".{seg}" if out else str(seg)
            node = node.get(seg) if isinstance(node, dict) else None
    return out


def _where(exc: yaml.MarkedYAMLError, name: str) -> str:
    mark = exc.problem_mark or exc.context_mark
    return f"{name}:{mark.line + 1}: " if mark is not None else f"{name}: "


def _problem(exc: yaml.MarkedYAMLError) -> str:
    problem = exc.problem or "syntax error"
    if exc.context and exc.context_mark is not None and exc.problem_mark is not None:
        if exc.context_mark.line != exc.problem_mark.line:
            return f"{problem} ({exc.context} at line {exc.context_mark.line + 1})"
    return f"{problem} ({exc.context})" if exc.context else problem
