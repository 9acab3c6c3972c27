"""Order spectra and envelope order spectra on any monotonic phase (order tracking).

With two races turning at independent, varying speeds a fault line is a
combination of both speeds (:func:`cmtool.bearing.fault_phases`). Resampling the
signal, or its envelope, at uniform steps of the fault's *own* phase puts that
fault at orders 1, 2, 3, ... however both speeds move; single-shaft order
tracking (resampling on one shaft's angle) cannot do that.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import fft as _fft
from scipy import optimize as _optimize

from .._frozen import FrozenValue, ReadOnlyArrays
from .._validation import as_signal, check_fs, check_int, check_positive, invalid
from ..exceptions import InvalidParameterError
from ._angular import Phase, check_resample_options, fine_grid, monotonic, phase_values
from ._common import (
    check_band,
    check_bool,
    check_nfft,
    check_segments,
    get_window,
    rfft_freqs,
    scaled,
    signal_along,
    summable,
    unscale,
)
from ._filters import _gain
from ._results import Spectrum, SpectrumKind, _number, _real
from ._spectrum import _amplitude

__all__ = ["BandEnvelope", "OrderSpectrum", "band_envelope", "envelope_order_spectrum",
           "order_spectrum"]

logger = logging.getLogger(__name__)

_BAND_FLOOR = 1e-3
"""Band-pass gain (amplitude, -60 dB) below which a bin is left out of the band envelope;
on the run-up of tests/dsp/test_order.py that changes the squared envelope by 0.3 % of its
peak at most, while the -80 dB skirts would need a quarter more samples."""


# order spectra -----------------------------------------------------------------------

@dataclass(frozen=True, slots=True, eq=False)  # a value, as Spectrum
class OrderSpectrum(Spectrum):
    """A :class:`Spectrum` over orders of a phase instead of Hz.

    Every method of :class:`Spectrum` works in orders: ``freqs`` (also
    :attr:`orders`) are orders, cycles of the signal per cycle of the tracked
    phase; ``fs`` (also :attr:`samples_per_cycle`) is the angular sample rate
    and ``df`` the order resolution ``samples_per_cycle / nfft``. So
    :func:`harmonic_family` and :meth:`peak_near` find a fault at orders 1, 2, 3.

    Attributes
    ----------
    mean_rate_hz : float
        Mean rate of the tracked phase over the signal [cycles/s]: order ``k``
        is ``k * mean_rate_hz`` Hz on average.
    n_cycles : float
        Cycles of the phase transformed (per segment when Welch-averaged).
    """

    mean_rate_hz: float = math.nan
    n_cycles: float = math.nan

    def __post_init__(self) -> None:
        Spectrum.__post_init__(self)  # no zero-argument super() in a slotted dataclass
        # built by hand too: a rate of '5' failed only in repr() ("Unknown format code
        # 'g' for object of type 'str'"), None there too; a complex rate was kept
        for name in ("mean_rate_hz", "n_cycles"):
            object.__setattr__(self, name, _real(name, getattr(self, name)))

    @property
    def orders(self) -> NDArray[np.float64]:
        """Orders of the bins (cycles per cycle of the tracked phase)."""
        return self.freqs

    @property
    def samples_per_cycle(self) -> float:
        """Angular samples per cycle of the tracked phase."""
        return self.fs

    def _as_orders(self, spectrum: Spectrum) -> OrderSpectrum:
        return OrderSpectrum(spectrum.freqs, spectrum.amplitude, spectrum.kind, spectrum.fs,
                             spectrum.nfft, spectrum.n_averages, self.mean_rate_hz,
                             self.n_cycles)

    def select(self, index: int | tuple[int, ...]) -> OrderSpectrum:
        """Return the 1-D order spectrum of one signal of a multichannel one."""
        return self._as_orders(Spectrum.select(self, index))

    def band(self, fmin: float, fmax: float) -> OrderSpectrum:
        """Return the part of the spectrum between orders ``fmin`` and ``fmax``."""
        return self._as_orders(Spectrum.band(self, fmin, fmax))

    def plot(self, ax: Any = None, **kwargs: Any) -> Any:
        """Plot with :func:`cmtool.plotting.plot_spectrum`, orders on the x axis."""
        ax = Spectrum.plot(self, ax=ax, **kwargs)
        ax.set_xlabel("order [cycles per cycle of the tracked phase]")
        ax.set_title("order " + ax.get_title())
        return ax

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-safe dict (orders instead of freqs; None for a NaN rate or count)."""
        out = Spectrum.to_dict(self)
        out["orders"] = out.pop("freqs")
        out["samples_per_cycle"] = out.pop("fs")
        out.update(mean_rate_hz=_number(self.mean_rate_hz), n_cycles=_number(self.n_cycles))
        return out

    def __repr__(self) -> str:
        return (f"OrderSpectrum(kind={self.kind!r}, n_orders={self.freqs.size}, "
                f"order_resolution={self.df:.4g}, samples_per_cycle={self.fs:g}, "
                f"mean_rate_hz={self.mean_rate_hz:.4g}, n_averages={self.n_averages})")


