"""Freed memory kept by the C heap while fields are recovered block by block.

Recovering the grid fields of a long run allocates and frees the same few arrays of a block
(hundreds of kilobytes each) for every block. glibc's ``malloc`` gives memory of that size
back to the operating system when it is freed (it maps such blocks separately or trims the
top of the heap), so the next block's arrays fault every page in again, zero-filled by the
kernel: measured on the hanging rope of benchmark (f), 880 page faults per block, which made
the field recovery twice as slow as its arithmetic (``python tests/bench/storage.py`` prints
the write). :func:`retained_heap` raises glibc's thresholds, so freed blocks are reused from
the heap, and gives the free memory back (``malloc_trim``) at the end. The thresholds stay
raised for the rest of the process: glibc cannot go back to its own adaptive thresholds once
they are set, and fixed defaults would make the same churn of every later block (the next
case of a study) worse than before; the values are about those glibc's adaptation reaches by
itself in a process that frees large arrays. The peak memory is that of the work either way.
Without glibc (another C library, another system) it does nothing.
"""
from __future__ import annotations

import contextlib

M_TRIM_THRESHOLD = -1
M_MMAP_THRESHOLD = -3
KEPT_BYTES = 64 * 1024 * 1024
"""Free memory at the top of the heap that is kept [bytes], and allocations up to a quarter
of it are taken from the heap instead of being mapped separately."""

_LIBC = None


def _libc():
    global _LIBC
    if _LIBC is None:
        _LIBC = False
        try:
            import ctypes
            import ctypes.util

            name = ctypes.util.find_library("c")
            lib = ctypes.CDLL(name) if name else None
        except OSError:
            lib = None
        if lib is not None and hasattr(lib, "mallopt") and hasattr(lib, "malloc_trim"):
            _LIBC = lib
    return _LIBC


@contextlib.contextmanager
def retained_heap(values: int, block: int):
    """A context in which freed memory stays in the C heap (module docstring) when
    ``values`` (the number of values the work produces) exceeds one ``block`` of them; else,
    and without glibc, nothing."""
    lib = _libc() if values > block else False
    if not lib:
        yield
        return
    lib.mallopt(M_MMAP_THRESHOLD, KEPT_BYTES // 4)
    lib.mallopt(M_TRIM_THRESHOLD, KEPT_BYTES)
    try:
        yield
    finally:
        lib.malloc_trim(0)


__all__ = ["retained_heap"]
