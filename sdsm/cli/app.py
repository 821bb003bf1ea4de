"""The ``sdsm`` command line: a thin layer over :mod:`sdsm.api`.

Commands: ``run``, ``validate``, ``check``, ``modes``, ``schema``, ``export``
(and ``--version``). Heavy modules are imported inside the commands. Errors of the pipeline
(:class:`sdsm.errors.SdsmError`) print ``error: <message>`` on stderr and exit with the error's
``exit_code``; unexpected exceptions exit 70 and Ctrl-C exits 130. ``--debug`` (before or
after the command name) adds the traceback.

Exit codes: 0 success, 1 other sdsm error (and files that fail ``sdsm check``), 2 invalid case
or model (and command-line usage errors), 3 physics error during the run, 4 output not
writable (or refused: a symlink, special file or file not ours at the path), 6 an
engineering check of ``sdsm run --strict`` failed (the result is written), 70 internal
error, 75 run stopped by SIGTERM with a checkpoint (continue with ``--resume``), 130
interrupted (Ctrl-C), 141 stdout closed by its reader (``| head``), 143 terminated by SIGTERM
outside an integration.
"""
from sdsm.cli import process, quick

if __name__ == "__main__":  # `python -m sdsm.cli.app`: a signal while starting ends quietly
    process.early_signals()

import contextlib  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import List, Optional  # noqa: E402

import typer  # noqa: E402
from typer.core import TyperGroup  # noqa: E402

from sdsm.cli.common import (  # noqa: E402
    EXIT_INTERRUPTED, EXIT_TERMINATED, DebugOpt, ForceOpt, RunStrictOpt, SetOpt, StrictOpt,
    debug_flag, err, guard, one_line, relative, strict_failure, summary_text,
)


DEFAULT_SCHEMA_PATH = Path("schemas") / "case.schema.json"


class _Group(TyperGroup):
    """Plain click help, but each command's whole first sentence, wrapped (click cuts it to
    the line with "...")."""

    def format_commands(self, ctx, formatter) -> None:
        rows = []
        for name in self.list_commands(ctx):
            command = self.get_command(ctx, name)
            if command is not None and not command.hidden:
                rows.append((name, command.get_short_help_str(limit=10_000)))
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


app = typer.Typer(
    cls=_Group,
    name="sdsm",
    help="Vibration of length-variant structures (elevator ropes, cars, sheaves) by the spatial "
    "discretization and substructure method, driven by YAML case files.",
    epilog="Exit codes: 0 ok; 1 other error or a file failing `sdsm check`; 2 invalid case; "
    "3 physics error (the result up to it is kept, complete = false); 4 output not writable or "
    "refused; 6 `sdsm run --strict`: an engineering check failed (traction lost, safety factor "
    "below the required one, compression; the result is written); "
    "70 internal error; 75 stopped by SIGTERM with a checkpoint (continue with `sdsm run "
    "--resume`); 130 Ctrl-C; 141 stdout closed (`| head`); 143 SIGTERM outside an integration.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    # plain click help: typer's rich help formatter imports most of rich (markdown, pygments,
    # tracebacks), which took three quarters of `sdsm --help` (start-up, issue 5)
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)

# --------------------------------------------------------------------------- options
CaseArg = typer.Argument(..., help="The YAML case file.", show_default=False)


def _version(value: bool) -> None:
    if value:
        from sdsm._version import __version__

        typer.echo(f"sdsm {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    ctx: typer.Context,
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="Print the version and exit."),
    debug: bool = typer.Option(False, "--debug", help="Show the traceback of errors."),
) -> None:
    ctx.obj = {"debug": debug}
    if ctx.invoked_subcommand != "validate":  # the others may write files or start threads
        process.forbid_quick_exit()
        process.started()


