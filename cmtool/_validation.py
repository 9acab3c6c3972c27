"""Uniform checks used at the public boundary.

Messages follow one template so that users learn to read them once::

    Invalid value for the 'fs' parameter. Allowed values are positive finite
    numbers, but got -1.0 instead.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import sys
import tomllib
import unicodedata
from collections.abc import Callable, Iterable, Iterator
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from .exceptions import InvalidParameterError

__all__ = [
    "as_signal",
    "check_bool",
    "check_callback",
    "control_character",
    "check_finite_number",
    "check_fs",
    "check_int",
    "check_option",
    "check_positive",
    "check_real",
    "check_rng",
    "check_sequence_of",
    "check_snr_db",
    "check_time_range",
    "fs_too_high",
    "MAX_FS",
    "MEMORY_FRACTION",
    "invalid",
    "is_plain_number",
    "iso_time",
    "LeapSecondError",
    "loads_json",
    "MAX_NESTING",
    "one_line",
    "MAX_SNR_DB",
    "ParseLimitError",
    "TimeRangeError",
    "UnsupportedTimeError",
    "memory_limit",
    "memory_shortfall",
    "parse_error",
    "physical_memory",
    "read_toml",
    "refuse_special_file",
    "refuse_text",
    "shown",
]


def invalid(name: str, allowed: str, got: Any) -> InvalidParameterError:
    """Build the standard error for parameter ``name``."""
    return InvalidParameterError(
        f"Invalid value for the {name!r} parameter. Allowed values are {allowed}, "
        f"but got {got!r} instead."
    )


def check_option(name: str, value: Any, allowed: Iterable[Any]) -> Any:
    """Return ``value`` if it is one of ``allowed``, else raise."""
    allowed = list(allowed)
    # an array is compared element by element by ``in``: "truth value is ambiguous"
    if getattr(value, "ndim", 0) == 0 and value in allowed:
        return value
    names = [repr(a) for a in sorted(allowed, key=str)]
    listed = names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]
    raise invalid(name, listed, value)


def refuse_text(name: str, value: Any) -> None:
    """Raise if ``value`` is text (str, bytes or an array of them), else return.

    float("0.005") and int(b"9") would take a number written as text for a number.
    """
    if isinstance(value, str | bytes) or \
            getattr(getattr(value, "dtype", None), "kind", "") in ("U", "S"):
        raise invalid(name, "numbers, not text", value)


def check_bool(name: str, value: Any) -> bool:
    """Return ``value`` as a bool if it is one (numpy bools too), else raise."""
    if not isinstance(value, bool | np.bool_):
        raise invalid(name, "True and False", value)
    return bool(value)


def check_finite_number(name: str, value: Any) -> float:
    """Return ``value`` as a finite float, else raise (text, too: it is no number)."""
    refuse_text(name, value)
    # float() would drop an imaginary part; numpy before 2.4 took a 1-element array for its
    # element (with a DeprecationWarning), so [fs] passed where fs was meant
    if isinstance(value, bool | np.bool_ | complex | np.complexfloating) or \
            getattr(getattr(value, "dtype", None), "kind", "") == "c" or \
            getattr(value, "ndim", 0) != 0:
        raise invalid(name, "finite numbers", value)
    try:
        out = float(value)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an int beyond 1e308
        raise invalid(name, "finite numbers", shown(value)) from None
    if not math.isfinite(out):
        raise invalid(name, "finite numbers", value)
    return out


def check_real(name: str, value: Any) -> float:
    """Return ``value`` as a float that may be NaN or infinite (text and bools refused)."""
    if isinstance(value, bool | np.bool_ | str | bytes) or np.ndim(value) != 0:
        raise invalid(name, "real numbers", value)
    try:
        return float(value)
    except (TypeError, ValueError):  # complex, None, objects
        raise invalid(name, "real numbers", value) from None
    except OverflowError:  # an int beyond 1e308 was a bare OverflowError
        raise invalid(name, "real numbers within float64", shown(value)) from None


def check_sequence_of(name: str, value: Any, kind: type) -> tuple[Any, ...]:
    """Return ``value`` as a tuple whose items are all ``kind``, else raise.

    Text is no sequence of items here. Used by results built by hand.

    Examples
    --------
    >>> check_sequence_of("lines", [1, 2], int)
    (1, 2)
    """
    allowed = f"sequences of {kind.__name__} objects"
    if isinstance(value, str | bytes) or not hasattr(value, "__iter__"):
        raise invalid(name, allowed, type(value).__name__)
    items = tuple(value)
    bad = next((item for item in items if not isinstance(item, kind)), None)
    if bad is not None:
        raise invalid(name, allowed, f"a sequence holding {type(bad).__name__}")
    return items


def check_positive(name: str, value: Any, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a finite float > 0 (or >= 0), else raise."""
    allowed = "finite numbers >= 0" if allow_zero else "positive finite numbers"
    refuse_text(name, value)
    try:
        out = check_finite_number(name, value)
    except InvalidParameterError:
        raise invalid(name, allowed, shown(value)) from None
    if out < 0 or (out == 0 and not allow_zero):
        raise invalid(name, allowed, shown(value))
    return out


