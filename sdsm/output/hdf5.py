"""The HDF5 result file: one file per case, written atomically.

The layout is documented in ``README.md`` (section "Output file layout (HDF5)"), which is the
authoritative description; ``tests/test_output.py`` checks written files against it. In short::

    /                       root attributes: provenance (version, case text and hash, overrides,
                            creation time), status and the solver statistics (``solver_*``);
                            ``complete = True`` is written last
    /time                   (nt,) output times [s], the dimension scale of axis 0 of every
                            time series
    /components/<id>/...    per string or rod: grid ``xi``, ``x``, length, fields on the grid,
                            generalized coordinates ``q``
    /rotating_beams/<id>/...  per rotating Timoshenko beam: grid ``xi``, ``s``, slope angle,
                            strains and their gradients, axial and shear force, bending moment,
                            displacements on the grid, generalized coordinates ``q``
    /bodies/<id>/<dir>/...  per point mass or rigid body and direction: displacement, velocity,
                            acceleration (axial also the nominal motion; a rigid body's
                            ``rotation`` in rad, rad/s, rad/s^2; a conveyance's
                            ``lateral/guide_force_<point>`` [N] from each guide rope); a
                            planar body's ``x``, ``y`` (``position`` [m] of its centre of
                            mass, velocity, acceleration) and ``rotation`` (``angle`` [rad])
    /mechanism/...          planar bodies (the DAE path): ``joints/<name>/force`` (nt, 2) [N]
                            on the joint's first body, ``residual`` [m] of the conditions,
                            ``energy`` [J]
    /modes/...              natural frequencies and mode shapes, when modes are given

Every dataset has the string attributes ``units`` and ``description``, and ``sha256`` (the
digest of its values, :func:`sdsm.digest.seal`, verified by ``sdsm check``); the time series
are stored as :func:`storage` says (chunked, gzip-compressed where that halves them), a whole
chunk at a time by a second thread (:mod:`sdsm.output.chunks`). The file is written to a
temporary file in the target directory and renamed onto the target only when complete, so a
failed or interrupted write never leaves a partial result under the target name; only a
regular file that is an sdsm result is replaced (:data:`RESULT`; anything else only with
``force``, a symlink or special file never, see :mod:`sdsm.output.atomic`). Between blocks
of rows the writer looks for a stop request (:func:`sdsm.solve.stop.poll`) and for a failed
write (a full disk), so either ends the write within a block.
"""
from __future__ import annotations

import contextlib
import errno
import json
import os
from dataclasses import replace
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from sdsm.assembly.coordinates import common_unit, coordinate_units, rate_unit
from sdsm.digest import array_sha256, seal
from sdsm.errors import OutputError
from sdsm.blas import one_blas_thread
from sdsm.post.heap import retained_heap
from sdsm.output.atomic import (Artefact, atomic_path, check_target, file_mode, hdf5_file,
                                hdf5_with, raise_write_error, temporary)
from sdsm.output.attributes import Reader, put, put_all
from sdsm.output.chunks import ChunkWriter, Series
from sdsm.solve import stop

DEFAULT_DIRECTORY = "outputs"
"""Directory of the default result path ``outputs/<case name>.h5`` (relative to the cwd)."""

COORDINATES = "coordinates"
"""``output.store`` of a file that stores the generalized coordinates and their rates instead
of the grid fields (:mod:`sdsm.output.fields` reconstructs them)."""

COMPRESSION = "gzip"
COMPRESSION_LEVEL = 1
DEFLATE_RATIO = 0.5
"""A time series is gzip-compressed when its first chunk compresses to at most this share of
its size (:func:`storage`)."""
TRIAL_VALUES = 32768
"""How many values of a series' first chunk :func:`deflate_pays` compresses to decide."""
CONTIGUOUS_BYTES = 65536
"""A time series of at most this many bytes is stored contiguous, without filters."""

# name -> (units, description) of the fields of a distributed component. ``x`` and the
# per-time kinematics are added by the writer; the rest come from ``Distributed.fields``.
# Fields a future component type returns (beams) are written when present.
FIELD_INFO: dict[str, tuple[str, str]] = {
    "displacement": ("m", "displacement w(xi, t) on the grid (lateral for a string, axial for "
                          "a rod)"),
    "velocity": ("m/s", "material velocity Dw/Dt on the grid"),
    "slope": ("1", "slope w_x on the grid"),
    "tension": ("N", "tension on the grid: quasi-static tension P (string) or axial force "
                     "EA u_x (rod)"),
    "bending_moment": ("N*m", "bending moment on the grid"),
    "shear_force": ("N", "shear force on the grid"),
    "end_moment_start": ("N*m", "bending moment EI w_xx at the start (xi = 0), the reaction "
                         "at the start-slope coordinate (converges much faster than "
                         "bending_moment at the end; beams with boundary_layer or "
                         "termination)"),
    "end_moment_end": ("N*m", "bending moment EI w_xx at the end (xi = 1), the reaction at "
                       "the end-slope coordinate (as end_moment_start)"),
    "rotation": ("rad", "cross-section rotation on the grid"),
}
KINEMATICS_INFO: dict[str, tuple[str, str]] = {
    "length": ("m", "length l(t)"),
    "length_rate": ("m/s", "length rate dl/dt"),
    "material_speed": ("m/s", "speed v(t) of the material through x = 0"),
}
BODY_INFO: dict[str, tuple[str, str]] = {
    "displacement": ("m", "vibration displacement (axial: about the nominal position, positive "
                          "downward)"),
    "velocity": ("m/s", "vibration velocity"),
    "acceleration": ("m/s^2", "vibration acceleration"),
    "nominal_position": ("m", "nominal (rigid-body) position of the point mass"),
    "nominal_velocity": ("m/s", "nominal velocity of the point mass"),
    "nominal_acceleration": ("m/s^2", "nominal acceleration of the point mass"),
    "position": ("m", "position of the centre of mass of a planar body (absolute, in the "
                      "plane: x horizontal, y up)"),
}
# The rotation of a rigid body: the same keys in angular units.
ROTATION_INFO: dict[str, tuple[str, str]] = {
    "displacement": ("rad", "rotation angle (small; positive turning the lateral axis towards "
                            "the axial, downward, axis)"),
    "angle": ("rad", "rotation theta of a planar body (large, counterclockwise from its body "
                     "frame)"),
    "velocity": ("rad/s", "angular velocity"),
    "acceleration": ("rad/s^2", "angular acceleration"),
    "drive_torque": ("N*m", "torque the drive applies to a sheave with a prescribed rotation, "
                            "or the torque given to a torque-driven one (positive turning it the "
                            "way its rotation is positive)"),
}
STATS_PREFIX = "solver_"
GUIDE_FORCE = "guide_force_"
"""Prefix of a conveyance's ``lateral/guide_force_<point>`` datasets."""

RESULT = Artefact("result", hdf5_with(lambda a: "case_sha256" in a and "sdsm_version" in a
                                      and "kind" not in a))
"""An sdsm result file (also a modes-only file): what a result write may replace."""


# --------------------------------------------------------------------------- paths
def default_path(doc) -> Path:
    """``doc.case.output.path`` when set, else ``outputs/<case name>.h5`` (relative to the cwd)."""
    configured = doc.case.output.path
    return Path(configured) if configured else Path(DEFAULT_DIRECTORY) / f"{doc.case.name}.h5"


