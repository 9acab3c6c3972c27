"""Spectrum contracts: end bins, detrend, defaults, options and lazy-source checks."""

import re

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool.dsp import amplitude_spectrum, envelope_spectrum, envelope_spectrum_welch
from cmtool.exceptions import InvalidParameterError

FS = 10_000.0


def am(n, m=0.4, fm=37.0, fc=3000.0):
    t = np.arange(n) / FS
    return (1 + m * np.cos(2 * np.pi * fm * t)) * np.cos(2 * np.pi * fc * t)


def reference_amplitude(x, w):
    """``|rfft(w x)| * 2 / sum(w)`` with the DC (and, for an even length, Nyquist) bin halved."""
    amp = np.abs(np.fft.rfft(x * w)) * 2 / w.sum()
    amp[0] /= 2
    if x.size % 2 == 0:
        amp[-1] /= 2
    return amp


class Lazy:
    """A minimal lazily sliceable object: ``.shape``, ``len()`` and ``x[a:b]``."""

    def __init__(self, data, shape=None, slicer=None):
        self.data = data
        self.shape = data.shape if shape is None else shape
        self.slicer = slicer

    def __len__(self):
        return self.shape[0]

    def __getitem__(self, item):
        out = self.data[item]
        return out if self.slicer is None else self.slicer(out)


# --- amplitude spectrum -----------------------------------------------------------------

@pytest.mark.parametrize("n", [1000, 999])  # even (last bin is Nyquist) / odd (it is not)
def test_last_bin_is_halved_only_when_it_is_the_nyquist_bin(n):
    rng = np.random.default_rng(10)
    x = rng.standard_normal(n)
    s = amplitude_spectrum(x, FS, window="boxcar")
    assert_allclose(s.amplitude, reference_amplitude(x, np.ones(n)), rtol=1e-12)


def test_a_nyquist_tone_shows_its_amplitude():
    n = 1000
    x = 1.5 * (-1.0) ** np.arange(n)  # 1.5 cos(pi k): exactly at fs/2
    s = amplitude_spectrum(x, FS, window="boxcar")
    assert s.freqs[-1] == FS / 2
    assert_allclose(s.amplitude[-1], 1.5, rtol=1e-12)


def test_highest_bin_of_an_odd_length_shows_a_tone_there_at_full_amplitude():
    n = 999
    k = n // 2  # the last bin, below fs/2
    x = 0.8 * np.cos(2 * np.pi * k * np.arange(n) / n)
    s = amplitude_spectrum(x, FS, window="boxcar")
    assert_allclose(s.amplitude[-1], 0.8, rtol=1e-10)


def test_amplitude_spectrum_is_along_the_chosen_axis():
    x = np.random.default_rng(11).standard_normal((300, 2))
    s = amplitude_spectrum(x, FS, axis=0)
    assert s.amplitude.shape == (2, 151)
    w = np.hanning(301)[:-1]  # periodic Hann
    for ch in range(2):
        assert_allclose(s.amplitude[ch], reference_amplitude(x[:, ch], w), rtol=1e-10)


def test_detrend_removes_each_channels_own_mean():
    rng = np.random.default_rng(12)
    x = rng.standard_normal((2, 400)) + np.array([[3.0], [-5.0]])
    s = amplitude_spectrum(x, FS, window="boxcar", detrend=True)
    for ch in range(2):
        assert_allclose(s.amplitude[ch], reference_amplitude(x[ch] - x[ch].mean(), np.ones(400)),
                        rtol=1e-9, atol=1e-12)
    assert np.all(s.amplitude[:, 0] < 1e-12)


def test_without_detrend_the_dc_bin_shows_the_mean():
    x = np.full(400, 2.5) + np.cos(2 * np.pi * 40 * np.arange(400) / 400)
    assert_allclose(amplitude_spectrum(x, FS).amplitude[0], 2.5, rtol=1e-12)
    assert amplitude_spectrum(x, FS, detrend=True).amplitude[0] < 1e-12


def test_detrend_must_be_a_bool():
    with pytest.raises(InvalidParameterError, match=r"'detrend' parameter.*True and False"):
        amplitude_spectrum(np.ones(100), FS, detrend="yes")


def test_single_spectra_report_one_average():
    x = am(2000)
    assert amplitude_spectrum(x, FS).n_averages == 1
    assert envelope_spectrum(x, FS).n_averages == 1
    assert envelope_spectrum(x, FS, squared=False).n_averages == 1