def check_in_range(name: str, value: Any, allowed: str, ok: Callable[[float], bool]) -> float:
    """Return ``value`` as a finite float for which ``ok`` holds, else raise with ``allowed``.

    Examples
    --------
    >>> check_in_range("ratio", 0.5, "numbers from 0 to 1", lambda v: 0 <= v <= 1)
    0.5
    """
    refuse_text(name, value)
    try:
        out = check_finite_number(name, value)
    except InvalidParameterError:
        raise invalid(name, allowed, shown(value)) from None
    if not ok(out):
        raise invalid(name, allowed, shown(value))
    return out


def real_array(name: str, value: Any, allowed: str, *, finite: bool = True) -> np.ndarray:
    """Return ``value`` as a finite float64 array (a copy), else raise with ``allowed``.

    Text, complex numbers (a cast would drop the imaginary part), objects and
    ragged nestings are refused, as numpy would read ``["1"]`` as 1.0 and
    ``[None]`` as NaN. With ``finite=False``, NaN and infinities are kept.
    """
    refuse_text(name, value)
    try:
        raw = np.asarray(value)
    except ValueError:  # a ragged nesting
        raise invalid(name, allowed, _brief(value, None, "a ragged nesting")) from None
    if raw.dtype.kind not in "iuf":
        raise invalid(name, allowed, _brief(value, raw, f"values of dtype {raw.dtype}"))
    out = np.array(raw, dtype=np.float64)
    if finite and not np.all(np.isfinite(out)):
        raise invalid(name, allowed, _brief(value, raw, "values holding NaN or Inf"))
    return out


def _brief(value: Any, raw: np.ndarray | None, what: str) -> Any:
    """Return ``value`` as a message shows it: itself when short, else what it is.

    A refused list of a million values was printed whole (600 kB for ``[None] * 10**5``),
    an int beyond float64 with its 401 digits.
    """
    if raw is not None and raw.size <= 16:
        text = repr(value)
        if len(text) <= 200:
            return value
    shape = "" if raw is None else f" of shape {raw.shape}"
    return _Described(f"a {type(value).__name__}{shape} ({what})")


#: Largest |snr_db| [dB]: the noise variance is the signal power over 10**(snr_db / 10),
#: finite and non-zero for any signal power within +-300 dB (a factor of 1e30 either way);
#: beyond that the noise is nothing or everything, and 10**(snr_db / 10) overflows.
MAX_SNR_DB = 300.0


def check_snr_db(name: str, value: Any, *, none_allowed: bool = False) -> float:
    """Return a signal-to-noise ratio [dB] within +-:data:`MAX_SNR_DB`, else raise.

    ``none_allowed`` only words the message for a caller that takes None (no noise)
    itself: this check takes numbers only.
    """
    out = check_finite_number(name, value)
    if not -MAX_SNR_DB <= out <= MAX_SNR_DB:
        raise invalid(name, f"levels from {-MAX_SNR_DB:g} to {MAX_SNR_DB:g} dB"
                      + (" or None" if none_allowed else ""), value)
    return out


def check_rng(rng: Any) -> np.random.Generator:
    """Return a Generator from ``rng`` (None, a seed >= 0, a SeedSequence or a Generator)."""
    seed_like = (isinstance(rng, int | np.integer) and not isinstance(rng, bool) and rng >= 0)
    if not (rng is None or seed_like or isinstance(
            rng, np.random.Generator | np.random.BitGenerator | np.random.SeedSequence)):
        raise invalid("rng", "None, integer seeds >= 0, SeedSequences and Generators", rng)
    return np.random.default_rng(rng)


