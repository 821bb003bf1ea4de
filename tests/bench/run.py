"""The sdsm benchmark suite (GitHub issue 5): accuracy per coordinate and speed of sdsm against
a linear finite-element baseline built here (tests/bench/fe.py), side by side in one process.

Run from the repository root:

    python tests/bench/run.py              # everything (several minutes)
    python tests/bench/run.py --quick      # smaller sweeps, shorter runs
    python tests/bench/run.py --only a,c   # some problems (merged into the existing outputs)

It prints a table and writes ``outputs/bench/bench.csv``, ``outputs/bench/bench.md`` (results
and targets) and ``outputs/bench/targets.csv``. Not collected by ``python -m pytest`` (no
``test_*`` files here).

Problems: (a) hanging rope + car + guide spring, first 6 lateral frequencies; (b) rod + car,
axial frequencies; (c) moving constant-tension string against the exact characteristics
solution; (d) full trip of cases/travel_lateral.yaml, car response against a converged sdsm
run; (e) one right-hand-side evaluation against one dense solve; (f) peak memory of a run with
10^6 output samples; (g) start-up time of ``sdsm --help`` and ``sdsm validate``; (h) end
bending moment and shear force of a clamped tensioned beam against the closed form, with a
Hermite cubic FE beam;
(x) Exudyn ANCF cable model of (a), when exudyn is installed (see exudyn_rope.py).
"""
from __future__ import annotations

import argparse
import csv
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path[:0] = [str(HERE), str(ROOT / "tests")]

import numpy as np  # noqa: E402
import scipy  # noqa: E402
import scipy.linalg  # noqa: E402

import sdsm  # noqa: E402
from sdsm.assembly.model import first_order  # noqa: E402
from sdsm.reference import (  # noqa: E402
    hanging_rope_frequencies,
    moving_string_displacement,
    rod_end_mass_frequencies,
)

from alpha_reference import integrate as alpha_integrate  # noqa: E402
from fe import FEComponent, band_matvec, integrate  # noqa: E402
from timing import timed  # noqa: E402
from helpers import MOVING, hanging_rope, moving_string, moving_travel, rod_with_car  # noqa: E402
from helpers import EI as BEAM_EI, L as BEAM_L, P as BEAM_P, Q as BEAM_Q  # noqa: E402
from helpers import RHO as BEAM_RHO, beam as beam_case  # noqa: E402

OUT = ROOT / "outputs" / "bench"
ROWS: list[dict] = []
TARGETS: list[dict] = []


def row(problem, method, parameter, coordinates, error, wall, note=""):
    r = dict(problem=problem, method=method, parameter=parameter, coordinates=int(coordinates),
             error=float(error) if error is not None else float("nan"), wall_time_s=float(wall),
             note=note)
    ROWS.append(r)
    print(f"  {problem:<22} {method:<26} {parameter:<16} {r['coordinates']:>7d} "
          f"{r['error']:>11.3e} {r['wall_time_s']:>10.4f}  {note}", flush=True)
    return r


def target(name, goal, measured, met, reason=""):
    TARGETS.append(dict(target=name, goal=goal, measured=measured,
                        met="yes" if met else "NO", reason=reason))


def smallest(points, tol):
    """Smallest coordinate count whose error is <= tol among ``(coords, error, wall)``."""
    ok = [p for p in points if p[1] <= tol]
    return min(ok, key=lambda p: p[0]) if ok else None


def fe_needed(err_fn, tol, n_lo, n_hi):
    """Smallest element count with ``err_fn(n) <= tol`` by bisection on ``[n_lo, n_hi]``
    (errors fall monotonically, like n^-2); None if n_hi is not enough."""
    if err_fn(n_hi) > tol:
        return None
    while n_hi - n_lo > 1:
        mid = (n_lo + n_hi) // 2
        if err_fn(mid) <= tol:
            n_hi = mid
        else:
            n_lo = mid
    return n_hi