# --------------------------------------------------------------------------- run
@app.command()
def run(
    ctx: typer.Context,
    case: Path = CaseArg,
    output: Optional[Path] = typer.Option(
        None, "-o", "--output", metavar="OUT.h5",
        help="Result file (default: output.path of the case, else `outputs/<name>.h5`). Its "
        "directory must exist (outputs/ is created for the default).",
    ),
    overrides: Optional[List[str]] = SetOpt,
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar."),
    resume: bool = typer.Option(
        False, "--resume",
        help="Continue from the checkpoint OUT.h5.ckpt that an interrupted run left (refused "
        "when it belongs to another case text or sdsm version)."),
    log_progress: bool = typer.Option(
        False, "--log-progress",
        help="Print a plain progress line on stderr every 10 % of the simulated time (for "
        "batch logs)."),
    strict: bool = RunStrictOpt,
    force: bool = typer.Option(
        False, "--force",
        help="Replace an existing regular file at OUT.h5 (or OUT.h5.ckpt) that is not an sdsm "
        "result (checkpoint), and start again although a checkpoint exists."),
    debug: bool = DebugOpt,
) -> None:
    """Integrate a case and write the HDF5 result.

    Prints one summary line on stdout, then one line per engineering result that applies
    (traction, compression, ride quality), then the run summary
    (sdsm.post.summary): peak rope sway relative to the building, peak car acceleration
    (lateral, axial), minimum and maximum end tensions, minimum tension along each rope,
    safety factors and traction margins, each with where and when, and `ok` or `FAIL` where
    a limit exists; a progress bar on stderr when it is a terminal.
    SIGTERM (a scheduler's time limit or preemption) stops the integration between two steps,
    writes the checkpoint OUT.h5.ckpt and the partial result (complete = false) and exits 75;
    `--resume` continues; SIGTERM while the result is written saves the finished integration
    as the checkpoint (exit 75; `--resume` only writes the result). A physics error keeps the
    result up to that point (complete = false) and exits 3. An existing checkpoint is not
    replaced without --resume or --force; only sdsm results are replaced without --force.
    Plausibility warnings are printed on stderr (`warning: ...`) and recorded in the result;
    `--strict` refuses the case instead (exit 2). A failed engineering check (traction
    lost, a safety factor below the required one, compression in a rope) prints `FAIL` on its
    summary line and exits 0, with `--strict` 6 (the result is written either way). An
    invalid case gets every error on stderr, as `sdsm validate` prints them.
    """
    with guard(debug_flag(ctx, debug), every=True):
        import sdsm.api as api
        from sdsm.case.locate import located
        from sdsm.post.summary import SummaryPass, run_summary

        doc = api.load_case(case, overrides or ())
        blocks = SummaryPass(doc.case)  # fed the blocks the result is written from
        settings = doc.case.solver
        with located(doc), _progress(settings.start_time, settings.end_time,
                                     enabled=not quiet and sys.stderr.isatty(),
                                     log=log_progress) as progress:
            written, result = api.run_case(
                doc, output, resume=resume, progress=progress, strict=strict, force=force,
                warn=lambda text: err(f"warning: {one_line(text)}"), summary=blocks)
        stats = result.stats
        shown = output if output is not None else relative(written)
        typer.echo(
            f"{shown}: {stats.get('n_coordinates', '?')} coordinates, "
            f"{result.time[-1] - result.time[0]:g} s simulated in "
            f"{stats.get('wall_time', float('nan')):.3g} s wall time, "
            f"{stats.get('nfev', 0)} function evaluations ({stats.get('method', '?')})"
            + (" (resumed)" if resume else "")
        )
        from sdsm.post.evaluate import file_summary_lines

        for line in file_summary_lines(written):
            typer.echo(f"  {line}")
        summary = blocks.summary() if blocks.complete else run_summary(result, doc.case)
        for line in summary.lines:
            typer.echo(f"  {summary_text(line)}")
        if strict and summary.failures:
            raise strict_failure(summary)


@contextlib.contextmanager
def _progress(t0: float, t1: float, *, enabled: bool, log: bool = False):
    """A rich progress bar on stderr over simulated time, plain lines (``log``) or nothing
    (yields the callback)."""
    if log:
        from sdsm.runner import progress_lines

        yield progress_lines(t0, t1)
        return
    if not enabled:
        yield None
        return
    from rich.console import Console
    from rich.progress import (BarColumn, Progress, TextColumn, TimeElapsedColumn,
                               TimeRemainingColumn)

    span = max(t1 - t0, 1e-300)
    with Progress(TextColumn("[progress.description]{task.description}"), BarColumn(),
                  TextColumn("t = {task.fields[t]:.4g} s"), TimeElapsedColumn(),
                  TimeRemainingColumn(), console=Console(stderr=True),
                  transient=True) as bar:
        task = bar.add_task("integrating", total=span, t=t0)

        def update(t: float) -> None:
            bar.update(task, completed=min(max(t - t0, 0.0), span), t=t)

        yield update


