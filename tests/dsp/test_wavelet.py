"""Wavelet denoising: SNR gain on a known signal, SURE rule, noise estimate, validation."""

import numpy as np
import pytest
import pywt
from numpy.testing import assert_allclose

from cmtool.dsp import THRESHOLD_RULES, noise_sigma, wavelet_denoise
from cmtool.dsp._wavelet import _sure
from cmtool.exceptions import InvalidParameterError


def heavisine(n):
    """Donoho-Johnstone HeaviSine test signal."""
    t = np.arange(n) / n
    return 4 * np.sin(4 * np.pi * t) - np.sign(t - 0.3) - np.sign(0.72 - t)


def snr_db(clean, est):
    return 10 * np.log10(np.sum(clean ** 2) / np.sum((est - clean) ** 2))


@pytest.fixture
def noisy(rng):
    clean = heavisine(4096)
    noise = rng.standard_normal(clean.size) * np.std(clean) / np.sqrt(10)  # input SNR 10 dB
    return clean, clean + noise


# Measured gains over three seeds (dB, input SNR 10 dB, db8, level 8): universal soft
# 13.1-13.5, sure soft 15.7-16.4, minimax soft 14.5-15.3, hard variants 8.7-16.8.
@pytest.mark.parametrize("threshold", sorted(THRESHOLD_RULES))
@pytest.mark.parametrize("mode", ["soft", "hard"])
@pytest.mark.parametrize("method", ["decimated", "stationary"])
def test_denoising_raises_snr_by_at_least_8_db(noisy, threshold, mode, method):
    clean, x = noisy
    gain = snr_db(clean, wavelet_denoise(x, threshold=threshold, mode=mode, method=method)) \
        - snr_db(clean, x)
    assert gain >= 8.0
    if mode == "soft":
        assert gain >= 12.0


@pytest.mark.parametrize("threshold", sorted(THRESHOLD_RULES))
def test_stationary_is_not_worse_than_decimated(noisy, threshold):
    clean, x = noisy
    dec = snr_db(clean, wavelet_denoise(x, threshold=threshold))
    swt = snr_db(clean, wavelet_denoise(x, threshold=threshold, method="stationary"))
    assert swt >= dec - 0.5


def test_pure_noise_is_suppressed(rng):
    x = rng.standard_normal(8192)
    y = wavelet_denoise(x, threshold="universal")
    assert np.std(y) < 0.1 * np.std(x)


def test_zero_and_rows_and_odd_length(rng):
    assert np.all(wavelet_denoise(np.zeros(256)) == 0.0)
    x = rng.standard_normal((2, 1001))
    y = wavelet_denoise(x, method="stationary", level=3)
    assert y.shape == x.shape
    assert_allclose(y[1], wavelet_denoise(x[1], method="stationary", level=3), atol=1e-12)
    assert_allclose(wavelet_denoise(x.T, axis=0, level=3), wavelet_denoise(x, level=3).T,
                    atol=1e-12)


@pytest.mark.parametrize("n", [999, 1000, 4095, 4096, 4097])
@pytest.mark.parametrize("threshold", sorted(THRESHOLD_RULES))
@pytest.mark.parametrize("method", ["decimated", "stationary"])
def test_read_only_signal_is_denoised_as_a_writeable_one(rng, n, threshold, method):
    # pywt's 1-D decimated transform failed on a read-only buffer (Recording.data is one)
    x = rng.standard_normal(n)
    frozen = x.copy()
    frozen.flags.writeable = False
    got = wavelet_denoise(frozen, threshold=threshold, method=method)
    np.testing.assert_array_equal(got, wavelet_denoise(x, threshold=threshold, method=method))
    assert not frozen.flags.writeable


def test_noise_sigma_is_the_mad_estimate(rng):
    x = 0.7 * rng.standard_normal(200_000)
    d1 = pywt.wavedec(x, "db8", level=1)[-1]
    assert_allclose(noise_sigma(d1), 0.7, rtol=0.02)
    assert_allclose(noise_sigma(d1), np.median(np.abs(d1)) / 0.6744897501960817, rtol=1e-12)


def test_sure_threshold_minimises_steins_risk(rng):
    d = np.concatenate([rng.standard_normal(200), 6 * rng.standard_normal(20)])
    thr = float(_sure(d[None, :], np.array([[1.0]]), d.size)[0, 0])

    def sure(t):  # Stein's unbiased risk of soft thresholding at t (sigma = 1)
        return d.size - 2 * np.sum(np.abs(d) <= t) + np.sum(np.minimum(d ** 2, t ** 2))

    candidates = np.abs(d)
    best = candidates[np.argmin([sure(t) for t in candidates])]
    assert_allclose(thr, best, rtol=1e-12)


def test_universal_threshold_value(rng):
    # One coefficient above sqrt(2 ln n) * sigma survives (shrunk), the noise does not.
    n = 4096
    x = np.zeros(n)
    x[2000] = 50.0
    y = wavelet_denoise(x + 0.01 * rng.standard_normal(n), wavelet="haar", level=1)
    assert 40 < y.max() < 50


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"wavelet": "db99"}, r"'wavelet'.*pywt.wavelist"),
    ({"wavelet": "bior2.2"}, r"'wavelet'.*orthogonal"),
    ({"threshold": "bayes"}, r"'threshold'.*'minimax', 'sure' and 'universal'"),
    ({"mode": "garrote"}, r"'mode'.*'hard' and 'soft'"),
    ({"method": "packet"}, r"'method'.*'decimated' and 'stationary'"),
    ({"level": 20}, r"'level'.*integers in \[1, "),
    ({"level": 0}, r"'level'.*>= 1"),
])
def test_bad_options(kwargs, match):
    with pytest.raises(InvalidParameterError, match=match):
        wavelet_denoise(np.ones(512), **kwargs)


def test_too_short_signal():
    with pytest.raises(InvalidParameterError, match="'x'.*at least 30 samples"):
        wavelet_denoise(np.ones(10))


@pytest.mark.parametrize("wavelet", ["haar", "db2", "db8", "sym5", "coif3"])
def test_the_shortest_signal_named_is_the_shortest_taken(wavelet):
    # the message said 16 samples for 'db8' (its filter length), but 16 to 29 were refused too
    shortest = 2 * (pywt.Wavelet(wavelet).dec_len - 1)
    assert wavelet_denoise(np.arange(float(shortest)), wavelet=wavelet).shape == (shortest,)
    if shortest > 2:
        with pytest.raises(InvalidParameterError) as info:
            wavelet_denoise(np.arange(shortest - 1.0), wavelet=wavelet)
        assert str(info.value) == (
            f"Invalid value for the 'x' parameter. Allowed values are signals of at least "
            f"{shortest} samples for wavelet {wavelet!r}, but got 'a signal of {shortest - 1} "
            "samples' instead.")
