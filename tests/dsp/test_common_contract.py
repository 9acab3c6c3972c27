"""The shared DSP checks seen through the public functions: axis, band, bool, segment, window."""

import re
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool.dsp import (
    amplitude_spectrum,
    envelope,
    envelope_spectrum_welch,
    fast_kurtogram,
    noise_sigma,
    rms,
    wavelet_denoise,
)
from cmtool.exceptions import InvalidParameterError

FS = 10_000.0


# --- axis ---------------------------------------------------------------------------------

@pytest.mark.parametrize("axis", [2, -3])
def test_out_of_range_axis_names_the_valid_range_and_the_value(axis):
    with pytest.raises(InvalidParameterError,
                       match=rf"'axis' parameter.*integers in \[-2, 1\], but got {axis} instead"):
        rms(np.ones((3, 4)), axis=axis)


@pytest.mark.parametrize("axis", [1.0, 0.5, True, "0", None])
def test_non_integer_axis_is_refused_with_the_valid_range(axis):
    with pytest.raises(InvalidParameterError,
                       match=rf"'axis' parameter.*integers in \[-2, 1\], but got {axis!r} instead"):
        rms(np.ones((3, 4)), axis=axis)


def test_numpy_integer_and_negative_axes_pick_the_same_samples():
    x = np.arange(12.0).reshape(3, 4)
    expected = np.sqrt(np.mean(x ** 2, axis=0))
    for axis in (0, -2, np.int64(0), np.int32(-2)):
        assert_allclose(rms(x, axis=axis), expected, rtol=1e-15)


# --- signals --------------------------------------------------------------------------------

def test_a_single_sample_is_a_valid_signal():
    assert rms([3.0]) == 3.0
    assert rms(np.array([[-2.0], [4.0]]), axis=-1).tolist() == [2.0, 4.0]


def test_a_scalar_signal_is_refused_as_empty_with_its_shape():
    with pytest.raises(InvalidParameterError,
                       match=r"'x' parameter.*non-empty arrays, but got 'an array of shape \(\)'"):
        rms(3.0)


def test_a_scalar_detail_names_the_detail_parameter():
    with pytest.raises(InvalidParameterError,
                       match=r"'detail' parameter.*non-empty arrays, but got 'an array of shape"):
        noise_sigma(2.0)
    with pytest.raises(InvalidParameterError, match=r"'detail' parameter.*non-empty"):
        noise_sigma(np.ones((2, 0)))


def test_minimum_length_is_enforced_along_the_chosen_axis():
    x = np.random.default_rng(7).standard_normal((64, 3))
    assert wavelet_denoise(x, axis=0, level=1).shape == (64, 3)
    with pytest.raises(InvalidParameterError,
                       match=r"'x' parameter.*at least 2 samples, but got 'an array of 1 samples'"):
        wavelet_denoise(np.ones((1, 5)), axis=0)


def test_kurtogram_wants_a_1d_signal_and_says_which_shape_it_got():
    with pytest.raises(InvalidParameterError,
                       match=r"'x' parameter.*1-D arrays, but got 'an array of shape \(2, 512\)'"):
        fast_kurtogram(np.ones((2, 512)), FS, nlevel=2)


def test_kurtogram_of_one_sample_reports_the_length_rule_of_nlevel():
    with pytest.raises(InvalidParameterError,
                       match=r"'nlevel'.*signals of at least 64 samples"):
        fast_kurtogram([1.0], FS, nlevel=1)


# --- band -----------------------------------------------------------------------------------

BAND_ALLOWED = (r"pairs \(low, high\) with 0 < low < high < fs/2 = 5000 Hz "
                r"\(one edge may be None\)")


@pytest.mark.parametrize("band", [
    5.0,  # not a pair
    (1.0, 2.0, 3.0),  # three edges
    (None, None),  # no edge at all
    ("low", 100.0),  # not a number
    (0.0, 100.0),  # low edge at 0 Hz
    (100.0, 5000.0),  # high edge at Nyquist
    (float("nan"), 100.0),
    (300.0, 200.0),  # reversed
    (200.0, 200.0),  # empty band
])
def test_bad_band_message_names_the_rule_and_repeats_the_value(band):
    with pytest.raises(InvalidParameterError,
                       match=rf"'band' parameter. Allowed values are {BAND_ALLOWED}, but got "
                             rf"{re.escape(repr(band))} instead"):
        envelope(np.ones(256), FS, band=band)