def check_callback(name: str, value: Any, call: str) -> None:
    """Raise TypeError unless ``value`` is None or a callable, called as ``call``.

    For callbacks such as ``progress``: refused at the entry, not at their first
    call deep inside a run (after files were made).
    """
    if value is not None and not callable(value):
        raise TypeError(f"{name} must be a callable {call} or None, got "
                        f"{type(value).__name__}")


def check_fs(fs: Any) -> float:
    """Return the sample rate ``fs`` in Hz as a positive float, else raise."""
    return check_positive("fs", fs)


#: Highest sample rate [Hz] that a recording may have. Machine vibration is sampled at kHz
#: to a few MHz (acoustic emission), so 1 GHz is far above any of it: a larger value is a
#: unit error. It also keeps every sample count taken from a time finite: over the longest
#: recording (``recording.MAX_DURATION``, 1e10 s), seconds * fs stays below 1e19, so each
#: ``int(seconds * fs)`` is an integer, where 1e308 Hz times one minute is inf (an
#: OverflowError). :class:`~cmtool.Recording` and the readers apply it (:func:`fs_too_high`).
MAX_FS = 1e9


def fs_too_high(fs: float) -> str | None:
    """Return why a sample rate ``fs`` [Hz] above :data:`MAX_FS` is refused, or None.

    Examples
    --------
    >>> print(fs_too_high(1e308))
    The sample rate fs = 1e+308 Hz is too high: cmtool takes at most 1e+09 Hz; give fs in Hz.
    >>> print(fs_too_high(48000.0))
    None
    """
    if fs <= MAX_FS:
        return None
    return (f"The sample rate fs = {fs:g} Hz is too high: cmtool takes at most "
            f"{MAX_FS:g} Hz; give fs in Hz.")


def check_int(name: str, value: Any, *, minimum: int | None = None,
              maximum: int | None = None) -> int:
    """Return ``value`` as an int (in ``[minimum, maximum]``), else raise."""
    allowed = ("integers" if minimum is None and maximum is None
               else f"integers >= {minimum}" if maximum is None
               else f"integers <= {maximum}" if minimum is None
               else f"integers from {minimum} to {maximum}")
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        if isinstance(value, float | np.floating) and float(value).is_integer():
            value = int(value)
        else:
            raise invalid(name, allowed, value)
    value = int(value)
    if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
        raise invalid(name, allowed, shown(value))
    return value


class _Described(str):
    """A value shown in a message by a description (``repr`` without quotes)."""

    def __repr__(self) -> str:
        return str(self)


def shown(value: Any) -> Any:
    """Return ``value`` as a message shows it: a huge integer by its size, not its digits.

    An integer of 20 digits or more (a 401-digit value of a JSON or TOML file) is
    shown as "an integer of N bits" ("a negative integer of N bits" below zero);
    anything else as itself.
    """
    if isinstance(value, int | np.integer) and not isinstance(value, bool):
        value = int(value)
        if abs(value) >= 10**20:
            sign = "a negative" if value < 0 else "an"
            return _Described(f"{sign} integer of {value.bit_length()} bits")
    return value


def as_signal(x: Any, name: str = "x", *, min_samples: int = 1) -> np.ndarray:
    """Return ``x`` as a finite floating array with samples on the last axis.

    Raises
    ------
    InvalidParameterError
        If ``x`` is empty, shorter than ``min_samples`` along its last axis,
        not numeric, or holds NaN or Inf.
    """
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError):
        raise invalid(name, "numeric arrays", type(x).__name__) from None
    if arr.dtype.kind not in "fiub":
        raise invalid(name, "numeric arrays", f"an array of dtype {arr.dtype}")
    if arr.dtype.kind != "f":
        arr = arr.astype(np.float64)
    if arr.ndim == 0 or arr.size == 0:
        raise invalid(name, "non-empty arrays", f"an array of shape {arr.shape}")
    if arr.shape[-1] < min_samples:
        raise invalid(
            name, f"arrays with at least {min_samples} samples",
            f"an array of {arr.shape[-1]} samples",
        )
    if not np.all(np.isfinite(arr)):
        raise invalid(name, "arrays of finite samples", "an array holding NaN or Inf")
    return arr


