"""MeasurementChain and Resonance: refused fields, draws and sources, and what they take."""

import re
import warnings
from dataclasses import replace

import numpy as np
import pytest

from cmtool import OperatingCondition, SpeedProfile, get_bearing
from cmtool.exceptions import CmtoolWarning, InvalidParameterError
from cmtool.synth import MeasurementChain, Resonance
from cmtool.synth._chain import MIN_RANDOM_FS

FS = 20_000.0
COND = OperatingCondition.from_rpm(1000, -625, radial_load=100)
SOURCE = np.sin(np.arange(4000.0)) * np.exp(-np.arange(4000.0) % 200 / 20)


def _refused(name, allowed, got):
    return "^" + re.escape(f"Invalid value for the {name!r} parameter. Allowed values are "
                           f"{allowed}, but got {got!r} instead.") + "$"


@pytest.mark.parametrize("fs", [1.0, 2000.0, 2499.0])
def test_random_refuses_a_sample_rate_below_its_resonance_range(fs):
    # numpy's "high - low < 0" from the resonance draw, for every fs below 2500 Hz
    with pytest.raises(InvalidParameterError, match=_refused(
            "fs", "sample rates of at least 2500 Hz (the chain's resonances lie from 1 kHz "
            "up to 0.4 fs)", fs)):
        MeasurementChain.random(1, fs)


def test_random_takes_its_lowest_sample_rate():
    chain = MeasurementChain.random(1, 2500.0)
    assert all(r.frequency <= 1000.0 + 1e-9 for r in chain.resonances)


@pytest.mark.parametrize("snr_db, match", [
    ((20.0, -5.0), _refused("snr_db", "ranges (low, high) with low <= high", (20.0, -5.0))),
    (10.0, _refused("snr_db", "ranges (low, high) in dB", 10.0)),
    ((1.0, 2.0, 3.0), _refused("snr_db", "ranges (low, high) in dB", (1.0, 2.0, 3.0))),
    ((float("nan"), 5.0), r"^Invalid value for the 'snr_db\[0\]' parameter"),
    ((-5.0, 400.0), r"^Invalid value for the 'snr_db\[1\]' parameter\. Allowed values are "
     r"levels from -300 to 300 dB"),
])
def test_random_refuses_a_bad_snr_range(snr_db, match):
    with pytest.raises(InvalidParameterError, match=match):
        MeasurementChain.random(1, FS, snr_db=snr_db)


def test_random_takes_an_empty_snr_range():
    assert MeasurementChain.random(1, FS, snr_db=(3.0, 3.0)).snr_db == 3.0


@pytest.mark.parametrize("kw, name, allowed", [
    ({"frequency": -5000.0}, "frequency", "positive finite numbers"),  # unstable: overflow
    ({"frequency": 0.0}, "frequency", "positive finite numbers"),
    ({"frequency": float("nan")}, "frequency", "positive finite numbers"),
    ({"damping": float("nan")}, "damping", "damping ratios above 0 and up to 1"),  # NaN out
    ({"damping": 0.0}, "damping", "damping ratios above 0 and up to 1"),
    ({"damping": -0.05}, "damping", "damping ratios above 0 and up to 1"),
    ({"damping": 1.5}, "damping", "damping ratios above 0 and up to 1"),
    ({"damping": "0.05"}, "damping", "numbers, not text"),
    ({"gain": float("nan")}, "gain", "finite numbers"),
    ({"gain": "2"}, "gain", "numbers, not text"),
])
def test_a_resonance_names_a_bad_field(kw, name, allowed):
    fields = {"frequency": 5000.0, "damping": 0.05, **kw}
    with pytest.raises(InvalidParameterError, match=_refused(name, allowed, kw[name])):
        Resonance(**fields)


