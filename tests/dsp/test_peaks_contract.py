"""Peaks: local-maximum rule at edges and flanks, parabola fallbacks, floor band, family rules."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool.dsp import Spectrum, amplitude_spectrum, harmonic_family
from cmtool.dsp._peaks import _noise_floor, _peak_near
from cmtool.exceptions import InvalidParameterError


def spectrum_of(amplitude, f_start=0.0):
    """A spectrum with 1 Hz bins from ``f_start`` (fs / nfft = 1 Hz)."""
    amplitude = np.asarray(amplitude, dtype=float)
    freqs = f_start + np.arange(amplitude.size, dtype=float)
    return Spectrum(freqs, amplitude, "amplitude", fs=1000.0, nfft=1000)


def parabola_vertex(y):
    """Vertex (offset from the middle sample, height) of the parabola through y at -1, 0, 1."""
    c2, c1, c0 = np.polyfit([-1.0, 0.0, 1.0], y, 2)
    x = -c1 / (2 * c2)
    return x, np.polyval([c2, c1, c0], x)


# --- peak_near: the parabola -------------------------------------------------------------

@pytest.mark.parametrize("three", [[0.0, 2.0, 1.5], [1.5, 2.0, 0.0]])
def test_a_zero_neighbour_falls_back_to_the_linear_parabola(three):
    amp = np.zeros(20)
    amp[9:12] = three
    p = spectrum_of(amp).peak_near(10.0, 1.0)
    offset, height = parabola_vertex(three)
    assert p.index == 10
    assert p.freq == pytest.approx(10.0 + offset, abs=1e-12)
    assert p.amplitude == pytest.approx(height, rel=1e-12)


def test_an_all_zero_spectrum_gives_a_zero_peak_on_a_bin():
    p = spectrum_of(np.zeros(20)).peak_near(10.0, 2.0)
    assert p.amplitude == 0.0
    assert 8 <= p.index <= 12 and p.freq == float(p.index)


def test_the_middle_of_a_flat_top_is_returned_as_is():
    amp = np.full(20, 0.1)
    amp[9:12] = 3.0
    p = spectrum_of(amp).peak_near(10.0, 0.2)  # window: bin 10 only
    assert (p.index, p.freq, p.amplitude) == (10, 10.0, 3.0)


@pytest.mark.parametrize(("three", "index"), [([3.0, 3.0, 2.0], 11), ([2.0, 3.0, 3.0], 10)])
def test_a_bin_equal_to_one_neighbour_is_a_local_maximum(three, index):
    # the window holds one bin of a two-bin top; its log parabola puts the vertex between them
    amp = np.full(20, 1.0)
    amp[index - 1:index + 2] = three
    p = spectrum_of(amp).peak_near(float(index), 0.2)
    offset, log_height = parabola_vertex(np.log(three))
    assert p.index == index
    assert p.freq == pytest.approx(index + offset, abs=1e-12)
    assert p.amplitude == pytest.approx(np.exp(log_height), rel=1e-12)


# --- peak_near: which bins are local maxima -----------------------------------------------

def test_a_falling_flank_in_the_window_is_not_a_local_maximum():
    amp = np.full(60, 0.1)
    amp[31:36] = [2.0, 5.0, 3.0, 2.0, 1.0]  # a big line at 32 Hz, outside the window
    amp[40] = 1.0                            # the small line inside it
    p = spectrum_of(amp).peak_near(38.0, 5.0)  # window 33 .. 43 Hz
    assert p.index == 40


def test_a_rising_flank_just_before_a_line_outside_the_window_is_not_a_local_maximum():
    amp = np.full(60, 0.1)
    amp[36] = 1.0                            # the small line inside the window
    amp[41:46] = [1.0, 2.0, 3.0, 5.0, 2.0]  # a big line at 44 Hz, outside it
    p = spectrum_of(amp).peak_near(38.0, 5.0)  # window 33 .. 43 Hz
    assert p.index == 36


def test_the_first_bin_is_never_a_local_maximum_but_the_second_can_be():
    falling = np.full(20, 0.1)
    falling[:3] = [5.0, 3.0, 2.0]
    falling[4] = 1.0
    assert spectrum_of(falling).peak_near(2.0, 3.0).index == 4
    second = np.full(20, 0.1)
    second[:3] = [1.0, 5.0, 2.0]
    second[4] = 2.0
    p = spectrum_of(second).peak_near(2.0, 3.0)
    offset, log_height = parabola_vertex(np.log(second[:3]))
    assert p.index == 1 and p.freq == pytest.approx(1.0 + offset, abs=1e-12)  # interpolated
    assert p.amplitude == pytest.approx(np.exp(log_height), rel=1e-12)


def test_the_last_bin_is_never_a_local_maximum_but_the_one_before_can_be():
    rising = np.full(20, 0.1)
    rising[17:] = [2.0, 3.0, 5.0]
    rising[15] = 1.0
    assert spectrum_of(rising).peak_near(17.0, 3.0).index == 15
    before_last = np.full(20, 0.1)
    before_last[17:] = [2.0, 5.0, 1.0]
    before_last[15] = 2.0
    p = spectrum_of(before_last).peak_near(17.0, 3.0)
    offset, log_height = parabola_vertex(np.log(before_last[17:]))
    assert p.index == 18 and p.freq == pytest.approx(18.0 + offset, abs=1e-12)  # interpolated
    assert p.amplitude == pytest.approx(np.exp(log_height), rel=1e-12)


def test_a_monotonic_window_returns_its_largest_bin_at_its_own_frequency():
    p = spectrum_of(np.arange(50.0)).peak_near(20.0, 3.0)
    assert (p.index, p.freq, p.amplitude) == (23, 23.0, 23.0)


@pytest.mark.parametrize(("freq", "index"), [(0.2, 0), (10.2, 10), (18.8, 19)])
def test_a_tolerance_below_a_bin_searches_the_nearest_bin_only(freq, index):
    p = spectrum_of(np.arange(20.0)).peak_near(freq, 0.01)
    assert (p.index, p.freq, p.amplitude) == (index, float(index), float(index))


def test_peak_near_on_a_band_matches_the_full_spectrum(rng):
    fs, n = 1000.0, 1000
    x = 2.0 * np.cos(2 * np.pi * 123.3 * np.arange(n) / fs) + 0.01 * rng.standard_normal(n)
    s = amplitude_spectrum(x, fs)
    full, part = s.peak_near(123.0, 3.0), s.band(100.0, 200.0).peak_near(123.0, 3.0)
    assert abs(full.freq - 123.3) < 0.02
    assert part.freq == pytest.approx(full.freq, abs=1e-9)
    assert part.amplitude == pytest.approx(full.amplitude, rel=1e-12)
    assert part.index == full.index - 100


# --- peak_near: the search range ----------------------------------------------------------

def test_the_search_range_is_the_spectrum_widened_by_tol_on_both_sides():
    s = spectrum_of(np.ones(21), f_start=10.0)  # 10 .. 30 Hz
    assert s.peak_near(9.0, 1.0).index == 0
    assert s.peak_near(31.0, 1.0).index == 20
    for freq in (8.9, 31.1):
        with pytest.raises(InvalidParameterError,
                           match=r"'freq' parameter\. Allowed values are frequencies within "
                                 rf"the spectrum \[10, 30\] Hz \(\+- tol\), but got {freq}"):
            s.peak_near(freq, 1.0)


def test_an_empty_spectrum_has_no_peak_to_search():
    # it said "frequencies within the spectrum [0, 0] Hz", a spectrum it was not
    s = Spectrum(np.empty(0), np.empty(0), "amplitude", 1000.0, 1000)
    with pytest.raises(InvalidParameterError, match=r"'freq'.*a spectrum with bins \(this one "
                       r"holds none: a band\(\) outside its frequencies\), but got 0\.0"):
        s.peak_near(0.0, 1.0)
    band = amplitude_spectrum(np.ones(100), 100.0).band(20.2, 20.8)  # how one comes about
    with pytest.raises(InvalidParameterError, match=r"'freq'.*holds none"):
        band.peak_near(20.5, 1.0)


def test_a_one_bin_spectrum_has_that_bin_as_peak_and_floor():
    s = spectrum_of([2.0])
    p = s.peak_near(0.0, 1.0)
    assert (p.index, p.freq, p.amplitude) == (0, 0.0, 2.0)
    # no bin spacing, so the default exclusion is empty
    assert s.noise_floor(0.5, width=2.0) == 2.0


def test_a_two_bin_spectrum_excludes_three_bin_widths_by_default():
    s = spectrum_of([5.0, 7.0])
    assert np.isnan(s.noise_floor(0.0, width=10.0))
    assert s.noise_floor(0.0, width=10.0, exclude=0.5) == 7.0


@pytest.mark.parametrize(("call", "match"), [
    (lambda s: s.peak_near(float("nan"), 1.0), r"'freq' parameter.*finite numbers"),
    (lambda s: s.noise_floor(float("inf"), width=4.0), r"'freq' parameter.*finite numbers"),
    (lambda s: s.noise_floor(5.0, width=0.0), r"'width' parameter.*positive finite"),
    (lambda s: s.noise_floor(5.0, width=4.0, exclude=-1.0),
     r"'exclude' parameter.*finite numbers >= 0"),
])
def test_bad_peak_and_floor_arguments_are_named(call, match):
    with pytest.raises(InvalidParameterError, match=match):
        call(spectrum_of(np.ones(20)))


# --- noise_floor ---------------------------------------------------------------------------

def floor_fixture():
    # a line at 10 Hz on a background of 10; the bins 4 and 5 bins away are 1, 3 / 4, 2
    amp = np.full(20, 10.0)
    amp[10] = 50.0
    amp[[5, 6, 14, 15]] = [1.0, 3.0, 4.0, 2.0]
    return spectrum_of(amp)


def test_noise_floor_band_is_closed_and_the_centre_within_three_bins_is_excluded():
    # width 10 Hz: 5 .. 15 Hz, edges included; default exclusion: within 3 Hz, edge included
    assert floor_fixture().noise_floor(10.0, width=10.0) == pytest.approx(2.5)  # 1, 2, 3, 4


@pytest.mark.parametrize(("exclude", "floor"), [(0.0, 10.0), (4.0, 1.5)])
def test_noise_floor_uses_an_explicit_exclusion(exclude, floor):
    # exclude 0: only the line bin itself is left out; exclude 4: only the edges 5, 15 Hz
    assert floor_fixture().noise_floor(10.0, width=10.0, exclude=exclude) == floor


def test_noise_floor_exclusion_counts_bins_from_the_spacing_not_from_zero_hz():
    shifted = spectrum_of(floor_fixture().amplitude, f_start=100.0)  # 100 .. 119 Hz
    assert shifted.noise_floor(110.0, width=10.0) == pytest.approx(2.5)


# --- harmonic_family -----------------------------------------------------------------------

@pytest.fixture
def noisy_lines(rng):
    # df = 0.25 Hz; lines at 3, 6, .., 18 Hz in noise
    fs, n = 1000.0, 4000
    t = np.arange(n) / fs
    x = sum(np.cos(2 * np.pi * 3.0 * k * t) / k for k in range(1, 7))
    return amplitude_spectrum(x + 0.3 * rng.standard_normal(n), fs)


@pytest.mark.parametrize(("tol", "floor_width", "width", "exclude"), [
    (0.5, None, 5.0, 0.75),   # default band max(f0, 20 df) = 5 Hz, exclusion 3 df
    (1.5, None, 5.0, 1.5),    # the exclusion is tol when larger than 3 df
    (0.5, 10.0, 10.0, 0.75),  # an explicit band
    (0.5, 2.0, 2.0, 0.75),    # narrow, but wider than the exclusion
    (0.5, 1.5, 3.0, 0.75),    # half width == exclusion: widened to 4 x the exclusion
    (0.5, 1.0, 3.0, 0.75),    # half width < exclusion: widened too
])
def test_each_line_is_peak_near_and_noise_floor_of_the_spectrum(noisy_lines, tol, floor_width,
                                                                width, exclude):
    s = noisy_lines
    assert s.df == 0.25
    fam = harmonic_family(s, 3.0, n_harmonics=6, tol=tol, floor_width=floor_width)
    assert (fam.f0, fam.spacing, fam.tol) == (3.0, None, tol)
    assert [line.order for line in fam.lines] == [1, 2, 3, 4, 5, 6]
    for line in fam.lines:
        assert line.target == 3.0 * line.order
        assert line.peak == s.peak_near(line.target, tol)
        assert line.floor == s.noise_floor(line.peak.freq, width=width, exclude=exclude)
        assert line.snr == line.peak.amplitude / line.floor


def test_default_number_of_harmonics_is_four():
    s = amplitude_spectrum(np.ones(1000), 1000.0)
    assert [line.order for line in harmonic_family(s, 50.0, tol=2.0).lines] == [1, 2, 3, 4]


def test_sideband_spacing_and_count_are_kept_and_zero_sidebands_are_allowed():
    s = amplitude_spectrum(np.ones(1000), 1000.0)
    fam = harmonic_family(s, 100.0, n_harmonics=2, tol=2.0, sidebands=10.0, n_sidebands=0)
    assert fam.spacing == 10.0 and fam.tol == 2.0
    assert [(line.order, line.sideband) for line in fam.lines] == [(1, 0), (2, 0)]


def test_a_sideband_below_the_spectrum_skips_only_itself():
    s = amplitude_spectrum(np.ones(1000), 1000.0)
    fam = harmonic_family(s, 10.0, n_harmonics=2, tol=1.0, sidebands=15.0)
    assert [(line.order, line.sideband, line.target) for line in fam.lines] == [
        (1, 0, 10.0), (1, 1, 25.0), (2, -1, 5.0), (2, 0, 20.0), (2, 1, 35.0)]


@pytest.mark.parametrize(("f0", "orders"), [
    (249.0, [1, 2]),   # 498 + tol == 500 Hz, the top bin: kept
    (249.5, [1]),      # 499 Hz is within tol of the top: left out
    (42.0, [1, 2]),    # 42 - tol == 40 Hz, the lowest bin of the band: kept
    (41.0, [2]),       # 41 Hz is within tol of the bottom: left out
])
def test_targets_must_lie_tol_inside_the_spectrum(f0, orders):
    s = spectrum_of(np.ones(461), f_start=40.0)  # 40 .. 500 Hz
    fam = harmonic_family(s, f0, n_harmonics=2, tol=2.0)
    assert [line.order for line in fam.lines] == orders


@pytest.mark.parametrize("height", [0.5, 2.0])
def test_a_line_on_a_zero_floor_has_infinite_snr(height):
    amp = np.zeros(200)
    amp[50] = height
    line, = harmonic_family(spectrum_of(amp), 50.0, n_harmonics=1, tol=2.0).lines
    assert line.peak.amplitude == height and line.floor == 0.0
    assert line.snr == float("inf") and line.snr_db == float("inf")


def test_no_line_on_a_zero_floor_has_undefined_snr():
    line, = harmonic_family(spectrum_of(np.zeros(200)), 50.0, n_harmonics=1, tol=2.0).lines
    assert line.peak.amplitude == 0.0 and line.floor == 0.0
    assert np.isnan(line.snr)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"sidebands": 5.0, "n_sidebands": -1}, r"'n_sidebands' parameter.*integers >= 0"),
    ({"floor_width": -1.0}, r"'floor_width' parameter.*positive finite numbers, but got -1\.0"),
    ({"floor_width": 0.0}, r"'floor_width' parameter.*positive finite numbers, but got 0\.0"),
])
def test_bad_family_options_are_named(kwargs, match):
    s = amplitude_spectrum(np.ones(1000), 1000.0)
    with pytest.raises(InvalidParameterError, match=match):
        harmonic_family(s, 10.0, tol=1.0, **kwargs)


def test_not_a_spectrum_names_the_type_given():
    with pytest.raises(InvalidParameterError,
                       match=r"'spectrum' parameter\. Allowed values are Spectrum objects, "
                             r"but got 'list' instead"):
        harmonic_family([1.0, 2.0], 1.0, tol=1.0)


def test_documented_example_amplitudes(rng):
    fs = 2000.0
    t = np.arange(20_000) / fs
    x = sum(np.cos(2 * np.pi * 37.0 * k * t) / k for k in (1, 2, 3))
    s = amplitude_spectrum(x + 0.01 * rng.standard_normal(t.size), fs)
    fam = harmonic_family(s, 37.0, n_harmonics=3, tol=1.0)
    assert_allclose(fam.amplitudes, [1.0, 0.5, 1 / 3], rtol=0.04)
    assert np.all(fam.snr > 100)


# --- harmonic_family: only the targets within the spectrum are visited ------------------

def brute_force_targets(f0, n_harmonics, spacing, n_sb, fmin, fmax, tol):
    """The (order, sideband, target) kept by trying every k and m, as before the bound."""
    out = []
    for k in range(1, n_harmonics + 1):
        for m in range(-n_sb, n_sb + 1):
            target = k * f0 + m * (spacing or 0.0)
            if not (target + tol > fmax or target - tol < fmin):
                out.append((k, m, target))
    return out


@pytest.mark.parametrize("f_start", [0.0, 137.0])
def test_the_lines_are_those_of_trying_every_harmonic_and_sideband(f_start):
    rng = np.random.default_rng(1)
    s = spectrum_of(rng.random(500), f_start)
    for _ in range(40):
        f0 = float(rng.choice([0.7, 3.0, 10.0, 49.9, 123.4, 600.0])) * rng.uniform(0.9, 1.1)
        n_h = int(rng.integers(1, 60))
        tol = float(rng.choice([0.5, 1.0, 7.3]))
        spacing = None if rng.random() < 0.3 else float(rng.choice([0.9, 5.0, 33.3, 800.0]))
        n_sb = int(rng.integers(0, 8))
        fam = harmonic_family(s, f0, n_harmonics=n_h, tol=tol, sidebands=spacing,
                              n_sidebands=n_sb)
        expected = brute_force_targets(f0, n_h, spacing, n_sb if spacing else 0,
                                       float(s.freqs[0]), float(s.freqs[-1]), tol)
        assert [(ln.order, ln.sideband, ln.target) for ln in fam.lines] == expected


def test_harmonics_beyond_the_spectrum_are_not_visited(monkeypatch):
    # n_harmonics=10**9 ran past 10 minutes, trying each harmonic above the spectrum
    s = spectrum_of(np.random.default_rng(2).random(1001))
    visited = []
    monkeypatch.setattr("cmtool.dsp._peaks.logger.debug",
                        lambda *args: visited.append(args))
    few = harmonic_family(s, 50.0, n_harmonics=19, tol=1.0, sidebands=5.0, n_sidebands=2)
    many = harmonic_family(s, 50.0, n_harmonics=10**5, tol=1.0, sidebands=5.0,
                           n_sidebands=2)
    assert [ln.target for ln in few.lines] == [ln.target for ln in many.lines[:len(few.lines)]]
    assert max(ln.order for ln in many.lines) == 20 and max(ln.order for ln in few.lines) == 19
    assert len(visited) < 100  # the targets tried and left out, not 10**5 of them


def test_a_family_of_too_many_targets_is_refused(monkeypatch):
    monkeypatch.setattr("cmtool.dsp._peaks.MAX_LINES", 50)
    s = spectrum_of(np.ones(1001))
    assert len(harmonic_family(s, 20.0, n_harmonics=49, tol=1.0).lines) == 49
    with pytest.raises(InvalidParameterError,
                       match=r"'n_harmonics'.*families of at most 50 targets in \[1, 999\] Hz "
                             r"\(the spectrum less tol;.*but got 100 instead"):
        harmonic_family(s, 10.0, n_harmonics=100, tol=1.0)


class _Touched(np.ndarray):
    """Frequencies that record how many of them each arithmetic operation reads."""

    sizes: list = []

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        _Touched.sizes.append(max(np.size(a) for a in inputs))
        plain = [np.asarray(a) if isinstance(a, _Touched) else a for a in inputs]
        return getattr(ufunc, method)(*plain, **kwargs)


def test_the_noise_floor_reads_only_the_bins_near_its_band():
    # it took the distance to every bin, O(n) a line: 500 harmonics in a spectrum of 4 M
    # bins took 12.5 s (100 s with two sidebands), now 0.15 s
    n = 2**20
    freqs = (np.arange(n) * 0.01).view(_Touched)
    amp = np.random.default_rng(7).rayleigh(size=n)
    _Touched.sizes = []
    floor = _noise_floor(freqs, amp, 5000.0, 2.0, 0.05)
    assert max(_Touched.sizes) < 1000
    dist = np.abs(np.asarray(freqs) - 5000.0)
    assert floor == np.median(amp[(dist <= 1.0) & (dist > 0.05)])


def test_a_tolerance_below_a_bin_reads_only_the_two_bins_around_the_target():
    # the nearest bin was the argmin of the distance to every bin, O(n) a line
    n = 2**20
    freqs = (np.arange(n) * 0.01).view(_Touched)
    amp = np.random.default_rng(8).rayleigh(size=n)
    _Touched.sizes = []
    pk = _peak_near(freqs, amp, 5000.0037, 0.001)
    assert max(_Touched.sizes) < 1000
    assert pk.index == 500000  # 5000.00 is nearer than 5000.01
    assert _peak_near(freqs, amp, 5000.005, 0.001).index == 500000  # a tie: the lower


def test_a_family_in_an_empty_spectrum_has_no_lines():
    # an IndexError on freqs[-1]: a band() beyond the spectrum holds no bin, so every
    # target lies outside it and is left out, as documented
    s = amplitude_spectrum(np.random.default_rng(9).standard_normal(1000), 1000.0)
    empty = s.band(600.0, 700.0)
    fam = harmonic_family(empty, 10.0, tol=1.0, sidebands=2.0)
    assert fam.lines == () and fam.amplitudes.size == 0 and fam.total_amplitude == 0.0
    assert (fam.f0, fam.spacing, fam.tol) == (10.0, 2.0, 1.0)


def test_families_whose_reach_is_beyond_float64_are_searched_not_an_overflow():
    # 3 sidebands of 1e308 Hz reach inf, and so does a band over f0 = 5e-324 Hz: both
    # raised OverflowError (cannot convert float infinity to integer) in math.floor
    s = amplitude_spectrum(np.random.default_rng(0).standard_normal(4096), 1000.0)
    fam = harmonic_family(s, 50.0, tol=0.5, sidebands=1e308, n_sidebands=3)
    assert [(line.order, line.sideband) for line in fam.lines] == [(k, 0) for k in range(1, 5)]
    assert fam.amplitudes.tolist() == harmonic_family(s, 50.0, tol=0.5).amplitudes.tolist()
    assert harmonic_family(s, 5e-324, tol=0.5).lines == ()  # its harmonics lie below 0.5 Hz

