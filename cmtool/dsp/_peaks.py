"""Peak and band helpers on spectra: interpolated peaks, local noise floor, harmonic families."""

from __future__ import annotations

import logging
import math
import sys
from collections.abc import Iterator

import numpy as np

from .._validation import check_finite_number, check_int, check_positive, invalid, shown
from ._results import HarmonicFamily, HarmonicLine, Peak, Spectrum

__all__ = ["harmonic_family"]

logger = logging.getLogger(__name__)


def _interpolate(amp: np.ndarray, i: int) -> tuple[float, float]:
    """Vertex offset (bins) and height of the parabola through bins i-1, i, i+1."""
    if i <= 0 or i >= amp.size - 1:
        return 0.0, float(amp[i])
    a, b, c = float(amp[i - 1]), float(amp[i]), float(amp[i + 1])
    if a > 0 and b > 0 and c > 0:
        la, lb, lc = np.log(a), np.log(b), np.log(c)
        den = la - 2 * lb + lc
        if den >= 0:
            return 0.0, b
        delta = 0.5 * (la - lc) / den
        return delta, float(np.exp(lb - 0.25 * (la - lc) * delta))
    den = a - 2 * b + c
    if den >= 0:
        return 0.0, b
    delta = 0.5 * (a - c) / den
    return delta, b - 0.25 * (a - c) * delta


def _peak_near(freqs: np.ndarray, amp: np.ndarray, freq: float, tol: float) -> Peak:
    freq = check_finite_number("freq", freq)
    tol = check_positive("tol", tol)
    if freqs.size == 0:  # a band() beyond the spectrum: "within [0, 0] Hz" named no cause
        raise invalid("freq", "frequencies of a spectrum with bins (this one holds none: a "
                      "band() outside its frequencies)", freq)
    fmin, fmax = float(freqs[0]), float(freqs[-1])
    if not fmin - tol <= freq <= fmax + tol:
        raise invalid("freq", f"frequencies within the spectrum [{fmin:g}, {fmax:g}] Hz "
                      "(+- tol)", freq)
    lo = int(np.searchsorted(freqs, freq - tol, side="left"))
    hi = int(np.searchsorted(freqs, freq + tol, side="right"))
    if hi <= lo:  # window narrower than a bin: take the nearest bin (the lower on a tie)
        near = np.arange(max(0, lo - 1), min(freqs.size, lo + 1))  # not O(n) a line
        lo = int(near[np.argmin(np.abs(freqs[near] - freq))])
        hi = lo + 1
    idx = np.arange(lo, hi)
    left = amp[np.maximum(idx - 1, 0)]
    right = amp[np.minimum(idx + 1, amp.size - 1)]
    seg = amp[lo:hi]
    is_max = (seg >= left) & (seg >= right) & (idx > 0) & (idx < amp.size - 1)
    if np.any(is_max):
        cand = idx[is_max]
        i = int(cand[np.argmax(amp[cand])])
        delta, height = _interpolate(amp, i)
    else:
        i = int(lo + np.argmax(seg))
        delta, height = 0.0, float(amp[i])
    step = float(freqs[1] - freqs[0]) if freqs.size > 1 else 0.0
    return Peak(freq=float(freqs[i] + delta * step), amplitude=float(height), index=i)


def _noise_floor(freqs: np.ndarray, amp: np.ndarray, freq: float, width: float,
                 exclude: float | None) -> float:
    freq = check_finite_number("freq", freq)
    width = check_positive("width", width)
    step = float(freqs[1] - freqs[0]) if freqs.size > 1 else 0.0
    exclude = 3 * step if exclude is None else check_positive("exclude", exclude, allow_zero=True)
    # only the bins near the band (a bin more each side for the rounding of its edges):
    # the distances to every bin cost O(n) a line, a minute for a family in a long spectrum
    lo = max(0, int(np.searchsorted(freqs, freq - width / 2, side="left")) - 1)
    hi = int(np.searchsorted(freqs, freq + width / 2, side="right")) + 1
    dist = np.abs(freqs[lo:hi] - freq)
    keep = (dist <= width / 2) & (dist > exclude)
    if not np.any(keep):
        return float("nan")
    return float(np.median(amp[lo:hi][keep]))


MAX_LINES = 10**6
"""Most targets ``k f0 + m spacing`` within a spectrum that :func:`harmonic_family` searches:
each is a peak search and a noise floor, so a million already takes a minute, and no
spectrum shows as many distinct lines of one family as that (a few tens are typical)."""


def _floor(value: float) -> float:
    """``math.floor`` of a finite value; an infinite one as it is."""
    return float(math.floor(value)) if math.isfinite(value) else value


