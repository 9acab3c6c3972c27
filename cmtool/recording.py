"""The measured (or simulated) signal: :class:`Recording` and :class:`Channel`.

A recording is immutable: its data array is read-only and every change returns
a new object, so one recording can be shared by many threads of a service.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import unicodedata
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from datetime import datetime
from types import MappingProxyType
from typing import Any, Self

import numpy as np
from numpy.typing import NDArray

from ._frozen import FrozenMapping, ReadOnlyArrays
from ._validation import (
    TimeRangeError,
    check_fs,
    check_time_range,
    control_character,
    fs_too_high,
    invalid,
    one_line,
)
from .bearing import BearingGeometry, OperatingCondition
from .exceptions import CmtoolError, InvalidParameterError, RecordingError
from .speed import SpeedProfile

__all__ = ["IDENTITY_KEYS", "MAX_ATTRIBUTE_BYTES", "MAX_DURATION", "MAX_DURATION_YEARS",
           "UNITS", "Channel", "Recording", "attribute_value", "channel_row", "check_duration",
           "check_sample_rate",
           "check_name", "check_processing", "check_si_range", "control_character",
           "is_float_samples", "one_line", "si_overflow", "si_overflow_message"]

logger = logging.getLogger(__name__)

STANDARD_GRAVITY = 9.80665  # m/s^2 per g

UNITS: Mapping[str, tuple[str, float]] = MappingProxyType({
    "g": ("acceleration", STANDARD_GRAVITY),
    "m/s^2": ("acceleration", 1.0),
    "mm/s^2": ("acceleration", 1e-3),
    "m/s": ("velocity", 1.0),
    "mm/s": ("velocity", 1e-3),
    "m": ("displacement", 1.0),
    "mm": ("displacement", 1e-3),
    "um": ("displacement", 1e-6),
})
"""Known channel units: quantity and the factor that converts to SI."""

FINITE_CHECK_BLOCK = 1 << 22  # samples; bounds the temporary mask of the NaN check

#: Longest recording [s], about 317 years, and the latest speed-profile knot the model
#: takes (``cmtool.model._limits.MAX_PROFILE_TIME`` is this bound): no machine runs that
#: long, so a longer duration means a wrong sample rate (a denormal fs gives an infinite
#: one), and every sample time k / fs stays a finite float that a ``datetime.timedelta``
#: (at most 1e9 days) can add to the start time.
MAX_DURATION = 1e10

#: :data:`MAX_DURATION` in Julian years (365.25 days), for the messages.
MAX_DURATION_YEARS = MAX_DURATION / (365.25 * 86400.0)

IDENTITY_KEYS = ("asset", "measurement_point")
"""Identity fields of a recording, stored as ``/metadata`` attributes of the same names."""

def check_sample_rate(fs: Any, *, where: str = "",
               error: type[CmtoolError] = RecordingError) -> float:
    """Return ``fs`` [Hz] as a float if a recording may have that sample rate, else raise.

    Positive and finite (:func:`cmtool._validation.check_fs`) and at most
    ``cmtool._validation.MAX_FS`` (:func:`cmtool._validation.fs_too_high`: a higher
    one is a unit error), in one place for :class:`Recording`, the readers and the
    command line.

    Parameters
    ----------
    fs : object
    where : str, optional
        Put before the message, such as a file's name and ``': '``.
    error : type, optional
        The error raised (:class:`RecordingError`; an option's value is an
        :class:`InvalidParameterError`).
    """
    try:
        fs = check_fs(fs)
    except InvalidParameterError as exc:
        raise error(f"{where}{exc}") from None
    too_high = fs_too_high(fs)  # a unit error, whose sample counts would overflow later
    if too_high is not None:
        raise error(f"{where}{too_high}")
    return fs


def check_duration(n_samples: int, fs: float) -> None:
    """Raise :class:`RecordingError` if ``n_samples`` at ``fs`` [Hz] outlast :data:`MAX_DURATION`.

    The lower bound of the sample rate, ``n_samples / MAX_DURATION``, in one place:
    :class:`Recording` and the lazy HDF5 reader apply it.
    """
    duration = n_samples / fs
    if not duration <= MAX_DURATION:  # inf, from a denormal fs, too
        raise RecordingError(
            f"The sample rate fs = {fs!r} Hz is too low: {n_samples} sample(s) would last "
            f"{duration:.3g} s, more than {MAX_DURATION:.3g} s ({MAX_DURATION_YEARS:.0f} "
            "years); give fs in Hz.")


def check_name(what: str, value: str) -> None:
    """Raise :class:`RecordingError` if the name ``value`` holds a control character."""
    bad = control_character(value)
    if bad is not None:
        raise RecordingError(f"{what} must not hold control characters (tab, newline, NUL, "
                             f"...): {value!r} holds {bad}.")


def _check_storable(what: str, value: Any) -> None:
    """Refuse a NUL in free text (HDF5 strings cannot hold one), in lists too."""
    if isinstance(value, str) and "\0" in value:
        raise RecordingError(f"{what} holds a NUL character, which a recording file cannot "
                             f"store: {value!r}.")
    if isinstance(value, list | tuple):
        for item in value:
            _check_storable(what, item)


#: Most bytes the values of one ``truth`` or ``metadata`` attribute (with its name and one
#: 16-byte dimension per level of nesting) may take: an HDF5 attribute must fit its object
#: header message of 64 KiB (a list of 8000 floats fits, of 8200 does not). Text takes 16
#: bytes an item there, its characters are kept elsewhere; a single text has no bound.
MAX_ATTRIBUTE_BYTES = 65000

_INT_RANGE = (-(2**63), 2**64 - 1)  # what an HDF5 attribute holds: int64 and uint64


def _kind_of(value: Any) -> str:
    return "a dict" if isinstance(value, Mapping) else f"of type {type(value).__name__}"


def _scalar_value(what: str, value: Any) -> Any:
    """Return one attribute value (not a list) as stored and read back, else raise."""
    if isinstance(value, np.generic):
        value = value.item()
    if value is None:
        raise RecordingError(f"{what} is None, which a recording file cannot store (NaN "
                             "marks a missing number).")
    if isinstance(value, bool):
        return bool(value)
    if isinstance(value, int):
        if not _INT_RANGE[0] <= value <= _INT_RANGE[1]:
            raise RecordingError(f"{what} is an integer of {int(value).bit_length()} bits, "
                                 "beyond the 64 bits a recording file stores; store it as "
                                 "text.")
        return int(value)
    if isinstance(value, float):
        return float(value)
    if isinstance(value, str):
        _check_storable(what, value)  # a NUL
        try:
            value.encode("utf-8")
        except UnicodeEncodeError:  # a lone surrogate: stored, it would not read back
            raise RecordingError(f"{what} is not valid Unicode text (it holds a lone "
                                 f"surrogate): {value!r}.") from None
        return str.__str__(value)
    nested = " (nested mappings are not stored: store it as JSON text)" \
        if isinstance(value, Mapping) else ""
    raise RecordingError(f"{what} is {_kind_of(value)}{nested}; a recording file stores "
                         "numbers, booleans, text and (nested) lists of one of them.")


def _leaves(value: Any) -> Iterator[Any]:
    stack = [value]
    while stack:
        item = stack.pop()
        if isinstance(item, np.ndarray):
            item = item.tolist()
        if isinstance(item, list | tuple):
            stack.extend(reversed(item))
        else:
            yield item


def attribute_value(what: str, key: str, value: Any) -> Any:
    """Return ``value`` as a recording file stores it and reads it back, else raise.

    A ``truth`` or ``metadata`` value is a number (an integer within 64 bits), a
    boolean, text without a NUL, or a rectangular list (of any nesting) of numbers
    and booleans or of text; a tuple or numpy array becomes a list, a numpy scalar
    a Python one, as a read gives them back.

    Parameters
    ----------
    what : str
        Names the value in a message, such as ``"metadata value 'gain'"``.
    key : str
        The attribute's name, whose length counts towards :data:`MAX_ATTRIBUTE_BYTES`.
    value : object

    Returns
    -------
    object
        A bool, int, float, str or list.

    Raises
    ------
    RecordingError
        If a recording file cannot store ``value`` so that it reads back equal:
        None, a mapping, bytes, a complex number, an integer beyond 64 bits, text
        mixed with numbers, ragged or too large lists, any other object.

    Examples
    --------
    >>> attribute_value("metadata value 'x'", "x", (1, 2.5))
    [1.0, 2.5]
    """
    if isinstance(value, np.ndarray):
        value = value.tolist()  # a 0-d array gives its scalar
    if not isinstance(value, list | tuple):
        return _scalar_value(what, value)
    try:  # the usual list of numbers, checked without a loop in Python
        arr = np.asarray(value)
        if arr.dtype.kind in "biuf":
            out = arr.tolist()
            # a float list is exact when it equals the values given (2**63 + 1 does not)
            if arr.dtype.kind != "f" or out == value:
                _check_size(what, key, arr, 0)
                return out
    except (ValueError, TypeError, OverflowError):  # ragged, or arrays inside: looked at below
        pass
    _check_storable(what, value)  # a NUL, named as before for a list
    leaves = [_scalar_value(f"{what}: an item", leaf) for leaf in _leaves(value)]
    texts = sum(isinstance(leaf, str) for leaf in leaves)
    if 0 < texts < len(leaves):
        raise RecordingError(f"{what} mixes text and numbers; a recording file stores a list "
                             "of numbers or a list of text.")
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError, OverflowError):  # ragged rows
        raise RecordingError(f"{what} is a ragged list (its rows have different lengths); "
                             "a recording file stores rectangular lists only.") from None
    if arr.dtype.kind == "O" or (arr.dtype.kind == "f" and any(
            isinstance(leaf, int) and not isinstance(leaf, bool) and float(leaf) != leaf
            for leaf in leaves)):
        raise RecordingError(f"{what} mixes integers and numbers that no one 64-bit type "
                             "holds exactly; store them as floats or as text.")
    _check_size(what, key, arr, texts)
    return arr.tolist()


def _check_size(what: str, key: str, arr: np.ndarray, texts: int) -> None:
    size = arr.size * (16 if texts else arr.dtype.itemsize) + len(key.encode("utf-8")) \
        + 16 * arr.ndim
    if size > MAX_ATTRIBUTE_BYTES:
        raise RecordingError(f"{what} is too large for a recording file: its {arr.size} "
                             f"items take {size} bytes, and an attribute holds at most "
                             f"{MAX_ATTRIBUTE_BYTES}; shorten it.")


def check_processing(processing: Any) -> tuple[str, ...]:
    """Return the provenance ``processing`` as a tuple of text, else raise.

    A plain string is one step, as :meth:`Recording.with_data` takes one (not one
    step per character).

    Raises
    ------
    RecordingError
        If ``processing`` is not a sequence of text, an entry is not text
        (``with_data(data, 5)``), holds a NUL or a lone surrogate, or the steps
        are more than one attribute of a recording file holds
        (:data:`MAX_ATTRIBUTE_BYTES`).

    Examples
    --------
    >>> check_processing("band-pass 2-8 kHz")
    ('band-pass 2-8 kHz',)
    """
    if isinstance(processing, str):
        processing = (processing,)
    try:
        steps = tuple(processing)
    except TypeError:
        raise RecordingError(f"processing is {_kind_of(processing)}, not a sequence of text "
                             "(one string per step).") from None
    _check_storable("processing", list(steps))  # a NUL
    for i, step in enumerate(steps):
        if not isinstance(step, str):
            raise RecordingError(f"processing step {i} (from 0) is {step!r} "
                                 f"({type(step).__name__}), not text; each step is a string.")
        _scalar_value(f"processing step {i} (from 0)", step)
    if steps:  # stored as one attribute: refused now, not when a streamed write ends
        _check_size("processing", "processing", np.asarray(steps, dtype=object), len(steps))
    return tuple(str.__str__(step) for step in steps)


def _check_key(group: str, key: Any) -> None:
    r"""Refuse a ``truth`` or ``metadata`` key that cannot name an HDF5 attribute.

    An attribute name is non-empty UTF-8 text: h5py refuses ``''`` and a
    number with its own errors, and cuts a name at a NUL (``'a\0b'`` is stored
    as ``'a'``). A ``'/'`` is allowed: attribute names are not paths.
    """
    if not isinstance(key, str):
        raise RecordingError(f"{group} key {key!r} is not text ({type(key).__name__}); a "
                             "recording file stores only text keys.")
    if not key:
        raise RecordingError(f"{group} key '' is empty; a recording file cannot store an "
                             "attribute without a name.")
    _check_storable(f"{group} key", key)  # a NUL
    try:
        key.encode("utf-8")
    except UnicodeEncodeError:  # a lone surrogate, from text decoded with surrogateescape
        raise RecordingError(f"{group} key {key!r} is not valid Unicode text (it holds a lone "
                             "surrogate).") from None


@dataclass(frozen=True, slots=True, kw_only=True)
class Channel:
    """One sensor channel.

    Parameters
    ----------
    name : str
        Unique name within a recording, such as ``'DE'`` or ``'casing_y'``.
    unit : str
        One of :data:`UNITS`, such as ``'g'`` or ``'m/s^2'``.
    location : str or None, optional
        Where the sensor sits, free text.
    sensitivity : float or None, optional
        Sensor sensitivity [V per SI unit of the quantity: V/(m/s^2), V/(m/s) or
        V/m], for information; the samples are already in ``unit``.
    axis : str or None, optional
        Measuring direction, free text such as ``'x'``, ``'radial'`` or ``'axial'``.
    antialias_hz : float or None, optional
        Cut-off [Hz] of the acquisition's anti-alias filter.
    """

    name: str
    unit: str
    location: str | None = None
    sensitivity: float | None = None
    axis: str | None = None
    antialias_hz: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise RecordingError(f"Channel name must be a non-empty string, got {self.name!r}.")
        check_name("Channel name", self.name)
        if not isinstance(self.unit, str) or self.unit not in UNITS:  # a list is unhashable
            raise RecordingError(
                f"Unknown unit {self.unit!r} for channel {self.name!r}; known units are "
                f"{', '.join(repr(u) for u in UNITS)}."
            )
        for key in ("sensitivity", "antialias_hz"):
            value = getattr(self, key)
            if value is None:
                continue
            ok = not isinstance(value, bool) and isinstance(value, int | float | np.number)
            if not ok or not math.isfinite(value) or value <= 0:
                raise RecordingError(f"Channel {self.name!r}: {key} must be a positive "
                                     f"finite number or None, got {value!r}.")
            object.__setattr__(self, key, float(value))
        if self.location is not None and not isinstance(self.location, str):
            # a number failed only in the writer, a list wrote a file that cannot be read
            raise RecordingError(f"Channel {self.name!r}: location must be text or None, got "
                                 f"{self.location!r}.")
        if self.axis is not None and (not isinstance(self.axis, str) or not self.axis.strip()):
            raise RecordingError(f"Channel {self.name!r}: axis must be a non-empty string or "
                                 f"None, got {self.axis!r}.")
        for key in ("location", "axis"):
            if isinstance(getattr(self, key), str):
                check_name(f"Channel {self.name!r}: {key}", getattr(self, key))

    @property
    def quantity(self) -> str:
        """``'acceleration'``, ``'velocity'`` or ``'displacement'``."""
        return UNITS[self.unit][0]

    @property
    def to_si(self) -> float:
        """Factor that converts this channel's values to SI units."""
        return UNITS[self.unit][1]


