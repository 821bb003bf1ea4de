"""Job arrays under stress: many tasks as parallel processes into one study directory, a gather
while they run, a task stopped by SIGTERM and resumed, and a case that fails mid-run while the
others go on."""
from __future__ import annotations

import dataclasses
import signal
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from sdsm.batch.manifest import INDEX_VARIABLES, load_manifest
from sdsm.batch.summary import batch_status, read_summary_csv
from sdsm.batch.tasks import run_task
from sdsm.cli.app import app
from sdsm.output.integrity import check_file

from forkrun import Forked
from h5compare import RESUME_COUNTS, assert_same_datasets

ROOT = Path(__file__).resolve().parents[1]
BASE_CASE = ROOT / "cases" / "hanging_short.yaml"
MASSES = [1500.0, 1700.0, 1900.0, 2100.0, 2300.0, 2500.0]
STUDY = f"""\
base: base.yaml
parameters:
  - path: components.car.mass
    values: {MASSES}
metrics:
  - {{name: car_max, quantity: bodies.car.lateral.displacement, reduce: max_abs}}
"""


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture
def planned(tmp_path, monkeypatch) -> Path:
    monkeypatch.chdir(tmp_path)
    for name, _ in INDEX_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    base = BASE_CASE.read_text(encoding="utf-8").replace("end_time: 1.0", "end_time: 4.0")
    Path("base.yaml").write_text(base, encoding="utf-8")
    Path("study.yaml").write_text(STUDY, encoding="utf-8")
    assert invoke("batch", "plan", "study.yaml", "-o", "arr").exit_code == 0
    return Path("arr")


def batch_run(index, *extra) -> Forked:
    """``sdsm batch run arr --index I`` as its own (forked) process."""
    logs = Path("../logs")
    logs.mkdir(exist_ok=True)
    return Forked("batch", "run", "arr", "--index", index, *extra, logs=logs)


def test_parallel_array_tasks_one_interrupted_and_a_gather_while_they_run(planned):
    # task 5 is stopped by SIGTERM once its integration is under way
    stopped = batch_run(5, "--log-progress")
    line = stopped.wait_for_stderr("progress: t = ")
    assert line.startswith("task 5: progress: t = "), line
    stopped.send_signal(signal.SIGTERM)
    stopped.wait()
    err = stopped.stderr
    assert stopped.returncode == 75, err
    assert err.strip().splitlines()[-1].startswith("error: task 5: interrupted (SIGTERM) at t = ")
    status = invoke("batch", "status", "arr").stdout.splitlines()
    assert status[0] == ("arr: 6 tasks: 0 done, 0 running, 5 missing, 0 failed, 1 interrupted, "
                         "0 partial")
    assert "interrupted: 5" in status
    assert any(s.startswith("  5: interrupted (SIGTERM) at t = ") and
               s.endswith("(checkpoint present; run the task again to continue)") for s in status)

    # every task at once, tasks 0 and 1 twice, and task 5 continuing from its checkpoint
    procs = [batch_run(i, *(("--log-progress",) if i == 2 else ())) for i in range(6)]
    procs += [batch_run(0), batch_run(1)]
    # the gather while they run: task 2 is held (SIGSTOP) once its integration is under way,
    # so it is still in progress whatever the speed of the others (a gather a moment later
    # than a status poll could otherwise find every task done)
    procs[2].wait_for_stderr("progress: t = ")
    procs[2].send_signal(signal.SIGSTOP)
    try:
        seen_running = None
        if 2 in batch_status(load_manifest(planned)).running:
            seen_running = invoke("batch", "gather", "arr")
    finally:
        procs[2].send_signal(signal.SIGCONT)
    outputs = [(p.wait(), p.stdout, p.stderr)[1:] for p in procs]
    assert [p.returncode for p in procs] == [0] * len(procs), outputs
    assert seen_running is not None, "no task was seen in progress"
    assert seen_running.exit_code == 1
    message = seen_running.stderr.strip()
    assert message.startswith("error: arr: incomplete, ") and " running (" in message
    assert message.endswith(" of 6 tasks; nothing gathered (run them with sdsm batch run, or "
                            "rerun sdsm sweep; running tasks are still in progress)")
    # each task ran exactly once; a duplicate found it running or done
    lines = [line for o, _ in outputs for line in o.splitlines()]
    for i in range(6):
        assert sum(line.startswith(f"task {i}: done in ") for line in lines) == 1, lines
    assert sum("skipped (running in another process)" in line or
               "skipped (already done)" in line for line in lines) == 2, lines

    # nothing collided: only the six finished results are left
    cases = planned / "cases"
    assert sorted(p.name for p in cases.iterdir()) == [f"{i}.h5" for i in range(6)]
    manifest = load_manifest(planned)
    for spec in manifest.specs():
        assert check_file(spec.output).ok
        with h5py.File(spec.output, "r") as f:
            assert f.attrs["case_sha256"] == spec.case_sha256
            assert f.attrs["task_index"] == spec.index
    # the resumed task equals an uninterrupted run of the same task
    spec = manifest.specs()[5]
    ref = dataclasses.replace(spec, output=str(Path("ref5.h5").resolve()),
                              error_path=str(Path("ref5.error.json").resolve()))
    assert run_task(ref).status == "done"
    assert assert_same_datasets(spec.output, ref.output, ignore=RESUME_COUNTS) == 26

    res = invoke("batch", "gather", "arr")
    assert res.exit_code == 0 and res.stdout.startswith("arr/summary.csv: 6 rows, 6 done, 0 failed")
    rows = read_summary_csv("arr/summary.csv")
    for row, spec in zip(rows, manifest.specs()):
        with h5py.File(spec.output, "r") as f:
            car = f["bodies/car/lateral/displacement"][()]
        assert row["status"] == "done" and row["car_max"] == float(np.max(np.abs(car)))


