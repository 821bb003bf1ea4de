"""The ``sdsm`` command line (:mod:`sdsm.cli.app`)."""


def main() -> None:
    """Console entry point (``sdsm``): a signal while the command line is still being imported
    ends it quietly (:func:`sdsm.cli.process.early_signals`), then :func:`sdsm.cli.app.main`,
    or for the plain form ``sdsm validate FILE...`` :func:`sdsm.cli.quick.main`, which needs no
    command-line framework."""
    import sys

    from sdsm.cli import process

    process.early_signals()
    from sdsm.cli import quick

    files = quick.plain_validate(sys.argv[1:])
    if files is not None:
        quick.main(files)
    from sdsm.cli.app import main as app_main

    app_main()