# --------------------------------------------------------------------------- validate
@app.command()
def validate(
    ctx: typer.Context,
    cases: List[Path] = typer.Argument(..., help="Case or study files to check.",
                                       show_default=False),
    overrides: Optional[List[str]] = SetOpt,
    strict: bool = StrictOpt,
    debug: bool = DebugOpt,
) -> None:
    """Check case files (or study files: each of their cases) without integrating them.

    Loads and builds each case and checks lengths and tensions over the run. Prints
    `ok  <file>` for each good file (`ok  <study> case I (...)` for each good case of a
    study; --set applies to its base case) and every error of the others on stderr; exits
    with the exit code of the first failure. Plausibility warnings (values far outside typical
    elevator ranges, a stiff model under an explicit method) are printed on stderr as
    `warning: ...`; `--strict` makes them errors (exit 2).
    """
    try:
        code = quick.validate_files(cases, tuple(overrides or ()), strict,
                                    debug_flag(ctx, debug))
    except quick.Exit as exc:
        raise typer.Exit(exc.code) from None
    if code:
        raise typer.Exit(code)


# --------------------------------------------------------------------------- check
@app.command("check")
def check_files(
    ctx: typer.Context,
    files: List[Path] = typer.Argument(..., help="Result files (.h5) to verify.",
                                       show_default=False),
    debug: bool = DebugOpt,
) -> None:
    """Verify result files: an sdsm result, complete, case hash matching the stored case text,
    every dataset readable and as long as the time axis.

    Prints one line per file, `STATUS  FILE: detail`, with STATUS ok, incomplete (an
    interrupted or failed run), corrupt, truncated, foreign or missing. Exits 1 when any file
    is not ok. Temporary files that killed writers left beside a FILE are removed (a note).
    """
    with guard(debug_flag(ctx, debug)):
        from sdsm.output.integrity import check_file, remove_stale_beside

        bad = 0
        for path in files:
            verdict = check_file(path)
            typer.echo(verdict.line())
            note = remove_stale_beside(path)
            if note:
                err(f"note: {note}")
            bad += not verdict.ok
        if bad:
            err(f"error: {bad} of {len(files)} files are not complete, valid sdsm results")
            raise typer.Exit(1)