@pytest.mark.parametrize("band", [
    {100.0: 0.0, 200.0: 0.0},  # was its keys: the band 100-200 Hz
    {100.0, 200.0},            # unordered
    ("100", "200"),            # was read as 100-200 Hz
    (True, 200.0),             # was read as 1-200 Hz
    (np.True_, 300.0),
])
def test_a_band_that_is_not_a_pair_of_numbers_is_refused(band):
    with pytest.raises(InvalidParameterError,
                       match=rf"'band' parameter. Allowed values are {BAND_ALLOWED}, but got "):
        envelope(np.ones(256), FS, band=band)


def test_a_band_given_as_an_array_or_a_list_is_taken():
    x = np.random.default_rng(2).standard_normal(512)
    want = envelope(x, FS, band=(100.0, 2000.0))
    assert np.array_equal(envelope(x, FS, band=np.array([100.0, 2000.0])), want)
    assert np.array_equal(envelope(x, FS, band=[100, 2000]), want)


def test_band_edges_below_one_hertz_are_valid():
    x = np.random.default_rng(1).standard_normal(2048)
    env = envelope(x, FS, band=(0.5, 4000.0))
    assert env.shape == x.shape and np.all(np.isfinite(env))
    assert envelope(x, FS, band=(None, 0.25)).shape == x.shape


# --- bool -----------------------------------------------------------------------------------

@pytest.mark.parametrize("value", ["yes", 1, None])
def test_bool_option_message_lists_true_and_false_and_the_value(value):
    with pytest.raises(InvalidParameterError,
                       match=rf"'squared' parameter. Allowed values are True and False, but got "
                             rf"{value!r} instead"):
        envelope(np.ones(64), FS, squared=value)


def test_numpy_bools_are_accepted_as_bools():
    x = np.random.default_rng(2).standard_normal(512)
    assert_allclose(envelope(x, FS, squared=np.bool_(True)), envelope(x, FS, squared=True))


# --- segments -------------------------------------------------------------------------------

@pytest.mark.parametrize(("kwargs", "match"), [
    ({"nperseg": 1}, r"'nperseg' parameter. Allowed values are integers >= 2, but got 1"),
    ({"nperseg": 2.5}, r"'nperseg' parameter. Allowed values are integers >= 2, but got 2.5"),
    ({"nperseg": 2000}, r"'nperseg' parameter. Allowed values are integers in \[2, 1000\] "
                        r"\(the signal length\), but got 2000 instead"),
    ({"nperseg": 100, "noverlap": -1},
     r"'noverlap' parameter. Allowed values are integers >= 0, but got -1 instead"),
    ({"nperseg": 100, "noverlap": "half"},
     r"'noverlap' parameter. Allowed values are integers >= 0, but got 'half' instead"),
    ({"nperseg": 100, "noverlap": 100},
     r"'noverlap' parameter. Allowed values are integers in \[0, 99\] \(below nperseg\), "
     r"but got 100 instead"),
])
def test_bad_segments_name_the_parameter_range_and_value(kwargs, match):
    with pytest.raises(InvalidParameterError, match=match):
        envelope_spectrum_welch(np.ones(1000), FS, **kwargs)


def test_no_overlap_and_the_shortest_segment_are_valid():
    x = np.random.default_rng(3).standard_normal(1000)
    s = envelope_spectrum_welch(x, FS, nperseg=100, noverlap=0)
    assert s.n_averages == 10  # back-to-back segments
    assert envelope_spectrum_welch(x, FS, nperseg=2, noverlap=0).n_averages == 500
    assert envelope_spectrum_welch(x, FS, nperseg=100).n_averages == 19  # default half overlap


# --- frequencies ----------------------------------------------------------------------------

