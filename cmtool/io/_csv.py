"""Importer for plain CSV recordings: one column per channel."""

from __future__ import annotations

import csv
import itertools
import logging
import re
import warnings
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from .._validation import check_fs, invalid, is_plain_number
from ..bearing import BearingGeometry, OperatingCondition
from ..exceptions import RecordingError
from ..recording import UNITS, Channel, Recording, si_overflow, si_overflow_message
from ._files import input_file, name_text, option_text

__all__ = ["read_csv"]

logger = logging.getLogger(__name__)

_COMMA_DELIMITER = option_text("--delimiter ','", "delimiter=','")


def read_csv(path: str | Path, *, fs: float, unit: str | Sequence[str] = "g",
             bearing: BearingGeometry | None = None,
             condition: OperatingCondition | None = None,
             delimiter: str | None = None) -> Recording:
    """Read a CSV file with one column per channel.

    A first line that is not numeric is taken as the channel names; otherwise
    the channels are named ``ch0``, ``ch1``, ... Blank lines and lines that
    start with ``#`` are skipped. An empty last field on every line (each ends
    with the separator, an export habit) is left out. The numbers are parsed by
    :func:`numpy.loadtxt`; one in double quotes (``"0.5"``, as spreadsheets and
    pandas' ``QUOTE_ALL`` write every field) is read as the number; a header
    name in double quotes may hold the separator (``"b, c"``).
    An error names the file's line as an editor numbers it (from 1, the
    header and the skipped lines counted). A header name that ends with a
    known unit in brackets (``acc [m/s^2]``, ``Accel X (g)``) must agree with
    ``unit``: read in g, a column in m/s^2 would be 9.81 times too large.

    A first column named as a time axis (``t``, ``time``, ``Time [s]``,
    ``time_ms``, ``time [us]``, ...) whose values rise is the time of each line, not a
    channel: it is left out, with a logged warning, when its rate agrees with
    ``fs``, and is an error otherwise, or when it runs as well at half or twice
    ``fs`` (a few lines whose times are written coarser than a sample).

    With the comma found as the separator (``delimiter`` None), two columns
    of integers of which one is written as ``-0`` or with a leading zero
    (``0,05``) are numbers with a decimal comma, which is an error: read as
    two columns they were the integer and the fraction digits.

    Parameters
    ----------
    path : str or Path
    fs : float
        Sample rate [Hz].
    unit : str or sequence of str, optional
        Unit of every channel, or one per channel. Default ``'g'``.
    bearing, condition : optional
        Attached to the recording.
    delimiter : str or None, optional
        Column separator, one character other than ``'#'`` (comments) and a line
        break; default: ``';'`` if the first two lines have one, else ``','``
        if the first line has one, else white space.

    Raises
    ------
    InvalidParameterError
        If ``fs`` or ``delimiter`` is not valid, or ``unit`` is neither text nor
        a sequence of text.
    RecordingError
        If the file is missing, unreadable or malformed, its time column
        contradicts ``fs``, a header name's unit contradicts ``unit``, or it
        holds numbers with a decimal comma.
    """
    fs = check_fs(fs)
    _check_delimiter(delimiter)
    if not isinstance(unit, str) and not (isinstance(unit, Sequence) and
                                          all(isinstance(u, str) for u in unit)):
        # unit=None gave a bare "TypeError: 'NoneType' object is not iterable"
        raise invalid("unit", f"units ({', '.join(map(repr, UNITS))}) or a sequence of them, "
                      "one per channel", unit)
    path = input_file(path)
    comma_found = delimiter is None
    try:
        names, skip, delimiter = _header(path, delimiter)  # an empty file: its own error
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{path.name}: cannot read as text ({exc}).") from None
    trailing = False  # an empty last field on every line, an export habit: left out
    try:
        try:
            data = _load(path, skip, delimiter, None)
        except ValueError:
            width = _empty_last_field(path, skip, delimiter)
            if width is None:
                raise
            trailing = True
            data = _load(path, skip, delimiter, range(width - 1))
            if names is not None and len(names) == width and not names[-1]:
                names = names[:-1]
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{path.name}: cannot read as text ({exc}).") from None
    except ValueError as exc:
        where = _bad_line(path, skip, delimiter, names, trailing)
        if where is None:  # numpy's own words, less its row: counted from 0, or 1, in data rows
            where = f"({re.sub(r' at row [0-9]+(, column [0-9]+)?', '', str(exc))})"
        raise RecordingError(f"{path.name}: non-numeric or ragged CSV data {where}.") from None
    if data.size == 0:
        raise RecordingError(f"{path.name}: no samples.")
    if comma_found and delimiter == ",":
        _refuse_decimal_commas(path, skip, data, trailing)
    n_ch = data.shape[1]
    names = names or [f"ch{i}" for i in range(n_ch)]
    if len(names) != n_ch:
        # split at white space, a name holding a space is two ('Time (s)<TAB>Accel X (g)')
        spaced = delimiter is None and len(names) > n_ch
        raise RecordingError(
            f"{path.name}: {len(names)} header name(s) for {n_ch} column(s)"
            + ("; the columns are split at white space, so a name holding a space is several: "
               "give the separator, for a tab "
               + option_text("--delimiter '\\t'", "delimiter='\\t'")
               if spaced else "")
            + ".")
    first = 0  # the time axis, left out before the units count: they are the channels'
    time_name = names[0]
    axis = _time_axis(path, time_name, data[:, 0], fs)
    if axis is not None:
        scale, written = axis
        if n_ch == 1:
            raise RecordingError(f"{path.name}: column {time_name!r} is the time axis; the "
                                 "file holds no other column, no samples.")
        times = data[:, 0]
        first, data, names, n_ch = 1, data[:, 1:], names[1:], n_ch - 1
    units = [unit] * n_ch if isinstance(unit, str) else list(unit)
    if len(units) != n_ch:
        left_out = f" (column {time_name!r}, the time axis, is no channel)" if first else ""
        raise RecordingError(f"{path.name}: {len(units)} unit(s) for {n_ch} "
                             f"channel(s){left_out}.")
    for given in units:  # before they are compared with the header's
        if given not in UNITS:
            raise RecordingError(f"{path.name}: unknown unit {given!r}; known units are "
                                 f"{', '.join(map(repr, UNITS))}.")
    for name, given in zip(names, units, strict=True):
        named = _named_unit(name)
        if named is not None and named != given:  # off by 9.81 (g, m/s^2) or 1000 (m, mm)
            raise RecordingError(
                f"{path.name}: column {name!r} names its unit {named}, but the unit given is "
                f"{given}{' (the default when none is given)' if given == 'g' else ''}; give "
                f"{option_text(f'--unit {named}', f'unit={named!r}')}, or one unit per "
                "channel.")
    unnamed = next((i for i, n in enumerate(names) if not n), None)
    if unnamed is not None:  # Channel would say "got ''", naming no column
        index = unnamed + first == 0 and np.array_equal(data[:, 0], np.arange(len(data)))
        raise RecordingError(
            f"{path.name}: column {unnamed + first + 1} of the header line {skip} has no name"
            + ("; its values 0, 1, 2, ... are a row index, not samples (pandas writes one "
               "unless to_csv(..., index=False))" if index else "") + ".")
    twice = next((i for i, n in enumerate(names) if n in names[:i]), None)
    if twice is not None:  # the Recording said "Channel names must be unique", naming no column
        raise RecordingError(
            f"{path.name}: columns {names.index(names[twice]) + first + 1} and "
            f"{twice + first + 1} of the header line {skip} are both named {names[twice]!r}; "
            "each channel needs a name of its own.")
    try:
        channels = tuple(Channel(name=n, unit=u) for n, u in zip(names, units, strict=True))
    except RecordingError as exc:
        raise RecordingError(f"{path.name}: {exc}") from None
    bad = np.argwhere(~np.isfinite(data))
    if bad.size:  # 'nan', 'inf' or a number beyond 1.8e308 that numpy read as inf
        row, column = bad[0]
        line, text = _data_line(path, skip, row)
        fields = text.split(delimiter)[first:]
        field = _shown(fields[column]) if column < len(fields) else ""
        raise RecordingError(f"{path.name}: line {line}, column {channels[column].name!r}: "
                             f"{field} is read as {data[row, column]:g}, not a finite sample.")
    for column, channel in enumerate(channels):  # in the file's terms: line and column
        row = si_overflow(data[:, column], channel.unit)
        if row is not None:
            raise RecordingError(f"{path.name}: line {_data_line(path, skip, row)[0]}, column "
                                 f"{channel.name!r}: "
                                 f"{si_overflow_message(channel, data[row, column])}.")
    if first:  # said only of a file that is read; the errors above name its lines first
        _check_rate_shown(path, time_name, times, written, fs, scale)
        logger.warning("%s: column %r is the time axis (at fs, %g Hz), not a channel; it is "
                       "left out", path.name, time_name, fs)
    try:
        return Recording(
            data=data.T, fs=fs, channels=channels,
            bearing=bearing, condition=condition,
            metadata={"original_file": name_text(path)},
            processing=(f"imported from CSV {name_text(path)}",),
        )
    except RecordingError as exc:
        raise RecordingError(f"{path.name}: {exc}") from None


