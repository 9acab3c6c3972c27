"""Spectral kurtosis: Antoni's fast kurtogram and the STFT estimator."""

from __future__ import annotations

import logging
import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import fft as _fft

from .._numba import cached_njit
from .._validation import check_fs, check_int, invalid, shown
from ._common import (
    as_1d_signal,
    check_segments,
    get_window,
    rfft_freqs,
    scaled,
    summable,
    wrap_margin,
)
from ._results import Band, Kurtogram

__all__ = ["fast_kurtogram", "kurtogram_levels", "spectral_kurtosis"]

logger = logging.getLogger(__name__)

_TRANSITION = 0.125  # half width of each band's transition, as a fraction of the bandwidth


MAX_NLEVEL = 57
"""Deepest level of :func:`kurtogram_levels`: the ``nlevel <= log2(n) - 5`` of
:func:`fast_kurtogram` (bands of at least 32 bins; narrower ones, down to less than one
bin, are meaningless) for the longest signal an array can hold, under 2**63 samples."""


def kurtogram_levels(nlevel: int) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Levels of the 1/3-binary tree and their number of bands.

    Rows are ``0, 1, 1 + log2(3) - 1, 2, ..., nlevel``: level ``k`` has ``2**k``
    bands, level ``k + log2(3) - 1`` (``k = 1 .. nlevel - 1``) has ``3 * 2**(k - 1)``.

    Parameters
    ----------
    nlevel : int
        Deepest binary level, from 1 to :data:`MAX_NLEVEL` (57: the deepest that
        :func:`fast_kurtogram` allows for any signal, ``log2(n) - 5``).

    Returns
    -------
    levels : ndarray of float
    n_bands : ndarray of int

    Examples
    --------
    >>> from cmtool.dsp import kurtogram_levels
    >>> levels, n_bands = kurtogram_levels(2)
    >>> print([round(float(v), 2) for v in levels], n_bands.tolist())
    [0.0, 1.0, 1.58, 2.0] [1, 2, 3, 4]
    """
    nlevel = check_int("nlevel", nlevel, minimum=1)
    if nlevel > MAX_NLEVEL:
        raise invalid("nlevel", f"integers from 1 to {MAX_NLEVEL} (log2(n) - 5 for a signal "
                      "of n < 2**63 samples, as fast_kurtogram allows)", shown(nlevel))
    levels = [0.0]
    n_bands = [1]
    for k in range(1, nlevel + 1):
        levels.append(float(k))
        n_bands.append(2 ** k)
        if k < nlevel:
            levels.append(k + math.log2(3) - 1)
            n_bands.append(3 * 2 ** (k - 1))
    return np.array(levels), np.array(n_bands, dtype=np.int64)


@cached_njit(nogil=True)
def _gather(spec, starts, gain, out):  # pragma: no cover - compiled
    """``out[i, j] = spec[starts[i] + j] * gain[j]``: each band's weighted bins."""
    for i in range(starts.shape[0]):
        s = starts[i]
        for j in range(gain.shape[0]):
            out[i, j] = spec[s + j] * gain[j]


@cached_njit(nogil=True)
def _envelope_kurtosis(c, edge, out):  # pragma: no cover - compiled
    """``E|c|^4 / (E|c|^2)^2 - 2`` per row over columns ``edge .. -edge`` (float64 sums)."""
    rows = c.shape[0]
    m = c.shape[1] - 2 * edge
    for i in range(rows):
        s2 = 0.0
        s4 = 0.0
        for j in range(edge, edge + m):
            re = np.float64(c[i, j].real)
            im = np.float64(c[i, j].imag)
            p = re * re + im * im
            s2 += p
            s4 += p * p
        out[i] = (s4 / m) / (s2 / m) ** 2 - 2.0 if s2 > 0 else 0.0


def _band_layout(n: int, n_bands: int, margin: int) -> tuple[np.ndarray, np.ndarray]:
    """First padded-spectrum bin of each of ``n_bands`` equal bands of [0, fs/2], and the gain.

    Each band keeps its bins plus a raised-cosine transition of ``_TRANSITION`` times
    the bandwidth on each side (a power-complementary filter bank); ``gain`` (float32)
    has the inverse-FFT length of one band, and the spectrum is padded by ``margin``
    bins at the start.
    """
    bins_per_band = (n / 2) / n_bands
    half = _TRANSITION * bins_per_band
    m = _fft.next_fast_len(int(math.ceil(bins_per_band + 2 * half)) + 1)
    starts = np.rint(np.arange(n_bands) * bins_per_band - half).astype(np.int64) + margin
    rel = np.arange(m) - half  # bin position relative to the band's lower edge
    up = np.clip((rel + half) / (2 * half), 0.0, 1.0)
    down = np.clip((bins_per_band + half - rel) / (2 * half), 0.0, 1.0)
    return starts, np.sin(0.5 * np.pi * np.minimum(up, down)).astype(np.float32)


