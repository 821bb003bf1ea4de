"""Checkpoint files of an interrupted run: the :class:`sdsm.solve.checkpoint.Checkpoint` that
:func:`sdsm.solve.integrate.run` continues from, and the case it belongs to.

A checkpoint file (HDF5, default ``<output>.ckpt`` beside the result) holds the state at the
time reached, the output rows already computed, the integrator's step size and counters, the
case and inputs hashes (:mod:`sdsm.case.inputs`) and sdsm version, and the digests of its data
(:mod:`sdsm.digest`); it is written to a temporary file and renamed, like the results, with
the same file mode, and replaces only a checkpoint (:data:`CHECKPOINT`). Loading checks every
field (type, shape, finiteness, range, fit to the model) and the digests before anything is
used: a damaged or edited checkpoint is a one-line :class:`CaseError` naming the
file and the field, never a run that spins or a result with rows missing.

Continuing an explicit Runge-Kutta method (DOP853, RK45, RK23) or generalized-alpha from a
checkpoint repeats the uninterrupted run exactly; implicit methods (Radau, BDF, LSODA) restart
their step-size and Newton history and agree to the solver tolerance.

A *finished* checkpoint (``next_index`` = every output time, :func:`finished`) holds a whole
integration whose result could not be written (``SIGTERM`` during the write): resuming from it
only writes the result.
"""
from __future__ import annotations

import contextlib
import json
import math
import os
import re
import stat
from pathlib import Path

import numpy as np

from sdsm.case.methods import FIXED_STEP, METHODS
from sdsm.digest import array_sha256, seal, verify
from sdsm.errors import CaseError, OutputError
from sdsm.output.atomic import Artefact, atomic_path, file_mode, hdf5_file, hdf5_with
from sdsm.solve.checkpoint import Checkpoint

SUFFIX = ".ckpt"
KIND = "sdsm checkpoint"
FORMAT = 2
ARRAYS = ("state", "z", "zdot")
HEX = re.compile(r"^[0-9a-f]{64}$")
CHECKPOINT = Artefact("checkpoint", hdf5_with(lambda a: a.get("kind") == KIND))
"""An sdsm checkpoint: what a checkpoint write may replace."""


def path_for(output: str | os.PathLike) -> Path:
    """The checkpoint path of a result path: ``<output>.ckpt``."""
    output = Path(output)
    return output.with_name(output.name + SUFFIX)


def save(checkpoint: Checkpoint, path: str | os.PathLike, doc, *, force: bool = False) -> Path:
    """Write ``checkpoint`` of the case ``doc`` to ``path`` atomically (replacing only a
    checkpoint, or with ``force`` another regular file); returns the path. Every dataset
    carries its SHA-256 and the root the digests of the datasets and attributes
    (:func:`sdsm.digest.seal`), so that a changed bit is refused on resume."""
    import sdsm

    path = Path(path)
    arrays = {name: np.asarray(getattr(checkpoint, name), dtype=float) for name in ARRAYS}
    try:
        with atomic_path(path, file_mode(), artefact=CHECKPOINT, force=force) as tmp, \
                hdf5_file(tmp) as f:
            a = f.attrs
            a.update(kind=KIND, format=FORMAT, sdsm_version=sdsm.__version__,
                     case_name=doc.case.name, case_sha256=doc.sha256,
                     inputs_sha256=doc.inputs.sha256, input_files=doc.inputs.records(),
                     method=checkpoint.method,
                     time=float(checkpoint.time), next_index=int(checkpoint.next_index),
                     segment=int(checkpoint.segment), wall_time=float(checkpoint.wall_time),
                     step=np.nan if checkpoint.step is None else float(checkpoint.step),
                     times=np.asarray(checkpoint.times, dtype=float))
            for key, value in checkpoint.counts.items():
                a["count_" + key] = int(value)
            for name, values in arrays.items():
                f.create_dataset(name, data=values)
            seal(f, {name: array_sha256(values) for name, values in arrays.items()})
            a["complete"] = True
    except OSError as exc:
        raise OutputError(f"cannot write checkpoint {path}: {exc.strerror or exc}") from None
    return path


