"""One BLAS thread for work whose matrices are too small or too thin to gain from threads.

Where sdsm calls BLAS in a loop, its operands are small: the stacked step matrices of a chunk
of generalized-alpha steps (tens of coordinates), the thin products that recover grid fields
from a block of output times (``(rows, nq) @ (nq, ng)`` with ``nq`` of order 10), a plate's
dense factorisations (a few hundred wide), a study worker's whole case. A second OpenBLAS
thread then only contends for the core: each call waits for a thread to wake, which on a busy
machine costs more than the product it splits (measured on the 2-core test machine under load:
a 23-coordinate chunk 7 times slower, a plate's edge relations 15 times, building a case's
kernel 4 ms against 20-30 ms). A study's parallelism is its worker processes, one per core.

One :class:`threadpoolctl.ThreadpoolController` is made on first use (importing
``threadpoolctl`` and looking up the loaded BLAS libraries costs about 10 ms once) and shared
by every caller; without ``threadpoolctl`` the contexts do nothing and BLAS keeps its default.
"""
from __future__ import annotations

import contextlib

_CONTROLLER = None


def one_blas_thread(values: int | None = None, block: int | None = None):
    """A context in which BLAS runs one thread. With ``values`` and ``block``, only when the
    work produces more than one ``block`` of values (smaller work does not pay for the
    controller's first lookup); without them, always."""
    global _CONTROLLER
    if values is not None and block is not None and values <= block:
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
