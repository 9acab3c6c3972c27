"""Order tracking: angular resampling, band envelope and (envelope) order spectra."""

import json

import numpy as np
import pytest
from matplotlib.figure import Figure

from cmtool import InvalidParameterError, SpeedProfile, example_bearing, fault_phases
from cmtool.dsp import (
    OrderSpectrum,
    Spectrum,
    angular_resample,
    band_envelope,
    envelope,
    envelope_order_spectrum,
    envelope_spectrum,
    harmonic_family,
    order_spectrum,
)

FS = 5000.0
T = np.arange(20_000) / FS
CHIRP = 20.0 * T + 2.0 * T**2  # 20 -> 36 cycles/s


def test_a_tone_on_a_chirped_phase_is_a_pure_order():
    x = np.cos(2 * np.pi * 5 * CHIRP)
    for spc, tol in ((32, 1e-5), (256, 1e-4)):  # with and without the anti-alias stage
        y, cycles = angular_resample(x, FS, CHIRP, samples_per_cycle=spc)
        np.testing.assert_allclose(np.diff(cycles), 1.0 / spc, rtol=1e-9)
        assert cycles[0] >= CHIRP[0] and cycles[-1] <= CHIRP[-1]
        err = np.abs(y - np.cos(2 * np.pi * 5 * cycles))[3 * spc:-3 * spc]
        assert err.max() < tol, spc


def test_linear_interpolation_is_worse_than_cubic():
    x = np.cos(2 * np.pi * 5 * CHIRP)
    errs = []
    for spline in (1, 3):
        y, c = angular_resample(x, FS, CHIRP, samples_per_cycle=256, spline_order=spline)
        errs.append(np.abs(y - np.cos(2 * np.pi * 5 * c))[1000:-1000].max())
    assert errs[1] < errs[0] / 100


def test_callable_phase_equals_sampled_phase():
    x = np.sin(2 * np.pi * 3 * CHIRP)
    a, ca = angular_resample(x, FS, CHIRP, samples_per_cycle=64)
    b, cb = angular_resample(x, FS, lambda t: 20.0 * t + 2.0 * t**2, samples_per_cycle=64)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(ca, cb)


def test_decreasing_phase_is_tracked_as_its_opposite():
    x = np.cos(2 * np.pi * 4 * CHIRP)
    up, c_up = angular_resample(x, FS, CHIRP, samples_per_cycle=32)
    down, c_down = angular_resample(x, FS, -CHIRP, samples_per_cycle=32)
    np.testing.assert_array_equal(c_up, c_down)
    np.testing.assert_allclose(up, down, atol=1e-12)


def test_multichannel_and_axis():
    x = np.stack([np.cos(2 * np.pi * 3 * CHIRP), np.sin(2 * np.pi * 2 * CHIRP)])
    y, c = angular_resample(x, FS, CHIRP, samples_per_cycle=32)
    yt, _ = angular_resample(x.T, FS, CHIRP, samples_per_cycle=32, axis=0)
    assert y.shape == (2, c.size) and yt.shape == (c.size, 2)
    np.testing.assert_allclose(yt.T, y, atol=1e-12)
    y1, _ = angular_resample(x[1], FS, CHIRP, samples_per_cycle=32)
    np.testing.assert_allclose(y[1], y1, atol=1e-12)


def test_anti_alias_filter_works_in_the_order_domain():
    # order 40 lies above the angular Nyquist (16); unfiltered it would fold to order 8
    x = np.cos(2 * np.pi * 3 * CHIRP) + np.cos(2 * np.pi * 40 * CHIRP)
    s = order_spectrum(x, FS, CHIRP, samples_per_cycle=32)
    assert s.peak_near(3.0, 0.1).amplitude == pytest.approx(1.0, rel=0.05)  # Hann: <= 4 % high
    assert s.band(7.5, 8.5).amplitude.max() < 1e-3


