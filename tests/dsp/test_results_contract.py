"""Result types: field validation and its messages, select/band/level_bands, plot hooks, to_dict."""

import json

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from cmtool.dsp import (
    Band,
    HarmonicFamily,
    HarmonicLine,
    Kurtogram,
    Peak,
    Spectrum,
    fast_kurtogram,
)
from cmtool.exceptions import InvalidParameterError


def ramp_spectrum(n=11, n_averages=3):
    # bins at 0, 1, .., n-1 Hz; fs / nfft = 1 Hz
    return Spectrum(np.arange(float(n)), np.arange(float(n)) ** 2, "envelope", fs=2.0 * n,
                    nfft=2 * n, n_averages=n_averages)


def test_spectrum_stores_float64_copies_of_integer_input():
    s = Spectrum(np.arange(5), np.array([1, 2, 3, 4, 5]), "amplitude", 8, 8)
    assert s.freqs.dtype == np.float64 and s.amplitude.dtype == np.float64
    assert s.amplitude.tolist() == [1.0, 2.0, 3.0, 4.0, 5.0]


def test_spectrum_rejects_two_dimensional_freqs_even_if_a_length_matches():
    with pytest.raises(InvalidParameterError,
                       match=r"'amplitude'.*arrays whose last axis matches freqs, "
                             r"but got 'shapes \(3,\) and \(3, 3\)'"):
        Spectrum(np.zeros((3, 3)), np.ones(3), "amplitude", 10.0, 4)


def test_spectrum_shape_and_kind_messages_name_what_was_given():
    with pytest.raises(InvalidParameterError,
                       match=r"Allowed values are arrays whose last axis matches freqs, "
                             r"but got 'shapes \(4,\) and \(3,\)'"):
        Spectrum(np.arange(3.0), np.ones(4), "amplitude", 10.0, 4)
    with pytest.raises(InvalidParameterError,
                       match=r"'kind'.*Allowed values are 'amplitude', 'envelope', "
                             r"'squared_envelope', but got 'power'"):
        Spectrum(np.arange(3.0), np.ones(3), "power", 10.0, 4)


@pytest.mark.parametrize("fs", [0.0, -1.0, float("nan")])
def test_spectrum_rejects_a_non_positive_sample_rate_by_name(fs):
    with pytest.raises(InvalidParameterError, match=r"'fs' parameter.*positive finite"):
        Spectrum(np.arange(3.0), np.ones(3), "amplitude", fs, 4)


@pytest.mark.parametrize(("fields", "name", "got"), [
    (dict(nfft=0), "nfft", "0"),          # df divided by zero (repr too)
    (dict(nfft=-4), "nfft", "-4"),        # a negative df
    (dict(nfft=2.5), "nfft", "2.5"),
    (dict(nfft="4"), "nfft", "'4'"),      # a TypeError in df
    (dict(nfft=4, n_averages=0), "n_averages", "0"),
])
def test_spectrum_rejects_an_fft_length_or_average_count_below_one_by_name(fields, name, got):
    with pytest.raises(InvalidParameterError,
                       match=rf"'{name}' parameter\. Allowed values are integers >= 1, but got "
                             rf"{got} instead"):
        Spectrum(np.arange(3.0), np.ones(3), "amplitude", 10.0, **fields)


def test_spectrum_counts_given_as_numpy_integers_are_json_numbers():
    s = Spectrum(np.arange(3.0), np.ones(3), "amplitude", 10.0, np.int64(4),
                 n_averages=np.int64(2))
    assert json.loads(json.dumps(s.to_dict()))["n_averages"] == 2 and s.df == 2.5


def test_multichannel_spectrum_refuses_one_channel_methods_with_a_hint():
    s = Spectrum(np.arange(11.0), np.ones((2, 11)), "amplitude", 20.0, 20)
    msg = (r"'spectrum' parameter\. Allowed values are 1-D spectra \(use \.select\(i\) on a "
           r"multichannel spectrum first\), but got 'amplitude of shape \(2, 11\)'")
    with pytest.raises(InvalidParameterError, match=msg):
        s.peak_near(5.0, 1.0)
    with pytest.raises(InvalidParameterError, match=msg):
        s.noise_floor(5.0, width=4.0)