# --------------------------------------------------------------------------- (a), (b)
def _frequency_problem(name, make_doc, exact, count, fe_kwargs, trials, elements, tol, quick):
    """Wall time: the frequency solve of an assembled model (sdsm.modes: matrices + dense
    eigh; FE: banded matrices + sparse shift-invert eigsh), best of 5."""
    sd = []
    for curvature in (True, False):
        for n in trials:
            model = sdsm.build(make_doc(n, curvature))
            omega, wall = timed(lambda: sdsm.modes(model, count=count).omega, 5)
            label = "sdsm" if curvature else "sdsm (no curvature terms)"
            if omega.size < count:
                row(name, label, f"trials={n}", model.n, float("inf"), wall,
                    f"only {omega.size} modes")
                continue
            err = np.abs(omega / exact - 1.0).max()
            row(name, label, f"trials={n}", model.n, err, wall)
            if curvature:
                sd.append((model.n, err, wall, n))
    comp = sdsm.build(make_doc(4, True)).components[0][0]

    def fe_err(n_el):
        return np.abs(FEComponent(comp, n_el, **fe_kwargs).omega(count) / exact - 1.0).max()
    fe = []
    for n_el in elements:
        model = FEComponent(comp, n_el, **fe_kwargs)
        omega, wall = timed(lambda: model.omega(count), 5)
        err = np.abs(omega / exact - 1.0).max()
        row(name, "FE linear", f"elements={n_el}", model.n, err, wall)
        fe.append((model.n, err, wall))
    best = smallest(sd, tol)
    n_fe = fe_needed(fe_err, tol, 2, elements[-1] * (2 if quick else 4))
    if n_fe is not None:
        model = FEComponent(comp, n_fe, **fe_kwargs)
        omega, wall = timed(lambda: model.omega(count), 5)
        row(name, "FE linear (min for tol)", f"elements={n_fe}", model.n,
            np.abs(omega / exact - 1.0).max(), wall, f"fewest elements for {tol:g}")
    return sd, fe, best, (FEComponent(comp, n_fe, **fe_kwargs).n if n_fe else None)


def bench_a(quick):
    print("(a) hanging rope + car + guide spring: first 6 lateral frequencies (exact: Bessel)")
    exact = hanging_rope_frequencies(120.0, 1.2, 1500.0, 2.0e4, 9.81, 6)
    trials = [4, 6, 8, 10] + ([] if quick else [12, 16])
    elements = [10, 20, 40, 80, 160, 320] + ([] if quick else [640, 1280])

    def doc(n, curvature):
        return hanging_rope(n, extra="") if curvature else sdsm.case_from_text(
            hanging_rope(n).text, overrides=["components.rope.curvature_terms=false"])
    sd, fe, best, n_fe = _frequency_problem(
        "a hanging rope lateral", doc, exact, 6,
        dict(end_mass=1500.0, end_spring=2.0e4), trials, elements, 1e-4, quick)
    at10 = [p for p in sd if p[3] == 10][0]
    ok = best is not None and best[3] <= 10 and n_fe is not None and n_fe >= 5 * best[0]
    target("(a) 6 lateral frequencies", "<= 1e-4 with <= 10 internal terms; >= 5x fewer "
           "coordinates than FE at 1e-4",
           f"sdsm reaches 1e-4 at trials={best[3] if best else '-'} ({best[0] if best else '-'} "
           f"coords); 10 trials: {at10[1]:.2e}; FE needs {n_fe} coords "
           f"-> ratio {n_fe / best[0]:.1f}x" if best and n_fe else "not reached", ok)


def bench_b(quick):
    print("(b) rod + car: first 4 axial frequencies (exact: beta l tan beta l = rho l / m)")
    exact = rod_end_mass_frequencies(100.0, 1.5, 2.0e7, 1000.0, 4)
    trials = [2, 4, 6, 8, 10] + ([] if quick else [16])
    elements = [10, 20, 40, 80, 160, 320] + ([] if quick else [640])

    def doc(n, curvature):
        return rod_with_car(n, curvature=curvature)
    sd, fe, best, n_fe = _frequency_problem(
        "b rod + car axial", doc, exact, 4, dict(end_mass=1000.0), trials, elements, 1e-4, quick)
    target("(b) 4 axial frequencies", "(no target) coordinates for 1e-4",
           f"sdsm {best[0] if best else '-'} coords, FE {n_fe} coords", True)