# the name of a time axis, perhaps with its unit (s, ms or us)
_TIME_NAME = re.compile(r"(?P<word>t|time|timestamp)[ _]*"
                        r"(?:[\[(]?(?P<unit>s|sec|seconds?|ms|us|\u00b5s|\u03bcs)[\])]?)?",
                        re.IGNORECASE)
# a time unit's seconds, and how a message writes it (micro as u, as in the units of UNITS)
_TIME_UNITS = {"ms": (1e-3, "ms"), "us": (1e-6, "us"), "\u00b5s": (1e-6, "us"),
               "\u03bcs": (1e-6, "us")}


def _written_step(values: np.ndarray) -> float:
    """Return the decimal resolution the values are written in (0.001 for ``%.3f``), or 0.

    A multiple of the resolution is one to the rounding of its parsing and scaling,
    a few units in the last place: a tolerance relative to the value (1e-6 was) took
    epoch times, ``1702900000.000039``, for whole seconds.
    """
    for digits in range(13):
        q = 10.0 ** -digits
        scaled = values / q
        ulps = 8.0 * np.finfo(np.float64).eps * np.maximum(1.0, np.abs(scaled))
        if np.all(np.abs(scaled - np.round(scaled)) <= ulps):
            return q
    return 0.0


def _resolution(values: np.ndarray) -> np.ndarray:
    """Return, per value, the decimal resolution it may be off its time by when written.

    Written with a fixed number of decimals (``%.6f``: every decade, the values of
    one power of ten, of more than one value written to the resolution of all
    values), every value has that. Else (``%g``, six significant digits) each has
    that of its decade: a time of 1.00006 s is written to 1e-5 s and one of
    0.000039 s to 1e-10 s, where one resolution for all (the finest) refused a
    25.6 kHz record of 3 s. A value alone in its decade shows too few digits (a
    first time of -1.000000 s showed 1 s, and a pre-trigger record from -1 s was
    held to it): it has at most the resolution of the most populated decade, a
    power of ten per decade. Each has at least the resolution of the first value,
    from which the grid runs, and a time of 0 that of all values.
    """
    finest = _written_step(values)
    res = np.full(values.size, finest)
    nonzero = np.flatnonzero(values != 0)
    decades = np.floor(np.log10(np.abs(values[nonzero])))
    unique, counts = np.unique(decades, return_counts=True)
    steps = np.array([_written_step(values[nonzero[decades == d]]) for d in unique])
    if np.all(steps[counts > 1] <= finest):  # a fixed number of decimals
        return res
    most = np.argmax(counts)
    alone = counts == 1
    steps[alone] = np.minimum(steps[alone],
                              steps[most] * 10.0 ** (unique[alone] - unique[most]))
    res[nonzero] = steps[np.searchsorted(unique, decades)]
    return np.maximum(res, res[0])