# --------------------------------------------------------------------------- modes
@app.command()
def modes(
    ctx: typer.Context,
    case: Path = CaseArg,
    at: Optional[float] = typer.Option(
        None, "--at", metavar="T", help="Time [s] of the frozen system (default: start time)."),
    count: Optional[int] = typer.Option(
        None, "--count", "-n", min=1, help="Number of modes (default: modes.count of the case)."),
    along: Optional[str] = typer.Option(
        None, "--along", metavar="T0:T1:N",
        help="Frequencies at N times from T0 to T1 [s] (a frequency map along the trip)."),
    transport: str = typer.Option(
        "full", "--transport", metavar="full|frozen",
        help="full: the equations of motion at the time, with the material speed's gyroscopic "
        "and convective terms, the length rate and damping (damped frequencies and damping "
        "ratios); frozen: the configuration held still, undamped (the stationary frequencies)."),
    excite: Optional[List[str]] = typer.Option(
        None, "--excite", metavar="F|laws",
        help="With --along: an excitation frequency [Hz] (repeat for more), or 'laws' for the "
        "case's harmonic laws (building sway): report every crossing of the tracked modes."),
    band: Optional[float] = typer.Option(
        None, "--band", metavar="B",
        help="Relative half-width of each excitation band [f (1 - B), f (1 + B)] [-] "
        "(default 0.05: +-5 %)."),
    as_json: bool = typer.Option(False, "--json", help="Print JSON instead of a table."),
    overrides: Optional[List[str]] = SetOpt,
    output: Optional[Path] = typer.Option(
        None, "-o", "--output", metavar="OUT.h5",
        help="Also write an HDF5 file with the root attributes and /modes (or /frequency_map): "
        "the frequencies, the shapes in the generalized coordinates and in physical ones "
        "(displacement against x [m] along every rope and beam, every body's motion)."),
    points: Optional[int] = typer.Option(
        None, "--points", metavar="N", min=2, max=10001,
        help="With -o: grid points along each rope and beam for the physical mode shapes "
        "(default: output.grid / output.grid_points of the case)."),
    force: bool = ForceOpt,
    debug: bool = DebugOpt,
) -> None:
    """Natural frequencies of the system at one instant, or along the trip (the modes tracked
    by shape, labelled, and their crossings of excitation frequencies: a resonance map)."""
    with guard(debug_flag(ctx, debug)):
        import sdsm.api as api
        from sdsm.errors import CaseError
        from sdsm.output.hdf5 import resolve_output, write_modes
        from sdsm.solve.modal import TRANSPORT

        if transport not in TRANSPORT:
            raise CaseError(f"--transport {transport}: expected {' or '.join(TRANSPORT)}")
        if points is not None and (along is not None or output is None):
            raise CaseError("--points: the grid of the mode shapes written by -o OUT.h5 at one "
                            "instant (not with --along)" if along is not None else
                            "--points: the grid of the mode shapes written by -o OUT.h5; give -o")
        if along is None and (excite or band is not None):
            raise CaseError(f"{'--excite' if excite else '--band'}: a resonance map needs "
                            "--along T0:T1:N (the times of the trip)")
        if band is not None:
            from sdsm.solve.resonance import check_band

            check_band(band)
        doc = api.load_case(case, overrides or ())
        model = api.build(doc)
        t0, t1 = model.t_span
        if along is not None:
            _modes_along(doc, model, along, at, count, as_json, output, force, transport,
                         excite or (), band)
            return
        if at is not None and not t0 <= at <= t1:
            raise CaseError(f"--at {at:g}: outside the run [{t0:g}, {t1:g}] s of the case "
                            "(change it with --set solver.end_time=... or solver.start_time)")
        target = resolve_output(doc, output, force=force) if output is not None else None
        from sdsm.case.locate import located

        with located(doc):
            result = api.modes(model, at=at, count=count, transport=transport)
        wanted = count or doc.case.modes.count
        if result.omega.size < wanted:
            err(f"note: {wanted} modes asked for ({'--count' if count else 'modes.count'}), "
                f"the model has {model.n} independent coordinates: {result.omega.size} modes")
        if as_json:
            typer.echo(json.dumps({
                "case": doc.case.name,
                "time": float(result.time),
                "transport": result.transport,
                "frequency_hz": [float(v) for v in result.frequency],
                "omega_rad_s": [float(v) for v in result.omega],
                "damping_ratio": [float(v) for v in result.damping_ratio],
            }))
        else:
            typer.echo(f"{doc.case.name}: {result.omega.size} modes of the system at "
                       f"t = {result.time:g} s ({_TRANSPORT_NOTE[transport]})")
            typer.echo(f"{'mode':>4}  {'frequency [Hz]':>16}  {'omega [rad/s]':>16}  "
                       f"{'damping ratio':>14}")
            for k, (fr, om, zeta) in enumerate(
                    zip(result.frequency, result.omega, result.damping_ratio), start=1):
                typer.echo(f"{k:>4}  {fr:>16.8g}  {om:>16.8g}  {zeta:>14.6g}")
        if target is not None:
            from sdsm.post.mode_shapes import mode_shapes

            with located(doc):
                shapes = mode_shapes(model, result, points)
            write_modes(result, doc, target, force=force, mode_shapes=shapes)
            err(f"wrote {output}")


_TRANSPORT_NOTE = {"full": "transport full: with the transport terms and damping",
                   "frozen": "transport frozen: held still, undamped"}


