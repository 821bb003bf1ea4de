"""Reliability in-process: stop requests and checkpoints, resumed runs against uninterrupted
ones, partial results of failed runs, integrity checks and bitwise reproducibility."""
from __future__ import annotations

import hashlib

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import sdsm
from sdsm.cli.app import app
from sdsm.errors import CaseError, Interrupted, OutputError, PhysicsError
from sdsm.output.integrity import check_file
from sdsm.output import checkpoint
from sdsm.solve import stop

from h5compare import RESUME_COUNTS, assert_same_datasets
from helpers import TRAVEL_ROPE
from poison import poison_alpha_loads_after, poison_rhs_after

TRAVEL = TRAVEL_ROPE.format(
    solver="solver: {end_time: 1.5, output_step: 0.02, method: DOP853, rtol: 1.0e-8, atol: 1.0e-10}")
METHODS = {"DOP853": ["solver.end_time=1.0"], "Radau": ["solver.end_time=0.5"],
           "generalized_alpha": ["solver.max_step=0.005"]}
# resumed vs uninterrupted, relative to the largest |z|: explicit Runge-Kutta and
# generalized-alpha continue exactly; implicit methods restart their step-size and Newton
# history, so they agree to the solver tolerance (rtol 1e-8: measured 1e-9 .. 4e-8)
RESUME_TOLERANCE = {"DOP853": 0.0, "generalized_alpha": 0.0, "Radau": 1e-6}
# stop() is asked before every step of an OdeSolver and between chunks of steps (128 for this
# model's size, sdsm.solve.batched) of generalized-alpha: 300 steps here
STOP_AFTER = {"DOP853": 30, "Radau": 30, "generalized_alpha": 1}


def _doc(*overrides):
    return sdsm.case_from_text(TRAVEL, overrides=list(overrides))


def _stop_after(n):
    calls = [0]

    def ask():
        calls[0] += 1
        return calls[0] > n

    return ask


@pytest.mark.parametrize("method", list(METHODS))
def test_stopped_run_resumes_to_the_uninterrupted_result(method):
    model = sdsm.build(_doc(f"solver.method={method}", *METHODS[method]))
    reference = sdsm.run(model)
    with pytest.raises(Interrupted) as info:
        sdsm.run(model, stop=_stop_after(STOP_AFTER[method]))
    exc = info.value
    assert exc.exit_code == 75
    end = model.meta.solver.end_time
    assert str(exc).startswith("interrupted (request) at t = ") and f"of {end:g} s" in str(exc)
    partial, ckpt = exc.partial, exc.checkpoint
    assert 0.0 < ckpt.time < end and partial.stats["outcome"] == "interrupted"
    assert partial.time.size == ckpt.next_index and partial.time[-1] <= ckpt.time
    np.testing.assert_array_equal(partial.z, reference.z[:partial.time.size])  # same steps
    resumed = sdsm.run(model, resume_from=ckpt)
    assert resumed.stats["outcome"] == "completed" and resumed.time.size == reference.time.size
    scale = np.abs(reference.z).max()
    difference = np.abs(resumed.z - reference.z).max() / scale
    assert difference <= RESUME_TOLERANCE[method], difference
    assert np.abs(resumed.zdot - reference.zdot).max() <= RESUME_TOLERANCE[method] * np.abs(
        reference.zdot).max()


def test_run_case_interrupted_by_a_request_writes_checkpoint_and_partial_then_resumes(tmp_path):
    doc = _doc()
    out = tmp_path / "travel.h5"

    def progress(t):  # what SIGTERM does in an armed run
        if t > 1.0:
            stop.request()

    with pytest.raises(Interrupted) as info:
        sdsm.run_case(doc, out, progress=progress)
    ckpt_path = checkpoint.path_for(out)
    assert ckpt_path.name == "travel.h5.ckpt" and ckpt_path.exists()
    assert f"checkpoint {ckpt_path}, partial result {out} (complete = false)" in str(info.value)
    with h5py.File(out, "r") as f:
        assert not f.attrs["complete"] and f.attrs["outcome"] == "interrupted"
        assert f.attrs["status"] == 75 and 1.0 <= f.attrs["time_reached"] < 1.1
        assert f["time"][-1] == f.attrs["time_reached"]
    verdict = check_file(out)
    assert verdict.status == "incomplete" and verdict.detail.startswith("interrupted, output to")
    written, result = sdsm.run_case(doc, out, resume=True)
    assert not ckpt_path.exists() and check_file(out).ok
    fresh, _ = sdsm.run_case(doc, tmp_path / "fresh.h5")
    # DOP853 continues exactly; the resumed run made one more evaluation (at its restart)
    assert assert_same_datasets(written, fresh, ignore=RESUME_COUNTS) == 26


