"""Morphology: definitions against brute force, invariants, combinations, validation."""

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from cmtool.dsp import (
    MORPHOLOGICAL_OPERATORS,
    closing,
    dilation,
    erosion,
    morphological_filter,
    multiscale_morphological_filter,
    opening,
    structuring_element,
)
from cmtool.exceptions import InvalidParameterError

LENGTHS = [1, 2, 3, 4, 7, 10, 25, 31, 64]  # even, odd, both kernels (doubling < 24 <= vHGW)


def brute_erosion(x, g):
    """Definition: min_k x[n + k - c] - g[k], samples outside ignored."""
    c = (len(g) - 1) // 2
    out = np.full(len(x), np.inf)
    for i in range(len(x)):
        for k in range(len(g)):
            j = i + k - c
            if 0 <= j < len(x):
                out[i] = min(out[i], x[j] - g[k])
    return out


def brute_dilation(x, g):
    """Definition: max_k x[n - k + c] + g[k], samples outside ignored."""
    c = (len(g) - 1) // 2
    out = np.full(len(x), -np.inf)
    for i in range(len(x)):
        for k in range(len(g)):
            j = i - k + c
            if 0 <= j < len(x):
                out[i] = max(out[i], x[j] + g[k])
    return out


@pytest.fixture
def signal(rng):
    return rng.standard_normal(300) + np.repeat(rng.standard_normal(10), 30)


@pytest.mark.parametrize("length", LENGTHS)
def test_flat_erosion_and_dilation_match_definition(signal, length):
    g = np.zeros(length)
    assert_array_equal(erosion(signal, length), brute_erosion(signal, g))
    assert_array_equal(dilation(signal, length), brute_dilation(signal, g))


@pytest.mark.parametrize("shape", ["triangle", "semicircle"])
@pytest.mark.parametrize("length", [2, 5, 8, 17])
def test_shaped_erosion_and_dilation_match_definition(signal, shape, length):
    g = structuring_element(length, shape, height=0.7)
    assert_allclose(erosion(signal, g), brute_erosion(signal, g), rtol=0, atol=1e-12)
    assert_allclose(dilation(signal, g), brute_dilation(signal, g), rtol=0, atol=1e-12)


@pytest.mark.parametrize("length", LENGTHS)
def test_opening_below_signal_below_closing_and_idempotent_flat(signal, length):
    o = opening(signal, length)
    c = closing(signal, length)
    assert np.all(o <= signal) and np.all(signal <= c)
    # exact idempotence, up to the last sample (the boundary rule makes it a true opening)
    assert_array_equal(opening(o, length), o)
    assert_array_equal(closing(c, length), c)


@pytest.mark.parametrize("shape", ["triangle", "semicircle"])
@pytest.mark.parametrize("length", [3, 6, 15])
def test_opening_below_signal_below_closing_and_idempotent_shaped(signal, shape, length):
    g = structuring_element(length, shape, height=0.5)
    o = opening(signal, g)
    c = closing(signal, g)
    eps = 1e-12  # one rounding of x - g + g
    assert np.all(o <= signal + eps) and np.all(signal <= c + eps)
    assert_allclose(opening(o, g), o, rtol=0, atol=1e-12)
    assert_allclose(closing(c, g), c, rtol=0, atol=1e-12)


def test_duality_of_erosion_and_dilation(signal):
    for se in (5, structuring_element(5, "triangle")):
        assert_allclose(erosion(signal, se), -dilation(-signal, se), rtol=0, atol=1e-15)
        assert_allclose(opening(signal, se), -closing(-signal, se), rtol=0, atol=1e-15)


def test_opening_removes_narrow_peak_and_keeps_wide_plateau():
    x = np.zeros(40)
    x[5:7] = 3.0     # 2 samples wide: narrower than the SE
    x[20:30] = 2.0   # 10 samples wide: wider
    o = opening(x, 5)
    assert_array_equal(o[:15], 0.0)
    assert_array_equal(o[20:30], 2.0)
    c = closing(-x, 5)
    assert_array_equal(c[:15], 0.0)


@pytest.mark.parametrize("operator", sorted(MORPHOLOGICAL_OPERATORS))
@pytest.mark.parametrize("se", [6, 7, "triangle"])
def test_combination_operators_equal_their_formula(signal, operator, se):
    if se == "triangle":
        se = structuring_element(7, "triangle", height=0.4)
    e, d = erosion(signal, se), dilation(signal, se)
    o, c = opening(signal, se), closing(signal, se)
    expected = {
        "erosion": e, "dilation": d, "opening": o, "closing": c,
        "open_close": opening(c, se), "close_open": closing(o, se),
        "average": 0.5 * (opening(c, se) + closing(o, se)),
        "midrange": 0.5 * (o + c), "gradient": d - e, "tophat": signal - o,
        "blackhat": c - signal, "difference": c - o,
    }[operator]
    assert_allclose(morphological_filter(signal, se, operator=operator), expected,
                    rtol=0, atol=1e-12)


def test_impulse_extractors_are_non_negative(signal):
    for op in ("gradient", "tophat", "blackhat", "difference"):
        assert np.all(morphological_filter(signal, 9, operator=op) >= 0)


