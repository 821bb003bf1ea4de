"""Benchmark (c) of issue 12: the 200-case study cases/studies/travel_bench.yaml, cases per
second case by case with the shipped method (DOP853), case by case with fixed-step
generalized_alpha, and stacked (sdsm.solve.stacked), on one worker, and stacked on two workers.

    python tests/bench/stacked.py               # medians of 3 repeats
    python tests/bench/stacked.py --repeats 1 --dop-cases 10

Each figure is end to end as ``sdsm sweep`` runs it (case text and validation in the task,
build, integration, HDF5 write of every case, summary), into a fresh directory; the line
``integration only`` times the integration alone (the same models, built once). DOP853 runs on
the first ``--dop-cases`` cases only (about 1.6 s each). Planning the study (every case
validated, built and checked in the sweep's own process before any task runs) is timed
apart, on the line ``plan``. Accuracy: the generalized_alpha runs
(step = output step, 0.05 s) against the shipped DOP853 (rtol 1e-8) on the car displacement;
stacked against case-by-case generalized_alpha on every state. Not part of the test suite.
"""
from __future__ import annotations

import argparse
import functools
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

print = functools.partial(print, flush=True)  # noqa: A001 - rows appear as measured
STUDY = ROOT / "cases" / "studies" / "travel_bench.yaml"
GA = """  - path: solver.method
    values: [generalized_alpha]
"""


def _study(method_ga: bool):
    from sdsm.batch.study import load_study, study_from_text

    if not method_ga:
        return load_study(STUDY)
    text = STUDY.read_text(encoding="utf-8").replace("parameters:\n", "parameters:\n" + GA, 1)
    return study_from_text(text, path=STUDY)


def _specs(doc, directory, cases=None):
    from sdsm.batch.manifest import write_manifest
    from sdsm.batch.study import StudyPlan, plan_study

    plan = plan_study(doc)
    if cases is not None:
        plan = StudyPlan(plan.study, plan.cases[:cases])
    return write_manifest(plan, directory)


def _reference_work(_=None) -> float:
    """Seconds of a fixed CPU-bound job (small dense solves and Python loops, like a case's)."""
    import numpy as np

    start = time.perf_counter()
    rng = np.random.default_rng(0)
    A = rng.standard_normal((40, 15, 15)) + 15 * np.eye(15)
    for _ in range(400):
        np.linalg.solve(A, A[:, :, :1])
        sum(i * i for i in range(2000))
    return time.perf_counter() - start


def headroom() -> float:
    """The parallel speedup this machine gives two processes right now: twice the time of the
    reference job alone over the time of two at once (2.0 on two idle cores; other work on the
    machine lowers it, and with it what two workers can reach)."""
    import multiprocessing

    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        alone = statistics.median(_reference_work() for _ in range(3))
        with multiprocessing.get_context("fork").Pool(2) as pool:
            pool.map(_reference_work, range(2))  # started
            t0 = time.perf_counter()
            pool.map(_reference_work, range(2), chunksize=1)
            pair = time.perf_counter() - t0
    return 2.0 * alone / pair


def sweep_rate(doc, mode: str, workers: int, cases=None) -> tuple[float, int, int]:
    """``(cases/s, cases, failed)`` of one run into a fresh directory: ``mode`` ``single``
    (every case its own task) or ``stacked`` (the sweep's groups)."""
    from sdsm.batch.summary import batch_status, summary_rows, write_summary
    from sdsm.batch.sweep import run_specs, run_unit

    with tempfile.TemporaryDirectory() as tmp:
        manifest = _specs(doc, Path(tmp) / "bench", cases)
        specs = manifest.specs()
        start, cpu = time.perf_counter(), time.process_time()
        if mode == "single":
            # every case its own unit, as the sweep runs a case of another method
            outcomes = [o for spec in specs for o in run_unit([spec])]
        else:
            outcomes = list(run_specs(specs, workers=workers))
        write_summary(manifest, summary_rows(manifest, batch_status(manifest)))
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    if workers == 1:  # in this process: its CPU time, less sensitive to other work running
        print(f"  {mode}, {len(specs)} cases: {1e3 * wall / len(specs):.1f} ms a case wall, "
              f"{1e3 * cpu / len(specs):.1f} ms CPU")
    return len(specs) / wall, len(specs), sum(o.status != "done" for o in outcomes)


