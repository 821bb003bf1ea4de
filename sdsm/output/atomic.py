"""Files that appear whole or not at all: written to a hidden temporary file beside the target
and renamed onto it only when complete (what every writer of results, checkpoints, summaries,
task records and exports does).

A temporary is named ``.<name>.p<pid>@<host>.<random>.tmp``: the writer's process id and its
host (with the pid namespace, so two containers sharing a host name are told apart). A writer
killed by ``SIGKILL`` leaves its temporary behind; the next writer of the same target, ``sdsm
check`` and ``sdsm batch status`` remove the temporaries whose writer is gone (same host, no
such process, or a zombie). A temporary of a live process or of another host is never removed:
on a shared file system only its own host can tell whether the writer still runs.

**Only our own files are replaced** (:func:`check_target`, which :func:`atomic_path` calls
before it creates the temporary and again, by ``lstat``, right before the rename): a symlink at
the target is refused and never followed (even when it points to a regular file), so is a
device, directory, FIFO or socket; an existing regular file is replaced only when it is an
sdsm artefact of the kind being written (an :class:`Artefact` recognises it: a result or
checkpoint by its root attributes, a text file by the first line or JSON key sdsm writes), or
with ``force``. A target that did not exist is put in place by ``link`` (which fails instead of
replacing a file that appeared meanwhile), an existing one by ``rename``; what remains is the
moment between the last ``lstat`` and the rename, which POSIX offers no way to close. The
temporary is created by :func:`tempfile.mkstemp` (``O_EXCL``, never through a symlink) and
reopened with ``O_NOFOLLOW``; it must still be the same inode when it is renamed.

**HDF5 files are written through** :func:`hdf5_file`: HDF5 through a Python file object whose
failed writes (disk full, ``ulimit -f``) are recorded instead of reaching the library. When a
write failed inside HDF5 itself (a chunk flushed as a dataset is closed, where h5py can only
print the error), the library was left with half-closed objects and the interpreter crashed
at exit (SIGSEGV after "Can't decrement id ref count"); with the failure kept outside the
library the file closes cleanly and the write ends in one :class:`OSError`.
"""
from __future__ import annotations

import contextlib
import functools
import io
import os
import re
import socket
import stat
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

from sdsm.errors import OutputError

SUFFIXES = (".tmp", ".probe")
_TEMPORARY = re.compile(r"^\.(?P<name>.+)\.p(?P<pid>[0-9]+)@(?P<host>[A-Za-z0-9-]+)"
                        r"\.[A-Za-z0-9_]+(?P<suffix>\.tmp|\.probe)$")


@functools.lru_cache(maxsize=1)
def host_tag() -> str:
    """This host in a temporary's name: the host name (letters, digits and ``-``, at most 32)
    and the inode of the pid namespace."""
    host = re.sub(r"[^A-Za-z0-9-]", "-", socket.gethostname())[:32] or "host"
    try:
        namespace = re.sub(r"[^0-9]", "", os.readlink("/proc/self/ns/pid"))
    except OSError:
        namespace = ""
    return f"{host}-{namespace}" if namespace else host


def temporary(path: str | os.PathLike, suffix: str = ".tmp") -> Path:
    """Create an empty temporary ``.<name>.p<pid>@<host>.<random><suffix>`` beside ``path``
    (mode 0600, by :func:`tempfile.mkstemp`), first removing the stale temporaries of the same
    target (:func:`remove_stale`)."""
    path = Path(path)
    with contextlib.suppress(OSError):  # cleaning up never stops a write
        remove_stale(path.parent, path.name)
    fd, name = tempfile.mkstemp(dir=path.parent, suffix=suffix,
                                prefix=f".{path.name}.p{os.getpid()}@{host_tag()}.")
    os.close(fd)
    return Path(name)