def _read(path) -> tuple[Checkpoint, str]:
    """The checked fields of the checkpoint at ``path`` and why its data do not match their
    digests ('' when they do)."""
    import h5py

    path = Path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise CaseError(f"{path}: no checkpoint to resume from (run without --resume)") from None
    except OSError as exc:
        raise CaseError(f"{path}: unreadable checkpoint ({exc.strerror or exc})") from None
    if not stat.S_ISREG(st.st_mode):
        raise CaseError(f"{path}: not a regular file, not a checkpoint")
    try:
        with h5py.File(path, "r") as f:
            a = {k: _plain(v) for k, v in f.attrs.items()}
            if a.get("kind") != KIND or a.get("complete") is not True:
                raise CaseError(f"{path}: not a complete sdsm checkpoint")
            if a.get("format") != FORMAT:
                raise _bad(path, "format", f"{a.get('format')!r}, this sdsm reads checkpoints "
                           f"of format {FORMAT}")
            arrays = _arrays(f, path, st.st_size)
            fields = _fields(a, arrays, path)
            problem = verify(f)
    except (OSError, KeyError, ValueError, TypeError, RuntimeError) as exc:
        raise CaseError(f"{path}: unreadable checkpoint ({' '.join(str(exc).split())})") from None
    return fields, problem


def read(path: str | os.PathLike) -> Checkpoint:
    """Read and check the checkpoint at ``path`` on its own (no case needed): every field
    present, of its type, finite and in its range, the arrays of consistent shapes, and the
    data matching their digests (what ``sdsm check`` reports of a checkpoint).

    Raises
    ------
    CaseError
        The one-line message names the file and the field.
    """
    ckpt, problem = _read(path)
    _refuse(path, problem)
    return ckpt


def _refuse(path, problem: str) -> None:
    if problem:
        raise CaseError(f"{path}: corrupt checkpoint: {problem}; start again with --force "
                        "(without --resume)")


def load(path: str | os.PathLike, doc, model=None) -> Checkpoint:
    """Read the checkpoint at ``path`` (:func:`read`) for the case ``doc`` and, when given, its
    assembled ``model`` (the state's length, the segment and the output times must fit it).

    Raises
    ------
    CaseError
        When the file is missing or unreadable, not a checkpoint, damaged or with a field out
        of range, or belongs to another case text (``case_sha256``), other input files
        (``inputs_sha256``: names the file that changed) or sdsm version; the message names the
        file.
    """
    import sdsm

    path = Path(path)
    ckpt, problem = _read(path)
    if ckpt.case_sha256 != doc.sha256:
        raise CaseError(f"{path}: the checkpoint belongs to another case text (case_sha256 "
                        f"{ckpt.case_sha256[:12]}, this case {doc.sha256[:12]}); "
                        "start again with --force (without --resume)")
    if ckpt.inputs_sha256 != doc.inputs.sha256:
        raise CaseError(f"{path}: the checkpoint was computed from other inputs: "
                        f"{_changed(ckpt.input_files, doc.inputs)} (inputs_sha256 "
                        f"{ckpt.inputs_sha256[:12]}, now {doc.inputs.sha256[:12]}); start again "
                        "with --force (without --resume)")
    if ckpt.sdsm_version != sdsm.__version__:
        raise CaseError(f"{path}: the checkpoint was written by sdsm {ckpt.sdsm_version}, "
                        f"this is sdsm {sdsm.__version__}; start again with --force (without "
                        "--resume)")
    if model is not None:
        _fits(ckpt, path, model)
    _refuse(path, problem)
    return ckpt


def _bad(path, name: str, text: str) -> CaseError:
    return CaseError(f"{path}: checkpoint field {name}: {text}; start again with --force "
                     "(without --resume)")