@pytest.mark.parametrize("kw, name, allowed, got", [
    ({"gain": float("nan")}, "gain", "positive finite numbers", float("nan")),  # NaN out
    ({"gain": "2"}, "gain", "numbers, not text", "2"),  # a numpy UFuncTypeError
    ({"gain": 0.0}, "gain", "positive finite numbers", 0.0),
    ({"speed_error": 0.01}, "speed_error",  # "cannot unpack non-iterable float"
     "pairs (inner, outer) of relative errors between -1 and 1 (exclusive)", 0.01),
    ({"speed_error": (0.01,)}, "speed_error",
     "pairs (inner, outer) of relative errors between -1 and 1 (exclusive)", (0.01,)),
    ({"speed_error": (0.0, -1.0)}, "speed_error[1]",
     "relative errors between -1 and 1 (exclusive)", -1.0),
    ({"speed_error": (float("nan"), 0.0)}, "speed_error[0]",
     "relative errors between -1 and 1 (exclusive)", float("nan")),
    ({"shaft_harmonics": (0.5, -0.2)}, "shaft_harmonics[1]", "finite numbers >= 0", -0.2),
    ({"shaft_harmonics": 0.5}, "shaft_harmonics", "tuples of amplitudes >= 0", 0.5),
    ({"gear_teeth": -3}, "gear_teeth", "integers >= 0", -3),
    ({"gear_teeth": 2.5}, "gear_teeth", "integers >= 0", 2.5),
    ({"gear_amplitude": float("inf")}, "gear_amplitude", "finite numbers >= 0", float("inf")),
    ({"mains_hz": -50.0}, "mains_hz", "finite numbers >= 0", -50.0),
    ({"mains_amplitude": float("nan")}, "mains_amplitude", "finite numbers >= 0",
     float("nan")),
    ({"noise": "brown"}, "noise", "'pink' and 'white'", "brown"),
    ({"unit": "mm/s"}, "unit", "'g' and 'm/s^2'", "mm/s"),
])
def test_a_chain_names_a_bad_field_when_made(kw, name, allowed, got):
    with pytest.raises(InvalidParameterError, match=_refused(name, allowed, got)):
        MeasurementChain(**kw)
    with pytest.raises(InvalidParameterError, match=_refused(name, allowed, got)):
        replace(MeasurementChain(), **kw)


@pytest.mark.parametrize("resonances", [Resonance(5000.0, 0.05), ((5000.0, 0.05),), None])
def test_resonances_must_be_resonances(resonances):
    with pytest.raises(TypeError, match=r"^resonances must be a tuple of Resonance, got"):
        MeasurementChain(resonances=resonances)


def test_a_chain_stores_its_checked_fields():
    chain = MeasurementChain(resonances=[Resonance(5000, 0.05, -1)], shaft_harmonics=[1, 0.5],
                             gear_teeth=np.int64(23), speed_error=[0.01, -0.02], gain=2)
    assert chain.resonances == (Resonance(5000.0, 0.05, -1.0),)
    assert chain.shaft_harmonics == (1.0, 0.5) and chain.speed_error == (0.01, -0.02)
    assert type(chain.gear_teeth) is int and chain.gain == 2.0
    assert hash(chain) == hash(replace(chain))  # frozen and hashable: tuples, not lists


@pytest.mark.parametrize("source, got", [
    (np.vstack([SOURCE, SOURCE]), "an array of shape (2, 4000)"),  # a broadcast error
    (np.array([1.0, np.nan]), "an array holding NaN or Inf"),
    (np.array([]), "an array of shape (0,)"),
    (np.float64(1.0), "an array of shape ()"),
])
def test_apply_refuses_a_source_that_is_not_one_channel(source, got):
    with pytest.raises(InvalidParameterError, match=r"^Invalid value for the 'source' "
                       rf"parameter\. .* but got '{re.escape(got)}' instead\.$"):
        MeasurementChain().apply(source, FS, COND, rng=1)


def test_pink_noise_needs_two_samples():
    # a 1/f spectrum of one bin has no spread: [inf], with a divide warning
    with pytest.raises(InvalidParameterError, match=_refused(
            "source", "arrays of at least 2 samples with pink noise", "an array of 1 sample")):
        MeasurementChain(noise="pink").apply(SOURCE[:1], FS, COND, rng=1)
    for chain in (MeasurementChain(noise="pink"), MeasurementChain()):
        y = chain.apply(SOURCE[:2], FS, COND, rng=1)
        assert y.shape == (2,) and np.all(np.isfinite(y))
    assert np.all(np.isfinite(MeasurementChain().apply(SOURCE[:1], FS, COND, rng=1)))


