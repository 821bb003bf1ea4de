"""sdsm: the spatial discretization and substructure method for length-variant structures.

The public API is :mod:`sdsm.api`: ``load_case -> build -> run -> write``, ``modes``,
``mode_shapes`` and ``Simulation`` (step by step, with a controller's inputs).
Names are imported on first use, so ``import sdsm`` (and ``sdsm --help``) stays fast.
"""
from sdsm._version import __version__

__all__ = ["__version__", "Simulation", "build", "case_from_text", "check", "load_case",
           "mode_shapes", "modes", "run", "run_case", "validate", "write"]


def __getattr__(name: str):
    if name in __all__:
        from sdsm import api

        return getattr(api, name)
    raise AttributeError(f"module 'sdsm' has no attribute {name!r}")
