"""The rules of the states, one by one: rises, fault and severity, ISO zones, baseline."""

from __future__ import annotations

import logging
import math

import pytest

from cmtool.exceptions import InvalidParameterError
from cmtool.monitor import MACHINE_CLASSES, RecordingPoint, State, TrendConfig, iso_zone
from cmtool.monitor._baseline import baseline
from cmtool.monitor._fault_rule import fault_state
from cmtool.monitor._rise_rule import rise_db, rise_state


def point(i=0, *, fault="healthy", level="none", confidence=0.9, width=None, **indicators):
    return RecordingPoint(file=f"/d/r{i:02d}.h5", asset="a", measurement_point="DE",
                          start_time=None, fault=fault, confidence=confidence,
                          severity_level=level, defect_width_mm=width,
                          width_uncertainty_mm=None, indicators=indicators)


class TestRise:
    def test_amplitudes_rise_by_20_log10_and_strengths_by_difference(self):
        assert rise_db("acceleration_rms", 4.0, 1.0) == pytest.approx(12.0412, abs=1e-4)
        assert rise_db("kurtosis", 3.0, 6.0) == pytest.approx(-6.0206, abs=1e-4)
        assert rise_db("inner_race", 7.5, 12.0) == -4.5
        for args in (("sr", 0.0, 1.0), ("sr", 1.0, math.nan), ("outer_race", math.nan, 3.0)):
            assert math.isnan(rise_db(*args))

    def test_steps_give_warning_then_alarm(self):
        cfg = TrendConfig()
        assert rise_state({"velocity_rms": 5.9}, cfg) == (State.OK, [])
        state, reasons = rise_state({"velocity_rms": 6.0}, cfg)
        assert state is State.WARNING and "velocity_rms +6.0 dB" in reasons[0]
        assert rise_state({"velocity_rms": 12.0}, cfg)[0] is State.ALARM

    def test_a_quantity_without_alarm_step_stops_at_warning(self):
        state, reasons = rise_state({"acceleration_rms": 40.0, "sr": 2.0}, TrendConfig())
        assert state is State.WARNING and len(reasons) == 1

    def test_quantities_not_configured_are_not_alarmed_on(self):
        assert rise_state({"outer_race": 30.0, "kurtosis": 30.0}, TrendConfig())[0] is State.OK
        cfg = TrendConfig(rise_db={"outer_race": (3, 10)})
        assert rise_state({"outer_race": 30.0}, cfg)[0] is State.ALARM


class TestFaultRule:
    @pytest.mark.parametrize(("level", "expected"), [
        ("none", State.WARNING), ("incipient", State.WARNING), ("moderate", State.ALARM),
        ("severe", State.ALARM)])
    def test_default_states_per_severity(self, level, expected):
        state, reasons = fault_state(point(fault="outer_race", level=level, width=0.4),
                                     TrendConfig())
        assert state is expected
        assert f"outer_race claimed (confidence 0.90), severity {level}" in reasons[0]

    def test_no_claim_no_state(self):
        assert fault_state(point(fault="healthy"), TrendConfig()) == (State.OK, [])

    def test_an_inconclusive_diagnosis_says_so(self):
        # it was ok with no reason, as a healthy recording: 'could not assess' read as 'fine'
        state, reasons = fault_state(point(fault="inconclusive"), TrendConfig())
        assert state is State.OK
        assert reasons == ["diagnosis inconclusive: no fault assessed, which is not a finding "
                           "of health (the notes of `cmtool diagnose` on this file say why); "
                           "the state is that of the other rules"]

    def test_a_level_without_a_width_is_said_to_be_no_size(self):
        # CWRU 105 (0.178 mm) is moderate from the relative index and alarms: the reason read
        # as if a spall wide enough to replace had been measured
        no_width = fault_state(point(fault="inner_race", level="moderate"), TrendConfig())
        assert no_width == (State.ALARM, ["inner_race claimed (confidence 0.90), severity "
                                          "moderate (relative index, no width): alarm"])
        sized = fault_state(point(fault="inner_race", level="moderate", width=0.4),
                            TrendConfig())
        assert sized[1] == ["inner_race claimed (confidence 0.90), severity moderate, width "
                            "0.40 mm: alarm"]

    def test_a_weak_claim_is_ignored_with_a_reason(self):
        state, reasons = fault_state(point(fault="inner_race", level="severe", confidence=0.4),
                                     TrendConfig(min_confidence=0.5))
        assert state is State.OK and "below 0.5: ignored" in reasons[0]

    def test_a_claim_without_a_level_is_taken_as_incipient(self):
        # never from the diagnosis (it gives every claimed fault a level); a point made by hand
        cfg = TrendConfig(severity_states={"incipient": "alarm"})
        state, reasons = fault_state(point(fault="outer_race", level="none"), cfg)
        assert state is State.ALARM
        assert reasons == ["outer_race claimed (confidence 0.90), severity none (taken as "
                           "incipient): alarm"]

    def test_states_per_severity_are_configurable(self):
        cfg = TrendConfig(severity_states={"incipient": "ok", "moderate": "warning"})
        assert fault_state(point(fault="inner_race", level="incipient"), cfg)[0] is State.OK
        assert fault_state(point(fault="inner_race", level="moderate"), cfg)[0] \
            is State.WARNING
        assert fault_state(point(fault="inner_race", level="severe"), cfg)[0] is State.ALARM