def _along_times(text: str, span, case, count: int) -> "list[float]":
    from sdsm.case.budget import check_along
    from sdsm.errors import CaseError

    parts = text.split(":")
    try:
        a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
        if len(parts) != 3:
            raise ValueError
    except (ValueError, IndexError):
        raise CaseError(f"--along {text}: expected T0:T1:N, e.g. 0:60:31") from None
    if n < 2 or not span[0] <= a < b <= span[1]:
        raise CaseError(f"--along {text}: need N >= 2 and {span[0]:g} <= T0 < T1 <= "
                        f"{span[1]:g} s (the run of the case)")
    check_along(case, n, count)
    return [a + (b - a) * k / (n - 1) for k in range(n)]


def _modes_along(doc, model, along, at, count, as_json, output, force=False,
                 transport="full", excite=(), band=None) -> None:
    from sdsm.errors import CaseError
    from sdsm.output.hdf5 import resolve_output, write_frequency_map
    from sdsm.solve import resonance

    if at is not None:
        raise CaseError("--at and --along exclude each other: give one")
    times = _along_times(along, model.t_span, doc.case, count or doc.case.modes.count)
    band = resonance.DEFAULT_BAND if band is None else band
    excitations = resonance.excitations(doc.case, excite)
    if excitations and not resonance.lengths_change(model, times):
        raise CaseError(f"--excite: no length changes over --along {along} (a resonance map "
                        "follows the frequencies as a rope's length changes; give times of "
                        "the trip, or a case with a length law)")
    target = resolve_output(doc, output, force=force) if output is not None else None
    from sdsm.case.locate import located

    with located(doc):
        rmap = resonance.resonance_map(model, times, count, transport)
    omega = rmap.ascending
    hz = omega / (2.0 * math.pi)
    found = resonance.crossings(rmap, excitations, band) if excitations else []
    low = float(rmap.mac.min()) if rmap.mac.size else 1.0
    if as_json:
        typer.echo(json.dumps({
            "case": doc.case.name, "times": times, "transport": transport,
            "frequency_hz": hz.tolist(), "omega_rad_s": omega.tolist(),
            "position_name": rmap.position_name, "position_m": rmap.position.tolist(),
            "lengths_m": {name: rmap.lengths[:, k].tolist()
                          for k, name in enumerate(rmap.length_names)},
            "tracks": {"labels": list(rmap.track_labels),
                       "frequency_hz": rmap.frequency.tolist(),
                       "damping_ratio": rmap.damping_ratio.tolist(),
                       "label": rmap.labels.tolist(), "mac": rmap.mac.tolist()},
            "band": band if excitations else None,
            "crossings": [_crossing_json(c, rmap) for c in found]}))
    else:
        typer.echo(f"{doc.case.name}: natural frequencies [Hz] along the run "
                   f"({_TRANSPORT_NOTE[transport]})")
        typer.echo(f"tracked by shape (MAC between neighbouring times, lowest {low:.3g}); "
                   f"position: {rmap.position_name}")
        names = [n + " [m]" for n in rmap.length_names]
        wide = [max(12, len(n)) for n in names]
        heads = [f"{n:>{w}}" for n, w in zip(names, wide)]
        tracks = [max(12, len(lab)) for lab in rmap.track_labels]
        typer.echo(f"{'t [s]':>10}  {'position [m]':>12}  " + "  ".join(
            heads + [f"{lab:>{w}}" for lab, w in zip(rmap.track_labels, tracks)]))
        for i, t in enumerate(times):
            typer.echo(f"{t:>10.4g}  {rmap.position[i]:>12.6g}  " + "  ".join(
                [f"{v:>{w}.6g}" for v, w in zip(rmap.lengths[i], wide)]
                + [f"{v:>{w}.6g}" for v, w in zip(rmap.frequency[i], tracks)]))
        if excitations:
            typer.echo(f"crossings of the excitation bands (+-{100 * band:g} %): "
                       f"{len(found)}")
            if found:
                width = max([14] + [len(c.label) for c in found])
                typer.echo(f"{'f [Hz]':>8}  {'mode':<{width}}  {'kind':<8}  {'t [s]':>9}  "
                           f"{'in band [s]':>17}  {'position [m]':>12}  " + "  ".join(heads))
            for c in found:
                typer.echo(f"{c.excitation:>8.4g}  {c.label:<{width}}  {c.kind:<8}  "
                           f"{c.time:>9.4f}  "
                           f"{f'{c.enter:.2f}..{c.leave:.2f}':>17}  {c.position:>12.6g}  "
                           + "  ".join(f"{v:>{w}.6g}" for v, w in zip(c.lengths, wide)))
    if low < resonance.MAC_WARNING:
        err(f"note: a track's shape changes by MAC {low:.3g} between neighbouring times (below "
            f"{resonance.MAC_WARNING:g}): the tracking is uncertain there; give more times")
    if target is not None:
        write_frequency_map(times, omega, doc, target, force=force, transport=transport,
                            tracked=rmap, crossings=found if excitations else None,
                            band=band if excitations else None, excitations=excitations)
        err(f"wrote {output}")


