"""Nothing that is not ours is ever replaced (issue 11, item 1), a full disk ends in exit 4
(item 6), a closed stdout ends quietly.

Every writer goes through :func:`sdsm.output.atomic.atomic_path`: a symlink at the output path
is refused and never followed, a directory, device, FIFO or socket gets a one-line error
(exit 4), an existing regular file that sdsm did not write is refused unless ``--force``.
Real device files are only ever looked at (``lstat``): the tests that must not damage the
machine check ``/dev/full`` through :func:`check_target` and :func:`check_writable`, which
look before anything is created, and use FIFOs, sockets and symlinks made in ``tmp_path``
for the commands.
"""
from __future__ import annotations

import os
import resource
import shutil
import signal
import socket
import stat
import subprocess
import sys
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

import sdsm
from sdsm.cli.app import app
from sdsm.errors import Interrupted, OutputError
from sdsm.output import atomic
from sdsm.output.atomic import (Artefact, atomic_path, check_target, text_starting,
                                write_text)
from sdsm.output.hdf5 import check_writable
from sdsm.output.integrity import check_file
from sdsm.output import checkpoint

ROOT = Path(__file__).resolve().parents[1]
BASE_CASE = ROOT / "cases" / "hanging_short.yaml"
STUDY = ROOT / "cases" / "studies" / "hanging_sweep.yaml"


def copy_study() -> None:
    """The shipped study as ``study.yaml`` with its base case beside it."""
    Path("study.yaml").write_text(STUDY.read_text().replace(f"../{BASE_CASE.name}",
                                                            BASE_CASE.name))
    shutil.copy(BASE_CASE, BASE_CASE.name)
CLI = [sys.executable, "-m", "sdsm.cli.app"]
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join(
    [str(ROOT)] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else [])))


@pytest.fixture
def case(tmp_path, monkeypatch) -> Path:
    monkeypatch.chdir(tmp_path)
    shutil.copy(BASE_CASE, "case.yaml")
    return Path("case.yaml")


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def hidden(directory: Path = Path(".")) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if p.name.startswith("."))


def fifo(path: Path) -> Path:
    os.mkfifo(path)
    return path


# --------------------------------------------------------------------------- the rules
def test_special_files_are_refused_by_looking_only():
    """``/dev/full`` (a real device: only ``lstat`` reaches it) is refused before anything is
    created, also by the result path check that a run does first."""
    before = os.lstat("/dev/full")
    with pytest.raises(OutputError) as err:
        check_target("/dev/full")
    assert str(err.value) == ("/dev/full: refusing to write to a character device (give a "
                              "regular file path)")
    with pytest.raises(OutputError, match=r"^/dev/full: refusing to write to a character "
                                          r"device \(give a regular file path\)$"):
        check_writable("/dev/full", force=True)  # --force never makes a device replaceable
    after = os.lstat("/dev/full")
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev
    assert not [n for n in os.listdir("/dev") if n.startswith(".full.")]


@pytest.mark.parametrize("what", ["FIFO", "socket", "directory"])
def test_fifo_socket_and_directory_are_refused(tmp_path, what):
    path = tmp_path / "out.h5"
    if what == "FIFO":
        fifo(path)
    elif what == "socket":
        sock = socket.socket(socket.AF_UNIX)
        sock.bind(os.fspath(path))
        sock.close()
    else:
        path.mkdir()
    with pytest.raises(OutputError) as err:
        with atomic_path(path, force=True) as tmp:
            tmp.write_text("x")
    assert str(err.value) == f"{path}: refusing to write to a {what} (give a regular file path)"
    assert hidden(tmp_path) == []


def test_symlinks_are_refused_even_to_a_regular_file_and_with_force(tmp_path):
    target = tmp_path / "notes.txt"
    target.write_text("keep me")
    link = tmp_path / "out.csv"
    link.symlink_to(target)
    dangling = tmp_path / "new.csv"
    dangling.symlink_to(tmp_path / "nowhere.csv")
    for path in (link, dangling):
        with pytest.raises(OutputError) as err:
            write_text(path, "time [s]\n", force=True)
        assert str(err.value) == f"{path}: refusing to replace a symlink (give a regular file path)"
        assert path.is_symlink()
    assert target.read_text() == "keep me" and not (tmp_path / "nowhere.csv").exists()
    assert hidden(tmp_path) == []


