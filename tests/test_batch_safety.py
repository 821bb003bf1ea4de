"""Studies under hostile or broken input: no value reaches a job script unchecked or unquoted
(also on the real one-node SLURM cluster), a hand-edited manifest is refused naming the field,
one case going slack does not stop the others, a Dask cluster of separate processes in other
directories writes where the client asked, summary.h5 reads with named dimensions and units,
and a killed task's lock is taken over."""
from __future__ import annotations

import copy
import json
import os
import re
import shlex
import socket
import subprocess
import sys
import time
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from sdsm.batch.manifest import (INDEX_VARIABLES, Manifest, field_digests, load_manifest,
                                 slurm_script)
from sdsm.batch import is_study_file
from sdsm.batch.study import load_study
from sdsm.batch.summary import read_summary_csv
from sdsm.batch.tasks import ManifestError
from sdsm.cli.app import app

import slurm

ROOT = Path(__file__).resolve().parents[1]
BASE_CASE = ROOT / "cases" / "hanging_short.yaml"
TRAVEL_CASE = ROOT / "cases" / "travel_lateral.yaml"
SLURM_TIMEOUT = 120.0  # [s] for the whole job array
STUDY = """\
base: base.yaml
parameters:
  - path: components.car.mass
    values: [1500.0, 2500.0]
metrics:
  - {name: car_max, quantity: bodies.car.lateral.displacement, reduce: max_abs}
  - {name: tension_max, quantity: components.hoist.tension, reduce: max}
  - {name: f1, quantity: first_frequency}
"""
# the hostile text: a line break, a command substitution, a command list, backticks, quotes and
# a SLURM file-name pattern (%A); each payload would create a PWNED_* file if it ever ran
PAYLOAD = "$(touch PWNED_1); touch PWNED_2 `touch PWNED_3` 'q\"%A"


def invoke(*args, env=None):
    return CliRunner().invoke(app, [str(a) for a in args], env=env)


@pytest.fixture
def study(tmp_path, monkeypatch) -> Path:
    """A two-case study of the short hanging rope (0.2 s) in the working directory."""
    monkeypatch.chdir(tmp_path)
    for name, _ in INDEX_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    Path("base.yaml").write_text(BASE_CASE.read_text(encoding="utf-8")
                                 .replace("end_time: 1.0", "end_time: 0.2"), encoding="utf-8")
    Path("study.yaml").write_text(STUDY, encoding="utf-8")
    return Path("study.yaml")


def pwned(*directories: Path) -> list[Path]:
    return [p for d in directories for p in Path(d).rglob("PWNED*")]


# --------------------------------------------------------------------------- injection
def test_a_study_file_name_that_is_not_a_safe_name_is_refused(study):
    hostile = Path(f"evil\n{PAYLOAD}.yaml")
    hostile.write_text(STUDY, encoding="utf-8")
    res = invoke("batch", "plan", hostile, "-o", "arr")
    assert res.exit_code == 2
    assert res.stderr == (
        f"error: {str(hostile)!r}: the file name gives the study name {hostile.stem!r}, not a "
        "safe name (1 to 64 letters, digits, '.', '_' or '-'; it goes into job scripts and file "
        "names): rename the file or set name: in the study\n")
    assert not Path("arr").exists()
    # the same file with a name of its own plans (the file name is not used)
    hostile.write_text("name: fine\n" + STUDY, encoding="utf-8")
    assert invoke("batch", "plan", hostile, "-o", "arr").exit_code == 0
    assert load_manifest("arr").data["study"]["name"] == "fine"