def target_path(doc, path: str | os.PathLike | None = None) -> tuple[Path, bool]:
    """The path results of ``doc`` go to, and whether it is the built-in default."""
    if path is not None:
        return Path(path), False
    return default_path(doc), doc.case.output.path is None


def check_writable(path: str | os.PathLike, *, create_parents: bool = False,
                   force: bool = False) -> Path:
    """Check that a result can be written to ``path`` and return it as an absolute path.

    What is at ``path`` must be nothing or a regular file that is an sdsm result (another
    regular file only with ``force``; see :func:`sdsm.output.atomic.check_target`). The
    directory must exist (or, with ``create_parents``, be creatable) and accept a new file:
    this creates and removes a temporary file there, which is a real test also for root (for
    whom permission bits do not count) and for read-only file systems.

    Raises
    ------
    OutputError
        When ``path`` is a symlink, directory, device, FIFO or socket, a file that is not an
        sdsm result (without ``force``), or its directory is missing, not a directory or not
        writable; the one-line message names the path.
    """
    target = Path(os.path.abspath(os.fspath(path)))
    shown = os.fspath(path)
    try:
        check_target(target, RESULT, force=force, shown=shown)
    except OSError as exc:  # a name longer than the file system takes (ENAMETOOLONG)
        raise OutputError(f"cannot write result to {shown}: {_reason(exc)}") from None
    parent = target.parent
    if create_parents:
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except (FileExistsError, NotADirectoryError):
            raise OutputError(f"cannot write result to {shown}: {parent} is not a directory "
                              "(a file is in the way)") from None
        except OSError as exc:
            raise OutputError(f"cannot write result to {shown}: cannot create directory "
                              f"{parent} ({_reason(exc)})") from None
    if not parent.exists():
        raise OutputError(f"cannot write result to {shown}: directory {parent} does not exist "
                          "(create it first)")
    if not parent.is_dir():
        raise OutputError(f"cannot write result to {shown}: {parent} is not a directory")
    with stop.deferred():  # a signal now waits until the probe is removed again
        try:
            probe = temporary(target, ".probe")
        except OSError as exc:
            if exc.errno == errno.ENAMETOOLONG:  # the name and its temporary's suffix
                raise OutputError(f"cannot write result to {shown}: the file name is too long "
                                  f"({len(os.fsencode(target.name))} bytes; at most about 200, "
                                  "so that its temporary's name fits)") from None
            raise OutputError(f"cannot write result to {shown}: directory {parent} is not "
                              f"writable ({_reason(exc)})") from None
        with contextlib.suppress(OSError):
            os.unlink(probe)
    return target


def resolve_output(doc, path: str | os.PathLike | None = None, *, force: bool = False) -> Path:
    """:func:`check_writable` for the target of ``doc`` (creating ``outputs/`` for the default
    path; a path given by the user or the case must be in an existing directory)."""
    target, is_default = target_path(doc, path)
    return check_writable(target, create_parents=is_default, force=force)


# --------------------------------------------------------------------------- writing
def write_result(result, doc, path: str | os.PathLike | None = None, *, modes=None,
                 extra_attrs=None, force: bool = False, mode_shapes=None,
                 summary=None) -> Path:
    """Write ``result`` (a :class:`~sdsm.solve.result.Result`) of the case ``doc`` to HDF5.

    Parameters
    ----------
    result : Result
        The run.
    doc : CaseDocument
        The case it came from (its text, hash, path and overrides are recorded).
    path : path, optional
        The file; default ``doc.case.output.path`` or ``outputs/<case name>.h5`` (the
        ``outputs`` directory is created when missing; the directory of any other path must
        exist).
    modes : Modes, optional
        Also write ``/modes``.
    mode_shapes : ModeShapes, optional
        With ``modes``: also its physical shapes (:func:`sdsm.post.mode_shapes.mode_shapes`)
        in ``/modes`` (see :func:`write_modes`).
    extra_attrs : mapping, optional
        Additional root attributes (name -> str, number, bool; other values as JSON), written
        after the standard ones (which they may not replace) and before ``complete``; parameter
        studies record the study text, task index and overrides this way.
    force : bool
        Also replace a regular file at ``path`` that is not an sdsm result (never a symlink,
        directory or special file).
    summary : SummaryPass, optional
        Also given every block of recovered coordinates, fields and body motions
        (:class:`sdsm.post.summary.SummaryPass`), so the run summary of ``sdsm run`` needs no
        second recovery.

    Returns
    -------
    Path
        The absolute path written.

    Raises
    ------
    OutputError
        When the file cannot be written or what is at ``path`` may not be replaced (names the
        path); nothing is left behind.
    """
    return _write_file(doc, path, result=result, modes=modes, extra_attrs=extra_attrs,
                       force=force, mode_shapes=mode_shapes, summary=summary)


def write_modes(modes, doc, path: str | os.PathLike | None = None, *,
                force: bool = False, mode_shapes=None) -> Path:
    """Write a file with the root attributes and only ``/modes`` (what ``sdsm modes -o`` does),
    with ``mode_shapes`` (:class:`sdsm.post.mode_shapes.ModeShapes` of ``modes``) also the
    physical shapes: ``/modes/fields``, ``/modes/bodies`` and ``/modes/energy_share``.

    ``status`` is 0 and ``message`` is ``modes only``; there are no ``solver_*`` attributes.
    """
    return _write_file(doc, path, result=None, modes=modes, force=force,
                       mode_shapes=mode_shapes)


def write_frequency_map(times, omega, doc, path: str | os.PathLike | None = None, *,
                        force: bool = False, transport: str = "full", tracked=None,
                        crossings=None, band: float | None = None, excitations=()) -> Path:
    """Write a file with the root attributes and only ``/frequency_map``: the natural
    frequencies of the system at a series of times along the trip (``sdsm modes --along
    T0:T1:N -o``), computed with ``transport`` (:mod:`sdsm.solve.modal`); with ``tracked`` (a
    :class:`sdsm.solve.resonance.ResonanceMap`) also the position and lengths at each time and
    ``/frequency_map/tracks``, with ``crossings`` (of the ``excitations``, ``(frequency [Hz],
    source)``, and their relative ``band``) ``/frequency_map/crossings`` (the layout: README,
    Output file layout)."""
    return _write_file(doc, path, result=None, modes=None,
                       frequency_map=(times, omega, transport, tracked, crossings, band,
                                      excitations),
                       force=force)


def _write_file(doc, path, *, result, modes, extra_attrs=None, frequency_map=None,
                force=False, mode_shapes=None, summary=None) -> Path:
    target = resolve_output(doc, path, force=force)
    shown = os.fspath(path) if path is not None else os.fspath(target_path(doc)[0])
    try:
        with atomic_path(target, file_mode(), artefact=RESULT, force=force, shown=shown) as tmp, \
                hdf5_file(tmp, track_order=True, rdcc_nbytes=CHUNK_CACHE) as f:
            _write_root(f, doc, result)
            for key, value in (extra_attrs or {}).items():
                if key in f.attrs or key == "complete":
                    raise ValueError(f"extra attribute {key!r} would replace a standard one")
                put(f, key, _attr_value(value))
            digests = {}
            if result is not None:
                digests, engineering = _write_run(f, result, doc.case, summary)
                _poll(f)
                digests.update(_write_engineering(f, engineering))
                _poll(f)
            if modes is not None:
                _write_modes_group(f, modes, mode_shapes)
            if frequency_map is not None:
                _write_frequency_map_group(f, *frequency_map)
            _add_dimension_scales(f)
            _poll(f)
            seal(f, digests, put, Reader(f))
            # a partial run (interrupted or failed) is kept but never looks complete
            f.attrs["complete"] = result is None or f.attrs["outcome"] == "completed"
    except OSError as exc:
        raise OutputError(f"cannot write result to {shown}: {_reason(exc)}") from None
    return target