def test_select_keeps_every_field_but_the_channel_axis():
    amp = np.arange(66.0).reshape(2, 3, 11)
    s = Spectrum(np.arange(11.0), amp, "squared_envelope", 20.0, 20, n_averages=7)
    one = s.select((1, 2))
    assert_array_equal(one.amplitude, amp[1, 2])
    assert_array_equal(one.freqs, s.freqs)
    assert (one.kind, one.fs, one.nfft, one.n_averages) == ("squared_envelope", 20.0, 20, 7)


def test_select_of_a_whole_block_is_refused_by_name():
    s = Spectrum(np.arange(11.0), np.ones((2, 3, 11)), "amplitude", 20.0, 20)
    with pytest.raises(InvalidParameterError,
                       match=r"^Invalid value for the 'index' parameter\. Allowed values are "
                             r"indices that select one spectrum, but got 1 instead\.$"):
        s.select(1)


def test_noise_floor_passes_an_explicit_exclusion_through():
    s = ramp_spectrum()  # amplitude k**2 at k Hz
    # bins 5 +- 3 Hz; without bin 5 itself (exclude 0.5 Hz): median of 4, 9, 16, 36, 49, 64
    assert s.noise_floor(5.0, width=6.0, exclude=0.5) == pytest.approx(26.0)
    # the default exclusion (3 bins) leaves only the band edges 1 and 9 Hz
    assert s.noise_floor(5.0, width=8.0) == pytest.approx(41.0)


def test_band_validates_both_edges_by_name():
    s = ramp_spectrum()
    with pytest.raises(InvalidParameterError, match=r"'fmin' parameter.*finite numbers"):
        s.band(float("nan"), 5.0)
    with pytest.raises(InvalidParameterError, match=r"'fmax' parameter.*finite numbers"):
        s.band(1.0, float("inf"))
    with pytest.raises(InvalidParameterError,
                       match=r"'fmax' parameter\. Allowed values are numbers >= fmin = 6\.0, "
                             r"but got 5\.0 instead"):
        s.band(6.0, 5.0)


def test_band_with_equal_edges_is_the_one_bin_and_keeps_the_metadata():
    s = ramp_spectrum(n_averages=4)
    b = s.band(3.0, 3.0)
    assert b.freqs.tolist() == [3.0] and b.amplitude.tolist() == [9.0]
    assert (b.kind, b.fs, b.nfft, b.n_averages) == ("envelope", 22.0, 22, 4)
    assert s.band(2.5, 5.0).n_averages == 4


def test_spectrum_plot_draws_on_the_given_axes_with_the_options():
    from matplotlib.figure import Figure

    ax = Figure().subplots()
    s = ramp_spectrum()
    assert s.plot(ax, fmax=4.0) is ax
    assert ax.get_xlim()[1] == pytest.approx(4.0)
    assert s.plot(ax=ax, color="red").lines[-1].get_color() == "red"


def test_kurtogram_plot_draws_on_the_given_axes_with_the_options(rng):
    from matplotlib.figure import Figure

    kg = fast_kurtogram(rng.standard_normal(2048), 1000.0, nlevel=2)
    fig = Figure()
    ax = fig.subplots()
    assert kg.plot(ax, colorbar=False, cmap="gray") is ax
    assert ax.images[-1].get_cmap().name == "gray"
    assert len(fig.axes) == 1  # no colour bar axes


