"""One task of a study: run one case and write its own files (never another task's).

A task writes ``<dir>/cases/<index>.h5`` (atomically, by :func:`sdsm.runner.run_case`; a
damaged file of that name is replaced, a symlink or special file refused) when it
succeeds, or ``<dir>/cases/<index>.error.json`` (message and exit code, beside the result up to
the failure) when it fails, so concurrent tasks never collide. While it runs it holds an
exclusive ``flock`` on ``<dir>/cases/<index>.lock`` (released by the kernel however the process
ends), so a second process never runs the same task and readers see it in progress. The lock
file records the owner's pid and host; a lock left by a killed task (the file still there, or
its ``flock`` kept by a process that inherited the descriptor, while the recorded pid on this
host no longer exists) is stale: the next run takes it over and says so
(:attr:`TaskOutcome.note`). ``SIGTERM`` stops it with the checkpoint ``<index>.h5.ckpt`` and
a partial result; running the task again continues from the checkpoint.

:func:`task_state` tells from those files whether a task is done (its output's ``case_sha256``
matches, the input files it records are unchanged and ``complete`` is true), running, failed,
interrupted (a partial result flagged ``interrupted``), partial (an output that is incomplete,
unreadable or of another case or other inputs) or missing.
"""
from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Optional

from sdsm.errors import SdsmError
from sdsm.output.atomic import ANY, Artefact, text_starting, write_text

EXIT_INTERNAL = 70

DONE, MISSING, FAILED, PARTIAL = "done", "missing", "failed", "partial"
RUNNING, INTERRUPTED, SKIPPED = "running", "interrupted", "skipped"
LOCK_TRIES = 10
TASK_RECORD = Artefact("task record", text_starting(r'\{\s*"index": -?[0-9]+,\s*"case_sha256": "'))
"""A task's error record ``<index>.error.json`` (its first keys are the index and case hash)."""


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
    """What a task did: ``status`` is ``done``, ``failed``, ``interrupted``, ``running`` (run by
    another process: not run here) or ``skipped`` (found done once its lock was held: another
    process finished it meanwhile); times in seconds."""

    index: int
    status: str
    message: str = ""
    exit_code: int = 0
    seconds: float = 0.0
    solver_seconds: float = 0.0
    note: str = ""  # e.g. the stale lock of a killed task taken over


@dataclass(frozen=True)
class Lock:
    """What :func:`task_lock` got: ``owned`` (true: the lock is held), and a note when a stale
    lock of a killed task was taken over."""

    owned: bool
    note: str = ""

    def __bool__(self) -> bool:
        return self.owned


def case_paths(directory: str | os.PathLike, index: int) -> tuple[Path, Path]:
    """``(<dir>/cases/<index>.h5, <dir>/cases/<index>.error.json)``."""
    cases = Path(directory) / "cases"
    return cases / f"{index}.h5", cases / f"{index}.error.json"


def lock_path(spec: TaskSpec) -> Path:
    """``<dir>/cases/<index>.lock``, held while the task runs."""
    return Path(spec.output).with_suffix(".lock")


@contextlib.contextmanager
def task_lock(spec: TaskSpec):
    """Hold the task's lock for the block; yields a :class:`Lock`, false (holding nothing) when
    another live process holds it. The lock file is removed before the lock is released."""
    import fcntl
    import socket

    path = lock_path(spec)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = None
    note = ""
    for attempt in range(LOCK_TRIES):
        try:  # never through a symlink planted at the lock's path (it would open its target)
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
        except OSError as exc:
            from sdsm.errors import OutputError

            raise OutputError(f"{path}: cannot take the task's lock ({exc.strerror or exc}; a "
                              "symlink there is refused)") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:  # another task, or a reader's shared lock for a moment
            stale = _stale(_owner(fd))
            inode = os.fstat(fd).st_ino
            os.close(fd)
            fd = None
            if stale:  # held by a process that inherited a killed task's descriptor
                note = stale
                _remove_lock_file(path, inode)  # a new one next: that process keeps the old
                continue
            time.sleep(0.02)
            continue
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:
            left = _owner(fd)  # an owner removes the file before releasing it: a killed one
            if left:
                note = note or _stale(left) or (
                    f"took over the lock left by pid {left.get('pid', '?')} on "
                    f"{left.get('host', '?')} (it ended without releasing it: killed?)")
            break
        os.close(fd)  # locked a file its owner removed meanwhile: lock the new one
        fd = None
    if fd is None:
        yield Lock(False)
        return
    try:
        os.ftruncate(fd, 0)
        os.lseek(fd, 0, os.SEEK_SET)
        os.write(fd, json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                                 "started": time.strftime("%Y-%m-%dT%H:%M:%SZ",
                                                          time.gmtime())}).encode())
        yield Lock(True, note)
    finally:
        with contextlib.suppress(OSError):
            os.unlink(path)
        os.close(fd)


