"""What every command of the ``sdsm`` command line shares: the one-line error convention, the
exit codes of errors outside the pipeline, and the options several commands take.

A command body runs inside :func:`guard`: an :class:`sdsm.errors.SdsmError` prints ``error:
<message>`` on stderr (one line; every message of an error that carries several, with
``every``) and exits with the error's ``exit_code``; Ctrl-C exits 130, a SIGTERM outside an
integration 143, a closed stdout 141 (:func:`sdsm.cli.process.pipe_closed`), anything else 70
with ``internal error: ...``. ``--debug`` adds the traceback.
"""
from __future__ import annotations

import contextlib
import traceback
from pathlib import Path

import typer

from sdsm.cli.quick import (  # noqa: F401 - one_line and the codes for the commands
    EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_TERMINATED, failure_code, one_line,
)
from sdsm.solve.stop import Terminated


SetOpt = typer.Option(
    None, "--set", metavar="KEY.PATH=VALUE",
    help="Override a case value before validation (repeatable), e.g. --set solver.end_time=5 "
    "or --set components.hoist.linear_density=1.3.",
)
DebugOpt = typer.Option(False, "--debug", help="Show the traceback of errors.")
StrictOpt = typer.Option(
    False, "--strict",
    help="Treat plausibility warnings (values far outside typical elevator ranges, a stiff "
    "model under an explicit method) as errors: exit 2.",
)
RunStrictOpt = typer.Option(
    False, "--strict",
    help="Treat plausibility warnings (values far outside typical elevator ranges, a stiff "
    "model under an explicit method) as errors: exit 2, nothing run. And exit 6 when an "
    "engineering check of the summary fails (traction lost, a rope safety factor below the "
    "required one, compression in a rope); the result is written all the same.",
)
ForceOpt = typer.Option(
    False, "--force",
    help="Replace an existing regular file at the output path that sdsm did not write (a "
    "symlink, directory or device is refused even so).")


def debug_flag(ctx: typer.Context, debug: bool) -> bool:
    """``--debug`` given after the command name, or before it (the main callback's)."""
    return bool(debug or (ctx.obj or {}).get("debug"))


def err(message: str) -> None:
    """A line on stderr."""
    typer.echo(message, err=True)


@contextlib.contextmanager
def guard(debug: bool, every: bool = False):
    """Turn errors into one line on stderr and the right exit code (``every``: one line for
    each message of an error that carries several, as an invalid study does)."""
    from sdsm.errors import SdsmError

    try:
        yield
    except typer.Exit:
        raise
    except SdsmError as exc:
        if debug:
            traceback.print_exc()
        messages = list(getattr(exc, "errors", None) or []) if every else []
        for message in messages if len(messages) > 1 else [str(exc)]:
            err(f"error: {one_line(message)}")
        raise typer.Exit(exc.exit_code) from None
    except (KeyboardInterrupt, Terminated, Exception) as exc:  # noqa: BLE001 - the last line
        raise typer.Exit(failure_code(exc, debug)) from None


def summary_text(line) -> str:
    """A line of the run summary (:class:`sdsm.post.summary.SummaryLine`) as ``sdsm run``
    prints it: ``<quantity>: <value> [<units>] at t = <time> s, <component>[ <where>]``, and
    with a limit ``: >= <limit> ok`` or ``: >= <limit> FAIL`` (units ``1`` are not printed;
    values to 6 significant digits)."""
    units = "" if line.units == "1" else f" {line.units}"
    where = f" {line.where}" if line.where else ""
    text = (f"{line.quantity}: {line.value:.6g}{units} at t = {line.time:.6g} s, "
            f"{line.component}{where}")
    if line.limit is not None:
        text += f": {line.bound} {line.limit:g} {'ok' if line.ok else 'FAIL'}"
    return text


def strict_failure(summary):
    """The :class:`sdsm.errors.EngineeringFailure` of ``sdsm run --strict`` for the failed
    checks of ``summary`` (:class:`sdsm.post.summary.RunSummary`), one clause each."""
    from sdsm.errors import EngineeringFailure

    failed = summary.failures
    checks = "; ".join(f"{line.check}: {summary_text(line)}" for line in failed)
    noun = "check" if len(failed) == 1 else "checks"
    return EngineeringFailure(f"--strict: {len(failed)} engineering {noun} failed ({checks}); "
                              "the result is written")


def relative(path: Path) -> str:
    """``path`` relative to the working directory when it is below it."""
    try:
        return str(path.relative_to(Path.cwd()))
    except ValueError:
        return str(path)


__all__ = ["DebugOpt", "EXIT_INTERNAL", "EXIT_INTERRUPTED", "EXIT_TERMINATED", "ForceOpt",
           "RunStrictOpt", "SetOpt", "StrictOpt", "debug_flag", "err", "guard", "one_line",
           "relative", "strict_failure", "summary_text"]
