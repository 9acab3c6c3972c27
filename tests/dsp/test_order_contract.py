"""Order spectra, band envelopes and their result objects against independent computations."""

import json
import math
import re

import numpy as np
import pytest
from matplotlib.figure import Figure
from scipy import signal as sps

from cmtool import InvalidParameterError
from cmtool.dsp import (
    BandEnvelope,
    OrderSpectrum,
    Spectrum,
    band_envelope,
    envelope,
    envelope_order_spectrum,
    order_spectrum,
)

FS = 1000.0


def exact_phase(n, spc, q=1):
    """A constant-rate phase whose angular grid of ``q * spc`` per cycle is the time grid.

    The angular resampling then returns the input samples themselves (``q`` times finer
    than ``spc``), so an order spectrum is a plain FFT of the signal, computed here with
    numpy alone.
    """
    return np.arange(n) / (q * spc)


def welch_amplitude(x, nperseg, noverlap, window, nfft, keep, detrend=False):
    """RMS average over segments of ``|rfft(w x)| * 2 / sum(w)`` (DC and Nyquist once)."""
    step = nperseg - noverlap
    amps = []
    for start in range(0, x.shape[-1] - nperseg + 1, step):
        seg = x[..., start:start + nperseg]
        if detrend:
            seg = seg - seg.mean(axis=-1, keepdims=True)
        amp = np.abs(np.fft.rfft(seg * window, nfft)) * 2.0 / window.sum()
        amp[..., 0] /= 2
        if nfft % 2 == 0:
            amp[..., nfft // 2] /= 2
        amps.append(amp[..., :keep])
    return np.sqrt(np.mean(np.square(amps), axis=0)), len(amps)


def is_5_smooth(n):
    for p in (2, 3, 5):
        while n % p == 0:
            n //= p
    return n == 1


# order spectrum against a plain FFT ------------------------------------------------------

def test_single_segment_order_spectrum_is_the_windowed_fft_of_the_samples(rng):
    spc, n = 8, 400  # 400 = 2^4 5^2 is a fast length: nfft = n
    x = rng.standard_normal(n)
    s = order_spectrum(x, FS, exact_phase(n, spc), samples_per_cycle=spc)
    ref, count = welch_amplitude(x, n, 0, sps.get_window("hann", n), n, n // 2 + 1)
    assert (s.nfft, s.n_averages, count) == (n, 1, 1)
    np.testing.assert_allclose(s.orders, np.arange(n // 2 + 1) * spc / n, rtol=1e-12)
    np.testing.assert_allclose(s.amplitude, ref, rtol=1e-9, atol=1e-12)
    assert s.n_cycles == pytest.approx(n / spc)
    assert s.mean_rate_hz == pytest.approx(FS / spc)


def test_welch_segments_step_by_the_overlap_and_average_the_power(rng):
    # 71 samples, segments of 16 with 8 overlapping: starts 0, 8, ..., 48 (the 8th would
    # need sample 71)
    spc, n = 8, 71
    x = rng.standard_normal((2, n))
    s = order_spectrum(x, FS, exact_phase(n, spc), samples_per_cycle=spc,
                       cycles_per_segment=2, overlap=0.5, window="boxcar", nfft=16)
    ref, count = welch_amplitude(x, 16, 8, np.ones(16), 16, 9)
    assert s.n_averages == count == 7
    assert s.n_cycles == 2.0
    np.testing.assert_allclose(s.amplitude, ref, rtol=1e-9, atol=1e-12)


def test_zero_overlap_gives_disjoint_segments(rng):
    spc, n = 8, 64
    x = rng.standard_normal(n)
    s = order_spectrum(x, FS, exact_phase(n, spc), samples_per_cycle=spc,
                       cycles_per_segment=2, overlap=0.0, window="boxcar")
    ref, count = welch_amplitude(x, 16, 0, np.ones(16), 16, 9)
    assert s.n_averages == count == 4
    np.testing.assert_allclose(s.amplitude, ref, rtol=1e-9, atol=1e-12)


def test_one_cycle_segments_and_two_samples_per_cycle_are_allowed(rng):
    n = 40
    x = rng.standard_normal(n)
    s = order_spectrum(x, FS, exact_phase(n, 2), samples_per_cycle=2, cycles_per_segment=1,
                       overlap=0.0, window="boxcar")
    ref, count = welch_amplitude(x, 2, 0, np.ones(2), 2, 2)
    assert s.n_averages == count == 20
    np.testing.assert_allclose(s.amplitude, ref, rtol=1e-9, atol=1e-12)


def test_detrend_removes_each_segments_mean_per_channel(rng):
    spc, n = 8, 64
    t = np.arange(n)
    x = np.stack([3.0 + 0.1 * t, -2.0 + rng.standard_normal(n)])  # a ramp: segment means differ
    s = order_spectrum(x, FS, exact_phase(n, spc), samples_per_cycle=spc,
                       cycles_per_segment=2, overlap=0.5, window="boxcar", detrend=True)
    ref, _ = welch_amplitude(x, 16, 8, np.ones(16), 16, 9, detrend=True)
    np.testing.assert_allclose(s.amplitude, ref, rtol=1e-9, atol=1e-12)
    assert s.amplitude[:, 0] == pytest.approx([0.0, 0.0], abs=1e-12)


def test_by_default_the_mean_stays_in_the_order_spectrum():
    spc, n = 8, 400
    s = order_spectrum(np.full(n, 2.5), FS, exact_phase(n, spc), samples_per_cycle=spc)
    assert s.amplitude[0] == pytest.approx(2.5, rel=1e-12)  # DC shows the mean


def test_finer_grid_takes_the_named_window_at_the_fine_length(rng):
    # half a cycle of the tracked phase per sample at 8 per cycle: q = 2, the fine grid is
    # the time grid; the spectrum keeps orders up to 4
    spc, q, n = 8, 2, 400
    x = rng.standard_normal(n)
    s = order_spectrum(x, FS, exact_phase(n, spc, q), samples_per_cycle=spc)
    assert s.nfft == n // q
    ref, _ = welch_amplitude(x, n, 0, sps.get_window("hann", n), n, n // (2 * q) + 1)
    np.testing.assert_allclose(s.amplitude, ref, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(s.orders[-1], spc / 2)


def test_array_window_is_interpolated_periodically_on_the_fine_grid(rng):
    spc, q, n = 8, 2, 400
    x = rng.standard_normal(n)
    coarse = rng.uniform(0.5, 1.5, n // q)
    # fine sample j lies between coarse samples j // q and j // q + 1 (the last wraps
    # to the first: a periodic window)
    j = np.arange(n)
    frac = (j % q) / q
    fine = (1 - frac) * coarse[j // q] + frac * coarse[(j // q + 1) % coarse.size]
    s = order_spectrum(x, FS, exact_phase(n, spc, q), samples_per_cycle=spc, window=coarse)
    ref, _ = welch_amplitude(x, n, 0, fine, n, n // (2 * q) + 1)
    np.testing.assert_allclose(s.amplitude, ref, rtol=1e-9, atol=1e-12)


def test_array_window_on_the_coarse_grid_is_used_as_given(rng):
    spc, n = 8, 400
    x = rng.standard_normal(n)
    w = rng.uniform(0.5, 1.5, n)
    s = order_spectrum(x, FS, exact_phase(n, spc), samples_per_cycle=spc, window=w)
    ref, _ = welch_amplitude(x, n, 0, w, n, n // 2 + 1)
    np.testing.assert_allclose(s.amplitude, ref, rtol=1e-9, atol=1e-12)


def test_array_window_of_the_wrong_length_is_refused():
    spc, q, n = 8, 2, 400
    with pytest.raises(InvalidParameterError, match="'window'.*length 200"):
        order_spectrum(np.ones(n), FS, exact_phase(n, spc, q), samples_per_cycle=spc,
                       window=np.ones(n))


@pytest.mark.parametrize("spc, q, cycles, expected", [(7, 1, 1, 8), (7, 2, 1, 8), (16, 1, 7, 120)])
def test_default_nfft_is_the_smallest_fast_real_length(spc, q, cycles, expected):
    nperseg = spc * cycles
    n = 4 * nperseg * q
    s = order_spectrum(np.ones(n), FS, exact_phase(n, spc, q), samples_per_cycle=spc,
                       cycles_per_segment=cycles)
    smallest = next(k for k in range(nperseg, 10 * nperseg) if is_5_smooth(k * q))
    assert s.nfft == smallest == expected


def test_given_nfft_zero_pads_each_segment(rng):
    spc, n = 8, 64
    x = rng.standard_normal(n)
    s = order_spectrum(x, FS, exact_phase(n, spc), samples_per_cycle=spc, nfft=100,
                       window="boxcar")
    ref, _ = welch_amplitude(x, n, 0, np.ones(n), 100, 51)
    assert s.nfft == 100 and s.df == pytest.approx(spc / 100)
    np.testing.assert_allclose(s.amplitude, ref, rtol=1e-9, atol=1e-12)


def test_linear_interpolation_also_passes_the_samples_through(rng):
    spc, n = 8, 400
    x = rng.standard_normal(n)
    a = order_spectrum(x, FS, exact_phase(n, spc), samples_per_cycle=spc, spline_order=1)
    b = order_spectrum(x, FS, exact_phase(n, spc), samples_per_cycle=spc)
    np.testing.assert_allclose(a.amplitude, b.amplitude, rtol=1e-9, atol=1e-12)


def test_order_spectrum_defaults():
    t = np.arange(20_000) / 5000.0
    phase = 20.0 * t
    s = order_spectrum(np.cos(2 * np.pi * 3 * phase), 5000.0, phase)
    assert s.samples_per_cycle == 256 and s.kind == "amplitude" and s.n_averages == 1


def test_callable_phase_is_evaluated_at_the_sample_times():
    fs = 5000.0
    t = np.arange(20_000) / fs
    x = np.cos(2 * np.pi * 3 * (20.0 * t + 2.0 * t**2))
    a = order_spectrum(x, fs, 20.0 * t + 2.0 * t**2, samples_per_cycle=16)
    b = order_spectrum(x, fs, lambda tt: 20.0 * tt + 2.0 * tt**2, samples_per_cycle=16)
    np.testing.assert_allclose(b.amplitude, a.amplitude, rtol=0, atol=1e-12)


def test_reversing_phase_error_gives_the_time():
    fs = 1000.0
    t = np.arange(4000) / fs
    phase = np.where(t < 2.0, 10 * t, 40.0 - 10 * t)
    with pytest.raises(InvalidParameterError, match=r"reverses at t = 2 s"):
        order_spectrum(np.cos(t), fs, phase, samples_per_cycle=8)
    env = band_envelope(np.cos(2 * np.pi * 200 * t), fs, (100.0, 300.0))
    tenv = env.times()
    with pytest.raises(InvalidParameterError, match=r"reverses at t = 2 s"):
        env.order_spectrum(np.where(tenv < 2.0, 10 * tenv, 40.0 - 10 * tenv))


@pytest.mark.parametrize("n, match", [(1, "'x'.*at least 2 samples"), (2, "at least 4 samples"),
                                      (3, "at least 4 samples")])
def test_short_signals_are_refused_naming_the_limit(n, match):
    with pytest.raises(InvalidParameterError, match=match):
        order_spectrum(np.ones(n), FS, np.arange(n) / 8.0, samples_per_cycle=8)


# option checks ---------------------------------------------------------------------------

@pytest.mark.parametrize("overlap, got", [("half", "'half'"), (1.0, "1.0"), (-0.25, "-0.25"),
                                          ("0.5", "'0.5'"),  # was read as 0.5
                                          (False, "False")])  # was read as 0
def test_overlap_outside_zero_to_one_is_refused(overlap, got):
    n = 64
    msg = (r"'overlap' parameter. Allowed values are fractions in \[0, 1\), but got "
           + got + " instead")
    with pytest.raises(InvalidParameterError, match=msg):
        order_spectrum(np.ones(n), FS, exact_phase(n, 8), samples_per_cycle=8,
                       cycles_per_segment=2, overlap=overlap)


def test_cycles_per_segment_up_to_the_whole_cycles_tracked(rng):
    spc, n = 8, 4 * 8 + 3  # 4 whole cycles and a bit
    x = rng.standard_normal(n)
    s = order_spectrum(x, FS, exact_phase(n, spc), samples_per_cycle=spc, cycles_per_segment=4)
    assert s.n_averages == 1 and s.n_cycles == 4.0
    whole = order_spectrum(x[:32], FS, exact_phase(32, spc), samples_per_cycle=spc,
                           cycles_per_segment=4)  # exactly 4 cycles: one segment of all
    assert whole.n_averages == 1 and whole.nfft == 32
    msg = (r"'cycles_per_segment' parameter. Allowed values are integers up to 4 \(the whole "
           r"cycles tracked\), but got 5 instead")
    with pytest.raises(InvalidParameterError, match=msg):
        order_spectrum(x, FS, exact_phase(n, spc), samples_per_cycle=spc, cycles_per_segment=5)


# result object -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def welch():
    rng = np.random.default_rng(7)
    n = 256
    x = rng.standard_normal((2, n))
    return order_spectrum(x, FS, exact_phase(n, 8), samples_per_cycle=8, cycles_per_segment=4,
                          nfft=40)


def test_select_and_band_keep_every_order_attribute(welch):
    assert welch.n_averages == 15
    for part in (welch.select(1), welch.band(1.0, 3.0)):
        assert isinstance(part, OrderSpectrum)
        assert (part.kind, part.fs, part.nfft, part.n_averages) == ("amplitude", 8.0, 40, 15)
        assert (part.mean_rate_hz, part.n_cycles) == (welch.mean_rate_hz, 4.0)
    np.testing.assert_array_equal(welch.select(1).amplitude, welch.amplitude[1])


def test_to_dict_names_orders_and_carries_the_tracking_values(welch):
    d = json.loads(json.dumps(welch.to_dict()))
    assert d["samples_per_cycle"] == 8.0
    assert d["mean_rate_hz"] == pytest.approx(FS / 8)
    assert d["n_cycles"] == 4.0
    assert (d["nfft"], d["n_averages"], d["kind"]) == (40, 15, "amplitude")
    np.testing.assert_allclose(d["orders"], welch.orders)


def test_plot_draws_on_the_given_axes_with_order_labels(welch):
    ax = Figure().subplots()
    assert welch.plot(ax, fmax=2.0) is ax
    assert ax.get_xlabel() == "order [cycles per cycle of the tracked phase]"
    plain = Figure().subplots()
    Spectrum.plot(welch, plain)  # the same spectrum drawn in Hz
    assert ax.get_title() == "order " + plain.get_title()
    assert ax.get_xlim()[1] <= 2.0 + 1e-9  # fmax passed on


# band envelope -------------------------------------------------------------------------------

def envelope_error(x, fs, band, squared=True):
    """Largest difference of band_envelope and envelope(), relative to the envelope's peak."""
    env = band_envelope(x, fs, band, squared=squared)
    full = envelope(x, fs, band=band, squared=squared)
    t = np.arange(x.shape[-1]) / fs
    inner = slice(env.values.shape[-1] // 8, -env.values.shape[-1] // 8)
    err = np.abs(env.values[..., inner] - np.interp(env.times()[inner], t, full))
    return err.max() / full.max()


@pytest.mark.parametrize("n", [10_000, 10_007, 7_007])  # fast, prime, 7 * 7 * 11 * 13 samples
@pytest.mark.parametrize("band", [(None, 150.0), (300.0, None), (150.0, 300.0)])
def test_band_envelope_matches_envelope_on_low_high_and_band_passes(n, band):
    fs = 1000.0
    t = np.arange(n) / fs
    x = 1.5 + np.cos(2 * np.pi * 40 * t) + (1 + 0.5 * np.cos(2 * np.pi * 7 * t)) * (
        np.cos(2 * np.pi * 220 * t) + 0.8 * np.cos(2 * np.pi * 420 * t))
    assert envelope_error(x, fs, band) < 1.5e-2  # bins below -60 dB left out
    assert envelope_error(x, fs, band, squared=False) < 1.5e-2


def test_band_envelope_keeps_the_dc_of_a_low_pass_once():
    fs, n = 1000.0, 4000
    env = band_envelope(np.full(n, 2.0), fs, (None, 100.0))
    np.testing.assert_allclose(env.values, 4.0, rtol=1e-9)
    env = band_envelope(np.full(n, 2.0), fs, (None, 100.0), squared=False)
    np.testing.assert_allclose(env.values, 2.0, rtol=1e-9)


def test_band_envelope_keeps_the_nyquist_tone_of_a_high_pass_once():
    fs, n = 1000.0, 4000
    x = 2.0 * np.cos(np.pi * np.arange(n))  # +2, -2, ...: the Nyquist bin alone
    env = band_envelope(x, fs, (400.0, None))
    np.testing.assert_allclose(env.values, 4.0, rtol=1e-9)


def test_band_envelope_times_run_up_to_the_last_input_sample():
    fs = 1000.0
    for n in (1000, 1001, 4096, 7007):
        x = np.cos(2 * np.pi * 200 * np.arange(n) / fs)
        for fmax in (None, 30.0):
            env = band_envelope(x, fs, (150.0, 250.0), fmax=fmax)
            last = (n - 1) / fs
            assert env.times()[-1] <= last * (1 + 1e-12)
            assert env.times()[-1] + 1 / env.fs > last
            assert env.band == (150.0, 250.0)


def test_fmax_above_what_the_band_holds_changes_nothing():
    fs, n = 1000.0, 4000
    x = np.cos(2 * np.pi * 200 * np.arange(n) / fs)
    full = band_envelope(x, fs, (150.0, 250.0))
    same = band_envelope(x, fs, (150.0, 250.0), fmax=full.fs / 2)
    assert same.fs == full.fs
    np.testing.assert_array_equal(same.values, full.values)


def test_fmax_sets_the_rate_to_about_twice_fmax_and_keeps_what_lies_below():
    fs, n = 1000.0, 4000
    t = np.arange(n) / fs
    # squared envelope of (1 + 0.5 cos 2 pi 20 t) cos 2 pi 200 t: 1.125 + cos(20 Hz)
    # + 0.125 cos(40 Hz)
    x = (1 + 0.5 * np.cos(2 * np.pi * 20 * t)) * np.cos(2 * np.pi * 200 * t)
    full = band_envelope(x, fs, (100.0, 300.0))
    for fmax in (0.4 * full.fs, 30.0):
        low = band_envelope(x, fs, (100.0, 300.0), fmax=fmax)
        assert 2 * fmax <= low.fs < 2.5 * fmax
        tl = low.times()
        ref = 1.125 + np.cos(2 * np.pi * 20 * tl) + (0.125 * np.cos(2 * np.pi * 40 * tl)
                                                    if fmax > 40 else 0.0)
        inner = slice(tl.size // 8, -tl.size // 8)
        np.testing.assert_allclose(low.values[inner], ref[inner], atol=5e-3)


def test_band_envelope_order_of_the_butterworth():
    fs, n = 1000.0, 4000
    x = np.cos(2 * np.pi * 200 * np.arange(n) / fs)
    with pytest.raises(InvalidParameterError,
                       match=r"'order' parameter. Allowed values are integers >= 1"):
        band_envelope(x, fs, (150.0, 250.0), order=0)
    one = band_envelope(x, fs, (150.0, 250.0), order=1)
    ref = envelope(x, fs, band=(150.0, 250.0), order=1, squared=True)
    assert one.values[one.values.size // 2] == pytest.approx(ref[n // 2], rel=1e-3)


@pytest.mark.parametrize("n, match", [(1, "at least 2 samples")])
def test_band_envelope_refuses_a_single_sample(n, match):
    with pytest.raises(InvalidParameterError, match=match):
        band_envelope(np.ones(n), FS, (100.0, 200.0))


def test_band_envelope_of_two_samples_is_a_valid_envelope():
    env = band_envelope(np.array([1.0, -1.0]), FS, (400.0, None))
    assert env.values.shape[-1] >= 1 and np.all(np.isfinite(env.values))


def test_band_envelope_of_long_doubles_is_order_tracked_in_float64():
    # its values are long doubles, which the spline prefilter of order_spectrum refused
    # with "RuntimeError: array type dtype('float128') not supported"
    x = np.random.default_rng(3).standard_normal(4096)
    wide = band_envelope(x.astype(np.longdouble), FS, (100.0, 200.0))
    phase = 20.0 * wide.times()
    got = wide.order_spectrum(phase)
    as_double = BandEnvelope(wide.values.astype(np.float64), wide.fs, wide.band, True)
    assert np.array_equal(got.amplitude, as_double.order_spectrum(phase).amplitude)
    assert envelope_order_spectrum(x.astype(np.longdouble), FS, 20.0 * np.arange(4096) / FS,
                                   band=(100.0, 200.0)).amplitude.shape[-1] > 1


def test_a_band_envelope_built_by_hand_is_checked_and_frozen():
    env = BandEnvelope([1.0, 2.0, 4.0, 3.0, 1.0], 100.0, (10.0, 20.0), True)
    assert env.values.dtype == np.float64 and not env.values.flags.writeable
    assert env.times().tolist() == [0.0, 0.01, 0.02, 0.03, 0.04]
    given = np.arange(8.0)
    env = BandEnvelope(given, 100.0, (10.0, 20.0), True)
    given[0] = 99.0  # a copy: the caller's array does not reach into the result
    assert env.values[0] == 0.0 and not env.values.flags.writeable
    with pytest.raises(InvalidParameterError, match="'values'.*finite"):
        BandEnvelope(np.array([1.0, np.nan, 2.0, 3.0]), 100.0, (10.0, 20.0), True)
    with pytest.raises(InvalidParameterError, match="'fs'"):
        BandEnvelope(np.ones(8), 0.0, (10.0, 20.0), True)
    with pytest.raises(InvalidParameterError, match="'squared'"):
        BandEnvelope(np.ones(8), 100.0, (10.0, 20.0), "yes")


# envelope order spectrum -----------------------------------------------------------------------

@pytest.fixture(scope="module")
def modulated():
    fs = 4000.0
    t = np.arange(16_000) / fs
    phase = 10.0 * t + 0.5 * t**2  # 10 -> 14 cycles/s

    def phase_of(tt):
        return 10.0 * tt + 0.5 * tt**2

    x = (1.0 + 0.5 * np.cos(2 * np.pi * phase)) * np.cos(2 * np.pi * 800 * t)
    return x, fs, phase, phase_of


def test_envelope_order_spectrum_defaults(modulated):
    x, fs, phase, _ = modulated
    s = envelope_order_spectrum(x, fs, phase, band=(600.0, 1000.0))
    assert s.kind == "squared_envelope" and s.samples_per_cycle == 64
    assert s.amplitude[0] < 1e-3 * s.peak_near(1.0, 0.1).amplitude  # mean removed
    env = band_envelope(x, fs, (600.0, 1000.0), order=4)
    ref = env.order_spectrum(np.interp(env.times(), np.arange(x.size) / fs, phase))
    np.testing.assert_array_equal(s.amplitude, ref.amplitude)
    assert ref.samples_per_cycle == 64 and ref.kind == "squared_envelope"
    assert ref.amplitude[0] < 1e-3 * ref.peak_near(1.0, 0.1).amplitude


def test_envelope_kind_follows_squared(modulated):
    x, fs, phase, _ = modulated
    s = envelope_order_spectrum(x, fs, phase, band=(600.0, 1000.0), squared=False)
    assert s.kind == "envelope"
    assert s.peak_near(1.0, 0.1).amplitude == pytest.approx(0.5, rel=0.05)


def test_envelope_order_spectrum_passes_every_option_on(modulated):
    x, fs, phase, phase_of = modulated
    band = (600.0, 1000.0)
    env = band_envelope(np.stack([x, x]).T, fs, band, squared=False, fmax=100.0, order=2,
                        axis=0)
    opts = dict(samples_per_cycle=16, window="boxcar", nfft=200, cycles_per_segment=5,
                overlap=0.25, detrend=False, spline_order=1)
    ref = env.order_spectrum(phase_of, **opts)
    s = envelope_order_spectrum(np.stack([x, x]).T, fs, phase_of, band=band, squared=False,
                                fmax=100.0, order=2, axis=0, **opts)
    np.testing.assert_array_equal(s.amplitude, ref.amplitude)
    assert (s.samples_per_cycle, s.nfft, s.n_cycles) == (16, 200, 5.0)
    other = env.order_spectrum(phase_of, **{**opts, "spline_order": 3})
    assert np.abs(other.amplitude - ref.amplitude).max() > 0


def test_callable_fault_phase_is_called_at_the_envelope_times(modulated):
    x, fs, _, phase_of = modulated
    calls = []

    def recorded(tt):
        calls.append(np.array(tt))
        return phase_of(tt)

    envelope_order_spectrum(x, fs, recorded, band=(600.0, 1000.0))
    env = band_envelope(x, fs, (600.0, 1000.0))
    assert len(calls) == 1
    np.testing.assert_array_equal(calls[0], env.times())


def test_envelope_at_the_signal_rate_keeps_every_sample_time():
    # 4 samples, one bin in the low-pass: the envelope grid is the input grid, 4 samples
    fs = 1024.0
    env = band_envelope(np.array([1.0, 0.5, -0.25, 2.0]), fs, (None, 100.0), squared=False)
    assert env.fs == fs
    np.testing.assert_array_equal(env.times(), np.arange(4) / fs)


def test_fmax_is_a_brick_wall_on_the_envelope_spectrum():
    # squared envelope of (1 + a cos 2 pi 30 t + b cos 2 pi 30.25 t) cos 2 pi 250 t on
    # 0.25 Hz bins: fmax = 30.1 Hz keeps the mean, the 0.25 Hz beat and the 30 Hz line
    # (bin 120) and drops the 30.25 Hz line (bin 121) and everything above
    fs, n, a, b = 1000.0, 4000, 0.4, 0.3
    t = np.arange(n) / fs
    x = (1 + a * np.cos(2 * np.pi * 30 * t) + b * np.cos(2 * np.pi * 30.25 * t)) * np.cos(
        2 * np.pi * 250 * t)
    low = band_envelope(x, fs, (50.0, 450.0), fmax=30.1)
    tl = low.times()
    ref = (1 + a**2 / 2 + b**2 / 2 + 2 * a * np.cos(2 * np.pi * 30 * tl)
           + a * b * np.cos(2 * np.pi * 0.25 * tl))
    np.testing.assert_allclose(low.values, ref, atol=1e-2)


@pytest.mark.parametrize("band", [(2.0, 50.0), (0.5, None)])
def test_band_bins_of_a_band_edge_below_one_hertz(band):
    from cmtool.dsp._common import rfft_freqs
    from cmtool.dsp._filters import _gain
    from cmtool.dsp._order import _BAND_FLOOR, _band_bins

    m, fs = 100_000, 1000.0
    gain = _gain(rfft_freqs(m, fs), fs, band, 4)
    keep = np.flatnonzero(gain >= _BAND_FLOOR)
    assert gain[0] < _BAND_FLOOR and rfft_freqs(m, fs)[keep[0]] < 1.0  # the -60 dB edge
    lo, part = _band_bins(m, fs, band, 4)
    assert (lo, lo + part.size) == (keep[0], keep[-1] + 1)


def test_high_pass_of_an_odd_length_doubles_its_top_bin():
    # 2187 = 3^7 samples: an odd FFT length has no Nyquist bin, its top bin (1093) is an
    # ordinary positive frequency; a cosine of amplitude 2 there has squared envelope 4
    fs, n = 1000.0, 2187
    x = 2.0 * np.cos(2 * np.pi * 1093 * np.arange(n) / n)
    env = band_envelope(x, fs, (400.0, None))
    np.testing.assert_allclose(env.values, 4.0, rtol=1e-6)


@pytest.mark.parametrize(("n", "band"), [(2, (100.0, 300.0)), (3, (500.0, None)),
                                         (4, (100.0, 110.0))])
def test_a_band_between_the_bins_of_a_short_signal_is_refused(n, band):
    with pytest.raises(InvalidParameterError,
                       match=r"'band'.*bands holding a frequency bin of the \d+-point spectrum"):
        band_envelope(np.ones(n), 1024.0, band)


def test_the_refusal_of_a_band_between_bins_names_the_bin_spacing_and_the_band():
    with pytest.raises(InvalidParameterError, match=re.escape(
            "bands holding a frequency bin of the 2-point spectrum (bins 512 Hz apart), "
            "but got (100.0, 300.0) instead.")):
        band_envelope(np.ones(2), 1024.0, (100.0, 300.0))


@pytest.mark.parametrize("q", [7, 21, 22])
def test_a_fine_grid_with_a_prime_factor_above_5_does_not_hang(q):
    # q = fs / (samples_per_cycle * rate): no nfft makes nfft * q a fast (5-smooth) length
    import signal

    def hung(signum, frame):
        raise AssertionError("order_spectrum hung looking for a fast FFT length")

    spc, n = 16, 4096
    old = signal.signal(signal.SIGALRM, hung)
    signal.alarm(60)
    try:
        x = np.random.default_rng(0).standard_normal(n)
        s = order_spectrum(x, FS, np.arange(n) / (spc * q), samples_per_cycle=spc)
        e = envelope_order_spectrum(x, FS, np.arange(n) / (spc * q), band=(100.0, 300.0),
                                    samples_per_cycle=spc)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    assert s.nfft >= n // q and s.n_cycles == pytest.approx(s.nfft / spc, rel=0.1)
    assert np.all(np.isfinite(s.amplitude)) and np.all(np.isfinite(e.amplitude))


@pytest.mark.parametrize(("n", "band", "got"), [
    (3, (3000.0, 4000.0), "'an array of 3 samples'"),  # once "a signal of 2 samples"
    (8, (2400.0, 2600.0), "'a signal of 8 samples, whose envelope at 2500 Hz holds 2'"),
])
def test_envelope_order_spectrum_names_the_length_of_its_input(n, band, got):
    allowed = ("arrays with at least 4 samples" if n < 4 else
               "signals long enough for 4 samples of the band envelope")
    with pytest.raises(InvalidParameterError, match=re.escape(
            f"'x' parameter. Allowed values are {allowed}, but got {got} instead.") + "$"):
        envelope_order_spectrum(np.ones(n), 1e4, 0.3 * np.arange(n), band=band,
                                samples_per_cycle=4)


def test_a_band_envelope_has_a_strict_json_dict_as_every_result():
    # docs/dsp.md: "Every result's to_dict() is strict JSON"; BandEnvelope had none
    env = band_envelope(np.random.default_rng(4).standard_normal(512), FS, (100.0, None))
    d = json.loads(json.dumps(env.to_dict(), allow_nan=False))
    assert d == {"fs": env.fs, "band": [100.0, None], "squared": True,
                 "values": env.values.tolist()}


@pytest.mark.parametrize("name", ["mean_rate_hz", "n_cycles"])
@pytest.mark.parametrize("value", ["5", None, 1j, True])
def test_an_order_spectrum_built_by_hand_refuses_a_rate_or_count_of_no_real_number(name, value):
    # '5' and None failed only in repr() (format code 'g'), a complex rate was kept
    kw = {"mean_rate_hz": 10.0, "n_cycles": 3.0, name: value}
    with pytest.raises(InvalidParameterError, match=rf"'{name}'.*real numbers"):
        OrderSpectrum([0.0, 1.0], [1.0, 2.0], "amplitude", 4.0, 2, 1, **kw)


def test_an_order_spectrum_keeps_its_nan_rate_and_numpy_numbers_as_floats():
    s = OrderSpectrum([0.0, 1.0], [1.0, 2.0], "amplitude", 4.0, 2, 1, np.float32(2.5))
    assert type(s.mean_rate_hz) is float and s.mean_rate_hz == 2.5
    assert math.isnan(s.n_cycles) and "mean_rate_hz=2.5" in repr(s)


@pytest.mark.parametrize("band", ["ab", (np.nan, 2.0), (None, None), (3.0, 2.0), (1.0,),
                                  (True, 2.0), ("1", 2.0), ((1.0, 2.0), 3.0)])
def test_a_band_envelope_built_by_hand_refuses_a_band_of_no_frequencies(band):
    # 'ab' was kept as the band, a NaN edge made to_dict() no JSON
    with pytest.raises(InvalidParameterError, match=r"'band'.*pairs \(low, high\) of positive"):
        BandEnvelope(np.ones(10), 100.0, band, True)


def test_a_band_envelope_keeps_a_band_above_its_own_nyquist_frequency():
    env = BandEnvelope(np.ones(10), 100.0, [3000, None], True)  # the signal's Hz, not fs/2
    assert env.band == (3000.0, None)
    assert json.loads(json.dumps(env.to_dict(), allow_nan=False))["band"] == [3000.0, None]
