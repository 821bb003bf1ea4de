"""Loading a case: file -> YAML data (+ overrides) -> validated :class:`Case`.

Every failure is a :class:`~sdsm.errors.CaseError` with a one-line message naming the file, the
line and the key path; :attr:`CaseError.errors` (set here) lists all problems found.
"""
from __future__ import annotations

import contextlib
import hashlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from sdsm.case.messages import error_of, validation_messages
from sdsm.case.overrides import apply_overrides_tracked
from sdsm.case.schema import Case
from sdsm.case.yamlio import KeyPath, dump_yaml, parse_yaml
from sdsm.errors import CaseError
from sdsm.laws.files import read_regular

MAX_CASE_BYTES = 5 * 1024 * 1024
"""Largest case file accepted [bytes]."""


@dataclass(frozen=True)
class CaseDocument:
    """A validated case with the text it came from.

    Attributes
    ----------
    case : Case
        The validated case.
    text : str
        The case as YAML after overrides (the original text when there are none); this is
        what results record. Written on first use (validating the cases of a study never
        needs it).
    source : str
        The original file text.
    path : Path or None
        The case file, ``None`` for a case given as text.
    overrides : tuple of str
        The ``key.path=value`` overrides applied, in order.
    sha256 : str
        Hex SHA-256 of :attr:`text` (UTF-8).
    base_dir : Path
        Directory that relative paths in the case (CSV laws) are relative to.
    lines : mapping
        1-based line in :attr:`source` of each key path (``('components', 0, 'mass')``), for
        messages of later stages.
    data : Any
        The document after overrides that :attr:`case` was validated from (``None`` without
        overrides): what :attr:`text` is written from.
    """

    case: Case
    source: str
    path: Path | None
    overrides: tuple[str, ...]
    base_dir: Path
    lines: Mapping[KeyPath, int] = field(default_factory=dict, repr=False, compare=False)
    data: Any = field(default=None, repr=False, compare=False)

    @cached_property
    def text(self) -> str:
        return dump_yaml(self.data) if self.overrides else self.source

    @cached_property
    def sha256(self) -> str:
        return hashlib.sha256(self.text.encode("utf-8")).hexdigest()

    @cached_property
    def inputs(self):
        """The files the case reads and the hash of all its inputs
        (:class:`~sdsm.case.inputs.Inputs`), the files hashed on first use: a run takes it
        before it builds the model, so it describes the files the model was built from."""
        from sdsm.case.inputs import case_inputs

        return case_inputs(self)


def load_case(path: str | Path, overrides: Sequence[str] = ()) -> CaseDocument:
    """Read, override and validate a case file.

    Parameters
    ----------
    path : str or Path
        The YAML case file (at most 5 MB, UTF-8).
    overrides : sequence of str
        ``key.path=value`` texts applied before validation (see :func:`apply_overrides`).

    Returns
    -------
    CaseDocument

    Raises
    ------
    CaseError
        When the file cannot be read, is not YAML, or is not a valid case.
    """
    path = Path(path)
    with _all_errors():
        text = _read_text(path)
        return _document(
            text, name=str(path), path=path, base_dir=path.parent, overrides=overrides
        )


def case_from_text(
    text: str,
    *,
    name: str = "<string>",
    base_dir: Path | None = None,
    overrides: Sequence[str] = (),
) -> CaseDocument:
    """Validate a case given as YAML text (notebooks, tests).

    Parameters
    ----------
    text : str
        The YAML case.
    name : str
        Shown in messages in place of a file name.
    base_dir : Path, optional
        Directory for relative paths in the case; default the current working directory.
    overrides : sequence of str
        ``key.path=value`` texts applied before validation.

    Returns
    -------
    CaseDocument

    Raises
    ------
    CaseError
        When the text is too large, is not YAML, or is not a valid case.
    """
    return case_variants(text, name=name, base_dir=base_dir)(overrides)


def case_variants(
    text: str, *, name: str = "<string>", base_dir: Path | None = None
) -> Callable[[Sequence[str]], CaseDocument]:
    """``overrides -> case_from_text(text, name=name, base_dir=base_dir, overrides=overrides)``
    (the same document or the same error) with ``text`` parsed once, at the first call that
    gets that far: the cases of a study are its base text under different overrides."""
    parsed: list = []

    def variant(overrides: Sequence[str] = ()) -> CaseDocument:
        with _all_errors():
            if not isinstance(text, str):
                raise CaseError(f"{name}: expected the case as text, got {type(text).__name__}")
            if len(text.encode("utf-8", "surrogatepass")) > MAX_CASE_BYTES:
                raise CaseError(f"{name}: case text is larger than {_megabytes(MAX_CASE_BYTES)}")
            base = Path.cwd() if base_dir is None else Path(base_dir)
            if not parsed:
                parsed.append(parse_yaml(text.removeprefix("\ufeff"), name))
            return _validated(text, *parsed[0], name=name, path=None, base_dir=base,
                              overrides=overrides)

    return variant


def _document(
    source: str, *, name: str, path: Path | None, base_dir: Path, overrides: Sequence[str]
) -> CaseDocument:
    data, lines = parse_yaml(source.removeprefix("\ufeff"), name)
    return _validated(source, data, lines, name=name, path=path, base_dir=base_dir,
                      overrides=overrides)


def _validated(source: str, data: Any, lines, *, name: str, path: Path | None, base_dir: Path,
               overrides: Sequence[str]) -> CaseDocument:
    """The document of the parsed ``source`` under ``overrides`` (``data`` is not changed:
    overrides apply to a copy, validation only reads it)."""
    if isinstance(overrides, str):
        overrides = (overrides,)
    overrides = tuple(overrides)
    if data is None:
        raise _error([f"{name}: the case file is empty"])
    if not isinstance(data, dict):
        raise _error([
            f"{name}:{lines.get((), 1)}: a case must be a mapping of keys (name, components, "
            f"solver, ...), got {_kind(data)}"
        ])
    data, applied = apply_overrides_tracked(data, overrides) if overrides else (data, ())
    try:
        case = Case.model_validate(data)
    except ValidationError as exc:
        raise _error(
            validation_messages(exc, data, name=name, lines=lines, overrides=applied, model=Case)
        ) from None
    return CaseDocument(
        case=case,
        source=source,
        path=path,
        overrides=overrides,
        base_dir=base_dir,
        lines=lines,
        data=data if overrides else None,
    )


def _read_text(path: Path) -> str:
    raw = read_regular(path, MAX_CASE_BYTES, str(path), "case file")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise CaseError(
            f"{path}:{line}: not UTF-8 text (byte 0x{raw[exc.start]:02x}); save the case file "
            "as UTF-8"
        ) from None


@contextlib.contextmanager
def _all_errors():
    """Give every :class:`CaseError` raised inside an ``errors`` list (one message or many)."""
    try:
        yield
    except CaseError as exc:
        if not isinstance(getattr(exc, "errors", None), list):
            exc.errors = [str(exc)]
        raise


def _error(messages: list[str]) -> CaseError:
    return error_of(messages, CaseError)


def _megabytes(n: int) -> str:
    return f"{n / 2**20:g} MB"


def _kind(value: Any) -> str:
    if isinstance(value, list):
        return "a list"
    if isinstance(value, str):
        return f"the text {value[:30]!r}"
    return f"{type(value).__name__} {value!r}"[:40]
