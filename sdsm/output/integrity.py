"""Integrity of result files: what ``sdsm check FILE...`` reports.

:func:`check_file` classifies one file:

- ``ok``: an sdsm result, ``complete`` true (a boolean) with ``status`` 0 and ``outcome``
  completed, the stored ``case_sha256`` is the hash of the stored ``case_text``, every
  dataset's values match their stored SHA-256 (and the set of datasets and the root
  attributes theirs), every time series has as many rows as ``/time``, and a run's ``/time``
  is finite, increasing and ends at the run's ``end_time``, its state (``/components``,
  ``/bodies``, ``/inputs``) finite;
- ``incomplete``: an sdsm result whose ``complete`` is false or missing (an interrupted or
  failed run: the outcome, time reached and message are given);
- ``corrupt``: data that do not match their digests, a case hash that does not match the case
  text, a missing or mistyped required attribute, contradicting attributes, non-finite data,
  a missing ``/time``, a soft or external link, a virtual or externally stored dataset, or a
  dataset larger than the file can hold; a checkpoint with a bad field or changed data;
- ``truncated``: an HDF5 file that cannot be opened or read to its end, an empty file, or
  datasets shorter than the time axis;
- ``foreign``: not a regular file (a FIFO or a device is never opened), not an HDF5 file, or
  an HDF5 file that is not an sdsm result (an sdsm checkpoint is reported as such);
- ``missing``: no such file.

Links are inspected without being followed and sizes compared with the file's before any data
are read, so that a planted link or a forged header cannot make ``check`` read another file,
block or exhaust memory.
"""
from __future__ import annotations

import hashlib
import math
import os
import stat
from dataclasses import dataclass
from pathlib import Path

import numpy as np

OK, INCOMPLETE, CORRUPT, TRUNCATED, FOREIGN, MISSING = (
    "ok", "incomplete", "corrupt", "truncated", "foreign", "missing")
STATUSES = (OK, INCOMPLETE, CORRUPT, TRUNCATED, FOREIGN, MISSING)
MAX_COMPRESSION = 1100
"""Largest ratio of a dataset's values to its stored bytes believed (deflate cannot compress
better than about 1032 : 1)."""
STATE_GROUPS = ("components", "bodies", "inputs")
"""Groups whose datasets are the run's state and fields: finite in a complete result (the
engineering tables may hold inf, a slack rope's traction ratio, or nan, a time that never
came)."""
MAY_BE_INFINITE = ("safety_factor", "fatigue")


@dataclass(frozen=True)
class FileCheck:
    """The verdict on one file: ``status`` (one of :data:`STATUSES`) and a one-line detail."""

    path: str
    status: str
    detail: str

    @property
    def ok(self) -> bool:
        return self.status == OK

    def line(self) -> str:
        return f"{self.status:<10}  {self.path}: {self.detail}"


class _Verdict(Exception):
    """A verdict found deep in the checks."""

    def __init__(self, status: str, detail: str):
        super().__init__(detail)
        self.status, self.detail = status, detail


def check_file(path: str | os.PathLike) -> FileCheck:
    """Check one file (see the module docstring); never raises for a bad file."""
    import h5py

    shown = os.fspath(path)
    p = Path(path)
    try:
        kind = _file_kind(p)
    except FileNotFoundError:
        return FileCheck(shown, MISSING, "no such file")
    except OSError as exc:
        return FileCheck(shown, TRUNCATED, f"cannot read ({_one_line(exc)})")
    if kind:
        return FileCheck(shown, FOREIGN, kind)
    try:
        size = p.stat().st_size
        if size == 0:
            return FileCheck(shown, TRUNCATED, "empty file (0 bytes)")
        if not h5py.is_hdf5(p):
            return FileCheck(shown, FOREIGN, "not an HDF5 file")
    except OSError as exc:
        return FileCheck(shown, TRUNCATED, f"cannot read ({_one_line(exc)})")
    try:
        with h5py.File(p, "r") as f:
            status, detail = _check_open(f, p, size)
    except _Verdict as verdict:
        return FileCheck(shown, verdict.status, verdict.detail)
    except (OSError, RuntimeError, KeyError, ValueError, TypeError) as exc:
        return FileCheck(shown, TRUNCATED, f"cannot be read to its end ({_one_line(exc)})")
    return FileCheck(shown, status, detail)


def _file_kind(p: Path) -> str:
    """'' for a regular file (or a symlink to one), else what it is; by ``stat`` only, so a
    FIFO or a device is never opened."""
    st = os.lstat(p)
    if stat.S_ISLNK(st.st_mode):
        st = os.stat(p)  # a dangling link: FileNotFoundError, reported missing
    if stat.S_ISREG(st.st_mode):
        return ""
    if stat.S_ISDIR(st.st_mode):
        return "a directory, not a result file"
    what = ("a FIFO" if stat.S_ISFIFO(st.st_mode) else "a socket" if stat.S_ISSOCK(st.st_mode)
            else "a device" if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode)
            else "a special file")
    return f"{what}, not a regular file (not opened)"