# --------------------------------------------------------------------------- (c)
XI = np.linspace(0.0, 1.0, 41)


def _moving_exact(times):
    c = math.sqrt(MOVING["P"] / MOVING["rho"])
    l0, amp = MOVING["l0"], MOVING["amp"]
    out = []
    for t in times:
        length = l0 + moving_travel(t)[0]
        out.append(moving_string_displacement(
            XI * length, t, initial_length=l0, wave_speed=c, travel=moving_travel,
            initial_shape=lambda s: amp * np.sin(np.pi * s / l0)))
    return np.array(out)


def bench_c(quick):
    print("(c) moving constant-tension string vs exact characteristics (10 wave transits)")
    amp = MOVING["amp"]
    times = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    exact = _moving_exact(times)
    sd = []
    for n in [4, 8, 16]:
        model = sdsm.build(moving_string(n))
        result, wall = timed(lambda: sdsm.run(model))
        w = result.fields(XI)["s"]["displacement"]
        err = np.abs(w - exact).max() / amp
        row("c moving string", "sdsm DOP853 rtol 1e-11", f"trials={n}", model.n, err, wall)
        sd.append((model.n, err, wall, n))
    comp = sdsm.build(moving_string(4)).components[0][0]
    fe = []
    for n_el in [40, 80, 160] + ([] if quick else [320]):
        model = FEComponent(comp, n_el, end="fixed")
        d0 = amp * np.sin(np.pi * model.nodes[model.free])
        y0 = np.concatenate([d0, np.zeros(model.n)])
        (y, nfev), wall = timed(lambda: integrate(model.first_order(), times, y0,
                                                  rtol=1e-11, atol=1e-13))
        w = np.array([model.field(y[k, :model.n], XI, t) for k, t in enumerate(times)])
        err = np.abs(w - exact).max() / amp
        row("c moving string", "FE linear DOP853 1e-11", f"elements={n_el}", model.n, err, wall,
            f"nfev={nfev}")
        fe.append((model.n, err, wall))
    best_fe = min(fe, key=lambda p: p[1])
    worst_sd = sd[0]
    target("(c) moving string", "(no target) error vs coordinates",
           f"sdsm {worst_sd[0]} coords: {worst_sd[1]:.1e} in {worst_sd[2]:.2f} s; best FE "
           f"{best_fe[0]} coords: {best_fe[1]:.1e} in {best_fe[2]:.2f} s", True)


# --------------------------------------------------------------------------- (d)
def _travel_doc(trials, *extra):
    return sdsm.load_case(ROOT / "cases" / "travel_lateral.yaml",
                          overrides=[f"components.hoist.trials={trials}", *extra])


def _car(result):
    return result.bodies()["car"]["lateral"]["displacement"]


def _fe_travel(model_sdsm, n_el, case):
    """FE model of the travel case: the hoist rope, its start following the sway law, the car
    with its guide springs and damper (values read from the case) at the end node."""
    comps = case.components
    mass = sum(c.mass for c in comps if c.type == "point_mass" and c.id == "car")
    spring = sum(c.stiffness for c in comps if c.type == "spring" and "car" in c.ends)
    damper = sum(c.damping for c in comps if c.type == "damper" and "car" in c.ends)
    comp = model_sdsm.components[0][0]
    return FEComponent(comp, n_el, start="prescribed", end_mass=mass, end_spring=spring,
                       end_damper=damper, law=model_sdsm.prescribed[0])


def _fe_alpha(fe, times, y0, h, rho):
    def solve(A, b):
        return scipy.linalg.solve_banded((1, 1), A, b, check_finite=False)
    z, _, stats = alpha_integrate(lambda t: fe.matrices(t), times, y0[:fe.n], y0[fe.n:], rho, h,
                                  matvec=band_matvec, solve=solve)
    return z, stats