def test_a_foreign_file_is_replaced_only_with_force_and_ours_always(tmp_path):
    ours = Artefact("table", text_starting("index,"))
    path = tmp_path / "t.csv"
    path.write_text("my own notes\n")
    with pytest.raises(OutputError) as err:
        write_text(path, "index,a\n", ours)
    assert str(err.value) == (f"{path}: refusing to replace a file that is not an sdsm table "
                              "(remove it, choose another path, or give --force)")
    assert path.read_text() == "my own notes\n"
    write_text(path, "index,a\n", ours, force=True)
    write_text(path, "index,b\n", ours)  # ours: replaced without force
    assert path.read_text() == "index,b\n" and hidden(tmp_path) == []


def test_the_last_look_is_right_before_the_rename(tmp_path):
    """A symlink or a foreign file put at the target while the temporary is written (after
    the first check) is found by the last ``lstat`` and kept; the temporary goes."""
    victim = tmp_path / "victim"
    victim.write_text("precious")
    path = tmp_path / "out.txt"
    with pytest.raises(OutputError, match="refusing to replace a symlink"):
        with atomic_path(path) as tmp:
            tmp.write_text("new")
            path.symlink_to(victim)  # planted meanwhile
    assert path.is_symlink() and victim.read_text() == "precious"
    path.unlink()
    with pytest.raises(OutputError, match="refusing to replace a file that is not an sdsm file"):
        with atomic_path(path) as tmp:
            tmp.write_text("new")
            path.write_text("appeared meanwhile")
    assert path.read_text() == "appeared meanwhile" and hidden(tmp_path) == []


def test_a_temporary_swapped_for_a_symlink_is_not_renamed(tmp_path):
    victim = tmp_path / "victim"
    victim.write_text("precious")
    path = tmp_path / "out.txt"
    with pytest.raises(OutputError, match="was replaced while it was written; nothing written"):
        with atomic_path(path) as tmp:
            tmp.unlink()
            tmp.symlink_to(victim)
    assert not path.exists() and victim.read_text() == "precious"


def test_text_files_follow_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        write_text(tmp_path / "a.txt", "x")
        write_text(tmp_path / "s.sh", "#!/bin/sh\n", executable=True)
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "a.txt").st_mode) == 0o640
    assert stat.S_IMODE(os.stat(tmp_path / "s.sh").st_mode) == 0o750


# --------------------------------------------------------------------------- the commands
def test_run_refuses_a_symlink_a_fifo_and_a_text_file(case):
    Path("victim.h5").write_bytes(b"precious")
    Path("link.h5").symlink_to("victim.h5")
    fifo(Path("pipe.h5"))
    Path("notes.txt").write_text("meeting notes\n")
    for path, what in (("link.h5", "refusing to replace a symlink (give a regular file path)"),
                       ("pipe.h5", "refusing to write to a FIFO (give a regular file path)")):
        res = invoke("run", case, "-o", path, "-q", "--force")
        assert res.exit_code == 4, res.output
        assert res.stderr == f"error: {path}: {what}\n"
    res = invoke("run", case, "-q", "--set", "output={path: notes.txt}")
    assert res.exit_code == 4
    assert res.stderr == ("error: notes.txt: refusing to replace a file that is not an sdsm "
                          "result (remove it, choose another path, or give --force)\n")
    assert Path("notes.txt").read_text() == "meeting notes\n"
    assert Path("link.h5").is_symlink() and Path("victim.h5").read_bytes() == b"precious"
    assert stat.S_ISFIFO(os.lstat("pipe.h5").st_mode)
    assert hidden() == []
    # an sdsm result is replaced; a foreign file with --force
    assert invoke("run", case, "-o", "r.h5", "-q").exit_code == 0
    assert invoke("run", case, "-o", "r.h5", "-q").exit_code == 0
    res = invoke("run", case, "-q", "--set", "output={path: notes.txt}", "--force")
    assert res.exit_code == 0, res.output
    assert check_file("notes.txt").ok and check_file("r.h5").ok


def test_export_keeps_a_symlink_and_its_target(case):
    assert invoke("run", case, "-o", "r.h5", "-q").exit_code == 0
    Path("target.csv").write_text("somebody's data\n")
    Path("out.csv").symlink_to("target.csv")
    res = invoke("export", "r.h5", "--csv", "-o", "out.csv", "--force")
    assert res.exit_code == 4
    assert res.stderr == ("error: out.csv: refusing to replace a symlink (give a regular file "
                          "path)\n")
    assert Path("out.csv").is_symlink() and Path("target.csv").read_text() == "somebody's data\n"
    res = invoke("export", "r.h5", "--csv", "-o", "target.csv")
    assert res.exit_code == 4 and res.stderr == (
        "error: target.csv: refusing to replace a file that is not an sdsm CSV export (remove "
        "it, choose another path, or give --force)\n")
    old = os.umask(0o022)
    try:
        assert invoke("export", "r.h5", "--csv", "-o", "mine.csv").exit_code == 0
        assert invoke("export", "r.h5", "--csv", "hoist.length", "-o", "mine.csv").exit_code == 0
    finally:
        os.umask(old)
    assert Path("mine.csv").read_text().startswith("time [s],hoist.length [m]\n")
    assert stat.S_IMODE(os.stat("mine.csv").st_mode) == 0o644  # like a result, not 0600
    assert hidden() == []