def _check_open(f, path: Path, size: int) -> tuple[str, str]:
    import h5py

    found = _walk(f, size)  # links and sizes first: nothing is read or followed before
    a = f.attrs
    if _text(a.get("kind")) == "sdsm checkpoint":
        return _checkpoint(path, a)
    if "sdsm_version" not in a or "case_text" not in a:
        return FOREIGN, "HDF5, but not an sdsm result (no sdsm_version or case_text attribute)"
    problem = _truncation(f, found)
    if problem:
        return TRUNCATED, problem
    text, sha = _text(a.get("case_text")), _text(a.get("case_sha256"))
    if hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest() != sha:
        return CORRUPT, (f"case_sha256 {sha[:12] or '(none)'} is not the hash of the stored "
                         "case_text")
    if ("time_reached" in a or "outcome" in a) and not isinstance(f.get("time"), h5py.Dataset):
        return CORRUPT, "no /time dataset (a run's output times)"
    from sdsm.digest import verify

    nonfinite: list[str] = []
    problem = verify(f, lambda name, block: _finite(name, block, nonfinite))
    if problem:
        return CORRUPT, problem
    if "complete" not in a:
        return INCOMPLETE, "no complete attribute (the writer did not finish)"
    complete = a["complete"]
    if not isinstance(complete, (bool, np.bool_)):
        return CORRUPT, f"complete is {_shown(complete)}, expected a boolean"
    run = "time_reached" in a or "outcome" in a
    if not complete:
        outcome = _text(a.get("outcome")) or "complete = false"
        reached = a.get("time_reached")
        when = f", output to t = {_number(reached):g} s" if reached is not None else ""
        message = _text(a.get("message"))
        return INCOMPLETE, f"{outcome}{when}" + (f": {message}" if message else "")
    problem = _contradiction(a, run) or (run and _time_axis(f, a))
    if problem:
        return CORRUPT, problem
    if nonfinite:
        return CORRUPT, nonfinite[0]
    summary = f"sdsm {_text(a['sdsm_version'])}, case {_text(a.get('case_name'))}"
    if "time" in f:
        summary += f", {f['time'].shape[0]} output times to t = {float(f['time'][-1]):g} s"
    return OK, summary


def _walk(f, file_size: int) -> list:
    """``(name, dataset)`` of every dataset reached by hard links, refusing (a
    :class:`_Verdict`) soft and external links, virtual and externally stored datasets and
    datasets larger than the file could hold, without following or reading anything."""
    from sdsm.digest import walk

    found = []
    for name, kind, item in walk(f):
        if kind == "external":
            raise _Verdict(CORRUPT, f"/{name} is an external link to {item.filename}:"
                                    f"{item.path} (not followed; sdsm writes none)")
        if kind == "soft":
            raise _Verdict(CORRUPT, f"/{name} is a soft link to {item.path} (not followed; "
                                    "sdsm writes none)")
        if kind == "other":
            raise _Verdict(CORRUPT, f"/{name} is neither a group nor a dataset (not followed)")
        if kind == "dataset":
            _plausible(f"/{name}", item, file_size)
            found.append((name, item))
    return found


def _plausible(name: str, ds, file_size: int) -> None:
    """A dataset whose values are stored in this file and fit in it."""
    if ds.is_virtual:
        raise _Verdict(CORRUPT, f"{name} is a virtual dataset mapping other files (not read)")
    if ds.external:
        raise _Verdict(CORRUPT, f"{name} stores its data in an external file (not read)")
    if ds.shape is None:
        return
    values = math.prod(ds.shape) * ds.dtype.itemsize
    stored = ds.id.get_storage_size()
    limit = file_size if ds.chunks is None or not ds.compression else MAX_COMPRESSION * file_size
    if stored > file_size or values > limit:
        raise _Verdict(CORRUPT, f"{name} claims shape {ds.shape} of {ds.dtype} ({values} bytes, "
                                f"{stored} stored) in a file of {file_size} bytes")


def _finite(name: str, block: np.ndarray, found: list) -> None:
    """Note the first non-finite value of the run's time axis and state datasets."""
    parts = name.split("/")
    if found or block.dtype.kind not in "fc":
        return
    if name != "time" and (parts[0] not in STATE_GROUPS
                           or any(p in MAY_BE_INFINITE for p in parts)):
        return
    bad = np.flatnonzero(~np.isfinite(block.reshape(-1)))
    if bad.size:
        value = float(block.reshape(-1)[bad[0]].real)
        found.append(f"/{name} holds the non-finite value {value!r}")


