"""Stop requests: ``SIGTERM`` (what SLURM, PBS and most schedulers send at a time limit or on
preemption) asks a running integration to stop cleanly between two steps.

While a run is *armed* (inside :func:`armed`, which :func:`sdsm.runcase.run_case` enters), the
handler only sets a flag; the integration loops of :mod:`sdsm.solve.integrate` look at it
between steps and stop with :class:`sdsm.errors.Interrupted` carrying a checkpoint. Outside an
armed run (start-up, validation, writing) the handler raises :class:`Terminated`, which the CLI
turns into exit code 143 after the writers have removed their temporary files.

While files are written (inside :func:`deferred`) ``SIGTERM`` and ``SIGINT`` are only noted:
an exception raised at an arbitrary point inside h5py could leave the HDF5 library with
half-made objects. The writers call :func:`poll` between blocks and datasets, which raises the
noted signal there (:class:`Terminated` or :class:`KeyboardInterrupt`), and the end of the
block raises it at the latest; the write then removes its temporary. So a signal is honoured
within one block of output, however long the whole write takes.

A step that does not return (an integrator stuck inside one step, where the flag is never
looked at) must not keep a stop request waiting: when the integration has not taken up a
request within :data:`GRACE` seconds, or on a second ``SIGTERM``, :class:`Terminated` is
raised where the step is (exit 143, no checkpoint: the state inside the step is not one to
continue from). Outside a written file only; inside :func:`deferred` the writers' polls
answer.
"""
from __future__ import annotations

import contextlib
import signal
import threading

SIGNALS = (signal.SIGTERM,)
DEFERRED = (signal.SIGTERM, signal.SIGINT)

_state = {"requested": 0, "armed": 0, "received": 0, "deferred": 0, "pending": 0,
          "taken": False}
GRACE = 5.0
"""[s] after a stop request, how long an integration may take to see it before it is ended
where it is (well inside the 30 s a scheduler such as SLURM leaves before SIGKILL)."""


class Terminated(BaseException):
    """``SIGTERM`` outside an integration: stop now (like ``KeyboardInterrupt`` for ``SIGINT``)."""

    def __init__(self, signum: int = signal.SIGTERM):
        super().__init__(f"terminated by signal {signal.Signals(signum).name}")
        self.signum = signum


def _handler(signum, frame) -> None:
    if signum == signal.SIGINT:
        if _state["deferred"]:
            _state["pending"] = _state["pending"] or signum
            return
        raise KeyboardInterrupt
    _state["received"] = signum
    if _state["deferred"]:
        _state["pending"] = _state["pending"] or signum
    if _state["armed"]:
        again = bool(_state["requested"]) and not _state["taken"]
        _state["requested"] = signum
        if not _state["deferred"]:
            if again:  # a second SIGTERM: the first was not taken up
                raise Terminated(signum)
            _watch()
        return
    if not _state["deferred"]:
        raise Terminated(signum)


def _watch() -> None:
    """End the integration where it is (:class:`Terminated`) when it has not taken up the
    stop request within :data:`GRACE` seconds (``SIGALRM``; main thread only)."""
    if not hasattr(signal, "setitimer") or threading.current_thread() is not \
            threading.main_thread():
        return
    _state["taken"] = False
    if "alarm" not in _state:
        _state["alarm"] = signal.signal(signal.SIGALRM, _overdue)
    signal.setitimer(signal.ITIMER_REAL, GRACE)


def _overdue(signum, frame) -> None:
    if _state["armed"] and _state["requested"] and not _state["taken"] \
            and not _state["deferred"]:
        raise Terminated(_state["requested"] if _state["requested"] > 0 else signal.SIGTERM)


def _unwatch() -> None:
    if "alarm" in _state and threading.current_thread() is threading.main_thread():
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        previous = _state.pop("alarm")
        signal.signal(signal.SIGALRM, previous if previous is not None else signal.SIG_DFL)


def poll() -> None:
    """Raise the signal noted inside :func:`deferred` (:class:`Terminated` for ``SIGTERM``,
    :class:`KeyboardInterrupt` for ``SIGINT``); nothing when none came. Writers call it
    between blocks."""
    signum = _state["pending"]
    if signum and _state["deferred"]:
        _state["pending"] = 0
        if signum == signal.SIGINT:
            raise KeyboardInterrupt
        raise Terminated(signum)


def _install(signums) -> dict:
    """Put :func:`_handler` on ``signums`` (from the main thread only: elsewhere Python cannot
    set handlers) and return the handlers it replaced, for :func:`_restore`."""
    previous = {}
    if threading.current_thread() is threading.main_thread():
        previous = {s: signal.getsignal(s) for s in signums}
        for signum in signums:
            signal.signal(signum, _handler)
    return previous


def _restore(previous: dict) -> None:
    for signum, handler in previous.items():
        signal.signal(signum, handler if handler is not None else signal.SIG_DFL)


@contextlib.contextmanager
def deferred():
    """Within the block ``SIGTERM`` and ``SIGINT`` are noted, and raised by :func:`poll` (or
    at the end of the block, when no poll came after them). Inside :func:`armed`, ``SIGTERM``
    also requests the stop as there."""
    previous = _install(DEFERRED)
    if not _state["deferred"]:
        _state["pending"] = 0
    if _state["armed"] and _state["requested"] and not _state["taken"]:
        # a request that came after the integration's last look: this block answers it
        _state["pending"] = signal.SIGTERM if _state["requested"] < 0 else _state["requested"]
        _state["taken"] = True
        _unwatch()
    _state["deferred"] += 1
    try:
        yield
    finally:
        _state["deferred"] -= 1
        _restore(previous)
    if not _state["deferred"] and _state["pending"]:
        signum, _state["pending"] = _state["pending"], 0
        if signum == signal.SIGINT:
            raise KeyboardInterrupt
        raise Terminated(signum)


def requested() -> bool:
    """Whether a stop was requested since the current armed run began (always False outside
    an armed run). True means the caller takes the request up (it stops now)."""
    if bool(_state["requested"]) and _state["armed"] > 0:
        if not _state["taken"]:
            _state["taken"] = True
            _unwatch()
        return True
    return False


def received() -> bool:
    """Whether this process has received ``SIGTERM`` at all (loops over several cases stop
    starting new ones)."""
    return bool(_state["received"])


def signal_name() -> str:
    """The name of the signal that asked to stop (``SIGTERM``), or ``request``."""
    signum = _state["requested"]
    return signal.Signals(signum).name if signum > 0 else "request"


def request() -> None:
    """Ask the armed run to stop at the next step (what the signal handler does; for tests and
    for programs that stop a run from another thread)."""
    _state["requested"] = -1


def install() -> bool:
    """Install the handler for :data:`SIGNALS` (main thread only); returns whether it did."""
    if threading.current_thread() is not threading.main_thread():
        return False
    for signum in SIGNALS:
        signal.signal(signum, _handler)
    return True


@contextlib.contextmanager
def armed():
    """Within the block, ``SIGTERM`` requests a clean stop instead of terminating.

    Installs the handler when called from the main thread (restoring the previous handlers
    afterwards) and clears any earlier request on entry of the outermost block.
    """
    previous = _install(SIGNALS)
    if not _state["armed"]:
        _state["requested"] = 0
        _state["taken"] = False
    _state["armed"] += 1
    try:
        yield
    finally:
        _state["armed"] -= 1
        if not _state["armed"]:
            _unwatch()
        _restore(previous)


__all__ = ["DEFERRED", "GRACE", "SIGNALS", "Terminated", "armed", "deferred", "install", "poll",
           "received", "request", "requested", "signal_name"]