class TestIsoZones:
    def test_class_boundaries(self):
        assert MACHINE_CLASSES == {"I": (0.71, 1.8, 4.5), "II": (1.12, 2.8, 7.1),
                                   "III": (1.8, 4.5, 11.2), "IV": (2.8, 7.1, 18.0)}
        b = MACHINE_CLASSES["II"]
        zones = [iso_zone(v * 1e-3, b) for v in (0.5, 1.12, 2.79, 2.8, 7.09, 7.1, 30.0)]
        assert zones == ["A", "B", "B", "C", "C", "D", "D"]
        assert iso_zone(math.nan, b) is None

    @pytest.mark.parametrize("bounds", [[1.0, 2.0], [2.0, 1.0, 3.0], [1.0, 2.0, 3.0, 4.0],
                                        [0.0, 1.0, 2.0], [1.0, math.nan, 3.0], 5.0,
                                        [1, 2, 10**400]])
    def test_boundaries_that_are_not_three_increasing_velocities_are_refused(self, bounds):
        # iso_zone(1e-3, [1.0, 2.0]) gave 'B', an unsorted list a zone of its own order
        with pytest.raises(InvalidParameterError) as info:
            iso_zone(1e-3, bounds)
        assert str(info.value) == (
            "Invalid value for the 'boundaries_mm_s' parameter. Allowed values are three "
            f"increasing velocities [mm/s], but got {bounds!r} instead.")

    @pytest.mark.parametrize(("value", "allowed"), [("1e-3", "numbers, not text"),
                                                    (None, "numbers [m/s]"),
                                                    # an RMS is never negative: zone A was
                                                    (-1e-3, "velocities RMS >= 0 [m/s]"),
                                                    (-math.inf, "velocities RMS >= 0 [m/s]")])
    def test_a_velocity_that_is_no_number_is_refused(self, value, allowed):
        # a string gave "TypeError: must be real number, not str"
        with pytest.raises(InvalidParameterError) as info:
            iso_zone(value, MACHINE_CLASSES["I"])
        assert str(info.value) == (f"Invalid value for the 'velocity_rms' parameter. Allowed "
                                   f"values are {allowed}, but got {value!r} instead.")

    def test_custom_boundaries_replace_the_class(self):
        cfg = TrendConfig(machine_class="I", zone_boundaries_mm_s=(2.3, 4.5, 7.1))
        assert cfg.zone_boundaries == (2.3, 4.5, 7.1)
        assert TrendConfig().zone_boundaries is None

    @pytest.mark.parametrize("bounds", [(1, 2), (3, 2, 4), (1, 2, math.inf), "1,2,3"])
    def test_bad_custom_boundaries(self, bounds):
        with pytest.raises(InvalidParameterError, match="'zone_boundaries_mm_s'"):
            TrendConfig(zone_boundaries_mm_s=bounds)


class TestBaseline:
    def test_median_of_the_first_n_recordings_without_a_fault(self):
        pts = [point(0, velocity_rms=1.0), point(1, fault="inner_race", velocity_rms=50.0),
               point(2, fault="inconclusive", velocity_rms=3.0), point(3, velocity_rms=2.0),
               point(4, velocity_rms=100.0)]
        base = baseline(pts, 3)
        assert base.files == ("/d/r00.h5", "/d/r02.h5", "/d/r03.h5")
        assert base.values["velocity_rms"] == 2.0 and base.complete
        assert math.isnan(base.values["sr"])

    def test_fewer_recordings_than_asked(self):
        base = baseline([point(0, sr=1.0), point(1, sr=math.nan), point(2, sr=3.0)], 10)
        assert base.values["sr"] == 2.0 and not base.complete and base.wanted == 10


