"""Helpers shared by the DSP modules: axis, option, band, segment and window checks (private)."""

from __future__ import annotations

import functools
import math
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable, Mapping
from typing import Any

import numpy as np
from scipy import fft as _fft
from scipy import signal as _signal

from .._validation import as_signal, check_bool, check_int, invalid, shown

__all__ = ["MAX_PADDING", "NFFT_ALLOWANCE", "as_1d_signal", "array_cache", "check_axis",
           "check_band", "check_bool", "check_nfft", "check_segments", "even_exponent",
           "get_window", "rfft_freqs", "safe_exponent", "scaled", "signal_along", "squarable",
           "summable", "unscale", "wrap_margin"]

#: Largest zero padding ``nfft / n`` of a long signal or segment. Padding adds no
#: resolution, it only samples the same spectrum more densely: at 4 times, a line of a
#: Hann-windowed signal at the worst offset between bins already shows within 1 % of its
#: amplitude (0.85 unpadded), and :meth:`Spectrum.peak_near` interpolates the rest.
MAX_PADDING = 4

#: FFT samples (over all rows) allowed whatever the padding: 2**27 samples, a padded
#: frame of 1 GiB of float64 and a transform of as much, so that a short signal may
#: still be padded as finely as one likes. Beyond both bounds an nfft (2**36: a
#: transform of 1 TiB) would fail in the allocation, or swap, before any check.
NFFT_ALLOWANCE = 2**27


def even_exponent(peak: np.ndarray) -> np.ndarray:
    """Return the even ``e`` with ``|peak| < 2**e`` (0 for a zero peak).

    ``x * 2**-e`` scales a signal of that peak exactly to below 1, so that its
    squares and fourth powers neither overflow nor underflow; ``e`` is even so
    that the square root of ``2**e`` is exact too.
    """
    _, e = np.frexp(peak)
    return e + (e & 1)


#: Signals whose peak lies within ``2**-SAFE_EXPONENT .. 2**SAFE_EXPONENT`` (1e-120 to
#: 1e120) are transformed as given; squares, fourth powers and sums over 2**30 samples of
#: them stay far from float64's limits. Outside, :func:`safe_exponent` scales them first.
SAFE_EXPONENT = 400


def _row_peaks(x: np.ndarray) -> np.ndarray:
    return np.max(np.abs(x), axis=-1, keepdims=True)


def safe_exponent(x: np.ndarray, peak: np.ndarray | None = None) -> np.ndarray | None:
    """Per-row even exponents ``e`` (shape ``(..., 1)``) to scale ``x`` by ``2**-e``, or None.

    None when every row's peak is zero or within the safe range: ordinary signals are
    left untouched (their results stay bit-identical). Else rows outside the range get
    the :func:`even_exponent` of their peak, the others 0; ``np.ldexp(x, -e)`` is exact
    (a power of two) and a result linear (quadratic) in ``x`` is scaled back by ``e``
    (``2 e``). ``peak``: the rows' peaks ``max |x|`` (shape ``(..., 1)``), if known.
    """
    if peak is None:
        peak = _row_peaks(x)
    # float64 bounds: as Python floats they would be cast to a float32 signal's dtype,
    # where 2**400 overflows (a RuntimeWarning on every call)
    high, low = np.float64(2.0**SAFE_EXPONENT), np.float64(2.0**-SAFE_EXPONENT)
    outside = (peak > high) | ((peak < low) & (peak > 0))
    if not outside.any():
        return None
    return np.where(outside, even_exponent(peak), 0)


#: Peaks of a float32 signal (other than 0) whose envelope is computed in float32:
#: squares of ``2**48`` leave ``2**32`` of headroom below float32's overflow (for the
#: Hilbert transform's excess over the peak), and squares of ``2**-48`` stay normal.
_SINGLE_RANGE = (2.0**-48, 2.0**48)


