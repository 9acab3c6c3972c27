"""The indicators trended per recording: acceleration RMS, velocity RMS, kurtosis, ...

Velocity RMS is the quantity of ISO 20816-1 (broadband RMS of the vibration
velocity on a non-rotating part, 10-1000 Hz for machines running at 600 to
12 000 rpm); it is obtained from the acceleration by integration in the
frequency domain, which needs no integration constant and no drift filter.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import dsp
from .._validation import as_signal, check_fs, check_positive, invalid
from ..dsp._common import even_exponent

__all__ = ["INDICATOR_UNITS", "ISO_BAND_HZ", "TREND_INDICATORS", "trend_indicators",
           "velocity_rms"]

ISO_BAND_HZ = (10.0, 1000.0)
"""Frequency band of the ISO 20816-1 velocity RMS [Hz]."""

TREND_INDICATORS = ("acceleration_rms", "velocity_rms", "kurtosis", "crest_factor", "sr")
"""Names of the indicators of :func:`trend_indicators`, in display order."""

INDICATOR_UNITS = {"acceleration_rms": "m/s^2", "velocity_rms": "m/s", "kurtosis": "1",
                   "crest_factor": "1", "sr": "m/s^2"}
"""SI unit of each indicator (``'1'`` for a ratio)."""

_MIN_BINS_BELOW_BAND = 4  # the Hann main lobe spans +-2 bins: keep it inside the band


def _check_band(band: Any, fs: float) -> tuple[float, float]:
    try:
        lo, hi = (float(b) for b in band)
    except (TypeError, ValueError):
        raise invalid("band", "pairs (low, high) of frequencies in Hz", band) from None
    check_positive("band", lo)
    check_positive("band", hi)
    if not lo < hi <= fs / 2:
        raise invalid("band", f"pairs 0 < low < high <= fs/2 = {fs / 2:g} Hz", band)
    return lo, hi


def velocity_rms(x: ArrayLike, fs: float, *, band: Any = ISO_BAND_HZ,
                 axis: int = -1) -> float | NDArray[np.float64]:
    r"""RMS of the velocity in a band, from an acceleration signal.

    Parameters
    ----------
    x : array_like
        Acceleration [m/s^2]; samples along ``axis``.
    fs : float
        Sample rate [Hz].
    band : (float, float), optional
        Band [Hz]; default the ISO 20816-1 band 10-1000 Hz.
    axis : int, optional

    Returns
    -------
    float or ndarray
        Velocity RMS [m/s], one per signal.

    Raises
    ------
    InvalidParameterError
        A bad band, a sample rate below 2 kHz without a band (the ISO band does
        not fit), or a signal too short to resolve the band's lower edge (it
        must last at least ``4 / band[0]`` seconds).

    Notes
    -----
    With the one-sided amplitude spectrum ``A_k`` of the Hann-windowed,
    mean-removed signal, a line of amplitude ``A`` at ``f`` has the velocity
    amplitude ``A / (2 pi f)``, so

    .. math:: v_{rms}^2 = \frac{1}{2\,\mathrm{ENBW}} \sum_{f_k \in band}
              \left(\frac{A_k}{2 \pi f_k}\right)^2

    where ENBW (1.5 bins for Hann) corrects the window's spread of each line
    over neighbouring bins, so that the sum is the power (Parseval).

    Examples
    --------
    A sinusoid of 1 m/s^2 at 100 Hz is a velocity of amplitude 1/(2 pi 100) m/s:

    >>> import numpy as np
    >>> fs = 10_000.0
    >>> x = np.sin(2 * np.pi * 100.0 * np.arange(20_000) / fs)
    >>> v = velocity_rms(x, fs)
    >>> print(f"{v * 1e3:.4f} mm/s, expected {1e3 / (2 * np.pi * 100 * np.sqrt(2)):.4f}")
    1.1254 mm/s, expected 1.1254
    """
    fs = check_fs(fs)
    if band is ISO_BAND_HZ and fs / 2 < ISO_BAND_HZ[1]:
        # the caller gave no band: the rate is what does not fit, not the band
        raise invalid("fs", f"sample rates of at least {2 * ISO_BAND_HZ[1]:g} Hz for the "
                      f"ISO band {ISO_BAND_HZ[0]:g}-{ISO_BAND_HZ[1]:g} Hz (or give a band)", fs)
    lo, hi = _check_band(band, fs)
    arr = as_signal(x, "x", min_samples=2)
    arr = np.moveaxis(arr, axis, -1)
    n = arr.shape[-1]
    if n / fs < _MIN_BINS_BELOW_BAND / lo:
        raise invalid("x", f"signals of at least {_MIN_BINS_BELOW_BAND / lo:g} s "
                      f"(to resolve {lo:g} Hz)", f"a signal of {n / fs:g} s")
    # computed on each signal scaled by a power of two (exact) to a peak below 1, so that
    # squared amplitudes of 1e200 m/s^2 do not overflow, nor those of 1e-300 underflow
    exponent = even_exponent(np.max(np.abs(arr), axis=-1))
    spectrum = dsp.amplitude_spectrum(np.ldexp(arr, -exponent[..., None]), fs,
                                      window="hann", detrend=True)
    freqs = np.asarray(spectrum.freqs)
    keep = (freqs >= lo) & (freqs <= hi)
    velocity = np.asarray(spectrum.amplitude)[..., keep] / (2.0 * np.pi * freqs[keep])
    window = np.hanning(n + 1)[:n]  # the periodic Hann window of amplitude_spectrum
    enbw = n * float(np.sum(window ** 2)) / float(np.sum(window)) ** 2
    out = np.sqrt(np.sum(velocity ** 2, axis=-1) / (2.0 * enbw))
    with np.errstate(over="ignore"):  # inf only where the true value exceeds float64
        out = np.ldexp(out, exponent)
    return float(out) if out.ndim == 0 else out


def trend_indicators(x: ArrayLike, fs: float) -> dict[str, float]:
    """Return the trended indicators of one acceleration channel.

    Parameters
    ----------
    x : array_like, shape (n_samples,)
        Acceleration [m/s^2].
    fs : float
        Sample rate [Hz].

    Returns
    -------
    dict
        ``acceleration_rms`` [m/s^2] and ``velocity_rms`` [m/s, ISO band] of
        the mean-removed signal, ``kurtosis`` (3 for Gaussian noise),
        ``crest_factor`` and ``sr``, the square-root amplitude [m/s^2].
        ``velocity_rms`` is NaN when the signal is shorter than 0.4 s or
        sampled at 2 kHz or less (the ISO band does not fit).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.random.default_rng(0).normal(size=20_000)
    >>> ind = trend_indicators(x, 10_000.0)
    >>> print(f"{ind['acceleration_rms']:.2f} {ind['kurtosis']:.1f}")
    1.00 3.0
    """
    arr = as_signal(x, "x", min_samples=2)
    if arr.ndim != 1:
        raise invalid("x", "1-D signals", f"an array of shape {arr.shape}")
    fs = check_fs(fs)
    # the mean is removed from the signal scaled by a power of two (exact) to a peak below
    # 1: the mean of samples near 1e308 would overflow; the amplitudes are scaled back
    exponent = int(even_exponent(np.max(np.abs(arr))))
    centred = np.ldexp(arr, -exponent)
    centred = centred - centred.mean()
    lo = ISO_BAND_HZ[0]
    speed = (velocity_rms(centred, fs) if arr.size / fs >= _MIN_BINS_BELOW_BAND / lo
             and fs / 2 > ISO_BAND_HZ[1] else math.nan)
    with np.errstate(over="ignore"):  # inf only where the true value exceeds float64
        return {
            "acceleration_rms": float(np.ldexp(dsp.rms(centred), exponent)),
            "velocity_rms": float(np.ldexp(speed, exponent)),
            "kurtosis": float(dsp.kurtosis(centred)),
            "crest_factor": float(dsp.crest_factor(centred)),
            "sr": float(np.ldexp(dsp.sqrt_amplitude(centred), exponent)),
        }
