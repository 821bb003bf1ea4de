"""The study commands of the ``sdsm`` command line: ``sweep``, ``batch ...`` and ``plot``.

:func:`register` adds them to the main Typer app (``sdsm.cli.app``). The conventions are those
of :mod:`sdsm.cli.common`: one-line ``error:`` messages on stderr (every message of an invalid
study, one per line) and the exit codes of :mod:`sdsm.errors`. Heavy modules are imported
inside the commands.
"""
from __future__ import annotations

import contextlib
import sys
from pathlib import Path
from typing import Optional

import typer

from sdsm.cli.common import DebugOpt, ForceOpt, debug_flag, err, guard, one_line, relative
from sdsm.cli.quick import validate_study  # noqa: F401 - `sdsm validate STUDY` (sdsm.cli.quick)

batch_app = typer.Typer(
    name="batch",
    help="Run a study as an HPC job array: plan it into a manifest, run tasks by array index "
    "(SLURM, PBS, LSF, SGE), write an sbatch script, check status and gather the summary.",
    no_args_is_help=True,
    add_completion=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

StudyArg = typer.Argument(..., help="The YAML study file.", show_default=False)
DirArg = typer.Argument(..., help="The batch directory (holds manifest.json).",
                        show_default=False)


def _guard(ctx: typer.Context, debug: bool):
    """The common guard, printing every message of a multi-error (an invalid study)."""
    return guard(debug_flag(ctx, debug), every=True)


def _shown(path: Path) -> str:
    return relative(Path(path).absolute())


def _notes(problems: list[str]) -> None:
    """The physics problems found when planning: those cases run all the same (as ``sdsm run``
    would, keeping their result up to the failure) and are recorded as failed."""
    for problem in problems:
        err(f"note: {one_line(problem)} (found when planning; the case runs up "
                    "to there and is recorded as failed)")


@contextlib.contextmanager
def _bar(enabled: bool):
    """A rich progress bar over cases on stderr (count, elapsed, ETA), or nothing."""
    if not enabled:
        yield None, None
        return
    from rich.console import Console
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                               TimeElapsedColumn, TimeRemainingColumn)

    with Progress(TextColumn("cases"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  TextColumn("ETA"), TimeRemainingColumn(), console=Console(stderr=True),
                  transient=True) as bar:
        task = bar.add_task("cases", total=None)

        def start(n: int) -> None:
            bar.update(task, total=n)

        def advance(outcome) -> None:
            bar.advance(task)

        yield start, advance


def sweep_command(
    ctx: typer.Context,
    study: Path = StudyArg,
    workers: int = typer.Option(1, "--workers", "-j", min=1,
                                help="Parallel worker processes (local pool or LocalCluster)."),
    output: Optional[Path] = typer.Option(
        None, "-o", "--output", metavar="DIR",
        help="Batch directory (default `outputs/<study name>`): manifest.json, cases/<index>.h5, "
        "summary.csv, summary.h5."),
    executor: str = typer.Option("process", "--executor",
                                 help="process: a local process pool; dask: a Dask cluster."),
    scheduler: Optional[str] = typer.Option(
        None, "--scheduler", metavar="ADDRESS",
        help="Dask scheduler address (tcp://host:8786); without it --executor dask starts a "
        "local cluster of --workers processes."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar."),
    force: bool = typer.Option(
        False, "--force",
        help="Replace a manifest.json or summary in DIR that sdsm did not write."),
    debug: bool = DebugOpt,
) -> None:
    """Run every case of a study and write one HDF5 per case plus the summary table.

    Resumable: cases whose output is complete and of the same case (case_sha256) are skipped.
    A failed case is recorded (cases/<index>.error.json) and the others go on; the last line
    says how many ran, were skipped and failed. Exits 1 when some case failed.
    """
    with _guard(ctx, debug):
        from sdsm.batch.study import load_study
        from sdsm.batch.sweep import sweep
        from sdsm.errors import CaseError

        if executor not in ("process", "dask"):
            raise CaseError(f"--executor {executor}: expected process or dask")
        if scheduler and executor != "dask":
            raise CaseError("--scheduler is only used with --executor dask")
        doc = load_study(study)
        directory = output if output is not None else Path("outputs") / doc.name
        with _bar(not quiet and sys.stderr.isatty()) as (start, advance):
            report = sweep(doc, directory, workers=workers, executor=executor,
                           scheduler=scheduler, progress=advance, on_start=start, force=force)
        _notes(report.problems)
        for outcome in sorted(report.outcomes, key=lambda o: o.index):
            if outcome.note:
                err(f"note: case {outcome.index}: {outcome.note}")
        for index in sorted(report.failed):
            outcome = report.failed[index]
            err(f"error: case {index}: {one_line(outcome.message)} "
                     f"(exit {outcome.exit_code})")
        csv_path = report.summary[0] if report.summary else None
        typer.echo(f"{_shown(directory)}: {report.line()} in {report.elapsed:.3g} s; summary "
                   f"{_shown(csv_path) if csv_path else '-'}")
        if report.failed:
            raise typer.Exit(1)


@batch_app.command("plan")
def plan_command(
    ctx: typer.Context,
    study: Path = StudyArg,
    output: Path = typer.Option(..., "-o", "--output", metavar="DIR",
                                help="Batch directory to write manifest.json into (created)."),
    force: bool = ForceOpt,
    debug: bool = DebugOpt,
) -> None:
    """Validate every case of a study and write the manifest of its tasks (nothing runs).

    An invalid case is reported with its index and message; then nothing is written.
    """
    with _guard(ctx, debug):
        from sdsm.batch.study import load_study
        from sdsm.batch.sweep import prepare

        doc = load_study(study)
        manifest = prepare(doc, output, force=force)
        _notes(manifest.problems)
        typer.echo(f"{_shown(output / 'manifest.json')}: {len(manifest.tasks)} tasks of study "
                   f"{doc.name}")


@batch_app.command("run")
def run_command(
    ctx: typer.Context,
    directory: Path = DirArg,
    index: Optional[int] = typer.Option(
        None, "--index", "-i", metavar="I",
        help="Task (or chunk) index from 0; default from SLURM_ARRAY_TASK_ID, PBS_ARRAYID, "
        "PBS_ARRAY_INDEX, LSB_JOBINDEX (1-based) or SGE_TASK_ID (1-based)."),
    chunk: Optional[int] = typer.Option(None, "--chunk", "-k", metavar="K", min=1,
                                        help="Run chunk I of K consecutive tasks."),
    log_progress: bool = typer.Option(
        False, "--log-progress",
        help="Print a plain progress line on stderr every 10 % of each task's simulated time."),
    debug: bool = DebugOpt,
) -> None:
    """Run one task (or one chunk of tasks) of a planned study; done tasks are skipped, and so
    are tasks another process is running.

    SIGTERM stops the running task with a checkpoint and a partial result (exit 75, the rest
    of the chunk is not started); running it again continues from the checkpoint. Otherwise
    exits with the exit code of the first failed task (its error is recorded too). The
    chunk's fixed-step generalized_alpha cases of one structure are integrated together
    (stacked, see ``sdsm sweep``); each still gets its own files.
    """
    with _guard(ctx, debug):
        from sdsm.batch.manifest import load_manifest, select_tasks
        from sdsm.batch.sweep import groups, run_unit
        from sdsm.batch.tasks import DONE, INTERRUPTED, RUNNING, SKIPPED, task_state
        from sdsm.solve import stop

        manifest = load_manifest(directory)
        tasks, label = select_tasks(manifest, index, chunk)
        code = 0
        pending = []
        for task in tasks:
            spec = manifest.spec(task)
            if task_state(spec)[0] == DONE:
                typer.echo(f"task {spec.index}: skipped (already done)")
                continue
            pending.append(spec)
        by_index = {spec.index: spec for spec in pending}
        # a chunk's generalized_alpha cases run as stacked groups (sdsm.batch.sweep.groups)
        for unit in groups(pending, workers=1):
            stopped = False
            for outcome in run_unit(unit, log_progress=log_progress):
                spec = by_index[outcome.index]
                if outcome.note:
                    err(f"note: task {spec.index}: {outcome.note}")
                if outcome.status == DONE:
                    typer.echo(f"task {spec.index}: done in {outcome.seconds:.3g} s -> "
                               f"{_shown(Path(spec.output))}")
                elif outcome.status == RUNNING:
                    typer.echo(f"task {spec.index}: skipped (running in another process)")
                elif outcome.status == SKIPPED:
                    typer.echo(f"task {spec.index}: skipped (already done)")
                else:
                    err(f"error: task {spec.index}: {one_line(outcome.message)}")
                    code = code or outcome.exit_code
                    if outcome.status == INTERRUPTED:
                        code = outcome.exit_code
                        stopped = True
            if stopped:
                break
            if stop.received():  # SIGTERM while a task was being written: start no other
                err(f"error: stopped by SIGTERM after task {unit[-1].index}")
                code = 75
                break
        if code:
            raise typer.Exit(code)


@batch_app.command("slurm")
def slurm_command(
    ctx: typer.Context,
    directory: Path = DirArg,
    throttle: Optional[int] = typer.Option(None, "--throttle", metavar="N", min=1,
                                           help="At most N array tasks at once (%N)."),
    time_limit: str = typer.Option("01:00:00", "--time", metavar="HH:MM:SS",
                                   help="Time limit per array task."),
    mem: str = typer.Option("2G", "--mem", help="Memory per array task (e.g. 2G, 500M)."),
    partition: Optional[str] = typer.Option(None, "--partition", "-p", help="SLURM partition."),
    chunk: Optional[int] = typer.Option(None, "--chunk", "-k", metavar="K", min=1,
                                        help="K tasks per array task (fewer, longer jobs)."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", metavar="SCRIPT",
                                          help="Script path (default DIR/job.sbatch)."),
    force: bool = ForceOpt,
    debug: bool = DebugOpt,
) -> None:
    """Write a ready sbatch script running the planned study as a SLURM job array (replacing
    only a script sdsm wrote, never through a symlink; mode 0777 & ~umask)."""
    with _guard(ctx, debug):
        from sdsm.batch.manifest import SCRIPT, load_manifest, slurm_script
        from sdsm.errors import OutputError
        from sdsm.output.atomic import write_text

        manifest = load_manifest(directory)
        text = slurm_script(manifest, throttle=throttle, time=time_limit, mem=mem,
                            partition=partition, chunk=chunk)
        target = output if output is not None else directory / "job.sbatch"
        try:
            (directory / "logs").mkdir(parents=True, exist_ok=True)
            write_text(target, text, SCRIPT, force=force, executable=True)
        except OSError as exc:
            raise OutputError(f"cannot write {target}: {exc.strerror or exc}") from None
        typer.echo(str(target))


@batch_app.command("status")
def status_command(
    ctx: typer.Context,
    directory: Path = DirArg,
    debug: bool = DebugOpt,
) -> None:
    """Count and list the done, running, missing, failed, interrupted and partial tasks of a
    batch directory (with the detail of each running, failed, interrupted or partial task).

    Interrupted tasks (SIGTERM) continue from their checkpoint when run again; failed ones
    have their error recorded.
    """
    with _guard(ctx, debug):
        from sdsm.batch.manifest import load_manifest, ranges
        from sdsm.batch.summary import batch_status

        status = batch_status(load_manifest(directory))
        typer.echo(f"{_shown(directory)}: {status.line()}")
        if status.removed:
            count = len(status.removed)
            typer.echo(f"removed {count} temporary file{'s' * (count != 1)} of killed writers: "
                       + ", ".join(p.name for p in status.removed))
        for name in status.STATES:
            typer.echo(f"{name + ':':<13}{ranges(getattr(status, name))}")
        for index in sorted(status.running + status.failed + status.interrupted
                            + status.partial):
            typer.echo(f"  {index}: {status.detail.get(index, '')}")


@batch_app.command("gather")
def gather_command(
    ctx: typer.Context,
    directory: Path = DirArg,
    force: bool = ForceOpt,
    debug: bool = DebugOpt,
) -> None:
    """Build summary.csv and summary.h5 of a batch directory.

    Running, missing, interrupted or partial tasks are reported and nothing is written (exit
    1); failed tasks are rows with status failed and their error (exit 1 too).
    """
    with _guard(ctx, debug):
        from sdsm.batch.manifest import load_manifest, ranges
        from sdsm.batch.summary import gather

        status, rows, (csv_path, _) = gather(load_manifest(directory), force=force)
        failed = [r for r in rows if r["status"] == "failed"]
        typer.echo(f"{_shown(csv_path)}: {len(rows)} rows, {len(rows) - len(failed)} done, "
                   f"{len(failed)} failed")
        if failed:
            for row in failed:
                err(f"error: task {row['index']}: {one_line(row['error'])}")
            err(f"error: {len(failed)} failed tasks ({ranges(r['index'] for r in failed)})")
            raise typer.Exit(1)


def plot_command(
    ctx: typer.Context,
    source: Path = typer.Argument(..., help="A result (.h5) or a summary (.csv or summary.h5).",
                                  show_default=False),
    x: Optional[str] = typer.Option(None, "--x", help="Summary: parameter on the x axis."),
    y: Optional[str] = typer.Option(None, "--y",
                                    help="Summary: second parameter (a line per value)."),
    metric: Optional[str] = typer.Option(None, "--metric", "-m", help="Summary: the metric."),
    output: Optional[Path] = typer.Option(
        None, "-o", "--output", metavar="DIR",
        help="Directory of the PNG files, created when missing (default: beside the input)."),
    debug: bool = DebugOpt,
) -> None:
    """Plot a result or a summary as PNG files (README "Engineering results of a run").

    A result: per rope the displacement and tension envelopes against x [m] and the tension
    at both ends against time and car position; the car acceleration with the ISO 18738-1
    measures; body responses; natural frequencies and, of a `sdsm modes -o` file, the mode
    shapes against x [m]; the resonance map. A summary: a metric against one parameter, or
    one line per value of --y against --x. -o DIR is created when missing.
    """
    with _guard(ctx, debug):
        from sdsm.batch.plot import plot_file

        for path in plot_file(source, x=x, y=y, metric=metric, directory=output):
            typer.echo(_shown(path))


def register(app: typer.Typer) -> None:
    """Add ``sweep``, ``batch`` and ``plot`` to the main app."""
    app.command("sweep")(sweep_command)
    app.add_typer(batch_app, name="batch")
    app.command("plot")(plot_command)


__all__ = ["batch_app", "register"]