def _remove_lock_file(path: Path, inode: int) -> None:
    """Remove the lock file at ``path`` if it is still the file ``inode`` (a stale one). Takers
    of stale locks go one at a time (an ``flock`` on the directory), so a second one never
    removes the new lock file of the first."""
    import fcntl

    directory = os.open(path.parent, os.O_RDONLY)
    try:
        fcntl.flock(directory, fcntl.LOCK_EX)
        with contextlib.suppress(FileNotFoundError):
            if os.stat(path).st_ino == inode:
                os.unlink(path)
    finally:
        os.close(directory)


def _owner(fd: int) -> dict:
    """The owner record of an open lock file (empty when there is none)."""
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        info = json.loads(os.read(fd, 4096).decode() or "{}")
    except (OSError, ValueError, UnicodeDecodeError):
        return {}
    return info if isinstance(info, dict) else {}


def _stale(owner: dict) -> str:
    """A note when ``owner`` is a process of this host that no longer exists, else ''."""
    import socket

    pid = owner.get("pid")
    if (not isinstance(pid, int) or isinstance(pid, bool) or pid <= 0
            or owner.get("host") != socket.gethostname() or _alive(pid)):
        return ""
    return (f"took over the stale lock of pid {pid} on {owner['host']} since "
            f"{owner.get('started', '?')} (no such process: killed?)")