def _poll(f) -> None:
    """Between two blocks of the write: stop for a signal (:func:`sdsm.solve.stop.poll`) or a
    write that failed (a full disk)."""
    raise_write_error(f)
    stop.poll()


def _write_engineering(f, engineering) -> dict:
    """Traction, rope safety, fatigue tables and ride quality (:mod:`sdsm.post.evaluate`);
    returns the digests of the datasets written."""
    digests: dict = {}
    for group in engineering.groups:
        _write_group(f, group, digests)
        _poll(f)
    return digests


def _write_group(parent, group, digests: dict) -> None:
    """Write the tree ``group`` (:class:`sdsm.post.tree.Group`) below ``parent``, creating
    the groups that do not exist yet and adding to those that do; ``digests`` gets the
    digest of every dataset (by path from the root)."""
    g = parent
    for name in group.path.split("/"):
        g = g[name] if name in g else g.create_group(name, track_order=True)
    scales = {}
    for array in group.arrays:
        ds = _dataset(g, array.name, array.values, array.units, array.description,
                      series=array.series)
        if array.scale is not None:
            ds.make_scale(array.scale)
            scales[array.scale] = ds
        for axis, scale in enumerate(array.dims):
            if scale is not None:
                ds.dims[axis].attach_scale(scales.get(scale) or g[scale])
        digests[ds.name.lstrip("/")] = array_sha256(array.values)
    for key, value in group.attrs:
        put(g, key, value)
    for sub in group.groups:
        _write_group(g, sub, digests)


def _add_dimension_scales(f) -> None:
    """A dimension scale on every axis, for netCDF readers (:mod:`sdsm.output.netcdf`)."""
    from sdsm.output.netcdf import add_dimension_scales

    add_dimension_scales(f)


def _write_root(f, doc, result) -> None:
    import sdsm

    put(f, "sdsm_version", sdsm.__version__)
    put(f, "schema_version", int(doc.case.schema_version))
    put(f, "case_name", doc.case.name)
    put(f, "case_text", doc.text)
    put(f, "case_sha256", doc.sha256)
    put(f, "case_path", os.fspath(doc.path) if doc.path is not None else "")
    put(f, "overrides", json.dumps(list(doc.overrides)))
    put(f, "inputs_sha256", doc.inputs.sha256)
    put(f, "input_files", doc.inputs.records())
    put(f, "created",
        datetime.now(timezone.utc).isoformat(timespec="seconds").replace("+00:00", "Z"))
    if result is None:
        put(f, "status", 0)
        put(f, "message", "modes only")
        return
    stats = dict(result.stats)
    for key in ("start_time", "end_time"):
        # the span a run was to cover (a stepped run has none): complete only when its time
        # axis ends at end_time, which `sdsm check` verifies
        if key in stats:
            put(f, key, float(stats.pop(key)))
    put(f, "status", int(stats.pop("status", 0)))
    put(f, "message", str(stats.pop("message", "completed")))
    put(f, "outcome", str(stats.pop("outcome", "completed")))  # interrupted / failed: incomplete
    put(f, "time_reached", float(result.time[-1]))
    put(f, "warnings", json.dumps([str(w) for w in getattr(result.model, "warnings", ())]))
    for key, value in stats.items():
        put(f, STATS_PREFIX + key, _attr_value(value))


BLOCK_VALUES = 500_000
"""About how many values (time samples x grid points) one block of output holds in memory."""
CHUNK_CACHE = 64 * 1024
"""HDF5 chunk cache per dataset [bytes] while writing: blocks fill whole chunks, so nothing
is read back and a large cache only holds memory."""