def test_tophat_recovers_isolated_impulses():
    x = np.full(100, 1.5)
    x[[20, 50, 80]] = [4.0, 2.5, 6.0]
    y = morphological_filter(x, 3, operator="tophat")
    assert_allclose(y[[20, 50, 80]], [2.5, 1.0, 4.5], rtol=0, atol=1e-15)
    assert np.count_nonzero(y) == 3


def test_axis_and_rows_are_independent(rng):
    x = rng.standard_normal((3, 200))
    y = multiscale_morphological_filter(x, scales=[3, 8], operator="difference")
    assert_allclose(multiscale_morphological_filter(x.T, scales=[3, 8], operator="difference",
                                                    axis=0), y.T, rtol=0, atol=0)
    assert_allclose(y[1], multiscale_morphological_filter(x[1], scales=[3, 8],
                                                          operator="difference"), atol=0)


def test_multiscale_equal_weights_is_the_mean_over_scales(signal):
    scales = [3, 6, 11, 30]
    expected = np.mean([morphological_filter(signal, s) for s in scales], axis=0)
    assert_allclose(multiscale_morphological_filter(signal, scales=scales), expected,
                    rtol=0, atol=1e-12)


def test_multiscale_array_weights_are_normalised(signal):
    scales = [3, 9]
    y = multiscale_morphological_filter(signal, scales=scales, operator="gradient",
                                        weights=[1.0, 3.0])
    expected = (0.25 * morphological_filter(signal, 3, operator="gradient")
                + 0.75 * morphological_filter(signal, 9, operator="gradient"))
    assert_allclose(y, expected, rtol=0, atol=1e-12)


def test_multiscale_accepts_ndarray_weights(signal):
    # An ndarray is array_like: comparing it with the string 'kurtosis' used to raise.
    weights = [1.0, 3.0]
    y = multiscale_morphological_filter(signal, scales=[3, 9], operator="gradient",
                                        weights=np.array(weights))
    assert_allclose(y, multiscale_morphological_filter(signal, scales=[3, 9],
                                                       operator="gradient", weights=weights),
                    rtol=0, atol=0)


def test_kurtosis_weights_favour_the_impulsive_scale(rng):
    # Impulses 3 samples wide in noise: the top-hat at scale 5 keeps them, at scale 2 not.
    x = 0.1 * rng.standard_normal(4000)
    for s in range(100, 4000, 400):
        x[s:s + 3] += 3.0
    outs = {s: morphological_filter(x, s, operator="tophat") for s in (2, 5)}
    y = multiscale_morphological_filter(x, scales=[2, 5], operator="tophat", weights="kurtosis")
    k = {s: np.mean((o - o.mean()) ** 4) / np.var(o) ** 2 for s, o in outs.items()}
    w5 = k[5] / (k[2] + k[5])
    assert_allclose(y, (1 - w5) * outs[2] + w5 * outs[5], rtol=0, atol=1e-10)


def test_multiscale_shaped_default_height_scales_with_signal(signal):
    y1 = multiscale_morphological_filter(signal, scales=[5, 9], shape="semicircle")
    y2 = multiscale_morphological_filter(10 * signal, scales=[5, 9], shape="semicircle")
    assert_allclose(y2, 10 * y1, rtol=1e-12, atol=1e-12)  # height = 0.1 std: homogeneous


def test_structuring_elements():
    assert_array_equal(structuring_element(4), np.zeros(4))
    assert_allclose(structuring_element(5, "triangle", height=2.0), [0, 1, 2, 1, 0])
    semi = structuring_element(5, "semicircle")
    assert_allclose(semi, [0, np.sqrt(0.75), 1, np.sqrt(0.75), 0], atol=1e-15)


@pytest.mark.parametrize(("call", "match"), [
    (lambda x: erosion(x, 11), r"'se'.*no longer than the signal \(10 samples\)"),
    (lambda x: erosion(x, 0), r"'se'.*integers >= 1"),
    (lambda x: erosion(x, [[1.0]]), r"'se'"),
    (lambda x: morphological_filter(x, 3, operator="median"),
     r"'operator'.*'average'.*'tophat'.*'median'"),
    (lambda x: multiscale_morphological_filter(x, scales=[3, 20]), r"'scales'.*no longer"),
    (lambda x: multiscale_morphological_filter(x, scales=[]), r"'scales'"),
    (lambda x: multiscale_morphological_filter(x, scales=[3], shape="square"),
     r"'shape'.*'flat'.*'semicircle'.*'triangle'"),
    (lambda x: multiscale_morphological_filter(x, scales=[3], weights="max"),
     r"'weights'.*'equal'.*'kurtosis'"),
    (lambda x: multiscale_morphological_filter(x, scales=[3, 4], weights=[1.0]),
     r"'weights'.*2 non-negative"),
    (lambda x: multiscale_morphological_filter(x, scales=[3], height=1.0), r"'height'"),
    (lambda x: structuring_element(3, "flat", height=1.0), r"'height'"),
    (lambda x: opening(x, 3, axis=2), r"'axis'"),
])
def test_bad_input_names_the_parameter(call, match):
    with pytest.raises(InvalidParameterError, match=match):
        call(np.arange(10.0))


@pytest.mark.parametrize("bad", [[], [1.0, np.nan, 2.0]])
def test_empty_or_nan_signal(bad):
    with pytest.raises(InvalidParameterError, match="'x'"):
        opening(bad, 1)
