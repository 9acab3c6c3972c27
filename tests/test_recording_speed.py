"""Recording: speed profile, identity fields, channel sensor fields and to_xarray."""

import dataclasses
import sys
from datetime import UTC, datetime

import numpy as np
import pytest

from cmtool import (
    BearingGeometry,
    Channel,
    InvalidParameterError,
    OperatingCondition,
    Recording,
    RecordingError,
    SpeedProfile,
)
from cmtool.recording import one_line


def make(**kw):
    n = kw.pop("n", 1000)
    return Recording(data=np.zeros((2, n)), fs=kw.pop("fs", 100.0),
                     channels=kw.pop("channels", [Channel(name="x", unit="g"),
                                                  Channel(name="y", unit="g")]), **kw)


RAMP = SpeedProfile.from_rpm([0.0, 10.0], [400.0, 1000.0], [-250.0, -625.0])


def test_condition_holds_the_mean_speeds_and_the_given_load():
    rec = make(speed=RAMP, condition=OperatingCondition.from_rpm(1, 2, radial_load=300.0))
    assert rec.condition.inner_race_rpm == pytest.approx(700.0, rel=1e-12)
    assert rec.condition.outer_race_rpm == pytest.approx(-437.5, rel=1e-12)
    assert rec.condition.radial_load == 300.0
    assert make(speed=RAMP).condition.radial_load == 0.0
    # a copy with half the samples: the means follow its own span
    half = dataclasses.replace(rec, data=rec.data[:, :500])
    assert half.condition.inner_race_rpm == pytest.approx(550.0, rel=1e-12)
    assert "inner 400..1000 rpm" in repr(rec)


def test_speed_must_cover_every_sample():
    make(speed=SpeedProfile.from_rpm([0.0, 9.99], [1, 1], [0, 0]))  # last sample at 9.99 s
    with pytest.raises(RecordingError, match=r"spans 0-9.9 s but the recording's samples "
                                             r"span 0-9.99 s"):
        make(speed=SpeedProfile.from_rpm([0.0, 9.9], [1, 1], [0, 0]))
    with pytest.raises(RecordingError, match="spans 0.5-20 s"):
        make(speed=SpeedProfile.from_rpm([0.5, 20.0], [1, 1], [0, 0]))
    with pytest.raises(TypeError, match="SpeedProfile"):
        make(speed=[1.0, 2.0])


def test_sign_change_is_allowed_and_visible():
    rec = make(speed=SpeedProfile.from_rpm([0.0, 10.0], [-300.0, 300.0]))
    assert rec.speed.changes_sign
    assert rec.speed.sign_changes("inner_race").tolist() == [5.0]


def test_identity_fields():
    rec = make(asset="engine-7", measurement_point="bearing 3 radial",
               start_time=datetime(2026, 1, 2, tzinfo=UTC))
    assert (rec.asset, rec.measurement_point) == ("engine-7", "bearing 3 radial")
    assert rec.select("y").asset == "engine-7"
    with pytest.raises(RecordingError, match="asset must be a non-empty string"):
        make(asset="  ")
    with pytest.raises(RecordingError, match="measurement_point must be a non-empty string"):
        make(measurement_point=3)
    with pytest.raises(RecordingError, match="'asset' is a field of Recording"):
        make(metadata={"asset": "x"})
    with pytest.raises(TypeError, match="start_time"):
        make(start_time="2026-01-01")


@pytest.mark.parametrize("char", ["\r", "\n", "\t", "\x00", "\x1b", "\x7f", "\x85", "\u2028"])
def test_names_with_control_characters_are_refused(char):
    # a CR corrupts trend --csv rows, a newline one-line output, a NUL the HDF5 write
    code = f"U\\+{ord(char):04X}"
    for kw in ({"asset": f"pump{char}1"}, {"measurement_point": f"DE{char}"}):
        key = next(iter(kw))
        with pytest.raises(RecordingError, match=rf"^{key} must not hold control "
                                                 rf"characters \(tab, newline, NUL, \.\.\.\): "
                                                 rf".* holds {code}\.$"):
            make(**kw)
    for kw in ({"name": f"x{char}"}, {"name": "x", "location": f"a{char}"},
               {"name": "x", "axis": f"{char}z"}):
        with pytest.raises(RecordingError, match=f"must not hold control characters.* {code}"):
            Channel(unit="g", **kw)


