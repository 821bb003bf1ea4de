"""Time series written a whole chunk at a time, digested, filtered and written off the main
thread.

The result writer (:mod:`sdsm.output.hdf5`) computes its time series block by block of output
times. A :class:`Series` collects the rows of one dataset until a chunk is full and hands the
chunk to a :class:`ChunkWriter`, one thread that, in the order given, adds the rows to the
dataset's digest (:class:`sdsm.digest.RowDigest`), applies the dataset's filters itself
(HDF5's shuffle, then deflate, the bytes HDF5's own filters produce, so every HDF5 and
netCDF-4 reader decodes them) and stores the chunk as it is (``H5Dwrite_chunk``), past HDF5's
selection and filter pipeline. So the main thread computes the next block while the last one
is hashed, compressed and written: ``hashlib``, ``zlib`` and the file's ``write`` release the
GIL.

A chunk of a compressed series whose bytes equal those of the chunk before it (a series
constant in time: the grid positions ``x`` of a rope of fixed length, a constant tension) is
stored with the bytes compressed for that one.

At most ``depth`` chunks wait for the thread, so memory stays bounded by a few blocks. A
failure in the thread is raised in the main thread at its next :meth:`ChunkWriter.put` or at
:meth:`ChunkWriter.close`; leaving the ``with`` block by an exception drops what waits and
ends the thread before the file is closed.
"""
from __future__ import annotations

import queue
import threading
import zlib

import numpy as np

from sdsm.digest import RowDigest

_DONE = object()


class Series:
    """One time series ``ds`` filled in order, ``values`` rows at a time (:meth:`add`),
    whole chunks handed to ``writer`` (a contiguous dataset is one chunk); ``level`` is the
    deflate level of a dataset with shuffle and deflate (None: stored without filters).
    ``digest`` is that of the rows added, complete after :meth:`ChunkWriter.close`.
    ``compressed``: a chunk and its bytes compressed already (the trial that chose the
    dataset's storage), stored for a chunk of the same bytes as for a repeated one."""

    def __init__(self, ds, writer: "ChunkWriter", level: int | None = None,
                 compressed: tuple[np.ndarray, bytes] | None = None):
        self.ds, self.writer, self.level = ds, writer, level
        # the dataset's properties read once: each read takes h5py's lock, which the thread
        # holds while it writes
        self.dtype = np.dtype(ds.dtype)
        self.contiguous = ds.chunks is None
        # a contiguous (small) series is one chunk: all its rows, written at once
        self.chunk_shape = tuple(ds.chunks) if ds.chunks is not None else tuple(ds.shape)
        self.rows = self.chunk_shape[0]
        self.digest = RowDigest(self.dtype, ds.shape)
        self.start = 0  # first row of the chunk being filled
        self.held = 0
        self.buffer: np.ndarray | None = None
        # the last chunk, compressed
        self.last: tuple[np.ndarray, bytes] | None = compressed if level is not None else None

    def add(self, values) -> None:
        """Append the rows ``values`` (the dataset's shape after the first axis)."""
        values = np.asarray(values, dtype=self.dtype)
        n, at = values.shape[0], 0
        while at < n:
            if self.held == 0 and n - at >= self.rows:  # a whole chunk as given
                self._chunk(np.ascontiguousarray(values[at:at + self.rows]), self.rows)
                at += self.rows
                continue
            if self.buffer is None:
                self.buffer = np.empty(self.chunk_shape, dtype=self.dtype)
            take = min(self.rows - self.held, n - at)
            self.buffer[self.held:self.held + take] = values[at:at + take]
            self.held += take
            at += take
            if self.held == self.rows:
                self._chunk(self.buffer, self.rows)

    def flush(self) -> None:
        """Hand on the rows held (the last, partial chunk: padded with zeros, as HDF5 stores
        an edge chunk whole)."""
        if self.held:
            self.buffer[self.held:] = 0
            self._chunk(self.buffer, self.held)

    def _chunk(self, values: np.ndarray, valid: int) -> None:
        self.writer.put(self, self.start, values, valid)
        self.start += valid
        self.held, self.buffer = 0, None

    def store(self, start: int, values: np.ndarray, valid: int) -> None:
        """Digest and write one chunk (in the writer's thread)."""
        self.digest.update(values[:valid])
        if self.contiguous:
            self.ds[...] = values
            return
        if self.level is None:
            data = values
        elif self.last is not None and _same_bits(values, self.last[0]):
            data = self.last[1]
        else:
            # HDF5's shuffle: byte k of every element into the k-th of itemsize planes
            planes = values.reshape(-1).view(np.uint8).reshape(-1, values.itemsize).T.tobytes()
            data = zlib.compress(planes, self.level)
            self.last = (values, data)
        self.ds.id.write_direct_chunk((start,) + (0,) * (values.ndim - 1), data)


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two arrays of one shape and dtype hold the same bytes (``-0.0`` is not ``0.0``,
    a NaN equals itself)."""
    kind = {1: np.uint8, 2: np.uint16, 4: np.uint32, 8: np.uint64}.get(a.itemsize)
    if kind is None:
        return a.tobytes() == b.tobytes()
    return bool(np.array_equal(a.view(kind), b.view(kind)))


class ChunkWriter:
    """The thread that stores the chunks of :class:`Series` in the order they are put; a
    context manager (the thread runs inside the ``with`` block)."""

    def __init__(self, depth: int = 16):
        self._queue: queue.Queue = queue.Queue(maxsize=max(1, depth))
        self._error: BaseException | None = None
        self._abort = False
        self._thread = threading.Thread(target=self._run, name="sdsm-chunks", daemon=True)

    def __enter__(self) -> "ChunkWriter":
        self._thread.start()
        return self

    def __exit__(self, kind, exc, tb) -> None:
        if kind is None:
            self.close()
            return
        self._abort = True
        self._drain()
        self._queue.put(_DONE)
        self._thread.join()

    def put(self, series: Series, start: int, values: np.ndarray, valid: int) -> None:
        """Queue one chunk (waits while ``depth`` chunks wait); raises a failure of the
        thread."""
        self._raise()
        self._queue.put((series, start, values, valid))

    def close(self) -> None:
        """Wait until every chunk is stored; raises a failure of the thread."""
        if self._thread.is_alive():
            self._queue.put(_DONE)
            self._thread.join()
        self._raise()

    def _raise(self) -> None:
        if self._error is not None:
            raise self._error

    def _drain(self) -> None:
        while True:
            try:
                self._queue.get_nowait()
            except queue.Empty:
                return

    def _run(self) -> None:
        while True:
            item = self._queue.get()
            if item is _DONE:
                return
            if self._abort or self._error is not None:
                continue
            series, start, values, valid = item
            try:
                series.store(start, values, valid)
            except BaseException as exc:  # raised in the main thread (put, close)
                self._error = exc


__all__ = ["ChunkWriter", "Series"]
