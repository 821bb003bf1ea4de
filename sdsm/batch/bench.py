"""Benchmark of the sweep machinery: cases per second and the overhead per case.

    python -m sdsm.batch.bench                         # 200 cases, 1 and 2 workers
    python -m sdsm.batch.bench --workers 2 --cases 50  # the first 50 cases only

The default study is ``cases/studies/travel_bench.yaml``: 200 variants of the travel case, cut
to the first 10 s of the trip. For each worker count the planned tasks run on the local pool
exactly as ``sdsm sweep`` runs them (into a fresh temporary directory), and the summary is
built. Reported per worker count:

- cases/s: cases / wall time of the run (pool start, all tasks, summary);
- integration: mean ``solver_wall_time`` of the cases (the time inside the integrator);
- overhead/case: wall time x workers / cases - integration, i.e. everything per case beyond the
  integration (case text and validation, build, HDF5 write, pool dispatch, summary), also as a
  percentage of the integration; ``in task`` is the part inside the worker (build, write).

Planning (validating every case) is timed separately. Not part of the test suite.
"""
from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

DEFAULT_STUDY = Path(__file__).resolve().parents[2] / "cases" / "studies" / "travel_bench.yaml"


def bench(study_path: Path, workers: int, cases: int | None, keep: Path | None = None) -> dict:
    import h5py

    from sdsm.batch.manifest import write_manifest
    from sdsm.batch.study import StudyPlan, load_study, plan_study
    from sdsm.batch.summary import batch_status, summary_rows, write_summary
    from sdsm.batch.sweep import run_specs

    doc = load_study(study_path)
    t0 = time.perf_counter()
    plan = plan_study(doc)
    plan_seconds = time.perf_counter() - t0
    planned = len(plan.cases)
    if cases is not None:
        plan = StudyPlan(plan.study, plan.cases[:cases])
    with tempfile.TemporaryDirectory(dir=keep) as tmp:
        manifest = write_manifest(plan, Path(tmp) / "bench")
        specs = manifest.specs()
        start = time.perf_counter()
        outcomes = list(run_specs(specs, workers=workers))
        rows = summary_rows(manifest, batch_status(manifest))
        write_summary(manifest, rows)
        wall = time.perf_counter() - start
        failed = [o for o in outcomes if o.status != "done"]
        integration = []
        for spec in specs:
            if Path(spec.output).exists():
                with h5py.File(spec.output, "r") as f:
                    integration.append(float(f.attrs["solver_wall_time"]))
    n = len(specs)
    mean_integration = statistics.fmean(integration) if integration else float("nan")
    in_task = statistics.fmean(o.seconds - o.solver_seconds for o in outcomes
                               if o.status == "done")
    overhead = wall * workers / n - mean_integration
    return {"workers": workers, "cases": n, "failed": len(failed), "wall": wall,
            "cases_per_s": n / wall, "integration": mean_integration, "overhead": overhead,
            "overhead_pct": 100.0 * overhead / mean_integration, "in_task": in_task,
            "plan_per_case": plan_seconds / planned}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="python -m sdsm.batch.bench", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--study", type=Path, default=DEFAULT_STUDY)
    parser.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    parser.add_argument("--cases", type=int, default=None,
                        help="run only the first N cases (default: all)")
    parser.add_argument("--cases-1", type=int, default=None, dest="cases_one",
                        help="cases for the 1-worker run only (default: --cases)")
    args = parser.parse_args(argv)
    print(f"study {args.study}")
    print(f"{'workers':>7} {'cases':>5} {'wall [s]':>9} {'cases/s':>8} {'integr. [s]':>11} "
          f"{'overhead/case [s]':>17} {'[% integr.]':>11} {'in task [s]':>11} {'failed':>6}")
    for w in (int(v) for v in args.workers.split(",")):
        n = args.cases_one if (w == 1 and args.cases_one) else args.cases
        r = bench(args.study, w, n)
        print(f"{r['workers']:>7} {r['cases']:>5} {r['wall']:>9.1f} {r['cases_per_s']:>8.3f} "
              f"{r['integration']:>11.3f} {r['overhead']:>17.3f} {r['overhead_pct']:>11.2f} "
              f"{r['in_task']:>11.3f} {r['failed']:>6}", flush=True)
    print(f"planning (validate every case): {r['plan_per_case'] * 1e3:.1f} ms per case")


if __name__ == "__main__":
    main()