def test_every_value_in_the_script_is_checked_and_quoted(study, tmp_path):
    directory = tmp_path / f"runs {PAYLOAD}"
    assert invoke("batch", "plan", study, "-o", directory).exit_code == 0
    manifest = load_manifest(directory)
    text = slurm_script(manifest, throttle=2, partition="debug", chunk=1, cpus=2)
    lines = text.splitlines()
    d = str(directory)
    # each #SBATCH line is one option (sbatch splits them as the shell would)
    options = [shlex.split(line[len("#SBATCH "):]) for line in lines if line.startswith("#SBATCH")]
    assert options == [["--job-name=sdsm-study"], ["--array=0-1%2"], ["--time=01:00:00"],
                       ["--mem=2G"], ["--ntasks=1"], ["--cpus-per-task=2"],
                       ["--partition=debug"], [f"--chdir={d}"],
                       [f"--output={d.replace('%', '%%')}/logs/%A_%a.out"]]
    assert shlex.split(lines[-1]) == [sys.executable, "-m", "sdsm.cli.app", "batch", "run", d,
                                      "--chunk", "1"]
    comments = [line for line in lines if line.startswith("# ")]
    assert comments[1] == f"# Submit: sbatch {shlex.quote(d + '/job.sbatch')}"
    assert len(lines) == 16 and all(line.startswith(("#", "set ", "export ", shlex.quote(
        sys.executable))) for line in lines)
    check = subprocess.run(["bash", "-n"], input=text, text=True, capture_output=True)
    assert check.returncode == 0, check.stderr
    # values that cannot be made safe are refused
    for kwargs, message in [
        (dict(partition="debug\n#SBATCH --wrap=x"),
         "--partition 'debug\\n#SBATCH --wrap=x': expected a partition name (letters, digits, "
         "'.', '_', '-'; several separated by commas)"),
        (dict(python="/usr/bin/python3\ntouch PWNED"),
         "the Python executable '/usr/bin/python3\\ntouch PWNED' holds the control character "
         "'\\n': it cannot go into a job script"),
        (dict(mem="2G\n"), "--mem '2G\\n': expected a size like 2G or 500M"),
        (dict(time="01:00:00;x"), "--time 01:00:00;x: expected HH:MM:SS (or D-HH:MM:SS)"),
        (dict(cpus=0), "cpus 0: expected an integer >= 1"),
    ]:
        with pytest.raises(ManifestError) as err:
            slurm_script(manifest, **kwargs)
        assert str(err.value) == message
    broken = str(tmp_path / "a\nb")
    with pytest.raises(ManifestError) as err:
        slurm_script(Manifest(Path(broken), manifest.data))
    assert str(err.value) == (f"the batch directory {broken!r} holds the control character "
                              "'\\n': it cannot go into a job script")
    hostile = copy.deepcopy(manifest.data)
    hostile["study"]["name"] = "x\ntouch PWNED"
    with pytest.raises(ManifestError) as err:
        slurm_script(Manifest(directory, hostile))
    assert str(err.value) == (f"{directory}/manifest.json: study.name 'x\\ntouch PWNED': "
                              "expected 1 to 64 letters, digits, '.', '_' or '-'; re-plan the "
                              "study")
    assert pwned(tmp_path) == []


def write_manifest_data(directory: Path, data: dict) -> None:
    (directory / "manifest.json").write_text(json.dumps(data), encoding="utf-8")


def test_an_edited_manifest_is_refused_naming_the_field(study):
    assert invoke("batch", "plan", study, "-o", "arr").exit_code == 0
    arr = Path("arr")
    good = json.loads((arr / "manifest.json").read_text())
    replan = "re-plan the study (sdsm batch plan STUDY.yaml -o DIR)"

    def refused(data, *command, env=None) -> str:
        write_manifest_data(arr, data)
        res = invoke("batch", *command, env=env)
        assert res.exit_code == 2, res.output
        assert not Path("arr/job.sbatch").exists()
        (line,) = res.stderr.splitlines()
        return line

    hostile = copy.deepcopy(good)
    hostile["study"]["name"] = "x\ntouch /tmp/PWNED; $(touch PWNED)"
    expected = ("error: arr/manifest.json: study.name: expected a study name of 1 to 64 "
                "letters, digits, '.', '_' or '-', got 'x\\ntouch /tmp/PWNED; $(touch PWNED)'; "
                f"{replan}")
    assert refused(hostile, "slurm", "arr") == expected
    hostile["digests"] = field_digests(hostile)          # digests recomputed: still refused
    assert refused(hostile, "slurm", "arr") == expected
    renamed = copy.deepcopy(good)
    renamed["study"]["name"] = "other"
    assert refused(renamed, "slurm", "arr") == (
        "error: arr/manifest.json: study.name: changed since the study was planned (it does not "
        f"match the manifest's digests: edited by hand?); {replan}")
    edited = copy.deepcopy(good)
    edited["tasks"][1]["overrides"] = ["components.car.mass=1.0"]
    assert refused(edited, "run", "arr", "--index", 0) == (
        "error: arr/manifest.json: tasks[1]: changed since the study was planned (it does not "
        f"match the manifest's digests: edited by hand?); {replan}")
    missing = copy.deepcopy(good)
    del missing["tasks"]
    assert refused(missing, "status", "arr") == (
        "error: arr/manifest.json: tasks: missing, expected a list of tasks, one per case; "
        f"{replan}")
    index = copy.deepcopy(good)
    index["tasks"][1]["index"] = "1"
    assert refused(index, "gather", "arr") == (
        "error: arr/manifest.json: tasks[1].index: expected the integer 1 (the task's "
        f"position), got '1'; {replan}")
    no_digests = copy.deepcopy(good)
    del no_digests["digests"]
    assert refused(no_digests, "run", "arr", "--index", 0) == (
        "error: arr/manifest.json: digests: missing (the sha256 of the manifest's fields); "
        f"{replan}")
    write_manifest_data(arr, good)
    assert refused(good, "run", "arr", env={"SLURM_ARRAY_TASK_ID": "abc"}) == (
        "error: SLURM_ARRAY_TASK_ID='abc': expected the array task index, a non-negative "
        "integer")
    assert refused(good, "run", "arr", env={"LSB_JOBINDEX": "1.5"}) == (
        "error: LSB_JOBINDEX='1.5': expected the array task index, a non-negative integer "
        "from 1")
    res = invoke("batch", "run", "arr", env={"SLURM_ARRAY_TASK_ID": "1"})   # the real thing
    assert res.exit_code == 0 and res.stdout.startswith("task 1: done in ")


