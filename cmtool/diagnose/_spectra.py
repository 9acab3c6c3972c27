"""Demodulation bands and their squared-envelope spectra, normalised to the local floor.

A localized defect excites the structure's resonances with one impulse per
passage; where those resonances are is a property of the machine, unknown in
advance. So every band of Antoni's 1/3-binary tree (the layout of the fast
kurtogram) down to a minimum width is demodulated, and each band's
squared-envelope spectrum is divided by its running median: the ratio ``R``
is about 1 in the noise whatever the sensor, unit or gain, and a line's ``R``
is its height over the recording's own floor.

The spectra are computed from one FFT of each segment: the bins of a band
(with raised-cosine edges) are moved to baseband and inverse-transformed at a
rate just high enough for the envelope frequencies of interest, which costs
about one FFT per level of the tree. A recording longer than one segment is
Welch-averaged over non-overlapping segments, so the memory does not grow
with its length.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import fft as _fft

from .._frozen import ReadOnlyArrays
from ..dsp._common import array_cache, wrap_margin

__all__ = ["BandSpectrum", "band_spectra", "demodulation_bands", "resampled_band_spectra"]

_EDGE = 0.125  # raised-cosine transition on each side, as a fraction of the bandwidth


@dataclass(frozen=True, slots=True, eq=False)
class BandSpectrum(ReadOnlyArrays):
    """The squared-envelope spectrum of one demodulation band (its arrays read-only).

    Attributes
    ----------
    band : tuple of float
        Pass band ``(low, high)`` [Hz].
    df : float
        Bin spacing [Hz]; bin ``k`` is at ``k * df``.
    ratio : ndarray
        Power over the running median of the power (about 1 in noise).
    floor : ndarray
        The running median the ratio divides by (units of the squared envelope,
        for the plot).
    segments : int
        Number of segments averaged.
    kurtosis : float
        Excess kurtosis of the band's complex envelope (0 for Gaussian noise).
    """

    band: tuple[float, float]
    df: float
    ratio: NDArray[np.float64]
    floor: NDArray[np.float64]
    segments: int
    kurtosis: float

    def __post_init__(self) -> None:
        # a diagnosis hands the deciding one to its user (DiagnosisResult.spectrum)
        self.ratio.setflags(write=False)
        self.floor.setflags(write=False)

    @property
    def freqs(self) -> NDArray[np.float64]:
        """Bin frequencies [Hz]."""
        return np.arange(self.ratio.size) * self.df


def demodulation_bands(fs: float, low: float, min_width: float,
                       max_level: int) -> list[tuple[float, float]]:
    """Bands of the 1/3-binary tree on ``[0, fs/2]`` (Antoni 2007), widest first.

    Level ``k`` splits the half band into ``2**k`` bands, the intermediate
    level into ``3 * 2**(k-1)``. A band is kept when, after raising its low
    edge to ``low`` and capping its high edge at 0.98 of Nyquist, it is at
    least ``min_width`` wide and keeps at least half its nominal width.
    """
    nyq = fs / 2
    counts = sorted(c for c in ({2 ** k for k in range(max_level + 1)} |
                                {3 * 2 ** (k - 1) for k in range(1, max_level + 1)})
                    if c <= 2 ** max_level)
    out: list[tuple[float, float]] = []
    for nb in counts:
        width = nyq / nb
        if width < min_width:
            break
        for j in range(nb):
            lo, hi = max(j * width, low), min((j + 1) * width, 0.98 * nyq)
            if hi - lo >= max(0.5 * width, min_width):
                out.append((float(lo), float(hi)))
    return out


# a band's edges depend on the band, the resolution and the sample rate, not on the speed
# (only each level's lowest band follows it): the next call at another speed reuses them
@functools.lru_cache(maxsize=256)
def _edge_gains(i0: int, i1: int, df: float, lo: float, hi: float
                ) -> tuple[int, NDArray[np.float32], int, NDArray[np.float32]]:
    """Raised-cosine edges of ``_EDGE`` of the bandwidth on each side of a flat pass band.

    For bins ``i0 .. i1``: the number of rising bins and their gains, the
    offset where the falling edge starts and its gains (gain 1 between).
    """
    edge = _EDGE * (hi - lo)
    n_up = max(0, min(i1 + 1, int(math.ceil((lo + edge) / df))) - i0)
    start = max(0, min(i1 + 1, int(math.ceil((hi - edge) / df))) - i0)
    up = (i0 + np.arange(n_up)) * df
    down = (i0 + np.arange(start, i1 - i0 + 1)) * df
    g_up = 0.5 - 0.5 * np.cos(np.pi * np.clip((up - (lo - edge)) / (2 * edge), 0, 1))
    g_down = 0.5 - 0.5 * np.cos(np.pi * np.clip(((hi + edge) - down) / (2 * edge), 0, 1))
    g_up, g_down = g_up.astype(np.float32), g_down.astype(np.float32)
    g_up.setflags(write=False)
    g_down.setflags(write=False)
    return n_up, g_up, start, g_down


#: Bytes of Hann windows kept (96 MiB): the envelope lengths of a long recording's 60 s
#: segments, reused by each segment, take 15.7 MiB at 25.6 kHz, 32.8 MiB at 51.2 kHz and
#: 64.0 MiB at 100 kHz (12, 16 and 19 lengths, one channel); with 16 MiB the windows of a
#: 51.2 kHz hour were made again for every segment, 81 s against 68 s. 64 entries alone had
#: no bound in bytes.
_HANN_CACHE_BYTES = 96 << 20


@array_cache(_HANN_CACHE_BYTES, 64)
def _hann(n: int) -> NDArray[np.float32]:
    w = np.hanning(n).astype(np.float32)
    w.setflags(write=False)
    return w


def _running_median(p: NDArray[np.float64], half: int) -> NDArray[np.float64]:
    """Median along the last axis over about ``2 half + 1`` bins, from half-overlapping blocks."""
    block = max(2 * half, 8)
    step = block // 2
    n = p.shape[-1]
    if n <= block:
        return np.broadcast_to(np.median(p, axis=-1, keepdims=True), p.shape).copy()
    starts = np.arange(0, n - block + 1, step)
    med = _block_medians(p, step, len(starts))
    if len(starts) == 1:
        return np.broadcast_to(med, p.shape).copy()
    # linear between the blocks' centres, constant beyond the first and last: np.interp's
    # arithmetic, for every row at once. The centres are bins step, 2 step, ... (a block is
    # two steps): the bins from centre k on are (blocks, step), each its centre's value plus
    # the slope times its offset, with no gather
    k = len(starts)
    slope = np.diff(med, axis=-1) / step
    out = np.empty_like(p)
    inner = slope[..., None] * np.arange(step, dtype=np.float64) + med[..., :-1, None]
    out[..., step:k * step] = inner.reshape(*p.shape[:-1], (k - 1) * step)
    out[..., :step + 1] = med[..., :1]
    out[..., k * step:] = med[..., -1:]
    return out


def _block_medians(p: NDArray[np.float64], s: int, n_blocks: int) -> NDArray[np.float64]:
    """Median of each block of ``2 s`` bins starting at ``0, s, 2 s, ...``, along the last axis.

    Each block is two consecutive half-blocks: every half-block is sorted
    once (short rows sort fast), and the two middle values of a block are
    found by a binary search over how many of its ``s`` smallest come from
    the first half. Exactly the median (the mean of the two middle values).
    """
    # one copy of the half-blocks, sorted in place
    halves = np.array(p[..., :(n_blocks + 1) * s]).reshape(*p.shape[:-1], n_blocks + 1, s)
    halves.sort(axis=-1)
    a, b = halves[..., :-1, :], halves[..., 1:, :]

    def at(x: NDArray[np.float64], j: NDArray[np.int64]) -> NDArray[np.float64]:
        return np.take_along_axis(x, np.clip(j, 0, s - 1)[..., None], axis=-1)[..., 0]

    # i from a and s - i from b are the s smallest where a[i] >= b[s - i - 1]: the
    # least such i (a[i] grows with i, b[s - i - 1] falls)
    lo = np.zeros(a.shape[:-1], dtype=np.int64)
    hi = np.full(a.shape[:-1], s, dtype=np.int64)
    while np.any(lo < hi):
        i = (lo + hi) // 2
        more = (at(a, i) < at(b, s - i - 1)) & (lo < hi)
        lo = np.where(more, i + 1, lo)
        hi = np.where(~more & (lo < hi), i, hi)
    lower = np.maximum(np.where(lo > 0, at(a, lo - 1), -np.inf),
                       np.where(lo < s, at(b, s - lo - 1), -np.inf))
    upper = np.minimum(np.where(lo < s, at(a, lo), np.inf),
                       np.where(lo > 0, at(b, s - lo), np.inf))
    return (lower + upper) / 2


def _segments(x: NDArray[np.float64] | object, n: int, seg: int) -> Iterator[NDArray[np.float64]]:
    for a in range(0, n - seg + 1, seg):
        yield np.asarray(x[a:a + seg], dtype=np.float64)  # type: ignore[index]


def band_spectra(x: NDArray[np.float64] | object, fs: float, bands: Sequence[tuple[float, float]],
                 *, f_max: float, floor_hz: float, n: int | None = None,
                 segment: int | None = None,
                 transform: Callable[[NDArray[np.float64]], NDArray[np.float64]] | None = None
                 ) -> list[BandSpectrum]:
    """Squared-envelope spectra of ``x`` in each band, up to ``f_max``, and their floors.

    Parameters
    ----------
    x : ndarray or sliceable
        The signal (a lazy sliceable works: it is read segment by segment).
    fs : float
        Sample rate [Hz].
    bands : sequence of (low, high)
    f_max : float
        Highest envelope frequency needed [Hz].
    floor_hz : float
        Half-width of the running median that makes the floor [Hz] (at least 10 bins).
    n : int, optional
        Number of samples (``len(x)`` by default).
    segment : int, optional
        Segment length in samples (default: the whole signal, one segment).
    transform : callable, optional
        Applied to each segment before its FFT (the channel's normalisation).
    """
    n = len(x) if n is None else n  # type: ignore[arg-type]
    seg = n if segment is None or segment >= n else int(segment)
    m = int(math.ceil(f_max * seg / fs)) + 2

    def own_spectra(env: NDArray[np.float32]) -> NDArray[np.float64]:
        env *= _hann(env.shape[-1])
        return np.square(np.abs(_fft.rfft(env, axis=-1)[:, :m]), dtype=np.float64)[None]

    return _spectra(x, fs, bands, f_max, floor_hz, n, seg, transform, own_spectra, 1)[0]


# A run-up from 40 to 100 % of speed makes a stationary vibration's envelope power change
# about 40 times (power ~ speed^4), which alone gives an excess kurtosis of 1.4 over the
# record; over a sixteenth of it the speed changes by at most about 6 %, and the bias of a
# piece stays below 0.1 (reasoning, not chosen on data).
_KURTOSIS_PIECES = 16


def resampled_band_spectra(x: NDArray[np.float64], fs: float,
                           bands: Sequence[tuple[float, float]],
                           resample: Callable[[NDArray[np.float32]], NDArray[np.float64]],
                           domains: int, *, f_max: float, f_envelope: float, floor_hz: float
                           ) -> list[list[BandSpectrum]]:
    """Like :func:`band_spectra`, each band's squared envelope read in other domains.

    ``resample(env)`` returns, for the band's mean-free squared envelope over
    the whole signal (uniform in time), the power spectra of its resampled
    versions, one row per domain, each over the same bins as the time
    domain's (``df = fs / n``, up to ``f_max``); the envelope is computed at a
    rate that keeps it free of aliases up to ``f_envelope`` [Hz]. Returns one
    list of spectra per domain; the envelope kurtosis is the time domain's,
    the mean over :data:`_KURTOSIS_PIECES` consecutive pieces of the signal,
    each with its own power: a vibration whose level follows the speed is
    not impulsive for that.
    """
    n = len(x)

    def resampled(env: NDArray[np.float32]) -> NDArray[np.float64]:
        return np.stack([resample(row) for row in env], axis=1)

    return _spectra(x, fs, bands, f_max, floor_hz, n, n, None, resampled, domains,
                    f_envelope=f_envelope, pieces=_KURTOSIS_PIECES)


def _mean_kurtosis(env: NDArray[np.float32], pieces: int) -> float:
    """Mean excess kurtosis of a complex envelope's power over consecutive pieces."""
    k = []
    for part in np.array_split(env.astype(np.float64), pieces):
        m1 = float(part.mean())
        if m1 > 0:
            k.append(float(np.dot(part, part)) / part.size / m1 ** 2 - 2.0)
    return float(np.mean(k)) if k else 0.0


def _spectra(x: Any, fs: float, bands: Sequence[tuple[float, float]], f_max: float,
             floor_hz: float, n: int, seg: int, transform: Any,
             powers: Callable[[NDArray[np.float32]], NDArray[np.float64]], domains: int,
             f_envelope: float | None = None, pieces: int = 1) -> list[list[BandSpectrum]]:
    df_x = fs / seg
    m = int(math.ceil(f_max / df_x)) + 2
    sums = np.zeros((domains, len(bands), m))
    moments = np.zeros((len(bands), 2))
    piece_kurt = np.zeros(len(bands))
    layout = _layout(float(fs), seg, tuple(map(tuple, bands)),
                     float(f_max if f_envelope is None else max(f_max, f_envelope)))
    batches = _batches(layout)
    # the ringing of the segment's wrap-around is no impulse: left out of the kurtosis
    margins = [wrap_margin(2.0 * _EDGE * (hi - lo), nd, seg / fs)
               for (lo, hi), (_, _, nd, _) in zip(bands, layout, strict=True)]
    if next(_visits) % 2:
        batches = batches[::-1]
    count = 0
    # one buffer for every batch (each a view of its start), filled and zero-padded row by row
    pool = np.empty(max(len(rows) * nd for rows, nd in batches), dtype=np.complex64)
    for block in _segments(x, n, seg):
        if transform is not None:
            block = transform(block)
        block = block - block.mean()
        # single precision: the spectra are ratios over a floor, 1e-7 is far below any line
        spec = _fft.rfft(block.astype(np.float32))
        count += 1
        for rows, nd in batches:
            # the bands of one envelope length go through the transforms together
            buf = pool[:len(rows) * nd].reshape(len(rows), nd)
            for r, b in enumerate(rows):
                i0, i1, _, (n_up, up, n_down, down) = layout[b]
                buf[r, :i1 - i0 + 1] = spec[i0:i1 + 1]
                buf[r, i1 - i0 + 1:] = 0.0
                buf[r, :n_up] *= up
                buf[r, n_down:i1 - i0 + 1] *= down
            c = _fft.ifft(buf, axis=-1, overwrite_x=True).view(np.float32)
            c *= c  # squared real and imaginary parts side by side: one pass, no temporaries
            env = c[:, 0::2] + c[:, 1::2]
            means = env.mean(axis=1)
            for r, b in enumerate(rows):
                inner = env[r, margins[b]:nd - margins[b]]
                moments[b] += (float(inner.mean()), float(np.dot(inner, inner)) / inner.size)
                if pieces > 1:
                    piece_kurt[b] += _mean_kurtosis(inner, pieces)
            env -= means[:, None]
            sums[:, rows] += powers(env)
    m1, m2 = (moments / count).T
    with np.errstate(divide="ignore", invalid="ignore"):
        kurt = np.where(m1 > 0, m2 / m1 ** 2 - 2.0, 0.0)  # complex envelope: 0 for Gaussian noise
    if pieces > 1:
        kurt = piece_kurt / count
    half = max(int(floor_hz / df_x), 10)
    out = []
    for power in sums / count:
        floor = _running_median(power, half)
        floor /= math.log(2.0)  # median -> mean of Exp(1)
        ratio = np.divide(power, floor, out=np.zeros_like(power), where=floor > 0)
        ratio[:, :2] = 0.0  # DC and the first bin carry the envelope's mean
        out.append([BandSpectrum(band=(lo, hi), df=df_x, ratio=ratio[b], floor=floor[b],
                                 segments=count, kurtosis=float(kurt[b]))
                    for b, (lo, hi) in enumerate(bands)])
    return out


@functools.lru_cache(maxsize=32)
def _layout(fs: float, seg: int, bands: tuple[tuple[float, float], ...], f_max: float
            ) -> tuple[tuple[int, int, int, tuple[int, NDArray[np.float32], int,
                                                  NDArray[np.float32]]], ...]:
    """Per band: its first and last bin, envelope length and edge gains (shared by channels)."""
    df_x = fs / seg
    spec_bins = seg // 2 + 1
    out = []
    for lo, hi in bands:
        edge = _EDGE * (hi - lo)
        i0 = max(int(math.floor((lo - edge) / df_x)), 1)
        i1 = min(int(math.ceil((hi + edge) / df_x)), spec_bins - 1)
        # the squared envelope at a rate of at least (band width + f_max): what its spectrum
        # folds back lands above f_max; 5-smooth lengths are the fast ones for both transforms
        nd = _fft.next_fast_len(int(math.ceil(max(2.2 * f_max / df_x,
                                                  i1 - i0 + 1 + f_max / df_x + 2))), real=True)
        out.append((i0, i1, nd, _edge_gains(i0, i1, df_x, lo, hi)))
    return tuple(out)


# samples in one batch of envelopes: 32 MB of complex64 buffer, about 70 MB with the
# squared envelopes and their spectra
_BATCH_SAMPLES = 1 << 22


# scipy's FFTs keep the plans of the last 16 lengths of each kind (pocketfft's cache), and a
# channel's bands use about 20 envelope lengths: visited in the same order each time, every
# plan would be made again (about an eighth of a call); every other call visits them in
# reverse and finds most of them. The order changes nothing else.
_visits = itertools.count()


def _batches(layout: tuple[tuple[Any, ...], ...]) -> list[tuple[list[int], int]]:
    """Bands grouped by envelope length, in batches of at most ``_BATCH_SAMPLES`` samples."""
    by_length: dict[int, list[int]] = {}
    for b, (_, _, nd, _) in enumerate(layout):
        by_length.setdefault(nd, []).append(b)
    out = []
    for nd, rows in by_length.items():
        per = max(1, _BATCH_SAMPLES // nd)
        out.extend((rows[a:a + per], nd) for a in range(0, len(rows), per))
    return out