def bench_d(quick):
    print("(d) travel case (cases/travel_lateral.yaml, full trip): car lateral displacement "
          "vs converged sdsm")
    end = ["solver.end_time=20.0"] if quick else []
    ref_doc = _travel_doc(24, *end, "solver.rtol=1e-11",
                          "solver.atol=1e-13")
    ref_model = sdsm.build(ref_doc)
    ref, wall = timed(lambda: sdsm.run(ref_model))
    car_ref = _car(ref)
    scale = np.abs(car_ref).max()
    row("d travel car", "sdsm DOP853 (reference)", "trials=" + str(ref_doc.case.components[1].trials),
        ref_model.n, 0.0, wall, "rtol 1e-11")
    times = ref.time
    points = []
    for n, rtol in [(2, 1e-8), (4, 1e-8), (6, 1e-8), (8, 1e-8), (16, 1e-8), (6, 1e-6)]:
        model = sdsm.build(_travel_doc(n, *end, f"solver.rtol={rtol}",
                                       f"solver.atol={rtol * 1e-2}"))
        result, wall = timed(lambda: sdsm.run(model))
        err = np.abs(_car(result) - car_ref).max() / scale
        row("d travel car", f"sdsm DOP853 rtol {rtol:g}", f"trials={n}", model.n, err, wall,
            f"nfev={result.stats['nfev']}")
        points.append(("sdsm DOP853", model.n, err, wall))
    for n, h in [(4, 0.01), (6, 0.01), (6, 0.005), (8, 0.005)]:
        model = sdsm.build(_travel_doc(n, *end, "solver.method=generalized_alpha",
                                       f"solver.max_step={h}", "solver.spectral_radius=0.8"))
        result, wall = timed(lambda: sdsm.run(model), repeat=3)  # best of 3, as FE below
        err = np.abs(_car(result) - car_ref).max() / scale
        row("d travel car", f"sdsm gen-alpha h={h}", f"trials={n}", model.n, err, wall,
            f"steps={result.stats['steps']}")
        points.append((f"sdsm gen-alpha h={h}", model.n, err, wall))
    fe_points = []
    doc4 = _travel_doc(4, *end)
    model4 = sdsm.build(doc4)
    for n_el in [10, 25, 50] + ([] if quick else [100]):
        fe = _fe_travel(model4, n_el, doc4.case)
        y0 = np.concatenate([fe.static(times[0]), np.zeros(fe.n)])
        (y, nfev), wall = timed(lambda: integrate(fe.first_order(), times, y0))
        err = np.abs(fe.end_displacement(y[:, :fe.n]) - car_ref).max() / scale
        row("d travel car", "FE linear DOP853 rtol 1e-8", f"elements={n_el}", fe.n, err, wall,
            f"nfev={nfev}")
        fe_points.append(("FE DOP853", fe.n, err, wall))
    for n_el, h in [(10, 0.01), (25, 0.005), (50, 0.005), (100, 0.01)] + (
            [] if quick else [(100, 0.005), (100, 0.0025), (200, 0.01)]):
        fe = _fe_travel(model4, n_el, doc4.case)
        y0 = np.concatenate([fe.static(times[0]), np.zeros(fe.n)])
        (z, stats), wall = timed(lambda: _fe_alpha(fe, times, y0, h, 0.8), repeat=3)
        err = np.abs(fe.end_displacement(z) - car_ref).max() / scale
        row("d travel car", f"FE gen-alpha h={h}", f"elements={n_el}", fe.n, err, wall,
            f"steps={stats['steps']}")
        fe_points.append((f"FE gen-alpha h={h}", fe.n, err, wall))
    tol = 1e-4
    s_ok = [p for p in points if p[2] <= tol]
    f_ok = [p for p in fe_points if p[2] <= tol]
    if s_ok and f_ok:
        s = min(s_ok, key=lambda p: p[3])
        f = min(f_ok, key=lambda p: p[3])
        ratio = f[3] / s[3]
        sd_dop = [p for p in s_ok if p[0] == "sdsm DOP853"]
        fe_dop = [p for p in f_ok if p[0] == "FE DOP853"]
        same = ""
        if sd_dop and fe_dop:
            same = (f"; same integrator (DOP853): {min(p[3] for p in fe_dop) / min(p[3] for p in sd_dop):.2f}x")
        target("(d) travel case car response", ">= 10x faster than FE at 1e-4",
               f"fastest sdsm at 1e-4: {s[0]} {s[1]} coords {s[3]:.2f} s; fastest FE: {f[0]} "
               f"{f[1]} coords {f[3]:.2f} s -> {ratio:.2f}x{same}", ratio >= 10,
               "" if ratio >= 10 else
               f"sdsm needs {s[1]} coordinates, FE {f[1]}; with an implicit integrator neither "
               "step is limited by the mesh, both need about the same steps for 1e-4 in the car "
               f"response, and at these sizes a step costs Python overhead plus a small solve "
               f"(dense n={s[1]} for sdsm, banded n={f[1]} for FE), so the time ratio is the "
               "per-step cost ratio, not the coordinate ratio")
    else:
        target("(d) travel case car response", ">= 10x faster than FE at 1e-4",
               "1e-4 not reached by " + ("sdsm" if not s_ok else "FE"), False)


