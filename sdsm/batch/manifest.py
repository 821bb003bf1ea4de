"""Batch directories: the manifest of a planned study and its tasks.

Layout of a batch directory (``sdsm batch plan STUDY -o DIR`` or ``sdsm sweep -o DIR``)::

    DIR/manifest.json            the plan: study text and sha256, base case text, sdsm version,
                                 one task per case (index, overrides, values, case sha256)
    DIR/cases/<index>.h5         the result of task <index> (written by that task only)
    DIR/cases/<index>.error.json the error of a failed task (message, exit_code)
    DIR/summary.csv, summary.h5  parameters x metrics of every task (sdsm batch gather)
    DIR/job.sbatch, DIR/logs/    the SLURM script and its logs (sdsm batch slurm)

Tasks are rebuilt from the manifest's own copy of the base case text, so editing the case file
after planning does not change what the tasks run; a changed study file is an error (re-plan).
"""
from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Optional

from sdsm.batch.study import Study, StudyDocument, StudyPlan
from sdsm.batch.tasks import ManifestError, TaskSpec, _write_json, case_paths
from sdsm.output.atomic import Artefact, text_starting

MANIFEST_NAME = "manifest.json"
MANIFEST_FORMAT = "sdsm-batch-manifest"
MANIFEST = Artefact("batch manifest", text_starting(r'\{\s*"format": "' + MANIFEST_FORMAT + '"'))
"""A manifest sdsm wrote (its first key is the format)."""
SCRIPT = Artefact("job script", text_starting(r"#![^\n]*\n# sdsm job array"))
"""A job script sdsm wrote (its second line says so)."""
MANIFEST_VERSION = 1

# (variable, offset added to get a 0-based index), in the order they are looked at
INDEX_VARIABLES = (
    ("SLURM_ARRAY_TASK_ID", 0),
    ("PBS_ARRAYID", 0),
    ("PBS_ARRAY_INDEX", 0),
    ("LSB_JOBINDEX", -1),
    ("SGE_TASK_ID", -1),
)


def _version() -> str:
    from sdsm._version import __version__

    return __version__


@dataclass(frozen=True)
class Manifest:
    """A loaded manifest and the directory it is in."""

    directory: Path
    data: dict

    @property
    def tasks(self) -> list[dict]:
        return self.data["tasks"]

    @property
    def study(self) -> Study:
        from sdsm.case.yamlio import parse_yaml

        text = self.data["study"]["text"]
        data, _ = parse_yaml(text.removeprefix("\ufeff"), self.data["study"]["path"])
        return Study.model_validate(data)

    @property
    def parameter_paths(self) -> list[str]:
        return list(self.data["parameters"])

    def spec(self, task: dict) -> TaskSpec:
        output, error = case_paths(self.directory, int(task["index"]))
        base = self.data["base"]
        study = self.data["study"]
        return TaskSpec(
            index=int(task["index"]), overrides=tuple(task["overrides"]),
            case_sha256=task["case_sha256"], base_text=base["text"], base_name=base["path"],
            base_dir=str(Path(base["path"]).parent), output=str(output), error_path=str(error),
            study_text=study["text"], study_sha256=study["sha256"], study_path=study["path"],
            modes_at=task.get("modes_at"))

    def specs(self) -> list[TaskSpec]:
        return [self.spec(t) for t in self.tasks]


def manifest_data(plan: StudyPlan) -> dict:
    """The manifest (plain JSON data) of a validated plan."""
    doc = plan.study
    modal, modal_time = doc.study.modal_time
    tasks = []
    for case in plan.cases:
        modes_at = None
        if modal:
            modes_at = float(modal_time if modal_time is not None
                             else case.doc.case.solver.start_time)
        tasks.append({"index": case.index, "overrides": list(case.overrides),
                      "values": [_json_value(v) for v in case.values],
                      "case_sha256": case.sha256, "modes_at": modes_at})
    return {
        "format": MANIFEST_FORMAT,
        "format_version": MANIFEST_VERSION,
        "sdsm_version": _version(),
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds").replace("+00:00", "Z"),
        "study": {"name": doc.name, "path": os.path.abspath(doc.path), "sha256": doc.sha256,
                  "text": doc.text},
        "base": {"path": os.path.abspath(doc.base_path), "sha256": doc.base_sha256,
                 "text": doc.base_text},
        "parameters": list(plan.parameter_paths),
        "metrics": [m.name for m in doc.study.metrics],
        "tasks": tasks,
    }