#: The SI unit of each quantity a channel can measure.
SI_UNITS = {"acceleration": "m/s^2", "velocity": "m/s", "displacement": "m"}


def si_overflow(row: np.ndarray, unit: str) -> int | None:
    """Return the index of the first sample of ``row`` [``unit``] that is inf in SI, or None.

    Only a unit larger than its SI unit (g: 9.80665 m/s^2) can overflow: 1e308 g is
    beyond the largest float64 in m/s^2. The samples are compared, not converted, so
    no overflow warning is raised.

    Parameters
    ----------
    row : numpy.ndarray
        Samples of one channel, in ``unit``.
    unit : str
        One of :data:`UNITS`.

    Returns
    -------
    int or None
        Index (from 0) of the first finite sample whose SI value exceeds the
        largest float64, or None if there is none. NaN and Inf samples are not
        reported here: they are refused as such.
    """
    factor = UNITS[unit][1]
    if factor <= 1.0:
        return None  # no larger in SI than as stored
    largest = float(np.finfo(np.float64).max) / factor  # compared, not multiplied: no warning
    if max(abs(float(np.max(row))), abs(float(np.min(row)))) <= largest:
        return None
    beyond = np.isfinite(row) & (np.abs(row) > largest)  # NaN and inf are refused as such
    return int(np.argmax(beyond)) if beyond.any() else None