def squarable(x: np.ndarray, peak: float | None = None) -> np.ndarray:
    """Return ``x``, or ``x`` in float64 where its own precision cannot hold its squares.

    The FFTs keep a float32 signal in float32 (float16 in float32, as scipy.fft does),
    so its squared envelope is formed there: beyond about 1e19 the squares overflow
    to inf, below about 1e-19 they underflow to 0. Such a signal is computed in
    float64 (where :func:`safe_exponent` takes over); within :data:`_SINGLE_RANGE`,
    a float32 signal is computed as given. ``peak``: ``max |x|``, if known.
    """
    if x.dtype.kind != "f" or x.dtype.itemsize >= 8:
        return x
    if x.dtype.itemsize < 4:
        x = x.astype(np.float32)
    if peak is None:
        peak = float(np.max(np.abs(x)))
    if peak > _SINGLE_RANGE[1] or 0 < peak < _SINGLE_RANGE[0]:
        return x.astype(np.float64)
    return x


#: Peaks of a float32 signal (other than 0) that a linear transform (FFT, filter bank,
#: mean) computes in float32: a sum of up to 2**31 samples of ``2**96`` stays below
#: float32's overflow near ``2**128``, and ``2**-96`` over 2**30 stays normal.
_SUM_RANGE = (2.0**-96, 2.0**96)


def summable(x: np.ndarray, peak: float | None = None) -> np.ndarray:
    """Return ``x``, or a float32 ``x`` in float64 where its sums would overflow or underflow.

    The FFTs keep a float32 signal in float32, where :func:`safe_exponent` (bounds for
    float64) does not scale it: sums of samples near 1e38 overflow to inf (an analytic
    signal of NaN), and the spectrum of samples near 1e-40 (subnormal) divides by
    zero. Such a signal is computed in float64; within :data:`_SUM_RANGE`, as given.
    ``peak``: ``max |x|``, if known.
    """
    if x.dtype.kind != "f" or x.dtype.itemsize != 4:
        return x  # float16 cannot reach the bounds; float64 is scaled by safe_exponent
    if peak is None:
        peak = float(np.max(np.abs(x)))
    if peak > _SUM_RANGE[1] or 0 < peak < _SUM_RANGE[0]:
        return x.astype(np.float64)
    return x


def scaled(x: np.ndarray, guard: Callable[[np.ndarray, float], np.ndarray] | None = None
           ) -> tuple[np.ndarray, np.ndarray | None]:
    """Return ``x`` ready for a transform, and its :func:`safe_exponent` (None: as given).

    ``guard`` (:func:`summable` or :func:`squarable`) first takes a float32 signal
    beyond its own precision's range to float64; then rows beyond float64's safe range
    are scaled exactly by ``2**-e`` (undo with :func:`unscale`). The peaks are measured
    once, for both (the conversions are exact: the same peaks).
    """
    peak = _row_peaks(x)
    if guard is not None:
        x = guard(x, float(np.max(peak)))
    exponent = safe_exponent(x, peak)
    if exponent is not None:
        x = np.ldexp(x, -exponent)
    return x, exponent


def unscale(values: np.ndarray, exponent: np.ndarray | None, power: int,
            what: str) -> np.ndarray:
    """Return ``values * 2**(power * exponent)``; refuse a result float64 cannot hold.

    ``values`` were computed on the scaled signal; ``power`` is 1 for a result linear in
    the signal, 2 for a quadratic one. ``what`` names the result in the refusal.
    """
    if exponent is None:
        return values
    with np.errstate(over="ignore"):
        out = np.ldexp(values, power * exponent)
    if not np.all(np.isfinite(out)):
        raise invalid("x", f"signals whose {what} float64 can hold",
                      "a signal whose peak is beyond 1e154 in magnitude" if power == 2 else
                      "a signal too large")
    return out


def check_axis(x: np.ndarray, axis: Any) -> int:
    """Return ``axis`` normalised to a non-negative int for ``x``, else raise."""
    if isinstance(axis, bool) or not isinstance(axis, int | np.integer):
        raise invalid("axis", f"integers in [-{x.ndim}, {x.ndim - 1}]", axis)
    if not -x.ndim <= axis < x.ndim:
        raise invalid("axis", f"integers in [-{x.ndim}, {x.ndim - 1}]", shown(axis))
    return int(axis) % x.ndim


