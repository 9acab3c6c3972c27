"""impulse_signal: refused race speeds and parameters, and what it still takes."""

import logging
import re
import warnings

import numpy as np
import pytest

from cmtool import OperatingCondition, SpeedProfile, example_bearing, fault_phases
from cmtool.exceptions import InvalidParameterError
from cmtool.synth import impulse_signal

FS = 20_000.0


def _peaks(x):
    """Exit impulses: local maxima above half the largest."""
    top = 0.5 * np.abs(x).max()
    return np.flatnonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]) & (x[1:-1] > top))


def _ramp(inner, outer=(0.0, 0.0), stop=0.5):
    return SpeedProfile(times=[0.0, stop], inner_race_hz=list(inner), outer_race_hz=list(outer))


@pytest.mark.parametrize("fault", ["outer_race", "inner_race", "rolling_element"])
@pytest.mark.parametrize("inner, at", [((20.0, -20.0), "0.25"), ((20.0, -10.0), "0.333333")])
def test_a_relative_speed_that_changes_sign_is_refused(fault, inner, at):
    # the passages came from abs(phase - phase[0]), which turns back with the phase: all
    # zeros for 20 -> -20 Hz, 12 impulses instead of 22 for 20 -> -10 Hz
    with pytest.raises(InvalidParameterError, match=(
            rf"^The relative speed of the races reaches zero and changes sign at t = {at} s; "
            r"impulse_signal needs the elements rolling one way")):
        impulse_signal(example_bearing(), _ramp(inner), fault, fs=FS, duration=0.5, rng=1)


@pytest.mark.parametrize("speed, both", [
    (OperatingCondition(inner_race_hz=0.0), "both turn at 0 Hz"),
    (OperatingCondition(inner_race_hz=15.0, outer_race_hz=15.0), "both turn at 15 Hz"),
    (SpeedProfile(times=[0.0, 0.5], inner_race_hz=[5.0, 20.0], outer_race_hz=[5.0, 20.0]),
     "over 0-0.5 s"),
])
def test_a_relative_speed_of_zero_throughout_is_refused(speed, both):
    # no passage at all: the signal was silent zeros
    with pytest.raises(InvalidParameterError, match=(
            rf"^The relative speed of the races is zero \({both}\); impulse_signal needs the "
            r"elements rolling for a defect to be struck")):
        impulse_signal(example_bearing(), speed, "inner_race", fs=FS, duration=0.5, rng=1)


@pytest.mark.parametrize("speed", [
    _ramp((0.0, 20.0)),  # a run-up from rest: the relative speed touches zero at t = 0
    _ramp((20.0, 0.0)),  # a run-down to rest
    _ramp((20.0, -20.0), stop=1.0),  # reverses at t = 0.5, the end of the signal
    _ramp((20.0, 20.0), (10.0, -10.0)),  # the outer race alone passes through zero
])
def test_a_relative_speed_of_one_sign_gives_every_passage(speed):
    b = example_bearing()
    x = impulse_signal(b, speed, "outer_race", fs=FS, duration=0.5, rng=1, slip=0.0,
                       amplitude_jitter=0.0, load_extent=100.0)  # every passage as loaded
    span = abs(np.diff(fault_phases(b, speed, np.array([0.0, 0.5])).phases["bpfo"])[0])
    assert abs(len(_peaks(x)) - span) <= 1


def test_a_healthy_bearing_may_reverse_or_stand_still():
    # the roughness is modulated by a cosine of the load-zone phase: right at any speeds
    b = example_bearing()
    for speed in (_ramp((20.0, -20.0)), OperatingCondition(inner_race_hz=0.0)):
        x = impulse_signal(b, speed, "healthy", fs=FS, duration=0.5, rng=1)
        assert x.shape == (10_000,) and np.isclose(np.mean(x ** 2), 1.0)


COND = OperatingCondition.from_rpm(1000, -625)


@pytest.mark.parametrize("name, value, allowed", [
    ("load_extent", 0.0, "positive finite numbers"),  # divided by zero: silent zeros
    ("load_extent", -0.4, "positive finite numbers"),
    ("load_extent", float("nan"), "positive finite numbers"),
    ("load_extent", "0.4", "numbers, not text"),  # a bare numpy TypeError
    ("entry_ratio", float("nan"), "numbers from 0 to 1"),  # an all-NaN signal
    ("entry_ratio", -0.1, "numbers from 0 to 1"),
    ("entry_ratio", 1.5, "numbers from 0 to 1"),
    ("entry_ratio", "x", "numbers, not text"),
    ("amplitude_jitter", 1e3, "numbers from 0 to 1"),  # exp overflowed: NaN
    ("amplitude_jitter", float("nan"), "numbers from 0 to 1"),
    ("amplitude_jitter", -0.1, "numbers from 0 to 1"),
    ("amplitude_jitter", [0.1], "numbers from 0 to 1"),
    ("compliance_depth", float("nan"), "numbers from 0 to 1"),  # an all-NaN healthy signal
    ("compliance_depth", 1.5, "numbers from 0 to 1"),
    ("compliance_depth", -0.2, "numbers from 0 to 1"),
])
@pytest.mark.parametrize("fault", ["healthy", "outer_race"])
def test_out_of_range_parameters_are_named(fault, name, value, allowed):
    with pytest.raises(InvalidParameterError, match="^" + re.escape(
            f"Invalid value for the {name!r} parameter. Allowed values are {allowed}, "
            f"but got {value!r} instead.") + "$"):
        impulse_signal(example_bearing(), COND, fault, fs=FS, duration=0.1, rng=1,
                       **{name: value})