def si_overflow_message(channel: Channel, value: float) -> str:
    """Say that ``value`` of ``channel`` overflows float64 in SI, in the channel's terms.

    Parameters
    ----------
    channel : Channel
        The channel the sample belongs to; its unit and quantity are named.
    value : float
        The sample, in the channel's unit (as :func:`si_overflow` found it).

    Returns
    -------
    str
        The reason without a location or a final full stop, for the caller to
        put after its own (channel and sample, or file, column and row).
    """
    return (f"{float(value):g} {channel.unit} is beyond the largest float64 in "
            f"{SI_UNITS[channel.quantity]}; give the samples in a unit they fit")


def check_si_range(data: np.ndarray, channels: tuple[Channel, ...], start: int = 0) -> None:
    """Refuse samples that overflow float64 when converted to SI (1e308 g is inf m/s^2).

    :class:`Recording` applies it to its data and the lazy HDF5 reader's
    ``check_samples`` block by block, with the same message.

    Parameters
    ----------
    data : numpy.ndarray
        Samples, one row per channel, in the channels' units.
    channels : tuple of Channel
        One per row of ``data``.
    start : int, optional
        Index of the first column of ``data`` in the whole recording, for the
        sample index named (a block read from a file).

    Raises
    ------
    RecordingError
        Naming the channel, the first such sample (its index, from 0) and the unit.
    """
    for row, channel in zip(data, channels, strict=True):
        index = si_overflow(row, channel.unit)
        if index is not None:
            raise RecordingError(f"Channel {channel.name!r}, sample {start + index} (from 0): "
                                 f"{si_overflow_message(channel, row[index])}.")


