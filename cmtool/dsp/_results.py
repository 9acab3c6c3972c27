"""Result types of the DSP toolkit: Spectrum, Peak, Kurtogram, Band and harmonic families."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from .._frozen import FrozenValue, ReadOnlyArrays
from .._json import json_float
from .._validation import (
    check_finite_number,
    check_int,
    check_positive,
    check_sequence_of,
    invalid,
    real_array,
)
from .._validation import check_real as _real

__all__ = ["Band", "HarmonicFamily", "HarmonicLine", "Kurtogram", "Peak", "Spectrum"]

SpectrumKind = Literal["amplitude", "envelope", "squared_envelope"]
_KINDS = ("amplitude", "envelope", "squared_envelope")


def _number(value: float | None) -> float | None:
    """Return a float for JSON: None for NaN and Inf (strict JSON has neither), else exact.

    17 significant digits give back every float64, so finite values are not rounded.
    """
    return json_float(value, 17)


def _numbers(values: NDArray[np.float64]) -> list[Any]:
    """Return ``values`` as (nested) lists for JSON: None for NaN and Inf, as :func:`_number`."""
    if np.all(np.isfinite(values)):
        return values.tolist()
    return np.where(np.isfinite(values), values, None).tolist()


def _readonly(name: str, values: Any) -> NDArray[np.float64]:
    """Return a read-only float64 copy, so that a frozen result cannot change under its user.

    Built by hand too: text (``['1']``) and None were read as numbers and NaN, complex
    values and ragged lists raised numpy's own TypeError and ValueError.
    """
    arr = real_array(name, values, "arrays of real numbers", finite=False)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, slots=True, eq=False)  # a value: FrozenValue
class Peak(FrozenValue):
    """A spectral peak located by quadratic interpolation.

    Attributes
    ----------
    freq : float
        Interpolated frequency in Hz.
    amplitude : float
        Interpolated amplitude, in the unit of the spectrum.
    index : int
        Index of the spectrum bin nearest to the peak (the local maximum).
    """

    freq: float
    amplitude: float
    index: int

    def __post_init__(self) -> None:
        # built by hand too: numpy numbers are no JSON numbers in to_dict()
        object.__setattr__(self, "freq", _real("freq", self.freq))
        object.__setattr__(self, "amplitude", _real("amplitude", self.amplitude))
        object.__setattr__(self, "index", check_int("index", self.index, minimum=0))

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-safe dict (None for a NaN or infinite number)."""
        return {"freq": _number(self.freq), "amplitude": _number(self.amplitude),
                "index": self.index}


