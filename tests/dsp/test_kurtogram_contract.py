"""Kurtogram contract: raised-cosine band gains, nlevel limits, ties, mean removal, STFT SK sums."""

import logging

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool.dsp import (
    Band,
    Kurtogram,
    envelope_spectrum,
    fast_kurtogram,
    kurtogram_levels,
    spectral_kurtosis,
)
from cmtool.exceptions import InvalidParameterError

N = 4096
FS = float(N)  # 1 Hz bins: a tone at k Hz is exactly bin k


def two_tone_kurtosis(a, b):
    """Kurtosis ``E|c|^4 / (E|c|^2)^2 - 2`` of ``c = a e^{j w1 t} + b e^{j w2 t}``."""
    return 2 * a * a * b * b / (a * a + b * b) ** 2 - 1


def edge_gain(rel):
    """Raised-cosine gain at ``rel`` bins from a band edge (transitions of 1/8 of 1024 bins)."""
    return np.sin(0.5 * np.pi * np.clip((rel + 128.0) / 256.0, 0.0, 1.0))


def tones(*freqs):
    t = np.arange(N) / FS
    return sum(np.cos(2 * np.pi * f * t) for f in freqs)


# 1160 Hz lies beyond band 0's transition (it ends at 1152 Hz) but inside its inverse FFT
@pytest.mark.parametrize("probe", [900.0, 960.0, 1000.0, 1024.0, 1060.0, 1100.0, 1150.0, 1160.0])
def test_level_1_bands_have_raised_cosine_edges_of_one_eighth_bandwidth(probe):
    # level 1: bands [0, 1024) and [1024, 2048) Hz; a reference tone in the flat middle
    # of each (512 and 1536 Hz, gain 1) and a probe tone near the shared edge, seen by
    # band 0 with gain edge_gain(1024 - probe) and by band 1 with edge_gain(probe - 1024)
    kg = fast_kurtogram(tones(512.0, probe, 1536.0), FS, nlevel=2)
    row = kg.kurtosis[1]
    g0, g1 = edge_gain(1024.0 - probe), edge_gain(probe - 1024.0)
    # the kurtosis leaves out the band signal's ends (the wrap-around's ringing), so the
    # beat of the two tones is averaged over all but about 2 % of the record: within 1e-3
    # (a gain of g**2 instead of g would be off by 0.1 or more here)
    assert_allclose(row[0], two_tone_kurtosis(1.0, g0), atol=1e-3)
    assert_allclose(row[-1], two_tone_kurtosis(1.0, g1), atol=1e-3)


def test_a_tone_far_outside_the_transition_is_not_seen():
    # 700 Hz is 324 bins below the edge of band 1: band 1 holds one tone only (kurtosis -1)
    row = fast_kurtogram(tones(700.0, 1536.0), FS, nlevel=2).kurtosis[1]
    assert_allclose(row[0], -1.0, atol=1e-5)
    assert_allclose(row[-1], -1.0, atol=1e-5)


def test_default_nlevel_is_7():
    kg = fast_kurtogram(tones(300.0, 1700.0), FS)
    assert kg.kurtosis.shape == (14, 3 * 2 ** 7)
    assert kg.levels[-1] == 7.0


def test_nlevel_up_to_log2_n_minus_5_is_accepted():
    kg = fast_kurtogram(np.cos(np.arange(64)), 64.0, nlevel=1)  # 64 samples: log2 64 - 5 = 1
    assert kg.kurtosis.shape == (2, 6)
    assert fast_kurtogram(tones(300.0), FS, nlevel=7).kurtosis.shape == (14, 384)


@pytest.mark.parametrize(("n", "nlevel", "match"), [
    (64, 2, r"'nlevel'.*integers in \[1, 1\] for a signal of 64 samples, but got 2"),
    (4096, 8, r"'nlevel'.*integers in \[1, 7\] for a signal of 4096 samples, but got 8"),
    (63, 1, r"'nlevel'.*integers >= 1 with signals of at least 64 samples, but got 1"),
    (32, 1, r"'nlevel'.*integers >= 1 with signals of at least 64 samples"),
    (4096, 0, r"'nlevel'.*integers >= 1"),
])
def test_nlevel_beyond_the_signal_length_is_rejected(n, nlevel, match):
    with pytest.raises(InvalidParameterError, match=match):
        fast_kurtogram(np.cos(np.arange(n)), 1000.0, nlevel=nlevel)


