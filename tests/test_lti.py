"""The time-invariant recurrence filter (sdsm.solve.lti) and its use by the batched
generalized-alpha path: the states equal the step-by-step recurrence and the step-by-step
integrator to round-off (modal path and Schur fallback, undamped and damped, across chunks and
stop/resume); the Schur path is taken exactly when the eigenvectors are ill-conditioned; a
non-finite load or map is reported with its time."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sdsm
from sdsm.errors import PhysicsError
from sdsm.solve import batched, lti
from sdsm.errors import Interrupted
from sdsm.solve.integrate import initial_state, output_times

from helpers import alpha

SWAY = """
name: sway
laws:
  sway: {{type: harmonic, amplitude: 0.01, frequency: 0.3, ramp_time: 4.0}}
components:
  - {{id: top, type: support}}
  - {{id: rope, type: string, length: 120, linear_density: 1.2, tension: {{type: gravity, end_mass: car}}, trials: {trials}}}
  - {{id: car, type: point_mass, mass: 1500}}
  - {{id: shoe, type: spring, stiffness: 2.0e4, direction: lateral, ends: [car, ground]}}
{damper}
interfaces:
  - {{type: join, points: [top, rope.start], directions: [lateral]}}
  - {{type: join, points: [rope.end, car]}}
excitations:
  - {{type: motion, support: top, direction: lateral, displacement: sway}}