def _time_axis(path: Path, name: str, values: np.ndarray,
               fs: float) -> tuple[float, np.ndarray] | None:
    """Return the seconds per unit of the first column, ``name``, if it is the time at ``fs``.

    With it the resolution of each value (:func:`_resolution`, worked out once: it
    costs a fifth of reading a long record). None if it is not a time axis (a
    channel); a time axis is left out.

    It is, where its name is a time axis's and every value lies on the grid
    ``t0 + k / fs``, to the decimal resolution it is written in and a tenth of a
    sample (``%.3f`` of a 25.6 kHz record holds each time to 1 ms): in seconds,
    milliseconds or microseconds, as the name says, else in seconds or
    milliseconds, as agrees. A column named ``time`` or
    ``timestamp`` that rises off that grid contradicts ``fs`` (a gap, an uneven
    step, another rate): an error naming its first line off it. Anything else is
    a channel, ``T`` of a temperature say.
    """
    match = _TIME_NAME.fullmatch(name.strip())
    if match is None or values.size < 2 or not np.all(np.isfinite(values)):
        return None
    if np.any(np.diff(values) < 0) or not values[-1] > values[0]:
        return None
    unit = (match.group("unit") or "").lower()
    written = _resolution(values)
    named = _TIME_UNITS.get(unit, (1.0, "s"))
    row, shown = 0, named[1]  # the reading that holds longest, for the message
    for scale, text in ((named,) if unit else ((1.0, "s"), _TIME_UNITS["ms"])):
        off = _off_grid(values, written, fs * scale)
        if off is None:
            return scale, written
        if off > row:
            row, shown = off, text
    if match.group("word").lower() == "t":  # also a temperature's name: a channel
        return None
    raise RecordingError(
        f"{path.name}: the time column {name!r} does not run at fs = {fs:g} Hz: its value "
        f"{_number_text(values[row])} at data row {row + 1} is off the grid of 1/fs from "
        f"{_number_text(values[0])} ({shown}), a gap, an uneven step or another rate; give the "
        "rate it was recorded at, or leave the column out of the file.")


