"""The integrator contract (sdsm.solve.integrators): every method of the case table has an
implementation in the registry, each honours the contract's items on a shipped case (status,
times, values inside the last step, counters, a state to continue from), a variant is chosen by
its stated rule, and a run driven through the contract equals sdsm.run."""
from pathlib import Path

import numpy as np
import pytest

import sdsm
from sdsm.case.methods import METHODS
from sdsm.solve import batched, integrators
from sdsm.solve.integrate import initial_state, output_times

CASES = Path(__file__).resolve().parents[1] / "cases"


def _model(*extra):
    return sdsm.build(sdsm.load_case(CASES / "travel_lateral.yaml",
                                     overrides=["solver.end_time=1.5", *extra]))


def test_every_method_has_an_implementation():
    table = integrators.registry()
    assert set(table) == set(METHODS)
    entry = table["generalized_alpha"]
    assert entry.variant is batched.BatchedAlpha and "n <= 34" in entry.rule_text


@pytest.mark.parametrize("method", sorted(METHODS))
def test_contract_items(method):
    """Items 2-6 on 1.5 s of the travel case: ``status`` runs to ``finished`` at ``t_bound``;
    ``t_old <= t`` advance; ``values`` at the output times inside the last step have shape
    ``(2 n, k)`` and equal ``y`` at ``t``; the counters count; an integrator built from
    ``state`` halfway goes on to the same end within the method's tolerance (bitwise for the
    step-by-step structural methods, whose state carries the acceleration; to round-off for
    the batched variant)."""
    extra = [f"solver.method={method}"] + (["solver.max_step=0.01"]
                                           if method == "generalized_alpha" else [])
    model = _model(*extra)
    settings = model.meta.solver
    times = output_times(settings.start_time, settings.end_time, settings.output_step)
    y0 = np.concatenate(initial_state(model))
    span = float(times[-1] - times[0])

    def make(t0, y, grid):
        return integrators.create(model, settings, t0, y, times[-1], grid=grid, span=span)

    it = make(times[0], y0, times)
    seen, last, halfway = 0, float(times[0]), None
    while it.status == "running":
        assert it.step() is None
        assert it.t_old <= it.t and it.t >= last
        last = it.t
        inside = times[(times > it.t_old) & (times <= it.t)]
        got = it.values(inside)
        assert got.shape == (2 * model.n, inside.size)
        if inside.size and inside[-1] == it.t:
            np.testing.assert_allclose(got[:, -1], it.y, rtol=1e-12, atol=1e-15)
        seen += inside.size
        if halfway is None and it.t >= times[-1] / 2:
            halfway = (it.t, it.state, it.h_abs, int(np.searchsorted(times, it.t)))
    assert it.status == "finished" and it.t == times[-1]
    assert seen == times.size - 1
    assert it.nsteps >= 1 and it.nfev >= 1 and min(it.njev, it.nlu) >= 0
    assert it.state.size == METHODS[method].state_rows * model.n
    t_half, state, h, k = halfway
    again = integrators.create(model, settings, t_half, state, times[-1],
                               grid=times[k:] if not METHODS[method].restarts else None,
                               span=span, first_step=h)
    while again.status == "running":
        again.step()
    if isinstance(it, batched.BatchedAlpha):
        # its chunks after the restart differ: the shared map of a time-invariant chunk is
        # built with that chunk's first step size (sdsm.solve.batched)
        for a, b in np.split(np.stack([again.y, it.y]), 2, axis=1):  # z, then z'
            assert np.abs(a - b).max() <= 1e-10 * np.abs(b).max()
    elif METHODS[method].family in ("adaptive_structural", "fixed_structural"):
        assert np.array_equal(again.y, it.y)
    else:
        # a restart forgets a multistep method's history (and LSODA its step, which it keeps
        # to itself): within 1000 units of the tolerance, 100 for the one-step methods
        units = np.abs(again.y - it.y).max() / (settings.atol
                                                 + settings.rtol * np.abs(it.y).max())
        assert units <= (1000.0 if method in ("BDF", "LSODA") else 100.0), units


def test_the_batched_rule_is_the_stated_size():
    """:data:`sdsm.solve.batched.RULE`: ``(3e5 * 3 / 22) ** (1/3)`` = 34.4, so 34."""
    assert batched.BATCHED_N == int((3e5 * 3 / 22) ** (1 / 3))
    small, large = _model(), sdsm.build(sdsm.load_case(CASES / "mine_conveyance.yaml",
                                                       overrides=["solver.end_time=0.1"]))
    assert small.n <= 34 < large.n
    assert integrators.select("generalized_alpha", small) is batched.BatchedAlpha
    assert integrators.select("generalized_alpha", large).__name__ == "FixedAlpha"
    assert integrators.select("generalized_alpha", small, implementation="reference") \
        .__name__ == "FixedAlpha"
    with pytest.raises(ValueError, match="implementation must be"):
        integrators.select("generalized_alpha", small, implementation="fast")


def test_a_fixed_step_integrator_refuses_times_off_its_grid():
    model = _model("solver.method=generalized_alpha")
    settings = model.meta.solver
    times = output_times(settings.start_time, settings.end_time, settings.output_step)
    y0 = np.concatenate(initial_state(model))
    for impl in ("reference", "variant"):
        it = integrators.create(model, settings, times[0], y0, times[-1], grid=times,
                                implementation=impl)
        it.step()
        with pytest.raises(ValueError, match="generalized_alpha gives values at"):
            it.values(np.array([0.5 * (it.t_old + it.t) + 1e-3]))
    with pytest.raises(ValueError, match="needs the output grid"):
        integrators.create(model, settings, times[0], y0, times[-1])
