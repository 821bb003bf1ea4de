"""Running a study: plan it into a batch directory, run the pending tasks on a local process
pool or a Dask cluster, and build the summary.

Every task runs :func:`sdsm.batch.tasks.run_task` in a worker process and writes only its own
files; metrics come from the written files, so the executor does not change a number.

Stacked studies: the pending cases whose method is fixed-step ``generalized_alpha`` go to the
workers in groups (:func:`groups`), and a worker integrates the cases of a group that share their
structure together (:func:`sdsm.batch.tasks.run_group`: groups of at least two cases of one
structural signature are stacked, every other case runs case by case); each case still gets its
own result file, written as a single run writes it. Every other case is a task of its own.
"""
from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

from sdsm.batch.manifest import Manifest, check_same_study, write_manifest
from sdsm.batch.study import StudyDocument, one_blas_thread, plan_study
from sdsm.batch.summary import batch_status, summary_rows, write_summary
from sdsm.batch.tasks import (DONE, EXIT_INTERNAL, FAILED, INTERRUPTED, RUNNING, SKIPPED,
                              TaskOutcome, TaskSpec, run_group, run_task, stackable, task_state)
from sdsm.errors import Interrupted, SdsmError
from sdsm.solve import stop as _stop

EXECUTORS = ("process", "dask")
MAX_GROUP = 128
"""Most cases a worker stacks at once: bounds the memory of a group's stacked arrays and
output rows, and the cases an interruption leaves to continue."""
LOST = "worker process lost"
_LOST_DETAIL = ("a process of the pool ended abruptly (killed) before this case finished; "
                "it left a checkpoint or nothing, run the sweep again to continue")


class SweepInterrupted(SdsmError):
    """SIGTERM stopped the sweep, or a worker process was lost (killed): the running cases left
    checkpoints or nothing (exit code 75); running the sweep again continues them."""

    exit_code = 75


@dataclass
class SweepReport:
    """What a sweep did."""

    directory: Path
    total: int
    ran: list[int] = field(default_factory=list)
    skipped: list[int] = field(default_factory=list)
    failed: dict[int, TaskOutcome] = field(default_factory=dict)
    interrupted: list[int] = field(default_factory=list)
    running: list[int] = field(default_factory=list)  # run by another process meanwhile
    outcomes: list[TaskOutcome] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)  # physics problems found when planning
    elapsed: float = 0.0
    summary: tuple[Path, Path] | None = None

    def line(self) -> str:
        return (f"{self.total} cases: {len(self.ran)} ran, {len(self.skipped)} skipped, "
                f"{len(self.failed)} failed")


def prepare(doc: StudyDocument, directory: str | Path, *, force: bool = False) -> Manifest:
    """Validate every case and write the manifest into ``directory``."""
    check_same_study(directory, doc)
    plan = plan_study(doc)
    return write_manifest(plan, directory, force=force)