def _number_text(value: float) -> str:
    """``value`` as a file writes it (shortest text that reads back), ``0`` for 0.0.

    ``:g`` keeps 6 digits: every epoch time of a file was ``1.7029e+09``.
    """
    return repr(float(value)).removesuffix(".0")


def _off_grid(values: np.ndarray, written: np.ndarray, rate: float) -> int | None:
    """Return the first row of ``values`` off the grid ``values[0] + k / rate``, or None.

    A value may be off it by the resolution it is ``written`` in (:func:`_resolution`)
    and a tenth of a step.
    """
    step = 1.0 / rate  # a sample, in the column's unit
    k = np.arange(values.size)
    off = np.flatnonzero(np.abs(values - (values[0] + k * step)) > written + 0.1 * step)
    return int(off[0]) if off.size else None


def _check_rate_shown(path: Path, name: str, values: np.ndarray, written: np.ndarray,
                      fs: float, scale: float) -> None:
    """Refuse a time column, on the grid of ``fs``, that is as much on that of half or twice it.

    Such a column (a few lines, times written coarser than a sample) cannot tell
    ``fs`` from another rate: ``0, 0.001, 0.002`` lies on the grid of 2000 Hz to
    its resolution of 1 ms, and is that of 1000 Hz. Left out, it would have
    confirmed a rate it does not show. ``written`` is the resolution of each value
    (:func:`_resolution`).
    """
    for other in (fs / 2.0, fs * 2.0):
        if _off_grid(values, written, other * scale) is None:
            raise RecordingError(
                f"{path.name}: the time column {name!r} cannot confirm fs = {fs:g} Hz: its "
                f"{values.size} values, written to {written.max() * scale:g} s, run as well at "
                f"{other:g} Hz; give the rate it was recorded at in a longer file, or leave "
                "the column out of the file.")


# a unit in brackets at the end of a header name: 'acc [m/s^2]', 'Accel X (g)'
_NAME_UNIT = re.compile(r"[\[(]\s*([^\[\]()]+?)\s*[\])]\s*$")


def _named_unit(name: str) -> str | None:
    """Return the unit of :data:`UNITS` that the header name ``name`` ends with, or None.

    Spelt as people write them too: ``m/s²``, ``m/s2``, ``µm``, ``G``. A bracket
    holding anything else (``(s)``, ``[front]``) names no unit.
    """
    match = _NAME_UNIT.search(name)
    if match is None:
        return None
    text = match.group(1).replace("²", "^2").replace("µ", "u").replace("μ", "u")
    text = re.sub(r"/s2$", "/s^2", text)
    for candidate in (text, text.lower()):
        if candidate in UNITS:
            return candidate
    return None


def _load(path: Path, skip: int, delimiter: str | None, usecols: range | None) -> np.ndarray:
    """Return the numbers of the data lines as numpy.loadtxt reads them (its errors raised)."""
    with warnings.catch_warnings():
        # a header without rows is reported by read_csv as "no samples"
        warnings.filterwarnings("ignore", "loadtxt: input contained no data")
        # quotechar: a spreadsheet or pandas (QUOTE_ALL) quotes every field, "0.5" too; the
        # header's names are read without their quotes
        return np.loadtxt(path, dtype=np.float64, delimiter=delimiter, skiprows=skip,
                          ndmin=2, encoding="utf-8-sig", usecols=usecols, quotechar='"')


