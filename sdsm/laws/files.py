"""Reading the files a case names (the case itself, law and rail tables): regular files of
bounded size only.

A path may name a device (``/dev/zero`` reads forever), a FIFO (opening it blocks until a
writer comes), a directory or a file of gigabytes. :func:`read_regular` opens the path without
blocking (``O_NONBLOCK``), checks what was opened (``fstat`` of the open descriptor, so the file
checked is the file read, symlinks followed to what they name) and reads at most ``limit``
bytes; anything else is a one-line :class:`~sdsm.errors.CaseError` naming the file.
"""
from __future__ import annotations

import os
import stat
from pathlib import Path

from sdsm.errors import CaseError

MAX_TABLE_BYTES = 64 * 2**20
"""Largest table file (tabulated law, rail profile) [bytes]: about two million rows."""


def read_regular(path: str | os.PathLike, limit: int, what: str, noun: str = "file") -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them.

    Parameters
    ----------
    path : path
        The file.
    limit : int
        Largest size accepted [bytes].
    what : str
        How messages name the file (its path, ``"tabulated law file 'x.csv'"``).
    noun : str
        What the file is, in messages (``"no such case file"``).

    Raises
    ------
    CaseError
        ``<what>: <reason>`` when the path does not exist, cannot be opened, is not a regular
        file (a directory, a device, a FIFO, a socket) or is larger than ``limit``; the
        exception's ``reason`` is the part after ``what``.
    """
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(Path(path), flags)
    except FileNotFoundError:
        raise _error(what, f"no such {noun}") from None
    except IsADirectoryError:
        raise _error(what, f"is a directory, not a {noun}") from None
    except PermissionError:
        raise _error(what, "permission denied") from None
    except OSError as exc:
        raise _error(what, f"cannot be opened ({exc.strerror or exc})") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise _error(what, f"is a directory, not a {noun}")
        if not stat.S_ISREG(info.st_mode):
            raise _error(what, f"is {_kind(info.st_mode)}, not a regular file")
        if info.st_size > limit:
            raise _error(what, f"{noun} is {_mb(info.st_size)}, more than {_mb(limit)}")
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=True) as f:
            fd = -1
            data = f.read(limit + 1)
    except OSError as exc:
        raise _error(what, f"cannot be read ({exc.strerror or exc})") from None
    finally:
        if fd >= 0:
            os.close(fd)
    if len(data) > limit:  # grew while being read
        raise _error(what, f"{noun} is larger than {_mb(limit)}")
    return data


def _error(what: str, reason: str) -> CaseError:
    error = CaseError(f"{what}: {reason}")
    error.reason = reason
    return error


def _kind(mode: int) -> str:
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "a special file"


def _mb(n: int) -> str:
    """``5 MB``, ``5.1 MB`` (MB = 2^20 bytes, as the case-file limit has always read)."""
    return f"{n / 2**20:.1f} MB" if n % 2**20 else f"{n // 2**20} MB"
