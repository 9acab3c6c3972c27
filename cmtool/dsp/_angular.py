"""Angular resampling: a signal at uniform steps of any monotonic phase (order tracking)."""

from __future__ import annotations

import functools
import logging
import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage as _ndimage
from scipy import signal as _signal

from .._numba import cached_njit
from .._validation import check_fs, check_int, invalid, shown
from ..exceptions import InvalidParameterError
from ._common import scaled, signal_along, unscale

__all__ = ["angular_resample"]

logger = logging.getLogger(__name__)

Phase = ArrayLike | Callable[[NDArray[np.float64]], ArrayLike]

_MAX_RATE_RATIO = 64.0
"""Largest ratio of mean to lowest phase rate: the fine grid that keeps the anti-alias
filter in the order domain grows with it (memory ~ ratio x input); past it, trim the
recording where the speed is near zero."""

_MAX_UPSAMPLING = 64
"""Largest ratio of angular to input samples (a samples_per_cycle far above need)."""

_SPLINE_ORDERS = (1, 3)


class UpsamplingError(InvalidParameterError):
    """A ``samples_per_cycle`` too fine for the signal (private to cmtool).

    More than :data:`_MAX_UPSAMPLING` angular samples per input sample: a caller that
    derives ``samples_per_cycle`` from a parameter of its own names that one instead.
    """

# anti-alias FIR of the decimation by q in the order domain: 24 q + 1 taps, Kaiser beta 7
# (-70 dB), cut-off 0.9 of the output Nyquist order: flat to about 0.7 of it, and what
# folds back from above 1.1 of it lands above 0.9, outside the flat part
_FIR_HALF_LENGTH = 12
_FIR_BETA = 7.0
_FIR_CUTOFF = 0.9


@functools.lru_cache(maxsize=16)
def _antialias_fir(q: int) -> NDArray[np.float64]:
    h = _signal.firwin(2 * _FIR_HALF_LENGTH * q + 1, _FIR_CUTOFF / q,
                       window=("kaiser", _FIR_BETA))
    h.setflags(write=False)
    return h