def test_apply_and_reported_name_a_speed_of_the_wrong_type():
    with pytest.raises(TypeError, match=r"^speed must be an OperatingCondition or a "
                       r"SpeedProfile, got float$"):
        MeasurementChain().apply(SOURCE, FS, 20.0, rng=1)
    with pytest.raises(TypeError, match=r"^condition must be an OperatingCondition, got "
                       r"SpeedProfile$"):
        MeasurementChain().reported(SpeedProfile.constant(20.0, 0.0))


def test_a_valid_chain_gives_the_same_samples_from_any_array_type():
    chain = MeasurementChain.random(3, FS)
    y = chain.apply(SOURCE, FS, COND, rng=4)
    assert np.array_equal(chain.apply(SOURCE.tolist(), FS, COND, rng=4), y)
    assert np.array_equal(chain.apply(SOURCE.astype(np.float32), FS, COND, rng=4),
                          chain.apply(SOURCE.astype(np.float32).astype(np.float64), FS, COND,
                                      rng=4))


@pytest.mark.parametrize("resonances, given", [
    ((Resonance(4900.0, 0.05),), "4900 Hz"),  # at 0.49 fs
    ((Resonance(6000.0, 0.05), Resonance(9000.0, 0.02)), "6000 Hz, 9000 Hz"),
    ((), "none"),
])
def test_a_chain_with_no_resonance_below_049_fs_is_refused(resonances, given):
    # every such mode was left out: the structure gave zeros, the level fell back to 1, and
    # apply() returned Gaussian noise of RMS 10^(-snr/20) (kurtosis 3.00), no bearing signal
    chain = MeasurementChain(resonances=resonances, snr_db=40.0)
    fs = 10_000.0
    match = (r"^The measurement chain has no resonance below 0\.49 fs = 4900 Hz at fs = "
             rf"10000 Hz \(resonances: {given}\), so its structure would pass nothing")
    for call in (lambda: chain.apply(SOURCE, fs, COND, rng=1),
                 lambda: chain.recording(SOURCE, fs, get_bearing("nu1004"), COND, rng=1),
                 lambda: chain.structure(SOURCE, fs)):
        with pytest.raises(InvalidParameterError, match=match) as info:
            call()
        assert "\n" not in str(info.value)
    # without the structure the chain has nothing to leave out
    y = chain.apply(SOURCE, fs, COND, rng=1, through_structure=False)
    assert np.std(y - SOURCE) < 0.02 * np.std(SOURCE)


def test_a_resonance_left_out_is_named_in_a_warning_and_the_others_kept():
    fs = 10_000.0
    low = MeasurementChain(resonances=(Resonance(3000.0, 0.05),), snr_db=40.0)
    both = replace(low, resonances=(Resonance(3000.0, 0.05), Resonance(6000.0, 0.05, 5.0)))
    with pytest.warns(CmtoolWarning, match=r"leaves out its resonance\(s\) at or above 0\.49 "
                      r"fs = 4900 Hz at fs = 10000 Hz: 6000 Hz\.$"):
        y = both.apply(SOURCE, fs, COND, rng=1)
    assert np.array_equal(y, low.apply(SOURCE, fs, COND, rng=1))  # the kept mode alone


def test_random_chains_keep_every_resonance_at_their_lowest_rate():
    # their modes lie below 0.4 fs: no warning (warnings are errors here), same samples
    for seed in range(20):
        chain = MeasurementChain.random(seed, MIN_RANDOM_FS)
        assert all(r.frequency < 0.4 * MIN_RANDOM_FS for r in chain.resonances)
        chain.apply(SOURCE, MIN_RANDOM_FS, COND, rng=seed)


