"""Dimension scales on every axis, so result files open in xarray (h5netcdf engine) and other
netCDF-4 readers with named dimensions and coordinates, and no phony dimensions.

:func:`add_dimension_scales` runs over a written file before it is closed:

* a first axis as long as ``/time`` without a scale gets ``/time`` (series added after the
  main writer, such as the engineering results);
* every group holding a time series gets ``time``, a hard link to ``/time`` (one dataset,
  no copy), so ``xarray.open_dataset(path, engine="h5netcdf", group=...)`` has the time
  coordinate in that group too;
* every axis still without a scale gets one in its group: ``coordinate`` (the coordinate
  labels of ``q`` and of mode shapes, with ``coordinate_units``, the unit of each, along it),
  ``mode`` (mode number, from 1), or ``<dataset>_axis<k>`` (index) otherwise.
"""
from __future__ import annotations

import numpy as np

from sdsm.output.attributes import put

_MODE_NAMES = {"omega", "frequency", "damping_ratio", "shapes", "shapes_imaginary"}


def _axis_name(ds, axis: int) -> str:
    name = ds.name.rsplit("/", 1)[-1]
    parent = ds.parent.name.rsplit("/", 1)[-1]
    if "labels" in ds.attrs and axis == ds.ndim - 1:
        return "coordinate"
    if name in _MODE_NAMES and parent in ("modes", "frequency_map"):
        return "mode"
    return f"{name}_axis{axis}"


def _scale(group, name: str, ds, axis: int):
    n = ds.shape[axis]
    existing = group.get(name)
    if existing is not None and existing.shape == (n,):
        return existing
    if name == "coordinate":
        values = np.array([str(v) for v in ds.attrs["labels"]], dtype=object)
        import h5py

        scale = group.create_dataset(name, data=values, dtype=h5py.string_dtype())
        units, text = "1", "name of each generalized coordinate (dimension scale)"
    elif name == "mode":
        scale = group.create_dataset(name, data=np.arange(1, n + 1))
        units, text = "1", "mode number, from 1 in ascending frequency (dimension scale)"
    else:
        scale = group.create_dataset(name, data=np.arange(n))
        units, text = "1", f"index along axis {axis} of {ds.name} (dimension scale)"
    put(scale, "units", units)
    put(scale, "description", text)
    scale.make_scale(name)
    if name == "coordinate" and "coordinate_units" in ds.attrs:
        _coordinate_units(group, ds, scale)
    return scale


def _coordinate_units(group, ds, scale) -> None:
    """``coordinate_units`` (nq,): the unit of each coordinate, along the ``coordinate`` scale."""
    import h5py

    values = np.array([str(v) for v in ds.attrs["coordinate_units"]], dtype=object)
    units = group.create_dataset("coordinate_units", data=values, dtype=h5py.string_dtype())
    put(units, "units", "1")
    put(units, "description", ("unit of each generalized coordinate: m (displacements, "
                                  "trial amplitudes, dw/dxi), rad (rotations), 1 (physical "
                                  "slopes w_x)"))
    units.dims[0].attach_scale(scale)
    units.dims[0].label = "coordinate"


def add_dimension_scales(f) -> None:
    """Give every axis of every dataset of the open h5py file ``f`` a dimension scale.

    The scales already attached are asked of HDF5's dimension-scale API by count and by
    identity (:mod:`h5py.h5ds`), not read as h5py's lists of dereferenced datasets: this
    runs over every dataset of every result file, most of whose axes the writer has given
    their scales already."""
    import h5py
    from h5py import h5ds

    datasets = []
    f.visititems(lambda _, obj: datasets.append(obj) if isinstance(obj, h5py.Dataset) else None)
    time = f.get("time")
    nt = None if time is None else time.shape[0]
    linked: set = set()  # groups holding their link to /time
    for ds in datasets:
        if h5ds.is_scale(ds.id):
            continue
        where = ds.name.rsplit("/", 1)[0] or "/"
        for axis in range(ds.ndim):
            count = h5ds.get_num_scales(ds.id, axis)
            on_time = False
            if count == 0 and axis == 0 and nt is not None and ds.shape[0] == nt \
                    and where.split("/")[1:2] != ["modes"] and "frequency_map" not in where:
                ds.dims[0].attach_scale(time)
                ds.dims[0].label = "time"
                count, on_time = 1, True
            if count:
                if time is not None and where != "/" and where not in linked and (
                        on_time or h5ds.is_attached(ds.id, time.id, axis)):
                    if "time" not in f[where]:
                        f[where]["time"] = time
                    linked.add(where)
                continue
            group = f[where]
            scale = _scale(group, _axis_name(ds, axis), ds, axis)
            ds.dims[axis].attach_scale(scale)
            ds.dims[axis].label = scale.name.rsplit("/", 1)[-1]
