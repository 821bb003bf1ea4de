"""The SLURM cluster of this machine for the tests that submit real job arrays.

:func:`partition` finds the one running here (``sinfo``); when nothing answers it starts it
with the CI script ``slurm-up.sh`` beside the repository (root; idempotent, what ``.ci/run``
does too) where that script
is; otherwise the test is skipped, saying why.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SLURM_UP = ROOT.parent / "shared" / "ci" / "slurm-up.sh"


def _partitions() -> tuple[list[str], str]:
    """The partitions that are up, the default first, and sinfo's complaint."""
    out = subprocess.run(["sinfo", "-h", "-o", "%P %a"], capture_output=True, text=True,
                         timeout=60)
    if out.returncode != 0:
        return [], out.stderr.strip()
    rows = [line.split() for line in out.stdout.splitlines() if len(line.split()) == 2]
    up = [(not p.endswith("*"), p.rstrip("*")) for p, state in rows if state == "up"]
    return [p for _, p in sorted(up)], ""


def partition() -> str:
    """The default partition of the running cluster (skips the test when there is none)."""
    for tool in ("sbatch", "sinfo", "squeue", "scontrol"):
        if shutil.which(tool) is None:
            pytest.skip(f"{tool} not on PATH: no SLURM cluster on this machine")
    found, why = _partitions()
    if not found and SLURM_UP.is_file() and os.geteuid() == 0:
        import fcntl

        # one start-up at a time when several test sessions share the machine
        with open("/tmp/sdsm-slurm-up.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            proc = subprocess.run(["bash", str(SLURM_UP)], capture_output=True, text=True,
                                  timeout=900)
        assert proc.returncode == 0, f"slurm-up.sh failed:\n{proc.stdout}\n{proc.stderr}"
        found, why = _partitions()
    if not found:
        pytest.skip(f"no SLURM partition is up (sinfo: {why or 'no partition up'}; "
                    f"{SLURM_UP} {'is there' if SLURM_UP.is_file() else 'not found'})")
    return found[0]


def wait_for_job(job_id: str, timeout: float) -> None:
    """Poll squeue until the job (all its array tasks) has left the queue."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        out = subprocess.run(["squeue", "-h", "-j", job_id, "-o", "%i %T"], capture_output=True,
                             text=True, timeout=30)
        if out.returncode == 0 and not out.stdout.strip():
            return
        time.sleep(0.5)
    subprocess.run(["scancel", job_id], timeout=30)
    pytest.fail(f"SLURM job {job_id} not finished after {timeout:g} s")