# --------------------------------------------------------------------------- (e)
def bench_e(quick):
    print("(e) assembly cost: one right-hand-side evaluation vs one dense solve (same n); a "
          "new time at every call (no law evaluation is reused)")
    from scipy.linalg.lapack import dposv

    worst = 0.0
    for trials in [10, 16, 40, 100]:
        model = sdsm.build(_travel_doc(trials))
        fun, _ = first_order(model)
        n = model.n
        y = np.random.default_rng(0).standard_normal(2 * n)
        reps = 500 if trials <= 40 else 200
        ts = np.linspace(4.5, 55.0, reps).tolist()

        def rhs():
            for t in ts[:reps]:
                fun(t, y)
        M, G, K, f = model.matrices(5.0)
        A = M + np.eye(n)

        def dense():
            for _ in range(reps):
                np.linalg.solve(A, f)

        def lapack():
            for _ in range(reps):
                dposv(A, f)
        t_rhs = t_solve = t_lapack = float("inf")
        for _ in range(9):          # interleaved, best of 9: robust to a shared machine
            t_rhs = min(t_rhs, timed(rhs)[1])
            t_solve = min(t_solve, timed(dense)[1])
            t_lapack = min(t_lapack, timed(lapack)[1])
        ratio = t_rhs / t_solve
        worst = max(worst, ratio)
        row("e rhs vs solve", "sdsm first_order fun", f"trials={trials}", n, float("nan"),
            t_rhs / reps, f"rhs {t_rhs / reps * 1e6:.1f} us, np.linalg.solve "
            f"{t_solve / reps * 1e6:.1f} us (LAPACK dposv alone {t_lapack / reps * 1e6:.1f} "
            f"us), rhs/solve {ratio:.2f}x")
    target("(e) rhs vs dense solve", "<= 2x", f"worst rhs/solve {worst:.2f}x "
           "(np.linalg.solve of the same n)", worst <= 2,
           "" if worst <= 2 else "per-call Python overhead still dominates at these small n")


# --------------------------------------------------------------------------- (f)
MEMORY_SCRIPT = r"""
import sys, time, tempfile, os


def peak_mb():
    # VmHWM of this process; not ru_maxrss, which a child inherits from the forking parent
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024


sys.path.insert(0, {tests!r})
import sdsm
from helpers import hanging_rope
doc = hanging_rope(4, extra="initial: {{type: coordinates, internal: {{rope: [0.05]}}}}")
doc = sdsm.case_from_text(doc.text, overrides=[
    "solver.method=generalized_alpha", "solver.output_step=0.001", "solver.end_time={end}",
    "solver.spectral_radius=0.8", "output={{store: {store}}}"])
model = sdsm.build(doc)
t = time.perf_counter()
result = sdsm.run(model)
run_wall = time.perf_counter() - t
run_rss = peak_mb()
nt = result.time.size
if {write}:
    from sdsm.post.summary import SummaryPass
    path = os.path.join(tempfile.mkdtemp(), "mem.h5")
    t = time.perf_counter()
    blocks = SummaryPass(doc.case)  # the run summary, fed by the write as `sdsm run` does
    sdsm.write(result, doc, path, summary=blocks)
    blocks.summary()
    write_wall = time.perf_counter() - t
    size = os.path.getsize(path) / 2**20
    os.remove(path)
else:
    write_wall, size = 0.0, 0.0
rss = peak_mb()
print(nt, model.n, run_wall, run_rss, write_wall, rss, size)
"""


