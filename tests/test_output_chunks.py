"""The chunk writer of result files (sdsm.output.chunks): chunks filtered and stored by a
second thread read back bit for bit through HDF5's own filters, with the digest of the values;
a failure in the thread reaches the caller; and the run summary fed by the write equals the
one recovered on its own (sdsm.post.summary)."""
from __future__ import annotations

import threading

import h5py
import numpy as np
import pytest

import sdsm
from helpers import hanging_rope
from sdsm.digest import array_sha256, dataset_sha256
from sdsm.output.chunks import ChunkWriter, Series
from sdsm.post.summary import SummaryPass, run_summary


def _series(rng, nt: int, cols: int) -> dict:
    """Series of ``nt`` rows: a pattern constant in time with one changed stretch and a
    stretch of negative zeros (equal to zeros as numbers, not as bits), and noise."""
    const = np.tile(np.linspace(-3.0, 120.0, cols), (nt, 1))
    const[23:29] += 1.0
    const[40:48] = 0.0
    const[48:56] = -0.0
    return {"const": const, "noise": rng.standard_normal((nt, cols)),
            "short": rng.standard_normal(nt // 10)}


def test_chunks_read_back_exactly_through_hdf5_filters(tmp_path):
    rng = np.random.default_rng(7)
    nt, cols, rows = 101, 5, 8  # 12 whole chunks and a partial one of 5 rows
    data = _series(rng, nt, cols)
    path = tmp_path / "c.h5"
    with h5py.File(path, "w") as f:
        made = {
            "const": f.create_dataset("const", (nt, cols), float, chunks=(rows, cols),
                                      compression="gzip", compression_opts=1, shuffle=True),
            "noise": f.create_dataset("noise", (nt, cols), float, chunks=(rows, cols)),
            "short": f.create_dataset("short", (nt // 10,), float),  # contiguous
        }
        with ChunkWriter(depth=2) as writer:
            sinks = {name: Series(ds, writer, 1 if ds.compression else None)
                     for name, ds in made.items()}
            for start, stop in ((0, 3), (3, 19), (19, 20), (20, 77), (77, nt)):
                for name in ("const", "noise"):
                    sinks[name].add(data[name][start:stop])
            sinks["short"].add(data["short"][:4])
            sinks["short"].add(data["short"][4:])
            for sink in sinks.values():
                sink.flush()
        digests = {name: sink.digest.hexdigest() for name, sink in sinks.items()}
    with h5py.File(path, "r") as f:
        for name, values in data.items():
            back = f[name][()]
            # bit for bit: the negative zeros stay negative
            assert back.tobytes() == values.tobytes(), name
            assert digests[name] == array_sha256(values) == dataset_sha256(f[name]), name
        # the constant series is stored compressed (repeated chunks: one compressed form)
        assert f["const"].id.get_storage_size() < 0.5 * data["const"].nbytes
        assert f["noise"].id.get_storage_size() == 13 * rows * cols * 8


def test_the_chunk_compressed_to_choose_the_storage_is_stored_as_compressed(tmp_path,
                                                                            monkeypatch):
    """A series created from its first block (sdsm.output.hdf5) keeps the bytes the storage
    trial compressed: a chunk equal to that sample is stored with them, any other chunk is
    compressed on its own, and all read back bit for bit."""
    import types
    import zlib

    from sdsm.output import chunks
    from sdsm.output.hdf5 import CONTIGUOUS_BYTES, series_dataset

    compressed = []
    monkeypatch.setattr(chunks, "zlib", types.SimpleNamespace(
        compress=lambda data, level: compressed.append(len(data)) or zlib.compress(data, level)))

    cols = 40
    nt = CONTIGUOUS_BYTES // (8 * cols) + 10  # chunked, one chunk of all rows
    whole = np.tile(np.linspace(0.0, 1.0, cols), (nt, 1))
    other = whole + 1.0
    path = tmp_path / "s.h5"
    with h5py.File(path, "w") as f:
        ds, first = series_dataset(f, "a", whole, "m", "a", rows=nt, chunk_rows=nt)
        ds_b, first_b = series_dataset(f, "b", whole, "m", "b", rows=nt, chunk_rows=nt)
        assert ds.compression == "gzip" and ds.chunks == (nt, cols)
        assert first is not None and first[0].tobytes() == whole.tobytes()
        with ChunkWriter() as writer:
            sink = Series(ds, writer, 1, first)
            sink.add(whole)
            sink.flush()
            Series(ds_b, writer, 1, first_b).add(other)  # not the sample: compressed anew
        assert ds.id.read_direct_chunk((0, 0))[1] == first[1]
        assert compressed == [whole.nbytes]  # only the chunk of "b"
    with h5py.File(path, "r") as f:
        assert f["a"][()].tobytes() == whole.tobytes()
        assert f["b"][()].tobytes() == other.tobytes()
    # a first block shorter than the chunk keeps no trial (the chunk is not all of it)
    with h5py.File(tmp_path / "t.h5", "w") as f:
        assert series_dataset(f, "c", whole[:nt // 2], "m", "c", rows=nt, chunk_rows=nt)[1] \
            is None


class _Failing:
    """A dataset whose chunk writes fail (a full disk seen by HDF5, say)."""

    chunks, shape, dtype, compression = (4,), (40,), np.dtype(float), None

    class id:
        @staticmethod
        def write_direct_chunk(offsets, data):
            raise OSError(28, "No space left on device")


def test_a_failure_in_the_thread_is_raised_in_the_caller():
    writer = ChunkWriter(depth=1)
    with pytest.raises(OSError, match="No space left"):
        with writer:
            sink = Series(_Failing(), writer)
            for k in range(10):  # more chunks than the queue holds: no dead lock
                sink.add(np.full(4, float(k)))
            sink.flush()
    assert not writer._thread.is_alive()


def test_an_exception_in_the_caller_ends_the_thread():
    writer = ChunkWriter(depth=4)
    with pytest.raises(KeyboardInterrupt):
        with writer:
            sink = Series(_Failing(), writer)
            sink.add(np.zeros(8))
            raise KeyboardInterrupt
    assert not writer._thread.is_alive()
    assert not any(t.name == "sdsm-chunks" for t in threading.enumerate())


@pytest.mark.parametrize("store", ["fields", "coordinates"])
def test_summary_fed_by_the_write_equals_the_recovered_one(tmp_path, store):
    doc = hanging_rope(4, extra="initial: {type: coordinates, internal: {rope: [0.05]}}")
    doc = sdsm.case_from_text(doc.text, overrides=[
        "solver.method=generalized_alpha", "solver.output_step=0.001", "solver.end_time=1",
        f"output={{store: {store}, grid_points: 301}}"])  # 1001 rows: four blocks
    result = sdsm.run(sdsm.build(doc))
    blocks = SummaryPass(doc.case)
    sdsm.write(result, doc, tmp_path / "r.h5", summary=blocks)
    assert blocks.complete
    alone = run_summary(result, doc.case)
    assert blocks.summary() == alone and len(alone.lines) >= 5


HEAP_PROBE = """
import resource, numpy as np
from sdsm.post.heap import _libc, retained_heap

def faults():
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(20):
        block = [np.ones(80_000) for _ in range(6)]  # 6 arrays of 640 kB
        del block
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before

free = faults()
with retained_heap(2, 1):
    kept = faults()
print(bool(_libc()), free, kept)
"""


def test_retained_heap_spares_the_page_faults_of_each_block():
    """Allocating and freeing a block's arrays again and again: with the heap retained the
    pages are faulted in once, not for every block (sdsm.post.heap). In a fresh process: the
    thresholds stay raised once set."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = str(Path(__file__).resolve().parents[1])
    out = subprocess.run([sys.executable, "-c", HEAP_PROBE], capture_output=True, text=True,
                         check=True, env=dict(os.environ, PYTHONPATH=root)).stdout.split()
    glibc, free, kept = out[0] == "True", int(out[1]), int(out[2])
    if glibc:  # each block faulted its 940 pages in again without it
        assert free > 10 * 940 and kept < 0.2 * free, (free, kept)
    else:  # another C library: nothing changes
        assert kept > 0.5 * free, (free, kept)
