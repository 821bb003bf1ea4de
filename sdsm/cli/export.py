"""``sdsm export RESULT.h5 --csv [CHANNEL ...] [-o FILE]``: named channels as CSV.

Channel names are those of :mod:`sdsm.post.channels` (``car.acceleration.lateral``,
``hoist.tension@top``, ``hoist.tension@0.5``, ...), read through :mod:`sdsm.output.fields`
(which reconstructs the grid fields of an ``output.store: coordinates`` file). The CSV has one row per output time; its
header names each column ``<channel> [<units>]``, the first being ``time [s]``. Without
channels every channel of the file is written (grid fields at ``@top`` and ``@end``). With
``-o`` the file is written to a temporary file and renamed when complete (mode ``0666 &
~umask``, like a result), replacing only a CSV export of sdsm (its first column is ``time
[s]``) unless ``force``; otherwise to stdout.
"""
import csv
import io
from pathlib import Path
from typing import List, Optional

import typer

from sdsm.cli.common import debug_flag, err, guard

CSV_EXPORT_HEAD = r"time \[s\](,|\n)"
"""How the header of a CSV export begins (what recognises an existing export as ours)."""


def export_csv(result, channels=(), output=None, *, stream=None, force=False) -> list[str]:
    """Write ``channels`` (default: all) of the result file ``result`` as CSV to ``output``
    (atomically) or to ``stream``; returns the channel names written.

    Raises
    ------
    CaseError
        A channel that is not in the file (the message lists the valid ones), or a file that
        is not a run result.
    OutputError
        ``output`` cannot be written.
    """
    from sdsm.errors import CaseError, OutputError
    from sdsm.output.atomic import Artefact, check_target, text_starting, write_text
    from sdsm.output.fields import channel_units, list_channels, read_channels
    from sdsm.post.channels import ChannelError

    result = Path(result)
    if not result.is_file():
        raise CaseError(f"{result}: no such result file")
    artefact = Artefact("CSV export", text_starting(CSV_EXPORT_HEAD))
    if output is not None:  # refused before anything is read
        check_target(output, artefact, force=force)
    try:
        names = [n for n in (list(channels) or list_channels(result)) if n != "time"]
        data = read_channels(result, ["time"] + names)
        units = channel_units(result, ["time"] + names)
    except ChannelError as exc:
        raise CaseError(str(exc)) from None
    except OSError as exc:
        raise CaseError(f"{result}: not a readable HDF5 result file ({exc})") from None
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow([f"{n} [{units[n]}]" for n in ["time"] + names])
    columns = [data[n] for n in ["time"] + names]
    for row in zip(*columns):
        writer.writerow([repr(float(v)) for v in row])
    if output is None:
        (stream or typer.get_text_stream("stdout")).write(text.getvalue())
        return names
    try:
        write_text(output, text.getvalue(), artefact, force=force)
    except OSError as exc:
        raise OutputError(f"cannot write {output}: {exc.strerror or exc}") from None
    return names


def export_command(
    ctx: typer.Context,
    result: Path = typer.Argument(..., help="A result file of sdsm run.", show_default=False),
    channels: Optional[List[str]] = typer.Argument(
        None, help="Channel names (default: all), e.g. car.acceleration.lateral "
        "hoist.tension@top hoist.tension@0.5.", show_default=False),
    as_csv: bool = typer.Option(False, "--csv", help="Write CSV (the export format)."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", metavar="FILE",
                                          help="Write to FILE instead of stdout."),
    force: bool = typer.Option(False, "--force",
                               help="Replace an existing FILE that is not a CSV export of sdsm "
                               "(a symlink, directory or device is refused even so)."),
    debug: bool = typer.Option(False, "--debug", help="Show the traceback of errors."),
) -> None:
    """Export named channels of a result file (CSV: one row per output time)."""
    with guard(debug_flag(ctx, debug)):
        from sdsm.errors import CaseError

        if not as_csv:
            raise CaseError("give the format: --csv (the only export format)")
        names = export_csv(result, channels or (), output, force=force)
        if output is not None:
            err(f"wrote {len(names)} channels to {output}")


def register(app: typer.Typer) -> None:
    """Add ``export`` to the main app."""
    app.command("export")(export_command)