def _crossing_json(c, rmap) -> dict:
    return {"excitation_hz": c.excitation, "source": c.source, "band_hz": list(c.band),
            "track": c.track, "label": c.label, "kind": c.kind, "time_s": c.time,
            "enter_s": c.enter, "leave_s": c.leave, "position_m": c.position,
            "frequency_hz": c.frequency,
            "lengths_m": dict(zip(rmap.length_names, c.lengths))}


# --------------------------------------------------------------------------- schema
@app.command()
def schema(
    ctx: typer.Context,
    output: Path = typer.Option(DEFAULT_SCHEMA_PATH, "-o", "--output", metavar="PATH",
                                help="Where to write the JSON Schema (directories are created)."),
    force: bool = ForceOpt,
    debug: bool = DebugOpt,
) -> None:
    """Write the JSON Schema of case files (for editors) and print its path (replacing only a
    schema sdsm wrote, unless --force)."""
    with guard(debug_flag(ctx, debug)):
        from sdsm.case.jsonschema import case_schema_text
        from sdsm.errors import OutputError
        from sdsm.output.atomic import SCHEMA, write_text

        try:
            output.parent.mkdir(parents=True, exist_ok=True)
            write_text(output, case_schema_text(), SCHEMA, force=force)
        except OSError as exc:
            raise OutputError(f"cannot write the schema to {output}: "
                              f"{exc.strerror or exc}") from None
        typer.echo(str(output))


# --------------------------------------------------------------------------- verify
@app.command()
def verify(
    ctx: typer.Context,
    trials: int = typer.Option(10, "--trials", help="Internal trial functions per component."),
    markdown: bool = typer.Option(False, "--markdown", help="Print a markdown table."),
    debug: bool = DebugOpt,
) -> None:
    """Print the verification table: sdsm against the exact solutions (README, The method §7)."""
    with guard(debug_flag(ctx, debug)):
        from sdsm.reference.verification import table

        typer.echo(table(trials, markdown=markdown))


# --------------------------------------------------------------------------- studies
# sweep, batch {plan, run, slurm, status, gather} and plot live in sdsm.cli.batch.
from sdsm.cli.batch import register as _register_study_commands  # noqa: E402

_register_study_commands(app)
for _group in app.registered_groups:  # sdsm batch: the same plain help
    _group.cls = _Group
from sdsm.cli.export import register as _register_export  # noqa: E402

_register_export(app)


# --------------------------------------------------------------------------- entry point
def main() -> None:
    """Console entry point (``sdsm``)."""
    process.start()  # no garbage collection during start-up (see sdsm.cli.process)
    process.no_pydantic_plugins()  # before the first schema (typer's options, the case models)
    from sdsm.solve import stop

    stop.install()  # SIGTERM: a clean stop with a checkpoint inside a run, else exit 143
    process.main_signals()
    try:
        app(prog_name="sdsm")
    except KeyboardInterrupt:  # outside a command (while parsing)
        err("interrupted")
        sys.exit(EXIT_INTERRUPTED)
    except stop.Terminated:
        err("terminated (SIGTERM)")
        sys.exit(EXIT_TERMINATED)
    except SystemExit as exc:  # how typer ends: skip the teardown after help and validate
        code = exc.code
        if code == 1 and type(sys.stdout).__name__ == "PacifyFlushWrapper":
            code = process.pipe_closed()  # click met a closed stdout (its wrapper says so)
        process.exit_now(code)


if __name__ == "__main__":
    main()
