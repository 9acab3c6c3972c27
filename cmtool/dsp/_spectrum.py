"""Amplitude spectrum, envelope spectrum and the Welch-averaged envelope spectrum."""

from __future__ import annotations

import logging
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy import fft as _fft

from .._validation import as_signal, check_fs, check_int, invalid
from ..exceptions import InvalidParameterError
from ._common import (
    check_band,
    check_bool,
    check_nfft,
    check_segments,
    get_window,
    rfft_freqs,
    scaled,
    signal_along,
    squarable,
    unscale,
)
from ._envelope import _band_and_hilbert, _magnitude
from ._results import Spectrum

__all__ = ["amplitude_spectrum", "envelope_spectrum", "envelope_spectrum_welch"]

logger = logging.getLogger(__name__)

#: Peaks of a Welch chunk (other than 0) accepted: the running power sum of a squared
#: envelope spectrum holds the 4th power of the samples, summed over the segments.
_WELCH_RANGE = (1e-60, 1e60)

#: Samples read and transformed at a time by the Welch envelope spectrum (2 MiB of float64).
_WELCH_BLOCK = 2**18


def _check_envelope_options(fs: Any, band: Any, squared: Any, detrend: Any, order: Any
                            ) -> tuple[float, tuple | None, bool, bool, int]:
    """Validate the options common to both envelope spectra (``fs`` is required)."""
    fs = check_fs(fs)
    lohi = None if band is None else check_band(band, fs)
    return (fs, lohi, check_bool("squared", squared), check_bool("detrend", detrend),
            check_int("order", order, minimum=1))


def _amplitude(frames: np.ndarray, win: np.ndarray, nfft: int) -> np.ndarray:
    """``|rfft(w x)| * 2 / sum(w)``, DC (and Nyquist) bins not doubled; last axis."""
    spec = _fft.rfft(frames * win, nfft, axis=-1)
    amp = np.abs(spec)
    amp *= 2.0 / win.sum()
    amp[..., 0] *= 0.5
    if nfft % 2 == 0:
        amp[..., -1] *= 0.5
    return amp