@pytest.mark.parametrize("nlevel", [0, -3])
def test_kurtogram_levels_rejects_nlevel_below_1(nlevel):
    with pytest.raises(InvalidParameterError, match="'nlevel'.*integers >= 1"):
        kurtogram_levels(nlevel)


def test_a_signal_without_content_gives_zero_kurtosis_and_the_whole_band():
    # ties keep the first band found: level 0, the whole [0, fs/2]
    kg = fast_kurtogram(np.full(1024, 3.0), 1000.0, nlevel=3)
    assert_allclose(kg.kurtosis, 0.0, rtol=0, atol=0)
    band = kg.best_band
    assert (band.level, band.center, band.bandwidth, band.kurtosis) == (0.0, 250.0, 500.0, 0.0)


def test_the_mean_of_the_signal_is_ignored(rng):
    x = rng.standard_normal(2048)
    x[::97] += 6.0
    kg, shifted = fast_kurtogram(x, 1000.0, nlevel=4), fast_kurtogram(x + 5.0, 1000.0, nlevel=4)
    assert_allclose(shifted.kurtosis, kg.kurtosis, rtol=0, atol=1e-4)
    f, sk = spectral_kurtosis(x, 1000.0, nperseg=64)
    assert_allclose(spectral_kurtosis(x + 5.0, 1000.0, nperseg=64)[1], sk, rtol=0, atol=1e-9)


def test_best_band_is_logged_at_debug_level(caplog):
    with caplog.at_level(logging.DEBUG, logger="cmtool.dsp._kurtogram"):
        band = fast_kurtogram(tones(512.0, 560.0), FS, nlevel=3).best_band
    expected = (f"fast kurtogram: best band {band.center:.1f} Hz +- {band.bandwidth / 2:.1f} Hz "
                f"at level {band.level:.3g}, kurtosis {band.kurtosis:.3g}")
    assert expected in [r.getMessage() for r in caplog.records]


def sk_by_hand(x, nperseg, step):
    """SK from every frame ``x[i * step:i * step + nperseg]`` (Hann), numpy only."""
    x = x - x.mean()
    win = np.hanning(nperseg + 1)[:-1]  # periodic Hann
    starts = range(0, x.size - nperseg + 1, step)
    p = np.array([np.abs(np.fft.rfft(x[s:s + nperseg] * win)) ** 2 for s in starts])
    return (p ** 2).mean(axis=0) / p.mean(axis=0) ** 2 - 2