def integration_rates(doc, cases=None):
    """Cases/s of the integration alone: case by case and stacked, same models (one BLAS
    thread, as in a study's worker)."""
    import numpy as np
    from threadpoolctl import threadpool_limits

    import sdsm.api as api
    from sdsm.batch.study import plan_study
    from sdsm.solve.integrate import run_group

    plan = plan_study(doc).cases[:cases]
    with threadpool_limits(limits=1, user_api="blas"):
        models = [api.build(c.doc) for c in plan]
        t0 = time.perf_counter()
        alone = [api.run(m) for m in models]
        t1 = time.perf_counter()
        group = run_group(models)
        t2 = time.perf_counter()
    dz = max(float(np.abs(g.z - a.z).max() / np.abs(a.z).max()) for g, a in zip(group, alone))
    dv = max(float(np.abs(g.zdot - a.zdot).max() / np.abs(a.zdot).max())
             for g, a in zip(group, alone))
    # against the reference implementation (one LU solve a step, as the group solves; the
    # batched variant that api.run picks for these models inverts its step matrices)
    from sdsm.solve import batched

    preferred, batched.preferred = batched.preferred, lambda model, load=None: False
    try:
        ref = [api.run(m) for m in models[:20]]
    finally:
        batched.preferred = preferred
    rz = max(float(np.abs(g.z - a.z).max() / np.abs(a.z).max()) for g, a in zip(group, ref))
    rv = max(float(np.abs(g.zdot - a.zdot).max() / np.abs(a.zdot).max())
             for g, a in zip(group, ref))
    print(f"stacked vs the reference implementation case by case (20 cases): z {rz:.1e}, "
          f"z' {rv:.1e} relative")
    return len(models) / (t1 - t0), len(models) / (t2 - t1), dz, dv, models, alone


def accuracy(models, alone, k: int = 3) -> float:
    """Largest error of the generalized_alpha car displacement against the shipped DOP853 run,
    relative to its largest value, over the first ``k`` cases."""
    import numpy as np

    import sdsm.api as api

    worst = 0.0
    for model, ga in zip(models[:k], alone[:k]):
        settings = model.meta.solver.model_copy(update={"method": "DOP853"})
        ref = api.run(model, settings)
        car = [r.bodies()["car"]["lateral"]["displacement"] for r in (ga, ref)]
        worst = max(worst, float(np.abs(car[0] - car[1]).max() / np.abs(car[1]).max()))
    return worst


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--dop-cases", type=int, default=10)
    parser.add_argument("--ga-cases", type=int, default=None,
                        help="cases of the case-by-case generalized_alpha run (default: all)")
    args = parser.parse_args(argv)
    shipped, ga = _study(False), _study(True)

    def median(fn):
        return statistics.median(fn()[0] for _ in range(args.repeats))

    print(f"load average at the start: {', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"machine headroom for two processes: x{headroom():.2f} (2.00 on two idle cores)")
    from sdsm.batch.study import plan_study

    t0 = time.perf_counter()
    cases = len(plan_study(ga).cases)
    print(f"plan: {1e3 * (time.perf_counter() - t0) / cases:.1f} ms a case ({cases} cases)")
    rows = []
    r_dop = sweep_rate(shipped, "single", 1, args.dop_cases)[0]
    rows.append(("case by case, DOP853 (as shipped)", 1, args.dop_cases, r_dop))
    print(f"measured: {rows[-1]}")
    r_ga = median(lambda: sweep_rate(ga, "single", 1, args.ga_cases))
    rows.append(("case by case, generalized_alpha", 1, args.ga_cases or 200, r_ga))
    print(f"measured: {rows[-1]}")
    r_st1 = median(lambda: sweep_rate(ga, "stacked", 1))
    rows.append(("stacked, generalized_alpha", 1, 200, r_st1))
    print(f"measured: {rows[-1]}")
    r_st2 = median(lambda: sweep_rate(ga, "stacked", 2))
    rows.append(("stacked, generalized_alpha", 2, 200, r_st2))
    print("| run | workers | cases | cases/s | x DOP853 | x case-by-case GA |", flush=True)
    print("|---|---|---|---|---|---|")
    for name, w, n, rate in rows:
        print(f"| {name} | {w} | {n} | {rate:.2f} | {rate / r_dop:.1f} | {rate / r_ga:.2f} |")
    print(f"two workers / one worker (stacked): {r_st2 / r_st1:.2f}; machine headroom now: "
          f"x{headroom():.2f}")
    single, stack, dz, dv, models, alone = integration_rates(ga)
    print(f"integration only, 200 cases: case by case {single:.1f} cases/s "
          f"({1e3 / single:.1f} ms a case), stacked {stack:.1f} cases/s ({1e3 / stack:.1f} ms a "
          f"case), x{stack / single:.1f}; stacked vs case by case (api.run): z {dz:.1e}, z' "
          f"{dv:.1e} relative")
    print(f"load average at the end: {', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"accuracy: generalized_alpha (h = 0.05 s) against DOP853 (rtol 1e-8), car "
          f"displacement: {accuracy(models, alone):.1e} of its largest value")


if __name__ == "__main__":
    main()