def scontrol_job(job_id: str) -> list[dict]:
    out = subprocess.run(["scontrol", "-o", "show", "job", job_id], capture_output=True,
                         text=True, timeout=30)
    assert out.returncode == 0, out.stderr
    # one line per job of Key=Value fields; a value may hold spaces but no " Key=" (the
    # hostile paths here have none)
    return [dict(field.split("=", 1) for field in re.split(r" (?=[A-Za-z][A-Za-z0-9:/_]*=)",
                                                            line.strip()) if "=" in field)
            for line in out.stdout.splitlines() if line.strip()]


def test_hostile_paths_on_the_real_slurm_cluster_run_nothing_but_the_array(study, tmp_path):
    """A study file and a batch directory whose names hold every shell metacharacter: the
    script sbatch runs does the array and nothing else, and sbatch honours every #SBATCH
    line (the hostile study name itself never gets that far, see above)."""
    partition = slurm.partition()
    hostile_study = Path(f"study {PAYLOAD}.yaml")
    hostile_study.write_text("name: hostile_study-1\n" + STUDY, encoding="utf-8")
    directory = tmp_path / f"runs {PAYLOAD}"
    assert invoke("batch", "plan", hostile_study, "-o", directory).exit_code == 0
    res = invoke("batch", "slurm", directory, "--time", "00:04:00", "--mem", "500M",
                 "--partition", partition, "--throttle", 1)
    assert res.exit_code == 0, res.output
    script = directory / "job.sbatch"
    submitted = subprocess.run(["sbatch", "--parsable", str(script)], capture_output=True,
                               text=True, timeout=60, cwd=tmp_path)
    assert submitted.returncode == 0, submitted.stderr
    job_id = submitted.stdout.strip().split(";")[0]
    slurm.wait_for_job(job_id, SLURM_TIMEOUT)
    jobs = scontrol_job(job_id)  # the controller keeps finished jobs for MinJobAge (300 s)
    # every #SBATCH line honoured (none was cut off by a line the shell or sbatch misread)
    d = str(directory)
    for job in jobs:
        assert job["JobName"] == "sdsm-hostile_study-1"
        assert job["TimeLimit"] == "00:04:00" and job["Partition"] == partition
        assert job["WorkDir"] == d and job["MinMemoryNode"] == "500M"
        # (scontrol shows --output expanded, and reads the %% that stands for a % in the
        # directory as % then %A; the log files below are where they belong)
        assert re.search(f"/logs/{job_id}_[0-9]+\\.out$", job["StdOut"]), job["StdOut"]
    assert sorted(job["ArrayTaskId"] for job in jobs) == ["0", "1"]       # --array=0-1
    assert all(job["JobState"] == "COMPLETED" and job["ExitCode"] == "0:0" for job in jobs)
    # nothing ran but the array: two logs holding only the tasks' own lines, no payload file
    logs = sorted((directory / "logs").iterdir())
    assert [p.name for p in logs] == [f"{job_id}_0.out", f"{job_id}_1.out"]
    for i, log in enumerate(logs):
        lines = log.read_text().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"task {i}: done in "), lines
    assert pwned(tmp_path, Path.cwd()) == [] and not Path("/tmp/PWNED").exists()
    status = invoke("batch", "status", directory)
    assert status.stdout.splitlines()[0].endswith(
        ": 2 tasks: 2 done, 0 running, 0 missing, 0 failed, 0 interrupted, 0 partial")