def channel_row(channels: tuple[Channel, ...], name: str | int) -> int:
    """Return the row of the channel called ``name``, or check an integer row."""
    if isinstance(name, int | np.integer) and not isinstance(name, bool):
        if 0 <= int(name) < len(channels):
            return int(name)
        raise RecordingError(f"Channel index {name} out of range for {len(channels)} channel(s).")
    names = [c.name for c in channels]
    if name not in names:
        listed = ", ".join(map(repr, names))
        # 'é' typed (U+00E9) and 'é' in a file written on macOS (e + U+0301) look the same
        twin = next((n for n in names if isinstance(name, str) and
                     unicodedata.normalize("NFC", n) == unicodedata.normalize("NFC", name)),
                    None)
        same = "" if twin is None else (
            f"; {twin!r} is the same text in another Unicode form ({ascii(twin)}, not "
            f"{ascii(name)}): give the name as the recording writes it")
        raise RecordingError(f"No channel {name!r}; the recording has {listed}{same}.")
    return names.index(name)


def is_float_samples(dtype: np.dtype[Any]) -> bool:
    """Return True if ``dtype`` is float32 or float64 in either byte order (``'>f8'`` too)."""
    return dtype.kind == "f" and dtype.itemsize in (4, 8)


def _frozen(arr: np.ndarray) -> bool:
    """Return True if no array the caller holds can write into ``arr``'s memory as it is.

    A read-only view of a writeable array is not: its base still writes. Only an
    array whose every base is a read-only ndarray, down to the one that owns the
    memory, is; a buffer of any other kind (bytes, mmap, h5py) is not trusted.
    (The owner may still turn writing back on, deliberately: numpy allows it.)
    """
    while True:
        if arr.flags.writeable:
            return False
        base = arr.base
        if base is None:
            return arr.flags.owndata
        if not isinstance(base, np.ndarray):
            return False
        arr = base


