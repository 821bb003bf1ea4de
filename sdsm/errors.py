"""Typed errors of the sdsm pipeline.

Every stage (``load_case -> build -> run -> write``) fails with one of these; callers branch on
the class or on :attr:`SdsmError.exit_code`, never on the message text. Messages are one line and
say what was expected and where (file and key path, component or interface id, time).
"""
from __future__ import annotations


def key_text(key) -> str:
    """A key path as users write it: ``('interfaces', 3) -> 'interfaces[3]'``,
    ``('components', 'hoist', 'length') -> 'components.hoist.length'`` (list items by id or
    index)."""
    out = ""
    for seg in key:
        out += f"[{seg}]" if isinstance(seg, int) else (f".{seg}" if out else str(seg))
    return out


class SdsmError(Exception):
    """Base class: a one-line message and the process exit code the CLI uses.

    ``key`` is the key path of the case element the error is about (list items by ``id`` or
    index, e.g. ``('components', 'hoist', 'length')``), or ``None``; the message then starts
    with it. :func:`sdsm.case.locate.locate` prefixes ``file:line: `` for a case read from a
    file (:func:`sdsm.build`, :func:`sdsm.check` and :func:`sdsm.write` do so for a
    :class:`~sdsm.case.CaseDocument`, ``sdsm run`` and ``sdsm modes`` for the run too).
    """

    exit_code = 1

    def __init__(self, message: str = "", *, key: tuple | None = None):
        self.key = tuple(key) if key else None
        self.detail = message
        super().__init__(f"{key_text(self.key)}: {message}" if self.key else message)


class CaseError(SdsmError):
    """The case file (or an override) is invalid: names the file, key path and line."""

    exit_code = 2


class BuildError(SdsmError):
    """The case is well-formed but cannot be assembled (names the component or interface by
    its ``key``)."""

    exit_code = 2


class InputError(SdsmError, ValueError):
    """A bad call of the Python API: of the step-by-step API (:class:`sdsm.Simulation`) an input
    name that is not an actuator, a value that is not a finite number, a step outside the run;
    a ``transport`` of :func:`sdsm.modes` that is not ``full`` or ``frozen``."""

    exit_code = 2


class PhysicsError(SdsmError):
    """The model became invalid during the run (slack rope, zero length, solver failure).

    ``time`` is the instant [s] and ``component`` the id where it happened, when known.
    """

    exit_code = 3

    def __init__(self, message: str, *, time: float | None = None, component: str | None = None):
        super().__init__(message)
        self.time = time
        self.component = component
        self.partial = None  # the Result up to the failure, when the run got that far

    @classmethod
    def out_of_range(cls, t: float, exc: ArithmeticError) -> "PhysicsError":
        """The model's coefficients overflowed at ``t`` (e.g. ``l**2`` of an absurd length)."""
        return cls(f"model coefficients out of floating-point range at t = {t:.6g} s "
                   f"({type(exc).__name__}: {exc})", time=t)


class Interrupted(SdsmError):
    """The run was asked to stop (``SIGTERM``) and stopped cleanly between two steps.

    ``time`` is the instant [s] reached, ``partial`` the :class:`~sdsm.solve.result.Result` up
    to it and ``checkpoint`` the :class:`~sdsm.solve.checkpoint.Checkpoint` to continue from.
    Exit code 75 (``EX_TEMPFAIL``: try again, with ``--resume``).
    """

    exit_code = 75

    def __init__(self, message: str, *, time: float, partial=None, checkpoint=None):
        super().__init__(message)
        self.time = time
        self.partial = partial
        self.checkpoint = checkpoint


class OutputError(SdsmError):
    """The result could not be written (unwritable directory, disk full)."""

    exit_code = 4


class EngineeringFailure(SdsmError):
    """``sdsm run --strict``: the run completed and its result is written, but an engineering
    check of the run summary failed (:mod:`sdsm.post.summary`: traction lost, a rope safety
    factor below the required one, compression in a rope). Without ``--strict`` such a run
    exits 0 and its summary line says ``FAIL``. Exit code 6."""

    exit_code = 6


class ChannelError(KeyError):
    """A named channel (of a result file or a running :class:`sdsm.Simulation`) that does not
    exist; the message lists the valid ones. A ``KeyError``: a lookup by name that failed."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""