# --------------------------------------------------------------------------- one bad case
SLACK_STUDY = f"""\
base: {TRAVEL_CASE}
combine: zip
parameters:
  - path: laws.height.max_acceleration
    values: [1.0, 12.0, 1.2]
  - path: laws.height.max_jerk
    values: [100.0, 100.0, 100.0]
  - path: solver.end_time
    values: [8.0, 8.0, 8.0]
  - path: components.hoist.trials
    values: [3, 3, 3]
metrics:
  - {{name: car_max, quantity: bodies.car.lateral.displacement, reduce: max_abs}}
"""
SLACK = ("component hoist: tension falls to -384.758 N at x = 0 (start) at t = 4.1 s: the rope "
         "goes slack and the string model is invalid")
"""Case 1 accelerates the car downward at 12 m/s^2 > g from t = 4 s (max_acceleration)."""


def test_a_case_going_slack_is_recorded_and_the_others_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("slack.yaml").write_text(SLACK_STUDY, encoding="utf-8")
    overrides = ("laws.height.max_acceleration=12.0, laws.height.max_jerk=100.0, "
                 "solver.end_time=8.0, components.hoist.trials=3")
    note = (f"note: case 1 ({overrides}): {SLACK} (found when planning; the case runs up to "
            "there and is recorded as failed)")
    res = invoke("batch", "plan", "slack.yaml", "-o", "arr")
    assert res.exit_code == 0, res.output
    assert res.stderr.splitlines() == [note]
    assert [t["problem"] for t in load_manifest("arr").tasks] == [
        None, {"message": SLACK, "exit_code": 3}, None]

    # sdsm run of that case keeps its result up to the failure; the sweep does the same
    alone = invoke("run", TRAVEL_CASE, *[a for o in overrides.split(", ") for a in ("--set", o)],
                   "-o", "alone.h5", "-q")
    assert alone.exit_code == 3
    kept = "; the result up to t = 4.05 s is kept in {} (complete = false)"
    # a downward acceleration above g is also far outside a lift's (the plausibility warning)
    warning, error = alone.stderr.splitlines()
    assert warning.startswith("warning: ") and "laws.height.max_acceleration: 12 m/s^2" in warning
    assert error == f"error: {SLACK}{kept.format(Path('alone.h5').resolve())}"
    res = invoke("sweep", "slack.yaml", "-o", "out", "-q", "--workers", 2)   # a process pool
    assert res.exit_code == 1
    error = f"{SLACK}{kept.format(Path('out/cases/1.h5').resolve())}"
    assert res.stderr.splitlines() == [note, f"error: case 1: {error} (exit 3)"]
    assert " 3 cases: 2 ran, 0 skipped, 1 failed " in res.stdout
    rows = read_summary_csv("out/summary.csv")
    assert [r["status"] for r in rows] == ["done", "failed", "done"]
    assert rows[1]["exit_code"] == 3 and rows[1]["error"] == error
    assert rows[0]["car_max"] > 0 and rows[2]["car_max"] > 0
    with h5py.File("out/cases/1.h5") as f, h5py.File("alone.h5") as g:
        assert not f.attrs["complete"] and f.attrs["outcome"] == "failed"
        assert f.attrs["time_reached"] == g.attrs["time_reached"] == pytest.approx(4.05)
        assert (f["bodies/car/lateral/displacement"][:]
                == g["bodies/car/lateral/displacement"][:]).all()
    status = invoke("batch", "status", "out").stdout.splitlines()
    assert status[0] == ("out: 3 tasks: 2 done, 0 running, 0 missing, 1 failed, 0 interrupted, "
                         "0 partial")
    res = invoke("batch", "run", "arr", "--index", 1)    # a job array task: the same record
    assert res.exit_code == 3
    assert res.stderr == (f"error: task 1: {SLACK}"
                          f"{kept.format(Path('arr/cases/1.h5').resolve())}\n")