#: Share of this machine's physical memory that one in-memory result may take (a
#: simulation's, a file read whole): beyond it the caller's own copies (a conversion, a
#: file write) would swap, or the kernel would kill the process.
MEMORY_FRACTION = 0.5


def physical_memory() -> int | None:
    """Bytes of physical memory of this machine, or None where the OS does not say."""
    try:
        return int(os.sysconf("SC_PHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return None


def _limit_of(memory: int | None) -> int | None:
    return None if memory is None else int(MEMORY_FRACTION * memory)


def memory_limit() -> int | None:
    """Bytes one in-memory result may take, or None where the OS does not say.

    :data:`MEMORY_FRACTION` of :func:`physical_memory`.
    """
    return _limit_of(physical_memory())


def _gib(n_bytes: float) -> str:
    return f"{n_bytes / 2**30:.3g} GiB"


def memory_shortfall(need_bytes: float) -> str | None:
    """Say why ``need_bytes`` of memory cannot be held at once, or None if they can.

    The one memory check of cmtool: a simulation's result, a dataset's sample, a
    file read whole, each compared with :func:`memory_limit` before anything is
    allocated. The text reads ``'N GiB of memory, more than M GiB (50% of this
    machine's Z GiB)'``, ``'over 1.8e+308 bytes of memory (the size overflows float64),
    ...'`` for a size that overflowed, for the caller to put in its own message. Where the OS
    does not tell the memory, a finite need is let through.
    """
    try:
        need = float(need_bytes)
    except OverflowError:  # an int beyond float (a product of declared sizes)
        need = math.inf
    memory = physical_memory()  # looked up once: the bound and the message agree
    limit = _limit_of(memory)
    # An infinite need (a size whose product overflowed) is refused even where the memory
    # is unknown: no machine holds it, and letting it through would fail later, in an
    # allocation, with a less telling error.
    if math.isfinite(need) and (limit is None or need <= limit):
        return None
    where = ("any machine has" if memory is None or limit is None else
             f"{_gib(limit)} ({MEMORY_FRACTION:.0%} of this machine's {_gib(memory)})")
    # "inf GiB" said nothing of where the infinity came from
    what = (f"{_gib(need)} of memory" if math.isfinite(need) else
            f"over {sys.float_info.max:.2g} bytes of memory (the size overflows float64)")
    return f"{what}, more than {where}"


def refuse_special_file(path: Path, what: str) -> None:
    """Raise if ``path`` is a FIFO, socket or device: reading a FIFO would block."""
    if path.exists() and not path.is_file() and not path.is_dir():
        raise InvalidParameterError(f"Cannot read {what} {str(path)!r}: not a regular file "
                                    "(a FIFO, socket or device).")


class UnsupportedTimeError(ValueError):
    """A valid ISO 8601 time that cmtool does not take (see its subclasses)."""


class LeapSecondError(UnsupportedTimeError):
    """An ISO 8601 time at a leap second (``23:59:60``), which cmtool does not take."""


class TimeRangeError(UnsupportedTimeError):
    """A time whose UTC instant lies outside years 1 to 9999, which ``datetime`` cannot hold."""


def check_time_range(time: datetime) -> datetime:
    """Return ``time`` if its UTC instant lies within years 1 to 9999, else raise.

    ``0001-01-01T00:00:00+05:00`` is a valid ISO 8601 time and a valid
    ``datetime``, but its instant in UTC is in year 0: converting it to UTC (to
    sort it, to draw it on a date axis) overflows. A time without a zone is
    taken as UTC, as everywhere in cmtool, and is always in range.

    Raises
    ------
    TimeRangeError
        If the UTC instant of ``time`` is before 0001-01-01 or after 9999-12-31.
    """
    if time.utcoffset() is None:
        return time
    try:
        time.astimezone(UTC)
    except OverflowError:
        side = "before 0001-01-01" if time.year == 1 else "after 9999-12-31"
        raise TimeRangeError(f"{time.isoformat()!r} lies {side} in UTC, outside the years 1 "
                             "to 9999 a time in cmtool can take") from None
    return time


# the seconds of an ISO 8601 time, extended (hh:mm:ss) or basic (Thhmmss) format
_SECOND_60 = re.compile(r"((?<![0-9])[0-9]{2}:[0-9]{2}:|[T ][0-9]{4})60(?![0-9])")


def iso_time(text: str) -> datetime:
    """Return the ISO 8601 time ``text`` (:meth:`datetime.fromisoformat`), else raise.

    A leap second, ``2016-12-31T23:59:60Z``, is valid ISO 8601 and UTC, but a
    ``datetime``, like POSIX time, has no second 60: it is refused by name
    rather than moved to the second before or after, which would change the
    instant and could make it that of another recording (a trend keeps one of
    two recordings of the same start time).

    A time whose UTC instant lies outside years 1 to 9999
    (``0001-01-01T00:00:00+05:00``) is refused too (:func:`check_time_range`).

    Raises
    ------
    LeapSecondError
        If ``text`` is a valid time but for its second 60.
    TimeRangeError
        If the UTC instant of ``text`` lies outside years 1 to 9999.
    ValueError
        If ``text`` is not an ISO 8601 time.
    """
    try:
        time = datetime.fromisoformat(text)
    except ValueError:
        if not _SECOND_60.search(text):
            raise
        try:
            datetime.fromisoformat(_SECOND_60.sub(r"\g<1>59", text, count=1))
        except ValueError:
            raise ValueError(f"not an ISO 8601 time: {text!r}") from None
        raise LeapSecondError(f"{text!r} is a leap second (second 60), and leap seconds are "
                              "not supported (a time in cmtool, as in POSIX, has none); give "
                              "the second before or after") from None
    return check_time_range(time)


MAX_NESTING = 100
"""Deepest nesting of arrays and tables that a JSON or TOML file read by cmtool may hold.

Nothing cmtool reads needs more than a handful of levels; the bound keeps a hostile
file from exhausting the parser's (or a later writer's) recursion.
"""


def _too_deep(value: Any) -> bool:
    """Whether ``value`` nests lists/dicts more than :data:`MAX_NESTING` levels (no recursion)."""
    stack = [(value, 1)]
    while stack:
        item, depth = stack.pop()
        children = (item.values() if isinstance(item, dict) else item
                    if isinstance(item, list) else ())
        for child in children:
            if isinstance(child, dict | list):
                if depth + 1 > MAX_NESTING:
                    return True
                stack.append((child, depth + 1))
    return False


class ParseLimitError(ValueError):
    """A text cmtool does not parse: past a bound of its own, whether it is valid or not.

    Attributes
    ----------
    limit : str
        The bound, for a message (``'cmtool reads at most 100'``); may be empty.
    """

    def __init__(self, message: str, limit: str = "") -> None:
        super().__init__(message)
        self.limit = limit


def _parse(loads: Any, text: str) -> Any:
    """``loads(text)``, with too deep nesting and exhausted memory raised as ParseLimitError."""
    # the str() of the error stays the bare reason: callers put it after their own prefix
    deep = ParseLimitError(f"nested more than {MAX_NESTING} levels deep",
                           f"cmtool reads at most {MAX_NESTING}")
    try:
        value = loads(text)
    except RecursionError:
        raise deep from None
    except MemoryError:
        raise ParseLimitError("too large to parse in memory") from None
    if isinstance(value, dict | list) and _too_deep(value):
        raise deep
    return value


def parse_error(what: str, path: str | Path, exc: ValueError,
                syntax: str) -> InvalidParameterError:
    """Return the one-line error for the file ``path`` whose text ``exc`` refused.

    A syntax error reads ``<What> 'path' is not valid <syntax>: <reason>``; a
    :class:`ParseLimitError` does not call the file invalid (it may well be
    valid): ``<What> 'path': nested more than 100 levels deep (cmtool reads at
    most 100).``
    """
    if isinstance(exc, ParseLimitError):
        limit = f" ({exc.limit})" if exc.limit else ""
        return InvalidParameterError(f"{what.capitalize()} {str(path)!r}: {exc}{limit}.")
    return InvalidParameterError(f"{what.capitalize()} {str(path)!r} is not valid {syntax}: "
                                 f"{exc}")


def loads_json(text: str) -> Any:
    """``json.loads`` that refuses what would exhaust recursion or memory.

    Every error is a ``ValueError`` (a syntax error a ``json.JSONDecodeError``, a too
    deeply nested or too large text a :class:`ParseLimitError`), so a caller's handling
    of a malformed file covers a too deeply nested one as well; :func:`parse_error`
    words either for a file.
    """
    return _parse(json.loads, text)


def read_toml(path: str | Path, what: str) -> dict[str, Any]:
    """Read the TOML file ``path``; ``what`` names it in the one-line errors.

    Raises
    ------
    InvalidParameterError
        If the file cannot be read, is not valid TOML, or is nested more than
        :data:`MAX_NESTING` levels deep (see :func:`parse_error`).
    """
    if os.fspath(path) == "":  # Path('') would be '.', a folder
        raise InvalidParameterError(f"The {what} path is empty; give a file name.")
    path = Path(path)
    refuse_special_file(path, what)
    try:
        return _parse(tomllib.loads, path.read_text(encoding="utf-8-sig"))
    except OSError as exc:
        raise InvalidParameterError(f"Cannot read {what} {str(path)!r}: {exc.strerror}.") from None
    except ValueError as exc:  # TOMLDecodeError, UnicodeDecodeError, too deep
        raise parse_error(what, path, exc, "TOML") from None


@contextlib.contextmanager
def naming_file(what: str, path: str | Path) -> Iterator[None]:
    """Name the file ``path`` (a ``what``) in an InvalidParameterError raised in the block.

    The values of a file are checked by code that knows nothing of the file
    (``from_dict``); without this its errors would not say which file is wrong,
    and a command reading the file for each recording would blame the recording.
    """
    try:
        yield
    except InvalidParameterError as exc:
        message, shown_path = str(exc), repr(str(path))
        if shown_path in message:
            raise
        raise InvalidParameterError(f"{what[:1].upper()}{what[1:]} {shown_path}: "
                                    f"{message}") from None


# control characters (C0 with tab and NUL, DEL, C1) and the separators str.splitlines() breaks at
_CONTROL_CATEGORIES = ("Cc", "Zl", "Zp")
# The bidirectional embeddings, overrides and isolates (format characters, Cf): U+202E shows
# "pump\u202e1ed" as "pumpde1" in a terminal, a report or a CSV viewer, so a name would read
# as another. The marks (U+200E, U+200F, U+061C), which Hebrew and Arabic input and exports
# put into ordinary text, and the joiners (U+200C/U+200D) of some scripts and emoji, reorder
# nothing after them: they stay.
_BIDI_CONTROLS = frozenset("\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069")


def _is_control(ch: str) -> bool:
    return unicodedata.category(ch) in _CONTROL_CATEGORIES or ch in _BIDI_CONTROLS


def control_character(text: str) -> str | None:
    r"""Return the first control character or line break of ``text`` as ``'U+XXXX'``, or None.

    Names (asset, measurement point, channel name, location, axis) go into files,
    CSV rows and one-line text output: a newline, carriage return or tab breaks
    those, and HDF5 cannot store a NUL. The bidirectional embeddings, overrides
    and isolates (U+202A to U+202E, U+2066 to U+2069) count as control
    characters: they reorder the text shown after them, so that one name reads
    as another. The bidirectional marks (U+200E, U+200F, U+061C) do not.

    Examples
    --------
    >>> print(control_character("pump 1"), control_character("pump\r1"))
    None U+000D
    """
    for ch in text:
        if _is_control(ch):
            return f"U+{ord(ch):04X}"
    return None


def is_plain_number(text: str) -> bool:
    """Whether ``text`` is a number as numpy.loadtxt reads one, blanks around it aside.

    float() also takes ``'6_00'`` (as 600) and other scripts' digits (``'\u0666'``),
    which the CSV reader refuses: files of numbers are read by this one rule.
    """
    text = text.strip()
    if not text.isascii() or "_" in text:
        return False
    try:
        float(text)
    except ValueError:
        return False
    return True


def one_line(text: str) -> str:
    r"""Return ``text`` with each control character or line break escaped (``\r``, ``\u202e``).

    For messages that must stay one line whatever file names they quote.

    Examples
    --------
    >>> print(one_line("pump\r2/a.h5: no data"))
    pump\r2/a.h5: no data
    """
    if control_character(text) is None:
        return text
    return "".join(repr(ch)[1:-1] if _is_control(ch) else ch for ch in text)