def test_checkpoint_is_not_replaced_without_resume_and_has_the_results_mode(case):
    """An interrupted run (stopped at its first step) leaves a checkpoint of the result's
    mode; running again without --resume is refused, --force starts again."""
    from sdsm.solve import stop

    doc = sdsm.load_case(case)
    old = os.umask(0o027)
    try:
        with pytest.raises(Interrupted):
            sdsm.run_case(doc, "r.h5", progress=lambda t: stop.request())
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat("r.h5.ckpt").st_mode) == 0o640
    assert stat.S_IMODE(os.stat("r.h5").st_mode) == 0o640
    res = invoke("run", case, "-o", "r.h5", "-q")
    assert res.exit_code == 4
    assert res.stderr == (f"error: {Path('r.h5.ckpt').resolve()}: a checkpoint of an "
                          "interrupted run is there; continue it with --resume, or give --force "
                          "to start again (the checkpoint is replaced by the new run's)\n")
    assert checkpoint.load("r.h5.ckpt", doc).time >= 0.0
    res = invoke("run", case, "-o", "r.h5", "-q", "--force")
    assert res.exit_code == 0, res.output
    assert not Path("r.h5.ckpt").exists() and check_file("r.h5").ok


def test_a_foreign_file_at_the_checkpoint_path_is_refused_before_the_run(case):
    Path("r.h5.ckpt").write_text("not a checkpoint\n")
    res = invoke("run", case, "-o", "r.h5", "-q", "--resume")
    assert res.exit_code == 4 and res.stderr == (
        "error: r.h5.ckpt: refusing to replace a file that is not an sdsm checkpoint (remove "
        "it, choose another path, or give --force)\n".replace("r.h5.ckpt",
                                                              str(Path("r.h5.ckpt").resolve())))
    assert not Path("r.h5").exists() and Path("r.h5.ckpt").read_text() == "not a checkpoint\n"


def test_batch_slurm_does_not_follow_a_planted_symlink(case):
    copy_study()
    res = invoke("batch", "plan", "study.yaml", "-o", "arr")
    assert res.exit_code == 0, res.output
    Path("victim").write_text("#!/bin/sh\necho precious\n")
    os.chmod("victim", 0o600)
    Path("arr/job.sbatch").symlink_to(Path("victim").resolve())
    res = invoke("batch", "slurm", "arr", "--force")
    assert res.exit_code == 4
    assert res.stderr == ("error: arr/job.sbatch: refusing to replace a symlink (give a "
                          "regular file path)\n")
    assert Path("victim").read_text() == "#!/bin/sh\necho precious\n"
    assert stat.S_IMODE(os.stat("victim").st_mode) == 0o600
    Path("arr/job.sbatch").unlink()
    Path("arr/job.sbatch").write_text("#!/bin/sh\nmy own script\n")
    res = invoke("batch", "slurm", "arr")
    assert res.exit_code == 4 and "not an sdsm job script" in res.stderr
    assert invoke("batch", "slurm", "arr", "--force").exit_code == 0
    old = os.umask(0o022)
    try:
        assert invoke("batch", "slurm", "arr", "--time", "00:10:00").exit_code == 0  # ours
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat("arr/job.sbatch").st_mode) == 0o755
    assert "#SBATCH --time=00:10:00" in Path("arr/job.sbatch").read_text()
    # the manifest: a foreign file is refused, ours replaced
    Path("other").mkdir()
    Path("other/manifest.json").write_text('{"mine": 1}\n')
    res = invoke("batch", "plan", "study.yaml", "-o", "other")
    assert res.exit_code == 4 and "not an sdsm batch manifest" in res.stderr
    assert Path("other/manifest.json").read_text() == '{"mine": 1}\n'
    assert invoke("batch", "plan", "study.yaml", "-o", "arr").exit_code == 0
    assert hidden(Path("arr")) == []


def test_schema_output(case):
    Path("s.json").write_text('{"my": "schema"}\n')
    res = invoke("schema", "-o", "s.json")
    assert res.exit_code == 4 and res.stderr == (
        "error: s.json: refusing to replace a file that is not an sdsm JSON Schema (remove it, "
        "choose another path, or give --force)\n")
    assert invoke("schema", "-o", "s.json", "--force").exit_code == 0
    assert invoke("schema", "-o", "s.json").exit_code == 0  # ours now
    Path("l.json").symlink_to("s.json")
    assert invoke("schema", "-o", "l.json").exit_code == 4 and Path("l.json").is_symlink()


