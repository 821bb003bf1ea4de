"""The same study on real engines: a SLURM job array on a one-node cluster and a Dask
distributed cluster, each giving exactly the local sweep's numbers.

The SLURM cluster is the one running on this machine, else the one the CI script
``slurm-up.sh`` beside the repository starts (root; it installs the packages on a fresh machine
and is idempotent). ``.ci/run`` calls
it too; the fixture (:mod:`slurm`) calls it when nothing answers, so that ``python3 -m pytest
-q`` works on its own.
"""
from __future__ import annotations

import subprocess
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from sdsm.batch.summary import read_summary_csv
from sdsm.cli.app import app

import slurm

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "cases" / "studies" / "hanging_sweep.yaml"
SLURM_TIMEOUT = 180.0  # [s] for the whole job array


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture(scope="session")
def local_sweep(tmp_path_factory) -> Path:
    """The study run by `sdsm sweep` on the local process pool."""
    directory = tmp_path_factory.mktemp("local") / "out"
    res = invoke("sweep", STUDY, "--workers", 2, "-o", directory)
    assert res.exit_code == 0, res.output
    return directory


def summaries_equal(a: Path, b: Path) -> None:
    rows_a, rows_b = read_summary_csv(a / "summary.csv"), read_summary_csv(b / "summary.csv")
    assert len(rows_a) == 4 and all(r["status"] == "done" for r in rows_a)
    assert rows_a == rows_b                                    # every number, exactly
    with h5py.File(a / "summary.h5") as fa, h5py.File(b / "summary.h5") as fb:
        for name in fa["metrics"]:
            assert list(fa["metrics"][name][:]) == list(fb["metrics"][name][:])
    for i in range(4):  # and the results themselves
        with h5py.File(a / "cases" / f"{i}.h5") as fa, h5py.File(b / "cases" / f"{i}.h5") as fb:
            assert fa.attrs["case_sha256"] == fb.attrs["case_sha256"]
            assert (fa["bodies/car/lateral/displacement"][:]
                    == fb["bodies/car/lateral/displacement"][:]).all()


@pytest.fixture(scope="session")
def slurm_cluster():
    """The partition of the one-node SLURM cluster running here (see tests/slurm.py)."""
    return slurm.partition()


def test_slurm_job_array_matches_local_sweep(slurm_cluster, local_sweep, tmp_path):
    directory = tmp_path / "array"
    assert invoke("batch", "plan", STUDY, "-o", directory).exit_code == 0
    res = invoke("batch", "slurm", directory, "--throttle", 2, "--time", "00:05:00",
                 "--mem", "500M", "--partition", slurm_cluster)
    assert res.exit_code == 0, res.output
    script = directory / "job.sbatch"
    assert "#SBATCH --array=0-3%2" in script.read_text()
    submitted = subprocess.run(["sbatch", "--parsable", str(script)], capture_output=True,
                               text=True, timeout=60)
    assert submitted.returncode == 0, submitted.stderr
    job_id = submitted.stdout.strip().split(";")[0]
    slurm.wait_for_job(job_id, SLURM_TIMEOUT)
    logs = sorted((directory / "logs").glob(f"{job_id}_*.out"))
    assert len(logs) == 4, [p.name for p in logs]
    assert all("done in" in p.read_text() for p in logs), [p.read_text() for p in logs]
    status = invoke("batch", "status", directory)
    assert status.stdout.splitlines()[0].endswith(
        ": 4 tasks: 4 done, 0 running, 0 missing, 0 failed, 0 interrupted, 0 partial")
    res = invoke("batch", "gather", directory)
    assert res.exit_code == 0, res.output
    summaries_equal(directory, local_sweep)


def test_dask_cluster_matches_local_sweep(local_sweep, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        res = invoke("sweep", STUDY, "--executor", "dask", "--scheduler",
                     cluster.scheduler_address, "-o", tmp_path / "dask", "--quiet")
    assert res.exit_code == 0, res.output
    assert ": 4 cases: 4 ran, 0 skipped, 0 failed in " in res.stdout
    summaries_equal(tmp_path / "dask", local_sweep)


def test_scheduler_needs_the_dask_executor(tmp_path):
    res = invoke("sweep", STUDY, "--scheduler", "tcp://127.0.0.1:1", "-o", tmp_path / "x")
    assert res.exit_code == 2
    assert res.stderr == "error: --scheduler is only used with --executor dask\n"
