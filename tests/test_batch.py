"""Sweeps and job arrays: numbers, resumption, failures, manifests, status and gather."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import sdsm
from sdsm.batch.manifest import INDEX_VARIABLES, load_manifest, slurm_script
from sdsm.batch.study import load_study
from sdsm.batch.summary import read_summary_csv
from sdsm.cli.app import app
from sdsm.errors import PhysicsError

ROOT = Path(__file__).resolve().parents[1]
BASE_CASE = ROOT / "cases" / "hanging_short.yaml"
STUDY = """\
base: base.yaml
parameters:
  - path: components.car.mass
    values: [1500.0, 2500.0]
  - path: components.hoist.linear_density
    values: {linspace: [2.0, 3.0, 2]}
metrics:
  - {name: car_max, quantity: bodies.car.lateral.displacement, reduce: max_abs}
  - {name: car_rms, quantity: bodies.car.lateral.displacement, reduce: rms}
  - {name: mid_end, quantity: components.hoist.displacement, at: 0.5, reduce: value_at, time: 0.5}
  - {name: tension_max, quantity: components.hoist.tension, reduce: max}
  - {name: tension_top_min, quantity: components.hoist.tension, at: 0.0, reduce: min}
  - {name: f1, quantity: first_frequency}
"""
METRICS = ["car_max", "car_rms", "mid_end", "tension_max", "tension_top_min", "f1"]


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture(autouse=True)
def _no_array_environment(monkeypatch):
    for name, _ in INDEX_VARIABLES:
        monkeypatch.delenv(name, raising=False)


@pytest.fixture
def study(tmp_path, monkeypatch) -> Path:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "base.yaml").write_text(BASE_CASE.read_text(encoding="utf-8"), encoding="utf-8")
    path = tmp_path / "study.yaml"
    path.write_text(STUDY, encoding="utf-8")
    return Path("study.yaml")


def last_line(res) -> str:
    return res.stdout.strip().splitlines()[-1]


def expected_metrics(overrides) -> dict:
    """The metrics computed independently: run the case in memory with the API."""
    doc = sdsm.load_case("base.yaml", overrides)
    model = sdsm.build(doc)
    result = sdsm.run(model)
    car = result.bodies()["car"]["lateral"]["displacement"]
    xi = np.linspace(0.0, 1.0, doc.case.output.grid_points)
    fields = result.fields(xi)["hoist"]
    mid = np.array([np.interp(0.5, xi, row) for row in fields["displacement"]])
    return {
        "car_max": float(np.max(np.abs(car))),
        "car_rms": float(np.sqrt(np.mean(car * car))),
        "mid_end": float(np.interp(0.5, result.time, mid)),
        "tension_max": float(np.max(fields["tension"])),
        "tension_top_min": float(np.min(fields["tension"][:, 0])),
        "f1": float(sdsm.modes(model).frequency[0]),
    }


def test_sweep_two_workers_numbers_and_provenance(study):
    res = invoke("sweep", study, "--workers", 2, "-o", "out")
    assert res.exit_code == 0, res.output
    assert last_line(res).startswith("out: 4 cases: 4 ran, 0 skipped, 0 failed in ")
    assert last_line(res).endswith("; summary out/summary.csv")
    rows = read_summary_csv("out/summary.csv")
    assert [r["index"] for r in rows] == [0, 1, 2, 3]
    assert [(r["components.car.mass"], r["components.hoist.linear_density"]) for r in rows] == [
        (1500.0, 2.0), (1500.0, 3.0), (2500.0, 2.0), (2500.0, 3.0)]
    assert all(r["status"] == "done" and r["exit_code"] == 0 for r in rows)
    want = expected_metrics(["components.car.mass=2500.0",
                             "components.hoist.linear_density=2.0"])
    assert {k: rows[2][k] for k in METRICS} == want  # exactly: same code, lossless files
    assert rows[2]["tension_top_min"] == pytest.approx((2500 + 2.0 * 60) * 9.81, rel=1e-12)
    with h5py.File("out/summary.h5") as f:
        assert list(f["index"][:]) == [0, 1, 2, 3]
        assert [f["metrics"][k][2] for k in METRICS] == [want[k] for k in METRICS]
        assert list(f["parameters/components.car.mass"][:]) == [1500.0, 1500.0, 2500.0, 2500.0]
        assert f.attrs["study_text"] == STUDY
    with h5py.File("out/cases/3.h5") as f:
        assert f.attrs["complete"]
        assert f.attrs["study_text"] == STUDY
        assert f.attrs["task_index"] == 3
        assert json.loads(f.attrs["overrides"]) == ["components.car.mass=2500.0",
                                                    "components.hoist.linear_density=3.0"]
        assert f.attrs["study_sha256"] == load_study(study).sha256
        assert f["modes"].attrs["time"] == 0.0


def test_sweep_resumes_and_reruns_only_what_is_not_done(study):
    assert invoke("sweep", study, "-o", "out").exit_code == 0
    before = Path("out/summary.csv").read_text()
    res = invoke("sweep", study, "-o", "out")
    assert res.exit_code == 0 and " 4 cases: 0 ran, 4 skipped, 0 failed " in last_line(res)
    Path("out/cases/1.h5").unlink()
    Path("out/cases/2.h5").write_bytes(b"not an HDF5 file")          # a foreign/partial file
    res = invoke("sweep", study, "-o", "out")
    assert res.exit_code == 0 and " 4 cases: 2 ran, 2 skipped, 0 failed " in last_line(res)
    assert Path("out/summary.csv").read_text() == before


def test_failed_case_is_recorded_and_the_others_go_on(study, monkeypatch):
    import sdsm.solve.integrate

    real_run = sdsm.solve.integrate.run
    calls = []

    def run(model, **kwargs):  # the second case (index 1) fails during the run
        calls.append(1)
        if len(calls) == 2:
            raise PhysicsError("slack rope: tension of hoist <= 0 at t = 0.25 s", time=0.25)
        return real_run(model, **kwargs)

    monkeypatch.setattr(sdsm.solve.integrate, "run", run)
    res = invoke("sweep", study, "-o", "out")
    assert res.exit_code == 1
    assert res.stderr.splitlines() == [
        "error: case 1: slack rope: tension of hoist <= 0 at t = 0.25 s (exit 3)"]
    assert " 4 cases: 3 ran, 0 skipped, 1 failed " in last_line(res)
    record = json.loads(Path("out/cases/1.error.json").read_text())
    assert record["message"] == "slack rope: tension of hoist <= 0 at t = 0.25 s"
    assert record["exit_code"] == 3 and record["index"] == 1
    rows = read_summary_csv("out/summary.csv")
    assert [r["status"] for r in rows] == ["done", "failed", "done", "done"]
    assert rows[1]["exit_code"] == 3 and rows[1]["car_max"] == ""
    assert rows[1]["error"] == record["message"]
    res = invoke("batch", "status", "out")
    assert res.stdout.splitlines()[0] == (
        "out: 4 tasks: 3 done, 0 running, 0 missing, 1 failed, 0 interrupted, 0 partial")
    assert "  1: slack rope: tension of hoist <= 0 at t = 0.25 s" in res.stdout.splitlines()
    # a rerun retries the failed case only; it now succeeds and its error record goes
    monkeypatch.setattr(sdsm.solve.integrate, "run", real_run)
    res = invoke("sweep", study, "-o", "out")
    assert res.exit_code == 0 and " 4 cases: 1 ran, 3 skipped, 0 failed " in last_line(res)
    assert not Path("out/cases/1.error.json").exists()


def test_job_array_run_by_environment_index_then_gather(study, monkeypatch):
    res = invoke("batch", "plan", study, "-o", "arr")
    assert res.exit_code == 0 and res.stdout == "arr/manifest.json: 4 tasks of study study\n"
    manifest = json.loads(Path("arr/manifest.json").read_text())
    assert manifest["sdsm_version"] == sdsm.__version__
    assert manifest["study"]["sha256"] == load_study(study).sha256
    assert [t["overrides"] for t in manifest["tasks"]][1] == [
        "components.car.mass=1500.0", "components.hoist.linear_density=3.0"]
    assert not list(Path("arr/cases").iterdir())
    assert invoke("batch", "run", "arr", "--index", 0).exit_code == 0
    for name, value in (("SLURM_ARRAY_TASK_ID", "1"), ("LSB_JOBINDEX", "3")):  # LSF: 1-based
        monkeypatch.setenv(name, value)
        res = invoke("batch", "run", "arr")
        assert res.exit_code == 0, res.output
        monkeypatch.delenv(name)
    res = invoke("batch", "status", "arr")
    assert res.stdout.splitlines()[:6] == [
        "arr: 4 tasks: 3 done, 0 running, 1 missing, 0 failed, 0 interrupted, 0 partial",
        "done:        0-2", "running:     -", "missing:     3", "failed:      -",
        "interrupted: -"]
    monkeypatch.setenv("SGE_TASK_ID", "4")                     # SGE: 1-based
    assert invoke("batch", "run", "arr").stdout.startswith("task 3: done in ")
    monkeypatch.delenv("SGE_TASK_ID")
    assert invoke("batch", "run", "arr", "--index", 1, "--chunk", 2).stdout.splitlines() == [
        "task 2: skipped (already done)", "task 3: skipped (already done)"]
    res = invoke("batch", "gather", "arr")
    assert res.exit_code == 0 and res.stdout == "arr/summary.csv: 4 rows, 4 done, 0 failed\n"
    assert invoke("sweep", study, "-o", "local").exit_code == 0
    strip = lambda rows: [{k: v for k, v in r.items()} for r in rows]  # noqa: E731
    assert strip(read_summary_csv("arr/summary.csv")) == strip(read_summary_csv(
        "local/summary.csv"))


def one_error(res, code: int) -> str:
    assert res.exit_code == code, (res.exit_code, res.output)
    lines = res.stderr.splitlines()
    assert len(lines) == 1, res.stderr
    return lines[0]


def test_index_outside_the_manifest_and_missing_index(study):
    assert invoke("batch", "plan", study, "-o", "arr").exit_code == 0
    assert one_error(invoke("batch", "run", "arr", "--index", 4), 2) == (
        "error: index 4 (from --index) outside the manifest arr/manifest.json: 4 tasks, "
        "indices 0-3")
    assert one_error(invoke("batch", "run", "arr", "--index", 2, "--chunk", 2), 2) == (
        "error: index 2 (from --index) outside the manifest arr/manifest.json: 4 tasks in 2 "
        "chunks of 2, indices 0-1")
    assert one_error(invoke("batch", "run", "arr"), 2) == (
        "error: no task index: give --index I or run inside an array job (none of "
        "SLURM_ARRAY_TASK_ID, PBS_ARRAYID, PBS_ARRAY_INDEX, LSB_JOBINDEX, SGE_TASK_ID is set)")
    assert one_error(invoke("batch", "run", "nowhere", "--index", 0), 2) == (
        "error: nowhere: no such batch directory (create it with sdsm batch plan STUDY.yaml "
        "-o DIR)")


def test_manifest_of_another_study_or_version(study):
    assert invoke("batch", "plan", study, "-o", "arr").exit_code == 0
    old = load_study(study).sha256
    Path(study).write_text(STUDY.replace("2500.0", "3000.0"), encoding="utf-8")
    new = load_study(study).sha256
    assert one_error(invoke("batch", "run", "arr", "--index", 0), 2) == (
        f"error: arr/manifest.json: manifest of another study: planned from "
        f"{Path(study).absolute()} with sha256 {old[:12]}, the file now has sha256 {new[:12]}; "
        f"re-plan with sdsm batch plan {Path(study).absolute()} -o arr")
    assert invoke("batch", "plan", study, "-o", "arr").exit_code == 0   # re-planning fixes it
    data = json.loads(Path("arr/manifest.json").read_text())
    data["sdsm_version"] = "0.0.1"
    Path("arr/manifest.json").write_text(json.dumps(data))
    assert one_error(invoke("batch", "gather", "arr"), 2) == (
        f"error: arr/manifest.json: planned with sdsm 0.0.1, this is sdsm {sdsm.__version__}; "
        "re-plan with sdsm batch plan (results of different versions are not mixed)")
    other = Path("other.yaml")
    other.write_text(STUDY, encoding="utf-8")
    assert one_error(invoke("batch", "plan", other, "-o", "arr"), 2) == (
        f"error: arr/manifest.json: manifest of another study ({Path(study).absolute()}); plan "
        "other.yaml into another directory")


def test_gather_with_missing_or_partial_outputs_writes_nothing(study):
    assert invoke("batch", "plan", study, "-o", "arr").exit_code == 0
    assert invoke("batch", "run", "arr", "--index", 0).exit_code == 0
    assert one_error(invoke("batch", "gather", "arr"), 1) == (
        "error: arr: incomplete, 3 missing (1-3) of 4 tasks; nothing gathered (run them with "
        "sdsm batch run, or rerun sdsm sweep; running tasks are still in progress)")
    assert not Path("arr/summary.csv").exists() and not Path("arr/summary.h5").exists()
    for i in (1, 2):
        assert invoke("batch", "run", "arr", "--index", i).exit_code == 0
    with h5py.File("arr/cases/3.h5", "w") as f:                 # written but never completed
        f.attrs["case_sha256"] = "x"
    assert one_error(invoke("batch", "gather", "arr"), 1) == (
        "error: arr: incomplete, 1 partial (3: incomplete (no complete attribute)) of 4 tasks; "
        "nothing gathered (run them with sdsm batch run, or rerun sdsm sweep; running tasks are "
        "still in progress)")
    assert "partial:     3" in invoke("batch", "status", "arr").stdout.splitlines()
    assert not Path("arr/summary.csv").exists()


def test_invalid_study_plans_nothing(study):
    Path(study).write_text(STUDY.replace("[1500.0, 2500.0]", "[1500.0, -1.0]"), encoding="utf-8")
    res = invoke("batch", "plan", study, "-o", "arr")
    assert res.exit_code == 2
    assert res.stderr.splitlines() == [
        "error: case 2 (components.car.mass=-1.0, components.hoist.linear_density=2.0): "
        "base.yaml:23: --set components.car.mass=-1.0: components.car.mass: must be > 0, got -1.0",
        "error: case 3 (components.car.mass=-1.0, components.hoist.linear_density=3.0): "
        "base.yaml:23: --set components.car.mass=-1.0: components.car.mass: must be > 0, got -1.0",
    ]
    assert not Path("arr").exists()
    res = invoke("sweep", study, "-o", "out")
    assert res.exit_code == 2 and not Path("out").exists()


def test_slurm_script(study):
    assert invoke("batch", "plan", study, "-o", "arr").exit_code == 0
    res = invoke("batch", "slurm", "arr", "--throttle", 2, "--time", "00:10:00", "--mem", "1G",
                 "--partition", "debug")
    assert res.exit_code == 0 and res.stdout == "arr/job.sbatch\n"
    text = Path("arr/job.sbatch").read_text()
    directives = [line for line in text.splitlines() if line.startswith("#SBATCH")]
    assert directives[:5] == ["#SBATCH --job-name=sdsm-study", "#SBATCH --array=0-3%2",
                              "#SBATCH --time=00:10:00", "#SBATCH --mem=1G", "#SBATCH --ntasks=1"]
    assert "#SBATCH --partition=debug" in directives
    assert text.splitlines()[-1].endswith(f"-m sdsm.cli.app batch run {Path('arr').absolute()}")
    assert Path("arr/logs").is_dir()
    manifest = load_manifest("arr")
    assert "#SBATCH --array=0-1\n" in slurm_script(manifest, chunk=3)
    assert one_error(invoke("batch", "slurm", "arr", "--time", "ten"), 2) == (
        "error: --time ten: expected HH:MM:SS (or D-HH:MM:SS)")


def test_summary_csv_columns(study):
    assert invoke("sweep", study, "-o", "out").exit_code == 0
    with open("out/summary.csv", newline="") as f:
        header = next(csv.reader(f))
    assert header == ["index", "status", "components.car.mass",
                      "components.hoist.linear_density", *METRICS, "exit_code", "error"]


@pytest.mark.parametrize("name, value, index", [
    ("SLURM_ARRAY_TASK_ID", "2", 2), ("PBS_ARRAYID", "2", 2), ("PBS_ARRAY_INDEX", "2", 2),
    ("LSB_JOBINDEX", "3", 2), ("SGE_TASK_ID", "3", 2), ("SGE_TASK_ID", "undefined", None),
])
def test_index_from_the_array_environment(monkeypatch, name, value, index):
    from sdsm.batch.manifest import env_index

    monkeypatch.setenv(name, value)
    assert env_index() == (None if index is None else (index, name))


def test_modal_time_outside_the_run_is_reported_per_case(study):
    Path(study).write_text(STUDY.replace("quantity: first_frequency}",
                                         "quantity: first_frequency, time: 5.0}"))
    res = invoke("batch", "plan", study, "-o", "arr")
    assert res.exit_code == 2
    assert res.stderr.splitlines()[0] == (
        "error: case 0 (components.car.mass=1500.0, components.hoist.linear_density=2.0): "
        "first_frequency time 5 s is outside the run [0, 1] s")
    assert len(res.stderr.splitlines()) == 4
