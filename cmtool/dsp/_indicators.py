"""Time-domain condition indicators: SR amplitude, RMS, peak, crest factor, moments.

Every function reduces along ``axis`` and returns a float for a 1-D signal, an
array otherwise. Ratios of an all-zero signal are NaN (0/0), without a warning.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._common import signal_along

__all__ = [
    "INDICATOR_NAMES",
    "clearance_factor",
    "crest_factor",
    "impulse_factor",
    "indicators",
    "kurtosis",
    "peak",
    "rms",
    "shape_factor",
    "skewness",
    "sqrt_amplitude",
]

INDICATOR_NAMES = ("sqrt_amplitude", "rms", "peak", "crest_factor", "kurtosis", "skewness",
                   "impulse_factor", "shape_factor", "clearance_factor")
"""Keys of the dict returned by :func:`indicators`, in order."""


def _out(value: np.ndarray) -> float | NDArray[np.float64]:
    return float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=np.float64)


def _ratio(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(b != 0, a / np.where(b != 0, b, 1.0), np.where(a != 0, np.inf, np.nan))


def _sr(x: np.ndarray, axis: int) -> np.ndarray:
    return np.mean(np.sqrt(np.abs(x)), axis=axis) ** 2


def _rms(x: np.ndarray, axis: int) -> np.ndarray:
    return np.sqrt(np.mean(np.square(x), axis=axis))


def _peak(x: np.ndarray, axis: int) -> np.ndarray:
    return np.max(np.abs(x), axis=axis)


def _moments(x: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    centred = x - np.mean(x, axis=axis, keepdims=True)
    sq = centred * centred
    return (np.mean(sq, axis=axis), np.mean(sq * centred, axis=axis),
            np.mean(sq * sq, axis=axis))


def sqrt_amplitude(x: ArrayLike, *, axis: int = -1) -> float | NDArray[np.float64]:
    r"""Square-root (SR) amplitude :math:`X_r = \left(\frac{1}{N}\sum_k \sqrt{|x_k|}\right)^2`.

    Exactly eq. (15) of the seed paper (after Pachaud et al. 1997), which uses it to
    grade the damage of inter-shaft bearing defects. No mean is removed.

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    float or ndarray
        In the unit of ``x``.

    Examples
    --------
    >>> from cmtool.dsp import sqrt_amplitude
    >>> print(f"{sqrt_amplitude([1.0, -4.0, 9.0, 0.0]):.4f}")  # ((1 + 2 + 3 + 0) / 4)**2
    2.2500
    """
    arr, ax = signal_along(x, axis)
    return _out(_sr(arr, ax))


def rms(x: ArrayLike, *, axis: int = -1) -> float | NDArray[np.float64]:
    """Root mean square ``sqrt(mean(x**2))`` (no mean removed).

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> from cmtool.dsp import rms
    >>> print(f"{rms([3.0, -3.0, 3.0, -3.0]):.1f}")
    3.0
    """
    arr, ax = signal_along(x, axis)
    return _out(_rms(arr, ax))


def peak(x: ArrayLike, *, axis: int = -1) -> float | NDArray[np.float64]:
    """Peak value ``max|x|``.

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> from cmtool.dsp import peak
    >>> print(f"{peak([1.0, -7.5, 2.0]):.1f}")
    7.5
    """
    arr, ax = signal_along(x, axis)
    return _out(_peak(arr, ax))


def crest_factor(x: ArrayLike, *, axis: int = -1) -> float | NDArray[np.float64]:
    """Crest factor ``peak / rms`` (sqrt(2) for a sine).

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import crest_factor
    >>> print(f"{crest_factor(np.sin(np.linspace(0, 2 * np.pi, 1000, endpoint=False))):.4f}")
    1.4142
    """
    arr, ax = signal_along(x, axis)
    return _out(_ratio(_peak(arr, ax), _rms(arr, ax)))


def kurtosis(x: ArrayLike, *, axis: int = -1) -> float | NDArray[np.float64]:
    """Kurtosis ``m4 / m2**2`` with central moments: non-excess, 3 for a Gaussian signal.

    Uses the biased moment estimator (``scipy.stats.kurtosis(x, fisher=False)``).
    A sine gives 1.5; impulsive signals give far more than 3.

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> from cmtool.dsp import kurtosis
    >>> print(f"{kurtosis([1.0, -1.0, 1.0, -1.0]):.1f}")
    1.0
    """
    arr, ax = signal_along(x, axis)
    m2, _, m4 = _moments(arr, ax)
    return _out(_ratio(m4, m2 * m2))


def skewness(x: ArrayLike, *, axis: int = -1) -> float | NDArray[np.float64]:
    """Skewness ``m3 / m2**1.5`` with central moments (biased estimator).

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> from cmtool.dsp import skewness
    >>> print(f"{skewness([0.0, 0.0, 0.0, 4.0]):.4f}")
    1.1547
    """
    arr, ax = signal_along(x, axis)
    m2, m3, _ = _moments(arr, ax)
    return _out(_ratio(m3, m2 ** 1.5))


def impulse_factor(x: ArrayLike, *, axis: int = -1) -> float | NDArray[np.float64]:
    """Impulse factor ``peak / mean|x|``.

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> from cmtool.dsp import impulse_factor
    >>> print(f"{impulse_factor([0.0, 0.0, 0.0, 4.0]):.1f}")
    4.0
    """
    arr, ax = signal_along(x, axis)
    return _out(_ratio(_peak(arr, ax), np.mean(np.abs(arr), axis=ax)))


def shape_factor(x: ArrayLike, *, axis: int = -1) -> float | NDArray[np.float64]:
    """Shape factor ``rms / mean|x|`` (pi / (2 sqrt 2) = 1.1107 for a sine).

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> from cmtool.dsp import shape_factor
    >>> print(f"{shape_factor([0.0, 0.0, 0.0, 4.0]):.1f}")
    2.0
    """
    arr, ax = signal_along(x, axis)
    return _out(_ratio(_rms(arr, ax), np.mean(np.abs(arr), axis=ax)))


def clearance_factor(x: ArrayLike, *, axis: int = -1) -> float | NDArray[np.float64]:
    """Clearance (margin) factor ``peak / X_r`` with ``X_r`` the SR amplitude.

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> from cmtool.dsp import clearance_factor
    >>> print(f"{clearance_factor([0.0, 0.0, 0.0, 4.0]):.1f}")  # 4 / (2 / 4)**2
    16.0
    """
    arr, ax = signal_along(x, axis)
    return _out(_ratio(_peak(arr, ax), _sr(arr, ax)))


def indicators(x: ArrayLike, *, axis: int = -1) -> dict[str, Any]:
    """All the indicators of this module at once, keyed as in :data:`INDICATOR_NAMES`.

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    dict of str to float or ndarray
        ``sqrt_amplitude``, ``rms``, ``peak``, ``crest_factor``, ``kurtosis``
        (non-excess), ``skewness``, ``impulse_factor``, ``shape_factor`` and
        ``clearance_factor``; floats for a 1-D signal.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import indicators
    >>> ind = indicators(np.random.default_rng(0).standard_normal(100_000))
    >>> print(f"{ind['kurtosis']:.1f} {ind['crest_factor'] > 4}")
    3.0 True
    """
    arr, ax = signal_along(x, axis)
    sr = _sr(arr, ax)
    r = _rms(arr, ax)
    pk = _peak(arr, ax)
    mean_abs = np.mean(np.abs(arr), axis=ax)
    m2, m3, m4 = _moments(arr, ax)
    values = {
        "sqrt_amplitude": sr,
        "rms": r,
        "peak": pk,
        "crest_factor": _ratio(pk, r),
        "kurtosis": _ratio(m4, m2 * m2),
        "skewness": _ratio(m3, m2 ** 1.5),
        "impulse_factor": _ratio(pk, mean_abs),
        "shape_factor": _ratio(r, mean_abs),
        "clearance_factor": _ratio(pk, sr),
    }
    return {name: _out(values[name]) for name in INDICATOR_NAMES}
