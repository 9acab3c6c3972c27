"""Band-pass: pass band, stop band, zero phase, closed-form gain, validation."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from cmtool.dsp import bandpass, zero_phase_gain
from cmtool.exceptions import InvalidParameterError

FS = 10_000.0
T = np.arange(20_000) / FS


def test_passes_in_band_and_rejects_out_of_band_with_zero_phase():
    inband = np.sin(2 * np.pi * 2000 * T + 0.3)
    low = np.sin(2 * np.pi * 100 * T)
    y = bandpass(inband + low, FS, (1000.0, 3000.0))
    core = slice(2000, -2000)
    # |H|^2 at 2000 Hz is 1 to 1e-6 and at 100 Hz below 1e-8 (order 4, forward-backward)
    assert_allclose(y[core], inband[core], rtol=0, atol=2e-4)
    assert zero_phase_gain(100.0, FS, (1000.0, 3000.0)) < 1e-8


def test_gain_matches_the_squared_design_response():
    f = np.linspace(1.0, FS / 2 - 1.0, 500)
    for band, btype, edges in [((1000.0, 3000.0), "bandpass", (1000.0, 3000.0)),
                               ((None, 2500.0), "lowpass", 2500.0),
                               ((500.0, None), "highpass", 500.0)]:
        sos = signal.butter(3, edges, btype=btype, fs=FS, output="sos")
        _, h = signal.sosfreqz(sos, worN=f, fs=FS)
        assert_allclose(zero_phase_gain(f, FS, band, order=3), np.abs(h) ** 2, rtol=0,
                        atol=1e-12)


def test_edges_are_at_minus_6_db():
    assert_allclose(zero_phase_gain([1000.0, 3000.0], FS, (1000.0, 3000.0)), 0.5, atol=1e-12)


def test_axis(rng):
    x = rng.standard_normal((2, 3000))
    y = bandpass(x, FS, (500.0, 1500.0))
    assert_allclose(bandpass(x.T, FS, (500.0, 1500.0), axis=0), y.T, atol=1e-12)


@pytest.mark.parametrize(("band", "match"), [
    ((0.0, 1000.0), r"'band'.*0 < low < high < fs/2 = 5000 Hz"),
    ((1000.0, 5000.0), r"'band'.*fs/2 = 5000 Hz"),
    ((3000.0, 1000.0), r"'band'.*low < high"),
    ((None, None), r"'band'"),
    ((1000.0,), r"'band'"),
    ("wide", r"'band'"),
    ((-5.0, 100.0), r"'band'"),
])
def test_bad_band(band, match):
    with pytest.raises(InvalidParameterError, match=match):
        bandpass(np.ones(1000), FS, band)


@pytest.mark.parametrize(("fs", "allowed"), [
    (0.0, "positive finite numbers"), (-1.0, "positive finite numbers"),
    (np.nan, "positive finite numbers"), ("fast", "numbers, not text"),
])
def test_bad_fs(fs, allowed):
    with pytest.raises(InvalidParameterError, match=f"'fs'.*{allowed}"):
        bandpass(np.ones(1000), fs, (1.0, 2.0))


def test_short_signal_and_bad_order():
    with pytest.raises(InvalidParameterError, match="'x'.*longer than 27 samples"):
        bandpass(np.ones(20), FS, (1000.0, 2000.0))
    with pytest.raises(InvalidParameterError, match="'order'.*integers >= 1"):
        bandpass(np.ones(200), FS, (1000.0, 2000.0), order=0)


@pytest.mark.parametrize(("fs", "band", "order"), [
    (FS, (0.4 * FS, 0.49 * FS), 100),     # poles beyond float64 near Nyquist: NaN sections
    (FS, (0.05 * FS, 0.2 * FS), 1000),    # scipy's OverflowError
    (1e12, (10.0, 40.0), 4),              # scipy's LinAlgError
])
def test_a_filter_float64_cannot_compute_is_refused_by_name(fs, band, order):
    with pytest.raises(InvalidParameterError, match="'order'.*float64 can compute") as info:
        bandpass(np.ones(100_000), fs, band, order=order)
    assert "\n" not in str(info.value)


def test_high_orders_that_can_be_computed_are_taken():
    # order 64 on a band 0.6 % of Nyquist wide: its design matches the closed form and the
    # recursion keeps a centre-band sine to 1e-5 (the Notes of bandpass give the figures)
    fs = 10_000.0
    x = np.sin(2 * np.pi * 20.0 * np.arange(400_000) / fs)
    y = bandpass(x, fs, (10.0, 40.0), order=64)
    assert np.max(np.abs(y[180_000:220_000])) == pytest.approx(1.0, abs=1e-5)