def _write_run(f, result, case, summary=None) -> tuple[dict, object]:
    """The run's datasets; ``case.output`` chooses the grid of each component and which grid
    fields are written. Fields are computed and written in blocks of output times, so memory
    stays bounded however long the run; every block also goes to the engineering evaluation
    (:class:`sdsm.post.evaluate.Evaluation`) and to ``summary``. Returns the digests of the
    time series (:mod:`sdsm.digest`), taken from the blocks as they are written, and the
    engineering results to write."""
    from sdsm.post.evaluate import Evaluation
    from sdsm.post.summary import summary_grids

    output = case.output
    model = result.model
    time = np.asarray(result.time, dtype=float)
    nt = time.size
    ts = _dataset(f, "time", time, "s", "output times (dimension scale of axis 0 of every time "
                                      "series)")
    ts.make_scale("time")
    grids = summary_grids(case, model)
    grids.update({beam.id: np.linspace(0.0, 1.0, int(output.grid_points))
                  for beam, _ in model.rotating})
    plate_grids = plate_grid_points(model, output)
    wanted = None if output.fields is None else set(output.fields)
    width = (sum(6 * g.size for g in grids.values()) + 3 * len(model.labels) + 1
             + sum(8 * grids[beam.id].size for beam, _ in model.rotating)
             + sum(7 * x.size * y.size for x, y in plate_grids.values()))
    block = max(1, BLOCK_VALUES // width)
    reconstructed: dict = {}
    evaluation = Evaluation(case, time, grids)
    if summary is not None:
        summary.begin(model, time, grids)
    sinks: dict[str, Series] = {}
    with one_blas_thread(nt * width, BLOCK_VALUES), retained_heap(nt * width, BLOCK_VALUES), \
            ChunkWriter() as writer:
        for start in range(0, nt, block):
            stop = min(nt, start + block)
            part = replace(result, time=result.time[start:stop], z=result.z[start:stop],
                           zdot=result.zdot[start:stop])
            recovered = _recover(part, grids, plate_grids)
            arrays = _block_arrays(part, grids, wanted, output.store, recovered)
            evaluation.update(start, arrays)
            if summary is not None:
                summary.update(start, *recovered)
            if output.store == COORDINATES:  # the grid fields are reconstructed when read
                if not reconstructed:
                    reconstructed = {c.id: grid_field_names(arrays, c.id) for c, _ in
                                     model.components}
                arrays = {p: v for p, v in arrays.items()
                          if p.split("/")[-1] not in reconstructed.get(p.split("/")[1], ())
                          or p.startswith("bodies/")}
            if not sinks:
                # a chunk holds as many blocks as fit BLOCK_VALUES stored values: the
                # blocks are sized by all that is computed (the grid fields), of which a
                # coordinates file stores a tenth or less
                stored = sum(int(np.prod(np.shape(v)[1:], dtype=np.int64)) for v in
                             arrays.values())
                rows = block * max(1, BLOCK_VALUES // (max(1, stored) * block))
                seeds: dict = {}
                created = _create_run_datasets(f, model, grids, arrays, nt, rows,
                                               reconstructed if output.store == COORDINATES
                                               else None, plate_grids, seeds)
                sinks = {path: Series(ds, writer, COMPRESSION_LEVEL if ds.compression
                                      else None, seeds.get(path))
                         for path, ds in created.items()}
            for path, values in arrays.items():
                sinks[path].add(values)
            _poll(f)
        for sink in sinks.values():
            sink.flush()
    created = {path: sink.ds for path, sink in sinks.items()}
    digests = {path: sink.digest.hexdigest() for path, sink in sinks.items()}
    created.update(_write_inputs(f, result))
    created.update(_write_series(f, result))
    for ds in created.values():
        ds.dims[0].attach_scale(ts)
        ds.dims[0].label = "time"
    digests["time"] = array_sha256(time)
    return digests, evaluation.results()


def _write_inputs(f, result) -> dict:
    """``/inputs/<actuator id>``: the inputs a stepped run applied (zero-order hold), with
    their units and the actuator's point, direction and reaction as attributes."""
    out = {}
    for series in getattr(result, "inputs", ()):
        group = f.require_group("inputs")
        ds = _dataset(group, series.id, np.asarray(series.values, dtype=float), series.units,
                      series.description)
        ds.attrs.update({k: str(v) for k, v in series.attrs.items()})
        out[f"inputs/{series.id}"] = ds
    return out


def _write_series(f, result) -> dict:
    """The time series a result gives beyond components and bodies (its ``series()``: a run
    of planar bodies, :class:`sdsm.solve.dae.DaeResult`, writes ``/mechanism``)."""
    out = {}
    for path, values, units, description in getattr(result, "series", tuple)():
        group, name = path.rsplit("/", 1)
        out[path] = _dataset(f.require_group(group), name, np.asarray(values, dtype=float),
                             units, description)
    return out


def _recover(part, grids, plate_grids=None) -> tuple:
    """``(coordinates, fields, bodies)`` of the block ``part`` (a
    :class:`~sdsm.solve.result.Result` of its times), the fields on ``grids`` (and each plate's
    and membrane's, under its id, on ``plate_grids``: :func:`plate_grid_points`); what the
    writer and the run summary take (:meth:`~sdsm.post.summary.SummaryPass.update`)."""
    coords = part.coordinates()
    fields = part.fields(grids, coords)
    if plate_grids:
        fields.update(part.plate_fields(plate_grids, coords))
    return coords, fields, part.bodies(coords)


def _block_arrays(part, grids, wanted, store: str, recovered) -> dict:
    """``{dataset path: array for the block's times}`` of every time series from what
    :func:`_recover` gives, and with ``store`` ``coordinates`` also every component's
    coordinate rates ``qdot`` (the grid fields are computed in both cases: the engineering
    evaluation reads them)."""
    coords, fields, bodies = recovered
    out = {}
    for comp, sl in part.model.components:
        data = dict(fields[comp.id])
        base = f"components/{comp.id}/"
        nt = part.time.size
        kin = {k: np.broadcast_to(np.asarray(data.pop(k), dtype=float), (nt,))
               for k in ("length", "length_rate", "material_speed")}
        q = np.asarray(data.pop("q"), dtype=float)
        out[base + "x"] = grids[comp.id][None, :] * kin["length"][:, None]
        for name, values in kin.items():
            out[base + name] = values
        for name, values in data.items():
            if wanted is None or name in wanted:
                out[base + name] = np.asarray(values, dtype=float)
        if store == COORDINATES or wanted is None or "coordinates" in wanted:
            out[base + "q"] = q
        if store == COORDINATES:
            out[base + "qdot"] = np.asarray(coords[1][:, sl], dtype=float)
    if wanted is None or "bending_moment" in wanted:
        for beam, ends in part.end_moments(coords).items():
            for end, values in ends.items():
                out[f"components/{beam}/end_moment_{end}"] = np.asarray(values, dtype=float)
    if part.model.rotating:  # every field of a rotating beam, whatever output.fields says
        for name, data in part.rotating_fields(grids, coords).items():
            for key, values in data.items():
                out[f"{ROTATING}/{name}/{key}"] = np.asarray(values, dtype=float)
    for name, per in bodies.items():
        for direction, values in per.items():
            for key, arr in values.items():
                out[f"bodies/{name}/{direction}/{key}"] = np.asarray(arr, dtype=float)
    out.update(_plate_arrays(part.model, fields))
    return out


def plate_grid_points(model, output) -> dict:
    """``{plate id: (x, y)}`` (:func:`sdsm.components.plate.grid_points`)."""
    from sdsm.components.plate import grid_points

    return {plate.id: grid_points(plate, output) for plate, _ in model.plates}


def _plate_arrays(model, fields) -> dict:
    """``plates/<id>/<field>`` over ``(nt, nx, ny)``, ``plates/<id>/q`` and the edge fields
    ``plates/<id>/edges/<edge>/<field>`` of a block, from the plates' ``fields``
    (:func:`_recover`)."""
    out = {}
    for plate, _ in model.plates:
        for name, values in fields[plate.id].items():
            if name == "edges":
                for edge, per in values.items():
                    for key, arr in per.items():
                        out[f"plates/{plate.id}/edges/{edge}/{key}"] = np.asarray(arr,
                                                                                 dtype=float)
            else:
                out[f"plates/{plate.id}/{name}"] = np.asarray(values, dtype=float)
    return out


PLATE_INFO: dict[str, tuple[str, str]] = {
    "displacement": ("m", "transverse displacement w(x, y, t) on the grid"),
    "velocity": ("m/s", "transverse velocity w_t on the grid"),
    "Mx": ("N*m/m", "bending moment Mx = -D (w_xx + nu w_yy) per unit length"),
    "My": ("N*m/m", "bending moment My = -D (w_yy + nu w_xx) per unit length"),
    "Mxy": ("N*m/m", "twisting moment Mxy = -D (1 - nu) w_xy per unit length"),
    "Qx": ("N/m", "transverse shear force Qx = -D (w_xxx + w_xyy) per unit length"),
    "Qy": ("N/m", "transverse shear force Qy = -D (w_yyy + w_xxy) per unit length"),
    "q": ("m", "coefficients c_ij of the plate (tensor products of the 1-D boundary-induced "
               "terms and sines; names in labels)"),
    "Vx": ("N/m", "effective (Kirchhoff) shear force Vx = -D (w_xxx + (2 - nu) w_xyy) per unit "
                  "length: the edge load on the support or edge beam"),
    "Vy": ("N/m", "effective (Kirchhoff) shear force Vy = -D (w_yyy + (2 - nu) w_xxy) per unit "
                  "length: the edge load on the support or edge beam"),
}


def _create_plate_groups(f, model, plate_grids) -> dict:
    """``/plates/<id>`` with the dimension scales ``x`` and ``y`` [m]; returns them by id."""
    if not plate_grids:
        return {}
    root = f.create_group("plates", track_order=True)
    scales = {}
    for plate, _ in model.plates:
        g = root.create_group(plate.id, track_order=True)
        g.attrs.update(type=plate.kind, length_x=float(plate.a), length_y=float(plate.b),
                       trials_x=int(plate.nx), trials_y=int(plate.ny),
                       discretization=plate.discretization)
        x, y = plate_grids[plate.id]
        sx = _dataset(g, "x", x, "m", "grid along x, 0 to length_x, edges included "
                      "(dimension scale)", series=False)
        sx.make_scale("x")
        sy = _dataset(g, "y", y, "m", "grid along y, 0 to length_y, edges included "
                      "(dimension scale)", series=False)
        sy.make_scale("y")
        scales[plate.id] = (sx, sy)
        edges = g.create_group("edges", track_order=True)
        for name in ("x0", "xa", "y0", "yb"):
            e = edges.create_group(name, track_order=True)
            along, values = ("y", y) if name in ("x0", "xa") else ("x", x)
            s = _dataset(e, along, values, "m", f"grid along the edge {name} (dimension scale)",
                         series=False)
            s.make_scale(along)
            scales[(plate.id, name)] = s
    return scales


def grid_field_names(arrays, component: str) -> list[str]:
    """The grid fields (``x`` and the fields on the grid) of ``component`` among the
    ``arrays`` of a block (:func:`_block_arrays`)."""
    base = f"components/{component}/"
    return [p[len(base):] for p, v in arrays.items()
            if p.startswith(base) and np.ndim(v) == 2 and p[len(base):] not in ("q", "qdot")]


def _create_run_datasets(f, model, grids, arrays, nt, block, reconstructed=None,
                         plate_grids=None, seeds=None) -> dict:
    """Groups, attributes and the (nt, ...) datasets of the run, from the first block;
    ``reconstructed`` names per component the grid fields left to the reader (stored as the
    group attributes ``store`` and ``reconstructed_fields``). ``seeds`` (a dict) gets the
    first chunk of a compressed series with the bytes compressed to choose its storage."""
    seeds = {} if seeds is None else seeds
    plate_scales = _create_plate_groups(f, model, plate_grids or {})
    components = f.create_group("components", track_order=True)
    scales = {}
    for comp, sl in model.components:
        xi = grids[comp.id]
        g = components.create_group(comp.id, track_order=True)
        put_all(g, dict(type=comp.kind, direction=comp.direction, trials=int(comp.basis.n),
                        grid_points=int(xi.size), linear_density=float(comp.linear_density),
                        damping=float(comp.damping)))
        if comp.kind == "rod":
            put(g, "axial_stiffness", float(comp.axial_stiffness))
        if reconstructed:
            put(g, "store", COORDINATES)
            g.attrs["reconstructed_fields"] = list(reconstructed[comp.id])
        scales[comp.id] = _dataset(g, "xi", xi, "1", "dimensionless grid xi = x / l(t), 0 at "
                                   "the start (space-fixed end), 1 at the end", series=False)
        scales[comp.id].make_scale("xi")
    f.create_group("bodies", track_order=True)
    units_of = coordinate_units(model) if model.rotating else ()
    for beam, sl in model.rotating:
        xi = grids[beam.id]
        g = f.require_group(ROTATING).create_group(beam.id, track_order=True)
        g.attrs.update(type="timoshenko_beam", plane=beam.plane, trials=int(beam.trials),
                       discretization=beam.discretization, grid_points=int(xi.size),
                       length=float(beam.length), hub_radius=float(beam.hub_radius))
        scales[beam.id] = _dataset(g, "xi", xi, "1", "dimensionless grid xi = s / L, 0 at the "
                                   "clamped root, 1 at the free tip", series=False)
        scales[beam.id].make_scale("xi")
        _dataset(g, "s", beam.length * xi, "m", "arc length s of the undeformed beam from the "
                 "root at the grid points", series=False)
    created = {}
    groups: dict = {}  # looked up (or made) once, not once a dataset
    for path, values in arrays.items():
        parts = path.split("/")
        name = parts[-1]
        where = "/".join(parts[:-1])
        group = groups.get(where)
        if group is None:
            group = groups[where] = f.require_group(where)
        if parts[0] == ROTATING:
            units, description = ROTATING_INFO[name]
        elif parts[0] == "plates":
            units, description = PLATE_INFO[name]
            if parts[2] == "edges":
                description = f"{description}, along the edge {parts[3]}"
        elif parts[0] == "components":
            units, description = _component_info(name)
        else:
            info = ROTATION_INFO if parts[2] == "rotation" else BODY_INFO
            units, description = info.get(name, ("unknown", name))
            if name.startswith(GUIDE_FORCE):
                units, description = "N", (
                    f"lateral force the guide rope at point '{name[len(GUIDE_FORCE):]}' exerts "
                    "on the conveyance (through the rigid join or the shoe)")
            description = f"{parts[1]} {parts[2]}: {description}"
        ds, first = series_dataset(group, name, values, units, description, rows=nt,
                                    chunk_rows=block)
        if first is not None:
            seeds[path] = first
        if parts[0] == "plates" and parts[2] == "edges":
            ds.dims[1].attach_scale(plate_scales[(parts[1], parts[3])])
            ds.dims[1].label = "y" if parts[3] in ("x0", "xa") else "x"
        elif parts[0] == "plates":
            if name == "q":
                sl = dict((p.id, s) for p, s in model.plates)[parts[1]]
                ds.attrs["labels"] = list(model.labels[sl])
            else:
                for axis, scale in ((1, plate_scales[parts[1]][0]),
                                    (2, plate_scales[parts[1]][1])):
                    ds.dims[axis].attach_scale(scale)
                    ds.dims[axis].label = "xy"[axis - 1]
        elif parts[0] == "components":
            xi = grids[parts[1]]
            if name in ("q", "qdot"):
                sl = dict((c.id, s) for c, s in model.components)[parts[1]]
                ds.attrs["labels"] = list(model.labels[sl])
                units = coordinate_units(model)[sl]
                if name == "qdot":
                    units = tuple(rate_unit(u) for u in units)
                _set_coordinate_units(ds, units)
            elif ds.ndim == 2 and ds.shape[1] == xi.size:
                ds.dims[1].attach_scale(scales[parts[1]])
                ds.dims[1].label = "xi"
        if parts[0] == ROTATING:
            if name == "q":
                sl = dict((b.id, s) for b, s in model.rotating)[parts[1]]
                ds.attrs["labels"] = list(model.labels[sl])
                _set_coordinate_units(ds, units_of[sl])
            elif ds.ndim == 2:
                ds.dims[1].attach_scale(scales[parts[1]])
                ds.dims[1].label = "xi"
        created[path] = ds
    return created


def field_units(name: str) -> str:
    """The units of the dataset ``name`` of a distributed component (``tension``: N, ...)."""
    return _component_info(name)[0]


ROTATING = "rotating_beams"
"""The group of the rotating Timoshenko beams (``type: timoshenko_beam``)."""
ROTATING_INFO = {
    "slope_angle": ("rad", "slope angle theta of the cross-section, from the hub's radial "
                    "direction, on the grid"),
    "curvature": ("1/m", "curvature d theta / ds on the grid"),
    "curvature_gradient": ("1/m^2", "d^2 theta / ds^2 on the grid"),
    "axial_strain": ("1", "axial strain eps on the grid (steady stretch included)"),
    "axial_strain_gradient": ("1/m", "d eps / ds on the grid"),
    "shear_strain": ("1", "shear strain gamma on the grid"),
    "shear_strain_gradient": ("1/m", "d gamma / ds on the grid"),
    "axial_force": ("N", "axial force EA eps on the grid"),
    "shear_force": ("N", "shear force kGA gamma on the grid"),
    "bending_moment": ("N m", "bending moment EI d theta / ds on the grid"),
    "axial_displacement": ("m", "radial displacement of the centre line (linearized, "
                           "int eps ds) on the grid"),
    "transverse_displacement": ("m", "transverse displacement of the centre line (linearized, "
                                "int (theta + gamma) ds; chordwise in the plane of rotation, "
                                "flapwise along the hub axis) on the grid"),
    "q": ("1", "generalized coordinates of the beam (boundary-induced terms, then internal "
          "sines, per field theta, eps, gamma); names in labels, the unit of each in "
          "coordinate_units"),
}
"""Units and descriptions of the datasets of ``rotating_beams/<id>/``."""


def _component_info(name: str) -> tuple[str, str]:
    if name == "x":
        return "m", "positions of the grid points x = xi l(t)"
    if name == "qdot":
        return "m/s", ("rates dq/dt of the generalized coordinates q of the component "
                       "(output.store: coordinates; with q they give every grid field, "
                       "sdsm.output.fields); the unit of each in coordinate_units (units: "
                       "their common unit, or mixed)")
    if name == "q":
        return "m", ("generalized coordinates of the component (boundary terms, then internal "
                     "trial functions); names in labels, the unit of each in coordinate_units "
                     "(units: their common unit, or mixed)")
    if name in KINEMATICS_INFO:
        return KINEMATICS_INFO[name]
    return FIELD_INFO.get(name, ("unknown", f"field '{name}' (units not declared by "
                                           "sdsm.output.hdf5)"))


def _write_modes_group(f, modes, physical=None) -> None:
    g = f.create_group("modes", track_order=True)
    g.attrs["time"] = float(modes.time)
    g.attrs["count"] = int(np.size(modes.omega))
    g.attrs["transport"] = str(getattr(modes, "transport", "frozen"))
    _dataset(g, "omega", np.asarray(modes.omega, dtype=float), "rad/s",
             "natural circular frequencies of the system at the time attribute (transport "
             "full: the damped frequencies |Im lambda|, any overdamped modes first with omega 0; "
             "frozen: the configuration held still, undamped), ascending", series=False)
    _dataset(g, "frequency", np.asarray(modes.frequency, dtype=float), "Hz",
             "natural frequencies omega / (2 pi), ascending", series=False)
    _dataset(g, "damping_ratio", np.asarray(modes.damping_ratio, dtype=float), "1",
             "damping ratio -Re lambda / |lambda| of each mode (0 for transport frozen; "
             "negative where the coefficients at the time feed energy in)", series=False)
    values = np.asarray(modes.shapes)
    shapes = _dataset(g, "shapes", np.ascontiguousarray(values.real, dtype=float), "m",
                      "mode shapes (count, nQ) in every component's generalized coordinates, "
                      "mass-normalised in the independent coordinates (x^H M x = 1, scale "
                      "arbitrary; the real part, shapes_imaginary the imaginary one); "
                      "coordinate names in labels, the unit of each in coordinate_units "
                      "(units: their common unit, or mixed)", series=False)
    imaginary = _dataset(g, "shapes_imaginary", np.ascontiguousarray(values.imag, dtype=float),
                         "m", "imaginary part of the mode shapes, as shapes (zero unless the "
                         "transport or damping makes the modes travelling waves)", series=False)
    for ds in (shapes, imaginary):
        ds.attrs["labels"] = list(modes.labels)
        if getattr(modes, "units", ()):
            _set_coordinate_units(ds, modes.units)
    if physical is not None:
        _write_mode_fields(g, physical)


def _write_mode_fields(g, physical) -> None:
    """The physical mode shapes (:class:`sdsm.post.mode_shapes.ModeShapes`) below ``/modes``:
    ``fields/<component>/`` (``xi``, ``x``, ``displacement`` and its imaginary part over
    ``(mode, xi)``), ``bodies/<body>/<direction>`` (and ``<direction>_imaginary``) over
    ``mode``, and the kinetic-energy shares ``energy_share`` over ``(mode, holder)`` with each
    mode's ``label``. Sealed with the rest of the file (:func:`sdsm.digest.seal`)."""
    count = physical.count
    mode = g.get("mode")
    if mode is None:  # the scale sdsm.output.netcdf gives the mode axis of /modes
        mode = _dataset(g, "mode", np.arange(1, count + 1), "1",
                        "mode number, from 1 in ascending frequency (dimension scale)",
                        series=False)
        mode.make_scale("mode")
    fields = g.create_group("fields", track_order=True)
    fields.attrs["description"] = ("mode shapes along every distributed component: the "
                                   "displacement against x = xi l(t) [m] at the time of the "
                                   "modes, the scale that of shapes")
    for shape in physical.components:
        c = fields.create_group(shape.id, track_order=True)
        c.attrs.update(type=shape.kind, direction=shape.direction, length=float(shape.length))
        xi = _dataset(c, "xi", np.asarray(shape.xi, dtype=float), "1",
                      "dimensionless grid xi = x / l(t), 0 at the start (space-fixed end), 1 at "
                      "the end (dimension scale)", series=False)
        xi.make_scale("xi")
        _attach(_dataset(c, "x", np.asarray(shape.x, dtype=float), "m",
                         "positions of the grid points x = xi l(t) at the time of the modes, "
                         "from the start", series=False), xi)
        w = np.asarray(shape.displacement)
        what = "lateral" if shape.direction == "lateral" else "axial"
        for name, values, text in (
                ("displacement", w.real, f"{what} displacement of each mode on the grid (the "
                 "real part; scale that of shapes, arbitrary)"),
                ("displacement_imaginary", w.imag, "imaginary part of the displacement (zero "
                 "unless the mode is a travelling wave)")):
            _attach(_dataset(c, name, np.ascontiguousarray(values, dtype=float), "m", text,
                             series=False), mode, xi)
    if physical.plates:
        _write_plate_modes(g, physical.plates, mode)
    bodies = g.create_group("bodies", track_order=True)
    for body in physical.bodies:
        b = bodies.create_group(body.name, track_order=True)
        for direction, values in body.values.items():
            units = body.units[direction]
            values = np.asarray(values)
            for name, part, text in (
                    (direction, values.real, f"{body.name} {direction} of each mode (the real "
                     "part; scale that of shapes)"),
                    (f"{direction}_imaginary", values.imag, f"imaginary part of the "
                     f"{body.name} {direction} of each mode")):
                _attach(_dataset(b, name, np.ascontiguousarray(part, dtype=float), units, text,
                                 series=False), mode)
    holder = _strings(g, "holder", list(physical.holders), "what holds the kinetic energy: "
                      "distributed components, then body coordinates (dimension scale)")
    holder.make_scale("holder")
    _attach(_dataset(g, "energy_share", np.asarray(physical.energy_share, dtype=float), "1",
                     "share of each mode's kinetic energy in each holder (sum 1 over holders): "
                     "the participation of the ropes, beams and bodies", series=False),
            mode, holder)
    _attach(_strings(g, "label", list(physical.labels), "label of each mode: where its kinetic "
                     "energy lies (<component> n=<half-waves> or <body> <direction>)"), mode)


def _write_plate_modes(g, plates, mode) -> None:
    """``/modes/plates/<id>/``: ``x``, ``y`` [m] (dimension scales) and each mode field over
    ``(mode, x, y)`` (real part; ``<field>_imaginary`` the imaginary one)."""
    root = g.create_group("plates", track_order=True)
    root.attrs["description"] = ("mode shapes of every plate and membrane on its output grid: "
                                 "displacement and (plates) moments and shear forces, the "
                                 "scale that of shapes")
    for shape in plates:
        c = root.create_group(shape.id, track_order=True)
        c.attrs["type"] = shape.kind
        sx = _dataset(c, "x", np.asarray(shape.x, dtype=float), "m", "grid along x, edges "
                      "included (dimension scale)", series=False)
        sx.make_scale("x")
        sy = _dataset(c, "y", np.asarray(shape.y, dtype=float), "m", "grid along y, edges "
                      "included (dimension scale)", series=False)
        sy.make_scale("y")
        for name, values in shape.fields.items():
            units, text = PLATE_INFO[name]
            values = np.asarray(values)
            for suffix, part, what in (("", values.real, "real part"),
                                       ("_imaginary", values.imag, "imaginary part")):
                _attach(_dataset(c, name + suffix, np.ascontiguousarray(part, dtype=float),
                                 units, f"{text}, of each mode ({what}; scale that of shapes)",
                                 series=False), mode, sx, sy)


def _set_coordinate_units(ds, units) -> None:
    """The per-coordinate units of a dataset over coordinates (:mod:`sdsm.assembly.coordinates`)."""
    ds.attrs["coordinate_units"] = list(units)
    ds.attrs["units"] = common_unit(units)


def _write_frequency_map_group(f, times, omega, transport="full", tracked=None,
                               crossings=None, band=None, excitations=()) -> None:
    g = f.create_group("frequency_map", track_order=True)
    g.attrs["transport"] = str(transport)
    ts = _dataset(g, "time", np.asarray(times, dtype=float), "s",
                  "times of the frozen configurations (dimension scale of axis 0)", series=False)
    ts.make_scale("time")
    for name, values, units, text in (
            ("omega", omega, "rad/s", "natural circular frequencies at each time, ascending"),
            ("frequency", np.asarray(omega) / (2.0 * np.pi), "Hz",
             "natural frequencies omega / (2 pi) at each time, ascending")):
        ds = _dataset(g, name, np.asarray(values, dtype=float), units, text, series=False)
        ds.dims[0].attach_scale(ts)
        ds.dims[0].label = "time"
    if tracked is not None:
        _write_tracks(g, ts, tracked)
    if crossings is not None:
        _write_crossings(g, crossings, tracked, band, excitations)


def _strings(group, name: str, values, description: str):
    import h5py

    ds = group.create_dataset(name, data=np.array([str(v) for v in np.ravel(values)],
                                                  dtype=object).reshape(np.shape(values)),
                              dtype=h5py.string_dtype())
    put(ds, "units", "1")
    put(ds, "description", description)
    return ds


def _index_scale(group, name: str, n: int, description: str):
    scale = _dataset(group, name, np.arange(n), "1", description, series=False)
    scale.make_scale(name)
    return scale


def _attach(ds, *scales) -> None:
    for axis, scale in enumerate(scales):
        if scale is not None:
            ds.dims[axis].attach_scale(scale)
            ds.dims[axis].label = scale.name.rsplit("/", 1)[-1]


def _write_tracks(g, ts, tracked) -> None:
    """Position, lengths and ``tracks`` of a :class:`sdsm.solve.resonance.ResonanceMap`."""
    pos = _dataset(g, "position", np.asarray(tracked.position, dtype=float), "m",
                   f"position at each time: {tracked.position_name} (sdsm.solve.resonance, "
                   "Position and lengths)", series=False)
    pos.attrs["position_name"] = tracked.position_name
    _attach(pos, ts)
    comps = _strings(g, "component", list(tracked.length_names),
                     "id of each distributed component (dimension scale)")
    comps.make_scale("component")
    lengths = _dataset(g, "length", np.asarray(tracked.lengths, dtype=float), "m",
                       "length l(t) of every distributed component at each time", series=False)
    _attach(lengths, ts, comps)
    t = g.create_group("tracks", track_order=True)
    count = tracked.omega.shape[1]
    t.attrs["labels"] = list(tracked.track_labels)
    t.attrs["description"] = ("the modes followed through the map by their shape (mass-weighted "
                              "MAC between neighbouring times, Hungarian assignment): column k "
                              "is track k, the k-th lowest mode at the first time")
    track = _index_scale(t, "track", count, "track number, from 0: the k-th lowest mode at the "
                         "first time (dimension scale)")
    for name, values, units, text in (
            ("omega", tracked.omega, "rad/s", "natural circular frequency of each track"),
            ("frequency", tracked.frequency, "Hz", "natural frequency of each track"),
            ("damping_ratio", tracked.damping_ratio, "1", "damping ratio of each track")):
        ds = _dataset(t, name, np.asarray(values, dtype=float), units, text, series=False)
        _attach(ds, ts, track)
    labels = _strings(t, "label", tracked.labels, "label of each track at each time: where "
                      "its kinetic energy lies (<component> n=<half-waves> or <body> "
                      "<direction>)")
    _attach(labels, ts, track)
    step = _index_scale(t, "step", tracked.mac.shape[0], "step i, from time i to time i + 1 "
                        "(dimension scale)")
    mac = _dataset(t, "mac", np.asarray(tracked.mac, dtype=float), "1",
                   "mass-weighted modal assurance criterion of each track between times i and "
                   "i + 1 (1: the same shape)", series=False)
    _attach(mac, step, track)
    holder = _strings(t, "holder", list(tracked.share_names), "what holds the kinetic energy: "
                      "distributed components, then body coordinates (dimension scale)")
    holder.make_scale("holder")
    shares = _dataset(t, "energy_share", np.asarray(tracked.shares, dtype=float), "1",
                      "share of each track's kinetic energy in each holder (sum 1)",
                      series=False)
    _attach(shares, ts, track, holder)


def _write_crossings(g, crossings, tracked, band, excitations=()) -> None:
    """``/frequency_map/crossings``: one row per :class:`sdsm.solve.resonance.Crossing`; the
    attributes ``band`` (relative half-width), ``excitation_hz`` and ``excitation_source`` (every
    excitation asked for, with or without crossings)."""
    c = g.create_group("crossings", track_order=True)
    c.attrs["band"] = float(band) if band is not None else 0.0
    c.attrs["excitation_hz"] = np.array([float(f) for f, _ in excitations], dtype=float)
    c.attrs["excitation_source"] = [str(src) for _, src in excitations]
    c.attrs["description"] = ("every interval a tracked mode spends in an excitation band "
                              "[f (1 - band), f (1 + band)] (sdsm.solve.resonance, Crossings)")
    rows = _index_scale(c, "crossing", len(crossings), "crossing number (dimension scale)")
    columns = (
        ("excitation", "Hz", "excitation frequency f", lambda x: x.excitation),
        ("band_low", "Hz", "lower edge of the band", lambda x: x.band[0]),
        ("band_high", "Hz", "upper edge of the band", lambda x: x.band[1]),
        ("track", "1", "track number (/frequency_map/tracks)", lambda x: x.track),
        ("time", "s", "time the track's frequency equals f (kind crossing) or is closest to "
         "it (kind band)", lambda x: x.time),
        ("enter", "s", "time the track enters the band", lambda x: x.enter),
        ("leave", "s", "time the track leaves the band", lambda x: x.leave),
        ("position", "m", "position at the time (/frequency_map/position)",
         lambda x: x.position),
        ("frequency", "Hz", "the track's frequency at the time", lambda x: x.frequency))
    for name, units, text, get in columns:
        values = np.array([get(x) for x in crossings],
                          dtype=np.int64 if name == "track" else float)
        _attach(_dataset(c, name, values, units, text, series=False), rows)
    for name, get, text in (("label", lambda x: x.label, "label of the track"),
                            ("kind", lambda x: x.kind, "crossing (the frequency passes f) or "
                             "band (it only enters the band)"),
                            ("source", lambda x: x.source, "where f comes from: --excite or "
                             "laws.<name>")):
        _attach(_strings(c, name, [get(x) for x in crossings], text), rows)
    n = len(tracked.length_names) if tracked is not None else 0
    lengths = _dataset(c, "length", np.array([x.lengths for x in crossings],
                                              dtype=float).reshape(len(crossings), n), "m",
                       "length of every distributed component at the time", series=False)
    _attach(lengths, rows, g["component"] if "component" in g else None)


def _dataset(group, name: str, data: np.ndarray, units: str, description: str, *,
             series: bool = True, rows: int | None = None, chunk_rows: int | None = None):
    """A dataset with ``units`` and ``description``; with ``rows`` it is created with that many
    rows for the writer to fill chunk by chunk (``data``: the first rows, which choose its
    storage). A time series is stored as :func:`storage` says."""
    return series_dataset(group, name, data, units, description, series=series, rows=rows,
                           chunk_rows=chunk_rows)[0]


def series_dataset(group, name: str, data: np.ndarray, units: str, description: str, *,
                   series: bool = True, rows: int | None = None,
                   chunk_rows: int | None = None) -> tuple:
    """:func:`_dataset` and the first chunk as :func:`deflated` compressed it to choose the
    storage, ``(values, bytes)``, when that trial covered the whole first chunk (None
    otherwise): the writer stores those bytes rather than compress the chunk again."""
    data = np.asarray(data)
    shape = data.shape if rows is None else (rows,) + data.shape[1:]
    options, first = _storage(data, shape, chunk_rows) if series else ({}, None)
    if rows is None:
        ds = group.create_dataset(name, data=data, **options)
    else:
        ds = group.create_dataset(name, shape=shape, dtype=float, **options)
    put(ds, "units", units)
    put(ds, "description", description)
    return ds, first


def storage(sample: np.ndarray, shape: tuple, chunk_rows: int | None = None) -> dict:
    """The h5py storage options of a time series of ``shape``, from ``sample``, its first
    rows (the rule of README "Output storage and write time"):

    * a series of at most :data:`CONTIGUOUS_BYTES` is stored contiguous (a chunk index and a
      filter pipeline cost more to create and to read than they save on a few kilobytes);
    * a longer one is chunked, ``chunk_rows`` rows a chunk (the writer fills one whole chunk
      at a time, so no chunk is read back or compressed twice), and gzip-compressed (level
      :data:`COMPRESSION_LEVEL`, with shuffle) only when that at least halves the sample
      (:func:`deflate_pays`): a displacement or velocity in double precision compresses by
      a fifth at about ten times the cost of writing its raw bytes, a series that is constant
      or smooth in time (the grid positions of a rope of fixed length, its tension) by 10 to
      100 times.

    gzip and shuffle are filters every HDF5 and netCDF-4 reader decodes, so the file reads
    the same everywhere whichever is chosen."""
    return _storage(sample, shape, chunk_rows)[0]


def _storage(sample: np.ndarray, shape: tuple, chunk_rows: int | None = None) -> tuple:
    """:func:`storage` and, for a compressed series whose first chunk is all of ``sample``
    (float64, at most :data:`TRIAL_VALUES` values), that chunk and its compressed bytes."""
    if not len(shape) or any(n == 0 for n in shape):
        return {}, None
    if int(np.prod(shape, dtype=np.int64)) * 8 <= CONTIGUOUS_BYTES:
        return {}, None
    if chunk_rows is None:
        chunk_rows = BLOCK_VALUES // max(1, int(np.prod(shape[1:], dtype=np.int64)))
    rows = max(1, min(shape[0], chunk_rows))
    chunks = (rows,) + tuple(shape[1:])
    options: dict[str, Any] = dict(chunks=chunks)
    compressed = deflated(sample)
    first = None
    if compressed is not None:
        options.update(compression=COMPRESSION, compression_opts=COMPRESSION_LEVEL,
                       shuffle=True)
        sample = np.asarray(sample)
        if sample.shape == chunks and sample.dtype == np.float64 \
                and sample.size <= TRIAL_VALUES:
            first = (np.ascontiguousarray(sample), compressed)
    return options, first


def deflate_pays(sample: np.ndarray) -> bool:
    """Whether HDF5's shuffle and deflate (level :data:`COMPRESSION_LEVEL`) shrink the first
    :data:`TRIAL_VALUES` values of ``sample`` to at most :data:`DEFLATE_RATIO` of their size
    (the same bytes the filters would produce: shuffle puts byte ``k`` of every element into
    the ``k``-th of ``itemsize`` planes, then zlib deflates them)."""
    return deflated(sample) is not None


def deflated(sample: np.ndarray) -> bytes | None:
    """The first :data:`TRIAL_VALUES` values of ``sample`` shuffled and deflated as
    :func:`deflate_pays` tries them, when that pays (None otherwise)."""
    import zlib

    flat = np.ascontiguousarray(np.asarray(sample).reshape(-1)[:TRIAL_VALUES])
    if flat.dtype.kind not in "fiu" or not flat.size:
        return None
    planes = flat.view(np.uint8).reshape(-1, flat.itemsize).T.tobytes()
    data = zlib.compress(planes, COMPRESSION_LEVEL)
    return data if len(data) <= DEFLATE_RATIO * len(planes) else None


def _attr_value(value):
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    if value is None:
        return ""
    if isinstance(value, (str, bytes)):
        return value
    return json.dumps(value, default=str)


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc) or type(exc).__name__


# --------------------------------------------------------------------------- reading
def read_summary(path: str | os.PathLike) -> dict:
    """The root attributes of a result file as a dict of plain Python values (``overrides``
    decoded from JSON)."""
    import h5py

    with h5py.File(path, "r") as f:
        out = {key: _plain(value) for key, value in f.attrs.items()}
    if isinstance(out.get("overrides"), str):
        with contextlib.suppress(ValueError):
            out["overrides"] = json.loads(out["overrides"])
    return out


def _plain(value):
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return [_plain(v) for v in value.tolist()] if value.dtype.kind == "O" else value.tolist()
    return value


__all__ = ["RESULT", "check_writable", "default_path", "read_summary", "resolve_output",
           "write_modes",
           "write_result"]
