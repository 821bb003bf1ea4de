"""The ``sdsm`` command line (:mod:`sdsm.cli.app`)."""


def main() -> None:
    """Console entry point (``sdsm``): a signal while the command line is still being imported
    ends it quietly (:func:`sdsm.cli.process.early_signals`), then :func:`sdsm.cli.app.main`."""
    from sdsm.cli import process

    process.early_signals()
    from sdsm.cli.app import main as app_main

    app_main()
