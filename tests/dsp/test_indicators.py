"""Indicators: SR amplitude by hand (eq. 15), closed forms, scipy references."""

import warnings

import numpy as np
import pytest
import scipy.stats
from numpy.testing import assert_allclose

from cmtool.dsp import (
    INDICATOR_NAMES,
    clearance_factor,
    crest_factor,
    impulse_factor,
    indicators,
    kurtosis,
    peak,
    rms,
    shape_factor,
    skewness,
    sqrt_amplitude,
)
from cmtool.exceptions import InvalidParameterError


@pytest.mark.parametrize(("x", "expected"), [
    ([1.0, -4.0, 9.0, 0.0], ((1 + 2 + 3 + 0) / 4) ** 2),   # 2.25
    ([0.25, -0.25], 0.25),                                 # ((0.5 + 0.5) / 2)^2
    ([1.0, 0.0], 0.25),                                    # (1 / 2)^2
    ([-7.0, -7.0, -7.0], 7.0),                             # constant: |c|
    ([16.0, 0.0, 0.0, 0.0], 1.0),                          # (4 / 4)^2
    ([2.0, 8.0], (np.sqrt(2) + np.sqrt(8)) ** 2 / 4),      # (3 sqrt 2 / 2)^2 = 4.5
])
def test_sqrt_amplitude_hand_computed(x, expected):
    assert_allclose(sqrt_amplitude(x), expected, rtol=1e-15, atol=0)


def test_sqrt_amplitude_is_not_mean_removed_and_works_along_axis():
    x = np.array([[1.0, 4.0], [9.0, 16.0]])
    assert_allclose(sqrt_amplitude(x), [2.25, 12.25], rtol=1e-15)
    assert_allclose(sqrt_amplitude(x, axis=0), [4.0, 9.0], rtol=1e-15)
    assert sqrt_amplitude(x + 100).tolist() != sqrt_amplitude(x).tolist()


def test_sine_closed_forms():
    x = 3.0 * np.sin(2 * np.pi * np.arange(100_000) / 1000)  # 1000 samples per period
    assert_allclose(rms(x), 3.0 / np.sqrt(2), rtol=1e-12)
    assert_allclose(peak(x), 3.0, rtol=1e-12)
    assert_allclose(crest_factor(x), np.sqrt(2), rtol=1e-12)
    assert_allclose(kurtosis(x), 1.5, rtol=1e-10)
    assert_allclose(skewness(x), 0.0, atol=1e-10)
    assert_allclose(shape_factor(x), np.pi / (2 * np.sqrt(2)), rtol=1e-5)  # sampled: 3e-6
    assert_allclose(impulse_factor(x), np.pi / 2, rtol=1e-5)
    # SR of a sine: A (E sqrt|sin|)^2 with E sqrt|sin| = Gamma(3/4) / (sqrt(pi) Gamma(5/4))
    from math import gamma, pi, sqrt
    mean_sqrt = gamma(0.75) / (sqrt(pi) * gamma(1.25))
    # sqrt|sin| has a cusp at each zero: the sampled mean converges slowly (9e-5 here)
    assert_allclose(sqrt_amplitude(x), 3.0 * mean_sqrt ** 2, rtol=5e-4)
    assert_allclose(clearance_factor(x), 1.0 / mean_sqrt ** 2, rtol=5e-4)


def test_moments_match_scipy_and_gaussian_kurtosis_is_three(rng):
    x = rng.standard_normal((2, 200_000)) + [[0.0], [5.0]]
    assert_allclose(kurtosis(x), scipy.stats.kurtosis(x, axis=-1, fisher=False), rtol=1e-10)
    assert_allclose(skewness(x), scipy.stats.skew(x, axis=-1), rtol=1e-8, atol=1e-12)
    assert_allclose(kurtosis(x), 3.0, atol=0.05)  # std error of kurtosis ~ sqrt(24/n) = 0.011


def test_indicators_dict_is_consistent(rng):
    x = rng.standard_normal(1000) ** 3
    ind = indicators(x)
    assert tuple(ind) == INDICATOR_NAMES
    singles = {"sqrt_amplitude": sqrt_amplitude, "rms": rms, "peak": peak,
               "crest_factor": crest_factor, "kurtosis": kurtosis, "skewness": skewness,
               "impulse_factor": impulse_factor, "shape_factor": shape_factor,
               "clearance_factor": clearance_factor}
    for name, func in singles.items():
        assert isinstance(ind[name], float)
        assert_allclose(ind[name], func(x), rtol=1e-12)
    rows = indicators(np.stack([x, 2 * x]))
    assert_allclose(rows["rms"], [ind["rms"], 2 * ind["rms"]], rtol=1e-12)
    assert_allclose(rows["kurtosis"], [ind["kurtosis"]] * 2, rtol=1e-12)


def test_zero_signal_gives_nan_ratios_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ind = indicators(np.zeros(16))
    assert ind["rms"] == 0.0 and ind["sqrt_amplitude"] == 0.0
    assert np.isnan(ind["crest_factor"]) and np.isnan(ind["kurtosis"])


@pytest.mark.parametrize("scale", [1e200, 1e-300, 1e308 / 40.0])
def test_indicators_are_finite_and_scale_invariant_at_any_amplitude(rng, scale):
    # x**2 of 1e200 overflowed (rms inf, crest factor 0.0, kurtosis NaN with warnings);
    # x**4 of 1e-300 underflowed to 0 (kurtosis NaN)
    x = np.stack([rng.standard_normal(2000) ** 3, rng.standard_normal(2000)])
    ref = indicators(x)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ind = indicators(x * scale)
        singles = {"rms": rms(x * scale), "kurtosis": kurtosis(x * scale),
                   "crest_factor": crest_factor(x * scale)}
    for name in INDICATOR_NAMES:
        assert np.all(np.isfinite(ind[name])), name
        dimensional = name in ("rms", "peak", "sqrt_amplitude")
        assert_allclose(ind[name], ref[name] * (scale if dimensional else 1.0), rtol=1e-12,
                        err_msg=name)
    for name, value in singles.items():
        assert_allclose(value, ind[name], rtol=1e-15, err_msg=name)


def test_scaling_by_a_power_of_two_keeps_the_results_bit_identical(rng):
    x = rng.standard_normal(1000) ** 3
    assert rms(x) == np.sqrt(np.mean(x ** 2)) and peak(x) == np.max(np.abs(x))
    assert kurtosis(x) == kurtosis(x * 2.0 ** 600)


@pytest.mark.parametrize("bad", [[], [[]], [1.0, np.inf], "abc"])
def test_bad_signal(bad):
    with pytest.raises(InvalidParameterError, match="'x' parameter"):
        sqrt_amplitude(bad)
