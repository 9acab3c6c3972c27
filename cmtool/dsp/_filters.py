"""Zero-phase Butterworth band-pass filtering (time domain) and its frequency response."""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import signal as _signal

from .._validation import check_fs, check_int, invalid, real_array
from ._common import check_band, signal_along

__all__ = ["bandpass", "zero_phase_gain"]


# Largest difference allowed between the designed filter's |H|^2 and its closed form at the
# band's edges and centre. Measured: within 6.3e-8 for orders 1-100 on 160 bands (lower edge
# 1e-4 to 0.3 of Nyquist, 1-90 % of Nyquist wide); where float64 cannot hold the poles (at
# fs = 10 kHz order 100 on 4000-4900 Hz or 1-4999 Hz, order 1000 on 500-2000 Hz; fs = 1e12 Hz
# for 10-40 Hz) scipy fails or the response is NaN or off by 1.
_DESIGN_TOLERANCE = 1e-6


def _design(fs: float, band: tuple[float | None, float | None], order: int) -> np.ndarray:
    """Second-order sections of the Butterworth filter, checked against its closed form.

    A high order on a band that is a small fraction of ``fs`` puts the poles within
    float64's reach of the unit circle: scipy then fails in linear algebra or returns
    sections that are not the filter asked for.
    """
    low, high = band
    if low is None:
        edges, btype, probe = high, "lowpass", [0.0, high]
    elif high is None:
        edges, btype, probe = low, "highpass", [low, fs / 2]
    else:
        edges, btype, probe = (low, high), "bandpass", [low, math.sqrt(low * high), high]
    sos = None
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            sos = _signal.butter(order, edges, btype=btype, fs=fs, output="sos")
            _, h = _signal.sosfreqz(sos, worN=probe, fs=fs)
            exact = _gain(np.asarray(probe), fs, band, order)
            accurate = bool(np.all(np.abs(np.abs(h) ** 2 - exact) <= _DESIGN_TOLERANCE))
        except (ArithmeticError, ValueError, np.linalg.LinAlgError):
            accurate = False
    if not accurate:
        shown = "-".join("..." if e is None else f"{e:g}" for e in band)
        raise invalid("order", f"orders whose Butterworth filter float64 can compute for the "
                      f"band {shown} Hz at fs = {fs:g} Hz (lower the order, widen the band or "
                      "lower the sample rate; envelope() applies this gain exactly)", order)
    return sos


def bandpass(x: ArrayLike, fs: float, band: Any, *, order: int = 4,
             axis: int = -1) -> NDArray[np.float64]:
    """Zero-phase Butterworth band-pass (forward-backward, second-order sections).

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    fs : float
        Sample rate in Hz.
    band : (float or None, float or None)
        Pass band ``(low, high)`` in Hz with ``0 < low < high < fs/2``; ``(None, high)``
        is a low-pass and ``(low, None)`` a high-pass filter.
    order : int, optional
        Order of the Butterworth prototype (default 4); the band-pass has ``2 * order``
        poles and, run forward and backward, the squared magnitude response with no
        phase shift.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    ndarray
        Filtered signal, same shape as ``x``.

    Notes
    -----
    Uses :func:`scipy.signal.sosfiltfilt` with its default odd extension at the ends.
    Its gain is :func:`zero_phase_gain`, the response that :func:`envelope` and
    :func:`envelope_spectrum` apply in the frequency domain.

    An order whose sections float64 cannot compute for the band (scipy fails, or
    their response departs from the closed form) is refused. High orders on a
    band that is a small part of ``fs`` also lose accuracy in the recursion, and
    their response takes far longer to settle than the ``3 (2 sections + 1)``
    samples of odd extension at each end: a unit 20 Hz sine through 10-40 Hz at
    10 kHz departs from its gain times the input, in the middle 80 % of a 100 s
    signal, by 7e-12 at order 16, 2e-5 at order 64 and 0.19 at order 100, and of
    a 1 s signal by 0.42, 1.1 and 5500. The frequency-domain gain of
    :func:`envelope` has no such limit.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import bandpass, rms
    >>> fs = 10_000.0
    >>> t = np.arange(10_000) / fs
    >>> x = np.sin(2 * np.pi * 50 * t) + np.sin(2 * np.pi * 2000 * t)
    >>> y = bandpass(x, fs, (1000.0, 3000.0))
    >>> print(f"{rms(y[1000:-1000]) * np.sqrt(2):.3f}")
    1.000
    """
    fs = check_fs(fs)
    lohi = check_band(band, fs)
    order = check_int("order", order, minimum=1)
    arr, ax = signal_along(x, axis)
    sos = _design(fs, lohi, order)
    # sosfiltfilt's default padlen, checked here so that a short signal gets our message
    padlen = 3 * (2 * len(sos) + 1 - min((sos[:, 2] == 0).sum(), (sos[:, 5] == 0).sum()))
    if arr.shape[ax] <= padlen:
        raise invalid("x", f"signals longer than {padlen} samples for a filter of order "
                      f"{order}", f"a signal of {arr.shape[ax]} samples")
    return _signal.sosfiltfilt(sos, arr, axis=ax)


def zero_phase_gain(freqs: ArrayLike, fs: float, band: Any, *,
                    order: int = 4) -> NDArray[np.float64]:
    """Gain ``|H(f)|**2`` of :func:`bandpass` (forward-backward Butterworth) at ``freqs``.

    Closed form of the bilinear-transform Butterworth design with pre-warped edges:
    ``1 / (1 + p**(2 order))`` with ``p = (W**2 - Wl Wh) / (W (Wh - Wl))`` and
    ``W = tan(pi f / fs)`` (low-pass: ``p = W / Wh``, high-pass: ``p = Wl / W``).

    Parameters
    ----------
    freqs : array_like
        Finite frequencies in Hz, in ``[0, fs/2]`` (values outside are clipped to it).
    fs : float
        Sample rate in Hz.
    band : (float or None, float or None)
        Pass band as for :func:`bandpass`.
    order : int, optional
        Butterworth order (default 4).

    Returns
    -------
    ndarray
        Gain between 0 and 1, same shape as ``freqs``.

    Examples
    --------
    >>> from cmtool.dsp import zero_phase_gain
    >>> print(f"{float(zero_phase_gain(1000.0, 8000.0, (1000.0, 2000.0))):.2f}")  # -6 dB edge
    0.50
    """
    fs = check_fs(fs)
    low, high = check_band(band, fs)
    order = check_int("order", order, minimum=1)
    # NaN was clipped to NaN and its gain set to 0; complex and text failed in the cast
    f = real_array("freqs", freqs, "finite real frequencies in Hz (clipped to [0, fs/2])")
    return _gain(f, fs, (low, high), order)


def _gain(f: np.ndarray, fs: float, band: tuple[float | None, float | None],
          order: int) -> np.ndarray:
    low, high = band
    w = np.tan(np.pi * np.clip(f, 0.0, fs / 2) / fs)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if low is not None and high is not None:
            wl, wh = np.tan(np.pi * low / fs), np.tan(np.pi * high / fs)
            p = (w * w - wl * wh) / (w * (wh - wl))
        elif high is not None:
            p = w / np.tan(np.pi * high / fs)
        else:
            p = np.tan(np.pi * low / fs) / w
        gain = 1.0 / (1.0 + np.abs(p) ** (2 * order))
    return np.where(np.isfinite(gain), gain, 0.0)
