"""Grouping, ordering, states and the records of the trend (on hand-made points)."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import re
from datetime import UTC, datetime, timedelta, timezone

import numpy as np
import pytest

import cmtool
from cmtool import Channel, Recording, RecordingError
from cmtool.io import open_recording, write_recording
from cmtool.monitor import (
    CSV_COLUMNS,
    RecordingPoint,
    State,
    TrendConfig,
    assess_trends,
    csv_text,
    identity_of,
    recording_state,
    summary_text,
)

T0 = datetime(2026, 5, 1, 6, tzinfo=UTC)


def point(asset, day, *, mp="DE", vel=1.0, fault="healthy", level="none", start=True):
    return RecordingPoint(
        file=f"/d/{asset}/{mp}-{day:03d}.h5", asset=asset, measurement_point=mp,
        start_time=T0 + timedelta(days=day) if start else None, fault=fault,
        confidence=0.9, severity_level=level, defect_width_mm=None, width_uncertainty_mm=None,
        indicators={"velocity_rms": vel * 1e-3, "acceleration_rms": 1.0, "sr": 0.5,
                    "kurtosis": 3.0, "crest_factor": 4.0},
        strengths_db={"outer_race": 10.0})


@pytest.fixture
def points():
    a = [point("pump", d, vel=v) for d, v in enumerate([1.0, 1.1, 0.9, 1.0, 2.2, 4.5])]
    b = [point("fan", d, fault=f, level=lv) for d, (f, lv) in
         enumerate([("healthy", "none")] * 3 + [("inner_race", "incipient"),
                                                 ("inner_race", "moderate")])]
    c = [point("pump", d, mp="NDE") for d in range(3)]
    return a + b + c


def test_grouped_by_asset_and_point_and_ordered_in_time(points):
    shuffled = [points[i] for i in np.random.default_rng(3).permutation(len(points))]
    trend = assess_trends(shuffled, TrendConfig(baseline_count=3))
    assert [(a.asset, a.measurement_point) for a in trend.assets] == [
        ("fan", "DE"), ("pump", "DE"), ("pump", "NDE")]
    for a in trend.assets:
        times = [p.start_time for p in a.points]
        assert times == sorted(times)


def test_states_from_rises_and_from_the_diagnosis(points):
    trend = assess_trends(points, TrendConfig(baseline_count=3))
    fan, pump, nde = trend.assets
    assert [str(s.state) for s in pump.assessments] == ["ok"] * 4 + ["warning", "alarm"]
    assert [str(s.state) for s in fan.assessments] == ["ok"] * 3 + ["warning", "alarm"]
    assert nde.state is State.OK and trend.state is State.ALARM
    assert pump.first(State.WARNING).start_time == T0 + timedelta(days=4)
    assert pump.first("alarm").start_time == T0 + timedelta(days=5)
    assert pump.since() is pump.points[-1]
    assert nde.since() is nde.points[0] and nde.first("warning") is None
    assert pump.baseline.values["velocity_rms"] == pytest.approx(1.0e-3)


def test_a_fault_alarm_holds_while_the_fault_is_claimed():
    # a defect does not heal: after an alarm on a width, claims without a width stay in alarm
    days = [("healthy", "none")] * 3 + [("outer_race", "incipient"), ("outer_race", "moderate"),
                                        ("outer_race", "incipient"), ("outer_race", "none"),
                                        ("inner_race", "incipient"), ("healthy", "none"),
                                        ("outer_race", "incipient")]
    pts = [point("fan", d, fault=f, level=lv) for d, (f, lv) in enumerate(days)]
    states = [a.state.value for a in assess_trends(pts).assets[0].assessments]
    assert states == ["ok"] * 3 + ["warning", "alarm", "alarm", "alarm", "warning", "ok",
                                   "warning"]
    held = assess_trends(pts).assets[0].assessments[5]
    # with the evidence, as every fault reason: it said only 'claimed again after an alarm'
    assert held.reasons[0] == ("outer_race claimed again (confidence 0.90), severity incipient "
                               "(relative index, no width), after an alarm on it (a defect does "
                               "not heal): alarm")
    with_width = dataclasses.replace(pts[5], defect_width_mm=0.25)
    reasons = assess_trends([*pts[:5], with_width]).assets[0].assessments[5].reasons
    assert reasons[0].startswith("outer_race claimed again (confidence 0.90), severity "
                                 "incipient, width 0.25 mm, after")
    unlatched = assess_trends(pts, TrendConfig(latch=False)).assets[0].assessments
    assert [a.state.value for a in unlatched][5:7] == ["warning", "warning"]
    # a claim below min_confidence neither raises nor holds an alarm
    weak = [*pts[:5], dataclasses.replace(pts[5], confidence=0.1)]
    after = assess_trends(weak, TrendConfig(min_confidence=0.5)).assets[0].assessments[5]
    assert after.state is State.OK and "below 0.5: ignored" in after.reasons[0]


def test_the_iso_zone_rule_needs_a_machine_class(points):
    plain = assess_trends(points, TrendConfig(baseline_count=3))
    zoned = assess_trends(points, TrendConfig(baseline_count=100, machine_class="I",
                                              rise_db={}))
    pump = zoned.assets[1]
    # class I: A/B 0.71, B/C 1.8, C/D 4.5 mm/s; a value on a boundary is in the higher zone
    assert [a.zone for a in pump.assessments] == ["B", "B", "B", "B", "C", "D"]
    assert [str(a.state) for a in pump.assessments][-2:] == ["warning", "alarm"]
    assert "ISO zone D" in pump.assessments[-1].reasons[0]
    assert all(a.zone is None for a in plain.assets[1].assessments)


def test_records_carry_schema_version_units_and_time_order(points):
    trend = assess_trends(points, TrendConfig(baseline_count=3))
    records = list(trend.records())
    assert len(records) == len(points)
    r = json.loads(json.dumps(records[-1]))  # JSON-safe
    assert r["format"] == "cmtool-trend-recording" and r["schema"] == 1
    assert r["cmtool_version"] == cmtool.__version__
    assert {"asset", "measurement_point", "start_time", "state", "fault",
            "indicators"} <= set(r)
    assert set(r["indicators"]) == {"acceleration_rms_m_s2", "velocity_rms_mm_s", "kurtosis",
                                    "crest_factor", "sr_m_s2"}
    pump = [x for x in records if x["asset"] == "pump" and x["measurement_point"] == "DE"]
    assert [x["start_time"] for x in pump] == sorted(x["start_time"] for x in pump)
    assert pump[-1]["indicators"]["velocity_rms_mm_s"] == 4.5
    assert pump[-1]["rise_db"]["velocity_rms"] == 13.1  # 20 log10(4.5), one decimal
    summary = trend.to_dict()
    assert summary["state"] == "alarm" and summary["schema"] == 1
    assert summary["assets"][1]["first_alarm"] == (T0 + timedelta(days=5)).isoformat()


def test_csv_has_one_row_per_recording_with_units_in_the_names(points):
    trend = assess_trends(points, TrendConfig(baseline_count=3))
    rows = list(csv.DictReader(io.StringIO(csv_text(trend))))
    assert len(rows) == len(points) and tuple(rows[0]) == CSV_COLUMNS
    assert "velocity_rms_mm_s" in CSV_COLUMNS and "rise_db_velocity_rms" in CSV_COLUMNS


def test_summary_names_each_asset_and_its_reasons(points):
    text = summary_text(assess_trends(points, TrendConfig(baseline_count=3)))
    assert text.splitlines()[0].startswith("fan / DE: alarm since 2026-05-05")
    assert "inner_race claimed" in text and "pump / NDE: ok since" in text


def test_the_summary_of_recordings_without_start_time_names_them_as_such():
    undated = [point("m", d, start=False) for d in range(2)]
    text = summary_text(assess_trends(undated))
    assert text.splitlines()[0] == (
        "m / DE: ok since recording /d/m/DE-000.h5 (2 recording(s); latest verdict healthy; "
        "first warning -, first alarm -; recordings named by file have no start_time)")
    faulty = [point("m", 0, start=False),
              point("m", 1, start=False, fault="inner_race", level="severe")]
    line = summary_text(assess_trends(faulty)).splitlines()[0]
    # the clause once, not after each of the three recordings
    assert line == ("m / DE: alarm since recording /d/m/DE-001.h5 (2 recording(s); latest "
                    "verdict inner_race; first warning recording /d/m/DE-001.h5, first alarm "
                    "recording /d/m/DE-001.h5; recordings named by file have no start_time)")
    dated = summary_text(assess_trends([point("m", 0)])).splitlines()[0]
    assert "start_time" not in dated


def test_no_baseline_no_rise_rule_and_a_note():
    faulty = [point("m", d, fault="outer_race", level="incipient", vel=10.0 * d + 1)
              for d in range(3)]
    trend = assess_trends(faulty)
    a = trend.assets[0]
    assert not a.baseline.files
    assert all(s.state is State.WARNING for s in a.assessments)
    assert any("no recording without a fault" in n for n in a.notes)  # the asset's
    assert not any("no recording without a fault" in r for s in a.assessments
                   for r in s.reasons)


def test_times_with_and_without_zones_and_missing_times_order_together():
    naive = RecordingPoint.from_dict({**point("m", 2).to_dict(),
                                      "start_time": "2026-05-03T06:00:00", "file": "/d/n.h5"})
    east = RecordingPoint.from_dict({
        **point("m", 0).to_dict(), "file": "/d/e.h5",
        "start_time": datetime(2026, 5, 2, 8, tzinfo=timezone(timedelta(hours=2))).isoformat()})
    none = point("m", 9, start=False)
    a = assess_trends([none, naive, east, point("m", 0)]).assets[0]
    assert [p.file for p in a.points] == ["/d/m/DE-000.h5", "/d/e.h5", "/d/n.h5",
                                         "/d/m/DE-009.h5"]
    assert any("no start_time" in n for n in a.notes)
    assert not any("no start_time" in r for s in a.assessments for r in s.reasons)


def test_a_recording_twice_is_counted_once_and_said_so():
    days = [point("pump", d) for d in range(4)]
    copy = dataclasses.replace(days[1], file="/d/pump/copy-of-day-1.h5")
    other = dataclasses.replace(days[2], file="/d/pump/zz-day-2.h5", confidence=0.5)
    undated = [point("pump", 7, start=False),
               dataclasses.replace(point("pump", 7, start=False), file="/d/pump/x.h5")]
    trend = assess_trends([copy, other, *days, *undated], TrendConfig(baseline_count=3))
    a = trend.assets[0]
    # the first file in sorted path order is kept; undated recordings are never duplicates
    assert [p.file for p in a.points] == [p.file for p in days] + ["/d/pump/DE-007.h5",
                                                                   "/d/pump/x.h5"]
    assert a.baseline.files == tuple(p.file for p in days[:3])  # no slot for the copy
    notes = a.notes  # the asset's, not a reason of any recording
    assert ("duplicate recording /d/pump/copy-of-day-1.h5 (same start_time "
            "2026-05-02T06:00:00+00:00 as /d/pump/DE-001.h5, identical values): not counted"
            in notes)
    assert any("/d/pump/zz-day-2.h5" in r and "/d/pump/DE-002.h5" in r
               and "other values" in r for r in notes)
    assert not any("duplicate" in r for s in a.assessments for r in s.reasons)
    assert trend.to_dict()["assets"][0]["notes"] == list(notes)
    assert "duplicate recording /d/pump/copy-of-day-1.h5" in summary_text(trend)


def test_recordings_of_one_asset_that_trend_different_channels_are_noted(caplog):
    # each file's first acceleration channel: a file of another sensor raised an alarm on
    # its rise over a baseline of the first sensor without a word
    pts = [dataclasses.replace(point("pump", d), channel="casing_x") for d in range(3)]
    pts.append(dataclasses.replace(point("pump", 3, vel=8.0), channel="fan_end"))
    trend = assess_trends(pts, TrendConfig(baseline_count=3))
    note = ("the recordings trend different channels ('casing_x' in 3, 'fan_end' in 1): "
            "their rises may compare different sensors; name one with --channel")
    assert trend.assets[0].notes == (note,) and note in caplog.text
    same = assess_trends(pts[:3], TrendConfig(baseline_count=3))
    assert same.assets[0].notes == ()


def test_recording_state_without_history():
    state, reasons = recording_state(point("m", 0, fault="rolling_element", level="severe"))
    assert state is State.ALARM and reasons
    healthy_fast = point("m", 0, vel=8.0)
    assert recording_state(healthy_fast)[0] is State.OK
    assert recording_state(healthy_fast, TrendConfig(machine_class="II"))[0] is State.ALARM


def test_points_round_trip_and_bad_records():
    p = point("m", 1, fault="outer_race", level="moderate")
    assert RecordingPoint.from_dict(json.loads(json.dumps(p.to_dict()))) == p
    with pytest.raises(cmtool.RecordingError, match="Malformed trend record"):
        RecordingPoint.from_dict({"file": "x"})
    with pytest.raises(TypeError, match="RecordingPoint"):
        assess_trends([{"file": "x"}])


def test_identity_from_metadata_or_the_folder(tmp_path):
    rec = Recording(data=np.zeros((1, 64)), fs=64.0, channels=[Channel(name="a", unit="g")],
                    start_time=T0, asset="mill-4", measurement_point="NDE")
    ident = identity_of(rec)
    assert (ident.asset, ident.measurement_point, ident.start_time) == ("mill-4", "NDE", T0)
    assert not ident.asset_from_file
    folder = tmp_path / "press-7"
    folder.mkdir()
    path = write_recording(Recording(data=np.zeros((1, 64)), fs=64.0,
                                     channels=[Channel(name="a", unit="g")]), folder / "r.h5")
    with open_recording(path) as handle:
        ident = identity_of(handle, path)
    assert (ident.asset, ident.measurement_point, ident.start_time) == ("press-7", "", None)
    assert ident.asset_from_file
    # a link stands for a file of its own folder: it is reported by its own path
    (tmp_path / "pump-2").mkdir()
    link = tmp_path / "pump-2" / "r.h5"
    link.symlink_to(path)
    with open_recording(link) as handle:
        assert identity_of(handle, link).asset == "pump-2"
    # a folder name that would split a CSV row or a summary line does not stand in
    odd = tmp_path / "press\r8"
    odd.mkdir()
    path = write_recording(Recording(data=np.zeros((1, 64)), fs=64.0,
                                     channels=[Channel(name="a", unit="g")]), odd / "r.h5")
    with pytest.raises(cmtool.RecordingError, match="control character U[+]000D; give the "
                                                    "recording an asset"):
        identity_of(Recording(data=np.zeros((1, 64)), fs=64.0,
                              channels=[Channel(name="a", unit="g")]), path)


@pytest.mark.parametrize(("change", "words"), [
    ({"fault": "banana"}, "fault 'banana' is none of"),
    ({"severity_level": "huge"}, "severity level 'huge' is none of"),
    ({"confidence": 1.5}, "confidence 1.5 is not in [0, 1]"),
    ({"indicators": {"acceleration_rms": -5.0}}, "indicator acceleration_rms = -5.0"),
    # it would split a summary line or a CSV row; a recording's own asset cannot hold one
    ({"asset": "pump\n1"}, "asset holds the control character U+000A"),
    ({"measurement_point": "de\t"}, "measurement point holds the control character U+0009"),
    # the trend could neither sort nor draw it
    ({"start_time": "0001-01-01T00:00:00+05:00"},
     "start_time '0001-01-01T00:00:00+05:00' lies before 0001-01-01 in UTC"),
    # an edited width would have crashed the trend of every asset in its fault rule
    ({"fault": "outer_race", "defect_width_mm": "abc"}, "defect_width_mm 'abc' is not a number"),
    ({"defect_width_mm": -5.0}, "defect_width_mm -5.0 is not a finite width >= 0"),
    ({"width_uncertainty_mm": [1]}, "width_uncertainty_mm [1] is not a number"),
    ({"width_uncertainty_mm": True}, "width_uncertainty_mm True is not a number"),
    ({"notes": "abc"}, "notes 'abc' is not a sequence of texts"),
    ({"confidence": "0.9"}, "confidence '0.9' is not a number"),
    # null is how to_dict writes NaN: a claim without a confidence would pass min_confidence
    ({"fault": "outer_race", "confidence": None}, "outer_race claimed without a confidence"),
    ({"indicators": {"velocity_rms_mm_s": 4.5}},
     "indicator 'velocity_rms_mm_s' is a column of the trend's table; give 'velocity_rms' "
     "[m/s, not mm/s]"),
    ({"indicators": {"vel_rms": 4.5e-3}}, "unknown indicator 'vel_rms'; allowed are "
                                          "acceleration_rms, velocity_rms, kurtosis"),
    ({"strengths_db": {"cage": 3.0}}, "unknown strength 'cage'; allowed are inner_race"),
])
def test_a_stored_point_that_cannot_be_is_refused(change, words):
    # a trend index on disk is read through from_dict: a well-formed but impossible entry
    with pytest.raises(RecordingError, match=f"^Malformed trend record: {re.escape(words)}"):
        RecordingPoint.from_dict({**point("m", 0).to_dict(), **change})


def test_the_constructor_refuses_what_from_dict_refuses():
    # a service builds points itself: a misnamed key or an impossible time is not dropped
    with pytest.raises(RecordingError, match="'acceleration_rms_m_s2' is a column of the "
                                             "trend's table; give 'acceleration_rms'"):
        dataclasses.replace(point("m", 0), indicators={"acceleration_rms_m_s2": 1.0})
    east = timezone(timedelta(hours=5))
    with pytest.raises(RecordingError, match="start_time '0001-01-01T00:30:00[+]05:00' lies "
                                             "before 0001-01-01 in UTC"):
        dataclasses.replace(point("m", 0), start_time=datetime(1, 1, 1, 0, 30, tzinfo=east))
    with pytest.raises(RecordingError, match="start_time '2026' is not a datetime"):
        dataclasses.replace(point("m", 0), start_time="2026")
    # a width not estimated may be given as NaN: it is None, as to_dict and from_dict give it
    p = dataclasses.replace(point("m", 0, fault="outer_race"), defect_width_mm=math.nan)
    assert p.defect_width_mm is None and RecordingPoint.from_dict(p.to_dict()) == p


def test_a_corrupt_index_entry_is_ignored_with_a_warning(tmp_path, caplog):
    from cmtool.monitor._index import INDEX_NAME, TrendIndex, stamp_of

    path = tmp_path / "r.h5"
    path.write_bytes(b"x")
    index = TrendIndex(tmp_path, "key")
    index.put(path, point("m", 0, fault="outer_race", level="severe"), stamp_of(path))
    index.save()
    raw = json.loads((tmp_path / INDEX_NAME).read_text())
    raw["entries"]["r.h5"]["point"]["defect_width_mm"] = "abc"
    (tmp_path / INDEX_NAME).write_text(json.dumps(raw))
    with caplog.at_level("WARNING", logger="cmtool.monitor._index"):
        assert TrendIndex(tmp_path, "key").get(path) is None  # analysed again
    assert "ignoring the trend index entry of" in caplog.text
    assert "defect_width_mm 'abc' is not a number" in caplog.text


def test_an_overflowing_level_gives_a_warning_with_its_reason():
    # inf has neither a rise nor a zone: it was ok without a word
    pts = [point("m", d) for d in range(2)]
    pts.append(dataclasses.replace(point("m", 2), indicators={
        **pts[0].indicators, "velocity_rms": math.inf, "sr": math.inf}))
    last = assess_trends(pts, TrendConfig(baseline_count=2, machine_class="II")).assets[0]
    last = last.assessments[-1]
    assert last.state is State.WARNING and last.zone is None
    assert [r for r in last.reasons if "overflowed" in r] == [
        "velocity_rms overflowed (inf), its rise and zone unknown: warning",
        "sr overflowed (inf), its rise and zone unknown: warning"]
    state, reasons = recording_state(pts[-1])
    assert state is State.WARNING and len(reasons) == 2
    assert recording_state(pts[0]) == (State.OK, [])


def test_start_times_one_microsecond_apart_are_distinct_in_any_year():
    # a float timestamp has a resolution coarser than 1 us after about the year 2240
    t = datetime(9000, 1, 1, tzinfo=UTC)
    pts = [dataclasses.replace(point("m", 0), file=f"/d/m/r{i}.h5",
                               start_time=t + timedelta(microseconds=1 - i)) for i in range(2)]
    a = assess_trends(pts).assets[0]
    assert not any("duplicate" in n for n in a.notes)
    assert [p.file for p in a.points] == ["/d/m/r1.h5", "/d/m/r0.h5"]  # in time order


def test_csv_cells_that_a_spreadsheet_would_run_are_quoted_as_text():
    pts = [dataclasses.replace(point("m", d), asset="=1+1", measurement_point=mp,
                               file=f"/d/{d}.h5")
           for d, mp in enumerate(["+A1", "-2+3", "@SUM(A1)", "\tx", "DE-1"])]
    rows = list(csv.DictReader(io.StringIO(csv_text(assess_trends(pts)))))
    assert {r["asset"] for r in rows} == {"'=1+1"}
    assert sorted(r["measurement_point"] for r in rows) == sorted(
        ["'+A1", "'-2+3", "'@SUM(A1)", "'\tx", "DE-1"])
    # numbers are numbers: a negative rise stays a number
    assert all(not r["velocity_rms_mm_s"].startswith("'") for r in rows)


def test_an_overflowing_level_and_a_missing_confidence_are_kept():
    # a recording of huge samples squares to inf: the point is still the recording's
    p = dataclasses.replace(point("m", 0), confidence=None,
                            indicators={"acceleration_rms": math.inf, "kurtosis": 3.0})
    assert p.to_dict()["confidence"] is None
    assert p.indicators["acceleration_rms"] == math.inf


def test_the_verdicts_and_levels_a_point_accepts_are_the_diagnosis_s():
    from cmtool.diagnose import SeverityLevel, Verdict
    from cmtool.monitor import _point

    assert set(_point._VERDICTS) == {v.value for v in Verdict}
    assert set(_point._LEVELS) == {v.value for v in SeverityLevel}


def test_importing_the_monitor_does_not_import_the_diagnosis():
    import subprocess
    import sys

    code = "import sys, cmtool.monitor; print('cmtool.diagnose' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120).stdout
    assert out.strip() == "False"


def test_configs_and_points_are_values_that_can_be_dict_keys():
    import pickle

    # frozen, yet hash() raised: a FrozenMapping was unhashable
    cfg = TrendConfig(machine_class="II", rise_db={"velocity_rms": (6.0, 12.0)})
    assert hash(cfg) == hash(pickle.loads(pickle.dumps(cfg)))
    assert {cfg: 1}[TrendConfig.from_dict(cfg.to_dict())] == 1
    assert cfg != TrendConfig(machine_class="I", rise_db={"velocity_rms": (6.0, 12.0)})
    # a point's NaN (no confidence, no strength) made it unequal to its pickled copy
    p = dataclasses.replace(point("m", 0), confidence=None)
    twin = pickle.loads(pickle.dumps(p))
    assert math.isnan(p.confidence) and twin == p and hash(twin) == hash(p)
    assert len({p, twin, RecordingPoint.from_dict(p.to_dict())}) == 1
    assert p != dataclasses.replace(p, confidence=0.5)


def test_a_fall_below_a_twentieth_of_a_db_is_a_plain_zero_rise():
    # round(-0.04, 1) is -0.0, which JSON and the CSV wrote as "-0.0"
    pts = [point("pump", d, vel=v) for d, v in enumerate([1.0, 1.0, 1.0, 0.999])]
    record = list(assess_trends(pts, TrendConfig(baseline_count=3)).records())[-1]
    assert json.dumps(record["rise_db"]["velocity_rms"]) == "0.0"
    row = list(csv.DictReader(io.StringIO(csv_text(
        assess_trends(pts, TrendConfig(baseline_count=3))))))[-1]
    assert row["rise_db_velocity_rms"] == "0.0"


def test_assets_that_share_a_label_are_told_apart_in_the_summary():
    # asset 'a / b' and asset 'a' at 'b' both have the label 'a / b'
    pts = ([point("a / b", d, mp="") for d in range(2)]
           + [point("a", d, mp="b", fault="inner_race", level="severe") for d in range(2)])
    lines = [ln for ln in summary_text(assess_trends(pts)).splitlines()
             if not ln.startswith("  ")]
    assert lines[0].startswith("asset 'a' at 'b': alarm since")
    assert lines[1].startswith("asset 'a / b': ok since")
    # an asset whose label is its own keeps it
    alone = summary_text(assess_trends(pts[:2] + [point("c", 0)])).splitlines()
    assert alone[0].startswith("a / b: ok since") and any(
        ln.startswith("c / DE: ok since") for ln in alone)


def _at(day, inner_rpm, outer_rpm, **kwargs):
    return dataclasses.replace(point("m", day, **kwargs), inner_race_hz=inner_rpm / 60.0,
                               outer_race_hz=outer_rpm / 60.0)


def test_recordings_at_other_speeds_than_the_baseline_are_said_so(caplog):
    # rises were compared across 1000/625, 1000/-625 and 1500/0 rpm without a word
    pts = [_at(0, 1000, 625), _at(1, 1050, 600), _at(2, 1000, -625), _at(3, 1500, 0)]
    with caplog.at_level("WARNING", logger="cmtool.monitor"):
        trend = assess_trends(pts, TrendConfig(baseline_count=1)).assets[0]
    said = [[r for r in a.reasons if "operating conditions" in r] for a in trend.assessments]
    # 1050/600 is within +-10 % of the faster race (100 rpm): not said
    assert [len(s) for s in said] == [0, 0, 1, 1]
    assert said[3] == ["recorded at 1500/0 rpm (inner/outer race), the baseline at 1000/625 "
                       "rpm: beyond +-10% of its speed, the rises compare different operating "
                       "conditions"]
    assert [a.state for a in trend.assessments] == [State.OK] * 4  # said, not a state
    assert "m / DE: 2 of 4 recording(s) made at speeds beyond +-10% of the baseline's" \
        in caplog.text


def test_a_baseline_of_co_and_counter_rotation_is_said_to_mix_operating_conditions(caplog):
    # the medians of each race's speeds, 1000/0 rpm, are speeds no recording ran at: all four
    # got the reason, the baseline's own two included
    pts = [_at(0, 1000, 625), _at(1, 1000, -625), _at(2, 1000, 625), _at(3, 1500, 0)]
    with caplog.at_level("WARNING", logger="cmtool.monitor"):
        trend = assess_trends(pts, TrendConfig(baseline_count=2)).assets[0]
    said = [[r for r in a.reasons if "operating conditions" in r] for a in trend.assessments]
    assert [len(s) for s in said] == [0, 0, 0, 1]
    assert said[3] == ["recorded at 1500/0 rpm (inner/outer race), the baseline at 1000/625 "
                       "and 1000/-625 rpm: beyond +-10% of its speed, the rises compare "
                       "different operating conditions"]
    mixed = ("the baseline mixes operating conditions (1000/625 and 1000/-625 rpm, inner/outer "
             "race, beyond +-10% of each other): its levels are their median, so the rises "
             "compare different operating conditions; trend one operating condition per asset")
    assert mixed in trend.notes and mixed in caplog.text
    assert "m / DE: 1 of 4 recording(s) made at speeds beyond +-10%" in caplog.text


def test_a_baseline_at_one_operating_condition_is_named_by_a_recording_s_speeds():
    # the medians, 1010/625 rpm, paired speeds of different recordings; the medoid is a pair
    pts = [_at(0, 1000, 625), _at(1, 1040, 625), _at(2, 1010, 600), _at(3, 1500, 0)]
    trend = assess_trends(pts, TrendConfig(baseline_count=3)).assets[0]
    said = [r for a in trend.assessments for r in a.reasons if "operating conditions" in r]
    assert said == ["recorded at 1500/0 rpm (inner/outer race), the baseline at 1010/600 rpm: "
                    "beyond +-10% of its speed, the rises compare different operating "
                    "conditions"]
    assert not any("mixes" in n for n in trend.notes)


def test_speeds_unknown_or_without_a_baseline_are_not_compared(caplog):
    unknown = [point("m", 0), _at(1, 1500, 0)]
    faulty = [_at(d, rpm, 0, fault="inner_race", level="incipient")
              for d, rpm in enumerate((1000, 1500))]  # no baseline, no rises
    with caplog.at_level("WARNING", logger="cmtool.monitor"):
        for pts in (unknown, faulty):
            trend = assess_trends(pts, TrendConfig(baseline_count=1)).assets[0]
            assert not any("operating conditions" in r for a in trend.assessments
                           for r in a.reasons)
    assert "operating conditions" not in caplog.text


def test_a_point_keeps_its_speeds_through_a_dict():
    p = _at(0, 1000, -625)
    back = RecordingPoint.from_dict(json.loads(json.dumps(p.to_dict())))
    assert back == p and back.outer_race_hz == pytest.approx(-625 / 60.0)
    old = {k: v for k, v in p.to_dict().items() if k not in ("inner_race_hz", "outer_race_hz")}
    assert RecordingPoint.from_dict(old).inner_race_hz is None
    with pytest.raises(RecordingError, match="inner_race_hz inf is not a finite speed"):
        dataclasses.replace(p, inner_race_hz=math.inf)


def test_warnings_name_an_asset_without_a_measurement_point_as_its_label(caplog):
    # they read 'm / : duplicate recording ...' with the point's empty name
    dup = [point("m", 0, mp=""), dataclasses.replace(point("m", 0, mp=""), file="/d/m/copy.h5")]
    other = [dataclasses.replace(p, channel=c) for p, c in
             ((point("n", 0, mp=""), "x"), (point("n", 1, mp=""), "y"))]
    with caplog.at_level("WARNING", logger="cmtool.monitor"):
        assess_trends(dup + other)
    messages = [r.getMessage() for r in caplog.records]
    assert len(messages) == 2
    assert messages[0].startswith("m: duplicate recording ")
    assert messages[1].startswith("n: the recordings trend different channels")


def test_a_stationary_race_reads_0_rpm_not_minus_0():
    pts = [_at(0, 1000, 625), _at(1, 1500, -0.0), _at(2, 1500, -0.2)]
    reasons = [r for a in assess_trends(pts, TrendConfig(baseline_count=1)).assets[0].assessments
               for r in a.reasons if "operating conditions" in r]
    assert [r.split(" (")[0] for r in reasons] == ["recorded at 1500/0 rpm"] * 2


def test_an_inconclusive_recording_does_not_release_a_fault_alarm():
    # the alarm fell to ok on a recording the diagnosis could not read (too short, say),
    # and the next claim of the same fault without a width was a mere warning again
    days = [("healthy", "none")] * 3 + [("outer_race", "moderate"), ("inconclusive", "none"),
                                        ("outer_race", "incipient"), ("healthy", "none"),
                                        ("inconclusive", "none")]
    pts = [point("fan", d, fault=f, level=lv) for d, (f, lv) in enumerate(days)]
    held = assess_trends(pts).assets[0].assessments
    assert [a.state.value for a in held] == ["ok"] * 3 + ["alarm", "alarm", "alarm", "ok", "ok"]
    assert held[4].reasons[0] == ("diagnosis inconclusive after an alarm on outer_race, no sign "
                                  "that it healed (a defect does not heal): alarm")
    assert held[5].reasons[0].startswith("outer_race claimed again")
    assert held[7].reasons[0].startswith("diagnosis inconclusive: no fault assessed")
    unlatched = assess_trends(pts, TrendConfig(latch=False)).assets[0].assessments
    assert [a.state.value for a in unlatched][4:6] == ["ok", "warning"]
