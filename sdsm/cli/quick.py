"""``sdsm validate FILE...`` without the command-line framework.

``sdsm validate`` is the command run most often from editors, hooks and scripts, and most of
its start-up went into importing typer and building every command of the command line
(pydantic adapters for each option) before the first case file was read. Its plain form, the
command name followed by file names only, is recognised here (:func:`plain_validate`) and run
directly (:func:`main`); any option (``--set``, ``--strict``, ``--debug``, ``--help``, ``--``,
``-``) or anything else goes to :mod:`sdsm.cli.app`, which runs the same
:func:`validate_files`, so the messages and exit codes are the same either way.

Lines are written as typer writes them (:func:`echo`: ANSI codes stripped when the stream is
not a terminal, flushed after each line).
"""
from __future__ import annotations

import re
import sys
import traceback

from sdsm.cli import process
from sdsm.solve.stop import Terminated

EXIT_INTERNAL = 70
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143
_ANSI = re.compile(r"\033\[[;?0-9]*[a-zA-Z]")  # what click strips off a stream not a terminal


class Exit(Exception):
    """End the command with ``code``."""

    def __init__(self, code: int) -> None:
        super().__init__(code)
        self.code = code


def echo(message: str, err: bool = False) -> None:
    """``message`` and a newline on stdout (``err``: stderr), as :func:`typer.echo` writes it."""
    stream = sys.stderr if err else sys.stdout
    if stream is None:
        return
    text = f"{message}\n"
    isatty = getattr(stream, "isatty", None)
    if not (isatty is not None and isatty()):
        text = _ANSI.sub("", text)
    stream.write(text)
    stream.flush()


def one_line(text: str) -> str:
    """``text`` with every run of white space (newlines too) one space."""
    return " ".join(str(text).split())


def failure_code(exc: BaseException, debug: bool) -> int:
    """The line on stderr and exit code of an exception that is not an
    :class:`sdsm.errors.SdsmError`: Ctrl-C 130, SIGTERM 143, a closed stdout 141, anything
    else 70 (``internal error: ...``); ``debug`` adds the traceback."""
    if isinstance(exc, KeyboardInterrupt):
        if debug:
            traceback.print_exc()
        echo("interrupted", err=True)
        return EXIT_INTERRUPTED
    if isinstance(exc, Terminated):
        echo("terminated (SIGTERM)", err=True)
        return EXIT_TERMINATED
    if isinstance(exc, BrokenPipeError):  # `sdsm ... | head`: the reader stopped reading
        return process.pipe_closed()
    if debug:
        traceback.print_exc()
        echo(f"internal error: {type(exc).__name__}: {one_line(exc)}", err=True)
    else:
        echo(f"internal error: {type(exc).__name__}: {one_line(exc)} "
             "(rerun with --debug for a traceback)", err=True)
    return EXIT_INTERNAL


def plain_validate(argv: list[str]) -> list[str] | None:
    """The files of ``validate FILE...`` (``argv`` without the program name) when that is all
    it holds, else ``None`` (the full command line decides)."""
    if len(argv) < 2 or argv[0] != "validate":
        return None
    files = argv[1:]
    if any(not a or a.startswith("-") or "\x1b" in a for a in files):
        return None
    return files


def validate_files(cases, overrides: tuple[str, ...] = (), strict: bool = False,
                   debug: bool = False) -> int:
    """``sdsm validate``: ``ok  <file>`` for each good case file (``ok  <study> case I (...)``
    for each good case of a study file), every error of the others on stderr; returns the exit
    code of the first failure (0: all good). Raises :class:`Exit` when stdout is closed."""
    from pathlib import Path

    from sdsm.batch import is_study_file

    code = 0
    for path in map(Path, cases):
        if is_study_file(path):
            code = code or validate_study(path, tuple(overrides), debug)
            continue
        try:
            try:
                failed = _validate_case(path, tuple(overrides), strict, debug)
            except (Exception, KeyboardInterrupt, Terminated) as exc:  # noqa: BLE001 - reported
                failed = failure_code(exc, debug)
        finally:
            process.started()  # the rest of the cases with garbage collection
        if failed:
            code = code or failed
            continue
        _ok(f"ok  {one_line(path)}")
    return code


def _validate_case(path, overrides: tuple[str, ...], strict: bool, debug: bool) -> int:
    """Check one case file, print its warnings or errors; its exit code (0: good)."""
    from sdsm.case import load_case
    from sdsm.case.plausibility import strict_error
    from sdsm.errors import SdsmError
    from sdsm.validation import validate as validate_case

    try:
        doc = load_case(path, overrides)
        warnings = validate_case(doc)
        if strict and warnings:
            raise strict_error(doc, warnings)
        for warning in warnings:
            echo(f"warning: {one_line(warning.located(doc))}", err=True)
    except SdsmError as exc:
        messages = list(getattr(exc, "errors", None) or [str(exc)])
        if debug:
            traceback.print_exc()
        shown = one_line(path)  # a file name may hold a newline; a line never
        for message in messages:
            message = one_line(message)
            if not message.startswith(shown):
                message = f"{shown}: {message}"
            echo(f"error: {message}", err=True)
        return exc.exit_code
    return 0


def _ok(line: str) -> None:
    try:
        echo(line)
    except BrokenPipeError:  # `| head`: the reader has what it wanted (sdsm.cli.process)
        raise Exit(process.pipe_closed()) from None


def validate_study(path, overrides: tuple[str, ...] = (), debug: bool = False) -> int:
    """``sdsm validate`` of a study file: ``ok  STUDY case I (overrides)`` for each good case,
    every error of the others (and of the study itself) on stderr; returns the exit code of
    the first failure (0: every case is good)."""
    from sdsm.batch.study import load_study, validate_cases
    from sdsm.errors import SdsmError

    try:
        doc = load_study(path)
        code = 0
        for index, shown, error in validate_cases(doc, overrides):
            if error is None:
                _ok(f"ok  {one_line(path)} case {index} ({shown})")
                continue
            code = code or error.exit_code
            for message in getattr(error, "errors", None) or [str(error)]:
                echo(one_line(f"error: {path}: case {index} ({shown}): {message}"), err=True)
        return code
    except SdsmError as exc:
        if debug:
            traceback.print_exc()
        for message in getattr(exc, "errors", None) or [str(exc)]:
            message = one_line(message)
            shown = one_line(path)  # a file name may hold a newline; the line never does
            echo(f"error: {message if message.startswith(shown) else f'{shown}: {message}'}",
                 err=True)
        return exc.exit_code


def main(files: list[str]) -> None:
    """Run ``sdsm validate FILE...`` and end the process (as :func:`sdsm.cli.app.main` does)."""
    process.start()  # no garbage collection during start-up (see sdsm.cli.process)
    process.no_pydantic_plugins()
    from sdsm.solve import stop

    stop.install()
    process.main_signals()
    try:
        code = validate_files(files)
    except Exit as exc:
        code = exc.code
    except KeyboardInterrupt:
        echo("interrupted", err=True)
        code = EXIT_INTERRUPTED
    except Terminated:
        echo("terminated (SIGTERM)", err=True)
        code = EXIT_TERMINATED
    process.exit_now(code)