def phase_values(phase: Any, t: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the phase [cycles] at times ``t`` (an array sampled at ``t``, or a callable)."""
    if callable(phase):
        try:
            values = np.asarray(phase(t))
        except (TypeError, ValueError) as exc:
            raise invalid("phase", "callables of time returning numbers", f"one raising {exc}"
                          ) from None
        what = "callables returning one finite phase per time"
    else:
        try:
            values = np.asarray(phase)
        except (TypeError, ValueError):
            raise invalid("phase", "1-D arrays of phases or callables of time",
                          type(phase).__name__) from None
        what = f"1-D arrays of {t.size} finite phases (one per sample)"
    if np.iscomplexobj(values):  # a cast to float would keep the real part, with only a warning
        raise invalid("phase", what, "complex phases")
    kind = {"U": "text", "S": "bytes", "O": "Python objects"}.get(values.dtype.kind,
                                                                  str(values.dtype))
    if values.dtype.kind not in "fiub":  # the cast would read ["1.5", ...] as numbers
        raise invalid("phase", what, f"phases of {kind}")
    values = values.astype(np.float64, copy=False)
    if values.shape != t.shape:
        raise invalid("phase", what, f"shape {values.shape}")
    if not np.all(np.isfinite(values)):
        raise invalid("phase", what, "a phase holding NaN or Inf")
    return values


def monotonic(phi: NDArray[np.float64], fs: float) -> NDArray[np.float64]:
    """Return the phase turned increasing (sign flipped if it decreases); else raise."""
    if phi.size < 2 or phi[-1] == phi[0]:
        raise invalid("phase", "strictly monotonic phases", "a phase that does not advance")
    if phi[-1] < phi[0]:
        phi = -phi
    bad = np.flatnonzero(~(np.diff(phi) > 0))
    if bad.size:
        raise invalid("phase", "strictly monotonic phases (a fault phase whose speed keeps "
                      "its sign; split the recording where it changes)",
                      f"a phase that stalls or reverses at t = {bad[0] / fs:.6g} s")
    return phi


def check_resample_options(fs: Any, samples_per_cycle: Any, spline_order: Any
                           ) -> tuple[float, int, int]:
    """Validate ``fs``, ``samples_per_cycle`` and ``spline_order``."""
    fs = check_fs(fs)
    spc = check_int("samples_per_cycle", samples_per_cycle, minimum=2)
    # an array is compared element by element by ``in``: "truth value is ambiguous"
    if (isinstance(spline_order, bool) or np.ndim(spline_order) != 0
            or spline_order not in _SPLINE_ORDERS):
        raise invalid("spline_order", "1 (linear) and 3 (cubic B-spline)", spline_order)
    return fs, spc, int(spline_order)


@cached_njit(nogil=True)
def _walk(coef: np.ndarray, phi: np.ndarray, first: int, fine: int, count: int,
          cubic: bool) -> np.ndarray:  # pragma: no cover - compiled
    """Values at the phases ``(first + k) / fine``: one pass along the increasing ``phi``.

    ``coef`` (c, n + 4) are the B-spline coefficients (or the samples, for linear)
    with two mirrored values at each end.
    """
    c = coef.shape[0]
    n = phi.shape[0]
    out = np.empty((c, count))
    j = 0
    for k in range(count):
        target = (first + k) / fine
        while j < n - 2 and phi[j + 1] <= target:
            j += 1
        u = j + (target - phi[j]) / (phi[j + 1] - phi[j])  # the linear inverse of phi
        i = int(math.floor(u))
        if cubic:
            f = u - i
            g = 1.0 - f
            f2 = f * f
            w0 = g * g * g / 6.0
            w3 = f2 * f / 6.0
            w1 = 2.0 / 3.0 - f2 + 0.5 * f2 * f
            w2 = 1.0 - w0 - w1 - w3
            for r in range(c):
                out[r, k] = (w0 * coef[r, i + 1] + w1 * coef[r, i + 2]
                             + w2 * coef[r, i + 3] + w3 * coef[r, i + 4])
        else:
            if i > n - 2:
                i = n - 2
            f = u - i
            for r in range(c):
                out[r, k] = (1.0 - f) * coef[r, i + 2] + f * coef[r, i + 3]
    return out


def _too_fine(spc: int) -> UpsamplingError:
    return UpsamplingError(*invalid("samples_per_cycle", f"values giving at most "
                                    f"{_MAX_UPSAMPLING} angular samples per input sample",
                                    shown(spc)).args)


def fine_grid(x: NDArray[np.float64], fs: float, phi: NDArray[np.float64], spc: int,
              spline: int, *, multiple: bool = False
              ) -> tuple[NDArray[np.float64], int, int, float]:
    """Resample ``x`` (..., n) at steps of ``1 / (spc q)`` of the increasing phase ``phi``.

    ``q`` is the smallest integer making every angular step finer than the input
    sampling, so the result holds no alias. Returns ``(y, q, first, mean_rate)``:
    sample ``k`` of ``y`` is at phase ``(first + k) / (spc q)``, ``first`` a multiple
    of ``q``; with ``multiple`` the length is a multiple of ``q`` too.
    """
    n = x.shape[-1]
    if n < 4:  # the interpolation's mirrored ends need 4 samples
        raise invalid("x", "signals of at least 4 samples", f"a signal of {n} samples")
    lowest = float(np.min(np.diff(phi))) * fs  # cycles per second
    mean = float((phi[-1] - phi[0]) * fs / (n - 1))
    if mean / lowest > _MAX_RATE_RATIO:
        raise invalid("phase", f"phases whose rate stays above 1/{_MAX_RATE_RATIO:g} of its "
                      "mean (trim the recording where the speed is near zero)",
                      f"a rate falling to {lowest:.4g} cycles/s against a mean of "
                      f"{mean:.4g}")
    per_sample = (phi[-1] - phi[0]) / (n - 1)
    if per_sample > 0.5:  # order 1 above fs/2, as a phase in radians turns 2 pi times faster
        raise invalid("phase", "phases turning at most 0.5 cycles per input sample on "
                      "average (order 1 below fs/2; a phase is in cycles, not radians)",
                      f"a phase turning {per_sample:.4g} cycles per input sample")
    limit = _MAX_UPSAMPLING * n + (1 << 20)
    # a grid of at least spc * (phi[-1] - phi[0]) - 2 samples is refused below anyway; one
    # twice the limit is refused here, before spc * lowest overflows (an int spc of 10**400
    # was a bare OverflowError)
    if spc > 2 * (limit + 2) / float(phi[-1] - phi[0]):  # Python floats: exact against ints
        raise _too_fine(spc)
    q = max(1, math.ceil(fs / (spc * lowest) * (1.0 - 1e-12)))
    fine = spc * q
    first = math.ceil(phi[0] * spc - 1e-9) * q
    count = math.floor(phi[-1] * fine + 1e-9) - first + 1
    if multiple:
        count -= count % q
    if count < 2 * q:
        raise invalid("phase", "phases that turn at least 2 steps of 1/samples_per_cycle",
                      f"a phase turning {phi[-1] - phi[0]:.4g} cycles")
    if count > limit:
        raise _too_fine(spc)
    lead = x.shape[:-1]
    rows = x.reshape(-1, n)
    coef = rows if spline == 1 else _ndimage.spline_filter1d(rows, order=3, axis=-1,
                                                             mode="mirror")
    # two mirrored values each side: the boundary rule of the prefilter
    padded = np.ascontiguousarray(np.concatenate(
        [coef[:, 2:0:-1], coef, coef[:, -2:-4:-1]], axis=-1), dtype=np.float64)
    y = _walk(padded, np.ascontiguousarray(phi), first, fine, count, spline == 3)
    logger.debug("angular resampling: %d -> %d samples (%d per cycle x %d)", n, count, spc, q)
    return y.reshape((*lead, count)), q, first, mean


def angular_resample(x: ArrayLike, fs: float, phase: Phase, *, samples_per_cycle: int,
                     spline_order: int = 3, axis: int = -1
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Resample a signal at uniform steps of a monotonic phase (order tracking).

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis`` at ``t = k / fs``.
    fs : float
        Sample rate in Hz.
    phase : array_like, shape (n,), or callable
        The phase [cycles] to track, increasing or decreasing strictly: either its
        value at each sample of ``x``, or a function of time [s from the first
        sample] returning it (e.g. from :func:`cmtool.bearing.fault_phase`).
    samples_per_cycle : int
        Angular samples per cycle of the phase (>= 2); orders up to
        ``samples_per_cycle / 2`` are represented.
    spline_order : {3, 1}, optional
        Interpolation between input samples: cubic B-spline (default) or linear.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    y : ndarray
        ``x`` at the phases ``cycles``, on ``axis``.
    cycles : ndarray, shape (n_out,)
        The phases of ``y`` [cycles], ``k / samples_per_cycle`` from the first whole
        step after the phase's start. A decreasing phase is tracked as its
        opposite, so ``cycles`` always increase.

    Raises
    ------
    InvalidParameterError
        A phase that is not strictly monotonic (the time where it stalls or
        reverses is named), not finite or of the wrong shape, whose rate
        falls below 1/64 of its mean, or that turns more than 0.5 cycles per
        input sample on average (order 1 above ``fs / 2``: radians given for cycles).

    Notes
    -----
    The sample positions of the uniform phase steps come from the linear
    inverse of the phase at the input samples; the signal is evaluated there by
    cubic B-spline interpolation (prefilter of :func:`scipy.ndimage.spline_filter1d`,
    mirror ends), in one compiled pass. When an angular step would be coarser
    than the input sampling anywhere (``samples_per_cycle * rate < fs``), the
    signal is first resampled ``q`` times finer, with ``q`` the smallest integer
    making every step finer than the input's, then low-passed and decimated by
    ``q`` (:func:`scipy.signal.resample_poly` with a Kaiser FIR of ``24 q + 1``
    taps, cut-off at 0.9 of ``samples_per_cycle / 2`` orders, -70 dB stop band).
    The filter thus works in the order domain and follows the speed; orders up
    to about 0.7 of ``samples_per_cycle / 2`` pass unaltered. Both ends carry
    interpolation and filter transients over a few output samples.

    Examples
    --------
    A tone that follows a chirped phase is a pure order 5:

    >>> import numpy as np
    >>> from cmtool.dsp import angular_resample
    >>> fs = 5000.0
    >>> t = np.arange(20_000) / fs
    >>> phase = 20.0 * t + 2.0 * t**2          # 20 -> 36 cycles/s
    >>> x = np.cos(2 * np.pi * 5 * phase)
    >>> y, cycles = angular_resample(x, fs, phase, samples_per_cycle=32)
    >>> inner = slice(100, -100)                # away from the end transients
    >>> print(f"{np.max(np.abs(y - np.cos(2 * np.pi * 5 * cycles))[inner]):.0e}")
    5e-06
    """
    fs, spc, spline = check_resample_options(fs, samples_per_cycle, spline_order)
    arr, ax = signal_along(x, axis, min_samples=2)
    moved = np.moveaxis(arr, ax, -1).astype(np.float64, copy=False)
    t = np.arange(moved.shape[-1]) / fs
    phi = monotonic(phase_values(phase, t), fs)
    # the cubic prefilter and the anti-alias filter sum samples: near 1e308 every output
    # was inf or NaN, silently; both are linear, so scale exactly by a power of two
    moved, exponent = scaled(moved)
    y, q, first, _ = fine_grid(moved, fs, phi, spc, spline)
    cycles = (first + np.arange(y.shape[-1])) / (spc * q)
    if q > 1:
        y = _signal.resample_poly(y, 1, q, axis=-1, window=_antialias_fir(q), padtype="line")
        cycles = cycles[::q]
    y = unscale(y, exponent, 1, "angular resampling")
    return np.moveaxis(y, -1, ax), cycles
