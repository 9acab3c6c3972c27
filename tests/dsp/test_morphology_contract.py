"""Morphology contract: SE edge cases, dtype, MMF weights and heights, validation messages."""

import re
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from cmtool.dsp import (
    dilation,
    erosion,
    morphological_filter,
    multiscale_morphological_filter,
    structuring_element,
)
from cmtool.exceptions import InvalidParameterError


def window_min(x, length):
    """Flat erosion by definition: min of x over [n - c, n + L - 1 - c], c = (L - 1) // 2."""
    c = (length - 1) // 2
    return np.array([x[max(0, i - c):i + length - c].min() for i in range(len(x))])


def kurtosis(y):
    """Non-excess kurtosis m4 / m2**2, 0 for a constant output."""
    d = y - y.mean()
    m2 = np.mean(d ** 2)
    return np.mean(d ** 4) / m2 ** 2 if m2 > 0 else 0.0


@pytest.fixture
def signal(rng):
    return rng.standard_normal(200) + np.repeat(rng.standard_normal(8), 25)


# --------------------------------------------------------------------------- SE values
def test_one_sample_structuring_element_is_its_centre_height():
    assert_array_equal(structuring_element(1), [0.0])
    assert_array_equal(structuring_element(1, "triangle", height=2.0), [2.0])
    assert_array_equal(structuring_element(1, "semicircle", height=3.0), [3.0])
    assert_array_equal(structuring_element(1, "triangle"), [1.0])  # default height 1


def test_two_sample_shaped_structuring_elements_are_both_ends():
    # u = [-1, 1]: both samples are ends, where the triangle and semicircle are 0
    assert_allclose(structuring_element(2, "triangle", height=2.0), [0.0, 0.0], atol=1e-15)
    assert_allclose(structuring_element(2, "semicircle", height=2.0), [0.0, 0.0], atol=1e-15)


def test_semicircle_follows_its_formula():
    u = np.linspace(-1.0, 1.0, 9)
    assert_allclose(structuring_element(9, "semicircle", height=0.5),
                    0.5 * np.sqrt(1.0 - u ** 2), rtol=0, atol=1e-15)


def test_one_sample_array_se_shifts_the_signal_by_its_value(signal):
    assert_allclose(erosion(signal, [0.5]), signal - 0.5, rtol=0, atol=1e-15)
    assert_allclose(dilation(signal, [0.5]), signal + 0.5, rtol=0, atol=1e-15)


def test_all_zero_array_se_equals_the_flat_se(signal):
    assert_array_equal(erosion(signal, np.zeros(7)), erosion(signal, 7))
    assert_array_equal(dilation(signal, [0, 0, 0, 0]), dilation(signal, 4))


@pytest.mark.parametrize("se", [10, np.zeros(10), structuring_element(10, "triangle")])
def test_se_as_long_as_the_signal_is_accepted(se):
    x = np.array([3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0, 5.0, 3.0])
    g = np.zeros(10) if np.isscalar(se) else np.asarray(se)
    c = 4  # (10 - 1) // 2
    expected = np.array([min(x[j] - g[j - i + c] for j in range(10) if 0 <= j - i + c < 10)
                         for i in range(10)])
    assert_allclose(erosion(x, se), expected, rtol=0, atol=1e-15)


def test_flat_erosion_at_scale_equal_to_the_signal_length_in_mmf():
    x = np.array([3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0, 5.0, 3.0])
    y = multiscale_morphological_filter(x, scales=[10], operator="erosion")
    assert_array_equal(y, window_min(x, 10))


@pytest.mark.parametrize("se", [5, structuring_element(5, "triangle", height=0.3)])
def test_float32_input_gives_float64_output(signal, se):
    x32 = signal.astype(np.float32)
    y = erosion(x32, se)
    assert y.dtype == np.float64
    assert_allclose(y, erosion(x32.astype(np.float64), se), rtol=0, atol=0)


# --------------------------------------------------------------------------- MMF
def test_mmf_array_weights_with_a_zero_weight_select_the_other_scale(signal):
    y = multiscale_morphological_filter(signal, scales=[3, 9], operator="gradient",
                                        weights=[0.0, 1.0])
    assert_allclose(y, morphological_filter(signal, 9, operator="gradient"), rtol=0, atol=1e-12)


