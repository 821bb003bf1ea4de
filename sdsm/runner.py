"""Run one case to its result file so that nothing is lost: what ``sdsm run`` and every study
task do (:func:`run_case`).

- A complete run writes the result atomically (``complete = True`` written last) and removes
  any checkpoint of the case.
- ``SIGTERM`` during the integration (see :mod:`sdsm.solve.stop`) stops it between two steps:
  the checkpoint ``<output>.ckpt`` is written, then the partial result (``complete = False``,
  ``outcome = interrupted``, ``time_reached``), and :class:`~sdsm.errors.Interrupted` is raised
  (exit code 75). ``resume=True`` continues from the checkpoint.
- ``SIGTERM`` while the finished run is written (modes, result, post-processing) stops the
  write within a block of rows: the temporary is removed, the whole integration is saved as a
  *finished* checkpoint (seconds, not the minutes a large result can take, so it fits a
  scheduler's grace time) and :class:`~sdsm.errors.Interrupted` is raised (exit code 75);
  ``resume=True`` then only writes the result. ``SIGINT`` there stops the write the same way
  and leaves nothing (exit code 130). Before the integration (building the model) both end the
  process at once (143, 130): nothing is written yet.
- A physics error during the run (integrator failure, non-finite state, a rope going slack or a
  length reaching zero later in the run) keeps the result up to that point (``complete =
  False``, ``outcome = failed``, the message) and re-raises the :class:`~sdsm.errors.PhysicsError`
  (exit code 3).
- An existing checkpoint is never silently replaced: without ``resume`` a run refuses to start
  while ``<output>.ckpt`` exists (continue it with ``resume=True``, or give ``force=True`` to
  start again; the old checkpoint is then replaced by the next one, or removed when the run
  completes). Paths are checked before the run: a symlink, special file or a file that is not
  ours at the result or checkpoint path is refused (:mod:`sdsm.output.atomic`).
"""
from __future__ import annotations

import contextlib
import os
import signal
import sys
from pathlib import Path
from typing import Callable, Optional

from sdsm.errors import CaseError, Interrupted, OutputError, PhysicsError
from sdsm.output import checkpoint as _checkpoint
from sdsm.output.atomic import check_target
from sdsm.solve import stop as _stop
from sdsm.solve.checkpoint import finished

AUTO = "auto"
"""``resume=AUTO``: continue from a checkpoint of this case when there is one, else start."""


def run_case(doc, path: str | os.PathLike | None = None, *, resume: bool | str = False,
             progress: Optional[Callable[[float], None]] = None, modes_at: Optional[float] = None,
             extra_attrs: Optional[dict] = None, handle_signals: bool = True,
             strict: bool = False, warn: Optional[Callable[[str], None]] = None,
             force: bool = False, model=None, integrate: Optional[Callable] = None,
             summary=None):
    """Build, integrate and write the case ``doc``; returns ``(path written, result)``.

    Parameters
    ----------
    path : path, optional
        The result file (default ``output.path`` of the case or ``outputs/<name>.h5``); the
        checkpoint is ``<path>.ckpt``.
    resume : bool or ``"auto"``
        True: continue from the checkpoint (a :class:`~sdsm.errors.CaseError` when there is
        none, or it belongs to another case text or sdsm version). ``"auto"``: continue when a
        checkpoint of this case exists, else start from the beginning (study tasks).
    modes_at : float, optional
        Also write the modes of the system at this time (:func:`sdsm.solve.modal.modes`,
        transport full).
    extra_attrs : mapping, optional
        Root attributes for the result (and a partial result), see
        :func:`sdsm.output.hdf5.write_result`.
    handle_signals : bool
        Catch ``SIGTERM`` during the run (main thread only) to stop with a checkpoint.
    strict : bool
        Refuse a case with plausibility warnings (``model.warnings``): a
        :class:`~sdsm.errors.CaseError` listing them, before anything is written.
    warn : callable, optional
        Called with each warning as ``file:line: key.path: message`` before the integration
        starts (``sdsm run`` prints them on stderr). The result file records them either way
        (root attribute ``warnings``).
    force : bool
        Replace a regular file at the result or checkpoint path that is not ours, and start
        again although a checkpoint exists (without ``resume``).
    model, integrate : optional
        The model already built from ``doc``, and ``integrate(model, progress=, resume_from=)``
        in place of :func:`sdsm.solve.integrate.run` (a study's stacked group integrates its
        cases together and hands each one's result or error to this function, so it is written
        the same way).
    summary : SummaryPass, optional
        Given the blocks the result is written from (:func:`sdsm.output.hdf5.write_result`),
        so the run summary (:class:`sdsm.post.summary.SummaryPass`) costs no second
        recovery of the fields.
    """
    from sdsm.assembly.build import build
    from sdsm.solve import integrate as integration  # .run looked up at call time (tests)
    from sdsm.solve.modal import modes
    from sdsm.case.budget import check_budget
    from sdsm.case.locate import located
    from sdsm.output.hdf5 import resolve_output, write_result

    with located(doc):  # before anything is built or written
        check_budget(doc.case)
    doc.inputs  # the input files hashed before the model is built from them
    model = build(doc) if model is None else model
    if strict and model.warnings:
        from sdsm.case.plausibility import strict_error

        raise strict_error(doc, model.warnings)
    for warning in model.warnings if warn is not None else ():
        warn(warning.located(doc))
    target = resolve_output(doc, path, force=force)
    ckpt_path = _checkpoint.path_for(target)
    check_target(ckpt_path, _checkpoint.CHECKPOINT, force=force)
    start = _start(doc, ckpt_path, resume, model, force)
    armed = _stop.armed() if handle_signals else contextlib.nullcontext()
    with armed:
        try:
            result = (integrate or integration.run)(model, progress=progress, resume_from=start)
        except Interrupted as exc:
            raise _interrupted(exc, doc, target, ckpt_path, extra_attrs, force) from None
        except PhysicsError as exc:
            raise _kept(exc, doc, target, extra_attrs, force) from None
        written = None
        try:
            with _stop.deferred():  # signals stop the write between blocks (sdsm.solve.stop)
                frozen = modes(model, at=modes_at) if modes_at is not None else None
                _stop.poll()
                written = write_result(result, doc, target, modes=frozen,
                                       extra_attrs=extra_attrs, force=force, summary=summary)
        except _stop.Terminated as exc:
            if written is not None:
                # the signal came after the write's last poll and is raised at the end of the
                # block: the whole result is in place, so the run ends as terminated (exit
                # 143), not as interrupted with nothing written
                _checkpoint.remove(ckpt_path)
                raise
            if result.stats.get("method") == "dae_RK45":  # planar bodies: no checkpoint
                raise Interrupted(f"terminated ({signal.Signals(exc.signum).name}) while "
                                  f"writing the result of the finished run: nothing written to "
                                  f"{target}; a dae_RK45 run keeps no checkpoint, run it again",
                                  time=float(result.time[-1]), partial=None) from None
            ckpt = finished(result)
            _save_now(ckpt, ckpt_path, doc, force)
            raise Interrupted(f"terminated ({signal.Signals(exc.signum).name}) while writing "
                              f"the result of the finished run: nothing written to {target}; "
                              f"the whole integration is in the checkpoint {ckpt_path}, "
                              "continue with --resume (which only writes the result)",
                              time=ckpt.time, partial=None, checkpoint=ckpt) from None
        _checkpoint.remove(ckpt_path)
    return written, result