def test_modes_output_refuses_a_foreign_file(case):
    Path("m.h5").write_text("x")
    res = invoke("modes", case, "-o", "m.h5")
    assert res.exit_code == 4 and "m.h5: refusing to replace a file that is not an sdsm " \
                                  "result" in res.stderr
    assert invoke("modes", case, "-o", "m.h5", "--force").exit_code == 0
    with h5py.File("m.h5", "r") as f:
        assert "modes" in f


# --------------------------------------------------------------------------- disk full
def _limited(limit: int):
    def preexec():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails (EFBIG)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return preexec


@pytest.mark.parametrize("command", [
    ["run", "case.yaml", "-o", "r.h5", "-q"],
    ["export", "r.h5", "--csv", "-o", "r.csv"],
])
def test_a_full_disk_ends_in_exit_4_keeping_the_old_file(case, command):
    """``ulimit -f`` (RLIMIT_FSIZE with SIGXFSZ ignored) as a full disk: one line, exit 4,
    the old file untouched, no temporaries. (It crashed with SIGSEGV: h5py met the failed
    write while closing a dataset.)"""
    assert invoke("run", case, "-o", "r.h5", "-q").exit_code == 0
    assert invoke("export", "r.h5", "--csv", "-o", "r.csv").exit_code == 0
    target = Path(command[command.index("-o") + 1])
    before = target.read_bytes()
    limit = 32 * 1024 if target.suffix == ".h5" else 8 * 1024
    assert len(before) > limit
    done = subprocess.run(CLI + command, env=ENV, capture_output=True, text=True, timeout=120,
                          preexec_fn=_limited(limit))
    assert done.returncode == 4, (done.returncode, done.stderr)
    shown = os.path.abspath(target) if target.suffix == ".h5" else os.fspath(target)
    what = "result to " if target.suffix == ".h5" else ""
    assert done.stderr == f"error: cannot write {what}{shown}: File too large\n"
    assert target.read_bytes() == before and hidden() == []


# --------------------------------------------------------------------------- closed stdout
@pytest.mark.parametrize("command", [
    ["modes", "case.yaml", "--along", "0:1:300"],
    ["validate", "case.yaml", "case.yaml", "case.yaml"],
    ["verify", "--trials", "4"],
    ["run", "--help"],
])
def test_a_closed_stdout_ends_quietly_with_141(case, command):
    """The reader is gone before the command prints (as after `| head -1` has its line; closed
    at once, so that no output fits into the pipe before the close)."""
    proc = subprocess.Popen(CLI + command, env=ENV, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    proc.stdout.close()
    stderr = proc.stderr.read()
    assert proc.wait(timeout=120) == 141 and stderr == ""


def test_the_writers_use_one_atomic_writer():
    """No writer opens its output path itself (each goes through sdsm.output.atomic)."""
    import re

    pattern = re.compile(r"\.write_text\(|\.write_bytes\(|open\([^)]*[\"'][wa]b?[\"']|"
                         r"h5py\.File\([^)]*[\"'][wa]")
    offenders = []
    for path in (ROOT / "sdsm").rglob("*.py"):
        if path.name == "atomic.py" or path.parent.name == "case":
            continue  # the writer itself; the case layer sits below sdsm.output
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if pattern.search(line) and "open(tmp," not in line:  # a temporary of atomic_path
                offenders.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert offenders == []
    assert atomic.write_text is write_text


def test_sweep_and_gather_refuse_a_foreign_summary(case):
    copy_study()
    Path("out").mkdir()
    Path("out/summary.csv").write_text("my,own,table\n")
    res = invoke("sweep", "study.yaml", "-o", "out", "-q")
    assert res.exit_code == 4
    # the sweep works on the absolute directory (the same for Dask workers elsewhere)
    assert res.stderr.splitlines()[-1] == (
        f"error: {Path('out/summary.csv').resolve()}: refusing to replace a file that is not an "
        "sdsm summary table (remove it, choose another path, or give --force)")
    assert Path("out/summary.csv").read_text() == "my,own,table\n"
    assert invoke("batch", "gather", "out").exit_code == 4
    res = invoke("batch", "gather", "out", "--force")
    assert res.exit_code == 0, res.output
    assert Path("out/summary.csv").read_text().startswith("index,status,")
    assert invoke("batch", "gather", "out").exit_code == 0  # ours now
    assert hidden(Path("out")) == []