def _alive(pid: int) -> bool:
    """Whether process ``pid`` exists on this host (a zombie, killed but not yet reaped by
    its parent, does not count)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as f:
            return f.read().rpartition(")")[2].split()[0] != "Z"
    except (OSError, IndexError):
        return True


def running(spec: TaskSpec) -> Optional[str]:
    """Who runs the task (``pid N on HOST since T``) while its lock is held, else None (also
    for a stale lock: held, but its recorded owner on this host no longer exists)."""
    import fcntl

    try:
        fd = os.open(lock_path(spec), os.O_RDONLY)
    except OSError:
        return None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            info = _owner(fd)
            if _stale(info):
                return None
            return (f"running (pid {info.get('pid', '?')} on {info.get('host', '?')} since "
                    f"{info.get('started', '?')})")
        fcntl.flock(fd, fcntl.LOCK_UN)
        return None
    finally:
        os.close(fd)


def run_task(spec: TaskSpec, log_progress: bool = False) -> TaskOutcome:
    """Run one case and write its result (or its error record); never raises for case errors.

    A task whose lock another process holds is not run (status ``running``); an interrupted
    one (``SIGTERM``) returns status ``interrupted`` (exit code 75) and continues from its
    checkpoint when it runs again."""
    start = time.perf_counter()
    with task_lock(spec) as lock:
        outcome = _locked_run(spec, start, log_progress, lock.owned)
    return dataclasses.replace(outcome, note=lock.note) if lock.note else outcome


def _locked_run(spec: TaskSpec, start: float, log_progress: bool, owned: bool,
                run=None) -> TaskOutcome:
    """:func:`run_task` once the lock is taken (``owned``) or found held by another process;
    ``run(spec, start, log_progress)`` runs the case (default :func:`_run`)."""
    from sdsm.errors import Interrupted

    if not owned:
        return TaskOutcome(spec.index, RUNNING, "running in another process", 0)
    output = Path(spec.output)
    if output.exists() and output_problem(output, spec.case_sha256, spec.modes_at) is None:
        # finished by another process between the caller's look and taking the lock
        return TaskOutcome(spec.index, SKIPPED, "already done", 0)
    with contextlib.suppress(FileNotFoundError):
        os.unlink(spec.error_path)  # the last attempt's record goes with a new attempt
    try:
        return (run or _run)(spec, start, log_progress)
    except Interrupted as exc:
        return TaskOutcome(spec.index, INTERRUPTED, " ".join(str(exc).split()),
                           int(exc.exit_code), time.perf_counter() - start)
    except SdsmError as exc:
        message, code = " ".join(str(exc).split()), int(exc.exit_code)
    except Exception as exc:  # noqa: BLE001 - recorded, the other tasks go on
        message = f"internal error: {type(exc).__name__}: {' '.join(str(exc).split())}"
        code = EXIT_INTERNAL
    record = {"index": spec.index, "case_sha256": spec.case_sha256,
              "overrides": list(spec.overrides), "message": message, "exit_code": code}
    with contextlib.suppress(OSError):
        write_json(Path(spec.error_path), record)
    return TaskOutcome(spec.index, FAILED, message, code, time.perf_counter() - start)


def _case(spec: TaskSpec, variants=None):
    """The case document of ``spec`` (its text must be the planned one); ``variants``: a
    :func:`sdsm.case.loader.case_variants` of its base text, shared by a group's cases."""
    from sdsm.batch.study import with_text

    if variants is None:
        variants = _variants(spec)
    doc = with_text(variants(spec.overrides))
    if doc.sha256 != spec.case_sha256 and doc.overrides:
        doc = variants(spec.overrides)  # a plan of the Python emitter's text (no libyaml)
    if doc.sha256 != spec.case_sha256:
        raise ManifestError(f"task {spec.index}: the case text differs from the planned one "
                            f"(sha256 {doc.sha256[:12]}, planned {spec.case_sha256[:12]}); "
                            "re-plan the study")
    return doc


def _variants(spec: TaskSpec):
    """The base text of ``spec`` parsed once for all its variants."""
    from sdsm.case.loader import case_variants

    return case_variants(spec.base_text, name=spec.base_name, base_dir=Path(spec.base_dir))


def _run(spec: TaskSpec, start: float, log_progress: bool = False, *, doc=None, model=None,
         integrate=None) -> TaskOutcome:
    """Run the case of ``spec`` to its files (``doc``, ``model`` and ``integrate``: see
    :func:`sdsm.runner.run_case`; a stacked group passes its case's outcome)."""
    from sdsm.runner import AUTO, progress_lines, run_case

    doc = _case(spec) if doc is None else doc
    output = Path(spec.output)
    output.parent.mkdir(parents=True, exist_ok=True)
    solver = doc.case.solver
    progress = (progress_lines(solver.start_time, solver.end_time, f"task {spec.index}: ")
                if log_progress else None)
    # force: <dir>/cases/<index>.h5 is this task's own file in the batch directory sdsm made,
    # so a damaged one there is run again (a symlink or special file is refused even so)
    _, result = run_case(doc, output, resume=AUTO, progress=progress, modes_at=spec.modes_at,
                         force=True, model=model, integrate=integrate, extra_attrs={
        "study_text": spec.study_text,
        "study_sha256": spec.study_sha256,
        "study_path": spec.study_path,
        "task_index": int(spec.index),
    })
    return TaskOutcome(spec.index, DONE, "completed", 0, time.perf_counter() - start,
                       float(result.stats.get("wall_time", 0.0)))


