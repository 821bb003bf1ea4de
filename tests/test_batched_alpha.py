"""The batched variant of generalized-alpha (sdsm.solve.batched.BatchedAlpha) under the
integrator contract takes the steps of the reference implementation: same states to round-off
on shipped cases (varying length, constant length, beam with rigid body, general mass), on
non-uniform grids and across chunk boundaries; it stops on request between chunks and reports a
non-finite state with its time."""
from pathlib import Path

import numpy as np
import pytest

import sdsm
from sdsm.errors import PhysicsError
from sdsm.solve import batched
from sdsm.errors import Interrupted
from sdsm.solve.integrate import initial_state, output_times

from helpers import alpha
from test_generalized_alpha import assert_model_path_equals_generic

CASES = Path(__file__).resolve().parents[1] / "cases"


def _model(case, end, *extra):
    return sdsm.build(sdsm.load_case(CASES / f"{case}.yaml",
                                     overrides=[f"solver.end_time={end}", *extra]))


@pytest.fixture(params=["loop", "filter"])
def forced(monkeypatch, request):
    """Batched for every size, with small chunks that end inside output intervals and
    coefficient-table blocks that end inside chunks; the time-invariant chunks by the step loop
    or by the Schur-basis filter (sdsm.solve.lti)."""
    monkeypatch.setattr(batched, "preferred", lambda model, load=None: True)
    monkeypatch.setattr(batched, "MAX_CHUNK", 7)
    monkeypatch.setattr(batched, "TABLE_STEPS", 10)
    monkeypatch.setattr(batched, "MAX_STEADY_CHUNK", 7)
    monkeypatch.setattr(batched, "MIN_FILTER_STEPS", 2 if request.param == "filter" else 10**9)
    monkeypatch.setattr(batched, "MIN_STEPS_PER_OUTPUT", 0)


@pytest.mark.parametrize("case, end", [("travel_lateral", 8.0), ("hanging_rope_lateral", 1.0),
                                       ("car_rigid_lateral", 1.0),
                                       ("car_compensated_axial", 0.5)])
def test_batched_equals_the_generic_integrator(forced, case, end):
    """Moving length with prescribed sway (pencil mass), constant length, beam + rigid body
    with rail laws, two ropes with weights (general mass): states agree to round-off relative to
    their size (the bounds of test_generalized_alpha's fused-path test)."""
    assert_model_path_equals_generic(case, end, "variant")


def test_non_uniform_grid_and_step_sizes(forced):
    """Output intervals of different lengths, each split into its own number of sub-steps."""
    model = _model("travel_lateral", 3.0, "components.hoist.trials=4")
    times = np.concatenate([np.linspace(0.0, 1.0, 11), np.linspace(1.03, 3.0, 40)])
    ref = alpha(model, times, 0.6, 0.012, implementation="reference")
    got = alpha(model, times, 0.6, 0.012, implementation="variant")
    assert got[2]["steps"] == ref[2]["steps"] > times.size
    scale = np.abs(ref[0]).max()
    assert np.abs(got[0] - ref[0]).max() <= 1e-10 * scale
    assert np.abs(got[1] - ref[1]).max() <= 1e-8 * np.abs(ref[1]).max()


def test_the_registry_rule_picks_the_variant_for_small_models(monkeypatch):
    """A case run with solver.method generalized_alpha goes through BatchedAlpha at 23
    coordinates (the rule: n <= 34) and through the reference above; the result equals the
    reference implementation's."""
    from sdsm.solve import integrators

    model = _model("hanging_rope_lateral", 0.4, "solver.method=generalized_alpha",
                   "solver.max_step=0.005")
    assert model.n == 23 and batched.preferred(model)
    assert integrators.select("generalized_alpha", model) is batched.BatchedAlpha
    big = _model("mine_conveyance", 0.1)
    assert big.n > batched.BATCHED_N
    assert integrators.select("generalized_alpha", big) is not batched.BatchedAlpha
    calls = []
    original = batched.BatchedAlpha.step

    def spy(self):
        calls.append(1)
        return original(self)

    monkeypatch.setattr(batched.BatchedAlpha, "step", spy)
    result = sdsm.run(model)
    assert calls
    ref = alpha(model, result.time, 0.9, 0.005, implementation="reference")
    assert np.abs(result.z - ref[0]).max() <= 1e-10 * np.abs(ref[0]).max()