def test_resume_refuses_a_checkpoint_of_another_case_or_version(tmp_path):
    doc = _doc()
    out = tmp_path / "travel.h5"
    with pytest.raises(CaseError, match="no checkpoint to resume from"):
        sdsm.run_case(doc, out, resume=True)
    with pytest.raises(Interrupted):
        sdsm.run_case(doc, out, progress=lambda t: stop.request())
    other = _doc("components.car.mass=900")
    with pytest.raises(CaseError) as err:
        sdsm.run_case(other, out, resume=True)
    assert str(err.value) == (
        f"{checkpoint.path_for(out)}: the checkpoint belongs to another case text (case_sha256 "
        f"{doc.sha256[:12]}, this case {other.sha256[:12]}); start again with --force (without "
        "--resume)")
    with h5py.File(checkpoint.path_for(out), "a") as f:
        f.attrs["sdsm_version"] = "0.0.1"
    with pytest.raises(CaseError, match=r"written by sdsm 0\.0\.1, this is sdsm "):
        sdsm.run_case(doc, out, resume=True)
    # a run without --resume is refused while the checkpoint is there; --force starts again
    # and removes the stale checkpoint
    with pytest.raises(OutputError) as err:
        sdsm.run_case(doc, out)
    assert str(err.value) == (
        f"{checkpoint.path_for(out)}: a checkpoint of an interrupted run is there; continue it "
        "with --resume, or give --force to start again (the checkpoint is replaced by the new "
        "run's)")
    sdsm.run_case(doc, out, force=True)
    assert check_file(out).ok and not checkpoint.path_for(out).exists()


# --------------------------------------------------------------------------- numerical failure
SLACK = TRAVEL.replace("max_acceleration: 1, max_jerk: 2", "max_acceleration: 12, max_jerk: 20"
                       ).replace("max_speed: 2", "max_speed: 10")


def test_rope_going_slack_later_keeps_the_result_up_to_then(tmp_path):
    """g is passed at t = 0.2 + 9.81 / 20 s = 0.69 s during the jerk ramp: the output up to the
    last output time before is kept, equal to a run that ends there."""
    doc = sdsm.case_from_text(SLACK)
    out = tmp_path / "slack.h5"
    with pytest.raises(PhysicsError) as err:
        sdsm.run_case(doc, out)
    exc = err.value
    assert exc.component == "rope" and 0.69 < exc.time < 0.71
    assert str(exc).startswith("component rope: tension falls to")
    assert "the rope goes slack" in str(exc)
    assert str(exc).endswith(f"; the result up to t = 0.68 s is kept in {out} (complete = false)")
    with h5py.File(out, "r") as f:
        assert not f.attrs["complete"] and f.attrs["outcome"] == "failed"
        assert f.attrs["status"] == 3 and f.attrs["time_reached"] == pytest.approx(0.68)
        assert f.attrs["message"].startswith("component rope: tension falls to")
        kept = f["bodies/car/lateral/displacement"][()]
    short = sdsm.run(sdsm.build(sdsm.case_from_text(SLACK, overrides=["solver.end_time=0.68"])))
    np.testing.assert_allclose(kept, short.bodies()["car"]["lateral"]["displacement"],
                               rtol=0, atol=1e-15)
    assert check_file(out).status == "incomplete"


def test_integrator_failure_keeps_the_result_up_to_the_failure(tmp_path, monkeypatch):
    """A right-hand side that turns NaN after t = 1.3 s (standing in for a blow-up): DOP853
    rejects every step there and fails; every output time before is kept."""
    poison_rhs_after(monkeypatch, 1.3)
    out = tmp_path / "nan.h5"
    with pytest.raises(PhysicsError) as err:
        sdsm.run_case(_doc(), out)
    assert 1.29 < err.value.time < 1.31
    assert str(err.value).startswith("integrator DOP853 failed at t = 1.3 s: Required step size")
    with h5py.File(out, "r") as f:
        assert f.attrs["outcome"] == "failed" and not f.attrs["complete"]
        assert f.attrs["time_reached"] == pytest.approx(1.28)
        assert np.all(np.isfinite(f["components/rope/q"][()]))
        assert f.attrs["message"] == str(err.value).split("; the result up to")[0]


