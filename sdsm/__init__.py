"""sdsm: the spatial discretization and substructure method for length-variant structures.

The public API is :mod:`sdsm.api`: ``load_case -> build -> run -> write`` and ``modes``.
"""
from sdsm._version import __version__
from sdsm.api import build, case_from_text, check, load_case, modes, run, write

__all__ = ["__version__", "build", "case_from_text", "check", "load_case", "modes", "run",
           "write"]
