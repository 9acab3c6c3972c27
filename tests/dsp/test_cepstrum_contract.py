"""Cepstrum pre-whitening contracts: any length keeps its shape, zero-magnitude bins stay zero."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool.dsp import cepstrum_prewhiten


@pytest.mark.parametrize("n", [7, 999, 1000])
def test_whitened_signal_has_the_length_of_the_input(n):
    x = np.random.default_rng(20).standard_normal((2, n))
    y = cepstrum_prewhiten(x)
    assert y.shape == (2, n)
    spec_x, spec_y = np.fft.rfft(x), np.fft.rfft(y)
    assert_allclose(spec_y, spec_x / np.abs(spec_x), rtol=0, atol=1e-12)


def test_odd_length_along_the_first_axis():
    x = np.random.default_rng(21).standard_normal((101, 3))
    y = cepstrum_prewhiten(x, axis=0)
    assert y.shape == (101, 3)
    assert_allclose(y, cepstrum_prewhiten(x.T).T, atol=1e-15)


@pytest.mark.parametrize("n", [16, 64, 256])
def test_constant_signal_whitens_to_the_constant_one_over_n(n):
    # only the DC bin is non-zero (exactly, for these lengths): it becomes 1, the rest stay 0
    for level in (1.0, -3.0):
        y = cepstrum_prewhiten(np.full(n, level))
        assert_allclose(y, np.full(n, np.sign(level) / n), rtol=1e-12, atol=0)