@pytest.mark.parametrize("char", ["\u202e", "\u202a", "\u202c", "\u2066", "\u2069"])
def test_names_with_bidi_controls_are_refused(char):
    # U+202E showed the asset "pump\u202e1ed" as "pumpde1" in a report: one name read as another
    code = f"U\\+{ord(char):04X}"
    with pytest.raises(RecordingError, match=rf"^asset must not hold control characters.* "
                                             rf"holds {code}\.$"):
        make(asset=f"pump{char}1ed")
    with pytest.raises(RecordingError, match=f"must not hold control characters.* {code}"):
        Channel(name=f"x{char}", unit="g")
    with pytest.raises(InvalidParameterError, match=r"'designation'.*control characters"):
        BearingGeometry(n_elements=9, element_diameter=0.005, pitch_diameter=0.03,
                        designation=f"6205{char}")
    assert one_line(f"a{char}b") == f"a\\u{ord(char):04x}b"


def test_names_may_hold_joiners_and_bidi_marks():
    # U+200C and U+200D (format characters, as the bidi controls) spell Persian words and emoji;
    # the marks U+200F, U+200E and U+061C come with Hebrew and Arabic text and reorder nothing
    # after them (a channel name ending in U+200F was read before the bidi controls were refused)
    for name in ("\u0645\u06cc\u200c\u062e\u0648\u0627\u0647\u0645", "\U0001f468\u200d\U0001f527",
                 "\u05d7\u05d9\u05d9\u05e9\u05df X\u200f", "a\u200eb", "\u0628\u061c1"):
        assert make(asset=name).asset == name
        assert Channel(name=name, unit="g").name == name


def test_free_text_may_span_lines_but_not_hold_a_nul():
    assert make(metadata={"note": "line 1\nline 2"}).metadata["note"] == "line 1\nline 2"
    for kw, what in (({"metadata": {"note": "a\x00b"}}, "metadata value 'note'"),
                     ({"metadata": {"list": ["a", "b\x00"]}}, "metadata value 'list'"),
                     ({"truth": {"k\x00": 1}}, "truth key"),
                     ({"processing": ("step\x00",)}, "processing")):
        with pytest.raises(RecordingError, match=rf"^{what} holds a NUL character, which a "
                                                 "recording file cannot store"):
            make(**kw)


def test_channel_sensor_fields():
    c = Channel(name="x", unit="g", sensitivity=0.0102, axis="radial", antialias_hz=20000)
    assert (c.sensitivity, c.axis, c.antialias_hz) == (0.0102, "radial", 20000.0)
    assert isinstance(c.antialias_hz, float)
    for bad in (0.0, -1.0, np.nan, np.inf, "1", True):
        with pytest.raises(RecordingError, match="sensitivity must be a positive"):
            Channel(name="x", unit="g", sensitivity=bad)
        with pytest.raises(RecordingError, match="antialias_hz must be a positive"):
            Channel(name="x", unit="g", antialias_hz=bad)
    with pytest.raises(RecordingError, match="axis must be a non-empty string"):
        Channel(name="x", unit="g", axis="")


def test_to_xarray():
    pytest.importorskip("xarray")
    rec = make(n=4, fs=2.0, asset="pump-1", start_time=datetime(2026, 1, 2, tzinfo=UTC),
               speed=SpeedProfile.from_rpm([0.0, 1.5], [60.0, 150.0]),
               channels=[Channel(name="x", unit="g", axis="x", sensitivity=0.01),
                         Channel(name="y", unit="m/s^2", antialias_hz=500.0)])
    da = rec.to_xarray()
    assert da.dims == ("channel", "time")
    assert da.time.values.tolist() == [0.0, 0.5, 1.0, 1.5]
    assert da.channel.values.tolist() == ["x", "y"]
    assert da.unit.values.tolist() == ["g", "m/s^2"]
    assert da.axis.values.tolist() == ["x", ""]
    np.testing.assert_array_equal(da.sensitivity.values, [0.01, np.nan])
    np.testing.assert_allclose(da.inner_race_hz.values, [1.0, 1.5, 2.0, 2.5])
    assert da.attrs["asset"] == "pump-1" and da.attrs["fs"] == 2.0
    assert "inner_race_hz" not in rec.to_xarray(speed=False).coords


def test_to_xarray_without_xarray_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "xarray", None)
    with pytest.raises(ImportError, match=r"pip install 'cmtool\[xarray\]'"):
        make().to_xarray()
