"""Run one case to its result file so that nothing is lost: what ``sdsm run`` and every study
task do (:func:`run_case`).

- A complete run writes the result atomically (``complete = True`` written last) and removes
  any checkpoint of the case.
- ``SIGTERM`` during the integration (see :mod:`sdsm.solve.stop`) stops it between two steps:
  the checkpoint ``<output>.ckpt`` is written, then the partial result (``complete = False``,
  ``outcome = interrupted``, ``time_reached``), and :class:`~sdsm.errors.Interrupted` is raised
  (exit code 75). ``resume=True`` continues from the checkpoint.
- A physics error during the run (integrator failure, non-finite state, a rope going slack or a
  length reaching zero later in the run) keeps the result up to that point (``complete =
  False``, ``outcome = failed``, the message) and re-raises the :class:`~sdsm.errors.PhysicsError`
  (exit code 3).
"""
from __future__ import annotations

import contextlib
import os
import sys
from pathlib import Path
from typing import Callable, Optional

from sdsm.errors import CaseError, Interrupted, OutputError, PhysicsError
from sdsm.solve import checkpoint as _checkpoint
from sdsm.solve import stop as _stop

AUTO = "auto"
"""``resume=AUTO``: continue from a checkpoint of this case when there is one, else start."""


def run_case(doc, path: str | os.PathLike | None = None, *, resume: bool | str = False,
             progress: Optional[Callable[[float], None]] = None, modes_at: Optional[float] = None,
             extra_attrs: Optional[dict] = None, handle_signals: bool = True,
             strict: bool = False, warn: Optional[Callable[[str], None]] = None,
             model=None, integrate: Optional[Callable] = None):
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
        Also write the modes of the system frozen at this time.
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
    model, integrate : optional
        The model already built from ``doc``, and ``integrate(model, progress=, resume_from=)``
        in place of :func:`sdsm.api.run` (a study's stacked group integrates its cases together
        and hands each one's result or error to this function, so it is written the same way).
    """
    import sdsm.api as api  # looked up at call time: tests may stand in for api.run
    from sdsm.case.budget import check_budget
    from sdsm.case.locate import located
    from sdsm.output.hdf5 import resolve_output, write_result

    with located(doc):  # before anything is built or written
        check_budget(doc.case)

    armed = _stop.armed() if handle_signals else contextlib.nullcontext()
    with armed:
        doc.inputs  # the input files hashed before the model is built from them
        model = api.build(doc) if model is None else model
        if strict and model.warnings:
            from sdsm.case.plausibility import strict_error

            raise strict_error(doc, model.warnings)
        for warning in model.warnings if warn is not None else ():
            warn(warning.located(doc))
        target = resolve_output(doc, path)
        ckpt_path = _checkpoint.path_for(target)
        start = _start(doc, ckpt_path, resume, model)
        try:
            result = (integrate or api.run)(model, progress=progress, resume_from=start)
        except Interrupted as exc:
            _checkpoint.save(exc.checkpoint, ckpt_path, doc)
            write_result(exc.partial, doc, target, extra_attrs=extra_attrs)
            raise Interrupted(f"{exc}; checkpoint {ckpt_path}, partial result {target} "
                              "(complete = false); continue with --resume", time=exc.time,
                              partial=exc.partial, checkpoint=exc.checkpoint) from None
        except PhysicsError as exc:
            raise _kept(exc, doc, target, extra_attrs) from None
        frozen = api.modes(model, at=modes_at) if modes_at is not None else None
        written = write_result(result, doc, target, modes=frozen, extra_attrs=extra_attrs)
        _checkpoint.remove(ckpt_path)
    return written, result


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


def _start(doc, ckpt_path: Path, resume, model):
    if resume is True:
        return _checkpoint.load(ckpt_path, doc, model)
    if resume == AUTO and ckpt_path.exists():
        with contextlib.suppress(CaseError):
            return _checkpoint.load(ckpt_path, doc, model)
    return None


def _kept(exc: PhysicsError, doc, target: Path, extra_attrs) -> PhysicsError:
    """Write the partial result of a failed run; the error, saying where the output is."""
    from sdsm.output.hdf5 import write_result

    partial = exc.partial
    if partial is None:
        return exc
    try:
        write_result(partial, doc, target, extra_attrs=extra_attrs)
    except OutputError:
        return exc
    kept = PhysicsError(f"{exc}; the result up to t = {partial.time[-1]:.6g} s is kept in "
                        f"{target} (complete = false)", time=exc.time, component=exc.component)
    kept.partial = partial
    return kept


__all__ = ["AUTO", "progress_lines", "run_case"]
