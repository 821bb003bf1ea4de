"""Status of a batch directory and its summary table (parameters x metrics, CSV and HDF5).

The summary has one row per task, in index order, with the columns ``index``, ``status``
(``done`` or ``failed``), one per parameter (its key path), one per metric (its name),
``exit_code`` and ``error``. Floats are written with ``repr`` (they read back exactly); the
metrics of a failed task are empty (CSV) or NaN (HDF5). A summary is only built when every task
is done or failed: missing and partial outputs are reported, never merged.
"""
from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sdsm.batch.manifest import Manifest, ranges
from sdsm.batch.metrics import compute_metrics
from sdsm.batch.tasks import (DONE, FAILED, INTERRUPTED, MISSING, PARTIAL, RUNNING, task_state,
                              write_text_atomic)
from sdsm.errors import OutputError, SdsmError
from sdsm.output.atomic import (Artefact, atomic_path, file_mode, hdf5_file, hdf5_with,
                                remove_stale, text_starting)

SUMMARY_CSV = "summary.csv"
SUMMARY_H5 = "summary.h5"
SUMMARY_CSV_FILE = Artefact("summary table", text_starting(r"index,status(,|\n)"))
SUMMARY_H5_FILE = Artefact("summary", hdf5_with(lambda a: "study_sha256" in a
                                                and "sdsm_version" in a))
"""Summaries sdsm wrote: what gathering again may replace."""


class IncompleteError(SdsmError):
    """A gather over a directory with missing or partial outputs (exit code 1)."""


@dataclass
class Status:
    """Task indices by state, and the detail (error message / problem) per index."""

    done: list[int] = field(default_factory=list)
    failed: list[int] = field(default_factory=list)
    missing: list[int] = field(default_factory=list)
    partial: list[int] = field(default_factory=list)
    running: list[int] = field(default_factory=list)
    interrupted: list[int] = field(default_factory=list)
    detail: dict[int, str] = field(default_factory=dict)
    removed: list[Path] = field(default_factory=list)  # temporaries of killed writers

    STATES = ("done", "running", "missing", "failed", "interrupted", "partial")

    @property
    def total(self) -> int:
        return sum(len(getattr(self, name)) for name in self.STATES)

    @property
    def unfinished(self) -> list[int]:
        """Tasks that keep a summary from being built: running, missing, interrupted, partial."""
        return sorted(self.running + self.missing + self.interrupted + self.partial)

    def line(self) -> str:
        return (f"{self.total} tasks: {len(self.done)} done, {len(self.running)} running, "
                f"{len(self.missing)} missing, {len(self.failed)} failed, "
                f"{len(self.interrupted)} interrupted, {len(self.partial)} partial")


def batch_status(manifest: Manifest) -> Status:
    """The state of every task of the manifest, from its files; removes the temporaries left
    by killed writers in the directory and ``cases/`` (:func:`sdsm.output.atomic.remove_stale`)."""
    status = Status()
    for directory in (manifest.directory, manifest.directory / "cases"):
        with contextlib.suppress(OSError):
            status.removed += remove_stale(directory)
    for spec in manifest.specs():
        state, detail = task_state(spec)
        {DONE: status.done, FAILED: status.failed, MISSING: status.missing,
         PARTIAL: status.partial, RUNNING: status.running,
         INTERRUPTED: status.interrupted}[state].append(spec.index)
        if detail:
            status.detail[spec.index] = detail
    return status


def summary_rows(manifest: Manifest, status: Status | None = None) -> list[dict]:
    """One row per task (dict of column -> value); requires every task done or failed (none
    running, missing, interrupted or partial)."""
    import h5py

    from sdsm.batch.tasks import error_record

    status = status or batch_status(manifest)
    if status.unfinished:
        parts = []
        for name in ("running", "missing", "interrupted", "partial"):
            indices = getattr(status, name)
            if indices:
                text = f"{len(indices)} {name} ({ranges(indices)}"
                if name in ("interrupted", "partial"):
                    text += f": {status.detail.get(indices[0], '')}"
                parts.append(text + ")")
        raise IncompleteError(f"{manifest.directory}: incomplete, {' and '.join(parts)} of "
                              f"{status.total} tasks; nothing gathered (run them with sdsm batch "
                              "run, or rerun sdsm sweep; running tasks are still in progress)")
    study = manifest.study
    metric_names = [m.name for m in study.metrics]
    paths = manifest.parameter_paths
    failed = set(status.failed)
    rows = []
    for task in manifest.tasks:
        spec = manifest.spec(task)
        row: dict = {"index": spec.index}
        row.update(zip(paths, task["values"]))
        if spec.index in failed:
            record = error_record(spec) or {}
            row.update(status=FAILED, exit_code=int(record.get("exit_code", 1)),
                       error=str(record.get("message", "")))
            row.update({name: math.nan for name in metric_names})
        else:
            try:
                with h5py.File(spec.output, "r") as f:
                    row.update(compute_metrics(f, study.metrics))
                row.update(status=DONE, exit_code=0, error="")
            except SdsmError as exc:
                row.update({name: math.nan for name in metric_names})
                row.update(status=FAILED, exit_code=int(exc.exit_code),
                           error=" ".join(str(exc).split()))
        rows.append(row)
    return rows