def test_stop_between_chunks_and_continue_from_the_last_output(forced):
    """``stop()`` is asked between chunks (one step of the contract each); the run stops with
    the state at the last output it completed (the checkpoint of :class:`Interrupted`), the
    outputs so far equal the full run's, and continuing from the checkpoint gives the full
    run's outputs to round-off."""
    model = _model("travel_lateral", 2.0, "components.hoist.trials=4",
                   "solver.method=generalized_alpha", "solver.max_step=0.01",
                   "solver.spectral_radius=0.8")
    full = sdsm.run(model)
    asked = []

    def stop():
        asked.append(1)
        return len(asked) >= 4

    with pytest.raises(Interrupted) as info:
        sdsm.run(model, stop=stop)
    ckpt = info.value.checkpoint
    k = ckpt.next_index
    assert len(asked) == 4
    assert k == 1 + (3 * 7) // 5  # three chunks of seven steps, five steps an output interval
    assert ckpt.counts["steps"] == 3 * 7
    assert np.array_equal(ckpt.z, full.z[:k]) and np.array_equal(ckpt.zdot, full.zdot[:k])
    n = model.n
    assert np.array_equal(ckpt.state[:n], full.z[k - 1])
    assert ckpt.time == full.time[k - 1]
    rest = sdsm.run(model, resume_from=ckpt)
    scale = np.abs(full.z).max()
    assert np.abs(rest.z - full.z).max() <= 1e-12 * scale
    # the steps after output k - 1, added to the checkpoint's
    assert rest.stats["steps"] == 3 * 7 + 5 * (full.time.size - k)


def test_non_finite_state_names_the_time(forced):
    """A state that is not finite after the first chunk: the step ends at the last finite
    output (here none after the start) and the next step raises the error with the time of the
    first non-finite output."""
    from types import SimpleNamespace

    model = _model("travel_lateral", 1.0, "components.hoist.trials=4")
    times = output_times(model.t_span[0], 1.0, 0.05)
    z0, zd0 = initial_state(model)
    z0 = z0.copy()
    z0[0] = np.nan
    settings = SimpleNamespace(spectral_radius=0.8, max_step=0.01)
    integrator = batched.BatchedAlpha(model, settings, times[0], np.concatenate([z0, zd0]),
                                      times[-1], grid=times)
    integrator.step()
    assert integrator.t == times[0] and integrator.values(np.array([])).shape == (2 * model.n, 0)
    with pytest.raises(PhysicsError, match="non-finite") as info:
        integrator.step()
    assert info.value.time == pytest.approx(times[1])


def test_time_invariant_chunks_share_one_step_map():
    """Constant length: one step map per chunk and per-step load terms; a moving length: one
    map of ``[s, 1]`` per step."""
    from sdsm.solve.generalized_alpha import parameters

    ts, hs = np.linspace(0.1, 0.5, 9), np.full(9, 0.05)
    rope = _model("hanging_rope_lateral", 1.0, "components.hoist.trials=4")
    T, B = batched._step_maps(rope.kernel, ts, hs, parameters(0.8))
    assert T.shape == (3 * rope.n, 3 * rope.n) and B.shape == (9, 3 * rope.n)
    travel = _model("travel_lateral", 8.0, "components.hoist.trials=4")
    T, B = batched._step_maps(travel.kernel, ts + 5.0, hs, parameters(0.8))
    m = 3 * travel.n + 1  # maps of [s, 1]: the last row keeps the 1
    assert B is None and T.shape == (9, m, m)
    assert np.array_equal(T[:, -1], np.tile(np.eye(m)[-1], (9, 1)))


def test_a_singular_iteration_matrix_names_its_time():
    """The stacked inverse of the step matrices: a singular one stops the run with its time."""
    A = np.stack([np.eye(3), np.zeros((3, 3)), np.eye(3)])
    np.testing.assert_array_equal(batched._inverse(A[[0, 2]]), A[[0, 2]])
    with pytest.raises(PhysicsError, match=r"^generalized_alpha: singular iteration matrix at "
                                           r"t = 0\.3 s \(") as err:
        batched._inverse(A, np.array([0.2, 0.3, 0.4]))
    assert err.value.time == 0.3
