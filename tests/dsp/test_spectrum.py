"""Spectra: amplitude scaling, AM envelope line within one bin, Welch streaming."""

import h5py
import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool.dsp import amplitude_spectrum, envelope_spectrum, envelope_spectrum_welch
from cmtool.exceptions import InvalidParameterError

FS = 10_000.0


def am(n, m=0.4, fm=37.0, fc=3000.0, phase=0.0):
    t = np.arange(n) / FS
    return (1 + m * np.cos(2 * np.pi * fm * t + phase)) * np.cos(2 * np.pi * fc * t)


# Cosine-sum windows are exactly orthogonal across bins >= their length; the Kaiser window
# leaks 1e-5 of the tone into the DC bin through its sidelobes.
@pytest.mark.parametrize(("window", "rtol"), [("hann", 1e-12), ("boxcar", 1e-12),
                                              ("flattop", 1e-12), (("kaiser", 8.0), 1e-4)])
def test_on_bin_sinusoid_shows_its_amplitude_and_dc_its_mean(window, rtol):
    n = 2000
    t = np.arange(n) / FS
    x = 0.7 + 2.5 * np.cos(2 * np.pi * 250.0 * t + 1.0)  # bin 50
    s = amplitude_spectrum(x, FS, window=window)
    assert s.df == 5.0 and s.kind == "amplitude" and s.nfft == n
    assert_allclose(s.amplitude[50], 2.5, rtol=rtol)
    assert_allclose(s.amplitude[0], 0.7, rtol=rtol)


def test_zero_padding_keeps_the_scaling():
    n = 1000
    x = 2.0 * np.cos(2 * np.pi * 123.4 * np.arange(n) / FS)
    s = amplitude_spectrum(x, FS, nfft=16 * n)
    assert s.nfft == 16 * n and s.df == FS / (16 * n)
    p = s.peak_near(123.4, 20.0)
    assert_allclose(p.amplitude, 2.0, rtol=2e-3)
    assert abs(p.freq - 123.4) < 0.1 * s.df


@pytest.mark.parametrize("squared", [False, True])
@pytest.mark.parametrize("fm", [37.0, 37.3])  # on a bin / between bins (df = 0.5 Hz)
def test_am_envelope_line_at_modulation_frequency_with_the_right_amplitude(squared, fm):
    s = envelope_spectrum(am(20_000, fm=fm), FS, squared=squared)
    assert s.kind == ("squared_envelope" if squared else "envelope")
    p = s.peak_near(fm, 5.0)
    assert abs(p.freq - fm) <= s.df  # within one bin (in fact within 0.02 bin)
    expected = 0.8 if squared else 0.4  # squared: (1 + m c)^2 = 1 + 2 m c + ...
    # on a bin exact; between bins the Hann log-parabola reads at most 4 % high
    rtol = 1e-9 if fm == 37.0 else 0.04
    assert_allclose(p.amplitude, expected, rtol=rtol)
    if squared:
        assert_allclose(s.peak_near(2 * fm, 5.0).amplitude, 0.4 ** 2 / 2, rtol=rtol)


def test_band_selects_the_modulated_carrier():
    n = 20_000
    x = am(n) + am(n, m=0.9, fm=55.0, fc=1000.0)
    s = envelope_spectrum(x, FS, band=(2500.0, 3500.0), squared=False)
    assert_allclose(s.peak_near(37.0, 1.0).amplitude, 0.4, rtol=1e-3)
    assert s.peak_near(55.0, 1.0).amplitude < 1e-3


def test_multichannel_spectrum(rng):
    x = np.stack([am(4000), 2 * am(4000)])
    s = envelope_spectrum(x, FS)
    assert s.amplitude.shape == (2, 2001)
    assert_allclose(s.select(1).amplitude, 4 * s.select(0).amplitude, rtol=1e-10)
    s_t = envelope_spectrum(x.T, FS, axis=0)
    assert_allclose(s_t.amplitude, s.amplitude, rtol=1e-12)
    with pytest.raises(InvalidParameterError, match="'spectrum'.*1-D spectra"):
        s.peak_near(37.0, 1.0)


class CountingView:
    """A lazily sliceable 1-D object that records the largest slice it served."""

    def __init__(self, data):
        self.data = data
        self.shape = data.shape
        self.largest = 0

    def __len__(self):
        return self.shape[0]

    def __getitem__(self, item):
        out = self.data[item]
        self.largest = max(self.largest, out.size)
        return out