def test_gear_harmonics_beyond_nyquist_are_left_out_at_the_top_of_a_run_up_and_down():
    # The mesh (61 teeth) peaks at 6100 Hz at the middle knot; its 2nd and 3rd harmonics
    # (12.2, 18.3 kHz) lie beyond 0.45 fs. Judged by the speeds at the ends (101.7 Hz mesh)
    # they were kept and aliased to 7.8 and 1.7 kHz.
    profile = SpeedProfile.from_rpm([0.0, 0.5, 1.0], [100.0, 6000.0, 100.0], [0.0, 0.0, 0.0])
    chain = MeasurementChain(gear_teeth=61, gear_amplitude=1.0)
    y = chain.interference(20_000, FS, profile, 1.0, np.random.default_rng(1))
    top = y[9000:11000] * np.hanning(2000)  # 0.45-0.55 s: mesh 5950-6100 Hz
    spec = np.abs(np.fft.rfft(top))
    f = np.fft.rfftfreq(top.size, 1.0 / FS)
    mesh = spec[(f > 5500.0) & (f < 6500.0)].max()
    for lo, hi in ((7000.0, 8500.0), (1200.0, 2200.0)):  # where the aliases fell
        assert spec[(f > lo) & (f < hi)].max() < 1e-3 * mesh


@pytest.mark.parametrize(("call", "name"), [
    (lambda c: c.structure(SOURCE, "20000"), "fs"),  # failed in a multiplication
    (lambda c: c.structure(SOURCE, -1.0), "fs"),  # was "no resonance below -0.49 Hz"
    (lambda c: c.structure(["1", "2"], FS), "x"),  # scipy's NotImplementedError
    (lambda c: c.interference(0, FS, COND, 1.0, 1), "n"),  # IndexError
    (lambda c: c.interference(-3, FS, COND, 1.0, 1), "n"),  # negative dimensions
    (lambda c: c.interference(100, 0.0, COND, 1.0, 1), "fs"),  # blamed the profile's 't'
    (lambda c: c.interference(100, FS, COND, float("nan"), 1), "level"),  # all NaN
])
def test_structure_and_interference_name_a_bad_argument(call, name):
    chain = MeasurementChain(gear_teeth=20, gear_amplitude=1.0, shaft_harmonics=(1.0,))
    with pytest.raises(InvalidParameterError, match=f"^Invalid value for the '{name}' "):
        call(chain)


def test_interference_takes_a_condition_and_a_seed_as_apply_does():
    # an OperatingCondition or an int rng failed with an AttributeError
    chain = MeasurementChain(gear_teeth=20, gear_amplitude=1.0, shaft_harmonics=(1.0,))
    profile = SpeedProfile.constant(COND.inner_race_hz, COND.outer_race_hz)
    expected = chain.interference(500, FS, profile, 2.0, np.random.default_rng(4))
    np.testing.assert_array_equal(chain.interference(500, FS, COND, 2.0, 4), expected)
    with pytest.raises(TypeError, match="speed must be an OperatingCondition or a SpeedProfile"):
        chain.interference(500, FS, 10.0, 2.0, 4)


def test_a_speed_profile_shorter_than_the_signal_is_refused_naming_both_spans():
    # the profile's last speed was held over the rest of the signal, which simulate refuses
    short = SpeedProfile(times=[0.0, 0.1], inner_race_hz=[10.0, 20.0], outer_race_hz=[0.0, 0.0])
    chain = MeasurementChain()
    spans = r"^The speed profile spans 0-0\.1 s but the signal 0-0\.2 s; it must cover it\.$"
    with pytest.raises(InvalidParameterError, match=spans):
        chain.apply(SOURCE, FS, short, rng=1)
    with pytest.raises(InvalidParameterError, match=spans):
        chain.interference(SOURCE.size, FS, short, 1.0, 1)
    late = SpeedProfile(times=[0.05, 0.2], inner_race_hz=[10.0, 20.0],
                        outer_race_hz=[0.0, 0.0])  # its first speed was held before t = 0.05
    with pytest.raises(InvalidParameterError, match="spans 0.05-0.2 s"):
        chain.apply(SOURCE, FS, late, rng=1)
    whole = SpeedProfile(times=[0.0, 0.2], inner_race_hz=[10.0, 20.0], outer_race_hz=[0.0, 0.0])
    assert chain.apply(SOURCE, FS, whole, rng=1).shape == SOURCE.shape


