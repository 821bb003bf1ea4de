"""Checkpoints of an interrupted run: everything :func:`sdsm.solve.integrate.run` needs to
continue, and the case it belongs to.

A checkpoint file (HDF5, default ``<output>.ckpt`` beside the result) holds the state at the
time reached, the output rows already computed, the integrator's step size and counters, and
the case hash and sdsm version; it is written to a temporary file and renamed, like the
results, with the same file mode, and replaces only a checkpoint (:data:`CHECKPOINT`). A
*finished* checkpoint (``next_index`` = every output time, :func:`finished`) holds a whole
integration whose result could not be written (``SIGTERM`` during the write): resuming from it
only writes the result. Continuing an explicit Runge-Kutta method (DOP853, RK45, RK23) or
generalized-alpha from a checkpoint repeats the uninterrupted run exactly; implicit methods
(Radau, BDF, LSODA) restart their step-size and Newton history and agree to the solver
tolerance.
"""
from __future__ import annotations

import contextlib
import os
import stat
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sdsm.errors import CaseError, OutputError
from sdsm.output.atomic import Artefact, atomic_path, file_mode, hdf5_file, hdf5_with

SUFFIX = ".ckpt"
KIND = "sdsm checkpoint"
FORMAT = 1
CHECKPOINT = Artefact("checkpoint", hdf5_with(lambda a: a.get("kind") == KIND))
"""An sdsm checkpoint: what a checkpoint write may replace."""


@dataclass(frozen=True)
class Checkpoint:
    """The state of an interrupted integration.

    ``state`` is ``(z, z')`` for the scipy methods and ``(z, z', a)`` for generalized-alpha;
    ``z``, ``zdot`` are the output rows ``0 .. next_index - 1`` already computed; ``segment``
    the law segment being integrated; ``step`` the integrator's next step size (None: choose);
    ``times`` ``(t0, t1, count)`` of the output grid.
    """

    method: str
    time: float
    state: np.ndarray
    next_index: int
    z: np.ndarray
    zdot: np.ndarray
    segment: int = 0
    step: float | None = None
    counts: dict = field(default_factory=dict)
    wall_time: float = 0.0
    times: tuple = ()
    case_sha256: str = ""
    sdsm_version: str = ""


def path_for(output: str | os.PathLike) -> Path:
    """The checkpoint path of a result path: ``<output>.ckpt``."""
    output = Path(output)
    return output.with_name(output.name + SUFFIX)


def finished(result) -> Checkpoint:
    """The checkpoint of a completed integration ``result`` (every output row; its state is
    the last row and is never integrated from: resuming only writes the result)."""
    stats = result.stats
    z, zdot = np.asarray(result.z, dtype=float), np.asarray(result.zdot, dtype=float)
    state = [z[-1], zdot[-1]]
    if stats.get("method") == "generalized_alpha":
        state.append(np.zeros_like(z[-1]))  # the (z, z', a) shape of that method's state
    counts = {k: int(stats[k]) for k in ("nfev", "njev", "nlu", "steps") if k in stats}
    return Checkpoint(method=str(stats.get("method", "")), time=float(result.time[-1]),
                      state=np.concatenate(state), next_index=int(result.time.size), z=z,
                      zdot=zdot, segment=max(0, int(stats.get("segments", 1)) - 1),
                      counts=counts, wall_time=float(stats.get("wall_time", 0.0)),
                      times=(float(result.time[0]), float(result.time[-1]),
                             int(result.time.size)))


def save(checkpoint: Checkpoint, path: str | os.PathLike, doc, *, force: bool = False) -> Path:
    """Write ``checkpoint`` of the case ``doc`` to ``path`` atomically (replacing only a
    checkpoint, or with ``force`` another regular file); returns the path."""
    import sdsm

    path = Path(path)
    try:
        with atomic_path(path, file_mode(), artefact=CHECKPOINT, force=force) as tmp, \
                hdf5_file(tmp) as f:
            a = f.attrs
            a.update(kind=KIND, format=FORMAT, sdsm_version=sdsm.__version__,
                     case_name=doc.case.name, case_sha256=doc.sha256, method=checkpoint.method,
                     time=float(checkpoint.time), next_index=int(checkpoint.next_index),
                     segment=int(checkpoint.segment), wall_time=float(checkpoint.wall_time),
                     step=np.nan if checkpoint.step is None else float(checkpoint.step),
                     times=np.asarray(checkpoint.times, dtype=float))
            for key, value in checkpoint.counts.items():
                a["count_" + key] = int(value)
            f.create_dataset("state", data=np.asarray(checkpoint.state, dtype=float))
            f.create_dataset("z", data=np.asarray(checkpoint.z, dtype=float))
            f.create_dataset("zdot", data=np.asarray(checkpoint.zdot, dtype=float))
            a["complete"] = True
    except OSError as exc:
        raise OutputError(f"cannot write checkpoint {path}: {exc.strerror or exc}") from None
    return path


def load(path: str | os.PathLike, doc) -> Checkpoint:
    """Read the checkpoint at ``path`` for the case ``doc``.

    Raises
    ------
    CaseError
        When the file is missing or unreadable, not a checkpoint, or belongs to another case
        text (``case_sha256``) or sdsm version; the message names the file.
    """
    import h5py

    import sdsm

    path = Path(path)
    if not path.exists():
        raise CaseError(f"{path}: no checkpoint to resume from (run without --resume)")
    try:
        with h5py.File(path, "r") as f:
            a = {k: _plain(v) for k, v in f.attrs.items()}
            if a.get("kind") != KIND or not a.get("complete"):
                raise CaseError(f"{path}: not a complete sdsm checkpoint")
            arrays = {name: f[name][()] for name in ("state", "z", "zdot")}
    except (OSError, KeyError) as exc:
        raise CaseError(f"{path}: unreadable checkpoint ({' '.join(str(exc).split())})") from None
    if a.get("case_sha256") != doc.sha256:
        raise CaseError(f"{path}: the checkpoint belongs to another case text (case_sha256 "
                        f"{str(a.get('case_sha256'))[:12]}, this case {doc.sha256[:12]}); "
                        "start again with --force (without --resume)")
    if a.get("sdsm_version") != sdsm.__version__:
        raise CaseError(f"{path}: the checkpoint was written by sdsm {a.get('sdsm_version')}, "
                        f"this is sdsm {sdsm.__version__}; start again with --force (without "
                        "--resume)")
    step = float(a["step"])
    counts = {k[len("count_"):]: int(v) for k, v in a.items() if k.startswith("count_")}
    return Checkpoint(method=str(a["method"]), time=float(a["time"]), state=arrays["state"],
                      next_index=int(a["next_index"]), z=arrays["z"], zdot=arrays["zdot"],
                      segment=int(a["segment"]), step=None if np.isnan(step) else step,
                      counts=counts, wall_time=float(a["wall_time"]),
                      times=tuple(np.asarray(a["times"], dtype=float).tolist()),
                      case_sha256=str(a["case_sha256"]), sdsm_version=str(a["sdsm_version"]))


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


__all__ = ["CHECKPOINT", "Checkpoint", "finished", "load", "path_for", "remove", "save"]
