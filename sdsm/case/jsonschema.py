"""The JSON Schema of case files, published as ``schemas/case.schema.json`` for editors.

A YAML case can point editors at it with a first line
``# yaml-language-server: $schema=../schemas/case.schema.json``.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from sdsm.case.schema import SCHEMA_VERSION, Case

JSON_SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"
SCHEMA_ID = f"urn:sdsm:case-schema:v{SCHEMA_VERSION}"


def case_json_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a case file.

    Returns
    -------
    dict
        ``Case.model_json_schema()`` headed by ``$schema``, ``$id`` and ``title``.
    """
    schema = Case.model_json_schema()
    schema.pop("title", None)
    return {
        "$schema": JSON_SCHEMA_DIALECT,
        "$id": SCHEMA_ID,
        "title": f"sdsm case file (schema_version {SCHEMA_VERSION})",
        **schema,
    }


def case_schema_text() -> str:
    """:func:`case_json_schema` as the text written to ``schemas/case.schema.json``."""
    return json.dumps(case_json_schema(), indent=2, sort_keys=False) + "\n"


def write_case_schema(path: str | Path) -> Path:
    """Write the case JSON Schema to ``path`` (UTF-8, 2-space indent, final newline).

    Returns
    -------
    Path
        The path written.
    """
    path = Path(path)
    path.write_text(case_schema_text(), encoding="utf-8")
    return path