def _arrays(f, path, file_size: int) -> dict:
    """The float datasets, their sizes checked against the file's before reading."""
    import h5py

    out = {}
    for name in ARRAYS:
        ds = f.get(name, getlink=True)
        if not isinstance(ds, h5py.HardLink) or not isinstance(f[name], h5py.Dataset):
            raise _bad(path, name, "missing (or a link), expected a dataset")
        ds = f[name]
        if ds.is_virtual or ds.external:
            raise _bad(path, name, "stored in other files, expected its data in the checkpoint")
        if ds.dtype != np.float64:
            raise _bad(path, name, f"of type {ds.dtype}, expected float64")
        if ds.shape is None or ds.nbytes > file_size:
            raise _bad(path, name, f"shape {ds.shape} does not fit in a file of {file_size} "
                       "bytes")
        out[name] = ds[()]
    return out


def _fields(a: dict, arrays: dict, path) -> Checkpoint:
    """The checked :class:`Checkpoint` of the attributes ``a`` and the ``arrays``."""
    def text(name):
        value = a.get(name)
        if not isinstance(value, str):
            raise _bad(path, name, f"{_shown(value)}, expected a text")
        return value

    def integer(name, low=0):
        value = a.get(name)
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise _bad(path, name, f"{_shown(value)}, expected an integer >= {low}")
        return value

    def number(name):
        value = a.get(name)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise _bad(path, name, f"{_shown(value)}, expected a number")
        return float(value)

    for name in ("case_sha256", "inputs_sha256"):
        if not HEX.match(text(name)):
            raise _bad(path, name, f"{_shown(a[name])}, expected 64 hex digits")
    version, method, files = text("sdsm_version"), text("method"), text("input_files")
    times = a.get("times")
    times = np.asarray(times) if isinstance(times, (list, np.ndarray)) else None
    if (times is None or times.shape != (3,) or times.dtype.kind != "f"
            or not np.all(np.isfinite(times)) or not times[0] < times[1]
            or times[2] != int(times[2]) or times[2] < 2):
        raise _bad(path, "times", f"{_shown(a.get('times'))}, expected (start, end, count) "
                   "with start < end finite and count an integer >= 2")
    t0, t1, count = float(times[0]), float(times[1]), int(times[2])
    time = number("time")
    if not t0 <= time <= t1:  # NaN fails too
        raise _bad(path, "time", f"{time!r}, expected a time in [{t0:g}, {t1:g}] s")
    next_index = integer("next_index", 1)
    if next_index > count:
        raise _bad(path, "next_index", f"{next_index}, expected at most the {count} output "
                   "times")
    segment = integer("segment")
    wall = number("wall_time")
    if not (math.isfinite(wall) and wall >= 0.0):
        raise _bad(path, "wall_time", f"{wall!r}, expected a finite time >= 0")
    step = number("step")
    if not (math.isnan(step) or (math.isfinite(step) and step > 0.0)):
        raise _bad(path, "step", f"{step!r}, expected a step > 0 (nan: let the integrator "
                   "choose)")
    counts = {k[len("count_"):]: integer(k) for k in a if k.startswith("count_")}
    state, z, zdot = (arrays[name] for name in ARRAYS)
    if state.ndim != 1 or state.size == 0:
        raise _bad(path, "state", f"shape {state.shape}, expected a vector")
    if z.ndim != 2 or z.shape[0] != next_index:
        raise _bad(path, "z", f"shape {z.shape}, expected ({next_index}, n): one row per output "
                   "time computed (next_index)")
    if zdot.shape != z.shape:
        raise _bad(path, "zdot", f"shape {zdot.shape}, expected that of z {z.shape}")
    for name in ARRAYS:
        bad = np.flatnonzero(~np.isfinite(arrays[name]))
        if bad.size:
            value = float(arrays[name].reshape(-1)[bad[0]])
            raise _bad(path, name, f"value {value!r} at flat index {int(bad[0])} is not finite")
    return Checkpoint(method=method, time=time, state=state, next_index=next_index, z=z,
                      zdot=zdot, segment=segment, step=None if math.isnan(step) else step,
                      counts=counts, wall_time=wall, times=(t0, t1, count),
                      case_sha256=a["case_sha256"], sdsm_version=version,
                      inputs_sha256=a["inputs_sha256"], input_files=files)


