"""How the ``sdsm`` process starts and ends, for short commands (start-up, issue 5).

**Start.** :func:`sdsm.cli.app.main` calls :func:`start` first: no cyclic garbage collection
while the command starts. The imports (typer, numpy, pydantic, the case models) and the case
schema allocate about 10^5 objects that live as long as the process and almost no garbage
cycles, and the young-generation collections that scan them took about a tenth of
``sdsm validate``. :func:`started` ends that: what is alive then is frozen (:func:`gc.freeze`:
later collections skip it) and collection resumes. The CLI calls it before any command other
than ``validate``, and ``validate`` after its first case.

**End.** At exit CPython frees every module and object it loaded; after ``sdsm validate``
(numpy, pydantic-core, the case models) that took about a quarter of the command's wall time,
for nothing: the process is ending. :func:`exit_now` runs the ``atexit`` handlers, flushes
stdout and stderr and leaves with :func:`os._exit`, which skips only that teardown. It is
allowed after ``--help``, ``--version``, command-line usage errors and ``validate``; the CLI
calls :func:`forbid_quick_exit` before any other command, so commands that write files end the
normal way, and so does a process with another thread alive or a failed flush.

**No pydantic plugins.** :func:`no_pydantic_plugins` sets ``PYDANTIC_DISABLE_PLUGINS`` (unless
the user has set it) before anything builds a pydantic schema. Otherwise pydantic's first
schema reads the entry points of every installed distribution to look for plugins
(``importlib.metadata``), a cost that grows with the environment, not with the case. The case
models and typer's option adapters use no plugin, and a plugin (an observability hook, say)
must not change what a case file means. It is set only in the ``sdsm`` process (the console
entry point, :func:`sdsm.cli.app.main`), never by ``import sdsm``: a program using the API keeps
its plugins; processes the command starts (a study's workers) inherit the setting.

**A closed pipe** (``sdsm ... | head -1``): the reader has what it wanted, so the command stops
quietly with exit status 141 (128 + SIGPIPE, what the shell reports for other tools stopped
by a closed pipe, so ``set -o pipefail`` sees the same as for them): :func:`pipe_closed`
points stdout at ``/dev/null`` so that the interpreter's last flush has nowhere to fail.
"""
from __future__ import annotations

import atexit
import contextlib
import gc
import os
import signal
import sys
import threading

_state = {"quick_exit": True}
EXIT_PIPE = 141


def no_pydantic_plugins() -> None:
    """No pydantic plugin discovery in this process (see the module docstring); a value the
    user has set is kept."""
    os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")


def early_signals() -> None:
    """While the command line is imported (before :func:`sdsm.solve.stop.install`), end at
    once on ``SIGINT`` (130) or ``SIGTERM`` (143), with one line and no traceback: nothing
    has been written yet. :func:`main_signals` ends this."""
    def end(signum, frame):
        code = 130 if signum == signal.SIGINT else 143
        os.write(2, b"interrupted\n" if code == 130 else b"terminated (SIGTERM)\n")
        os._exit(code)

    signal.signal(signal.SIGINT, end)
    signal.signal(signal.SIGTERM, end)


def main_signals() -> None:
    """``SIGINT`` raises :class:`KeyboardInterrupt` again (the commands' handling)."""
    signal.signal(signal.SIGINT, signal.default_int_handler)


def pipe_closed() -> int:
    """After a :class:`BrokenPipeError` on stdout: stdout becomes ``/dev/null`` (nothing more
    is written, the final flush cannot fail); returns the exit status, 141."""
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    return EXIT_PIPE


def flush_or_pipe_closed(code):
    """``code``, or 141 when flushing stdout finds the pipe closed (:func:`pipe_closed`)."""
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        return pipe_closed()
    except (OSError, ValueError):
        pass
    return code


def start() -> None:
    """No cyclic garbage collection until :func:`started`."""
    gc.disable()


def started() -> None:
    """Start-up is over: freeze what is alive and collect garbage cycles again (no-op when
    collection is on, as in a program that imports :mod:`sdsm`)."""
    if not gc.isenabled():
        gc.freeze()
        gc.enable()


def forbid_quick_exit() -> None:
    """End this process the normal way (for commands that write files or start threads)."""
    _state["quick_exit"] = False


def quick_exit_allowed() -> bool:
    return _state["quick_exit"]


def _status(code) -> int:
    """The exit status ``sys.exit(code)`` gives (printing a non-integer code as it does)."""
    if code is None:
        return 0
    if isinstance(code, int):
        return code
    print(code, file=sys.stderr)
    return 1


def exit_now(code) -> None:
    """``sys.exit(code)``, without the interpreter's teardown when that is allowed."""
    code = flush_or_pipe_closed(code)
    if not _state["quick_exit"] or threading.active_count() > 1:
        sys.exit(code)
    status = _status(code)
    atexit._run_exitfuncs()  # what the interpreter runs at exit (it clears them)
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (OSError, ValueError):
        sys.exit(status)
    os._exit(status & 0xFF)