# --------------------------------------------------------------------------- Dask processes
@pytest.fixture
def dask_processes(tmp_path):
    """A `dask scheduler` and a `dask worker`, separate processes on 127.0.0.1 working in
    their own directory; yields (address, the worker's directory). Always killed."""
    pytest.importorskip("distributed")
    workdir = tmp_path / "worker"
    workdir.mkdir()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]),
        DASK_DISTRIBUTED__WORKER__DAEMON="False")
    info = workdir / "scheduler.json"
    procs = []
    try:
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
             "--port", "0", "--no-dashboard", "--scheduler-file", str(info)],
            cwd=workdir, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        deadline = time.monotonic() + 60
        while not info.exists() or not info.read_text().strip():
            assert time.monotonic() < deadline, "the dask scheduler did not start in 60 s"
            assert procs[0].poll() is None, "the dask scheduler ended"
            time.sleep(0.2)
        address = json.loads(info.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--host",
             "127.0.0.1", "--nworkers", "1", "--nthreads", "1", "--no-dashboard"],
            cwd=workdir, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client

        with Client(address, timeout="60s") as client:
            client.wait_for_workers(1, timeout=60)
        yield address, workdir
    finally:
        for proc in reversed(procs):
            proc.kill()
            proc.wait(timeout=30)


def test_dask_workers_in_another_directory_write_where_the_client_asked(study, tmp_path,
                                                                         dask_processes):
    address, workdir = dask_processes
    res = invoke("sweep", study, "--executor", "dask", "--scheduler", address, "-o", "rel",
                 "--quiet")
    assert res.exit_code == 0, res.output
    assert res.stdout.startswith("rel: 2 cases: 2 ran, 0 skipped, 0 failed in ")
    assert sorted(p.name for p in Path("rel/cases").glob("*.h5")) == ["0.h5", "1.h5"]
    assert not (workdir / "rel").exists()
    assert [r["status"] for r in read_summary_csv("rel/summary.csv")] == ["done", "done"]


# --------------------------------------------------------------------------- summary.h5
def test_summary_h5_has_named_dimensions_and_real_units(study):
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    Path("study.yaml").write_text(STUDY.replace(
        "metrics:", "  - path: components.hoist.linear_density\n    values: [2.5]\nmetrics:"))
    assert invoke("sweep", "study.yaml", "-o", "out", "-q").exit_code == 0
    with xr.open_dataset("out/summary.h5", engine="h5netcdf") as root:
        assert dict(root.sizes) == {"index": 2}
        assert list(root["index"].values) == [0, 1]
        assert root["status"].dims == ("index",) and list(root["status"].values) == ["done"] * 2
    with xr.open_dataset("out/summary.h5", engine="h5netcdf", group="parameters") as p:
        assert {k: (v.dims, v.attrs["units"]) for k, v in p.data_vars.items()} == {
            "components.car.mass": (("index",), "kg"),
            "components.hoist.linear_density": (("index",), "kg/m")}
        assert list(p["components.car.mass"].values) == [1500.0, 2500.0]
    with xr.open_dataset("out/summary.h5", engine="h5netcdf", group="metrics") as m:
        assert {k: (v.dims, v.attrs["units"]) for k, v in m.data_vars.items()} == {
            "car_max": (("index",), "m"), "tension_max": (("index",), "N"),
            "f1": (("index",), "Hz")}
        csv_rows = read_summary_csv("out/summary.csv")
        assert list(m["f1"].values) == [r["f1"] for r in csv_rows]
    with h5py.File("out/summary.h5") as f:
        assert not any(k.startswith("phony_dim") for k in f)


# --------------------------------------------------------------------------- stale locks
def dead_pid() -> int:
    proc = subprocess.Popen(["true"])
    proc.wait()
    return proc.pid


