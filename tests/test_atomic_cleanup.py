"""Temporaries of killed writers clean themselves up: a writer SIGKILLed inside
:func:`sdsm.output.atomic.atomic_path` leaves ``.<name>.p<pid>@<host>.<random>.tmp``; the next
writer of the target, ``sdsm check`` and ``sdsm batch status`` remove it, and never the
temporary of a live writer or of another host. The writers are real processes."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sdsm.cli.app import app
from sdsm.output.atomic import (Artefact, alive, atomic_path, host_tag, remove_stale,
                                text_starting, writer)

ROOT = Path(__file__).resolve().parents[1]
# the files these writers write, so that each may replace the other's (a file that is not
# recognised as the same kind of artefact is never replaced)
OURS = Artefact("test file", text_starting("first|whole|next"))
WRITER = """\
import sys
from sdsm.output.atomic import Artefact, atomic_path, text_starting
OURS = Artefact("test file", text_starting("first|whole|next"))
with atomic_path(sys.argv[1], artefact=OURS) as tmp:
    tmp.write_text("partial")
    print(tmp, flush=True)
    sys.stdin.readline()  # writing until told to finish
    tmp.write_text("whole")
"""


def start_writer(target: Path) -> tuple[subprocess.Popen, Path]:
    """A process inside ``atomic_path(target)``: returns it and its temporary (once created)."""
    env = dict(os.environ, PYTHONPATH=f"{ROOT}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    proc = subprocess.Popen([sys.executable, "-c", WRITER, str(target)], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True, env=env)
    line = proc.stdout.readline().strip()
    assert line, "the writer did not start"
    return proc, Path(line)


def killed_writer(target: Path) -> Path:
    """The temporary a SIGKILLed writer of ``target`` left behind (the process is reaped)."""
    proc, tmp = start_writer(target)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    assert tmp.exists() and not target.exists()
    return tmp


def hidden(directory: Path) -> set[str]:
    return {p.name for p in directory.iterdir() if p.name.startswith(".")}


def test_the_temporary_names_its_writer(tmp_path):
    target = tmp_path / "r.h5"
    with atomic_path(target) as tmp:
        assert writer(tmp.name) == ("r.h5", os.getpid(), host_tag())
        assert tmp.parent == tmp_path and tmp.name.endswith(".tmp")
        tmp.write_text("x")
    assert target.read_text() == "x" and hidden(tmp_path) == set()
    assert writer(".r.h5.abc123_x.tmp") is None  # not ours (no pid): never removed


def test_a_killed_writers_temporary_is_removed_by_the_next_write(tmp_path):
    target = tmp_path / "r.h5"
    left = killed_writer(target)
    other = killed_writer(tmp_path / "r.h5.ckpt")  # another target: not this writer's business
    assert writer(left.name)[1] > 0 and not alive(writer(left.name)[1])
    with atomic_path(target) as tmp:
        assert not left.exists() and other.exists()
        tmp.write_text("next")
    assert target.read_text() == "next"
    assert hidden(tmp_path) == {other.name}


def test_a_live_writers_temporary_is_left_alone(tmp_path):
    target = tmp_path / "r.h5"
    proc, live = start_writer(target)
    try:
        assert alive(proc.pid)
        with atomic_path(target, artefact=OURS) as tmp:  # a concurrent writer of the target
            tmp.write_text("first")
        assert remove_stale(tmp_path) == [] and live.exists()
        assert target.read_text() == "first"
    finally:
        proc.stdin.write("\n")
        proc.stdin.close()
        proc.wait(timeout=30)
    assert proc.returncode == 0  # it finished its write: its rename was not disturbed
    assert target.read_text() == "whole" and hidden(tmp_path) == set()


def test_temporaries_of_another_host_or_a_zombie(tmp_path):
    dead = killed_writer(tmp_path / "a.h5")
    pid = writer(dead.name)[1]
    foreign = tmp_path / f".a.h5.p{pid}@elsewhere-1.abcd1234.tmp"  # cannot tell: kept
    legacy = tmp_path / ".a.h5.abcd1234.tmp"  # an old-style name without its writer: kept
    foreign.write_text("")
    legacy.write_text("")
    assert remove_stale(tmp_path) == [dead]
    assert hidden(tmp_path) == {foreign.name, legacy.name}
    zombie = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        assert alive(zombie.pid)
        zombie.send_signal(signal.SIGKILL)
        stat = Path(f"/proc/{zombie.pid}/stat")
        deadline = time.monotonic() + 10
        while stat.read_text().rpartition(")")[2].split()[0] != "Z":
            assert time.monotonic() < deadline
            time.sleep(0.01)
        assert not alive(zombie.pid)  # killed, not yet reaped: it cannot write any more
    finally:
        zombie.wait(timeout=30)


def test_sdsm_check_removes_the_temporaries_of_killed_writers(tmp_path):
    target = tmp_path / "r.h5"
    left = killed_writer(target)
    res = CliRunner().invoke(app, ["check", str(target)])
    assert res.exit_code == 1 and res.stdout.startswith("missing")
    assert f"note: removed 1 temporary file of killed writers beside {target}: {left.name}" \
        in res.stderr
    assert hidden(tmp_path) == set()


def test_batch_status_removes_the_temporaries_of_killed_writers(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    base = (ROOT / "cases" / "hanging_short.yaml").read_text(encoding="utf-8")
    Path("base.yaml").write_text(base, encoding="utf-8")
    Path("study.yaml").write_text("base: base.yaml\nparameters:\n  - path: components.car.mass"
                                  "\n    values: [1500.0, 1700.0]\n", encoding="utf-8")
    runner = CliRunner()
    assert runner.invoke(app, ["batch", "plan", "study.yaml", "-o", "arr"]).exit_code == 0
    cases = Path("arr") / "cases"
    left = [killed_writer(cases / "0.h5"), killed_writer(cases / "1.error.json")]
    proc, live = start_writer(cases / "1.h5")
    try:
        res = runner.invoke(app, ["batch", "status", "arr"])
        assert res.exit_code == 0, res.output
        assert "removed 2 temporary files of killed writers" in res.stdout
        assert all(p.name in res.stdout and not p.exists() for p in left)
        assert hidden(cases) == {live.name}
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)


@pytest.mark.parametrize("mode", [0o644, None])
def test_a_failed_block_leaves_nothing(tmp_path, mode):
    target = tmp_path / "r.h5"
    with pytest.raises(RuntimeError), atomic_path(target, mode) as tmp:
        tmp.write_text("half")
        raise RuntimeError("writer failed")
    assert list(tmp_path.iterdir()) == []