def _save_now(ckpt, ckpt_path: Path, doc, force: bool) -> None:
    """Save a checkpoint to its end: a further signal meanwhile is noted and dropped (the
    process is stopping anyway, and the checkpoint is what it keeps)."""
    with contextlib.suppress(_stop.Terminated, KeyboardInterrupt), _stop.deferred():
        _checkpoint.save(ckpt, ckpt_path, doc, force=force)


def _interrupted(exc: Interrupted, doc, target: Path, ckpt_path: Path, extra_attrs,
                 force: bool) -> Interrupted:
    """Save the checkpoint of an interrupted integration, then its partial result (which a
    further signal stops, the checkpoint being kept); the error saying what is where."""
    from sdsm.output.hdf5 import write_result

    if exc.checkpoint is not None:
        _save_now(exc.checkpoint, ckpt_path, doc, force)
    partial = f"partial result {target} (complete = false)"
    try:
        with _stop.deferred():
            write_result(exc.partial, doc, target, extra_attrs=extra_attrs, force=force)
    except (_stop.Terminated, KeyboardInterrupt):
        partial = "no partial result (stopped again while it was written)"
    if exc.checkpoint is None:  # a run that keeps none (dae_RK45): its message says so
        return Interrupted(f"{exc}; {partial}; run it again", time=exc.time,
                           partial=exc.partial, checkpoint=None)
    return Interrupted(f"{exc}; checkpoint {ckpt_path}, {partial}; continue with --resume",
                       time=exc.time, partial=exc.partial, checkpoint=exc.checkpoint)


def progress_lines(t0: float, t1: float, prefix: str = "") -> Callable[[float], None]:
    """A progress callback printing ``progress: t = ... s (N %)`` on stderr at every 10 % of
    the simulated time (for batch logs, where no progress bar is drawn)."""
    span = max(t1 - t0, 1e-300)
    shown = [0]

    def update(t: float) -> None:
        tenth = int(10.0 * min(max(t - t0, 0.0), span) / span)
        if tenth > shown[0]:
            shown[0] = tenth
            sys.stderr.write(f"{prefix}progress: t = {t:.6g} s ({10 * tenth} %)\n")
            sys.stderr.flush()

    return update


def _start(doc, ckpt_path: Path, resume, model, force: bool = False):
    if resume is True:
        return _checkpoint.load(ckpt_path, doc, model)
    if resume == AUTO and ckpt_path.exists():
        with contextlib.suppress(CaseError):
            return _checkpoint.load(ckpt_path, doc, model)
        return None
    if os.path.lexists(ckpt_path) and not force:
        raise OutputError(f"{ckpt_path}: a checkpoint of an interrupted run is there; continue "
                          "it with --resume, or give --force to start again (the checkpoint "
                          "is replaced by the new run's)")
    return None


def _kept(exc: PhysicsError, doc, target: Path, extra_attrs, force: bool = False
          ) -> PhysicsError:
    """Write the partial result of a failed run; the error, saying where the output is."""
    from sdsm.output.hdf5 import write_result

    partial = exc.partial
    if partial is None:
        return exc
    try:
        with _stop.deferred():
            write_result(partial, doc, target, extra_attrs=extra_attrs, force=force)
    except OutputError:
        return exc
    kept = PhysicsError(f"{exc}; the result up to t = {partial.time[-1]:.6g} s is kept in "
                        f"{target} (complete = false)", time=exc.time, component=exc.component)
    kept.partial = partial
    return kept


__all__ = ["AUTO", "progress_lines", "run_case"]