FAILING_STUDY = STUDY.replace("values: " + str(MASSES), "values: [1500.0, 2000.0, 2500.0]")


def test_a_case_failing_mid_run_is_recorded_with_its_partial_result_and_the_others_go_on(
        planned, monkeypatch):
    """The second case (sweeps in one process run in index order) gets a right-hand side that
    turns NaN after t = 0.5 s (standing in for a blow-up; a rope going slack is found when
    the study is planned, and runs the same way: tests/test_batch_safety.py): its integrator fails, its result up to then is kept and flagged,
    the other cases finish."""
    import sdsm.assembly.model as assembled

    real = assembled.first_order
    calls = []

    def poisoned(model):
        fun, jac = real(model)
        calls.append(1)
        if len(calls) != 2:
            return fun, jac
        return (lambda t, y: fun(t, y) * (np.nan if t > 0.5 else 1.0)), jac

    monkeypatch.setattr(assembled, "first_order", poisoned)
    Path("fail.yaml").write_text(FAILING_STUDY, encoding="utf-8")
    res = invoke("sweep", "fail.yaml", "-o", "out")
    assert res.exit_code == 1
    (err,) = res.stderr.splitlines()
    assert err.startswith("error: case 1: integrator DOP853 failed at t = 0.5 s: ")
    assert err.endswith(" is kept in " + str(Path("out/cases/1.h5").resolve())
                        + " (complete = false) (exit 3)")
    assert " 3 cases: 2 ran, 0 skipped, 1 failed " in res.stdout
    with h5py.File("out/cases/1.h5", "r") as f:
        assert not f.attrs["complete"] and f.attrs["outcome"] == "failed"
        assert f.attrs["time_reached"] == pytest.approx(0.48) and f.attrs["task_index"] == 1
    rows = read_summary_csv("out/summary.csv")
    assert [r["status"] for r in rows] == ["done", "failed", "done"]
    assert rows[1]["exit_code"] == 3 and rows[1]["error"] == err[len("error: case 1: "):-9]
    status = invoke("batch", "status", "out").stdout.splitlines()
    assert status[0] == ("out: 3 tasks: 2 done, 0 running, 0 missing, 1 failed, 0 interrupted, "
                         "0 partial")
    assert f"  1: {rows[1]['error']}" in status
    assert check_file("out/cases/0.h5").ok and check_file("out/cases/1.h5").status == "incomplete"


def test_a_task_finished_by_another_process_meanwhile_is_not_run_again(planned):
    """The caller looked before another process finished the task; once the lock is held the
    task is found done and not run again (status ``skipped``; the result is left as it is)."""
    spec = load_manifest(planned).specs()[2]
    assert run_task(spec).status == "done"
    before = Path(spec.output).stat().st_mtime_ns
    again = run_task(spec)
    assert (again.status, again.message, again.exit_code) == ("skipped", "already done", 0)
    assert Path(spec.output).stat().st_mtime_ns == before and check_file(spec.output).ok
