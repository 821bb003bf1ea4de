"""sdsm: the spatial discretization and substructure method for length-variant structures."""
from sdsm._version import __version__

__all__ = ["__version__"]
