"""impulse_signal: refused race speeds and parameters, and what it still takes."""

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
