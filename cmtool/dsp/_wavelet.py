"""Wavelet shrinkage denoising (Donoho and Johnstone) with PyWavelets."""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
import pywt
from numpy.typing import ArrayLike, NDArray

from .._validation import check_int, check_option, invalid, shown
from ._common import scaled, signal_along, summable, unscale

__all__ = ["THRESHOLD_RULES", "noise_sigma", "wavelet_denoise"]

logger = logging.getLogger(__name__)

_MAD_TO_SIGMA = 0.6744897501960817  # median |N(0, 1)|
_MAX_DEFAULT_LEVEL = 8


def _universal(detail: np.ndarray, sigma: np.ndarray, n: int) -> np.ndarray:
    return sigma * np.sqrt(2.0 * np.log(n))


def _minimax(detail: np.ndarray, sigma: np.ndarray, n: int) -> np.ndarray:
    lam = 0.3936 + 0.1829 * np.log2(n) if n > 32 else 0.0
    return sigma * lam


def _sure(detail: np.ndarray, sigma: np.ndarray, n: int) -> np.ndarray:
    """Per-row SURE-minimising soft threshold (Donoho and Johnstone 1995), last axis."""
    m = detail.shape[-1]
    safe = np.where(sigma > 0, sigma, 1.0)
    w2 = np.sort((detail / safe) ** 2, axis=-1)
    k = np.arange(1, m + 1)
    cums = np.cumsum(w2, axis=-1)
    risk = (m - 2 * k + cums + (m - k) * w2) / m
    best = np.take_along_axis(w2, np.argmin(risk, axis=-1)[..., None], axis=-1)
    return np.where(sigma > 0, sigma * np.sqrt(best), 0.0)


_RULES: dict[str, Callable[[np.ndarray, np.ndarray, int], np.ndarray]] = {
    "universal": _universal,
    "sure": _sure,
    "minimax": _minimax,
}

THRESHOLD_RULES: Mapping[str, str] = MappingProxyType({
    "universal": "sigma * sqrt(2 ln N), one threshold for all levels (VisuShrink)",
    "sure": "per level, the threshold minimising Stein's unbiased risk estimate (SureShrink "
            "without the sparse-case fallback)",
    "minimax": "sigma * (0.3936 + 0.1829 log2 N) for N > 32, else 0 (the minimax "
               "approximation used by MATLAB's thselect)",
})
"""Names accepted by the ``threshold`` parameter of :func:`wavelet_denoise`."""


def noise_sigma(detail: ArrayLike, *, axis: int = -1) -> float | NDArray[np.float64]:
    """Robust noise level ``median(|d|) / 0.6745`` of finest-scale detail coefficients.

    Parameters
    ----------
    detail : array_like
        Detail coefficients; along ``axis``.
    axis : int, optional
        Axis of the coefficients.

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> import numpy as np, pywt
    >>> from cmtool.dsp import noise_sigma
    >>> x = 0.5 * np.random.default_rng(0).standard_normal(100_000)
    >>> print(f"{noise_sigma(pywt.wavedec(x, 'db8', level=1)[-1]):.2f}")
    0.50
    """
    arr, ax = signal_along(detail, axis, name="detail")
    out = np.median(np.abs(arr), axis=ax) / _MAD_TO_SIGMA
    return float(out) if np.ndim(out) == 0 else out


def _as_wavelet(wavelet: Any) -> pywt.Wavelet:
    if isinstance(wavelet, pywt.Wavelet):
        w = wavelet
    elif isinstance(wavelet, str) and wavelet in pywt.wavelist(kind="discrete"):
        w = pywt.Wavelet(wavelet)
    else:
        raise invalid("wavelet", "discrete wavelet names of pywt.wavelist(kind='discrete') "
                      "(e.g. 'db8', 'sym8', 'coif3') or pywt.Wavelet objects", wavelet)
    if not w.orthogonal:
        raise invalid("wavelet", "orthogonal wavelets (the noise estimate assumes one)",
                      w.name)
    return w


