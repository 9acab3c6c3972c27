"""Dimension scales that make a v1 recording readable by xarray / h5netcdf (private).

netCDF-4 (and so ``xarray.open_dataset(path, engine="h5netcdf")``) needs every
dataset's axes to be HDF5 dimension scales. A v1 file written by cmtool carries:

- ``/channel`` (the channel names) and ``/time``, the scales of ``/data``'s two
  axes. ``/time`` is a netCDF "dimension without a variable": it names the axis
  and stores nothing (its values are ``k / fs``; writing them through gzip cost
  about 0.6 s per 5 M samples, a third of writing 2 channels of them), so
  xarray shows ``time`` as a dimension without coordinates;
- ``/race`` (``inner_race``, ``outer_race``) and ``/speed_time`` (s), the scales
  of ``/speed``'s axes.

cmtool's reader ignores them, but for ``/speed_time`` where ``/speed`` has no
``fs`` attribute: there it holds the knot times (``_hdf5_speed``).
"""

from __future__ import annotations

import h5py
import numpy as np

from ..speed import RACES

__all__ = ["attach_data_scales", "attach_speed_scales"]

# netCDF-4's mark of a dimension scale that holds no values (as written by netCDF-C)
_DIMENSION_ONLY = "This is a netCDF dimension but not a netCDF variable.{:10d}"


def _scale(f: h5py.File, name: str, values: np.ndarray) -> h5py.Dataset:
    ds = f.create_dataset(name, data=values)
    ds.make_scale(name)
    return ds


def attach_data_scales(f: h5py.File, data: h5py.Dataset, names: list[str]) -> None:
    """Create ``/channel`` and ``/time`` and attach them to ``/data``'s axes."""
    channel = _scale(f, "channel", np.array(names, dtype=h5py.string_dtype()))
    n = data.shape[1]
    time = f.create_dataset("time", shape=(n,), dtype=np.float32)  # never written: no storage
    time.make_scale(_DIMENSION_ONLY.format(n))
    data.dims[0].attach_scale(channel)
    data.dims[1].attach_scale(time)


def attach_speed_scales(f: h5py.File, times: np.ndarray) -> None:
    """Create ``/race`` and ``/speed_time`` (``times``) and attach them to ``/speed``'s axes."""
    speed = f["speed"]
    race = _scale(f, "race", np.array(RACES, dtype=h5py.string_dtype()))
    times = _scale(f, "speed_time", np.asarray(times, dtype=np.float64))
    times.attrs["units"] = "s"
    speed.dims[0].attach_scale(race)
    speed.dims[1].attach_scale(times)