class TestWelch:
    def test_line_amplitude_and_number_of_averages(self):
        x = am(200_000)
        s = envelope_spectrum_welch(x, FS, nperseg=10_000, band=(2500.0, 3500.0))
        assert s.n_averages == 39 and s.nfft == 10_000
        assert_allclose(s.peak_near(37.0, 1.0).amplitude, 0.8, rtol=1e-3)

    def test_reads_one_padded_segment_at_a_time(self, rng):
        x = am(300_000) + 0.1 * rng.standard_normal(300_000)
        view = CountingView(x)
        s = envelope_spectrum_welch(view, FS, nperseg=4096, band=(2500.0, 3500.0))
        assert view.largest == 4096 + 2 * 1024  # nperseg + 2 pad, whatever the length
        ref = envelope_spectrum_welch(x, FS, nperseg=4096, band=(2500.0, 3500.0))
        assert_allclose(s.amplitude, ref.amplitude, rtol=0, atol=0)

    def test_small_segments_are_transformed_in_batches_with_the_same_result(
            self, rng, monkeypatch):
        # one transform per segment took 178 s for nperseg=2 on 409,600 samples
        from cmtool.dsp import _envelope, _spectrum

        x = rng.standard_normal(20_000)
        kw = dict(nperseg=64, band=(2500.0, 3500.0))
        calls = []

        def counting(frames, *args):
            calls.append(frames.shape)
            return _envelope._band_and_hilbert(frames, *args)

        monkeypatch.setattr(_spectrum, "_band_and_hilbert", counting)
        s = envelope_spectrum_welch(x, FS, **kw)
        assert s.n_averages == 624 and len(calls) <= 4  # the two end chunks, one batch
        # the segment-by-segment definition, bit for bit
        acc = np.zeros(s.freqs.size)
        win = _spectrum.get_window("hann", 64)
        for start in range(0, x.size - 64 + 1, 32):
            a, b = max(0, start - 16), min(x.size, start + 64 + 16)
            xb, h = _envelope._band_and_hilbert(x[a:b], FS, (2500.0, 3500.0), 4, {})
            seg = _envelope._magnitude(xb[start - a:start - a + 64],
                                       h[start - a:start - a + 64], True)
            seg -= seg.mean()
            acc += _spectrum._amplitude(seg, win, 64) ** 2
        assert np.array_equal(s.amplitude, np.sqrt(acc / 624))

    def test_streams_from_hdf5(self, tmp_path):
        x = am(100_000, phase=0.3)
        path = tmp_path / "long.h5"
        with h5py.File(path, "w") as f:
            f.create_dataset("data", data=x[None, :], chunks=(1, 8192))
        with h5py.File(path, "r") as f:
            ds = f["data"]  # a (1, n) dataset; Row reads ds[0, a:b] on demand

            class Row:
                shape = (ds.shape[1],)

                def __len__(self):
                    return ds.shape[1]

                def __getitem__(self, item):
                    return ds[0, item]

            s = envelope_spectrum_welch(Row(), FS, nperseg=8192, squared=False)
        ref = envelope_spectrum_welch(x, FS, nperseg=8192, squared=False)
        assert_allclose(s.amplitude, ref.amplitude, rtol=1e-12, atol=1e-15)
        assert_allclose(s.peak_near(37.0, 2.0).amplitude, 0.4, rtol=0.04)

    def test_noise_floor_drops_with_averaging(self, rng):
        x = rng.standard_normal(400_000)
        one = envelope_spectrum(x[:8192], FS)
        many = envelope_spectrum_welch(x, FS, nperseg=8192)
        band = slice(50, 450)  # low envelope frequencies, where the noise SES is flat
        spread_one = np.std(one.amplitude[band]) / np.mean(one.amplitude[band])
        spread_many = np.std(many.amplitude[band]) / np.mean(many.amplitude[band])
        assert many.n_averages == 96
        assert spread_many < 0.3 * spread_one  # power averaging: ~1/sqrt(2 * 96) of Rayleigh

    @pytest.mark.parametrize(("kwargs", "match"), [
        ({"nperseg": 20_000}, r"'nperseg'.*\[2, 10000\]"),
        ({"nperseg": 1000, "noverlap": 1000}, r"'noverlap'.*\[0, 999\]"),
        ({"nperseg": 1000, "band": (0.0, 10.0)}, r"'band'"),
        ({"nperseg": 1000, "window": "nope"}, r"'window'.*scipy.signal.get_window"),
        ({"nperseg": 1000, "nfft": 10}, r"'nfft'.*>= 1000"),
    ])
    def test_bad_options(self, kwargs, match):
        with pytest.raises(InvalidParameterError, match=match):
            envelope_spectrum_welch(np.ones(10_000), FS, **kwargs)

    def test_bad_signals(self):
        with pytest.raises(InvalidParameterError, match="'x'.*1-D arrays"):
            envelope_spectrum_welch(np.ones((2, 1000)), FS, nperseg=100)
        data = np.ones(5000)
        data[3000] = np.nan
        with pytest.raises(InvalidParameterError, match="'x'.*NaN or Inf in samples"):
            envelope_spectrum_welch(CountingView(data), FS, nperseg=1000)
        with pytest.raises(InvalidParameterError, match="'x'.*finite"):
            envelope_spectrum_welch(data, FS, nperseg=1000)


@pytest.mark.parametrize(("call", "match"), [
    (lambda x: amplitude_spectrum(x, 0.0), r"'fs'.*positive finite"),
    (lambda x: amplitude_spectrum(x, FS, window="triangle-ish"), r"'window'"),
    (lambda x: amplitude_spectrum(x, FS, window=np.ones(3)), r"'window'.*length 100"),
    (lambda x: envelope_spectrum(x, FS, band=(100.0, 6000.0)), r"'band'.*fs/2 = 5000 Hz"),
    (lambda x: envelope_spectrum(x, FS, nfft=50), r"'nfft'.*>= 100"),
    (lambda x: envelope_spectrum(x, FS, detrend="yes"), r"'detrend'"),
    (lambda x: envelope_spectrum([], FS), r"'x'.*non-empty"),
])
def test_bad_input(call, match):
    with pytest.raises(InvalidParameterError, match=match):
        call(np.ones(100))
