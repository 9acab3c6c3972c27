"""Defect width from the time an element spends over the defect.

The physics
-----------
A rolling element meets a localized defect (a spall, a slot) of width ``B``
along the rolling direction in two events (Sawalhi & Randall 2011): the
*entry*, when its contact reaches the near edge and it starts to drop into the
defect (a de-stressing, gradual, weak at high frequencies), and the *impact*,
when it strikes the far edge. Its centre moves over the defective surface at
the contact speed ``v`` (:func:`contact_speed`, from the kinematics alone).

The width is read as the distance the contact travels between the two
events,

    ``B = v dt``                                    (:func:`width_for_delay`),

the relation of Sawalhi & Randall's spall-size tracking, of the dynamic
model (whose element path over a defect ends at the far edge) and of the
phenomenological generator of :mod:`cmtool.synth`. It is an idealisation
with a known bound: a *rigid* element of diameter ``d`` over a narrow defect
deeper than its drop (the sagitta ``d/2 - sqrt(d^2 - B^2)/2``: 8 um for 0.5
mm on an 8 mm element) pivots about the near edge and strikes the far edge
already when its centre has crossed half the width, which would give
``B = 2 v dt``; a defect whose bottom (depth ``H``) the element reaches gives
``B = v dt + sqrt(H (d - H))``, in between. The depth is not observable. The
choice of ``v dt`` was made after both readings had been seen on the
generators and on the real records with known sizes (``bench/bench_width.py``
prints both), so the real-data width figures are no independent test of
this one relation.

The measurement
---------------
1. The passages: the strongest squared-envelope peak of each fault period in
   the band the diagnosis decided on, the stronger half kept (those in the
   load zone); at most ``_MAX_PASSAGES`` periods are read.
2. A master band, the deciding band widened to its level-1 tree band
   (``fs / 4``), is filtered over the recording; its complex envelope around
   every passage is filtered again into the candidate bands: the master, the
   deciding band and the bands of the 1/3-binary tree (levels 1 to 3) inside
   the master, each with a Hann-shaped pass band and interpolated (exactly:
   the envelope is band-limited). A Hann band has no side lobes to speak of:
   the envelope of one impact falls to zero ``2 / W`` from its peak (``W``
   the band's width), so two events closer than that are one. That is the
   band's resolvable delay; the master's gives the recording's resolvable
   width (``resolvable``).
3. In each band the squared envelopes of the passages, re-centred on the
   band's own peak, are averaged. The transfer path rings *after* each event,
   never before it, so the entry is sought *before* the main event: the
   steepest rising edge there, between the resolvable delay and the largest
   delay a bridged defect allows (``d / (2 v)``, and less than half a period).
4. A band counts only when its average is a clear event (peak over median
   ``_MIN_CONTRAST``), its entry is an edge of its own (the slope dips below
   ``_DIP`` of it before the impact rises), significant (``_MIN_T`` standard
   errors over the passages), weaker than the main edge but not negligible
   (``_MIN_ENTRY``), and the only edge of its size in the window
   (``_MIN_UNIQUE``; the edge at the mirror delay is allowed: it is the other
   event of passages whose entry was the stronger).
5. The delay is a property of the source, not of the path: a width is given
   only when at least ``_MIN_BANDS`` bands agree. Their weighted mean is the
   delay. Each band's uncertainty is its jackknife over groups of passages
   and a systematic part (``_SYSTEMATIC`` of its resolvable delay: the
   entry's ringing under the impact's rise shifts the edges); the delay's is
   the largest of the bands' combined uncertainty, their scatter and the
   smallest band's own (the bands share one recording, their errors are not
   independent).

Every constant below names the data it was chosen on: the development cases of
``bench/robustness.py`` (model generator, ``DEV_SEEDS``) and the analytic
pulse pairs of ``tests/diagnose/test_width.py``; never the benchmark seeds,
the impulse generator or the real recordings, which test it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import fft as _fft
from scipy import signal as _signal

from ..bearing import BearingGeometry, FaultFrequencies
from ._spectra import demodulation_bands

# The inverse transforms here go through numpy's FFT, which keeps its own plans: through
# scipy's, their 20 or so short lengths would push the band spectra's long plans out of
# scipy's 16-entry cache before the next call (made again: 3 % of a diagnosis's
# instructions). numpy and scipy share the pocketfft algorithm (numpy >= 2.0 keeps single
# precision).
_ifft = np.fft.ifft

__all__ = ["WidthEstimate", "contact_speed", "delay_for_width", "estimate_width",
           "width_for_delay"]

# Fraction of the width the contact crosses between the entry and the impact on the far
# edge: the whole width (B = v dt; see above for the rigid-element bound of a half).
_FAR_EDGE = 1.0
# Resolvable delay in units of 1 / bandwidth: the squared envelope of an impulse in a
# Hann-shaped band of width W falls to zero 2 / W from its peak (the Hann window's main
# lobe), so two events closer than that are one.
_RESOLUTION_CYCLES = 2.0
# The windows around the passages are interpolated (exactly: the envelope is band-limited)
# to this many samples per Hz of band before their squared envelopes are averaged. On the
# analytic pulse pairs of tests/diagnose/test_width.py, edges read at the bare rate put a
# delay of 1.4 resolvable delays at half its value; at 2 (as at 4) samples per Hz the
# delays beyond 2 resolvable delays came within 5 %.
_UPSAMPLE = 2
# Time kept clear at each end of a window for the band filters' circular wrap, in units of
# 1 / W of the narrowest band: the Hann band's response is below 0.4 % of its peak there.
_FILTER_CYCLES = 4.0
# Skirt of the master band (the widest, filtered over the whole recording), outside it and
# as a fraction of its width, so that the bands inside it keep their full shape.
_SKIRT = 0.125
# Blocks of the FFT filtering (a cache-sized FFT) and the overlap on each side, longer
# than any band filter's response (a few / W, W >= fs / 32).
_BLOCK = 1 << 16
_PAD = 2048
# Deepest level of the band tree searched (bands down to fs / 16): narrower bands cannot
# resolve delays shorter than 32 samples.
_MAX_LEVEL = 3
# Fewest passages averaged, and the jackknife's groups: 16 groups of 2 passages at least.
_MIN_PASSAGES = 32
# Most passages read (the first ones; the stronger half of them is averaged): bounds the
# cost of a long recording (the width step of 10 s at 51.2 kHz in about 15 ms of CPU). On
# the development cases (model, 6 per cell) 512 passages claimed 31 widths with one gross
# error, 1024 claimed 33 with two; the median errors were alike (2 %).
_MAX_PASSAGES = 512
_GROUPS = 16
# Gates of one band, chosen on the development cases (model, DEV_SEEDS, 2 per cell):
# - peak over median of the averaged envelope. Alignment on noise alone gives about 2
#   (the maximum of a few correlated exponential samples); 8 rejected the bands where
#   the development cases' main event was noise or the other race's ringing.
_MIN_CONTRAST = 8.0
# - the entry edge's t-statistic over the passages: one-sided Gaussian p of 3e-7, below
#   1e-3 after the few hundred delays and up to seven bands searched.
_MIN_T = 5.0
# - the entry edge relative to the main edge: below 5 % the filter's own skirts and the
#   path's ripple on the development cases reached it.
_MIN_ENTRY = 0.05
# - the entry edge over the next edge of the window (except at its mirror delay).
_MIN_UNIQUE = 2.0
# - the entry is an edge of its own: the slope falls below half its peak before the impact
#   rises (a slow build-up to the impact is no entry).
_DIP = 0.5
# Bands that must agree on the delay (the path differs between bands, the source does not).
_MIN_BANDS = 2
# Systematic part of a band's delay uncertainty, as a fraction of its resolvable delay: on
# the analytic pulse pairs, delays of 1.5 to 2 resolvable delays were read up to a quarter
# of one too long (the entry's ringing under the impact's rise); on the development cases
# (model, 6 per cell) the truth was then within 2 sigma for 94 % of 35 claims.
_SYSTEMATIC = 0.25
# Bands agree when their delays differ by at most this many combined sigmas, or by 10 %.
_AGREE_SIGMAS = 2.0
_AGREE_RELATIVE = 0.1


@dataclass(frozen=True, slots=True)
class WidthEstimate:
    """Entry-to-exit delay and the width it gives.

    Attributes
    ----------
    dt : float or None
        Delay from the entry to the impact [s]; None where not resolved.
    width : float or None
        Defect width ``width_for_delay(dt, v)`` [m].
    sigma : float or None
        One-sigma uncertainty of ``width`` [m].
    resolvable : float
        Smallest width this recording resolves [m] (from its widest usable band).
    note : str
        How the delay was found, or why there is none.
    bands : tuple of (float, float)
        The bands that agreed on the delay.
    passages : int
        Passages averaged.
    """

    dt: float | None
    width: float | None
    sigma: float | None
    resolvable: float
    note: str
    bands: tuple[tuple[float, float], ...] = ()
    passages: int = 0


def contact_speed(fault: str, bearing: BearingGeometry, ff: FaultFrequencies) -> float:
    """Speed of the contact over the defective surface [m/s].

    ``pi (D - d) |f_i - f_c|`` on the inner race, ``pi (D + d) |f_c - f_o|`` on
    the outer race, ``pi d |BSF|`` on an element, with the signed race and cage
    speeds of :func:`cmtool.fault_frequencies`.

    Examples
    --------
    >>> from cmtool import OperatingCondition, example_bearing, fault_frequencies
    >>> b = example_bearing()
    >>> ff = fault_frequencies(b, OperatingCondition.from_rpm(1500))
    >>> print(f"{contact_speed('outer_race', b, ff):.2f} m/s")
    1.18 m/s
    """
    d, dm = bearing.element_diameter, bearing.pitch_diameter
    fi, fo = ff.inner_race_hz, ff.outer_race_hz
    r = bearing.diameter_ratio
    cage = 0.5 * (fi * (1 - r) + fo * (1 + r))  # signed, as in cmtool.bearing
    if fault == "inner_race":
        return math.pi * (dm - d) * abs(fi - cage)
    if fault == "outer_race":
        return math.pi * (dm + d) * abs(cage - fo)
    return math.pi * d * abs(ff.bsf)


def width_for_delay(dt: float, v: float) -> float:
    """Width [m] of a defect whose entry and impact are ``dt`` apart at contact speed ``v``.

    ``B = v dt / _FAR_EDGE = v dt`` (see the module's notes for the bound).

    Examples
    --------
    >>> print(f"{width_for_delay(0.1e-3, 2.0) * 1e3:.2f} mm")
    0.20 mm
    """
    return v * dt / _FAR_EDGE


def delay_for_width(width: float, v: float) -> float:
    """Entry-to-impact delay [s] of a defect of ``width`` [m] (:func:`width_for_delay` inverted).

    Examples
    --------
    >>> print(f"{delay_for_width(0.4e-3, 2.0) * 1e3:.2f} ms")
    0.20 ms
    """
    return _FAR_EDGE * width / v


@dataclass(frozen=True, slots=True)
class _Band:
    """One band's reading of the delay."""

    band: tuple[float, float]
    dt_min: float
    dt: float | None = None
    sigma: float | None = None
    why: str = ""


def _band_gain(n: int, fs: float, band: tuple[float, float], *, hann: bool = True
               ) -> tuple[int, NDArray[np.float32]]:
    """First bin and gain of ``band`` on the rFFT grid of ``n`` samples.

    Hann-shaped over the band (``hann``), else flat with raised-cosine skirts
    of ``_SKIRT`` of its width outside it.
    """
    df = fs / n
    lo, hi = band
    edge = 0.0 if hann else _SKIRT * (hi - lo)
    i0 = max(int(math.ceil((lo - edge) / df)), 1)
    i1 = min(int(math.floor((hi + edge) / df)), n // 2)
    f = np.arange(i0, i1 + 1) * df
    if hann:
        return i0, (0.5 - 0.5 * np.cos(2.0 * np.pi * (f - lo) / (hi - lo))).astype(np.float32)
    up = np.clip((f - (lo - edge)) / edge, 0.0, 1.0)
    down = np.clip(((hi + edge) - f) / edge, 0.0, 1.0)
    return i0, (0.25 * (1 - np.cos(np.pi * up)) * (1 - np.cos(np.pi * down))).astype(np.float32)


def _envelopes(x: NDArray[np.float32], fs: float, bands: list[tuple[tuple[float, float], bool]]
               ) -> list[tuple[NDArray[np.complex64], float, float]]:
    """Complex envelope of ``x`` in each ``(band, hann)``: samples, rate, frequency of 0 Hz.

    The band's spectrum is moved down to start at 0 Hz, so any rate of at
    least its width samples it completely. A long signal is filtered in
    blocks of ``_BLOCK`` samples overlapping by ``2 _PAD`` (overlap-save: the
    pad holds the filters' circular wrap), each band at ``fs / 2**k``, the
    lowest such rate of at least its width.
    """
    n = x.size
    if n <= _BLOCK:
        spec = _fft.rfft(x)
        out = []
        for band, hann in bands:
            i0, gain = _band_gain(n, fs, band, hann=hann)
            nd = _fft.next_fast_len(gain.size)
            buf = np.zeros(nd, dtype=np.complex64)
            buf[:gain.size] = spec[i0:i0 + gain.size] * gain
            out.append((_ifft(buf), nd * fs / n, i0 * fs / n))
        return out
    hop = _BLOCK - 2 * _PAD
    layout = []
    for band, hann in bands:
        i0, gain = _band_gain(_BLOCK, fs, band, hann=hann)
        dec = min(1 << max(0, int(math.floor(math.log2(_BLOCK / gain.size)))), _PAD)
        layout.append((i0, gain, dec, np.zeros(-(-n // dec), dtype=np.complex64)))
    # every start a multiple of _PAD (hence of every decimation): one time grid per band;
    # the last block reaches the end (zero-padded)
    starts = [k * hop for k in range(-(-(n - _BLOCK) // hop) + 1)]
    for start in starts:
        spec = _fft.rfft(x[start:start + _BLOCK], n=_BLOCK)
        first = 0 if start == 0 else _PAD
        last = min(n - start, _BLOCK if start == starts[-1] else _BLOCK - _PAD)
        for i0, gain, dec, z in layout:
            buf = np.zeros(_BLOCK // dec, dtype=np.complex64)
            buf[:gain.size] = spec[i0:i0 + gain.size] * gain
            out = _ifft(buf)
            o, a, b = start // dec, first // dec, min(-(-last // dec), z.size - start // dec)
            z[o + a:o + b] = out[a:b]
    return [(z, fs / dec, i0 * fs / _BLOCK) for i0, _, dec, z in layout]


def _sub_bands(fs: float, master: tuple[float, float], deciding: tuple[float, float]
               ) -> list[tuple[float, float]]:
    """Return the candidate bands: the master, the deciding band and the tree's bands in it.

    The deciding band is left out when it lies wholly outside the master
    (whose low edge keeps the carrier ten fault lines up) or is the master.
    """
    out = [master]
    lo, hi = float(deciding[0]), float(deciding[1])
    if min(hi, master[1]) > max(lo, master[0]) and (lo, hi) != master:
        out.append((lo, hi))
    for b in demodulation_bands(fs, master[0], 0.0, _MAX_LEVEL):
        inside = b[0] >= master[0] - 1e-9 and b[1] <= master[1] + 1e-9
        if inside and b[1] - b[0] <= 0.25 * fs + 1e-9 and b not in out:
            out.append(b)
    return out


def _master_band(fs: float, deciding: tuple[float, float], low: float) -> tuple[float, float]:
    """Return the deciding band widened to at least its level-1 tree band (``fs / 4``)."""
    lo, hi = float(deciding[0]), float(deciding[1])
    quarter = 0.25 * fs
    if hi - lo < quarter:
        k = min(int(0.5 * (lo + hi) // quarter), 1)
        lo, hi = min(lo, k * quarter), max(hi, (k + 1) * quarter)
    return max(lo, low), min(hi, 0.98 * 0.5 * fs)


def _windows(z: NDArray[np.complex64], rate: float, centres_s: NDArray[np.float64],
             half: int) -> NDArray[np.complex64]:
    """Windows of ``z`` of ``2 half + 1`` samples around the passages inside the signal."""
    c = np.round(centres_s * rate).astype(np.int64)
    c = c[(c - half >= 0) & (c + half < z.size)]
    return z[c[:, None] + np.arange(-half, half + 1)]


def _band_power(spec: NDArray[np.complex64], rate: float, f0: float,
                band: tuple[float, float], pad: float) -> tuple[NDArray[np.float64], float]:
    """Squared envelope in a Hann-shaped ``band`` of windows whose FFTs are ``spec``.

    ``spec`` holds the windows' spectra at ``rate`` (their 0 Hz is ``f0``). The
    band's bins are moved down to 0 Hz and transformed back at ``_UPSAMPLE``
    samples per Hz of band (exact interpolation: the envelope is band-limited);
    ``pad`` seconds at each end, where the window's circular wrap rings, are
    dropped. Returns the power (passages x samples) and its rate.
    """
    n = spec.shape[1]
    df = rate / n
    k0 = max(int(math.ceil((band[0] - f0) / df)), 0)
    k1 = min(int(math.floor((band[1] - f0) / df)), n - 1)
    f = f0 + np.arange(k0, k1 + 1) * df
    gain = (0.5 - 0.5 * np.cos(2.0 * np.pi * (f - band[0]) / (band[1] - band[0])))
    m = _fft.next_fast_len(int(math.ceil(_UPSAMPLE * (k1 - k0 + 1))))
    buf = np.zeros((spec.shape[0], m), dtype=np.complex64)
    buf[:, :k1 - k0 + 1] = spec[:, k0:k1 + 1] * gain.astype(np.float32)
    out = _ifft(buf, axis=1)
    rate_b = m * df
    cut = int(math.ceil(pad * rate_b))
    out = out[:, cut:m - cut]
    power = np.square(out.real, dtype=np.float64)
    power += np.square(out.imag, dtype=np.float64)
    return power, rate_b


def _parabolic(d: NDArray[np.float64], j: int) -> float:
    """Sub-sample position of the local maximum of ``d`` at ``j``."""
    if 0 < j < d.size - 1:
        a, b, c = float(d[j - 1]), float(d[j]), float(d[j + 1])
        den = a - 2.0 * b + c
        if den < 0:  # a proper local maximum: the vertex lies within half a sample
            return j + min(max(0.5 * (a - c) / den, -0.5), 0.5)
    return float(j)


def _edges(m: NDArray[np.float64], centre: int, n_min: int, n_max: int
           ) -> tuple[int, int | None, NDArray[np.float64]]:
    """Return the main rising edge before ``centre`` and the steepest ``n_min..n_max`` before it."""
    d = np.diff(m)
    a = max(0, centre - n_min)
    jm = a + int(np.argmax(d[a:centre + 1]))
    lo, hi = max(1, jm - n_max), jm - n_min
    if hi < lo:
        return jm, None, d
    seg = d[lo:hi + 1]
    return jm, lo + int(np.argmax(seg)), d


def _read_band(w: NDArray[np.float64], rate: float, centre: int, band: tuple[float, float],
               period: float, dt_max: float, fs: float) -> _Band:
    """Read the delay in one band from its squared-envelope windows, or why there is none.

    ``w`` holds one window per passage at ``rate``, the passage at ``centre``.
    """
    dt_min = max(_RESOLUTION_CYCLES / (band[1] - band[0]), 2.0 / fs)
    if dt_min >= dt_max:
        return _Band(band, dt_min, why="the band cannot resolve the delays a defect allows")
    q = max(1, int(math.ceil(0.5 * dt_min * rate)))
    half = min(centre, w.shape[1] - 1 - centre) - q
    half = min(half, int(math.ceil(min(0.5 * period, dt_max + 2.0 * dt_min) * rate)))
    n_min = max(1, int(math.ceil(dt_min * rate)))
    n_max = min(int(dt_max * rate), half - 2)
    if n_max <= n_min:
        return _Band(band, dt_min, why="the period leaves no room for an entry")
    # each passage re-centred on this band's own peak (a view of every window start, then
    # one row copy per passage)
    j = centre - q + np.argmax(w[:, centre - q:centre + q + 1], axis=1)
    w = np.lib.stride_tricks.sliding_window_view(w, 2 * half + 1, axis=1)[
        np.arange(w.shape[0]), j - half]
    m = w.mean(axis=0)
    med = float(np.median(m))
    if not med > 0 or m[half] < _MIN_CONTRAST * med:
        return _Band(band, dt_min, why="no clear event in this band")
    jm, je, d = _edges(m, half, n_min, n_max)
    if je is None or d[je] <= 0 or not (d[je] > d[je - 1] and d[je] >= d[je + 1]) \
            or float(d[je:jm].min()) > _DIP * d[je]:
        return _Band(band, dt_min, why="no rising edge of its own before the impact")
    se = float(np.std(w[:, je + 1] - w[:, je])) / math.sqrt(w.shape[0])
    rel = d[je] / d[jm] if d[jm] > 0 else math.inf
    if not (se > 0 and d[je] >= _MIN_T * se and _MIN_ENTRY <= rel < 1.0):
        return _Band(band, dt_min, why="no significant entry before the impact")
    # the only edge of its size: local maxima of the slope elsewhere on both sides
    peak = np.zeros(d.size, dtype=bool)
    peak[1:-1] = (d[1:-1] > d[:-2]) & (d[1:-1] >= d[2:]) & (d[1:-1] > 0)
    pos = np.arange(d.size)
    other = peak & (np.abs(pos - jm) >= n_min) & (np.abs(pos - jm) <= n_max) \
        & (np.abs(pos - je) > n_min) & (np.abs(pos - (2 * jm - je)) > max(1, n_min // 2))
    if other.any() and d[je] < _MIN_UNIQUE * d[other].max():
        return _Band(band, dt_min, why="the entry is not the only edge of its size")
    dt = (_parabolic(d, jm) - _parabolic(d, je)) / rate
    return _Band(band, dt_min, dt, _jackknife(w, jm, je, n_min, rate), "")


def _jackknife(w: NDArray[np.float64], jm: int, je: int, n_min: int, rate: float) -> float:
    """Jackknife standard error of the delay over contiguous groups of passages."""
    edges = np.linspace(0, w.shape[0], _GROUPS + 1).astype(np.int64)
    d = np.diff(w.sum(axis=0)[None, :] - np.add.reduceat(w, edges[:-1], axis=0), axis=1)
    r = max(1, n_min // 2)
    dts = np.empty(_GROUPS)
    for g in range(_GROUPS):
        a, b = max(0, jm - r), max(0, je - r)
        j1 = a + int(np.argmax(d[g, a:jm + r + 1]))
        j2 = b + int(np.argmax(d[g, b:je + r + 1]))
        dts[g] = (_parabolic(d[g], j1) - _parabolic(d[g], j2)) / rate
    return math.sqrt((_GROUPS - 1) / _GROUPS * float(np.sum((dts - dts.mean()) ** 2)))


def _agreeing(reads: list[_Band]) -> list[_Band]:
    """Return the largest set of bands whose delays agree with one of them."""
    sig = {id(r): math.hypot(r.sigma or 0.0, _SYSTEMATIC * r.dt_min) for r in reads}
    best: list[_Band] = []
    for r in reads:
        group = [o for o in reads
                 if abs(o.dt - r.dt) <= max(_AGREE_SIGMAS * math.hypot(sig[id(o)], sig[id(r)]),
                                            _AGREE_RELATIVE * r.dt)]
        if len(group) > len(best):
            best = group
    return best


def estimate_width(y: NDArray[np.float64], fs: float, band: tuple[float, float],
                   period: float, v: float, *, element_diameter: float) -> WidthEstimate:
    """Entry-to-impact delay of the passages ``period`` apart; the width it gives.

    Parameters
    ----------
    y : ndarray
        The channel (any scale).
    fs : float
        Sample rate [Hz].
    band : (float, float)
        The demodulation band where the fault family is strongest [Hz].
    period : float
        Time between passages [s] (the inverse of the fault line, slip included).
    v : float
        Contact speed over the defect [m/s] (:func:`contact_speed`).
    element_diameter : float
        Rolling-element diameter [m]: a bridged defect is narrower, which bounds
        the delay.

    Returns
    -------
    WidthEstimate
        With ``width`` None (and the reason in ``note``) where the recording does
        not resolve the delay.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> est = estimate_width(rng.normal(size=100_000), 50_000.0, (5_000.0, 15_000.0),
    ...                      0.01, 2.0, element_diameter=8e-3)
    >>> print(est.width, f"{est.resolvable * 1e3:.2f} mm")
    None 0.29 mm
    """
    n = min(y.size, int(math.ceil(_MAX_PASSAGES * period * fs)))
    x = np.asarray(y[:n], dtype=np.float64)
    x = x - x.mean()
    scale = float(np.sqrt(np.mean(x * x)))
    x = (x / (scale if scale > 0 else 1.0)).astype(np.float32)  # single precision, any scale
    dt_max = min(0.45 * period, delay_for_width(element_diameter, v))
    master = _master_band(fs, band, 10.0 / period)
    bands = _sub_bands(fs, master, band)
    limit = width_for_delay(max(_RESOLUTION_CYCLES / (master[1] - master[0]), 2.0 / fs), v)
    if period * fs < 16 or n < _MIN_PASSAGES * period * fs:
        return WidthEstimate(None, None, None, limit,
                             f"too few passages ({n / (period * fs):.0f}; "
                             f"{_MIN_PASSAGES} are needed)")
    if len(bands) < _MIN_BANDS:
        # ten fault lines up lies at or beyond the top of the deciding band's tree band
        # (a slow fault line at a low sample rate): nothing is left that could agree
        if master[1] <= master[0]:
            limit = width_for_delay(max(_RESOLUTION_CYCLES / (band[1] - band[0]), 2.0 / fs), v)
        return WidthEstimate(None, None, None, limit,
                             f"fewer than {_MIN_BANDS} bands between ten fault lines "
                             f"({10.0 / period:.0f} Hz) and {master[1]:.0f} Hz to read the "
                             "delay in")
    (zd, rd, _), (zm, rm, f0) = _envelopes(x, fs, [(bands[1], True), (master, False)])
    e = zd.real ** 2 + zd.imag ** 2
    peaks, _ = _signal.find_peaks(e, distance=max(1, int(0.7 * period * rd)))
    peaks = peaks[e[peaks] >= np.median(e[peaks])]  # the passages in the load zone
    # windows of the master band around the passages, long enough for the longest delay,
    # the re-centring and the narrowest band's filter ringing at both ends
    w_min = min(b[1] - b[0] for b in bands)
    pad = _FILTER_CYCLES / w_min
    reach = min(0.5 * period, dt_max + 2.0 * _RESOLUTION_CYCLES / w_min) \
        + 0.5 * _RESOLUTION_CYCLES / w_min + pad
    half = int(math.ceil(reach * rm))
    win = _windows(zm, rm, peaks / rd, half)
    if win.shape[0] < _MIN_PASSAGES:
        return WidthEstimate(None, None, None, limit, "too few passages inside the recording",
                             passages=int(win.shape[0]))
    spec = _fft.fft(win, n=_fft.next_fast_len(win.shape[1]), axis=1)
    reads = []
    for b in bands:
        power, rate_b = _band_power(spec, rm, f0, b, pad)
        centre = int(round((half / rm - pad) * rate_b))
        reads.append(_read_band(power, rate_b, centre, b, period, dt_max, fs))
    found = [r for r in reads if r.dt is not None]
    group = _agreeing(found)
    if len(group) < _MIN_BANDS:
        if found:
            why = (f"{len(found)} band(s) found an entry but fewer than {_MIN_BANDS} "
                   "agree on its delay")
        else:
            why = _most_common([r.why for r in reads])
        return WidthEstimate(None, None, None, limit, why, passages=int(win.shape[0]))
    s2 = np.array([(r.sigma or 0.0) ** 2 + (_SYSTEMATIC * r.dt_min) ** 2 for r in group])
    dts = np.array([r.dt for r in group])
    wts = 1.0 / s2
    dt = float(np.sum(wts * dts) / np.sum(wts))
    scatter = math.sqrt(float(np.sum(wts * (dts - dt) ** 2) / np.sum(wts)))
    sigma_dt = max(math.sqrt(1.0 / float(np.sum(wts))), scatter, math.sqrt(float(s2.min())))
    used = tuple(r.band for r in group)
    return WidthEstimate(dt, width_for_delay(dt, v), width_for_delay(sigma_dt, v), limit,
                         f"entry {dt * 1e3:.3f} +- {sigma_dt * 1e3:.3f} ms before the impact, "
                         f"{len(group)} bands agree, {win.shape[0]} passages",
                         used, int(win.shape[0]))


def _most_common(whys: list[str]) -> str:
    """Return the commonest reason; of equally common ones the first (the widest band's)."""
    return max(whys, key=whys.count) if whys else "no band to read"
