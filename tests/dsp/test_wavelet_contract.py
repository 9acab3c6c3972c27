"""Wavelet denoising contract: each rule, mode and method against pywt by hand; sigma; checks."""

import logging

import numpy as np
import pytest
import pywt
from numpy.testing import assert_allclose

from cmtool.dsp import noise_sigma, wavelet_denoise
from cmtool.exceptions import InvalidParameterError

MAD = 0.6744897501960817


def sure_threshold(d):
    """Soft threshold in units of sigma minimising Stein's risk, by trying every ``|d_i|``."""
    t = np.sort(np.abs(d))
    risk = [d.size - 2 * np.sum(np.abs(d) <= ti) + np.sum(np.minimum(d * d, ti * ti))
            for ti in t]
    return t[int(np.argmin(risk))]


def threshold_value(rule, d, sigma, n):
    if sigma == 0:
        return 0.0
    if rule == "universal":
        return sigma * np.sqrt(2 * np.log(n))
    if rule == "minimax":
        return sigma * (0.3936 + 0.1829 * np.log2(n)) if n > 32 else 0.0
    return sigma * sure_threshold(d / sigma)


def shrink(d, thr, mode):
    if mode == "hard":
        return np.where(np.abs(d) > thr, d, 0.0)  # keep |d| > thr, kill the rest
    return np.sign(d) * np.maximum(np.abs(d) - thr, 0.0)


def denoise_by_hand(x, wavelet, level, rule, mode, method):
    """Donoho-Johnstone shrinkage of one 1-D signal, spelled out with pywt."""
    n = x.size
    if method == "decimated":
        coeffs = pywt.wavedec(x, wavelet, mode="periodization", level=level)
    else:
        total = int(np.ceil(n / 2 ** level)) * 2 ** level
        left = (total - n) // 2
        x = np.pad(x, (left, total - n - left), mode="symmetric")
        coeffs = pywt.swt(x, wavelet, level=level, trim_approx=True)
    sigma = np.median(np.abs(coeffs[-1])) / MAD  # finest detail
    out = [coeffs[0]] + [shrink(d, threshold_value(rule, d, sigma, n), mode)
                         for d in coeffs[1:]]
    if method == "decimated":
        return pywt.waverec(out, wavelet, mode="periodization")[:n]
    return pywt.iswt(out, wavelet)[left:left + n]


def noisy_steps(rng, n):
    t = np.arange(n) / n
    return np.sin(2 * np.pi * 3 * t) + (t > 0.4) - 0.7 * (t > 0.75) + 0.3 * rng.standard_normal(n)


@pytest.mark.parametrize("method", ["decimated", "stationary"])
@pytest.mark.parametrize("mode", ["soft", "hard"])
@pytest.mark.parametrize("rule", ["universal", "minimax", "sure"])
def test_denoise_equals_shrinkage_spelled_out_with_pywt(rng, rule, mode, method):
    x = noisy_steps(rng, 1000)  # not a multiple of 2**4: the stationary path pads 8 samples
    y = wavelet_denoise(x, wavelet="sym4", level=4, threshold=rule, mode=mode, method=method)
    assert_allclose(y, denoise_by_hand(x, "sym4", 4, rule, mode, method), rtol=0, atol=1e-10)


def test_default_level_is_the_largest_useful_level_at_most_8(rng):
    x = noisy_steps(rng, 4096)  # pywt.dwt_max_level(4096, 'haar') = 12
    assert_allclose(wavelet_denoise(x, wavelet="haar"),
                    denoise_by_hand(x, "haar", 8, "universal", "soft", "decimated"),
                    rtol=0, atol=1e-10)
    y = noisy_steps(rng, 200)  # pywt.dwt_max_level(200, 'db4') = 4
    assert_allclose(wavelet_denoise(y, wavelet="db4"),
                    denoise_by_hand(y, "db4", 4, "universal", "soft", "decimated"),
                    rtol=0, atol=1e-10)


@pytest.mark.parametrize("n", [32, 33])
def test_minimax_threshold_is_zero_up_to_32_samples(rng, n):
    x = noisy_steps(rng, n)
    y = wavelet_denoise(x, wavelet="haar", level=2, threshold="minimax")
    if n == 32:
        assert_allclose(y, x, rtol=0, atol=1e-12)  # threshold 0: perfect reconstruction
    assert_allclose(y, denoise_by_hand(x, "haar", 2, "minimax", "soft", "decimated"),
                    rtol=0, atol=1e-12)


@pytest.mark.parametrize("rule", ["universal", "minimax", "sure"])
def test_rows_are_denoised_with_their_own_sigma_and_threshold(rng, rule):
    x = np.stack([noisy_steps(rng, 512), 5.0 * noisy_steps(rng, 512), np.zeros(512)])
    y = wavelet_denoise(x, wavelet="db4", level=3, threshold=rule)
    for row, out in zip(x, y, strict=True):
        assert_allclose(out, denoise_by_hand(row, "db4", 3, rule, "soft", "decimated"),
                        rtol=0, atol=1e-10)