def signal_along(x: Any, axis: Any, *, min_samples: int = 1, name: str = "x") -> tuple[
        np.ndarray, int]:
    """Validate ``x`` (finite, non-empty, numeric) and return it with the samples on ``axis``.

    Returns the float array (not moved) and the normalised axis.
    """
    arr = np.asarray(x) if not isinstance(x, np.ndarray) else x
    if arr.ndim == 0:
        arr = as_signal(arr, name)  # raises the standard message
    ax = check_axis(arr, axis)
    moved = as_signal(np.moveaxis(arr, ax, -1), name, min_samples=min_samples)
    return np.moveaxis(moved, -1, ax), ax


def as_1d_signal(x: Any) -> np.ndarray:
    """Validate a 1-D signal ``x`` and return it as a float array."""
    arr = as_signal(x)
    if arr.ndim != 1:
        raise invalid("x", "1-D arrays", f"an array of shape {arr.shape}")
    return arr


def check_band(band: Any, fs: float, *, name: str = "band") -> tuple[float | None, float | None]:
    """Return a validated ``(low, high)`` pass band in Hz with ``0 < low < high < fs/2``.

    Either edge may be None (high-pass or low-pass), not both.
    """
    nyq = fs / 2
    allowed = f"pairs (low, high) with 0 < low < high < fs/2 = {nyq:g} Hz (one edge may be None)"
    # unpacking took a dict's keys, a set's in any order and the characters of "ab"
    if isinstance(band, str | bytes | Mapping | set | frozenset):
        raise invalid(name, allowed, band)
    try:
        low, high = band
    except (TypeError, ValueError):
        raise invalid(name, allowed, band) from None
    if low is None and high is None:
        raise invalid(name, allowed, band)
    for edge in (low, high):  # float() reads True as 1 and "100" as 100 Hz
        if isinstance(edge, bool | np.bool_ | str | bytes):
            raise invalid(name, allowed, band)
    try:
        low = None if low is None else float(low)
        high = None if high is None else float(high)
    except (TypeError, ValueError):
        raise invalid(name, allowed, band) from None
    except OverflowError:  # an int beyond float64 was a bare OverflowError
        raise invalid(name, allowed, (shown(low), shown(high))) from None
    for edge in (low, high):
        if edge is not None and not (np.isfinite(edge) and 0 < edge < nyq):
            raise invalid(name, allowed, band)
    if low is not None and high is not None and not low < high:
        raise invalid(name, allowed, band)
    return low, high


def check_segments(nperseg: Any, noverlap: Any, n: int, *, minimum: int,
                   default_overlap: float) -> tuple[int, int]:
    """Return validated ``(nperseg, noverlap)`` for frames of a signal of ``n`` samples.

    ``minimum <= nperseg <= n`` and ``0 <= noverlap < nperseg``; a None ``noverlap`` is
    ``int(default_overlap * nperseg)``.
    """
    nperseg = check_int("nperseg", nperseg, minimum=minimum)
    if nperseg > n:
        raise invalid("nperseg", f"integers in [{minimum}, {n}] (the signal length)",
                      shown(nperseg))
    if noverlap is None:
        return nperseg, int(default_overlap * nperseg)
    noverlap = check_int("noverlap", noverlap, minimum=0)
    if noverlap >= nperseg:
        raise invalid("noverlap", f"integers in [0, {nperseg - 1}] (below nperseg)",
                      shown(noverlap))
    return nperseg, noverlap