def run_group(specs: list[TaskSpec], log_progress: bool = False) -> list[TaskOutcome]:
    """Run the cases of ``specs`` as one unit of work; returns their outcomes (never raises
    for case errors).

    Stacking rule (:data:`sdsm.solve.integrators.STACKED_RULE`): the cases of a method with a
    stacked implementation (fixed-step ``generalized_alpha``) are built, and those of one
    structural signature (:func:`sdsm.solve.stacked.signature`: the same coordinates, kernel
    layout, output times and steps) that start from the same output (from the beginning, or
    from checkpoints at one output time) are integrated together when there are at least two
    of them (:func:`sdsm.solve.integrate.run_group`, one stacked solve per step); every other
    case (another method, a signature of its own, a checkpoint that does not fit, one that
    fails to build) runs case by case (:func:`run_task`). Either way each case holds its own
    lock while the group runs and gets its own files, written by :func:`sdsm.runner.run_case`
    exactly as a single run writes them; its result's statistics record ``stacked`` (the
    group size). A case failing in the group leaves the group with its error and partial
    result, the others go on. ``SIGTERM`` stops the group between two output intervals:
    every unfinished case gets its checkpoint and partial result, and the next run continues
    them as a group from their checkpoints.
    """
    from sdsm.solve import stop as _stop

    outcomes: dict[int, TaskOutcome] = {}
    variants: dict = {}
    with contextlib.ExitStack() as held, _stop.armed():
        candidates = []
        for spec in specs:
            lock = held.enter_context(task_lock(spec))
            key = (spec.base_text, spec.base_name, spec.base_dir)
            if key not in variants:
                variants[key] = _variants(spec)
            prepared = _prepared(spec, lock.owned, variants[key])
            if _stop.received():
                outcomes[spec.index] = _not_started(spec)
            elif prepared is None:
                outcome = _locked_run(spec, time.perf_counter(), log_progress, lock.owned)
                outcomes[spec.index] = (dataclasses.replace(outcome, note=lock.note)
                                        if lock.note else outcome)
            else:
                candidates.append((spec, lock) + prepared)
        groups: dict = {}
        for entry in candidates:
            groups.setdefault(entry[4], []).append(entry)
        for members in groups.values():
            integrated, share = [None] * len(members), 0.0
            if len(members) >= 2 and not _stop.received():
                from sdsm.solve.integrate import run_group as integrate_group

                t0 = time.perf_counter()
                integrated = integrate_group([m[3] for m in members],
                                             resume_from=[m[5] for m in members])
                share = (time.perf_counter() - t0) / len(members)
            for (spec, lock, doc, model, _, _), got in zip(members, integrated):
                if got is None and _stop.received():
                    outcomes[spec.index] = _not_started(spec)
                    continue
                t0 = time.perf_counter()
                replay = None if got is None else _replay(got)
                outcome = _locked_run(spec, t0, log_progress, True, run=lambda s, st, lp: _run(
                    s, st, lp, doc=doc, model=model, integrate=replay))
                if got is not None:
                    outcome = dataclasses.replace(outcome, seconds=outcome.seconds + share)
                outcomes[spec.index] = (dataclasses.replace(outcome, note=lock.note)
                                        if lock.note else outcome)
    return [outcomes[spec.index] for spec in specs]


def stackable(method: str) -> bool:
    """Whether cases of ``method`` may be integrated in stacked groups (:func:`run_group`,
    :func:`sdsm.solve.integrators.stackable`)."""
    from sdsm.solve.integrators import stackable as has_stacked

    return has_stacked(method)


def _not_started(spec: TaskSpec) -> TaskOutcome:
    from sdsm.errors import Interrupted

    return TaskOutcome(spec.index, INTERRUPTED, "not started: SIGTERM received",
                       Interrupted.exit_code)


def _prepared(spec: TaskSpec, owned: bool, variants=None):
    """``(doc, model, key, checkpoint)`` of a case that may join a stacked group (``key``: its
    signature and the output it starts from; ``checkpoint`` the one it continues from, or
    None), or None: it runs on its own (not owned, done, another method, a checkpoint that
    does not load, an error)."""
    from sdsm.output import checkpoint as _checkpoint

    output = Path(spec.output)
    if not owned or (output.exists()
                     and output_problem(output, spec.case_sha256, spec.modes_at) is None):
        return None
    try:
        import sdsm.api as api
        from sdsm.case.budget import check_budget
        from sdsm.case.locate import located
        from sdsm.solve.integrate import output_times
        from sdsm.solve.stacked import signature

        doc = _case(spec, variants)
        settings = doc.case.solver
        if not stackable(settings.method):
            return None
        with located(doc):
            check_budget(doc.case)
        doc.inputs
        model = api.build(doc)
        ckpt, start = None, None
        path = _checkpoint.path_for(output)
        if path.exists():  # run_case continues from it too (resume "auto")
            ckpt = _checkpoint.load(path, doc, model)
            start = (ckpt.next_index, ckpt.time)
        times = output_times(settings.start_time, settings.end_time, settings.output_step)
        return doc, model, (signature(model, model.meta.solver, times), start), ckpt
    except Exception:  # noqa: BLE001 - the case runs on its own and records its error there
        return None


