"""Analytic signal and (squared) envelope, optionally of a band-passed signal."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import fft as _fft

from .._validation import check_fs, check_int, invalid
from ._common import (
    check_band,
    check_bool,
    scaled,
    signal_along,
    squarable,
    summable,
    unscale,
)
from ._filters import _gain

__all__ = ["analytic_signal", "envelope"]


def _band_and_hilbert(x: np.ndarray, fs: float | None, band: tuple | None, order: int,
                      gains: dict[int, np.ndarray] | None = None
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Band-passed signal and its Hilbert transform, samples on the last axis.

    One real FFT of the signal zero-padded to a fast length; the band-pass is the
    zero-phase Butterworth gain applied to the spectrum, the Hilbert transform the
    ``-j sign(f)`` multiplier with the DC and Nyquist bins set to zero. ``gains`` is
    an optional per-call cache of the gain by FFT length (for repeated segments).
    """
    n = x.shape[-1]
    m = _fft.next_fast_len(n, real=True)
    spec = _fft.rfft(x, m, axis=-1)
    if band is not None:
        gain = None if gains is None else gains.get(m)
        if gain is None:
            gain = _gain(np.arange(spec.shape[-1]) * (fs / m), fs, band, order)
            if gains is not None:
                gains[m] = gain
        spec *= gain
        xb = _fft.irfft(spec, m, axis=-1)[..., :n]
    else:
        xb = x
    spec *= -1j
    spec[..., 0] = 0.0
    if m % 2 == 0:
        spec[..., -1] = 0.0
    h = _fft.irfft(spec, m, axis=-1)[..., :n]
    return xb, h


def _magnitude(xb: np.ndarray, h: np.ndarray, squared: bool) -> np.ndarray:
    """Squared envelope ``xb**2 + h**2`` of a signal and its Hilbert transform, or its root."""
    out = xb * xb
    out += h * h
    if not squared:
        np.sqrt(out, out=out)
    return out


def _check_fs_band(fs: Any, band: Any, order: Any) -> tuple[float | None, tuple | None, int]:
    """Validate ``order`` and ``band``; ``fs`` may be None only without a band."""
    order = check_int("order", order, minimum=1)
    if band is None:
        return (None if fs is None else check_fs(fs)), None, order
    if fs is None:
        raise invalid("fs", "positive finite numbers when a band is given", fs)
    fs = check_fs(fs)
    return fs, check_band(band, fs), order


def analytic_signal(x: ArrayLike, *, axis: int = -1) -> NDArray[np.complex128]:
    """Analytic signal ``x + j H{x}`` (same as :func:`scipy.signal.hilbert`, fast length).

    Parameters
    ----------
    x : array_like
        Real signal; samples along ``axis``.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    ndarray of complex
        Same shape as ``x``.

    Notes
    -----
    The FFT runs on the signal zero-padded to the next fast length, so a signal of
    prime length costs no more than a power of two; the result differs from
    :func:`scipy.signal.hilbert` (no padding) only near the ends.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import analytic_signal
    >>> z = analytic_signal(np.cos(2 * np.pi * 5 * np.arange(1000) / 1000))
    >>> print(f"{np.abs(z[100:-100]).min():.3f}")
    1.000
    """
    arr, ax = signal_along(x, axis)
    # the FFT's sums of samples near 1e308 overflow: scale exactly (none for ordinary ones)
    moved, exponent = scaled(np.moveaxis(arr, ax, -1), summable)
    xb, h = _band_and_hilbert(moved, None, None, 1)
    z = xb + 1j * h
    if exponent is not None:
        z = (unscale(z.real, exponent, 1, "analytic signal")
             + 1j * unscale(z.imag, exponent, 1, "analytic signal"))
    return np.moveaxis(z, -1, ax)


def envelope(x: ArrayLike, fs: float | None = None, *, band: Any = None,
             squared: bool = False, order: int = 4, axis: int = -1) -> NDArray[np.float64]:
    """Envelope ``|x + j H{x}|`` (or its square) of the signal, band-passed first if asked.

    Parameters
    ----------
    x : array_like
        Real signal; samples along ``axis``.
    fs : float, optional
        Sample rate in Hz; required with ``band``.
    band : (float or None, float or None), optional
        Pass band in Hz applied before the Hilbert transform, as in :func:`bandpass`.
    squared : bool, optional
        Return the squared envelope ``x_b**2 + H{x_b}**2`` (default False).
    order : int, optional
        Butterworth order of the band-pass (default 4).
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    ndarray
        Same shape as ``x``; the envelope is never below ``|x_b|``.

    Notes
    -----
    The band-pass is applied in the frequency domain with the zero-phase gain of
    :func:`bandpass` (:func:`zero_phase_gain`), on the same FFT as the Hilbert
    transform; this treats the signal as periodic, so the first and last few
    filter-response lengths differ from ``envelope(bandpass(x, fs, band))``.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import envelope
    >>> fs = 10_000.0
    >>> t = np.arange(10_000) / fs
    >>> x = (1 + 0.5 * np.cos(2 * np.pi * 30 * t)) * np.cos(2 * np.pi * 2000 * t)
    >>> e = envelope(x, fs, band=(1500.0, 2500.0))
    >>> print(f"{e.max():.2f} {e.min():.2f}")
    1.50 0.50
    """
    fs, lohi, order = _check_fs_band(fs, band, order)
    squared = check_bool("squared", squared)
    arr, ax = signal_along(x, axis)
    # squares of 1e160 overflow, of 1e-170 underflow: scale exactly (none for ordinary ones)
    moved, exponent = scaled(np.moveaxis(arr, ax, -1), squarable)
    xb, h = _band_and_hilbert(moved, fs, lohi, order)
    env = unscale(_magnitude(xb, h, squared), exponent, 2 if squared else 1,
                  "squared envelope")
    return np.moveaxis(env, -1, ax)
