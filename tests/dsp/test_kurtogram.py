"""Fast kurtogram and STFT spectral kurtosis: tree layout, analytic values, band finding."""

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from cmtool.dsp import fast_kurtogram, kurtogram_levels, spectral_kurtosis
from cmtool.exceptions import InvalidParameterError

FS = 25_600.0


def impulse_train(n, fc, rng, *, rate=97.3, damping=1500.0, noise=0.3):
    """Decaying resonance at fc excited at `rate` Hz, in white noise of std `noise`."""
    t = np.arange(int(0.02 * FS)) / FS
    burst = np.exp(-damping * t) * np.sin(2 * np.pi * fc * t)
    x = np.zeros(n + burst.size)
    for start in np.arange(0.0, n / FS, 1 / rate):
        i = int(round(start * FS))
        x[i:i + burst.size] += burst
    return x[:n] + noise * rng.standard_normal(n)


def test_levels_follow_the_one_third_binary_tree():
    levels, n_bands = kurtogram_levels(4)
    assert_allclose(levels, [0, 1, np.log2(3), 2, 1 + np.log2(3), 3, 2 + np.log2(3), 4])
    assert_array_equal(n_bands, [1, 2, 3, 4, 6, 8, 12, 16])
    assert_allclose(2.0 ** levels, n_bands, rtol=1e-12)  # bandwidth fs / 2**(level + 1)


def test_kurtogram_layout(rng):
    kg = fast_kurtogram(rng.standard_normal(2 ** 14), FS, nlevel=5)
    assert kg.kurtosis.shape == (10, 96) and kg.freqs.shape == (96,)
    assert_allclose(kg.freqs[[0, -1]], [FS / 2 / 96 / 2, FS / 2 - FS / 2 / 96 / 2])
    centres, bandwidth, values = kg.level_bands(3)  # level 2: four bands
    assert_allclose(centres, [1600, 4800, 8000, 11200])
    assert bandwidth == 3200
    assert_array_equal(kg.kurtosis[3], np.repeat(values, 24))


def test_gaussian_noise_has_zero_spectral_kurtosis(rng):
    kg = fast_kurtogram(rng.standard_normal(2 ** 17), FS, nlevel=6)
    # standard error of SK from m samples is ~ 2 / sqrt(m); finest bands hold ~1300 samples
    assert abs(kg.kurtosis.mean()) < 0.02
    assert np.abs(kg.kurtosis).max() < 0.3


def test_the_jump_from_the_last_sample_to_the_first_is_no_impulse(rng):
    # noise on a drift ends far from where it began: the filter bank, which treats the
    # signal as periodic, saw a step there, and the bands above the drift read kurtosis of
    # thousands (9449 at level 1) at their ends
    x = 1e-3 * rng.standard_normal(2 ** 16) + np.linspace(0.0, 1.0, 2 ** 16)
    kg = fast_kurtogram(x, FS, nlevel=6)
    assert np.abs(kg.kurtosis[1:]).max() < 2.0  # level 0 holds the drift itself


def test_pure_tone_has_spectral_kurtosis_minus_one():
    # constant complex envelope: E|c|^4 / (E|c|^2)^2 = 1, so SK = -1 in the tone's band
    t = np.arange(2 ** 15) / FS
    kg = fast_kurtogram(np.cos(2 * np.pi * 4800 * t), FS, nlevel=3)
    centres, _, values = kg.level_bands(3)  # level 2, band [3200, 6400] holds 4800 Hz
    assert_allclose(values[1], -1.0, atol=1e-6)


@pytest.mark.parametrize("fc", [3000.0, 7000.0, 10_500.0])
def test_finds_the_band_of_an_impulse_train_through_a_resonance(rng, fc):
    kg = fast_kurtogram(impulse_train(2 ** 17, fc, rng), FS, nlevel=6)
    best = kg.best_band
    assert abs(best.center - fc) < best.bandwidth
    assert best.kurtosis > 1.0
    low, high = best.band
    assert_allclose(high - low, best.bandwidth)
    assert_allclose(best.bandwidth, FS / 2 ** (best.level + 1), rtol=1e-9)


def test_stft_spectral_kurtosis(rng):
    x = rng.standard_normal(2 ** 17)
    f, sk = spectral_kurtosis(x, FS, nperseg=128)
    assert f.shape == sk.shape == (65,) and f[1] == FS / 128
    assert abs(np.median(sk[2:-2])) < 0.05
    t = np.arange(2 ** 17) / FS
    _, sk_tone = spectral_kurtosis(np.cos(2 * np.pi * 50 * FS / 128 * t), FS, nperseg=128)
    assert_allclose(sk_tone[50], -1.0, atol=1e-6)
    assert_allclose(sk[[0, -1]], 1.0, atol=0.1)  # DC and Nyquist bins are real: 3 - 2
    _, sk_imp = spectral_kurtosis(impulse_train(2 ** 17, 7000.0, rng), FS, nperseg=128)
    assert np.argmax(sk_imp[1:-1]) + 1 in range(33, 38)  # 7000 Hz is bin 35
    assert sk_imp[35] > 0.5


@pytest.mark.parametrize(("call", "match"), [
    (lambda x: fast_kurtogram(x, FS, nlevel=8), r"'nlevel'.*integers in \[1, 7\]"),
    (lambda x: fast_kurtogram(x, FS, nlevel=0), r"'nlevel'.*>= 1"),
    (lambda x: fast_kurtogram(x[:32], FS), r"'nlevel'.*at least 64 samples"),
    (lambda x: fast_kurtogram(x.reshape(2, -1), FS), r"'x'.*1-D arrays"),
    (lambda x: fast_kurtogram(x, -FS), r"'fs'"),
    (lambda x: spectral_kurtosis(x, FS, nperseg=5000), r"'nperseg'.*\[4, 4096\]"),
    (lambda x: spectral_kurtosis(x, FS, nperseg=64, noverlap=64), r"'noverlap'.*\[0, 63\]"),
])
def test_bad_input(call, match):
    with pytest.raises(InvalidParameterError, match=match):
        call(np.random.default_rng(0).standard_normal(4096))


def test_nan_rejected():
    x = np.ones(4096)
    x[7] = np.nan
    with pytest.raises(InvalidParameterError, match="'x'.*finite"):
        fast_kurtogram(x, FS)