def test_mmf_array_weights_below_one_are_used_as_given(signal):
    y = multiscale_morphological_filter(signal, scales=[3, 9], operator="tophat",
                                        weights=[0.25, 0.75])
    expected = (0.25 * morphological_filter(signal, 3, operator="tophat")
                + 0.75 * morphological_filter(signal, 9, operator="tophat"))
    assert_allclose(y, expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("shape", ["triangle", "semicircle"])
def test_mmf_shaped_with_explicit_height_uses_that_height(signal, shape):
    scales = [5, 9]
    y = multiscale_morphological_filter(signal, scales=scales, shape=shape, height=0.8)
    expected = np.mean([morphological_filter(signal, structuring_element(s, shape, height=0.8))
                        for s in scales], axis=0)
    assert_allclose(y, expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("operator", ["average", "gradient"])
def test_mmf_shaped_default_height_is_a_tenth_of_the_std(signal, operator):
    scales = [4, 7]
    h = 0.1 * np.std(signal)
    y = multiscale_morphological_filter(signal, scales=scales, shape="triangle",
                                        operator=operator)
    expected = np.mean([morphological_filter(signal, structuring_element(s, "triangle", height=h),
                                             operator=operator) for s in scales], axis=0)
    assert np.all(np.isfinite(y))
    assert_allclose(y, expected, rtol=0, atol=1e-12)


def test_mmf_shaped_default_height_of_a_constant_signal_is_a_flat_se(signal):
    # std 0 gives height 0: the SE is flat, the constant row passes unchanged
    x = np.vstack([np.full(signal.size, 2.5), signal])
    y = multiscale_morphological_filter(x, scales=[3, 6], shape="semicircle")
    assert_array_equal(y[0], 2.5)
    expected = multiscale_morphological_filter(signal, scales=[3, 6], shape="semicircle")
    assert_allclose(y[1], expected, rtol=0, atol=0)


def test_mmf_kurtosis_weights_are_computed_per_signal(rng):
    x = 0.1 * rng.standard_normal((2, 1500))
    x[0, 100::300] += 4.0  # impulsive row
    x[1] += np.sin(np.arange(1500) / 30.0)  # smooth row
    scales = [2, 6]
    y = multiscale_morphological_filter(x, scales=scales, operator="tophat", weights="kurtosis")
    for r in range(2):
        outs = [morphological_filter(x[r], s, operator="tophat") for s in scales]
        k = np.array([kurtosis(o) for o in outs])
        w = k / k.sum()
        assert_allclose(y[r], w[0] * outs[0] + w[1] * outs[1], rtol=0, atol=1e-10)


def test_mmf_kurtosis_gives_a_constant_scale_output_zero_weight(signal):
    # a one-sample opening is the identity: the top-hat at scale 1 is all zeros
    y = multiscale_morphological_filter(signal, scales=[1, 5], operator="tophat",
                                        weights="kurtosis")
    assert_allclose(y, morphological_filter(signal, 5, operator="tophat"), rtol=0, atol=1e-12)


def test_mmf_kurtosis_weight_one_when_the_only_non_constant_scale_has_kurtosis_one():
    # +-1 blocks of 10: kurtosis exactly 1 at scale 1; a 21-sample erosion is all -1
    x = np.tile(np.r_[np.ones(10), -np.ones(10)], 5)
    y = multiscale_morphological_filter(x, scales=[1, 21], operator="erosion",
                                        weights="kurtosis")
    assert_array_equal(morphological_filter(x, 21, operator="erosion"), -1.0)
    assert_array_equal(y, x)


def test_mmf_kurtosis_falls_back_to_equal_weights_when_every_output_is_constant():
    x = np.full(50, 1.5)
    y = multiscale_morphological_filter(x, scales=[2, 3, 7], operator="erosion",
                                        weights="kurtosis")
    assert_allclose(y, 1.5, rtol=0, atol=1e-15)


# --------------------------------------------------------------------------- validation
X10 = np.arange(10.0)


@pytest.mark.parametrize(("call", "match"), [
    (lambda: structuring_element(0), r"'length'.*integers >= 1, but got 0"),
    (lambda: structuring_element(3, "square"), r"'shape'.*'flat'.*'triangle'.*'square'"),
    (lambda: structuring_element(3, "flat", height=1.0),
     r"'height'.*None for a flat structuring element, but got 1\.0"),
    (lambda: structuring_element(3, "triangle", height=-1.0),
     r"'height'.*positive finite numbers, but got -1\.0"),
    (lambda: erosion(X10, "abc"),
     r"'se'.*positive int lengths or 1-D finite arrays, but got 'str'"),
    (lambda: erosion(X10, ["a", "b"]), r"'se'.*1-D finite arrays, but got 'list'"),
    # numbers written as text were read as numbers, complex values lost their imaginary
    # part with only a ComplexWarning
    (lambda: erosion(X10, ["1", "2"]), r"'se'.*1-D finite arrays, but got 'list'"),
    (lambda: erosion(X10, np.array([1j, 0.0, 1.0])),
     r"'se'.*1-D finite arrays, but got 'ndarray'"),
    (lambda: multiscale_morphological_filter(X10, scales=[3, 5], weights=["1", "2"]),
     r"'weights'.*2 non-negative finite numbers with a positive sum, but got \['1', '2'\]"),
    (lambda: multiscale_morphological_filter(X10, scales=[3, 5], weights=np.array([1j, 1.0])),
     r"'weights'.*2 non-negative finite numbers with a positive sum, but got array"),
    # a boolean footprint (scipy.ndimage's) was read as heights: [True] * 3 dilated by +1,
    # and a False position still took part
    (lambda: dilation(X10, np.array([True, False, True])),
     r"'se'.*a boolean footprint is none: give the length of a flat SE\), but got 'an array "
     r"of 3 booleans'"),
    (lambda: erosion(X10, [True, True]), r"'se'.*boolean footprint"),
    (lambda: erosion(X10, [[1.0]]),
     r"'se'.*non-empty 1-D finite arrays, but got 'an array of shape \(1, 1\)'"),
    (lambda: erosion(X10, []), r"'se'.*non-empty 1-D.*shape \(0,\)"),
    (lambda: dilation(X10, [0.0, np.nan, 0.0]), r"'se'.*finite arrays"),
    (lambda: erosion(X10, np.zeros(11)),
     r"'se'.*no longer than the signal \(10 samples\), "
     r"but got 'a structuring element of 11 samples'"),
    (lambda: multiscale_morphological_filter(X10, scales=[3], operator="median"),
     r"'operator'.*'average'.*'median'"),
    (lambda: multiscale_morphological_filter(X10, scales=["a"]),
     r"'scales'.*integers >= 1, but got 'a'"),
    (lambda: multiscale_morphological_filter(X10, scales=["3"]),
     r"'scales'.*integers >= 1, but got '3'"),
    (lambda: multiscale_morphological_filter(X10, scales=[True, 5]),
     r"'scales'.*integers >= 1, but got True"),
    (lambda: multiscale_morphological_filter(X10, scales=[[3, 5]]),
     r"'scales'.*non-empty sequences of int SE lengths, but got \[\[3, 5\]\]"),
    (lambda: multiscale_morphological_filter(X10, scales=[[3], [5, 6]]),
     r"'scales' parameter. Allowed values are non-empty sequences of int SE lengths, but got "
     r"\[\[3\], \[5, 6\]\] instead"),
    (lambda: multiscale_morphological_filter(X10, scales=[]),
     r"'scales'.*non-empty sequences of int SE lengths, but got \[\]"),
    (lambda: multiscale_morphological_filter(X10, scales=[3, 0]),
     r"'scales'.*integers >= 1, but got 0"),
    (lambda: multiscale_morphological_filter(X10, scales=[3.5]),
     r"'scales'.*integers >= 1, but got 3\.5 instead"),
    (lambda: multiscale_morphological_filter(X10, scales=[3, 11]),
     r"'scales'.*no longer than the signal \(10 samples\), but got 'a scale of 11 samples' "
     r"instead"),
    (lambda: multiscale_morphological_filter(X10, scales=[3], height=1.0),
     r"'height'.*None for shape='flat', but got 1\.0"),
    (lambda: multiscale_morphological_filter(X10, scales=[3], shape="triangle", height=-1.0),
     r"'height'.*positive finite numbers, but got -1\.0"),
])
def test_bad_input_message_names_parameter_rule_and_value(call, match):
    with pytest.raises(InvalidParameterError, match=match):
        call()


@pytest.mark.parametrize("weights", [
    [-1.0, 3.0], [np.nan, 1.0], [np.inf, 1.0], [0.0, 0.0], [1.0, 2.0, 3.0], ["a", "b"],
])
def test_bad_mmf_weights_are_refused_with_the_rule(weights):
    match = ("'weights'.*'equal', 'kurtosis' or 2 non-negative finite numbers with a positive "
             "sum, but got " + re.escape(repr(weights)))
    with pytest.raises(InvalidParameterError, match=match):
        multiscale_morphological_filter(X10, scales=[3, 5], weights=weights)


def test_too_long_scales_are_named_by_the_first_and_the_count():
    # the whole list was put in the message: 344 574 characters for range(3, 10**5, 2)
    x = np.zeros(20_000)
    with pytest.raises(InvalidParameterError) as err:
        multiscale_morphological_filter(x, scales=range(3, 10**5, 2))
    assert str(err.value).endswith("but got 'a scale of 20001 samples (and 39999 more of the "
                                   "49999 scales)' instead.")
    assert len(str(err.value)) < 300
    with pytest.raises(InvalidParameterError, match=r"but got 'a scale of an integer of 100 "
                                                    r"bits' instead"):
        multiscale_morphological_filter(x, scales=[3, 2**99, 5])


def test_weights_whose_sum_overflows_weigh_as_their_ratios():
    # [1e308, 1e308] summed to inf: each weight became 0 and the output all zeros
    x = np.random.default_rng(0).standard_normal(1000)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nor an overflow warning
        got = multiscale_morphological_filter(x, scales=[3, 5], weights=[1e308, 1e308])
        uneven = multiscale_morphological_filter(x, scales=[3, 5], weights=[1.6e308, 0.8e308])
    assert np.array_equal(got, multiscale_morphological_filter(x, scales=[3, 5]))
    np.testing.assert_allclose(uneven, multiscale_morphological_filter(
        x, scales=[3, 5], weights=[2.0, 1.0]), rtol=0, atol=1e-15)


@pytest.mark.parametrize("scale", [2.0**1000, 2.0**1023, 2.0**-1000])
def test_the_default_height_of_shaped_scales_follows_the_signal_at_any_amplitude(scale):
    # 0.1 std of the signal: its squares overflowed at 1e301 ('height' refused, a parameter
    # never given), their sum at 9e307 (NaN: a flat SE), and underflowed at 1e-301 (0: flat)
    x = np.random.default_rng(0).standard_normal(1000)
    x /= np.max(np.abs(x))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = multiscale_morphological_filter(x * scale, scales=[3, 5], shape="triangle")
    want = multiscale_morphological_filter(x, scales=[3, 5], shape="triangle")
    assert np.array_equal(got / scale, want)


@pytest.mark.parametrize("operator", ["gradient", "blackhat", "difference"])
def test_a_result_beyond_float64_is_refused_not_inf(operator):
    # the gradient of samples of +-1.7e308 is 3.4e308: it was inf, with an overflow warning
    x = np.random.default_rng(0).standard_normal(1000)
    x *= 1.7e308 / np.max(np.abs(x))
    message = rf"'x'.*whose {operator} float64 can hold.*beyond 1.8e308"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidParameterError, match=message):
            morphological_filter(x, 5, operator=operator)
        with pytest.raises(InvalidParameterError, match=message):
            multiscale_morphological_filter(x, scales=[3, 5], operator=operator)
        with pytest.raises(InvalidParameterError, match=message):
            multiscale_morphological_filter(x, scales=[3, 5], operator=operator,
                                            weights="kurtosis")
        assert np.all(np.isfinite(morphological_filter(x, 5, operator="average")))


def test_an_erosion_beyond_float64_is_refused_not_inf():
    x = -np.full(50, 1e308)
    with pytest.raises(InvalidParameterError, match=r"'x'.*whose erosion float64 can hold"):
        erosion(x, structuring_element(5, "triangle", height=1e308))
