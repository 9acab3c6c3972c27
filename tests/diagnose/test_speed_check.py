"""The speed check's line pattern: what the vibration's own lines say about the speed."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import fft, ndimage

from cmtool.diagnose._lines import MAINS_HZ
from cmtool.diagnose._speed_check import _STEP, _pattern, speed_change


def _pattern_from_the_whole_spectrum(x, fs, grid):
    # the definition, on every bin up to Nyquist (the check reads only the bins near the grid)
    spec = np.abs(fft.rfft(x * np.hanning(x.size))) ** 2
    freqs = np.arange(spec.size) * fs / x.size
    db = 10 * np.log10(np.maximum(spec, 1e-300))
    over = db - ndimage.median_filter(db, size=101, mode="nearest")
    idx = np.clip(np.searchsorted(freqs, grid), 1, spec.size - 1)
    peak = ndimage.maximum_filter1d(over, max(3, int(np.ceil(grid[-1] * _STEP * x.size / fs))))
    lines = np.maximum(peak[idx] - 8.0, 0.0)
    half = np.maximum(0.005 * grid, 3.0 * fs / x.size)
    for mains in MAINS_HZ:
        k = np.rint(grid / mains)
        near = (k >= 1) & (np.abs(grid - k * mains) <= half)
        runs = ndimage.label(lines > 0)[0]
        lines[near | np.isin(runs, np.unique(runs[near & (runs > 0)]))] = 0.0
    lines -= lines.mean()
    return lines / np.sqrt(np.sum(lines ** 2))


@pytest.mark.parametrize(("fs", "n", "f1", "lo", "hi"), [
    (20_000.0, 40_000, 29.0, 14.5, 600.0),     # the grid far below Nyquist
    (20_000.0, 40_000, 29.0, 14.5, 9_990.0),   # up to Nyquist
    (1_000.0, 18_593, 27.0, 82.0, 280.0),      # lines just above the grid's end
])
def test_the_pattern_reads_the_bins_near_the_grid_as_the_whole_spectrum_has_them(
        rng, fs, n, f1, lo, hi):
    t = np.arange(n) / fs
    x = sum(np.cos(2 * np.pi * f1 * k * t) / k for k in range(1, int(0.45 * fs / f1)))
    x = x + 0.05 * rng.standard_normal(n)
    grid = np.exp(np.arange(math.log(lo), math.log(hi), _STEP))
    want = _pattern_from_the_whole_spectrum(x, fs, grid)
    assert np.count_nonzero(want > 0) > 5
    np.testing.assert_array_equal(_pattern(x, fs, grid, np.hanning(n)), want)


def test_a_steady_line_pattern_is_no_speed_change(rng):
    fs, n = 20_000.0, 160_000
    t = np.arange(n) / fs
    x = sum(np.cos(2 * np.pi * 29.0 * k * t) / k for k in range(1, 12))
    x = x + 0.05 * rng.standard_normal(n)
    assert speed_change(x, fs, n, (29.0,), 0.01) == 0.0


def test_a_run_up_is_seen_as_a_speed_change(rng):
    fs, n = 20_000.0, 160_000
    t = np.arange(n) / fs
    phase = 2 * np.pi * (29.0 * t + 0.5 * 1.0 * t ** 2)  # 29 -> 37 Hz over 8 s
    x = sum(np.cos(k * phase) / k for k in range(1, 12)) + 0.05 * rng.standard_normal(n)
    change = speed_change(x, fs, n, (29.0,), 0.01)
    assert change is not None and change > 0.1