def test_level_bands_of_every_row_tile_zero_to_nyquist(rng):
    kg = fast_kurtogram(rng.standard_normal(4096), 1000.0, nlevel=3)
    for row, level in enumerate(kg.levels):
        centres, bandwidth, kurt = kg.level_bands(row)
        n_bands = round(2 ** level)
        assert bandwidth == pytest.approx(500.0 / n_bands)
        assert_array_equal(centres, (np.arange(n_bands) + 0.5) * bandwidth)
        assert kurt.shape == (n_bands,)
        # each band's value covers its columns of the finest grid
        assert_array_equal(np.repeat(kurt, kg.freqs.size // n_bands), kg.kurtosis[row])


def test_to_dicts_have_exactly_the_documented_keys_and_values():
    peak = Peak(freq=12.5, amplitude=0.25, index=12)
    assert peak.to_dict() == {"freq": 12.5, "amplitude": 0.25, "index": 12}
    band = Band(center=150.0, bandwidth=100.0, level=1.0, kurtosis=2.5)
    assert band.to_dict() == {"center": 150.0, "bandwidth": 100.0, "level": 1.0,
                              "kurtosis": 2.5, "band": [100.0, 200.0]}
    s = Spectrum(np.arange(3.0), [1.0, 2.0, 3.0], "envelope", 4.0, 4, n_averages=2)
    assert s.to_dict() == {"kind": "envelope", "fs": 4.0, "nfft": 4, "n_averages": 2,
                           "freqs": [0.0, 1.0, 2.0], "amplitude": [1.0, 2.0, 3.0]}
    kg = Kurtogram(levels=[0.0, 1.0], freqs=[125.0, 375.0], kurtosis=[[1.0, 1.0], [0.5, 2.5]],
                   best_band=band, fs=1000.0)
    assert kg.to_dict() == {"fs": 1000.0, "levels": [0.0, 1.0], "freqs": [125.0, 375.0],
                            "kurtosis": [[1.0, 1.0], [0.5, 2.5]], "best_band": band.to_dict()}
    line = HarmonicLine(order=2, sideband=-1, target=25.0, peak=peak, floor=0.05, snr=5.0)
    assert line.to_dict() == {"order": 2, "sideband": -1, "target": 25.0,
                              "peak": peak.to_dict(), "floor": 0.05, "snr": 5.0}
    fam = HarmonicFamily(f0=13.0, spacing=1.0, tol=0.5, lines=(line,))
    assert fam.to_dict() == {"f0": 13.0, "spacing": 1.0, "tol": 0.5, "lines": [line.to_dict()]}


def test_to_dicts_write_nan_and_inf_numbers_as_none():
    import json

    from cmtool.dsp import OrderSpectrum

    nan, inf = float("nan"), float("inf")
    peak = Peak(freq=nan, amplitude=inf, index=3)
    band = Band(center=150.0, bandwidth=100.0, level=1.0, kurtosis=nan)
    line = HarmonicLine(order=1, sideband=0, target=25.0, peak=peak, floor=nan, snr=inf)
    orders = OrderSpectrum(np.arange(3.0), [1.0, 2.0, 3.0], "envelope", 4.0, 4)  # rate NaN
    for d in (peak.to_dict(), band.to_dict(), line.to_dict(), orders.to_dict()):
        assert json.loads(json.dumps(d, allow_nan=False)) == d
    assert peak.to_dict() == {"freq": None, "amplitude": None, "index": 3}
    assert band.to_dict()["kurtosis"] is None
    assert line.to_dict()["floor"] is None and line.to_dict()["snr"] is None
    assert orders.to_dict()["mean_rate_hz"] is None and orders.to_dict()["n_cycles"] is None



def test_results_are_values_equal_to_their_copies_even_with_nan_fields():
    import dataclasses
    import pickle

    from cmtool.dsp import amplitude_spectrum, band_envelope, harmonic_family, order_spectrum

    x = np.random.default_rng(0).standard_normal(4096)
    spectrum = amplitude_spectrum(x, 1e4)
    kg = fast_kurtogram(x, 1e4, nlevel=3)
    orders = order_spectrum(x, 1e4, 30.0 * np.arange(4096) / 1e4, samples_per_cycle=16)
    for r in (spectrum, kg, orders, band_envelope(x, 1e4, (1000.0, 2000.0))):
        copy = pickle.loads(pickle.dumps(r))
        assert r == copy and not r != copy  # == raised "truth value of an array is ambiguous"
        with pytest.raises(TypeError, match="unhashable"):
            hash(r)  # it holds arrays
    other = dataclasses.replace(spectrum, amplitude=spectrum.amplitude * 2)
    assert other != spectrum and orders != spectrum  # another value, another type
    fam = harmonic_family(spectrum, 100.0, n_harmonics=2, tol=2.0)
    silent = harmonic_family(amplitude_spectrum(np.zeros(4096), 1e4), 100.0, n_harmonics=2,
                             tol=2.0)  # every line's snr is NaN
    for r in (fam, fam.lines[0], fam.lines[0].peak, kg.best_band, silent, silent.lines[0]):
        copy = pickle.loads(pickle.dumps(r))
        assert r == copy and hash(r) == hash(copy)
    assert fam != silent


@pytest.mark.parametrize("index", [2, -3, "a", 0.5, (0, 1, 2)])
def test_select_of_no_signal_is_refused_by_name(index):
    # numpy's IndexError came through
    s = Spectrum(np.arange(11.0), np.ones((2, 11)), "amplitude", 20.0, 20)
    with pytest.raises(InvalidParameterError,
                       match=r"^Invalid value for the 'index' parameter\. Allowed values are "
                             r"indices that select one spectrum of the \(2,\) signals, but got "):
        s.select(index)
    assert_array_equal(s.select(-2).amplitude, s.amplitude[0])


@pytest.mark.parametrize("row, got", [(6, "6"), (-7, "-7"), ("a", "'a'"), (True, "True"),
                                      (1.5, "1.5")])
def test_level_bands_of_no_row_is_refused_by_name(rng, row, got):
    kg = fast_kurtogram(rng.standard_normal(4096), 1000.0, nlevel=3)  # 6 rows
    with pytest.raises(InvalidParameterError,
                       match=rf"^Invalid value for the 'row' parameter\. Allowed values are "
                             rf"integers from -6 to 5, but got {got} instead\.$"):
        kg.level_bands(row)
    assert_array_equal(kg.level_bands(-1)[2], kg.level_bands(5)[2])


def test_scalar_results_built_from_numpy_numbers_are_json_numbers():
    # numpy numbers were kept: json.dumps(to_dict()) raised "not JSON serializable"
    band = Band(center=np.float32(375.0), bandwidth=np.float64(250.0), level=np.int64(1),
                kurtosis=np.float32(2.5))
    peak = Peak(freq=np.float32(12.5), amplitude=np.float64(0.25), index=np.int64(12))
    assert json.loads(json.dumps(band.to_dict()))["band"] == [250.0, 500.0]
    assert json.loads(json.dumps(peak.to_dict())) == {"freq": 12.5, "amplitude": 0.25,
                                                      "index": 12}
    assert band == Band(375.0, 250.0, 1.0, 2.5) and hash(peak) == hash(Peak(12.5, 0.25, 12))


@pytest.mark.parametrize(("make", "name"), [
    (lambda: Band(375.0, 0.0, 1.0, 2.5), "bandwidth"),     # divided by zero later
    (lambda: Band(375.0, -250.0, 1.0, 2.5), "bandwidth"),  # a band (500, 250)
    (lambda: Band("a", 250.0, 1.0, 2.5), "center"),        # a TypeError in .band
    (lambda: Band(375.0, 250.0, 1.0, "high"), "kurtosis"),
    (lambda: Peak(12.5, 0.25, -1), "index"),
    (lambda: Peak(12.5, True, 1), "amplitude"),
    (lambda: Kurtogram(np.zeros(1), np.zeros(1), np.zeros((1, 1)), None, 10.0), "best_band"),
    (lambda: Kurtogram(np.zeros(1), np.zeros(1), np.zeros((1, 1)),
                       Band(375.0, 250.0, 1.0, 2.5), 0.0), "fs"),
])
def test_scalar_results_and_kurtograms_built_by_hand_are_checked(make, name):
    with pytest.raises(InvalidParameterError, match=rf"'{name}' parameter"):
        make()


def test_nan_kurtosis_and_peak_amplitude_stay_allowed():
    assert np.isnan(Band(375.0, 250.0, 1.0, float("nan")).kurtosis)
    assert Peak(12.5, float("inf"), 0).to_dict()["amplitude"] is None


@pytest.mark.parametrize(("name", "freqs", "amplitude"), [
    ("freqs", ["0", "1", "2"], [1.0, 2.0, 3.0]),  # text was read as numbers
    ("amplitude", [0.0, 1.0, 2.0], [None, 1.0, 2.0]),  # None was read as NaN
    ("amplitude", [0.0, 1.0, 2.0], [1 + 1j, 2.0, 3.0]),  # numpy's TypeError
    ("freqs", [0.0, [1.0], 2.0], [1.0, 2.0, 3.0]),  # numpy's ValueError
])
def test_results_built_by_hand_refuse_arrays_of_no_real_numbers(name, freqs, amplitude):
    with pytest.raises(InvalidParameterError, match=rf"'{name}'.*arrays of real numbers"):
        Spectrum(freqs, amplitude, "amplitude", 10.0, 4)
    with pytest.raises(InvalidParameterError, match=r"'kurtosis'.*arrays of real numbers"):
        Kurtogram([0.0], [1.0, 2.0, 3.0], [amplitude if name == "amplitude" else freqs],
                  Band(1.0, 1.0, 0.0, 0.0), 10.0)


def test_results_keep_nan_and_infinite_values():
    s = Spectrum([0.0, 1.0, 2.0], [np.nan, np.inf, 1.0], "amplitude", 10.0, 4)
    assert np.isnan(s.amplitude[0]) and np.isinf(s.amplitude[1])


@pytest.mark.parametrize(("markers", "message"), [
    ({"f0": "50"}, r"\"markers\['f0'\]\".*numbers, not text"),  # drawn as text
    ({"f0": np.nan}, r"\"markers\['f0'\]\".*finite numbers"),  # nothing drawn
    ({"f0": None}, r"\"markers\['f0'\]\".*finite numbers"),  # matplotlib's TypeError
    ([("f0", 50.0)], r"'markers'.*mappings of labels to frequencies in Hz, but got 'list'"),
])
def test_spectrum_plot_refuses_markers_that_are_no_frequencies(markers, message):
    from matplotlib.figure import Figure

    ax = Figure().subplots()
    with pytest.raises(InvalidParameterError, match=message):
        ramp_spectrum().plot(ax, markers=markers)
    assert not ax.lines  # refused before anything was drawn


def test_spectrum_plot_draws_numpy_markers():
    from matplotlib.figure import Figure

    ax = ramp_spectrum().plot(Figure().subplots(), markers={"f0": np.float32(4.0)})
    assert list(ax.lines[-1].get_xdata()) == [4.0, 4.0]


@pytest.mark.parametrize(("levels", "freqs", "kurtosis"), [
    (np.zeros(2), np.zeros(6), np.zeros(12)),  # plot: matplotlib's "Invalid shape"
    (np.zeros(2), np.zeros(6), np.zeros((2, 5))),
    (np.zeros((2, 1)), np.zeros(6), np.zeros((2, 6))),
])
def test_kurtogram_refuses_arrays_whose_shapes_do_not_agree(levels, freqs, kurtosis):
    with pytest.raises(InvalidParameterError, match=r"'kurtosis'.*shape \(levels.size, "
                                                    r"freqs.size\).*but got 'shapes \("):
        Kurtogram(levels, freqs, kurtosis, Band(375.0, 250.0, 1.0, 2.0), 1000.0)


def test_to_dict_of_results_holding_nan_or_inf_is_strict_json():
    # tolist() kept NaN and inf, which json.dumps(..., allow_nan=False) refuses
    s = Spectrum([0.0, 1.0, 2.0], [[np.nan, 1.0, np.inf], [1.0, 2.0, 3.0]], "amplitude",
                 4.0, 4)
    out = json.loads(json.dumps(s.to_dict(), allow_nan=False))
    assert out["amplitude"] == [[None, 1.0, None], [1.0, 2.0, 3.0]]
    kg = Kurtogram([0.0, 1.0], [1.0, 2.0], [[np.nan, 1.0], [2.0, -np.inf]],
                   Band(375.0, 250.0, 1.0, 2.0), 1000.0)
    assert json.loads(json.dumps(kg.to_dict(), allow_nan=False))["kurtosis"] == [
        [None, 1.0], [2.0, None]]


def test_to_dict_of_finite_results_is_the_lists_of_their_arrays():
    s = ramp_spectrum()
    assert s.to_dict()["amplitude"] == s.amplitude.tolist()
    assert all(type(v) is float for v in s.to_dict()["freqs"])


def test_harmonic_results_built_by_hand_with_numpy_numbers_are_json():
    # np.int64 and np.float32 fields made json.dumps(to_dict()) a TypeError
    peak = Peak(25.0, 0.5, 25)
    line = HarmonicLine(order=np.int64(2), sideband=np.int32(-1), target=np.float32(25.0),
                        peak=peak, floor=np.float64(0.05), snr=np.float32(10.0))
    fam = HarmonicFamily(f0=np.float32(13.0), spacing=np.float32(1.0), tol=0.5, lines=[line])
    out = json.loads(json.dumps(fam.to_dict(), allow_nan=False))
    assert out["f0"] == 13.0 and out["lines"][0]["order"] == 2 and fam.lines == (line,)


@pytest.mark.parametrize(("build", "name"), [
    (lambda p: HarmonicLine(order=1, sideband=0, target=1.0, peak=None, floor=1.0, snr=2.0),
     "peak"),  # AttributeError in to_dict()
    (lambda p: HarmonicLine(order=1, sideband=0, target=1.0, peak=p, floor=1.0, snr="2"),
     "snr"),  # numpy's TypeError in snr_db
    (lambda p: HarmonicLine(order=0, sideband=0, target=1.0, peak=p, floor=1.0, snr=2.0),
     "order"),
    (lambda p: HarmonicFamily(f0=13.0, spacing=None, tol=0.5, lines=(1, 2)), "lines"),
    (lambda p: HarmonicFamily(f0="13", spacing=None, tol=0.5, lines=()), "f0"),
])
def test_harmonic_results_built_by_hand_refuse_bad_fields_by_name(build, name):
    with pytest.raises(InvalidParameterError, match=rf"'{name}'"):
        build(Peak(1.0, 2.0, 3))


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"colorbar": "no"}, "colorbar"),  # a truthy text drew a colour bar
    ({"cmap": "nope"}, "cmap"),  # matplotlib's ValueError, after the figure was made
    ({"cmap": 5}, "cmap"),
])
def test_kurtogram_plot_refuses_bad_options_before_drawing(rng, kwargs, name):
    from matplotlib.figure import Figure

    kg = fast_kurtogram(rng.standard_normal(4096), 1000.0, nlevel=3)
    ax = Figure().subplots()
    with pytest.raises(InvalidParameterError, match=rf"'{name}'"):
        kg.plot(ax, **kwargs)
    assert not ax.images