@dataclass(frozen=True, slots=True, eq=False)  # a value: FrozenValue
class Spectrum(ReadOnlyArrays, FrozenValue):
    """A one-sided amplitude spectrum (plain, envelope or squared envelope).

    Scaling: a sinusoidal component ``A cos(2 pi f t)`` (in the plain signal, the
    envelope or the squared envelope according to ``kind``) shows as a line of
    height ``A`` at ``f``, whatever the window and zero padding; the DC bin shows
    the mean. Windowed lines are a few bins wide; :meth:`peak_near` recovers the
    height between bins.

    Attributes
    ----------
    freqs : ndarray, shape (n_freqs,)
        Bin frequencies in Hz, ``k * fs / nfft``; read-only.
    amplitude : ndarray, shape (..., n_freqs)
        Amplitude per bin (unit of the signal, or of its envelope / squared envelope);
        1-D for a 1-D signal; read-only.
    kind : {'amplitude', 'envelope', 'squared_envelope'}
        What was transformed.
    fs : float
        Sample rate of the signal in Hz.
    nfft : int
        FFT length (samples per segment, after zero padding).
    n_averages : int
        Number of segments averaged (1 unless Welch-averaged).

    Notes
    -----
    A spectrum is a value, as every cmtool result is: equal to a spectrum with
    the same fields (arrays compared whole, NaN equal to NaN), such as its pickled
    copy. It holds arrays, so it is not hashable.
    """

    __hash__ = None  # type: ignore[assignment]  # it holds arrays

    freqs: NDArray[np.float64]
    amplitude: NDArray[np.float64]
    kind: SpectrumKind
    fs: float
    nfft: int
    n_averages: int = 1

    def __post_init__(self) -> None:
        freqs = _readonly("freqs", self.freqs)
        amplitude = _readonly("amplitude", self.amplitude)
        if freqs.ndim != 1 or amplitude.ndim < 1 or amplitude.shape[-1] != freqs.shape[0]:
            raise invalid("amplitude", "arrays whose last axis matches freqs",
                          f"shapes {amplitude.shape} and {freqs.shape}")
        # built by hand too: peak_near, noise_floor and band search the bins by bisection,
        # so descending or NaN frequencies gave a wrong peak or a wrong refusal silently
        if not (np.all(np.isfinite(freqs)) and np.all(freqs[1:] > freqs[:-1])):
            raise invalid("freqs", "finite frequencies in increasing order",
                          f"an array of shape {freqs.shape} that is not")
        if self.kind not in _KINDS:
            raise invalid("kind", ", ".join(repr(k) for k in _KINDS), self.kind)
        object.__setattr__(self, "freqs", freqs)
        object.__setattr__(self, "amplitude", amplitude)
        object.__setattr__(self, "fs", check_positive("fs", self.fs))
        # an nfft of 0 made df (and repr) divide by zero; numpy ints are no JSON numbers
        object.__setattr__(self, "nfft", check_int("nfft", self.nfft, minimum=1))
        object.__setattr__(self, "n_averages", check_int("n_averages", self.n_averages,
                                                         minimum=1))

    @property
    def df(self) -> float:
        """Bin spacing ``fs / nfft`` in Hz."""
        return self.fs / self.nfft

    def _require_1d(self) -> None:
        if self.amplitude.ndim != 1:
            raise invalid("spectrum", "1-D spectra (use .select(i) on a multichannel "
                          "spectrum first)", f"amplitude of shape {self.amplitude.shape}")

    def select(self, index: int | tuple[int, ...]) -> Spectrum:
        """Return the 1-D spectrum of one signal of a multichannel spectrum."""
        try:
            amp = self.amplitude[index]
        except (IndexError, TypeError):  # beyond the channels, or not an index (numpy's)
            raise invalid("index", f"indices that select one spectrum of the "
                          f"{self.amplitude.shape[:-1]} signals", index) from None
        if amp.ndim != 1:
            raise invalid("index", "indices that select one spectrum", index)
        return Spectrum(self.freqs, amp, self.kind, self.fs, self.nfft, self.n_averages)

    def peak_near(self, freq: float, tol: float) -> Peak:
        """Largest local maximum within ``freq +- tol`` Hz, interpolated.

        A local maximum is a bin not lower than its two neighbours. Its frequency and
        amplitude come from the parabola through the log amplitudes of the three bins
        (exact for a Gaussian peak; for a Hann-windowed line the amplitude is at most 4%
        high and the frequency within 0.02 bin; a boxcar window needs zero padding, as
        it reads up to 27% low between bins); bins of zero amplitude fall back to the
        linear parabola. When the window holds no local maximum (a monotonic slope),
        the largest bin is returned as is.

        Parameters
        ----------
        freq : float
            Target frequency in Hz.
        tol : float
            Half width of the search window in Hz (> 0); at least the nearest bin is
            searched.

        Returns
        -------
        Peak

        Examples
        --------
        >>> import numpy as np
        >>> from cmtool.dsp import amplitude_spectrum
        >>> fs = 1000.0
        >>> x = 2.0 * np.cos(2 * np.pi * 123.4 * np.arange(1000) / fs)
        >>> p = amplitude_spectrum(x, fs, nfft=8000).peak_near(123.0, 3.0)  # zero padded
        >>> print(f"{p.freq:.2f} {p.amplitude:.2f}")
        123.40 2.00
        """
        from ._peaks import _peak_near

        self._require_1d()
        return _peak_near(self.freqs, self.amplitude, freq, tol)

    def noise_floor(self, freq: float, *, width: float, exclude: float | None = None) -> float:
        """Robust local noise floor: median amplitude of the bins around ``freq``.

        The bins in ``[freq - width/2, freq + width/2]`` are used, except those within
        ``exclude`` Hz of ``freq`` (default: 3 bins), so that the line at ``freq`` does
        not raise its own floor. For a noise-only spectrum the median of the Rayleigh
        distributed bin amplitudes is 0.94 times their mean.

        Parameters
        ----------
        freq : float
            Centre frequency in Hz.
        width : float
            Total width of the band in Hz (> 0).
        exclude : float, optional
            Half width in Hz of the excluded centre.

        Returns
        -------
        float
            The median amplitude; NaN if no bin is left.

        Examples
        --------
        >>> import numpy as np
        >>> from cmtool.dsp import amplitude_spectrum
        >>> rng = np.random.default_rng(0)
        >>> s = amplitude_spectrum(rng.standard_normal(100_000), 1000.0, window="boxcar")
        >>> print(f"{s.noise_floor(200.0, width=50.0) / (2 * np.sqrt(np.pi / 4e5)):.1f}")
        0.9
        """
        from ._peaks import _noise_floor

        self._require_1d()
        return _noise_floor(self.freqs, self.amplitude, freq, width, exclude)

    def band(self, fmin: float, fmax: float) -> Spectrum:
        """Return the part of the spectrum with ``fmin <= freqs <= fmax``.

        Examples
        --------
        >>> import numpy as np
        >>> from cmtool.dsp import amplitude_spectrum
        >>> s = amplitude_spectrum(np.ones(100), 100.0).band(10.0, 20.0)
        >>> print(s.freqs[0], s.freqs[-1])
        10.0 20.0
        """
        fmin = check_finite_number("fmin", fmin)
        fmax = check_finite_number("fmax", fmax)
        if fmax < fmin:
            raise invalid("fmax", f"numbers >= fmin = {fmin}", fmax)
        keep = (self.freqs >= fmin) & (self.freqs <= fmax)
        return Spectrum(self.freqs[keep], self.amplitude[..., keep], self.kind, self.fs,
                        self.nfft, self.n_averages)

    def plot(self, ax: Any = None, **kwargs: Any) -> Any:
        """Plot the spectrum with :func:`cmtool.plotting.plot_spectrum`; returns the axes."""
        from ..plotting import plot_spectrum

        return plot_spectrum(self, ax=ax, **kwargs)

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-safe dict (lists of floats; None for a NaN or infinite value)."""
        return {"kind": self.kind, "fs": self.fs, "nfft": self.nfft,
                "n_averages": self.n_averages, "freqs": _numbers(self.freqs),
                "amplitude": _numbers(self.amplitude)}

    def __repr__(self) -> str:
        return (f"Spectrum(kind={self.kind!r}, n_freqs={self.freqs.size}, df={self.df:.4g} Hz, "
                f"fs={self.fs:g}, nfft={self.nfft}, n_averages={self.n_averages})")


@dataclass(frozen=True, slots=True, eq=False)  # a value: FrozenValue
class Band(FrozenValue):
    """A frequency band of the kurtogram.

    Attributes
    ----------
    center : float
        Centre frequency in Hz.
    bandwidth : float
        Width in Hz.
    level : float
        Kurtogram level (0, 1, 1.6, 2, 2.6, ...): ``bandwidth = fs / 2**(level + 1)``.
    kurtosis : float
        Spectral kurtosis of the band's complex envelope (0 for Gaussian noise).
    """

    center: float
    bandwidth: float
    level: float
    kurtosis: float

    def __post_init__(self) -> None:
        # built by hand too: a bandwidth of 0 divided by zero, numpy numbers failed in json
        object.__setattr__(self, "center", check_finite_number("center", self.center))
        object.__setattr__(self, "bandwidth", check_positive("bandwidth", self.bandwidth))
        object.__setattr__(self, "level", check_finite_number("level", self.level))
        object.__setattr__(self, "kurtosis", _real("kurtosis", self.kurtosis))

    @property
    def band(self) -> tuple[float, float]:
        """``(low, high)`` edges in Hz."""
        return (self.center - self.bandwidth / 2, self.center + self.bandwidth / 2)

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-safe dict (None for a NaN or infinite number)."""
        return {"center": self.center, "bandwidth": self.bandwidth, "level": self.level,
                "kurtosis": _number(self.kurtosis), "band": list(self.band)}


