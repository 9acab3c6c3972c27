"""Does the speed hold still? A check from the vibration itself, for recordings without a profile.

A speed change moves every speed-locked line (shaft harmonics, gear meshes,
bearing lines) by the same *factor*, which on a logarithmic frequency axis
is a shift. The recording is cut into segments; in each, the line pattern
(the log spectrum over its own running median, lines only) between half the
slowest and twenty times the fastest race speed is put on a log-frequency
grid and cross-correlated with the first segment's. A segment whose pattern
matches the first one's best at a shift, clearly better than unshifted,
tells by how much the speed differs; when most segments do, steadily one
way, the check reports the largest such factor. The mains harmonics are
left out of the pattern: they hold their frequency whatever the machine
does. It says nothing (None) when the segments hold no common line
pattern, which is the case for a broadband, line-free recording: there a
drift cannot be seen, nor can it smear lines that are not there.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import fft as _fft
from scipy import ndimage

from ._lines import MAINS_HZ

__all__ = ["speed_change"]

_SEGMENTS = 8
_STEP = 0.002  # log-frequency grid step: 0.2 %, a tenth of the slip band
_MAX_SHIFT = math.log(3.0)  # speed factors up to 3 between segments are looked for
_MIN_LINES = 4  # a pattern holds at least this many lines
_MIN_MATCH = 0.6  # a segment's shifted pattern must correlate this well with the first's ...
_MIN_GAIN = 0.2  # ... and this much better than unshifted
_MEDIAN_HALF = 50  # the floor's half-width [bins]


@dataclass(frozen=True, slots=True)
class _GridBins:
    """Where a segment's spectrum is read for the grid: the same for every segment."""

    idx: NDArray[np.intp]  # the bin of each grid step
    size: int  # the bins one grid step covers at the grid's end
    top: int  # the bins the filters reach from the grid
    mains: tuple[NDArray[np.bool_], ...]  # per mains frequency, the grid steps on a harmonic