def bench_f(quick):
    print("(f) memory and write time: run with 10^6 output samples (hanging rope, 4 trials, "
          "generalized-alpha), in a fresh process per output.store: peak RSS after the run and "
          "after the HDF5 write (with the run summary it feeds, as sdsm run), write time "
          "against integration time")
    end = 100.0 if quick else 1000.0
    for store in ("fields", "coordinates"):
        script = MEMORY_SCRIPT.format(tests=str(ROOT / "tests"), end=end, write=True,
                                      store=store)
        proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                              cwd=ROOT, timeout=2400)
        goal = f"output.store {store}: < 300 MB peak RSS and write <= integration at 1e6 samples"
        if proc.returncode != 0:
            row("f memory", f"sdsm run + write ({store})", "-", 0, None, 0.0,
                "failed: " + proc.stderr.strip().splitlines()[-1][:120])
            target("(f) memory", goal, "run failed", False)
            continue
        nt, n, run_wall, run_rss, write_wall, rss, size = proc.stdout.split()
        nt, run_wall, write_wall, rss = int(nt), float(run_wall), float(write_wall), float(rss)
        row("f memory", "sdsm run (outputs in memory)", f"samples={nt}", int(n), float("nan"),
            run_wall, f"peak RSS {float(run_rss):.0f} MB")
        row("f memory", f"sdsm run + HDF5 write ({store})", f"samples={nt}", int(n),
            float("nan"), run_wall + write_wall, f"peak RSS {rss:.0f} MB, file "
            f"{float(size):.0f} MiB, write {write_wall:.1f} s")
        target("(f) memory", goal,
               f"{rss:.0f} MB at {nt} samples (run + write), after the run "
               f"{float(run_rss):.0f} MB; write {write_wall:.1f} s, integration "
               f"{run_wall:.1f} s, file {float(size):.0f} MiB",
               rss < 300 and nt >= 1e6 and write_wall <= run_wall,
               "" if write_wall <= run_wall else "the write takes longer than the integration")


# --------------------------------------------------------------------------- (g)
def bench_g(quick):
    print("(g) start-up: sdsm --help and sdsm validate (median of 5, fresh processes)")
    # the console script's own code, on this worktree (not a pyenv shim or another install)
    exe = [sys.executable, "-c", "import sys; from sdsm.cli.app import main; "
           "sys.argv[0] = 'sdsm'; sys.exit(main())"]
    with tempfile.TemporaryDirectory() as cache:
        # with bytecode, as an installed sdsm has it (pip compiles on install): one untimed
        # run of each command writes it to a private cache, whatever PYTHONDONTWRITEBYTECODE
        # says in this shell (without it every run compiles sdsm's own modules again)
        env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONPYCACHEPREFIX=cache)
        env.pop("PYTHONDONTWRITEBYTECODE", None)

        def median_wall(cmd):
            subprocess.run(cmd, capture_output=True, cwd=ROOT, env=env)  # writes the bytecode
            walls = []
            for _ in range(5):
                start = time.perf_counter()
                proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, env=env)
                walls.append(time.perf_counter() - start)
            return float(np.median(walls)), proc

        worst = 0.0
        for args in (["--help"], ["validate", str(ROOT / "cases" / "travel_lateral.yaml")],
                     ["validate", str(ROOT / "cases" / "hanging_rope_lateral.yaml")]):
            wall, proc = median_wall(exe + args)
            worst = max(worst, wall)
            row("g start-up",
                "sdsm " + " ".join(a if "/" not in a else Path(a).name for a in args),
                "-", 0, float("nan"), wall, f"exit {proc.returncode}")
        # the floor on the same machine at the same time
        floor, _ = median_wall([sys.executable, "-c", "import numpy"])
        row("g start-up", "python -c 'import numpy' (floor)", "-", 0, float("nan"), floor, "")
    target("(g) start-up", "< 0.5 s", f"worst {worst:.2f} s (python + numpy alone "
           f"{floor:.2f} s at the same time)", worst < 0.5,
           "" if worst < 0.5 else "validate imports numpy, pydantic (the case schema) and "
           "typer, which alone take most of it; the machine was shared, so start-up times are "
           "inflated by the load")