@pytest.mark.parametrize("rule", ["universal", "minimax", "sure"])
def test_zero_noise_estimate_means_no_shrinkage(rng, rule):
    # pairs of equal samples: the finest Haar details are all 0, so sigma = 0, the
    # threshold is 0 at every level and the signal comes back unchanged
    x = np.repeat(rng.standard_normal(64), 2)
    y = wavelet_denoise(np.stack([x, noisy_steps(rng, 128)]), wavelet="haar", level=3,
                        threshold=rule, mode="hard")
    assert_allclose(y[0], x, rtol=0, atol=1e-12)


def test_a_wavelet_object_is_accepted(rng):
    x = noisy_steps(rng, 300)
    assert_allclose(wavelet_denoise(x, wavelet=pywt.Wavelet("sym4"), level=3),
                    wavelet_denoise(x, wavelet="sym4", level=3), rtol=0, atol=0)


def test_wavelet_errors_name_the_value():
    with pytest.raises(InvalidParameterError,
                       match=r"'wavelet'.*Allowed values are discrete wavelet names of "
                             r"pywt\.wavelist\(kind='discrete'\) \(e\.g\. 'db8', 'sym8', "
                             r"'coif3'\) or pywt\.Wavelet objects, but got 'morl'"):
        wavelet_denoise(np.ones(512), wavelet="morl")
    with pytest.raises(InvalidParameterError,
                       match=r"'wavelet'.*Allowed values are orthogonal wavelets \(the noise "
                             r"estimate assumes one\), but got 'bior2\.2'"):
        wavelet_denoise(np.ones(512), wavelet=pywt.Wavelet("bior2.2"))


def test_shortest_signals():
    x = np.array([1.0, 3.0, 2.0])
    assert wavelet_denoise(x[:2], wavelet="haar").shape == (2,)  # one Haar level
    assert_allclose(wavelet_denoise(x, wavelet="haar", level=1),
                    denoise_by_hand(x, "haar", 1, "universal", "soft", "decimated"), atol=1e-12)
    for wavelet in ("haar", "db2"):  # one sample is too short whatever the wavelet
        with pytest.raises(InvalidParameterError,
                           match="'x'.*arrays with at least 2 samples.*1 samples"):
            wavelet_denoise(x[:1], wavelet=wavelet)
    with pytest.raises(InvalidParameterError,
                       match="'x'.*at least 30 samples for wavelet 'db8'.*a signal of 10 samples"):
        wavelet_denoise(np.ones(10))


def test_level_up_to_the_maximum_is_accepted(rng):
    x = noisy_steps(rng, 256)  # pywt.dwt_max_level(256, 'db4') = 5
    assert_allclose(wavelet_denoise(x, wavelet="db4", level=5),
                    denoise_by_hand(x, "db4", 5, "universal", "soft", "decimated"),
                    rtol=0, atol=1e-10)
    with pytest.raises(InvalidParameterError,
                       match=r"'level'.*\[1, 5\] for 256 samples and wavelet 'db4', but got 6"):
        wavelet_denoise(x, wavelet="db4", level=6)


def test_denoising_is_logged_at_debug_level(rng, caplog):
    # five rows: the message shows the sigma of the first four
    x = np.stack([(k + 1) * noisy_steps(rng, 256) for k in range(5)])
    with caplog.at_level(logging.DEBUG, logger="cmtool.dsp._wavelet"):
        wavelet_denoise(x, wavelet="db4", level=3, threshold="sure", mode="hard")
    sigma = np.median(np.abs(pywt.wavedec(x, "db4", mode="periodization", level=3)[-1]),
                      axis=-1) / MAD
    expected = (f"wavelet_denoise: db4 level 3, sure hard threshold, sigma "
                f"{np.round(sigma[:4], 6).tolist()}")
    assert [r.getMessage() for r in caplog.records] == [expected]


def test_noise_sigma_of_one_row_is_a_float_and_of_rows_an_array(rng):
    d = rng.standard_normal((3, 101)) * np.array([[1.0], [2.0], [3.0]])
    s = noise_sigma(d[0])
    assert type(s) is float
    assert s == pytest.approx(np.median(np.abs(d[0])) / MAD, rel=1e-12)
    rows = noise_sigma(d)
    assert isinstance(rows, np.ndarray) and rows.shape == (3,)
    assert_allclose(rows, np.median(np.abs(d), axis=1) / MAD, rtol=1e-12)
    assert_allclose(noise_sigma(d.T, axis=0), rows, rtol=0, atol=0)


def test_noise_sigma_errors_name_detail():
    with pytest.raises(InvalidParameterError, match="'detail'.*non-empty"):
        noise_sigma([])


@pytest.mark.parametrize("rule", ["universal", "sure", "minimax"])
@pytest.mark.parametrize("mode", ["soft", "hard"])
@pytest.mark.parametrize("method", ["decimated", "stationary"])
def test_a_float32_signal_is_denoised_in_float32_whatever_the_rule(rng, rule, mode, method):
    # soft 'universal' and 'minimax' thresholds came out float64, 'sure' and hard float32
    x = rng.standard_normal(2048)
    kw = {"threshold": rule, "mode": mode, "method": method}
    single = wavelet_denoise(x.astype(np.float32), **kw)
    assert single.dtype == np.float32
    assert wavelet_denoise(x.astype(np.float16), **kw).dtype == np.float32
    assert_allclose(single, wavelet_denoise(x, **kw), atol=1e-4 * np.std(x))