def _grid_bins(fs: float, n: int, grid: NDArray[np.float64]) -> _GridBins:
    """Return the bins the grid reads in segments of ``n`` samples at ``fs``."""
    freqs = np.arange(n // 2 + 1) * fs / n
    idx = np.clip(np.searchsorted(freqs, grid), 1, freqs.size - 1)
    size = max(3, int(np.ceil(grid[-1] * _STEP * n / fs)))
    # the grid usually ends far below Nyquist: only the bins the filters below reach from
    # it are needed (with a filter's length to spare), and there the values are those of
    # the whole spectrum
    top = int(idx.max()) + 2 * size + 2
    half = np.maximum(0.005 * grid, 3.0 * fs / n)  # the line's window main lobe and more
    mains = []
    for f in MAINS_HZ:
        k = np.rint(grid / f)
        mains.append((k >= 1) & (np.abs(grid - k * f) <= half))
    return _GridBins(idx, size, top, tuple(mains))


def _runs(on: NDArray[np.bool_]) -> tuple[NDArray[np.int64], int]:
    """Return each value's run (consecutive Trues, numbered 1, 2, ...; 0: False), the count."""
    start = on.copy()
    start[1:] &= ~on[:-1]
    return np.cumsum(start) * on, int(np.count_nonzero(start))


def _pattern(x: NDArray[np.float64], fs: float, grid: NDArray[np.float64],
             window: NDArray[np.float64], bins: _GridBins | None = None) -> NDArray[np.float64]:
    """Lines of one segment on the log-frequency grid: dB over the running median, >= 0.

    ``bins``: :func:`_grid_bins` of the segment's length (computed here when not given).
    """
    at = _grid_bins(fs, x.size, grid) if bins is None else bins
    spec = _fft.rfft(x * window)
    power = np.abs(spec[:at.top + _MEDIAN_HALF + 1]) ** 2
    db = 10 * np.log10(np.maximum(power, 1e-300))
    # the floor in bins (a median over 2 x 50 bins), so that a line never is its own floor
    over = (db - ndimage.median_filter(db, size=2 * _MEDIAN_HALF + 1, mode="nearest"))[:at.top]
    # the maximum of the bins each grid step covers, so that no line falls between steps
    peak = ndimage.maximum_filter1d(over, at.size)
    # 8 dB over the median: noise (exponential power) reaches it in about 1 % of the bins
    lines = np.maximum(peak[at.idx] - 8.0, 0.0)
    for near in at.mains:  # the grid's lines hold their frequency whatever the machine does
        # with its skirt: the run of line bins that touches the mains harmonic
        runs, count = _runs(lines > 0)
        touched = np.zeros(count + 1, dtype=bool)
        touched[runs[near]] = True
        touched[0] = False  # not a run: the bins without a line
        lines[near | touched[runs]] = 0.0
    if _runs(lines > 0)[1] < _MIN_LINES:  # too few lines to be a pattern
        return np.zeros_like(lines)
    lines -= lines.mean()
    norm = float(np.sqrt(np.sum(lines ** 2)))
    return lines / norm if norm > 0 else lines


@functools.lru_cache(maxsize=8)
def _hanning(n: int) -> NDArray[np.float64]:
    # the segments' window depends on their length alone: the next call reuses it
    w = np.hanning(n)
    w.setflags(write=False)
    return w


def speed_change(x: Any, fs: float, n: int, race_hz: tuple[float, ...],
                 resolution: float) -> float | None:
    """Largest relative speed change against the first segment seen in the vibration.

    Parameters
    ----------
    x : ndarray
        The channel (normalised).
    fs : float
    n : int
    race_hz : tuple of float
        The stated speeds of the turning races [Hz].
    resolution : float
        The smallest relative change worth telling (the slip band); a recording
        too short to resolve it in a segment gets None.

    Returns
    -------
    float or None
        ``max |s_k - 1|`` over the segments whose speed factor ``s_k`` is clearly
        seen, 0 when the pattern holds still, None when there is no common line
        pattern or the segments cannot resolve ``resolution``.
    """
    seg = n // _SEGMENTS
    lo, hi = 0.5 * min(race_hz), min(20.0 * max(race_hz), 0.45 * fs)
    # a segment's bins must resolve `resolution` at the pattern's upper half
    if seg < 64 or hi <= 2 * lo or fs / seg > resolution * hi / 4:
        return None
    grid = np.exp(np.arange(math.log(lo), math.log(hi), _STEP))
    if grid.size < 32:
        return None
    x = np.asarray(x, dtype=np.float64)
    window, bins = _hanning(seg), _grid_bins(fs, seg, grid)
    patterns = [_pattern(x[k * seg:(k + 1) * seg], fs, grid, window, bins)
                for k in range(_SEGMENTS)]
    first = patterns[0]
    if not first.any():
        return None
    lags = int(_MAX_SHIFT / _STEP)
    shifts = []  # signed log speed factor of each segment against the first (0: unchanged)
    for p in patterns[1:]:
        if not p.any():
            continue
        corr = np.correlate(np.pad(p, lags), first, mode="valid")  # lag -lags..lags
        k = int(np.argmax(corr))
        if corr[k] < _MIN_MATCH:
            continue
        shifts.append((k - lags) * _STEP if corr[k] - corr[lags] >= _MIN_GAIN else 0.0)
    if 2 * len(shifts) < _SEGMENTS:  # most segments must share the first one's pattern
        return None
    moved = [v for v in shifts if v != 0.0]
    steps = np.diff([0.0, *shifts])
    # a speed that changes moves most segments, steadily one way (a run-up, a run-down);
    # an odd segment (a transient) or a jump back and forth (another line pattern that
    # happens to match) is no change of speed
    if 2 * len(moved) <= len(shifts) or (np.any(steps > 0) and np.any(steps < 0)):
        return 0.0
    return float(max(abs(math.exp(v) - 1.0) for v in moved))