@pytest.mark.parametrize("fault", ["healthy", "outer_race"])
def test_a_duration_below_one_sample_is_refused(fault):
    # an empty array, with "Mean of empty slice" warnings
    with pytest.raises(InvalidParameterError, match=(
            r"^Invalid value for the 'duration' parameter\. Allowed values are durations of "
            r"at least one sample at fs = 20000 Hz \(round\(duration \* fs\) >= 1\), but got "
            r"1e-06 instead\.$")):
        impulse_signal(example_bearing(), COND, fault, fs=FS, duration=1e-6, rng=1)


@pytest.mark.parametrize("n", [1, 2, 3])
def test_a_signal_shorter_than_the_entry_pulse_keeps_its_length(n):
    # the entry pulse's kernel (2-4 samples here) was longer than the signal: convolve's
    # 'same' output had the kernel's length and did not fit (a broadcast ValueError)
    cond = OperatingCondition.from_rpm(3000, -2000)
    for seed in range(150):
        x = impulse_signal(example_bearing(), cond, "inner_race", fs=FS, duration=n / FS,
                           width=2e-3, rng=seed)
        assert x.shape == (n,) and np.all(np.isfinite(x))


def test_the_ranges_edges_are_taken():
    for kw in ({"entry_ratio": 0.0, "amplitude_jitter": 0.0, "compliance_depth": 0.0},
               {"entry_ratio": 1.0, "amplitude_jitter": 1.0, "compliance_depth": 1.0},
               {"load_extent": 1e-3}, {"load_extent": 5.0}):
        for fault in ("healthy", "outer_race"):
            x = impulse_signal(example_bearing(), COND, fault, fs=FS, duration=0.2, rng=2, **kw)
            assert np.all(np.isfinite(x)) and np.mean(x ** 2) <= 1.0 + 1e-12


def test_an_outer_race_defect_outside_the_load_zone_gives_zeros_with_a_warning(caplog):
    # a stationary outer race holds the defect at pi from the load: no loaded passage, and the
    # signal of zeros came without a word
    cond = OperatingCondition.from_rpm(1000, 0)
    with caplog.at_level(logging.WARNING, logger="cmtool.synth"):
        x = impulse_signal(example_bearing(), cond, "outer_race", fs=FS, duration=0.5, rng=1,
                           defect_angle=np.pi)
    assert x.shape == (int(0.5 * FS),) and not np.any(x)  # the output itself is unchanged
    warned = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert warned == ["impulse_signal: the outer-race defect at defect_angle = 3.14159 rad "
                      "lies outside the load zone (+-1.37 rad around the load for load_extent "
                      "= 0.4) and the outer race does not turn, so no element strikes it under "
                      "load; the signal is all zeros"]
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="cmtool.synth"):
        x = impulse_signal(example_bearing(), cond, "outer_race", fs=FS, duration=0.001, rng=1)
    assert not np.any(x) and "no element passes the outer_race defect within duration = " \
        "0.001 s" in caplog.text
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="cmtool.synth"):
        x = impulse_signal(example_bearing(), cond, "outer_race", fs=FS, duration=0.5, rng=1)
    assert np.any(x) and not caplog.records  # in the load zone: impulses, no warning


def test_slip_is_bounded_as_the_models():
    # slip=1e300 sized an array of 1e300 passages: "Maximum allowed dimension exceeded"
    for slip in (0.5000001, 1e300, float("nan"), -0.01):
        with pytest.raises(InvalidParameterError, match=re.escape(
                "Invalid value for the 'slip' parameter. Allowed values are numbers from 0 "
                "to 0.5")):
            impulse_signal(example_bearing(), COND, "outer_race", fs=FS, duration=0.1, rng=1,
                           slip=slip)
    x = impulse_signal(example_bearing(), COND, "outer_race", fs=FS, duration=0.1, rng=1,
                       slip=0.5)
    assert np.all(np.isfinite(x))