def check_nfft(nfft: Any, n: int, *, rows: int = 1, fine: int = 1,
               length: str = "signal length") -> int:
    """Return the FFT length ``nfft`` (``n`` for None) for frames of ``n`` samples, else raise.

    ``n <= nfft <= max(MAX_PADDING * n, NFFT_ALLOWANCE // (rows * fine))``: the
    transform of ``rows`` frames, each ``fine`` times ``nfft`` samples long (an order
    spectrum's fine angular grid), holds at most ``MAX_PADDING`` times the samples of
    its frames, or at most ``NFFT_ALLOWANCE`` samples; beyond ``MAX_PADDING * n`` only a
    fast length (no prime factor above 5). ``length`` names ``n`` in the message.
    """
    if nfft is None:
        return n
    nfft = check_int("nfft", nfft, minimum=n)
    limit = max(MAX_PADDING * n, NFFT_ALLOWANCE // (rows * fine))
    if nfft > limit:
        spread = "" if rows * fine == 1 else (
            f" over all {rows} rows" if fine == 1 else
            f" of the {fine} times finer angular grid" if rows == 1 else
            f" of the {fine} times finer angular grid over all {rows} rows")
        raise invalid("nfft", f"integers from {n} to {limit} (zero padding to at most "
                      f"{MAX_PADDING} times the {length}, or to "
                      f"2**{NFFT_ALLOWANCE.bit_length() - 1} FFT samples{spread}: padding "
                      "adds no resolution)", shown(nfft))
    if nfft > MAX_PADDING * n and _fft.next_fast_len(nfft, real=True) != nfft:
        # a large prime factor means Bluestein's algorithm: a transform of over twice
        # nfft complex samples, several GiB near the allowance (10**8 + 7: out of memory)
        raise invalid("nfft", f"lengths with no prime factor above 5 (e.g. "
                      f"{_fft.next_fast_len(nfft, real=True)}) when padding beyond "
                      f"{MAX_PADDING} times the {length}: another length needs several "
                      "times the memory", shown(nfft))
    return nfft


#: A band signal made with one FFT of the whole record treats the record as periodic, so the
#: jump from its last sample to its first (a signal starting from rest and ending moving, a
#: drift, any real record) rings at both ends of the band signal. With raised-cosine or sine
#: transitions, each ``W`` wide (from ``lo - W/2`` to ``lo + W/2``), that ringing's power falls
#: below 1e-4 of its peak within ``1.2 / W`` of the ends (measured on a ramp's wrap-around
#: through bands of 100 Hz to 6 kHz, both shapes); twice that is left out of statistics such
#: as the kurtosis. A transition cut off at 0 Hz or fs/2 is sharper and rings longer.
WRAP_RINGING = 2.3


def wrap_margin(transition_hz: float, n: int, duration: float) -> int:
    """Return the samples at each end of a band signal that ring from the wrap-around.

    The band signal has ``n`` samples over ``duration`` [s]; ``transition_hz`` is the
    width of one of its edges' transitions (both alike). At most a tenth of the signal is
    given at each end.

    Examples
    --------
    >>> wrap_margin(250.0, 10_000, 1.0)  # 2.3 / 250 Hz = 9.2 ms of 1 s
    92
    """
    return min(int(math.ceil(WRAP_RINGING / transition_hz * n / duration)), n // 10)


def rfft_freqs(nfft: int, fs: float) -> np.ndarray:
    """Frequencies ``k fs / nfft`` [Hz] of the ``nfft // 2 + 1`` bins of a real FFT."""
    return np.arange(nfft // 2 + 1) * (fs / nfft)


def array_cache(max_bytes: int, maxsize: int) -> Callable[[Callable[..., np.ndarray]],
                                                          Callable[..., np.ndarray]]:
    """Least-recently-used cache of a function's arrays, bounded by their bytes and count.

    ``functools.lru_cache`` bounds the entries alone: a few windows of long recordings
    hold tens of MB, and one of ``2**27`` samples 1 GiB, for the life of the process.
    The arrays must be read-only (they are shared); one larger than ``max_bytes`` is
    returned without being kept. Thread-safe; the arguments must be hashable (else a
    TypeError, as ``lru_cache``). ``cache_clear()`` empties it, ``cache_nbytes()``
    returns the bytes it holds.
    """
    def decorate(func: Callable[..., np.ndarray]) -> Callable[..., np.ndarray]:
        entries: OrderedDict[tuple[Hashable, ...], np.ndarray] = OrderedDict()
        lock = threading.Lock()
        held = [0]

        @functools.wraps(func)
        def cached(*args: Hashable) -> np.ndarray:
            with lock:
                if args in entries:
                    entries.move_to_end(args)
                    return entries[args]
            value = func(*args)  # outside the lock: another length need not wait
            if value.nbytes > max_bytes:
                return value
            with lock:
                if args not in entries:  # another thread may have added it meanwhile
                    entries[args] = value
                    held[0] += value.nbytes
                    while held[0] > max_bytes or len(entries) > maxsize:
                        held[0] -= entries.popitem(last=False)[1].nbytes
                return entries[args]

        def cache_clear() -> None:
            with lock:
                entries.clear()
                held[0] = 0

        cached.cache_clear = cache_clear  # type: ignore[attr-defined]
        cached.cache_nbytes = lambda: held[0]  # type: ignore[attr-defined]
        return cached

    return decorate


def _window_values(window: str | tuple, n: int) -> np.ndarray:
    with np.errstate(all="ignore"):  # ('gaussian', 0.0) divides by zero: refused below
        out = np.asarray(_signal.get_window(window, n, fftbins=True), dtype=np.float64)
    out.setflags(write=False)
    return out


#: Bytes of named windows kept: 8 windows of 2**19 samples (float64).
_WINDOW_CACHE_BYTES = 32 << 20


@array_cache(_WINDOW_CACHE_BYTES, 8)
def _named_window(window: str | tuple, n: int) -> np.ndarray:
    """Cache of named windows (read-only): computing a 1M-sample cosine costs ~10 ms."""
    return _window_values(window, n)


def get_window(window: Any, n: int, *, name: str = "window") -> np.ndarray:
    """Return a periodic (DFT-even) window of length ``n`` from a name, tuple or array.

    A named window must come out finite with a positive sum, as an array must be:
    ``('gaussian', nan)`` gives NaN, which would make the whole spectrum NaN.
    """
    if isinstance(window, str | tuple):
        try:
            try:
                out = _named_window(window, n)
            except TypeError:  # unhashable parameters, ('general_cosine', [0.5, 0.5])
                out = _window_values(window, n)
        # scipy raises IndexError for (), OverflowError for ('chebwin', 1e6)
        except (ValueError, TypeError, IndexError, OverflowError) as exc:
            raise invalid(name, "window names known to scipy.signal.get_window "
                          "(e.g. 'hann', 'boxcar', ('kaiser', 8.0)) or a 1-D array of the "
                          "segment length", window) from exc
        if not np.all(np.isfinite(out)) or not out.sum() > 0:
            raise invalid(name, "windows whose values are finite with a positive sum",
                          window)
        return out
    allowed = f"window names or finite 1-D arrays of length {n} with a positive sum"
    try:
        raw = np.asarray(window)
    except (TypeError, ValueError):  # a ragged nesting
        raise invalid(name, allowed, type(window).__name__) from None
    if raw.dtype.kind not in "fiub":  # complex (a cast drops the imaginary part), text, objects
        raise invalid(name, allowed, f"an array of dtype {raw.dtype}")
    arr = raw.astype(np.float64, copy=False)
    if arr.ndim != 1 or arr.shape[0] != n or not np.all(np.isfinite(arr)):
        raise invalid(name, allowed, f"an array of shape {arr.shape}")
    # a spectrum divides by the window's sum, so its scale is free: values near 1e308 summed
    # to inf (a spectrum of NaN), of 5e-324 to a sum whose inverse is inf; scale such a
    # window exactly by a power of two (an ordinary one is returned as given)
    exponent = safe_exponent(arr)
    if exponent is not None:
        arr = np.ldexp(arr, -exponent)
    if not arr.sum() > 0:
        raise invalid(name, allowed, f"an array of shape {arr.shape}")
    return arr