@dataclass(frozen=True, slots=True, eq=False)  # a value: FrozenValue
class Kurtogram(ReadOnlyArrays, FrozenValue):
    """Fast kurtogram (Antoni 2007): spectral kurtosis over the 1/3-binary tree of bands.

    Attributes
    ----------
    levels : ndarray, shape (n_levels,)
        Level of each row: ``0, 1, 1.585, 2, 2.585, ..., nlevel``; row ``i`` splits
        ``[0, fs/2]`` into bands of width ``fs / 2**(levels[i] + 1)``.
    freqs : ndarray, shape (n_columns,)
        Centre frequencies in Hz of the finest grid, ``3 * 2**nlevel`` columns.
    kurtosis : ndarray, shape (n_levels, n_columns)
        Spectral kurtosis; each band's value is repeated over the columns it covers.
    best_band : Band
        The band of largest kurtosis (ties: the coarsest level, then lowest frequency);
        :attr:`demodulation_band` gives it as the ``band`` of the envelope spectra.
    fs : float
        Sample rate in Hz.

    Notes
    -----
    A value, not hashable, as :class:`Spectrum`.
    """

    __hash__ = None  # type: ignore[assignment]  # it holds arrays

    levels: NDArray[np.float64]
    freqs: NDArray[np.float64]
    kurtosis: NDArray[np.float64]
    best_band: Band
    fs: float

    def __post_init__(self) -> None:
        for name in ("levels", "freqs", "kurtosis"):
            object.__setattr__(self, name, _readonly(name, getattr(self, name)))
        # built by hand too: a 1-D kurtosis failed only in plot(), in matplotlib's
        # "Invalid shape", and in level_bands(), in numpy's IndexError
        levels, freqs, kurtosis = self.levels, self.freqs, self.kurtosis
        if levels.ndim != 1 or freqs.ndim != 1 or kurtosis.shape != (levels.size, freqs.size):
            raise invalid("kurtosis", "arrays of shape (levels.size, freqs.size), with levels "
                          "and freqs 1-D", f"shapes {kurtosis.shape}, {levels.shape} and "
                          f"{freqs.shape}")
        if not isinstance(self.best_band, Band):
            raise invalid("best_band", "Band objects", type(self.best_band).__name__)
        object.__setattr__(self, "fs", check_positive("fs", self.fs))
        # built by hand too: a band beyond [0, fs/2] (centre -375 Hz, or 1e308 Hz at
        # fs = 1000 Hz) gave a demodulation_band that the envelope spectra refuse
        low, high = self.best_band.band
        hair = 1e-9 * self.fs  # fast_kurtogram's edges at 0 and fs/2, to rounding
        if not (-hair <= low and high <= self.fs / 2 + hair):
            raise invalid("best_band", f"bands within [0, fs/2] = [0, {self.fs / 2:g}] Hz",
                          self.best_band)

    @property
    def demodulation_band(self) -> tuple[float | None, float | None] | None:
        """The best band as the ``band`` of :func:`envelope_spectrum` and its peers.

        :attr:`Band.band` of a band at either end of the spectrum has an edge at 0 or at
        ``fs / 2`` (a hair above it, by rounding), which a Butterworth band-pass cannot
        have and ``band`` refuses: such an edge is None here (a high-pass or low-pass),
        and the whole spectrum (level 0) is None, no band-pass at all.

        Examples
        --------
        >>> import numpy as np
        >>> from cmtool.dsp import Band, Kurtogram
        >>> kg = Kurtogram(np.zeros(2), np.zeros(6), np.zeros((2, 6)),
        ...                Band(center=375.0, bandwidth=250.0, level=1.0, kurtosis=2.0), 1000.0)
        >>> kg.best_band.band, kg.demodulation_band
        ((250.0, 500.0), (250.0, None))
        """
        b = self.best_band
        low, high = b.band
        n_bands = self.fs / 2 / b.bandwidth
        if not np.isfinite(n_bands):  # a bandwidth of 1e-320 Hz (round() of inf raised)
            return low, high  # a band of no width is at neither end
        n_bands = round(n_bands)
        index = round(b.center / b.bandwidth - 0.5)
        edges = (None if index <= 0 else low, None if index >= n_bands - 1 else high)
        return None if edges == (None, None) else edges

    def level_bands(self, row: int) -> tuple[NDArray[np.float64], float, NDArray[np.float64]]:
        """Band centres (Hz), bandwidth (Hz) and kurtosis of the bands of row ``row``."""
        rows = self.levels.size  # an IndexError of numpy beyond them; True read as row 1
        row = check_int("row", row, minimum=-rows, maximum=rows - 1)
        level = float(self.levels[row])
        n_bands = int(round(2 ** level))
        bandwidth = self.fs / 2 / n_bands
        centres = (np.arange(n_bands) + 0.5) * bandwidth
        step = self.freqs.size // n_bands
        return centres, bandwidth, self.kurtosis[row, ::step].copy()

    def plot(self, ax: Any = None, **kwargs: Any) -> Any:
        """Plot with :func:`cmtool.plotting.plot_kurtogram`; returns the axes."""
        from ..plotting import plot_kurtogram

        return plot_kurtogram(self, ax=ax, **kwargs)

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-safe dict (None for a NaN or infinite value)."""
        return {"fs": self.fs, "levels": _numbers(self.levels), "freqs": _numbers(self.freqs),
                "kurtosis": _numbers(self.kurtosis), "best_band": self.best_band.to_dict()}

    def __repr__(self) -> str:
        b = self.best_band
        return (f"Kurtogram(n_levels={self.levels.size}, best_band=(center={b.center:.1f} Hz, "
                f"bandwidth={b.bandwidth:.1f} Hz, level={b.level:.3g}, "
                f"kurtosis={b.kurtosis:.3g}))")


@dataclass(frozen=True, slots=True, eq=False)  # a value: FrozenValue
class HarmonicLine(FrozenValue):
    """One line of a harmonic family: a harmonic (``sideband == 0``) or a sideband.

    Attributes
    ----------
    order : int
        Harmonic number ``k`` (1 is the fundamental).
    sideband : int
        0 for the harmonic itself, ``+-m`` for the ``m``-th sideband above / below it.
    target : float
        Expected frequency ``k * f0 + sideband * spacing`` in Hz.
    peak : Peak
        The peak found within ``target +- tol``.
    floor : float
        Local noise floor at the peak (:meth:`Spectrum.noise_floor`).
    snr : float
        ``peak.amplitude / floor`` (a ratio, not dB; inf when the floor is 0).
    """

    order: int
    sideband: int
    target: float
    peak: Peak
    floor: float
    snr: float

    def __post_init__(self) -> None:
        # built by hand too: numpy numbers are no JSON numbers in to_dict(), a peak of
        # None failed there (AttributeError) and an snr of '2' in snr_db (numpy's TypeError)
        object.__setattr__(self, "order", check_int("order", self.order, minimum=1))
        object.__setattr__(self, "sideband", check_int("sideband", self.sideband))
        for name in ("target", "floor", "snr"):
            object.__setattr__(self, name, _real(name, getattr(self, name)))
        if not isinstance(self.peak, Peak):
            raise invalid("peak", "Peak objects", type(self.peak).__name__)

    @property
    def snr_db(self) -> float:
        """``20 log10(snr)``."""
        with np.errstate(divide="ignore"):
            return float(20 * np.log10(self.snr))

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-safe dict.

        ``floor`` and ``snr`` are None where they are NaN (no bin left for the floor,
        or no line over a zero floor) or infinite (a line over a zero floor): strict
        JSON has no such numbers.
        """
        return {"order": self.order, "sideband": self.sideband, "target": self.target,
                "peak": self.peak.to_dict(), "floor": _number(self.floor),
                "snr": _number(self.snr)}