def test_order_spectrum_of_a_run_up_has_sharp_lines_where_the_hz_spectrum_smears():
    x = 0.5 * np.cos(2 * np.pi * 3 * CHIRP)
    s = order_spectrum(x, FS, CHIRP, samples_per_cycle=16)
    assert isinstance(s, OrderSpectrum) and isinstance(s, Spectrum)
    p = s.peak_near(3.0, 0.2)
    assert p.freq == pytest.approx(3.0, abs=0.02 * s.df)
    assert p.amplitude == pytest.approx(0.5, rel=0.05)
    assert s.mean_rate_hz == pytest.approx(28.0, rel=1e-3)
    assert s.n_cycles == pytest.approx(CHIRP[-1] - CHIRP[0], abs=1.0)
    from cmtool.dsp import amplitude_spectrum

    smeared = amplitude_spectrum(x, FS).band(50.0, 120.0).amplitude.max()
    assert smeared < 0.25 * p.amplitude


def run_up(line="bpfo", fs=51_200.0, duration=10.0, resonance=6000.0, tau=4e-4):
    """Noiseless impacts at every whole cycle of a fault phase in a two-spool run-up.

    Counter-rotation, both spools from 40 % to 100 % of speed at different rates (the inner
    spool reaches full speed at 7 s, the outer at 10 s). Each impact rings at ``resonance``;
    the impact times solve phase(t_k) = k exactly (Newton on the closed-form phase).
    """
    bearing = example_bearing()
    profile = SpeedProfile.from_rpm([0.0, 7.0, duration], [400.0, 1000.0, 1000.0],
                                    [-250.0, -531.25, -625.0])
    t = np.arange(round(duration * fs)) / fs

    def phase(tt):
        return fault_phases(bearing, profile, tt, lines=[line]).phases[line]

    phi = phase(t)
    k = np.arange(np.ceil(phi[0]), np.floor(phi[-1]) + 1)
    tk = np.interp(k, phi, t)
    for _ in range(3):
        ph = fault_phases(bearing, profile, tk, lines=[line])
        tk = tk - (ph.phases[line] - k) / ph.frequencies[line]
    last = np.searchsorted(tk, t, side="right") - 1
    since = np.where(last >= 0, t - tk[np.maximum(last, 0)], np.inf)
    x = np.exp(-since / tau) * np.sin(2 * np.pi * resonance * since)
    return x, fs, phase, profile, bearing


@pytest.fixture(scope="module")
def impacts():
    return run_up()


def test_fault_line_lands_at_order_one_within_five_hundredths_of_a_percent(impacts):
    x, fs, phase, _, _ = impacts
    s = envelope_order_spectrum(x, fs, phase, band=(4000.0, 8000.0), nfft=1 << 17)
    for k in (1, 2, 3):
        p = s.peak_near(float(k), 0.1)
        assert abs(p.freq / k - 1.0) < 5e-4, (k, p.freq)
    # the same impacts in the fixed-Hz envelope spectrum are smeared over the run-up
    fixed = envelope_spectrum(x, fs, band=(4000.0, 8000.0))
    mean_hz = s.mean_rate_hz
    peak_hz = fixed.band(0.3 * mean_hz, 1.7 * mean_hz).amplitude.max()
    assert peak_hz < 0.2 * s.peak_near(1.0, 0.1).amplitude


def test_phase_sampled_with_the_signal_gives_the_same_spectrum(impacts):
    x, fs, phase, _, _ = impacts
    t = np.arange(x.size) / fs
    a = envelope_order_spectrum(x, fs, phase, band=(4000.0, 8000.0))
    b = envelope_order_spectrum(x, fs, phase(t), band=(4000.0, 8000.0))
    np.testing.assert_allclose(b.amplitude, a.amplitude, rtol=1e-6, atol=1e-9 * a.amplitude.max())