@pytest.mark.parametrize("fault", ["healthy", "outer_race", "rolling_element"])
def test_a_defect_wider_than_the_element_or_its_pitch_is_refused(fault):
    # width=1.0 m (wider than the bearing) was taken; the limit is the model's and the dataset's
    b = example_bearing()  # NU 1004: d = 5.4 mm, pitch on the inner raceway 6.19 mm
    for width in (1.0, b.element_diameter):
        with pytest.raises(InvalidParameterError, match=re.escape(
                "Invalid value for the 'width' parameter. Allowed values are defect widths "
                "below 0.0054 m on this bearing (the rolling-element diameter and the element "
                "pitch on the inner raceway)")):
            impulse_signal(b, COND, fault, fs=FS, duration=0.1, rng=1, width=width)
    assert impulse_signal(b, COND, fault, fs=FS, duration=0.1, rng=1, width=5.3e-3).size == 2000


def test_none_is_the_healthy_case_as_in_every_other_api():
    from cmtool import FaultType
    x = impulse_signal(example_bearing(), COND, "healthy", fs=FS, duration=0.2, rng=4)
    for name in ("none", FaultType.NONE):
        y = impulse_signal(example_bearing(), COND, name, fs=FS, duration=0.2, rng=4)
        assert np.array_equal(x, y)


def test_what_cannot_be_held_in_memory_is_refused_in_one_line():
    # a race at 1e12 Hz: 5e10 passages, a raw MemoryError (416 GiB) after the grid was built;
    # 1e7 s at fs = 1: a 2e10-point kinematic grid (149 GiB)
    fast = OperatingCondition(inner_race_hz=1e12)
    with pytest.raises(InvalidParameterError, match=(
            r"^impulse_signal cannot hold this signal's work: .* GiB of memory, more than .*"
            r"passages of the outer_race defect\); give a shorter duration or lower race "
            r"speeds\.$")):
        impulse_signal(example_bearing(), fast, "outer_race", fs=FS, duration=0.01, rng=1)
    with pytest.raises(InvalidParameterError, match=(
            r"^impulse_signal cannot hold this signal's work: .* a kinematic grid of "
            r"20000000000 points over duration = 1e\+07 s\); give a shorter duration\.$")):
        impulse_signal(example_bearing(), COND, "healthy", fs=1.0, duration=1e7, rng=1)


def test_the_memory_follows_the_lines_used_not_every_line():
    # 1 h at 1 kHz, healthy: 2.07 GB at the peak for 29 MB of output (every kinematic line on
    # a 2000-point-per-second grid); 10 minutes then took about 345 MB
    import tracemalloc
    tracemalloc.start()
    try:
        x = impulse_signal(example_bearing(), COND, "healthy", fs=1000.0, duration=600.0, rng=1)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert x.size == 600_000
    assert peak < 120e6


@pytest.mark.parametrize("fault", ["healthy", "outer_race"])
@pytest.mark.parametrize("bearing", ["nu1004", None])
def test_a_bearing_that_is_no_geometry_is_a_type_error(bearing, fault):
    # it failed with an AttributeError ('str' object has no attribute 'max_defect_width')
    with pytest.raises(TypeError, match="^bearing must be a BearingGeometry, got "):
        impulse_signal(bearing, OperatingCondition(inner_race_hz=10.0), fault, fs=20_000.0,
                       duration=0.1, rng=0)


@pytest.mark.parametrize("fault", ["healthy", "outer_race"])
def test_a_speed_profile_shorter_than_the_signal_is_refused_naming_both_spans(fault):
    # the profile's last speed was held over the rest of the signal, which simulate refuses
    with pytest.raises(InvalidParameterError, match=r"^The speed profile spans 0-0\.25 s but "
                                                    r"the signal 0-0\.5 s; it must cover it\.$"):
        impulse_signal(example_bearing(), _ramp((10.0, 20.0), stop=0.25), fault, fs=FS,
                       duration=0.5, rng=1)
    assert impulse_signal(example_bearing(), _ramp((10.0, 20.0)), fault, fs=FS, duration=0.5,
                          rng=1).size == 0.5 * FS


def test_an_impossible_signal_is_refused_with_its_counts_in_few_digits():
    # duration = 1e300 s printed the sample count and the grid size with some 300 digits each
    with pytest.raises(InvalidParameterError, match=r"\(1e\+300 samples, a kinematic grid of "
                                                    r"2e\+303 points over duration = 1e\+300 s"):
        impulse_signal(example_bearing(), COND, "outer_race", fs=1.0, duration=1e300, rng=1)


def test_a_sample_rate_beyond_any_recording_is_refused_as_the_chain_refuses_it():
    # fs = 1e300 Hz with a 1e-299 s signal divided by zero on the kinematic grid (a warning)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidParameterError, match=r"^The sample rate fs = 1e\+300 Hz is too "
                                                        r"high: cmtool takes at most 1e\+09 Hz"):
            impulse_signal(example_bearing(), COND, "outer_race", fs=1e300, duration=1e-299,
                           rng=1)
