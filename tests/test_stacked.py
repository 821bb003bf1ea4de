"""Stacked generalized-alpha (sdsm.solve.stacked, the stacked implementation of the integrator
contract driven by the run's loop): a group of cases of one structure integrated together gives
every case's own run to round-off, a failing case (length reaching zero, non-finite state,
singular step matrix) leaves the group with its own message and partial result while the others
finish, a stopped group continues from its checkpoints as a group, and `sdsm sweep` (in process,
on the pool, on Dask) and `sdsm batch run --chunk` stack the generalized_alpha cases of a study
and write every case's complete file."""
from pathlib import Path

import h5py
import numpy as np
import pytest

import sdsm.api as api
from sdsm.errors import PhysicsError
from sdsm.solve import stacked
from sdsm.solve.integrate import initial_state, output_times, run_group

CASES = Path(__file__).resolve().parents[1] / "cases"
GA = 'solver.method="generalized_alpha"'


def _models(name, variants, *common):
    return [api.build(api.load_case(CASES / name, overrides=(GA,) + common + tuple(v)))
            for v in variants]


def _rel(a, b):
    return float(np.abs(a - b).max() / np.abs(b).max())


HANGING = [("components.car.mass=1500.0", "components.hoist.linear_density=2.0"),
           ("components.car.mass=2500.0", "components.hoist.linear_density=2.0"),
           ("components.car.mass=1800.0", "components.hoist.linear_density=3.0"),
           ("components.car.mass=2200.0", "components.hoist.linear_density=2.6",
            "components.guide.stiffness=3.0e4")]


@pytest.mark.parametrize("name, variants, common", [
    ("hanging_short.yaml", HANGING, ()),
    # a lengthening rope (time-varying matrices, 15 coordinates), 3 s of the trip
    ("travel_lateral.yaml", [("components.car.mass=1500.0",), ("components.car.mass=2500.0",),
                             # its hoist is a set of 6 ropes: 3.0 kg/m in all
                             ("components.hoist.rope_set.linear_density_per_rope=0.5",)],
     ("solver.end_time=3.0",)),
])
def test_stacked_equals_case_by_case(name, variants, common, monkeypatch):
    """Against each case run alone by the reference implementation (step by step, one LU
    solve a step, as the stacked group solves): coordinates to 1e-12 relative; velocities to
    1e-11: the high string modes amplify round-off, so that the case-by-case implementations
    themselves (stepwise and the textbook scheme of tests/alpha_reference.py) differ by up to
    5e-12 in ``z'`` here (the batched variant's explicit inverses, up to 4e-9)."""
    from alpha_reference import integrate
    from sdsm.solve import batched

    monkeypatch.setattr(batched, "preferred", lambda model, load=None: False)

    models = _models(name, variants, *common)
    group = run_group(models)
    for model, got in zip(models, group):
        alone = api.run(model)
        assert got.time.shape == alone.time.shape
        # the round-off spread of the case-by-case paths: the reference integrator against the
        # shipped one (the lengthening rope's stiff high modes amplify round-off to 1e-11)
        ref_z, ref_zd, _ = integrate(model.matrices, alone.time, alone.z[0], alone.zdot[0],
                                     0.9)
        spread = max(_rel(ref_z, alone.z), _rel(ref_zd, alone.zdot))
        assert _rel(got.z, alone.z) < max(1e-12, 3 * spread)
        assert _rel(got.zdot, alone.zdot) < max(1e-11, 3 * spread)
        assert got.stats["stacked"] == len(models)
        for key in ("steps", "nfev", "nlu", "message", "outcome", "status", "method"):
            assert got.stats[key] == alone.stats[key]


def test_signature_tells_structures_apart():
    a, b = _models("hanging_short.yaml", HANGING[:2])
    times = output_times(0.0, 1.0, 0.02)
    settings = a.meta.solver
    assert stacked.signature(a, settings, times) == stacked.signature(b, settings, times)
    (c,) = _models("hanging_short.yaml", [("components.hoist.trials=5",)])
    assert stacked.signature(c, settings, times) != stacked.signature(a, settings, times)
    assert stacked.signature(a, settings, times[:-1]) != stacked.signature(a, settings, times)
    (d,) = _models("hanging_short.yaml", [("solver.output_step=0.025",)])
    with pytest.raises(ValueError, match="not of the group's structure"):
        run_group([a, d])