def test_a_killed_tasks_stale_lock_is_taken_over_with_a_note(study):
    assert invoke("batch", "plan", study, "-o", "arr").exit_code == 0
    pid, host = dead_pid(), socket.gethostname()
    # the lock file a killed task left behind (its flock went with it)
    owner = json.dumps({"pid": pid, "host": host, "started": "2026-01-01T00:00:00Z"})
    Path("arr/cases/0.lock").write_text(owner)
    res = invoke("batch", "run", "arr", "--index", 0)
    assert res.exit_code == 0 and res.stdout.startswith("task 0: done in ")
    assert res.stderr == (f"note: task 0: took over the stale lock of pid {pid} on {host} since "
                          "2026-01-01T00:00:00Z (no such process: killed?)\n")
    assert not Path("arr/cases/0.lock").exists()
    # its flock kept by a process that inherited the descriptor: status does not call the task
    # running, and the next run takes a new lock
    holder = subprocess.Popen(
        [sys.executable, "-c", "import fcntl, os, sys, time\n"
         "fd = os.open('arr/cases/1.lock', os.O_RDWR | os.O_CREAT)\n"
         "fcntl.flock(fd, fcntl.LOCK_EX)\nos.write(fd, sys.argv[1].encode())\n"
         "print('locked', flush=True)\ntime.sleep(120)", owner], stdout=subprocess.PIPE,
        text=True)
    try:
        assert holder.stdout.readline() == "locked\n"
        status = invoke("batch", "status", "arr").stdout.splitlines()
        assert status[0] == ("arr: 2 tasks: 1 done, 0 running, 1 missing, 0 failed, "
                             "0 interrupted, 0 partial")
        res = invoke("batch", "run", "arr", "--index", 1)
        assert res.exit_code == 0 and res.stdout.startswith("task 1: done in ")
        assert res.stderr == (f"note: task 1: took over the stale lock of pid {pid} on {host} "
                              "since 2026-01-01T00:00:00Z (no such process: killed?)\n")
    finally:
        holder.kill()
        holder.wait(timeout=30)


# --------------------------------------------------------------------------- validate
def test_validate_reports_each_case_of_a_study_and_takes_set(study):
    res = invoke("validate", study, "base.yaml", "--set", "solver.end_time=0.5")
    assert res.exit_code == 0, res.output
    assert res.stdout.splitlines() == ["ok  study.yaml case 0 (components.car.mass=1500.0)",
                                       "ok  study.yaml case 1 (components.car.mass=2500.0)",
                                       "ok  base.yaml"]
    res = invoke("validate", study, "--set", "gravity=0")
    assert res.exit_code == 3
    assert res.stderr.splitlines() == [
        f"error: study.yaml: case {i} (components.car.mass={m}): component hoist: tension falls "
        "to 0 N at x = 0 (start) at t = 0 s: the rope goes slack and the string model is invalid"
        for i, m in ((0, 1500.0), (1, 2500.0))]
    Path("study.yaml").write_text(STUDY.replace("[1500.0, 2500.0]", "[1500.0, -1.0]"))
    res = invoke("validate", study, "base.yaml")
    assert res.exit_code == 2
    assert res.stdout.splitlines() == ["ok  study.yaml case 0 (components.car.mass=1500.0)",
                                       "ok  base.yaml"]
    assert res.stderr.splitlines() == [
        "error: study.yaml: case 1 (components.car.mass=-1.0): base.yaml:23: --set "
        "components.car.mass=-1.0: components.car.mass: must be > 0, got -1.0"]
    Path("study.yaml").write_text("base: nowhere.yaml\n")
    res = invoke("validate", study)
    assert res.exit_code == 2
    assert res.stderr == "error: study.yaml:1: base: no such case file nowhere.yaml\n"


def test_cases_studies_holds_only_studies():
    files = sorted((ROOT / "cases" / "studies").iterdir())
    assert files and all(p.suffix == ".yaml" and is_study_file(p) for p in files), files
    for path in files:
        assert load_study(path).base_path.is_file()


def test_an_edited_manifest_value_with_a_newline_stays_on_one_line(tmp_path, monkeypatch):
    """Found by the fuzz: a format version edited to hold a newline split the message."""
    import json

    from sdsm.batch.manifest import load_manifest
    from sdsm.batch.tasks import ManifestError

    monkeypatch.chdir(tmp_path)
    (tmp_path / "arr").mkdir()
    path = tmp_path / "arr" / "manifest.json"
    path.write_text(json.dumps({"format": "sdsm-batch-manifest", "format_version": "a\nb"}))
    with pytest.raises(ManifestError) as info:
        load_manifest(tmp_path / "arr")
    assert str(info.value) == (f"{path}: manifest format version 'a\\nb', this sdsm reads "
                               "version 1; re-plan the study")
