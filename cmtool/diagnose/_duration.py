"""Defect width from the time an element spends over the defect (model-referenced).

Each passage of a rolling element over a localized defect makes an *entry*
event (the element drops) and an *exit* event (it strikes the far edge)
``dt = B / v`` apart, ``v`` being the surface speed of the element relative to
the defective race (Sawalhi & Randall 2011). Unlike the family energy, which
stops growing once the element unloads completely inside the defect, ``dt``
keeps growing with the width ``B``.

The feature is the autocorrelation of the squared envelope of the fixed high
band (the band of the energy feature, with raised-cosine edges) at lags up to
0.45 fault periods: it holds the pulse shape and the entry-to-exit delay, and
it does not depend on slip (the lags are far shorter than a slip correlation
time). The same autocorrelation is computed on the model's simulations of the
recording's bearing and speeds at the reference widths and at their geometric
midpoints (the autocorrelation changes shape faster with width than the grid
of the energy feature follows). Each reference ``r_w``
is fitted to the measurement ``m`` by least squares,
``m(tau) ~ a r_w(tau) + c + b n(tau)`` for ``tau >= 2`` samples, with ``n`` the
autocorrelation shape that white noise has in this band and ``c`` a constant
(slow modulations). The cost of width ``w`` is the fit's relative residual
(over the best one) plus ``0.3 (ln a)^2``: the amplitude ratio ``a`` carries
the energy, which tells the small widths apart, and the shape carries ``dt``,
which tells the large ones apart. The width is the vertex of the parabola (in
log width) through the best reference and its two neighbours; the uncertainty
combines half the range of widths whose (linearly interpolated) cost is within
1 of the minimum with 5 % of the width (the scatter of the single-seed
references). These constants were chosen on 495 simulated calibration
recordings with seeds from 3,000,000 on (none of the tests' or the
benchmark's; random widths 0.1-2 mm, loads 100-500 N, SNR -5 to +10 dB, the
three rotations): width MAE 0.031 mm, the error within one sigma for 84 % of
them and within two for 95 %.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import scipy.fft as sfft

__all__ = ["DurationFit", "envelope_acf", "n_lags", "read_width"]

_LAG_FRACTION = 0.45  # lags up to this fraction of the fault period
_FIRST_LAG = 2  # lags below this hold the noise's own correlation
_AMPLITUDE_WEIGHT = 0.3  # weight of (ln a)^2 in the cost
_INTERVAL = 1.0  # cost above the minimum that bounds the width interval
_RELATIVE_FLOOR = 0.05  # the reference's own scatter, relative to the width
_FINE = 400  # points of the log-width interpolation


def n_lags(f0: float, fs: float) -> int:
    """Return the number of autocorrelation lags (0.45 periods of the fault line ``f0``)."""
    return int(_LAG_FRACTION * fs / f0) if f0 > 0 else 0


def _taper(n: int, fs: float, band: tuple[float, float]) -> np.ndarray:
    f = np.arange(n // 2 + 1) * (fs / n)
    lo, hi = band
    edge = 0.1 * (hi - lo)
    m = np.clip((f - lo) / edge, 0.0, 1.0) * np.clip((hi - f) / edge, 0.0, 1.0)
    return np.sin(0.5 * np.pi * m) ** 2


def envelope_acf(x: np.ndarray, fs: float, band: tuple[float, float], n_lag: int
                 ) -> np.ndarray:
    """Autocorrelation (lags ``0 .. n_lag - 1``) of the band's squared envelope, mean removed.

    Normalised by the number of samples, so that records of different lengths
    compare in amplitude.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.random.default_rng(0).normal(size=20000)
    >>> r = envelope_acf(x, 20000.0, (2000.0, 8000.0), 50)
    >>> r.shape, bool(r[0] > 10 * abs(r[20]))
    ((50,), True)
    """
    x = np.asarray(x, dtype=np.float64)
    n = x.size
    spec = sfft.rfft(x - x.mean())
    spec *= 2.0 * _taper(n, fs, band)
    spec[0] = 0.0
    full = np.zeros(n, dtype=np.complex128)
    full[:spec.size] = spec
    a = sfft.ifft(full, overwrite_x=True)
    e = a.real * a.real + a.imag * a.imag
    e -= e.mean()
    m = sfft.next_fast_len(n + n_lag, real=True)
    s = sfft.rfft(e, m)
    return sfft.irfft(s.real * s.real + s.imag * s.imag, m)[:n_lag] / n


@functools.lru_cache(maxsize=64)
def _noise_shape(fs: float, lo: float, hi: float, n_lag: int) -> np.ndarray:
    """Return the squared-envelope autocorrelation shape of white noise in the band."""
    nn = 1 << 16
    while nn < 8 * n_lag:
        nn <<= 1
    w = _taper(nn, fs, (lo, hi)) ** 2
    full = np.zeros(nn, dtype=np.complex128)
    full[:w.size] = w
    r = np.abs(sfft.ifft(full)[:n_lag]) ** 2
    r /= r[0]
    r.flags.writeable = False
    return r


@dataclass(frozen=True, slots=True)
class DurationFit:
    """Width read off the envelope autocorrelation: estimate, sigma, interval, amplitude."""

    width_mm: float
    sigma_mm: float
    low_mm: float
    high_mm: float
    amplitude: float


def read_width(widths_mm: tuple[float, ...], references: tuple[np.ndarray, ...],
               acf: np.ndarray, fs: float, band: tuple[float, float]) -> DurationFit | None:
    """Fit each reference autocorrelation to the measured one; return the best width.

    ``None`` when fewer than three references fit with a positive amplitude.
    """
    n_lag = acf.size
    if n_lag < _FIRST_LAG + 8 or len(references) != len(widths_mm):
        return None
    m = acf[_FIRST_LAG:]
    d0 = m - m.mean()
    scale = float(d0 @ d0)
    if not math.isfinite(scale) or scale <= 0:
        return None
    noise = _noise_shape(float(fs), float(band[0]), float(band[1]), n_lag)[_FIRST_LAG:]
    resid = np.full(len(widths_mm), np.inf)
    amp = np.zeros(len(widths_mm))
    for k, ref in enumerate(references):
        if ref.size != n_lag:
            continue
        design = np.stack([ref[_FIRST_LAG:], np.ones_like(m), noise], axis=1)
        coef, *_ = np.linalg.lstsq(design, m, rcond=None)
        r = m - design @ coef
        resid[k] = float(r @ r) / scale
        amp[k] = float(coef[0])
    ok = (amp > 0) & np.isfinite(resid)
    if ok.sum() < 3:
        return None
    cost = np.where(ok, resid / max(float(resid[ok].min()), 1e-9)
                    + _AMPLITUDE_WEIGHT * np.log(np.where(ok, amp, 1.0)) ** 2, 1e9)
    lw = np.log(np.asarray(widths_mm, dtype=float))
    k = int(np.argmin(cost))
    est = _vertex(lw, cost, k)
    fine = np.linspace(lw[0], lw[-1], _FINE)
    c = np.interp(fine, lw, cost)
    near = np.exp(fine[c <= c.min() + _INTERVAL])
    lo, hi = min(float(near.min()), est), max(float(near.max()), est)
    sigma = math.hypot(0.5 * (hi - lo), _RELATIVE_FLOOR * est)
    return DurationFit(est, sigma, lo, hi, float(amp[k]))


def _vertex(lw: np.ndarray, cost: np.ndarray, k: int) -> float:
    """Width at the vertex of the parabola through the best reference and its neighbours."""
    if not 0 < k < lw.size - 1:
        return float(math.exp(lw[k]))
    x0, x1, x2 = (float(v) for v in lw[k - 1:k + 2])
    y0, y1, y2 = (float(v) for v in cost[k - 1:k + 2])
    den = (x0 - x1) * (x0 - x2) * (x1 - x2)
    a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den
    b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / den
    xv = -b / (2.0 * a) if a > 0 else x1
    return float(math.exp(min(max(xv, x0), x2)))