def _contradiction(a, run: bool) -> str:
    """Why the attributes of a file flagged complete contradict it ('' when they agree)."""
    status = a.get("status")
    if isinstance(status, (bool, np.bool_)) or not isinstance(status, (int, np.integer)):
        return f"status is {_shown(status)}, expected an integer"
    if status != 0:
        return f"complete is true but status is {int(status)} (0 for a completed run)"
    if run:
        outcome = a.get("outcome")
        if not isinstance(outcome, str):
            return f"outcome is {_shown(outcome)}, expected a text"
        if outcome != "completed":
            return f"complete is true but outcome is {outcome!r}"
    return ""


def _time_axis(f, a) -> str:
    """Why the ``/time`` of a complete run is not its whole time axis ('' when it is)."""
    import h5py

    if not isinstance(f.get("time"), h5py.Dataset):
        return "no /time dataset (a run's output times)"
    t = f["time"][()]
    if t.ndim != 1 or t.size == 0 or t.dtype.kind != "f":
        return f"/time has shape {t.shape} of {t.dtype}, expected a vector of times"
    if not np.all(np.isfinite(t)):
        return "/time holds non-finite times"
    if t.size > 1 and not np.all(np.diff(t) > 0):
        return "/time is not increasing"
    tol = 1e-9 * max(1.0, abs(float(t[-1])))
    reached = _number(a.get("time_reached"))
    if not abs(reached - t[-1]) <= tol:
        return f"time_reached {reached:g} s is not the last output time {t[-1]:g} s"
    for key, index in (("start_time", 0), ("end_time", -1)):
        want = a.get(key)
        if want is None:
            continue  # a stepped run has no span to cover
        if not abs(_number(want) - t[index]) <= tol:
            return (f"/time {'starts' if index == 0 else 'ends'} at {t[index]:g} s, the run's "
                    f"{key} is {_number(want):g} s")
    return ""


def _checkpoint(path: Path, a) -> tuple[str, str]:
    from sdsm.errors import CaseError
    from sdsm.output.checkpoint import read

    try:
        ckpt = read(path)
    except CaseError as exc:
        return CORRUPT, _one_line(exc).removeprefix(f"{path}: ").removesuffix(
            "; start again with --force (without --resume)")
    return FOREIGN, (f"an sdsm checkpoint of case {_text(a.get('case_name'))} at t = "
                     f"{ckpt.time:g} s, not a result (sdsm run --resume)")


def _truncation(f, found) -> str:
    """Why some dataset is shorter than the axis it is indexed by ('' when all is well): time
    series (axis 0 labelled ``time`` or with ``/time`` attached) must have as many rows as
    ``/time``, and every axis as many entries as its attached scales. Shapes only: the values
    are read once, by the digest check."""
    import h5py

    nt = f["time"].shape[0] if isinstance(f.get("time"), h5py.Dataset) else None
    for name, ds in found:
        if ds.ndim == 0:
            continue
        scales = [(axis, scale) for axis in range(ds.ndim)
                  for scale in ds.dims[axis].values()]
        series = ds.dims[0].label == "time" or any(a == 0 and s.name == "/time"
                                                   for a, s in scales)
        if nt is not None and series and ds.shape[0] != nt:
            return f"/{name} has {ds.shape[0]} rows, /time has {nt}"
        for axis, scale in scales:
            if scale.shape[0] != ds.shape[axis]:
                return (f"/{name} has {ds.shape[axis]} entries on axis {axis}, its scale "
                        f"{scale.name} has {scale.shape[0]}")
    return ""


def remove_stale_beside(path: str | os.PathLike) -> str:
    """Remove the temporaries of ``path`` left beside it by killed writers
    (:func:`sdsm.output.atomic.remove_stale`); a one-line note of what was removed, or ''."""
    from sdsm.output.atomic import remove_stale

    p = Path(path)
    try:
        removed = remove_stale(p.parent, p.name)
    except OSError:
        return ""
    if not removed:
        return ""
    return (f"removed {_files(len(removed))} of killed writers beside {os.fspath(path)}: "
            + ", ".join(r.name for r in removed))


def _files(n: int) -> str:
    return f"{n} temporary file{'s' * (n != 1)}"


def check_files(paths) -> list[FileCheck]:
    return [check_file(p) for p in paths]


def _text(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    return str(value)


def _number(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _shown(value) -> str:
    if value is None:
        return "missing"
    text = repr(_text(value) if isinstance(value, bytes) else value)
    return text if len(text) <= 40 else text[:37] + "..."


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


__all__ = ["FileCheck", "STATUSES", "check_file", "check_files", "remove_stale_beside"]