def amplitude_spectrum(x: ArrayLike, fs: float, *, window: Any = "hann", nfft: int | None = None,
                       detrend: bool = False, axis: int = -1) -> Spectrum:
    """One-sided amplitude spectrum: a sinusoid of amplitude ``A`` shows as ``A``.

    Parameters
    ----------
    x : array_like
        Real signal; samples along ``axis``.
    fs : float
        Sample rate in Hz.
    window : str, tuple or array_like, optional
        Window (default ``'hann'``), any name of :func:`scipy.signal.get_window`
        (periodic form) or an array of the signal length.
    nfft : int, optional
        FFT length >= the signal length (zero padding); default the signal length.
        At most 4 times the signal length, or 2**27 over all rows if that is more
        (padding adds no resolution).
    detrend : bool, optional
        Remove the mean first (default False, so the DC bin shows the mean).
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    Spectrum
        ``kind='amplitude'``; ``amplitude = |rfft(w x, nfft)| * 2 / sum(w)`` with the DC
        (and Nyquist) bin not doubled. Frequencies on the last axis of ``amplitude``.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import amplitude_spectrum
    >>> x = 3.0 * np.sin(2 * np.pi * 50 * np.arange(1000) / 1000.0)
    >>> s = amplitude_spectrum(x, 1000.0)
    >>> print(f"{s.freqs[np.argmax(s.amplitude)]:.1f} {s.amplitude.max():.2f}")
    50.0 3.00
    """
    fs = check_fs(fs)
    arr, ax = signal_along(x, axis)
    detrend = check_bool("detrend", detrend)
    moved = np.moveaxis(arr, ax, -1)
    n = moved.shape[-1]
    nfft = check_nfft(nfft, n, rows=moved.size // n)
    win = get_window(window, n)
    # the FFT's sums of samples near 1e308 overflow: scale exactly (none for ordinary ones)
    moved, exponent = scaled(moved)
    if detrend:
        moved = moved - moved.mean(axis=-1, keepdims=True)
    amp = unscale(_amplitude(moved, win, nfft), exponent, 1, "amplitude spectrum")
    return Spectrum(rfft_freqs(nfft, fs), amp, "amplitude", fs, nfft, 1)


def envelope_spectrum(x: ArrayLike, fs: float, *, band: Any = None, squared: bool = True,
                      window: Any = "hann", nfft: int | None = None, detrend: bool = True,
                      order: int = 4, axis: int = -1) -> Spectrum:
    """Spectrum of the (squared) envelope, band-passed first if asked.

    Parameters
    ----------
    x : array_like
        Real signal; samples along ``axis``.
    fs : float
        Sample rate in Hz.
    band : (float or None, float or None), optional
        Demodulation band in Hz (see :func:`envelope`), e.g. the
        ``demodulation_band`` of :func:`fast_kurtogram` (its best band).
    squared : bool, optional
        Transform the squared envelope (default True; Antoni's squared envelope
        spectrum) or the envelope.
    window : str, tuple or array_like, optional
        Window applied to the envelope (default ``'hann'``).
    nfft : int, optional
        FFT length >= the signal length (zero padding), at most 4 times the signal
        length, or 2**27 over all rows if that is more (padding adds no resolution).
    detrend : bool, optional
        Remove the mean of the envelope before the window (default True).
    order : int, optional
        Butterworth order of the band-pass (default 4).
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    Spectrum
        ``kind='squared_envelope'`` or ``'envelope'``. Same scaling as
        :func:`amplitude_spectrum`: an envelope component ``A cos(2 pi f t)`` shows as
        ``A`` at ``f``. For ``x = (1 + m cos(2 pi fm t)) cos(2 pi fc t)`` the envelope
        spectrum has ``m`` at ``fm``, the squared envelope spectrum ``2 m`` at ``fm``
        and ``m**2 / 2`` at ``2 fm``.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import envelope_spectrum
    >>> fs = 10_000.0
    >>> t = np.arange(20_000) / fs
    >>> x = (1 + 0.4 * np.cos(2 * np.pi * 37 * t)) * np.cos(2 * np.pi * 3000 * t)
    >>> p = envelope_spectrum(x, fs, squared=False).peak_near(37.0, 2.0)
    >>> print(f"{p.freq:.1f} {p.amplitude:.3f}")
    37.0 0.400
    """
    fs, lohi, squared, detrend, order = _check_envelope_options(fs, band, squared, detrend,
                                                                order)
    arr, ax = signal_along(x, axis)
    moved = np.moveaxis(arr, ax, -1)
    n = moved.shape[-1]
    nfft = check_nfft(nfft, n, rows=moved.size // n)
    win = get_window(window, n)
    # squares of 1e160 overflow, of 1e-170 underflow: scale exactly (none for ordinary ones)
    moved, exponent = scaled(moved, squarable)
    env = _magnitude(*_band_and_hilbert(moved, fs, lohi, order), squared)
    if detrend:
        env -= env.mean(axis=-1, keepdims=True)
    amp = unscale(_amplitude(env, win, nfft), exponent, 2 if squared else 1,
                  "squared envelope spectrum")
    return Spectrum(rfft_freqs(nfft, fs), amp, "squared_envelope" if squared else "envelope",
                    fs, nfft, 1)


def _check_lazy(x: Any) -> tuple[Any, int]:
    """Accept a 1-D ndarray or a lazily sliceable 1-D object; return it and its length."""
    if isinstance(x, np.ndarray) and x.ndim == 1 and x.size and x.dtype.kind in "fiub":
        # read a chunk at a time as any source: converting a memmap of int16 counts whole
        # took 4 times its size in float64 (and its finiteness check a bool per sample)
        return x, x.shape[0]
    if isinstance(x, np.ndarray) or not hasattr(x, "shape"):
        arr = as_signal(x, "x")
        if arr.ndim != 1:
            raise invalid("x", "1-D arrays or 1-D lazily sliceable objects (h5py datasets)",
                          f"an array of shape {arr.shape}")
        return arr, arr.shape[0]
    allowed = "1-D arrays or 1-D lazily sliceable objects (h5py datasets)"
    try:
        shape = tuple(x.shape)
    except TypeError:  # a shape of 100 or None: "'int' object is not iterable"
        raise invalid("x", allowed, f"an object of shape {x.shape!r}") from None
    if len(shape) != 1:
        raise invalid("x", allowed, f"an object of shape {shape}")
    try:
        length = check_int("x", shape[0], minimum=0)
    except InvalidParameterError:  # int() took ('a',) for a ValueError, (-5,) for a length
        raise invalid("x", allowed, f"an object of shape {shape}") from None
    if length == 0:
        raise invalid("x", "non-empty signals", "an object of shape (0,)")
    return x, length


def _accumulate(acc: np.ndarray, transformed: tuple[np.ndarray, np.ndarray], lo: int,
                nperseg: int, squared: bool, detrend: bool, win: np.ndarray,
                nfft: int) -> None:
    """Add to ``acc``, in order, the power spectra of the segments at ``lo`` of chunks.

    ``transformed`` holds the band-passed chunks and their Hilbert transforms, one row
    per segment.
    """
    xb, h = transformed
    seg = _magnitude(xb[:, lo:lo + nperseg], h[:, lo:lo + nperseg], squared)
    if detrend:
        seg -= seg.mean(axis=-1, keepdims=True)
    for power in _amplitude(seg, win, nfft) ** 2:  # summed in order, as one by one
        acc += power


def envelope_spectrum_welch(x: Any, fs: float, *, nperseg: int, noverlap: int | None = None,
                            band: Any = None, squared: bool = True, window: Any = "hann",
                            nfft: int | None = None, detrend: bool = True, order: int = 4,
                            pad: int | None = None) -> Spectrum:
    """Welch-averaged (squared) envelope spectrum, read segment by segment.

    The memory used does not grow with the recording: one segment plus its padding
    is read (``x[a:b]``), demodulated and transformed at a time, and only the running
    sum of the squared spectra is kept.

    Parameters
    ----------
    x : ndarray or sliceable
        A 1-D array, or any 1-D object with ``.shape``, ``len()`` and ``x[a:b]``
        returning an ndarray, such as an h5py dataset row (e.g.
        ``open_recording(path).channel_view(name)``).
    fs : float
        Sample rate in Hz.
    nperseg : int
        Segment length in samples; the resolution is ``fs / nperseg``.
    noverlap : int, optional
        Overlap of consecutive segments in samples (default ``nperseg // 2``).
    band : (float or None, float or None), optional
        Demodulation band in Hz (see :func:`envelope`).
    squared : bool, optional
        Squared envelope (default True) or envelope.
    window : str, tuple or array_like, optional
        Window of each segment (default ``'hann'``).
    nfft : int, optional
        FFT length per segment >= ``nperseg``, at most ``4 * nperseg`` or 2**27 if
        that is more (padding adds no resolution).
    detrend : bool, optional
        Remove each segment's envelope mean (default True).
    order : int, optional
        Butterworth order of the band-pass (default 4).
    pad : int, optional
        Samples read on each side of a segment (fewer at the ends of the recording)
        and discarded after the band-pass and Hilbert transform, so that their
        periodic wrap-around does not reach the segment; default ``nperseg // 4``.
        It should exceed the band-pass impulse response (a few ``fs / bandwidth``).

    Returns
    -------
    Spectrum
        ``amplitude = sqrt(mean_s |S_s|**2)`` over the ``n_averages`` segments, each
        ``S_s`` scaled as in :func:`envelope_spectrum`: a stationary envelope line of
        amplitude ``A`` still shows as ``A``, while the noise variance drops with the
        number of averages. Trailing samples that do not fill a segment are not used.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import envelope_spectrum_welch
    >>> fs = 10_000.0
    >>> t = np.arange(100_000) / fs
    >>> x = (1 + 0.4 * np.cos(2 * np.pi * 37 * t)) * np.cos(2 * np.pi * 3000 * t)
    >>> s = envelope_spectrum_welch(x, fs, nperseg=8192, band=(2000.0, 4000.0))
    >>> p = s.peak_near(37.0, 2.0)
    >>> print(f"{p.freq:.1f} {p.amplitude:.1f} {s.n_averages}")
    37.0 0.8 23
    """
    fs, lohi, squared, detrend, order = _check_envelope_options(fs, band, squared, detrend,
                                                                order)
    src, n = _check_lazy(x)
    nperseg, noverlap = check_segments(nperseg, noverlap, n, minimum=2, default_overlap=0.5)
    pad = nperseg // 4 if pad is None else check_int("pad", pad, minimum=0)
    nfft = check_nfft(nfft, nperseg, length="segment length nperseg")
    win = get_window(window, nperseg)
    step = nperseg - noverlap
    starts = range(0, n - nperseg + 1, step)
    acc = np.zeros(nfft // 2 + 1)
    gains: dict[int, np.ndarray] = {}
    width = nperseg + 2 * pad  # a chunk away from the ends of the recording
    # the chunks are transformed in batches of about _WELCH_BLOCK samples in all: the
    # Python overhead of one transform per segment made a small nperseg slow
    batch = max(1, _WELCH_BLOCK // width)
    # with pad >= n - nperseg every chunk is the whole signal: read and transformed once
    # (it was once per segment, quadratic in the length), the same values each time
    whole: tuple[np.ndarray, np.ndarray] | None = None
    k = 0
    while k < len(starts):
        start = starts[k]
        first, last = start - pad, start + nperseg + pad
        if first < 0 or last > n:  # an end chunk, shorter: on its own
            group = [start]
        else:
            stop = min(len(starts), k + batch)
            while stop > k + 1 and starts[stop - 1] + nperseg + pad > n:
                stop -= 1
            group = list(starts[k:stop])
        k += len(group)
        is_whole = len(group) == 1 and group[0] - pad <= 0 and group[0] + nperseg + pad >= n
        if is_whole and whole is not None:
            _accumulate(acc, whole, group[0], nperseg, squared, detrend, win, nfft)
            continue
        frames = np.empty((len(group), min(n, group[0] + nperseg + pad)
                           - max(0, group[0] - pad)))
        for row, g in zip(frames, group, strict=True):  # one padded segment read at a time
            a, b = max(0, g - pad), min(n, g + nperseg + pad)
            chunk = np.asarray(src[a:b])
            if chunk.shape != (b - a,):
                raise invalid("x", "1-D sliceable objects whose x[a:b] returns b - a samples",
                              f"a slice of shape {chunk.shape}")
            if chunk.dtype.kind not in "fiub":  # the cast dropped imaginary parts (a
                # ComplexWarning only), read text as numbers and None as NaN
                raise invalid("x", "1-D sliceable objects of real numbers",
                              f"a slice of dtype {chunk.dtype} (samples {a} to {b})")
            row[:] = chunk
        finite = np.isfinite(frames).all(axis=-1)
        with np.errstate(invalid="ignore"):
            peaks = np.where(finite, np.abs(np.where(np.isfinite(frames), frames, 0.0)
                                            ).max(axis=-1), 0.0)
        extreme = (peaks != 0.0) & ((peaks < _WELCH_RANGE[0]) | (peaks > _WELCH_RANGE[1]))
        bad = ~finite | extreme
        if bad.any():  # named by the first segment's chunk, as read one by one
            i = int(np.argmax(bad))
            ga, gb = max(0, group[i] - pad), min(n, group[i] + nperseg + pad)
            if not finite[i]:
                raise invalid("x", "signals of finite samples",
                              f"NaN or Inf in samples {ga} to {gb}")
            raise invalid("x", "signals whose samples stay within 1e-60 and 1e60 in "
                          "magnitude (the power average of a squared envelope holds "
                          "their 4th power)",
                          f"a peak of {peaks[i]:.3g} in samples {ga} to {gb}")
        xb, h = _band_and_hilbert(frames, fs, lohi, order, gains)
        if is_whole:
            whole = (xb, h)
        _accumulate(acc, (xb, h), group[0] - max(0, group[0] - pad), nperseg, squared,
                    detrend, win, nfft)
    count = len(starts)
    amp = np.sqrt(acc / count)
    logger.debug("Welch envelope spectrum: %d segments of %d samples", count, nperseg)
    return Spectrum(rfft_freqs(nfft, fs), amp, "squared_envelope" if squared else "envelope",
                    fs, nfft, count)