def _empty_last_field(path: Path, skip: int, delimiter: str | None) -> int | None:
    """Return the field count of the data lines if each ends in an empty field, else None.

    A spreadsheet or logger that ends each line with the separator (``0.1,0.2,``)
    writes one: the column it opens holds nothing. Read only after numpy failed.
    """
    if delimiter is None:  # white space: a blank at the end of a line opens no field
        return None
    width = None
    for _, text in _data_lines(path, skip):
        fields = text.split(delimiter)
        if fields[-1].strip() or len(fields) < 2 or width not in (None, len(fields)):
            return None
        width = len(fields)
    return width


def _refuse_decimal_commas(path: Path, skip: int, data: np.ndarray,
                           trailing: bool = False) -> None:
    """Raise if two integer columns split at ',' look like numbers with a decimal comma.

    A heuristic: fraction digits with a leading zero (``0,05``), or an integer
    part ``-0``, are what a column of counts does not hold, unless the file pads
    its integer parts with zeros too (fixed-width counts, ``01511,03392``). Only
    a file of two integer columns is read again to look; a single column without
    a header whose every number has a decimal comma and no zero after it
    (``1,5``) is not caught.
    """
    if data.shape[1] != 2 or not np.array_equal(data, np.round(data)):
        return
    suspect = None
    for number, text in _data_lines(path, skip):
        fields = text.split(",")
        whole, fraction = (f.strip() for f in (fields[:-1] if trailing else fields))
        if re.fullmatch(r"[+-]?0\d+", whole):  # padded: counts of a fixed width
            return
        if suspect is None and (whole in ("-0", "+0") or re.fullmatch(r"0\d+", fraction)):
            suspect = number, text, whole, fraction
    if suspect is not None:
        number, text, whole, fraction = suspect
        raise RecordingError(
            f"{path.name}: line {number} ({text.strip()!r}) reads as the two columns "
            f"{whole} and {fraction}: a number with a decimal comma? cmtool reads decimal "
            "points only; write the numbers with points, or give the comma as the "
            f"delimiter, {_COMMA_DELIMITER}, if these are two columns of "
            "integers.")


#: What no delimiter may be: numpy.loadtxt refuses a comment sign, a line end and the quote
#: character (a field may be quoted) with its own errors, a TypeError for '"'.
NOT_DELIMITERS = ("#", '"', "\r", "\n")
#: What a delimiter is, in the errors of the reader and of ``convert --delimiter``.
DELIMITER_RULE = (f"one character other than {', '.join(map(repr, NOT_DELIMITERS[:-1]))} and "
                  f"{NOT_DELIMITERS[-1]!r}")


def is_delimiter(delimiter: object) -> bool:
    """Whether ``delimiter`` (not None) is one that numpy.loadtxt takes: :data:`DELIMITER_RULE`."""
    return isinstance(delimiter, str) and len(delimiter) == 1 and delimiter not in NOT_DELIMITERS


def _check_delimiter(delimiter: object) -> None:
    """Refuse what numpy.loadtxt refuses as a delimiter with its own errors ('', ',,', '#')."""
    if delimiter is not None and not is_delimiter(delimiter):
        raise invalid("delimiter", f"None or {DELIMITER_RULE}", delimiter)


def _data_lines(path: Path, skip: int) -> Iterator[tuple[int, str]]:
    """Yield the number (from 1) and text, less any comment, of each line numpy reads as data.

    Those are the lines after the first ``skip`` that are neither blank nor a
    ``#`` comment.
    """
    with open(path, encoding="utf-8-sig") as fh:
        for number, raw in enumerate(fh, start=1):
            text = raw.split("#", 1)[0]
            if number > skip and text.strip():
                yield number, text


def _data_line(path: Path, skip: int, row: int) -> tuple[int, str]:
    """Return the line number (from 1) and text of data row ``row`` (from 0)."""
    return next(itertools.islice(_data_lines(path, skip), row, None))


def _unquoted(field: str) -> str:
    """``field`` without its blanks and the double quotes around it, if it has both."""
    text = field.strip()
    return text[1:-1] if len(text) >= 2 and text[0] == text[-1] == '"' else text


def _shown(field: str) -> str:
    """``field`` quoted for a message, its first 40 characters when longer."""
    text = field.strip()
    return repr(text) if len(text) <= 40 else f"{text[:40]!r}... ({len(text)} characters)"


