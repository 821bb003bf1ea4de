"""One BLAS thread for the block products of recovering fields from coordinates.

Recovering grid fields and body accelerations from a run's coordinates is a series of
products of a block of output times by a few coordinates, ``(rows, nq) @ (nq, ng)`` with
``nq`` of order 10, and one stacked solve of the equations of motion per block. Such products
are far too thin to gain from a second thread, and OpenBLAS splits them anyway: each block
then waits for a thread to wake, which on a busy machine costs more than the product itself
(``python tests/bench/storage.py`` prints the write with and without this limit). The limit
is taken only for work larger than one block, where it pays for its own cost (importing
``threadpoolctl`` and looking up the loaded BLAS libraries, about 10 ms once).
"""
from __future__ import annotations

import contextlib

_CONTROLLER = None


def one_blas_thread(values: int, block: int):
    """A context in which BLAS runs one thread when ``values`` (the number of values the work
    produces) exceeds one ``block`` of them; else, and without ``threadpoolctl``, nothing."""
    global _CONTROLLER
    if values <= block:
        return contextlib.nullcontext()
    if _CONTROLLER is None:
        try:
            from threadpoolctl import ThreadpoolController
        except ImportError:  # an installation without it runs with the BLAS default
            _CONTROLLER = False
        else:
            _CONTROLLER = ThreadpoolController()
    if _CONTROLLER is False:
        return contextlib.nullcontext()
    return _CONTROLLER.limit(limits=1, user_api="blas")


__all__ = ["one_blas_thread"]