def test_non_finite_state_keeps_the_result_up_to_the_failure(tmp_path, monkeypatch):
    """Generalized-alpha with a load that turns NaN after t = 1.3 s: the state is non-finite at
    the next output time, which the message names; the outputs before are kept."""
    poison_alpha_loads_after(monkeypatch, 1.3)
    out = tmp_path / "nan.h5"
    with pytest.raises(PhysicsError) as err:
        sdsm.run_case(_doc("solver.method=generalized_alpha"), out)
    assert err.value.time == pytest.approx(1.32)
    assert str(err.value).startswith("state became non-finite at t = 1.32 s (generalized_alpha)")
    with h5py.File(out, "r") as f:
        assert f.attrs["outcome"] == "failed" and f.attrs["status"] == 3
        assert f["time"][-1] == pytest.approx(1.3) and f["time"].shape == (66,)
        assert np.all(np.isfinite(f["bodies/car/lateral/displacement"][()]))


# --------------------------------------------------------------------------- integrity
@pytest.fixture(scope="module")
def result_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("integrity")
    path, _ = sdsm.run_case(_doc("solver.end_time=0.5"), d / "good.h5")
    return path


def _copy(src, dst):
    dst.write_bytes(src.read_bytes())
    return dst


def test_check_reports_each_kind_of_file(result_file, tmp_path):
    good = result_file
    truncated = _copy(good, tmp_path / "truncated.h5")
    with open(truncated, "r+b") as f:
        f.truncate(good.stat().st_size // 2)
    corrupt = _copy(good, tmp_path / "corrupt.h5")
    with h5py.File(corrupt, "a") as f:
        f.attrs["case_text"] = f.attrs["case_text"].replace("mass: 800", "mass: 801")
    short = _copy(good, tmp_path / "short.h5")
    with h5py.File(short, "a") as f:
        rows = f["bodies/car/lateral/velocity"][:-3]
        del f["bodies/car/lateral/velocity"]
        f["bodies/car/lateral/velocity"] = rows
        f["bodies/car/lateral/velocity"].dims[0].label = "time"
    unflagged = _copy(good, tmp_path / "unflagged.h5")
    with h5py.File(unflagged, "a") as f:
        del f.attrs["complete"]
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["time"] = np.arange(3.0)
    (tmp_path / "text.h5").write_text("time,x\n0,1\n", encoding="utf-8")
    (tmp_path / "empty.h5").write_bytes(b"")
    expected = {
        good: ("ok", "sdsm 0.1.0, case travel, 26 output times to t = 0.5 s"),
        truncated: ("truncated", "cannot be read to its end ("),
        corrupt: ("corrupt", "is not the hash of the stored case_text"),
        short: ("truncated", "/bodies/car/lateral/velocity has 23 rows, /time has 26"),
        unflagged: ("incomplete", "no complete attribute (the writer did not finish)"),
        foreign: ("foreign", "HDF5, but not an sdsm result"),
        tmp_path / "text.h5": ("foreign", "not an HDF5 file"),
        tmp_path / "empty.h5": ("truncated", "empty file (0 bytes)"),
        tmp_path / "none.h5": ("missing", "no such file"),
    }
    for path, (status, fragment) in expected.items():
        verdict = check_file(path)
        assert verdict.status == status and fragment in verdict.detail, (path, verdict)
    res = CliRunner().invoke(app, ["check"] + [str(p) for p in expected])
    assert res.exit_code == 1
    lines = res.stdout.splitlines()
    assert len(lines) == len(expected)
    assert lines[0] == f"ok          {good}: sdsm 0.1.0, case travel, 26 output times to t = 0.5 s"
    assert [line.split()[0] for line in lines] == [s for s, _ in expected.values()]
    assert res.stderr.strip() == "error: 8 of 9 files are not complete, valid sdsm results"
    res = CliRunner().invoke(app, ["check", str(good)])
    assert res.exit_code == 0 and res.stderr == ""


def test_every_written_file_carries_the_hash_of_its_case_text(result_file):
    with h5py.File(result_file, "r") as f:
        text = f.attrs["case_text"]
        assert f.attrs["case_sha256"] == hashlib.sha256(text.encode("utf-8")).hexdigest()
        assert list(f.attrs)[-1] == "complete" and f.attrs["outcome"] == "completed"


# --------------------------------------------------------------------------- reproducibility
@pytest.mark.parametrize("method", ["DOP853", "BDF"])
def test_two_runs_of_a_case_give_bitwise_identical_datasets(tmp_path, method):
    doc = _doc(f"solver.method={method}", "solver.end_time=0.4")
    first, _ = sdsm.run_case(doc, tmp_path / "a.h5")
    second, _ = sdsm.run_case(doc, tmp_path / "b.h5")
    assert assert_same_datasets(first, second) == 26  # time (+ links), the rope with its results, the car