def _bad_line(path: Path, skip: int, delimiter: str | None,
              names: list[str] | None, trailing: bool = False) -> str | None:
    """Say where the data that numpy refused goes wrong (``at line N, ...``), or None.

    numpy counts rows of data, from 0 or from 1 depending on the error; the
    user's editor counts lines. This reads the file again (only after numpy
    failed) to name the first line whose column count or number is wrong.
    """
    width = first = 0
    try:
        for number, text in _data_lines(path, skip):
            fields = text.split(delimiter)
            if trailing:  # the empty last field of every line, left out
                fields = fields[:-1]
            if not width:
                width, first = len(fields), number
            elif len(fields) != width:
                return (f"at line {number}: {len(fields)} column(s), where line {first} has "
                        f"{width}")
            for column, field in enumerate(fields, start=1):
                bare = _unquoted(field)  # numpy reads "0.5" as 0.5
                if not is_plain_number(bare):
                    name = f" ({names[column - 1]!r})" if names and column <= len(names) else ""
                    comma = (" (a decimal comma? cmtool reads decimal points only)"
                             if is_plain_number(bare.replace(",", ".", 1)) else "")
                    return (f"at line {number}, column {column}{name}: {_shown(field)} is not "
                            f"a number{comma}")
    except (OSError, UnicodeDecodeError):
        return None
    return None


def csv_header(path: str | Path, *, delimiter: str | None = None) -> list[str] | None:
    """Return the column names of the header of a CSV file, as :func:`read_csv` reads them.

    None when the file has no header line. The first is that of the time axis
    where :func:`read_csv` left one out.
    """
    _check_delimiter(delimiter)
    path = input_file(path)
    try:
        return _header(path, delimiter)[0]
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{path.name}: cannot read as text ({exc}).") from None


# Excel's first line naming the separator: sep=; or sep=, (perhaps quoted)
_EXCEL_SEP = re.compile(r'"?sep=([^\s#"])"?', re.IGNORECASE)


def _header(path: Path, delimiter: str | None) -> tuple[list[str] | None, int, str | None]:
    """Return the header's names (or None), the lines before the data, and the separator.

    The header is the first line that is neither blank nor a ``#`` comment,
    if it is not numeric. A first line ``sep=;`` (Excel writes it to name the
    separator) names the separator, unless one is given, and is passed over.
    """
    with open(path, encoding="utf-8-sig") as fh:  # a BOM (Excel) is not part of a name
        lines = (raw.split("#", 1)[0] for raw in fh)
        content = ((i, ln) for i, ln in enumerate(lines) if ln.strip())
        found = next(content, None)
        excel = None if found is None else _EXCEL_SEP.fullmatch(found[1].strip())
        if excel is not None:
            found = next(content, None)
            if found is None:
                raise RecordingError(f"{path.name}: the file holds only the line "
                                     f"{excel.group(0)!r}, no samples.")
            delimiter = delimiter if delimiter is not None else excel.group(1)
        following = next(content, (0, ""))[1]
    if found is None:
        raise RecordingError(f"{path.name}: the file is empty.")
    number, line = found
    if delimiter is None:
        # a spreadsheet whose decimal separator is the comma separates columns by ';' (a
        # file split at ',' or white space holds no ';' in its data)
        delimiter = ";" if ";" in line and ";" in following else \
            "," if "," in line else None
    first = [c.strip().strip('"') for c in _split_header(line, delimiter)]
    # a line ending in the separator ('1,') has an empty last field, which is no name
    fields = first[:-1] if len(first) > 1 and not first[-1] and delimiter is not None else first
    try:  # numbers with a decimal comma are data, not names: refused at their line as such
        [float(c.replace(",", ".", 1) if delimiter != "," else c) for c in fields]
    except ValueError:
        return first, number + 1, delimiter
    return None, number, delimiter


def _split_header(line: str, delimiter: str | None) -> list[str]:
    """Split the header ``line`` at ``delimiter`` where it is outside double quotes.

    numpy reads a quoted number (``"0.5"``) as one field, so a quoted name may hold
    the separator (``"b, c"``). A line of unbalanced quotes, or one split at white
    space, is split at every separator.
    """
    if delimiter is None or line.count('"') % 2:
        return line.split(delimiter)
    return next(csv.reader([line], delimiter=delimiter, quotechar='"'), [""])