# --- envelope spectrum ------------------------------------------------------------------

def test_envelope_is_detrended_by_default():
    x = am(4000, fm=40.0)  # whole modulation periods: the window adds no DC of its own
    default = envelope_spectrum(x, FS)
    assert_allclose(default.amplitude, envelope_spectrum(x, FS, detrend=True).amplitude)
    assert default.amplitude[0] < 1e-9  # the envelope mean (about 1) is gone
    kept = envelope_spectrum(x, FS, detrend=False, squared=False)
    assert_allclose(kept.amplitude[0], 1.0, rtol=1e-3)  # 1 + 0.4 cos: mean 1


def test_default_band_pass_order_is_four():
    x = am(4000) + am(4000, fc=1000.0, fm=55.0)
    band = (2000.0, 4000.0)
    assert_allclose(envelope_spectrum(x, FS, band=band).amplitude,
                    envelope_spectrum(x, FS, band=band, order=4).amplitude, rtol=1e-13)
    assert not np.allclose(envelope_spectrum(x, FS, band=band, order=5).amplitude,
                           envelope_spectrum(x, FS, band=band, order=4).amplitude, rtol=1e-6)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"order": 0}, r"'order' parameter. Allowed values are integers >= 1, but got 0 instead"),
    ({"order": "4"}, r"'order' parameter. Allowed values are integers >= 1, but got '4'"),
    ({"squared": "no"}, r"'squared' parameter. Allowed values are True and False"),
])
@pytest.mark.parametrize("welch", [False, True])
def test_bad_envelope_options_name_the_parameter(kwargs, match, welch):
    x = np.ones(1000)
    with pytest.raises(InvalidParameterError, match=match):
        if welch:
            envelope_spectrum_welch(x, FS, nperseg=500, band=(100.0, 2000.0), **kwargs)
        else:
            envelope_spectrum(x, FS, band=(100.0, 2000.0), **kwargs)


def test_first_order_band_pass_is_valid():
    s = envelope_spectrum(am(4000), FS, band=(2000.0, 4000.0), order=1, squared=False)
    assert abs(s.peak_near(37.0, 2.0).freq - 37.0) < s.df


# --- Welch envelope spectrum ------------------------------------------------------------

def test_welch_kind_follows_squared():
    x = am(4000)
    assert envelope_spectrum_welch(x, FS, nperseg=1000).kind == "squared_envelope"
    assert envelope_spectrum_welch(x, FS, nperseg=1000, squared=False).kind == "envelope"


def test_welch_of_one_segment_equals_the_envelope_spectrum_of_it():
    x = am(2000) + 0.1 * np.random.default_rng(13).standard_normal(2000)
    for squared in (True, False):
        s = envelope_spectrum_welch(x, FS, nperseg=2000, squared=squared)
        assert s.n_averages == 1
        assert_allclose(s.amplitude, envelope_spectrum(x, FS, squared=squared).amplitude,
                        rtol=1e-10, atol=1e-14)


def test_welch_segments_are_detrended_by_default():
    x = am(8000, fm=40.0)  # whole modulation periods in each segment
    s = envelope_spectrum_welch(x, FS, nperseg=2000, squared=False)
    assert s.amplitude[0] < 1e-6  # the envelope mean (1) is removed in each segment
    assert_allclose(s.amplitude,
                    envelope_spectrum_welch(x, FS, nperseg=2000, squared=False,
                                            detrend=True).amplitude)
    kept = envelope_spectrum_welch(x, FS, nperseg=2000, squared=False, detrend=False)
    assert_allclose(kept.amplitude[0], 1.0, rtol=2e-3)


def test_welch_default_band_pass_order_is_four():
    x = am(8000) + am(8000, fc=1000.0, fm=55.0)
    kw = {"nperseg": 2000, "band": (2000.0, 4000.0)}
    s = envelope_spectrum_welch(x, FS, **kw)
    assert_allclose(s.amplitude, envelope_spectrum_welch(x, FS, order=4, **kw).amplitude,
                    rtol=1e-13)
    assert not np.allclose(s.amplitude,
                           envelope_spectrum_welch(x, FS, order=5, **kw).amplitude, rtol=1e-6)