def _band_kurtosis(spec: np.ndarray, starts: np.ndarray, gain: np.ndarray,
                   edge: int) -> np.ndarray:
    """Kurtosis ``E|c|^4 / (E|c|^2)^2 - 2`` of the complex envelope of each band.

    ``spec`` is the padded one-sided spectrum (complex64); each band's weighted bins
    are inverse transformed at the reduced rate; ``edge`` samples at each end, which
    ring from the signal's wrap-around, are left out.
    """
    sub = np.empty((starts.size, gain.size), dtype=np.complex64)
    _gather(spec, starts, gain, sub)
    c = _fft.ifft(sub, axis=-1, overwrite_x=True)
    out = np.empty(starts.size)
    _envelope_kurtosis(c, edge, out)
    return out


def _centred(arr: np.ndarray) -> np.ndarray:
    """Return ``arr`` less its mean, divided by its peak.

    Kurtosis has no scale, and fourth powers of very small or very large samples would
    underflow or overflow.
    """
    # the mean of samples near 1e308 overflows (of float32 ones near 1e38 too): scale
    arr, _ = scaled(arr, summable)  # exactly first (kurtosis has no scale)
    centred = arr - arr.mean()
    peak = float(np.max(np.abs(centred)))
    return centred / peak if peak > 0 else centred


