"""HDF5 recording format, schema v1 (the only module that imports h5py).

The contract, which any h5py program can write (see ``docs/recording-format.md``):

- root attributes ``cmtool_schema`` = 1 (int), ``fs`` (float, Hz), optional
  ``start_time`` (ISO 8601) and ``processing`` (array of strings);
- dataset ``/data``, float32 or float64, shape (n_channels, n_samples), with
  attributes ``channels`` and ``units`` (arrays of strings) and optional
  ``locations``, ``axes`` (strings), ``sensitivities`` and ``antialias_hz``
  (floats, NaN where unknown);
- optional groups ``/operating_condition`` (``inner_race_rpm``,
  ``outer_race_rpm``, optional ``radial_load_n``), ``/bearing`` (a
  ``designation`` from the catalogue, or the full geometry), ``/truth`` and
  ``/metadata`` (free scalar or string attributes; ``asset`` and
  ``measurement_point`` are the recording's identity);
- optional time-varying speeds ``/speed`` or ``/tacho`` (see ``_hdf5_speed``);
- dimension scales ``/time``, ``/channel`` (and ``/race``, ``/speed_time``) so
  that xarray / h5netcdf read the file (see ``_hdf5_scales``).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from datetime import timedelta
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from .._atomic import HDF5_SUFFIXES, atomic_output, raise_if_interrupted
from .._validation import (
    TimeRangeError,
    UnsupportedTimeError,
    check_int,
    check_time_range,
    invalid,
    iso_time,
)
from ..bearing import BearingGeometry, OperatingCondition
from ..exceptions import InvalidParameterError, RecordingError
from ..recording import (
    IDENTITY_KEYS,
    Channel,
    Recording,
    attribute_value,
    channel_row,
    check_duration,
    check_name,
    check_sample_rate,
    check_si_range,
    is_float_samples,
    one_line,
)
from ._files import input_file, locked_error
from ._hdf5_attrs import attr_number, attr_strings, attr_value
from ._hdf5_links import external_problem, link_problem, virtual_problem
from ._hdf5_scales import attach_data_scales, attach_speed_scales
from ._hdf5_speed import read_speed, write_speed

__all__ = [
    "HDF5_SUFFIXES",
    "SCHEMA_VERSION",
    "RecordingFile",
    "is_hdf5",
    "open_recording",
    "read_cmtool_hdf5",
    "write_recording",
]

logger = logging.getLogger(__name__)

SCHEMA_VERSION = 1
# the members of the root the reader opens (any other is ignored, and may dangle)
_MEMBERS = ("data", "operating_condition", "bearing", "truth", "metadata", "speed", "tacho")
_CHUNK_SAMPLES = 1 << 16
_WRITE_BLOCK = 16 * _CHUNK_SAMPLES  # samples per channel written in one h5py call
# the channel table is a set of attributes of '/data', each at most 64 KiB in an HDF5 object
# header: variable-length strings of 16 bytes, 4091 with the attribute's own header
MAX_CHANNELS = 4000


def is_hdf5(path: str | Path) -> bool:
    """Return True if ``path`` is an HDF5 file (cmtool or not)."""
    try:
        return h5py.is_hdf5(path)
    except (OSError, ValueError):
        return False


# What h5py raises on damaged metadata (found by fuzzing files byte by byte): a
# damaged object header gives KeyError, a damaged symbol table RuntimeError.
_H5PY_ERRORS = (OSError, KeyError, RuntimeError, ValueError, TypeError, UnicodeDecodeError)


def _first_line(exc: BaseException) -> str:
    # str(KeyError) quotes its message and escapes newlines: take the message itself
    text = str(exc.args[0] if len(exc.args) == 1 else exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}"


def _corrupt(path: Path, exc: BaseException) -> RecordingError:
    return RecordingError(f"{path.name} is a truncated or corrupt HDF5 file "
                          f"({_first_line(exc)}).")


def _optional_floats(attrs: Mapping[str, Any], key: str, n: int, name: str) -> list[Any]:
    """Return a per-channel float attribute (NaN = unknown -> None); n Nones when absent."""
    if key not in attrs:
        return [None] * n
    raw = np.asarray(attrs[key])
    if raw.dtype.kind not in "fiu":  # text and booleans would convert silently
        raise RecordingError(f"{name}: '/data' attribute {key!r} must hold numbers.")
    if raw.ndim > 1:
        raise RecordingError(f"{name}: '/data' attribute {key!r} must be a 1-D array (one "
                             f"number per channel), got shape {raw.shape}.")
    values = np.atleast_1d(raw.astype(np.float64)).tolist()
    return [None if math.isnan(v) else v for v in values]


def _closed(path: Path) -> RecordingError:
    return RecordingError(f"{path.name}: the recording file is closed; open it again with "
                          "open_recording().")


class _ChannelView:
    """A lazy 1-D view of one channel: slicing reads only the requested samples."""

    def __init__(self, dataset: h5py.Dataset, row: int, path: Path) -> None:
        self._dataset = dataset
        self._row = row
        self._path = path
        self.shape = (dataset.shape[1],)
        self.dtype = dataset.dtype.newbyteorder("=")  # '>f8' is read as this machine's
        self.ndim = 1

    def __len__(self) -> int:
        return self.shape[0]

    def __getitem__(self, key: slice) -> np.ndarray:
        if not isinstance(key, slice):
            raise TypeError("a channel view takes only slices")
        if key.step is not None and (isinstance(key.step, bool) or
                                     not isinstance(key.step, int | np.integer) or key.step < 1):
            # h5py reads forward only; its own error would not say which view
            raise InvalidParameterError(f"{self._path.name}: a channel view reads forward only: "
                                        f"the slice step must be an integer >= 1, got "
                                        f"{key.step!r}; reverse the samples read instead.")
        for what, bound in (("start", key.start), ("stop", key.stop)):
            if bound is not None and (isinstance(bound, bool) or
                                      not isinstance(bound, int | np.integer)):
                # h5py's TypeError would be reported as a corrupt file
                raise InvalidParameterError(f"{self._path.name}: a channel view takes integer "
                                            f"slice bounds or None, but the {what} is "
                                            f"{bound!r}.")
        if not self._dataset.id.valid:
            raise _closed(self._path)
        try:
            return np.asarray(self._dataset[self._row, key], dtype=np.float64)
        except _H5PY_ERRORS as exc:
            raise RecordingError(f"{self._path.name}: cannot read '/data' (truncated or "
                                 f"corrupt file?): {_first_line(exc)}") from None


class RecordingFile:
    """An open v1 recording whose samples are read only on request.

    Use :func:`open_recording` to create one. The header (sample rate, channels,
    bearing, condition, truth, metadata) is read and checked on opening; the
    samples stay on disk until :meth:`read` or a :meth:`channel_view` slice.
    """

    def __init__(self, path: str | Path) -> None:
        # missing, folder, FIFO, unreadable or '' (Path('') is '.'): said so, never "not HDF5"
        self.path = input_file(path)
        self._file = _open_h5(self.path)
        try:
            self._read_header()
        except RecordingError:
            self._file.close()
            raise
        except _H5PY_ERRORS as exc:  # damaged metadata: h5py raises any of these
            self._file.close()
            raise _corrupt(self.path, exc) from None
        except BaseException:
            self._file.close()
            raise

    def _read_header(self) -> None:
        f, name = self._file, self.path.name
        if "cmtool_schema" not in f.attrs:
            raise RecordingError(f"{name}: not a cmtool recording (no 'cmtool_schema' "
                                 "root attribute; see docs/recording-format.md).")
        schema = attr_value(f.attrs, "cmtool_schema", f"{name}: root")
        if schema != SCHEMA_VERSION:
            raise RecordingError(f"{name}: unsupported cmtool_schema {schema!r}; this "
                                 f"version reads schema {SCHEMA_VERSION}.")
        if "fs" not in f.attrs:
            raise RecordingError(f"{name}: missing root attribute 'fs' (sample rate, Hz).")
        fs = attr_number(f.attrs, "fs", f"{name}: root")
        if fs <= 0:
            raise RecordingError(f"{name}: 'fs' must be positive, got {fs!r}.")
        # the rule of Recording, named with the file (its own words for fs <= 0, an attribute)
        self.fs = check_sample_rate(fs, where=f"{name}: ")
        for member in _MEMBERS:  # h5py's KeyError for a link to a missing file reads as damage
            problem = link_problem(f, member, self.path) if member in f else None
            if problem is not None:
                raise RecordingError(f"{name}: '/{member}' {problem}.")
        if "data" not in f or not isinstance(f["data"], h5py.Dataset):
            raise RecordingError(f"{name}: missing dataset '/data'.")
        data = f["data"]
        for member in ("data", "speed"):  # a missing source would be read as zeros
            if member in f and isinstance(f[member], h5py.Dataset):
                problem = (virtual_problem(f[member], self.path)
                           or external_problem(f[member]))
                if problem is not None:
                    raise RecordingError(f"{name}: '/{member}' {problem}.")
        if data.ndim != 2:
            raise RecordingError(f"{name}: '/data' must have shape (n_channels, n_samples), "
                                 f"got shape {data.shape}.")
        if data.shape[0] == 0 or data.shape[1] == 0:
            raise RecordingError(f"{name}: '/data' is empty (shape {data.shape}).")
        try:  # the rule of Recording, so that inspect and diagnose refuse what read() would
            check_duration(data.shape[1], fs)
        except RecordingError as exc:
            raise RecordingError(f"{name}: {exc}") from None
        if not is_float_samples(data.dtype):
            raise RecordingError(f"{name}: '/data' must be float32 or float64, "
                                 f"not {data.dtype}.")
        self._data = data
        # samples of either byte order are read in this machine's (HDF5 converts them)
        self._dtype = data.dtype.newbyteorder("=")
        n_ch = data.shape[0]
        for key in ("channels", "units"):
            if key not in data.attrs:
                raise RecordingError(f"{name}: '/data' lacks the {key!r} attribute.")
        where = f"{name}: '/data'"
        names = attr_strings(data.attrs, "channels", where)
        units = attr_strings(data.attrs, "units", where)
        locations = (attr_strings(data.attrs, "locations", where) if "locations" in data.attrs
                     else [""] * n_ch)
        axes = attr_strings(data.attrs, "axes", where) if "axes" in data.attrs else [""] * n_ch
        sensitivities = _optional_floats(data.attrs, "sensitivities", n_ch, name)
        antialias = _optional_floats(data.attrs, "antialias_hz", n_ch, name)
        for key, values in (("channels", names), ("units", units), ("locations", locations),
                            ("axes", axes), ("sensitivities", sensitivities),
                            ("antialias_hz", antialias)):
            if len(values) != n_ch:
                raise RecordingError(f"{name}: '/data' has {n_ch} channel(s) but "
                                     f"{len(values)} {key}.")
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:  # as Recording refuses them, so that inspect and diagnose agree
            raise RecordingError(f"{name}: channel name {twice[0]!r} appears more than once "
                                 f"in '/data' (channels {names}).")
        try:
            self.channels = tuple(
                Channel(name=n, unit=u, location=loc or None, axis=ax or None,
                        sensitivity=sens, antialias_hz=aa)
                for n, u, loc, ax, sens, aa in zip(names, units, locations, axes,
                                                   sensitivities, antialias, strict=True))
        except RecordingError as exc:
            raise RecordingError(f"{name}: {exc}") from None
        self.start_time = None
        if "start_time" in f.attrs:
            text = attr_value(f.attrs, "start_time", f"{name}: root")
            try:
                self.start_time = iso_time(str(text))
            except UnsupportedTimeError as exc:  # a leap second, a year beyond 1..9999
                raise RecordingError(f"{name}: 'start_time' {exc}.") from None
            except ValueError:
                raise RecordingError(f"{name}: 'start_time' is not ISO 8601: {text!r}.") from None
        self.processing = tuple(attr_strings(f.attrs, "processing", f"{name}: root")) \
            if "processing" in f.attrs else ()
        self.condition = self._read_condition()
        self.bearing = self._read_bearing()
        self.truth = self._read_attrs("truth")
        self.metadata = self._read_attrs("metadata")
        for key in IDENTITY_KEYS:
            value = self.metadata.pop(key, None)
            if value is not None and (not isinstance(value, str) or not value.strip()):
                raise RecordingError(f"{name}: /metadata attribute {key!r} must be a "
                                     f"non-empty string, got {value!r}.")
            if value is not None:
                check_name(f"{name}: /metadata attribute {key!r}", value)
            setattr(self, key, value)
        self.truth = self._recordable("truth", self.truth)
        self.metadata = self._recordable("metadata", self.metadata)
        rpm = None if self.condition is None else (self.condition.inner_race_rpm,
                                                   self.condition.outer_race_rpm)
        self.speed = read_speed(f, name, data.shape[1], fs, rpm)
        if self.speed is not None:
            load = 0.0 if self.condition is None else self.condition.radial_load
            self.condition = OperatingCondition.from_speed(
                self.speed, radial_load=load, start=0.0, stop=self.duration)

    def _read_condition(self) -> OperatingCondition | None:
        if "operating_condition" not in self._file:
            return None
        attrs = self._file["operating_condition"].attrs
        where = f"{self.path.name}: /operating_condition"
        if "inner_race_rpm" not in attrs:
            raise RecordingError(f"{where} lacks 'inner_race_rpm'.")
        inner = attr_number(attrs, "inner_race_rpm", where)
        outer = attr_number(attrs, "outer_race_rpm", where) if "outer_race_rpm" in attrs else 0.0
        load = attr_number(attrs, "radial_load_n", where) if "radial_load_n" in attrs else 0.0
        try:
            return OperatingCondition.from_rpm(inner, outer, radial_load=load)
        except InvalidParameterError as exc:
            raise RecordingError(f"{where}: {exc}") from None

    def _read_bearing(self) -> BearingGeometry | None:
        if "bearing" not in self._file:
            return None
        attrs = self._file["bearing"].attrs
        values = {k: attr_value(attrs, k, f"{self.path.name}: /bearing") for k in attrs}
        try:
            return BearingGeometry.from_dict(values)
        except (InvalidParameterError, TypeError) as exc:
            raise RecordingError(f"{self.path.name}: /bearing: {exc}") from None

    def _read_attrs(self, group: str) -> dict[str, Any]:
        if group not in self._file:
            return {}
        attrs = self._file[group].attrs
        return {k: attr_value(attrs, k, f"{self.path.name}: /{group}") for k in attrs}

    def _recordable(self, group: str, values: dict[str, Any]) -> dict[str, Any]:
        """Return the attributes of ``group`` a Recording holds; skip others with a warning.

        Another program may store what a Recording does not hold (a complex number,
        an object reference, a ragged or an empty attribute); the samples are read all
        the same.
        """
        kept = {}
        for key, value in values.items():
            try:
                kept[key] = attribute_value(f"/{group} attribute {key!r}", key, value)
            except RecordingError as exc:
                logger.warning("%s: %s The attribute is not read.", self.path.name, exc)
        return kept

    @property
    def n_samples(self) -> int:
        """Samples per channel."""
        return int(self._data.shape[1])

    @property
    def duration(self) -> float:
        """Length [s]."""
        return self.n_samples / self.fs

    @property
    def channel_names(self) -> tuple[str, ...]:
        """Channel names, in data order."""
        return tuple(c.name for c in self.channels)

    def _rows(self, channels: Sequence[str | int] | str | int | None) -> list[int]:
        if channels is None:
            return list(range(len(self.channels)))
        if isinstance(channels, str | int | np.integer):
            channels = [channels]
        try:
            chosen = list(channels)
        except TypeError:
            raise InvalidParameterError(
                f"{self.path.name}: channels must be a name, an index or a sequence of them, "
                f"got {type(channels).__name__}.") from None
        if not chosen:
            raise InvalidParameterError(f"{self.path.name}: no channel selected (channels is "
                                        "empty); give at least one, or None for all.")
        try:
            return [channel_row(self.channels, ch) for ch in chosen]
        except RecordingError as exc:
            raise RecordingError(f"{self.path.name}: {exc}") from None

    @property
    def closed(self) -> bool:
        """True once :meth:`close` has run; reading the samples is then refused."""
        return not self._file

    def check_open(self) -> None:
        """Raise :class:`RecordingError` (the file is closed) once :meth:`close` has run."""
        if self.closed:  # h5py's own error on a closed file reads like damage
            raise _closed(self.path)

    def read(self, channels: Sequence[str | int] | str | int | None = None, *,
             start: int = 0, stop: int | None = None) -> Recording:
        """Read samples ``start:stop`` of the given channels into a :class:`Recording`.

        Parameters
        ----------
        channels : str, int, sequence of them, or None, optional
            Names or rows of the channels, in the order wanted; default all.
        start : int, optional
            First sample, ``0 <= start < n_samples``. No negative indices: a
            window always counts from the file's first sample.
        stop : int or None, optional
            One past the last sample, ``> start``; default (and at most) ``n_samples``.

        Returns
        -------
        Recording
            Its ``start_time`` is the file's plus ``start / fs`` and its speed
            profile starts at ``start`` (t = 0 at the window's first sample).

        Raises
        ------
        InvalidParameterError
            If ``start`` or ``stop`` is not an integer >= 0 (a float with a
            fraction, NaN, Inf, a bool or None for ``start``), or if no channel
            is selected.
        RecordingError
            If ``stop <= start``, ``start`` lies beyond the end, a channel is
            unknown, the file is closed or ``/data`` cannot be read.
        """
        self.check_open()
        start = check_int("start", start, minimum=0)
        if stop is not None:
            stop = check_int("stop", stop, minimum=0)
            if stop <= start:
                raise RecordingError(f"{self.path.name}: empty sample range {start}:{stop}.")
        rows = self._rows(channels)
        if start >= self.n_samples:
            raise RecordingError(f"{self.path.name}: start ({start}) lies beyond the last "
                                 f"sample ({self.n_samples} samples per channel).")
        stop = self.n_samples if stop is None else min(stop, self.n_samples)
        try:
            source = (self._data if self._data.dtype == self._dtype
                      else self._data.astype(self._dtype))
            if rows == list(range(len(self.channels))):
                data = source[:, start:stop]
            else:  # one row at a time: h5py reads only those chunks
                data = np.empty((len(rows), stop - start), dtype=self._dtype)
                for i, r in enumerate(rows):
                    data[i] = source[r, start:stop]
        except _H5PY_ERRORS as exc:
            raise RecordingError(f"{self.path.name}: cannot read '/data' (truncated or "
                                 f"corrupt file?): {_first_line(exc)}") from None
        data.setflags(write=False)
        speed = self.speed
        if speed is not None and (start, stop) != (0, self.n_samples):
            speed = speed.between(start / self.fs, stop / self.fs)  # t = 0 at `start`
        start_time = self.start_time
        if start_time is not None and start:  # the window's first sample comes later
            try:
                start_time = check_time_range(start_time + timedelta(seconds=start / self.fs))
            except (OverflowError, TimeRangeError):
                raise RecordingError(
                    f"{self.path.name}: the window from sample {start} would start "
                    f"{start / self.fs:g} s after 'start_time' {self.start_time.isoformat()}, "
                    "past 9999-12-31 (UTC), the latest time cmtool can take.") from None
        try:
            return Recording(
                data=data, fs=self.fs, channels=tuple(self.channels[r] for r in rows),
                start_time=start_time, asset=self.asset,
                measurement_point=self.measurement_point, bearing=self.bearing,
                condition=self.condition, speed=speed, truth=self.truth,
                metadata=self.metadata, processing=self.processing,
            )
        except RecordingError as exc:  # NaN samples, say: the message names no file
            raise RecordingError(f"{self.path.name}: {exc}") from None

    def check_samples(self, block: int = 1 << 20) -> None:
        """Scan every sample block by block; raise if one is NaN or Inf or overflows in SI.

        What :meth:`read` refuses, refused without reading the whole file: a NaN
        or Inf sample, or one that is inf once converted to SI (1e308 g), named
        by channel, sample and unit as :class:`~cmtool.recording.Recording` does.
        Memory stays bounded by ``block`` samples per channel, whatever the length,
        plus, for a chunked file some of whose chunks were never written, a few
        bytes per column of chunks written. Chunks never written all read as one
        value (the fill value, or 0), so one sample of them is read per row of
        chunks, in its place in sample order: a file of a few kB may declare 1e11
        such samples.

        Raises
        ------
        RecordingError
            Naming the file: for such a sample, or if ``/data`` cannot be read.
        """
        self.check_open()
        try:
            starts, probes = self._stored_blocks(block)
            for start in starts:
                while probes and probes[0][0] < start:
                    self._check_part(*probes.pop(0))
                self._check_part(start, slice(None), block)
            for probe in probes:
                self._check_part(*probe)
        except RecordingError:
            raise
        except _H5PY_ERRORS as exc:
            raise RecordingError(f"{self.path.name}: cannot read '/data' (truncated or "
                                 f"corrupt file?): {_first_line(exc)}") from None

    def _check_part(self, start: int, rows: slice, length: int = 1) -> None:
        part = self._data[rows, start:start + length]
        if not np.isfinite(part).all():
            raise RecordingError(f"{self.path.name}: '/data' holds NaN or Inf samples.")
        try:
            check_si_range(part, tuple(self.channels[rows]), start=start)
        except RecordingError as exc:
            raise RecordingError(f"{self.path.name}: {exc}") from None

    def _stored_blocks(self, block: int) -> tuple[Sequence[int], list[tuple[int, slice]]]:
        """Return the blocks to read and one sample to read of each row of unwritten chunks.

        The blocks (their first samples, ``block`` samples each) are every block,
        or, where some chunks were never written, those that hold a written one.
        Each probe ``(start, rows)`` is the first sample of the first chunk never
        written in those rows of ``/data``, sorted by ``start``.
        """
        ds, n = self._data, self.n_samples
        every = range(0, n, block)
        if ds.is_virtual or ds.external:  # the samples live elsewhere
            return every, []
        if ds.chunks is None:  # contiguous: stored whole, or never written
            return (every, []) if ds.id.get_storage_size() else ([], [(0, slice(None))])
        rows, width = ds.chunks
        bands, columns = math.ceil(ds.shape[0] / rows), math.ceil(n / width)
        written: dict[int, int] = {}  # column of chunks -> bit mask of its written bands

        def seen(info: Any) -> None:
            band, column = info.chunk_offset[0] // rows, info.chunk_offset[1] // width
            written[column] = written.get(column, 0) | 1 << band

        try:
            if ds.id.get_num_chunks() == bands * columns:
                return every, []
            ds.id.chunk_iter(seen)
        except (AttributeError, NotImplementedError):  # HDF5 before 1.12.3 lists none
            return every, []
        probes = []
        for band in range(bands):
            column = next((c for c in range(columns) if not written.get(c, 0) >> band & 1), None)
            if column is not None:
                probes.append((column * width, slice(band * rows, (band + 1) * rows)))
        starts = sorted({s for c in written
                         for s in range(c * width // block * block, min((c + 1) * width, n),
                                        block)})
        return starts, sorted(probes, key=lambda probe: probe[0])

    def channel_view(self, channel: str | int) -> _ChannelView:
        """Return a lazy 1-D view of one channel (float64 slices, read on demand).

        The view takes slices with a step of None or >= 1 (no reversed reads).
        """
        self.check_open()
        return _ChannelView(self._data, self._rows(channel)[0], self.path)

    def close(self) -> None:
        """Close the file."""
        self._file.close()

    def __enter__(self) -> RecordingFile:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _open_h5(path: Path) -> h5py.File:
    """Open ``path``, a file :func:`input_file` has checked, as HDF5 for reading."""
    try:
        is_hdf5 = h5py.is_hdf5(path)
    except OSError as exc:
        raise RecordingError(f"Cannot read {str(path)!r}: {exc}.") from None
    if not is_hdf5:
        raise RecordingError(f"{path.name} is not an HDF5 file.")
    try:
        return h5py.File(path, "r")
    except _H5PY_ERRORS as exc:
        locked = locked_error(path, exc)
        if locked is not None:
            raise locked from None
        raise RecordingError(f"{path.name} is a truncated or corrupt HDF5 file ({exc}).") from None


def open_recording(path: str | Path) -> RecordingFile:
    """Open a v1 recording lazily; use as a context manager.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    RecordingFile

    Raises
    ------
    RecordingError
        If the file is missing, not HDF5, corrupt, or breaks the v1 schema.

    Examples
    --------
    >>> import tempfile, numpy as np
    >>> from cmtool import Channel, Recording
    >>> from cmtool.io import write_recording
    >>> rec = Recording(data=np.ones((2, 100)), fs=1e3,
    ...                 channels=[Channel(name="x", unit="g"), Channel(name="y", unit="g")])
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     _ = write_recording(rec, f"{tmp}/r.h5")
    ...     with open_recording(f"{tmp}/r.h5") as f:
    ...         print(f.channel_names, f.n_samples, f.channel_view("y")[:3])
    ('x', 'y') 100 [1. 1. 1.]
    """
    return RecordingFile(path)


def _set_attrs(group: h5py.Group, values: Mapping[str, Any], where: str) -> None:
    for key, value in values.items():
        if value is None:
            continue
        if isinstance(value, np.generic):
            value = value.item()
        if not isinstance(value, bool | int | float | str | list | tuple | np.ndarray):
            raise InvalidParameterError(
                f"{where} value {key!r} must be a number, string or array, "
                f"not {type(value).__name__}."
            )
        try:
            if isinstance(value, list | tuple) and all(isinstance(v, str) for v in value):
                value = np.array(value, dtype=h5py.string_dtype())
            elif isinstance(value, list | tuple):
                value = np.asarray(value)
                if value.dtype.kind == "U":  # nested lists of text (Recording checked them)
                    value = value.astype(h5py.string_dtype())
            group.attrs[key] = value
        # h5py's words for what HDF5 cannot hold: an int beyond 64 bits, text mixed with
        # numbers, a lone surrogate, more than an object header's 64 KiB
        except (TypeError, ValueError, OverflowError, RuntimeError) as exc:
            raise InvalidParameterError(
                f"{where} value {key!r} cannot be stored in an HDF5 attribute: "
                f"{one_line(str(exc))[:200]}.") from None


def write_recording(recording: Recording, path: str | Path, *, overwrite: bool = False,
                    compression: str | None = "gzip") -> Path:
    """Write ``recording`` to ``path`` in the v1 HDF5 format, atomically.

    The file is written under a hidden temporary name in the same folder, flushed
    and renamed into place (:func:`cmtool._atomic.atomic_output`), so an
    interrupted write never leaves a partial file under the final name and an
    existing file is never half-replaced.

    Parameters
    ----------
    recording : Recording
    path : str or Path
    overwrite : bool, optional
        Replace an existing file. Default False: an existing file is an error.
    compression : {'gzip', None}, optional
        Compression of ``/data`` (chunks of one channel by 65536 samples). The
        other filters of h5py (``'lzf'``, a gzip level from 0 to 9) are passed
        on; a name h5py does not know is refused.

    Returns
    -------
    Path
        The path written.

    Raises
    ------
    InvalidParameterError
        If ``compression`` names no filter of h5py, or the file cannot be
        written (see :func:`cmtool._atomic.atomic_output`); nothing is left
        under ``path``.
    """
    if not isinstance(recording, Recording):
        raise TypeError(f"recording must be a Recording, got {type(recording).__name__}")
    path = Path(path)
    with atomic_output(path, overwrite=overwrite) as tmp, h5py.File(tmp, "w") as f:
        _write(f, recording, compression)
    logger.info("wrote %s (%d ch x %d samples)", path, recording.n_channels,
                recording.n_samples)
    return path


def _write(f: h5py.File, rec: Recording, compression: str | None) -> None:
    ds = create_data(f, rec, rec.n_samples, compression)
    # block by block: Python regains control between blocks, so Ctrl-C stops a long write
    for start in range(0, rec.n_samples, _WRITE_BLOCK):
        ds[:, start:start + _WRITE_BLOCK] = rec.data[:, start:start + _WRITE_BLOCK]
        raise_if_interrupted()
    write_attributes(f, ds, rec)


def create_data(f: h5py.File, rec: Recording, n_samples: int, compression: str | None
                ) -> h5py.Dataset:
    """Set the root attributes of ``rec`` and create its ``/data`` of ``n_samples``."""
    if rec.n_channels > MAX_CHANNELS:
        raise RecordingError(f"The recording has {rec.n_channels} channels; a cmtool HDF5 file "
                             f"holds at most {MAX_CHANNELS} (a table read with one row per "
                             "channel, not per time step?).")
    f.attrs["cmtool_schema"] = SCHEMA_VERSION
    f.attrs["fs"] = float(rec.fs)
    if rec.start_time is not None:
        f.attrs["start_time"] = rec.start_time.isoformat()
    if rec.processing:
        f.attrs["processing"] = np.array(rec.processing, dtype=h5py.string_dtype())
    chunks = (1, min(n_samples, _CHUNK_SAMPLES))
    kwargs: dict[str, Any] = {"chunks": chunks}
    if compression is not None:
        kwargs.update(compression=compression, shuffle=True)
    try:
        return f.create_dataset("data", shape=(rec.n_channels, n_samples),
                                dtype=rec.data.dtype, **kwargs)
    except (ValueError, TypeError) as exc:  # h5py: 'Compression filter "zip" is unavailable'
        if compression is None or not ("filter" in str(exc) or isinstance(exc, TypeError)):
            raise
        raise invalid("compression", "'gzip', None, and the other filters h5py has ('lzf', a "
                      "gzip level from 0 to 9)", compression) from None


def write_attributes(f: h5py.File, ds: h5py.Dataset, rec: Recording) -> None:
    """Write everything of ``rec`` but its samples (``ds`` is its ``/data``)."""
    strings = h5py.string_dtype()
    ds.attrs["channels"] = np.array([c.name for c in rec.channels], dtype=strings)
    ds.attrs["units"] = np.array([c.unit for c in rec.channels], dtype=strings)
    if any(c.location for c in rec.channels):
        ds.attrs["locations"] = np.array([c.location or "" for c in rec.channels],
                                         dtype=strings)
    if any(c.axis for c in rec.channels):
        ds.attrs["axes"] = np.array([c.axis or "" for c in rec.channels], dtype=strings)
    for key, attr in (("sensitivities", "sensitivity"), ("antialias_hz", "antialias_hz")):
        values = [getattr(c, attr) for c in rec.channels]
        if any(v is not None for v in values):
            ds.attrs[key] = np.array([np.nan if v is None else v for v in values])
    attach_data_scales(f, ds, [c.name for c in rec.channels])
    if rec.speed is not None:
        attach_speed_scales(f, write_speed(f, rec.speed, ds.shape[1], rec.fs))
    condition = rec.condition
    if rec.speed is not None and condition is not None:
        # the means over the samples written: a streamed file's template holds one sample
        condition = OperatingCondition.from_speed(rec.speed, radial_load=condition.radial_load,
                                                  start=0.0, stop=ds.shape[1] / rec.fs)
    if condition is not None:
        g = f.create_group("operating_condition")
        g.attrs["inner_race_rpm"] = condition.inner_race_rpm
        g.attrs["outer_race_rpm"] = condition.outer_race_rpm
        g.attrs["radial_load_n"] = condition.radial_load
    if rec.bearing is not None:
        _set_attrs(f.create_group("bearing"), rec.bearing.to_dict(), "bearing")
    identity = {k: getattr(rec, k) for k in IDENTITY_KEYS if getattr(rec, k) is not None}
    for group, values in (("truth", rec.truth), ("metadata", {**rec.metadata, **identity})):
        if values:
            _set_attrs(f.create_group(group), values, group)


def read_cmtool_hdf5(path: str | Path, *,
                     channels: Sequence[str | int] | str | int | None = None) -> Recording:
    """Read a whole v1 recording (or some of its channels)."""
    with open_recording(path) as f:
        return f.read(channels)

