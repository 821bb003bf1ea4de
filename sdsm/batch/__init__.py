"""Parameter studies: study files, their expansion into cases, local and distributed sweeps,
HPC job arrays (plan / run / status / gather), summaries and plots.

A study is a base case plus parameters (dotted key paths as in ``--set``) and named scalar
metrics; see :mod:`sdsm.batch.study`. ``sdsm sweep`` runs it on a local process pool or a Dask
cluster (:mod:`sdsm.batch.sweep`); ``sdsm batch`` plans it into a manifest that job arrays run
task by task (:mod:`sdsm.batch.manifest`, :mod:`sdsm.batch.tasks`, :mod:`sdsm.batch.summary`).
Names are imported on first use, so importing the CLI stays fast.
"""
_NAMES = {
    "Metric": "study", "Parameter": "study", "PlannedCase": "study", "Study": "study",
    "StudyDocument": "study", "StudyError": "study", "StudyPlan": "study", "expand": "study",
    "load_study": "study", "plan_study": "study", "study_json_schema": "study",
    "sweep": "sweep", "SweepReport": "sweep",
    "load_manifest": "manifest", "write_manifest": "manifest",
    "gather": "summary", "batch_status": "summary",
}

__all__ = sorted(_NAMES) + ["is_study_file"]


def is_study_file(path) -> bool:
    """Whether ``path`` reads as a study (a mapping with ``base`` and without ``components``);
    False for anything unreadable, which the case loader then reports. Light: ``sdsm
    validate`` asks it of every file before loading a case."""
    from pathlib import Path

    from sdsm.case.loader import MAX_CASE_BYTES
    from sdsm.case.yamlio import parse_yaml
    from sdsm.errors import SdsmError

    path = Path(path)
    try:
        if not path.is_file() or path.stat().st_size > MAX_CASE_BYTES:
            return False
        data, _ = parse_yaml(path.read_bytes().decode("utf-8").removeprefix("\ufeff"),
                             str(path))
    except (OSError, UnicodeDecodeError, SdsmError):
        return False
    return isinstance(data, dict) and "base" in data and "components" not in data


def __getattr__(name: str):
    if name in _NAMES:
        import importlib

        return getattr(importlib.import_module(f"sdsm.batch.{_NAMES[name]}"), name)
    raise AttributeError(f"module 'sdsm.batch' has no attribute {name!r}")