@pytest.mark.parametrize("n", [999, 1000, 7])
def test_frequencies_are_those_of_numpy_rfft(n):
    s = amplitude_spectrum(np.ones(n), FS)
    assert_allclose(s.freqs, np.fft.rfftfreq(n, 1 / FS), rtol=1e-14, atol=0)
    assert s.amplitude.shape == (n // 2 + 1,)


# --- windows --------------------------------------------------------------------------------

WINDOW_NAMES = (r"window names known to scipy.signal.get_window \(e.g. 'hann', 'boxcar', "
                r"\('kaiser', 8.0\)\) or a 1-D array of the segment length")


@pytest.mark.parametrize("window", ["nope", ("kaiser",), ("nope", 2.0)])
def test_unknown_window_message_lists_what_is_known_and_the_value(window):
    with pytest.raises(InvalidParameterError,
                       match=rf"'window' parameter. Allowed values are {WINDOW_NAMES}, but got "
                             rf"{re.escape(repr(window))} instead"):
        amplitude_spectrum(np.ones(100), FS, window=window)


def test_an_array_window_is_used_as_given():
    rng = np.random.default_rng(4)
    x = rng.standard_normal(200)
    w = np.hanning(200) + 0.1
    s = amplitude_spectrum(x, FS, window=list(w))
    expected = np.abs(np.fft.rfft(x * w)) * 2 / w.sum()
    expected[0] /= 2
    expected[-1] /= 2
    assert_allclose(s.amplitude, expected, rtol=1e-12)
    # a named window and the same values as an array give the same spectrum
    from scipy.signal import get_window
    assert_allclose(amplitude_spectrum(x, FS, window=get_window("hann", 200)).amplitude,
                    amplitude_spectrum(x, FS).amplitude, rtol=1e-14)


def test_a_float32_window_is_used_in_double_precision():
    x = np.random.default_rng(5).standard_normal(4000)
    w32 = (np.hanning(4000) + 1e-3).astype(np.float32)
    w = w32.astype(np.float64)  # the same values
    expected = np.abs(np.fft.rfft(x * w)) * 2 / w.sum()
    expected[0] /= 2
    expected[-1] /= 2
    s = amplitude_spectrum(x, FS, window=w32)
    assert_allclose(s.amplitude, expected, rtol=1e-13)


def test_a_window_with_a_small_positive_sum_is_valid():
    w = np.full(100, 0.004)  # sum 0.4
    s = amplitude_spectrum(np.full(100, 2.0), FS, window=w)
    assert_allclose(s.amplitude[0], 2.0, rtol=1e-12)


@pytest.mark.parametrize(("window", "shape"), [
    (np.ones((2, 50)), "(2, 50)"),
    (np.ones(99), "(99,)"),
    (np.r_[np.ones(99), np.nan], "(100,)"),
    (np.r_[np.ones(99), np.inf], "(100,)"),
    (np.zeros(100), "(100,)"),
    (np.r_[np.ones(50), -np.ones(50)], "(100,)"),  # sums to zero
    (-np.ones(100), "(100,)"),
])
def test_bad_array_window_message_states_the_rule_and_the_shape(window, shape):
    with pytest.raises(InvalidParameterError,
                       match=r"'window' parameter. Allowed values are window names or finite 1-D "
                             r"arrays of length 100 with a positive sum, but got "
                             rf"'an array of shape {re.escape(shape)}' instead"):
        amplitude_spectrum(np.ones(100), FS, window=window)


@pytest.mark.parametrize("window", [("gaussian", np.nan), ("gaussian", 0.0), ("kaiser", np.inf),
                                    ("general_gaussian", 1.0, np.nan)])
def test_a_named_window_that_is_not_finite_is_refused(window):
    # scipy returns NaN for these: every bin of the spectrum was NaN, without a word
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidParameterError,
                           match=r"'window' parameter. Allowed values are windows whose "
                                 r"values are finite with a positive sum"):
            amplitude_spectrum(np.ones(100), FS, window=window)


def test_a_named_window_with_list_parameters_is_taken():
    # ('general_cosine', [0.5, 0.5]) is hann to scipy; the cache could not hash it
    x = np.random.default_rng(6).standard_normal(100)
    assert_allclose(amplitude_spectrum(x, FS, window=("general_cosine", [0.5, 0.5])).amplitude,
                    amplitude_spectrum(x, FS).amplitude, rtol=1e-12)


@pytest.mark.parametrize(("window", "got"), [
    (np.ones(100) + 1j, "'an array of dtype complex128'"),  # was cast, imaginary part lost
    (["hann"], "'an array of dtype <U4'"),                  # was a ValueError of numpy
    (object(), "'an array of dtype object'"),                # was a TypeError of float()
    ([[1.0], [1.0, 2.0]], "'list'"),                         # ragged
])
def test_a_window_array_that_is_not_real_numbers_is_refused_by_name(window, got):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidParameterError,
                           match=r"'window' parameter. Allowed values are window names or "
                                 rf"finite 1-D arrays of length 100 with a positive sum, but "
                                 rf"got {re.escape(got)} instead"):
            amplitude_spectrum(np.ones(100), FS, window=window)