def _spectrum_options(window: Any, nfft: Any, cycles_per_segment: Any, overlap: Any,
                      detrend: Any) -> tuple[Any, Any, Any, float, bool]:
    if cycles_per_segment is not None:
        cycles_per_segment = check_int("cycles_per_segment", cycles_per_segment, minimum=1)
    if isinstance(overlap, bool | np.bool_ | str | bytes):  # float() reads "0.5" and False
        raise invalid("overlap", "fractions in [0, 1)", overlap)
    try:
        overlap = float(overlap)
    except (TypeError, ValueError):
        raise invalid("overlap", "fractions in [0, 1)", overlap) from None
    if not 0.0 <= overlap < 1.0:
        raise invalid("overlap", "fractions in [0, 1)", overlap)
    return window, nfft, cycles_per_segment, overlap, check_bool("detrend", detrend)


def _order_spectrum(x: NDArray[np.float64], fs: float, phi: NDArray[np.float64], spc: int,
                    spline: int, kind: SpectrumKind, window: Any, nfft: Any,
                    cycles_per_segment: int | None, overlap: float, detrend: bool
                    ) -> OrderSpectrum:
    """Spectrum over orders of ``x`` (..., n) on the increasing phase ``phi``.

    The signal is resampled on the alias-free fine grid of :func:`fine_grid` (``q``
    times ``spc`` per cycle) and transformed there; keeping the orders up to
    ``spc / 2`` is then an ideal anti-alias filter, with no FIR to run.
    """
    # the spline prefilter takes no long doubles (a band envelope of a long-double signal)
    x = np.asarray(x, dtype=np.float64)
    x, exponent = scaled(x)  # the power sum below overflows above 1e154: scale exactly
    y, q, _, mean = fine_grid(x, fs, phi, spc, spline, multiple=True)
    n = y.shape[-1] // q  # whole coarse samples
    if cycles_per_segment is not None and cycles_per_segment * spc > n:
        raise invalid("cycles_per_segment", f"integers up to {n // spc} (the whole cycles "
                      "tracked)", cycles_per_segment)
    nperseg = n if cycles_per_segment is None else cycles_per_segment * spc
    nperseg, noverlap = check_segments(nperseg, int(overlap * nperseg), n, minimum=2,
                                       default_overlap=overlap)
    nfft = _fast_nfft(nperseg, q) if nfft is None else check_nfft(
        nfft, nperseg, rows=y.size // y.shape[-1], fine=q, length="segment length")
    win = _fine_window(window, nperseg, q)
    keep = nfft // 2 + 1
    starts = range(0, n - nperseg + 1, nperseg - noverlap)
    acc = np.zeros((*y.shape[:-1], keep))
    for start in starts:
        seg = y[..., start * q:(start + nperseg) * q]
        if detrend:
            seg = seg - seg.mean(axis=-1, keepdims=True)
        acc += _amplitude(seg, win, nfft * q)[..., :keep] ** 2
    amp = unscale(np.sqrt(acc / len(starts)), exponent, 1, "order spectrum")
    return OrderSpectrum(rfft_freqs(nfft, spc), amp, kind, float(spc), nfft, len(starts),
                         mean, nperseg / spc)


def _fast_nfft(nperseg: int, q: int) -> int:
    """Return the smallest ``nfft >= nperseg`` whose fine length ``nfft * q`` is a fast FFT size.

    A length with a large prime factor costs pocketfft several times more. Fast
    real lengths have no prime factor above 5, so when ``q`` has one (7, 11, ...) no
    ``nfft`` makes ``nfft * q`` fast: ``nfft`` times the 2-3-5 part of ``q`` is made
    fast instead (the same ``nfft`` when ``q`` has no other factor).
    """
    smooth = 1
    for p in (2, 3, 5):
        while q % p == 0:
            q //= p
            smooth *= p
    nfft = nperseg
    while _fft.next_fast_len(nfft * smooth, real=True) != nfft * smooth:
        nfft += 1
    return nfft


def _fine_window(window: Any, nperseg: int, q: int) -> NDArray[np.float64]:
    """Return the window of ``nperseg`` angular samples, sampled ``q`` times finer."""
    if isinstance(window, str | tuple) or q == 1:
        return get_window(window, nperseg * q)
    coarse = get_window(window, nperseg)  # checks the array's length
    return np.interp(np.arange(nperseg * q) / q, np.arange(nperseg + 1),
                     np.append(coarse, coarse[0]))  # periodic, as get_window's


def order_spectrum(x: ArrayLike, fs: float, phase: Phase, *, samples_per_cycle: int = 256,
                   window: Any = "hann", nfft: int | None = None,
                   cycles_per_segment: int | None = None, overlap: float = 0.5,
                   detrend: bool = False, spline_order: int = 3, axis: int = -1
                   ) -> OrderSpectrum:
    """Amplitude spectrum of a signal over orders of a phase (order tracking, then FFT).

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    fs : float
        Sample rate in Hz.
    phase : array_like or callable
        The phase to track [cycles], as in :func:`angular_resample`.
    samples_per_cycle : int, optional
        Angular samples per cycle (default 256): the spectrum holds orders up to
        ``samples_per_cycle / 2``, free of aliases (see Notes).
    window : str, tuple or array_like, optional
        Window of each segment (default ``'hann'``).
    nfft : int, optional
        FFT length per segment in angular samples, >= the segment length
        (zero padding); default the smallest length >= it that transforms fast.
        At most 4 times the segment length, or, if that is more, the length whose
        transform on the fine grid of the Notes takes 2**27 samples over all rows
        (padding adds no resolution).
    cycles_per_segment : int, optional
        Welch averaging over segments of this many cycles (default: one segment,
        the whole signal; the order resolution is ``1 / cycles``).
    overlap : float, optional
        Overlap of consecutive segments, a fraction in [0, 1) (default 0.5).
    detrend : bool, optional
        Remove each segment's mean first (default False).
    spline_order : {3, 1}, optional
        Interpolation of :func:`angular_resample`.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    OrderSpectrum
        ``kind='amplitude'``, scaled as :func:`amplitude_spectrum` (a component
        ``A cos(2 pi k phase)`` shows as ``A`` at order ``k``).

    Notes
    -----
    The signal is resampled as in :func:`angular_resample`, on the fine grid of
    ``q * samples_per_cycle`` per cycle where no step is coarser than the input
    sampling, so that grid holds no alias; it is transformed there and only the
    orders up to ``samples_per_cycle / 2`` are kept: an ideal anti-alias filter
    in the order domain, with no FIR to run.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import order_spectrum
    >>> fs = 5000.0
    >>> t = np.arange(50_000) / fs
    >>> phase = 10.0 * t + 1.5 * t**2                   # a run-up, 10 -> 40 cycles/s
    >>> x = 0.5 * np.cos(2 * np.pi * 3 * phase)
    >>> p = order_spectrum(x, fs, phase, samples_per_cycle=16).peak_near(3.0, 0.2)
    >>> print(f"{p.freq:.3f} {p.amplitude:.2f}")
    3.000 0.50
    """
    fs, spc, spline = check_resample_options(fs, samples_per_cycle, spline_order)
    opts = _spectrum_options(window, nfft, cycles_per_segment, overlap, detrend)
    arr, ax = signal_along(x, axis, min_samples=2)
    moved = np.moveaxis(arr, ax, -1).astype(np.float64, copy=False)
    t = np.arange(moved.shape[-1]) / fs
    phi = monotonic(phase_values(phase, t), fs)
    return _order_spectrum(moved, fs, phi, spc, spline, "amplitude", *opts)


@dataclass(frozen=True, slots=True, eq=False)  # a value: FrozenValue
class BandEnvelope(ReadOnlyArrays, FrozenValue):
    """The (squared) envelope of a band, sampled at the rate its bandwidth needs.

    Built by :func:`band_envelope`; demodulate once, then order-track the
    envelope on as many fault phases as needed with :meth:`order_spectrum`.

    Attributes
    ----------
    values : ndarray, shape (..., m)
        Envelope samples at ``t = k / fs`` from the signal's first sample; a read-only
        copy of what is given (finite, at least one sample; integers as float64).
    fs : float
        Sample rate of the envelope [Hz].
    band : (float or None, float or None)
        The demodulation band [Hz].
    squared : bool
        Squared envelope (True) or envelope.
    """

    __hash__ = None  # type: ignore[assignment]  # it holds arrays

    values: NDArray[np.float64]
    fs: float
    band: tuple[float | None, float | None]
    squared: bool

    def __post_init__(self) -> None:
        # built by hand too: a list failed in times() and NaN gave a NaN order spectrum;
        # a copy, so that the caller's array cannot change under the frozen result
        values = np.array(as_signal(self.values, "values"), copy=True)
        values.setflags(write=False)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "fs", check_positive("fs", self.fs))
        object.__setattr__(self, "band", _band_edges(self.band))
        object.__setattr__(self, "squared", check_bool("squared", self.squared))

    def times(self) -> NDArray[np.float64]:
        """Sample times [s] from the signal's first sample."""
        return np.arange(self.values.shape[-1]) / self.fs

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-safe dict (lists of floats), as every result has."""
        return {"fs": self.fs, "band": list(self.band), "squared": self.squared,
                "values": np.asarray(self.values, dtype=np.float64).tolist()}

    def order_spectrum(self, phase: Phase, *, samples_per_cycle: int = 64,
                       window: Any = "hann", nfft: int | None = None,
                       cycles_per_segment: int | None = None, overlap: float = 0.5,
                       detrend: bool = True, spline_order: int = 3) -> OrderSpectrum:
        """Order spectrum of the envelope on ``phase`` (see :func:`envelope_order_spectrum`).

        ``phase`` is a callable of time [s], or an array of one phase per sample of
        :attr:`values` (at :meth:`times`).
        """
        _, spc, spline = check_resample_options(self.fs, samples_per_cycle, spline_order)
        opts = _spectrum_options(window, nfft, cycles_per_segment, overlap, detrend)
        phi = monotonic(phase_values(phase, self.times()), self.fs)
        kind: SpectrumKind = "squared_envelope" if self.squared else "envelope"
        return _order_spectrum(self.values, self.fs, phi, spc, spline, kind, *opts)


def _band_edges(band: Any) -> tuple[float | None, float | None]:
    """Return ``band`` as ``(low, high)``: positive finite Hz or None, ``low < high``.

    A band envelope built by hand took ``'ab'`` for a band and NaN edges, which its
    ``to_dict`` wrote as no JSON. Its band is in the signal's Hz, above the envelope's
    own Nyquist frequency, so it is not checked against ``fs`` (as ``check_band`` does).
    """
    allowed = "pairs (low, high) of positive finite frequencies in Hz, low < high (one may be None)"
    edges = band.tolist() if isinstance(band, np.ndarray) and band.ndim == 1 else band
    if not isinstance(edges, tuple | list) or len(edges) != 2:
        raise invalid("band", allowed, band)
    try:
        low, high = (None if e is None else check_positive("band", e) for e in edges)
    except InvalidParameterError:
        raise invalid("band", allowed, band) from None
    if (low is None and high is None) or (low is not None and high is not None
                                          and not low < high):
        raise invalid("band", allowed, band)
    return low, high


def _band_bins(m: int, fs: float, band: tuple[float | None, float | None], order: int
               ) -> tuple[int, NDArray[np.float64]]:
    """Return the first bin and the gains of the bins of the band of an m-point rFFT.

    The band's bins are those whose gain is at least :data:`_BAND_FLOOR`; the gain
    falls monotonically on either side of the band, so its edges are found by
    root-finding and only the bins between them are evaluated.
    """
    low, high = band
    nyquist = fs / 2

    def excess(f: float) -> float:
        return float(_gain(np.array([f]), fs, band, order)[0]) - _BAND_FLOOR

    # the closed form squares tan(pi f / fs): it underflows below about 1e-154 of fs
    centre = high / 2 if low is None else (nyquist + low) / 2 if high is None \
        else math.sqrt(low * high)
    if not excess(centre) > 0:
        raise invalid("band", f"bands that float64 can resolve at fs = {fs:g} Hz", band)

    f_lo = 0.0 if low is None or excess(0.0) >= 0 else \
        _optimize.brentq(excess, 0.0, low, xtol=1e-9 * fs)
    f_hi = nyquist if high is None or excess(nyquist) >= 0 else \
        _optimize.brentq(excess, high, nyquist, xtol=1e-9 * fs)
    lo = max(0, math.floor(f_lo * m / fs) - 1)
    hi = min(m // 2, math.ceil(f_hi * m / fs) + 1) + 1
    gain = _gain(np.arange(lo, hi) * (fs / m), fs, band, order)
    keep = np.flatnonzero(gain >= _BAND_FLOOR)
    if keep.size == 0:  # a signal so short that no bin falls in the band
        raise invalid("band", f"bands holding a frequency bin of the {m}-point spectrum "
                      f"(bins {fs / m:g} Hz apart)", band)
    return lo + int(keep[0]), gain[keep[0]:keep[-1] + 1]


def band_envelope(x: ArrayLike, fs: float, band: Any, *, squared: bool = True,
                  fmax: float | None = None, order: int = 4, axis: int = -1) -> BandEnvelope:
    """Demodulate a band and return its (squared) envelope at a reduced rate.

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    fs : float
        Sample rate in Hz.
    band : (float or None, float or None)
        Demodulation band in Hz, as for :func:`envelope` (e.g. a kurtogram's
        ``demodulation_band``, unless that is None: the whole spectrum).
    squared : bool, optional
        Squared envelope (default True) or envelope.
    fmax : float, optional
        Highest envelope frequency to keep [Hz]. The envelope is then low-passed
        there (a brick wall on its spectrum) and sampled at about ``2 fmax``: give
        the highest order the spectra need times the highest rate of the fault
        phases, e.g. ``16 * max BPFI`` for orders up to 16, to order-track fewer
        samples. Default: all the band's envelope holds.
    order : int, optional
        Butterworth order of the band-pass (default 4).
    axis : int, optional
        Axis of the samples (default -1); the envelope has its samples last.

    Returns
    -------
    BandEnvelope

    Notes
    -----
    One real FFT of the signal: the bins of the band (where the zero-phase
    Butterworth gain of :func:`envelope` is above -60 dB), weighted by that gain
    and doubled (the analytic signal), are shifted to zero frequency and
    inverse-transformed on a short grid. The squared envelope of a band of
    ``K`` bins has content up to ``K`` bins, so ``2 K`` samples over the signal
    hold it without aliasing: the same squared envelope as :func:`envelope` at
    a rate of about twice the band's width (four times for the envelope, which
    is not band-limited). For a 51.2 kHz signal demodulated in a 4 kHz band that
    is 4 to 8 times fewer samples to order-track (the band's skirts count too).

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import band_envelope, envelope
    >>> fs = 20_000.0
    >>> t = np.arange(20_000) / fs
    >>> x = (1 + 0.5 * np.cos(2 * np.pi * 30 * t)) * np.cos(2 * np.pi * 4000 * t)
    >>> env = band_envelope(x, fs, (3000.0, 5000.0))
    >>> full = envelope(x, fs, band=(3000.0, 5000.0), squared=True)
    >>> k = np.arange(env.values.size // 4, 3 * env.values.size // 4)
    >>> ref = np.interp(env.times()[k], t, full)
    >>> print(f"{env.fs:.0f} Hz, {np.max(np.abs(env.values[k] - ref)):.0e}")
    8400 Hz, 2e-05
    """
    fs = check_fs(fs)
    lohi = check_band(band, fs)
    squared = check_bool("squared", squared)
    order = check_int("order", order, minimum=1)
    if fmax is not None:
        fmax = check_positive("fmax", fmax)
    arr, ax = signal_along(x, axis, min_samples=2)
    moved = np.moveaxis(arr, ax, -1)
    n = moved.shape[-1]
    m = _fft.next_fast_len(n, real=True)
    lo, gain = _band_bins(m, fs, lohi, order)
    k = gain.size
    # a float32 FFT of samples near 1e38 overflows; squares of 1e160 overflow, of 1e-170
    # underflow
    moved, exponent = scaled(moved, summable)
    spec = _fft.rfft(moved, m, axis=-1)[..., lo:lo + k] * gain
    # analytic signal: positive bins doubled, DC and Nyquist (no Hilbert part) not
    weight = np.full(k, 2.0)
    if lo == 0:
        weight[0] = 1.0
    if m % 2 == 0 and lo + k == m // 2 + 1:
        weight[-1] = 1.0
    spec *= weight
    length = _fft.next_fast_len((2 if squared else 4) * k)
    z = _fft.ifft(spec, length, axis=-1) * (length / m)
    env = z.real * z.real + z.imag * z.imag
    if not squared:
        np.sqrt(env, out=env)
    fs_env = fs * length / m
    kmax = None if fmax is None else math.floor(fmax * length / fs_env)
    if kmax is not None and kmax <= length // 2 - 1:  # brick wall at kmax, then resample
        short = _fft.next_fast_len(2 * kmax + 2, real=True)
        env = _fft.irfft(_fft.rfft(env, axis=-1)[..., :kmax + 1], short, axis=-1) \
            * (short / length)
        fs_env *= short / length
    keep = math.floor((n - 1) / fs * fs_env * (1 + 1e-12)) + 1  # up to the last input sample
    env = unscale(env, exponent, 2 if squared else 1, "squared envelope")
    return BandEnvelope(env[..., :keep], fs_env, lohi, squared)


def envelope_order_spectrum(x: ArrayLike, fs: float, phase: Phase, *, band: Any,
                            squared: bool = True, fmax: float | None = None,
                            samples_per_cycle: int = 64,
                            window: Any = "hann", nfft: int | None = None,
                            cycles_per_segment: int | None = None, overlap: float = 0.5,
                            detrend: bool = True, order: int = 4, spline_order: int = 3,
                            axis: int = -1) -> OrderSpectrum:
    """Envelope spectrum over orders of a fault's phase: demodulate in Hz, track in angle.

    The resonance a defect excites stays at fixed frequencies while the speeds
    move, so the band is demodulated in Hz (:func:`band_envelope`); the impacts
    follow the fault's phase, so the envelope is resampled on it
    (:func:`angular_resample`). A defect then shows at orders 1, 2, 3, ... of its
    own phase however both race speeds vary.

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    fs : float
        Sample rate in Hz.
    phase : array_like or callable
        The fault's phase [cycles]: one value per sample of ``x``, or a callable of
        time [s] such as ``lambda t: fault_phase(bearing, speed, "bpfo", t)``
        (:func:`cmtool.bearing.fault_phase`).
    band : (float or None, float or None)
        Demodulation band in Hz.
    squared : bool, optional
        Squared envelope (default True).
    fmax : float, optional
        Highest envelope frequency to keep [Hz] (see :func:`band_envelope`).
    samples_per_cycle : int, optional
        Angular samples per cycle of the phase (default 64: orders up to 32).
    window, nfft, cycles_per_segment, overlap : optional
        Segmenting and windowing, as for :func:`order_spectrum`.
    detrend : bool, optional
        Remove each segment's mean envelope (default True).
    order : int, optional
        Butterworth order of the band-pass (default 4).
    spline_order : {3, 1}, optional
        Interpolation of the envelope.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    OrderSpectrum
        ``kind='squared_envelope'`` or ``'envelope'``, scaled as
        :func:`envelope_spectrum`.

    Examples
    --------
    Impacts once per cycle of a chirped phase, ringing at 3 kHz:

    >>> import numpy as np
    >>> from cmtool.dsp import envelope_order_spectrum
    >>> fs = 20_000.0
    >>> t = np.arange(100_000) / fs
    >>> phase = 30.0 * t + 3.0 * t**2              # 30 -> 60 impacts/s
    >>> since = (phase % 1.0) / (30.0 + 6.0 * t)   # time since the last impact
    >>> x = np.exp(-since / 2e-3) * np.sin(2 * np.pi * 3000 * since)
    >>> s = envelope_order_spectrum(x, fs, phase, band=(2000.0, 4000.0))
    >>> print(f"{s.peak_near(1.0, 0.2).freq:.3f}")
    1.000
    """
    arr, _ = signal_along(x, axis, min_samples=4)  # the angular resampling needs 4
    env = band_envelope(arr, fs, band, squared=squared, fmax=fmax, order=order, axis=axis)
    if env.values.shape[-1] < 4:  # the band's rate is so low that 4 samples hold fewer
        raise invalid("x", "signals long enough for 4 samples of the band envelope",
                      f"a signal of {arr.shape[axis]} samples, whose envelope at "
                      f"{env.fs:.4g} Hz holds {env.values.shape[-1]}")
    if not callable(phase):  # sampled with x: carry it to the envelope's times
        t = np.arange(np.shape(x)[axis]) / float(fs)  # x and fs were checked above
        phase = np.interp(env.times(), t, phase_values(phase, t))
    return env.order_spectrum(phase, samples_per_cycle=samples_per_cycle, window=window,
                              nfft=nfft, cycles_per_segment=cycles_per_segment,
                              overlap=overlap, detrend=detrend, spline_order=spline_order)