def _replay(got):
    """``integrate(model, progress=, resume_from=)`` handing on a stacked group's outcome of
    one case (its result, or the error its own run would raise)."""
    def integrate(model, progress=None, resume_from=None):
        if isinstance(got, BaseException):
            raise got
        return got
    return integrate


def task_state(spec: TaskSpec) -> tuple[str, str]:
    """``(state, detail)`` of a task from its files: done, running, failed, interrupted,
    partial or missing."""
    who = running(spec)
    if who is not None:
        return RUNNING, who
    output = Path(spec.output)
    problem = output_problem(output, spec.case_sha256, spec.modes_at) if output.exists() else ""
    if problem is None:
        return DONE, ""
    failed = _error_record(spec)
    if failed is not None:
        return FAILED, failed["message"]
    if problem:
        stopped = _interruption(output, spec.case_sha256)
        if stopped is not None:
            return INTERRUPTED, stopped
        return PARTIAL, problem
    return MISSING, ""


def _interruption(output: Path, case_sha256: str) -> Optional[str]:
    """The message of a partial result of the case flagged ``interrupted`` (None otherwise)."""
    import h5py

    from sdsm.output.checkpoint import path_for

    try:
        with h5py.File(output, "r") as f:
            a = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
    except OSError:
        return None
    if a.get("outcome") != INTERRUPTED or a.get("case_sha256") != case_sha256:
        return None
    ckpt = "checkpoint present" if path_for(output).exists() else "no checkpoint"
    return f"{a.get('message', 'interrupted')} ({ckpt}; run the task again to continue)"


def output_problem(path: Path, case_sha256: str, modes_at: Optional[float]) -> Optional[str]:
    """Why the file at ``path`` is not a finished output of the case (None when it is): it
    must be complete, of the case text (``case_sha256``) and of the input files it records,
    as they are now (:func:`sdsm.case.inputs.changed_file`)."""
    import h5py

    from sdsm.case.inputs import changed_file

    try:
        with h5py.File(path, "r") as f:
            if not bool(f.attrs.get("complete", False)):
                outcome = f.attrs.get("outcome", "")
                outcome = outcome.decode() if isinstance(outcome, bytes) else str(outcome)
                return (f"incomplete ({outcome})" if outcome else
                        "incomplete (no complete attribute)")
            sha = f.attrs.get("case_sha256", "")
            sha = sha.decode() if isinstance(sha, bytes) else str(sha)
            if sha != case_sha256:
                return f"an output of another case (case_sha256 {sha[:12]})"
            changed = changed_file(f.attrs.get("input_files", "[]"))
            if changed is not None:
                # the same case text over an edited CSV: its metrics are stale
                return f"an output of other inputs ({changed} changed since)"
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


def write_json(path: Path, data, artefact: Artefact = TASK_RECORD, force: bool = False) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, json.dumps(data, indent=2) + "\n", artefact, force=force)


def write_text_atomic(path: Path, text: str, artefact: Artefact = ANY, *,
                      force: bool = False) -> None:
    """Write ``text`` to a temporary file beside ``path`` and rename it onto ``path``, so
    concurrent readers never see a partial file (:func:`sdsm.output.atomic.write_text`: only
    an ``artefact`` of the same kind is replaced without ``force``; mode ``0666 & ~umask``)."""
    write_text(path, text, artefact, force=force)


def outcome_dict(outcome: TaskOutcome) -> dict:
    return asdict(outcome)