@pytest.mark.parametrize("window", [(), ("chebwin", 1e6)])
def test_windows_scipy_cannot_make_are_refused_by_name(window):
    # scipy raised IndexError for () and OverflowError (Numerical result out of range)
    with pytest.raises(InvalidParameterError, match=r"'window'.*scipy.signal.get_window"):
        amplitude_spectrum(np.ones(64), 100.0, window=window)


@pytest.mark.parametrize("value", [2.0**1023, 2.0**-1074])
def test_a_window_array_of_extreme_values_gives_the_spectrum_of_its_shape(value):
    # a spectrum divides by the window's sum: 64 * 2**1023 summed to inf (NaN bins, an
    # overflow warning), 64 * 2**-1074 to a sum whose inverse overflowed
    x = np.random.default_rng(0).standard_normal(64)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = amplitude_spectrum(x, 100.0, window=np.full(64, value)).amplitude
    assert np.array_equal(got, amplitude_spectrum(x, 100.0, window="boxcar").amplitude)


def test_the_array_cache_keeps_the_recent_arrays_within_its_bytes():
    import threading

    from cmtool.dsp._common import array_cache

    made = []

    @array_cache(100, 3)
    def values(n):
        made.append(n)
        out = np.zeros(n, dtype=np.uint8)
        out.setflags(write=False)
        return out

    a = values(40)
    assert values(40) is a and made == [40]
    values(50)
    values(40)  # the most recent now: 50 goes first
    values(30)  # 120 bytes: over the bound
    assert values.cache_nbytes() == 70
    values(40)
    values(50)
    assert made == [40, 50, 30, 50]
    values(200)  # larger than the bound: returned, not kept
    values(200)
    assert made[-2:] == [200, 200] and values.cache_nbytes() <= 100
    for n in (1, 2, 3, 4):
        values(n)
    assert values.cache_nbytes() == 2 + 3 + 4  # at most 3 entries
    with pytest.raises(TypeError):
        values([1])  # unhashable, as functools.lru_cache
    got = []
    threads = [threading.Thread(target=lambda: got.append(values(7))) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len({id(g) for g in got}) == 1 and got[0].size == 7  # the one kept
    values.cache_clear()
    assert values.cache_nbytes() == 0


def test_named_windows_are_not_kept_beyond_the_cache_bytes():
    # 8 entries: a Hann window of 2**27 samples kept 1 GiB, eight 8 GiB
    import gc
    import weakref

    from cmtool.dsp import _common

    _common._named_window.cache_clear()
    n = 1 << 20  # 8 MiB each
    alive = weakref.ref(_common.get_window("hann", n))
    for k in range(1, 6):
        _common.get_window("hann", n + k)
    gc.collect()
    assert alive() is None
    assert _common._named_window.cache_nbytes() <= _common._WINDOW_CACHE_BYTES
    _common._named_window.cache_clear()


@pytest.mark.parametrize("dtype", [np.float16, np.float32, np.float64])
@pytest.mark.parametrize("peak", [0.0, 1e-300, 1e-40, 3.0, 1e30, 1e200])
def test_scaled_is_the_guard_then_the_exact_scaling_with_one_peak(dtype, peak):
    # the seven transforms spelled these three steps out, each measuring the peak twice
    from cmtool.dsp._common import safe_exponent, scaled, squarable, summable

    with np.errstate(over="ignore", under="ignore"):
        x = (peak * np.array([[1.0, -0.5, 0.25], [0.5, 0.0, -1.0]])).astype(dtype)
    for guard in (None, summable, squarable):
        ref = x if guard is None else guard(x)
        e = safe_exponent(ref)
        ref = ref if e is None else np.ldexp(ref, -e)
        got, exponent = scaled(x, guard)
        assert got.dtype == ref.dtype
        np.testing.assert_array_equal(got, ref)
        assert (exponent is None) == (e is None)
        if e is not None:
            np.testing.assert_array_equal(exponent, e)