def test_length_reaching_zero_in_a_group():
    """One case of the group whose rope length reaches zero at 8.82 s (an upward trip of 20 m
    from the 10 m landing): its error and partial result as its own run gives them; the other
    cases finish and equal their own runs (to round-off: this lengthening rope's paths differ
    among themselves by about 1e-11, see test_stacked_equals_case_by_case)."""
    variants = [("components.car.mass=1500.0",), ("laws.height.distance=20.0",),
                ("components.car.mass=2500.0",)]
    models = _models("travel_lateral.yaml", variants, "solver.end_time=10.0")
    group = run_group(models)
    with pytest.raises(PhysicsError) as alone:
        api.run(models[1])
    failed = group[1]
    assert isinstance(failed, PhysicsError)
    assert str(failed) == str(alone.value)
    assert "length reaches" in str(failed) and "t = 8.82 s" in str(failed)
    assert failed.component == alone.value.component == "hoist"
    part, ref = failed.partial, alone.value.partial
    assert part.time[-1] == ref.time[-1] == pytest.approx(8.8)
    assert part.stats["outcome"] == "failed" and part.stats["stacked"] == 3
    assert _rel(part.z, ref.z) < 1e-10
    for i in (0, 2):
        assert group[i].time[-1] == 10.0
        alone_i = api.run(models[i])
        assert _rel(group[i].z, alone_i.z) < 1e-10


def _stopped_at(models, k):
    """The group's checkpoints of ``models`` stopped before output ``k``."""
    asked = []

    def stop():
        asked.append(1)
        return len(asked) >= k

    return [got.checkpoint for got in run_group(models, stop=stop)]


def test_non_finite_case_is_masked():
    """A case whose state turns non-finite (here: resumed from a checkpoint whose state holds
    an inf) leaves the group at the next output with the message of a single run, its partial
    result up to the last finite output; the others finish and equal their uninterrupted
    runs to 1e-12 relative."""
    import dataclasses

    models = _models("hanging_short.yaml", HANGING[:3])
    ckpts = _stopped_at(models, 6)
    assert {c.next_index for c in ckpts} == {6}
    state = ckpts[1].state.copy()
    state[0] = np.inf
    ckpts[1] = dataclasses.replace(ckpts[1], state=state)
    group = run_group(models, resume_from=ckpts)
    error = group[1]
    assert isinstance(error, PhysicsError)
    assert str(error).startswith("state became non-finite at t = 0.12 s (generalized_alpha)")
    assert error.partial.stats["outcome"] == "failed"
    assert error.partial.time.size == 6 and np.all(np.isfinite(error.partial.z))
    for i in (0, 2):
        alone = api.run(models[i])
        assert _rel(group[i].z, alone.z) < 1e-12
        assert group[i].stats["steps"] == alone.stats["steps"]


