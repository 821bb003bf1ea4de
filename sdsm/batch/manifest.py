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

The manifest is checked before use: its structure (every field of the expected type, task
indices 0, 1, ...), its study name (:data:`NAME_PATTERN`) and paths (absolute), and
``digests``, the sha256 of each of its own fields (``study.name``,
``tasks[3]``, ...), so a hand-edited manifest is refused with the field that changed. Values
written into a job script are validated again there and quoted (:func:`slurm_script`).
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import re
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Optional

from sdsm.batch.study import NAME_PATTERN, Study, StudyDocument, StudyPlan
from sdsm.batch.tasks import ManifestError, TaskSpec, case_paths, write_json
from sdsm.case.loader import MAX_CASE_BYTES
from sdsm.errors import CaseError, PhysicsError
from sdsm.laws.files import read_regular
from sdsm.output.atomic import Artefact, text_starting

MANIFEST_NAME = "manifest.json"
MANIFEST_FORMAT = "sdsm-batch-manifest"
MANIFEST = Artefact("batch manifest", text_starting(r'\{\s*"format": "' + MANIFEST_FORMAT + '"'))
"""A manifest sdsm wrote (its first key is the format)."""
SCRIPT = Artefact("job script", text_starting(r"#![^\n]*\n# sdsm job array"))
"""A job script sdsm wrote (its second line says so)."""
MANIFEST_VERSION = 1