def test_kurtogram_plot_takes_colormaps_and_none():
    from matplotlib import colormaps
    from matplotlib.figure import Figure

    kg = fast_kurtogram(np.random.default_rng(0).standard_normal(4096), 1000.0, nlevel=3)
    for cmap in (None, "magma_r", colormaps["gray"]):
        assert kg.plot(Figure().subplots(), cmap=cmap, colorbar=np.True_).images


@pytest.mark.parametrize("band", [Band(-375.0, 250.0, 1.0, 2.0), Band(1e308, 1.0, 1.0, 2.0),
                                  Band(375.0, 1e308, 1.0, 2.0)])
def test_kurtogram_refuses_a_best_band_beyond_half_the_sample_rate(band):
    # its demodulation_band was (None, -250.0) or (1e308, None): bands the spectra refuse
    with pytest.raises(InvalidParameterError, match=r"'best_band'.*within \[0, fs/2\]"):
        Kurtogram(np.zeros(2), np.zeros(6), np.zeros((2, 6)), band, 1000.0)


def test_the_demodulation_band_of_a_band_of_almost_no_width_is_its_edges():
    # round(fs / 2 / 1e-320) raised OverflowError (cannot convert float infinity)
    kg = Kurtogram(np.zeros(2), np.zeros(6), np.zeros((2, 6)), Band(375.0, 1e-320, 1.0, 2.0),
                   1000.0)
    assert kg.demodulation_band == kg.best_band.band


@pytest.mark.parametrize("freqs", [[2.0, 1.0, 0.0], [0.0, 1.0, 1.0], [0.0, np.nan, 2.0],
                                   [0.0, 1.0, np.inf]])
def test_a_spectrum_built_by_hand_needs_increasing_finite_frequencies(freqs):
    # bisected by peak_near: descending bins refused 40 Hz as outside "[99, 0] Hz"
    with pytest.raises(InvalidParameterError,
                       match="'freqs'.*finite frequencies in increasing order"):
        Spectrum(freqs, [1.0, 2.0, 3.0], "amplitude", 10.0, 4)
    assert Spectrum([], [], "amplitude", 10.0, 4).freqs.size == 0  # an empty band() is one