def test_singular_step_matrix_in_a_group(monkeypatch):
    """A case whose step matrix is singular fails with its own message and time; the others
    are those of a group without it, to 1e-12 relative."""
    models = _models("hanging_short.yaml", HANGING[:3])
    clean = run_group([models[0], models[2]])
    kernel = models[1].kernel
    real = kernel.step_matrices

    def singular(C, wm, wg, wk):  # every step matrix of case 1 from its 0.5 s on: zero
        A = real(C, wm, wg, wk)
        A[C.shape[0] // 2:] = 0.0
        return A

    monkeypatch.setattr(kernel, "step_matrices", singular)
    group = run_group(models)
    error = group[1]
    assert isinstance(error, PhysicsError)
    assert "generalized_alpha: singular iteration matrix at t = " in str(error)
    assert 0.0 < error.time < 1.0 and error.partial.time[-1] <= error.time
    for got, ref in zip((group[0], group[2]), clean):
        assert _rel(got.z, ref.z) < 1e-12 and got.stats["outcome"] == "completed"


def test_stop_interrupts_every_case_with_a_checkpoint():
    models = _models("hanging_short.yaml", HANGING[:2])
    asked = []

    def stop():
        asked.append(1)
        return len(asked) > 20

    group = run_group(models, stop=stop)
    for model, got in zip(models, group):
        assert got.exit_code == 75
        ckpt = got.checkpoint
        assert ckpt.next_index == 21 and ckpt.method == "generalized_alpha"
        resumed = api.run(model, resume_from=ckpt)
        alone = api.run(model)
        assert _rel(resumed.z, alone.z) < 1e-12


def _study(tmp_path, methods=('"generalized_alpha"',)):
    path = tmp_path / "study.yaml"
    path.write_text(f"""description: stacked sweep
base: {CASES / 'hanging_short.yaml'}
combine: grid
parameters:
  - path: solver.method
    values: [{', '.join(methods)}]
  - path: components.car.mass
    values: [1500.0, 2500.0]
  - path: components.hoist.linear_density
    values: {{linspace: [2.0, 3.0, 2]}}
metrics:
  - name: car_max
    quantity: bodies.car.lateral.displacement
    reduce: max_abs
""", encoding="utf-8")
    from sdsm.batch.study import load_study

    return load_study(path)


def test_sweep_stacks_generalized_alpha_cases(tmp_path):
    from sdsm.batch.sweep import groups, sweep
    from sdsm.output.integrity import check_file
    from sdsm.runner import run_case

    doc = _study(tmp_path, ('"generalized_alpha"', '"DOP853"'))
    report = sweep(doc, tmp_path / "out")
    assert report.line() == "8 cases: 8 ran, 0 skipped, 0 failed"
    from sdsm.batch.manifest import load_manifest

    specs = load_manifest(tmp_path / "out").specs()
    units = groups(specs, workers=1)
    assert sorted(len(u) for u in units) == [1, 1, 1, 1, 4]
    stacked_files = 0
    for spec in specs:
        check = check_file(spec.output)
        assert check.ok, check
        with h5py.File(spec.output, "r") as f:
            method = f.attrs["solver_method"]
            size = f.attrs.get("solver_stacked")
            assert bool(f.attrs["complete"])
            car = f["bodies/car/lateral/displacement"][()]
        if method == "generalized_alpha":
            assert size == 4
            stacked_files += 1
            # the same file content as the case's own run
            case = api.case_from_text(spec.base_text, name=spec.base_name,
                                      base_dir=Path(spec.base_dir), overrides=spec.overrides)
            written, _ = run_case(case, tmp_path / f"alone{spec.index}.h5")
            with h5py.File(written, "r") as f:
                assert "solver_stacked" not in f.attrs
                assert _rel(car, f["bodies/car/lateral/displacement"][()]) < 1e-12
        else:
            assert size is None
    assert stacked_files == 4
    again = sweep(doc, tmp_path / "out")
    assert len(again.skipped) == 8 and not again.ran


def test_batch_run_chunk_is_a_stacked_group(tmp_path):
    """`sdsm batch run --chunk K` runs the chunk's generalized_alpha cases as one group."""
    from typer.testing import CliRunner

    from sdsm.cli.app import app

    doc = _study(tmp_path)
    study = str(doc.path) if hasattr(doc, "path") else str(tmp_path / "study.yaml")
    out = tmp_path / "arr"
    runner = CliRunner()
    assert runner.invoke(app, ["batch", "plan", study, "-o", str(out)]).exit_code == 0
    res = runner.invoke(app, ["batch", "run", str(out), "--index", "0", "--chunk", "3"])
    assert res.exit_code == 0, res.output
    assert [line.split(":")[0] for line in res.stdout.splitlines()] == [
        "task 0", "task 1", "task 2"]
    sizes = []
    for i in range(4):
        path = out / "cases" / f"{i}.h5"
        if path.exists():
            with h5py.File(path, "r") as f:
                sizes.append(int(f.attrs["solver_stacked"]))
    assert sizes == [3, 3, 3]
    res = runner.invoke(app, ["batch", "run", str(out), "--index", "1", "--chunk", "3"])
    assert res.exit_code == 0 and res.stdout.startswith("task 3: done in ")
    with h5py.File(out / "cases" / "3.h5", "r") as f:
        assert "solver_stacked" not in f.attrs  # a group of one runs case by case


def test_pool_workers_take_groups(tmp_path):
    """Two pool workers: the four generalized_alpha cases go as two groups of two."""
    from sdsm.batch.sweep import sweep

    report = sweep(_study(tmp_path), tmp_path / "out", workers=2)
    assert report.line() == "4 cases: 4 ran, 0 skipped, 0 failed"
    for i in range(4):
        with h5py.File(tmp_path / "out" / "cases" / f"{i}.h5", "r") as f:
            assert int(f.attrs["solver_stacked"]) == 2 and bool(f.attrs["complete"])


def test_sigterm_mid_group_then_resume_as_a_group(tmp_path, monkeypatch):
    """A SIGTERM that arrives in the middle of a stacked group (here: sent to this process by
    the group's 11th step) leaves every case a checkpoint and a partial result; the next sweep
    continues them together from their checkpoints (one group of 4 again) and every file
    equals the case's own uninterrupted run to 1e-12 relative."""
    import os
    import signal

    from sdsm.batch.manifest import load_manifest
    from sdsm.batch.sweep import SweepInterrupted, sweep

    from sdsm.solve import stop as _stop

    doc = _study(tmp_path)
    real, calls = stacked.StackedAlpha.step, []
    monkeypatch.setitem(_stop._state, "received", 0)  # restored after the test

    def step(self):
        calls.append(1)
        if len(calls) == 11:
            os.kill(os.getpid(), signal.SIGTERM)  # handled by the group: stop at this output
        return real(self)

    monkeypatch.setattr(stacked.StackedAlpha, "step", step)
    with pytest.raises(SweepInterrupted, match="4 cases interrupted"):
        sweep(doc, tmp_path / "out")
    cases = tmp_path / "out" / "cases"
    for i in range(4):
        assert (cases / f"{i}.h5.ckpt").exists()
        with h5py.File(cases / f"{i}.h5", "r") as f:
            assert not bool(f.attrs["complete"]) and f.attrs["outcome"] == "interrupted"
            assert 0.0 < float(f.attrs["time_reached"]) < 1.0
    monkeypatch.setattr(stacked.StackedAlpha, "step", real)
    _stop._state["received"] = 0  # the next sweep, as a new process starts it
    report = sweep(doc, tmp_path / "out")
    assert report.line() == "4 cases: 4 ran, 0 skipped, 0 failed"
    for spec in load_manifest(tmp_path / "out").specs():
        assert not Path(spec.output + ".ckpt").exists()
        with h5py.File(spec.output, "r") as f:
            assert bool(f.attrs["complete"]) and int(f.attrs["solver_stacked"]) == 4
            car = f["bodies/car/lateral/displacement"][()]
        case = api.case_from_text(spec.base_text, name=spec.base_name,
                                  base_dir=Path(spec.base_dir), overrides=spec.overrides)
        alone = api.run(api.build(case)).bodies()["car"]["lateral"]["displacement"]
        assert _rel(car, alone) < 1e-12


def test_dask_executor_stacks_groups(tmp_path):
    """`sdsm sweep --executor dask` hands the generalized_alpha cases to its workers as
    stacked groups (one worker here: one group of 4)."""
    distributed = pytest.importorskip("distributed")
    from sdsm.batch.sweep import sweep

    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        report = sweep(_study(tmp_path), tmp_path / "out", executor="dask",
                       scheduler=cluster.scheduler_address)
    assert report.line() == "4 cases: 4 ran, 0 skipped, 0 failed"
    for i in range(4):
        with h5py.File(tmp_path / "out" / "cases" / f"{i}.h5", "r") as f:
            assert int(f.attrs["solver_stacked"]) == 4 and bool(f.attrs["complete"])
