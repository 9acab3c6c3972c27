"""Cepstrum pre-whitening: unit magnitude, phase kept, harmonics removed, impulses kept."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool.dsp import (
    amplitude_spectrum,
    cepstrum_prewhiten,
    envelope_spectrum,
    harmonic_family,
    kurtosis,
)
from cmtool.exceptions import InvalidParameterError

FS = 20_000.0
N = 2 ** 16
FAULT = 137.0


@pytest.fixture
def machine(rng):
    """Strong 50 Hz harmonic series (20 lines of amplitude 3) + a weak bearing impulse train."""
    t = np.arange(N) / FS
    harmonics = sum(3.0 * np.cos(2 * np.pi * 50 * k * t + rng.uniform(0, 2 * np.pi))
                    for k in range(1, 21))
    tb = np.arange(400) / FS
    burst = np.exp(-1200 * tb) * np.sin(2 * np.pi * 4000 * tb)
    impulses = np.zeros(N + 400)
    for start in np.arange(0, N / FS, 1 / FAULT):
        i = int(round(start * FS))
        impulses[i:i + 400] += burst
    return harmonics + impulses[:N] + 0.05 * rng.standard_normal(N)


def test_unit_magnitude_and_phase_kept(rng):
    x = rng.standard_normal(1000)
    y = cepstrum_prewhiten(x)
    spec_x, spec_y = np.fft.rfft(x), np.fft.rfft(y)
    assert_allclose(np.abs(spec_y), 1.0, rtol=1e-12)
    assert_allclose(spec_y, spec_x / np.abs(spec_x), rtol=0, atol=1e-12)


def test_zero_bins_stay_zero_and_axis():
    x = np.zeros((2, 64))
    x[:, 0] = 1.0
    assert_allclose(cepstrum_prewhiten(x), x, atol=1e-15)  # a unit impulse is already white
    assert np.all(cepstrum_prewhiten(np.zeros(16)) == 0.0)
    x2 = np.random.default_rng(1).standard_normal((3, 100))
    assert_allclose(cepstrum_prewhiten(x2.T, axis=0), cepstrum_prewhiten(x2).T, atol=1e-15)


def test_removes_the_harmonic_series(machine):
    before = harmonic_family(amplitude_spectrum(machine, FS, window="boxcar"), 50.0,
                             n_harmonics=20, tol=1.0)
    after = harmonic_family(amplitude_spectrum(cepstrum_prewhiten(machine), FS,
                                               window="boxcar"), 50.0, n_harmonics=20, tol=1.0)
    assert before.snr.min() > 50          # measured 85
    assert_allclose(after.snr, 1.0, rtol=0.05)  # flat spectrum: the lines are gone


def test_keeps_the_impulse_train(machine):
    y = cepstrum_prewhiten(machine)
    assert kurtosis(y) > max(10.0, 3 * kurtosis(machine))  # measured 2.6-3.4 -> ~20
    env_x, env_y = envelope_spectrum(machine, FS), envelope_spectrum(y, FS)
    # before: the 50 Hz beat dominates the envelope; after: the fault lines do
    assert harmonic_family(env_x, 50.0, n_harmonics=1, tol=1.0).snr[0] > 1000
    assert harmonic_family(env_y, 50.0, n_harmonics=1, tol=1.0).snr[0] < 3
    fault = harmonic_family(env_y, FAULT, n_harmonics=3, tol=2.0)
    assert fault.snr.min() > 6  # measured 9.3-10.1
    assert np.all(np.abs([h.peak.freq for h in fault.harmonics]
                         - FAULT * np.arange(1, 4)) < env_y.df)


def test_bad_input():
    with pytest.raises(InvalidParameterError, match="'x'.*finite"):
        cepstrum_prewhiten([1.0, np.nan])
    with pytest.raises(InvalidParameterError, match="'axis'"):
        cepstrum_prewhiten(np.ones(4), axis=1)