class TestConfig:
    def test_defaults(self):
        cfg = TrendConfig()
        assert cfg.baseline_count == 10
        assert dict(cfg.rise_db) == {"velocity_rms": (6.0, 12.0), "acceleration_rms": (6.0, None),
                                     "sr": (6.0, None)}
        assert dict(cfg.severity_states) == {"incipient": "warning", "moderate": "alarm",
                                             "severe": "alarm"}

    def test_round_trip_through_a_dict_and_toml(self, tmp_path):
        cfg = TrendConfig(baseline_count=5, rise_db={"sr": [4], "outer_race": [6, 12]},
                          machine_class="III", min_confidence=0.6, latch=False)
        again = TrendConfig.from_dict(cfg.to_dict())
        assert again == cfg
        path = tmp_path / "levels.toml"
        path.write_text('baseline_count = 7\nmachine_class = "II"\n[rise_db]\n'
                        'velocity_rms = [3.0, 9.0]\n[severity_states]\nincipient = "ok"\n')
        read = TrendConfig.from_toml(path)
        assert read.baseline_count == 7 and dict(read.rise_db) == {"velocity_rms": (3.0, 9.0)}
        assert read.severity_states["incipient"] == "ok"
        assert read.severity_states["severe"] == "alarm"

    @pytest.mark.parametrize(("values", "match"), [
        ({"baseline_count": 0}, "'baseline_count'"),
        ({"rise_db": {"rms": [6, 12]}}, "'rise_db'"),
        ({"rise_db": {"sr": [12, 6]}}, "'rise_db.sr'"),
        ({"rise_db": {"sr": [0]}}, "'rise_db.sr'"),
        ({"rise_db": {"sr": [6, 12, 18]}}, "'rise_db.sr'"),
        ({"rise_db": {"sr": "6"}}, "'rise_db.sr'"),
        # TOML integers are unbounded: one past float gave a bare OverflowError
        ({"rise_db": {"sr": [10**400]}}, "'rise_db.sr'"),
        ({"zone_boundaries_mm_s": [1, 2, 10**400]}, "'zone_boundaries_mm_s'"),
        ({"severity_states": {"huge": "alarm"}}, "'severity_states'"),
        ({"severity_states": {"severe": "panic"}}, "'severity_states.severe'"),
        ({"severity_states": {"none": "panic"}}, "'severity_states.none'"),
        ({"min_confidence": 1.5}, "'min_confidence'"),
        ({"latch": "yes"}, "'latch'"),
        ({"machine_class": "V"}, "'machine_class'"),
        ({"baseline": 3}, "Unknown key 'baseline'"),
    ])
    def test_bad_values_name_the_key(self, values, match):
        with pytest.raises(InvalidParameterError, match=match):
            TrendConfig.from_dict(values)

    def test_a_state_for_severity_none_is_ignored_with_a_warning(self, caplog):
        # it was accepted and never applied, silently; saved configurations hold it
        with caplog.at_level(logging.WARNING, logger="cmtool"):
            cfg = TrendConfig.from_dict({"severity_states": {"none": "alarm"}})
        assert cfg == TrendConfig()
        assert "severity_states.none is ignored: the diagnosis gives every fault it claims" \
            in caplog.text

    def test_a_bad_toml_file_is_one_error(self, tmp_path):
        path = tmp_path / "levels.toml"
        path.write_text("baseline_count = [")
        with pytest.raises(InvalidParameterError, match="not valid TOML"):
            TrendConfig.from_toml(path)
        with pytest.raises(InvalidParameterError, match="Cannot read trend configuration"):
            TrendConfig.from_toml(tmp_path / "absent.toml")


@pytest.mark.parametrize(("value", "reference", "expected"),
                         [(1e-300, 1e300, -12000.0), (1e300, 1e-300, 12000.0)])
def test_a_rise_whose_ratio_leaves_float64_is_still_its_rise(value, reference, expected):
    # the quotient underflowed to 0 (math domain error, a traceback out of trend) or
    # overflowed to inf (a rise that gave no state at all)
    assert rise_db("velocity_rms", value, reference) == pytest.approx(expected)
    state, reasons = rise_state({"velocity_rms": rise_db("velocity_rms", value, reference)},
                                TrendConfig(rise_db={"velocity_rms": (6.0, 12.0)}))
    assert state is (State.ALARM if expected > 0 else State.OK)