def _fits(ckpt: Checkpoint, path, model) -> None:
    """The checkpoint's state, segment and output times fit the assembled ``model``."""
    from sdsm.solve.timeline import output_times

    s = model.meta.solver
    grid = output_times(s.start_time, s.end_time, s.output_step)
    if ckpt.method != s.method:
        raise _bad(path, "method", f"{ckpt.method}, this run integrates with {s.method}")
    if ckpt.times != (float(grid[0]), float(grid[-1]), int(grid.size)):
        raise _bad(path, "times", f"{ckpt.times}, this run has the output times "
                   f"({grid[0]:g}, {grid[-1]:g}, {grid.size})")
    n = model.n
    width = METHODS[s.method].state_rows * n
    if ckpt.state.size != width:
        raise _bad(path, "state", f"{ckpt.state.size} values, this model needs {width} "
                   f"({width // n} x {n} coordinates)")
    if ckpt.z.shape[1] != n:
        raise _bad(path, "z", f"{ckpt.z.shape[1]} columns, this model has {n} coordinates")
    tol = 1e-9 * max(1.0, abs(float(grid[-1])))
    if s.method not in FIXED_STEP:
        # the segments the scipy loop integrates: law breakpoints end them
        # (sdsm.solve.integrate, Method.restarts); the time lies in its segment
        t_end = float(grid[-1])
        bounds = [float(b) for b in model.meta.breakpoints if b < t_end] + [t_end]
        segments = len(bounds)
        if ckpt.segment >= segments:
            raise _bad(path, "segment", f"{ckpt.segment}, this run has {segments} segment"
                       f"{'s' * (segments != 1)} (0 .. {segments - 1})")
        lo = bounds[ckpt.segment - 1] if ckpt.segment else float(grid[0])
        if not lo - tol <= ckpt.time <= bounds[ckpt.segment] + tol:
            raise _bad(path, "segment", f"{ckpt.segment} spans [{lo:g}, "
                       f"{bounds[ckpt.segment]:g}] s, the checkpoint time {ckpt.time:g} s is "
                       "outside it")
    k = ckpt.next_index
    if ckpt.time < grid[k - 1] - tol or (k < grid.size and ckpt.time > grid[k] + tol):
        raise _bad(path, "time", f"{ckpt.time!r} s is not after output {k - 1} (t = "
                   f"{grid[k - 1]:g} s) and before the next, as next_index = {k} requires")


def _changed(recorded: str, inputs) -> str:
    """Which input differs between the checkpoint's record and the case now."""
    try:
        before = {r["key"]: r for r in json.loads(recorded)}
    except (TypeError, ValueError, KeyError):
        return "the input_files record is unreadable"
    for f in inputs.files:
        old = before.pop(f.key, None)
        if old is None:
            return f"{f.key} ({f.name}) is new"
        if old.get("name") != f.name or old.get("sha256") != f.sha256:
            return f"{f.name} ({f.key}) changed"
    for key, old in before.items():
        return f"{old.get('name')} ({key}) is no longer read"
    return "the case's overrides changed"


def _shown(value) -> str:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    text = repr(value) if value is not None else "missing"
    return text if len(text) <= 60 else text[:57] + "..."


def remove(path: str | os.PathLike) -> None:
    """Delete a checkpoint (after the run it belongs to completed); anything else at ``path``
    (another file, a symlink) is left alone."""
    path = Path(path)
    with contextlib.suppress(OSError):
        if stat.S_ISREG(os.lstat(path).st_mode) and CHECKPOINT.recognise(path):
            os.unlink(path)


def _plain(value):
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.generic):
        return value.item()
    return value


__all__ = ["CHECKPOINT", "load", "path_for", "read", "remove", "save"]
