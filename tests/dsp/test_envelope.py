"""Envelope: AM closed form, envelope >= |x|, scipy's hilbert, band-pass first, validation."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from cmtool.dsp import analytic_signal, envelope
from cmtool.exceptions import InvalidParameterError

FS = 10_000.0
T = np.arange(10_000) / FS  # 1 s: every frequency below is periodic in the record


def am(m=0.5, fm=30.0, fc=2000.0):
    return (1 + m * np.cos(2 * np.pi * fm * T)) * np.cos(2 * np.pi * fc * T)


def test_envelope_of_am_signal_is_the_modulation():
    # periodic record, carrier above the modulation: the Hilbert envelope is exact
    assert_allclose(envelope(am()), 1 + 0.5 * np.cos(2 * np.pi * 30 * T), rtol=0, atol=1e-9)
    assert_allclose(envelope(am(), squared=True), (1 + 0.5 * np.cos(2 * np.pi * 30 * T)) ** 2,
                    rtol=0, atol=1e-9)


def test_band_removes_an_interfering_tone():
    x = am() + 3.0 * np.sin(2 * np.pi * 120 * T)
    e = envelope(x, FS, band=(1500.0, 2500.0))
    assert_allclose(e, 1 + 0.5 * np.cos(2 * np.pi * 30 * T), rtol=0, atol=1e-3)


def test_envelope_is_at_least_the_signal(rng):
    x = rng.standard_normal((3, 4000))
    assert np.all(envelope(x) >= np.abs(x) - 1e-12)


def test_analytic_signal_matches_scipy_hilbert(rng):
    x = rng.standard_normal(1024)  # a fast length: no padding, identical
    assert_allclose(analytic_signal(x), signal.hilbert(x), rtol=0, atol=1e-12)
    x2 = rng.standard_normal((4, 256))
    assert_allclose(analytic_signal(x2.T, axis=0), signal.hilbert(x2, axis=-1).T, atol=1e-12)


def test_errors():
    with pytest.raises(InvalidParameterError, match="'fs'.*when a band is given"):
        envelope(am(), band=(1000.0, 3000.0))
    with pytest.raises(InvalidParameterError, match="'band'.*fs/2 = 5000 Hz"):
        envelope(am(), FS, band=(1000.0, 6000.0))
    with pytest.raises(InvalidParameterError, match="'squared'.*True and False"):
        envelope(am(), squared="yes")
    with pytest.raises(InvalidParameterError, match="'x'.*non-empty"):
        envelope([])
