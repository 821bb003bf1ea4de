"""The inputs of a case: its text, its overrides and every file it reads, with their digests.

A case reads files besides itself (the CSV of a ``tabulated`` law, the profile of a ``rail``
excitation: every ``file`` field of the case, relative to the case's directory). The
``inputs_sha256`` of a case is the SHA-256 of its text hash, its overrides and, for each such
file, its key path, the name the case gives it and the SHA-256 of its bytes, so it changes when
any of them changes. Results record it with the list of files (``input_files``); ``--resume``
refuses a checkpoint of other inputs, and a study task whose output was computed from other
inputs is not done (:func:`changed_file` names the file that changed).

The name the case gives a file, not the absolute path, enters the hash: a case directory moved
elsewhere with its files keeps its inputs hash.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

from pydantic import BaseModel

from sdsm.digest import file_sha256

UNREADABLE = ""
"""The ``sha256`` recorded for a file that cannot be read (building the case then fails)."""


@dataclass(frozen=True)
class InputFile:
    """One file a case reads: its key path (``laws.profile.file``), the name the case gives it,
    the resolved path and the SHA-256 of its bytes (:data:`UNREADABLE` when it cannot be
    read)."""

    key: str
    name: str
    path: str
    sha256: str

    def record(self) -> dict:
        return {"key": self.key, "name": self.name, "path": self.path, "sha256": self.sha256}


@dataclass(frozen=True)
class Inputs:
    """The files of a case and the hash of all its inputs."""

    files: tuple[InputFile, ...]
    sha256: str

    def records(self) -> str:
        """The files as JSON text (what results and checkpoints store as ``input_files``)."""
        return json.dumps([f.record() for f in self.files])


def file_fields(case) -> list[tuple[str, str]]:
    """``(key path, file name)`` of every ``file`` field of the validated case, in document
    order."""
    found: list[tuple[str, str]] = []

    def walk(node, key: str) -> None:
        if isinstance(node, BaseModel):
            for name in type(node).model_fields:
                value = getattr(node, name)
                if name == "file" and isinstance(value, (str, Path)):
                    found.append((f"{key}.file".lstrip("."), str(value)))
                else:
                    walk(value, f"{key}.{name}")
        elif isinstance(node, dict):
            for name, value in node.items():
                walk(value, f"{key}.{name}")
        elif isinstance(node, (list, tuple)):
            for i, value in enumerate(node):
                walk(value, f"{key}.{getattr(value, 'id', None) or i}")

    walk(case, "")
    return found


def case_inputs(doc) -> Inputs:
    """The :class:`Inputs` of a :class:`~sdsm.case.CaseDocument`, the files hashed now."""
    files = []
    for key, name in file_fields(doc.case):
        path = Path(doc.base_dir) / name  # as the laws resolve it (an absolute name stays)
        try:
            digest = file_sha256(path)
        except OSError:
            digest = UNREADABLE
        files.append(InputFile(key, name, str(path.absolute()), digest))
    return Inputs(tuple(files), inputs_sha256(doc.sha256, doc.overrides, files))


def inputs_sha256(case_sha256: str, overrides, files) -> str:
    """The hash of a case's inputs (module docstring)."""
    text = json.dumps({"case_sha256": case_sha256, "overrides": list(overrides),
                       "files": [[f.key, f.name, f.sha256] for f in files]}, sort_keys=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def changed_file(records) -> str | None:
    """The first recorded file (``input_files`` as stored: JSON text or a list of dicts with
    ``path`` and ``sha256``) whose bytes are now different, as ``'<name> (<path>)'``; None
    when all are unchanged. A malformed record counts as changed."""
    try:
        items = json.loads(records) if isinstance(records, (str, bytes)) else records
        entries = [(str(r["name"]), str(r["path"]), str(r["sha256"])) for r in items]
    except (TypeError, ValueError, KeyError):
        return "the input_files record (unreadable)"
    for name, path, digest in entries:
        try:
            now = file_sha256(path)
        except OSError:
            now = UNREADABLE
        if now != digest:
            return f"{name} ({path})"
    return None


__all__ = ["InputFile", "Inputs", "case_inputs", "changed_file", "file_fields", "inputs_sha256"]
