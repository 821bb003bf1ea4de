"""A worker of the ``sdsm sweep`` process pool killed (SIGKILL) while idle breaks the pool: the
cases it takes down with it are interrupted (exit 75, no error record: they did not fail), like
any killed task, and running the sweep again finishes them."""
from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sdsm.cli.app import app
from sdsm.output.integrity import check_file


ROOT = Path(__file__).resolve().parents[1]
STUDY = """\
base: base.yaml
parameters:
  - path: solver.end_time
    values: [0.2, 80.0]
"""


def _ppid(pid: int) -> int:
    try:
        return int(Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[1])
    except (OSError, ValueError, IndexError):
        return -1


def descendants(pid: int) -> set[int]:
    """Every process below ``pid`` (pool workers are children of the forkserver, a child of
    the sweep)."""
    parent = {int(p.name): _ppid(int(p.name)) for p in Path("/proc").iterdir()
              if p.name.isdigit()}
    found, frontier = set(), {pid}
    while frontier:
        frontier = {c for c, p in parent.items() if p in frontier} - found
        found |= frontier
    return found


def wait_until(condition, timeout: float, what: str):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = condition()
        if value:
            return value
        time.sleep(0.01)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc (Linux)")
def test_a_worker_killed_while_idle_interrupts_its_cases_and_the_sweep_continues_them(
        tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("base.yaml").write_text((ROOT / "cases" / "hanging_short.yaml")
                                 .read_text(encoding="utf-8"), encoding="utf-8")
    Path("study.yaml").write_text(STUDY, encoding="utf-8")
    # a fresh process (a fork of this one would share the forkserver an earlier test started)
    env = dict(os.environ, PYTHONPATH=f"{ROOT}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    sweep = subprocess.Popen([sys.executable, "-m", "sdsm.cli.app", "sweep", "study.yaml", "-o",
                              "out", "-j", "2", "-q"], env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    cases = Path("out/cases")
    try:
        # case 0 (0.2 s) is done; case 1 (80 s) runs in the other worker: the first one is idle
        wait_until(lambda: check_file(cases / "0.h5").ok, 120, "case 0")
        busy = wait_until(lambda: _lock_pid(cases / "1.lock"), 60, "case 1 to start")
        workers = {p for p in descendants(sweep.pid) if _ppid(p) != sweep.pid}
        assert busy in workers and len(workers) == 2, (busy, workers)
        (idle,) = workers - {busy}
        os.kill(idle, signal.SIGKILL)
        _, stderr = sweep.communicate(timeout=120)  # it hung here before (the pool's join)
    finally:
        if sweep.poll() is None:
            for pid in descendants(sweep.pid) | {sweep.pid}:
                with contextlib.suppress(OSError):
                    os.kill(pid, signal.SIGKILL)
            sweep.wait()
    assert sweep.returncode == 75, stderr
    err = stderr.strip().splitlines()
    assert err == [("error: out: interrupted (a worker process was lost); 1 cases interrupted "
                    "(1), 1 ran; run the sweep again to continue")], err
    assert not (cases / "1.error.json").exists()  # not recorded as failed (exit 70 before)
    status = CliRunner().invoke(app, ["batch", "status", "out"]).stdout.splitlines()
    assert status[0].startswith("out: 2 tasks: 1 done, 0 running, ")
    assert " 0 failed, " in status[0] and " 0 partial" in status[0]
    # the pool stopped the busy worker by SIGTERM: a checkpoint and a partial result
    assert "interrupted: 1" in status, status
    assert check_file(cases / "1.h5").status == "incomplete"
    assert (cases / "1.h5.ckpt").exists()
    # the sweep again: case 0 skipped, case 1 continued from its checkpoint
    again = CliRunner().invoke(app, ["sweep", "study.yaml", "-o", "out", "-q"])
    assert again.exit_code == 0, again.output
    assert " 2 cases: 1 ran, 1 skipped, 0 failed " in again.stdout
    assert check_file(cases / "1.h5").ok


def _lock_pid(path: Path) -> int:
    try:
        return int(json.loads(path.read_text() or "{}").get("pid", 0))
    except (OSError, ValueError):
        return 0
