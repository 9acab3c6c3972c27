"""Demodulation bands and the normalised squared-envelope spectra."""

from __future__ import annotations

import numpy as np
import pytest

from cmtool.diagnose._spectra import band_spectra, demodulation_bands


def test_band_tree_layout():
    bands = demodulation_bands(51_200.0, 100.0, 500.0, 4)
    # levels 1, 2, 3, 4, 6, 8, 12, 16 bands of the half band: 52
    assert len(bands) == 52
    widths = [hi - lo for lo, hi in bands]
    assert bands[0] == (100.0, 0.98 * 25_600.0)  # the whole band first
    assert all(lo >= 100.0 and hi <= 0.98 * 25_600.0 for lo, hi in bands)
    assert min(widths) >= 500.0
    assert max(widths[-16:]) <= 25_600.0 / 16  # the narrowest level last


def test_narrow_bands_are_left_out_and_low_edges_raised():
    bands = demodulation_bands(12_000.0, 324.0, 970.0, 4)
    assert all(hi - lo >= 970.0 for lo, hi in bands)
    assert bands[0] == (324.0, 0.98 * 6000.0)
    assert len(bands) == 14  # 1 + 2 + 3 + 4 + 6: 750 Hz bands are too narrow, 1000 Hz ones kept


def test_am_signal_peaks_at_its_modulation_frequency(rng):
    fs, n = 20_000.0, 80_000
    t = np.arange(n) / fs
    x = (1 + 0.5 * np.cos(2 * np.pi * 37.0 * t)) * np.cos(2 * np.pi * 5000.0 * t)
    x += 0.3 * rng.standard_normal(n)
    (s,) = band_spectra(x, fs, [(4000.0, 6000.0)], f_max=200.0, floor_hz=5.0)
    assert abs(s.freqs[np.argmax(s.ratio)] - 37.0) <= s.df
    assert s.ratio.max() > 1e3


def test_noise_ratio_is_about_one_and_kurtosis_about_zero(rng):
    x = rng.standard_normal(200_000)
    (s,) = band_spectra(x, 20_000.0, [(2000.0, 8000.0)], f_max=300.0, floor_hz=5.0)
    body = s.ratio[20:]
    # the ratio is power over the floor's mean (median / ln 2): its median is ln 2 for noise
    assert np.median(body) == pytest.approx(np.log(2.0), rel=0.1)
    assert abs(s.kurtosis) < 0.05


@pytest.mark.parametrize("band", [(18_000.0, 20_000.0), (2000.0, 2400.0)])
def test_the_jump_from_a_segments_end_to_its_start_is_no_impulse(rng, band):
    # a signal that ends far from where it began (a drift, a simulation started from rest):
    # the band-pass sees a step where the segment wraps round, which rang at both ends of
    # the envelope and read a kurtosis of hundreds for Gaussian noise
    fs = 50_000.0
    x = 1e-3 * rng.standard_normal(50_000) + np.linspace(0.0, 1.0, 50_000)
    (s,) = band_spectra(x, fs, [band], f_max=300.0, floor_hz=5.0)
    assert abs(s.kurtosis) < 0.2


def test_segments_average_and_a_lazy_sliceable_gives_the_same(rng):
    x = rng.standard_normal(100_000)

    class Lazy:
        def __getitem__(self, key):
            return x[key]

        def __len__(self):
            return x.size

    whole = band_spectra(x, 10_000.0, [(1000.0, 4000.0)], f_max=200.0, floor_hz=5.0)[0]
    lazy = band_spectra(Lazy(), 10_000.0, [(1000.0, 4000.0)], f_max=200.0, floor_hz=5.0)[0]
    np.testing.assert_allclose(lazy.ratio, whole.ratio, rtol=1e-6, atol=1e-9)
    seg = band_spectra(x, 10_000.0, [(1000.0, 4000.0)], f_max=200.0, floor_hz=5.0,
                       segment=25_000)[0]
    assert seg.segments == 4 and seg.df == pytest.approx(10_000.0 / 25_000)


def test_transform_is_applied_before_the_fft(rng):
    x = rng.standard_normal(50_000)
    a = band_spectra(x, 10_000.0, [(1000.0, 4000.0)], f_max=200.0, floor_hz=5.0)[0]
    b = band_spectra(x * 1e-9, 10_000.0, [(1000.0, 4000.0)], f_max=200.0, floor_hz=5.0,
                     transform=lambda block: block * 1e9)[0]
    np.testing.assert_allclose(b.ratio, a.ratio, rtol=1e-5, atol=1e-6)