# --------------------------------------------------------------------------- what is ours
@dataclass(frozen=True)
class Artefact:
    """A kind of file sdsm writes, and how an existing file is recognised as one.

    ``name`` is said in messages (``result``, ``checkpoint``, ``CSV export``...); ``recognise``
    gets the path of an existing regular file and tells whether it is one (it must not raise).
    """

    name: str
    recognise: Callable[[Path], bool]


HEAD_BYTES = 4096
"""How much of an existing text file is read to recognise it."""
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def head(path: str | os.PathLike, size: int = HEAD_BYTES) -> bytes:
    """The first ``size`` bytes of the regular file ``path`` (b"" when it cannot be read or is
    not a regular file; opened without following a symlink and without blocking)."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError:
        return b""
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return b""
        return os.read(fd, size)
    except OSError:
        return b""
    finally:
        os.close(fd)


def text_starting(*patterns: str) -> Callable[[Path], bool]:
    """A recogniser of text files whose beginning matches one of the regular expressions."""
    compiled = [re.compile(p.encode()) for p in patterns]

    def recognise(path: Path) -> bool:
        start = head(path)
        return any(c.match(start) for c in compiled)

    return recognise


def hdf5_with(test: Callable[[dict], bool]) -> Callable[[Path], bool]:
    """A recogniser of HDF5 files whose root attributes (a dict of names to values, strings
    decoded) satisfy ``test``."""

    def recognise(path: Path) -> bool:
        try:  # read through the descriptor checked to be a regular file, never by name again
            fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC)
        except OSError:
            return False
        try:
            with io.FileIO(fd, "rb", closefd=False) as raw:
                if not stat.S_ISREG(os.fstat(fd).st_mode) or \
                        raw.read(len(HDF5_SIGNATURE)) != HDF5_SIGNATURE:
                    return False
                raw.seek(0)
                import h5py

                with h5py.File(raw, "r") as f:
                    attrs = {k: v.decode("utf-8", "replace") if isinstance(v, bytes) else v
                             for k, v in f.attrs.items()}
            return bool(test(attrs))
        except Exception:  # noqa: BLE001 - unreadable: not recognised
            return False
        finally:
            os.close(fd)

    return recognise


ANY = Artefact("file", lambda path: False)
"""An artefact no existing file is recognised as (only new files, or ``force``)."""

SCHEMA = Artefact("JSON Schema", text_starting(r'\{\s*"\$schema": "[^"]*",\s*"\$id": "urn:sdsm:'))
"""A JSON Schema sdsm wrote (its ``$id`` is ``urn:sdsm:...``)."""

_KINDS = ((stat.S_ISLNK, "symlink"), (stat.S_ISDIR, "directory"),
          (stat.S_ISCHR, "character device"), (stat.S_ISBLK, "block device"),
          (stat.S_ISFIFO, "FIFO"), (stat.S_ISSOCK, "socket"))


def _identity(st: os.stat_result) -> tuple:
    return (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns)


def check_target(path: str | os.PathLike, artefact: Artefact = ANY, *, force: bool = False,
                 shown: Optional[str] = None) -> Optional[os.stat_result]:
    """Whether ``path`` may be replaced by a new ``artefact``: returns the ``lstat`` of the
    existing regular file (None: nothing there) or raises.

    Raises
    ------
    OutputError
        A symlink (never followed, ``force`` or not), a directory, device, FIFO or socket at
        ``path``; or a regular file that is not an sdsm ``artefact`` (unless ``force``). The
        one-line message names the path (``shown``, default ``path``) and what is there.
    """
    shown = os.fspath(path) if shown is None else shown
    try:
        st = os.lstat(path)
    except (FileNotFoundError, NotADirectoryError):  # the caller words a missing directory
        return None
    except OSError as exc:
        raise OutputError(f"{shown}: cannot be written ({exc.strerror or exc})") from None
    for test, what in _KINDS:
        if test(st.st_mode):
            if what == "symlink":
                raise OutputError(f"{shown}: refusing to replace a symlink (give a regular file "
                                  "path)")
            raise OutputError(f"{shown}: refusing to write to a {what} (give a regular file "
                              "path)")
    if not stat.S_ISREG(st.st_mode):
        raise OutputError(f"{shown}: refusing to write to a special file (give a regular file "
                          "path)")
    if not force and not artefact.recognise(Path(path)):
        raise OutputError(f"{shown}: refusing to replace a file that is not an sdsm "
                          f"{artefact.name} (remove it, choose another path, or give --force)")
    return st


def file_mode(executable: bool = False) -> int:
    """The mode new files get: ``0666 & ~umask`` (``0777`` for scripts), as ``open`` gives."""
    return (0o777 if executable else 0o666) & ~umask()


def umask() -> int:
    """The process umask, read from ``/proc`` where possible (``os.umask`` can only be read by
    setting it, which races with other threads creating files)."""
    with contextlib.suppress(OSError, ValueError):
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, mode: int | None = None, *,
                artefact: Artefact = ANY, force: bool = False, shown: Optional[str] = None):
    """Yield a new :func:`temporary` beside ``path``; when the block ends normally it gets
    ``mode`` (None: :func:`file_mode`) and is put in place of ``path``; when the block raises
    it is removed.

    ``path`` is checked by :func:`check_target` (``artefact``, ``force``) before the temporary
    is created and again right before it is put in place. An :class:`OutputError` tells what
    is refused; an :class:`OSError` (creating, writing or renaming) propagates for the caller
    to word.
    """
    from sdsm.solve import stop

    path = Path(path)
    before = check_target(path, artefact, force=force, shown=shown)
    tmp = None
    try:
        with stop.deferred():  # a signal waits until the temporary is known, to be removed
            tmp = temporary(path)
            created = os.lstat(tmp)
        yield tmp
        now = os.lstat(tmp)
        if not stat.S_ISREG(now.st_mode) or (now.st_dev, now.st_ino) != (created.st_dev,
                                                                         created.st_ino):
            raise OutputError(f"{shown or path}: the temporary {tmp.name} was replaced while "
                              "it was written; nothing written")
        fd = os.open(tmp, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
        try:
            os.fchmod(fd, file_mode() if mode is None else mode)
        finally:
            os.close(fd)
        _put_in_place(tmp, path, before, artefact, force, shown)
    except BaseException:
        if tmp is not None:
            with contextlib.suppress(OSError):
                tmp.unlink()
        raise


def _put_in_place(tmp: Path, path: Path, before, artefact, force, shown) -> None:
    """Rename ``tmp`` onto ``path`` after a last :func:`check_target` (skipping the content
    test when the same file is still there); a new target by ``link``, so a file that
    appeared since is never replaced unchecked."""
    for _ in range(3):
        try:
            st = os.lstat(path)
        except FileNotFoundError:
            st = None
        if st is not None and not (before is not None and stat.S_ISREG(st.st_mode)
                                   and _identity(st) == _identity(before)):
            before = check_target(path, artefact, force=force, shown=shown)
            st = before
        if st is None:
            try:
                os.link(tmp, path)
            except FileExistsError:
                before = None
                continue  # something appeared meanwhile: check it
            except OSError:  # no hard links on this file system
                os.replace(tmp, path)
                return
            os.unlink(tmp)
            return
        os.replace(tmp, path)
        return
    raise OutputError(f"{shown or path}: keeps changing while it is written; nothing written")


def write_text(path: str | os.PathLike, text: str, artefact: Artefact = ANY, *,
               force: bool = False, executable: bool = False, shown: Optional[str] = None
               ) -> Path:
    """Write ``text`` (UTF-8) to ``path`` through :func:`atomic_path` (mode
    :func:`file_mode`); every text file sdsm writes goes through here."""
    data = text.encode("utf-8")
    with atomic_path(path, file_mode(executable), artefact=artefact, force=force,
                     shown=shown) as tmp:
        fd = os.open(tmp, os.O_WRONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view):]
            os.fsync(fd)
        finally:
            os.close(fd)
    return Path(path)


# --------------------------------------------------------------------------- HDF5
class _Guarded(io.FileIO):
    """The temporary as HDF5 sees it: the first failed write or truncate is recorded and the
    later ones are dropped, so the library never meets an I/O error (see the module doc)."""

    error: Optional[OSError] = None

    def write(self, data) -> int:
        if self.error is None:
            try:
                return super().write(data)
            except OSError as exc:
                self.error = exc
        return len(memoryview(data))

    def truncate(self, size=None):
        if self.error is None:
            try:
                return super().truncate(size)
            except OSError as exc:
                self.error = exc
        return size

    def flush(self) -> None:
        if self.error is None:
            super().flush()


@contextlib.contextmanager
def hdf5_file(tmp: str | os.PathLike, **options):
    """``h5py.File`` writing the temporary ``tmp`` (see :func:`atomic_path`) through a file
    object that keeps I/O failures away from HDF5; a failure raises :class:`OSError` after
    the file was closed (also when only a dataset's close hit it).

    While the file is open, ``SIGTERM`` and ``SIGINT`` are deferred
    (:func:`sdsm.solve.stop.deferred`): the writer's :func:`sdsm.solve.stop.poll` between
    blocks raises them, or the end of the block does, after the file was closed.
    """
    from sdsm.solve import stop

    with stop.deferred():
        with _hdf5_file(tmp, **options) as f:
            yield f


@contextlib.contextmanager
def _hdf5_file(tmp, **options):
    import h5py

    fd = os.open(tmp, os.O_RDWR | os.O_NOFOLLOW | os.O_CLOEXEC)
    raw = _Guarded(fd, "r+b", closefd=True)
    key = None
    try:
        with h5py.File(raw, "w", **options) as f:
            key = f.id.id
            _GUARDS[key] = raw
            yield f
            if raw.error is None:
                f.flush()
        if raw.error is None:
            os.fsync(raw.fileno())
    finally:
        _GUARDS.pop(key, None)
        error = raw.error
        raw.close()
    if error is not None:
        raise error


_GUARDS: dict = {}


def raise_write_error(f) -> None:
    """Raise the :class:`OSError` a write into the open :func:`hdf5_file` ``f`` met, if any
    (writers call it between blocks, so a full disk stops the write early)."""
    raw = _GUARDS.get(f.id.id)
    if raw is not None and raw.error is not None:
        raise raw.error


def writer(name: str) -> tuple[str, int, str] | None:
    """``(target name, pid, host tag)`` of a temporary's file name, None when ``name`` is not
    one of ours."""
    m = _TEMPORARY.match(name)
    return (m["name"], int(m["pid"]), m["host"]) if m else None


def alive(pid: int) -> bool:
    """Whether process ``pid`` of this host may still write (a zombie cannot); unknown: True."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process, or cannot tell
        return True
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return True
    return stat.rpartition(")")[2].split()[:1] not in (["Z"], ["X"])


def remove_stale(directory: str | os.PathLike, name: str | None = None) -> list[Path]:
    """Remove the temporaries in ``directory`` (of the target ``name``, or of any target) whose
    writer is gone: written on this host by a process that no longer runs. Returns the paths
    removed; a temporary of a live process or another host is kept."""
    removed = []
    ours = host_tag()
    with os.scandir(directory) as entries:
        for entry in entries:
            if not entry.name.endswith(SUFFIXES):
                continue
            found = writer(entry.name)
            if found is None or (name is not None and found[0] != name):
                continue
            if found[2] != ours or found[1] == os.getpid() or alive(found[1]):
                continue
            with contextlib.suppress(OSError):  # gone meanwhile, or not ours to remove
                os.unlink(entry.path)
                removed.append(Path(entry.path))
    return removed


__all__ = ["ANY", "Artefact", "SCHEMA", "alive", "atomic_path", "check_target", "file_mode",
           "hdf5_file", "hdf5_with", "head", "host_tag", "raise_write_error", "remove_stale",
           "temporary", "text_starting", "umask", "write_text", "writer"]
