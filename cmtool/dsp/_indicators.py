"""Time-domain condition indicators: SR amplitude, RMS, peak, crest factor, moments.

Every function reduces along ``axis`` and returns a float for a 1-D signal, an
array otherwise. Ratios of an all-zero signal are NaN (0/0), without a warning.
Any finite amplitude works, 1e-300 as well as 1e300: the reductions are made on the
signal scaled by a power of two (exact), so nothing overflows or underflows on the way
and the ratios (crest factor, kurtosis, ...) do not depend on the scale.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._common import even_exponent, signal_along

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

def _out(value: np.ndarray) -> float | NDArray[np.float64]:
    return float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=np.float64)


def _ratio(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return ``a / b`` where ``b != 0``, else inf (NaN for 0/0), without a warning."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(b != 0, a / np.where(b != 0, b, 1.0), np.where(a != 0, np.inf, np.nan))


class _Stats:
    """The reductions of ``x`` along ``axis`` the indicators are made of, each computed once.

    They are computed on ``x * 2**-e`` with ``e`` the (even) exponent of the signal's
    peak, so every sample is below 1 in magnitude: squares and fourth powers of
    amplitudes near 1e200 or 1e-300 neither overflow nor underflow. A power of two
    scales exactly, so the results are those of the unscaled formulas wherever these do
    not overflow; :meth:`unscale` gives a reduction back in the unit of ``x``.
    """

    def __init__(self, x: np.ndarray, axis: int) -> None:
        if x.dtype.itemsize < 4:  # products of float16 keep 3 digits: a kurtosis 2 % off
            x = x.astype(np.float32)
        peak = np.max(np.abs(x), axis=axis, keepdims=True)
        exponent = even_exponent(peak)
        self.x, self.axis = np.ldexp(x, -exponent), axis
        self.exponent = np.squeeze(exponent, axis=axis)

    def unscale(self, value: np.ndarray) -> np.ndarray:
        """Return a reduction of the scaled signal (rms, peak, ...) in the unit of ``x``."""
        return np.ldexp(value, self.exponent)  # never above the peak: no overflow

    @functools.cached_property
    def sr(self) -> np.ndarray:
        return np.mean(np.sqrt(np.abs(self.x)), axis=self.axis) ** 2

    @functools.cached_property
    def rms(self) -> np.ndarray:
        return np.sqrt(np.mean(np.square(self.x), axis=self.axis))

    @functools.cached_property
    def peak(self) -> np.ndarray:
        return np.max(np.abs(self.x), axis=self.axis)

    @functools.cached_property
    def mean_abs(self) -> np.ndarray:
        return np.mean(np.abs(self.x), axis=self.axis)

    @functools.cached_property
    def moments(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Central moments ``(m2, m3, m4)`` of the scaled signal (biased estimators)."""
        centred = self.x - np.mean(self.x, axis=self.axis, keepdims=True)
        sq = centred * centred
        return (np.mean(sq, axis=self.axis), np.mean(sq * centred, axis=self.axis),
                np.mean(sq * sq, axis=self.axis))


# One definition per indicator, shared by its function and by indicators().
_FORMULAS: dict[str, Callable[[_Stats], np.ndarray]] = {
    "sqrt_amplitude": lambda s: s.unscale(s.sr),
    "rms": lambda s: s.unscale(s.rms),
    "peak": lambda s: s.unscale(s.peak),
    "crest_factor": lambda s: _ratio(s.peak, s.rms),
    "kurtosis": lambda s: _ratio(s.moments[2], s.moments[0] ** 2),
    "skewness": lambda s: _ratio(s.moments[1], s.moments[0] ** 1.5),
    "impulse_factor": lambda s: _ratio(s.peak, s.mean_abs),
    "shape_factor": lambda s: _ratio(s.rms, s.mean_abs),
    "clearance_factor": lambda s: _ratio(s.peak, s.sr),
}

INDICATOR_NAMES = tuple(_FORMULAS)
"""Keys of the dict returned by :func:`indicators`, in order."""


def _indicator(name: str, x: ArrayLike, axis: int) -> float | NDArray[np.float64]:
    arr, ax = signal_along(x, axis)
    return _out(_FORMULAS[name](_Stats(arr, ax)))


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
    return _indicator("sqrt_amplitude", x, axis)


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
    return _indicator("rms", x, axis)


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
    return _indicator("peak", x, axis)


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
    return _indicator("crest_factor", x, axis)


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
    return _indicator("kurtosis", x, axis)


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
    return _indicator("skewness", x, axis)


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
    return _indicator("impulse_factor", x, axis)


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
    return _indicator("shape_factor", x, axis)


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
    return _indicator("clearance_factor", x, axis)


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
    stats = _Stats(arr, ax)
    return {name: _out(formula(stats)) for name, formula in _FORMULAS.items()}