def test_a_gain_under_which_the_signal_overflows_is_refused_without_a_warning():
    # gain = 1e308 returned inf with numpy's "overflow encountered in multiply"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidParameterError, match=r"'gain' parameter\. Allowed values are "
                                                        r"sensitivities under which the measured "
                                                        r"signal is finite .*1e\+308 instead"):
            MeasurementChain(gain=1e308).apply(1e3 * SOURCE, FS, COND, rng=1)


@pytest.mark.parametrize("changes", [{"shaft_harmonics": (1e308,)},
                                     {"gear_teeth": 20, "gear_amplitude": 1e308},
                                     {"mains_hz": 50.0, "mains_amplitude": 1e308}])
def test_interference_that_overflows_is_refused_without_a_warning(changes):
    # amplitudes of 1e308 gave inf and NaN with numpy's "invalid value encountered in add"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidParameterError, match="interference overflows float64"):
            MeasurementChain(**changes).apply(1e3 * SOURCE, FS, COND, rng=1)


@pytest.mark.parametrize(("n", "shown"), [(10**300, r"1e\+300"),
                                         (10**400, "an integer of 1329 bits")],
                         ids=["1e300", "1e400"])
def test_an_impossible_sample_count_is_refused_in_few_digits(n, shown):
    # 10**300 printed all 301 digits, 10**400 raised an OverflowError in float(n)
    with pytest.raises(InvalidParameterError, match=rf"cannot hold n = {shown} samples: "):
        MeasurementChain().interference(n, FS, COND, 1.0, 1)


def test_a_structure_that_overflows_is_refused_naming_its_gains():
    # Resonance(gain=1e308): structure() returned NaN without a word, and apply() blamed the
    # source ("an RMS of nan")
    chain = MeasurementChain(resonances=(Resonance(3000.0, 0.05, 1e308),))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for call in (lambda: chain.structure(SOURCE, FS), lambda: chain.apply(SOURCE, FS, COND,
                                                                              rng=1)):
            with pytest.raises(InvalidParameterError, match=r"structure overflows float64 .*"
                                                            r"resonance gains 1e\+308\)"):
                call()


def test_random_refuses_a_sample_rate_that_apply_refuses():
    # fs = 1e308 drew a chain, which apply() at that rate then refused
    with pytest.raises(InvalidParameterError, match=r"^The sample rate fs = 1e\+308 Hz is too "
                                                    r"high"):
        MeasurementChain.random(1, 1e308)


def test_the_structure_filters_the_rows_of_a_2d_signal_each_from_its_first_sample():
    # the filters' start in the steady state of the first sample read x[0], a whole row of
    # a 2-D signal: numpy's "operands could not be broadcast together"
    fs = 50_000.0
    x = np.random.default_rng(1).standard_normal((2, 500)) + np.array([[0.0], [5.0]])
    chain = MeasurementChain(resonances=(Resonance(frequency=4613.3, damping=0.029, gain=1.0),))
    rows = np.stack([chain.structure(row, fs) for row in x])
    np.testing.assert_array_equal(chain.structure(x, fs), rows)


def test_an_offset_of_the_source_rings_no_resonance():
    # The resonances were filtered from rest, so a source that does not start at zero (a
    # model signal starts mid-motion: 1e-2 m/s^2 below 1 kHz, 1e-4 at 4-8 kHz) rang them
    # with the step to its first sample, though a constant carries no acceleration (the
    # accelerance is zero at 0 Hz). The filters start in the steady state of the first
    # sample: an offset adds nothing.
    fs = 51_200.0
    s = np.random.default_rng(0).standard_normal(int(0.2 * fs))
    chain = MeasurementChain(resonances=(Resonance(frequency=4613.3, damping=0.029, gain=1.0),
                                         Resonance(frequency=1712.7, damping=0.014, gain=0.3)))
    y = chain.structure(s, fs)
    assert np.max(np.abs(chain.structure(s + 100.0, fs) - y)) < 1e-9 * np.std(y) * 100.0