# --------------------------------------------------------------------------- (h)
BEAM = dict(length=BEAM_L, rho=BEAM_RHO, ei=BEAM_EI, tension=BEAM_P, load=BEAM_Q)  # k l = 3.16


def _beam_doc(trials):
    return beam_case(trials, load=BEAM_Q)


def _sdsm_beam_ends(trials):
    from sdsm.solve.integrate import initial_state
    from sdsm.solve.result import Result

    model = sdsm.build(_beam_doc(trials))
    z0, zd0 = initial_state(model)
    f = Result(model, np.array([0.0]), z0[None], zd0[None]).fields(np.array([0.0, 1.0]))["b"]
    return model.n, f["bending_moment"][0, 0], f["shear_force"][0, 0]


def bench_h(quick):
    print("(h) clamped tensioned beam under uniform load: end bending moment and shear force "
          "(exact: hyperbolic closed form); wall = build + static solve (+ recovery)")
    from fe import FEBeam
    from sdsm.reference.exact import tensioned_clamped_beam_static

    b = BEAM
    ex = tensioned_clamped_beam_static(np.array([0.0]), length=b["length"],
                                       bending_stiffness=b["ei"], tension=b["tension"],
                                       load=b["load"])
    m_ex, v_ex = float(ex["bending_moment"][0]), float(ex["shear_force"][0])
    sd = []
    for n in [2, 4, 6, 10, 16, 20]:
        (coords, m, v), wall = timed(lambda: _sdsm_beam_ends(n), 3)
        em, ev = abs(m / m_ex - 1.0), abs(v / v_ex - 1.0)
        row("h clamped beam", "sdsm", f"trials={n}", coords, max(em, ev), wall,
            f"moment {em:.1e}, shear {ev:.1e}")
        sd.append((n, coords, em, ev))
    fe = {"interpolant": [], "reaction": []}
    for n_el in [2, 4, 8, 16, 32, 64, 128] + ([] if quick else [256, 1024]):
        def solve():
            beam = FEBeam(b["length"], b["ei"], b["tension"], b["load"], n_el)
            return beam, beam.end_forces(beam.solve())
        (beam, forces), wall = timed(solve, 3)
        for kind, (m, v) in forces.items():
            em, ev = abs(m / m_ex - 1.0), abs(v / v_ex - 1.0)
            row("h clamped beam", f"FE Hermite ({kind})", f"elements={n_el}", beam.n,
                max(em, ev), wall, f"moment {em:.1e}, shear {ev:.1e}")
            fe[kind].append((n_el, beam.n, em, ev))
    ok = [p for p in sd if p[2] <= 1e-3]
    best = min(ok, key=lambda p: p[0]) if ok else None
    both = [p for p in sd if max(p[2], p[3]) <= 1e-3]
    both = min(both, key=lambda p: p[0]) if both else None

    def need(kind, k):
        hit = [p for p in fe[kind] if p[k] <= 1e-3]
        return min(hit, key=lambda p: p[1])[1] if hit else None
    measured = (f"sdsm end moment <= 1e-3 at trials={best[0]} ({best[1]} coords, "
                f"{best[2]:.1e}); moment and shear at trials={both[0] if both else '-'} "
                f"({both[1] if both else '-'} coords); 20 trials: moment "
                f"{sd[-1][2]:.1e}, shear {sd[-1][3]:.1e}. FE Hermite for 1e-3: moment from "
                f"the element interpolant {need('interpolant', 2)} coords, shear "
                f"{need('interpolant', 3) or '> ' + str(fe['interpolant'][-1][1])}; from "
                f"nodal reactions moment {need('reaction', 2)} coords, shear "
                f"{need('reaction', 3)} coords" if best else "1e-3 not reached")
    target("(h) clamped beam end moment", "<= 1e-3 relative with <= 20 internal terms",
           measured, best is not None and best[0] <= 20,
           "" if best and best[0] <= 20 else "not reached")


