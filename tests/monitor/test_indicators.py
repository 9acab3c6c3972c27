"""Trend indicators: velocity RMS in the ISO band (frequency-domain integration) and the rest."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool.exceptions import InvalidParameterError
from cmtool.monitor import ISO_BAND_HZ, trend_indicators, velocity_rms

FS = 10_000.0


def _sine(f, amplitude=1.0, seconds=2.0, phase=0.3):
    t = np.arange(int(seconds * FS)) / FS
    return amplitude * np.sin(2 * np.pi * f * t + phase)


@pytest.mark.parametrize("f", [20.0, 100.0, 433.0, 900.0])
def test_a_sinusoid_integrates_to_its_velocity(f):
    # a = A sin(2 pi f t) is a velocity of amplitude A / (2 pi f): RMS A / (2 pi f sqrt 2)
    expected = 2.5 / (2 * np.pi * f * np.sqrt(2))
    # 0.5 %: the Hann window spreads a line over neighbouring bins of other 1/f weights
    assert_allclose(velocity_rms(_sine(f, 2.5), FS), expected, rtol=5e-3, atol=0)


def test_lines_outside_the_band_do_not_count():
    inside = _sine(100.0)
    for f_out in (3.0, 2000.0):
        both = inside + _sine(f_out, 5.0)
        assert_allclose(velocity_rms(both, FS), velocity_rms(inside, FS), rtol=1e-2, atol=0)


def test_two_lines_add_in_power():
    a, b = _sine(50.0), _sine(300.0, 4.0, phase=1.1)
    expected = math.hypot(velocity_rms(a, FS), velocity_rms(b, FS))
    assert_allclose(velocity_rms(a + b, FS), expected, rtol=1e-3, atol=0)


def test_the_mean_and_the_axis():
    x = np.stack([_sine(100.0) + 7.0, _sine(200.0)])
    v = velocity_rms(x, FS)
    assert v.shape == (2,)
    assert_allclose(v, [velocity_rms(_sine(100.0), FS), velocity_rms(_sine(200.0), FS)],
                    rtol=1e-9, atol=0)
    assert_allclose(velocity_rms(x.T, FS, axis=0), v, rtol=1e-12, atol=0)


def test_a_custom_band():
    x = _sine(5.0) + _sine(100.0)
    assert velocity_rms(x, FS, band=(2.0, 1000.0)) > 3 * velocity_rms(x, FS)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"band": (100.0, 10.0)}, "'band'"),
    ({"band": (10.0, 6000.0)}, "'band'"),
    ({"band": "10-1000"}, "'band'"),
    ({"band": (0.0, 100.0)}, "'band'"),
])
def test_bad_bands_name_the_parameter(kwargs, match):
    with pytest.raises(InvalidParameterError, match=match):
        velocity_rms(_sine(100.0), FS, **kwargs)


def test_a_rate_too_low_for_the_iso_band_names_the_rate_not_the_band():
    # it named the 'band' parameter, which the caller never gave
    with pytest.raises(InvalidParameterError) as info:
        velocity_rms(_sine(100.0), 1538.0)
    assert str(info.value) == (
        "Invalid value for the 'fs' parameter. Allowed values are sample rates of at least "
        "2000 Hz for the ISO band 10-1000 Hz (or give a band), but got 1538.0 instead.")
    assert velocity_rms(_sine(100.0), 1538.0, band=(10.0, 700.0)) > 0  # a band that fits


def test_a_signal_too_short_for_the_band_is_refused():
    with pytest.raises(InvalidParameterError, match="at least 0.4 s"):
        velocity_rms(_sine(100.0, seconds=0.3), FS)


def test_indicators_of_gaussian_noise(rng):
    x = 2.0 * rng.standard_normal(100_000) + 1.0
    ind = trend_indicators(x, FS)
    assert set(ind) == {"acceleration_rms", "velocity_rms", "kurtosis", "crest_factor", "sr"}
    assert_allclose(ind["acceleration_rms"], 2.0, rtol=0.02, atol=0)  # the mean is removed
    assert_allclose(ind["kurtosis"], 3.0, rtol=0, atol=0.1)
    # SR of a Gaussian of std s: (E sqrt|x|)^2 = s sqrt(2) Gamma(3/4)^2 / pi
    assert_allclose(ind["sr"], 2.0 * math.sqrt(2) * math.gamma(0.75) ** 2 / math.pi,
                    rtol=0.02, atol=0)
    assert ind["crest_factor"] > 3


@pytest.mark.parametrize("scale", [1e200, 1e-300, 1e308 / 20.0])
def test_trend_indicators_are_finite_and_scale_invariant(rng, scale):
    # at 1e200 the squares overflowed: RuntimeWarnings, acceleration_rms, velocity_rms and
    # kurtosis NaN (null in the trend) and crest_factor 0.0; at 1e-300 they underflowed
    x = rng.standard_normal(10_000) + 0.5
    ref = trend_indicators(x, FS)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ind = trend_indicators(x * scale, FS)
        velocity = velocity_rms(np.stack([x, 1e-300 * x]) * scale, FS)
    for name, value in ind.items():
        dimensional = name in ("acceleration_rms", "velocity_rms", "sr")
        assert math.isfinite(value), name
        assert_allclose(value, ref[name] * (scale if dimensional else 1.0), rtol=1e-10,
                        err_msg=name)
    assert_allclose(velocity, np.array([1.0, 1e-300]) * ref["velocity_rms"] * scale,
                    rtol=1e-10)


def test_velocity_is_nan_where_the_iso_band_does_not_fit(rng):
    assert math.isnan(trend_indicators(rng.standard_normal(1000), FS)["velocity_rms"])
    assert math.isnan(trend_indicators(rng.standard_normal(4000), 1500.0)["velocity_rms"])
    assert ISO_BAND_HZ == (10.0, 1000.0)


def test_indicators_need_one_channel():
    with pytest.raises(InvalidParameterError, match="'x'"):
        trend_indicators(np.zeros((2, 5000)), FS)
