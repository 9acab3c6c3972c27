"""Envelope contract: fast-length padding of odd lengths, band order, fs checks, gain cache."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import fft, signal

from cmtool.dsp import analytic_signal, envelope, zero_phase_gain
from cmtool.dsp._envelope import _band_and_hilbert
from cmtool.exceptions import InvalidParameterError

FS = 1000.0


def padded_hilbert(x):
    """scipy's analytic signal of ``x`` zero-padded to the real FFT's next fast length."""
    n = x.shape[-1]
    m = fft.next_fast_len(n, real=True)
    return signal.hilbert(np.pad(x, [(0, 0)] * (x.ndim - 1) + [(0, m - n)]), axis=-1)[..., :n]


@pytest.mark.parametrize("n", [7, 13, 15, 45, 97])
def test_analytic_signal_of_odd_and_prime_lengths_is_the_padded_hilbert(rng, n):
    # 7 -> 8, 13 -> 15, 97 -> 100 are padded; 15 and 45 are odd fast lengths themselves
    x = rng.standard_normal((2, n))
    z = analytic_signal(x)
    assert z.shape == (2, n)
    assert_allclose(z, padded_hilbert(x), rtol=0, atol=1e-12)
    assert_allclose(analytic_signal(x.T, axis=0), z.T, rtol=0, atol=0)


@pytest.mark.parametrize("n", [15, 45])
def test_band_envelope_of_odd_fast_length_is_the_gain_weighted_padded_hilbert(rng, n):
    x = rng.standard_normal(n)
    band = (100.0, 300.0)
    spec = np.fft.rfft(x) * zero_phase_gain(np.fft.rfftfreq(n, 1 / FS), FS, band)
    xb = np.fft.irfft(spec, n)
    expected = np.abs(signal.hilbert(xb))
    assert_allclose(envelope(x, FS, band=band), expected, rtol=0, atol=1e-12)
    assert_allclose(envelope(x, FS, band=band, squared=True), expected ** 2, rtol=0, atol=1e-12)


@pytest.mark.parametrize("order", [1, 2])
def test_band_envelope_of_a_tone_is_its_amplitude_times_the_butterworth_gain(order):
    # 50 cycles of 50 Hz in 1000 samples (a fast length): periodic, no end effects
    t = np.arange(1000) / FS
    x = 2.0 * np.cos(2 * np.pi * 50.0 * t)
    wl, wh, w = np.tan(np.pi * 100.0 / FS), np.tan(np.pi * 300.0 / FS), np.tan(np.pi * 50.0 / FS)
    p = (w * w - wl * wh) / (w * (wh - wl))
    gain = 1.0 / (1.0 + p ** (2 * order))
    assert_allclose(envelope(x, FS, band=(100.0, 300.0), order=order), 2.0 * gain, rtol=1e-9)


@pytest.mark.parametrize("order", [0, -1])
def test_envelope_rejects_order_below_1(order):
    with pytest.raises(InvalidParameterError, match="'order'.*integers >= 1"):
        envelope(np.ones(64), FS, band=(100.0, 200.0), order=order)


def test_fs_without_band_is_checked_and_changes_nothing(rng):
    x = rng.standard_normal(200)
    assert_allclose(envelope(x, FS), envelope(x), rtol=0, atol=0)
    with pytest.raises(InvalidParameterError, match="'fs'.*positive finite numbers"):
        envelope(x, -1.0)


def test_gain_cache_is_filled_once_per_fft_length_and_reused(rng):
    x = rng.standard_normal((1, 100))
    band = (100.0, 300.0)
    gains = {}
    xb, h = _band_and_hilbert(x, FS, band, 4, gains)
    assert list(gains) == [100]
    assert_allclose(gains[100], zero_phase_gain(np.fft.rfftfreq(100, 1 / FS), FS, band),
                    rtol=0, atol=0)
    # a cached gain is used as it is: an all-pass gain leaves the signal unfiltered
    gains[100] = np.ones(51)
    xb2, h2 = _band_and_hilbert(x, FS, band, 4, gains)
    assert_allclose(xb2, x, rtol=0, atol=1e-12)
    assert_allclose(h2, np.imag(signal.hilbert(x)), rtol=0, atol=1e-12)