def sweep(doc: StudyDocument, directory: str | Path, *, workers: int = 1,
          executor: str = "process", scheduler: Optional[str] = None,
          progress: Optional[Callable[[TaskOutcome], None]] = None,
          on_start: Optional[Callable[[int], None]] = None,
          force: bool = False) -> SweepReport:
    """Run every case of the study not already done in ``directory`` and write the summary.

    Parameters
    ----------
    workers : int
        Worker processes of the local pool (1: in this process), or of a local Dask cluster
        when ``executor='dask'`` and no scheduler is given.
    executor : {'process', 'dask'}
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``).
    progress : callable, optional
        Called with each finished task's outcome.
    on_start : callable, optional
        Called with the number of tasks to run, before the first starts.
    """
    if executor not in EXECUTORS:
        from sdsm.errors import CaseError

        raise CaseError(f"--executor {executor}: expected one of {', '.join(EXECUTORS)}")
    start = time.perf_counter()
    # absolute here, on the client: the workers of a Dask cluster run in directories of their
    # own, where a relative path would name other files
    given, directory = directory, Path(os.path.abspath(directory))
    manifest = prepare(doc, directory, force=force)
    specs = manifest.specs()
    report = SweepReport(directory=directory, total=len(specs), problems=manifest.problems)
    pending = []
    for spec in specs:
        state, _ = task_state(spec)
        if state == DONE:
            report.skipped.append(spec.index)
        else:
            pending.append(spec)
    if on_start is not None:
        on_start(len(pending))
    # closed below: a pool's or cluster's work still queued is cancelled
    units = run_units(pending, workers=workers, executor=executor, scheduler=scheduler)
    try:
        for unit in units:
            stopping = False
            for outcome in unit:  # a stacked group's cases all count, also when stopped
                report.outcomes.append(outcome)
                if outcome.status == DONE:
                    report.ran.append(outcome.index)
                elif outcome.status == INTERRUPTED:
                    report.interrupted.append(outcome.index)
                    stopping = stopping or _stop.received()
                elif outcome.status == RUNNING:
                    report.running.append(outcome.index)
                elif outcome.status == SKIPPED:
                    report.skipped.append(outcome.index)
                else:
                    report.failed[outcome.index] = outcome
                if progress is not None:
                    progress(outcome)
            if stopping:
                break  # asked to stop: start no other unit
    finally:
        units.close()
    report.ran.sort()
    if report.interrupted or _stop.received():
        from sdsm.batch.manifest import ranges

        cause = ("SIGTERM" if _stop.received() else
                 "a worker process was lost" if any(o.message.startswith(LOST)
                                                    for o in report.outcomes) else "stopped")
        raise SweepInterrupted(f"{given}: interrupted ({cause}); "
                               f"{len(report.interrupted)} cases interrupted "
                               f"({ranges(report.interrupted)}), {len(report.ran)} ran; run "
                               "the sweep again to continue")
    rows = summary_rows(manifest, batch_status(manifest))
    for row in rows:  # a metric that cannot be computed fails its case too
        if row["status"] == FAILED and row["index"] not in report.failed:
            index = row["index"]
            report.failed[index] = TaskOutcome(index, FAILED, row["error"], row["exit_code"])
            for group in (report.ran, report.skipped):
                if index in group:
                    group.remove(index)
    report.summary = write_summary(manifest, rows, force=force)
    report.elapsed = time.perf_counter() - start
    return report


def method_of(spec: TaskSpec) -> str:
    """The integration method of the planned case ``spec`` (its ``solver.method`` override, else
    the base case's; the case was validated when planned)."""
    import json

    for text in reversed(spec.overrides):
        path, _, value = text.partition("=")
        if path.strip() == "solver.method":
            return str(json.loads(value)) if value.strip().startswith('"') else value.strip()
    import yaml

    data = yaml.safe_load(spec.base_text)
    solver = data.get("solver", {}) if isinstance(data, dict) else {}
    return str(solver.get("method", "DOP853")) if isinstance(solver, dict) else "DOP853"