solver: {{end_time: {end}, output_step: 0.05}}
"""
DAMPER = "  - {id: dash, type: damper, damping: 3000, direction: lateral, ends: [car, ground]}"


def _recurrence(A, W, g, s0):
    S = np.empty((g.shape[0] + 1, s0.size))
    S[0] = s0
    for k in range(g.shape[0]):
        S[k + 1] = A @ S[k] + W @ g[k]
    return S


@pytest.mark.parametrize("kind", ["modal", "defective"])
@pytest.mark.parametrize("N, rows", [(3000, [0, 1, 17, 1500, 3000]),      # irregular
                                     (3000, list(range(7, 3000, 30)) + [3000]),  # outputs
                                     (3000, [2990, 3000]), (20, [20]), (45, [3, 45])])
def test_filter_equals_the_recurrence(kind, N, rows):
    """A random stable map (distinct eigenvalues: the modal path, in blocks) and a Jordan block
    (defective: the Schur path); irregular rows, regular output rows with an offset, a chunk
    shorter than a block: every state to 1e-12 of the largest."""
    rng = np.random.default_rng(7)
    m, p = 12, 4
    if kind == "modal":
        A = rng.normal(size=(m, m))
        A *= 0.999 / np.abs(np.linalg.eigvals(A)).max()
    else:
        A = np.diag(np.full(m, -0.8)) + 0.5 * np.diag(np.ones(m - 1), 1)
    W, g, s0 = rng.normal(size=(m, p)), rng.normal(size=(N, p)), rng.normal(size=m)
    ref = _recurrence(A, W, g, s0)
    form = lti.StepFilter(A)
    assert form.modal == (kind == "modal")
    if kind == "defective":
        assert form.condition > lti.MAX_CONDITION
    rows = np.array(rows)
    got = form.run(s0, W, g, rows)
    assert np.abs(got - ref[rows]).max() <= 1e-12 * np.abs(ref).max()


def _run(trials, end, rho, h, damper=""):
    model = sdsm.build(sdsm.case_from_text(SWAY.format(trials=trials, end=end, damper=damper)))
    times = output_times(model.t_span[0], end, 0.05)
    z0, zd0 = initial_state(model)
    ref = alpha(model, times, rho, h, implementation="reference")
    return model, times, z0, zd0, ref


def _close(got, ref, tol, steps=True):
    assert not steps or got[2]["steps"] == ref[2]["steps"]
    for a, b in zip(got[:2], ref[:2]):
        scale = np.abs(b).max()
        assert scale > 0
        assert np.abs(a - b).max() <= tol * scale, np.abs(a - b).max() / scale


@pytest.mark.parametrize("damper, rho, h, modal", [("", 0.8, 1 / 600, True),
                                                   (DAMPER, 0.0, 0.004, True),
                                                   ("", 1.0, 0.1, False)])
def test_constant_length_runs_equal_the_stepwise_integrator(monkeypatch, damper, rho, h, modal):
    """The hanging rope under top sway (the Exudyn benchmark's transient, 12 s), undamped at
    rho_inf = 0.8 and h = 1.67 ms, with a car damper at rho_inf = 0 (modal path), and 8 terms at
    rho_inf = 1 and h = 0.1 s, whose eigenvectors are ill-conditioned (Schur path): z and z' at
    every output to 1e-10 of their largest values, with the filter taking the chunks."""
    trials = 8 if not modal else 3
    # h = 0.1 s is one step an output (0.05 s): filtered here too, to test the Schur path
    monkeypatch.setattr(batched, "MIN_STEPS_PER_OUTPUT", 0)
    model, times, z0, zd0, ref = _run(trials, 12.0, rho, h, damper)
    forms = []
    original = lti.StepFilter.run

    def spy(self, *args):
        forms.append(self)
        return original(self, *args)

    monkeypatch.setattr(lti.StepFilter, "run", spy)
    got = alpha(model, times, rho, h, implementation="variant")
    assert forms and all(f.modal == modal for f in forms)
    _close(got, ref, 1e-10)


def test_stop_and_resume_in_long_time_invariant_chunks(monkeypatch):
    """Chunks of 100 and then 500 steps by the filter: the run stops between two of them with
    the state at the last output, the outputs so far equal the full run's and continuing gives
    the full run to round-off (the step maps of the resumed chunks differ from the full run's
    by the round-off of their step sizes)."""
    monkeypatch.setattr(batched, "MAX_CHUNK", 100)
    monkeypatch.setattr(batched, "MAX_STEADY_CHUNK", 500)
    text = SWAY.format(trials=3, end=12.0, damper="").replace(
        "output_step: 0.05}", "output_step: 0.05, method: generalized_alpha, max_step: 0.004, "
        "spectral_radius: 0.8}")
    model = sdsm.build(sdsm.case_from_text(text))
    assert batched.preferred(model)
    full = sdsm.run(model)
    asked = []

    def stop():
        asked.append(1)
        return len(asked) >= 3

    with pytest.raises(Interrupted) as info:
        sdsm.run(model, stop=stop)
    ckpt = info.value.checkpoint
    k = ckpt.next_index
    assert ckpt.counts["steps"] == 100 + 500 and k == 1 + 600 // 13  # 13 steps an output
    assert np.array_equal(ckpt.z, full.z[:k]) and np.array_equal(ckpt.state[:model.n],
                                                                  full.z[k - 1])
    rest = sdsm.run(model, resume_from=ckpt)
    assert rest.stats["steps"] == 600 + 13 * (full.time.size - k)  # the steps after k - 1
    _close((rest.z, rest.zdot, {}), (full.z, full.zdot, {}), 1e-10, steps=False)


def test_long_chunks_stop_where_the_length_starts_and_resume_after_it(monkeypatch):
    """A car standing, travelling and standing again: chunks grow while it stands, the last
    one ends where the length starts to change, short chunks follow, long ones again once it
    stops; states equal the stepwise integrator's."""
    monkeypatch.setattr(batched, "MAX_CHUNK", 16)
    monkeypatch.setattr(batched, "MAX_STEADY_CHUNK", 400)
    text = SWAY.format(trials=3, end=6.0, damper=DAMPER).replace(
        "length: 120", "length: {offset: 100, terms: [{law: travel}]}").replace(
        "laws:\n", "laws:\n  travel: {type: jerk_limited, distance: 4, max_speed: 2, "
        "max_acceleration: 1, max_jerk: 2, start_time: 1.0}\n")
    model = sdsm.build(sdsm.case_from_text(text))
    times = output_times(model.t_span[0], 6.0, 0.05)
    z0, zd0 = initial_state(model)
    ref = alpha(model, times, 0.8, 0.005, implementation="reference")
    chunks = []
    original = batched._advance

    def spy(T, B, state, rows, work):
        chunks.append((B is not None, T.shape[0] if B is None else B[1].shape[0]))
        return original(T, B, state, rows, work)

    monkeypatch.setattr(batched, "_advance", spy)
    got = alpha(model, times, 0.8, 0.005, implementation="variant")
    _close(got, ref, 1e-10)
    # 1 s standing = 200 steps (the step ending past t = 1 s already moves): chunks of 16 and
    # 128 steps and the head of a 400-step candidate; then 16-step chunks while it moves
    assert chunks[:4] == [(True, 16), (True, 128), (True, 56), (False, 16)]
    steady = [i for i, (s, _) in enumerate(chunks) if s]
    assert chunks[steady[-1]][1] > 16 and steady[-1] > 3  # standing again: long chunks
    assert sum(c for _, c in chunks) == got[2]["steps"]


def test_non_finite_load_in_a_filtered_chunk_names_the_time(monkeypatch):
    """A load that turns NaN after t = 2.02 s inside a long time-invariant chunk: the error
    names the next output time and the outputs before it equal the clean run's."""
    model, times, z0, zd0, _ = _run(3, 4.0, 0.8, 0.005)
    clean = alpha(model, times, 0.8, 0.005, implementation="variant")
    real = batched._maps_of

    def poisoned(kernel, C, L, ts, hs, constants, steady, work=None, load=None):
        T, B = real(kernel, C, L, ts, hs, constants, steady, work, load)
        assert B is not None and ts.size > batched.MIN_FILTER_STEPS
        g = B[1].copy()
        g[ts > 2.02] = np.nan
        return T, (B[0], g)

    monkeypatch.setattr(batched, "_maps_of", poisoned)
    from types import SimpleNamespace

    loop = SimpleNamespace()
    with pytest.raises(PhysicsError, match="non-finite") as info:
        alpha(model, times, 0.8, 0.005, implementation="variant", loop=loop)
    assert info.value.time == pytest.approx(2.05) and loop.k == 41
    assert np.array_equal(loop.y[:41, :model.n], clean[0][:41])


def test_a_non_finite_step_map_takes_the_step_loop(monkeypatch):
    """No Schur form of a map with NaN: the chunk goes through the step loop and the state is
    reported non-finite at the first output."""
    model, times, z0, zd0, _ = _run(3, 2.0, 0.8, 0.005)
    real = batched._maps_of

    def poisoned(kernel, C, L, ts, hs, constants, steady, work=None, load=None):
        T, B = real(kernel, C, L, ts, hs, constants, steady, work, load)
        T = T.copy()
        T[0, 0] = np.nan
        return T, B

    monkeypatch.setattr(batched, "_maps_of", poisoned)
    with pytest.raises(PhysicsError, match="non-finite") as info:
        alpha(model, times, 0.8, 0.005, implementation="variant")
    assert info.value.time == pytest.approx(times[1])


def test_the_filter_runs_without_scipy_signal():
    """The recurrence is :func:`sdsm.solve.lti.recurrence`, not a compiled filter: a fresh
    process integrating a constant length never imports ``scipy.signal`` (about 47 MB resident
    and most of a second), with one step an output (the step loop) and with several (the
    filter, which runs then: its calls are counted)."""
    script = (
        "import sys, sdsm\n"
        "from sdsm.solve import lti\n"
        "from helpers import alpha\n"
        "from sdsm.solve.integrate import initial_state, output_times\n"
        "calls, run = [], lti.StepFilter.run\n"
        "lti.StepFilter.run = lambda self, *a: calls.append(1) or run(self, *a)\n"
        f"model = sdsm.build(sdsm.case_from_text({SWAY.format(trials=3, end=2.0, damper='')!r}))\n"
        "times = output_times(model.t_span[0], 2.0, 0.05)\n"
        "z0, zd0 = initial_state(model)\n"
        "alpha(model, times, 0.8, 0.05, implementation='variant')\n"
        "print(len(calls) > 0, 'scipy.signal' in sys.modules)\n"
        "alpha(model, times, 0.8, 0.005, implementation='variant')\n"
        "print(len(calls) > 0, 'scipy.signal' in sys.modules)\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(Path(__file__).parent)] + os.environ.get("PYTHONPATH", "").split(os.pathsep)))
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True, env=env).stdout.split()
    assert out == ["False", "False", "True", "False"]


@pytest.mark.parametrize("N", [1, 63, 64, 65, 4097, 300_001])
def test_recurrence_is_the_plain_recurrence(N):
    """:func:`sdsm.solve.lti.recurrence` against the plain loop, to 1e-12 of the largest state
    per 4096 steps, for moduli 1 (no dissipation: the trapezoidal rule's modes), just below 1
    and 0, at lengths that cross one, two and three levels of blocks and end inside a block.
    The bound grows with ``N`` because at modulus 1 the plain loop's own round-off does (a phase
    error of about ``N eps``)."""
    from sdsm.solve.lti import recurrence

    rng = np.random.default_rng(N)
    lam = np.array([np.exp(0.3j), 0.999 * np.exp(-1.1j), 0.0, -1.0 + 0j])
    x = rng.standard_normal((lam.size, N)) + 1j * rng.standard_normal((lam.size, N))
    y0 = rng.standard_normal(lam.size) + 0j
    plain, y = np.empty_like(x), y0.copy()
    for k in range(N):
        y = lam * y + x[:, k]
        plain[:, k] = y
    got = recurrence(lam, x, y0)
    assert got.shape == (lam.size, N)
    scale = np.max(np.abs(plain), axis=1, keepdims=True)
    assert np.max(np.abs(got - plain) / scale) < 1e-12 * max(1.0, N / 4096)