def test_welch_band_selects_the_modulated_carrier():
    n = 40_000
    x = am(n) + am(n, m=0.9, fm=55.0, fc=1000.0)
    s = envelope_spectrum_welch(x, FS, nperseg=10_000, band=(2500.0, 3500.0), squared=False)
    assert_allclose(s.peak_near(37.0, 1.0).amplitude, 0.4, rtol=1e-2)
    assert s.peak_near(55.0, 1.0).amplitude < 1e-2


@pytest.mark.parametrize("n", [1049, 1050, 1099])
def test_welch_uses_only_full_segments(n):
    x = am(n)
    s = envelope_spectrum_welch(x, FS, nperseg=1000, noverlap=950)  # step 50
    assert s.n_averages == (n - 1000) // 50 + 1


@pytest.mark.parametrize("pad", [0, 10, 300])
def test_welch_reads_pad_samples_on_each_side(pad):
    x = am(5000)
    seen = []
    src = Lazy(x, slicer=lambda out: seen.append(out.size) or out)
    envelope_spectrum_welch(src, FS, nperseg=1000, pad=pad)
    assert max(seen) == 1000 + 2 * pad
    assert seen[0] == 1000 + pad  # the first segment has no samples before it


@pytest.mark.parametrize("pad", [-1, 2.5, "wide"])
def test_welch_bad_pad_names_pad(pad):
    with pytest.raises(InvalidParameterError,
                       match=rf"'pad' parameter. Allowed values are integers >= 0, but got "
                             rf"{re.escape(repr(pad))} instead"):
        envelope_spectrum_welch(np.ones(1000), FS, nperseg=100, pad=pad)


def test_welch_reads_integer_recordings_as_floats():
    x = np.round(1000 * am(6000)).astype(np.int16)
    ref = envelope_spectrum_welch(x.astype(np.float64), FS, nperseg=2000)
    s = envelope_spectrum_welch(Lazy(x), FS, nperseg=2000)
    assert_allclose(s.amplitude, ref.amplitude, rtol=1e-12, atol=1e-9)
    assert_allclose(envelope_spectrum_welch(x, FS, nperseg=2000).amplitude, ref.amplitude,
                    rtol=1e-12, atol=1e-9)


# --- what x may be ----------------------------------------------------------------------

WELCH_X = r"1-D arrays or 1-D lazily sliceable objects \(h5py datasets\)"


def test_welch_accepts_a_list():
    x = am(2000)
    assert_allclose(envelope_spectrum_welch(list(x), FS, nperseg=1000).amplitude,
                    envelope_spectrum_welch(x, FS, nperseg=1000).amplitude)


@pytest.mark.parametrize(("x", "match"), [
    (np.ones((2, 1000)), rf"'x' parameter. Allowed values are {WELCH_X}, but got "
                         r"'an array of shape \(2, 1000\)' instead"),
    (np.ones(1000, dtype=complex), r"'x' parameter. Allowed values are numeric arrays"),
    (np.array(["1.0"] * 1000), r"'x' parameter. Allowed values are numeric arrays"),
    (Lazy(np.ones((2, 1000))), rf"'x' parameter. Allowed values are {WELCH_X}, but got "
                               r"'an object of shape \(2, 1000\)' instead"),
    (Lazy(np.ones(0)), r"'x' parameter. Allowed values are non-empty signals, but got "
                       r"'an object of shape \(0,\)' instead"),
])
def test_welch_bad_signal_messages(x, match):
    with pytest.raises(InvalidParameterError, match=match):
        envelope_spectrum_welch(x, FS, nperseg=100)


def test_welch_a_one_sample_object_is_refused_for_its_length():
    with pytest.raises(InvalidParameterError, match=r"'nperseg'.*\[2, 1\]"):
        envelope_spectrum_welch(Lazy(np.ones(1)), FS, nperseg=2)


@pytest.mark.parametrize(("slicer", "got"), [
    (lambda out: out[:-1], r"\(1249,\)"),  # the first read is x[0:1250]
    (lambda out: out[None, :], r"\(1, 1250\)"),
])
def test_welch_refuses_a_source_whose_slices_have_the_wrong_shape(slicer, got):
    src = Lazy(np.ones(5000), slicer=slicer)
    with pytest.raises(InvalidParameterError,
                       match=r"'x' parameter. Allowed values are 1-D sliceable objects whose "
                             rf"x\[a:b\] returns b - a samples, but got 'a slice of shape {got}'"):
        envelope_spectrum_welch(src, FS, nperseg=1000)