def _readonly(data: Any) -> NDArray[np.floating]:
    if isinstance(data, np.ma.MaskedArray):
        # np.asarray drops the mask: the samples marked invalid would be read as valid
        masked = int(np.count_nonzero(np.ma.getmaskarray(data)))
        if masked:
            raise RecordingError(f"Recording data is a masked array with {masked} masked "
                                 "sample(s), which a recording cannot hold; fill them "
                                 "(data.filled(value)) or cut them out.")
        data = np.ma.getdata(data)
    try:
        arr = np.asarray(data)
    except ValueError as exc:  # numpy's own message names no parameter
        if "inhomogeneous" in str(exc):
            raise RecordingError("Recording data must be a rectangular array of shape "
                                 "(n_channels, n_samples): its rows have different lengths "
                                 "(ragged rows).") from None
        raise RecordingError(f"Recording data is not an array of numbers ({exc}).") from None
    if arr.dtype.kind in "iub":
        arr = arr.astype(np.float64)  # a new array nobody else holds
    elif is_float_samples(arr.dtype) and not arr.dtype.isnative:
        arr = arr.astype(arr.dtype.newbyteorder("="))  # big-endian data: same values, a copy
    elif arr.dtype not in (np.float32, np.float64):
        raise RecordingError(f"Recording data must be float32 or float64, not {arr.dtype}.")
    elif not _frozen(arr):  # copy, so the caller cannot change it behind our back
        arr = arr.copy()
    arr.setflags(write=False)
    # a read-only view of a read-only owner cannot be made writeable again, whereas the
    # owner itself could be: the recording hands out the view
    view = arr.view()
    view.setflags(write=False)
    return view


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class Recording(ReadOnlyArrays):
    """A multichannel vibration recording.

    Parameters
    ----------
    data : array_like, shape (n_channels, n_samples)
        Samples, float32 or float64; stored read-only. A masked array is
        refused where any sample is masked.
    fs : float
        Sample rate [Hz], at most ``cmtool._validation.MAX_FS`` (1 GHz: a larger
        value is a unit error).
    channels : sequence of Channel
        One per row of ``data``.
    start_time : datetime or None, optional
        Time of the first sample.
    asset : str or None, optional
        The monitored machine or bearing position, such as ``'engine-7 #3'``;
        recordings of one asset and measurement point make a history.
    measurement_point : str or None, optional
        Where on the asset the recording was taken, such as ``'gearbox DE'``.
    bearing : BearingGeometry or None, optional
        The monitored bearing, when known.
    condition : OperatingCondition or None, optional
        Race speeds and load during the recording, when known. With ``speed``
        the speeds are always the profile's means over the recording and only the
        radial load is taken from the condition given (0 when None), so that a
        copy with fewer samples stays consistent.
    speed : SpeedProfile or None, optional
        Time-varying race speeds; it must span the recording (first to last
        sample). A speed that changes sign is allowed (``speed.changes_sign``).
    truth : mapping, optional
        Ground truth of a simulated recording (fault, defect size, seed, ...).
        Values as for ``metadata``.
    metadata : mapping, optional
        Free attributes: text keys, and values that a recording file stores and
        reads back equal (:func:`attribute_value`): numbers (integers within 64
        bits), booleans, text, or rectangular lists of numbers or of text. A
        tuple or array is kept as a list and a numpy scalar as a Python one, as
        a read gives them back. A key whose value is None is left out (a file
        has no None). A nested mapping (store it as JSON text), bytes, None in
        a list, and mixed or ragged lists are refused.
    processing : tuple of str, optional
        Provenance: one entry (text) per step that produced this data; a plain
        string is one step. At most about 4000 steps (:data:`MAX_ATTRIBUTE_BYTES`:
        a recording file stores them as one attribute).

    Examples
    --------
    >>> import numpy as np
    >>> rec = Recording(data=np.zeros((1, 1000)), fs=1000.0,
    ...                 channels=[Channel(name="acc", unit="g")])
    >>> print(rec.n_samples, rec.duration)
    1000 1.0
    """

    data: NDArray[np.floating]
    fs: float
    channels: tuple[Channel, ...]
    start_time: datetime | None = None
    asset: str | None = None
    measurement_point: str | None = None
    bearing: BearingGeometry | None = None
    condition: OperatingCondition | None = None
    speed: SpeedProfile | None = None
    truth: Mapping[str, Any] = field(default_factory=dict)
    metadata: Mapping[str, Any] = field(default_factory=dict)
    processing: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        fs = check_sample_rate(self.fs)
        data = _readonly(self.data)
        if data.ndim != 2:
            raise RecordingError(
                f"Recording data must have shape (n_channels, n_samples), got an array "
                f"of {data.ndim} dimension(s) with shape {data.shape}."
            )
        if data.shape[0] == 0 or data.shape[1] == 0:
            raise RecordingError(f"Recording data is empty (shape {data.shape}).")
        check_duration(data.shape[1], fs)
        try:
            channels = tuple(self.channels)
        except TypeError:  # None, a number, one Channel
            raise TypeError("channels must be a sequence of Channel, got "
                            f"{type(self.channels).__name__}") from None
        if not all(isinstance(c, Channel) for c in channels):
            raise TypeError("channels must be a sequence of Channel")
        if len(channels) != data.shape[0]:
            raise RecordingError(
                f"{len(channels)} channel description(s) for {data.shape[0]} data row(s)."
            )
        names = [c.name for c in channels]
        if len(set(names)) != len(names):
            raise RecordingError(f"Channel names must be unique, got {names}.")
        flat = data.reshape(-1)
        for start in range(0, flat.size, FINITE_CHECK_BLOCK):
            if not np.isfinite(flat[start:start + FINITE_CHECK_BLOCK]).all():
                raise RecordingError("Recording data holds NaN or Inf samples.")
        check_si_range(data, channels)
        if self.bearing is not None and not isinstance(self.bearing, BearingGeometry):
            raise TypeError("bearing must be a BearingGeometry or None")
        if self.condition is not None and not isinstance(self.condition, OperatingCondition):
            raise TypeError("condition must be an OperatingCondition or None")
        if self.start_time is not None and not isinstance(self.start_time, datetime):
            raise TypeError("start_time must be a datetime or None")
        if self.start_time is not None:
            try:  # a trend sorts and plots it in UTC, which would overflow
                check_time_range(self.start_time)
            except TimeRangeError as exc:
                raise RecordingError(f"start_time {exc}.") from None
        given = {}
        for group in ("truth", "metadata"):
            try:  # a mapping, or what dict() takes; None or a number named, not "not iterable"
                given[group] = dict(getattr(self, group))
            except (TypeError, ValueError):
                raise TypeError(f"{group} must be a mapping of text keys to values, got "
                                f"{type(getattr(self, group)).__name__}") from None
        for key in IDENTITY_KEYS:
            value = getattr(self, key)
            if value is not None and (not isinstance(value, str) or not value.strip()):
                raise RecordingError(f"{key} must be a non-empty string or None, got "
                                     f"{value!r}.")
            if value is not None:
                check_name(key, value)
            if key in given["metadata"]:
                raise RecordingError(f"{key!r} is a field of Recording, not a metadata key; "
                                     f"pass {key}=... instead.")
        # refused now, not when a long streamed write stores the attributes at its end;
        # kept as a read gives them back, so that a written recording reads back equal
        attributes = {}
        for group in ("truth", "metadata"):
            values = {}
            for key, value in given[group].items():
                _check_key(group, key)
                if value is not None:  # None is no value: the key is left out, as in a file
                    values[key] = attribute_value(f"{group} value {key!r}", key, value)
            attributes[group] = values
        processing = check_processing(self.processing)
        if self.speed is not None:
            object.__setattr__(self, "condition", self._checked_speed(data.shape[1] / fs,
                                                                      (data.shape[1] - 1) / fs))
        object.__setattr__(self, "fs", fs)
        object.__setattr__(self, "data", data)
        object.__setattr__(self, "channels", channels)
        object.__setattr__(self, "truth", FrozenMapping(attributes["truth"]))
        object.__setattr__(self, "metadata", FrozenMapping(attributes["metadata"]))
        object.__setattr__(self, "processing", processing)

    def _checked_speed(self, duration: float, last: float) -> OperatingCondition:
        """Check that the profile spans the recording; return the mean-speed condition."""
        speed = self.speed
        if not isinstance(speed, SpeedProfile):
            raise TypeError("speed must be a SpeedProfile or None")
        if not speed.covers(0.0, last):
            raise RecordingError(
                f"The speed profile spans {speed.start:.6g}-{speed.stop:.6g} s but the "
                f"recording's samples span 0-{last:.6g} s; it must cover them all.")
        load = 0.0 if self.condition is None else self.condition.radial_load
        return OperatingCondition.from_speed(speed, radial_load=load, start=0.0, stop=duration)

    @property
    def n_channels(self) -> int:
        """Number of channels."""
        return self.data.shape[0]

    @property
    def n_samples(self) -> int:
        """Number of samples per channel."""
        return self.data.shape[1]

    @property
    def duration(self) -> float:
        """Length of the recording [s]."""
        return self.n_samples / self.fs

    @property
    def channel_names(self) -> tuple[str, ...]:
        """Channel names, in data order."""
        return tuple(c.name for c in self.channels)

    def times(self) -> NDArray[np.float64]:
        """Sample times [s] from the first sample."""
        return np.arange(self.n_samples) / self.fs

    def channel_index(self, name: str | int) -> int:
        """Return the row of channel ``name`` (or check an integer index)."""
        return channel_row(self.channels, name)

    def channel(self, name: str | int) -> NDArray[np.floating]:
        """Return the samples of one channel (a read-only 1-D view)."""
        return self.data[self.channel_index(name)]

    def channel_si(self, name: str | int) -> NDArray[np.float64]:
        """Return one channel converted to SI units (m/s^2, m/s or m), float64."""
        i = self.channel_index(name)
        return self.data[i].astype(np.float64) * self.channels[i].to_si

    def select(self, *names: str | int) -> Self:
        """Return a recording with only the named channels, in that order."""
        rows = [self.channel_index(n) for n in names]
        return dataclasses.replace(
            self, data=self.data[rows], channels=tuple(self.channels[r] for r in rows)
        )

    def with_data(self, data: Any, step: str, *,
                  channels: tuple[Channel, ...] | None = None,
                  fs: float | None = None) -> Self:
        """Return a copy holding ``data`` and with ``step`` appended to its provenance.

        Raises
        ------
        InvalidParameterError
            If ``step`` is not text.
        """
        if not isinstance(step, str):
            raise invalid("step", "text describing the processing step", step)
        return dataclasses.replace(
            self, data=data, fs=self.fs if fs is None else fs,
            channels=self.channels if channels is None else channels,
            processing=(*self.processing, step),
        )

    def to_xarray(self, *, speed: bool = True) -> Any:
        """Return the samples as an :class:`xarray.DataArray` (needs ``cmtool[xarray]``).

        Dimensions ``('channel', 'time')`` with coordinates ``channel`` (names) and
        ``time`` [s]; per-channel coordinates ``unit``, ``location``, ``axis``,
        ``sensitivity`` and ``antialias_hz`` (empty string or NaN when unknown); with
        ``speed`` and a speed profile, the race speeds [rev/s] at each sample as
        coordinates ``inner_race_hz`` and ``outer_race_hz`` along ``time``.
        Attributes: ``fs``, ``start_time`` (ISO 8601), ``asset``,
        ``measurement_point`` and ``processing`` where set.

        Raises
        ------
        ImportError
            If xarray is not installed.

        Examples
        --------
        >>> import numpy as np
        >>> rec = Recording(data=np.zeros((1, 4)), fs=2.0, channels=[Channel(name="x", unit="g")],
        ...                 asset="pump-1")
        >>> da = rec.to_xarray()  # doctest: +SKIP
        >>> print(da.dims, da.time.values.tolist(), da.attrs["asset"])  # doctest: +SKIP
        ('channel', 'time') [0.0, 0.5, 1.0, 1.5] pump-1
        """
        try:
            import xarray as xr
        except ImportError:
            raise ImportError("Recording.to_xarray() needs xarray: pip install "
                              "'cmtool[xarray]'") from None
        t = self.times()
        coords: dict[str, Any] = {
            "channel": list(self.channel_names),
            "time": ("time", t, {"units": "s"}),
            "unit": ("channel", [c.unit for c in self.channels]),
            "location": ("channel", [c.location or "" for c in self.channels]),
            "axis": ("channel", [c.axis or "" for c in self.channels]),
            "sensitivity": ("channel", [np.nan if c.sensitivity is None else c.sensitivity
                                        for c in self.channels]),
            "antialias_hz": ("channel", [np.nan if c.antialias_hz is None else c.antialias_hz
                                         for c in self.channels]),
        }
        if speed and self.speed is not None:
            inner, outer = self.speed.speed_at(t)
            coords["inner_race_hz"] = ("time", inner, {"units": "rev/s"})
            coords["outer_race_hz"] = ("time", outer, {"units": "rev/s"})
        attrs: dict[str, Any] = {"fs": self.fs}
        if self.start_time is not None:
            attrs["start_time"] = self.start_time.isoformat()
        for key in IDENTITY_KEYS:
            if getattr(self, key) is not None:
                attrs[key] = getattr(self, key)
        if self.processing:
            attrs["processing"] = list(self.processing)
        return xr.DataArray(self.data, dims=("channel", "time"), coords=coords, attrs=attrs,
                            name="data")

    def __repr__(self) -> str:
        speeds = ""
        if self.speed is not None and not self.speed.is_constant:
            (imin, imax), (omin, omax) = self.speed.speed_range(0.0, self.duration)
            speeds = (f", inner {imin * 60:g}..{imax * 60:g} rpm, "
                      f"outer {omin * 60:g}..{omax * 60:g} rpm")
        elif self.condition is not None:
            speeds = (f", inner {self.condition.inner_race_rpm:g} rpm, "
                      f"outer {self.condition.outer_race_rpm:g} rpm")
        return (f"<Recording {self.n_channels} ch x {self.n_samples} samples, "
                f"fs {self.fs:g} Hz, {self.duration:.3g} s{speeds}>")