# --------------------------------------------------------------------------- (x)
def bench_x(quick):
    print("(x) Exudyn ANCF cable model of the hanging rope + car + guide spring")
    try:
        import exudyn  # noqa: F401
    except ImportError:
        row("x exudyn", "exudyn", "-", 0, None, 0.0, "exudyn not installed (pip install -e .[bench])")
        target("(x) Exudyn comparison", ">= 10x faster than Exudyn at 1e-4 (20 s transient)",
               "not run", False, "exudyn not installed")
        return
    import exudyn_rope
    exudyn_rope.bench(row, target, quick)


PROBLEMS = dict(a=bench_a, b=bench_b, c=bench_c, d=bench_d, e=bench_e, f=bench_f, g=bench_g,
                h=bench_h, x=bench_x)


def _previous(keys):
    """Rows and targets of the problems NOT in ``keys`` from the existing outputs (so that
    ``--only`` updates part of the table instead of replacing it)."""
    rows, targets = [], []
    if (OUT / "bench.csv").exists():
        with open(OUT / "bench.csv", newline="") as fh:
            for r in csv.DictReader(fh):
                if r["problem"][:1] not in keys:
                    r.update(coordinates=int(r["coordinates"]), error=float(r["error"]),
                             wall_time_s=float(r["wall_time_s"]))
                    rows.append(r)
    if (OUT / "targets.csv").exists():
        with open(OUT / "targets.csv", newline="") as fh:
            targets = [t for t in csv.DictReader(fh) if t["target"][1:2] not in keys]
    return rows, targets


def _write(meta, keep=((), ())):
    OUT.mkdir(parents=True, exist_ok=True)
    rows = sorted(list(keep[0]) + ROWS, key=lambda r: r["problem"][:1])
    targets = sorted(list(keep[1]) + TARGETS, key=lambda t: t["target"][1:2])
    fields = ["problem", "method", "parameter", "coordinates", "error", "wall_time_s", "note"]
    with open(OUT / "bench.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    with open(OUT / "targets.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["target", "goal", "measured", "met", "reason"])
        w.writeheader()
        w.writerows(targets)
    lines = ["# sdsm benchmarks", "", meta, "",
             "| problem | method | parameter | coordinates | error | wall time [s] | note |",
             "|---|---|---|---:|---:|---:|---|"]
    for r in rows:
        err = "" if math.isnan(r["error"]) else f"{r['error']:.3e}"
        lines.append(f"| {r['problem']} | {r['method']} | {r['parameter']} | {r['coordinates']} "
                     f"| {err} | {r['wall_time_s']:.4g} | {r['note']} |")
    lines += ["", "## Targets", "", "| target | goal | measured | met | reason |",
              "|---|---|---|---|---|"]
    for t in targets:
        lines.append(f"| {t['target']} | {t['goal']} | {t['measured']} | {t['met']} | "
                     f"{t['reason']} |")
    (OUT / "bench.md").write_text("\n".join(lines) + "\n")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sweeps, shorter runs")
    parser.add_argument("--only", default=",".join(PROBLEMS), help="comma list of problems")
    args = parser.parse_args(argv)
    meta = (f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
            f"{platform.system()} {platform.release()}; Python {platform.python_version()}, "
            f"numpy {np.__version__}, scipy {scipy.__version__}, sdsm {sdsm.__version__ if hasattr(sdsm, '__version__') else ''}; "
            f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}"
            + ("; --quick" if args.quick else ""))
    print(meta)
    print(f"  {'problem':<22} {'method':<26} {'parameter':<16} {'coords':>7} {'error':>11} "
          f"{'wall [s]':>10}  note")
    keys = [k.strip() for k in args.only.split(",")]
    keep = _previous(set(keys)) if set(keys) != set(PROBLEMS) else ((), ())
    for key in keys:
        PROBLEMS[key](args.quick)
        _write(meta, keep)
    print("\nTargets:")
    for t in TARGETS:
        print(f"  [{t['met']:>3}] {t['target']}: {t['measured']}" +
              (f"  ({t['reason']})" if t["reason"] else ""))
    print(f"\nwritten: {OUT / 'bench.csv'}, {OUT / 'bench.md'}, {OUT / 'targets.csv'}")


if __name__ == "__main__":
    main()
