"""Peaks: interpolation accuracy, local-maximum choice, noise floor, harmonic families."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool.dsp import Spectrum, amplitude_spectrum, envelope_spectrum, harmonic_family
from cmtool.exceptions import InvalidParameterError

FS = 1000.0


def spectrum_of(amplitude, df=1.0):
    freqs = np.arange(len(amplitude)) * df
    return Spectrum(freqs, amplitude, "amplitude", fs=2 * freqs[-1] if len(freqs) > 1 else 2.0,
                    nfft=2 * (len(amplitude) - 1))


@pytest.mark.parametrize("offset", np.linspace(0.0, 0.5, 6))
def test_hann_line_is_interpolated_within_documented_bounds(offset):
    n = 1000  # df = 1 Hz
    x = 2.0 * np.cos(2 * np.pi * (123 + offset) * np.arange(n) / FS + 0.4)
    p = amplitude_spectrum(x, FS).peak_near(123.0, 3.0)
    assert abs(p.freq - (123 + offset)) < 0.02  # bins
    assert 2.0 * (1 - 1e-6) <= p.amplitude <= 2.0 * 1.04
    # the bin nearest the line; half-way, either neighbour
    assert p.index in ((123, 124) if offset == 0.5 else (int(np.rint(123 + offset)),))


def test_gaussian_peak_is_interpolated_exactly():
    f = np.arange(200.0)
    amp = 3.0 * np.exp(-0.5 * ((f - 80.3) / 2.0) ** 2)
    p = spectrum_of(amp).peak_near(80.0, 5.0)
    assert_allclose([p.freq, p.amplitude], [80.3, 3.0], rtol=1e-10)


def test_largest_local_maximum_in_the_window_not_the_slope_of_a_neighbour():
    amp = np.full(100, 0.1)
    amp[40] = 1.0       # small line inside the window
    amp[46:60] = 5.0    # the flank of a big line whose top is outside the window
    amp[46:50] = [2.0, 3.0, 4.0, 4.5]
    p = spectrum_of(amp).peak_near(42.0, 5.0)  # window 37..47
    assert p.index == 40


def test_monotonic_window_returns_its_largest_bin():
    p = spectrum_of(np.arange(50.0)).peak_near(20.0, 3.0)
    assert p.index == 23 and p.amplitude == 23.0


def test_tolerance_smaller_than_a_bin_uses_the_nearest_bin():
    amp = np.zeros(20)
    amp[9:12] = [1.0, 2.0, 1.0]
    p = spectrum_of(amp).peak_near(10.2, 0.01)
    assert p.index == 10


def test_noise_floor_excludes_the_line_and_matches_rayleigh_median(rng):
    n = 200_000
    x = rng.standard_normal(n) + 50.0 * np.cos(2 * np.pi * 200 * np.arange(n) / FS)
    s = amplitude_spectrum(x, FS, window="boxcar")
    # white noise, boxcar: bin amplitude 2|X|/n is Rayleigh with E[a^2] = 4/n
    rayleigh_median = np.sqrt(4 / n / 2) * np.sqrt(2 * np.log(2))
    assert_allclose(s.noise_floor(200.0, width=20.0), rayleigh_median, rtol=0.1)
    assert np.isnan(s.noise_floor(200.0, width=s.df, exclude=s.df))


class TestHarmonicFamily:
    def test_harmonics_and_sidebands(self, rng):
        fs = 5000.0
        t = np.arange(50_000) / fs
        f0, fr = 93.0, 17.0
        x = np.zeros_like(t)
        for k, a in zip((1, 2, 3), (1.0, 0.6, 0.3), strict=True):
            x += a * np.cos(2 * np.pi * k * f0 * t)
            x += 0.25 * a * (np.cos(2 * np.pi * (k * f0 - fr) * t)
                             + np.cos(2 * np.pi * (k * f0 + fr) * t))
        x += 0.01 * rng.standard_normal(t.size)
        s = amplitude_spectrum(x, fs, nfft=4 * t.size)  # zero padded: peaks within 0.3 %
        fam = harmonic_family(s, f0, n_harmonics=3, tol=1.0, sidebands=fr)
        assert [(h.order, h.sideband) for h in fam.lines] == [
            (k, m) for k in (1, 2, 3) for m in (-1, 0, 1)]
        assert_allclose(fam.amplitudes, [1.0, 0.6, 0.3], rtol=5e-3)
        assert_allclose([h.peak.amplitude for h in fam.sidebands],
                        0.25 * np.repeat([1.0, 0.6, 0.3], 2), rtol=5e-3)
        assert_allclose([h.peak.freq for h in fam.lines], [h.target for h in fam.lines],
                        atol=0.05)
        assert np.all(fam.snr > 100)
        assert_allclose(fam.total_amplitude, 1.9, rtol=5e-3)
        assert fam.harmonics[0].snr_db == pytest.approx(20 * np.log10(fam.harmonics[0].snr))

    def test_noise_only_gives_snr_near_one(self, rng):
        s = envelope_spectrum(rng.standard_normal(100_000), FS)
        fam = harmonic_family(s, 37.0, n_harmonics=4, tol=0.5)
        assert np.all(fam.snr < 6)  # the max of a few Rayleigh bins over their median

    def test_targets_beyond_the_spectrum_are_left_out(self):
        s = amplitude_spectrum(np.ones(1000), FS)
        fam = harmonic_family(s, 180.0, n_harmonics=4, tol=2.0)
        assert [h.order for h in fam.harmonics] == [1, 2]  # 540 and 720 Hz > 500 Hz

    def test_to_dict_is_json_safe(self):
        import json

        s = amplitude_spectrum(np.cos(2 * np.pi * 50 * np.arange(1000) / FS), FS)
        d = harmonic_family(s, 50.0, n_harmonics=2, tol=2.0).to_dict()
        assert json.loads(json.dumps(d, allow_nan=False)) == d  # no NaN, numpy or tuple
        assert [line["order"] for line in d["lines"]] == [1, 2]
        assert d["lines"][0]["peak"]["amplitude"] == pytest.approx(1.0, rel=1e-6)
        assert d["lines"][0]["snr"] > 1e6 > d["lines"][1]["snr"]  # the line, then no line

    def test_to_dict_of_a_silent_channel_is_strict_json(self):
        import json

        # a zero floor: NaN snr where there is no line, inf where there is one
        fam = harmonic_family(amplitude_spectrum(np.zeros(4096), 10_000.0), 100.0, tol=2.0)
        amp = np.zeros(200)
        amp[50] = 0.5
        line, = harmonic_family(spectrum_of(amp), 50.0, n_harmonics=1, tol=2.0).lines
        assert np.isnan(fam.lines[0].snr) and line.snr == float("inf")
        for d in (fam.to_dict(), line.to_dict()):
            assert json.loads(json.dumps(d, allow_nan=False)) == d
        assert [ln["snr"] for ln in fam.to_dict()["lines"]] == [None] * len(fam.lines)
        assert line.to_dict()["snr"] is None and line.to_dict()["floor"] == 0.0
        # finite values are written exactly, not rounded
        assert fam.to_dict()["lines"][0]["peak"]["freq"] == fam.lines[0].peak.freq

    @pytest.mark.parametrize(("kwargs", "match"), [
        ({"f0": 0.0, "tol": 1.0}, r"'f0'.*positive"),
        ({"f0": 10.0, "tol": 0.0}, r"'tol'.*positive"),
        ({"f0": 10.0, "tol": 1.0, "n_harmonics": 0}, r"'n_harmonics'.*>= 1"),
        ({"f0": 10.0, "tol": 1.0, "sidebands": -2.0}, r"'sidebands'.*positive"),
    ])
    def test_bad_options(self, kwargs, match):
        s = amplitude_spectrum(np.ones(1000), FS)
        with pytest.raises(InvalidParameterError, match=match):
            harmonic_family(s, **kwargs)

    def test_not_a_spectrum(self):
        with pytest.raises(InvalidParameterError, match="'spectrum'.*Spectrum objects"):
            harmonic_family(np.ones(10), 1.0, tol=1.0)


def test_peak_near_outside_the_spectrum():
    s = amplitude_spectrum(np.ones(1000), FS)
    with pytest.raises(InvalidParameterError, match=r"'freq'.*\[0, 500\] Hz"):
        s.peak_near(900.0, 1.0)
    with pytest.raises(InvalidParameterError, match="'tol'"):
        s.peak_near(100.0, -1.0)
