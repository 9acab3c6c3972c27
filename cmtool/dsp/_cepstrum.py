"""Cepstrum pre-whitening (Borghesani et al. 2013)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import fft as _fft

from ._common import scaled, signal_along, summable

__all__ = ["cepstrum_prewhiten"]


def cepstrum_prewhiten(x: ArrayLike, *, axis: int = -1) -> NDArray[np.float64]:
    """Cepstrum pre-whitening ``ifft(X / |X|)``: unit magnitude, phase kept.

    Setting the real cepstrum to zero everywhere except at quefrency 0 is the same,
    up to a constant gain, as dividing the spectrum by its magnitude. Discrete
    components (shaft and gear harmonics) lose their dominance because every bin gets
    the same magnitude, while the impulses of a bearing fault survive because they
    live in the phase: aligned phases across a wide band still add up to an impulse.

    Parameters
    ----------
    x : array_like
        Real signal; samples along ``axis``.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    ndarray
        Whitened signal, same shape as ``x``, with unit-magnitude spectrum (bins of
        exactly zero magnitude stay zero). Its scale is arbitrary (RMS ``~1/sqrt(n)``);
        follow it with :func:`envelope_spectrum` or :func:`fast_kurtogram`.

    References
    ----------
    P. Borghesani, P. Pennacchi, R. B. Randall, N. Sawalhi, R. Ricci, "Application of
    cepstrum pre-whitening for the diagnosis of bearing faults under variable speed
    conditions", Mechanical Systems and Signal Processing 36 (2013) 370-384.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import amplitude_spectrum, cepstrum_prewhiten
    >>> t = np.arange(4096) / 4096.0
    >>> x = 10 * np.sin(2 * np.pi * 64 * t) + np.random.default_rng(0).standard_normal(4096)
    >>> a = amplitude_spectrum(cepstrum_prewhiten(x), 4096.0, window="boxcar").amplitude
    >>> print(f"{a[64] / np.median(a[1:-1]):.1f}")
    1.0
    """
    arr, ax = signal_along(x, axis)
    n = arr.shape[ax]
    # X / |X| is scale-free: scale a subnormal signal, whose |X| underflows, exactly
    moved, _ = scaled(np.moveaxis(arr, ax, -1), summable)
    arr = np.moveaxis(moved, -1, ax)
    spec = _fft.rfft(arr, axis=ax)
    mag = np.abs(spec)
    spec = np.divide(spec, mag, out=np.zeros_like(spec), where=mag > 0)
    return _fft.irfft(spec, n, axis=ax)