def groups(specs: list[TaskSpec], workers: int = 1) -> list[list[TaskSpec]]:
    """The units of work of a sweep, in order: the stackable cases
    (:func:`sdsm.batch.tasks.stackable`) in groups of about equal size, at least ``workers``
    groups when there are that many cases and at most :data:`MAX_GROUP` cases each; every
    other case alone."""
    stack = [s for s in specs if stackable(method_of(s))]
    units = [[s] for s in specs if not stackable(method_of(s))]
    if stack:
        count = max(min(max(1, workers), len(stack)), -(-len(stack) // MAX_GROUP))
        size = -(-len(stack) // count)
        units = [stack[i: i + size] for i in range(0, len(stack), size)] + units
    return units


def run_unit(unit: list[TaskSpec], log_progress: bool = False) -> list[TaskOutcome]:
    """The outcomes of one unit of :func:`groups`: a single case by :func:`run_task`, a group by
    :func:`sdsm.batch.tasks.run_group`.

    A unit runs with one BLAS thread (``threadpoolctl``): a study's parallelism is its worker
    processes, one per core, and a case's matrices are far too small to gain from threads,
    whose wake-ups on a busy machine cost more than the products they split."""
    with one_blas_thread():
        if len(unit) == 1:
            return [run_task(unit[0], log_progress)]
        return run_group(unit, log_progress)


def run_specs(specs: list[TaskSpec], *, workers: int = 1, executor: str = "process",
              scheduler: Optional[str] = None):
    """Yield the outcome of every task as it finishes (in completion order; the cases of a
    stacked group together)."""
    for outcomes in run_units(specs, workers=workers, executor=executor, scheduler=scheduler):
        yield from outcomes


def run_units(specs: list[TaskSpec], *, workers: int = 1, executor: str = "process",
              scheduler: Optional[str] = None):
    """Yield the outcomes of every unit of work (:func:`groups`) as it finishes, one list a
    unit (in completion order): a stacked group's cases come together, so that a stop seen
    after one of them still reports them all."""
    if not specs:
        return
    units = groups(specs, workers)
    if executor == "dask":
        yield from _run_dask(units, workers=workers, scheduler=scheduler)
        return
    if workers <= 1:
        for unit in units:
            outcomes = run_unit(unit)
            yield outcomes
            if any(o.status == INTERRUPTED for o in outcomes) or _stop.received():
                return
        return
    yield from _run_pool(units, workers)


POOL_PRELOAD = ("sdsm.batch.sweep", "sdsm.api", "sdsm.output.hdf5", "sdsm.runner",
                "sdsm.solve.integrate", "sdsm.solve.integrators", "sdsm.solve.stacked",
                "sdsm.post.evaluate", "sdsm.output.netcdf", "threadpoolctl")
"""What the pool's fork server imports once for all its workers: every module a unit of work
imports (else each worker imports the run path on its own, about 0.45 s of CPU each on the
2-core test machine, serial with the other worker's on a busy machine)."""


def _run_pool(units: list[list[TaskSpec]], workers: int):
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    # forkserver: workers fork from a clean server process that has the solver imported
    # (fast start, no threads inherited from this process); spawn where it is not available
    try:
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(list(POOL_PRELOAD))
    except ValueError:
        context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=min(workers, len(units)), mp_context=context) as pool:
        futures = {pool.submit(_pool_task, unit): unit for unit in units}
        try:
            for future in as_completed(futures):
                unit = futures[future]
                try:
                    yield future.result()
                except BrokenProcessPool:  # not these tasks' failure: they run again
                    yield [TaskOutcome(spec.index, INTERRUPTED, f"{LOST}: {_LOST_DETAIL}",
                                       Interrupted.exit_code) for spec in unit]
                except Exception as exc:  # noqa: BLE001
                    yield [_lost(spec, f"{type(exc).__name__}: {exc}") for spec in unit]
        except BaseException:
            for future in futures:
                future.cancel()
            raise


def _pool_task(unit: list[TaskSpec]) -> list[TaskOutcome]:
    """:func:`run_unit` in a pool worker. A worker that received SIGTERM (the pool terminates
    its workers so when one of them was lost, and waits for them to end) starts no other case
    and ends shortly after handing back its outcome: its case stops cleanly with a checkpoint
    first, where the worker of a plain pool would take the next case or wait for one."""
    if _stop.received():
        return [TaskOutcome(spec.index, INTERRUPTED, "not started: the worker received SIGTERM",
                            Interrupted.exit_code) for spec in unit]
    try:
        return run_unit(unit)
    finally:
        if _stop.received():
            _end_soon()


def _end_soon(delay: float = 0.5) -> None:
    """End this worker process ``delay`` seconds from now (its outcome is sent meanwhile)."""
    import os
    import threading

    def end() -> None:
        time.sleep(delay)
        os._exit(Interrupted.exit_code)

    threading.Thread(target=end, name="sdsm-worker-end", daemon=True).start()


def _lost(spec: TaskSpec, message: str) -> TaskOutcome:
    """Record a task whose worker was lost (the task itself could not record its error)."""
    from sdsm.batch.tasks import write_json

    text = f"internal error: {' '.join(message.split())}"
    try:
        write_json(Path(spec.error_path), {"index": spec.index, "case_sha256": spec.case_sha256,
                                            "overrides": list(spec.overrides), "message": text,
                                            "exit_code": EXIT_INTERNAL})
    except OSError:
        pass
    return TaskOutcome(spec.index, FAILED, text, EXIT_INTERNAL)


def _run_dask(units: list[list[TaskSpec]], *, workers: int, scheduler: Optional[str]):
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        from sdsm.errors import SdsmError

        raise SdsmError("--executor dask needs dask.distributed: pip install 'sdsm[dask]'") \
            from None
    cluster = None
    if scheduler:
        client = Client(scheduler, timeout="30s")
    else:
        cluster = LocalCluster(n_workers=max(1, workers), threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        futures = client.map(run_unit, units, pure=False, key=[
            f"sdsm-task-{unit[0].study_sha256[:8]}-{unit[0].index}-{time.time_ns()}"
            for unit in units])
        by_key = {f.key: u for f, u in zip(futures, units)}
        for future in as_completed(futures):
            unit = by_key[future.key]
            try:
                yield future.result()
            except Exception as exc:  # noqa: BLE001 - a lost worker
                yield [_lost(spec, f"dask: {type(exc).__name__}: {exc}") for spec in unit]
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