@pytest.mark.parametrize(("nperseg", "noverlap", "n"), [
    (64, None, 3000),  # default overlap 3/4: step 16
    (64, 0, 3000),
    (64, 40, 3001),
    (1024, 1023, 2200),  # 1177 frames: more than one block of 2**20 / 1024 frames
])
def test_spectral_kurtosis_averages_every_frame(rng, nperseg, noverlap, n):
    x = rng.standard_normal(n)
    x[::150] += 4.0
    step = nperseg - (3 * nperseg // 4 if noverlap is None else noverlap)
    f, sk = spectral_kurtosis(x, 1000.0, nperseg=nperseg, noverlap=noverlap)
    assert_allclose(f, np.arange(nperseg // 2 + 1) * 1000.0 / nperseg)
    assert_allclose(sk, sk_by_hand(x, nperseg, step), rtol=1e-9, atol=1e-9)


def test_spectral_kurtosis_of_a_tiny_signal_is_scale_free(rng):
    x = rng.standard_normal(4000)
    _, sk = spectral_kurtosis(x, 1000.0, nperseg=64)
    _, tiny = spectral_kurtosis(1e-4 * x, 1000.0, nperseg=64)
    assert_allclose(tiny, sk, rtol=1e-7, atol=1e-9)


def test_spectral_kurtosis_is_zero_where_there_is_no_power():
    _, sk = spectral_kurtosis(np.full(500, 2.0), 1000.0, nperseg=32)
    assert_allclose(sk, 0.0, rtol=0, atol=0)


@pytest.mark.parametrize("scale", [1e-300, 1e-100, 1e-20, 1e20, 1e300])
def test_kurtosis_does_not_depend_on_the_scale(scale):
    # fourth powers of 1e-100 underflow and of 1e300 overflow: the signal is scaled first
    x = np.random.default_rng(3).standard_normal(4096)
    x[::500] += 8.0
    f, sk = spectral_kurtosis(x, 1000.0, nperseg=64)
    f_s, sk_s = spectral_kurtosis(scale * x, 1000.0, nperseg=64)
    np.testing.assert_allclose(sk_s, sk, rtol=1e-9, atol=1e-12)
    kg, kg_s = fast_kurtogram(x, 1000.0, nlevel=4), fast_kurtogram(scale * x, 1000.0, nlevel=4)
    np.testing.assert_allclose(kg_s.kurtosis, kg.kurtosis, rtol=1e-4, atol=1e-5)
    band, band_s = kg.best_band, kg_s.best_band
    assert (band_s.center, band_s.bandwidth, band_s.level) == (band.center, band.bandwidth,
                                                               band.level)
    assert band_s.kurtosis == pytest.approx(band.kurtosis, rel=1e-4)


def test_spectral_kurtosis_of_weak_bins_is_estimated_too(rng):
    # a strong 10 Hz tone over faint noise: the high bins hold a tiny share of the power
    t = np.arange(3000) / 1000.0
    x = np.sin(2 * np.pi * 10.0 * t) + 1e-3 * rng.standard_normal(t.size)
    _, sk = spectral_kurtosis(x, 1000.0, nperseg=64)
    assert_allclose(sk, sk_by_hand(x, 64, 16), rtol=1e-7, atol=1e-9)
    assert np.all(sk[20:] != 0.0)



@pytest.mark.parametrize("nlevel", [58, 63, 10**6, 10**30])
def test_kurtogram_levels_refuses_levels_no_signal_can_have(nlevel):
    # 63 and above overflowed int64 (a bare OverflowError); 10**6 ran past 100 s
    with pytest.raises(InvalidParameterError,
                       match=r"'nlevel' parameter.*integers from 1 to 57 \(log2\(n\) - 5"):
        kurtogram_levels(nlevel)


def test_kurtogram_levels_up_to_the_deepest_level():
    levels, n_bands = kurtogram_levels(57)
    assert levels[-1] == 57.0 and n_bands[-1] == 2**57 and n_bands.dtype == np.int64
    assert n_bands.size == 2 * 57


def test_the_demodulation_band_of_every_best_band_is_taken_by_the_envelope_spectrum():
    # the documented kg.best_band.band of a band at either end of the spectrum has an edge
    # at 0 or fs/2 (or a hair above it), which envelope_spectrum refuses: the example of
    # docs/dsp.md failed with (6400.0, 12800.0) at fs = 25.6 kHz
    rng = np.random.default_rng(9)
    x = rng.standard_normal(4096)
    for fs in (25_600.0, 44_100.0, 12_345.678):
        for level, n_bands in zip(*kurtogram_levels(5), strict=True):
            bw = fs / 2 / n_bands
            for i in range(n_bands):
                best = Band(center=float((i + 0.5) * bw), bandwidth=float(bw),
                            level=float(level), kurtosis=1.0)
                kg = Kurtogram(np.zeros(1), np.zeros(1), np.zeros((1, 1)), best, fs)
                band = kg.demodulation_band
                low, high = best.band
                if n_bands == 1:
                    assert band is None
                    continue
                assert band == (None if i == 0 else low, None if i == n_bands - 1 else high)
                envelope_spectrum(x, fs, band=band)


def test_the_example_of_the_docs_runs():
    # docs/dsp.md: morphology, kurtogram, envelope spectrum of its best band, family
    from cmtool import dsp

    fs = 25_600.0
    x = np.random.default_rng(0).standard_normal(2**18)
    y = dsp.multiscale_morphological_filter(x, scales=range(3, 35, 4))
    kg = dsp.fast_kurtogram(y, fs, nlevel=7)
    ses = dsp.envelope_spectrum(y, fs, band=kg.demodulation_band)
    fam = dsp.harmonic_family(ses, 107.4, n_harmonics=4, tol=1.0)
    assert fam.amplitudes.shape == (4,) and np.all(np.isfinite(fam.snr))