def wavelet_denoise(x: ArrayLike, *, wavelet: Any = "db8", level: int | None = None,
                    threshold: Literal["universal", "sure", "minimax"] = "universal",
                    mode: Literal["soft", "hard"] = "soft",
                    method: Literal["decimated", "stationary"] = "decimated",
                    axis: int = -1) -> NDArray[np.float64]:
    """Denoise by thresholding the detail coefficients of an orthogonal wavelet transform.

    The noise level ``sigma`` is estimated per signal from the finest detail
    coefficients (``median(|d1|) / 0.6745``, Donoho and Johnstone 1994), the detail
    coefficients of levels 1 to ``level`` are thresholded, the approximation is kept.

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    wavelet : str or pywt.Wavelet, optional
        Orthogonal wavelet (default ``'db8'``).
    level : int, optional
        Decomposition depth; default the largest useful level of
        :func:`pywt.dwt_max_level`, at most 8.
    threshold : {'universal', 'sure', 'minimax'}, optional
        Threshold rule, see :data:`THRESHOLD_RULES` (``N`` is the signal length).
    mode : {'soft', 'hard'}, optional
        Soft (shrink towards zero) or hard (keep or kill) thresholding.
    method : {'decimated', 'stationary'}, optional
        ``'decimated'``: :func:`pywt.wavedec` (periodization, O(N)).
        ``'stationary'``: translation-invariant :func:`pywt.swt` (the signal is
        symmetric-padded to a multiple of ``2**level``, O(N level)); it avoids the
        pseudo-Gibbs artefacts of the decimated transform and usually gains 1-3 dB.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    ndarray
        Denoised signal, same shape as ``x``: float32 for a float32 (or float16) signal
        within ``2**-96..2**96``, as pywt transforms it, whatever the rule and mode;
        else float64.

    References
    ----------
    D. L. Donoho, I. M. Johnstone, "Ideal spatial adaptation by wavelet shrinkage",
    Biometrika 81 (1994) 425-455; "Adapting to unknown smoothness via wavelet
    shrinkage", JASA 90 (1995) 1200-1224. R. R. Coifman, D. L. Donoho,
    "Translation-invariant de-noising" (1995).

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import wavelet_denoise
    >>> t = np.linspace(0, 1, 4096, endpoint=False)
    >>> clean = np.sin(2 * np.pi * 5 * t) * np.exp(-2 * t)
    >>> noisy = clean + 0.2 * np.random.default_rng(0).standard_normal(t.size)
    >>> den = wavelet_denoise(noisy)
    >>> print(bool(np.std(den - clean) < 0.5 * np.std(noisy - clean)))
    True
    """
    w = _as_wavelet(wavelet)
    check_option("threshold", threshold, _RULES)
    check_option("mode", mode, ("soft", "hard"))
    check_option("method", method, ("decimated", "stationary"))
    arr, ax = signal_along(x, axis, min_samples=2)
    moved = np.moveaxis(arr, ax, -1)
    n = moved.shape[-1]
    max_level = pywt.dwt_max_level(n, w.dec_len)
    if max_level < 1:  # one level needs n >= 2 (dec_len - 1): floor(log2(n / (dec_len - 1)))
        raise invalid("x", f"signals of at least {2 * (w.dec_len - 1)} samples for wavelet "
                      f"{w.name!r}", f"a signal of {n} samples")
    if level is None:
        level = min(max_level, _MAX_DEFAULT_LEVEL)
    else:
        level = check_int("level", level, minimum=1)
        if level > max_level:
            raise invalid("level", f"integers in [1, {max_level}] for {n} samples and "
                          f"wavelet {w.name!r}", shown(level))
    rule = _RULES[threshold]
    # the filters' sums of samples near 1e308 overflow: the shrinkage scales with the
    # signal, so scale it exactly
    moved, exponent = scaled(moved, summable)

    def shrink(coeffs: list[np.ndarray]) -> np.ndarray:
        """Threshold the details ``coeffs[1:]`` in place; return the noise sigma per row."""
        sigma = np.median(np.abs(coeffs[-1]), axis=-1, keepdims=True) / _MAD_TO_SIGMA
        coeffs[1:] = [_threshold(d, rule(d, sigma, n), mode) for d in coeffs[1:]]
        return sigma

    if method == "decimated":
        if moved.ndim == 1 and not moved.flags.writeable:
            # pywt's 1-D transform takes a writeable buffer (a typed memoryview) and copies
            # only a non-contiguous one itself: a read-only signal (Recording.data) would
            # fail with "buffer source array is read-only". One copy, of the same values.
            moved = moved.copy()
        coeffs = pywt.wavedec(moved, w, mode="periodization", level=level, axis=-1)
        sigma = shrink(coeffs)
        y = pywt.waverec(coeffs, w, mode="periodization", axis=-1)[..., :n]
    else:
        block = 2 ** level
        total = -(-n // block) * block
        extra = total - n
        left = extra // 2
        padded = np.pad(moved, [(0, 0)] * (moved.ndim - 1) + [(left, extra - left)],
                        mode="symmetric")
        coeffs = pywt.swt(padded, w, level=level, axis=-1, trim_approx=True)
        sigma = shrink(coeffs)
        y = pywt.iswt(coeffs, w, axis=-1)[..., left:left + n]
    logger.debug("wavelet_denoise: %s level %d, %s %s threshold, sigma %s", w.name, level,
                 threshold, mode, np.round(np.ravel(sigma)[:4], 6).tolist())
    y = unscale(y, exponent, 1, "denoised signal")
    return np.moveaxis(np.ascontiguousarray(y), -1, ax)


def _threshold(d: np.ndarray, thr: np.ndarray, mode: str) -> np.ndarray:
    """Soft or hard thresholding with a per-row threshold ``thr`` (broadcast on the last axis).

    In the coefficients' dtype: a float64 threshold made the soft shrinkage of float32
    coefficients float64 (the hard rule kept float32), so the output's dtype hung on the rule.
    """
    thr = np.asarray(thr).astype(d.dtype, copy=False)
    mag = np.abs(d)
    if mode == "hard":
        return np.where(mag > thr, d, 0.0)
    return np.sign(d) * np.maximum(mag - thr, 0.0)