def _targets_within(f0: float, n_harmonics: int, spacing: float, n_sb: int, low: float,
                    high: float) -> Iterator[tuple[int, range]]:
    """Yield ``(k, ms)``, the harmonics and sidebands whose targets may lie in ``[low, high]``.

    In order; the others would be left out anyway.

    The caller still tests every target: the ranges are one wider on each side than
    their bounds, which are computed in floating point, so no target that passes the
    test is left out, and the lines are those of trying every ``k`` and ``m``. Raises
    if more than :data:`MAX_LINES` targets would be searched.
    """
    reach = n_sb * spacing  # the farthest sideband of each harmonic from it
    # a reach of 3 sidebands of 1e308 Hz, or a band over f0 = 5e-324 Hz, is inf, which
    # math.floor cannot take (an OverflowError): every harmonic may then be in reach
    k_first = max(1.0, _floor((low - reach) / f0) - 1.0)
    # an int n_harmonics beyond float64 (10**400) was a bare OverflowError in float()
    k_last = min(float(min(n_harmonics, sys.float_info.max)), _floor((high + reach) / f0) + 1.0)
    per_k = 1.0 if spacing == 0.0 else min(2.0 * n_sb + 1,
                                                  max(0.0, high - low) / spacing + 3.0)
    if (k_last - k_first + 1) * per_k > MAX_LINES:
        raise invalid("n_harmonics", f"families of at most {MAX_LINES} targets in "
                      f"[{low:g}, {high:g}] Hz (the spectrum less tol; f0={f0:g} Hz, "
                      f"n_sidebands={n_sb}, sidebands={spacing:g} Hz)", shown(n_harmonics))
    if k_first > k_last:  # also where k_first is inf: no harmonic reaches the band
        return
    for k in range(int(k_first), int(k_last) + 1):
        if spacing == 0.0:
            yield k, range(-n_sb, n_sb + 1)
            continue
        centre = k * f0
        m_first = max(-n_sb, math.ceil((low - centre) / spacing) - 1)
        m_last = min(n_sb, math.floor((high - centre) / spacing) + 1)
        yield k, range(m_first, m_last + 1)


def harmonic_family(spectrum: Spectrum, f0: float, *, n_harmonics: int = 4, tol: float,
                    sidebands: float | None = None, n_sidebands: int = 1,
                    floor_width: float | None = None) -> HarmonicFamily:
    """Find the harmonics ``k f0`` (and sidebands ``k f0 +- m spacing``) in a spectrum.

    For each target the largest local maximum within ``+- tol`` is taken
    (:meth:`Spectrum.peak_near`) and compared with the local noise floor at the
    found peak (:meth:`Spectrum.noise_floor`), giving its SNR as a ratio.

    Parameters
    ----------
    spectrum : Spectrum
        A 1-D spectrum (for instance a squared envelope spectrum).
    f0 : float
        Fundamental in Hz (> 0), e.g. a bearing fault frequency.
    n_harmonics : int, optional
        Harmonics ``k = 1 .. n_harmonics`` (default 4). Those whose targets all lie
        beyond the spectrum cost nothing; a family of more than :data:`MAX_LINES`
        (a million) targets within the spectrum is refused.
    tol : float
        Search half width in Hz (> 0), typically a few bins or a fraction of ``f0``
        that covers the speed uncertainty.
    sidebands : float, optional
        Sideband spacing in Hz (e.g. the shaft frequency for an inner-race fault);
        None searches no sidebands.
    n_sidebands : int, optional
        Sidebands ``m = 1 .. n_sidebands`` on each side of each harmonic.
    floor_width : float, optional
        Total width in Hz of the noise-floor band (default ``max(f0, 20 df)``); the
        centre ``+- max(tol, 3 df)`` is excluded. A width (given or default) of at most
        twice that exclusion, which would leave no bin, is widened to four times it.

    Returns
    -------
    HarmonicFamily
        The lines ordered by harmonic, then sideband (-m .. +m). Targets above the
        spectrum's highest frequency (minus ``tol``) are left out.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import amplitude_spectrum, harmonic_family
    >>> fs = 2000.0
    >>> t = np.arange(20_000) / fs
    >>> x = sum(np.cos(2 * np.pi * 37.0 * k * t) / k for k in (1, 2, 3))
    >>> x = x + 0.01 * np.random.default_rng(0).standard_normal(t.size)
    >>> fam = harmonic_family(amplitude_spectrum(x, fs), 37.0, n_harmonics=3, tol=1.0)
    >>> print(np.round(fam.amplitudes, 2).tolist(), bool(fam.snr.min() > 100))
    [1.0, 0.5, 0.33] True
    """
    if not isinstance(spectrum, Spectrum):
        raise invalid("spectrum", "Spectrum objects", type(spectrum).__name__)
    spectrum._require_1d()
    f0 = check_positive("f0", f0)
    n_harmonics = check_int("n_harmonics", n_harmonics, minimum=1)
    tol = check_positive("tol", tol)
    spacing = None if sidebands is None else check_positive("sidebands", sidebands)
    n_sb = check_int("n_sidebands", n_sidebands, minimum=0) if spacing is not None else 0
    df = spectrum.df
    width = max(f0, 20 * df) if floor_width is None else check_positive("floor_width",
                                                                         floor_width)
    exclude = max(tol, 3 * df)
    if width / 2 <= exclude:
        width = 4 * exclude
    if spectrum.freqs.size == 0:  # a band() beyond the spectrum: every target is outside
        return HarmonicFamily(f0=f0, spacing=spacing, tol=tol, lines=())
    fmax = float(spectrum.freqs[-1])
    fmin = float(spectrum.freqs[0])
    lines = []
    for k, ms in _targets_within(f0, n_harmonics, spacing or 0.0, n_sb, fmin + tol, fmax - tol):
        for m in ms:
            target = k * f0 + m * (spacing or 0.0)
            if target + tol > fmax or target - tol < fmin:
                logger.debug("harmonic %d sideband %d at %.3f Hz is outside the spectrum",
                             k, m, target)
                continue
            pk = _peak_near(spectrum.freqs, spectrum.amplitude, target, tol)
            floor = _noise_floor(spectrum.freqs, spectrum.amplitude, pk.freq, width, exclude)
            if floor > 0:
                snr = pk.amplitude / floor
            else:  # a zero floor, or NaN when no bin of the floor band is left
                snr = float("inf") if pk.amplitude > 0 else float("nan")
            lines.append(HarmonicLine(order=k, sideband=m, target=target, peak=pk,
                                      floor=floor, snr=snr))
    return HarmonicFamily(f0=f0, spacing=spacing, tol=tol, lines=tuple(lines))