def fast_kurtogram(x: ArrayLike, fs: float, *, nlevel: int = 7) -> Kurtogram:
    """Antoni's fast kurtogram: spectral kurtosis over a 1/3-binary tree of bands.

    Each level splits ``[0, fs/2]`` into equal bands (``2**k`` at level ``k``,
    ``3 * 2**(k-1)`` at the intermediate level ``k + 0.585``); for each band the
    kurtosis of its complex envelope ``c`` is ``E|c|^4 / (E|c|^2)^2 - 2`` (0 for
    Gaussian noise, large for a band where repetitive impacts dominate).

    Parameters
    ----------
    x : array_like, shape (n,)
        1-D signal.
    fs : float
        Sample rate in Hz.
    nlevel : int, optional
        Deepest binary level (default 7: bands of ``fs / 256``); at most
        ``log2(n) - 5``.

    Returns
    -------
    Kurtogram
        ``kurtosis`` has ``2 * nlevel`` rows and ``3 * 2**nlevel`` columns;
        ``best_band`` is the band of largest kurtosis.

    Notes
    -----
    The band partition, the level labels and the kurtosis estimator are those of
    Antoni (2007). The band signals are computed with a frequency-domain filter bank
    rather than the tree of short quasi-analytic FIR filters: one real FFT of the
    whole signal, then for each level one batched inverse FFT of every band's bins
    weighted by a flat-top, raised-cosine-edged gain (transitions of 1/8 of the
    bandwidth on each side). This equals band-pass filtering with those gains and
    decimation to a rate just above the bandwidth; it costs O(n log n) per level and
    gives sharper band edges than the 16-tap filters of the original code. The signal
    is treated as periodic, so the jump from its last sample to its first rings at both
    ends of every band signal; those ends (:data:`~cmtool.dsp._common.WRAP_RINGING` over
    the width of the band's transitions) are left out of its kurtosis, which they would
    otherwise dominate in a quiet band. The band signals are computed in single precision (the
    kurtosis sums in double), which changes the kurtosis by less than 1e-5.

    References
    ----------
    J. Antoni, "Fast computation of the kurtogram for the detection of transient
    faults", Mechanical Systems and Signal Processing 21 (2007) 108-124.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import fast_kurtogram
    >>> fs = 20_000.0
    >>> rng = np.random.default_rng(0)
    >>> t = np.arange(2000) / fs
    >>> burst = np.exp(-800 * t) * np.sin(2 * np.pi * 6000 * t)
    >>> x = np.zeros(2 ** 16)
    >>> for start in range(0, x.size - 2000, 170):
    ...     x[start:start + 2000] += burst
    >>> x += 0.5 * rng.standard_normal(x.size)
    >>> kg = fast_kurtogram(x, fs, nlevel=5)
    >>> print(bool(abs(kg.best_band.center - 6000) < kg.best_band.bandwidth))
    True
    """
    fs = check_fs(fs)
    arr = as_1d_signal(x)
    n = arr.shape[0]
    nlevel = check_int("nlevel", nlevel, minimum=1)
    max_level = int(math.floor(math.log2(n))) - 5 if n >= 64 else 0
    if nlevel > max_level:
        raise invalid("nlevel", f"integers in [1, {max_level}] for a signal of {n} samples"
                      if max_level >= 1 else "integers >= 1 with signals of at least 64 samples",
                      shown(nlevel))
    levels, n_bands = kurtogram_levels(nlevel)
    spec = _fft.rfft(_centred(arr))
    margin = int(math.ceil(_TRANSITION * n / 2)) + 2  # room for the first band's transition
    layouts = [_band_layout(n, int(nb), margin) for nb in n_bands]
    # zeros after the spectrum up to the end of the last band's inverse-FFT length
    padded = np.zeros(max(starts[-1] + gain.size for starts, gain in layouts),
                      dtype=np.complex64)
    padded[margin:margin + spec.size] = spec
    ncols = 3 * 2 ** nlevel
    kurt = np.empty((levels.size, ncols))
    best = (-np.inf, 0, 0)
    for row, (nb, (starts, gain)) in enumerate(zip(n_bands, layouts, strict=True)):
        transition = 2 * _TRANSITION * fs / 2 / nb  # Hz: one edge, from -half to +half
        values = _band_kurtosis(padded, starts, gain, wrap_margin(transition, gain.size, n / fs))
        kurt[row] = np.repeat(values, ncols // nb)
        i = int(np.argmax(values))
        if values[i] > best[0]:
            best = (float(values[i]), row, i)
    value, row, i = best
    bandwidth = fs / 2 / n_bands[row]
    band = Band(center=float((i + 0.5) * bandwidth), bandwidth=float(bandwidth),
                level=float(levels[row]), kurtosis=value)
    freqs = (np.arange(ncols) + 0.5) * (fs / 2 / ncols)
    logger.debug("fast kurtogram: best band %.1f Hz +- %.1f Hz at level %.3g, kurtosis %.3g",
                 band.center, band.bandwidth / 2, band.level, band.kurtosis)
    return Kurtogram(levels=levels, freqs=freqs, kurtosis=kurt, best_band=band, fs=fs)


def spectral_kurtosis(x: ArrayLike, fs: float, *, nperseg: int, noverlap: int | None = None,
                      window: Any = "hann") -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Spectral kurtosis from the short-time Fourier transform.

    ``SK(f) = <|X(t, f)|^4> / <|X(t, f)|^2>^2 - 2``, averaged over the frames ``t``
    (Antoni 2006): 0 for stationary Gaussian noise, positive in bands of transients.

    Parameters
    ----------
    x : array_like, shape (n,)
        1-D signal.
    fs : float
        Sample rate in Hz.
    nperseg : int
        Frame length in samples (frequency resolution ``fs / nperseg``); short frames
        (about the length of one impact response) resolve the impacts.
    noverlap : int, optional
        Overlap between frames (default ``3 * nperseg // 4``).
    window : str, tuple or array_like, optional
        Frame window (default ``'hann'``).

    Returns
    -------
    freqs : ndarray
        Frequencies in Hz, ``k * fs / nperseg``.
    sk : ndarray
        Spectral kurtosis per frequency. The DC and Nyquist bins are real, so
        Gaussian noise gives 1 there (``3 - 2``) instead of 0.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import spectral_kurtosis
    >>> x = np.random.default_rng(0).standard_normal(200_000)
    >>> f, sk = spectral_kurtosis(x, 1000.0, nperseg=64)
    >>> print(bool(abs(np.median(sk[2:-2])) < 0.05))
    True
    """
    fs = check_fs(fs)
    arr = as_1d_signal(x)
    n = arr.shape[0]
    nperseg, noverlap = check_segments(nperseg, noverlap, n, minimum=4, default_overlap=0.75)
    win = get_window(window, nperseg)
    step = nperseg - noverlap
    frames = np.lib.stride_tricks.sliding_window_view(_centred(arr), nperseg)[::step]
    s2 = np.zeros(nperseg // 2 + 1)
    s4 = np.zeros(nperseg // 2 + 1)
    block = max(1, (1 << 20) // nperseg)
    for i in range(0, frames.shape[0], block):
        spec = _fft.rfft(frames[i:i + block] * win, axis=-1)
        p = spec.real ** 2 + spec.imag ** 2
        s2 += p.sum(axis=0)
        s4 += (p * p).sum(axis=0)
    count = frames.shape[0]
    power2 = (s2 / count) ** 2  # zero, or underflowing to zero, where a bin has no power
    sk = np.where(power2 > 0, (s4 / count) / np.where(power2 > 0, power2, 1.0) - 2.0, 0.0)
    return rfft_freqs(nperseg, fs), sk