def _json_value(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    return v


def write_manifest(plan: StudyPlan, directory: str | os.PathLike, *,
                   force: bool = False) -> Manifest:
    """Write ``DIR/manifest.json`` for ``plan`` (creating DIR and DIR/cases) and return it.

    Re-planning into a directory replaces its manifest (another file at that path only with
    ``force``); existing case outputs stay and are reused when their case sha256 still
    matches.
    """
    from sdsm.errors import OutputError

    directory = Path(directory)
    data = manifest_data(plan)
    try:
        (directory / "cases").mkdir(parents=True, exist_ok=True)
        _write_json(directory / MANIFEST_NAME, data, MANIFEST, force)
    except OSError as exc:
        raise OutputError(f"cannot write the manifest to {directory / MANIFEST_NAME}: "
                          f"{exc.strerror or exc}") from None
    return Manifest(directory, data)


def load_manifest(directory: str | os.PathLike, *, check_study: bool = True) -> Manifest:
    """Read ``DIR/manifest.json`` and check it is usable by this sdsm for the current study.

    Raises
    ------
    ManifestError
        No manifest, not a manifest, written by another sdsm version, or the study file it was
        planned from has changed since (a manifest of another study).
    """
    directory = Path(directory)
    path = directory / MANIFEST_NAME
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        if not directory.is_dir():
            raise ManifestError(f"{directory}: no such batch directory (create it with "
                                "sdsm batch plan STUDY.yaml -o DIR)") from None
        raise ManifestError(f"{directory}: no {MANIFEST_NAME} (create it with sdsm batch plan "
                            "STUDY.yaml -o DIR)") from None
    except (OSError, ValueError) as exc:
        raise ManifestError(f"{path}: not a readable manifest ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != MANIFEST_FORMAT:
        raise ManifestError(f"{path}: not an sdsm batch manifest")
    if data.get("format_version") != MANIFEST_VERSION:
        raise ManifestError(f"{path}: manifest format version {data.get('format_version')}, "
                            f"this sdsm reads version {MANIFEST_VERSION}; re-plan the study")
    if data.get("sdsm_version") != _version():
        raise ManifestError(f"{path}: planned with sdsm {data.get('sdsm_version')}, this is sdsm "
                            f"{_version()}; re-plan with sdsm batch plan (results of different "
                            "versions are not mixed)")
    study = data["study"]
    text_sha = hashlib.sha256(study["text"].encode("utf-8")).hexdigest()
    if text_sha != study["sha256"]:
        raise ManifestError(f"{path}: the study text does not match its sha256 (edited by "
                            "hand?); re-plan the study")
    if check_study:
        study_path = Path(study["path"])
        try:
            on_disk = hashlib.sha256(study_path.read_bytes()).hexdigest()
        except OSError:
            on_disk = None  # the study file is gone: the manifest's copy is used
        if on_disk is not None and on_disk != study["sha256"]:
            raise ManifestError(
                f"{path}: manifest of another study: planned from {study_path} with sha256 "
                f"{study['sha256'][:12]}, the file now has sha256 {on_disk[:12]}; re-plan with "
                f"sdsm batch plan {study_path} -o {directory}")
    return Manifest(directory, data)


def check_same_study(directory: str | os.PathLike, doc: StudyDocument) -> None:
    """Refuse to plan ``doc`` into a directory that holds a manifest of a different study file
    (another path); the same study file (edited or not) may be re-planned."""
    path = Path(directory) / MANIFEST_NAME
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return
    old = (data.get("study") or {}).get("path")
    if old and os.path.abspath(old) != os.path.abspath(doc.path):
        raise ManifestError(f"{path}: manifest of another study ({old}); plan {doc.path} into "
                            "another directory")


# --------------------------------------------------------------------------- indices
def env_index() -> Optional[tuple[int, str]]:
    """``(0-based index, variable)`` from the first array-job variable set, or None."""
    for name, offset in INDEX_VARIABLES:
        value = os.environ.get(name, "").strip()
        if value and value.lstrip("-").isdigit():
            return int(value) + offset, name
    return None


def select_tasks(manifest: Manifest, index: Optional[int], chunk: Optional[int]
                 ) -> tuple[list[dict], str]:
    """The tasks of array index ``index`` (taken from the environment when None) and a label."""
    source = "--index"
    if index is None:
        found = env_index()
        if found is None:
            names = ", ".join(n for n, _ in INDEX_VARIABLES)
            raise ManifestError(f"no task index: give --index I or run inside an array job "
                                f"(none of {names} is set)")
        index, source = found
    n = len(manifest.tasks)
    if chunk is not None:
        if chunk < 1:
            raise ManifestError(f"--chunk {chunk}: must be >= 1")
        chunks = math.ceil(n / chunk)
        if not 0 <= index < chunks:
            raise ManifestError(f"index {index} (from {source}) outside the manifest "
                                f"{manifest.directory / MANIFEST_NAME}: {n} tasks in {chunks} "
                                f"chunks of {chunk}, indices 0-{chunks - 1}")
        return manifest.tasks[index * chunk:(index + 1) * chunk], f"chunk {index}"
    if not 0 <= index < n:
        raise ManifestError(f"index {index} (from {source}) outside the manifest "
                            f"{manifest.directory / MANIFEST_NAME}: {n} tasks, indices 0-{n - 1}")
    return [manifest.tasks[index]], f"task {index}"


def ranges(indices) -> str:
    """``[0, 1, 2, 5, 7, 8] -> '0-2,5,7-8'`` ('-' when empty)."""
    indices = sorted(indices)
    if not indices:
        return "-"
    out = []
    start = prev = indices[0]
    for i in indices[1:]:
        if i == prev + 1:
            prev = i
            continue
        out.append(f"{start}-{prev}" if prev > start else f"{start}")
        start = prev = i
    out.append(f"{start}-{prev}" if prev > start else f"{start}")
    return ",".join(out)


# --------------------------------------------------------------------------- SLURM
MAX_ARRAY_SIZE = 1001
"""SLURM's default MaxArraySize: array indices must be below it."""


def slurm_script(manifest: Manifest, *, throttle: Optional[int] = None, time: str = "01:00:00",
                 mem: str = "2G", partition: Optional[str] = None, chunk: Optional[int] = None,
                 cpus: int = 1, python: Optional[str] = None) -> str:
    """The text of an ``sbatch`` script running every task of the manifest as a job array."""
    import re
    import shlex
    import sys

    n = len(manifest.tasks)
    if chunk is not None and chunk < 1:
        raise ManifestError(f"--chunk {chunk}: must be >= 1")
    size = math.ceil(n / chunk) if chunk else n
    if size > MAX_ARRAY_SIZE:
        raise ManifestError(f"{n} tasks make an array of {size}, more than SLURM's default "
                            f"MaxArraySize {MAX_ARRAY_SIZE}: use --chunk K (K >= "
                            f"{math.ceil(n / MAX_ARRAY_SIZE)})")
    if not re.fullmatch(r"(\d+-)?\d{1,3}(:\d{2}){0,2}", time):
        raise ManifestError(f"--time {time}: expected HH:MM:SS (or D-HH:MM:SS)")
    if not re.fullmatch(r"\d+[KMGT]?", mem):
        raise ManifestError(f"--mem {mem}: expected a size like 2G or 500M")
    if throttle is not None and throttle < 1:
        raise ManifestError(f"--throttle {throttle}: must be >= 1")
    directory = Path(os.path.abspath(manifest.directory))
    array = f"0-{size - 1}" + (f"%{throttle}" if throttle else "")
    name = manifest.data["study"]["name"]
    lines = [
        "#!/bin/bash",
        f"# sdsm job array for study {name}: {n} tasks"
        + (f" in {size} chunks of {chunk}" if chunk else "") + ".",
        f"# Submit: sbatch {shlex.quote(str(directory / 'job.sbatch'))}",
        f"# Then:   sdsm batch status {shlex.quote(str(directory))}; "
        f"sdsm batch gather {shlex.quote(str(directory))}",
        f"#SBATCH --job-name=sdsm-{name}",
        f"#SBATCH --array={array}",
        f"#SBATCH --time={time}",
        f"#SBATCH --mem={mem}",
        "#SBATCH --ntasks=1",
        f"#SBATCH --cpus-per-task={cpus}",
    ]
    if partition:
        lines.append(f"#SBATCH --partition={partition}")
    lines += [
        f"#SBATCH --chdir={directory}",
        f"#SBATCH --output={directory}/logs/%A_%a.out",
        "set -euo pipefail",
        "export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1} "
        "OPENBLAS_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1} MKL_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}",
        " ".join([shlex.quote(python or sys.executable), "-m", "sdsm.cli.app", "batch", "run",
                  shlex.quote(str(directory))] + (["--chunk", str(chunk)] if chunk else [])),
        "",
    ]
    return "\n".join(lines)