@dataclass(frozen=True, slots=True, eq=False)  # a value: FrozenValue
class HarmonicFamily(FrozenValue):
    """Harmonics of ``f0`` (and sidebands spaced by ``spacing``) found in a spectrum.

    Attributes
    ----------
    f0 : float
        Fundamental in Hz.
    spacing : float or None
        Sideband spacing in Hz (None: no sidebands searched).
    tol : float
        Search half width in Hz.
    lines : tuple of HarmonicLine
        Every line searched, ordered by harmonic then sideband; targets above the
        spectrum's highest frequency are left out.
    """

    f0: float
    spacing: float | None
    tol: float
    lines: tuple[HarmonicLine, ...]

    def __post_init__(self) -> None:
        # built by hand too: a float32 f0 is no JSON number in to_dict(), and a line that
        # is no HarmonicLine failed there (AttributeError)
        object.__setattr__(self, "f0", check_positive("f0", self.f0))
        if self.spacing is not None:
            object.__setattr__(self, "spacing", check_positive("spacing", self.spacing))
        object.__setattr__(self, "tol", check_positive("tol", self.tol))
        object.__setattr__(self, "lines", check_sequence_of("lines", self.lines, HarmonicLine))

    @property
    def harmonics(self) -> tuple[HarmonicLine, ...]:
        """The lines at ``k * f0`` (no sidebands)."""
        return tuple(line for line in self.lines if line.sideband == 0)

    @property
    def sidebands(self) -> tuple[HarmonicLine, ...]:
        """The sideband lines."""
        return tuple(line for line in self.lines if line.sideband != 0)

    @property
    def amplitudes(self) -> NDArray[np.float64]:
        """Peak amplitude of each harmonic (no sidebands)."""
        return np.array([line.peak.amplitude for line in self.harmonics])

    @property
    def snr(self) -> NDArray[np.float64]:
        """SNR (ratio) of each harmonic (no sidebands)."""
        return np.array([line.snr for line in self.harmonics])

    @property
    def total_amplitude(self) -> float:
        """Sum of the harmonic amplitudes (sidebands excluded)."""
        return float(self.amplitudes.sum())

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-safe dict."""
        return {"f0": self.f0, "spacing": self.spacing, "tol": self.tol,
                "lines": [line.to_dict() for line in self.lines]}
