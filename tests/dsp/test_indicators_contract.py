"""Indicator contracts: float64 results whatever the input precision, NaN only for 0/0."""

import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool.dsp import INDICATOR_NAMES, impulse_factor, indicators, rms


def test_float32_signals_give_float64_results():
    x = np.random.default_rng(30).standard_normal((3, 500)).astype(np.float32)
    ind = indicators(x)
    for name in INDICATOR_NAMES:
        assert ind[name].dtype == np.float64, name
    out = rms(x)
    assert out.dtype == np.float64
    assert_allclose(out, np.sqrt(np.mean(x.astype(np.float64) ** 2, axis=-1)), rtol=1e-6)
    assert isinstance(rms(x[0]), float)


@pytest.mark.skipif(not np.float64(5e-324) * 1.0 > 0, reason="subnormal floats are flushed "
                    "to zero in this process (a library built with fast-math is loaded)")
def test_a_non_zero_signal_whose_denominator_would_underflow_gives_its_true_ratio():
    # NaN is kept for 0/0 (an all-zero signal); here mean |x| = 5e-324 / 1000 underflows to 0
    # unscaled, but the indicators are computed on the signal scaled to a peak below 1: the
    # impulse factor is exactly 1000 (it was inf before the scaling)
    x = np.zeros(1000)
    x[10] = 5e-324
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        value = impulse_factor(x)
        both = impulse_factor(np.stack([x, np.zeros(1000)]))
    assert value == 1000.0
    assert both[0] == 1000.0 and np.isnan(both[1])
    assert both.dtype == np.float64


def test_half_precision_signals_are_reduced_in_single_precision():
    # products of float16 keep about 3 digits: the kurtosis of an impulsive signal was 2 % off
    g = np.random.default_rng(0)
    x = g.standard_normal(20_000)
    x[::500] *= 12
    half = x.astype(np.float16)
    got, wide = indicators(half), indicators(half.astype(np.float64))
    for name in INDICATOR_NAMES:
        assert_allclose(got[name], wide[name], rtol=1e-5, err_msg=name)
