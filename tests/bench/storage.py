"""Cost of the HDF5 storage options: write time and size of the run datasets for each filter
(gzip levels, lzf, none; with and without shuffle) and chunk length, against the integration.

    python tests/bench/storage.py [--end 100] [--rows 1024,4096,16384,65536]

The run is the memory benchmark's (tests/bench/run.py, problem f: hanging rope, 4 trials,
generalized-alpha, output step 1 ms, 51 grid points), ``--end`` seconds long (100 s: 10^5
samples). Its datasets (the grid fields, coordinates and series the writer stores) are
computed once through the public API and then written block by block of ``rows`` output times,
one chunk a block, as :mod:`sdsm.output.hdf5` writes them. The figures are the write time
(best of ``--repeat``) and the stored bytes of the datasets. Then ``sdsm.write`` itself is
timed for both ``output.store`` options with the shipped settings.
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path[:0] = [str(HERE), str(ROOT / "tests")]

import h5py  # noqa: E402
import numpy as np  # noqa: E402

import sdsm  # noqa: E402
from helpers import hanging_rope  # noqa: E402

FILTERS = [("gzip", 1, True), ("gzip", 4, True), ("gzip", 1, False), ("lzf", None, True),
           ("lzf", None, False), (None, None, False)]


def case(end: float, store: str = "fields"):
    doc = hanging_rope(4, extra="initial: {type: coordinates, internal: {rope: [0.05]}}")
    return sdsm.case_from_text(doc.text, overrides=[
        "solver.method=generalized_alpha", "solver.output_step=0.001", f"solver.end_time={end}",
        "solver.spectral_radius=0.8", f"output={{store: {store}}}"])


def arrays(result, grid=51) -> dict:
    """The datasets of a fields file (grid fields, q, kinematics, body series)."""
    xi = np.linspace(0.0, 1.0, grid)
    coords = result.coordinates()
    out = {}
    for comp, fields in result.fields(xi, coords).items():
        for name, values in fields.items():
            values = np.asarray(values, dtype=float)
            out[f"{comp}/{name}"] = np.broadcast_to(values, (result.time.size,) + values.shape[1:])
        out[f"{comp}/x"] = xi[None, :] * out[f"{comp}/length"][:, None]
    for body, per in result.bodies(coords).items():
        for direction, values in per.items():
            for key, v in values.items():
                out[f"{body}/{direction}/{key}"] = np.asarray(v, dtype=float)
    return out


def write(data: dict, path: str, compression, level, shuffle, rows: int) -> float:
    t = time.perf_counter()
    with h5py.File(path, "w", rdcc_nbytes=64 * 1024) as f:
        made = {}
        for name, v in data.items():
            options = {}
            if compression is not None or shuffle:
                options = dict(compression=compression, compression_opts=level, shuffle=shuffle)
            made[name] = f.create_dataset(name, shape=v.shape, dtype=float,
                                          chunks=(min(rows, v.shape[0]),) + v.shape[1:],
                                          **options)
        nt = next(iter(data.values())).shape[0]
        for start in range(0, nt, rows):
            for name, v in data.items():
                made[name][start:start + rows] = v[start:start + rows]
    return time.perf_counter() - t


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--end", type=float, default=100.0, help="run length [s] (1 ms steps)")
    parser.add_argument("--rows", default="1024,4096,16384,65536", help="chunk rows")
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args(argv)
    doc = case(args.end)
    model = sdsm.build(doc)
    t = time.perf_counter()
    result = sdsm.run(model)
    integration = time.perf_counter() - t
    nt = result.time.size
    data = arrays(result)
    raw = sum(v.size * 8 for v in data.values()) / 2**20
    print(f"{nt} samples, {model.n} coordinates; integration {integration:.2f} s; "
          f"datasets {raw:.0f} MiB uncompressed")
    print(f"{'filter':<16} {'rows':>6} {'write [s]':>10} {'MiB':>8} {'MB/s':>7}")
    tmp = tempfile.mkdtemp()
    path = os.path.join(tmp, "s.h5")
    for compression, level, shuffle in FILTERS if args.rows else ():
        label = (f"{compression or 'none'}{level or ''}" + ("+shuffle" if shuffle else ""))
        for rows in [int(r) for r in args.rows.split(",")]:
            best = min(write(data, path, compression, level, shuffle, rows)
                       for _ in range(args.repeat))
            size = os.path.getsize(path) / 2**20
            print(f"{label:<16} {rows:>6} {best:>10.2f} {size:>8.1f} {raw / best:>7.0f}",
                  flush=True)
    for store in ("fields", "coordinates"):
        d = case(args.end, store)
        if store == "fields":
            t = time.perf_counter()
            for start in range(0, nt, 1500):
                part = dataclasses.replace(result, time=result.time[start:start + 1500],
                                           z=result.z[start:start + 1500],
                                           zdot=result.zdot[start:start + 1500])
                part.fields(np.linspace(0.0, 1.0, 51))
                part.bodies()
            print(f"fields and body motions evaluated in blocks: {time.perf_counter() - t:.2f} s")
        if os.path.exists(path):
            os.remove(path)
        t = time.perf_counter()
        sdsm.write(result, d, path)
        wall = time.perf_counter() - t
        print(f"sdsm.write, output.store {store}: {wall:.2f} s, "
              f"{os.path.getsize(path) / 2**20:.1f} MiB")
    os.remove(path)


if __name__ == "__main__":
    main()
