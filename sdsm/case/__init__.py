"""The case file: its model, loading with one-line errors, overrides and the JSON Schema."""
from sdsm.case.jsonschema import case_json_schema, write_case_schema
from sdsm.case.loader import CaseDocument, case_from_text, load_case
from sdsm.case.overrides import apply_overrides
from sdsm.case.schema import Case

__all__ = [
    "Case",
    "CaseDocument",
    "apply_overrides",
    "case_from_text",
    "case_json_schema",
    "load_case",
    "write_case_schema",
]
