"""One task of a study: run one case and write its own files (never another task's).

A task writes ``<dir>/cases/<index>.h5`` (atomically, by :func:`sdsm.output.hdf5.write_result`)
when it succeeds, or ``<dir>/cases/<index>.error.json`` (message and exit code) when it fails, so
concurrent tasks never collide. :func:`task_state` tells from those files whether a task is
done (its output's ``case_sha256`` matches and ``complete`` is true), failed, partial (an output
that is incomplete, unreadable or of another case) or missing.
"""
from __future__ import annotations

import contextlib
import json
import os
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Optional

from sdsm.errors import SdsmError

EXIT_INTERNAL = 70

DONE, MISSING, FAILED, PARTIAL = "done", "missing", "failed", "partial"


class ManifestError(SdsmError):
    """A batch directory or manifest cannot be used as asked (exit code 2): no manifest, an index
    outside it, a manifest of another study or sdsm version."""

    exit_code = 2


@dataclass(frozen=True)
class TaskSpec:
    """Everything a worker needs to run one case (plain data: pickles to any process)."""

    index: int
    overrides: tuple[str, ...]
    case_sha256: str
    base_text: str
    base_name: str
    base_dir: str
    output: str
    error_path: str
    study_text: str
    study_sha256: str
    study_path: str
    modes_at: Optional[float] = None  # frozen time of the modal analysis, None: no modes


@dataclass(frozen=True)
class TaskOutcome:
    """What a task did: ``status`` is ``done`` or ``failed``; times in seconds."""

    index: int
    status: str
    message: str = ""
    exit_code: int = 0
    seconds: float = 0.0
    solver_seconds: float = 0.0


def case_paths(directory: str | os.PathLike, index: int) -> tuple[Path, Path]:
    """``(<dir>/cases/<index>.h5, <dir>/cases/<index>.error.json)``."""
    cases = Path(directory) / "cases"
    return cases / f"{index}.h5", cases / f"{index}.error.json"


def run_task(spec: TaskSpec) -> TaskOutcome:
    """Run one case and write its result (or its error record); never raises for case errors."""
    start = time.perf_counter()
    try:
        return _run(spec, start)
    except SdsmError as exc:
        message, code = " ".join(str(exc).split()), int(exc.exit_code)
    except Exception as exc:  # noqa: BLE001 - recorded, the other tasks go on
        message = f"internal error: {type(exc).__name__}: {' '.join(str(exc).split())}"
        code = EXIT_INTERNAL
    record = {"index": spec.index, "case_sha256": spec.case_sha256,
              "overrides": list(spec.overrides), "message": message, "exit_code": code}
    with contextlib.suppress(OSError):
        _write_json(Path(spec.error_path), record)
    return TaskOutcome(spec.index, FAILED, message, code, time.perf_counter() - start)


def _run(spec: TaskSpec, start: float) -> TaskOutcome:
    import sdsm.api as api
    from sdsm.output.hdf5 import write_result

    doc = api.case_from_text(spec.base_text, name=spec.base_name, base_dir=Path(spec.base_dir),
                             overrides=spec.overrides)
    if doc.sha256 != spec.case_sha256:
        raise ManifestError(f"task {spec.index}: the case text differs from the planned one "
                            f"(sha256 {doc.sha256[:12]}, planned {spec.case_sha256[:12]}); "
                            "re-plan the study")
    model = api.build(doc)
    result = api.run(model)
    modes = api.modes(model, at=spec.modes_at) if spec.modes_at is not None else None
    output = Path(spec.output)
    output.parent.mkdir(parents=True, exist_ok=True)
    write_result(result, doc, output, modes=modes, extra_attrs={
        "study_text": spec.study_text,
        "study_sha256": spec.study_sha256,
        "study_path": spec.study_path,
        "task_index": int(spec.index),
    })
    with contextlib.suppress(FileNotFoundError):
        os.unlink(spec.error_path)
    return TaskOutcome(spec.index, DONE, "completed", 0, time.perf_counter() - start,
                       float(result.stats.get("wall_time", 0.0)))


def task_state(spec: TaskSpec) -> tuple[str, str]:
    """``(state, detail)`` of a task from its files: done, failed, partial or missing."""
    output = Path(spec.output)
    if output.exists():
        problem = output_problem(output, spec.case_sha256, spec.modes_at)
        if problem is None:
            return DONE, ""
        failed = _error_record(spec)
        if failed is not None:
            return FAILED, failed["message"]
        return PARTIAL, problem
    failed = _error_record(spec)
    if failed is not None:
        return FAILED, failed["message"]
    return MISSING, ""


def output_problem(path: Path, case_sha256: str, modes_at: Optional[float]) -> Optional[str]:
    """Why the file at ``path`` is not a finished output of the case (None when it is)."""
    import h5py

    try:
        with h5py.File(path, "r") as f:
            if not bool(f.attrs.get("complete", False)):
                return "incomplete (no complete attribute)"
            sha = f.attrs.get("case_sha256", "")
            sha = sha.decode() if isinstance(sha, bytes) else str(sha)
            if sha != case_sha256:
                return f"an output of another case (case_sha256 {sha[:12]})"
            if modes_at is not None:
                if "modes" not in f:
                    return "has no /modes"
                if abs(float(f["modes"].attrs.get("time", float("nan"))) - modes_at) > 1e-12:
                    return "its /modes are of another time"
    except OSError as exc:
        return f"unreadable ({' '.join(str(exc).split())})"
    return None


def _error_record(spec: TaskSpec) -> Optional[dict]:
    try:
        record = json.loads(Path(spec.error_path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(record, dict) or record.get("case_sha256") != spec.case_sha256:
        return None
    return record


def error_record(spec: TaskSpec) -> Optional[dict]:
    """The recorded error of a failed task (message, exit_code), or None."""
    return _error_record(spec)


def _write_json(path: Path, data) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, json.dumps(data, indent=2) + "\n")


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``path`` and rename it onto ``path``, so
    concurrent readers never see a partial file (mode 0644)."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def outcome_dict(outcome: TaskOutcome) -> dict:
    return asdict(outcome)
