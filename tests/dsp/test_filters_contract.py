"""Band-pass contract: one-sided designs, sosfiltfilt minimum length, gain domain and dtype."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from cmtool.dsp import bandpass, zero_phase_gain
from cmtool.exceptions import InvalidParameterError

FS = 10_000.0


@pytest.mark.parametrize(("band", "btype", "edges"), [
    ((None, 2500.0), "lowpass", 2500.0),
    ((500.0, None), "highpass", 500.0),
])
def test_one_sided_bands_filter_like_scipy_sosfiltfilt(rng, band, btype, edges):
    x = rng.standard_normal(2000)
    sos = signal.butter(3, edges, btype=btype, fs=FS, output="sos")
    assert_allclose(bandpass(x, FS, band, order=3), signal.sosfiltfilt(sos, x), rtol=0,
                    atol=1e-12)


@pytest.mark.parametrize(("band", "order", "padlen"), [
    ((None, 1000.0), 1, 6),  # one first-order section: 3 * (2 + 1 - 1)
    ((None, 1000.0), 3, 12),  # a first-order and a second-order section: 3 * (4 + 1 - 1)
    ((1000.0, 2000.0), 4, 27),  # four second-order sections: 3 * (8 + 1)
])
def test_shortest_signal_is_one_more_than_sosfiltfilt_padlen(band, order, padlen):
    low, high = band
    edges, btype = (high, "lowpass") if low is None else ((low, high), "bandpass")
    sos = signal.butter(order, edges, btype=btype, fs=FS, output="sos")
    x = np.cos(np.arange(padlen + 1))
    assert_allclose(bandpass(x, FS, band, order=order), signal.sosfiltfilt(sos, x),
                    rtol=0, atol=1e-12)
    with pytest.raises(InvalidParameterError,
                       match=rf"'x'.*longer than {padlen} samples.*a signal of {padlen} samples"):
        bandpass(x[:padlen], FS, band, order=order)


def test_gain_default_order_is_4():
    f = np.linspace(0.0, FS / 2, 101)
    band = (1000.0, 3000.0)
    assert_allclose(zero_phase_gain(f, FS, band), zero_phase_gain(f, FS, band, order=4),
                    rtol=0, atol=0)
    sos = signal.butter(4, band, btype="bandpass", fs=FS, output="sos")
    _, h = signal.sosfreqz(sos, worN=f[1:-1], fs=FS)
    assert_allclose(zero_phase_gain(f[1:-1], FS, band), np.abs(h) ** 2, rtol=0, atol=1e-12)


def test_gain_of_order_1_matches_the_design():
    f = np.array([0.5, 10.0, 700.0, 2000.0, 4000.0])
    sos = signal.butter(1, 2000.0, btype="highpass", fs=FS, output="sos")
    _, h = signal.sosfreqz(sos, worN=f, fs=FS)
    assert_allclose(zero_phase_gain(f, FS, (2000.0, None), order=1), np.abs(h) ** 2, rtol=1e-9)


@pytest.mark.parametrize("order", [0, -2])
def test_gain_rejects_order_below_1(order):
    with pytest.raises(InvalidParameterError, match="'order'.*integers >= 1"):
        zero_phase_gain(1000.0, FS, (1000.0, 2000.0), order=order)


def test_gain_clips_frequencies_to_0_and_nyquist():
    band = (None, 2000.0)
    assert_allclose(zero_phase_gain([-300.0, -1.0], FS, band), [1.0, 1.0], rtol=0, atol=0)
    nyq = zero_phase_gain(FS / 2, FS, (1000.0, None))
    assert_allclose(zero_phase_gain([0.6 * FS, 0.75 * FS, 2 * FS], FS, (1000.0, None)), nyq,
                    rtol=0, atol=0)
    assert_allclose(zero_phase_gain([0.6 * FS, 0.75 * FS], FS, band),
                    zero_phase_gain(FS / 2, FS, band), rtol=0, atol=0)


def test_gain_is_exactly_zero_at_dc_for_highpass_and_bandpass():
    assert zero_phase_gain(0.0, FS, (500.0, None)) == 0.0
    assert zero_phase_gain(0.0, FS, (500.0, 1500.0)) == 0.0


def test_gain_far_in_the_stop_band_underflows_to_zero_without_warning():
    # |p| ** 16 overflows near DC and Nyquist: the gain is 0 there, quietly
    f = np.array([1e-30, 1e-3, FS / 2])
    g = zero_phase_gain(f, FS, (1000.0, 1100.0), order=8)
    assert np.all(np.isfinite(g))
    assert g[0] == 0.0
    assert_allclose(g, 0.0, rtol=0, atol=1e-100)


def test_gain_is_float64_for_any_frequency_dtype():
    f32 = np.array([500.0, 1500.0, 2500.0], dtype=np.float32)
    g = zero_phase_gain(f32, FS, (1000.0, 3000.0))
    assert g.dtype == np.float64
    assert_allclose(g, zero_phase_gain(f32.astype(np.float64), FS, (1000.0, 3000.0)),
                    rtol=1e-13)


def test_lowpass_gain_below_a_quarter_of_fs_matches_the_design():
    # away from fs/4, where tan(pi f_c / fs) = 1 would hide p = W / Wh versus W * Wh
    f = np.linspace(0.0, FS / 2, 41)[1:-1]
    sos = signal.butter(2, 1000.0, btype="lowpass", fs=FS, output="sos")
    _, h = signal.sosfreqz(sos, worN=f, fs=FS)
    assert_allclose(zero_phase_gain(f, FS, (None, 1000.0), order=2), np.abs(h) ** 2, rtol=0,
                    atol=1e-12)


@pytest.mark.parametrize(("freqs", "got"), [
    ([np.nan], r"\[nan\]"),             # was a gain of 0
    (None, "None"),                     # was a gain of 0, as NaN
    ([np.inf], r"\[inf\]"),
    ([1000.0 + 1j], r"\[\(1000\+1j\)\]"),  # was float()'s TypeError
    (["1000"], r"\['1000'\]"),          # was numpy's ValueError
])
def test_gain_refuses_frequencies_that_are_not_finite_real_numbers(freqs, got):
    with pytest.raises(InvalidParameterError,
                       match=rf"'freqs' parameter. Allowed values are finite real frequencies "
                             rf"in Hz \(clipped to \[0, fs/2\]\), but got {got} instead"):
        zero_phase_gain(freqs, FS, (1000.0, 3000.0))