PARTITION_PATTERN = re.compile(r"[A-Za-z0-9._-]{1,64}(,[A-Za-z0-9._-]{1,64}){0,15}", re.ASCII)
SHA256_PATTERN = re.compile(r"[0-9a-f]{64}", re.ASCII)
NOT_AN_ARRAY = "undefined"
"""What SGE (and some PBS) put in the index variable of a job that is not an array job."""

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

    @property
    def problems(self) -> list[str]:
        """``case <index> (<overrides>): <message>`` of each task with a physics problem found
        when planning (it runs all the same and is recorded as failed)."""
        return [f"case {t['index']} ({', '.join(t['overrides']) or 'the base case'}): "
                f"{t['problem']['message']}" for t in self.tasks if t.get("problem")]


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
                      "case_sha256": case.sha256, "modes_at": modes_at,
                      "problem": None if case.problem is None else {
                          "message": case.problem, "exit_code": PhysicsError.exit_code}})
    data = {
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
    data["digests"] = field_digests(data)
    return data


def field_digests(data: dict) -> dict[str, str]:
    """sha256 of every field of a manifest but ``digests`` itself: one per member of the
    mappings (``study.name``), one per task (``tasks[3]``), one per other field."""
    def digest(value) -> str:
        text = json.dumps(value, sort_keys=True, ensure_ascii=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("ascii")).hexdigest()

    out: dict[str, str] = {}
    for key, value in data.items():
        if key == "digests":
            continue
        if isinstance(value, dict):
            out.update({f"{key}.{k}": digest(v) for k, v in value.items()})
            out[key] = digest(sorted(value))  # which members there are
        elif key == "tasks" and isinstance(value, list):
            out.update({f"tasks[{i}]": digest(t) for i, t in enumerate(value)})
            out[key] = digest(len(value))
        else:
            out[key] = digest(value)
    return out


def control_character(text: str) -> Optional[str]:
    """The first control or line-separator character of ``text`` (repr), or None."""
    import unicodedata

    for c in text:
        if unicodedata.category(c) in ("Cc", "Zl", "Zp"):
            return repr(c)
    return None


def check_path_text(path: str, what: str) -> Optional[str]:
    """Why ``path`` cannot go into a job script (None when it can): it must be absolute and
    free of control characters (a line break would end the line it is on, comments included,
    where quoting does not help)."""
    bad = control_character(path)
    if bad is not None:
        return f"{what} {path!r} holds the control character {bad}"
    if not os.path.isabs(path):
        return f"{what} {path!r} is not an absolute path"
    return None


def _check_structure(path: Path, data: dict) -> None:
    """Every field of a manifest of the expected type (a one-line :class:`ManifestError`
    naming the manifest and the field otherwise)."""
    replan = "re-plan the study (sdsm batch plan STUDY.yaml -o DIR)"

    def fail(key: str, expected: str, value: Any = None, missing: bool = False) -> None:
        problem = (f"missing, expected {expected}" if missing else
                   f"expected {expected}, got {_shown_value(value)}")
        raise ManifestError(f"{path}: {key}: {problem}; {replan}")

    def field(container: dict, key: str, where: str, kind, expected: str):
        if key not in container:
            fail(where, expected, missing=True)
        value = container[key]
        if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
            fail(where, expected, value)
        return value

    for part in ("study", "base"):
        section = field(data, part, part, dict, "a mapping (path, sha256, text)")
        for key in ("path", "sha256", "text"):
            value = field(section, key, f"{part}.{key}", str, "a string")
            if key == "sha256" and not SHA256_PATTERN.fullmatch(value):
                fail(f"{part}.sha256", "64 lowercase hexadecimal digits", value)
            if key == "path" and not os.path.isabs(value):  # never written into a script
                fail(f"{part}.path", "an absolute path", value)
    name = field(data["study"], "name", "study.name", str, "a study name")
    if not NAME_PATTERN.fullmatch(name):
        fail("study.name", "a study name of 1 to 64 letters, digits, '.', '_' or '-'", name)
    parameters = field(data, "parameters", "parameters", list, "a list of key paths")
    for i, p in enumerate(parameters):
        if not isinstance(p, str):
            fail(f"parameters[{i}]", "a key path (string)", p)
    metrics = field(data, "metrics", "metrics", list, "a list of metric names")
    for i, m in enumerate(metrics):
        if not isinstance(m, str):
            fail(f"metrics[{i}]", "a metric name (string)", m)
    tasks = field(data, "tasks", "tasks", list, "a list of tasks, one per case")
    for i, task in enumerate(tasks):
        where = f"tasks[{i}]"
        if not isinstance(task, dict):
            fail(where, "a mapping (index, overrides, values, case_sha256, modes_at)", task)
        index = field(task, "index", f"{where}.index", int, f"the integer {i} (the task's "
                      "position)")
        if index != i:
            fail(f"{where}.index", f"the integer {i} (the task's position)", index)
        overrides = field(task, "overrides", f"{where}.overrides", list,
                          "a list of key=value strings")
        if not all(isinstance(o, str) for o in overrides):
            fail(f"{where}.overrides", "a list of key=value strings", overrides)
        values = field(task, "values", f"{where}.values", list,
                       f"a list of {len(parameters)} parameter values")
        if len(values) != len(parameters):
            fail(f"{where}.values", f"a list of {len(parameters)} parameter values", values)
        sha = field(task, "case_sha256", f"{where}.case_sha256", str,
                    "64 lowercase hexadecimal digits")
        if not SHA256_PATTERN.fullmatch(sha):
            fail(f"{where}.case_sha256", "64 lowercase hexadecimal digits", sha)
        modes_at = task.get("modes_at")
        if modes_at is not None and (not isinstance(modes_at, (int, float))
                                     or isinstance(modes_at, bool)
                                     or not math.isfinite(modes_at)):
            fail(f"{where}.modes_at", "a time [s] or null", modes_at)
        problem = task.get("problem")
        if problem is not None and not (isinstance(problem, dict)
                                        and isinstance(problem.get("message"), str)
                                        and isinstance(problem.get("exit_code"), int)):
            fail(f"{where}.problem", "null or a mapping (message, exit_code)", problem)


def _check_digests(path: Path, data: dict) -> None:
    """The manifest's fields match their recorded sha256 (``digests``)."""
    recorded = data.get("digests")
    if not isinstance(recorded, dict):
        raise ManifestError(f"{path}: digests: missing (the sha256 of the manifest's fields); "
                            "re-plan the study (sdsm batch plan STUDY.yaml -o DIR)")
    actual = field_digests(data)
    for key in sorted(set(recorded) | set(actual), key=_field_order(data)):
        if recorded.get(key) != actual.get(key):
            what = ("added" if key not in recorded else "removed" if key not in actual
                    else "changed")
            raise ManifestError(f"{path}: {key}: {what} since the study was planned (it does "
                                "not match the manifest's digests: edited by hand?); re-plan the "
                                "study (sdsm batch plan STUDY.yaml -o DIR)")


def _field_order(data: dict):
    """Sort key of digest names: in the manifest's order, members before the mapping."""
    order = {key: i for i, key in enumerate(data)}

    def key(name: str):
        top = re.split(r"[.\[]", name, maxsplit=1)[0]
        index = re.search(r"\[(\d+)\]", name)
        return (order.get(top, len(order)), name == top, int(index.group(1)) if index else 0,
                name)

    return key


def _option(value: str) -> str:
    """A command-line value in a message: as given, or its repr when it holds control
    characters (the message stays one line)."""
    return value if value.isprintable() else _shown_value(value)


def _printed(value: Any) -> str:
    """A manifest's value in a message: as it is when printable, else its ``repr`` (a value
    edited to hold a newline must not break the message's one line)."""
    text = str(value)
    return text if text.isprintable() else _shown_value(value)


def _shown_value(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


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
        write_json(directory / MANIFEST_NAME, data, MANIFEST, force)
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
        raise ManifestError(f"{path}: manifest format version "
                            f"{_printed(data.get('format_version'))}, this sdsm reads version "
                            f"{MANIFEST_VERSION}; re-plan the study")
    if data.get("sdsm_version") != _version():
        raise ManifestError(f"{path}: planned with sdsm {_printed(data.get('sdsm_version'))}, "
                            f"this is sdsm {_version()}; re-plan with sdsm batch plan (results "
                            "of different versions are not mixed)")
    _check_structure(path, data)
    _check_digests(path, data)
    study = data["study"]
    text_sha = hashlib.sha256(study["text"].encode("utf-8")).hexdigest()
    if text_sha != study["sha256"]:
        raise ManifestError(f"{path}: the study text does not match its sha256 (edited by "
                            "hand?); re-plan the study")
    if check_study:
        study_path = Path(study["path"])
        try:  # a regular file only: the path may have been edited to name a device or FIFO
            on_disk = hashlib.sha256(read_regular(study_path, MAX_CASE_BYTES, str(study_path),
                                                  "study file")).hexdigest()
        except CaseError:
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
    """``(0-based index, variable)`` from the first array-job variable set, or None.

    Raises
    ------
    ManifestError
        The variable is set to something other than a non-negative integer (``undefined``,
        what SGE sets outside array jobs, counts as not set).
    """
    for name, offset in INDEX_VARIABLES:
        value = os.environ.get(name, "").strip()
        if not value or value == NOT_AN_ARRAY:
            continue
        if not re.fullmatch(r"[0-9]{1,9}", value):
            raise ManifestError(f"{name}={_shown_value(value)}: expected the array task index, a "
                                f"non-negative integer{' from 1' if offset else ''}")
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
    """The text of an ``sbatch`` script running every task of the manifest as a job array.

    Every value in it is checked against a strict pattern first (the study name against
    :data:`NAME_PATTERN`, the partition, time and memory against SLURM's forms, the batch
    directory and the Python executable: absolute, no control characters) and quoted with
    :func:`shlex.quote`, which sbatch also honours in ``#SBATCH`` lines; ``%`` in the directory
    is doubled in ``--output`` (``%A`` there is a file-name pattern). So no value can end a
    line or a word of the script.

    >>> from pathlib import Path
    >>> m = Manifest(Path("/runs/a b;$(x)"), {"study": {"name": "s1"}, "tasks": [{}, {}]})
    >>> [line for line in slurm_script(m).splitlines() if "chdir" in line]
    ["#SBATCH --chdir='/runs/a b;$(x)'"]
    """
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
    if not re.fullmatch(r"([0-9]{1,3}-)?[0-9]{1,3}(:[0-9]{2}){0,2}", time):
        raise ManifestError(f"--time {_option(time)}: expected HH:MM:SS (or D-HH:MM:SS)")
    if not re.fullmatch(r"[0-9]{1,9}[KMGT]?", mem):
        raise ManifestError(f"--mem {_option(mem)}: expected a size like 2G or 500M")
    if throttle is not None and throttle < 1:
        raise ManifestError(f"--throttle {throttle}: must be >= 1")
    if isinstance(cpus, bool) or not isinstance(cpus, int) or cpus < 1:
        raise ManifestError(f"cpus {cpus!r}: expected an integer >= 1")
    if partition is not None and not PARTITION_PATTERN.fullmatch(partition):
        raise ManifestError(f"--partition {_option(partition)}: expected a partition name "
                            "(letters, digits, '.', '_', '-'; several separated by commas)")
    name = manifest.data["study"]["name"]
    if not isinstance(name, str) or not NAME_PATTERN.fullmatch(name):
        raise ManifestError(f"{manifest.directory / MANIFEST_NAME}: study.name "
                            f"{_shown_value(name)}: expected 1 to 64 letters, digits, '.', '_' "
                            "or '-'; re-plan the study")
    directory = Path(os.path.abspath(manifest.directory))
    python = python or sys.executable
    for value, what in ((str(directory), "the batch directory"), (python, "the Python "
                                                                   "executable")):
        problem = check_path_text(value, what)
        if problem:
            raise ManifestError(f"{problem}: it cannot go into a job script")
    q = shlex.quote
    array = f"0-{size - 1}" + (f"%{throttle}" if throttle else "")
    logs = str(directory).replace("%", "%%") + "/logs/%A_%a.out"
    lines = [
        "#!/bin/bash",
        f"# sdsm job array for study {name}: {n} tasks"
        + (f" in {size} chunks of {chunk}" if chunk else "") + ".",
        f"# Submit: sbatch {q(str(directory / 'job.sbatch'))}",
        f"# Then:   sdsm batch status {q(str(directory))}; "
        f"sdsm batch gather {q(str(directory))}",
        f"#SBATCH --job-name={q('sdsm-' + name)}",
        f"#SBATCH --array={array}",
        f"#SBATCH --time={time}",
        f"#SBATCH --mem={mem}",
        "#SBATCH --ntasks=1",
        f"#SBATCH --cpus-per-task={cpus}",
    ]
    if partition:
        lines.append(f"#SBATCH --partition={partition}")
    lines += [
        f"#SBATCH --chdir={q(str(directory))}",
        f"#SBATCH --output={q(logs)}",
        "set -euo pipefail",
        "export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1} "
        "OPENBLAS_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1} MKL_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}",
        " ".join([q(python), "-m", "sdsm.cli.app", "batch", "run", q(str(directory))]
                 + (["--chunk", str(int(chunk))] if chunk else [])),
        "",
    ]
    return "\n".join(lines)