@pytest.mark.parametrize(("data", "dtype"), [
    (np.ones(5000) + 1j, "complex128"),  # the imaginary part was dropped, with a warning
    (np.ones(5000).astype(str), "<U32"),  # read as numbers
    (np.array([1.0] * 5000, dtype=object), "object"),
])
def test_welch_refuses_a_source_of_no_real_numbers(data, dtype):
    with pytest.raises(InvalidParameterError,
                       match=r"'x' parameter. Allowed values are 1-D sliceable objects of real "
                             rf"numbers, but got 'a slice of dtype {re.escape(dtype)} \(samples "
                             r"0 to 1250\)'"):
        envelope_spectrum_welch(Lazy(data), FS, nperseg=1000)
    ints = Lazy(np.arange(5000) % 7)  # integers and booleans are numbers
    assert envelope_spectrum_welch(ints, FS, nperseg=1000) == envelope_spectrum_welch(
        (np.arange(5000) % 7).astype(float), FS, nperseg=1000)


def test_welch_names_the_samples_of_a_non_finite_slice():
    data = np.ones(5000)
    data[3000] = np.inf
    with pytest.raises(InvalidParameterError,
                       match=r"'x' parameter. Allowed values are signals of finite samples, but "
                             r"got 'NaN or Inf in samples 1750 to 3250' instead"):
        envelope_spectrum_welch(Lazy(data), FS, nperseg=1000)


def test_welch_converts_an_integer_array_a_chunk_at_a_time():
    # an int16 array (a memmap of raw counts) was converted whole to float64: 4 times its
    # size, growing with the recording, where a lazy source of it used a fixed amount
    import tracemalloc

    x = np.round(1000 * am(4_000_000)).astype(np.int16)  # 8 MB; 32 MB in float64
    tracemalloc.start()
    try:
        s = envelope_spectrum_welch(x, FS, nperseg=4096)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 16e6, peak
    head = x[:100_000]
    assert np.array_equal(envelope_spectrum_welch(head, FS, nperseg=4096).amplitude,
                          envelope_spectrum_welch(head.astype(np.float64), FS,
                                                  nperseg=4096).amplitude)
    assert s.n_averages == (x.size - 4096) // 2048 + 1


@pytest.mark.parametrize(("shape", "got"), [
    (100, "100"),         # was "TypeError: 'int' object is not iterable"
    (("a",), r"\('a',\)"),  # was int()'s ValueError
    ((-5,), r"\(-5,\)"),    # was taken for a length, then named as nperseg's range
])
def test_welch_refuses_an_object_whose_shape_is_no_length_by_name(shape, got):
    with pytest.raises(InvalidParameterError,
                       match=rf"'x' parameter. Allowed values are {WELCH_X}, but got "
                             rf".an object of shape {got}. instead"):
        envelope_spectrum_welch(Lazy(np.ones(100), shape=shape), FS, nperseg=10)


def test_welch_takes_an_object_whose_length_is_a_numpy_integer():
    s = envelope_spectrum_welch(Lazy(np.ones(100), shape=(np.int64(100),)), FS, nperseg=10)
    assert s.n_averages == 19


class _CountingSource:
    """A lazily sliceable 1-D signal that counts its reads."""

    def __init__(self, x):
        self.x, self.reads = x, 0
        self.shape = x.shape

    def __len__(self):
        return self.x.shape[0]

    def __getitem__(self, key):
        self.reads += 1
        return self.x[key]


@pytest.mark.parametrize("pad", [4000 - 256, 10**9])
def test_welch_with_a_pad_over_the_whole_signal_reads_and_transforms_it_once(pad):
    # every chunk is then the whole signal: it was read and transformed once per segment,
    # quadratic in the length (200 000 samples took 20 s, now 0.1 s)
    from cmtool.dsp import envelope

    x = np.random.default_rng(0).standard_normal(4000)
    src = _CountingSource(x)
    got = envelope_spectrum_welch(src, 1000.0, nperseg=256, pad=pad, band=(100.0, 300.0))
    assert src.reads == 1 and got.n_averages == 30
    # each segment is a slice of the squared envelope of the whole signal
    env = envelope(x, 1000.0, band=(100.0, 300.0), squared=True)
    power = [amplitude_spectrum(env[g:g + 256], 1000.0, detrend=True).amplitude ** 2
             for g in range(0, 4000 - 256 + 1, 128)]
    np.testing.assert_allclose(got.amplitude, np.sqrt(np.mean(power, axis=0)), rtol=1e-12)