def columns(manifest: Manifest) -> list[str]:
    return (["index", "status"] + manifest.parameter_paths
            + [m.name for m in manifest.study.metrics] + ["exit_code", "error"])


def _cell(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    if isinstance(value, (dict, list)):
        return json.dumps(value)
    return str(value)


def write_summary(manifest: Manifest, rows: list[dict], *, force: bool = False
                  ) -> tuple[Path, Path]:
    """Write ``summary.csv`` and ``summary.h5`` into the batch directory (atomically)."""
    directory = Path(manifest.directory)
    cols = columns(manifest)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(cols)
    for row in rows:
        writer.writerow([_cell(row.get(c, "")) for c in cols])
    csv_path = directory / SUMMARY_CSV
    h5_path = directory / SUMMARY_H5
    try:
        write_text_atomic(csv_path, buffer.getvalue(), SUMMARY_CSV_FILE, force=force)
        _write_h5(h5_path, manifest, rows, force)
    except OSError as exc:
        raise OutputError(f"cannot write the summary in {directory}: "
                          f"{exc.strerror or exc}") from None
    return csv_path, h5_path


def _write_h5(path: Path, manifest: Manifest, rows: list[dict], force: bool = False) -> None:
    """The summary as HDF5: every column a dataset along the dimension ``index`` (the task
    index, an HDF5 dimension scale, so netCDF readers such as xarray see a named dimension),
    each with its units: a parameter's from the case schema, a metric's from the dataset it
    reduces."""
    import h5py

    import sdsm
    from sdsm.batch.metrics import metric_units
    from sdsm.batch.study import key_units
    from sdsm.case.loader import case_from_text

    string = h5py.string_dtype()
    base = manifest.data["base"]
    first = manifest.tasks[0] if manifest.tasks else None
    case = (case_from_text(base["text"], name=base["path"], base_dir=Path(base["path"]).parent,
                           overrides=tuple(first["overrides"])).case if first else None)
    done = next((r["index"] for r in rows if r["status"] == DONE), None)
    with contextlib.ExitStack() as stack:
        result = (stack.enter_context(h5py.File(manifest.spec(manifest.tasks[done]).output, "r"))
                  if done is not None else None)
        tmp = stack.enter_context(atomic_path(path, file_mode(), artefact=SUMMARY_H5_FILE,
                                              force=force))
        f = stack.enter_context(hdf5_file(tmp, track_order=True))
        study = manifest.data["study"]
        f.attrs.update(sdsm_version=sdsm.__version__, study_name=study["name"],
                       study_path=study["path"], study_sha256=study["sha256"],
                       study_text=study["text"])
        index = _ds(f, "index", np.array([r["index"] for r in rows], dtype=np.int64), "1",
                    "task index")
        index.make_scale("index")

        def column(group, name, data, units, description, dtype=None):
            ds = _ds(group, name, data, units, description, dtype=dtype)
            ds.dims[0].attach_scale(index)
            return ds

        column(f, "status", np.array([r["status"] for r in rows], dtype=object), "1",
               "done or failed", dtype=string)
        params = f.create_group("parameters", track_order=True)
        for p in manifest.parameter_paths:
            values = [r.get(p) for r in rows]
            numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool)
                          for v in values)
            units = key_units(case, p) if case is not None else "unknown"
            if numeric:
                column(params, p, np.array(values, dtype=float), units,
                       f"value of the case key {p}")
            else:
                column(params, p, np.array([_cell(v) for v in values], dtype=object), units,
                       f"value of the case key {p} (YAML text)", dtype=string)
        metrics = f.create_group("metrics", track_order=True)
        for m in manifest.study.metrics:
            ds = column(metrics, m.name, np.array([r[m.name] for r in rows], dtype=float),
                        metric_units(result, m),
                        f"{m.quantity}" + (f" at xi={m.at:g}" if m.at is not None else "")
                        + (f", {m.reduce}" if m.reduce else ""))
            ds.attrs["quantity"] = m.quantity
        column(f, "exit_code", np.array([r["exit_code"] for r in rows], dtype=np.int64), "1",
               "0 for done, else the failed task's exit code")
        column(f, "error", np.array([r["error"] for r in rows], dtype=object), "1",
               "error message of a failed task", dtype=string)
        f.attrs["complete"] = True


def _ds(group, name, data, units, description, dtype=None):
    ds = group.create_dataset(name, data=data, dtype=dtype)
    ds.attrs["units"] = units
    ds.attrs["description"] = description
    return ds


def read_summary_csv(path: str | os.PathLike) -> list[dict]:
    """Rows of a summary CSV as dicts (numbers as float where they parse)."""
    out = []
    with open(path, encoding="utf-8", newline="") as f:
        for row in csv.DictReader(f):
            parsed = {}
            for k, v in row.items():
                try:
                    parsed[k] = float(v) if k not in ("status", "error") else v
                except ValueError:
                    parsed[k] = v
            out.append(parsed)
    return out


def gather(manifest: Manifest, *, force: bool = False
           ) -> tuple[Status, list[dict], tuple[Path, Path]]:
    """Build the summary of a batch directory (``force``: also replace summary files there
    that sdsm did not write).

    Raises
    ------
    IncompleteError
        When some tasks are missing or partial (nothing is written).
    """
    status = batch_status(manifest)
    rows = summary_rows(manifest, status)
    return status, rows, write_summary(manifest, rows, force=force)