def test_band_envelope_matches_envelope_and_is_decimated(impacts):
    x, fs, _, _, _ = impacts
    band = (4000.0, 8000.0)
    env = band_envelope(x[:200_000], fs, band)
    assert env.fs < 0.4 * fs and env.squared  # the band's -60 dB skirts: 2.2-9 kHz
    ref = envelope(x[:200_000], fs, band=band, squared=True)
    t = np.arange(200_000) / fs
    inner = slice(env.values.size // 10, -env.values.size // 10)
    np.testing.assert_allclose(env.values[inner], np.interp(env.times()[inner], t, ref),
                               rtol=0, atol=4e-3 * ref.max())  # bins below -60 dB left out
    plain = band_envelope(x[:200_000], fs, band, squared=False)
    assert plain.fs == pytest.approx(2 * env.fs, rel=0.01)
    with pytest.raises(ValueError, match="read-only"):
        env.values[0] = 1.0


def test_one_envelope_serves_every_fault_phase(impacts):
    x, fs, phase, profile, bearing = impacts
    env = band_envelope(np.stack([x, 0.5 * x]), fs, (4000.0, 8000.0))
    bpfo = env.order_spectrum(phase)
    bpfi = env.order_spectrum(lambda t: fault_phases(bearing, profile, t,
                                                     lines=["bpfi"]).phases["bpfi"])
    assert bpfo.amplitude.shape[0] == 2
    one = bpfo.select(0)
    assert isinstance(one, OrderSpectrum) and one.mean_rate_hz == bpfo.mean_rate_hz
    assert bpfo.select(1).peak_near(1.0, 0.1).amplitude == pytest.approx(
        0.25 * one.peak_near(1.0, 0.1).amplitude, rel=1e-9)
    # on the inner-race phase the outer-race impacts are no line at order 1
    assert bpfi.select(0).peak_near(1.0, 0.05).amplitude < 0.2 * one.peak_near(1.0, 0.1).amplitude


def test_welch_averaging_in_cycles(impacts):
    x, fs, phase, _, _ = impacts
    s = envelope_order_spectrum(x, fs, phase, band=(4000.0, 8000.0), cycles_per_segment=100)
    assert s.n_averages > 5 and s.n_cycles == 100.0
    assert s.df == pytest.approx(0.01)
    assert abs(s.peak_near(1.0, 0.05).freq - 1.0) < 0.02 * s.df * 10


def test_harmonic_family_and_results_work_in_orders():
    x = np.cos(2 * np.pi * 2 * CHIRP) + 0.5 * np.cos(2 * np.pi * 4 * CHIRP)
    s = order_spectrum(x, FS, CHIRP, samples_per_cycle=32)
    fam = harmonic_family(s, 2.0, n_harmonics=2, tol=0.1)
    np.testing.assert_allclose(fam.amplitudes, [1.0, 0.5], rtol=0.05)
    part = s.band(1.0, 5.0)
    assert isinstance(part, OrderSpectrum) and part.orders[0] >= 1.0
    d = json.loads(json.dumps(s.to_dict()))
    assert {"orders", "samples_per_cycle", "mean_rate_hz", "n_cycles"} <= set(d)
    assert "freqs" not in d
    ax = s.plot(Figure().subplots())
    assert ax.get_xlabel().startswith("order") and "order" in ax.get_title()
    assert "OrderSpectrum(" in repr(s)


BAD = {
    "reversing phase": (dict(phase=np.concatenate([CHIRP[:10_000], CHIRP[10_000:][::-1]])),
                        "stalls or reverses at t = 2 s"),
    "stalling phase": (dict(phase=np.minimum(CHIRP, 50.0)), "stalls or reverses at t = "),
    "constant phase": (dict(phase=np.zeros(T.size)), "does not advance"),
    "nan phase": (dict(phase=np.where(T > 1, np.nan, CHIRP)), "NaN or Inf"),
    "short phase": (dict(phase=CHIRP[:100]), "1-D arrays of 20000 finite phases"),
    "text phase": (dict(phase="fast"), "'phase' parameter"),
    "raising callable": (dict(phase=lambda t: t + "x"), "callables of time"),
    "callable shape": (dict(phase=lambda t: t[:10]), "one finite phase per time"),
    "near stop": (dict(phase=T**3), "rate falling to"),
    "spc 1": (dict(samples_per_cycle=1), "'samples_per_cycle'"),
    "spc huge": (dict(samples_per_cycle=1 << 20), "'samples_per_cycle'"),
    "spline 2": (dict(spline_order=2), "'spline_order'"),
    "fs": (dict(fs=-1.0), "'fs'"),
    "x short": (dict(x=np.ones(3), phase=np.arange(3.0)), "at least 4 samples"),
    "x nan": (dict(x=np.where(T > 1, np.nan, 0.0)), "'x' parameter"),
}


@pytest.mark.parametrize("kwargs, match", BAD.values(), ids=BAD.keys())
def test_bad_input_gives_one_line_errors(kwargs, match):
    args = {"x": np.cos(2 * np.pi * CHIRP), "fs": FS, "phase": CHIRP, "samples_per_cycle": 32}
    args.update(kwargs)
    with pytest.raises(InvalidParameterError, match=match) as info:
        angular_resample(args.pop("x"), args.pop("fs"), args.pop("phase"), **args)
    assert "\n" not in str(info.value)


BAD_SPECTRUM = {
    "segment too long": (dict(cycles_per_segment=10_000), "'cycles_per_segment'"),
    "segment zero": (dict(cycles_per_segment=0), "'cycles_per_segment'"),
    "overlap 1": (dict(overlap=1.0), "'overlap'"),
    "overlap text": (dict(overlap="half"), "'overlap'"),
    "nfft short": (dict(nfft=8), "'nfft'"),
    "window": (dict(window="nope"), "'window'"),
    "detrend": (dict(detrend="yes"), "'detrend'"),
    "band": (dict(band=(3000.0, 100.0)), "'band'"),
    "no band": (dict(band=None), "'band'"),
    "squared": (dict(squared=1), "'squared'"),
}


@pytest.mark.parametrize("kwargs, match", BAD_SPECTRUM.values(), ids=BAD_SPECTRUM.keys())
def test_bad_spectrum_options(kwargs, match):
    x = np.cos(2 * np.pi * 300 * T) * (1 + np.cos(2 * np.pi * CHIRP))
    args = {"band": (200.0, 400.0), **kwargs}
    with pytest.raises(InvalidParameterError, match=match):
        envelope_order_spectrum(x, FS, CHIRP, **args)


@pytest.mark.parametrize("band", [(4000.0, 8000.0), (None, 3000.0), (100.0, None),
                                  (24000.0, 25500.0), (10.0, 40.0)])
def test_band_bins_are_those_of_the_full_gain(band):
    from cmtool.dsp._common import rfft_freqs
    from cmtool.dsp._filters import _gain
    from cmtool.dsp._order import _BAND_FLOOR, _band_bins

    m, fs = 512_000, 51_200.0
    gain = _gain(rfft_freqs(m, fs), fs, band, 4)
    keep = np.flatnonzero(gain >= _BAND_FLOOR)
    lo, part = _band_bins(m, fs, band, 4)
    assert (lo, lo + part.size) == (keep[0], keep[-1] + 1)
    np.testing.assert_array_equal(part, gain[keep[0]:keep[-1] + 1])


def test_fmax_lowers_the_envelope_rate_and_keeps_the_low_orders(impacts):
    x, fs, phase, _, _ = impacts
    full = band_envelope(x, fs, (4000.0, 8000.0))
    low = band_envelope(x, fs, (4000.0, 8000.0), fmax=2000.0)
    assert 4000.0 <= low.fs < 0.3 * full.fs
    a = full.order_spectrum(phase, samples_per_cycle=32)
    b = low.order_spectrum(phase, samples_per_cycle=32)
    # orders 1 to 5 of a BPFO of at most 145 Hz lie under 2 kHz: the same lines
    for k in (1, 2, 3, 5):
        pa, pb = a.peak_near(float(k), 0.1), b.peak_near(float(k), 0.1)
        assert pb.freq == pytest.approx(pa.freq, abs=1e-4)
        assert pb.amplitude == pytest.approx(pa.amplitude, rel=0.02)
    with pytest.raises(InvalidParameterError, match="'fmax'"):
        band_envelope(x, fs, (4000.0, 8000.0), fmax=0.0)


def test_a_band_float64_cannot_resolve_at_the_sample_rate_is_refused_by_name():
    # at fs = 1e300 the gain's closed form underflows: scipy's root finder failed inside
    with pytest.raises(InvalidParameterError, match="'band'.*float64 can resolve at fs = 1e"):
        band_envelope(np.ones(10_000), 1e300, (10.0, 40.0))