def test_bands_transformed_together_give_what_each_band_gives_alone(rng, monkeypatch):
    from cmtool.diagnose import _spectra

    x = rng.standard_normal(60_000)
    bands = demodulation_bands(20_000.0, 200.0, 600.0, 3)
    alone = [band_spectra(x, 20_000.0, [b], f_max=150.0, floor_hz=5.0)[0] for b in bands]
    # batches of one band each, of two bands, and every band of one length in one batch
    nd = max(entry[2] for entry in _spectra._layout(20_000.0, x.size, tuple(bands), 150.0))
    for batch in (1, 2 * nd, 1 << 22):
        monkeypatch.setattr(_spectra, "_BATCH_SAMPLES", batch)
        together = band_spectra(x, 20_000.0, bands, f_max=150.0, floor_hz=5.0)
        for a, t in zip(alone, together, strict=True):
            assert t.band == a.band and t.kurtosis == a.kurtosis
            np.testing.assert_array_equal(t.ratio, a.ratio)
    # every other call visits the envelope lengths in reverse (FFT plan reuse): the same values
    first, second = (band_spectra(x, 20_000.0, bands, f_max=150.0, floor_hz=5.0)
                     for _ in range(2))
    for a, b in zip(first, second, strict=True):
        assert a.kurtosis == b.kurtosis
        np.testing.assert_array_equal(a.ratio, b.ratio)
        np.testing.assert_array_equal(a.floor, b.floor)


@pytest.mark.parametrize("shape, half, ties", [((3, 1000), 20, False), ((3, 1000), 20, True),
                                               ((1017,), 7, False), ((2, 61), 20, True),
                                               ((2, 50), 20, False)])
def test_running_median_is_the_median_of_half_overlapping_blocks(rng, shape, half, ties):
    from cmtool.diagnose._spectra import _running_median

    p = rng.exponential(size=shape)
    if ties:  # equal powers: the two middle values may come from either half of a block
        p = np.floor(3 * p)
    p = np.atleast_2d(p)
    block, step = 2 * half, half
    starts = np.arange(0, p.shape[1] - block + 1, step)
    centres = starts + block / 2
    want = np.stack([np.interp(np.arange(p.shape[1]), centres,
                               [np.median(row[s:s + block]) for s in starts]) for row in p])
    np.testing.assert_array_equal(_running_median(p, half), want)
    if len(shape) == 1:
        np.testing.assert_array_equal(_running_median(p[0], half), want[0])
    # shorter than a block: the median of the whole row
    short = p[:, :block]
    np.testing.assert_array_equal(_running_median(short, half),
                                  np.broadcast_to(np.median(short, axis=1)[:, None], short.shape))


def test_the_hann_cache_is_bounded_by_its_bytes():
    # 64 entries, whatever their size: the windows of four long recordings held 23 MB
    import gc
    import weakref

    from cmtool.diagnose import _spectra

    _spectra._hann.cache_clear()
    n = 1 << 20  # 4 MiB of float32 each
    first = _spectra._hann(n)
    np.testing.assert_array_equal(first, np.hanning(n).astype(np.float32))
    assert _spectra._hann(n) is first  # kept
    alive = weakref.ref(first)
    del first
    for k in range(1, _spectra._HANN_CACHE_BYTES // (4 * n) + 2):
        _spectra._hann(n + k)
    gc.collect()
    assert alive() is None  # the oldest window was let go
    assert _spectra._hann.cache_nbytes() <= _spectra._HANN_CACHE_BYTES
    _spectra._hann.cache_clear()


def test_the_hann_windows_of_a_long_recording_are_made_once_not_per_segment(monkeypatch):
    # bounded at 16 MiB, the windows of a 51.2 kHz recording's 60 s segments (32.8 MiB) were
    # made again for every segment: a 1 h recording took 81 s instead of 68 s
    from cmtool.diagnose import _spectra

    fs, seconds = 51_200.0, 150.0
    made: list[int] = []
    hanning = np.hanning
    monkeypatch.setattr(_spectra.np, "hanning", lambda n: made.append(n) or hanning(n))
    _spectra._hann.cache_clear()
    x = np.random.default_rng(0).standard_normal(int(seconds * fs)).astype(np.float32)
    bands = _spectra.demodulation_bands(fs, 5.0, 400.0, 5)
    band_spectra(x, fs, bands, f_max=1000.0, floor_hz=5.0, segment=int(60 * fs))
    _spectra._hann.cache_clear()
    assert made and len(made) == len(set(made))  # each length once over the two segments

